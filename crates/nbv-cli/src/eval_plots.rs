//! The SVG plots of `nbv eval --plots DIR`: gain against k per policy, views to stop per
//! policy, and each scene's ratio to the upper bound.

use std::path::Path;

use nbv_eval::summary::Interval;
use nbv_eval::{EvalRecord, Policy};
use plotters::prelude::*;

use super::CliError;
use super::svg::{DrawResult, FigureFonts, PALETTE, TITLE_FONT, draw_legend, write_svg};

/// File names written into the plot folder.
pub(crate) const GAIN_VS_K_SVG: &str = "gain-vs-k.svg";
/// See [`GAIN_VS_K_SVG`].
pub(crate) const VIEWS_TO_STOP_SVG: &str = "views-to-stop.svg";
/// See [`GAIN_VS_K_SVG`].
pub(crate) const RATIO_TO_BOUND_SVG: &str = "ratio-to-bound.svg";

/// Head room above the largest value of an axis (fraction of it).
const HEADROOM: f64 = 0.15;

/// Head room above the bars of the views-to-stop plot, for its legend (fraction of the top).
const BAR_HEADROOM: f64 = 0.45;

/// Marker radius of the first policy, pixels; each later one is [`MARKER_STEP`] smaller, so
/// that policies with the same value (greedy and lazy always) stay visible on top of
/// each other.
const MARKER_LARGEST: i32 = 9;

/// See [`MARKER_LARGEST`].
const MARKER_STEP: i32 = 1;

/// The policies present in `records`, in [`Policy::ALL`] order, each with its colour and
/// marker radius.
fn policies(records: &[EvalRecord]) -> Vec<(Policy, RGBColor, i32)> {
    Policy::ALL
        .into_iter()
        .zip(PALETTE)
        .enumerate()
        .filter(|(_, (p, _))| records.iter().any(|r| r.policy == *p))
        .map(|(i, (p, c))| (p, c, MARKER_LARGEST - MARKER_STEP * i as i32))
        .collect()
}

/// Writes the three plots into `dir` (created if missing).
pub(crate) fn write_all(
    dir: &Path,
    suite: &str,
    k: usize,
    records: &[EvalRecord],
) -> Result<(), CliError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::new(dir.display().to_string(), format!("cannot create: {e}")))?;
    write_svg(&dir.join(GAIN_VS_K_SVG), |root| {
        gain_vs_k(root, suite, k, records)
    })?;
    write_svg(&dir.join(VIEWS_TO_STOP_SVG), |root| {
        views_to_stop(root, suite, records)
    })?;
    write_svg(&dir.join(RATIO_TO_BOUND_SVG), |root| {
        ratio_to_bound(root, suite, records)
    })
}

/// Mean gain of the first j picks over the scenes, per policy, j = 1..k.
pub(crate) fn mean_gain_by_k(records: &[EvalRecord], policy: Policy, k: usize) -> Vec<(f64, f64)> {
    (1..=k)
        .filter_map(|j| {
            let gains: Vec<f64> = records
                .iter()
                .filter(|r| r.policy == policy)
                .filter_map(|r| r.gain_by_k.get(j - 1).copied())
                .collect();
            Interval::of(&gains).map(|i| (j as f64, i.mean))
        })
        .collect()
}

/// A chart of the suite's figures on `root`: the caption in the title font, the margin and
/// the axis label areas all three share.
fn suite_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, plotters::coord::Shift>,
    caption: String,
) -> ChartBuilder<'a, 'static, DB> {
    let mut builder = ChartBuilder::on(root);
    builder
        .caption(caption, ("sans-serif", TITLE_FONT))
        .margin(14)
        .x_label_area_size(45)
        .y_label_area_size(65);
    builder
}

