//! `nbv simulate`: run the sense → update → stop loop on a scene with simulated pixels.

use std::path::PathBuf;

use std::fmt::Write as _;

use indicatif::{ProgressBar, ProgressStyle};
use nbv_active::active_loop::DEFAULT_LOOP_MAX_STEPS;
use nbv_active::policy::PolicySpec;
use nbv_active::simulate::{SimulationReport, SimulationSpec, TruthSpec};
use nbv_scene::rules::{
    parse_gripper_pose, parse_policy, parse_pose_json, parse_stop_in_gripper, parse_stop_json,
};
use pose_belief::Se3;

use serde::Serialize;

use super::flags::lambda_override;
use super::input::{read_scene, write_stdout};
use super::output::{MM_PER_M, MRAD_PER_RAD, OUTPUT_VERSION, json_text};
use super::{CliError, Format};

/// Arguments of `nbv simulate`.
#[derive(Debug, clap::Args)]
pub(crate) struct SimulateArgs {
    /// Scene file (JSON, format version 1); `-` reads stdin.
    scene: PathBuf,
    /// True object pose `T_world_object` (JSON pose: translation + quaternion or rotation).
    /// Without it every trial draws the truth from the scene's belief.
    #[arg(long, value_name = "POSE.json")]
    true_pose: Option<PathBuf>,
    /// Master seed (trial i derives its own streams from it).
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// View policy: score (the scene's gain − lambda · cost, the view `nbv rank` puts
    /// first), greedy (gain alone), gain-cost:LAMBDA, random, fixed:ID,ID,...
    #[arg(long, default_value = SCORE_POLICY)]
    policy: String,
    /// Trade-off of the `score` policy instead of the scene's (nats per unit cost).
    #[arg(long, value_name = "LAMBDA", allow_negative_numbers = true)]
    lambda: Option<f64>,
    /// Stopping rule(s), joined by '+': views:N, cost:C, std:T_M,R_RAD, psucc:RHO:H1,..,H6,
    /// mssd:TAU_M:RHO[:SAMPLES], adds:TAU_M:RHO[:SAMPLES] (symmetry-aware, Monte Carlo)
    /// [default: std:0.001,0.01+views:10].
    #[arg(long, conflicts_with = "stop_file")]
    stop: Option<String>,
    /// Stopping rule as JSON (a serialised `nbv_active::stopping::StoppingRule`), checked like --stop.
    #[arg(long, value_name = "RULE.json")]
    stop_file: Option<PathBuf>,
    /// Gripper frame on the object, `T_object_gripper` as TX,TY,TZ,QW,QX,QY,QZ (metres,
    /// Hamilton quaternion): the psucc box and the std thresholds are then in this frame.
    #[arg(long, value_name = "TX,TY,TZ,QW,QX,QY,QZ", conflicts_with_all = ["gripper_file", "stop_file"], allow_hyphen_values = true)]
    gripper: Option<String>,
    /// Gripper frame `T_object_gripper` as a JSON pose file (translation + quaternion or
    /// rotation), instead of --gripper.
    #[arg(long, value_name = "POSE.json", conflicts_with = "stop_file")]
    gripper_file: Option<PathBuf>,
    /// Number of trials.
    #[arg(long, value_name = "T", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    trials: u32,
    /// Huber threshold in pixels (default: plain least squares).
    #[arg(long, value_name = "PX")]
    huber_px: Option<f64>,
    /// Allow a view to be taken more than once.
    #[arg(long)]
    allow_repeats: bool,
    /// Output format (JSON: every trial's step log and the summary).
    #[arg(long, value_enum, default_value_t = Format::Table)]
    format: Format,
}

/// The default of `--stop`.
const DEFAULT_STOP: &str = "std:0.001,0.01+views:10";

/// The default `--policy`: the scene's score, gain − lambda · cost, as `nbv rank` ranks.
const SCORE_POLICY: &str = "score";

/// `nbv simulate --format json`: the output version, then the library's
/// [`SimulationReport`] as it serialises itself.
#[derive(Serialize)]
struct SimulationJson<'a> {
    version: u32,
    #[serde(flatten)]
    report: &'a SimulationReport,
}

fn read_text(path: &std::path::Path) -> Result<String, CliError> {
    std::fs::read_to_string(path)
        .map_err(|e| CliError::new(path.display().to_string(), format!("cannot read: {e}")))
}

/// A pose file, with named quaternion fields as in scene files (arrays are refused: their
/// order is ambiguous, see [`parse_pose_json`]).
fn read_pose(path: &std::path::Path) -> Result<Se3, CliError> {
    parse_pose_json(&read_text(path)?).map_err(|e| CliError::new(path.display().to_string(), e))
}

