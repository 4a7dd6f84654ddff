//! nerfstudio (and instant-ngp / NeRF-synthetic) `transforms.json`, read into a
//! viewpoint set and written from one.
//!
//! Conventions, each converted explicitly:
//! - `transform_matrix` (4×4, or 3×4 without the last row) is **camera → world**
//!   in **OpenGL** camera axes (x right, y up, z backwards). OpenCV's axes are x
//!   right, y down, z forward, so `R_cv = R_gl · diag(1, −1, −1)` and the centre is
//!   unchanged;
//! - like COLMAP, nerfstudio puts the top-left pixel's centre at (0.5, 0.5): the
//!   principal point moves by −0.5 px on reading and +0.5 px on writing;
//! - intrinsics `fl_x fl_y cx cy w h` at the top level, or per frame (a frame's
//!   own value wins); without `fl_x`, `camera_angle_x` (horizontal field of
//!   view, radians) gives `fl_x = w / (2 tan(camera_angle_x / 2))` and
//!   `fl_y = fl_x`, and a missing `cx`/`cy` is the image centre;
//! - `camera_model` `OPENCV` (the default), `PINHOLE` or `SIMPLE_PINHOLE`, with
//!   the terms `k1 k2 k3 p1 p2` (absent: 0); `OPENCV_FISHEYE` and
//!   `EQUIRECTANGULAR` are refused by name, as is a non-zero `k4`.
//!
//! Keys this reader does not use (`aabb_scale`, `applied_transform`,
//! `ply_file_path`, ...) are ignored: the poses are taken in the file's own
//! world frame. Candidate ids are the frames' `file_path`s, in file order.
//!
//! ```
//! use nbv_scene::formats::nerfstudio;
//! // One camera 2 m along +z, looking back at the origin: in OpenGL axes that is
//! // the identity rotation.
//! let json = r#"{"fl_x": 500, "fl_y": 500, "cx": 320.5, "cy": 240.5, "w": 640, "h": 480,
//!   "frames": [{"file_path": "images/0.png",
//!               "transform_matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,2],[0,0,0,1]]}]}"#;
//! let set = nerfstudio::from_json_str(json, 1.0)?;
//! let r = set.candidates[0].t_world_camera.rotation_matrix();
//! // OpenCV's optical axis (camera +z) points along world −z, at the origin.
//! assert_eq!(r[(2, 2)], -1.0);
//! assert_eq!(set.camera.model.intrinsics().cx(), 320.0);
//! # Ok::<(), nbv_scene::SceneError>(())
//! ```

use camera::Distortion;
use camera::json::{CameraJson, DistortionJson, IntrinsicsJson};
use nalgebra::{Matrix3, Vector3};
use pose_belief::{Se3, So3};
use serde_json::{Map, Value};

use crate::SceneError;
use crate::scene::check::{camera_error, field};
use crate::scene::{SceneCamera, SceneCandidate};
use crate::viewpoint_set::ViewpointSet;

/// nerfstudio's pixel-centre offset: its top-left pixel centre is (0.5, 0.5).
pub const NERFSTUDIO_PIXEL_CENTRE_OFFSET_PX: f64 = 0.5;

/// A `transform_matrix` rotation must be orthonormal to this (float32 exports
/// carry about 1e-7); it is re-orthonormalised.
const ROTATION_TOLERANCE: f64 = 1e-5;

/// The OpenGL → OpenCV camera-axis flip, `diag(1, −1, −1)`.
fn gl_to_cv() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0))
}

fn number(obj: &Map<String, Value>, key: &str, at: &str) -> Result<Option<f64>, SceneError> {
    match obj.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(v) => v
            .as_f64()
            .filter(|x| x.is_finite())
            .map(Some)
            .ok_or_else(|| field(format!("{at}{key}"), format!("expected a number, got {v}"))),
    }
}

