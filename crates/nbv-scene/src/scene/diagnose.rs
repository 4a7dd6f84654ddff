//! Errors of the libraries below, told in the scene's own words: which field of the file to
//! change. The ranking core and the loop know candidates by id and index; a user edits a
//! file, so a cost that overflows names `current_view.translation`, information that
//! overflows names `camera.pixel_sigma`, a score that overflows names `lambda`.
//!
//! [`Scene::check_commands`] runs every check that `rank`, `select` and `simulate` run on
//! the scene's own data, so that a scene `nbv check` accepts does not fail later.

use camera::CameraError;
use nbv::NbvError;
use nbv::cost::{CostModel, WeightedMotionCost};
use nbv::error::short_number as num;
use nbv::parallel::Parallelism;
use nbv::problem::ViewProblem;
use nbv::rank::RankOptions;
use pose_belief::Se3;

use super::Scene;
use super::check::{field, scaled_norm};
use crate::SceneError;

/// Weight 1/pixel_sigma² (per px²) above which non-finite information is blamed on
/// `camera.pixel_sigma`: beyond 1e150 a Jacobian of 1e79 px per unit overflows, which any
/// far-off or grazing view can reach; below it, the view's pose is what is extreme.
const HUGE_PIXEL_WEIGHT: f64 = 1e150;

/// A pose of the scene with its path in the file.
struct Placed<'a> {
    path: String,
    pose: &'a Se3,
}

fn ranking_field(path: impl Into<String>, reason: String, source: NbvError) -> SceneError {
    SceneError::RankingField {
        path: path.into(),
        reason,
        source: Box::new(source),
    }
}

impl Scene {
    fn candidate_path(&self, index: usize) -> String {
        match self.candidates.get(index) {
            Some(c) => format!("candidates[{index}] ({:?})", c.id),
            None => format!("candidates[{index}]"),
        }
    }

    fn index_of(&self, id: &str) -> Option<usize> {
        self.candidates.iter().position(|c| c.id == id)
    }

