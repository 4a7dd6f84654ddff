//! The array API: `nbv.Camera`, `nbv.PoseGaussian`, `nbv.rank`, `nbv.view_information`
//! and `nbv.gain_nats`, with no scene file.

use camera::{BrownConrady, Distortion, ObjectPoints, PinholeIntrinsics, PixelNoise};
use fisher::{GaussianPrior6, Information6};
use nbv::cost::{DEFAULT_ROTATION_WEIGHT, DEFAULT_TRANSLATION_WEIGHT, WeightedMotionCost};
use nbv::parallel::{LocalPool, Parallelism};
use nbv::problem::{Candidate, ViewProblem};
use nbv::rank::RankOptions;
use nbv::scorer::ViewScorer;
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::arrays::{
    Dim, matrix6_array, pose_array, pose_from_row_major, read, read_ids, read_matrix6, read_points,
    read_pose, read_vectors, vector_array, with_values,
};
use crate::errors::{arg_error, nbv_error, numerical};
use crate::results::Ranking;

/// Most worker threads a call takes, as the command line's `--threads` (a larger pool
/// costs more to build than a ranking takes).
pub(crate) const MAX_THREADS: usize = 256;

/// Checks a `threads` argument: `None` is every core, else 1 to [`MAX_THREADS`].
pub(crate) fn check_threads(threads: Option<usize>) -> PyResult<Option<usize>> {
    match threads {
        Some(n) if !(1..=MAX_THREADS).contains(&n) => Err(arg_error(
            "threads",
            format!("must be 1 to {MAX_THREADS} (or None for every core), got {n}"),
        )),
        other => Ok(other),
    }
}

/// `nbv.Camera`'s default near plane, metres: the bundled scenes' (and issue 14's) 5 cm,
/// deeper than the scene format's default (`camera::json::DEFAULT_NEAR_M`) because a
/// robot camera rarely sees anything closer.
const CAMERA_NEAR_M: f64 = 0.05;

/// A pinhole camera in OpenCV's optical frame (x right, y down, z forward, out of the
/// lens), with optional Brown–Conrady distortion.
///
/// ``Camera(fx, fy, cx, cy, width, height, near=0.05, distortion=None)``: focal lengths
/// and principal point in pixels, image size in pixels, ``near`` in metres (points must lie
/// deeper than this to be seen), ``distortion`` as OpenCV's ``(k1, k2, p1, p2, k3)`` or
/// ``None``. Bad values raise ``ValueError`` naming the parameter.
#[pyclass(module = "nbv", frozen)]
#[derive(Clone)]
pub(crate) struct Camera {
    pub(crate) camera: camera::Camera,
}

#[pymethods]
impl Camera {
    #[new]
    #[pyo3(signature = (fx, fy, cx, cy, width, height, near=CAMERA_NEAR_M, distortion=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        fx: f64,
        fy: f64,
        cx: f64,
        cy: f64,
        width: u32,
        height: u32,
        near: f64,
        distortion: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        let intrinsics = PinholeIntrinsics::try_new(fx, fy, cx, cy, width, height)
            .map_err(|e| arg_error("Camera", e))?;
        let distortion = match distortion.as_deref() {
            None => Distortion::None,
            Some(&[k1, k2, p1, p2, k3]) => Distortion::BrownConrady(
                BrownConrady::try_new(k1, k2, p1, p2, k3)
                    .map_err(|e| arg_error("distortion", e))?,
            ),
            Some(other) => {
                return Err(arg_error(
                    "distortion",
                    format!(
                        "expected OpenCV's 5 coefficients (k1, k2, p1, p2, k3), got {}",
                        other.len()
                    ),
                ));
            }
        };
        let camera = camera::Camera::try_new(intrinsics, distortion, near)
            .map_err(|e| arg_error("near", e))?;
        Ok(Self { camera })
    }

    /// Focal length along x, pixels.
    #[getter]
    fn fx(&self) -> f64 {
        self.camera.intrinsics().fx()
    }

    /// Focal length along y, pixels.
    #[getter]
    fn fy(&self) -> f64 {
        self.camera.intrinsics().fy()
    }

    /// Principal point x, pixels.
    #[getter]
    fn cx(&self) -> f64 {
        self.camera.intrinsics().cx()
    }

    /// Principal point y, pixels.
    #[getter]
    fn cy(&self) -> f64 {
        self.camera.intrinsics().cy()
    }

    /// Image width, pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.camera.intrinsics().width()
    }

    /// Image height, pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.camera.intrinsics().height()
    }

    /// Near plane, metres.
    #[getter]
    fn near(&self) -> f64 {
        self.camera.near_m()
    }

    /// ``(k1, k2, p1, p2, k3)``, or ``None`` for an ideal pinhole.
    #[getter]
    fn distortion(&self) -> Option<(f64, f64, f64, f64, f64)> {
        match self.camera.distortion() {
            Distortion::BrownConrady(d) => Some((d.k1(), d.k2(), d.p1(), d.p2(), d.k3())),
            _ => None,
        }
    }

    fn __repr__(&self) -> String {
        let k = self.camera.intrinsics();
        format!(
            "Camera(fx={}, fy={}, cx={}, cy={}, width={}, height={}, near={}, distortion={:?})",
            k.fx(),
            k.fy(),
            k.cx(),
            k.cy(),
            k.width(),
            k.height(),
            self.camera.near_m(),
            self.distortion()
        )
    }
}

