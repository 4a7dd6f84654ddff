//! Behaviour of the gain, posterior and criteria against closed forms, brute force, Monte Carlo
//! and a double-double reference.
// Test helpers abort on failure; index loops mirror the matrix formulas they check.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

mod common;

use approx::assert_relative_eq;
use common::*;
use faer::Mat;
use fisher::{
    Criterion, FisherError, GaussianPrior, GaussianPrior6, Information, Information6,
    measurement_space_gain_nats,
};
use nalgebra::{DMatrix, Matrix6, Rotation3, Vector3, Vector6};
use proptest::prelude::*;

fn to_faer(m: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |r, c| m[(r, c)])
}

fn to_faer6(m: &Matrix6<f64>) -> Mat<f64> {
    Mat::from_fn(6, 6, |r, c| m[(r, c)])
}

fn info6(m: &Matrix6<f64>) -> Information6 {
    Information6::try_new(m).unwrap()
}

fn prior6(m: &Matrix6<f64>) -> GaussianPrior6 {
    GaussianPrior6::try_new(m).unwrap()
}

// ----------------------------------------------------------------------------- closed forms

#[test]
fn diagonal_sigma_and_j_match_the_product_of_one_dimensional_gains() {
    // Standard deviations spanning 1e-6..1e3 and information spanning 1e12..0.
    let s: [f64; 6] = [1e-6, 1e-4, 1e-1, 1.0, 30.0, 1e3];
    let jd = [1e12, 1e6, 3.0, 0.0, 1e-3, 1e-9];
    let sigma = Matrix6::from_diagonal(&Vector6::from_fn(|i, _| s[i] * s[i]));
    let j = Matrix6::from_diagonal(&Vector6::from_fn(|i, _| jd[i]));
    let expected: f64 = (0..6).map(|i| 0.5 * (s[i] * s[i] * jd[i]).ln_1p()).sum();
    let prior = prior6(&sigma);
    assert_relative_eq!(
        prior.gain_nats(&info6(&j)).unwrap(),
        expected,
        max_relative = 1e-15
    );
    // Posterior variances 1/(1/s^2 + j).
    let score = prior.score_view(&info6(&j)).unwrap();
    for i in 0..6 {
        let expected_std = (1.0 / (1.0 / (s[i] * s[i]) + jd[i])).sqrt();
        assert_relative_eq!(score.posterior_std[i], expected_std, max_relative = 1e-15);
    }
    // Dynamic path, n = 9 (pose plus three intrinsics).
    let s9: [f64; 9] = [1e-6, 1e-4, 1e-1, 1.0, 30.0, 1e3, 2.0, 0.5, 7.0];
    let j9 = [1e12, 1e6, 3.0, 0.0, 1e-3, 1e-9, 4.0, 1.0, 0.25];
    let sigma9 = Mat::from_fn(9, 9, |r, c| if r == c { s9[r] * s9[r] } else { 0.0 });
    let info9 = Mat::from_fn(9, 9, |r, c| if r == c { j9[r] } else { 0.0 });
    let expected9: f64 = (0..9).map(|i| 0.5 * (s9[i] * s9[i] * j9[i]).ln_1p()).sum();
    let prior9 = GaussianPrior::try_new(sigma9.as_ref()).unwrap();
    let gain9 = prior9
        .gain_nats(&Information::try_new(info9.as_ref()).unwrap())
        .unwrap();
    assert_relative_eq!(gain9, expected9, max_relative = 1e-14);
}

/// Issue #17: a diagonal pose belief over 18 decades of variance (its correlation matrix is the
/// identity) is a valid `PoseGaussian`, and the gain and posterior computed from it match the
/// closed forms for diagonal Σ and J, in metres and in millimetres.
#[test]
fn wide_diagonal_belief_gives_closed_form_gains_in_any_units() {
    let variances = [1e-12, 1e-6, 1.0, 1e-10, 1e-4, 1e6];
    let jd = [1e12, 3e5, 0.5, 1e9, 0.0, 2e-7];
    // Metres, then millimetres.
    for scale in [1.0, 1e3] {
        // Translation variances scale by scale², their information by 1/scale².
        let s = |i: usize| if i < 3 { scale } else { 1.0 };
        let v = Vector6::from_fn(|i, _| variances[i] * s(i) * s(i));
        let j = Vector6::from_fn(|i, _| jd[i] / (s(i) * s(i)));
        let belief = pose_belief::PoseGaussian::try_new(
            pose_belief::Se3::identity(),
            Matrix6::from_diagonal(&v),
        )
        .unwrap();
        let prior = prior6(belief.covariance());
        let info = info6(&Matrix6::from_diagonal(&j));
        let expected: f64 = (0..6).map(|i| 0.5 * (v[i] * j[i]).ln_1p()).sum();
        let score = prior.score_view(&info).unwrap();
        assert_relative_eq!(score.gain_nats, expected, max_relative = 1e-12);
        assert_relative_eq!(
            prior.gain_nats(&info).unwrap(),
            expected,
            max_relative = 1e-12
        );
        for i in 0..6 {
            let expected_std = (v[i] / (1.0 + v[i] * j[i])).sqrt();
            assert_relative_eq!(score.posterior_std[i], expected_std, max_relative = 1e-12);
            let post = prior.posterior(&info).unwrap().std()[i];
            assert_relative_eq!(post, expected_std, max_relative = 1e-12);
        }
    }
}

