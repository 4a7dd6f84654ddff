//! A BOP dataset's scene files (`scene_camera.json`, `scene_gt.json`, `camera.json`, BOP19
//! results CSV) and the whole-scene importer built on them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use camera::json::{CameraJson, IntrinsicsJson};
use camera::{Camera, ObjectPoints, PinholeIntrinsics};
use mesh::{Unit, load_mesh};
use nalgebra::{Matrix3, Vector3};
use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
use pose_belief::{FILE_ROTATION_MATRIX_TOLERANCE, PoseGaussian, Se3, So3};
use serde_json::Value;

use super::{MM_PER_M, models_info_symmetries};
use crate::SceneError;
use crate::formats::ros::PriorStd;
use crate::sampling::ModelSampling;
use crate::scene::check::{camera_error, field};
use crate::scene::{
    MeshSource, Scene, SceneCamera, SceneCandidate, SceneCost, SceneMesh, SceneObject,
};
use crate::viewpoint_set::ViewpointSet;

/// How far `cam_K` may be from a pinhole matrix `[fx 0 cx; 0 fy cy; 0 0 1]` in its fixed
/// entries (skew, bottom row): BOP writes them as exact 0 and 1.
const CAM_K_FIXED_ENTRY_TOLERANCE: f64 = 1e-9;

/// One image's entry of `scene_camera.json`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BopImageCamera {
    /// `cam_K`, row-major, pixels, OpenCV's pixel convention (centres at integers).
    pub cam_k: [f64; 9],
    /// `cam_R_w2c`/`cam_t_w2c` as `T_camera_world` in metres, when the file gives them.
    pub t_camera_world: Option<Se3>,
}

/// One annotated object instance of `scene_gt.json`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BopGroundTruth {
    /// `obj_id`.
    pub obj_id: u32,
    /// `cam_R_m2c`/`cam_t_m2c`: the model's pose in the camera, metres.
    pub t_camera_object: Se3,
}

/// One line of a BOP19 results file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BopEstimate {
    /// `scene_id`.
    pub scene_id: u32,
    /// `im_id`.
    pub im_id: u32,
    /// `obj_id`.
    pub obj_id: u32,
    /// `score` (higher is more confident).
    pub score: f64,
    /// `R`, `t`: model → camera, metres.
    pub t_camera_object: Se3,
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// `n` finite numbers at `at` (`None`: the key is missing).
fn numbers(v: Option<&Value>, n: usize, at: &str) -> Result<Vec<f64>, SceneError> {
    let v = v.ok_or_else(|| field(at, "missing key"))?;
    let list = v
        .as_array()
        .ok_or_else(|| field(at, format!("expected {n} numbers, got {}", kind(v))))?;
    if list.len() != n {
        return Err(field(
            at,
            format!("expected {n} numbers, got {}", list.len()),
        ));
    }
    list.iter()
        .enumerate()
        .map(|(i, x)| {
            x.as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| field(format!("{at}[{i}]"), format!("not a number: {x}")))
        })
        .collect()
}

/// A BOP rotation (9 numbers, row-major) and translation (3 numbers, mm) as a transform in
/// metres; the rotation must be orthonormal to [`FILE_ROTATION_MATRIX_TOLERANCE`] and is
/// re-orthonormalised.
fn rigid_mm(
    r: Option<&Value>,
    t: Option<&Value>,
    at_r: &str,
    at_t: &str,
) -> Result<Se3, SceneError> {
    let r = numbers(r, 9, at_r)?;
    let t = numbers(t, 3, at_t)?;
    rotation_translation(&r, &t, at_r)
}

fn rotation_translation(r: &[f64], t_mm: &[f64], at_r: &str) -> Result<Se3, SceneError> {
    let m = Matrix3::from_fn(|i, j| r[3 * i + j]);
    let rotation = So3::try_from_matrix_within(&m, FILE_ROTATION_MATRIX_TOLERANCE)
        .map_err(|e| field(at_r, e.to_string()))?;
    Ok(Se3::from_parts(
        rotation,
        Vector3::new(t_mm[0], t_mm[1], t_mm[2]) / MM_PER_M,
    ))
}

fn parse_json(text: &str, file: &str) -> Result<BTreeMap<u32, Value>, SceneError> {
    let doc: Value =
        serde_json::from_str(text).map_err(|e| field(file, format!("not JSON: {e}")))?;
    let Value::Object(map) = doc else {
        return Err(field(
            file,
            format!("expected an object keyed by image id, got {}", kind(&doc)),
        ));
    };
    let mut out = BTreeMap::new();
    for (key, value) in map {
        let id: u32 = key.parse().map_err(|_| {
            field(
                format!("{file}: {key:?}"),
                "not an image id (BOP keys images by their integer id)",
            )
        })?;
        out.insert(id, value);
    }
    Ok(out)
}

