//! The discrete Bayes update with arbitrary tables and beliefs
//! (`discrete-belief`): `LikelihoodTable::try_new` / `try_product`,
//! `DiscreteBelief::try_from_weights`, `try_update`, `try_update_ln_evidence`,
//! and the information measures on the way.
//!
//! Properties: no panic or hang; a table normalised per state is accepted;
//! after an accepted update every belief entry is finite, in [0, 1], and they
//! sum to 1, the evidence is finite and the log evidence finite; an update is
//! refused as zero evidence exactly when every product p(z | x) b(x) is zero,
//! and leaves the belief unchanged; entropies, gains and the predictive
//! distribution are finite (the gains non-negative, the predictive summing to 1).
#![no_main]

use arbitrary::Arbitrary;
use discrete_belief::{
    DiscreteBelief, DiscreteBeliefError, LikelihoodTable, entropy_reduction_nats,
    expected_posterior_entropy_nats, mutual_information_nats, predictive_distribution,
};
use libfuzzer_sys::fuzz_target;
use nbv_fuzz::assert_finite;

/// At most this many states and outcomes keep an input's work small.
const MAX_STATES: usize = 16;
const MAX_OUTCOMES: usize = 4;
/// A probability vector over at most 64 entries sums to 1 within this.
const SUM_TOL: f64 = 1e-12;

/// A number as the fuzzer builds it: mostly the extremes that break products.
#[derive(Debug, Arbitrary, Clone, Copy)]
enum Entry {
    Zero,
    One,
    /// (1 + m / 2³²) · 2^(−e mod 1100): normals, subnormals and zero.
    Tiny(u16, u32),
    /// Any bit pattern (NaN, infinities, negatives).
    Raw(f64),
    /// u / u32::MAX in [0, 1].
    Unit(u32),
}

impl Entry {
    fn value(self) -> f64 {
        match self {
            Entry::Zero => 0.0,
            Entry::One => 1.0,
            Entry::Tiny(e, m) => {
                let mantissa = 1.0 + f64::from(m) / 4_294_967_296.0;
                let e = i32::from(e % 1100);
                // Two steps so that 2^(−e) never underflows before the product.
                mantissa * 2f64.powi(-e / 2) * 2f64.powi(-(e - e / 2))
            }
            Entry::Raw(x) => x,
            Entry::Unit(u) => f64::from(u) / f64::from(u32::MAX),
        }
    }
}

#[derive(Debug, Arbitrary)]
struct Input {
    num_states: u8,
    num_outcomes: u8,
    /// Use the entries as given (any shape and value) instead of normalising them per state.
    raw_table: bool,
    table: Vec<Entry>,
    weights: Vec<Entry>,
    outcomes: Vec<u8>,
    /// A second table (outcome count and entries) for `try_product`.
    second: Option<(u8, Vec<Entry>)>,
}

/// A table from entries: as given, or with each state's column normalised.
fn table(
    num_outcomes: usize,
    num_states: usize,
    entries: &[Entry],
    raw: bool,
) -> Option<LikelihoodTable> {
    let len = num_outcomes * num_states;
    let at = |i: usize| {
        entries
            .get(i)
            .or(entries.first())
            .map_or(0.5, |e| e.value())
    };
    if raw {
        let probs: Vec<f64> = (0..entries.len().min(len + 1)).map(at).collect();
        return match LikelihoodTable::try_new(num_outcomes, num_states, probs) {
            Ok(t) => Some(t),
            Err(e) => {
                assert!(!e.to_string().is_empty());
                None
            }
        };
    }
    let mut probs = vec![0.0; len];
    for x in 0..num_states {
        let w: Vec<f64> = (0..num_outcomes)
            .map(|z| at(z * num_states + x).abs())
            .map(|v| if v.is_finite() { v } else { 0.0 })
            .collect();
        let max = w.iter().copied().fold(0.0, f64::max);
        if max == 0.0 {
            probs[x] = 1.0;
            continue;
        }
        let scaled: Vec<f64> = w.iter().map(|v| v / max).collect();
        let sum: f64 = scaled.iter().sum();
        for (z, v) in scaled.iter().enumerate() {
            probs[z * num_states + x] = v / sum;
        }
    }
    match LikelihoodTable::try_new(num_outcomes, num_states, probs.clone()) {
        Ok(t) => Some(t),
        Err(e) => panic!("a table normalised per state is rejected: {e}\n{probs:?}"),
    }
}

