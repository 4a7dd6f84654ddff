//! Every analytic Jacobian against central differences on the manifold
//! (perturb through Exp, compare through Log, step 1e-6), the manif-style
//! first-order Taylor check, and inverse/identity relations, over the curated
//! edge cases and random tangents.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::f64::consts::PI;

use crate::common::{assert_close, edge_tangents};
use pose_belief::{Matrix3, Matrix6, Se3, So3, Vector3, Vector6};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// Finite-difference step: balances truncation (h²) and rounding (ε/h).
const STEP: f64 = 1e-6;
/// Relative tolerance for central differences with this step.
const FD_TOL: f64 = 1e-8;

fn unit6(k: usize) -> Vector6<f64> {
    let mut e = Vector6::zeros();
    e[k] = 1.0;
    e
}

/// Numerical right Jacobian of Exp: column k = Log(Exp(ξ)⁻¹ Exp(ξ ± h e_k)) / 2h.
fn numeric_right_jacobian(xi: &Vector6<f64>) -> Matrix6<f64> {
    let base_inv = Se3::exp(xi).inverse();
    Matrix6::from_fn(|r, c| {
        let plus = base_inv.compose(&Se3::exp(&(xi + unit6(c) * STEP))).log();
        let minus = base_inv.compose(&Se3::exp(&(xi - unit6(c) * STEP))).log();
        (plus[r] - minus[r]) / (2.0 * STEP)
    })
}

/// Numerical left Jacobian: column k = Log(Exp(ξ ± h e_k) Exp(ξ)⁻¹) / 2h.
fn numeric_left_jacobian(xi: &Vector6<f64>) -> Matrix6<f64> {
    let base_inv = Se3::exp(xi).inverse();
    Matrix6::from_fn(|r, c| {
        let plus = Se3::exp(&(xi + unit6(c) * STEP)).compose(&base_inv).log();
        let minus = Se3::exp(&(xi - unit6(c) * STEP)).compose(&base_inv).log();
        (plus[r] - minus[r]) / (2.0 * STEP)
    })
}

/// Numerical inverse right Jacobian: d Log(Exp(ξ) Exp(δ)) / dδ at 0.
fn numeric_right_jacobian_inverse(xi: &Vector6<f64>) -> Matrix6<f64> {
    let base = Se3::exp(xi);
    Matrix6::from_fn(|r, c| {
        let plus = base.compose(&Se3::exp(&(unit6(c) * STEP))).log();
        let minus = base.compose(&Se3::exp(&(unit6(c) * -STEP))).log();
        (plus[r] - minus[r]) / (2.0 * STEP)
    })
}

/// Numerical inverse left Jacobian: d Log(Exp(δ) Exp(ξ)) / dδ at 0.
fn numeric_left_jacobian_inverse(xi: &Vector6<f64>) -> Matrix6<f64> {
    let base = Se3::exp(xi);
    Matrix6::from_fn(|r, c| {
        let plus = Se3::exp(&(unit6(c) * STEP)).compose(&base).log();
        let minus = Se3::exp(&(unit6(c) * -STEP)).compose(&base).log();
        (plus[r] - minus[r]) / (2.0 * STEP)
    })
}

fn angle_of(xi: &Vector6<f64>) -> f64 {
    Vector3::new(xi[3], xi[4], xi[5]).norm()
}

fn check_all(xi: &Vector6<f64>) {
    let what = format!("{xi:?}");
    assert_close(
        Se3::right_jacobian(xi).as_slice(),
        numeric_right_jacobian(xi).as_slice(),
        FD_TOL,
        &format!("J_r at {what}"),
    );
    assert_close(
        Se3::left_jacobian(xi).as_slice(),
        numeric_left_jacobian(xi).as_slice(),
        FD_TOL,
        &format!("J_l at {what}"),
    );
    // Inverse Jacobians through Log: Log is discontinuous across θ = π, so
    // the central difference is only meaningful away from it.
    if angle_of(xi) < PI - 1e-3 {
        assert_close(
            Se3::right_jacobian_inverse(xi).as_slice(),
            numeric_right_jacobian_inverse(xi).as_slice(),
            FD_TOL,
            &format!("J_r⁻¹ at {what}"),
        );
        assert_close(
            Se3::left_jacobian_inverse(xi).as_slice(),
            numeric_left_jacobian_inverse(xi).as_slice(),
            FD_TOL,
            &format!("J_l⁻¹ at {what}"),
        );
    }
    // Inverses are inverses everywhere, including π.
    let id = Matrix6::identity();
    assert_close(
        (Se3::right_jacobian_inverse(xi) * Se3::right_jacobian(xi)).as_slice(),
        id.as_slice(),
        1e-12,
        &format!("J_r⁻¹ J_r at {what}"),
    );
    assert_close(
        (Se3::left_jacobian_inverse(xi) * Se3::left_jacobian(xi)).as_slice(),
        id.as_slice(),
        1e-12,
        &format!("J_l⁻¹ J_l at {what}"),
    );
    // J_l(ξ) = Ad(Exp ξ) J_r(ξ).
    assert_close(
        Se3::left_jacobian(xi).as_slice(),
        (Se3::exp(xi).adjoint() * Se3::right_jacobian(xi)).as_slice(),
        1e-12,
        &format!("J_l = Ad J_r at {what}"),
    );
}

#[test]
fn jacobians_at_edge_cases() {
    for xi in edge_tangents() {
        check_all(&xi);
    }
}

