//! The fixed-size (6-dimensional) path: validated information and a prepared pose prior.

use std::sync::LazyLock;

use nalgebra::{Matrix6, Vector6};

use crate::FisherError;
use crate::fixed6::{
    Columns6, DIM6, congruence_lower_triangular6, is_lower_triangular6, llt_identity_plus6_columns,
    llt6, right_solve_lower_transpose6_columns, row_norms6,
};
use crate::validate::{
    check_finite, check_symmetric, psd_diagonal_roots, psd_shift, shifted_correlation,
};

/// A validated 6x6 Fisher information matrix $J$: finite, symmetric and positive semidefinite
/// within [`SYMMETRY_REL_TOL`](crate::SYMMETRY_REL_TOL) and [`PSD_REL_TOL`](crate::PSD_REL_TOL),
/// stored exactly symmetric.
///
/// Validate once per view ([`Information6::try_new`]) and reuse it against any number of priors
/// (ranking, every round of greedy selection) without checking again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Information6 {
    matrix: Matrix6<f64>,
}

impl Information6 {
    /// Validates `j` and stores $\tfrac12 (J + J^\top)$.
    ///
    /// Positive semidefiniteness is tested on the correlation matrix (see
    /// [`PSD_REL_TOL`](crate::PSD_REL_TOL)), so the verdict is the same whatever the units of
    /// the tangent (metres or millimetres, radians or degrees).
    ///
    /// # Errors
    /// [`FisherError::NonFinite`], [`FisherError::NotSymmetric`],
    /// [`FisherError::NegativeDiagonal`], [`FisherError::ZeroDiagonalCoupling`] or
    /// [`FisherError::NotPositiveSemidefinite`] (with `matrix: "information"`).
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::{Matrix6, Vector6};
    /// let j = fisher::Information6::try_new(&Matrix6::from_diagonal_element(2.0)).unwrap();
    /// assert_relative_eq!(j.matrix()[(5, 5)], 2.0);
    /// assert!(fisher::Information6::try_new(&Matrix6::from_diagonal_element(-1.0)).is_err());
    /// // 1e12 m⁻² on translation does not hide an indefinite rotation block (eigenvalue -1).
    /// let mut j = Matrix6::from_diagonal(&Vector6::new(1e12, 1e12, 1e12, 1.0, 1.0, 1.0));
    /// j[(3, 4)] = 2.0;
    /// j[(4, 3)] = 2.0;
    /// assert!(matches!(
    ///     fisher::Information6::try_new(&j),
    ///     Err(fisher::FisherError::NotPositiveSemidefinite { .. })
    /// ));
    /// ```
    pub fn try_new(j: &Matrix6<f64>) -> Result<Self, FisherError> {
        const NAME: &str = "information";
        let get = |r: usize, c: usize| j[(r, c)];
        check_finite(NAME, DIM6, DIM6, get)?;
        check_symmetric(NAME, DIM6, get)?;
        let matrix = symmetrize6(j);
        let mut roots = [0.0; DIM6];
        psd_diagonal_roots(NAME, DIM6, |r, c| matrix[(r, c)], &mut roots)?;
        let shift = psd_shift(DIM6);
        let shifted = Matrix6::from_fn(|r, c| {
            shifted_correlation(r, c, matrix[(r.max(c), r.min(c))], &roots, shift)
        });
        if llt6(&shifted, NAME).is_err() {
            let correlation = shifted - Matrix6::from_diagonal_element(shift);
            return Err(FisherError::NotPositiveSemidefinite {
                matrix: NAME,
                min_eigenvalue: Some(correlation.symmetric_eigenvalues().min()),
                tolerance: shift,
            });
        }
        Ok(Self { matrix })
    }

