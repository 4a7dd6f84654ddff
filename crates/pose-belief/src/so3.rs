//! The rotation group SO(3), stored as a unit Hamilton quaternion.
//!
//! Tangent vectors are rotation vectors φ (axis times angle, radians). The
//! group's Exp/Log, hat/vee and Jacobians are derived in
//! `docs/derivations/se3.md`.

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

use crate::PoseError;

/// Below this rotation angle (radians) Exp, Log and the SO(3) Jacobians use
/// Taylor expansions. The series are truncated after the θ⁴ term, whose
/// neglected remainder is below 1e-24 at this angle.
pub(crate) const SMALL_ANGLE_RAD: f64 = 1e-4;

/// Tolerance of the strict constructors ([`So3::try_from_quaternion`],
/// [`So3::try_from_matrix`]): a quaternion norm or an entry of `RᵀR − I` may
/// differ from the ideal by at most this much. It admits accumulated rounding
/// from a few hundred floating-point operations, nothing more; anything larger
/// is a caller bug or a file that needs the tolerant constructors.
pub const STRICT_UNIT_TOLERANCE: f64 = 1e-10;

/// Tolerance used for quaternions read from files (the JSON scene format):
/// `|‖q‖ − 1|` above this is an error, smaller drift (for example from
/// printing with 7 significant digits) is normalised away.
pub const FILE_QUATERNION_NORM_TOLERANCE: f64 = 1e-6;

/// Tolerance used for rotation matrices read from files: every entry of
/// `RᵀR − I` must be within this of zero, otherwise the matrix is rejected.
/// Matrices within it are projected onto the nearest rotation.
pub const FILE_ROTATION_MATRIX_TOLERANCE: f64 = 1e-6;

/// A quaternion or matrix with norm (or smallest singular value) below this
/// cannot be normalised into a rotation meaningfully.
const DEGENERATE_NORM: f64 = 1e-12;

/// A 3D rotation, stored as a unit Hamilton quaternion.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{So3, Vector3};
/// let r = So3::exp(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
/// assert_relative_eq!((r.act(&Vector3::x())).as_slice(), (Vector3::y()).as_slice(), epsilon = 1e-15);
/// ```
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
#[inline]
pub fn hat(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The inverse of [`hat`]: reads `v` from the strictly lower entries of a
/// skew-symmetric matrix, `v = (m₂₁, m₀₂, m₁₀)`. The upper entries are
/// ignored (no symmetrisation is attempted).
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{so3::{hat, vee}, Vector3};
/// let v = Vector3::new(0.3, -1.2, 2.5);
/// assert_relative_eq!((vee(&hat(&v))).as_slice(), v.as_slice());
/// ```
#[inline]
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)])
}

/// Coefficients `(a, b)` of `J_l(φ) = I + a [φ]× + b [φ]×²`:
/// `a = (1 − cos θ)/θ²`, `b = (θ − sin θ)/θ³`.
#[inline]
pub(crate) fn jacobian_coefficients(theta2: f64) -> (f64, f64) {
    if theta2 < SMALL_ANGLE_RAD * SMALL_ANGLE_RAD {
        (
            0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0,
            1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0,
        )
    } else {
        let theta = theta2.sqrt();
        // 1 − cos θ = 2 sin²(θ/2) avoids cancellation.
        let s = (0.5 * theta).sin();
        (
            2.0 * s * s / theta2,
            (theta - theta.sin()) / (theta2 * theta),
        )
    }
}

/// Coefficient `c` of `J_l⁻¹(φ) = I − ½ [φ]× + c [φ]×²`:
/// `c = (1 − (θ/2) cot(θ/2)) / θ²`.
#[inline]
fn inverse_jacobian_coefficient(theta2: f64) -> f64 {
    if theta2 < SMALL_ANGLE_RAD * SMALL_ANGLE_RAD {
        1.0 / 12.0 + theta2 / 720.0 + theta2 * theta2 / 30240.0
    } else {
        let theta = theta2.sqrt();
        let half = 0.5 * theta;
        (1.0 - half * half.cos() / half.sin()) / theta2
    }
}

