//! Ranking: closed forms, invariances, parallel determinism, unseen views,
//! validation.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests: a failure should abort.

use crate::common;

use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
use nalgebra::{Matrix2, Matrix6, Point3, Vector3};
use nbv::NbvError;
use nbv::problem::{Candidate, ViewProblem};
use nbv::progress::{PROGRESS_CHUNK_VIEWS, Progress};
use nbv::rank::{RankOptions, Ranking};
use nbv::select::{SelectOptions, SelectionAlgorithm};
use pose_belief::{PoseGaussian, Se3, So3};
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

fn px(sigma_px: f64) -> PixelNoise {
    PixelNoise::try_new(sigma_px).unwrap()
}

fn pinhole() -> Camera {
    Camera::pinhole(
        PinholeIntrinsics::try_new(600.0, 580.0, 320.0, 240.0, 640, 480).unwrap(),
        0.1,
    )
    .unwrap()
}

fn random_covariance(rng: &mut StdRng) -> Matrix6<f64> {
    let a = Matrix6::from_fn(|_, _| rng.random_range(-0.05..0.05));
    a * a.transpose() + Matrix6::identity() * 1e-4
}

#[test]
fn single_point_on_the_axis_matches_the_closed_form() {
    // Object origin on the optical axis at depth d, camera at the world origin:
    // H = diag(fx/d, fy/d) on (ρx, ρy) and zero elsewhere, so by Sylvester
    // g = ½ logdet(I₂ + H Σ Hᵀ / σ²) with the (ρx, ρy) block of Σ.
    let mut rng = StdRng::seed_from_u64(11);
    for _ in 0..20 {
        let d = rng.random_range(0.5..5.0);
        let sigma_px = rng.random_range(0.3..3.0);
        let cov = random_covariance(&mut rng);
        let belief =
            PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, d)), cov).unwrap();
        let points = ObjectPoints::try_new(&[Point3::origin()], None).unwrap();
        let problem = ViewProblem::try_new(
            vec![Candidate::new("c", Se3::identity())],
            pinhole(),
            px(sigma_px),
            belief,
            points,
        )
        .unwrap();
        let view = &problem.rank(&RankOptions::default()).unwrap().views[0];
        let h = Matrix2::new(600.0 / d, 0.0, 0.0, 580.0 / d);
        let block = cov.fixed_view::<2, 2>(0, 0).into_owned();
        let m = Matrix2::identity() + h * block * h.transpose() / (sigma_px * sigma_px);
        approx::assert_relative_eq!(
            view.gain_nats,
            0.5 * m.determinant().ln(),
            max_relative = 1e-10
        );
        assert_eq!(view.seen, 1);
        // Posterior: (Σ⁻¹ + J)⁻¹ with J = Hᵀ H / σ² on the first two axes.
        let mut j = Matrix6::zeros();
        j[(0, 0)] = (600.0 / d / sigma_px).powi(2);
        j[(1, 1)] = (580.0 / d / sigma_px).powi(2);
        let post = (cov.try_inverse().unwrap() + j).try_inverse().unwrap();
        for axis in 0..6 {
            approx::assert_relative_eq!(
                view.posterior_std[axis],
                post[(axis, axis)].sqrt(),
                max_relative = 1e-8
            );
        }
    }
}

#[test]
fn gain_agrees_with_the_information_form_on_a_generated_scene() {
    let problem = common::sphere_scene(60, 40, true);
    let cov = *problem.belief().covariance();
    let precision = cov.try_inverse().unwrap();
    let ranking = problem.rank(&RankOptions::default()).unwrap();
    for view in &ranking.views {
        let (j, seen) = problem.view_information(view.index).unwrap();
        assert_eq!(seen, view.seen);
        let direct = 0.5 * ((precision + j).determinant().ln() - precision.determinant().ln());
        approx::assert_relative_eq!(view.gain_nats, direct, max_relative = 1e-9, epsilon = 1e-12);
        assert!(view.gain_nats >= 0.0);
    }
    let expected_entropy = 3.0 * (2.0 * std::f64::consts::PI * std::f64::consts::E).ln()
        + 0.5 * cov.determinant().ln();
    approx::assert_relative_eq!(
        ranking.prior_entropy_nats,
        expected_entropy,
        max_relative = 1e-12
    );
}

