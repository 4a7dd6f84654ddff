//! Rewrites section 4 of `docs/validation.md` (a symmetric object: symmetry-aware greedy
//! against plain greedy) without rerunning the other sections.
//!
//! Run: `cargo run --release -p nbv-examples --example symmetry_validation`.

use std::error::Error;

fn main() -> Result<(), Box<dyn Error>> {
    let path = "docs/validation.md";
    let doc = std::fs::read_to_string(path)?;
    let section = nbv_examples::symmetric_validation::symmetry_section()?;
    std::fs::write(path, nbv_examples::replace_section(&doc, 4, &section))?;
    eprintln!("wrote section 4 of {path}");
    Ok(())
}
