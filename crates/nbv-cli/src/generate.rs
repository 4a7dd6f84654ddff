//! `nbv generate`.

use std::path::PathBuf;

use clap::ValueEnum;
use nbv::viewpoints::Coverage;
use nbv_scene::generate::{GenerateOptions, Shape, generate_scene};

use super::CliError;
use super::input::write_output;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ShapeArg {
    /// A 8 x 6 x 10 cm box.
    Box,
    /// A cylinder, radius 4 cm, height 10 cm.
    Cylinder,
    /// A sphere, radius 5 cm.
    Sphere,
    /// A non-convex L-bracket, 12 x 6 x 10 cm, 2 cm thick: an inline triangle mesh whose
    /// points are sampled from it (version 2), so the object hides part of itself.
    LBracket,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum LayoutArg {
    /// Candidates on the whole sphere.
    Sphere,
    /// Candidates on the upper hemisphere only.
    Hemisphere,
}

#[derive(Debug, clap::Args)]
pub(crate) struct GenerateArgs {
    /// Object surface to sample.
    #[arg(long, value_enum)]
    shape: ShapeArg,
    /// Number of surface points (with outward normals).
    #[arg(long, value_name = "M", value_parser = clap::value_parser!(u32).range(1..))]
    points: u32,
    /// Number of candidate views per radius.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    views: u32,
    /// Seed of every random choice (same seed, same scene).
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// Radius of a candidate shell around the object, metres; repeat for more shells.
    #[arg(long = "radius", value_name = "METRES", default_values_t = [0.5], allow_negative_numbers = true)]
    radii_m: Vec<f64>,
    /// Where the candidates lie.
    #[arg(long, value_enum, default_value_t = LayoutArg::Sphere)]
    layout: LayoutArg,
    /// Trade-off written to the scene (score = gain − lambda · cost).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    lambda: f64,
    /// Declare the shape's symmetries in the scene (version 2): a cylinder's axis and
    /// cap flip, a box's three half-turns, a sphere's centre; rankings then score views
    /// modulo them.
    #[arg(long)]
    symmetries: bool,
    /// Put a table under the object: a plane occluder through its lowest point, so that
    /// views from below see nothing (version 2).
    #[arg(long)]
    table: bool,
    /// Write to FILE instead of stdout.
    #[arg(long, short, value_name = "FILE")]
    output: Option<PathBuf>,
}

pub(crate) fn run(args: &GenerateArgs) -> Result<(), CliError> {
    for &r in &args.radii_m {
        if !(r.is_finite() && r > 0.0) {
            return Err(CliError::flag(
                "--radius",
                format!("must be positive and finite, got {r}"),
            ));
        }
    }
    if nbv::cost::validate_lambda(args.lambda).is_err() {
        return Err(CliError::flag(
            "--lambda",
            format!("must be finite and non-negative, got {}", args.lambda),
        ));
    }
    let options = GenerateOptions {
        shape: match args.shape {
            ShapeArg::Box => Shape::Box,
            ShapeArg::Cylinder => Shape::Cylinder,
            ShapeArg::Sphere => Shape::Sphere,
            ShapeArg::LBracket => Shape::LBracket,
        },
        points: args.points as usize,
        views: args.views as usize,
        seed: args.seed,
        radii_m: args.radii_m.clone(),
        coverage: match args.layout {
            LayoutArg::Sphere => Coverage::Sphere,
            LayoutArg::Hemisphere => Coverage::Hemisphere,
        },
        lambda: args.lambda,
        symmetries: args.symmetries,
        table: args.table,
        ..GenerateOptions::default()
    };
    // The flags are checked above; what is left would be a generator's own error.
    let scene = generate_scene(&options).map_err(CliError::bare)?;
    let text = scene.to_json_string().map_err(CliError::bare)?;
    write_output(args.output.as_deref(), &text)
}
