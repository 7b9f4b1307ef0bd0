//! What every picture looks like: the font, the text sizes and the colours.

use std::sync::OnceLock;

use anyhow::{anyhow, bail, Result};
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

/// The family DejaVu Sans is registered under (plotters' `FontFamily::SansSerif`), which is
/// also what the SVG names, so SVG viewers fall back to their own sans-serif.
const FONT: &str = "sans-serif";

pub(super) const TITLE_SIZE: f64 = 36.0;
pub(super) const DESC_SIZE: f64 = 26.0;
pub(super) const TICK_SIZE: f64 = 21.0;
pub(super) const MARKER_LABEL_SIZE: f64 = 19.0;
pub(super) const LEGEND_SIZE: f64 = 20.0;

/// The colour of the data (matplotlib's first tab10 colour).
pub(super) const LINE_COLOR: RGBColor = RGBColor(31, 119, 180);
/// Marker colours by group (matplotlib's tab10 without the spectrum's blue).
const GROUP_COLORS: [RGBColor; 9] = [
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of a group of markers, lines or overlays.
pub(super) fn group_color(group: usize) -> RGBColor {
    GROUP_COLORS[group % GROUP_COLORS.len()]
}

/// A dashed line through `points` in the colour of `group`: a marker, or a line over a heat map.
pub(super) fn dashed_line<I>(points: I, group: usize) -> DashedLineSeries<I::IntoIter, i32>
where
    I: IntoIterator,
    I::IntoIter: Clone,
{
    DashedLineSeries::new(points, 9, 6, group_color(group).stroke_width(2))
}

/// Registers DejaVu Sans with plotters, once; every render calls it first.
pub(super) fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok());
    if ok {
        Ok(())
    } else {
        bail!("the font DejaVu Sans (from the dejavu crate) could not be loaded")
    }
}

/// Black text in DejaVu Sans.
pub(super) fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).color(&BLACK)
}

/// A plotters drawing error as an `anyhow` error.
pub(super) fn drawing_error<E: std::error::Error + Send + Sync>(
    e: DrawingAreaErrorKind<E>,
) -> anyhow::Error {
    anyhow!("{e}")
}
