//! The loop's pieces for competing pose hypotheses ([`nbv::hypotheses`]): how likely a
//! view's measured pixels are under each hypothesis, and the mixture's spread about the
//! hypothesis the robot would commit to.
//!
//! After each view the loop ([`crate::active_loop::ActiveLoop::run_hypotheses`]) reweighs
//! the hypotheses by Bayes' rule with [`measurement_log_likelihoods`], drops those below
//! [`HypothesisLoopSettings::prune_below`], updates each survivor's Gaussian with the same
//! measurements ([`crate::estimate::update_belief`]) and merges the ones that have become
//! one pose (modulo the object's symmetries). Derivation: `docs/derivations/hypotheses.md`
//! §6–7.

use camera::ViewProjector;
use nalgebra::{Matrix6, Point3, Vector6};
use nbv::hypotheses::{HypothesisOptions, PoseHypotheses};
use nbv::scorer::ViewScorer;
use pose_belief::Se3;
use serde::{Deserialize, Serialize};

use crate::ActiveError;
use crate::estimate::{PixelMeasurement, check_each_measurement};

/// How the loop scores views when the belief is a set of hypotheses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HypothesisScoring {
    /// As ranking does: $I_{\text{lower}}(z; h) + \sum_h w_h g_h$, the information about
    /// which hypothesis is true plus the weighted gain within each.
    #[default]
    Mixture,
    /// Only the heaviest hypothesis's Gaussian gain, as a planner that keeps one Gaussian
    /// would (a baseline; the weights are still updated after each view).
    Dominant,
}

/// The loop's settings for competing hypotheses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HypothesisLoopSettings {
    /// Visibility-flip probability and merge distance ([`HypothesisOptions`]).
    pub options: HypothesisOptions,
    /// Hypotheses whose weight falls below this after an update are dropped, in
    /// $[0, 1)$. Default $10^{-3}$.
    pub prune_below: f64,
    /// How views are scored.
    pub scoring: HypothesisScoring,
}

/// Default of [`HypothesisLoopSettings::prune_below`].
pub const DEFAULT_PRUNE_BELOW: f64 = 1e-3;

impl Default for HypothesisLoopSettings {
    fn default() -> Self {
        Self {
            options: HypothesisOptions::default(),
            prune_below: DEFAULT_PRUNE_BELOW,
            scoring: HypothesisScoring::Mixture,
        }
    }
}

/// One hypothesis's weight in a loop log: `label` is its index in the prior's merged set
/// (a hypothesis that absorbed others keeps the heaviest one's label).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HypothesisWeight {
    /// Index of the hypothesis in the merged prior.
    pub label: usize,
    /// Its weight, the set's weights summing to 1.
    pub weight: f64,
}

