//! Section 4 of `docs/validation.md`: a symmetric object (a can), symmetry-aware greedy
//! against plain greedy, views until the symmetry-aware stop rule holds.
//!
//! Shared by the `validation_report` example (which writes the whole document) and the
//! `symmetry_validation` example (which rewrites this section alone). Every number is seeded.

use std::error::Error;
use std::fmt::Write as _;

use camera::ObjectPoints;
use nalgebra::{Matrix6, Point3, Vector3, Vector6};
use nbv::symmetry::{ContinuousSymmetry, ObjectSymmetries};
use nbv_active::active_loop::ActiveLoop;
use nbv_active::policy::InformationGreedy;
use nbv_active::sensor::SimulatedSensor;
use nbv_active::simulate::{LoopScene, TruthSpec, trial_truth};
use nbv_active::stopping::{
    IntervalKind, MonteCarloSettings, PoseErrorModel, PoseErrorRule, PoseMetric, StopReason,
    StoppingRule,
};
use pose_belief::{PoseGaussian, Se3};

/// Trials per policy.
pub const SYMMETRY_TRIALS: usize = 200;
/// Master seed (the report's).
pub const SYMMETRY_SEED: u64 = 20_261_213;
/// The can: radius and height, metres.
const CAN_RADIUS_M: f64 = 0.04;
const CAN_HEIGHT_M: f64 = 0.12;
/// Points per side ring (3 rings) and per cap (2 caps, at 60 % of the radius).
const RING_POINTS: usize = 12;
const CAP_POINTS: usize = 6;
/// Prior standard deviations: 2 cm per translation axis, 0.1 rad of tilt, 0.3 rad of spin
/// about the axis (a detector cannot tell a can's angle).
const PRIOR_STD: [f64; 6] = [0.02, 0.02, 0.02, 0.1, 0.1, 0.3];
/// Stop rule: P(MSSD ≤ 0.5 mm) ≥ 0.95, 200 belief samples, Wilson 95 % (1 mm is reached by
/// both policies after 2 views in every trial, too coarse to tell them apart).
const MSSD_TAU_M: f64 = 0.0005;
const MSSD_RHO: f64 = 0.95;
const MSSD_SAMPLES: u64 = 200;
const MSSD_CONFIDENCE: f64 = 0.95;
/// View cap.
const VIEW_CAP: usize = 12;

/// The can scene: the standard loop scene's camera and 32 views, a can of 48 points about
/// the object's z axis, and the prior above; with the can's symmetry or without.
pub fn can_scene(symmetric: bool) -> Result<(LoopScene, ObjectSymmetries), Box<dyn Error>> {
    let mut scene = LoopScene::standard()?;
    let mut points = Vec::new();
    let mut normals = Vec::new();
    for ring in 0..3 {
        let z = CAN_HEIGHT_M * (f64::from(ring) / 2.0 - 0.5);
        for k in 0..RING_POINTS {
            let a = std::f64::consts::TAU * k as f64 / RING_POINTS as f64;
            points.push(Point3::new(
                CAN_RADIUS_M * a.cos(),
                CAN_RADIUS_M * a.sin(),
                z,
            ));
            normals.push(Vector3::new(a.cos(), a.sin(), 0.0));
        }
    }
    for sign in [-1.0, 1.0] {
        for k in 0..CAP_POINTS {
            let a = std::f64::consts::TAU * k as f64 / CAP_POINTS as f64;
            let r = 0.6 * CAN_RADIUS_M;
            points.push(Point3::new(
                r * a.cos(),
                r * a.sin(),
                sign * CAN_HEIGHT_M / 2.0,
            ));
            normals.push(Vector3::new(0.0, 0.0, sign));
        }
    }
    scene.points = ObjectPoints::try_new(&points, Some(&normals))?;
    let cov = Matrix6::from_diagonal(&Vector6::from_iterator(PRIOR_STD.iter().map(|s| s * s)));
    scene.prior = PoseGaussian::try_new(Se3::identity(), cov)?;
    let can = ObjectSymmetries::try_new(
        vec![ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?],
        vec![],
    )?;
    scene.symmetries = if symmetric {
        can.clone()
    } else {
        ObjectSymmetries::none()
    };
    Ok((scene, can))
}

/// One policy's outcome over the trials.
struct Outcome {
    views: Vec<usize>,
    reached: usize,
    realised_within: usize,
    mean_first_gain: f64,
}

