//! Vision + touch: which joint action wins, additivity and redundancy of the
//! factorised likelihood, and the model-level product against the table-level
//! product.

// Test helpers unwrap on fixed, valid inputs: a failure is a failing test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use approx::assert_relative_eq;
use discrete_belief::labs::{VisionTouchConfig, VisionTouchLab};
use discrete_belief::{
    DiscreteBelief, FeatureVisibleModel, JointAction, LikelihoodTable, Projected,
    TactileLogisticModel, VisionTouchModel, mutual_information_nats, predictive_distribution,
};

fn lab(config: VisionTouchConfig) -> VisionTouchLab {
    VisionTouchLab::try_new(config).unwrap()
}

fn one_hot(n: usize, i: usize) -> Vec<f64> {
    let mut w = vec![0.0; n];
    w[i] = 1.0;
    w
}

/// $I(Z^v; Z^t)$ under the predictive distribution
/// $p(z^v, z^t) = \sum_x b(x) p(z^v \mid x) p(z^t \mid x)$, nats.
fn outcome_information_nats(
    b: &DiscreteBelief,
    vis: &LikelihoodTable,
    tac: &LikelihoodTable,
) -> f64 {
    let joint = predictive_distribution(b, &vis.try_product(tac).unwrap()).unwrap();
    let pv = predictive_distribution(b, vis).unwrap();
    let pt = predictive_distribution(b, tac).unwrap();
    let kt = pt.len();
    let mut i = 0.0;
    for (z, &p) in joint.iter().enumerate() {
        if p > 0.0 {
            i += p * (p / (pv[z / kt] * pt[z % kt])).ln();
        }
    }
    i
}

/// $I(X; Z^v)$, $I(X; Z^t)$ and $I(X; Z^v, Z^t)$ for two tables.
fn gains(b: &DiscreteBelief, vis: &LikelihoodTable, tac: &LikelihoodTable) -> (f64, f64, f64) {
    (
        mutual_information_nats(b, vis).unwrap(),
        mutual_information_nats(b, tac).unwrap(),
        mutual_information_nats(b, &vis.try_product(tac).unwrap()).unwrap(),
    )
}

fn chosen(lab: &VisionTouchLab, b: &DiscreteBelief) -> JointAction<f64, f64> {
    let s = lab.planner().select(b).unwrap();
    *lab.planner().candidates()[s.index].action()
}

#[test]
fn touch_wins_when_the_angle_is_known_and_the_edge_is_not() {
    let lab = lab(VisionTouchConfig::default());
    let b = lab
        .try_product_belief(&one_hot(36, 10), &vec![1.0; 32])
        .unwrap();
    let a = chosen(&lab, &b);
    assert!(matches!(a, JointAction::Touch(_)), "chose {a:?}");
    // The camera has nothing left to learn.
    let scores = lab.planner().score_all(&b).unwrap();
    let best_look = scores[..12].iter().map(|s| s.gain_nats).fold(0.0, f64::max);
    assert!(best_look <= 1e-15, "look gain {best_look}");
}

#[test]
fn vision_wins_when_the_edge_is_known_and_the_angle_is_not() {
    let lab = lab(VisionTouchConfig::default());
    let b = lab
        .try_product_belief(&vec![1.0; 36], &one_hot(32, 7))
        .unwrap();
    let a = chosen(&lab, &b);
    assert!(matches!(a, JointAction::Look(_)), "chose {a:?}");
}

#[test]
fn both_win_when_everything_is_uncertain_and_sensing_is_cheap() {
    let lab = lab(VisionTouchConfig::default());
    let b = lab
        .try_product_belief(&vec![1.0; 36], &vec![1.0; 32])
        .unwrap();
    let a = chosen(&lab, &b);
    assert!(matches!(a, JointAction::LookAndTouch(_, _)), "chose {a:?}");
}

#[test]
fn vision_wins_when_touching_is_expensive() {
    // Same uniform belief, but a touch now costs 20 s: the finger would
    // still learn more (about 0.6 nats against the camera's 0.4), yet its
    // score is negative.
    let config = VisionTouchConfig {
        touch_cost_s: 20.0,
        ..VisionTouchConfig::default()
    };
    let lab = lab(config);
    let b = lab
        .try_product_belief(&vec![1.0; 36], &vec![1.0; 32])
        .unwrap();
    let scores = lab.planner().score_all(&b).unwrap();
    let best_gain = |range: std::ops::Range<usize>| {
        scores[range]
            .iter()
            .map(|s| s.gain_nats)
            .fold(0.0, f64::max)
    };
    assert!(best_gain(12..43) > best_gain(0..12) + 0.1);
    let a = chosen(&lab, &b);
    assert!(matches!(a, JointAction::Look(_)), "chose {a:?}");
}

