//! The loop with competing hypotheses and with symmetric objects (issue #13): one
//! hypothesis is the single-Gaussian loop bit for bit; weights follow the truth; the
//! stopping rules and the reported spread live in the symmetry quotient.

use nalgebra::{Matrix6, Point3, Vector3, Vector6};
use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
use nbv::symmetry::{ContinuousSymmetry, ObjectSymmetries};
use nbv_active::active_loop::ActiveLoop;
use nbv_active::policy::{InformationGreedy, PolicySpec};
use nbv_active::sensor::SimulatedSensor;
use nbv_active::simulate::{LoopScene, SimulationSpec, TruthSpec, run_simulation};
use nbv_active::stopping::{DirectionGroup, DirectionStdRule, StopReason, StoppingRule};
use pose_belief::{PoseGaussian, Se3, So3};

fn quarter_turn() -> Se3 {
    Se3::from_rotation(So3::exp(&Vector3::new(
        0.0,
        0.0,
        std::f64::consts::FRAC_PI_2,
    )))
}

fn two(prior: &PoseGaussian, weight: f64) -> PoseHypotheses {
    PoseHypotheses::try_new(vec![
        PoseHypothesis {
            weight,
            belief: *prior,
        },
        PoseHypothesis {
            weight: 1.0 - weight,
            belief: PoseGaussian::try_new(
                prior.mean().compose(&quarter_turn()),
                *prior.covariance(),
            )
            .unwrap(),
        },
    ])
    .unwrap()
}

#[test]
fn one_hypothesis_is_the_single_gaussian_loop_bit_for_bit() {
    let s = LoopScene::standard().unwrap();
    let scorer = s.scorer().unwrap();
    let active = ActiveLoop::new(&scorer);
    let stop = StoppingRule::MaxViews { views: 3 };
    let truth = s.prior.mean().compose(&Se3::exp(&Vector6::new(
        0.01, -0.005, 0.0, 0.02, 0.0, -0.03,
    )));
    let sensor = || SimulatedSensor::new(&s.camera, &s.points, truth, s.sigma_px, 17);
    let plain = active
        .run(&s.prior, &mut InformationGreedy, &stop, &mut sensor())
        .unwrap();
    let one = active
        .run_hypotheses(
            &PoseHypotheses::single(s.prior),
            &mut InformationGreedy,
            &stop,
            &mut sensor(),
        )
        .unwrap();
    assert_eq!(plain.steps.len(), 3);
    for (a, b) in plain.steps.iter().zip(&one.steps) {
        let weights = b.hypotheses.as_ref().unwrap();
        assert_eq!((weights.len(), weights[0].weight), (1, 1.0));
        let mut b = b.clone();
        b.hypotheses = None;
        assert_eq!(*a, b);
    }
    assert_eq!(plain.final_belief, one.final_belief);
    assert_eq!(
        plain.initial_entropy_nats.to_bits(),
        one.initial_entropy_nats.to_bits()
    );
    assert!(plain.prior_hypotheses.is_none() && plain.steps[0].hypotheses.is_none());
}

#[test]
fn the_weights_follow_the_truth_in_a_simulation() {
    let mut s = LoopScene::standard().unwrap();
    s.hypotheses = Some(two(&s.prior, 0.7));
    let spec = SimulationSpec {
        policy: PolicySpec::InformationGreedy,
        stop: StoppingRule::MaxViews { views: 2 },
        truth: TruthSpec::SampleFromPrior,
        seed: 5,
        trials: 12,
        huber_px: None,
        allow_repeats: false,
        max_steps: 10,
    };
    let report = run_simulation(&s, &spec, &mut |_| {}).unwrap();
    let mut rivals = 0;
    for trial in &report.trials {
        let label = trial.true_hypothesis.unwrap();
        rivals += usize::from(label == 1);
        let prior = trial.prior_hypotheses.as_ref().unwrap();
        assert_eq!(prior.len(), 2);
        // A quarter turn of the box is told apart by the first view: the rival is pruned,
        // and what is left is the truth's hypothesis, its Gaussian near the truth.
        let first = trial.steps[0].hypotheses.as_ref().unwrap();
        assert_eq!(first.len(), 1, "{first:?}");
        assert_eq!(first[0].label, label);
        let mi = trial.steps[0].hypothesis_mi.unwrap();
        let h_w = -(0.7f64 * 0.7f64.ln() + 0.3 * 0.3f64.ln());
        assert!((mi.lower - h_w).abs() < 1e-3, "{mi:?}");
        let error = trial.steps[1].error_after.unwrap();
        assert!(
            error.translation_m < 0.005 && error.rotation_rad < 0.02,
            "{error:?}"
        );
        // The joint entropy falls by at least the hypothesis's share, H(w).
        assert!(trial.steps[0].entropy_after_nats < trial.initial_entropy_nats - h_w);
    }
    assert!((1..12).contains(&rivals), "both hypotheses drawn: {rivals}");
}

