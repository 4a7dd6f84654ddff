//! nbv-eval's integration tests: suites of generated scenes on disk.

use std::path::PathBuf;

use nbv_eval::{EvalRecord, EvalSpec, Policy, Suite, run_suite};
use nbv_scene::generate::{GenerateOptions, Shape, generate_scene};

/// A fresh folder under the system temp dir.
fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nbv-eval-it-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    dir
}

/// Writes generated scenes `s0.json`, `s1.json`, … and returns their file names.
fn write_scenes(dir: &std::path::Path, options: &[GenerateOptions]) -> Vec<String> {
    options
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let name = format!("s{i}.json");
            let text = generate_scene(o)
                .and_then(|s| s.to_json_string())
                .unwrap_or_else(|e| panic!("{e}"));
            std::fs::write(dir.join(&name), text).unwrap_or_else(|e| panic!("{e}"));
            name
        })
        .collect()
}

fn small(shape: Shape, views: usize, seed: u64) -> GenerateOptions {
    GenerateOptions {
        shape,
        points: 40,
        views,
        seed,
        lambda: 0.5,
        ..Default::default()
    }
}

/// Every field but `seconds`.
fn without_time(r: &EvalRecord) -> EvalRecord {
    EvalRecord {
        seconds: 0.0,
        ..r.clone()
    }
}

#[test]
fn records_are_identical_for_every_thread_count_and_failures_are_kept_apart() {
    let dir = temp_dir("threads");
    let mut names = write_scenes(
        &dir,
        &[
            small(Shape::Box, 12, 1),
            small(Shape::Sphere, 10, 2),
            small(Shape::Cylinder, 14, 3),
        ],
    );
    std::fs::write(dir.join("broken.json"), "{\"version\": 1}").unwrap_or_else(|e| panic!("{e}"));
    names.insert(1, "broken.json".into());
    let manifest = serde_json::json!({
        "version": 1, "scenes": names, "k": 3, "trials": 2, "seed": 11,
        "stop": "std:0.002,0.02+views:6"
    });
    std::fs::write(dir.join("suite.json"), manifest.to_string()).unwrap_or_else(|e| panic!("{e}"));
    let suite = Suite::from_path(&dir.join("suite.json")).unwrap_or_else(|e| panic!("{e}"));
    let one = run_suite(&suite, 1).unwrap_or_else(|e| panic!("{e}"));
    let three = run_suite(&suite, 3).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(one.records.len(), 3 * Policy::ALL.len());
    assert_eq!(
        one.records.iter().map(without_time).collect::<Vec<_>>(),
        three.records.iter().map(without_time).collect::<Vec<_>>()
    );
    assert_eq!(one.failures.len(), 1);
    let failure = &one.failures[0];
    assert_eq!(
        (failure.scene.as_str(), failure.scene_index),
        ("broken.json", 1)
    );
    let message = failure.error.to_string();
    assert!(message.contains("broken.json"), "{message}");
    // The scenes after the broken one keep their own index (their seeds derive from it).
    assert_eq!(one.records.last().map(|r| r.scene_index), Some(3));
    for r in &one.records {
        assert!(r.total_gain <= r.upper_bound * (1.0 + 1e-12), "{r:?}");
        let optimum = r
            .optimum
            .unwrap_or_else(|| panic!("C(14, 3) is affordable"));
        assert!(
            r.total_gain <= optimum * (1.0 + 1e-12) && optimum <= r.upper_bound * (1.0 + 1e-12)
        );
        assert_eq!(r.trials, 2);
        assert!(r.views_to_stop >= 1.0 && r.views_to_stop <= 6.0);
        assert!(r.mean_nees.is_finite() && r.final_translation_error >= 0.0);
        assert_eq!(r.gain_by_k.len(), r.selected.len());
        assert!(r.gain_by_k.windows(2).all(|w| w[0] <= w[1]));
    }
}

