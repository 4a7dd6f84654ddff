//! Laws of the discrete core: Bayes' update, entropy, the two forms of the
//! mutual information, the binary closed form, factorised sensors, errors.

// Test helpers unwrap on fixed, valid inputs: a failure is a failing test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use approx::assert_relative_eq;
use discrete_belief::{
    Candidate, DiscreteBelief, DiscreteBeliefError, LikelihoodTable, MyopicPlanner, Observation,
    binary_entropy_nats, binary_expected_posterior_entropy_nats, entropy_reduction_nats,
    expected_posterior_entropy_nats, mutual_information_nats, predictive_distribution,
    select_myopic, split_joint_outcome,
};
use proptest::prelude::*;

/// A random likelihood table: `k` outcomes, `n` states, columns normalised,
/// with some exact zeros (so that `p(z | a) = 0` outcomes and `0 log 0`
/// entries occur).
fn table_strategy(max_k: usize, max_n: usize) -> impl Strategy<Value = LikelihoodTable> {
    table_strategy_n(max_k, 1, max_n)
}

fn table_strategy_n(
    max_k: usize,
    min_n: usize,
    max_n: usize,
) -> impl Strategy<Value = LikelihoodTable> {
    (1..=max_k, min_n..=max_n).prop_flat_map(|(k, n)| {
        prop::collection::vec(prop_oneof![3 => 0.01f64..1.0, 1 => Just(0.0)], k * n).prop_map(
            move |raw| {
                let mut probs = raw;
                for x in 0..n {
                    let s: f64 = (0..k).map(|z| probs[z * n + x]).sum();
                    if s == 0.0 {
                        probs[x] = 1.0; // outcome 0 certain
                    } else {
                        for z in 0..k {
                            probs[z * n + x] /= s;
                        }
                    }
                }
                LikelihoodTable::try_new(k, n, probs).unwrap()
            },
        )
    })
}

fn belief_for(n: usize, raw: &[f64]) -> DiscreteBelief {
    let mut w: Vec<f64> = (0..n).map(|i| raw[i % raw.len()]).collect();
    if w.iter().all(|&x| x == 0.0) {
        w[0] = 1.0;
    }
    DiscreteBelief::try_from_weights(w).unwrap()
}

