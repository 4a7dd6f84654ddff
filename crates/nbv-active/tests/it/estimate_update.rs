//! The belief update: convergence, stationarity against finite differences of the negative
//! log posterior, consistency (NEES) over seeded trials, Huber, the Laplace adapter and the
//! OpenCV conversion.

use approx::assert_relative_eq;
use camera::{Camera, ObjectPoints, PinholeIntrinsics, ViewProjector};
use nalgebra::{Matrix6, Point3, Vector2, Vector3, Vector6};
use nbv_active::ActiveError;
use nbv_active::estimate::{
    PixelMeasurement, UpdateOutcome, UpdateSettings, laplace_belief, map_cost,
    t_world_object_from_opencv, update_belief, view_information,
};
use nbv_active::sensor::simulate_pixels;
use nbv_active::simulate::LoopScene;
use pose_belief::{PoseGaussian, Se3, So3};
use rand::SeedableRng;
use rand::rngs::StdRng;

/// The two-sided 99.9 % band of a χ²_k sum of NEES values: the 0.0005 and 0.9995
/// quantiles, from mpmath at 50 digits (`scripts/reference/nees_bands_mpmath.py`), not
/// from the crate's own quantile, so a bug there cannot widen the band unnoticed.
fn nees_band(k: usize) -> (f64, f64) {
    match k {
        1200 => (1_045.319_182_765_192_2, 1_367.780_850_768_842),
        1800 => (1_609.095_632_871_282_6, 2_004.005_530_267_551_2),
        _ => panic!("no reference band for k = {k}: add it with the script"),
    }
}

/// Central-difference step on the manifold.
const FD_STEP: f64 = 1e-6;

fn scene() -> LoopScene {
    LoopScene::standard().unwrap_or_else(|e| panic!("{e}"))
}

fn view(scene: &LoopScene, id: &str) -> Se3 {
    scene
        .candidates
        .iter()
        .find(|c| c.id == id)
        .map(|c| c.t_world_camera)
        .unwrap_or_else(|| panic!("no view {id}"))
}

fn draw_truth(prior: &PoseGaussian, rng: &mut StdRng) -> Se3 {
    let xi = pose_belief::sampling::tangent_sample(prior.cholesky_lower(), rng);
    prior.mean().compose(&Se3::exp(&xi))
}

#[test]
fn noise_free_pixels_and_a_weak_prior_recover_the_truth_in_few_iterations() {
    let s = scene();
    let t_wc = view(&s, "near-high-1");
    let truth = Se3::exp(&Vector6::new(0.015, -0.01, 0.008, 0.05, -0.08, 0.12));
    let mut rng = StdRng::seed_from_u64(1);
    let z = simulate_pixels(&s.camera, &t_wc, &truth, &s.points, 0.0, &mut rng)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(z.len() >= 8, "view sees {} points", z.len());
    let weak = PoseGaussian::try_new(*s.prior.mean(), s.prior.covariance() * 100.0)
        .unwrap_or_else(|e| panic!("{e}"));
    let out = update_belief(
        &weak,
        &s.camera,
        &t_wc,
        &s.points,
        &z,
        &UpdateSettings::new(1.0),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.outcome, UpdateOutcome::Converged);
    assert!(out.iterations <= 8, "took {} iterations", out.iterations);
    let err = truth.inverse().compose(out.posterior.mean()).log();
    // The prior still pulls a little; with σ_prior = 20 cm the bias is far below 0.1 mm.
    assert!(err.norm() < 1e-4, "error {err}");
}

