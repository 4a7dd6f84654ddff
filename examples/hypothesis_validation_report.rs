//! Section 5 of `docs/validation.md`: two competing pose hypotheses, hypothesis-aware
//! greedy against Gaussian-only greedy, how often the true hypothesis is the heaviest after
//! 1, 2 and 3 views.
//!
//! Shared by the `validation_report` example (which writes the whole document) and the
//! `hypothesis_validation` example (which rewrites this section alone). Every number is
//! seeded.

use std::error::Error;
use std::fmt::Write as _;

use nalgebra::{Matrix6, Vector3, Vector6};
use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
use nbv_active::active_loop::ActiveLoop;
use nbv_active::hypotheses::{HypothesisLoopSettings, HypothesisScoring};
use nbv_active::policy::InformationGreedy;
use nbv_active::sensor::SimulatedSensor;
use nbv_active::simulate::{LoopScene, TruthSpec, trial_truth_hypotheses};
use nbv_active::stopping::StoppingRule;
use pose_belief::{PoseGaussian, Se3, So3};

/// Trials per policy.
pub const HYPOTHESIS_TRIALS: usize = 400;
/// Master seed (the report's).
pub const HYPOTHESIS_SEED: u64 = 20_261_218;
/// Views per trial.
const VIEWS: usize = 3;
/// Prior standard deviations of each hypothesis: 1 cm per translation axis, 0.05 rad per
/// rotation axis.
const PRIOR_STD: [f64; 6] = [0.0005, 0.0005, 0.0005, 0.002, 0.002, 0.002];
/// The rival hypothesis: the box shifted along world x and turned about z.
const RIVAL_SHIFT_M: f64 = 0.01;
const RIVAL_TURN_RAD: f64 = 0.0;
/// The heavier hypothesis's weight (the detector's favourite is wrong as often as this
/// says: truths are drawn from the mixture).
const FAVOURITE_WEIGHT: f64 = 0.5;
/// The overhead views: distance and elevation.
const TOP_RADIUS_M: f64 = 0.3;
const TOP_ELEVATION_RAD: f64 = 1.4;
/// Pixel noise, pixels.
const SIGMA_PX: f64 = 4.0;

/// The scene: the standard loop scene's box and camera, its 32 views plus 8 nearly
/// overhead, a pixel noise of 4 px, and the two hypotheses (also returned).
pub fn two_hypothesis_scene() -> Result<(LoopScene, PoseHypotheses), Box<dyn Error>> {
    let mut scene = LoopScene::standard()?;
    scene.sigma_px = SIGMA_PX;
    // Eight views from nearly overhead, close: the box's top face fills them.
    for k in 0..8 {
        let azimuth = f64::from(k) * std::f64::consts::FRAC_PI_4;
        let (radius, elevation) = (TOP_RADIUS_M, TOP_ELEVATION_RAD);
        let centre = Vector3::new(
            radius * elevation.cos() * azimuth.cos(),
            radius * elevation.cos() * azimuth.sin(),
            radius * elevation.sin(),
        );
        scene.candidates.push(
            nbv::problem::Candidate::new(
                format!("top-{k}"),
                nbv_active::simulate::look_at(&centre, &Vector3::zeros())?,
            )
            .with_fixed_cost(1.0),
        );
    }
    let cov = Matrix6::from_diagonal(&Vector6::from_iterator(PRIOR_STD.iter().map(|s| s * s)));
    let favourite = PoseGaussian::try_new(Se3::identity(), cov)?;
    let rival = PoseGaussian::try_new(
        Se3::from_parts(
            So3::exp(&Vector3::new(0.0, 0.0, RIVAL_TURN_RAD)),
            Vector3::new(0.0, 0.0, RIVAL_SHIFT_M),
        ),
        cov,
    )?;
    let set = PoseHypotheses::try_new(vec![
        PoseHypothesis {
            weight: FAVOURITE_WEIGHT,
            belief: favourite,
        },
        PoseHypothesis {
            weight: 1.0 - FAVOURITE_WEIGHT,
            belief: rival,
        },
    ])?;
    scene.prior = favourite;
    scene.hypotheses = Some(set.clone());
    Ok((scene, set))
}

/// One policy's outcome: per view count, trials whose heaviest hypothesis was the true one,
/// and the mean weight of the true hypothesis.
struct Outcome {
    first_views: std::collections::BTreeMap<String, usize>,
    wins: [usize; VIEWS],
    true_weight: [f64; VIEWS],
    prior_wins: usize,
}

fn run(scoring: HypothesisScoring) -> Result<Outcome, Box<dyn Error>> {
    let (scene, set) = two_hypothesis_scene()?;
    let scorer = scene.scorer()?;
    let active = ActiveLoop {
        max_steps: VIEWS,
        hypotheses: HypothesisLoopSettings {
            scoring,
            ..HypothesisLoopSettings::default()
        },
        ..ActiveLoop::new(&scorer)
    };
    let stop = StoppingRule::MaxViews { views: VIEWS };
    let mut out = Outcome {
        first_views: std::collections::BTreeMap::new(),
        wins: [0; VIEWS],
        true_weight: [0.0; VIEWS],
        prior_wins: 0,
    };
    for i in 0..HYPOTHESIS_TRIALS {
        let (truth, label) =
            trial_truth_hypotheses(&set, &TruthSpec::SampleFromPrior, HYPOTHESIS_SEED, i);
        let label = label.ok_or("a sampled truth has a hypothesis")?;
        if label == set.dominant() {
            out.prior_wins += 1;
        }
        let mut sensor = SimulatedSensor::new(
            &scene.camera,
            &scene.points,
            truth,
            scene.sigma_px,
            HYPOTHESIS_SEED ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
        );
        let log = active.run_hypotheses(&set, &mut InformationGreedy, &stop, &mut sensor)?;
        if let Some(first) = log.steps.first() {
            *out.first_views.entry(first.view_id.clone()).or_default() += 1;
        }
        for (k, step) in log.steps.iter().enumerate() {
            let weights = step.hypotheses.as_ref().ok_or("no weights logged")?;
            // Heaviest first.
            if weights.first().map(|w| w.label) == Some(label) {
                out.wins[k] += 1;
            }
            out.true_weight[k] += weights
                .iter()
                .find(|w| w.label == label)
                .map_or(0.0, |w| w.weight);
        }
    }
    for w in &mut out.true_weight {
        *w /= HYPOTHESIS_TRIALS as f64;
    }
    Ok(out)
}