/// Parses a `scene_camera.json` (`file` names it in errors): each image's `cam_K` and, when
/// given, `cam_R_w2c`/`cam_t_w2c` (both or neither). Other keys (`depth_scale`,
/// `view_level`) are not read; a BOP24 `cam_model` in place of `cam_K` is refused.
///
/// ```
/// let text = r#"{"0": {"cam_K": [600, 0, 320, 0, 600, 240, 0, 0, 1], "depth_scale": 0.1,
///                      "cam_R_w2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_w2c": [0, 0, 700]}}"#;
/// let cams = nbv_scene::formats::bop::read_scene_camera(text, "scene_camera.json")?;
/// let t_camera_world = cams[&0].t_camera_world.ok_or("no pose")?;
/// approx::assert_relative_eq!(t_camera_world.translation().z, 0.7); // mm → m
/// let short = text.replace("0, 0, 700", "0, 700");
/// let err = nbv_scene::formats::bop::read_scene_camera(&short, "scene_camera.json").unwrap_err();
/// assert_eq!(err.to_string(), "scene_camera.json: \"0\".cam_t_w2c: expected 3 numbers, got 2");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_scene_camera(
    text: &str,
    file: &str,
) -> Result<BTreeMap<u32, BopImageCamera>, SceneError> {
    let mut out = BTreeMap::new();
    for (id, entry) in parse_json(text, file)? {
        let at = format!("{file}: \"{id}\"");
        if entry.get("cam_K").is_none() && entry.get("cam_model").is_some() {
            return Err(field(
                format!("{at}.cam_model"),
                "BOP24 camera models are not read; give a pinhole cam_K",
            ));
        }
        let k = numbers(entry.get("cam_K"), 9, &format!("{at}.cam_K"))?;
        let t_camera_world = match (entry.get("cam_R_w2c"), entry.get("cam_t_w2c")) {
            (None, None) => None,
            (r, t) => Some(rigid_mm(
                r,
                t,
                &format!("{at}.cam_R_w2c"),
                &format!("{at}.cam_t_w2c"),
            )?),
        };
        let mut cam_k = [0.0; 9];
        cam_k.copy_from_slice(&k);
        out.insert(
            id,
            BopImageCamera {
                cam_k,
                t_camera_world,
            },
        );
    }
    Ok(out)
}

/// Parses a `scene_gt.json`: each image's annotated instances, in file order.
///
/// ```
/// let text = r#"{"3": [{"obj_id": 2, "cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": [0, 0, 550]}]}"#;
/// let gt = nbv_scene::formats::bop::read_scene_gt(text, "scene_gt.json")?;
/// assert_eq!(gt[&3][0].obj_id, 2);
/// approx::assert_relative_eq!(gt[&3][0].t_camera_object.translation().z, 0.55);
/// let bad = text.replace("0, 0, 0, 1, 0, 0, 0, 1]", "0, 0, 0, 1, 0, 0, 0]");
/// let err = nbv_scene::formats::bop::read_scene_gt(&bad, "scene_gt.json").unwrap_err();
/// assert_eq!(err.to_string(), "scene_gt.json: \"3\"[0].cam_R_m2c: expected 9 numbers, got 8");
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn read_scene_gt(
    text: &str,
    file: &str,
) -> Result<BTreeMap<u32, Vec<BopGroundTruth>>, SceneError> {
    let mut out = BTreeMap::new();
    for (id, entry) in parse_json(text, file)? {
        let at = format!("{file}: \"{id}\"");
        let list = entry.as_array().ok_or_else(|| {
            field(
                &at,
                format!(
                    "expected a list of annotated instances, got {}",
                    kind(&entry)
                ),
            )
        })?;
        let mut instances = Vec::with_capacity(list.len());
        for (i, inst) in list.iter().enumerate() {
            let here = format!("{at}[{i}]");
            let obj_id = match inst.get("obj_id") {
                None => return Err(field(format!("{here}.obj_id"), "missing key")),
                Some(v) => v
                    .as_u64()
                    .and_then(|v| u32::try_from(v).ok())
                    .ok_or_else(|| {
                        field(
                            format!("{here}.obj_id"),
                            format!("expected an object id, got {v}"),
                        )
                    })?,
            };
            let t_camera_object = rigid_mm(
                inst.get("cam_R_m2c"),
                inst.get("cam_t_m2c"),
                &format!("{here}.cam_R_m2c"),
                &format!("{here}.cam_t_m2c"),
            )?;
            instances.push(BopGroundTruth {
                obj_id,
                t_camera_object,
            });
        }
        out.insert(id, instances);
    }
    Ok(out)
}