fn weights() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(prop_oneof![3 => 0.0f64..1.0, 1 => Just(0.0)], 1..50)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn two_forms_of_mutual_information_agree(table in table_strategy(5, 40), raw in weights()) {
        let b = belief_for(table.num_states(), &raw);
        let mi = mutual_information_nats(&b, &table).unwrap();
        let er = entropy_reduction_nats(&b, &table).unwrap();
        prop_assert!((mi - er).abs() <= 1e-12, "joint form {mi} vs entropy form {er}");
    }

    #[test]
    fn mutual_information_is_bounded(table in table_strategy(5, 40), raw in weights()) {
        let b = belief_for(table.num_states(), &raw);
        let mi = mutual_information_nats(&b, &table).unwrap();
        // Non-negative by construction, not just up to rounding.
        prop_assert!(mi >= 0.0);
        // At most what there is to learn, and what the outcome can carry.
        prop_assert!(mi <= b.entropy_nats() + 1e-12);
        prop_assert!(mi <= (table.num_outcomes() as f64).ln() + 1e-12);
    }

    #[test]
    fn expected_posterior_entropy_is_a_mixture_of_posteriors(
        table in table_strategy(4, 20), raw in weights()
    ) {
        let b = belief_for(table.num_states(), &raw);
        let pz = predictive_distribution(&b, &table).unwrap();
        let mut direct = 0.0;
        for (z, &p) in pz.iter().enumerate() {
            if p > 0.0 {
                direct += p * b.try_posterior(&table, z).unwrap().entropy_nats();
            } else {
                // Skipped outcome: impossible under the belief.
                let impossible = matches!(
                    b.try_posterior(&table, z),
                    Err(DiscreteBeliefError::ZeroEvidence { outcome }) if outcome == z
                );
                prop_assert!(impossible);
            }
        }
        let e = expected_posterior_entropy_nats(&b, &table).unwrap();
        prop_assert!((e - direct).abs() <= 1e-12);
        prop_assert!((pz.iter().sum::<f64>() - 1.0).abs() <= 1e-12);
    }

    #[test]
    fn binary_closed_form_matches_generic_code(
        b1 in 0.0f64..=1.0, a1 in 0.0f64..=1.0, a2 in 0.0f64..=1.0
    ) {
        let closed = binary_expected_posterior_entropy_nats(b1, a1, a2).unwrap();
        let table = LikelihoodTable::try_new(2, 2, vec![1.0 - a1, 1.0 - a2, a1, a2]).unwrap();
        let b = DiscreteBelief::try_from_weights(vec![b1, 1.0 - b1]).unwrap();
        let generic = expected_posterior_entropy_nats(&b, &table).unwrap();
        prop_assert!((closed - generic).abs() <= 1e-13, "closed {closed} vs generic {generic}");
    }

    #[test]
    fn bayes_updates_commute(table in table_strategy(3, 30), raw in weights(),
                             z1 in 0usize..3, z2 in 0usize..3) {
        let b = belief_for(table.num_states(), &raw);
        let z1 = z1 % table.num_outcomes();
        let z2 = z2 % table.num_outcomes();
        let ab = b.try_posterior(&table, z1).and_then(|p| p.try_posterior(&table, z2));
        let ba = b.try_posterior(&table, z2).and_then(|p| p.try_posterior(&table, z1));
        match (ab, ba) {
            (Ok(ab), Ok(ba)) => {
                for (x, y) in ab.probabilities().iter().zip(ba.probabilities()) {
                    prop_assert!((x - y).abs() <= 1e-12);
                }
            }
            (Err(_), Err(_)) => {}
            (l, r) => prop_assert!(false, "one order failed, the other not: {l:?} vs {r:?}"),
        }
    }

    #[test]
    fn factorised_sensors_update_like_two_sequential_updates(
        ta in table_strategy(3, 25), tb_raw in table_strategy(3, 25), raw in weights(),
        za in 0usize..3, zb in 0usize..3,
    ) {
        // Rebuild the second table on the first one's state count.
        let n = ta.num_states();
        let kb = tb_raw.num_outcomes();
        let tb = LikelihoodTable::try_from_fn(kb, n, |x, out| {
            for (z, o) in out.iter_mut().enumerate() {
                *o = tb_raw.likelihood(z, x % tb_raw.num_states()).unwrap();
            }
        }).unwrap();
        let joint = ta.try_product(&tb).unwrap();
        let b = belief_for(n, &raw);
        let za = za % ta.num_outcomes();
        let zb = zb % kb;
        let z = za * kb + zb;
        prop_assert_eq!(split_joint_outcome(z, kb).unwrap(), (za, zb));
        let once = b.try_posterior(&joint, z);
        let twice = b.try_posterior(&ta, za).and_then(|p| p.try_posterior(&tb, zb));
        if let (Ok(once), Ok(twice)) = (&once, &twice) {
            for (x, y) in once.probabilities().iter().zip(twice.probabilities()) {
                prop_assert!((x - y).abs() <= 1e-12);
            }
        } else {
            prop_assert!(once.is_err() && twice.is_err());
        }
        // Submodularity of conditionally independent sensors:
        // max(I_a, I_b) <= I_ab <= I_a + I_b.
        let ia = mutual_information_nats(&b, &ta).unwrap();
        let ib = mutual_information_nats(&b, &tb).unwrap();
        let iab = mutual_information_nats(&b, &joint).unwrap();
        prop_assert!(iab >= ia.max(ib) - 1e-12);
        prop_assert!(iab <= ia + ib + 1e-12);
    }

    #[test]
    fn selection_depends_on_order_only_through_ties(
        tables in prop::collection::vec(table_strategy_n(3, 12, 12), 1..6), raw in weights()
    ) {
        let cands: Vec<Candidate<usize>> = tables
            .into_iter()
            .enumerate()
            .map(|(i, t)| Candidate::try_new(i, t, 0.0).unwrap())
            .collect();
        let b = belief_for(12, &raw);
        let best = select_myopic(&b, &cands, 0.0).unwrap();
        let mut rev = cands.clone();
        rev.reverse();
        let best_rev = select_myopic(&b, &rev, 0.0).unwrap();
        let tol = (discrete_belief::TIE_RELATIVE_TOL * best.gain_nats)
            .max(discrete_belief::TIE_ABSOLUTE_TOL_NATS);
        // The same gain either way; a different label only on a tie.
        prop_assert!((best.gain_nats - best_rev.gain_nats).abs() <= tol);
        // The winner is no worse than any candidate.
        for c in &cands {
            prop_assert!(best.gain_nats >= mutual_information_nats(&b, c.table()).unwrap() - tol);
        }
    }
}

