//! The ranking core's error type.

use thiserror::Error;

/// Magnitudes from which [`short_number`] writes an exponent.
const EXPONENT_ABOVE: f64 = 1e15;
const EXPONENT_BELOW: f64 = 1e-5;

/// A number as messages write it: plainly (`2`, `0.25`) in the everyday range, with an
/// exponent (`1e308`, `1e-300`) outside it, where `{}` would print 309 digits.
///
/// ```
/// use nbv::error::short_number;
/// assert_eq!(short_number(2.0), "2");
/// assert_eq!(short_number(-0.25), "-0.25");
/// assert_eq!(short_number(1e308), "1e308");
/// assert_eq!(short_number(-1.5e-300), "-1.5e-300");
/// assert_eq!(short_number(f64::INFINITY), "inf");
/// ```
pub fn short_number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (EXPONENT_BELOW..EXPONENT_ABOVE).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Errors from building, ranking or selecting viewpoint problems.
///
/// Errors of the crates below (`fisher`, `camera`) are kept as the
/// [`source`](std::error::Error::source) of the variant that wraps them.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum NbvError {
    /// The candidate set is empty.
    #[error("the candidate set is empty: there is nothing to rank")]
    EmptyCandidates,

    // --- ranking / selection ---
    /// Two candidates share an id (ids are the tie-break, so they must be unique).
    #[error("candidate id {id:?} is used twice (candidates {first} and {second})")]
    DuplicateCandidateId {
        /// The repeated id.
        id: String,
        /// Index of the first candidate with the id.
        first: usize,
        /// Index of the second candidate with the id.
        second: usize,
    },
    /// `lambda` (nats per unit cost) is negative, NaN or infinite.
    #[error("lambda must be finite and non-negative, got {lambda}")]
    InvalidLambda {
        /// The rejected value.
        lambda: f64,
    },
    /// A weight of the weighted motion cost is negative, NaN or infinite.
    #[error("cost weight {field} must be finite and non-negative, got {value}")]
    InvalidCostWeight {
        /// Which weight (`translation_weight` or `rotation_weight`).
        field: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The cost model returned NaN or an infinite value for a candidate.
    #[error("the cost model returned {value} for candidate {id:?}")]
    NonFiniteCost {
        /// The candidate's id.
        id: String,
        /// The value returned.
        value: f64,
    },
    /// `lambda · cost` of a candidate overflows, so its score `gain − lambda · cost` is not
    /// a finite number (e.g. `lambda` 1e308 and a cost of 2).
    #[error(
        "the score of candidate {id:?} is not finite: lambda {} times its cost {} overflows",
        short_number(*lambda),
        short_number(*cost)
    )]
    ScoreOverflow {
        /// The candidate's id.
        id: String,
        /// The trade-off.
        lambda: f64,
        /// The candidate's cost.
        cost: f64,
    },
    /// A total of a selection (its score or its score bound) overflows: `lambda` times the
    /// sum of several costs is beyond an `f64`, although each view's own score is finite.
    #[error(
        "the selection's {quantity} is not finite: lambda {} times the sum of the costs overflows",
        short_number(*lambda)
    )]
    SelectionOverflow {
        /// Which total (`total score`, `score upper bound`).
        quantity: &'static str,
        /// The trade-off.
        lambda: f64,
    },
    /// Distorted greedy needs non-negative costs; this candidate's is negative.
    #[error("distorted greedy needs non-negative costs, candidate {id:?} has cost {value}")]
    NegativeCost {
        /// The candidate's id.
        id: String,
        /// The cost.
        value: f64,
    },
    /// Selection along a path ([`crate::select::SelectOptions::path`]) was asked of distorted
    /// greedy, whose guarantee needs each view's own cost.
    #[error("selection along a path needs greedy: distorted greedy charges each view's own cost")]
    PathNeedsGreedy,
    /// An operation that plans with one Gaussian belief was given a problem with competing
    /// pose hypotheses ([`crate::problem::ViewProblem::with_hypotheses`]).
    #[error(
        "{operation} needs a single Gaussian belief; with competing pose hypotheses only ranking and the active loop are supported so far"
    )]
    NeedsSingleGaussian {
        /// What was asked for (`set selection`, ...).
        operation: &'static str,
    },
    /// A candidate pose or the current view contains NaN or an infinite value.
    #[error("non-finite value in {what}")]
    NonFinitePose {
        /// Which pose (e.g. `candidates[3].t_world_camera`).
        what: String,
    },
    /// A view's information matrix is not finite, symmetric and positive semidefinite.
    #[error("the information matrix of candidate {id:?} (index {index}) is rejected: {source}")]
    InvalidInformation {
        /// The candidate's id.
        id: String,
        /// The candidate's index.
        index: usize,
        /// Why (the `fisher` crate's validation).
        #[source]
        source: fisher::FisherError,
    },
    /// A view's information passed validation but its gain came out NaN or infinite.
    #[error(
        "the information matrix of candidate {id:?} (index {index}) is rejected: the gain is {value}"
    )]
    NonFiniteGain {
        /// The candidate's id.
        id: String,
        /// The candidate's index.
        index: usize,
        /// The gain computed.
        value: f64,
    },
    /// The information gain of a view or set cannot be computed, although the covariance and
    /// the information passed validation: their extreme but finite values overflow the
    /// factorisation of $I + S^\top J S$ (e.g. a covariance of 1e200 and information of 1e200).
    #[error("the information gain of {view} cannot be computed: {source}")]
    GainNotComputable {
        /// Which view, as a reader would name it: `candidate "a" (index 3)`, or the set of
        /// candidates.
        view: String,
        /// Why (the `fisher` crate's factorisation).
        #[source]
        source: fisher::FisherError,
    },
    /// A covariance (prior or posterior) cannot be factored.
    #[error("covariance rejected: {context}{source}")]
    InvalidCovariance {
        /// What was being factored, with a trailing `": "` (empty for the prior).
        context: &'static str,
        /// Why (the `fisher` crate's factorisation).
        #[source]
        source: fisher::FisherError,
    },
    /// The object's continuous symmetries cannot be used together.
    #[error("object symmetries: {source}")]
    InvalidSymmetries {
        /// Why (the `fisher` crate's check).
        #[source]
        source: fisher::FisherError,
    },
    /// A belief prepared for another scorer's symmetry was passed to a scorer: prepare it
    /// with [`crate::scorer::ViewScorer::prepare`] of the scorer that evaluates.
    #[error(
        "the belief was prepared for another symmetry quotient than the scorer's; prepare it with the scorer's `prepare`"
    )]
    SymmetryMismatch,
    /// A candidate index is out of range.
    #[error("candidate index {index} is out of range for {len} candidates")]
    IndexOutOfRange {
        /// The index.
        index: usize,
        /// Number of candidates.
        len: usize,
    },
    /// The object has no points, so no view can be informative.
    #[error("the object has no points")]
    EmptyObjectPoints,
    /// The rayon thread pool could not be built.
    #[error("could not build a pool of {threads} threads: {source}")]
    ThreadPool {
        /// Requested thread count.
        threads: usize,
        /// rayon's error.
        #[source]
        source: rayon::ThreadPoolBuildError,
    },

    /// A look-at camera cannot be built: the view direction is parallel to the
    /// up vector (or one of them is zero), so "up in the image" is undefined.
    #[error("cannot orient a camera at {eye:?} looking at {target:?} with up {up:?}: {reason}")]
    DegenerateLookAt {
        /// Camera centre, world frame.
        eye: [f64; 3],
        /// Point looked at, world frame.
        target: [f64; 3],
        /// Requested up direction, world frame.
        up: [f64; 3],
        /// Why the frame is undefined.
        reason: &'static str,
    },
    /// A generator or viewpoint-set parameter is out of range.
    #[error("invalid {parameter}: {reason}")]
    InvalidParameter {
        /// The parameter's name as the user gave it (e.g. `--points`).
        parameter: &'static str,
        /// Why it was rejected.
        reason: String,
    },

    /// An error from `camera`.
    #[error("{context}: {source}")]
    Camera {
        /// What was being done.
        context: &'static str,
        /// The underlying error.
        #[source]
        source: camera::CameraError,
    },
}
