//! The one view scorer: what a candidate view is worth under a belief.
//!
//! A [`ViewScorer`] holds what does not change while a robot re-plans: the
//! candidates, the camera, the pixel noise, the object's points and the cost
//! model. Given a belief (prepared once, [`ViewScorer::prepare`]) and the
//! camera's current pose it evaluates one view,
//!
//! $$
//! g(v) = \tfrac12 \log\det(I + \Sigma J_v), \quad c(v) = c_0(v) + m(T_{wc,v}, T_{wc,\text{now}}),
//! $$
//!
//! with $J_v$ from the fused kernel [`fisher::accumulate::view_information`] at the
//! belief mean, $c_0$ the candidate's fixed cost and $m$ the [`CostModel`]. Ranking
//! ([`crate::problem::ViewProblem::rank`]), set selection and every policy of the
//! active loop (crate `nbv-active`) score views through this type, and order them
//! with one rule, [`ranking_order`]: score descending, then id ascending.

use std::cmp::Ordering;
use std::fmt;
use std::sync::Arc;

use camera::{Camera, ObjectPoints, PixelNoise, ViewProjector};
use fisher::accumulate::{ViewInformation, view_information, view_information_occluded};
use fisher::symmetry::{ObjectSymmetries, SymmetryQuotient};
use mesh::{OcclusionScene, SupportedPoints};
use nalgebra::{Matrix6, Point3};
use pose_belief::{PoseGaussian, Se3};
use serde::{Deserialize, Serialize};

use crate::NbvError;
use crate::cost::{CostModel, WeightedMotionCost};
use crate::prior::{PreparedCovariance, kernel_information};
use crate::symmetric::{quotient_information, reported_std, scoring_covariance};

/// Tangent dimension of SE(3).
const DIM: usize = 6;

/// One candidate camera pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Unique id (the tie-break of every ordering).
    pub id: String,
    /// The camera pose: maps camera-frame (OpenCV optical) coordinates to world.
    pub t_world_camera: Se3,
    /// A cost of using this view wherever the camera is (e.g. seconds of capture),
    /// added to the motion cost; 0 unless set.
    pub fixed_cost: f64,
}

impl Candidate {
    /// A candidate from an id and a camera pose, with no fixed cost.
    ///
    /// ```
    /// use nbv::problem::Candidate;
    /// use pose_belief::{Se3, Vector3};
    /// let c = Candidate::new("front", Se3::from_translation(Vector3::new(0.0, 0.0, -1.0)));
    /// assert_eq!(c.id, "front");
    /// assert_eq!(c.t_world_camera.translation().z, -1.0);
    /// assert_eq!(c.fixed_cost, 0.0);
    /// ```
    pub fn new(id: impl Into<String>, t_world_camera: Se3) -> Self {
        Self {
            id: id.into(),
            t_world_camera,
            fixed_cost: 0.0,
        }
    }

    /// The same candidate with a fixed cost.
    ///
    /// ```
    /// use nbv::problem::Candidate;
    /// use pose_belief::Se3;
    /// assert_eq!(Candidate::new("a", Se3::identity()).with_fixed_cost(2.5).fixed_cost, 2.5);
    /// ```
    pub fn with_fixed_cost(mut self, fixed_cost: f64) -> Self {
        self.fixed_cost = fixed_cost;
        self
    }
}

/// Why a view sees no point: how many points failed each visibility test
/// (each point is counted under the first test it fails, in the camera
/// crate's order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct NotSeen {
    /// Points not beyond the near plane (including behind the camera).
    pub behind_near: usize,
    /// Points outside the lens distortion model's domain.
    pub outside_lens_domain: usize,
    /// Points projecting outside the image.
    pub outside_image: usize,
    /// Points whose normal faces away from the camera.
    pub back_facing: usize,
    /// Points that pass every test above but are hidden by occlusion (the object's
    /// own mesh or an occluder; [`ViewScorer::with_occlusion`]).
    pub occluded: usize,
}

impl NotSeen {
    /// A one-line human-readable reason, e.g.
    /// `"no point seen: 12 behind the near plane, 3 outside the image"`.
    ///
    /// ```
    /// use nbv::scorer::NotSeen;
    /// let reason = NotSeen { behind_near: 2, outside_image: 1, ..NotSeen::default() };
    /// assert_eq!(reason.describe(), "no point seen: 2 behind the near plane, 1 outside the image");
    /// let hidden = NotSeen { back_facing: 3, occluded: 4, ..NotSeen::default() };
    /// assert_eq!(hidden.describe(), "no point seen: 3 facing away, 4 hidden by occlusion");
    /// ```
    pub fn describe(&self) -> String {
        let parts: Vec<String> = [
            (self.behind_near, "behind the near plane"),
            (self.outside_lens_domain, "outside the lens domain"),
            (self.outside_image, "outside the image"),
            (self.back_facing, "facing away"),
            (self.occluded, "hidden by occlusion"),
        ]
        .iter()
        .filter(|(count, _)| *count > 0)
        .map(|(count, what)| format!("{count} {what}"))
        .collect();
        if parts.is_empty() {
            "no point seen: the object has no points".to_string()
        } else {
            format!("no point seen: {}", parts.join(", "))
        }
    }
}

