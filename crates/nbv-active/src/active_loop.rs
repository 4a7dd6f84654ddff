//! The active-perception loop: rank → pick → observe → update → check stop, repeat.
//!
//! [`ActiveLoop::run`] follows the lesson's flowchart for a Gaussian pose belief. Each step
//! scores every available view with the ranking core's one scorer
//! ([`nbv::scorer::ViewScorer`]: the gain $\tfrac12 \log\det(I + \Sigma J_v)$ at the current
//! mean and the cost from where the camera is), lets a [`SelectionPolicy`] pick one,
//! observes it through a [`Sensor`] (real pixels, or [`SimulatedSensor`]), updates the belief
//! with [`update_belief`], and asks a [`StoppingRule`] whether to commit. The returned
//! [`LoopLog`] has one [`StepLog`] per view.
//!
//! A view's cost is the scorer's: the candidate's fixed cost
//! ([`nbv::problem::Candidate::fixed_cost`]) plus the scorer's motion cost model from where
//! the camera is now — the pose of the last view taken, or
//! [`ActiveLoop::t_world_camera_start`] before the first. Both the gain − λ·cost policy and
//! the cost budget see this cost.
//!
//! Derivation: `docs/derivations/estimation-and-stopping.md`, sections 1 and 5.

use nbv::scorer::ViewScorer;
use nbv::symmetry::ObjectSymmetries;
use pose_belief::{PoseGaussian, Se3};
use serde::{Deserialize, Serialize};

use crate::ActiveError;
use crate::estimate::{UpdateOutcome, UpdateSettings, update_belief};
use crate::policy::{SelectionPolicy, ViewScore};
use crate::sensor::Sensor;
#[cfg(doc)]
use crate::sensor::SimulatedSensor;
use crate::stopping::{LoopProgress, PoseErrorModel, StopReason, StoppingRule};

/// The belief's error against the truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseErrorLog {
    /// $\Vert \rho \Vert$ of $\mathrm{Log}(\bar T^{-1} T^\ast)$ — the translation error in the
    /// object frame, metres (to first order). Serialised as `translation_error`.
    #[serde(rename = "translation_error")]
    pub translation_m: f64,
    /// Rotation angle of $\bar T^{-1} T^\ast$, radians. Serialised as `rotation_error`.
    #[serde(rename = "rotation_error")]
    pub rotation_rad: f64,
    /// Normalised estimation error squared $e^\top \Sigma^{-1} e$ (χ²₆ when consistent).
    pub nees: f64,
}

impl PoseErrorLog {
    /// The error of `belief` against `truth`.
    ///
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// use pose_belief::{PoseGaussian, Se3};
    /// let b = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// let e = nbv_active::active_loop::PoseErrorLog::of(&b, &Se3::exp(&Vector6::new(0.02, 0.0, 0.0, 0.0, 0.0, 0.0)));
    /// approx::assert_relative_eq!(e.translation_m, 0.02, epsilon = 1e-12);
    /// approx::assert_relative_eq!(e.nees, 4.0, epsilon = 1e-9);
    /// # Ok::<(), pose_belief::PoseError>(())
    /// ```
    pub fn of(belief: &PoseGaussian, truth: &Se3) -> Self {
        let e = belief.tangent_of(truth);
        Self {
            translation_m: e.fixed_rows::<3>(0).norm(),
            rotation_rad: e.fixed_rows::<3>(3).norm(),
            nees: belief.mahalanobis_squared(truth),
        }
    }
}

