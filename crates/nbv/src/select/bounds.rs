//! The data-dependent certificates every selection reports: upper bounds on
//! the best gain and the best score of any admissible set, from submodularity.

use super::path::VisitingOrder;
use super::{InformationProblem, Run, Selection, Visit};
use crate::NbvError;

/// The sets a method chooses among, and so the sets its score bound covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum AdmissibleSets {
    /// Exactly `k` views (greedy and lazy greedy, which always fill the set).
    ExactlyK,
    /// At most `k` views, none included (distorted greedy, which may stop early).
    AtMostK,
}

impl InformationProblem {
    /// Totals and the data-dependent upper bounds.
    pub(super) fn finish(
        &self,
        run: Run,
        k: usize,
        singleton_gains: &[f64],
        parallel: bool,
        sets: AdmissibleSets,
    ) -> Result<Selection, NbvError> {
        let total_gain_nats: f64 = run.picks.iter().map(|p| p.marginal_gain_nats).sum();
        let total_cost: f64 = run.picks.iter().map(|p| p.cost).sum();
        // Bound at A = ∅: f(∅) = 0.
        let (gain_bound_empty, score_bound_empty) =
            self.top_k_bounds(0.0, singleton_gains, k, sets);
        // Bound at A = the final set.
        let final_gains = self.marginal_gains(&run.belief, &run.selected, parallel)?;
        let (gain_bound_final, score_bound_final) =
            self.top_k_bounds(total_gain_nats, &final_gains, k, sets);
        let posterior_std =
            crate::symmetric::reported_std(self.quotient.as_ref(), run.belief.std());
        // Each view is charged from the current pose: the visiting order is the pick order.
        let visits = run
            .picks
            .iter()
            .map(|p| Visit {
                id: p.id.clone(),
                index: p.index,
                t_world_camera: None,
                cost: p.cost,
            })
            .collect();
        let total_score = total_gain_nats - self.lambda * total_cost;
        let score_upper_bound = score_bound_empty.min(score_bound_final);
        for (quantity, value) in [
            ("total score", total_score),
            ("score upper bound", score_upper_bound),
        ] {
            if !value.is_finite() {
                return Err(NbvError::SelectionOverflow {
                    quantity,
                    lambda: self.lambda,
                });
            }
        }
        Ok(Selection {
            picks: run.picks,
            total_gain_nats,
            total_cost,
            total_score,
            gain_upper_bound_nats: gain_bound_empty.min(gain_bound_final),
            score_upper_bound,
            posterior_std,
            std_axes: crate::symmetric::reported_axes(self.quotient.as_ref()),
            gain_evaluations: run.evaluations,
            visits,
            path: false,
        })
    }

    /// Totals and bounds of a selection along `path`: the cost is the path's, the gain
    /// bound is [`Self::finish`]'s. A path's cost is not modular, so the score bound is
    /// the gain bound: every path cost is ≥ 0 and λ ≥ 0, so any set's score along any
    /// path is at most its gain.
    pub(super) fn finish_path(
        &self,
        run: Run,
        path: VisitingOrder,
        k: usize,
        singleton_gains: &[f64],
        parallel: bool,
    ) -> Result<Selection, NbvError> {
        let mut selection =
            self.finish(run, k, singleton_gains, parallel, AdmissibleSets::ExactlyK)?;
        selection.total_cost = path.total_cost();
        selection.total_score = selection.total_gain_nats - self.lambda * selection.total_cost;
        selection.score_upper_bound = selection.gain_upper_bound_nats;
        selection.visits = path
            .order
            .iter()
            .zip(&path.leg_costs)
            .map(|(&v, &cost)| Visit {
                id: self.ids[v].clone(),
                index: v,
                t_world_camera: None,
                cost,
            })
            .collect();
        selection.path = true;
        Ok(selection)
    }

    /// `f(A) + Σ top-k Δ(v|A)` and the score bound: `f(A) + Σ top-k (Δ(v|A) − λ c(v))`
    /// over sets of exactly `k` views, `f(A) + Σ top-k max(0, Δ(v|A) − λ c(v))` over sets
    /// of at most `k` (the empty set among them).
    ///
    /// Why these bound every admissible set $O$: submodularity and monotonicity give
    /// $f(O) \le f(A) + \sum_{v \in O} \Delta(v \mid A)$ (with $\Delta(v \mid A) = 0$ for
    /// $v \in A$), so $F(O) \le f(A) + \sum_{v \in O} (\Delta(v \mid A) - \lambda c(v))$, a
    /// sum of $|O|$ terms: at most the $k$ largest terms when $|O| = k$, and at most the
    /// $k$ largest positive parts when $|O| \le k$.
    fn top_k_bounds(
        &self,
        f_a: f64,
        marginals: &[f64],
        k: usize,
        sets: AdmissibleSets,
    ) -> (f64, f64) {
        let top_k_sum = |mut values: Vec<f64>| -> f64 {
            values.sort_unstable_by(|a, b| b.total_cmp(a));
            values.iter().take(k).sum::<f64>()
        };
        let gains = marginals.to_vec();
        let scores = marginals
            .iter()
            .zip(&self.costs)
            .map(|(g, c)| {
                let score = g - self.lambda * c;
                match sets {
                    AdmissibleSets::ExactlyK => score,
                    AdmissibleSets::AtMostK => score.max(0.0),
                }
            })
            .collect();
        (f_a + top_k_sum(gains), f_a + top_k_sum(scores))
    }
}