    /// Wraps a $J = \sum_i H_i^\top H_i / \sigma^2$ as the fused kernel
    /// ([`crate::accumulate::view_information`]) returns it: positive semidefinite by
    /// construction (a sum of outer products, symmetrised), so only finiteness is checked.
    /// The definiteness test of [`Information6::try_new`] costs a square root per axis and
    /// a $6 \times 6$ Cholesky, about a fifth of a 1000-point view's fixed cost, and can
    /// only pass on such a sum; use `try_new` for a matrix from anywhere else.
    ///
    /// # Errors
    /// [`FisherError::NonFinite`] (with `matrix: "information"`).
    ///
    /// # Example
    /// ```
    /// use nalgebra::{Matrix6, Vector6};
    /// let h = Vector6::new(1.0, 0.0, 0.5, 0.0, 2.0, 0.0);
    /// let j = fisher::Information6::try_from_sum_of_outer_products(&(h * h.transpose()))?;
    /// assert_eq!(j.matrix()[(4, 2)], 1.0);
    /// let nan = Matrix6::from_element(f64::NAN);
    /// assert!(fisher::Information6::try_from_sum_of_outer_products(&nan).is_err());
    /// # Ok::<(), fisher::FisherError>(())
    /// ```
    // Inlined across the crate boundary: as a call, returning the 288-byte Result costs
    // two `memcpy`s per view.
    #[inline]
    #[allow(clippy::needless_range_loop)] // see the symmetry loop
    #[allow(clippy::eq_op)] // `x - x` on purpose: the finiteness test
    pub fn try_from_sum_of_outer_products(j: &Matrix6<f64>) -> Result<Self, FisherError> {
        // One branch-free pass over the 36 entries (no early exit, so it vectorises);
        // the located error is looked for only when it fails. Cheaper per view than
        // `check_finite`'s entry-by-entry walk, same verdict.
        // On the columns as a plain array: nalgebra's element iterator is not unrolled.
        let columns: &[[f64; DIM6]; DIM6] = &j.data.0;
        // x - x is +0 for a finite x and NaN for an infinity or a NaN, and a NaN survives
        // every sum: so the six row sums of (x - x) are all 0 exactly when every entry is
        // finite. Two vector operations per pair of entries, about 100 instructions a view
        // fewer than the `is_finite` fold (which did not vectorise as well).
        let mut nan_if_not_finite = [0.0; DIM6];
        for column in columns {
            for (acc, x) in nan_if_not_finite.iter_mut().zip(column) {
                *acc += x - x;
            }
        }
        let mut finite = true;
        for acc in nan_if_not_finite {
            finite &= acc == 0.0;
        }
        if !finite {
            check_finite("information", DIM6, DIM6, |r, c| j[(r, c)])?;
        }
        // The fused kernel's J is exactly symmetric already; midpoint(a, a) = a, so
        // skipping the symmetrisation then changes nothing (and saves ~500 instructions
        // per view). Branch-free as well.
        let mut exactly_symmetric = true;
        // j[(r, c)] = columns[c][r] against j[(c, r)] = columns[r][c], for r < c. Index
        // loops on purpose: they unroll to 15 compares, where the iterator form clippy
        // suggests (`zip`, `skip`) cost ~250 more instructions per view.
        for r in 0..DIM6 {
            for c in r + 1..DIM6 {
                exactly_symmetric &= columns[c][r] == columns[r][c];
            }
        }
        Ok(Self {
            matrix: if exactly_symmetric {
                *j
            } else {
                symmetrize6(j)
            },
        })
    }

    /// The zero information (no measurement).
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// assert_relative_eq!(fisher::Information6::zero().matrix().norm(), 0.0);
    /// ```
    pub fn zero() -> Self {
        Self {
            matrix: Matrix6::zeros(),
        }
    }

