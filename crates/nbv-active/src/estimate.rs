//! Belief update from measured pixels: Gauss–Newton on SE(3) with the prior as a factor.
//!
//! Given a prior [`PoseGaussian`] on `T_world_object`, a view (`T_world_camera` and the
//! [`Camera`]) and measured pixels of the object's points with known correspondence,
//! [`update_belief`] finds the maximum a posteriori pose by Gauss–Newton in the right
//! tangent ($T = T_k \cdot \mathrm{Exp}(\delta)$) and returns the Laplace posterior: the
//! new mean and the inverse Gauss–Newton Hessian, in the tangent at the new mean.
//!
//! Also here: the pose-pipeline adapter ([`laplace_belief`], a covariance for a pose from PnP
//! or a learned estimator) and the conversion from OpenCV's `(rvec, tvec)`
//! ([`t_world_object_from_opencv`]).
//!
//! Derivation: `docs/derivations/estimation-and-stopping.md`, section 2.

use camera::{Camera, ObjectPoints, PixelNoise, ViewProjector};
use nalgebra::{Matrix6, Vector2, Vector6};
use pose_belief::{PoseGaussian, Se3};
use serde::{Deserialize, Serialize};

use crate::ActiveError;

/// Default iteration cap for Gauss–Newton (it converges in 2–5 iterations from a sane prior).
pub const DEFAULT_MAX_ITERATIONS: usize = 20;
/// Default convergence tolerance on the tangent step norm $\Vert \delta \Vert$ (mixed m / rad;
/// far below any pose noise this project deals with).
pub const DEFAULT_STEP_TOLERANCE: f64 = 1e-10;
/// Step halvings tried when a Gauss–Newton step increases the cost.
const MAX_STEP_HALVINGS: usize = 12;

/// One measured pixel of the object point with index `point_index`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelMeasurement {
    /// Index into the object's points.
    pub point_index: usize,
    /// Measured pixel $(u, v)$.
    pub uv: Vector2<f64>,
}

/// Settings of the belief update.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UpdateSettings {
    /// Pixel noise standard deviation, per axis (pixels).
    pub sigma_px: f64,
    /// Huber threshold on the per-point residual norm, in pixels; `None` for least squares.
    pub huber_px: Option<f64>,
    /// Gauss–Newton iteration cap.
    pub max_iterations: usize,
    /// Convergence tolerance on $\Vert \delta \Vert$.
    pub step_tolerance: f64,
}

impl UpdateSettings {
    /// Least squares with the default iteration cap and tolerance.
    ///
    /// ```
    /// let s = nbv_active::estimate::UpdateSettings::new(0.5);
    /// approx::assert_relative_eq!(s.sigma_px, 0.5);
    /// assert!(s.huber_px.is_none());
    /// ```
    pub fn new(sigma_px: f64) -> Self {
        Self {
            sigma_px,
            huber_px: None,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            step_tolerance: DEFAULT_STEP_TOLERANCE,
        }
    }

    /// The same settings with a Huber threshold (pixels).
    ///
    /// ```
    /// let s = nbv_active::estimate::UpdateSettings::new(1.0).with_huber_px(3.0);
    /// assert_eq!(s.huber_px, Some(3.0));
    /// ```
    pub fn with_huber_px(mut self, huber_px: f64) -> Self {
        self.huber_px = Some(huber_px);
        self
    }

    fn validate(&self) -> Result<(), ActiveError> {
        if !(self.sigma_px.is_finite() && self.sigma_px > 0.0) {
            return Err(ActiveError::InvalidThreshold {
                field: "sigma_px",
                value: self.sigma_px,
            });
        }
        if let Some(k) = self.huber_px
            && !(k.is_finite() && k > 0.0)
        {
            return Err(ActiveError::InvalidThreshold {
                field: "huber_px",
                value: k,
            });
        }
        if !(self.step_tolerance.is_finite() && self.step_tolerance > 0.0) {
            return Err(ActiveError::InvalidThreshold {
                field: "step_tolerance",
                value: self.step_tolerance,
            });
        }
        if self.max_iterations == 0 {
            return Err(ActiveError::InvalidThreshold {
                field: "max_iterations",
                value: 0.0,
            });
        }
        Ok(())
    }
}

