use nalgebra::{
    Isometry3, Matrix3, Matrix4, Matrix6, Point3, Quaternion, Translation3, UnitQuaternion,
    Vector3, Vector6,
};

use crate::PoseError;
use crate::so3::{So3, hat, jacobian_coefficients};

/// Below this rotation angle (radians) the coefficients of the `Q` block of the SE(3)
/// Jacobians use their Taylor series ([`Q_SERIES_TERMS`] terms in θ²). Chosen from the
/// measurement in `scripts/reference/q_coefficients_mpmath.py --scan`: the closed forms lose
/// precision as θ decreases (cancellation of terms of size θ in a result of size θ⁵/60 for
/// `c`), with a worst relative error of 2.5e-10 for θ in [0.1, 0.2], 2e-14 in [1, 1.5],
/// 3e-15 in [1.5, 2] and 1e-15 above 2; the series is accurate to 2e-16 below 2.
const Q_SERIES_ANGLE_RAD: f64 = 2.0;

/// Terms of the Taylor series of each `Q` coefficient: the first omitted term is below
/// 1e-17 relative at θ = [`Q_SERIES_ANGLE_RAD`].
const Q_SERIES_TERMS: usize = 11;

/// Coefficients of the series in θ² of `a = (θ − sin θ)/θ³`: term `i` is `(−1)ⁱ / (2i + 3)!`.
const Q_SERIES_A: [f64; Q_SERIES_TERMS] = inverse_factorial_series(3, false);
/// Of `b = (θ² + 2 cos θ − 2)/(2θ⁴)`: term `i` is `(−1)ⁱ / (2i + 4)!`.
const Q_SERIES_B: [f64; Q_SERIES_TERMS] = inverse_factorial_series(4, false);
/// Of `c = (2θ − 3 sin θ + θ cos θ)/(2θ⁵)`: term `i` is `(−1)ⁱ (i + 1) / (2i + 5)!`.
const Q_SERIES_C: [f64; Q_SERIES_TERMS] = inverse_factorial_series(5, true);

/// `[(−1)ⁱ wᵢ / (2i + offset)!]` for `i < Q_SERIES_TERMS`, with `wᵢ = i + 1` if `weighted`,
/// else 1. The factorials up to 18! are exact in binary64; the later ones only scale terms
/// below 1e-16 of the sum.
const fn inverse_factorial_series(offset: usize, weighted: bool) -> [f64; Q_SERIES_TERMS] {
    let mut out = [0.0; Q_SERIES_TERMS];
    let mut factorial = 1.0;
    let mut n = 2;
    while n <= offset {
        factorial *= n as f64;
        n += 1;
    }
    let mut i = 0;
    while i < Q_SERIES_TERMS {
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        let weight = if weighted { (i + 1) as f64 } else { 1.0 };
        out[i] = sign * weight / factorial;
        // (2i + offset)! -> (2i + 2 + offset)!
        let next = (2 * i + offset) as f64;
        factorial *= (next + 1.0) * (next + 2.0);
        i += 1;
    }
    out
}

/// `Σ cᵢ xⁱ` by Horner's rule.
#[inline]
fn horner(coefficients: &[f64; Q_SERIES_TERMS], x: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |acc, &c| acc * x + c)
}

/// How far the bottom row of a homogeneous matrix may be from `[0 0 0 1]`.
const HOMOGENEOUS_ROW_TOLERANCE: f64 = 1e-12;

/// How far the norm of an [`Isometry3`]'s quaternion may be from one before
/// [`Se3::try_from`] rejects it. nalgebra's `UnitQuaternion` is unit by
/// construction except through `new_unchecked` or long chains of products,
/// whose drift is about ε per product; this admits a million products and
/// rejects a quaternion that was never normalised. Admitted drift is kept
/// as it is (the conversion is lossless), as [`So3::from_unit_quaternion`] does.
pub const ISOMETRY_QUATERNION_NORM_TOLERANCE: f64 = 1e-9;

/// A rigid transform `T_a_b`: maps b-frame coordinates to a-frame
/// coordinates, `p_a = R p_b + t`.
///
/// Tangent vectors are `ξ = [ρ; φ]` (translation part first) with the right
/// perturbation `T = T̄ · Exp(ξ)`; see the crate docs.
///
/// `PartialEq` compares the stored representation: `q` and `−q` are the same
/// rotation but compare unequal. Compare poses through
/// `a.inverse().compose(&b).log()` when that matters.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{Se3, Vector6};
/// let xi = Vector6::new(0.1, -0.2, 0.3, 0.4, 0.5, -0.6);
/// assert_relative_eq!((Se3::exp(&xi).log()).as_slice(), xi.as_slice(), epsilon = 1e-14);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(
    try_from = "crate::serde_types::PoseJson",
    into = "crate::serde_types::PoseJson"
)]
pub struct Se3 {
    rotation: So3,
    translation: Vector3<f64>,
}

/// Splits `ξ = [ρ; φ]`.
#[inline]
fn split(xi: &Vector6<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(xi[0], xi[1], xi[2]),
        Vector3::new(xi[3], xi[4], xi[5]),
    )
}

/// Joins `[a; b]`.
#[inline]
fn join(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a[0], a[1], a[2], b[0], b[1], b[2])
}

/// The 6x6 block matrix `[[a, b], [c, d]]`.
#[inline]
pub(crate) fn blocks(
    a: &Matrix3<f64>,
    b: &Matrix3<f64>,
    c: &Matrix3<f64>,
    d: &Matrix3<f64>,
) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(b);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(c);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(d);
    m
}

