//! Covariance conversions: exact round trips, and Monte Carlo confirmation
//! (sample ξ ~ N(0, Σ) under our right perturbation, map the sampled poses
//! through the exact definition of the other convention, re-estimate).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common::{assert_close, assert_covariance_matches, sample_covariance};
use pose_belief::{Matrix6, PoseGaussian, Se3, So3, Vector3, Vector6, covariance};
use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;

/// Samples per Monte Carlo test: entries are then within ~1% (one standard
/// error) of the prediction; the tests allow 5 standard errors.
const N_SAMPLES: usize = 20_000;
/// Standard errors allowed per entry (a 5σ event has probability ~6e-7).
const K_SIGMA: f64 = 5.0;
/// Allowance for second-order terms, relative to `sqrt(Σii Σjj)`: the
/// covariance below has standard deviations of 4e-3 to 1e-2, so neglected
/// terms are of that relative order.
const SECOND_ORDER: f64 = 1e-2;

/// A mean far from the origin and rotated, so that lever-arm terms matter.
fn mean() -> Se3 {
    Se3::exp(&Vector6::new(1.5, -2.0, 0.7, 0.4, -0.9, 1.3))
}

/// A full (correlated) covariance with standard deviations 4e-3 to 1e-2.
fn cov() -> Matrix6<f64> {
    let a = Matrix6::from_fn(|r, c| {
        let x = ((r * 5 + c * 3) % 7) as f64 - 3.0;
        if r == c { 4.0 + r as f64 } else { 0.6 * x }
    }) * 1e-3;
    a * a.transpose()
}