/// Issue #17: the PSD test of an information matrix does not depend on units. In metres, a
/// rotation block with eigenvalue −1 next to 1e12 m⁻² of translation information used to pass
/// (the margin was relative to the largest entry), in millimetres it failed; it now fails in both.
/// Rounding-level negative eigenvalues of the correlation matrix pass in both.
#[test]
fn information_psd_verdict_is_free_of_units() {
    let to_mm = |j: &Matrix6<f64>| {
        let s = Matrix6::from_diagonal(&Vector6::new(1e-3, 1e-3, 1e-3, 1.0, 1.0, 1.0));
        s * j * s
    };
    let mut indefinite = Matrix6::from_diagonal(&Vector6::new(1e12, 1e12, 1e12, 1.0, 1.0, 1.0));
    indefinite[(3, 4)] = 2.0;
    indefinite[(4, 3)] = 2.0;
    // Correlation 1 + 1e-12 between ρx and φx: eigenvalue −1e-12 of the correlation matrix.
    let mut rounding = Matrix6::from_diagonal(&Vector6::new(1e12, 1e10, 1e8, 1.0, 1e-2, 1e-4));
    rounding[(0, 3)] = 1e6 * (1.0 + 1e-12);
    rounding[(3, 0)] = rounding[(0, 3)];
    for (name, j, valid) in [
        ("indefinite", indefinite, false),
        ("rounding", rounding, true),
    ] {
        assert_eq!(Information6::try_new(&j).is_ok(), valid, "{name} in m");
        assert_eq!(
            Information6::try_new(&to_mm(&j)).is_ok(),
            valid,
            "{name} in mm"
        );
        let dynamic = Information::try_new(to_faer6(&j).as_ref()).is_ok();
        assert_eq!(dynamic, valid, "{name}, dynamic path");
    }
}

/// Entries near the largest f64 survive validation and symmetrisation (they used to overflow
/// to infinity in `(A + Aᵀ) / 2`).
#[test]
fn entries_near_f64_max_do_not_overflow() {
    let huge = Matrix6::from_diagonal(&Vector6::new(1e308, 1.0, 1.0, 1.0, 1.0, 1.0));
    assert_eq!(prior6(&huge).covariance()[(0, 0)], 1e308);
    assert_eq!(info6(&huge).matrix()[(0, 0)], 1e308);
}

#[test]
fn rank_one_information_matches_the_matrix_determinant_lemma() {
    let mut rng = rng(11);
    for trial in 0..50 {
        let scale = uniform(&mut rng, 0.01, 3.0);
        let sigma = random_spd6(&mut rng, scale);
        let h = Vector6::from_fn(|_, _| normal(&mut rng));
        let sigma_z = uniform(&mut rng, 0.1, 5.0);
        let q = (h.transpose() * sigma * h)[0] / (sigma_z * sigma_z);
        let expected = 0.5 * q.ln_1p();
        let j = Information6::try_from_scalar_measurement(&h, sigma_z).unwrap();
        let gain = prior6(&sigma).gain_nats(&j).unwrap();
        assert_relative_eq!(gain, expected, max_relative = 1e-13);
        let gain_dyn = GaussianPrior::try_new(to_faer6(&sigma).as_ref())
            .unwrap()
            .gain_nats(&j.into())
            .unwrap();
        assert!(
            (gain_dyn - expected).abs() <= 1e-13 * (1.0 + expected),
            "trial {trial}: {gain_dyn} vs {expected}"
        );
    }
}

#[test]
fn tiny_rank_one_gain_keeps_full_relative_precision_on_the_fixed_path() {
    let sigma = Matrix6::from_diagonal_element(1e-6);
    let h = Vector6::new(1.0, -2.0, 0.5, 0.0, 3.0, 1.0);
    // q = h^T Sigma h / s^2 = 1e-6 * 15.25 / 1e12 ~ 1.5e-17: fl(1 + q) == 1.
    let sigma_z = 1e6;
    let q = 1e-6 * h.norm_squared() / (sigma_z * sigma_z);
    assert_eq!(1.0 + q, 1.0);
    let j = Information6::try_from_scalar_measurement(&h, sigma_z).unwrap();
    let gain = prior6(&sigma).gain_nats(&j).unwrap();
    assert_relative_eq!(gain, 0.5 * q.ln_1p(), max_relative = 1e-14);
}

#[test]
fn two_views_add_and_the_chain_rule_holds() {
    let mut rng = rng(12);
    for _ in 0..20 {
        let sigma = random_spd6(&mut rng, 0.5);
        let j1 = info6(&random_information6(&mut rng, 2, 1.0));
        let j2 = info6(&random_information6(&mut rng, 3, 0.7));
        let prior = prior6(&sigma);
        let summed = prior.gain_nats(&j1.try_add(&j2).unwrap()).unwrap();
        assert_relative_eq!(
            prior.set_gain_nats(&[j1, j2]).unwrap(),
            summed,
            max_relative = 1e-13
        );
        // gain(A ∪ v) = gain(A) + marginal(v | A), via the conditioned prior.
        let mut belief = prior;
        let first = belief.condition(&j1).unwrap();
        let second = belief.condition(&j2).unwrap();
        assert_relative_eq!(first + second, summed, max_relative = 1e-12);
        assert_relative_eq!(
            prior.marginal_gain_nats(&[j1], &j2).unwrap(),
            second,
            max_relative = 1e-12
        );
        // Posterior after both = posterior of the sum (information adds).
        let direct = prior
            .posterior_covariance(&j1.try_add(&j2).unwrap())
            .unwrap();
        assert!((belief.covariance() - direct).amax() <= 1e-10 * direct.amax());
    }
}

