//! Examples that span the nbv crates; see the `[[example]]` targets in this package.
