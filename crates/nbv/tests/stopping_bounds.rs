//! The Gaussian stopping bounds against seeded Monte Carlo, and the direction rule against
//! brute force.

use approx::assert_relative_eq;
use nalgebra::{Matrix6, Vector3, Vector6};
use nbv::stopping::stats::{chi_square_cdf, clopper_pearson_interval, wilson_interval};
use nbv::stopping::{
    BoundMethod, DirectionGroup, IntervalKind, MonteCarloSettings, SuccessRegion,
    gaussian_success_bounds, monte_carlo_success,
};
use pose_belief::{Se3, So3};
use rand::SeedableRng;
use rand::rngs::StdRng;

/// Monte Carlo samples per check: enough that a 99.9 % Wilson interval is about ±0.01 wide.
const SAMPLES: u64 = 20_000;
/// Two-sided level of the Monte Carlo intervals in these tests (a false failure has
/// probability 1e-3 per check, and every check is seeded so it either always passes or not).
const CONFIDENCE: f64 = 0.999;

fn mc(seed: u64, interval: IntervalKind) -> MonteCarloSettings {
    MonteCarloSettings {
        samples: SAMPLES,
        seed,
        confidence: CONFIDENCE,
        interval,
    }
}

/// A random SPD covariance with the project's typical scales (cm and tenths of a radian).
fn random_covariance(seed: u64) -> Matrix6<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    let a = Matrix6::from_fn(|_, _| nbv::simulate::standard_normal(&mut rng));
    let scale = Matrix6::from_diagonal(&Vector6::new(0.01, 0.02, 0.015, 0.05, 0.08, 0.1));
    scale * (a * a.transpose() / 6.0 + Matrix6::identity() * 0.2) * scale
}

#[test]
fn monte_carlo_contains_the_exact_chi_square_value_for_sigma_ellipsoids() {
    for (seed, radius_sq) in [(1u64, 3.0), (2, 6.0), (3, 12.0)] {
        let cov = random_covariance(seed);
        let info = cov.try_inverse().unwrap_or_else(Matrix6::identity);
        let region =
            SuccessRegion::try_ellipsoid(info / radius_sq).unwrap_or_else(|e| panic!("{e}"));
        let bounds = gaussian_success_bounds(&cov, &region).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(bounds.method, BoundMethod::ExactChiSquare);
        let exact = chi_square_cdf(radius_sq, 6);
        assert_relative_eq!(bounds.lower, exact, epsilon = 1e-8);
        assert_relative_eq!(bounds.upper, exact, epsilon = 1e-8);
        for kind in [IntervalKind::Wilson, IntervalKind::ClopperPearson] {
            let est = monte_carlo_success(&cov, &region, &mc(100 + seed, kind))
                .unwrap_or_else(|e| panic!("{e}"));
            assert!(
                est.interval.contains(exact),
                "seed {seed}: {kind:?} {:?} misses {exact}",
                est.interval
            );
        }
    }
}

#[test]
fn monte_carlo_lies_between_the_ellipsoid_sandwich_bounds() {
    let cov = random_covariance(7);
    let region = SuccessRegion::try_ellipsoid(Matrix6::from_diagonal(&Vector6::new(
        2500.0, 2500.0, 2500.0, 100.0, 100.0, 100.0,
    )))
    .unwrap_or_else(|e| panic!("{e}"));
    let b = gaussian_success_bounds(&cov, &region).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(b.method, BoundMethod::EigenSandwich);
    assert!(b.lower < b.upper);
    let est = monte_carlo_success(&cov, &region, &mc(8, IntervalKind::Wilson))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(est.interval.overlaps(&b.interval()), "{est:?} vs {b:?}");
    assert!(b.lower <= est.interval.upper && est.interval.lower <= b.upper);
}

