//! Scene format version 2's geometry (issue #11 item 4): `object.mesh` (file or inline),
//! `object.sample`, `occluders`, `visibility`; their errors, round trips, and the
//! occlusion they give the ranking.

use nbv::rank::RankOptions;
use nbv_scene::scene::{MeshSource, SamplingMethod, Scene, SceneOccluder};
use serde_json::{Value, json};

use crate::common::{TempDir, scene_error};

fn demo_v1() -> Value {
    serde_json::from_str(include_str!("../../../../examples/scenes/demo.json")).unwrap()
}

/// The outward cube [0, 20]³ (in the unit of `unit`), as a CAD export writes it.
fn cube(unit: &str) -> Value {
    json!({
        "vertices": [[0, 0, 0], [20, 0, 0], [20, 20, 0], [0, 20, 0],
                     [0, 0, 20], [20, 0, 20], [20, 20, 20], [0, 20, 20]],
        "triangles": [[0, 3, 2], [0, 2, 1], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
                      [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]],
        "unit": unit
    })
}

const CUBE_OBJ: &str = "v 0 0 0\nv 20 0 0\nv 20 20 0\nv 0 20 0\nv 0 0 20\nv 20 0 20\nv 20 20 20\nv 0 20 20\n\
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

/// The demo scene as version 2 with the object's points sampled from an inline cube in mm.
fn sampled() -> Value {
    let mut doc = demo_v1();
    doc["version"] = json!(2);
    let object = doc["object"].as_object_mut().unwrap();
    object.remove("points");
    object.remove("normals");
    object.insert("mesh".into(), cube("mm"));
    object.insert(
        "sample".into(),
        json!({"count": 60, "seed": 3, "method": "even"}),
    );
    doc
}

#[test]
fn an_inline_mesh_is_sampled_and_written_back_as_mesh_and_sample() {
    let scene = Scene::from_json_str(&sampled().to_string()).unwrap();
    let points = &scene.object.points_object;
    assert_eq!(points.len(), 60);
    // Millimetres became metres: every point is on the 2 cm cube's surface.
    for p in points {
        assert!(
            p.coords.min() >= -1e-12 && p.coords.max() <= 0.02 + 1e-12,
            "{p}"
        );
        let on_face = p
            .coords
            .iter()
            .any(|&x| x.abs() < 1e-12 || (x - 0.02).abs() < 1e-12);
        assert!(on_face, "{p}");
    }
    // Outward normals: from the cube's centre to the point.
    let normals = scene.object.normals_object.as_ref().unwrap();
    for (p, n) in points.iter().zip(normals) {
        assert!((n.norm() - 1.0).abs() < 1e-12);
        assert!(n.dot(&(p.coords - nalgebra::Vector3::repeat(0.01))) > 0.0);
    }
    let m = scene.object.mesh.as_ref().unwrap();
    assert_eq!(m.report().triangles, 12);
    assert_eq!(scene.object.sample.unwrap().method, SamplingMethod::Even);
    assert!(scene.self_occlusion());
    assert!(scene.warnings().is_empty());
    let text = scene.to_json_string().unwrap();
    assert!(text.starts_with("{\n  \"version\": 2,\n"));
    assert!(text.contains("\"triangles\""));
    assert!(
        !text.contains("\"points\""),
        "the sample spec stands for the points"
    );
    assert_eq!(Scene::from_json_str(&text).unwrap(), scene);
}

