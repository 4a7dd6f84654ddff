//! `docs/scene.schema.json` agrees with the Rust parser: every bundled scene
//! and every generated scene is valid against the schema, and malformed
//! scenes that the parser rejects (unknown field, missing required field,
//! wrong type) are rejected by the schema too.
//!
//! The validator is a small one written here for exactly the JSON Schema
//! keywords the file uses (draft 2020-12 semantics); it panics on any other
//! keyword, so a schema edit that needs more cannot be silently ignored. The
//! `jsonschema` crate was considered: with default features off it still
//! pulls 53 crates the workspace does not have (the ICU/IDNA stack with three
//! derive macros, fancy-regex, uuid-simd, ahash, parking_lot), far more
//! compile time than this check deserves.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // Tests: a failure should abort.

use std::path::{Path, PathBuf};

use nbv::viewpoints::Coverage;
use nbv_scene::generate::{GenerateOptions, Shape, generate_scene};
use nbv_scene::scene::Scene;
use serde_json::{Value, json};

/// Keywords that only annotate (no effect on validity).
const ANNOTATIONS: &[&str] = &["$schema", "$id", "$defs", "title", "description", "default"];

/// A validator for one schema document (local `$ref`s resolve inside it).
struct Validator<'s> {
    root: &'s Value,
}

impl<'s> Validator<'s> {
    fn new(root: &'s Value) -> Self {
        Self { root }
    }

    /// Every violation, as `instance path: reason`; empty when valid.
    fn errors(&self, instance: &Value) -> Vec<String> {
        let mut out = Vec::new();
        self.check(self.root, instance, "", &mut out);
        out
    }

    fn is_valid(&self, schema: &Value, instance: &Value) -> bool {
        let mut out = Vec::new();
        self.check(schema, instance, "", &mut out);
        out.is_empty()
    }

