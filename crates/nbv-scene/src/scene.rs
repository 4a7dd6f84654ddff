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
//! assert_relative_eq!(scene.camera.model.near_m(), nbv_scene::scene::DEFAULT_NEAR_M);
//! assert_relative_eq!(scene.object.belief.mean().translation().z, 0.6);
//! assert_eq!(scene.candidates[0].id, "v000");
//!
//! // A mistake is reported with its path.
//! let bad = json.replace("\"fx\": 600", "\"fx\": -600");
//! let err = Scene::from_json_str(&bad).unwrap_err();
//! assert_eq!(err.to_string(), "camera.intrinsics.fx: must be positive, got -600");
//! # Ok::<(), nbv_scene::SceneError>(())
//! ```

pub(crate) mod check;
pub(crate) use check::camera_error;
mod diagnose;

pub(crate) use check::pose as check_pose;
pub(crate) mod file;
mod geometry;
mod to_problem;
pub(crate) mod write;

use std::io::Read;
use std::path::Path;

use nalgebra::{Point3, Vector3};
use pose_belief::serde_types::{PoseJson, matrix6_to_json};
use pose_belief::{PoseGaussian, Se3};

use crate::SceneError;
use camera::json::CameraJson;
use camera::{Camera, PixelNoise};
use file::{
    CandidateFile, ContinuousSymmetryFile, CostFile, HypothesisFile, ObjectFile, SceneFile,
    SymmetriesFile, VisibilityFile,
};
use nbv::hypotheses::PoseHypotheses;
use nbv::symmetry::ObjectSymmetries;

pub use crate::sampling::{ModelSampling, SamplingMethod};
pub use geometry::{MAX_SAMPLE_COUNT, MeshSource, SceneMesh, SceneOccluder};

/// The scene format version this build writes when a scene uses no version-2 field (a
/// version-2 file's `viewpoints` are written inline as `candidates`); a scene with
/// `object.symmetries` is written as version 2 ([`NEWEST_SCENE_FORMAT_VERSION`]).
pub const SCENE_FORMAT_VERSION: u32 = 1;

/// The newest scene format version this build reads (it reads 1 and 2).
pub const NEWEST_SCENE_FORMAT_VERSION: u32 = 2;

/// `camera.near` when absent, metres: points must lie deeper than this to be
/// seen (the camera crate's file shape defines it).
pub use camera::json::DEFAULT_NEAR_M;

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
    /// Version 2's `occluders`: meshes and planes that can hide object points (empty:
    /// none).
    pub occluders: Vec<SceneOccluder>,
    /// Version 2's `visibility.self_occlusion` as given (`None`: the default, true when
    /// the object has a mesh; [`Scene::self_occlusion`] says what applies).
    pub self_occlusion: Option<bool>,
}

/// The camera and its pixel noise, validated. The file shape is the camera
/// crate's [`CameraJson`], which is also the one place that builds them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneCamera {
    /// The camera model: intrinsics, distortion, near plane.
    pub model: Camera,
    /// The noise of each pixel coordinate (independent, isotropic).
    pub noise: PixelNoise,
}

/// The viewpoint-set format version this build reads and writes.
pub const VIEWPOINT_SET_FORMAT_VERSION: u32 = 1;

/// A validated viewpoint set: the camera and the candidate views, ids unique. Read,
/// written and documented in [`crate::viewpoint_set`]; defined here, beside the scene
/// whose candidate half it is, so that the scene's checks need not import that module.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewpointSet {
    /// The camera at every candidate view.
    pub camera: SceneCamera,
    /// Candidate views, in file order, ids unique.
    pub candidates: Vec<SceneCandidate>,
}

