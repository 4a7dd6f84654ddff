//! State and action grids: periodic angle grids, cell centres and edges on
//! an interval, and row-major products for nD grids.

use crate::error::{DiscreteBeliefError, Result};

fn check_interval(lo: f64, hi: f64, n: usize) -> Result<f64> {
    if n == 0 {
        return Err(DiscreteBeliefError::EmptyStateSet);
    }
    if !lo.is_finite() {
        return Err(DiscreteBeliefError::InvalidParameter {
            name: "lo",
            value: lo,
            requirement: "must be finite",
        });
    }
    if !hi.is_finite() || hi <= lo {
        return Err(DiscreteBeliefError::InvalidParameter {
            name: "hi",
            value: hi,
            requirement: "must be finite and larger than lo",
        });
    }
    Ok((hi - lo) / n as f64)
}

/// `n` equally spaced points on $[lo, hi)$ **without** the endpoint:
/// $x_i = lo + i (hi - lo)/n$ (evaluated as `i as f64 * step + lo`, the
/// same arithmetic as NumPy's `linspace(lo, hi, n, endpoint=False)`).
///
/// The lesson's angle grid is `periodic_grid(-π, π, 360)` and its views
/// `periodic_grid(-π, π, 12)`.
///
/// Errors: [`DiscreteBeliefError::EmptyStateSet`] for `n == 0`,
/// [`DiscreteBeliefError::InvalidParameter`] unless $lo < hi$, both finite.
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::periodic_grid;
/// let g = periodic_grid(0.0, 1.0, 4)?;
/// assert_relative_eq!(g[3], 0.75);
/// assert_eq!(g.len(), 4);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn periodic_grid(lo: f64, hi: f64, n: usize) -> Result<Vec<f64>> {
    let step = check_interval(lo, hi, n)?;
    Ok((0..n).map(|i| i as f64 * step + lo).collect())
}

/// Centres of `n` equal cells partitioning $[lo, hi]$:
/// $lo + (i + 1/2)(hi - lo)/n$. The tactile boundary states.
///
/// Errors as [`periodic_grid`].
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::cell_centres;
/// let c = cell_centres(0.0, 1.0, 4)?;
/// assert_relative_eq!(c[0], 0.125);
/// assert_relative_eq!(c[3], 0.875);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn cell_centres(lo: f64, hi: f64, n: usize) -> Result<Vec<f64>> {
    let step = check_interval(lo, hi, n)?;
    Ok((0..n).map(|i| (i as f64 + 0.5) * step + lo).collect())
}

/// The `n − 1` interior edges between `n` equal cells on $[lo, hi]$:
/// $lo + k (hi - lo)/n$ for $k = 1, \dots, n - 1$. The tactile probe
/// positions: a probe on an edge never coincides with a cell centre, so the
/// noiseless step model splits the cells exactly.
///
/// Errors as [`periodic_grid`].
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::interior_edges;
/// let e = interior_edges(0.0, 1.0, 4)?;
/// assert_eq!(e.len(), 3);
/// assert_relative_eq!(e[1], 0.5);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn interior_edges(lo: f64, hi: f64, n: usize) -> Result<Vec<f64>> {
    let step = check_interval(lo, hi, n)?;
    Ok((1..n).map(|k| k as f64 * step + lo).collect())
}

/// The states of a 2-D product grid in row-major order: index
/// $i \cdot \vert b \vert + j$ holds $[a_i, b_j]$. Use with
/// [`DiscreteBelief::try_marginal`](crate::DiscreteBelief::try_marginal)
/// and dims `[a.len(), b.len()]`.
///
/// ```
/// use discrete_belief::product_grid_2d;
/// let s = product_grid_2d(&[0.0, 1.0], &[10.0, 20.0, 30.0]);
/// assert_eq!(s.len(), 6);
/// assert_eq!(s[4], [1.0, 20.0]);
/// ```
pub fn product_grid_2d(a: &[f64], b: &[f64]) -> Vec<[f64; 2]> {
    a.iter()
        .flat_map(|&x| b.iter().map(move |&y| [x, y]))
        .collect()
}
