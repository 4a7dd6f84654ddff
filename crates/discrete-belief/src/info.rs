//! Entropy, expected posterior entropy and mutual information of an action.
//!
//! Derivation: `docs/derivations/discrete-active-perception.md`, sections
//! "Expected posterior entropy" and "Two forms of the mutual information".

use crate::belief::{DiscreteBelief, entropy_of};
use crate::error::{DiscreteBeliefError, Result};
use crate::table::LikelihoodTable;

/// States per block in the mutual-information kernel: the per-state cross
/// entropies of one block live in a stack buffer of this size.
const BLOCK: usize = 256;

/// Tables with at most this many outcomes keep $\log p(z \mid a)$ on the
/// stack; larger ones allocate one small vector per evaluation.
const STACK_OUTCOMES: usize = 64;

/// The predictive outcome distribution $p(z \mid a) = \sum_x p(z \mid x, a) b(x)$.
///
/// Errors with [`DiscreteBeliefError::StateCountMismatch`].
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::{DiscreteBelief, LikelihoodTable, predictive_distribution};
/// let t = LikelihoodTable::try_new(2, 2, vec![0.1, 0.7, 0.9, 0.3])?;
/// let p = predictive_distribution(&DiscreteBelief::uniform(2)?, &t)?;
/// assert_relative_eq!(p[1], 0.6, epsilon = 1e-15);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn predictive_distribution(
    belief: &DiscreteBelief,
    table: &LikelihoodTable,
) -> Result<Vec<f64>> {
    belief.check_table(table)?;
    let b = belief.probabilities();
    Ok((0..table.num_outcomes())
        .map(|z| dot(row(table, z), b))
        .collect())
}

/// Expected posterior entropy
/// $\mathbb{E}_{z \mid a, b}[H(b^z)] = \sum_z p(z \mid a) H(b^z)$ in nats,
/// computed from its definition: every posterior $b^z$ is formed (without
/// allocating) and its entropy taken. Outcomes with $p(z \mid a) = 0$ cannot
/// occur and are skipped.
///
/// Errors with [`DiscreteBeliefError::StateCountMismatch`].
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::{DiscreteBelief, LikelihoodTable, expected_posterior_entropy_nats};
/// // A perfect sensor on two equally likely states leaves no uncertainty.
/// let t = LikelihoodTable::try_new(2, 2, vec![1.0, 0.0, 0.0, 1.0])?;
/// let b = DiscreteBelief::uniform(2)?;
/// assert_relative_eq!(expected_posterior_entropy_nats(&b, &t)?, 0.0);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn expected_posterior_entropy_nats(
    belief: &DiscreteBelief,
    table: &LikelihoodTable,
) -> Result<f64> {
    belief.check_table(table)?;
    let b = belief.probabilities();
    let mut expected = 0.0;
    for z in 0..table.num_outcomes() {
        let r = row(table, z);
        let p_z = dot(r, b);
        if p_z <= 0.0 {
            continue;
        }
        let mut h_z = 0.0;
        for (&l, &bx) in r.iter().zip(b) {
            let post = l * bx / p_z;
            if post > 0.0 {
                h_z -= post * post.ln();
            }
        }
        expected += p_z * h_z;
    }
    Ok(expected)
}

/// Information gain as entropy reduction, $H(b) - \mathbb{E}_{z \mid a, b}[H(b^z)]$,
/// in nats: the lesson's definition, via
/// [`expected_posterior_entropy_nats`].
///
/// Returned exactly as computed (it may be a few ulps below zero for a
/// useless action); selection uses [`mutual_information_nats`], which is
/// the same quantity in a form that is non-negative by construction and
/// much cheaper. The two are tested equal.
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::{DiscreteBelief, LikelihoodTable, entropy_reduction_nats,
///     mutual_information_nats};
/// let t = LikelihoodTable::try_new(2, 3, vec![0.9, 0.5, 0.2, 0.1, 0.5, 0.8])?;
/// let b = DiscreteBelief::try_from_weights(vec![0.2, 0.3, 0.5])?;
/// assert_relative_eq!(entropy_reduction_nats(&b, &t)?, mutual_information_nats(&b, &t)?,
///     epsilon = 1e-14);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn entropy_reduction_nats(belief: &DiscreteBelief, table: &LikelihoodTable) -> Result<f64> {
    Ok(belief.entropy_nats() - expected_posterior_entropy_nats(belief, table)?)
}

