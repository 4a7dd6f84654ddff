//! Rewrites section 5 of `docs/validation.md` (competing hypotheses: hypothesis-aware
//! greedy against Gaussian-only greedy) without rerunning the other sections.
//!
//! Run: `cargo run --release -p nbv-examples --example hypothesis_validation`.

use std::error::Error;

fn main() -> Result<(), Box<dyn Error>> {
    let path = "docs/validation.md";
    let doc = std::fs::read_to_string(path)?;
    let section = nbv_examples::hypothesis_validation::hypothesis_section()?;
    std::fs::write(path, nbv_examples::replace_section(&doc, 5, &section))?;
    eprintln!("wrote section 5 of {path}");
    Ok(())
}