#[test]
fn ranking_is_sorted_and_complete() {
    let problem = common::sphere_scene(50, 80, true)
        .with_current_view(Some(Se3::identity()))
        .unwrap()
        .with_lambda(0.7)
        .unwrap();
    let ranking = problem.rank(&RankOptions::default()).unwrap();
    assert_eq!(ranking.views.len(), 80);
    for w in ranking.views.windows(2) {
        assert!(w[0].score > w[1].score || (w[0].score == w[1].score && w[0].id < w[1].id));
    }
    for v in &ranking.views {
        approx::assert_relative_eq!(v.score, v.gain_nats - 0.7 * v.cost);
        approx::assert_relative_eq!(v.cost, problem.cost(v.index).unwrap());
    }
}

#[test]
fn parallel_equals_serial_bitwise() {
    let problem = common::sphere_scene(120, 300, true)
        .with_current_view(Some(Se3::identity()))
        .unwrap()
        .with_lambda(0.2)
        .unwrap();
    let serial = problem.rank(&RankOptions::with_threads(Some(1))).unwrap();
    for threads in [None, Some(0), Some(2), Some(3)] {
        let other = problem.rank(&RankOptions::with_threads(threads)).unwrap();
        assert_eq!(serial, other, "{threads:?}");
        for (a, b) in serial.views.iter().zip(&other.views) {
            assert_eq!(a.gain_nats.to_bits(), b.gain_nats.to_bits());
            assert_eq!(a.score.to_bits(), b.score.to_bits());
        }
    }
    for algorithm in [
        SelectionAlgorithm::Greedy,
        SelectionAlgorithm::LazyGreedy,
        SelectionAlgorithm::DistortedGreedy,
    ] {
        let options = SelectOptions::new(5).with_algorithm(algorithm);
        let serial = problem.select(&options.with_threads(Some(1))).unwrap();
        let parallel = problem.select(&options.with_threads(Some(2))).unwrap();
        assert_eq!(serial, parallel, "{algorithm:?}");
    }
}

/// Records progress reports, failing if the callback is ever entered by two
/// threads at once.
#[derive(Default)]
struct Recorder {
    reports: Mutex<Vec<Progress>>,
    inside: AtomicBool,
}

impl Recorder {
    fn record(&self, p: Progress) {
        assert!(
            !self.inside.swap(true, Ordering::SeqCst),
            "callback re-entered"
        );
        self.reports.lock().unwrap().push(p);
        self.inside.store(false, Ordering::SeqCst);
    }

    /// Checks the reports and returns them: strictly increasing `done`, the
    /// same `total` throughout, the last one complete.
    fn checked(self, total: usize) -> Vec<usize> {
        let reports = self.reports.into_inner().unwrap();
        assert!(!reports.is_empty());
        assert!(reports.iter().all(|p| p.total == total), "{reports:?}");
        let done: Vec<usize> = reports.iter().map(|p| p.done).collect();
        assert!(done.windows(2).all(|w| w[0] < w[1]), "{done:?}");
        assert_eq!(done.last(), Some(&total));
        done
    }
}

fn assert_rankings_bitwise_equal(a: &Ranking, b: &Ranking) {
    assert_eq!(a, b);
    for (x, y) in a.views.iter().zip(&b.views) {
        assert_eq!(x.gain_nats.to_bits(), y.gain_nats.to_bits());
        assert_eq!(x.score.to_bits(), y.score.to_bits());
        for (s, t) in x.posterior_std.iter().zip(&y.posterior_std) {
            assert_eq!(s.to_bits(), t.to_bits());
        }
    }
}