#[test]
fn a_mesh_file_resolves_against_the_scene_folder_and_is_written_as_its_path() {
    let dir = TempDir::new("mesh-path");
    std::fs::create_dir_all(dir.path().join("models")).unwrap();
    std::fs::write(dir.path().join("models/cube.obj"), CUBE_OBJ).unwrap();
    let mut doc = sampled();
    doc["object"]["mesh"] = json!({"path": "models/cube.obj", "unit": "mm"});
    let scene_path = dir.path().join("scene.json");
    std::fs::write(&scene_path, doc.to_string()).unwrap();
    let scene = Scene::from_path(&scene_path).unwrap();
    let m = scene.object.mesh.as_ref().unwrap();
    match &m.source {
        MeshSource::File { path, resolved } => {
            assert_eq!(path, "models/cube.obj");
            assert_eq!(resolved, &dir.path().join("models/cube.obj"));
        }
        other => panic!("{other:?}"),
    }
    // The OBJ's six quads are twelve triangles, as the inline cube's.
    assert_eq!(m.report().triangles, 12);
    let inline = Scene::from_json_str(&sampled().to_string()).unwrap();
    assert_eq!(scene.object.points_object, inline.object.points_object);
    let text = scene.to_json_string().unwrap();
    assert!(text.contains("\"path\": \"models/cube.obj\""), "{text}");
    assert!(!text.contains("\"triangles\""));
    std::fs::write(&scene_path, &text).unwrap();
    assert_eq!(Scene::from_path(&scene_path).unwrap(), scene);
    // A missing file names the path it resolved to.
    doc["object"]["mesh"]["path"] = json!("models/nope.ply");
    std::fs::write(&scene_path, doc.to_string()).unwrap();
    let missing = Scene::from_path(&scene_path).unwrap_err().to_string();
    let resolved = dir.path().join("models/nope.ply");
    assert_eq!(
        missing,
        format!(
            "object.mesh.path: {}: cannot read the file",
            resolved.display()
        )
    );
    // A scene given as text has no folder to resolve against.
    doc["object"]["mesh"]["path"] = json!("models/cube.obj");
    assert!(
        scene_error(&doc).starts_with("object.mesh.path: \"models/cube.obj\" is a file reference")
    );
}

#[test]
fn occluders_and_visibility_round_trip() {
    let mut doc = sampled();
    doc["occluders"] = json!([
        {"plane": {"point": [0, 0, -0.001], "normal": [0, 0, 2]}},
        {"mesh": cube("m"), "pose": {"translation": [1, 0, 0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}}
    ]);
    doc["visibility"] = json!({"self_occlusion": false});
    let scene = Scene::from_json_str(&doc.to_string()).unwrap();
    assert_eq!(scene.occluders.len(), 2);
    match &scene.occluders[0] {
        SceneOccluder::Plane(plane) => assert_eq!(plane.normal().z, 1.0),
        other => panic!("{other:?}"),
    }
    match &scene.occluders[1] {
        SceneOccluder::Mesh {
            mesh,
            t_world_occluder,
        } => {
            assert_eq!(mesh.report().triangles, 12);
            assert_eq!(t_world_occluder.translation().x, 1.0);
        }
        other => panic!("{other:?}"),
    }
    assert!(!scene.self_occlusion());
    assert!(scene.occlusion_scene().is_some());
    let text = scene.to_json_string().unwrap();
    assert!(text.contains("\"self_occlusion\": false"));
    assert_eq!(Scene::from_json_str(&text).unwrap(), scene);
}

#[test]
fn a_table_under_the_object_hides_it_from_below() {
    // The demo's points with a table through the object's centre.
    let mut doc = demo_v1();
    doc["version"] = json!(2);
    doc["occluders"] = json!([{"plane": {"point": [0, 0, 0], "normal": [0, 0, 1]}}]);
    let scene = Scene::from_json_str(&doc.to_string()).unwrap();
    assert!(!scene.self_occlusion(), "no mesh, no self-occlusion");
    let plain = Scene::from_json_str(&demo_v1().to_string()).unwrap();
    let ranking = scene
        .to_problem()
        .unwrap()
        .rank(&RankOptions::default())
        .unwrap();
    let before = plain
        .to_problem()
        .unwrap()
        .rank(&RankOptions::default())
        .unwrap();
    let mut hidden_total = 0;
    for view in &ranking.views {
        let old = before.views.iter().find(|v| v.id == view.id).unwrap();
        // Occlusion only removes points: what is seen or hidden was seen before.
        assert_eq!(view.seen + view.hidden, old.seen, "{}", view.id);
        assert!(view.gain_nats <= old.gain_nats + 1e-12);
        if view.t_world_camera.translation().z < 0.0 {
            assert_eq!(view.seen, 0, "{} is under the table", view.id);
        }
        hidden_total += view.hidden;
    }
    assert!(hidden_total > 0);
    assert!(before.views.iter().all(|v| v.hidden == 0));
}

#[test]
fn the_object_mesh_hides_the_far_side_of_sampled_points() {
    // Area-sampled points with normals on a cube: the facing test already removes the
    // far faces, so self-occlusion hides little, but nothing seen is ever behind the cube.
    let mut doc = sampled();
    doc["object"]["sample"] = json!({"count": 300, "seed": 1, "method": "area"});
    let scene = Scene::from_json_str(&doc.to_string()).unwrap();
    let ranking = scene
        .to_problem()
        .unwrap()
        .rank(&RankOptions::default())
        .unwrap();
    doc["visibility"] = json!({"self_occlusion": false});
    let off = Scene::from_json_str(&doc.to_string()).unwrap();
    assert!(off.occlusion_scene().is_none());
    let facing = off
        .to_problem()
        .unwrap()
        .rank(&RankOptions::default())
        .unwrap();
    for view in &ranking.views {
        let old = facing.views.iter().find(|v| v.id == view.id).unwrap();
        assert_eq!(view.seen + view.hidden, old.seen);
    }
}

#[test]
fn a_suspicious_mesh_size_is_a_warning() {
    // 20 units read as metres: a 35 m diagonal, most likely millimetres.
    let mut doc = sampled();
    doc["object"]["mesh"]["unit"] = json!("m");
    let scene = Scene::from_json_str(&doc.to_string()).unwrap();
    let warnings = scene.warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].starts_with("object.mesh: the mesh's bounding-box diagonal is 34.64"),
        "{}",
        warnings[0]
    );
    assert!(warnings[0].ends_with("unit m: is the unit right?"));
}