#[test]
fn posterior_square_root_form_matches_information_and_kalman_forms() {
    let mut rng = rng(13);
    for _ in 0..20 {
        let sigma = random_spd6(&mut rng, 0.3);
        let m = 4;
        let h = DMatrix::from_fn(m, 6, |_, _| normal(&mut rng));
        let r_half = DMatrix::from_fn(m, m, |_, _| normal(&mut rng) * 0.3);
        let r = &r_half * r_half.transpose() + DMatrix::identity(m, m) * 0.1;
        let j = h.transpose() * r.clone().try_inverse().unwrap() * &h;
        let j6 = Matrix6::from_fn(|a, b| j[(a, b)]);
        let j6 = (j6 + j6.transpose()) * 0.5;
        let sigma_d = DMatrix::from_fn(6, 6, |a, b| sigma[(a, b)]);
        // Information form.
        let info_form = (sigma.try_inverse().unwrap() + j6).try_inverse().unwrap();
        // Kalman (Woodbury) form.
        let s = &h * &sigma_d * h.transpose() + &r;
        let kalman = &sigma_d - &sigma_d * h.transpose() * s.try_inverse().unwrap() * &h * &sigma_d;
        let ours = prior6(&sigma).posterior_covariance(&info6(&j6)).unwrap();
        assert_eq!(
            ours,
            ours.transpose(),
            "posterior must be exactly symmetric"
        );
        assert!(ours.symmetric_eigenvalues().min() > 0.0);
        for a in 0..6 {
            for b in 0..6 {
                assert_relative_eq!(ours[(a, b)], info_form[(a, b)], epsilon = 1e-12);
                assert_relative_eq!(ours[(a, b)], kalman[(a, b)], epsilon = 1e-12);
            }
        }
        // Information built from H and R through the whitened form agrees.
        let from_meas =
            Information::try_from_measurements(to_faer(&h).as_ref(), to_faer(&r).as_ref()).unwrap();
        for a in 0..6 {
            for b in 0..6 {
                assert_relative_eq!(
                    from_meas.matrix()[(a, b)],
                    j6[(a, b)],
                    max_relative = 1e-10,
                    epsilon = 1e-12
                );
            }
        }
    }
}

#[test]
fn monte_carlo_posterior_covariance_matches_the_closed_form() {
    // Linear-Gaussian model theta ~ N(0, Sigma), z = H theta + v, v ~ N(0, R). Sample pairs,
    // condition empirically (least-squares regression of theta on z) and compare the residual
    // covariance with Sigma'. Entry (a, b) of a sample covariance of N Gaussian draws has
    // standard error sqrt((S_ab^2 + S_aa S_bb) / N); the tolerance is 5 standard errors.
    let mut rng = rng(14);
    let n_samples = 20_000;
    let sigma = random_spd6(&mut rng, 0.5);
    let m = 4;
    let h = DMatrix::from_fn(m, 6, |_, _| normal(&mut rng));
    let r = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(m, |i, _| 0.2 + 0.1 * i as f64));
    let l_sigma = sigma.cholesky().unwrap().l();
    let mut thetas = DMatrix::zeros(6, n_samples);
    let mut zs = DMatrix::zeros(m, n_samples);
    for k in 0..n_samples {
        let theta = l_sigma * Vector6::from_fn(|_, _| normal(&mut rng));
        let noise = nalgebra::DVector::from_fn(m, |i, _| r[(i, i)].sqrt() * normal(&mut rng));
        let theta_d = nalgebra::DVector::from_fn(6, |i, _| theta[i]);
        let z = &h * &theta_d + noise;
        thetas.set_column(k, &theta_d);
        zs.set_column(k, &z);
    }
    let nf = n_samples as f64;
    let c_tz = &thetas * zs.transpose() / nf;
    let c_zz = &zs * zs.transpose() / nf;
    let c_tt = &thetas * thetas.transpose() / nf;
    let empirical = &c_tt - &c_tz * c_zz.try_inverse().unwrap() * c_tz.transpose();
    let j = h.transpose() * r.clone().try_inverse().unwrap() * &h;
    let j6 = Matrix6::from_fn(|a, b| 0.5 * (j[(a, b)] + j[(b, a)]));
    let post = prior6(&sigma).posterior_covariance(&info6(&j6)).unwrap();
    let mut worst = 0.0_f64;
    for a in 0..6 {
        for b in 0..6 {
            let se = ((post[(a, b)].powi(2) + post[(a, a)] * post[(b, b)]) / nf).sqrt();
            let z_score = (empirical[(a, b)] - post[(a, b)]).abs() / se;
            worst = worst.max(z_score);
        }
    }
    assert!(worst < 5.0, "worst entry is {worst} standard errors away");
    // And the prior itself is visibly different, so the test can fail.
    assert!(
        (sigma[(0, 0)] - post[(0, 0)]).abs()
            > 20.0 * (post[(0, 0)] * post[(0, 0)] * 2.0 / nf).sqrt()
    );
}

#[test]
fn measurement_space_form_equals_state_space_form() {
    let mut rng = rng(15);
    for m in [1, 2, 5, 9] {
        let sigma = random_spd6(&mut rng, 0.4);
        let h = DMatrix::from_fn(m, 6, |_, _| normal(&mut rng));
        let r_half = DMatrix::from_fn(m, m, |_, _| normal(&mut rng) * 0.3);
        let r = &r_half * r_half.transpose() + DMatrix::identity(m, m) * 0.2;
        let (hf, rf, sf) = (to_faer(&h), to_faer(&r), to_faer6(&sigma));
        let j = Information::try_from_measurements(hf.as_ref(), rf.as_ref()).unwrap();
        let prior = GaussianPrior::try_new(sf.as_ref()).unwrap();
        let state = prior.gain_nats(&j).unwrap();
        let meas_free = measurement_space_gain_nats(sf.as_ref(), hf.as_ref(), rf.as_ref()).unwrap();
        let meas_prior = prior
            .measurement_gain_nats(hf.as_ref(), rf.as_ref())
            .unwrap();
        assert_relative_eq!(meas_free, state, max_relative = 1e-12);
        assert_relative_eq!(meas_prior, state, max_relative = 1e-12);
    }
}

