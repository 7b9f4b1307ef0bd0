//! Amplitude spectra drawn as a line, with dashed markers at feature frequencies.

use std::ops::Range;
use std::path::Path;

use anyhow::{bail, Result};

use super::axes::{min_max, pad_degenerate, y_axis};
use super::chart::{Figure, Kind};
use super::output::write_png_and_svg;
use super::WIDTH;

/// Above this many points in view a line spectrum is decimated to the min and max of each pixel
/// column (so every peak survives).
const DECIMATE_ABOVE: usize = 100_000;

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

/// How far a line must stand above the spectrum's local floor for [`markers_above_floor`] to
/// keep its marker, dB of amplitude: the peak finder's default height above the floor
/// (`hdvib::signal::PeakOptions::min_above_floor_db`).
pub const MARKER_ABOVE_FLOOR_DB: f64 = 15.0;

/// Grid points each side of a marker over which [`markers_above_floor`] takes the median floor:
/// the peak finder's default sliding floor (`hdvib::signal::NoiseFloor::Sliding`).
pub const FLOOR_HALF_WIDTH: usize = 32;

/// The numerical floor of [`markers_above_floor`], relative to the spectrum's largest amplitude:
/// below it a noise-free simulated spectrum holds only round-off.
pub const NUMERICAL_FLOOR: f64 = 1e-12;

/// The grid index nearest to `x` of the ascending `frequencies`, if `x` lies within the grid.
fn nearest_index(frequencies: &[f64], x: f64) -> Option<usize> {
    let (first, last) = (*frequencies.first()?, *frequencies.last()?);
    if !(x.is_finite() && first <= x && x <= last) {
        return None;
    }
    let i = frequencies.partition_point(|&f| f < x);
    Some(match i {
        0 => 0,
        i if i >= frequencies.len() => frequencies.len() - 1,
        i if x - frequencies[i - 1] <= frequencies[i] - x => i - 1,
        i => i,
    })
}

/// The amplitude of a line at `x` as the spectrum shows it: the largest finite amplitude at the
/// grid point nearest to `x` and its two neighbours (a line between two grid points, or off its
/// prediction by a bin, still counts); `None` outside the grid.
pub fn line_amplitude(frequencies: &[f64], amplitudes: &[f64], x: f64) -> Option<f64> {
    let i = nearest_index(frequencies, x)?;
    let (lo, hi) = (
        i.saturating_sub(1),
        (i + 1).min(amplitudes.len().checked_sub(1)?),
    );
    amplitudes
        .get(lo..=hi)?
        .iter()
        .copied()
        .filter(|a| a.is_finite())
        .reduce(f64::max)
}

/// The markers of `markers` whose line stands above the floor of the spectrum
/// (`frequencies` ascending, `amplitudes`): its [`line_amplitude`] is more than
/// [`MARKER_ABOVE_FLOOR_DB`] above the median amplitude of the `2 FLOOR_HALF_WIDTH + 1` grid
/// points around it (slid inwards at the ends, as the peak finder's floor), and more than
/// [`NUMERICAL_FLOOR`] times the spectrum's largest amplitude. A marker outside the grid is
/// left out (a plot would leave it out too).
pub fn markers_above_floor(
    frequencies: &[f64],
    amplitudes: &[f64],
    markers: &[Marker],
) -> Vec<Marker> {
    let n = frequencies.len().min(amplitudes.len());
    let (frequencies, amplitudes) = (&frequencies[..n], &amplitudes[..n]);
    let largest = amplitudes
        .iter()
        .copied()
        .filter(|a| a.is_finite())
        .fold(0.0, f64::max);
    let factor = 10f64.powf(MARKER_ABOVE_FLOOR_DB / 20.0);
    markers
        .iter()
        .filter(|m| {
            let (Some(i), Some(line)) = (
                nearest_index(frequencies, m.hz),
                line_amplitude(frequencies, amplitudes, m.hz),
            ) else {
                return false;
            };
            let width = (2 * FLOOR_HALF_WIDTH + 1).min(n);
            let start = i.saturating_sub(FLOOR_HALF_WIDTH).min(n - width);
            let mut around: Vec<f64> = amplitudes[start..start + width]
                .iter()
                .copied()
                .filter(|a| a.is_finite())
                .collect();
            around.sort_by(f64::total_cmp);
            let floor = around.get(around.len() / 2).copied().unwrap_or(0.0);
            line > factor * floor && line > NUMERICAL_FLOOR * largest
        })
        .cloned()
        .collect()
}

