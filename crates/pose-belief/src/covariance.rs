//! Conversions of 6x6 pose covariances between tangent conventions.
//!
//! Our convention: `ξ = [ρ; φ]`, right perturbation `T = T̄ · Exp(ξ)`. Every
//! conversion is a linear map `A` of the tangent (exact for the tangent
//! vectors to first order), applied as `A Σ Aᵀ` and symmetrised. Derivations:
//! `docs/derivations/covariance-conversions.md`.
//!
//! | other convention | tangent | map from ours |
//! | --- | --- | --- |
//! | left perturbation `T = Exp(ξ_l) T̄` | `[ρ; φ]` | `Ad_T̄` |
//! | GTSAM `Pose3` (retract `T̄ · Expmap(v)`) | `[φ; ρ]` | block swap `P` |
//! | ROS, parent-frame reading | `[δp_parent; δθ_parent]` | `diag(R̄, R̄)` |
//! | ROS, child-frame reading | `[δp_child; δθ_child]` | identity |
//! | change of reference frame `T' = T_other_world T` | right: unchanged, left: `Ad_T_other_world` | |
//! | inverse pose `T⁻¹` (right) | `[ρ; φ]` of `T⁻¹` | `−Ad_T̄` |
//!
//! ```
//! use approx::assert_relative_eq;
//! use pose_belief::{covariance, Matrix6, Se3, Vector6};
//! let t = Se3::exp(&Vector6::new(1.0, 2.0, 3.0, 0.1, -0.2, 0.3));
//! let cov = Matrix6::from_diagonal(&Vector6::new(1e-4, 2e-4, 3e-4, 1e-3, 2e-3, 3e-3));
//! let left = covariance::left_from_right(&t, &cov);
//! assert_relative_eq!((covariance::right_from_left(&t, &left)).as_slice(), cov.as_slice(), epsilon = 1e-15);
//! ```

use nalgebra::{Matrix3, Matrix6};

use crate::Se3;
use crate::linalg::sandwich;
use crate::se3::blocks;

/// Left-perturbation covariance from right:
/// $\Sigma_l = \mathrm{Ad}(\bar T) \Sigma_r \mathrm{Ad}(\bar T)^\top$, because
/// $\bar T \mathrm{Exp}(\xi) = \mathrm{Exp}(\mathrm{Ad}(\bar T) \xi) \bar T$.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{covariance, Matrix6, Se3, Vector3};
/// // A pure translation: rotation uncertainty leaks into world-frame translation.
/// let t = Se3::from_translation(Vector3::new(1.0, 0.0, 0.0));
/// let mut cov = Matrix6::zeros();
/// cov[(5, 5)] = 1.0; // yaw variance in the body frame
/// let left = covariance::left_from_right(&t, &cov);
/// assert_relative_eq!(left[(1, 1)], 1.0); // y varies as the lever arm swings
/// ```
pub fn left_from_right(t: &Se3, cov_right: &Matrix6<f64>) -> Matrix6<f64> {
    sandwich(&t.adjoint(), cov_right)
}

/// Right-perturbation covariance from left:
/// $\Sigma_r = \mathrm{Ad}(\bar T^{-1}) \Sigma_l \mathrm{Ad}(\bar T^{-1})^\top$.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{covariance, Matrix6, Se3, Vector6};
/// let t = Se3::exp(&Vector6::new(1.0, 2.0, 3.0, 0.4, 0.5, 0.6));
/// let cov = Matrix6::identity() * 1e-2;
/// let back = covariance::right_from_left(&t, &covariance::left_from_right(&t, &cov));
/// assert_relative_eq!(back.as_slice(), cov.as_slice(), epsilon = 1e-15);
/// ```
pub fn right_from_left(t: &Se3, cov_left: &Matrix6<f64>) -> Matrix6<f64> {
    sandwich(&t.inverse().adjoint(), cov_left)
}

/// The block swap `P` with `P [ρ; φ] = [φ; ρ]` (its own inverse).
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{covariance, Matrix6, Vector6};
/// let p = covariance::rotation_first_permutation();
/// assert_relative_eq!((p * Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0)).as_slice(), (Vector6::new(4.0, 5.0, 6.0, 1.0, 2.0, 3.0)).as_slice());
/// assert_relative_eq!((p * p).as_slice(), (Matrix6::identity()).as_slice());
/// ```
pub fn rotation_first_permutation() -> Matrix6<f64> {
    let i = Matrix3::identity();
    let z = Matrix3::zeros();
    blocks(&z, &i, &i, &z)
}

/// Swaps the blocks `[[A, B], [C, D]] ↦ [[D, C], [B, A]]` exactly (no arithmetic).
fn swap_blocks(m: &Matrix6<f64>) -> Matrix6<f64> {
    Matrix6::from_fn(|r, c| m[((r + 3) % 6, (c + 3) % 6)])
}

