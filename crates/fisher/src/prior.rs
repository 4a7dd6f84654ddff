//! The general path: any state dimension $n$, with faer as the engine.

use faer::{Mat, MatRef, Par, Side};

use crate::validate::{
    check_finite, check_square_symmetric, psd_diagonal_roots, psd_shift, shifted_correlation,
};
use crate::{FisherError, Information6};

/// A validated $n \times n$ Fisher information matrix $J$ (finite, symmetric and positive
/// semidefinite within [`SYMMETRY_REL_TOL`](crate::SYMMETRY_REL_TOL) and
/// [`PSD_REL_TOL`](crate::PSD_REL_TOL)), stored exactly symmetric. The dynamic counterpart of
/// [`Information6`], for states such as a pose plus intrinsics, or several objects.
#[derive(Debug, Clone, PartialEq)]
pub struct Information {
    matrix: Mat<f64>,
}

impl Information {
    /// Validates `j` and stores $\tfrac12 (J + J^\top)$.
    ///
    /// # Errors
    /// [`FisherError::DimensionMismatch`] for a non-square `j`, [`FisherError::NonFinite`],
    /// [`FisherError::NotSymmetric`], [`FisherError::NotPositiveSemidefinite`] (all with
    /// `matrix: "information"`).
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// let j = fisher::Information::try_new(faer::Mat::<f64>::identity(8, 8).as_ref()).unwrap();
    /// assert_eq!(j.dim(), 8);
    /// assert_relative_eq!(j.matrix()[(7, 7)], 1.0);
    /// ```
    pub fn try_new(j: MatRef<'_, f64>) -> Result<Self, FisherError> {
        const NAME: &str = "information";
        let n = j.nrows();
        let get = |r: usize, c: usize| j[(r, c)];
        check_square_symmetric(NAME, n, j.nrows(), j.ncols(), get)?;
        let matrix = Mat::from_fn(n, n, |r, c| j[(r, c)].midpoint(j[(c, r)]));
        check_psd(NAME, matrix.as_ref())?;
        Ok(Self { matrix })
    }

    /// The zero information of dimension `n`.
    ///
    /// # Example
    /// ```
    /// assert_eq!(fisher::Information::zero(3).dim(), 3);
    /// approx::assert_relative_eq!(fisher::Information::zero(3).matrix()[(1, 1)], 0.0);
    /// ```
    pub fn zero(n: usize) -> Self {
        Self {
            matrix: Mat::zeros(n, n),
        }
    }

    /// Information of $m$ linear(ised) measurements $z = H \theta + v$, $v \sim \mathcal N(0, R)$:
    ///
    /// $$
    /// J = H^\top R^{-1} H = G^\top G, \quad G = L_R^{-1} H, \quad R = L_R L_R^\top,
    /// $$
    ///
    /// which is positive semidefinite by construction.
    ///
    /// # Errors
    /// [`FisherError::DimensionMismatch`] if `r` is not $m \times m$ for an $m \times n$ `h`;
    /// [`FisherError::NonFinite`] (`"h"` or `"r"`); [`FisherError::NotSymmetric`] or
    /// [`FisherError::NotPositiveDefinite`] for `r` (faer's pivot index).
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// let h = faer::mat![[1.0, 2.0, 0.0]];
    /// let r = faer::mat![[0.25]];
    /// let j = fisher::Information::try_from_measurements(h.as_ref(), r.as_ref()).unwrap();
    /// assert_relative_eq!(j.matrix()[(1, 1)], 16.0, max_relative = 1e-15);
    /// assert_relative_eq!(j.matrix()[(0, 1)], 8.0, max_relative = 1e-15);
    /// ```
    pub fn try_from_measurements(
        h: MatRef<'_, f64>,
        r: MatRef<'_, f64>,
    ) -> Result<Self, FisherError> {
        let g = whiten(h, r)?;
        let matrix = symmetric_gram_t(g.as_ref());
        check_result(matrix.as_ref(), "H^T R^-1 H")?;
        Ok(Self { matrix })
    }