/// A Gaussian belief over an object's pose: mean ``T_world_object`` (4×4, maps object
/// points to the world) and covariance (6×6) over the tangent ξ = [ρ; φ] (translation
/// first, metres; rotation vector second, radians) of the **right** perturbation
/// T = T̄·Exp(ξ), so the covariance lives in the object's own frame.
///
/// ``PoseGaussian(t_world_object, covariance)`` raises ``ValueError`` for a 4×4 that is
/// not rigid and a covariance that is not symmetric positive definite (the message names
/// the pivot).
#[pyclass(module = "nbv", frozen)]
#[derive(Clone)]
pub(crate) struct PoseGaussian {
    pub(crate) belief: pose_belief::PoseGaussian,
}

#[pymethods]
impl PoseGaussian {
    #[new]
    fn new(t_world_object: &Bound<'_, PyAny>, covariance: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mean = read_pose(t_world_object, "t_world_object")?;
        let covariance = read_matrix6(covariance, "covariance")?;
        let belief = pose_belief::PoseGaussian::try_new(mean, covariance)
            .map_err(|e| arg_error("covariance", e))?;
        Ok(Self { belief })
    }

    /// The belief from a FoundationPose-style pose: ``ob_in_cam`` is ``T_camera_object``
    /// (float64, (4, 4) or its top (3, 4) rows, metres; float32 rotations, orthonormal to
    /// about 1e-7, are accepted and re-orthonormalised), ``t_world_camera`` the pose of the
    /// camera that saw it (default: the identity, the world is that camera's frame).
    /// The mean is ``t_world_camera @ ob_in_cam``; the estimator gives no covariance, so it
    /// is ``diag(translation_std², ×3, rotation_std², ×3)`` (metres, radians), as
    /// ``nbv import foundationpose --prior-std``.
    #[staticmethod]
    #[pyo3(signature = (ob_in_cam, translation_std, rotation_std, t_world_camera=None))]
    fn from_foundationpose(
        ob_in_cam: &Bound<'_, PyAny>,
        translation_std: f64,
        rotation_std: f64,
        t_world_camera: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (data, shape) = read(ob_in_cam, "ob_in_cam", &[Dim::Any("4"), Dim::Fixed(4)])?;
        let rows: Vec<[f64; 4]> = data
            .chunks_exact(4)
            .map(|r| [r[0], r[1], r[2], r[3]])
            .collect();
        if !(shape[0] == 3 || shape[0] == 4) {
            return Err(arg_error(
                "ob_in_cam",
                format!("expected shape (4, 4) or (3, 4), got ({}, 4)", shape[0]),
            ));
        }
        for (name, value) in [
            ("translation_std", translation_std),
            ("rotation_std", rotation_std),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(arg_error(
                    name,
                    format!("must be positive and finite, got {value}"),
                ));
            }
        }
        let t_world_camera = t_world_camera
            .map(|t| read_pose(t, "t_world_camera"))
            .transpose()?
            .unwrap_or_else(pose_belief::Se3::identity);
        let prior = nbv_scene::formats::ros::PriorStd {
            translation_m: translation_std,
            rotation_rad: rotation_std,
        };
        let belief = nbv_scene::formats::estimators::foundationpose_belief_from_rows(
            &rows,
            "ob_in_cam",
            &t_world_camera,
            prior,
        )
        .map_err(crate::errors::scene_error)?;
        Ok(Self { belief })
    }

    /// The mean ``T_world_object``, shape (4, 4).
    #[getter]
    fn t_world_object<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        pose_array(py, self.belief.mean())
    }

    /// The covariance over ξ = [ρ; φ] (right perturbation), shape (6, 6).
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        matrix6_array(py, self.belief.covariance())
    }

    /// Standard deviation per tangent axis [ρx, ρy, ρz, φx, φy, φz], shape (6,).
    #[getter]
    fn std<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        vector_array(py, self.belief.std_per_axis().as_slice())
    }

    /// Differential entropy ½·log((2πe)⁶·det Σ), nats (may be negative).
    #[getter]
    fn entropy_nats(&self) -> f64 {
        self.belief.entropy_nats()
    }

    /// The same belief seen from another frame: mean ``T_other_world · T_world_object``;
    /// a right-perturbation covariance is unchanged.
    fn in_frame(&self, t_other_world: &Bound<'_, PyAny>) -> PyResult<Self> {
        let t = read_pose(t_other_world, "t_other_world")?;
        Ok(Self {
            belief: self.belief.in_frame(&t),
        })
    }

    /// The belief of the inverse pose ``T_object_world`` (covariance Ad·Σ·Adᵀ).
    fn inverse(&self) -> PyResult<Self> {
        let belief = self.belief.inverse().map_err(numerical)?;
        Ok(Self { belief })
    }

    fn __repr__(&self) -> String {
        let t = self.belief.mean().translation();
        let std = self.belief.std_per_axis();
        format!(
            "PoseGaussian(translation [{:.4}, {:.4}, {:.4}] m, std {:?})",
            t.x,
            t.y,
            t.z,
            std.as_slice()
        )
    }
}

