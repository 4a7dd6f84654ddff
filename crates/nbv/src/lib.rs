//! `nbv` (under construction): next-best-view ranking and selection.
//!
//! Module ownership while the crate is being built:
//! `scene`, `viewpoints`, `generate` and the CLI (`src/main.rs`, `src/cli/`) are
//! the scene/CLI work; `problem`, `cost`, `rank` and `select` are the
//! ranking/selection work. `error` is shared. `estimate`, `simulate`, `stopping` and `active` are the
//! sense → update → stop loop.

pub mod active;
pub mod cost;
pub mod error;
pub mod estimate;
pub mod generate;
pub mod problem;
pub mod rank;
pub mod scene;
pub mod select;
pub mod simulate;
pub mod stopping;
pub mod viewpoints;

pub use error::NbvError;
