//! Precomputed likelihood tables $p(z \mid x, a)$ for one action.
//!
//! A table is evaluated once per action (from an [`ObservationModel`] or from
//! raw numbers) and then used by every belief update and information-gain
//! evaluation, so the hot loops are plain dot products over contiguous rows:
//! no dynamic calls per cell.

use crate::error::{DiscreteBeliefError, Result};
use crate::model::ObservationModel;

/// How far $\sum_z p(z \mid x, a)$ may stray from one before a table is
/// rejected. Loose enough for likelihoods computed in floating point (for
/// example $\sigma(u)$ and $\sigma(-u)$, or products of two such), tight
/// enough that a table that passes behaves as a probability distribution to
/// far below the accuracy of any gain comparison.
pub const LIKELIHOOD_SUM_TOL: f64 = 1e-9;

/// The likelihoods $p(z \mid x, a)$ of one action, for every outcome $z$ and
/// every state $x$, stored outcome-major (one contiguous row per outcome).
///
/// Also stores, per state, the entropy of the outcome distribution
/// $h_a(x) = -\sum_z p(z \mid x, a) \log p(z \mid x, a)$ in nats, which does
/// not depend on the belief and is what makes mutual information a pair of
/// dot products.
///
/// Invariants (checked on construction): at least one outcome and one state,
/// every entry in $[0, 1]$, and $\vert \sum_z p(z \mid x, a) - 1 \vert \le$
/// [`LIKELIHOOD_SUM_TOL`] for every state.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::LikelihoodTable;
///
/// // Rows are outcomes: row 0 is p(z=0 | x), row 1 is p(z=1 | x).
/// let t = LikelihoodTable::try_new(2, 3, vec![0.9, 0.5, 0.2, 0.1, 0.5, 0.8])?;
/// assert_relative_eq!(t.likelihood(1, 2).unwrap(), 0.8);
/// assert_relative_eq!(t.conditional_entropy_nats()[1], 2f64.ln(), epsilon = 1e-15);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LikelihoodTable {
    num_outcomes: usize,
    num_states: usize,
    /// `probs[z * num_states + x] = p(z | x, a)`.
    probs: Vec<f64>,
    /// `h[x] = -Σ_z p log p`.
    cond_entropy_nats: Vec<f64>,
    /// For a table made by [`LikelihoodTable::try_product`]: the plain
    /// tables whose product it is, the slowest-varying outcome first; empty
    /// otherwise. Bayes' update multiplies their rows, so that a joint
    /// likelihood below the smallest float is not lost to underflow in
    /// `probs`.
    factors: Vec<LikelihoodTable>,
}

