//! Small fixed-size dense helpers: the workspace's one 6x6 Cholesky (public as
//! [`try_cholesky6`], it reports its failing pivot), triangular solves and validation of
//! symmetric matrices.

use nalgebra::{Matrix6, Vector6};

use crate::PoseError;

/// Names of the tangent axes in the order `ξ = [ρ; φ]`.
pub(crate) const AXIS_NAMES: [&str; 6] = ["rho_x", "rho_y", "rho_z", "phi_x", "phi_y", "phi_z"];

/// Relative tolerance for symmetry: `|A_ij − A_ji| ≤ tol · max |A|`. Loose
/// enough for matrices assembled in floating point (`J Σ Jᵀ` products drift
/// by a few ulps) or printed with 10+ digits, tight enough to catch a
/// transposed block or a typo.
pub const SYMMETRY_RELATIVE_TOLERANCE: f64 = 1e-9;

/// A Cholesky pivot (a conditional variance) must exceed this times the
/// largest diagonal entry. Rounding leaves pivots of order 1e-16 relative in
/// a singular matrix, so this separates "numerically singular" from merely
/// ill-conditioned (condition numbers up to ~1e14 pass).
pub const PD_PIVOT_RELATIVE_TOLERANCE: f64 = 1e-14;

/// Fails unless every entry is finite.
pub(crate) fn check_finite6(m: &Matrix6<f64>, what: &'static str) -> Result<(), PoseError> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(PoseError::NonFinite { what })
    }
}

/// Checks symmetry within [`SYMMETRY_RELATIVE_TOLERANCE`] and returns the
/// symmetrised matrix `½ (A + Aᵀ)`.
pub(crate) fn symmetrize_checked(
    m: &Matrix6<f64>,
    what: &'static str,
) -> Result<Matrix6<f64>, PoseError> {
    check_finite6(m, what)?;
    let scale = m.amax();
    let allowed = SYMMETRY_RELATIVE_TOLERANCE * scale;
    for row in 0..6 {
        for col in (row + 1)..6 {
            let (upper, lower) = (m[(row, col)], m[(col, row)]);
            if (upper - lower).abs() > allowed {
                return Err(PoseError::NotSymmetric {
                    what,
                    row,
                    col,
                    upper,
                    lower,
                    allowed,
                });
            }
        }
    }
    Ok(symmetrize(m))
}

/// `½ (A + Aᵀ)`.
#[inline]
pub(crate) fn symmetrize(m: &Matrix6<f64>) -> Matrix6<f64> {
    (m + m.transpose()) * 0.5
}

/// The pivot threshold this crate uses for "numerically positive definite":
/// [`PD_PIVOT_RELATIVE_TOLERANCE`] times the largest diagonal entry of `a` (0 if no diagonal
/// entry is positive; NaN entries are ignored). Pass it to [`try_cholesky6`] to reject matrices
/// that are singular up to rounding, not only those with a non-positive pivot.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{Matrix6, PD_PIVOT_RELATIVE_TOLERANCE, pd_pivot_threshold6};
/// let a = Matrix6::from_diagonal(&pose_belief::Vector6::new(1.0, 2.0, 8.0, 1.0, 1.0, 1.0));
/// assert_relative_eq!(pd_pivot_threshold6(&a), 8.0 * PD_PIVOT_RELATIVE_TOLERANCE);
/// ```
#[inline]
pub fn pd_pivot_threshold6(a: &Matrix6<f64>) -> f64 {
    let max_diag = (0..6).map(|i| a[(i, i)]).fold(0.0_f64, f64::max);
    PD_PIVOT_RELATIVE_TOLERANCE * max_diag
}

