//! Heat maps: spectrograms and Campbell maps, with order lines over them; and matrices with
//! named rows and columns (a fit's parameter correlations).

use std::ops::Range;
use std::path::Path;

use anyhow::{bail, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;

use super::axes::{linear_ticks, min_max, pad_degenerate};
use super::output::{write_png_and_svg, Format, Picture};
use super::style::{
    dashed_line, drawing_error, font, DESC_SIZE, LEGEND_SIZE, MARKER_LABEL_SIZE, TICK_SIZE,
};
use super::WIDTH;

/// A polyline drawn over a heat map (e.g. an order line `f = order · rpm / 60`), coloured by
/// group, labelled at its end.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatLine {
    pub points: Vec<(f64, f64)>,
    pub label: String,
    pub group: usize,
}

/// Values on columns (x, any order, e.g. the STFT's segment times or speeds) × rows (y,
/// increasing, e.g. frequencies), drawn as colours (a viridis-like map from `range.0` to
/// `range.1`; below is the lowest colour, above the highest).
#[derive(Debug, Clone)]
pub struct HeatMap<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// e.g. `"amplitude [dB re max]"`
    pub value_label: &'a str,
    pub columns: &'a [f64],
    pub rows: &'a [f64],
    /// `columns.len() × rows.len()`, column by column: `values[c * rows.len() + r]`.
    pub values: &'a [f64],
    pub range: (f64, f64),
    pub lines: &'a [HeatLine],
}

/// Cells of the drawn grid (columns × rows) of a PNG and of an SVG: the SVG draws one rectangle a
/// cell, so it is coarser to stay small (about 3 MB).
const PNG_CELLS: (usize, usize) = (700, 350);
const SVG_CELLS: (usize, usize) = (240, 120);

/// Renders `map` to `png` and `svg` (1600×900 each). Each drawn cell shows the largest value
/// of the data cells in it (or of the nearest column and row where none falls in it), so narrow
/// lines stay visible.
pub fn write_heat_map(map: &HeatMap, png: &Path, svg: &Path) -> Result<()> {
    let (nc, nr) = (map.columns.len(), map.rows.len());
    if nc == 0 || nr == 0 || map.values.len() != nc * nr {
        bail!(
            "cannot plot a heat map of {nc} columns × {nr} rows from {} values",
            map.values.len()
        );
    }
    if map.columns.iter().chain(map.rows).any(|v| !v.is_finite()) {
        bail!("cannot plot a heat map with non-finite coordinates");
    }
    write_png_and_svg(map, png, svg)
}

/// The x range of `values` padded by half the typical spacing (never empty).
fn padded_range(values: &[f64]) -> Range<f64> {
    let (lo, hi) = min_max(values.iter().copied());
    let pad = if values.len() > 1 && hi > lo {
        0.5 * (hi - lo) / (values.len() - 1) as f64
    } else {
        0.0
    };
    pad_degenerate((lo - pad, hi + pad))
}

/// For each of `cells` equal cells of `range`, the indices (into `values`) that fall in it, or
/// the nearest one where none does.
fn cell_members(values: &[f64], range: &Range<f64>, cells: usize) -> Vec<Vec<usize>> {
    let width = (range.end - range.start) / cells as f64;
    let mut members = vec![Vec::new(); cells];
    for (i, v) in values.iter().enumerate() {
        let c = (((v - range.start) / width) as usize).min(cells - 1);
        members[c].push(i);
    }
    for (c, m) in members.iter_mut().enumerate() {
        if m.is_empty() {
            let centre = range.start + (c as f64 + 0.5) * width;
            let nearest = (0..values.len())
                .min_by(|&a, &b| {
                    (values[a] - centre)
                        .abs()
                        .total_cmp(&(values[b] - centre).abs())
                })
                .unwrap_or(0);
            m.push(nearest);
        }
    }
    members
}

/// A viridis-like colour for `t` in [0, 1] (matplotlib's viridis at 9 stops, interpolated).
fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (STOPS.len() - 1) as f64;
    let i = (x as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl Picture for HeatMap<'_> {
    fn title(&self) -> &str {
        self.title
    }

    fn draw<DB: DrawingBackend>(
        &self,
        _: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
        format: Format,
    ) -> Result<()> {
        let cells = match format {
            Format::Png => PNG_CELLS,
            Format::Svg => SVG_CELLS,
        };
        draw_heat_map(area, self, cells)
    }
}