#[test]
fn on_a_product_belief_the_gains_of_the_two_senses_add() {
    let lab = lab(VisionTouchConfig::default());
    let tw: Vec<f64> = (0..36).map(|i| 1.0 + (i % 5) as f64).collect();
    let sw: Vec<f64> = (0..32).map(|j| 1.0 + (j % 3) as f64).collect();
    // The camera sees only θ and the finger only s*: under a product belief
    // their outcomes are independent, I(Zv; Zt) = 0, so the gains add.
    let b = lab.try_product_belief(&tw, &sw).unwrap();
    let scores = lab.planner().score_all(&b).unwrap();
    // Candidate layout: 12 looks, 31 touches, then look v with touch p at
    // 43 + v·31 + p.
    for v in [0, 5, 11] {
        for p in [0, 15, 30] {
            let joint = scores[43 + v * 31 + p].gain_nats;
            assert_relative_eq!(
                joint,
                scores[v].gain_nats + scores[12 + p].gain_nats,
                epsilon = 1e-12
            );
        }
    }
}

#[test]
fn when_angle_and_edge_are_correlated_the_senses_are_redundant() {
    // Belief on the diagonal: edge cell j goes with angle cell j (36 ≥ 32),
    // so the camera and the finger partly report the same thing.
    let lab = lab(VisionTouchConfig::default());
    let mut w = vec![0.0; 36 * 32];
    for j in 0..32 {
        w[j * 32 + j] = 1.0;
    }
    let b = DiscreteBelief::try_from_weights(w).unwrap();
    let scores = lab.planner().score_all(&b).unwrap();
    let (v, p) = (6, 15);
    let (iv, ip, ivp) = (
        scores[v].gain_nats,
        scores[12 + p].gain_nats,
        scores[43 + v * 31 + p].gain_nats,
    );
    assert!(ivp < iv + ip - 1e-3, "joint {ivp} vs {iv} + {ip}");
    assert!(ivp >= iv.max(ip));
    // The shortfall is exactly the information between the two outcomes.
    let tables = |i: usize| lab.planner().candidates()[i].table();
    let ivt = outcome_information_nats(&b, tables(v), tables(12 + p));
    assert_relative_eq!(ivp, iv + ip - ivt, epsilon = 1e-12);
}

#[test]
fn a_product_belief_does_not_make_the_gains_add() {
    // 2 × 2 states (θ, s*), row-major, uniform (a product belief). Both
    // sensors respond to θ, so their outcomes are correlated: I(Zv; Zt) > 0.
    let vis = LikelihoodTable::try_new(2, 4, vec![0.1, 0.1, 0.8, 0.8, 0.9, 0.9, 0.2, 0.2]).unwrap();
    let tac = LikelihoodTable::try_new(2, 4, vec![0.3, 0.3, 0.9, 0.9, 0.7, 0.7, 0.1, 0.1]).unwrap();
    let b = DiscreteBelief::uniform(4).unwrap();
    let (iv, it, ivt) = gains(&b, &vis, &tac);
    let i_outcomes = outcome_information_nats(&b, &vis, &tac);
    assert!(i_outcomes > 1e-2, "{i_outcomes}");
    assert!(ivt < iv + it - 1e-2, "joint {ivt} vs {iv} + {it}");
    assert_relative_eq!(ivt, iv + it - i_outcomes, epsilon = 1e-12);
}