/// The image size (`width`, `height`) of a dataset's `camera.json` (or `camera_TYPE.json`).
///
/// ```
/// let size = nbv_scene::formats::bop::read_camera_size(r#"{"fx": 600, "width": 640, "height": 480}"#, "camera.json")?;
/// assert_eq!(size, (640, 480));
/// let err = nbv_scene::formats::bop::read_camera_size(r#"{"width": 640}"#, "camera.json").unwrap_err();
/// assert_eq!(err.to_string(), "camera.json: height: missing key");
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn read_camera_size(text: &str, file: &str) -> Result<(u32, u32), SceneError> {
    let doc: Value =
        serde_json::from_str(text).map_err(|e| field(file, format!("not JSON: {e}")))?;
    let size = |key: &str| -> Result<u32, SceneError> {
        let at = format!("{file}: {key}");
        let v = doc.get(key).ok_or_else(|| field(&at, "missing key"))?;
        v.as_u64()
            .and_then(|v| u32::try_from(v).ok())
            .filter(|&v| v > 0)
            .ok_or_else(|| {
                field(
                    &at,
                    format!("expected a positive whole number of pixels, got {v}"),
                )
            })
    };
    Ok((size("width")?, size("height")?))
}

/// Parses a BOP19 results file, `scene_id,im_id,obj_id,score,R,t,time` (a header line
/// optional; `R` 9 numbers row-major and `t` 3 numbers in mm, space-separated, model →
/// camera). Errors name the line: `results.csv:3: R: expected 9 numbers, got 8`.
///
/// ```
/// let csv = "scene_id,im_id,obj_id,score,R,t,time\n1,0,2,0.9,1 0 0 0 1 0 0 0 1,5 0 550,-1\n";
/// let ests = nbv_scene::formats::bop::read_results_csv(csv, "results.csv")?;
/// assert_eq!((ests[0].scene_id, ests[0].im_id, ests[0].obj_id), (1, 0, 2));
/// approx::assert_relative_eq!(ests[0].t_camera_object.translation().x, 0.005);
/// let err = nbv_scene::formats::bop::read_results_csv("1,0,2,0.9,1 0 0,5 0 550,-1", "results.csv").unwrap_err();
/// assert_eq!(err.to_string(), "results.csv:1: R: expected 9 numbers, got 3");
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn read_results_csv(text: &str, file: &str) -> Result<Vec<BopEstimate>, SceneError> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        let at = format!("{file}:{}", n + 1);
        if line.is_empty() || (n == 0 && line.starts_with("scene_id")) {
            continue;
        }
        let cols: Vec<&str> = line.split(',').collect();
        if cols.len() != 7 {
            return Err(field(
                at,
                format!(
                    "expected 7 comma-separated columns (scene_id,im_id,obj_id,score,R,t,time), got {}",
                    cols.len()
                ),
            ));
        }
        let id = |i: usize, name: &str| -> Result<u32, SceneError> {
            cols[i].trim().parse().map_err(|_| {
                field(
                    format!("{at}: {name}"),
                    format!("not a whole number: {:?}", cols[i]),
                )
            })
        };
        let list = |i: usize, name: &str, count: usize| -> Result<Vec<f64>, SceneError> {
            let here = format!("{at}: {name}");
            let values = cols[i]
                .split_whitespace()
                .map(|t| {
                    t.parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| field(&here, format!("not a number: {t:?}")))
                })
                .collect::<Result<Vec<f64>, _>>()?;
            if values.len() != count {
                return Err(field(
                    here,
                    format!("expected {count} numbers, got {}", values.len()),
                ));
            }
            Ok(values)
        };
        let score = list(3, "score", 1)?[0];
        let r = list(4, "R", 9)?;
        let t = list(5, "t", 3)?;
        out.push(BopEstimate {
            scene_id: id(0, "scene_id")?,
            im_id: id(1, "im_id")?,
            obj_id: id(2, "obj_id")?,
            score,
            t_camera_object: rotation_translation(&r, &t, &format!("{at}: R"))?,
        });
    }
    Ok(out)
}

