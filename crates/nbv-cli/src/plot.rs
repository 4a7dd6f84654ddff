//! `nbv plot`: static SVG figures for papers and CI logs. `gain-map`: each candidate's
//! gain over its viewing direction; `loop`: entropy and the largest σ against the step of
//! an `nbv simulate --format json` log.

use std::path::{Path, PathBuf};

use nbv::rank::RankOptions;
use plotters::coord::Shift;
use plotters::prelude::*;
use pose_belief::Vector3;
use serde::Deserialize;

use super::CliError;
use super::input::read_scene;
use super::output::max_std_mm_mrad;
use super::svg::{
    DrawResult, FigureFonts, PALETTE, TITLE_FONT, TITLE_TOP_MARGIN_PX, draw_legend, viridis,
    write_svg,
};

/// Width of the colour bar's area, pixels.
const COLOUR_BAR_WIDTH_PX: u32 = 130;

/// Bands drawn in the colour bar.
const COLOUR_BAR_BANDS: usize = 100;

/// Degrees per radian, for the plots' axes.
const DEG_PER_RAD: f64 = 180.0 / std::f64::consts::PI;

/// Marker radius of a candidate, pixels.
const CANDIDATE_RADIUS_PX: i32 = 6;

/// `nbv plot` subcommands.
#[derive(Debug, clap::Subcommand)]
pub(crate) enum PlotCommand {
    /// Each candidate's gain over its viewing direction (azimuth and elevation of the
    /// camera about the object's mean position), coloured by gain, with a colour bar.
    GainMap(GainMapArgs),
    /// Entropy and the largest σ in translation and rotation against the step, from
    /// `nbv simulate --format json` output.
    Loop(LoopArgs),
}

/// Arguments of `nbv plot gain-map`.
#[derive(Debug, clap::Args)]
pub(crate) struct GainMapArgs {
    /// Scene file (JSON, format version 1 or 2); `-` reads stdin.
    scene: PathBuf,
    /// The SVG file to write.
    #[arg(long, short, value_name = "FILE")]
    output: PathBuf,
}

/// Arguments of `nbv plot loop`.
#[derive(Debug, clap::Args)]
pub(crate) struct LoopArgs {
    /// `nbv simulate --format json` output; `-` reads stdin.
    log: PathBuf,
    /// Which trial to plot (1 is the first).
    #[arg(long, value_name = "T", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    trial: u32,
    /// The SVG file to write.
    #[arg(long, short, value_name = "FILE")]
    output: PathBuf,
}

/// Runs a subcommand.
pub(crate) fn run(command: &PlotCommand) -> Result<(), CliError> {
    match command {
        PlotCommand::GainMap(args) => gain_map(args),
        PlotCommand::Loop(args) => loop_plot(args),
    }
}

/// The name a figure's title gives a file: its stem (`demo` for `examples/scenes/demo.json`).
fn title_name(path: &Path, shown: &str) -> String {
    path.file_stem()
        .map_or_else(|| shown.to_owned(), |s| s.to_string_lossy().into_owned())
}

/// Azimuth (from +x towards +y, in (−180°, 180°]) and elevation (above the xy plane) of the
/// direction `d_world` from the object to a camera, in degrees.
pub(crate) fn direction_deg(d_world: &Vector3<f64>) -> (f64, f64) {
    (
        d_world.y.atan2(d_world.x) * DEG_PER_RAD,
        d_world.z.atan2(d_world.x.hypot(d_world.y)) * DEG_PER_RAD,
    )
}

/// One candidate on the gain map.
struct MapPoint {
    azimuth_deg: f64,
    elevation_deg: f64,
    gain_nats: f64,
}

