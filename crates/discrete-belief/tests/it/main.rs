//! Integration tests of discrete-belief: information measures, the lesson's labs,
//! stopping, tactile probing and vision + touch.
//!
//! One test binary for the crate (each file below is a module), so that the test build
//! links once instead of once per file.

#![allow(clippy::unwrap_used, clippy::expect_used)] // Tests: a failure should abort.

mod information;
mod lesson_lab;
mod stopping;
mod tactile;
mod vision_touch;
