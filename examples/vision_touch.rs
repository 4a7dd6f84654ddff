//! Vision + touch (lesson section 5): the joint state is the object angle θ
//! (seen by the camera, σ(κ cos(θ − a))) and the position s* of its edge
//! (felt by the finger, σ(α (s* − s))). Every step chooses between moving the
//! camera, touching, or both (factorised joint likelihood), by
//! gain − λ·cost, and stops when a grasp is likely enough to succeed.
//!
//! ```text
//! cargo run -p nbv-examples --example vision_touch
//! cargo run -p nbv-examples --example vision_touch -- --seed 4 --touch-cost 6 --lambda 0.05
//! ```

use std::f64::consts::PI;
use std::process::ExitCode;

use discrete_belief::labs::{VisionTouchConfig, VisionTouchLab};
use discrete_belief::{
    CostBudget, DiscreteBelief, DiscreteBeliefError, FeatureVisibleModel, FirstOf, JointAction,
    Observation, ObservationModel, Progress, Scored, StopDecision, StoppingRule,
    SuccessProbability, TactileLogisticModel,
};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

const USAGE: &str = "usage: vision_touch [--seed S] [--lambda L] [--look-cost C] [--touch-cost C]";
/// Simulated truth: object angle (rad) and edge position (m).
const THETA_TRUE_RAD: f64 = 0.7;
const S_TRUE_M: f64 = 0.42;
/// A grasp planned at (θ, s) works if the truth is within these.
const GRASP_TOL_THETA_RAD: f64 = 20.0 * PI / 180.0;
const GRASP_TOL_S_M: f64 = 0.05;
/// Commit to the grasp once it succeeds with this probability.
const RHO: f64 = 0.9;
/// Give up after this much sensing time (s).
const MAX_COST_S: f64 = 60.0;

