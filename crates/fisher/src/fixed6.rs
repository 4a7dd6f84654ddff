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

use nalgebra::{ArrayStorage, Matrix6};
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

/// The columns of a 6x6 matrix, nalgebra's storage order: `m[c][r]` is entry $(r, c)$
/// (`Matrix6::data.0`). The per-view kernels below work on these plain arrays, whose
/// loops the compiler unrolls and vectorises, instead of on nalgebra's generic products.
pub(crate) type Columns6 = [[f64; DIM6]; DIM6];

/// Calls `$f::<0>(args) … $f::<5>(args)`: with the index a constant, every inner loop of the
/// triangular kernels has a constant trip count and is unrolled (as runtime-bounded nested
/// loops they were not, and their counters cost a fifth of the kernels' instructions).
macro_rules! unroll6 {
    ($f:ident, $($arg:expr),* $(,)?) => {
        $f::<0>($($arg),*);
        $f::<1>($($arg),*);
        $f::<2>($($arg),*);
        $f::<3>($($arg),*);
        $f::<4>($($arg),*);
        $f::<5>($($arg),*);
    };
}

/// The lower triangle of $K = S^\top J S$ for a lower-triangular $S$ (entries above the
/// diagonal of `s` are not read; those of the result are 0), touching only $S$'s nonzeros:
/// 126 multiply-adds for $W = J S$ and 56 for $K$'s lower triangle, against 432 for the two
/// full products.
///
/// Every entry is the same sum, in the same order, as nalgebra's `s.transpose() * (j * s)`
/// (the products with $S$'s structural zeros left out): $W_{rc} = \sum_{k \ge c} J_{rk}
/// S_{kc}$ and $K_{ic} = \sum_{k \ge i} S_{ki} W_{kc}$, each by ascending $k$ from its first
/// nonzero term. A finite partial sum plus an exact $\pm 0$ is unchanged, so the values are
/// bit for bit those of the full products (only the sign of an entry that is exactly zero
/// may differ).
#[inline(always)]
pub(crate) fn congruence_lower_triangular6(s: &Columns6, j: &Columns6) -> Columns6 {
    let mut w = [[0.0; DIM6]; DIM6];
    unroll6!(w_column, s, j, &mut w);
    let mut k = [[0.0; DIM6]; DIM6];
    unroll6!(k_row, s, &w, &mut k);
    k
}

/// Column `C` of $W = J S$: $\sum_{k \ge C} S_{kC} J_{:,k}$, by ascending $k$.
#[inline(always)]
fn w_column<const C: usize>(s: &Columns6, j: &Columns6, w: &mut Columns6) {
    let mut column = [0.0; DIM6];
    let s_cc = s[C][C];
    for r in 0..DIM6 {
        column[r] = j[C][r] * s_cc;
    }
    for k in C + 1..DIM6 {
        let s_kc = s[C][k];
        for r in 0..DIM6 {
            column[r] += j[k][r] * s_kc;
        }
    }
    w[C] = column;
}

/// Row `I` of $K$'s lower triangle: $K_{Ic} = \sum_{m \ge I} S_{mI} W_{mc}$ for $c \le I$, by
/// ascending $m$.
#[inline(always)]
fn k_row<const I: usize>(s: &Columns6, w: &Columns6, k: &mut Columns6) {
    for c in 0..=I {
        let mut sum = s[I][I] * w[c][I];
        for m in I + 1..DIM6 {
            sum += s[I][m] * w[c][m];
        }
        k[c][I] = sum;
    }
}

/// Whether the entries above the diagonal are all exactly zero.
pub(crate) fn is_lower_triangular6(m: &Columns6) -> bool {
    let mut lower = true;
    for (c, column) in m.iter().enumerate() {
        for x in &column[..c] {
            lower &= *x == 0.0;
        }
    }
    lower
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
    llt_identity_plus6_columns(&k.data.0).map(|(c, h)| (Matrix6::from_data(ArrayStorage(c)), h))
}