#[test]
fn so3_jacobians_at_edge_cases() {
    for xi in edge_tangents() {
        let phi = Vector3::new(xi[3], xi[4], xi[5]);
        // SO(3) right Jacobian vs central differences.
        let base_inv = So3::exp(&phi).inverse();
        let numeric = Matrix3::from_fn(|r, c| {
            let mut e = Vector3::zeros();
            e[c] = STEP;
            let plus = base_inv.compose(&So3::exp(&(phi + e))).log();
            let minus = base_inv.compose(&So3::exp(&(phi - e))).log();
            (plus[r] - minus[r]) / (2.0 * STEP)
        });
        assert_close(
            So3::right_jacobian(&phi).as_slice(),
            numeric.as_slice(),
            FD_TOL,
            &format!("so3 J_r at {phi:?}"),
        );
        // The SE(3) diagonal blocks are the SO(3) Jacobians.
        let j = Se3::left_jacobian(&xi);
        let jl = So3::left_jacobian(&phi);
        for r in 0..3 {
            for c in 0..3 {
                assert_eq!(j[(r, c)], jl[(r, c)]);
                assert_eq!(j[(r + 3, c + 3)], jl[(r, c)]);
                assert_eq!(j[(r + 3, c)], 0.0);
            }
        }
        let id = Matrix3::identity();
        assert_close(
            (So3::left_jacobian_inverse(&phi) * jl).as_slice(),
            id.as_slice(),
            1e-13,
            "so3 J_l⁻¹ J_l",
        );
        assert_close(
            (So3::right_jacobian_inverse(&phi) * So3::right_jacobian(&phi)).as_slice(),
            id.as_slice(),
            1e-13,
            "so3 J_r⁻¹ J_r",
        );
    }
}

/// manif-style first-order Taylor check: the residual of
/// `Exp(ξ + hδ) ≈ Exp(ξ) Exp(J_r h δ)` must shrink like h² (a wrong Jacobian
/// leaves an O(h) residual, shrinking only 10x per decade).
fn taylor_ratio(xi: &Vector6<f64>, delta: &Vector6<f64>, left: bool) -> f64 {
    let residual = |h: f64| {
        let exact = Se3::exp(&(xi + delta * h));
        let approx = if left {
            Se3::exp(&(Se3::left_jacobian(xi) * delta * h)).compose(&Se3::exp(xi))
        } else {
            Se3::exp(xi).compose(&Se3::exp(&(Se3::right_jacobian(xi) * delta * h)))
        };
        approx.inverse().compose(&exact).log().norm()
    };
    residual(1e-2) / residual(1e-3)
}

fn config() -> Config {
    Config {
        cases: 128,
        rng_seed: RngSeed::Fixed(0x7a_c0b1),
        failure_persistence: None,
        ..Config::default()
    }
}

fn tangent() -> impl Strategy<Value = Vector6<f64>> {
    (
        prop::array::uniform3(-2.0..2.0f64),
        prop::array::uniform3(-1.7..1.7f64),
    )
        .prop_map(|(rho, phi)| Vector6::new(rho[0], rho[1], rho[2], phi[0], phi[1], phi[2]))
}

fn direction() -> impl Strategy<Value = Vector6<f64>> {
    prop::array::uniform6(-1.0..1.0f64)
        .prop_map(Vector6::from)
        .prop_filter("non-zero", |d| d.norm() > 0.1)
        .prop_map(|d| d.normalize())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn jacobians_random(xi in tangent()) {
        prop_assume!(angle_of(&xi) < PI - 1e-2);
        check_all(&xi);
    }

    #[test]
    fn taylor_residual_is_second_order(xi in tangent(), delta in direction()) {
        prop_assume!(angle_of(&xi) < PI - 1e-2);
        let right = taylor_ratio(&xi, &delta, false);
        let left = taylor_ratio(&xi, &delta, true);
        // Quadratic: ~100 per decade. Linear (wrong Jacobian): ~10.
        prop_assert!(right > 50.0, "right ratio {}", right);
        prop_assert!(left > 50.0, "left ratio {}", left);
    }

    #[test]
    fn log_of_right_perturbation_uses_inverse_right_jacobian(xi in tangent(), delta in direction()) {
        // Log(Exp(ξ) Exp(hδ)) ≈ ξ + J_r⁻¹(ξ) hδ with O(h²) residual.
        prop_assume!(angle_of(&xi) < PI - 1e-2);
        let residual = |h: f64| {
            let lhs = Se3::exp(&xi).compose(&Se3::exp(&(delta * h))).log();
            (lhs - xi - Se3::right_jacobian_inverse(&xi) * delta * h).norm()
        };
        prop_assert!(residual(1e-2) / residual(1e-3) > 50.0);
    }
}

#[test]
fn wrong_jacobian_fails_the_taylor_check() {
    // The check is able to fail: with the identity in place of J_r the
    // residual is first order.
    let xi = Vector6::new(0.3, -0.2, 0.5, 0.4, 0.6, -0.3);
    let delta = Vector6::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0).normalize();
    let residual = |h: f64| {
        let exact = Se3::exp(&(xi + delta * h));
        let approx = Se3::exp(&xi).compose(&Se3::exp(&(delta * h)));
        approx.inverse().compose(&exact).log().norm()
    };
    let ratio = residual(1e-2) / residual(1e-3);
    assert!(ratio < 20.0, "ratio {ratio}");
}