/// $\ln p(z \mid h)$ for each hypothesis $h$: the likelihood of the measured pixels `z` of
/// view `t_world_camera` under the linear-Gaussian model that ranking scores with.
///
/// Each object point falls in one of four cases under hypothesis $h$ (visibility as the
/// scorer tests it at $h$'s mean, occlusion included), with $\varepsilon$ =
/// `options.visibility_flip`:
///
/// | seen under $h$ | measured | factor |
/// | --- | --- | --- |
/// | yes | yes | $(1 - \varepsilon)$ times its pixel's density |
/// | yes | no | $\varepsilon$ |
/// | no | yes | $\varepsilon / (W H)$: a spurious detection, uniform over the image |
/// | no | no | $1 - \varepsilon$ |
///
/// The pixels of the points seen and measured are jointly Gaussian,
/// $z \sim \mathcal N(m_h, \sigma^2 I + H_h \Sigma_h H_h^\top)$ (linearised at the mean;
/// correlated through the pose), and their log-density is taken with the determinant lemma
/// at $6 \times 6$: with $L L^\top = \Sigma_h$, $K = L^\top (\sum H_i^\top H_i) L / \sigma^2$,
/// $k = L^\top \sum H_i^\top r_i / \sigma^2$ and $r_i = z_i - m_{h,i}$,
///
/// $$
/// \ln \mathcal N = -\tfrac12 \Big[ \tfrac{1}{\sigma^2}\textstyle\sum_i \lVert r_i \rVert^2 -
///   k^\top (I + K)^{-1} k + \ln\det(I + K) \Big] - m \ln(2\pi\sigma^2).
/// $$
///
/// Errors: a measurement's point index out of range or pixel not finite, invalid options,
/// a pose the camera cannot use.
///
/// ```
/// use nalgebra::{Point3, Vector2, Vector3};
/// use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise, ViewProjector};
/// use nbv::hypotheses::{HypothesisOptions, PoseHypotheses, PoseHypothesis};
/// use nbv::problem::Candidate;
/// use nbv::scorer::ViewScorer;
/// use nbv_active::estimate::PixelMeasurement;
/// use nbv_active::hypotheses::measurement_log_likelihoods;
/// use pose_belief::{Matrix6, PoseGaussian, Se3};
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
/// let pts = [Point3::new(0.05, 0.0, 0.0), Point3::new(0.0, 0.05, 0.0)];
/// let points = ObjectPoints::try_new(&pts, None)?;
/// let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(1.0)?, points)?;
/// let at = |x| PoseHypothesis { weight: 1.0, belief: PoseGaussian::try_new(Se3::from_translation(Vector3::new(x, 0.0, 1.0)), Matrix6::identity() * 1e-6).unwrap() };
/// let two = PoseHypotheses::try_new(vec![at(0.0), at(0.1)])?;
/// // Noise-free pixels of the first hypothesis's mean.
/// let view = ViewProjector::try_new(&camera, &Se3::identity(), two.hypotheses()[0].belief.mean())?;
/// let z: Vec<PixelMeasurement> = pts.iter().enumerate()
///     .map(|(i, p)| PixelMeasurement { point_index: i, uv: view.project(p, None).uv.unwrap_or_default() })
///     .collect();
/// let l = measurement_log_likelihoods(&scorer, &Se3::identity(), &two, &z, &HypothesisOptions::default())?;
/// // 10 cm is 50 px at 1 m on both points. The second hypothesis's own 1 mm spread
/// // (0.25 px² per point along ρx) explains a third of that squared shift: its
/// // log-likelihood is lower by about ½ · 5000 / 1.5 ≈ 1667.
/// assert!(l[0] - l[1] > 1600.0 && l[0] - l[1] < 1667.0, "{l:?}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn measurement_log_likelihoods(
    scorer: &ViewScorer,
    t_world_camera: &Se3,
    hypotheses: &PoseHypotheses,
    measurements: &[PixelMeasurement],
    options: &HypothesisOptions,
) -> Result<Vec<f64>, ActiveError> {
    options.validate()?;
    let points = scorer.points();
    check_each_measurement(points.len(), measurements)?;
    let mut measured = vec![false; points.len()];
    for m in measurements {
        if let Some(slot) = measured.get_mut(m.point_index) {
            *slot = true;
        }
    }
    let camera = scorer.camera();
    let sigma2 = scorer.noise().sigma_px().powi(2);
    let eps = options.visibility_flip;
    let (ln_eps, ln_keep) = (eps.ln(), (1.0 - eps).ln());
    let intrinsics = camera.intrinsics();
    let ln_area = (f64::from(intrinsics.width()) * f64::from(intrinsics.height())).ln();
    let c_world = Point3::from(*t_world_camera.translation());
    hypotheses
        .hypotheses()
        .iter()
        .map(|h| {
            let mean = h.belief.mean();
            let projector = ViewProjector::try_new(camera, t_world_camera, mean).map_err(|e| {
                ActiveError::Camera {
                    context: "view pose under a hypothesis",
                    source: e,
                }
            })?;
            let occlusion = scorer.occlusion().map(|o| o.view(mean, &c_world));
            // Which points hypothesis h sees, with their predicted pixel and Jacobian.
            let predicted: Vec<_> = (0..points.len())
                .map(|i| {
                    let p = points.point(i)?;
                    let projection = projector.project(&p, points.normal(i).as_ref());
                    if !projection.visibility.is_seen()
                        || occlusion.as_ref().is_some_and(|o| o.is_blocked(&p))
                    {
                        return None;
                    }
                    Some((projection.uv?, projector.d_uv_d_xi_object(&p)?))
                })
                .collect();
            let mut log_l = 0.0;
            for (seen, &was_measured) in predicted.iter().zip(&measured) {
                log_l += match (seen.is_some(), was_measured) {
                    (true, true) | (false, false) => ln_keep,
                    (true, false) => ln_eps,
                    (false, true) => ln_eps - ln_area,
                };
            }
            let mut g = Matrix6::<f64>::zeros();
            let mut b = Vector6::<f64>::zeros();
            let mut rr = 0.0;
            let mut m = 0usize;
            for z in measurements {
                if let Some(Some((uv, jac))) = predicted.get(z.point_index) {
                    let r = z.uv - uv;
                    g += jac.transpose() * jac;
                    b += jac.transpose() * r;
                    rr += r.norm_squared();
                    m += 1;
                }
            }
            if m > 0 {
                let l = h.belief.cholesky_lower();
                let k_mat = Matrix6::identity() + l.transpose() * g * l / sigma2;
                let k_vec = l.transpose() * b / sigma2;
                let chol = k_mat.cholesky().ok_or(ActiveError::NotPositiveDefinite {
                    what: "I + K of a hypothesis's measurement likelihood",
                })?;
                let logdet = 2.0 * chol.l().diagonal().map(f64::ln).sum();
                let quad = rr / sigma2 - k_vec.dot(&chol.solve(&k_vec));
                log_l += -0.5 * (quad + logdet) - m as f64 * (std::f64::consts::TAU * sigma2).ln();
            }
            if log_l.is_finite() {
                Ok(log_l)
            } else {
                Err(ActiveError::NonFinite {
                    field: "a hypothesis's measurement log-likelihood",
                })
            }
        })
        .collect()
}

