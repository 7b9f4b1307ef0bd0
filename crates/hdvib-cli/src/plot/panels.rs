//! Panels stacked one above the other, each a scatter of point sets against a shared x axis
//! (a fit's line levels and residuals, one panel per record).

use std::path::Path;

use anyhow::{bail, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::axes::{linear_ticks, min_max, pad_degenerate};
use super::output::{write_png_and_svg, Format, Picture};
use super::style::{drawing_error, font, group_color, DESC_SIZE, LEGEND_SIZE, LINE_COLOR};

/// Most panels drawn; a figure of more names the first ones in its title.
pub const MAX_PANELS: usize = 8;

/// How the points of a set are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A filled circle.
    Dot,
    /// An open circle.
    Ring,
    /// A cross.
    Cross,
    /// An open triangle (e.g. an upper bound).
    Triangle,
    /// A filled square.
    Square,
}

/// One set of points of a panel, named in its legend.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub shape: Shape,
    /// The colour: `None` the data's, `Some(g)` that of group `g`.
    pub group: Option<usize>,
}

/// One panel: a title (drawn in its corner) and its point sets.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: String,
    pub sets: Vec<PointSet>,
}

/// The whole figure.
#[derive(Debug, Clone)]
pub struct Panels<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub panels: &'a [Panel],
    /// Draw the line y = 0 (e.g. for residuals).
    pub zero_line: bool,
}

/// Renders `figure` to `png` and `svg` (1600×900 each): at most [`MAX_PANELS`] panels.
pub fn write_panels(figure: &Panels, png: &Path, svg: &Path) -> Result<()> {
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    if !figure
        .panels
        .iter()
        .flat_map(|p| &p.sets)
        .any(|s| s.points.iter().any(finite))
    {
        bail!("nothing to plot: no finite point in any panel");
    }
    write_png_and_svg(figure, png, svg)
}

impl Picture for Panels<'_> {
    fn title(&self) -> &str {
        self.title
    }

    fn draw<DB: DrawingBackend>(
        &self,
        _: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
        _: Format,
    ) -> Result<()> {
        let shown = &self.panels[..self.panels.len().min(MAX_PANELS)];
        let all = || {
            shown
                .iter()
                .flat_map(|p| &p.sets)
                .flat_map(|s| &s.points)
                .filter(|p| p.0.is_finite() && p.1.is_finite())
        };
        let (lo, hi) = min_max(all().map(|p| p.0));
        let pad = 0.02 * (hi - lo);
        let x = pad_degenerate((lo - pad, hi + pad));
        let areas = area.split_evenly((shown.len(), 1));
        for (i, (panel, a)) in shown.iter().zip(&areas).enumerate() {
            let last = i + 1 == shown.len();
            draw_panel(a, self, panel, x.clone(), (i == 0, last))?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    figure: &Panels,
    panel: &Panel,
    x: std::ops::Range<f64>,
    (first, last): (bool, bool),
) -> Result<()> {
    let points = || {
        panel
            .sets
            .iter()
            .flat_map(|s| &s.points)
            .filter(|p| p.0.is_finite() && p.1.is_finite())
    };
    let (lo, hi) = if points().next().is_some() {
        min_max(points().map(|p| p.1))
    } else {
        (0.0, 1.0)
    };
    let (lo, hi) = if figure.zero_line {
        (lo.min(0.0), hi.max(0.0))
    } else {
        (lo, hi)
    };
    let pad = 0.08 * (hi - lo);
    let y = pad_degenerate((lo - pad, hi + pad));
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .margin_right(40)
        .x_label_area_size(if last { 60 } else { 28 })
        .y_label_area_size(110)
        .build_cartesian_2d(x.clone(), y.clone())
        .map_err(drawing_error)?;
    let (x_ticks, y_ticks) = (linear_ticks(&x), linear_ticks(&y));
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(figure.y_label)
        .axis_desc_style(font(DESC_SIZE * 0.8))
        .label_style(font(LEGEND_SIZE))
        .x_labels(14)
        .y_labels(5)
        .x_label_formatter(&x_ticks)
        .y_label_formatter(&y_ticks)
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04));
    if last {
        mesh.x_desc(figure.x_label);
    }
    mesh.draw().map_err(drawing_error)?;
    if figure.zero_line {
        chart
            .draw_series(LineSeries::new(
                [(x.start, 0.0), (x.end, 0.0)],
                BLACK.mix(0.5).stroke_width(1),
            ))
            .map_err(drawing_error)?;
    }
    for set in &panel.sets {
        let color = set.group.map_or(LINE_COLOR, group_color);
        let pts: Vec<(f64, f64)> = set
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let name = set.name.as_str();
        // Each marker drawn twice from one expression: at the data's coordinates, and at the
        // legend's pixels.
        macro_rules! draw {
            ($make:expr) => {{
                chart
                    .draw_series(pts.iter().map(|&p| $make(p)))
                    .map_err(drawing_error)?
                    .label(name)
                    .legend(move |(x, y)| $make((x + 10, y)));
            }};
        }
        match set.shape {
            Shape::Dot => draw!(|p| Circle::new(p, 4, color.filled())),
            Shape::Ring => draw!(|p| Circle::new(p, 7, color.stroke_width(2))),
            Shape::Cross => draw!(|p| Cross::new(p, 6, color.stroke_width(2))),
            Shape::Triangle => draw!(|p| TriangleMarker::new(p, 7, color.stroke_width(2))),
            Shape::Square => {
                draw!(|p| EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], color.filled()))
            }
        }
    }
    if first {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(font(LEGEND_SIZE * 0.9))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.5))
            .margin(6)
            .draw()
            .map_err(drawing_error)?;
    }
    // The panel's title in its top left corner (backend pixels made the area's own).
    let (px, py) = chart.backend_coord(&(x.start, y.end));
    let (bx, by) = area.get_base_pixel();
    let (px, py) = (px - bx, py - by);
    area.draw(&Text::new(
        panel.title.clone(),
        (px + 8, py + 6),
        font(LEGEND_SIZE),
    ))
    .map_err(drawing_error)?;
    Ok(())
}
