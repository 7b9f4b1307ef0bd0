//! Analysis windows: the periodic (DFT-even) cosine-sum windows, their gains and their spectra.

use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use realfft::num_complex::Complex64;

use super::SignalError;

/// A data window applied to a record before its DFT.
///
/// All five are cosine sums `w[n] = Σ_m (-1)^m a_m cos(2π m n / N)`, `n = 0 .. N-1`, in the
/// periodic (DFT-even) form that `scipy.signal.get_window` returns by default (`sym=False`): the
/// symmetric window of length `N + 1` without its last sample. The coefficients `a_m` are
/// [`Window::cosine_terms`]. Parsed from (and printed as) `rectangular`, `hann`, `hamming`,
/// `blackman-harris`, `flat-top`. The default is [`Window::Hann`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Window {
    /// No window (all ones): the narrowest main lobe (±1 bin), highest side lobes (−13 dB),
    /// scalloping up to 36 % half way between bins. ENBW 1 bin.
    Rectangular,
    /// Hann, `a = (0.5, 0.5)`: main lobe ±2 bins, side lobes −31 dB falling 18 dB/octave,
    /// scalloping up to 15 %. ENBW 1.5 bins. The default.
    #[default]
    Hann,
    /// Hamming, `a = (0.54, 0.46)` (scipy's): main lobe ±2 bins, side lobes −43 dB,
    /// scalloping up to 18 %. ENBW 1.36 bins.
    Hamming,
    /// 4-term Blackman-Harris, `a = (0.35875, 0.48829, 0.14128, 0.01168)`: main lobe ±4 bins,
    /// side lobes −92 dB, scalloping up to 9 %. ENBW 2.00 bins.
    BlackmanHarris,
    /// Flat top, scipy's `flattop` coefficients
    /// `a = (0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368)`: main lobe ±5 bins,
    /// amplitude reads within −0.113 %/+0.027 % of the truth anywhere between bins (−0.113 %
    /// exactly half way). ENBW 3.77 bins.
    FlatTop,
}

const RECTANGULAR: [f64; 1] = [1.0];
const HANN: [f64; 2] = [0.5, 0.5];
const HAMMING: [f64; 2] = [0.54, 0.46];
const BLACKMAN_HARRIS: [f64; 4] = [0.35875, 0.48829, 0.14128, 0.01168];
const FLAT_TOP: [f64; 5] = [
    0.21557895,
    0.41663158,
    0.277263158,
    0.083578947,
    0.006947368,
];

impl Window {
    /// Every window, in the order of their names in [`Window::NAMES`].
    pub const ALL: [Window; 5] = [
        Window::Rectangular,
        Window::Hann,
        Window::Hamming,
        Window::BlackmanHarris,
        Window::FlatTop,
    ];

    /// The names accepted by `FromStr` and printed by `Display`, in the order of [`Window::ALL`].
    pub const NAMES: [&'static str; 5] = [
        "rectangular",
        "hann",
        "hamming",
        "blackman-harris",
        "flat-top",
    ];

    /// The window's name, as parsed by `FromStr` (e.g. `"blackman-harris"`).
    pub fn name(&self) -> &'static str {
        Self::NAMES[*self as usize]
    }

    /// The cosine-sum coefficients `a_m` of `w[n] = Σ_m (-1)^m a_m cos(2π m n / N)`.
    pub fn cosine_terms(&self) -> &'static [f64] {
        match self {
            Window::Rectangular => &RECTANGULAR,
            Window::Hann => &HANN,
            Window::Hamming => &HAMMING,
            Window::BlackmanHarris => &BLACKMAN_HARRIS,
            Window::FlatTop => &FLAT_TOP,
        }
    }

    /// The `n` window samples, periodic (DFT-even) form, peak 1 (at `n / 2`), like
    /// `scipy.signal.get_window(name, n)`. `n = 0` gives an empty vector and `n = 1` gives `[1.0]`
    /// (as scipy does).
    pub fn coefficients(&self, n: usize) -> Vec<f64> {
        (0..n).map(|i| self.coefficient(i, n)).collect()
    }

    /// Sample `i` of the `n`-sample window ([`Window::coefficients`]`(n)[i]`, without building
    /// the others), for `i < n`.
    #[inline]
    pub fn coefficient(&self, i: usize, n: usize) -> f64 {
        if n <= 1 {
            return 1.0;
        }
        let phase = 2.0 * PI * i as f64 / n as f64;
        self.cosine_terms()
            .iter()
            .enumerate()
            .map(|(m, a)| {
                let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
                // (cos 0 = 1 exactly: the constant term needs no cosine)
                let c = if m == 0 {
                    1.0
                } else {
                    (m as f64 * phase).cos()
                };
                sign * a * c
            })
            .sum()
    }

    /// Coherent gain of the `n`-sample window: `Σ w / n` (dimensionless; 1 for rectangular,
    /// 0.5 for Hann, 0.2156 for flat top). A sinusoid's DFT peak is scaled by it, and
    /// [`crate::signal::amplitude_spectrum`] divides it out. 0 for `n = 0`.
    pub fn coherent_gain(&self, n: usize) -> f64 {
        if n == 0 {
            return 0.0;
        }
        self.coefficients(n).iter().sum::<f64>() / n as f64
    }

    /// Noise-equivalent bandwidth of the `n`-sample window, in bins (of `sample_rate / n`):
    /// `n Σ w² / (Σ w)²`. Multiply by `sample_rate / n` for Hz. 1 for rectangular, 1.5 for Hann.
    /// NaN for `n = 0`.
    pub fn enbw_bins(&self, n: usize) -> f64 {
        let w = self.coefficients(n);
        let sum: f64 = w.iter().sum();
        let sum_sq: f64 = w.iter().map(|v| v * v).sum();
        n as f64 * sum_sq / (sum * sum)
    }

    /// Half-width of the main lobe, in bins: the distance from the peak to the first null of the
    /// window's spectrum (1 rectangular, 2 Hann and Hamming, 4 Blackman-Harris, 5 flat top: the
    /// number of cosine terms).
    pub fn main_lobe_half_width(&self) -> f64 {
        self.cosine_terms().len() as f64
    }

    /// The window's DFT (its DTFT) at `offset` bins from 0, for an `n`-sample window:
    /// `W(ν) = Σ_n w[n] e^{-2πi ν n / N}`, evaluated in closed form from the cosine terms
    /// (a sum of Dirichlet kernels), so exact for any real `offset`. `W(0) = Σ w`.
    pub fn transform(&self, n: usize, offset: f64) -> Complex64 {
        if n <= 1 {
            return Complex64::new(n as f64, 0.0);
        }
        let terms = self.cosine_terms();
        let mut total = Complex64::new(0.0, 0.0);
        for (m, a) in terms.iter().enumerate() {
            let c = if m % 2 == 0 { *a } else { -*a };
            let m = m as f64;
            if m == 0.0 {
                total += c * dirichlet(n, offset);
            } else {
                total += 0.5 * c * (dirichlet(n, offset - m) + dirichlet(n, offset + m));
            }
        }
        total
    }

    /// The magnitude of the window's spectrum `offset` bins from its peak, relative to the peak:
    /// `|W(offset)| / W(0)` (dimensionless, 1 at 0). A sinusoid `offset` bins from the nearest
    /// bin reads this fraction of its amplitude there (scalloping).
    pub fn relative_response(&self, n: usize, offset: f64) -> f64 {
        self.transform(n, offset).norm() / self.transform(n, 0.0).re
    }
}