/// Barfoot's `Q(ρ, φ)`, the upper-right block of the SE(3) left Jacobian
/// (Barfoot & Furgale 2014, eq. 102; the same terms as manif's
/// `SE3_utils.h::fillQ`):
///
/// `Q = ½ P + a (Φ P + P Φ + Φ P Φ) + b (Φ² P + P Φ² − 3 Φ P Φ) + c (Φ P Φ² + Φ² P Φ)`
///
/// with `P = [ρ]×`, `Φ = [φ]×`, `a = (θ − sin θ)/θ³`,
/// `b = (θ² + 2 cos θ − 2)/(2θ⁴)`, `c = (2θ − 3 sin θ + θ cos θ)/(2θ⁵)`.
fn q_matrix(rho: &Vector3<f64>, phi: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b, c) = q_coefficients(phi.norm_squared());
    let p = hat(rho);
    let f = hat(phi);
    let fp = f * p;
    let pf = p * f;
    let fpf = fp * f;
    let ff = f * f;
    p * 0.5 + (fp + pf + fpf) * a + (ff * p + pf * f - fpf * 3.0) * b + (fpf * f + ff * pf) * c
}

/// The coefficients `(a, b, c)` of [`q_matrix`] as functions of `θ²`: Taylor series below
/// [`Q_SERIES_ANGLE_RAD`], closed forms above (there `θ² + 2 cos θ − 2` is written
/// `θ² − 4 sin²(θ/2)`, free of the cancellation in `2 cos θ − 2`). Relative error below 5e-16
/// at every angle measured (`q_coefficients_match_mpmath_reference`).
fn q_coefficients(theta2: f64) -> (f64, f64, f64) {
    if theta2 < Q_SERIES_ANGLE_RAD * Q_SERIES_ANGLE_RAD {
        (
            horner(&Q_SERIES_A, theta2),
            horner(&Q_SERIES_B, theta2),
            horner(&Q_SERIES_C, theta2),
        )
    } else {
        let theta = theta2.sqrt();
        let (s, co) = theta.sin_cos();
        let half_sin = (0.5 * theta).sin();
        (
            (theta - s) / (theta2 * theta),
            (theta2 - 4.0 * half_sin * half_sin) / (2.0 * theta2 * theta2),
            (2.0 * theta - 3.0 * s + theta * co) / (2.0 * theta2 * theta2 * theta),
        )
    }
}

