//! Small fixed-size dense helpers: a Cholesky that reports its failing pivot,
//! triangular solves and validation of symmetric matrices.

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

/// Lower Cholesky factor `L` with `A = L Lᵀ` of a symmetric matrix (only the
/// lower triangle is read). Fails with the first pivot that is not above
/// [`PD_PIVOT_RELATIVE_TOLERANCE`] times the largest diagonal entry.
pub(crate) fn cholesky6(a: &Matrix6<f64>, what: &'static str) -> Result<Matrix6<f64>, PoseError> {
    let max_diag = (0..6).map(|i| a[(i, i)]).fold(0.0_f64, f64::max);
    let threshold = PD_PIVOT_RELATIVE_TOLERANCE * max_diag;
    let mut l = Matrix6::zeros();
    for j in 0..6 {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        // NaN pivots and the all-zero matrix are rejected too.
        if d.is_nan() || d <= threshold || max_diag <= 0.0 {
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

    fn spd() -> Matrix6<f64> {
        let b = Matrix6::from_fn(|i, j| {
            ((i * 7 + j * 3) % 5) as f64 - 2.0 + if i == j { 0.5 } else { 0.0 }
        });
        b * b.transpose() + Matrix6::identity() * 0.1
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

    #[test]
    fn cholesky_reports_failing_pivot() {
        let mut a = Matrix6::identity();
        a[(3, 3)] = -1.0;
        match cholesky6(&a, "test") {
            Err(PoseError::NotPositiveDefinite { pivot, axis, .. }) => {
                assert_eq!(pivot, 3);
                assert_eq!(axis, "phi_x");
            }
            other => panic!("unexpected {other:?}"),
        }
        // Rank deficient: row 2 = row 1.
        let mut b = Matrix6::identity();
        b[(1, 2)] = 1.0;
        b[(2, 1)] = 1.0;
        b[(2, 2)] = 1.0;
        match cholesky6(&b, "test") {
            Err(PoseError::NotPositiveDefinite { pivot, .. }) => assert_eq!(pivot, 2),
            other => panic!("unexpected {other:?}"),
        }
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
