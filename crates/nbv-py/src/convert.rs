//! `nbv.se3` and `nbv.covariance`: pose-belief's Lie-group maps and covariance
//! conversions on numpy arrays.

use numpy::PyArrayDyn;
use pose_belief::{Se3, covariance as pb_cov};
use pyo3::prelude::*;

use crate::arrays::{
    Dim, matrix6_array, pose_array, read, read_matrix6, read_pose, read_vector6, vector_array,
};

/// Exp of SE(3): the 4×4 transform of ξ = [ρ; φ] (6,), (Exp(φ), V(φ)·ρ) with V the left
/// Jacobian of SO(3).
#[pyfunction]
fn exp<'py>(py: Python<'py>, xi: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let xi = read_vector6(xi, "xi")?;
    pose_array(py, &Se3::exp(&xi))
}

/// Log of SE(3): ξ = [ρ; φ] (6,) of a rigid 4×4 transform, the inverse of :func:`exp`
/// (rotation angle in [0, π]).
#[pyfunction]
fn log<'py>(py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let t = read_pose(t, "t")?;
    vector_array(py, t.log().as_slice())
}

/// The adjoint Ad_T (6×6) over ξ = [ρ; φ]: [[R, [t]×R], [0, R]], so that
/// T·Exp(ξ)·T⁻¹ = Exp(Ad_T·ξ).
#[pyfunction]
fn adjoint<'py>(py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let t = read_pose(t, "t")?;
    matrix6_array(py, &t.adjoint())
}

/// The module `nbv.se3`.
pub(crate) fn se3_module<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyModule>> {
    let m = PyModule::new(py, "se3")?;
    m.add(
        "__doc__",
        "SE(3) maps on numpy arrays: exp, log and adjoint. ξ = [ρ; φ] (translation first), \
         T is a rigid 4×4 transform.",
    )?;
    m.add_function(wrap_pyfunction!(exp, &m)?)?;
    m.add_function(wrap_pyfunction!(log, &m)?)?;
    m.add_function(wrap_pyfunction!(adjoint, &m)?)?;
    Ok(m)
}

