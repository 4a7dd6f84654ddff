//! `nbv`: next-best-view ranking and set selection for a camera looking at an
//! object whose pose is uncertain.
//!
//! The object pose is a Gaussian belief $T_{wo} = \bar T_{wo} \cdot \mathrm{Exp}(\xi)$,
//! $\xi = [\rho; \varphi] \sim \mathcal N(0, \Sigma)$ (translation first, right
//! perturbation, the project-wide convention). A candidate camera pose
//! `t_world_camera` sees some of the object's points; each seen point adds
//! $H_i^\top H_i / \sigma^2$ to the view's Fisher information $J_v$, and the view is
//! worth the expected entropy reduction
//!
//! $$
//! g(v) = \tfrac12 \log\det(I + \Sigma J_v) \quad \text{nats},
//! $$
//!
//! traded against a motion cost: $s(v) = g(v) - \lambda c(v)$.
//!
//! The crate is the ranking core a pose pipeline links; it has no file
//! formats and no command line. Its modules, in dependency order:
//!
//! - [`cost`]: [`cost::CostModel`], the weighted translation + rotation cost
//!   and closures;
//! - [`scorer`]: [`scorer::ViewScorer`], the one view scorer (candidates,
//!   camera, pixel noise, points, cost model) and the one ranking order
//!   ([`scorer::ranking_order`]: score descending, then id ascending);
//! - [`hypotheses`]: competing pose hypotheses (a weighted set of Gaussians), the bounds
//!   on what a view tells about which is true, merging under symmetries, Bayes' rule on
//!   the weights;
//! - [`problem`]: [`problem::ViewProblem`], a scorer with a belief, a current
//!   view and `lambda`, validated once;
//! - [`rank`]: every candidate scored and sorted, with the posterior standard
//!   deviation per axis and the reason when a view sees nothing; for "which view
//!   next?", [`problem::ViewProblem::rank_top`] ranks only the best `n` (the same views,
//!   bit for bit, without building and sorting the rest);
//! - [`select`]: greedy, lazy greedy and distorted greedy selection of `k`
//!   views, each with data-dependent upper bounds (certificates), and greedy
//!   selection along the path that visits them ([`select::path`]: cheapest insertion);
//! - [`parallel`]: [`parallel::Parallelism`], how many threads a run uses;
//! - [`progress`]: progress callbacks for long runs;
//! - [`viewpoints`]: candidate generators (look-at, view spheres).
//!
//! The active loop (sense → update → stop) is the crate `nbv-active`; the JSON
//! scene format and the generators are `nbv-scene`; the `nbv` command is
//! `nbv-cli`. See `docs/architecture.md`.
//!
//! Ranking and selection run in parallel over views (rayon, thread count
//! selectable) and are bit-identical to the serial path. Derivations:
//! `docs/derivations/view-selection.md`.
//!
//! ```
//! use approx::assert_relative_eq;
//! use camera::{Camera, ObjectPoints, PinholeIntrinsics};
//! use nalgebra::Point3;
//! use nbv::problem::{Candidate, ViewProblem};
//! use nbv::rank::RankOptions;
//! use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
//!
//! let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
//! // The object 2 m in front of the world origin, 1 cm / 0.01 rad standard deviation.
//! let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
//! let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(-0.1, 0.05, 0.0)], None)?;
//! let candidates = vec![
//!     Candidate::new("near", Se3::from_translation(Vector3::new(0.0, 0.0, 1.0))),
//!     Candidate::new("far", Se3::from_translation(Vector3::new(0.0, 0.0, -2.0))),
//! ];
//! let problem = ViewProblem::try_new(candidates, camera, camera::PixelNoise::try_new(1.0)?, belief, points)?;
//! let ranking = problem.rank(&RankOptions::default())?;
//! // Closer is more informative: pixels move twice as far per metre.
//! assert_eq!(ranking.views[0].id, "near");
//! assert!(ranking.views[0].gain_nats > ranking.views[1].gain_nats);
//! assert_relative_eq!(ranking.views[0].score, ranking.views[0].gain_nats);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod cost;
pub mod error;
pub mod hypotheses;
pub mod parallel;
mod prior;
pub mod problem;
pub mod progress;
pub mod rank;
pub mod scorer;
pub mod select;
mod symmetric;
mod top;
pub mod viewpoints;

pub use error::NbvError;
pub use symmetric::TANGENT_AXES;

/// Object symmetries and the quotient gain (the `fisher` crate's module, re-exported for the
/// crates that build scorers).
pub use fisher::symmetry;

/// The types a pipeline needs to rank views, in one import:
/// `use nbv::prelude::*;`.
pub mod prelude {
    pub use crate::NbvError;
    pub use crate::cost::{CostModel, WeightedMotionCost};
    pub use crate::parallel::Parallelism;
    pub use crate::problem::{Candidate, ViewProblem};
    pub use crate::progress::Progress;
    pub use crate::rank::{RankOptions, RankedView, Ranking};
    pub use crate::scorer::{NotSeen, PreparedBelief, ViewEvaluation, ViewScorer};
    pub use crate::select::{SelectOptions, Selection, SelectionAlgorithm};
}
