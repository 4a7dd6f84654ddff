//! `nbv simulate`: run the sense → update → stop loop on a scene with simulated pixels.

use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};
use nbv::cli_simulate::{
    DEFAULT_MAX_STEPS, SimulateOptions, format_table, parse_policy, parse_stop, simulate_scene,
};
use pose_belief::Se3;

use super::input::{read_scene, write_stdout};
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
    /// View policy: greedy, gain-cost:LAMBDA, random, fixed:ID,ID,...
    #[arg(long, default_value = "greedy")]
    policy: String,
    /// Stopping rule(s), joined by '+': views:N, cost:C, std:T_M,R_RAD, psucc:RHO:H1,..,H6.
    #[arg(long, default_value = "std:0.001,0.01+views:10")]
    stop: String,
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

/// Runs the subcommand.
pub(crate) fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let (_, scene) = read_scene(&args.scene)?;
    let truth = match &args.true_pose {
        None => None,
        Some(path) => {
            let name = path.display().to_string();
            let text = std::fs::read_to_string(path)
                .map_err(|e| CliError::new(name.clone(), format!("cannot read: {e}")))?;
            Some(serde_json::from_str::<Se3>(&text).map_err(|e| CliError::new(name, e))?)
        }
    };
    let options = SimulateOptions {
        policy: parse_policy(&args.policy).map_err(|e| CliError::new("--policy", e))?,
        stop: parse_stop(&args.stop).map_err(|e| CliError::new("--stop", e))?,
        seed: args.seed,
        trials: args.trials as usize,
        huber_px: args.huber_px,
        allow_repeats: args.allow_repeats,
        max_steps: DEFAULT_MAX_STEPS,
    };
    let bar = (args.trials > 1).then(|| {
        let bar = ProgressBar::new(u64::from(args.trials));
        if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} trials {eta}") {
            bar.set_style(style);
        }
        bar
    });
    let report = simulate_scene(&scene, truth, &options, &mut |done| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    })
    .map_err(|e| CliError::new("simulate", e))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let text = match args.format {
        Format::Table => format_table(&report),
        Format::Json => {
            let mut s =
                serde_json::to_string_pretty(&report).map_err(|e| CliError::new("<stdout>", e))?;
            s.push('\n');
            s
        }
    };
    write_stdout(&text)
}
