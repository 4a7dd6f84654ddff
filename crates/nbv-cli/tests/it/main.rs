//! Integration tests of the `nbv` command: rank and select, check and generate, simulate.
//!
//! One test binary per crate (each file below is a module), so that the test build
//! links once instead of once per file.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // Tests: a failure should abort.

mod errors;
mod rank;
mod scene;
mod simulate;
