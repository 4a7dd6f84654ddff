//! Writes `docs/validation.md` and its SVG plots: NEES consistency of the belief update,
//! information-greedy views against random views and a fixed ring, and the Gaussian
//! stopping bound against Monte Carlo P_succ.
//!
//! Run: `cargo run --release -p nbv-examples --example validation_report`
//! (about a minute on one core). Every number is seeded; rerunning reproduces the files.

use std::error::Error;
use std::fmt::Write as _;

use nalgebra::{Matrix6, Vector6};
use nbv_active::policy::PolicySpec;
use nbv_active::simulate::{
    LoopScene, SimulationReport, SimulationSpec, TruthSpec, run_simulation,
};
use nbv_active::stopping::stats::{chi_square_quantile, wilson_interval};
use nbv_active::stopping::{
    DirectionGroup, DirectionStdRule, IntervalKind, MonteCarloSettings, StoppingRule,
    SuccessRegion, gaussian_success_bounds, monte_carlo_success,
};
use plotters::prelude::*;

/// Trials per policy (the tests use a few dozen; this is the big run).
const TRIALS: usize = 1000;
/// Views per trial in the fixed-budget comparison.
const MAX_VIEWS: usize = 8;
/// View cap for the views-to-threshold comparison.
const THRESHOLD_VIEW_CAP: usize = 16;
/// Translation threshold of the stopping rule, metres (0.3 mm).
const MAX_TRANSLATION_STD_M: f64 = 0.0003;
/// Rotation threshold of the stopping rule, radians (about 0.17°).
const MAX_ROTATION_STD_RAD: f64 = 0.003;
/// Monte Carlo samples per P_succ estimate.
const PSUCC_SAMPLES: u64 = 4000;
/// Level of every interval in the report.
const CONFIDENCE: f64 = 0.99;
/// Gripper-frame tolerance box: ±1 mm in x and z, ±0.6 mm along the closing axis y,
/// ±12 mrad roll and pitch, ±8 mrad yaw.
const GRIPPER_HALF_WIDTHS: [f64; 6] = [0.001, 0.0006, 0.001, 0.012, 0.012, 0.008];
/// Master seed.
const SEED: u64 = 20_261_213;

/// Per view count: (mean translation error m, mean rotation error rad, mean NEES).
type StepMeans = Vec<(f64, f64, f64)>;

fn unit(i: usize) -> Vector6<f64> {
    Vector6::from_fn(|r, _| if r == i { 1.0 } else { 0.0 })
}

fn precise_enough() -> Result<StoppingRule, Box<dyn Error>> {
    let t = DirectionGroup::try_new(
        "translation",
        (0..3).map(unit).collect(),
        MAX_TRANSLATION_STD_M,
    )?;
    let r = DirectionGroup::try_new("rotation", (3..6).map(unit).collect(), MAX_ROTATION_STD_RAD)?;
    Ok(StoppingRule::AnyOf {
        rules: vec![
            StoppingRule::DirectionStd(DirectionStdRule::try_new(vec![t, r])?),
            StoppingRule::MaxViews {
                views: THRESHOLD_VIEW_CAP,
            },
        ],
    })
}

fn spec(policy: &PolicySpec, stop: StoppingRule, seed: u64) -> SimulationSpec {
    SimulationSpec {
        policy: policy.clone(),
        stop,
        truth: TruthSpec::SampleFromPrior,
        seed,
        trials: TRIALS,
        huber_px: None,
        allow_repeats: false,
        max_steps: 64,
    }
}

/// Per view count k = 0..=MAX_VIEWS: (mean translation error m, mean rotation error rad, mean NEES).
fn per_step(report: &SimulationReport) -> StepMeans {
    (0..=MAX_VIEWS)
        .map(|k| {
            let errs: Vec<_> = report
                .trials
                .iter()
                .filter_map(|t| {
                    if k == 0 {
                        t.initial_error
                    } else {
                        t.steps.get(k - 1).and_then(|s| s.error_after)
                    }
                })
                .collect();
            let n = errs.len().max(1) as f64;
            (
                errs.iter().map(|e| e.translation_m).sum::<f64>() / n,
                errs.iter().map(|e| e.rotation_rad).sum::<f64>() / n,
                errs.iter().map(|e| e.nees).sum::<f64>() / n,
            )
        })
        .collect()
}

