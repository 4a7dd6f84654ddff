//! `nbv eval`: every policy on every scene of a suite (the runner is `nbv_eval`'s), the
//! records as JSON, a summary table (aligned or Markdown) and SVG plots.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;

use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};
use nbv_eval::summary::{SUMMARY_HEADERS, markdown, summarise, summary_cells};
use nbv_eval::{EvalRecord, NotComputed, Suite, SuiteResult, run_suite_with_progress};
use serde::Serialize;

use super::input::write_output;
use super::output::{OUTPUT_VERSION, json_text};
use super::{CliError, eval_plots};

/// Output format of `nbv eval`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum EvalFormat {
    /// Every scene × policy record as JSON.
    Json,
    /// The per-policy summary as an aligned table for people.
    Table,
    /// The per-policy summary as a Markdown table.
    Markdown,
}

/// Arguments of `nbv eval`.
#[derive(Debug, clap::Args)]
pub(crate) struct EvalArgs {
    /// Suite: a manifest (JSON: version, scenes, k, and optionally name, policies, trials,
    /// seed, stop), a folder holding suite.json, or a folder of scene files.
    suite: PathBuf,
    /// Worker threads, 1 to 256: scenes run in parallel (default: all cores). The results
    /// are the same for every N, except the wall times.
    #[arg(long, value_name = "N", value_parser = super::parse_threads)]
    threads: Option<u16>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = EvalFormat::Table)]
    format: EvalFormat,
    /// Also write SVG plots into DIR (created if missing): gain-vs-k.svg,
    /// views-to-stop.svg, ratio-to-bound.svg.
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// Nats per unit cost for every scene of the suite, in place of each scene's own
    /// lambda (as `rank --lambda`).
    #[arg(long, value_name = "LAMBDA")]
    lambda: Option<f64>,
    /// Write the output to FILE instead of stdout.
    #[arg(long, short, value_name = "FILE")]
    output: Option<PathBuf>,
}

/// A failed scene in `nbv eval --format json`.
#[derive(Serialize)]
struct FailureJson {
    scene: String,
    scene_index: usize,
    error: String,
}

/// `nbv eval --format json`.
#[derive(Serialize)]
struct EvalJson<'a> {
    version: u32,
    suite: &'a str,
    k: usize,
    trials: usize,
    seed: u64,
    records: &'a [EvalRecord],
    not_computed: &'a [NotComputed],
    failures: Vec<FailureJson>,
}

/// Runs the subcommand.
pub(crate) fn run(args: &EvalArgs) -> Result<(), CliError> {
    let mut suite = Suite::from_path(&args.suite).map_err(CliError::bare)?;
    suite.spec.lambda = super::flags::lambda_override(args.lambda)?;
    let threads = match args.threads {
        Some(n) => usize::from(n),
        None => std::thread::available_parallelism().map_or(1, usize::from),
    };
    let bar = (std::io::stderr().is_terminal() && suite.scenes.len() > 1).then(|| {
        let bar = ProgressBar::new(suite.scenes.len() as u64);
        if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} scenes {eta}") {
            bar.set_style(style);
        }
        bar
    });
    let result = run_suite_with_progress(&suite, threads, &|done| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    })
    .map_err(|e| CliError::flag("--threads", e))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    for failure in &result.failures {
        eprintln!("nbv: error: {}", failure.error);
    }
    let text = match args.format {
        EvalFormat::Json => {
            let doc = json_doc(&suite, &result);
            CliError::check_finite(&args.suite.display().to_string(), &doc)?;
            json_text(&doc)?
        }
        EvalFormat::Table => table(&suite, &result),
        EvalFormat::Markdown => markdown_text(&suite, &result),
    };
    if let Some(dir) = &args.plots {
        eval_plots::write_all(dir, &suite.name, suite.spec.k, &result.records)?;
    }
    write_output(args.output.as_deref(), &text)?;
    match result.failures.len() {
        0 => Ok(()),
        failed => Err(CliError::new(
            args.suite.display().to_string(),
            format!(
                "{failed} of {} scenes failed (errors above); the results of the others were \
                 written",
                suite.scenes.len()
            ),
        )),
    }
}

fn json_doc<'a>(suite: &'a Suite, result: &'a SuiteResult) -> EvalJson<'a> {
    EvalJson {
        version: OUTPUT_VERSION,
        suite: &suite.name,
        k: suite.spec.k,
        trials: suite.spec.trials,
        seed: suite.spec.seed,
        records: &result.records,
        not_computed: &result.not_computed,
        failures: result
            .failures
            .iter()
            .map(|f| FailureJson {
                scene: f.scene.clone(),
                scene_index: f.scene_index,
                error: f.error.to_string(),
            })
            .collect(),
    }
}

/// What follows both summaries: the policies not run and the scenes that failed.
fn notes(result: &SuiteResult) -> String {
    let mut out = String::new();
    if !result.not_computed.is_empty() {
        let _ = writeln!(out, "\nNot computed:");
        for n in &result.not_computed {
            let _ = writeln!(out, "- {} on {}: {}", n.policy, n.scene, n.reason);
        }
    }
    if !result.failures.is_empty() {
        let _ = writeln!(out, "\nFailed scenes:");
        for f in &result.failures {
            let _ = writeln!(out, "- {}", f.error);
        }
    }
    out
}

fn markdown_text(suite: &Suite, result: &SuiteResult) -> String {
    let mut out = markdown(&suite.name, suite.spec.k, &summarise(&result.records));
    out.push_str(&notes(result));
    out
}

/// The summary as an aligned table: a line naming the suite, then one row per policy.
fn table(suite: &Suite, result: &SuiteResult) -> String {
    let rows = summary_cells(&summarise(&result.records));
    let mut widths = SUMMARY_HEADERS.map(|h| h.chars().count());
    for row in &rows {
        for (w, c) in widths.iter_mut().zip(row) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: &[String]| {
        let mut s = String::new();
        for (i, (c, w)) in cells.iter().zip(widths).enumerate() {
            let pad = w.saturating_sub(c.chars().count());
            if i == 0 {
                let _ = write!(s, "{c}{}", " ".repeat(pad));
            } else {
                let _ = write!(s, "  {}{c}", " ".repeat(pad));
            }
        }
        s.trim_end().to_owned()
    };
    let mut out = format!(
        "suite {}: {} scenes ({} failed), k = {}, {} trials per scene and policy; \
         mean ± 95 % t interval over scenes\n",
        suite.name,
        suite.scenes.len(),
        result.failures.len(),
        suite.spec.k,
        suite.spec.trials
    );
    let _ = writeln!(out, "{}", line(&SUMMARY_HEADERS.map(str::to_owned)));
    for row in &rows {
        let _ = writeln!(out, "{}", line(row));
    }
    out.push_str(&notes(result));
    out
}
