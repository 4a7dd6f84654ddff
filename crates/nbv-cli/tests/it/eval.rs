//! `nbv eval`: a suite of generated scenes with a broken entry, every format, the plots.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

use super::common::{NBV, fresh_dir, run};

fn temp_dir(tag: &str) -> PathBuf {
    fresh_dir(&format!("cli_eval_{tag}"))
}

/// Three generated scenes and a broken one between them, in a manifest.
fn suite(dir: &Path) -> PathBuf {
    for (name, shape, layout, views) in [
        ("a.json", "box", "sphere", "10"),
        ("b.json", "sphere", "hemisphere", "12"),
        ("c.json", "cylinder", "sphere", "9"),
    ] {
        let out = Command::new(NBV)
            .args([
                "generate", "--shape", shape, "--layout", layout, "--points", "40",
            ])
            .args(["--views", views, "--lambda", "0.2", "-o"])
            .arg(dir.join(name))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    std::fs::write(dir.join("broken.json"), r#"{"version": 1, "camera": 3}"#).unwrap();
    let manifest = dir.join("suite.json");
    std::fs::write(
        &manifest,
        r#"{"version": 1, "name": "tiny", "scenes": ["a.json", "broken.json", "b.json", "c.json"],
            "k": 3, "trials": 2, "seed": 5, "stop": "std:0.0005,0.005+views:5"}"#,
    )
    .unwrap();
    manifest
}

fn eval(args: &[&str]) -> (i32, String, String) {
    let mut all = vec!["eval"];
    all.extend_from_slice(args);
    let out = run(&all);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Every record with its wall time removed.
fn records_without_seconds(doc: &Value) -> Vec<Value> {
    doc["records"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r.as_object_mut().unwrap().remove("seconds");
            r
        })
        .collect()
}

#[test]
fn a_broken_scene_is_reported_the_rest_kept_and_threads_change_nothing() {
    let dir = temp_dir("suite");
    let manifest = suite(&dir);
    let manifest = manifest.to_str().unwrap();
    let (code1, json1, err1) = eval(&[manifest, "--format", "json", "--threads", "1"]);
    let (code2, json2, _) = eval(&[manifest, "--format", "json", "--threads", "2"]);
    assert_eq!((code1, code2), (1, 1), "{err1}");
    let broken = dir.join("broken.json");
    assert!(
        err1.contains(&format!("nbv: error: {}: ", broken.display())),
        "{err1}"
    );
    assert!(
        err1.contains(&format!("nbv: error: {manifest}: 1 of 4 scenes failed")),
        "{err1}"
    );
    let (doc1, doc2): (Value, Value) = (
        serde_json::from_str(&json1).unwrap(),
        serde_json::from_str(&json2).unwrap(),
    );
    assert_eq!(
        records_without_seconds(&doc1),
        records_without_seconds(&doc2)
    );
    let records = doc1["records"].as_array().unwrap();
    assert_eq!(records.len(), 3 * 6);
    assert_eq!(doc1["failures"][0]["scene"], "broken.json");
    assert_eq!(doc1["failures"][0]["scene_index"], 1);
    // Greedy and lazy greedy pick the same views; nothing beats the oracle or the bound.
    for scene in ["a.json", "b.json", "c.json"] {
        let of = |p: &str| {
            records
                .iter()
                .find(|r| r["scene"] == scene && r["policy"] == p)
                .unwrap()
        };
        assert_eq!(of("greedy")["selected"], of("lazy")["selected"]);
        let optimum = of("oracle")["optimum"].as_f64().unwrap();
        for r in records.iter().filter(|r| r["scene"] == scene) {
            let gain = r["total_gain"].as_f64().unwrap();
            assert!(gain <= optimum * (1.0 + 1e-12), "{r}");
            assert!(optimum <= r["upper_bound"].as_f64().unwrap() * (1.0 + 1e-12));
        }
    }
}

#[test]
fn table_markdown_and_plots() {
    let dir = temp_dir("formats");
    let manifest = suite(&dir);
    let plots = dir.join("plots");
    let (code, table, _) = eval(&[
        manifest.to_str().unwrap(),
        "--plots",
        plots.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(
        table.starts_with("suite tiny: 4 scenes (1 failed), k = 3, 2 trials"),
        "{table}"
    );
    assert!(table.contains("gain/nats"), "{table}");
    assert!(
        table
            .lines()
            .any(|l| l.starts_with("greedy ") && l.contains(" 3 ")),
        "{table}"
    );
    let out = dir.join("summary.md");
    let (_, stdout, _) = eval(&[
        manifest.to_str().unwrap(),
        "--format",
        "markdown",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(stdout.is_empty());
    let md = std::fs::read_to_string(&out).unwrap();
    assert!(md.starts_with("## Suite `tiny`: 3 scenes, k = 3\n"), "{md}");
    assert!(md.contains("| policy | scenes | gain/nats |"), "{md}");
    assert!(md.contains("\n| oracle | 3 | "), "{md}");
    assert!(md.contains("Failed scenes:"), "{md}");
    for (file, needles) in [
        (
            "gain-vs-k.svg",
            &[
                "Suite tiny",
                "(nats)",
                "views selected, j (count)",
                "greedy",
                "oracle",
            ][..],
        ),
        (
            "views-to-stop.svg",
            &[
                "Suite tiny",
                "views to stop (count",
                "95 % t interval",
                "ring (3 scenes)",
            ][..],
        ),
        (
            "ratio-to-bound.svg",
            &[
                "Suite tiny",
                "gain / upper bound (ratio",
                "scene (index in the suite)",
                "random",
            ][..],
        ),
    ] {
        let text = std::fs::read_to_string(plots.join(file)).unwrap();
        let texts = super::plot::svg_texts(&text);
        for needle in needles {
            assert!(
                texts.iter().any(|t| t.contains(needle)),
                "{file}: no {needle:?} in {texts:?}"
            );
        }
    }
}

#[test]
fn a_bad_manifest_names_the_file_and_field() {
    let dir = temp_dir("bad");
    let manifest = dir.join("suite.json");
    std::fs::write(
        &manifest,
        r#"{"version": 1, "scenes": ["a.json"], "k": 2, "policies": ["best"]}"#,
    )
    .unwrap();
    let (code, _, err) = eval(&[manifest.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(
        err.starts_with(&format!(
            "nbv: error: {}: policies[0]: unknown variant `best`",
            manifest.display()
        )),
        "{err}"
    );
}