/// How the Gauss–Newton iteration of [`update_belief`] ended.
///
/// ```
/// use nbv_active::estimate::UpdateOutcome;
/// assert_eq!(serde_json::to_string(&UpdateOutcome::NoDescent)?, "\"no_descent\"");
/// # Ok::<(), serde_json::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum UpdateOutcome {
    /// An accepted step was shorter than `step_tolerance`.
    Converged,
    /// No step along the Gauss–Newton direction, down to 2⁻¹² of it, was accepted
    /// (each raised the cost or left a measured point unprojectable). The iterate is
    /// then either a minimum to the precision the cost is computed with, or a point
    /// where the objective is not smooth (a point at the near plane or the lens
    /// domain's edge); the posterior is linearised there either way.
    NoDescent,
    /// `max_iterations` steps were taken and the last was not below the tolerance.
    IterationCap,
}

/// The outcome of [`update_belief`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateReport {
    /// The posterior: the MAP pose and the inverse Hessian in the tangent at it.
    pub posterior: PoseGaussian,
    /// Gauss–Newton iterations taken.
    pub iterations: usize,
    /// How the iteration ended.
    pub outcome: UpdateOutcome,
    /// Measurements used at the solution (those whose point projects there).
    pub measurements_used: usize,
    /// Measurements left out at the prior mean, the first iterate, because their point could
    /// not be projected there (behind the near plane or outside the lens domain).
    pub points_dropped_initial: usize,
    /// Measurements left out at the solution for the same reason (not in the posterior).
    pub points_dropped: usize,
    /// Root mean square pixel residual at the solution over the measurements used (per axis,
    /// pixels).
    pub rms_residual_px: f64,
}

/// Weighted normal equations and cost at one iterate, over the measurements whose points can
/// be projected there.
struct Linearised {
    a: Matrix6<f64>,
    g: Vector6<f64>,
    cost: f64,
    sum_sq_px: f64,
    /// Measurements used (projectable at this iterate).
    used: usize,
    /// Measurements dropped because their point cannot be projected at this iterate.
    dropped: usize,
    /// The first dropped measurement, as (measurement index, point index).
    first_dropped: Option<(usize, usize)>,
}

impl Linearised {
    /// Whether `self` (a trial iterate) is no worse than `current`: fewer dropped points wins
    /// outright (bringing a point back in front of the camera is progress even though its
    /// residual adds to the cost); with as many dropped, the cost must not rise.
    fn no_worse_than(&self, current: &Self) -> bool {
        match self.dropped.cmp(&current.dropped) {
            std::cmp::Ordering::Less => true,
            std::cmp::Ordering::Greater => false,
            std::cmp::Ordering::Equal => {
                self.cost <= current.cost * (1.0 + COST_INCREASE_REL_TOL) + COST_INCREASE_ABS_TOL
            }
        }
    }
}

/// Relative slack when comparing costs of two iterates (rounding in a sum of squares).
const COST_INCREASE_REL_TOL: f64 = 1e-12;
/// Absolute slack when comparing costs (so that a zero cost compares as not increased).
const COST_INCREASE_ABS_TOL: f64 = 1e-300;

/// The IRLS weight of one point under Huber's loss on its residual norm: $w = 1$ for
/// $\Vert r \Vert \le \kappa$ and $w = \kappa / \Vert r \Vert$ beyond, with $\kappa$ =
/// `huber_px` (`None`: plain least squares, $w = 1$). The belief update uses these weights
/// both for the Gauss–Newton steps and in the reported information; see the derivation,
/// section 2.1 of `docs/derivations/estimation-and-stopping.md`.
///
/// ```
/// use nbv_active::estimate::huber_weight;
/// approx::assert_relative_eq!(huber_weight(2.0, Some(3.0)), 1.0);
/// approx::assert_relative_eq!(huber_weight(12.0, Some(3.0)), 0.25);
/// approx::assert_relative_eq!(huber_weight(12.0, None), 1.0);
/// ```
pub fn huber_weight(residual_px: f64, huber_px: Option<f64>) -> f64 {
    huber(residual_px, huber_px).0
}

/// Huber weight and loss for residual norm `s` (pixels), threshold `k`: returns (w, ρ(s²)).
fn huber(s: f64, k: Option<f64>) -> (f64, f64) {
    match k {
        Some(k) if s > k => (k / s, 2.0 * k * s - k * k),
        _ => (1.0, s * s),
    }
}