/// The intrinsics of one frame: its own keys over the file's.
fn camera_json(
    top: &Map<String, Value>,
    frame: &Map<String, Value>,
    at: &str,
    pixel_sigma_px: f64,
) -> Result<CameraJson, SceneError> {
    // A frame's own key wins; the path says where the value came from.
    let get_at = |key: &str| -> Result<Option<(f64, String)>, SceneError> {
        match number(frame, key, at)? {
            Some(v) => Ok(Some((v, format!("{at}{key}")))),
            None => Ok(number(top, key, "")?.map(|v| (v, key.to_owned()))),
        }
    };
    let get = |key: &str| get_at(key).map(|v| v.map(|(v, _)| v));
    let size = |key: &str| -> Result<u32, SceneError> {
        let (v, path) =
            get_at(key)?.ok_or_else(|| field(format!("{at}{key}"), "missing (image size, px)"))?;
        if v.fract() == 0.0 && v >= 1.0 && v <= f64::from(u32::MAX) {
            // An integral value in range: the cast is exact.
            Ok(v as u32)
        } else {
            Err(field(
                path,
                format!("expected a whole number of pixels, got {v}"),
            ))
        }
    };
    let model = frame
        .get("camera_model")
        .or_else(|| top.get("camera_model"))
        .map_or(Ok("OPENCV"), |v| {
            v.as_str()
                .ok_or_else(|| field("camera_model", format!("expected a string, got {v}")))
        })?;
    if !matches!(model, "OPENCV" | "PINHOLE" | "SIMPLE_PINHOLE") {
        return Err(field(
            "camera_model",
            format!(
                "{model} does not map onto Brown–Conrady (supported: OPENCV, PINHOLE, SIMPLE_PINHOLE)"
            ),
        ));
    }
    let (w, h) = (size("w")?, size("h")?);
    let fl_x = match get("fl_x")? {
        Some(f) => f,
        None => {
            let angle = get("camera_angle_x")?
                .ok_or_else(|| field(format!("{at}fl_x"), "missing (and no camera_angle_x)"))?;
            f64::from(w) / (2.0 * (angle / 2.0).tan())
        }
    };
    let fl_y = get("fl_y")?.unwrap_or(fl_x);
    let cx = get("cx")?.unwrap_or(f64::from(w) / 2.0);
    let cy = get("cy")?.unwrap_or(f64::from(h) / 2.0);
    if let Some((k4, path)) = get_at("k4")?
        && k4 != 0.0
    {
        return Err(field(path, "k4 is a fisheye term; Brown–Conrady has none"));
    }
    let terms = ["k1", "k2", "p1", "p2", "k3"]
        .iter()
        .map(|k| get(k).map(|v| v.unwrap_or(0.0)))
        .collect::<Result<Vec<f64>, _>>()?;
    let distortion =
        (model == "OPENCV" && terms.iter().any(|&t| t != 0.0)).then(|| DistortionJson {
            k1: Some(terms[0]),
            k2: Some(terms[1]),
            p1: Some(terms[2]),
            p2: Some(terms[3]),
            k3: Some(terms[4]),
        });
    Ok(CameraJson {
        intrinsics: IntrinsicsJson {
            fx: fl_x,
            fy: fl_y,
            cx: cx - NERFSTUDIO_PIXEL_CENTRE_OFFSET_PX,
            cy: cy - NERFSTUDIO_PIXEL_CENTRE_OFFSET_PX,
            width: w,
            height: h,
        },
        pixel_sigma: pixel_sigma_px,
        near: None,
        distortion,
    })
}

/// `T_world_camera` (OpenCV axes) from a frame's `transform_matrix`.
fn pose(value: Option<&Value>, at: &str) -> Result<Se3, SceneError> {
    let at = format!("{at}transform_matrix");
    let rows = value
        .and_then(Value::as_array)
        .ok_or_else(|| field(&at, "missing or not an array of rows"))?;
    if !(rows.len() == 3 || rows.len() == 4) {
        return Err(field(&at, format!("{} rows, expected 3 or 4", rows.len())));
    }
    let mut m = [[0.0; 4]; 4];
    for (i, row) in rows.iter().enumerate() {
        let row = row
            .as_array()
            .filter(|r| r.len() == 4)
            .ok_or_else(|| field(format!("{at}[{i}]"), "expected a row of 4 numbers"))?;
        for (j, v) in row.iter().enumerate() {
            m[i][j] = v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                field(
                    format!("{at}[{i}][{j}]"),
                    format!("expected a finite number, got {v}"),
                )
            })?;
        }
    }
    if rows.len() == 4 && m[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(field(
            format!("{at}[3]"),
            format!("last row must be [0, 0, 0, 1], got {:?}", m[3]),
        ));
    }
    let r_gl = Matrix3::from_fn(|i, j| m[i][j]);
    let r = So3::try_from_matrix_within(&(r_gl * gl_to_cv()), ROTATION_TOLERANCE)
        .map_err(|e| field(&at, e.to_string()))?;
    Ok(Se3::from_parts(r, Vector3::new(m[0][3], m[1][3], m[2][3])))
}

