//! `nbv-eval`: benchmark suites of nbv scenes. Every policy on every scene: the set of k
//! views it selects on the prior (gain, cost, score, a certificate and, when affordable,
//! the exhaustive optimum) and the simulated sense → update → stop loop it drives (views
//! to stop, final true error, NEES), one [`EvalRecord`] per scene × policy.
//!
//! This is the one runner behind `nbv eval` and the Python `nbv.suite`: a suite is read
//! with [`Suite::from_path`], one scene is what [`evaluate_scene`] runs (one worker task),
//! and [`run_suite`] runs them all on a pool, collecting the records in suite order.
//! Results do not depend on the thread count: scene i's seeds derive from the suite seed
//! and i only ([`scene_seed`]), and each scene runs serially. [`summary`] computes the
//! per-policy means and 95 % intervals of the Markdown table.
//!
//! Conventions are the workspace's (`docs/conventions.md`): SI units, nats, gains
//! ½·logdet(I + ΣJ) in the right-perturbation tangent ξ = [ρ; φ]. The suite format, the
//! policies and the record fields are described in `docs/eval.md`.
//!
//! ```
//! use nbv_eval::{EvalSpec, Policy, Suite, SuiteScene, run_suite};
//! let demo = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenes/demo.json");
//! let suite = Suite {
//!     name: "demo".into(),
//!     scenes: vec![SuiteScene { label: "demo.json".into(), path: demo.into() }],
//!     spec: EvalSpec { policies: vec![Policy::Greedy, Policy::Ring], ..EvalSpec::new(3)? },
//! };
//! let result = run_suite(&suite, 1)?;
//! let (greedy, ring) = (&result.records[0], &result.records[1]);
//! assert_eq!(greedy.selected.len(), 3);
//! // The certificate bounds every set of 3 views, the ring's too.
//! assert!(greedy.total_gain <= greedy.upper_bound && ring.total_gain <= ring.upper_bound);
//! approx::assert_relative_eq!(greedy.upper_bound, ring.upper_bound);
//! assert!(greedy.ratio_to_bound.unwrap() <= 1.0);
//! # Ok::<(), nbv_eval::EvalError>(())
//! ```

pub mod error;
mod oracle;
pub mod record;
mod run;
mod seeds;
pub mod suite;
pub mod summary;

pub use error::EvalError;
pub use record::{EvalRecord, NotComputed, SceneEvaluation, SceneFailure, SuiteResult};
pub use run::{evaluate_scene, run_suite, run_suite_with_progress, scene_seed};
pub use suite::{EvalSpec, Policy, Suite, SuiteManifest, SuiteScene};
