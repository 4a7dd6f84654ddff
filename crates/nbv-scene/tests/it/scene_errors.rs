//! Malformed-input tests for every field of the scene format: each asserts
//! the reported path and the reason.

// Helpers outside #[test] functions may panic too: this is test code.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use nbv_scene::SceneError;
use nbv_scene::scene::Scene;
use serde_json::{Value, json};

/// A small valid scene; every test breaks one thing in it.
fn base() -> Value {
    let identity = json!({"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0});
    let candidates: Vec<Value> = (0..20)
        .map(|i| {
            json!({"id": format!("v{i:03}"),
                   "pose": {"translation": [0.1 * f64::from(i), 0.0, 0.0], "quaternion": identity}})
        })
        .collect();
    json!({
        "version": 1,
        "camera": {
            "intrinsics": {"fx": 600.0, "fy": 600.0, "cx": 320.0, "cy": 240.0, "width": 640, "height": 480},
            "pixel_sigma": 1.0,
            "near": 0.05,
            "distortion": {"k1": 0.01, "k2": 0.0, "p1": 0.0, "p2": 0.0, "k3": 0.0}
        },
        "object": {
            "pose": {"translation": [0.0, 0.0, 0.6], "quaternion": identity},
            "covariance": [
                [1e-4, 0, 0, 0, 0, 0], [0, 1e-4, 0, 0, 0, 0], [0, 0, 1e-4, 0, 0, 0],
                [0, 0, 0, 1e-3, 0, 0], [0, 0, 0, 0, 1e-3, 0], [0, 0, 0, 0, 0, 1e-3]
            ],
            "points": [[0.01, 0.02, 0.03], [-0.02, 0.01, 0.0], [0.0, -0.01, 0.02]],
            "normals": [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]
        },
        "current_view": {"translation": [0, 0, 0], "quaternion": identity},
        "candidates": candidates,
        "lambda": 0.1,
        "cost": {"translation_weight": 1.0, "rotation_weight": 0.5}
    })
}

/// Sets the value at a JSON pointer (creating the last key if needed).
fn with(pointer: &str, value: Value) -> Value {
    let mut doc = base();
    let (parent, key) = pointer.rsplit_once('/').expect("pointer has a slash");
    let parent = doc.pointer_mut(parent).expect("parent exists");
    match parent {
        Value::Object(map) => {
            map.insert(key.to_owned(), value);
        }
        Value::Array(items) => items[key.parse::<usize>().expect("index")] = value,
        _ => panic!("parent of {pointer} is not a container"),
    }
    doc
}

/// Removes the key at a JSON pointer.
fn without(pointer: &str) -> Value {
    let mut doc = base();
    let (parent, key) = pointer.rsplit_once('/').expect("pointer has a slash");
    doc.pointer_mut(parent)
        .and_then(Value::as_object_mut)
        .expect("parent is an object")
        .remove(key)
        .expect("key existed");
    doc
}

fn error_of_text(text: &str) -> (String, String) {
    match Scene::from_json_str(text) {
        Ok(_) => panic!("accepted a malformed scene:\n{text}"),
        Err(SceneError::Field { path, reason }) => (path, reason),
        Err(other) => panic!("wrong error kind: {other}"),
    }
}

fn error_of(doc: &Value) -> (String, String) {
    error_of_text(&doc.to_string())
}

/// Asserts the path exactly and that the reason contains `reason`.
#[track_caller]
fn assert_error(doc: &Value, path: &str, reason: &str) {
    let (p, r) = error_of(doc);
    assert_eq!(p, path, "reason was: {r}");
    assert!(
        r.contains(reason),
        "at {p}: {r:?} does not contain {reason:?}"
    );
}

#[test]
fn base_scene_is_valid() {
    let scene = Scene::from_json_str(&base().to_string()).expect("valid");
    assert_eq!(scene.candidates.len(), 20);
    assert_eq!(scene.object.points_object.len(), 3);
    assert_eq!(scene.cost.rotation_weight, 0.5);
    let camera::Distortion::BrownConrady(d) = scene.camera.model.distortion() else {
        panic!("distortion was dropped");
    };
    assert_eq!(d.k1(), 0.01);
}

// --- document and version ---

#[test]
fn not_json() {
    let (p, r) = error_of_text("{\"version\": 1,");
    assert_eq!(p, ".");
    assert!(r.contains("EOF"), "{r}");
}

#[test]
fn trailing_characters() {
    let (p, r) = error_of_text(&format!("{} x", base()));
    assert_eq!(p, ".");
    assert!(r.contains("trailing characters"), "{r}");
}

#[test]
fn document_wrong_type() {
    let (p, r) = error_of_text("[1, 2]");
    assert_eq!(p, ".");
    assert!(r.contains("invalid type: sequence"), "{r}");
}

#[test]
fn version_missing() {
    assert_error(&without("/version"), "version", "missing");
}

#[test]
fn version_unsupported() {
    assert_error(
        &with("/version", json!(3)),
        "version",
        "unsupported version 3 (this build reads scene format versions 1 and 2)",
    );
}

#[test]
fn version_unsupported_is_reported_before_unknown_fields() {
    let mut doc = with("/version", json!(3));
    doc["future_field"] = json!(true);
    assert_error(&doc, "version", "unsupported version 3");
}

#[test]
fn version_wrong_type() {
    assert_error(
        &with("/version", json!("1")),
        "version",
        "expected the integer 1",
    );
    assert_error(
        &with("/version", json!(1.5)),
        "version",
        "expected the integer 1",
    );
}

#[test]
fn unknown_top_level_field() {
    assert_error(
        &with("/candidate", json!([])),
        "candidate",
        "unknown field `candidate`",
    );
}

// --- camera ---

#[test]
fn camera_missing() {
    assert_error(&without("/camera"), ".", "missing field `camera`");
}

#[test]
fn camera_unknown_field() {
    assert_error(
        &with("/camera/fov", json!(1.0)),
        "camera.fov",
        "unknown field `fov`",
    );
}

#[test]
fn intrinsics_missing() {
    assert_error(
        &without("/camera/intrinsics"),
        "camera",
        "missing field `intrinsics`",
    );
}

#[test]
fn intrinsics_unknown_field() {
    assert_error(
        &with("/camera/intrinsics/skew", json!(0.0)),
        "camera.intrinsics.skew",
        "unknown field `skew`",
    );
}

#[test]
fn intrinsics_each_field_missing() {
    for f in ["fx", "fy", "cx", "cy", "width", "height"] {
        assert_error(
            &without(&format!("/camera/intrinsics/{f}")),
            "camera.intrinsics",
            &format!("missing field `{f}`"),
        );
    }
}

#[test]
fn intrinsics_wrong_type() {
    for f in ["fx", "fy", "cx", "cy", "width", "height"] {
        assert_error(
            &with(&format!("/camera/intrinsics/{f}"), json!("600")),
            &format!("camera.intrinsics.{f}"),
            "invalid type: string",
        );
    }
}

#[test]
fn focal_lengths_must_be_positive() {
    for f in ["fx", "fy"] {
        for bad in [0.0, -600.0] {
            assert_error(
                &with(&format!("/camera/intrinsics/{f}"), json!(bad)),
                &format!("camera.intrinsics.{f}"),
                "must be positive",
            );
        }
    }
}

#[test]
fn non_finite_number_is_out_of_range() {
    let text = base().to_string().replace("\"fx\":600.0", "\"fx\":1e999");
    let (p, r) = error_of_text(&text);
    assert_eq!(p, "camera.intrinsics.fx");
    assert!(r.contains("number out of range"), "{r}");
}

#[test]
fn image_size_out_of_range() {
    for f in ["width", "height"] {
        assert_error(
            &with(&format!("/camera/intrinsics/{f}"), json!(0)),
            &format!("camera.intrinsics.{f}"),
            "must be at least 1 pixel",
        );
        assert_error(
            &with(&format!("/camera/intrinsics/{f}"), json!(-640)),
            &format!("camera.intrinsics.{f}"),
            "invalid value: integer `-640`",
        );
        assert_error(
            &with(&format!("/camera/intrinsics/{f}"), json!(640.5)),
            &format!("camera.intrinsics.{f}"),
            "invalid type: floating point `640.5`",
        );
    }
}

#[test]
fn pixel_sigma() {
    assert_error(
        &without("/camera/pixel_sigma"),
        "camera",
        "missing field `pixel_sigma`",
    );
    assert_error(
        &with("/camera/pixel_sigma", json!(0.0)),
        "camera.pixel_sigma",
        "must be positive",
    );
    assert_error(
        &with("/camera/pixel_sigma", json!(-1.0)),
        "camera.pixel_sigma",
        "must be positive",
    );
    assert_error(
        &with("/camera/pixel_sigma", json!([1.0])),
        "camera.pixel_sigma",
        "invalid type: sequence",
    );
}

#[test]
fn near() {
    assert_error(
        &with("/camera/near", json!(0.0)),
        "camera.near",
        "must be positive",
    );
    assert_error(
        &with("/camera/near", json!(-0.1)),
        "camera.near",
        "must be positive",
    );
    assert_error(
        &with("/camera/near", json!(true)),
        "camera.near",
        "invalid type: boolean",
    );
    let scene = Scene::from_json_str(&without("/camera/near").to_string()).expect("valid");
    assert_eq!(
        scene.camera.model.near_m(),
        nbv_scene::scene::DEFAULT_NEAR_M
    );
}

#[test]
fn distortion() {
    assert_error(
        &with("/camera/distortion/k4", json!(0.0)),
        "camera.distortion.k4",
        "unknown field `k4`",
    );
    for f in ["k1", "k2", "p1", "p2", "k3"] {
        assert_error(
            &with(&format!("/camera/distortion/{f}"), json!("0")),
            &format!("camera.distortion.{f}"),
            "invalid type: string",
        );
    }
    assert_error(
        &with("/camera/distortion", json!([0.1])),
        "camera.distortion",
        "invalid type: sequence",
    );
    // Absent terms are zero; absent distortion is none.
    let scene = Scene::from_json_str(&with("/camera/distortion", json!({"k2": 0.2})).to_string())
        .expect("valid");
    let camera::Distortion::BrownConrady(d) = scene.camera.model.distortion() else {
        panic!("distortion was dropped");
    };
    assert_eq!((d.k1(), d.k2(), d.k3()), (0.0, 0.2, 0.0));
    // Optional fields may be null, meaning absent (docs/scene-format.md).
    let nulls = json!({"k1": null, "k2": 0.2, "p1": null, "p2": null, "k3": null});
    let scene =
        Scene::from_json_str(&with("/camera/distortion", nulls).to_string()).expect("valid");
    let camera::Distortion::BrownConrady(d) = scene.camera.model.distortion() else {
        panic!("distortion was dropped");
    };
    assert_eq!(
        (d.k1(), d.k2(), d.p1(), d.p2(), d.k3()),
        (0.0, 0.2, 0.0, 0.0, 0.0)
    );
    for absent in [
        without("/camera/distortion"),
        with("/camera/distortion", Value::Null),
    ] {
        let scene = Scene::from_json_str(&absent.to_string()).expect("valid");
        assert_eq!(*scene.camera.model.distortion(), camera::Distortion::None);
    }
}

// --- object ---

#[test]
fn object_missing_and_unknown() {
    assert_error(&without("/object"), ".", "missing field `object`");
    assert_error(
        &with("/object/mass", json!(1.0)),
        "object.mass",
        "unknown field `mass`",
    );
    assert_error(&without("/object/pose"), "object", "missing field `pose`");
    assert_error(
        &without("/object/covariance"),
        "object",
        "missing field `covariance`",
    );
    assert_error(
        &without("/object/points"),
        "object",
        "missing field `points`",
    );
}

#[test]
fn pose_translation() {
    assert_error(
        &without("/object/pose/translation"),
        "object.pose",
        "missing field `translation`",
    );
    assert_error(
        &with("/object/pose/translation", json!([0.0, 0.0])),
        "object.pose.translation",
        "invalid length 2",
    );
    assert_error(
        &with("/object/pose/translation", json!([0.0, 0.0, 0.6, 1.0])),
        "object.pose.translation",
        "trailing",
    );
    assert_error(
        &with("/object/pose/translation", json!([0.0, "a", 0.6])),
        "object.pose.translation[1]",
        "invalid type: string",
    );
}

#[test]
fn pose_unknown_field() {
    assert_error(
        &with("/object/pose/scale", json!(1.0)),
        "object.pose.scale",
        "unknown field `scale`",
    );
}

#[test]
fn quaternion_not_unit() {
    assert_error(
        &with(
            "/object/pose/quaternion",
            json!({"w": 1.0, "x": 0.1, "y": 0.0, "z": 0.0}),
        ),
        "object.pose.quaternion",
        "quaternion is not unit: norm 1.00498",
    );
    assert_error(
        &with(
            "/object/pose/quaternion",
            json!({"w": 0.0, "x": 0.0, "y": 0.0, "z": 0.0}),
        ),
        "object.pose.quaternion",
        "quaternion is not unit: norm 0",
    );
}

#[test]
fn quaternion_small_drift_is_normalised() {
    let doc = with(
        "/object/pose/quaternion",
        json!({"w": 1.0 + 5e-7, "x": 0.0, "y": 0.0, "z": 0.0}),
    );
    let scene = Scene::from_json_str(&doc.to_string()).expect("drift below 1e-6 is accepted");
    assert_eq!(
        scene.object.belief.mean().rotation().unit_quaternion().w,
        1.0
    );
}

#[test]
fn quaternion_fields() {
    assert_error(
        &with(
            "/object/pose/quaternion",
            json!({"w": 1.0, "x": 0.0, "y": 0.0}),
        ),
        "object.pose.quaternion",
        "missing field `z`",
    );
    assert_error(
        &with(
            "/object/pose/quaternion",
            json!({"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0, "s": 1.0}),
        ),
        "object.pose.quaternion.s",
        "unknown field `s`",
    );
    assert_error(
        &with("/object/pose/quaternion", json!([1.0, 0.0, 0.0, 0.0])),
        "object.pose.quaternion",
        "invalid type: sequence",
    );
    assert_error(
        &with(
            "/object/pose/quaternion",
            json!({"w": "1", "x": 0.0, "y": 0.0, "z": 0.0}),
        ),
        "object.pose.quaternion.w",
        "invalid type: string",
    );
}

#[test]
fn quaternion_and_rotation_both_or_neither() {
    assert_error(
        &with(
            "/object/pose/rotation",
            json!([[1, 0, 0], [0, 1, 0], [0, 0, 1]]),
        ),
        "object.pose",
        "exactly one of \"quaternion\" or \"rotation\", found both",
    );
    assert_error(
        &without("/object/pose/quaternion"),
        "object.pose",
        "found neither",
    );
}

#[test]
fn rotation_matrix() {
    let mut doc = without("/object/pose/quaternion");
    let set_rotation = |doc: &mut Value, r: Value| doc["object"]["pose"]["rotation"] = r;
    // 90° about z, row-major: accepted and equal to the quaternion form.
    set_rotation(&mut doc, json!([[0, -1, 0], [1, 0, 0], [0, 0, 1]]));
    let scene = Scene::from_json_str(&doc.to_string()).expect("valid rotation");
    let q = scene.object.belief.mean().rotation().unit_quaternion();
    let half = std::f64::consts::FRAC_PI_4;
    approx::assert_relative_eq!(q.w.abs(), half.cos(), epsilon = 1e-15);
    approx::assert_relative_eq!(q.k * q.w.signum(), half.sin(), epsilon = 1e-15);

    set_rotation(&mut doc, json!([[1, 0, 0], [0, 1, 0.01], [0, 0, 1]]));
    let (p, r) = error_of(&doc);
    assert_eq!(p, "object.pose.rotation");
    assert!(r.contains("of RᵀR − I is"), "{r}");

    set_rotation(&mut doc, json!([[1, 0, 0], [0, 1, 0], [0, 0, -1]]));
    let (p, r) = error_of(&doc);
    assert_eq!(p, "object.pose.rotation");
    assert!(r.contains("reflection"), "{r}");

    set_rotation(&mut doc, json!([[1, 0, 0], [0, 1], [0, 0, 1]]));
    let (p, r) = error_of(&doc);
    assert_eq!(p, "object.pose.rotation[1]");
    assert!(r.contains("invalid length 2"), "{r}");

    set_rotation(&mut doc, json!([[1, 0, 0], [0, 1, 0]]));
    let (p, r) = error_of(&doc);
    assert_eq!(p, "object.pose.rotation");
    assert!(r.contains("invalid length 2"), "{r}");
}

#[test]
fn covariance_asymmetric() {
    let mut doc = base();
    doc["object"]["covariance"][1][4] = json!(1e-5);
    assert_error(&doc, "object.covariance[1][4]", "not symmetric");
}

#[test]
fn covariance_not_positive_definite_names_the_pivot() {
    let mut doc = base();
    doc["object"]["covariance"][4][4] = json!(-1e-3);
    assert_error(
        &doc,
        "object.covariance",
        "not positive definite: its diagonal entry 4 (the variance of axis phi_y) is -1e-3, must be positive and finite",
    );

    // Singular through correlation: rows 0 and 1 identical.
    let mut doc = base();
    doc["object"]["covariance"][0][1] = json!(1e-4);
    doc["object"]["covariance"][1][0] = json!(1e-4);
    assert_error(
        &doc,
        "object.covariance",
        "not positive definite: Cholesky pivot 1",
    );

    let mut doc = base();
    doc["object"]["covariance"] = serde_json::to_value([[0.0_f64; 6]; 6]).expect("json");
    assert_error(
        &doc,
        "object.covariance",
        "not positive definite: its diagonal entry 0 (the variance of axis rho_x) is 0",
    );

    // Free of units: a diagonal covariance over 18 decades is valid (its correlation matrix
    // is the identity); the test on pivots relative to the largest variance rejected it.
    let mut doc = base();
    let variances = [1e-12, 1e-6, 1.0, 1e-10, 1e-4, 1e6];
    let mut cov = [[0.0_f64; 6]; 6];
    for (i, v) in variances.iter().enumerate() {
        cov[i][i] = *v;
    }
    doc["object"]["covariance"] = serde_json::to_value(cov).expect("json");
    let text = serde_json::to_string(&doc).expect("json");
    assert!(nbv_scene::scene::Scene::from_json_str(&text).is_ok());
}

#[test]
fn covariance_shape() {
    let mut doc = base();
    doc["object"]["covariance"]
        .as_array_mut()
        .expect("array")
        .pop();
    assert_error(&doc, "object.covariance", "invalid length 5");

    let mut doc = base();
    doc["object"]["covariance"][2]
        .as_array_mut()
        .expect("array")
        .pop();
    assert_error(&doc, "object.covariance[2]", "invalid length 5");

    let mut doc = base();
    doc["object"]["covariance"][3][3] = json!(null);
    assert_error(&doc, "object.covariance[3][3]", "invalid type: null");
}

#[test]
fn points() {
    assert_error(
        &with("/object/points", json!([])),
        "object.points",
        "no points",
    );
    let mut doc = base();
    doc["object"]["normals"] = json!(null);
    doc["object"]["points"] = json!([]);
    assert_error(&doc, "object.points", "no points");
    let mut doc = base();
    doc["object"]["points"][2] = json!([0.0, 1.0]);
    assert_error(&doc, "object.points[2]", "invalid length 2");
    assert_error(
        &with("/object/points", json!({"x": 1})),
        "object.points",
        "invalid type: map",
    );
}

#[test]
fn normals() {
    let mut doc = base();
    doc["object"]["normals"]
        .as_array_mut()
        .expect("array")
        .pop();
    assert_error(&doc, "object.normals", "2 normals for 3 points");
    let mut doc = base();
    doc["object"]["normals"][1] = json!([0.0, 0.0, 0.0]);
    assert_error(&doc, "object.normals[1]", "zero-length normal");
    let mut doc = base();
    doc["object"]["normals"][0] = json!([0.0, 0.0, 1.0, 0.0]);
    assert_error(&doc, "object.normals[0]", "trailing");
    // Absent normals disable the facing test; given ones are normalised.
    let scene = Scene::from_json_str(&without("/object/normals").to_string()).expect("valid");
    assert!(scene.object.normals_object.is_none());
    let mut doc = base();
    doc["object"]["normals"][0] = json!([0.0, 0.0, 3.0]);
    let scene = Scene::from_json_str(&doc.to_string()).expect("valid");
    assert_eq!(scene.object.normals_object.expect("present")[0].z, 1.0);
}

// --- current view ---

#[test]
fn current_view() {
    assert_error(
        &with(
            "/current_view/quaternion",
            json!({"w": 2.0, "x": 0.0, "y": 0.0, "z": 0.0}),
        ),
        "current_view.quaternion",
        "quaternion is not unit: norm 2",
    );
    assert_error(
        &with("/current_view/extra", json!(0)),
        "current_view.extra",
        "unknown field `extra`",
    );
    assert_error(
        &with("/current_view", json!([0, 0, 0])),
        "current_view",
        "invalid type: sequence",
    );
    for doc in [without("/current_view"), with("/current_view", json!(null))] {
        let scene = Scene::from_json_str(&doc.to_string()).expect("valid");
        assert!(scene.current_view.is_none());
    }
}

// --- candidates ---

#[test]
fn candidates_missing_or_empty() {
    assert_error(&without("/candidates"), ".", "missing field `candidates`");
    assert_error(&with("/candidates", json!([])), "candidates", "empty");
    assert_error(
        &with("/candidates", json!({})),
        "candidates",
        "invalid type: map",
    );
}

#[test]
fn candidate_fields() {
    assert_error(
        &without("/candidates/3/id"),
        "candidates[3]",
        "missing field `id`",
    );
    assert_error(
        &without("/candidates/3/pose"),
        "candidates[3]",
        "missing field `pose`",
    );
    assert_error(
        &with("/candidates/3/id", json!(3)),
        "candidates[3].id",
        "invalid type: integer `3`",
    );
    assert_error(
        &with("/candidates/3/id", json!("")),
        "candidates[3].id",
        "empty id",
    );
    assert_error(
        &with("/candidates/3/name", json!("a")),
        "candidates[3].name",
        "unknown field `name`",
    );
}

#[test]
fn candidate_duplicate_id() {
    assert_error(
        &with("/candidates/3/id", json!("v001")),
        "candidates[3].id",
        "duplicate id \"v001\" (first used by candidates[1])",
    );
}

#[test]
fn candidate_pose_errors_name_the_index() {
    assert_error(
        &with(
            "/candidates/17/pose/quaternion",
            json!({"w": 1.1, "x": 0.0, "y": 0.0, "z": 0.0}),
        ),
        "candidates[17].pose.quaternion",
        "quaternion is not unit: norm 1.1",
    );
    assert_error(
        &with("/candidates/17/pose/translation", json!([0.0, 0.0, null])),
        "candidates[17].pose.translation[2]",
        "invalid type: null",
    );
}

// --- lambda and cost ---

#[test]
fn lambda() {
    assert_error(
        &with("/lambda", json!(-0.5)),
        "lambda",
        "must be non-negative, got -0.5",
    );
    assert_error(
        &with("/lambda", json!("0.5")),
        "lambda",
        "invalid type: string",
    );
    let scene = Scene::from_json_str(&without("/lambda").to_string()).expect("valid");
    assert_eq!(scene.lambda, 0.0);
}

#[test]
fn cost() {
    for f in ["translation_weight", "rotation_weight"] {
        assert_error(
            &with(&format!("/cost/{f}"), json!(-1.0)),
            &format!("cost.{f}"),
            "must be non-negative",
        );
        assert_error(
            &with(&format!("/cost/{f}"), json!(false)),
            &format!("cost.{f}"),
            "invalid type: boolean",
        );
    }
    assert_error(
        &with("/cost/time_weight", json!(1.0)),
        "cost.time_weight",
        "unknown field `time_weight`",
    );
    let scene = Scene::from_json_str(&without("/cost").to_string()).expect("valid");
    assert_eq!(
        (scene.cost.translation_weight, scene.cost.rotation_weight),
        (1.0, 0.0)
    );
    let scene =
        Scene::from_json_str(&without("/cost/translation_weight").to_string()).expect("valid");
    assert_eq!(
        (scene.cost.translation_weight, scene.cost.rotation_weight),
        (1.0, 0.5)
    );
}

// --- validating scenes built in code ---

#[test]
fn validate_catches_non_finite_values_set_in_code() {
    let mut scene = Scene::from_json_str(&base().to_string()).expect("valid");
    scene.object.points_object[1].y = f64::NAN;
    let err = scene.validate().expect_err("NaN point");
    assert_eq!(err.to_string(), "object.points[1][1]: not finite (NaN)");

    let mut scene = Scene::from_json_str(&base().to_string()).expect("valid");
    scene.cost.rotation_weight = f64::INFINITY;
    let err = scene.validate().expect_err("infinite weight");
    assert_eq!(err.to_string(), "cost.rotation_weight: not finite (inf)");
    // The camera is typed (camera::Camera), so code cannot make it invalid.
}

/// The bundled demo scene (its views see the object) with `value` at `pointer`.
fn demo_with(pointer: &str, value: Value) -> Value {
    let mut doc: Value =
        serde_json::from_str(include_str!("../../../../examples/scenes/demo.json")).unwrap();
    *doc.pointer_mut(pointer).expect("pointer exists") = value;
    doc
}

/// The scene parsed (it must be valid as a document), then `check_commands`' error.
fn command_error(doc: &Value) -> String {
    let scene = Scene::from_json_str(&doc.to_string()).expect("a valid document");
    match scene.check_commands() {
        Ok(()) => panic!("check_commands accepted {doc}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_normal_of_norm_1e308_is_normalised_not_reported_as_norm_0() {
    let doc = with("/object/normals/1", json!([-1e308, 0.0, 0.0]));
    let scene = Scene::from_json_str(&doc.to_string()).unwrap();
    let n = scene.object.normals_object.as_ref().unwrap()[1];
    assert_eq!([n.x, n.y, n.z], [-1.0, 0.0, 0.0]);
    assert!(scene.check_commands().is_ok());
    // Two huge components: the norm is taken after scaling, so √2·1e308 does not overflow.
    let doc = with("/object/normals/1", json!([1e308, 1e308, 0.0]));
    let scene = Scene::from_json_str(&doc.to_string()).unwrap();
    let n = scene.object.normals_object.as_ref().unwrap()[1];
    approx::assert_relative_eq!(n.x, std::f64::consts::FRAC_1_SQRT_2, max_relative = 1e-15);
}

#[test]
fn ranking_errors_name_the_scene_field() {
    assert_eq!(
        command_error(&demo_with(
            "/current_view/translation",
            json!([1e308, 0.0, 0.0])
        )),
        "current_view.translation: too far from the other views: the motion cost from \
         current_view to candidates[0].pose is inf (the distance overflows an f64; \
         translations are in metres)"
    );
    assert_eq!(
        command_error(&demo_with("/camera/pixel_sigma", json!(1e-300))),
        "camera.pixel_sigma: too small: the information of candidates[0] (\"v000\") is not \
         finite (it scales as 1/pixel_sigma² = inf per px²)"
    );
    let mut doc = demo_with("/lambda", json!(1e308));
    doc["cost"]["translation_weight"] = json!(10.0);
    assert_eq!(
        command_error(&doc),
        "lambda: too large: lambda 1e308 times the cost 4.214964908664391 of candidates[0] \
         (\"v000\") overflows, so its score gain − lambda · cost would not be a number"
    );
    assert_eq!(
        command_error(&demo_with("/cost/rotation_weight", json!(1e308))),
        "cost.rotation_weight: too large: the motion cost from current_view to \
         candidates[1].pose is inf (1e308 per radian)"
    );
}

#[test]
fn a_diagonal_covariance_with_1e308_is_a_sensible_error() {
    // The scale-free SPD test accepts it (its correlation matrix is the identity); the
    // gain then overflows, and the message says so and names the covariance.
    let doc = demo_with(
        "/object/covariance/0",
        json!([1e308, 0.0, 0.0, 0.0, 0.0, 0.0]),
    );
    let scene = Scene::from_json_str(&doc.to_string()).unwrap();
    assert_eq!(scene.object.belief.covariance()[(0, 0)], 1e308);
    let err = command_error(&doc);
    assert!(
        err.starts_with("object.covariance: too extreme: the information gain of candidate \""),
        "{err}"
    );
    assert!(
        err.ends_with("overflows (the covariance times the view's information is beyond an f64)"),
        "{err}"
    );
    assert!(!err.contains("needs to exceed"), "{err}");
}

#[test]
fn pose_files_refuse_array_quaternions_and_say_why() {
    use nbv_scene::rules::parse_pose_json;
    for (text, path) in [
        ("[[0, 0, 0.6], [1, 0, 0, 0]]", "."),
        (
            r#"{"translation": [0, 0, 0.6], "quaternion": [0, 0, 0, 1]}"#,
            "quaternion",
        ),
    ] {
        match parse_pose_json(text) {
            Err(SceneError::Field { path: p, reason }) => {
                assert_eq!(p, path);
                assert!(
                    reason.contains("ROS orders a quaternion x, y, z, w"),
                    "{reason}"
                );
            }
            other => panic!("{text}: {other:?}"),
        }
    }
    // The same refusal in scene files.
    assert_error(
        &with("/current_view/quaternion", json!([1.0, 0.0, 0.0, 0.0])),
        "current_view.quaternion",
        "an array is ambiguous: ROS orders a quaternion x, y, z, w and this format w, x, y, z",
    );
}

/// A stop-rule file's error inside an internally tagged value (a rule of `any_of`, a
/// region, an estimator) names the innermost such value: serde buffers tagged values, so
/// its own error has neither path nor position (issue #17's fuzz finding).
#[test]
fn stop_rule_file_errors_name_the_innermost_tagged_value() {
    use nbv_scene::rules::parse_stop_json;
    let err = |json: &str| match parse_stop_json(json) {
        Ok(rule) => panic!("accepted {json}: {rule:?}"),
        Err(SceneError::Field { path, reason }) => (path, reason),
        Err(other) => panic!("not a field error: {other:?}"),
    };
    let (path, reason) = err(
        r#"{"kind": "any_of", "rules": [{"kind": "max_views", "views": 2}, {"kind": "max_cost", "cost": -2}]}"#,
    );
    assert_eq!(path, "rules[1]");
    assert!(
        reason.contains("`max_cost cost`") && reason.contains("-2"),
        "{reason}"
    );

    let identity =
        "[[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]]";
    let psucc = |widths: &str, estimator: &str| {
        format!(
            r#"{{"kind": "success_probability", "min_probability": 0.9,
                "region": {{"kind": "box", "d_box_d_xi": {identity}, "half_widths": {widths}}},
                "estimator": {estimator}}}"#
        )
    };
    let gauss = r#"{"kind": "gaussian_lower_bound"}"#;
    let (path, reason) = err(&psucc("[0.01, 0.01, 0.01, 0.1, 0.1, 0.1, 0.1]", gauss));
    assert_eq!(path, "region");
    assert!(reason.contains("invalid length 7"), "{reason}");

    let bad_samples = r#"{"kind": "monte_carlo", "samples": 0, "seed": 1, "confidence": 0.95, "interval": "wilson"}"#;
    let nested = format!(
        r#"{{"kind": "any_of", "rules": [{}]}}"#,
        psucc("[0.01, 0.01, 0.01, 0.1, 0.1, 0.1]", bad_samples)
    );
    let (path, reason) = err(&nested);
    assert_eq!(path, "rules[0].estimator");
    assert!(reason.contains("samples"), "{reason}");

    // A region that reads but a rule that does not: the rule is named.
    let (path, reason) =
        err(&psucc("[0.01, 0.01, 0.01, 0.1, 0.1, 0.1]", gauss).replace("0.9,", "1.5,"));
    assert_eq!(path, ".");
    assert!(reason.contains("min_probability"), "{reason}");

    // The wrong kind of document says what it expected, in the file's words (serde's
    // default named the internal type, `StoppingRuleFile`; found by fuzzing).
    let (path, reason) = err(r#""""#);
    assert_eq!(path, ".");
    assert!(
        reason.starts_with(
            "invalid type: string \"\", expected a stop rule object {\"kind\": \"max_views\""
        ),
        "{reason}"
    );
    let (path, reason) = err(&psucc("[0.01, 0.01, 0.01, 0.1, 0.1, 0.1]", "7"));
    assert_eq!(path, "estimator");
    assert!(reason.contains("expected an estimator object"), "{reason}");

    // A field that is wrong by itself is named, at the top level and inside.
    let (path, reason) = err(r#"{"kind": "max_cost", "cost": "2"}"#);
    assert_eq!(path, "cost");
    assert!(
        reason.contains("invalid type: string \"2\", expected f64"),
        "{reason}"
    );
    let (path, reason) = err(r#"{"kind": "max_views", "views": -1}"#);
    assert_eq!(path, "views");
    assert!(reason.contains("-1"), "{reason}");
    let (path, reason) = err(
        r#"{"kind": "any_of", "rules": [{"kind": "max_views", "views": 2}, {"kind": "max_views", "views": 2.5}]}"#,
    );
    assert_eq!(path, "rules[1].views");
    assert!(reason.contains("2.5"), "{reason}");
    let (path, reason) = err(
        r#"{"kind": "direction_std", "groups": [{"name": "t", "directions": [[1,0,0,0,0,0]], "max_std": "x"}]}"#,
    );
    assert_eq!(path, "groups[0].max_std");
    assert!(reason.contains("expected f64"), "{reason}");
    let pose_error = r#"{"kind": "pose_error", "metric": "mssd", "max_error": 0.01, "min_probability": 0.9,
        "monte_carlo": {"samples": "many", "seed": 1, "confidence": 0.95, "interval": "wilson"}}"#;
    let (path, reason) = err(pose_error);
    assert_eq!(path, "monte_carlo.samples");
    assert!(reason.contains("invalid type: string \"many\""), "{reason}");
    let bad_seed = r#"{"kind": "monte_carlo", "samples": 10, "seed": -1, "confidence": 0.95, "interval": "wilson"}"#;
    let (path, reason) = err(&psucc("[0.01, 0.01, 0.01, 0.1, 0.1, 0.1]", bad_seed));
    assert_eq!(path, "estimator.seed");
    assert!(reason.contains("-1"), "{reason}");

    // Text after the rule does not hide the rule's own error (found by fuzzing).
    let (path, reason) = err(r#"{"kind": "any_of", "rules": "max_views"} trailing"#);
    assert_eq!(path, "rules");
    assert!(reason.contains("expected a sequence"), "{reason}");

    // A key given twice inside a tagged value: the JSON object keeps the last copy and
    // reads, so the message says a key is repeated (found by fuzzing).
    let (path, reason) = err(r#"{"kind": "max_cost", "cost": [1], "cost": 2}"#);
    assert_eq!(path, ".");
    assert!(reason.contains("a key is repeated"), "{reason}");

    // serde also reads a tagged value written as a sequence, `["max_views", 3]`; a wrong
    // one says what the rule looks like, not the internal type (`DirectionStdRuleFile`,
    // `struct variant StoppingRuleFile::MaxViews`; found by fuzzing).
    for (json, want) in [
        (r#"["direction_std"]"#, "expected a direction_std rule {"),
        (r#"["max_views"]"#, "expected a max_views rule {"),
        (r#"["any_of"]"#, "expected an any_of rule {"),
    ] {
        let (path, reason) = err(json);
        assert_eq!(path, ".", "{json}");
        assert!(
            reason.contains(want) && !reason.contains("File"),
            "{json}: {reason}"
        );
    }
    let (path, reason) =
        err(&psucc("[0.01]", gauss)
            .replace(r#"{"kind": "box", "d_box_d_xi""#, r#"["box"], "x": {"d""#));
    assert_eq!(path, "region", "{reason}");
    assert!(reason.contains("expected a box region {"), "{reason}");

    // Every rule shape refuses unknown fields (the three without a struct of their own
    // ignored them), and the field is named.
    let (path, reason) =
        err(r#"{"kind": "any_of", "rules": [{"kind": "max_views", "views": 2, "veiws": 3}]}"#);
    assert_eq!(path, "rules[0].veiws");
    assert!(reason.contains("unknown field `veiws`"), "{reason}");

    let (path, reason) = err(r#"{"kind": "any_of", "kind": []}"#);
    assert_eq!(
        (path.as_str(), reason.as_str()),
        ("kind", "expected the kind's name, a string, got []")
    );

    // Syntax errors keep serde's path and position.
    let (path, reason) = err(r#"{"kind": "max_views", "views": }"#);
    assert_eq!(path, "views");
    assert!(reason.contains("line 1 column 32"), "{reason}");
}
