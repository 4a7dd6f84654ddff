//! Shared helpers for the camera integration tests.
#![allow(dead_code, clippy::unwrap_used)]

use camera::{BrownConrady, Camera, Distortion, PinholeIntrinsics};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use pose_belief::{Se3, so3::hat};

/// Central-difference step on the manifold.
pub(crate) const FD_STEP: f64 = 1e-6;

/// A 640x480 pinhole camera.
pub(crate) fn pinhole() -> Camera {
    Camera::pinhole(
        PinholeIntrinsics::try_new(520.0, 515.0, 319.5, 239.5, 640, 480).unwrap(),
        0.1,
    )
    .unwrap()
}

/// The same camera with moderate Brown–Conrady distortion.
pub(crate) fn distorted() -> Camera {
    Camera::try_new(
        *pinhole().intrinsics(),
        Distortion::BrownConrady(BrownConrady::try_new(-0.21, 0.04, 1.2e-3, -8e-4, 0.003).unwrap()),
        0.1,
    )
    .unwrap()
}

/// A tangent vector from an array.
pub(crate) fn xi(v: [f64; 6]) -> Vector6<f64> {
    Vector6::from_column_slice(&v)
}

/// The adjoint of `t` for ξ = [ρ; φ]: `[[R, [t]× R], [0, R]]`, so that
/// `T · Exp(ξ) = Exp(Ad ξ) · T`.
pub(crate) fn adjoint(t: &Se3) -> Matrix6<f64> {
    let r = t.rotation_matrix();
    let mut ad = Matrix6::zeros();
    ad.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    ad.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    ad.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(hat(t.translation()) * r));
    ad
}

/// Checks `analytic` against `fd` entrywise: |a − f| ≤ 1e-6 · max(1, max |a|).
pub(crate) fn assert_jacobian_close<const R: usize, const C: usize>(
    analytic: &nalgebra::SMatrix<f64, R, C>,
    fd: &nalgebra::SMatrix<f64, R, C>,
    what: &str,
) {
    let scale = analytic.amax().max(1.0);
    let err = (analytic - fd).amax();
    assert!(
        err <= 1e-6 * scale,
        "{what}: max error {err} (scale {scale})\nanalytic {analytic}\nfd {fd}"
    );
}

/// A rotation matrix from a rotation vector.
pub(crate) fn rot(phi: [f64; 3]) -> Matrix3<f64> {
    Se3::exp(&xi([0.0, 0.0, 0.0, phi[0], phi[1], phi[2]])).rotation_matrix()
}

/// A 3-vector from an array.
pub(crate) fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}
