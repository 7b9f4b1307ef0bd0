//! Spectrum, stem and heat-map plots, written as PNG (1600×900) and SVG (same size).
//!
//! Plain data in, files out: nothing here knows hdvib's types. Text is drawn with the bundled
//! DejaVu Sans (`assets/DejaVuSans.ttf`, from matplotlib's `mpl-data/fonts/ttf`; license in
//! `assets/DejaVu-LICENSE.txt`), registered once with plotters' `ab_glyph` renderer, so no system
//! font is needed. Each file is rendered next to its target as `<name>.tmp.<ext>` and renamed
//! into place, so a failed render never leaves a half-written plot under the final name.

use std::fs;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::{anyhow, bail, Context, Result};
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle, FontTransform};

/// Width and height of both the PNG and the SVG, in pixels.
pub const WIDTH: u32 = 1600;
pub const HEIGHT: u32 = 900;

/// Above this many points in view a line spectrum is decimated to the min and max of each pixel
/// column (so every peak survives).
const DECIMATE_ABOVE: usize = 100_000;

const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
/// The family the bundled font is registered under (plotters' `FontFamily::SansSerif`), which is
/// also what the SVG names, so SVG viewers fall back to their own sans-serif.
const FONT: &str = "sans-serif";

const TITLE_SIZE: f64 = 36.0;
const DESC_SIZE: f64 = 26.0;
const TICK_SIZE: f64 = 21.0;
const MARKER_LABEL_SIZE: f64 = 19.0;
const LEGEND_SIZE: f64 = 20.0;
/// Height of the strip above the plotting area that holds the rotated marker labels.
const LABEL_STRIP: u32 = 120;

const LINE_COLOR: RGBColor = RGBColor(31, 119, 180);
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

fn group_color(group: usize) -> RGBColor {
    GROUP_COLORS[group % GROUP_COLORS.len()]
}

/// A vertical dashed line at `hz`, labelled, coloured by `group` (e.g. an excitation family).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    pub hz: f64,
    pub label: String,
    pub group: usize,
}

/// An amplitude spectrum to plot as a line.
#[derive(Debug, Clone)]
pub struct SpectrumPlot<'a> {
    pub title: &'a str,
    /// e.g. `"frequency [Hz]"`
    pub x_label: &'a str,
    /// e.g. `"amplitude [m/s^2]"`
    pub y_label: &'a str,
    pub frequencies: &'a [f64],
    pub amplitudes: &'a [f64],
    pub log_y: bool,
    /// The x range shown; `None` is the whole spectrum.
    pub band: Option<(f64, f64)>,
    /// Vertical dashed lines with rotated labels; those outside the x range are left out.
    pub markers: &'a [Marker],
    /// Group (marker colour) -> name, drawn as a legend.
    pub legend: &'a [(usize, &'a str)],
}

/// Renders `plot` to `png` and `svg` (1600×900 each).
///
/// Pairs with a non-finite frequency or amplitude are skipped; an empty spectrum (or one with no
/// finite pair in the band) is an error, "nothing to plot". With `log_y`, non-positive amplitudes
/// are drawn at the axis floor.
pub fn write_spectrum_plot(plot: &SpectrumPlot, png: &Path, svg: &Path) -> Result<()> {
    let figure = Figure::spectrum(plot)?;
    write_both(&figure, png, svg)
}

/// Stem plot of lines `(frequency, amplitude)`, e.g. per-tooth forces or a theory line spectrum.
pub fn write_stem_plot(
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[(f64, f64)],
    log_y: bool,
    png: &Path,
    svg: &Path,
) -> Result<()> {
    let figure = Figure::stems(title, x_label, y_label, points, log_y)?;
    write_both(&figure, png, svg)
}