impl LikelihoodTable {
    /// A table from a flat outcome-major array:
    /// `probs[z * num_states + x]` is $p(z \mid x, a)$.
    ///
    /// Errors: [`DiscreteBeliefError::NoOutcomes`],
    /// [`DiscreteBeliefError::EmptyStateSet`],
    /// [`DiscreteBeliefError::TableShape`] (wrong length),
    /// [`DiscreteBeliefError::InvalidLikelihood`] (entry not in $[0, 1]$, NaN),
    /// [`DiscreteBeliefError::LikelihoodNotNormalised`].
    ///
    /// ```
    /// use discrete_belief::{DiscreteBeliefError, LikelihoodTable};
    /// let bad = LikelihoodTable::try_new(2, 2, vec![0.5, 0.5, 0.5]);
    /// assert!(matches!(bad, Err(DiscreteBeliefError::TableShape { found: 3, .. })));
    /// let t = LikelihoodTable::try_new(1, 2, vec![1.0, 1.0])?;
    /// assert_eq!(t.num_outcomes(), 1);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_new(num_outcomes: usize, num_states: usize, probs: Vec<f64>) -> Result<Self> {
        if num_outcomes == 0 {
            return Err(DiscreteBeliefError::NoOutcomes);
        }
        if num_states == 0 {
            return Err(DiscreteBeliefError::EmptyStateSet);
        }
        if num_outcomes.checked_mul(num_states) != Some(probs.len()) {
            return Err(DiscreteBeliefError::TableShape {
                outcomes: num_outcomes,
                states: num_states,
                found: probs.len(),
            });
        }
        for (flat, &value) in probs.iter().enumerate() {
            if !(0.0..=1.0).contains(&value) {
                return Err(DiscreteBeliefError::InvalidLikelihood {
                    outcome: flat / num_states,
                    state: flat % num_states,
                    value,
                });
            }
        }
        let mut cond_entropy_nats = vec![0.0; num_states];
        for (x, h) in cond_entropy_nats.iter_mut().enumerate() {
            let mut sum = 0.0;
            let mut ent = 0.0;
            for z in 0..num_outcomes {
                let p = probs[z * num_states + x];
                sum += p;
                if p > 0.0 {
                    ent -= p * p.ln();
                }
            }
            if (sum - 1.0).abs() > LIKELIHOOD_SUM_TOL {
                return Err(DiscreteBeliefError::LikelihoodNotNormalised { state: x, sum });
            }
            *h = ent;
        }
        Ok(Self {
            num_outcomes,
            num_states,
            probs,
            cond_entropy_nats,
            factors: Vec::new(),
        })
    }

    /// A table filled state by state: `fill(x, out)` writes
    /// $p(z \mid x, a)$ for every outcome $z$ into `out` (length
    /// `num_outcomes`, zeroed before each call). Validated as in
    /// [`LikelihoodTable::try_new`].
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::LikelihoodTable;
    /// let t = LikelihoodTable::try_from_fn(2, 4, |x, out| {
    ///     out[1] = x as f64 / 4.0;
    ///     out[0] = 1.0 - out[1];
    /// })?;
    /// assert_relative_eq!(t.likelihood(1, 3).unwrap(), 0.75);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_from_fn(
        num_outcomes: usize,
        num_states: usize,
        mut fill: impl FnMut(usize, &mut [f64]),
    ) -> Result<Self> {
        if num_outcomes == 0 {
            return Err(DiscreteBeliefError::NoOutcomes);
        }
        let len = num_outcomes
            .checked_mul(num_states)
            .ok_or(DiscreteBeliefError::TableShape {
                outcomes: num_outcomes,
                states: num_states,
                found: 0,
            })?;
        let mut probs = vec![0.0; len];
        let mut column = vec![0.0; num_outcomes];
        for x in 0..num_states {
            column.iter_mut().for_each(|c| *c = 0.0);
            fill(x, &mut column);
            for (z, &p) in column.iter().enumerate() {
                probs[z * num_states + x] = p;
            }
        }
        Self::try_new(num_outcomes, num_states, probs)
    }

    /// The table of `model` for one `action` over the given `states`
    /// (state `x` of the belief is `states[x]`). The model is called once
    /// per state here and never again afterwards.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::{FeatureVisibleModel, LikelihoodTable, logistic};
    /// let model = FeatureVisibleModel::try_new(4.0)?;
    /// let t = LikelihoodTable::try_from_model(&model, &[0.0, 0.7], &0.0)?;
    /// assert_relative_eq!(t.likelihood(1, 0).unwrap(), logistic(4.0), epsilon = 1e-15);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_from_model<M: ObservationModel>(
        model: &M,
        states: &[M::State],
        action: &M::Action,
    ) -> Result<Self> {
        let num_outcomes = model.num_outcomes(action);
        if num_outcomes == 0 {
            return Err(DiscreteBeliefError::NoOutcomes);
        }
        if states.is_empty() {
            return Err(DiscreteBeliefError::EmptyStateSet);
        }
        Self::try_from_fn(num_outcomes, states.len(), |x, out| {
            model.fill_likelihoods(&states[x], action, out);
        })
    }

    /// The factorised joint table of two conditionally independent sensors
    /// over the same states,
    ///
    /// $$
    /// p(z_1, z_2 \mid x, a_1, a_2) = p(z_1 \mid x, a_1) p(z_2 \mid x, a_2),
    /// $$
    ///
    /// with joint outcome index $z = z_1 K_2 + z_2$ ($K_2$ =
    /// `other.num_outcomes()`); see [`split_joint_outcome`]. Derivation:
    /// `docs/derivations/discrete-active-perception.md`, section 6.
    ///
    /// The joint entries are the rounded products, so one below the smallest
    /// float (say $10^{-200} \cdot 10^{-200}$) is stored as 0 or a subnormal.
    /// The table also keeps its factors, and
    /// [`DiscreteBelief::try_update`](crate::DiscreteBelief::try_update)
    /// multiplies their rows instead when the evidence is that small: a joint
    /// update equals the two sequential updates, and fails with
    /// [`DiscreteBeliefError::ZeroEvidence`] only when they would.
    ///
    /// Errors with [`DiscreteBeliefError::StateCountMismatch`] when the two
    /// tables cover different numbers of states.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::LikelihoodTable;
    /// let vis = LikelihoodTable::try_new(2, 1, vec![0.25, 0.75])?;
    /// let tac = LikelihoodTable::try_new(2, 1, vec![0.1, 0.9])?;
    /// let joint = vis.try_product(&tac)?;
    /// assert_eq!(joint.num_outcomes(), 4);
    /// // z = 1 * 2 + 0: visual outcome 1, tactile outcome 0.
    /// assert_relative_eq!(joint.likelihood(2, 0).unwrap(), 0.075, epsilon = 1e-15);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_product(&self, other: &Self) -> Result<Self> {
        if other.num_states != self.num_states {
            return Err(DiscreteBeliefError::StateCountMismatch {
                what: "second likelihood table",
                expected: self.num_states,
                found: other.num_states,
            });
        }
        let n = self.num_states;
        let k2 = other.num_outcomes;
        let num_outcomes = self.num_outcomes.saturating_mul(k2);
        let len = num_outcomes
            .checked_mul(n)
            .ok_or(DiscreteBeliefError::TableShape {
                outcomes: num_outcomes,
                states: n,
                found: 0,
            })?;
        let mut probs = vec![0.0; len];
        for z1 in 0..self.num_outcomes {
            let r1 = &self.probs[z1 * n..(z1 + 1) * n];
            for z2 in 0..k2 {
                let r2 = &other.probs[z2 * n..(z2 + 1) * n];
                let out = &mut probs[(z1 * k2 + z2) * n..(z1 * k2 + z2 + 1) * n];
                for ((o, &a), &b) in out.iter_mut().zip(r1).zip(r2) {
                    *o = a * b;
                }
            }
        }
        let mut joint = Self::try_new(num_outcomes, n, probs)?;
        joint.factors = self.plain_factors();
        joint.factors.extend(other.plain_factors());
        Ok(joint)
    }

    /// The plain tables whose product this is (itself when not a product).
    fn plain_factors(&self) -> Vec<Self> {
        if self.factors.is_empty() {
            vec![self.clone()]
        } else {
            self.factors.clone()
        }
    }

    /// For a product table, the factor rows whose elementwise product is
    /// row `outcome` (validated by the caller); empty for a plain table.
    pub(crate) fn factor_rows(&self, outcome: usize) -> Vec<&[f64]> {
        let n = self.num_states;
        let mut rest = outcome;
        let mut rows = Vec::with_capacity(self.factors.len());
        // The last factor's outcome varies fastest.
        for f in self.factors.iter().rev() {
            let z = rest % f.num_outcomes;
            rest /= f.num_outcomes;
            rows.push(&f.probs[z * n..(z + 1) * n]);
        }
        rows
    }

    /// Number of outcomes $K$.
    ///
    /// ```
    /// use discrete_belief::LikelihoodTable;
    /// assert_eq!(LikelihoodTable::try_new(3, 1, vec![0.2, 0.3, 0.5])?.num_outcomes(), 3);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn num_outcomes(&self) -> usize {
        self.num_outcomes
    }

    /// Number of states $n$.
    ///
    /// ```
    /// use discrete_belief::LikelihoodTable;
    /// assert_eq!(LikelihoodTable::try_new(1, 5, vec![1.0; 5])?.num_states(), 5);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn num_states(&self) -> usize {
        self.num_states
    }

    /// $p(z \mid x, a)$, or `None` when `outcome` or `state` is out of range.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::LikelihoodTable;
    /// let t = LikelihoodTable::try_new(2, 1, vec![0.4, 0.6])?;
    /// assert_relative_eq!(t.likelihood(0, 0).unwrap(), 0.4);
    /// assert!(t.likelihood(2, 0).is_none());
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn likelihood(&self, outcome: usize, state: usize) -> Option<f64> {
        if outcome >= self.num_outcomes || state >= self.num_states {
            return None;
        }
        Some(self.probs[outcome * self.num_states + state])
    }

    /// The row $x \mapsto p(z \mid x, a)$ of one outcome.
    ///
    /// Errors with [`DiscreteBeliefError::OutcomeOutOfRange`].
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::LikelihoodTable;
    /// let t = LikelihoodTable::try_new(2, 2, vec![0.4, 0.1, 0.6, 0.9])?;
    /// assert_relative_eq!(t.try_outcome_row(1)?[1], 0.9);
    /// assert!(t.try_outcome_row(2).is_err());
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_outcome_row(&self, outcome: usize) -> Result<&[f64]> {
        if outcome >= self.num_outcomes {
            return Err(DiscreteBeliefError::OutcomeOutOfRange {
                outcome,
                num_outcomes: self.num_outcomes,
            });
        }
        let n = self.num_states;
        Ok(&self.probs[outcome * n..(outcome + 1) * n])
    }

    /// Per-state entropy of the outcome, $h_a(x) = -\sum_z p(z \mid x, a) \log p(z \mid x, a)$, nats.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::LikelihoodTable;
    /// let t = LikelihoodTable::try_new(2, 2, vec![1.0, 0.5, 0.0, 0.5])?;
    /// assert_eq!(t.conditional_entropy_nats()[0], 0.0);
    /// assert_relative_eq!(t.conditional_entropy_nats()[1], 2f64.ln(), epsilon = 1e-15);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn conditional_entropy_nats(&self) -> &[f64] {
        &self.cond_entropy_nats
    }

    /// All rows, outcome-major: entry `z * num_states + x` is $p(z \mid x, a)$.
    ///
    /// ```
    /// use discrete_belief::LikelihoodTable;
    /// let t = LikelihoodTable::try_new(2, 1, vec![0.4, 0.6])?;
    /// assert_eq!(t.as_slice(), &[0.4, 0.6]);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn as_slice(&self) -> &[f64] {
        &self.probs
    }
}

/// Split a joint outcome index of [`LikelihoodTable::try_product`] into
/// $(z_1, z_2)$, given the second sensor's number of outcomes $K_2$.
///
/// Errors with [`DiscreteBeliefError::InvalidParameter`] when $K_2 = 0$.
///
/// ```
/// use discrete_belief::split_joint_outcome;
/// assert_eq!(split_joint_outcome(5, 2)?, (2, 1));
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn split_joint_outcome(joint: usize, second_num_outcomes: usize) -> Result<(usize, usize)> {
    if second_num_outcomes == 0 {
        return Err(DiscreteBeliefError::InvalidParameter {
            name: "second_num_outcomes",
            value: 0.0,
            requirement: "must be at least 1",
        });
    }
    Ok((joint / second_num_outcomes, joint % second_num_outcomes))
}
