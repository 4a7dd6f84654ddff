//! Stopping rules: when is a pose belief good enough to commit to a grasp?
//!
//! Three families, each a first-class value that can be checked against a belief:
//!
//! * [`DirectionStdRule`]: the standard deviation along task-critical tangent directions is
//!   below thresholds, $\lambda_{\max}(W^\top \Sigma W) \le \tau^2$ for each direction group $W$.
//! * [`SuccessRule`]: the probability that the manipulation plan succeeds,
//!   $P_{\mathrm{succ}} = \mathbb E_b[\mathbf 1\lbrace \text{plan succeeds in } x \rbrace] \ge \rho$,
//!   for a success region in the tangent ([`SuccessRegion`]); estimated by seeded Monte Carlo
//!   with a Wilson or Clopper–Pearson interval ([`monte_carlo_success`]) or bounded in closed
//!   form from the Gaussian ([`gaussian_success_bounds`]).
//! * [`PoseErrorRule`]: symmetry-aware success in the metrics pose users know, BOP's MSSD and
//!   ADD-S: $P(e(\bar T, T) \le \tau) \ge \rho$ by seeded Monte Carlo over the belief with the
//!   object's points and symmetries ([`PoseErrorModel`]), with the same intervals.
//! * Budgets: number of views and total cost ([`StoppingRule::MaxViews`], [`StoppingRule::MaxCost`]).
//!
//! Everything acts on the belief's covariance $\Sigma$ in the tangent at its mean, in the
//! project's convention $\xi = [\rho; \phi]$, $T = \bar T \cdot \mathrm{Exp}(\xi)$.
//! Derivations: `docs/derivations/estimation-and-stopping.md`.

pub mod checked;
mod fixed_serde;
mod pose_error;
pub mod stats;

pub use pose_error::{PoseErrorModel, PoseErrorRule, PoseMetric};

use nalgebra::{DMatrix, Matrix6, SymmetricEigen, Vector6};
use rand::SeedableRng;
use rand::rngs::StdRng;
use serde::{Deserialize, Serialize};

use crate::ActiveError;
use fisher::symmetry::SymmetryQuotient;
use pose_belief::sampling::tangent_sample;
use stats::{ProportionInterval, chi_square_cdf, clopper_pearson_interval, normal_within};

/// Relative size of the smallest eigenvalue (to the largest) below which a matrix that should
/// be positive definite is treated as singular.
const PD_REL_TOL: f64 = 1e-14;

/// Lower Cholesky factor of a covariance, with a clear error when it is not positive definite
/// or holds non-finite entries.
pub(crate) fn covariance_factor(
    covariance: &Matrix6<f64>,
    what: &'static str,
) -> Result<Matrix6<f64>, ActiveError> {
    if covariance.iter().any(|v| !v.is_finite()) {
        return Err(ActiveError::NonFinite { field: what });
    }
    let sym = (covariance + covariance.transpose()) * 0.5;
    sym.cholesky()
        .map(|c| c.l())
        .ok_or(ActiveError::NotPositiveDefinite { what })
}

/// The map $\mathrm{Ad}(T_{og}^{-1})$ from the object's tangent error $\xi$ to the tangent
/// error of a gripper fixed at `t_object_gripper` on the object (right perturbation on both,
/// translation first): planning at $\bar T T_{og}$ for an object really at
/// $\bar T \mathrm{Exp}(\xi)$ leaves the gripper at
/// $T_{og} \mathrm{Exp}(-\mathrm{Ad}(T_{og}^{-1}) \xi)$ relative to the true object's grasp
/// frame (derivation, section 4.2).
///
/// ```
/// use nalgebra::{Vector3, Vector6};
/// use pose_belief::Se3;
/// let t_og = Se3::from_translation(Vector3::new(0.0, 0.0, 0.1));
/// let m = nbv_active::stopping::d_gripper_d_object(&t_og);
/// // With no relative rotation, ρ_g = ρ + φ × t_og: an object roll of 0.01 rad moves a
/// // gripper 0.1 m above the object by −1 mm along its y axis.
/// let e = m * Vector6::new(0.0, 0.0, 0.0, 0.01, 0.0, 0.0);
/// approx::assert_relative_eq!(e[1], -0.001, epsilon = 1e-15);
/// approx::assert_relative_eq!(e[3], 0.01, epsilon = 1e-15);
/// ```
pub fn d_gripper_d_object(t_object_gripper: &pose_belief::Se3) -> Matrix6<f64> {
    t_object_gripper.inverse().adjoint()
}

/// The covariance of the gripper's tangent error (see [`d_gripper_d_object`]) for an object
/// tangent covariance `covariance_object`: $\mathrm{Ad}(T_{og}^{-1}) \Sigma \mathrm{Ad}(T_{og}^{-1})^\top$,
/// computed by pose-belief's [`pose_belief::covariance::right_from_left`] (the object's error
/// acts on $T_{og}$ from the left).
///
/// ```
/// use nalgebra::{Matrix6, Vector3, Vector6};
/// use pose_belief::Se3;
/// let t_og = Se3::from_translation(Vector3::new(0.0, 0.0, 0.1));
/// let mut cov = Matrix6::zeros();
/// cov[(3, 3)] = 1e-4; // object roll, 0.01 rad standard deviation
/// let g = nbv_active::stopping::gripper_tangent_covariance(&t_og, &cov);
/// // 1 mm standard deviation sideways at the gripper.
/// approx::assert_relative_eq!(g[(1, 1)].sqrt(), 0.001, epsilon = 1e-15);
/// ```
pub fn gripper_tangent_covariance(
    t_object_gripper: &pose_belief::Se3,
    covariance_object: &Matrix6<f64>,
) -> Matrix6<f64> {
    pose_belief::covariance::right_from_left(t_object_gripper, covariance_object)
}

/// A named group of tangent directions (the columns of $W$) and the largest standard deviation
/// allowed along any unit combination of them.
///
/// The group is satisfied when $\sqrt{\lambda_{\max}(W^\top \Sigma W)} \le \tau$. With orthonormal
/// columns this is the worst standard deviation over all unit directions in their span; with
/// columns that map the tangent to other coordinates (e.g. a gripper's closing axis, see
/// [`DirectionGroup::gripper_axes`]) it is the worst standard deviation in those coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "checked::DirectionGroupFile")]
pub struct DirectionGroup {
    name: String,
    #[serde(with = "fixed_serde::vec_of_vec6")]
    directions: Vec<Vector6<f64>>,
    max_std: f64,
}

