//! Tactile boundary search: the posterior-median probe rule.
//!
//! Derivation: `docs/derivations/discrete-active-perception.md`, section
//! "Why the median probe is optimal without noise".

use crate::belief::DiscreteBelief;
use crate::error::{DiscreteBeliefError, Result};
use crate::select::argmax_with_tie_rule;

fn check_ascending(what: &'static str, xs: &[f64]) -> Result<()> {
    for (i, &x) in xs.iter().enumerate() {
        if !x.is_finite() {
            return Err(DiscreteBeliefError::InvalidParameter {
                name: what,
                value: x,
                requirement: "entries must be finite",
            });
        }
        if i > 0 && x <= xs[i - 1] {
            return Err(DiscreteBeliefError::NotSorted { what, index: i });
        }
    }
    Ok(())
}

/// Mass of the belief at or left of each probe,
/// $F(s_k) = \sum_x b(x) \mathbf{1}\lbrace s^\star_x \le s_k \rbrace$: the
/// probability of **no** contact, $z = 0$, under the noiseless step model
/// $z = \mathbf{1}\lbrace s < s^\star \rbrace$.
///
/// `states` are the boundary positions of the belief's states and `probes`
/// the candidate probe positions, both strictly ascending.
///
/// Errors: [`DiscreteBeliefError::StateCountMismatch`],
/// [`DiscreteBeliefError::NotSorted`], [`DiscreteBeliefError::InvalidParameter`]
/// (non-finite position).
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::{DiscreteBelief, cell_centres, interior_edges, mass_left_of_probes};
/// let b = DiscreteBelief::uniform(4)?;
/// let f = mass_left_of_probes(&b, &cell_centres(0.0, 1.0, 4)?, &interior_edges(0.0, 1.0, 4)?)?;
/// assert_relative_eq!(f[1], 0.5);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn mass_left_of_probes(
    belief: &DiscreteBelief,
    states: &[f64],
    probes: &[f64],
) -> Result<Vec<f64>> {
    if states.len() != belief.num_states() {
        return Err(DiscreteBeliefError::StateCountMismatch {
            what: "state positions",
            expected: belief.num_states(),
            found: states.len(),
        });
    }
    check_ascending("states", states)?;
    check_ascending("probes", probes)?;
    let b = belief.probabilities();
    let mut out = Vec::with_capacity(probes.len());
    let mut x = 0;
    let mut cum = 0.0;
    for &s in probes {
        while x < states.len() && states[x] <= s {
            cum += b[x];
            x += 1;
        }
        out.push(cum);
    }
    Ok(out)
}

/// The posterior-median probe: the index of the probe whose no-contact mass
/// $F(s_k)$ is closest to $1/2$, i.e. the probe that splits the belief most
/// evenly (lowest index among ties, by
/// [`argmax_with_tie_rule`](crate::argmax_with_tie_rule)).
///
/// Under the noiseless step model this is also the most informative probe:
/// the outcome is a deterministic function of the state, so
/// $I = h(F(s_k))$ (binary entropy), largest when $F(s_k)$ is nearest $1/2$.
/// With a uniform belief on $2^m$ cells and probes on the cell edges, every
/// median probe halves the support and lowers the entropy by exactly $\log 2$.
///
/// Errors as [`mass_left_of_probes`], plus
/// [`DiscreteBeliefError::EmptyCandidates`] for no probes.
///
/// ```
/// use discrete_belief::{DiscreteBelief, cell_centres, interior_edges, median_probe};
/// let states = cell_centres(0.0, 1.0, 8)?;
/// let probes = interior_edges(0.0, 1.0, 8)?;
/// // Uniform: the middle edge, s = 0.5.
/// assert_eq!(median_probe(&DiscreteBelief::uniform(8)?, &states, &probes)?, 3);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn median_probe(belief: &DiscreteBelief, states: &[f64], probes: &[f64]) -> Result<usize> {
    if probes.is_empty() {
        return Err(DiscreteBeliefError::EmptyCandidates);
    }
    let left = mass_left_of_probes(belief, states, probes)?;
    let closeness: Vec<f64> = left.iter().map(|f| -(f - 0.5).abs()).collect();
    argmax_with_tie_rule(&closeness)
}
