//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong when building or using a discrete belief,
/// a likelihood table, a candidate set or a stopping rule.
///
/// Every variant names the offending index, field or outcome so that the
/// caller can act on it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DiscreteBeliefError {
    /// A belief, grid or table was asked to cover zero states.
    #[error("the state set is empty: a discrete belief needs at least one state")]
    EmptyStateSet,

    /// A weight given as a probability is NaN, infinite or negative.
    #[error("probability at state {index} is {value}: it must be finite and non-negative")]
    InvalidProbability {
        /// Index of the offending state.
        index: usize,
        /// The value that was rejected.
        value: f64,
    },

    /// All weights are zero, so there is nothing to normalise.
    #[error("the weights sum to zero: a belief needs positive total mass")]
    ZeroMass,

    /// A likelihood entry is NaN, infinite, negative or larger than one.
    #[error("likelihood p(z = {outcome} | state {state}) is {value}: it must lie in [0, 1]")]
    InvalidLikelihood {
        /// Outcome index `z`.
        outcome: usize,
        /// State index `x`.
        state: usize,
        /// The value that was rejected.
        value: f64,
    },

    /// The likelihoods of one state do not sum to one over the outcomes.
    #[error("likelihoods of state {state} sum to {sum} over the outcomes, not 1")]
    LikelihoodNotNormalised {
        /// State index `x`.
        state: usize,
        /// The computed sum over outcomes.
        sum: f64,
    },

    /// A flat likelihood array does not have `outcomes × states` entries.
    #[error("likelihood table has {found} entries, expected {outcomes} outcomes × {states} states")]
    TableShape {
        /// Number of outcomes requested.
        outcomes: usize,
        /// Number of states requested.
        states: usize,
        /// Number of entries supplied.
        found: usize,
    },

    /// Two objects that must cover the same state set do not.
    #[error("{what} covers {found} states but the belief has {expected}")]
    StateCountMismatch {
        /// Which object had the wrong size.
        what: &'static str,
        /// Number of states of the belief.
        expected: usize,
        /// Number of states of the other object.
        found: usize,
    },

    /// An observation model reports no outcomes for an action.
    #[error("the observation model has no outcomes for this action")]
    NoOutcomes,

    /// An outcome index is outside the table.
    #[error("outcome {outcome} is out of range: the table has {num_outcomes} outcomes")]
    OutcomeOutOfRange {
        /// The outcome index supplied.
        outcome: usize,
        /// Number of outcomes of the table.
        num_outcomes: usize,
    },

    /// The observation has zero probability under every state of the belief.
    ///
    /// Bayes' rule would divide by zero; the belief is left unchanged.
    #[error("outcome {outcome} has zero probability under the whole belief (zero evidence)")]
    ZeroEvidence {
        /// The outcome that was observed.
        outcome: usize,
    },

    /// A selection was asked for with no candidate actions.
    #[error("the candidate set is empty: there is no action to choose")]
    EmptyCandidates,

    /// An action index is outside the candidate set.
    #[error("action {index} is out of range: there are {len} candidates")]
    ActionOutOfRange {
        /// The action index supplied.
        index: usize,
        /// Number of candidates.
        len: usize,
    },

    /// A scalar parameter is NaN, infinite or outside its allowed range.
    #[error("parameter `{name}` is {value}: {requirement}")]
    InvalidParameter {
        /// Name of the parameter (`kappa`, `lambda`, `rho`, `cost[3]` …).
        name: &'static str,
        /// The value that was rejected.
        value: f64,
        /// What the value must satisfy.
        requirement: &'static str,
    },

    /// A list that must be sorted ascending is not.
    #[error(
        "{what} must be sorted strictly ascending, but entry {index} is not larger than the entry before it"
    )]
    NotSorted {
        /// Which list.
        what: &'static str,
        /// First index at which the order breaks.
        index: usize,
    },

    /// A shape (dimensions of an nD grid, axis index) is inconsistent.
    #[error("shape mismatch: {detail}")]
    Shape {
        /// What is inconsistent.
        detail: String,
    },
}

/// Short alias used throughout the crate.
pub type Result<T> = std::result::Result<T, DiscreteBeliefError>;
