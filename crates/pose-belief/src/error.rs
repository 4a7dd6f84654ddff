use thiserror::Error;

/// Errors from constructing or converting poses and pose beliefs.
///
/// New variants may be added in minor releases: match with a wildcard arm.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PoseError {
    /// A quaternion's norm differs from one by more than the tolerance.
    #[error("quaternion is not unit: norm {norm} differs from 1 by more than {tolerance}")]
    NonUnitQuaternion {
        /// The norm that was found.
        norm: f64,
        /// The tolerance that was exceeded.
        tolerance: f64,
    },
    /// A quaternion too close to zero to be normalised.
    #[error("quaternion has norm {norm}, too small to normalise into a rotation")]
    DegenerateQuaternion {
        /// The norm that was found.
        norm: f64,
    },
    /// A matrix that should be a rotation is not orthonormal with determinant +1.
    #[error("matrix is not a rotation: {reason}")]
    NotARotation {
        /// Why the matrix was rejected.
        reason: String,
    },
    /// A 4x4 matrix whose bottom row is not `[0 0 0 1]`.
    #[error("matrix is not homogeneous: {reason}")]
    NotHomogeneous {
        /// Which entry was wrong.
        reason: String,
    },
    /// An input contained NaN or an infinite value.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Which input contained the value.
        what: &'static str,
    },
    /// A JSON pose gave both or neither of `quaternion` and `rotation`.
    #[error("pose must give exactly one of \"quaternion\" or \"rotation\", {found}")]
    RotationFieldCount {
        /// What was found instead ("found both" / "found neither").
        found: &'static str,
    },
    /// A matrix that must be symmetric is not, beyond the relative tolerance.
    #[error(
        "{what} is not symmetric: entry ({row}, {col}) is {upper} but ({col}, {row}) is {lower} \
         (allowed difference {allowed:e})"
    )]
    NotSymmetric {
        /// Which matrix.
        what: &'static str,
        /// Row of the offending upper entry.
        row: usize,
        /// Column of the offending upper entry.
        col: usize,
        /// Value at `(row, col)`.
        upper: f64,
        /// Value at `(col, row)`.
        lower: f64,
        /// Largest admitted difference (relative tolerance times the largest entry).
        allowed: f64,
    },
    /// A diagonal entry of a covariance or information matrix (a variance, or the information
    /// along one axis) is not positive and finite, so the matrix cannot be positive definite.
    /// Reported before any factorisation (see [`crate::try_spd_cholesky6`]).
    #[error(
        "{what} is not positive definite: its diagonal entry {index} (the variance of axis \
         {axis}) is {value:e}, must be positive and finite"
    )]
    InvalidVariance {
        /// Which matrix.
        what: &'static str,
        /// Index of the entry on the diagonal (0-based, tangent order `ρx ρy ρz φx φy φz`).
        index: usize,
        /// Name of the tangent axis of that entry.
        axis: &'static str,
        /// The value that was found.
        value: f64,
    },
    /// Cholesky factorisation failed: the matrix is not (numerically) positive definite.
    #[error(
        "{what} is not positive definite: Cholesky pivot {pivot} (axis {axis}) is {value:e}, \
         needs to exceed {threshold:e}"
    )]
    NotPositiveDefinite {
        /// Which matrix.
        what: &'static str,
        /// Index of the failing pivot (0-based, tangent order `ρx ρy ρz φx φy φz`).
        pivot: usize,
        /// Name of the tangent axis of that pivot.
        axis: &'static str,
        /// The pivot value (a conditional variance) that was found.
        value: f64,
        /// The smallest admitted pivot: the `min_pivot` given to [`crate::try_cholesky6`], or,
        /// for [`crate::try_spd_cholesky6`] (every `PoseGaussian` constructor),
        /// [`crate::PD_PIVOT_RELATIVE_TOLERANCE`] times the diagonal entry of this axis, which is
        /// the test on the correlation matrix.
        threshold: f64,
    },
    /// Direction vectors given to a standard-deviation query are unusable.
    #[error("invalid directions: {reason}")]
    InvalidDirections {
        /// What was wrong (zero vector, linear dependence, empty set).
        reason: String,
    },
}