/// Stem plot of measured lines `(frequency, amplitude)` with predicted line sets drawn over them
/// as open circles (one colour and size per set, named in the legend): agreement shows as a
/// circle on the top of a stem.
#[allow(clippy::too_many_arguments)]
pub fn write_stem_comparison(
    title: &str,
    x_label: &str,
    y_label: &str,
    measured: &[(f64, f64)],
    predictions: &[(&str, &[(f64, f64)])],
    log_y: bool,
    png: &Path,
    svg: &Path,
) -> Result<()> {
    let mut figure = Figure::stems(title, x_label, y_label, measured, log_y)?;
    let (lo, hi) = (figure.x.start, figure.x.end);
    let mut all: Vec<(f64, f64)> = measured
        .iter()
        .copied()
        .filter(|&(f, a)| f.is_finite() && a.is_finite())
        .collect();
    let mut sets = Vec::new();
    for (i, (_, lines)) in predictions.iter().enumerate() {
        let kept: Vec<(f64, f64)> = lines
            .iter()
            .copied()
            .filter(|&(f, a)| f.is_finite() && a.is_finite() && lo <= f && f <= hi)
            .collect();
        all.extend(&kept);
        sets.push((i + 1, kept));
    }
    // One y axis for all, clamped alike.
    figure.y = y_axis(&mut all, log_y);
    let mut rest = &all[..];
    let (stems, tail) = rest.split_at(figure.points.len().min(rest.len()));
    figure.points = stems.to_vec();
    rest = tail;
    for (_, kept) in sets.iter_mut() {
        let (mine, tail) = rest.split_at(kept.len());
        *kept = mine.to_vec();
        rest = tail;
    }
    figure.overlays = sets;
    let legend: Vec<(usize, &str)> = predictions
        .iter()
        .enumerate()
        .map(|(i, (name, _))| (i + 1, *name))
        .collect();
    figure.legend = &legend;
    write_both(&figure, png, svg)
}

// ---------------------------------------------------------------------------------------------
// Data preparation

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Line,
    Stems,
}

/// Everything a render needs, validated and in axis units (log-clamped where the axis is log).
#[derive(Debug)]
struct Figure<'a> {
    title: &'a str,
    x_label: &'a str,
    y_label: &'a str,
    kind: Kind,
    points: Vec<(f64, f64)>,
    x: Range<f64>,
    y: Range<f64>,
    log_y: bool,
    /// Finite markers inside `x`, sorted by frequency.
    markers: Vec<&'a Marker>,
    legend: &'a [(usize, &'a str)],
    /// Stem plots only: further line sets drawn as open circles at the line tops, coloured by
    /// group (e.g. predictions over the measured stems).
    overlays: Vec<(usize, Vec<(f64, f64)>)>,
}

impl<'a> Figure<'a> {
    fn spectrum(plot: &'a SpectrumPlot<'a>) -> Result<Self> {
        if plot.frequencies.len() != plot.amplitudes.len() {
            bail!(
                "cannot plot a spectrum of {} frequencies and {} amplitudes",
                plot.frequencies.len(),
                plot.amplitudes.len()
            );
        }
        if plot.frequencies.is_empty() {
            bail!("nothing to plot: the spectrum is empty");
        }
        let band = match plot.band {
            Some((lo, hi)) => {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    bail!("cannot plot the band {lo}..{hi} Hz: it needs finite limits, low < high");
                }
                Some(lo..hi)
            }
            None => None,
        };
        let mut points: Vec<(f64, f64)> = plot
            .frequencies
            .iter()
            .zip(plot.amplitudes)
            .map(|(&f, &a)| (f, a))
            .filter(|&(f, a)| f.is_finite() && a.is_finite())
            .filter(|&(f, _)| band.as_ref().is_none_or(|b| b.start <= f && f <= b.end))
            .collect();
        if points.is_empty() {
            bail!("nothing to plot: no finite (frequency, amplitude) pair in the band");
        }
        let x = match band {
            Some(b) => b,
            None => pad_degenerate(min_max(points.iter().map(|p| p.0))),
        };
        let y = y_axis(&mut points, plot.log_y);
        if points.len() > DECIMATE_ABOVE {
            points = decimate(&points, &x, WIDTH as usize);
        }
        let mut markers: Vec<&Marker> = plot
            .markers
            .iter()
            .filter(|m| m.hz.is_finite() && x.start <= m.hz && m.hz <= x.end)
            .collect();
        markers.sort_by(|a, b| a.hz.total_cmp(&b.hz));
        Ok(Self {
            title: plot.title,
            x_label: plot.x_label,
            y_label: plot.y_label,
            kind: Kind::Line,
            points,
            x,
            y,
            log_y: plot.log_y,
            markers,
            legend: plot.legend,
            overlays: Vec::new(),
        })
    }

    fn stems(
        title: &'a str,
        x_label: &'a str,
        y_label: &'a str,
        points: &[(f64, f64)],
        log_y: bool,
    ) -> Result<Self> {
        let mut points: Vec<(f64, f64)> = points
            .iter()
            .copied()
            .filter(|&(f, a)| f.is_finite() && a.is_finite())
            .collect();
        if points.is_empty() {
            bail!("nothing to plot: no finite (frequency, amplitude) line");
        }
        let (lo, hi) = min_max(points.iter().map(|p| p.0));
        let x = if hi > lo {
            let pad = 0.03 * (hi - lo);
            lo - pad..hi + pad
        } else {
            pad_degenerate((lo, hi))
        };
        let y = y_axis(&mut points, log_y);
        Ok(Self {
            title,
            x_label,
            y_label,
            kind: Kind::Stems,
            points,
            x,
            y,
            log_y,
            markers: Vec::new(),
            legend: &[],
            overlays: Vec::new(),
        })
    }
}

