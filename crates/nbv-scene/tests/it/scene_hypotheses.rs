//! `object.hypotheses` (scene format version 2, issue #13 item 4): read with paths in
//! errors, normalised, rejected in version 1 and together with `pose`/`covariance`,
//! written back exactly, and ranked by the hypothesis-aware gain.

use nbv::rank::RankOptions;
use nbv_scene::scene::Scene;
use serde_json::{Value, json};

use crate::common::scene_error;

/// The bundled two-hypothesis scene (`scripts/make-hypotheses-example.py`).
fn example() -> Value {
    serde_json::from_str(include_str!(
        "../../../../examples/scenes/hypotheses/box-two-poses.json"
    ))
    .unwrap()
}

#[test]
fn the_example_reads_with_normalised_weights_and_the_heaviest_as_belief() {
    let mut doc = example();
    // Weights 7 and 3 read as 0.7 and 0.3.
    doc["object"]["hypotheses"][0]["weight"] = json!(7.0);
    doc["object"]["hypotheses"][1]["weight"] = json!(3.0);
    let scene = Scene::from_json_str(&doc.to_string()).unwrap();
    let set = scene.object.hypotheses.as_ref().unwrap();
    let weights: Vec<f64> = set.hypotheses().iter().map(|h| h.weight).collect();
    assert_eq!(weights, [0.7, 0.3]);
    assert_eq!(scene.object.belief, set.hypotheses()[0].belief);
    // `nbv check` passes; the loop scene carries the hypotheses, the heaviest as prior.
    scene.check_commands().unwrap();
    let loop_scene = scene.to_loop_scene().unwrap();
    assert_eq!(loop_scene.hypotheses.as_ref(), Some(set));
    assert_eq!(loop_scene.prior, set.hypotheses()[0].belief);
}

#[test]
fn the_ranking_adds_the_hypothesis_information_to_the_weighted_gains() {
    let scene = Scene::from_json_str(&example().to_string()).unwrap();
    let ranking = scene
        .to_problem()
        .unwrap()
        .rank(&RankOptions::default())
        .unwrap();
    // The same scene with each hypothesis alone, as a version 1 file.
    let alone = |i: usize| {
        let mut doc = example();
        let h = doc["object"]["hypotheses"][i].clone();
        doc["object"] = json!({
            "pose": h["pose"], "covariance": h["covariance"],
            "points": doc["object"]["points"], "normals": doc["object"]["normals"],
        });
        doc["version"] = json!(1);
        let s = Scene::from_json_str(&doc.to_string()).unwrap();
        s.to_problem()
            .unwrap()
            .rank(&RankOptions::default())
            .unwrap()
    };
    let (a, b) = (alone(0), alone(1));
    for view in &ranking.views {
        let mi = view.hypothesis_mi.unwrap();
        let g =
            |r: &nbv::rank::Ranking| r.views.iter().find(|v| v.id == view.id).unwrap().gain_nats;
        approx::assert_relative_eq!(
            view.gain_nats,
            mi.lower + 0.7 * g(&a) + 0.3 * g(&b),
            max_relative = 1e-12
        );
        assert!(
            0.0 <= mi.lower && mi.lower <= mi.upper,
            "{}: {mi:?}",
            view.id
        );
        assert!(mi.upper <= -(0.7f64 * 0.7f64.ln() + 0.3 * 0.3f64.ln()) + 1e-12);
    }
    // A view that sees the box tells the quarter turn apart.
    let best = &ranking.views[0];
    assert!(best.hypothesis_mi.unwrap().lower > 0.6, "{best:?}");
}

#[test]
fn hypotheses_round_trip() {
    let scene = Scene::from_json_str(&example().to_string()).unwrap();
    let text = scene.to_json_string().unwrap();
    let again = Scene::from_json_str(&text).unwrap();
    // Weights and covariances exactly; quaternions are renormalised on reading, which
    // can move their last bit (as in scene_roundtrip.rs), so poses to 1e-15.
    let (a, b) = (
        scene.object.hypotheses.as_ref().unwrap().hypotheses(),
        again.object.hypotheses.as_ref().unwrap().hypotheses(),
    );
    assert_eq!(a.len(), 2);
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.weight, y.weight);
        assert_eq!(x.belief.covariance(), y.belief.covariance());
        approx::assert_relative_eq!(
            x.belief.mean().rotation_matrix().as_slice(),
            y.belief.mean().rotation_matrix().as_slice(),
            epsilon = 1e-15
        );
    }
    let plain = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| !l.contains("quaternion"))
            .map(str::to_owned)
            .collect()
    };
    assert_eq!(plain(&again.to_json_string().unwrap()), plain(&text));
    let doc: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(doc["version"], 2);
    assert!(doc["object"].get("pose").is_none());
    assert_eq!(doc["object"]["hypotheses"][1]["weight"], 0.3);
}

/// An edit of the example document.
type Edit = Box<dyn Fn(&mut Value)>;

#[test]
fn bad_hypotheses_name_the_field() {
    let cases: Vec<(Edit, &str)> = vec![
        (
            Box::new(|d| d["version"] = json!(1)),
            "object.hypotheses: needs scene format version 2",
        ),
        (
            Box::new(|d| d["object"]["pose"] = d["object"]["hypotheses"][0]["pose"].clone()),
            "object.hypotheses: give either `pose` and `covariance` or `hypotheses`, not both",
        ),
        (
            Box::new(|d| d["object"]["hypotheses"] = json!([])),
            "object.hypotheses: is empty",
        ),
        (
            Box::new(|d| d["object"]["hypotheses"][1]["weight"] = json!(-0.5)),
            "object.hypotheses[1].weight: must be finite and non-negative, got -0.5",
        ),
        (
            Box::new(|d| {
                d["object"]["hypotheses"][0]["weight"] = json!(0.0);
                d["object"]["hypotheses"][1]["weight"] = json!(0.0);
            }),
            "object.hypotheses: invalid hypotheses: the weights must sum to a positive finite number, got 0",
        ),
        (
            Box::new(|d| d["object"]["hypotheses"][1]["covariance"][2][2] = json!(-1.0)),
            "object.hypotheses[1].covariance",
        ),
        (
            Box::new(|d| d["object"]["hypotheses"][0]["pose"]["quaternion"]["w"] = json!(2.0)),
            "object.hypotheses[0].pose",
        ),
        (
            Box::new(|d| d["object"]["hypotheses"][0]["score"] = json!(1.0)),
            "object.hypotheses[0].score: unknown field `score`",
        ),
        (
            Box::new(|d| d["object"]["hypotheses"][1] = json!([1.0])),
            "object.hypotheses[1]",
        ),
    ];
    for (edit, expected) in cases {
        let mut doc = example();
        edit(&mut doc);
        let err = scene_error(&doc);
        assert!(
            err.starts_with(expected),
            "{err:?} does not start with {expected:?}"
        );
    }
    // Neither form: the version 1 message, unchanged.
    let mut doc = example();
    doc["object"].as_object_mut().unwrap().remove("hypotheses");
    assert_eq!(scene_error(&doc), "object: missing field `pose`");
}