fn check_belief(what: &str, b: &DiscreteBelief) {
    let p = b.probabilities();
    assert_finite(what, p);
    assert!(
        p.iter().all(|&v| (0.0..=1.0).contains(&v)),
        "{what} outside [0, 1]: {p:?}"
    );
    let sum: f64 = p.iter().sum();
    assert!((sum - 1.0).abs() <= SUM_TOL, "{what} sums to {sum}: {p:?}");
    let h = b.entropy_nats();
    assert!(h.is_finite() && h >= 0.0, "{what} entropy {h}");
}

fn check_measures(b: &DiscreteBelief, t: &LikelihoodTable) {
    let pred = predictive_distribution(b, t).unwrap_or_else(|e| panic!("predictive: {e}"));
    assert_finite("predictive", &pred);
    let sum: f64 = pred.iter().sum();
    assert!((sum - 1.0).abs() <= 1e-9, "predictive sums to {sum}");
    let epe = expected_posterior_entropy_nats(b, t).unwrap_or_else(|e| panic!("E[H]: {e}"));
    assert!(
        epe.is_finite() && epe >= 0.0,
        "expected posterior entropy {epe}"
    );
    let mi = mutual_information_nats(b, t).unwrap_or_else(|e| panic!("MI: {e}"));
    assert!(mi.is_finite() && mi >= 0.0, "mutual information {mi}");
    let dh = entropy_reduction_nats(b, t).unwrap_or_else(|e| panic!("ΔH: {e}"));
    assert!(dh.is_finite(), "entropy reduction {dh}");
}

fuzz_target!(|input: Input| {
    let n = usize::from(input.num_states) % MAX_STATES + 1;
    let k = usize::from(input.num_outcomes) % MAX_OUTCOMES + 1;
    let Some(mut t) = table(k, n, &input.table, input.raw_table) else {
        return;
    };
    if let Some((k2, entries)) = &input.second {
        let k2 = usize::from(*k2) % MAX_OUTCOMES + 1;
        if let Some(t2) = table(k2, n, entries, false) {
            t = t
                .try_product(&t2)
                .unwrap_or_else(|e| panic!("product of valid tables: {e}"));
            assert_eq!(t.num_outcomes(), k * k2);
        }
    }
    let k = t.num_outcomes();
    let weights: Vec<f64> = input.weights.iter().take(n).map(|e| e.value()).collect();
    let mut b = if weights.len() == n {
        match DiscreteBelief::try_from_weights(weights) {
            Ok(b) => b,
            Err(DiscreteBeliefError::InvalidProbability { .. } | DiscreteBeliefError::ZeroMass) => {
                return;
            }
            Err(e) => panic!("unexpected weights error: {e}"),
        }
    } else {
        DiscreteBelief::uniform(n).unwrap_or_else(|e| panic!("uniform: {e}"))
    };
    check_belief("prior", &b);
    for &o in input.outcomes.iter().take(16) {
        check_measures(&b, &t);
        let outcome = usize::from(o) % (k + 1); // k itself is out of range
        let prior = b.clone();
        match b.try_update(&t, outcome) {
            Ok(evidence) => {
                assert!(
                    evidence.is_finite() && evidence >= 0.0,
                    "evidence {evidence}"
                );
                check_belief("posterior", &b);
                let mut again = prior.clone();
                let ln_evidence = again
                    .try_update_ln_evidence(&t, outcome)
                    .unwrap_or_else(|e| panic!("ln-evidence update disagrees: {e}"));
                assert!(
                    ln_evidence.is_finite() && ln_evidence <= 1e-12,
                    "ln evidence {ln_evidence}"
                );
                assert_eq!(again, b, "the two updates give different posteriors");
            }
            Err(DiscreteBeliefError::ZeroEvidence { .. }) => {
                assert_eq!(b, prior, "a refused update changed the belief");
                let row = t
                    .try_outcome_row(outcome)
                    .unwrap_or_else(|e| panic!("row: {e}"));
                let p = prior.probabilities();
                let possible = (0..n).find(|&x| row[x] > 0.0 && p[x] > 0.0);
                assert!(
                    possible.is_none(),
                    "zero evidence refused although state {possible:?} has p(z|x) b(x) > 0"
                );
                return;
            }
            Err(DiscreteBeliefError::OutcomeOutOfRange { .. }) if outcome >= k => {
                assert_eq!(b, prior);
            }
            Err(e) => panic!("unexpected update error: {e}"),
        }
    }
});
