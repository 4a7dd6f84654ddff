//! The active-perception loop: rank → pick → observe → update → check stop, repeat.
//!
//! [`ActiveLoop::run`] follows the lesson's flowchart for a Gaussian pose belief. Each step
//! predicts every available view's information gain at the current mean,
//! $\Delta H(v) = \tfrac12 \log\det(I + \Sigma J_v)$, lets a [`SelectionPolicy`] pick one,
//! observes it through a [`Sensor`] (real pixels, or [`SimulatedSensor`]), updates the belief
//! with [`update_belief`], and asks a
//! [`StoppingRule`] whether to commit. The returned [`LoopLog`]
//! has one [`StepLog`] per view.
//!
//! A view's cost is its own fixed [`CandidateView::cost`] plus, when the loop has a motion
//! cost model ([`ActiveLoop::motion_cost`], any [`CostModel`]: the weighted
//! translation + rotation cost or a closure), the cost of moving there from where the camera
//! is now — the pose of the last view taken, or [`ActiveLoop::t_world_camera_start`] before
//! the first. Both the gain − λ·cost policy and the cost budget see this cost.
//!
//! Derivation: `docs/derivations/estimation-and-stopping.md`, sections 1 and 5.

use camera::{Camera, ObjectPoints};
use pose_belief::{PoseGaussian, Se3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::NbvError;
use crate::cost::CostModel;
use crate::estimate::{PixelMeasurement, UpdateSettings, update_belief, view_information};
use crate::simulate::simulate_pixels;
use crate::stopping::{LoopProgress, StopReason, StoppingRule};

/// A candidate camera pose the robot can move to, with a fixed cost of using it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CandidateView {
    /// The view's identifier.
    pub id: String,
    /// The camera pose (camera-frame coordinates to world).
    pub t_world_camera: Se3,
    /// The fixed cost of taking this view wherever the camera is (any consistent unit, e.g.
    /// seconds of capture); the loop adds its motion cost, if any, on top.
    pub cost: f64,
}

/// What a policy sees about one available view.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ViewScore {
    /// Index into the loop's candidate list.
    pub candidate: usize,
    /// Predicted information gain at the current belief, nats.
    pub gain_nats: f64,
    /// The view's cost from where the camera is now: its fixed cost plus the motion cost.
    pub cost: f64,
    /// Points the view is predicted to see at the current mean.
    pub points_seen: usize,
}

/// A rule that picks the next view from the available ones.
pub trait SelectionPolicy {
    /// A short name for logs.
    fn name(&self) -> String;
    /// Picks one of `scores` (all available, in candidate order); returns its position in
    /// `scores`, or `None` to stop because nothing is worth taking.
    fn choose(&mut self, candidates: &[CandidateView], scores: &[ViewScore]) -> Option<usize>;
}

/// Position of the largest `key`, ties to the lowest candidate index (deterministic).
fn argmax_by(scores: &[ViewScore], key: impl Fn(&ViewScore) -> f64) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, s) in scores.iter().enumerate() {
        let k = key(s);
        if k.is_nan() {
            continue;
        }
        match best {
            Some((_, b)) if k.total_cmp(&b).is_le() => {}
            _ => best = Some((i, k)),
        }
    }
    best.map(|(i, _)| i)
}

/// Information-greedy: the view with the largest predicted gain.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct InformationGreedy;

impl SelectionPolicy for InformationGreedy {
    fn name(&self) -> String {
        "information_greedy".into()
    }
    fn choose(&mut self, _: &[CandidateView], scores: &[ViewScore]) -> Option<usize> {
        argmax_by(scores, |s| s.gain_nats)
    }
}

/// Gain minus cost: the view maximising $\Delta H - \lambda c$.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainMinusCost {
    /// Nats per unit cost.
    pub lambda: f64,
}

impl SelectionPolicy for GainMinusCost {
    fn name(&self) -> String {
        format!("gain_minus_cost(lambda={})", self.lambda)
    }
    fn choose(&mut self, _: &[CandidateView], scores: &[ViewScore]) -> Option<usize> {
        argmax_by(scores, |s| s.gain_nats - self.lambda * s.cost)
    }
}

/// Uniformly random among the available views (seeded).
#[derive(Debug)]
pub struct RandomViews {
    rng: StdRng,
}