#[test]
fn entropy_of_beliefs_with_zeros_is_exact() {
    for k in 1..=64usize {
        let mut w = vec![0.0; 100];
        for x in 0..k {
            w[x * 100 / k] = 1.0;
        }
        let b = DiscreteBelief::try_from_weights(w).unwrap();
        assert_eq!(b.support_size(), k);
        assert_relative_eq!(b.entropy_nats(), (k as f64).ln(), epsilon = 1e-14);
    }
    let point = DiscreteBelief::try_from_weights(vec![0.0, 0.0, 5.0]).unwrap();
    assert_eq!(point.entropy_nats(), 0.0);
}

#[test]
fn useless_action_has_zero_gain_not_a_negative_one() {
    // p(z | x) independent of x: I = 0 exactly in exact arithmetic; the
    // computed value must not be negative.
    let n = 1000;
    let t = LikelihoodTable::try_from_fn(3, n, |_, out| {
        out[0] = 0.2;
        out[1] = 0.3;
        out[2] = 0.5;
    })
    .unwrap();
    let b =
        DiscreteBelief::try_from_weights((0..n).map(|i| 1.0 + (i % 7) as f64).collect()).unwrap();
    let mi = mutual_information_nats(&b, &t).unwrap();
    assert!((0.0..=1e-15).contains(&mi), "mi = {mi}");
    let er = entropy_reduction_nats(&b, &t).unwrap();
    assert!(er.abs() <= 1e-12);
}

#[test]
fn perfect_sensor_gains_the_whole_entropy() {
    let n = 5;
    let t = LikelihoodTable::try_from_fn(n, n, |x, out| out[x] = 1.0).unwrap();
    let b = DiscreteBelief::try_from_weights(vec![1.0, 2.0, 3.0, 0.0, 4.0]).unwrap();
    assert_relative_eq!(
        mutual_information_nats(&b, &t).unwrap(),
        b.entropy_nats(),
        epsilon = 1e-15
    );
    assert_eq!(expected_posterior_entropy_nats(&b, &t).unwrap(), 0.0);
}

#[test]
fn binary_closed_form_matches_a_hand_computed_value() {
    // b1 = 0.5, alpha = (0.9, 0.2): p(z=1) = 0.55, b1|z=1 = 0.45/0.55 = 9/11,
    // b1|z=0 = 0.05/0.45 = 1/9. E[H] = 0.55 h(9/11) + 0.45 h(1/9).
    let h = |p: f64| -p * p.ln() - (1.0 - p) * (1.0 - p).ln();
    let expected = 0.55 * h(9.0 / 11.0) + 0.45 * h(1.0 / 9.0);
    assert_relative_eq!(
        binary_expected_posterior_entropy_nats(0.5, 0.9, 0.2).unwrap(),
        expected,
        epsilon = 1e-15
    );
    assert_relative_eq!(binary_entropy_nats(0.25).unwrap(), h(0.25), epsilon = 1e-15);
    assert!(binary_expected_posterior_entropy_nats(1.5, 0.5, 0.5).is_err());
    assert!(binary_expected_posterior_entropy_nats(0.5, f64::NAN, 0.5).is_err());
}

