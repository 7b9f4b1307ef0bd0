//! The summary of a case, computed from the samples as they stream to the case's files: the RMS
//! of every recorded acceleration channel, and the amplitudes of the carriers `C0`, `C-`, `C+` of
//! orders n = 2 and 4 in `yf.acc` (docs/model.md §7: `n·fn`, `n·fn − (n−1)·fc`,
//! `n·fn − (n+1)·fc` for the flexspline-fixed drive).
//!
//! A carrier's amplitude is the one-sided amplitude of the single-frequency DFT at its nominal
//! frequency, `2 |Σ w_k x_k e^{−2πi f k / fs}| / Σ w_k` (a sinusoid of amplitude A reads A), with
//! the rectangular window when the record is synchronous (every line of the response is then on
//! a bin, and this is the bin of `hdvib spectrum` exactly) and the Hann window otherwise. A
//! carrier at or above the Nyquist frequency is NaN. So is every carrier of a record too short to
//! resolve the carriers from their `±fc` sidebands with that window (the Rayleigh criterion,
//! [`crate::signal::required_samples`]: 4.04 s for Hann at fn = 50 Hz, 101:1): there the single
//! DFT reads the carrier's line mixed with its neighbours' (up to 24 times off on 1 s of exp1),
//! not the line the column names. The column `yf.acc.carriers_need_s` says why: the record length,
//! s, that resolves them.

use std::f64::consts::PI;

use crate::dof::{Channel, Quantity};
use crate::features::{feature_lines, Family, FeatureOptions};
use crate::kinematics::Kinematics;
use crate::simulate::{RecordPlan, Sink};

/// The carriers summarised, in column order: (family, order n).
pub const CARRIERS: [(Family, u32); 6] = [
    (Family::CarrierInput, 2),
    (Family::CarrierMinus, 2),
    (Family::CarrierPlus, 2),
    (Family::CarrierInput, 4),
    (Family::CarrierMinus, 4),
    (Family::CarrierPlus, 4),
];

/// The channel whose carriers are summarised.
pub const CARRIER_CHANNEL: &str = "yf.acc";

/// The summary columns of a case that records `channels`: `<channel>.rms` for each acceleration
/// channel, in recorded order (m/s² or rad/s²), then, if `yf.acc` is recorded,
/// `yf.acc.<family>_n<n>` for [`CARRIERS`] (e.g. `yf.acc.C-_n2`, m/s²; NaN on a record too short
/// to resolve them), then `yf.acc.carriers_need_s`, the record length that resolves them, s.
pub fn columns(channels: &[Channel]) -> Vec<String> {
    let mut out: Vec<String> = channels
        .iter()
        .filter(|c| c.quantity == Quantity::Acceleration)
        .map(|c| format!("{c}.rms"))
        .collect();
    if channels.iter().any(|c| c.name() == CARRIER_CHANNEL) {
        out.extend(
            CARRIERS
                .iter()
                .map(|(f, n)| format!("{CARRIER_CHANNEL}.{}_n{n}", f.name())),
        );
        out.push(format!("{CARRIER_CHANNEL}.carriers_need_s"));
    }
    out
}

/// One carrier's running single-frequency DFT.
#[derive(Debug, Clone)]
struct Line {
    /// Frequency over sample rate, cycles per sample (NaN at or above Nyquist).
    cycles_per_sample: f64,
    re: f64,
    im: f64,
}

/// A [`Sink`] that accumulates the summary of the chunks it is given ([`Summarizer::values`]);
/// put it beside the sink that writes them.
pub struct Summarizer {
    /// Column index and running sum of squares of each acceleration channel.
    squares: Vec<(usize, f64)>,
    /// Column index of yf.acc and its carriers.
    carriers: Option<(usize, Vec<Line>)>,
    samples: usize,
    sample_rate: f64,
    hann: bool,
    window_sum: f64,
    seen: usize,
    /// The record length that resolves the carriers from their fc sidebands, samples.
    need: usize,
}

impl Summarizer {
    /// A summariser of a record of `channels` planned as `plan` for a drive of `kinematics`.
    pub fn new(channels: &[Channel], plan: &RecordPlan, kinematics: &Kinematics) -> Self {
        let squares = channels
            .iter()
            .enumerate()
            .filter(|(_, c)| c.quantity == Quantity::Acceleration)
            .map(|(j, _)| (j, 0.0))
            .collect();
        let lines = feature_lines(
            kinematics,
            FeatureOptions {
                max_order: 4,
                sidebands: 0,
                mesh_harmonics: 0,
            },
        );
        let carriers = channels
            .iter()
            .position(|c| c.name() == CARRIER_CHANNEL)
            .map(|j| {
                let lines = CARRIERS
                    .iter()
                    .map(|(family, n)| {
                        let hz = lines.find(*family, *n, 0).map_or(f64::NAN, |l| l.hz);
                        let c = hz / plan.sample_rate;
                        Line {
                            cycles_per_sample: if c.abs() < 0.5 { c } else { f64::NAN },
                            re: 0.0,
                            im: 0.0,
                        }
                    })
                    .collect();
                (j, lines)
            });
        let window = if plan.synchronous {
            crate::signal::Window::Rectangular
        } else {
            crate::signal::Window::Hann
        };
        let need = crate::signal::required_samples(window, plan.sample_rate, kinematics.output_hz)
            .unwrap_or(usize::MAX);
        Summarizer {
            squares,
            carriers,
            samples: plan.samples,
            sample_rate: plan.sample_rate,
            hann: !plan.synchronous,
            window_sum: 0.0,
            seen: 0,
            need,
        }
    }

    /// The summary in the order of [`columns`]: NaN for a record of no samples.
    pub fn values(&self) -> Vec<f64> {
        let n = self.seen as f64;
        let mut out: Vec<f64> = self.squares.iter().map(|(_, s)| (s / n).sqrt()).collect();
        if let Some((_, lines)) = &self.carriers {
            let resolved = self.samples >= self.need;
            out.extend(lines.iter().map(|l| {
                if l.cycles_per_sample.is_nan() || !resolved {
                    f64::NAN
                } else {
                    2.0 * l.re.hypot(l.im) / self.window_sum
                }
            }));
            out.push(self.need as f64 / self.sample_rate);
        }
        out
    }
}

impl Sink for Summarizer {
    fn write(&mut self, start: usize, columns: &[&[f64]]) -> Result<(), String> {
        for (j, sum) in &mut self.squares {
            *sum += columns[*j].iter().map(|x| x * x).sum::<f64>();
        }
        let n = columns.first().map_or(0, |c| c.len());
        let total = self.samples as f64;
        let weights: Vec<f64> = (start..start + n)
            .map(|k| {
                if self.hann {
                    0.5 - 0.5 * (2.0 * PI * k as f64 / total).cos()
                } else {
                    1.0
                }
            })
            .collect();
        self.window_sum += weights.iter().sum::<f64>();
        if let Some((j, lines)) = &mut self.carriers {
            let x = columns[*j];
            for line in lines.iter_mut().filter(|l| !l.cycles_per_sample.is_nan()) {
                for (i, (xi, w)) in x.iter().zip(&weights).enumerate() {
                    // The phase from the cycles' fractional part: exact for any k.
                    let cycles = (line.cycles_per_sample * (start + i) as f64).fract();
                    let (s, c) = (2.0 * PI * cycles).sin_cos();
                    line.re += w * xi * c;
                    line.im -= w * xi * s;
                }
            }
        }
        self.seen += n;
        Ok(())
    }
}