/// (min, max) of a non-empty iterator of finite values.
fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// A range around `lo..hi` that is never empty.
fn pad_degenerate((lo, hi): (f64, f64)) -> Range<f64> {
    if hi > lo {
        lo..hi
    } else {
        let pad = (lo.abs() * 0.05).max(1.0);
        lo - pad..hi + pad
    }
}

/// The y range for `points`, clamping the amplitudes in place onto a log axis.
///
/// Log: non-positive amplitudes become the smallest positive one / 1e3; the floor is the larger of
/// max / 1e9 and the smallest positive amplitude (at most max / 10), rounded down to a decade;
/// everything below it is drawn at the floor. Linear: 0 (or the minimum) to the maximum, + 5 %.
fn y_axis(points: &mut [(f64, f64)], log: bool) -> Range<f64> {
    let (lo, hi) = min_max(points.iter().map(|p| p.1));
    if !log {
        let lo = lo.min(0.0);
        let (lo, hi) = if hi > lo { (lo, hi) } else { (lo, lo + 1.0) };
        let pad = 0.05 * (hi - lo);
        return if lo < 0.0 {
            lo - pad..hi + pad
        } else {
            lo..hi + pad
        };
    }
    let positive = points.iter().map(|p| p.1).filter(|&a| a > 0.0);
    let (min_pos, max) = if hi > 0.0 {
        min_max(positive)
    } else {
        (1e-3, 1.0)
    };
    let floor = (max / 1e9).max(min_pos).min(max / 10.0);
    // Just below the decade, so that rounding never drops its tick label.
    let floor = 10f64.powf(floor.log10().floor()) * 0.999;
    for p in points.iter_mut() {
        let a = if p.1 > 0.0 { p.1 } else { min_pos / 1e3 };
        p.1 = a.max(floor);
    }
    floor..max * 1.6
}