fn check_measurements(
    points: &ObjectPoints,
    measurements: &[PixelMeasurement],
) -> Result<(), ActiveError> {
    if measurements.is_empty() {
        return Err(ActiveError::NothingSeen);
    }
    check_each_measurement(points.len(), measurements)
}

/// Every measurement names a point among the `points` and has a finite pixel.
pub(crate) fn check_each_measurement(
    points: usize,
    measurements: &[PixelMeasurement],
) -> Result<(), ActiveError> {
    for (i, m) in measurements.iter().enumerate() {
        if m.point_index >= points {
            return Err(ActiveError::PointIndexOutOfRange {
                measurement: i,
                point_index: m.point_index,
                points,
            });
        }
        if !(m.uv.x.is_finite() && m.uv.y.is_finite()) {
            return Err(ActiveError::NonFiniteMeasurement { measurement: i });
        }
    }
    Ok(())
}

/// Builds $A$, $g$ and the cost at `t_world_object` (see the derivation, section 2), leaving
/// out (and counting) measurements whose point cannot be projected at this iterate.
#[allow(clippy::too_many_arguments)]
fn linearise(
    prior: &PoseGaussian,
    prior_information: &Matrix6<f64>,
    camera: &Camera,
    t_world_camera: &Se3,
    points: &ObjectPoints,
    measurements: &[PixelMeasurement],
    settings: &UpdateSettings,
    t_world_object: &Se3,
) -> Result<Linearised, ActiveError> {
    let e = prior.tangent_of(t_world_object);
    let d_e_d_delta = Se3::right_jacobian_inverse(&e);
    let w_prior = d_e_d_delta.transpose() * prior_information;
    let mut a = w_prior * d_e_d_delta;
    let mut g = w_prior * e;
    let mut cost = 0.5 * (e.transpose() * prior_information * e)[(0, 0)];
    let inv_var = 1.0 / (settings.sigma_px * settings.sigma_px);
    let view =
        ViewProjector::try_new(camera, t_world_camera, t_world_object).map_err(|source| {
            ActiveError::Camera {
                context: "projecting at a Gauss–Newton iterate",
                source,
            }
        })?;
    let mut sum_sq_px = 0.0;
    let mut used = 0;
    let mut dropped = 0;
    let mut first_dropped = None;
    for (i, m) in measurements.iter().enumerate() {
        let p = points
            .point(m.point_index)
            .ok_or(ActiveError::PointIndexOutOfRange {
                measurement: i,
                point_index: m.point_index,
                points: points.len(),
            })?;
        let Some(jac) = view.jacobians(&p) else {
            dropped += 1;
            first_dropped.get_or_insert((i, m.point_index));
            continue;
        };
        used += 1;
        let r = jac.uv - m.uv;
        let s = r.norm();
        let (w, rho) = huber(s, settings.huber_px);
        let h = jac.d_uv_d_xi_object;
        let wh = w * inv_var;
        a += h.transpose() * h * wh;
        g += h.transpose() * r * wh;
        cost += 0.5 * rho * inv_var;
        sum_sq_px += s * s;
    }
    Ok(Linearised {
        a,
        g,
        cost,
        sum_sq_px,
        used,
        dropped,
        first_dropped,
    })
}

/// The negative log posterior (up to a constant) that [`update_belief`] minimises, at
/// `t_world_object`:
/// $\tfrac12 e^\top \Sigma_0^{-1} e + \tfrac12 \sum_i \rho(\Vert r_i \Vert) / \sigma^2$ with
/// $e = \mathrm{Log}(\bar T_0^{-1} T)$ and $\rho$ the square or Huber's loss.
///
/// Fails with [`ActiveError::PointNotProjectable`] when a measured point cannot be projected at
/// `t_world_object` (the cost is not defined there).
///
/// ```
/// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
/// use nalgebra::{Matrix6, Point3, Vector2, Vector3, Vector6};
/// use nbv_active::estimate::{PixelMeasurement, UpdateSettings, map_cost};
/// use pose_belief::{PoseGaussian, Se3, So3};
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
/// let points = ObjectPoints::try_new(&[Point3::origin()], None)?;
/// let mean = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 1.0));
/// let prior = PoseGaussian::try_new(mean, Matrix6::identity() * 1e-2)?;
/// // The point is seen 3 px right of where the mean puts it; σ = 1 px.
/// let z = [PixelMeasurement { point_index: 0, uv: Vector2::new(323.0, 240.0) }];
/// let c = map_cost(&prior, &camera, &Se3::identity(), &points, &z, &UpdateSettings::new(1.0), &mean)?;
/// approx::assert_relative_eq!(c, 4.5, epsilon = 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn map_cost(
    prior: &PoseGaussian,
    camera: &Camera,
    t_world_camera: &Se3,
    points: &ObjectPoints,
    measurements: &[PixelMeasurement],
    settings: &UpdateSettings,
    t_world_object: &Se3,
) -> Result<f64, ActiveError> {
    settings.validate()?;
    check_measurements(points, measurements)?;
    let lin = linearise(
        prior,
        &prior.information(),
        camera,
        t_world_camera,
        points,
        measurements,
        settings,
        t_world_object,
    )?;
    match lin.first_dropped {
        Some((measurement, point_index)) => Err(ActiveError::PointNotProjectable {
            measurement,
            point_index,
        }),
        None => Ok(lin.cost),
    }
}

