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
    /// The priority of each marker's label (the spectrum's amplitude at its line): the
    /// strongest are labelled first ([`place_labels`]); empty: all alike.
    pub(super) marker_strength: Vec<f64>,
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
            let visible = |p: &&(f64, f64)| stem_visible(p.1, y_lo, figure.log_y);
            chart
                .draw_series(figure.points.iter().filter(visible).map(|&(f, a)| {
                    PathElement::new(vec![(f, base), (f, a)], LINE_COLOR.stroke_width(2))
                }))
                .map_err(drawing_error)?;
            chart
                .draw_series(
                    figure
                        .points
                        .iter()
                        .filter(visible)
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
                            .filter(visible)
                            .map(|&p| Circle::new(p, radius, color.stroke_width(2))),
                    )
                    .map_err(drawing_error)?;
            }
        }
    }

    // Marker labels: rotated, in the strip above the plotting area, reading upwards from just
    // above the top of the line; of labels that would overlap, the strongest line's is drawn
    // and the others are left out (their lines stay).
    if labelled {
        let style = font(MARKER_LABEL_SIZE)
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Left, VPos::Center));
        let room = LABEL_STRIP.saturating_sub(14);
        let candidates: Vec<(&Marker, (i32, i32), f64)> = figure
            .markers
            .iter()
            .enumerate()
            .filter(|(_, m)| !m.label.is_empty())
            .map(|(i, m)| {
                let strength = figure.marker_strength.get(i).copied().unwrap_or(0.0);
                (*m, chart.backend_coord(&(m.hz, y_hi)), strength)
            })
            .collect();
        let positions: Vec<(f64, f64)> = candidates
            .iter()
            .map(|(_, (px, _), strength)| (f64::from(*px), *strength))
            .collect();
        let drawn = place_labels(&positions, f64::from(LABEL_GAP));
        for ((marker, (px, py), _), draw) in candidates.iter().zip(drawn) {
            if !draw {
                continue;
            }
            let text = fit_label(root, &marker.label, &font(MARKER_LABEL_SIZE), room)?;
            let color = group_color(marker.group);
            let style = style.clone().color(&color);
            root.draw(&Text::new(text, (*px, py - 6), style))
                .map_err(drawing_error)?;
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

/// The least distance between two rotated marker labels, pixels: the label's height (its text
/// size) and a gap of 2.
const LABEL_GAP: u32 = MARKER_LABEL_SIZE as u32 + 2;

/// Which labels to draw, given each one's horizontal pixel position and its priority (e.g. the
/// amplitude at its line): a greedy placement, the highest priority first (of equal ones, the
/// leftmost), each drawn unless it would come closer than `min_gap` pixels to one already drawn.
/// A non-finite priority counts as the lowest.
pub(super) fn place_labels(labels: &[(f64, f64)], min_gap: f64) -> Vec<bool> {
    let priority = |p: f64| if p.is_nan() { f64::NEG_INFINITY } else { p };
    let mut order: Vec<usize> = (0..labels.len()).collect();
    order.sort_by(|&a, &b| {
        priority(labels[b].1)
            .total_cmp(&priority(labels[a].1))
            .then(labels[a].0.total_cmp(&labels[b].0))
    });
    let mut drawn = vec![false; labels.len()];
    let mut placed: Vec<f64> = Vec::new();
    for i in order {
        let x = labels[i].0;
        if placed.iter().all(|p| (p - x).abs() >= min_gap) {
            placed.push(x);
            drawn[i] = true;
        }
    }
    drawn
}

/// Whether a stem of (axis-clamped) amplitude `a` is drawn: on a log axis only a line above the
/// axis's floor `y_lo` is (the axis draws every line below it at the floor, where its dot would
/// mark a line that is not there); on a linear axis every line is.
pub(super) fn stem_visible(a: f64, y_lo: f64, log_y: bool) -> bool {
    !log_y || a > y_lo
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_placed_strongest_first_without_overlap() {
        // Pixel positions and priorities; labels need 21 pixels between them.
        let labels = [
            (100.0, 1e-6),
            (110.0, 1e-3), // the strongest: drawn, and 100 and 120 are too close to it
            (120.0, 1e-5),
            (131.0, 1e-7), // 21 from 110: drawn
            (140.0, f64::NAN),
            (300.0, 0.0),
            (300.0, 0.0), // the same place as the one before: only the first
        ];
        let drawn = place_labels(&labels, 21.0);
        assert_eq!(drawn, [false, true, false, true, false, true, false]);
        // No two drawn labels closer than the gap, whatever the priorities.
        let many: Vec<(f64, f64)> = (0..200)
            .map(|i| (f64::from(i) * 7.3 % 1500.0, f64::from((i * 37) % 101)))
            .collect();
        let drawn = place_labels(&many, 21.0);
        let xs: Vec<f64> = many
            .iter()
            .zip(&drawn)
            .filter(|(_, d)| **d)
            .map(|(l, _)| l.0)
            .collect();
        for (i, a) in xs.iter().enumerate() {
            for b in &xs[i + 1..] {
                assert!((a - b).abs() >= 21.0, "{a} and {b}");
            }
        }
        // Greedy by priority: every label left out is within the gap of a stronger drawn one.
        for (l, d) in many.iter().zip(&drawn) {
            if !d {
                assert!(many
                    .iter()
                    .zip(&drawn)
                    .any(|(m, e)| *e && (m.0 - l.0).abs() < 21.0 && m.1 >= l.1));
            }
        }
        assert!(place_labels(&[], 21.0).is_empty());
    }

    #[test]
    fn stems_at_the_floor_of_a_log_axis_are_not_drawn() {
        assert!(!stem_visible(0.999e-9, 0.999e-9, true));
        assert!(stem_visible(1e-9, 0.999e-9, true));
        assert!(stem_visible(0.0, 0.0, false));
    }
}