fn plot_errors(path: &str, series: &[(&str, StepMeans)]) -> Result<(), Box<dyn Error>> {
    let root = SVGBackend::new(path, (820, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let values = || series.iter().flat_map(|(_, v)| v.iter().map(|p| p.0 * 1e3));
    let y_max = values().fold(0.0f64, f64::max) * 1.3;
    let y_min = values().fold(f64::INFINITY, f64::min) * 0.7;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Mean true translation error vs views taken (1000 seeded trials)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..MAX_VIEWS as f64, (y_min..y_max).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("views taken")
        .y_desc("mean translation error (mm, log scale)")
        .draw()?;
    let colours = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
    ];
    for ((name, v), colour) in series.iter().zip(colours) {
        let pts: Vec<(f64, f64)> = v
            .iter()
            .enumerate()
            .map(|(k, p)| (k as f64, p.0 * 1e3))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))?
            .label(*name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart.draw_series(pts.iter().map(|p| Circle::new(*p, 3, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.9))
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}

fn plot_nees(
    path: &str,
    nees: &[(&str, StepMeans)],
    bounds: (f64, f64),
) -> Result<(), Box<dyn Error>> {
    let root = SVGBackend::new(path, (820, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Mean NEES after each view, with the 99% chi-square band (6 dof)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0f64..MAX_VIEWS as f64, 4.5f64..7.5f64)?;
    chart
        .configure_mesh()
        .x_desc("views taken")
        .y_desc("mean NEES")
        .draw()?;
    let band = RGBColor(150, 150, 150);
    for b in [bounds.0, bounds.1] {
        chart.draw_series(LineSeries::new(
            vec![(0.0, b), (MAX_VIEWS as f64, b)],
            band.stroke_width(1),
        ))?;
    }
    chart
        .draw_series(LineSeries::new(
            vec![(0.0, 6.0), (MAX_VIEWS as f64, 6.0)],
            BLACK.stroke_width(1),
        ))?
        .label("expected (6)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
    let colours = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
    ];
    for ((name, v), colour) in nees.iter().zip(colours) {
        let pts: Vec<(f64, f64)> = v.iter().enumerate().map(|(k, p)| (k as f64, p.2)).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))?
            .label(*name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart.draw_series(pts.iter().map(|p| Circle::new(*p, 3, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.9))
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    root.present()?;
    Ok(())
}

fn main() -> Result<(), Box<dyn Error>> {
    let scene = LoopScene::standard()?;
    let policies = [
        ("information-greedy", PolicySpec::InformationGreedy),
        ("random", PolicySpec::Random),
        (
            "fixed ring",
            PolicySpec::FixedSequence {
                ids: LoopScene::ring_ids(),
            },
        ),
    ];

    // 1. Fixed budget: error and NEES after each view.
    let mut fixed = Vec::new();
    for (name, p) in &policies {
        eprintln!("fixed budget: {name}");
        let rep = run_simulation(
            &scene,
            &spec(p, StoppingRule::MaxViews { views: MAX_VIEWS }, SEED),
            &mut |_| {},
        )?;
        fixed.push((*name, per_step(&rep), rep));
    }
    // 2. Views needed to reach the stopping threshold.
    let mut needed = Vec::new();
    for (name, p) in &policies {
        eprintln!("views to threshold: {name}");
        let rep = run_simulation(&scene, &spec(p, precise_enough()?, SEED), &mut |_| {})?;
        let reached = rep
            .summary
            .stop_reasons
            .get("direction_std_reached")
            .copied()
            .unwrap_or(0);
        needed.push((*name, rep.summary.views, reached));
    }
    // 3. P_succ: Gaussian bound vs Monte Carlo, and realised success, after 2 greedy views.
    eprintln!("P_succ");
    let two = run_simulation(
        &scene,
        &spec(
            &PolicySpec::InformationGreedy,
            StoppingRule::MaxViews { views: 2 },
            SEED,
        ),
        &mut |_| {},
    )?;
    // A parallel gripper 8 cm above the box, closing along its y axis (tolerances in
    // GRIPPER_HALF_WIDTHS).
    let t_object_gripper =
        pose_belief::Se3::from_translation(nalgebra::Vector3::new(0.0, 0.0, 0.08));
    let region = SuccessRegion::try_box(
        t_object_gripper.inverse().adjoint(),
        Vector6::from(GRIPPER_HALF_WIDTHS),
    )?;
    let (mut agree, mut inside_bounds, mut realised) = (0usize, 0usize, 0u64);
    let (mut sum_mc, mut sum_lower, mut sum_upper) = (0.0, 0.0, 0.0);
    for (i, t) in two.trials.iter().enumerate() {
        let cov: &Matrix6<f64> = t.final_belief.covariance();
        let b = gaussian_success_bounds(cov, &region)?;
        let mc = monte_carlo_success(
            cov,
            &region,
            &MonteCarloSettings {
                samples: PSUCC_SAMPLES,
                seed: SEED + i as u64,
                confidence: CONFIDENCE,
                interval: IntervalKind::Wilson,
            },
        )?;
        if mc.interval.upper >= b.lower && mc.interval.lower <= b.upper {
            agree += 1;
        }
        if b.lower <= mc.p_hat && mc.p_hat <= b.upper {
            inside_bounds += 1;
        }
        sum_mc += mc.p_hat;
        sum_lower += b.lower;
        sum_upper += b.upper;
        let truth =
            nbv_active::simulate::trial_truth(&scene.prior, &TruthSpec::SampleFromPrior, SEED, i);
        if region.contains(&t.final_belief.tangent_of(&truth)) {
            realised += 1;
        }
    }
    let n = TRIALS as f64;
    let realised_ci = wilson_interval(realised, TRIALS as u64, CONFIDENCE)?;

    // NEES band for the mean over TRIALS trials at level CONFIDENCE.
    let dof = 6 * TRIALS;
    let alpha = 1.0 - CONFIDENCE;
    let band = (
        chi_square_quantile(alpha / 2.0, dof) / n,
        chi_square_quantile(1.0 - alpha / 2.0, dof) / n,
    );

    std::fs::create_dir_all("docs")?;
    let series: Vec<_> = fixed.iter().map(|(n, v, _)| (*n, v.clone())).collect();
    plot_errors("docs/validation_error.svg", &series)?;
    plot_nees("docs/validation_nees.svg", &series, band)?;

    let mut md = String::new();
    writeln!(md, "# Validation of the active-perception loop\n")?;
    writeln!(
        md,
        "Generated by `cargo run --release -p nbv-examples --example validation_report` (seed {SEED}); do not edit by hand.\n"
    )?;
    writeln!(
        md,
        "**Scene** (`nbv_active::simulate::LoopScene::standard`): a 16 × 10 × 6 cm box with 4 points per face (back faces culled), a 640 × 480 camera with f = 600 px and σ = 1 px, 32 candidate views on a hemisphere (radii 0.4 m and 0.6 m, elevations 20° and 55°, 8 azimuths). The fixed ring is the 8 views at 0.6 m and 20°, taken in azimuth order. Prior: 2 cm and 0.1 rad standard deviation per axis. In every trial the true pose is drawn from the prior and the same truths and noise seeds are used for every policy. Views are not repeated.\n"
    )?;
    writeln!(
        md,
        "Derivations: [`derivations/estimation-and-stopping.md`](derivations/estimation-and-stopping.md).\n"
    )?;

    writeln!(md, "## 1. Consistency (NEES)\n")?;
    writeln!(
        md,
        "Mean NEES $e^\\top \\Sigma^{{-1}} e$ over {TRIALS} trials after each view, for each policy; a consistent belief has mean 6, and the {:.0} % acceptance band for a mean of {TRIALS} χ²₆ values is [{:.3}, {:.3}].\n",
        CONFIDENCE * 100.0,
        band.0,
        band.1
    )?;
    writeln!(
        md,
        "| views | {} |",
        (0..=MAX_VIEWS)
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(" | ")
    )?;
    writeln!(md, "|---|{}", "---|".repeat(MAX_VIEWS + 1))?;
    for (name, v, _) in &fixed {
        writeln!(
            md,
            "| {name} | {} |",
            v.iter()
                .map(|p| format!("{:.3}", p.2))
                .collect::<Vec<_>>()
                .join(" | ")
        )?;
    }
    writeln!(md, "\n![Mean NEES per step](validation_nees.svg)\n")?;

    writeln!(
        md,
        "## 2. Information-greedy against random views and the fixed ring\n"
    )?;
    writeln!(
        md,
        "Mean true error after k views ({TRIALS} trials per policy).\n"
    )?;
    writeln!(
        md,
        "| policy | translation after 1 / 2 / 3 / 5 views (mm) | rotation after 1 / 2 / 3 / 5 views (mrad) |"
    )?;
    writeln!(md, "|---|---|---|")?;
    for (name, v, _) in &fixed {
        let t: Vec<String> = [1, 2, 3, 5]
            .iter()
            .map(|&k| format!("{:.2}", v[k].0 * 1e3))
            .collect();
        let r: Vec<String> = [1, 2, 3, 5]
            .iter()
            .map(|&k| format!("{:.2}", v[k].1 * 1e3))
            .collect();
        writeln!(md, "| {name} | {} | {} |", t.join(" / "), r.join(" / "))?;
    }
    writeln!(
        md,
        "\nViews needed until every translation standard deviation is ≤ {:.1} mm and every rotation standard deviation ≤ {:.0} mrad (cap {THRESHOLD_VIEW_CAP} views).\n",
        MAX_TRANSLATION_STD_M * 1e3,
        MAX_ROTATION_STD_RAD * 1e3
    )?;
    writeln!(
        md,
        "| policy | mean views | median | 90th percentile | trials reaching the threshold |"
    )?;
    writeln!(md, "|---|---|---|---|---|")?;
    for (name, v, reached) in &needed {
        writeln!(
            md,
            "| {name} | {:.2} | {:.1} | {:.0} | {reached} / {TRIALS} |",
            v.mean, v.median, v.p90
        )?;
    }
    writeln!(
        md,
        "\nThe ring has only 8 views: a trial that uses them all without reaching the threshold stops with no views left and counts 8.\n"
    )?;
    writeln!(
        md,
        "![Mean translation error per step](validation_error.svg)\n"
    )?;

    writeln!(
        md,
        "## 3. Gaussian stopping bound against Monte Carlo P_succ\n"
    )?;
    writeln!(
        md,
        "After 2 information-greedy views, for each of the {TRIALS} beliefs: the probability that a gripper planned at the mean (8 cm above the box) lands within ±1 mm (x, z), ±0.6 mm (closing axis y), ±12 mrad (roll, pitch) and ±8 mrad (yaw) in its own frame. Closed form: the larger of Šidák's product and the inscribed χ² ellipsoid (lower), the smallest slab probability (upper). Monte Carlo: {PSUCC_SAMPLES} seeded belief samples, Wilson {:.0} % interval.\n",
        CONFIDENCE * 100.0
    )?;
    writeln!(md, "| quantity | value |")?;
    writeln!(md, "|---|---|")?;
    writeln!(md, "| mean Gaussian lower bound | {:.4} |", sum_lower / n)?;
    writeln!(md, "| mean Monte Carlo estimate | {:.4} |", sum_mc / n)?;
    writeln!(md, "| mean Gaussian upper bound | {:.4} |", sum_upper / n)?;
    writeln!(
        md,
        "| beliefs whose MC interval meets [lower, upper] | {agree} / {TRIALS} |"
    )?;
    writeln!(
        md,
        "| beliefs whose MC point estimate lies in [lower, upper] | {inside_bounds} / {TRIALS} |"
    )?;
    writeln!(
        md,
        "| realised success (truth inside the box) | {realised} / {TRIALS} = {:.4}, {:.0} % Wilson [{:.4}, {:.4}] |",
        realised as f64 / n,
        CONFIDENCE * 100.0,
        realised_ci.lower,
        realised_ci.upper
    )?;
    writeln!(
        md,
        "\nThe realised success rate is the honest check of P_succ itself: if the beliefs are calibrated it matches the mean predicted probability."
    )?;
    writeln!(md)?;
    md.push_str(&nbv_examples::symmetric_validation::symmetry_section()?);
    md.push('\n');
    md.push_str(&nbv_examples::hypothesis_validation::hypothesis_section()?);
    std::fs::write("docs/validation.md", md)?;
    eprintln!("wrote docs/validation.md, docs/validation_error.svg, docs/validation_nees.svg");
    Ok(())
}
