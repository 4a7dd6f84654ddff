//! Projection, Jacobians and visibility of `camera::ViewProjector`.
#![allow(clippy::unwrap_used)]

mod common;

use approx::assert_relative_eq;
use camera::{BrownConrady, Camera, Distortion, PinholeIntrinsics, ViewProjector, Visibility};
use common::*;
use nalgebra::{DMatrix, Matrix2x3, Matrix2x6, Matrix6, Point3, Vector2, Vector3};
use pose_belief::{Se3, So3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn uv(camera: &Camera, t_wc: &Se3, t_wo: &Se3, p: &Point3<f64>) -> Vector2<f64> {
    ViewProjector::try_new(camera, t_wc, t_wo)
        .unwrap()
        .jacobians(p)
        .unwrap()
        .uv
}

/// Central differences of the pixel through `T · Exp(±h e_k)`.
fn fd_right(
    camera: &Camera,
    t_wc: &Se3,
    t_wo: &Se3,
    p: &Point3<f64>,
    perturb_camera: bool,
) -> Matrix2x6<f64> {
    let mut d = Matrix2x6::zeros();
    for k in 0..6 {
        let mut e = [0.0; 6];
        e[k] = FD_STEP;
        let plus = Se3::exp(&xi(e));
        e[k] = -FD_STEP;
        let minus = Se3::exp(&xi(e));
        let (a, b) = if perturb_camera {
            (
                uv(camera, &t_wc.compose(&plus), t_wo, p),
                uv(camera, &t_wc.compose(&minus), t_wo, p),
            )
        } else {
            (
                uv(camera, t_wc, &t_wo.compose(&plus), p),
                uv(camera, t_wc, &t_wo.compose(&minus), p),
            )
        };
        d.set_column(k, &((a - b) / (2.0 * FD_STEP)));
    }
    d
}

fn fd_point(camera: &Camera, t_wc: &Se3, t_wo: &Se3, p: &Point3<f64>) -> Matrix2x3<f64> {
    let mut d = Matrix2x3::zeros();
    for k in 0..3 {
        let mut e = Vector3::zeros();
        e[k] = FD_STEP;
        let a = uv(camera, t_wc, t_wo, &(p + e));
        let b = uv(camera, t_wc, t_wo, &(p - e));
        d.set_column(k, &((a - b) / (2.0 * FD_STEP)));
    }
    d
}

/// A scene: camera pose from `cam`, object at `T_co = (Exp(phi), t)` in front of it.
fn scene(cam: [f64; 6], phi: [f64; 3], t: [f64; 3]) -> (Se3, Se3) {
    let t_wc = Se3::exp(&xi(cam));
    let t_co = Se3::from_parts(So3::exp(&v3(phi)), v3(t));
    (t_wc, t_wc.compose(&t_co))
}

fn check_all_jacobians(camera: &Camera, t_wc: &Se3, t_wo: &Se3, p: &Point3<f64>) {
    let view = ViewProjector::try_new(camera, t_wc, t_wo).unwrap();
    let j = view.jacobians(p).unwrap();
    assert_jacobian_close(
        &j.d_uv_d_xi_object,
        &fd_right(camera, t_wc, t_wo, p, false),
        "d_uv_d_xi_object",
    );
    assert_jacobian_close(
        &j.d_uv_d_xi_camera,
        &fd_right(camera, t_wc, t_wo, p, true),
        "d_uv_d_xi_camera",
    );
    assert_jacobian_close(
        &j.d_uv_d_p_object,
        &fd_point(camera, t_wc, t_wo, p),
        "d_uv_d_p_object",
    );
    assert_relative_eq!(
        view.d_uv_d_xi_object(p).unwrap().as_slice(),
        j.d_uv_d_xi_object.as_slice(),
        max_relative = 1e-14
    );
    // The reduced form G · blockdiag(R, R) equals the direct Jacobian.
    let (a, q) = view.d_uv_d_p_camera_and_q(p).unwrap();
    let r = view.r_camera_object();
    let mut g = Matrix2x6::zeros();
    for i in 0..2 {
        let row = camera::kernel::reduced_row([a[(i, 0)], a[(i, 1)], a[(i, 2)]], [q.x, q.y, q.z]);
        for k in 0..6 {
            g[(i, k)] = row[k];
        }
    }
    let mut d = Matrix6::zeros();
    d.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    d.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    assert_relative_eq!(
        (g * d).as_slice(),
        j.d_uv_d_xi_object.as_slice(),
        epsilon = 1e-9,
        max_relative = 1e-12
    );
}

fn config() -> Config {
    Config {
        cases: 64,
        rng_seed: RngSeed::Fixed(0x5eed_ca3e),
        failure_persistence: None,
        ..Config::default()
    }
}

fn arb_scene() -> impl Strategy<Value = ([f64; 6], [f64; 3], [f64; 3], [f64; 3])> {
    (
        prop::array::uniform6(-2.0..2.0f64),
        prop::array::uniform3(-3.0..3.0f64),
        (-0.5..0.5f64, -0.5..0.5f64, 1.5..5.0f64).prop_map(|(a, b, c)| [a, b, c]),
        prop::array::uniform3(-0.6..0.6f64),
    )
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn pinhole_jacobians_match_finite_differences((cam, phi, t, p) in arb_scene()) {
        let (t_wc, t_wo) = scene(cam, phi, t);
        check_all_jacobians(&pinhole(), &t_wc, &t_wo, &Point3::from(v3(p)));
    }

    #[test]
    fn distorted_jacobians_match_finite_differences((cam, phi, t, p) in arb_scene()) {
        let (t_wc, t_wo) = scene(cam, phi, t);
        check_all_jacobians(&distorted(), &t_wc, &t_wo, &Point3::from(v3(p)));
    }

    /// Re-expressing Σ and H in the left-perturbation convention
    /// (ξ_L = Ad ξ_R: H_L = H Ad⁻¹, Σ_L = Ad Σ Adᵀ) or in rotation-first order
    /// leaves det(I + Σ Hᵀ R⁻¹ H) unchanged.
    #[test]
    fn information_gain_is_convention_invariant(
        (cam, phi, t, _p) in arb_scene(),
        sigma_entries in prop::collection::vec(-1.0..1.0f64, 36),
        points in prop::collection::vec(prop::array::uniform3(-0.6..0.6f64), 5),
    ) {
        let (t_wc, t_wo) = scene(cam, phi, t);
        let camera = distorted();
        let view = ViewProjector::try_new(&camera, &t_wc, &t_wo).unwrap();
        let mut h = DMatrix::zeros(2 * points.len(), 6);
        for (i, p) in points.iter().enumerate() {
            let hi = view.d_uv_d_xi_object(&Point3::from(v3(*p))).unwrap();
            h.view_mut((2 * i, 0), (2, 6)).copy_from(&hi);
        }
        let l = Matrix6::from_column_slice(&sigma_entries) * 0.05;
        let sigma = l * l.transpose() + Matrix6::identity() * 1e-4;
        let r_inv = DMatrix::identity(2 * points.len(), 2 * points.len()) / (1.5 * 1.5);
        let det = |s: &Matrix6<f64>, h: &DMatrix<f64>| {
            let s = DMatrix::from_column_slice(6, 6, s.as_slice());
            (DMatrix::identity(6, 6) + s * h.transpose() * &r_inv * h).determinant()
        };
        let reference = det(&sigma, &h);
        let ad = adjoint(&t_wo);
        let ad_inv = ad.try_inverse().unwrap();
        let h_left = &h * DMatrix::from_column_slice(6, 6, ad_inv.as_slice());
        let sigma_left = ad * sigma * ad.transpose();
        prop_assert!((det(&sigma_left, &h_left) - reference).abs() <= 1e-8 * reference);
        // Rotation first: P swaps the ρ and φ blocks.
        let mut perm = Matrix6::zeros();
        for k in 0..3 {
            perm[(k, k + 3)] = 1.0;
            perm[(k + 3, k)] = 1.0;
        }
        let h_perm = &h * DMatrix::from_column_slice(6, 6, perm.transpose().as_slice());
        let sigma_perm = perm * sigma * perm.transpose();
        prop_assert!((det(&sigma_perm, &h_perm) - reference).abs() <= 1e-8 * reference);
        prop_assert!(reference > 1.0);
    }
}

/// H_L = H · Ad⁻¹ really is the Jacobian for the left perturbation Exp(ξ) · T_wo.
#[test]
fn left_jacobian_is_right_jacobian_times_inverse_adjoint() {
    let camera = distorted();
    let (t_wc, t_wo) = scene(
        [0.3, -0.2, 0.5, 0.4, -0.3, 0.2],
        [0.2, 0.7, -0.4],
        [0.1, -0.2, 3.0],
    );
    let p = Point3::new(0.2, -0.3, 0.1);
    let view = ViewProjector::try_new(&camera, &t_wc, &t_wo).unwrap();
    let h_left = view.d_uv_d_xi_object(&p).unwrap() * adjoint(&t_wo).try_inverse().unwrap();
    let mut fd = Matrix2x6::zeros();
    for k in 0..6 {
        let mut e = [0.0; 6];
        e[k] = FD_STEP;
        let a = uv(&camera, &t_wc, &Se3::exp(&xi(e)).compose(&t_wo), &p);
        e[k] = -FD_STEP;
        let b = uv(&camera, &t_wc, &Se3::exp(&xi(e)).compose(&t_wo), &p);
        fd.set_column(k, &((a - b) / (2.0 * FD_STEP)));
    }
    assert_jacobian_close(&h_left, &fd, "left Jacobian");
}

/// Curated edge cases: optical axis, image border, just beyond near.
#[test]
fn edge_case_jacobians() {
    let t_wc = Se3::exp(&xi([0.1, 0.2, -0.3, 0.05, -0.1, 0.2]));
    for camera in [pinhole(), distorted()] {
        let k = *camera.intrinsics();
        // On the optical axis at 2 m.
        let t_wo = t_wc.compose(&Se3::from_parts(
            So3::exp(&v3([0.3, -0.2, 0.1])),
            v3([0.0, 0.0, 2.0]),
        ));
        check_all_jacobians(&camera, &t_wc, &t_wo, &Point3::origin());
        let j = ViewProjector::try_new(&camera, &t_wc, &t_wo)
            .unwrap()
            .jacobians(&Point3::origin())
            .unwrap();
        assert_relative_eq!(
            j.uv.as_slice(),
            Vector2::new(k.cx(), k.cy()).as_slice(),
            epsilon = 1e-9
        );
        assert_relative_eq!(
            j.d_uv_d_p_camera.as_slice(),
            Matrix2x3::new(k.fx() / 2.0, 0.0, 0.0, 0.0, k.fy() / 2.0, 0.0).as_slice(),
            epsilon = 1e-12
        );
        // Just beyond near (1e-5 m past it, ten finite-difference steps), on the axis.
        let t_near = t_wc.compose(&Se3::from_parts(
            So3::identity(),
            v3([0.0, 0.0, camera.near_m() + 1e-5]),
        ));
        check_all_jacobians(&camera, &t_wc, &t_near, &Point3::new(1e-3, -1e-3, 0.0));
        // Near the image corner.
        let t_corner = t_wc.compose(&Se3::from_parts(So3::identity(), v3([0.0, 0.0, 2.0])));
        check_all_jacobians(&camera, &t_wc, &t_corner, &Point3::new(1.15, 0.85, 0.0));
        // Small and near-π rotations of the object.
        for phi in [
            [1e-8, 0.0, 0.0],
            [0.0, 1e-4, 0.0],
            [0.0, 0.0, std::f64::consts::PI - 1e-6],
        ] {
            let t_rot = t_wc.compose(&Se3::from_parts(So3::exp(&v3(phi)), v3([0.1, 0.0, 2.5])));
            check_all_jacobians(&camera, &t_wc, &t_rot, &Point3::new(0.2, -0.1, 0.3));
        }
    }
}

#[test]
fn visibility_reasons_and_borders() {
    let camera = pinhole();
    let k = *camera.intrinsics();
    let t_wo = Se3::from_parts(So3::identity(), v3([0.0, 0.0, 2.0]));
    let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_wo).unwrap();
    // Object-frame x at which u equals `u`: x = (u − cx) z / fx.
    let x_at = |u: f64| (u - k.cx()) * 2.0 / k.fx();
    // The image's edges are at u = -1/2 and w - 1/2 (integer pixels are centres).
    let seen = |p: Point3<f64>| view.project(&p, None).visibility;
    assert_eq!(
        seen(Point3::new(x_at(-0.5) + 1e-9, 0.0, 0.0)),
        Visibility::Seen
    );
    assert_eq!(
        seen(Point3::new(x_at(-0.5) - 1e-9, 0.0, 0.0)),
        Visibility::OutsideImage
    );
    assert_eq!(
        seen(Point3::new(x_at(639.5) - 1e-9, 0.0, 0.0)),
        Visibility::Seen
    );
    assert_eq!(
        seen(Point3::new(x_at(639.5) + 1e-9, 0.0, 0.0)),
        Visibility::OutsideImage
    );
    // Depth exactly `near` is not seen; a hair beyond is.
    let at_origin = ViewProjector::try_new(&camera, &Se3::identity(), &Se3::identity()).unwrap();
    let near = camera.near_m();
    assert_eq!(
        at_origin
            .project(&Point3::new(0.0, 0.0, near), None)
            .visibility,
        Visibility::BehindNear
    );
    assert_eq!(
        at_origin
            .project(&Point3::new(0.0, 0.0, near + 1e-12), None)
            .visibility,
        Visibility::Seen
    );
    assert_eq!(seen(Point3::new(0.0, 0.0, -5.0)), Visibility::BehindNear);
    assert!(view.jacobians(&Point3::new(0.0, 0.0, -5.0)).is_none());
    // Facing: camera at the world origin looks at the object from its −z side.
    let towards = v3([0.0, 0.0, -1.0]);
    let sideways = v3([1.0, 0.0, 0.0]);
    let p = Point3::new(0.0, 0.0, 0.0);
    assert_eq!(
        view.project(&p, Some(&towards)).visibility,
        Visibility::Seen
    );
    assert_eq!(
        view.project(&p, Some(&-towards)).visibility,
        Visibility::BackFacing
    );
    // Exactly edge-on (n · (c − p) = 0) counts as back-facing.
    assert_eq!(
        view.project(&p, Some(&sideways)).visibility,
        Visibility::BackFacing
    );
    // Behind-near wins over back-facing.
    assert_eq!(
        view.project(&Point3::new(0.0, 0.0, -5.0), Some(&-towards))
            .visibility,
        Visibility::BehindNear
    );
}