#[test]
fn box_bounds_hold_and_sidak_beats_bonferroni_in_a_gripper_frame() {
    // Gripper 10 cm above the object, turned 90° about z; box: ±5 mm along the closing axis,
    // ±1 cm elsewhere, ±0.1 rad yaw, other rotations free.
    let t_object_gripper = Se3::from_parts(
        So3::exp(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)),
        Vector3::new(0.0, 0.0, 0.1),
    );
    let d_gripper_d_object = t_object_gripper.inverse().adjoint();
    let inf = f64::INFINITY;
    let region = SuccessRegion::try_box(
        d_gripper_d_object,
        Vector6::new(0.01, 0.005, 0.01, inf, inf, 0.1),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    for seed in [11u64, 12, 13] {
        let cov = random_covariance(seed);
        let b = gaussian_success_bounds(&cov, &region).unwrap_or_else(|e| panic!("{e}"));
        let bonf = b.bonferroni_lower.unwrap_or(f64::NAN);
        assert!(
            bonf <= b.lower + 1e-15,
            "Bonferroni {bonf} above Šidák/inscribed {}",
            b.lower
        );
        let est = monte_carlo_success(&cov, &region, &mc(seed + 50, IntervalKind::ClopperPearson))
            .unwrap_or_else(|e| panic!("{e}"));
        // Lower bound ≤ P ≤ upper bound: the interval for P must reach into [lower, upper].
        assert!(
            est.interval.upper >= b.lower && est.interval.lower <= b.upper,
            "seed {seed}: MC {:?} vs bounds {b:?}",
            est.interval
        );
    }
}

