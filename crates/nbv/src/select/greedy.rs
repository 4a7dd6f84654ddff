//! Plain greedy: `k` full passes over the views, each pick maximising the
//! marginal score $\Delta(v \mid S) - \lambda c(v)$ (ties: smaller id).

use super::{InformationProblem, Run};
use crate::NbvError;

impl InformationProblem {
    pub(super) fn greedy(&self, k: usize, parallel: bool) -> Result<Run, NbvError> {
        let mut run = Run::new(self.prior, self.len());
        for _ in 0..k {
            let gains = self.marginal_gains(&run.belief, &run.selected, parallel)?;
            run.evaluations += self.len() - run.picks.len();
            let mut best: Option<(usize, f64)> = None;
            for (v, &gain) in gains.iter().enumerate() {
                if run.selected[v] {
                    continue;
                }
                let score = gain - self.lambda * self.costs[v];
                if best.is_none_or(|(b, bs)| self.beats(v, score, b, bs)) {
                    best = Some((v, score));
                }
            }
            let Some((v, _)) = best else { break };
            run.pick(self, v, gains[v], self.costs[v])?;
        }
        Ok(run)
    }
}