#[test]
fn oracle_score_is_the_best_of_every_set_by_brute_force() {
    let dir = temp_dir("oracle");
    let names = write_scenes(&dir, &[small(Shape::Box, 9, 5)]);
    let path = dir.join(&names[0]);
    let spec = EvalSpec {
        policies: vec![Policy::Oracle, Policy::Greedy, Policy::Distorted],
        trials: 1,
        ..EvalSpec::new(3).unwrap_or_else(|e| panic!("{e}"))
    };
    let out = nbv_eval::evaluate_scene(&path, "s0", &spec, 0).unwrap_or_else(|e| panic!("{e}"));
    let oracle = &out.records[0];
    // Brute force through the library's own set functions, a second way round.
    let scene = nbv_scene::scene::Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    let info = scene
        .to_problem()
        .and_then(|p| Ok(p.information_problem(nbv::parallel::Parallelism::Serial)?))
        .unwrap_or_else(|e| panic!("{e}"));
    let (mut best_gain, mut best_score) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for mask in 0u32..(1 << 9) {
        if mask.count_ones() != 3 {
            continue;
        }
        let set: Vec<usize> = (0..9).filter(|i| mask & (1 << i) != 0).collect();
        let gain = info.set_gain_nats(&set).unwrap_or_else(|e| panic!("{e}"));
        let cost = info.set_cost(&set).unwrap_or_else(|e| panic!("{e}"));
        best_gain = best_gain.max(gain);
        best_score = best_score.max(gain - info.lambda() * cost);
    }
    approx::assert_relative_eq!(
        oracle.optimum.unwrap_or(f64::NAN),
        best_gain,
        max_relative = 1e-12
    );
    approx::assert_relative_eq!(oracle.total_score, best_score, max_relative = 1e-12);
    for r in &out.records {
        assert!(r.total_score <= best_score + 1e-12);
    }
    assert!(out.not_computed.is_empty());
}

#[test]
fn oracle_beyond_its_budget_is_reported_not_computed() {
    let dir = temp_dir("budget");
    let names = write_scenes(&dir, &[small(Shape::Sphere, 30, 6)]);
    let spec = EvalSpec {
        policies: vec![Policy::Ring, Policy::Oracle],
        oracle_max_sets: 100,
        ..EvalSpec::new(2).unwrap_or_else(|e| panic!("{e}"))
    };
    let out = nbv_eval::evaluate_scene(&dir.join(&names[0]), "s0", &spec, 0)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.records.len(), 1);
    assert_eq!(out.records[0].optimum, None);
    assert_eq!(out.not_computed.len(), 1);
    assert_eq!(
        out.not_computed[0].reason,
        "C(30, 2) sets exceed the limit of 100"
    );
}

#[test]
fn ring_spreads_its_views_in_azimuth() {
    let dir = temp_dir("ring");
    let names = write_scenes(
        &dir,
        &[GenerateOptions {
            coverage: nbv::viewpoints::Coverage::Hemisphere,
            ..small(Shape::Cylinder, 24, 7)
        }],
    );
    let spec = EvalSpec {
        policies: vec![Policy::Ring],
        ..EvalSpec::new(4).unwrap_or_else(|e| panic!("{e}"))
    };
    let path = dir.join(&names[0]);
    let out = nbv_eval::evaluate_scene(&path, "s0", &spec, 0).unwrap_or_else(|e| panic!("{e}"));
    let scene = nbv_scene::scene::Scene::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
    let centre = *scene.object.belief.mean().translation();
    let azimuths: Vec<f64> = out.records[0]
        .selected
        .iter()
        .map(|id| {
            let c = scene
                .candidates
                .iter()
                .find(|c| &c.id == id)
                .unwrap_or_else(|| panic!("{id}"));
            let d = c.t_world_camera.translation() - centre;
            d.y.atan2(d.x).rem_euclid(std::f64::consts::TAU)
        })
        .collect();
    // In sweep order, each a quarter of the sweep after the last: increasing azimuths that
    // cover more than half the circle.
    assert!(azimuths.windows(2).all(|w| w[0] <= w[1]), "{azimuths:?}");
    assert!(
        azimuths[3] - azimuths[0] > std::f64::consts::PI,
        "{azimuths:?}"
    );
}

#[test]
fn manifest_errors_name_the_file_and_field() {
    let dir = temp_dir("manifest");
    let path = dir.join("suite.json");
    let cases = [
        (
            r#"{"version": 2, "scenes": ["a"], "k": 1}"#,
            "version: unsupported version 2",
        ),
        (
            r#"{"version": 1, "scenes": ["a"], "k": 1, "trials": 0}"#,
            "trials: must be at least 1",
        ),
        (
            r#"{"version": 1, "scenes": [], "k": 1}"#,
            "scenes: lists no scene",
        ),
        (
            r#"{"version": 1, "scenes": ["a"], "k": 1, "policies": ["ring", "ring"]}"#,
            "policies[1]: `ring` is listed twice",
        ),
        (
            r#"{"version": 1, "scenes": ["a"], "k": 1, "stop": "views:x"}"#,
            "stop: ",
        ),
        (
            r#"{"version": 1, "scenes": ["a"], "k": 1, "extra": 0}"#,
            "extra: unknown field",
        ),
        (
            r#"{"version": 1, "scenes": ["a"], "k": -1}"#,
            "k: invalid value",
        ),
    ];
    for (text, expected) in cases {
        std::fs::write(&path, text).unwrap_or_else(|e| panic!("{e}"));
        let err = Suite::from_path(&path).unwrap_err().to_string();
        let want = format!("{}: {expected}", path.display());
        assert!(
            err.starts_with(&want),
            "{err}\nwanted it to start with {want}"
        );
    }
    let empty = temp_dir("empty");
    assert!(
        Suite::from_path(&empty)
            .unwrap_err()
            .to_string()
            .ends_with("no scene files (*.json) in the folder")
    );
}

