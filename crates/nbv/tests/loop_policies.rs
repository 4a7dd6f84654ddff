//! The active loop: stop reasons, budgets, policies, step logs, and that information-greedy
//! views beat random ones and the fixed ring on the same seeded truths.

use approx::assert_relative_eq;
use nalgebra::Vector6;
use nbv::active::{ActiveLoop, FixedSequence, InformationGreedy, PolicySpec, SimulatedSensor};
use nbv::estimate::UpdateSettings;
use nbv::simulate::{LoopScene, SimulationSpec, TruthSpec, run_simulation, trial_truth};
use nbv::stopping::stats::chi_square_quantile;
use nbv::stopping::{DirectionGroup, DirectionStdRule, LoopProgress, StopReason, StoppingRule};

fn scene() -> LoopScene {
    LoopScene::standard().unwrap_or_else(|e| panic!("{e}"))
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

fn mean_error_after(report: &nbv::simulate::SimulationReport, k: usize) -> f64 {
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
    let h = |rep: &nbv::simulate::SimulationReport| {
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
        assert!(step.converged && step.measurements > 0);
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
    let active = ActiveLoop {
        camera: &s.camera,
        points: &s.points,
        candidates: &s.candidates,
        update: UpdateSettings::new(s.sigma_px),
        allow_repeats: false,
        max_steps: 10,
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
        c.cost = 1.0 + (i % 3) as f64;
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
    let active = ActiveLoop {
        camera: &s.camera,
        points: &s.points,
        candidates: &s.candidates,
        update: UpdateSettings::new(s.sigma_px),
        allow_repeats: false,
        max_steps: 10,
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
    let _ = LoopProgress::default();
}
