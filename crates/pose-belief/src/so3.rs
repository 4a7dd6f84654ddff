use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// Below this rotation angle (radians) exp/log use Taylor expansions.
pub(crate) const SMALL_ANGLE_RAD: f64 = 1e-4;

/// A 3D rotation, stored as a unit Hamilton quaternion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct So3 {
    q: UnitQuaternion<f64>,
}

/// The skew-symmetric matrix `[v]×` with `[v]× w = v × w`.
///
/// ```
/// use pose_belief::{so3::hat, Vector3};
/// let v = Vector3::new(1.0, 2.0, 3.0);
/// let w = Vector3::new(-0.5, 0.25, 4.0);
/// assert!((hat(&v) * w - v.cross(&w)).norm() < 1e-15);
/// ```
pub fn hat(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl So3 {
    /// The identity rotation.
    pub fn identity() -> Self {
        Self {
            q: UnitQuaternion::identity(),
        }
    }

    /// Wraps a nalgebra unit quaternion (already unit by construction).
    pub fn from_unit_quaternion(q: UnitQuaternion<f64>) -> Self {
        Self { q }
    }

    /// The unit quaternion.
    pub fn unit_quaternion(&self) -> UnitQuaternion<f64> {
        self.q
    }

    /// The 3x3 rotation matrix.
    pub fn matrix(&self) -> Matrix3<f64> {
        self.q.to_rotation_matrix().into_inner()
    }

    /// Exp: rotation vector φ (axis · angle, radians) to rotation.
    pub fn exp(phi: &Vector3<f64>) -> Self {
        let theta2 = phi.norm_squared();
        let theta = theta2.sqrt();
        let (w, s) = if theta < SMALL_ANGLE_RAD {
            // cos(θ/2) and sin(θ/2)/θ by Taylor series.
            (1.0 - theta2 / 8.0, 0.5 - theta2 / 48.0)
        } else {
            let half = 0.5 * theta;
            (half.cos(), half.sin() / theta)
        };
        let q = nalgebra::Quaternion::new(w, s * phi.x, s * phi.y, s * phi.z);
        Self {
            q: UnitQuaternion::new_unchecked(q),
        }
    }

    /// Composition `self · other`.
    pub fn compose(&self, other: &Self) -> Self {
        Self { q: self.q * other.q }
    }

    /// The inverse rotation.
    pub fn inverse(&self) -> Self {
        Self {
            q: self.q.inverse(),
        }
    }

    /// Rotates a vector.
    pub fn act(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.q * v
    }
}

impl std::ops::Mul for So3 {
    type Output = So3;
    fn mul(self, rhs: So3) -> So3 {
        self.compose(&rhs)
    }
}
