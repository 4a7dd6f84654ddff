//! Writing scenes and reading them back; generated scenes.

// Helpers outside #[test] functions may panic too: this is test code.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use approx::assert_relative_eq;
use nbv::viewpoints::Coverage;
use nbv_scene::generate::{GenerateOptions, Shape, generate_scene};
use nbv_scene::scene::Scene;

fn assert_scenes_close(a: &Scene, b: &Scene) {
    assert_eq!(a.camera, b.camera);
    assert_eq!(a.candidates.len(), b.candidates.len());
    for (x, y) in a.candidates.iter().zip(&b.candidates) {
        assert_eq!(x.id, y.id);
        assert_relative_eq!(
            x.t_world_camera.translation().as_slice(),
            y.t_world_camera.translation().as_slice(),
            epsilon = 1e-15
        );
        assert_relative_eq!(
            x.t_world_camera.rotation_matrix().as_slice(),
            y.t_world_camera.rotation_matrix().as_slice(),
            epsilon = 1e-15
        );
    }
    assert_relative_eq!(
        a.object.belief.covariance().as_slice(),
        b.object.belief.covariance().as_slice(),
        max_relative = 1e-15
    );
    assert_eq!(a.object.points_object.len(), b.object.points_object.len());
    for (p, q) in a.object.points_object.iter().zip(&b.object.points_object) {
        assert_relative_eq!(p.coords.as_slice(), q.coords.as_slice(), epsilon = 1e-15);
    }
    assert_eq!(
        a.object.normals_object.is_some(),
        b.object.normals_object.is_some()
    );
    assert_eq!(a.current_view.is_some(), b.current_view.is_some());
    assert_eq!(a.lambda, b.lambda);
    assert_eq!(a.cost, b.cost);
}

#[test]
fn generated_scenes_round_trip() {
    for shape in [Shape::Box, Shape::Cylinder, Shape::Sphere] {
        let options = GenerateOptions {
            shape,
            points: 40,
            views: 10,
            seed: 9,
            lambda: 0.3,
            ..GenerateOptions::default()
        };
        let scene = generate_scene(&options).expect("valid options");
        let text = scene.to_json_string().expect("writes");
        let back = Scene::from_json_str(&text).expect("reads back");
        assert_scenes_close(&scene, &back);
        // Writing is a fixed point for every number that is stored as read
        // (serde_json is built with `float_roundtrip`). Quaternions are
        // renormalised on reading, which can move their last bit, so lines
        // with poses are compared numerically above instead.
        let again = back.to_json_string().expect("writes");
        let plain = |t: &str| -> Vec<String> {
            t.lines()
                .filter(|l| !l.contains("quaternion"))
                .map(str::to_owned)
                .collect()
        };
        assert_eq!(plain(&again), plain(&text));
        assert!(plain(&text).len() > 100);
    }
}

#[test]
fn minimal_scene_round_trips_with_defaults_made_explicit() {
    let text = r#"{"version": 1,
      "camera": {"intrinsics": {"fx": 500, "fy": 510, "cx": 300, "cy": 200, "width": 600, "height": 400},
                 "pixel_sigma": 0.5},
      "object": {"pose": {"translation": [0, 0, 1], "rotation": [[0, -1, 0], [1, 0, 0], [0, 0, 1]]},
                 "covariance": [[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]],
                 "points": [[0, 0, 0]]},
      "candidates": [{"id": "a", "pose": {"translation": [0, 0, 0], "quaternion": {"w": 1, "x": 0, "y": 0, "z": 0}}}]}"#;
    let scene = Scene::from_json_str(text).expect("valid");
    let written = scene.to_json_string().expect("writes");
    let value: serde_json::Value = serde_json::from_str(&written).expect("json");
    assert_eq!(
        value["camera"]["near"],
        serde_json::json!(nbv_scene::scene::DEFAULT_NEAR_M)
    );
    assert_eq!(value["lambda"], serde_json::json!(0.0));
    assert_eq!(value["cost"]["translation_weight"], serde_json::json!(1.0));
    assert!(value.get("current_view").is_none());
    assert!(value["object"]["pose"].get("rotation").is_none());
    let back = Scene::from_json_str(&written).expect("reads back");
    assert_scenes_close(&scene, &back);
    let q = back.object.belief.mean().rotation().unit_quaternion();
    assert_relative_eq!(q.angle(), std::f64::consts::FRAC_PI_2, epsilon = 1e-15);
}

