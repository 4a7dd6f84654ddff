//! `ViewProblem::rank_top`: the best `n` views of the full ranking, bit for bit, with its
//! errors, for every `n`, thread count and kind of problem.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests: a failure should abort.

use crate::common;

use nbv::NbvError;
use nbv::problem::{Candidate, ViewProblem};
use nbv::rank::{RankOptions, Ranking};
use pose_belief::Se3;

/// `rank_top(n)` against `rank().top(n)`, bitwise, serially and on 2 and 3 threads, with
/// and without a progress callback (whose last report counts every view).
fn assert_top_equals_ranking(problem: &ViewProblem, ns: &[usize]) {
    let full = problem.rank(&RankOptions::with_threads(Some(1))).unwrap();
    for &n in ns {
        let expected = full.top(n);
        assert_eq!(expected.views.len(), n.min(full.views.len()));
        for threads in [1, 2, 3] {
            let options = RankOptions::with_threads(Some(threads));
            let top = problem.rank_top(n, &options).unwrap();
            assert_bitwise_equal(&top, &expected, n, threads);
            let last = std::sync::Mutex::new(0);
            let with_progress = problem
                .rank_top_with_progress(n, &options, &|p| *last.lock().unwrap() = p.done)
                .unwrap();
            assert_bitwise_equal(&with_progress, &expected, n, threads);
            assert_eq!(*last.lock().unwrap(), problem.candidates().len());
        }
    }
}

fn assert_bitwise_equal(a: &Ranking, b: &Ranking, n: usize, threads: usize) {
    assert_eq!(a, b, "n = {n}, {threads} threads");
    for (x, y) in a.views.iter().zip(&b.views) {
        assert_eq!(x.score.to_bits(), y.score.to_bits(), "n = {n}");
        assert_eq!(x.gain_nats.to_bits(), y.gain_nats.to_bits(), "n = {n}");
    }
}

/// Small and large `n` around the worker buffer (32, then 2n) on 300 views, with costs,
/// so that selection, the bar and the merge of two workers' buffers all take part.
#[test]
fn top_equals_the_full_rankings_first_views() {
    let problem = common::sphere_scene(30, 300, true)
        .with_current_view(Some(Se3::identity()))
        .unwrap()
        .with_lambda(0.3)
        .unwrap();
    assert_top_equals_ranking(
        &problem,
        &[0, 1, 2, 5, 16, 31, 32, 33, 100, 299, 300, 301, 10_000],
    );
}

/// Ties: every candidate pose appears four times under different ids, so scores tie in
/// groups of four and the ids decide; cuts of the ranking fall inside the groups.
#[test]
fn ties_go_to_the_smaller_id_as_in_the_full_ranking() {
    let base = common::sphere_scene(20, 60, true);
    let mut candidates: Vec<Candidate> = Vec::new();
    for (i, c) in base.candidates().iter().enumerate() {
        for copy in [3, 0, 2, 1] {
            candidates.push(Candidate::new(
                format!("v{:03}-{copy}", 59 - i),
                c.t_world_camera,
            ));
        }
    }
    let problem = ViewProblem::try_new(
        candidates,
        *base.camera(),
        camera::PixelNoise::try_new(base.sigma_px()).unwrap(),
        *base.belief(),
        base.points().clone(),
    )
    .unwrap();
    let full = problem.rank(&RankOptions::default()).unwrap();
    assert_eq!(full.views[0].score, full.views[3].score);
    assert_top_equals_ranking(&problem, &[1, 2, 3, 5, 6, 41, 42, 43, 77]);
}

/// Competing hypotheses and an occluded scene go through the same evaluation.
#[test]
fn top_of_hypotheses_and_occlusion_equals_the_full_ranking() {
    let scene = |name: &str| {
        nbv_scene::scene::Scene::from_path(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join(format!("../../examples/scenes/{name}")),
        )
        .unwrap()
        .to_problem()
        .unwrap()
    };
    let hypotheses = scene("hypotheses/box-two-poses.json");
    assert!(hypotheses.hypotheses().is_some());
    assert_top_equals_ranking(&hypotheses, &[0, 1, 4]);
    let occluded = scene("box-sphere.json");
    assert_top_equals_ranking(&occluded, &[1, 3]);
}

/// The errors of the full ranking: the lowest-index view that cannot be scored (whatever
/// the thread count), before any score overflow; then the lowest-index overflow.
#[test]
fn top_returns_the_full_rankings_errors() {
    let base = common::sphere_scene(10, 200, true);
    let poses: Vec<Se3> = base.candidates().iter().map(|c| c.t_world_camera).collect();
    // Views 150 and 40 have no finite cost: view 40's error comes back.
    let (a, b) = (*poses[40].translation(), *poses[150].translation());
    let failing = base
        .clone()
        .with_cost_model(move |t: &Se3, _: Option<&Se3>| {
            if *t.translation() == a || *t.translation() == b {
                f64::NAN
            } else {
                0.0
            }
        });
    let expected = failing
        .rank(&RankOptions::default())
        .unwrap_err()
        .to_string();
    assert!(expected.contains(&base.candidates()[40].id), "{expected}");
    for threads in [1, 2] {
        for n in [0, 1, 10] {
            let error = failing
                .rank_top(n, &RankOptions::with_threads(Some(threads)))
                .unwrap_err();
            assert!(matches!(error, NbvError::NonFiniteCost { .. }));
            assert_eq!(error.to_string(), expected, "n = {n}, {threads} threads");
            // As `rank_with_progress`: a failing run never reports every view scored.
            let reports = std::sync::Mutex::new(Vec::new());
            let options = RankOptions::with_threads(Some(threads));
            let record = |p: nbv::progress::Progress| reports.lock().unwrap().push(p.done);
            assert!(
                failing
                    .rank_top_with_progress(n, &options, &record)
                    .is_err()
            );
            let reports = reports.into_inner().unwrap();
            assert!(reports.iter().all(|&done| done < 200), "{reports:?}");
        }
    }
    // Finite costs whose lambda-weighted sum overflows: the first such view in input
    // order is named.
    let overflowing =
        base.with_lambda(f64::MAX)
            .unwrap()
            .with_cost_model(
                |t: &Se3, _: Option<&Se3>| if t.translation().z > 0.2 { 10.0 } else { 0.0 },
            );
    let expected = overflowing.rank(&RankOptions::default()).unwrap_err();
    assert!(
        matches!(expected, NbvError::ScoreOverflow { .. }),
        "{expected:?}"
    );
    for threads in [1, 2] {
        let error = overflowing
            .rank_top(3, &RankOptions::with_threads(Some(threads)))
            .unwrap_err();
        assert_eq!(error.to_string(), expected.to_string(), "{threads} threads");
    }
}