#[test]
fn measurement_space_form_handles_a_singular_prior() {
    // Sigma = U diag(4, 1, 0) U^T with a rotation U; the exact gain is computed in the eigenbasis:
    // with Sigma = V D V^T (V the first two columns of U), I + G Sigma G^T has the same
    // determinant as I_2 + D^(1/2) V^T J V D^(1/2).
    let u = *Rotation3::from_scaled_axis(Vector3::new(0.3, -0.7, 0.2)).matrix();
    let d = nalgebra::Matrix3::from_diagonal(&Vector3::new(4.0, 1.0, 0.0));
    let sigma = u * d * u.transpose();
    let sigma = (sigma + sigma.transpose()) * 0.5;
    let h = nalgebra::Matrix2x3::<f64>::new(1.0, 0.5, -1.0, 0.0, 2.0, 1.0);
    let r = nalgebra::Matrix2::new(0.5, 0.1, 0.1, 0.3);
    let j = h.transpose() * r.try_inverse().unwrap() * h;
    let v = u.fixed_columns::<2>(0).into_owned();
    let dh = nalgebra::Matrix2::new(2.0, 0.0, 0.0, 1.0);
    let reduced = nalgebra::Matrix2::identity() + dh * v.transpose() * j * v * dh;
    let expected = 0.5 * reduced.determinant().ln();
    let f = |m: &nalgebra::DMatrix<f64>| to_faer(m);
    let gain = measurement_space_gain_nats(
        f(&DMatrix::from_fn(3, 3, |a, b| sigma[(a, b)])).as_ref(),
        f(&DMatrix::from_fn(2, 3, |a, b| h[(a, b)])).as_ref(),
        f(&DMatrix::from_fn(2, 2, |a, b| r[(a, b)])).as_ref(),
    )
    .unwrap();
    assert_relative_eq!(gain, expected, max_relative = 1e-13);
    // The state-space form cannot even prepare this prior.
    let err = GaussianPrior::try_new(f(&DMatrix::from_fn(3, 3, |a, b| sigma[(a, b)])).as_ref());
    assert!(matches!(
        err,
        Err(FisherError::NotPositiveDefinite {
            matrix: "sigma",
            ..
        })
    ));
}

// ------------------------------------------------------------------------- ill-conditioning

/// Sigma = D C D with D = diag(std) spanning 1e-6..1e3 and C a well-conditioned correlation;
/// J = D^-1 M D^-1 with M nearly singular (eigenvalues 1e2 .. 1e-12 and an exact null vector up
/// to the rounding of its entries). The problem is well-conditioned in the scaled coordinates,
/// so a backward-stable algorithm must reach the double-double reference to a few ulps even
/// though Sigma has condition number ~1e18 and J ~1e30 or infinite.
///
/// Reference: `common::reference_gain_dd`, the same Sylvester form evaluated in double-double
/// (~106 bits) from the same f64 inputs.
#[test]
fn ill_conditioned_gains_match_the_double_double_reference() {
    let mut rng = rng(16);
    let mut worst = 0.0_f64;
    let mut worst_faer = 0.0_f64;
    for trial in 0..40 {
        let stds: [f64; 6] = if trial % 2 == 0 {
            [1e-6, 1e-4, 1e-2, 1.0, 1e1, 1e3]
        } else {
            // Powers of two: the scaled inputs are then exact in f64.
            [
                2f64.powi(-20),
                2f64.powi(-13),
                2f64.powi(-7),
                1.0,
                8.0,
                1024.0,
            ]
        };
        let mut order = [0, 1, 2, 3, 4, 5];
        for i in (1..6).rev() {
            let k = (uniform(&mut rng, 0.0, 1.0) * (i + 1) as f64) as usize;
            order.swap(i, k.min(i));
        }
        let d = Vector6::from_fn(|i, _| stds[order[i]]);
        let b = Matrix6::from_fn(|_, _| normal(&mut rng) * 0.2);
        let c = Matrix6::identity() + b * b.transpose();
        let c_diag = Vector6::from_fn(|i, _| c[(i, i)].sqrt());
        let corr = Matrix6::from_fn(|r, k| c[(r, k)] / (c_diag[r] * c_diag[k]));
        let sigma = Matrix6::from_fn(|r, k| d[r] * corr[(r, k)] * d[k]);
        let sigma = (sigma + sigma.transpose()) * 0.5;
        // M = Q diag(eig) Q^T, nearly singular.
        let q = Matrix6::from_fn(|_, _| normal(&mut rng)).qr().q();
        let eig = Vector6::new(1e2, 3.0, 1e-2, 1e-6, 1e-12, 0.0);
        let m = q * Matrix6::from_diagonal(&eig) * q.transpose();
        let j = Matrix6::from_fn(|r, k| 0.5 * (m[(r, k)] + m[(k, r)]) / (d[r] * d[k]));
        let information = info6(&j);
        let reference = reference_gain_dd(&sigma, information.matrix());
        let fixed = prior6(&sigma).gain_nats(&information).unwrap();
        let dynamic = GaussianPrior::try_new(to_faer6(&sigma).as_ref())
            .unwrap()
            .gain_nats(&information.into())
            .unwrap();
        let rel = |x: f64| (x - reference).abs() / reference;
        worst = worst.max(rel(fixed));
        worst_faer = worst_faer.max(rel(dynamic));
        assert!(
            rel(fixed) < 2e-14,
            "trial {trial}: fixed {fixed} vs {reference}"
        );
        assert!(
            rel(dynamic) < 2e-14,
            "trial {trial}: faer {dynamic} vs {reference}"
        );
    }
    eprintln!("worst relative error vs double-double: fixed {worst:e}, faer {worst_faer:e}");
}