    fn resolve(&self, reference: &str) -> &'s Value {
        let pointer = reference
            .strip_prefix('#')
            .unwrap_or_else(|| panic!("only local $ref is supported, got {reference:?}"));
        self.root
            .pointer(pointer)
            .unwrap_or_else(|| panic!("$ref {reference:?} does not resolve"))
    }

    fn check(&self, schema: &Value, instance: &Value, path: &str, out: &mut Vec<String>) {
        let schema = match schema {
            Value::Bool(true) => return,
            Value::Bool(false) => {
                out.push(format!("{path}: no value is allowed here"));
                return;
            }
            Value::Object(map) => map,
            other => panic!("a schema must be an object or a boolean, got {other}"),
        };
        let mut fail = |reason: String| out.push(format!("{path}: {reason}"));
        let mut nested = Vec::new();
        for (keyword, value) in schema {
            match keyword.as_str() {
                k if ANNOTATIONS.contains(&k) => {}
                "$ref" => {
                    let target = self.resolve(value.as_str().expect("$ref is a string"));
                    self.check(target, instance, path, &mut nested);
                }
                "type" => {
                    let allowed: Vec<&str> = match value {
                        Value::String(t) => vec![t.as_str()],
                        Value::Array(ts) => ts.iter().map(|t| t.as_str().unwrap()).collect(),
                        other => panic!("bad type keyword {other}"),
                    };
                    if !allowed.iter().any(|t| has_type(instance, t)) {
                        fail(format!("expected type {allowed:?}, got {instance}"));
                    }
                }
                "const" => {
                    if !json_equal(value, instance) {
                        fail(format!("expected the constant {value}, got {instance}"));
                    }
                }
                "enum" => {
                    let options = value.as_array().expect("enum is an array");
                    if !options.iter().any(|o| json_equal(o, instance)) {
                        fail(format!("{instance} is not one of {value}"));
                    }
                }
                "minimum" | "maximum" | "exclusiveMinimum" | "exclusiveMaximum" => {
                    let bound = value.as_f64().expect("a numeric bound");
                    if let Some(x) = instance.as_f64() {
                        let ok = match keyword.as_str() {
                            "minimum" => x >= bound,
                            "maximum" => x <= bound,
                            "exclusiveMinimum" => x > bound,
                            _ => x < bound,
                        };
                        if !ok {
                            fail(format!("{x} violates {keyword} {bound}"));
                        }
                    }
                }
                "minLength" | "maxLength" => {
                    let bound = value.as_u64().expect("a length") as usize;
                    if let Some(s) = instance.as_str() {
                        let n = s.chars().count();
                        if (keyword == "minLength" && n < bound)
                            || (keyword == "maxLength" && n > bound)
                        {
                            fail(format!("length {n} violates {keyword} {bound}"));
                        }
                    }
                }
                "minItems" | "maxItems" => {
                    let bound = value.as_u64().expect("a count") as usize;
                    if let Some(items) = instance.as_array() {
                        let n = items.len();
                        if (keyword == "minItems" && n < bound)
                            || (keyword == "maxItems" && n > bound)
                        {
                            fail(format!("{n} items violate {keyword} {bound}"));
                        }
                    }
                }
                "items" => {
                    if let Some(items) = instance.as_array() {
                        for (i, item) in items.iter().enumerate() {
                            self.check(value, item, &format!("{path}/{i}"), &mut nested);
                        }
                    }
                }
                "required" => {
                    if let Some(object) = instance.as_object() {
                        for name in value.as_array().expect("required is an array") {
                            let name = name.as_str().expect("required names are strings");
                            if !object.contains_key(name) {
                                fail(format!("missing required property {name:?}"));
                            }
                        }
                    }
                }
                "properties" => {
                    if let Some(object) = instance.as_object() {
                        let properties = value.as_object().expect("properties is an object");
                        for (name, sub) in properties {
                            if let Some(v) = object.get(name) {
                                self.check(sub, v, &format!("{path}/{name}"), &mut nested);
                            }
                        }
                    }
                }
                "additionalProperties" => {
                    if let Some(object) = instance.as_object() {
                        let known = schema.get("properties").and_then(Value::as_object);
                        for (name, v) in object {
                            if known.is_some_and(|k| k.contains_key(name)) {
                                continue;
                            }
                            let sub_path = format!("{path}/{name}");
                            if value == &Value::Bool(false) {
                                nested.push(format!("{sub_path}: unknown property"));
                            } else {
                                self.check(value, v, &sub_path, &mut nested);
                            }
                        }
                    }
                }
                "allOf" | "anyOf" | "oneOf" => {
                    let branches = value.as_array().expect("a list of schemas");
                    let passing = branches
                        .iter()
                        .filter(|b| self.is_valid(b, instance))
                        .count();
                    let ok = match keyword.as_str() {
                        "allOf" => passing == branches.len(),
                        "anyOf" => passing >= 1,
                        _ => passing == 1,
                    };
                    if !ok {
                        fail(format!(
                            "{keyword}: {passing} of {} branches match",
                            branches.len()
                        ));
                    }
                }
                "not" => {
                    if self.is_valid(value, instance) {
                        fail(format!("matches the schema under \"not\": {value}"));
                    }
                }
                other => panic!("keyword {other:?} is not implemented by this test's validator"),
            }
        }
        out.append(&mut nested);
    }
}

/// JSON Schema's type test (an integer is any number with no fractional part).
fn has_type(instance: &Value, type_name: &str) -> bool {
    match type_name {
        "null" => instance.is_null(),
        "boolean" => instance.is_boolean(),
        "string" => instance.is_string(),
        "array" => instance.is_array(),
        "object" => instance.is_object(),
        "number" => instance.is_number(),
        "integer" => {
            instance.is_i64()
                || instance.is_u64()
                || instance
                    .as_f64()
                    .is_some_and(|x| x.is_finite() && x.fract() == 0.0)
        }
        other => panic!("unknown type {other:?}"),
    }
}