    /// Information of one scalar measurement $z = h^\top \xi + v$, $v \sim \mathcal N(0, \sigma^2)$:
    /// $J = h h^\top / \sigma^2$.
    ///
    /// # Errors
    /// [`FisherError::NonFinite`] for a non-finite `h`, or a `sigma` that is not finite and
    /// positive (reported as `matrix: "sigma_measurement"`); [`FisherError::NonFiniteResult`] on
    /// overflow.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Vector6;
    /// let j = fisher::Information6::try_from_scalar_measurement(&Vector6::x(), 0.5).unwrap();
    /// assert_relative_eq!(j.matrix()[(0, 0)], 4.0);
    /// ```
    pub fn try_from_scalar_measurement(h: &Vector6<f64>, sigma: f64) -> Result<Self, FisherError> {
        check_finite("h", DIM6, 1, |r, _| h[r])?;
        if !(sigma.is_finite() && sigma > 0.0) {
            return Err(FisherError::NonFinite {
                matrix: "sigma_measurement",
                row: 0,
                col: 0,
                value: sigma,
            });
        }
        let scaled = h / sigma;
        let matrix = scaled * scaled.transpose();
        if !matrix.iter().all(|x| x.is_finite()) {
            return Err(FisherError::NonFiniteResult {
                quantity: "h h^T / sigma^2",
            });
        }
        Ok(Self { matrix })
    }

    /// The stored (exactly symmetric) matrix $J$.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let mut m = Matrix6::identity();
    /// m[(0, 1)] = 0.5;
    /// m[(1, 0)] = 0.5 + 1e-14; // within SYMMETRY_REL_TOL: averaged
    /// let j = fisher::Information6::try_new(&m).unwrap();
    /// assert_eq!(j.matrix()[(0, 1)], j.matrix()[(1, 0)]);
    /// assert_relative_eq!(j.matrix()[(0, 1)], 0.5, max_relative = 1e-13);
    /// ```
    pub fn matrix(&self) -> &Matrix6<f64> {
        &self.matrix
    }

    /// Information of two independent measurement sets: $J_1 + J_2$ (PSD by construction).
    ///
    /// # Errors
    /// [`FisherError::NonFiniteResult`] if the sum overflows.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let a = fisher::Information6::try_new(&Matrix6::identity()).unwrap();
    /// let b = a.try_add(&a).unwrap();
    /// assert_relative_eq!(b.matrix()[(2, 2)], 2.0);
    /// ```
    pub fn try_add(&self, other: &Self) -> Result<Self, FisherError> {
        let matrix = self.matrix + other.matrix;
        if !matrix.iter().all(|x| x.is_finite()) {
            return Err(FisherError::NonFiniteResult {
                quantity: "sum of information matrices",
            });
        }
        Ok(Self { matrix })
    }

    /// Summed information of a set of views, $\sum_v J_v$ (zero for an empty set).
    ///
    /// # Errors
    /// [`FisherError::NonFiniteResult`] if the sum overflows.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let a = fisher::Information6::try_new(&Matrix6::identity()).unwrap();
    /// let total = fisher::Information6::try_sum(&[a, a, a]).unwrap();
    /// assert_relative_eq!(total.matrix().trace(), 18.0);
    /// ```
    pub fn try_sum(views: &[Self]) -> Result<Self, FisherError> {
        views
            .iter()
            .try_fold(Self::zero(), |acc, view| acc.try_add(view))
    }
}

/// What ranking needs from one candidate view, from a single factorisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewScore6 {
    /// D gain $\tfrac12 \log\det(I + \Sigma J)$ in nats.
    pub gain_nats: f64,
    /// Posterior standard deviation per tangent axis, $\sqrt{\Sigma'_{ii}}$, in the axis' unit
    /// (metres for $\rho$, radians for $\phi$).
    pub posterior_std: Vector6<f64>,
}

/// A Gaussian prior on a 6-dimensional tangent $\xi = [\rho; \phi]$, prepared for many gain
/// evaluations: it stores a square root $S$ with $\Sigma = S S^\top$.
///
/// At construction $S = L$, the lower Cholesky factor of $\Sigma$. Conditioning on information
/// $J$ replaces it by $S' = S C^{-\top}$ where $C C^\top = I + S^\top J S$, which is a square root
/// of the posterior $\Sigma' = S (I + S^\top J S)^{-1} S^\top$ (no longer triangular, which the
/// gain formulas do not need). So the posterior stays symmetric positive semidefinite by
/// construction, and updating after a chosen view costs one congruence and one 6x6 Cholesky.
///
/// Derivation: `docs/derivations/information-gain.md`, sections
/// "Sylvester's identity" and "The posterior in square-root form".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianPrior6 {
    factor: Matrix6<f64>,
    /// Whether every entry of `factor` above the diagonal is exactly 0 (always after
    /// [`GaussianPrior6::try_new`], almost never after an update): then $S^\top J S$ takes
    /// the fast path that skips $S$'s zeros. A function of `factor`, so `PartialEq` is
    /// unaffected.
    lower_triangular: bool,
}

