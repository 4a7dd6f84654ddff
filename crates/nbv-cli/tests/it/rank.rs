//! The `nbv` binary: rank, select and bench on the bundled demo scene.

// Helpers outside #[test] functions may panic too: this is test code.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

use serde_json::Value;

const NBV: &str = env!("CARGO_BIN_EXE_nbv");

fn demo() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/scenes/demo.json")
        .to_str()
        .expect("utf-8 path")
        .to_owned()
}

fn run(args: &[&str]) -> Output {
    Command::new(NBV).args(args).output().expect("nbv runs")
}

fn ok_json(args: &[&str]) -> Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

#[test]
fn rank_json_shape_and_order() {
    let doc = ok_json(&["rank", &demo(), "--format", "json"]);
    assert_eq!(doc["version"], 1);
    assert!(f(&doc["prior_entropy"]).is_finite());
    let views = doc["views"].as_array().expect("views");
    assert_eq!(views.len(), 32);
    let lambda = 2.0; // demo.json
    let mut ids = std::collections::HashSet::new();
    for (i, v) in views.iter().enumerate() {
        let keys: Vec<&str> = v
            .as_object()
            .expect("object")
            .keys()
            .map(String::as_str)
            .collect();
        for key in [
            "id",
            "rank",
            "gain",
            "cost",
            "score",
            "seen",
            "posterior_std",
        ] {
            assert!(keys.contains(&key), "missing {key}");
        }
        assert_eq!(v["rank"], i + 1);
        assert!(ids.insert(v["id"].as_str().expect("id").to_owned()));
        let (gain, cost, score) = (f(&v["gain"]), f(&v["cost"]), f(&v["score"]));
        assert!(gain >= 0.0 && cost >= 0.0);
        assert!((score - (gain - lambda * cost)).abs() <= 1e-12 * (1.0 + gain.abs()));
        assert!(v["seen"].as_u64().expect("seen") <= 200);
        assert_eq!(v["posterior_std"].as_array().expect("std").len(), 6);
        if i > 0 {
            assert!(f(&views[i - 1]["score"]) >= score, "sorted by score");
        }
    }
    // The demo is a real scene: the best view sees points and gains information.
    assert!(f(&views[0]["gain"]) > 1.0);
    assert!(views[0]["seen"].as_u64().expect("seen") > 20);
}