#[test]
fn rank_progress_is_monotone_complete_and_changes_nothing() {
    let views = 300;
    let problem = common::sphere_scene(30, views, true)
        .with_lambda(0.2)
        .unwrap();
    for threads in [Some(1), Some(2)] {
        let options = RankOptions::with_threads(threads);
        let plain = problem.rank(&options).unwrap();
        let recorder = Recorder::default();
        let hooked = problem
            .rank_with_progress(&options, &|p| recorder.record(p))
            .unwrap();
        assert_rankings_bitwise_equal(&plain, &hooked);
        let done = recorder.checked(views);
        if threads == Some(1) {
            // Serially: every full chunk, then the remainder.
            let expected: Vec<usize> = (PROGRESS_CHUNK_VIEWS..views)
                .step_by(PROGRESS_CHUNK_VIEWS)
                .chain([views])
                .collect();
            assert_eq!(done, expected);
        }
    }
}

#[test]
fn select_progress_is_monotone_complete_and_changes_nothing() {
    let views = 200;
    let problem = common::sphere_scene(30, views, true)
        .with_lambda(0.1)
        .unwrap();
    for threads in [Some(1), Some(2)] {
        for algorithm in [
            SelectionAlgorithm::Greedy,
            SelectionAlgorithm::LazyGreedy,
            SelectionAlgorithm::DistortedGreedy,
        ] {
            let options = SelectOptions::new(4)
                .with_algorithm(algorithm)
                .with_threads(threads);
            let plain = problem.select(&options).unwrap();
            let recorder = Recorder::default();
            let hooked = problem
                .select_with_progress(&options, &|p| recorder.record(p))
                .unwrap();
            assert_eq!(plain, hooked, "{algorithm:?} {threads:?}");
            assert_eq!(
                plain.total_gain_nats.to_bits(),
                hooked.total_gain_nats.to_bits()
            );
            assert_eq!(plain.picks.len(), 4);
            recorder.checked(views);
        }
    }
}

#[test]
fn progress_of_a_failing_run_stops_short() {
    // A cost model that fails on the last view only: the error comes back,
    // and the callback, which has seen the earlier chunks, never claims that
    // every view was scored.
    let base = common::sphere_scene(10, 100, true);
    let last = *base
        .candidates()
        .last()
        .unwrap()
        .t_world_camera
        .translation();
    let problem = base.with_cost_model(move |t: &Se3, _: Option<&Se3>| {
        if *t.translation() == last {
            f64::NAN
        } else {
            0.0
        }
    });
    for threads in [Some(1), Some(2)] {
        let recorder = Recorder::default();
        let result = problem
            .rank_with_progress(&RankOptions::with_threads(threads), &|p| recorder.record(p));
        assert!(matches!(result, Err(NbvError::NonFiniteCost { .. })));
        let reports = recorder.reports.into_inner().unwrap();
        assert!(reports.iter().all(|p| p.done < p.total), "{reports:?}");
        if threads == Some(1) {
            let done: Vec<usize> = reports.iter().map(|p| p.done).collect();
            // Views 0..=98 scored, view 99 failed.
            assert_eq!(done, [32, 64, 96, 99]);
        }
    }
}