#[test]
fn strong_barrel_distortion_has_a_domain() {
    let d = BrownConrady::try_new(-0.4, 0.0, 0.0, 0.0, 0.0).unwrap();
    let camera =
        Camera::try_new(*pinhole().intrinsics(), Distortion::BrownConrady(d), 0.1).unwrap();
    let t_wo = Se3::from_parts(So3::identity(), v3([0.0, 0.0, 1.0]));
    let view = ViewProjector::try_new(&camera, &Se3::identity(), &t_wo).unwrap();
    // The radial map turns over at r² = 1 / 1.2; a point at r = 1 would fold back.
    let p = view.project(&Point3::new(1.0, 0.0, 0.0), None);
    assert_eq!(p.visibility, Visibility::OutsideLensDomain);
    assert!(p.uv.is_none());
    assert!(view.jacobians(&Point3::new(1.0, 0.0, 0.0)).is_none());
    assert!(view.jacobians(&Point3::new(0.9, 0.0, 0.0)).is_some());
}

/// Published reference: NTNU TTK4255 (Robotic Vision) assignment 6, task 2.2, as
/// kept in the public repository Bjarne1Fan/TTK4255 (`Assignments/A6/matlab/task22.m`):
/// a calibration with fx = 2359.40946, fy = 2359.61091, cx = 1370.05852,
/// cy = 1059.63818, k1 = −0.06652, k2 = 0.06534, k3 = −0.07555, p1 = 0.00065,
/// p2 = −0.00419 on a 2816 x 2112 image, where the camera-frame point
/// (0.64063963, 0.46381152, 1) is stated to project to the lower-right corner
/// (u, v) = (W, H). The model is OpenCV's plumb_bob (calib3d "Detailed
/// Description" formulas). The eight given digits of the point pin the pixel to
/// about 1e-5 px.
#[test]
fn published_plumb_bob_reference_pixel() {
    let k = PinholeIntrinsics::try_new(2359.40946, 2359.61091, 1370.05852, 1059.63818, 2816, 2112)
        .unwrap();
    let d = BrownConrady::try_new(-0.06652, 0.06534, 0.00065, -0.00419, -0.07555).unwrap();
    let camera = Camera::try_new(k, Distortion::BrownConrady(d), 0.1).unwrap();
    let uv = camera
        .project_camera_point(&Point3::new(0.64063963, 0.46381152, 1.0))
        .unwrap();
    assert!((uv.x - 2816.0).abs() < 2e-5, "u = {}", uv.x);
    assert!((uv.y - 2112.0).abs() < 2e-5, "v = {}", uv.y);
}