/// GTSAM `Pose3` covariance from ours. GTSAM's `Pose3` tangent is
/// `[ω; v]` (rotation first; `Pose3::Expmap`, `Pose3::AdjointMap` = `[[R, 0],
/// [[t]× R, R]]` in `gtsam/geometry/Pose3.cpp`) and `retract` composes on the
/// right (`LieGroup::retract = compose(Expmap(v))`), so GTSAM marginals are
/// right-perturbation covariances that differ from ours only by the block
/// swap `[φ; ρ]`. (With the CMake option `GTSAM_POSE3_EXPMAP` off, it is on
/// by default, `Pose3::ChartAtOrigin::Retract` uses `(Rot3::Retract(ω), v)`,
/// which agrees with Expmap to first order, so the covariance map is the same.)
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{covariance, Matrix6, Vector6};
/// let cov = Matrix6::from_diagonal(&Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0));
/// let g = covariance::gtsam_from_right(&cov);
/// assert_relative_eq!(g.diagonal().as_slice(), (Vector6::new(4.0, 5.0, 6.0, 1.0, 2.0, 3.0)).as_slice());
/// ```
pub fn gtsam_from_right(cov_right: &Matrix6<f64>) -> Matrix6<f64> {
    swap_blocks(cov_right)
}

/// Our covariance from a GTSAM `Pose3` one (the inverse of
/// [`gtsam_from_right`], the same block swap).
///
/// ```
/// use pose_belief::{covariance, Matrix6};
/// let cov = Matrix6::from_fn(|r, c| (r * 6 + c) as f64);
/// let sym = cov + cov.transpose();
/// assert_eq!(covariance::right_from_gtsam(&covariance::gtsam_from_right(&sym)), sym);
/// ```
pub fn right_from_gtsam(cov_gtsam: &Matrix6<f64>) -> Matrix6<f64> {
    swap_blocks(cov_gtsam)
}

/// `diag(R, R)`.
fn block_rotation(t: &Se3) -> Matrix6<f64> {
    let r = t.rotation_matrix();
    let z = Matrix3::zeros();
    blocks(&r, &z, &z, &r)
}

/// ROS `PoseWithCovariance` covariance, **parent-frame reading**, from ours.
///
/// ROS orders the 6x6 over `(x, y, z, rotation about X, about Y, about Z)`
/// but does not fix the perturbation. This reading, the one used by
/// estimators such as `robot_localization`, takes the position error in the
/// parent (header) frame, `p = p̄ + δp`, and the orientation error as a
/// rotation about the parent frame's axes, `R = Exp(δθ) R̄`. To first order
/// $\delta p = \bar R \rho$ and $\delta\theta = \bar R \phi$, so
/// $\Sigma_\mathrm{ros} = D \Sigma D^\top$ with $D = \mathrm{diag}(\bar R, \bar R)$.
/// Note that this is *not* SE(3)'s left perturbation ([`left_from_right`]),
/// which in addition couples rotation into translation through `[t]×`.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{covariance, Matrix6, Se3, So3, Vector3, Vector6};
/// // Object yawed by 90°: body-x uncertainty is parent-y uncertainty.
/// let t = Se3::from_parts(So3::exp(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)), Vector3::new(5.0, 0.0, 0.0));
/// let cov = Matrix6::from_diagonal(&Vector6::new(4.0, 1.0, 1.0, 1e-2, 1e-2, 1e-2));
/// let ros = covariance::ros_parent_frame_from_right(&t, &cov);
/// assert_relative_eq!(ros[(1, 1)], 4.0, epsilon = 1e-14);
/// assert_relative_eq!(ros[(0, 0)], 1.0, epsilon = 1e-14);
/// ```
pub fn ros_parent_frame_from_right(t: &Se3, cov_right: &Matrix6<f64>) -> Matrix6<f64> {
    sandwich(&block_rotation(t), cov_right)
}

/// Our covariance from a ROS one in the parent-frame reading (the inverse
/// of [`ros_parent_frame_from_right`]: `diag(R̄ᵀ, R̄ᵀ)`).
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{covariance, Matrix6, Se3, Vector6};
/// let t = Se3::exp(&Vector6::new(1.0, 2.0, 3.0, 0.4, 0.5, 0.6));
/// let cov = Matrix6::from_diagonal(&Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0));
/// let back = covariance::right_from_ros_parent_frame(&t, &covariance::ros_parent_frame_from_right(&t, &cov));
/// assert_relative_eq!(back.as_slice(), cov.as_slice(), epsilon = 1e-14);
/// ```
pub fn right_from_ros_parent_frame(t: &Se3, cov_ros: &Matrix6<f64>) -> Matrix6<f64> {
    sandwich(&block_rotation(t).transpose(), cov_ros)
}

/// ROS covariance, **child-frame reading** (position error in the child
/// frame, `p = p̄ + R̄ δp`, orientation error about the child's axes,
/// `R = R̄ Exp(δθ)`), from ours. To first order this equals our right
/// perturbation with the same translation-first order, so the map is the
/// identity; the function exists so that the choice is explicit at call
/// sites.
///
/// ```
/// use pose_belief::{covariance, Matrix6};
/// let cov = Matrix6::identity() * 3.0;
/// assert_eq!(covariance::ros_child_frame_from_right(&cov), cov);
/// ```
pub fn ros_child_frame_from_right(cov_right: &Matrix6<f64>) -> Matrix6<f64> {
    *cov_right
}

