//! Symmetry-aware pose errors (BOP's MSSD, and ADD-S) and the stopping rule
//! $P(e(T, \hat T) \le \tau) \ge \rho$ over the belief, by seeded Monte Carlo.
//!
//! With model points $p_i$ (object frame) and the symmetry transforms $S$ of the object
//! (identity included; [`fisher::symmetry::ObjectSymmetries::transforms`], continuous axes
//! discretised as the BOP toolkit does):
//!
//! $$
//! \mathrm{MSSD}(\hat T, T) = \min_{S} \max_i \lVert \hat T p_i - T S p_i \rVert, \qquad
//! \mathrm{ADD\text{-}S}(\hat T, T) = \operatorname{mean}_i \min_j \lVert \hat T p_j - T p_i \rVert,
//! $$
//!
//! as `bop_toolkit_lib/pose_error.py` (`mssd`, `adi`) defines them, $T$ the true pose and
//! $\hat T$ the estimate. In the loop the estimate is the belief mean $\bar T$ and the truth a
//! belief sample $T = \bar T \operatorname{Exp}(\xi)$; both errors are invariant under a
//! common rigid motion, so they depend on $\xi$ alone ($\lVert p_i - \operatorname{Exp}(\xi) S p_i\rVert$),
//! and the rule needs only the covariance, the points and the symmetries.

use nalgebra::{Matrix6, Point3};
use pose_belief::Se3;
use serde::{Deserialize, Serialize};

use super::{MonteCarloSettings, SuccessEstimate, covariance_factor, monte_carlo_success_with};
use crate::ActiveError;
use fisher::symmetry::{BOP_MAX_SYM_DISC_STEP, ObjectSymmetries};

/// Which symmetry-aware pose error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PoseMetric {
    /// BOP's maximum symmetry-aware surface distance, metres.
    Mssd,
    /// Hinterstoisser's ADD-S (BOP's `adi`): mean distance to the nearest model point, metres.
    AddS,
}

impl PoseMetric {
    /// The metric's name as rules and reports write it (`mssd`, `add_s`).
    ///
    /// ```
    /// assert_eq!(nbv_active::stopping::PoseMetric::AddS.name(), "add_s");
    /// ```
    pub fn name(&self) -> &'static str {
        match self {
            Self::Mssd => "mssd",
            Self::AddS => "add_s",
        }
    }
}

/// The object model the pose errors need: its points and its symmetry transforms.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseErrorModel {
    points_object: Vec<Point3<f64>>,
    /// `T_object_object'`, the identity first.
    transforms: Vec<Se3>,
}

impl PoseErrorModel {
    /// A model from points (object frame, metres) and symmetries; continuous axes are
    /// discretised with BOP's evaluation step ([`BOP_MAX_SYM_DISC_STEP`]: 315 rotations).
    ///
    /// Errors: no points, or a non-finite point ([`ActiveError::InvalidParameter`]).
    ///
    /// ```
    /// use nbv_active::stopping::PoseErrorModel;
    /// use fisher::symmetry::ObjectSymmetries;
    /// use nalgebra::Point3;
    /// let model = PoseErrorModel::try_new(vec![Point3::new(0.1, 0.0, 0.0)], &ObjectSymmetries::none())?;
    /// assert_eq!(model.transforms().len(), 1);
    /// assert!(PoseErrorModel::try_new(vec![], &ObjectSymmetries::none()).is_err());
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn try_new(
        points_object: Vec<Point3<f64>>,
        symmetries: &ObjectSymmetries,
    ) -> Result<Self, ActiveError> {
        if points_object.is_empty() {
            return Err(ActiveError::InvalidParameter {
                parameter: "pose error model points",
                reason: "no points: MSSD and ADD-S need the model's points".into(),
            });
        }
        if let Some(i) = points_object
            .iter()
            .position(|p| !p.coords.iter().all(|v| v.is_finite()))
        {
            return Err(ActiveError::InvalidParameter {
                parameter: "pose error model points",
                reason: format!("point {i} is not finite"),
            });
        }
        let transforms = symmetries.transforms(BOP_MAX_SYM_DISC_STEP).map_err(|e| {
            ActiveError::InvalidParameter {
                parameter: "pose error model symmetries",
                reason: e.to_string(),
            }
        })?;
        Ok(Self {
            points_object,
            transforms,
        })
    }

