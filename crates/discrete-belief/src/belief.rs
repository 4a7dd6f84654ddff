//! The discrete belief $b(x)$ over a finite state set, and Bayes' update.
//!
//! Derivation: `docs/derivations/discrete-active-perception.md`, section
//! "Bayes' update for a static state".

use crate::error::{DiscreteBeliefError, Result};
use crate::scaled::Scaled;
use crate::table::LikelihoodTable;

/// Evidence at or above this ($2^{-52}$) is used as computed from the plain
/// products $p(z \mid x, a) b(x)$ (the common, fast case): every product
/// whose posterior is above $2^{-970} \approx 10^{-292}$ is then at least
/// $2^{-1022}$, a normal float, so it is as accurate as the rescaled one.
/// Below it the products may have underflowed, and the update rescales them
/// exactly by powers of two (see `DiscreteBelief::update_with_rows`).
const DIRECT_MIN_EVIDENCE: f64 = f64::EPSILON;

/// A probability vector over a finite, indexed state set.
///
/// The states themselves (grid angles, boundary positions, 2-D grid cells)
/// live with the caller; the belief only knows their number and order.
/// Invariants: at least one state, every entry finite and non-negative,
/// entries sum to one up to rounding.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::DiscreteBelief;
///
/// let b = DiscreteBelief::try_from_weights(vec![1.0, 1.0, 2.0])?;
/// assert_relative_eq!(b.probabilities()[2], 0.5, epsilon = 1e-15);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteBelief {
    probs: Vec<f64>,
}

