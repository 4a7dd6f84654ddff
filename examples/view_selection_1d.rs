//! The lesson's 1-D view-selection lab (section 7): 360 angle cells on
//! [-π, π) without the endpoint, 12 candidate views on the same kind of grid,
//! the feature-visible model σ(κ cos(θ − a)) with κ = 4, true angle 0.7 rad.
//!
//! Each step picks the view of largest expected information gain (ties: the
//! lowest index), observes z, and updates the belief by Bayes' rule.
//!
//! ```text
//! cargo run -p nbv-examples --example view_selection_1d
//! cargo run -p nbv-examples --example view_selection_1d -- --replay 1,0,1,1,0,1
//! cargo run -p nbv-examples --example view_selection_1d -- --seed 7 --steps 10 --json
//! ```
//!
//! Options: `--replay Z,Z,…` use these observations (0 or 1) instead of
//! sampling (the number of steps is then the sequence length);
//! `--seed S` (default 0) seeds `StdRng` for sampling; `--steps N` (default
//! 6); `--json` prints one JSON object per step with keys `step`, `action`,
//! `z`, `info_gain`, `entropy`.

use std::process::ExitCode;

use discrete_belief::labs::{LESSON_THETA_TRUE_RAD, ViewLab};
use discrete_belief::{DiscreteBelief, Observation, ObservationModel};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

const USAGE: &str = "usage: view_selection_1d [--replay Z,Z,...] [--seed S] [--steps N] [--json]";
const DEFAULT_STEPS: usize = 6;

struct Args {
    replay: Option<Vec<usize>>,
    seed: u64,
    steps: usize,
    json: bool,
}

fn parse_args(mut it: impl Iterator<Item = String>) -> Result<Args, String> {
    let mut args = Args {
        replay: None,
        seed: 0,
        steps: DEFAULT_STEPS,
        json: false,
    };
    let mut steps_given = false;
    while let Some(flag) = it.next() {
        let mut value = |name: &str| it.next().ok_or_else(|| format!("{name} needs a value"));
        match flag.as_str() {
            "--replay" => {
                let v = value("--replay")?;
                let zs = v
                    .split(',')
                    .map(|s| match s.trim() {
                        "0" => Ok(0),
                        "1" => Ok(1),
                        other => Err(format!(
                            "--replay: observation `{other}` is not 0 or 1 (in `{v}`)"
                        )),
                    })
                    .collect::<Result<Vec<usize>, String>>()?;
                args.replay = Some(zs);
            }
            "--seed" => {
                let v = value("--seed")?;
                args.seed = v
                    .parse()
                    .map_err(|e| format!("--seed: `{v}` is not a non-negative integer ({e})"))?;
            }
            "--steps" => {
                let v = value("--steps")?;
                args.steps = v
                    .parse()
                    .map_err(|e| format!("--steps: `{v}` is not a non-negative integer ({e})"))?;
                steps_given = true;
            }
            "--json" => args.json = true,
            "-h" | "--help" => return Err(USAGE.to_string()),
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    if let Some(zs) = &args.replay {
        if steps_given && args.steps != zs.len() {
            return Err(format!(
                "--steps {} disagrees with the {} replayed observations",
                args.steps,
                zs.len()
            ));
        }
        args.steps = zs.len();
    }
    Ok(args)
}

fn run(args: &Args) -> Result<(), discrete_belief::DiscreteBeliefError> {
    let lab = ViewLab::lesson()?;
    let planner = lab.planner();
    let mut rng = StdRng::seed_from_u64(args.seed);
    let mut belief = DiscreteBelief::uniform(lab.theta().len())?;
    if !args.json {
        let source = match &args.replay {
            Some(_) => "replayed".to_string(),
            None => format!("sampled, seed {}", args.seed),
        };
        println!(
            "1-D view selection: {} cells, {} views, kappa = {}, theta_true = {} rad, z {}",
            lab.theta().len(),
            lab.views().len(),
            lab.model().kappa(),
            LESSON_THETA_TRUE_RAD,
            source
        );
    }
    for step in 0..args.steps {
        let chosen = planner.select(&belief)?;
        let view = lab.views()[chosen.index];
        let z = match &args.replay {
            Some(zs) => zs[step],
            None => {
                // As in the lesson: z = 1 when u < p(z = 1 | theta_true, a).
                let p1 = lab.model().likelihood(1, &LESSON_THETA_TRUE_RAD, &view);
                usize::from(rng.random::<f64>() < p1)
            }
        };
        let (next, _evidence) = planner.update(
            &belief,
            Observation {
                action_index: chosen.index,
                outcome: z,
            },
        )?;
        belief = next;
        let entropy = belief.entropy_nats();
        if args.json {
            // Keys in the documented order; serde_json numbers print the
            // shortest representation that round-trips.
            println!(
                "{{\"step\":{step},\"action\":{},\"z\":{z},\"info_gain\":{},\"entropy\":{}}}",
                serde_json::Number::from_f64(view).map_or("null".into(), |n| n.to_string()),
                serde_json::Number::from_f64(chosen.gain_nats)
                    .map_or("null".into(), |n| n.to_string()),
                serde_json::Number::from_f64(entropy).map_or("null".into(), |n| n.to_string()),
            );
        } else {
            println!(
                "Step {step}: a = {view:.2}, z = {z}, IG = {:.3}, H = {entropy:.3}",
                chosen.gain_nats
            );
        }
    }
    if !args.json {
        let map = lab.theta()[belief.map_index()];
        println!("MAP theta = {map:.3} rad (true {LESSON_THETA_TRUE_RAD} rad)");
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = match parse_args(std::env::args().skip(1)) {
        Ok(a) => a,
        Err(msg) => {
            eprintln!("error: {msg}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
