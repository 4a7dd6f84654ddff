//! Examples that span the nbv crates; see the `[[example]]` targets in this package.
//!
//! Every example follows the project's convention: a tangent vector
//! $\xi = [\rho; \phi] \in \mathbb{R}^6$ puts translation first, and a pose is
//! perturbed on the right,
//!
//! $$
//! T = \bar{T} \cdot \operatorname{Exp}(\xi).
//! $$

/// The README's Rust example, compiled and run as a doc test by `cargo test`.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

pub mod symmetric_validation;