impl DiscreteBelief {
    /// The uniform belief $b(x) = 1/n$ over `num_states` states.
    ///
    /// Errors with [`DiscreteBeliefError::EmptyStateSet`] when `num_states == 0`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::DiscreteBelief;
    ///
    /// let b = DiscreteBelief::uniform(360)?;
    /// assert_relative_eq!(b.entropy_nats(), 360f64.ln(), epsilon = 1e-12);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn uniform(num_states: usize) -> Result<Self> {
        if num_states == 0 {
            return Err(DiscreteBeliefError::EmptyStateSet);
        }
        Ok(Self {
            probs: vec![1.0 / num_states as f64; num_states],
        })
    }

    /// A belief proportional to non-negative `weights` (normalised here).
    ///
    /// Errors: [`DiscreteBeliefError::EmptyStateSet`] for no weights,
    /// [`DiscreteBeliefError::InvalidProbability`] for a NaN, infinite or
    /// negative weight (naming its index), [`DiscreteBeliefError::ZeroMass`]
    /// when all weights are zero.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::DiscreteBelief;
    ///
    /// let b = DiscreteBelief::try_from_weights(vec![3.0, 0.0, 1.0])?;
    /// assert_relative_eq!(b.probabilities()[0], 0.75, epsilon = 1e-15);
    /// assert!(DiscreteBelief::try_from_weights(vec![1.0, f64::NAN]).is_err());
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_from_weights(mut weights: Vec<f64>) -> Result<Self> {
        if weights.is_empty() {
            return Err(DiscreteBeliefError::EmptyStateSet);
        }
        let mut max = 0.0_f64;
        for (index, &value) in weights.iter().enumerate() {
            if !value.is_finite() || value < 0.0 {
                return Err(DiscreteBeliefError::InvalidProbability { index, value });
            }
            max = max.max(value);
        }
        if max == 0.0 {
            return Err(DiscreteBeliefError::ZeroMass);
        }
        // Divide by the maximum first so the sum cannot overflow.
        let inv_max = 1.0 / max;
        if inv_max.is_finite() {
            weights.iter_mut().for_each(|w| *w *= inv_max);
        } else {
            weights.iter_mut().for_each(|w| *w /= max);
        }
        let sum: f64 = weights.iter().sum();
        weights.iter_mut().for_each(|w| *w /= sum);
        Ok(Self { probs: weights })
    }

    /// Number of states $n$.
    ///
    /// ```
    /// use discrete_belief::DiscreteBelief;
    /// assert_eq!(DiscreteBelief::uniform(7)?.num_states(), 7);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn num_states(&self) -> usize {
        self.probs.len()
    }

    /// The probabilities $b(x)$, in state order.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::DiscreteBelief;
    /// let b = DiscreteBelief::uniform(4)?;
    /// assert_relative_eq!(b.probabilities().iter().sum::<f64>(), 1.0);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn probabilities(&self) -> &[f64] {
        &self.probs
    }

    /// Shannon entropy $H(b) = -\sum_x b(x) \log b(x)$ in nats.
    ///
    /// States with $b(x) = 0$ contribute exactly zero ($0 \log 0 = 0$), so a
    /// belief concentrated on $m$ states uniformly has entropy exactly
    /// $\log m$ up to the rounding of the logarithm.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::DiscreteBelief;
    /// let b = DiscreteBelief::try_from_weights(vec![0.0, 1.0, 0.0, 1.0])?;
    /// assert_relative_eq!(b.entropy_nats(), 2f64.ln(), epsilon = 1e-15);
    /// assert_eq!(DiscreteBelief::uniform(1)?.entropy_nats(), 0.0);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn entropy_nats(&self) -> f64 {
        entropy_of(&self.probs)
    }

    /// Bayes' update for a static state after observing `outcome` of the
    /// action whose likelihood table is `table`:
    ///
    /// $$
    /// b'(x) = \frac{p(z \mid x, a) b(x)}{p(z \mid a)}, \quad p(z \mid a) = \sum_x p(z \mid x, a) b(x).
    /// $$
    ///
    /// Returns the evidence $p(z \mid a)$ under the prior belief, as an
    /// `f64`: below the smallest positive float (about $5 \cdot 10^{-324}$) it
    /// underflows to 0 although the update succeeded; use
    /// [`DiscreteBelief::try_update_ln_evidence`] when it can be that small.
    /// Derivation: `docs/derivations/discrete-active-perception.md`, section 1.
    ///
    /// Never divides by zero and never returns NaN: the update fails with
    /// [`DiscreteBeliefError::ZeroEvidence`], leaving the belief
    /// **unchanged** (no silent reset to uniform), exactly when every product
    /// $p(z \mid x, a) b(x)$ is zero in exact arithmetic, i.e. when each state
    /// has zero belief or zero likelihood. Products that underflow (say
    /// $10^{-90} \cdot 10^{-250}$) are rescaled exactly by powers of two
    /// first, so extreme but non-zero evidence still gives the posterior to
    /// full relative precision (every entry above $10^{-290}$).
    ///
    /// Other errors: [`DiscreteBeliefError::StateCountMismatch`],
    /// [`DiscreteBeliefError::OutcomeOutOfRange`].
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::{DiscreteBelief, LikelihoodTable};
    ///
    /// // Two states, binary outcome: p(z=1|x0) = 0.9, p(z=1|x1) = 0.3.
    /// let table = LikelihoodTable::try_new(2, 2, vec![0.1, 0.7, 0.9, 0.3])?;
    /// let mut b = DiscreteBelief::uniform(2)?;
    /// let evidence = b.try_update(&table, 1)?;
    /// assert_relative_eq!(evidence, 0.6, epsilon = 1e-15);
    /// assert_relative_eq!(b.probabilities()[0], 0.75, epsilon = 1e-15);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_update(&mut self, table: &LikelihoodTable, outcome: usize) -> Result<f64> {
        Ok(self.try_update_scaled(table, outcome)?.to_f64())
    }

    /// [`DiscreteBelief::try_update`], returning the log evidence
    /// $\ln p(z \mid a)$ (nats) instead of the evidence: finite and accurate
    /// whenever the evidence is positive, however far below the smallest
    /// float. Summed over a sequence of observations it is the log marginal
    /// likelihood of the sequence.
    ///
    /// Errors as [`DiscreteBelief::try_update`].
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::{DiscreteBelief, LikelihoodTable};
    ///
    /// // b = [1, 1e-100] and p(z = 1 | x) = [0, 1e-250]: evidence 1e-350.
    /// let table = LikelihoodTable::try_new(2, 2, vec![1.0, 1.0, 0.0, 1e-250])?;
    /// let prior = DiscreteBelief::try_from_weights(vec![1.0, 1e-100])?;
    /// let mut b = prior.clone();
    /// let ln_evidence = b.try_update_ln_evidence(&table, 1)?;
    /// assert_relative_eq!(ln_evidence, -350.0 * std::f64::consts::LN_10, max_relative = 1e-14);
    /// assert_eq!(b.probabilities(), &[0.0, 1.0]);
    /// // The same update, but the evidence as an f64 underflows.
    /// assert_eq!(prior.clone().try_update(&table, 1)?, 0.0);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_update_ln_evidence(
        &mut self,
        table: &LikelihoodTable,
        outcome: usize,
    ) -> Result<f64> {
        Ok(self.try_update_scaled(table, outcome)?.ln())
    }

    /// The posterior as a new belief (see [`DiscreteBelief::try_update`]).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::{DiscreteBelief, LikelihoodTable};
    /// let table = LikelihoodTable::try_new(2, 2, vec![0.1, 0.7, 0.9, 0.3])?;
    /// let prior = DiscreteBelief::uniform(2)?;
    /// let post = prior.try_posterior(&table, 0)?;
    /// assert_relative_eq!(post.probabilities()[0], 0.125, epsilon = 1e-15);
    /// assert_relative_eq!(prior.probabilities()[0], 0.5);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_posterior(&self, table: &LikelihoodTable, outcome: usize) -> Result<Self> {
        let mut post = self.clone();
        post.try_update(table, outcome)?;
        Ok(post)
    }

    /// Number of states with positive belief (the support size).
    ///
    /// ```
    /// use discrete_belief::DiscreteBelief;
    /// let b = DiscreteBelief::try_from_weights(vec![0.0, 2.0, 0.0, 1.0])?;
    /// assert_eq!(b.support_size(), 2);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn support_size(&self) -> usize {
        self.probs.iter().filter(|&&p| p > 0.0).count()
    }

    /// Index of the most probable state (lowest index among exact ties).
    ///
    /// ```
    /// use discrete_belief::DiscreteBelief;
    /// let b = DiscreteBelief::try_from_weights(vec![1.0, 3.0, 3.0])?;
    /// assert_eq!(b.map_index(), 1);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn map_index(&self) -> usize {
        let mut best = 0;
        for (i, &p) in self.probs.iter().enumerate() {
            if p > self.probs[best] {
                best = i;
            }
        }
        best
    }

    /// Total belief mass of the states where `mask` is true,
    /// $\sum_x b(x) \mathbf{1}\lbrace \text{mask}(x) \rbrace$.
    ///
    /// Errors with [`DiscreteBeliefError::StateCountMismatch`] when the mask
    /// has the wrong length.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::DiscreteBelief;
    /// let b = DiscreteBelief::try_from_weights(vec![1.0, 2.0, 1.0])?;
    /// assert_relative_eq!(b.try_mass_where(&[false, true, true])?, 0.75, epsilon = 1e-15);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_mass_where(&self, mask: &[bool]) -> Result<f64> {
        if mask.len() != self.probs.len() {
            return Err(DiscreteBeliefError::StateCountMismatch {
                what: "mask",
                expected: self.probs.len(),
                found: mask.len(),
            });
        }
        Ok(self
            .probs
            .iter()
            .zip(mask)
            .filter(|(_, m)| **m)
            .map(|(p, _)| p)
            .sum())
    }

    /// Marginal along one axis of a row-major nD grid with extents `dims`
    /// (the last axis varies fastest).
    ///
    /// Errors with [`DiscreteBeliefError::Shape`] when the extents do not
    /// multiply to the number of states or `axis` is out of range.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::DiscreteBelief;
    /// // 2 × 3 grid, row-major.
    /// let b = DiscreteBelief::try_from_weights(vec![1.0, 0.0, 1.0, 0.0, 2.0, 0.0])?;
    /// let rows = b.try_marginal(&[2, 3], 0)?;
    /// let cols = b.try_marginal(&[2, 3], 1)?;
    /// assert_relative_eq!(rows.probabilities()[0], 0.5, epsilon = 1e-15);
    /// assert_relative_eq!(cols.probabilities()[1], 0.5, epsilon = 1e-15);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_marginal(&self, dims: &[usize], axis: usize) -> Result<Self> {
        let total: Option<usize> = dims.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d));
        if total != Some(self.probs.len()) {
            return Err(DiscreteBeliefError::Shape {
                detail: format!(
                    "grid extents {dims:?} do not multiply to the belief's {} states",
                    self.probs.len()
                ),
            });
        }
        let Some(&extent) = dims.get(axis) else {
            return Err(DiscreteBeliefError::Shape {
                detail: format!("axis {axis} is out of range for a {}-D grid", dims.len()),
            });
        };
        let stride: usize = dims[axis + 1..].iter().product();
        let mut marginal = vec![0.0; extent];
        for (flat, &p) in self.probs.iter().enumerate() {
            marginal[(flat / stride) % extent] += p;
        }
        Self::try_from_weights(marginal)
    }

    pub(crate) fn check_table(&self, table: &LikelihoodTable) -> Result<()> {
        if table.num_states() != self.probs.len() {
            return Err(DiscreteBeliefError::StateCountMismatch {
                what: "likelihood table",
                expected: self.probs.len(),
                found: table.num_states(),
            });
        }
        Ok(())
    }

    /// The update of [`DiscreteBelief::try_update`], with the evidence as a
    /// [`Scaled`] number.
    fn try_update_scaled(&mut self, table: &LikelihoodTable, outcome: usize) -> Result<Scaled> {
        self.check_table(table)?;
        let row = table.try_outcome_row(outcome)?;
        let factors = table.factor_rows(outcome);
        if factors.is_empty() {
            self.update_with_rows(row, &[row], outcome)
        } else {
            self.update_with_rows(row, &factors, outcome)
        }
    }

    /// Multiply by a validated likelihood row `row` (entries in `[0, 1]`,
    /// right length) and renormalise; see [`DiscreteBelief::try_update`].
    /// `factors` are rows whose elementwise product is `row` in exact
    /// arithmetic (`[row]` itself for a plain table); the rescaled path
    /// multiplies them, so it does not inherit underflow from `row`.
    ///
    /// Fast path: the plain products, when their sum is at least
    /// [`DIRECT_MIN_EVIDENCE`]. Otherwise every non-zero product
    /// $b(x) \prod_i l_i(x)$ is formed as $m_x 2^{e_x}$ without underflow,
    /// and the posterior is $m_x 2^{e_x - E} / \sum_y m_y 2^{e_y - E}$ with
    /// $E = \max_x e_x$: the largest term is at least 1, so the sum cannot
    /// vanish, and the scaling by $2^{-E}$ is exact.
    fn update_with_rows(
        &mut self,
        row: &[f64],
        factors: &[&[f64]],
        outcome: usize,
    ) -> Result<Scaled> {
        let direct: f64 = row.iter().zip(&self.probs).map(|(&l, &b)| l * b).sum();
        if direct >= DIRECT_MIN_EVIDENCE {
            let inv = 1.0 / direct;
            for (b, &l) in self.probs.iter_mut().zip(row) {
                *b = *b * l * inv;
            }
            return Scaled::new(direct).ok_or(DiscreteBeliefError::ZeroEvidence { outcome });
        }
        // `None` exactly when the belief or one of the factors is zero.
        let product = |x: usize, b: f64| -> Option<Scaled> {
            factors
                .iter()
                .try_fold(Scaled::new(b)?, |p, r| Some(p.mul(Scaled::new(r[x])?)))
        };
        let max_exp2 = self
            .probs
            .iter()
            .enumerate()
            .filter_map(|(x, &b)| product(x, b))
            .map(Scaled::exp2)
            .max();
        let Some(max_exp2) = max_exp2 else {
            return Err(DiscreteBeliefError::ZeroEvidence { outcome });
        };
        let mut sum = 0.0;
        for (x, b) in self.probs.iter_mut().enumerate() {
            *b = product(x, *b).map_or(0.0, |p| p.to_f64_times_pow2(-max_exp2));
            sum += *b;
        }
        // sum >= 1 (the largest term's mantissa), so `inv` is finite.
        let inv = 1.0 / sum;
        self.probs.iter_mut().for_each(|b| *b *= inv);
        let scaled_sum = Scaled::new(sum).ok_or(DiscreteBeliefError::ZeroEvidence { outcome })?;
        Ok(scaled_sum.mul_pow2(max_exp2))
    }
}