/// Our covariance from a ROS one in the child-frame reading (identity; see
/// [`ros_child_frame_from_right`]).
///
/// ```
/// use pose_belief::{covariance, Matrix6};
/// let cov = Matrix6::identity() * 3.0;
/// assert_eq!(covariance::right_from_ros_child_frame(&cov), cov);
/// ```
pub fn right_from_ros_child_frame(cov_ros: &Matrix6<f64>) -> Matrix6<f64> {
    *cov_ros
}

/// A ROS `float64[36]` covariance (row-major) as a matrix.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::covariance;
/// let mut flat = [0.0; 36];
/// flat[1] = 7.0; // row 0, column 1
/// assert_relative_eq!(covariance::from_row_major(&flat)[(0, 1)], 7.0);
/// ```
pub fn from_row_major(flat: &[f64; 36]) -> Matrix6<f64> {
    Matrix6::from_fn(|r, c| flat[6 * r + c])
}

/// A matrix as a ROS `float64[36]` covariance (row-major).
///
/// ```
/// use pose_belief::{covariance, Matrix6};
/// let m = Matrix6::from_fn(|r, c| (6 * r + c) as f64);
/// let flat = covariance::to_row_major(&m);
/// assert_eq!(flat[13], 13.0);
/// assert_eq!(covariance::from_row_major(&flat), m);
/// ```
pub fn to_row_major(m: &Matrix6<f64>) -> [f64; 36] {
    std::array::from_fn(|i| m[(i / 6, i % 6)])
}

/// Right-perturbation covariance after a change of reference frame
/// `T_other_object = T_other_world · T_world_object`: unchanged, because
/// `T_ow T̄ Exp(ξ)` perturbs on the same (object) side. Provided so the
/// invariance is explicit and tested.
///
/// ```
/// use pose_belief::{covariance, Matrix6, Se3, Vector6};
/// let t_other_world = Se3::exp(&Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0));
/// let cov = Matrix6::identity();
/// assert_eq!(covariance::right_in_frame(&t_other_world, &cov), cov);
/// ```
pub fn right_in_frame(_t_other_world: &Se3, cov_right: &Matrix6<f64>) -> Matrix6<f64> {
    *cov_right
}

/// Left-perturbation covariance after a change of reference frame
/// `T_other_object = T_other_world · T_world_object`:
/// $\Sigma_l' = \mathrm{Ad}(T_\mathrm{ow}) \Sigma_l \mathrm{Ad}(T_\mathrm{ow})^\top$, because
/// $T_\mathrm{ow} \mathrm{Exp}(\xi_l) \bar T = \mathrm{Exp}(\mathrm{Ad}(T_\mathrm{ow}) \xi_l) T_\mathrm{ow} \bar T$.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{covariance, Matrix6, Se3, Vector6};
/// let t_ow = Se3::exp(&Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0));
/// let t_wo = Se3::exp(&Vector6::new(0.0, 2.0, 0.0, 0.3, 0.0, 0.0));
/// let cov = Matrix6::identity() * 1e-2;
/// // Equivalent to: go to right perturbation, change frame (no-op), come back.
/// let direct = covariance::left_in_frame(&t_ow, &covariance::left_from_right(&t_wo, &cov));
/// let via_right = covariance::left_from_right(&t_ow.compose(&t_wo), &cov);
/// assert_relative_eq!(direct.as_slice(), via_right.as_slice(), epsilon = 1e-15);
/// ```
pub fn left_in_frame(t_other_world: &Se3, cov_left: &Matrix6<f64>) -> Matrix6<f64> {
    sandwich(&t_other_world.adjoint(), cov_left)
}

/// Right-perturbation covariance of the inverse pose $T^{-1}$ given that of
/// $T$ (mean `t`): $\Sigma_\mathrm{inv} = \mathrm{Ad}(\bar T) \Sigma \mathrm{Ad}(\bar T)^\top$, from
/// $(\bar T \mathrm{Exp}(\xi))^{-1} = \bar T^{-1} \mathrm{Exp}(-\mathrm{Ad}(\bar T) \xi)$.
/// Applying it twice (with `t.inverse()` the second time) returns the input.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{covariance, Matrix6, Se3, Vector6};
/// let t = Se3::exp(&Vector6::new(1.0, 2.0, 3.0, 0.4, 0.5, 0.6));
/// let cov = Matrix6::identity() * 1e-2;
/// let inv = covariance::right_of_inverse(&t, &cov);
/// assert_relative_eq!((covariance::right_of_inverse(&t.inverse(), &inv)).as_slice(), cov.as_slice(), epsilon = 1e-15);
/// ```
pub fn right_of_inverse(t: &Se3, cov_right: &Matrix6<f64>) -> Matrix6<f64> {
    sandwich(&t.adjoint(), cov_right)
}