/// `D(μ) = Σ_{k<n} e^{-2πi μ k / n}` (Dirichlet kernel, μ in bins), in closed form.
fn dirichlet(n: usize, mu: f64) -> Complex64 {
    let nf = n as f64;
    let denominator = (PI * mu / nf).sin();
    let magnitude = if denominator.abs() < 1e-300 || (mu / nf - (mu / nf).round()).abs() < 1e-15 {
        // μ a multiple of n: every term is 1 (up to the sign for an odd multiple and even n).
        let j = (mu / nf).round();
        if (j as i64 * (n as i64 - 1)) % 2 == 0 {
            nf
        } else {
            -nf
        }
    } else {
        (PI * mu).sin() / denominator
    };
    Complex64::from_polar(magnitude, -PI * mu * (nf - 1.0) / nf)
}

impl fmt::Display for Window {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Window {
    type Err = SignalError;

    /// Parse `rectangular`, `hann`, `hamming`, `blackman-harris` or `flat-top` (exactly these,
    /// lowercase); anything else is [`SignalError::UnknownWindow`] listing them.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::NAMES
            .iter()
            .position(|name| *name == s)
            .map(|i| Self::ALL[i])
            .ok_or_else(|| SignalError::UnknownWindow {
                name: s.to_string(),
                valid: Self::NAMES.join(", "),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_in_order() {
        for (i, w) in Window::ALL.iter().enumerate() {
            assert_eq!(*w as usize, i);
            assert_eq!(w.to_string().parse::<Window>().unwrap(), *w);
        }
        let err = "hanning".parse::<Window>().unwrap_err().to_string();
        assert_eq!(
            err,
            "unknown window \"hanning\": valid windows are rectangular, hann, hamming, \
             blackman-harris, flat-top"
        );
    }

    #[test]
    fn transform_equals_direct_sum() {
        for w in Window::ALL {
            for n in [2usize, 7, 64, 1000] {
                let c = w.coefficients(n);
                for offset in [0.0, 0.3, 1.0, 2.5, 4.0, 5.0, -1.7, n as f64, 1.5 * n as f64] {
                    let direct: Complex64 = c
                        .iter()
                        .enumerate()
                        .map(|(k, v)| {
                            Complex64::from_polar(*v, -2.0 * PI * offset * k as f64 / n as f64)
                        })
                        .sum();
                    let closed = w.transform(n, offset);
                    assert!(
                        (closed - direct).norm() <= 1e-9 * c.iter().sum::<f64>(),
                        "{w} n={n} offset={offset}: {closed} vs {direct}"
                    );
                }
            }
        }
    }

    #[test]
    fn first_null_at_main_lobe_half_width() {
        for w in Window::ALL {
            let b = w.main_lobe_half_width();
            assert!(w.relative_response(4096, b) < 1e-12, "{w}");
            // and none before it (sampled every 0.01 bin; Blackman-Harris nears its null slowly)
            for i in 0..(b * 100.0) as usize - 1 {
                assert!(
                    w.relative_response(4096, i as f64 / 100.0) > 1e-6,
                    "{w} {i}"
                );
            }
        }
    }
}
