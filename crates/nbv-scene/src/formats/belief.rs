//! Belief files: a Gaussian pose belief on its own.
//!
//! ```json
//! {"version": 1,
//!  "pose": {"translation": [0, 0, 0.6], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}},
//!  "covariance": [[1e-4, 0, 0, 0, 0, 0], ..., [0, 0, 0, 0, 0, 1e-3]]}
//! ```
//!
//! `pose` is the mean `T_world_object` and `covariance` the 6×6 over
//! ξ = [ρ; φ] with the right perturbation `T = T̄·Exp(ξ)`, row-major: exactly a
//! scene's `object.pose` and `object.covariance`, with the same rules (unit
//! quaternion to 1e-6, symmetric, positive definite by the scale-free test) and
//! error paths.
//!
//! ```
//! use nbv_scene::formats::belief;
//! use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
//! let b = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 0.6)), Matrix6::identity() * 1e-4)?;
//! let text = belief::to_json_string(&b)?;
//! assert_eq!(belief::from_json_str(&text)?, b);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use pose_belief::PoseGaussian;
use pose_belief::serde_types::{PoseJson, matrix6_to_json};
use serde::{Deserialize, Serialize};

use crate::SceneError;
use crate::scene::{check, parse_document};

/// The belief-file format version this build reads and writes.
pub const BELIEF_FORMAT_VERSION: u32 = 1;

/// The document as it is on disk.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BeliefFile {
    version: u32,
    pose: PoseJson,
    covariance: [[f64; 6]; 6],
}

/// Parses and validates a belief file.
///
/// ```
/// let err = nbv_scene::formats::belief::from_json_str(
///     r#"{"version": 1, "pose": {"translation": [0, 0, 1], "quaternion": {"w": 2, "x": 0, "y": 0, "z": 0}},
///         "covariance": [[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]]}"#,
/// ).unwrap_err();
/// assert!(err.to_string().starts_with("pose.quaternion: "), "{err}");
/// ```
pub fn from_json_str(json: &str) -> Result<PoseGaussian, SceneError> {
    let file: BeliefFile = parse_document(json, "belief", |value| {
        match value.get("version").and_then(serde_json::Value::as_u64) {
            Some(v) if v == u64::from(BELIEF_FORMAT_VERSION) => {}
            _ => {
                return Err(check::field(
                    "version",
                    format!(
                        "expected {BELIEF_FORMAT_VERSION} (this build reads belief format version \
                         {BELIEF_FORMAT_VERSION}), got {}",
                        value
                            .get("version")
                            .map_or("nothing".to_owned(), ToString::to_string)
                    ),
                ));
            }
        }
        check::pose_at(value.get("pose"), "pose")
    })?;
    let mean = check::pose(&file.pose, "pose")?;
    check::belief(mean, &file.covariance, "covariance")
}

/// Writes a belief file (pose with a quaternion, one covariance row per line).
/// Reading it back gives the same covariance and translation bit for bit; the
/// quaternion may move in its last bit when it is renormalised on reading.
///
/// ```
/// use pose_belief::{Matrix6, PoseGaussian, Se3};
/// let text = nbv_scene::formats::belief::to_json_string(&PoseGaussian::try_new(Se3::identity(), Matrix6::identity())?)?;
/// assert!(text.starts_with("{\n  \"version\": 1,\n  \"pose\": {\"translation\": [0.0, 0.0, 0.0], "));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn to_json_string(belief: &PoseGaussian) -> Result<String, SceneError> {
    let file = BeliefFile {
        version: BELIEF_FORMAT_VERSION,
        pose: PoseJson::from(*belief.mean()),
        covariance: matrix6_to_json(belief.covariance()),
    };
    crate::scene::write::belief_to_string(&file.version, &file.pose, &file.covariance)
        .map_err(|e| check::field(".", format!("cannot serialise: {e}")))
}