// ------------------------------------------------------------------- tangent conventions

fn transform(
    p: &Matrix6<f64>,
    sigma: &Matrix6<f64>,
    j: &Matrix6<f64>,
) -> (Matrix6<f64>, Matrix6<f64>) {
    let p_inv = p.try_inverse().unwrap();
    let s = p * sigma * p.transpose();
    let jj = p_inv.transpose() * j * p_inv;
    ((s + s.transpose()) * 0.5, (jj + jj.transpose()) * 0.5)
}

#[test]
fn d_gain_is_invariant_and_a_e_are_not_under_a_change_of_tangent_convention() {
    let mut rng = rng(17);
    let sigma = random_spd6(&mut rng, 0.3);
    let j = random_information6(&mut rng, 4, 1.0);
    let rotation = Rotation3::from_scaled_axis(Vector3::new(0.4, -0.2, 0.9));
    let t = Vector3::new(0.5, -0.3, 0.8);
    let conventions = [
        ("rotation-first permutation", rotation_first_permutation()),
        ("left perturbation (adjoint)", adjoint(&rotation, &t)),
        (
            "left perturbation, rotation first",
            rotation_first_permutation() * adjoint(&rotation, &t),
        ),
        (
            "millimetres",
            Matrix6::from_diagonal(&Vector6::new(1e3, 1e3, 1e3, 1.0, 1.0, 1.0)),
        ),
    ];
    let unit = vec![1.0; 6];
    let a = Criterion::A {
        weights: unit.clone(),
    };
    let e = Criterion::E { weights: unit };
    let prior = prior6(&sigma);
    let info = info6(&j);
    let d_gain = prior.gain_nats(&info).unwrap();
    let a_gain = a.gain6(&prior, &info).unwrap();
    let e_gain = e.gain6(&prior, &info).unwrap();
    for (name, p) in conventions {
        let (s2, j2) = transform(&p, &sigma, &j);
        let prior2 = prior6(&s2);
        let info2 = info6(&j2);
        assert_relative_eq!(
            prior2.gain_nats(&info2).unwrap(),
            d_gain,
            max_relative = 1e-10
        );
        // The posterior transforms like the prior.
        let post2 = prior2.posterior_covariance(&info2).unwrap();
        let expected = p * prior.posterior_covariance(&info).unwrap() * p.transpose();
        assert!(
            (post2 - expected).amax() <= 1e-8 * expected.amax(),
            "{name}"
        );
        if name.contains("adjoint") || name.contains("millimetres") {
            let a2 = a.gain6(&prior2, &info2).unwrap();
            let e2 = e.gain6(&prior2, &info2).unwrap();
            assert!(
                (a2 - a_gain).abs() > 1e-3 * a_gain,
                "{name}: A {a2} vs {a_gain}"
            );
            assert!(
                (e2 - e_gain).abs() > 1e-3 * e_gain.abs(),
                "{name}: E {e2} vs {e_gain}"
            );
        }
    }
}

// ------------------------------------------------------------------------------- criteria

#[test]
fn task_criterion_with_full_selection_is_the_d_gain_and_ignores_row_mixing() {
    let mut rng = rng(18);
    let sigma = random_spd6(&mut rng, 0.3);
    let j = info6(&random_information6(&mut rng, 3, 1.0));
    let prior = prior6(&sigma);
    let full = Criterion::Task {
        selection: Mat::identity(6, 6),
    };
    assert_relative_eq!(
        full.gain6(&prior, &j).unwrap(),
        prior.gain_nats(&j).unwrap(),
        max_relative = 1e-12
    );
    // T and A T (A invertible) give the same task gain.
    let mut t = Mat::<f64>::zeros(3, 6);
    for i in 0..3 {
        t[(i, i)] = 1.0;
    }
    let a = faer::mat![[2.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.5, 0.0, 3.0]];
    let at = &a * &t;
    let g1 = Criterion::Task { selection: t }.gain6(&prior, &j).unwrap();
    let g2 = Criterion::Task { selection: at }.gain6(&prior, &j).unwrap();
    assert_relative_eq!(g1, g2, max_relative = 1e-12);
    // Information about a subspace is at most the total.
    assert!(g1 > 0.0 && g1 < prior.gain_nats(&j).unwrap());
    // Brute force: marginal covariances of the translation block.
    let post = prior.posterior_covariance(&j).unwrap();
    let before = sigma.fixed_view::<3, 3>(0, 0).determinant().ln() * 0.5;
    let after = post.fixed_view::<3, 3>(0, 0).determinant().ln() * 0.5;
    assert_relative_eq!(g1, before - after, max_relative = 1e-10);
}

