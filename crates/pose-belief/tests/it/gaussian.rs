//! PoseGaussian: validation errors, sampling, Mahalanobis, entropy, standard
//! deviations and fusion, each against a brute-force or Monte Carlo version.
//! (Information updates and gains live in the fisher crate, and are tested there.)
#![allow(clippy::unwrap_used, clippy::expect_used)]

use approx::assert_relative_eq;

use crate::common::{assert_close, assert_covariance_matches, sample_covariance};
use pose_belief::{Matrix6, PoseError, PoseGaussian, Se3, So3, Vector3, Vector6};
use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;
use rand_distr::{Distribution, StandardNormal};

const N_SAMPLES: usize = 20_000;
const K_SIGMA: f64 = 5.0;

fn mean() -> Se3 {
    Se3::exp(&Vector6::new(0.3, -1.0, 2.0, 0.2, 0.5, -0.4))
}

fn cov() -> Matrix6<f64> {
    let a = Matrix6::from_fn(|r, c| {
        let x = ((r * 3 + c * 5) % 7) as f64 - 3.0;
        if r == c { 5.0 + r as f64 } else { 0.7 * x }
    }) * 2e-2;
    a * a.transpose()
}

fn brute_inverse(m: &Matrix6<f64>) -> Matrix6<f64> {
    m.try_inverse().unwrap()
}