/// [`llt_identity_plus6`] on columns (`k[c][r]` is $K_{rc}$; only $r \ge c$ is read), the
/// factor's entries above the diagonal 0.
///
/// The same operations in the same order as the entry-by-entry form it replaced, so the same
/// bits: $c_{ij} = (k_{ij} - \sum_{m<j} c_{im} c_{jm}) \cdot (1 / c_{jj})$, the sum by ascending
/// $m$; only the loops are over plain arrays (unrolled, no index arithmetic on a `Matrix6`).
#[inline(always)]
pub(crate) fn llt_identity_plus6_columns(k: &Columns6) -> Result<(Columns6, f64), PivotFailure> {
    let mut c = [[0.0; DIM6]; DIM6];
    // det(I + K) - 1 = prod(1 + e_j) - 1, accumulated as p <- p + e + p e so that small values
    // keep their relative precision; one ln_1p at the end instead of one per pivot.
    let mut pivots_minus_one = [0.0; DIM6];
    let mut det_minus_one = 0.0_f64;
    pivot::<0>(k, &mut c, &mut pivots_minus_one, &mut det_minus_one)?;
    pivot::<1>(k, &mut c, &mut pivots_minus_one, &mut det_minus_one)?;
    pivot::<2>(k, &mut c, &mut pivots_minus_one, &mut det_minus_one)?;
    pivot::<3>(k, &mut c, &mut pivots_minus_one, &mut det_minus_one)?;
    pivot::<4>(k, &mut c, &mut pivots_minus_one, &mut det_minus_one)?;
    pivot::<5>(k, &mut c, &mut pivots_minus_one, &mut det_minus_one)?;
    let half_logdet = if det_minus_one.is_finite() {
        0.5 * det_minus_one.ln_1p()
    } else {
        // The determinant overflowed: sum the logs of the pivots instead.
        pivots_minus_one.iter().map(|e| 0.5 * e.ln_1p()).sum()
    };
    Ok((c, half_logdet))
}

/// Column `J` of the factor of $I + K$ and its pivot (see [`llt_identity_plus6`]).
#[inline(always)]
fn pivot<const J: usize>(
    k: &Columns6,
    c: &mut Columns6,
    pivots_minus_one: &mut [f64; DIM6],
    det_minus_one: &mut f64,
) -> Result<(), PivotFailure> {
    let mut e = k[J][J];
    for column in &c[..J] {
        e -= column[J] * column[J];
    }
    if !e.is_finite() {
        return Err((J, 1.0 + e));
    }
    let e = e.max(0.0);
    pivots_minus_one[J] = e;
    *det_minus_one += e + *det_minus_one * e;
    let c_jj = (1.0 + e).sqrt();
    c[J][J] = c_jj;
    let inv = 1.0 / c_jj;
    for i in (J + 1)..DIM6 {
        let mut s = k[J][i];
        for column in &c[..J] {
            s -= column[i] * column[J];
        }
        c[J][i] = s * inv;
    }
    Ok(())
}

/// $X = B C^{-\top}$ for lower-triangular $C$: row $r$ of $X$ solves $C x = b_r$.
#[cfg(test)]
pub(crate) fn right_solve_lower_transpose6(b: &Matrix6<f64>, c: &Matrix6<f64>) -> Matrix6<f64> {
    Matrix6::from_data(ArrayStorage(right_solve_lower_transpose6_columns(
        &b.data.0, &c.data.0,
    )))
}

/// [`right_solve_lower_transpose6`] on columns: returns the columns of $X = B C^{-\top}$.
///
/// Column $i$ of $X$ is $x_i = (b_i - \sum_{m<i} c_{im} x_m) / c_{ii}$ with $b_i$ column $i$ of
/// $B$ (forward substitution on whole columns, which vectorises across the rows of $X$); entry
/// by entry it is the same sum in the same order as the row-by-row substitution, so the same
/// bits.
#[inline(always)]
pub(crate) fn right_solve_lower_transpose6_columns(b: &Columns6, c: &Columns6) -> Columns6 {
    let mut x = [[0.0; DIM6]; DIM6];
    unroll6!(solve_column, b, c, &mut x);
    x
}