impl GaussianPrior6 {
    /// Prepares the prior $\mathcal N(\bar\xi, \Sigma)$: checks $\Sigma$ and factors
    /// $\Sigma = L L^\top$ (hand-written 6x6 Cholesky).
    ///
    /// Any positive pivot is accepted, a test that, like pose-belief's stricter
    /// [`try_spd_cholesky6`](pose_belief::try_spd_cholesky6) behind every `PoseGaussian` (which
    /// also rejects correlation matrices singular to rounding), does not depend on units:
    /// variances of any spread are fine.
    ///
    /// # Errors
    /// [`FisherError::NonFinite`], [`FisherError::NotSymmetric`], or
    /// [`FisherError::NotPositiveDefinite`] naming the failing pivot and its value (all with
    /// `matrix: "sigma"`).
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let prior = fisher::GaussianPrior6::try_new(&Matrix6::from_diagonal_element(0.04)).unwrap();
    /// assert_relative_eq!(prior.std()[4], 0.2, epsilon = 1e-15);
    /// let mut bad = Matrix6::identity();
    /// bad[(2, 2)] = 0.0;
    /// let err = fisher::GaussianPrior6::try_new(&bad).unwrap_err();
    /// assert!(matches!(err, fisher::FisherError::NotPositiveDefinite { pivot: 2, .. }));
    /// ```
    pub fn try_new(sigma: &Matrix6<f64>) -> Result<Self, FisherError> {
        const NAME: &str = "sigma";
        let get = |r: usize, c: usize| sigma[(r, c)];
        check_finite(NAME, DIM6, DIM6, get)?;
        check_symmetric(NAME, DIM6, get)?;
        let factor = llt6(sigma, NAME)?;
        Ok(Self::from_factor_unchecked(factor))
    }

    pub(crate) fn from_factor_unchecked(factor: Matrix6<f64>) -> Self {
        Self {
            lower_triangular: is_lower_triangular6(&factor.data.0),
            factor,
        }
    }

    /// The stored square root $S$, $\Sigma = S S^\top$ (lower triangular until the first update).
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let prior = fisher::GaussianPrior6::try_new(&Matrix6::from_diagonal_element(9.0)).unwrap();
    /// assert_relative_eq!(prior.factor()[(1, 1)], 3.0);
    /// ```
    pub fn factor(&self) -> &Matrix6<f64> {
        &self.factor
    }

    /// The covariance $\Sigma = S S^\top$, exactly symmetric.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let sigma = Matrix6::from_diagonal_element(0.25);
    /// let prior = fisher::GaussianPrior6::try_new(&sigma).unwrap();
    /// assert_relative_eq!((prior.covariance() - sigma).amax(), 0.0, epsilon = 1e-15);
    /// ```
    pub fn covariance(&self) -> Matrix6<f64> {
        symmetric_product(&self.factor)
    }

    /// Standard deviation per axis, $\sqrt{\Sigma_{ii}}$ (the row norms of $S$).
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let prior = fisher::GaussianPrior6::try_new(&Matrix6::from_diagonal_element(4.0)).unwrap();
    /// assert_relative_eq!(prior.std()[0], 2.0);
    /// ```
    pub fn std(&self) -> Vector6<f64> {
        row_norms(&self.factor)
    }

