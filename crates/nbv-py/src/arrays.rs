//! numpy arrays in and out.
//!
//! Inputs are float64 numpy arrays in any memory order (C, Fortran or strided views); they
//! are read in logical (row-major) order, so `a[i, j]` is row `i`, column `j` whatever the
//! layout. A wrong type, dtype or shape, or a NaN or infinity, is a `ValueError` that names
//! the argument and the expected shape. Outputs are fresh C-ordered float64 arrays.

use nalgebra::{Matrix4, Matrix6, Point3, Vector3, Vector6};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pose_belief::Se3;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString};

/// One axis of an expected array shape: a fixed length, or any length (named in messages).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Dim {
    /// Exactly this many.
    Fixed(usize),
    /// Any number, written as this letter (`N`, `K`).
    Any(&'static str),
}

/// The expected shape as Python writes it: `(N, 3)`, `(6,)`.
pub(crate) fn shape_text(dims: &[Dim]) -> String {
    let parts: Vec<String> = dims
        .iter()
        .map(|d| match d {
            Dim::Fixed(n) => n.to_string(),
            Dim::Any(name) => (*name).to_owned(),
        })
        .collect();
    tuple_text(&parts)
}

/// A shape as Python writes it: `(5, 3)`, `(6,)`, `()`.
pub(crate) fn tuple_text(parts: &[String]) -> String {
    match parts {
        [one] => format!("({one},)"),
        _ => format!("({})", parts.join(", ")),
    }
}

/// Whether `got` fits `dims`.
pub(crate) fn shape_fits(dims: &[Dim], got: &[usize]) -> bool {
    dims.len() == got.len()
        && dims.iter().zip(got).all(|(d, &g)| match d {
            Dim::Fixed(n) => *n == g,
            Dim::Any(_) => true,
        })
}

/// The first non-finite entry of a row-major array of shape `shape`, as its index text
/// (`(3, 1)`) and value.
pub(crate) fn first_non_finite(data: &[f64], shape: &[usize]) -> Option<(String, f64)> {
    let flat = data.iter().position(|v| !v.is_finite())?;
    let mut rest = flat;
    let mut index = vec![0usize; shape.len()];
    for (axis, &len) in shape.iter().enumerate().rev() {
        let len = len.max(1);
        index[axis] = rest % len;
        rest /= len;
    }
    let parts: Vec<String> = index.iter().map(ToString::to_string).collect();
    Some((tuple_text(&parts), data[flat]))
}

fn value_error(msg: String) -> PyErr {
    PyValueError::new_err(msg)
}

/// Reads `obj` (the argument `name`) as a finite float64 array of shape `dims`: its entries
/// in row-major order and its shape.
pub(crate) fn read(
    obj: &Bound<'_, PyAny>,
    name: &str,
    dims: &[Dim],
) -> PyResult<(Vec<f64>, Vec<usize>)> {
    with_values(obj, name, dims, |data, shape| {
        (data.to_vec(), shape.to_vec())
    })
}

