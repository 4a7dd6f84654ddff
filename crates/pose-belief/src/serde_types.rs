//! Explicit JSON shapes for poses and pose beliefs.
//!
//! nalgebra's own serde output is column-major with quaternions as
//! `[x, y, z, w]`; files never use it. Instead these shadow types fix the
//! shapes, with named quaternion fields and row-major nested arrays:
//!
//! ```json
//! {"translation": [x, y, z], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}
//! {"translation": [x, y, z], "rotation": [[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]]}
//! {"mean": <pose>, "covariance": [[6 numbers], ... 6 rows]}
//! ```
//!
//! [`Se3`] and [`PoseGaussian`] (de)serialise through these types with
//! `#[serde(try_from, into)]`, so every validation failure is a serde error
//! (with a path when read through `serde_path_to_error`). On input exactly
//! one of `quaternion` and `rotation` must be present; a quaternion norm off
//! by more than [`FILE_QUATERNION_NORM_TOLERANCE`] is an error and smaller
//! drift is normalised; a rotation matrix must be orthonormal within
//! [`FILE_ROTATION_MATRIX_TOLERANCE`] with det +1. Output always uses
//! `quaternion`. Unknown fields are errors.

use nalgebra::{Matrix3, Matrix6, Quaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::so3::{FILE_QUATERNION_NORM_TOLERANCE, FILE_ROTATION_MATRIX_TOLERANCE};
use crate::{PoseError, PoseGaussian, Se3, So3};

/// A 3x3 matrix as row-major nested arrays: `m[row][col]`.
pub type Matrix3Json = [[f64; 3]; 3];

/// A 6x6 matrix as row-major nested arrays: `m[row][col]`.
pub type Matrix6Json = [[f64; 6]; 6];

/// Row-major nested arrays from a 3x3 matrix.
///
/// ```
/// use pose_belief::{Matrix3, serde_types::matrix3_to_json};
/// let m = Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0);
/// assert_eq!(matrix3_to_json(&m)[0], [1.0, 2.0, 3.0]);
/// ```
pub fn matrix3_to_json(m: &Matrix3<f64>) -> Matrix3Json {
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// A 3x3 matrix from row-major nested arrays.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::serde_types::matrix3_from_json;
/// let m = matrix3_from_json(&[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]]);
/// assert_relative_eq!(m[(0, 2)], 3.0);
/// ```
pub fn matrix3_from_json(rows: &Matrix3Json) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| rows[r][c])
}

/// Row-major nested arrays from a 6x6 matrix.
///
/// ```
/// use pose_belief::{Matrix6, serde_types::matrix6_to_json};
/// let m = Matrix6::from_fn(|r, c| (10 * r + c) as f64);
/// assert_eq!(matrix6_to_json(&m)[1][5], 15.0);
/// ```
pub fn matrix6_to_json(m: &Matrix6<f64>) -> Matrix6Json {
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// A 6x6 matrix from row-major nested arrays.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::serde_types::{matrix6_from_json, matrix6_to_json};
/// use pose_belief::Matrix6;
/// let m = Matrix6::from_fn(|r, c| (10 * r + c) as f64);
/// assert_relative_eq!((matrix6_from_json(&matrix6_to_json(&m))).as_slice(), m.as_slice());
/// ```
pub fn matrix6_from_json(rows: &Matrix6Json) -> Matrix6<f64> {
    Matrix6::from_fn(|r, c| rows[r][c])
}

/// A Hamilton quaternion with named fields, `w` the scalar part.
///
/// ```
/// use pose_belief::serde_types::QuaternionJson;
/// let q: QuaternionJson = serde_json::from_str(r#"{"w": 1, "x": 0, "y": 0, "z": 0}"#).unwrap();
/// assert_eq!(q.w, 1.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuaternionJson {
    /// Scalar part.
    pub w: f64,
    /// Coefficient of i.
    pub x: f64,
    /// Coefficient of j.
    pub y: f64,
    /// Coefficient of k.
    pub z: f64,
}

impl From<So3> for QuaternionJson {
    fn from(r: So3) -> Self {
        let [w, x, y, z] = r.quaternion_wxyz();
        Self { w, x, y, z }
    }
}

