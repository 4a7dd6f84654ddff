//! `nbv-scene`: the JSON scene format of the `nbv` tools and everything else
//! they read as files or text.
//!
//! - [`scene`]: scene documents (format versions 1 and 2): read with field paths in
//!   every error, check, write; [`scene::Scene::to_problem`] gives the ranking
//!   core's problem and [`scene::Scene::to_loop_scene`] the active loop's inputs,
//!   from one camera builder;
//! - [`viewpoint_set`]: viewpoint-set documents, the candidate half of a scene
//!   (camera and candidate poses), which version-2 scenes reference or inline;
//! - [`assemble`]: a scene from a viewpoint set, a belief and a mesh sampled into model points;
//! - [`formats`]: belief files and other tools' files (ROS);
//! - [`generate`]: seeded benchmark scenes (box, cylinder, sphere);
//! - [`output`]: the JSON documents the commands print (`nbv rank`, `nbv select`), for
//!   every front end;
//! - [`rules`]: stopping rules and policies as text (`--stop`, `--policy`) and
//!   JSON files, and gripper poses.
//!
//! The format is specified in `docs/scene-format.md`, with the JSON Schema
//! `docs/scene.schema.json` kept equal to the parser by a test.
//!
//! ```
//! use nbv::rank::RankOptions;
//! let scene = nbv_scene::scene::Scene::from_json_str(include_str!("../../../examples/scenes/demo.json"))?;
//! let ranking = scene.to_problem()?.rank(&RankOptions::default())?;
//! assert_eq!(ranking.views.len(), scene.candidates.len());
//! assert!(ranking.views[0].score >= ranking.views[1].score);
//! # Ok::<(), nbv_scene::SceneError>(())
//! ```

pub mod assemble;
pub mod error;
mod finite;
pub mod formats;
pub mod generate;
pub mod output;
pub mod rules;
mod sampling;
pub mod scene;
mod strict;
mod to_loop;
pub mod viewpoint_set;

pub use error::SceneError;