impl DirectionGroup {
    /// Builds a group; `directions` must be non-empty and finite, `max_std` positive and finite.
    ///
    /// ```
    /// use nalgebra::Vector6;
    /// // The x translation direction, at most 2 mm standard deviation.
    /// let g = nbv_active::stopping::DirectionGroup::try_new("x", vec![Vector6::x()], 0.002)?;
    /// approx::assert_relative_eq!(g.max_std(), 0.002);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn try_new(
        name: impl Into<String>,
        directions: Vec<Vector6<f64>>,
        max_std: f64,
    ) -> Result<Self, ActiveError> {
        let name = name.into();
        if directions.is_empty() {
            return Err(ActiveError::EmptyDirectionGroup { name });
        }
        if directions.iter().any(|d| d.iter().any(|v| !v.is_finite())) {
            return Err(ActiveError::NonFinite {
                field: "directions",
            });
        }
        if !(max_std.is_finite() && max_std > 0.0) {
            return Err(ActiveError::InvalidThreshold {
                field: "max_std",
                value: max_std,
            });
        }
        Ok(Self {
            name,
            directions,
            max_std,
        })
    }

    /// Directions along gripper-frame axes, expressed in the object tangent.
    ///
    /// `d_gripper_d_object` is $\mathrm{Ad}(T_{og}^{-1})$, the matrix that maps an object-frame
    /// tangent error to the gripper frame's tangent for a gripper fixed at $T_{og}$ on the
    /// object. `axes` are gripper-tangent unit vectors $e_i$ (e.g. `Vector6::y()` for the
    /// closing axis $y$, the sixth unit vector for yaw); the group's columns are
    /// $\mathrm{Ad}(T_{og}^{-1})^\top e_i$, so that $w_i^\top \xi = e_i^\top (\mathrm{Ad} \xi)$.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// let g = nbv_active::stopping::DirectionGroup::gripper_axes(
    ///     "closing", &Matrix6::identity(), &[Vector6::y()], 0.001)?;
    /// approx::assert_relative_eq!(g.directions()[0].as_slice(), Vector6::y().as_slice());
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn gripper_axes(
        name: impl Into<String>,
        d_gripper_d_object: &Matrix6<f64>,
        axes: &[Vector6<f64>],
        max_std: f64,
    ) -> Result<Self, ActiveError> {
        let m_t = d_gripper_d_object.transpose();
        Self::try_new(name, axes.iter().map(|e| m_t * e).collect(), max_std)
    }

    /// The group's name (used in stopping reasons).
    ///
    /// ```
    /// let g = nbv_active::stopping::DirectionGroup::try_new("yaw", vec![nalgebra::Vector6::z()], 0.1)?;
    /// assert_eq!(g.name(), "yaw");
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The columns of $W$.
    ///
    /// ```
    /// let g = nbv_active::stopping::DirectionGroup::try_new("z", vec![nalgebra::Vector6::z()], 0.1)?;
    /// assert_eq!(g.directions().len(), 1);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn directions(&self) -> &[Vector6<f64>] {
        &self.directions
    }

    /// The threshold $\tau$ on the standard deviation.
    ///
    /// ```
    /// let g = nbv_active::stopping::DirectionGroup::try_new("z", vec![nalgebra::Vector6::z()], 0.1)?;
    /// approx::assert_relative_eq!(g.max_std(), 0.1);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn max_std(&self) -> f64 {
        self.max_std
    }

    /// The worst standard deviation $\sqrt{\lambda_{\max}(W^\top \Sigma W)}$ under `covariance`.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// let cov = Matrix6::from_diagonal(&Vector6::new(4.0, 9.0, 1.0, 1.0, 1.0, 1.0));
    /// let g = nbv_active::stopping::DirectionGroup::try_new("xy", vec![Vector6::x(), Vector6::y()], 1.0)?;
    /// approx::assert_relative_eq!(g.worst_std(&cov), 3.0, epsilon = 1e-12);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn worst_std(&self, covariance: &Matrix6<f64>) -> f64 {
        let k = self.directions.len();
        let wtsw = DMatrix::from_fn(k, k, |i, j| {
            (self.directions[i].transpose() * covariance * self.directions[j])[(0, 0)]
        });
        let sym = (&wtsw + wtsw.transpose()) * 0.5;
        let lambda_max = SymmetricEigen::new(sym)
            .eigenvalues
            .iter()
            .copied()
            .fold(0.0f64, f64::max);
        lambda_max.max(0.0).sqrt()
    }
}

/// One group's outcome in a [`DirectionStdRule`] check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DirectionGroupStatus {
    /// The group's name.
    pub name: String,
    /// The worst standard deviation along the group.
    pub worst_std: f64,
    /// The group's threshold.
    pub max_std: f64,
    /// `worst_std <= max_std`.
    pub satisfied: bool,
}

/// Standard deviation along task-critical directions below thresholds (all groups).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "checked::DirectionStdRuleFile")]
pub struct DirectionStdRule {
    groups: Vec<DirectionGroup>,
}

