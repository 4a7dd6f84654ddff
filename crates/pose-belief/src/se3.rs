use nalgebra::{Matrix3, Point3, Vector3, Vector6};

use crate::so3::{SMALL_ANGLE_RAD, So3, hat};

/// A rigid transform `T_a_b`: maps b-frame coordinates to a-frame
/// coordinates, `p_a = R p_b + t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Se3 {
    rotation: So3,
    translation: Vector3<f64>,
}

impl Se3 {
    /// The identity transform.
    pub fn identity() -> Self {
        Self {
            rotation: So3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// Builds a transform from its rotation and translation.
    pub fn from_parts(rotation: So3, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// The rotation part.
    pub fn rotation(&self) -> &So3 {
        &self.rotation
    }

    /// The translation part.
    pub fn translation(&self) -> &Vector3<f64> {
        &self.translation
    }

    /// The 3x3 rotation matrix.
    pub fn rotation_matrix(&self) -> Matrix3<f64> {
        self.rotation.matrix()
    }

    /// Exp of ξ = [ρ; φ]: `(Exp(φ), V(φ) ρ)`.
    pub fn exp(xi: &Vector6<f64>) -> Self {
        let rho = Vector3::new(xi[0], xi[1], xi[2]);
        let phi = Vector3::new(xi[3], xi[4], xi[5]);
        Self {
            rotation: So3::exp(&phi),
            translation: so3_v(&phi) * rho,
        }
    }

    /// Composition `self · other` (`T_a_c = T_a_b · T_b_c`).
    pub fn compose(&self, other: &Self) -> Self {
        Self {
            rotation: self.rotation.compose(&other.rotation),
            translation: self.rotation.act(&other.translation) + self.translation,
        }
    }

    /// The inverse transform (`T_b_a` from `T_a_b`).
    pub fn inverse(&self) -> Self {
        let r_inv = self.rotation.inverse();
        Self {
            rotation: r_inv,
            translation: -r_inv.act(&self.translation),
        }
    }

    /// Maps a point: `p_a = R p_b + t`.
    pub fn transform_point(&self, p_b: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.rotation.act(&p_b.coords) + self.translation)
    }
}

/// The left Jacobian of SO(3), the `V` matrix of SE(3)'s Exp:
/// `V(φ) = I + (1 − cos θ)/θ² [φ]× + (θ − sin θ)/θ³ [φ]×²`.
pub(crate) fn so3_v(phi: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = phi.norm_squared();
    let theta = theta2.sqrt();
    let k = hat(phi);
    let (a, b) = if theta < SMALL_ANGLE_RAD {
        (0.5 - theta2 / 24.0, 1.0 / 6.0 - theta2 / 120.0)
    } else {
        (
            (1.0 - theta.cos()) / theta2,
            (theta - theta.sin()) / (theta2 * theta),
        )
    };
    Matrix3::identity() + k * a + k * k * b
}

impl std::ops::Mul for Se3 {
    type Output = Se3;
    fn mul(self, rhs: Se3) -> Se3 {
        self.compose(&rhs)
    }
}