#[test]
fn a_coupled_belief_can_still_make_the_gains_add() {
    // 3 × 2 states (θ, s*), row-major. The belief ties θ1 to s*0 and θ2 to
    // s*1, so it is not a product of its marginals; but the camera cannot
    // tell θ1 from θ2, and within {θ1, θ2} the edge is still 50/50, so the
    // outcomes are independent and the gains add exactly.
    let b = DiscreteBelief::try_from_weights(vec![1.0, 1.0, 2.0, 0.0, 0.0, 2.0]).unwrap();
    let theta_marginal = b.try_marginal(&[3, 2], 0).unwrap();
    let s_marginal = b.try_marginal(&[3, 2], 1).unwrap();
    let product_mass = theta_marginal.probabilities()[1] * s_marginal.probabilities()[1];
    assert!(b.probabilities()[3] == 0.0 && product_mass > 0.1, "coupled");
    let see = [0.9, 0.2, 0.2]; // p(zv = 1 | θ)
    let feel = [0.1, 0.8]; // p(zt = 1 | s*)
    let vis = LikelihoodTable::try_from_fn(2, 6, |x, out| {
        out[1] = see[x / 2];
        out[0] = 1.0 - out[1];
    })
    .unwrap();
    let tac = LikelihoodTable::try_from_fn(2, 6, |x, out| {
        out[1] = feel[x % 2];
        out[0] = 1.0 - out[1];
    })
    .unwrap();
    let (iv, it, ivt) = gains(&b, &vis, &tac);
    assert!(iv > 1e-2 && it > 1e-2, "{iv}, {it}");
    assert!(outcome_information_nats(&b, &vis, &tac).abs() <= 1e-15);
    assert_relative_eq!(ivt, iv + it, epsilon = 1e-12);
}

#[test]
fn model_level_and_table_level_products_agree() {
    let theta =
        discrete_belief::periodic_grid(-std::f64::consts::PI, std::f64::consts::PI, 9).unwrap();
    let s = discrete_belief::cell_centres(0.0, 1.0, 5).unwrap();
    let states = discrete_belief::product_grid_2d(&theta, &s);
    let camera = Projected::new(
        FeatureVisibleModel::try_new(4.0).unwrap(),
        |x: &[f64; 2]| x[0],
    );
    let finger = Projected::new(
        TactileLogisticModel::try_new(30.0).unwrap(),
        |x: &[f64; 2]| x[1],
    );
    let vis = LikelihoodTable::try_from_model(&camera, &states, &0.4).unwrap();
    let tac = LikelihoodTable::try_from_model(&finger, &states, &0.6).unwrap();
    let both = VisionTouchModel::new(camera, finger);
    let joint_model =
        LikelihoodTable::try_from_model(&both, &states, &JointAction::LookAndTouch(0.4, 0.6))
            .unwrap();
    let joint_table = vis.try_product(&tac).unwrap();
    assert_eq!(joint_model.num_outcomes(), 4);
    for (a, b) in joint_model.as_slice().iter().zip(joint_table.as_slice()) {
        assert_relative_eq!(a, b, epsilon = 1e-15);
    }
    let look = LikelihoodTable::try_from_model(&both, &states, &JointAction::Look(0.4)).unwrap();
    assert_eq!(look, vis);
    let b = DiscreteBelief::uniform(states.len()).unwrap();
    assert!(
        mutual_information_nats(&b, &joint_table).unwrap()
            > mutual_information_nats(&b, &vis).unwrap()
    );
}

#[test]
fn fused_update_survives_joint_likelihoods_that_underflow() {
    // Camera and finger likelihoods that are each representable, but whose
    // products (1e-350, 1e-320) are not (or only as a subnormal).
    let vis = LikelihoodTable::try_new(2, 2, vec![1.0, 1.0, 1e-200, 1e-200]).unwrap();
    let tac = LikelihoodTable::try_new(2, 2, vec![1.0, 1.0, 1e-150, 1e-120]).unwrap();
    let joint = vis.try_product(&tac).unwrap();
    let prior = DiscreteBelief::uniform(2).unwrap();
    // Joint outcome 3 = (z_vis = 1, z_tac = 1).
    let once = prior.try_posterior(&joint, 3).unwrap();
    let twice = prior
        .try_posterior(&vis, 1)
        .and_then(|b| b.try_posterior(&tac, 1))
        .unwrap();
    // epsilon = 0: relative only, so that 0 against 1e-30 fails.
    assert_relative_eq!(
        twice.probabilities()[0],
        1e-30,
        epsilon = 0.0,
        max_relative = 1e-12
    );
    for (a, b) in once.probabilities().iter().zip(twice.probabilities()) {
        assert_relative_eq!(a, b, epsilon = 0.0, max_relative = 1e-12);
    }
    // Equal factors: the posterior is the prior, not zero evidence.
    let same = LikelihoodTable::try_new(2, 2, vec![1.0, 1.0, 1e-200, 1e-200]).unwrap();
    let post = prior
        .try_posterior(&vis.try_product(&same).unwrap(), 3)
        .unwrap();
    assert_eq!(post.probabilities(), prior.probabilities());
}