impl RandomViews {
    /// A seeded random policy.
    ///
    /// ```
    /// use nbv::active::{RandomViews, SelectionPolicy, ViewScore};
    /// let scores: Vec<ViewScore> = (0..5)
    ///     .map(|i| ViewScore { candidate: i, gain_nats: 0.0, cost: 0.0, points_seen: 1 })
    ///     .collect();
    /// let a = RandomViews::new(9).choose(&[], &scores);
    /// let b = RandomViews::new(9).choose(&[], &scores);
    /// assert_eq!(a, b);
    /// assert!(a.is_some_and(|i| i < 5));
    /// ```
    pub fn new(seed: u64) -> Self {
        Self {
            rng: StdRng::seed_from_u64(seed),
        }
    }
}

impl SelectionPolicy for RandomViews {
    fn name(&self) -> String {
        "random".into()
    }
    fn choose(&mut self, _: &[CandidateView], scores: &[ViewScore]) -> Option<usize> {
        if scores.is_empty() {
            return None;
        }
        // Rejection-free: the top bits of a u64 times n, shifted (Lemire's multiply-shift,
        // bias below 2^-32 for any n this loop sees).
        let n = scores.len() as u64;
        Some(((u128::from(self.rng.next_u64()) * u128::from(n)) >> 64) as usize)
    }
}

/// A fixed sequence of view ids, taken in order (ids already used or missing are skipped).
#[derive(Debug, Clone, PartialEq)]
pub struct FixedSequence {
    ids: Vec<String>,
    next: usize,
}

impl FixedSequence {
    /// A policy that walks `ids` in order.
    ///
    /// ```
    /// use nbv::active::FixedSequence;
    /// let p = FixedSequence::new(vec!["a".into(), "b".into()]);
    /// assert_eq!(p.ids().len(), 2);
    /// ```
    pub fn new(ids: Vec<String>) -> Self {
        Self { ids, next: 0 }
    }

    /// The sequence.
    ///
    /// ```
    /// let p = nbv::active::FixedSequence::new(vec!["ring-0".into()]);
    /// assert_eq!(p.ids()[0], "ring-0");
    /// ```
    pub fn ids(&self) -> &[String] {
        &self.ids
    }
}

impl SelectionPolicy for FixedSequence {
    fn name(&self) -> String {
        "fixed_sequence".into()
    }
    fn choose(&mut self, candidates: &[CandidateView], scores: &[ViewScore]) -> Option<usize> {
        while self.next < self.ids.len() {
            let id = &self.ids[self.next];
            self.next += 1;
            if let Some(pos) = scores
                .iter()
                .position(|s| candidates.get(s.candidate).is_some_and(|c| &c.id == id))
            {
                return Some(pos);
            }
        }
        None
    }
}

/// A serialisable choice of policy (for files and the command line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PolicySpec {
    /// [`InformationGreedy`].
    InformationGreedy,
    /// [`GainMinusCost`].
    GainMinusCost {
        /// Nats per unit cost.
        lambda: f64,
    },
    /// [`RandomViews`] seeded with the trial seed.
    Random,
    /// [`FixedSequence`].
    FixedSequence {
        /// View ids in order.
        ids: Vec<String>,
    },
}

impl PolicySpec {
    /// Builds the policy; `seed` seeds the random policy.
    ///
    /// ```
    /// use nbv::active::PolicySpec;
    /// assert_eq!(PolicySpec::InformationGreedy.build(0).name(), "information_greedy");
    /// assert_eq!(PolicySpec::Random.build(3).name(), "random");
    /// ```
    pub fn build(&self, seed: u64) -> Box<dyn SelectionPolicy> {
        match self {
            Self::InformationGreedy => Box::new(InformationGreedy),
            Self::GainMinusCost { lambda } => Box::new(GainMinusCost { lambda: *lambda }),
            Self::Random => Box::new(RandomViews::new(seed)),
            Self::FixedSequence { ids } => Box::new(FixedSequence::new(ids.clone())),
        }
    }
}

/// Where measurements come from.
pub trait Sensor {
    /// The measured pixels of the object's points in `view`.
    fn observe(&mut self, view: &CandidateView) -> Result<Vec<PixelMeasurement>, NbvError>;
    /// The true object pose, when known (simulation); used only for logging errors.
    fn truth(&self) -> Option<Se3> {
        None
    }
}

/// A simulated camera: noisy pixels of the visible points at a known true pose (seeded).
#[derive(Debug)]
pub struct SimulatedSensor<'a> {
    camera: &'a Camera,
    points: &'a ObjectPoints,
    t_world_object_true: Se3,
    sigma_px: f64,
    rng: StdRng,
}

