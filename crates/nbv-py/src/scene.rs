//! `nbv.Scene`: a scene file (format version 1 or 2, `docs/scene-format.md`), read and
//! checked by `nbv-scene` and ranked or selected by the same calls as `nbv rank` and
//! `nbv select`.

use std::borrow::Cow;
use std::path::PathBuf;

use nbv::problem::ViewProblem;
use nbv::rank::RankOptions;
use nbv::select::{SelectOptions, SelectionAlgorithm};
use numpy::PyArrayDyn;
use pyo3::prelude::*;

use crate::arrays::{new_array, pose_array, poses_array};
use crate::errors::{arg_error, scene_error};
use crate::model::{Camera, PoseGaussian, check_threads};
use crate::results::{Ranking, Selection};

/// A validated scene: camera, belief over ``T_world_object``, model points, candidate
/// camera poses ``T_world_camera``, current view, ``lam`` and motion-cost weights.
///
/// Build one with :meth:`Scene.from_file` or :meth:`Scene.from_json`. A malformed scene
/// raises ``ValueError`` with the message ``nbv check`` prints, naming the field
/// (``camera.intrinsics.fx: must be positive, got -600``).
#[pyclass(module = "nbv", frozen)]
pub(crate) struct Scene {
    pub(crate) scene: nbv_scene::scene::Scene,
    pub(crate) problem: ViewProblem,
}

impl Scene {
    /// A scene and its ranking problem; errors name the scene field.
    pub(crate) fn build(scene: nbv_scene::scene::Scene) -> Result<Self, nbv_scene::SceneError> {
        let problem = scene.to_problem()?;
        Ok(Self { scene, problem })
    }

    /// The problem, with `lam` in place of the scene's when given (borrowed otherwise: a
    /// ranking pays for no copy of the candidates).
    fn problem_with(&self, lam: Option<f64>) -> PyResult<Cow<'_, ViewProblem>> {
        match lam {
            None => Ok(Cow::Borrowed(&self.problem)),
            Some(value) => self
                .problem
                .clone()
                .with_lambda(value)
                .map(Cow::Owned)
                .map_err(|e| arg_error("lam", e)),
        }
    }
}

