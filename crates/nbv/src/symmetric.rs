//! The symmetry hook of the one scorer: a view's information and a belief's covariance
//! carried into the quotient by the object's continuous symmetries before the gain.
//!
//! With a [`SymmetryQuotient`] (from [`fisher::symmetry::ObjectSymmetries::quotient`]) the
//! gain of a view is $\tfrac12\log\det(I + P\Sigma P^\top I_v)$ with $I_v$ the efficient
//! information about $y = P\xi$ (`docs/derivations/symmetry.md`). Both factors are formed
//! here in fisher's padded 6×6 form, so that the prepared prior, the per-view gain, the
//! posterior standard deviations and set selection's sums run the ordinary code unchanged;
//! without a quotient every function here returns its input, bit for bit.

use fisher::Information6;
use fisher::symmetry::SymmetryQuotient;
use nalgebra::Matrix6;
use pose_belief::PoseGaussian;

use crate::NbvError;

/// Tangent dimension of SE(3).
const DIM: usize = 6;

/// The covariance the gain sees: `covariance` itself, or the padded quotient covariance
/// $\operatorname{blockdiag}(P\Sigma P^\top, I)$.
pub(crate) fn scoring_covariance(
    quotient: Option<&SymmetryQuotient>,
    covariance: &Matrix6<f64>,
) -> Matrix6<f64> {
    match quotient {
        None => *covariance,
        Some(q) => q.covariance(covariance),
    }
}

/// The information the gain sees with a quotient: the padded efficient information
/// $\operatorname{blockdiag}(I_v, 0)$, validated again (it is PSD in exact arithmetic; the
/// check catches overflow). Without a quotient the scorer uses the kernel's J as it is.
pub(crate) fn quotient_information(
    q: &SymmetryQuotient,
    id: &str,
    index: usize,
    information: &Information6,
) -> Result<Information6, NbvError> {
    let invalid = |source| NbvError::InvalidInformation {
        id: id.to_string(),
        index,
        source,
    };
    let efficient = q
        .efficient_information(information.matrix())
        .map_err(invalid)?;
    Information6::try_new(&efficient).map_err(invalid)
}

/// The entropy of `belief` over the quotient, [`SymmetryQuotient::entropy_nats`], with its
/// error as this crate's.
pub(crate) fn quotient_entropy(
    quotient: &SymmetryQuotient,
    belief: &PoseGaussian,
) -> Result<f64, NbvError> {
    quotient
        .entropy_nats(belief.covariance())
        .map_err(|source| NbvError::InvalidCovariance {
            context: "quotient entropy: ",
            source,
        })
}

/// The entropy a ranking reports for `belief`: the full tangent's, or the quotient's.
pub(crate) fn reported_entropy(
    quotient: Option<&SymmetryQuotient>,
    belief: &PoseGaussian,
) -> Result<f64, NbvError> {
    match quotient {
        None => Ok(belief.entropy_nats()),
        Some(q) => quotient_entropy(q, belief),
    }
}

/// Names of the tangent axes, in the order of ξ = [ρ; φ]: what `std_axes` holds in the
/// JSON of a ranking or selection without a continuous symmetry.
///
/// ```
/// assert_eq!(nbv::TANGENT_AXES[0], "rho_x");
/// assert_eq!(nbv::TANGENT_AXES[5], "phi_z");
/// ```
pub const TANGENT_AXES: [&str; DIM] = ["rho_x", "rho_y", "rho_z", "phi_x", "phi_y", "phi_z"];

/// The axes of [`reported_std`]'s entries: [`TANGENT_AXES`], or the quotient's coordinate
/// names ([`SymmetryQuotient::coordinate_names`]) followed by `None` for the padding.
pub(crate) fn reported_axes(quotient: Option<&SymmetryQuotient>) -> [Option<&'static str>; DIM] {
    match quotient {
        None => TANGENT_AXES.map(Some),
        Some(q) => {
            let names = q.coordinate_names();
            std::array::from_fn(|i| names.get(i).copied())
        }
    }
}

/// Standard deviations to report: the tangent's six, or the quotient's $m$ followed by
/// zeros (the symmetry coordinates carry no uncertainty that any view or metric sees).
pub(crate) fn reported_std(quotient: Option<&SymmetryQuotient>, std: [f64; DIM]) -> [f64; DIM] {
    match quotient {
        None => std,
        Some(q) => {
            let mut out = [0.0; DIM];
            out[..q.dim()].copy_from_slice(&std[..q.dim()]);
            out
        }
    }
}