/// Bounds on the mutual information between the hypothesis index and one view's
/// measurement, nats: `lower` (pairwise Bhattacharyya) ≤ I ≤ `upper` (pairwise KL) ≤ H(w).
/// Defined here, with the evaluation that carries it; the computation is
/// [`ViewScorer::hypothesis_mi`] in [`crate::hypotheses`]. Serialised as `{"lower": …, "upper": …}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HypothesisMi {
    /// The Bhattacharyya lower bound, nats.
    pub lower: f64,
    /// The Kullback–Leibler upper bound, nats.
    pub upper: f64,
}

/// The numbers of one view under one belief (no allocation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewEvaluation {
    /// Expected information gain $\tfrac12 \log\det(I + \Sigma J_v)$, nats (0 when
    /// nothing is seen).
    pub gain_nats: f64,
    /// The view's cost from the given camera pose: fixed cost plus motion cost.
    pub cost: f64,
    /// Object points the view sees at the belief mean.
    pub seen: usize,
    /// Object points that pass every visibility test except occlusion at the belief
    /// mean (0 without occlusion, [`ViewScorer::with_occlusion`]).
    pub hidden: usize,
    /// Posterior standard deviation per tangent axis after this view (the prior's
    /// when nothing is seen), metres then radians. With a continuous symmetry
    /// ([`ViewScorer::with_symmetries`]) the first $m$ entries are the quotient's coordinates,
    /// named by [`SymmetryQuotient::coordinate_names`], and the rest are 0.
    pub posterior_std: [f64; DIM],
    /// Why the view sees nothing (`None` when it sees at least one point).
    pub not_seen: Option<NotSeen>,
    /// With competing pose hypotheses ([`ViewProblem::with_hypotheses`](crate::problem::ViewProblem::with_hypotheses)):
    /// the bounds on what the view tells about which is true, whose lower bound
    /// `gain_nats` includes. `None` for a single Gaussian.
    pub hypothesis_mi: Option<HypothesisMi>,
}

impl ViewEvaluation {
    /// `gain_nats − lambda · cost`.
    ///
    /// ```
    /// use nbv::scorer::ViewEvaluation;
    /// let e = ViewEvaluation { gain_nats: 2.0, cost: 0.5, seen: 3, hidden: 0, posterior_std: [0.0; 6], not_seen: None, hypothesis_mi: None };
    /// assert_eq!(e.score(2.0), 1.0);
    /// ```
    pub fn score(&self, lambda: f64) -> f64 {
        self.gain_nats - lambda * self.cost
    }
}

/// A belief prepared for scoring: its covariance factored once, so that every
/// view scored under it pays only for its own $6 \times 6$ update.
///
/// Build one with [`ViewScorer::prepare`].
#[derive(Debug, Clone, Copy)]
pub struct PreparedBelief {
    mean: Se3,
    prior: PreparedCovariance,
    /// The quotient the covariance was carried into (`None`: the full tangent).
    quotient: Option<SymmetryQuotient>,
}

