//! `fisher`: Fisher information and information gain for view planning.
//!
//! Given a Gaussian belief $\mathcal N(\bar\theta, \Sigma)$ over a tangent-space state and the
//! Fisher information $J$ that a candidate view would contribute (from
//! [`accumulate`], or [`Information::try_from_measurements`]), this crate computes how much the
//! view is worth:
//!
//! - the **D gain** (entropy reduction, nats)
//!   $\Delta H = \tfrac12 \log\det(I + \Sigma J) = \tfrac12 \log\det(I + S^\top J S)$ with
//!   $\Sigma = S S^\top$ — only the symmetric positive definite right-hand form is ever factored;
//! - the **posterior** $\Sigma' = (\Sigma^{-1} + J)^{-1} = S (I + S^\top J S)^{-1} S^\top$, kept
//!   as a square root so that it stays symmetric positive semidefinite;
//! - **set functions**: the gain of a set of views is that of their summed information; the
//!   marginal gain of one more view is the one-view gain against the conditioned prior;
//! - the **A, E and task criteria** behind one [`Criterion`] enum (these depend on units and
//!   take explicit weights).
//!
//! Two paths share one design: [`GaussianPrior6`] / [`Information6`] (fixed 6x6 nalgebra types
//! and a hand-written Cholesky, for a pose; the per-view hot path, no allocation) and
//! [`GaussianPrior`] / [`Information`] (any dimension $n$, faer `Mat`/`MatRef` at the edges and
//! faer's `llt`). Bad input (non-finite entries, a covariance that is not SPD — the error names
//! the pivot —, an information matrix that is not symmetric PSD within [`SYMMETRY_REL_TOL`] and
//! [`PSD_REL_TOL`], mismatched dimensions) is a [`FisherError`], never a panic or a NaN.
//!
//! **Convention.** For a pose the state is the tangent $\xi = [\rho; \phi]$ (translation first,
//! metres, then rotation, radians) of a right perturbation $T = \bar T \cdot \operatorname{Exp}(\xi)$.
//! The D gain does not depend on this choice (it is invariant under any invertible change of
//! tangent coordinates); A, E and task gains do. Gains are in nats.
//!
//! **Symmetric objects.** [`symmetry`] holds an object's symmetries and the gain modulo them:
//! the efficient information about the pose modulo a continuous symmetry, in a padded 6×6
//! form that [`GaussianPrior6`] evaluates unchanged (`docs/derivations/symmetry.md`).
//!
//! Derivations of every formula: `docs/derivations/information-gain.md`
//! (in the repository root).
//!
//! # Example
//! ```
//! use approx::assert_relative_eq;
//! use nalgebra::{Matrix6, Vector6};
//! use fisher::{GaussianPrior6, Information6};
//!
//! // Prior: 1 cm translation and 0.05 rad rotation standard deviations.
//! let std = Vector6::new(0.01, 0.01, 0.01, 0.05, 0.05, 0.05);
//! let mut belief = GaussianPrior6::try_new(&Matrix6::from_diagonal(&std.component_mul(&std)))?;
//!
//! // A view measuring x with 1 mm noise: J = h h^T / sigma^2, gain = 1/2 ln(1 + 1e-4 / 1e-6).
//! let view = Information6::try_from_scalar_measurement(&Vector6::x(), 0.001)?;
//! let score = belief.score_view(&view)?;
//! assert_relative_eq!(score.gain_nats, 0.5 * 101f64.ln(), max_relative = 1e-14);
//! assert_relative_eq!(score.posterior_std[0], (1.0f64 / (1e4 + 1e6)).sqrt(), max_relative = 1e-14);
//!
//! // Choose it, then the same view again is worth less (diminishing returns).
//! let first = belief.condition(&view)?;
//! let again = belief.gain_nats(&view)?;
//! assert!(again < first);
//! assert_relative_eq!(first + again, 0.5 * 201f64.ln(), max_relative = 1e-14);
//! # Ok::<(), fisher::FisherError>(())
//! ```

pub mod accumulate;
mod criteria;
mod error;
pub mod fixed6;
mod prior;
mod prior6;
pub mod symmetry;
mod validate;

pub use criteria::{Criterion, TASK_RANK_REL_TOL};
pub use error::FisherError;
pub use prior::{GaussianPrior, Information, measurement_space_gain_nats};
pub use prior6::{GaussianPrior6, Information6, ViewScore6};
pub use validate::{PSD_REL_TOL, SYMMETRY_REL_TOL};
