//! `nbv.ActiveLoop`: the sense → update → stop loop one step at a time, fed with a
//! pipeline's own measurements (no simulator).

use nalgebra::Vector2;
use nbv::problem::ViewProblem;
use nbv::rank::RankOptions;
use nbv_active::estimate::{PixelMeasurement, UpdateSettings, update_belief};
use nbv_active::stopping::{LoopProgress, StoppingRule};
use pose_belief::Se3;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{pose_array, read_pixels};
use crate::errors::{active_error, arg_error, nbv_error, numerical};
use crate::model::{PoseGaussian, check_threads};
use crate::results::Ranking;
use crate::scene::Scene;

/// The loop's default stopping rule, as ``nbv simulate``'s ``--stop`` default.
const DEFAULT_STOP: &str = "std:0.001,0.01+views:10";

/// The active loop on a scene, step by step: rank the views under the current belief,
/// take one, give the pixels you measured in it, check the stopping rule.
///
/// ``ActiveLoop(scene, stop="std:0.001,0.01+views:10", huber_px=None,
/// allow_repeats=False)``: ``stop`` is a rule in ``nbv simulate --stop`` syntax
/// (``views:N``, ``cost:C``, ``std:T_M,R_RAD``, ``psucc:RHO:H1,..,H6``, joined by ``+``);
/// ``huber_px`` a Huber threshold in pixels for the update (``None``: least squares).
///
/// Each step:
///
/// 1. :meth:`rank` (or :meth:`next_view`) under the current belief, costs charged from
///    the current camera pose (the scene's ``current_view``, then the last view taken);
/// 2. drive there, detect the model points, and call :meth:`update` with the view id, the
///    indices of the points measured and their pixels (u, v): a Gauss–Newton MAP update
///    of the belief (Laplace posterior), as the simulated loop does;
/// 3. :meth:`stop_reason` is ``None`` to go on, else a dict saying why to stop.
#[pyclass(module = "nbv")]
pub(crate) struct ActiveLoop {
    problem: ViewProblem,
    stop: StoppingRule,
    settings: UpdateSettings,
    allow_repeats: bool,
    taken: Vec<bool>,
    taken_ids: Vec<String>,
    progress: LoopProgress,
}

#[pymethods]
impl ActiveLoop {
    #[new]
    #[pyo3(signature = (scene, stop=DEFAULT_STOP, huber_px=None, allow_repeats=false))]
    fn new(
        scene: &Scene,
        stop: &str,
        huber_px: Option<f64>,
        allow_repeats: bool,
    ) -> PyResult<Self> {
        // The parser names the command line's flag; here the argument is `stop`.
        let stop = nbv_scene::rules::parse_stop(stop).map_err(|e| {
            let message = e.to_string();
            let message = message.strip_prefix("--stop: ").unwrap_or(&message);
            arg_error("stop", message)
        })?;
        let mut settings = UpdateSettings::new(scene.problem.sigma_px());
        if let Some(k) = huber_px {
            if !(k.is_finite() && k > 0.0) {
                return Err(arg_error(
                    "huber_px",
                    format!("must be positive and finite, got {k}"),
                ));
            }
            settings = settings.with_huber_px(k);
        }
        // The step-by-step loop keeps one Gaussian; with competing hypotheses it would
        // silently keep only the heaviest (`nbv simulate` runs the hypothesis loop).
        if scene.problem.hypotheses().is_some() {
            return Err(nbv_error(nbv::NbvError::NeedsSingleGaussian {
                operation: "nbv.ActiveLoop (the step-by-step loop)",
            }));
        }
        let n = scene.problem.candidates().len();
        Ok(Self {
            problem: scene.problem.clone(),
            stop,
            settings,
            allow_repeats,
            taken: vec![false; n],
            taken_ids: Vec::new(),
            progress: LoopProgress::default(),
        })
    }

    /// Ranks every candidate (taken or not) under the current belief, costs from the
    /// current camera pose: a :class:`Ranking` as ``nbv rank`` gives on the scene with
    /// this belief and ``current_view``. Runs without the GIL.
    #[pyo3(signature = (threads=None))]
    fn rank(&self, py: Python<'_>, threads: Option<usize>) -> PyResult<Ranking> {
        let threads = check_threads(threads)?;
        let problem = &self.problem;
        let ranking = py.detach(|| problem.rank(&RankOptions::with_threads(threads)));
        Ok(Ranking {
            ranking: ranking.map_err(nbv_error)?,
        })
    }

    /// The best-ranked view not taken yet (any view with ``allow_repeats``), or ``None``
    /// when every view is taken.
    #[pyo3(signature = (threads=None))]
    fn next_view(&self, py: Python<'_>, threads: Option<usize>) -> PyResult<Option<String>> {
        let ranking = self.rank(py, threads)?;
        Ok(ranking
            .ranking
            .views
            .iter()
            .find(|v| self.allow_repeats || !self.taken.get(v.index).copied().unwrap_or(true))
            .map(|v| v.id.clone()))
    }