/// Updates a pose belief with measured pixels from one view (iterated EKF / Gauss–Newton).
///
/// Minimises
/// $\tfrac12 \mathrm{Log}(\bar T_0^{-1} T)^\top \Sigma_0^{-1} \mathrm{Log}(\bar T_0^{-1} T) +
/// \tfrac12 \sum_i \rho(\Vert \pi(T_{wc}^{-1} T p_i) - z_i \Vert^2 / \sigma^2)$ over
/// $T = T_k \mathrm{Exp}(\delta)$, with the prior factor's Jacobian $J_r^{-1}(e_k)$ (exact, not
/// the identity shortcut). The posterior covariance is $A^{-1}$ at the solution, in the
/// tangent at the new mean. Steps that raise the cost are halved.
///
/// A measurement whose point cannot be projected at an iterate (behind the near plane or
/// outside the lens domain, which a poor prior mean can cause) is left out of that iterate
/// and counted ([`UpdateReport::points_dropped_initial`], [`UpdateReport::points_dropped`]);
/// it rejoins as soon as an iterate projects it. A trial step is accepted when it drops fewer
/// points than the current iterate, or as many and does not raise the cost.
///
/// With Huber's loss the reported information uses the final IRLS weights
/// ([`huber_weight`]): exactly the least-squares covariance when no residual exceeds the
/// threshold, and otherwise an approximation whose bias is stated in the derivation,
/// section 2.1.
///
/// Errors: no measurements ([`ActiveError::NothingSeen`]), a bad point index, a non-finite pixel,
/// no measured point projectable at the prior mean ([`ActiveError::NoProjectableMeasurements`]),
/// a Hessian that is not positive definite (degenerate view and prior).
/// See `docs/derivations/estimation-and-stopping.md`.
///
/// ```
/// use approx::assert_relative_eq;
/// use camera::{Camera, ObjectPoints, PinholeIntrinsics, ViewProjector};
/// use nalgebra::{Matrix6, Point3, Vector3, Vector6};
/// use nbv_active::estimate::{PixelMeasurement, UpdateOutcome, UpdateSettings, update_belief};
/// use pose_belief::{PoseGaussian, Se3, So3};
///
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
/// let pts: Vec<Point3<f64>> = [(-0.1, -0.1, 0.0), (0.1, -0.1, 0.0), (0.1, 0.1, 0.05), (-0.1, 0.1, 0.0), (0.0, 0.0, 0.1)]
///     .iter().map(|&(x, y, z)| Point3::new(x, y, z)).collect();
/// let points = ObjectPoints::try_new(&pts, None)?;
/// let truth = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 1.0));
/// // Noise-free pixels at the truth; the prior mean is off by 1 cm.
/// let view = ViewProjector::try_new(&camera, &Se3::identity(), &truth)?;
/// let measurements: Vec<PixelMeasurement> = pts.iter().enumerate()
///     .map(|(i, p)| PixelMeasurement { point_index: i, uv: view.project(p, None).uv.unwrap_or_default() })
///     .collect();
/// let prior_mean = truth * Se3::exp(&Vector6::new(0.01, 0.0, 0.0, 0.0, 0.0, 0.0));
/// let prior = PoseGaussian::try_new(prior_mean, Matrix6::identity() * 1e-2)?;
/// let out = update_belief(&prior, &camera, &Se3::identity(), &points, &measurements, &UpdateSettings::new(0.5))?;
/// assert_eq!(out.outcome, UpdateOutcome::Converged);
/// // The prior (σ = 0.1) barely pulls: the posterior mean is within 0.1 mm of the truth.
/// let err = truth.inverse().compose(out.posterior.mean()).log();
/// assert_relative_eq!(err.norm(), 0.0, epsilon = 1e-4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn update_belief(
    prior: &PoseGaussian,
    camera: &Camera,
    t_world_camera: &Se3,
    points: &ObjectPoints,
    measurements: &[PixelMeasurement],
    settings: &UpdateSettings,
) -> Result<UpdateReport, ActiveError> {
    settings.validate()?;
    check_measurements(points, measurements)?;
    let prior_information = prior.information();
    let lin = |t: &Se3| {
        linearise(
            prior,
            &prior_information,
            camera,
            t_world_camera,
            points,
            measurements,
            settings,
            t,
        )
    };
    let mut t = *prior.mean();
    let mut cur = lin(&t)?;
    if cur.used == 0 {
        return Err(ActiveError::NoProjectableMeasurements {
            measurements: measurements.len(),
        });
    }
    let points_dropped_initial = cur.dropped;
    let mut iterations = 0;
    let mut outcome = UpdateOutcome::IterationCap;
    while iterations < settings.max_iterations {
        iterations += 1;
        let chol = (cur.a + cur.a.transpose()) * 0.5;
        let chol = chol.cholesky().ok_or(ActiveError::NotPositiveDefinite {
            what: "Gauss–Newton Hessian (degenerate view and prior)",
        })?;
        let delta = -chol.solve(&cur.g);
        if delta.iter().any(|v| !v.is_finite()) {
            return Err(ActiveError::NonFinite {
                field: "Gauss–Newton step",
            });
        }
        // Accept the full step when it does not raise the cost, else halve it.
        let mut step = delta;
        let mut accepted = None;
        for _ in 0..=MAX_STEP_HALVINGS {
            let cand = t.compose(&Se3::exp(&step));
            match lin(&cand) {
                Ok(next) if next.no_worse_than(&cur) => {
                    accepted = Some((cand, next));
                    break;
                }
                _ => step *= 0.5,
            }
        }
        let Some((cand, next)) = accepted else {
            outcome = UpdateOutcome::NoDescent;
            break;
        };
        t = cand;
        cur = next;
        if step.norm() < settings.step_tolerance {
            outcome = UpdateOutcome::Converged;
            break;
        }
    }
    let a = (cur.a + cur.a.transpose()) * 0.5;
    let chol = a.cholesky().ok_or(ActiveError::NotPositiveDefinite {
        what: "posterior information",
    })?;
    let covariance = chol.inverse();
    let posterior = PoseGaussian::try_new(t, (covariance + covariance.transpose()) * 0.5).map_err(
        |source| ActiveError::PoseBelief {
            context: "posterior belief",
            source,
        },
    )?;
    Ok(UpdateReport {
        posterior,
        iterations,
        outcome,
        measurements_used: cur.used,
        points_dropped_initial,
        points_dropped: cur.dropped,
        rms_residual_px: (cur.sum_sq_px / (2.0 * cur.used as f64)).sqrt(),
    })
}

