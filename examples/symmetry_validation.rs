//! Rewrites section 4 of `docs/validation.md` (a symmetric object: symmetry-aware greedy
//! against plain greedy) without rerunning the other sections.
//!
//! Run: `cargo run --release -p nbv-examples --example symmetry_validation`.

use std::error::Error;

fn main() -> Result<(), Box<dyn Error>> {
    let path = "docs/validation.md";
    let doc = std::fs::read_to_string(path)?;
    let head = match doc.find("## 4. ") {
        Some(at) => &doc[..at],
        None => doc.as_str(),
    };
    let section = nbv_examples::symmetric_validation::symmetry_section()?;
    std::fs::write(path, format!("{}\n\n{section}", head.trim_end()))?;
    eprintln!("wrote section 4 of {path}");
    Ok(())
}