impl DirectionStdRule {
    /// A rule satisfied when every group is; `groups` must be non-empty.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// use nbv_active::stopping::{DirectionGroup, DirectionStdRule};
    /// let rule = DirectionStdRule::try_new(vec![
    ///     DirectionGroup::try_new("closing", vec![Vector6::y()], 0.002)?,
    ///     DirectionGroup::try_new("yaw", vec![Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0)], 0.02)?,
    /// ])?;
    /// let cov = Matrix6::from_diagonal(&Vector6::new(1.0, 1e-6, 1.0, 1.0, 1.0, 1e-4));
    /// let status = rule.evaluate(&cov);
    /// assert!(status.iter().all(|s| s.satisfied));
    /// approx::assert_relative_eq!(status[0].worst_std, 1e-3, epsilon = 1e-12);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn try_new(groups: Vec<DirectionGroup>) -> Result<Self, ActiveError> {
        if groups.is_empty() {
            return Err(ActiveError::EmptyDirectionGroup {
                name: "(rule has no groups)".into(),
            });
        }
        Ok(Self { groups })
    }

    /// The rule's groups.
    ///
    /// ```
    /// use nbv_active::stopping::{DirectionGroup, DirectionStdRule};
    /// let g = DirectionGroup::try_new("x", vec![nalgebra::Vector6::x()], 1.0)?;
    /// assert_eq!(DirectionStdRule::try_new(vec![g])?.groups().len(), 1);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn groups(&self) -> &[DirectionGroup] {
        &self.groups
    }

    /// Each group's worst standard deviation and whether it meets its threshold.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// use nbv_active::stopping::{DirectionGroup, DirectionStdRule};
    /// let rule = DirectionStdRule::try_new(vec![DirectionGroup::try_new("x", vec![Vector6::x()], 0.5)?])?;
    /// let s = rule.evaluate(&Matrix6::identity());
    /// assert!(!s[0].satisfied);
    /// approx::assert_relative_eq!(s[0].worst_std, 1.0, epsilon = 1e-12);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn evaluate(&self, covariance: &Matrix6<f64>) -> Vec<DirectionGroupStatus> {
        self.groups
            .iter()
            .map(|g| {
                let worst_std = g.worst_std(covariance);
                DirectionGroupStatus {
                    name: g.name.clone(),
                    worst_std,
                    max_std: g.max_std,
                    satisfied: worst_std <= g.max_std,
                }
            })
            .collect()
    }

    /// Whether every group meets its threshold.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// use nbv_active::stopping::{DirectionGroup, DirectionStdRule};
    /// let rule = DirectionStdRule::try_new(vec![DirectionGroup::try_new("x", vec![Vector6::x()], 2.0)?])?;
    /// assert!(rule.is_satisfied(&Matrix6::identity()));
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn is_satisfied(&self, covariance: &Matrix6<f64>) -> bool {
        self.evaluate(covariance).iter().all(|s| s.satisfied)
    }
}

/// Where in the tangent at the belief's mean the manipulation plan succeeds.
///
/// The plan is made for the mean pose $\bar T$. If the object is really at
/// $T = \bar T \cdot \mathrm{Exp}(\xi)$, a gripper planned at $\bar T T_{og}$ ends at the true
/// object's $\mathrm{Exp}(-\xi) T_{og}$, whose error in the gripper frame is exactly
/// $-\mathrm{Ad}(T_{og}^{-1}) \xi$; so tolerance boxes in the gripper frame are linear in
/// $\xi$ and the Gaussian bounds below need no further linearisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    try_from = "checked::SuccessRegionFile"
)]
pub enum SuccessRegion {
    /// $\lvert (M \xi)_i \rvert \le h_i$ for every `i` with a finite half-width
    /// (`f64::INFINITY` leaves a coordinate unconstrained). $M$ is typically
    /// $\mathrm{Ad}(T_{og}^{-1})$, or the identity for a box in the object tangent.
    Box {
        /// Map from the object tangent to the box's coordinates (file: row-major 6×6).
        #[serde(with = "fixed_serde::mat6")]
        d_box_d_xi: Matrix6<f64>,
        /// Positive half-widths $h_i$ (metres for the first three, radians for the last three
        /// when $M$ is an adjoint). In files, `null` stands for an unconstrained axis.
        #[serde(with = "fixed_serde::vec6_or_inf")]
        half_widths: Vector6<f64>,
    },
    /// $\xi^\top A \xi \le 1$ for a symmetric positive definite $A$.
    Ellipsoid {
        /// The ellipsoid's shape matrix $A$ (file: row-major 6×6).
        #[serde(with = "fixed_serde::mat6")]
        a: Matrix6<f64>,
    },
}

impl SuccessRegion {
    /// A box, checked: half-widths positive (infinite allowed), at least one finite, map finite.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// let inf = f64::INFINITY;
    /// let b = nbv_active::stopping::SuccessRegion::try_box(
    ///     Matrix6::identity(), Vector6::new(0.01, 0.005, inf, inf, inf, 0.05))?;
    /// assert!(b.contains(&Vector6::new(0.009, -0.004, 3.0, 1.0, 0.0, 0.0)));
    /// assert!(!b.contains(&Vector6::new(0.0, 0.006, 0.0, 0.0, 0.0, 0.0)));
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn try_box(
        d_box_d_xi: Matrix6<f64>,
        half_widths: Vector6<f64>,
    ) -> Result<Self, ActiveError> {
        if d_box_d_xi.iter().any(|v| !v.is_finite()) {
            return Err(ActiveError::NonFinite {
                field: "success box d_box_d_xi",
            });
        }
        for (i, h) in half_widths.iter().enumerate() {
            if h.is_nan() || *h <= 0.0 {
                return Err(ActiveError::InvalidHalfWidth {
                    index: i,
                    value: *h,
                });
            }
        }
        if half_widths.iter().all(|h| h.is_infinite()) {
            return Err(ActiveError::InvalidHalfWidth {
                index: 0,
                value: f64::INFINITY,
            });
        }
        Ok(Self::Box {
            d_box_d_xi,
            half_widths,
        })
    }

    /// A tolerance box in the frame of a gripper fixed at `t_object_gripper` on the object:
    /// $\lvert (\mathrm{Ad}(T_{og}^{-1}) \xi)_i \rvert \le h_i$, i.e. the gripper's own tangent
    /// error (translation in the gripper frame first, metres, then rotation, radians) inside
    /// `half_widths` (checked as in [`SuccessRegion::try_box`]). The map is
    /// [`d_gripper_d_object`]; see section 4.2 of `docs/derivations/estimation-and-stopping.md`.
    ///
    /// ```
    /// use nalgebra::{Vector3, Vector6};
    /// use pose_belief::Se3;
    /// // A gripper 10 cm above the object: a 0.01 rad roll error of the object moves the
    /// // gripper by 1 mm sideways in its own frame.
    /// let t_og = Se3::from_translation(Vector3::new(0.0, 0.0, 0.1));
    /// let b = nbv_active::stopping::SuccessRegion::try_gripper_box(&t_og, Vector6::new(
    ///     0.0011, 0.0011, 0.0011, 0.02, 0.02, 0.02))?;
    /// assert!(b.contains(&Vector6::new(0.0, 0.0, 0.0, 0.01, 0.0, 0.0)));
    /// assert!(!b.contains(&Vector6::new(0.0, 0.0, 0.0, 0.012, 0.0, 0.0)));
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn try_gripper_box(
        t_object_gripper: &pose_belief::Se3,
        half_widths: Vector6<f64>,
    ) -> Result<Self, ActiveError> {
        Self::try_box(d_gripper_d_object(t_object_gripper), half_widths)
    }