    /// Takes view ``view_id`` with the measured pixels ``uv`` (float64 (M, 2), pixels) of
    /// the model points ``point_indices`` (M ints, indices into the scene's points):
    /// charges the view's cost from the current pose, updates the belief (Gauss–Newton MAP
    /// with the prior as a factor; the posterior covariance is the inverse Hessian, over
    /// ξ = [ρ; φ] at the new mean) and moves the camera there. With no measurements
    /// (M = 0) the belief is kept. Returns a dict: ``view_id``, ``cost``, ``measurements``,
    /// ``iterations``, ``outcome``, ``points_dropped``, ``rms_residual_px``,
    /// ``entropy_before``, ``entropy_after`` (nats; over the quotient with a continuous symmetry, as ``nbv simulate`` logs them). Runs without the GIL.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        view_id: &str,
        point_indices: Vec<usize>,
        uv: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let pixels = read_pixels(uv, "uv")?;
        if pixels.len() != point_indices.len() {
            return Err(arg_error(
                "uv",
                format!(
                    "expected one pixel per point index, shape ({}, 2), got {} rows",
                    point_indices.len(),
                    pixels.len()
                ),
            ));
        }
        let candidates = self.problem.candidates();
        let Some(index) = candidates.iter().position(|c| c.id == view_id) else {
            return Err(arg_error(
                "view_id",
                format!(
                    "unknown view id {view_id:?} ({} candidates)",
                    candidates.len()
                ),
            ));
        };
        if self.taken[index] && !self.allow_repeats {
            return Err(arg_error(
                "view_id",
                format!("view {view_id:?} was taken already (pass allow_repeats=True to the loop)"),
            ));
        }
        let t_world_camera: Se3 = candidates[index].t_world_camera;
        let cost = self.problem.cost(index).map_err(nbv_error)?;
        let total_cost = self.progress.total_cost + cost;
        if !total_cost.is_finite() {
            return Err(numerical(format!(
                "the total cost {total_cost} of the views taken is not finite"
            )));
        }
        let measurements: Vec<PixelMeasurement> = point_indices
            .iter()
            .zip(&pixels)
            .map(|(&point_index, uv)| PixelMeasurement {
                point_index,
                uv: Vector2::new(uv[0], uv[1]),
            })
            .collect();
        let prior = *self.problem.belief();
        // With a continuous symmetry, the quotient's entropy (as `nbv simulate` logs it).
        let entropy_before = self.problem.prior_entropy_nats().map_err(nbv_error)?;
        let problem = &self.problem;
        let settings = self.settings;
        let report = py.detach(|| {
            if measurements.is_empty() {
                return Ok(None);
            }
            update_belief(
                &prior,
                problem.camera(),
                &t_world_camera,
                problem.points(),
                &measurements,
                &settings,
            )
            .map(Some)
        });
        let report = report.map_err(active_error)?;
        let posterior = report.as_ref().map_or(prior, |r| r.posterior);
        self.problem = self
            .problem
            .clone()
            .with_belief(posterior)
            .and_then(|p| p.with_current_view(Some(t_world_camera)))
            .map_err(nbv_error)?;
        let entropy_after = self.problem.prior_entropy_nats().map_err(nbv_error)?;
        self.taken[index] = true;
        self.taken_ids.push(view_id.to_owned());
        self.progress = LoopProgress {
            views_taken: self.progress.views_taken + 1,
            total_cost,
        };
        let out = PyDict::new(py);
        out.set_item("view_id", view_id)?;
        out.set_item("cost", cost)?;
        out.set_item("measurements", measurements.len())?;
        out.set_item("entropy_before", entropy_before)?;
        out.set_item("entropy_after", entropy_after)?;
        match &report {
            Some(r) => {
                out.set_item("iterations", r.iterations)?;
                let outcome = serde_json::to_value(r.outcome).map_err(numerical)?;
                out.set_item("outcome", outcome.as_str().unwrap_or("unknown"))?;
                out.set_item("points_dropped", r.points_dropped)?;
                out.set_item("rms_residual_px", r.rms_residual_px)?;
            }
            None => {
                out.set_item("iterations", 0)?;
                out.set_item("outcome", py.None())?;
                out.set_item("points_dropped", 0)?;
                out.set_item("rms_residual_px", py.None())?;
            }
        }
        Ok(out)
    }

    /// ``None`` while the stopping rule says go on; else why to stop, as a dict with a
    /// ``kind`` (``direction_std_reached``, ``success_probability_reached``,
    /// ``view_budget``, ``cost_budget``, ``no_views_left``) and its numbers, as in
    /// ``nbv simulate --format json``.
    fn stop_reason<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let reason = self
            .stop
            .check(self.problem.belief().covariance(), &self.progress)
            .map_err(active_error)?;
        let reason = match reason {
            Some(r) => Some(r),
            None if !self.allow_repeats && self.taken.iter().all(|&t| t) => {
                Some(nbv_active::stopping::StopReason::NoViewsLeft)
            }
            None => None,
        };
        reason
            .map(|r| {
                let text = serde_json::to_string(&r).map_err(numerical)?;
                py.import("json")?.call_method1("loads", (text,))
            })
            .transpose()
    }

    /// The current belief over ``T_world_object``.
    #[getter]
    fn belief(&self) -> PoseGaussian {
        PoseGaussian {
            belief: *self.problem.belief(),
        }
    }

    /// The camera's pose now, ``T_world_camera`` (4, 4), or ``None`` before the first view
    /// when the scene has no ``current_view``.
    #[getter]
    fn current_view<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<Bound<'py, numpy::PyArrayDyn<f64>>>> {
        self.problem
            .current_view()
            .map(|t| pose_array(py, t))
            .transpose()
    }

    /// Ids of the views taken, in order.
    #[getter]
    fn taken(&self) -> Vec<String> {
        self.taken_ids.clone()
    }

    /// Views taken so far.
    #[getter]
    fn views_taken(&self) -> usize {
        self.progress.views_taken
    }

    /// Total cost of the views taken.
    #[getter]
    fn total_cost(&self) -> f64 {
        self.progress.total_cost
    }

    fn __repr__(&self) -> String {
        let entropy = self
            .problem
            .prior_entropy_nats()
            .map_or_else(|e| format!("unavailable ({e})"), |h| format!("{h:.4} nats"));
        format!(
            "ActiveLoop({} views taken, total cost {:.4}, entropy {entropy})",
            self.progress.views_taken, self.progress.total_cost,
        )
    }
}