/// Object points, with optional unit outward normals (the facing test).
pub(crate) fn object_points(
    points: &Bound<'_, PyAny>,
    normals: Option<&Bound<'_, PyAny>>,
) -> PyResult<ObjectPoints> {
    let p = read_points(points, "points")?;
    let n = normals.map(|n| read_vectors(n, "normals")).transpose()?;
    if let Some(n) = &n
        && n.len() != p.len()
    {
        return Err(arg_error(
            "normals",
            format!(
                "expected one per point, shape ({}, 3), got {}",
                p.len(),
                n.len()
            ),
        ));
    }
    ObjectPoints::try_new(&p, n.as_deref()).map_err(|e| {
        let name = if e.to_string().starts_with("normal") {
            "normals"
        } else {
            "points"
        };
        arg_error(name, e)
    })
}

fn noise(sigma_px: f64) -> PyResult<PixelNoise> {
    PixelNoise::try_new(sigma_px).map_err(|e| arg_error("sigma_px", e))
}

/// Ranks candidate camera poses by ``gain - lam * cost`` (best first, ties to the smaller
/// id), from arrays: the same library calls as ``nbv rank`` on a scene holding the same
/// data.
///
/// - ``camera``: an :class:`nbv.Camera`; ``belief``: an :class:`nbv.PoseGaussian`
///   (``T_world_object``, covariance over ξ = [ρ; φ], right perturbation);
/// - ``points``: model points in the object frame, float64 (N, 3), metres; ``normals``:
///   unit outward normals (N, 3) or ``None`` (no facing test);
/// - ``candidates``: camera poses ``T_world_camera``, float64 (K, 4, 4), OpenCV optical
///   axes (z forward);
/// - ``sigma_px``: pixel noise per axis; ``ids``: K ids (default ``"0"``, ``"1"``, …,
///   zero-padded so that they sort in input order); ``lam``: the trade-off;
///   ``current_view``: the camera's pose now (4, 4), from which costs are charged
///   (``None``: every cost 0); ``translation_weight``, ``rotation_weight``: cost per metre
///   and per radian (the scene format's defaults); ``threads``: 1 to 256, ``None`` for
///   every core (the result does not depend on it); ``top``: keep only the best ``top``
///   views (every candidate is scored, only those ranked: the full ranking's first
///   ``top`` exactly, faster when a pipeline asks which view is next).
///
/// The ranking runs without the GIL; the candidate poses are read and converted with it
/// held (they are borrowed from the array, not copied: about 1 ms for 10 000).
#[pyfunction]
#[pyo3(signature = (
    camera, belief, points, candidates, sigma_px=1.0, normals=None, ids=None, lam=0.0,
    current_view=None, threads=None, translation_weight=DEFAULT_TRANSLATION_WEIGHT,
    rotation_weight=DEFAULT_ROTATION_WEIGHT, top=None,
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rank(
    py: Python<'_>,
    camera: &Camera,
    belief: &PoseGaussian,
    points: &Bound<'_, PyAny>,
    candidates: &Bound<'_, PyAny>,
    sigma_px: f64,
    normals: Option<&Bound<'_, PyAny>>,
    ids: Option<&Bound<'_, PyAny>>,
    lam: f64,
    current_view: Option<&Bound<'_, PyAny>>,
    threads: Option<usize>,
    translation_weight: f64,
    rotation_weight: f64,
    top: Option<usize>,
) -> PyResult<Ranking> {
    let threads = check_threads(threads)?;
    let points = object_points(points, normals)?;
    let ids = ids.map(read_ids).transpose()?;
    let current_view = current_view
        .map(|t| read_pose(t, "current_view"))
        .transpose()?;
    let cost = WeightedMotionCost::new(translation_weight, rotation_weight).map_err(nbv_error)?;
    let noise = noise(sigma_px)?;
    let camera = camera.camera;
    let belief = belief.belief;
    let parallelism = Parallelism::from_count(threads);
    // One pool for the conversion and the ranking (nbv keeps one pool per size, so the
    // ranking's `local_pool` is this one). Only the parallel steps run in it: the problem
    // is built and dropped on this thread, and the ranking allocates its buffers here
    // too, so that a pool worker allocates no more than in `Scene.rank`. Built and
    // dropped on a worker, the problem pushed the worker's allocator arena past glibc's
    // trim threshold, which handed the memory back to the system on every call.
    let pool = parallelism.local_pool().map_err(nbv_error)?;
    // The 4×4s are converted straight from the caller's array, with the GIL held (about
    // half of what building the problem costs, ~1 ms for 10 000 poses on one thread, and
    // in the pool on more): a copy of it was 1.3 MB more on the heap each call, enough to
    // push the heap over glibc's trim threshold when the call's memory was freed.
    let candidates = with_values(
        candidates,
        "candidates",
        &[Dim::Any("K"), Dim::Fixed(4), Dim::Fixed(4)],
        |pose_data, _| {
            let k = pose_data.len() / 16;
            let ids = match ids {
                Some(ids) if ids.len() != k => {
                    return Err(arg_error(
                        "ids",
                        format!("expected {k} ids (one per candidate), got {}", ids.len()),
                    ));
                }
                Some(ids) => ids,
                None => default_ids(k),
            };
            candidates_from_row_major(ids, pose_data, &pool, parallelism)
        },
    )??;
    let ranking = py.detach(move || {
        let problem = ViewProblem::try_new(candidates, camera, noise, belief, points)
            .and_then(|p| p.with_current_view(current_view))
            .and_then(|p| p.with_lambda(lam))
            .map(|p| p.with_cost_model(cost))
            .map_err(nbv_error)?;
        let options = RankOptions::new(parallelism);
        match top {
            // Only the best `n` views' ids are copied.
            Some(n) => problem.rank_top(n, &options),
            // Built for this call only: its ids move into the ranking.
            None => problem.into_ranking(&options),
        }
        .map_err(nbv_error)
    });
    Ok(Ranking { ranking: ranking? })
}

