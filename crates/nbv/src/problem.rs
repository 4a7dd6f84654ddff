//! The view-planning problem: candidates, camera, belief, object points, cost.
//!
//! A [`ViewProblem`] holds everything needed to score a candidate camera pose:
//!
//! - candidates, each an id and a `t_world_camera` ([`Candidate`]);
//! - the camera model ([`camera::Camera`]) and the pixel noise `sigma_px`;
//! - the Gaussian belief over the object pose ([`pose_belief::PoseGaussian`],
//!   mean `T_world_object`, covariance on the right-perturbation tangent
//!   ξ = [ρ; φ]);
//! - the object points, with optional outward normals ([`camera::ObjectPoints`]);
//! - the current camera pose (optional), `lambda` and a [`CostModel`].
//!
//! The candidates, camera, noise, points and cost model form its
//! [`ViewScorer`], the one scorer that ranking, selection and the active loop
//! share. Building a problem validates everything once, so ranking and
//! selection cannot fail on bad input later; [`ViewProblem::with_belief`]
//! re-plans under a new belief without rebuilding the rest.

use std::fmt;
use std::sync::Arc;

use camera::{Camera, ObjectPoints, PixelNoise};
use mesh::OcclusionScene;
use nalgebra::Matrix6;
use pose_belief::{PoseGaussian, Se3};

use crate::NbvError;
use crate::cost::CostModel;
use crate::hypotheses::{HypothesisOptions, PoseHypotheses, PreparedHypotheses};
pub use crate::scorer::Candidate;
use crate::scorer::{NotSeen, PreparedBelief, ViewScorer, check_pose};
use crate::symmetry::ObjectSymmetries;

/// A validated next-best-view problem.
#[derive(Clone)]
pub struct ViewProblem {
    scorer: ViewScorer,
    belief: PoseGaussian,
    prepared: PreparedBelief,
    current_view: Option<Se3>,
    lambda: f64,
    /// Competing pose hypotheses (`None`: the single Gaussian `belief`).
    hypotheses: Option<Arc<PreparedHypotheses>>,
}

impl fmt::Debug for ViewProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ViewProblem")
            .field("scorer", &self.scorer)
            .field("belief", &self.belief)
            .field("current_view", &self.current_view)
            .field("lambda", &self.lambda)
            .field(
                "hypotheses",
                &self
                    .hypotheses
                    .as_ref()
                    .map(|h| h.merged.hypotheses().len()),
            )
            .finish_non_exhaustive()
    }
}