fn draw_heat_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &HeatMap,
    (gx, gy): (usize, usize),
) -> Result<()> {
    let (plot_area, bar_area) = area.split_horizontally(WIDTH - 190);
    let x = padded_range(map.columns);
    let y = padded_range(map.rows);
    let x_ticks = linear_ticks(&x);
    let y_ticks = linear_ticks(&y);
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(16)
        .x_label_area_size(70)
        .y_label_area_size(110)
        .build_cartesian_2d(x.clone(), y.clone())
        .map_err(drawing_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(map.x_label)
        .y_desc(map.y_label)
        .axis_desc_style(font(DESC_SIZE))
        .label_style(font(TICK_SIZE))
        .x_labels(12)
        .y_labels(10)
        .x_label_formatter(&x_ticks)
        .y_label_formatter(&y_ticks)
        .draw()
        .map_err(drawing_error)?;
    let columns = cell_members(map.columns, &x, gx);
    let rows = cell_members(map.rows, &y, gy);
    let nr = map.rows.len();
    let (lo, hi) = map.range;
    let span = if hi > lo { hi - lo } else { 1.0 };
    let (cw, ch) = ((x.end - x.start) / gx as f64, (y.end - y.start) / gy as f64);
    let mut cells = Vec::with_capacity(gx * gy);
    for (i, cs) in columns.iter().enumerate() {
        for (j, rs) in rows.iter().enumerate() {
            let v = cs
                .iter()
                .flat_map(|&c| rs.iter().map(move |&r| map.values[c * nr + r]))
                .fold(f64::NEG_INFINITY, f64::max);
            let x0 = x.start + i as f64 * cw;
            let y0 = y.start + j as f64 * ch;
            cells.push(Rectangle::new(
                [(x0, y0), (x0 + cw, y0 + ch)],
                viridis((v - lo) / span).filled(),
            ));
        }
    }
    chart.draw_series(cells).map_err(drawing_error)?;
    for line in map.lines {
        let points: Vec<(f64, f64)> = line
            .points
            .iter()
            .copied()
            .filter(|&(px, py)| x.contains(&px) && y.contains(&py))
            .collect();
        if points.len() < 2 {
            continue;
        }
        chart
            .draw_series(dashed_line(points.iter().copied(), line.group))
            .map_err(drawing_error)?;
        if !line.label.is_empty() {
            let end = points[points.len() - 1];
            // The chart's coordinates are the backend's; the area draws relative to its own
            // corner, below the title.
            let (px, py) = chart.backend_coord(&end);
            let (bx, by) = plot_area.get_base_pixel();
            let style = font(MARKER_LABEL_SIZE)
                .color(&WHITE)
                .pos(Pos::new(HPos::Right, VPos::Bottom));
            plot_area
                .draw(&Text::new(
                    line.label.clone(),
                    (px - bx - 4, py - by - 4),
                    style,
                ))
                .map_err(drawing_error)?;
        }
    }
    colour_bar(&bar_area, map.value_label, lo, span)
}

/// The colour bar beside a heat map: 100 steps from `lo` to `lo + span`, labelled `label`.
fn colour_bar<DB: DrawingBackend>(
    bar_area: &DrawingArea<DB, Shift>,
    label: &str,
    lo: f64,
    span: f64,
) -> Result<()> {
    let mut bar = ChartBuilder::on(bar_area)
        .margin(16)
        .margin_top(40)
        .x_label_area_size(70)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..1.0, lo..lo + span)
        .map_err(drawing_error)?;
    let bar_range = lo..lo + span;
    let bar_ticks = linear_ticks(&bar_range);
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .axis_desc_style(font(LEGEND_SIZE))
        .label_style(font(TICK_SIZE))
        .y_labels(8)
        .y_label_formatter(&bar_ticks)
        .draw()
        .map_err(drawing_error)?;
    bar.draw_series((0..100).map(|i| {
        let (a, b) = (i as f64 / 100.0, (i + 1) as f64 / 100.0);
        Rectangle::new(
            [(0.0, lo + a * span), (1.0, lo + b * span)],
            viridis(a + 0.005).filled(),
        )
    }))
    .map_err(drawing_error)?;
    Ok(())
}

