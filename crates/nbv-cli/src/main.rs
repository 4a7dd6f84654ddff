//! The `nbv` command: rank, select and benchmark candidate views of a scene
//! file, simulate the active loop, and generate and check scenes. Run
//! `nbv --help` for usage.
//!
//! Argument parsing (clap), tables and progress bars live in this crate only;
//! the numbers come from the library crates `nbv` (ranking and selection),
//! `nbv-active` (the loop), `nbv-scene` (the file formats) and `nbv-eval` (benchmark
//! suites); `nbv eval --plots` and `nbv plot` draw SVG with plotters.
//!
//! Exit codes: 0 success, 1 an input or runtime error (message on stderr,
//! naming the file and the field), 2 a usage error (from clap).
//!
//! Every error of exit code 1 reads `nbv: error: FILE: FIELD: what is wrong`, with FILE
//! left out when the error is not about a file and FIELD a flag (`--policy`) when a flag
//! is at fault.

mod eval;
mod eval_plots;
mod flags;
mod formats;
mod generate;
mod input;
mod output;
mod plot;
mod rank;
mod simulate;
mod svg;
mod view;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand, ValueEnum};

/// Exit code for input and runtime errors (clap uses 2 for usage errors).
const EXIT_FAILURE: u8 = 1;

/// Exit code for usage errors (clap's).
const EXIT_USAGE: u8 = 2;

/// The most worker threads `--threads` accepts. Views are scored in chunks, so a pool
/// larger than the machine only adds threads to start and schedule: 65 535 of them took
/// minutes to build for a ranking of milliseconds. 256 is more cores than any machine this
/// runs on has.
const MAX_THREADS: u16 = 256;

/// Parses `--threads`: 1 to [`MAX_THREADS`].
fn parse_threads(s: &str) -> Result<u16, String> {
    let n: u16 = s
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number from 1 to {MAX_THREADS}"))?;
    if n == 0 {
        return Err("needs at least 1 thread".to_owned());
    }
    if n > MAX_THREADS {
        return Err(format!(
            "at most {MAX_THREADS}: more threads than cores only add start-up and scheduling \
             overhead, and a pool of thousands takes minutes to build"
        ));
    }
    Ok(n)
}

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
    /// Write a self-contained HTML page of a scene: object, belief, candidate views coloured by score.
    View(view::ViewArgs),
    /// Read another tool's files (BOP, COLMAP, nerfstudio, ROS, FoundationPose, MegaPose) as a scene, viewpoint set or belief file.
    #[command(subcommand)]
    Import(formats::ImportCommand),
    /// Write a viewpoint set or belief in another tool's format (BOP, COLMAP, nerfstudio, ROS).
    #[command(subcommand)]
    Export(formats::ExportCommand),
    /// Assemble a scene from a viewpoint set, a belief file and a mesh (sampled into points).
    Scene(formats::SceneArgs),
    /// Run every policy on every scene of a suite; print a summary, the records or plots.
    Eval(eval::EvalArgs),
    /// Write an SVG figure: a scene's gain map, or a simulated loop's entropy and σ.
    #[command(subcommand)]
    Plot(plot::PlotCommand),
    /// Print a shell completion script (e.g. `nbv completions bash > ~/.local/share/bash-completion/completions/nbv`).
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Print the man page (roff; e.g. `nbv man > nbv.1 && man ./nbv.1`).
    Man,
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
    /// Scene file (JSON, format version 1 or 2); `-` reads stdin.
    scene: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
    /// Print only the best N views (the others are scored but not ranked among
    /// themselves, which is faster; the N printed are the full ranking's first N).
    #[arg(long, value_name = "N")]
    top: Option<usize>,
    /// Trade-off instead of the scene's (score = gain − lambda · cost, nats per unit cost).
    #[arg(long, value_name = "LAMBDA", allow_negative_numbers = true)]
    lambda: Option<f64>,
    /// Worker threads, 1 to 256 (default: all cores; more threads than cores only add
    /// overhead).
    #[arg(long, value_name = "N", value_parser = parse_threads)]
    threads: Option<u16>,
    /// Print the wall time of each phase (read and parse, rank, format and write) to
    /// stderr.
    #[arg(long)]
    timings: bool,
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
    /// Scene file (JSON, format version 1 or 2); `-` reads stdin.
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
    /// Worker threads, 1 to 256 (default: all cores; more threads than cores only add
    /// overhead).
    #[arg(long, value_name = "N", value_parser = parse_threads)]
    threads: Option<u16>,
}