/// Worked by hand from OpenCV's documented plumb_bob formulas, in exact decimals:
/// k = (−0.2, 0.05, p1 = 0.001, p2 = −0.002, k3 = 0.01), (x, y) = (0.3, −0.2):
/// r² = 0.13, radial = 1 − 0.026 + 0.000845 + 0.00002197 = 0.97486697,
/// x_d = 0.292460091 − 0.00012 − 0.00062 = 0.291720091,
/// y_d = −0.194973394 + 0.00021 + 0.00024 = −0.194523394.
#[test]
fn hand_worked_plumb_bob_value() {
    let d = BrownConrady::try_new(-0.2, 0.05, 0.001, -0.002, 0.01).unwrap();
    assert_relative_eq!(
        d.distort(&Vector2::new(0.3, -0.2)).as_slice(),
        Vector2::new(0.291720091, -0.194523394).as_slice(),
        max_relative = 1e-14
    );
}

#[test]
fn invalid_inputs_are_errors() {
    use camera::{CameraError, ObjectPoints};
    assert!(matches!(
        PinholeIntrinsics::try_new(500.0, f64::INFINITY, 0.0, 0.0, 1, 1),
        Err(CameraError::NonFinite { field: "fy", .. })
    ));
    assert!(matches!(
        PinholeIntrinsics::try_new(500.0, 500.0, 0.0, 0.0, 0, 1),
        Err(CameraError::EmptyImage { field: "width" })
    ));
    let nan_pose = Se3::from_parts(So3::identity(), v3([f64::NAN, 0.0, 0.0]));
    assert!(matches!(
        ViewProjector::try_new(&pinhole(), &Se3::identity(), &nan_pose),
        Err(CameraError::NonFinitePose {
            which: "t_world_object"
        })
    ));
    // The finiteness check runs on the composed pose; each bad input is still named.
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for axis in 0..3 {
            let mut t = [0.1, -0.2, 2.0];
            t[axis] = bad;
            let bad_pose = Se3::from_parts(So3::identity(), v3(t));
            let good = Se3::from_parts(So3::exp(&v3([0.1, 0.2, 0.3])), v3([0.0, 0.0, 1.0]));
            assert!(matches!(
                ViewProjector::try_new(&pinhole(), &bad_pose, &good),
                Err(CameraError::NonFinitePose {
                    which: "t_world_camera"
                })
            ));
            assert!(matches!(
                ViewProjector::try_new(&pinhole(), &good, &bad_pose),
                Err(CameraError::NonFinitePose {
                    which: "t_world_object"
                })
            ));
        }
    }
    // Finite poses whose composition overflows are not an error (as before the check
    // moved to the composed pose).
    let far = Se3::from_parts(So3::identity(), v3([f64::MAX, 0.0, 0.0]));
    let far_back = Se3::from_parts(So3::identity(), v3([-f64::MAX, 0.0, 0.0]));
    assert!(ViewProjector::try_new(&pinhole(), &far_back, &far).is_ok());
    assert!(matches!(
        ObjectPoints::from_columns(vec![0.0, f64::NAN], vec![0.0; 2], vec![0.0; 2], None),
        Err(CameraError::NonFinitePoint {
            field: "xs",
            index: 1,
            ..
        })
    ));
}

