//! Algebraic laws of So3/Se3: property tests (seeded, deterministic) plus the
//! curated edge cases (identity, 1e-8, 1e-4, near π, π, unit axes).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::f64::consts::PI;

use crate::common::{assert_close, edge_tangents};
use pose_belief::{Matrix3, Matrix4, Point3, Quaternion, Se3, So3, Vector3, Vector6, so3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config() -> Config {
    Config {
        cases: 256,
        rng_seed: RngSeed::Fixed(0x5e3_2026),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Rotation vectors with angle in [0, π − 1e-3] (inside Log's unique range).
fn rotation_vector() -> impl Strategy<Value = Vector3<f64>> {
    (prop::array::uniform3(-1.0..1.0f64), 0.0..(PI - 1e-3))
        .prop_filter("direction must not vanish", |(d, _)| {
            Vector3::from(*d).norm() > 1e-3
        })
        .prop_map(|(d, angle)| Vector3::from(d).normalize() * angle)
}

fn tangent() -> impl Strategy<Value = Vector6<f64>> {
    (prop::array::uniform3(-3.0..3.0f64), rotation_vector())
        .prop_map(|(rho, phi)| Vector6::new(rho[0], rho[1], rho[2], phi.x, phi.y, phi.z))
}

fn pose() -> impl Strategy<Value = Se3> {
    tangent().prop_map(|xi| Se3::exp(&xi))
}

fn assert_pose_close(a: &Se3, b: &Se3, tol: f64, what: &str) {
    assert_close(
        a.to_homogeneous().as_slice(),
        b.to_homogeneous().as_slice(),
        tol,
        what,
    );
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn se3_log_exp_is_identity(xi in tangent()) {
        assert_close(Se3::exp(&xi).log().as_slice(), xi.as_slice(), 1e-12, "log(exp xi)");
    }

    #[test]
    fn se3_exp_log_is_identity(t in pose()) {
        assert_pose_close(&Se3::exp(&t.log()), &t, 1e-13, "exp(log T)");
    }

    #[test]
    fn so3_log_exp_is_identity(phi in rotation_vector()) {
        assert_close(So3::exp(&phi).log().as_slice(), phi.as_slice(), 1e-13, "so3 log(exp)");
    }

    #[test]
    fn adjoint_matches_conjugation(t in pose(), xi in tangent()) {
        // Ad(T) ξ = vee(T hat(ξ) T⁻¹), with 4x4 matrices.
        let m = t.to_homogeneous();
        let m_inv = t.inverse().to_homogeneous();
        let conj = Se3::vee(&(m * Se3::hat(&xi) * m_inv));
        assert_close((t.adjoint() * xi).as_slice(), conj.as_slice(), 1e-13, "Ad law");
    }

    #[test]
    fn adjoint_is_a_homomorphism(a in pose(), b in pose()) {
        let lhs = a.compose(&b).adjoint();
        let rhs = a.adjoint() * b.adjoint();
        assert_close(lhs.as_slice(), rhs.as_slice(), 1e-12, "Ad(ab) = Ad(a)Ad(b)");
        let inv = a.inverse().adjoint() * a.adjoint();
        assert_close(inv.as_slice(), pose_belief::Matrix6::identity().as_slice(), 1e-12, "Ad(a⁻¹)Ad(a)");
    }

    #[test]
    fn compose_is_associative_and_inverse_cancels(a in pose(), b in pose(), c in pose()) {
        assert_pose_close(&a.compose(&b).compose(&c), &a.compose(&b.compose(&c)), 1e-12, "assoc");
        assert_pose_close(&a.compose(&a.inverse()), &Se3::identity(), 1e-13, "a a⁻¹");
        assert_pose_close(&(a * b), &a.compose(&b), 0.0, "Mul");
    }

    #[test]
    fn transform_point_matches_homogeneous(t in pose(), p in prop::array::uniform3(-5.0..5.0f64)) {
        let p = Point3::from(p);
        let h = t.to_homogeneous() * p.to_homogeneous();
        assert_close(t.transform_point(&p).coords.as_slice(), h.xyz().as_slice(), 1e-13, "act");
        assert_close((t * p).coords.as_slice(), t.transform_point(&p).coords.as_slice(), 0.0, "Mul<Point3>");
    }

    #[test]
    fn hat_vee_round_trip(xi in tangent()) {
        assert_close(Se3::vee(&Se3::hat(&xi)).as_slice(), xi.as_slice(), 0.0, "se3 vee(hat)");
        let phi = Vector3::new(xi[3], xi[4], xi[5]);
        assert_close(so3::vee(&so3::hat(&phi)).as_slice(), phi.as_slice(), 0.0, "so3 vee(hat)");
    }

    #[test]
    fn exp_matches_matrix_exponential_series(xi in tangent()) {
        // Brute force: sum of hat(ξ)^k / k! (scaled and squared for accuracy).
        let a = Se3::hat(&(xi / 64.0));
        let mut term = Matrix4::identity();
        let mut sum = Matrix4::identity();
        for k in 1..30 {
            term = term * a / k as f64;
            sum += term;
        }
        for _ in 0..6 {
            sum = sum * sum;
        }
        assert_close(Se3::exp(&xi).to_homogeneous().as_slice(), sum.as_slice(), 1e-11, "Exp vs series");
    }

    #[test]
    fn conversions_round_trip(t in pose()) {
        let (q, p) = t.to_quaternion_translation();
        let back = Se3::try_from_quaternion_translation(q.quaternion(), &p).unwrap();
        assert_pose_close(&back, &t, 1e-15, "quaternion + translation");
        let back = Se3::try_from_homogeneous(&t.to_homogeneous()).unwrap();
        assert_pose_close(&back, &t, 1e-15, "homogeneous");
        let r = So3::try_from_matrix(&t.rotation_matrix()).unwrap();
        assert_close(r.matrix().as_slice(), t.rotation_matrix().as_slice(), 1e-15, "matrix");
    }

    #[test]
    fn interpolation_hits_endpoints_and_is_geodesic(a in pose(), b in pose(), s in 0.0..1.0f64) {
        assert_pose_close(&a.interpolate(&b, 0.0), &a, 1e-13, "s = 0");
        assert_pose_close(&a.interpolate(&b, 1.0), &b, 1e-11, "s = 1");
        // Constant speed: the step from a to interp(s) is s times the full step.
        let full = a.inverse().compose(&b).log();
        let part = a.inverse().compose(&a.interpolate(&b, s)).log();
        assert_close(part.as_slice(), (full * s).as_slice(), 1e-11, "geodesic");
    }
}

#[test]
fn edge_cases_exp_log() {
    for xi in edge_tangents() {
        let t = Se3::exp(&xi);
        // exp(log T) = T everywhere, including exactly π.
        assert_close(
            Se3::exp(&t.log()).to_homogeneous().as_slice(),
            t.to_homogeneous().as_slice(),
            1e-14,
            &format!("exp(log) at {xi:?}"),
        );
        let angle = Vector3::new(xi[3], xi[4], xi[5]).norm();
        let log = t.log();
        if angle < PI {
            // Relative accuracy of the rotation part even at 1e-8.
            let tol = if angle > 0.0 {
                1e-13 * angle.max(1e-8)
            } else {
                0.0
            };
            for k in 3..6 {
                assert!(
                    (log[k] - xi[k]).abs() <= tol.max(1e-22),
                    "phi[{k}] at {xi:?}: {} vs {}",
                    log[k],
                    xi[k]
                );
            }
            // π − 1e-6: the translation part goes through V⁻¹, whose
            // conditioning is fine there (c = 1/π² at π).
            assert_close(
                log.as_slice(),
                xi.as_slice(),
                1e-9,
                &format!("log(exp) at {xi:?}"),
            );
        } else {
            // At exactly π the rotation vector is ±φ; the angle is π.
            assert!((t.rotation().angle() - PI).abs() < 1e-15);
            let phi = Vector3::new(log[3], log[4], log[5]);
            let xphi = Vector3::new(xi[3], xi[4], xi[5]);
            assert!(
                (phi - xphi).norm() < 1e-14 || (phi + xphi).norm() < 1e-14,
                "log at π: {phi:?} vs ±{xphi:?}"
            );
        }
    }
}

#[test]
fn tiny_angle_exp_is_accurate() {
    // At 1e-8 the rotation matrix off-diagonal equals φ to full precision.
    let phi = Vector3::new(0.0, 0.0, 1e-8);
    let r = So3::exp(&phi).matrix();
    assert!((r[(1, 0)] - 1e-8).abs() < 1e-24);
    assert!((r[(0, 1)] + 1e-8).abs() < 1e-24);
    // At 1e-4 (the series threshold) both branches agree to rounding.
    for angle in [1e-4 * (1.0 - 1e-12), 1e-4 * (1.0 + 1e-12)] {
        let r = So3::exp(&Vector3::new(0.0, 0.0, angle));
        assert!((r.log()[2] - angle).abs() < 1e-19, "{angle}");
        assert!((r.unit_quaternion().norm() - 1.0).abs() < 1e-15);
    }
}

#[test]
fn near_pi_log_is_accurate() {
    // acos-of-trace would lose ~8 digits here; the quaternion route does not.
    for axis in crate::common::edge_axes() {
        let phi = axis * (PI - 1e-6);
        let log = So3::exp(&phi).log();
        assert_close(log.as_slice(), phi.as_slice(), 1e-15, "π − 1e-6");
        // Through a rotation matrix too (Shepperd's branch for trace ≈ −1).
        let via_matrix = So3::try_from_matrix(&So3::exp(&phi).matrix())
            .unwrap()
            .log();
        assert_close(
            via_matrix.as_slice(),
            phi.as_slice(),
            1e-14,
            "π − 1e-6 via matrix",
        );
    }
}

#[test]
fn quaternion_constructors_validate() {
    let unit = Quaternion::new(0.5, 0.5, 0.5, 0.5);
    assert!(So3::try_from_quaternion(&unit).is_ok());
    let drift = unit * (1.0 + 5e-7);
    assert!(matches!(
        So3::try_from_quaternion(&drift),
        Err(pose_belief::PoseError::NonUnitQuaternion { .. })
    ));
    let r = So3::try_from_quaternion_within(&drift, pose_belief::FILE_QUATERNION_NORM_TOLERANCE)
        .unwrap();
    assert_close(
        &r.quaternion_wxyz(),
        &[0.5, 0.5, 0.5, 0.5],
        1e-15,
        "normalised drift",
    );
    assert!(
        So3::try_from_quaternion_within(
            &(unit * 1.01),
            pose_belief::FILE_QUATERNION_NORM_TOLERANCE
        )
        .is_err()
    );
    let nan = Quaternion::new(f64::NAN, 0.0, 0.0, 0.0);
    assert!(matches!(
        So3::try_from_quaternion(&nan),
        Err(pose_belief::PoseError::NonFinite { .. })
    ));
    assert!(So3::try_from_quaternion_normalizing(&nan).is_err());
    let r = So3::try_from_quaternion_normalizing(&(unit * 3.0)).unwrap();
    assert_close(
        &r.quaternion_wxyz(),
        &[0.5, 0.5, 0.5, 0.5],
        1e-15,
        "normalising",
    );
}

#[test]
fn matrix_constructors_validate() {
    let r = So3::exp(&Vector3::new(0.3, -0.4, 1.2)).matrix();
    assert!(So3::try_from_matrix(&r).is_ok());
    let sheared = r * Matrix3::new(1.0, 1e-7, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert!(So3::try_from_matrix(&sheared).is_err());
    let fixed =
        So3::try_from_matrix_within(&sheared, pose_belief::FILE_ROTATION_MATRIX_TOLERANCE).unwrap();
    assert_close(
        fixed.matrix().as_slice(),
        r.as_slice(),
        1e-7,
        "within tolerance",
    );
    let reflection = r * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
    assert!(So3::try_from_matrix(&reflection).is_err());
    assert!(So3::try_from_matrix_normalizing(&reflection).is_err());
    // Normalising: a scaled and sheared matrix projects to the nearest rotation.
    let projected = So3::try_from_matrix_normalizing(&(sheared * 2.0)).unwrap();
    assert_close(
        projected.matrix().as_slice(),
        r.as_slice(),
        1e-7,
        "SVD projection",
    );
    let mut nan = r;
    nan[(1, 1)] = f64::INFINITY;
    assert!(So3::try_from_matrix(&nan).is_err());
    // Homogeneous: bad bottom row and non-finite entries.
    let mut h = Se3::from_rotation(So3::exp(&Vector3::new(0.1, 0.2, 0.3))).to_homogeneous();
    assert!(Se3::try_from_homogeneous(&h).is_ok());
    h[(3, 3)] = 2.0;
    assert!(matches!(
        Se3::try_from_homogeneous(&h),
        Err(pose_belief::PoseError::NotHomogeneous { .. })
    ));
    h[(3, 3)] = f64::NAN;
    assert!(Se3::try_from_homogeneous(&h).is_err());
}

/// Each failure of `Se3::try_from_homogeneous` names what failed, in the words the
/// scene and Python errors quote: the first bad bottom-row entry, the worst entry of
/// RᵀR − I, a reflection, a non-finite entry anywhere (the rotation block included).
#[test]
fn homogeneous_errors_name_the_failure() {
    let good = Se3::from_rotation(So3::exp(&Vector3::new(0.1, 0.2, 0.3))).to_homogeneous();
    let message = |h: &pose_belief::Matrix4<f64>| match Se3::try_from_homogeneous(h) {
        Ok(_) => panic!("accepted {h}"),
        Err(e) => e.to_string(),
    };
    let mut h = good;
    h[(3, 1)] = 0.5;
    h[(3, 2)] = -0.25;
    assert!(
        message(&h).contains("entry (3, 1) is 0.5, expected 0"),
        "{}",
        message(&h)
    );
    let mut h = good;
    h[(3, 3)] = 1.0 + 1e-9;
    assert!(
        message(&h).contains("entry (3, 3) is 1.000000001, expected 1"),
        "{}",
        message(&h)
    );
    // A uniform scale of 1.01: every diagonal entry of RᵀR − I is 1.01² − 1 = 0.0201 (to
    // rounding); the first largest is reported.
    let mut h = good;
    for i in 0..3 {
        for j in 0..3 {
            h[(i, j)] *= 1.01;
        }
    }
    let text = message(&h);
    assert!(text.contains("of RᵀR − I is 2.00999999999"), "{text}");
    assert!(
        text.ends_with("e-2, more than the tolerance 1e-10"),
        "{text}"
    );
    assert!(
        text.starts_with("matrix is not a rotation: entry ("),
        "{text}"
    );
    // A reflection passes the Gram test and fails the determinant.
    let mut h = good;
    for j in 0..3 {
        h[(0, j)] = -h[(0, j)];
    }
    let text = message(&h);
    assert!(
        text.contains("determinant is -0.99999") && text.ends_with("(a reflection?)"),
        "{text}"
    );
    let mut h = good;
    h[(1, 2)] = f64::NAN;
    assert!(matches!(
        Se3::try_from_homogeneous(&h),
        Err(pose_belief::PoseError::NonFinite { .. })
    ));
}

#[test]
fn defaults_are_identity() {
    assert_eq!(Se3::default(), Se3::identity());
    assert_eq!(So3::default(), So3::identity());
}

#[test]
fn adjoint_block_layout() {
    // Ad = [[R, [t]× R], [0, R]] for ξ = [ρ; φ].
    let t = Se3::exp(&Vector6::new(1.0, 2.0, 3.0, 0.4, -0.5, 0.6));
    let ad = t.adjoint();
    let r = t.rotation_matrix();
    let tr = so3::hat(t.translation()) * r;
    for i in 0..3 {
        for j in 0..3 {
            assert_eq!(ad[(i, j)], r[(i, j)]);
            assert_eq!(ad[(i + 3, j + 3)], r[(i, j)]);
            assert_eq!(ad[(i + 3, j)], 0.0);
            assert!((ad[(i, j + 3)] - tr[(i, j)]).abs() < 1e-15);
        }
    }
}