impl PreparedBelief {
    /// The belief's mean `T_world_object`, where views are linearised.
    ///
    /// ```
    /// use nbv::scorer::PreparedBelief;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// let prepared = PreparedBelief::try_new(&belief)?;
    /// assert_eq!(prepared.mean().translation().z, 2.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn mean(&self) -> &Se3 {
        &self.mean
    }

    /// Prepares `belief` (factors its covariance).
    ///
    /// Errors: a covariance the gain cannot factor.
    ///
    /// ```
    /// use nbv::scorer::PreparedBelief;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 4e-4)?;
    /// let prepared = PreparedBelief::try_new(&belief)?;
    /// approx::assert_relative_eq!(prepared.prior_std()[0], 0.02, max_relative = 1e-15);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn try_new(belief: &PoseGaussian) -> Result<Self, NbvError> {
        Self::try_new_in(belief, None)
    }

    /// Prepares `belief` for a scorer with the quotient `quotient` (its covariance carried
    /// into the quotient first; `None` is [`PreparedBelief::try_new`]).
    fn try_new_in(
        belief: &PoseGaussian,
        quotient: Option<&SymmetryQuotient>,
    ) -> Result<Self, NbvError> {
        Ok(Self {
            mean: *belief.mean(),
            prior: PreparedCovariance::new(&scoring_covariance(quotient, belief.covariance()))?,
            quotient: quotient.copied(),
        })
    }

    /// The prior standard deviation per tangent axis, metres then radians.
    ///
    /// ```
    /// use nbv::scorer::PreparedBelief;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-2)?;
    /// approx::assert_relative_eq!(PreparedBelief::try_new(&belief)?.prior_std()[5], 0.1, max_relative = 1e-15);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn prior_std(&self) -> [f64; DIM] {
        reported_std(self.quotient.as_ref(), self.prior.std())
    }

    /// The names of [`PreparedBelief::prior_std`]'s entries (and of every posterior
    /// standard deviation scored against this belief): `rho_x` … `phi_z`, or the symmetry
    /// quotient's coordinates followed by `None`.
    ///
    /// ```
    /// use nbv::scorer::PreparedBelief;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-2)?;
    /// assert_eq!(PreparedBelief::try_new(&belief)?.std_axes()[3], Some("phi_x"));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn std_axes(&self) -> [Option<&'static str>; DIM] {
        crate::symmetric::reported_axes(self.quotient.as_ref())
    }
}

/// The one view scorer: candidates, camera, pixel noise, object points and a
/// cost model, validated once.
#[derive(Clone)]
pub struct ViewScorer {
    candidates: Vec<Candidate>,
    /// `id_rank[v]`: position of candidate `v`'s id in ascending id order.
    id_rank: Vec<usize>,
    camera: Camera,
    noise: PixelNoise,
    points: ObjectPoints,
    cost_model: Arc<dyn CostModel>,
    /// The object's symmetries, as given.
    symmetries: ObjectSymmetries,
    /// The quotient by the object's continuous symmetries (`None`: the ordinary gain).
    symmetry: Option<SymmetryQuotient>,
    /// What can hide object points (`None`, or never an empty scene: the
    /// occlusion-free fast path).
    occlusion: Option<Arc<OcclusionScene>>,
    /// The points' supporting planes for `occlusion`'s object mesh (built with it), so
    /// that supported points skip the ray cast against the object's own mesh.
    supported: Arc<SupportedPoints>,
}

impl fmt::Debug for ViewScorer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ViewScorer")
            .field("candidates", &self.candidates.len())
            .field("camera", &self.camera)
            .field("noise", &self.noise)
            .field("points", &self.points.len())
            .field("occlusion", &self.occlusion.is_some())
            .finish_non_exhaustive()
    }
}

pub(crate) fn check_pose(what: impl FnOnce() -> String, t: &Se3) -> Result<(), NbvError> {
    // The rotation matrix's entries are quadratic in the unit quaternion's, so a finite
    // quaternion is a finite matrix: test the four numbers instead of building the nine.
    let finite = t.translation().iter().all(|v| v.is_finite())
        && t.rotation().quaternion_wxyz().iter().all(|v| v.is_finite());
    if finite {
        Ok(())
    } else {
        Err(NbvError::NonFinitePose { what: what() })
    }
}

