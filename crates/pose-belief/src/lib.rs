//! SE(3) as a Lie group and Gaussian beliefs in its tangent space.
//!
//! # The convention (fixed for the whole project)
//!
//! A pose `T_a_b` maps b-frame coordinates to a-frame coordinates,
//! $p = R q + t$ (with $q$ in frame b and $p$ in frame a). Its tangent
//! vector is
//!
//! $$
//! \xi = \begin{bmatrix} \rho \cr \phi \end{bmatrix} \in \mathbb{R}^6
//! $$
//!
//! translation part $\rho$ **first**, then the rotation vector $\phi$
//! (axis times angle, radians), and perturbations act on the **right**:
//!
//! $$
//! T = \bar{T} \cdot \mathrm{Exp}(\xi)
//! $$
//!
//! so a covariance of $\xi$ lives in the object's own (body) frame. With
//! $\theta = \lVert \phi \rVert$ and $\phi^\wedge$ the skew-symmetric
//! matrix of $\phi$ ([`so3::hat`]), the exponential is
//!
//! $$
//! \mathrm{Exp}(\xi) = \begin{bmatrix} \mathrm{Exp}(\phi) & V(\phi) \rho \cr 0 & 1 \end{bmatrix},
//! \quad
//! \mathrm{Exp}(\phi) = I + \frac{\sin\theta}{\theta} \phi^\wedge + \frac{1 - \cos\theta}{\theta^2} (\phi^\wedge)^2,
//! $$
//!
//! $$
//! V(\phi) = I + \frac{1 - \cos\theta}{\theta^2} \phi^\wedge + \frac{\theta - \sin\theta}{\theta^3} (\phi^\wedge)^2
//! $$
//!
//! ($V$ is the left Jacobian of SO(3)), and the adjoint, for this ordering, is
//!
//! $$
//! \mathrm{Ad}(T) = \begin{bmatrix} R & t^\wedge R \cr 0 & R \end{bmatrix},
//! \qquad T \mathrm{Exp}(\xi) T^{-1} = \mathrm{Exp}(\mathrm{Ad}(T) \xi).
//! $$
//!
//! In code and plain-text docs the skew matrix is written `[v]×`.
//!
//! Quaternions are Hamilton with the scalar `w` first; files name the fields
//! `w x y z`. The full table (camera axes, units, frame and Jacobian naming)
//! is `docs/conventions.md`; the derivations are `docs/derivations/se3.md`
//! and `docs/derivations/covariance-conversions.md`.
//!
//! # Contents
//!
//! - [`So3`], [`Se3`]: compose, inverse, act, Exp/Log (accurate near 0 and
//!   π), hat/vee, adjoints, left/right Jacobians and inverses,
//!   interpolation, the angle between two rotations
//!   ([`So3::angle_to`]), validated conversions (quaternions, matrices,
//!   OpenCV's `(rvec, tvec)`, nalgebra's `Isometry3` both ways).
//! - [`PoseGaussian`]: a validated Gaussian in the mean's right tangent
//!   (covariance accepted when its correlation matrix is positive definite,
//!   [`try_spd_cholesky6`], whatever its units): sampling, Mahalanobis
//!   distance, entropy (nats), standard deviations, fusion, the inverse pose.
//!
//! Information gains and information (measurement) updates live in the
//! `fisher` crate (`GaussianPrior6::gain_nats`, `GaussianPrior6::posterior`,
//! built from [`PoseGaussian::covariance`]); this crate has no copy of them.
//! - [`covariance`]: explicit conversions to left perturbation, GTSAM,
//!   ROS, other reference frames and the inverse pose.
//! - [`serde_types`]: the JSON shapes (never nalgebra's own serde).
//! - [`sampling`]: seeded Box–Muller standard normals and tangent draws
//!   `ξ = L z`, bit-for-bit reproducible from the generator's stream.
//!
//! # Example
//!
//! ```
//! use approx::assert_relative_eq;
//! use pose_belief::{Matrix6, PoseGaussian, Se3, Vector6};
//!
//! // Right perturbation: T = T̄ · Exp(ξ), ξ = [ρ; φ].
//! let t_world_object = Se3::exp(&Vector6::new(0.5, 0.0, 1.0, 0.0, 0.0, 0.3));
//! let xi = Vector6::new(0.01, 0.0, 0.0, 0.0, 0.0, 0.02);
//! let perturbed = t_world_object * Se3::exp(&xi);
//! assert_relative_eq!((t_world_object.inverse().compose(&perturbed).log()).as_slice(), xi.as_slice(), epsilon = 1e-15);
//!
//! // The adjoint moves a body-frame twist to the world frame.
//! let ad = t_world_object.adjoint();
//! let world_side = Se3::exp(&(ad * xi)) * t_world_object;
//! assert_relative_eq!(world_side.log().as_slice(), perturbed.log().as_slice(), epsilon = 1e-14);
//!
//! // A belief: 1 cm and 0.1 rad standard deviations in the object's own frame.
//! let sigma = Matrix6::from_diagonal(&Vector6::new(1e-4, 1e-4, 1e-4, 1e-2, 1e-2, 1e-2));
//! let belief = PoseGaussian::try_new(t_world_object, sigma)?;
//! // `perturbed` is 1 σ along ρx and 0.2 σ along φz from the mean: ξᵀ Σ⁻¹ ξ = 1 + 0.04.
//! assert_relative_eq!(belief.mahalanobis_squared(&perturbed), 1.04, epsilon = 1e-12);
//! // Two independent equal estimates fuse to half the covariance.
//! let fused = belief.fuse(&belief)?;
//! assert_relative_eq!(fused.covariance()[(0, 0)], 0.5e-4, epsilon = 1e-18);
//! assert!(fused.entropy_nats() < belief.entropy_nats());
//! # Ok::<(), pose_belief::PoseError>(())
//! ```

pub mod covariance;
mod error;
mod gaussian;
mod linalg;
pub mod sampling;
mod se3;
pub mod serde_types;
pub mod so3;

pub use error::PoseError;
pub use gaussian::PoseGaussian;
pub use linalg::{
    PD_PIVOT_RELATIVE_TOLERANCE, SYMMETRY_RELATIVE_TOLERANCE, try_cholesky6, try_spd_cholesky6,
};
pub use se3::{ISOMETRY_QUATERNION_NORM_TOLERANCE, Se3};
pub use so3::{
    FILE_QUATERNION_NORM_TOLERANCE, FILE_ROTATION_MATRIX_TOLERANCE, STRICT_UNIT_TOLERANCE, So3,
};

/// Re-exported nalgebra types used in this crate's public API.
pub use nalgebra::{
    Isometry3, Matrix3, Matrix4, Matrix6, Point3, Quaternion, UnitQuaternion, Vector3, Vector4,
    Vector6,
};
