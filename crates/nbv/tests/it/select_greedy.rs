//! Set selection at the information level: lazy greedy equals plain greedy,
//! the upper bound holds, greedy and distorted greedy meet their guarantees
//! against brute force, and threads do not change results.

#![allow(clippy::unwrap_used)] // Test helpers: a failure should abort the test.

use nalgebra::{Matrix6, Vector6};
use nbv::select::{InformationProblem, InformationTerm, SelectOptions, SelectionAlgorithm};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// Rounding slack for comparisons between a brute-force value and a bound or
/// guarantee computed through a different chain of 6x6 factorisations.
const ROUNDING_SLACK: f64 = 1e-9;

fn random_covariance(rng: &mut StdRng) -> Matrix6<f64> {
    let a = Matrix6::from_fn(|_, _| rng.random_range(-1.0..1.0));
    let scale = rng.random_range(0.01..1.0);
    (a * a.transpose() + Matrix6::identity() * 0.05) * scale
}

/// Information of `rank` random scalar measurements (rank ≤ 6).
fn random_information(rng: &mut StdRng, rank: usize) -> Matrix6<f64> {
    let mut j = Matrix6::zeros();
    for _ in 0..rank {
        let h = Vector6::from_fn(|_, _| rng.random_range(-3.0..3.0));
        j += h * h.transpose();
    }
    j
}

/// A random problem with `n` candidates, some of them exact duplicates (ties)
/// and some with zero information.
fn random_problem(rng: &mut StdRng, n: usize, lambda: f64) -> InformationProblem {
    let mut terms: Vec<InformationTerm> = Vec::with_capacity(n);
    for v in 0..n {
        let duplicate = v > 0 && rng.random_range(0..4) == 0;
        let (information, cost) = if duplicate {
            let src = &terms[rng.random_range(0..v)];
            (src.information, src.cost)
        } else {
            let rank = rng.random_range(0..4);
            // Quantised costs make equal scores between different views likely.
            (
                random_information(rng, rank),
                f64::from(rng.random_range(0..4u8)) * 0.25,
            )
        };
        // Ids deliberately not in input order.
        terms.push(InformationTerm {
            id: format!("id-{:05}", (v * 7919) % 10007),
            information,
            cost,
        });
    }
    InformationProblem::new(random_covariance(rng), terms, lambda).unwrap()
}

fn subsets(n: usize, max_size: usize) -> Vec<Vec<usize>> {
    (0u32..(1 << n))
        .filter(|m| m.count_ones() as usize <= max_size)
        .map(|m| (0..n).filter(|i| m & (1 << i) != 0).collect())
        .collect()
}

#[test]
fn lazy_greedy_equals_plain_greedy_on_random_problems() {
    let mut rng = StdRng::seed_from_u64(0x5e1ec7);
    for case in 0..300 {
        let n = rng.random_range(1..40);
        let lambda = [0.0, 0.1, 1.0][case % 3];
        let problem = random_problem(&mut rng, n, lambda);
        let k = rng.random_range(0..n + 3);
        let options = SelectOptions::new(k).with_threads(Some(1));
        let plain = problem
            .select(&options.with_algorithm(SelectionAlgorithm::Greedy))
            .unwrap();
        let lazy = problem
            .select(&options.with_algorithm(SelectionAlgorithm::LazyGreedy))
            .unwrap();
        assert_eq!(plain.picks, lazy.picks, "case {case}: picks differ");
        assert_eq!(
            plain.total_gain_nats.to_bits(),
            lazy.total_gain_nats.to_bits()
        );
        assert_eq!(
            plain.gain_upper_bound_nats.to_bits(),
            lazy.gain_upper_bound_nats.to_bits()
        );
        assert_eq!(
            plain.score_upper_bound.to_bits(),
            lazy.score_upper_bound.to_bits()
        );
        assert_eq!(plain.posterior_std, lazy.posterior_std);
        assert_eq!(
            plain.picks.len(),
            k.min(n),
            "exactly k picks unless candidates run out"
        );
        assert!(lazy.gain_evaluations <= plain.gain_evaluations + n);
    }
}

