//! Input checks shared by the fixed-size and the dynamic paths.
//!
//! The checks read a matrix through an accessor closure so that nalgebra and faer matrices share
//! one implementation.

use crate::FisherError;

/// Relative tolerance for symmetry: a square matrix $A$ is accepted as symmetric when
/// $|a_{ij} - a_{ji}| \le \tau_{\mathrm{sym}} \cdot \max_{kl} |a_{kl}|$ for all $i, j$.
///
/// An information matrix summed from $10^4$ outer products in `f64` is symmetric to about
/// $10^{-13}$ relative; $10^{-9}$ leaves four orders of margin and still rejects a matrix that was
/// assembled wrongly (a transposed block, a missing mirror).
pub const SYMMETRY_REL_TOL: f64 = 1e-9;

/// Relative tolerance for positive semidefiniteness of an information matrix $J$ ($n \times n$,
/// and of the possibly singular prior of
/// [`measurement_space_gain_nats`](crate::measurement_space_gain_nats)), applied to its
/// **correlation matrix**, so that the verdict does not depend on units.
///
/// $J$ is accepted when
/// 1. every diagonal entry is $\ge 0$ (a negative one is [`FisherError::NegativeDiagonal`]),
/// 2. every row whose diagonal entry is 0 is zero ([`FisherError::ZeroDiagonalCoupling`]
///    otherwise), and
/// 3. the Jacobi-scaled matrix $C = D^{-1/2} J D^{-1/2}$, $D = \mathrm{diag}(J)$ (zero rows left
///    zero), has $\lambda_{\min}(C) > -\tau_{\mathrm{psd}}\, n$.
///
/// $C$ has unit diagonal, so $n$ bounds its spectral radius. Rescaling axes (metres to
/// millimetres: $J \to W J W$ with $W$ diagonal and positive) leaves $C$, and so the verdict,
/// unchanged; a margin relative to the largest entry of $J$ instead would hide an indefinite
/// block of small entries (the rotation block next to 1e12 m⁻² of translation information).
///
/// Step 3 is tested exactly, without an eigen-decomposition, as "the Cholesky factorisation of
/// $C + \tau_{\mathrm{psd}} n I$ succeeds". Rounding in a summed $J = \sum g g^\top$ perturbs
/// entry $J_{ij}$ by at most about $m \epsilon \sqrt{J_{ii} J_{jj}}$ ($m$ terms), i.e. $C$ by
/// $m\epsilon$: of order $10^{-13}$ for $10^3$ terms, four orders below the margin, as for
/// [`SYMMETRY_REL_TOL`].
pub const PSD_REL_TOL: f64 = 1e-9;

