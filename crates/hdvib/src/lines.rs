//! Line spectra: sets of `(frequency, complex amplitude)` and their algebra (docs/model.md §6, paper
//! Sec. 4.3, Eq. 33-43).
//!
//! A [`LineSpectrum`] stands for the signal `x(t) = Σ c·exp(j2π f t)` over its [`Line`]s: the
//! two-sided complex Fourier coefficients of a periodic (or quasi-periodic) signal. A real signal
//! has conjugate-symmetric lines, `c(−f) = conj c(f)`. Products in time are convolutions of line
//! sets ([`LineSpectrum::convolve`]), sums in time are unions ([`LineSpectrum::sum`]); both are
//! exact (no sampling, no leakage), which is how the paper's Eq. 34, 38, 41 and 42 build the
//! spectra of the excitations.
//!
//! Every line carries its [`Origin`]: the integer orders `(n, b)` of the input frequency fn and
//! the output frequency fc whose combination `n·fn + b·fc` it sits at (flexspline fixed, the
//! arrangement the dynamic model covers, docs/model.md §1). A convolution adds origins, so each line of
//! a product says which carrier and sideband it is; [`label`] names it as `hdvib features` and
//! `hdvib analyze` do.

use std::cmp::Ordering;
use std::f64::consts::TAU;

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use crate::features::Family;
use crate::series::FourierSeries;

/// The integer orders `(n, b)` of the frequency `n·fn + b·fc` at which a line sits
/// (fn the input frequency, fc the output frequency, flexspline fixed).
///
/// The convolution of two lines sits at the sum of their frequencies, so origins add
/// ([`std::ops::Add`]). A real signal holds each line with its conjugate at `(−n, −b)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Origin {
    /// Order `n` of the input frequency fn (may be negative).
    pub input_order: i32,
    /// Order `b` of the output frequency fc (may be negative).
    pub output_order: i32,
}

impl Origin {
    /// The constant (DC) term: `(0, 0)`.
    pub const DC: Origin = Origin {
        input_order: 0,
        output_order: 0,
    };

    /// The origin `n·fn + b·fc`.
    pub const fn new(input_order: i32, output_order: i32) -> Self {
        Origin {
            input_order,
            output_order,
        }
    }

    /// Its frequency in Hz for input frequency `input_hz` (fn) and output frequency `output_hz`
    /// (fc): `n·fn + b·fc`.
    pub fn hz(self, input_hz: f64, output_hz: f64) -> f64 {
        f64::from(self.input_order) * input_hz + f64::from(self.output_order) * output_hz
    }

    /// The origin of the conjugate line: `(−n, −b)`.
    pub fn conjugate(self) -> Self {
        Origin::new(-self.input_order, -self.output_order)
    }

    /// `m` times the origin: the origin of order `m` of a series whose fundamental has this one.
    pub fn times(self, m: i32) -> Self {
        Origin::new(m * self.input_order, m * self.output_order)
    }
}

impl std::ops::Add for Origin {
    type Output = Origin;
    fn add(self, other: Origin) -> Origin {
        Origin::new(
            self.input_order + other.input_order,
            self.output_order + other.output_order,
        )
    }
}

/// Serde of a complex number as the pair `[re, im]` (nalgebra's `Complex` has no serde here).
mod complex_pair {
    use nalgebra::Complex;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(c: &Complex<f64>, s: S) -> Result<S::Ok, S::Error> {
        [c.re, c.im].serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Complex<f64>, D::Error> {
        let [re, im] = <[f64; 2]>::deserialize(d)?;
        Ok(Complex::new(re, im))
    }
}

/// One spectral line: the term `amplitude · exp(j2π·hz·t)` of a signal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Line {
    /// Frequency, Hz (negative for the conjugate half of a real signal).
    pub hz: f64,
    /// Two-sided complex coefficient `c`, in the unit of the signal; serialised as `[re, im]`.
    /// A sinusoid `A cos(2π f t + φ)` has `c = (A/2)·e^{jφ}` at `+f` and its conjugate at `−f`.
    #[serde(with = "complex_pair")]
    pub amplitude: Complex<f64>,
    /// Which combination `n·fn + b·fc` the line sits at.
    pub origin: Origin,
}