#[test]
fn zero_evidence_is_an_error_and_leaves_the_belief_unchanged() {
    // Noiseless sensor, belief entirely on state 0, observe the outcome only
    // state 1 can produce.
    let t = LikelihoodTable::try_new(2, 2, vec![1.0, 0.0, 0.0, 1.0]).unwrap();
    let mut b = DiscreteBelief::try_from_weights(vec![1.0, 0.0]).unwrap();
    let before = b.clone();
    assert_eq!(
        b.try_update(&t, 1),
        Err(DiscreteBeliefError::ZeroEvidence { outcome: 1 })
    );
    assert_eq!(b, before);
    // Through the planner too.
    let p = MyopicPlanner::try_new(vec![Candidate::try_new((), t, 0.0).unwrap()], 0.0).unwrap();
    let err = p
        .step(
            &b,
            Some(Observation {
                action_index: 0,
                outcome: 1,
            }),
        )
        .unwrap_err();
    assert_eq!(err, DiscreteBeliefError::ZeroEvidence { outcome: 1 });
}

#[test]
fn errors_name_what_is_wrong() {
    use DiscreteBeliefError as E;
    assert_eq!(DiscreteBelief::uniform(0), Err(E::EmptyStateSet));
    assert_eq!(
        DiscreteBelief::try_from_weights(vec![]),
        Err(E::EmptyStateSet)
    );
    assert!(matches!(
        DiscreteBelief::try_from_weights(vec![0.1, -0.2]),
        Err(E::InvalidProbability { index: 1, .. })
    ));
    assert!(matches!(
        DiscreteBelief::try_from_weights(vec![f64::NAN]),
        Err(E::InvalidProbability { index: 0, .. })
    ));
    assert!(matches!(
        DiscreteBelief::try_from_weights(vec![f64::INFINITY]),
        Err(E::InvalidProbability { index: 0, .. })
    ));
    assert_eq!(
        DiscreteBelief::try_from_weights(vec![0.0, 0.0]),
        Err(E::ZeroMass)
    );
    assert!(matches!(
        LikelihoodTable::try_new(2, 3, vec![0.5; 5]),
        Err(E::TableShape {
            outcomes: 2,
            states: 3,
            found: 5
        })
    ));
    assert!(matches!(
        LikelihoodTable::try_new(2, 2, vec![0.5, 0.5, 0.5, 0.6]),
        Err(E::LikelihoodNotNormalised { state: 1, .. })
    ));
    assert!(matches!(
        LikelihoodTable::try_new(2, 1, vec![f64::NAN, 1.0]),
        Err(E::InvalidLikelihood {
            outcome: 0,
            state: 0,
            ..
        })
    ));
    assert!(matches!(
        LikelihoodTable::try_new(2, 1, vec![-0.5, 1.5]),
        Err(E::InvalidLikelihood {
            outcome: 0,
            state: 0,
            ..
        })
    ));
    assert_eq!(LikelihoodTable::try_new(0, 1, vec![]), Err(E::NoOutcomes));
    assert_eq!(
        LikelihoodTable::try_new(1, 0, vec![]),
        Err(E::EmptyStateSet)
    );
    let t = LikelihoodTable::try_new(2, 2, vec![0.5; 4]).unwrap();
    let b3 = DiscreteBelief::uniform(3).unwrap();
    assert!(matches!(
        mutual_information_nats(&b3, &t),
        Err(E::StateCountMismatch {
            expected: 3,
            found: 2,
            ..
        })
    ));
    let mut b2 = DiscreteBelief::uniform(2).unwrap();
    assert_eq!(
        b2.try_update(&t, 2),
        Err(E::OutcomeOutOfRange {
            outcome: 2,
            num_outcomes: 2
        })
    );
    let none: Vec<Candidate<()>> = Vec::new();
    assert_eq!(select_myopic(&b2, &none, 0.0), Err(E::EmptyCandidates));
    let one = vec![Candidate::try_new((), t.clone(), 0.0).unwrap()];
    assert!(matches!(
        select_myopic(&b2, &one, -1.0),
        Err(E::InvalidParameter { name: "lambda", .. })
    ));
    assert!(matches!(
        select_myopic(&b2, &one, f64::NAN),
        Err(E::InvalidParameter { name: "lambda", .. })
    ));
    assert!(matches!(
        Candidate::try_new((), t.clone(), f64::NAN),
        Err(E::InvalidParameter { name: "cost", .. })
    ));
    let p = MyopicPlanner::try_new(one, 0.0).unwrap();
    assert_eq!(
        p.update(
            &b2,
            Observation {
                action_index: 3,
                outcome: 0
            }
        ),
        Err(E::ActionOutOfRange { index: 3, len: 1 })
    );
    let mixed = vec![
        Candidate::try_new((), t, 0.0).unwrap(),
        Candidate::try_new(
            (),
            LikelihoodTable::try_new(1, 3, vec![1.0; 3]).unwrap(),
            0.0,
        )
        .unwrap(),
    ];
    assert!(matches!(
        MyopicPlanner::try_new(mixed, 0.0),
        Err(E::StateCountMismatch {
            expected: 2,
            found: 3,
            ..
        })
    ));
    // Messages say which index.
    let msg = DiscreteBelief::try_from_weights(vec![0.1, -0.2])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("state 1"), "{msg}");
}

