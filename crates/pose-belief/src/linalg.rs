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

/// A symmetric matrix $A$ with positive diagonal $D = \mathrm{diag}(A)$ counts as numerically
/// positive definite ([`try_spd_cholesky6`]) when every Cholesky pivot of its **correlation
/// matrix** $D^{-1/2} A D^{-1/2}$ exceeds this. Pivot $j$ of the correlation matrix is
/// $d_j / a_{jj}$, with $d_j$ the pivot of $A$ itself (the variance of axis $j$ given axes
/// $0, \dots, j-1$): the fraction of that axis' variance not explained by the axes before it.
/// So the test is free of units (metres or millimetres, radians or degrees give the same
/// verdict), and variances of any spread are accepted when their correlations are sound.
///
/// Rounding leaves pivots of order 1e-16 in a correlation matrix that is singular, so this
/// separates "singular up to rounding" from merely ill-conditioned (correlation matrices with
/// condition numbers up to about 1e14 pass).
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

/// `½ (A + Aᵀ)`, entry by entry with [`f64::midpoint`], which cannot overflow (`a + b` would
/// turn two entries of 1e308 into infinity) and equals `(a + b) / 2` otherwise.
#[inline]
pub(crate) fn symmetrize(m: &Matrix6<f64>) -> Matrix6<f64> {
    Matrix6::from_fn(|r, c| m[(r, c)].midpoint(m[(c, r)]))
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
/// `min_pivot` is an absolute threshold: `0.0` accepts any positive pivot (a factor exists,
/// however ill-conditioned). A negative or NaN `min_pivot` acts as 0. To decide whether a
/// covariance or information matrix is numerically positive definite, whatever its units, use
/// [`try_spd_cholesky6`] instead.
///
/// The operations and their order are those of nalgebra's `Matrix6::cholesky` (one correctly
/// rounded division per entry, which is at least as accurate as multiplying by $1 / l_{jj}$ and
/// measured no slower in `benches/benches/gain.rs`). No allocation.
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
    factor6(a, what, |_| threshold)
}

/// Lower Cholesky factor $L$ of a covariance or information matrix, $A = L L^\top$, accepted
/// only if $A$ is **numerically positive definite, whatever its units**: its correlation
/// matrix $D^{-1/2} A D^{-1/2}$, $D = \mathrm{diag}(A)$, must be positive definite with every
/// Cholesky pivot above [`PD_PIVOT_RELATIVE_TOLERANCE`]. This is the test behind every
/// [`PoseGaussian`](crate::PoseGaussian) constructor.
///
/// Only the lower triangle of `a` is read. The diagonal is checked first: every $a_{jj}$ must be
/// positive and finite. Then $A$ itself is factored as in [`try_cholesky6`], and pivot $j$
/// (the Schur complement $d_j$) must exceed $\tau a_{jj}$ with
/// $\tau$ = [`PD_PIVOT_RELATIVE_TOLERANCE`]. Since the pivots of the correlation matrix are
/// exactly $d_j / a_{jj}$ (Cholesky commutes with diagonal scaling: the factor of
/// $D^{-1/2} A D^{-1/2}$ is $D^{-1/2} L$), this is the test on the correlation matrix, without
/// forming it: no extra rounding, and $L$ is the factor of $A$ to the last bit. Rescaling axes
/// (metres to millimetres) never changes the verdict; rescaling by powers of two does not even
/// change a bit of the result.
///
/// A finite positive definite $A$ never overflows here: $|l_{ij}| \le \sqrt{a_{ii}}$.
///
/// # Errors
/// - [`PoseError::InvalidVariance`] for the first diagonal entry that is not positive and
///   finite, with its index and tangent axis;
/// - [`PoseError::NotPositiveDefinite`] for the first failing pivot, with its `value` $d_j$
///   and its `threshold` $\tau a_{jj}$ (so `value / threshold` is the correlation-matrix pivot
///   over $\tau$). A non-finite off-diagonal entry fails here too (a NaN or infinite pivot).
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{Matrix6, PoseError, Vector6, try_spd_cholesky6};
/// // Variances over 18 decades: the correlation matrix is the identity, so this is accepted,
/// // and in millimetres (translation variances times 1e6) as well.
/// let sigma = Matrix6::from_diagonal(&Vector6::new(1e-12, 1e-6, 1.0, 1e-10, 1e-4, 1e6));
/// let l = try_spd_cholesky6(&sigma, "sigma")?;
/// assert_relative_eq!(l[(0, 0)], 1e-6, max_relative = 1e-15);
/// let to_mm = Matrix6::from_diagonal(&Vector6::new(1e3, 1e3, 1e3, 1.0, 1.0, 1.0));
/// assert!(try_spd_cholesky6(&(to_mm * sigma * to_mm), "sigma in mm").is_ok());
///
/// // ρx and φz correlated with coefficient 1 - 2^-52: singular up to rounding.
/// let mut singular = sigma;
/// singular[(5, 0)] = (1.0 - f64::EPSILON) * (1e-12_f64 * 1e6).sqrt();
/// assert!(matches!(
///     try_spd_cholesky6(&singular, "sigma"),
///     Err(PoseError::NotPositiveDefinite { pivot: 5, .. })
/// ));
///
/// // A zero variance is named before any factorisation.
/// let mut zero = sigma;
/// zero[(4, 4)] = 0.0;
/// assert!(matches!(
///     try_spd_cholesky6(&zero, "sigma"),
///     Err(PoseError::InvalidVariance { index: 4, axis: "phi_y", .. })
/// ));
/// # Ok::<(), PoseError>(())
/// ```
#[inline]
pub fn try_spd_cholesky6(a: &Matrix6<f64>, what: &'static str) -> Result<Matrix6<f64>, PoseError> {
    for index in 0..6 {
        let value = a[(index, index)];
        // Written so that NaN fails too.
        if !(value > 0.0 && value.is_finite()) {
            return Err(PoseError::InvalidVariance {
                what,
                index,
                axis: AXIS_NAMES[index],
                value,
            });
        }
    }
    factor6(a, what, |j| PD_PIVOT_RELATIVE_TOLERANCE * a[(j, j)])
}

