//! Tactile boundary search on [0, 1]: the noiseless median rule halves the
//! support and removes exactly log 2 nats per probe; with noise the greedy
//! (most informative) probe and the median probe can differ.

// Test helpers unwrap on fixed, valid inputs: a failure is a failing test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use approx::assert_relative_eq;
use discrete_belief::labs::{TactileLab, TactileNoise};
use discrete_belief::{DiscreteBelief, Observation, ObservationModel, TactileStepModel};

const LN_2: f64 = std::f64::consts::LN_2;

#[test]
fn noiseless_median_probe_halves_the_support_and_removes_log_2() {
    let m = 10;
    let cells = 1 << m;
    let lab = TactileLab::try_new(cells, TactileNoise::Noiseless).unwrap();
    // A spread of true boundary cells, including both ends.
    for &true_cell in &[0, 1, 321, 511, 512, 777, cells - 2, cells - 1] {
        let s_true = lab.states()[true_cell];
        let mut b = DiscreteBelief::uniform(cells).unwrap();
        assert_relative_eq!(b.entropy_nats(), m as f64 * LN_2, epsilon = 1e-12);
        for k in 0..m {
            let median = lab.median(&b).unwrap();
            let greedy = lab.greedy(&b).unwrap();
            // Without noise the most informative probe is the median probe.
            assert_eq!(greedy.index, median.index, "cell {true_cell}, probe {k}");
            assert_relative_eq!(median.gain_nats, LN_2, epsilon = 1e-12);
            let probe = lab.probes()[median.index];
            let z = TactileStepModel
                .sample_outcome(&s_true, &probe, 0.5)
                .unwrap();
            let h_before = b.entropy_nats();
            b = lab
                .planner()
                .update(
                    &b,
                    Observation {
                        action_index: median.index,
                        outcome: z,
                    },
                )
                .unwrap()
                .0;
            // Entropy falls by exactly log 2; the support halves, so its
            // length is 2^-(k+1) of the interval.
            assert_relative_eq!(h_before - b.entropy_nats(), LN_2, epsilon = 1e-12);
            assert_eq!(b.support_size(), cells >> (k + 1));
            let support_len_m = b.support_size() as f64 / cells as f64;
            assert_relative_eq!(support_len_m, 0.5f64.powi(k + 1));
        }
        assert_eq!(b.map_index(), true_cell);
        assert_eq!(b.entropy_nats(), 0.0);
    }
}

#[test]
fn noisy_probing_on_a_uniform_belief_still_probes_the_middle() {
    let lab = TactileLab::try_new(64, TactileNoise::Logistic { alpha: 20.0 }).unwrap();
    let b = DiscreteBelief::uniform(64).unwrap();
    let median = lab.median(&b).unwrap();
    let greedy = lab.greedy(&b).unwrap();
    assert_relative_eq!(lab.probes()[median.index], 0.5);
    assert_eq!(greedy.index, median.index);
    // Noise costs information: strictly less than the noiseless log 2.
    assert!(greedy.gain_nats < LN_2 - 0.05, "gain {}", greedy.gain_nats);
}

/// A skewed belief: 60 % of the mass in a narrow mode around 0.3, the rest
/// spread evenly over [0.5, 1].
fn skewed_belief(lab: &TactileLab) -> DiscreteBelief {
    let w: Vec<f64> = lab
        .states()
        .iter()
        .map(|&s| {
            if (s - 0.3).abs() < 0.01 {
                0.6
            } else if s > 0.5 {
                0.4 / 32.0
            } else {
                0.0
            }
        })
        .collect();
    DiscreteBelief::try_from_weights(w).unwrap()
}

#[test]
fn with_noise_greedy_probing_moves_off_the_median_into_the_gap() {
    let lab = TactileLab::try_new(64, TactileNoise::Logistic { alpha: 20.0 }).unwrap();
    let b = skewed_belief(&lab);
    let median = lab.median(&b).unwrap();
    let greedy = lab.greedy(&b).unwrap();
    let s_median = lab.probes()[median.index];
    let s_greedy = lab.probes()[greedy.index];
    // The median sits right next to the narrow mode, where the noisy finger
    // cannot tell the mode's states apart; the greedy probe steps into the
    // empty gap between the mode and the spread mass.
    assert!((s_median - 0.3).abs() < 0.02, "median probe at {s_median}");
    assert!(
        s_greedy > 0.35 && s_greedy <= 0.5,
        "greedy probe at {s_greedy}"
    );
    assert!(
        greedy.gain_nats > median.gain_nats + 0.05,
        "greedy {} vs median {}",
        greedy.gain_nats,
        median.gain_nats
    );
}

#[test]
fn noiseless_median_and_greedy_agree_on_the_skewed_belief_too() {
    // The same skewed belief with a noiseless finger: both pick the edge
    // whose split is closest to 1/2.
    let lab = TactileLab::try_new(64, TactileNoise::Noiseless).unwrap();
    let b = skewed_belief(&lab);
    let median = lab.median(&b).unwrap();
    let greedy = lab.greedy(&b).unwrap();
    assert_relative_eq!(greedy.gain_nats, median.gain_nats, epsilon = 1e-15);
}

#[test]
fn sharp_probe_update_survives_products_that_underflow() {
    // Four cells, probe at s = 0.75, alpha = 1656 1/m: contact has likelihood
    // 0 (underflowed) at s* = 0.125 and e^-207 ≈ 1.3e-90 at s* = 0.625. With
    // belief 1e-250 on the latter, the only product that is not exactly zero
    // is 1.3e-340, below the smallest float: the posterior is certain.
    let lab = TactileLab::try_new(4, TactileNoise::Logistic { alpha: 1656.0 }).unwrap();
    let b = DiscreteBelief::try_from_weights(vec![1.0, 0.0, 1e-250, 0.0]).unwrap();
    let contact = Observation {
        action_index: 2,
        outcome: 1,
    };
    let (post, _) = lab.planner().update(&b, contact).unwrap();
    assert_eq!(post.probabilities(), &[0.0, 0.0, 1.0, 0.0]);
}