#[test]
fn validation_errors_name_the_problem() {
    let m = mean();
    let mut c = cov();
    c[(2, 4)] += 1e-3;
    match PoseGaussian::try_new(m, c) {
        Err(e @ PoseError::NotSymmetric { row: 2, col: 4, .. }) => {
            assert!(e.to_string().contains("(2, 4)"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    // A zero variance is named as such, before any factorisation.
    let mut c = Matrix6::identity();
    c[(5, 5)] = 0.0;
    match PoseGaussian::try_new(m, c) {
        Err(e @ PoseError::InvalidVariance { index: 5, .. }) => {
            assert!(
                e.to_string()
                    .contains("diagonal entry 5 (the variance of axis phi_z) is 0e0"),
                "{e}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        PoseGaussian::try_new(m, Matrix6::zeros()),
        Err(PoseError::InvalidVariance { index: 0, .. })
    ));
    // φz perfectly correlated with ρz: the failing pivot and its axis are named.
    let mut c = Matrix6::identity();
    c[(5, 2)] = 1.0;
    c[(2, 5)] = 1.0;
    match PoseGaussian::try_new(m, c) {
        Err(e @ PoseError::NotPositiveDefinite { pivot: 5, .. }) => {
            assert!(e.to_string().contains("pivot 5 (axis phi_z)"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    // Rank one: v vᵀ fails at pivot 1.
    let v = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
    assert!(matches!(
        PoseGaussian::try_new(m, v * v.transpose()),
        Err(PoseError::NotPositiveDefinite { pivot: 1, .. })
    ));
    let mut c = cov();
    c[(0, 0)] = f64::NAN;
    assert!(matches!(
        PoseGaussian::try_new(m, c),
        Err(PoseError::NonFinite { .. })
    ));
    let bad_mean = Se3::from_parts(So3::identity(), Vector3::new(f64::INFINITY, 0.0, 0.0));
    assert!(matches!(
        PoseGaussian::try_new(bad_mean, cov()),
        Err(PoseError::NonFinite { what: "mean pose" })
    ));
    // Tiny asymmetry (rounding) is accepted and symmetrised.
    let mut c = cov();
    c[(1, 3)] *= 1.0 + 1e-13;
    let g = PoseGaussian::try_new(m, c).unwrap();
    assert_eq!(*g.covariance(), g.covariance().transpose());
}

/// `S Σ S` with `S = diag(1e3, 1e3, 1e3, 1, 1, 1)`: the same belief with ρ in millimetres.
fn in_millimetres(sigma: &Matrix6<f64>) -> Matrix6<f64> {
    let s = Matrix6::from_diagonal(&Vector6::new(1e3, 1e3, 1e3, 1.0, 1.0, 1.0));
    s * sigma * s
}

/// Issue #17: whether a covariance is accepted must not depend on its units. The test is on
/// the correlation matrix, so a diagonal covariance is valid however far apart its variances
/// are, and the verdict is the same in metres and in millimetres.
#[test]
fn covariance_verdict_is_free_of_units() {
    let m = mean();
    // Variances over 18 decades; the correlation matrix is the identity.
    let wide = Matrix6::from_diagonal(&Vector6::new(1e-12, 1e-6, 1.0, 1e-10, 1e-4, 1e6));
    let g = PoseGaussian::try_new(m, wide).unwrap();
    assert_eq!(*g.covariance(), wide);
    for i in 0..6 {
        assert_eq!(g.cholesky_lower()[(i, i)], wide[(i, i)].sqrt());
    }
    // A 6 nm translation standard deviation next to a 0.1 rad rotation one.
    let tiny_translation =
        Matrix6::from_diagonal(&Vector6::new(4e-17, 4e-17, 4e-17, 1e-2, 1e-2, 1e-2));
    // Correlation 0.9 between the two smallest variances.
    let mut correlated = wide;
    correlated[(0, 3)] = 0.9 * (1e-12_f64 * 1e-10).sqrt();
    correlated[(3, 0)] = correlated[(0, 3)];
    // Correlation 1 − 2⁻⁵²: singular to rounding (pivot ≈ 4e-16 of its variance).
    let mut singular = Matrix6::from_diagonal(&Vector6::new(1e-4, 1e-4, 1e-4, 1e-2, 1e-2, 1e-2));
    singular[(0, 5)] = (1.0 - f64::EPSILON) * 1e-3;
    singular[(5, 0)] = singular[(0, 5)];
    let v = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
    for (name, sigma, valid) in [
        ("wide", wide, true),
        ("tiny translation", tiny_translation, true),
        ("correlated", correlated, true),
        ("cov()", cov(), true),
        ("singular", singular, false),
        ("rank one", v * v.transpose(), false),
    ] {
        assert_eq!(
            PoseGaussian::try_new(m, sigma).is_ok(),
            valid,
            "{name} in m"
        );
        assert_eq!(
            PoseGaussian::try_new(m, in_millimetres(&sigma)).is_ok(),
            valid,
            "{name} in mm"
        );
    }
}

/// A finite SPD covariance with an entry near the largest f64 is accepted unchanged (it used
/// to overflow while being symmetrised and fail as "pivot 0 is inf, needs to exceed inf").
#[test]
fn covariance_near_f64_max_is_accepted() {
    let huge = Matrix6::from_diagonal(&Vector6::new(1e308, 1.0, 1e-300, 1.0, 1.0, 1e300));
    let g = PoseGaussian::try_new(mean(), huge).unwrap();
    assert_eq!(*g.covariance(), huge);
    assert_relative_eq!(g.std_per_axis()[0], 1e154, max_relative = 1e-15);
    // Not positive definite through a huge correlation: the message says which pivot.
    let mut bad = Matrix6::identity();
    bad[(1, 0)] = 1e308;
    bad[(0, 1)] = 1e308;
    let err = PoseGaussian::try_new(mean(), bad).unwrap_err().to_string();
    assert!(err.contains("pivot 1 (axis rho_y)"), "{err}");
    assert!(!err.contains("exceed inf"), "{err}");
}

/// A non-positive or non-finite variance is named by its index and axis before any
/// factorisation.
#[test]
fn non_positive_variance_is_named() {
    for value in [-1.0, 0.0] {
        let mut c = cov();
        c[(4, 4)] = value;
        let err = PoseGaussian::try_new(mean(), c).unwrap_err().to_string();
        assert!(
            err.contains(&format!(
                "diagonal entry 4 (the variance of axis phi_y) is {value:e}"
            )),
            "{err}"
        );
    }
}

#[test]
fn from_information_inverts() {
    let info = brute_inverse(&cov());
    let g = PoseGaussian::try_from_information(mean(), info).unwrap();
    assert_close(
        g.covariance().as_slice(),
        cov().as_slice(),
        1e-10,
        "covariance",
    );
    let mut bad = info;
    bad[(4, 4)] = -1.0;
    assert!(matches!(
        PoseGaussian::try_from_information(mean(), bad),
        Err(PoseError::InvalidVariance {
            what: "information",
            index: 4,
            ..
        })
    ));
    // Information along φx entirely determined by ρx: singular.
    let mut singular = Matrix6::identity();
    singular[(3, 0)] = 1.0;
    singular[(0, 3)] = 1.0;
    assert!(matches!(
        PoseGaussian::try_from_information(mean(), singular),
        Err(PoseError::NotPositiveDefinite {
            what: "information",
            pivot: 3,
            ..
        })
    ));
}

#[test]
fn sampling_has_the_stated_covariance() {
    let g = PoseGaussian::try_new(mean(), cov()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let xs: Vec<Vector6<f64>> = (0..N_SAMPLES)
        .map(|_| g.tangent_of(&g.sample(&mut rng)))
        .collect();
    // Log(mean⁻¹ · mean Exp(ξ)) = ξ exactly, so no second-order allowance.
    assert_covariance_matches(
        &sample_covariance(&xs),
        g.covariance(),
        N_SAMPLES,
        K_SIGMA,
        0.0,
        "samples",
    );
    // Sample mean within 5 standard errors.
    let mean_xi = xs.iter().fold(Vector6::zeros(), |a, x| a + x) / N_SAMPLES as f64;
    for k in 0..6 {
        let se = (g.covariance()[(k, k)] / N_SAMPLES as f64).sqrt();
        assert!(mean_xi[k].abs() < K_SIGMA * se, "axis {k}: {}", mean_xi[k]);
    }
    // Seeded: the same seed gives the same pose.
    let a = g.sample(&mut Xoshiro256PlusPlus::seed_from_u64(9));
    let b = g.sample(&mut Xoshiro256PlusPlus::seed_from_u64(9));
    assert_eq!(a, b);
}

#[test]
fn mahalanobis_matches_brute_force_and_chi_square_mean() {
    let g = PoseGaussian::try_new(mean(), cov()).unwrap();
    let info = brute_inverse(&cov());
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    let mut sum = 0.0;
    for _ in 0..N_SAMPLES {
        let t = g.sample(&mut rng);
        let xi = mean().inverse().compose(&t).log();
        let brute = xi.dot(&(info * xi));
        let d2 = g.mahalanobis_squared(&t);
        assert!(
            (d2 - brute).abs() <= 1e-9 * brute.max(1.0),
            "{d2} vs {brute}"
        );
        sum += d2;
    }
    // E[χ²₆] = 6, Var = 12: standard error sqrt(12/n).
    let avg = sum / N_SAMPLES as f64;
    assert!(
        (avg - 6.0).abs() < K_SIGMA * (12.0 / N_SAMPLES as f64).sqrt(),
        "{avg}"
    );
    assert!(g.mahalanobis_distance(&mean()) < 1e-12);
    assert_close(
        g.information().as_slice(),
        info.as_slice(),
        1e-10,
        "information",
    );
}

#[test]
fn entropy_matches_brute_force() {
    let g = PoseGaussian::try_new(mean(), cov()).unwrap();
    let brute = 0.5
        * ((2.0 * std::f64::consts::PI * std::f64::consts::E).powi(6) * cov().determinant()).ln();
    assert!(
        (g.entropy_nats() - brute).abs() < 1e-12,
        "{} vs {brute}",
        g.entropy_nats()
    );
    // Scaling Σ by s changes the entropy by 3 ln s.
    let h = PoseGaussian::try_new(mean(), cov() * 4.0).unwrap();
    assert!((h.entropy_nats() - g.entropy_nats() - 3.0 * 4.0_f64.ln()).abs() < 1e-12);
}

#[test]
fn standard_deviations_match_brute_force() {
    let g = PoseGaussian::try_new(mean(), cov()).unwrap();
    let c = cov();
    for k in 0..6 {
        assert!((g.std_per_axis()[k] - c[(k, k)].sqrt()).abs() < 1e-15);
    }
    let d = Vector6::new(1.0, -2.0, 0.5, 0.0, 3.0, 1.0);
    let brute = (d.dot(&(c * d)) / d.dot(&d)).sqrt();
    assert!((g.std_along(&d).unwrap() - brute).abs() < 1e-15);
    assert!(
        (g.std_along(&(d * 7.0)).unwrap() - brute).abs() < 1e-15,
        "scale invariant"
    );
    assert!(g.std_along(&Vector6::zeros()).is_err());
    assert!(g.std_along(&Vector6::repeat(f64::NAN)).is_err());
    // Full span: principal stds are sqrt of eigenvalues of Σ.
    let basis: Vec<Vector6<f64>> = (0..6)
        .map(|k| {
            let mut e = Vector6::zeros();
            e[k] = 1.0;
            e + Vector6::repeat(0.1) // not orthonormal on purpose
        })
        .collect();
    let stds = g.subspace_std(&basis).unwrap();
    let mut eig: Vec<f64> = c.symmetric_eigenvalues().iter().map(|e| e.sqrt()).collect();
    eig.sort_by(|a, b| b.total_cmp(a));
    assert_close(&stds, &eig, 1e-12, "full span");
    // A 2-D subspace: the largest std over many random unit directions in
    // the span approaches (and never exceeds) the first principal std.
    let span = [
        Vector6::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0),
        Vector6::new(0.0, 1.0, 1.0, 0.0, 0.0, 0.0),
    ];
    let stds = g.subspace_std(&span).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let mut best = 0.0_f64;
    for _ in 0..2000 {
        let a: f64 = StandardNormal.sample(&mut rng);
        let b: f64 = StandardNormal.sample(&mut rng);
        let s = g.std_along(&(span[0] * a + span[1] * b)).unwrap();
        assert!(s <= stds[0] * (1.0 + 1e-12));
        assert!(s >= stds[1] * (1.0 - 1e-12));
        best = best.max(s);
    }
    assert!(best > stds[0] * (1.0 - 1e-4), "{best} vs {}", stds[0]);
    assert!(
        (g.max_std_over_directions(&span).unwrap()
            - span
                .iter()
                .map(|d| g.std_along(d).unwrap())
                .fold(0.0, f64::max))
        .abs()
            < 1e-15
    );
    // Errors.
    assert!(g.subspace_std(&[]).is_err());
    assert!(g.subspace_std(&[span[0], span[0] * 2.0]).is_err());
    assert!(g.max_std_over_directions(&[]).is_err());
    // Translation and rotation blocks.
    let mut te: Vec<f64> = c
        .fixed_view::<3, 3>(0, 0)
        .into_owned()
        .symmetric_eigenvalues()
        .iter()
        .map(|e| e.sqrt())
        .collect();
    te.sort_by(|a, b| b.total_cmp(a));
    assert_close(
        g.translation_principal_std().as_slice(),
        &te,
        1e-12,
        "translation block",
    );
    let mut re: Vec<f64> = c
        .fixed_view::<3, 3>(3, 3)
        .into_owned()
        .symmetric_eigenvalues()
        .iter()
        .map(|e| e.sqrt())
        .collect();
    re.sort_by(|a, b| b.total_cmp(a));
    assert_close(
        g.rotation_principal_std().as_slice(),
        &re,
        1e-12,
        "rotation block",
    );
}

#[test]
fn fusion_at_a_common_mean_is_the_information_sum() {
    let a = PoseGaussian::try_new(mean(), cov()).unwrap();
    let c2 = cov() * 0.5 + Matrix6::identity() * 1e-3;
    let b = PoseGaussian::try_new(mean(), c2).unwrap();
    let f = a.fuse(&b).unwrap();
    let direct = brute_inverse(&(brute_inverse(&cov()) + brute_inverse(&c2)));
    assert_close(
        f.covariance().as_slice(),
        direct.as_slice(),
        1e-9,
        "fused covariance",
    );
    assert_close(
        f.mean().to_homogeneous().as_slice(),
        mean().to_homogeneous().as_slice(),
        1e-14,
        "fused mean",
    );
    let g = b.fuse(&a).unwrap();
    assert_close(
        g.covariance().as_slice(),
        f.covariance().as_slice(),
        1e-9,
        "commutes",
    );
}

#[test]
fn fusion_weights_by_information() {
    let other_mean = mean().compose(&Se3::exp(&Vector6::new(
        0.05, -0.02, 0.03, 0.02, -0.01, 0.04,
    )));
    let a = PoseGaussian::try_new(mean(), cov()).unwrap();
    // A much more certain second estimate dominates: fused ≈ it.
    let b = PoseGaussian::try_new(other_mean, cov() * 1e-8).unwrap();
    let f = a.fuse(&b).unwrap();
    assert!(f.tangent_of(&other_mean).norm() < 1e-6);
    assert_close(
        f.covariance().as_slice(),
        (cov() * 1e-8).as_slice(),
        1e-6,
        "dominant covariance",
    );
    // A much less certain one is ignored: fused ≈ first.
    let c = PoseGaussian::try_new(other_mean, cov() * 1e8).unwrap();
    let f = a.fuse(&c).unwrap();
    assert!(f.tangent_of(&mean()).norm() < 1e-8);
    // Equal covariances: fused mean is near the midpoint, and a⊕b ≈ b⊕a to
    // first order in the offset (the difference shrinks ~quadratically).
    let gap = |scale: f64| {
        let m2 = mean().compose(&Se3::exp(
            &(Vector6::new(0.05, -0.02, 0.03, 0.02, -0.01, 0.04) * scale),
        ));
        let a = PoseGaussian::try_new(mean(), cov()).unwrap();
        let b = PoseGaussian::try_new(m2, cov()).unwrap();
        let ab = a.fuse(&b).unwrap();
        let ba = b.fuse(&a).unwrap();
        let mid = mean().interpolate(&m2, 0.5);
        (ab.tangent_of(ba.mean()).norm(), ab.tangent_of(&mid).norm())
    };
    let (g1, m1) = gap(1.0);
    let (g2, m2) = gap(0.1);
    // Offset ~0.07: the O(‖δ‖²) terms are a few 1e-3.
    assert!(g1 < 5e-3 && m1 < 5e-3, "{g1} {m1}");
    assert!(g2 < g1 / 50.0, "second order: {g1} -> {g2}");
    assert!(m2 < m1 / 50.0, "second order: {m1} -> {m2}");
}
