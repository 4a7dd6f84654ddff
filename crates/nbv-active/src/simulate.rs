//! Seeded simulation: noisy pixels of the visible points, a standard validation scene, and
//! many-trial runs of the active loop with summary statistics.
//!
//! Derivation of the noise model and of the statistics: `docs/derivations/estimation-and-stopping.md`.

use std::collections::BTreeMap;
use std::sync::Arc;

use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
use mesh::OcclusionScene;
use nalgebra::{Matrix6, Point3, Vector3, Vector6};
use nbv::cost::WeightedMotionCost;
use nbv::hypotheses::PoseHypotheses;
use nbv::problem::Candidate;
use nbv::scorer::ViewScorer;
use nbv::symmetry::ObjectSymmetries;
use pose_belief::sampling::tangent_sample;
use pose_belief::{PoseGaussian, Se3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::ActiveError;
use crate::active_loop::{ActiveLoop, LoopLog};
use crate::estimate::UpdateSettings;
use crate::policy::PolicySpec;
use crate::sensor::SimulatedSensor;
use crate::stopping::StoppingRule;
use crate::stopping::stats::chi_square_quantile;

/// Camera pose at `centre` looking at `target`, image "down" towards world −z (`up` = +z).
///
/// The optical axis $z_c$ points at the target, $y_c$ is the part of world-down orthogonal
/// to it, $x_c = y_c \times z_c$ ([`nbv::viewpoints::look_at`] with up = +z). Fails when
/// the line of sight is vertical.
///
/// ```
/// use nalgebra::Vector3;
/// let t = nbv_active::simulate::look_at(&Vector3::new(1.0, 0.0, 0.0), &Vector3::zeros())?;
/// // The optical axis points from the camera to the target: world −x.
/// approx::assert_relative_eq!((t.rotation_matrix() * Vector3::z()).x, -1.0, epsilon = 1e-12);
/// // Image down is world down.
/// approx::assert_relative_eq!((t.rotation_matrix() * Vector3::y()).z, -1.0, epsilon = 1e-12);
/// # Ok::<(), nbv_active::ActiveError>(())
/// ```
pub fn look_at(centre: &Vector3<f64>, target: &Vector3<f64>) -> Result<Se3, ActiveError> {
    // The viewpoint generators' look-at, with world +z as up.
    nbv::viewpoints::look_at(
        &Point3::from(*centre),
        &Point3::from(*target),
        &Vector3::z(),
    )
    .map_err(ActiveError::from)
}

/// Everything a simulated loop needs: camera, object points, candidate views, prior, noise.
#[derive(Debug, Clone)]
pub struct LoopScene {
    /// The camera.
    pub camera: Camera,
    /// The object's points (object frame), with normals for back-face culling.
    pub points: ObjectPoints,
    /// The candidate views (with their fixed costs).
    pub candidates: Vec<Candidate>,
    /// The prior belief on `T_world_object` (with `hypotheses`, the heaviest one's).
    pub prior: PoseGaussian,
    /// Competing pose hypotheses in place of the one Gaussian `prior` (`None`: `prior`):
    /// the loop then runs [`ActiveLoop::run_hypotheses`], and truths drawn from the prior
    /// come from the mixture.
    pub hypotheses: Option<PoseHypotheses>,
    /// Pixel noise per axis (pixels).
    pub sigma_px: f64,
    /// Motion cost from the camera's current pose, added to each view's fixed cost (`None`:
    /// fixed costs only). For any other [`nbv::cost::CostModel`], e.g. a closure, build a
    /// [`ViewScorer`] with it and an [`ActiveLoop`] directly.
    pub motion_cost: Option<WeightedMotionCost>,
    /// The camera's pose before the first view.
    pub t_world_camera_start: Option<Se3>,
    /// The object's symmetries: with a continuous one the scorer (hence every policy) scores
    /// views modulo it, and the MSSD / ADD-S rules minimise over them.
    pub symmetries: ObjectSymmetries,
    /// What hides object points (the object's own mesh, occluders; `None`: nothing): the
    /// scorer credits views only with points unhidden at the belief mean, and the
    /// simulated sensor measures only points unhidden at the true pose.
    pub occlusion: Option<Arc<OcclusionScene>>,
}

/// Half extents of the standard scene's box object, metres (a 16 × 10 × 6 cm box).
const BOX_HALF_EXTENTS_M: [f64; 3] = [0.08, 0.05, 0.03];
/// Prior standard deviations of the standard scene: 2 cm per translation axis, 0.1 rad per
/// rotation axis (a coarse detector's output).
const STANDARD_PRIOR_STD: [f64; 6] = [0.02, 0.02, 0.02, 0.1, 0.1, 0.1];
/// Elevation of the standard scene's fixed ring of views, radians (20°).
const RING_ELEVATION_RAD: f64 = 0.349_065_850_398_865_9;
/// Radius of the ring, metres.
const RING_RADIUS_M: f64 = 0.6;

impl LoopScene {
    /// The standard validation scene.
    ///
    /// A 16 × 10 × 6 cm box at the world origin with 4 points on each face (outward normals,
    /// so each view sees only the faces turned to it); a 640 × 480 camera with
    /// $f = 600$ px and $\sigma = 1$ px; 32 candidate views on a hemisphere (radii 0.4 m and
    /// 0.6 m, elevations 20° and 55°, 8 azimuths), each costing 1 (fixed; no motion cost). The views with ids
    /// `ring-0` … `ring-7` are the fixed ring (0.6 m, 20°), in azimuth order. Prior: mean at
    /// the origin, standard deviations 2 cm and 0.1 rad.
    ///
    /// ```
    /// let scene = nbv_active::simulate::LoopScene::standard()?;
    /// assert_eq!(scene.candidates.len(), 32);
    /// assert_eq!(scene.points.len(), 24);
    /// assert_eq!(nbv_active::simulate::LoopScene::ring_ids().len(), 8);
    /// approx::assert_relative_eq!(scene.prior.std_per_axis()[0], 0.02, epsilon = 1e-15);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn standard() -> Result<Self, ActiveError> {
        let intrinsics =
            PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480).map_err(|source| {
                ActiveError::Camera {
                    context: "standard scene intrinsics",
                    source,
                }
            })?;
        let camera = Camera::pinhole(intrinsics, 0.05).map_err(|source| ActiveError::Camera {
            context: "standard scene camera",
            source,
        })?;
        let [hx, hy, hz] = BOX_HALF_EXTENTS_M;
        let mut pts = Vec::new();
        let mut normals = Vec::new();
        // Two faces per axis, a 2 × 2 grid of points at half the face's half-extents.
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                let h = [hx, hy, hz];
                for (a, b) in [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)] {
                    let mut p = [0.0; 3];
                    p[axis] = sign * h[axis];
                    p[u] = a * h[u];
                    p[v] = b * h[v];
                    pts.push(Point3::new(p[0], p[1], p[2]));
                    let mut n = Vector3::zeros();
                    n[axis] = sign;
                    normals.push(n);
                }
            }
        }
        let points =
            ObjectPoints::try_new(&pts, Some(&normals)).map_err(|source| ActiveError::Camera {
                context: "standard scene points",
                source,
            })?;
        let mut candidates = Vec::new();
        let ring = [(RING_RADIUS_M, RING_ELEVATION_RAD, "ring")];
        let others = [
            (0.4, RING_ELEVATION_RAD, "near-low"),
            (0.4, 0.959_931_088_596_881_2, "near-high"),
            (0.6, 0.959_931_088_596_881_2, "far-high"),
        ];
        for (radius, elevation, name) in ring.iter().chain(others.iter()) {
            for k in 0..8 {
                let azimuth = f64::from(k) * std::f64::consts::FRAC_PI_4;
                let centre = Vector3::new(
                    radius * elevation.cos() * azimuth.cos(),
                    radius * elevation.cos() * azimuth.sin(),
                    radius * elevation.sin(),
                );
                candidates.push(
                    Candidate::new(format!("{name}-{k}"), look_at(&centre, &Vector3::zeros())?)
                        .with_fixed_cost(1.0),
                );
            }
        }
        let cov = Matrix6::from_diagonal(&Vector6::from_iterator(
            STANDARD_PRIOR_STD.iter().map(|s| s * s),
        ));
        let prior = PoseGaussian::try_new(Se3::identity(), cov).map_err(|source| {
            ActiveError::PoseBelief {
                context: "standard scene prior",
                source,
            }
        })?;
        Ok(Self {
            camera,
            points,
            candidates,
            prior,
            hypotheses: None,
            sigma_px: 1.0,
            motion_cost: None,
            t_world_camera_start: None,
            symmetries: ObjectSymmetries::none(),
            occlusion: None,
        })
    }

    /// The one view scorer of this scene: its candidates (with their fixed costs), camera,
    /// pixel noise, points and motion cost (none when `motion_cost` is `None`).
    ///
    /// Errors: a pixel noise that is not positive, an empty or duplicate candidate set, no
    /// points.
    ///
    /// ```
    /// let scene = nbv_active::simulate::LoopScene::standard()?;
    /// let scorer = scene.scorer()?;
    /// assert_eq!(scorer.candidates().len(), 32);
    /// // No motion cost: a view costs its fixed 1 wherever the camera is.
    /// approx::assert_relative_eq!(scorer.cost(0, Some(&pose_belief::Se3::identity()))?, 1.0);
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn scorer(&self) -> Result<ViewScorer, ActiveError> {
        let noise = PixelNoise::try_new(self.sigma_px).map_err(|source| ActiveError::Camera {
            context: "the loop scene's pixel noise",
            source,
        })?;
        let motion = self
            .motion_cost
            .unwrap_or(WeightedMotionCost::new(0.0, 0.0)?);
        let scorer = ViewScorer::try_new(
            self.candidates.clone(),
            self.camera,
            noise,
            self.points.clone(),
        )?
        .with_cost_model(motion)
        .with_symmetries(&self.symmetries)?;
        Ok(match &self.occlusion {
            Some(occlusion) => scorer.with_occlusion(Arc::clone(occlusion)),
            None => scorer,
        })
    }

    /// Ids of the standard scene's fixed ring, in azimuth order.
    ///
    /// ```
    /// assert_eq!(nbv_active::simulate::LoopScene::ring_ids()[3], "ring-3");
    /// ```
    pub fn ring_ids() -> Vec<String> {
        (0..8).map(|k| format!("ring-{k}")).collect()
    }
}