/// Mutual information $I(X; Z \mid a)$ in nats, in the joint-sum form
///
/// $$
/// I(X; Z \mid a) = \sum_{x, z} p(x, z \mid a) \log \frac{p(z \mid x, a)}{p(z \mid a)}, \quad p(x, z \mid a) = p(z \mid x, a) b(x),
/// $$
///
/// grouped per state as $\sum_x b(x) D_x$ with
/// $D_x = \sum_z p(z \mid x, a) \log (p(z \mid x, a) / p(z \mid a)) \ge 0$
/// (a Kullback–Leibler divergence, Gibbs' inequality). Each $D_x$ is
/// computed as cross-entropy minus the precomputed entropy $h_a(x)$ and
/// floored at zero before weighting, so the result is a sum of
/// non-negative terms: $I \ge 0$ holds exactly, with no global clamp. (The
/// floor only acts where $D_x$ is within rounding of zero.)
///
/// Cost: $K + 2$ multiply-adds per state, no logarithm per state, no
/// allocation for $K \le 64$ outcomes. Outcomes with $p(z \mid a) = 0$ are
/// skipped.
///
/// Errors with [`DiscreteBeliefError::StateCountMismatch`].
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::{DiscreteBelief, LikelihoodTable, mutual_information_nats};
/// // A perfect binary sensor on two equally likely states: I = log 2.
/// let t = LikelihoodTable::try_new(2, 2, vec![1.0, 0.0, 0.0, 1.0])?;
/// let b = DiscreteBelief::uniform(2)?;
/// assert_relative_eq!(mutual_information_nats(&b, &t)?, 2f64.ln(), epsilon = 1e-15);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn mutual_information_nats(belief: &DiscreteBelief, table: &LikelihoodTable) -> Result<f64> {
    belief.check_table(table)?;
    Ok(mutual_information_unchecked(belief.probabilities(), table))
}

/// [`mutual_information_nats`] for a belief slice already known to match the table.
pub(crate) fn mutual_information_unchecked(b: &[f64], table: &LikelihoodTable) -> f64 {
    let k = table.num_outcomes();
    let mut stack = [0.0_f64; STACK_OUTCOMES];
    let mut heap = Vec::new();
    let neg_log_p: &mut [f64] = if k <= STACK_OUTCOMES {
        &mut stack[..k]
    } else {
        heap.resize(k, 0.0);
        &mut heap
    };
    for (z, nl) in neg_log_p.iter_mut().enumerate() {
        let p_z = dot(row(table, z), b);
        // p(z | a) = 0: every supported state has p(z | x, a) = 0, so the
        // outcome contributes nothing; 0 here avoids 0 · ∞.
        *nl = if p_z > 0.0 { -p_z.ln() } else { 0.0 };
    }
    let n = table.num_states();
    let h = table.conditional_entropy_nats();
    let probs = table.as_slice();
    let mut cross = [0.0_f64; BLOCK];
    let mut acc = [0.0_f64; 4];
    let mut start = 0;
    while start < n {
        let len = BLOCK.min(n - start);
        let cross = &mut cross[..len];
        cross.iter_mut().for_each(|c| *c = 0.0);
        for (z, &nl) in neg_log_p.iter().enumerate() {
            if nl == 0.0 {
                continue;
            }
            let r = &probs[z * n + start..z * n + start + len];
            for (c, &l) in cross.iter_mut().zip(r) {
                *c += l * nl;
            }
        }
        let bb = &b[start..start + len];
        let hh = &h[start..start + len];
        let mut i = 0;
        while i + 4 <= len {
            for lane in 0..4 {
                let d = (cross[i + lane] - hh[i + lane]).max(0.0);
                acc[lane] += bb[i + lane] * d;
            }
            i += 4;
        }
        while i < len {
            acc[0] += bb[i] * (cross[i] - hh[i]).max(0.0);
            i += 1;
        }
        start += len;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// Binary entropy $-p \log p - (1 - p) \log (1 - p)$ in nats ($0 \log 0 = 0$).
///
/// Errors with [`DiscreteBeliefError::InvalidParameter`] unless $p \in [0, 1]$.
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::binary_entropy_nats;
/// assert_relative_eq!(binary_entropy_nats(0.5)?, 2f64.ln());
/// assert_eq!(binary_entropy_nats(1.0)?, 0.0);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn binary_entropy_nats(p: f64) -> Result<f64> {
    check_unit("p", p)?;
    Ok(entropy_of(&[p, 1.0 - p]))
}

/// The lesson's Problem 2 in closed form: for two states with prior
/// $b_1 = b(x_1)$ and a binary sensor with $p(z = 1 \mid x_i, a) = \alpha_i$,
///
/// $$
/// \mathbb{E}[H(b')] = p(z = 1) H_1 + p(z = 0) H_0,
/// $$
///
/// with $p(z = 1) = \alpha_1 b_1 + \alpha_2 (1 - b_1)$,
/// $H_1 = h(\alpha_1 b_1 / p(z = 1))$,
/// $H_0 = h((1 - \alpha_1) b_1 / p(z = 0))$ and $h$ the binary entropy.
/// Outcomes of zero probability are skipped.
///
/// Errors with [`DiscreteBeliefError::InvalidParameter`] unless all three
/// arguments lie in $[0, 1]$.
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::binary_expected_posterior_entropy_nats;
/// // A sensor that cannot tell the states apart leaves the prior entropy.
/// let h = binary_expected_posterior_entropy_nats(0.5, 0.3, 0.3)?;
/// assert_relative_eq!(h, 2f64.ln(), epsilon = 1e-15);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn binary_expected_posterior_entropy_nats(b1: f64, alpha1: f64, alpha2: f64) -> Result<f64> {
    check_unit("b1", b1)?;
    check_unit("alpha1", alpha1)?;
    check_unit("alpha2", alpha2)?;
    let b2 = 1.0 - b1;
    let p1 = alpha1 * b1 + alpha2 * b2;
    let p0 = (1.0 - alpha1) * b1 + (1.0 - alpha2) * b2;
    let mut expected = 0.0;
    if p1 > 0.0 {
        expected += p1 * binary_entropy_nats((alpha1 * b1 / p1).min(1.0))?;
    }
    if p0 > 0.0 {
        expected += p0 * binary_entropy_nats(((1.0 - alpha1) * b1 / p0).min(1.0))?;
    }
    Ok(expected)
}