fn check_finite_quaternion(q: &Quaternion<f64>) -> Result<(), PoseError> {
    if q.coords.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(PoseError::NonFinite { what: "quaternion" })
    }
}

fn check_finite_matrix(m: &Matrix3<f64>) -> Result<(), PoseError> {
    // Branch-free (it vectorises); which entry failed is not reported.
    if m.iter().fold(true, |ok, c| ok & c.is_finite()) {
        Ok(())
    } else {
        Err(PoseError::NonFinite {
            what: "rotation matrix",
        })
    }
}

impl So3 {
    /// The identity rotation.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// assert_relative_eq!((So3::identity().log()).as_slice(), (Vector3::zeros()).as_slice());
    /// ```
    #[inline]
    pub fn identity() -> Self {
        Self {
            q: UnitQuaternion::identity(),
        }
    }

    /// Wraps a nalgebra unit quaternion (already unit by construction).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, UnitQuaternion, Vector3};
    /// let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5);
    /// assert_relative_eq!((So3::from_unit_quaternion(q).log()).as_slice(), (Vector3::new(0.0, 0.0, 0.5)).as_slice());
    /// ```
    #[inline]
    pub fn from_unit_quaternion(q: UnitQuaternion<f64>) -> Self {
        Self { q }
    }

    /// Builds a rotation from a Hamilton quaternion `w + xi + yj + zk` that
    /// must already be unit within [`STRICT_UNIT_TOLERANCE`]; anything else is
    /// an error, never silently fixed. The tiny admitted drift is normalised.
    ///
    /// ```
    /// use pose_belief::{So3, Quaternion};
    /// assert!(So3::try_from_quaternion(&Quaternion::new(1.0, 0.0, 0.0, 0.0)).is_ok());
    /// assert!(So3::try_from_quaternion(&Quaternion::new(1.0, 0.1, 0.0, 0.0)).is_err());
    /// ```
    pub fn try_from_quaternion(q: &Quaternion<f64>) -> Result<Self, PoseError> {
        Self::try_from_quaternion_within(q, STRICT_UNIT_TOLERANCE)
    }

    /// Builds a rotation from a quaternion whose norm differs from one by at
    /// most `tolerance` (use [`FILE_QUATERNION_NORM_TOLERANCE`] for file
    /// input), normalising the remaining drift. Larger deviations are an error.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Quaternion, FILE_QUATERNION_NORM_TOLERANCE};
    /// let q = Quaternion::new(0.7071068, 0.7071068, 0.0, 0.0); // 7 digits
    /// let r = So3::try_from_quaternion_within(&q, FILE_QUATERNION_NORM_TOLERANCE).unwrap();
    /// assert_relative_eq!(r.unit_quaternion().norm(), 1.0, epsilon = 1e-15);
    /// let far = Quaternion::new(0.8, 0.7, 0.0, 0.0);
    /// assert!(So3::try_from_quaternion_within(&far, FILE_QUATERNION_NORM_TOLERANCE).is_err());
    /// ```
    pub fn try_from_quaternion_within(
        q: &Quaternion<f64>,
        tolerance: f64,
    ) -> Result<Self, PoseError> {
        check_finite_quaternion(q)?;
        let norm = q.norm();
        if (norm - 1.0).abs() > tolerance {
            return Err(PoseError::NonUnitQuaternion { norm, tolerance });
        }
        Ok(Self {
            q: UnitQuaternion::new_normalize(*q),
        })
    }