#[test]
fn ties_are_broken_by_smaller_id() {
    // Three identical views: greedy must take them in id order.
    let j = Matrix6::from_diagonal_element(2.0);
    let terms = ["c", "a", "b"]
        .iter()
        .map(|id| InformationTerm {
            id: (*id).into(),
            information: j,
            cost: 0.0,
        })
        .collect();
    let problem = InformationProblem::new(Matrix6::identity(), terms, 0.0).unwrap();
    for algorithm in [SelectionAlgorithm::Greedy, SelectionAlgorithm::LazyGreedy] {
        let s = problem
            .select(&SelectOptions::new(3).with_algorithm(algorithm))
            .unwrap();
        assert_eq!(s.ids(), ["a", "b", "c"]);
        // ½ logdet(I + 6 I) = 3 ln 7.
        approx::assert_relative_eq!(s.total_gain_nats, 3.0 * 7f64.ln(), max_relative = 1e-12);
    }
}

#[test]
fn greedy_meets_its_guarantee_and_the_bound_covers_the_optimum() {
    let mut rng = StdRng::seed_from_u64(0xb00d);
    let e_factor = 1.0 - (-1.0f64).exp();
    for case in 0..120 {
        let n = rng.random_range(1..=10);
        let k = rng.random_range(1..=3);
        let lambda = if case % 2 == 0 { 0.0 } else { 0.3 };
        let problem = random_problem(&mut rng, n, lambda);
        let all = subsets(n, k);
        let best_gain = all
            .iter()
            .map(|s| problem.set_gain_nats(s).unwrap())
            .fold(f64::NEG_INFINITY, f64::max);
        let k_eff = k.min(n);
        let best_score_exact_k = all
            .iter()
            .filter(|s| s.len() == k_eff)
            .map(|s| problem.set_gain_nats(s).unwrap() - lambda * problem.set_cost(s).unwrap())
            .fold(f64::NEG_INFINITY, f64::max);
        let greedy = problem.select(&SelectOptions::new(k)).unwrap();
        let indices: Vec<usize> = greedy.picks.iter().map(|p| p.index).collect();
        let direct = problem.set_gain_nats(&indices).unwrap();
        approx::assert_relative_eq!(
            greedy.total_gain_nats,
            direct,
            max_relative = 1e-9,
            epsilon = 1e-12
        );
        assert!(
            greedy.gain_upper_bound_nats >= best_gain - ROUNDING_SLACK,
            "case {case}: bound {} < optimum {best_gain}",
            greedy.gain_upper_bound_nats
        );
        assert!(
            greedy.score_upper_bound >= best_score_exact_k - ROUNDING_SLACK,
            "case {case}: score bound {} < optimum {best_score_exact_k}",
            greedy.score_upper_bound
        );
        if lambda == 0.0 {
            // Nemhauser–Wolsey–Fisher: f(greedy) ≥ (1 − 1/e) f(OPT).
            assert!(
                greedy.total_gain_nats >= e_factor * best_gain - ROUNDING_SLACK,
                "case {case}: greedy {} < (1 − 1/e)·{best_gain}",
                greedy.total_gain_nats
            );
            assert!(greedy.gain_upper_bound_nats >= greedy.total_gain_nats);
        }
    }
}

/// Every method's bounds cover the best achievable value over the sets it chooses among:
/// the gain bound over |O| ≤ k, the score bound over |O| = k for greedy and lazy greedy
/// (which always fill the set) and over |O| ≤ k, the empty set included, for distorted
/// greedy (which may stop early). Brute force over every subset.
#[test]
fn every_methods_bounds_cover_the_brute_force_optimum() {
    let mut rng = StdRng::seed_from_u64(0xb0_0b5);
    for case in 0..200 {
        let n = rng.random_range(1..=8);
        let k = rng.random_range(1..=3);
        let lambda = [0.0, 0.1, 0.5, 2.0, 10.0][case % 5];
        let problem = random_problem(&mut rng, n, lambda);
        let k_eff = k.min(n);
        let mut best_gain = f64::NEG_INFINITY;
        let mut best_exactly_k = f64::NEG_INFINITY;
        let mut best_at_most_k = f64::NEG_INFINITY;
        for o in subsets(n, k) {
            let gain = problem.set_gain_nats(&o).unwrap();
            let score = gain - lambda * problem.set_cost(&o).unwrap();
            best_gain = best_gain.max(gain);
            best_at_most_k = best_at_most_k.max(score);
            if o.len() == k_eff {
                best_exactly_k = best_exactly_k.max(score);
            }
        }
        for (algorithm, best_score) in [
            (SelectionAlgorithm::Greedy, best_exactly_k),
            (SelectionAlgorithm::LazyGreedy, best_exactly_k),
            (SelectionAlgorithm::DistortedGreedy, best_at_most_k),
        ] {
            let s = problem
                .select(&SelectOptions::new(k).with_algorithm(algorithm))
                .unwrap();
            let what = format!("case {case}, {algorithm:?}, n {n}, k {k}, lambda {lambda}");
            assert!(
                s.gain_upper_bound_nats >= best_gain - ROUNDING_SLACK,
                "{what}: gain bound {} < optimum {best_gain}",
                s.gain_upper_bound_nats
            );
            assert!(
                s.score_upper_bound >= best_score - ROUNDING_SLACK,
                "{what}: score bound {} < optimum {best_score}",
                s.score_upper_bound
            );
            // What the method achieved is one of the sets it chooses among.
            assert!(
                s.score_upper_bound >= s.total_score - ROUNDING_SLACK,
                "{what}"
            );
        }
    }
}

