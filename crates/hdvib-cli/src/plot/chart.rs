//! The x-y chart that spectrum and stem plots share: axes, grid, the data as a line or as stems,
//! dashed markers with rotated labels, and a legend.

use std::ops::Range;

use anyhow::Result;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;

use super::axes::{linear_ticks, log_tick};
use super::output::{Format, Picture};
use super::spectrum::Marker;
use super::style::{
    dashed_line, drawing_error, font, group_color, DESC_SIZE, LEGEND_SIZE, LINE_COLOR,
    MARKER_LABEL_SIZE, TICK_SIZE,
};

/// Height of the strip above the plotting area that holds the rotated marker labels.
const LABEL_STRIP: u32 = 120;

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Kind {
    Line,
    Stems,
}

/// Everything a render needs, validated and in axis units (log-clamped where the axis is log).
#[derive(Debug)]
pub(super) struct Figure<'a> {
    pub(super) title: &'a str,
    pub(super) x_label: &'a str,
    pub(super) y_label: &'a str,
    pub(super) kind: Kind,
    pub(super) points: Vec<(f64, f64)>,
    pub(super) x: Range<f64>,
    pub(super) y: Range<f64>,
    pub(super) log_y: bool,
    /// Finite markers inside `x`, sorted by frequency.
    pub(super) markers: Vec<&'a Marker>,
    pub(super) legend: &'a [(usize, &'a str)],
    /// Stem plots only: further line sets drawn as open circles at the line tops, coloured by
    /// group (e.g. predictions over the measured stems).
    pub(super) overlays: Vec<(usize, Vec<(f64, f64)>)>,
}

impl Picture for Figure<'_> {
    fn title(&self) -> &str {
        self.title
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
        _: Format,
    ) -> Result<()> {
        if self.log_y {
            let y = self.y.clone().log_scale();
            draw_chart(root, area, self, y, &log_tick)
        } else {
            let ticks = linear_ticks(&self.y);
            draw_chart(root, area, self, self.y.clone(), &ticks)
        }
    }
}

fn draw_chart<DB, Y>(
    root: &DrawingArea<DB, Shift>,
    area: &DrawingArea<DB, Shift>,
    figure: &Figure,
    y_range: Y,
    y_ticks: &dyn Fn(&f64) -> String,
) -> Result<()>
where
    DB: DrawingBackend,
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let labelled = figure.markers.iter().any(|m| !m.label.is_empty());
    let mut chart = ChartBuilder::on(area)
        .margin(16)
        .margin_right(40)
        .margin_top(if labelled { LABEL_STRIP } else { 16 })
        .x_label_area_size(70)
        .y_label_area_size(110)
        .build_cartesian_2d(figure.x.clone(), y_range)
        .map_err(drawing_error)?;
    let x_ticks = linear_ticks(&figure.x);
    chart
        .configure_mesh()
        .x_desc(figure.x_label)
        .y_desc(figure.y_label)
        .axis_desc_style(font(DESC_SIZE))
        .label_style(font(TICK_SIZE))
        .x_labels(14)
        .y_labels(10)
        .x_label_formatter(&x_ticks)
        .y_label_formatter(y_ticks)
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .draw()
        .map_err(drawing_error)?;

    let (y_lo, y_hi) = (figure.y.start, figure.y.end);
    for marker in &figure.markers {
        chart
            .draw_series(dashed_line(
                [(marker.hz, y_lo), (marker.hz, y_hi)],
                marker.group,
            ))
            .map_err(drawing_error)?;
    }

    match figure.kind {
        Kind::Line => {
            chart
                .draw_series(LineSeries::new(
                    figure.points.iter().copied(),
                    LINE_COLOR.stroke_width(1),
                ))
                .map_err(drawing_error)?;
        }
        Kind::Stems => {
            let base = if figure.log_y {
                y_lo
            } else {
                0f64.clamp(y_lo, y_hi)
            };
            chart
                .draw_series(figure.points.iter().map(|&(f, a)| {
                    PathElement::new(vec![(f, base), (f, a)], LINE_COLOR.stroke_width(2))
                }))
                .map_err(drawing_error)?;
            chart
                .draw_series(
                    figure
                        .points
                        .iter()
                        .map(|&p| Circle::new(p, 4, LINE_COLOR.filled())),
                )
                .map_err(drawing_error)?;
            for (i, (group, points)) in figure.overlays.iter().enumerate() {
                let color = group_color(*group);
                let radius = 7 + 4 * i as i32;
                chart
                    .draw_series(
                        points
                            .iter()
                            .map(|&p| Circle::new(p, radius, color.stroke_width(2))),
                    )
                    .map_err(drawing_error)?;
            }
        }
    }

    // Marker labels: rotated, in the strip above the plotting area, reading upwards from just
    // above the top of the line; a label that would overlap the previous one is left out (its
    // line stays).
    if labelled {
        let style = font(MARKER_LABEL_SIZE)
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Left, VPos::Center));
        let room = LABEL_STRIP.saturating_sub(14);
        let mut last_x: Option<i32> = None;
        for marker in &figure.markers {
            if marker.label.is_empty() {
                continue;
            }
            let (px, py) = chart.backend_coord(&(marker.hz, y_hi));
            if last_x.is_some_and(|last| px - last < MARKER_LABEL_SIZE as i32 + 2) {
                continue;
            }
            let text = fit_label(root, &marker.label, &font(MARKER_LABEL_SIZE), room)?;
            let color = group_color(marker.group);
            let style = style.clone().color(&color);
            root.draw(&Text::new(text, (px, py - 6), style))
                .map_err(drawing_error)?;
            last_x = Some(px);
        }
    }

    if !figure.legend.is_empty() {
        for &(group, name) in figure.legend {
            let color = group_color(group);
            chart
                .draw_series(LineSeries::new(std::iter::empty::<(f64, f64)>(), color))
                .map_err(drawing_error)?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 28, y)], color.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(font(LEGEND_SIZE))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.5))
            .margin(12)
            .draw()
            .map_err(drawing_error)?;
    }
    Ok(())
}

/// `label`, shortened with an ellipsis until it is at most `room` pixels long.
fn fit_label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    style: &TextStyle,
    room: u32,
) -> Result<String> {
    let width = |s: &str| -> Result<u32> {
        Ok(area.estimate_text_size(s, style).map_err(drawing_error)?.0)
    };
    if width(label)? <= room {
        return Ok(label.to_string());
    }
    let mut chars: Vec<char> = label.chars().collect();
    while !chars.is_empty() {
        chars.pop();
        let candidate: String = chars.iter().chain(['…'].iter()).collect();
        if width(&candidate)? <= room {
            return Ok(candidate);
        }
    }
    Ok(String::new())
}
