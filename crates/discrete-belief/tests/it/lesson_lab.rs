//! The lesson's Python lab (section 7), replayed on a fixed observation
//! sequence, reproduced by the library.
//!
//! Provenance of the reference numbers:
//!
//! 1. `reference_run` below is an independent, deliberately naive
//!    transcription of the lesson's Python lab into Rust with plain loops:
//!    `theta_grid = linspace(-pi, pi, 360, endpoint=False)` (same arithmetic
//!    as NumPy: `i * step + start`), `measurement_likelihood` with
//!    `1 - p1` for `z = 0`, `normalize`, `entropy` with the `b > 0` mask,
//!    `expected_entropy_after_action` forming both posteriors, `choose_action`
//!    as `H_prior - H_post`, and `update_belief`. It shares no code with the
//!    library (no tables, no mutual-information form). The one deliberate
//!    change is the tie rule in `choose_action` (see `pick`): the lesson's
//!    strict `ig > best_ig` picks among mathematically tied views by
//!    rounding noise, the library documents "lowest index within a relative
//!    tolerance of the best", and the reference applies that rule so that
//!    the actions can be compared exactly.
//! 2. `PYTHON_IG` / `PYTHON_H` / `PYTHON_ACTIONS` were printed (with
//!    `repr`) by the lesson's Python lab run by hand with CPython 3, with the
//!    `math` module and list comprehensions in place of NumPy (the machine has
//!    no NumPy), the random draws replaced by the replayed sequence, and
//!    `choose_action` using the same documented tie rule. This is a second,
//!    cross-language check of the same transcription.
//!
//! Why a tie rule at all: the lab's views are exactly symmetric (rotating
//! the grid by a view spacing, reflecting about a view, and swapping a view
//! with its antipode while flipping `z`), so many views tie mathematically
//! and the lesson's strict `ig > best_ig` picks among them by rounding
//! noise. With a *replayed* `z` sequence that choice changes the later
//! numbers (an antipodal view turns a replayed `z = 1` into the evidence of
//! `z = 0`); `strict_argmax_depends_on_rounding_ties` demonstrates it.

// Test helpers unwrap on fixed, valid inputs: a failure is a failing test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use approx::assert_relative_eq;
use discrete_belief::labs::ViewLab;
use discrete_belief::{DiscreteBelief, Observation};

const REPLAY: [usize; 6] = [1, 0, 1, 1, 0, 1];
const TOL: f64 = 1e-12;

const PYTHON_ACTIONS: [usize; 6] = [0, 3, 1, 2, 3, 2];
const PYTHON_IG: [f64; 6] = [
    0.3958813780538364,
    0.3958813780538586,
    0.26658245998050045,
    0.2212794277767305,
    0.1858142783965091,
    0.1320320910773516,
];
const PYTHON_H: [f64; 6] = [
    5.490222653396301,
    5.0943412753424395,
    4.8372576996813645,
    4.682958954872536,
    4.403949226165973,
    4.265350684641752,
];

struct RefStep {
    action_index: usize,
    info_gain: f64,
    entropy_after: f64,
    belief_after: Vec<f64>,
}

fn linspace_no_endpoint(start: f64, stop: f64, num: usize) -> Vec<f64> {
    let step = (stop - start) / num as f64;
    (0..num).map(|i| i as f64 * step + start).collect()
}

fn logistic(u: f64) -> f64 {
    1.0 / (1.0 + (-u).exp())
}

fn measurement_likelihood(z: usize, theta: f64, a: f64, kappa: f64) -> f64 {
    let p1 = logistic(kappa * (theta - a).cos());
    if z == 1 { p1 } else { 1.0 - p1 }
}

fn normalize(b: &[f64]) -> Vec<f64> {
    let s: f64 = b.iter().sum();
    if s == 0.0 {
        return vec![1.0 / b.len() as f64; b.len()];
    }
    b.iter().map(|x| x / s).collect()
}

fn entropy(b: &[f64]) -> f64 {
    let mut h = 0.0;
    for &x in b {
        if x > 0.0 {
            h -= x * x.ln();
        }
    }
    h
}

fn expected_entropy_after_action(grid: &[f64], b: &[f64], a: f64, kappa: f64) -> f64 {
    let mut h = 0.0;
    for z in 0..2 {
        let mut unnorm = Vec::with_capacity(grid.len());
        for (i, &th) in grid.iter().enumerate() {
            unnorm.push(measurement_likelihood(z, th, a, kappa) * b[i]);
        }
        let pz: f64 = unnorm.iter().sum();
        if pz > 0.0 {
            h += pz * entropy(&normalize(&unnorm));
        }
    }
    h
}

/// The library's documented tie rule, written out: lowest index whose value
/// is within max(1e-9 · |best|, 1e-12) of the best.
fn pick(igs: &[f64]) -> usize {
    let mut best = f64::NEG_INFINITY;
    for &g in igs {
        if g > best {
            best = g;
        }
    }
    let tol = (1e-9 * best.abs()).max(1e-12);
    for (j, &g) in igs.iter().enumerate() {
        if g >= best - tol {
            return j;
        }
    }
    unreachable!("the maximum is attained")
}

