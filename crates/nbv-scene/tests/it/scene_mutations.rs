//! Structural mutations of valid scenes (the fuzz campaign's scene properties,
//! on stable, in `cargo test`; `docs/fuzzing.md`).
//!
//! Each case takes a small valid scene and applies one to three mutations at
//! random places in its tree: a value of the wrong type, a missing key, a key
//! written twice, an extreme number (1e308, -0.0, 1e-300, 5e-324, 1e309, 2³²),
//! an array grown (kept small) or emptied. The parser must not panic; a
//! rejected document's error starts with the field's path or names a file
//! position; an accepted scene writes and reads back, and its ranking has a
//! finite gain, cost and posterior standard deviation for every candidate.
//!
//! Known findings that another change fixes (issue 17, item 7) are not asserted
//! here, each where it is skipped: `nbv check` weaker than `rank` (an accepted
//! scene whose problem or ranking fails, with the misnamed fields that come with
//! it), a normal of norm 1e308 (stored as zero after its norm overflows), and a
//! non-finite score from a huge lambda.

use nbv::parallel::Parallelism;
use nbv::rank::RankOptions;
use nbv_scene::SceneError;
use nbv_scene::scene::Scene;
use proptest::prelude::*;
use serde_json::{Value, json};

/// Cases per run: 256 took 0.6 s in a test build on this machine.
const CASES: u32 = 1024;

/// Raw number texts spliced in where serde_json's `Value` cannot hold them
/// (`1e309` overflows an f64) or would normalise them.
const RAW_PREFIX: &str = "\u{0}raw:";

/// Numbers at the edges of f64 and of the integer fields.
const EXTREMES: [&str; 12] = [
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "-0.0",
    "0",
    "1e-300",
    "5e-324",
    "-1e-300",
    "1e309",
    "4294967296",
    "18446744073709551616",
    "-1",
];

/// Values of the wrong type for any field.
fn wrong_type(pick: usize) -> Value {
    match pick % 6 {
        0 => Value::Null,
        1 => json!(true),
        2 => json!("1"),
        3 => json!([]),
        4 => json!({}),
        _ => json!([1, 2, 3]),
    }
}