#[test]
fn tiny_task_gain_keeps_relative_precision() {
    // Diagonal prior with small variances (logdet of the translation block ~ -83) and a tiny
    // measurement of x only: the task gain on translation is exactly 1/2 ln(1 + q), which a
    // difference of logdets could not resolve (1e-18 against 83).
    let sigma = Matrix6::from_diagonal(&Vector6::new(1e-12, 4e-12, 1e-14, 1e-6, 1e-6, 1e-6));
    let sigma_z = 1e3;
    let j = Information6::try_from_scalar_measurement(&Vector6::x(), sigma_z).unwrap();
    let q = 1e-12 / (sigma_z * sigma_z);
    let mut t = Mat::<f64>::zeros(3, 6);
    for i in 0..3 {
        t[(i, i)] = 1.0;
    }
    let task = Criterion::Task { selection: t };
    let prior = prior6(&sigma);
    assert_relative_eq!(
        task.gain6(&prior, &j).unwrap(),
        0.5 * q.ln_1p(),
        max_relative = 1e-12
    );
    let dynamic = task.gain(&prior.to_dynamic(), &j.into()).unwrap();
    assert!((0.0..1e-15).contains(&dynamic), "faer path: {dynamic}");
    // A selection of rotation only learns nothing from it.
    let mut rot = Mat::<f64>::zeros(3, 6);
    for i in 0..3 {
        rot[(i, 3 + i)] = 1.0;
    }
    let none = Criterion::Task { selection: rot }
        .gain6(&prior, &j)
        .unwrap();
    assert!(none.abs() < 1e-30, "{none}");
}

#[test]
fn a_and_e_criteria_match_brute_force() {
    let mut rng = rng(19);
    let sigma = random_spd6(&mut rng, 0.3);
    let j = info6(&random_information6(&mut rng, 5, 1.0));
    let prior = prior6(&sigma);
    let weights = vec![100.0, 100.0, 100.0, 4.0, 4.0, 4.0];
    let post = prior.posterior_covariance(&j).unwrap();
    let w = Matrix6::from_diagonal(&Vector6::from_fn(|i, _| weights[i]));
    let expected_a = (w * sigma).trace() - (w * post).trace();
    let a = Criterion::A {
        weights: weights.clone(),
    };
    assert_relative_eq!(
        a.gain6(&prior, &j).unwrap(),
        expected_a,
        max_relative = 1e-10
    );
    let w_inv_half = Matrix6::from_diagonal(&Vector6::from_fn(|i, _| 1.0 / weights[i].sqrt()));
    let lam = |s: &Matrix6<f64>| {
        (w_inv_half * s.try_inverse().unwrap() * w_inv_half)
            .symmetric_eigenvalues()
            .min()
    };
    let expected_e = lam(&post) - lam(&sigma);
    let e = Criterion::E { weights };
    assert_relative_eq!(
        e.gain6(&prior, &j).unwrap(),
        expected_e,
        max_relative = 1e-9
    );
}

// --------------------------------------------------------------------------------- errors