    /// An ellipsoid $\xi^\top A \xi \le 1$, checked: `a` finite, symmetric positive definite.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// let e = nbv_active::stopping::SuccessRegion::try_ellipsoid(Matrix6::identity() * 4.0)?;
    /// assert!(e.contains(&Vector6::new(0.49, 0.0, 0.0, 0.0, 0.0, 0.0)));
    /// assert!(!e.contains(&Vector6::new(0.4, 0.4, 0.0, 0.0, 0.0, 0.0)));
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn try_ellipsoid(a: Matrix6<f64>) -> Result<Self, ActiveError> {
        covariance_factor(&a, "success ellipsoid A")?;
        Ok(Self::Ellipsoid {
            a: (a + a.transpose()) * 0.5,
        })
    }

    /// Whether the tangent error `xi` is inside the region (the plan succeeds).
    ///
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// let e = nbv_active::stopping::SuccessRegion::try_ellipsoid(Matrix6::identity())?;
    /// assert!(e.contains(&Vector6::zeros()));
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn contains(&self, xi: &Vector6<f64>) -> bool {
        match self {
            Self::Box {
                d_box_d_xi,
                half_widths,
            } => {
                let e = d_box_d_xi * xi;
                e.iter().zip(half_widths.iter()).all(|(e, h)| e.abs() <= *h)
            }
            Self::Ellipsoid { a } => (xi.transpose() * a * xi)[(0, 0)] <= 1.0,
        }
    }
}

/// Which closed form produced a [`SuccessBounds`] lower bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundMethod {
    /// Exact: the region is an ellipsoid with $A \propto \Sigma^{-1}$ (chi-square CDF).
    ExactChiSquare,
    /// Ellipsoid sandwiched between two $\Sigma$-ellipsoids (chi-square CDF of $1/\lambda$).
    EigenSandwich,
    /// Box: Šidák's product of per-axis slab probabilities.
    Sidak,
    /// Box: the inscribed $\Sigma$-ellipsoid (chi-square CDF).
    InscribedEllipsoid,
}

/// Closed-form bounds $\text{lower} \le P_{\mathrm{succ}} \le \text{upper}$ under the Gaussian.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SuccessBounds {
    /// A lower bound on the success probability.
    pub lower: f64,
    /// An upper bound on the success probability.
    pub upper: f64,
    /// Where `lower` came from (the best of the available bounds).
    pub method: BoundMethod,
    /// Bonferroni's lower bound $1 - \sum_i (1 - p_i)$ for a box (never above Šidák's);
    /// `None` for ellipsoids.
    pub bonferroni_lower: Option<f64>,
}

impl SuccessBounds {
    /// The bounds as an interval.
    ///
    /// ```
    /// use nbv_active::stopping::{BoundMethod, SuccessBounds};
    /// let b = SuccessBounds { lower: 0.9, upper: 0.95, method: BoundMethod::Sidak, bonferroni_lower: None };
    /// assert!(b.interval().contains(0.92));
    /// ```
    pub fn interval(&self) -> ProportionInterval {
        ProportionInterval {
            lower: self.lower,
            upper: self.upper,
        }
    }
}

/// Relative tolerance for deciding that $A \Sigma$ is a multiple of the identity.
const PROPORTIONAL_REL_TOL: f64 = 1e-9;

/// Gaussian bounds on $P(\xi \in \text{region})$ for $\xi \sim \mathcal N(0, \Sigma)$.
///
/// * Ellipsoid $\xi^\top A \xi \le 1$: with $\lambda_{\min}, \lambda_{\max}$ the eigenvalues of
///   $L^\top A L$ ($\Sigma = L L^\top$),
///   $F_{\chi^2_6}(1/\lambda_{\max}) \le P \le F_{\chi^2_6}(1/\lambda_{\min})$, exact when
///   $A \propto \Sigma^{-1}$.
/// * Box $\lvert (M\xi)_i \rvert \le h_i$: with $s_i^2 = (M \Sigma M^\top)_{ii}$ and
///   $p_i = \mathrm{erf}(h_i / (\sqrt 2 s_i))$, Šidák gives $P \ge \prod_i p_i$; the inscribed
///   ellipsoid gives $P \ge F_{\chi^2_k}(\min_i h_i^2 / s_i^2)$; the larger is reported.
///   $P \le \min_i p_i$.
///
/// See `docs/derivations/estimation-and-stopping.md`.
///
/// ```
/// use nalgebra::{Matrix6, Vector6};
/// use nbv_active::stopping::{gaussian_success_bounds, stats::chi_square_cdf, SuccessRegion};
/// let cov = Matrix6::from_diagonal(&Vector6::new(1e-4, 4e-4, 1e-4, 1e-3, 1e-3, 2e-3));
/// // A ∝ Σ⁻¹ with radius² 9: exactly the χ²₆ CDF at 9.
/// let region = SuccessRegion::try_ellipsoid(cov.try_inverse().unwrap_or_default() / 9.0)?;
/// let b = gaussian_success_bounds(&cov, &region)?;
/// approx::assert_relative_eq!(b.lower, chi_square_cdf(9.0, 6), epsilon = 1e-9);
/// approx::assert_relative_eq!(b.upper, b.lower, epsilon = 1e-9);
/// # Ok::<(), nbv_active::ActiveError>(())
/// ```
pub fn gaussian_success_bounds(
    covariance: &Matrix6<f64>,
    region: &SuccessRegion,
) -> Result<SuccessBounds, ActiveError> {
    let l = covariance_factor(covariance, "belief covariance")?;
    match region {
        SuccessRegion::Ellipsoid { a } => {
            let b = l.transpose() * a * l;
            let eig = SymmetricEigen::new((b + b.transpose()) * 0.5).eigenvalues;
            let lmax = eig.iter().copied().fold(f64::MIN, f64::max);
            let lmin = eig.iter().copied().fold(f64::MAX, f64::min);
            if lmin.is_nan() || lmin <= PD_REL_TOL * lmax {
                return Err(ActiveError::NotPositiveDefinite {
                    what: "success ellipsoid A",
                });
            }
            let proportional = (lmax - lmin) <= PROPORTIONAL_REL_TOL * lmax;
            Ok(SuccessBounds {
                lower: chi_square_cdf(1.0 / lmax, 6),
                upper: chi_square_cdf(1.0 / lmin, 6),
                method: if proportional {
                    BoundMethod::ExactChiSquare
                } else {
                    BoundMethod::EigenSandwich
                },
                bonferroni_lower: None,
            })
        }
        SuccessRegion::Box {
            d_box_d_xi,
            half_widths,
        } => {
            let s = d_box_d_xi * covariance * d_box_d_xi.transpose();
            let mut sidak = 1.0;
            let mut bonferroni = 1.0;
            let mut upper = 1.0f64;
            let mut min_ratio_sq = f64::INFINITY;
            let mut constrained = 0usize;
            for i in 0..6 {
                let h = half_widths[i];
                if h.is_infinite() {
                    continue;
                }
                constrained += 1;
                let sd = s[(i, i)].max(0.0).sqrt();
                let p_i = if sd == 0.0 {
                    1.0
                } else {
                    normal_within(h / sd)
                };
                sidak *= p_i;
                bonferroni -= 1.0 - p_i;
                upper = upper.min(p_i);
                min_ratio_sq = min_ratio_sq.min(if sd == 0.0 {
                    f64::INFINITY
                } else {
                    (h / sd).powi(2)
                });
            }
            // The inscribed ellipsoid lives in the constrained coordinates (dimension k).
            // If M Σ Mᵀ restricted to them is singular the ellipsoid bound still holds
            // (degenerate directions have zero spread).
            let inscribed = chi_square_cdf(min_ratio_sq, constrained);
            let (lower, method) = if inscribed > sidak {
                (inscribed, BoundMethod::InscribedEllipsoid)
            } else {
                (sidak, BoundMethod::Sidak)
            };
            Ok(SuccessBounds {
                lower,
                upper,
                method,
                bonferroni_lower: Some(bonferroni.max(0.0)),
            })
        }
    }
}