#[test]
fn generation_is_deterministic_per_seed() {
    let options = GenerateOptions {
        points: 30,
        views: 8,
        ..GenerateOptions::default()
    };
    let a = generate_scene(&options).expect("valid");
    let b = generate_scene(&options).expect("valid");
    let c = generate_scene(&GenerateOptions { seed: 1, ..options }).expect("valid");
    assert_eq!(a, b);
    assert_ne!(a.object.points_object, c.object.points_object);
    assert_ne!(a.object.belief.covariance(), c.object.belief.covariance());
}

#[test]
fn generated_scene_shape() {
    let options = GenerateOptions {
        shape: Shape::Box,
        points: 64,
        views: 12,
        radii_m: vec![0.4, 0.6],
        coverage: Coverage::Hemisphere,
        ..GenerateOptions::default()
    };
    let scene = generate_scene(&options).expect("valid");
    assert_eq!(scene.candidates.len(), 24);
    assert_eq!(scene.candidates[0].id, "v000");
    assert_eq!(scene.candidates[23].id, "v023");
    assert!(
        scene
            .candidates
            .iter()
            .all(|c| c.t_world_camera.translation().z > 0.0)
    );
    let normals = scene.object.normals_object.as_ref().expect("normals");
    assert_eq!(normals.len(), 64);
    assert!(scene.current_view.is_some());
    // Correlated: some off-diagonal correlation is clearly non-zero.
    let s = scene.object.belief.covariance();
    let max_corr = (0..6)
        .flat_map(|i| (0..i).map(move |j| (i, j)))
        .map(|(i, j)| (s[(i, j)] / (s[(i, i)] * s[(j, j)]).sqrt()).abs())
        .fold(0.0, f64::max);
    assert!(max_corr > 0.05, "max correlation {max_corr}");
}

#[test]
fn bundled_scenes_parse() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenes");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).expect("examples/scenes exists") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "json") {
            let text = std::fs::read_to_string(&path).expect("readable");
            Scene::from_json_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            count += 1;
        }
    }
    assert!(count >= 2, "found {count} bundled scenes");
}

/// `--symmetries`: the scene declares the shape's symmetries (version 2), reads back
/// equal, and its gains are those of the pose modulo the symmetry: never above the plain
/// gains (information about a function of the pose is at most that about the pose), and
/// the same for the box, whose half-turns are discrete (they do not change a Gaussian
/// gain).
#[test]
fn generated_symmetries_read_back_and_lower_the_gain() {
    use nbv::rank::RankOptions;
    for shape in [Shape::Cylinder, Shape::Box, Shape::Sphere] {
        let options = GenerateOptions {
            shape,
            points: 60,
            views: 12,
            ..GenerateOptions::default()
        };
        let plain = generate_scene(&options).expect("valid");
        let symmetric = generate_scene(&GenerateOptions {
            symmetries: true,
            ..options
        })
        .expect("valid");
        let text = symmetric.to_json_string().expect("writes");
        assert!(text.contains("\"version\": 2"), "{shape:?}");
        let back = Scene::from_json_str(&text).expect("reads");
        assert_scenes_close(&back, &symmetric);
        assert_eq!(back.object.symmetries, symmetric.object.symmetries);
        let (continuous, discrete) = match shape {
            Shape::Cylinder => (1, 1),
            Shape::Box => (0, 3),
            Shape::Sphere => (3, 0),
            Shape::LBracket => (0, 0),
        };
        let s = &symmetric.object.symmetries;
        assert_eq!(
            (s.continuous().len(), s.discrete().len()),
            (continuous, discrete)
        );

        let rank = |scene: &Scene| {
            let ranking = scene
                .to_problem()
                .expect("problem")
                .rank(&RankOptions::default())
                .expect("ranks");
            let mut gains: Vec<(String, f64)> = ranking
                .views
                .iter()
                .map(|v| (v.id.clone(), v.gain_nats))
                .collect();
            gains.sort_by(|a, b| a.0.cmp(&b.0));
            gains
        };
        for ((id, with), (_, without)) in rank(&symmetric).into_iter().zip(rank(&plain)) {
            match shape {
                Shape::Box => assert_eq!(with, without, "{id}"),
                // A can's roll and a ball's three angles are worth 2 and 6 nats here.
                _ => assert!(with < without - 1.0, "{shape:?} {id}: {with} vs {without}"),
            }
        }
    }
}