/// A rival hypothesis 10 cm away keeps a 1 mm direction-std rule from stopping until its
/// weight is small, however tight each hypothesis is: the rule reads the mixture's second
/// moment about the heaviest mean.
#[test]
fn a_rival_keeps_the_std_rule_from_stopping() {
    let tight = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-8).unwrap();
    let far = PoseGaussian::try_new(
        Se3::from_translation(Vector3::new(0.1, 0.0, 0.0)),
        Matrix6::identity() * 1e-8,
    )
    .unwrap();
    let rule = StoppingRule::DirectionStd(
        DirectionStdRule::try_new(vec![
            DirectionGroup::try_new("x", vec![Vector6::x()], 0.001).unwrap(),
        ])
        .unwrap(),
    );
    let p = nbv_active::stopping::LoopProgress::default();
    let set = |w: f64| {
        PoseHypotheses::try_new(vec![
            PoseHypothesis {
                weight: w,
                belief: tight,
            },
            PoseHypothesis {
                weight: 1.0 - w,
                belief: far,
            },
        ])
        .unwrap()
    };
    // Along x the second moment is about (1 − w)(10 cm)²: 1 mm needs the rival below 1e-4.
    assert!(
        rule.check_hypotheses(&set(0.99), None, &p, None)
            .unwrap()
            .is_none()
    );
    assert!(
        rule.check_hypotheses(&set(1.0 - 5e-5), None, &p, None)
            .unwrap()
            .is_some()
    );
    // With one hypothesis it is the single-Gaussian check.
    let one = PoseHypotheses::single(tight);
    assert_eq!(
        rule.check_hypotheses(&one, None, &p, None).unwrap(),
        rule.check(tight.covariance(), &p).unwrap()
    );
}

/// A can whose angle nobody knows: the loop reports the quotient's spread and entropy, and
/// a rotation-std rule stops on the tilts alone.
#[test]
fn a_symmetric_object_stops_and_reports_in_the_quotient() {
    let mut s = LoopScene::standard().unwrap();
    let mut points = Vec::new();
    let mut normals = Vec::new();
    for ring in 0..3 {
        let z = 0.06 * (f64::from(ring) - 1.0);
        for k in 0..12 {
            let a = std::f64::consts::TAU * f64::from(k) / 12.0;
            points.push(Point3::new(0.04 * a.cos(), 0.04 * a.sin(), z));
            normals.push(Vector3::new(a.cos(), a.sin(), 0.0));
        }
    }
    s.points = camera::ObjectPoints::try_new(&points, Some(&normals)).unwrap();
    let mut cov = Matrix6::identity() * 1e-4;
    cov[(5, 5)] = 1.0; // a radian of spin
    s.prior = PoseGaussian::try_new(Se3::identity(), cov).unwrap();
    s.symmetries = ObjectSymmetries::try_new(
        vec![ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros()).unwrap()],
        vec![],
    )
    .unwrap();
    let scorer = s.scorer().unwrap();
    let active = ActiveLoop::new(&scorer);
    let rotation = DirectionGroup::try_new(
        "rotation",
        vec![
            Vector6::new(0.0, 0.0, 0.0, 1.0, 0.0, 0.0),
            Vector6::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0),
            Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        ],
        0.005,
    )
    .unwrap();
    let stop = StoppingRule::AnyOf {
        rules: vec![
            StoppingRule::DirectionStd(DirectionStdRule::try_new(vec![rotation]).unwrap()),
            StoppingRule::MaxViews { views: 10 },
        ],
    };
    let mut sensor = SimulatedSensor::new(&s.camera, &s.points, Se3::identity(), s.sigma_px, 3);
    let log = active
        .run(&s.prior, &mut InformationGreedy, &stop, &mut sensor)
        .unwrap();
    // The spin's prior σ of 1 rad never matters: the tilts reach 5 mrad.
    assert!(
        matches!(log.stop_reason, StopReason::DirectionStdReached { .. }),
        "{:?}",
        log.stop_reason
    );
    let q = scorer.symmetry_quotient().unwrap();
    let last = log.steps.last().unwrap();
    assert_eq!(last.posterior_std[5], 0.0);
    let quotient_std = q.std(&q.covariance(log.final_belief.covariance()));
    assert_eq!(&last.posterior_std[..5], &quotient_std[..]);
    assert!(last.posterior_std[3].max(last.posterior_std[4]) <= 0.005);
    // Entropies over the 5 quotient coordinates: the prior's is ½ ln((2πe)⁵ · 1e-20).
    let expected =
        0.5 * (5.0 * (2.0 * std::f64::consts::PI * std::f64::consts::E).ln() + (1e-20f64).ln());
    approx::assert_relative_eq!(log.initial_entropy_nats, expected, max_relative = 1e-12);
    // And the first view's predicted gain is what the quotient entropy lost, to first order.
    let first = &log.steps[0];
    let lost = first.entropy_before_nats - first.entropy_after_nats;
    assert!(
        (lost - first.predicted_gain_nats).abs() < 0.15 * first.predicted_gain_nats,
        "lost {lost}, predicted {}",
        first.predicted_gain_nats
    );
}
