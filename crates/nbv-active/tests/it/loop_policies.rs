//! The active loop: stop reasons, budgets, policies, step logs, and that information-greedy
//! views beat random ones and the fixed ring on the same seeded truths.

use approx::assert_relative_eq;
use nalgebra::Vector6;
use nbv::cost::CostModel;
use nbv::problem::Candidate;
use nbv::scorer::ViewScorer;
use nbv_active::active_loop::ActiveLoop;
use nbv_active::policy::{FixedSequence, InformationGreedy, PolicySpec};
use nbv_active::sensor::SimulatedSensor;
use nbv_active::simulate::{LoopScene, SimulationSpec, TruthSpec, run_simulation, trial_truth};
use nbv_active::stopping::stats::chi_square_quantile;
use nbv_active::stopping::{DirectionGroup, DirectionStdRule, StopReason, StoppingRule};

fn scene() -> LoopScene {
    LoopScene::standard().unwrap_or_else(|e| panic!("{e}"))
}

/// The one view scorer over a camera, points and candidates, with pixel noise `sigma_px`
/// and a motion cost model.
fn scorer(
    camera: &camera::Camera,
    points: &camera::ObjectPoints,
    candidates: &[Candidate],
    sigma_px: f64,
    motion: impl CostModel + 'static,
) -> ViewScorer {
    let noise = camera::PixelNoise::try_new(sigma_px).unwrap_or_else(|e| panic!("{e}"));
    ViewScorer::try_new(candidates.to_vec(), *camera, noise, points.clone())
        .unwrap_or_else(|e| panic!("{e}"))
        .with_cost_model(motion)
}

fn spec(policy: PolicySpec, stop: StoppingRule, trials: usize) -> SimulationSpec {
    SimulationSpec {
        policy,
        stop,
        truth: TruthSpec::SampleFromPrior,
        seed: 2026,
        trials,
        huber_px: None,
        allow_repeats: false,
        max_steps: 32,
    }
}

/// Translation std ≤ 2 mm on every axis and rotation std ≤ 0.01 rad.
fn precise_enough() -> StoppingRule {
    let t = DirectionGroup::try_new(
        "translation",
        vec![Vector6::x(), Vector6::y(), Vector6::z()],
        0.002,
    );
    let r = DirectionGroup::try_new(
        "rotation",
        (3..6)
            .map(|i| Vector6::from_fn(|r, _| if r == i { 1.0 } else { 0.0 }))
            .collect(),
        0.01,
    );
    let groups = vec![
        t.unwrap_or_else(|e| panic!("{e}")),
        r.unwrap_or_else(|e| panic!("{e}")),
    ];
    StoppingRule::AnyOf {
        rules: vec![
            StoppingRule::DirectionStd(
                DirectionStdRule::try_new(groups).unwrap_or_else(|e| panic!("{e}")),
            ),
            StoppingRule::MaxViews { views: 12 },
        ],
    }
}