#[test]
fn cost_trades_off_against_gain() {
    // Two sensors on 4 equally likely states: a perfect one (gain log 4) at
    // cost 10, a coarse one (gain log 2) at cost 1. lambda decides.
    let perfect = LikelihoodTable::try_from_fn(4, 4, |x, out| out[x] = 1.0).unwrap();
    let coarse = LikelihoodTable::try_from_fn(2, 4, |x, out| out[x / 2] = 1.0).unwrap();
    let cands = vec![
        Candidate::try_new("perfect", perfect, 10.0).unwrap(),
        Candidate::try_new("coarse", coarse, 1.0).unwrap(),
    ];
    let b = DiscreteBelief::uniform(4).unwrap();
    // Break-even: log 4 - 10 λ = log 2 - λ  <=>  λ = log 2 / 9.
    let lambda_even = 2f64.ln() / 9.0;
    assert_eq!(
        select_myopic(&b, &cands, 0.9 * lambda_even).unwrap().index,
        0
    );
    assert_eq!(
        select_myopic(&b, &cands, 1.1 * lambda_even).unwrap().index,
        1
    );
    let s = select_myopic(&b, &cands, 1.1 * lambda_even).unwrap();
    assert_relative_eq!(s.gain_nats, 2f64.ln(), epsilon = 1e-15);
    assert_relative_eq!(s.score, 2f64.ln() - 1.1 * lambda_even, epsilon = 1e-15);
    // At break-even exactly they tie, and the lower index wins.
    assert_eq!(select_myopic(&b, &cands, lambda_even).unwrap().index, 0);
}

/// A probability spread log-uniformly over 1e-300..1, or an ordinary one, or
/// an exact zero.
fn extreme_probability() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => (-300.0f64..0.0).prop_map(|e| 10f64.powf(e)),
        1 => 0.01f64..1.0,
        1 => Just(0.0),
    ]
}

/// Bayes' posterior of `b` under the product of likelihood rows `ls`, in
/// logs: `ln b + Σ ln l - logsumexp`, and the log evidence; `None` when
/// every product is exactly zero.
fn log_domain_posterior(b: &[f64], ls: &[&[f64]]) -> Option<(Vec<f64>, f64)> {
    let s: Vec<Option<f64>> = b
        .iter()
        .enumerate()
        .map(|(x, &b)| {
            let ok = b > 0.0 && ls.iter().all(|l| l[x] > 0.0);
            ok.then(|| b.ln() + ls.iter().map(|l| l[x].ln()).sum::<f64>())
        })
        .collect();
    let m = s
        .iter()
        .flatten()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    if m == f64::NEG_INFINITY {
        return None;
    }
    let lse = m + s.iter().flatten().map(|v| (v - m).exp()).sum::<f64>().ln();
    let post = s
        .iter()
        .map(|v| v.map_or(0.0, |v| (v - lse).exp()))
        .collect();
    Some((post, lse))
}

