//! Criterion benchmarks of end-to-end hot paths; run with `cargo bench -p nbv-benches`.
//!
//! Shared workloads live here, so that a criterion bench and a fixed-work binary for
//! `valgrind --tool=callgrind` (stable instruction counts on a loaded machine) time the
//! same thing.

pub mod occlusion;
