//! Stem plots of line sets (per-tooth forces, theory line spectra), and measured lines compared
//! with predicted ones.

use std::path::Path;

use anyhow::{bail, Result};

use super::axes::{min_max, pad_degenerate, y_axis};
use super::chart::{Figure, Kind};
use super::output::write_png_and_svg;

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
    write_png_and_svg(&figure, png, svg)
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
    write_png_and_svg(&figure, png, svg)
}

impl<'a> Figure<'a> {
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
            marker_strength: Vec::new(),
            legend: &[],
            overlays: Vec::new(),
        })
    }
}

#[cfg(test)]
mod tests {
    use std::fs;

    use super::*;
    use crate::plot::output::check_png;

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

    /// Writes /tmp/hdvib_plot_demo_stems.png for looking at (run the ignored tests).
    #[test]
    #[ignore = "writes demo plots into /tmp"]
    fn demo_png_for_eyeballing() {
        let dir = Path::new("/tmp");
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
    fn log_y_with_zeros() {
        let dir = tempfile::tempdir().unwrap();
        let (png, svg) = (dir.path().join("z.png"), dir.path().join("z.svg"));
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
        let err = write_stem_plot("s", "f", "a", &[], false, &png, &svg).unwrap_err();
        assert!(err.to_string().contains("nothing to plot"), "{err:#}");
        assert!(!png.exists() && !svg.exists());

        // An unwritable target names the file.
        let missing = dir.path().join("no/such/dir/p.png");
        let err = write_stem_plot("s", "f", "a", &[(1.0, 1.0)], false, &missing, &svg).unwrap_err();
        assert!(format!("{err:#}").contains("p.png"), "{err:#}");
    }
}
