//! From a validated [`Scene`] to the ranking library's [`ViewProblem`].

use camera::ObjectPoints;

use nbv::cost::WeightedMotionCost;
use nbv::problem::{Candidate, ViewProblem};

use super::Scene;
use super::check::field;
use crate::SceneError;

impl Scene {
    /// The object's model points with their normals, as the camera crate stores them.
    ///
    /// Errors name `object.points` when the camera crate rejects them.
    ///
    /// ```
    /// # let json = include_str!("../../../../examples/scenes/demo.json");
    /// let scene = nbv_scene::scene::Scene::from_json_str(json)?;
    /// assert_eq!(scene.object_points()?.len(), scene.object.points_object.len());
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn object_points(&self) -> Result<ObjectPoints, SceneError> {
        ObjectPoints::try_new(
            &self.object.points_object,
            self.object.normals_object.as_deref(),
        )
        .map_err(|e| field("object.points", e.to_string()))
    }

    /// The problem this scene describes: camera (intrinsics, distortion,
    /// near plane), pixel noise, belief, points with normals, candidates,
    /// current view, lambda and the weighted motion cost.
    ///
    /// Errors name the scene field the camera or ranking crate rejected.
    ///
    /// ```
    /// # let json = include_str!("../../../../examples/scenes/demo.json");
    /// let scene = nbv_scene::scene::Scene::from_json_str(json)?;
    /// let problem = scene.to_problem()?;
    /// assert_eq!(problem.candidates().len(), 32);
    /// approx::assert_relative_eq!(problem.lambda(), 2.0);
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn to_problem(&self) -> Result<ViewProblem, SceneError> {
        let points = self.object_points()?;
        let candidates = self
            .candidates
            .iter()
            .map(|c| Candidate::new(c.id.clone(), c.t_world_camera))
            .collect();
        let cost =
            WeightedMotionCost::new(self.cost.translation_weight, self.cost.rotation_weight)?;
        Ok(ViewProblem::try_new(
            candidates,
            self.camera.model,
            self.camera.noise,
            self.object.belief,
            points,
        )?
        .with_current_view(self.current_view)?
        .with_lambda(self.lambda)?
        .with_cost_model(cost))
    }
}

impl TryFrom<&Scene> for ViewProblem {
    type Error = SceneError;

    /// Same as [`Scene::to_problem`].
    fn try_from(scene: &Scene) -> Result<Self, SceneError> {
        scene.to_problem()
    }
}