#[test]
fn shuffling_candidates_or_points_changes_only_the_order() {
    let mut scene = common::sphere_scene_file(80, 60, true);
    scene.current_view = Some(Se3::identity());
    scene.lambda = 0.3;
    let reference = scene
        .to_problem()
        .unwrap()
        .rank(&RankOptions::default())
        .unwrap();
    let mut rng = StdRng::seed_from_u64(5);

    // Candidates: per-view numbers are computed identically, so bitwise equal.
    let mut shuffled = scene.clone();
    shuffled.candidates.shuffle(&mut rng);
    let again = shuffled
        .to_problem()
        .unwrap()
        .rank(&RankOptions::default())
        .unwrap();
    let strip = |r: &Ranking| -> Vec<(String, u64, u64, usize)> {
        r.views
            .iter()
            .map(|v| {
                (
                    v.id.clone(),
                    v.gain_nats.to_bits(),
                    v.cost.to_bits(),
                    v.seen,
                )
            })
            .collect()
    };
    assert_eq!(strip(&reference), strip(&again));

    // Points (with their normals): sums change order, so equal to rounding.
    let mut order: Vec<usize> = (0..scene.object.points_object.len()).collect();
    order.shuffle(&mut rng);
    let mut shuffled = scene.clone();
    let normals = scene.object.normals_object.as_ref().unwrap();
    shuffled.object.points_object = order
        .iter()
        .map(|&i| scene.object.points_object[i])
        .collect();
    shuffled.object.normals_object = Some(order.iter().map(|&i| normals[i]).collect());
    let again = shuffled
        .to_problem()
        .unwrap()
        .rank(&RankOptions::default())
        .unwrap();
    assert!(order.iter().enumerate().any(|(i, &j)| i != j));
    for v in &again.views {
        let r = reference.views.iter().find(|r| r.id == v.id).unwrap();
        approx::assert_relative_eq!(
            v.gain_nats,
            r.gain_nats,
            max_relative = 1e-12,
            epsilon = 1e-15
        );
        assert_eq!(v.seen, r.seen);
    }
}

#[test]
fn more_points_never_lower_the_gain() {
    let mut rng = StdRng::seed_from_u64(8);
    let belief = PoseGaussian::try_new(
        Se3::from_translation(Vector3::new(0.0, 0.0, 1.5)),
        random_covariance(&mut rng),
    )
    .unwrap();
    let mut pts = Vec::new();
    let mut last = 0.0;
    for _ in 0..15 {
        pts.push(Point3::new(
            rng.random_range(-0.2..0.2),
            rng.random_range(-0.2..0.2),
            rng.random_range(-0.2..0.2),
        ));
        let points = ObjectPoints::try_new(&pts, None).unwrap();
        let problem = ViewProblem::try_new(
            vec![Candidate::new("c", Se3::identity())],
            pinhole(),
            px(1.0),
            belief,
            points,
        )
        .unwrap();
        let gain = problem.rank(&RankOptions::default()).unwrap().views[0].gain_nats;
        assert!(gain >= last, "gain dropped from {last} to {gain}");
        last = gain;
    }
    assert!(last > 0.0);
}

#[test]
fn views_that_see_nothing_stay_with_gain_zero_and_a_reason() {
    let belief = PoseGaussian::try_new(
        Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)),
        Matrix6::identity() * 1e-3,
    )
    .unwrap();
    let points = ObjectPoints::try_new(
        &[Point3::new(0.0, 0.0, -0.1), Point3::new(0.05, 0.0, -0.1)],
        Some(&[Vector3::new(0.0, 0.0, -1.0), Vector3::new(0.0, 0.0, -1.0)]),
    )
    .unwrap();
    // Looking away; looking from behind (normals face away); looking sideways
    // (points far outside the image); and a good frontal view.
    let away = Se3::from_parts(
        So3::exp(&Vector3::new(0.0, std::f64::consts::PI, 0.0)),
        Vector3::zeros(),
    );
    let behind = Se3::from_parts(
        So3::exp(&Vector3::new(0.0, std::f64::consts::PI, 0.0)),
        Vector3::new(0.0, 0.0, 4.0),
    );
    let sideways = Se3::from_translation(Vector3::new(3.0, 0.0, 0.0));
    let candidates = vec![
        Candidate::new("away", away),
        Candidate::new("behind", behind),
        Candidate::new("sideways", sideways),
        Candidate::new("front", Se3::identity()),
    ];
    let problem = ViewProblem::try_new(candidates, pinhole(), px(1.0), belief, points).unwrap();
    let ranking = problem.rank(&RankOptions::default()).unwrap();
    assert_eq!(ranking.views[0].id, "front");
    assert!(ranking.views[0].gain_nats > 0.0);
    assert_eq!(ranking.views[0].not_seen, None);
    let find = |id: &str| ranking.views.iter().find(|v| v.id == id).unwrap();
    for id in ["away", "behind", "sideways"] {
        let v = find(id);
        assert_eq!(v.gain_nats, 0.0, "{id}");
        assert_eq!(v.seen, 0);
        assert_eq!(v.posterior_std, ranking.prior_std);
    }
    assert_eq!(find("away").not_seen.unwrap().behind_near, 2);
    assert_eq!(find("behind").not_seen.unwrap().back_facing, 2);
    assert_eq!(find("sideways").not_seen.unwrap().outside_image, 2);
    // Ties at gain 0 are ordered by id.
    let tail: Vec<&str> = ranking.views[1..].iter().map(|v| v.id.as_str()).collect();
    assert_eq!(tail, ["away", "behind", "sideways"]);
}