#[test]
fn the_solution_is_a_stationary_point_and_its_information_matches_the_fd_hessian() {
    let s = scene();
    let t_wc = view(&s, "near-low-2");
    let mut rng = StdRng::seed_from_u64(2);
    let truth = draw_truth(&s.prior, &mut rng);
    let z = simulate_pixels(&s.camera, &t_wc, &truth, &s.points, s.sigma_px, &mut rng)
        .unwrap_or_else(|e| panic!("{e}"));
    let settings = UpdateSettings::new(s.sigma_px);
    let out = update_belief(&s.prior, &s.camera, &t_wc, &s.points, &z, &settings)
        .unwrap_or_else(|e| panic!("{e}"));
    let t_hat = *out.posterior.mean();
    let cost = |delta: &Vector6<f64>| {
        map_cost(
            &s.prior,
            &s.camera,
            &t_wc,
            &s.points,
            &z,
            &settings,
            &t_hat.compose(&Se3::exp(delta)),
        )
        .unwrap_or_else(|e| panic!("{e}"))
    };
    let c0 = cost(&Vector6::zeros());
    // Gradient by central differences on the manifold: zero at the MAP.
    let info = out.posterior.information();
    for i in 0..6 {
        let mut d = Vector6::zeros();
        d[i] = FD_STEP;
        let grad = (cost(&d) - cost(&(-d))) / (2.0 * FD_STEP);
        // Scale: a gradient entry is negligible against √(A_ii) (the cost's curvature
        // times one standard deviation).
        assert!(
            grad.abs() < 1e-4 * info[(i, i)].sqrt(),
            "grad[{i}] = {grad}"
        );
    }
    // Hessian by central differences with a larger step (second differences need it).
    let h = 1e-4;
    for i in 0..6 {
        for j in 0..6 {
            let (mut di, mut dj) = (Vector6::zeros(), Vector6::zeros());
            di[i] = h;
            dj[j] = h;
            let fd = (cost(&(di + dj)) - cost(&(di - dj)) - cost(&(dj - di)) + cost(&(-di - dj)))
                / (4.0 * h * h);
            // Gauss–Newton drops second derivatives of the residuals, which are weighted by
            // residuals of order σ: a few per cent of the diagonal.
            let scale = (info[(i, i)] * info[(j, j)]).sqrt();
            assert!(
                (fd - info[(i, j)]).abs() < 0.03 * scale,
                "H[{i},{j}]: fd {fd} vs GN {}",
                info[(i, j)]
            );
        }
    }
    assert!(c0.is_finite());
}