/// $-\sum p \log p$ over the positive entries of `probs`.
pub(crate) fn entropy_of(probs: &[f64]) -> f64 {
    let mut h = 0.0;
    for &p in probs {
        if p > 0.0 {
            h -= p * p.ln();
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn tiny_evidence_is_rescaled_not_lost() {
        // Likelihood 1e-300 and 3e-300: the products with b = 0.5 would still
        // be representable, but 1e-310 level rows would not; use the rescale
        // path and check the exact posterior 1/4, 3/4.
        let table =
            LikelihoodTable::try_new(2, 2, vec![1.0 - 1e-310, 1.0 - 3e-310, 1e-310, 3e-310])
                .unwrap();
        let mut b = DiscreteBelief::uniform(2).unwrap();
        let ev = b.try_update(&table, 1).unwrap();
        assert_relative_eq!(b.probabilities()[0], 0.25, max_relative = 1e-12);
        assert_relative_eq!(b.probabilities()[1], 0.75, max_relative = 1e-12);
        assert_relative_eq!(ev, 2e-310, max_relative = 1e-6);
    }

    #[test]
    fn direct_and_rescaled_paths_agree_at_the_switch() {
        // Evidence just above and just below DIRECT_MIN_EVIDENCE: l = [t, 3t]
        // on a uniform prior gives 1/4, 3/4 and evidence 2t either way.
        for t in [DIRECT_MIN_EVIDENCE, 0.499 * DIRECT_MIN_EVIDENCE] {
            let table =
                LikelihoodTable::try_new(2, 2, vec![1.0 - t, 1.0 - 3.0 * t, t, 3.0 * t]).unwrap();
            let mut b = DiscreteBelief::uniform(2).unwrap();
            let ev = b.try_update(&table, 1).unwrap();
            assert_relative_eq!(b.probabilities()[0], 0.25, max_relative = 1e-15);
            assert_relative_eq!(b.probabilities()[1], 0.75, max_relative = 1e-15);
            assert_relative_eq!(ev, 2.0 * t, max_relative = 1e-15);
        }
    }

    #[test]
    fn weights_near_overflow_normalise() {
        let b = DiscreteBelief::try_from_weights(vec![f64::MAX, f64::MAX]).unwrap();
        assert_relative_eq!(b.probabilities()[0], 0.5);
    }
}