impl ViewScorer {
    /// Validates and builds a scorer with the default [`WeightedMotionCost`]
    /// (1 per metre, 0 per radian, as a scene file without a `cost` object).
    ///
    /// Errors: no candidates, duplicate ids, a non-finite candidate pose or
    /// fixed cost, no object points.
    ///
    /// ```
    /// use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// use nalgebra::Point3;
    /// use nbv::problem::Candidate;
    /// use nbv::scorer::ViewScorer;
    /// use pose_belief::Se3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 2.0)], None)?;
    /// let noise = PixelNoise::try_new(1.0)?;
    /// let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, noise, points.clone())?;
    /// assert_eq!(scorer.candidates().len(), 1);
    /// let twice = vec![Candidate::new("c", Se3::identity()), Candidate::new("c", Se3::identity())];
    /// assert!(ViewScorer::try_new(twice, camera, noise, points).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn try_new(
        candidates: Vec<Candidate>,
        camera: Camera,
        noise: PixelNoise,
        points: ObjectPoints,
    ) -> Result<Self, NbvError> {
        if candidates.is_empty() {
            return Err(NbvError::EmptyCandidates);
        }
        if points.is_empty() {
            return Err(NbvError::EmptyObjectPoints);
        }
        for (i, c) in candidates.iter().enumerate() {
            check_pose(
                || format!("candidates[{i}].t_world_camera (id {:?})", c.id),
                &c.t_world_camera,
            )?;
            if !c.fixed_cost.is_finite() {
                return Err(NbvError::NonFiniteCost {
                    id: c.id.clone(),
                    value: c.fixed_cost,
                });
            }
        }
        let id_rank = id_ranks(candidates.iter().map(|c| c.id.as_str()))?;
        Ok(Self {
            candidates,
            id_rank,
            camera,
            noise,
            points,
            cost_model: Arc::new(WeightedMotionCost::default()),
            symmetries: ObjectSymmetries::none(),
            symmetry: None,
            occlusion: None,
            supported: Arc::new(SupportedPoints::default()),
        })
    }

    /// The same scorer with another motion cost model.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::{Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 2.0)], None)?;
    /// let up = Candidate::new("up", Se3::from_translation(Vector3::new(0.0, -0.4, 0.0))).with_fixed_cost(1.0);
    /// let scorer = ViewScorer::try_new(vec![up], camera, PixelNoise::try_new(1.0)?, points)?
    ///     .with_cost_model(|t: &Se3, _now: Option<&Se3>| 10.0 * t.translation().y.abs());
    /// // The fixed cost plus the model's 4.
    /// approx::assert_relative_eq!(scorer.cost(0, None)?, 5.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_cost_model(self, cost_model: impl CostModel + 'static) -> Self {
        self.with_shared_cost_model(Arc::new(cost_model))
    }

    /// The same scorer with a shared motion cost model.
    ///
    /// ```
    /// # use std::sync::Arc;
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use nbv::cost::{CostModel, WeightedMotionCost};
    /// # use pose_belief::{Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 2.0)], None)?;
    /// let model: Arc<dyn CostModel> = Arc::new(WeightedMotionCost::new(2.0, 0.0)?);
    /// let side = Candidate::new("side", Se3::from_translation(Vector3::new(0.5, 0.0, 0.0)));
    /// let scorer = ViewScorer::try_new(vec![side], camera, PixelNoise::try_new(1.0)?, points)?
    ///     .with_shared_cost_model(model);
    /// approx::assert_relative_eq!(scorer.cost(0, Some(&Se3::identity()))?, 1.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_shared_cost_model(mut self, cost_model: Arc<dyn CostModel>) -> Self {
        self.cost_model = cost_model;
        self
    }

    /// The same scorer for an object with `symmetries`: with a continuous symmetry every gain,
    /// posterior standard deviation and set gain is taken modulo it,
    /// $\tfrac12\log\det(I + P\Sigma P^\top I_v)$ with $I_v$ the efficient information
    /// (`fisher::symmetry`, `docs/derivations/symmetry.md`); discrete symmetries alone leave
    /// the gain unchanged. [`ObjectSymmetries::none`] restores the ordinary gain.
    ///
    /// Errors: continuous axes no bounded object has together
    /// ([`NbvError::InvalidSymmetries`]).
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::{Point3, Vector3};
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// // A ring of points about the object's z axis, seen along that axis.
    /// let ring: Vec<Point3<f64>> = (0..12)
    ///     .map(|k| { let a = k as f64 * std::f64::consts::TAU / 12.0; Point3::new(0.05 * a.cos(), 0.05 * a.sin(), 0.0) })
    ///     .collect();
    /// let points = ObjectPoints::try_new(&ring, None)?;
    /// let plain = ViewScorer::try_new(vec![Candidate::new("top", Se3::identity())], camera, PixelNoise::try_new(1.0)?, points)?;
    /// let can = ObjectSymmetries::try_new(vec![ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?], vec![])?;
    /// let symmetric = plain.clone().with_symmetries(&can)?;
    /// let mut sigma = Matrix6::identity() * 1e-4;
    /// sigma[(5, 5)] = 1.0; // the spin about the axis is unknown
    /// let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 0.5)), sigma)?;
    /// let g_plain = plain.evaluate(&plain.prepare(&belief)?, 0, None)?.gain_nats;
    /// let g_sym = symmetric.evaluate(&symmetric.prepare(&belief)?, 0, None)?.gain_nats;
    /// // The plain gain counts nats for the spin, which no view can learn on a ring.
    /// assert!(g_plain > g_sym + 1.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_symmetries(mut self, symmetries: &ObjectSymmetries) -> Result<Self, NbvError> {
        self.symmetry = symmetries
            .quotient()
            .map_err(|source| NbvError::InvalidSymmetries { source })?;
        self.symmetries = symmetries.clone();
        Ok(self)
    }

    /// The object's symmetries ([`ObjectSymmetries::none`] unless set).
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::Se3;
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 2.0)], None)?;
    /// let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(1.0)?, points)?;
    /// assert!(scorer.symmetries().is_empty());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn symmetries(&self) -> &ObjectSymmetries {
        &self.symmetries
    }

    /// The quotient every gain is taken in, `None` without a continuous symmetry.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::Se3;
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 2.0)], None)?;
    /// let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(1.0)?, points)?;
    /// assert!(scorer.symmetry_quotient().is_none());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn symmetry_quotient(&self) -> Option<&SymmetryQuotient> {
        self.symmetry.as_ref()
    }

    /// The same scorer with occlusion: a point is seen only when, besides the
    /// visibility tests, nothing in `occlusion` crosses the open segment from it to the
    /// camera centre, with the object at the belief mean (the object's own mesh, mesh
    /// occluders, planes). Points hidden this way are counted in
    /// [`ViewEvaluation::hidden`]. An empty scene ([`OcclusionScene::is_empty`]) keeps
    /// the occlusion-free fast path, as does never calling this. The points' supporting
    /// planes against the object's own mesh ([`OcclusionScene::supported_points`]) are
    /// found here, once: a point whose tangent plane supports the mesh skips the ray cast
    /// against it, with the same answer.
    ///
    /// ```
    /// # use std::sync::Arc;
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::{Point3, Vector3};
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// use mesh::{OcclusionScene, Plane};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// // Two points on the optical axis of a camera at the origin, at z = 2 m and z = 3 m.
    /// let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 2.0), Point3::new(0.0, 0.0, 3.0)], None)?;
    /// let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(1.0)?, points)?;
    /// // A wall at z = 2.5 m, its free side towards the camera.
    /// let mut wall = OcclusionScene::new(1e-9);
    /// wall.add_plane(Plane::try_new(Point3::new(0.0, 0.0, 2.5), -Vector3::z())?);
    /// let occluded = scorer.clone().with_occlusion(Arc::new(wall));
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// let e = occluded.evaluate(&occluded.prepare(&belief)?, 0, None)?;
    /// assert_eq!((e.seen, e.hidden), (1, 1));
    /// assert!(scorer.evaluate(&scorer.prepare(&belief)?, 0, None)?.gain_nats > e.gain_nats);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_occlusion(mut self, occlusion: Arc<OcclusionScene>) -> Self {
        self.supported = Arc::new(match self.points.normals() {
            Some(_) if !occlusion.is_empty() => occlusion.supported_points(
                (0..self.points.len())
                    .filter_map(|i| Some((self.points.point(i)?, self.points.normal(i)?))),
            ),
            _ => SupportedPoints::default(),
        });
        self.occlusion = (!occlusion.is_empty()).then_some(occlusion);
        self
    }

    /// The occlusion scene views are scored with (`None` without one, or when the one
    /// given was empty).
    ///
    /// ```
    /// # use std::sync::Arc;
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::Se3;
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 2.0)], None)?;
    /// let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(1.0)?, points)?;
    /// assert!(scorer.occlusion().is_none());
    /// let empty = scorer.with_occlusion(Arc::new(mesh::OcclusionScene::new(1e-9)));
    /// assert!(empty.occlusion().is_none()); // nothing can hide: the fast path
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn occlusion(&self) -> Option<&Arc<OcclusionScene>> {
        self.occlusion.as_ref()
    }

    /// The candidates, in input order.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::{Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let candidates = ["b", "a"].map(|id| Candidate::new(id, Se3::from_translation(Vector3::new(0.0, 0.0, -1.0)))).to_vec();
    /// let scorer = ViewScorer::try_new(candidates, camera, PixelNoise::try_new(0.5)?, points)?;
    /// let ids: Vec<&str> = scorer.candidates().iter().map(|c| c.id.as_str()).collect();
    /// assert_eq!(ids, ["b", "a"]); // as given, not sorted by id
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn candidates(&self) -> &[Candidate] {
        &self.candidates
    }

    /// The camera model.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::{Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let candidates = ["b", "a"].map(|id| Candidate::new(id, Se3::from_translation(Vector3::new(0.0, 0.0, -1.0)))).to_vec();
    /// let scorer = ViewScorer::try_new(candidates, camera, PixelNoise::try_new(0.5)?, points)?;
    /// assert_eq!(scorer.camera(), &camera);
    /// assert_eq!((scorer.camera().intrinsics().fx(), scorer.camera().intrinsics().fy()), (500.0, 510.0));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The pixel noise.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::{Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let candidates = ["b", "a"].map(|id| Candidate::new(id, Se3::from_translation(Vector3::new(0.0, 0.0, -1.0)))).to_vec();
    /// let scorer = ViewScorer::try_new(candidates, camera, PixelNoise::try_new(0.5)?, points)?;
    /// approx::assert_relative_eq!(scorer.noise().inverse_variance(), 4.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn noise(&self) -> PixelNoise {
        self.noise
    }

    /// The object points (object frame), with optional normals.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::{Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let candidates = ["b", "a"].map(|id| Candidate::new(id, Se3::from_translation(Vector3::new(0.0, 0.0, -1.0)))).to_vec();
    /// let scorer = ViewScorer::try_new(candidates, camera, PixelNoise::try_new(0.5)?, points)?;
    /// assert_eq!(scorer.points().len(), 2);
    /// assert_eq!((scorer.points().xs()[0], scorer.points().ys()[1]), (0.1, 0.2));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn points(&self) -> &ObjectPoints {
        &self.points
    }

    /// The motion cost model ([`WeightedMotionCost`]'s
    /// defaults unless replaced: 1 per metre, 0 per radian).
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::{Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 510.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(0.0, 0.2, 0.0)], None)?;
    /// # let candidates = ["b", "a"].map(|id| Candidate::new(id, Se3::from_translation(Vector3::new(0.0, 0.0, -1.0)))).to_vec();
    /// let scorer = ViewScorer::try_new(candidates, camera, PixelNoise::try_new(0.5)?, points)?;
    /// let start = Se3::from_translation(Vector3::new(3.0, 4.0, -1.0));
    /// let to = &scorer.candidates()[0].t_world_camera;
    /// approx::assert_relative_eq!(scorer.cost_model().cost(to, Some(&start)), 5.0);
    /// approx::assert_relative_eq!(scorer.cost_model().cost(to, None), 0.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn cost_model(&self) -> &Arc<dyn CostModel> {
        &self.cost_model
    }

    /// Prepares a belief for scoring ([`PreparedBelief::try_new`]; with a symmetry, its
    /// covariance carried into the quotient first).
    ///
    /// Errors: a covariance the gain cannot factor.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 2.0)], None)?;
    /// let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(1.0)?, points)?;
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-2)?;
    /// approx::assert_relative_eq!(scorer.prepare(&belief)?.prior_std()[0], 0.1, max_relative = 1e-15);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn prepare(&self, belief: &PoseGaussian) -> Result<PreparedBelief, NbvError> {
        PreparedBelief::try_new_in(belief, self.symmetry.as_ref())
    }

    /// Moves every candidate's id out (input order), leaving empty ids behind: only for a
    /// scorer that is dropped next ([`ViewProblem::into_ranking`](crate::problem::ViewProblem::into_ranking)).
    pub(crate) fn take_candidate_ids(&mut self) -> Vec<String> {
        self.candidates
            .iter_mut()
            .map(|c| std::mem::take(&mut c.id))
            .collect()
    }

    fn candidate(&self, index: usize) -> Result<&Candidate, NbvError> {
        // A match, not `ok_or`: that builds (and drops) the error on every call, twice
        // per view scored (`information` and `cost`), ~0.6 % of a 6-point ranking.
        match self.candidates.get(index) {
            Some(candidate) => Ok(candidate),
            None => Err(NbvError::IndexOutOfRange {
                index,
                len: self.candidates.len(),
            }),
        }
    }

    /// The cost of candidate `index` with the camera at `current`: its fixed
    /// cost plus the motion cost.
    ///
    /// Errors: an index out of range, or a cost that is NaN or infinite.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::{Se3, Vector3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 2.0)], None)?;
    /// let side = Candidate::new("side", Se3::from_translation(Vector3::new(0.5, 0.0, 0.0)));
    /// let scorer = ViewScorer::try_new(vec![side], camera, PixelNoise::try_new(1.0)?, points)?;
    /// // Default weights: 1 per metre; no current pose, no motion cost.
    /// approx::assert_relative_eq!(scorer.cost(0, Some(&Se3::identity()))?, 0.5);
    /// assert_eq!(scorer.cost(0, None)?, 0.0);
    /// assert!(scorer.cost(1, None).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn cost(&self, index: usize, current: Option<&Se3>) -> Result<f64, NbvError> {
        let candidate = self.candidate(index)?;
        let value = candidate.fixed_cost + self.cost_model.cost(&candidate.t_world_camera, current);
        if value.is_finite() {
            Ok(value)
        } else {
            Err(NbvError::NonFiniteCost {
                id: candidate.id.clone(),
                value,
            })
        }
    }

    /// The Fisher information $J_v = \sum_i H_i^\top H_i / \sigma^2$ of candidate
    /// `index` at the object pose `t_world_object`, the seen count and the tally of
    /// the points not seen, by reason (with occlusion, [`NotSeen::occluded`] counts the
    /// points hidden). Allocation-free without occlusion: projection, visibility,
    /// Jacobian and accumulation are [`fisher::accumulate::view_information`], the one
    /// fused kernel over the camera crate's model; with occlusion
    /// ([`ViewScorer::with_occlusion`]) they are
    /// [`fisher::accumulate::view_information_occluded`] with the scene's per-view
    /// query at `t_world_object` and the candidate's camera centre.
    ///
    /// Errors: an index out of range, a pose the camera cannot use.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::{Se3, Vector3};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let points = ObjectPoints::try_new(&[Point3::origin()], None)?;
    /// let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(2.0)?, points)?;
    /// let (j, seen, _) = scorer.information(0, &Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)))?;
    /// assert_eq!(seen, 1);
    /// // du/dρx = f / z = 250 px/m, so J[0][0] = 250² / σ².
    /// approx::assert_relative_eq!(j[(0, 0)], 250.0 * 250.0 / 4.0, max_relative = 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn information(
        &self,
        index: usize,
        t_world_object: &Se3,
    ) -> Result<(Matrix6<f64>, usize, NotSeen), NbvError> {
        let candidate = self.candidate(index)?;
        let info = self.view_information(candidate, index, t_world_object)?;
        Ok((info.information, info.seen, not_seen(&info)))
    }

    /// [`ViewScorer::information`]'s kernel result for `candidate` (index `index`), left
    /// where it was built: `evaluate` reads J from it by reference. Inlined: as a call,
    /// its 340-byte `Result` was copied out per view.
    #[inline(always)]
    fn view_information(
        &self,
        candidate: &Candidate,
        index: usize,
        t_world_object: &Se3,
    ) -> Result<ViewInformation, NbvError> {
        let view = ViewProjector::try_new(&self.camera, &candidate.t_world_camera, t_world_object)
            .map_err(|e| NbvError::NonFinitePose {
                what: format!("candidates[{index}].t_world_camera: {e}"),
            })?;
        Ok(match &self.occlusion {
            None => view_information(&view, &self.points, self.noise),
            Some(occlusion) => {
                let c_world = Point3::from(*candidate.t_world_camera.translation());
                let occluded = occlusion.view(t_world_object, &c_world);
                let supported = &self.supported;
                view_information_occluded(&view, &self.points, self.noise, |i, p_object| {
                    occluded
                        .blocker_supported(p_object, supported.get(i))
                        .is_some()
                })
            }
        })
    }

    /// Evaluates candidate `index` under `belief` with the camera at `current`.
    ///
    /// Errors: an index out of range; a cost that is not finite; an
    /// information matrix or gain that cannot be computed (naming the view).
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let points = ObjectPoints::try_new(&[Point3::origin()], None)?;
    /// let candidates = vec![Candidate::new("front", Se3::identity())];
    /// let scorer = ViewScorer::try_new(candidates, camera, PixelNoise::try_new(1.0)?, points)?;
    /// let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// let e = scorer.evaluate(&scorer.prepare(&belief)?, 0, None)?;
    /// // J has rank 2 with J[0][0] = J[1][1] = 250², so g = ½·2·ln(1 + 1e-4 · 250²).
    /// approx::assert_relative_eq!(e.gain_nats, (1.0 + 6.25f64).ln(), max_relative = 1e-12);
    /// assert_eq!(e.seen, 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn evaluate(
        &self,
        belief: &PreparedBelief,
        index: usize,
        current: Option<&Se3>,
    ) -> Result<ViewEvaluation, NbvError> {
        if belief.quotient != self.symmetry {
            return Err(NbvError::SymmetryMismatch);
        }
        let candidate = self.candidate(index)?;
        let info = self.view_information(candidate, index, &belief.mean)?;
        let cost = self.cost(index, current)?;
        let (seen, hidden) = (info.seen, info.hidden);
        if seen == 0 {
            return Ok(ViewEvaluation {
                gain_nats: 0.0,
                cost,
                seen,
                hidden,
                posterior_std: belief.prior_std(),
                not_seen: Some(not_seen(&info)),
                hypothesis_mi: None,
            });
        }
        let id = &candidate.id;
        let j = kernel_information(id, index, &info.information)?;
        // The symmetry hook: J_v into the quotient. Without a symmetry the kernel's J is
        // scored where it is (moving it through the hook cost two 288-byte copies).
        let quotient_j;
        let j = match self.symmetry.as_ref() {
            None => &j,
            Some(q) => {
                quotient_j = quotient_information(q, id, index, &j)?;
                &quotient_j
            }
        };
        let (gain_nats, posterior_std) =
            belief
                .prior
                .score_view(j)
                .map_err(|source| NbvError::GainNotComputable {
                    view: format!("candidate {id:?} (index {index})"),
                    source,
                })?;
        if !gain_nats.is_finite() {
            return Err(NbvError::NonFiniteGain {
                id: id.clone(),
                index,
                value: gain_nats,
            });
        }
        Ok(ViewEvaluation {
            gain_nats,
            cost,
            seen,
            hidden,
            posterior_std: reported_std(self.symmetry.as_ref(), posterior_std),
            not_seen: None,
            hypothesis_mi: None,
        })
    }

    /// Compares candidates `a` and `b` by their scores with the one ranking rule
    /// ([`ranking_order`]): `Less` when `a` ranks first.
    ///
    /// ```
    /// # use std::cmp::Ordering;
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// # use pose_belief::Se3;
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 2.0)], None)?;
    /// let candidates = vec![Candidate::new("b", Se3::identity()), Candidate::new("a", Se3::identity())];
    /// let scorer = ViewScorer::try_new(candidates, camera, PixelNoise::try_new(1.0)?, points)?;
    /// // A tie goes to the smaller id, "a" (index 1).
    /// assert_eq!(scorer.compare(1, 0.5, 0, 0.5), Ordering::Less);
    /// assert_eq!(scorer.compare(1, 0.4, 0, 0.5), Ordering::Greater);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn compare(&self, a: usize, score_a: f64, b: usize, score_b: f64) -> Ordering {
        score_b
            .total_cmp(&score_a)
            .then_with(|| self.id_rank[a].cmp(&self.id_rank[b]))
    }
}