/// The mixture's second moment about the heaviest hypothesis's mean $\bar T_d$, in its
/// tangent: $\sum_h w_h (\delta_h \delta_h^\top + J_h \Sigma_h J_h^\top)$ with
/// $\delta_h = \mathrm{Log}(\bar T_d^{-1} \bar T_h)$ and $J_h = J_r^{-1}(\delta_h)$, since
/// $\bar T_h \mathrm{Exp}(\xi) = \bar T_d \mathrm{Exp}(\delta_h + J_r^{-1}(\delta_h)\,\xi + O(\xi^2))$.
/// For one hypothesis it is its covariance. The direction-std rule reads it: the spread a
/// robot that commits to $\bar T_d$ faces, other hypotheses included.
///
/// ```
/// use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
/// use nbv_active::hypotheses::mixture_second_moment;
/// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
/// let at = |x, w| PoseHypothesis { weight: w, belief: PoseGaussian::try_new(Se3::from_translation(Vector3::new(x, 0.0, 0.0)), Matrix6::identity() * 1e-6).unwrap() };
/// let two = PoseHypotheses::try_new(vec![at(0.0, 0.75), at(0.1, 0.25)])?;
/// let m = mixture_second_moment(&two);
/// // 1e-6 from both, plus a quarter of (10 cm)² along x.
/// approx::assert_relative_eq!(m[(0, 0)], 1e-6 + 0.25 * 0.01, max_relative = 1e-12);
/// // Along y, the rival's spin spread (1e-6 rad²) carried over its 10 cm offset,
/// // J_r⁻¹ = [[I, ½ρ^], [0, I]] for a pure translation ρ: half the offset as lever.
/// approx::assert_relative_eq!(m[(1, 1)], 1e-6 * (1.0 + 0.25 * 0.05f64.powi(2)), max_relative = 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn mixture_second_moment(hypotheses: &PoseHypotheses) -> Matrix6<f64> {
    let set = hypotheses.hypotheses();
    let dominant = &set[hypotheses.dominant()];
    if set.len() == 1 {
        return *dominant.belief.covariance();
    }
    let inv = dominant.belief.mean().inverse();
    set.iter()
        .map(|h| {
            let delta = inv.compose(h.belief.mean()).log();
            let j = Se3::right_jacobian_inverse(&delta);
            (delta * delta.transpose() + j * h.belief.covariance() * j.transpose()) * h.weight
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    use nalgebra::{DMatrix, DVector, Vector2, Vector3};
    use nbv::hypotheses::PoseHypothesis;
    use nbv::problem::Candidate;
    use pose_belief::{PoseGaussian, So3};
    use rand::{RngExt, SeedableRng};

    /// The closed form against the dense Gaussian density over the stacked pixels, with
    /// the visibility factors counted by hand.
    #[test]
    fn log_likelihood_equals_the_dense_density() {
        let camera = Camera::pinhole(
            PinholeIntrinsics::try_new(500.0, 520.0, 320.0, 240.0, 640, 480).unwrap(),
            0.1,
        )
        .unwrap();
        let pts: Vec<Point3<f64>> = [
            (0.05, 0.0, 0.0),
            (0.0, 0.05, 0.01),
            (-0.04, -0.03, 0.02),
            (0.03, -0.05, -0.01),
            (0.0, 0.0, 0.05),
        ]
        .iter()
        .map(|&(x, y, z)| Point3::new(x, y, z))
        .collect();
        let points = ObjectPoints::try_new(&pts, None).unwrap();
        let sigma = 1.5;
        let scorer = ViewScorer::try_new(
            vec![Candidate::new("c", Se3::identity())],
            camera,
            PixelNoise::try_new(sigma).unwrap(),
            points,
        )
        .unwrap();
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let mut a = Matrix6::<f64>::zeros();
        for v in a.iter_mut() {
            *v = rng.random_range(-0.02..0.02);
        }
        let cov = a * a.transpose() + Matrix6::identity() * 1e-5;
        let mean = Se3::from_parts(
            So3::exp(&Vector3::new(0.1, -0.2, 0.05)),
            Vector3::new(0.01, -0.02, 0.8),
        );
        let belief = PoseGaussian::try_new(mean, cov).unwrap();
        let one = PoseHypotheses::single(belief);
        let view = ViewProjector::try_new(&camera, &Se3::identity(), &mean).unwrap();
        // Points 0, 1, 3 measured with offsets; point 2 seen but not measured; point 4
        // seen too. A measurement of a point the hypothesis cannot see is added below.
        let measured = [0usize, 1, 3];
        let z: Vec<PixelMeasurement> = measured
            .iter()
            .map(|&i| PixelMeasurement {
                point_index: i,
                uv: view.project(&pts[i], None).uv.unwrap()
                    + Vector2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0)),
            })
            .collect();
        let options = HypothesisOptions::default();
        let got =
            measurement_log_likelihoods(&scorer, &Se3::identity(), &one, &z, &options).unwrap()[0];
        let m = measured.len();
        let mut h = DMatrix::<f64>::zeros(2 * m, 6);
        let mut r = DVector::<f64>::zeros(2 * m);
        for (row, &i) in measured.iter().enumerate() {
            let jac = view.d_uv_d_xi_object(&pts[i]).unwrap();
            h.view_mut((2 * row, 0), (2, 6)).copy_from(&jac);
            let res = z[row].uv - view.project(&pts[i], None).uv.unwrap();
            r.rows_mut(2 * row, 2).copy_from(&res);
        }
        let cov_d = DMatrix::from_fn(6, 6, |i, j| cov[(i, j)]);
        let s = DMatrix::<f64>::identity(2 * m, 2 * m) * sigma * sigma + &h * cov_d * h.transpose();
        let chol = s.clone().cholesky().unwrap();
        let logdet = 2.0 * chol.l().diagonal().map(f64::ln).sum();
        let quad = (r.transpose() * chol.solve(&r))[(0, 0)];
        let eps = options.visibility_flip;
        let dense = -0.5 * (quad + logdet + 2.0 * m as f64 * std::f64::consts::TAU.ln())
            + 3.0 * (1.0 - eps).ln()
            + 2.0 * eps.ln();
        approx::assert_relative_eq!(got, dense, max_relative = 1e-12);
        // A spurious detection: the point behind the camera under a hypothesis far away.
        let behind = PoseHypotheses::single(
            PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, -1.0)), cov)
                .unwrap(),
        );
        let spurious =
            measurement_log_likelihoods(&scorer, &Se3::identity(), &behind, &z, &options).unwrap()
                [0];
        let expected = 3.0 * (eps.ln() - (640.0f64 * 480.0).ln()) + 2.0 * (1.0 - eps).ln();
        approx::assert_relative_eq!(spurious, expected, max_relative = 1e-12);
    }

    #[test]
    fn bad_measurements_are_errors() {
        let camera = Camera::pinhole(
            PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480).unwrap(),
            0.1,
        )
        .unwrap();
        let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 1.0)], None).unwrap();
        let scorer = ViewScorer::try_new(
            vec![Candidate::new("c", Se3::identity())],
            camera,
            PixelNoise::try_new(1.0).unwrap(),
            points,
        )
        .unwrap();
        let one = PoseHypotheses::single(
            PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4).unwrap(),
        );
        let opts = HypothesisOptions::default();
        let z = |i, u| {
            vec![PixelMeasurement {
                point_index: i,
                uv: Vector2::new(u, 1.0),
            }]
        };
        assert!(matches!(
            measurement_log_likelihoods(&scorer, &Se3::identity(), &one, &z(1, 0.0), &opts),
            Err(ActiveError::PointIndexOutOfRange { point_index: 1, .. })
        ));
        assert!(matches!(
            measurement_log_likelihoods(&scorer, &Se3::identity(), &one, &z(0, f64::NAN), &opts),
            Err(ActiveError::NonFiniteMeasurement { measurement: 0 })
        ));
    }

    #[test]
    fn second_moment_transports_the_covariance() {
        // A hypothesis turned by 0.3 rad: its covariance reaches the dominant's tangent
        // through J_r⁻¹(δ), checked against a Monte Carlo second moment.
        let cov = Matrix6::from_diagonal(&Vector6::new(1e-4, 4e-4, 1e-4, 1e-3, 2e-3, 1e-3));
        let d = PoseGaussian::try_new(Se3::identity(), cov).unwrap();
        let turned = Se3::from_parts(
            So3::exp(&Vector3::new(0.0, 0.0, 0.3)),
            Vector3::new(0.02, 0.0, 0.0),
        );
        let other = PoseGaussian::try_new(turned, cov).unwrap();
        let set = PoseHypotheses::try_new(vec![
            PoseHypothesis {
                weight: 0.6,
                belief: d,
            },
            PoseHypothesis {
                weight: 0.4,
                belief: other,
            },
        ])
        .unwrap();
        let closed = mixture_second_moment(&set);
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let n = 200_000;
        let mut mc = Matrix6::<f64>::zeros();
        let l = cov.cholesky().unwrap().l();
        for _ in 0..n {
            let e = pose_belief::sampling::tangent_sample(&l, &mut rng);
            let pick = rng.random::<f64>() < 0.6;
            let mean = if pick { Se3::identity() } else { turned };
            let t = mean.compose(&Se3::exp(&e));
            let x = t.log();
            mc += x * x.transpose();
        }
        mc /= n as f64;
        for i in 0..6 {
            let tol = 0.02 * closed[(i, i)] + 5e-6;
            assert!(
                (mc[(i, i)] - closed[(i, i)]).abs() < tol,
                "axis {i}: monte carlo {} closed {}",
                mc[(i, i)],
                closed[(i, i)]
            );
        }
        assert!(closed[(5, 5)] > 0.4 * 0.09, "a test of nothing");
    }
}