/// The points reduced to the minimum and maximum of each of `columns` equal x bins of `x`, in
/// x order, so that the drawn line covers the same pixels and every peak survives.
fn decimate(points: &[(f64, f64)], x: &Range<f64>, columns: usize) -> Vec<(f64, f64)> {
    // Per column: the (frequency, amplitude) points of the minimum and of the maximum.
    type MinMax = ((f64, f64), (f64, f64));
    let mut bins: Vec<Option<MinMax>> = vec![None; columns];
    let scale = columns as f64 / (x.end - x.start);
    for &p in points {
        let col = (((p.0 - x.start) * scale) as usize).min(columns - 1);
        match &mut bins[col] {
            Some((min, max)) => {
                if p.1 < min.1 {
                    *min = p;
                }
                if p.1 > max.1 {
                    *max = p;
                }
            }
            slot @ None => *slot = Some((p, p)),
        }
    }
    let mut out = Vec::with_capacity(2 * columns);
    for (min, max) in bins.into_iter().flatten() {
        if min == max {
            out.push(min);
        } else if min.0 <= max.0 {
            out.extend([min, max]);
        } else {
            out.extend([max, min]);
        }
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Tick labels

/// A tick formatter for a linear axis over `range`: as many decimals as the tick step needs,
/// scientific notation for very large or very small magnitudes.
fn linear_ticks(range: &Range<f64>) -> impl Fn(&f64) -> String {
    let span = (range.end - range.start).abs();
    let magnitude = range.start.abs().max(range.end.abs());
    let scientific = !(1e-3..1e6).contains(&magnitude);
    let step = span / 10.0;
    let decimals = if step > 0.0 {
        (-step.log10()).ceil().clamp(0.0, 12.0) as usize
    } else {
        0
    };
    move |v: &f64| {
        if *v == 0.0 {
            "0".to_string()
        } else if scientific {
            trim_exp(&format!("{v:.2e}"))
        } else {
            trim_zeros(&format!("{v:.decimals$}"))
        }
    }
}

/// Tick labels on a log axis: plain numbers from 0.01 to 1000, `1e-5` style otherwise.
fn log_tick(v: &f64) -> String {
    let v = *v;
    if v <= 0.0 {
        return String::new();
    }
    let exponent = v.log10();
    if (1e-2..=1e3).contains(&v) {
        let decimals = (-exponent.floor()).max(0.0) as usize;
        trim_zeros(&format!("{v:.decimals$}"))
    } else {
        trim_exp(&format!("{v:.1e}"))
    }
}

fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// "1.50e-3" -> "1.5e-3", "1.00e2" -> "1e2".
fn trim_exp(s: &str) -> String {
    match s.split_once('e') {
        Some((mantissa, exponent)) => format!("{}e{exponent}", trim_zeros(mantissa)),
        None => s.to_string(),
    }
}

// ---------------------------------------------------------------------------------------------
// Rendering

fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok {
        Ok(())
    } else {
        bail!("the bundled font DejaVuSans.ttf could not be loaded")
    }
}

fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).color(&BLACK)
}

fn drawing_error<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> anyhow::Error {
    anyhow!("{e}")
}

/// `<dir>/<file name>.tmp.<ext>`: beside the target, with the extension the encoder needs.
fn temp_path(path: &Path, ext: &str) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plot".to_string());
    path.with_file_name(format!("{name}.tmp.{ext}"))
}

/// Renders into a temporary file (via `render`) and renames it onto `path`.
fn write_via_temp(path: &Path, ext: &str, render: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let tmp = temp_path(path, ext);
    let result = render(&tmp).and_then(|()| {
        fs::rename(&tmp, path).with_context(|| format!("renaming {} into place", tmp.display()))
    });
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result.with_context(|| format!("writing the plot {}", path.display()))
}

fn write_both(figure: &Figure, png: &Path, svg: &Path) -> Result<()> {
    ensure_font()?;
    write_via_temp(png, "png", |tmp| {
        let root = BitMapBackend::new(tmp, (WIDTH, HEIGHT)).into_drawing_area();
        render(&root, figure)
    })?;
    write_via_temp(svg, "svg", |tmp| {
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, (WIDTH, HEIGHT)).into_drawing_area();
            render(&root, figure)?;
        }
        fs::write(tmp, text).with_context(|| format!("writing {}", tmp.display()))
    })
}

fn render<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, figure: &Figure) -> Result<()> {
    root.fill(&WHITE).map_err(drawing_error)?;
    let area = root
        .margin(12, 0, 0, 0)
        .titled(figure.title, font(TITLE_SIZE))
        .map_err(drawing_error)?;
    if figure.log_y {
        let y = figure.y.clone().log_scale();
        draw_chart(root, &area, figure, y, &log_tick)?;
    } else {
        let ticks = linear_ticks(&figure.y);
        draw_chart(root, &area, figure, figure.y.clone(), &ticks)?;
    }
    root.present().map_err(drawing_error)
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
        let style = group_color(marker.group).stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(
                [(marker.hz, y_lo), (marker.hz, y_hi)],
                9,
                6,
                style,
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

// ---------------------------------------------------------------------------------------------
// Heat maps (spectrograms, Campbell maps)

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
    ensure_font()?;
    write_via_temp(png, "png", |tmp| {
        let root = BitMapBackend::new(tmp, (WIDTH, HEIGHT)).into_drawing_area();
        render_heat_map(&root, map, PNG_CELLS)
    })?;
    write_via_temp(svg, "svg", |tmp| {
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, (WIDTH, HEIGHT)).into_drawing_area();
            render_heat_map(&root, map, SVG_CELLS)?;
        }
        fs::write(tmp, text).with_context(|| format!("writing {}", tmp.display()))
    })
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

