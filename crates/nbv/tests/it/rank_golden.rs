//! Golden scenes: Rust ranking and greedy selection against the independent
//! pure-Python reference `scripts/reference/rank_reference.py`.
//!
//! The fixtures in `tests/fixtures/rank/*.json` hold each scene's input and the
//! reference's output (see `tests/fixtures/rank/README.md`). The reference
//! differentiates the projection by central finite differences (step 1e-6)
//! through SE(3) Exp and uses the information form of the gain, so agreement
//! is limited by finite-difference error, not by either implementation
//! (about 2e-10 relative observed): values are compared to
//! `FD_RELATIVE_TOLERANCE` (1e-7) relative.
//!
//! Set `NBV_REGENERATE_FIXTURES=1` to rerun the Python reference (needs
//! `python3` on the PATH) before comparing.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests: a failure should abort.

use std::path::{Path, PathBuf};

use camera::{BrownConrady, Camera, Distortion, ObjectPoints, PinholeIntrinsics};
use nalgebra::{Matrix6, Point3, Vector3};
use nbv::cost::WeightedMotionCost;
use nbv::problem::{Candidate, ViewProblem};
use nbv::rank::RankOptions;
use nbv::select::{SelectOptions, SelectionAlgorithm};
use pose_belief::{PoseGaussian, Quaternion, Se3};
use serde_json::Value;

/// Relative agreement expected between analytic Jacobians (Rust) and
/// central differences with step 1e-6 (Python): truncation and rounding
/// errors of the differences are each around 1e-9 relative (observed
/// agreement: about 2e-10); 1e-7 leaves room
/// for their accumulation through J, the log-determinant and the inverse.
const FD_RELATIVE_TOLERANCE: f64 = 1e-7;

/// Absolute floor for values that are exactly zero in one implementation.
const ABSOLUTE_FLOOR: f64 = 1e-12;

fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rank")
}

fn maybe_regenerate() {
    if std::env::var("NBV_REGENERATE_FIXTURES").as_deref() != Ok("1") {
        return;
    }
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/reference/rank_reference.py");
    match std::process::Command::new("python3").arg(&script).status() {
        Ok(status) => assert!(status.success(), "{} failed", script.display()),
        Err(e) => eprintln!("python3 not available ({e}); comparing the committed fixtures"),
    }
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

fn pose(v: &Value) -> Se3 {
    let q = &v["rotation"];
    let t = &v["translation"];
    Se3::try_from_quaternion_translation(
        &Quaternion::new(f(&q["w"]), f(&q["x"]), f(&q["y"]), f(&q["z"])),
        &Vector3::new(f(&t[0]), f(&t[1]), f(&t[2])),
    )
    .unwrap()
}

fn vec3s(v: &Value) -> Vec<[f64; 3]> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| [f(&p[0]), f(&p[1]), f(&p[2])])
        .collect()
}