/// How a binomial interval is formed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntervalKind {
    /// Wilson score interval.
    Wilson,
    /// Clopper–Pearson exact interval (conservative).
    ClopperPearson,
}

/// Settings for a seeded Monte Carlo estimate of $P_{\mathrm{succ}}$.
///
/// Build with [`MonteCarloSettings::try_new`]; files go through it too.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "checked::MonteCarloSettingsFile")]
pub struct MonteCarloSettings {
    /// Number of belief samples.
    pub samples: u64,
    /// Seed of the sample stream.
    pub seed: u64,
    /// Two-sided confidence level of the interval, in (0, 1).
    pub confidence: f64,
    /// Which binomial interval to report.
    pub interval: IntervalKind,
}

impl MonteCarloSettings {
    /// Checked settings: at least one sample, `confidence` strictly between 0 and 1.
    ///
    /// ```
    /// use nbv_active::stopping::{IntervalKind, MonteCarloSettings};
    /// let s = MonteCarloSettings::try_new(1000, 7, 0.99, IntervalKind::Wilson)?;
    /// approx::assert_relative_eq!(s.confidence, 0.99);
    /// assert!(MonteCarloSettings::try_new(0, 7, 0.99, IntervalKind::Wilson).is_err());
    /// assert!(MonteCarloSettings::try_new(10, 7, 1.0, IntervalKind::Wilson).is_err());
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn try_new(
        samples: u64,
        seed: u64,
        confidence: f64,
        interval: IntervalKind,
    ) -> Result<Self, ActiveError> {
        let s = Self {
            samples,
            seed,
            confidence,
            interval,
        };
        s.validate()?;
        Ok(s)
    }

    fn validate(&self) -> Result<(), ActiveError> {
        if self.samples == 0 {
            return Err(ActiveError::InvalidThreshold {
                field: "monte carlo samples",
                value: 0.0,
            });
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(ActiveError::InvalidConfidence {
                confidence: self.confidence,
            });
        }
        Ok(())
    }
}

/// A Monte Carlo estimate of a success probability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SuccessEstimate {
    /// Samples inside the success region.
    pub successes: u64,
    /// Samples drawn.
    pub samples: u64,
    /// `successes / samples`.
    pub p_hat: f64,
    /// The confidence interval at the requested level.
    pub interval: ProportionInterval,
}

/// Estimates $P(\xi \in \text{region})$ for $\xi \sim \mathcal N(0, \Sigma)$ by seeded Monte Carlo.
///
/// A belief sample is $T = \bar T \cdot \mathrm{Exp}(\xi)$; the plan's success depends on it only
/// through $\xi = \mathrm{Log}(\bar T^{-1} T)$, so the tangent is sampled directly.
///
/// ```
/// use nalgebra::{Matrix6, Vector6};
/// use nbv_active::stopping::{IntervalKind, MonteCarloSettings, SuccessRegion, monte_carlo_success};
/// let cov = Matrix6::identity();
/// let region = SuccessRegion::try_ellipsoid(Matrix6::identity() / 12.591_587)?; // χ²₆ 95 % point
/// let mc = MonteCarloSettings { samples: 2000, seed: 1, confidence: 0.999, interval: IntervalKind::Wilson };
/// let est = monte_carlo_success(&cov, &region, &mc)?;
/// assert!(est.interval.contains(0.95));
/// # Ok::<(), nbv_active::ActiveError>(())
/// ```
pub fn monte_carlo_success(
    covariance: &Matrix6<f64>,
    region: &SuccessRegion,
    settings: &MonteCarloSettings,
) -> Result<SuccessEstimate, ActiveError> {
    let l = covariance_factor(covariance, "belief covariance")?;
    monte_carlo_success_with(&l, settings, |xi| region.contains(xi))
}

/// Estimates $P_{\mathrm{succ}} = \mathbb E_b[\mathbf 1\lbrace \text{plan succeeds in } T \rbrace]$ for any
/// success predicate on the pose, by seeded Monte Carlo over belief samples
/// $T = \bar T \cdot \mathrm{Exp}(L z)$.
///
/// ```
/// use nalgebra::{Matrix6, Vector6};
/// use nbv_active::stopping::{IntervalKind, MonteCarloSettings, monte_carlo_success_pose};
/// use pose_belief::{PoseGaussian, Se3};
/// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
/// // The plan succeeds when the object's x offset is within 2 cm (2σ): P = 0.9545.
/// let mc = MonteCarloSettings { samples: 4000, seed: 5, confidence: 0.999, interval: IntervalKind::Wilson };
/// let est = monte_carlo_success_pose(&belief, &mc, |t| belief.tangent_of(t)[0].abs() <= 0.02)?;
/// assert!(est.interval.contains(0.9545));
/// approx::assert_abs_diff_eq!(est.p_hat, 0.9545, epsilon = 0.02);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn monte_carlo_success_pose(
    belief: &pose_belief::PoseGaussian,
    settings: &MonteCarloSettings,
    mut succeeds: impl FnMut(&pose_belief::Se3) -> bool,
) -> Result<SuccessEstimate, ActiveError> {
    let mean = *belief.mean();
    monte_carlo_success_with(belief.cholesky_lower(), settings, |xi| {
        succeeds(&mean.compose(&pose_belief::Se3::exp(xi)))
    })
}

