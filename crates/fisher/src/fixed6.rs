//! Hand-written 6x6 Cholesky kernels for the per-view hot path.
//!
//! The plain factorisation $A = L L^\top$ is pose-belief's
//! [`try_cholesky6`](pose_belief::try_cholesky6), the workspace's one copy; it reports the
//! failing pivot and its value, and this crate maps that into
//! [`FisherError::NotPositiveDefinite`] with the pivot unchanged. What is kept here
//! is [`half_logdet_identity_plus6`], a different factorisation: it factors $I + K$ without ever
//! forming $1 + k_{jj}$ in floating point, so a tiny gain keeps its full relative precision.
//!
//! The benchmark `benches/benches/gain.rs` compares these with nalgebra's `Matrix6::cholesky` and with
//! faer's `llt` on a 6x6 matrix (`NBV_BENCH_CPU_TIME=1` prints thread-CPU-time figures): the
//! plain factorisation took about 57 ns against nalgebra's 117 ns on the development machine,
//! faer's allocating `llt` costs about five times as much and faer's in-place factorisation about
//! twice (faer remains the general engine for any $n$, see [`GaussianPrior`](crate::GaussianPrior)).

use nalgebra::Matrix6;
use pose_belief::PoseError;

use crate::FisherError;

/// Dimension of the fixed-size path (an SE(3) tangent, $\xi = [\rho; \phi]$).
pub const DIM6: usize = 6;

/// Failed pivot: (0-based index, value of the Schur complement before the square root).
pub(crate) type PivotFailure = (usize, f64);

/// Lower Cholesky factor of the lower triangle of `a` (any positive pivot is accepted), by
/// [`pose_belief::try_cholesky6`]; a failure becomes [`FisherError::NotPositiveDefinite`] for
/// `matrix` with the pivot index and value unchanged.
#[inline]
pub(crate) fn llt6(a: &Matrix6<f64>, matrix: &'static str) -> Result<Matrix6<f64>, FisherError> {
    pose_belief::try_cholesky6(a, matrix, 0.0).map_err(|e| pivot_error(matrix, e))
}

/// Maps pose-belief's Cholesky failure into this crate's error, keeping pivot and value.
#[cold]
fn pivot_error(matrix: &'static str, error: PoseError) -> FisherError {
    match error {
        PoseError::NotPositiveDefinite { pivot, value, .. } => FisherError::NotPositiveDefinite {
            matrix,
            pivot,
            pivot_value: Some(value),
        },
        // `try_cholesky6` documents no other failure; pass one through rather than invent a pivot.
        other => FisherError::PoseBelief {
            matrix,
            source: other,
        },
    }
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
        let l = llt6(&a, "a").unwrap();
        assert!((l * l.transpose() - a).amax() < 1e-12);
        // X = B L^{-T}  =>  X L^T = B.
        let x = right_solve_lower_transpose6(&b, &l);
        assert!((x * l.transpose() - b).amax() < 1e-12);
        let (c, h) = llt_identity_plus6(&(a - Matrix6::identity())).unwrap();
        assert!((c - l).amax() < 1e-12);
        approx::assert_relative_eq!(h, 0.5 * a.determinant().ln(), epsilon = 1e-12);
    }

    /// The pivot index and value of pose-belief's failure survive the mapping, including NaN.
    #[test]
    fn llt6_maps_pivot_into_fisher_error() {
        let mut a = Matrix6::<f64>::identity();
        a[(2, 2)] = f64::NAN;
        match llt6(&a, "sigma") {
            Err(FisherError::NotPositiveDefinite {
                matrix: "sigma",
                pivot: 2,
                pivot_value: Some(v),
            }) => assert!(v.is_nan()),
            other => panic!("unexpected {other:?}"),
        }
        // Pivot 4 is 1 - 1.5^2 = -1.25 (rows 1 and 4 too strongly correlated).
        let mut b = Matrix6::<f64>::identity();
        b[(4, 1)] = 1.5;
        b[(1, 4)] = 1.5;
        assert_eq!(
            llt6(&b, "sigma"),
            Err(FisherError::NotPositiveDefinite {
                matrix: "sigma",
                pivot: 4,
                pivot_value: Some(-1.25),
            })
        );
        // Any positive pivot is accepted (no relative threshold on this path).
        let mut c = Matrix6::<f64>::identity();
        c[(5, 5)] = 1e-300;
        approx::assert_relative_eq!(llt6(&c, "sigma").unwrap()[(5, 5)], 1e-150);
    }
}
