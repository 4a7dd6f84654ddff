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

#[path = "hypothesis_validation_report.rs"]
pub mod hypothesis_validation;
pub mod symmetric_validation;

/// `doc` with the section that starts at the heading `## {number}. ` replaced by
/// `section` (up to the next `## ` heading, or the end); appended when there is none.
///
/// ```
/// let doc = "# T\n\n## 1. a\n\nold\n\n## 2. b\n\nkeep\n";
/// let new = nbv_examples::replace_section(doc, 1, "## 1. a\n\nnew\n");
/// assert_eq!(new, "# T\n\n## 1. a\n\nnew\n\n## 2. b\n\nkeep\n");
/// ```
pub fn replace_section(doc: &str, number: usize, section: &str) -> String {
    let heading = format!("## {number}. ");
    let Some(start) = doc.find(&heading) else {
        return format!("{}\n\n{section}", doc.trim_end());
    };
    let after = start + heading.len();
    match doc[after..].find("\n## ") {
        Some(at) => format!(
            "{}{}\n\n{}",
            &doc[..start],
            section.trim_end(),
            &doc[after + at + 1..]
        ),
        None => format!("{}{section}", &doc[..start]),
    }
}
