//! What every picture looks like: the font, the text sizes and the colours.

use std::sync::OnceLock;

use anyhow::{anyhow, bail, Result};
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

const FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
/// The family the bundled font is registered under (plotters' `FontFamily::SansSerif`), which is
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

/// Registers the bundled font with plotters, once; every render calls it first.
pub(super) fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok {
        Ok(())
    } else {
        bail!("the bundled font DejaVuSans.ttf could not be loaded")
    }
}

/// Black text in the bundled font.
pub(super) fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).color(&BLACK)
}

/// A plotters drawing error as an `anyhow` error.
pub(super) fn drawing_error<E: std::error::Error + Send + Sync>(
    e: DrawingAreaErrorKind<E>,
) -> anyhow::Error {
    anyhow!("{e}")
}