/// One step of the loop.
///
/// Serialised (serde) in the vocabulary of every `nbv` command's JSON (SI units, nats, no
/// unit suffixes): `step`, `id`, `gain`, `entropy_before`, `entropy_after`, `cost`, `seen`,
/// `points_dropped`, `iterations`, `converged`, `posterior_std`, `error_after`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepLog {
    /// Step number, from 1.
    pub step: usize,
    /// The chosen view's id (`id`).
    #[serde(rename = "id")]
    pub view_id: String,
    /// Predicted information gain of the view at the belief before the step, nats (`gain`).
    #[serde(rename = "gain")]
    pub predicted_gain_nats: f64,
    /// Entropy before the update, nats (`entropy_before`).
    #[serde(rename = "entropy_before")]
    pub entropy_before_nats: f64,
    /// Entropy after the update, nats (`entropy_after`).
    #[serde(rename = "entropy_after")]
    pub entropy_after_nats: f64,
    /// The view's cost as charged: its fixed cost plus the motion cost from the previous
    /// camera pose.
    pub cost: f64,
    /// Points seen and measured (one pixel each; `seen`).
    #[serde(rename = "seen")]
    pub measurements: usize,
    /// Measurements the update left out because their point could not be projected at the
    /// solution (see [`crate::estimate::UpdateReport::points_dropped`]).
    pub points_dropped: usize,
    /// Gauss–Newton iterations (0 when nothing was seen and the belief was kept).
    pub iterations: usize,
    /// How the Gauss–Newton update ended; `None` when nothing was seen and the
    /// belief was kept.
    pub outcome: Option<UpdateOutcome>,
    /// Standard deviation per tangent axis of the updated belief,
    /// $[\rho_x, \rho_y, \rho_z, \phi_x, \phi_y, \phi_z]$ (metres, radians).
    pub posterior_std: [f64; 6],
    /// Error of the updated belief against the truth, when simulated.
    pub error_after: Option<PoseErrorLog>,
}

/// Everything a run of the loop did.
///
/// Serialised (serde) as `policy`, `initial_error`, `prior_entropy`, `steps`, `stop_reason`,
/// `total_cost`, `final_belief`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopLog {
    /// The policy's name.
    pub policy: String,
    /// Error of the prior against the truth, when simulated.
    pub initial_error: Option<PoseErrorLog>,
    /// Entropy of the prior, nats (`prior_entropy`, as `nbv rank` calls it).
    #[serde(rename = "prior_entropy")]
    pub initial_entropy_nats: f64,
    /// The steps, in order.
    pub steps: Vec<StepLog>,
    /// Why the loop stopped.
    pub stop_reason: StopReason,
    /// Total cost of the views taken.
    pub total_cost: f64,
    /// The final belief.
    pub final_belief: PoseGaussian,
}

/// The loop's fixed inputs: the view scorer (candidates, camera, noise, points, cost model),
/// the update settings, and the camera's start pose.
///
/// ```
/// use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
/// use nalgebra::{Point3, Vector3};
/// use nbv::cost::WeightedMotionCost;
/// use nbv::problem::Candidate;
/// use nbv::scorer::ViewScorer;
/// use nbv_active::active_loop::ActiveLoop;
/// use pose_belief::{Matrix6, PoseGaussian, Se3};
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
/// let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 1.0)], None)?;
/// let at = |x: f64| Se3::from_translation(Vector3::new(x, 0.0, 0.0));
/// let candidates = vec![Candidate::new("right", at(0.3)).with_fixed_cost(0.1)];
/// let scorer = ViewScorer::try_new(candidates, camera, PixelNoise::try_new(1.0)?, points)?
///     .with_cost_model(WeightedMotionCost::new(1.0, 1.0)?);
/// let active = ActiveLoop { t_world_camera_start: Some(at(-0.1)), ..ActiveLoop::new(&scorer) };
/// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
/// let scores = active.score_views(&belief, &[false], f64::INFINITY, active.t_world_camera_start.as_ref())?;
/// // Fixed 0.1 plus 0.4 m of travel.
/// approx::assert_relative_eq!(scores[0].cost, 0.5, epsilon = 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct ActiveLoop<'a> {
    /// The one view scorer: candidates (with fixed costs), camera, pixel noise, object
    /// points and the motion cost model.
    pub scorer: &'a ViewScorer,
    /// Belief-update settings (pixel noise, robust loss); [`ActiveLoop::new`] takes the
    /// scorer's pixel noise.
    pub update: UpdateSettings,
    /// Whether a view may be taken more than once (each time with fresh noise).
    pub allow_repeats: bool,
    /// Hard cap on steps, whatever the stopping rule says.
    pub max_steps: usize,
    /// The camera's pose before the first view (e.g. a scene's `current_view`); `None` when
    /// unknown, in which case the cost model decides (the weighted cost charges nothing).
    pub t_world_camera_start: Option<Se3>,
    /// The symmetries the MSSD and ADD-S stopping rules minimise over; `None`: the scorer's
    /// ([`ViewScorer::symmetries`]). Set it to judge success with the object's symmetries while
    /// planning without them (a plain-gain baseline).
    pub success_symmetries: Option<ObjectSymmetries>,
}

/// Default step cap of [`ActiveLoop::new`].
pub const DEFAULT_LOOP_MAX_STEPS: usize = 64;

