//! The exhaustive oracle: every k-subset of the candidates.

use nbv::NbvError;
use nbv::select::InformationProblem;

/// The best k-subsets of a scene.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Oracle {
    /// The largest gain of any k-subset, nats.
    pub(crate) best_gain: f64,
    /// The largest score (gain − λ·cost) of any k-subset.
    pub(crate) best_score: f64,
    /// A k-subset of the largest score (the first in lexicographic index order among ties),
    /// its members ordered greedily: each next member the one of largest marginal score,
    /// ties to the smaller id.
    pub(crate) best_score_set: Vec<usize>,
}

/// C(n, k) when it is at most `limit`, else `None` (computed without overflow: the
/// running product C(n, i) only grows for i ≤ k ≤ n / 2, and k is replaced by n − k).
pub(crate) fn binomial_at_most(n: usize, k: usize, limit: u64) -> Option<u64> {
    if k > n {
        return Some(0);
    }
    let k = k.min(n - k) as u128;
    let n = n as u128;
    let mut c: u128 = 1;
    for i in 0..k {
        c = c * (n - i) / (i + 1);
        if c > u128::from(limit) {
            return None;
        }
    }
    u64::try_from(c).ok()
}

/// Enumerates every k-subset of `problem`'s candidates in lexicographic order.
pub(crate) fn exhaustive(problem: &InformationProblem, k: usize) -> Result<Oracle, NbvError> {
    let n = problem.len();
    let k = k.min(n);
    let lambda = problem.lambda();
    let costs = problem.costs();
    let mut set: Vec<usize> = (0..k).collect();
    let mut best_gain = f64::NEG_INFINITY;
    let mut best_score = f64::NEG_INFINITY;
    let mut best_set = set.clone();
    loop {
        let gain = problem.set_gain_nats(&set)?;
        let score = gain - lambda * set.iter().map(|&v| costs[v]).sum::<f64>();
        if gain > best_gain {
            best_gain = gain;
        }
        if score > best_score {
            best_score = score;
            best_set.clone_from(&set);
        }
        // Next subset: the rightmost index that can move right moves, the rest follow it.
        let Some(i) = (0..k).rev().find(|&i| set[i] < n - k + i) else {
            break;
        };
        set[i] += 1;
        for j in i + 1..k {
            set[j] = set[j - 1] + 1;
        }
    }
    if k == 0 {
        best_gain = 0.0;
        best_score = 0.0;
    }
    Ok(Oracle {
        best_gain,
        best_score,
        best_score_set: greedy_order(problem, &best_set)?,
    })
}

/// `set` in greedy order: each next member the one whose addition scores most.
fn greedy_order(problem: &InformationProblem, set: &[usize]) -> Result<Vec<usize>, NbvError> {
    let ids = problem.ids();
    let mut left = set.to_vec();
    let mut order = Vec::with_capacity(set.len());
    while !left.is_empty() {
        let mut best: Option<(usize, f64)> = None;
        for (pos, &v) in left.iter().enumerate() {
            order.push(v);
            let score = problem.set_gain_nats(&order)? - problem.lambda() * problem.costs()[v];
            order.pop();
            let better = match best {
                None => true,
                Some((b, bs)) => score
                    .total_cmp(&bs)
                    .then_with(|| ids[left[b]].cmp(&ids[v]))
                    .is_gt(),
            };
            if better {
                best = Some((pos, score));
            }
        }
        if let Some((pos, _)) = best {
            order.push(left.remove(pos));
        }
    }
    Ok(order)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix6;
    use nbv::select::InformationTerm;

    fn diag(d: [f64; 6]) -> Matrix6<f64> {
        Matrix6::from_diagonal(&d.into())
    }

    #[test]
    fn binomial_matches_pascal_and_stops_at_the_limit() {
        // Brute force: Pascal's triangle.
        let mut row = vec![1u64];
        for n in 1..=30usize {
            let mut next = vec![1u64; n + 1];
            for k in 1..n {
                next[k] = row[k - 1] + row[k];
            }
            row = next;
            for (k, &c) in row.iter().enumerate() {
                assert_eq!(binomial_at_most(n, k, u64::MAX), Some(c), "C({n}, {k})");
            }
        }
        assert_eq!(binomial_at_most(32, 2, 100_000), Some(496));
        assert_eq!(binomial_at_most(64, 4, 100_000), None); // 635 376
        assert_eq!(binomial_at_most(3, 4, 10), Some(0));
    }

    #[test]
    fn exhaustive_beats_greedy_where_greedy_is_fooled() {
        // A classic trap: "big" covers axes 0 and 1 half each, "a" and "b" one axis fully.
        // Greedy takes big first; the best pair is {a, b}.
        let t = |id: &str, info| InformationTerm {
            id: id.into(),
            information: info,
            cost: 0.0,
        };
        let terms = vec![
            t("a", diag([8.0, 0.0, 0.0, 0.0, 0.0, 0.0])),
            t("b", diag([0.0, 8.0, 0.0, 0.0, 0.0, 0.0])),
            t("big", diag([4.0, 4.0, 0.0, 0.0, 0.0, 0.0])),
        ];
        let problem = InformationProblem::new(Matrix6::identity(), terms, 0.0)
            .unwrap_or_else(|e| panic!("{e}"));
        let oracle = exhaustive(&problem, 2).unwrap_or_else(|e| panic!("{e}"));
        // f({a, b}) = ½ (ln 9 + ln 9) = ln 9; f({a, big}) = ½ (ln 13 + ln 5).
        approx::assert_relative_eq!(oracle.best_gain, 9f64.ln(), epsilon = 1e-12);
        assert!(9f64.ln() > 0.5 * (13f64.ln() + 5f64.ln()));
        assert_eq!(oracle.best_score_set.len(), 2);
        let mut set = oracle.best_score_set.clone();
        set.sort_unstable();
        assert_eq!(set, [0, 1]);
    }
}