impl TryFrom<QuaternionJson> for So3 {
    type Error = PoseError;
    /// Accepts norms within [`FILE_QUATERNION_NORM_TOLERANCE`] and normalises.
    fn try_from(q: QuaternionJson) -> Result<Self, PoseError> {
        So3::try_from_quaternion_within(
            &Quaternion::new(q.w, q.x, q.y, q.z),
            FILE_QUATERNION_NORM_TOLERANCE,
        )
    }
}

/// The JSON shadow of [`Se3`]: translation (metres) plus exactly one of a
/// quaternion or a row-major rotation matrix.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::Se3;
/// let t: Se3 = serde_json::from_str(
///     r#"{"translation": [1, 2, 3], "rotation": [[0, -1, 0], [1, 0, 0], [0, 0, 1]]}"#,
/// ).unwrap();
/// assert_relative_eq!(t.log()[5], std::f64::consts::FRAC_PI_2, epsilon = 1e-15);
/// let json = serde_json::to_string(&t).unwrap();
/// assert!(json.contains("\"quaternion\""));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseJson {
    /// Translation `[x, y, z]` in metres.
    pub translation: [f64; 3],
    /// Rotation as a unit quaternion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quaternion: Option<QuaternionJson>,
    /// Rotation as a row-major 3x3 matrix.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<Matrix3Json>,
}

impl From<Se3> for PoseJson {
    fn from(t: Se3) -> Self {
        let p = t.translation();
        Self {
            translation: [p.x, p.y, p.z],
            quaternion: Some(QuaternionJson::from(*t.rotation())),
            rotation: None,
        }
    }
}

impl TryFrom<PoseJson> for Se3 {
    type Error = PoseError;
    fn try_from(p: PoseJson) -> Result<Self, PoseError> {
        let translation = Vector3::from(p.translation);
        if !translation.iter().all(|v| v.is_finite()) {
            return Err(PoseError::NonFinite {
                what: "translation",
            });
        }
        let rotation = match (p.quaternion, p.rotation) {
            (Some(q), None) => So3::try_from(q)?,
            (None, Some(m)) => {
                So3::try_from_matrix_within(&matrix3_from_json(&m), FILE_ROTATION_MATRIX_TOLERANCE)?
            }
            (Some(_), Some(_)) => {
                return Err(PoseError::RotationFieldCount {
                    found: "found both",
                });
            }
            (None, None) => {
                return Err(PoseError::RotationFieldCount {
                    found: "found neither",
                });
            }
        };
        Ok(Se3::from_parts(rotation, translation))
    }
}

/// The JSON shadow of [`PoseGaussian`]: `{"mean": pose, "covariance": 6x6}`
/// with the covariance row-major over `ξ = [ρ; φ]` (right perturbation).
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::PoseGaussian;
/// let json = r#"{"mean": {"translation": [0, 0, 1], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}},
///   "covariance": [[1e-4,0,0,0,0,0],[0,1e-4,0,0,0,0],[0,0,1e-4,0,0,0],
///                  [0,0,0,1e-2,0,0],[0,0,0,0,1e-2,0],[0,0,0,0,0,1e-2]]}"#;
/// let g: PoseGaussian = serde_json::from_str(json).unwrap();
/// assert_relative_eq!(g.covariance()[(3, 3)], 1e-2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseGaussianJson {
    /// The mean pose (validated as it is read, so errors point at `mean`).
    pub mean: Se3,
    /// Row-major 6x6 covariance in the mean's tangent, `ξ = [ρ; φ]`.
    pub covariance: Matrix6Json,
}

impl From<PoseGaussian> for PoseGaussianJson {
    fn from(g: PoseGaussian) -> Self {
        Self {
            mean: *g.mean(),
            covariance: matrix6_to_json(g.covariance()),
        }
    }
}

impl TryFrom<PoseGaussianJson> for PoseGaussian {
    type Error = PoseError;
    fn try_from(g: PoseGaussianJson) -> Result<Self, PoseError> {
        PoseGaussian::try_new(g.mean, matrix6_from_json(&g.covariance))
    }
}
