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
    /// A view's information matrix is not finite, symmetric and positive semidefinite.
    #[error("the information matrix of candidate {id:?} (index {index}) is rejected: {reason}")]
    InvalidInformation {
        /// The candidate's id.
        id: String,
        /// The candidate's index.
        index: usize,
        /// Why (from the `fisher` crate's validation).
        reason: String,
    },
    /// The information gain of a view or set cannot be computed, although the covariance and
    /// the information passed validation: their extreme but finite values overflow the
    /// factorisation of $I + S^\top J S$ (e.g. a covariance of 1e200 and information of 1e200).
    #[error("the information gain of {view} cannot be computed: {reason}")]
    GainNotComputable {
        /// Which view, as a reader would name it: `candidate "a" (index 3)`, or the set of
        /// candidates.
        view: String,
        /// Why (from the `fisher` crate).
        reason: String,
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

    // --- scene / CLI ---
    /// A scene document is malformed or violates the format's rules.
    ///
    /// `path` names the offending field the way a reader would write it, e.g.
    /// `candidates[17].pose.quaternion` (`.` for the document itself).
    #[error("{path}: {reason}")]
    SceneField {
        /// Where in the document the problem is.
        path: String,
        /// What is wrong with it.
        reason: String,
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

    // --- estimation / loop ---
    /// A number that must be finite is NaN or infinite.
    #[error("`{field}` holds a NaN or infinite value")]
    NonFinite {
        /// Which input.
        field: &'static str,
    },
    /// A matrix that must be symmetric positive definite is not.
    #[error("{what} is not symmetric positive definite (Cholesky failed)")]
    NotPositiveDefinite {
        /// Which matrix.
        what: &'static str,
    },
    /// A direction group has no directions (or a rule has no groups).
    #[error("direction group `{name}` has no directions")]
    EmptyDirectionGroup {
        /// The group's name.
        name: String,
    },
    /// A threshold is not positive and finite.
    #[error("`{field}` must be positive and finite, got {value}")]
    InvalidThreshold {
        /// Which threshold.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A tolerance box half-width is not positive (infinite is allowed), or all are infinite.
    #[error(
        "success box half_widths[{index}] = {value}: half-widths must be positive (infinite leaves an axis free) and at least one finite"
    )]
    InvalidHalfWidth {
        /// Index of the half-width (0..6, translation first).
        index: usize,
        /// The value given.
        value: f64,
    },
    /// Binomial counts are impossible (no trials, or more successes than trials).
    #[error(
        "binomial counts {successes} successes of {trials} trials are invalid (need 0 < trials and successes <= trials)"
    )]
    InvalidBinomialCounts {
        /// Successes given.
        successes: u64,
        /// Trials given.
        trials: u64,
    },
    /// A confidence level outside (0, 1).
    #[error("confidence level must lie strictly between 0 and 1, got {confidence}")]
    InvalidConfidence {
        /// The level given.
        confidence: f64,
    },
    /// No measurement was given (the view saw nothing).
    #[error("no measurements: the view sees none of the object's points")]
    NothingSeen,
    /// A measurement names a point that does not exist.
    #[error(
        "measurement {measurement} names point {point_index}, but the object has {points} points"
    )]
    PointIndexOutOfRange {
        /// Index of the measurement.
        measurement: usize,
        /// The point index it names.
        point_index: usize,
        /// Number of object points.
        points: usize,
    },
    /// A measured pixel is NaN or infinite.
    #[error("measurement {measurement} has a NaN or infinite pixel")]
    NonFiniteMeasurement {
        /// Index of the measurement.
        measurement: usize,
    },
    /// A measured point cannot be projected at the pose where a cost is evaluated (behind the
    /// near plane or outside the lens domain).
    #[error(
        "measurement {measurement} (point {point_index}) cannot be projected at the current pose estimate (behind the near plane or outside the lens domain)"
    )]
    PointNotProjectable {
        /// Index of the measurement.
        measurement: usize,
        /// The point index.
        point_index: usize,
    },
    /// None of the measured points can be projected at the prior mean, so the update has
    /// nothing to start from.
    #[error(
        "none of the {measurements} measured points can be projected at the prior mean (all behind the near plane or outside the lens domain)"
    )]
    NoProjectableMeasurements {
        /// Measurements given.
        measurements: usize,
    },
    /// A probability or confidence level is not strictly between 0 and 1.
    #[error("`{field}` must lie strictly between 0 and 1, got {value}")]
    InvalidProbability {
        /// Which field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// The points seen do not determine the pose (singular information without a prior).
    #[error(
        "the view's {points_seen} visible points do not determine all six pose degrees of freedom (singular information)"
    )]
    DegenerateView {
        /// Points the view sees.
        points_seen: usize,
    },
    /// An error from `pose-belief`.
    #[error("{context}: {source}")]
    PoseBelief {
        /// What was being done.
        context: &'static str,
        /// The underlying error.
        #[source]
        source: pose_belief::PoseError,
    },
    /// An error from `camera`.
    #[error("{context}: {source}")]
    CameraModel {
        /// What was being done.
        context: &'static str,
        /// The underlying error.
        #[source]
        source: camera::CameraError,
    },
}
