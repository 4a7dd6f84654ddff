//! The format of every error the command prints: `nbv: error: FILE: FIELD: what is wrong`,
//! FILE left out when no file is at fault, a flag as FIELD when a flag is, no repeated
//! prefix, no internal names. One row per kind of error, run against the binary.

use std::path::PathBuf;

use serde_json::{Value, json};

use super::common::{demo, run_stdin, temp_dir};

fn dir() -> PathBuf {
    temp_dir("cli_errors")
}

/// Writes `contents` to a file in the temp dir; returns its path.
fn file(name: &str, contents: &str) -> String {
    let path = dir().join(name);
    std::fs::write(&path, contents).expect("write");
    path.to_str().expect("utf-8 path").to_owned()
}

/// The demo scene with `edit` applied, written to `name`.
pub(crate) fn mutated(name: &str, edit: impl FnOnce(&mut Value)) -> String {
    let text = std::fs::read_to_string(demo()).expect("demo");
    let mut doc: Value = serde_json::from_str(&text).expect("demo is JSON");
    edit(&mut doc);
    file(name, &serde_json::to_string(&doc).expect("serialise"))
}

/// The scene files the cases read, by name.
struct Scenes {
    lambda: String,
    weight: String,
    current: String,
    sigma: String,
    covariance: String,
    far: String,
    quaternion: String,
}

fn scenes() -> Scenes {
    Scenes {
        lambda: mutated("lambda.json", |d| {
            d["lambda"] = json!(1e308);
            d["cost"] = json!({"translation_weight": 10.0});
        }),
        weight: mutated("weight.json", |d| {
            d["cost"] = json!({"translation_weight": 1e308});
        }),
        current: mutated("current.json", |d| {
            d["current_view"]["translation"] = json!([1e308, 0.0, 0.0]);
        }),
        sigma: mutated("sigma.json", |d| d["camera"]["pixel_sigma"] = json!(1e-300)),
        covariance: mutated("covariance.json", |d| {
            d["object"]["covariance"][0][0] = json!(1e308);
        }),
        far: mutated("far.json", |d| {
            d["candidates"][3]["pose"]["translation"] = json!([1e308, 0.0, 0.0]);
            d.as_object_mut().map(|o| o.remove("current_view"));
        }),
        quaternion: mutated("quaternion.json", |d| {
            d["current_view"]["quaternion"] = json!([1.0, 0.0, 0.0, 0.0]);
        }),
    }
}

