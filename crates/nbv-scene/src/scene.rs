//! Scene documents (format version 1): reading, validating and writing.
//!
//! A scene is everything needed to rank candidate views: the camera, the
//! object's model points and Gaussian pose belief, the candidate camera poses,
//! the current camera pose and the cost trade-off. The format is specified in
//! `docs/scene-format.md` (JSON Schema: `docs/scene.schema.json`).
//!
//! Reading is two-stage. serde (with `serde_path_to_error`) checks the shape
//! and types of the document and rejects unknown fields; then the semantic
//! checks (positive focal lengths, unit quaternions, an SPD covariance, unique
//! ids, ...) run. Both stages report the offending field as a path such as
//! `candidates[17].pose.quaternion`, carried by [`SceneError::Field`].
//!
//! Every pose is `T_world_X` (maps X-frame coordinates to world).
//!
//! ```
//! use nbv_scene::scene::Scene;
//! use approx::assert_relative_eq;
//!
//! let json = r#"{
//!   "version": 1,
//!   "camera": {"intrinsics": {"fx": 600, "fy": 600, "cx": 320, "cy": 240,
//!                             "width": 640, "height": 480},
//!              "pixel_sigma": 1.0},
//!   "object": {
//!     "pose": {"translation": [0, 0, 0.6], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}},
//!     "covariance": [[1e-4,0,0,0,0,0],[0,1e-4,0,0,0,0],[0,0,1e-4,0,0,0],
//!                    [0,0,0,1e-3,0,0],[0,0,0,0,1e-3,0],[0,0,0,0,0,1e-3]],
//!     "points": [[0.01, 0.02, 0.03]]
//!   },
//!   "candidates": [{"id": "v000", "pose": {"translation": [0, 0, 0],
//!                   "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}}]
//! }"#;
//! let scene = Scene::from_json_str(json)?;
//! assert_relative_eq!(scene.camera.near_m, nbv_scene::scene::DEFAULT_NEAR_M);
//! assert_relative_eq!(scene.object.belief.mean().translation().z, 0.6);
//! assert_eq!(scene.candidates[0].id, "v000");
//!
//! // A mistake is reported with its path.
//! let bad = json.replace("\"fx\": 600", "\"fx\": -600");
//! let err = Scene::from_json_str(&bad).unwrap_err();
//! assert_eq!(err.to_string(), "camera.intrinsics.fx: must be positive, got -600");
//! # Ok::<(), nbv_scene::SceneError>(())
//! ```

mod check;
mod diagnose;

pub(crate) use check::pose as check_pose;
mod file;
mod to_problem;
mod write;

use std::io::Read;

use nalgebra::{Point3, Vector3};
use pose_belief::serde_types::{PoseJson, matrix6_to_json};
use pose_belief::{PoseGaussian, Se3};

use crate::SceneError;
use file::{
    CameraFile, CandidateFile, CostFile, DistortionFile, IntrinsicsFile, ObjectFile, SceneFile,
};

/// The scene format version this build reads and writes.
pub const SCENE_FORMAT_VERSION: u32 = 1;

/// `camera.near` when absent, metres: points must lie deeper than this to be
/// seen. One centimetre is closer than any real camera focuses, so the default
/// only removes points at or behind the camera centre.
pub const DEFAULT_NEAR_M: f64 = 0.01;

/// `cost.translation_weight` when absent (cost per metre travelled): the ranking
/// core's default, so a scene without a `cost` object costs views as code does.
pub use nbv::cost::DEFAULT_TRANSLATION_WEIGHT;

/// `cost.rotation_weight` when absent (cost per radian turned).
pub use nbv::cost::DEFAULT_ROTATION_WEIGHT;

/// Normals shorter than this cannot be normalised and are rejected.
pub const MIN_NORMAL_NORM: f64 = 1e-12;

/// A validated scene. Build one with [`Scene::from_json_str`] or
/// [`Scene::from_reader`], or fill the fields and call [`Scene::validate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The camera used at every candidate view.
    pub camera: SceneCamera,
    /// The object: model points and pose belief.
    pub object: SceneObject,
    /// `T_world_camera` of the camera now; `None` makes every cost 0.
    pub current_view: Option<Se3>,
    /// Candidate views, in file order, ids unique.
    pub candidates: Vec<SceneCandidate>,
    /// Trade-off: score = gain − lambda · cost (nats per cost unit), ≥ 0.
    pub lambda: f64,
    /// Weights of the motion cost.
    pub cost: SceneCost,
}