/// Column `I` of $X = B C^{-\top}$, from the columns before it.
#[inline(always)]
fn solve_column<const I: usize>(b: &Columns6, c: &Columns6, x: &mut Columns6) {
    let mut column = b[I];
    for m in 0..I {
        let c_im = c[m][I];
        for r in 0..DIM6 {
            column[r] -= c_im * x[m][r];
        }
    }
    let c_ii = c[I][I];
    for value in &mut column {
        *value /= c_ii;
    }
    x[I] = column;
}

/// The norms of the rows of the matrix with columns `x`: $\sqrt{\sum_c x_{rc}^2}$, the sum by
/// ascending $c$ from 0 (the order of nalgebra's `row(r).norm()`).
#[inline(always)]
pub(crate) fn row_norms6(x: &Columns6) -> [f64; DIM6] {
    let mut squares = [0.0; DIM6];
    for column in x {
        for r in 0..DIM6 {
            squares[r] += column[r] * column[r];
        }
    }
    squares.map(f64::sqrt)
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

    /// The formulas the per-view kernels replaced, entry by entry on `Matrix6` as they were
    /// (nalgebra's generic products for K, row-by-row substitution, nalgebra row norms).
    mod reference {
        use nalgebra::{Matrix6, Vector6};

        pub(super) fn congruence(s: &Matrix6<f64>, j: &Matrix6<f64>) -> Matrix6<f64> {
            s.transpose() * (j * s)
        }

        pub(super) fn llt_identity_plus(k: &Matrix6<f64>) -> Option<(Matrix6<f64>, f64)> {
            let mut c = Matrix6::zeros();
            let mut pivots_minus_one = [0.0; 6];
            let mut det_minus_one = 0.0_f64;
            for j in 0..6 {
                let mut e = k[(j, j)];
                for m in 0..j {
                    e -= c[(j, m)] * c[(j, m)];
                }
                if !e.is_finite() {
                    return None;
                }
                let e = e.max(0.0);
                pivots_minus_one[j] = e;
                det_minus_one += e + det_minus_one * e;
                let c_jj = (1.0 + e).sqrt();
                c[(j, j)] = c_jj;
                let inv = 1.0 / c_jj;
                for i in (j + 1)..6 {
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
                pivots_minus_one.iter().map(|e| 0.5 * e.ln_1p()).sum()
            };
            Some((c, half_logdet))
        }

        pub(super) fn solve(b: &Matrix6<f64>, c: &Matrix6<f64>) -> Matrix6<f64> {
            let mut x = Matrix6::zeros();
            for r in 0..6 {
                for i in 0..6 {
                    let mut s = b[(r, i)];
                    for m in 0..i {
                        s -= c[(i, m)] * x[(r, m)];
                    }
                    x[(r, i)] = s / c[(i, i)];
                }
            }
            x
        }

        pub(super) fn row_norms(a: &Matrix6<f64>) -> Vector6<f64> {
            Vector6::from_fn(|r, _| a.row(r).norm())
        }
    }

    /// Random SPD priors (condition numbers and scales over many orders) and PSD J (sums of
    /// outer products, from 1e-24 to 1e14, so gains from ~1e-20 nats to hundreds).
    fn random_cases(seed: u64, n: usize) -> Vec<(Matrix6<f64>, Matrix6<f64>)> {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        (0..n)
            .map(|case| {
                let scale = |rng: &mut rand::rngs::StdRng, lo: f64, hi: f64| {
                    10f64.powf(rng.random_range(lo..hi))
                };
                let b = Matrix6::from_fn(|_, _| rng.random_range(-1.0..1.0));
                let d = Matrix6::from_diagonal(&nalgebra::Vector6::from_fn(|_, _| {
                    scale(&mut rng, -4.0, 1.0)
                }));
                let sigma = d * (b * b.transpose() + Matrix6::identity() * 1e-3) * d;
                let sigma = (sigma + sigma.transpose()) * 0.5;
                let j_scale = match case % 4 {
                    0 => scale(&mut rng, -24.0, -16.0),
                    1 => scale(&mut rng, 10.0, 14.0),
                    _ => scale(&mut rng, -4.0, 8.0),
                };
                let mut j = Matrix6::zeros();
                for _ in 0..rng.random_range(1..8) {
                    let h = nalgebra::Vector6::from_fn(|_, _| rng.random_range(-1.0..1.0));
                    j += h * h.transpose() * j_scale;
                }
                (sigma, (j + j.transpose()) * 0.5)
            })
            .collect()
    }

    fn bits(m: &Matrix6<f64>) -> Vec<u64> {
        m.iter().map(|x| x.to_bits()).collect()
    }

    /// The triangular congruence, the column Cholesky, the column substitution and the row
    /// norms give the reference formulas' bits (triangular and general square roots alike),
    /// which keeps every gain and posterior standard deviation of a ranking unchanged.
    #[test]
    fn column_kernels_are_bit_identical_to_the_reference_formulas() {
        let mut tiny = 0;
        for (sigma, j) in random_cases(16, 400) {
            let l = llt6(&sigma, "sigma").unwrap();
            assert!(is_lower_triangular6(&l.data.0));
            let k_ref = reference::congruence(&l, &j);
            let k = congruence_lower_triangular6(&l.data.0, &j.data.0);
            for c in 0..DIM6 {
                for i in c..DIM6 {
                    assert!(
                        k[c][i] == k_ref[(i, c)],
                        "K[{i}][{c}]: {} vs {}",
                        k[c][i],
                        k_ref[(i, c)]
                    );
                }
                assert!(k[c][..c].iter().all(|x| *x == 0.0));
            }
            let (c_ref, h_ref) = reference::llt_identity_plus(&k_ref).unwrap();
            let (c, h) = llt_identity_plus6_columns(&k).unwrap();
            let c = Matrix6::from_data(ArrayStorage(c));
            assert_eq!(h.to_bits(), h_ref.to_bits());
            assert_eq!(bits(&c), bits(&c_ref));
            if h < 1e-12 {
                tiny += 1;
                // Full relative precision of a tiny gain: ½ tr(K) to first order.
                approx::assert_relative_eq!(h, 0.5 * k_ref.trace(), max_relative = 1e-6);
            }
            for s in [l, reference::solve(&l, &c_ref) * 0.5] {
                let x_ref = reference::solve(&s, &c_ref);
                let x = right_solve_lower_transpose6_columns(&s.data.0, &c.data.0);
                assert_eq!(bits(&Matrix6::from_data(ArrayStorage(x))), bits(&x_ref));
                let std = row_norms6(&x);
                let std_ref = reference::row_norms(&x_ref);
                for r in 0..DIM6 {
                    assert_eq!(std[r].to_bits(), std_ref[r].to_bits());
                }
            }
        }
        assert!(tiny >= 50, "{tiny} tiny gains");
    }

    /// The same through the public prior: a triangular square root (fast path) and a general
    /// one (after `condition`) give the reference gain and posterior standard deviations.
    #[test]
    fn prior_score_matches_reference_on_both_paths() {
        for (sigma, j) in random_cases(17, 200) {
            let j = crate::Information6::try_new(&j).unwrap();
            let prior = crate::GaussianPrior6::try_new(&sigma).unwrap();
            let mut general = prior;
            general.condition(&j).unwrap();
            assert!(!is_lower_triangular6(&general.factor().data.0));
            for p in [prior, general] {
                let s = *p.factor();
                let (c_ref, h_ref) =
                    reference::llt_identity_plus(&reference::congruence(&s, j.matrix())).unwrap();
                let std_ref = reference::row_norms(&reference::solve(&s, &c_ref));
                let score = p.score_view(&j).unwrap();
                assert_eq!(score.gain_nats.to_bits(), h_ref.to_bits());
                for r in 0..DIM6 {
                    assert_eq!(score.posterior_std[r].to_bits(), std_ref[r].to_bits());
                }
                let post = p.posterior(&j).unwrap();
                assert_eq!(bits(post.factor()), bits(&reference::solve(&s, &c_ref)));
            }
        }
    }
}
