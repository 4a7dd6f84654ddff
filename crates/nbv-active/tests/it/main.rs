//! Integration tests of the active loop: the belief update, policies and the loop, stopping rules and their bounds.
//!
//! One test binary per crate (each file below is a module), so that the test build
//! links once instead of once per file.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // Tests: a failure should abort.

mod estimate_update;
mod loop_hypotheses;
mod loop_policies;
mod sensor_occlusion;
mod stopping_bounds;