/// One line of a real signal's one-sided spectrum ([`LineSpectrum::one_sided`]): the term
/// `amplitude · cos(2π·hz·t + phase_rad)`, hdvib's amplitude-spectrum convention (a sinusoid of
/// peak amplitude A reads A).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OneSidedLine {
    /// Frequency, Hz (≥ 0).
    pub hz: f64,
    /// Peak amplitude A ≥ 0 in the unit of the signal: `2|c|` above 0 Hz, `|c|` at DC.
    pub amplitude: f64,
    /// Phase φ of the cosine, rad, in (−π, π] (0 or π at DC: the sign of the mean).
    pub phase_rad: f64,
    /// The origin of the positive-frequency member of the conjugate pair.
    pub origin: Origin,
    /// Its name in the feature families ([`label`]).
    pub label: Label,
}

/// The name of a line in the feature families of `hdvib features` / `hdvib analyze`
/// (docs/model.md §6, §8; [`crate::features`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Label {
    /// The family: `C0`, `C-`, `C+` (n even, n ≥ 2), `odd` (n odd), `fc` (n = 0).
    pub family: Family,
    /// Order of fn for carriers and odd orders; for the `fc` family the harmonic `|b|` of fc
    /// (0 for the DC line).
    pub n: u32,
    /// Sideband index: the line is the family's carrier `+ k·fc` (0 for the `fc` family).
    pub k: i32,
}

/// Names the line of origin `(n, b)` (frequency `n·fn + b·fc`) as `hdvib features` and
/// `hdvib analyze` do.
///
/// - The pair `(n, b)` and its conjugate `(−n, −b)` are the same line of a real signal; the
///   member with `n > 0`, or `n = 0` and `b ≥ 0`, is named. That is the positive-frequency member
///   whenever `|b|·fc < |n|·fn`, which holds for every line of the model's spectra (|b| stays in
///   the tens while fn/fc = nc/(nc − nf) = 101 for the paper's drive); a one-sided line
///   ([`LineSpectrum::one_sided`]) is named from its own, positive-frequency, origin.
/// - `n` even and positive: the carriers `C0 = n·fn` (`b = k`), `C− = n·fn − (n − 1)·fc`
///   (`b = −(n − 1) + k`) and `C+ = n·fn − (n + 1)·fc` (`b = −(n + 1) + k`) all contain the line;
///   the one with the smallest `|k|` names it. Ties (only `C−`/`C+` at `b = −n`, k = ∓1) go to
///   the family listed first by [`crate::features::feature_lines`] (`C0`, then `C−`, then `C+`),
///   as [`crate::analysis::match_peaks`]'s smallest-`|k|` rule resolves them.
/// - `n` odd: [`Family::OddOrder`] with `k = b` (the line `n·fn + b·fc`; features lists the
///   carriers `k = 0` only).
/// - `n = 0`: [`Family::OutputHarmonic`] with `n = |b|`, `k = 0` (`n = 0` is the DC line). These
///   are the `n = 0` members of the carrier families (docs/model.md §6).
pub fn label(origin: Origin) -> Label {
    let o = if origin.input_order < 0 || (origin.input_order == 0 && origin.output_order < 0) {
        origin.conjugate()
    } else {
        origin
    };
    let (n, b) = (o.input_order, o.output_order);
    let order = n.unsigned_abs();
    if n == 0 {
        return Label {
            family: Family::OutputHarmonic,
            n: b.unsigned_abs(),
            k: 0,
        };
    }
    if n % 2 != 0 {
        return Label {
            family: Family::OddOrder,
            n: order,
            k: b,
        };
    }
    // C0: b = k; C−: b = −(n − 1) + k; C+: b = −(n + 1) + k. min_by_key keeps the first minimum.
    let candidates = [
        (Family::CarrierInput, b),
        (Family::CarrierMinus, b + (n - 1)),
        (Family::CarrierPlus, b + (n + 1)),
    ];
    let (family, k) = candidates
        .into_iter()
        .min_by_key(|(_, k)| k.unsigned_abs())
        .unwrap_or((Family::CarrierInput, b));
    Label {
        family,
        n: order,
        k,
    }
}

/// A set of spectral lines, sorted by frequency: the signal `Σ c·exp(j2π f t)`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LineSpectrum {
    /// The lines, by increasing frequency (ties by origin).
    pub lines: Vec<Line>,
}

/// Total order of lines: frequency, then origin, then the amplitude's parts (so that sorting, and
/// the sums of [`LineSpectrum::merged`], do not depend on the order lines were given in).
fn line_order(a: &Line, b: &Line) -> Ordering {
    a.hz.total_cmp(&b.hz)
        .then(a.origin.cmp(&b.origin))
        .then(a.amplitude.re.total_cmp(&b.amplitude.re))
        .then(a.amplitude.im.total_cmp(&b.amplitude.im))
}

