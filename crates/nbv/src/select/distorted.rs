//! Distorted greedy (Harshaw, Feldman, Ward and Karbasi 2019) for
//! $f(S) - \lambda c(S)$ with non-negative costs: round $i$ of $k$ weighs the
//! marginal gain by $(1 - 1/k)^{k - i - 1}$ and picks only a view whose distorted
//! score is positive, so it may return fewer than `k` views.

use super::{InformationProblem, Run};
use crate::NbvError;

impl InformationProblem {
    pub(super) fn distorted_greedy(&self, k: usize, parallel: bool) -> Result<Run, NbvError> {
        for (v, &c) in self.costs.iter().enumerate() {
            if self.lambda * c < 0.0 {
                return Err(NbvError::NegativeCost {
                    id: self.ids[v].clone(),
                    value: c,
                });
            }
        }
        let mut run = Run::new(self.prior, self.len());
        if k == 0 {
            return Ok(run);
        }
        let shrink = 1.0 - 1.0 / k as f64;
        for i in 0..k {
            // Weight (1 − 1/k)^(k − i − 1) on the gain in round i.
            let weight = shrink.powi((k - i - 1) as i32);
            let gains = self.marginal_gains(&run.belief, &run.selected, parallel)?;
            run.evaluations += self.len() - run.picks.len();
            let mut best: Option<(usize, f64)> = None;
            for (v, &gain) in gains.iter().enumerate() {
                if run.selected[v] {
                    continue;
                }
                let distorted = weight * gain - self.lambda * self.costs[v];
                if best.is_none_or(|(b, bs)| self.beats(v, distorted, b, bs)) {
                    best = Some((v, distorted));
                }
            }
            match best {
                Some((v, distorted)) if distorted > 0.0 => {
                    run.pick(self, v, gains[v], self.costs[v])?
                }
                Some(_) => {}
                None => break,
            }
        }
        Ok(run)
    }
}