/// The camera of a `cam_K` (pixel centres at integers, as OpenCV: no shift) with the image
/// size and pixel noise; `at` names the entry.
fn camera_from_k(
    k: &[f64; 9],
    (width, height): (u32, u32),
    pixel_sigma_px: f64,
    at: &str,
) -> Result<SceneCamera, SceneError> {
    for (i, want) in [(1, 0.0), (3, 0.0), (6, 0.0), (7, 0.0), (8, 1.0)] {
        if (k[i] - want).abs() > CAM_K_FIXED_ENTRY_TOLERANCE {
            return Err(field(
                format!("{at}[{i}]"),
                format!(
                    "expected {want} (a pinhole K = [fx 0 cx; 0 fy cy; 0 0 1], no skew), got {}",
                    k[i]
                ),
            ));
        }
    }
    let json = CameraJson {
        intrinsics: IntrinsicsJson {
            fx: k[0],
            fy: k[4],
            cx: k[2],
            cy: k[5],
            width,
            height,
        },
        pixel_sigma: pixel_sigma_px,
        near: None,
        distortion: None,
    };
    let (model, noise) = json.to_camera().map_err(camera_error)?;
    Ok(SceneCamera { model, noise })
}

/// Where the belief's covariance comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BopCovariance {
    /// Isotropic standard deviations (`--prior-std MM,DEG`).
    PriorStd(PriorStd),
    /// σ²(HᵀH)⁻¹ of the current image's view at the belief mean, from the sampled model
    /// points it sees (no self-occlusion), with the camera's pixel noise σ.
    Laplace,
}

/// What `nbv import bop` reads: a dataset folder and the (scene, image, object) to import.
#[derive(Debug, Clone, PartialEq)]
pub struct BopImport {
    /// The dataset's root (holding `camera.json`, `models/`, the splits).
    pub dataset: PathBuf,
    /// The split folder's name, `test`, `val`, `test_primesense`, ...
    pub split: String,
    /// `CAMTYPE` of a multi-sensor dataset: reads `camera_CAMTYPE.json`,
    /// `scene_camera_CAMTYPE.json`, `scene_gt_CAMTYPE.json` (`None`: the plain names).
    pub camera_type: Option<String>,
    /// The scene id (folder `<split>/<scene:06d>`).
    pub scene_id: u32,
    /// The current image's id.
    pub image_id: u32,
    /// The object's id (`models/obj_<id:06d>.ply`).
    pub obj_id: u32,
    /// A BOP19 results file whose highest-scored estimate of (scene, image, object) is the
    /// belief mean (`None`: the ground truth).
    pub estimate: Option<PathBuf>,
    /// With `estimate`: every estimate of (scene, image, object) becomes a competing
    /// hypothesis (`object.hypotheses`), weighted by its score (equally when every score
    /// is 0), each with the covariance `covariance` gives at its own mean.
    pub hypotheses: bool,
    /// The belief's covariance.
    pub covariance: BopCovariance,
    /// How model points are sampled from the model (the scene's `object.sample`).
    pub sampling: ModelSampling,
    /// Pixel noise of the scene's camera, px (BOP has none).
    pub pixel_sigma_px: f64,
}

/// Where the candidates' poses came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BopWorldFrame {
    /// `cam_R_w2c`/`cam_t_w2c` of `scene_camera.json`: BOP's world frame.
    SceneCamera,
    /// The ground truth of the object: the object's frame is the world, the object at
    /// the identity.
    ObjectGroundTruth,
}

/// An imported scene and what the importer chose, for the user to see.
#[derive(Debug, Clone, PartialEq)]
pub struct BopScene {
    /// The scene (version 2: `object.mesh` and `object.sample`, `object.symmetries`).
    pub scene: Scene,
    /// Where the camera poses came from.
    pub world_frame: BopWorldFrame,
    /// The score of the estimate used as the belief mean (`None`: the ground truth).
    pub estimate_score: Option<f64>,
    /// Notes for stderr: images left out, a camera that differs, ...
    pub notes: Vec<String>,
}

fn read(path: &Path) -> Result<String, SceneError> {
    std::fs::read_to_string(path).map_err(|e| {
        field(
            path.display().to_string(),
            format!("cannot read the file: {e}"),
        )
    })
}

