//! Design criteria behind one interface: D (entropy), A (weighted trace), E (weighted smallest
//! information eigenvalue) and task-directed (a subspace of the state).
//!
//! Only the D gain is independent of how the tangent is parametrised. A, E and task gains
//! compare numbers across axes, so they depend on units (metres vs radians) and on the tangent
//! convention; they take explicit weights or an explicit selection. Derivation and discussion:
//! `docs/derivations/information-gain.md`, "Other criteria".

use faer::{Mat, MatRef, Side};
use nalgebra::Matrix6;

use crate::fixed6::DIM6;
use crate::prior::symmetric_gram;
use crate::prior6::symmetric_product;
use crate::validate::{check_finite, check_weights};
use crate::{FisherError, GaussianPrior, GaussianPrior6, Information, Information6};

/// A design criterion: how much better the posterior after information $J$ is than the prior.
///
/// Weights $w_i > 0$ have units of $1/\text{unit}_i^2$: choose $w_i = 1/u_i^2$ where $u_i$ is the
/// error on axis $i$ you consider as bad as $u_k$ on axis $k$ (e.g. $u = 0.01$ m for $\rho$ and
/// $u = 0.02$ rad for $\phi$). They act as the scaled state $\tilde\theta_i = \sqrt{w_i}\theta_i$,
/// $\tilde\Sigma = W^{1/2} \Sigma W^{1/2}$, $W = \operatorname{diag}(w)$.
#[derive(Debug, Clone, PartialEq)]
pub enum Criterion {
    /// D-optimality, the entropy reduction in nats:
    /// $\tfrac12 \log\det(I + \Sigma J) = \tfrac12\log\det\Sigma - \tfrac12\log\det\Sigma'$.
    /// Unit-free and invariant under any invertible change of tangent coordinates.
    D,
    /// A-optimality, the reduction of the weighted trace,
    /// $\operatorname{tr}(W\Sigma) - \operatorname{tr}(W\Sigma') = \operatorname{tr}(W \Sigma' J \Sigma)$
    /// (computed in the second, cancellation-free form). Units: those of $w_i \Sigma_{ii}$
    /// (dimensionless with $w_i = 1/u_i^2$). Depends on units and on the tangent convention.
    A {
        /// One weight per state axis, finite and $> 0$.
        weights: Vec<f64>,
    },
    /// E-optimality, the increase of the smallest eigenvalue of the weighted information
    /// $\tilde\Lambda = W^{-1/2} \Sigma^{-1} W^{-1/2}$:
    /// $\lambda_{\min}(\tilde\Lambda') - \lambda_{\min}(\tilde\Lambda) =
    /// 1/\lambda_{\max}(\tilde\Sigma') - 1/\lambda_{\max}(\tilde\Sigma)$.
    /// Depends on units and on the tangent convention.
    E {
        /// One weight per state axis, finite and $> 0$.
        weights: Vec<f64>,
    },
    /// Task-directed: the entropy reduction of the $k$-dimensional quantity $T\theta$ only,
    /// $\tfrac12\log\det(T\Sigma T^\top) - \tfrac12\log\det(T\Sigma' T^\top)$, for a full-row-rank
    /// $k \times n$ selection $T$ (e.g. the three translation rows of $I_6$). Invariant under
    /// $T \mapsto A T$ for invertible $A$, hence under per-axis units when $T$ selects axes; a
    /// row mixing metres and radians depends on their units, and $T$ must be re-expressed under
    /// a change of tangent convention.
    ///
    /// Computed without cancellation against $\log\det\Sigma$ by the chain rule of mutual
    /// information, $I(T\theta; z) = I(\theta; z) - I(\theta; z \mid T\theta)$: the D gain minus
    /// the D gain against the prior conditioned on exact $T\theta$, whose square root is
    /// $S (I - QQ^\top)$ with $Q$ an orthonormal basis of the columns of $S^\top T^\top$. A
    /// selection whose rows are dependent under the prior (see [`TASK_RANK_REL_TOL`]) is an error.
    Task {
        /// The $k \times n$ selection $T$, $1 \le k \le n$.
        selection: Mat<f64>,
    },
}