/// The camera: pinhole intrinsics, optional distortion, pixel noise, near plane.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneCamera {
    /// Pinhole intrinsics.
    pub intrinsics: SceneIntrinsics,
    /// Standard deviation of each pixel coordinate's noise (independent), px.
    pub pixel_sigma_px: f64,
    /// Points must be deeper than this to be seen, metres.
    pub near_m: f64,
    /// Brown–Conrady distortion, `None` for none.
    pub distortion: Option<SceneDistortion>,
}

/// Pinhole intrinsics as written in the file (pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneIntrinsics {
    /// Focal length along x, px.
    pub fx: f64,
    /// Focal length along y, px.
    pub fy: f64,
    /// Principal point x, px.
    pub cx: f64,
    /// Principal point y, px.
    pub cy: f64,
    /// Image width, px; seen pixels have `0 ≤ u < width`.
    pub width: u32,
    /// Image height, px; seen pixels have `0 ≤ v < height`.
    pub height: u32,
}

/// Brown–Conrady distortion coefficients in OpenCV's order.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SceneDistortion {
    /// Radial r².
    pub k1: f64,
    /// Radial r⁴.
    pub k2: f64,
    /// Tangential 1.
    pub p1: f64,
    /// Tangential 2.
    pub p2: f64,
    /// Radial r⁶.
    pub k3: f64,
}

/// The object: belief over its pose and its model points.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    /// Gaussian belief over `T_world_object`: mean, and covariance over
    /// ξ = [ρ; φ] with the right perturbation `T = T̄·Exp(ξ)`.
    pub belief: PoseGaussian,
    /// Model points in the object frame, metres; at least one.
    pub points_object: Vec<Point3<f64>>,
    /// Unit outward normals in the object frame, one per point; `None`
    /// disables the facing test.
    pub normals_object: Option<Vec<Vector3<f64>>>,
}

/// One candidate view.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneCandidate {
    /// Unique, non-empty identifier.
    pub id: String,
    /// Candidate camera pose `T_world_camera`.
    pub t_world_camera: Se3,
}

/// Weights of cost(v) = translation_weight · ‖t_v − t_current‖ + rotation_weight · angle(R_currentᵀ R_v).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneCost {
    /// Cost per metre of camera travel, ≥ 0.
    pub translation_weight: f64,
    /// Cost per radian of camera rotation, ≥ 0.
    pub rotation_weight: f64,
}

impl Default for SceneCost {
    fn default() -> Self {
        Self {
            translation_weight: DEFAULT_TRANSLATION_WEIGHT,
            rotation_weight: DEFAULT_ROTATION_WEIGHT,
        }
    }
}

/// Turns a serde_path_to_error failure into a [`SceneError::Field`].
fn path_error(err: serde_path_to_error::Error<serde_json::Error>) -> SceneError {
    // serde_path_to_error writes `?` where it lost track (syntax errors).
    let path = match err.path().to_string() {
        p if p == "?" || p.is_empty() => ".".to_owned(),
        p => p,
    };
    let inner = err.into_inner();
    SceneError::Field {
        path,
        reason: inner.to_string(),
    }
}

impl Scene {
    /// Parses and validates a scene document.
    ///
    /// ```
    /// let err = nbv_scene::scene::Scene::from_json_str(r#"{"version": 2}"#).unwrap_err();
    /// assert_eq!(
    ///     err.to_string(),
    ///     "version: unsupported version 2 (this build reads scene format version 1)"
    /// );
    /// ```
    pub fn from_json_str(json: &str) -> Result<Self, SceneError> {
        // Syntax first, then the version (a newer file should say so, not
        // list unknown fields), then object shapes, then the typed parse.
        let value: serde_json::Value = match serde_json::from_str(json) {
            Ok(value) => value,
            // The typed parse fails at the same spot and knows the path there.
            Err(e) => {
                let mut de = serde_json::Deserializer::from_str(json);
                return Err(
                    match serde_path_to_error::deserialize::<_, SceneFile>(&mut de) {
                        Err(typed) => path_error(typed),
                        Ok(_) => check::field(".", e.to_string()),
                    },
                );
            }
        };
        if !value.is_object() {
            return Err(check::field(
                ".",
                format!(
                    "invalid type: {}, expected a scene object",
                    check::kind(&value)
                ),
            ));
        }
        check::check_version(value.get("version"))?;
        check::object_shapes(&value)?;
        let mut de = serde_json::Deserializer::from_str(json);
        let file: SceneFile = serde_path_to_error::deserialize(&mut de).map_err(path_error)?;
        check::scene(&file)
    }

