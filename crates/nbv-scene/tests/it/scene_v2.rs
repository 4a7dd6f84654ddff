//! Scene format version 2: `viewpoints` by file reference or inline, the viewpoint-set
//! document, and the errors of each; version 1 files unchanged.

use nbv_scene::scene::Scene;
use nbv_scene::viewpoint_set::ViewpointSet;
use serde_json::{Value, json};

use crate::common::{TempDir, scene_error};

use crate::scene_schema::demo_v2_inline;

fn demo_text() -> &'static str {
    include_str!("../../../../examples/scenes/demo.json")
}

fn demo() -> Scene {
    Scene::from_json_str(demo_text()).unwrap()
}

#[test]
fn inline_viewpoints_give_the_version_1_scene() {
    let scene = Scene::from_json_str(&demo_v2_inline().to_string()).unwrap();
    assert_eq!(scene, demo());
    // Written back, it is a version-1 file with the candidates inline.
    let text = scene.to_json_string().unwrap();
    assert!(text.starts_with("{\n  \"version\": 1,\n"));
    assert_eq!(Scene::from_json_str(&text).unwrap(), scene);
}

#[test]
fn a_referenced_viewpoint_file_resolves_against_the_scene_folder() {
    let dir = TempDir::new("v2-ref");
    std::fs::create_dir_all(dir.path().join("sets")).unwrap();
    let set = ViewpointSet {
        camera: demo().camera,
        candidates: demo().candidates,
    };
    std::fs::write(
        dir.path().join("sets/views.json"),
        set.to_json_string().unwrap(),
    )
    .unwrap();
    let mut doc = demo_v2_inline();
    doc["viewpoints"] = json!("sets/views.json");
    let scene_path = dir.path().join("scene.json");
    std::fs::write(&scene_path, doc.to_string()).unwrap();
    assert_eq!(Scene::from_path(&scene_path).unwrap(), demo());
    assert_eq!(
        Scene::from_json_str_in(&doc.to_string(), dir.path()).unwrap(),
        demo()
    );
    // Text without a folder cannot resolve it, and says how to.
    let e = scene_error(&doc);
    assert!(
        e.starts_with("viewpoints: \"sets/views.json\" is a file reference")
            && e.contains("Scene::from_path"),
        "{e}"
    );
    // A missing file names the resolved path.
    doc["viewpoints"] = json!("nope.json");
    let e = Scene::from_json_str_in(&doc.to_string(), dir.path())
        .unwrap_err()
        .to_string();
    let resolved = dir.path().join("nope.json");
    assert!(
        e.starts_with(&format!("viewpoints: cannot read {}: ", resolved.display())),
        "{e}"
    );
    // An error inside the referenced file names the file and the path in it.
    let mut bad = serde_json::from_str::<Value>(&set.to_json_string().unwrap()).unwrap();
    bad["candidates"][2]["id"] = json!("  ");
    std::fs::write(dir.path().join("bad.json"), bad.to_string()).unwrap();
    doc["viewpoints"] = json!("bad.json");
    let e = Scene::from_json_str_in(&doc.to_string(), dir.path())
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "viewpoints: in {}: candidates[2].id: empty id",
            dir.path().join("bad.json").display()
        )
    );
}

#[test]
fn version_rules_name_the_field() {
    let v2 = demo_v2_inline();
    let mut v1 = v2.clone();
    v1["version"] = json!(1);
    assert_eq!(
        scene_error(&v1),
        "viewpoints: needs scene format version 2 (this file says version 1)"
    );
    let mut both = v2.clone();
    both["candidates"] = serde_json::from_str::<Value>(demo_text()).unwrap()["candidates"].clone();
    assert_eq!(
        scene_error(&both),
        "viewpoints: give either `candidates` or `viewpoints`, not both"
    );
    let mut neither = v2.clone();
    neither.as_object_mut().unwrap().remove("viewpoints");
    assert_eq!(
        scene_error(&neither),
        ".: missing field `candidates` (or `viewpoints`)"
    );
    let mut other_camera = v2.clone();
    let mut camera = v2["viewpoints"]["camera"].clone();
    camera["pixel_sigma"] = json!(2.0);
    other_camera["camera"] = camera;
    assert_eq!(
        scene_error(&other_camera),
        "camera: differs from the viewpoint set's camera; give the camera once"
    );
    let mut three = v2.clone();
    three["version"] = json!(3);
    assert_eq!(
        scene_error(&three),
        "version: unsupported version 3 (this build reads scene format versions 1 and 2)"
    );
}