#[test]
fn every_malformed_geometry_field_is_named() {
    let v1_with = |name: &str, value: Value| {
        let mut doc = demo_v1();
        if let Some(field) = name.strip_prefix("object.") {
            doc["object"][field] = value;
        } else {
            doc[name] = value;
        }
        doc
    };
    for name in ["object.mesh", "object.sample", "occluders", "visibility"] {
        let value = match name {
            "object.mesh" => cube("mm"),
            "object.sample" => json!({"count": 3}),
            "occluders" => json!([]),
            _ => json!({"self_occlusion": true}),
        };
        assert_eq!(
            scene_error(&v1_with(name, value)),
            format!("{name}: needs scene format version 2 (this file says version 1)")
        );
    }
    let edit = |f: &dyn Fn(&mut Value)| {
        let mut doc = sampled();
        f(&mut doc);
        scene_error(&doc)
    };
    let cases: Vec<(String, &str)> = vec![
        (
            edit(&|d| d["object"]["points"] = json!([[0, 0, 0]])),
            "object.sample: give either `points` or `sample`, not both",
        ),
        (
            edit(&|d| {
                d["object"].as_object_mut().unwrap().remove("mesh");
            }),
            "object.sample: needs `object.mesh` to sample the points from",
        ),
        (
            edit(&|d| {
                d["object"].as_object_mut().unwrap().remove("sample");
            }),
            "object: missing field `points` (with `mesh`, give `points` or `sample`)",
        ),
        (
            edit(&|d| d["object"]["sample"]["count"] = json!(0)),
            "object.sample.count: at least one model point is needed, got 0",
        ),
        (
            edit(&|d| d["object"]["sample"]["count"] = json!(2_000_000)),
            "object.sample.count: 2000000 points is more than the 1000000 this build samples",
        ),
        (
            edit(&|d| d["object"]["normals"] = json!([[0, 0, 1]])),
            "object.normals: sampled points bring their own outward normals: give `normals` only with `points`",
        ),
        (
            edit(&|d| d["object"]["mesh"]["path"] = json!("cube.ply")),
            "object.mesh: give either `path` or `vertices` and `triangles`, not both",
        ),
        (
            edit(&|d| {
                d["object"]["mesh"]
                    .as_object_mut()
                    .unwrap()
                    .remove("triangles");
            }),
            "object.mesh: missing field `triangles`",
        ),
        (
            edit(&|d| {
                let m = d["object"]["mesh"].as_object_mut().unwrap();
                m.remove("triangles");
                m.remove("vertices");
            }),
            "object.mesh: missing field `path` (or `vertices` and `triangles`)",
        ),
        (
            edit(&|d| d["object"]["mesh"]["triangles"][3] = json!([4, 6, 8])),
            "object.mesh: triangle 3: vertex index 8 out of range (8 vertices)",
        ),
        (
            edit(&|d| {
                d["occluders"] = json!([{"plane": {"point": [0, 0, 0], "normal": [0, 0, 0]}}])
            }),
            "occluders[0].plane.normal: zero-length normal (norm 0e0): give the direction towards the free side",
        ),
        (
            edit(&|d| d["occluders"] = json!([{"mesh": cube("mm")}])),
            "occluders[0]: missing field `pose` (T_world_occluder of the mesh)",
        ),
        (
            edit(&|d| {
                d["occluders"] = json!([{"mesh": cube("mm"), "plane": {"point": [0, 0, 0], "normal": [0, 0, 1]}}])
            }),
            "occluders[0]: give either `mesh` or `plane`, not both",
        ),
        (
            edit(&|d| {
                d["occluders"] = json!([{"plane": {"point": [0, 0, 0], "normal": [0, 0, 1]},
                    "pose": {"translation": [0, 0, 0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}}])
            }),
            "occluders[0].pose: a plane is given in world coordinates and takes no pose",
        ),
        (
            edit(&|d| d["occluders"] = json!([{}])),
            "occluders[0]: missing field `mesh` (or `plane`)",
        ),
        (
            edit(&|d| d["occluders"] = json!([[1, 2]])),
            "occluders[0]: invalid type: sequence, expected an object with named fields",
        ),
        (
            edit(&|d| {
                d["occluders"] = json!([{"mesh": cube("mm"),
                    "pose": {"translation": [0, 0, 0], "quaternion": {"w": 2, "x": 0, "y": 0, "z": 0}}}])
            }),
            "occluders[0].pose.quaternion: ",
        ),
        (
            edit(
                &|d| d["occluders"] = json!([{"mesh": {"unit": "mm", "vertices": [[0, 0, 0]], "triangles": [[0, 0, 0]]}, "pose": {"translation": [0, 0, 0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}}]),
            ),
            "occluders[0].mesh: the mesh has no triangles (1 degenerate ones dropped)",
        ),
    ];
    for (got, want) in &cases {
        assert!(got.starts_with(want), "got {got:?}\nwant {want:?}");
    }
    // serde's own errors keep their paths.
    let prefixed = [
        (
            edit(&|d| d["object"]["mesh"]["unit"] = json!("cm")),
            "object.mesh.unit: unknown variant `cm`",
        ),
        (
            edit(&|d| d["object"]["sample"]["method"] = json!("grid")),
            "object.sample.method: unknown variant `grid`",
        ),
        (
            edit(&|d| d["object"]["mesh"]["triangles"][0][1] = json!(-1)),
            "object.mesh.triangles[0][1]: invalid value: integer `-1`",
        ),
        (
            edit(&|d| d["visibility"] = json!({"self_occlusion": 1})),
            "visibility.self_occlusion: invalid type: integer `1`, expected a boolean",
        ),
        (
            edit(&|d| d["object"]["mesh"]["colour"] = json!("red")),
            "object.mesh.colour: unknown field `colour`",
        ),
        (
            edit(&|d| d["occluders"] = json!([{"plane": {"point": [0, 0, 0]}}])),
            "occluders[0].plane: missing field `normal`",
        ),
    ];
    for (got, want) in &prefixed {
        assert!(got.starts_with(want), "got {got:?}\nwant {want:?}");
    }
}

#[test]
fn the_loop_scene_plans_and_measures_with_the_scene_occlusion() {
    let mut doc = demo_v1();
    doc["version"] = json!(2);
    doc["occluders"] = json!([{"plane": {"point": [0, 0, 0], "normal": [0, 0, 1]}}]);
    let scene = Scene::from_json_str(&doc.to_string()).unwrap();
    let loop_scene = scene.to_loop_scene().unwrap();
    assert!(loop_scene.occlusion.is_some());
    assert!(loop_scene.scorer().unwrap().occlusion().is_some());
    let plain = Scene::from_json_str(&demo_v1().to_string()).unwrap();
    assert!(plain.to_loop_scene().unwrap().occlusion.is_none());
    // The sensor at the prior mean: a view from below the table measures nothing, and a
    // view from above measures no point under it.
    let truth = *loop_scene.prior.mean();
    let mut sensor = nbv_active::sensor::SimulatedSensor::new(
        &loop_scene.camera,
        &loop_scene.points,
        truth,
        0.0,
        1,
    )
    .with_occlusion(loop_scene.occlusion.clone());
    let mut measured = 0;
    for view in &loop_scene.candidates {
        let z = nbv_active::sensor::Sensor::observe(&mut sensor, view).unwrap();
        if view.t_world_camera.translation().z < 0.0 {
            assert!(z.is_empty(), "{}", view.id);
        }
        for m in &z {
            let p = truth.transform_point(&loop_scene.points.point(m.point_index).unwrap());
            assert!(
                p.z >= -1e-9,
                "{}: point {} is under the table",
                view.id,
                m.point_index
            );
        }
        measured += z.len();
    }
    assert!(measured > 0);
}
