//! The crate's error type.

use thiserror::Error;

/// Errors from building, reading, ranking or selecting viewpoint problems.
#[derive(Debug, Error)]
pub enum NbvError {
    /// The candidate set is empty.
    #[error("the candidate set is empty: there is nothing to rank")]
    EmptyCandidates,

    // --- scene / CLI ---
    /// A scene document is malformed or violates the format's rules.
    ///
    /// `path` names the offending field the way a reader would write it, e.g.
    /// `candidates[17].pose.quaternion` (`.` for the document itself).
    #[error("{path}: {reason}")]
    SceneField {
        /// Where in the document the problem is.
        path: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A look-at camera cannot be built: the view direction is parallel to the
    /// up vector (or one of them is zero), so "up in the image" is undefined.
    #[error("cannot orient a camera at {eye:?} looking at {target:?} with up {up:?}: {reason}")]
    DegenerateLookAt {
        /// Camera centre, world frame.
        eye: [f64; 3],
        /// Point looked at, world frame.
        target: [f64; 3],
        /// Requested up direction, world frame.
        up: [f64; 3],
        /// Why the frame is undefined.
        reason: &'static str,
    },
    /// A generator or viewpoint-set parameter is out of range.
    #[error("invalid {parameter}: {reason}")]
    InvalidParameter {
        /// The parameter's name as the user gave it (e.g. `--points`).
        parameter: &'static str,
        /// Why it was rejected.
        reason: String,
    },
}