impl Se3 {
    /// The identity transform.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector6};
    /// assert_relative_eq!((Se3::identity().log()).as_slice(), (Vector6::zeros()).as_slice());
    /// ```
    #[inline]
    pub fn identity() -> Self {
        Self {
            rotation: So3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// Builds a transform from its rotation and translation (metres).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, So3, Vector3};
    /// let t = Se3::from_parts(So3::identity(), Vector3::new(1.0, 2.0, 3.0));
    /// assert_relative_eq!(t.translation().as_slice(), (Vector3::new(1.0, 2.0, 3.0)).as_slice());
    /// ```
    #[inline]
    pub fn from_parts(rotation: So3, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// A pure translation.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Point3, Se3, Vector3};
    /// let t = Se3::from_translation(Vector3::new(0.0, 0.0, 2.0));
    /// assert_relative_eq!((t.transform_point(&Point3::origin())).coords.as_slice(), (Point3::new(0.0, 0.0, 2.0)).coords.as_slice());
    /// ```
    #[inline]
    pub fn from_translation(translation: Vector3<f64>) -> Self {
        Self::from_parts(So3::identity(), translation)
    }

    /// A pure rotation.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, So3, Vector3};
    /// let t = Se3::from_rotation(So3::exp(&Vector3::new(0.0, 0.0, 0.5)));
    /// assert_relative_eq!(t.log()[5], 0.5, epsilon = 1e-15);
    /// ```
    #[inline]
    pub fn from_rotation(rotation: So3) -> Self {
        Self::from_parts(rotation, Vector3::zeros())
    }

    /// Builds a transform from a quaternion that must be unit within
    /// [`crate::STRICT_UNIT_TOLERANCE`] and a finite translation.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Quaternion, Se3, Vector3};
    /// let t = Se3::try_from_quaternion_translation(
    ///     &Quaternion::new(1.0, 0.0, 0.0, 0.0),
    ///     &Vector3::new(1.0, 0.0, 0.0),
    /// ).unwrap();
    /// assert_relative_eq!(t.translation().x, 1.0);
    /// assert!(Se3::try_from_quaternion_translation(
    ///     &Quaternion::new(2.0, 0.0, 0.0, 0.0), &Vector3::zeros()).is_err());
    /// ```
    pub fn try_from_quaternion_translation(
        quaternion: &Quaternion<f64>,
        translation: &Vector3<f64>,
    ) -> Result<Self, PoseError> {
        check_finite_translation(translation)?;
        Ok(Self::from_parts(
            So3::try_from_quaternion(quaternion)?,
            *translation,
        ))
    }

    /// The object pose `T_camera_object` from OpenCV's `(rvec, tvec)`, the
    /// output of `solvePnP` and the input of `projectPoints`.
    ///
    /// `rvec` is a Rodrigues rotation vector (axis times angle, radians) and
    /// `tvec` a translation (the units of the object points, metres here),
    /// together the map $p_c = R(\mathrm{rvec})\, p_o + \mathrm{tvec}$ from
    /// object to camera coordinates. OpenCV's camera frame is this project's
    /// optical frame (x right, y down, z forward), and Rodrigues' formula
    /// $R = \cos\theta\, I + (1 - \cos\theta)\, k k^\top + \sin\theta\, k^\wedge$ ($k = \mathrm{rvec}/\theta$) is
    /// [`So3::exp`], so no axis change is needed. The caller composes the
    /// camera pose: `t_world_object = t_world_camera * t_camera_object`.
    ///
    /// Errors: [`PoseError::NonFinite`] naming `rvec` or `tvec` when an entry
    /// is NaN or infinite, or when `rvec` is so large (above about 1e154)
    /// that its squared norm overflows.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Point3, Se3};
    /// // The object 1 m ahead, turned 90° about the optical axis.
    /// let t_camera_object = Se3::from_opencv_rvec_tvec(
    ///     [0.0, 0.0, std::f64::consts::FRAC_PI_2],
    ///     [0.0, 0.0, 1.0],
    /// )?;
    /// // The object's x axis points along the camera's y axis (down the image).
    /// let p_camera = t_camera_object.transform_point(&Point3::new(1.0, 0.0, 0.0));
    /// assert_relative_eq!(p_camera.coords.as_slice(), [0.0, 1.0, 1.0].as_slice(), epsilon = 1e-15);
    /// assert!(Se3::from_opencv_rvec_tvec([f64::NAN, 0.0, 0.0], [0.0; 3]).is_err());
    /// # Ok::<(), pose_belief::PoseError>(())
    /// ```
    pub fn from_opencv_rvec_tvec(rvec: [f64; 3], tvec: [f64; 3]) -> Result<Se3, PoseError> {
        if !rvec.iter().all(|v| v.is_finite()) {
            return Err(PoseError::NonFinite {
                what: "OpenCV rvec",
            });
        }
        if !tvec.iter().all(|v| v.is_finite()) {
            return Err(PoseError::NonFinite {
                what: "OpenCV tvec",
            });
        }
        let phi = Vector3::from(rvec);
        if !phi.norm_squared().is_finite() {
            return Err(PoseError::NonFinite {
                what: "squared norm of OpenCV rvec",
            });
        }
        Ok(Self::from_parts(So3::exp(&phi), Vector3::from(tvec)))
    }

    /// The rotation as a unit quaternion and the translation.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector6};
    /// let t = Se3::exp(&Vector6::new(1.0, 2.0, 3.0, 0.1, 0.2, 0.3));
    /// let (q, p) = t.to_quaternion_translation();
    /// let back = Se3::try_from_quaternion_translation(q.quaternion(), &p).unwrap();
    /// assert_relative_eq!(back.to_homogeneous().as_slice(), t.to_homogeneous().as_slice(), epsilon = 1e-15);
    /// ```
    #[inline]
    pub fn to_quaternion_translation(&self) -> (UnitQuaternion<f64>, Vector3<f64>) {
        (self.rotation.unit_quaternion(), self.translation)
    }

    /// Builds a transform from a 4x4 homogeneous matrix `[[R, t], [0, 1]]`
    /// whose rotation block is orthonormal within
    /// [`crate::STRICT_UNIT_TOLERANCE`] with det +1 and whose bottom row is
    /// `[0 0 0 1]`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix4, Se3};
    /// let mut m = Matrix4::identity();
    /// m[(0, 3)] = 2.0;
    /// let t = Se3::try_from_homogeneous(&m).unwrap();
    /// assert_relative_eq!(t.translation().x, 2.0);
    /// m[(3, 0)] = 0.1;
    /// assert!(Se3::try_from_homogeneous(&m).is_err());
    /// ```
    pub fn try_from_homogeneous(m: &Matrix4<f64>) -> Result<Self, PoseError> {
        // Every test branch-free first, the details only on failure: a pipeline converts
        // thousands of these per call (`nbv.rank`'s candidates).
        if !m.iter().fold(true, |ok, v| ok & v.is_finite()) {
            return Err(PoseError::NonFinite {
                what: "homogeneous matrix",
            });
        }
        const EXPECTED: [f64; 4] = [0.0, 0.0, 0.0, 1.0];
        let off = |col: usize| (m[(3, col)] - EXPECTED[col]).abs() > HOMOGENEOUS_ROW_TOLERANCE;
        if off(0) | off(1) | off(2) | off(3)
            && let Some(col) = (0..4).find(|&col| off(col))
        {
            return Err(PoseError::NotHomogeneous {
                reason: format!(
                    "entry (3, {col}) is {}, expected {}",
                    m[(3, col)],
                    EXPECTED[col]
                ),
            });
        }
        let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
        let t: Vector3<f64> = m.fixed_view::<3, 1>(0, 3).into_owned();
        let rotation = So3::from_finite_matrix_within(&r, crate::STRICT_UNIT_TOLERANCE)?;
        Ok(Self::from_parts(rotation, t))
    }

    /// The 4x4 homogeneous matrix `[[R, t], [0, 1]]`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Point3, Se3, Vector4, Vector6};
    /// let t = Se3::exp(&Vector6::new(1.0, 2.0, 3.0, 0.1, 0.2, 0.3));
    /// let p = Point3::new(0.5, -1.0, 2.0);
    /// let h = t.to_homogeneous() * Vector4::new(p.x, p.y, p.z, 1.0);
    /// assert_relative_eq!(h.xyz().as_slice(), t.transform_point(&p).coords.as_slice(), epsilon = 1e-14);
    /// ```
    #[inline]
    pub fn to_homogeneous(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&self.rotation.matrix());
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }

    /// The rotation part.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector6};
    /// let t = Se3::exp(&Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.7));
    /// assert_relative_eq!(t.rotation().angle(), 0.7, epsilon = 1e-15);
    /// ```
    #[inline]
    pub fn rotation(&self) -> &So3 {
        &self.rotation
    }

    /// The translation part (metres).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector3};
    /// let t = Se3::from_translation(Vector3::new(1.0, 2.0, 3.0));
    /// assert_relative_eq!(t.translation().z, 3.0);
    /// ```
    #[inline]
    pub fn translation(&self) -> &Vector3<f64> {
        &self.translation
    }

    /// The 3x3 rotation matrix.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix3, Se3};
    /// assert_relative_eq!((Se3::identity().rotation_matrix()).as_slice(), (Matrix3::identity()).as_slice());
    /// ```
    #[inline]
    pub fn rotation_matrix(&self) -> Matrix3<f64> {
        self.rotation.matrix()
    }

    /// Exp of $\xi = [\rho; \phi]$: rotation $\mathrm{Exp}(\phi)$ and translation
    /// $V(\phi) \rho$, with $V = J_l$ of SO(3) ([`So3::left_jacobian`]). See the
    /// crate docs and `docs/derivations/se3.md`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector3, Vector6};
    /// // A pure translation twist gives a pure translation.
    /// let t = Se3::exp(&Vector6::new(1.0, 2.0, 3.0, 0.0, 0.0, 0.0));
    /// assert_relative_eq!(t.translation().as_slice(), (Vector3::new(1.0, 2.0, 3.0)).as_slice());
    /// ```
    pub fn exp(xi: &Vector6<f64>) -> Self {
        let (rho, phi) = split(xi);
        Self {
            rotation: So3::exp(&phi),
            translation: so3_v(&phi) * rho,
        }
    }

    /// Log: $\phi = \mathrm{Log}(R)$, $\rho = V(\phi)^{-1} t$, the inverse of [`Se3::exp`] for
    /// rotation angles in `[0, π]`. Accurate for tiny angles, near π and at π
    /// (where the rotation vector's sign is that of the stored quaternion).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector6};
    /// let xi = Vector6::new(0.5, 0.0, -1.0, 0.0, std::f64::consts::PI - 1e-6, 0.0);
    /// assert_relative_eq!((Se3::exp(&xi).log()).as_slice(), xi.as_slice(), epsilon = 1e-9);
    /// ```
    pub fn log(&self) -> Vector6<f64> {
        let phi = self.rotation.log();
        let rho = So3::left_jacobian_inverse(&phi) * self.translation;
        join(&rho, &phi)
    }

    /// Composition `self · other` (`T_a_c = T_a_b · T_b_c`).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Point3, Se3, Vector6};
    /// let a = Se3::exp(&Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.5));
    /// let b = Se3::exp(&Vector6::new(0.0, 2.0, 0.0, 0.3, 0.0, 0.0));
    /// let p = Point3::new(0.1, 0.2, 0.3);
    /// assert_relative_eq!(
    ///     a.compose(&b).transform_point(&p).coords.as_slice(),
    ///     a.transform_point(&b.transform_point(&p)).coords.as_slice(),
    ///     epsilon = 1e-14
    /// );
    /// ```
    #[inline]
    pub fn compose(&self, other: &Self) -> Self {
        Self {
            rotation: self.rotation.compose(&other.rotation),
            translation: self.rotation.act(&other.translation) + self.translation,
        }
    }

    /// The inverse transform (`T_b_a` from `T_a_b`).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector6};
    /// let a = Se3::exp(&Vector6::new(1.0, 2.0, 3.0, 0.4, 0.5, 0.6));
    /// assert_relative_eq!((a.compose(&a.inverse()).log()).as_slice(), (Vector6::zeros()).as_slice(), epsilon = 1e-14);
    /// ```
    #[inline]
    pub fn inverse(&self) -> Self {
        let r_inv = self.rotation.inverse();
        Self {
            rotation: r_inv,
            translation: -r_inv.act(&self.translation),
        }
    }

    /// Maps a point: `p_a = R p_b + t`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Point3, Se3, So3, Vector3};
    /// let t_world_object = Se3::from_parts(
    ///     So3::exp(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)),
    ///     Vector3::new(1.0, 0.0, 0.0),
    /// );
    /// let p_world = t_world_object.transform_point(&Point3::new(1.0, 0.0, 0.0));
    /// assert_relative_eq!(p_world.coords.as_slice(), (Point3::new(1.0, 1.0, 0.0)).coords.as_slice(), epsilon = 1e-15);
    /// ```
    #[inline]
    pub fn transform_point(&self, p_b: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.rotation.act(&p_b.coords) + self.translation)
    }

    /// The 4x4 Lie-algebra matrix `hat(ξ) = [[ [φ]×, ρ ], [0, 0]]`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector6};
    /// let xi = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
    /// let h = Se3::hat(&xi);
    /// assert_relative_eq!(h[(0, 3)], 1.0);
    /// assert_relative_eq!(h[(2, 1)], 4.0); // φ_x sits at (2, 1)
    /// ```
    pub fn hat(xi: &Vector6<f64>) -> Matrix4<f64> {
        let (rho, phi) = split(xi);
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&hat(&phi));
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&rho);
        m
    }

    /// The inverse of [`Se3::hat`]: `[ρ; φ]` from the translation column and
    /// the strictly lower rotation entries (the rest is ignored).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector6};
    /// let xi = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
    /// assert_relative_eq!((Se3::vee(&Se3::hat(&xi))).as_slice(), xi.as_slice());
    /// ```
    pub fn vee(m: &Matrix4<f64>) -> Vector6<f64> {
        Vector6::new(
            m[(0, 3)],
            m[(1, 3)],
            m[(2, 3)],
            m[(2, 1)],
            m[(0, 2)],
            m[(1, 0)],
        )
    }

    /// The 6x6 adjoint for $\xi = [\rho; \phi]$:
    ///
    /// $$
    /// \mathrm{Ad}(T) = \begin{bmatrix} R & t^\wedge R \cr 0 & R \end{bmatrix},
    /// \qquad T \mathrm{Exp}(\xi) T^{-1} = \mathrm{Exp}(\mathrm{Ad}(T) \xi)
    /// $$
    ///
    /// (equivalently $T \hat\xi T^{-1} = (\mathrm{Ad}(T) \xi)^\wedge$). Derived in
    /// `docs/derivations/se3.md`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector6};
    /// let t = Se3::exp(&Vector6::new(1.0, -2.0, 0.5, 0.3, 0.2, -0.4));
    /// let xi = Vector6::new(0.01, 0.02, 0.03, -0.02, 0.01, 0.005);
    /// let lhs = t.compose(&Se3::exp(&xi)).compose(&t.inverse());
    /// assert_relative_eq!(lhs.log().as_slice(), (t.adjoint() * xi).as_slice(), epsilon = 1e-14);
    /// ```
    pub fn adjoint(&self) -> Matrix6<f64> {
        let r = self.rotation.matrix();
        blocks(&r, &(hat(&self.translation) * r), &Matrix3::zeros(), &r)
    }

    /// The small adjoint, the matrix of the Lie bracket
    /// ($\mathrm{ad}(a) b = \mathrm{vee}(\hat a \hat b - \hat b \hat a)$):
    ///
    /// $$
    /// \mathrm{ad}(\xi) = \begin{bmatrix} \phi^\wedge & \rho^\wedge \cr 0 & \phi^\wedge \end{bmatrix}.
    /// $$
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector6};
    /// let a = Vector6::new(1.0, 2.0, 3.0, 0.4, 0.5, 0.6);
    /// let b = Vector6::new(-1.0, 0.5, 2.0, 0.1, -0.3, 0.2);
    /// let bracket = Se3::hat(&a) * Se3::hat(&b) - Se3::hat(&b) * Se3::hat(&a);
    /// assert_relative_eq!((Se3::small_adjoint(&a) * b).as_slice(), (Se3::vee(&bracket)).as_slice(), epsilon = 1e-14);
    /// ```
    pub fn small_adjoint(xi: &Vector6<f64>) -> Matrix6<f64> {
        let (rho, phi) = split(xi);
        let f = hat(&phi);
        blocks(&f, &hat(&rho), &Matrix3::zeros(), &f)
    }

    /// Left Jacobian of SE(3), with
    /// $\mathrm{Exp}(\xi + \delta) \approx \mathrm{Exp}(J_l(\xi) \delta) \mathrm{Exp}(\xi)$:
    ///
    /// $$
    /// J_l(\xi) = \begin{bmatrix} J_l(\phi) & Q(\rho, \phi) \cr 0 & J_l(\phi) \end{bmatrix}
    /// $$
    ///
    /// where $Q$ is Barfoot and Furgale's (2014, eq. 102; the same terms as
    /// manif's `fillQ`), written out in `docs/derivations/se3.md`.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector6};
    /// let xi = Vector6::new(0.5, -0.3, 1.0, 0.4, -0.2, 0.6);
    /// let d = Vector6::new(1e-7, 2e-7, -1e-7, 1e-7, 0.0, -2e-7);
    /// let lhs = Se3::exp(&(xi + d));
    /// let rhs = Se3::exp(&(Se3::left_jacobian(&xi) * d)).compose(&Se3::exp(&xi));
    /// assert_relative_eq!(lhs.log().as_slice(), rhs.log().as_slice(), epsilon = 1e-12);
    /// ```
    pub fn left_jacobian(xi: &Vector6<f64>) -> Matrix6<f64> {
        let (rho, phi) = split(xi);
        let j = So3::left_jacobian(&phi);
        blocks(&j, &q_matrix(&rho, &phi), &Matrix3::zeros(), &j)
    }

    /// Right Jacobian of SE(3), $J_r(\xi) = J_l(-\xi)$, with
    /// $\mathrm{Exp}(\xi + \delta) \approx \mathrm{Exp}(\xi) \mathrm{Exp}(J_r(\xi) \delta)$.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector6};
    /// let xi = Vector6::new(0.5, -0.3, 1.0, 0.4, -0.2, 0.6);
    /// let d = Vector6::new(1e-7, 2e-7, -1e-7, 1e-7, 0.0, -2e-7);
    /// let lhs = Se3::exp(&(xi + d));
    /// let rhs = Se3::exp(&xi).compose(&Se3::exp(&(Se3::right_jacobian(&xi) * d)));
    /// assert_relative_eq!(lhs.log().as_slice(), rhs.log().as_slice(), epsilon = 1e-12);
    /// ```
    pub fn right_jacobian(xi: &Vector6<f64>) -> Matrix6<f64> {
        Self::left_jacobian(&(-xi))
    }

    /// Inverse left Jacobian:
    ///
    /// $$
    /// J_l^{-1}(\xi) = \begin{bmatrix} J_l^{-1}(\phi) & -J_l^{-1}(\phi) Q J_l^{-1}(\phi) \cr 0 & J_l^{-1}(\phi) \end{bmatrix}.
    /// $$
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, Se3, Vector6};
    /// let xi = Vector6::new(0.5, -0.3, 1.0, 0.4, -0.2, 2.6);
    /// let p = Se3::left_jacobian_inverse(&xi) * Se3::left_jacobian(&xi);
    /// assert_relative_eq!(p.as_slice(), (Matrix6::identity()).as_slice(), epsilon = 1e-12);
    /// ```
    pub fn left_jacobian_inverse(xi: &Vector6<f64>) -> Matrix6<f64> {
        let (rho, phi) = split(xi);
        let j_inv = So3::left_jacobian_inverse(&phi);
        let q = q_matrix(&rho, &phi);
        blocks(&j_inv, &(-j_inv * q * j_inv), &Matrix3::zeros(), &j_inv)
    }

    /// Inverse right Jacobian $J_r^{-1}(\xi) = J_l^{-1}(-\xi)$; it maps a right
    /// perturbation of $\mathrm{Exp}(\xi)$ to the change of $\xi$:
    /// $\mathrm{Log}(\mathrm{Exp}(\xi) \mathrm{Exp}(\delta)) \approx \xi + J_r^{-1}(\xi) \delta$.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Matrix6, Se3, Vector6};
    /// let xi = Vector6::new(0.5, -0.3, 1.0, 0.4, -0.2, 2.6);
    /// let p = Se3::right_jacobian_inverse(&xi) * Se3::right_jacobian(&xi);
    /// assert_relative_eq!(p.as_slice(), (Matrix6::identity()).as_slice(), epsilon = 1e-12);
    /// ```
    pub fn right_jacobian_inverse(xi: &Vector6<f64>) -> Matrix6<f64> {
        Self::left_jacobian_inverse(&(-xi))
    }

    /// Geodesic interpolation `self · Exp(s · Log(self⁻¹ · other))`; `s = 0`
    /// gives `self` and `s = 1` gives `other` (a screw motion, not separate
    /// rotation and translation interpolation).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use pose_belief::{Se3, Vector6};
    /// let a = Se3::identity();
    /// let b = Se3::exp(&Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0));
    /// let mid = a.interpolate(&b, 0.5);
    /// assert_relative_eq!(mid.log().as_slice(), (Vector6::new(0.5, 0.0, 0.0, 0.0, 0.0, 0.5)).as_slice(), epsilon = 1e-15);
    /// ```
    pub fn interpolate(&self, other: &Self, s: f64) -> Self {
        let delta = self.inverse().compose(other).log();
        self.compose(&Self::exp(&(delta * s)))
    }
}