/// The kernel pieces agree with the nalgebra path on random points.
#[test]
fn kernel_matches_projector() {
    let (t_wc, t_wo) = scene(
        [0.3, -0.2, 0.5, 0.4, -0.3, 0.2],
        [0.2, 0.7, -0.4],
        [0.1, -0.2, 2.0],
    );
    let camera = pinhole();
    let view = ViewProjector::try_new(&camera, &t_wc, &t_wo).unwrap();
    let kv = view.pinhole_view().unwrap();
    for i in 0..50 {
        let s = i as f64 * 0.37;
        let p = Point3::new(s.sin() * 0.7, (1.3 * s).cos() * 0.6, (0.7 * s).sin() * 0.5);
        let kp = kv.point([p.x, p.y, p.z]);
        let j = view.jacobians(&p).unwrap();
        assert_relative_eq!(
            Vector2::new(kp.uv[0], kp.uv[1]).as_slice(),
            j.uv.as_slice(),
            max_relative = 1e-13
        );
        let rows = kv.reduced_rows(&kp, 1.0);
        let r = view.r_camera_object();
        let mut g = Matrix2x6::zeros();
        for k in 0..6 {
            g[(0, k)] = rows.u[k];
            g[(1, k)] = rows.v[k];
        }
        let mut d = Matrix6::zeros();
        d.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
        d.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
        assert_relative_eq!(
            (g * d).as_slice(),
            j.d_uv_d_xi_object.as_slice(),
            epsilon = 1e-9,
            max_relative = 1e-12
        );
        let vis = view.project(&p, None).visibility;
        assert_eq!(vis == Visibility::Seen, kp.in_front && kv.in_image(&kp));
    }
}