#[test]
fn update_with_products_below_the_smallest_float_is_exact() {
    // Issue #17: b = [1 - 1e-250, 1e-250], p(z | x) = [0, 1e-90]. The largest
    // likelihood is not tiny, but both products underflow to 0.
    let b = DiscreteBelief::try_from_weights(vec![1.0 - 1e-250, 1e-250]).unwrap();
    let t = LikelihoodTable::try_new(2, 2, vec![1.0, 1.0 - 1e-90, 0.0, 1e-90]).unwrap();
    let post = b.try_posterior(&t, 1).unwrap();
    assert_eq!(post.probabilities(), &[0.0, 1.0]);
    // Evidence exactly zero is still an error.
    let b = DiscreteBelief::try_from_weights(vec![1.0, 0.0]).unwrap();
    assert_eq!(
        b.try_posterior(&t, 1),
        Err(DiscreteBeliefError::ZeroEvidence { outcome: 1 })
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1024, ..ProptestConfig::default() })]

    #[test]
    fn update_matches_a_log_domain_reference_over_300_decades(
        pairs in prop::collection::vec((extreme_probability(), extreme_probability()), 1..30),
    ) {
        let mut w: Vec<f64> = pairs.iter().map(|p| p.0).collect();
        if w.iter().all(|&x| x == 0.0) {
            w[0] = 1.0;
        }
        let b = DiscreteBelief::try_from_weights(w).unwrap();
        let l: Vec<f64> = pairs.iter().map(|p| p.1).collect();
        let n = l.len();
        let mut probs: Vec<f64> = l.iter().map(|&l| 1.0 - l).collect();
        probs.extend_from_slice(&l);
        let t = LikelihoodTable::try_new(2, n, probs).unwrap();
        let mut post = b.clone();
        let result = post.try_update(&t, 1);
        let ln_result = b.clone().try_update_ln_evidence(&t, 1);
        match log_domain_posterior(b.probabilities(), &[&l]) {
            None => {
                prop_assert_eq!(result, Err(DiscreteBeliefError::ZeroEvidence { outcome: 1 }));
                prop_assert_eq!(ln_result, Err(DiscreteBeliefError::ZeroEvidence { outcome: 1 }));
                prop_assert_eq!(&post, &b);
            }
            Some((reference, ln_evidence)) => {
                let (Ok(evidence), Ok(ln_got)) = (&result, &ln_result) else {
                    return Err(TestCaseError::fail(format!("{result:?} / {ln_result:?}")));
                };
                let (evidence, ln_got) = (*evidence, *ln_got);
                prop_assert!(
                    (ln_got - ln_evidence).abs() <= 1e-12 * ln_evidence.abs().max(1.0),
                    "ln evidence {ln_got} vs reference {ln_evidence}"
                );
                // The evidence itself, where it is a normal float.
                if ln_evidence > -700.0 {
                    let want = ln_evidence.exp();
                    prop_assert!((evidence - want).abs() <= 1e-11 * want, "{evidence:e} vs {want:e}");
                }
                let p = post.probabilities();
                prop_assert!(p.iter().all(|v| v.is_finite() && *v >= 0.0), "{p:?}");
                prop_assert!((p.iter().sum::<f64>() - 1.0).abs() <= 1e-12, "{p:?}");
                for (x, (&got, &want)) in p.iter().zip(&reference).enumerate() {
                    if want > 1e-290 {
                        prop_assert!(
                            (got - want).abs() <= 1e-12 * want,
                            "state {x}: {got:e} vs reference {want:e}"
                        );
                    } else {
                        prop_assert!((got - want).abs() <= 1e-290, "state {x}: {got:e} vs {want:e}");
                    }
                }
            }
        }
    }
}