    /// State dimension $n$.
    ///
    /// # Example
    /// ```
    /// assert_eq!(fisher::Information::zero(9).dim(), 9);
    /// ```
    pub fn dim(&self) -> usize {
        self.matrix.nrows()
    }

    /// The stored (exactly symmetric) matrix $J$.
    ///
    /// # Example
    /// ```
    /// let j = fisher::Information::try_new(faer::mat![[2.0, 1.0], [1.0, 2.0]].as_ref()).unwrap();
    /// approx::assert_relative_eq!(j.matrix()[(0, 1)], 1.0);
    /// ```
    pub fn matrix(&self) -> MatRef<'_, f64> {
        self.matrix.as_ref()
    }

    /// $J_1 + J_2$ for independent measurements.
    ///
    /// # Errors
    /// [`FisherError::DimensionMismatch`] for different dimensions,
    /// [`FisherError::NonFiniteResult`] on overflow.
    ///
    /// # Example
    /// ```
    /// let a = fisher::Information::try_new(faer::Mat::<f64>::identity(2, 2).as_ref()).unwrap();
    /// approx::assert_relative_eq!(a.try_add(&a).unwrap().matrix()[(1, 1)], 2.0);
    /// ```
    pub fn try_add(&self, other: &Self) -> Result<Self, FisherError> {
        expect_dim("information", self.dim(), other.matrix.as_ref())?;
        let matrix = &self.matrix + &other.matrix;
        check_result(matrix.as_ref(), "sum of information matrices")?;
        Ok(Self { matrix })
    }
}

impl From<Information6> for Information {
    /// The same matrix on the dynamic path.
    ///
    /// ```
    /// use nalgebra::Matrix6;
    /// let j6 = fisher::Information6::try_new(&Matrix6::from_diagonal_element(2.0)).unwrap();
    /// let j: fisher::Information = j6.into();
    /// approx::assert_relative_eq!(j.matrix()[(4, 4)], 2.0);
    /// ```
    fn from(j: Information6) -> Self {
        let m = j.matrix();
        Self {
            matrix: Mat::from_fn(6, 6, |r, c| m[(r, c)]),
        }
    }
}

/// A Gaussian prior on an $n$-dimensional state, prepared for many gain evaluations: a square
/// root $S$ with $\Sigma = S S^\top$ ($S = L$ from faer's `llt` at construction,
/// $S' = S C^{-\top}$ after conditioning, exactly as [`GaussianPrior6`](crate::GaussianPrior6)).
///
/// Derivation: `docs/derivations/information-gain.md`.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianPrior {
    factor: Mat<f64>,
}

impl GaussianPrior {
    /// Prepares the prior: checks $\Sigma$ and factors $\Sigma = L L^\top$ with faer's `llt`.
    ///
    /// # Errors
    /// [`FisherError::DimensionMismatch`] (non-square), [`FisherError::NonFinite`],
    /// [`FisherError::NotSymmetric`], or [`FisherError::NotPositiveDefinite`] with faer's
    /// failing pivot (all with `matrix: "sigma"`).
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// let prior = fisher::GaussianPrior::try_new(faer::mat![[4.0, 0.0], [0.0, 9.0]].as_ref())
    ///     .unwrap();
    /// assert_relative_eq!(prior.std()[1], 3.0);
    /// let err = fisher::GaussianPrior::try_new(faer::mat![[1.0, 2.0], [2.0, 1.0]].as_ref())
    ///     .unwrap_err();
    /// assert!(matches!(err, fisher::FisherError::NotPositiveDefinite { pivot: 1, .. }));
    /// ```
    pub fn try_new(sigma: MatRef<'_, f64>) -> Result<Self, FisherError> {
        Ok(Self {
            factor: checked_llt("sigma", sigma)?,
        })
    }

    pub(crate) fn from_factor_unchecked(factor: Mat<f64>) -> Self {
        Self { factor }
    }

    /// State dimension $n$.
    ///
    /// # Example
    /// ```
    /// let prior = fisher::GaussianPrior::try_new(faer::Mat::<f64>::identity(4, 4).as_ref())
    ///     .unwrap();
    /// assert_eq!(prior.dim(), 4);
    /// ```
    pub fn dim(&self) -> usize {
        self.factor.nrows()
    }