    /// The symmetry transforms `T_object_object'` the errors minimise over (identity first).
    ///
    /// ```
    /// # use nbv_active::stopping::PoseErrorModel;
    /// # use nalgebra::{Point3, Vector3};
    /// use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// let can = ObjectSymmetries::try_new(vec![ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?], vec![])?;
    /// assert_eq!(PoseErrorModel::try_new(vec![Point3::origin()], &can)?.transforms().len(), 315);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn transforms(&self) -> &[Se3] {
        &self.transforms
    }

    /// MSSD between an estimate `t_world_object_est` and the truth `t_world_object_true`,
    /// metres.
    ///
    /// ```
    /// use nbv_active::stopping::PoseErrorModel;
    /// use fisher::symmetry::ObjectSymmetries;
    /// use nalgebra::Point3;
    /// use pose_belief::{Se3, Vector3, Vector6};
    /// let flip = Se3::exp(&Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, std::f64::consts::PI));
    /// let points = vec![Point3::new(0.1, 0.0, 0.0), Point3::new(-0.1, 0.0, 0.0), Point3::new(0.0, 0.0, 0.05)];
    /// let plain = PoseErrorModel::try_new(points.clone(), &ObjectSymmetries::none())?;
    /// let symmetric = PoseErrorModel::try_new(points, &ObjectSymmetries::try_new(vec![], vec![flip])?)?;
    /// let truth = Se3::from_translation(Vector3::new(0.0, 0.0, 0.003));
    /// // Turned by π about z: 20 cm off for the plain model, only the 3 mm shift with the symmetry.
    /// approx::assert_relative_eq!(plain.mssd(&flip, &Se3::identity()), 0.2, epsilon = 1e-12);
    /// approx::assert_relative_eq!(symmetric.mssd(&flip, &truth), 0.003, epsilon = 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn mssd(&self, t_world_object_est: &Se3, t_world_object_true: &Se3) -> f64 {
        let est: Vec<Point3<f64>> = self
            .points_object
            .iter()
            .map(|p| t_world_object_est.transform_point(p))
            .collect();
        let mut best = f64::INFINITY;
        for s in &self.transforms {
            let t_sym = t_world_object_true.compose(s);
            let mut worst = 0.0_f64;
            for (e, p) in est.iter().zip(&self.points_object) {
                worst = worst.max((e - t_sym.transform_point(p)).norm());
                // This transform cannot beat the best one any more.
                if worst >= best {
                    break;
                }
            }
            best = best.min(worst);
        }
        best
    }

    /// ADD-S between an estimate and the truth, metres: for each true model point, the
    /// distance to the nearest estimated one, averaged (brute force, $O(n^2)$).
    ///
    /// ```
    /// use nbv_active::stopping::PoseErrorModel;
    /// use fisher::symmetry::ObjectSymmetries;
    /// use nalgebra::Point3;
    /// use pose_belief::{Se3, Vector3};
    /// let model = PoseErrorModel::try_new(vec![Point3::new(0.1, 0.0, 0.0), Point3::new(-0.1, 0.0, 0.0)], &ObjectSymmetries::none())?;
    /// let shifted = Se3::from_translation(Vector3::new(0.0, 0.004, 0.0));
    /// approx::assert_relative_eq!(model.add_s(&shifted, &Se3::identity()), 0.004, epsilon = 1e-15);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn add_s(&self, t_world_object_est: &Se3, t_world_object_true: &Se3) -> f64 {
        let est: Vec<Point3<f64>> = self
            .points_object
            .iter()
            .map(|p| t_world_object_est.transform_point(p))
            .collect();
        let total: f64 = self
            .points_object
            .iter()
            .map(|p| {
                let truth = t_world_object_true.transform_point(p);
                est.iter()
                    .map(|e| (e - truth).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .sum();
        total / self.points_object.len() as f64
    }

    /// The error `metric` between an estimate and the truth, metres.
    ///
    /// ```
    /// # use nbv_active::stopping::{PoseErrorModel, PoseMetric};
    /// # use fisher::symmetry::ObjectSymmetries;
    /// # use nalgebra::Point3;
    /// # use pose_belief::Se3;
    /// let model = PoseErrorModel::try_new(vec![Point3::origin()], &ObjectSymmetries::none())?;
    /// assert_eq!(model.error(PoseMetric::Mssd, &Se3::identity(), &Se3::identity()), 0.0);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn error(&self, metric: PoseMetric, t_est: &Se3, t_true: &Se3) -> f64 {
        match metric {
            PoseMetric::Mssd => self.mssd(t_est, t_true),
            PoseMetric::AddS => self.add_s(t_est, t_true),
        }
    }
}