#[derive(Debug, clap::Args)]
struct BenchArgs {
    /// Scene file (JSON, format version 1 or 2); `-` reads stdin.
    scene: PathBuf,
    /// Worker threads, 1 to 256 (default: all cores; more threads than cores only add
    /// overhead).
    #[arg(long, value_name = "N", value_parser = parse_threads)]
    threads: Option<u16>,
    /// Timed repetitions; the median is reported.
    #[arg(long, value_name = "R", default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..))]
    repeat: u32,
    /// Time `nbv rank --top N`'s ranking (only the best N views ranked) instead of the
    /// full ranking.
    #[arg(long, value_name = "N")]
    top: Option<usize>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
}

#[derive(Debug, clap::Args)]
struct CheckArgs {
    /// Scene file (JSON, format version 1 or 2); `-` reads stdin.
    scene: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
}

/// `nbv check --format json`.
#[derive(serde::Serialize)]
struct CheckJson {
    version: u32,
    check: &'static str,
    point_count: usize,
    normals: bool,
    candidate_count: usize,
    lambda: f64,
    /// Version 2's `object.mesh`: triangles kept (absent without a mesh).
    #[serde(skip_serializing_if = "Option::is_none")]
    triangle_count: Option<usize>,
    /// Degenerate triangles the mesh reader dropped (absent without a mesh).
    #[serde(skip_serializing_if = "Option::is_none")]
    degenerate_triangle_count: Option<usize>,
    /// Points sampled from the mesh (`object.sample`; absent when the points are given).
    #[serde(skip_serializing_if = "Option::is_none")]
    sampled_point_count: Option<usize>,
}

/// An error with the context the user needs: which file, then what (`FIELD: what is wrong`).
#[derive(Debug)]
pub(crate) struct CliError {
    /// What was being read or written (a file name, `<stdin>`, `<stdout>`), or `None` when
    /// the error is not about a file (a flag's: the message starts with the flag).
    context: Option<String>,
    /// The message.
    message: String,
}

impl CliError {
    /// An error about a file (or `<stdin>`, `<stdout>`).
    pub(crate) fn new(context: impl Into<String>, message: impl std::fmt::Display) -> Self {
        Self {
            context: Some(context.into()),
            message: message.to_string(),
        }
    }

    /// An error of a flag's value: `--policy: unknown view id "nope"`. A message that
    /// already starts with the flag (the parsers of `nbv_scene::rules` name it) is kept as
    /// it is, so the flag is not repeated.
    pub(crate) fn flag(flag: &str, message: impl std::fmt::Display) -> Self {
        let message = message.to_string();
        let named = message
            .strip_prefix(flag)
            .is_some_and(|rest| rest.starts_with(": "));
        Self {
            context: None,
            message: if named {
                message
            } else {
                format!("{flag}: {message}")
            },
        }
    }

    /// An error about neither a file nor a flag (the message says what it is about).
    pub(crate) fn bare(message: impl std::fmt::Display) -> Self {
        Self {
            context: None,
            message: message.to_string(),
        }
    }