    /// Reads a whole document from `reader`, then parses it as
    /// [`Scene::from_json_str`] does.
    ///
    /// ```
    /// let err = nbv_scene::scene::Scene::from_reader(&b"[1, 2]"[..]).unwrap_err();
    /// assert!(err.to_string().starts_with(".: invalid type: sequence"));
    /// ```
    pub fn from_reader(mut reader: impl Read) -> Result<Self, SceneError> {
        let mut text = String::new();
        reader
            .read_to_string(&mut text)
            .map_err(|e| check::field(".", format!("cannot read the document: {e}")))?;
        Self::from_json_str(&text)
    }

    /// Checks every rule a parsed scene obeys, for scenes built in code.
    ///
    /// ```
    /// # let json = include_str!("../../../examples/scenes/demo.json");
    /// let mut scene = nbv_scene::scene::Scene::from_json_str(json)?;
    /// scene.lambda = -1.0;
    /// assert_eq!(
    ///     scene.validate().unwrap_err().to_string(),
    ///     "lambda: must be non-negative, got -1"
    /// );
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn validate(&self) -> Result<(), SceneError> {
        // One set of rules, one place: check the file form.
        check::scene(&self.to_file())?;
        // Normals are stored unit length; code must keep them so.
        if let Some(normals) = &self.object.normals_object {
            for (i, n) in normals.iter().enumerate() {
                if (n.norm() - 1.0).abs() > UNIT_NORMAL_TOL {
                    return Err(check::field(
                        format!("object.normals[{i}]"),
                        format!("not unit length (norm {})", n.norm()),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Writes the scene as JSON (format version 1), one point, covariance row
    /// or candidate per line.
    ///
    /// Poses are written with quaternions; every optional field is written
    /// explicitly, so the output documents the defaults that were applied.
    /// Reading the output back gives the same scene.
    ///
    /// ```
    /// # let json = include_str!("../../../examples/scenes/demo.json");
    /// let scene = nbv_scene::scene::Scene::from_json_str(json)?;
    /// let again = nbv_scene::scene::Scene::from_json_str(&scene.to_json_string()?)?;
    /// assert_eq!(again.candidates.len(), scene.candidates.len());
    /// approx::assert_relative_eq!(again.lambda, scene.lambda);
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn to_json_string(&self) -> Result<String, SceneError> {
        self.validate()?;
        write::scene_to_string(&self.to_file())
            .map_err(|e| check::field(".", format!("cannot serialise: {e}")))
    }

    fn to_file(&self) -> SceneFile {
        let k = &self.camera.intrinsics;
        SceneFile {
            version: SCENE_FORMAT_VERSION,
            camera: CameraFile {
                intrinsics: IntrinsicsFile {
                    fx: k.fx,
                    fy: k.fy,
                    cx: k.cx,
                    cy: k.cy,
                    width: k.width,
                    height: k.height,
                },
                pixel_sigma: self.camera.pixel_sigma_px,
                near: Some(self.camera.near_m),
                distortion: self.camera.distortion.map(|d| DistortionFile {
                    k1: d.k1,
                    k2: d.k2,
                    p1: d.p1,
                    p2: d.p2,
                    k3: d.k3,
                }),
            },
            object: ObjectFile {
                pose: pose_to_file(self.object.belief.mean()),
                covariance: matrix6_to_json(self.object.belief.covariance()),
                points: self
                    .object
                    .points_object
                    .iter()
                    .map(|p| [p.x, p.y, p.z])
                    .collect(),
                normals: self
                    .object
                    .normals_object
                    .as_ref()
                    .map(|ns| ns.iter().map(|n| [n.x, n.y, n.z]).collect()),
            },
            current_view: self.current_view.as_ref().map(pose_to_file),
            candidates: self
                .candidates
                .iter()
                .map(|c| CandidateFile {
                    id: c.id.clone(),
                    pose: pose_to_file(&c.t_world_camera),
                })
                .collect(),
            lambda: Some(self.lambda),
            cost: Some(CostFile {
                translation_weight: Some(self.cost.translation_weight),
                rotation_weight: Some(self.cost.rotation_weight),
            }),
        }
    }
}

/// Normals written by code must be unit to this tolerance.
const UNIT_NORMAL_TOL: f64 = 1e-9;

impl std::str::FromStr for Scene {
    type Err = SceneError;

    /// Same as [`Scene::from_json_str`].
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::from_json_str(s)
    }
}

fn pose_to_file(t: &Se3) -> PoseJson {
    PoseJson::from(*t)
}
