//! Tactile boundary search on [0, 1] (lesson section 5).
//!
//! Part 1, noiseless finger z = 1{s < s*}: probing at the posterior median
//! halves the support and removes exactly log 2 nats per probe.
//!
//! Part 2, noisy finger p(z = 1) = σ(α (s* − s)): the greedy (most
//! informative) probe against the median probe, first on one skewed belief
//! where they differ, then in seeded closed-loop runs from a uniform prior.
//!
//! ```text
//! cargo run -p nbv-examples --example tactile_probing
//! cargo run -p nbv-examples --example tactile_probing -- --alpha 10 --probes 15 --trials 100 --seed 3
//! ```

use std::process::ExitCode;

use discrete_belief::labs::{TactileLab, TactileNoise};
use discrete_belief::{
    DiscreteBelief, DiscreteBeliefError, Observation, ObservationModel, Scored,
    TactileLogisticModel, TactileStepModel,
};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

const USAGE: &str =
    "usage: tactile_probing [--alpha A] [--probes N] [--trials T] [--seed S] [--cells C]";
/// Cells of the noiseless part: 2^10, so ten probes pin the boundary cell.
const NOISELESS_LOG2_CELLS: u32 = 10;
/// True boundary of the noiseless demonstration (m).
const NOISELESS_S_TRUE_M: f64 = 0.3141;

struct Args {
    alpha: f64,
    probes: usize,
    trials: usize,
    seed: u64,
    cells: usize,
}

fn parse_args(mut it: impl Iterator<Item = String>) -> Result<Args, String> {
    let mut a = Args {
        alpha: 20.0,
        probes: 12,
        trials: 200,
        seed: 0,
        cells: 64,
    };
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--alpha" => {
                let v = value()?;
                a.alpha = v.parse().map_err(|e| format!("--alpha: `{v}`: {e}"))?;
                if !(a.alpha.is_finite() && a.alpha > 0.0) {
                    return Err(format!("--alpha must be positive and finite, got {v}"));
                }
            }
            "--probes" => {
                let v = value()?;
                a.probes = v.parse().map_err(|e| format!("--probes: `{v}`: {e}"))?;
            }
            "--trials" => {
                let v = value()?;
                a.trials = v.parse().map_err(|e| format!("--trials: `{v}`: {e}"))?;
                if a.trials == 0 {
                    return Err("--trials must be at least 1".to_string());
                }
            }
            "--seed" => {
                let v = value()?;
                a.seed = v.parse().map_err(|e| format!("--seed: `{v}`: {e}"))?;
            }
            "--cells" => {
                let v = value()?;
                a.cells = v.parse().map_err(|e| format!("--cells: `{v}`: {e}"))?;
                if a.cells < 2 {
                    return Err("--cells must be at least 2".to_string());
                }
            }
            "-h" | "--help" => return Err(USAGE.to_string()),
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    Ok(a)
}

fn noiseless() -> Result<(), DiscreteBeliefError> {
    let cells = 1usize << NOISELESS_LOG2_CELLS;
    let lab = TactileLab::try_new(cells, TactileNoise::Noiseless)?;
    let mut b = DiscreteBelief::uniform(cells)?;
    println!(
        "Part 1: noiseless finger, {cells} cells, s* = {NOISELESS_S_TRUE_M} m, median probing"
    );
    println!(" probe   s (m)   z  gain (nats)  H (nats)  dH (nats)  support (m)");
    for k in 0..NOISELESS_LOG2_CELLS {
        let m = lab.median(&b)?;
        let s = lab.probes()[m.index];
        let z = TactileStepModel.sample_outcome(&NOISELESS_S_TRUE_M, &s, 0.5)?;
        let h0 = b.entropy_nats();
        b = lab
            .planner()
            .update(
                &b,
                Observation {
                    action_index: m.index,
                    outcome: z,
                },
            )?
            .0;
        println!(
            "{k:>6}  {s:.4}  {z}  {:>11.6}  {:>8.5}  {:>9.6}  {:.6}",
            m.gain_nats,
            b.entropy_nats(),
            h0 - b.entropy_nats(),
            b.support_size() as f64 / cells as f64
        );
    }
    println!(
        "  log 2 = {:.6}; boundary cell centre {:.5} m\n",
        std::f64::consts::LN_2,
        lab.states()[b.map_index()]
    );
    Ok(())
}