    /// Refuses `doc`, about to be printed, when it holds a NaN or an infinity (JSON would
    /// show `null`): `source` names the input it was computed from.
    pub(crate) fn check_finite<T: serde::Serialize + ?Sized>(
        source: &str,
        doc: &T,
    ) -> Result<(), Self> {
        match nbv_scene::output::first_non_finite(doc) {
            None => Ok(()),
            Some((path, value)) => Err(Self::new(
                source,
                format!(
                    "the result is not a finite number: {path} is {value} (the inputs are too \
                     extreme for f64 arithmetic)"
                ),
            )),
        }
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.context {
            Some(context) => write!(f, "{context}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

/// Parses the arguments, runs the command, reports errors on stderr.
fn main() -> ExitCode {
    use clap::FromArgMatches;
    let parsed = command_taking_negative_numbers(Cli::command())
        .try_get_matches()
        .and_then(|matches| Cli::from_arg_matches(&matches));
    let cli = match parsed {
        Ok(cli) => cli,
        Err(err) => return usage_error(&err),
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("nbv: error: {err}");
            ExitCode::from(EXIT_FAILURE)
        }
    }
}

/// `cmd` with every option that takes a value accepting one that looks like a negative
/// number: `--huber-px -1` reaches the flag's own check ("--huber-px: must be positive")
/// instead of clap's "unexpected argument '-1' found".
fn command_taking_negative_numbers(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|arg| {
        if arg.get_action().takes_values() && !arg.is_positional() {
            arg.allow_negative_numbers(true)
        } else {
            arg
        }
    })
    .mut_subcommands(command_taking_negative_numbers)
}

/// Reports clap's error (exit 2) as `nbv: error: ...`: a rejected value as
/// `nbv: error: --threads: why`, with clap's hint to `--help` after it. Help and version
/// requests print as clap prints them.
fn usage_error(err: &clap::Error) -> ExitCode {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    if !err.use_stderr() {
        // --help, --version: not errors.
        let _ = err.print();
        return ExitCode::SUCCESS;
    }
    let flag = match err.get(ContextKind::InvalidArg) {
        Some(ContextValue::String(arg)) => arg.split_whitespace().next().map(str::to_owned),
        _ => None,
    };
    let why = std::error::Error::source(err).map(ToString::to_string);
    let rendered = err.render().to_string();
    let text = match (err.kind(), flag, why) {
        (ErrorKind::ValueValidation, Some(flag), Some(why)) => {
            format!("{flag}: {why}\n\nFor more information, try '--help'.\n")
        }
        _ => rendered
            .strip_prefix("error: ")
            .unwrap_or(&rendered)
            .to_owned(),
    };
    eprint!("nbv: error: {text}");
    ExitCode::from(u8::try_from(err.exit_code()).unwrap_or(EXIT_USAGE))
}

fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Generate(args) => generate::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::View(args) => view::run(&args),
        Command::Eval(args) => eval::run(&args),
        Command::Plot(command) => plot::run(&command),
        Command::Check(args) => {
            let (name, scene) = input::read_scene(&args.scene)?;
            // Every check of rank, select and simulate, so that a scene that passes here
            // does not fail there on its own data.
            scene
                .check_commands()
                .map_err(|e| CliError::new(name.clone(), e))?;
            let has_normals = scene.object.normals_object.is_some();
            let report = scene.object.mesh.as_ref().map(|m| m.report());
            let sampled = scene
                .object
                .sample
                .filter(|_| report.is_some())
                .map(|_| scene.object.points_object.len());
            let text = match args.format {
                Format::Json => {
                    let mut text = serde_json::to_string_pretty(&CheckJson {
                        version: 1,
                        check: "ok",
                        point_count: scene.object.points_object.len(),
                        normals: has_normals,
                        candidate_count: scene.candidates.len(),
                        lambda: scene.lambda,
                        triangle_count: report.map(|r| r.triangles),
                        degenerate_triangle_count: report.map(|r| r.degenerate_dropped),
                        sampled_point_count: sampled,
                    })
                    .map_err(|e| CliError::new("<stdout>", format!("cannot serialise: {e}")))?;
                    text.push('\n');
                    text
                }
                Format::Table => format!(
                    "{name}: ok: {} points ({}{}), {} candidates, lambda {}\n",
                    scene.object.points_object.len(),
                    if has_normals {
                        "with normals"
                    } else {
                        "without normals"
                    },
                    match (report, sampled) {
                        (Some(r), Some(_)) => format!(
                            ", sampled from a mesh of {} triangles, {} degenerate dropped",
                            r.triangles, r.degenerate_dropped
                        ),
                        (Some(r), None) => format!(
                            ", mesh of {} triangles, {} degenerate dropped",
                            r.triangles, r.degenerate_dropped
                        ),
                        _ => String::new(),
                    },
                    scene.candidates.len(),
                    nbv::error::short_number(scene.lambda)
                ),
            };
            input::write_stdout(&text)
        }
        Command::Completions { shell } => {
            let mut text = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "nbv", &mut text);
            input::write_stdout(&String::from_utf8_lossy(&text))
        }
        Command::Man => {
            let mut text = Vec::new();
            clap_mangen::Man::new(Cli::command())
                .render(&mut text)
                .map_err(|e| {
                    CliError::new("<stdout>", format!("cannot render the man page: {e}"))
                })?;
            input::write_stdout(&String::from_utf8_lossy(&text))
        }
        Command::Import(command) => formats::import(&command),
        Command::Scene(args) => formats::scene(&args),
        Command::Export(command) => formats::export(&command),
        Command::Rank(args) => rank::rank(&args),
        Command::Select(args) => rank::select(&args),
        Command::Bench(args) => rank::bench(&args),
    }
}