/// Equality as JSON Schema defines it: numbers by value (1 == 1.0).
fn json_equal(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => x.as_f64() == y.as_f64(),
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| json_equal(p, q))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| json_equal(v, w)))
        }
        _ => a == b,
    }
}

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn schema() -> Value {
    let path = repo_root().join("docs/scene.schema.json");
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn bundled_scenes() -> Vec<(PathBuf, String)> {
    let dir = repo_root().join("examples/scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .collect()
}

// ---- the validator itself, on tiny cases ----

#[test]
fn validator_types_and_integers() {
    let s = json!({"type": ["integer", "null"]});
    let v = Validator::new(&s);
    assert!(v.errors(&json!(3)).is_empty());
    assert!(v.errors(&json!(3.0)).is_empty(), "3.0 is an integer");
    assert!(v.errors(&Value::Null).is_empty());
    assert_eq!(v.errors(&json!(3.5)).len(), 1);
    assert_eq!(v.errors(&json!("3")).len(), 1);
    let s = json!({"type": "number", "exclusiveMinimum": 0, "maximum": 2});
    let v = Validator::new(&s);
    assert!(v.errors(&json!(2)).is_empty());
    assert_eq!(v.errors(&json!(0)).len(), 1);
    assert_eq!(v.errors(&json!(2.5)).len(), 1);
    // Bounds do not apply to other types; "type" catches those.
    assert_eq!(v.errors(&json!("x")).len(), 1);
}

#[test]
fn validator_objects_arrays_and_refs() {
    let s = json!({
        "type": "object",
        "additionalProperties": false,
        "required": ["p"],
        "properties": {"p": {"$ref": "#/$defs/pair"}, "id": {"type": "string", "minLength": 1}},
        "$defs": {"pair": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}}
    });
    let v = Validator::new(&s);
    assert!(v.errors(&json!({"p": [1, 2]})).is_empty());
    assert!(v.errors(&json!({"p": [1, 2], "id": "a"})).is_empty());
    assert_eq!(
        v.errors(&json!({"p": [1, 2], "id": ""})),
        ["/id: length 0 violates minLength 1"]
    );
    assert_eq!(v.errors(&json!({})), [": missing required property \"p\""]);
    assert_eq!(
        v.errors(&json!({"p": [1, 2], "q": 0})),
        ["/q: unknown property"]
    );
    assert_eq!(
        v.errors(&json!({"p": [1]})),
        ["/p: 1 items violate minItems 2"]
    );
    assert_eq!(
        v.errors(&json!({"p": [1, "2"]})),
        ["/p/1: expected type [\"number\"], got \"2\""]
    );
}

#[test]
fn validator_combinators_and_const() {
    // Exactly one of a and b.
    let s = json!({"oneOf": [
        {"required": ["a"], "not": {"required": ["b"]}},
        {"required": ["b"], "not": {"required": ["a"]}}
    ]});
    let v = Validator::new(&s);
    assert!(v.errors(&json!({"a": 1})).is_empty());
    assert!(v.errors(&json!({"b": 1})).is_empty());
    assert_eq!(v.errors(&json!({"a": 1, "b": 1})).len(), 1);
    assert_eq!(v.errors(&json!({})).len(), 1);
    let s = json!({"const": 1});
    let v = Validator::new(&s);
    assert!(v.errors(&json!(1.0)).is_empty(), "1.0 == 1 in JSON Schema");
    assert_eq!(v.errors(&json!(2)).len(), 1);
    assert_eq!(v.errors(&json!("1")).len(), 1);
    let s = json!({"anyOf": [{"type": "null"}, {"minimum": 5}], "enum": [null, 5, 6]});
    let v = Validator::new(&s);
    assert!(v.errors(&json!(6)).is_empty());
    assert_eq!(v.errors(&json!(4)).len(), 2);
}

#[test]
#[should_panic(expected = "not implemented")]
fn validator_refuses_keywords_it_does_not_know() {
    let s = json!({"pattern": "^v"});
    Validator::new(&s).errors(&json!("v1"));
}

// ---- the scene schema against the Rust parser ----

#[test]
fn every_bundled_scene_is_valid_against_the_schema() {
    let schema = schema();
    let validator = Validator::new(&schema);
    let scenes = bundled_scenes();
    assert!(
        scenes.len() >= 3,
        "examples/scenes has {} scenes",
        scenes.len()
    );
    for (path, text) in scenes {
        Scene::from_json_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let doc: Value = serde_json::from_str(&text).unwrap();
        let errors = validator.errors(&doc);
        assert!(errors.is_empty(), "{}: {errors:#?}", path.display());
    }
}

#[test]
fn generated_scenes_are_valid_against_the_schema() {
    let schema = schema();
    let validator = Validator::new(&schema);
    let mut checked = 0;
    for shape in [Shape::Box, Shape::Cylinder, Shape::Sphere] {
        for (coverage, radii_m) in [
            (Coverage::Sphere, vec![0.5]),
            (Coverage::Hemisphere, vec![0.4, 0.7]),
        ] {
            let options = GenerateOptions {
                shape,
                points: 25,
                views: 12,
                seed: 4,
                radii_m,
                coverage,
                lambda: 0.5,
                ..GenerateOptions::default()
            };
            let text = generate_scene(&options).unwrap().to_json_string().unwrap();
            let doc: Value = serde_json::from_str(&text).unwrap();
            let errors = validator.errors(&doc);
            assert!(errors.is_empty(), "{options:?}: {errors:#?}");
            checked += 1;
        }
    }
    assert_eq!(checked, 6);
}

fn demo() -> Value {
    let text = std::fs::read_to_string(repo_root().join("examples/scenes/demo.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The demo scene with one change at a JSON pointer (`None` removes it).
fn demo_with(pointer: &str, value: Option<Value>) -> Value {
    let mut doc = demo();
    let (parent, key) = pointer.rsplit_once('/').unwrap();
    let parent = doc
        .pointer_mut(parent)
        .unwrap_or_else(|| panic!("no {parent}"));
    match (parent, value) {
        (Value::Object(map), Some(v)) => {
            map.insert(key.to_owned(), v);
        }
        (Value::Object(map), None) => {
            assert!(map.remove(key).is_some(), "{pointer} is not there");
        }
        (Value::Array(items), Some(v)) => items[key.parse::<usize>().unwrap()] = v,
        (other, _) => panic!("cannot edit {pointer} in {other}"),
    }
    doc
}

#[test]
fn malformed_scenes_are_rejected_by_the_parser_and_by_the_schema() {
    let schema = schema();
    let validator = Validator::new(&schema);
    let identity = json!([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    let cases: Vec<(&str, Value)> = vec![
        // Unknown fields, at several depths.
        (
            "unknown top-level field",
            demo_with("/colour", Some(json!("red"))),
        ),
        (
            "unknown intrinsics field",
            demo_with("/camera/intrinsics/skew", Some(json!(0.0))),
        ),
        (
            "unknown pose field",
            demo_with("/object/pose/scale", Some(json!(1.0))),
        ),
        (
            "unknown candidate field",
            demo_with("/candidates/0/weight", Some(json!(1.0))),
        ),
        (
            "unknown quaternion field",
            demo_with("/current_view/quaternion/v", Some(json!(0.0))),
        ),
        // Missing required fields.
        ("missing version", demo_with("/version", None)),
        ("missing camera", demo_with("/camera", None)),
        ("missing fx", demo_with("/camera/intrinsics/fx", None)),
        (
            "missing pixel_sigma",
            demo_with("/camera/pixel_sigma", None),
        ),
        ("missing covariance", demo_with("/object/covariance", None)),
        ("missing candidate id", demo_with("/candidates/3/id", None)),
        (
            "missing translation",
            demo_with("/candidates/0/pose/translation", None),
        ),
        (
            "missing quaternion w",
            demo_with("/object/pose/quaternion/w", None),
        ),
        // Wrong types.
        (
            "fx is a string",
            demo_with("/camera/intrinsics/fx", Some(json!("600"))),
        ),
        (
            "width is fractional",
            demo_with("/camera/intrinsics/width", Some(json!(640.5))),
        ),
        (
            "candidates is an object",
            demo_with("/candidates", Some(json!({"id": "v"}))),
        ),
        (
            "point has two coordinates",
            demo_with("/object/points/0", Some(json!([0.0, 0.1]))),
        ),
        (
            "quaternion w is a string",
            demo_with("/object/pose/quaternion/w", Some(json!("1"))),
        ),
        (
            "id is a number",
            demo_with("/candidates/1/id", Some(json!(7))),
        ),
        (
            "lambda is a string",
            demo_with("/lambda", Some(json!("0.5"))),
        ),
        // Other shape rules both enforce.
        ("version 3", demo_with("/version", Some(json!(3)))),
        ("no candidates", demo_with("/candidates", Some(json!([])))),
        (
            "quaternion and rotation both given",
            demo_with("/object/pose/rotation", Some(identity)),
        ),
        (
            "neither quaternion nor rotation",
            demo_with(
                "/candidates/0/pose",
                Some(json!({"translation": [0.0, 0.0, 1.0]})),
            ),
        ),
        ("negative lambda", demo_with("/lambda", Some(json!(-1.0)))),
        (
            "zero pixel sigma",
            demo_with("/camera/pixel_sigma", Some(json!(0.0))),
        ),
    ];
    // The base document itself is valid in both.
    let base = demo();
    assert!(Scene::from_json_str(&base.to_string()).is_ok());
    assert!(validator.errors(&base).is_empty());
    for (what, doc) in &cases {
        let parsed = Scene::from_json_str(&doc.to_string());
        assert!(parsed.is_err(), "{what}: the Rust parser accepted it");
        assert!(
            !validator.errors(doc).is_empty(),
            "{what}: the schema accepted it (parser said: {})",
            parsed.unwrap_err()
        );
    }
}

#[test]
fn semantic_rules_are_left_to_the_parser() {
    // The schema documents that it checks shape only: a non-unit quaternion,
    // an asymmetric covariance and duplicate ids pass the schema and are
    // rejected by nbv.
    let schema = schema();
    let validator = Validator::new(&schema);
    let first_id = demo()["candidates"][1]["id"].clone();
    let mut asymmetric = demo();
    let c01 = asymmetric["object"]["covariance"][0][1].as_f64().unwrap();
    asymmetric["object"]["covariance"][0][1] = json!(c01 + 1e-3);
    let cases = [
        (
            "non-unit quaternion",
            demo_with(
                "/object/pose/quaternion",
                Some(json!({"w": 2.0, "x": 0.0, "y": 0.0, "z": 0.0})),
            ),
        ),
        ("asymmetric covariance", asymmetric),
        (
            "duplicate id",
            demo_with("/candidates/0/id", Some(first_id)),
        ),
    ];
    for (what, doc) in &cases {
        assert!(
            validator.errors(doc).is_empty(),
            "{what}: {:?}",
            validator.errors(doc)
        );
        assert!(Scene::from_json_str(&doc.to_string()).is_err(), "{what}");
    }
}

#[test]
fn null_means_absent_in_the_doc_the_schema_and_the_parser() {
    // docs/scene-format.md: "Optional fields may be absent or `null`".
    let schema = schema();
    let validator = Validator::new(&schema);
    let identity = json!([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    let with_rotation = |path: &str| {
        let mut doc = demo_with(&format!("{path}/rotation"), Some(identity.clone()));
        *doc.pointer_mut(&format!("{path}/quaternion")).unwrap() = Value::Null;
        doc
    };
    let accepted = [
        ("near null", demo_with("/camera/near", Some(Value::Null))),
        (
            "distortion null",
            demo_with("/camera/distortion", Some(Value::Null)),
        ),
        (
            "distortion terms null",
            demo_with(
                "/camera/distortion",
                Some(json!({"k1": null, "k2": 0.01, "p1": null, "p2": null, "k3": null})),
            ),
        ),
        (
            "current view null",
            demo_with("/current_view", Some(Value::Null)),
        ),
        ("lambda null", demo_with("/lambda", Some(Value::Null))),
        ("cost null", demo_with("/cost", Some(Value::Null))),
        (
            "a cost weight null",
            demo_with("/cost", Some(json!({"translation_weight": null}))),
        ),
        (
            "normals null",
            demo_with("/object/normals", Some(Value::Null)),
        ),
        (
            "quaternion null beside rotation",
            with_rotation("/object/pose"),
        ),
    ];
    for (what, doc) in &accepted {
        let parsed = Scene::from_json_str(&doc.to_string());
        assert!(
            parsed.is_ok(),
            "{what}: parser said {}",
            parsed.unwrap_err()
        );
        assert!(
            validator.errors(doc).is_empty(),
            "{what}: {:?}",
            validator.errors(doc)
        );
    }
    let mut both_null = with_rotation("/object/pose");
    both_null["object"]["pose"]["rotation"] = Value::Null;
    let rejected = [
        ("quaternion and rotation both null", both_null),
        (
            "pixel_sigma null",
            demo_with("/camera/pixel_sigma", Some(Value::Null)),
        ),
        (
            "intrinsics fx null",
            demo_with("/camera/intrinsics/fx", Some(Value::Null)),
        ),
    ];
    for (what, doc) in &rejected {
        assert!(Scene::from_json_str(&doc.to_string()).is_err(), "{what}");
        assert!(
            !validator.errors(doc).is_empty(),
            "{what}: the schema accepted it"
        );
    }
}

/// The demo scene in version 2 with its candidate half inline under `viewpoints`.
pub(crate) fn demo_v2_inline() -> Value {
    let mut doc = demo();
    let map = doc.as_object_mut().unwrap();
    let camera = map.remove("camera").unwrap();
    let candidates = map.remove("candidates").unwrap();
    map.insert("version".into(), json!(2));
    map.insert(
        "viewpoints".into(),
        json!({"version": 1, "camera": camera, "candidates": candidates}),
    );
    doc
}

#[test]
fn version_2_and_viewpoint_sets_agree_with_the_parser() {
    let schema = schema();
    let validator = Validator::new(&schema);
    let set_schema = schema["$defs"]["viewpoint_set"].clone();
    let v2 = demo_v2_inline();
    let mut v2_with_camera = v2.clone();
    v2_with_camera["camera"] = demo()["camera"].clone();
    let mut v2_candidates = demo();
    v2_candidates["version"] = json!(2);
    let accepted = [
        ("v2 inline viewpoints", v2.clone()),
        ("v2 inline viewpoints and the same camera", v2_with_camera),
        ("v2 with candidates", v2_candidates.clone()),
    ];
    for (what, doc) in &accepted {
        let parsed = Scene::from_json_str(&doc.to_string());
        assert!(
            parsed.is_ok(),
            "{what}: parser said {}",
            parsed.unwrap_err()
        );
        assert!(
            validator.errors(doc).is_empty(),
            "{what}: {:?}",
            validator.errors(doc)
        );
    }
    let mut v1_viewpoints = v2.clone();
    v1_viewpoints["version"] = json!(1);
    let mut both = v2.clone();
    both["candidates"] = demo()["candidates"].clone();
    let mut neither = v2.clone();
    neither.as_object_mut().unwrap().remove("viewpoints");
    let mut no_camera = v2_candidates.clone();
    no_camera.as_object_mut().unwrap().remove("camera");
    let mut bad_set_version = v2.clone();
    bad_set_version["viewpoints"]["version"] = json!(2);
    let mut set_without_camera = v2.clone();
    set_without_camera["viewpoints"]
        .as_object_mut()
        .unwrap()
        .remove("camera");
    let mut number = v2.clone();
    number["viewpoints"] = json!(7);
    let rejected = [
        ("v1 with viewpoints", v1_viewpoints),
        ("candidates and viewpoints", both),
        ("neither candidates nor viewpoints", neither),
        ("v2 candidates without a camera", no_camera),
        ("inline set of version 2", bad_set_version),
        ("inline set without a camera", set_without_camera),
        ("viewpoints is a number", number),
    ];
    for (what, doc) in &rejected {
        assert!(
            Scene::from_json_str(&doc.to_string()).is_err(),
            "{what}: parser accepted"
        );
        assert!(
            !validator.errors(doc).is_empty(),
            "{what}: the schema accepted it"
        );
    }
    // A viewpoint-set file against #/$defs/viewpoint_set.
    let set = v2["viewpoints"].clone();
    let mut set_doc = set_schema.clone();
    set_doc["$defs"] = schema["$defs"].clone();
    let set_validator = Validator::new(&set_doc);
    assert!(
        set_validator.errors(&set).is_empty(),
        "{:?}",
        set_validator.errors(&set)
    );
    assert!(nbv_scene::viewpoint_set::ViewpointSet::from_json_str(&set.to_string()).is_ok());
    let mut extra = set.clone();
    extra["lambda"] = json!(1.0);
    assert!(!set_validator.errors(&extra).is_empty());
    assert!(nbv_scene::viewpoint_set::ViewpointSet::from_json_str(&extra.to_string()).is_err());
}