#[test]
fn sidak_is_exact_for_independent_axes() {
    // Diagonal covariance and an axis-aligned box: the axes are independent, Šidák's product
    // is the exact probability.
    let cov = Matrix6::from_diagonal(&Vector6::new(1e-4, 4e-4, 9e-4, 1e-2, 1e-2, 4e-2));
    let region = SuccessRegion::try_box(
        Matrix6::identity(),
        Vector6::new(0.015, 0.03, 0.03, 0.2, 0.15, 0.3),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let b = gaussian_success_bounds(&cov, &region).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(b.method, BoundMethod::Sidak);
    let est = monte_carlo_success(&cov, &region, &mc(21, IntervalKind::Wilson))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(est.interval.contains(b.lower), "{est:?} vs {b:?}");
}

#[test]
fn gripper_frame_box_is_exact_on_the_manifold() {
    // The claim behind SuccessRegion::Box: with T = T̄ Exp(ξ), the gripper's error
    // G⁻¹ Exp(−ξ) G equals Exp(−Ad(G⁻¹) ξ) exactly, not just to first order.
    let g = Se3::exp(&Vector6::new(0.05, -0.02, 0.12, 0.3, -0.2, 1.1));
    let mut rng = StdRng::seed_from_u64(5);
    for _ in 0..20 {
        let xi = Vector6::from_fn(|_, _| 0.3 * nbv::simulate::standard_normal(&mut rng));
        let err = g.inverse().compose(&Se3::exp(&(-xi))).compose(&g).log();
        let linear = -(g.inverse().adjoint() * xi);
        assert_relative_eq!(err.as_slice(), linear.as_slice(), epsilon = 1e-12);
    }
}

#[test]
fn direction_std_is_the_worst_unit_combination() {
    let cov = random_covariance(31);
    let dirs = vec![
        Vector6::x(),
        Vector6::y(),
        Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
    ];
    let group =
        DirectionGroup::try_new("xy-yaw", dirs.clone(), 1.0).unwrap_or_else(|e| panic!("{e}"));
    let worst = group.worst_std(&cov);
    // Brute force over random unit combinations: never above, and close to, the eigenvalue.
    let mut rng = StdRng::seed_from_u64(32);
    let mut best = 0.0f64;
    for _ in 0..20_000 {
        let a = Vector3::from_fn(|_, _| nbv::simulate::standard_normal(&mut rng)).normalize();
        let w = dirs[0] * a[0] + dirs[1] * a[1] + dirs[2] * a[2];
        let s = (w.transpose() * cov * w)[(0, 0)].sqrt();
        assert!(s <= worst * (1.0 + 1e-12));
        best = best.max(s);
    }
    assert_relative_eq!(best, worst, max_relative = 1e-3);
}

#[test]
fn gripper_axes_give_the_gripper_frame_standard_deviation() {
    let t_object_gripper = Se3::exp(&Vector6::new(0.0, 0.03, 0.1, 0.0, 0.4, 0.0));
    let ad = t_object_gripper.inverse().adjoint();
    let cov = random_covariance(41);
    let closing = DirectionGroup::gripper_axes("closing", &ad, &[Vector6::y()], 1.0)
        .unwrap_or_else(|e| panic!("{e}"));
    let s_gripper = ad * cov * ad.transpose();
    assert_relative_eq!(
        closing.worst_std(&cov),
        s_gripper[(1, 1)].sqrt(),
        max_relative = 1e-12
    );
}

#[test]
fn wilson_and_clopper_pearson_cover_at_their_level() {
    // Coverage check: for p = 0.9 and n = 200, the fraction of seeded binomial draws whose
    // 95 % interval covers p is at least 95 % minus 3 standard errors (Wilson is close to
    // nominal, Clopper–Pearson conservative).
    let (p, n, reps) = (0.9, 200u64, 400);
    let mut rng = StdRng::seed_from_u64(77);
    let (mut cover_w, mut cover_cp) = (0, 0);
    for _ in 0..reps {
        let k = (0..n)
            .filter(|_| {
                let u = (rand::Rng::next_u64(&mut rng) >> 11) as f64 / (1u64 << 53) as f64;
                u < p
            })
            .count() as u64;
        if wilson_interval(k, n, 0.95).is_ok_and(|ci| ci.contains(p)) {
            cover_w += 1;
        }
        if clopper_pearson_interval(k, n, 0.95).is_ok_and(|ci| ci.contains(p)) {
            cover_cp += 1;
        }
    }
    let se = (0.95f64 * 0.05 / f64::from(reps)).sqrt();
    let floor = 0.95 - 3.0 * se;
    assert!(
        f64::from(cover_w) / f64::from(reps) >= floor,
        "Wilson coverage {cover_w}/{reps}"
    );
    assert!(
        f64::from(cover_cp) / f64::from(reps) >= floor,
        "CP coverage {cover_cp}/{reps}"
    );
    assert!(
        cover_cp >= cover_w - 5,
        "Clopper–Pearson should not cover less than Wilson"
    );
}

#[test]
fn invalid_regions_are_rejected() {
    assert!(SuccessRegion::try_box(Matrix6::identity(), Vector6::repeat(f64::INFINITY)).is_err());
    assert!(
        SuccessRegion::try_box(
            Matrix6::identity(),
            Vector6::new(1.0, 0.0, 1.0, 1.0, 1.0, 1.0)
        )
        .is_err()
    );
    assert!(SuccessRegion::try_box(Matrix6::identity(), Vector6::repeat(f64::NAN)).is_err());
    assert!(SuccessRegion::try_ellipsoid(-Matrix6::identity()).is_err());
    let cov = Matrix6::identity() * f64::NAN;
    let region =
        SuccessRegion::try_ellipsoid(Matrix6::identity()).unwrap_or_else(|e| panic!("{e}"));
    assert!(gaussian_success_bounds(&cov, &region).is_err());
}

#[test]
fn pose_predicate_monte_carlo_agrees_with_the_tangent_box_bounds() {
    // The plan succeeds when the gripper planned at the mean lands inside a box in its own
    // frame, evaluated on sampled poses (no tangent shortcut): its MC interval must meet the
    // Gaussian [lower, upper] computed for the equivalent linear box.
    let cov = random_covariance(61);
    let belief = pose_belief::PoseGaussian::try_new(
        Se3::exp(&Vector6::new(0.3, 0.1, 0.5, 0.2, 0.0, 1.0)),
        cov,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let g = Se3::from_parts(
        So3::exp(&Vector3::new(0.0, 0.3, 0.0)),
        Vector3::new(0.0, 0.02, 0.08),
    );
    let half = Vector6::new(0.04, 0.04, 0.04, 0.2, 0.25, 0.3);
    let region =
        SuccessRegion::try_box(g.inverse().adjoint(), half).unwrap_or_else(|e| panic!("{e}"));
    let bounds = gaussian_success_bounds(&cov, &region).unwrap_or_else(|e| panic!("{e}"));
    let mean = *belief.mean();
    let est =
        nbv::stopping::monte_carlo_success_pose(&belief, &mc(62, IntervalKind::Wilson), |t| {
            let t_gripper_error = g.inverse().compose(&t.inverse()).compose(&mean).compose(&g);
            let e = t_gripper_error.log();
            (0..6).all(|i| e[i].abs() <= half[i])
        })
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        est.interval.upper >= bounds.lower && est.interval.lower <= bounds.upper,
        "MC {:?} vs bounds {bounds:?}",
        est.interval
    );
    assert!(
        bounds.lower > 0.3 && bounds.upper < 0.999,
        "test needs a non-trivial region: {bounds:?}"
    );
}