fn mean_error_after(report: &nbv_active::simulate::SimulationReport, k: usize) -> f64 {
    let v: Vec<f64> = report
        .trials
        .iter()
        .filter_map(|t| {
            t.steps
                .get(k - 1)
                .and_then(|s| s.error_after)
                .map(|e| e.translation_m)
        })
        .collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn greedy_beats_random_and_the_ring_on_the_same_truths() {
    let s = scene();
    let n = 60;
    let stop = StoppingRule::MaxViews { views: 3 };
    let greedy = run_simulation(
        &s,
        &spec(PolicySpec::InformationGreedy, stop.clone(), n),
        &mut |_| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let random = run_simulation(&s, &spec(PolicySpec::Random, stop.clone(), n), &mut |_| {})
        .unwrap_or_else(|e| panic!("{e}"));
    let ring = run_simulation(
        &s,
        &spec(
            PolicySpec::FixedSequence {
                ids: LoopScene::ring_ids(),
            },
            stop,
            n,
        ),
        &mut |_| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    for k in [1, 2, 3] {
        let (g, r, f) = (
            mean_error_after(&greedy, k),
            mean_error_after(&random, k),
            mean_error_after(&ring, k),
        );
        assert!(
            g < r && g < f,
            "after {k} views: greedy {g}, random {r}, ring {f}"
        );
    }
    // And the greedy belief's entropy is lowest after the same number of views.
    let h = |rep: &nbv_active::simulate::SimulationReport| {
        rep.trials
            .iter()
            .map(|t| t.final_belief.entropy_nats())
            .sum::<f64>()
            / n as f64
    };
    assert!(h(&greedy) < h(&random) && h(&greedy) < h(&ring));
}

#[test]
fn greedy_needs_fewer_views_to_reach_the_threshold() {
    let s = scene();
    let n = 30;
    let g = run_simulation(
        &s,
        &spec(PolicySpec::InformationGreedy, precise_enough(), n),
        &mut |_| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let r = run_simulation(
        &s,
        &spec(PolicySpec::Random, precise_enough(), n),
        &mut |_| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        g.summary.views.mean < r.summary.views.mean,
        "{:?} vs {:?}",
        g.summary.views,
        r.summary.views
    );
    // Greedy reaches the threshold rather than the view cap in every trial.
    assert_eq!(
        g.summary.stop_reasons.get("direction_std_reached"),
        Some(&n)
    );
}

#[test]
fn nees_after_each_step_is_consistent() {
    let s = scene();
    let n = 100;
    let rep = run_simulation(
        &s,
        &spec(
            PolicySpec::InformationGreedy,
            StoppingRule::MaxViews { views: 3 },
            n,
        ),
        &mut |_| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    for k in 0..3 {
        let total: f64 = rep
            .trials
            .iter()
            .filter_map(|t| t.steps.get(k).and_then(|s| s.error_after).map(|e| e.nees))
            .sum();
        let lo = chi_square_quantile(0.0005, 6 * n);
        let hi = chi_square_quantile(0.9995, 6 * n);
        assert!(
            lo <= total && total <= hi,
            "step {}: ΣNEES {total} outside [{lo}, {hi}]",
            k + 1
        );
    }
}

#[test]
fn step_log_is_coherent() {
    let s = scene();
    let rep = run_simulation(
        &s,
        &spec(
            PolicySpec::InformationGreedy,
            StoppingRule::MaxViews { views: 4 },
            1,
        ),
        &mut |_| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let log = &rep.trials[0];
    assert_eq!(log.steps.len(), 4);
    assert_eq!(log.stop_reason, StopReason::ViewBudget { views_taken: 4 });
    assert_relative_eq!(log.initial_entropy_nats, s.prior.entropy_nats());
    let mut before = log.initial_entropy_nats;
    for (i, step) in log.steps.iter().enumerate() {
        assert_eq!(step.step, i + 1);
        assert_relative_eq!(step.entropy_before_nats, before, epsilon = 1e-12);
        assert!(step.entropy_after_nats < step.entropy_before_nats);
        // The predicted gain is linearised at the old mean; the realised drop uses the
        // new one. They agree to a few per cent.
        let realised = step.entropy_before_nats - step.entropy_after_nats;
        assert_relative_eq!(realised, step.predicted_gain_nats, max_relative = 0.05);
        assert_eq!(
            step.outcome,
            Some(nbv_active::estimate::UpdateOutcome::Converged)
        );
        assert!(step.measurements > 0);
        before = step.entropy_after_nats;
    }
    // Views are not repeated.
    let mut ids: Vec<_> = log.steps.iter().map(|s| s.view_id.clone()).collect();
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), 4);
    assert_relative_eq!(log.total_cost, 4.0);
}

#[test]
fn fixed_sequence_is_followed_and_ends_with_no_views_left() {
    let s = scene();
    let ids: Vec<String> = vec!["ring-2".into(), "missing".into(), "far-high-5".into()];
    let scorer = s.scorer().unwrap_or_else(|e| panic!("{e}"));
    let active = ActiveLoop {
        max_steps: 10,
        ..ActiveLoop::new(&scorer)
    };
    let truth = trial_truth(&s.prior, &TruthSpec::SampleFromPrior, 1, 0);
    let mut sensor = SimulatedSensor::new(&s.camera, &s.points, truth, s.sigma_px, 7);
    let mut policy = FixedSequence::new(ids);
    let log = active
        .run(
            &s.prior,
            &mut policy,
            &StoppingRule::MaxViews { views: 10 },
            &mut sensor,
        )
        .unwrap_or_else(|e| panic!("{e}"));
    let taken: Vec<_> = log.steps.iter().map(|s| s.view_id.as_str()).collect();
    assert_eq!(taken, ["ring-2", "far-high-5"]);
    assert_eq!(log.stop_reason, StopReason::NoViewsLeft);
}

#[test]
fn cost_budget_is_respected() {
    let mut s = scene();
    for (i, c) in s.candidates.iter_mut().enumerate() {
        c.fixed_cost = 1.0 + (i % 3) as f64;
    }
    let stop = StoppingRule::AnyOf {
        rules: vec![
            StoppingRule::MaxCost { cost: 5.0 },
            StoppingRule::MaxViews { views: 20 },
        ],
    };
    let rep = run_simulation(
        &s,
        &spec(PolicySpec::GainMinusCost { lambda: 0.5 }, stop, 5),
        &mut |_| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    for t in &rep.trials {
        assert!(t.total_cost <= 5.0 + 1e-12, "spent {}", t.total_cost);
    }
}

#[test]
fn a_belief_that_is_already_good_enough_takes_no_view() {
    let s = scene();
    let scorer = s.scorer().unwrap_or_else(|e| panic!("{e}"));
    let active = ActiveLoop {
        max_steps: 10,
        ..ActiveLoop::new(&scorer)
    };
    let tight = pose_belief::PoseGaussian::try_new(*s.prior.mean(), s.prior.covariance() * 1e-6)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut sensor = SimulatedSensor::new(&s.camera, &s.points, *s.prior.mean(), s.sigma_px, 1);
    let log = active
        .run(
            &tight,
            &mut InformationGreedy,
            &precise_enough(),
            &mut sensor,
        )
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(log.steps.is_empty());
    assert!(matches!(
        log.stop_reason,
        StopReason::DirectionStdReached { .. }
    ));
}

// --- Motion cost from where the camera is -------------------------------------------------

/// Radius of the hand-built ring of views around the object, metres.
const RING_M: f64 = 0.5;
/// Weighted motion cost of the hand-built case: 1 per metre, 0.5 per radian.
const COST_PER_M: f64 = 1.0;
const COST_PER_RAD: f64 = 0.5;

/// A camera on a circle of radius `RING_M` in the world xz-plane at azimuth `theta_rad`
/// about the world y axis, looking at the origin: $T_{wc} = R_y(\theta) \cdot
/// \mathrm{Trans}(0, 0, -r)$. Two such views are `2 r sin(|Δθ|/2)` apart and turned by
/// `|Δθ|` (for |Δθ| ≤ π).
fn ring_view(theta_rad: f64) -> pose_belief::Se3 {
    use pose_belief::{Se3, So3};
    Se3::from_rotation(So3::exp(&nalgebra::Vector3::new(0.0, theta_rad, 0.0))).compose(
        &Se3::from_translation(nalgebra::Vector3::new(0.0, 0.0, -RING_M)),
    )
}

/// The hand-computed cost of moving between ring azimuths (degrees).
fn ring_cost(from_deg: f64, to_deg: f64) -> f64 {
    let mut d = (to_deg - from_deg).abs() % 360.0;
    if d > 180.0 {
        d = 360.0 - d;
    }
    let d = d.to_radians();
    COST_PER_M * 2.0 * RING_M * (0.5 * d).sin() + COST_PER_RAD * d
}

/// A policy that delegates to another and records the scores it was shown.
struct Recording<P> {
    inner: P,
    seen: Vec<Vec<nbv_active::policy::ViewScore>>,
}

impl<P: nbv_active::policy::SelectionPolicy> nbv_active::policy::SelectionPolicy for Recording<P> {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn choose(
        &mut self,
        scorer: &ViewScorer,
        scores: &[nbv_active::policy::ViewScore],
    ) -> Option<usize> {
        self.seen.push(scores.to_vec());
        self.inner.choose(scorer, scores)
    }
}

/// Object: the 8 corners of a 10 cm cube at the origin; camera start at azimuth 0°;
/// candidates "a" at 60°, "b" at −90°, "c" at 150° (fixed cost 0).
struct Ring {
    camera: camera::Camera,
    points: camera::ObjectPoints,
    candidates: Vec<Candidate>,
    prior: pose_belief::PoseGaussian,
}

fn ring_case() -> Ring {
    let camera = camera::Camera::pinhole(
        camera::PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)
            .unwrap_or_else(|e| panic!("{e}")),
        0.05,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut corners = Vec::new();
    for x in [-0.05, 0.05] {
        for y in [-0.05, 0.05] {
            for z in [-0.05, 0.05] {
                corners.push(nalgebra::Point3::new(x, y, z));
            }
        }
    }
    let points = camera::ObjectPoints::try_new(&corners, None).unwrap_or_else(|e| panic!("{e}"));
    let candidates = [("a", 60.0), ("b", -90.0), ("c", 150.0)]
        .iter()
        .map(|&(id, deg): &(&str, f64)| Candidate::new(id, ring_view(deg.to_radians())))
        .collect();
    let prior = pose_belief::PoseGaussian::try_new(
        pose_belief::Se3::identity(),
        nalgebra::Matrix6::from_diagonal(&Vector6::new(1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3)),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    Ring {
        camera,
        points,
        candidates,
        prior,
    }
}

#[test]
fn ring_costs_are_the_hand_computed_travel() {
    // The geometry the hand numbers rest on: chord 2 r sin(Δ/2) and turn Δ.
    let motion = nbv::cost::WeightedMotionCost::new(COST_PER_M, COST_PER_RAD)
        .unwrap_or_else(|e| panic!("{e}"));
    for (from, to) in [(0.0, 60.0), (60.0, -90.0), (60.0, 150.0), (150.0, -90.0)] {
        let c = motion.cost(
            &ring_view(f64::to_radians(to)),
            Some(&ring_view(f64::to_radians(from))),
        );
        assert_relative_eq!(c, ring_cost(from, to), max_relative = 1e-12);
    }
    // From 0°: a 0.5 m + π/6, b 0.7071 m + π/4, c 0.9659 m + 5π/12.
    assert_relative_eq!(
        ring_cost(0.0, 60.0),
        0.5 + 0.5 * std::f64::consts::FRAC_PI_3,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        ring_cost(0.0, -90.0),
        0.5f64.sqrt() + 0.25 * std::f64::consts::PI,
        max_relative = 1e-12
    );
}

#[test]
fn gain_minus_cost_follows_the_camera_not_its_start() {
    // Costs from the start (0°): a 1.0236, b 1.4925, c 2.2749. After moving to a (60°):
    // b is 150° away (2.2749), c 90° away (1.4925). With λ = 50 nats per unit cost the cost
    // gaps (≥ 0.78, i.e. ≥ 39 nats) outweigh any gain difference here (checked below), so:
    // charged from the camera, the order is a, c, b; charged from the start it would be
    // a, b, c.
    let r = ring_case();
    let lambda = 50.0;
    let motion = nbv::cost::WeightedMotionCost::new(COST_PER_M, COST_PER_RAD)
        .unwrap_or_else(|e| panic!("{e}"));
    let start = ring_view(0.0);
    let scorer = scorer(&r.camera, &r.points, &r.candidates, 0.5, motion);
    let active = ActiveLoop {
        t_world_camera_start: Some(start),
        ..ActiveLoop::new(&scorer)
    };
    let mut sensor = SimulatedSensor::new(&r.camera, &r.points, *r.prior.mean(), 0.5, 4);
    let mut policy = Recording {
        inner: nbv_active::policy::GainMinusCost { lambda },
        seen: Vec::new(),
    };
    let log = active
        .run(
            &r.prior,
            &mut policy,
            &StoppingRule::MaxViews { views: 3 },
            &mut sensor,
        )
        .unwrap_or_else(|e| panic!("{e}"));
    let taken: Vec<_> = log.steps.iter().map(|s| s.view_id.as_str()).collect();
    assert_eq!(taken, ["a", "c", "b"]);
    // What the policy was shown: costs from the camera's pose at each step.
    let deg = |id: &str| match id {
        "a" => 60.0,
        "b" => -90.0,
        _ => 150.0,
    };
    let mut at = 0.0;
    for (step, scores) in policy.seen.iter().enumerate() {
        for sc in scores {
            let id = r.candidates[sc.candidate].id.as_str();
            assert_relative_eq!(sc.cost, ring_cost(at, deg(id)), max_relative = 1e-12);
        }
        // The choice is argmax(gain − λ·hand cost) ...
        let best = scores
            .iter()
            .max_by(|x, y| {
                let f = |s: &nbv_active::policy::ViewScore| {
                    s.gain_nats - lambda * ring_cost(at, deg(&r.candidates[s.candidate].id))
                };
                f(x).total_cmp(&f(y))
            })
            .map(|s| r.candidates[s.candidate].id.clone());
        assert_eq!(best.as_deref(), Some(taken[step]));
        // The gains differ by less than the cost gap they compete with (so cost decides).
        let gains: Vec<f64> = scores.iter().map(|s| s.gain_nats).collect();
        let spread = gains.iter().copied().fold(f64::MIN, f64::max)
            - gains.iter().copied().fold(f64::MAX, f64::min);
        assert!(spread < lambda * 0.5, "gain spread {spread}");
        // ... and at step 2, charging from the start instead would have picked b.
        if step == 1 {
            let from_start = scores
                .iter()
                .max_by(|x, y| {
                    let f = |s: &nbv_active::policy::ViewScore| {
                        s.gain_nats - lambda * ring_cost(0.0, deg(&r.candidates[s.candidate].id))
                    };
                    f(x).total_cmp(&f(y))
                })
                .map(|s| r.candidates[s.candidate].id.clone());
            assert_eq!(from_start.as_deref(), Some("b"));
        }
        at = deg(taken[step]);
    }
    // The step log charges the travel actually made: 0° → 60° → 150° → −90°.
    let expected = [
        ring_cost(0.0, 60.0),
        ring_cost(60.0, 150.0),
        ring_cost(150.0, -90.0),
    ];
    for (s, e) in log.steps.iter().zip(expected) {
        assert_relative_eq!(s.cost, e, max_relative = 1e-12);
    }
    assert_relative_eq!(
        log.steps[0].cost,
        1.023_598_775_598_298_8,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        log.steps[1].cost,
        1.492_504_944_583_995_7,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        log.steps[2].cost,
        1.913_222_954_981_036_2,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        log.total_cost,
        expected.iter().sum::<f64>(),
        max_relative = 1e-12
    );
}

#[test]
fn the_cost_budget_is_charged_from_the_camera() {
    // Budget 2.6 with greedy-minus-cost: a (1.0236), then c from a (1.4925, total 2.5161);
    // b from c would cost 1.9132 > 0.0839 left, so no view is affordable. Charged from the
    // start, c (2.2749) would not have fitted after a and b (1.4925) would have.
    let r = ring_case();
    let motion = nbv::cost::WeightedMotionCost::new(COST_PER_M, COST_PER_RAD)
        .unwrap_or_else(|e| panic!("{e}"));
    let scorer = scorer(&r.camera, &r.points, &r.candidates, 0.5, motion);
    let active = ActiveLoop {
        t_world_camera_start: Some(ring_view(0.0)),
        ..ActiveLoop::new(&scorer)
    };
    let mut sensor = SimulatedSensor::new(&r.camera, &r.points, *r.prior.mean(), 0.5, 5);
    let stop = StoppingRule::try_max_cost(2.6).unwrap_or_else(|e| panic!("{e}"));
    let log = active
        .run(
            &r.prior,
            &mut nbv_active::policy::GainMinusCost { lambda: 50.0 },
            &stop,
            &mut sensor,
        )
        .unwrap_or_else(|e| panic!("{e}"));
    let taken: Vec<_> = log.steps.iter().map(|s| s.view_id.as_str()).collect();
    assert_eq!(taken, ["a", "c"]);
    // b is left but does not fit: the budget stopped the loop, not a lack of views.
    assert_eq!(
        log.stop_reason,
        StopReason::CostBudget {
            total_cost: log.total_cost
        }
    );
    assert_relative_eq!(
        log.total_cost,
        ring_cost(0.0, 60.0) + ring_cost(60.0, 150.0),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        log.total_cost,
        2.516_103_720_182_294_4,
        max_relative = 1e-12
    );
}

#[test]
fn a_closure_motion_cost_and_fixed_costs_add_up() {
    // Fixed per-view costs (1, 2, 3) plus a closure charging 10 per metre of travel.
    let mut r = ring_case();
    for (i, c) in r.candidates.iter_mut().enumerate() {
        c.fixed_cost = 1.0 + i as f64;
    }
    let per_metre = |v: &pose_belief::Se3, cur: Option<&pose_belief::Se3>| {
        cur.map_or(0.0, |c| 10.0 * (v.translation() - c.translation()).norm())
    };
    let scorer = scorer(&r.camera, &r.points, &r.candidates, 0.5, per_metre);
    let active = ActiveLoop {
        t_world_camera_start: Some(ring_view(0.0)),
        ..ActiveLoop::new(&scorer)
    };
    let mut policy = FixedSequence::new(vec!["b".into(), "a".into()]);
    let mut sensor = SimulatedSensor::new(&r.camera, &r.points, *r.prior.mean(), 0.5, 6);
    let log = active
        .run(
            &r.prior,
            &mut policy,
            &StoppingRule::MaxViews { views: 2 },
            &mut sensor,
        )
        .unwrap_or_else(|e| panic!("{e}"));
    // b: 2 + 10·(2·0.5·sin 45°); then a from b (150° apart): 1 + 10·(2·0.5·sin 75°).
    let chord = |deg: f64| 2.0 * RING_M * (0.5 * f64::to_radians(deg)).sin();
    assert_relative_eq!(
        log.steps[0].cost,
        2.0 + 10.0 * chord(90.0),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        log.steps[1].cost,
        1.0 + 10.0 * chord(150.0),
        max_relative = 1e-12
    );
    // Without a start pose the first move is free of motion cost.
    assert_relative_eq!(
        active
            .scorer
            .cost(1, None)
            .unwrap_or_else(|e| panic!("{e}")),
        2.0
    );
}

#[test]
fn a_view_budget_and_a_cost_budget_stop_on_whichever_binds_and_say_so() {
    // The standard scene's views cost 1 each (fixed). With views:3 + cost:2.5 the third
    // view would bring the total to 3 > 2.5: the loop stops after two views, and the reason
    // is the cost budget (29 views are left, so "no views left" would be wrong).
    let s = scene();
    let stop = StoppingRule::AnyOf {
        rules: vec![
            StoppingRule::MaxViews { views: 3 },
            StoppingRule::try_max_cost(2.5).unwrap_or_else(|e| panic!("{e}")),
        ],
    };
    let rep = run_simulation(
        &s,
        &spec(PolicySpec::InformationGreedy, stop, 1),
        &mut |_| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let trial = &rep.trials[0];
    assert_eq!(trial.steps.len(), 2);
    assert_eq!(
        trial.stop_reason,
        StopReason::CostBudget { total_cost: 2.0 }
    );
    // With room for three, the view budget binds first.
    let stop = StoppingRule::AnyOf {
        rules: vec![
            StoppingRule::MaxViews { views: 3 },
            StoppingRule::try_max_cost(3.5).unwrap_or_else(|e| panic!("{e}")),
        ],
    };
    let rep = run_simulation(
        &s,
        &spec(PolicySpec::InformationGreedy, stop, 1),
        &mut |_| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        rep.trials[0].stop_reason,
        StopReason::ViewBudget { views_taken: 3 }
    );
}

#[test]
fn a_total_cost_that_overflows_is_an_error() {
    let mut s = scene();
    for c in &mut s.candidates {
        c.fixed_cost = 1e308;
    }
    let err = run_simulation(
        &s,
        &spec(
            PolicySpec::InformationGreedy,
            StoppingRule::MaxViews { views: 3 },
            1,
        ),
        &mut |_| {},
    )
    .unwrap_err();
    assert!(
        matches!(err, nbv_active::ActiveError::CostOverflow { step: 2, cost, .. } if cost == 1e308),
        "{err}"
    );
}

#[test]
fn a_score_that_overflows_is_an_error_not_a_pick() {
    // λ = 1e308 is finite and non-negative, so the spec is valid, but λ·cost overflows
    // for every view that costs more than 1.8: all scores are −inf and compare equal.
    let mut s = scene();
    for c in &mut s.candidates {
        c.fixed_cost = 2.0;
    }
    let stop = StoppingRule::MaxViews { views: 3 };
    let policy = PolicySpec::GainMinusCost { lambda: 1e308 };
    let err = run_simulation(&s, &spec(policy, stop.clone(), 1), &mut |_| {}).unwrap_err();
    assert!(
        matches!(
            &err,
            nbv_active::ActiveError::ScoreOverflow { step: 1, score, cost, .. }
                if *score == f64::NEG_INFINITY && *cost >= 2.0
        ),
        "{err}"
    );
    assert!(err.to_string().contains("use a smaller lambda"), "{err}");
    // With free views the same λ is harmless: λ·0 = 0, and the loop runs.
    for c in &mut s.candidates {
        c.fixed_cost = 0.0;
    }
    s.motion_cost = None;
    let policy = PolicySpec::GainMinusCost { lambda: 1e308 };
    let rep =
        run_simulation(&s, &spec(policy, stop, 1), &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rep.trials[0].steps.len(), 3);
}

#[test]
fn policies_naming_unknown_views_or_a_negative_lambda_are_refused() {
    let s = scene();
    let stop = StoppingRule::MaxViews { views: 2 };
    let fixed = PolicySpec::FixedSequence {
        ids: vec!["ring-1".into(), "nope".into()],
    };
    let err = run_simulation(&s, &spec(fixed, stop.clone(), 1), &mut |_| {}).unwrap_err();
    assert_eq!(
        err.to_string(),
        "unknown view id \"nope\" (the candidates are ring-0, ring-1, ring-2, ring-3, ring-4, ...)"
    );
    let negative = PolicySpec::GainMinusCost { lambda: -1.0 };
    let err = run_simulation(&s, &spec(negative, stop, 1), &mut |_| {}).unwrap_err();
    assert_eq!(
        err.to_string(),
        "lambda must be finite and non-negative, got -1"
    );
}