/// Where each trial's true pose comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TruthSpec {
    /// The same true pose in every trial (only the pixel noise changes).
    Fixed {
        /// The true `T_world_object`.
        t_world_object: Se3,
    },
    /// A fresh draw from the prior in every trial (what consistency checks need).
    SampleFromPrior,
}

/// A many-trial simulation of the loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationSpec {
    /// The view-selection policy.
    pub policy: PolicySpec,
    /// The stopping rule.
    pub stop: StoppingRule,
    /// Where the true pose comes from.
    pub truth: TruthSpec,
    /// Master seed; trial `i` derives its own streams from it.
    pub seed: u64,
    /// Number of trials.
    pub trials: usize,
    /// Huber threshold in pixels, if any.
    pub huber_px: Option<f64>,
    /// Whether a view may be taken twice.
    pub allow_repeats: bool,
    /// Hard cap on steps per trial.
    pub max_steps: usize,
}

/// Mean, median and 90th percentile of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SampleSummary {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// 90th percentile (nearest rank).
    pub p90: f64,
}

impl SampleSummary {
    /// Summarises `values` (NaN if empty). The mean of finite values is finite, even
    /// when their sum is not.
    ///
    /// ```
    /// let s = nbv_active::simulate::SampleSummary::of(&[3.0, 1.0, 2.0]);
    /// approx::assert_relative_eq!(s.mean, 2.0);
    /// approx::assert_relative_eq!(s.median, 2.0);
    /// let big = nbv_active::simulate::SampleSummary::of(&[1.5e308, 1.7e308]);
    /// approx::assert_relative_eq!(big.mean, 1.6e308);
    /// ```
    pub fn of(values: &[f64]) -> Self {
        if values.is_empty() {
            return Self {
                mean: f64::NAN,
                median: f64::NAN,
                p90: f64::NAN,
            };
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        let rank = ((0.9 * n as f64).ceil() as usize).clamp(1, n) - 1;
        // The plain sum, unless it overflows: then the sum of the shares, which cannot.
        let sum = v.iter().sum::<f64>();
        let mean = if sum.is_finite() {
            sum / n as f64
        } else {
            v.iter().map(|x| x / n as f64).sum()
        };
        Self {
            mean,
            median,
            p90: v[rank],
        }
    }
}

/// Summary statistics over the trials of a simulation.
///
/// Serialised (serde) as `trials`, `views_taken`, `final_translation_error`,
/// `final_rotation_error`, `final_nees`, `mean_nees_bounds_95`, `stop_reasons`, `total_cost`
/// (SI units, no unit suffixes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationSummary {
    /// Trials run.
    pub trials: usize,
    /// Views taken per trial (`views_taken`).
    #[serde(rename = "views_taken")]
    pub views: SampleSummary,
    /// Final translation error, metres (`final_translation_error`).
    #[serde(rename = "final_translation_error")]
    pub final_translation_error_m: SampleSummary,
    /// Final rotation error, radians (`final_rotation_error`).
    #[serde(rename = "final_rotation_error")]
    pub final_rotation_error_rad: SampleSummary,
    /// Final NEES.
    pub final_nees: SampleSummary,
    /// Two-sided 95 % acceptance interval of the mean NEES for this many trials
    /// (χ²₆ₙ quantiles over n), valid when the truth is drawn from the prior.
    pub mean_nees_bounds_95: (f64, f64),
    /// How many trials stopped for each reason.
    pub stop_reasons: BTreeMap<String, usize>,
    /// Total cost per trial.
    pub total_cost: SampleSummary,
}