impl Criterion {
    /// Short name: `"D"`, `"A"`, `"E"` or `"task"`.
    ///
    /// # Example
    /// ```
    /// assert_eq!(fisher::Criterion::D.name(), "D");
    /// approx::assert_relative_eq!(fisher::Criterion::D.name().len() as f64, 1.0);
    /// ```
    pub fn name(&self) -> &'static str {
        match self {
            Self::D => "D",
            Self::A { .. } => "A",
            Self::E { .. } => "E",
            Self::Task { .. } => "task",
        }
    }

    /// The criterion's gain for information $J$ on the general ($n$-dimensional, faer) path
    /// (formulas on the variants; `docs/derivations/information-gain.md`, section 7).
    ///
    /// # Errors
    /// [`FisherError::DimensionMismatch`] if $J$, the weights or the selection do not match $n$;
    /// [`FisherError::InvalidWeight`]; [`FisherError::NonFinite`] for the selection;
    /// [`FisherError::NotPositiveDefinite`] (`"T sigma T^T"`) for a rank-deficient selection;
    /// [`FisherError::NonFiniteResult`] on overflow.
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// let prior = fisher::GaussianPrior::try_new(faer::mat![[4.0, 0.0], [0.0, 1.0]].as_ref())
    ///     .unwrap();
    /// let j = fisher::Information::try_new(faer::mat![[0.75, 0.0], [0.0, 0.0]].as_ref())
    ///     .unwrap();
    /// // Posterior variance on axis 0: 1 / (1/4 + 3/4) = 1, so the trace drops by 3.
    /// let a = fisher::Criterion::A { weights: vec![1.0, 1.0] };
    /// assert_relative_eq!(a.gain(&prior, &j).unwrap(), 3.0, max_relative = 1e-14);
    /// // Smallest information eigenvalue: 1/4 before, min(1, 1) = 1 after.
    /// let e = fisher::Criterion::E { weights: vec![1.0, 1.0] };
    /// assert_relative_eq!(e.gain(&prior, &j).unwrap(), 0.75, max_relative = 1e-12);
    /// ```
    pub fn gain(&self, prior: &GaussianPrior, j: &Information) -> Result<f64, FisherError> {
        let n = prior.dim();
        match self {
            Self::D => prior.gain_nats(j),
            Self::A { weights } => {
                check_weights("A", n, weights)?;
                let post = prior.posterior_covariance(j)?;
                let sigma = prior.covariance();
                let p = post.as_ref() * j.matrix();
                let value: f64 = (0..n)
                    .map(|r| weights[r] * (0..n).map(|k| p[(r, k)] * sigma[(k, r)]).sum::<f64>())
                    .sum();
                finite(value, "A gain")
            }
            Self::E { weights } => {
                check_weights("E", n, weights)?;
                let post = prior.posterior(j)?;
                let before = lambda_max_weighted(prior.factor(), weights)?;
                let after = lambda_max_weighted(post.factor(), weights)?;
                finite(1.0 / after - 1.0 / before, "E gain")
            }
            Self::Task { selection } => {
                check_selection(selection.as_ref(), n)?;
                let conditioned = condition_on_selection(selection.as_ref(), prior.factor())?;
                let total = prior.gain_nats(j)?;
                let rest = GaussianPrior::from_factor_unchecked(conditioned).gain_nats(j)?;
                finite((total - rest).max(0.0), "task gain")
            }
        }
    }

    /// The criterion's gain on the fixed-size 6x6 path (no allocation).
    ///
    /// # Errors
    /// As [`Criterion::gain`], with $n = 6$ (a task selection has at most 6 rows).
    ///
    /// # Example
    /// ```
    /// use approx::assert_relative_eq;
    /// use nalgebra::Matrix6;
    /// let prior = fisher::GaussianPrior6::try_new(&Matrix6::from_diagonal_element(4.0)).unwrap();
    /// let j = fisher::Information6::try_new(&Matrix6::from_diagonal_element(0.75)).unwrap();
    /// // Translation only: 3 of the 6 axes, each 1/2 ln 4.
    /// let mut t = faer::Mat::<f64>::zeros(3, 6);
    /// for i in 0..3 { t[(i, i)] = 1.0; }
    /// let task = fisher::Criterion::Task { selection: t };
    /// assert_relative_eq!(task.gain6(&prior, &j).unwrap(), 1.5 * 4f64.ln(), max_relative = 1e-14);
    /// ```
    pub fn gain6(&self, prior: &GaussianPrior6, j: &Information6) -> Result<f64, FisherError> {
        match self {
            Self::D => prior.gain_nats(j),
            Self::A { weights } => {
                check_weights("A", DIM6, weights)?;
                let post = prior.posterior_covariance(j)?;
                let p = post * j.matrix() * prior.covariance();
                let value: f64 = (0..DIM6).map(|r| weights[r] * p[(r, r)]).sum();
                finite(value, "A gain")
            }
            Self::E { weights } => {
                check_weights("E", DIM6, weights)?;
                let post = prior.posterior(j)?;
                let scale = |s: &Matrix6<f64>| {
                    let scaled = Matrix6::from_fn(|r, c| weights[r].sqrt() * s[(r, c)]);
                    symmetric_product(&scaled).symmetric_eigenvalues().max()
                };
                let before = scale(prior.factor());
                let after = scale(post.factor());
                finite(1.0 / after - 1.0 / before, "E gain")
            }
            Self::Task { selection } => {
                check_selection(selection.as_ref(), DIM6)?;
                let conditioned = condition_on_selection6(selection.as_ref(), prior.factor())?;
                let total = prior.gain_nats(j)?;
                let rest = GaussianPrior6::from_factor_unchecked(conditioned).gain_nats(j)?;
                finite((total - rest).max(0.0), "task gain")
            }
        }
    }
}