impl ViewProblem {
    /// Validates and builds a problem with no current view, `lambda = 0` and
    /// the default [`crate::cost::WeightedMotionCost`] (1 per metre, 0 per radian).
    ///
    /// Errors: no candidates, duplicate ids, a non-finite candidate pose,
    /// no object points, a belief covariance the gain cannot factor.
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, So3, Vector3};
    /// # use nalgebra::Point3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let t_world_object = Se3::from_parts(So3::identity(), Vector3::new(0.0, 0.0, 2.0));
    /// let belief = PoseGaussian::try_new(t_world_object, Matrix6::identity() * 1e-4)?;
    /// let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0)], None)?;
    /// let problem = ViewProblem::try_new(vec![Candidate::new("c", Se3::identity())], camera, camera::PixelNoise::try_new(1.0)?, belief, points)?;
    /// assert_eq!(problem.candidates().len(), 1);
    /// assert!(ViewProblem::try_new(vec![], camera, camera::PixelNoise::try_new(1.0)?, belief, problem.points().clone()).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn try_new(
        candidates: Vec<Candidate>,
        camera: Camera,
        noise: PixelNoise,
        belief: PoseGaussian,
        points: ObjectPoints,
    ) -> Result<Self, NbvError> {
        let scorer = ViewScorer::try_new(candidates, camera, noise, points)?;
        Self::from_scorer(scorer, belief)
    }

    /// A problem from a prepared [`ViewScorer`] and a belief, with no current
    /// view and `lambda = 0`.
    ///
    /// Errors: a belief covariance the gain cannot factor.
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use nbv::scorer::ViewScorer;
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # use nalgebra::Point3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0)], None)?;
    /// let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(0.5)?, points)?;
    /// let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// let problem = ViewProblem::from_scorer(scorer, belief)?;
    /// approx::assert_relative_eq!(problem.sigma_px(), 0.5);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_scorer(scorer: ViewScorer, belief: PoseGaussian) -> Result<Self, NbvError> {
        let prepared = scorer.prepare(&belief)?;
        Ok(Self {
            scorer,
            belief,
            prepared,
            current_view: None,
            lambda: 0.0,
            hypotheses: None,
        })
    }

    /// The same problem under another belief (a re-plan after an update): the
    /// candidates, camera, points and costs are kept, only the new covariance is
    /// factored.
    ///
    /// Errors: a covariance the gain cannot factor.
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use nbv::rank::RankOptions;
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # use nalgebra::Point3;
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0)], None)?;
    /// let at = Se3::from_translation(Vector3::new(0.0, 0.0, 2.0));
    /// let wide = PoseGaussian::try_new(at, Matrix6::identity() * 1e-4)?;
    /// let problem = ViewProblem::try_new(vec![Candidate::new("c", Se3::identity())], camera, camera::PixelNoise::try_new(1.0)?, wide, points)?;
    /// let narrow = PoseGaussian::try_new(at, Matrix6::identity() * 1e-6)?;
    /// let replanned = problem.clone().with_belief(narrow)?;
    /// // A tighter belief has less to learn from the same view.
    /// let g = |p: &ViewProblem| p.rank(&RankOptions::default()).map(|r| r.views[0].gain_nats);
    /// assert!(g(&replanned)? < g(&problem)?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_belief(mut self, belief: PoseGaussian) -> Result<Self, NbvError> {
        self.prepared = self.scorer.prepare(&belief)?;
        self.belief = belief;
        self.hypotheses = None;
        Ok(self)
    }

    /// The same problem with a belief of competing pose hypotheses
    /// ([`crate::hypotheses`]): hypotheses equivalent under the object's symmetries
    /// (and within `options.merge_distance`) are merged first, and the heaviest becomes
    /// [`ViewProblem::belief`]. A ranking then scores each view by
    /// $I_{\text{lower}}(z; h) + \sum_h w_h g_h(v)$ and reports
    /// [`RankedView::hypothesis_mi`](crate::rank::RankedView::hypothesis_mi); its counts,
    /// cost and posterior are the heaviest hypothesis's. Set selection needs a single
    /// Gaussian and refuses such a problem ([`NbvError::NeedsSingleGaussian`]).
    /// [`ViewProblem::with_belief`] goes back to one Gaussian.
    ///
    /// Errors: invalid options; a covariance the gain cannot factor.
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use nbv::rank::RankOptions;
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # use nalgebra::Point3;
    /// use nbv::hypotheses::{HypothesisOptions, PoseHypotheses, PoseHypothesis};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.05, 0.0, 0.0), Point3::new(0.0, 0.05, 0.0)], None)?;
    /// let at = |x| PoseGaussian::try_new(Se3::from_translation(Vector3::new(x, 0.0, 1.0)), Matrix6::identity() * 1e-6);
    /// let problem = ViewProblem::try_new(vec![Candidate::new("c", Se3::identity())], camera, camera::PixelNoise::try_new(1.0)?, at(0.0)?, points)?;
    /// let two = PoseHypotheses::try_new(vec![
    ///     PoseHypothesis { weight: 1.0, belief: at(0.0)? },
    ///     PoseHypothesis { weight: 1.0, belief: at(0.1)? },
    /// ])?;
    /// let single = problem.rank(&RankOptions::default())?.views[0].gain_nats;
    /// let view = problem.with_hypotheses(two, HypothesisOptions::default())?.rank(&RankOptions::default())?.views.remove(0);
    /// let mi = view.hypothesis_mi.ok_or("no bounds")?;
    /// // Which place: ln 2; where within it: about the single Gaussian's gain.
    /// approx::assert_relative_eq!(mi.lower, std::f64::consts::LN_2, max_relative = 1e-9);
    /// assert!((view.gain_nats - mi.lower - single).abs() < 0.05 * single);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_hypotheses(
        mut self,
        hypotheses: PoseHypotheses,
        options: HypothesisOptions,
    ) -> Result<Self, NbvError> {
        let prepared = PreparedHypotheses::new(&self.scorer, hypotheses, options)?;
        let dominant = prepared.merged.hypotheses()[prepared.merged.dominant()].belief;
        self.prepared = self.scorer.prepare(&dominant)?;
        self.belief = dominant;
        self.hypotheses = Some(Arc::new(prepared));
        Ok(self)
    }

    /// The hypotheses the problem ranks under, after merging (`None`: one Gaussian).
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # use nalgebra::Point3;
    /// use nbv::hypotheses::{HypothesisOptions, PoseHypotheses, PoseHypothesis};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.05, 0.0, 0.0)], None)?;
    /// let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 1.0)), Matrix6::identity() * 1e-6)?;
    /// let problem = ViewProblem::try_new(vec![Candidate::new("c", Se3::identity())], camera, camera::PixelNoise::try_new(1.0)?, belief, points)?;
    /// assert!(problem.hypotheses().is_none());
    /// // The same pose twice is one hypothesis.
    /// let twice = PoseHypotheses::try_new(vec![PoseHypothesis { weight: 1.0, belief }; 2])?;
    /// let problem = problem.with_hypotheses(twice, HypothesisOptions::default())?;
    /// assert_eq!(problem.hypotheses().map(|h| h.hypotheses().len()), Some(1));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn hypotheses(&self) -> Option<&PoseHypotheses> {
        self.hypotheses.as_ref().map(|h| &h.merged)
    }

    pub(crate) fn prepared_hypotheses(&self) -> Option<&PreparedHypotheses> {
        self.hypotheses.as_deref()
    }

    /// The same problem for an object with `symmetries` ([`ViewScorer::with_symmetries`]):
    /// ranking and selection score views modulo its continuous symmetries.
    ///
    /// Errors: as [`ViewScorer::with_symmetries`], and a covariance the gain cannot factor.
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # use nalgebra::Point3;
    /// use nbv::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0)], None)?;
    /// let can = ObjectSymmetries::try_new(vec![ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?], vec![])?;
    /// let problem = ViewProblem::try_new(vec![Candidate::new("c", Se3::identity())], camera, camera::PixelNoise::try_new(1.0)?, belief, points)?
    ///     .with_symmetries(&can)?;
    /// // Five quotient coordinates, the sixth (the spin) reported as 0.
    /// assert_eq!(problem.prepared_belief().prior_std()[5], 0.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_symmetries(mut self, symmetries: &ObjectSymmetries) -> Result<Self, NbvError> {
        self.scorer = self.scorer.with_symmetries(symmetries)?;
        match self.hypotheses.take() {
            // New symmetries can merge hypotheses that were apart: merge afresh.
            Some(h) => self.with_hypotheses(h.given.clone(), h.options),
            None => {
                self.prepared = self.scorer.prepare(&self.belief)?;
                Ok(self)
            }
        }
    }

    /// The same problem with occlusion ([`ViewScorer::with_occlusion`]): ranking and
    /// selection credit a view only with the points nothing hides at the belief mean.
    ///
    /// ```
    /// # use std::sync::Arc;
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # use nalgebra::Point3;
    /// use mesh::{OcclusionScene, Plane};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// // Two points on the optical axis, 1.5 m and 2.5 m from the camera.
    /// let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, -0.5), Point3::new(0.0, 0.0, 0.5)], None)?;
    /// // A wall through the object's centre, its free side towards the camera.
    /// let mut wall = OcclusionScene::new(1e-9);
    /// wall.add_plane(Plane::try_new(Point3::new(0.0, 0.0, 2.0), -Vector3::z())?);
    /// let problem = ViewProblem::try_new(vec![Candidate::new("c", Se3::identity())], camera, camera::PixelNoise::try_new(1.0)?, belief, points)?
    ///     .with_occlusion(Arc::new(wall));
    /// let ranking = problem.rank(&nbv::rank::RankOptions::default())?;
    /// assert_eq!((ranking.views[0].seen, ranking.views[0].hidden), (1, 1));
    /// assert!(problem.occlusion().is_some());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_occlusion(mut self, occlusion: Arc<OcclusionScene>) -> Self {
        self.scorer = self.scorer.with_occlusion(occlusion);
        self
    }

    /// The occlusion scene ([`ViewScorer::occlusion`]).
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// # use nalgebra::Point3;
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 2.0)], None)?;
    /// let problem = ViewProblem::try_new(vec![Candidate::new("c", Se3::identity())], camera, camera::PixelNoise::try_new(1.0)?, belief, points)?;
    /// assert!(problem.occlusion().is_none());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn occlusion(&self) -> Option<&Arc<OcclusionScene>> {
        self.scorer.occlusion()
    }

    /// The same problem with a current camera pose (`None`: unknown, every
    /// built-in cost is 0).
    ///
    /// Errors: a non-finite pose.
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, So3, Vector3};
    /// # use nalgebra::Point3;
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0)], None)?;
    /// let side = Se3::from_translation(Vector3::new(0.5, 0.0, 0.0));
    /// let problem = ViewProblem::try_new(vec![Candidate::new("side", side)], camera, camera::PixelNoise::try_new(1.0)?, belief, points)?
    ///     .with_current_view(Some(Se3::identity()))?;
    /// // Default weights: 1 per metre.
    /// approx::assert_relative_eq!(problem.cost(0)?, 0.5);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_current_view(mut self, current_view: Option<Se3>) -> Result<Self, NbvError> {
        if let Some(t) = &current_view {
            check_pose(|| "current_view".to_string(), t)?;
        }
        self.current_view = current_view;
        Ok(self)
    }

    /// The same problem with another `lambda` (score = gain − lambda · cost,
    /// nats per unit cost).
    ///
    /// Errors: a negative or non-finite `lambda`.
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # use nalgebra::Point3;
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0)], None)?;
    /// let problem = ViewProblem::try_new(vec![Candidate::new("c", Se3::identity())], camera, camera::PixelNoise::try_new(1.0)?, belief, points)?;
    /// let problem = problem.with_lambda(0.25)?;
    /// approx::assert_relative_eq!(problem.lambda(), 0.25);
    /// assert!(problem.with_lambda(-1.0).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_lambda(mut self, lambda: f64) -> Result<Self, NbvError> {
        crate::cost::validate_lambda(lambda)?;
        self.lambda = lambda;
        Ok(self)
    }

    /// The same problem with another cost model: a [`WeightedMotionCost`](crate::cost::WeightedMotionCost) or
    /// any closure `Fn(&Se3, Option<&Se3>) -> f64` of the candidate's and the
    /// current `t_world_camera`.
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # use nalgebra::Point3;
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0)], None)?;
    /// let high = Se3::from_translation(Vector3::new(0.0, -0.4, 0.0));
    /// let problem = ViewProblem::try_new(vec![Candidate::new("high", high)], camera, camera::PixelNoise::try_new(1.0)?, belief, points)?
    ///     .with_cost_model(|t: &Se3, _current: Option<&Se3>| 10.0 * t.translation().y.abs());
    /// approx::assert_relative_eq!(problem.cost(0)?, 4.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_cost_model(mut self, cost_model: impl CostModel + 'static) -> Self {
        self.scorer = self.scorer.with_cost_model(cost_model);
        self
    }

    /// The candidates, in input order.
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # use nalgebra::Point3;
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0)], None)?;
    /// let problem = ViewProblem::try_new(vec![Candidate::new("c", Se3::identity())], camera, camera::PixelNoise::try_new(1.0)?, belief, points)?;
    /// assert_eq!(problem.candidates()[0].id, "c");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn candidates(&self) -> &[Candidate] {
        self.scorer.candidates()
    }

    /// The view scorer (candidates, camera, noise, points, cost model).
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let candidates = vec![Candidate::new("c", Se3::identity())];
    /// let problem = ViewProblem::try_new(candidates, camera, PixelNoise::try_new(0.5)?, belief, points)?;
    /// assert_eq!(problem.scorer().candidates()[0].id, "c");
    /// approx::assert_relative_eq!(problem.scorer().noise().sigma_px(), 0.5);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn scorer(&self) -> &ViewScorer {
        &self.scorer
    }

    /// Moves the candidates' ids out (see [`ViewScorer`]'s `take_candidate_ids`): only for
    /// a problem dropped next ([`ViewProblem::into_ranking`]).
    pub(crate) fn take_candidate_ids(&mut self) -> Vec<String> {
        self.scorer.take_candidate_ids()
    }

    /// The belief, prepared for scoring (its factor, and the mean it linearises at).
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let candidates = vec![Candidate::new("c", Se3::identity())];
    /// let problem = ViewProblem::try_new(candidates, camera, PixelNoise::try_new(0.5)?, belief, points)?;
    /// approx::assert_relative_eq!(problem.prepared_belief().prior_std()[0], 1e-2, max_relative = 1e-15);
    /// assert_eq!(problem.prepared_belief().mean(), problem.belief().mean());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn prepared_belief(&self) -> &PreparedBelief {
        &self.prepared
    }

    /// The camera model.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let candidates = vec![Candidate::new("c", Se3::identity())];
    /// let problem = ViewProblem::try_new(candidates, camera, PixelNoise::try_new(0.5)?, belief, points)?;
    /// assert_eq!(problem.camera(), &camera);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn camera(&self) -> &Camera {
        self.scorer.camera()
    }

    /// Pixel noise standard deviation, pixels.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let candidates = vec![Candidate::new("c", Se3::identity())];
    /// let problem = ViewProblem::try_new(candidates, camera, PixelNoise::try_new(0.5)?, belief, points)?;
    /// approx::assert_relative_eq!(problem.sigma_px(), 0.5);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn sigma_px(&self) -> f64 {
        self.scorer.noise().sigma_px()
    }

    /// The object-pose belief (mean `T_world_object`).
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let candidates = vec![Candidate::new("c", Se3::identity())];
    /// let problem = ViewProblem::try_new(candidates, camera, PixelNoise::try_new(0.5)?, belief, points)?;
    /// assert_eq!(problem.belief(), &belief);
    /// approx::assert_relative_eq!(problem.belief().mean().translation().z, 2.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn belief(&self) -> &PoseGaussian {
        &self.belief
    }

    /// The entropy that a ranking of this problem reports as `prior_entropy`, nats: the
    /// belief's, $\tfrac12\ln\det(2\pi e\,\Sigma)$; with a continuous symmetry the
    /// quotient's ([`fisher::symmetry::SymmetryQuotient::entropy_nats`]), which is what the
    /// gains reduce; with hypotheses the joint entropy of the merged set
    /// ([`crate::hypotheses::PoseHypotheses::entropy_nats_in`]).
    ///
    /// Errors: [`NbvError::InvalidCovariance`] when a quotient covariance cannot be
    /// factored (only by overflow).
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let candidates = vec![Candidate::new("c", Se3::identity())];
    /// let problem = ViewProblem::try_new(candidates, camera, PixelNoise::try_new(0.5)?, belief, points)?;
    /// assert_eq!(problem.prior_entropy_nats()?, belief.entropy_nats());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn prior_entropy_nats(&self) -> Result<f64, NbvError> {
        let quotient = self.scorer.symmetry_quotient();
        match self.prepared_hypotheses() {
            None => crate::symmetric::reported_entropy(quotient, &self.belief),
            Some(h) => h.merged.entropy_nats_in(quotient),
        }
    }

    /// The object points (object frame), with optional normals.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let candidates = vec![Candidate::new("c", Se3::identity())];
    /// let problem = ViewProblem::try_new(candidates, camera, PixelNoise::try_new(0.5)?, belief, points)?;
    /// assert_eq!(problem.points().ys(), [0.0, 0.2]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn points(&self) -> &ObjectPoints {
        self.scorer.points()
    }

    /// The current camera pose, if known (`None` until [`ViewProblem::with_current_view`]).
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let candidates = vec![Candidate::new("c", Se3::identity())];
    /// let problem = ViewProblem::try_new(candidates, camera, PixelNoise::try_new(0.5)?, belief, points)?;
    /// assert_eq!(problem.current_view(), None);
    /// let here = Se3::from_translation(Vector3::new(0.3, 0.0, 0.0));
    /// assert_eq!(problem.with_current_view(Some(here))?.current_view(), Some(&here));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn current_view(&self) -> Option<&Se3> {
        self.current_view.as_ref()
    }

    /// Nats of gain per unit of cost (0, pure information gain, until
    /// [`ViewProblem::with_lambda`]).
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let candidates = vec![Candidate::new("c", Se3::identity())];
    /// let problem = ViewProblem::try_new(candidates, camera, PixelNoise::try_new(0.5)?, belief, points)?;
    /// assert_eq!(problem.lambda(), 0.0);
    /// assert_eq!(problem.with_lambda(0.75)?.lambda(), 0.75);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// The cost of candidate `index` from the current view.
    ///
    /// Errors: an index out of range, or a cost model that returns NaN or
    /// an infinite value.
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # use nalgebra::Point3;
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0)], None)?;
    /// let problem = ViewProblem::try_new(vec![Candidate::new("c", Se3::identity())], camera, camera::PixelNoise::try_new(1.0)?, belief, points)?;
    /// // No current view: the weighted cost is 0.
    /// approx::assert_relative_eq!(problem.cost(0)?, 0.0);
    /// assert!(problem.cost(1).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn cost(&self, index: usize) -> Result<f64, NbvError> {
        self.scorer.cost(index, self.current_view.as_ref())
    }

    /// The Fisher information $J_v = \sum_i H_i^\top H_i / \sigma^2$ of candidate
    /// `index` over the points it sees, and how many it sees. $H_i$ is
    /// $\partial (u, v) / \partial \xi$ of the object pose $T_{wo} \cdot \mathrm{Exp}(\xi)$
    /// from the camera crate.
    ///
    /// Errors: an index out of range.
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # use nalgebra::Point3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// let points = ObjectPoints::try_new(&[Point3::origin()], None)?;
    /// let problem = ViewProblem::try_new(vec![Candidate::new("c", Se3::identity())], camera, camera::PixelNoise::try_new(2.0)?, belief, points)?;
    /// let (j, seen) = problem.view_information(0)?;
    /// assert_eq!(seen, 1);
    /// // du/dρx = f / z = 250 px/m, so J[0][0] = 250² / σ².
    /// approx::assert_relative_eq!(j[(0, 0)], 250.0 * 250.0 / 4.0, max_relative = 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn view_information(&self, index: usize) -> Result<(Matrix6<f64>, usize), NbvError> {
        let (j, seen, _) = self.accumulate(index)?;
        Ok((j, seen))
    }

    /// Per-view kernel at the belief mean: $J_v$, the seen count and the tally of the
    /// points not seen, by reason ([`ViewScorer::information`]).
    pub(crate) fn accumulate(
        &self,
        index: usize,
    ) -> Result<(Matrix6<f64>, usize, NotSeen), NbvError> {
        self.scorer.information(index, self.belief.mean())
    }
}