/// Reads a BOP dataset's (scene, image, object) into a whole scene:
///
/// - the model `models/obj_<O:06d>.ply` in mm, referenced by its absolute path as
///   `object.mesh` with `object.sample` = `sampling`, and `models/models_info.json`'s
///   symmetries as `object.symmetries`;
/// - the camera from image I's `cam_K` (OpenCV's pixel convention, no shift) and the size
///   from `camera.json`; other images whose `cam_K` differs are noted (one camera per
///   scene);
/// - the current view image I, the candidates the scene's other images (ids `%06d`), poses
///   from `cam_R_w2c`/`cam_t_w2c` when every image has them, else from the object's ground
///   truth with the object frame as world (`T_world_camera = T_camera_object⁻¹`);
/// - the belief mean from the highest-scored estimate for (S, I, O) in `estimate`, or the
///   ground truth, mapped to the world through image I's camera pose; the covariance from
///   `covariance`.
///
/// Errors name the file and key: a missing file, key, image or object, a matrix of the
/// wrong length, a rotation not orthonormal to 1e-6.
///
/// ```
/// use nbv_scene::formats::bop::{BopCovariance, BopImport, BopWorldFrame, import_scene};
/// use nbv_scene::formats::ros::PriorStd;
/// use nbv_scene::scene::{ModelSampling, SamplingMethod};
/// // The test fixture: image 0 of scene 1 looks at the box (object 2) from 700 mm along +x.
/// let dataset = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bop");
/// let imported = import_scene(&BopImport {
///     dataset, split: "test".into(), camera_type: None,
///     scene_id: 1, image_id: 0, obj_id: 2, estimate: None, hypotheses: false,
///     covariance: BopCovariance::PriorStd(PriorStd { translation_m: 0.005, rotation_rad: 0.035 }),
///     sampling: ModelSampling { count: 100, seed: 0, method: SamplingMethod::Even },
///     pixel_sigma_px: 1.0,
/// })?;
/// assert_eq!(imported.world_frame, BopWorldFrame::SceneCamera);
/// let scene = &imported.scene;
/// approx::assert_relative_eq!(scene.current_view.ok_or("no current view")?.translation().x, 0.7, epsilon = 1e-12);
/// approx::assert_relative_eq!(scene.object.belief.mean().translation().x, 0.15, epsilon = 1e-9);
/// assert_eq!(scene.candidates[0].id, "000001");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn import_scene(args: &BopImport) -> Result<BopScene, SceneError> {
    let suffix = args
        .camera_type
        .as_ref()
        .map_or(String::new(), |t| format!("_{t}"));
    let scene_dir = args
        .dataset
        .join(&args.split)
        .join(format!("{:06}", args.scene_id));
    let camera_path = args.dataset.join(format!("camera{suffix}.json"));
    let scene_camera_path = scene_dir.join(format!("scene_camera{suffix}.json"));
    let scene_gt_path = scene_dir.join(format!("scene_gt{suffix}.json"));
    let models_dir = args.dataset.join("models");
    let model_path = models_dir.join(format!("obj_{:06}.ply", args.obj_id));
    let info_path = models_dir.join("models_info.json");
    let name = |p: &Path| p.display().to_string();

    // The object first: an unknown id is the likeliest slip, and says so plainly.
    let symmetries = models_info_symmetries(&info_path, args.obj_id)?;
    if !model_path.is_file() {
        return Err(field(
            name(&model_path),
            format!("no model for object {} (cannot read the file)", args.obj_id),
        ));
    }
    let size = read_camera_size(
        &read(&camera_path).map_err(|e| with_camera_types(e, &args.dataset, &camera_path))?,
        &name(&camera_path),
    )?;
    let cameras = read_scene_camera(&read(&scene_camera_path)?, &name(&scene_camera_path))?;
    let image = cameras.get(&args.image_id).ok_or_else(|| {
        field(
            name(&scene_camera_path),
            format!(
                "no image {} (images: {})",
                args.image_id,
                id_list(cameras.keys())
            ),
        )
    })?;
    let camera = camera_from_k(
        &image.cam_k,
        size,
        args.pixel_sigma_px,
        &format!("{}: \"{}\".cam_K", name(&scene_camera_path), args.image_id),
    )?;
    let mut notes = Vec::new();
    let differing: Vec<u32> = cameras
        .iter()
        .filter(|(_, c)| c.cam_k != image.cam_k)
        .map(|(&id, _)| id)
        .collect();
    if !differing.is_empty() {
        notes.push(format!(
            "images {} have a cam_K other than image {}'s; the scene uses image {}'s for every view",
            id_list(differing.iter()),
            args.image_id,
            args.image_id
        ));
    }

    // Ground truth is needed for the world frame without cam_R_w2c, and for the mean
    // without an estimate; read it only then, so a test split without it still imports.
    let with_world = cameras
        .values()
        .filter(|c| c.t_camera_world.is_some())
        .count();
    let world_frame = if with_world == cameras.len() {
        BopWorldFrame::SceneCamera
    } else if with_world == 0 {
        BopWorldFrame::ObjectGroundTruth
    } else {
        let missing = cameras
            .iter()
            .find(|(_, c)| c.t_camera_world.is_none())
            .map_or(0, |(&id, _)| id);
        return Err(field(
            format!("{}: \"{missing}\".cam_R_w2c", name(&scene_camera_path)),
            "missing key (other images give cam_R_w2c and cam_t_w2c; give them for every image or none)",
        ));
    };
    let gt = if world_frame == BopWorldFrame::ObjectGroundTruth || args.estimate.is_none() {
        Some(read_scene_gt(
            &read(&scene_gt_path)?,
            &name(&scene_gt_path),
        )?)
    } else {
        None
    };
    let gt_of = |im_id: u32| -> Option<Se3> {
        gt.as_ref()?
            .get(&im_id)?
            .iter()
            .find(|g| g.obj_id == args.obj_id)
            .map(|g| g.t_camera_object)
    };
    let t_world_camera_of = |im_id: u32, c: &BopImageCamera| -> Option<Se3> {
        match world_frame {
            BopWorldFrame::SceneCamera => c.t_camera_world.map(|t| t.inverse()),
            BopWorldFrame::ObjectGroundTruth => gt_of(im_id).map(|t| t.inverse()),
        }
    };
    let no_gt = |im_id: u32| {
        field(
            format!("{}: \"{im_id}\"", name(&scene_gt_path)),
            format!("no instance of object {} in image {im_id}", args.obj_id),
        )
    };
    let t_world_current =
        t_world_camera_of(args.image_id, image).ok_or_else(|| no_gt(args.image_id))?;
    let mut candidates = Vec::new();
    let mut left_out = Vec::new();
    for (&id, c) in &cameras {
        if id == args.image_id {
            continue;
        }
        match t_world_camera_of(id, c) {
            Some(t_world_camera) => candidates.push(SceneCandidate {
                id: format!("{id:06}"),
                t_world_camera,
            }),
            None => left_out.push(id),
        }
    }
    if !left_out.is_empty() {
        notes.push(format!(
            "images {} are left out: object {} is not annotated in them (their pose in the object's frame is unknown)",
            id_list(left_out.iter()),
            args.obj_id
        ));
    }
    if candidates.is_empty() {
        return Err(field(
            name(&scene_camera_path),
            format!(
                "no candidate views: the scene has no image other than {}",
                args.image_id
            ),
        ));
    }

    if args.hypotheses && args.estimate.is_none() {
        return Err(field(
            "hypotheses",
            "competing hypotheses come from a results file's estimates: give one",
        ));
    }
    // (T_camera_object, score) of each estimate used, the highest-scored first.
    let estimates: Vec<(Se3, f64)> = match &args.estimate {
        Some(path) => {
            let mut all: Vec<BopEstimate> = read_results_csv(&read(path)?, &name(path))?
                .into_iter()
                .filter(|e| {
                    (e.scene_id, e.im_id, e.obj_id) == (args.scene_id, args.image_id, args.obj_id)
                })
                .collect();
            if all.is_empty() {
                return Err(field(
                    name(path),
                    format!(
                        "no estimate for scene {}, image {}, object {}",
                        args.scene_id, args.image_id, args.obj_id
                    ),
                ));
            }
            // Stable: equal scores keep the file's order.
            all.sort_by(|a, b| b.score.total_cmp(&a.score));
            if args.hypotheses {
                if let Some(e) = all
                    .iter()
                    .find(|e| !(e.score.is_finite() && e.score >= 0.0))
                {
                    return Err(field(
                        name(path),
                        format!(
                            "estimate of score {} for scene {}, image {}, object {}: a hypothesis's \
                             weight is its score, which must be finite and non-negative",
                            e.score, args.scene_id, args.image_id, args.obj_id
                        ),
                    ));
                }
            } else {
                all.truncate(1);
            }
            all.iter().map(|e| (e.t_camera_object, e.score)).collect()
        }
        None => vec![(
            gt_of(args.image_id).ok_or_else(|| no_gt(args.image_id))?,
            f64::NAN,
        )],
    };
    let estimate_score = args.estimate.as_ref().map(|_| estimates[0].1);
    let mean = t_world_current.compose(&estimates[0].0);

    let resolved = std::fs::canonicalize(&model_path)
        .map_err(|e| field(name(&model_path), format!("cannot resolve the path: {e}")))?;
    let loaded = load_mesh(&resolved, Unit::Millimetre)?;
    for warning in &loaded.report.warnings {
        notes.push(format!("{}: {warning}", name(&model_path)));
    }
    let (points_object, normals_object) = args.sampling.sample(&loaded.mesh);
    let belief_at = |mean: Se3| {
        let covariance = match args.covariance {
            BopCovariance::PriorStd(prior) => prior.covariance(),
            BopCovariance::Laplace => laplace_covariance(
                &camera,
                &t_world_current,
                &mean,
                &points_object,
                &normals_object,
            )?,
        };
        PoseGaussian::try_new(mean, covariance)
            .map_err(|e| field("object.covariance", e.to_string()))
    };
    let belief = belief_at(mean)?;
    let hypotheses = if args.hypotheses {
        let all_zero = estimates.iter().all(|(_, score)| *score == 0.0);
        let set = estimates
            .iter()
            .map(|(t_camera_object, score)| {
                Ok(PoseHypothesis {
                    weight: if all_zero { 1.0 } else { *score },
                    belief: belief_at(t_world_current.compose(t_camera_object))?,
                })
            })
            .collect::<Result<Vec<_>, SceneError>>()?;
        notes.push(format!(
            "{} estimates as competing hypotheses, weighted by {}",
            set.len(),
            if all_zero {
                "nothing (every score is 0: equally)"
            } else {
                "score"
            }
        ));
        Some(PoseHypotheses::try_new(set).map_err(|e| field("object.hypotheses", e.to_string()))?)
    } else {
        None
    };
    let scene = Scene {
        camera,
        object: SceneObject {
            belief,
            hypotheses,
            points_object,
            normals_object: Some(normals_object),
            symmetries,
            mesh: Some(SceneMesh {
                source: MeshSource::File {
                    path: resolved.display().to_string(),
                    resolved,
                },
                unit: Unit::Millimetre,
                loaded: Arc::new(loaded),
            }),
            sample: Some(args.sampling),
        },
        current_view: Some(t_world_current),
        candidates,
        lambda: 0.0,
        cost: SceneCost::default(),
        occluders: Vec::new(),
        self_occlusion: None,
    };
    scene.validate()?;
    Ok(BopScene {
        scene,
        world_frame,
        estimate_score,
        notes,
    })
}