#[test]
fn bad_inputs_are_errors_that_name_the_problem() {
    let mut sigma = Matrix6::identity();
    sigma[(3, 3)] = -1.0;
    let err = GaussianPrior6::try_new(&sigma).unwrap_err();
    assert_eq!(
        err,
        FisherError::NotPositiveDefinite {
            matrix: "sigma",
            pivot: 3,
            pivot_value: Some(-1.0)
        }
    );
    assert!(err.to_string().contains("pivot 3"), "{err}");

    let err = GaussianPrior::try_new(
        faer::mat![[1.0, 0.0, 0.0], [0.0, 1.0, 2.0], [0.0, 2.0, 1.0]].as_ref(),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            FisherError::NotPositiveDefinite {
                matrix: "sigma",
                pivot: 2,
                ..
            }
        ),
        "{err}"
    );

    let mut j = Matrix6::identity();
    j[(4, 1)] = f64::NAN;
    assert!(matches!(
        Information6::try_new(&j),
        Err(FisherError::NonFinite {
            matrix: "information",
            row: 4,
            col: 1,
            ..
        })
    ));
    let mut j = Matrix6::identity();
    j[(2, 5)] = 0.1;
    assert!(matches!(
        Information6::try_new(&j),
        Err(FisherError::NotSymmetric { row: 5, col: 2, .. })
    ));
    let mut j = Matrix6::identity();
    j[(0, 1)] = 2.0;
    j[(1, 0)] = 2.0;
    match Information6::try_new(&j) {
        Err(FisherError::NotPositiveSemidefinite {
            min_eigenvalue: Some(min_eigenvalue),
            ..
        }) => {
            assert_relative_eq!(min_eigenvalue, -1.0, max_relative = 1e-12);
        }
        other => panic!("expected NotPositiveSemidefinite, got {other:?}"),
    }
    // Negative eigenvalues of the correlation matrix within PSD_REL_TOL are accepted and give a
    // non-negative gain (here -1e-12, from a correlation of 1 + 1e-12).
    let mut j = Matrix6::zeros();
    j[(0, 0)] = 1.0;
    j[(1, 1)] = 4.0;
    j[(0, 1)] = 2.0 * (1.0 + 1e-12);
    j[(1, 0)] = j[(0, 1)];
    let j = Information6::try_new(&j).unwrap();
    assert!(prior6(&Matrix6::identity()).gain_nats(&j).unwrap() >= 0.0);
    // A negative diagonal entry is never rounding (a diagonal entry of J = sum g g^T is a sum of
    // squares), however small: it is named.
    let mut j = Matrix6::zeros();
    j[(0, 0)] = 1.0;
    j[(1, 1)] = -1e-12;
    assert_eq!(
        Information6::try_new(&j),
        Err(FisherError::NegativeDiagonal {
            matrix: "information",
            index: 1,
            value: -1e-12
        })
    );
    // A zero diagonal entry in a non-zero row: the 2x2 minor is negative.
    let mut j = Matrix6::zeros();
    j[(0, 0)] = 1.0;
    j[(2, 0)] = 1e-30;
    j[(0, 2)] = 1e-30;
    let err = Information6::try_new(&j).unwrap_err();
    assert_eq!(
        err,
        FisherError::ZeroDiagonalCoupling {
            matrix: "information",
            index: 2,
            col: 0,
            value: 1e-30
        }
    );
    assert!(err.to_string().contains("entry (2, 0) is 1e-30"), "{err}");
    // Zero rows are fine: no information along those axes.
    let mut j = Matrix6::zeros();
    j[(3, 3)] = 1.0;
    assert!(Information6::try_new(&j).is_ok());

    let mut sigma = Matrix6::identity();
    sigma[(0, 0)] = f64::INFINITY;
    assert!(matches!(
        GaussianPrior6::try_new(&sigma),
        Err(FisherError::NonFinite { row: 0, col: 0, .. })
    ));

    let prior3 = GaussianPrior::try_new(Mat::<f64>::identity(3, 3).as_ref()).unwrap();
    let j4 = Information::zero(4);
    assert!(matches!(
        prior3.gain_nats(&j4),
        Err(FisherError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        GaussianPrior::try_new(Mat::<f64>::zeros(2, 3).as_ref()),
        Err(FisherError::DimensionMismatch {
            matrix: "sigma",
            ..
        })
    ));

    let h = faer::mat![[1.0, 0.0, 0.0]];
    assert!(matches!(
        prior3.measurement_gain_nats(h.as_ref(), faer::mat![[-1.0]].as_ref()),
        Err(FisherError::NotPositiveDefinite {
            matrix: "r",
            pivot: 0,
            ..
        })
    ));
    assert!(matches!(
        prior3.measurement_gain_nats(h.as_ref(), Mat::<f64>::identity(2, 2).as_ref()),
        Err(FisherError::DimensionMismatch { matrix: "r", .. })
    ));

    let a = Criterion::A {
        weights: vec![1.0, 1.0, -2.0],
    };
    assert!(matches!(
        a.gain(&prior3, &Information::zero(3)),
        Err(FisherError::InvalidWeight { index: 2, .. })
    ));
    let task = Criterion::Task {
        selection: faer::mat![[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
    };
    assert!(matches!(
        task.gain(&prior3, &Information::zero(3)),
        Err(FisherError::NotPositiveDefinite { .. })
    ));

    // The measurement-space form accepts a singular prior but not an indefinite one. The
    // eigenvalue reported is that of the correlation matrix [[1, 2], [2, 1]] (its second
    // axis is in other units).
    let indefinite = faer::mat![[1.0, 200.0], [200.0, 1e4]];
    let h2 = faer::mat![[1.0, 1.0]];
    let r1 = faer::mat![[1.0]];
    match measurement_space_gain_nats(indefinite.as_ref(), h2.as_ref(), r1.as_ref()) {
        Err(FisherError::NotPositiveSemidefinite {
            matrix: "sigma",
            min_eigenvalue: Some(min_eigenvalue),
            ..
        }) => {
            assert_relative_eq!(min_eigenvalue, -1.0, max_relative = 1e-12);
        }
        other => panic!("expected NotPositiveSemidefinite, got {other:?}"),
    }
    let negative = faer::mat![[1.0, 0.0], [0.0, -0.5]];
    assert!(matches!(
        measurement_space_gain_nats(negative.as_ref(), h2.as_ref(), r1.as_ref()),
        Err(FisherError::NegativeDiagonal {
            matrix: "sigma",
            index: 1,
            ..
        })
    ));

    // Finite but extreme inputs that overflow are errors, not NaN or inf.
    let huge = prior6(&Matrix6::from_diagonal_element(1e300));
    let j = info6(&Matrix6::from_diagonal_element(1e300));
    assert!(matches!(
        huge.gain_nats(&j),
        Err(FisherError::NonFiniteResult { .. })
    ));
}

// ----------------------------------------------------------------------- property tests

fn matrix6_strategy() -> impl Strategy<Value = Matrix6<f64>> {
    proptest::collection::vec(-1.0f64..1.0, 36).prop_map(Matrix6::from_iterator)
}

fn spd6_strategy() -> impl Strategy<Value = Matrix6<f64>> {
    (matrix6_strategy(), 0.01f64..1.0)
        .prop_map(|(b, scale)| (b * b.transpose() + Matrix6::from_diagonal_element(0.05)) * scale)
}

fn views_strategy(max: usize) -> impl Strategy<Value = Vec<Matrix6<f64>>> {
    proptest::collection::vec(
        proptest::collection::vec(-2.0f64..2.0, 12).prop_map(|v| {
            // Rank-2 information of one view.
            let h1 = Vector6::from_fn(|i, _| v[i]);
            let h2 = Vector6::from_fn(|i, _| v[6 + i]);
            h1 * h1.transpose() + h2 * h2.transpose()
        }),
        1..max,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn gain_is_nonnegative_monotone_and_order_independent(
        sigma in spd6_strategy(),
        views in views_strategy(6),
    ) {
        let prior = prior6(&sigma);
        let infos: Vec<Information6> = views.iter().map(info6).collect();
        let mut previous = 0.0;
        for k in 1..=infos.len() {
            let g = prior.set_gain_nats(&infos[..k]).unwrap();
            prop_assert!(g >= 0.0);
            prop_assert!(g >= previous - 1e-12 * (1.0 + g), "gain dropped: {} -> {}", previous, g);
            previous = g;
        }
        // Conditioning view by view, forwards and backwards, gives the same total and posterior.
        let mut forward = prior;
        let mut backward = prior;
        let total_f: f64 = infos.iter().map(|j| forward.condition(j).unwrap()).sum();
        let total_b: f64 = infos.iter().rev().map(|j| backward.condition(j).unwrap()).sum();
        prop_assert!((total_f - previous).abs() <= 1e-10 * (1.0 + previous));
        prop_assert!((total_b - previous).abs() <= 1e-10 * (1.0 + previous));
        let (cf, cb) = (forward.covariance(), backward.covariance());
        prop_assert!((cf - cb).abs().max() <= 1e-9 * sigma.abs().max());
    }

    #[test]
    fn gain_has_diminishing_returns(
        sigma in spd6_strategy(),
        views in views_strategy(7),
        extra in views_strategy(2),
        split in 0usize..7,
    ) {
        // A ⊆ B = all views; A = a prefix of them.
        let prior = prior6(&sigma);
        let b: Vec<Information6> = views.iter().map(info6).collect();
        let a = &b[..split.min(b.len())];
        let v = info6(&extra[0]);
        let gain_a = prior.marginal_gain_nats(a, &v).unwrap();
        let gain_b = prior.marginal_gain_nats(&b, &v).unwrap();
        prop_assert!(gain_b <= gain_a + 1e-10 * (1.0 + gain_a), "{} > {}", gain_b, gain_a);
        prop_assert!(gain_b >= 0.0);
    }

    #[test]
    fn d_gain_is_invariant_under_random_reparametrisation(
        sigma in spd6_strategy(),
        views in views_strategy(3),
        p in matrix6_strategy(),
    ) {
        let p = p + Matrix6::from_diagonal_element(3.0); // diagonally dominant: invertible
        let j: Matrix6<f64> = views.iter().sum();
        let g = prior6(&sigma).gain_nats(&info6(&j)).unwrap();
        let (s2, j2) = transform(&p, &sigma, &j);
        let g2 = prior6(&s2).gain_nats(&info6(&j2)).unwrap();
        prop_assert!((g - g2).abs() <= 1e-9 * (1.0 + g), "{} vs {}", g, g2);
    }

    #[test]
    fn fixed_and_faer_paths_agree(sigma in spd6_strategy(), views in views_strategy(3)) {
        let j = info6(&views.iter().sum());
        let fixed = prior6(&sigma).score_view(&j).unwrap();
        let dyn_prior = GaussianPrior::try_new(to_faer6(&sigma).as_ref()).unwrap();
        let (gain, std) = dyn_prior.score_view(&j.into()).unwrap();
        prop_assert!((fixed.gain_nats - gain).abs() <= 1e-12 * (1.0 + gain));
        for i in 0..6 {
            prop_assert!((fixed.posterior_std[i] - std[i]).abs() <= 1e-12 * std[i]);
        }
    }
}

// ------------------------------------------------------------------ with the accumulator

#[test]
fn accumulated_information_passes_validation_and_matches_the_measurement_space_gain() {
    // 50 points with random 2x6 pixel Jacobians and random 2x2 noise covariances: the streamed
    // J = sum H_i^T R_i^-1 H_i must validate, and its state-space gain must equal the
    // measurement-space gain of the stacked 100x6 H with block-diagonal R.
    let mut rng = rng(21);
    let points = 50;
    let mut acc = fisher::accumulate::InformationAccumulator::new();
    let mut h_stacked = Mat::<f64>::zeros(2 * points, 6);
    let mut r_blocks = Mat::<f64>::zeros(2 * points, 2 * points);
    for p in 0..points {
        let d_uv_d_xi = nalgebra::Matrix2x6::from_fn(|_, _| normal(&mut rng) * 300.0);
        let a = nalgebra::Matrix2::from_fn(|_, _| normal(&mut rng));
        let r = a * a.transpose() + nalgebra::Matrix2::identity() * 0.5;
        acc.add(&d_uv_d_xi, &r.try_inverse().unwrap());
        for i in 0..2 {
            for c in 0..6 {
                h_stacked[(2 * p + i, c)] = d_uv_d_xi[(i, c)];
            }
            for k in 0..2 {
                r_blocks[(2 * p + i, 2 * p + k)] = r[(i, k)];
            }
        }
    }
    let j = Information6::try_new(&acc.finish()).unwrap();
    let sigma = random_spd6(&mut rng, 0.05);
    let state = prior6(&sigma).gain_nats(&j).unwrap();
    let measurement = measurement_space_gain_nats(
        to_faer6(&sigma).as_ref(),
        h_stacked.as_ref(),
        r_blocks.as_ref(),
    )
    .unwrap();
    assert!(
        state > 10.0,
        "a 50-point view should be informative: {state}"
    );
    assert_relative_eq!(state, measurement, max_relative = 1e-11);
}

/// The kernel-information check (one branch-free pass, then the located error) names
/// the first non-finite entry, wherever it is, and keeps a finite matrix's bits (an
/// exactly symmetric one as it is, another symmetrised).
#[test]
fn kernel_information_locates_every_non_finite_entry() {
    let h = Vector6::new(1.0, -0.5, 0.25, 3.0, 0.0, 2.0);
    let base = h * h.transpose() + Matrix6::from_diagonal_element(0.5);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for r in 0..6 {
            for c in 0..6 {
                let mut j = base;
                j[(r, c)] = bad;
                // Column-major walk: the first non-finite entry is this one.
                match Information6::try_from_sum_of_outer_products(&j) {
                    Err(FisherError::NonFinite {
                        matrix: "information",
                        row,
                        col,
                        ..
                    }) => assert_eq!((row, col), (r, c)),
                    other => panic!("({r}, {c}) = {bad}: {other:?}"),
                }
            }
        }
    }
    let ok = Information6::try_from_sum_of_outer_products(&base).unwrap();
    assert_eq!(ok.matrix(), &base);
    let mut skew = base;
    skew[(0, 3)] += 0.25;
    let ok = Information6::try_from_sum_of_outer_products(&skew).unwrap();
    assert_eq!(ok.matrix()[(0, 3)], base[(0, 3)].midpoint(skew[(0, 3)]));
    assert_eq!(ok.matrix()[(3, 0)], ok.matrix()[(0, 3)]);
}
