use thiserror::Error;

/// Errors from constructing or converting poses and pose beliefs.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PoseError {
    /// A quaternion's norm differs from one by more than the tolerance.
    #[error("quaternion is not unit: norm {norm} differs from 1 by more than {tolerance}")]
    NonUnitQuaternion {
        /// The norm that was found.
        norm: f64,
        /// The tolerance that was exceeded.
        tolerance: f64,
    },
    /// A matrix that should be a rotation is not orthonormal with determinant +1.
    #[error("matrix is not a rotation: {reason}")]
    NotARotation {
        /// Why the matrix was rejected.
        reason: String,
    },
    /// An input contained NaN or an infinite value.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Which input contained the value.
        what: &'static str,
    },
}
