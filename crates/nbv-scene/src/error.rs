//! The scene format's error type.

use thiserror::Error;

/// Errors from reading, checking or writing scenes and rule files, and from the
/// generators.
///
/// Errors of the ranking core and of the loop keep their type and source
/// ([`SceneError::Ranking`], [`SceneError::Active`]); a problem in a document is a
/// [`SceneError::Field`] that names the field.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SceneError {
    /// A scene document is malformed or violates the format's rules.
    ///
    /// `path` names the offending field the way a reader would write it, e.g.
    /// `candidates[17].pose.quaternion` (`.` for the document itself).
    #[error("{path}: {reason}")]
    Field {
        /// Where in the document the problem is.
        path: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The ranking core rejected the scene's data, and `path` names the field to change
    /// (e.g. `camera.pixel_sigma` when the views' information overflows).
    #[error("{path}: {reason}")]
    RankingField {
        /// The field to change.
        path: String,
        /// What went wrong, in the scene's terms.
        reason: String,
        /// The ranking core's error (boxed: it is large, and rare).
        #[source]
        source: Box<nbv::NbvError>,
    },
    /// A generator parameter, a rule written as text or a rule file is invalid.
    #[error("{parameter}: {reason}")]
    InvalidParameter {
        /// The parameter's name as the user gave it (e.g. `--points`, `--stop`).
        parameter: &'static str,
        /// Why it was rejected.
        reason: String,
    },
    /// The ranking core rejected the scene's problem or a view.
    #[error(transparent)]
    Ranking(#[from] nbv::NbvError),
    /// A mesh file could not be read (the message names the file and the element).
    #[error(transparent)]
    Mesh(#[from] mesh::MeshError),
    /// The active loop rejected a rule or failed while running.
    #[error(transparent)]
    Active(#[from] nbv_active::ActiveError),
}
