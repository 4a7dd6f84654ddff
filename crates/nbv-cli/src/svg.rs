//! What the SVG figures of `nbv eval --plots` and `nbv plot` share: the writer, the
//! policy palette and the colour map of the colour bars.

use std::path::Path;

use plotters::chart::{MeshStyle, SecondaryMeshStyle};
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

use super::CliError;

/// Figure size in SVG user units (pixels).
pub(crate) const FIGURE_SIZE: (u32, u32) = (860, 520);

/// Font size of titles.
pub(crate) const TITLE_FONT: u32 = 20;

/// Font size of axis descriptions and legends.
pub(crate) const LABEL_FONT: u32 = 15;

/// Font size of tick labels.
pub(crate) const TICK_FONT: u32 = 12;

/// Space above a title, pixels.
pub(crate) const TITLE_TOP_MARGIN_PX: u32 = 8;

/// One colour per series (matplotlib's tab10, colour-blind tolerable in this order).
pub(crate) const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Stops of the viridis colour map at 0, ¼, ½, ¾ and 1 (matplotlib's `viridis`).
const VIRIDIS: [(u8, u8, u8); 5] = [
    (68, 1, 84),
    (59, 82, 139),
    (33, 145, 140),
    (94, 201, 98),
    (253, 231, 37),
];

/// Viridis at `t` ∈ [0, 1] (clamped; NaN maps to 0), linear between the stops.
pub(crate) fn viridis(t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let lerp = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// Sets a chart mesh's fonts to the figures': axis descriptions in [`LABEL_FONT`], tick
/// labels in [`TICK_FONT`].
pub(crate) trait FigureFonts {
    fn figure_fonts(&mut self) -> &mut Self;
}

impl<X: Ranged, Y: Ranged, DB: DrawingBackend> FigureFonts for MeshStyle<'_, '_, X, Y, DB> {
    fn figure_fonts(&mut self) -> &mut Self {
        self.axis_desc_style(("sans-serif", LABEL_FONT))
            .label_style(("sans-serif", TICK_FONT))
    }
}

impl<X, Y, DB> FigureFonts for SecondaryMeshStyle<'_, '_, X, Y, DB>
where
    X: Ranged + ValueFormatter<X::ValueType>,
    Y: Ranged + ValueFormatter<Y::ValueType>,
    DB: DrawingBackend,
{
    fn figure_fonts(&mut self) -> &mut Self {
        self.axis_desc_style(("sans-serif", LABEL_FONT))
            .label_style(("sans-serif", TICK_FONT))
    }
}

/// Draws the legend of `chart`'s labelled series at `position`, in the figures' style: a
/// black border on a nearly opaque white box, entries in [`LABEL_FONT`].
pub(crate) fn draw_legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> DrawResult
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .label_font(("sans-serif", LABEL_FONT))
        .border_style(BLACK)
        .background_style(WHITE.mix(0.9))
        .position(position)
        .draw()?;
    Ok(())
}

/// An error of the plotting library, as text.
pub(crate) type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Draws a figure with `draw` and writes it to `path` as SVG.
pub(crate) fn write_svg(
    path: &Path,
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> DrawResult,
) -> Result<(), CliError> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, FIGURE_SIZE).into_drawing_area();
        let drawn = root
            .fill(&WHITE)
            .map_err(|e| e.to_string())
            .and_then(|()| draw(&root).map_err(|e| e.to_string()))
            .and_then(|()| root.present().map_err(|e| e.to_string()));
        drawn
            .map_err(|e| CliError::new(path.display().to_string(), format!("cannot draw: {e}")))?;
    }
    std::fs::write(path, text)
        .map_err(|e| CliError::new(path.display().to_string(), format!("cannot write: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_hits_its_stops_and_clamps() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(0.5), RGBColor(33, 145, 140));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(2.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        // Halfway between the first two stops.
        assert_eq!(viridis(0.125), RGBColor(64, 42, 112));
    }
}
