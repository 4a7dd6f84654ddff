//! A covariance prepared for cheap per-view gains, and the validation of a
//! view's information matrix, shared by the scorer and set selection.

use fisher::{GaussianPrior6, Information6};
use nalgebra::Matrix6;

use crate::NbvError;

/// Tangent dimension of SE(3).
const DIM: usize = 6;

/// A thin wrapper over [`fisher::GaussianPrior6`] (square-root form,
/// $\tfrac12 \log\det(I + \Sigma J) = \tfrac12 \log\det(I + S^\top J S)$ with
/// $\Sigma = S S^\top$) that maps its errors into [`NbvError`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct PreparedCovariance {
    prior: GaussianPrior6,
}

impl PreparedCovariance {
    pub(crate) fn new(covariance: &Matrix6<f64>) -> Result<Self, NbvError> {
        let prior =
            GaussianPrior6::try_new(covariance).map_err(|source| NbvError::InvalidCovariance {
                context: "",
                source,
            })?;
        Ok(Self { prior })
    }

    /// $\tfrac12 \log\det(I + \Sigma J)$ in nats.
    ///
    /// Errors: [`NbvError::GainNotComputable`] naming `view()` (built only on
    /// failure, so the hot path does not allocate) when the factorisation
    /// fails, which validated inputs cause only by overflow.
    pub(crate) fn gain_nats(
        &self,
        information: &Information6,
        view: impl FnOnce() -> String,
    ) -> Result<f64, NbvError> {
        self.prior
            .gain_nats(information)
            .map_err(|source| NbvError::GainNotComputable {
                view: view(),
                source,
            })
    }

    /// The gain and the posterior standard deviations from one factorisation.
    pub(crate) fn score_view(
        &self,
        information: &Information6,
    ) -> Result<(f64, [f64; DIM]), fisher::FisherError> {
        let score = self.prior.score_view(information)?;
        let mut std = [0.0; DIM];
        std.copy_from_slice(score.posterior_std.as_slice());
        Ok((score.gain_nats, std))
    }

    /// The posterior after `information`, prepared.
    pub(crate) fn posterior(&self, information: &Information6) -> Result<Self, NbvError> {
        let prior =
            self.prior
                .posterior(information)
                .map_err(|source| NbvError::InvalidCovariance {
                    context: "posterior: ",
                    source,
                })?;
        Ok(Self { prior })
    }

    /// $\sqrt{\mathrm{diag}(\Sigma)}$.
    pub(crate) fn std(&self) -> [f64; DIM] {
        let mut out = [0.0; DIM];
        out.copy_from_slice(self.prior.std().as_slice());
        out
    }
}

/// Validates a view's information matrix from the fused kernel: finite (it is a sum of
/// outer products, so positive semidefinite by construction; see
/// [`Information6::try_from_sum_of_outer_products`]).
// Inlined into the scorer: as a call, its 288-byte Result is copied out once per view.
#[inline]
pub(crate) fn kernel_information(
    id: &str,
    index: usize,
    j: &Matrix6<f64>,
) -> Result<Information6, NbvError> {
    Information6::try_from_sum_of_outer_products(j).map_err(|source| NbvError::InvalidInformation {
        id: id.to_string(),
        index,
        source,
    })
}

/// Validates a view's information matrix given by a caller (finite, symmetric, PSD).
pub(crate) fn validated_information(
    id: &str,
    index: usize,
    j: &Matrix6<f64>,
) -> Result<Information6, NbvError> {
    Information6::try_new(j).map_err(|source| NbvError::InvalidInformation {
        id: id.to_string(),
        index,
        source,
    })
}
