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

use nbv::hypotheses::{PoseHypotheses, PreparedHypotheses};
use nbv::scorer::{HypothesisMi, ViewScorer};
use nbv::symmetry::{ObjectSymmetries, SymmetryQuotient};
use pose_belief::{PoseGaussian, Se3};
use serde::{Deserialize, Serialize};

use crate::ActiveError;
use crate::estimate::{UpdateOutcome, UpdateReport, UpdateSettings, update_belief};
use crate::hypotheses::{
    HypothesisLoopSettings, HypothesisScoring, HypothesisWeight, measurement_log_likelihoods,
};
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
    /// $[\rho_x, \rho_y, \rho_z, \phi_x, \phi_y, \phi_z]$ (metres, radians). With a
    /// continuous symmetry ([`ViewScorer::symmetry_quotient`]), the quotient's coordinates
    /// followed by zeros, as `nbv rank` reports them (one axis: axis point x, y, z, tilt b,
    /// tilt c; a sphere: centre x, y, z).
    pub posterior_std: [f64; 6],
    /// Error of the updated belief against the truth, when simulated.
    pub error_after: Option<PoseErrorLog>,
    /// With competing hypotheses ([`ActiveLoop::run_hypotheses`]): the predicted bounds on
    /// the information about which hypothesis is true, for the view taken (`None` under
    /// [`HypothesisScoring::Dominant`], which does not compute them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hypothesis_mi: Option<HypothesisMi>,
    /// With competing hypotheses: the weights after the update, pruning and merging,
    /// heaviest first. `posterior_std`, `error_after` and the update's counts are then the
    /// heaviest hypothesis's, and the entropies the joint (hypothesis, pose) belief's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hypotheses: Option<Vec<HypothesisWeight>>,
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
    /// Entropy of the prior, nats (`prior_entropy`, as `nbv rank` calls it): over the
    /// quotient with a continuous symmetry, and of the joint (hypothesis, pose) belief with
    /// competing hypotheses, as the steps' entropies are.
    #[serde(rename = "prior_entropy")]
    pub initial_entropy_nats: f64,
    /// The steps, in order.
    pub steps: Vec<StepLog>,
    /// Why the loop stopped.
    pub stop_reason: StopReason,
    /// Total cost of the views taken.
    pub total_cost: f64,
    /// The final belief (with competing hypotheses, the heaviest one's Gaussian).
    pub final_belief: PoseGaussian,
    /// With competing hypotheses: the prior's weights after merging; their `label`s are
    /// the ones the steps' weights refer to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prior_hypotheses: Option<Vec<HypothesisWeight>>,
    /// In a simulation with competing hypotheses: the label of the hypothesis the truth
    /// was drawn from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub true_hypothesis: Option<usize>,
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
    /// How [`ActiveLoop::run_hypotheses`] scores, prunes and merges competing hypotheses.
    pub hypotheses: HypothesisLoopSettings,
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
            hypotheses: HypothesisLoopSettings::default(),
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
        let (scores, _) = self.score_available(taken, remaining_cost, current, |i| {
            self.scorer.evaluate(&prepared, i, current)
        })?;
        Ok(scores)
    }

    /// The views not taken (unless repeats are allowed) whose cost from `current` fits in
    /// `remaining_cost`, each evaluated by `evaluate`, with its hypothesis bounds.
    fn score_available(
        &self,
        taken: &[bool],
        remaining_cost: f64,
        current: Option<&Se3>,
        mut evaluate: impl FnMut(usize) -> Result<nbv::scorer::ViewEvaluation, nbv::NbvError>,
    ) -> Result<(Vec<ViewScore>, Vec<Option<HypothesisMi>>), ActiveError> {
        let n = self.scorer.candidates().len();
        let mut scores = Vec::with_capacity(n);
        let mut bounds = Vec::with_capacity(n);
        for i in 0..n {
            if !self.allow_repeats && taken.get(i).copied().unwrap_or(false) {
                continue;
            }
            if self.scorer.cost(i, current)? > remaining_cost {
                continue;
            }
            let e = evaluate(i)?;
            scores.push(ViewScore {
                candidate: i,
                gain_nats: e.gain_nats,
                cost: e.cost,
                points_seen: e.seen,
            });
            bounds.push(e.hypothesis_mi);
        }
        Ok((scores, bounds))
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
        self.run_set(PoseHypotheses::single(*prior), false, policy, stop, sensor)
    }

    /// [`ActiveLoop::run`] from a belief of competing pose hypotheses
    /// ([`nbv::hypotheses`]), with [`ActiveLoop::hypotheses`]' settings. The prior is merged
    /// under the scorer's symmetries first. Each step:
    ///
    /// 1. scores the views as [`ActiveLoop::hypotheses`]' `scoring` says (by default as
    ///    ranking does: the information about which hypothesis is true plus the weighted
    ///    gain within each);
    /// 2. observes the view taken and reweighs the hypotheses by Bayes' rule with the
    ///    likelihood of what was measured
    ///    ([`crate::hypotheses::measurement_log_likelihoods`]: pixels and visibility; a view
    ///    in which nothing is measured is evidence too), dropping those whose weight falls
    ///    below `prune_below`;
    /// 3. updates each remaining hypothesis's Gaussian with the measurements
    ///    ([`update_belief`]; one under which no measured point projects keeps its
    ///    Gaussian), and merges the ones that have become one pose;
    /// 4. checks the stopping rule with [`StoppingRule::check_hypotheses`] (the robot
    ///    commits to the heaviest hypothesis).
    ///
    /// With one hypothesis this is [`ActiveLoop::run`], bit for bit, and the log carries
    /// no hypothesis fields.
    ///
    /// Errors: those of [`ActiveLoop::run`], and invalid hypothesis settings.
    ///
    /// ```
    /// use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
    /// use nbv_active::active_loop::ActiveLoop;
    /// use nbv_active::policy::InformationGreedy;
    /// use nbv_active::sensor::SimulatedSensor;
    /// use nbv_active::stopping::StoppingRule;
    /// use pose_belief::{PoseGaussian, Se3, So3, Vector3};
    /// let s = nbv_active::simulate::LoopScene::standard()?;
    /// let scorer = s.scorer()?;
    /// let active = ActiveLoop::new(&scorer);
    /// // The box as detected, or turned a quarter about its z axis; the truth is the first.
    /// let quarter = Se3::from_rotation(So3::exp(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)));
    /// let h = |t: Se3| PoseHypothesis { weight: 1.0, belief: PoseGaussian::try_new(t, *s.prior.covariance()).unwrap() };
    /// let prior = PoseHypotheses::try_new(vec![h(Se3::identity()), h(quarter)])?;
    /// let mut sensor = SimulatedSensor::new(&s.camera, &s.points, Se3::identity(), s.sigma_px, 1);
    /// let log = active.run_hypotheses(&prior, &mut InformationGreedy, &StoppingRule::MaxViews { views: 1 }, &mut sensor)?;
    /// // One view tells them apart: the rival is pruned.
    /// let weights = log.steps[0].hypotheses.clone().ok_or("no weights")?;
    /// assert_eq!(weights.len(), 1);
    /// assert_eq!(weights[0].label, 0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn run_hypotheses(
        &self,
        prior: &PoseHypotheses,
        policy: &mut dyn SelectionPolicy,
        stop: &StoppingRule,
        sensor: &mut dyn Sensor,
    ) -> Result<LoopLog, ActiveError> {
        self.run_set(prior.clone(), true, policy, stop, sensor)
    }

    /// Scores every available view under competing hypotheses, as
    /// [`ActiveLoop::score_views`] does for one Gaussian, with the bounds on the
    /// information about which hypothesis is true per view (`None` under
    /// [`HypothesisScoring::Dominant`]).
    fn score_views_hypotheses(
        &self,
        prepared: &PreparedHypotheses,
        taken: &[bool],
        remaining_cost: f64,
        current: Option<&Se3>,
    ) -> Result<(Vec<ViewScore>, Vec<Option<HypothesisMi>>), ActiveError> {
        let merged = prepared.merged();
        let dominant = self
            .scorer
            .prepare(&merged.hypotheses()[merged.dominant()].belief)?;
        self.score_available(taken, remaining_cost, current, |i| {
            match self.hypotheses.scoring {
                HypothesisScoring::Mixture => self.scorer.evaluate_hypotheses(prepared, i, current),
                HypothesisScoring::Dominant => self.scorer.evaluate(&dominant, i, current),
            }
        })
    }

    /// One Gaussian's update; `None` when nothing was measured, or (for a hypothesis
    /// other than the one a single-Gaussian loop updates) when no measured point projects
    /// under it.
    fn update_one(
        &self,
        belief: &PoseGaussian,
        view: &nbv::problem::Candidate,
        measurements: &[crate::estimate::PixelMeasurement],
        tolerate_unprojectable: bool,
    ) -> Result<Option<UpdateReport>, ActiveError> {
        if measurements.is_empty() {
            return Ok(None);
        }
        match update_belief(
            belief,
            self.scorer.camera(),
            &view.t_world_camera,
            self.scorer.points(),
            measurements,
            &self.update,
        ) {
            Ok(out) => Ok(Some(out)),
            Err(ActiveError::NoProjectableMeasurements { .. }) if tolerate_unprojectable => {
                Ok(None)
            }
            Err(e) => Err(e),
        }
    }

    /// The loop over a set of hypotheses (one for [`ActiveLoop::run`]); `mixture` says
    /// whether the log carries the hypothesis fields.
    fn run_set(
        &self,
        prior: PoseHypotheses,
        mixture: bool,
        policy: &mut dyn SelectionPolicy,
        stop: &StoppingRule,
        sensor: &mut dyn Sensor,
    ) -> Result<LoopLog, ActiveError> {
        let settings = &self.hypotheses;
        if !(0.0..1.0).contains(&settings.prune_below) {
            return Err(ActiveError::InvalidProbability {
                field: "prune_below",
                value: settings.prune_below,
            });
        }
        let truth = sensor.truth();
        // Merged once up front; labels index this set.
        let mut set = if mixture {
            self.scorer
                .prepare_hypotheses(prior, settings.options)?
                .merged()
                .clone()
        } else {
            prior
        };
        let mut labels: Vec<usize> = (0..set.hypotheses().len()).collect();
        let weights_of = |set: &PoseHypotheses, labels: &[usize]| {
            set.hypotheses()
                .iter()
                .zip(labels)
                .map(|(h, &label)| HypothesisWeight {
                    label,
                    weight: h.weight,
                })
                .collect::<Vec<_>>()
        };
        let prior_weights = mixture.then(|| weights_of(&set, &labels));
        let prior_dominant = set.hypotheses()[set.dominant()].belief;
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
        // With a continuous symmetry, entropies and standard deviations are the quotient's,
        // as the gains are (`docs/derivations/symmetry.md`).
        let quotient = self.scorer.symmetry_quotient();
        // One hypothesis (`run`) has weight 1, so this is its own entropy exactly.
        let entropy = |set: &PoseHypotheses| set.entropy_nats_in(quotient);
        let prior_entropy = entropy(&set)?;
        let stop_reason = loop {
            if let Some(reason) =
                stop.check_hypotheses(&set, quotient, &progress, model.as_ref())?
            {
                break reason;
            }
            if steps.len() >= self.max_steps {
                break StopReason::ViewBudget {
                    views_taken: progress.views_taken,
                };
            }
            let remaining = cost_budget - progress.total_cost;
            let dominant_belief = set.hypotheses()[set.dominant()].belief;
            let (scores, bounds) = if mixture && set.hypotheses().len() > 1 {
                let prepared = self
                    .scorer
                    .prepare_hypotheses(set.clone(), settings.options)?;
                self.score_views_hypotheses(&prepared, &taken, remaining, current.as_ref())?
            } else {
                let scores =
                    self.score_views(&dominant_belief, &taken, remaining, current.as_ref())?;
                let bounds = vec![None; scores.len()];
                (scores, bounds)
            };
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
            let entropy_before = entropy(&set)?;
            let mut dominant_report = None;
            if set.hypotheses().len() == 1 {
                // One Gaussian: the update alone (Bayes' rule on one weight is 1).
                if let Some(out) = self.update_one(&dominant_belief, view, &measurements, false)? {
                    set = PoseHypotheses::single(out.posterior);
                    dominant_report = Some(out);
                }
            } else {
                let log_l = measurement_log_likelihoods(
                    self.scorer,
                    &view.t_world_camera,
                    &set,
                    &measurements,
                    &settings.options,
                )?;
                let (weighed, kept) = set.bayes_update(&log_l, settings.prune_below)?;
                let dominant = weighed.dominant();
                let mut updated = Vec::with_capacity(kept.len());
                for (k, h) in weighed.hypotheses().iter().enumerate() {
                    let out = self.update_one(&h.belief, view, &measurements, true)?;
                    if k == dominant {
                        dominant_report = out;
                    }
                    updated.push(nbv::hypotheses::PoseHypothesis {
                        weight: h.weight,
                        belief: out.map_or(h.belief, |o| o.posterior),
                    });
                }
                let kept_labels: Vec<usize> = kept.iter().map(|&i| labels[i]).collect();
                let (merged, into) = PoseHypotheses::try_new(updated)?
                    .merge_equivalent(self.scorer.symmetries(), settings.options.merge_distance)?;
                // A merged hypothesis keeps the label of the first (heaviest) one that
                // went into it.
                let mut merged_labels = vec![usize::MAX; merged.hypotheses().len()];
                let mut order: Vec<usize> = (0..into.len()).collect();
                order.sort_by(|&a, &b| {
                    weighed.hypotheses()[b]
                        .weight
                        .total_cmp(&weighed.hypotheses()[a].weight)
                        .then(a.cmp(&b))
                });
                for i in order {
                    if merged_labels[into[i]] == usize::MAX {
                        merged_labels[into[i]] = kept_labels[i];
                    }
                }
                set = merged;
                labels = merged_labels;
            }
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
            let belief = set.hypotheses()[set.dominant()].belief;
            steps.push(StepLog {
                step: steps.len() + 1,
                view_id: view.id.clone(),
                predicted_gain_nats: score.gain_nats,
                entropy_before_nats: entropy_before,
                entropy_after_nats: entropy(&set)?,
                cost: score.cost,
                measurements: measurements.len(),
                points_dropped: dominant_report.map_or(0, |o| o.points_dropped),
                iterations: dominant_report.map_or(0, |o| o.iterations),
                outcome: dominant_report.map(|o| o.outcome),
                posterior_std: reported_std(quotient, &belief),
                error_after: truth.map(|t| PoseErrorLog::of(&belief, &t)),
                hypothesis_mi: if mixture { bounds[pick] } else { None },
                hypotheses: mixture.then(|| weights_of(&set, &labels)),
            });
        };
        Ok(LoopLog {
            policy: policy.name(),
            initial_error: truth.map(|t| PoseErrorLog::of(&prior_dominant, &t)),
            initial_entropy_nats: prior_entropy,
            steps,
            stop_reason,
            total_cost: progress.total_cost,
            final_belief: set.hypotheses()[set.dominant()].belief,
            prior_hypotheses: prior_weights,
            true_hypothesis: None,
        })
    }
}

/// The standard deviations a step reports: per tangent axis, or with a continuous
/// symmetry the quotient's coordinates followed by zeros, as `nbv rank` reports them
/// ([`SymmetryQuotient::coordinate_names`]).
fn reported_std(quotient: Option<&SymmetryQuotient>, belief: &PoseGaussian) -> [f64; 6] {
    match quotient {
        None => belief.std_per_axis().into(),
        Some(q) => {
            let mut out = [0.0; 6];
            for (o, s) in out
                .iter_mut()
                .zip(q.std(&q.covariance(belief.covariance())))
            {
                *o = s;
            }
            out
        }
    }
}
