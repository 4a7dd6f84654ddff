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
//! Version 2 may instead hold competing pose hypotheses, exactly a version-2 scene's
//! `object.hypotheses` (weights normalised on reading):
//!
//! ```json
//! {"version": 2,
//!  "hypotheses": [{"weight": 0.6, "pose": {...}, "covariance": [...]},
//!                 {"weight": 0.4, "pose": {...}, "covariance": [...]}]}
//! ```
//!
//! [`read`] takes either; [`from_json_str`] takes one Gaussian and refuses hypotheses by
//! name, so that no caller drops them silently.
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
use crate::scene::file::HypothesisFile;
use crate::scene::{check, parse_document};
use nbv::hypotheses::PoseHypotheses;

/// The belief-file format version this build reads and writes.
pub const BELIEF_FORMAT_VERSION: u32 = 1;

/// The newest belief-file version: version 2 adds `hypotheses`.
pub const NEWEST_BELIEF_FORMAT_VERSION: u32 = 2;

/// The document as it is on disk.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BeliefFile {
    version: u32,
    #[serde(default)]
    pose: Option<PoseJson>,
    #[serde(default)]
    covariance: Option<[[f64; 6]; 6]>,
    #[serde(default)]
    hypotheses: Option<Vec<HypothesisFile>>,
}

/// What a belief file holds: one Gaussian, or competing hypotheses (then `belief` is the
/// heaviest one's).
#[derive(Debug, Clone, PartialEq)]
pub struct BeliefRead {
    /// The Gaussian belief, or the heaviest hypothesis's.
    pub belief: PoseGaussian,
    /// Version 2's `hypotheses`, weights normalised (`None`: one Gaussian).
    pub hypotheses: Option<PoseHypotheses>,
}

/// Parses and validates a belief file of either version: one Gaussian, or (version 2)
/// competing hypotheses.
///
/// ```
/// use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
/// use nbv_scene::formats::belief;
/// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
/// let at = |z| PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, z)), Matrix6::identity() * 1e-4);
/// let set = PoseHypotheses::try_new(vec![
///     PoseHypothesis { weight: 3.0, belief: at(0.6)? },
///     PoseHypothesis { weight: 1.0, belief: at(0.7)? },
/// ])?;
/// let read = belief::read(&belief::hypotheses_to_json_string(&set)?)?;
/// assert_eq!(read.hypotheses.as_ref(), Some(&set));
/// assert_eq!(read.belief, at(0.6)?);
/// // The one-Gaussian reader refuses them by name.
/// assert!(belief::from_json_str(&belief::hypotheses_to_json_string(&set)?).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read(json: &str) -> Result<BeliefRead, SceneError> {
    let file: BeliefFile = parse_document(
        json,
        "belief",
        |value| {
            let version = value.get("version").and_then(serde_json::Value::as_u64);
            match version {
                Some(v) if (1..=u64::from(NEWEST_BELIEF_FORMAT_VERSION)).contains(&v) => {}
                _ => {
                    return Err(check::field(
                        "version",
                        format!(
                            "expected {BELIEF_FORMAT_VERSION} or {NEWEST_BELIEF_FORMAT_VERSION} (this \
                         build reads belief format versions {BELIEF_FORMAT_VERSION} and \
                         {NEWEST_BELIEF_FORMAT_VERSION}), got {}",
                            value
                                .get("version")
                                .map_or("nothing".to_owned(), ToString::to_string)
                        ),
                    ));
                }
            }
            if version == Some(1) && value.get("hypotheses").is_some() {
                return Err(check::field(
                    "hypotheses",
                    "needs belief format version 2 (this file says version 1)",
                ));
            }
            check::pose_at(value.get("pose"), "pose")?;
            if let Some(list) = value.get("hypotheses").and_then(|h| h.as_array()) {
                for (i, h) in list.iter().enumerate() {
                    check::object_at(Some(h), &format!("hypotheses[{i}]"))?;
                    check::pose_at(h.get("pose"), &format!("hypotheses[{i}].pose"))?;
                }
            }
            Ok(())
        },
        // The checks above tell `"hypotheses": null` (refused in version 1) from no
        // `hypotheses`, which the read file cannot: a belief file (a few hundred bytes)
        // always takes the full reader.
        |_| false,
    )?;
    let (belief, hypotheses) = check::belief_or_hypotheses(
        file.pose.as_ref(),
        file.covariance.as_ref(),
        file.hypotheses.as_deref(),
        ".",
    )?;
    Ok(BeliefRead { belief, hypotheses })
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
    let read = read(json)?;
    if read.hypotheses.is_some() {
        return Err(check::field(
            "hypotheses",
            "this command takes one Gaussian belief (`pose` and `covariance`), not competing \
             hypotheses",
        ));
    }
    Ok(read.belief)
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
    crate::scene::write::belief_to_string(
        &BELIEF_FORMAT_VERSION,
        &PoseJson::from(*belief.mean()),
        &matrix6_to_json(belief.covariance()),
    )
    .map_err(|e| check::field(".", format!("cannot serialise: {e}")))
}

/// Writes competing hypotheses as a version-2 belief file (one hypothesis per entry, one
/// covariance row per line). Reading it back ([`read`]) gives the same weights and
/// covariances bit for bit.
///
/// ```
/// use nbv::hypotheses::PoseHypotheses;
/// use pose_belief::{Matrix6, PoseGaussian, Se3};
/// let one = PoseHypotheses::single(PoseGaussian::try_new(Se3::identity(), Matrix6::identity())?);
/// let text = nbv_scene::formats::belief::hypotheses_to_json_string(&one)?;
/// assert!(text.starts_with("{\n  \"version\": 2,\n  \"hypotheses\": [\n    {\n      \"weight\": 1.0,\n"), "{text}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn hypotheses_to_json_string(hypotheses: &PoseHypotheses) -> Result<String, SceneError> {
    let entries: Vec<HypothesisFile> = hypotheses
        .hypotheses()
        .iter()
        .map(|h| HypothesisFile {
            weight: h.weight,
            pose: PoseJson::from(*h.belief.mean()),
            covariance: matrix6_to_json(h.belief.covariance()),
        })
        .collect();
    crate::scene::write::hypotheses_belief_to_string(&NEWEST_BELIEF_FORMAT_VERSION, &entries)
        .map_err(|e| check::field(".", format!("cannot serialise: {e}")))
}