/// Lower Cholesky factor $L$ of a symmetric positive definite 6x6 matrix, $A = L L^\top$,
/// that reports which pivot failed and its value.
///
/// Only the lower triangle of `a` is read. Column $j$ first forms the pivot, the Schur complement
///
/// $$
/// d_j = a_{jj} - \sum_{k<j} l_{jk}^2
/// $$
///
/// (for a covariance in tangent order $\xi = [\rho; \phi]$: the variance of axis $j$ given axes
/// $0, \dots, j-1$), then $l_{jj} = \sqrt{d_j}$ and
/// $l_{ij} = (a_{ij} - \sum_{k<j} l_{ik} l_{jk}) / l_{jj}$ for $i > j$. Every pivot must be finite
/// and exceed both `min_pivot` and 0; the first that does not stops the factorisation.
///
/// `min_pivot` chooses what counts as positive definite: `0.0` accepts any positive pivot (a
/// factor exists, however ill-conditioned); [`pd_pivot_threshold6`] also rejects matrices that
/// are singular up to rounding. A negative or NaN `min_pivot` acts as 0.
///
/// The operations and their order are those of nalgebra's `Matrix6::cholesky` (one correctly
/// rounded division per entry, which is at least as accurate as multiplying by $1 / l_{jj}$ and
/// measured no slower in `crates/fisher/benches/gain.rs`). No allocation.
///
/// # Errors
/// [`PoseError::NotPositiveDefinite`] (and no other variant) with `what`, the 0-based `pivot`,
/// its tangent `axis` name, the pivot `value` $d_j$ found (NaN or infinite if `a` held such
/// entries) and the `threshold` it had to exceed.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{Matrix6, PoseError, try_cholesky6};
/// // A = L Lᵀ with L = 2 I plus one off-diagonal entry.
/// let mut l = Matrix6::from_diagonal_element(2.0);
/// l[(4, 1)] = 0.5;
/// let a = l * l.transpose();
/// let factor = try_cholesky6(&a, "a", 0.0)?;
/// assert_relative_eq!(factor, l, epsilon = 1e-15);
///
/// // Axis 3 (φx) perfectly correlated with axis 0 (ρx): its pivot 1 - 1 = 0 fails.
/// let mut bad = Matrix6::identity();
/// bad[(3, 0)] = 1.0;
/// bad[(0, 3)] = 1.0;
/// match try_cholesky6(&bad, "bad", 0.0) {
///     Err(PoseError::NotPositiveDefinite { pivot, axis, value, .. }) => {
///         assert_eq!((pivot, axis), (3, "phi_x"));
///         assert_relative_eq!(value, 0.0);
///     }
///     other => panic!("expected a pivot failure, got {other:?}"),
/// }
/// # Ok::<(), PoseError>(())
/// ```
#[inline]
pub fn try_cholesky6(
    a: &Matrix6<f64>,
    what: &'static str,
    min_pivot: f64,
) -> Result<Matrix6<f64>, PoseError> {
    // `f64::max` returns the other operand for NaN, so a NaN threshold acts as 0.
    let threshold = min_pivot.max(0.0);
    let mut l = Matrix6::zeros();
    for j in 0..6 {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        // Written so that a NaN pivot fails too (every comparison with NaN is false).
        if !(d > threshold && d.is_finite()) {
            return Err(PoseError::NotPositiveDefinite {
                what,
                pivot: j,
                axis: AXIS_NAMES[j],
                value: d,
                threshold,
            });
        }
        let ljj = d.sqrt();
        l[(j, j)] = ljj;
        for i in (j + 1)..6 {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / ljj;
        }
    }
    Ok(l)
}

/// [`try_cholesky6`] with this crate's threshold [`pd_pivot_threshold6`].
#[inline]
pub(crate) fn cholesky6(a: &Matrix6<f64>, what: &'static str) -> Result<Matrix6<f64>, PoseError> {
    try_cholesky6(a, what, pd_pivot_threshold6(a))
}

