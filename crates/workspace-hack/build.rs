//! Nothing to build: the build script exists so that the `syn` build-dependency in
//! Cargo.toml takes part in the host feature set (see Cargo.toml).

fn main() {}