/// The lesson's own rule: first strict maximum.
fn pick_strict(igs: &[f64]) -> usize {
    let mut best_j = 0;
    let mut best = f64::NEG_INFINITY;
    for (j, &g) in igs.iter().enumerate() {
        if g > best {
            best = g;
            best_j = j;
        }
    }
    best_j
}

fn reference_run(zs: &[usize], strict: bool) -> Vec<RefStep> {
    let kappa = 4.0;
    let grid = linspace_no_endpoint(-std::f64::consts::PI, std::f64::consts::PI, 360);
    let views = linspace_no_endpoint(-std::f64::consts::PI, std::f64::consts::PI, 12);
    let mut b = vec![1.0 / 360.0; 360];
    let mut out = Vec::new();
    for &z in zs {
        let h_prior = entropy(&b);
        let igs: Vec<f64> = views
            .iter()
            .map(|&a| h_prior - expected_entropy_after_action(&grid, &b, a, kappa))
            .collect();
        let j = if strict {
            pick_strict(&igs)
        } else {
            pick(&igs)
        };
        let a = views[j];
        let mut unnorm = Vec::with_capacity(360);
        for (i, &th) in grid.iter().enumerate() {
            unnorm.push(measurement_likelihood(z, th, a, kappa) * b[i]);
        }
        b = normalize(&unnorm);
        out.push(RefStep {
            action_index: j,
            info_gain: igs[j],
            entropy_after: entropy(&b),
            belief_after: b.clone(),
        });
    }
    out
}

struct LibStep {
    action_index: usize,
    info_gain: f64,
    entropy_after: f64,
    belief_after: DiscreteBelief,
}

fn library_run(zs: &[usize]) -> Vec<LibStep> {
    let lab = ViewLab::lesson().unwrap();
    let planner = lab.planner();
    let mut belief = DiscreteBelief::uniform(360).unwrap();
    let mut out = Vec::new();
    for &z in zs {
        let chosen = planner.select(&belief).unwrap();
        let step = planner
            .step(
                &belief,
                Some(Observation {
                    action_index: chosen.index,
                    outcome: z,
                }),
            )
            .unwrap();
        out.push(LibStep {
            action_index: chosen.index,
            info_gain: chosen.gain_nats,
            entropy_after: step.entropy_nats,
            belief_after: step.belief.clone(),
        });
        belief = step.belief;
    }
    out
}

#[test]
fn replayed_lab_matches_plain_loop_transcription() {
    let reference = reference_run(&REPLAY, false);
    let library = library_run(&REPLAY);
    for (t, (r, l)) in reference.iter().zip(&library).enumerate() {
        assert_eq!(l.action_index, r.action_index, "step {t}: action");
        assert_relative_eq!(l.info_gain, r.info_gain, epsilon = TOL);
        assert_relative_eq!(l.entropy_after, r.entropy_after, epsilon = TOL);
        for (x, (&pl, &pr)) in l
            .belief_after
            .probabilities()
            .iter()
            .zip(&r.belief_after)
            .enumerate()
        {
            assert!(
                (pl - pr).abs() <= TOL,
                "step {t}, cell {x}: library {pl} vs reference {pr}"
            );
        }
    }
    // The tie rule is exercised: step 0 has all 12 views tied, so the
    // lowest index (view -π) must be taken.
    assert_eq!(library[0].action_index, 0);
}

#[test]
fn replayed_lab_matches_the_hand_run_python_numbers() {
    let library = library_run(&REPLAY);
    for (t, l) in library.iter().enumerate() {
        assert_eq!(l.action_index, PYTHON_ACTIONS[t], "step {t}: action");
        assert_relative_eq!(l.info_gain, PYTHON_IG[t], epsilon = TOL);
        assert_relative_eq!(l.entropy_after, PYTHON_H[t], epsilon = TOL);
    }
}

#[test]
fn strict_argmax_depends_on_rounding_ties() {
    let strict = reference_run(&REPLAY, true);
    let ours = reference_run(&REPLAY, false);
    let first_diff = strict
        .iter()
        .zip(&ours)
        .position(|(s, o)| s.action_index != o.action_index)
        .expect("the strict rule departs from the lowest-index rule on this replay");
    // Where the two rules first part, the views they take are tied: the
    // strict rule was steered by rounding noise only.
    assert_relative_eq!(
        strict[first_diff].info_gain,
        ours[first_diff].info_gain,
        epsilon = TOL
    );
    // ...and with the z sequence fixed, the trajectories then differ.
    let last = REPLAY.len() - 1;
    assert!((strict[last].entropy_after - ours[last].entropy_after).abs() > 1e-3);
}

#[test]
fn entropy_reduction_form_agrees_along_the_replay() {
    // Both forms of the information gain, at every belief along the replay
    // and for every view.
    let lab = ViewLab::lesson().unwrap();
    let mut belief = DiscreteBelief::uniform(360).unwrap();
    for &z in &REPLAY {
        for c in lab.planner().candidates() {
            let mi = discrete_belief::mutual_information_nats(&belief, c.table()).unwrap();
            let er = discrete_belief::entropy_reduction_nats(&belief, c.table()).unwrap();
            assert_relative_eq!(mi, er, epsilon = TOL);
        }
        let chosen = lab.planner().select(&belief).unwrap();
        belief = lab
            .planner()
            .update(
                &belief,
                Observation {
                    action_index: chosen.index,
                    outcome: z,
                },
            )
            .unwrap()
            .0;
    }
}