impl<'a> SimulatedSensor<'a> {
    /// A simulated sensor seeing `points` on an object at `t_world_object_true`.
    ///
    /// ```
    /// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// use nalgebra::{Point3, Vector3};
    /// use nbv::active::{CandidateView, Sensor, SimulatedSensor};
    /// use pose_belief::{Se3, So3};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
    /// let points = ObjectPoints::try_new(&[Point3::origin(), Point3::new(0.1, 0.0, 0.0)], None)?;
    /// let truth = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 1.0));
    /// let mut sensor = SimulatedSensor::new(&camera, &points, truth, 0.5, 42);
    /// let view = CandidateView { id: "front".into(), t_world_camera: Se3::identity(), cost: 0.0 };
    /// let z = sensor.observe(&view)?;
    /// assert_eq!(z.len(), 2);
    /// // Within 5σ of the true pixel (320, 240).
    /// approx::assert_abs_diff_eq!(z[0].uv.x, 320.0, epsilon = 2.5);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        camera: &'a Camera,
        points: &'a ObjectPoints,
        t_world_object_true: Se3,
        sigma_px: f64,
        seed: u64,
    ) -> Self {
        Self {
            camera,
            points,
            t_world_object_true,
            sigma_px,
            rng: StdRng::seed_from_u64(seed),
        }
    }
}

impl Sensor for SimulatedSensor<'_> {
    fn observe(&mut self, view: &CandidateView) -> Result<Vec<PixelMeasurement>, NbvError> {
        simulate_pixels(
            self.camera,
            &view.t_world_camera,
            &self.t_world_object_true,
            self.points,
            self.sigma_px,
            &mut self.rng,
        )
    }
    fn truth(&self) -> Option<Se3> {
        Some(self.t_world_object_true)
    }
}

/// The belief's error against the truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseErrorLog {
    /// $\Vert \rho \Vert$ of $\mathrm{Log}(\bar T^{-1} T^\ast)$ — the translation error in the
    /// object frame, metres (to first order).
    pub translation_m: f64,
    /// Rotation angle of $\bar T^{-1} T^\ast$, radians.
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
    /// let e = nbv::active::PoseErrorLog::of(&b, &Se3::exp(&Vector6::new(0.02, 0.0, 0.0, 0.0, 0.0, 0.0)));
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepLog {
    /// Step number, from 1.
    pub step: usize,
    /// The chosen view's id.
    pub view_id: String,
    /// Predicted information gain of the view at the belief before the step, nats.
    pub predicted_gain_nats: f64,
    /// Entropy before the update, nats.
    pub entropy_before_nats: f64,
    /// Entropy after the update, nats.
    pub entropy_after_nats: f64,
    /// The view's cost as charged: its fixed cost plus the motion cost from the previous
    /// camera pose.
    pub cost: f64,
    /// Pixels measured.
    pub measurements: usize,
    /// Measurements the update left out because their point could not be projected at the
    /// solution (see [`crate::estimate::UpdateReport::points_dropped`]).
    pub points_dropped: usize,
    /// Gauss–Newton iterations (0 when nothing was seen and the belief was kept).
    pub iterations: usize,
    /// Whether Gauss–Newton converged.
    pub converged: bool,
    /// Error of the updated belief against the truth, when simulated.
    pub error_after: Option<PoseErrorLog>,
}

/// Everything a run of the loop did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopLog {
    /// The policy's name.
    pub policy: String,
    /// Error of the prior against the truth, when simulated.
    pub initial_error: Option<PoseErrorLog>,
    /// Entropy of the prior, nats.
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