/// The result of [`run_simulation`]: every trial's log and the summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationReport {
    /// Per-trial logs.
    pub trials: Vec<LoopLog>,
    /// Summary over trials.
    pub summary: SimulationSummary,
}

/// SplitMix64: decorrelated per-trial seeds from one master seed.
fn split_seed(seed: u64, trial: u64, stream: u64) -> u64 {
    let mut z = seed
        .wrapping_add(trial.wrapping_mul(0x9E37_79B9_7F4A_7C15))
        .wrapping_add(stream.wrapping_mul(0xD1B5_4A32_D192_ED03));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The true pose of trial `trial`: fixed, or drawn from the prior with a seed derived from
/// `seed` (the same for every policy, so policies are compared on the same truths).
///
/// ```
/// use nbv_active::simulate::{LoopScene, TruthSpec, trial_truth};
/// let scene = LoopScene::standard()?;
/// let a = trial_truth(&scene.prior, &TruthSpec::SampleFromPrior, 5, 2);
/// let b = trial_truth(&scene.prior, &TruthSpec::SampleFromPrior, 5, 2);
/// approx::assert_relative_eq!(a.log().as_slice(), b.log().as_slice());
/// # Ok::<(), nbv_active::ActiveError>(())
/// ```
pub fn trial_truth(prior: &PoseGaussian, truth: &TruthSpec, seed: u64, trial: usize) -> Se3 {
    match truth {
        TruthSpec::Fixed { t_world_object } => *t_world_object,
        TruthSpec::SampleFromPrior => {
            let mut rng = StdRng::seed_from_u64(split_seed(seed, trial as u64, 1));
            let xi = tangent_sample(prior.cholesky_lower(), &mut rng);
            prior.mean().compose(&Se3::exp(&xi))
        }
    }
}

/// The true pose of trial `trial` under competing hypotheses, and the index of the
/// hypothesis it was drawn from: with [`TruthSpec::SampleFromPrior`], a hypothesis drawn by
/// weight, then a pose from its Gaussian (one stream derived from `seed` and `trial`);
/// a fixed truth has no hypothesis (`None`).
///
/// ```
/// use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
/// use nbv_active::simulate::{TruthSpec, trial_truth_hypotheses};
/// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
/// let at = |x, w| PoseHypothesis { weight: w, belief: PoseGaussian::try_new(Se3::from_translation(Vector3::new(x, 0.0, 0.0)), Matrix6::identity() * 1e-8).unwrap() };
/// let set = PoseHypotheses::try_new(vec![at(0.0, 0.3), at(1.0, 0.7)])?;
/// let drawn: Vec<usize> = (0..1000).filter_map(|i| trial_truth_hypotheses(&set, &TruthSpec::SampleFromPrior, 9, i).1).collect();
/// let ones = drawn.iter().filter(|&&h| h == 1).count();
/// assert!((600..800).contains(&ones), "{ones}");
/// let (t, h) = trial_truth_hypotheses(&set, &TruthSpec::SampleFromPrior, 9, 0);
/// assert!((t.translation().x - h.map_or(-1.0, |h| h as f64)).abs() < 1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn trial_truth_hypotheses(
    hypotheses: &PoseHypotheses,
    truth: &TruthSpec,
    seed: u64,
    trial: usize,
) -> (Se3, Option<usize>) {
    match truth {
        TruthSpec::Fixed { t_world_object } => (*t_world_object, None),
        TruthSpec::SampleFromPrior => {
            let mut rng = StdRng::seed_from_u64(split_seed(seed, trial as u64, 1));
            let set = hypotheses.hypotheses();
            let u: f64 = rng.random();
            let mut acc = 0.0;
            let mut label = set.len() - 1;
            for (i, h) in set.iter().enumerate() {
                acc += h.weight;
                if u < acc {
                    label = i;
                    break;
                }
            }
            let belief = &set[label].belief;
            let xi = tangent_sample(belief.cholesky_lower(), &mut rng);
            (belief.mean().compose(&Se3::exp(&xi)), Some(label))
        }
    }
}