    /// Explicitly normalising constructor: accepts any finite quaternion of
    /// non-negligible norm and divides it by its norm. Use this only where a
    /// non-unit input is expected (for example an unnormalised optimiser
    /// state), never to hide bad file data.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Quaternion, Vector3};
    /// let r = So3::try_from_quaternion_normalizing(&Quaternion::new(2.0, 0.0, 0.0, 2.0)).unwrap();
    /// assert_relative_eq!(r.log().as_slice(), (Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)).as_slice(), epsilon = 1e-15);
    /// assert!(So3::try_from_quaternion_normalizing(&Quaternion::new(0.0, 0.0, 0.0, 0.0)).is_err());
    /// ```
    pub fn try_from_quaternion_normalizing(q: &Quaternion<f64>) -> Result<Self, PoseError> {
        check_finite_quaternion(q)?;
        let norm = q.norm();
        if norm < DEGENERATE_NORM {
            return Err(PoseError::DegenerateQuaternion { norm });
        }
        Ok(Self {
            q: UnitQuaternion::new_normalize(*q),
        })
    }

    /// Builds a rotation from a matrix that must be orthonormal within
    /// [`STRICT_UNIT_TOLERANCE`] (every entry of `RᵀR − I`) with determinant
    /// +1. Anything else is an error.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Matrix3, Vector3};
    /// let m = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    /// let r = So3::try_from_matrix(&m).unwrap();
    /// assert_relative_eq!(r.matrix().as_slice(), m.as_slice(), epsilon = 1e-15);
    /// assert!(So3::try_from_matrix(&(m * 1.01)).is_err());
    /// assert!(So3::try_from_matrix(&(-m)).is_err()); // determinant −1
    /// ```
    pub fn try_from_matrix(m: &Matrix3<f64>) -> Result<Self, PoseError> {
        Self::try_from_matrix_within(m, STRICT_UNIT_TOLERANCE)
    }

    /// Like [`So3::try_from_matrix`] with a caller-chosen tolerance (use
    /// [`FILE_ROTATION_MATRIX_TOLERANCE`] for file input). A matrix within the
    /// tolerance is projected onto the nearest rotation.
    ///
    /// ```
    /// use pose_belief::{So3, Matrix3, FILE_ROTATION_MATRIX_TOLERANCE};
    /// let m = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 2e-7, 0.0, 0.0, 1.0);
    /// assert!(So3::try_from_matrix(&m).is_err());
    /// assert!(So3::try_from_matrix_within(&m, FILE_ROTATION_MATRIX_TOLERANCE).is_ok());
    /// ```
    pub fn try_from_matrix_within(m: &Matrix3<f64>, tolerance: f64) -> Result<Self, PoseError> {
        check_finite_matrix(m)?;
        Self::from_finite_matrix_within(m, tolerance)
    }