fn gain_map(args: &GainMapArgs) -> Result<(), CliError> {
    let (name, scene) = read_scene(&args.scene)?;
    let problem = scene
        .to_problem()
        .map_err(|e| CliError::new(name.clone(), e))?;
    let ranking = problem
        .rank(&RankOptions::default())
        .map_err(|e| CliError::new(name.clone(), scene.explain(e)))?;
    CliError::check_finite(&name, &ranking)?;
    let centre = *scene.object.belief.mean().translation();
    let points: Vec<MapPoint> = ranking
        .views
        .iter()
        .map(|v| {
            let (azimuth_deg, elevation_deg) =
                direction_deg(&(v.t_world_camera.translation() - centre));
            MapPoint {
                azimuth_deg,
                elevation_deg,
                gain_nats: v.gain_nats,
            }
        })
        .collect();
    let current = scene
        .current_view
        .map(|t| direction_deg(&(t.translation() - centre)));
    let title = title_name(&args.scene, &name);
    write_svg(&args.output, |root| {
        draw_gain_map(root, &title, &points, current)
    })
}

fn draw_gain_map(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    points: &[MapPoint],
    current: Option<(f64, f64)>,
) -> DrawResult {
    let root = root.margin(TITLE_TOP_MARGIN_PX, 0, 0, 0);
    let root = root.titled(
        &format!(
            "{title}: gain of each candidate view by viewing direction ({} views)",
            points.len()
        ),
        ("sans-serif", TITLE_FONT),
    )?;
    let (width, _) = root.dim_in_pixel();
    let (map_area, bar_area) = root.split_horizontally(width.saturating_sub(COLOUR_BAR_WIDTH_PX));
    let g_min = points
        .iter()
        .map(|p| p.gain_nats)
        .fold(f64::INFINITY, f64::min);
    let g_max = points
        .iter()
        .map(|p| p.gain_nats)
        .fold(f64::NEG_INFINITY, f64::max);
    let (g_min, g_max) = if g_min.is_finite() && g_max > g_min {
        (g_min, g_max)
    } else {
        let g = if g_min.is_finite() { g_min } else { 0.0 };
        (g - 0.5, g + 0.5)
    };
    let normalised = |g: f64| (g - g_min) / (g_max - g_min);

    let mut chart = ChartBuilder::on(&map_area)
        .margin(14)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(-180f64..180f64, -90f64..90f64)?;
    chart
        .configure_mesh()
        .x_desc("azimuth of the camera about the object (deg)")
        .y_desc("elevation (deg)")
        .x_labels(9)
        .y_labels(7)
        .figure_fonts()
        .draw()?;
    chart
        .draw_series(points.iter().map(|p| {
            Circle::new(
                (p.azimuth_deg, p.elevation_deg),
                CANDIDATE_RADIUS_PX,
                viridis(normalised(p.gain_nats)).filled(),
            )
        }))?
        .label("candidate view (colour: gain)")
        .legend(|(x, y)| Circle::new((x + 10, y), CANDIDATE_RADIUS_PX, viridis(0.5).filled()));
    if let Some(c) = current {
        chart
            .draw_series(std::iter::once(Cross::new(c, 7, BLACK.stroke_width(2))))?
            .label("current view")
            .legend(|(x, y)| Cross::new((x + 10, y), 6, BLACK.stroke_width(2)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight)?;

    let mut bar = ChartBuilder::on(&bar_area)
        .margin_top(14)
        .margin_bottom(59)
        .margin_right(8)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..1f64, g_min..g_max)?;
    bar.configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_desc("gain (nats)")
        .y_labels(6)
        .figure_fonts()
        .draw()?;
    let step = (g_max - g_min) / COLOUR_BAR_BANDS as f64;
    bar.draw_series((0..COLOUR_BAR_BANDS).map(|i| {
        let lo = g_min + i as f64 * step;
        Rectangle::new(
            [(0.0, lo), (1.0, lo + step)],
            viridis((i as f64 + 0.5) / COLOUR_BAR_BANDS as f64).filled(),
        )
    }))?;
    Ok(())
}

/// The fields of `nbv simulate --format json` that the loop plot reads.
#[derive(Deserialize)]
struct SimulationLog {
    trials: Vec<TrialLog>,
}

#[derive(Deserialize)]
struct TrialLog {
    policy: String,
    prior_entropy: f64,
    steps: Vec<StepLog>,
}

#[derive(Deserialize)]
struct StepLog {
    step: usize,
    entropy_after: f64,
    posterior_std: [f64; 6],
}

/// The loop plot's series: entropy from step 0 (the prior), the largest σ from step 1.
struct LoopSeries {
    entropy: Vec<(f64, f64)>,
    sigma_t_mm: Vec<(f64, f64)>,
    sigma_r_mrad: Vec<(f64, f64)>,
}

fn loop_series(trial: &TrialLog) -> LoopSeries {
    let mut entropy = vec![(0.0, trial.prior_entropy)];
    let mut sigma_t_mm = Vec::new();
    let mut sigma_r_mrad = Vec::new();
    for s in &trial.steps {
        let x = s.step as f64;
        entropy.push((x, s.entropy_after));
        let (t, r) = max_std_mm_mrad(&s.posterior_std);
        sigma_t_mm.push((x, t));
        sigma_r_mrad.push((x, r));
    }
    LoopSeries {
        entropy,
        sigma_t_mm,
        sigma_r_mrad,
    }
}

fn read_log(path: &Path) -> Result<(String, SimulationLog), CliError> {
    let (name, text) = if path.as_os_str() == "-" {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut text)
            .map_err(|e| CliError::new("<stdin>", format!("cannot read: {e}")))?;
        ("<stdin>".to_owned(), text)
    } else {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::new(name.clone(), format!("cannot read: {e}")))?;
        (name, text)
    };
    let de = &mut serde_json::Deserializer::from_str(&text);
    let log: SimulationLog = serde_path_to_error::deserialize(de).map_err(|e| {
        let field = e.path().to_string();
        CliError::new(
            name.clone(),
            format!(
                "{field}: {} (expected `nbv simulate --format json` output)",
                e.into_inner()
            ),
        )
    })?;
    Ok((name, log))
}