fn problem_from(input: &Value) -> ViewProblem {
    let c = &input["camera"];
    let intrinsics = PinholeIntrinsics::try_new(
        f(&c["fx"]),
        f(&c["fy"]),
        f(&c["cx"]),
        f(&c["cy"]),
        c["width"].as_u64().unwrap() as u32,
        c["height"].as_u64().unwrap() as u32,
    )
    .unwrap();
    let distortion = match &c["distortion"] {
        Value::Null => Distortion::None,
        d => Distortion::BrownConrady(
            BrownConrady::try_new(
                f(&d["k1"]),
                f(&d["k2"]),
                f(&d["p1"]),
                f(&d["p2"]),
                f(&d["k3"]),
            )
            .unwrap(),
        ),
    };
    let camera = Camera::try_new(intrinsics, distortion, f(&c["near_m"])).unwrap();
    let cov = &input["covariance"];
    let covariance = Matrix6::from_fn(|r, col| f(&cov[r][col]));
    let belief = PoseGaussian::try_new(pose(&input["t_world_object"]), covariance).unwrap();
    let points: Vec<Point3<f64>> = vec3s(&input["points"])
        .iter()
        .map(|p| Point3::from(*p))
        .collect();
    let normals: Option<Vec<Vector3<f64>>> = match &input["normals"] {
        Value::Null => None,
        n => Some(vec3s(n).iter().map(|p| Vector3::from(*p)).collect()),
    };
    let points = ObjectPoints::try_new(&points, normals.as_deref()).unwrap();
    let candidates = input["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| Candidate::new(c["id"].as_str().unwrap(), pose(&c["t_world_camera"])))
        .collect();
    let current = match &input["current_view"] {
        Value::Null => None,
        p => Some(pose(p)),
    };
    let w = &input["cost"];
    let noise = camera::PixelNoise::try_new(f(&input["sigma_px"])).unwrap();
    ViewProblem::try_new(candidates, camera, noise, belief, points)
        .unwrap()
        .with_current_view(current)
        .unwrap()
        .with_lambda(f(&input["lambda"]))
        .unwrap()
        .with_cost_model(
            WeightedMotionCost::new(f(&w["translation_weight"]), f(&w["rotation_weight"])).unwrap(),
        )
}

fn close(what: &str, actual: f64, expected: f64) {
    let tol = FD_RELATIVE_TOLERANCE * expected.abs().max(actual.abs()) + ABSOLUTE_FLOOR;
    assert!(
        (actual - expected).abs() <= tol,
        "{what}: rust {actual} vs reference {expected} (|diff| {} > {tol})",
        (actual - expected).abs()
    );
}

fn check_fixture(name: &str) {
    let path = fixture_dir().join(format!("{name}.json"));
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let problem = problem_from(&doc["input"]);
    let expected = &doc["expected"];
    let ranking = problem.rank(&RankOptions::default()).unwrap();
    close(
        &format!("{name}: prior entropy"),
        ranking.prior_entropy_nats,
        f(&expected["prior_entropy_nats"]),
    );
    let reference = expected["ranking"].as_array().unwrap();
    assert_eq!(ranking.views.len(), reference.len());
    for (view, want) in ranking.views.iter().zip(reference) {
        let id = want["id"].as_str().unwrap();
        assert_eq!(view.id, id, "{name}: ranking order");
        close(
            &format!("{name}/{id}: gain"),
            view.gain_nats,
            f(&want["gain_nats"]),
        );
        close(&format!("{name}/{id}: cost"), view.cost, f(&want["cost"]));
        close(
            &format!("{name}/{id}: score"),
            view.score,
            f(&want["score"]),
        );
        assert_eq!(
            view.seen as u64,
            want["seen"].as_u64().unwrap(),
            "{name}/{id}: seen"
        );
        for axis in 0..6 {
            close(
                &format!("{name}/{id}: posterior_std[{axis}]"),
                view.posterior_std[axis],
                f(&want["posterior_std"][axis]),
            );
        }
        let counts = &want["visibility_counts"];
        let count = |key: &str| counts.get(key).and_then(Value::as_u64).unwrap_or(0) as usize;
        match view.not_seen {
            Some(reason) => {
                assert_eq!(view.seen, 0);
                assert_eq!(reason.behind_near, count("behind_near"), "{name}/{id}");
                assert_eq!(
                    reason.outside_lens_domain,
                    count("outside_lens_domain"),
                    "{name}/{id}"
                );
                assert_eq!(reason.outside_image, count("outside_image"), "{name}/{id}");
                assert_eq!(reason.back_facing, count("back_facing"), "{name}/{id}");
            }
            None => assert!(view.seen > 0),
        }
    }
    if let Some(greedy) = expected.get("greedy") {
        let k = doc["input"]["select_k"].as_u64().unwrap() as usize;
        for algorithm in [SelectionAlgorithm::Greedy, SelectionAlgorithm::LazyGreedy] {
            let s = problem
                .select(&SelectOptions::new(k).with_algorithm(algorithm))
                .unwrap();
            let picks = greedy["picks"].as_array().unwrap();
            assert_eq!(s.picks.len(), picks.len());
            for (got, want) in s.picks.iter().zip(picks) {
                assert_eq!(
                    got.id,
                    want["id"].as_str().unwrap(),
                    "{name}: greedy pick order"
                );
                close(
                    &format!("{name}/{}: marginal gain", got.id),
                    got.marginal_gain_nats,
                    f(&want["marginal_gain_nats"]),
                );
            }
            close(
                &format!("{name}: set gain"),
                s.total_gain_nats,
                f(&greedy["total_gain_nats"]),
            );
            for axis in 0..6 {
                close(
                    &format!("{name}: selection posterior_std[{axis}]"),
                    s.posterior_std[axis],
                    f(&greedy["posterior_std"][axis]),
                );
            }
        }
    }
}

#[test]
fn golden_scenes_match_the_python_reference() {
    maybe_regenerate();
    for name in ["box_pinhole", "sphere_distorted", "single_point"] {
        check_fixture(name);
    }
}