/// Fisher information $J = \sum_i H_i^\top H_i / \sigma^2$ of the points a view sees at
/// `t_world_object`, and how many points it sees.
///
/// ```
/// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
/// use nalgebra::{Point3, Vector3};
/// use pose_belief::{Se3, So3};
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
/// let points = ObjectPoints::try_new(&[Point3::origin()], None)?;
/// let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 2.0));
/// let (j, seen) = nbv_active::estimate::view_information(&camera, &Se3::identity(), &t_world_object, &points, 1.0)?;
/// assert_eq!(seen, 1);
/// // du/dρx = f/z = 300 px/m, so J_xx = 300².
/// approx::assert_relative_eq!(j[(0, 0)], 90_000.0, epsilon = 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn view_information(
    camera: &Camera,
    t_world_camera: &Se3,
    t_world_object: &Se3,
    points: &ObjectPoints,
    sigma_px: f64,
) -> Result<(Matrix6<f64>, usize), ActiveError> {
    if !(sigma_px.is_finite() && sigma_px > 0.0) {
        return Err(ActiveError::InvalidThreshold {
            field: "sigma_px",
            value: sigma_px,
        });
    }
    let view =
        ViewProjector::try_new(camera, t_world_camera, t_world_object).map_err(|source| {
            ActiveError::Camera {
                context: "view information",
                source,
            }
        })?;
    let noise = PixelNoise::try_new(sigma_px).map_err(|source| ActiveError::Camera {
        context: "view information",
        source,
    })?;
    // The one fused kernel (projection, visibility, Jacobian, accumulation).
    let info = fisher::accumulate::view_information(&view, points, noise);
    Ok((info.information, info.seen))
}