fn laplace_covariance(
    camera: &SceneCamera,
    t_world_camera: &Se3,
    t_world_object: &Se3,
    points_object: &[nalgebra::Point3<f64>],
    normals_object: &[Vector3<f64>],
) -> Result<pose_belief::Matrix6<f64>, SceneError> {
    let points = ObjectPoints::try_new(points_object, Some(normals_object))
        .map_err(|e| field("object.sample", e.to_string()))?;
    let model: &Camera = &camera.model;
    let b = nbv_active::estimate::laplace_belief(
        model,
        t_world_camera,
        t_world_object,
        &points,
        camera.noise.sigma_px(),
    )
    .map_err(|e| {
        field(
            "--prior laplace",
            format!("the current image's view gives no covariance: {e}"),
        )
    })?;
    Ok(*b.covariance())
}

/// A missing `camera.json` in a multi-sensor dataset: name the `camera_TYPE.json` files
/// there are, for `--camera-type`.
fn with_camera_types(err: SceneError, dataset: &Path, camera_path: &Path) -> SceneError {
    let mut types: Vec<String> = std::fs::read_dir(dataset)
        .into_iter()
        .flatten()
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            Some(
                name.strip_prefix("camera_")?
                    .strip_suffix(".json")?
                    .to_owned(),
            )
        })
        .collect();
    if types.is_empty() || camera_path.is_file() {
        return err;
    }
    types.sort();
    match err {
        SceneError::Field { path, reason } => field(
            path,
            format!(
                "{reason} (the dataset has cameras {}: choose one with --camera-type)",
                types.join(", ")
            ),
        ),
        other => other,
    }
}