    fn placed_candidate(&self, index: usize) -> Option<Placed<'_>> {
        self.candidates.get(index).map(|c| Placed {
            path: format!("candidates[{index}].pose"),
            pose: &c.t_world_camera,
        })
    }

    fn placed_current(&self) -> Option<Placed<'_>> {
        self.current_view.as_ref().map(|pose| Placed {
            path: "current_view".to_owned(),
            pose,
        })
    }

    /// The field to blame for a motion cost from `from` to `to` that is not finite: the
    /// farther of the two translations when the distance overflows, else the weight whose
    /// product overflows.
    fn blame_motion_cost(&self, from: &Placed<'_>, to: &Placed<'_>, value: f64) -> SceneError {
        let distance_m = (to.pose.translation() - from.pose.translation()).norm();
        let what = format!(
            "the motion cost from {} to {} is {}",
            from.path,
            to.path,
            num(value)
        );
        if !distance_m.is_finite() {
            let far = |p: &Placed<'_>| scaled_norm(p.pose.translation());
            let culprit = if far(from) >= far(to) { from } else { to };
            return field(
                format!("{}.translation", culprit.path),
                format!(
                    "too far from the other views: {what} (the distance overflows an f64; \
                     translations are in metres)"
                ),
            );
        }
        let weights = (self.cost.translation_weight, self.cost.rotation_weight);
        if !(weights.0 * distance_m).is_finite() {
            return field(
                "cost.translation_weight",
                format!(
                    "too large: {what} ({} per metre × {} m)",
                    num(weights.0),
                    num(distance_m)
                ),
            );
        }
        field(
            "cost.rotation_weight",
            format!("too large: {what} ({} per radian)", num(weights.1)),
        )
    }

    /// The field to blame for a cost so large that `lambda` (the smaller factor) times it
    /// overflows: the weight or the distance that made it.
    fn blame_large_cost(&self, i: usize, cost: f64) -> SceneError {
        let what = format!(
            "lambda {} times the cost {} of {} overflows, so its score gain − lambda · cost \
             would not be a number",
            num(self.lambda),
            num(cost),
            self.candidate_path(i)
        );
        let (Some(from), Some(to)) = (self.placed_current(), self.placed_candidate(i)) else {
            return field(self.candidate_path(i), what);
        };
        let distance_m = (to.pose.translation() - from.pose.translation()).norm();
        let weight = self.cost.translation_weight;
        if weight * distance_m < self.cost.rotation_weight * std::f64::consts::PI {
            return field("cost.rotation_weight", format!("too large: {what}"));
        }
        if weight >= distance_m {
            return field("cost.translation_weight", format!("too large: {what}"));
        }
        let far = |p: &Placed<'_>| scaled_norm(p.pose.translation());
        let culprit = if far(&from) >= far(&to) { from } else { to };
        field(
            format!("{}.translation", culprit.path),
            format!("too far from the other views: {what}"),
        )
    }

    /// Every candidate's cost from the current view is finite, and so is `lambda` times it
    /// (the score gain − lambda · cost of `rank` and `select`).
    pub(crate) fn check_costs(&self, problem: &ViewProblem) -> Result<(), SceneError> {
        for i in 0..self.candidates.len() {
            let cost = match problem.cost(i) {
                Ok(cost) => cost,
                Err(NbvError::NonFiniteCost { value, .. }) => {
                    return Err(match (self.placed_current(), self.placed_candidate(i)) {
                        (Some(from), Some(to)) => self.blame_motion_cost(&from, &to, value),
                        _ => field(
                            self.candidate_path(i),
                            format!("the cost of this view is {}", num(value)),
                        ),
                    });
                }
                Err(other) => return Err(other.into()),
            };
            if !(self.lambda * cost).is_finite() {
                if cost > self.lambda {
                    return Err(self.blame_large_cost(i, cost));
                }
                return Err(field(
                    "lambda",
                    format!(
                        "too large: lambda {} times the cost {} of {} overflows, so its \
                         score gain − lambda · cost would not be a number",
                        num(self.lambda),
                        num(cost),
                        self.candidate_path(i)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The loop charges each move from the previous view: every motion cost between two
    /// views (and from the current view) must be finite. When a bound on all of them is
    /// finite nothing is computed per pair; only scenes with extreme coordinates or weights
    /// pay for the search of the pair at fault.
    pub(crate) fn check_motion_costs(&self, motion: &WeightedMotionCost) -> Result<(), SceneError> {
        let mut placed: Vec<Placed<'_>> = self.placed_current().into_iter().collect();
        placed.extend((0..self.candidates.len()).filter_map(|i| self.placed_candidate(i)));
        let max_abs = placed
            .iter()
            .map(|p| p.pose.translation().amax())
            .fold(0.0_f64, f64::max);
        // |a − b| ≤ 2·max_abs per axis, so the squared distance is at most 3·(2·max_abs)².
        let bound = motion.translation_weight() * (3.0 * (2.0 * max_abs).powi(2)).sqrt()
            + motion.rotation_weight() * std::f64::consts::PI;
        if bound.is_finite() {
            return Ok(());
        }
        for from in &placed {
            for to in &placed {
                let value = motion.cost(to.pose, Some(from.pose));
                if !value.is_finite() {
                    return Err(self.blame_motion_cost(from, to, value));
                }
            }
        }
        Ok(())
    }

    /// The ranking core's error, with the scene field to change where one is at fault
    /// (costs, `camera.pixel_sigma`, `object.covariance`, `lambda`); other errors are kept as
    /// they are. [`Scene::simulate`] and `nbv rank` report errors through this.
    ///
    /// ```
    /// # let json = include_str!("../../../../examples/scenes/demo.json");
    /// let mut scene = nbv_scene::scene::Scene::from_json_str(json)?;
    /// scene.camera.noise = camera::PixelNoise::try_new(1e-300)?;
    /// let err = scene.to_problem()?.rank(&Default::default()).unwrap_err();
    /// let err = scene.explain(err).to_string();
    /// assert!(err.starts_with("camera.pixel_sigma: too small: "), "{err}");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn explain(&self, err: NbvError) -> SceneError {
        match err {
            NbvError::InvalidInformation { ref id, .. }
            | NbvError::NonFiniteGain { ref id, .. } => {
                let sigma = self.camera.noise.sigma_px();
                let weight = 1.0 / (sigma * sigma);
                let index = self.index_of(id);
                let view = index.map_or_else(|| format!("{id:?}"), |i| self.candidate_path(i));
                match index {
                    // A moderate noise cannot make the information overflow by itself: the
                    // view's pose is what is extreme.
                    Some(i) if weight < HUGE_PIXEL_WEIGHT => {
                        let reason = format!(
                            "too extreme: the information of {view} is not finite (the \
                             view's pose is beyond f64 arithmetic)"
                        );
                        ranking_field(format!("candidates[{i}].pose"), reason, err)
                    }
                    _ => {
                        let reason = format!(
                            "too small: the information of {view} is not finite (it scales as \
                             1/pixel_sigma² = {} per px²)",
                            num(weight)
                        );
                        ranking_field("camera.pixel_sigma", reason, err)
                    }
                }
            }
            NbvError::GainNotComputable { ref view, .. } => {
                let reason = format!(
                    "too extreme: the information gain of {view} overflows (the covariance \
                     times the view's information is beyond an f64)"
                );
                ranking_field("object.covariance", reason, err)
            }
            NbvError::InvalidCovariance { .. } => {
                let reason = err.to_string();
                ranking_field("object.covariance", reason, err)
            }
            NbvError::ScoreOverflow {
                ref id,
                lambda,
                cost,
            } => {
                let reason = format!(
                    "too large: lambda {} times the cost {} of {} overflows, so its \
                     score gain − lambda · cost would not be a number",
                    num(lambda),
                    num(cost),
                    self.index_of(id)
                        .map_or_else(|| format!("{id:?}"), |i| self.candidate_path(i)),
                );
                ranking_field("lambda", reason, err)
            }
            NbvError::SelectionOverflow { quantity, lambda } => {
                let reason = format!(
                    "too large: lambda {} times the sum of the selected views' costs \
                     overflows, so the selection's {quantity} would not be a number",
                    num(lambda)
                );
                ranking_field("lambda", reason, err)
            }
            other => SceneError::Ranking(other),
        }
    }

    /// Runs every check that `nbv rank`, `nbv select` and `nbv simulate` run on the scene's
    /// own data, short of printing a ranking: it builds the ranking problem and the loop's
    /// scene, computes every view's cost, information, gain and score, and every motion cost
    /// the loop may charge. A scene that passes fails later only through a flag (a `--k`, a
    /// `--policy`, a `--stop`). Errors name the field to change ([`Scene::explain`]). A scene
    /// with `object.hypotheses` is checked for ranking and the loop: selection refuses
    /// hypotheses ([`nbv::NbvError::NeedsSingleGaussian`]).
    ///
    /// ```
    /// # let json = include_str!("../../../../examples/scenes/demo.json");
    /// let mut scene = nbv_scene::scene::Scene::from_json_str(json)?;
    /// assert!(scene.check_commands().is_ok());
    /// scene.lambda = 1e308;
    /// scene.cost.translation_weight = 10.0;
    /// let err = scene.check_commands().unwrap_err().to_string();
    /// assert!(err.starts_with("lambda: too large: lambda 1e308 times the cost"), "{err}");
    /// # Ok::<(), nbv_scene::SceneError>(())
    /// ```
    pub fn check_commands(&self) -> Result<(), SceneError> {
        let problem = self.to_problem()?;
        problem
            .rank(&RankOptions::default())
            .map_err(|e| self.explain(e))?;
        if self.object.hypotheses.is_none() {
            // Selection refuses hypotheses (its certificates need one Gaussian).
            problem
                .information_problem(Parallelism::default())
                .map_err(|e| self.explain(e))?;
        }
        self.to_loop_scene()?.scorer()?;
        Ok(())
    }
}

/// The object points' error from the camera crate, at its path in the file.
pub(crate) fn object_points_error(err: CameraError) -> SceneError {
    let path = match &err {
        CameraError::NonFinitePoint { field, index, .. } if field.starts_with("normals") => {
            format!("object.normals[{index}]")
        }
        CameraError::NonFinitePoint { index, .. } => format!("object.points[{index}]"),
        CameraError::NormalNotUnit { index, .. } => format!("object.normals[{index}]"),
        _ => "object.points".to_owned(),
    };
    field(path, err.to_string())
}