/// Which of two lines merged into one gives the merged line its origin: the larger `|c|`, then
/// the smaller `|b|`, then the smaller `|n|`, then the smaller origin.
fn keeps_origin_over(a: &Line, b: &Line) -> bool {
    let key = |l: &Line| {
        (
            l.origin.output_order.unsigned_abs(),
            l.origin.input_order.unsigned_abs(),
            l.origin,
        )
    };
    match a.amplitude.norm().total_cmp(&b.amplitude.norm()) {
        Ordering::Greater => true,
        Ordering::Less => false,
        Ordering::Equal => key(a) < key(b),
    }
}

impl LineSpectrum {
    /// The spectrum of `lines`, sorted (nothing merged or dropped).
    pub fn new(mut lines: Vec<Line>) -> Self {
        lines.sort_by(line_order);
        LineSpectrum { lines }
    }

    /// The constant `value` (one DC line of origin `(0, 0)`; no line for 0).
    pub fn constant(value: f64) -> Self {
        if value == 0.0 {
            return LineSpectrum::default();
        }
        LineSpectrum {
            lines: vec![Line {
                hz: 0.0,
                amplitude: Complex::new(value, 0.0),
                origin: Origin::DC,
            }],
        }
    }

    /// The lines of the series `mean + Σ a_m cos(2π m f0 t + φ_m)` whose fundamental `f0` has
    /// origin `fundamental`: the mean at 0 Hz (origin `(0, 0)`), and `(a_m/2)·e^{±jφ_m}` at
    /// `±m·f0` (origins `±m·fundamental`). Exact zeros (a zero mean, a zero order) give no line.
    pub fn from_series(series: &FourierSeries, fundamental: Origin) -> Self {
        let mut lines = Vec::with_capacity(2 * series.orders() + 1);
        if series.mean != 0.0 {
            lines.push(Line {
                hz: 0.0,
                amplitude: Complex::new(series.mean, 0.0),
                origin: Origin::DC,
            });
        }
        // a cos(mθ + φ) = Re[(A + jB) e^{jmθ}] with A = a cos φ, B = a sin φ: (A + jB)/2 at +m f0.
        let (cos, sin) = series.coefficients();
        for (i, (a, b)) in cos.iter().zip(sin).enumerate() {
            let c = Complex::new(0.5 * a, 0.5 * b);
            if c.re == 0.0 && c.im == 0.0 {
                continue;
            }
            let m = i as i32 + 1;
            let hz = f64::from(m) * series.fundamental_hz;
            lines.push(Line {
                hz,
                amplitude: c,
                origin: fundamental.times(m),
            });
            lines.push(Line {
                hz: -hz,
                amplitude: c.conj(),
                origin: fundamental.times(-m),
            });
        }
        LineSpectrum::new(lines)
    }

    /// Number of lines.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// True when there is no line (the zero signal).
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// The largest `|c|` (0 for no line), in the unit of the signal.
    pub fn max_amplitude(&self) -> f64 {
        self.lines
            .iter()
            .map(|l| l.amplitude.norm())
            .fold(0.0, f64::max)
    }

    /// The line of `origin`, if any (the first one; after [`LineSpectrum::merged`] there is at
    /// most one line per frequency).
    pub fn find(&self, origin: Origin) -> Option<&Line> {
        self.lines.iter().find(|l| l.origin == origin)
    }