/// The standard suite's committed results (`benchmarks/suites/standard/results.json`, written
/// by `regenerate.sh`) are what the runner computes now, on its first and last scenes (the
/// whole suite takes too long for a debug test). When a change moves them on purpose, rerun
/// `sh benchmarks/suites/standard/regenerate.sh`.
#[test]
fn the_standard_suite_s_committed_results_are_current() {
    let root =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../benchmarks/suites/standard");
    let suite = Suite::from_path(&root.join("suite.json")).unwrap_or_else(|e| panic!("{e}"));
    let text = std::fs::read_to_string(root.join("results.json")).unwrap_or_else(|e| panic!("{e}"));
    let committed: serde_json::Value =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
    let committed: Vec<EvalRecord> =
        serde_json::from_value(committed["records"].clone()).unwrap_or_else(|e| panic!("{e}"));
    let last = suite.scenes.len() - 1;
    for index in [0, last] {
        let scene = &suite.scenes[index];
        let now = nbv_eval::evaluate_scene(&scene.path, &scene.label, &suite.spec, index)
            .unwrap_or_else(|e| panic!("{e}"));
        let then: Vec<&EvalRecord> = committed
            .iter()
            .filter(|r| r.scene_index == index)
            .collect();
        assert_eq!(now.records.len(), then.len(), "{}", scene.label);
        for (a, b) in now.records.iter().zip(then) {
            let hint = format!(
                "{} {}: rerun sh benchmarks/suites/standard/regenerate.sh",
                a.scene, a.policy
            );
            assert_eq!(
                (&a.scene, a.policy, &a.selected, &a.stop_reasons),
                (&b.scene, b.policy, &b.selected, &b.stop_reasons),
                "{hint}"
            );
            for (x, y) in [
                (a.total_gain, b.total_gain),
                (a.total_score, b.total_score),
                (a.upper_bound, b.upper_bound),
                (a.views_to_stop, b.views_to_stop),
                (a.final_translation_error, b.final_translation_error),
                (a.final_rotation_error, b.final_rotation_error),
                (a.mean_nees, b.mean_nees),
            ] {
                assert!(
                    (x - y).abs() <= 1e-9 * x.abs().max(y.abs()),
                    "{hint}: {x} now, {y} committed"
                );
            }
            assert_eq!(a.optimum.is_some(), b.optimum.is_some(), "{hint}");
        }
    }
}

#[test]
fn a_lambda_override_replaces_every_scene_s_and_is_checked() {
    let dir = temp_dir("lambda");
    let names = write_scenes(&dir, &[small(Shape::Box, 12, 3)]);
    let path = dir.join(&names[0]);
    let greedy = |lambda: Option<f64>| {
        let spec = EvalSpec {
            policies: vec![Policy::Greedy],
            lambda,
            ..EvalSpec::new(2).unwrap_or_else(|e| panic!("{e}"))
        };
        nbv_eval::evaluate_scene(&path, "s0", &spec, 0)
    };
    let own = greedy(None).unwrap_or_else(|e| panic!("{e}")).records[0].clone();
    // The generated scene's lambda is 0.5: its score is the gain less half the cost.
    assert!(own.total_cost > 0.0);
    approx::assert_relative_eq!(
        own.total_score,
        own.total_gain - 0.5 * own.total_cost,
        max_relative = 1e-12
    );
    let free = greedy(Some(0.0)).unwrap_or_else(|e| panic!("{e}")).records[0].clone();
    assert_eq!(free.total_score, free.total_gain);
    // With cost free, greedy's set gains at least as much as under lambda 0.5.
    assert!(free.total_gain >= own.total_gain);
    let err = greedy(Some(-1.0)).unwrap_err().to_string();
    assert!(err.starts_with("lambda: "), "{err}");
}