    /// Cholesky factor $C$ of $I + S^\top J S$ (columns) and $\tfrac12 \log\det$ of it.
    // Always inlined: as a call (it was not inlined into `score_view`), its Result
    // and the Cholesky's are copied out once more per view.
    #[inline(always)]
    fn factor_update(&self, j: &Information6) -> Result<(Columns6, f64), FisherError> {
        // Only the lower triangle of K is read by the factorisation. With a triangular S
        // (every prior from `try_new`, so every ranking) it is all that is computed, with
        // the same bits as the general product.
        let k = if self.lower_triangular {
            congruence_lower_triangular6(&self.factor.data.0, &j.matrix.data.0)
        } else {
            (self.factor.transpose() * (j.matrix * self.factor)).data.0
        };
        match llt_identity_plus6_columns(&k) {
            Ok((c, half_logdet)) if half_logdet.is_finite() => Ok((c, half_logdet)),
            _ => Err(FisherError::NonFiniteResult {
                quantity: "I + S^T J S",
            }),
        }
    }

    /// The updated square root $S' = S C^{-\top}$.
    #[inline(always)]
    fn updated_factor(&self, c: &Columns6) -> Self {
        Self::from_factor_unchecked(Matrix6::from_data(nalgebra::ArrayStorage(
            right_solve_lower_transpose6_columns(&self.factor.data.0, c),
        )))
    }

    /// D gain of one view (the entropy reduction of the Gaussian), in nats:
    ///
    /// $$
    /// \Delta H = \tfrac12 \log\det(I + \Sigma J) = \tfrac12 \log\det(I + S^\top J S),
    /// $$
    ///
    /// the second form (Sylvester's determinant identity) being symmetric positive definite, so it
    /// is what is factored. Cost: one 6x6 congruence and one 6x6 Cholesky, no allocation.
    /// Invariant under a change of tangent convention. Derivation:
    /// `docs/derivations/information-gain.md`.
    ///
    /// # Errors
    /// [`FisherError::NonFiniteResult`] if extreme inputs overflow.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::{Matrix6, Vector6};
    /// // Rank-1 information h h^T / s^2 gives 1/2 ln(1 + h^T Sigma h / s^2).
    /// let sigma = Matrix6::from_diagonal_element(0.01);
    /// let prior = fisher::GaussianPrior6::try_new(&sigma).unwrap();
    /// let h = Vector6::new(1.0, 0.0, 2.0, 0.0, 0.0, 0.0);
    /// let j = fisher::Information6::try_from_scalar_measurement(&h, 0.1).unwrap();
    /// let expected = 0.5 * (1.0 + (h.transpose() * sigma * h)[0] / 0.01).ln();
    /// assert_relative_eq!(prior.gain_nats(&j).unwrap(), expected, max_relative = 1e-14);
    /// ```
    pub fn gain_nats(&self, j: &Information6) -> Result<f64, FisherError> {
        self.factor_update(j).map(|(_, gain)| gain)
    }

    /// Gain and posterior standard deviations of one view, from one factorisation: what view
    /// ranking calls once per candidate.
    ///
    /// $\Sigma'_{ii}$ are the squared row norms of $S' = S C^{-\top}$ with
    /// $C C^\top = I + S^\top J S$. Derivation: `docs/derivations/information-gain.md`, section 4.
    ///
    /// # Errors
    /// As [`GaussianPrior6::gain_nats`].
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// // Diagonal case: sigma'_i = (1/s_i + j_i)^(-1/2).
    /// let prior = fisher::GaussianPrior6::try_new(&Matrix6::from_diagonal_element(4.0)).unwrap();
    /// let j = fisher::Information6::try_new(&Matrix6::from_diagonal_element(0.75)).unwrap();
    /// let score = prior.score_view(&j).unwrap();
    /// assert_relative_eq!(score.posterior_std[3], 1.0, max_relative = 1e-14);
    /// assert_relative_eq!(score.gain_nats, 6.0 * 0.5 * 4f64.ln(), max_relative = 1e-14);
    /// ```
    pub fn score_view(&self, j: &Information6) -> Result<ViewScore6, FisherError> {
        // Compiled with the widest instruction set the CPU has (pulp's runtime dispatch,
        // detected once per process): outside it the 6×6 arithmetic is SSE2 only, two
        // lanes. The same operations in the same order either way, so the same bits (Rust
        // never fuses a multiply and an add into an FMA unless told to).
        static ARCH: LazyLock<pulp::Arch> = LazyLock::new(pulp::Arch::new);
        ARCH.dispatch(ScoreView { prior: self, j })
    }