    /// The stored square root $S$, $\Sigma = S S^\top$.
    ///
    /// # Example
    /// ```
    /// let prior = fisher::GaussianPrior::try_new(faer::mat![[4.0]].as_ref()).unwrap();
    /// approx::assert_relative_eq!(prior.factor()[(0, 0)], 2.0);
    /// ```
    pub fn factor(&self) -> MatRef<'_, f64> {
        self.factor.as_ref()
    }

    /// The covariance $\Sigma = S S^\top$, exactly symmetric.
    ///
    /// # Example
    /// ```
    /// let sigma = faer::mat![[2.0, 0.5], [0.5, 1.0]];
    /// let prior = fisher::GaussianPrior::try_new(sigma.as_ref()).unwrap();
    /// approx::assert_relative_eq!(prior.covariance()[(1, 0)], 0.5, max_relative = 1e-15);
    /// ```
    pub fn covariance(&self) -> Mat<f64> {
        symmetric_gram(self.factor.as_ref())
    }

    /// Standard deviation per axis, $\sqrt{\Sigma_{ii}}$.
    ///
    /// # Example
    /// ```
    /// let prior = fisher::GaussianPrior::try_new(faer::mat![[0.01]].as_ref()).unwrap();
    /// approx::assert_relative_eq!(prior.std()[0], 0.1);
    /// ```
    pub fn std(&self) -> Vec<f64> {
        row_norms(self.factor.as_ref())
    }

    /// Cholesky factor $C$ of $I + S^\top J S$ (faer `llt`) and $\tfrac12 \log\det$ of it.
    fn factor_update(&self, j: &Information) -> Result<(Mat<f64>, f64), FisherError> {
        expect_dim("information", self.dim(), j.matrix.as_ref())?;
        let n = self.dim();
        let s = self.factor.as_ref();
        let k = s.transpose() * (j.matrix.as_ref() * s);
        let m = Mat::from_fn(n, n, |r, c| {
            0.5 * (k[(r, c)] + k[(c, r)]) + if r == c { 1.0 } else { 0.0 }
        });
        check_result(m.as_ref(), "I + S^T J S")?;
        let llt = m
            .llt(Side::Lower)
            .map_err(|_| FisherError::NonFiniteResult {
                quantity: "I + S^T J S",
            })?;
        let c = llt.L().to_owned();
        // Diagonal of C is >= 1 for PSD J; ln_1p(c - 1) is exact in the subtraction.
        let half_logdet: f64 = (0..n).map(|i| (c[(i, i)] - 1.0).max(0.0).ln_1p()).sum();
        if !half_logdet.is_finite() {
            return Err(FisherError::NonFiniteResult {
                quantity: "1/2 logdet(I + S^T J S)",
            });
        }
        Ok((c, half_logdet))
    }

    /// D gain in nats, $\tfrac12 \log\det(I + \Sigma J) = \tfrac12 \log\det(I + S^\top J S)$,
    /// factoring only the symmetric positive definite right-hand form (faer `llt`).
    ///
    /// Accuracy: absolute error of order $n \epsilon$ per unit of gain; for relative precision of
    /// very small 6-dimensional gains use [`GaussianPrior6::gain_nats`](crate::GaussianPrior6::gain_nats).
    /// Derivation: `docs/derivations/information-gain.md`.
    ///
    /// # Errors
    /// [`FisherError::DimensionMismatch`] if $J$ is not $n \times n$;
    /// [`FisherError::NonFiniteResult`] on overflow.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// let prior = fisher::GaussianPrior::try_new(faer::mat![[2.0, 0.0], [0.0, 3.0]].as_ref())
    ///     .unwrap();
    /// let j = fisher::Information::try_new(faer::mat![[1.0, 0.0], [0.0, 1.0]].as_ref()).unwrap();
    /// assert_relative_eq!(prior.gain_nats(&j).unwrap(), 0.5 * (3.0f64 * 4.0).ln(),
    ///     max_relative = 1e-14);
    /// ```
    pub fn gain_nats(&self, j: &Information) -> Result<f64, FisherError> {
        self.factor_update(j).map(|(_, gain)| gain)
    }

    /// Gain and posterior standard deviations per axis from one factorisation
    /// ($\Sigma'_{ii}$ = squared row norms of $S C^{-\top}$; `docs/derivations/information-gain.md`, section 4).
    ///
    /// # Errors
    /// As [`GaussianPrior::gain_nats`].
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// let prior = fisher::GaussianPrior::try_new(faer::mat![[4.0]].as_ref()).unwrap();
    /// let j = fisher::Information::try_new(faer::mat![[0.75]].as_ref()).unwrap();
    /// let (gain, std) = prior.score_view(&j).unwrap();
    /// assert_relative_eq!(gain, 0.5 * 4f64.ln(), max_relative = 1e-14);
    /// assert_relative_eq!(std[0], 1.0, max_relative = 1e-14);
    /// ```
    pub fn score_view(&self, j: &Information) -> Result<(f64, Vec<f64>), FisherError> {
        let (c, gain) = self.factor_update(j)?;
        let posterior = right_solve_lower_transpose(self.factor.as_ref(), c.as_ref());
        Ok((gain, row_norms(posterior.as_ref())))
    }

    /// The prepared posterior $\Sigma' = (\Sigma^{-1} + J)^{-1} = S (I + S^\top J S)^{-1} S^\top$,
    /// stored as $S' = S C^{-\top}$. Derivation: `docs/derivations/information-gain.md`, section 4.
    ///
    /// # Errors
    /// As [`GaussianPrior::gain_nats`].
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// let prior = fisher::GaussianPrior::try_new(faer::mat![[2.0]].as_ref()).unwrap();
    /// let j = fisher::Information::try_new(faer::mat![[0.5]].as_ref()).unwrap();
    /// assert_relative_eq!(prior.posterior(&j).unwrap().covariance()[(0, 0)], 1.0,
    ///     max_relative = 1e-15);
    /// ```
    pub fn posterior(&self, j: &Information) -> Result<Self, FisherError> {
        let (c, _) = self.factor_update(j)?;
        Ok(Self {
            factor: right_solve_lower_transpose(self.factor.as_ref(), c.as_ref()),
        })
    }

    /// Conditions in place on a chosen view and returns its (marginal) gain in nats; `self` is
    /// unchanged on error.
    ///
    /// # Errors
    /// As [`GaussianPrior::gain_nats`].
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// let mut belief = fisher::GaussianPrior::try_new(faer::mat![[1.0]].as_ref()).unwrap();
    /// let j = fisher::Information::try_new(faer::mat![[1.0]].as_ref()).unwrap();
    /// let total = belief.condition(&j).unwrap() + belief.condition(&j).unwrap();
    /// assert_relative_eq!(total, 0.5 * 3f64.ln(), max_relative = 1e-14);
    /// ```
    pub fn condition(&mut self, j: &Information) -> Result<f64, FisherError> {
        let (c, gain) = self.factor_update(j)?;
        self.factor = right_solve_lower_transpose(self.factor.as_ref(), c.as_ref());
        Ok(gain)
    }

    /// Posterior covariance $\Sigma' = S' S'^\top$, exactly symmetric.
    ///
    /// # Errors
    /// As [`GaussianPrior::gain_nats`].
    ///
    /// # Example
    /// ```
    /// let prior = fisher::GaussianPrior::try_new(faer::mat![[2.0]].as_ref()).unwrap();
    /// let j = fisher::Information::try_new(faer::mat![[1.5]].as_ref()).unwrap();
    /// approx::assert_relative_eq!(prior.posterior_covariance(&j).unwrap()[(0, 0)], 0.5,
    ///     max_relative = 1e-15);
    /// ```
    pub fn posterior_covariance(&self, j: &Information) -> Result<Mat<f64>, FisherError> {
        self.posterior(j).map(|p| p.covariance())
    }

    /// Gain of a set of views: $\tfrac12 \log\det(I + \Sigma \sum_{v \in A} J_v)$.
    ///
    /// # Errors
    /// As [`GaussianPrior::gain_nats`] and [`Information::try_add`].
    ///
    /// # Example
    /// ```
    /// let prior = fisher::GaussianPrior::try_new(faer::mat![[1.0]].as_ref()).unwrap();
    /// let j = fisher::Information::try_new(faer::mat![[1.0]].as_ref()).unwrap();
    /// approx::assert_relative_eq!(prior.set_gain_nats(&[j.clone(), j]).unwrap(),
    ///     0.5 * 3f64.ln(), max_relative = 1e-14);
    /// ```
    pub fn set_gain_nats(&self, views: &[Information]) -> Result<f64, FisherError> {
        self.gain_nats(&self.sum(views)?)
    }

    /// Marginal gain of one more view given a set,
    /// $\tfrac12 \log\det(I + \Sigma_A J_v) = f(A \cup \lbrace v \rbrace) - f(A)$
    /// (`docs/derivations/information-gain.md`, section 5).
    ///
    /// # Errors
    /// As [`GaussianPrior::set_gain_nats`].
    ///
    /// # Example
    /// ```
    /// let prior = fisher::GaussianPrior::try_new(faer::mat![[1.0]].as_ref()).unwrap();
    /// let j = fisher::Information::try_new(faer::mat![[1.0]].as_ref()).unwrap();
    /// approx::assert_relative_eq!(prior.marginal_gain_nats(&[j.clone()], &j).unwrap(),
    ///     0.5 * (3.0f64 / 2.0).ln(), max_relative = 1e-14);
    /// ```
    pub fn marginal_gain_nats(
        &self,
        set: &[Information],
        view: &Information,
    ) -> Result<f64, FisherError> {
        self.posterior(&self.sum(set)?)?.gain_nats(view)
    }

    /// Gain of $m$ measurements in measurement space,
    ///
    /// $$
    /// \tfrac12 \log\det(I_m + R^{-1/2} H \Sigma H^\top R^{-\top/2}), \quad R^{1/2} = L_R,
    /// $$
    ///
    /// equal to the state-space gain of $J = H^\top R^{-1} H$ and cheaper when $m < n$: it
    /// factors an $m \times m$ matrix $I + (G S)(G S)^\top$, $G = L_R^{-1} H$
    /// (`docs/derivations/information-gain.md`, section 3).
    ///
    /// # Errors
    /// As [`Information::try_from_measurements`], plus a dimension mismatch if `h` does not have
    /// $n$ columns.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// let prior = fisher::GaussianPrior::try_new(faer::mat![[2.0, 0.0], [0.0, 1.0]].as_ref())
    ///     .unwrap();
    /// let h = faer::mat![[1.0, 1.0]];
    /// let r = faer::mat![[0.5]];
    /// // 1/2 ln(1 + h Sigma h^T / r) = 1/2 ln(1 + 3 / 0.5).
    /// assert_relative_eq!(prior.measurement_gain_nats(h.as_ref(), r.as_ref()).unwrap(),
    ///     0.5 * 7f64.ln(), max_relative = 1e-14);
    /// ```
    pub fn measurement_gain_nats(
        &self,
        h: MatRef<'_, f64>,
        r: MatRef<'_, f64>,
    ) -> Result<f64, FisherError> {
        if h.ncols() != self.dim() {
            return Err(FisherError::DimensionMismatch {
                matrix: "h",
                expected_rows: h.nrows(),
                expected_cols: self.dim(),
                rows: h.nrows(),
                cols: h.ncols(),
            });
        }
        let g = whiten(h, r)?;
        let gs = g.as_ref() * self.factor.as_ref();
        half_logdet_identity_plus_gram(gs.as_ref())
    }

    fn sum(&self, views: &[Information]) -> Result<Information, FisherError> {
        views
            .iter()
            .try_fold(Information::zero(self.dim()), |acc, v| acc.try_add(v))
    }
}