fn render_heat_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    map: &HeatMap,
    (gx, gy): (usize, usize),
) -> Result<()> {
    root.fill(&WHITE).map_err(drawing_error)?;
    let area = root
        .margin(12, 0, 0, 0)
        .titled(map.title, font(TITLE_SIZE))
        .map_err(drawing_error)?;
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
        let color = group_color(line.group);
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
            .draw_series(DashedLineSeries::new(
                points.iter().copied(),
                9,
                6,
                color.stroke_width(2),
            ))
            .map_err(drawing_error)?;
        if !line.label.is_empty() {
            let end = points[points.len() - 1];
            let (px, py) = chart.backend_coord(&end);
            let style = font(MARKER_LABEL_SIZE)
                .color(&WHITE)
                .pos(Pos::new(HPos::Right, VPos::Bottom));
            plot_area
                .draw(&Text::new(line.label.clone(), (px - 4, py - 4), style))
                .map_err(drawing_error)?;
        }
    }
    // The colour bar: 100 steps from the lowest to the highest value.
    let mut bar = ChartBuilder::on(&bar_area)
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
        .y_desc(map.value_label)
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
    root.present().map_err(drawing_error)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

    /// Three Lorentzian-ish lines on a small noise floor.
    fn synthetic(n: usize, fs: f64) -> (Vec<f64>, Vec<f64>) {
        let lines = [(505.0, 2.0), (1010.0, 0.6), (2525.0, 0.15)];
        let df = fs / 2.0 / n as f64;
        let freqs: Vec<f64> = (0..n).map(|k| k as f64 * df).collect();
        let amps = freqs
            .iter()
            .enumerate()
            .map(|(k, &f)| {
                let floor = 1e-4 * (1.0 + 0.5 * ((k as f64) * 0.37).sin());
                lines.iter().fold(floor, |acc, &(f0, a)| {
                    acc + a / (1.0 + ((f - f0) / (2.0 * df)).powi(2))
                })
            })
            .collect();
        (freqs, amps)
    }

    fn markers() -> Vec<Marker> {
        let mut out = vec![
            Marker {
                hz: 505.0,
                label: "fm".into(),
                group: 0,
            },
            Marker {
                hz: 1010.0,
                label: "2fm".into(),
                group: 0,
            },
            Marker {
                hz: 2525.0,
                label: "5fm".into(),
                group: 0,
            },
            Marker {
                hz: 49.5,
                label: "fc".into(),
                group: 1,
            },
            // Crowded near 1010 Hz: their lines stay, their labels are skipped.
            Marker {
                hz: 1012.0,
                label: "2fm+fo".into(),
                group: 2,
            },
            Marker {
                hz: 1500.0,
                label: "a rather long sideband label".into(),
                group: 2,
            },
            // Outside the band: left out.
            Marker {
                hz: 9000.0,
                label: "outside".into(),
                group: 1,
            },
        ];
        out.extend((1..=6).map(|k| Marker {
            hz: 3000.0 + 400.0 * k as f64,
            label: format!("{k}fc+fm"),
            group: 1,
        }));
        out
    }

    fn check_png(path: &Path) {
        let bytes = fs::read(path).unwrap();
        assert_eq!(bytes[..8], PNG_SIGNATURE, "{}", path.display());
        assert_eq!(&bytes[12..16], b"IHDR");
        let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((width, height), (WIDTH, HEIGHT));
    }

    fn render_sample(dir: &Path, name: &str, log_y: bool) -> (PathBuf, PathBuf) {
        let (freqs, amps) = synthetic(20_000, 12_800.0);
        let markers = markers();
        let legend = [(0, "mesh harmonics"), (1, "cam"), (2, "sidebands")];
        let plot = SpectrumPlot {
            title: "yf.acc, synthetic spectrum",
            x_label: "frequency [Hz]",
            y_label: "amplitude [m/s^2]",
            frequencies: &freqs,
            amplitudes: &amps,
            log_y,
            band: Some((0.0, 6000.0)),
            markers: &markers,
            legend: &legend,
        };
        let png = dir.join(format!("{name}.png"));
        let svg = dir.join(format!("{name}.svg"));
        write_spectrum_plot(&plot, &png, &svg).unwrap();
        (png, svg)
    }

    #[test]
    fn spectrum_renders_png_and_svg() {
        let dir = tempfile::tempdir().unwrap();
        for log_y in [false, true] {
            let (png, svg) = render_sample(dir.path(), &format!("spectrum_{log_y}"), log_y);
            check_png(&png);
            let text = fs::read_to_string(&svg).unwrap();
            assert!(text.contains("<svg"));
            assert!(text.contains("yf.acc, synthetic spectrum"));
            let texts: Vec<&str> = text.lines().map(str::trim).collect();
            assert!(texts.contains(&"2fm"), "marker label");
            assert!(text.contains("mesh harmonics"), "legend");
            assert!(
                !text.contains("outside"),
                "a marker outside the band is left out"
            );
            assert!(!text.contains("2fm+fo"), "an overlapping label is skipped");
        }
        // No temporary files are left behind.
        let names: Vec<String> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");
        assert_eq!(names.len(), 4);
    }

    /// Writes /tmp/hdvib_plot_demo*.png for looking at: `cargo test -p hdvib-cli -- --ignored`.
    #[test]
    #[ignore = "writes demo plots into /tmp"]
    fn demo_png_for_eyeballing() {
        let dir = Path::new("/tmp");
        let (png, _) = render_sample(dir, "hdvib_plot_demo", true);
        check_png(&png);
        let (png, _) = render_sample(dir, "hdvib_plot_demo_linear", false);
        check_png(&png);
        let lines: Vec<(f64, f64)> = (1..=12)
            .map(|k| (505.0 * k as f64, 3.0 / (k * k) as f64))
            .chain([(0.0, 0.0), (f64::NAN, 1.0)])
            .collect();
        write_stem_plot(
            "theory lines",
            "frequency [Hz]",
            "force [N]",
            &lines,
            true,
            &dir.join("hdvib_plot_demo_stems.png"),
            &dir.join("hdvib_plot_demo_stems.svg"),
        )
        .unwrap();
    }

    #[test]
    fn stem_comparison_draws_every_set_on_one_axis() {
        let dir = tempfile::tempdir().unwrap();
        let measured: Vec<(f64, f64)> = (1..=8).map(|k| (k as f64, 1e-3 / k as f64)).collect();
        let close: Vec<(f64, f64)> = measured.iter().map(|&(f, a)| (f, 1.1 * a)).collect();
        // A predicted line far below every measured one widens the log axis to hold it, and
        // one outside the measured band is left out.
        let other = [(2.0, 1e-7), (50.0, 1.0)];
        let (png, svg) = (dir.path().join("c.png"), dir.path().join("c.svg"));
        write_stem_comparison(
            "comparison",
            "frequency [Hz]",
            "amplitude",
            &measured,
            &[("close", &close), ("other", &other)],
            true,
            &png,
            &svg,
        )
        .unwrap();
        check_png(&png);
        let text = fs::read_to_string(&svg).unwrap();
        assert!(text.contains("close") && text.contains("other"), "legend");
        assert!(
            text.contains("1e-7"),
            "the axis reaches the lowest predicted line"
        );
        assert!(write_stem_comparison("x", "f", "a", &[], &[], true, &png, &svg).is_err());
    }

    #[test]
    fn log_y_with_zeros_and_nans() {
        let dir = tempfile::tempdir().unwrap();
        let freqs: Vec<f64> = (0..1000).map(|k| k as f64).collect();
        let amps: Vec<f64> = (0..1000)
            .map(|k| match k % 7 {
                0 => 0.0,
                1 => -1.0,
                2 => f64::NAN,
                _ => 1.0 + k as f64,
            })
            .collect();
        let plot = SpectrumPlot {
            title: "zeros",
            x_label: "frequency [Hz]",
            y_label: "amplitude",
            frequencies: &freqs,
            amplitudes: &amps,
            log_y: true,
            band: None,
            markers: &[],
            legend: &[],
        };
        let (png, svg) = (dir.path().join("z.png"), dir.path().join("z.svg"));
        write_spectrum_plot(&plot, &png, &svg).unwrap();
        check_png(&png);

        // All zeros on a log axis still draws.
        let zeros = vec![0.0; freqs.len()];
        let plot = SpectrumPlot {
            amplitudes: &zeros,
            ..plot
        };
        write_spectrum_plot(&plot, &png, &svg).unwrap();
        check_png(&png);

        write_stem_plot(
            "stems",
            "f",
            "a",
            &[(1.0, 0.0), (2.0, 1.0)],
            true,
            &png,
            &svg,
        )
        .unwrap();
        check_png(&png);
    }

    #[test]
    fn empty_or_invalid_input_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let (png, svg) = (dir.path().join("e.png"), dir.path().join("e.svg"));
        let base = SpectrumPlot {
            title: "empty",
            x_label: "f",
            y_label: "a",
            frequencies: &[],
            amplitudes: &[],
            log_y: false,
            band: None,
            markers: &[],
            legend: &[],
        };
        let err = write_spectrum_plot(&base, &png, &svg).unwrap_err();
        assert!(err.to_string().contains("nothing to plot"), "{err:#}");

        let nans = [f64::NAN; 3];
        let freqs = [1.0, 2.0, 3.0];
        let plot = SpectrumPlot {
            frequencies: &freqs,
            amplitudes: &nans,
            ..base.clone()
        };
        let err = write_spectrum_plot(&plot, &png, &svg).unwrap_err();
        assert!(err.to_string().contains("nothing to plot"), "{err:#}");

        let ones = [1.0; 3];
        let plot = SpectrumPlot {
            frequencies: &freqs,
            amplitudes: &ones,
            band: Some((10.0, 20.0)),
            ..base.clone()
        };
        let err = write_spectrum_plot(&plot, &png, &svg).unwrap_err();
        assert!(err.to_string().contains("nothing to plot"), "{err:#}");

        let plot = SpectrumPlot {
            frequencies: &freqs,
            amplitudes: &ones[..2],
            ..base
        };
        assert!(write_spectrum_plot(&plot, &png, &svg).is_err());

        let err = write_stem_plot("s", "f", "a", &[], false, &png, &svg).unwrap_err();
        assert!(err.to_string().contains("nothing to plot"), "{err:#}");
        assert!(!png.exists() && !svg.exists());

        // An unwritable target names the file.
        let missing = dir.path().join("no/such/dir/p.png");
        let err = write_stem_plot("s", "f", "a", &[(1.0, 1.0)], false, &missing, &svg).unwrap_err();
        assert!(format!("{err:#}").contains("p.png"), "{err:#}");
    }

    #[test]
    fn million_points_render() {
        let dir = tempfile::tempdir().unwrap();
        let (freqs, amps) = synthetic(1_000_000, 51_200.0);
        let plot = SpectrumPlot {
            title: "a million points",
            x_label: "frequency [Hz]",
            y_label: "amplitude [m/s^2]",
            frequencies: &freqs,
            amplitudes: &amps,
            log_y: false,
            band: None,
            markers: &[],
            legend: &[],
        };
        let (png, svg) = (dir.path().join("m.png"), dir.path().join("m.svg"));
        write_spectrum_plot(&plot, &png, &svg).unwrap();
        check_png(&png);
        // Decimated: the SVG holds a few thousand vertices, not a million.
        assert!(fs::metadata(&svg).unwrap().len() < 2_000_000);
    }

    #[test]
    fn decimation_keeps_peaks() {
        let mut points: Vec<(f64, f64)> = (0..200_000).map(|k| (k as f64, 0.0)).collect();
        points[123_457].1 = 5.0;
        points[7].1 = -2.0;
        let out = decimate(&points, &(0.0..200_000.0), 1000);
        assert!(out.len() <= 2000);
        assert!(out.contains(&(123_457.0, 5.0)));
        assert!(out.contains(&(7.0, -2.0)));
        assert!(out.windows(2).all(|w| w[0].0 <= w[1].0));
    }

    #[test]
    fn tick_labels() {
        let f = linear_ticks(&(0.0..6000.0));
        assert_eq!(f(&2000.0), "2000");
        let f = linear_ticks(&(0.0..0.5));
        assert_eq!(f(&0.25), "0.25");
        let f = linear_ticks(&(0.0..2e-4));
        assert_eq!(f(&1e-4), "1e-4");
        assert_eq!(log_tick(&1e-5), "1e-5");
        assert_eq!(log_tick(&0.01), "0.01");
        assert_eq!(log_tick(&100.0), "100");
    }
}
