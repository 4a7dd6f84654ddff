//! BOP's `models_info.json` symmetries (issue #13 item 1), on the hand-written fixture
//! `tests/fixtures/bop/models/models_info.json` (its README says what each object is).

use approx::assert_relative_eq;
use nalgebra::{Point3, Vector3};
use nbv_scene::formats::bop::{models_info_symmetries, read_models_info};

fn fixture_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/bop/models/models_info.json")
}

#[test]
fn the_fixture_reads_in_metres() {
    let text = std::fs::read_to_string(fixture_path()).unwrap();
    let info = read_models_info(&text).unwrap();
    assert_eq!(info.keys().copied().collect::<Vec<_>>(), [1, 2, 3, 4]);
    // 1: the can, axis z through the origin; diameter 63.5151 mm.
    assert_relative_eq!(
        info[&1].diameter_m.unwrap(),
        0.0635151,
        max_relative = 1e-15
    );
    let can = &info[&1].symmetries;
    assert_eq!(can.continuous().len(), 1);
    assert_eq!(can.continuous()[0].axis_object().into_inner(), Vector3::z());
    assert!(can.discrete().is_empty());
    // 2: two half turns; the second moves the origin 5 mm = 0.005 m along z.
    let flips = info[&2].symmetries.discrete();
    assert_eq!(flips.len(), 2);
    let p = flips[1].transform_point(&Point3::new(0.01, 0.02, 0.03));
    assert_relative_eq!(
        p.coords,
        Vector3::new(0.01, -0.02, 0.005 - 0.03),
        epsilon = 1e-15
    );
    // 3: the axis 4 mm above the origin, the flip 8 mm: (0, 0, 0.01) → (0, 0, -0.002).
    let sym3 = &info[&3].symmetries;
    assert_relative_eq!(
        sym3.continuous()[0].offset_object().z,
        0.004,
        epsilon = 1e-18
    );
    let q = sym3.discrete()[0].transform_point(&Point3::new(0.0, 0.0, 0.01));
    assert_relative_eq!(q.coords, Vector3::new(0.0, 0.0, -0.002), epsilon = 1e-15);
    // The flip maps the axis onto itself: the axis point stays on the axis.
    let o = sym3.discrete()[0].transform_point(&Point3::new(0.0, 0.0, 0.004));
    assert_relative_eq!(o.coords, Vector3::new(0.0, 0.0, 0.004), epsilon = 1e-15);
    // 4: no symmetry fields, no symmetries.
    assert!(info[&4].symmetries.is_empty());
    // The importer's entry point (issue #12 will call it per placed object).
    assert_eq!(models_info_symmetries(&fixture_path(), 3).unwrap(), *sym3);
}

#[test]
fn bad_entries_name_the_field() {
    let cases = [
        (
            r#"{"1": {"symmetries_continuous": [{"axis": [0, 0, 0], "offset": [0, 0, 0]}]}}"#,
            "\"1\".symmetries_continuous[0].axis: is zero (a rotation axis needs a direction)",
        ),
        (
            r#"{"2": {"symmetries_discrete": [[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]]}}"#,
            "\"2\".symmetries_discrete[0]: expected 16 numbers (a row-major 4x4 matrix), found 12",
        ),
        (
            r#"{"2": {"symmetries_discrete": [[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0.5, 1]]}}"#,
            "\"2\".symmetries_discrete[0][3][2]: not a rigid transform: the bottom row must be [0, 0, 0, 1] (to 1e-6), got 0.5 here",
        ),
        (
            r#"{"x": {}}"#,
            "\"x\": not an object id (BOP keys models by their integer id)",
        ),
        (
            r#"{"5": {"symmetries_continuous": [{"axis": [0, 0, 1], "offset": [0, 0, 0]}, {"axis": [0, 0, 1], "offset": [10, 0, 0]}]}}"#,
            "\"5\".symmetries_continuous[1]: its axis neither coincides",
        ),
    ];
    for (json, want) in cases {
        let got = read_models_info(json).unwrap_err().to_string();
        assert!(got.starts_with(want), "{got}");
    }
    // A rotation block off by more than 1e-6 (a scaled axis).
    let sheared = r#"{"2": {"symmetries_discrete": [[1.00001, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]]}}"#;
    let got = read_models_info(sheared).unwrap_err().to_string();
    assert!(
        got.starts_with("\"2\".symmetries_discrete[0]: not a rigid transform: "),
        "{got}"
    );
    let err = models_info_symmetries(&fixture_path(), 9)
        .unwrap_err()
        .to_string();
    assert!(
        err.ends_with("models_info.json: no entry for object id 9"),
        "{err}"
    );
}

