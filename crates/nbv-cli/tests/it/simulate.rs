//! `nbv simulate` end to end: motion costs charged from the camera's pose, the gripper frame
//! of the stopping rules, and rule files checked like the command line.

// Helpers outside #[test] functions may panic too: this is test code.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::PathBuf;
use std::process::Output;

use approx::assert_relative_eq;
use nbv_scene::scene::Scene;

use super::common::{demo_path, repo_root, run, temp_dir, text};

fn temp_file(name: &str, contents: &str) -> PathBuf {
    let path = temp_dir("cli_simulate").join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

fn report(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "stderr: {}", text(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn step_costs_are_the_travel_from_the_previous_camera_pose() {
    // demo.json: translation_weight 1, rotation_weight 0, a current_view: each step costs
    // the distance from the previous camera centre (the current view before the first).
    let scene = Scene::from_json_str(&std::fs::read_to_string(demo_path()).unwrap()).unwrap();
    let out = run(&[
        "simulate",
        demo_path().to_str().unwrap(),
        "--seed",
        "3",
        "--policy",
        "gain-cost:2",
        "--stop",
        "views:4",
        "--format",
        "json",
    ]);
    let rep = report(&out);
    let steps = rep["trials"][0]["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 4);
    let mut at = *scene.current_view.as_ref().unwrap().translation();
    let mut total = 0.0;
    for s in steps {
        let id = s["id"].as_str().unwrap();
        let view = scene.candidates.iter().find(|c| c.id == id).unwrap();
        let travel_m = (view.t_world_camera.translation() - at).norm();
        assert_relative_eq!(s["cost"].as_f64().unwrap(), travel_m, max_relative = 1e-12);
        total += travel_m;
        at = *view.t_world_camera.translation();
    }
    assert_relative_eq!(
        rep["trials"][0]["total_cost"].as_f64().unwrap(),
        total,
        max_relative = 1e-12
    );
}

#[test]
fn gripper_on_the_command_line_and_in_a_file_give_the_same_run() {
    let scene = demo_path();
    let pose = temp_file(
        "gripper.json",
        r#"{"translation": [0.0, 0.01, 0.08], "quaternion": {"w": 0.9238795325112867, "x": 0, "y": 0, "z": 0.3826834323650898}}"#,
    );
    let common = [
        "simulate",
        scene.to_str().unwrap(),
        "--seed",
        "5",
        "--stop",
        "psucc:0.9:0.002,0.002,0.002,0.02,0.02,0.02+views:6",
        "--format",
        "json",
    ];
    let mut inline = common.to_vec();
    inline.extend([
        "--gripper",
        "0,0.01,0.08,0.9238795325112867,0,0,0.3826834323650898",
    ]);
    let mut file = common.to_vec();
    file.extend(["--gripper-file", pose.to_str().unwrap()]);
    let a = report(&run(&inline));
    let b = report(&run(&file));
    assert_eq!(a, b);
    // The gripper frame changes the rule (and so, here, when the loop stops).
    let plain = report(&run(&common));
    let views = |r: &serde_json::Value| r["trials"][0]["steps"].as_array().unwrap().len();
    let reason = |r: &serde_json::Value| r["trials"][0]["stop_reason"]["kind"].clone();
    assert!(
        views(&a) != views(&plain) || reason(&a) != reason(&plain) || a != plain,
        "gripper frame had no effect"
    );
}

#[test]
fn malformed_rule_files_fail_and_name_the_field() {
    let scene = demo_path();
    for (name, json, needle) in [
        (
            "negative_std.json",
            r#"{"kind": "direction_std", "groups": [{"name": "x", "directions": [[1,0,0,0,0,0]], "max_std": -0.001}]}"#,
            "max_std",
        ),
        (
            "probability.json",
            r#"{"kind": "success_probability", "region": {"kind": "box",
                "d_box_d_xi": [[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]],
                "half_widths": [0.01, 0.01, 0.01, null, null, null]},
              "min_probability": 1.5, "estimator": {"kind": "gaussian_lower_bound"}}"#,
            "min_probability",
        ),
        (
            "cost.json",
            r#"{"kind": "any_of", "rules": [{"kind": "max_views", "views": 3}, {"kind": "max_cost", "cost": -2}]}"#,
            "max_cost cost",
        ),
    ] {
        let path = temp_file(name, json);
        let out = run(&[
            "simulate",
            scene.to_str().unwrap(),
            "--stop-file",
            path.to_str().unwrap(),
        ]);
        assert!(!out.status.success(), "{name} was accepted");
        let err = text(&out.stderr);
        assert!(err.contains(needle), "{name}: {err}");
        assert!(
            err.contains(name),
            "{name}: error does not name the file: {err}"
        );
    }
    // A valid file runs.
    let ok = temp_file(
        "ok.json",
        r#"{"kind": "any_of", "rules": [{"kind": "max_views", "views": 2}]}"#,
    );
    let rep = report(&run(&[
        "simulate",
        scene.to_str().unwrap(),
        "--stop-file",
        ok.to_str().unwrap(),
        "--format",
        "json",
    ]));
    assert_eq!(rep["trials"][0]["steps"].as_array().unwrap().len(), 2);
    // --gripper applies to --stop only, so it cannot be combined with a file.
    let out = run(&[
        "simulate",
        scene.to_str().unwrap(),
        "--stop-file",
        ok.to_str().unwrap(),
        "--gripper",
        "0,0,0.1,1,0,0,0",
    ]);
    assert!(!out.status.success());
}

fn bundled_scenes() -> Vec<PathBuf> {
    let dir = repo_root().join("examples/scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    assert!(files.len() >= 3, "{} scenes", files.len());
    files
}

#[test]
fn the_default_policy_takes_rank_s_top_view_first_on_every_bundled_scene() {
    for scene in bundled_scenes() {
        let path = scene.to_str().unwrap();
        for lambda in [None, Some("0"), Some("5")] {
            let mut rank = vec!["rank", path, "--format", "json", "--top", "1"];
            let mut sim = vec!["simulate", path, "--stop", "views:1", "--format", "json"];
            if let Some(l) = lambda {
                rank.extend(["--lambda", l]);
                sim.extend(["--lambda", l]);
            }
            let ranked = report(&run(&rank));
            let simulated = report(&run(&sim));
            let top = &ranked["views"][0];
            let first = &simulated["trials"][0]["steps"][0];
            assert_eq!(first["id"], top["id"], "{path} {lambda:?}");
            // The same scorer: the same gain and cost, to the bit.
            assert_eq!(first["gain"], top["gain"], "{path} {lambda:?}");
            assert_eq!(first["cost"], top["cost"], "{path} {lambda:?}");
            let want = format!(
                "gain_minus_cost(lambda={})",
                ranked["lambda"].as_f64().unwrap()
            );
            assert_eq!(simulated["trials"][0]["policy"], want.as_str());
        }
    }
    // demo.json (lambda 2): the score takes v013, as rank does; gain alone takes v009.
    let greedy = report(&run(&[
        "simulate",
        demo_path().to_str().unwrap(),
        "--policy",
        "greedy",
        "--stop",
        "views:1",
        "--format",
        "json",
    ]));
    assert_eq!(greedy["trials"][0]["steps"][0]["id"], "v009");
}

#[test]
fn simulate_lambda_is_validated() {
    let out = run(&[
        "simulate",
        demo_path().to_str().unwrap(),
        "--lambda",
        "-0.5",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).starts_with("nbv: error: --lambda: "),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn a_cost_budget_that_leaves_no_affordable_view_is_reported_as_the_cost_budget() {
    // demo.json, greedy on gain: the first view costs 0.397 of the 0.5 budget and no other
    // view fits in the 0.103 left; 31 views are left, so the reason is the budget, not "no
    // views left".
    let out = run(&[
        "simulate",
        demo_path().to_str().unwrap(),
        "--policy",
        "greedy",
        "--stop",
        "views:3+cost:0.5",
        "--format",
        "json",
    ]);
    let rep = report(&out);
    let trial = &rep["trials"][0];
    assert_eq!(trial["steps"].as_array().unwrap().len(), 1);
    assert_eq!(trial["stop_reason"]["kind"], "cost_budget");
    let spent = trial["total_cost"].as_f64().unwrap();
    assert_relative_eq!(trial["stop_reason"]["total_cost"].as_f64().unwrap(), spent);
    assert!(spent <= 0.5, "spent {spent}");
    assert_eq!(rep["summary"]["stop_reasons"]["cost_budget"], 1);
}
