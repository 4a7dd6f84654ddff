//! The `nbv` command: rank, select and benchmark candidate views of a scene
//! file, simulate the active loop, and generate and check scenes. Run
//! `nbv --help` for usage.
//!
//! Argument parsing (clap), tables and progress bars live in this crate only;
//! the numbers come from the library crates `nbv` (ranking and selection),
//! `nbv-active` (the loop) and `nbv-scene` (the file formats).
//!
//! Exit codes: 0 success, 1 an input or runtime error (message on stderr,
//! naming the file and the field), 2 a usage error (from clap).

mod flags;
mod generate;
mod input;
mod output;
mod rank;
mod simulate;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

/// Exit code for input and runtime errors (clap uses 2 for usage errors).
const EXIT_FAILURE: u8 = 1;

/// Next-best-view ranking for object pose estimation.
#[derive(Debug, Parser)]
#[command(name = "nbv", version, about, long_about = None)]
pub(crate) struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Rank every candidate view of a scene by score (best first).
    Rank(RankArgs),
    /// Pick a set of K views (greedy or distorted greedy).
    Select(SelectArgs),
    /// Time ranking alone (parsing excluded) and print JSON timings.
    Bench(BenchArgs),
    /// Write a seeded benchmark scene.
    Generate(generate::GenerateArgs),
    /// Read and validate a scene; print a one-line summary.
    Check(CheckArgs),
    /// Run the sense → update → stop loop with simulated pixels; print the step log.
    Simulate(simulate::SimulateArgs),
}

/// Output format of `rank`, `select`, `bench` and `simulate` (default: table).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Format {
    /// Machine-readable JSON on stdout.
    Json,
    /// An aligned table for people.
    Table,
}

#[derive(Debug, clap::Args)]
struct RankArgs {
    /// Scene file (JSON, format version 1); `-` reads stdin.
    scene: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Print only the best N views.
    #[arg(long, value_name = "N")]
    top: Option<usize>,
    /// Trade-off instead of the scene's (score = gain − lambda · cost, nats per unit cost).
    #[arg(long, value_name = "LAMBDA", allow_negative_numbers = true)]
    lambda: Option<f64>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
}

/// Set-selection algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Method {
    /// Greedy on the score (gain − lambda · cost).
    Greedy,
    /// Distorted greedy for gain − lambda · cost with non-negative costs.
    Distorted,
}

#[derive(Debug, clap::Args)]
struct SelectArgs {
    /// Scene file (JSON, format version 1); `-` reads stdin.
    scene: PathBuf,
    /// Number of views to select.
    #[arg(short, long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..))]
    k: u32,
    /// Selection algorithm.
    #[arg(long, value_enum, default_value_t = Method::Greedy)]
    method: Method,
    /// Charge the path visiting the picks in order from the current view (ordered by
    /// cheapest insertion, reported) instead of each view's cost from the current view.
    /// Greedy only.
    #[arg(long)]
    path: bool,
    /// Trade-off instead of the scene's (score = gain − lambda · cost, nats per unit cost).
    #[arg(long, value_name = "LAMBDA", allow_negative_numbers = true)]
    lambda: Option<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
}

#[derive(Debug, clap::Args)]
struct BenchArgs {
    /// Scene file (JSON, format version 1); `-` reads stdin.
    scene: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// Timed repetitions; the median is reported.
    #[arg(long, value_name = "R", default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..))]
    repeat: u32,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
}

#[derive(Debug, clap::Args)]
struct CheckArgs {
    /// Scene file (JSON, format version 1); `-` reads stdin.
    scene: PathBuf,
}

/// An error with the context the user needs: which file, then what.
#[derive(Debug)]
pub(crate) struct CliError {
    /// What was being read or written (a file name, `<stdin>`, `<stdout>`).
    context: String,
    /// The message.
    message: String,
}

impl CliError {
    pub(crate) fn new(context: impl Into<String>, message: impl std::fmt::Display) -> Self {
        Self {
            context: context.into(),
            message: message.to_string(),
        }
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.context, self.message)
    }
}

/// Parses the arguments, runs the command, reports errors on stderr.
fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("nbv: error: {err}");
            ExitCode::from(EXIT_FAILURE)
        }
    }
}

fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Generate(args) => generate::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Check(args) => {
            let (name, scene) = input::read_scene(&args.scene)?;
            let normals = if scene.object.normals_object.is_some() {
                "with normals"
            } else {
                "without normals"
            };
            input::write_stdout(&format!(
                "{name}: ok: {} points ({normals}), {} candidates, lambda {}\n",
                scene.object.points_object.len(),
                scene.candidates.len(),
                scene.lambda
            ))
        }
        Command::Rank(args) => rank::rank(&args),
        Command::Select(args) => rank::select(&args),
        Command::Bench(args) => rank::bench(&args),
    }
}
