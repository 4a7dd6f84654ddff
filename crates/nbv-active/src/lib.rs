//! `nbv-active`: the sense → update → stop loop of active perception for a
//! Gaussian pose belief.
//!
//! The loop asks the ranking core (crate `nbv`) what each view is worth, takes
//! one, measures, updates the belief and checks whether it may stop:
//!
//! - [`estimate`]: the Gauss–Newton (optionally Huber-robust) MAP update of the
//!   belief from pixel measurements, and the Laplace adapter that gives a PnP or
//!   learned pose estimate a covariance;
//! - [`policy`]: view-selection policies over the one view scorer
//!   ([`nbv::scorer::ViewScorer`]), with the ranking core's tie rule;
//! - [`sensor`]: where measurements come from, including a seeded simulated camera;
//! - [`stopping`]: stopping rules (direction standard deviations, success
//!   probability with bounds, view and cost budgets) and their statistics;
//! - [`active_loop`]: [`active_loop::ActiveLoop`], the loop itself and its log;
//! - [`simulate`]: many seeded trials with summary statistics.
//!
//! Conventions are `pose-belief`'s: tangent ξ = [ρ; φ], right perturbation
//! $T = \bar T \cdot \mathrm{Exp}(\xi)$. Derivations:
//! `docs/derivations/estimation-and-stopping.md`.
//!
//! ```
//! use nbv_active::active_loop::ActiveLoop;
//! use nbv_active::policy::InformationGreedy;
//! use nbv_active::sensor::SimulatedSensor;
//! use nbv_active::simulate::LoopScene;
//! use nbv_active::stopping::StoppingRule;
//!
//! let scene = LoopScene::standard()?;
//! let scorer = scene.scorer()?;
//! let mut sensor = SimulatedSensor::new(&scene.camera, &scene.points, *scene.prior.mean(), 1.0, 7);
//! let log = ActiveLoop::new(&scorer).run(
//!     &scene.prior,
//!     &mut InformationGreedy,
//!     &StoppingRule::MaxViews { views: 3 },
//!     &mut sensor,
//! )?;
//! assert_eq!(log.steps.len(), 3);
//! // Every view taken lowers the entropy.
//! assert!(log.steps.iter().all(|s| s.entropy_after_nats < s.entropy_before_nats));
//! # Ok::<(), nbv_active::ActiveError>(())
//! ```

pub mod active_loop;
pub mod error;
pub mod estimate;
pub mod hypotheses;
pub mod policy;
pub mod sensor;
pub mod simulate;
pub mod stopping;

pub use error::ActiveError;