/// Monte Carlo with any success predicate on the tangent error, given the covariance factor.
pub(crate) fn monte_carlo_success_with(
    l: &Matrix6<f64>,
    settings: &MonteCarloSettings,
    mut succeeds: impl FnMut(&Vector6<f64>) -> bool,
) -> Result<SuccessEstimate, ActiveError> {
    if settings.samples == 0 {
        return Err(ActiveError::InvalidBinomialCounts {
            successes: 0,
            trials: 0,
        });
    }
    let mut rng = StdRng::seed_from_u64(settings.seed);
    let mut successes = 0u64;
    for _ in 0..settings.samples {
        let xi = tangent_sample(l, &mut rng);
        if succeeds(&xi) {
            successes += 1;
        }
    }
    let interval = match settings.interval {
        IntervalKind::Wilson => {
            stats::wilson_interval(successes, settings.samples, settings.confidence)?
        }
        IntervalKind::ClopperPearson => {
            clopper_pearson_interval(successes, settings.samples, settings.confidence)?
        }
    };
    Ok(SuccessEstimate {
        successes,
        samples: settings.samples,
        p_hat: successes as f64 / settings.samples as f64,
        interval,
    })
}

/// How a [`SuccessRule`] decides $P_{\mathrm{succ}} \ge \rho$.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    expecting = "an estimator object {\"kind\": \"gaussian_lower_bound\" | \"monte_carlo\", ...}"
)]
pub enum SuccessEstimator {
    /// Stop when the closed-form Gaussian lower bound reaches $\rho$ (conservative, no sampling).
    GaussianLowerBound,
    /// Stop when the Monte Carlo interval's lower end reaches $\rho$.
    MonteCarlo(MonteCarloSettings),
}

/// $P_{\mathrm{succ}} \ge \rho$ for a success region in the tangent at the belief's mean.
///
/// Build with [`SuccessRule::try_new`]; files go through it too.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "checked::SuccessRuleFile")]
pub struct SuccessRule {
    /// Where the plan succeeds.
    pub region: SuccessRegion,
    /// The required success probability $\rho$ in (0, 1).
    pub min_probability: f64,
    /// How the probability is bounded.
    pub estimator: SuccessEstimator,
}

impl SuccessRule {
    /// A checked rule: `min_probability` strictly between 0 and 1, Monte Carlo settings valid.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// use nbv_active::stopping::{SuccessEstimator, SuccessRegion, SuccessRule};
    /// let region = SuccessRegion::try_box(Matrix6::identity(), Vector6::repeat(0.01))?;
    /// let rule = SuccessRule::try_new(region.clone(), 0.95, SuccessEstimator::GaussianLowerBound)?;
    /// approx::assert_relative_eq!(rule.min_probability, 0.95);
    /// let err = SuccessRule::try_new(region, 1.5, SuccessEstimator::GaussianLowerBound);
    /// assert!(err.is_err_and(|e| e.to_string().contains("min_probability")));
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn try_new(
        region: SuccessRegion,
        min_probability: f64,
        estimator: SuccessEstimator,
    ) -> Result<Self, ActiveError> {
        if !(min_probability > 0.0 && min_probability < 1.0) {
            return Err(ActiveError::InvalidProbability {
                field: "min_probability",
                value: min_probability,
            });
        }
        if let SuccessEstimator::MonteCarlo(settings) = &estimator {
            settings.validate()?;
        }
        Ok(Self {
            region,
            min_probability,
            estimator,
        })
    }

    /// A conservative lower confidence value for $P_{\mathrm{succ}}$ under `covariance`:
    /// the Gaussian lower bound or the Monte Carlo interval's lower end.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// use nbv_active::stopping::{SuccessEstimator, SuccessRegion, SuccessRule};
    /// let rule = SuccessRule {
    ///     region: SuccessRegion::try_box(Matrix6::identity(), Vector6::repeat(3.0))?,
    ///     min_probability: 0.9,
    ///     estimator: SuccessEstimator::GaussianLowerBound,
    /// };
    /// // Six independent unit-variance axes inside ±3σ: Šidák is exact, 0.9973⁶.
    /// let p = rule.lower_probability(&Matrix6::identity())?;
    /// approx::assert_relative_eq!(p, 0.997_300_203_936_74f64.powi(6), epsilon = 1e-10);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn lower_probability(&self, covariance: &Matrix6<f64>) -> Result<f64, ActiveError> {
        match &self.estimator {
            SuccessEstimator::GaussianLowerBound => {
                Ok(gaussian_success_bounds(covariance, &self.region)?.lower)
            }
            SuccessEstimator::MonteCarlo(s) => {
                Ok(monte_carlo_success(covariance, &self.region, s)?
                    .interval
                    .lower)
            }
        }
    }
}

/// Where the loop is, for budget rules.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LoopProgress {
    /// Views observed so far.
    pub views_taken: usize,
    /// Total cost of the views observed so far.
    pub total_cost: f64,
}

/// A stopping rule: confidence thresholds, budgets, or a combination.
///
/// Read from JSON through the same checks as the `try_` constructors (a negative cost
/// budget, an empty `any_of`, a probability outside (0, 1), a non-positive threshold are
/// errors that name the field).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    try_from = "checked::StoppingRuleFile"
)]
pub enum StoppingRule {
    /// Stop when all direction groups are below their thresholds.
    DirectionStd(DirectionStdRule),
    /// Stop when the success probability is at least $\rho$.
    SuccessProbability(Box<SuccessRule>),
    /// Stop when the probability that the MSSD or ADD-S of the belief mean is within a
    /// threshold is at least $\rho$ (needs the object model: [`StoppingRule::check_with_model`]).
    PoseError(Box<PoseErrorRule>),
    /// Stop after this many views.
    MaxViews {
        /// The view budget.
        views: usize,
    },
    /// Stop once the total cost reaches this budget.
    MaxCost {
        /// The cost budget (same units as view costs).
        cost: f64,
    },
    /// Stop as soon as any of these rules says stop (the first one, in order, is reported).
    AnyOf {
        /// The rules.
        rules: Vec<StoppingRule>,
    },
}