    /// [`GaussianPrior6::score_view`]'s arithmetic, inlined into whichever instruction set
    /// runs it.
    #[inline(always)]
    fn score_view_here(&self, j: &Information6) -> Result<ViewScore6, FisherError> {
        let (c, gain_nats) = self.factor_update(j)?;
        // Σ'_rr is the squared norm of row r of S' = S C^{-T}: column i of S' is
        // (s_i - Σ_{m<i} c_im s'_m) / c_ii with s_i column i of S, so the substitution runs
        // on whole columns and the norms accumulate across them, both vectorised over r.
        let posterior_factor = right_solve_lower_transpose6_columns(&self.factor.data.0, &c);
        Ok(ViewScore6 {
            gain_nats,
            posterior_std: Vector6::from(row_norms6(&posterior_factor)),
        })
    }

    /// The prepared posterior after information $J$:
    /// $\Sigma' = (\Sigma^{-1} + J)^{-1} = S (I + S^\top J S)^{-1} S^\top$, stored as
    /// $S' = S C^{-\top}$. Derivation: `docs/derivations/information-gain.md`, section 4.
    ///
    /// # Errors
    /// As [`GaussianPrior6::gain_nats`].
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let prior = fisher::GaussianPrior6::try_new(&Matrix6::from_diagonal_element(2.0)).unwrap();
    /// let j = fisher::Information6::try_new(&Matrix6::from_diagonal_element(0.5)).unwrap();
    /// let post = prior.posterior(&j).unwrap();
    /// assert_relative_eq!((post.covariance() - Matrix6::identity()).amax(), 0.0, epsilon = 1e-14);
    /// ```
    pub fn posterior(&self, j: &Information6) -> Result<Self, FisherError> {
        let (c, _) = self.factor_update(j)?;
        Ok(self.updated_factor(&c))
    }

    /// Conditions this prior on a chosen view in place and returns that view's gain in nats
    /// (the marginal gain given everything conditioned on before). On error `self` is unchanged.
    /// Derivation: `docs/derivations/information-gain.md`, sections 4 and 5.
    ///
    /// # Errors
    /// As [`GaussianPrior6::gain_nats`].
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let mut belief = fisher::GaussianPrior6::try_new(&Matrix6::identity()).unwrap();
    /// let j = fisher::Information6::try_new(&Matrix6::identity()).unwrap();
    /// // Chain rule: ln 2 * 3 then (ln 3 - ln 2) * 3, summing to 3 ln 3 = gain of 2J at once.
    /// let first = belief.condition(&j).unwrap();
    /// let second = belief.condition(&j).unwrap();
    /// assert_relative_eq!(first + second, 3.0 * 3f64.ln(), max_relative = 1e-14);
    /// ```
    pub fn condition(&mut self, j: &Information6) -> Result<f64, FisherError> {
        let (c, gain) = self.factor_update(j)?;
        *self = self.updated_factor(&c);
        Ok(gain)
    }

    /// Posterior covariance $\Sigma' = S' S'^\top$, exactly symmetric and positive semidefinite.
    ///
    /// # Errors
    /// As [`GaussianPrior6::gain_nats`].
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let sigma = Matrix6::from_diagonal_element(2.0);
    /// let prior = fisher::GaussianPrior6::try_new(&sigma).unwrap();
    /// let j = fisher::Information6::try_new(&Matrix6::from_diagonal_element(1.5)).unwrap();
    /// let expected = (sigma.try_inverse().unwrap() + j.matrix()).try_inverse().unwrap();
    /// let post = prior.posterior_covariance(&j).unwrap();
    /// assert_relative_eq!((post - expected).amax(), 0.0, epsilon = 1e-14);
    /// ```
    pub fn posterior_covariance(&self, j: &Information6) -> Result<Matrix6<f64>, FisherError> {
        self.posterior(j).map(|p| p.covariance())
    }