macro_rules! with_pose {
    ($(#[$doc:meta])* $name:ident, $rust:path, $pose:literal) => {
        $(#[$doc])*
        #[pyfunction]
        fn $name<'py>(
            py: Python<'py>,
            t: &Bound<'py, PyAny>,
            cov: &Bound<'py, PyAny>,
        ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
            let t = read_pose(t, $pose)?;
            let c = read_matrix6(cov, "cov")?;
            matrix6_array(py, &$rust(&t, &c))
        }
    };
}

macro_rules! without_pose {
    ($(#[$doc:meta])* $name:ident, $rust:path) => {
        $(#[$doc])*
        #[pyfunction]
        fn $name<'py>(py: Python<'py>, cov: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
            let c = read_matrix6(cov, "cov")?;
            matrix6_array(py, &$rust(&c))
        }
    };
}

with_pose!(
    /// ``left_from_right(t, cov)``: the left-perturbation (world-frame tangent) covariance
    /// Ad_T·Σ·Ad_Tᵀ of a right-perturbation covariance at mean ``t`` (4×4).
    left_from_right, pb_cov::left_from_right, "t"
);
with_pose!(
    /// ``right_from_left(t, cov)``: the inverse of :func:`left_from_right`.
    right_from_left, pb_cov::right_from_left, "t"
);
with_pose!(
    /// ``ros_parent_frame_from_right(t, cov)``: ROS ``PoseWithCovariance`` read in the
    /// parent (header) frame, diag(R, R)·Σ·diag(R, R)ᵀ (the safer reading of a ROS
    /// covariance of unknown origin).
    ros_parent_frame_from_right, pb_cov::ros_parent_frame_from_right, "t"
);
with_pose!(
    /// ``right_from_ros_parent_frame(t, cov)``: the inverse of
    /// :func:`ros_parent_frame_from_right`.
    right_from_ros_parent_frame, pb_cov::right_from_ros_parent_frame, "t"
);
with_pose!(
    /// ``right_in_frame(t_other_world, cov)``: a right-perturbation covariance after
    /// ``T_other_object = T_other_world · T_world_object``: unchanged.
    right_in_frame, pb_cov::right_in_frame, "t_other_world"
);
with_pose!(
    /// ``left_in_frame(t_other_world, cov)``: a left-perturbation covariance after the
    /// same change of frame, Ad·Σ_l·Adᵀ with Ad of ``t_other_world``.
    left_in_frame, pb_cov::left_in_frame, "t_other_world"
);
with_pose!(
    /// ``right_of_inverse(t, cov)``: the right-perturbation covariance of T⁻¹,
    /// Ad_T·Σ·Ad_Tᵀ.
    right_of_inverse, pb_cov::right_of_inverse, "t"
);
without_pose!(
    /// ``gtsam_from_right(cov)``: a GTSAM ``Pose3`` marginal covariance (tangent rotation
    /// first, [ω; v]): the two 3×3 blocks swapped, bit for bit.
    gtsam_from_right, pb_cov::gtsam_from_right
);
without_pose!(
    /// ``right_from_gtsam(cov)``: the inverse of :func:`gtsam_from_right`.
    right_from_gtsam, pb_cov::right_from_gtsam
);
without_pose!(
    /// ``ros_child_frame_from_right(cov)``: ROS covariance read in the child frame, which
    /// is exactly the right perturbation (the identity).
    ros_child_frame_from_right, pb_cov::ros_child_frame_from_right
);
without_pose!(
    /// ``right_from_ros_child_frame(cov)``: the inverse of
    /// :func:`ros_child_frame_from_right` (the identity).
    right_from_ros_child_frame, pb_cov::right_from_ros_child_frame
);

/// ``from_row_major(flat)``: the 6×6 matrix of ROS's row-major ``float64[36]`` (36,).
#[pyfunction]
fn from_row_major<'py>(
    py: Python<'py>,
    flat: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (data, _) = read(flat, "flat", &[Dim::Fixed(36)])?;
    let mut a = [0.0; 36];
    a.copy_from_slice(&data);
    matrix6_array(py, &pb_cov::from_row_major(&a))
}

/// ``to_row_major(cov)``: ROS's row-major ``float64[36]`` (36,) of a 6×6 matrix.
#[pyfunction]
fn to_row_major<'py>(
    py: Python<'py>,
    cov: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let c = read_matrix6(cov, "cov")?;
    vector_array(py, &pb_cov::to_row_major(&c))
}

/// The module `nbv.covariance`.
pub(crate) fn covariance_module<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyModule>> {
    let m = PyModule::new(py, "covariance")?;
    m.add(
        "__doc__",
        "Covariance conversions between nbv's convention (ξ = [ρ; φ], right perturbation \
         T = T̄·Exp(ξ)) and others: left perturbation, GTSAM, ROS, change of frame, inverse. \
         Each is a linear map A of the tangent applied as A·Σ·Aᵀ (docs/conventions.md).",
    )?;
    m.add_function(wrap_pyfunction!(left_from_right, &m)?)?;
    m.add_function(wrap_pyfunction!(right_from_left, &m)?)?;
    m.add_function(wrap_pyfunction!(gtsam_from_right, &m)?)?;
    m.add_function(wrap_pyfunction!(right_from_gtsam, &m)?)?;
    m.add_function(wrap_pyfunction!(ros_parent_frame_from_right, &m)?)?;
    m.add_function(wrap_pyfunction!(right_from_ros_parent_frame, &m)?)?;
    m.add_function(wrap_pyfunction!(ros_child_frame_from_right, &m)?)?;
    m.add_function(wrap_pyfunction!(right_from_ros_child_frame, &m)?)?;
    m.add_function(wrap_pyfunction!(right_in_frame, &m)?)?;
    m.add_function(wrap_pyfunction!(left_in_frame, &m)?)?;
    m.add_function(wrap_pyfunction!(right_of_inverse, &m)?)?;
    m.add_function(wrap_pyfunction!(from_row_major, &m)?)?;
    m.add_function(wrap_pyfunction!(to_row_major, &m)?)?;
    Ok(m)
}