#[test]
fn rank_top_threads_and_stdin_agree() {
    let all = run(&["rank", &demo(), "--format", "json", "--threads", "1"]);
    let two = run(&["rank", &demo(), "--format", "json", "--threads", "2"]);
    assert!(all.status.success() && two.status.success());
    assert_eq!(all.stdout, two.stdout, "parallel ranking is bit-identical");
    let mut child = Command::new(NBV)
        .args(["rank", "-", "--format", "json", "--threads", "1"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    let text = std::fs::read(demo()).expect("demo");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(&text)
        .expect("write");
    let piped = child.wait_with_output().expect("finishes");
    assert!(piped.status.success());
    assert_eq!(piped.stdout, all.stdout);

    let top: Value = ok_json(&["rank", &demo(), "--format", "json", "--top", "5"]);
    let full: Value = serde_json::from_slice(&all.stdout).expect("json");
    assert_eq!(top["views"].as_array().expect("views").len(), 5);
    assert_eq!(top["views"][4], full["views"][4]);
}

#[test]
fn rank_table_is_for_people() {
    let out = run(&["rank", &demo()]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2 + 32, "{text}");
    assert!(lines[0].contains("32 views, lambda 2"));
    assert!(lines[1].trim_start().starts_with("rank"));
    let best: Value = ok_json(&["rank", &demo(), "--format", "json", "--top", "1"]);
    let id = best["views"][0]["id"].as_str().expect("id");
    assert!(
        lines[2].split_whitespace().nth(1) == Some(id),
        "{}",
        lines[2]
    );
}

#[test]
fn select_greedy_and_distorted() {
    let ranking = ok_json(&["rank", &demo(), "--format", "json", "--top", "1"]);
    for method in ["greedy", "distorted"] {
        let doc = ok_json(&["select", &demo(), "--k", "3", "--method", method]);
        assert_eq!(doc["version"], 1);
        let picks = doc["selected"].as_array().expect("selected");
        assert!(!picks.is_empty() && picks.len() <= 3);
        let sum: f64 = picks.iter().map(|p| f(&p["marginal_gain"])).sum();
        assert!((sum - f(&doc["total_gain"])).abs() <= 1e-9 * sum.abs().max(1.0));
        assert!(f(&doc["upper_bound"]) >= f(&doc["total_gain"]) - 1e-12);
        for p in picks {
            for key in ["id", "marginal_gain", "cost", "score"] {
                assert!(p.get(key).is_some(), "{method}: missing {key}");
            }
        }
        if method == "greedy" {
            assert_eq!(picks.len(), 3);
            // The first greedy pick maximises gain − lambda·cost: the ranking's best.
            assert_eq!(picks[0]["id"], ranking["views"][0]["id"]);
        }
    }
}

#[test]
fn bench_reports_timings() {
    let doc = ok_json(&["bench", &demo(), "--repeat", "2", "--threads", "1"]);
    assert_eq!(doc["views"], 32);
    assert_eq!(doc["points"], 200);
    assert_eq!(doc["repeat"], 2);
    let median = f(&doc["median_seconds"]);
    assert!(median > 0.0 && median >= f(&doc["min_seconds"]));
    let per = f(&doc["ns_per_view_point"]);
    assert!((per - median * 1e9 / (32.0 * 200.0)).abs() <= 1e-9 * per);
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        vec!["rank", demo().as_str(), "--format", "xml"],
        vec!["rank", demo().as_str(), "--threads", "0"],
        vec!["select", demo().as_str(), "--k", "0"],
        vec!["select", demo().as_str()],
        vec!["bench", demo().as_str(), "--repeat", "0"],
        vec!["rank"],
    ] {
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn bad_scene_fails_every_command_with_the_field() {
    let text = std::fs::read_to_string(demo()).expect("demo");
    let bad = text.replacen("\"lambda\": 2.0", "\"lambda\": -2.0", 1);
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli_rank_bad_lambda.json");
    std::fs::write(&path, bad).expect("write");
    let p = path.to_str().expect("utf-8");
    for args in [
        vec!["rank", p],
        vec!["select", p, "--k", "2"],
        vec!["bench", p],
    ] {
        let out = run(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert_eq!(
            String::from_utf8_lossy(&out.stderr),
            format!("nbv: error: {p}: lambda: must be non-negative, got -2\n")
        );
    }
}

#[test]
fn no_progress_bar_when_stderr_is_not_a_terminal() {
    // 500 × 500 = 250 000 view·points: large enough for a bar on a terminal
    // (the CLI's threshold is 200 000), but stderr is a pipe here.
    let scene = std::env::temp_dir().join(format!("nbv-cli-progress-{}.json", std::process::id()));
    let scene_arg = scene.to_str().expect("utf-8 path");
    let out = run(&[
        "generate", "--shape", "box", "--points", "500", "--views", "500", "--seed", "3", "-o",
        scene_arg,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for args in [
        vec!["rank", scene_arg, "--format", "json", "--threads", "2"],
        vec!["select", scene_arg, "--k", "3", "--threads", "2"],
    ] {
        let out = run(&args);
        assert!(out.status.success(), "{args:?}");
        assert!(
            out.stderr.is_empty(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let doc: Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
        assert_eq!(doc["version"], 1);
    }
    let ranked: Value =
        serde_json::from_slice(&run(&["rank", scene_arg, "--format", "json"]).stdout)
            .expect("stdout is JSON");
    assert_eq!(ranked["views"].as_array().map(Vec::len), Some(500));
    std::fs::remove_file(&scene).expect("scratch file removed");
}