fn samples(f: impl Fn(&Se3) -> Vector6<f64>, seed: u64) -> Vec<Vector6<f64>> {
    let g = PoseGaussian::try_new(mean(), cov()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    (0..N_SAMPLES).map(|_| f(&g.sample(&mut rng))).collect()
}

fn poses() -> Vec<Se3> {
    vec![
        Se3::identity(),
        mean(),
        Se3::exp(&Vector6::new(
            -3.0,
            0.1,
            10.0,
            0.0,
            std::f64::consts::PI - 1e-6,
            0.0,
        )),
        Se3::from_translation(Vector3::new(0.0, 5.0, 0.0)),
    ]
}

#[test]
fn round_trips_are_exact() {
    let c = cov();
    for t in poses() {
        let back = covariance::right_from_left(&t, &covariance::left_from_right(&t, &c));
        assert_close(back.as_slice(), c.as_slice(), 1e-12, "left");
        let back = covariance::right_from_ros_parent_frame(
            &t,
            &covariance::ros_parent_frame_from_right(&t, &c),
        );
        assert_close(back.as_slice(), c.as_slice(), 1e-14, "ros parent");
        let inv = covariance::right_of_inverse(&t, &c);
        let back = covariance::right_of_inverse(&t.inverse(), &inv);
        assert_close(back.as_slice(), c.as_slice(), 1e-12, "inverse twice");
        let t_ow = Se3::exp(&Vector6::new(0.3, 0.2, -0.1, 0.5, 0.1, -0.2));
        let left = covariance::left_from_right(&t, &c);
        let back =
            covariance::left_in_frame(&t_ow.inverse(), &covariance::left_in_frame(&t_ow, &left));
        assert_close(
            back.as_slice(),
            left.as_slice(),
            1e-12,
            "left in frame and back",
        );
    }
    // Permutations and the identity maps are bit-exact.
    assert_eq!(
        covariance::right_from_gtsam(&covariance::gtsam_from_right(&c)),
        c
    );
    assert_eq!(
        covariance::right_from_ros_child_frame(&covariance::ros_child_frame_from_right(&c)),
        c
    );
    assert_eq!(covariance::from_row_major(&covariance::to_row_major(&c)), c);
}

#[test]
fn gtsam_block_layout() {
    // GTSAM ξ = [ω; v]: its (0..3, 0..3) block is our rotation block.
    let c = cov();
    let g = covariance::gtsam_from_right(&c);
    for r in 0..3 {
        for k in 0..3 {
            assert_eq!(g[(r, k)], c[(r + 3, k + 3)]);
            assert_eq!(g[(r + 3, k + 3)], c[(r, k)]);
            assert_eq!(g[(r, k + 3)], c[(r + 3, k)]);
        }
    }
    // A GTSAM-style retract (Expmap([ω; v]) with translation J_l(ω) v,
    // Pose3.cpp) applied on the right equals ours after the permutation.
    let xi = Vector6::new(0.1, 0.2, 0.3, -0.4, 0.5, 0.6);
    let p = covariance::rotation_first_permutation();
    let v_gtsam = p * xi; // [ω; v]
    let omega = Vector3::new(v_gtsam[0], v_gtsam[1], v_gtsam[2]);
    let v = Vector3::new(v_gtsam[3], v_gtsam[4], v_gtsam[5]);
    let gtsam_exp = Se3::from_parts(So3::exp(&omega), So3::left_jacobian(&omega) * v);
    assert_close(
        gtsam_exp.to_homogeneous().as_slice(),
        Se3::exp(&xi).to_homogeneous().as_slice(),
        1e-15,
        "GTSAM Expmap",
    );
}

#[test]
fn monte_carlo_left_from_right() {
    // Left perturbation: T = Exp(ξ_l) T̄, so ξ_l = Log(T T̄⁻¹).
    let m_inv = mean().inverse();
    let s = samples(|t| t.compose(&m_inv).log(), 11);
    let predicted = covariance::left_from_right(&mean(), &cov());
    assert_covariance_matches(
        &sample_covariance(&s),
        &predicted,
        N_SAMPLES,
        K_SIGMA,
        SECOND_ORDER,
        "left",
    );
    // And back: the right covariance re-estimated from left samples.
    let back = covariance::right_from_left(&mean(), &sample_covariance(&s));
    assert_covariance_matches(
        &back,
        &cov(),
        N_SAMPLES,
        K_SIGMA,
        SECOND_ORDER,
        "right from left",
    );
    // The lever arm makes the left covariance genuinely different.
    assert!((predicted - cov()).amax() > cov().amax());
}

#[test]
fn monte_carlo_inverse() {
    // T⁻¹ = T̄⁻¹ Exp(ξ_inv), so ξ_inv = Log(T̄ T⁻¹).
    let m = mean();
    let s = samples(|t| m.compose(&t.inverse()).log(), 12);
    let predicted = covariance::right_of_inverse(&m, &cov());
    assert_covariance_matches(
        &sample_covariance(&s),
        &predicted,
        N_SAMPLES,
        K_SIGMA,
        SECOND_ORDER,
        "inverse",
    );
    let g = PoseGaussian::try_new(m, cov()).unwrap().inverse().unwrap();
    assert_close(
        g.covariance().as_slice(),
        predicted.as_slice(),
        1e-15,
        "PoseGaussian::inverse",
    );
    assert_close(
        g.mean().to_homogeneous().as_slice(),
        m.inverse().to_homogeneous().as_slice(),
        1e-15,
        "inverse mean",
    );
}

#[test]
fn monte_carlo_ros_parent_frame() {
    // Parent-frame reading: δp = t − t̄, Exp(δθ) = R R̄ᵀ.
    let m = mean();
    let s = samples(
        |t| {
            let dp = t.translation() - m.translation();
            let dtheta = t.rotation().compose(&m.rotation().inverse()).log();
            Vector6::new(dp.x, dp.y, dp.z, dtheta.x, dtheta.y, dtheta.z)
        },
        13,
    );
    let predicted = covariance::ros_parent_frame_from_right(&m, &cov());
    assert_covariance_matches(
        &sample_covariance(&s),
        &predicted,
        N_SAMPLES,
        K_SIGMA,
        SECOND_ORDER,
        "ros parent",
    );
    // It is not the SE(3) left covariance (no [t]× coupling).
    let left = covariance::left_from_right(&m, &cov());
    assert!((left - predicted).amax() > cov().amax());
}

#[test]
fn monte_carlo_ros_child_frame() {
    // Child-frame reading: δp = R̄ᵀ (t − t̄), Exp(δθ) = R̄ᵀ R.
    let m = mean();
    let s = samples(
        |t| {
            let dp = m
                .rotation()
                .inverse()
                .act(&(t.translation() - m.translation()));
            let dtheta = m.rotation().inverse().compose(t.rotation()).log();
            Vector6::new(dp.x, dp.y, dp.z, dtheta.x, dtheta.y, dtheta.z)
        },
        14,
    );
    let predicted = covariance::ros_child_frame_from_right(&cov());
    assert_covariance_matches(
        &sample_covariance(&s),
        &predicted,
        N_SAMPLES,
        K_SIGMA,
        SECOND_ORDER,
        "ros child",
    );
}

#[test]
fn change_of_frame_right_unchanged_left_transformed() {
    let t_other_world = Se3::exp(&Vector6::new(4.0, -1.0, 2.0, -0.7, 0.2, 0.9));
    let m = mean();
    let new_mean = t_other_world.compose(&m);
    // Right perturbation: Log(new_mean⁻¹ · T_ow T) has the original covariance.
    let s = samples(
        |t| new_mean.inverse().compose(&t_other_world.compose(t)).log(),
        15,
    );
    let right = covariance::right_in_frame(&t_other_world, &cov());
    assert_eq!(right, cov());
    assert_covariance_matches(
        &sample_covariance(&s),
        &right,
        N_SAMPLES,
        K_SIGMA,
        SECOND_ORDER,
        "right in frame",
    );
    // Exactly, sample by sample (not just in distribution).
    let g = PoseGaussian::try_new(m, cov()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(16);
    for _ in 0..100 {
        let t = g.sample(&mut rng);
        let before = m.inverse().compose(&t).log();
        let after = new_mean.inverse().compose(&t_other_world.compose(&t)).log();
        assert_close(
            after.as_slice(),
            before.as_slice(),
            1e-9,
            "per-sample invariance",
        );
    }
    let h = g.in_frame(&t_other_world);
    assert_eq!(h.covariance(), g.covariance());
    // Left perturbation: transformed by Ad(T_ow).
    let s = samples(
        |t| t_other_world.compose(t).compose(&new_mean.inverse()).log(),
        17,
    );
    let left = covariance::left_in_frame(&t_other_world, &covariance::left_from_right(&m, &cov()));
    assert_close(
        left.as_slice(),
        covariance::left_from_right(&new_mean, &cov()).as_slice(),
        1e-12,
        "left in frame = left of the moved mean",
    );
    assert_covariance_matches(
        &sample_covariance(&s),
        &left,
        N_SAMPLES,
        K_SIGMA,
        SECOND_ORDER,
        "left in frame",
    );
}

mod properties {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed};

    fn config() -> Config {
        Config {
            cases: 128,
            rng_seed: RngSeed::Fixed(0xc05a_2026),
            failure_persistence: None,
            ..Config::default()
        }
    }

    fn pose() -> impl Strategy<Value = Se3> {
        prop::array::uniform6(-2.0..2.0f64).prop_map(|a| Se3::exp(&Vector6::from(a)))
    }

    proptest! {
        #![proptest_config(config())]

        #[test]
        fn round_trips_for_random_poses(t in pose(), seed in 0u64..1000) {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let a = Matrix6::from_fn(|_, _| rand_distr::Distribution::<f64>::sample(&rand_distr::StandardNormal, &mut rng));
            let c = a * a.transpose();
            let back = covariance::right_from_left(&t, &covariance::left_from_right(&t, &c));
            assert_close(back.as_slice(), c.as_slice(), 1e-11, "left");
            let back = covariance::right_from_ros_parent_frame(&t, &covariance::ros_parent_frame_from_right(&t, &c));
            assert_close(back.as_slice(), c.as_slice(), 1e-13, "ros");
            let back = covariance::right_of_inverse(&t.inverse(), &covariance::right_of_inverse(&t, &c));
            assert_close(back.as_slice(), c.as_slice(), 1e-11, "inverse");
            prop_assert_eq!(covariance::right_from_gtsam(&covariance::gtsam_from_right(&c)), c);
            // GTSAM's adjoint is ours with the blocks permuted.
            let p = covariance::rotation_first_permutation();
            let ad_gtsam = p * t.adjoint() * p;
            for r in 0..3 {
                for k in 0..3 {
                    prop_assert_eq!(ad_gtsam[(r, k + 3)], 0.0);
                }
            }
        }
    }
}