#[pymethods]
impl Scene {
    /// Reads and validates the scene file at ``path``; a version-2 ``viewpoints`` file
    /// resolves against the scene's folder. Runs without the GIL.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        py.detach(move || nbv_scene::scene::Scene::from_path(&path).and_then(Self::build))
            .map_err(scene_error)
    }

    /// Parses and validates a scene document. A version-2 file reference needs the scene's
    /// folder: pass ``base_dir`` (default: the working directory). Runs without the GIL.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir=None))]
    fn from_json(py: Python<'_>, text: String, base_dir: Option<PathBuf>) -> PyResult<Self> {
        py.detach(move || {
            let scene = match &base_dir {
                Some(dir) => nbv_scene::scene::Scene::from_json_str_in(&text, dir),
                None => nbv_scene::scene::Scene::from_json_str_in(&text, std::path::Path::new(".")),
            };
            scene.and_then(Self::build)
        })
        .map_err(scene_error)
    }

    /// The scene as JSON (format version 1, every default written out); reading it back
    /// gives the same scene.
    fn to_json(&self) -> PyResult<String> {
        self.scene.to_json_string().map_err(scene_error)
    }

    /// Ranks every candidate view (``nbv rank``): a :class:`Ranking`, best score first,
    /// with the numbers and order of ``nbv rank --format json``. ``lam`` replaces the
    /// scene's trade-off (``--lambda``); ``threads`` is 1 to 256 or ``None`` for every core
    /// (the result does not depend on it); ``top=n`` keeps only the best ``n`` views
    /// (``--top``: every view is scored, only those ``n`` ranked, which is faster; they are
    /// the full ranking's first ``n`` exactly). Runs without the GIL.
    #[pyo3(signature = (threads=None, lam=None, top=None))]
    fn rank(
        &self,
        py: Python<'_>,
        threads: Option<usize>,
        lam: Option<f64>,
        top: Option<usize>,
    ) -> PyResult<Ranking> {
        let threads = check_threads(threads)?;
        let problem = self.problem_with(lam)?;
        let scene = &self.scene;
        let ranking = py.detach(|| {
            let options = RankOptions::with_threads(threads);
            match top {
                Some(n) => problem.rank_top(n, &options),
                None => problem.rank(&options),
            }
            .map_err(|e| scene.explain(e))
        });
        Ok(Ranking {
            ranking: ranking.map_err(scene_error)?,
        })
    }

    /// Picks ``k`` views (``nbv select``): ``method`` ``"greedy"`` (lazy greedy on the
    /// score; with ``path=True`` the costs are charged along the path visiting the picks)
    /// or ``"distorted"`` (distorted greedy, non-negative costs). A :class:`Selection`
    /// with the numbers of ``nbv select --format json``. Runs without the GIL.
    #[pyo3(signature = (k, method="greedy", path=false, threads=None, lam=None))]
    fn select(
        &self,
        py: Python<'_>,
        k: usize,
        method: &str,
        path: bool,
        threads: Option<usize>,
        lam: Option<f64>,
    ) -> PyResult<Selection> {
        let threads = check_threads(threads)?;
        let (algorithm, method) = match method {
            // Lazy greedy makes exactly the picks of plain greedy, with fewer evaluations
            // (as `nbv select --method greedy`).
            "greedy" => (SelectionAlgorithm::LazyGreedy, "greedy"),
            "distorted" => (SelectionAlgorithm::DistortedGreedy, "distorted"),
            other => {
                return Err(arg_error(
                    "method",
                    format!("expected \"greedy\" or \"distorted\", got {other:?}"),
                ));
            }
        };
        if path && method == "distorted" {
            return Err(arg_error("path", nbv::NbvError::PathNeedsGreedy));
        }
        let problem = self.problem_with(lam)?;
        let options = SelectOptions::new(k)
            .with_algorithm(algorithm)
            .with_threads(threads)
            .with_path(path);
        let scene = &self.scene;
        let selection = py.detach(|| problem.select(&options).map_err(|e| scene.explain(e)));
        Ok(Selection {
            selection: selection.map_err(scene_error)?,
            method,
            lambda: problem.lambda(),
        })
    }

    /// Runs every check ``nbv check`` runs (the problem, every view's cost, information,
    /// gain and score, the loop's inputs); raises ``ValueError`` naming the field to change.
    fn check(&self, py: Python<'_>) -> PyResult<()> {
        let scene = &self.scene;
        py.detach(|| scene.check_commands()).map_err(scene_error)
    }

    /// Candidate ids, in file order.
    #[getter]
    fn ids(&self) -> Vec<String> {
        self.scene.candidates.iter().map(|c| c.id.clone()).collect()
    }

    /// Candidate camera poses ``T_world_camera`` in file order, shape (K, 4, 4).
    #[getter]
    fn candidates<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        poses_array(py, self.scene.candidates.iter().map(|c| c.t_world_camera))
    }

    /// The camera.
    #[getter]
    fn camera(&self) -> Camera {
        Camera {
            camera: self.scene.camera.model,
        }
    }

    /// Pixel noise per axis, pixels.
    #[getter]
    fn sigma_px(&self) -> f64 {
        self.scene.camera.noise.sigma_px()
    }

    /// The belief over ``T_world_object``.
    #[getter]
    fn belief(&self) -> PoseGaussian {
        PoseGaussian {
            belief: self.scene.object.belief,
        }
    }

    /// Model points in the object frame, metres, shape (N, 3).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let p = &self.scene.object.points_object;
        let data: Vec<f64> = p.iter().flat_map(|q| [q.x, q.y, q.z]).collect();
        new_array(py, data, &[p.len(), 3])
    }

    /// Unit outward normals in the object frame, shape (N, 3), or ``None``.
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArrayDyn<f64>>>> {
        self.scene
            .object
            .normals_object
            .as_ref()
            .map(|n| {
                let data: Vec<f64> = n.iter().flat_map(|q| [q.x, q.y, q.z]).collect();
                new_array(py, data, &[n.len(), 3])
            })
            .transpose()
    }

    /// The camera's pose now, ``T_world_camera`` (4, 4), or ``None`` (every cost 0).
    #[getter]
    fn current_view<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArrayDyn<f64>>>> {
        self.scene
            .current_view
            .as_ref()
            .map(|t| pose_array(py, t))
            .transpose()
    }

    /// The trade-off, ``score = gain - lam * cost`` (nats per unit cost).
    #[getter]
    fn lam(&self) -> f64 {
        self.scene.lambda
    }

    /// Motion cost per metre travelled.
    #[getter]
    fn translation_weight(&self) -> f64 {
        self.scene.cost.translation_weight
    }

    /// Motion cost per radian turned.
    #[getter]
    fn rotation_weight(&self) -> f64 {
        self.scene.cost.rotation_weight
    }

    fn __len__(&self) -> usize {
        self.scene.candidates.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene({} candidates, {} points, lam {})",
            self.scene.candidates.len(),
            self.scene.object.points_object.len(),
            self.scene.lambda
        )
    }
}