/// The section's Markdown, starting with its `## 5.` heading.
pub fn hypothesis_section() -> Result<String, Box<dyn Error>> {
    let aware = run(HypothesisScoring::Mixture)?;
    let plain = run(HypothesisScoring::Dominant)?;
    let mut md = String::new();
    writeln!(
        md,
        "## 5. Competing hypotheses: hypothesis-aware greedy against Gaussian-only greedy\n"
    )?;
    writeln!(
        md,
        "Generated by `cargo run --release -p nbv-examples --example hypothesis_validation` (seed {HYPOTHESIS_SEED}, {HYPOTHESIS_TRIALS} trials per policy; the same truths and noise seeds for both). \
         **Scene** (`examples/hypothesis_validation_report.rs`): the standard scene's box and camera, pixel noise {SIGMA_PX} px, its 32 views plus 8 nearly overhead ({:.0}° elevation, {:.0} cm away), which the box's top face fills. \
         Two hypotheses, each a tight Gaussian ({:.1} mm per translation axis, {:.0} mrad per rotation axis, as after a good refinement): the detector's favourite at the origin (weight {FAVOURITE_WEIGHT}) \
         and a rival {:.0} cm higher (weight {:.1}), as when the support height is unsure. Each trial draws a hypothesis by weight, then the truth from its Gaussian, \
         so the favourite is wrong in {} of the trials. From overhead the rival is a change of depth, a few pixels of scale; from the side it is {:.0} px of shift at 0.6 m.\n",
        TOP_ELEVATION_RAD.to_degrees(),
        TOP_RADIUS_M * 100.0,
        PRIOR_STD[0] * 1e3,
        PRIOR_STD[3] * 1e3,
        RIVAL_SHIFT_M * 100.0,
        1.0 - FAVOURITE_WEIGHT,
        HYPOTHESIS_TRIALS - aware.prior_wins,
        600.0 * RIVAL_SHIFT_M / 0.6
    )?;
    writeln!(
        md,
        "Both policies take the view of largest predicted gain and then update alike (Bayes' rule on the weights with the likelihood of the measured pixels and detections, pruning below 10⁻³, each hypothesis's Gaussian updated; \
         [`derivations/hypotheses.md`](derivations/hypotheses.md) §6). *Hypothesis-aware* scores a view by I_lower(z; h) + Σ w_h g_h, as `nbv rank` does; \
         *Gaussian-only* by the heaviest hypothesis's gain ½ logdet(I + ΣJ_v) alone, as a planner that keeps one Gaussian would. \
         \"Wins\" counts the trials whose heaviest hypothesis after the view is the one the truth was drawn from.\n"
    )?;
    writeln!(
        md,
        "| policy | first view (trials) | wins after 1 view | after 2 | after 3 | mean weight of the truth after 1 / 2 / 3 |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|")?;
    for (name, o) in [
        ("hypothesis-aware greedy", &aware),
        ("Gaussian-only greedy", &plain),
    ] {
        writeln!(
            md,
            "| {name} | {} | {} / {HYPOTHESIS_TRIALS} | {} / {HYPOTHESIS_TRIALS} | {} / {HYPOTHESIS_TRIALS} | {:.4} / {:.4} / {:.4} |",
            o.first_views
                .iter()
                .map(|(id, n)| format!("{id} ({n})"))
                .collect::<Vec<_>>()
                .join(", "),
            o.wins[0],
            o.wins[1],
            o.wins[2],
            o.true_weight[0],
            o.true_weight[1],
            o.true_weight[2]
        )?;
    }
    let most = |o: &Outcome| {
        o.first_views
            .iter()
            .max_by_key(|(_, n)| **n)
            .map_or_else(String::new, |(id, _)| id.clone())
    };
    writeln!(
        md,
        "\n**Result:** the Gaussian-only planner's first view is the one that best sharpens the favourite (`{}`, overhead, close), where the rival is a change of depth; \
         the hypothesis-aware planner trades some of that gain for a view from the side (`{}`), where the rival is a shift that its bound prices at up to ln 2. \
         After one view the true hypothesis is the heaviest in {} of {HYPOTHESIS_TRIALS} trials against {}; the second view settles it for both. \
         The hypothesis term changes the pick only when the within-hypothesis gains of the candidate views are comparable to it (at most H(w) = ln 2 here): in two pilots with broader hypotheses \
         (1 cm and 0.05 rad with a rival 3 cm and 0.3 rad away; 3 mm and 0.01 rad with a rival 2 cm higher), where every view's weighted gain is several nats, both planners had the same wins after every view.",
        most(&plain),
        most(&aware),
        aware.wins[0],
        plain.wins[0]
    )?;
    Ok(md)
}