/// The loop's fixed inputs: camera, object points, candidates, update settings and the
/// motion cost.
///
/// ```
/// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
/// use nalgebra::{Point3, Vector3};
/// use nbv::active::{ActiveLoop, CandidateView};
/// use nbv::cost::WeightedMotionCost;
/// use nbv::estimate::UpdateSettings;
/// use pose_belief::{Matrix6, PoseGaussian, Se3};
/// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
/// let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 1.0)], None)?;
/// let at = |x: f64| Se3::from_translation(Vector3::new(x, 0.0, 0.0));
/// let candidates = [CandidateView { id: "right".into(), t_world_camera: at(0.3), cost: 0.1 }];
/// let motion = WeightedMotionCost::new(1.0, 1.0)?;
/// let active = ActiveLoop {
///     motion_cost: Some(&motion),
///     t_world_camera_start: Some(at(-0.1)),
///     ..ActiveLoop::new(&camera, &points, &candidates, UpdateSettings::new(1.0))
/// };
/// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
/// let scores = active.score_views(&belief, &[false], f64::INFINITY, active.t_world_camera_start.as_ref())?;
/// // Fixed 0.1 plus 0.4 m of travel.
/// approx::assert_relative_eq!(scores[0].cost, 0.5, epsilon = 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone)]
pub struct ActiveLoop<'a> {
    /// The camera.
    pub camera: &'a Camera,
    /// The object's points (object frame).
    pub points: &'a ObjectPoints,
    /// The views the robot may take.
    pub candidates: &'a [CandidateView],
    /// Belief-update settings (pixel noise, robust loss).
    pub update: UpdateSettings,
    /// Whether a view may be taken more than once (each time with fresh noise).
    pub allow_repeats: bool,
    /// Hard cap on steps, whatever the stopping rule says.
    pub max_steps: usize,
    /// Cost of moving the camera to a candidate from its current pose, added to the
    /// candidate's fixed cost (`None`: fixed costs only). Called as
    /// `cost(candidate.t_world_camera, current)`.
    pub motion_cost: Option<&'a dyn CostModel>,
    /// The camera's pose before the first view (e.g. a scene's `current_view`); `None` when
    /// unknown, in which case the cost model decides (the weighted cost charges nothing).
    pub t_world_camera_start: Option<Se3>,
}

impl std::fmt::Debug for ActiveLoop<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ActiveLoop")
            .field("camera", self.camera)
            .field("points", &self.points.len())
            .field("candidates", &self.candidates.len())
            .field("update", &self.update)
            .field("allow_repeats", &self.allow_repeats)
            .field("max_steps", &self.max_steps)
            .field("motion_cost", &self.motion_cost.is_some())
            .field("t_world_camera_start", &self.t_world_camera_start)
            .finish()
    }
}

/// Default step cap of [`ActiveLoop::new`].
pub const DEFAULT_LOOP_MAX_STEPS: usize = 64;