/// Reads a `transforms.json` into a viewpoint set with `pixel_sigma_px` as the
/// pixel noise. Frames whose intrinsics differ are refused (a viewpoint set has
/// one camera).
///
/// ```
/// let err = nbv_scene::formats::nerfstudio::from_json_str(r#"{"w": 640, "h": 480, "frames": []}"#, 1.0)
///     .unwrap_err();
/// assert_eq!(err.to_string(), "frames: no frames");
/// ```
pub fn from_json_str(json: &str, pixel_sigma_px: f64) -> Result<ViewpointSet, SceneError> {
    let doc: Value = serde_json::from_str(json).map_err(|e| field(".", e.to_string()))?;
    let top = doc
        .as_object()
        .ok_or_else(|| field(".", "expected a transforms.json object"))?;
    let frames = top
        .get("frames")
        .and_then(Value::as_array)
        .ok_or_else(|| field("frames", "missing or not an array"))?;
    if frames.is_empty() {
        return Err(field("frames", "no frames"));
    }
    let mut camera: Option<(usize, SceneCamera)> = None;
    let mut candidates = Vec::with_capacity(frames.len());
    let mut ids = std::collections::HashMap::new();
    for (i, frame) in frames.iter().enumerate() {
        let at = format!("frames[{i}].");
        let frame = frame
            .as_object()
            .ok_or_else(|| field(format!("frames[{i}]"), "expected an object"))?;
        let json = camera_json(top, frame, &at, pixel_sigma_px)?;
        let (model, noise) = json.to_camera().map_err(|e| match camera_error(e) {
            SceneError::Field { path, reason } => field(path.replacen("camera.", &at, 1), reason),
            other => other,
        })?;
        let this = SceneCamera { model, noise };
        match &camera {
            None => camera = Some((i, this)),
            Some((first, c)) if *c != this => {
                return Err(field(
                    format!("frames[{i}]"),
                    format!(
                        "intrinsics differ from frames[{first}]'s; a viewpoint set has one camera \
                         (per-view cameras are planned for scene format version 2)"
                    ),
                ));
            }
            Some(_) => {}
        }
        let id = frame
            .get("file_path")
            .and_then(Value::as_str)
            .filter(|s| !s.trim().is_empty())
            .ok_or_else(|| {
                field(
                    format!("{at}file_path"),
                    "missing or not a non-empty string",
                )
            })?;
        if let Some(first) = ids.insert(id.to_owned(), i) {
            return Err(field(
                format!("{at}file_path"),
                format!("{id:?} is used twice (first by frames[{first}])"),
            ));
        }
        candidates.push(SceneCandidate {
            id: id.to_owned(),
            t_world_camera: pose(frame.get("transform_matrix"), &at)?,
        });
    }
    let (_, camera) = camera.ok_or_else(|| field("frames", "no frames"))?;
    Ok(ViewpointSet { camera, candidates })
}

/// Writes a viewpoint set as a `transforms.json` (`camera_model` `OPENCV`
/// with its terms, or `PINHOLE`; 4×4 camera → world matrices in OpenGL axes).
/// Reading it back gives the same set to rounding.
///
/// ```
/// # let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../../examples/scenes/demo.json"))?;
/// let set = nbv_scene::viewpoint_set::ViewpointSet { camera: scene.camera, candidates: scene.candidates.clone() };
/// let text = nbv_scene::formats::nerfstudio::to_json_string(&set)?;
/// let back = nbv_scene::formats::nerfstudio::from_json_str(&text, 1.0)?;
/// assert_eq!(back.candidates[5].id, set.candidates[5].id);
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn to_json_string(set: &ViewpointSet) -> Result<String, SceneError> {
    let k = set.camera.model.intrinsics();
    let mut top = serde_json::json!({
        "camera_model": "PINHOLE",
        "fl_x": k.fx(),
        "fl_y": k.fy(),
        "cx": k.cx() + NERFSTUDIO_PIXEL_CENTRE_OFFSET_PX,
        "cy": k.cy() + NERFSTUDIO_PIXEL_CENTRE_OFFSET_PX,
        "w": k.width(),
        "h": k.height(),
    });
    if let Distortion::BrownConrady(b) = set.camera.model.distortion() {
        top["camera_model"] = "OPENCV".into();
        for (key, v) in [
            ("k1", b.k1()),
            ("k2", b.k2()),
            ("k3", b.k3()),
            ("p1", b.p1()),
            ("p2", b.p2()),
        ] {
            top[key] = v.into();
        }
    }
    let frames: Vec<Value> = set
        .candidates
        .iter()
        .map(|c| {
            let r = c.t_world_camera.rotation_matrix() * gl_to_cv();
            let t = c.t_world_camera.translation();
            serde_json::json!({
                "file_path": c.id,
                "transform_matrix": [
                    [r[(0, 0)], r[(0, 1)], r[(0, 2)], t.x],
                    [r[(1, 0)], r[(1, 1)], r[(1, 2)], t.y],
                    [r[(2, 0)], r[(2, 1)], r[(2, 2)], t.z],
                    [0.0, 0.0, 0.0, 1.0],
                ],
            })
        })
        .collect();
    top["frames"] = Value::Array(frames);
    let mut text = serde_json::to_string_pretty(&top)
        .map_err(|e| field(".", format!("cannot serialise: {e}")))?;
    text.push('\n');
    Ok(text)
}
