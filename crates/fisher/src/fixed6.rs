//! Hand-written 6x6 Cholesky kernels for the per-view hot path.
//!
//! The benchmark `benches/gain.rs` compares these with nalgebra's `Matrix6::cholesky` and with
//! faer's `llt` on a 6x6 matrix: the hand-written kernel and nalgebra's cost the same (within
//! noise), faer's allocating `llt` about five times as much and faer's in-place factorisation
//! about twice (faer remains the general engine for any $n$, see
//! [`GaussianPrior`](crate::GaussianPrior)). The hand-written kernel is kept because it does two
//! things the library versions do not: it reports the value of the failing pivot, and
//! [`half_logdet_identity_plus6`] factors $I + K$ without ever forming $1 + k_{jj}$ in floating
//! point, so a tiny gain keeps its full relative precision.

use nalgebra::Matrix6;

use crate::FisherError;

/// Dimension of the fixed-size path (an SE(3) tangent, $\xi = [\rho; \phi]$).
pub const DIM6: usize = 6;

/// Failed pivot: (0-based index, value of the Schur complement before the square root).
pub(crate) type PivotFailure = (usize, f64);

/// Lower Cholesky factor of the lower triangle of `a`.
#[inline]
pub(crate) fn llt6(a: &Matrix6<f64>) -> Result<Matrix6<f64>, PivotFailure> {
    let mut l = Matrix6::zeros();
    for j in 0..DIM6 {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        // `!(d > 0)` also catches NaN.
        if !(d > 0.0 && d.is_finite()) {
            return Err((j, d));
        }
        let l_jj = d.sqrt();
        l[(j, j)] = l_jj;
        let inv = 1.0 / l_jj;
        for i in (j + 1)..DIM6 {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s * inv;
        }
    }
    Ok(l)
}

/// Cholesky factor $C$ of $I + K$ (lower triangle of `k` read) and $\tfrac12 \log\det(I+K)$.
///
/// Pivot $j$ is $1 + e_j$ with $e_j = k_{jj} - \sum_{m<j} c_{jm}^2$; the determinant minus one,
/// $\prod_j (1 + e_j) - 1$, is accumulated without ever adding the leading 1, and the log is one
/// $\tfrac12 \operatorname{ln1p}$ of it, so no precision is lost for small gains. For PSD $K$ every
/// Schur complement of $I + K$ is at least 1, i.e. $e_j \ge 0$; a negative $e_j$ can only come from
/// rounding or from the negative eigenvalues that [`PSD_REL_TOL`](crate::PSD_REL_TOL) tolerates in
/// $J$, and is clamped to 0 so that the gain is never negative and the posterior never exceeds the
/// prior.
#[inline]
pub(crate) fn llt_identity_plus6(k: &Matrix6<f64>) -> Result<(Matrix6<f64>, f64), PivotFailure> {
    let mut c = Matrix6::zeros();
    // det(I + K) - 1 = prod(1 + e_j) - 1, accumulated as p <- p + e + p e so that small values
    // keep their relative precision; one ln_1p at the end instead of one per pivot.
    let mut pivots_minus_one = [0.0; DIM6];
    let mut det_minus_one = 0.0_f64;
    for j in 0..DIM6 {
        let mut e = k[(j, j)];
        for m in 0..j {
            e -= c[(j, m)] * c[(j, m)];
        }
        if !e.is_finite() {
            return Err((j, 1.0 + e));
        }
        let e = e.max(0.0);
        pivots_minus_one[j] = e;
        det_minus_one += e + det_minus_one * e;
        let c_jj = (1.0 + e).sqrt();
        c[(j, j)] = c_jj;
        let inv = 1.0 / c_jj;
        for i in (j + 1)..DIM6 {
            let mut s = k[(i, j)];
            for m in 0..j {
                s -= c[(i, m)] * c[(j, m)];
            }
            c[(i, j)] = s * inv;
        }
    }
    let half_logdet = if det_minus_one.is_finite() {
        0.5 * det_minus_one.ln_1p()
    } else {
        // The determinant overflowed: sum the logs of the pivots instead.
        pivots_minus_one.iter().map(|e| 0.5 * e.ln_1p()).sum()
    };
    Ok((c, half_logdet))
}