fn parse_args(mut it: impl Iterator<Item = String>) -> Result<(u64, VisionTouchConfig), String> {
    let mut seed = 0;
    let mut c = VisionTouchConfig::default();
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{flag} needs a value"));
        let mut number = |name: &str| -> Result<f64, String> {
            let v = value()?;
            let x: f64 = v.parse().map_err(|e| format!("{name}: `{v}`: {e}"))?;
            if !(x.is_finite() && x >= 0.0) {
                return Err(format!("{name} must be finite and non-negative, got {v}"));
            }
            Ok(x)
        };
        match flag.as_str() {
            "--seed" => {
                let v = value()?;
                seed = v.parse().map_err(|e| format!("--seed: `{v}`: {e}"))?;
            }
            "--lambda" => c.lambda = number("--lambda")?,
            "--look-cost" => c.look_cost_s = number("--look-cost")?,
            "--touch-cost" => c.touch_cost_s = number("--touch-cost")?,
            "-h" | "--help" => return Err(USAGE.to_string()),
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    Ok((seed, c))
}

fn wrap(a: f64) -> f64 {
    (a + PI).rem_euclid(2.0 * PI) - PI
}

fn label(a: &JointAction<f64, f64>) -> String {
    match a {
        JointAction::Look(v) => format!("look  a = {v:+.2} rad"),
        JointAction::Touch(p) => format!("touch s = {p:.3} m"),
        JointAction::LookAndTouch(v, p) => format!("both  a = {v:+.2} rad, s = {p:.3} m"),
    }
}

/// Best look, best touch and best combined action for a belief.
fn compare(lab: &VisionTouchLab, b: &DiscreteBelief) -> Result<[Scored; 3], DiscreteBeliefError> {
    let scores = lab.planner().score_all(b)?;
    let cands = lab.planner().candidates();
    let best = |keep: fn(&JointAction<f64, f64>) -> bool| {
        let mut out: Option<Scored> = None;
        for s in &scores {
            if keep(cands[s.index].action()) && out.is_none_or(|o| s.score > o.score) {
                out = Some(*s);
            }
        }
        out.ok_or(DiscreteBeliefError::EmptyCandidates)
    };
    Ok([
        best(|a| matches!(a, JointAction::Look(_)))?,
        best(|a| matches!(a, JointAction::Touch(_)))?,
        best(|a| matches!(a, JointAction::LookAndTouch(..)))?,
    ])
}

fn scenarios(config: VisionTouchConfig) -> Result<(), DiscreteBeliefError> {
    let expensive = VisionTouchConfig {
        touch_cost_s: 20.0,
        ..config
    };
    let (nt, ns) = (config.num_theta, config.num_s);
    let mut known_theta = vec![0.0; nt];
    known_theta[nt / 4] = 1.0;
    let mut known_s = vec![0.0; ns];
    known_s[ns / 3] = 1.0;
    let cases: [(&str, VisionTouchConfig, Vec<f64>, Vec<f64>); 4] = [
        (
            "angle known, edge unknown",
            config,
            known_theta,
            vec![1.0; ns],
        ),
        ("edge known, angle unknown", config, vec![1.0; nt], known_s),
        ("both unknown", config, vec![1.0; nt], vec![1.0; ns]),
        (
            "both unknown, touch costs 20 s",
            expensive,
            vec![1.0; nt],
            vec![1.0; ns],
        ),
    ];
    println!(
        "Which sense? score = gain - lambda * cost (lambda = {} nats/s)",
        config.lambda
    );
    for (name, cfg, tw, sw) in cases {
        let lab = VisionTouchLab::try_new(cfg)?;
        let b = lab.try_product_belief(&tw, &sw)?;
        let best = compare(&lab, &b)?;
        let winner = lab.planner().select(&b)?;
        println!("  {name}:");
        for (kind, s) in ["look ", "touch", "both "].iter().zip(&best) {
            println!(
                "    best {kind}: gain {:.4} nats, cost {:>4.1} s, score {:+.4}",
                s.gain_nats, s.cost, s.score
            );
        }
        println!(
            "    -> {}",
            label(lab.planner().candidates()[winner.index].action())
        );
    }
    println!();
    Ok(())
}

fn closed_loop(seed: u64, config: VisionTouchConfig) -> Result<(), DiscreteBeliefError> {
    let lab = VisionTouchLab::try_new(config)?;
    let camera = FeatureVisibleModel::try_new(config.kappa)?;
    let finger = TactileLogisticModel::try_new(config.alpha)?;
    // One grasp plan per grid state.
    let plans: Vec<Vec<bool>> = lab
        .states()
        .iter()
        .map(|g| {
            lab.states()
                .iter()
                .map(|x| {
                    wrap(x[0] - g[0]).abs() <= GRASP_TOL_THETA_RAD
                        && (x[1] - g[1]).abs() <= GRASP_TOL_S_M
                })
                .collect()
        })
        .collect();
    let success = SuccessProbability::try_new(plans, RHO)?;
    let rule = FirstOf::new(vec![
        Box::new(success.clone()),
        Box::new(CostBudget::try_new(MAX_COST_S)?),
    ]);
    let mut rng = StdRng::seed_from_u64(seed);
    let mut b = DiscreteBelief::uniform(lab.states().len())?;
    let mut progress = Progress::default();
    println!(
        "Closed loop: truth theta = {THETA_TRUE_RAD} rad, s* = {S_TRUE_M} m, seed {seed}; stop at P(grasp succeeds) >= {RHO}"
    );
    println!(" step  action                               z        gain   cost   H (nats)  P_succ");
    loop {
        if let StopDecision::Stop(reason) = rule.check(&b, &progress)? {
            let (plan, p) = success.try_best_plan(&b)?;
            let g = lab.states()[plan];
            println!(
                "stop: {reason:?}\n  grasp at theta = {:.3} rad, s = {:.3} m (P = {p:.3}) after {} steps, {:.1} s of sensing",
                g[0], g[1], progress.steps, progress.cost_spent
            );
            // The belief says P >= rho; the simulator knows whether it is right.
            let works = wrap(THETA_TRUE_RAD - g[0]).abs() <= GRASP_TOL_THETA_RAD
                && (S_TRUE_M - g[1]).abs() <= GRASP_TOL_S_M;
            println!(
                "  in the simulated true state this grasp {}",
                if works { "succeeds" } else { "fails" }
            );
            return Ok(());
        }
        let next = lab.planner().select(&b)?;
        let action = *lab.planner().candidates()[next.index].action();
        let mut draw = || rng.random::<f64>();
        let z_vis = match action.vision() {
            Some(a) => Some(camera.sample_outcome(&THETA_TRUE_RAD, a, draw())?),
            None => None,
        };
        let z_tac = match action.touch() {
            Some(s) => Some(finger.sample_outcome(&S_TRUE_M, s, draw())?),
            None => None,
        };
        let outcome = match (z_vis, z_tac) {
            // Joint outcome z = z_vis * K_tac + z_tac (as LikelihoodTable::try_product).
            (Some(v), Some(t)) => v * finger.num_outcomes(&S_TRUE_M) + t,
            (Some(v), None) => v,
            (None, Some(t)) => t,
            (None, None) => 0,
        };
        b = lab
            .planner()
            .update(
                &b,
                Observation {
                    action_index: next.index,
                    outcome,
                },
            )?
            .0;
        progress.steps += 1;
        progress.cost_spent += next.cost;
        let show = |z: Option<usize>| z.map_or("-".to_string(), |z| z.to_string());
        println!(
            "{:>5}  {:<36} {}/{}  {:>8.4}  {:>5.1}  {:>8.4}  {:.3}",
            progress.steps,
            label(&action),
            show(z_vis),
            show(z_tac),
            next.gain_nats,
            next.cost,
            b.entropy_nats(),
            success.try_best_plan(&b)?.1
        );
    }
}

fn main() -> ExitCode {
    let (seed, config) = match parse_args(std::env::args().skip(1)) {
        Ok(a) => a,
        Err(msg) => {
            eprintln!("error: {msg}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match scenarios(config).and_then(|()| closed_loop(seed, config)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