/// Gain of $m$ measurements $z = H\theta + v$, $v \sim \mathcal N(0, R)$, for a prior covariance
/// $\Sigma$ that may be singular (positive semidefinite), in measurement space:
///
/// $$
/// \Delta H = \tfrac12 \log\det(I_m + G \Sigma G^\top), \quad G = L_R^{-1} H, \quad R = L_R L_R^\top.
/// $$
///
/// By Sylvester's identity this equals $\tfrac12 \log\det(I_n + \Sigma H^\top R^{-1} H)$, but it
/// never factors $\Sigma$ (which fails for a singular one) and factors only an $m \times m$
/// matrix. Derivation: `docs/derivations/information-gain.md`,
/// "Measurement space".
///
/// # Errors
/// [`FisherError::DimensionMismatch`] (`h` must be $m \times n$, `r` $m \times m$);
/// [`FisherError::NonFinite`]; [`FisherError::NotSymmetric`] for `sigma` or `r`;
/// [`FisherError::NotPositiveSemidefinite`] for `sigma`; [`FisherError::NotPositiveDefinite`]
/// for `r`.
///
/// # Example
/// ```
/// use approx::assert_relative_eq;
/// // Singular prior: no uncertainty on the second axis. One measurement of both axes.
/// let sigma = faer::mat![[3.0, 0.0], [0.0, 0.0]];
/// let h = faer::mat![[1.0, 1.0]];
/// let r = faer::mat![[1.0]];
/// let gain = fisher::measurement_space_gain_nats(sigma.as_ref(), h.as_ref(), r.as_ref()).unwrap();
/// assert_relative_eq!(gain, 0.5 * 4f64.ln(), max_relative = 1e-14);
/// ```
pub fn measurement_space_gain_nats(
    sigma: MatRef<'_, f64>,
    h: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
) -> Result<f64, FisherError> {
    let n = h.ncols();
    check_square_symmetric("sigma", n, sigma.nrows(), sigma.ncols(), |a, b| {
        sigma[(a, b)]
    })?;
    check_psd("sigma", sigma)?;
    let g = whiten(h, r)?;
    let gsg = g.as_ref() * (sigma * g.transpose());
    let m = g.nrows();
    let mat = Mat::from_fn(m, m, |a, b| {
        0.5 * (gsg[(a, b)] + gsg[(b, a)]) + if a == b { 1.0 } else { 0.0 }
    });
    half_logdet_spd(mat.as_ref(), "I + G sigma G^T")
}

