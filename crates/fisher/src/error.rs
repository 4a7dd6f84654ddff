//! The crate's error type.

/// Everything that can go wrong when turning covariances and information matrices into gains.
///
/// Every variant names the offending matrix (`"sigma"`, `"information"`, `"r"`, ...) and, where it
/// applies, the failing index or pivot, so that a caller can report it to a user unchanged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FisherError {
    /// An input entry is NaN or infinite.
    #[error("{matrix} has a non-finite entry {value} at ({row}, {col})")]
    NonFinite {
        /// Which input matrix.
        matrix: &'static str,
        /// Row of the first non-finite entry.
        row: usize,
        /// Column of the first non-finite entry.
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// An input has the wrong shape.
    #[error("{matrix} must be {expected_rows}x{expected_cols}, got {rows}x{cols}")]
    DimensionMismatch {
        /// Which input matrix.
        matrix: &'static str,
        /// Rows required.
        expected_rows: usize,
        /// Columns required.
        expected_cols: usize,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// A matrix that must be symmetric is not, beyond [`SYMMETRY_REL_TOL`](crate::SYMMETRY_REL_TOL).
    #[error(
        "{matrix} is not symmetric: |a[{row}][{col}] - a[{col}][{row}]| = {asymmetry:e} exceeds {tolerance:e}"
    )]
    NotSymmetric {
        /// Which input matrix.
        matrix: &'static str,
        /// Row of the worst pair.
        row: usize,
        /// Column of the worst pair.
        col: usize,
        /// Absolute difference of the pair.
        asymmetry: f64,
        /// The absolute tolerance it exceeded.
        tolerance: f64,
    },
    /// A matrix that must be symmetric positive definite failed its Cholesky factorisation.
    #[error(
        "{matrix} is not positive definite: Cholesky pivot {pivot} (0-based) is {}",
        describe_pivot(*.pivot_value)
    )]
    NotPositiveDefinite {
        /// Which matrix (an input such as `"sigma"`, or a derived one such as `"S sigma S^T"`).
        matrix: &'static str,
        /// 0-based index of the first pivot that was not strictly positive.
        pivot: usize,
        /// The value of that pivot (the Schur complement before the square root), when the
        /// factorisation that failed reports it (the 6x6 one, pose-belief's `try_cholesky6`, does;
        /// faer's does not).
        pivot_value: Option<f64>,
    },
    /// A matrix that must be symmetric positive semidefinite has a diagonal entry below zero
    /// (step 1 of the test described at [`PSD_REL_TOL`](crate::PSD_REL_TOL)).
    #[error(
        "{matrix} is not positive semidefinite: diagonal entry ({index}, {index}) is {value:e}, \
         must not be negative"
    )]
    NegativeDiagonal {
        /// Which input matrix.
        matrix: &'static str,
        /// Index of the first negative diagonal entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A matrix that must be symmetric positive semidefinite has a zero diagonal entry in a
    /// row that is not zero (step 2 of the test described at
    /// [`PSD_REL_TOL`](crate::PSD_REL_TOL)): then a 2x2 principal minor is negative.
    #[error(
        "{matrix} is not positive semidefinite: diagonal entry ({index}, {index}) is 0 but \
         entry ({index}, {col}) is {value:e} (a zero diagonal entry needs a zero row)"
    )]
    ZeroDiagonalCoupling {
        /// Which input matrix.
        matrix: &'static str,
        /// Index of the zero diagonal entry.
        index: usize,
        /// Column of the first non-zero entry in its row.
        col: usize,
        /// That entry's value.
        value: f64,
    },
    /// A matrix that must be symmetric positive semidefinite has a clearly negative eigenvalue
    /// of its correlation matrix (step 3 of the test described at
    /// [`PSD_REL_TOL`](crate::PSD_REL_TOL)).
    #[error(
        "{matrix} is not positive semidefinite: the smallest eigenvalue of its correlation \
         matrix D^-1/2 A D^-1/2 (D = diag A) is {}, below -{tolerance:e}",
        describe_eigenvalue(*.min_eigenvalue)
    )]
    NotPositiveSemidefinite {
        /// Which input matrix.
        matrix: &'static str,
        /// The smallest eigenvalue of the correlation matrix (dimensionless), when the
        /// eigenvalue solver converged (nalgebra's, on the 6x6 path, always does; faer's reports
        /// non-convergence, and then this is `None` rather than a made-up NaN).
        min_eigenvalue: Option<f64>,
        /// The tolerance on that eigenvalue, [`PSD_REL_TOL`](crate::PSD_REL_TOL) times the
        /// dimension.
        tolerance: f64,
    },
    /// A criterion weight is not finite and strictly positive.
    #[error(
        "weight {index} of the {criterion} criterion is {value}; weights must be finite and > 0"
    )]
    InvalidWeight {
        /// Which criterion (`"A"` or `"E"`).
        criterion: &'static str,
        /// Index of the weight.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// An error from `pose-belief` that has no closer variant here (not produced in practice:
    /// pose-belief's 6x6 Cholesky fails only with a pivot, which becomes
    /// [`FisherError::NotPositiveDefinite`]).
    #[error("{matrix}: {source}")]
    PoseBelief {
        /// Which matrix was being processed.
        matrix: &'static str,
        /// The underlying error.
        #[source]
        source: pose_belief::PoseError,
    },
    /// A symmetry's field is invalid (an axis that is zero or not finite, an offset that is not
    /// finite, a discretisation step that is not positive).
    #[error("symmetry {field}: {reason}")]
    InvalidSymmetry {
        /// Which field (`"axis"`, `"offset"`, `"max_sym_disc_step"`).
        field: &'static str,
        /// The symmetry's index, when the caller knows it.
        index: Option<usize>,
        /// What is wrong.
        reason: String,
    },
    /// Continuous symmetries that no bounded object has together.
    #[error("continuous symmetry {index}: {reason}")]
    IncompatibleSymmetries {
        /// The first axis that does not fit the others.
        index: usize,
        /// Why.
        reason: String,
    },
    /// Finite inputs produced a non-finite result (overflow), e.g. information of order 1e300.
    #[error("{quantity} is not finite (overflow from extreme but finite inputs)")]
    NonFiniteResult {
        /// Which computed quantity.
        quantity: &'static str,
    },
}

fn describe_eigenvalue(value: Option<f64>) -> String {
    match value {
        Some(v) => format!("{v:e}"),
        None => "unknown (the eigenvalue solver did not converge)".to_owned(),
    }
}

fn describe_pivot(value: Option<f64>) -> String {
    match value {
        Some(v) => format!("{v:e}, must be > 0"),
        None => "not positive (value not reported by faer)".to_owned(),
    }
}
