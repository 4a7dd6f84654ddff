//! SE(3) as a Lie group and Gaussian beliefs in its tangent space.
//!
//! (Crate docs with the full convention statement are being written; see
//! `docs/conventions.md`.)
//!
//! Convention, fixed for the whole project: tangent vector ξ = [ρ; φ]
//! (translation part first, then rotation), right perturbation
//! T = T̄·Exp(ξ).

mod error;
mod se3;
pub mod so3;

pub use error::PoseError;
pub use se3::Se3;
pub use so3::So3;

/// Re-exported nalgebra types used in this crate's public API.
pub use nalgebra::{Matrix3, Matrix4, Matrix6, Point3, UnitQuaternion, Vector3, Vector6};