/// The smallest case the old distorted-greedy bound got wrong: k = 1 and one view worth
/// less than its cost. Distorted greedy picks nothing (score 0); the bound over sets of
/// exactly one view was Δ − λc < 0, below what was achieved.
#[test]
fn distorted_greedy_bound_covers_the_empty_set() {
    let term = InformationTerm {
        id: "dear".into(),
        information: Matrix6::identity(),
        cost: 10.0,
    };
    let problem = InformationProblem::new(Matrix6::identity(), vec![term], 1.0).unwrap();
    let s = problem
        .select(&SelectOptions::new(1).with_algorithm(SelectionAlgorithm::DistortedGreedy))
        .unwrap();
    assert!(s.picks.is_empty());
    assert_eq!(s.total_score, 0.0);
    // Δ = 3 ln 2 ≈ 2.08 < λc = 10: the only positive part is the empty set's 0.
    assert_eq!(s.score_upper_bound, 0.0);
    let greedy = problem.select(&SelectOptions::new(1)).unwrap();
    approx::assert_relative_eq!(
        greedy.score_upper_bound,
        3.0 * 2f64.ln() - 10.0,
        max_relative = 1e-12
    );
}

#[test]
fn distorted_greedy_meets_its_guarantee() {
    let mut rng = StdRng::seed_from_u64(0xd157);
    let e_factor = 1.0 - (-1.0f64).exp();
    for case in 0..120 {
        let n = rng.random_range(1..=10);
        let k = rng.random_range(1..=3);
        let lambda = [0.1, 0.5, 2.0][case % 3];
        let problem = random_problem(&mut rng, n, lambda);
        let s = problem
            .select(&SelectOptions::new(k).with_algorithm(SelectionAlgorithm::DistortedGreedy))
            .unwrap();
        assert!(s.picks.len() <= k);
        let achieved = s.total_gain_nats - lambda * s.total_cost;
        for o in subsets(n, k) {
            let f = problem.set_gain_nats(&o).unwrap();
            let c = lambda * problem.set_cost(&o).unwrap();
            assert!(
                achieved >= e_factor * f - c - ROUNDING_SLACK,
                "case {case}: f(S) − c(S) = {achieved} < (1 − 1/e)·{f} − {c} for {o:?}"
            );
        }
    }
}

#[test]
fn distorted_greedy_rejects_negative_costs() {
    let terms = vec![InformationTerm {
        id: "a".into(),
        information: Matrix6::identity(),
        cost: -1.0,
    }];
    let problem = InformationProblem::new(Matrix6::identity(), terms, 1.0).unwrap();
    let r =
        problem.select(&SelectOptions::new(1).with_algorithm(SelectionAlgorithm::DistortedGreedy));
    assert!(matches!(r, Err(nbv::NbvError::NegativeCost { .. })));
    // Plain greedy accepts any fixed cost.
    assert!(problem.select(&SelectOptions::new(1)).is_ok());
}