/// Why a loop stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum StopReason {
    /// Every direction group met its threshold.
    DirectionStdReached {
        /// Each group's worst standard deviation and threshold.
        groups: Vec<DirectionGroupStatus>,
    },
    /// The success probability's lower value reached $\rho$.
    SuccessProbabilityReached {
        /// The lower value that met the threshold.
        lower_probability: f64,
        /// The threshold $\rho$.
        min_probability: f64,
    },
    /// The Monte Carlo lower value of $P(e \le \tau)$ reached $\rho$.
    PoseErrorReached {
        /// `mssd` or `add_s`.
        metric: PoseMetric,
        /// The threshold $\tau$, metres.
        max_error: f64,
        /// The interval's lower end that met the threshold.
        lower_probability: f64,
        /// The point estimate.
        p_hat: f64,
        /// The threshold $\rho$.
        min_probability: f64,
    },
    /// The view budget is used up.
    ViewBudget {
        /// Views taken.
        views_taken: usize,
    },
    /// The cost budget is used up: the total cost reached it, or no view that is left fits
    /// in what remains of it.
    CostBudget {
        /// Total cost spent.
        total_cost: f64,
    },
    /// No candidate view is left to take.
    NoViewsLeft,
}

impl StoppingRule {
    /// A cost budget, checked: positive and finite.
    ///
    /// ```
    /// use nbv_active::stopping::StoppingRule;
    /// assert_eq!(StoppingRule::try_max_cost(2.5)?, StoppingRule::MaxCost { cost: 2.5 });
    /// assert!(StoppingRule::try_max_cost(-1.0).is_err());
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn try_max_cost(cost: f64) -> Result<Self, ActiveError> {
        if !(cost.is_finite() && cost > 0.0) {
            return Err(ActiveError::InvalidThreshold {
                field: "max_cost cost",
                value: cost,
            });
        }
        Ok(Self::MaxCost { cost })
    }

    /// Any of `rules`, checked: at least one rule.
    ///
    /// ```
    /// use nbv_active::stopping::StoppingRule;
    /// let r = StoppingRule::try_any_of(vec![StoppingRule::MaxViews { views: 3 }])?;
    /// assert!(matches!(r, StoppingRule::AnyOf { ref rules } if rules.len() == 1));
    /// assert!(StoppingRule::try_any_of(vec![]).is_err());
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn try_any_of(rules: Vec<StoppingRule>) -> Result<Self, ActiveError> {
        if rules.is_empty() {
            return Err(ActiveError::InvalidParameter {
                parameter: "any_of rules",
                reason: "needs at least one rule".into(),
            });
        }
        Ok(Self::AnyOf { rules })
    }

    /// The tightest cost budget in the rule, if any (views that would exceed what is left of
    /// it are not taken).
    ///
    /// ```
    /// use nbv_active::stopping::StoppingRule;
    /// let rule = StoppingRule::AnyOf { rules: vec![
    ///     StoppingRule::MaxCost { cost: 10.0 },
    ///     StoppingRule::MaxCost { cost: 4.0 },
    /// ]};
    /// approx::assert_relative_eq!(rule.cost_budget().unwrap_or(0.0), 4.0);
    /// assert!(StoppingRule::MaxViews { views: 2 }.cost_budget().is_none());
    /// ```
    pub fn cost_budget(&self) -> Option<f64> {
        match self {
            Self::MaxCost { cost } => Some(*cost),
            Self::AnyOf { rules } => rules.iter().filter_map(Self::cost_budget).reduce(f64::min),
            _ => None,
        }
    }