/// Runs `spec.trials` seeded trials of the loop on `scene`, calling `on_trial` after each.
///
/// Trial `i` draws its truth, pixel noise and (for the random policy) view choices from
/// streams derived from `spec.seed` and `i`, so a run repeats exactly and different policies
/// see the same truths and noise seeds.
///
/// ```
/// use nbv_active::policy::PolicySpec;
/// use nbv_active::simulate::{LoopScene, SimulationSpec, TruthSpec, run_simulation};
/// use nbv_active::stopping::StoppingRule;
/// let scene = LoopScene::standard()?;
/// let spec = SimulationSpec {
///     policy: PolicySpec::InformationGreedy,
///     stop: StoppingRule::MaxViews { views: 2 },
///     truth: TruthSpec::SampleFromPrior,
///     seed: 1, trials: 3, huber_px: None, allow_repeats: false, max_steps: 10,
/// };
/// let report = run_simulation(&scene, &spec, &mut |_| {})?;
/// assert_eq!(report.trials.len(), 3);
/// approx::assert_relative_eq!(report.summary.views.mean, 2.0);
/// # Ok::<(), nbv_active::ActiveError>(())
/// ```
pub fn run_simulation(
    scene: &LoopScene,
    spec: &SimulationSpec,
    on_trial: &mut dyn FnMut(usize),
) -> Result<SimulationReport, ActiveError> {
    if spec.trials == 0 {
        return Err(ActiveError::InvalidThreshold {
            field: "trials",
            value: 0.0,
        });
    }
    spec.policy.check(&scene.candidates)?;
    let mut update = UpdateSettings::new(scene.sigma_px);
    update.huber_px = spec.huber_px;
    let scorer = scene.scorer()?;
    let active = ActiveLoop {
        update,
        allow_repeats: spec.allow_repeats,
        max_steps: spec.max_steps,
        t_world_camera_start: scene.t_world_camera_start,
        ..ActiveLoop::new(&scorer)
    };
    // Truths are drawn from the merged hypotheses, whose indices the logs' labels are.
    let hypotheses = match &scene.hypotheses {
        Some(h) => Some(
            scorer
                .prepare_hypotheses(h.clone(), active.hypotheses.options)?
                .merged()
                .clone(),
        ),
        None => None,
    };
    let mut trials = Vec::with_capacity(spec.trials);
    for i in 0..spec.trials {
        let (truth, label) = match &hypotheses {
            Some(h) => trial_truth_hypotheses(h, &spec.truth, spec.seed, i),
            None => (trial_truth(&scene.prior, &spec.truth, spec.seed, i), None),
        };
        let mut sensor = SimulatedSensor::new(
            &scene.camera,
            &scene.points,
            truth,
            scene.sigma_px,
            split_seed(spec.seed, i as u64, 2),
        )
        .with_occlusion(scene.occlusion.clone());
        let mut policy = spec.policy.build(split_seed(spec.seed, i as u64, 3));
        let log = match &hypotheses {
            Some(h) => {
                let mut log = active.run_hypotheses(h, policy.as_mut(), &spec.stop, &mut sensor)?;
                log.true_hypothesis = label;
                log
            }
            None => active.run(&scene.prior, policy.as_mut(), &spec.stop, &mut sensor)?,
        };
        trials.push(log);
        on_trial(i + 1);
    }
    let summary = summarise(&trials);
    Ok(SimulationReport { trials, summary })
}

