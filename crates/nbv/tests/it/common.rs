//! The test scenes of the ranking tests, built through the public generator
//! [`nbv_scene::generate`] (the same code path as `nbv generate`), so that tests and
//! benches do not carry scene builders of their own.

#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)] // Shared by several test binaries.

use nbv::problem::ViewProblem;
use nbv_scene::generate::{GenerateOptions, Shape, generate_scene};
use nbv_scene::scene::Scene;

/// Seed of every generated test scene.
const SCENE_SEED: u64 = 7;

/// A 5 cm sphere sampled with `m` points (with outward normals if
/// `normals`), `n` look-at candidates on the whole 0.5 m sphere around it, a
/// correlated 1 cm / 2° belief, the generator's current view and lambda 0.
pub(crate) fn sphere_scene_file(m: usize, n: usize, normals: bool) -> Scene {
    let mut scene = generate_scene(&GenerateOptions {
        shape: Shape::Sphere,
        points: m,
        views: n,
        seed: SCENE_SEED,
        ..GenerateOptions::default()
    })
    .unwrap();
    if !normals {
        scene.object.normals_object = None;
    }
    scene
}

/// [`sphere_scene_file`] as a validated problem.
pub(crate) fn sphere_scene(m: usize, n: usize, normals: bool) -> ViewProblem {
    sphere_scene_file(m, n, normals).to_problem().unwrap()
}
