//! The crate's error type.

use thiserror::Error;

/// Errors from building, reading, ranking or selecting viewpoint problems.
#[derive(Debug, Error)]
pub enum NbvError {
    /// The candidate set is empty.
    #[error("the candidate set is empty: there is nothing to rank")]
    EmptyCandidates,
}