/// Candidates from ids and their row-major 4×4 `T_world_camera`s (16 entries each),
/// converted in `pool` unless `parallelism` is serial; an error names the first bad pose
/// (`candidates[3]`).
fn candidates_from_row_major(
    ids: Vec<String>,
    data: &[f64],
    pool: &LocalPool,
    parallelism: Parallelism,
) -> PyResult<Vec<Candidate>> {
    let convert = |(i, (id, m)): (usize, (String, &[f64]))| {
        pose_from_row_major(m)
            .map(|t| Candidate::new(id, t))
            .map_err(|e| arg_error(&format!("candidates[{i}]"), e))
    };
    if parallelism.is_serial() {
        return ids
            .into_iter()
            .zip(data.chunks_exact(16))
            .enumerate()
            .map(convert)
            .collect();
    }
    // Converted in the pool into a buffer this thread allocated (so it stays in this
    // thread's allocator arena), as `Option`s that become the candidates in place. A bad
    // pose is looked for again serially, for the first error in input order with its
    // message (a parallel `collect` into a `Result` may return any one).
    let mut converted: Vec<Option<Candidate>> = Vec::with_capacity(ids.len());
    pool.install(|| {
        ids.into_par_iter()
            .zip(data.par_chunks_exact(16))
            .map(|(id, m)| pose_from_row_major(m).ok().map(|t| Candidate::new(id, t)))
            .collect_into_vec(&mut converted);
    });
    match converted.into_iter().collect::<Option<Vec<Candidate>>>() {
        Some(candidates) => Ok(candidates),
        None => Err(first_bad_pose(data)),
    }
}

