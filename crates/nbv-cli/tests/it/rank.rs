//! The `nbv` binary: rank, select and bench on the bundled demo scene.

// Helpers outside #[test] functions may panic too: this is test code.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::PathBuf;

use serde_json::Value;

use super::common::{demo, ok_json, run, run_stdin};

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
    let text = std::fs::read_to_string(demo()).expect("demo");
    let piped = run_stdin(&["rank", "-", "--format", "json", "--threads", "1"], &text);
    assert!(piped.status.success());
    assert_eq!(piped.stdout, all.stdout);

    let top: Value = ok_json(&["rank", &demo(), "--format", "json", "--top", "5"]);
    let full: Value = serde_json::from_slice(&all.stdout).expect("json");
    assert_eq!(top["views"].as_array().expect("views").len(), 5);
    assert_eq!(top["views"][4], full["views"][4]);
}

/// `--top N` ranks only the best N views: its JSON views and its table lines are the full
/// ranking's first N (the header still counts every view, the id column is as wide), on a
/// scene with hypotheses too, serially and on two threads.
#[test]
fn rank_top_prints_the_full_rankings_first_lines() {
    let hypotheses = super::common::repo_root()
        .join("examples/scenes/hypotheses/box-two-poses.json")
        .to_string_lossy()
        .into_owned();
    for scene in [demo(), hypotheses] {
        let full_json: Value = ok_json(&["rank", &scene, "--format", "json"]);
        let full_table = run(&["rank", &scene]);
        assert!(full_table.status.success());
        let full_table = String::from_utf8(full_table.stdout).expect("utf-8");
        let full_lines: Vec<&str> = full_table.lines().collect();
        for threads in ["1", "2"] {
            for n in [0usize, 1, 3] {
                let n_arg = n.to_string();
                let top: Value = ok_json(&[
                    "rank",
                    &scene,
                    "--format",
                    "json",
                    "--top",
                    &n_arg,
                    "--threads",
                    threads,
                ]);
                let views = full_json["views"].as_array().expect("views");
                assert_eq!(top["views"].as_array().expect("views")[..], views[..n]);
                assert_eq!(top["prior_entropy"], full_json["prior_entropy"]);
                let table = run(&["rank", &scene, "--top", &n_arg, "--threads", threads]);
                assert!(table.status.success());
                let table = String::from_utf8(table.stdout).expect("utf-8");
                let lines: Vec<&str> = table.lines().collect();
                // The header, the column names, N views, and any footnote lines after.
                assert_eq!(lines[..2 + n], full_lines[..2 + n], "{scene} --top {n}");
                assert_eq!(
                    lines[2 + n..],
                    full_lines[full_lines.len() - (lines.len() - 2 - n)..],
                    "{scene} --top {n}: the footnotes"
                );
            }
        }
    }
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
    // No occlusion in the demo: no `hidden` column.
    assert!(!lines[1].contains("hidden"), "{}", lines[1]);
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
        let doc = ok_json(&[
            "select",
            &demo(),
            "--k",
            "3",
            "--method",
            method,
            "--format",
            "json",
        ]);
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
fn bench_reports_timings_and_the_threads_it_used() {
    let doc = ok_json(&[
        "bench",
        &demo(),
        "--repeat",
        "2",
        "--threads",
        "1",
        "--format",
        "json",
    ]);
    assert_eq!(doc["view_count"], 32);
    assert_eq!(doc["point_count"], 200);
    assert_eq!(doc["repeat"], 2);
    assert_eq!(doc["threads"], 1);
    let median = f(&doc["median_time"]);
    assert!(median > 0.0 && median >= f(&doc["min_time"]));
    let per = f(&doc["time_per_view_point"]);
    assert!((per - median / (32.0 * 200.0)).abs() <= 1e-9 * per);
    let two = ok_json(&[
        "bench",
        &demo(),
        "--repeat",
        "1",
        "--threads",
        "2",
        "--format",
        "json",
    ]);
    assert_eq!(two["threads"], 2);
    // Without --threads: every core, a real count, not null.
    let all = ok_json(&["bench", &demo(), "--repeat", "1", "--format", "json"]);
    assert!(all["threads"].as_u64().expect("a count") >= 1);
    let out = run(&["bench", &demo(), "--repeat", "1", "--threads", "1"]);
    let text = String::from_utf8(out.stdout).expect("utf-8");
    assert!(
        text.contains("32 views × 200 points, 1 threads, 1 repeats"),
        "{text}"
    );
    assert!(text.contains("ns per view·point"), "{text}");
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        vec!["rank", demo().as_str(), "--format", "xml"],
        vec!["rank", demo().as_str(), "--threads", "0"],
        vec!["select", demo().as_str(), "--k", "0"],
        vec!["select", demo().as_str(), "-k", "0"],
        vec!["select", demo().as_str()],
        vec!["select", demo().as_str(), "-k", "2", "--format", "xml"],
        vec!["bench", demo().as_str(), "--format", "xml"],
        vec!["rank", demo().as_str(), "--lambda", "x"],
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
        vec![
            "select",
            scene_arg,
            "--k",
            "3",
            "--threads",
            "2",
            "--format",
            "json",
        ],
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

/// The demo scene as parsed by the library, to compare poses and costs with.
fn demo_scene() -> nbv_scene::scene::Scene {
    nbv_scene::scene::Scene::from_json_str(&std::fs::read_to_string(demo()).expect("demo"))
        .expect("valid")
}

/// `[tx, ty, tz, qw, qx, qy, qz]` of a JSON pose, the quaternion's sign fixed by `w ≥ 0`.
fn pose_numbers(pose: &Value) -> [f64; 7] {
    let t = &pose["translation"];
    let q = &pose["quaternion"];
    let s = if f(&q["w"]) < 0.0 { -1.0 } else { 1.0 };
    [
        f(&t[0]),
        f(&t[1]),
        f(&t[2]),
        s * f(&q["w"]),
        s * f(&q["x"]),
        s * f(&q["y"]),
        s * f(&q["z"]),
    ]
}

fn scene_pose_numbers(t: &pose_belief::Se3) -> [f64; 7] {
    let p = t.translation();
    let [w, x, y, z] = t.rotation().quaternion_wxyz();
    let s = if w < 0.0 { -1.0 } else { 1.0 };
    [p.x, p.y, p.z, s * w, s * x, s * y, s * z]
}

#[test]
fn rank_json_gives_lambda_prior_std_and_each_view_s_pose() {
    let scene = demo_scene();
    let doc = ok_json(&["rank", &demo(), "--format", "json"]);
    assert_eq!(f(&doc["lambda"]), 2.0);
    let prior_std = doc["prior_std"].as_array().expect("prior_std");
    // demo.json: 1 cm per translation axis, 2° per rotation axis.
    for (axis, s) in prior_std.iter().enumerate() {
        let want = if axis < 3 { 0.01 } else { 2f64.to_radians() };
        assert!((f(s) - want).abs() <= 1e-15, "axis {axis}: {s}");
    }
    for v in doc["views"].as_array().expect("views") {
        let id = v["id"].as_str().expect("id");
        let candidate = scene
            .candidates
            .iter()
            .find(|c| c.id == id)
            .expect("a candidate");
        assert_eq!(
            pose_numbers(&v["pose"]),
            scene_pose_numbers(&candidate.t_world_camera)
        );
    }
}

/// `std_axes` names the std entries: the tangent's axes, or a can's quotient coordinates
/// with `null` for the zero padding, in rank and select alike.
#[test]
fn std_axes_name_the_std_entries_with_and_without_a_symmetry() {
    let tangent = ["rho_x", "rho_y", "rho_z", "phi_x", "phi_y", "phi_z"].map(Value::from);
    let doc = ok_json(&["rank", &demo(), "--format", "json"]);
    assert_eq!(doc["std_axes"].as_array().expect("std_axes"), &tangent);
    let doc = ok_json(&["select", &demo(), "-k", "2", "--format", "json"]);
    assert_eq!(doc["std_axes"].as_array().expect("std_axes"), &tangent);

    let can = std::env::temp_dir().join(format!("nbv-cli-can-{}.json", std::process::id()));
    let can = can.to_str().expect("utf-8 path").to_owned();
    let args = [
        "generate", "--shape", "cylinder", "--points", "40", "--views", "8",
    ];
    let out = run(&[&args[..], &["--symmetries", "-o", &can]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let quotient = [
        Value::from("axis_point_x"),
        Value::from("axis_point_y"),
        Value::from("axis_point_z"),
        Value::from("tilt_b"),
        Value::from("tilt_c"),
        Value::Null,
    ];
    let rank = ok_json(&["rank", &can, "--format", "json"]);
    let select = ok_json(&["select", &can, "-k", "2", "--format", "json"]);
    let _ = std::fs::remove_file(&can);
    for doc in [&rank, &select] {
        assert_eq!(doc["std_axes"].as_array().expect("std_axes"), &quotient);
    }
    // The padding entry is the zero it names.
    assert_eq!(f(&rank["prior_std"][5]), 0.0);
    assert_eq!(f(&select["posterior_std"][5]), 0.0);
}

#[test]
fn lambda_overrides_the_scene_s_on_rank_and_select() {
    let doc = ok_json(&["rank", &demo(), "--format", "json", "--lambda", "0"]);
    assert_eq!(f(&doc["lambda"]), 0.0);
    let views = doc["views"].as_array().expect("views");
    for v in views {
        assert_eq!(f(&v["score"]), f(&v["gain"]), "lambda 0: score is the gain");
    }
    // Without the cost the most informative view comes first, and it is not the demo's
    // top view at lambda 2 (v013).
    assert_ne!(views[0]["id"], "v013");
    let sel = ok_json(&[
        "select",
        &demo(),
        "-k",
        "1",
        "--lambda",
        "0",
        "--format",
        "json",
    ]);
    assert_eq!(f(&sel["lambda"]), 0.0);
    assert_eq!(sel["selected"][0]["id"], views[0]["id"]);
    for args in [
        vec!["rank", demo().as_str(), "--lambda", "-1"],
        vec!["select", demo().as_str(), "-k", "2", "--lambda", "nan"],
        vec!["rank", demo().as_str(), "--lambda", "inf"],
    ] {
        let out = run(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("nbv: error: --lambda: "), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn short_k_is_long_k() {
    let long = run(&["select", &demo(), "--k", "3", "--format", "json"]);
    let short = run(&["select", &demo(), "-k", "3", "--format", "json"]);
    assert!(long.status.success());
    assert_eq!(long.stdout, short.stdout);
}

#[test]
fn select_reports_the_poses_of_its_picks_in_visiting_order() {
    let scene = demo_scene();
    let doc = ok_json(&["select", &demo(), "-k", "3", "--format", "json"]);
    assert_eq!(doc["path"], false);
    let picks = doc["selected"].as_array().expect("selected");
    let visits = doc["visits"].as_array().expect("visits");
    // Each view charged from the current view: the visiting order is the pick order.
    assert_eq!(visits.len(), picks.len());
    for (p, v) in picks.iter().zip(visits) {
        assert_eq!(p["id"], v["id"]);
        assert_eq!(f(&p["cost"]), f(&v["cost"]));
        let candidate = scene
            .candidates
            .iter()
            .find(|c| c.id == v["id"].as_str().expect("id"))
            .expect("a candidate");
        assert_eq!(
            pose_numbers(&v["pose"]),
            scene_pose_numbers(&candidate.t_world_camera)
        );
    }
}

#[test]
fn select_path_charges_the_legs_from_the_current_view() {
    let scene = demo_scene();
    let doc = ok_json(&["select", &demo(), "-k", "4", "--path", "--format", "json"]);
    assert_eq!(doc["path"], true);
    let visits = doc["visits"].as_array().expect("visits");
    assert_eq!(visits.len(), 4);
    // demo.json: 1 per metre, 0 per radian, no fixed costs: each leg is the distance from
    // the previous camera centre (the current view's before the first).
    let mut at = *scene
        .current_view
        .as_ref()
        .expect("a current view")
        .translation();
    let mut total = 0.0;
    for v in visits {
        let p = &v["pose"]["translation"];
        let next = pose_belief::Vector3::new(f(&p[0]), f(&p[1]), f(&p[2]));
        let leg = (next - at).norm();
        assert!((f(&v["cost"]) - leg).abs() <= 1e-12, "{v}");
        total += leg;
        at = next;
    }
    assert!((f(&doc["total_cost"]) - total).abs() <= 1e-12);
    let score = f(&doc["total_gain"]) - 2.0 * f(&doc["total_cost"]);
    assert!((f(&doc["total_score"]) - score).abs() <= 1e-12);
    // The picks' insertion costs add up to the path's cost.
    let inserted: f64 = doc["selected"]
        .as_array()
        .expect("selected")
        .iter()
        .map(|p| f(&p["cost"]))
        .sum();
    assert!((inserted - total).abs() <= 1e-12, "{inserted} vs {total}");
    // The same set, visited in order, never costs more than charging each pick from the
    // current view would (the triangle inequality), and here strictly less.
    let mut from_current = 0.0;
    let start = *scene.current_view.as_ref().expect("current").translation();
    for v in visits {
        let p = &v["pose"]["translation"];
        from_current += (pose_belief::Vector3::new(f(&p[0]), f(&p[1]), f(&p[2])) - start).norm();
    }
    assert!(total < from_current, "{total} vs {from_current}");
    // Bit-identical on one and two threads.
    let one = run(&[
        "select",
        &demo(),
        "-k",
        "4",
        "--path",
        "--format",
        "json",
        "--threads",
        "1",
    ]);
    let two = run(&[
        "select",
        &demo(),
        "-k",
        "4",
        "--path",
        "--format",
        "json",
        "--threads",
        "2",
    ]);
    assert!(one.status.success());
    assert_eq!(one.stdout, two.stdout);
    // Distorted greedy charges each view's own cost: no path.
    let out = run(&[
        "select",
        &demo(),
        "-k",
        "2",
        "--path",
        "--method",
        "distorted",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("nbv: error: --path: "));
}

#[test]
fn every_command_defaults_to_a_table_and_tables_show_mm_and_mrad() {
    for args in [
        vec!["rank", demo().as_str()],
        vec!["select", demo().as_str(), "-k", "2"],
        vec!["select", demo().as_str(), "-k", "2", "--path"],
        vec!["simulate", demo().as_str(), "--stop", "views:1"],
        vec!["bench", demo().as_str(), "--repeat", "1"],
    ] {
        let out = run(&args);
        assert!(out.status.success(), "{args:?}");
        let text = String::from_utf8(out.stdout).expect("utf-8");
        assert!(
            serde_json::from_str::<Value>(&text).is_err(),
            "{args:?}: a table, not JSON"
        );
        assert!(!text.contains("deg"), "{args:?}: {text}");
        if args[0] != "bench" {
            assert!(
                text.contains("mm") && text.contains("mrad"),
                "{args:?}: {text}"
            );
        }
        let mut json = args.clone();
        json.extend(["--format", "json"]);
        let doc = ok_json(&json);
        assert_eq!(doc["version"], 1, "{json:?}");
    }
    let out = run(&["select", &demo(), "-k", "3"]);
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let lines: Vec<&str> = text.lines().collect();
    // Title, header, 3 picks, total, bound, visit header, 3 visits.
    assert_eq!(lines.len(), 11, "{text}");
    assert!(
        lines[0].contains("greedy, 3 of 32 views, lambda 2"),
        "{text}"
    );
    assert!(lines[7].contains("x/mm"), "{text}");
}