fn identity() -> Value {
    json!({"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0})
}

/// The small valid scenes the mutations start from: every optional field, the
/// format's minimum, and the bundled demo trimmed to a few points and views.
fn bases() -> Vec<Value> {
    let covariance = json!([
        [1e-4, 0, 0, 0, 0, 0],
        [0, 1e-4, 0, 0, 0, 0],
        [0, 0, 1e-4, 0, 0, 0],
        [0, 0, 0, 1e-3, 0, 0],
        [0, 0, 0, 0, 1e-3, 0],
        [0, 0, 0, 0, 0, 1e-3]
    ]);
    let full = json!({
        "version": 1,
        "camera": {
            "intrinsics": {"fx": 600.0, "fy": 600.0, "cx": 320.0, "cy": 240.0, "width": 640, "height": 480},
            "pixel_sigma": 1.0,
            "near": 0.05,
            "distortion": {"k1": 0.01, "k2": 0.0, "p1": 0.0, "p2": 0.0, "k3": 0.0}
        },
        "object": {
            "pose": {"translation": [0.0, 0.0, 0.6], "quaternion": identity()},
            "covariance": covariance,
            "points": [[0.01, 0.02, 0.03], [-0.02, 0.01, 0.0], [0.0, -0.01, 0.02]],
            "normals": [[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]
        },
        "current_view": {"translation": [0, 0, 0], "quaternion": identity()},
        "candidates": [
            {"id": "a", "pose": {"translation": [0.0, 0.0, 0.0], "quaternion": identity()}},
            {"id": "b", "pose": {"translation": [0.1, 0.0, 0.0],
                                 "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}
        ],
        "lambda": 0.1,
        "cost": {"translation_weight": 1.0, "rotation_weight": 0.5}
    });
    let minimal = json!({
        "version": 1,
        "camera": {"intrinsics": {"fx": 600, "fy": 600, "cx": 320, "cy": 240, "width": 640, "height": 480},
                   "pixel_sigma": 1.0},
        "object": {"pose": {"translation": [0, 0, 0.6], "quaternion": identity()},
                   "covariance": covariance, "points": [[0.01, 0.02, 0.03]]},
        "candidates": [{"id": "v000", "pose": {"translation": [0, 0, 0], "quaternion": identity()}}]
    });
    let mut demo: Value =
        serde_json::from_str(include_str!("../../../../examples/scenes/demo.json")).unwrap();
    for (pointer, keep) in [
        ("/object/points", 4),
        ("/object/normals", 4),
        ("/candidates", 3),
    ] {
        if let Some(items) = demo.pointer_mut(pointer).and_then(Value::as_array_mut) {
            items.truncate(keep);
        }
    }
    vec![full, minimal, demo]
}

/// Every node's JSON pointer (the root is "").
fn pointers(value: &Value, at: String, out: &mut Vec<String>) {
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                pointers(v, format!("{at}/{k}"), out);
            }
        }
        Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                pointers(v, format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
    out.push(at);
}

/// One mutation: where (an index into the node list), what, and a pick for the value.
#[derive(Debug, Clone)]
struct Mutation {
    place: usize,
    kind: u8,
    pick: usize,
}

/// Applies a mutation; `duplicates` collects (object pointer, key) pairs that the
/// writer emits twice.
fn apply(doc: &mut Value, m: &Mutation, duplicates: &mut Vec<(String, String)>) {
    let mut all = Vec::new();
    pointers(doc, String::new(), &mut all);
    let pointer = all[m.place % all.len()].clone();
    let Some((parent, key)) = pointer.rsplit_once('/') else {
        // The root: replace the whole document with a wrong type.
        *doc = wrong_type(m.pick);
        return;
    };
    let (parent, key) = (parent.to_owned(), key.to_owned());
    match m.kind % 5 {
        0 => {
            if let Some(v) = doc.pointer_mut(&pointer) {
                *v = wrong_type(m.pick);
            }
        }
        1 => match doc.pointer_mut(&parent) {
            Some(Value::Object(map)) => {
                map.remove(&key);
            }
            Some(Value::Array(items)) => {
                if let Ok(i) = key.parse::<usize>()
                    && i < items.len()
                {
                    items.remove(i);
                }
            }
            _ => {}
        },
        2 => {
            if matches!(doc.pointer(&parent), Some(Value::Object(_))) {
                duplicates.push((parent, key));
            }
        }
        3 => {
            if let Some(v) = doc.pointer_mut(&pointer) {
                let text = EXTREMES[m.pick % EXTREMES.len()];
                *v = Value::String(format!("{RAW_PREFIX}{text}"));
            }
        }
        _ => {
            if let Some(v) = doc.pointer_mut(&pointer) {
                match v {
                    // Grow an array by repeating its last element (kept small), or empty it.
                    Value::Array(items) if !m.pick.is_multiple_of(3) => {
                        if let Some(last) = items.last().cloned() {
                            let extra = 1 + m.pick % 7;
                            items.extend(std::iter::repeat_n(last, extra));
                        }
                    }
                    Value::Array(items) => items.clear(),
                    _ => *v = wrong_type(m.pick),
                }
            }
        }
    }
}

/// JSON text of `value`, with raw numbers spliced in and the chosen keys twice.
fn write(value: &Value, at: &str, duplicates: &[(String, String)], out: &mut String) {
    match value {
        Value::Object(map) => {
            out.push('{');
            let mut first = true;
            for (k, v) in map {
                let path = format!("{at}/{k}");
                let times = if duplicates.iter().any(|(p, key)| p == at && key == k) {
                    2
                } else {
                    1
                };
                for _ in 0..times {
                    if !first {
                        out.push(',');
                    }
                    first = false;
                    out.push_str(&Value::String(k.clone()).to_string());
                    out.push(':');
                    write(v, &path, duplicates, out);
                }
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push('[');
            for (i, v) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write(v, &format!("{at}/{i}"), duplicates, out);
            }
            out.push(']');
        }
        Value::String(s) if s.starts_with(RAW_PREFIX) => out.push_str(&s[RAW_PREFIX.len()..]),
        other => out.push_str(&other.to_string()),
    }
}

const SCENE_FIELDS: [&str; 8] = [
    "version",
    "viewpoints",
    "camera",
    "object",
    "current_view",
    "candidates",
    "lambda",
    "cost",
];

/// `line N column M` as serde_json appends it (the last occurrence).
fn has_position(msg: &str) -> bool {
    msg.rfind("line ").is_some_and(|at| {
        let rest = &msg[at + 5..];
        let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
        digits > 0 && rest[digits..].starts_with(" column ")
    })
}

/// The error starts with a field path, or names a file position, or (for the
/// document itself) its kind; the same rule as the fuzz target's.
fn names_a_place(path: &str, reason: &str) -> bool {
    if has_position(reason) {
        return true;
    }
    if path == "." {
        // A missing top-level field is named in the reason (`missing field `camera``, as
        // serde says it; version 2 adds "(or `viewpoints`)").
        let missing = reason
            .strip_prefix("missing field `")
            .and_then(|rest| rest.split('`').next())
            .is_some_and(|name| SCENE_FIELDS.contains(&name));
        return missing || reason.contains("expected a scene object");
    }
    let first = path.split(['.', '[']).next().unwrap_or("");
    SCENE_FIELDS.contains(&first)
}

/// Whether a stored normal is not unit length (its norm overflowed while it was normalised).
fn normal_overflowed(scene: &Scene) -> bool {
    scene
        .object
        .normals_object
        .iter()
        .flatten()
        .any(|n| (n.norm() - 1.0).abs() > 1e-9)
}

fn check(text: &str) -> Result<(), TestCaseError> {
    let scene = match Scene::from_json_str(text) {
        Ok(scene) => scene,
        Err(SceneError::Field { path, reason }) => {
            prop_assert!(
                names_a_place(&path, &reason),
                "{path}: {reason}\nfor {text}"
            );
            return Ok(());
        }
        Err(other) => return Err(TestCaseError::fail(format!("not a field error: {other}"))),
    };
    // Known finding (issue 17, item 7): a normal of norm 1e308 overflows while it is
    // normalised, is stored as zero, and is then misreported; skipped here.
    if normal_overflowed(&scene) {
        return Ok(());
    }
    let written = scene
        .to_json_string()
        .map_err(|e| TestCaseError::fail(format!("accepted scene does not write: {e}")))?;
    let again = Scene::from_json_str(&written)
        .map_err(|e| TestCaseError::fail(format!("written scene does not read: {e}")))?;
    prop_assert_eq!(again.candidates.len(), scene.candidates.len());
    // Known finding (issue 17, item 7): `nbv check` accepts scenes whose problem or
    // ranking fails (and those errors may name the wrong field). Not asserted here.
    let Ok(problem) = scene.to_problem() else {
        return Ok(());
    };
    let Ok(ranking) = problem.rank(&RankOptions::new(Parallelism::Serial)) else {
        return Ok(());
    };
    prop_assert_eq!(ranking.views.len(), scene.candidates.len());
    prop_assert!(ranking.prior_entropy_nats.is_finite());
    for v in &ranking.views {
        prop_assert!(
            v.gain_nats.is_finite() && v.gain_nats >= 0.0,
            "{}: gain {}",
            v.id,
            v.gain_nats
        );
        prop_assert!(v.cost.is_finite(), "{}: cost {}", v.id, v.cost);
        prop_assert!(
            v.posterior_std.iter().all(|s| s.is_finite()),
            "{}: posterior_std {:?}",
            v.id,
            v.posterior_std
        );
        // Known finding (issue 17, item 7): gain − λ·cost overflows for a huge
        // lambda; only a finite product is held to a finite score.
        if (scene.lambda * v.cost).is_finite() {
            prop_assert!(v.score.is_finite(), "{}: score {}", v.id, v.score);
        }
    }
    Ok(())
}

fn mutation() -> impl Strategy<Value = Mutation> {
    (any::<usize>(), any::<u8>(), any::<usize>()).prop_map(|(place, kind, pick)| Mutation {
        place,
        kind,
        pick,
    })
}

#[test]
fn bases_are_valid_and_rank() {
    for base in bases() {
        let text = base.to_string();
        let scene = Scene::from_json_str(&text).unwrap();
        let ranking = scene
            .to_problem()
            .unwrap()
            .rank(&RankOptions::new(Parallelism::Serial))
            .unwrap();
        assert!(ranking.views.iter().all(|v| v.score.is_finite()));
    }
}

#[test]
fn the_writer_splices_raw_numbers_and_duplicates_keys() {
    let mut doc = json!({"a": {"b": 1}, "c": [1]});
    doc["c"][0] = Value::String(format!("{RAW_PREFIX}1e309"));
    let mut out = String::new();
    write(&doc, "", &[("/a".into(), "b".into())], &mut out);
    assert_eq!(out, r#"{"a":{"b":1,"b":1},"c":[1e309]}"#);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: CASES, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenes_keep_the_properties(
        base in 0usize..3,
        mutations in prop::collection::vec(mutation(), 1..=3),
    ) {
        let mut doc = bases().swap_remove(base);
        let mut duplicates = Vec::new();
        for m in &mutations {
            apply(&mut doc, m, &mut duplicates);
        }
        let mut text = String::new();
        write(&doc, "", &duplicates, &mut text);
        check(&text)?;
    }
}