/// The error for the first pose of `data` (row-major 4×4s) that is not a rigid
/// transform: `candidates[3]: ...`, as the serial conversion reports it.
fn first_bad_pose(data: &[f64]) -> PyErr {
    data.chunks_exact(16)
        .enumerate()
        .find_map(|(i, m)| {
            pose_from_row_major(m)
                .err()
                .map(|e| arg_error(&format!("candidates[{i}]"), e))
        })
        .unwrap_or_else(|| arg_error("candidates", "a pose failed to convert only in the pool"))
}

/// Default ids: the input positions, zero-padded to one width so that the id tie rule
/// keeps the input order.
pub(crate) fn default_ids(k: usize) -> Vec<String> {
    let width = k.saturating_sub(1).to_string().len();
    // The decimal digits of `i`, counted up like an odometer rather than formatted: 10 000
    // ids took 5.2 M instructions with `format!`, 4.2 M now (callgrind), nearly all of it
    // the one allocation each id needs.
    let mut digits = vec![b'0'; width];
    let mut ids = Vec::with_capacity(k);
    for _ in 0..k {
        ids.push(digits.iter().map(|&d| char::from(d)).collect());
        for d in digits.iter_mut().rev() {
            if *d == b'9' {
                *d = b'0';
            } else {
                *d += 1;
                break;
            }
        }
    }
    ids
}

/// The Fisher information J (6×6, over ξ = [ρ; φ] of the object pose, right
/// perturbation) that one view gives: J = Σ HᵢᵀHᵢ / σ² over the points the camera at
/// ``t_world_camera`` sees of the object at ``t_world_object`` (visibility: in front of
/// the near plane, inside the image, facing the camera when ``normals`` are given).
///
/// The camera crate's one fused kernel, as in every ranking. Shape (6, 6).
#[pyfunction]
#[pyo3(signature = (camera, t_world_object, points, t_world_camera, sigma_px=1.0, normals=None))]
pub(crate) fn view_information<'py>(
    py: Python<'py>,
    camera: &Camera,
    t_world_object: &Bound<'py, PyAny>,
    points: &Bound<'py, PyAny>,
    t_world_camera: &Bound<'py, PyAny>,
    sigma_px: f64,
    normals: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let t_world_object = read_pose(t_world_object, "t_world_object")?;
    let t_world_camera = read_pose(t_world_camera, "t_world_camera")?;
    let points = object_points(points, normals)?;
    let noise = noise(sigma_px)?;
    let camera = camera.camera;
    let information = py.detach(move || {
        let scorer = ViewScorer::try_new(
            vec![Candidate::new("view", t_world_camera)],
            camera,
            noise,
            points,
        )?;
        scorer.information(0, &t_world_object).map(|(j, _, _)| j)
    });
    matrix6_array(py, &information.map_err(nbv_error)?)
}

/// The information gain ½·logdet(I + ΣJ) in nats of a view with information J under a
/// belief with covariance Σ (both 6×6 over ξ = [ρ; φ]); fisher's D gain, as every
/// ranking computes it. ``ValueError`` for a Σ that is not symmetric positive definite
/// or a J that is not symmetric positive semidefinite.
#[pyfunction]
pub(crate) fn gain_nats(
    covariance: &Bound<'_, PyAny>,
    information: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    let sigma = read_matrix6(covariance, "covariance")?;
    let j = read_matrix6(information, "information")?;
    let prior = GaussianPrior6::try_new(&sigma).map_err(|e| arg_error("covariance", e))?;
    let j = Information6::try_new(&j).map_err(|e| arg_error("information", e))?;
    prior.gain_nats(&j).map_err(numerical)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_ids_sort_in_input_order() {
        assert_eq!(default_ids(3), ["0", "1", "2"]);
        let ids = default_ids(11);
        assert_eq!((ids[0].as_str(), ids[10].as_str()), ("00", "10"));
        let mut sorted = ids.clone();
        sorted.sort();
        assert_eq!(sorted, ids);
        assert!(default_ids(0).is_empty());
        // The odometer gives what `format!` gives, across every change of width.
        for k in [1, 2, 9, 10, 11, 99, 100, 101, 1000, 1001] {
            let width = (k - 1).to_string().len();
            let formatted: Vec<String> = (0..k).map(|i| format!("{i:0width$}")).collect();
            assert_eq!(default_ids(k), formatted, "k = {k}");
        }
    }
}