fn loop_plot(args: &LoopArgs) -> Result<(), CliError> {
    let (name, log) = read_log(&args.log)?;
    let index = args.trial as usize - 1;
    let trial = log.trials.get(index).ok_or_else(|| {
        CliError::flag(
            "--trial",
            format!(
                "{name} has {} trials, there is no trial {}",
                log.trials.len(),
                args.trial
            ),
        )
    })?;
    if trial.steps.is_empty() {
        return Err(CliError::new(
            name,
            format!("trials[{index}].steps: the trial took no view, there is nothing to plot"),
        ));
    }
    let series = loop_series(trial);
    let finite = |s: &[(f64, f64)]| s.iter().all(|p| p.1.is_finite());
    if !(finite(&series.entropy) && finite(&series.sigma_t_mm) && finite(&series.sigma_r_mrad)) {
        return Err(CliError::new(
            name,
            format!("trials[{index}]: an entropy or a posterior_std is not a finite number"),
        ));
    }
    let title = format!(
        "{}: trial {} ({}), entropy and largest σ per step",
        title_name(&args.log, &name),
        args.trial,
        trial.policy
    );
    write_svg(&args.output, |root| draw_loop(root, &title, &series))
}

/// `(min, max)` of the values, widened by `pad` of the span (or ±0.5 when flat).
fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if hi > lo {
        (lo - pad * (hi - lo), hi + pad * (hi - lo))
    } else {
        (lo - 0.5, lo + 0.5)
    }
}