/// Checks `obj` (the argument `name`) as [`read`] does and calls `f` with its entries in
/// row-major order and its shape: borrowed from the array when it is C-contiguous (what
/// numpy makes by default), so a large input is not copied; copied otherwise.
///
/// `f` runs with the GIL held, which is what makes the borrow sound: no Python code can
/// write to the array meanwhile. It may hand the slice to other threads (a rayon pool)
/// as long as it waits for them, since they touch no Python object.
pub(crate) fn with_values<R>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    dims: &[Dim],
    f: impl FnOnce(&[f64], &[usize]) -> R,
) -> PyResult<R> {
    let expected = shape_text(dims);
    let Ok(array) = obj.cast::<PyArrayDyn<f64>>() else {
        let got = match obj.cast::<PyUntypedArray>() {
            Ok(a) => {
                let shape: Vec<String> = a.shape().iter().map(ToString::to_string).collect();
                format!(
                    "an array of dtype {} and shape {}",
                    a.dtype(),
                    tuple_text(&shape)
                )
            }
            Err(_) => format!("{}", obj.get_type().name()?),
        };
        return Err(value_error(format!(
            "{name}: expected a float64 numpy array of shape {expected}, got {got}"
        )));
    };
    let shape = array.shape().to_vec();
    if !shape_fits(dims, &shape) {
        let got: Vec<String> = shape.iter().map(ToString::to_string).collect();
        return Err(value_error(format!(
            "{name}: expected shape {expected}, got {}",
            tuple_text(&got)
        )));
    }
    let readonly = array
        .try_readonly()
        .map_err(|e| value_error(format!("{name}: cannot read the array: {e}")))?;
    // A C-contiguous array is borrowed; any other layout (Fortran order, strided views)
    // is walked in logical order, which costs about 40 instructions an entry. `as_slice`
    // alone is not the test: it also accepts a Fortran-contiguous array, whose memory
    // order is not the logical order.
    let contiguous = if array.is_c_contiguous() {
        readonly.as_slice().ok()
    } else {
        None
    };
    let copied: Vec<f64>;
    let data: &[f64] = match contiguous {
        Some(slice) => slice,
        None => {
            copied = readonly.as_array().iter().copied().collect();
            &copied
        }
    };
    // The branch-free test first (it vectorises); the position only on failure.
    if !data.iter().fold(true, |ok, v| ok & v.is_finite())
        && let Some((at, value)) = first_non_finite(data, &shape)
    {
        return Err(value_error(format!(
            "{name}: entry {at} is {value}; every entry must be finite"
        )));
    }
    Ok(f(data, &shape))
}

/// The argument `ids` as strings. A list of `str` (what callers pass, `Scene.ids`
/// included) is read item by item with no iterator protocol; any other sequence of `str`
/// goes through pyo3's extraction, which also gives the `TypeError` for anything else.
pub(crate) fn read_ids(obj: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    if let Ok(list) = obj.cast::<PyList>() {
        let mut ids = Vec::with_capacity(list.len());
        for item in list.iter() {
            match item.cast::<PyString>() {
                Ok(text) => ids.push(text.to_str()?.to_owned()),
                // Not a str: pyo3's own extraction says so, in its words.
                Err(_) => return obj.extract(),
            }
        }
        return Ok(ids);
    }
    obj.extract()
}

