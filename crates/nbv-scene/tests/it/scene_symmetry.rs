//! `object.symmetries` (scene format version 2, issue #13 item 1): read, checked with paths,
//! rejected in version 1, written only as version 2, and used by the scorer.

use nbv::rank::RankOptions;
use nbv_scene::scene::Scene;
use serde_json::{Value, json};

fn demo() -> Value {
    serde_json::from_str(include_str!("../../../../examples/scenes/demo.json")).unwrap()
}

fn with_symmetries(version: u64, symmetries: Value) -> Value {
    let mut doc = demo();
    doc["version"] = version.into();
    doc["object"]["symmetries"] = symmetries;
    doc
}

fn err(doc: &Value) -> String {
    Scene::from_json_str(&doc.to_string())
        .unwrap_err()
        .to_string()
}

#[test]
fn version_2_reads_symmetries_and_version_1_refuses_them() {
    let sym = json!({"continuous": [{"axis": [0, 0, 2], "offset": [0.01, 0, 0]}],
                     "discrete": [[[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 0.02], [0, 0, 0, 1]]]});
    let scene = Scene::from_json_str(&with_symmetries(2, sym.clone()).to_string()).unwrap();
    let s = &scene.object.symmetries;
    assert_eq!(s.continuous()[0].axis_object().z, 1.0);
    assert_eq!(s.continuous()[0].offset_object().x, 0.01);
    assert_eq!(s.discrete()[0].translation().z, 0.02);
    assert_eq!(
        err(&with_symmetries(1, sym)),
        "object.symmetries: needs scene format version 2 (this file says version 1)"
    );
    // An absent offset is the object origin.
    let scene = Scene::from_json_str(
        &with_symmetries(2, json!({"continuous": [{"axis": [1, 0, 0]}]})).to_string(),
    )
    .unwrap();
    assert_eq!(
        scene.object.symmetries.continuous()[0]
            .offset_object()
            .norm(),
        0.0
    );
}

#[test]
fn bad_symmetries_name_the_field() {
    let cases = [
        (
            json!({"continuous": [{"axis": [0, 0, 0]}]}),
            "object.symmetries.continuous[0].axis: is zero (a rotation axis needs a direction)",
        ),
        (
            json!({"continuous": [{"axis": [0, 0, 1]}, {"axis": [0, 0, 1], "offset": [0.1, 0, 0]}]}),
            "object.symmetries.continuous[1]: its axis neither coincides with axis 0",
        ),
        (
            json!({"discrete": [[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1e-3, 1]]]}),
            "object.symmetries.discrete[0][3][2]: not a rigid transform",
        ),
        (
            json!({"discrete": [[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1.00001, 0], [0, 0, 0, 1]]]}),
            "object.symmetries.discrete[0]: not a rigid transform: ",
        ),
        (
            json!({"discrete": [[[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]]}),
            "object.symmetries.discrete[0]: not a rigid transform: ",
        ),
        (
            json!({"continuous": [{"axis": [0, 0, 1], "spin": 1}]}),
            "object.symmetries.continuous[0].spin: unknown field `spin`",
        ),
        (
            json!({"continuous": [[0, 0, 1]]}),
            "object.symmetries.continuous[0]: invalid type: sequence, expected an object with named fields",
        ),
    ];
    for (sym, want) in cases {
        let got = err(&with_symmetries(2, sym));
        assert!(got.starts_with(want), "{got}\nwanted {want}");
    }
}

#[test]
fn the_writer_emits_version_2_only_with_symmetries() {
    let plain = Scene::from_json_str(&demo().to_string()).unwrap();
    assert!(
        plain
            .to_json_string()
            .unwrap()
            .starts_with("{\n  \"version\": 1,\n")
    );
    let sym = json!({"continuous": [{"axis": [0, 0, 1], "offset": [0, 0, 0.01]}],
                     "discrete": [[[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 0.02], [0, 0, 0, 1]]]});
    let scene = Scene::from_json_str(&with_symmetries(2, sym).to_string()).unwrap();
    let text = scene.to_json_string().unwrap();
    assert!(text.starts_with("{\n  \"version\": 2,\n"), "{text}");
    let again = Scene::from_json_str(&text).unwrap();
    assert_eq!(again.object.symmetries, scene.object.symmetries);
    assert_eq!(again.candidates, scene.candidates);
}

#[test]
fn a_continuous_symmetry_changes_the_ranking_gains_and_only_then() {
    let plain = Scene::from_json_str(&demo().to_string()).unwrap();
    let flip_only = Scene::from_json_str(
        &with_symmetries(
            2,
            json!({"discrete": [[[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 0], [0, 0, 0, 1]]]}),
        )
        .to_string(),
    )
    .unwrap();
    let can = Scene::from_json_str(
        &with_symmetries(2, json!({"continuous": [{"axis": [0, 0, 1]}]})).to_string(),
    )
    .unwrap();
    let rank = |s: &Scene| {
        s.to_problem()
            .unwrap()
            .rank(&RankOptions::default())
            .unwrap()
    };
    let (a, b, c) = (rank(&plain), rank(&flip_only), rank(&can));
    for (x, y) in a.views.iter().zip(&b.views) {
        assert_eq!(x.gain_nats.to_bits(), y.gain_nats.to_bits());
    }
    // The quotient forgets one direction: every view is worth less.
    for x in &a.views {
        let z = c.views.iter().find(|v| v.id == x.id).unwrap();
        assert!(z.gain_nats < x.gain_nats, "{}", x.id);
        assert_eq!(z.posterior_std[5], 0.0);
    }
    // The loop scene carries them too.
    assert_eq!(
        can.to_loop_scene().unwrap().symmetries,
        can.object.symmetries
    );
}