#[test]
fn nees_of_the_update_is_chi_square_over_seeded_trials() {
    // Truth drawn from the prior, one view, fresh noise: Σ NEES over n trials is χ²(6n)
    // if the update is consistent. Two-sided 99.9 % acceptance.
    let s = scene();
    let t_wc = view(&s, "far-high-3");
    let n = 200;
    let mut rng = StdRng::seed_from_u64(3);
    let mut total = 0.0;
    for _ in 0..n {
        let truth = draw_truth(&s.prior, &mut rng);
        let z = simulate_pixels(&s.camera, &t_wc, &truth, &s.points, s.sigma_px, &mut rng)
            .unwrap_or_else(|e| panic!("{e}"));
        let out = update_belief(
            &s.prior,
            &s.camera,
            &t_wc,
            &s.points,
            &z,
            &UpdateSettings::new(s.sigma_px),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        total += out.posterior.mahalanobis_squared(&truth);
    }
    let (lo, hi) = nees_band(6 * n);
    assert!(
        lo <= total && total <= hi,
        "ΣNEES {total} outside [{lo}, {hi}]"
    );
}

#[test]
fn laplace_covariance_matches_the_spread_of_weak_prior_estimates() {
    // With a negligible prior the MAP is the least-squares (PnP-like) estimate; its spread
    // over noise draws at a fixed truth is σ²(HᵀH)⁻¹ at the truth. Checked through the NEES
    // of the estimates under the Laplace belief: Σ NEES ~ χ²(6n).
    let s = scene();
    let t_wc = view(&s, "near-high-5");
    let truth = Se3::exp(&Vector6::new(0.01, 0.0, -0.005, 0.02, 0.0, -0.05));
    let laplace = laplace_belief(&s.camera, &t_wc, &truth, &s.points, s.sigma_px)
        .unwrap_or_else(|e| panic!("{e}"));
    let weak =
        PoseGaussian::try_new(truth, s.prior.covariance() * 1e4).unwrap_or_else(|e| panic!("{e}"));
    let n = 200;
    let mut rng = StdRng::seed_from_u64(4);
    let mut total = 0.0;
    for _ in 0..n {
        let z = simulate_pixels(&s.camera, &t_wc, &truth, &s.points, s.sigma_px, &mut rng)
            .unwrap_or_else(|e| panic!("{e}"));
        let out = update_belief(
            &weak,
            &s.camera,
            &t_wc,
            &s.points,
            &z,
            &UpdateSettings::new(s.sigma_px),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        total += laplace.mahalanobis_squared(out.posterior.mean());
    }
    let (lo, hi) = nees_band(6 * n);
    assert!(
        lo <= total && total <= hi,
        "ΣNEES {total} outside [{lo}, {hi}]"
    );
    // And the Laplace information is the view's Fisher information.
    let (j, _) = view_information(&s.camera, &t_wc, &truth, &s.points, s.sigma_px)
        .unwrap_or_else(|e| panic!("{e}"));
    let info = laplace.information();
    assert_relative_eq!(
        info.as_slice(),
        j.as_slice(),
        max_relative = 1e-8,
        epsilon = 1e-6
    );
}

#[test]
fn huber_resists_an_outlier_and_equals_least_squares_without_one() {
    let s = scene();
    let t_wc = view(&s, "near-high-1");
    let truth = Se3::exp(&Vector6::new(0.01, 0.005, 0.0, 0.0, 0.03, 0.0));
    let mut rng = StdRng::seed_from_u64(6);
    let clean = simulate_pixels(&s.camera, &t_wc, &truth, &s.points, s.sigma_px, &mut rng)
        .unwrap_or_else(|e| panic!("{e}"));
    let ls = UpdateSettings::new(s.sigma_px);
    let hub = UpdateSettings::new(s.sigma_px).with_huber_px(1e6);
    let a = update_belief(&s.prior, &s.camera, &t_wc, &s.points, &clean, &ls)
        .unwrap_or_else(|e| panic!("{e}"));
    let b = update_belief(&s.prior, &s.camera, &t_wc, &s.points, &clean, &hub)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_relative_eq!(
        a.posterior.mean().log().as_slice(),
        b.posterior.mean().log().as_slice(),
        epsilon = 1e-12
    );
    let mut dirty = clean.clone();
    dirty[0].uv += Vector2::new(60.0, -45.0);
    let robust = UpdateSettings::new(s.sigma_px).with_huber_px(3.0);
    let e_ls = update_belief(&s.prior, &s.camera, &t_wc, &s.points, &dirty, &ls)
        .map(|o| truth.inverse().compose(o.posterior.mean()).log().norm())
        .unwrap_or_else(|e| panic!("{e}"));
    let e_hub = update_belief(&s.prior, &s.camera, &t_wc, &s.points, &dirty, &robust)
        .map(|o| truth.inverse().compose(o.posterior.mean()).log().norm())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        e_hub < 0.5 * e_ls,
        "Huber error {e_hub} vs least squares {e_ls}"
    );
}

#[test]
fn bad_inputs_give_clear_errors() {
    let s = scene();
    let t_wc = view(&s, "ring-0");
    let settings = UpdateSettings::new(1.0);
    let r = update_belief(&s.prior, &s.camera, &t_wc, &s.points, &[], &settings);
    assert!(matches!(r, Err(ActiveError::NothingSeen)));
    let bad_index = [PixelMeasurement {
        point_index: 999,
        uv: Vector2::new(1.0, 1.0),
    }];
    let r = update_belief(&s.prior, &s.camera, &t_wc, &s.points, &bad_index, &settings);
    assert!(matches!(
        r,
        Err(ActiveError::PointIndexOutOfRange {
            point_index: 999,
            ..
        })
    ));
    let nan = [PixelMeasurement {
        point_index: 0,
        uv: Vector2::new(f64::NAN, 1.0),
    }];
    let r = update_belief(&s.prior, &s.camera, &t_wc, &s.points, &nan, &settings);
    assert!(matches!(
        r,
        Err(ActiveError::NonFiniteMeasurement { measurement: 0 })
    ));
    let r = update_belief(
        &s.prior,
        &s.camera,
        &t_wc,
        &s.points,
        &nan,
        &UpdateSettings::new(0.0),
    );
    assert!(matches!(
        r,
        Err(ActiveError::InvalidThreshold {
            field: "sigma_px",
            ..
        })
    ));
    // A view that sees one point cannot determine six degrees of freedom without a prior.
    let one =
        camera::ObjectPoints::try_new(&[Point3::origin()], None).unwrap_or_else(|e| panic!("{e}"));
    let r = laplace_belief(&s.camera, &t_wc, &Se3::identity(), &one, 1.0);
    assert!(
        matches!(r, Err(ActiveError::DegenerateView { points_seen: 1 })),
        "{r:?}"
    );
}

#[test]
fn opencv_rvec_tvec_maps_points_like_opencv() {
    // p_c = R(rvec) p_o + tvec, and p_w = T_wc p_c.
    let rvec = [0.3, -0.2, 0.5];
    let tvec = [0.05, -0.02, 0.7];
    let t_wc = Se3::exp(&Vector6::new(0.1, 0.2, 0.3, 0.0, 0.5, 0.1));
    let t_wo = t_world_object_from_opencv(rvec, tvec, &t_wc).unwrap_or_else(|e| panic!("{e}"));
    let r = So3::exp(&Vector3::from(rvec)).matrix();
    let p_o = Point3::new(0.02, 0.04, -0.01);
    let p_c = Point3::from(r * p_o.coords + Vector3::from(tvec));
    assert_relative_eq!(
        t_wo.transform_point(&p_o).coords.as_slice(),
        t_wc.transform_point(&p_c).coords.as_slice(),
        epsilon = 1e-14
    );
    // Rodrigues: the rotation angle is |rvec|.
    let angle = Vector3::from(rvec).norm();
    let t_co = t_wc.inverse().compose(&t_wo);
    assert_relative_eq!(t_co.rotation().angle(), angle, epsilon = 1e-12);
    assert!(t_world_object_from_opencv([f64::NAN, 0.0, 0.0], tvec, &t_wc).is_err());
}

#[test]
fn posterior_covariance_is_in_the_tangent_at_the_new_mean() {
    // Large prior offset: the prior factor's Jacobian J_r⁻¹(e) is far from I. The reported
    // information must equal J_r⁻ᵀ Σ₀⁻¹ J_r⁻¹ + J(T̂) at the new mean.
    let s = scene();
    let t_wc = view(&s, "near-low-0");
    let truth = Se3::exp(&Vector6::new(0.04, -0.03, 0.02, 0.2, -0.15, 0.25));
    let mut rng = StdRng::seed_from_u64(9);
    let z = simulate_pixels(&s.camera, &t_wc, &truth, &s.points, s.sigma_px, &mut rng)
        .unwrap_or_else(|e| panic!("{e}"));
    let out = update_belief(
        &s.prior,
        &s.camera,
        &t_wc,
        &s.points,
        &z,
        &UpdateSettings::new(s.sigma_px),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let t_hat = *out.posterior.mean();
    let e = s.prior.tangent_of(&t_hat);
    let jr_inv = Se3::right_jacobian_inverse(&e);
    let (j, _) = view_information(&s.camera, &t_wc, &t_hat, &s.points, s.sigma_px)
        .unwrap_or_else(|e| panic!("{e}"));
    // view_information counts only points visible at T̂; here all measured points are.
    let expected: Matrix6<f64> = jr_inv.transpose() * s.prior.information() * jr_inv + j;
    let got = out.posterior.information();
    assert_relative_eq!(
        got.as_slice(),
        expected.as_slice(),
        max_relative = 1e-6,
        epsilon = 1e-3
    );
    assert!(
        (jr_inv - Matrix6::identity()).amax() > 0.05,
        "test needs a large prior offset"
    );
}

/// A frontal camera at the world origin and a planar target 1 m ahead with one extra point
/// 0.9 m in front of the target (0.1 m from the camera at the truth).
fn near_point_scene() -> (
    camera::Camera,
    camera::ObjectPoints,
    Se3,
    Vec<PixelMeasurement>,
) {
    let camera = camera::Camera::pinhole(
        camera::PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)
            .unwrap_or_else(|e| panic!("{e}")),
        0.05,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let pts: Vec<Point3<f64>> = [
        (-0.1, -0.1, 0.0),
        (0.1, -0.1, 0.0),
        (0.1, 0.1, 0.02),
        (-0.1, 0.1, 0.0),
        (0.0, 0.05, 0.05),
        (0.01, 0.0, -0.9),
    ]
    .iter()
    .map(|&(x, y, z)| Point3::new(x, y, z))
    .collect();
    let points = camera::ObjectPoints::try_new(&pts, None).unwrap_or_else(|e| panic!("{e}"));
    let truth = Se3::from_translation(Vector3::new(0.0, 0.0, 1.0));
    let view = camera::ViewProjector::try_new(&camera, &Se3::identity(), &truth)
        .unwrap_or_else(|e| panic!("{e}"));
    let z = pts
        .iter()
        .enumerate()
        .map(|(i, p)| PixelMeasurement {
            point_index: i,
            uv: view
                .project(p, None)
                .uv
                .unwrap_or_else(|| panic!("point {i} not seen at the truth")),
        })
        .collect();
    (camera, points, truth, z)
}

#[test]
fn a_point_behind_the_near_plane_at_the_prior_mean_is_dropped_then_rejoins() {
    let (camera, points, truth, z) = near_point_scene();
    // Prior mean 10 cm short: the extra point sits at depth 0.0 m, behind the 0.05 m near
    // plane, so the first iterate cannot project it.
    let mean = Se3::from_translation(Vector3::new(0.0, 0.0, 0.9));
    let prior = PoseGaussian::try_new(
        mean,
        Matrix6::from_diagonal(&Vector6::new(0.01, 0.01, 0.01, 0.04, 0.04, 0.04)),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let p_far = points.point(5).unwrap_or_else(|| panic!("no point 5"));
    assert!(mean.transform_point(&p_far).z < 0.05);
    let settings = UpdateSettings::new(0.5);
    let out = update_belief(&prior, &camera, &Se3::identity(), &points, &z, &settings)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.points_dropped_initial, 1);
    assert_eq!(out.points_dropped, 0);
    assert_eq!(out.measurements_used, 6);
    assert_eq!(out.outcome, UpdateOutcome::Converged);
    // Noise-free pixels and a prior of σ = 0.1 m: the MAP is within 0.1 mm of the truth.
    let err = truth.inverse().compose(out.posterior.mean()).log();
    assert!(err.norm() < 1e-4, "error {err}");
    // The solution is a stationary point of the full objective (all six points): central
    // differences of the cost along each tangent axis vanish relative to the curvature.
    let info = out.posterior.information();
    for i in 0..6 {
        let mut d = Vector6::zeros();
        d[i] = FD_STEP;
        let c = |sign: f64| {
            map_cost(
                &prior,
                &camera,
                &Se3::identity(),
                &points,
                &z,
                &settings,
                &out.posterior.mean().compose(&Se3::exp(&(d * sign))),
            )
            .unwrap_or_else(|e| panic!("{e}"))
        };
        let grad = (c(1.0) - c(-1.0)) / (2.0 * FD_STEP);
        assert!(
            grad.abs() < 1e-4 * info[(i, i)].sqrt(),
            "grad[{i}] = {grad}"
        );
    }
    // The cost itself is undefined where a point cannot be projected, and says which.
    let r = map_cost(
        &prior,
        &camera,
        &Se3::identity(),
        &points,
        &z,
        &settings,
        &mean,
    );
    assert!(
        matches!(
            r,
            Err(ActiveError::PointNotProjectable {
                measurement: 5,
                point_index: 5
            })
        ),
        "{r:?}"
    );
}

#[test]
fn a_point_that_never_projects_is_left_out_of_the_posterior() {
    let (camera, points, _truth, mut z) = near_point_scene();
    // Claim the extra point was seen, but put the object where it stays behind the camera:
    // 0.85 m ahead with a tight prior, so every iterate has the point at depth < 0.
    let mean = Se3::from_translation(Vector3::new(0.0, 0.0, 0.85));
    let prior =
        PoseGaussian::try_new(mean, Matrix6::identity() * 1e-6).unwrap_or_else(|e| panic!("{e}"));
    z[5].uv = Vector2::new(321.0, 239.0);
    let settings = UpdateSettings::new(0.5);
    let with = update_belief(&prior, &camera, &Se3::identity(), &points, &z, &settings)
        .unwrap_or_else(|e| panic!("{e}"));
    let without = update_belief(
        &prior,
        &camera,
        &Se3::identity(),
        &points,
        &z[..5],
        &settings,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(with.points_dropped_initial, 1);
    assert_eq!(with.points_dropped, 1);
    assert_eq!(with.measurements_used, 5);
    assert_eq!(without.points_dropped, 0);
    // Same objective at every iterate, so bit-identical results.
    assert_eq!(with.posterior, without.posterior);
    assert_eq!(with.rms_residual_px, without.rms_residual_px);
}

#[test]
fn no_projectable_point_at_the_prior_mean_is_an_error() {
    let (camera, points, _truth, z) = near_point_scene();
    // The object 2 m behind the camera: nothing projects.
    let prior = PoseGaussian::try_new(
        Se3::from_translation(Vector3::new(0.0, 0.0, -2.0)),
        Matrix6::identity() * 1e-4,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let r = update_belief(
        &prior,
        &camera,
        &Se3::identity(),
        &points,
        &z,
        &UpdateSettings::new(1.0),
    );
    assert!(
        matches!(
            r,
            Err(ActiveError::NoProjectableMeasurements { measurements: 6 })
        ),
        "{r:?}"
    );
    let msg = r.map(|_| ()).unwrap_err().to_string();
    assert!(msg.contains("none of the 6 measured points"), "{msg}");
}

#[test]
fn huber_below_its_threshold_is_least_squares_exactly() {
    let s = scene();
    let t_wc = view(&s, "near-high-1");
    let truth = Se3::exp(&Vector6::new(0.01, 0.005, 0.0, 0.0, 0.03, 0.0));
    let mut rng = StdRng::seed_from_u64(16);
    let z = simulate_pixels(&s.camera, &t_wc, &truth, &s.points, s.sigma_px, &mut rng)
        .unwrap_or_else(|e| panic!("{e}"));
    let ls = update_belief(
        &s.prior,
        &s.camera,
        &t_wc,
        &s.points,
        &z,
        &UpdateSettings::new(s.sigma_px),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    // A threshold above every residual at every iterate: every weight is 1 and the loss is
    // the square, so the whole computation, covariance included, is the same bit for bit.
    let hub = update_belief(
        &s.prior,
        &s.camera,
        &t_wc,
        &s.points,
        &z,
        &UpdateSettings::new(s.sigma_px).with_huber_px(1e6),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(ls.posterior, hub.posterior);
    assert_eq!(ls.iterations, hub.iterations);
}

#[test]
fn huber_information_weights_an_outlier_by_threshold_over_residual() {
    let s = scene();
    let t_wc = view(&s, "near-high-1");
    let truth = Se3::exp(&Vector6::new(0.01, 0.005, 0.0, 0.0, 0.03, 0.0));
    let mut rng = StdRng::seed_from_u64(6);
    let mut z = simulate_pixels(&s.camera, &t_wc, &truth, &s.points, s.sigma_px, &mut rng)
        .unwrap_or_else(|e| panic!("{e}"));
    z[0].uv += Vector2::new(60.0, -45.0);
    let kappa_px = 3.0;
    let out = update_belief(
        &s.prior,
        &s.camera,
        &t_wc,
        &s.points,
        &z,
        &UpdateSettings::new(s.sigma_px).with_huber_px(kappa_px),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    // Rebuild A at the solution from its definition (derivation, section 2):
    // J_r⁻ᵀ Σ₀⁻¹ J_r⁻¹ + Σ_i w_i H_iᵀ H_i / σ², with w_i = min(1, κ / |r_i|).
    let mean = *out.posterior.mean();
    let e = s.prior.tangent_of(&mean);
    let jinv = Se3::right_jacobian_inverse(&e);
    let prior_term = jinv.transpose() * s.prior.information() * jinv;
    let proj =
        camera::ViewProjector::try_new(&s.camera, &t_wc, &mean).unwrap_or_else(|e| panic!("{e}"));
    let inv_var = 1.0 / (s.sigma_px * s.sigma_px);
    let mut a = prior_term;
    let mut a_unit_weights = prior_term;
    let mut outlier_weight = f64::NAN;
    for (i, m) in z.iter().enumerate() {
        let p = s
            .points
            .point(m.point_index)
            .unwrap_or_else(|| panic!("point"));
        let jac = proj.jacobians(&p).unwrap_or_else(|| panic!("point {i}"));
        let r_px = (jac.uv - m.uv).norm();
        let w = if r_px > kappa_px {
            kappa_px / r_px
        } else {
            1.0
        };
        assert_eq!(w, nbv_active::estimate::huber_weight(r_px, Some(kappa_px)));
        if i == 0 {
            // The outlier stays far beyond the threshold at the solution.
            assert!(r_px > 10.0 * kappa_px, "outlier residual {r_px}");
            outlier_weight = w;
        } else {
            assert!(r_px < kappa_px, "inlier {i} residual {r_px}");
        }
        let hth = jac.d_uv_d_xi_object.transpose() * jac.d_uv_d_xi_object * inv_var;
        a += hth * w;
        a_unit_weights += hth;
    }
    assert!(outlier_weight < 0.1);
    let reported = out.posterior.information();
    let scale = reported.amax();
    assert_relative_eq!(
        reported.as_slice(),
        a.as_slice(),
        epsilon = 1e-9 * scale,
        max_relative = 1e-8
    );
    // Counting the outlier at full weight would be visibly different.
    assert!((a_unit_weights - reported).amax() > 1e-3 * scale);
}

#[test]
fn huber_with_a_small_threshold_on_gaussian_pixels_errs_on_the_conservative_side() {
    // With κ = σ about 60 % of genuine Gaussian residual norms exceed κ and are weighted
    // κ/|r| in the information, while the estimate itself is nearly as good as least
    // squares: the reported covariance is larger than least squares' and the NEES lower
    // (the conservative side; derivation, section 2.1). Paired over the same seeded trials
    // (measured: mean NEES 6.44 least squares, 5.99 Huber, paired standard error 0.074).
    let s = scene();
    let t_wc = view(&s, "far-high-3");
    let weak = PoseGaussian::try_new(*s.prior.mean(), s.prior.covariance() * 4.0)
        .unwrap_or_else(|e| panic!("{e}"));
    let n = 300;
    let mut rng = StdRng::seed_from_u64(3);
    let (mut sum_ls, mut diffs) = (0.0, Vec::with_capacity(n));
    for _ in 0..n {
        let truth = draw_truth(&weak, &mut rng);
        let z = simulate_pixels(&s.camera, &t_wc, &truth, &s.points, s.sigma_px, &mut rng)
            .unwrap_or_else(|e| panic!("{e}"));
        let nees = |settings: UpdateSettings| {
            update_belief(&weak, &s.camera, &t_wc, &s.points, &z, &settings)
                .unwrap_or_else(|e| panic!("{e}"))
                .posterior
                .mahalanobis_squared(&truth)
        };
        let ls = nees(UpdateSettings::new(s.sigma_px));
        let hub = nees(UpdateSettings::new(s.sigma_px).with_huber_px(s.sigma_px));
        sum_ls += ls;
        diffs.push(hub - ls);
    }
    let nf = n as f64;
    let mean_diff = diffs.iter().sum::<f64>() / nf;
    let sd_diff = (diffs.iter().map(|d| (d - mean_diff).powi(2)).sum::<f64>() / (nf - 1.0)).sqrt();
    // Least squares is consistent (99.9 % two-sided band) ...
    let (lo, hi) = nees_band(6 * n);
    assert!(lo <= sum_ls && sum_ls <= hi, "least squares ΣNEES {sum_ls}");
    // ... and the small-threshold Huber NEES is lower, by more than 5 standard errors of
    // the paired difference.
    assert!(
        mean_diff < -5.0 * sd_diff / nf.sqrt(),
        "mean NEES difference {mean_diff} (sd {sd_diff})"
    );
}

/// A measured point sits 1 nm in front of the near plane, and the other points pull the
/// object 1 cm towards the camera: every step along the Gauss–Newton direction, down to
/// 2⁻¹² of it (2.4 µm), pushes that point behind the plane, so none is accepted. The update
/// must say so (it used to report this case as converged) and keep the prior mean.
#[test]
fn a_step_that_no_halving_can_accept_is_reported_as_no_descent() {
    let near_m = 0.05;
    let camera = Camera::pinhole(
        PinholeIntrinsics::try_new(600.0, 600.0, 320.0, 240.0, 640, 480)
            .unwrap_or_else(|e| panic!("{e}")),
        near_m,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let depth_m = 1.0;
    let mut pts: Vec<Point3<f64>> = [
        (-0.1, -0.1, 0.0),
        (0.1, -0.1, 0.02),
        (0.1, 0.1, -0.03),
        (-0.1, 0.1, 0.0),
        (0.05, 0.0, 0.04),
    ]
    .iter()
    .map(|&(x, y, z)| Point3::new(x, y, z))
    .collect();
    // On the optical axis, 1 nm deeper than the near plane at the prior mean.
    pts.push(Point3::new(0.0, 0.0, near_m + 1e-9 - depth_m));
    let points = ObjectPoints::try_new(&pts, None).unwrap_or_else(|e| panic!("{e}"));
    let prior_mean = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, depth_m));
    let truth = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, depth_m - 0.01));
    let pixel = |t: &Se3, p: &Point3<f64>| {
        ViewProjector::try_new(&camera, &Se3::identity(), t)
            .unwrap_or_else(|e| panic!("{e}"))
            .project(p, None)
            .uv
            .unwrap_or_else(|| panic!("point {p} not projectable"))
    };
    let mut z: Vec<PixelMeasurement> = pts[..5]
        .iter()
        .enumerate()
        .map(|(i, p)| PixelMeasurement {
            point_index: i,
            uv: pixel(&truth, p),
        })
        .collect();
    z.push(PixelMeasurement {
        point_index: 5,
        uv: pixel(&prior_mean, &pts[5]),
    });
    let prior = PoseGaussian::try_new(prior_mean, Matrix6::identity() * 1e-2)
        .unwrap_or_else(|e| panic!("{e}"));
    let out = update_belief(
        &prior,
        &camera,
        &Se3::identity(),
        &points,
        &z,
        &UpdateSettings::new(0.5),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.outcome, UpdateOutcome::NoDescent);
    assert_eq!(out.iterations, 1);
    assert_eq!(out.points_dropped, 0);
    assert_eq!(out.posterior.mean(), &prior_mean);
    // Without the point at the plane the same pixels converge to the truth.
    let points5 = ObjectPoints::try_new(&pts[..5], None).unwrap_or_else(|e| panic!("{e}"));
    let out = update_belief(
        &prior,
        &camera,
        &Se3::identity(),
        &points5,
        &z[..5],
        &UpdateSettings::new(0.5),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.outcome, UpdateOutcome::Converged);
    let err = truth.inverse().compose(out.posterior.mean()).log();
    assert!(err.norm() < 1e-4, "error {err}");
}
