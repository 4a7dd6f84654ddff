//! Criterion benchmarks of end-to-end hot paths; run with `cargo bench -p nbv-benches --features bench` (criterion is optional so that `cargo test --workspace` does not build it).
//!
//! Shared workloads live here, so that a criterion bench and a fixed-work binary for
//! `valgrind --tool=callgrind` (stable instruction counts on a loaded machine) time the
//! same thing.

pub mod occlusion;