fn describe(lab: &TactileLab, s: &Scored) -> String {
    format!(
        "s = {:.4} m, gain {:.4} nats",
        lab.probes()[s.index],
        s.gain_nats
    )
}

fn noisy(args: &Args) -> Result<(), DiscreteBeliefError> {
    let noise = TactileNoise::Logistic { alpha: args.alpha };
    let lab = TactileLab::try_new(args.cells, noise)?;
    let model = TactileLogisticModel::try_new(args.alpha)?;
    println!(
        "Part 2: noisy finger, alpha = {} 1/m, {} cells",
        args.alpha, args.cells
    );

    // Where the two rules differ: a narrow mode holding 60 % of the mass at
    // 0.3 m and the rest spread over [0.5, 1]. The median sits against the
    // mode, where the noisy finger cannot separate the mode's states.
    let spread = lab.states().iter().filter(|&&s| s > 0.5).count() as f64;
    let w: Vec<f64> = lab
        .states()
        .iter()
        .map(|&s| {
            if (s - 0.3).abs() < 0.5 / args.cells as f64 {
                0.6
            } else if s > 0.5 {
                0.4 / spread
            } else {
                0.0
            }
        })
        .collect();
    let skewed = DiscreteBelief::try_from_weights(w)?;
    println!("  skewed belief (60 % at 0.3 m, 40 % over [0.5, 1]):");
    println!(
        "    median probe: {}",
        describe(&lab, &lab.median(&skewed)?)
    );
    println!(
        "    greedy probe: {}",
        describe(&lab, &lab.greedy(&skewed)?)
    );

    // Closed loop from a uniform prior, same true boundaries and draws for
    // both rules.
    let mut rng = StdRng::seed_from_u64(args.seed);
    let mut sum_h = [0.0; 2];
    let mut sum_err = [0.0; 2];
    let mut first_diff = [0usize; 2]; // [runs where rules differ, total runs]
    for _ in 0..args.trials {
        let s_true: f64 = rng.random();
        let draws: Vec<f64> = (0..args.probes).map(|_| rng.random()).collect();
        let mut differed = false;
        for (rule, (h, err)) in sum_h.iter_mut().zip(sum_err.iter_mut()).enumerate() {
            let mut b = DiscreteBelief::uniform(args.cells)?;
            for &u in &draws {
                let greedy = lab.greedy(&b)?;
                let median = lab.median(&b)?;
                if greedy.index != median.index {
                    differed = true;
                }
                let pick = if rule == 0 { greedy } else { median };
                let z = model.sample_outcome(&s_true, &lab.probes()[pick.index], u)?;
                b = lab
                    .planner()
                    .update(
                        &b,
                        Observation {
                            action_index: pick.index,
                            outcome: z,
                        },
                    )?
                    .0;
            }
            *h += b.entropy_nats();
            *err += (lab.states()[b.map_index()] - s_true).abs();
        }
        first_diff[0] += usize::from(differed);
        first_diff[1] += 1;
    }
    let t = args.trials as f64;
    println!(
        "  closed loop, {} probes, {} trials (seed {}): rules disagreed at some step in {} runs",
        args.probes, args.trials, args.seed, first_diff[0]
    );
    println!("    rule     mean final H (nats)   mean |MAP - s*| (m)");
    println!(
        "    greedy   {:>19.4}   {:>19.4}",
        sum_h[0] / t,
        sum_err[0] / t
    );
    println!(
        "    median   {:>19.4}   {:>19.4}",
        sum_h[1] / t,
        sum_err[1] / t
    );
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
    match noiseless().and_then(|()| noisy(&args)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