    /// Checks the rule; `Some(reason)` means stop.
    ///
    /// ```
    /// use nalgebra::Matrix6;
    /// use nbv_active::stopping::{LoopProgress, StopReason, StoppingRule};
    /// let rule = StoppingRule::AnyOf { rules: vec![
    ///     StoppingRule::MaxViews { views: 3 },
    ///     StoppingRule::MaxCost { cost: 10.0 },
    /// ]};
    /// let p = LoopProgress { views_taken: 2, total_cost: 12.5 };
    /// let reason = rule.check(&Matrix6::identity(), &p)?;
    /// assert_eq!(reason, Some(StopReason::CostBudget { total_cost: 12.5 }));
    /// approx::assert_relative_eq!(p.total_cost, 12.5);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn check(
        &self,
        covariance: &Matrix6<f64>,
        progress: &LoopProgress,
    ) -> Result<Option<StopReason>, ActiveError> {
        self.check_with_model(covariance, progress, None)
    }

    /// Whether the rule (or one of its parts) is a [`StoppingRule::PoseError`], which needs the
    /// object model.
    ///
    /// ```
    /// use nbv_active::stopping::StoppingRule;
    /// assert!(!StoppingRule::MaxViews { views: 1 }.needs_model());
    /// ```
    pub fn needs_model(&self) -> bool {
        match self {
            Self::PoseError(_) => true,
            Self::AnyOf { rules } => rules.iter().any(Self::needs_model),
            _ => false,
        }
    }

    /// [`StoppingRule::check`] with the object model the pose-error rules need.
    ///
    /// Errors: a [`StoppingRule::PoseError`] without a model, and [`StoppingRule::check`]'s.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Point3};
    /// use fisher::symmetry::ObjectSymmetries;
    /// use nbv_active::stopping::*;
    /// let mc = MonteCarloSettings::try_new(500, 1, 0.95, IntervalKind::Wilson)?;
    /// let rule = StoppingRule::PoseError(Box::new(PoseErrorRule::try_new(PoseMetric::Mssd, 0.01, 0.9, mc)?));
    /// let model = PoseErrorModel::try_new(vec![Point3::new(0.05, 0.0, 0.0)], &ObjectSymmetries::none())?;
    /// let tight = Matrix6::identity() * 1e-8;
    /// let reason = rule.check_with_model(&tight, &LoopProgress::default(), Some(&model))?;
    /// assert!(matches!(reason, Some(StopReason::PoseErrorReached { .. })));
    /// assert!(rule.check(&tight, &LoopProgress::default()).is_err());
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn check_with_model(
        &self,
        covariance: &Matrix6<f64>,
        progress: &LoopProgress,
        model: Option<&PoseErrorModel>,
    ) -> Result<Option<StopReason>, ActiveError> {
        self.check_belief(
            &Committed {
                covariance,
                quotient_covariance: covariance,
                weight: 1.0,
                spread: covariance,
            },
            progress,
            model,
        )
    }

    /// [`StoppingRule::check_with_model`] for a belief of competing hypotheses, the robot
    /// committing to the heaviest one, $d$ (`docs/derivations/hypotheses.md` §7):
    ///
    /// - the success-probability and pose-error rules use $w_d \, P_d$, a lower bound on
    ///   the mixture's probability of success (success under another hypothesis is
    ///   counted as failure), $P_d$ being the rule's lower value under hypothesis $d$'s
    ///   Gaussian;
    /// - the direction-std rule reads the mixture's second moment about $d$'s mean
    ///   ([`crate::hypotheses::mixture_second_moment`]), so a competing hypothesis far away
    ///   keeps it from stopping until its weight is small;
    /// - the budget rules are unchanged.
    ///
    /// With a symmetry `quotient` (the object's continuous symmetries,
    /// [`fisher::symmetry::ObjectSymmetries::quotient`]), the direction-std and
    /// success-probability rules read covariances carried into it and back
    /// ([`SymmetryQuotient::tangent_covariance`]: no spread along the symmetry, which no
    /// view can reduce and no grasp cares about); the pose-error rules already minimise over
    /// the symmetries and read the full covariance.
    ///
    /// With one hypothesis and no quotient it is [`StoppingRule::check_with_model`] on its
    /// covariance, bit for bit.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
    /// use nbv_active::stopping::{DirectionGroup, DirectionStdRule, LoopProgress, StoppingRule};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let rule = StoppingRule::DirectionStd(DirectionStdRule::try_new(vec![
    ///     DirectionGroup::try_new("x", vec![nalgebra::Vector6::x()], 0.005)?,
    /// ])?);
    /// let at = |x, w| PoseHypothesis { weight: w, belief: PoseGaussian::try_new(Se3::from_translation(Vector3::new(x, 0.0, 0.0)), Matrix6::identity() * 1e-6).unwrap() };
    /// let p = LoopProgress::default();
    /// // 1 mm each, but a rival 10 cm away with weight 0.2: not yet.
    /// let two = PoseHypotheses::try_new(vec![at(0.0, 0.8), at(0.1, 0.2)])?;
    /// assert!(rule.check_hypotheses(&two, None, &p, None)?.is_none());
    /// // The rival at weight 1e-4 adds only (1 mm)² of variance: stop.
    /// let two = PoseHypotheses::try_new(vec![at(0.0, 1.0 - 1e-4), at(0.1, 1e-4)])?;
    /// assert!(rule.check_hypotheses(&two, None, &p, None)?.is_some());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn check_hypotheses(
        &self,
        hypotheses: &nbv::hypotheses::PoseHypotheses,
        quotient: Option<&SymmetryQuotient>,
        progress: &LoopProgress,
        model: Option<&PoseErrorModel>,
    ) -> Result<Option<StopReason>, ActiveError> {
        let dominant = &hypotheses.hypotheses()[hypotheses.dominant()];
        let covariance = dominant.belief.covariance();
        if hypotheses.hypotheses().len() == 1 && quotient.is_none() {
            return self.check_with_model(covariance, progress, model);
        }
        let spread = crate::hypotheses::mixture_second_moment(hypotheses);
        let (quotient_covariance, spread) = match quotient {
            Some(q) => (
                q.tangent_covariance(covariance),
                q.tangent_covariance(&spread),
            ),
            None => (*covariance, spread),
        };
        self.check_belief(
            &Committed {
                covariance,
                quotient_covariance: &quotient_covariance,
                weight: dominant.weight,
                spread: &spread,
            },
            progress,
            model,
        )
    }

    fn check_belief(
        &self,
        belief: &Committed<'_>,
        progress: &LoopProgress,
        model: Option<&PoseErrorModel>,
    ) -> Result<Option<StopReason>, ActiveError> {
        let covariance = belief.covariance;
        Ok(match self {
            Self::PoseError(rule) => {
                let model = model.ok_or_else(|| ActiveError::InvalidParameter {
                    parameter: "stopping rule",
                    reason: format!(
                        "the {} rule needs the object's model points and symmetries",
                        rule.metric.name()
                    ),
                })?;
                let estimate = rule.estimate(covariance, model)?;
                let lower = belief.weight * estimate.interval.lower;
                (lower >= rule.min_probability).then_some(StopReason::PoseErrorReached {
                    metric: rule.metric,
                    max_error: rule.max_error,
                    lower_probability: lower,
                    p_hat: belief.weight * estimate.p_hat,
                    min_probability: rule.min_probability,
                })
            }
            Self::DirectionStd(rule) => {
                let groups = rule.evaluate(belief.spread);
                groups
                    .iter()
                    .all(|g| g.satisfied)
                    .then_some(StopReason::DirectionStdReached { groups })
            }
            Self::SuccessProbability(rule) => {
                let lower = belief.weight * rule.lower_probability(belief.quotient_covariance)?;
                (lower >= rule.min_probability).then_some(StopReason::SuccessProbabilityReached {
                    lower_probability: lower,
                    min_probability: rule.min_probability,
                })
            }
            Self::MaxViews { views } => {
                (progress.views_taken >= *views).then_some(StopReason::ViewBudget {
                    views_taken: progress.views_taken,
                })
            }
            Self::MaxCost { cost } => {
                (progress.total_cost >= *cost).then_some(StopReason::CostBudget {
                    total_cost: progress.total_cost,
                })
            }
            Self::AnyOf { rules } => {
                for r in rules {
                    if let Some(reason) = r.check_belief(belief, progress, model)? {
                        return Ok(Some(reason));
                    }
                }
                None
            }
        })
    }
}

/// What the belief-dependent rules read: the committed hypothesis's covariance (in full
/// for the pose-error rules, carried through the symmetry quotient for the
/// success-probability rule) and weight, and the spread about its mean (through the
/// quotient too); all three are the covariance itself for one Gaussian and no symmetry.
struct Committed<'a> {
    covariance: &'a Matrix6<f64>,
    quotient_covariance: &'a Matrix6<f64>,
    weight: f64,
    spread: &'a Matrix6<f64>,
}
