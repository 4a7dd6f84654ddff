//! What a suite run produces: one [`EvalRecord`] per scene × policy, and the scenes and
//! policies that could not be evaluated.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::{EvalError, Policy};

/// One scene × policy. Serialised with these field names (SI units, nats), the
/// `records[]` of `nbv eval --format json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalRecord {
    /// The scene as the suite names it (the manifest's path).
    pub scene: String,
    /// The scene's position in the suite (its seeds derive from it).
    pub scene_index: usize,
    /// The policy.
    pub policy: Policy,
    /// The requested set size.
    pub k: usize,
    /// Candidates in the scene.
    pub candidate_count: usize,
    /// The picked view ids in pick order (at most k; distorted greedy may stop early).
    pub selected: Vec<String>,
    /// `gain_by_k[j]`: the gain of the first j + 1 picks together, nats.
    pub gain_by_k: Vec<f64>,
    /// f(S) = ½ logdet(I + Σ Σ_{v∈S} J_v) of the picks, nats.
    pub total_gain: f64,
    /// c(S), the sum of the picks' costs from the current view.
    pub total_cost: f64,
    /// f(S) − λ·c(S).
    pub total_score: f64,
    /// The scene's certificate: an upper bound on the gain of any set of at most k views
    /// (the smaller of greedy's and distorted greedy's data-dependent bounds), nats. The same
    /// for every policy of a scene.
    pub upper_bound: f64,
    /// `total_gain / upper_bound` (a lower bound on the fraction of the optimal gain
    /// reached); `None` when the bound is 0 (no view sees the object).
    pub ratio_to_bound: Option<f64>,
    /// The largest gain of any k-subset, by enumeration, nats; `None` when C(n, k) is above
    /// the spec's `oracle_max_sets` or the oracle is not in the suite's policies.
    pub optimum: Option<f64>,
    /// The largest score of any k-subset (the oracle's objective), with `optimum`.
    pub optimum_score: Option<f64>,
    /// `total_gain / optimum`, when both are known and the optimum is positive.
    pub ratio_to_optimum: Option<f64>,
    /// Loop trials run.
    pub trials: usize,
    /// Views taken until the stopping rule fired, mean over trials.
    pub views_to_stop: f64,
    /// How many trials stopped for each reason (`direction_std_reached`, `view_budget`, …).
    pub stop_reasons: BTreeMap<String, usize>,
    /// Final true translation error ‖t̂ − t‖, metres, mean over trials.
    pub final_translation_error: f64,
    /// Final true rotation error (angle of R̂ᵀR), radians, mean over trials.
    pub final_rotation_error: f64,
    /// Final normalised estimation error squared (6 dof), mean over trials.
    pub mean_nees: f64,
    /// Wall time of this policy's selection and loop trials, seconds (the scene's shared
    /// preparation, reading and per-view information, is not included). The one field that
    /// depends on the machine and the thread count.
    pub seconds: f64,
}

/// A policy that was not run on a scene, and why (the oracle beyond its budget).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct NotComputed {
    /// The scene as the suite names it.
    pub scene: String,
    /// The scene's position in the suite.
    pub scene_index: usize,
    /// The policy.
    pub policy: Policy,
    /// Why, in words (`C(64, 4) = 635376 sets exceed the limit of 100000`).
    pub reason: String,
}

/// Everything one scene produced.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneEvaluation {
    /// One record per policy that ran, in the spec's policy order.
    pub records: Vec<EvalRecord>,
    /// Policies that were not run.
    pub not_computed: Vec<NotComputed>,
}

/// A scene that could not be evaluated.
#[derive(Debug)]
pub struct SceneFailure {
    /// The scene as the suite names it.
    pub scene: String,
    /// The scene's position in the suite.
    pub scene_index: usize,
    /// The file.
    pub path: PathBuf,
    /// What went wrong (it names the file and the field).
    pub error: EvalError,
}

/// The result of [`run_suite`](crate::run_suite): records of every scene that could be
/// evaluated, in suite order, and the failures.
#[derive(Debug, Default)]
pub struct SuiteResult {
    /// Scene × policy records, scene-major in suite order, policies in spec order.
    pub records: Vec<EvalRecord>,
    /// Policies that were not run, in suite order.
    pub not_computed: Vec<NotComputed>,
    /// Scenes that failed, in suite order; the others' records are kept.
    pub failures: Vec<SceneFailure>,
}
