//! The Rust crates' errors as Python exceptions, with the Rust message.
//!
//! - `ValueError`: the input is at fault (a malformed scene, a covariance that is not
//!   positive definite, a pose that is not rigid, an unknown view id, a bad option), so
//!   changing the input fixes it. Errors a scene explains in its own terms
//!   ([`nbv_scene::scene::Scene::explain`], naming the field to change) are of this kind.
//! - `RuntimeError`: a numerical failure of a computation on accepted input (a gain or an
//!   information matrix that overflowed, a Gauss–Newton Hessian that is not positive
//!   definite, a thread pool that could not be built).

use nbv::NbvError;
use nbv_active::ActiveError;
use nbv_scene::SceneError;
use pyo3::PyErr;
use pyo3::exceptions::{PyRuntimeError, PyValueError};

/// Which Python exception an error becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// `ValueError`.
    BadInput,
    /// `RuntimeError`.
    Numerical,
}

/// The kind of a ranking-core error.
pub(crate) fn nbv_kind(e: &NbvError) -> Kind {
    match e {
        NbvError::InvalidInformation { .. }
        | NbvError::NonFiniteGain { .. }
        | NbvError::GainNotComputable { .. }
        | NbvError::ScoreOverflow { .. }
        | NbvError::SelectionOverflow { .. }
        | NbvError::ThreadPool { .. } => Kind::Numerical,
        _ => Kind::BadInput,
    }
}

/// The kind of a loop error.
pub(crate) fn active_kind(e: &ActiveError) -> Kind {
    match e {
        ActiveError::Ranking(inner) => nbv_kind(inner),
        ActiveError::NotPositiveDefinite { .. }
        | ActiveError::DegenerateView { .. }
        | ActiveError::CostOverflow { .. } => Kind::Numerical,
        // A non-finite Gauss–Newton step; other `NonFinite` fields are inputs.
        ActiveError::NonFinite { field } if field.contains("Gauss") => Kind::Numerical,
        _ => Kind::BadInput,
    }
}

/// The kind of a scene error: a field the scene names is the input's fault; the ranking
/// core's and the loop's errors keep their own kind.
pub(crate) fn scene_kind(e: &SceneError) -> Kind {
    match e {
        SceneError::Ranking(inner) => nbv_kind(inner),
        SceneError::Active(inner) => active_kind(inner),
        _ => Kind::BadInput,
    }
}

pub(crate) fn to_py(kind: Kind, message: String) -> PyErr {
    match kind {
        Kind::BadInput => PyValueError::new_err(message),
        Kind::Numerical => PyRuntimeError::new_err(message),
    }
}

/// A scene error as a Python exception.
pub(crate) fn scene_error(e: SceneError) -> PyErr {
    to_py(scene_kind(&e), e.to_string())
}

/// A ranking-core error as a Python exception.
pub(crate) fn nbv_error(e: NbvError) -> PyErr {
    to_py(nbv_kind(&e), e.to_string())
}

/// A loop error as a Python exception.
pub(crate) fn active_error(e: ActiveError) -> PyErr {
    to_py(active_kind(&e), e.to_string())
}

/// A `ValueError` for the argument `name`: `"{name}: {e}"`.
pub(crate) fn arg_error(name: &str, e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{name}: {e}"))
}

/// A `RuntimeError` carrying a Rust message.
pub(crate) fn numerical(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_errors_are_value_errors_and_overflows_runtime_errors() {
        assert_eq!(nbv_kind(&NbvError::EmptyCandidates), Kind::BadInput);
        let overflow = NbvError::ScoreOverflow {
            id: "v".into(),
            lambda: 1e308,
            cost: 10.0,
        };
        assert_eq!(nbv_kind(&overflow), Kind::Numerical);
        assert_eq!(
            active_kind(&ActiveError::Ranking(NbvError::EmptyObjectPoints)),
            Kind::BadInput
        );
        assert_eq!(
            active_kind(&ActiveError::NotPositiveDefinite {
                what: "posterior information"
            }),
            Kind::Numerical
        );
        assert_eq!(
            active_kind(&ActiveError::NonFinite {
                field: "Gauss–Newton step"
            }),
            Kind::Numerical
        );
        let field = SceneError::Field {
            path: "camera.intrinsics.fx".into(),
            reason: "must be positive, got -600".into(),
        };
        assert_eq!(scene_kind(&field), Kind::BadInput);
        assert_eq!(scene_kind(&SceneError::Ranking(overflow)), Kind::Numerical);
    }
}
