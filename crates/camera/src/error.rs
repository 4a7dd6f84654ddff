use thiserror::Error;

/// Errors from building camera models, point sets and noise models.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CameraError {
    /// A value was NaN or infinite.
    #[error("{field} must be finite, got {value}")]
    NonFinite {
        /// Which field held the value.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A value that must be strictly positive was not.
    #[error("{field} must be strictly positive, got {value}")]
    NotPositive {
        /// Which field held the value.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An image dimension was zero.
    #[error("image {field} must be at least one pixel, got 0")]
    EmptyImage {
        /// `"width"` or `"height"`.
        field: &'static str,
    },
    /// A coordinate of point `index` in an [`ObjectPoints`](crate::ObjectPoints) set was not finite.
    #[error("{field}[{index}] must be finite, got {value}")]
    NonFinitePoint {
        /// Which coordinate array (`"xs"`, `"normals.ny"`, ...).
        field: &'static str,
        /// The index of the point.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The normal of point `index` is not of unit length.
    #[error("normal {index} has norm {norm}, which differs from 1 by more than {tolerance}")]
    NormalNotUnit {
        /// The index of the point.
        index: usize,
        /// The norm that was found.
        norm: f64,
        /// The tolerance that was exceeded.
        tolerance: f64,
    },
    /// Two arrays that must have the same length did not.
    #[error("{field} has length {found}, expected {expected} (the length of xs)")]
    LengthMismatch {
        /// The array with the wrong length.
        field: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it had.
        found: usize,
    },
    /// A pose held a NaN or infinite value.
    #[error("pose {which} is not finite")]
    NonFinitePose {
        /// Which pose (`"t_world_camera"` or `"t_world_object"`).
        which: &'static str,
    },
    /// Undistortion found no normalized point in the distortion's domain that maps to the
    /// distorted point `(x, y)`.
    #[error(
        "cannot undistort the normalized point ({x}, {y}): no point in the distortion's \
         domain maps to it (Newton residual {residual})"
    )]
    UndistortionFailed {
        /// The distorted normalized point's x.
        x: f64,
        /// Its y.
        y: f64,
        /// The residual of the last iterate, normalized units.
        residual: f64,
    },
    /// A field of a camera's file shape ([`CameraJson`](crate::json::CameraJson)) was rejected.
    #[error("{path}: {reason}")]
    InvalidField {
        /// The field's path inside the camera object, such as `intrinsics.fx`.
        path: &'static str,
        /// What is wrong with it.
        reason: String,
    },
}