/// The SIMD instantiation of the kernel's functions equals the `f64` one lane by lane
/// (to rounding: SIMD multiply-adds may be fused), masks included, for points in front,
/// behind the near plane and outside the image.
#[cfg(target_arch = "x86_64")]
#[test]
fn simd_lanes_match_the_scalar_kernel() {
    use camera::kernel::{Lanes, SimdLanes};
    let Some(simd) = pulp::x86::V3::try_new() else {
        return; // No AVX2 here: the scalar path is the only one.
    };
    let (t_wc, t_wo) = scene(
        [0.3, -0.2, 0.5, 0.4, -0.3, 0.2],
        [0.2, 0.7, -0.4],
        [0.1, -0.2, 2.0],
    );
    let camera = pinhole();
    let view = ViewProjector::try_new(&camera, &t_wc, &t_wo).unwrap();
    let kv = view.pinhole_view().unwrap();
    // Registers of four points at growing offsets: near the axis, off to the sides
    // (outside the image) and behind the camera.
    let mut reasons = [0; 3];
    for scale in [0.1, 0.8, 2.0, 5.0] {
        let xs = [0.1 * scale, scale, 0.0, -scale];
        let ys = [-0.05 * scale, 0.0, scale, 0.5 * scale];
        let zs = [0.0, -scale, -2.0 * scale, 0.2 * scale];
        let (nx, ny, nz) = (
            [0.0, 1.0, 0.0, 0.6],
            [0.0, 0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0, 0.8],
        );
        let load = |a: &[f64; 4]| SimdLanes::new(simd, pulp::Simd::partial_load_f64s(simd, a));
        let p = [load(&xs), load(&ys), load(&zs)];
        let n = [load(&nx), load(&ny), load(&nz)];
        let wide = kv.point(p);
        let mask = |m| SimdLanes::select(m, p[0].splat(1.0), p[0].splat(0.0)).to_vec();
        let (front, framed, facing) = (
            mask(wide.in_front),
            mask(kv.in_image(&wide)),
            mask(kv.faces_camera(p, n)),
        );
        let rows = kv.reduced_rows(&wide, p[0].splat(1.0));
        for l in 0..4 {
            let one = kv.point([xs[l], ys[l], zs[l]]);
            assert_eq!(front[l] == 1.0, one.in_front, "lane {l}");
            assert_eq!(framed[l] == 1.0, kv.in_image(&one), "lane {l}");
            let faces = kv.faces_camera([xs[l], ys[l], zs[l]], [nx[l], ny[l], nz[l]]);
            assert_eq!(facing[l] == 1.0, faces, "lane {l}");
            reasons[0] += usize::from(!one.in_front);
            reasons[1] += usize::from(one.in_front && !kv.in_image(&one));
            reasons[2] += usize::from(!faces);
            let scalar = kv.reduced_rows(&one, 1.0);
            for k in 0..6 {
                assert_relative_eq!(
                    rows.u[k].to_vec()[l],
                    scalar.u[k],
                    max_relative = 1e-13,
                    epsilon = 1e-12
                );
                assert_relative_eq!(
                    rows.v[k].to_vec()[l],
                    scalar.v[k],
                    max_relative = 1e-13,
                    epsilon = 1e-12
                );
            }
            assert_relative_eq!(wide.uv[0].to_vec()[l], one.uv[0], max_relative = 1e-13);
            assert_relative_eq!(wide.uv[1].to_vec()[l], one.uv[1], max_relative = 1e-13);
        }
    }
    // The points really exercise each condition.
    assert!(reasons.iter().all(|&r| r >= 1), "{reasons:?}");
}