impl<'a> ActiveLoop<'a> {
    /// A loop with fixed view costs only, no repeats and [`DEFAULT_LOOP_MAX_STEPS`]; set the
    /// other fields with struct update syntax.
    ///
    /// ```
    /// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// use nalgebra::Point3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
    /// let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 1.0)], None)?;
    /// let active = nbv::active::ActiveLoop::new(&camera, &points, &[], nbv::estimate::UpdateSettings::new(1.0));
    /// assert!(active.motion_cost.is_none());
    /// assert_eq!(active.max_steps, nbv::active::DEFAULT_LOOP_MAX_STEPS);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        camera: &'a Camera,
        points: &'a ObjectPoints,
        candidates: &'a [CandidateView],
        update: UpdateSettings,
    ) -> Self {
        Self {
            camera,
            points,
            candidates,
            update,
            allow_repeats: false,
            max_steps: DEFAULT_LOOP_MAX_STEPS,
            motion_cost: None,
            t_world_camera_start: None,
        }
    }

    /// The cost of candidate `index` with the camera at `current`: its fixed cost plus the
    /// motion cost. Errors when the index is out of range or the cost is NaN or infinite.
    ///
    /// ```
    /// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// use nalgebra::{Point3, Vector3};
    /// use nbv::active::{ActiveLoop, CandidateView};
    /// use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)?, 0.05)?;
    /// let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 1.0)], None)?;
    /// let c = [CandidateView { id: "up".into(), t_world_camera: Se3::from_translation(Vector3::new(0.0, -0.2, 0.0)), cost: 1.0 }];
    /// // A closure as the motion cost: 10 per metre of height change.
    /// let lift = |v: &Se3, cur: Option<&Se3>| cur.map_or(0.0, |c| 10.0 * (v.translation().y - c.translation().y).abs());
    /// let active = ActiveLoop { motion_cost: Some(&lift),
    ///     ..ActiveLoop::new(&camera, &points, &c, nbv::estimate::UpdateSettings::new(1.0)) };
    /// approx::assert_relative_eq!(active.view_cost(0, Some(&Se3::identity()))?, 3.0, epsilon = 1e-12);
    /// approx::assert_relative_eq!(active.view_cost(0, None)?, 1.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn view_cost(&self, index: usize, current: Option<&Se3>) -> Result<f64, NbvError> {
        let c = self
            .candidates
            .get(index)
            .ok_or(NbvError::IndexOutOfRange {
                index,
                len: self.candidates.len(),
            })?;
        let motion = self
            .motion_cost
            .map_or(0.0, |m| m.cost(&c.t_world_camera, current));
        let cost = c.cost + motion;
        if !cost.is_finite() {
            return Err(NbvError::NonFiniteCost {
                id: c.id.clone(),
                value: cost,
            });
        }
        Ok(cost)
    }

    /// Predicted gain, cost from `current` and visible-point count of every available view at
    /// `belief`.
    ///
    /// Views already taken (unless repeats are allowed) and views whose cost from `current`
    /// would exceed `remaining_cost` are left out.
    pub fn score_views(
        &self,
        belief: &PoseGaussian,
        taken: &[bool],
        remaining_cost: f64,
        current: Option<&Se3>,
    ) -> Result<Vec<ViewScore>, NbvError> {
        let mut scores = Vec::with_capacity(self.candidates.len());
        for (i, c) in self.candidates.iter().enumerate() {
            if !self.allow_repeats && taken.get(i).copied().unwrap_or(false) {
                continue;
            }
            let cost = self.view_cost(i, current)?;
            if cost > remaining_cost {
                continue;
            }
            let (j, seen) = view_information(
                self.camera,
                &c.t_world_camera,
                belief.mean(),
                self.points,
                self.update.sigma_px,
            )?;
            let gain_nats = predicted_gain_nats(belief, &j)?;
            scores.push(ViewScore {
                candidate: i,
                gain_nats,
                cost,
                points_seen: seen,
            });
        }
        Ok(scores)
    }

    /// Runs the loop from `prior` until `stop` says so, the policy declines, no view is left,
    /// or `max_steps` is reached.
    ///
    /// A view in which nothing is measured keeps the belief unchanged (logged with zero
    /// measurements). Costs are charged from the camera's pose before each move: the start
    /// pose, then the previous view's.
    ///
    /// ```
    /// use nbv::active::{ActiveLoop, InformationGreedy, SimulatedSensor};
    /// use nbv::cost::WeightedMotionCost;
    /// use nbv::estimate::UpdateSettings;
    /// use nbv::stopping::StoppingRule;
    /// let s = nbv::simulate::LoopScene::standard()?;
    /// let motion = WeightedMotionCost::new(1.0, 0.0)?;
    /// let active = ActiveLoop {
    ///     motion_cost: Some(&motion),
    ///     t_world_camera_start: Some(s.candidates[0].t_world_camera),
    ///     ..ActiveLoop::new(&s.camera, &s.points, &s.candidates, UpdateSettings::new(s.sigma_px))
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
    /// # Ok::<(), nbv::NbvError>(())
    /// ```
    pub fn run(
        &self,
        prior: &PoseGaussian,
        policy: &mut dyn SelectionPolicy,
        stop: &StoppingRule,
        sensor: &mut dyn Sensor,
    ) -> Result<LoopLog, NbvError> {
        let truth = sensor.truth();
        let mut belief = *prior;
        let mut progress = LoopProgress::default();
        let mut taken = vec![false; self.candidates.len()];
        let mut steps = Vec::new();
        let cost_budget = stop.cost_budget().unwrap_or(f64::INFINITY);
        let mut current = self.t_world_camera_start;
        let stop_reason = loop {
            if let Some(reason) = stop.check(belief.covariance(), &progress)? {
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
            let Some(pick) = policy.choose(self.candidates, &scores) else {
                break StopReason::NoViewsLeft;
            };
            let score = scores[pick];
            let view = &self.candidates[score.candidate];
            let measurements = sensor.observe(view)?;
            let entropy_before = belief.entropy_nats();
            let (iterations, converged, points_dropped) = if measurements.is_empty() {
                (0, true, 0)
            } else {
                let out = update_belief(
                    &belief,
                    self.camera,
                    &view.t_world_camera,
                    self.points,
                    &measurements,
                    &self.update,
                )?;
                belief = out.posterior;
                (out.iterations, out.converged, out.points_dropped)
            };
            taken[score.candidate] = true;
            current = Some(view.t_world_camera);
            progress.views_taken += 1;
            progress.total_cost += score.cost;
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
                converged,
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

/// $\tfrac12 \log\det(I + \Sigma J)$, the predicted entropy reduction, from the `fisher` crate.
fn predicted_gain_nats(belief: &PoseGaussian, j: &nalgebra::Matrix6<f64>) -> Result<f64, NbvError> {
    let fisher_err = |source: fisher::FisherError| NbvError::InvalidParameter {
        parameter: "predicted gain",
        reason: source.to_string(),
    };
    let prior = fisher::GaussianPrior6::try_new(belief.covariance()).map_err(fisher_err)?;
    let info = fisher::Information6::try_new(j).map_err(fisher_err)?;
    prior.gain_nats(&info).map_err(fisher_err)
}