/// A binary table whose outcome-1 row is `l`.
fn binary_table(l: &[f64]) -> LikelihoodTable {
    let mut probs: Vec<f64> = l.iter().map(|&l| 1.0 - l).collect();
    probs.extend_from_slice(l);
    LikelihoodTable::try_new(2, l.len(), probs).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn fused_update_matches_a_log_domain_reference_over_300_decades(
        triples in prop::collection::vec(
            (extreme_probability(), extreme_probability(), extreme_probability()), 1..30),
    ) {
        let mut w: Vec<f64> = triples.iter().map(|p| p.0).collect();
        if w.iter().all(|&x| x == 0.0) {
            w[0] = 1.0;
        }
        let b = DiscreteBelief::try_from_weights(w).unwrap();
        let l1: Vec<f64> = triples.iter().map(|p| p.1).collect();
        let l2: Vec<f64> = triples.iter().map(|p| p.2).collect();
        let (t1, t2) = (binary_table(&l1), binary_table(&l2));
        // Joint outcome 3 = (1, 1): likelihood l1 l2, often below 1e-308.
        let once = b.try_posterior(&t1.try_product(&t2).unwrap(), 3);
        let twice = b.try_posterior(&t1, 1).and_then(|p| p.try_posterior(&t2, 1));
        match log_domain_posterior(b.probabilities(), &[&l1, &l2]) {
            None => {
                prop_assert_eq!(once, Err(DiscreteBeliefError::ZeroEvidence { outcome: 3 }));
                prop_assert!(twice.is_err());
            }
            Some((reference, _)) => {
                let Ok(once) = &once else {
                    return Err(TestCaseError::fail(format!("{once:?} / {twice:?}")));
                };
                // The sequential posterior is only checked for being finite when it
                // exists: its intermediate belief may hold entries below 2^-1022 with
                // few significant bits, which the second update can lift above
                // 1e-290, or that underflow to 0 so that the second update has zero
                // evidence (belief [3.7e-285, 1], camera row [4e-272, 1], touch row
                // [1, 0]: the joint evidence is 1.5e-556, the sequential one 0). The
                // joint update never forms that belief.
                if let Ok(twice) = &twice {
                    prop_assert!(twice.probabilities().iter().all(|v| v.is_finite()));
                }
                for (x, &want) in reference.iter().enumerate() {
                    let got = once.probabilities()[x];
                    prop_assert!(got.is_finite());
                    let tol = if want > 1e-290 { 1e-12 * want } else { 1e-290 };
                    prop_assert!((got - want).abs() <= tol, "state {x}: {got:e} vs {want:e}");
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1024, ..ProptestConfig::default() })]

    /// A guard, not a regression test (it passed before the #17 fixes):
    /// the information measures form no posterior that can be NaN; they skip
    /// outcomes with p(z | a) = 0, and terms lost to underflow weigh < 1e-300.
    #[test]
    fn information_measures_stay_finite_and_bounded_over_300_decades(
        triples in prop::collection::vec(
            (extreme_probability(), extreme_probability(), extreme_probability()), 1..30),
    ) {
        let mut w: Vec<f64> = triples.iter().map(|p| p.0).collect();
        if w.iter().all(|&x| x == 0.0) {
            w[0] = 1.0;
        }
        let b = DiscreteBelief::try_from_weights(w).unwrap();
        // Three outcomes: two extreme rows and the rest.
        let n = triples.len();
        let mut probs = vec![0.0; 3 * n];
        for (x, &(_, l1, l2)) in triples.iter().enumerate() {
            let (l1, l2) = (0.5 * l1, 0.5 * l2);
            probs[x] = l1;
            probs[n + x] = l2;
            probs[2 * n + x] = 1.0 - l1 - l2;
        }
        let t = LikelihoodTable::try_new(3, n, probs).unwrap();
        let h = b.entropy_nats();
        let mi = mutual_information_nats(&b, &t).unwrap();
        let er = entropy_reduction_nats(&b, &t).unwrap();
        let epe = expected_posterior_entropy_nats(&b, &t).unwrap();
        prop_assert!(h.is_finite() && mi.is_finite() && er.is_finite() && epe.is_finite());
        prop_assert!(mi >= 0.0 && epe >= 0.0);
        prop_assert!(mi <= h + 1e-12 && mi <= 3f64.ln() + 1e-12, "mi {mi}, h {h}");
        prop_assert!((mi - er).abs() <= 1e-12, "joint form {mi} vs entropy form {er}");
        let pz = predictive_distribution(&b, &t).unwrap();
        prop_assert!((pz.iter().sum::<f64>() - 1.0).abs() <= 1e-12);
    }
}
