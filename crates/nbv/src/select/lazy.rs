//! Lazy greedy: the picks of plain greedy, computed with a max-heap of stale
//! upper bounds (valid because marginal gains only shrink as the set grows and
//! the cost is fixed).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::{InformationProblem, Run};
use crate::NbvError;

impl InformationProblem {
    pub(super) fn lazy_greedy(&self, k: usize, singleton_gains: &[f64]) -> Result<Run, NbvError> {
        let mut run = Run::new(self.prior, self.len());
        run.evaluations += self.len();
        let mut heap: BinaryHeap<HeapEntry> = singleton_gains
            .iter()
            .enumerate()
            .map(|(v, &gain)| HeapEntry {
                score: gain - self.lambda * self.costs[v],
                gain,
                id_rank: self.id_rank[v],
                index: v,
                round: 0,
            })
            .collect();
        let mut round = 0;
        while run.picks.len() < k {
            let Some(mut top) = heap.pop() else { break };
            if top.round == round {
                // Fresh: its exact score beats every other entry's upper
                // bound (ties resolved by the same id rule), so plain greedy
                // would pick it too.
                run.pick(self, top.index, top.gain, self.costs[top.index])?;
                round += 1;
            } else {
                top.gain = self.gain_of(&run.belief, top.index)?;
                top.score = top.gain - self.lambda * self.costs[top.index];
                top.round = round;
                run.evaluations += 1;
                heap.push(top);
            }
        }
        Ok(run)
    }
}

/// Heap entry of lazy greedy: a (possibly stale) upper bound on a view's
/// marginal score. Ordered by score, then by *smaller* id.
#[derive(Debug, Clone, Copy)]
struct HeapEntry {
    score: f64,
    gain: f64,
    id_rank: usize,
    index: usize,
    /// The round (number of picks made) when `score` was computed.
    round: usize,
}

impl PartialEq for HeapEntry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for HeapEntry {}

impl PartialOrd for HeapEntry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for HeapEntry {
    fn cmp(&self, other: &Self) -> Ordering {
        self.score
            .total_cmp(&other.score)
            .then_with(|| other.id_rank.cmp(&self.id_rank))
    }
}