/// Summary statistics of a set of loop logs.
///
/// ```
/// # use nbv_active::policy::PolicySpec;
/// # use nbv_active::simulate::{LoopScene, SimulationSpec, TruthSpec, run_simulation, summarise};
/// # use nbv_active::stopping::StoppingRule;
/// # let scene = LoopScene::standard()?;
/// # let spec = SimulationSpec { policy: PolicySpec::InformationGreedy, stop: StoppingRule::MaxViews { views: 1 },
/// #     truth: TruthSpec::SampleFromPrior, seed: 1, trials: 2, huber_px: None, allow_repeats: false, max_steps: 10 };
/// let report = run_simulation(&scene, &spec, &mut |_| {})?;
/// let s = summarise(&report.trials);
/// assert_eq!(s.trials, 2);
/// assert_eq!(s.stop_reasons.get("view_budget"), Some(&2));
/// # Ok::<(), nbv_active::ActiveError>(())
/// ```
pub fn summarise(trials: &[LoopLog]) -> SimulationSummary {
    let finals: Vec<_> = trials
        .iter()
        .filter_map(|t| {
            t.steps
                .last()
                .and_then(|s| s.error_after)
                .or(t.initial_error)
        })
        .collect();
    let mut stop_reasons = BTreeMap::new();
    for t in trials {
        let key = serde_json::to_value(&t.stop_reason)
            .ok()
            .and_then(|v| v.get("kind").and_then(|k| k.as_str().map(str::to_owned)))
            .unwrap_or_else(|| "unknown".into());
        *stop_reasons.entry(key).or_insert(0) += 1;
    }
    let n = trials.len().max(1);
    let dof = 6 * n;
    SimulationSummary {
        trials: trials.len(),
        views: SampleSummary::of(
            &trials
                .iter()
                .map(|t| t.steps.len() as f64)
                .collect::<Vec<_>>(),
        ),
        final_translation_error_m: SampleSummary::of(
            &finals.iter().map(|e| e.translation_m).collect::<Vec<_>>(),
        ),
        final_rotation_error_rad: SampleSummary::of(
            &finals.iter().map(|e| e.rotation_rad).collect::<Vec<_>>(),
        ),
        final_nees: SampleSummary::of(&finals.iter().map(|e| e.nees).collect::<Vec<_>>()),
        mean_nees_bounds_95: (
            chi_square_quantile(0.025, dof) / n as f64,
            chi_square_quantile(0.975, dof) / n as f64,
        ),
        stop_reasons,
        total_cost: SampleSummary::of(&trials.iter().map(|t| t.total_cost).collect::<Vec<_>>()),
    }
}
