//! Every command's JSON against `docs/output.schema.json`, on every bundled scene: the schema
//! holds the output to one vocabulary (SI units, no unit suffixes, the same name for the same
//! quantity), and its `additionalProperties: false` catches a field renamed in one command.

// Helpers outside #[test] functions may panic too: this is test code.
#![allow(clippy::expect_used, clippy::unwrap_used, clippy::panic)]

use serde_json::{Value, json};

use super::common::{ok_json, repo_root, run};
use super::json_schema::Validator;

/// Unit suffixes a JSON name must not carry: numbers are SI or nats by convention.
const UNIT_SUFFIXES: &[&str] = &[
    "_nats", "_m", "_mm", "_rad", "_mrad", "_deg", "_s", "_seconds", "_ns", "_px",
];

fn schema() -> Value {
    let path = repo_root().join("docs/output.schema.json");
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The schema of one command's document: `#/$defs/<name>` with the same `$defs`.
fn command_schema(schema: &Value, name: &str) -> Value {
    json!({"$ref": format!("#/$defs/{name}"), "$defs": schema["$defs"].clone()})
}

fn bundled_scenes() -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(repo_root().join("examples/scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| p.to_str().unwrap().to_owned())
        .collect();
    files.sort();
    assert!(files.len() >= 3, "{files:?}");
    files
}

/// Every object key in `doc`, with its JSON pointer.
fn keys(doc: &Value, path: &str, out: &mut Vec<(String, String)>) {
    match doc {
        Value::Object(map) => {
            for (k, v) in map {
                out.push((format!("{path}/{k}"), k.clone()));
                keys(v, &format!("{path}/{k}"), out);
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                keys(v, &format!("{path}/{i}"), out);
            }
        }
        _ => {}
    }
}

/// Each command's documents on `scene`, with the name of their schema.
fn documents(scene: &str) -> Vec<(&'static str, Vec<&str>)> {
    vec![
        ("rank", vec!["rank", scene]),
        ("check", vec!["check", scene]),
        ("rank", vec!["rank", scene, "--top", "2", "--lambda", "0.5"]),
        ("select", vec!["select", scene, "-k", "3"]),
        (
            "select",
            vec!["select", scene, "-k", "3", "--method", "distorted"],
        ),
        ("select", vec!["select", scene, "-k", "3", "--path"]),
        (
            "bench",
            vec!["bench", scene, "--repeat", "1", "--threads", "1"],
        ),
        ("simulate", vec!["simulate", scene, "--seed", "2"]),
        (
            "simulate",
            vec![
                "simulate",
                scene,
                "--trials",
                "2",
                "--stop",
                "psucc:0.9:0.002,0.002,0.002,0.02,0.02,0.02+views:3+cost:0.5",
            ],
        ),
        (
            "simulate",
            vec!["simulate", scene, "--stop", "views:2", "--policy", "random"],
        ),
    ]
}

#[test]
fn every_command_s_json_is_valid_against_the_output_schema() {
    let schema = schema();
    let any = Validator::new(&schema);
    let mut checked = 0;
    for scene in bundled_scenes() {
        for (name, mut args) in documents(&scene) {
            args.extend(["--format", "json"]);
            let doc = ok_json(&args);
            let one = command_schema(&schema, name);
            let errors = Validator::new(&one).errors(&doc);
            assert!(errors.is_empty(), "{args:?}: {errors:#?}");
            // The top-level schema tells the documents apart: exactly one branch matches.
            let errors = any.errors(&doc);
            assert!(errors.is_empty(), "{args:?}: {errors:#?}");
            let mut names = Vec::new();
            keys(&doc, "", &mut names);
            for (pointer, key) in names {
                if pointer.contains("/stop_reasons/") {
                    continue; // keys are stop-reason kinds, not field names
                }
                assert!(
                    !UNIT_SUFFIXES.iter().any(|s| key.ends_with(s)),
                    "{args:?}: {pointer} carries a unit suffix"
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 30);
}

#[test]
fn the_schema_rejects_the_old_dialects() {
    let schema = schema();
    let demo = repo_root().join("examples/scenes/demo.json");
    let demo = demo.to_str().unwrap();
    let rank = ok_json(&["rank", demo, "--format", "json", "--top", "1"]);
    let simulate = ok_json(&["simulate", demo, "--format", "json", "--stop", "views:1"]);
    let bench = ok_json(&["bench", demo, "--format", "json", "--repeat", "1"]);
    let renamed = |doc: &Value, pointer: &str, old: &str, new: &str| -> Value {
        let mut doc = doc.clone();
        let object = doc.pointer_mut(pointer).unwrap().as_object_mut().unwrap();
        let value = object.remove(new).unwrap();
        object.insert(old.to_owned(), value);
        doc
    };
    for (name, doc) in [
        ("rank", renamed(&rank, "/views/0", "gain_nats", "gain")),
        ("rank", renamed(&rank, "/views/0", "view_id", "id")),
        (
            "simulate",
            renamed(&simulate, "/trials/0/steps/0", "view_id", "id"),
        ),
        (
            "simulate",
            renamed(
                &simulate,
                "/trials/0/steps/0",
                "predicted_gain_nats",
                "gain",
            ),
        ),
        (
            "simulate",
            renamed(&simulate, "/trials/0/steps/0", "measurements", "seen"),
        ),
        (
            "simulate",
            renamed(
                &simulate,
                "/trials/0",
                "initial_entropy_nats",
                "prior_entropy",
            ),
        ),
        (
            "bench",
            renamed(&bench, "", "ns_per_view_point", "time_per_view_point"),
        ),
    ] {
        let one = command_schema(&schema, name);
        assert!(
            !Validator::new(&one).errors(&doc).is_empty(),
            "{name}: {doc}"
        );
    }
    let mut null_threads = bench.clone();
    null_threads["threads"] = Value::Null;
    let one = command_schema(&schema, "bench");
    assert!(!Validator::new(&one).errors(&null_threads).is_empty());
}

#[test]
fn eval_json_is_valid_against_the_output_schema() {
    // The bundled scenes' folder as a suite (no manifest: every *.json, k = 3, every policy).
    let schema = schema();
    let folder = repo_root().join("examples/scenes");
    let doc = ok_json(&["eval", folder.to_str().unwrap(), "--format", "json"]);
    let errors = Validator::new(&command_schema(&schema, "eval")).errors(&doc);
    assert!(errors.is_empty(), "{errors:#?}");
    assert!(Validator::new(&schema).errors(&doc).is_empty());
    assert_eq!(
        doc["records"].as_array().unwrap().len(),
        bundled_scenes().len() * 6 - doc["not_computed"].as_array().unwrap().len()
    );
    let mut names = Vec::new();
    keys(&doc, "", &mut names);
    for (pointer, key) in names {
        if pointer.contains("/stop_reasons/") {
            continue;
        }
        assert!(
            !UNIT_SUFFIXES.iter().any(|s| key.ends_with(s)),
            "{pointer} carries a unit suffix"
        );
    }
}

/// Competing hypotheses (`examples/scenes/hypotheses/`): `rank --format json` carries
/// `hypothesis_mi` on every view, valid against the schema and bracketed by 0 and the
/// weights' entropy; the table shows the lower bound; selection refuses the scene by name
/// and exits non-zero.
#[test]
fn rank_json_with_hypotheses_carries_the_bounds() {
    let scene = repo_root().join("examples/scenes/hypotheses/box-two-poses.json");
    let scene = scene.to_str().unwrap();
    let doc = ok_json(&["rank", scene, "--format", "json"]);
    let schema = schema();
    let errors = Validator::new(&command_schema(&schema, "rank")).errors(&doc);
    assert!(errors.is_empty(), "{errors:#?}");
    let h_w = -(0.7f64 * 0.7f64.ln() + 0.3 * 0.3f64.ln());
    let views = doc["views"].as_array().unwrap();
    assert_eq!(views.len(), 64);
    for v in views {
        let (lower, upper) = (
            v["hypothesis_mi"]["lower"].as_f64().unwrap(),
            v["hypothesis_mi"]["upper"].as_f64().unwrap(),
        );
        assert!(
            0.0 <= lower && lower <= upper && upper <= h_w + 1e-12,
            "{v}"
        );
    }
    // The top view sees the box: the quarter turn is told apart to within 1e-3 nats.
    assert!((views[0]["hypothesis_mi"]["lower"].as_f64().unwrap() - h_w).abs() < 1e-3);
    let table = run(&["rank", scene, "--top", "1"]);
    let text = String::from_utf8(table.stdout).unwrap();
    assert!(text.contains("I(h;z)/nats"), "{text}");
    let select = run(&["select", scene, "-k", "2"]);
    assert!(!select.status.success());
    let err = String::from_utf8(select.stderr).unwrap();
    assert!(
        err.contains("set selection needs a single Gaussian belief"),
        "{err}"
    );
    // Without hypotheses there is no such key (the key is new, the rest unchanged).
    let demo = repo_root().join("examples/scenes/demo.json");
    let plain = ok_json(&[
        "rank",
        demo.to_str().unwrap(),
        "--format",
        "json",
        "--top",
        "1",
    ]);
    assert!(plain["views"][0].get("hypothesis_mi").is_none());
}

/// `simulate` on the two-hypothesis example: the trial logs carry the prior's weights, the
/// truth's hypothesis and each step's weights and bounds, valid against the schema; the
/// quarter turn is told apart by the first view, so one hypothesis is left after it and it
/// is the one the truth came from.
#[test]
fn simulate_json_with_hypotheses_carries_the_weights() {
    let scene = repo_root().join("examples/scenes/hypotheses/box-two-poses.json");
    let scene = scene.to_str().unwrap();
    let doc = ok_json(&[
        "simulate", scene, "--format", "json", "--stop", "views:2", "--trials", "4", "--seed", "7",
    ]);
    let errors = Validator::new(&command_schema(&schema(), "simulate")).errors(&doc);
    assert!(errors.is_empty(), "{errors:#?}");
    for trial in doc["trials"].as_array().unwrap() {
        let prior = trial["prior_hypotheses"].as_array().unwrap();
        assert_eq!(prior.len(), 2);
        assert!((prior[0]["weight"].as_f64().unwrap() - 0.7).abs() < 1e-12);
        let truth = trial["true_hypothesis"].as_u64().unwrap();
        let first = &trial["steps"][0];
        // Within 1e-3 of the weights' entropy, all there is to tell.
        let h_w = -(0.7f64 * 0.7f64.ln() + 0.3 * 0.3f64.ln());
        let lower = first["hypothesis_mi"]["lower"].as_f64().unwrap();
        assert!(
            (lower - h_w).abs() < 1e-3 && lower <= h_w + 1e-12,
            "{first}"
        );
        let weights = first["hypotheses"].as_array().unwrap();
        assert_eq!(weights.len(), 1, "{first}");
        assert_eq!(weights[0]["label"].as_u64().unwrap(), truth, "{trial}");
    }
    // The table adds the count and the heaviest hypothesis per step.
    let table = run(&["simulate", scene, "--stop", "views:1", "--seed", "7"]);
    let text = String::from_utf8(table.stdout).unwrap();
    assert!(
        text.contains("hypotheses (heaviest: label weight)"),
        "{text}"
    );
    assert!(
        text.contains("the truth was drawn from hypothesis"),
        "{text}"
    );
    // A scene without hypotheses has none of the keys.
    let demo = repo_root().join("examples/scenes/demo.json");
    let plain = ok_json(&[
        "simulate",
        demo.to_str().unwrap(),
        "--format",
        "json",
        "--stop",
        "views:1",
    ]);
    for key in ["prior_hypotheses", "true_hypothesis"] {
        assert!(plain["trials"][0].get(key).is_none(), "{key}");
    }
    for key in ["hypotheses", "hypothesis_mi"] {
        assert!(plain["trials"][0]["steps"][0].get(key).is_none(), "{key}");
    }
}
