//! From a validated [`Scene`] to the active loop's inputs, and `nbv simulate`'s run.

use std::sync::Arc;

use nbv::cost::WeightedMotionCost;
use nbv::problem::Candidate;
use nbv_active::ActiveError;
use nbv_active::simulate::{LoopScene, SimulationReport, SimulationSpec, run_simulation};

use crate::SceneError;
use crate::scene::Scene;

impl Scene {
    /// The loop's inputs from a scene file: candidates have no fixed cost, and each move
    /// costs the scene's weighted motion cost (`cost.translation_weight`,
    /// `cost.rotation_weight`) from where the camera is — the scene's `current_view` before
    /// the first view, then the last view taken. The camera and points are built as for
    /// ranking ([`Scene::camera`], [`Scene::object_points`]), and so is the occlusion
    /// ([`Scene::occlusion_scene`]), which both the scorer and the simulated sensor use.
    ///
    /// With `object.hypotheses`, the loop scene carries them
    /// ([`LoopScene::hypotheses`]; `prior` is the heaviest one's Gaussian), and the loop
    /// runs over them ([`nbv_active::active_loop::ActiveLoop::run_hypotheses`]).
    ///
    /// Errors: those of the camera and the points, and a motion cost between two views (or
    /// from `current_view`) that is not finite, naming the field at fault.
    ///
    /// ```
    /// let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../examples/scenes/demo.json"))?;
    /// let loop_scene = scene.to_loop_scene()?;
    /// assert_eq!(loop_scene.candidates.len(), 32);
    /// assert_eq!(loop_scene.candidates[0].fixed_cost, 0.0);
    /// assert!(loop_scene.motion_cost.is_some());
    /// assert_eq!(loop_scene.t_world_camera_start, scene.current_view);
    /// approx::assert_relative_eq!(loop_scene.sigma_px, scene.camera.noise.sigma_px());
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn to_loop_scene(&self) -> Result<LoopScene, SceneError> {
        let motion_cost =
            WeightedMotionCost::new(self.cost.translation_weight, self.cost.rotation_weight)?;
        self.check_motion_costs(&motion_cost)?;
        Ok(LoopScene {
            camera: self.camera.model,
            points: self.object_points()?,
            candidates: self
                .candidates
                .iter()
                .map(|c| Candidate::new(c.id.clone(), c.t_world_camera))
                .collect(),
            prior: self.object.belief,
            hypotheses: self.object.hypotheses.clone(),
            sigma_px: self.camera.noise.sigma_px(),
            motion_cost: Some(motion_cost),
            t_world_camera_start: self.current_view,
            symmetries: self.object.symmetries.clone(),
            occlusion: self.occlusion_scene().map(Arc::new),
        })
    }

    /// Runs `nbv simulate`: the loop on this scene as `spec` says (policy, stopping rule,
    /// truth, seed, trials, robust loss), calling `on_trial` after each trial.
    ///
    /// ```
    /// use nbv_active::policy::PolicySpec;
    /// use nbv_active::simulate::{SimulationSpec, TruthSpec};
    /// use nbv_active::stopping::StoppingRule;
    /// let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../examples/scenes/demo.json"))?;
    /// let spec = SimulationSpec {
    ///     policy: PolicySpec::InformationGreedy, stop: StoppingRule::MaxViews { views: 2 },
    ///     truth: TruthSpec::SampleFromPrior, seed: 3, trials: 2, huber_px: None,
    ///     allow_repeats: false, max_steps: 10,
    /// };
    /// let mut done = Vec::new();
    /// let report = scene.simulate(&spec, &mut |t| done.push(t))?;
    /// assert_eq!(done, [1, 2]);
    /// assert!(report.trials.iter().all(|t| t.steps.len() == 2));
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn simulate(
        &self,
        spec: &SimulationSpec,
        on_trial: &mut dyn FnMut(usize),
    ) -> Result<SimulationReport, SceneError> {
        run_simulation(&self.to_loop_scene()?, spec, on_trial).map_err(|e| match e {
            ActiveError::Ranking(e) => self.explain(e),
            other => other.into(),
        })
    }
}
