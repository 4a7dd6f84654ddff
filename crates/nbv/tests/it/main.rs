//! Integration tests of the ranking core: golden fixtures, ranking properties, set selection, viewpoint generators.
//!
//! One test binary per crate (each file below is a module), so that the test build
//! links once instead of once per file.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // Tests: a failure should abort.

mod common;
mod hypotheses;
mod occlusion;
mod rank_golden;
mod rank_properties;
mod rank_top;
mod select_greedy;
mod select_path;
mod symmetry_gain;
mod viewpoints;