/// (arguments, stdin, exit code, stderr) for every kind of error.
fn cases() -> Vec<(Vec<String>, &'static str, i32, String)> {
    let s = scenes();
    let d = demo();
    let ambiguous =
        "an array is ambiguous: ROS orders a quaternion x, y, z, w and this format w, x, y, z";
    let score_overflow = "so its score gain − lambda · cost would not be a number";
    let pose_array = file("pose_array.json", "[[0, 0, 0.6], [1, 0, 0, 0]]");
    let quaternion_array = file(
        "quaternion_array.json",
        r#"{"translation": [0, 0, 0.6], "quaternion": [0, 0, 0, 1]}"#,
    );
    let not_unit = file(
        "not_unit.json",
        r#"{"translation": [0, 0, 0.6], "quaternion": {"w": 2, "x": 0, "y": 0, "z": 0}}"#,
    );
    let no_rotation = file("no_rotation.json", r#"{"translation": [0, 0, 0.6]}"#);
    let bad_rule = file("bad_rule.json", r#"{"kind": "max_views", "views": "x"}"#);
    let bad_group = file(
        "bad_group.json",
        r#"{"kind": "direction_std", "groups": [{"name": "x", "directions": [[1,0,0,0,0,0]], "max_std": -1}]}"#,
    );
    let missing = "/nonexistent/scene.json".to_owned();
    let sim = |extra: &[&str]| {
        let mut a = vec!["simulate".to_owned(), d.clone()];
        a.extend(extra.iter().map(|s| (*s).to_owned()));
        a
    };
    let args = |a: &[&str]| a.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
    let e = |file: &str, rest: &str| format!("nbv: error: {file}: {rest}\n");
    let flag = |rest: &str| format!("nbv: error: {rest}\n");
    let help = "\n\nFor more information, try '--help'.\n";
    vec![
        // Files that cannot be read or written.
        (
            args(&["rank", &missing]),
            "",
            1,
            e(
                &missing,
                "cannot read: No such file or directory (os error 2)",
            ),
        ),
        (
            args(&[
                "generate",
                "--shape",
                "box",
                "--points",
                "3",
                "--views",
                "2",
                "-o",
                "/nonexistent/dir/x.json",
            ]),
            "",
            1,
            e(
                "/nonexistent/dir/x.json",
                "cannot write: No such file or directory (os error 2)",
            ),
        ),
        // Scene documents: syntax, shape, a field, a pose.
        (
            args(&["check", "-"]),
            "{",
            1,
            e(
                "<stdin>",
                ".: EOF while parsing an object at line 1 column 1",
            ),
        ),
        (
            args(&["check", "-"]),
            "[1]",
            1,
            e(
                "<stdin>",
                ".: invalid type: sequence, expected a scene object",
            ),
        ),
        (
            args(&["rank", &s.quaternion]),
            "",
            1,
            e(
                &s.quaternion,
                &format!(
                    "current_view.quaternion: invalid type: sequence, expected an object with named fields w, x, y, z; {ambiguous}"
                ),
            ),
        ),
        // The scene's data, named by field, from every command that reads it.
        (
            args(&["rank", &s.lambda]),
            "",
            1,
            e(
                &s.lambda,
                &format!(
                    "lambda: too large: lambda 1e308 times the cost 4.214964908664391 of candidates[0] (\"v000\") overflows, {score_overflow}"
                ),
            ),
        ),
        (
            args(&["select", &s.weight, "--k", "2"]),
            "",
            1,
            e(
                &s.weight,
                &format!(
                    "cost.translation_weight: too large: lambda 2 times the cost 9.236594471466083e307 of candidates[25] (\"v025\") overflows, {score_overflow}"
                ),
            ),
        ),
        (
            args(&["bench", &s.current, "--repeat", "1"]),
            "",
            1,
            e(
                &s.current,
                "current_view.translation: too far from the other views: the motion cost from current_view to candidates[0].pose is inf (the distance overflows an f64; translations are in metres)",
            ),
        ),
        (
            args(&["rank", &s.sigma]),
            "",
            1,
            e(
                &s.sigma,
                "camera.pixel_sigma: too small: the information of candidates[0] (\"v000\") is not finite (it scales as 1/pixel_sigma² = inf per px²)",
            ),
        ),
        (
            args(&["rank", &s.covariance]),
            "",
            1,
            e(
                &s.covariance,
                "object.covariance: too extreme: the information gain of candidate \"v000\" (index 0) overflows (the covariance times the view's information is beyond an f64)",
            ),
        ),
        (
            args(&["select", &s.far, "--k", "1", "--method", "distorted"]),
            "",
            0,
            String::new(),
        ),
        (
            args(&["simulate", &s.far]),
            "",
            1,
            e(
                &s.far,
                "candidates[3].pose.translation: too far from the other views: the motion cost from candidates[0].pose to candidates[3].pose is inf (the distance overflows an f64; translations are in metres)",
            ),
        ),
        (
            args(&["check", &s.sigma]),
            "",
            1,
            e(
                &s.sigma,
                "camera.pixel_sigma: too small: the information of candidates[0] (\"v000\") is not finite (it scales as 1/pixel_sigma² = inf per px²)",
            ),
        ),
        // Flags of simulate: each names the flag, once.
        (
            sim(&["--policy", "fixed:v013,nope"]),
            "",
            1,
            flag(
                "--policy: unknown view id \"nope\" (the candidates are v000, v001, v002, v003, v004, ...)",
            ),
        ),
        (
            sim(&["--policy", "fixed:nope"]),
            "",
            1,
            flag(
                "--policy: unknown view id \"nope\" (the candidates are v000, v001, v002, v003, v004, ...)",
            ),
        ),
        (
            sim(&["--policy", "gain-cost:-1"]),
            "",
            1,
            flag("--policy: `gain-cost:-1`: lambda must be non-negative (as a scene's), got -1"),
        ),
        (
            sim(&["--policy", "best"]),
            "",
            1,
            flag(
                "--policy: unknown policy `best` (use greedy, gain-cost:LAMBDA, random or fixed:ID,ID,...)",
            ),
        ),
        (
            sim(&["--policy", "gain-cost:x"]),
            "",
            1,
            flag("--policy: `x` is not a finite number"),
        ),
        (
            sim(&["--stop", "views:x"]),
            "",
            1,
            flag("--stop: `views:x` needs a whole number"),
        ),
        (
            sim(&["--stop", "bogus:1"]),
            "",
            1,
            flag(
                "--stop: unknown rule `bogus:1` (use views:N, cost:C, std:T,R, psucc:RHO:H1..H6, mssd:TAU:RHO or adds:TAU:RHO)",
            ),
        ),
        (
            sim(&["--stop", "cost:-1"]),
            "",
            1,
            flag("--stop: `cost:-1`: the budget must be positive, got -1"),
        ),
        (
            sim(&["--stop", "std:0,0.01"]),
            "",
            1,
            flag("--stop: `std:0,0.01`: the translation threshold must be positive, got 0"),
        ),
        (
            sim(&["--stop", "psucc:1.5:1,1,1,1,1,1"]),
            "",
            1,
            flag("--stop: `psucc:1.5:1,1,1,1,1,1`: RHO must lie strictly between 0 and 1, got 1.5"),
        ),
        (
            sim(&["--stop", "psucc:0.9:1,1,-1,1,1,1"]),
            "",
            1,
            flag("--stop: `psucc:0.9:1,1,-1,1,1,1`: half-width H3 must be positive, got -1"),
        ),
        (
            sim(&["--stop", "psucc:0.9:1,1"]),
            "",
            1,
            flag("--stop: `psucc:` needs 6 half-widths, got 2"),
        ),
        (
            sim(&["--gripper", "1,2"]),
            "",
            1,
            flag("--gripper: needs 7 numbers TX,TY,TZ,QW,QX,QY,QZ, got 2"),
        ),
        (
            sim(&["--gripper", "0,0,0,2,0,0,0"]),
            "",
            1,
            flag("--gripper: quaternion is not unit: norm 2 differs from 1 by more than 0.000001"),
        ),
        (
            sim(&["--huber-px=-1"]),
            "",
            1,
            flag("--huber-px: must be positive and finite, got -1"),
        ),
        // A negative number after a space is the flag's value too, not an unknown
        // argument: the flag's own check answers.
        (
            sim(&["--huber-px", "-1"]),
            "",
            1,
            flag("--huber-px: must be positive and finite, got -1"),
        ),
        (
            sim(&["--trials", "-1"]),
            "",
            2,
            format!("nbv: error: --trials: -1 is not in 1..=4294967295{help}"),
        ),
        // Pose and rule files: FILE, then the field in it.
        (
            sim(&["--true-pose", &pose_array]),
            "",
            1,
            e(
                &pose_array,
                &format!(
                    ".: invalid type: sequence, expected a pose object {{\"translation\": [x, y, z], \"quaternion\": {{\"w\": .., \"x\": .., \"y\": .., \"z\": ..}}}}; {ambiguous}"
                ),
            ),
        ),
        (
            sim(&["--gripper-file", &quaternion_array]),
            "",
            1,
            e(
                &quaternion_array,
                &format!(
                    "quaternion: invalid type: sequence, expected an object with named fields w, x, y, z; {ambiguous}"
                ),
            ),
        ),
        (
            sim(&["--true-pose", &not_unit]),
            "",
            1,
            e(
                &not_unit,
                "quaternion: quaternion is not unit: norm 2 differs from 1 by more than 0.000001",
            ),
        ),
        (
            sim(&["--true-pose", &no_rotation]),
            "",
            1,
            e(
                &no_rotation,
                ".: pose must give exactly one of \"quaternion\" or \"rotation\", found neither",
            ),
        ),
        (
            sim(&["--stop-file", &bad_rule]),
            "",
            1,
            e(
                &bad_rule,
                "views: invalid type: string \"x\", expected usize",
            ),
        ),
        (
            sim(&["--stop-file", &bad_group]),
            "",
            1,
            e(
                &bad_group,
                "groups[0]: `max_std` must be positive and finite, got -1",
            ),
        ),
        // Flags of generate.
        (
            args(&[
                "generate", "--shape", "box", "--points", "3", "--views", "2", "--radius", "-1",
            ]),
            "",
            1,
            flag("--radius: must be positive and finite, got -1"),
        ),
        (
            args(&[
                "generate", "--shape", "box", "--points", "3", "--views", "2", "--lambda", "-1",
            ]),
            "",
            1,
            flag("--lambda: must be finite and non-negative, got -1"),
        ),
        // Values clap rejects (exit 2): the flag, then why.
        (
            args(&["rank", &d, "--threads", "65535"]),
            "",
            2,
            format!(
                "nbv: error: --threads: at most 256: more threads than cores only add start-up and scheduling overhead, and a pool of thousands takes minutes to build{help}"
            ),
        ),
        (
            args(&["rank", &d, "--threads", "0"]),
            "",
            2,
            format!("nbv: error: --threads: needs at least 1 thread{help}"),
        ),
    ]
}

#[test]
fn every_error_reads_file_field_what() {
    let mut failures = Vec::new();
    for (args, stdin, code, expected) in cases() {
        let out = run_stdin(&args.iter().map(String::as_str).collect::<Vec<_>>(), stdin);
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        if out.status.code() != Some(code) || stderr != expected {
            failures.push(format!(
                "nbv {}\n  exit {:?} (expected {code})\n  got:      {stderr:?}\n  expected: {expected:?}",
                args.join(" "),
                out.status.code()
            ));
        }
        // Never a doubled prefix, never an internal name.
        for bad in [
            "error: error",
            "invalid --",
            "simulate:",
            "generate:",
            "huber_px",
            "direction group",
        ] {
            assert!(!stderr.contains(bad), "{args:?}: {bad:?} in {stderr:?}");
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn usage_errors_keep_the_prefix_and_the_exit_code() {
    for args in [
        vec!["rank", "--format", "xml"],
        vec!["select", "x.json"],
        vec!["frobnicate"],
    ] {
        let out = run_stdin(&args, "");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr.starts_with("nbv: error: "), "{args:?}: {stderr}");
        assert!(!stderr.contains("error: error"), "{stderr}");
    }
    // Help and version are not errors.
    let out = run_stdin(&["--version"], "");
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("nbv "));
}

#[test]
fn check_fails_exactly_when_rank_select_or_simulate_fails() {
    // Mutations the command-line fuzzing found, and extreme values that are still fine.
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(&str, Edit)> = vec![
        ("valid", Box::new(|_| {})),
        (
            "lambda",
            Box::new(|d| {
                d["lambda"] = json!(1e308);
                d["cost"] = json!({"translation_weight": 10.0});
            }),
        ),
        ("lambda_fits", Box::new(|d| d["lambda"] = json!(1e300))),
        (
            "weight",
            Box::new(|d| d["cost"] = json!({"translation_weight": 1e308})),
        ),
        (
            "rotation_weight",
            Box::new(|d| {
                d["cost"] = json!({"translation_weight": 1.0, "rotation_weight": 1e308});
            }),
        ),
        (
            "current",
            Box::new(|d| d["current_view"]["translation"] = json!([1e308, 0.0, 0.0])),
        ),
        (
            "current_far",
            Box::new(|d| d["current_view"]["translation"] = json!([1e150, 0.0, 0.0])),
        ),
        (
            "sigma",
            Box::new(|d| d["camera"]["pixel_sigma"] = json!(1e-300)),
        ),
        (
            "sigma_small",
            Box::new(|d| d["camera"]["pixel_sigma"] = json!(1e-100)),
        ),
        (
            "normal",
            Box::new(|d| d["object"]["normals"][1] = json!([1e308, 0.0, 0.0])),
        ),
        // Below MIN_NORMAL_NORM: refused by every command alike.
        (
            "normal_tiny",
            Box::new(|d| d["object"]["normals"][1] = json!([0.0, 1e-200, 0.0])),
        ),
        (
            "covariance",
            Box::new(|d| d["object"]["covariance"][0][0] = json!(1e308)),
        ),
        (
            "candidate_far",
            Box::new(|d| {
                d["candidates"][3]["pose"]["translation"] = json!([1e308, 0.0, 0.0]);
                d.as_object_mut().map(|o| o.remove("current_view"));
            }),
        ),
        (
            "candidate_far_current",
            Box::new(|d| {
                d["candidates"][3]["pose"]["translation"] = json!([1e308, 0.0, 0.0]);
            }),
        ),
    ];
    let ok = |args: &[&str]| run_stdin(args, "").status.success();
    for (name, edit) in cases {
        let path = mutated(&format!("check_{name}.json"), edit);
        let p = path.as_str();
        let check = ok(&["check", p]);
        let rank = ok(&["rank", p, "--format", "json"]);
        let select = ok(&["select", p, "--k", "3"]);
        let distorted = ok(&["select", p, "--k", "3", "--method", "distorted"]);
        let simulate = ok(&["simulate", p, "--stop", "views:3", "--format", "json"]);
        assert_eq!(
            check,
            rank && select && distorted && simulate,
            "{name}: check {check}, rank {rank}, select {select}, distorted {distorted}, simulate {simulate}"
        );
        // The fuzzed scenes fail, and `check` with them.
        let expected_ok = matches!(
            name,
            "valid" | "lambda_fits" | "current_far" | "sigma_small" | "normal"
        );
        assert_eq!(check, expected_ok, "{name}");
    }
}

#[test]
fn outputs_hold_no_null_where_a_number_belongs() {
    // Extreme but valid: lambda 1e300 and costs below 1 keep every score finite.
    let path = mutated("finite_lambda.json", |d| d["lambda"] = json!(1e300));
    for args in [
        vec!["rank", path.as_str(), "--format", "json"],
        vec!["select", path.as_str(), "--k", "3", "--format", "json"],
        vec![
            "simulate",
            path.as_str(),
            "--policy",
            "gain-cost:1e300",
            "--format",
            "json",
        ],
    ] {
        let out = run_stdin(&args, "");
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout);
        let doc: Value = serde_json::from_str(&text).expect("JSON");
        let score = doc["views"][0]["score"]
            .as_f64()
            .or_else(|| doc["total_score"].as_f64())
            .or_else(|| doc["summary"]["total_cost"]["mean"].as_f64());
        assert!(score.is_some_and(f64::is_finite), "{args:?}: {text}");
        assert!(!text.contains("\"score\": null"), "{args:?}");
    }
}