/// A 4×4 homogeneous transform `T_a_b` (rotation orthonormal within the pose crate's
/// tolerance, last row `0 0 0 1`).
pub(crate) fn read_pose(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Se3> {
    let (data, _) = read(obj, name, &[Dim::Fixed(4), Dim::Fixed(4)])?;
    pose_from_row_major(&data).map_err(|e| value_error(format!("{name}: {e}")))
}

/// A pose from 16 row-major entries.
pub(crate) fn pose_from_row_major(data: &[f64]) -> Result<Se3, pose_belief::PoseError> {
    Se3::try_from_homogeneous(&Matrix4::from_row_slice(data))
}

/// A 6×6 matrix over ξ = [ρ; φ] (row-major as numpy holds it).
pub(crate) fn read_matrix6(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix6<f64>> {
    let (data, _) = read(obj, name, &[Dim::Fixed(6), Dim::Fixed(6)])?;
    Ok(Matrix6::from_row_slice(&data))
}

/// A 6-vector ξ = [ρ; φ].
pub(crate) fn read_vector6(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector6<f64>> {
    let (data, _) = read(obj, name, &[Dim::Fixed(6)])?;
    Ok(Vector6::from_row_slice(&data))
}

/// An (N, 3) array as points.
pub(crate) fn read_points(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Point3<f64>>> {
    let (data, _) = read(obj, name, &[Dim::Any("N"), Dim::Fixed(3)])?;
    Ok(data
        .chunks_exact(3)
        .map(|p| Point3::new(p[0], p[1], p[2]))
        .collect())
}

/// An (N, 3) array as vectors (normals).
pub(crate) fn read_vectors(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Vector3<f64>>> {
    Ok(read_points(obj, name)?
        .into_iter()
        .map(|p| p.coords)
        .collect())
}

/// An (N, 2) array of pixels.
pub(crate) fn read_pixels(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; 2]>> {
    let (data, _) = read(obj, name, &[Dim::Any("N"), Dim::Fixed(2)])?;
    Ok(data.chunks_exact(2).map(|p| [p[0], p[1]]).collect())
}

/// A fresh C-ordered array of `shape` holding `data` (row-major).
pub(crate) fn new_array<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    PyArray1::from_vec(py, data).reshape(shape.to_vec())
}

/// A 4×4 homogeneous matrix.
pub(crate) fn pose_array<'py>(py: Python<'py>, t: &Se3) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    new_array(py, row_major4(&t.to_homogeneous()), &[4, 4])
}

/// A (K, 4, 4) stack.
pub(crate) fn poses_array<'py>(
    py: Python<'py>,
    poses: impl ExactSizeIterator<Item = Se3>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let k = poses.len();
    let mut data = Vec::with_capacity(16 * k);
    for t in poses {
        data.extend(row_major4(&t.to_homogeneous()));
    }
    new_array(py, data, &[k, 4, 4])
}

/// A 6×6 matrix.
pub(crate) fn matrix6_array<'py>(
    py: Python<'py>,
    m: &Matrix6<f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let data: Vec<f64> = (0..6)
        .flat_map(|r| (0..6).map(move |c| m[(r, c)]))
        .collect();
    new_array(py, data, &[6, 6])
}

/// A vector (1-D array).
pub(crate) fn vector_array<'py>(
    py: Python<'py>,
    v: &[f64],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    new_array(py, v.to_vec(), &[v.len()])
}

fn row_major4(m: &Matrix4<f64>) -> Vec<f64> {
    (0..4)
        .flat_map(|r| (0..4).map(move |c| m[(r, c)]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_written_as_python_tuples() {
        assert_eq!(shape_text(&[Dim::Any("N"), Dim::Fixed(3)]), "(N, 3)");
        assert_eq!(shape_text(&[Dim::Fixed(6)]), "(6,)");
        assert_eq!(tuple_text(&[]), "()");
    }

    #[test]
    fn shape_fits_fixed_and_free_axes() {
        let dims = [Dim::Any("K"), Dim::Fixed(4), Dim::Fixed(4)];
        assert!(shape_fits(&dims, &[7, 4, 4]));
        assert!(shape_fits(&dims, &[0, 4, 4]));
        assert!(!shape_fits(&dims, &[7, 4, 3]));
        assert!(!shape_fits(&dims, &[4, 4]));
    }

    #[test]
    fn first_non_finite_names_the_index() {
        let data = [0.0, 1.0, 2.0, 3.0, f64::NAN, 5.0];
        let (at, value) = first_non_finite(&data, &[2, 3]).unwrap_or_default();
        assert_eq!(at, "(1, 1)");
        assert!(value.is_nan());
        assert_eq!(first_non_finite(&[1.0, 2.0], &[2]), None);
        let (at, value) = first_non_finite(&[1.0, f64::INFINITY], &[2]).unwrap_or_default();
        assert_eq!((at.as_str(), value), ("(1,)", f64::INFINITY));
    }

    #[test]
    fn poses_read_row_major() {
        let data = [
            1.0, 0.0, 0.0, 0.1, //
            0.0, 1.0, 0.0, 0.2, //
            0.0, 0.0, 1.0, 0.3, //
            0.0, 0.0, 0.0, 1.0,
        ];
        let t = pose_from_row_major(&data).unwrap_or_else(|_| Se3::identity());
        assert_eq!(t.translation().as_slice(), &[0.1, 0.2, 0.3]);
        let mut skew = data;
        skew[1] = 0.5;
        assert!(pose_from_row_major(&skew).is_err());
    }
}
