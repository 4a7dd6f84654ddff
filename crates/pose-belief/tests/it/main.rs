//! Integration tests of pose-belief: the Lie-group laws, Jacobians against central
//! differences, the covariance conversions, the Gaussian belief and the JSON shapes.
//!
//! One test binary for the crate (each file below is a module), so that the test build
//! links once instead of once per file.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests: a failure should abort.

mod common;
mod conversions;
mod gaussian;
mod jacobians;
mod json;
mod lie_laws;
