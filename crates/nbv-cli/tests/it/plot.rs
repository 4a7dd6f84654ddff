//! `nbv plot gain-map` and `nbv plot loop`: the SVGs parse as XML and hold the expected
//! series, labels and hand-checked values.

use std::path::PathBuf;
use std::process::Command;

use super::common::{NBV, fresh_dir, repo_root, run};

fn temp_dir(tag: &str) -> PathBuf {
    fresh_dir(&format!("cli_plot_{tag}"))
}

/// Parses `svg` as XML (panicking when it is not) and returns every `<text>` element's text,
/// trimmed.
pub(super) fn svg_texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("not XML: {e}"));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            let text: String = n
                .descendants()
                .filter(|t| t.is_text())
                .filter_map(|t| t.text())
                .collect();
            text.trim().to_owned()
        })
        .collect()
}

/// The number of `<circle>` elements (plotters' markers).
fn circles(svg: &str) -> usize {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("circle"))
        .count()
}

fn nbv(args: &[&str]) -> (i32, String) {
    let out = run(args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn gain_map_of_the_demo_scene() {
    let dir = temp_dir("map");
    let svg = dir.join("map.svg");
    let demo = repo_root().join("examples/scenes/demo.json");
    let (code, err) = nbv(&[
        "plot",
        "gain-map",
        demo.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    let texts = svg_texts(&text);
    for needle in [
        "demo: gain of each candidate view by viewing direction (32 views)",
        "azimuth of the camera about the object (deg)",
        "elevation (deg)",
        "gain (nats)",
        "candidate view (colour: gain)",
        "current view",
    ] {
        assert!(
            texts.iter().any(|t| t == needle),
            "no {needle:?} in {texts:?}"
        );
    }
    // 32 candidates and the legend's marker.
    assert_eq!(circles(&text), 33);
    // The colour map's ends: viridis's first and last stops fill the colour bar's bands.
    assert!(
        text.contains("#440154") || text.contains("rgb(68,1,84)") || text.contains("#440155"),
        "no dark end"
    );
    assert!(
        text.contains("#FDE725") || text.contains("rgb(253,231,37)") || text.contains("#FCE625"),
        "no bright end"
    );
}

#[test]
fn loop_plot_of_a_hand_written_log() {
    let dir = temp_dir("loop");
    // Two steps; the last step's largest σ is 3 mm (ρ_y) and 20 mrad (φ_y): checked by hand.
    let log = r#"{"version": 1, "trials": [{"policy": "hand", "prior_entropy": -10.0, "steps": [
        {"step": 1, "entropy_after": -14.5, "posterior_std": [0.004, 0.005, 0.002, 0.03, 0.04, 0.01]},
        {"step": 2, "entropy_after": -18.0, "posterior_std": [0.001, 0.003, 0.002, 0.01, 0.02, 0.005]}
    ]}]}"#;
    let path = dir.join("hand.json");
    std::fs::write(&path, log).unwrap();
    let svg = dir.join("loop.svg");
    let (code, err) = nbv(&[
        "plot",
        "loop",
        path.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    let texts = svg_texts(&text);
    for needle in [
        "hand: trial 1 (hand), entropy and largest σ per step",
        "entropy (nats)",
        "step (views taken)",
        "largest σ, translation (mm)",
        "largest σ, rotation (mrad)",
        "entropy of the belief (step 0: the prior)",
        "translation, left axis (final 3.000 mm)",
        "rotation, right axis (final 20.000 mrad)",
    ] {
        assert!(
            texts.iter().any(|t| t == needle),
            "no {needle:?} in {texts:?}"
        );
    }
    // 3 entropy points, 2 + 2 σ points, 0 legend circles.
    assert_eq!(circles(&text), 7);
}

#[test]
fn loop_plot_of_nbv_simulate_output_and_its_errors() {
    let dir = temp_dir("sim");
    let demo = repo_root().join("examples/scenes/demo.json");
    let out = Command::new(NBV)
        .args([
            "simulate",
            demo.to_str().unwrap(),
            "--stop",
            "views:3",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let log = dir.join("log.json");
    std::fs::write(&log, &out.stdout).unwrap();
    let svg = dir.join("loop.svg");
    let (code, err) = nbv(&[
        "plot",
        "loop",
        log.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(circles(&std::fs::read_to_string(&svg).unwrap()), 4 + 3 + 3);

    let (code, err) = nbv(&[
        "plot",
        "loop",
        log.to_str().unwrap(),
        "--trial",
        "2",
        "-o",
        "x.svg",
    ]);
    assert_eq!(code, 1);
    assert!(err.starts_with("nbv: error: --trial: "), "{err}");
    let bad = dir.join("bad.json");
    std::fs::write(
        &bad,
        r#"{"trials": [{"policy": "p", "prior_entropy": 1.0, "steps": [{"step": 1}]}]}"#,
    )
    .unwrap();
    let (code, err) = nbv(&["plot", "loop", bad.to_str().unwrap(), "-o", "x.svg"]);
    assert_eq!(code, 1);
    assert!(
        err.starts_with(&format!(
            "nbv: error: {}: trials[0].steps[0]: missing field",
            bad.display()
        )),
        "{err}"
    );
}
