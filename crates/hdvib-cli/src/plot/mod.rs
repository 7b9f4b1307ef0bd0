//! Spectrum, stem and heat-map plots, written as PNG (1600×900) and SVG (same size).
//!
//! Plain data in, files out: nothing here knows hdvib's types. Text is drawn with DejaVu Sans,
//! which the `dejavu` crate compiles into the binary, registered once with plotters' `ab_glyph`
//! renderer, so no system font is needed. Each file is rendered next to its target as `<name>.tmp.<ext>` and renamed
//! into place, so a failed render never leaves a half-written plot under the final name.
//!
//! One room a picture kind: [`spectrum`] (line spectra with markers), [`stem`] (line sets as
//! stems, and predictions over them), [`heat_map`] (spectrograms, Campbell maps, labelled
//! matrices), [`panels`] (stacked scatter panels of point sets). What they share
//! stands once: [`chart`] (the x-y chart of spectra and stems), [`axes`] (ranges and tick labels),
//! [`style`] (font, sizes, colours) and [`output`] (the PNG and SVG files).

mod axes;
mod chart;
mod heat_map;
mod output;
mod panels;
mod spectrum;
mod stem;
mod style;

pub use heat_map::{write_heat_map, write_matrix_map, HeatLine, HeatMap, MatrixMap};
pub use panels::{write_panels, Panel, Panels, PointSet, Shape, MAX_PANELS};
pub use spectrum::{markers_above_floor, write_spectrum_plot, Marker, SpectrumPlot};
pub use stem::{write_stem_comparison, write_stem_plot};

/// Width and height of both the PNG and the SVG, in pixels.
pub const WIDTH: u32 = 1600;
pub const HEIGHT: u32 = 900;