/// Runs the subcommand.
pub(crate) fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let lambda = lambda_override(args.lambda)?;
    let (name, scene) = read_scene(&args.scene)?;
    let truth = args.true_pose.as_deref().map(read_pose).transpose()?;
    let t_object_gripper = match (&args.gripper, &args.gripper_file) {
        (Some(s), _) => Some(parse_gripper_pose(s).map_err(|e| CliError::flag("--gripper", e))?),
        (None, Some(path)) => Some(read_pose(path)?),
        (None, None) => None,
    };
    let stop = match &args.stop_file {
        Some(path) => parse_stop_json(&read_text(path)?)
            .map_err(|e| CliError::new(path.display().to_string(), e))?,
        None => parse_stop_in_gripper(
            args.stop.as_deref().unwrap_or(DEFAULT_STOP),
            t_object_gripper.as_ref(),
        )
        .map_err(|e| CliError::flag("--stop", e))?,
    };
    // The default is the one scorer's gain − lambda · cost, with the scene's lambda
    // unless overridden.
    let policy = if args.policy == SCORE_POLICY {
        PolicySpec::GainMinusCost {
            lambda: lambda.unwrap_or(scene.lambda),
        }
    } else {
        parse_policy(&args.policy).map_err(|e| CliError::flag("--policy", e))?
    };
    policy
        .check(
            &scene
                .to_loop_scene()
                .map_err(|e| CliError::new(name.clone(), e))?
                .candidates,
        )
        .map_err(|e| CliError::flag("--policy", e))?;
    if let Some(h) = args.huber_px.filter(|h| !(h.is_finite() && *h > 0.0)) {
        return Err(CliError::flag(
            "--huber-px",
            format!("must be positive and finite, got {h}"),
        ));
    }
    let spec = SimulationSpec {
        policy,
        stop,
        truth: match truth {
            Some(t_world_object) => TruthSpec::Fixed { t_world_object },
            None => TruthSpec::SampleFromPrior,
        },
        seed: args.seed,
        trials: args.trials as usize,
        huber_px: args.huber_px,
        allow_repeats: args.allow_repeats,
        max_steps: DEFAULT_LOOP_MAX_STEPS,
    };
    let bar = (args.trials > 1).then(|| {
        let bar = ProgressBar::new(u64::from(args.trials));
        if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} trials {eta}") {
            bar.set_style(style);
        }
        bar
    });
    let report = scene
        .simulate(&spec, &mut |done| {
            if let Some(b) = &bar {
                b.set_position(done as u64);
            }
        })
        .map_err(|e| CliError::new(name.clone(), e))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    CliError::check_finite(&name, &report)?;
    let text = match args.format {
        Format::Table => format_table(&report),
        Format::Json => json_text(&SimulationJson {
            version: OUTPUT_VERSION,
            report: &report,
        })?,
    };
    write_stdout(&text)
}

/// A people-readable rendering: the first trial's step log, then the summary.
fn format_table(report: &SimulationReport) -> String {
    let mut out = String::new();
    if let Some(first) = report.trials.first() {
        let _ = writeln!(out, "trial 1 ({}):", first.policy);
        // With competing hypotheses, one more column: how many are left after the step,
        // and the heaviest one's label and weight.
        let hypotheses = first.prior_hypotheses.is_some();
        let _ = writeln!(
            out,
            "{:>4}  {:<16} {:>10} {:>10} {:>13} {:>13} {:>8} {:>10} {:>11} {:>8}{}",
            "step",
            "id",
            "cost",
            "gain/nats",
            "H before/nats",
            "H after/nats",
            "seen",
            "err t/mm",
            "err r/mrad",
            "nees",
            if hypotheses {
                "  hypotheses (heaviest: label weight)"
            } else {
                ""
            }
        );
        for s in &first.steps {
            let (t, r, n) = s.error_after.map_or((f64::NAN, f64::NAN, f64::NAN), |e| {
                (
                    e.translation_m * MM_PER_M,
                    e.rotation_rad * MRAD_PER_RAD,
                    e.nees,
                )
            });
            let weights = s
                .hypotheses
                .as_ref()
                .and_then(|w| {
                    w.first()
                        .map(|h| format!("  {:>2} ({}: {:.4})", w.len(), h.label, h.weight))
                })
                .unwrap_or_default();
            let _ = writeln!(
                out,
                "  {:>2}  {:<16} {:>10.4} {:>10.3} {:>13.3} {:>13.3} {:>8} {:>10.3} {:>11.3} {:>8.2}{weights}",
                s.step,
                s.view_id,
                s.cost,
                s.predicted_gain_nats,
                s.entropy_before_nats,
                s.entropy_after_nats,
                s.measurements,
                t,
                r,
                n
            );
        }
        let reason = serde_json::to_value(&first.stop_reason)
            .ok()
            .and_then(|v| v.get("kind").and_then(|k| k.as_str().map(str::to_owned)))
            .unwrap_or_default();
        let _ = writeln!(out, "stopped: {reason}");
        if let Some(truth) = first.true_hypothesis {
            let _ = writeln!(out, "the truth was drawn from hypothesis {truth}");
        }
    }
    let s = &report.summary;
    let _ = writeln!(out, "\nsummary over {} trials:", s.trials);
    let _ = writeln!(
        out,
        "views            mean {:.2}  median {:.1}  p90 {:.0}",
        s.views.mean, s.views.median, s.views.p90
    );
    let _ = writeln!(
        out,
        "final error      mean {:.3} mm / {:.3} mrad  median {:.3} mm / {:.3} mrad",
        s.final_translation_error_m.mean * MM_PER_M,
        s.final_rotation_error_rad.mean * MRAD_PER_RAD,
        s.final_translation_error_m.median * MM_PER_M,
        s.final_rotation_error_rad.median * MRAD_PER_RAD
    );
    let _ = writeln!(
        out,
        "final NEES       mean {:.3} (95 % band for a consistent belief drawn from the prior: [{:.3}, {:.3}])",
        s.final_nees.mean, s.mean_nees_bounds_95.0, s.mean_nees_bounds_95.1
    );
    let _ = writeln!(out, "total cost       mean {:.3}", s.total_cost.mean);
    let reasons: Vec<String> = s
        .stop_reasons
        .iter()
        .map(|(k, v)| format!("{k}: {v}"))
        .collect();
    let _ = writeln!(out, "stop reasons     {}", reasons.join(", "));
    out
}
