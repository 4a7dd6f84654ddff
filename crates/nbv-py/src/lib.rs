//! `nbv-py`: the Python package `nbv`, a thin pyo3 layer over the nbv crates.
//!
//! Every number comes from the Rust crates: scenes are read and checked by `nbv-scene`,
//! rankings and selections are `nbv`'s, the information and gain `fisher`'s, conversions
//! `pose-belief`'s, the loop's update `nbv-active`'s and a suite's records `nbv-eval`'s. The JSON a ranking or selection
//! writes is `nbv_scene::output`'s, the text `nbv rank --format json` prints. Nothing is
//! re-implemented here: this crate reads numpy arrays, calls the libraries without the
//! GIL, and turns their errors into Python exceptions.
//!
//! **Conventions** (`docs/conventions.md`, `docs/python.md`): a tangent vector is
//! ξ = [ρ; φ] (translation first, metres; rotation vector, radians); poses are perturbed
//! on the right, T = T̄·Exp(ξ), so a pose covariance lives in the object's own frame;
//! `T_world_X` (`t_world_camera`, `t_world_object`) maps X-frame points to the world;
//! cameras use OpenCV's optical axes (x right, y down, z forward).
//!
//! **Contract.** Arrays are float64 numpy arrays, C- or Fortran-ordered (any strides); a
//! wrong type, dtype or shape, or a NaN, raises `ValueError` naming the argument and the
//! expected shape. A Rust error becomes `ValueError` when the input is at fault and
//! `RuntimeError` for a numerical failure, with the Rust message (module `errors`).
//!
//! The extension module is `nbv._nbv`; the package `nbv` (`python/nbv/`) re-exports it,
//! with `nbv.se3` and `nbv.covariance` as modules and type stubs in `_nbv.pyi`. Built by
//! maturin (`pip install ./crates/nbv-py`):
//!
//! ```python
//! import nbv
//! ranking = nbv.Scene.from_file("examples/scenes/demo.json").rank()
//! print(ranking.ids[:3], ranking.gain[:3])
//! ```
//!
//! Nothing here is public Rust API: the crate is a `cdylib` for Python (and an `rlib`
//! only so that its unit tests link).

mod active;
mod arrays;
mod convert;
pub(crate) mod errors;
mod model;
mod results;
mod scene;
mod suite;

use pyo3::prelude::*;

/// The extension module `nbv._nbv`.
#[pymodule]
#[pyo3(name = "_nbv")]
fn nbv_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scene::Scene>()?;
    m.add_class::<results::Ranking>()?;
    m.add_class::<results::Selection>()?;
    m.add_class::<model::Camera>()?;
    m.add_class::<model::PoseGaussian>()?;
    m.add_class::<active::ActiveLoop>()?;
    m.add_function(wrap_pyfunction!(model::rank, m)?)?;
    m.add_function(wrap_pyfunction!(model::view_information, m)?)?;
    m.add_function(wrap_pyfunction!(model::gain_nats, m)?)?;
    m.add_function(wrap_pyfunction!(suite::evaluate_scene, m)?)?;
    m.add_submodule(&convert::se3_module(py)?)?;
    m.add_submodule(&convert::covariance_module(py)?)?;
    Ok(())
}