/// Stop when $P(e(\bar T, T) \le \tau) \ge \rho$ for $T$ drawn from the belief and $e$ the
/// MSSD or ADD-S: the lower end of the Monte Carlo interval (Wilson or Clopper–Pearson, as the
/// settings say) must reach $\rho$, as for [`super::SuccessRule`]'s Monte Carlo estimator.
///
/// Build with [`PoseErrorRule::try_new`]; files go through it too.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "super::checked::PoseErrorRuleFile")]
pub struct PoseErrorRule {
    /// MSSD or ADD-S.
    pub metric: PoseMetric,
    /// The error threshold $\tau$, metres.
    pub max_error: f64,
    /// The required probability $\rho$ in (0, 1).
    pub min_probability: f64,
    /// Samples, seed, confidence and interval of the Monte Carlo estimate.
    pub monte_carlo: MonteCarloSettings,
}

impl PoseErrorRule {
    /// A checked rule: `max_error` finite and positive, `min_probability` in (0, 1), settings
    /// valid.
    ///
    /// ```
    /// use nbv_active::stopping::{IntervalKind, MonteCarloSettings, PoseErrorRule, PoseMetric};
    /// let mc = MonteCarloSettings::try_new(200, 1, 0.95, IntervalKind::Wilson)?;
    /// assert!(PoseErrorRule::try_new(PoseMetric::Mssd, 0.005, 0.9, mc).is_ok());
    /// assert!(PoseErrorRule::try_new(PoseMetric::Mssd, -1.0, 0.9, mc).is_err());
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn try_new(
        metric: PoseMetric,
        max_error: f64,
        min_probability: f64,
        monte_carlo: MonteCarloSettings,
    ) -> Result<Self, ActiveError> {
        if !(max_error.is_finite() && max_error > 0.0) {
            return Err(ActiveError::InvalidThreshold {
                field: "pose error max_error",
                value: max_error,
            });
        }
        if !(min_probability > 0.0 && min_probability < 1.0) {
            return Err(ActiveError::InvalidProbability {
                field: "min_probability",
                value: min_probability,
            });
        }
        monte_carlo.validate()?;
        Ok(Self {
            metric,
            max_error,
            min_probability,
            monte_carlo,
        })
    }