impl<'a> ActiveLoop<'a> {
    /// A loop over `scorer`'s candidates, updating with the scorer's pixel noise and no
    /// robust loss, with no repeats, [`DEFAULT_LOOP_MAX_STEPS`] and no start pose; set the
    /// other fields with struct update syntax.
    ///
    /// ```
    /// let scene = nbv_active::simulate::LoopScene::standard()?;
    /// let scorer = scene.scorer()?;
    /// let active = nbv_active::active_loop::ActiveLoop::new(&scorer);
    /// assert_eq!(active.max_steps, nbv_active::active_loop::DEFAULT_LOOP_MAX_STEPS);
    /// approx::assert_relative_eq!(active.update.sigma_px, 1.0);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn new(scorer: &'a ViewScorer) -> Self {
        Self {
            scorer,
            update: UpdateSettings::new(scorer.noise().sigma_px()),
            allow_repeats: false,
            max_steps: DEFAULT_LOOP_MAX_STEPS,
            t_world_camera_start: None,
            success_symmetries: None,
        }
    }

    /// Predicted gain, cost from `current` and visible-point count of every available view at
    /// `belief`, from the one scorer (the belief's covariance is factored once).
    ///
    /// Views already taken (unless repeats are allowed) and views whose cost from `current`
    /// would exceed `remaining_cost` are left out.
    ///
    /// Errors: a belief the scorer cannot prepare, a cost or gain that cannot be computed.
    pub fn score_views(
        &self,
        belief: &PoseGaussian,
        taken: &[bool],
        remaining_cost: f64,
        current: Option<&Se3>,
    ) -> Result<Vec<ViewScore>, ActiveError> {
        let prepared = self.scorer.prepare(belief)?;
        let n = self.scorer.candidates().len();
        let mut scores = Vec::with_capacity(n);
        for i in 0..n {
            if !self.allow_repeats && taken.get(i).copied().unwrap_or(false) {
                continue;
            }
            if self.scorer.cost(i, current)? > remaining_cost {
                continue;
            }
            let e = self.scorer.evaluate(&prepared, i, current)?;
            scores.push(ViewScore {
                candidate: i,
                gain_nats: e.gain_nats,
                cost: e.cost,
                points_seen: e.seen,
            });
        }
        Ok(scores)
    }

    /// Runs the loop from `prior` until `stop` says so, the policy declines, no view is left,
    /// no view left fits in what remains of the cost budget (reported as
    /// [`StopReason::CostBudget`]), or `max_steps` is reached.
    ///
    /// Errors: those of [`ActiveLoop::score_views`], the sensor and the update, and a total
    /// cost that overflows ([`ActiveError::CostOverflow`]), or a picked view whose policy objective
    /// is not finite ([`ActiveError::ScoreOverflow`]).
    ///
    /// A view in which nothing is measured keeps the belief unchanged (logged with zero
    /// measurements). Costs are charged from the camera's pose before each move: the start
    /// pose, then the previous view's.
    ///
    /// ```
    /// use nbv::cost::WeightedMotionCost;
    /// use nbv_active::active_loop::ActiveLoop;
    /// use nbv_active::policy::InformationGreedy;
    /// use nbv_active::sensor::SimulatedSensor;
    /// use nbv_active::stopping::StoppingRule;
    /// let mut s = nbv_active::simulate::LoopScene::standard()?;
    /// s.motion_cost = Some(WeightedMotionCost::new(1.0, 0.0)?);
    /// let scorer = s.scorer()?;
    /// let active = ActiveLoop {
    ///     t_world_camera_start: Some(s.candidates[0].t_world_camera),
    ///     ..ActiveLoop::new(&scorer)
    /// };
    /// let mut sensor = SimulatedSensor::new(&s.camera, &s.points, *s.prior.mean(), s.sigma_px, 1);
    /// let log = active.run(&s.prior, &mut InformationGreedy, &StoppingRule::MaxViews { views: 2 }, &mut sensor)?;
    /// assert_eq!(log.steps.len(), 2);
    /// assert!(log.steps[1].entropy_after_nats < log.steps[0].entropy_before_nats);
    /// // Each view's fixed cost of 1 plus the metres travelled to it.
    /// let first = s.candidates.iter().find(|c| c.id == log.steps[0].view_id).map(|c| c.t_world_camera);
    /// let travel = first.map_or(f64::NAN, |t| (t.translation() - s.candidates[0].t_world_camera.translation()).norm());
    /// approx::assert_relative_eq!(log.steps[0].cost, 1.0 + travel, epsilon = 1e-12);
    /// approx::assert_relative_eq!(log.total_cost, log.steps[0].cost + log.steps[1].cost);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn run(
        &self,
        prior: &PoseGaussian,
        policy: &mut dyn SelectionPolicy,
        stop: &StoppingRule,
        sensor: &mut dyn Sensor,
    ) -> Result<LoopLog, ActiveError> {
        let truth = sensor.truth();
        let mut belief = *prior;
        let mut progress = LoopProgress::default();
        let candidates = self.scorer.candidates();
        let mut taken = vec![false; candidates.len()];
        let mut steps = Vec::new();
        let cost_budget = stop.cost_budget().unwrap_or(f64::INFINITY);
        let mut current = self.t_world_camera_start;
        // The object model of the pose-error rules (MSSD, ADD-S), built once per run.
        let model = if stop.needs_model() {
            let points = self.scorer.points();
            let points_object = (0..points.len()).filter_map(|i| points.point(i)).collect();
            let symmetries = self
                .success_symmetries
                .as_ref()
                .unwrap_or_else(|| self.scorer.symmetries());
            Some(PoseErrorModel::try_new(points_object, symmetries)?)
        } else {
            None
        };
        let stop_reason = loop {
            if let Some(reason) =
                stop.check_with_model(belief.covariance(), &progress, model.as_ref())?
            {
                break reason;
            }
            if steps.len() >= self.max_steps {
                break StopReason::ViewBudget {
                    views_taken: progress.views_taken,
                };
            }
            let scores = self.score_views(
                &belief,
                &taken,
                cost_budget - progress.total_cost,
                current.as_ref(),
            )?;
            let Some(pick) = policy.choose(self.scorer, &scores) else {
                // Views are left out of `scores` only when taken or beyond the budget: with
                // untaken views left and none offered, the cost budget is what stopped us.
                let untaken = self.allow_repeats || taken.iter().any(|t| !t);
                break if scores.is_empty() && untaken {
                    StopReason::CostBudget {
                        total_cost: progress.total_cost,
                    }
                } else {
                    StopReason::NoViewsLeft
                };
            };
            let score = scores[pick];
            let view = &candidates[score.candidate];
            if let Some(objective) = policy.objective(&score)
                && !objective.is_finite()
            {
                return Err(ActiveError::ScoreOverflow {
                    step: steps.len() + 1,
                    view_id: view.id.clone(),
                    score: objective,
                    gain_nats: score.gain_nats,
                    cost: score.cost,
                });
            }
            let measurements = sensor.observe(view)?;
            let entropy_before = belief.entropy_nats();
            let (iterations, outcome, points_dropped) = if measurements.is_empty() {
                (0, None, 0)
            } else {
                let out = update_belief(
                    &belief,
                    self.scorer.camera(),
                    &view.t_world_camera,
                    self.scorer.points(),
                    &measurements,
                    &self.update,
                )?;
                belief = out.posterior;
                (out.iterations, Some(out.outcome), out.points_dropped)
            };
            taken[score.candidate] = true;
            current = Some(view.t_world_camera);
            progress.views_taken += 1;
            progress.total_cost += score.cost;
            if !progress.total_cost.is_finite() {
                return Err(ActiveError::CostOverflow {
                    step: steps.len() + 1,
                    view_id: view.id.clone(),
                    cost: score.cost,
                });
            }
            steps.push(StepLog {
                step: steps.len() + 1,
                view_id: view.id.clone(),
                predicted_gain_nats: score.gain_nats,
                entropy_before_nats: entropy_before,
                entropy_after_nats: belief.entropy_nats(),
                cost: score.cost,
                measurements: measurements.len(),
                points_dropped,
                iterations,
                outcome,
                posterior_std: belief.std_per_axis().into(),
                error_after: truth.map(|t| PoseErrorLog::of(&belief, &t)),
            });
        };
        Ok(LoopLog {
            policy: policy.name(),
            initial_error: truth.map(|t| PoseErrorLog::of(prior, &t)),
            initial_entropy_nats: prior.entropy_nats(),
            steps,
            stop_reason,
            total_cost: progress.total_cost,
            final_belief: belief,
        })
    }
}