/// Laplace covariance for a pose that came with none (PnP, a learned estimator):
/// $\Sigma = \sigma^2 (H^\top H)^{-1}$ at `t_world_object`, from the points the view sees.
///
/// ```
/// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
/// use nalgebra::{Point3, Vector3};
/// use pose_belief::{Se3, So3};
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
/// let pts: Vec<Point3<f64>> = [(-0.1, -0.1, 0.0), (0.1, -0.1, 0.0), (0.1, 0.1, 0.05), (-0.1, 0.1, 0.0)]
///     .iter().map(|&(x, y, z)| Point3::new(x, y, z)).collect();
/// let points = ObjectPoints::try_new(&pts, None)?;
/// let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 1.0));
/// let b = nbv_active::estimate::laplace_belief(&camera, &Se3::identity(), &t_world_object, &points, 1.0)?;
/// // Depth is the worst-determined translation for a small frontal target.
/// let s = b.std_per_axis();
/// assert!(s[2] > s[0] && s[2] > s[1]);
/// // Doubling the pixel noise doubles every standard deviation.
/// let b2 = nbv_active::estimate::laplace_belief(&camera, &Se3::identity(), &t_world_object, &points, 2.0)?;
/// approx::assert_relative_eq!(b2.std_per_axis()[2], 2.0 * s[2], max_relative = 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn laplace_belief(
    camera: &Camera,
    t_world_camera: &Se3,
    t_world_object: &Se3,
    points: &ObjectPoints,
    sigma_px: f64,
) -> Result<PoseGaussian, ActiveError> {
    let (j, seen) = view_information(camera, t_world_camera, t_world_object, points, sigma_px)?;
    if seen == 0 {
        return Err(ActiveError::NothingSeen);
    }
    let chol = ((j + j.transpose()) * 0.5)
        .cholesky()
        .ok_or(ActiveError::DegenerateView { points_seen: seen })?;
    let cov = chol.inverse();
    PoseGaussian::try_new(*t_world_object, (cov + cov.transpose()) * 0.5)
        .map_err(|_| ActiveError::DegenerateView { points_seen: seen })
}

/// Converts OpenCV's `solvePnP` output to `T_world_object`.
///
/// `rvec` is a Rodrigues vector (axis times angle) and `tvec` a translation, together the
/// object-to-camera transform $T_{co}$ ($p_c = R(\mathrm{rvec}) p_o + \mathrm{tvec}$); OpenCV's
/// camera frame is our optical frame, so $T_{wo} = T_{wc} T_{co}$.
///
/// ```
/// use approx::assert_relative_eq;
/// use nalgebra::Vector3;
/// use pose_belief::Se3;
/// // Camera at the world origin; object 1 m ahead, turned 90° about the optical axis.
/// let t = nbv_active::estimate::t_world_object_from_opencv(
///     [0.0, 0.0, std::f64::consts::FRAC_PI_2], [0.0, 0.0, 1.0], &Se3::identity())?;
/// assert_relative_eq!(t.translation().z, 1.0);
/// // The object's x axis points along the camera's y axis.
/// assert_relative_eq!((t.rotation_matrix() * Vector3::x()).y, 1.0, epsilon = 1e-15);
/// # Ok::<(), nbv_active::ActiveError>(())
/// ```
pub fn t_world_object_from_opencv(
    rvec: [f64; 3],
    tvec: [f64; 3],
    t_world_camera: &Se3,
) -> Result<Se3, ActiveError> {
    let t_camera_object =
        Se3::from_opencv_rvec_tvec(rvec, tvec).map_err(|source| ActiveError::PoseBelief {
            context: "OpenCV rvec/tvec",
            source,
        })?;
    Ok(t_world_camera.compose(&t_camera_object))
}