/// Renders `plot` to `png` and `svg` (1600×900 each).
///
/// Pairs with a non-finite frequency or amplitude are skipped; an empty spectrum (or one with no
/// finite pair in the band) is an error, "nothing to plot". With `log_y`, non-positive amplitudes
/// are drawn at the axis floor.
pub fn write_spectrum_plot(plot: &SpectrumPlot, png: &Path, svg: &Path) -> Result<()> {
    let figure = Figure::spectrum(plot)?;
    write_png_and_svg(&figure, png, svg)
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
        // A label's priority: the spectrum's amplitude at its line (the strongest are labelled
        // first, see `chart::place_labels`).
        let ascending = plot.frequencies.windows(2).all(|w| w[0] <= w[1]);
        let marker_strength = markers
            .iter()
            .map(|m| {
                ascending
                    .then(|| line_amplitude(plot.frequencies, plot.amplitudes, m.hz))
                    .flatten()
                    .unwrap_or(0.0)
            })
            .collect();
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
            marker_strength,
            legend: plot.legend,
            overlays: Vec::new(),
        })
    }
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

#[cfg(test)]
mod tests {
    use std::fs;
    use std::path::PathBuf;

    use super::*;
    use crate::plot::output::check_png;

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

    fn marker(hz: f64) -> Marker {
        Marker {
            hz,
            label: format!("{hz}"),
            group: 0,
        }
    }

    #[test]
    fn only_markers_of_lines_above_the_floor_are_kept() {
        // A floor of 1e-6 on a 1 Hz grid, lines of 1e-3 at 100 Hz, 5e-6 at 200.4 Hz (14 dB above
        // the floor: below the 15 dB), 1e-5 at 300.5 Hz (between two grid points, 20 dB above).
        let freqs: Vec<f64> = (0..1000).map(f64::from).collect();
        let mut amps = vec![1e-6; 1000];
        amps[100] = 1e-3;
        amps[200] = 5e-6;
        amps[300] = 1e-5;
        amps[301] = 1e-5;
        let markers: Vec<Marker> = [100.0, 101.5, 200.4, 300.5, 500.0, -1.0, 2000.0, f64::NAN]
            .into_iter()
            .map(marker)
            .collect();
        let kept: Vec<f64> = markers_above_floor(&freqs, &amps, &markers)
            .iter()
            .map(|m| m.hz)
            .collect();
        // 101.5 Hz is next to the 100 Hz line: within a bin of its grid point 101 (or 102), it
        // shows that line's 1e-3, as the spectrum does; outside the grid and NaN are left out.
        assert_eq!(kept, [100.0, 101.5, 300.5]);
        // A noise-free spectrum: a floor of exact zeros keeps every line above round-off, 1e-12
        // of the largest.
        let mut clean = vec![0.0; 1000];
        clean[100] = 1.0;
        clean[400] = 2e-12;
        clean[600] = 0.5e-12;
        let markers: Vec<Marker> = [100.0, 400.0, 600.0, 800.0]
            .into_iter()
            .map(marker)
            .collect();
        let kept: Vec<f64> = markers_above_floor(&freqs, &clean, &markers)
            .iter()
            .map(|m| m.hz)
            .collect();
        assert_eq!(kept, [100.0, 400.0]);
        // A spectrum shorter than the floor's window uses all of it.
        let kept = markers_above_floor(&freqs[..5], &[0.0, 1.0, 0.0, 0.0, 0.0], &[marker(1.0)]);
        assert_eq!(kept.len(), 1);
        assert!(markers_above_floor(&[], &[], &[marker(1.0)]).is_empty());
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
}