/// Relative threshold for a rank-deficient task selection: after Gram-Schmidt against the
/// earlier rows, row $i$ of $T S$ must keep more than this fraction of its norm. Below it the
/// selected quantities are (numerically) linearly dependent under the prior.
pub const TASK_RANK_REL_TOL: f64 = 1e-10;

/// Square root of the prior conditioned on exact knowledge of $T\theta$:
/// $S_c = S (I - Q Q^\top)$ with $Q$ an orthonormal basis of the columns of $B = S^\top T^\top$,
/// so that $S_c S_c^\top = \Sigma - \Sigma T^\top (T \Sigma T^\top)^{-1} T \Sigma$.
fn condition_on_selection6(
    selection: MatRef<'_, f64>,
    factor: &Matrix6<f64>,
) -> Result<Matrix6<f64>, FisherError> {
    let k = selection.nrows();
    let t = Matrix6::from_fn(|r, c| if r < k { selection[(r, c)] } else { 0.0 });
    let b = factor.transpose() * t.transpose();
    let mut q = Matrix6::<f64>::zeros();
    for col in 0..k {
        let mut v = b.column(col).into_owned();
        let norm0 = v.norm();
        // Two passes of modified Gram-Schmidt ("twice is enough").
        for _ in 0..2 {
            for p in 0..col {
                let d = q.column(p).dot(&v);
                v -= q.column(p) * d;
            }
        }
        let norm = v.norm();
        if !(norm > TASK_RANK_REL_TOL * norm0 && norm.is_finite()) {
            return Err(rank_deficient(col, norm, norm0));
        }
        q.set_column(col, &(v / norm));
    }
    Ok(factor * (Matrix6::identity() - q * q.transpose()))
}