fn draw_loop(root: &DrawingArea<SVGBackend<'_>, Shift>, title: &str, s: &LoopSeries) -> DrawResult {
    let root = root.margin(TITLE_TOP_MARGIN_PX, 0, 0, 0);
    let root = root.titled(title, ("sans-serif", TITLE_FONT))?;
    let (_, height) = root.dim_in_pixel();
    let (top, bottom) = root.split_vertically(height / 2);
    let last = s.entropy.last().map_or(1.0, |p| p.0).max(1.0);
    let x_range = -0.25f64..last + 0.25;
    let (e_lo, e_hi) = padded_range(s.entropy.iter().map(|p| p.1), 0.1);
    let step_labels = (last as usize + 1).min(20);

    let mut chart = ChartBuilder::on(&top)
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(65)
        .right_y_label_area_size(65)
        .build_cartesian_2d(x_range.clone(), e_lo..e_hi)?;
    chart
        .configure_mesh()
        .x_desc("step (views taken)")
        .y_desc("entropy (nats)")
        .x_labels(step_labels)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .figure_fonts()
        .draw()?;
    let colour = PALETTE[0];
    chart
        .draw_series(LineSeries::new(s.entropy.clone(), colour.stroke_width(2)))?
        .label("entropy of the belief (step 0: the prior)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    chart.draw_series(
        s.entropy
            .iter()
            .map(|p| Circle::new(*p, 4, colour.filled())),
    )?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;

    let t_max = s.sigma_t_mm.iter().map(|p| p.1).fold(0.0f64, f64::max);
    let r_max = s.sigma_r_mrad.iter().map(|p| p.1).fold(0.0f64, f64::max);
    let mut chart = ChartBuilder::on(&bottom)
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(65)
        .right_y_label_area_size(65)
        .build_cartesian_2d(x_range.clone(), 0f64..(t_max * 1.15).max(1e-9))?
        .set_secondary_coord(x_range, 0f64..(r_max * 1.15).max(1e-9));
    chart
        .configure_mesh()
        .x_desc("step (views taken)")
        .y_desc("largest σ, translation (mm)")
        .x_labels(step_labels)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .figure_fonts()
        .draw()?;
    chart
        .configure_secondary_axes()
        .y_desc("largest σ, rotation (mrad)")
        .figure_fonts()
        .draw()?;
    let (ct, cr) = (PALETTE[1], PALETTE[3]);
    let final_t = s.sigma_t_mm.last().map_or(f64::NAN, |p| p.1);
    let final_r = s.sigma_r_mrad.last().map_or(f64::NAN, |p| p.1);
    chart
        .draw_series(LineSeries::new(s.sigma_t_mm.clone(), ct.stroke_width(2)))?
        .label(format!("translation, left axis (final {final_t:.3} mm)"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], ct.stroke_width(2)));
    chart.draw_series(s.sigma_t_mm.iter().map(|p| Circle::new(*p, 4, ct.filled())))?;
    chart
        .draw_secondary_series(LineSeries::new(s.sigma_r_mrad.clone(), cr.stroke_width(2)))?
        .label(format!("rotation, right axis (final {final_r:.3} mrad)"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], cr.stroke_width(2)));
    chart.draw_secondary_series(
        s.sigma_r_mrad
            .iter()
            .map(|p| Circle::new(*p, 4, cr.filled())),
    )?;
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_by_hand() {
        // Straight above: elevation 90°; along +y, 45° up: azimuth 90°, elevation 45°.
        let (_, el) = direction_deg(&Vector3::new(0.0, 0.0, 2.0));
        approx::assert_relative_eq!(el, 90.0);
        let (az, el) = direction_deg(&Vector3::new(0.0, 1.0, 1.0));
        approx::assert_relative_eq!(az, 90.0);
        approx::assert_relative_eq!(el, 45.0);
        let (az, el) = direction_deg(&Vector3::new(-1.0, -1.0, 0.0));
        approx::assert_relative_eq!(az, -135.0);
        approx::assert_relative_eq!(el, 0.0);
    }

    #[test]
    fn loop_series_start_at_the_prior() {
        let trial = TrialLog {
            policy: "p".into(),
            prior_entropy: -10.0,
            steps: vec![StepLog {
                step: 1,
                entropy_after: -20.0,
                posterior_std: [0.001, 0.003, 0.002, 0.01, 0.02, 0.005],
            }],
        };
        let s = loop_series(&trial);
        assert_eq!(s.entropy, [(0.0, -10.0), (1.0, -20.0)]);
        approx::assert_relative_eq!(s.sigma_t_mm[0].1, 3.0);
        approx::assert_relative_eq!(s.sigma_r_mrad[0].1, 20.0);
    }
}