    /// The lines whose frequencies coincide within `tolerance_hz` summed into one.
    ///
    /// Lines within `tolerance_hz` of 0 Hz form the DC group, placed at exactly 0 Hz. The others,
    /// sorted by frequency, are grouped greedily: a group starts at its lowest line and takes
    /// every following line within `tolerance_hz` of it. A merged line has the sum of the group's
    /// coefficients (added by increasing `|c|`, then real part, then `|imaginary part|`: an order
    /// that neither the order of the input nor a conjugation changes, so a conjugate-symmetric
    /// spectrum stays exactly conjugate-symmetric), and the frequency and origin of its largest contributor (ties: smaller `|b|`, then
    /// smaller `|n|`, then the smaller origin). Lines that cancel exactly are kept (as zeros);
    /// see [`LineSpectrum::without_zeros`].
    pub fn merged(&self, tolerance_hz: f64) -> Self {
        let mut sorted = self.lines.clone();
        sorted.sort_by(line_order);
        let (dc, rest): (Vec<Line>, Vec<Line>) =
            sorted.into_iter().partition(|l| l.hz.abs() <= tolerance_hz);
        let merge_group = |group: &[Line]| -> Line {
            // Summed in an order that conjugation does not change, so that a conjugate-symmetric
            // spectrum stays exactly so (the groups at +f and −f add the same numbers in the
            // same order), and conjugate pairs that cancel (e.g. at DC) cancel exactly.
            let mut terms = group.to_vec();
            terms.sort_by(|a, b| {
                let key = |l: &Line| (l.amplitude.norm(), l.amplitude.re, l.amplitude.im.abs());
                let (ka, kb) = (key(a), key(b));
                ka.0.total_cmp(&kb.0)
                    .then(ka.1.total_cmp(&kb.1))
                    .then(ka.2.total_cmp(&kb.2))
            });
            let mut keep = group[0];
            let mut sum = Complex::new(0.0, 0.0);
            for l in &terms {
                sum += l.amplitude;
                if keeps_origin_over(l, &keep) {
                    keep = *l;
                }
            }
            Line {
                hz: keep.hz,
                amplitude: sum,
                origin: keep.origin,
            }
        };
        let mut out = Vec::with_capacity(rest.len() + 1);
        let mut start = 0;
        while start < rest.len() {
            let mut end = start + 1;
            while end < rest.len() && rest[end].hz - rest[start].hz <= tolerance_hz {
                end += 1;
            }
            out.push(merge_group(&rest[start..end]));
            start = end;
        }
        if !dc.is_empty() {
            let mut line = merge_group(&dc);
            line.hz = 0.0;
            out.push(line);
        }
        LineSpectrum::new(out)
    }

    /// The spectrum without the lines whose coefficient is exactly zero (both parts 0).
    pub fn without_zeros(&self) -> Self {
        LineSpectrum {
            lines: self
                .lines
                .iter()
                .filter(|l| l.amplitude.re != 0.0 || l.amplitude.im != 0.0)
                .copied()
                .collect(),
        }
    }

    /// The spectrum without the lines whose `|c|` is below `relative` times the largest `|c|`
    /// (and without exact zeros); `relative = 0` keeps every nonzero line.
    pub fn pruned(&self, relative: f64) -> Self {
        let floor = relative * self.max_amplitude();
        LineSpectrum {
            lines: self
                .lines
                .iter()
                .filter(|l| {
                    let a = l.amplitude.norm();
                    a > 0.0 && a >= floor
                })
                .copied()
                .collect(),
        }
    }

    /// The product in time of the two signals: every pair of lines gives the line
    /// `c1·c2` at `f1 + f2` with origin `o1 + o2`; the result is [`LineSpectrum::merged`] with
    /// `tolerance_hz` and rid of exact zeros.
    pub fn convolve(&self, other: &LineSpectrum, tolerance_hz: f64) -> Self {
        let mut lines = Vec::with_capacity(self.len() * other.len());
        for a in &self.lines {
            for b in &other.lines {
                lines.push(Line {
                    hz: a.hz + b.hz,
                    amplitude: a.amplitude * b.amplitude,
                    origin: a.origin + b.origin,
                });
            }
        }
        LineSpectrum { lines }.merged(tolerance_hz).without_zeros()
    }

    /// The sum in time of the two signals, [`LineSpectrum::merged`] with `tolerance_hz` and rid
    /// of exact zeros (lines that cancel).
    pub fn sum(&self, other: &LineSpectrum, tolerance_hz: f64) -> Self {
        let lines = self.lines.iter().chain(&other.lines).copied().collect();
        LineSpectrum { lines }.merged(tolerance_hz).without_zeros()
    }

    /// Every coefficient times `factor` (a real signal stays real only for a real factor).
    pub fn scaled(&self, factor: Complex<f64>) -> Self {
        LineSpectrum {
            lines: self
                .lines
                .iter()
                .map(|l| Line {
                    amplitude: l.amplitude * factor,
                    ..*l
                })
                .collect(),
        }
    }

    /// The frequencies recomputed from the origins, `n·fn + b·fc`, for input frequency
    /// `input_hz` and output frequency `output_hz` (removes the rounding that sums of
    /// frequencies accumulate; the lines are re-sorted).
    pub fn retuned(&self, input_hz: f64, output_hz: f64) -> Self {
        LineSpectrum::new(
            self.lines
                .iter()
                .map(|l| Line {
                    hz: l.origin.hz(input_hz, output_hz),
                    ..*l
                })
                .collect(),
        )
    }

