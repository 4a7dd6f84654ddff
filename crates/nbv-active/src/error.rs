//! The active loop's error type.

use thiserror::Error;

/// Errors from the belief update, the stopping rules, the loop and the simulation.
///
/// Errors of the crates below keep their source: [`ActiveError::Ranking`] wraps the
/// ranking core's [`nbv::NbvError`] (scoring a view), [`ActiveError::PoseBelief`] and
/// [`ActiveError::Camera`] the errors of `pose-belief` and `camera`.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ActiveError {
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
    /// A parameter is out of range (e.g. a loop or simulation setting).
    #[error("invalid {parameter}: {reason}")]
    InvalidParameter {
        /// The parameter's name.
        parameter: &'static str,
        /// Why it was rejected.
        reason: String,
    },
    /// The total cost of the views taken overflows (each view's cost is finite).
    #[error(
        "the total cost overflows at step {step}: view {view_id:?} costs {cost}, beyond what an f64 can add"
    )]
    CostOverflow {
        /// The step (from 1) whose cost overflowed the total.
        step: usize,
        /// The view taken at that step.
        view_id: String,
        /// Its cost.
        cost: f64,
    },
    /// The policy's objective for the view it picked is not finite (gain − λ·cost with a
    /// λ·cost beyond what an f64 holds): every view compared equal, so the pick means
    /// nothing.
    #[error(
        "the policy's score of view {view_id:?} at step {step} is {score} (gain {gain_nats} \
         nats, cost {cost}): lambda·cost overflows; use a smaller lambda"
    )]
    ScoreOverflow {
        /// The step (from 1) whose pick was refused.
        step: usize,
        /// The view the policy picked.
        view_id: String,
        /// Its objective.
        score: f64,
        /// Its predicted gain, nats.
        gain_nats: f64,
        /// Its cost.
        cost: f64,
    },
    /// A policy names a view id that is not among the candidates.
    #[error("unknown view id {id:?} (the candidates are {known})")]
    UnknownViewId {
        /// The id.
        id: String,
        /// Some of the candidates' ids, for the message.
        known: String,
    },
    /// Scoring a view failed (from the ranking core).
    #[error(transparent)]
    Ranking(#[from] nbv::NbvError),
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
    Camera {
        /// What was being done.
        context: &'static str,
        /// The underlying error.
        #[source]
        source: camera::CameraError,
    },
}
