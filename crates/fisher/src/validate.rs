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

/// Relative tolerance for positive semidefiniteness of an information matrix $J$ ($n \times n$):
/// $J$ is accepted when $\lambda_{\min}(J) > -\tau_{\mathrm{psd}} \cdot s$ with
/// $s = n \cdot \max_{kl} |J_{kl}|$, an upper bound on the spectral radius.
///
/// Tested exactly, without an eigen-decomposition, as "the Cholesky factorisation of
/// $J + \tau_{\mathrm{psd}} s I$ succeeds". Rounding in a summed $J$ produces negative eigenvalues
/// of order $10^{-13} s$; the same four orders of margin as [`SYMMETRY_REL_TOL`].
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

/// The shift $\tau_{\mathrm{psd}} n \max|a|$ used by the PSD test, and whether a test is needed at
/// all (a zero matrix is PSD).
pub(crate) fn psd_shift(n: usize, max_abs: f64) -> f64 {
    PSD_REL_TOL * (n as f64) * max_abs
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