/// The tally of a view's points not seen, by reason, from its kernel result.
fn not_seen(info: &ViewInformation) -> NotSeen {
    NotSeen {
        behind_near: info.behind_near,
        outside_lens_domain: info.outside_lens_domain,
        outside_image: info.outside_image,
        back_facing: info.back_facing,
        occluded: info.hidden,
    }
}

/// The one ranking order of `(score, id)` pairs: score descending
/// (`f64::total_cmp`, so the order is total), then id ascending.
///
/// ```
/// use std::cmp::Ordering;
/// use nbv::scorer::ranking_order;
/// assert_eq!(ranking_order((2.0, "b"), (1.0, "a")), Ordering::Less);
/// assert_eq!(ranking_order((1.0, "a"), (1.0, "b")), Ordering::Less);
/// ```
pub fn ranking_order(a: (f64, &str), b: (f64, &str)) -> Ordering {
    b.0.total_cmp(&a.0).then_with(|| a.1.cmp(b.1))
}

/// Position of each id in ascending order; errors on duplicates.
pub(crate) fn id_ranks<'s>(ids: impl Iterator<Item = &'s str>) -> Result<Vec<usize>, NbvError> {
    let ids: Vec<&str> = ids.collect();
    // Ids already in strictly ascending order (the default ids, and generated scenes') are
    // their own ranks, with no duplicate: one pass instead of a sort of 10 000 strings
    // (about 150 instructions an id, on every `nbv.rank` call).
    if ids.windows(2).all(|w| w[0] < w[1]) {
        return Ok((0..ids.len()).collect());
    }
    let mut order: Vec<usize> = (0..ids.len()).collect();
    order.sort_unstable_by(|&a, &b| ids[a].cmp(ids[b]));
    let mut rank = vec![0; ids.len()];
    for (position, window) in order.windows(2).enumerate() {
        if ids[window[0]] == ids[window[1]] {
            return Err(NbvError::DuplicateCandidateId {
                id: ids[window[0]].to_string(),
                first: window[0].min(window[1]),
                second: window[0].max(window[1]),
            });
        }
        rank[window[1]] = position + 1;
    }
    Ok(rank)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn id_ranks_of_sorted_and_shuffled_ids() {
        let ranks = |ids: &[&str]| id_ranks(ids.iter().copied()).map_err(|e| e.to_string());
        // Already ascending: the fast path.
        assert_eq!(ranks(&["a", "b", "c"]), Ok(vec![0, 1, 2]));
        // Not ascending: the sort.
        assert_eq!(ranks(&["c", "a", "b"]), Ok(vec![2, 0, 1]));
        // Equal neighbours are not ascending, so duplicates reach the sort's check.
        assert!(ranks(&["a", "a", "b"]).is_err());
        assert!(ranks(&["b", "a", "b"]).is_err());
        assert_eq!(ranks(&[]), Ok(vec![]));
    }
}