/// The Cholesky kernel of [`try_cholesky6`] and [`try_spd_cholesky6`]: pivot `j` must be finite
/// and exceed `threshold(j)` (which must be `≥ 0`).
#[inline(always)]
fn factor6(
    a: &Matrix6<f64>,
    what: &'static str,
    threshold: impl Fn(usize) -> f64,
) -> Result<Matrix6<f64>, PoseError> {
    let mut l = Matrix6::zeros();
    for j in 0..6 {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        let threshold = threshold(j);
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
        let l = try_spd_cholesky6(&a, "test").unwrap();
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
                assert_eq!(try_spd_cholesky6(&a, "a").unwrap(), ours);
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
        match try_cholesky6(&a, "test", 0.0) {
            Err(PoseError::NotPositiveDefinite {
                what,
                pivot,
                axis,
                value,
                threshold,
            }) => {
                assert_eq!((what, pivot, axis), ("test", 3, "phi_x"));
                assert_eq!(value, -1.0);
                assert_eq!(threshold, 0.0);
            }
            other => panic!("unexpected {other:?}"),
        }
        // The SPD test names a bad variance before factoring.
        assert_eq!(
            try_spd_cholesky6(&a, "test"),
            Err(PoseError::InvalidVariance {
                what: "test",
                index: 3,
                axis: "phi_x",
                value: -1.0
            })
        );
        // Rank deficient: row 2 = row 1, so the Schur complement at pivot 2 is 1 − 1 = 0.
        let mut b = Matrix6::identity();
        b[(1, 2)] = 1.0;
        b[(2, 1)] = 1.0;
        b[(2, 2)] = 1.0;
        match try_spd_cholesky6(&b, "test") {
            Err(PoseError::NotPositiveDefinite {
                pivot,
                value,
                threshold,
                ..
            }) => {
                assert_eq!(pivot, 2);
                assert_eq!(value, 0.0);
                assert_eq!(threshold, PD_PIVOT_RELATIVE_TOLERANCE);
            }
            other => panic!("unexpected {other:?}"),
        }
    }

    /// Every diagonal entry that is not positive and finite is named, in index order.
    #[test]
    fn spd_cholesky_names_invalid_variances() {
        for (index, value) in [(0, 0.0), (2, -0.0), (3, f64::INFINITY), (5, f64::NAN)] {
            let mut a = Matrix6::identity();
            a[(index, index)] = value;
            match try_spd_cholesky6(&a, "a") {
                Err(PoseError::InvalidVariance {
                    index: i,
                    axis,
                    value: v,
                    ..
                }) => {
                    assert_eq!((i, axis), (index, AXIS_NAMES[index]));
                    assert_eq!(v.to_bits(), value.to_bits());
                }
                other => panic!("unexpected {other:?}"),
            }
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

    /// `min_pivot` is absolute: a pivot of 1e-15 factors with 0 but not with 1e-14.
    #[test]
    fn min_pivot_threshold_is_honoured() {
        let mut a = Matrix6::identity();
        a[(5, 5)] = 1e-15;
        assert!(try_cholesky6(&a, "a", 0.0).is_ok());
        match try_cholesky6(&a, "a", 1e-14) {
            Err(PoseError::NotPositiveDefinite {
                pivot,
                value,
                threshold,
                ..
            }) => {
                assert_eq!(pivot, 5);
                assert_eq!(value, 1e-15);
                assert_eq!(threshold, 1e-14);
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

    /// A 2x2 correlation block `[[1, r], [r, 1]]` on axes 1 and 4 with pivot `1 − r² = p`.
    fn correlated(p: f64) -> Matrix6<f64> {
        let mut a = Matrix6::identity();
        let r = (1.0 - p).sqrt();
        a[(4, 1)] = r;
        a[(1, 4)] = r;
        a
    }

    /// The SPD test is the test on the correlation matrix: a variance alone never fails it
    /// (1e-15 next to 1 used to, under a threshold relative to the largest variance), a
    /// correlation-matrix pivot below `PD_PIVOT_RELATIVE_TOLERANCE` does, and rescaling the axes
    /// by any positive factors does not change the verdict.
    #[test]
    fn spd_verdict_is_the_correlation_matrix_verdict() {
        let mut tiny = Matrix6::identity();
        tiny[(5, 5)] = 1e-15;
        assert!(try_spd_cholesky6(&tiny, "a").is_ok());
        let scales = [
            Vector6::repeat(1.0),
            Vector6::new(1e3, 1e3, 1e3, 1.0, 1.0, 1.0),
            Vector6::new(1e-150, 1e-6, 1.0, 3.0, 1e6, 1e150),
        ];
        for (pivot, accepted) in [(1e-12, true), (3e-14, true), (3e-15, false), (0.0, false)] {
            for w in &scales {
                let w = Matrix6::from_diagonal(w);
                let a = w * correlated(pivot) * w;
                assert_eq!(
                    try_spd_cholesky6(&a, "a").is_ok(),
                    accepted,
                    "pivot {pivot}, scales {:?}",
                    w.diagonal()
                );
            }
        }
    }

    /// Cholesky commutes with diagonal scaling: for scales that are powers of two the factor of
    /// `W A W` is `W L` bit for bit; the pivots of the explicitly formed correlation matrix are
    /// `d_j / a_jj` to rounding.
    #[test]
    fn spd_factor_commutes_with_diagonal_scaling() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5ca1e);
        for _ in 0..100 {
            let a = random_spd(&mut rng, 3.0);
            let l = try_spd_cholesky6(&a, "a").unwrap();
            let w = Matrix6::from_diagonal(&Vector6::new(
                2f64.powi(-40),
                2f64.powi(-10),
                1.0,
                2f64.powi(7),
                2f64.powi(30),
                2f64.powi(-3),
            ));
            assert_eq!(try_spd_cholesky6(&(w * a * w), "wa").unwrap(), w * l);
            let d_inv_sqrt = Matrix6::from_diagonal(&a.diagonal().map(|v| 1.0 / v.sqrt()));
            let corr = symmetrize(&(d_inv_sqrt * a * d_inv_sqrt));
            let lc = try_spd_cholesky6(&corr, "corr").unwrap();
            for j in 0..6 {
                let pivot_a = l[(j, j)] * l[(j, j)] / a[(j, j)];
                let pivot_c = lc[(j, j)] * lc[(j, j)];
                assert_relative_eq!(pivot_a, pivot_c, max_relative = 1e-9);
            }
        }
    }

    /// Symmetrising never overflows: entries near `f64::MAX` stay finite.
    #[test]
    fn symmetrize_does_not_overflow() {
        let mut a = Matrix6::identity() * f64::MAX;
        a[(0, 1)] = f64::MAX;
        a[(1, 0)] = f64::MAX;
        let s = symmetrize(&a);
        assert_eq!(s[(0, 0)], f64::MAX);
        assert_eq!(s[(0, 1)], f64::MAX);
        // And is exactly (a + b) / 2 in the normal range.
        let b = spd() + Matrix6::from_fn(|r, c| (r as f64 - c as f64) * 1e-3);
        assert_eq!(symmetrize(&b), (b + b.transpose()) * 0.5);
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