/// The PSD test of [`PSD_REL_TOL`](crate::PSD_REL_TOL) on a finite square matrix (only its lower
/// triangle is used after the diagonal checks, which read whole rows).
fn check_psd(name: &'static str, a: MatRef<'_, f64>) -> Result<(), FisherError> {
    let n = a.nrows();
    let mut roots = vec![0.0; n];
    psd_diagonal_roots(name, n, |r, c| a[(r, c)], &mut roots)?;
    let shift = psd_shift(n);
    let shifted = Mat::from_fn(n, n, |r, c| {
        shifted_correlation(r, c, a[(r.max(c), r.min(c))], &roots, shift)
    });
    if shifted.llt(Side::Lower).is_err() {
        let correlation = Mat::from_fn(n, n, |r, c| {
            shifted[(r, c)] - if r == c { shift } else { 0.0 }
        });
        let min_eigenvalue = correlation
            .self_adjoint_eigenvalues(Side::Lower)
            .ok()
            .map(|ev| ev.into_iter().fold(f64::INFINITY, f64::min));
        return Err(FisherError::NotPositiveSemidefinite {
            matrix: name,
            min_eigenvalue,
            tolerance: shift,
        });
    }
    Ok(())
}

/// Checks and factors an SPD matrix with faer; the lower factor.
pub(crate) fn checked_llt(name: &'static str, a: MatRef<'_, f64>) -> Result<Mat<f64>, FisherError> {
    check_square_symmetric(name, a.nrows(), a.nrows(), a.ncols(), |r, c| a[(r, c)])?;
    match a.llt(Side::Lower) {
        Ok(llt) => Ok(llt.L().to_owned()),
        Err(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index }) => {
            Err(FisherError::NotPositiveDefinite {
                matrix: name,
                pivot: index,
                pivot_value: None,
            })
        }
    }
}