#[test]
fn thread_count_does_not_change_results() {
    let mut rng = StdRng::seed_from_u64(0x7777);
    for _ in 0..10 {
        let problem = random_problem(&mut rng, 300, 0.2);
        for algorithm in [
            SelectionAlgorithm::Greedy,
            SelectionAlgorithm::LazyGreedy,
            SelectionAlgorithm::DistortedGreedy,
        ] {
            let options = SelectOptions::new(6).with_algorithm(algorithm);
            let serial = problem.select(&options.with_threads(Some(1))).unwrap();
            for threads in [None, Some(0), Some(2), Some(3)] {
                let other = problem.select(&options.with_threads(threads)).unwrap();
                assert_eq!(serial, other, "{algorithm:?} with {threads:?} threads");
            }
        }
    }
}

#[test]
fn invalid_problems_are_rejected() {
    let term = |id: &str| InformationTerm {
        id: id.into(),
        information: Matrix6::identity(),
        cost: 0.0,
    };
    let cov = Matrix6::identity();
    assert!(matches!(
        InformationProblem::new(cov, vec![], 0.0),
        Err(nbv::NbvError::EmptyCandidates)
    ));
    assert!(matches!(
        InformationProblem::new(cov, vec![term("a"), term("b"), term("a")], 0.0),
        Err(nbv::NbvError::DuplicateCandidateId {
            first: 0,
            second: 2,
            ..
        })
    ));
    assert!(matches!(
        InformationProblem::new(cov, vec![term("a")], -1.0),
        Err(nbv::NbvError::InvalidLambda { .. })
    ));
    assert!(matches!(
        InformationProblem::new(cov, vec![term("a")], f64::NAN),
        Err(nbv::NbvError::InvalidLambda { .. })
    ));
    let mut bad = cov;
    bad[(2, 2)] = -1.0;
    assert!(InformationProblem::new(bad, vec![term("a")], 0.0).is_err());
    let mut nan_cost = term("a");
    nan_cost.cost = f64::NAN;
    assert!(matches!(
        InformationProblem::new(cov, vec![nan_cost], 0.0),
        Err(nbv::NbvError::NonFiniteCost { .. })
    ));
}

/// A covariance and an information matrix that each pass validation (finite, symmetric, SPD /
/// PSD) but whose product overflows: with $\Sigma = 10^{200} I$ and $J = 10^{200} I$,
/// $S^\top J S = 10^{400} I$ is infinite. Every algorithm, the upper bound and the set gain must
/// report an error that names the candidate, never a NaN gain, bound or panic.
#[test]
fn overflowing_gain_is_an_error_naming_the_candidate() {
    const HUGE: f64 = 1e200;
    let term = |id: &str, scale: f64| InformationTerm {
        id: id.into(),
        information: Matrix6::identity() * scale,
        cost: 0.0,
    };
    // "fine": S^T J S = 1e200 I, finite, gain 3 ln(1 + 1e200). "boom" and "boom-too" overflow;
    // the first in input order is the one reported, whatever the thread count.
    let mut terms = vec![
        term("fine", 1.0),
        term("boom", HUGE),
        term("also-fine", 2.0),
    ];
    terms.extend((0..64).map(|i| term(&format!("filler-{i:02}"), 0.5)));
    terms.push(term("boom-too", HUGE));
    let problem = InformationProblem::new(Matrix6::identity() * HUGE, terms, 0.0).unwrap();
    approx::assert_relative_eq!(
        problem.set_gain_nats(&[0]).unwrap(),
        3.0 * HUGE.ln(),
        max_relative = 1e-12
    );
    let check = |result: Result<f64, nbv::NbvError>, what: &str| match result {
        Err(nbv::NbvError::GainNotComputable { view, source }) => {
            assert!(
                view.contains("\"boom\"") && view.contains("index 1"),
                "{what}: {view}"
            );
            assert!(
                source.to_string().contains("not finite"),
                "{what}: {source}"
            );
        }
        other => panic!("{what}: expected GainNotComputable, got {other:?}"),
    };
    for algorithm in [
        SelectionAlgorithm::Greedy,
        SelectionAlgorithm::LazyGreedy,
        SelectionAlgorithm::DistortedGreedy,
    ] {
        for threads in [Some(1), Some(2), Some(4)] {
            let options = SelectOptions::new(2)
                .with_algorithm(algorithm)
                .with_threads(threads);
            let result = problem.select(&options);
            let what = format!("{algorithm:?} with {threads:?} threads");
            check(result.map(|s| s.gain_upper_bound_nats), &what);
        }
    }
    // The set gain names the set.
    match problem.set_gain_nats(&[0, 1]) {
        Err(nbv::NbvError::GainNotComputable { view, .. }) => {
            assert!(
                view.contains("\"fine\"") && view.contains("\"boom\""),
                "{view}"
            );
        }
        other => panic!("expected GainNotComputable, got {other:?}"),
    }
    let message = problem
        .select(&SelectOptions::new(1))
        .unwrap_err()
        .to_string();
    assert!(message.contains("boom"), "{message}");
}