/// The dynamic counterpart of [`condition_on_selection6`].
fn condition_on_selection(
    selection: MatRef<'_, f64>,
    factor: MatRef<'_, f64>,
) -> Result<Mat<f64>, FisherError> {
    let n = factor.nrows();
    let k = selection.nrows();
    let b = factor.transpose() * selection.transpose();
    let mut q = Mat::<f64>::zeros(n, k);
    for col in 0..k {
        let mut v: Vec<f64> = (0..n).map(|r| b[(r, col)]).collect();
        let norm0 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        for _ in 0..2 {
            for p in 0..col {
                let d: f64 = (0..n).map(|r| q[(r, p)] * v[r]).sum();
                for (r, x) in v.iter_mut().enumerate() {
                    *x -= q[(r, p)] * d;
                }
            }
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(norm > TASK_RANK_REL_TOL * norm0 && norm.is_finite()) {
            return Err(rank_deficient(col, norm, norm0));
        }
        for (r, x) in v.iter().enumerate() {
            q[(r, col)] = x / norm;
        }
    }
    let qqt = q.as_ref() * q.transpose();
    let projector = Mat::from_fn(n, n, |r, c| if r == c { 1.0 } else { 0.0 } - qqt[(r, c)]);
    Ok(factor * projector)
}

fn rank_deficient(row: usize, norm: f64, norm0: f64) -> FisherError {
    FisherError::NotPositiveDefinite {
        matrix: "T sigma T^T",
        pivot: row,
        pivot_value: Some(if norm0 > 0.0 {
            (norm / norm0).powi(2)
        } else {
            0.0
        }),
    }
}

/// $\lambda_{\max}(W^{1/2} S S^\top W^{1/2})$ on the dynamic path.
fn lambda_max_weighted(factor: MatRef<'_, f64>, weights: &[f64]) -> Result<f64, FisherError> {
    let n = factor.nrows();
    let scaled = Mat::from_fn(n, factor.ncols(), |r, c| weights[r].sqrt() * factor[(r, c)]);
    let gram = symmetric_gram(scaled.as_ref());
    let eigenvalues =
        gram.self_adjoint_eigenvalues(Side::Lower)
            .map_err(|_| FisherError::NonFiniteResult {
                quantity: "eigenvalues of the weighted covariance",
            })?;
    Ok(eigenvalues.into_iter().fold(f64::NEG_INFINITY, f64::max))
}

fn check_selection(selection: MatRef<'_, f64>, n: usize) -> Result<(), FisherError> {
    let k = selection.nrows();
    if selection.ncols() != n || k == 0 || k > n {
        return Err(FisherError::DimensionMismatch {
            matrix: "selection",
            expected_rows: k.clamp(1, n),
            expected_cols: n,
            rows: k,
            cols: selection.ncols(),
        });
    }
    check_finite("selection", k, n, |r, c| selection[(r, c)])
}

fn finite(value: f64, quantity: &'static str) -> Result<f64, FisherError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(FisherError::NonFiniteResult { quantity })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_and_dynamic_criteria_agree() {
        let b = Matrix6::from_fn(|i, j| (((i * 5 + j * 3) % 7) as f64 - 3.0) * 0.1);
        let sigma = b * b.transpose() + Matrix6::from_diagonal_element(0.05);
        let h = Matrix6::from_fn(|i, j| ((i + 2 * j) % 4) as f64 - 1.5);
        let j6 = Information6::try_new(&(h.transpose() * h)).unwrap();
        let prior6 = GaussianPrior6::try_new(&sigma).unwrap();
        let prior = prior6.to_dynamic();
        let j: Information = j6.into();
        let weights = vec![1.0, 2.0, 3.0, 100.0, 200.0, 300.0];
        let mut t = Mat::<f64>::zeros(2, 6);
        t[(0, 1)] = 1.0;
        t[(1, 4)] = 2.0;
        t[(1, 0)] = 0.5;
        for criterion in [
            Criterion::D,
            Criterion::A {
                weights: weights.clone(),
            },
            Criterion::E { weights },
            Criterion::Task { selection: t },
        ] {
            let fixed = criterion.gain6(&prior6, &j6).unwrap();
            let dynamic = criterion.gain(&prior, &j).unwrap();
            assert!(fixed > 0.0, "{} gain {fixed}", criterion.name());
            approx::assert_relative_eq!(fixed, dynamic, max_relative = 1e-10);
        }
    }
}
