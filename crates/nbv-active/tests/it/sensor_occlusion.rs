//! The simulated sensor under occlusion (issue #11 item 5): it never measures a point that
//! is hidden at the true pose.

use std::sync::Arc;

use mesh::{OcclusionScene, Plane};
use nalgebra::{Point3, Vector3};
use nbv::problem::Candidate;
use nbv_active::sensor::{Sensor, SimulatedSensor, simulate_pixels, simulate_pixels_occluded};
use nbv_active::simulate::LoopScene;
use pose_belief::Se3;
use rand::SeedableRng;
use rand::rngs::StdRng;

/// A table through world z = 0, free side up.
fn table() -> OcclusionScene {
    let mut scene = OcclusionScene::new(1e-9);
    scene.add_plane(Plane::try_new(Point3::origin(), Vector3::z()).unwrap());
    scene
}

#[test]
fn points_under_the_table_at_the_true_pose_are_not_measured() {
    let s = LoopScene::standard().unwrap();
    // The box raised 1 cm: its points below object z = -1 cm are under the table.
    let truth = Se3::from_translation(Vector3::new(0.0, 0.0, 0.01));
    let occlusion = table();
    let mut hidden_somewhere = 0;
    for view in &s.candidates {
        let mut rng = StdRng::seed_from_u64(3);
        let all = simulate_pixels(
            &s.camera,
            &view.t_world_camera,
            &truth,
            &s.points,
            0.0,
            &mut rng,
        )
        .unwrap();
        let mut rng = StdRng::seed_from_u64(3);
        let occluded = simulate_pixels_occluded(
            &s.camera,
            &view.t_world_camera,
            &truth,
            &s.points,
            Some(&occlusion),
            0.0,
            &mut rng,
        )
        .unwrap();
        // Every camera of the standard scene is above the table: exactly the points
        // above it are measured, with the same pixels.
        assert!(view.t_world_camera.translation().z > 0.0);
        let expected: Vec<_> = all
            .iter()
            .filter(|m| s.points.point(m.point_index).unwrap().z + 0.01 >= 0.0)
            .collect();
        assert_eq!(occluded.len(), expected.len(), "{}", view.id);
        for (got, want) in occluded.iter().zip(expected) {
            assert_eq!(got.point_index, want.point_index);
            assert_eq!(got.uv, want.uv);
        }
        hidden_somewhere += all.len() - occluded.len();
    }
    assert!(hidden_somewhere > 0, "the table hides some measured point");
}

#[test]
fn the_sensor_and_the_scorer_of_a_loop_scene_both_use_its_occlusion() {
    let mut s = LoopScene::standard().unwrap();
    assert!(s.scorer().unwrap().occlusion().is_none());
    // A camera below the table sees nothing at all.
    let below = Candidate::new(
        "below",
        nbv_active::simulate::look_at(&Vector3::new(0.1, 0.0, -0.5), &Vector3::zeros()).unwrap(),
    );
    let mut plain = SimulatedSensor::new(&s.camera, &s.points, Se3::identity(), 0.5, 1);
    assert!(!plain.observe(&below).unwrap().is_empty());
    s.occlusion = Some(Arc::new(table()));
    assert!(s.scorer().unwrap().occlusion().is_some());
    let mut sensor = SimulatedSensor::new(&s.camera, &s.points, Se3::identity(), 0.5, 1)
        .with_occlusion(s.occlusion.clone());
    assert!(sensor.observe(&below).unwrap().is_empty());
}
