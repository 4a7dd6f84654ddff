//! The crate's error type.

use thiserror::Error;

/// Errors from building, reading, ranking or selecting viewpoint problems.
#[derive(Debug, Error)]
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
    /// `sigma_px` is not a finite positive number.
    #[error("sigma_px must be finite and positive, got {sigma_px}")]
    InvalidSigma {
        /// The rejected value.
        sigma_px: f64,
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
    /// Distorted greedy needs non-negative costs; this candidate's is negative.
    #[error("distorted greedy needs non-negative costs, candidate {id:?} has cost {value}")]
    NegativeCost {
        /// The candidate's id.
        id: String,
        /// The cost.
        value: f64,
    },
    /// A candidate pose or the current view contains NaN or an infinite value.
    #[error("non-finite value in {what}")]
    NonFinitePose {
        /// Which pose (e.g. `candidates[3].t_world_camera`).
        what: String,
    },
    /// A view's information matrix contains NaN or an infinite value.
    #[error("the information matrix of candidate {id:?} (index {index}) is not finite")]
    NonFiniteInformation {
        /// The candidate's id.
        id: String,
        /// The candidate's index.
        index: usize,
    },
    /// A covariance (prior or posterior) cannot be factored.
    #[error("covariance rejected: {reason}")]
    InvalidCovariance {
        /// Why.
        reason: String,
    },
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
    #[error("could not build a pool of {threads} threads: {reason}")]
    ThreadPool {
        /// Requested thread count.
        threads: usize,
        /// rayon's message.
        reason: String,
    },
}