/// $G = L_R^{-1} H$ after checking `h` and `r`.
fn whiten(h: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Result<Mat<f64>, FisherError> {
    let m = h.nrows();
    check_finite("h", m, h.ncols(), |a, b| h[(a, b)])?;
    if r.nrows() != m || r.ncols() != m {
        return Err(FisherError::DimensionMismatch {
            matrix: "r",
            expected_rows: m,
            expected_cols: m,
            rows: r.nrows(),
            cols: r.ncols(),
        });
    }
    let l_r = checked_llt("r", r)?;
    let mut g = h.to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l_r.as_ref(),
        g.as_mut(),
        Par::Seq,
    );
    check_result(g.as_ref(), "R^-1/2 H")?;
    Ok(g)
}

/// $\tfrac12 \log\det(I + A A^\top)$ via faer's `llt`.
pub(crate) fn half_logdet_identity_plus_gram(a: MatRef<'_, f64>) -> Result<f64, FisherError> {
    let m = a.nrows();
    let gram = symmetric_gram(a);
    let mat = Mat::from_fn(m, m, |r, c| gram[(r, c)] + if r == c { 1.0 } else { 0.0 });
    half_logdet_spd(mat.as_ref(), "I + G S (G S)^T")
}

/// $\tfrac12 \log\det A$ for a symmetric positive definite $A$ via faer's `llt`.
pub(crate) fn half_logdet_spd(a: MatRef<'_, f64>, name: &'static str) -> Result<f64, FisherError> {
    check_result(a, name)?;
    let llt = a.llt(Side::Lower).map_err(|e| match e {
        faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => {
            FisherError::NotPositiveDefinite {
                matrix: name,
                pivot: index,
                pivot_value: None,
            }
        }
    })?;
    let l = llt.L();
    let half_logdet: f64 = (0..a.nrows()).map(|i| l[(i, i)].ln()).sum();
    if !half_logdet.is_finite() {
        return Err(FisherError::NonFiniteResult { quantity: name });
    }
    Ok(half_logdet)
}