/// The object: belief over its pose and its model points.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    /// Gaussian belief over `T_world_object`: mean, and covariance over
    /// ξ = [ρ; φ] with the right perturbation `T = T̄·Exp(ξ)`. With `hypotheses`, the
    /// heaviest hypothesis's belief.
    pub belief: PoseGaussian,
    /// Version 2's `object.hypotheses`: competing pose hypotheses, weights normalised
    /// (`None`: the one Gaussian `belief`). Ranking scores views by what they tell about
    /// the pose across them ([`nbv::hypotheses`]).
    pub hypotheses: Option<PoseHypotheses>,
    /// Model points in the object frame, metres; at least one.
    pub points_object: Vec<Point3<f64>>,
    /// Unit outward normals in the object frame, one per point; `None`
    /// disables the facing test.
    pub normals_object: Option<Vec<Vector3<f64>>>,
    /// The object's symmetries (version 2's `object.symmetries`), object frame, metres;
    /// [`ObjectSymmetries::none`] when absent. A continuous symmetry makes ranking, selection
    /// and the loop score views modulo it.
    pub symmetries: ObjectSymmetries,
    /// Version 2's `object.mesh`: the object's triangle mesh, object frame (`None`:
    /// points only, no self-occlusion).
    pub mesh: Option<SceneMesh>,
    /// Version 2's `object.sample`: how `points_object` and `normals_object` were
    /// sampled from `mesh`. When set, the scene is written with the mesh and this
    /// spec in place of the points.
    pub sample: Option<ModelSampling>,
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

/// The typed parse shared by every document of the format.
///
/// First one parse that reads every struct from a JSON object only ([`crate::strict`]):
/// when it reads and `pre_passes` says that `pre` would accept what it read, that is the
/// document. Otherwise the full reader runs and says what is wrong: syntax first, then
/// `pre` on the JSON value (the version, so a newer file says so instead of listing
/// unknown fields; then object shapes), then the typed parse with paths. `what` names the
/// document in the "expected a … object" message.
///
/// The first parse reads a subset of what the full reader's typed parse reads, giving
/// the same value (the same deserializer: a struct from an object reads alike as a struct
/// or as a map), and whatever it reads is also a JSON value (it ignores no field, so
/// every number was range-checked). `pre_passes` must hold only where `pre` passes,
/// given that every struct was an object: the document is then accepted by both paths
/// alike, and every document the full reader refuses keeps its error.
pub(crate) fn parse_document<T: serde::de::DeserializeOwned>(
    json: &str,
    what: &str,
    pre: impl FnOnce(&serde_json::Value) -> Result<(), SceneError>,
    pre_passes: impl FnOnce(&T) -> bool,
) -> Result<T, SceneError> {
    if let Some(t) = crate::strict::from_str::<T>(json)
        && pre_passes(&t)
    {
        return Ok(t);
    }
    let value: serde_json::Value = match serde_json::from_str(json) {
        Ok(value) => value,
        // The typed parse fails at the same spot and knows the path there.
        Err(e) => {
            let mut de = serde_json::Deserializer::from_str(json);
            return Err(match serde_path_to_error::deserialize::<_, T>(&mut de) {
                Err(typed) => path_error(typed),
                Ok(_) => check::field(".", e.to_string()),
            });
        }
    };
    if !value.is_object() {
        return Err(check::field(
            ".",
            format!(
                "invalid type: {}, expected a {what} object",
                check::kind(&value)
            ),
        ));
    }
    pre(&value)?;
    // The typed parse without path tracking (a third of the parse's cost on a scene of
    // 10 000 candidates); only a document that fails is parsed again, with paths, to
    // say where. Both runs use the same deserializer, so they accept the same texts.
    let mut de = serde_json::Deserializer::from_str(json);
    match <T as serde::Deserialize>::deserialize(&mut de).and_then(|t| de.end().map(|()| t)) {
        Ok(t) => Ok(t),
        Err(_) => {
            let mut de = serde_json::Deserializer::from_str(json);
            serde_path_to_error::deserialize(&mut de).map_err(path_error)
        }
    }
}

impl Scene {
    /// Parses and validates a scene document (format version 1 or 2).
    ///
    /// A version-2 `viewpoints` file reference needs the scene's folder: use
    /// [`Scene::from_path`] or [`Scene::from_json_str_in`] for those.
    ///
    /// ```
    /// let err = nbv_scene::scene::Scene::from_json_str(r#"{"version": 3}"#).unwrap_err();
    /// assert_eq!(
    ///     err.to_string(),
    ///     "version: unsupported version 3 (this build reads scene format versions 1 and 2)"
    /// );
    /// ```
    pub fn from_json_str(json: &str) -> Result<Self, SceneError> {
        Self::parse(json, None)
    }