fn id_list<'a>(ids: impl Iterator<Item = &'a u32>) -> String {
    let ids: Vec<String> = ids.map(ToString::to_string).collect();
    if ids.is_empty() {
        "none".to_owned()
    } else {
        ids.join(", ")
    }
}

/// Whether every candidate id is a whole number (such as `000003`), and the keys a
/// `scene_camera.json` gets: those numbers when they are all whole and distinct, else
/// 0, 1, 2, … in candidate order.
fn image_ids(set: &ViewpointSet) -> (Vec<u32>, bool) {
    let parsed: Option<Vec<u32>> = set.candidates.iter().map(|c| c.id.parse().ok()).collect();
    if let Some(ids) = parsed {
        let mut sorted = ids.clone();
        sorted.sort_unstable();
        sorted.dedup();
        if sorted.len() == ids.len() {
            return (ids, false);
        }
    }
    ((0..set.candidates.len() as u32).collect(), true)
}

/// Writes a viewpoint set's views as a BOP `scene_camera.json`: per view `cam_K` (the
/// camera's, OpenCV's pixel convention, no shift), `cam_R_w2c` (row-major) and `cam_t_w2c`
/// (mm), in the BOP toolkit's layout (one image per line, keys sorted). Keys are the
/// candidate ids when every id is a whole number (`000003` → `"3"`) and no two are the
/// same number; otherwise every view is numbered 0, 1, 2, … in candidate order, and the
/// second value is `true`. Distortion cannot be written (`cam_K` is a pinhole) and is an
/// error. Numbers are Rust's shortest round-trip form, so reading back is exact up to the
/// mm ↔ m scaling and the quaternion ↔ matrix conversion (about 1e-16).
///
/// ```
/// # let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../../../examples/scenes/demo.json"))?;
/// let set = nbv_scene::viewpoint_set::ViewpointSet { camera: scene.camera, candidates: scene.candidates.clone() };
/// let (text, renumbered) = nbv_scene::formats::bop::scene_camera_to_json_string(&set)?;
/// assert!(renumbered); // the demo's ids are "v000", ...
/// let back = nbv_scene::formats::bop::read_scene_camera(&text, "scene_camera.json")?;
/// assert_eq!(back.len(), set.candidates.len());
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn scene_camera_to_json_string(set: &ViewpointSet) -> Result<(String, bool), SceneError> {
    let model = &set.camera.model;
    if model.distortion() != &camera::Distortion::None {
        return Err(field(
            "camera.distortion",
            "BOP's cam_K is a pinhole matrix; a camera with distortion cannot be written",
        ));
    }
    let k: &PinholeIntrinsics = model.intrinsics();
    let cam_k = [k.fx(), 0.0, k.cx(), 0.0, k.fy(), k.cy(), 0.0, 0.0, 1.0];
    let (ids, renumbered) = image_ids(set);
    let mut entries: Vec<(u32, String)> = set
        .candidates
        .iter()
        .zip(&ids)
        .map(|(c, &id)| {
            let t_camera_world = c.t_world_camera.inverse();
            let r = t_camera_world.rotation_matrix();
            let r: Vec<f64> = (0..9).map(|i| r[(i / 3, i % 3)]).collect();
            let t = t_camera_world.translation() * MM_PER_M;
            let list = |v: &[f64]| {
                v.iter()
                    .map(|x| format!("{x:?}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            (
                id,
                format!(
                    "  \"{id}\": {{\"cam_K\": [{}], \"cam_R_w2c\": [{}], \"cam_t_w2c\": [{}]}}",
                    list(&cam_k),
                    list(&r),
                    list(t.as_slice())
                ),
            )
        })
        .collect();
    entries.sort_by_key(|(id, _)| *id);
    let body: Vec<String> = entries.into_iter().map(|(_, line)| line).collect();
    Ok((format!("{{\n{}\n}}\n", body.join(",\n")), renumbered))
}

/// The views of a `scene_camera.json` with `cam_R_w2c`/`cam_t_w2c` as a viewpoint set
/// (ids `%06d`, in image-id order), with the image size and pixel noise given (BOP keeps
/// the size in `camera.json`); the inverse of [`scene_camera_to_json_string`]. Every image
/// must have the same `cam_K` and a pose.
///
/// ```
/// let text = r#"{"3": {"cam_K": [600, 0, 320, 0, 600, 240, 0, 0, 1],
///                      "cam_R_w2c": [0, 1, 0, 0, 0, -1, -1, 0, 0], "cam_t_w2c": [0, 0, 1000]}}"#;
/// let set = nbv_scene::formats::bop::scene_camera_to_viewpoint_set(text, "scene_camera.json", (640, 480), 1.0)?;
/// assert_eq!(set.candidates[0].id, "000003");
/// // The camera 1 m along +x, looking at the origin.
/// approx::assert_relative_eq!(set.candidates[0].t_world_camera.translation().x, 1.0);
/// # Ok::<(), nbv_scene::SceneError>(())
/// ```
pub fn scene_camera_to_viewpoint_set(
    text: &str,
    file: &str,
    size: (u32, u32),
    pixel_sigma_px: f64,
) -> Result<ViewpointSet, SceneError> {
    let cameras = read_scene_camera(text, file)?;
    let (&first_id, first) = cameras
        .iter()
        .next()
        .ok_or_else(|| field(file, "no images"))?;
    let camera = camera_from_k(
        &first.cam_k,
        size,
        pixel_sigma_px,
        &format!("{file}: \"{first_id}\".cam_K"),
    )?;
    let mut candidates = Vec::with_capacity(cameras.len());
    for (&id, c) in &cameras {
        if c.cam_k != first.cam_k {
            return Err(field(
                format!("{file}: \"{id}\".cam_K"),
                format!("differs from image {first_id}'s; a viewpoint set has one camera"),
            ));
        }
        let t_camera_world = c
            .t_camera_world
            .ok_or_else(|| field(format!("{file}: \"{id}\".cam_R_w2c"), "missing key"))?;
        candidates.push(SceneCandidate {
            id: format!("{id:06}"),
            t_world_camera: t_camera_world.inverse(),
        });
    }
    Ok(ViewpointSet { camera, candidates })
}