fn check_finite_translation(t: &Vector3<f64>) -> Result<(), PoseError> {
    if t.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(PoseError::NonFinite {
            what: "translation",
        })
    }
}

/// The left Jacobian of SO(3), the `V` matrix of SE(3)'s Exp:
/// `V(φ) = I + (1 − cos θ)/θ² [φ]× + (θ − sin θ)/θ³ [φ]×²`.
#[inline]
pub(crate) fn so3_v(phi: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b) = jacobian_coefficients(phi.norm_squared());
    let k = hat(phi);
    Matrix3::identity() + k * a + k * k * b
}

impl Default for Se3 {
    /// The identity transform.
    fn default() -> Self {
        Self::identity()
    }
}

/// The same transform as nalgebra's [`Isometry3`], with the same frame
/// convention: an `Isometry3` named `t_a_b` maps b-frame points to a-frame
/// points, `p_a = t_a_b * p_b`, exactly as an [`Se3`] named `t_a_b` does.
/// Lossless: the unit quaternion and translation are copied bit for bit.
///
/// ```
/// use approx::assert_relative_eq;
/// use pose_belief::{Isometry3, Point3, Se3, Vector6};
/// let t_world_camera = Se3::exp(&Vector6::new(1.0, -0.5, 2.0, 0.1, 0.7, -0.3));
/// let iso_world_camera: Isometry3<f64> = t_world_camera.into();
/// let p_camera = Point3::new(0.2, 0.1, 1.5);
/// assert_relative_eq!(
///     (iso_world_camera * p_camera).coords.as_slice(),
///     t_world_camera.transform_point(&p_camera).coords.as_slice(),
///     epsilon = 1e-15
/// );
/// ```
impl From<Se3> for Isometry3<f64> {
    #[inline]
    fn from(t: Se3) -> Self {
        Isometry3::from_parts(
            Translation3::from(t.translation),
            t.rotation.unit_quaternion(),
        )
    }
}

