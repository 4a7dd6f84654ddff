//! The belief's glyphs in the world frame, computed once here so that the page only draws:
//! the 3σ ellipsoid of the object's position and, for each object axis, the 3σ cone of
//! where that axis points.
//!
//! The belief is over `T_world_object = T̄·Exp(ξ)`, ξ = [ρ; φ] in the object (body)
//! frame. To first order the object's origin moves by `R̄ ρ` and its body axis `e_k` turns
//! to `R̄ (e_k + φ × e_k)`, so both glyphs are `R̄`-rotated linear images of Σ.

use pose_belief::{Matrix3, PoseGaussian, Vector3};

/// Mahalanobis radius of every glyph: the 3σ level set.
pub(crate) const GLYPH_SIGMAS: f64 = 3.0;

/// The semi-axes (world frame, metres) of the 3σ ellipsoid of the object origin's
/// position, longest first: `3·√λᵢ·vᵢ` for the eigenpairs of `R̄ Σ_ρρ R̄ᵀ`.
pub(crate) fn translation_ellipsoid_axes(belief: &PoseGaussian) -> [[f64; 3]; 3] {
    let r = belief.mean().rotation_matrix();
    let sigma_rho = belief.covariance().fixed_view::<3, 3>(0, 0).into_owned();
    let axes = principal_axes(&(r * sigma_rho * r.transpose()));
    [axes[0], axes[1], axes[2]]
}

/// The uncertainty of where object axis `k` (0 = x, 1 = y, 2 = z) points.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub(crate) struct AxisCone {
    /// The axis at the belief mean, `R̄ e_k`, world frame (unit).
    pub(crate) axis: [f64; 3],
    /// The two semi-axes of the 3σ ellipse the axis's tip sweeps, per metre of axis
    /// length (world frame, longest first): `3·√λ·v` for the two eigenpairs of
    /// `R̄ [e_k]× Σ_φφ [e_k]×ᵀ R̄ᵀ` (the third eigenvalue, along the axis, is 0).
    pub(crate) ellipse: [[f64; 3]; 2],
    /// 3σ of the rotation about this axis, radians (`3·√Σ_φφ[k][k]`); the other two
    /// axes' cones show it.
    pub(crate) about: f64,
}

/// The three axis cones, x, y, z.
pub(crate) fn rotation_cones(belief: &PoseGaussian) -> [AxisCone; 3] {
    let r = belief.mean().rotation_matrix();
    let sigma_phi = belief.covariance().fixed_view::<3, 3>(3, 3).into_owned();
    let cone = |k: usize| {
        let e = Vector3::ith(k, 1.0);
        // φ × e_k = −[e_k]× φ: the tip's displacement per unit length.
        let d_tip_d_phi = r * (-e.cross_matrix());
        let axes = principal_axes(&(d_tip_d_phi * sigma_phi * d_tip_d_phi.transpose()));
        let axis = r * e;
        AxisCone {
            axis: [axis.x, axis.y, axis.z],
            ellipse: [axes[0], axes[1]],
            about: GLYPH_SIGMAS * sigma_phi[(k, k)].max(0.0).sqrt(),
        }
    };
    [cone(0), cone(1), cone(2)]
}

/// `3·√λᵢ·vᵢ` for the eigenpairs of a symmetric 3×3 matrix, longest first (ties: the
/// eigen solver's order); a negative eigenvalue from round-off counts as 0.
fn principal_axes(m: &Matrix3<f64>) -> Vec<[f64; 3]> {
    let symmetric = (m + m.transpose()) * 0.5;
    let eig = symmetric.symmetric_eigen();
    let mut order: Vec<usize> = (0..3).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    order
        .into_iter()
        .map(|i| {
            let v =
                eig.eigenvectors.column(i) * (GLYPH_SIGMAS * eig.eigenvalues[i].max(0.0).sqrt());
            [v.x, v.y, v.z]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use pose_belief::{Matrix6, Se3, So3, Vector6};

    fn norm(v: &[f64; 3]) -> f64 {
        Vector3::from(*v).norm()
    }

    #[test]
    fn the_ellipsoid_of_a_diagonal_covariance_is_3_sigma_along_the_rotated_axes() {
        // σ_ρ = (1, 2, 3) cm; the object turned 90° about z, so its x axis is world y.
        let cov = Matrix6::from_diagonal(&Vector6::new(1e-4, 4e-4, 9e-4, 1e-2, 1e-2, 1e-2));
        let rotation = So3::exp(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
        let belief = PoseGaussian::try_new(Se3::from_rotation(rotation), cov).unwrap();
        let axes = translation_ellipsoid_axes(&belief);
        assert_relative_eq!(norm(&axes[0]), 0.09, epsilon = 1e-12);
        assert_relative_eq!(norm(&axes[1]), 0.06, epsilon = 1e-12);
        assert_relative_eq!(norm(&axes[2]), 0.03, epsilon = 1e-12);
        // Body z stays world z; body y (6 cm) becomes world −x; body x (3 cm) world y.
        assert_relative_eq!(axes[0][2].abs(), 0.09, epsilon = 1e-12);
        assert_relative_eq!(axes[1][0].abs(), 0.06, epsilon = 1e-12);
        assert_relative_eq!(axes[2][1].abs(), 0.03, epsilon = 1e-12);
    }

    #[test]
    fn a_cone_opens_by_the_rotations_about_the_other_two_axes() {
        // σ_φ = (0.01, 0.02, 0.04) rad at the identity: the x axis tilts towards y by
        // φz and towards z by φy.
        let cov = Matrix6::from_diagonal(&Vector6::new(1e-4, 1e-4, 1e-4, 1e-4, 4e-4, 16e-4));
        let belief = PoseGaussian::try_new(Se3::identity(), cov).unwrap();
        let [x, y, z] = rotation_cones(&belief);
        assert_relative_eq!(x.axis.as_slice(), [1.0, 0.0, 0.0].as_slice());
        assert_relative_eq!(x.ellipse[0][1].abs(), 0.12, epsilon = 1e-12); // 3·σ_φz along y
        assert_relative_eq!(x.ellipse[1][2].abs(), 0.06, epsilon = 1e-12); // 3·σ_φy along z
        assert_relative_eq!(x.about, 0.03, epsilon = 1e-12);
        assert_relative_eq!(norm(&y.ellipse[0]), 0.12, epsilon = 1e-12); // φz
        assert_relative_eq!(norm(&y.ellipse[1]), 0.03, epsilon = 1e-12); // φx
        assert_relative_eq!(norm(&z.ellipse[0]), 0.06, epsilon = 1e-12); // φy
        assert_relative_eq!(norm(&z.ellipse[1]), 0.03, epsilon = 1e-12); // φx
        assert_relative_eq!(z.about, 0.12, epsilon = 1e-12);
    }
}
