//! Lets `cargo test` run the crate's test binaries against a libpython outside the
//! linker's default paths (pyenv, conda): an rpath to the interpreter's library folder.
//! pyo3-build-config emits it only when libpython is linked, so extension builds
//! (maturin sets `PYO3_BUILD_EXTENSION_MODULE`) get no rpath.

fn main() {
    pyo3_build_config::add_libpython_rpath_link_args();
}