    /// Parses and validates a scene document whose file references (a version-2
    /// `viewpoints` file name) resolve against `base_dir`, the scene file's folder.
    ///
    /// ```
    /// # let demo: serde_json::Value = serde_json::from_str(include_str!("../../../examples/scenes/demo.json"))?;
    /// let dir = std::env::temp_dir().join(format!("nbv-doc-{}", std::process::id()));
    /// std::fs::create_dir_all(&dir)?;
    /// let views = serde_json::json!({"version": 1, "camera": demo["camera"], "candidates": demo["candidates"]});
    /// std::fs::write(dir.join("views.json"), views.to_string())?;
    /// let mut v2 = demo.clone();
    /// v2["version"] = 2.into();
    /// v2.as_object_mut().ok_or("not an object")?.remove("candidates");
    /// v2["viewpoints"] = "views.json".into();
    /// let scene = nbv_scene::scene::Scene::from_json_str_in(&v2.to_string(), &dir)?;
    /// assert_eq!(scene, nbv_scene::scene::Scene::from_json_str(&demo.to_string())?);
    /// # std::fs::remove_dir_all(&dir)?;
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_json_str_in(json: &str, base_dir: &Path) -> Result<Self, SceneError> {
        Self::parse(json, Some(base_dir))
    }

    /// Reads and validates the scene file at `path`; file references resolve
    /// against its folder.
    ///
    /// ```
    /// let err = nbv_scene::scene::Scene::from_path("no/such/scene.json".as_ref()).unwrap_err();
    /// assert!(err.to_string().starts_with(".: cannot read no/such/scene.json: "), "{err}");
    /// ```
    pub fn from_path(path: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| check::field(".", format!("cannot read {}: {e}", path.display())))?;
        let dir = path.parent().unwrap_or_else(|| Path::new("."));
        Self::parse(&text, Some(dir))
    }

    fn parse(json: &str, base_dir: Option<&Path>) -> Result<Self, SceneError> {
        Self::parse_via(json, base_dir, check::object_shapes_pass)
    }

    /// [`Scene::parse`] with the one-parse path taken where `pre_passes` holds (never:
    /// the full reader alone, which the tests compare it with).
    fn parse_via(
        json: &str,
        base_dir: Option<&Path>,
        pre_passes: fn(&SceneFile) -> bool,
    ) -> Result<Self, SceneError> {
        let file: SceneFile = parse_document(
            json,
            "scene",
            |value| {
                check::check_version(value.get("version"))?;
                check::object_shapes(value)
            },
            pre_passes,
        )?;
        check::scene(file, base_dir)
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
        // Mesh references as resolved (relative to the working directory when the
        // scene's folder was), since a built scene has no folder of its own.
        check::scene(self.to_file(true), Some(Path::new("")))?;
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
        write::scene_to_string(&self.to_file(false))
            .map_err(|e| check::field(".", format!("cannot serialise: {e}")))
    }

    /// Whether the scene needs format version 2 to be written.
    fn needs_version_2(&self) -> bool {
        !self.object.symmetries.is_empty()
            || self.object.mesh.is_some()
            || self.object.sample.is_some()
            || self.object.hypotheses.is_some()
            || !self.occluders.is_empty()
            || self.self_occlusion.is_some()
    }

    /// The file form; `resolved`: mesh references as the paths they resolved to.
    fn to_file(&self, resolved: bool) -> SceneFile {
        let sampled = self.object.mesh.is_some() && self.object.sample.is_some();
        SceneFile {
            version: if self.needs_version_2() {
                NEWEST_SCENE_FORMAT_VERSION
            } else {
                SCENE_FORMAT_VERSION
            },
            camera: Some(CameraJson::from_camera(
                &self.camera.model,
                self.camera.noise,
            )),
            object: ObjectFile {
                pose: self
                    .object
                    .hypotheses
                    .is_none()
                    .then(|| pose_to_file(self.object.belief.mean())),
                covariance: self
                    .object
                    .hypotheses
                    .is_none()
                    .then(|| matrix6_to_json(self.object.belief.covariance())),
                hypotheses: self.object.hypotheses.as_ref().map(|set| {
                    set.hypotheses()
                        .iter()
                        .map(|h| HypothesisFile {
                            weight: h.weight,
                            pose: pose_to_file(h.belief.mean()),
                            covariance: matrix6_to_json(h.belief.covariance()),
                        })
                        .collect()
                }),
                points: (!sampled).then(|| {
                    self.object
                        .points_object
                        .iter()
                        .map(|p| [p.x, p.y, p.z])
                        .collect()
                }),
                normals: self
                    .object
                    .normals_object
                    .as_ref()
                    .filter(|_| !sampled)
                    .map(|ns| ns.iter().map(|n| [n.x, n.y, n.z]).collect()),
                symmetries: symmetries_to_file(&self.object.symmetries),
                mesh: self
                    .object
                    .mesh
                    .as_ref()
                    .map(|m| geometry::mesh_to_file(m, resolved)),
                sample: self.object.sample.as_ref().map(geometry::sample_to_file),
            },
            current_view: self.current_view.as_ref().map(pose_to_file),
            candidates: Some(candidates_to_file(&self.candidates)),
            viewpoints: None,
            lambda: Some(self.lambda),
            cost: Some(CostFile {
                translation_weight: Some(self.cost.translation_weight),
                rotation_weight: Some(self.cost.rotation_weight),
            }),
            occluders: (!self.occluders.is_empty())
                .then(|| geometry::occluders_to_file(&self.occluders, resolved)),
            visibility: self.self_occlusion.map(|self_occlusion| VisibilityFile {
                self_occlusion: Some(self_occlusion),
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

pub(crate) fn candidates_to_file(candidates: &[SceneCandidate]) -> Vec<CandidateFile> {
    candidates
        .iter()
        .map(|c| CandidateFile {
            id: c.id.clone(),
            pose: pose_to_file(&c.t_world_camera),
        })
        .collect()
}

/// `object.symmetries` as written: `None` without a symmetry.
fn symmetries_to_file(symmetries: &ObjectSymmetries) -> Option<SymmetriesFile> {
    if symmetries.is_empty() {
        return None;
    }
    Some(SymmetriesFile {
        continuous: symmetries
            .continuous()
            .iter()
            .map(|c| ContinuousSymmetryFile {
                axis: (*c.axis_object().as_ref()).into(),
                offset: Some((*c.offset_object()).into()),
            })
            .collect(),
        discrete: symmetries
            .discrete()
            .iter()
            .map(|t| {
                let m = t.to_homogeneous();
                std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
            })
            .collect(),
    })
}

pub(crate) fn pose_to_file(t: &Se3) -> PoseJson {
    PoseJson::from(*t)
}

#[cfg(test)]
mod tests {
    use super::{Scene, check};
    use serde_json::{Value, json};

    /// A version-1 scene with every kind of object the format has there.
    fn version_1() -> Value {
        let pose = json!({"translation": [0.0, 0.0, 0.6], "quaternion": {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}});
        json!({
            "version": 1,
            "camera": {"intrinsics": {"fx": 600.0, "fy": 600, "cx": 320, "cy": 240, "width": 640, "height": 480},
                       "distortion": {"k1": 0.01}, "pixel_sigma": 1.0, "near": 0.05},
            "object": {"pose": pose,
                       "covariance": [[1e-4,0,0,0,0,0],[0,1e-4,0,0,0,0],[0,0,1e-4,0,0,0],
                                      [0,0,0,1e-3,0,0],[0,0,0,0,1e-3,0],[0,0,0,0,0,1e-3]],
                       "points": [[0.01, 0.02, 0.03], [-0.01, 0.0, 0.02]],
                       "normals": [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]},
            "current_view": {"translation": [0.0, 0.0, 0.0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
            "candidates": [
                {"id": "a", "pose": {"translation": [0.0, 0.0, 0.0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}},
                {"id": "b", "pose": {"translation": [0.1, 0.0, 0.0], "quaternion": {"w": 0.0, "x": 1.0, "y": 0.0, "z": 0.0}}}
            ],
            "lambda": 0.5,
            "cost": {"translation_weight": 1.0, "rotation_weight": 0.1}
        })
    }

    /// A version-2 scene: inline viewpoints, hypotheses, symmetries, an occluder, visibility.
    fn version_2() -> Value {
        let mut doc = version_1();
        let v1 = doc.clone();
        let object = &mut doc["object"];
        let pose = object["pose"].clone();
        let covariance = object["covariance"].clone();
        object["hypotheses"] = json!([{"weight": 1.0, "pose": pose, "covariance": covariance}]);
        if let Some(o) = object.as_object_mut() {
            o.remove("pose");
            o.remove("covariance");
        }
        object["symmetries"] = json!({"continuous": [{"axis": [0, 0, 1], "offset": [0, 0, 0]}],
                                      "discrete": [[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]]});
        doc["version"] = json!(2);
        doc["viewpoints"] =
            json!({"version": 1, "camera": v1["camera"], "candidates": v1["candidates"]});
        doc["occluders"] = json!([{"plane": {"point": [0, 0, 2], "normal": [0, 0, -1]}}]);
        doc["visibility"] = json!({"self_occlusion": false});
        if let Some(d) = doc.as_object_mut() {
            d.remove("candidates");
            d.remove("camera");
        }
        doc
    }

    /// Every document made from `doc` by one change at one place: each value replaced by
    /// values of other shapes (arrays where objects go, the ROS quaternion), each key removed.
    fn mutations(doc: &Value) -> Vec<Value> {
        fn walk(doc: &Value, at: &mut Vec<Value>, here: &mut Vec<String>) {
            let replacements = [
                json!([]),
                json!([1.0, 0.0, 0.0, 0.0]),
                json!([[0.0, 0.0, 0.0], {"w": 1, "x": 0, "y": 0, "z": 0}]),
                json!(null),
                json!({}),
                json!("x"),
                json!(3),
                json!(-0.0),
            ];
            let pointer: String = here.iter().map(|k| format!("/{k}")).collect();
            for r in &replacements {
                let mut m = doc.clone();
                if let Some(v) = m.pointer_mut(&pointer) {
                    *v = r.clone();
                    at.push(m);
                }
            }
            let Some(node) = doc.pointer(&pointer) else {
                return;
            };
            let children: Vec<String> = match node {
                Value::Object(map) => map.keys().cloned().collect(),
                Value::Array(items) => (0..items.len()).map(|i| i.to_string()).collect(),
                _ => Vec::new(),
            };
            for key in children {
                if let Value::Object(_) = node {
                    let mut m = doc.clone();
                    if let Some(Value::Object(parent)) = m.pointer_mut(&pointer) {
                        parent.remove(&key);
                    }
                    at.push(m);
                }
                here.push(key);
                walk(doc, at, here);
                here.pop();
            }
        }
        let mut out = Vec::new();
        walk(doc, &mut out, &mut Vec::new());
        out
    }

    /// The reader's result, as it compares: the scene or the error's text.
    fn read(text: &str, one_parse: bool) -> Result<Scene, String> {
        let pre_passes = if one_parse {
            check::object_shapes_pass
        } else {
            |_: &super::SceneFile| false
        };
        Scene::parse_via(text, None, pre_passes).map_err(|e| e.to_string())
    }

    #[test]
    fn the_one_parse_path_reads_and_refuses_as_the_full_reader() {
        let mut texts = Vec::new();
        for doc in [version_1(), version_2()] {
            assert!(
                read(&doc.to_string(), true).is_ok(),
                "{:?}",
                read(&doc.to_string(), true)
            );
            texts.extend(mutations(&doc).iter().map(Value::to_string));
        }
        let v1 = version_1().to_string();
        // What a `Value` cannot hold: repeated keys, numbers out of range, trailing text.
        texts.push(v1.replacen("\"lambda\":0.5", "\"lambda\":0.5,\"lambda\":0.5", 1));
        texts.push(v1.replacen("\"version\":1", "\"version\":1,\"version\":1", 1));
        texts.push(v1.replacen("\"w\":1", "\"w\":1,\"w\":1", 1));
        texts.push(v1.replacen("0.6", "1e400", 1));
        texts.push(v1.replacen("\"lambda\":0.5", "\"lambda\":1e-400", 1));
        texts.push(format!("{v1} x"));
        texts.push(format!("[{v1}]"));
        texts.push(v1.replacen("\"version\":1", "\"version\":1.0", 1));
        texts.push(v1.replacen("\"version\":1", "\"version\":3", 1));
        let mut refused = 0;
        for text in &texts {
            let (fast, full) = (read(text, true), read(text, false));
            assert_eq!(fast, full, "{text}");
            refused += usize::from(full.is_err());
        }
        // The cases reach both outcomes, and the check of arrays for objects among the refusals.
        assert!(
            refused > 0 && refused < texts.len(),
            "{refused} of {}",
            texts.len()
        );
        assert!(
            texts.iter().any(|t| read(t, true)
                .is_err_and(|e| e.contains("expected an object with named fields"))),
            "no shape refusal among the cases"
        );
    }
}