/// $X = B C^{-\top}$ for lower-triangular $C$ ($C X^\top = B^\top$).
fn right_solve_lower_transpose(b: MatRef<'_, f64>, c: MatRef<'_, f64>) -> Mat<f64> {
    let mut xt = b.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(c, xt.as_mut(), Par::Seq);
    xt.transpose().to_owned()
}

/// $A A^\top$, exactly symmetric.
pub(crate) fn symmetric_gram(a: MatRef<'_, f64>) -> Mat<f64> {
    let p = a * a.transpose();
    let n = p.nrows();
    Mat::from_fn(n, n, |r, c| p[(r, c)].midpoint(p[(c, r)]))
}

/// $A^\top A$, exactly symmetric.
fn symmetric_gram_t(a: MatRef<'_, f64>) -> Mat<f64> {
    symmetric_gram(a.transpose())
}

fn row_norms(a: MatRef<'_, f64>) -> Vec<f64> {
    (0..a.nrows())
        .map(|r| {
            (0..a.ncols())
                .map(|c| a[(r, c)] * a[(r, c)])
                .sum::<f64>()
                .sqrt()
        })
        .collect()
}

fn expect_dim(name: &'static str, n: usize, a: MatRef<'_, f64>) -> Result<(), FisherError> {
    if a.nrows() != n || a.ncols() != n {
        return Err(FisherError::DimensionMismatch {
            matrix: name,
            expected_rows: n,
            expected_cols: n,
            rows: a.nrows(),
            cols: a.ncols(),
        });
    }
    Ok(())
}

fn check_result(a: MatRef<'_, f64>, quantity: &'static str) -> Result<(), FisherError> {
    for c in 0..a.ncols() {
        for r in 0..a.nrows() {
            if !a[(r, c)].is_finite() {
                return Err(FisherError::NonFiniteResult { quantity });
            }
        }
    }
    Ok(())
}
