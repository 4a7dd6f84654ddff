//! The Gaussian stopping bounds against seeded Monte Carlo, and the direction rule against
//! brute force.

use approx::assert_relative_eq;
use nalgebra::{Matrix6, Vector3, Vector6};
use nbv_active::stopping::stats::{chi_square_cdf, clopper_pearson_interval, wilson_interval};
use nbv_active::stopping::{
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
    let a = Matrix6::from_fn(|_, _| pose_belief::sampling::standard_normal(&mut rng));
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
        let xi = Vector6::from_fn(|_, _| 0.3 * pose_belief::sampling::standard_normal(&mut rng));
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
        let a =
            Vector3::from_fn(|_, _| pose_belief::sampling::standard_normal(&mut rng)).normalize();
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
    let est = nbv_active::stopping::monte_carlo_success_pose(
        &belief,
        &mc(62, IntervalKind::Wilson),
        |t| {
            let t_gripper_error = g.inverse().compose(&t.inverse()).compose(&mean).compose(&g);
            let e = t_gripper_error.log();
            (0..6).all(|i| e[i].abs() <= half[i])
        },
    )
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

#[test]
fn command_line_gripper_box_agrees_with_monte_carlo_in_the_gripper_frame() {
    // The rule `nbv simulate --gripper ... --stop psucc:...` builds, checked against a Monte
    // Carlo that maps every belief sample into the gripper frame explicitly: the gripper is
    // planned at T̄·T_og, the object is really at T, and the grasp error is
    // (T·T_og)⁻¹·(T̄·T_og), whose Log must lie in the box.
    let t_og = nbv_scene::rules::parse_gripper_pose("0.01,-0.02,0.09,0.9659258,0,0.2588190,0")
        .unwrap_or_else(|e| panic!("{e}"));
    let half = [0.006, 0.005, 0.008, 0.05, 0.06, 0.04];
    let spec = format!(
        "psucc:0.9:{}",
        half.iter()
            .map(|h| h.to_string())
            .collect::<Vec<_>>()
            .join(",")
    );
    let rule = nbv_scene::rules::parse_stop_in_gripper(&spec, Some(&t_og))
        .unwrap_or_else(|e| panic!("{e}"));
    let nbv_active::stopping::StoppingRule::SuccessProbability(rule) = rule else {
        panic!("not a psucc rule: {rule:?}")
    };
    let cov = random_covariance(71) * 0.05;
    let belief = pose_belief::PoseGaussian::try_new(
        Se3::exp(&Vector6::new(0.2, -0.1, 0.6, 0.1, 0.4, -0.3)),
        cov,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let bounds = gaussian_success_bounds(&cov, &rule.region).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        bounds.lower > 0.2 && bounds.upper < 0.99,
        "test needs a non-trivial region: {bounds:?}"
    );
    let mean = *belief.mean();
    let planned = mean.compose(&t_og);
    let est = nbv_active::stopping::monte_carlo_success_pose(
        &belief,
        &mc(72, IntervalKind::Wilson),
        |t| {
            let e = t.compose(&t_og).inverse().compose(&planned).log();
            (0..6).all(|i| e[i].abs() <= half[i])
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        est.interval.upper >= bounds.lower && est.interval.lower <= bounds.upper,
        "MC {:?} vs bounds {bounds:?}",
        est.interval
    );
    // The gripper-frame covariance the box uses is pose-belief's conversion of Σ.
    let nbv_active::stopping::SuccessRegion::Box { d_box_d_xi, .. } = &rule.region else {
        panic!("not a box")
    };
    let via_box = d_box_d_xi * cov * d_box_d_xi.transpose();
    let via_pose_belief = nbv_active::stopping::gripper_tangent_covariance(&t_og, &cov);
    assert_relative_eq!(
        via_box.as_slice(),
        via_pose_belief.as_slice(),
        epsilon = 1e-12 * cov.amax()
    );
    // Per-axis slab probabilities from the gripper covariance bracket the MC estimate too.
    for i in 0..6 {
        let p_i =
            nbv_active::stopping::stats::normal_within(half[i] / via_pose_belief[(i, i)].sqrt());
        assert!(
            est.interval.lower <= p_i,
            "axis {i}: slab {p_i} below MC {:?}",
            est.interval
        );
    }
}

#[test]
fn command_line_gripper_std_is_the_gripper_frame_standard_deviation() {
    // `std:T,R` with a gripper bounds the standard deviations along the gripper's axes.
    let t_og = nbv_scene::rules::parse_gripper_pose("0,0,0.1,0.7071068,0.7071068,0,0")
        .unwrap_or_else(|e| panic!("{e}"));
    let cov = random_covariance(81);
    let g = nbv_active::stopping::gripper_tangent_covariance(&t_og, &cov);
    let worst_t = nalgebra::SymmetricEigen::new(g.fixed_view::<3, 3>(0, 0).into_owned())
        .eigenvalues
        .max()
        .sqrt();
    let rule = nbv_scene::rules::parse_stop_in_gripper("std:0.001,0.01", Some(&t_og))
        .unwrap_or_else(|e| panic!("{e}"));
    let nbv_active::stopping::StoppingRule::DirectionStd(rule) = rule else {
        panic!("not a std rule")
    };
    let status = rule.evaluate(&cov);
    assert_relative_eq!(status[0].worst_std, worst_t, max_relative = 1e-10);
    // Without the gripper it is the object frame's, which differs here (lever arm).
    let plain = nbv_scene::rules::parse_stop("std:0.001,0.01").unwrap_or_else(|e| panic!("{e}"));
    let nbv_active::stopping::StoppingRule::DirectionStd(plain) = plain else {
        panic!("not a std rule")
    };
    assert!((plain.evaluate(&cov)[0].worst_std - worst_t).abs() > 1e-3 * worst_t);
}

fn json_error(json: &str) -> String {
    match nbv_scene::rules::parse_stop_json(json) {
        Ok(rule) => panic!("accepted {json}: {rule:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn rule_files_go_through_the_validated_constructors() {
    let box_map =
        "[[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]]";
    let psucc = |p: &str, h: &str, est: &str| {
        format!(
            r#"{{"kind": "success_probability", "region": {{"kind": "box", "d_box_d_xi": {box_map}, "half_widths": {h}}}, "min_probability": {p}, "estimator": {est}}}"#
        )
    };
    let gauss = r#"{"kind": "gaussian_lower_bound"}"#;
    let widths = "[0.01, 0.01, 0.01, null, null, null]";
    // Negative or zero thresholds.
    let e = json_error(
        r#"{"kind": "direction_std", "groups": [{"name": "x", "directions": [[1,0,0,0,0,0]], "max_std": -0.5}]}"#,
    );
    assert!(e.contains("max_std") && e.contains("-0.5"), "{e}");
    let e = json_error(r#"{"kind": "max_cost", "cost": -1}"#);
    assert!(e.contains("max_cost cost"), "{e}");
    let e = json_error(&psucc(
        "0.9",
        "[0.01, -0.01, 0.01, null, null, null]",
        gauss,
    ));
    assert!(e.contains("half_widths[1]"), "{e}");
    // Probabilities outside (0, 1).
    for p in ["1.5", "0", "1", "-0.2"] {
        let e = json_error(&psucc(p, widths, gauss));
        assert!(e.contains("min_probability"), "{p}: {e}");
    }
    let e = json_error(&psucc(
        "0.9",
        widths,
        r#"{"kind": "monte_carlo", "samples": 100, "seed": 1, "confidence": 1.2, "interval": "wilson"}"#,
    ));
    assert!(e.contains("confidence"), "{e}");
    let e = json_error(&psucc(
        "0.9",
        widths,
        r#"{"kind": "monte_carlo", "samples": 0, "seed": 1, "confidence": 0.9, "interval": "wilson"}"#,
    ));
    assert!(e.contains("samples"), "{e}");
    // Structure: an empty any_of, an empty group, a non-positive-definite ellipsoid.
    let e = json_error(r#"{"kind": "any_of", "rules": []}"#);
    assert!(e.contains("any_of rules"), "{e}");
    let e = json_error(r#"{"kind": "direction_std", "groups": []}"#);
    assert!(e.contains("no directions"), "{e}");
    let e = json_error(
        r#"{"kind": "success_probability", "region": {"kind": "ellipsoid", "a": [[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,-1]]}, "min_probability": 0.9, "estimator": {"kind": "gaussian_lower_bound"}}"#,
    );
    assert!(e.contains("success ellipsoid A"), "{e}");
    // Nested errors say where they are.
    let e = json_error(
        r#"{"kind": "any_of", "rules": [{"kind": "max_views", "views": 2}, {"kind": "max_cost", "cost": -3}]}"#,
    );
    assert!(e.contains("max_cost cost") && e.contains("-3"), "{e}");
    // JSON has no NaN or infinity: such numbers are refused by the reader.
    let e = json_error(r#"{"kind": "max_cost", "cost": NaN}"#);
    assert!(e.starts_with("cost: expected value at line 1"), "{e}");
    let e = json_error(r#"{"kind": "max_cost", "cost": 1e999}"#);
    assert!(e.starts_with("cost: number out of range at line 1"), "{e}");
    // A valid rule survives a round trip through its own serialisation.
    let rule = nbv_active::stopping::StoppingRule::try_any_of(vec![
        nbv_active::stopping::StoppingRule::MaxViews { views: 4 },
        nbv_active::stopping::StoppingRule::try_max_cost(3.0).unwrap_or_else(|e| panic!("{e}")),
        nbv_scene::rules::parse_stop("psucc:0.95:0.002,0.002,0.002,0.02,0.02,0.02+std:0.001,0.01")
            .unwrap_or_else(|e| panic!("{e}")),
    ])
    .unwrap_or_else(|e| panic!("{e}"));
    let json = serde_json::to_string(&rule).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        nbv_scene::rules::parse_stop_json(&json).unwrap_or_else(|e| panic!("{e}")),
        rule
    );
}

#[test]
fn nan_and_out_of_range_values_in_code_and_on_the_command_line_name_the_field() {
    use nbv_active::stopping::{StoppingRule, SuccessEstimator, SuccessRule};
    let e = DirectionGroup::try_new("x", vec![Vector6::x()], f64::NAN)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("max_std"), "{e}");
    let region = SuccessRegion::try_box(Matrix6::identity(), Vector6::repeat(0.01))
        .unwrap_or_else(|e| panic!("{e}"));
    let e = SuccessRule::try_new(region, f64::NAN, SuccessEstimator::GaussianLowerBound)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("min_probability") && e.contains("NaN"), "{e}");
    let e = StoppingRule::try_max_cost(f64::NAN)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("max_cost cost"), "{e}");
    let e = SuccessRegion::try_box(
        Matrix6::identity(),
        Vector6::new(0.1, 0.1, f64::NAN, 0.1, 0.1, 0.1),
    )
    .map(|_| ())
    .unwrap_err()
    .to_string();
    assert!(e.contains("half_widths[2]"), "{e}");
    let e = MonteCarloSettings::try_new(10, 1, f64::NAN, IntervalKind::Wilson)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("confidence"), "{e}");
    for (spec, needle) in [
        ("psucc:NaN:1,1,1,1,1,1", "not a finite number"),
        (
            "psucc:1.5:1,1,1,1,1,1",
            "RHO must lie strictly between 0 and 1, got 1.5",
        ),
        ("psucc:0.9:1,1,-1,1,1,1", "half-width H3 must be positive"),
        (
            "std:-0.001,0.01",
            "the translation threshold must be positive, got -0.001",
        ),
        ("cost:-4", "`cost:-4`: the budget must be positive, got -4"),
    ] {
        let e = nbv_scene::rules::parse_stop(spec)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "{spec}: {e}");
    }
    let e = nbv_scene::rules::parse_gripper_pose("0,0,0.1,1,0,0")
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("7 numbers"), "{e}");
}

/// Φ(1) − Φ(−1), the mass of a one-sigma interval (mpmath, 30 digits: 0.682689492137085897170465091264).
const ONE_SIGMA_MASS: f64 = 0.682_689_492_137_085_9;

/// P(|x| < 1, |y| < 1) for a standard bivariate normal with correlation `rho`, by Simpson's
/// rule on x ↦ φ(x)·P(|y| < 1 | x) (the conditional is normal: mean ρx, variance 1 − ρ²).
fn bivariate_unit_square(rho: f64) -> f64 {
    use nbv_active::stopping::stats::normal_cdf;
    let s = (1.0 - rho * rho).sqrt();
    let f = |x: f64| {
        let phi = (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
        phi * (normal_cdf((1.0 - rho * x) / s) - normal_cdf((-1.0 - rho * x) / s))
    };
    let n = 2000;
    let h = 2.0 / f64::from(n);
    let mut sum = f(-1.0) + f(1.0);
    for i in 1..n {
        let x = -1.0 + h * f64::from(i);
        sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(x);
    }
    sum * h / 3.0
}

#[test]
fn box_bounds_are_tight_on_a_correlated_pair() {
    // Two tangent axes with correlation 0.6, a one-sigma box on each, the rest free. The
    // bounds are closed forms (Šidák: the product of the marginals; above: the smallest
    // marginal), and the exact probability lies between them, close to the lower one. A
    // vacuous [0, 1] fails every assertion below.
    let rho = 0.6;
    let (sx, sy) = (0.01, 0.05);
    let mut cov = Matrix6::from_diagonal(&Vector6::new(sx * sx, sy * sy, 1e-4, 1e-2, 1e-2, 1e-2));
    cov[(0, 1)] = rho * sx * sy;
    cov[(1, 0)] = rho * sx * sy;
    let inf = f64::INFINITY;
    let region = SuccessRegion::try_box(
        Matrix6::identity(),
        Vector6::new(sx, sy, inf, inf, inf, inf),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let b = gaussian_success_bounds(&cov, &region).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(b.method, BoundMethod::Sidak);
    assert_relative_eq!(
        b.lower,
        ONE_SIGMA_MASS * ONE_SIGMA_MASS,
        max_relative = 1e-12
    );
    assert_relative_eq!(b.upper, ONE_SIGMA_MASS, max_relative = 1e-12);
    let exact = bivariate_unit_square(rho);
    // The same integral in Python (math.erfc, Simpson with 4000 panels): 0.5138684875445214.
    assert_relative_eq!(exact, 0.513_868_487_544_521_4, max_relative = 1e-9);
    // Independent axes would give exactly the lower bound; correlation raises it.
    assert!(b.lower < exact && exact < b.upper, "{exact} outside {b:?}");
    assert!(
        exact - b.lower < 0.05,
        "Šidák is {} below the exact {exact}",
        exact - b.lower
    );
    let est = monte_carlo_success(&cov, &region, &mc(31, IntervalKind::Wilson))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(est.interval.contains(exact), "{est:?} misses {exact}");
}
