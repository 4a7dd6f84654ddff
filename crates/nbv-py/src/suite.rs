//! `nbv.suite`'s task: every policy of a spec on one scene file, by `nbv-eval`'s
//! `evaluate_scene` (the runner `nbv eval` uses). The Python side (`python/nbv/suite.py`)
//! runs one task per scene, serially or on a Dask cluster.

use std::path::PathBuf;

use nbv_eval::{EvalError, EvalSpec, Policy};
use pyo3::prelude::*;

use crate::errors::{Kind, active_kind, arg_error, nbv_kind, numerical, scene_kind, to_py};

/// The kind of a runner error: the scene's, selection's or loop's own; a read or spec
/// error is the input's.
fn eval_kind(e: &EvalError) -> Kind {
    match e {
        EvalError::Scene { source, .. } => scene_kind(source),
        EvalError::Selection { source, .. } => nbv_kind(source),
        EvalError::Loop { source, .. } => active_kind(source),
        EvalError::ThreadPool { .. } => Kind::Numerical,
        _ => Kind::BadInput,
    }
}

/// Evaluates every policy of the spec on the scene file at ``path`` (number
/// ``scene_index`` of its suite: its seeds derive from ``seed`` and this index only), as
/// ``nbv eval`` does: ``{"records": [...], "not_computed": [...]}``, the records in the
/// shape of ``nbv eval --format json``. Releases the GIL. Use :mod:`nbv.suite`.
#[pyfunction]
#[pyo3(signature = (path, label, scene_index, k, policies=None, trials=1, seed=0, stop=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate_scene<'py>(
    py: Python<'py>,
    path: PathBuf,
    label: String,
    scene_index: usize,
    k: usize,
    policies: Option<Vec<String>>,
    trials: usize,
    seed: u64,
    stop: Option<String>,
) -> PyResult<Bound<'py, PyAny>> {
    if k == 0 {
        return Err(arg_error("k", "must be at least 1, got 0"));
    }
    let mut spec = EvalSpec::new(k).map_err(numerical)?;
    if let Some(names) = policies {
        spec.policies = names
            .iter()
            .map(|n| n.parse::<Policy>().map_err(|e| arg_error("policies", e)))
            .collect::<PyResult<_>>()?;
    }
    if trials == 0 {
        return Err(arg_error("trials", "must be at least 1, got 0"));
    }
    spec.trials = trials;
    spec.seed = seed;
    if let Some(text) = stop {
        spec.stop = nbv_scene::rules::parse_stop(&text).map_err(|e| {
            let message = e.to_string();
            arg_error("stop", message.strip_prefix("--stop: ").unwrap_or(&message))
        })?;
    }
    let out = py
        .detach(|| nbv_eval::evaluate_scene(&path, &label, &spec, scene_index))
        .map_err(|e| to_py(eval_kind(&e), e.to_string()))?;
    // JSON text keeps every f64 exact (shortest round-trip digits, which Python's float()
    // reads back to the same bits).
    let text = serde_json::to_string(&serde_json::json!({
        "records": out.records,
        "not_computed": out.not_computed,
    }))
    .map_err(numerical)?;
    py.import("json")?.call_method1("loads", (text,))
}