    /// [`So3::try_from_matrix_within`] for a matrix already known to be finite (the
    /// caller checked it, as [`crate::Se3::try_from_homogeneous`] checks all 16 entries
    /// at once).
    pub(crate) fn from_finite_matrix_within(
        m: &Matrix3<f64>,
        tolerance: f64,
    ) -> Result<Self, PoseError> {
        let gram = m.transpose() * m - Matrix3::identity();
        // The largest deviation, branch-free; where it is only on failure. `max` skips a
        // NaN (an overflowed product of huge entries), as the search below does.
        let largest = gram.iter().fold(0.0_f64, |worst, e| worst.max(e.abs()));
        if largest > tolerance {
            let mut worst = (0.0_f64, 0, 0);
            for i in 0..3 {
                for j in 0..3 {
                    let e = gram[(i, j)].abs();
                    if e > worst.0 {
                        worst = (e, i, j);
                    }
                }
            }
            return Err(PoseError::NotARotation {
                reason: format!(
                    "entry ({}, {}) of RᵀR − I is {:e}, more than the tolerance {:e}",
                    worst.1,
                    worst.2,
                    gram[(worst.1, worst.2)],
                    tolerance
                ),
            });
        }
        let det = m.determinant();
        if det <= 0.0 {
            return Err(PoseError::NotARotation {
                reason: format!("determinant is {det}, expected +1 (a reflection?)"),
            });
        }
        // Shepperd-style conversion then normalisation; for a matrix within
        // the tolerance this is the nearest rotation to first order.
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*m));
        Ok(Self {
            q: UnitQuaternion::new_normalize(q.into_inner()),
        })
    }

    /// Explicitly normalising constructor: projects any finite matrix with
    /// positive determinant onto the nearest rotation (in Frobenius norm),
    /// `R = U Vᵀ` from the SVD `M = U S Vᵀ`. Reflections (det ≤ 0) and
    /// rank-deficient matrices are errors.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Matrix3};
    /// let r = So3::try_from_matrix_normalizing(&Matrix3::from_diagonal_element(3.0)).unwrap();
    /// assert_relative_eq!(r.matrix().as_slice(), (Matrix3::identity()).as_slice(), epsilon = 1e-15);
    /// assert!(So3::try_from_matrix_normalizing(&Matrix3::zeros()).is_err());
    /// ```
    pub fn try_from_matrix_normalizing(m: &Matrix3<f64>) -> Result<Self, PoseError> {
        check_finite_matrix(m)?;
        let det = m.determinant();
        let scale = m.norm();
        if det <= 0.0 || scale < DEGENERATE_NORM {
            return Err(PoseError::NotARotation {
                reason: format!("determinant is {det}; only det > 0 can be normalised"),
            });
        }
        let svd = m.svd(true, true);
        let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
            return Err(PoseError::NotARotation {
                reason: "singular value decomposition failed".to_string(),
            });
        };
        if svd.singular_values.min() < DEGENERATE_NORM * scale {
            return Err(PoseError::NotARotation {
                reason: "matrix is rank deficient".to_string(),
            });
        }
        let mut r = u * v_t;
        if r.determinant() < 0.0 {
            // Cannot happen for det(M) > 0 up to rounding; fix the sign of the
            // least significant singular direction as the textbook recipe does.
            let mut u2 = u;
            let last = svd
                .singular_values
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(b.1))
                .map_or(2, |(i, _)| i);
            u2.column_mut(last).neg_mut();
            r = u2 * v_t;
        }
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
        Ok(Self {
            q: UnitQuaternion::new_normalize(q.into_inner()),
        })
    }

    /// The unit quaternion.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::So3;
    /// assert_relative_eq!(So3::identity().unit_quaternion().w, 1.0);
    /// ```
    #[inline]
    pub fn unit_quaternion(&self) -> UnitQuaternion<f64> {
        self.q
    }

    /// The quaternion as `[w, x, y, z]` (Hamilton, scalar first), the order
    /// used in files.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// let r = So3::exp(&Vector3::new(std::f64::consts::PI, 0.0, 0.0));
    /// let [w, x, y, z] = r.quaternion_wxyz();
    /// assert_relative_eq!(w, 0.0, epsilon = 1e-15);
    /// assert_relative_eq!(x, 1.0);
    /// assert_eq!((y, z), (0.0, 0.0));
    /// ```
    #[inline]
    pub fn quaternion_wxyz(&self) -> [f64; 4] {
        let q = self.q.quaternion();
        [q.w, q.i, q.j, q.k]
    }

    /// The 3x3 rotation matrix.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// let r = So3::exp(&Vector3::new(0.1, -0.2, 0.3));
    /// assert_relative_eq!((r.matrix() * Vector3::x()).as_slice(), (r.act(&Vector3::x())).as_slice(), epsilon = 1e-15);
    /// ```
    #[inline]
    pub fn matrix(&self) -> Matrix3<f64> {
        self.q.to_rotation_matrix().into_inner()
    }

    /// Exp: rotation vector $\phi$ (axis times angle, radians) to rotation,
    /// $\mathrm{Exp}(\phi) = I + \frac{\sin\theta}{\theta} \phi^\wedge + \frac{1 - \cos\theta}{\theta^2} (\phi^\wedge)^2$
    /// with $\theta = \lVert \phi \rVert$, stored as the quaternion
    /// $(\cos\frac{\theta}{2}, \frac{\sin(\theta/2)}{\theta} \phi)$ (Taylor series below
    /// $10^{-4}$ rad). See `docs/derivations/se3.md`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// let phi = Vector3::new(0.0, 1e-8, 0.0);
    /// assert_relative_eq!((So3::exp(&phi).log()).as_slice(), phi.as_slice(), epsilon = 1e-22);
    /// ```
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

    /// Log: the rotation vector $\phi$ with angle $\theta = \lVert \phi \rVert \in [0, \pi]$.
    ///
    /// Computed from the quaternion $(w, v)$, flipped to $w \ge 0$, as
    ///
    /// $$
    /// \phi = \frac{2 \mathrm{atan2}(\lVert v \rVert, w)}{\lVert v \rVert} v
    /// $$
    ///
    /// which stays well conditioned near and at $\pi$ (where arccos-of-trace
    /// formulas lose half the digits). At exactly $\pi$ both $\pm\phi$ are
    /// valid; the sign follows the stored quaternion. Sophus takes the same
    /// approach (`SO3::logAndTheta`). See `docs/derivations/se3.md`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// let near_pi = Vector3::new(0.0, 0.0, std::f64::consts::PI - 1e-6);
    /// assert_relative_eq!((So3::exp(&near_pi).log()).as_slice(), near_pi.as_slice(), epsilon = 1e-14);
    /// ```
    pub fn log(&self) -> Vector3<f64> {
        let q = self.q.quaternion();
        let (w, v) = if q.w < 0.0 {
            (-q.w, -q.imag())
        } else {
            (q.w, q.imag())
        };
        let n2 = v.norm_squared();
        let n = n2.sqrt();
        // n = sin(θ/2), so n < SMALL_ANGLE_RAD/2 means θ < SMALL_ANGLE_RAD.
        let scale = if n < 0.5 * SMALL_ANGLE_RAD {
            // 2 atan(n/w)/n = (2/w)(1 − n²/(3w²) + …)
            2.0 / w * (1.0 - n2 / (3.0 * w * w))
        } else {
            2.0 * n.atan2(w) / n
        };
        v * scale
    }

    /// The rotation angle `θ ∈ [0, π]` (radians).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// assert_relative_eq!(So3::exp(&Vector3::new(0.3, 0.4, 0.0)).angle(), 0.5, epsilon = 1e-15);
    /// ```
    pub fn angle(&self) -> f64 {
        let q = self.q.quaternion();
        2.0 * q.imag().norm().atan2(q.w.abs())
    }

    /// The angle `θ ∈ [0, π]` (radians) of the relative rotation
    /// $R_\text{self}^\top R_\text{other}$, the geodesic distance between
    /// the two rotations.
    ///
    /// Computed as $2 \,\mathrm{atan2}(\lVert v \rVert, |w|)$ of the relative
    /// unit quaternion $(w, v) = q_\text{self}^{-1} q_\text{other}$. Its error is
    /// that of forming the relative quaternion, a few ε absolute at every
    /// angle, tiny ones and those near π included (where
    /// $\arccos((\mathrm{tr} R - 1)/2)$ and $2 \arccos w$ lose half the digits);
    /// `|w|` folds the double cover, so `q` and `−q` give the same angle.
    /// Symmetric in its arguments up to rounding. See `docs/derivations/se3.md`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// let a = So3::exp(&Vector3::new(0.0, 0.0, 0.5));
    /// let b = So3::exp(&Vector3::new(0.0, 0.0, 0.75));
    /// assert_relative_eq!(a.angle_to(&b), 0.25, max_relative = 1e-14);
    /// // A turn of 1.5π is 0.5π the other way round.
    /// let c = So3::exp(&Vector3::new(1.5 * std::f64::consts::PI, 0.0, 0.0));
    /// assert_relative_eq!(So3::identity().angle_to(&c), 0.5 * std::f64::consts::PI, max_relative = 1e-14);
    /// ```
    pub fn angle_to(&self, other: &So3) -> f64 {
        // Same operations, in the same order, as `nbv::cost::rotation_angle_rad`.
        let relative = self.q.inverse() * other.q;
        let q = relative.quaternion();
        2.0 * q.imag().norm().atan2(q.w.abs())
    }

    /// Composition `self · other`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// let a = So3::exp(&Vector3::new(0.0, 0.0, 0.2));
    /// let b = So3::exp(&Vector3::new(0.0, 0.0, 0.3));
    /// assert_relative_eq!((a.compose(&b).log()).as_slice(), (Vector3::new(0.0, 0.0, 0.5)).as_slice(), epsilon = 1e-15);
    /// ```
    #[inline]
    pub fn compose(&self, other: &Self) -> Self {
        Self {
            q: self.q * other.q,
        }
    }

    /// The inverse rotation.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// let a = So3::exp(&Vector3::new(0.1, 0.2, 0.3));
    /// assert_relative_eq!((a.compose(&a.inverse()).log()).as_slice(), (Vector3::zeros()).as_slice(), epsilon = 1e-15);
    /// ```
    #[inline]
    pub fn inverse(&self) -> Self {
        Self {
            q: self.q.inverse(),
        }
    }

    /// Rotates a vector.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// let r = So3::exp(&Vector3::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0));
    /// assert_relative_eq!((r.act(&Vector3::y())).as_slice(), (Vector3::z()).as_slice(), epsilon = 1e-15);
    /// ```
    #[inline]
    pub fn act(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.q * v
    }

    /// The adjoint of SO(3), which is the rotation matrix itself:
    /// $R \mathrm{Exp}(\phi) R^\top = \mathrm{Exp}(R \phi)$.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// let r = So3::exp(&Vector3::new(0.4, -0.1, 0.9));
    /// let phi = Vector3::new(0.01, 0.02, -0.03);
    /// let lhs = r.compose(&So3::exp(&phi)).compose(&r.inverse());
    /// assert_relative_eq!(lhs.log().as_slice(), (r.adjoint() * phi).as_slice(), epsilon = 1e-15);
    /// ```
    #[inline]
    pub fn adjoint(&self) -> Matrix3<f64> {
        self.matrix()
    }

    /// Geodesic interpolation `self · Exp(s · Log(self⁻¹ · other))`; `s = 0`
    /// gives `self`, `s = 1` gives `other` (along the shorter arc).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// let a = So3::identity();
    /// let b = So3::exp(&Vector3::new(0.0, 0.0, 1.0));
    /// assert_relative_eq!((a.interpolate(&b, 0.25).log()).as_slice(), (Vector3::new(0.0, 0.0, 0.25)).as_slice(), epsilon = 1e-15);
    /// ```
    pub fn interpolate(&self, other: &Self, s: f64) -> Self {
        let delta = self.inverse().compose(other).log();
        self.compose(&Self::exp(&(delta * s)))
    }

    /// Left Jacobian, with $\mathrm{Exp}(\phi + \delta) \approx \mathrm{Exp}(J_l(\phi) \delta) \mathrm{Exp}(\phi)$:
    ///
    /// $$
    /// J_l(\phi) = I + \frac{1 - \cos\theta}{\theta^2} \phi^\wedge + \frac{\theta - \sin\theta}{\theta^3} (\phi^\wedge)^2 .
    /// $$
    ///
    /// It is also the $V$ matrix of SE(3)'s Exp. See `docs/derivations/se3.md`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// let phi = Vector3::new(0.3, -0.5, 0.8);
    /// let d = Vector3::new(1e-7, 0.0, 0.0);
    /// let lhs = So3::exp(&(phi + d));
    /// let rhs = So3::exp(&(So3::left_jacobian(&phi) * d)).compose(&So3::exp(&phi));
    /// assert_relative_eq!(lhs.log().as_slice(), rhs.log().as_slice(), epsilon = 1e-13);
    /// ```
    pub fn left_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
        let (a, b) = jacobian_coefficients(phi.norm_squared());
        let k = hat(phi);
        Matrix3::identity() + k * a + k * k * b
    }

    /// Right Jacobian $J_r(\phi) = J_l(-\phi) = J_l(\phi)^\top$, with
    /// $\mathrm{Exp}(\phi + \delta) \approx \mathrm{Exp}(\phi) \mathrm{Exp}(J_r(\phi) \delta)$.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Vector3};
    /// let phi = Vector3::new(0.3, -0.5, 0.8);
    /// assert_relative_eq!((So3::right_jacobian(&phi)).as_slice(), (So3::left_jacobian(&phi).transpose()).as_slice(), epsilon = 1e-15);
    /// ```
    pub fn right_jacobian(phi: &Vector3<f64>) -> Matrix3<f64> {
        Self::left_jacobian(&(-phi))
    }

    /// Inverse left Jacobian (singular only at $\theta = 2\pi$, outside Log's range):
    ///
    /// $$
    /// J_l^{-1}(\phi) = I - \frac{1}{2} \phi^\wedge + \frac{1}{\theta^2} \Big(1 - \frac{\theta}{2} \cot\frac{\theta}{2}\Big) (\phi^\wedge)^2 .
    /// $$
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Matrix3, Vector3};
    /// let phi = Vector3::new(1.0, 2.0, -0.5);
    /// let p = So3::left_jacobian_inverse(&phi) * So3::left_jacobian(&phi);
    /// assert_relative_eq!(p.as_slice(), (Matrix3::identity()).as_slice(), epsilon = 1e-14);
    /// ```
    pub fn left_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
        let c = inverse_jacobian_coefficient(phi.norm_squared());
        let k = hat(phi);
        Matrix3::identity() - k * 0.5 + k * k * c
    }

    /// Inverse right Jacobian $J_r^{-1}(\phi) = J_l^{-1}(-\phi)$.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{So3, Matrix3, Vector3};
    /// let phi = Vector3::new(1.0, 2.0, -0.5);
    /// let p = So3::right_jacobian_inverse(&phi) * So3::right_jacobian(&phi);
    /// assert_relative_eq!(p.as_slice(), (Matrix3::identity()).as_slice(), epsilon = 1e-14);
    /// ```
    pub fn right_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
        Self::left_jacobian_inverse(&(-phi))
    }
}