/// Converts nalgebra's [`Isometry3`] (same frame convention: `t_a_b` maps
/// b-frame points to a-frame points) into an [`Se3`], copying the quaternion
/// and translation bit for bit.
///
/// Errors: [`PoseError::NonFinite`] for a NaN or infinite quaternion or
/// translation entry, and [`PoseError::NonUnitQuaternion`] when the
/// quaternion's norm differs from one by more than
/// [`ISOMETRY_QUATERNION_NORM_TOLERANCE`] (possible only through
/// `UnitQuaternion::new_unchecked`). Drift within it is kept, not normalised.
///
/// ```
/// use pose_belief::{Isometry3, PoseError, Quaternion, Se3, UnitQuaternion, Vector3, Vector6};
/// let t_world_object = Se3::exp(&Vector6::new(0.3, 0.0, 1.0, -0.2, 0.4, 0.9));
/// let iso: Isometry3<f64> = t_world_object.into();
/// assert_eq!(Se3::try_from(iso)?, t_world_object); // bit for bit
///
/// let not_unit = UnitQuaternion::new_unchecked(Quaternion::new(1.0, 0.1, 0.0, 0.0));
/// let bad = Isometry3::from_parts(Vector3::<f64>::zeros().into(), not_unit);
/// assert!(matches!(Se3::try_from(bad), Err(PoseError::NonUnitQuaternion { .. })));
/// # Ok::<(), PoseError>(())
/// ```
impl TryFrom<Isometry3<f64>> for Se3 {
    type Error = PoseError;