/// A square matrix with named rows and columns (e.g. parameter correlations), each entry a
/// coloured cell with its value written in it; `None` entries (undefined) are grey, written
/// `null`.
#[derive(Debug, Clone)]
pub struct MatrixMap<'a> {
    pub title: &'a str,
    /// e.g. `"correlation"`
    pub value_label: &'a str,
    /// The rows' and columns' names, in order.
    pub names: &'a [String],
    /// `names.len()` rows of `names.len()` entries.
    pub values: &'a [Vec<Option<f64>>],
    pub range: (f64, f64),
}

/// The colour of an undefined entry of a [`MatrixMap`].
const NULL_COLOR: RGBColor = RGBColor(200, 200, 200);

/// Renders `map` to `png` and `svg` (1600×900 each).
pub fn write_matrix_map(map: &MatrixMap, png: &Path, svg: &Path) -> Result<()> {
    let n = map.names.len();
    if n == 0 || map.values.len() != n || map.values.iter().any(|row| row.len() != n) {
        bail!(
            "cannot plot a matrix of {n} names from {} rows",
            map.values.len()
        );
    }
    write_png_and_svg(map, png, svg)
}

impl Picture for MatrixMap<'_> {
    fn title(&self) -> &str {
        self.title
    }

    fn draw<DB: DrawingBackend>(
        &self,
        _: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
        _: Format,
    ) -> Result<()> {
        draw_matrix_map(area, self)
    }
}

fn draw_matrix_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &MatrixMap,
) -> Result<()> {
    let n = map.names.len();
    let (plot_area, bar_area) = area.split_horizontally(WIDTH - 190);
    // Room for the longest name, horizontal on the left and rotated below.
    let widest = map
        .names
        .iter()
        .map(|name| {
            plot_area
                .estimate_text_size(name, &font(TICK_SIZE))
                .map(|s| s.0)
        })
        .try_fold(0, |w, s| s.map(|s| w.max(s)))
        .map_err(drawing_error)?;
    let room = (widest + 24).min(600);
    let range = -0.5..n as f64 - 0.5;
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(16)
        .x_label_area_size(room)
        .y_label_area_size(room)
        .build_cartesian_2d(range.clone(), range.clone())
        .map_err(drawing_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .disable_y_axis()
        .draw()
        .map_err(drawing_error)?;
    let (lo, hi) = map.range;
    let span = if hi > lo { hi - lo } else { 1.0 };
    // Row 0 at the top, as a matrix is read.
    let y_of = |r: usize| (n - 1 - r) as f64;
    let mut cells = Vec::with_capacity(n * n);
    for (r, row) in map.values.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            let color = match v {
                Some(v) if v.is_finite() => viridis((v - lo) / span),
                _ => NULL_COLOR,
            };
            let (x, y) = (c as f64, y_of(r));
            cells.push(Rectangle::new(
                [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                color.filled(),
            ));
        }
    }
    chart.draw_series(cells).map_err(drawing_error)?;
    let centred = Pos::new(HPos::Center, VPos::Center);
    // Backend pixels made the plotting area's own.
    let (bx, by) = plot_area.get_base_pixel();
    let local = |(x, y): (i32, i32)| (x - bx, y - by);
    for (r, row) in map.values.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            let (text, color) = match v {
                Some(v) if v.is_finite() => {
                    // Dark text on the light end of the map, white on the dark end.
                    let light = (v - lo) / span > 0.6;
                    (format!("{v:.2}"), if light { BLACK } else { WHITE })
                }
                _ => ("null".to_string(), BLACK),
            };
            let at = local(chart.backend_coord(&(c as f64, y_of(r))));
            plot_area
                .draw(&Text::new(
                    text,
                    at,
                    font(LEGEND_SIZE).color(&color).pos(centred),
                ))
                .map_err(drawing_error)?;
        }
    }
    for (i, name) in map.names.iter().enumerate() {
        let (_, left) = local(chart.backend_coord(&(-0.5, y_of(i))));
        let (x0, _) = local(chart.backend_coord(&(-0.5, 0.0)));
        let style = font(TICK_SIZE).pos(Pos::new(HPos::Right, VPos::Center));
        plot_area
            .draw(&Text::new(name.clone(), (x0 - 8, left), style))
            .map_err(drawing_error)?;
        let (below, y0) = local(chart.backend_coord(&(i as f64, -0.5)));
        let style = font(TICK_SIZE)
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Right, VPos::Center));
        plot_area
            .draw(&Text::new(name.clone(), (below, y0 + 8), style))
            .map_err(drawing_error)?;
    }
    colour_bar(&bar_area, map.value_label, lo, span)
}