#[test]
fn inline_errors_carry_paths_under_viewpoints() {
    let v2 = demo_v2_inline();
    let cases = [
        (
            "/viewpoints/camera/intrinsics/fx",
            json!(-1.0),
            "viewpoints.camera.intrinsics.fx: must be positive, got -1",
        ),
        (
            "/viewpoints/candidates/1/pose/quaternion",
            json!({"w": 2.0, "x": 0.0, "y": 0.0, "z": 0.0}),
            "viewpoints.candidates[1].pose.quaternion: ",
        ),
        (
            "/viewpoints/candidates/1/pose",
            json!([0.0]),
            "viewpoints.candidates[1].pose: invalid type: sequence, expected an object with named fields",
        ),
        (
            "/viewpoints/candidates/3/id",
            json!(7),
            "viewpoints.candidates[3].id: invalid type: integer `7`",
        ),
        (
            "/viewpoints/version",
            json!(2),
            "viewpoints.version: unsupported version 2 (this build reads viewpoint-set format version 1)",
        ),
        (
            "/viewpoints/lambda",
            json!(1.0),
            "viewpoints.lambda: unknown field `lambda`",
        ),
        (
            "/viewpoints",
            json!(7),
            "viewpoints: invalid type: number, expected a viewpoint-set file name or object",
        ),
    ];
    for (pointer, value, expected) in cases {
        let mut doc = v2.clone();
        let (parent, key) = pointer.rsplit_once('/').unwrap();
        match doc.pointer_mut(parent).unwrap() {
            Value::Object(map) => {
                map.insert(key.to_owned(), value);
            }
            Value::Array(items) => items[key.parse::<usize>().unwrap()] = value,
            other => panic!("cannot edit {other}"),
        }
        let e = scene_error(&doc);
        assert!(
            e.starts_with(expected),
            "{pointer}: {e:?} does not start with {expected:?}"
        );
    }
    // A duplicate id names the set's own path.
    let mut dup = v2.clone();
    dup["viewpoints"]["candidates"][4]["id"] = dup["viewpoints"]["candidates"][0]["id"].clone();
    assert!(
        scene_error(&dup).starts_with("viewpoints.candidates[4].id: duplicate id \"v000\" (first used by viewpoints.candidates[0])"),
        "{}",
        scene_error(&dup)
    );
}

#[test]
fn viewpoint_set_files_round_trip_exactly() {
    let set = ViewpointSet {
        camera: demo().camera,
        candidates: demo().candidates,
    };
    let text = set.to_json_string().unwrap();
    let back = ViewpointSet::from_json_str(&text).unwrap();
    assert_eq!(back, set);
    assert_eq!(back.to_json_string().unwrap(), text);
    // One candidate per line.
    assert_eq!(
        text.lines().filter(|l| l.contains("\"id\"")).count(),
        set.candidates.len()
    );
    // Version and shape errors.
    assert_eq!(
        ViewpointSet::from_json_str(r#"{"camera": {}}"#)
            .unwrap_err()
            .to_string(),
        "version: missing (this build reads viewpoint-set format version 1)"
    );
    assert_eq!(
        ViewpointSet::from_json_str("[1]").unwrap_err().to_string(),
        ".: invalid type: sequence, expected a viewpoint-set object"
    );
    let mut empty: Value = serde_json::from_str(&text).unwrap();
    empty["candidates"] = json!([]);
    assert_eq!(
        ViewpointSet::from_json_str(&empty.to_string())
            .unwrap_err()
            .to_string(),
        "candidates: empty: at least one candidate view is needed"
    );
}

#[test]
fn the_documented_viewpoint_set_example_looks_at_the_origin() {
    // docs/scene-format.md, "Viewpoint-set files": a camera 0.5 m along +x.
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/scene-format.md"
    ))
    .unwrap();
    let start = doc.find("## Viewpoint-set files").unwrap();
    let block = &doc[start..];
    let json = &block[block.find("```json\n").unwrap() + 8..];
    let json = &json[..json.find("```").unwrap()];
    let set = ViewpointSet::from_json_str(json).unwrap();
    let t = set.candidates[0].t_world_camera;
    let r = t.rotation_matrix();
    // OpenCV axes: z (viewing direction) towards the origin, y (image down) along world −z.
    let close =
        |a: nalgebra::Vector3<f64>, b: [f64; 3]| (a - nalgebra::Vector3::from(b)).norm() < 1e-12;
    assert!(close(r.column(2).into(), [-1.0, 0.0, 0.0]), "{r}");
    assert!(close(r.column(1).into(), [0.0, 0.0, -1.0]), "{r}");
    assert_eq!(t.translation().as_slice(), [0.5, 0.0, 0.0]);
}