fn gain_vs_k(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    suite: &str,
    k: usize,
    records: &[EvalRecord],
) -> DrawResult {
    let series: Vec<_> = policies(records)
        .into_iter()
        .map(|(p, c, m)| (p, c, m, mean_gain_by_k(records, p, k)))
        .collect();
    let values = || series.iter().flat_map(|(_, _, _, s)| s.iter().map(|p| p.1));
    let y_max = values().fold(0.0f64, f64::max);
    let y_min = values().fold(y_max, f64::min);
    let scenes = records
        .iter()
        .map(|r| r.scene_index)
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    let mut chart = suite_chart(
        root,
        format!("Suite {suite}: mean gain of the first j of k = {k} views ({scenes} scenes)"),
    )
    .build_cartesian_2d(
        0.5f64..k as f64 + 0.5,
        (y_min - HEADROOM * (y_max - y_min) - 1e-9)..(y_max + HEADROOM * (y_max - y_min) + 1e-9),
    )?;
    chart
        .configure_mesh()
        .x_desc("views selected, j (count)")
        .y_desc("mean gain of the first j views (nats)")
        .x_labels(k.min(20))
        .x_label_formatter(&|x| format!("{x:.0}"))
        .figure_fonts()
        .draw()?;
    for (policy, colour, radius, points) in &series {
        let (colour, radius) = (*colour, *radius);
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
            .label(policy.name())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart.draw_series(
            points
                .iter()
                .map(|p| Circle::new(*p, radius, colour.filled())),
        )?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    Ok(())
}

fn views_to_stop(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    suite: &str,
    records: &[EvalRecord],
) -> DrawResult {
    let bars: Vec<(Policy, RGBColor, Interval)> = policies(records)
        .into_iter()
        .filter_map(|(p, c, _)| {
            let v: Vec<f64> = records
                .iter()
                .filter(|r| r.policy == p)
                .map(|r| r.views_to_stop)
                .collect();
            Interval::of(&v).map(|i| (p, c, i))
        })
        .collect();
    let top = bars
        .iter()
        .map(|(_, _, i)| i.mean + i.half_width.unwrap_or(0.0))
        .fold(1.0f64, f64::max);
    // Tick labels say over how many scenes each bar is (the oracle's can be fewer).
    let names: Vec<String> = bars
        .iter()
        .map(|(p, _, i)| format!("{p} ({} scenes)", i.n))
        .collect();
    let mut chart = suite_chart(
        root,
        format!("Suite {suite}: views until the stopping rule fired"),
    )
    .build_cartesian_2d(
        -0.5f64..bars.len() as f64 - 0.5,
        0f64..top * (1.0 + BAR_HEADROOM),
    )?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_desc("policy")
        .y_desc("views to stop (count; mean over scenes)")
        .x_labels(bars.len().max(1))
        .x_label_formatter(&|x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                names
                    .get(i as usize)
                    .map_or_else(String::new, |s| (*s).to_owned())
            } else {
                String::new()
            }
        })
        .figure_fonts()
        .draw()?;
    for (i, (_, colour, interval)) in bars.iter().enumerate() {
        let x = i as f64;
        let bar = chart.draw_series(std::iter::once(Rectangle::new(
            [(x - 0.35, 0.0), (x + 0.35, interval.mean)],
            colour.filled(),
        )))?;
        if i == 0 {
            bar.label("mean over scenes (bar, policy colour)")
                .legend(|(x, y)| {
                    Rectangle::new(
                        [(x, y - 5), (x + 20, y + 5)],
                        RGBColor(150, 150, 150).filled(),
                    )
                });
        }
        if let Some(h) = interval.half_width {
            let (lo, hi) = ((interval.mean - h).max(0.0), interval.mean + h);
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x, lo), (x, hi)],
                BLACK.stroke_width(2),
            )))?;
            for y in [lo, hi] {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(x - 0.1, y), (x + 0.1, y)],
                    BLACK.stroke_width(2),
                )))?;
            }
        }
    }
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
        .label("95 % t interval over scenes")
        .legend(|(x, y)| {
            PathElement::new(
                vec![(x + 10, y - 6), (x + 10, y + 6)],
                BLACK.stroke_width(2),
            )
        });
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

fn ratio_to_bound(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    suite: &str,
    records: &[EvalRecord],
) -> DrawResult {
    let scenes = records
        .iter()
        .map(|r| r.scene_index)
        .max()
        .map_or(1, |m| m + 1);
    let low = records
        .iter()
        .filter_map(|r| r.ratio_to_bound)
        .fold(1.0f64, f64::min);
    let mut chart = suite_chart(
        root,
        format!("Suite {suite}: gain of the k views over the scene's upper bound"),
    )
    .build_cartesian_2d(-0.5f64..scenes as f64 - 0.5, (low - 0.05).max(0.0)..1.02f64)?;
    chart
        .configure_mesh()
        .x_desc("scene (index in the suite)")
        .y_desc("gain / upper bound (ratio; the optimum is at or below 1)")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .figure_fonts()
        .draw()?;
    for (policy, colour, radius) in policies(records) {
        let points: Vec<(f64, f64)> = records
            .iter()
            .filter(|r| r.policy == policy)
            .filter_map(|r| r.ratio_to_bound.map(|q| (r.scene_index as f64, q)))
            .collect();
        chart
            .draw_series(
                points
                    .iter()
                    .map(|p| Circle::new(*p, radius, colour.filled())),
            )?
            .label(policy.name())
            .legend(move |(x, y)| Circle::new((x + 10, y), radius, colour.filled()));
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
    Ok(())
}