/// Solves `L x = b` for lower-triangular `L`.
pub(crate) fn solve_lower(l: &Matrix6<f64>, b: &Vector6<f64>) -> Vector6<f64> {
    let mut x = Vector6::zeros();
    for i in 0..6 {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
    x
}

/// Solves `L X = B` column by column.
pub(crate) fn solve_lower_mat(l: &Matrix6<f64>, b: &Matrix6<f64>) -> Matrix6<f64> {
    let mut x = Matrix6::zeros();
    for c in 0..6 {
        let col: Vector6<f64> = b.column(c).into_owned();
        x.set_column(c, &solve_lower(l, &col));
    }
    x
}

/// `A⁻¹` from its Cholesky factor: `(L⁻¹)ᵀ L⁻¹`, symmetric by construction.
pub(crate) fn inverse_from_cholesky(l: &Matrix6<f64>) -> Matrix6<f64> {
    let l_inv = solve_lower_mat(l, &Matrix6::identity());
    l_inv.transpose() * l_inv
}

/// `A M Aᵀ`, symmetrised against rounding.
#[inline]
pub(crate) fn sandwich(a: &Matrix6<f64>, m: &Matrix6<f64>) -> Matrix6<f64> {
    symmetrize(&(a * m * a.transpose()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;
    use rand_distr::{Distribution, StandardNormal};

    fn spd() -> Matrix6<f64> {
        let b = Matrix6::from_fn(|i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 2.0 + if i == j { 0.5 } else { 0.0 }
        });
        b * b.transpose() + Matrix6::identity() * 0.1
    }

    /// Random SPD matrices `B Bᵀ + δ I` (seeded), with column scales spread over
    /// `10^(−spread) ..= 1` so that some are ill-conditioned.
    fn random_spd(rng: &mut Xoshiro256PlusPlus, spread: f64) -> Matrix6<f64> {
        let b = Matrix6::from_fn(|_, c| {
            let z: f64 = StandardNormal.sample(rng);
            z * 10f64.powf(-spread * c as f64 / 5.0)
        });
        symmetrize(&(b * b.transpose())) + Matrix6::identity() * 1e-3 * 10f64.powf(-spread)
    }

    #[test]
    fn cholesky_reconstructs() {
        let a = spd();
        let l = cholesky6(&a, "test").unwrap();
        assert_relative_eq!(
            (l * l.transpose()).as_slice(),
            a.as_slice(),
            epsilon = 1e-12
        );
        assert_relative_eq!(
            (inverse_from_cholesky(&l) * a).as_slice(),
            (Matrix6::identity()).as_slice(),
            epsilon = 1e-10
        );
    }

    /// Against nalgebra's Cholesky on seeded random SPD matrices, condition numbers up to
    /// about 1e8. Both use the same operations in the same order, so they agree to rounding;
    /// the tolerance is a few ulps of the largest entry of `L`, not a statement about accuracy.
    #[test]
    fn cholesky_matches_nalgebra_on_random_spd() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x6c6c74);
        for spread in [0.0, 2.0, 4.0] {
            for _ in 0..200 {
                let a = random_spd(&mut rng, spread);
                let ours = try_cholesky6(&a, "a", 0.0).unwrap();
                let theirs = a.cholesky().unwrap().l();
                assert_relative_eq!(ours, theirs, epsilon = 4.0 * f64::EPSILON * theirs.amax());
                // Strict upper triangle is exactly zero, the diagonal positive.
                for c in 0..6 {
                    assert!(ours[(c, c)] > 0.0);
                    for r in 0..c {
                        assert_eq!(ours[(r, c)], 0.0);
                    }
                }
                // And the crate's own threshold accepts these well-posed matrices.
                assert_eq!(cholesky6(&a, "a").unwrap(), ours);
            }
        }
    }

    /// Only the lower triangle is read: garbage above the diagonal changes nothing.
    #[test]
    fn cholesky_reads_lower_triangle_only() {
        let a = spd();
        let mut upper_garbage = a;
        for c in 0..6 {
            for r in 0..c {
                upper_garbage[(r, c)] = 1e6 * (r + 2 * c) as f64;
            }
        }
        assert_eq!(
            try_cholesky6(&upper_garbage, "a", 0.0).unwrap(),
            try_cholesky6(&a, "a", 0.0).unwrap()
        );
    }

    #[test]
    fn cholesky_reports_failing_pivot() {
        let mut a = Matrix6::identity();
        a[(3, 3)] = -1.0;
        match cholesky6(&a, "test") {
            Err(PoseError::NotPositiveDefinite {
                what,
                pivot,
                axis,
                value,
                threshold,
            }) => {
                assert_eq!((what, pivot, axis), ("test", 3, "phi_x"));
                assert_eq!(value, -1.0);
                assert_relative_eq!(threshold, PD_PIVOT_RELATIVE_TOLERANCE);
            }
            other => panic!("unexpected {other:?}"),
        }
        // Rank deficient: row 2 = row 1, so the Schur complement at pivot 2 is 1 − 1 = 0.
        let mut b = Matrix6::identity();
        b[(1, 2)] = 1.0;
        b[(2, 1)] = 1.0;
        b[(2, 2)] = 1.0;
        match cholesky6(&b, "test") {
            Err(PoseError::NotPositiveDefinite { pivot, value, .. }) => {
                assert_eq!(pivot, 2);
                assert_eq!(value, 0.0);
            }
            other => panic!("unexpected {other:?}"),
        }
    }

    /// A crafted symmetric indefinite matrix whose first four leading minors are positive:
    /// `A = L D Lᵀ` with unit lower `L` and `D = diag(4, 1, 9, 2, −0.25, 1)`, so the pivots are
    /// exactly the entries of `D` and pivot 4 (axis φy) is the first to fail, with value −0.25.
    #[test]
    fn cholesky_reports_pivot_of_crafted_indefinite_matrix() {
        let mut unit_lower = Matrix6::identity();
        // Small integers and halves: every product and sum below is exact in binary64.
        for (r, c, v) in [
            (1, 0, 0.5),
            (2, 0, -1.0),
            (3, 1, 2.0),
            (4, 2, 0.5),
            (5, 3, -1.5),
        ] {
            unit_lower[(r, c)] = v;
        }
        let d = Matrix6::from_diagonal(&Vector6::new(4.0, 1.0, 9.0, 2.0, -0.25, 1.0));
        let a = unit_lower * d * unit_lower.transpose();
        assert!(a.symmetric_eigenvalues().min() < 0.0);
        assert!(a.cholesky().is_none());
        match try_cholesky6(&a, "crafted", 0.0) {
            Err(PoseError::NotPositiveDefinite {
                what,
                pivot,
                axis,
                value,
                threshold,
            }) => {
                assert_eq!((what, pivot, axis), ("crafted", 4, "phi_y"));
                assert_eq!(value, -0.25);
                assert_eq!(threshold, 0.0);
            }
            other => panic!("unexpected {other:?}"),
        }
    }

    /// `min_pivot` separates "has a factor" from "numerically PD": a matrix with a relative
    /// pivot of 1e-15 factors with 0 but not with the crate's threshold (1e-14 relative).
    #[test]
    fn min_pivot_threshold_is_honoured() {
        let mut a = Matrix6::identity();
        a[(5, 5)] = 1e-15;
        assert!(try_cholesky6(&a, "a", 0.0).is_ok());
        match cholesky6(&a, "a") {
            Err(PoseError::NotPositiveDefinite {
                pivot,
                value,
                threshold,
                ..
            }) => {
                assert_eq!(pivot, 5);
                assert_eq!(value, 1e-15);
                assert_eq!(threshold, pd_pivot_threshold6(&a));
            }
            other => panic!("unexpected {other:?}"),
        }
        // Negative and NaN thresholds act as 0: a zero pivot still fails, a tiny one passes.
        for min_pivot in [-1.0, f64::NAN] {
            assert!(try_cholesky6(&a, "a", min_pivot).is_ok());
            let mut z = a;
            z[(5, 5)] = 0.0;
            assert!(matches!(
                try_cholesky6(&z, "z", min_pivot),
                Err(PoseError::NotPositiveDefinite { pivot: 5, threshold, .. }) if threshold == 0.0
            ));
        }
    }

    /// NaN and infinite entries fail at the pivot they first reach, never yield a factor.
    #[test]
    fn non_finite_pivots_fail() {
        let mut a = Matrix6::identity();
        a[(2, 2)] = f64::NAN;
        match try_cholesky6(&a, "a", 0.0) {
            Err(PoseError::NotPositiveDefinite { pivot, value, .. }) => {
                assert_eq!(pivot, 2);
                assert!(value.is_nan());
            }
            other => panic!("unexpected {other:?}"),
        }
        let mut b = Matrix6::identity();
        b[(4, 4)] = f64::INFINITY;
        match try_cholesky6(&b, "b", 0.0) {
            Err(PoseError::NotPositiveDefinite { pivot, value, .. }) => {
                assert_eq!(pivot, 4);
                assert_eq!(value, f64::INFINITY);
            }
            other => panic!("unexpected {other:?}"),
        }
        // An infinite off-diagonal entry poisons the next pivot (∞ − ∞ or −∞).
        let mut c = Matrix6::identity();
        c[(3, 1)] = f64::INFINITY;
        assert!(matches!(
            try_cholesky6(&c, "c", 0.0),
            Err(PoseError::NotPositiveDefinite { pivot: 3, .. })
        ));
        // The all-zero matrix fails at pivot 0.
        assert!(matches!(
            try_cholesky6(&Matrix6::zeros(), "zero", 0.0),
            Err(PoseError::NotPositiveDefinite { pivot: 0, .. })
        ));
    }

    #[test]
    fn symmetry_check_names_entry() {
        let mut a = Matrix6::identity();
        a[(1, 4)] = 0.5;
        match symmetrize_checked(&a, "cov") {
            Err(PoseError::NotSymmetric { row, col, .. }) => assert_eq!((row, col), (1, 4)),
            other => panic!("unexpected {other:?}"),
        }
        a[(4, 1)] = 0.5 + 1e-12;
        assert!(symmetrize_checked(&a, "cov").is_ok());
    }
}
