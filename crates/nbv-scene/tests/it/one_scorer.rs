//! `nbv rank` and the loop's greedy policies share one scorer and one tie rule: on a scene
//! with an exact tie (a candidate duplicated under an id that sorts first but is listed
//! last), the ranking's top view and the loop's first pick are the same view, with the same
//! gain and cost to the bit.

use nbv::rank::RankOptions;
use nbv_active::active_loop::ActiveLoop;
use nbv_active::policy::{GainMinusCost, InformationGreedy, SelectionPolicy};
use nbv_active::sensor::SimulatedSensor;
use nbv_active::stopping::StoppingRule;
use nbv_scene::scene::{Scene, SceneCandidate};

fn demo() -> Scene {
    Scene::from_json_str(include_str!("../../../../examples/scenes/demo.json")).unwrap()
}

/// The demo scene with its best view (at `lambda`) duplicated, last, as `"a-copy"`: an
/// exact tie that the id rule gives to the copy and an index rule to the original.
fn tied(lambda: f64) -> (Scene, String) {
    let mut scene = demo();
    scene.lambda = lambda;
    let ranking = scene
        .to_problem()
        .unwrap()
        .rank(&RankOptions::default())
        .unwrap();
    let best = &scene.candidates[ranking.views[0].index];
    let original = best.id.clone();
    assert!(
        "a-copy" < original.as_str(),
        "the copy's id must sort first"
    );
    let copy = SceneCandidate {
        id: "a-copy".into(),
        t_world_camera: best.t_world_camera,
    };
    scene.candidates.push(copy);
    (scene, original)
}

fn first_pick(scene: &Scene, policy: &mut dyn SelectionPolicy) -> (String, f64, f64) {
    let loop_scene = scene.to_loop_scene().unwrap();
    let scorer = loop_scene.scorer().unwrap();
    let active = ActiveLoop {
        t_world_camera_start: loop_scene.t_world_camera_start,
        ..ActiveLoop::new(&scorer)
    };
    let mut sensor = SimulatedSensor::new(
        &loop_scene.camera,
        &loop_scene.points,
        *loop_scene.prior.mean(),
        loop_scene.sigma_px,
        1,
    );
    let log = active
        .run(
            &loop_scene.prior,
            policy,
            &StoppingRule::MaxViews { views: 1 },
            &mut sensor,
        )
        .unwrap();
    let step = &log.steps[0];
    (step.view_id.clone(), step.predicted_gain_nats, step.cost)
}

#[test]
fn rank_and_the_loops_gain_minus_cost_pick_agree_on_an_exact_tie() {
    let lambda = demo().lambda;
    assert!(lambda > 0.0, "the demo trades gain against cost");
    let (scene, original) = tied(lambda);
    let ranking = scene
        .to_problem()
        .unwrap()
        .rank(&RankOptions::default())
        .unwrap();
    let top: Vec<&str> = ranking.views[..2].iter().map(|v| v.id.as_str()).collect();
    assert_eq!(top, ["a-copy", original.as_str()]);
    assert_eq!(ranking.views[0].score, ranking.views[1].score);

    let (id, gain, cost) = first_pick(&scene, &mut GainMinusCost { lambda });
    assert_eq!(id, "a-copy");
    assert_eq!(gain.to_bits(), ranking.views[0].gain_nats.to_bits());
    assert_eq!(cost.to_bits(), ranking.views[0].cost.to_bits());
}

#[test]
fn rank_at_lambda_zero_and_information_greedy_agree_on_an_exact_tie() {
    let (scene, original) = tied(0.0);
    let ranking = scene
        .to_problem()
        .unwrap()
        .rank(&RankOptions::default())
        .unwrap();
    assert_eq!(ranking.views[0].id, "a-copy");
    assert_eq!(ranking.views[1].id, original);
    let (id, gain, _) = first_pick(&scene, &mut InformationGreedy);
    assert_eq!(id, "a-copy");
    assert_eq!(gain.to_bits(), ranking.views[0].gain_nats.to_bits());
}