fn check_unit(name: &'static str, value: f64) -> Result<f64> {
    if (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(DiscreteBeliefError::InvalidParameter {
            name,
            value,
            requirement: "must lie in [0, 1]",
        })
    }
}

fn row(table: &LikelihoodTable, z: usize) -> &[f64] {
    let n = table.num_states();
    &table.as_slice()[z * n..(z + 1) * n]
}

/// Dot product with four independent accumulators (lets the compiler keep
/// several vector lanes busy; the summation order is fixed, so results are
/// deterministic).
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0_f64; 4];
    let ca = a.chunks_exact(4);
    let cb = b.chunks_exact(4);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for lane in 0..4 {
            acc[lane] += x[lane] * y[lane];
        }
    }
    for (x, y) in ra.iter().zip(rb) {
        acc[0] += x * y;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn dot_matches_naive_sum() {
        let a: Vec<f64> = (0..37).map(|i| (i as f64).sin()).collect();
        let b: Vec<f64> = (0..37).map(|i| (i as f64 * 0.3).cos()).collect();
        let naive: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        assert_relative_eq!(dot(&a, &b), naive, epsilon = 1e-13);
    }

    #[test]
    fn mi_kernel_crosses_block_boundaries() {
        // 3 outcomes, BLOCK + 7 states: compare with a plain double loop.
        let n = BLOCK + 7;
        let t = LikelihoodTable::try_from_fn(3, n, |x, out| {
            let u = x as f64 / n as f64;
            out[0] = 0.2 + 0.6 * u;
            out[1] = 0.5 * (1.0 - out[0]);
            out[2] = 1.0 - out[0] - out[1];
        })
        .unwrap();
        let b = DiscreteBelief::try_from_weights((0..n).map(|x| 1.0 + (x % 5) as f64).collect())
            .unwrap();
        let p = predictive_distribution(&b, &t).unwrap();
        let mut naive = 0.0;
        for x in 0..n {
            for (z, &pz) in p.iter().enumerate() {
                let l = t.likelihood(z, x).unwrap();
                naive += l * b.probabilities()[x] * (l / pz).ln();
            }
        }
        assert_relative_eq!(
            mutual_information_unchecked(b.probabilities(), &t),
            naive,
            epsilon = 1e-14
        );
    }
}