    /// The Monte Carlo estimate of $P(e \le \tau)$ under `covariance` (right perturbation at
    /// the mean, which the errors do not depend on).
    ///
    /// Errors: a covariance that is not positive definite.
    ///
    /// ```
    /// use nbv_active::stopping::{IntervalKind, MonteCarloSettings, PoseErrorModel, PoseErrorRule, PoseMetric};
    /// use fisher::symmetry::ObjectSymmetries;
    /// use nalgebra::{Matrix6, Point3};
    /// // One point at the origin: its MSSD is the translation error's length, so with 1 mm
    /// // per axis P(MSSD ≤ 2.8 mm) is the χ²₃ probability of 2.8² = 7.84, 0.9506.
    /// let model = PoseErrorModel::try_new(vec![Point3::origin()], &ObjectSymmetries::none())?;
    /// let mc = MonteCarloSettings::try_new(4000, 3, 0.999, IntervalKind::Wilson)?;
    /// let rule = PoseErrorRule::try_new(PoseMetric::Mssd, 0.0028, 0.9, mc)?;
    /// let est = rule.estimate(&(Matrix6::identity() * 1e-6), &model)?;
    /// assert!(est.interval.contains(0.9506), "{est:?}");
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn estimate(
        &self,
        covariance: &Matrix6<f64>,
        model: &PoseErrorModel,
    ) -> Result<SuccessEstimate, ActiveError> {
        let l = covariance_factor(covariance, "belief covariance")?;
        monte_carlo_success_with(&l, &self.monte_carlo, |xi| {
            model.error(self.metric, &Se3::identity(), &Se3::exp(xi)) <= self.max_error
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stopping::{IntervalKind, StoppingRule};
    use fisher::symmetry::ContinuousSymmetry;
    use nalgebra::{Vector3, Vector6};

    fn can_points() -> Vec<Point3<f64>> {
        (0..24)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 24.0;
                Point3::new(
                    0.05 * a.cos(),
                    0.05 * a.sin(),
                    if k % 2 == 0 { 0.03 } else { -0.03 },
                )
            })
            .collect()
    }

    #[test]
    fn mssd_of_a_turned_can_is_its_axial_shift_up_to_the_orbit_step() {
        let can = ObjectSymmetries::try_new(
            vec![ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros()).unwrap()],
            vec![],
        )
        .unwrap();
        let model = PoseErrorModel::try_new(can_points(), &can).unwrap();
        let plain = PoseErrorModel::try_new(can_points(), &ObjectSymmetries::none()).unwrap();
        let shift = 0.002;
        for angle in [0.0, 0.3, 1.0, 2.9] {
            let truth = Se3::exp(&Vector6::new(0.0, 0.0, shift, 0.0, 0.0, angle));
            let e = model.mssd(&Se3::identity(), &truth);
            // The error vector is the axial shift plus a perpendicular chord of at most half a
            // step of the 315-step orbit at the radius 5 cm.
            let chord = 0.05 * std::f64::consts::PI / 315.0;
            assert!(e >= shift - 1e-15, "{angle}: {e}");
            assert!(
                e <= (shift * shift + chord * chord).sqrt() + 1e-15,
                "{angle}: {e}"
            );
            // Without the symmetry, the turn counts: 2 r sin(angle / 2) at the rim.
            let brute = (shift * shift + (0.1 * (angle / 2.0).sin()).powi(2)).sqrt();
            approx::assert_relative_eq!(
                plain.mssd(&Se3::identity(), &truth),
                brute,
                max_relative = 1e-12
            );
        }
    }

    #[test]
    fn add_s_is_symmetric_without_being_told_and_brute_force_on_a_shift() {
        let model = PoseErrorModel::try_new(can_points(), &ObjectSymmetries::none()).unwrap();
        // A turn by one point spacing maps the ring onto itself (every other point: z alternates).
        let turn = Se3::exp(&Vector6::new(
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            std::f64::consts::TAU / 12.0,
        ));
        assert!(model.add_s(&Se3::identity(), &turn) < 1e-15);
        let shift = Se3::from_translation(Vector3::new(0.0, 0.0, 0.001));
        approx::assert_relative_eq!(
            model.add_s(&Se3::identity(), &shift),
            0.001,
            max_relative = 1e-12
        );
    }

    #[test]
    fn the_rule_reads_from_json_through_its_checks() {
        let text = r#"{"kind": "pose_error", "metric": "mssd", "max_error": 0.002, "min_probability": 0.9,
                       "monte_carlo": {"samples": 100, "seed": 1, "confidence": 0.95, "interval": "wilson"}}"#;
        let rule: StoppingRule = serde_json::from_str(text).unwrap();
        let StoppingRule::PoseError(r) = &rule else {
            panic!("{rule:?}")
        };
        assert_eq!(r.metric, PoseMetric::Mssd);
        assert_eq!(r.monte_carlo.interval, IntervalKind::Wilson);
        let again: StoppingRule =
            serde_json::from_str(&serde_json::to_string(&rule).unwrap()).unwrap();
        assert_eq!(again, rule);
        let bad = text.replace("0.002", "-1");
        assert!(serde_json::from_str::<StoppingRule>(&bad).is_err());
        assert!(rule.needs_model());
    }
}