#[test]
fn closure_costs_drive_the_score() {
    let problem = common::sphere_scene(40, 30, true)
        .with_lambda(1.0)
        .unwrap()
        .with_cost_model(|t: &Se3, _: Option<&Se3>| 100.0 * (t.translation().z - 0.4).abs());
    let ranking = problem.rank(&RankOptions::default()).unwrap();
    for v in &ranking.views {
        let z = problem.candidates()[v.index].t_world_camera.translation().z;
        approx::assert_relative_eq!(v.cost, 100.0 * (z - 0.4).abs(), max_relative = 1e-12);
    }
    let bad =
        common::sphere_scene(10, 3, false).with_cost_model(|_: &Se3, _: Option<&Se3>| f64::NAN);
    assert!(matches!(
        bad.rank(&RankOptions::default()),
        Err(NbvError::NonFiniteCost { .. })
    ));
}

#[test]
fn invalid_problems_are_rejected() {
    let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity()).unwrap();
    let points = ObjectPoints::try_new(&[Point3::origin()], None).unwrap();
    let one = || vec![Candidate::new("a", Se3::identity())];
    assert!(matches!(
        ViewProblem::try_new(vec![], pinhole(), px(1.0), belief, points.clone()),
        Err(NbvError::EmptyCandidates)
    ));
    let dup = vec![
        Candidate::new("a", Se3::identity()),
        Candidate::new("a", Se3::identity()),
    ];
    assert!(matches!(
        ViewProblem::try_new(dup, pinhole(), px(1.0), belief, points.clone()),
        Err(NbvError::DuplicateCandidateId { .. })
    ));
    assert!(matches!(
        ViewProblem::try_new(
            one(),
            pinhole(),
            px(1.0),
            belief,
            ObjectPoints::try_new(&[], None).unwrap()
        ),
        Err(NbvError::EmptyObjectPoints)
    ));
    let nan_pose = Se3::from_translation(Vector3::new(f64::NAN, 0.0, 0.0));
    assert!(matches!(
        ViewProblem::try_new(
            vec![Candidate::new("a", nan_pose)],
            pinhole(),
            px(1.0),
            belief,
            points.clone()
        ),
        Err(NbvError::NonFinitePose { .. })
    ));
    // A non-finite rotation (only reachable through the unchecked constructors) too.
    let nan_rotation = Se3::from_parts(
        pose_belief::So3::from_unit_quaternion(nalgebra::UnitQuaternion::new_unchecked(
            nalgebra::Quaternion::new(f64::NAN, 0.0, 0.0, 0.0),
        )),
        Vector3::zeros(),
    );
    assert!(matches!(
        ViewProblem::try_new(
            vec![Candidate::new("a", nan_rotation)],
            pinhole(),
            px(1.0),
            belief,
            points.clone()
        ),
        Err(NbvError::NonFinitePose { .. })
    ));
    let ok = ViewProblem::try_new(one(), pinhole(), px(1.0), belief, points).unwrap();
    assert!(ok.clone().with_lambda(f64::NAN).is_err());
    assert!(ok.with_current_view(Some(nan_pose)).is_err());
}