/// First non-finite entry, as an error.
pub(crate) fn check_finite(
    matrix: &'static str,
    rows: usize,
    cols: usize,
    get: impl Fn(usize, usize) -> f64,
) -> Result<(), FisherError> {
    for col in 0..cols {
        for row in 0..rows {
            let value = get(row, col);
            if !value.is_finite() {
                return Err(FisherError::NonFinite {
                    matrix,
                    row,
                    col,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// Checks symmetry of an `n x n` matrix with finite entries; returns `max |a_ij|`.
pub(crate) fn check_symmetric(
    matrix: &'static str,
    n: usize,
    get: impl Fn(usize, usize) -> f64,
) -> Result<f64, FisherError> {
    let mut max_abs = 0.0_f64;
    for col in 0..n {
        for row in 0..n {
            max_abs = max_abs.max(get(row, col).abs());
        }
    }
    let tolerance = SYMMETRY_REL_TOL * max_abs;
    let mut worst = (0.0_f64, 0, 0);
    for col in 0..n {
        for row in (col + 1)..n {
            let asymmetry = (get(row, col) - get(col, row)).abs();
            if asymmetry > worst.0 {
                worst = (asymmetry, row, col);
            }
        }
    }
    if worst.0 > tolerance {
        return Err(FisherError::NotSymmetric {
            matrix,
            row: worst.1,
            col: worst.2,
            asymmetry: worst.0,
            tolerance,
        });
    }
    Ok(max_abs)
}

/// Checks shape, finiteness and symmetry of a dynamic square matrix; returns `max |a_ij|`.
pub(crate) fn check_square_symmetric(
    matrix: &'static str,
    n: usize,
    rows: usize,
    cols: usize,
    get: impl Fn(usize, usize) -> f64 + Copy,
) -> Result<f64, FisherError> {
    if rows != n || cols != n {
        return Err(FisherError::DimensionMismatch {
            matrix,
            expected_rows: n,
            expected_cols: n,
            rows,
            cols,
        });
    }
    check_finite(matrix, rows, cols, get)?;
    check_symmetric(matrix, n, get)
}

/// The diagonal shift $\tau_{\mathrm{psd}} n$ of the PSD test on the correlation matrix.
pub(crate) fn psd_shift(n: usize) -> f64 {
    PSD_REL_TOL * (n as f64)
}

/// Steps 1 and 2 of the PSD test ([`PSD_REL_TOL`]) on a symmetric `n x n` matrix with finite
/// entries: writes $\sqrt{a_{ii}}$ (0 for a zero row) into `roots[..n]`.
pub(crate) fn psd_diagonal_roots(
    matrix: &'static str,
    n: usize,
    get: impl Fn(usize, usize) -> f64,
    roots: &mut [f64],
) -> Result<(), FisherError> {
    for (index, root) in roots.iter_mut().enumerate().take(n) {
        let value = get(index, index);
        if value < 0.0 {
            return Err(FisherError::NegativeDiagonal {
                matrix,
                index,
                value,
            });
        }
        *root = value.sqrt();
    }
    for (index, &root) in roots.iter().enumerate().take(n) {
        if root == 0.0 {
            for col in (0..n).filter(|&col| col != index) {
                let value = get(index, col);
                if value != 0.0 {
                    return Err(FisherError::ZeroDiagonalCoupling {
                        matrix,
                        index,
                        col,
                        value,
                    });
                }
            }
        }
    }
    Ok(())
}

/// Entry `(r, c)` of the Jacobi-scaled matrix $C = D^{-1/2} A D^{-1/2}$ plus `shift` on the
/// diagonal, from `a_rc` and the `roots` of [`psd_diagonal_roots`]: exactly symmetric if the
/// caller passes `a_rc` for `r >= c` (so that the same operations are done for both halves).
/// Divided one root at a time, which cannot overflow for a PSD matrix
/// ($|a_{rc}| \le \sqrt{a_{rr} a_{cc}}$).
#[inline]
pub(crate) fn shifted_correlation(r: usize, c: usize, a_rc: f64, roots: &[f64], shift: f64) -> f64 {
    let (hi, lo) = if r >= c { (r, c) } else { (c, r) };
    if hi == lo {
        // Unit diagonal, or 0 for a zero row; only the shift makes the latter positive.
        let unit = if roots[hi] == 0.0 { 0.0 } else { 1.0 };
        unit + shift
    } else if roots[hi] == 0.0 || roots[lo] == 0.0 {
        0.0
    } else {
        a_rc / roots[hi] / roots[lo]
    }
}

/// Checks that criterion weights are finite, strictly positive and `n` of them.
pub(crate) fn check_weights(
    criterion: &'static str,
    n: usize,
    weights: &[f64],
) -> Result<(), FisherError> {
    if weights.len() != n {
        return Err(FisherError::DimensionMismatch {
            matrix: "weights",
            expected_rows: n,
            expected_cols: 1,
            rows: weights.len(),
            cols: 1,
        });
    }
    for (index, &value) in weights.iter().enumerate() {
        if !(value.is_finite() && value > 0.0) {
            return Err(FisherError::InvalidWeight {
                criterion,
                index,
                value,
            });
        }
    }
    Ok(())
}
