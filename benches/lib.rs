//! Criterion benchmarks of end-to-end hot paths; run with `cargo bench -p nbv-benches`.
