//! How many model points a ranking needs (issue #11 item 2): the spread of the top view's
//! gain over sampling seeds against the point count, on the generated L-bracket with
//! self-occlusion, for both sampling methods. Writes the Markdown table of
//! `docs/sampling.md` to stdout.
//!
//! ```text
//! cargo run -p nbv-scene --example sample_spread --offline
//! ```
//!
//! The scene is `nbv generate --shape l-bracket --points 200 --views 32 --layout hemisphere`
//! (seed 0); only its model points change, redrawn from the mesh for each count, method and
//! seed. The "top view" is the best view of a dense reference (5000 even points); each run
//! reports that view's gain, and whether the run's own best view is the same one.

use std::error::Error;
use std::fmt::Write as _;

use nbv::rank::RankOptions;
use nbv::viewpoints::Coverage;
use nbv_scene::assemble::{ModelSampling, SamplingMethod};
use nbv_scene::generate::{GenerateOptions, Shape, generate_scene};
use nbv_scene::scene::Scene;

/// Point counts of the table.
const COUNTS: [usize; 5] = [50, 100, 200, 500, 1000];
/// Seeds per count and method.
const SEEDS: u64 = 10;
/// Points of the reference that picks the top view.
const REFERENCE_COUNT: usize = 5000;

/// The scene with its points redrawn from its mesh.
fn resampled(base: &Scene, sampling: ModelSampling) -> Result<Scene, Box<dyn Error>> {
    let mesh = base
        .object
        .mesh
        .as_ref()
        .ok_or("the L-bracket scene has a mesh")?;
    let (points, normals) = sampling.sample(mesh.mesh());
    let mut scene = base.clone();
    scene.object.points_object = points;
    scene.object.normals_object = Some(normals);
    scene.object.sample = Some(sampling);
    Ok(scene)
}

fn main() -> Result<(), Box<dyn Error>> {
    let base = generate_scene(&GenerateOptions {
        shape: Shape::LBracket,
        points: 200,
        views: 32,
        coverage: Coverage::Hemisphere,
        ..Default::default()
    })?;
    let options = RankOptions::default();
    let reference = resampled(
        &base,
        ModelSampling {
            count: REFERENCE_COUNT,
            seed: 0,
            method: SamplingMethod::Even,
        },
    )?
    .to_problem()?
    .rank(&options)?;
    let top = reference.best().ok_or("no views")?;
    let (top_id, top_gain) = (top.id.clone(), top.gain_nats);
    let mut out = String::new();
    writeln!(
        out,
        "Top view `{top_id}`: gain {top_gain:.4} nats with {REFERENCE_COUNT} even points.\n"
    )?;
    writeln!(
        out,
        "| method | points | mean gain / nats | std / nats | std / mean | min | max | runs whose best view is `{top_id}` |"
    )?;
    writeln!(
        out,
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
    )?;
    for (method, name) in [
        (SamplingMethod::Area, "area"),
        (SamplingMethod::Even, "even"),
    ] {
        for count in COUNTS {
            let mut gains = Vec::new();
            let mut agree = 0;
            for seed in 0..SEEDS {
                let ranking = resampled(
                    &base,
                    ModelSampling {
                        count,
                        seed,
                        method,
                    },
                )?
                .to_problem()?
                .rank(&options)?;
                let view = ranking
                    .views
                    .iter()
                    .find(|v| v.id == top_id)
                    .ok_or("top view")?;
                gains.push(view.gain_nats);
                if ranking.best().is_some_and(|b| b.id == top_id) {
                    agree += 1;
                }
            }
            let n = gains.len() as f64;
            let mean = gains.iter().sum::<f64>() / n;
            let std = (gains.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            let min = gains.iter().copied().fold(f64::INFINITY, f64::min);
            let max = gains.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            writeln!(
                out,
                "| {name} | {count} | {mean:.4} | {std:.4} | {:.2} % | {min:.4} | {max:.4} | {agree} / {SEEDS} |",
                100.0 * std / mean
            )?;
        }
    }
    print!("{out}");
    Ok(())
}
