//! Stopping rules: the lesson's probability-of-success rule in a closed
//! sensing loop, budgets, and combinations.

// Test helpers unwrap on fixed, valid inputs: a failure is a failing test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::f64::consts::PI;

use approx::assert_relative_eq;
use discrete_belief::labs::{LESSON_THETA_TRUE_RAD, ViewLab};
use discrete_belief::{
    CostBudget, DiscreteBelief, DiscreteBeliefError, EntropyBelow, FirstOf, Observation,
    ObservationModel, Progress, StepBudget, StopDecision, StopReason, StoppingRule,
    SuccessProbability,
};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// Grasp tolerance: a grasp planned for angle g works if the true angle is
/// within this of g.
const GRASP_TOL_RAD: f64 = 15.0 * PI / 180.0;

fn wrap(a: f64) -> f64 {
    (a + PI).rem_euclid(2.0 * PI) - PI
}

/// One grasp plan per grid angle.
fn grasp_plans(theta: &[f64]) -> Vec<Vec<bool>> {
    theta
        .iter()
        .map(|&g| {
            theta
                .iter()
                .map(|&t| wrap(t - g).abs() <= GRASP_TOL_RAD)
                .collect()
        })
        .collect()
}

#[test]
fn success_probability_rule_stops_the_view_lab_at_the_first_confident_step() {
    let lab = ViewLab::lesson().unwrap();
    let rho = 0.9;
    let confident = SuccessProbability::try_new(grasp_plans(lab.theta()), rho).unwrap();
    let budget = 300;
    let rule = FirstOf::new(vec![
        Box::new(confident.clone()),
        Box::new(StepBudget::new(budget)),
    ]);
    let mut rng = StdRng::seed_from_u64(1);
    let mut b = DiscreteBelief::uniform(lab.theta().len()).unwrap();
    let mut progress = Progress::default();
    let mut history = Vec::new();
    let reason = loop {
        if let StopDecision::Stop(reason) = rule.check(&b, &progress).unwrap() {
            break reason;
        }
        history.push(confident.try_best_plan(&b).unwrap().1);
        let next = lab.planner().select(&b).unwrap();
        let view = lab.views()[next.index];
        let p1 = lab.model().likelihood(1, &LESSON_THETA_TRUE_RAD, &view);
        let z = usize::from(rng.random::<f64>() < p1);
        b = lab
            .planner()
            .update(
                &b,
                Observation {
                    action_index: next.index,
                    outcome: z,
                },
            )
            .unwrap()
            .0;
        progress.steps += 1;
        progress.cost_spent += next.cost;
    };
    let StopReason::Confident {
        plan,
        success_probability,
    } = reason
    else {
        panic!(
            "stopped for {reason:?} after {} steps, not confidence",
            progress.steps
        );
    };
    assert!(success_probability >= rho);
    assert!(progress.steps < budget);
    // It did not stop late: every earlier belief was below the threshold.
    assert!(history.iter().all(|&p| p < rho));
    // The committed grasp is near the true angle.
    let g = lab.theta()[plan];
    assert!(
        wrap(g - LESSON_THETA_TRUE_RAD).abs() <= 2.0 * GRASP_TOL_RAD,
        "grasp at {g}"
    );
    assert_relative_eq!(
        success_probability,
        b.try_mass_where(&grasp_plans(lab.theta())[plan]).unwrap(),
        epsilon = 1e-15
    );
}

#[test]
fn budget_rules_stop_at_their_limits() {
    let b = DiscreteBelief::uniform(4).unwrap();
    let at = |steps, cost_spent| Progress { steps, cost_spent };
    let steps = StepBudget::new(3);
    assert_eq!(
        steps.check(&b, &at(2, 0.0)).unwrap(),
        StopDecision::Continue
    );
    assert_eq!(
        steps.check(&b, &at(3, 0.0)).unwrap(),
        StopDecision::Stop(StopReason::StepBudget)
    );
    let cost = CostBudget::try_new(5.0).unwrap();
    assert_eq!(
        cost.check(&b, &at(100, 4.9)).unwrap(),
        StopDecision::Continue
    );
    assert_eq!(
        cost.check(&b, &at(0, 5.0)).unwrap(),
        StopDecision::Stop(StopReason::CostBudget)
    );
    let ent = EntropyBelow::try_new(1.0).unwrap();
    assert_eq!(ent.check(&b, &at(0, 0.0)).unwrap(), StopDecision::Continue); // log 4 > 1
    let sharp = DiscreteBelief::try_from_weights(vec![1.0, 1.0, 0.0, 0.0]).unwrap();
    assert_eq!(
        ent.check(&sharp, &at(0, 0.0)).unwrap(),
        StopDecision::Stop(StopReason::EntropyBelow)
    ); // log 2 < 1
    // Order matters in FirstOf: the first rule that fires is reported.
    let both = FirstOf::new(vec![Box::new(cost), Box::new(steps)]);
    assert_eq!(
        both.check(&b, &at(3, 5.0)).unwrap(),
        StopDecision::Stop(StopReason::CostBudget)
    );
}

#[test]
fn success_rule_rejects_masks_that_do_not_fit() {
    let rule = SuccessProbability::try_new(vec![vec![true, false, true]], 0.5).unwrap();
    let b = DiscreteBelief::uniform(4).unwrap();
    assert!(matches!(
        rule.check(&b, &Progress::default()),
        Err(DiscreteBeliefError::StateCountMismatch {
            expected: 4,
            found: 3,
            ..
        })
    ));
    assert!(matches!(
        SuccessProbability::try_new(vec![vec![true], vec![true, false]], 0.5),
        Err(DiscreteBeliefError::StateCountMismatch { .. })
    ));
    assert!(SuccessProbability::try_new(vec![vec![true]], 0.0).is_err());
    assert!(SuccessProbability::try_new(vec![vec![true]], f64::NAN).is_err());
}

#[test]
fn success_probability_is_the_mass_of_the_success_set() {
    let b = DiscreteBelief::try_from_weights(vec![0.1, 0.2, 0.3, 0.4]).unwrap();
    let rule = SuccessProbability::try_new(
        vec![
            vec![true, true, false, false],
            vec![false, false, true, true],
        ],
        0.69,
    )
    .unwrap();
    let (plan, p) = rule.try_best_plan(&b).unwrap();
    assert_eq!(plan, 1);
    assert_relative_eq!(p, 0.7, epsilon = 1e-15);
    assert_eq!(
        rule.check(&b, &Progress::default()).unwrap(),
        StopDecision::Stop(StopReason::Confident {
            plan: 1,
            success_probability: p
        })
    );
}