#[test]
fn marginal_gains_shrink_and_sum_to_the_set_gain() {
    let mut rng = StdRng::seed_from_u64(0x31);
    let problem = random_problem(&mut rng, 25, 0.0);
    let s = problem
        .select(&SelectOptions::new(8).with_algorithm(SelectionAlgorithm::Greedy))
        .unwrap();
    // With λ = 0 greedy picks the largest marginal gain, which can only shrink.
    for w in s.picks.windows(2) {
        assert!(w[1].marginal_gain_nats <= w[0].marginal_gain_nats + ROUNDING_SLACK);
    }
    let indices: Vec<usize> = s.picks.iter().map(|p| p.index).collect();
    approx::assert_relative_eq!(
        s.picks.last().unwrap().cumulative_gain_nats,
        problem.set_gain_nats(&indices).unwrap(),
        max_relative = 1e-10
    );
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config::with_cases(64))]

    /// f is normalised, monotone and submodular: for A ⊆ B and v ∉ B,
    /// 0 ≤ Δ(v | B) ≤ Δ(v | A).
    #[test]
    fn set_gain_is_monotone_and_submodular(seed in 0u64..u64::MAX, n in 3usize..9) {
        let mut rng = StdRng::seed_from_u64(seed);
        let problem = random_problem(&mut rng, n, 0.0);
        proptest::prop_assert_eq!(problem.set_gain_nats(&[]).unwrap(), 0.0);
        let v = n - 1;
        let b: Vec<usize> = (0..v).filter(|_| rng.random_range(0..2) == 1).collect();
        let a: Vec<usize> = b.iter().copied().filter(|_| rng.random_range(0..2) == 1).collect();
        let gain = |s: &[usize]| problem.set_gain_nats(s).unwrap();
        let with = |s: &[usize]| { let mut t = s.to_vec(); t.push(v); t };
        let delta_a = gain(&with(&a)) - gain(&a);
        let delta_b = gain(&with(&b)) - gain(&b);
        proptest::prop_assert!(gain(&b) >= gain(&a) - ROUNDING_SLACK);
        proptest::prop_assert!(delta_b >= -ROUNDING_SLACK);
        proptest::prop_assert!(delta_b <= delta_a + ROUNDING_SLACK, "Δ(v|B) = {} > Δ(v|A) = {}", delta_b, delta_a);
    }
}

#[test]
fn scores_that_overflow_are_errors_not_infinities() {
    let term = |id: &str, cost: f64| InformationTerm {
        id: id.into(),
        information: Matrix6::identity(),
        cost,
    };
    // One view: lambda · cost = 2e308 overflows, so the problem is refused.
    let err = InformationProblem::new(Matrix6::identity(), vec![term("a", 2.0)], 1e308)
        .unwrap_err()
        .to_string();
    assert_eq!(
        err,
        "the score of candidate \"a\" is not finite: lambda 1e308 times its cost 2 overflows"
    );
    // Each view's score is finite (−1e308 + gain), but two of them add up past f64::MAX.
    let problem = InformationProblem::new(
        Matrix6::identity(),
        vec![term("a", 1.0), term("b", 1.0)],
        1e308,
    )
    .unwrap();
    let err = problem
        .select(&SelectOptions::new(2))
        .unwrap_err()
        .to_string();
    assert_eq!(
        err,
        "the selection's total score is not finite: lambda 1e308 times the sum of the costs overflows"
    );
    // One pick is fine: its score is −1e308 plus its gain ½ ln 2⁶.
    let one = problem.select(&SelectOptions::new(1)).unwrap();
    approx::assert_relative_eq!(one.total_score, -1e308 + 3.0 * 2f64.ln());
}