    /// The complex value `Σ c·exp(j2π f t)` at time `t` (s); its imaginary part vanishes (to
    /// rounding) for a conjugate-symmetric spectrum.
    pub fn complex_value(&self, t: f64) -> Complex<f64> {
        self.lines
            .iter()
            .map(|l| {
                let (s, c) = (TAU * l.hz * t).sin_cos();
                l.amplitude * Complex::new(c, s)
            })
            .sum()
    }

    /// The real signal's value at time `t` (s): the real part of
    /// [`LineSpectrum::complex_value`].
    pub fn value(&self, t: f64) -> f64 {
        self.complex_value(t).re
    }

    /// The one-sided spectrum of the real signal: the lines at `f ≥ 0` as
    /// `A cos(2π f t + φ)`, with `A = 2|c|` above 0 Hz and `|c|` at exactly 0 Hz, `φ = arg c`.
    /// The lines at negative frequencies are left out (for a conjugate-symmetric spectrum they
    /// hold the same information); each line keeps its own (positive-frequency) origin and its
    /// [`label`].
    pub fn one_sided(&self) -> Vec<OneSidedLine> {
        self.lines
            .iter()
            .filter(|l| l.hz >= 0.0)
            .map(|l| {
                let scale = if l.hz == 0.0 { 1.0 } else { 2.0 };
                OneSidedLine {
                    hz: l.hz,
                    amplitude: scale * l.amplitude.norm(),
                    phase_rad: l.amplitude.im.atan2(l.amplitude.re),
                    origin: l.origin,
                    label: label(l.origin),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> Complex<f64> {
        Complex::new(re, im)
    }

    fn line(hz: f64, amplitude: Complex<f64>, n: i32, b: i32) -> Line {
        Line {
            hz,
            amplitude,
            origin: Origin::new(n, b),
        }
    }

    #[test]
    fn a_series_reads_back_its_amplitudes_and_phases() {
        let s = FourierSeries::new(3.0, -0.5, &[2.0, 0.0, 0.25], &[0.4, 1.0, -2.0]);
        let spectrum = LineSpectrum::from_series(&s, Origin::new(0, 1));
        // Mean, orders 1 and 3 with their conjugates; the zero order 2 gives no line.
        assert_eq!(spectrum.len(), 5);
        let one = spectrum.one_sided();
        assert_eq!(one.len(), 3);
        assert_eq!((one[0].hz, one[0].amplitude), (0.0, 0.5));
        assert!((one[0].phase_rad - std::f64::consts::PI).abs() < 1e-15);
        assert!((one[1].hz - 3.0).abs() < 1e-15 && (one[1].amplitude - 2.0).abs() < 1e-15);
        assert!((one[1].phase_rad - 0.4).abs() < 1e-15);
        assert!((one[2].hz - 9.0).abs() < 1e-15 && (one[2].amplitude - 0.25).abs() < 1e-15);
        assert!((one[2].phase_rad + 2.0).abs() < 1e-15);
        assert_eq!(one[2].origin, Origin::new(0, 3));
        assert_eq!(spectrum.lines[0].origin, Origin::new(0, -3));
        for t in [0.0, 0.1234, 7.7] {
            assert!((spectrum.value(t) - s.value(t)).abs() < 1e-13);
            assert!(spectrum.complex_value(t).im.abs() < 1e-13);
        }
    }

    #[test]
    fn merging_sums_coincident_lines_and_keeps_the_largest_origin() {
        let tol = 1e-6;
        let s = LineSpectrum::new(vec![
            line(10.0, c(1.0, 0.0), 1, 0),
            line(10.0 + 0.5 * tol, c(0.0, 3.0), 2, -5),
            line(10.0 + 2.0 * tol, c(0.5, 0.0), 3, 1),
            line(-0.4 * tol, c(2.0, 0.0), 1, -1),
            line(0.4 * tol, c(2.0, 0.0), -1, 1),
        ]);
        let m = s.merged(tol);
        assert_eq!(m.len(), 3, "{m:?}");
        // DC group: at exactly 0 Hz; equal magnitudes, equal |b| and |n|: the smaller origin.
        assert_eq!(m.lines[0].hz, 0.0);
        assert_eq!(m.lines[0].amplitude, c(4.0, 0.0));
        assert_eq!(m.lines[0].origin, Origin::new(-1, 1));
        // The line 0.5 tol away merges; its larger coefficient gives the origin and frequency.
        assert_eq!(m.lines[1].amplitude, c(1.0, 3.0));
        assert_eq!(m.lines[1].origin, Origin::new(2, -5));
        assert_eq!(m.lines[1].hz, 10.0 + 0.5 * tol);
        // 2 tol away stays apart.
        assert_eq!(m.lines[2].origin, Origin::new(3, 1));
        // The result does not depend on the order of the input.
        let mut reversed = s.lines.clone();
        reversed.reverse();
        assert_eq!(LineSpectrum { lines: reversed }.merged(tol), m);
        // Ties in magnitude go to the smaller |b|.
        let tie = LineSpectrum::new(vec![
            line(5.0, c(0.0, 1.0), 2, 3),
            line(5.0, c(1.0, 0.0), 4, -1),
        ])
        .merged(tol);
        assert_eq!(tie.lines[0].origin, Origin::new(4, -1));
    }

    #[test]
    fn zeros_are_dropped_and_small_lines_pruned() {
        let s = LineSpectrum::new(vec![
            line(1.0, c(1.0, 0.0), 0, 1),
            line(1.0, c(-1.0, 0.0), 0, 1),
            line(2.0, c(0.0, 1e-3), 0, 2),
            line(3.0, c(0.1, 0.0), 0, 3),
        ]);
        assert_eq!(s.merged(1e-9).len(), 3);
        assert_eq!(s.merged(1e-9).without_zeros().len(), 2);
        assert_eq!(s.sum(&LineSpectrum::default(), 1e-9).len(), 2);
        let p = s.merged(1e-9).pruned(0.05);
        assert_eq!(p.len(), 1);
        assert_eq!(p.lines[0].origin, Origin::new(0, 3));
        assert_eq!(s.merged(1e-9).pruned(0.0).len(), 2);
        assert!(LineSpectrum::constant(0.0).is_empty());
    }

    #[test]
    fn labels_follow_the_features_naming() {
        let l = |n, b| label(Origin::new(n, b));
        let is = |x: Label, f: Family, n: u32, k: i32| x == Label { family: f, n, k };
        assert!(is(l(4, 0), Family::CarrierInput, 4, 0));
        assert!(is(l(4, -3), Family::CarrierMinus, 4, 0));
        assert!(is(l(4, -5), Family::CarrierPlus, 4, 0));
        assert!(is(l(4, 2), Family::CarrierInput, 4, 2));
        assert!(is(l(4, -1), Family::CarrierInput, 4, -1));
        // |k| = 2 for C0 and 1 for C−: C− wins.
        assert!(is(l(4, -2), Family::CarrierMinus, 4, 1));
        // b = −n: C− (k = −1) and C+ (k = +1) tie; C− is listed first.
        assert!(is(l(4, -4), Family::CarrierMinus, 4, -1));
        assert!(is(l(4, -9), Family::CarrierPlus, 4, -4));
        assert!(is(l(3, -2), Family::OddOrder, 3, -2));
        assert!(is(l(0, 0), Family::OutputHarmonic, 0, 0));
        assert!(is(l(0, -3), Family::OutputHarmonic, 3, 0));
        // The conjugate member names the same line.
        assert_eq!(l(-4, 3), l(4, -3));
        assert_eq!(l(-3, 2), l(3, -2));
    }

    #[test]
    fn labels_agree_with_match_peaks() {
        // Every origin n = 2..10 (even), |k| ≤ 4 of a carrier, named by analysis::match_peaks.
        use crate::kinematics::{FixedPart, Kinematics};
        let k = Kinematics::new(200, 202, FixedPart::Flexspline, 50.0);
        let features =
            crate::features::feature_lines(&k, crate::features::FeatureOptions::default());
        for n in (2..=10).step_by(2) {
            for b in -(n + 5)..=4 {
                let o = Origin::new(n, b);
                let hz = o.hz(k.input_hz, k.output_hz);
                let peak = crate::signal::Peak {
                    index: 0,
                    frequency: hz,
                    amplitude: 1.0,
                    floor: 0.0,
                    above_floor_db: f64::INFINITY,
                    prominence_db: f64::INFINITY,
                };
                let (matched, _) = crate::analysis::match_peaks(&[peak], &features, 1e-6);
                let mine = label(o);
                if mine.k.unsigned_abs() <= 4 {
                    let m = matched.first().expect("a carrier within |k| ≤ 4 is listed");
                    assert_eq!((m.family, m.n, m.k), (mine.family, mine.n, mine.k), "{o:?}");
                }
            }
        }
    }
}