#[test]
fn fused_pinhole_kernel_equals_the_general_projector_path() {
    // Brown–Conrady with zero coefficients is the same lens, but takes the
    // general (projector + analytic Jacobian per point) path.
    let fast = common::sphere_scene(200, 50, true);
    let zero = camera::Distortion::BrownConrady(
        camera::BrownConrady::try_new(0.0, 0.0, 0.0, 0.0, 0.0).unwrap(),
    );
    let camera =
        Camera::try_new(*fast.camera().intrinsics(), zero, fast.camera().near_m()).unwrap();
    let general = ViewProblem::try_new(
        fast.candidates().to_vec(),
        camera,
        px(fast.sigma_px()),
        *fast.belief(),
        fast.points().clone(),
    )
    .unwrap();
    let mut compared = 0;
    for index in 0..fast.candidates().len() {
        let (j_fast, seen_fast) = fast.view_information(index).unwrap();
        let (j_general, seen_general) = general.view_information(index).unwrap();
        assert_eq!(seen_fast, seen_general, "view {index}");
        let scale = j_general.amax().max(1e-300);
        assert!((j_fast - j_general).amax() <= 1e-12 * scale, "view {index}");
        compared += usize::from(seen_fast > 0);
    }
    assert!(compared > 40);
}

/// A belief so wide that `Sᵀ J S` overflows (variance 1e306 against pixel information
/// of order 1e6) passes every input check, but its gain cannot be computed: ranking says
/// which candidate failed instead of returning a NaN gain.
#[test]
fn rank_names_the_candidate_whose_gain_overflows() {
    let mut scene = common::sphere_scene_file(50, 3, false);
    let mean = *scene.object.belief.mean();
    scene.object.belief =
        PoseGaussian::try_new(mean, Matrix6::identity() * 1e306).expect("an SPD covariance");
    let problem = scene.to_problem().expect("every input is valid");
    for threads in [Some(1), Some(2)] {
        match problem.rank(&RankOptions::with_threads(threads)) {
            Err(NbvError::GainNotComputable { view, source }) => {
                assert!(
                    view.starts_with("candidate \"") && view.contains("(index 0)"),
                    "{view}"
                );
                assert!(!source.to_string().is_empty());
            }
            other => panic!("expected GainNotComputable, got {other:?}"),
        }
    }
}

/// The consuming ranking (`into_ranking`, what `nbv.rank` from arrays calls) moves the ids
/// and is otherwise the same ranking, serially and on two threads, with and without costs,
/// and with competing hypotheses.
#[test]
fn into_ranking_equals_rank() {
    use nbv_scene::generate::{GenerateOptions, generate_scene};
    let problem = generate_scene(&GenerateOptions {
        points: 30,
        views: 300,
        ..Default::default()
    })
    .unwrap()
    .to_problem()
    .unwrap();
    let current = problem.candidates()[7].t_world_camera;
    let with_cost = problem
        .clone()
        .with_current_view(Some(current))
        .and_then(|p| p.with_lambda(0.3))
        .unwrap();
    let hypotheses = nbv_scene::scene::Scene::from_path(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/scenes/hypotheses/box-two-poses.json"
    )))
    .unwrap()
    .to_problem()
    .unwrap();
    assert!(hypotheses.hypotheses().is_some());
    for p in [problem, with_cost, hypotheses] {
        let expected = p.rank(&RankOptions::default()).unwrap();
        for threads in [1, 2] {
            let options = RankOptions::with_threads(Some(threads));
            assert_eq!(p.clone().into_ranking(&options).unwrap(), expected);
        }
    }
}