    fn try_from(iso: Isometry3<f64>) -> Result<Self, PoseError> {
        let q = iso.rotation.quaternion();
        if !q.coords.iter().all(|c| c.is_finite()) {
            return Err(PoseError::NonFinite {
                what: "Isometry3 rotation quaternion",
            });
        }
        if !iso.translation.vector.iter().all(|c| c.is_finite()) {
            return Err(PoseError::NonFinite {
                what: "Isometry3 translation",
            });
        }
        let norm = q.norm();
        if (norm - 1.0).abs() > ISOMETRY_QUATERNION_NORM_TOLERANCE {
            return Err(PoseError::NonUnitQuaternion {
                norm,
                tolerance: ISOMETRY_QUATERNION_NORM_TOLERANCE,
            });
        }
        Ok(Self::from_parts(
            So3::from_unit_quaternion(iso.rotation),
            iso.translation.vector,
        ))
    }
}

impl std::ops::Mul for Se3 {
    type Output = Se3;
    #[inline]
    fn mul(self, rhs: Se3) -> Se3 {
        self.compose(&rhs)
    }
}

impl std::ops::Mul<Point3<f64>> for Se3 {
    type Output = Point3<f64>;
    #[inline]
    fn mul(self, rhs: Point3<f64>) -> Point3<f64> {
        self.transform_point(&rhs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::standard_normal;

    use rand::SeedableRng;
    use rand::rngs::StdRng;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// `(θ², a, b, c)` at θ = 1e-3, 1e-2, 0.1, 0.3, 1, 1.9, 2.1, 3, π, 5: the coefficients of `Q`
    /// evaluated with mpmath at 60 digits from the binary64 θ² and rounded to the nearest
    /// binary64, by `scripts/reference/q_coefficients_mpmath.py` (mpmath 1.3.0).
    #[rustfmt::skip]
    const Q_COEFFICIENTS_MPMATH: [(f64, f64, f64, f64); 10] = [
        (1e-06, 0.16666665833333352, 0.0416666652777778, 0.008333332936507945),
        (0.0001, 0.16666583333531745, 0.04166652777802579, 0.008333293650876322),
        (0.010000000000000002, 0.1665833531718477, 0.041652780257660955, 0.008329365905984456),
        (0.09, 0.16591827180223795, 0.04154186735876786, 0.008297685938905468),
        (1.0, 0.1585290151921035, 0.040302305868139716, 0.0079446757222251),
        (3.61, 0.13904357957611685, 0.036963377593518816, 0.007003951778525415),
        (4.41, 0.13354828132503252, 0.03600114640505461, 0.0067358162836041275),
        (9.0, 0.10588444414593084, 0.030987746955550056, 0.005363503057652391),
        (9.869604401089358, 0.10132118364233778, 0.030128627311800216, 0.005132991127342168),
        (25.0, 0.04767139419730511, 0.018853859496741163, 0.0022872134002088875),
    ];

    /// Each coefficient of `Q` against the mpmath reference: to 2ε below `Q_SERIES_ANGLE_RAD`
    /// (the series), to 5ε above (the closed forms, measured up to 4.5ε by the script's scan). With the old threshold of 0.1 rad the closed forms lost up to
    /// 9e-11 relative (`c` at θ = 0.1; `a` 2e-14, `b` 2e-13).
    #[test]
    fn q_coefficients_match_mpmath_reference() {
        let mut worst = [0.0_f64; 3];
        for (theta2, a, b, c) in Q_COEFFICIENTS_MPMATH {
            let got = q_coefficients(theta2);
            for (k, (g, r)) in [(got.0, a), (got.1, b), (got.2, c)].into_iter().enumerate() {
                let rel = (g - r).abs() / r;
                worst[k] = worst[k].max(rel);
                let allowed = if theta2 < Q_SERIES_ANGLE_RAD * Q_SERIES_ANGLE_RAD {
                    2.0
                } else {
                    5.0
                } * f64::EPSILON;
                assert!(
                    rel <= allowed,
                    "coefficient {k} at θ² = {theta2}: {g:e} vs {r:e}, relative error {rel:e}"
                );
            }
        }
        eprintln!(
            "worst relative error of (a, b, c): {:.1e} {:.1e} {:.1e}",
            worst[0], worst[1], worst[2]
        );
    }

    /// The series coefficients are the closed forms' Taylor coefficients.
    #[test]
    fn q_series_coefficients_are_the_taylor_coefficients() {
        assert_eq!(Q_SERIES_A[..3], [1.0 / 6.0, -1.0 / 120.0, 1.0 / 5040.0]);
        assert_eq!(Q_SERIES_B[..3], [1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0]);
        assert_eq!(
            Q_SERIES_C[..3],
            [1.0 / 120.0, -2.0 / 5040.0, 3.0 / 362_880.0]
        );
        // Term 10 of c: (−1)¹⁰ · 11 / 25!.
        let f25: f64 = (2..=25).map(|n| n as f64).product();
        assert_eq!(Q_SERIES_C[10], 11.0 / f25);
    }

    /// The bits of a pose's stored quaternion `[w, x, y, z]` and translation.
    fn bits(t: &Se3) -> [u64; 7] {
        let [w, x, y, z] = t.rotation().quaternion_wxyz();
        let p = t.translation();
        [w, x, y, z, p.x, p.y, p.z].map(f64::to_bits)
    }

    /// Rodrigues' formula as OpenCV documents it (`cv::Rodrigues`), the oracle.
    fn rodrigues(rvec: [f64; 3]) -> Matrix3<f64> {
        let r = Vector3::from(rvec);
        let theta = r.norm();
        if theta == 0.0 {
            return Matrix3::identity();
        }
        let k = r / theta;
        Matrix3::identity() * theta.cos()
            + k * k.transpose() * (1.0 - theta.cos())
            + hat(&k) * theta.sin()
    }

    /// A seeded pose with rotation angle up to π and translation of a few metres.
    fn random_pose(rng: &mut StdRng) -> Se3 {
        let xi = Vector6::from_fn(|i, _| {
            let z = standard_normal(rng);
            if i < 3 { 2.0 * z } else { 0.9 * z }
        });
        Se3::exp(&xi)
    }

    #[test]
    fn opencv_quarter_turn_about_the_optical_axis() {
        let t = Se3::from_opencv_rvec_tvec([0.0, 0.0, FRAC_PI_2], [0.1, -0.2, 1.0]).unwrap();
        // R = [[0, −1, 0], [1, 0, 0], [0, 0, 1]] by hand.
        let expected = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let r = t.rotation_matrix();
        for (got, want) in r.iter().zip(expected.iter()) {
            // cos²(π/4) − sin²(π/4) rounds to ε, not 0.
            assert!((got - want).abs() <= 2.0 * f64::EPSILON, "{r}");
        }
        assert_eq!(t.translation(), &Vector3::new(0.1, -0.2, 1.0));
        // Object x goes to camera y (down the image), object y to camera −x.
        let p = t.transform_point(&Point3::new(0.0, 1.0, 0.0));
        assert!(
            (p.coords - Vector3::new(-0.9, -0.2, 1.0)).norm() <= 1e-15,
            "{p}"
        );
    }

    #[test]
    fn opencv_rotation_matches_rodrigues() {
        let mut rng = StdRng::seed_from_u64(41);
        let mut rvecs: Vec<[f64; 3]> = (0..500)
            .map(|_| [0.0; 3].map(|_: f64| 1.5 * standard_normal(&mut rng)))
            .collect();
        rvecs.extend([
            [0.0; 3],
            [1e-9, 0.0, 0.0],
            [PI, 0.0, 0.0],
            [0.0, 0.0, -3.0],
            [4.0, 5.0, 6.0],
        ]);
        for rvec in rvecs {
            let t = Se3::from_opencv_rvec_tvec(rvec, [1.0, 2.0, 3.0]).unwrap();
            let diff = (t.rotation_matrix() - rodrigues(rvec)).amax();
            assert!(
                diff <= 4e-16 * (1.0 + Vector3::from(rvec).norm()),
                "{rvec:?}: {diff:e}"
            );
        }
    }

    #[test]
    fn opencv_is_bit_identical_to_the_estimate_original_composed() {
        // nbv::estimate::t_world_object_from_opencv = t_world_camera ∘ (this).
        let mut rng = StdRng::seed_from_u64(43);
        for _ in 0..200 {
            let rvec = [0.0; 3].map(|_: f64| standard_normal(&mut rng));
            let tvec = [0.0; 3].map(|_: f64| standard_normal(&mut rng));
            let t_world_camera = random_pose(&mut rng);
            let original = t_world_camera.compose(&Se3::from_parts(
                So3::exp(&Vector3::from(rvec)),
                Vector3::from(tvec),
            ));
            let ours = t_world_camera.compose(&Se3::from_opencv_rvec_tvec(rvec, tvec).unwrap());
            assert_eq!(bits(&ours), bits(&original));
        }
    }

    #[test]
    fn opencv_rejects_non_finite_input() {
        let cases = [
            ([f64::NAN, 0.0, 0.0], [0.0; 3], "OpenCV rvec"),
            ([0.0, f64::INFINITY, 0.0], [0.0; 3], "OpenCV rvec"),
            ([0.0; 3], [0.0, 0.0, f64::NEG_INFINITY], "OpenCV tvec"),
            ([1e200, 0.0, 0.0], [0.0; 3], "squared norm of OpenCV rvec"),
        ];
        for (rvec, tvec, what) in cases {
            assert_eq!(
                Se3::from_opencv_rvec_tvec(rvec, tvec),
                Err(PoseError::NonFinite { what }),
                "{rvec:?} {tvec:?}"
            );
        }
    }

    #[test]
    fn isometry_round_trips_bit_for_bit() {
        let mut rng = StdRng::seed_from_u64(47);
        let mut poses: Vec<Se3> = (0..500).map(|_| random_pose(&mut rng)).collect();
        poses.push(Se3::identity());
        poses.push(Se3::exp(&Vector6::new(0.0, 0.0, 1.0, PI, 0.0, 0.0)));
        // A quaternion stored with w < 0 keeps its sign.
        poses.push(Se3::from_parts(
            So3::exp(&Vector3::new(0.0, 1.5 * PI, 0.0)),
            Vector3::new(-1.0, 0.0, 0.5),
        ));
        for t in poses {
            let iso: Isometry3<f64> = t.into();
            let back = Se3::try_from(iso).unwrap();
            assert_eq!(bits(&back), bits(&t));
            let again: Isometry3<f64> = back.into();
            assert_eq!(again, iso);
        }
    }

    #[test]
    fn isometry_has_the_same_frame_convention() {
        let mut rng = StdRng::seed_from_u64(53);
        for _ in 0..100 {
            let t_a_b = random_pose(&mut rng);
            let t_b_c = random_pose(&mut rng);
            let iso_a_b: Isometry3<f64> = t_a_b.into();
            let iso_b_c: Isometry3<f64> = t_b_c.into();
            let p_b = Point3::new(0.3, -1.2, 2.0);
            let scale = 1.0 + t_a_b.translation().norm() + p_b.coords.norm();
            assert!((iso_a_b * p_b - t_a_b.transform_point(&p_b)).norm() <= 1e-15 * scale);
            // Composition and inverse agree too.
            let composed = Se3::try_from(iso_a_b * iso_b_c).unwrap();
            let direct = t_a_b.compose(&t_b_c);
            assert!((composed.to_homogeneous() - direct.to_homogeneous()).amax() <= 1e-14 * scale);
            let inverse = Se3::try_from(iso_a_b.inverse()).unwrap();
            assert!(
                (inverse.to_homogeneous() - t_a_b.inverse().to_homogeneous()).amax()
                    <= 1e-14 * scale
            );
        }
    }

    #[test]
    fn isometry_rejects_non_unit_and_non_finite() {
        let iso = |q: Quaternion<f64>, t: Vector3<f64>| {
            Isometry3::from_parts(Translation3::from(t), UnitQuaternion::new_unchecked(q))
        };
        let off = 1.0 + 10.0 * ISOMETRY_QUATERNION_NORM_TOLERANCE;
        match Se3::try_from(iso(Quaternion::new(off, 0.0, 0.0, 0.0), Vector3::zeros())) {
            Err(PoseError::NonUnitQuaternion { norm, tolerance }) => {
                assert_eq!(norm, off);
                assert_eq!(tolerance, ISOMETRY_QUATERNION_NORM_TOLERANCE);
            }
            other => panic!("{other:?}"),
        }
        assert!(Se3::try_from(iso(Quaternion::new(0.0, 0.0, 0.0, 0.0), Vector3::zeros())).is_err());
        assert_eq!(
            Se3::try_from(iso(
                Quaternion::new(f64::NAN, 0.0, 0.0, 0.0),
                Vector3::zeros()
            )),
            Err(PoseError::NonFinite {
                what: "Isometry3 rotation quaternion"
            })
        );
        assert_eq!(
            Se3::try_from(iso(
                Quaternion::identity(),
                Vector3::new(0.0, f64::INFINITY, 0.0)
            )),
            Err(PoseError::NonFinite {
                what: "Isometry3 translation"
            })
        );
        // Drift within the tolerance is accepted and kept as it is.
        let within = 1.0 + 0.5 * ISOMETRY_QUATERNION_NORM_TOLERANCE;
        let t = Se3::try_from(iso(
            Quaternion::new(within, 0.0, 0.0, 0.0),
            Vector3::zeros(),
        ))
        .unwrap();
        assert_eq!(t.rotation().quaternion_wxyz()[0], within);
    }
}