/// Issue #12, OpenCV's pixel convention: integer pixels are centres, so the image of
/// width $w$ and height $h$ is $[-1/2, w - 1/2) \times [-1/2, h - 1/2)$. Pins both edges
/// of both axes through every public visibility test: `kernel::in_image` (`f64` and
/// SIMD lanes), `PinholeView::in_image`, `PinholeLanes::in_image` (both lane types),
/// `PinholeIntrinsics::contains` and `ViewProjector::project` (pinhole, and through the
/// lens path with a zero-distortion Brown–Conrady); and that `PinholeView::cull` moved
/// its side planes with them.
#[test]
fn image_edges_are_half_a_pixel_beyond_the_edge_pixel_centres() {
    // f = 512 (a power of two), c = (320, 240) and depth 1 with identity poses: the
    // projected u = 512 x + 320 of x = (u - 320) / 512 is u itself for the edge values
    // (and within 1e-13 of it for the others, far inside the 1e-9 steps).
    let (w, h) = (640_u32, 480_u32);
    let (wf, hf) = (f64::from(w), f64::from(h));
    let (f, cx, cy) = (512.0, 320.0, 240.0);
    let k = PinholeIntrinsics::try_new(f, f, cx, cy, w, h).unwrap();
    let pinhole = Camera::pinhole(k, 0.1).unwrap();
    let zero_lens = Camera::try_new(
        k,
        Distortion::BrownConrady(BrownConrady::try_new(0.0, 0.0, 0.0, 0.0, 0.0).unwrap()),
        0.1,
    )
    .unwrap();
    let id = Se3::identity();
    let view = ViewProjector::try_new(&pinhole, &id, &id).unwrap();
    let lens_view = ViewProjector::try_new(&zero_lens, &id, &id).unwrap();
    let kv = view.pinhole_view().unwrap();
    let lanes = kv.lanes(0.0_f64);

    let edges = |size: f64| {
        [
            (-0.5, true),
            (-0.5 - 1e-9, false),
            (size - 0.5 - 1e-9, true),
            (size - 0.5, false),
        ]
    };
    let mut cases = Vec::new();
    for (u, inside) in edges(wf) {
        cases.push(([u, cy], inside, "u"));
    }
    for (v, inside) in edges(hf) {
        cases.push(([cx, v], inside, "v"));
    }
    let object = |[u, v]: [f64; 2]| [(u - cx) / f, (v - cy) / f, 1.0];

    for &([u, v], inside, axis) in &cases {
        let what = format!("{axis} edge, pixel ({u}, {v})");
        assert_eq!(
            camera::kernel::in_image(u, v, wf, hf),
            inside,
            "kernel::in_image, {what}"
        );
        assert_eq!(k.contains(&Vector2::new(u, v)), inside, "contains, {what}");

        let p = object([u, v]);
        let pt = kv.point(p);
        assert!(pt.in_front, "{what}");
        let off = (pt.uv[0] - u).abs().max((pt.uv[1] - v).abs());
        assert!(off < 1e-12, "{what}: projects to {:?}", pt.uv);
        if u == -0.5 || u == wf - 0.5 {
            assert_eq!(pt.uv[0], u, "{what}");
        }
        if v == -0.5 || v == hf - 0.5 {
            assert_eq!(pt.uv[1], v, "{what}");
        }
        assert_eq!(kv.in_image(&pt), inside, "PinholeView::in_image, {what}");
        assert_eq!(
            lanes.in_image(&lanes.point(p)),
            inside,
            "PinholeLanes::in_image, {what}"
        );

        let seen = |v: &ViewProjector| v.project(&Point3::from(p), None).visibility;
        let expected = if inside {
            Visibility::Seen
        } else {
            Visibility::OutsideImage
        };
        assert_eq!(seen(&view), expected, "project, {what}");
        assert_eq!(
            seen(&lens_view),
            expected,
            "project through the lens path, {what}"
        );

        // Conservative: a point this close to an edge is never culled.
        let cull = kv.cull(&camera::BoundingSphere {
            centre: p,
            radius_m: 0.0,
        });
        assert_eq!(cull, None, "cull, {what}");
    }

    // The cull's side planes sit on the new edges: a tenth of a pixel inside one is
    // kept, a tenth of a pixel outside is culled (under the old [0, w) both flip).
    let cull_at = |uv: [f64; 2]| {
        kv.cull(&camera::BoundingSphere {
            centre: object(uv),
            radius_m: 0.0,
        })
    };
    for (uv, culled) in [
        ([-0.4, cy], false),
        ([-0.6, cy], true),
        ([wf - 0.6, cy], false),
        ([wf - 0.4, cy], true),
        ([cx, -0.4], false),
        ([cx, -0.6], true),
        ([cx, hf - 0.6], false),
        ([cx, hf - 0.4], true),
    ] {
        let expected = culled.then_some(Visibility::OutsideImage);
        assert_eq!(cull_at(uv), expected, "cull at {uv:?}");
    }

    #[cfg(target_arch = "x86_64")]
    if let Some(simd) = pulp::x86::V3::try_new() {
        use camera::kernel::{Lanes, SimdLanes};
        for chunk in cases.chunks(4) {
            let column = |i: usize| chunk.iter().map(|c| c.0[i]).collect::<Vec<_>>();
            let load = |a: &[f64]| SimdLanes::new(simd, pulp::Simd::partial_load_f64s(simd, a));
            let (us, vs) = (load(&column(0)), load(&column(1)));
            let objects: Vec<[f64; 3]> = chunk.iter().map(|c| object(c.0)).collect();
            let p: [SimdLanes<_>; 3] =
                core::array::from_fn(|i| load(&objects.iter().map(|o| o[i]).collect::<Vec<_>>()));
            let one = us.splat(1.0);
            let zero = us.splat(0.0);
            let mask = |m| SimdLanes::select(m, one, zero).to_vec();
            let wide_lanes = kv.lanes(one);
            let got = [
                mask(camera::kernel::in_image(us, vs, wf, hf)),
                mask(kv.in_image(&kv.point(p))),
                mask(wide_lanes.in_image(&wide_lanes.point(p))),
            ];
            for (l, &(uv, inside, axis)) in chunk.iter().enumerate() {
                for (path, g) in ["kernel::in_image", "PinholeView", "PinholeLanes"]
                    .iter()
                    .zip(&got)
                {
                    assert_eq!(
                        g[l] == 1.0,
                        inside,
                        "SIMD {path}, {axis} edge, pixel {uv:?}"
                    );
                }
            }
        }
    }
}