fn run(symmetric: bool) -> Result<Outcome, Box<dyn Error>> {
    let (scene, can) = can_scene(symmetric)?;
    let scorer = scene.scorer()?;
    let active = ActiveLoop {
        success_symmetries: Some(can.clone()),
        max_steps: VIEW_CAP,
        ..ActiveLoop::new(&scorer)
    };
    let mc = MonteCarloSettings::try_new(
        MSSD_SAMPLES,
        SYMMETRY_SEED,
        MSSD_CONFIDENCE,
        IntervalKind::Wilson,
    )?;
    let stop = StoppingRule::AnyOf {
        rules: vec![
            StoppingRule::PoseError(Box::new(PoseErrorRule::try_new(
                PoseMetric::Mssd,
                MSSD_TAU_M,
                MSSD_RHO,
                mc,
            )?)),
            StoppingRule::MaxViews { views: VIEW_CAP },
        ],
    };
    let points: Vec<Point3<f64>> = (0..scene.points.len())
        .filter_map(|i| scene.points.point(i))
        .collect();
    let model = PoseErrorModel::try_new(points, &can)?;
    let mut out = Outcome {
        views: Vec::new(),
        reached: 0,
        realised_within: 0,
        mean_first_gain: 0.0,
    };
    for i in 0..SYMMETRY_TRIALS {
        let truth = trial_truth(&scene.prior, &TruthSpec::SampleFromPrior, SYMMETRY_SEED, i);
        let mut sensor = SimulatedSensor::new(
            &scene.camera,
            &scene.points,
            truth,
            scene.sigma_px,
            SYMMETRY_SEED ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
        );
        let log = active.run(&scene.prior, &mut InformationGreedy, &stop, &mut sensor)?;
        out.views.push(log.steps.len());
        if matches!(log.stop_reason, StopReason::PoseErrorReached { .. }) {
            out.reached += 1;
        }
        if model.mssd(log.final_belief.mean(), &truth) <= MSSD_TAU_M {
            out.realised_within += 1;
        }
        out.mean_first_gain += log.steps.first().map_or(0.0, |s| s.predicted_gain_nats);
    }
    out.mean_first_gain /= SYMMETRY_TRIALS as f64;
    Ok(out)
}

/// The section's Markdown, starting with its `## 4.` heading.
pub fn symmetry_section() -> Result<String, Box<dyn Error>> {
    let aware = run(true)?;
    let plain = run(false)?;
    let mut md = String::new();
    writeln!(
        md,
        "## 4. A symmetric object: symmetry-aware greedy against plain greedy\n"
    )?;
    writeln!(
        md,
        "Generated by `cargo run --release -p nbv-examples --example symmetry_validation` (seed {SYMMETRY_SEED}, {SYMMETRY_TRIALS} trials per policy; the same truths and noise seeds for both). \
         **Scene** (`examples/symmetric_validation.rs`): the standard scene's camera and 32 views, with the box replaced by a can, radius {:.0} mm and height {:.0} mm about the object's z axis, \
         {} points (3 rings of {RING_POINTS}, 2 caps of {CAP_POINTS}, back faces culled), `object.symmetries` = one axis z through the origin. \
         Prior: 2 cm per translation axis, 0.1 rad of tilt, 0.3 rad of spin about the axis; truths drawn from it.\n",
        CAN_RADIUS_M * 1e3,
        CAN_HEIGHT_M * 1e3,
        3 * RING_POINTS + 2 * CAP_POINTS
    )?;
    writeln!(
        md,
        "Both policies take the view of largest predicted gain (information-greedy). *Symmetry-aware* scores with the quotient gain ½ logdet(I + PΣPᵀ I_v) \
         ([`derivations/symmetry.md`](derivations/symmetry.md)); *plain* with ½ logdet(I + ΣJ_v), which also rewards the spin. \
         Both stop by the same symmetry-aware rule, measured in the quotient: the lower end of the 95 % Wilson interval of P(MSSD(T̄, T) ≤ {:.1} mm) over {MSSD_SAMPLES} belief samples reaches {MSSD_RHO} \
         (`--stop mssd:{MSSD_TAU_M}:{MSSD_RHO}:{MSSD_SAMPLES}`), or {VIEW_CAP} views.\n",
        MSSD_TAU_M * 1e3
    )?;
    writeln!(
        md,
        "| policy | mean views | median | 90th percentile | trials stopped by the MSSD rule | final MSSD ≤ τ against the truth | mean predicted gain of the first view (nats) |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|")?;
    for (name, o) in [("symmetry-aware greedy", &aware), ("plain greedy", &plain)] {
        let mut v = o.views.clone();
        v.sort_unstable();
        let mean = v.iter().sum::<usize>() as f64 / v.len() as f64;
        let median = if v.len() % 2 == 0 {
            (v[v.len() / 2 - 1] + v[v.len() / 2]) as f64 / 2.0
        } else {
            v[v.len() / 2] as f64
        };
        let p90 = v[((v.len() as f64 * 0.9).ceil() as usize).saturating_sub(1)];
        writeln!(
            md,
            "| {name} | {mean:.2} | {median:.1} | {p90} | {} / {SYMMETRY_TRIALS} | {} / {SYMMETRY_TRIALS} | {:.2} |",
            o.reached, o.realised_within, o.mean_first_gain
        )?;
    }
    writeln!(
        md,
        "\nThe plain gain's extra nats (the last column) are the spin's: the simulated sensor knows which model point each pixel is, so the spin is observable in simulation, though no real camera can tell a can's angle. \
         **Result:** on this scene the two policies need the same number of views to the quotient stop rule, within the trial-to-trial spread (a pilot with 0.6 rad of spin gave the same picture, and at τ = 1 mm both stop after 2 views in every trial): every view of this hemisphere that sees the can's side informs the spin and the quotient together, so the spin's nats raise all views alike and rarely change which one is largest. \
         What the quotient gain changes here is the number it reports (nats that a view can actually deliver, and a prior spread along the axis that earns nothing, `crates/nbv/tests/it/symmetry_gain.rs`), not the views it picks; a scene whose views differ in how much of their information is spin (e.g. views along the axis against views of the side, or fewer, sparser rings) is where picks should differ, and is not measured here."
    )?;
    Ok(md)
}