/// $X = B C^{-\top}$ for lower-triangular $C$: row $r$ of $X$ solves $C x = b_r$.
#[inline]
pub(crate) fn right_solve_lower_transpose6(b: &Matrix6<f64>, c: &Matrix6<f64>) -> Matrix6<f64> {
    let mut x = Matrix6::zeros();
    for r in 0..DIM6 {
        for i in 0..DIM6 {
            let mut s = b[(r, i)];
            for m in 0..i {
                s -= c[(i, m)] * x[(r, m)];
            }
            x[(r, i)] = s / c[(i, i)];
        }
    }
    x
}

/// Lower Cholesky factor $L$ of a symmetric positive definite 6x6 matrix, $A = L L^\top$.
///
/// Only the lower triangle of `a` is read. Unlike nalgebra's `Matrix6::cholesky`, the error says
/// which pivot failed and its value.
///
/// # Errors
/// [`FisherError::NotPositiveDefinite`] with `matrix: "a"`, the 0-based pivot and its value.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use nalgebra::Matrix6;
/// let a = Matrix6::from_diagonal_element(4.0);
/// let l = fisher::fixed6::try_cholesky6(&a).unwrap();
/// assert_relative_eq!((l - Matrix6::from_diagonal_element(2.0)).amax(), 0.0, epsilon = 1e-15);
///
/// let mut bad = a;
/// bad[(3, 3)] = -1.0;
/// let err = fisher::fixed6::try_cholesky6(&bad).unwrap_err();
/// assert!(matches!(err, fisher::FisherError::NotPositiveDefinite { pivot: 3, .. }));
/// ```
pub fn try_cholesky6(a: &Matrix6<f64>) -> Result<Matrix6<f64>, FisherError> {
    llt6(a).map_err(|(pivot, value)| FisherError::NotPositiveDefinite {
        matrix: "a",
        pivot,
        pivot_value: Some(value),
    })
}

/// $\tfrac12 \log\det(I + K)$ for a symmetric positive semidefinite 6x6 $K$, by a Cholesky
/// factorisation of $I + K$ that keeps full relative precision when $K$ is tiny.
///
/// Only the lower triangle of `k` is read. Negative Schur complements of $K$ (rounding) are
/// clamped, so the result is never negative. See
/// `docs/derivations/information-gain.md` for why $I + K$ is the
/// matrix to factor.
///
/// # Errors
/// [`FisherError::NonFiniteResult`] if an entry of `k` is not finite or the factorisation
/// overflows.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use nalgebra::Matrix6;
/// // K = diag(1e-20, 3, 0, 0, 0, 0): 0.5 ln(1 + 1e-20) + 0.5 ln 4, and the tiny term survives.
/// let mut k = Matrix6::zeros();
/// k[(0, 0)] = 1e-20;
/// assert_relative_eq!(fisher::fixed6::half_logdet_identity_plus6(&k).unwrap(), 0.5e-20,
///     max_relative = 1e-15);
/// k[(1, 1)] = 3.0;
/// assert_relative_eq!(fisher::fixed6::half_logdet_identity_plus6(&k).unwrap(), 0.5 * 4f64.ln(),
///     max_relative = 1e-15);
/// ```
pub fn half_logdet_identity_plus6(k: &Matrix6<f64>) -> Result<f64, FisherError> {
    match llt_identity_plus6(k) {
        Ok((_, half_logdet)) if half_logdet.is_finite() => Ok(half_logdet),
        _ => Err(FisherError::NonFiniteResult {
            quantity: "1/2 logdet(I + K)",
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn llt6_reproduces_matrix_and_solve_inverts() {
        let b = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 - 2.0);
        let a = b * b.transpose() + Matrix6::identity();
        let l = llt6(&a).unwrap();
        assert!((l * l.transpose() - a).amax() < 1e-12);
        // X = B L^{-T}  =>  X L^T = B.
        let x = right_solve_lower_transpose6(&b, &l);
        assert!((x * l.transpose() - b).amax() < 1e-12);
        let (c, h) = llt_identity_plus6(&(a - Matrix6::identity())).unwrap();
        assert!((c - l).amax() < 1e-12);
        approx::assert_relative_eq!(h, 0.5 * a.determinant().ln(), epsilon = 1e-12);
    }

    #[test]
    fn llt6_reports_nan_pivot() {
        let mut a = Matrix6::<f64>::identity();
        a[(2, 2)] = f64::NAN;
        let (pivot, value) = llt6(&a).unwrap_err();
        assert_eq!(pivot, 2);
        assert!(value.is_nan());
    }
}