impl Default for So3 {
    /// The identity rotation.
    fn default() -> Self {
        Self::identity()
    }
}

impl std::ops::Mul for So3 {
    type Output = So3;
    #[inline]
    fn mul(self, rhs: So3) -> So3 {
        self.compose(&rhs)
    }
}

impl std::ops::Mul<Vector3<f64>> for So3 {
    type Output = Vector3<f64>;
    #[inline]
    fn mul(self, rhs: Vector3<f64>) -> Vector3<f64> {
        self.act(&rhs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::standard_normal;
    use rand::SeedableRng;
    use rand::rngs::StdRng;
    use std::f64::consts::PI;

    /// The original `nbv::cost::rotation_angle_rad` on the rotation parts, copied as the oracle.
    fn cost_oracle(a: &So3, b: &So3) -> f64 {
        let q_a = a.unit_quaternion();
        let q_b = b.unit_quaternion();
        let relative = q_a.inverse() * q_b;
        let q = relative.quaternion();
        2.0 * q.imag().norm().atan2(q.w.abs())
    }

    /// A seeded rotation: uniform axis, angle uniform in `[lo, hi]`.
    fn random_rotation(rng: &mut StdRng, lo: f64, hi: f64) -> So3 {
        let axis = Vector3::from_fn(|_, _| standard_normal(rng)).normalize();
        let u = 0.5 + 0.5 * standard_normal(rng).tanh(); // in (0, 1)
        So3::exp(&(axis * (lo + (hi - lo) * u)))
    }

    /// Relative error allowed against hand values: a few ulps of the result.
    const ANGLE_REL_TOL: f64 = 4.0 * f64::EPSILON;

    #[test]
    fn angle_to_hand_values() {
        let z = |t: f64| So3::exp(&Vector3::new(0.0, 0.0, t));
        let cases = [
            (So3::identity(), So3::identity(), 0.0),
            (z(0.25), z(0.0), 0.25),
            (z(-0.5), z(0.5), 1.0),
            (So3::identity(), z(0.5 * PI), 0.5 * PI),
            (So3::identity(), So3::exp(&Vector3::new(0.3, 0.4, 0.0)), 0.5),
        ];
        for (a, b, expected) in cases {
            let got = a.angle_to(&b);
            assert!(
                (got - expected).abs() <= ANGLE_REL_TOL * expected,
                "{got} vs {expected}"
            );
            assert!((b.angle_to(&a) - expected).abs() <= ANGLE_REL_TOL * expected);
        }
    }

    #[test]
    fn angle_to_folds_beyond_pi() {
        // 1.5π about any unit axis is 0.5π the short way; so is −1.5π.
        for axis in [
            Vector3::x(),
            Vector3::y(),
            Vector3::new(1.0, -2.0, 2.0) / 3.0,
        ] {
            for turn in [1.5 * PI, -1.5 * PI] {
                let r = So3::exp(&(axis * turn));
                assert!(r.unit_quaternion().w < 0.0, "stored on the far sheet");
                let got = So3::identity().angle_to(&r);
                assert!((got - 0.5 * PI).abs() <= 1e-15, "{got}");
            }
        }
        // q and −q are the same rotation.
        let r = So3::exp(&Vector3::new(0.2, -0.1, 0.4));
        let minus = So3::from_unit_quaternion(UnitQuaternion::new_unchecked(
            -r.unit_quaternion().into_inner(),
        ));
        let other = So3::exp(&Vector3::new(-0.3, 0.0, 0.1));
        assert_eq!(
            r.angle_to(&other).to_bits(),
            minus.angle_to(&other).to_bits()
        );
        // Exactly π stays π.
        let half_turn = So3::exp(&Vector3::new(0.0, PI, 0.0));
        assert!((So3::identity().angle_to(&half_turn) - PI).abs() <= 4.0 * f64::EPSILON);
    }

    #[test]
    fn angle_to_tiny_angles_keep_full_relative_precision() {
        for t in [1e-9, 1e-12, 1e-15] {
            let r = So3::exp(&Vector3::new(0.0, t, 0.0));
            let got = So3::identity().angle_to(&r);
            assert!((got - t).abs() <= ANGLE_REL_TOL * t, "{t}: {got}");
            // Relative to a common non-trivial base too.
            let base = So3::exp(&Vector3::new(0.7, -0.2, 0.4));
            let got = base.angle_to(&base.compose(&r));
            assert!((got - t).abs() <= 1e-15, "{t}: {got}"); // composition rounding ~ ε
        }
    }

    #[test]
    fn angle_to_matches_the_trace_formula_away_from_zero_and_pi() {
        let mut rng = StdRng::seed_from_u64(13);
        for i in 0..2000 {
            let a = random_rotation(&mut rng, 0.0, PI);
            let b = a.compose(&random_rotation(&mut rng, 0.1, PI - 0.1));
            let r = a.matrix().transpose() * b.matrix();
            let trace_angle = ((r.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
            // acos amplifies the trace's ~1e-15 error by 1/sin θ ≤ 1/sin 0.1 ≈ 10.
            let got = a.angle_to(&b);
            assert!(
                (got - trace_angle).abs() <= 1e-13,
                "{i}: {got} vs {trace_angle}"
            );
        }
    }

    #[test]
    fn angle_to_is_bit_identical_to_the_cost_original() {
        let mut rng = StdRng::seed_from_u64(19);
        for _ in 0..2000 {
            let a = random_rotation(&mut rng, 0.0, 2.0 * PI);
            let b = random_rotation(&mut rng, 0.0, 2.0 * PI);
            assert_eq!(a.angle_to(&b).to_bits(), cost_oracle(&a, &b).to_bits());
        }
    }
}