    /// Gain of a set of views: the gain of their summed information,
    /// $\tfrac12 \log\det(I + \Sigma \sum_{v \in A} J_v)$ (section 1 of `docs/derivations/information-gain.md`).
    ///
    /// # Errors
    /// As [`GaussianPrior6::gain_nats`] and [`Information6::try_sum`].
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let prior = fisher::GaussianPrior6::try_new(&Matrix6::identity()).unwrap();
    /// let j = fisher::Information6::try_new(&Matrix6::identity()).unwrap();
    /// assert_relative_eq!(prior.set_gain_nats(&[j, j]).unwrap(), 3.0 * 3f64.ln(),
    ///     max_relative = 1e-14);
    /// assert_eq!(prior.set_gain_nats(&[]).unwrap(), 0.0);
    /// ```
    pub fn set_gain_nats(&self, views: &[Information6]) -> Result<f64, FisherError> {
        self.gain_nats(&Information6::try_sum(views)?)
    }

    /// Marginal gain of one more view given a set already taken:
    ///
    /// $$
    /// \Delta(v \mid A) = \tfrac12 \log\det(I + \Sigma_A J_v) = f(A \cup \lbrace v \rbrace) - f(A),
    /// $$
    ///
    /// with $\Sigma_A$ the posterior after $A$. Greedy selection should rather keep a conditioned
    /// prior ([`GaussianPrior6::condition`]) and call [`GaussianPrior6::gain_nats`] on it; this
    /// is the one-shot form. Derivation: `docs/derivations/information-gain.md`, section 5.
    ///
    /// # Errors
    /// As [`GaussianPrior6::set_gain_nats`].
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let prior = fisher::GaussianPrior6::try_new(&Matrix6::identity()).unwrap();
    /// let j = fisher::Information6::try_new(&Matrix6::identity()).unwrap();
    /// let marginal = prior.marginal_gain_nats(&[j], &j).unwrap();
    /// let difference = prior.set_gain_nats(&[j, j]).unwrap() - prior.set_gain_nats(&[j]).unwrap();
    /// assert_relative_eq!(marginal, difference, max_relative = 1e-13);
    /// ```
    pub fn marginal_gain_nats(
        &self,
        set: &[Information6],
        view: &Information6,
    ) -> Result<f64, FisherError> {
        self.posterior(&Information6::try_sum(set)?)?
            .gain_nats(view)
    }

    /// The same prior on the dynamic (faer) path.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let prior = fisher::GaussianPrior6::try_new(&Matrix6::from_diagonal_element(4.0)).unwrap();
    /// let dynamic = prior.to_dynamic();
    /// assert_eq!(dynamic.dim(), 6);
    /// assert_relative_eq!(dynamic.covariance()[(5, 5)], 4.0);
    /// ```
    pub fn to_dynamic(&self) -> crate::GaussianPrior {
        crate::GaussianPrior::from_factor_unchecked(faer::Mat::from_fn(DIM6, DIM6, |r, c| {
            self.factor[(r, c)]
        }))
    }
}

/// [`GaussianPrior6::score_view`] as a `pulp` operation, so that its body is compiled
/// inside the dispatched instruction set's `target_feature` function.
struct ScoreView<'a> {
    prior: &'a GaussianPrior6,
    j: &'a Information6,
}

impl pulp::WithSimd for ScoreView<'_> {
    type Output = Result<ViewScore6, FisherError>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        self.prior.score_view_here(self.j)
    }
}

/// $A A^\top$ computed as an exactly symmetric matrix.
pub(crate) fn symmetric_product(a: &Matrix6<f64>) -> Matrix6<f64> {
    symmetrize6(&(a * a.transpose()))
}

/// $\tfrac12 (A + A^\top)$ with [`f64::midpoint`], which cannot overflow (`a + b` turns two
/// entries of 1e308 into infinity) and equals `(a + b) / 2` otherwise.
pub(crate) fn symmetrize6(a: &Matrix6<f64>) -> Matrix6<f64> {
    Matrix6::from_fn(|r, c| a[(r, c)].midpoint(a[(c, r)]))
}

fn row_norms(a: &Matrix6<f64>) -> Vector6<f64> {
    Vector6::from_fn(|r, _| a.row(r).norm())
}
