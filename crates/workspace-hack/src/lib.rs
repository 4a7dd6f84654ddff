//! No code. This crate only declares dependency features, so that `cargo run -p nbv-cli`
//! reuses the build of `cargo test --workspace` instead of compiling 42 crates again; its
//! `Cargo.toml` says why and how the list is kept right (`scripts/check-feature-unity.py`).
