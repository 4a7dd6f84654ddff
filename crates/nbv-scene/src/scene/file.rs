//! The scene document exactly as it appears on disk (format version 1).
//!
//! These types mirror the JSON one to one: every struct rejects unknown
//! fields, matrices are row-major nested arrays and quaternions have named
//! fields. They carry no invariants; [`super::check`] turns them into a
//! validated [`super::Scene`] and reports every problem with its path.

use serde::{Deserialize, Serialize};

/// The whole document.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SceneFile {
    pub(crate) version: u32,
    pub(crate) camera: CameraFile,
    pub(crate) object: ObjectFile,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) current_view: Option<PoseFile>,
    pub(crate) candidates: Vec<CandidateFile>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) lambda: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) cost: Option<CostFile>,
}

/// `camera`: the camera crate's one file shape of a camera.
pub(crate) use camera::json::CameraJson as CameraFile;

/// `object`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObjectFile {
    pub(crate) pose: PoseFile,
    pub(crate) covariance: [[f64; 6]; 6],
    pub(crate) points: Vec<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) normals: Option<Vec<[f64; 3]>>,
}

/// One entry of `candidates`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CandidateFile {
    pub(crate) id: String,
    pub(crate) pose: PoseFile,
}

/// `cost`; an absent weight takes its default.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CostFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) translation_weight: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) rotation_weight: Option<f64>,
}

/// A pose `T_world_X`: pose-belief's JSON shadow type (translation plus
/// exactly one of `quaternion` or `rotation`, 3x3 row-major).
pub(crate) use pose_belief::serde_types::PoseJson as PoseFile;