// ---- The scene importer (issue #12) on the fixture written by
// scripts/reference/bop_fixture.py (tests/fixtures/bop/README.md gives every number).

mod scene_import {
    use std::path::{Path, PathBuf};

    use approx::assert_relative_eq;
    use nalgebra::Vector3;
    use nbv_scene::assemble::{ModelSampling, SamplingMethod};
    use nbv_scene::formats::bop::{
        BopCovariance, BopImport, BopWorldFrame, import_scene, read_scene_camera,
        scene_camera_to_json_string, scene_camera_to_viewpoint_set,
    };
    use nbv_scene::formats::ros::PriorStd;
    use nbv_scene::viewpoint_set::ViewpointSet;
    use pose_belief::Se3;

    use crate::common::TempDir;

    fn dataset() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bop")
    }

    fn prior() -> BopCovariance {
        BopCovariance::PriorStd(PriorStd {
            translation_m: 0.005,
            rotation_rad: 2f64.to_radians(),
        })
    }

    fn args(root: &Path, scene_id: u32, image_id: u32, obj_id: u32) -> BopImport {
        BopImport {
            dataset: root.to_path_buf(),
            split: "test".into(),
            camera_type: None,
            scene_id,
            image_id,
            obj_id,
            estimate: None,
            hypotheses: false,
            covariance: prior(),
            sampling: ModelSampling {
                count: 200,
                seed: 0,
                method: SamplingMethod::Even,
            },
            pixel_sigma_px: 1.0,
        }
    }

    /// A camera 1 m along +x looking at the origin, image y towards world −z, in BOP's
    /// world → camera convention: rows of cam_R_w2c are the camera axes in world
    /// coordinates, x_c = world y, y_c = −world z, z_c = −world x, and
    /// cam_t_w2c = −R c = (0, 0, 1000) mm.
    #[test]
    fn a_camera_one_metre_along_x_reads_by_hand() {
        let text = r#"{"7": {"cam_K": [600, 0, 320.5, 0, 610, 240, 0, 0, 1], "depth_scale": 1.0,
                              "cam_R_w2c": [0, 1, 0, 0, 0, -1, -1, 0, 0], "cam_t_w2c": [0, 0, 1000]}}"#;
        let set =
            scene_camera_to_viewpoint_set(text, "scene_camera.json", (640, 480), 1.0).unwrap();
        assert_eq!(set.candidates[0].id, "000007");
        let t_world_camera = set.candidates[0].t_world_camera;
        assert_relative_eq!(*t_world_camera.translation(), Vector3::x(), epsilon = 1e-15);
        let r = t_world_camera.rotation_matrix();
        assert_relative_eq!(r * Vector3::z(), -Vector3::x(), epsilon = 1e-15); // looks at the origin
        assert_relative_eq!(r * Vector3::y(), -Vector3::z(), epsilon = 1e-15); // image down = world down
        // cam_K's principal point is read unchanged: BOP puts pixel centres at integers.
        let k = set.camera.model.intrinsics();
        assert_eq!(
            (k.fx(), k.fy(), k.cx(), k.cy()),
            (600.0, 610.0, 320.5, 240.0)
        );
    }

    /// BOP's files carry float32 precision: a rotation 5e-7 from orthonormal is accepted and
    /// re-orthonormalised; one 2e-6 off (beyond `FILE_ROTATION_MATRIX_TOLERANCE`) is not.
    #[test]
    fn rotations_within_bops_precision_are_re_orthonormalised() {
        let gt = |e: f64| {
            format!(
                r#"{{"0": [{{"obj_id": 1, "cam_R_m2c": [1, {e}, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": [0, 0, 500]}}]}}"#
            )
        };
        let read = nbv_scene::formats::bop::read_scene_gt(&gt(5e-7), "scene_gt.json").unwrap();
        let r = read[&0][0].t_camera_object.rotation_matrix();
        assert_relative_eq!(
            r.transpose() * r,
            nalgebra::Matrix3::identity(),
            epsilon = 1e-15
        );
        assert_relative_eq!(r[(0, 1)], 2.5e-7, epsilon = 1e-12); // halfway: the nearest rotation
        let err = nbv_scene::formats::bop::read_scene_gt(&gt(2e-6), "scene_gt.json")
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("scene_gt.json: \"0\"[0].cam_R_m2c: matrix is not a rotation"),
            "{err}"
        );
    }

    /// `--hypotheses`: both estimates of (1, 0, 2) in the fixture's results file, weighted
    /// by score (0.9 and 0.4 of 1.3), the better one first and as the scene's belief; the
    /// other is the ground truth's rotation moved 40 mm along camera x (world +y).
    #[test]
    fn every_estimate_becomes_a_hypothesis_weighted_by_score() {
        let root = dataset();
        let mut a = args(&root, 1, 0, 2);
        a.estimate = Some(root.join("results/fixture_bop-test.csv"));
        let best = import_scene(&a).unwrap();
        a.hypotheses = true;
        let imported = import_scene(&a).unwrap();
        assert_eq!(imported.estimate_score, Some(0.9));
        let scene = &imported.scene;
        let set = scene.object.hypotheses.as_ref().unwrap().hypotheses();
        assert_eq!(set.len(), 2);
        assert_relative_eq!(set[0].weight, 0.9 / 1.3, epsilon = 1e-15);
        assert_relative_eq!(set[1].weight, 0.4 / 1.3, epsilon = 1e-15);
        assert_eq!(set[0].belief, best.scene.object.belief);
        assert_eq!(scene.object.belief, set[0].belief);
        let other = set[1].belief.mean();
        assert_relative_eq!(
            *other.translation(),
            Vector3::new(0.15, 0.04, 0.0),
            epsilon = 1e-9
        );
        let r_gt =
            nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
        assert_relative_eq!(other.rotation_matrix(), *r_gt.matrix(), epsilon = 1e-6);
        assert!(
            imported
                .notes
                .iter()
                .any(|n| n.contains("2 estimates as competing hypotheses"))
        );
        // It is written as a version 2 scene and reads back (the quaternions to their
        // last bit: the file's quaternion is renormalised on reading).
        let again =
            nbv_scene::scene::Scene::from_json_str(&scene.to_json_string().unwrap()).unwrap();
        let back = again.object.hypotheses.as_ref().unwrap().hypotheses();
        assert_eq!(back.len(), 2);
        for (a, b) in back.iter().zip(set) {
            assert_eq!(a.weight, b.weight);
            let d = b.belief.mean().inverse().compose(a.belief.mean()).log();
            assert!(d.norm() < 1e-15, "{d}");
        }
        // Hypotheses need a results file.
        let mut no_file = args(&root, 1, 0, 2);
        no_file.hypotheses = true;
        let err = import_scene(&no_file).unwrap_err().to_string();
        assert!(err.contains("hypotheses"), "{err}");
    }

    #[test]
    fn scene_1_imports_in_bop_world_frame_with_the_best_estimate() {
        let root = dataset();
        let mut a = args(&root, 1, 0, 2);
        a.estimate = Some(root.join("results/fixture_bop-test.csv"));
        let imported = import_scene(&a).unwrap();
        assert_eq!(imported.world_frame, BopWorldFrame::SceneCamera);
        assert_eq!(imported.estimate_score, Some(0.9));
        let scene = &imported.scene;
        let ids: Vec<&str> = scene.candidates.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(ids, ["000001", "000002", "000003"]);
        // Image 0 is the current view, 700 mm along +x; image 2 is 700 mm along −y.
        let current = scene.current_view.unwrap();
        assert_relative_eq!(
            *current.translation(),
            Vector3::new(0.7, 0.0, 0.0),
            epsilon = 1e-12
        );
        assert_relative_eq!(
            *scene.candidates[1].t_world_camera.translation(),
            Vector3::new(0.0, -0.7, 0.0),
            epsilon = 1e-9
        );
        // Object 2 is at (150, 0, 0) mm, turned 90° about z; the score-0.9 estimate moves it
        // 5 mm along camera x (world +y for image 0) and turns it 0.1 rad about camera z
        // (world −x).
        let mean = scene.object.belief.mean();
        assert_relative_eq!(
            *mean.translation(),
            Vector3::new(0.15, 0.005, 0.0),
            epsilon = 1e-9
        );
        let r_gt =
            nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
        let turn = nalgebra::Rotation3::from_matrix_unchecked(
            mean.rotation_matrix() * r_gt.matrix().transpose(),
        );
        let (axis, angle) = turn.axis_angle().unwrap();
        assert_relative_eq!(angle, 0.1, epsilon = 1e-6);
        assert_relative_eq!(axis.into_inner(), -Vector3::x(), epsilon = 1e-6);
        // Camera from cam_K and camera.json; covariance from the prior (5 mm, 2°).
        let k = scene.camera.model.intrinsics();
        assert_eq!(
            (k.fx(), k.cx(), k.cy(), k.width(), k.height()),
            (600.0, 320.0, 240.0, 640, 480)
        );
        assert_relative_eq!(
            scene.object.belief.covariance()[(0, 0)],
            25e-6,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            scene.object.belief.covariance()[(5, 5)],
            2f64.to_radians().powi(2),
            max_relative = 1e-12
        );
        // Model in mm from obj_000002.ply, its symmetries from models_info.json.
        assert_eq!(scene.object.symmetries.discrete().len(), 2);
        assert_eq!(scene.object.points_object.len(), 200);
        let mesh = scene.object.mesh.as_ref().unwrap();
        assert_eq!(mesh.unit, mesh::Unit::Millimetre);
        let bb = mesh.mesh().bounding_box();
        assert_relative_eq!(
            bb.diagonal(),
            (0.06f64.powi(2) + 0.04f64.powi(2) + 0.025f64.powi(2)).sqrt(),
            max_relative = 1e-6
        );
        assert!(imported.notes.is_empty(), "{:?}", imported.notes);
    }

    /// Without cam_R_w2c the object's ground truth places the cameras; object 1 sits at the
    /// world origin unrotated in the fixture, so scene 2 (no cam_R_w2c) gives the same
    /// poses as scene 1 (with them), to BOP's 7 digits.
    #[test]
    fn scene_2_takes_the_object_frame_as_world() {
        let root = dataset();
        let via_gt = import_scene(&args(&root, 2, 1, 1)).unwrap();
        let via_world = import_scene(&args(&root, 1, 1, 1)).unwrap();
        assert_eq!(via_gt.world_frame, BopWorldFrame::ObjectGroundTruth);
        assert_eq!(via_gt.estimate_score, None);
        let (a, b) = (&via_gt.scene, &via_world.scene);
        assert_relative_eq!(
            a.object.belief.mean().log(),
            Se3::identity().log(),
            epsilon = 1e-7
        );
        assert_relative_eq!(
            b.object.belief.mean().log(),
            Se3::identity().log(),
            epsilon = 1e-6
        );
        for (x, y) in a.candidates.iter().zip(&b.candidates) {
            assert_eq!(x.id, y.id);
            assert_relative_eq!(
                x.t_world_camera.compose(&y.t_world_camera.inverse()).log(),
                Se3::identity().log(),
                epsilon = 1e-6
            );
        }
        // Object 1 is the can: its continuous axis comes along.
        assert_eq!(a.object.symmetries.continuous().len(), 1);
    }

    #[test]
    fn laplace_prior_is_the_adapters_covariance_at_the_current_view() {
        let root = dataset();
        let mut a = args(&root, 1, 0, 2);
        a.covariance = BopCovariance::Laplace;
        let scene = import_scene(&a).unwrap().scene;
        let points = camera::ObjectPoints::try_new(
            &scene.object.points_object,
            scene.object.normals_object.as_deref(),
        )
        .unwrap();
        let want = nbv_active::estimate::laplace_belief(
            &scene.camera.model,
            &scene.current_view.unwrap(),
            scene.object.belief.mean(),
            &points,
            1.0,
        )
        .unwrap();
        assert_eq!(scene.object.belief.covariance(), want.covariance());
    }

    #[test]
    fn export_then_read_gives_the_views_back() {
        let root = dataset();
        let scene = import_scene(&args(&root, 1, 0, 2)).unwrap().scene;
        let set = ViewpointSet {
            camera: scene.camera,
            candidates: scene.candidates.clone(),
        };
        let (text, renumbered) = scene_camera_to_json_string(&set).unwrap();
        assert!(!renumbered);
        assert!(
            text.starts_with("{\n  \"1\": {\"cam_K\": [600.0, 0.0, 320.0, "),
            "{text}"
        );
        let back =
            scene_camera_to_viewpoint_set(&text, "scene_camera.json", (640, 480), 1.0).unwrap();
        assert_eq!(back.camera, set.camera);
        for (x, y) in back.candidates.iter().zip(&set.candidates) {
            assert_eq!(x.id, y.id);
            assert_relative_eq!(
                *x.t_world_camera.translation(),
                *y.t_world_camera.translation(),
                epsilon = 1e-15
            );
            assert_relative_eq!(
                x.t_world_camera.rotation_matrix(),
                y.t_world_camera.rotation_matrix(),
                epsilon = 1e-15
            );
        }
        // And the fixture's own scene_camera.json survives a read and a write.
        let fixture = std::fs::read_to_string(root.join("test/000001/scene_camera.json")).unwrap();
        let set =
            scene_camera_to_viewpoint_set(&fixture, "scene_camera.json", (640, 480), 1.0).unwrap();
        let (text, _) = scene_camera_to_json_string(&set).unwrap();
        let (a, b) = (
            read_scene_camera(&fixture, "a").unwrap(),
            read_scene_camera(&text, "b").unwrap(),
        );
        for (id, x) in &a {
            let y = &b[id];
            assert_eq!(x.cam_k, y.cam_k);
            assert_relative_eq!(
                x.t_camera_world.unwrap().to_homogeneous(),
                y.t_camera_world.unwrap().to_homogeneous(),
                epsilon = 1e-12
            );
        }
        // Ids that are not whole numbers are numbered 0, 1, 2, ...
        let mut named = set.clone();
        named.candidates[0].id = "left".into();
        let (text, renumbered) = scene_camera_to_json_string(&named).unwrap();
        assert!(renumbered);
        assert_eq!(
            read_scene_camera(&text, "x")
                .unwrap()
                .keys()
                .copied()
                .collect::<Vec<_>>(),
            [0, 1, 2, 3]
        );
    }

    /// A copy of the fixture in a scratch folder, for breaking one file.
    fn copy_fixture(tag: &str) -> TempDir {
        let dir = TempDir::new(tag);
        for rel in [
            "camera.json",
            "models/models_info.json",
            "models/obj_000001.ply",
            "models/obj_000002.ply",
            "test/000001/scene_camera.json",
            "test/000001/scene_gt.json",
            "results/fixture_bop-test.csv",
        ] {
            let to = dir.path().join(rel);
            std::fs::create_dir_all(to.parent().unwrap()).unwrap();
            std::fs::copy(dataset().join(rel), to).unwrap();
        }
        dir
    }

    fn edit(dir: &TempDir, rel: &str, from: &str, to: &str) -> String {
        let path = dir.path().join(rel);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(from), "{from:?} not in {rel}");
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        path.display().to_string()
    }

    fn error(a: &BopImport) -> String {
        import_scene(a).unwrap_err().to_string()
    }

    #[test]
    fn bad_input_names_the_file_and_key() {
        // Wrong-length matrix in the ground truth of image 3, instance 1.
        let d = copy_fixture("bop-bad-gt");
        let gt = edit(
            &d,
            "test/000001/scene_gt.json",
            r#"[-0.7071068, 0.7071068, 0.0, 0.6123724, 0.6123724, -0.5, -0.3535534, -0.3535534, -0.8660254]"#,
            r#"[-0.7071068, 0.7071068, 0.0, 0.6123724, 0.6123724, -0.5, -0.3535534, -0.3535534]"#,
        );
        assert_eq!(
            error(&args(d.path(), 1, 0, 2)),
            format!("{gt}: \"3\"[1].cam_R_m2c: expected 9 numbers, got 8")
        );

        // A rotation 1e-3 from orthonormal (BOP's float precision is 1e-7).
        let d = copy_fixture("bop-bad-rot");
        let cams = edit(
            &d,
            "test/000001/scene_camera.json",
            "\"cam_R_w2c\": [-0.8660254, 0.5,",
            "\"cam_R_w2c\": [-0.8670254, 0.5,",
        );
        let e = error(&args(d.path(), 1, 0, 2));
        assert!(
            e.starts_with(&format!(
                "{cams}: \"1\".cam_R_w2c: matrix is not a rotation"
            )),
            "{e}"
        );

        // A missing key.
        let d = copy_fixture("bop-no-k");
        let cams = edit(
            &d,
            "test/000001/scene_camera.json",
            "\"cam_K\": [600.0, 0.0, 320.0, 0.0, 600.0, 240.0, 0.0, 0.0, 1.0], \"cam_R_w2c\": [-0.8660254",
            "\"cam_R_w2c\": [-0.8660254",
        );
        assert_eq!(
            error(&args(d.path(), 1, 0, 2)),
            format!("{cams}: \"1\".cam_K: missing key")
        );

        // Unknown image and object ids, a missing file.
        let d = copy_fixture("bop-ids");
        let cams = d
            .path()
            .join("test/000001/scene_camera.json")
            .display()
            .to_string();
        assert_eq!(
            error(&args(d.path(), 1, 9, 2)),
            format!("{cams}: no image 9 (images: 0, 1, 2, 3)")
        );
        let info = d
            .path()
            .join("models/models_info.json")
            .display()
            .to_string();
        assert_eq!(
            error(&args(d.path(), 1, 0, 7)),
            format!("{info}: no entry for object id 7")
        );
        let mut with_estimate = args(d.path(), 1, 2, 1);
        with_estimate.estimate = Some(d.path().join("results/fixture_bop-test.csv"));
        assert_eq!(
            error(&with_estimate),
            format!(
                "{}: no estimate for scene 1, image 2, object 1",
                d.path().join("results/fixture_bop-test.csv").display()
            )
        );
        std::fs::remove_file(d.path().join("models/obj_000001.ply")).unwrap();
        let ply = d.path().join("models/obj_000001.ply").display().to_string();
        assert_eq!(
            error(&args(d.path(), 1, 0, 1)),
            format!("{ply}: no model for object 1 (cannot read the file)")
        );
        edit(&d, "models/models_info.json", "\"2\": {", "\"12\": {");
        assert_eq!(
            error(&args(d.path(), 1, 0, 2)),
            format!("{info}: no entry for object id 2")
        );
        let d = copy_fixture("bop-missing");
        let e = error(&args(d.path(), 3, 0, 2));
        let missing = d
            .path()
            .join("test/000003/scene_camera.json")
            .display()
            .to_string();
        assert!(
            e.starts_with(&format!("{missing}: cannot read the file: ")),
            "{e}"
        );

        // A multi-sensor dataset: camera_TYPE.json and no camera.json.
        let d = copy_fixture("bop-camtype");
        std::fs::rename(
            d.path().join("camera.json"),
            d.path().join("camera_photoneo.json"),
        )
        .unwrap();
        let e = error(&args(d.path(), 1, 0, 2));
        assert!(
            e.ends_with("(the dataset has cameras photoneo: choose one with --camera-type)"),
            "{e}"
        );
        let mut typed = args(d.path(), 1, 0, 2);
        typed.camera_type = Some("photoneo".into());
        for f in ["scene_camera", "scene_gt"] {
            let dir = d.path().join("test/000001");
            std::fs::rename(
                dir.join(format!("{f}.json")),
                dir.join(format!("{f}_photoneo.json")),
            )
            .unwrap();
        }
        assert_eq!(import_scene(&typed).unwrap().scene.candidates.len(), 3);

        // A results line with a short R.
        let d = copy_fixture("bop-bad-csv");
        let csv = edit(
            &d,
            "results/fixture_bop-test.csv",
            "1,0,1,0.7,0.0 1.0 0.0 0.0 0.0 -1.0 -1.0 0.0 0.0,",
            "1,0,1,0.7,0.0 1.0 0.0 0.0 0.0 -1.0 -1.0 0.0,",
        );
        let mut a = args(d.path(), 1, 0, 1);
        a.estimate = Some(d.path().join("results/fixture_bop-test.csv"));
        assert_eq!(error(&a), format!("{csv}:4: R: expected 9 numbers, got 8"));
    }
}
