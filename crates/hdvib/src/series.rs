//! Truncated Fourier (cosine) series with their time derivatives: the building block of every
//! periodic excitation (docs/model.md §2 Eq. 8, §3 Eq. 16, §4 Eq. 17-25).
//!
//! A series is `f(t) = mean + Σ_{m=1}^{M} a_m cos(2π m f0 t + φ_m)`. It is evaluated from one
//! `sin_cos` of the fundamental angle and the recurrence `z^m = z^{m−1} z` (`z = e^{jθ}`), which is
//! exact to a few ulps for the orders used here (M ≤ a few tens) and much cheaper than M calls to
//! `cos`.

use serde::{Deserialize, Serialize};

/// A periodic stiffness as the series of paper Eq. 16 (docs/model.md §3): a mean and the
/// amplitudes and phases of the even orders of the input frequency fn,
/// `k(t) = mean + Σ_j even_orders[j] cos(2π·2(j+1)·fn t + phases[j])`.
///
/// The roller stiffnesses kwfx, kwfy, kwfτ take this form, typed into a config or fitted to the
/// roller contact model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StiffnessSeries {
    /// Mean `kl0`, N/m.
    pub mean: f64,
    /// Amplitudes of orders 2, 4, 6, ... of fn, N/m.
    #[serde(default)]
    pub even_orders: Vec<f64>,
    /// Phases of those orders, rad.
    #[serde(default)]
    pub phases: Vec<f64>,
}

/// A truncated cosine series in time with fundamental frequency `fundamental_hz`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FourierSeries {
    /// Fundamental frequency `f0`, Hz.
    pub fundamental_hz: f64,
    /// Constant term (the mean over a period), in the unit of the series.
    pub mean: f64,
    /// `a_m cos φ_m` for m = 1..=M.
    cos_coefficients: Vec<f64>,
    /// `a_m sin φ_m` for m = 1..=M.
    sin_coefficients: Vec<f64>,
}

impl FourierSeries {
    /// The series `mean + Σ amplitudes[m−1] cos(2π m f0 t + phases[m−1])`.
    ///
    /// `phases` may be shorter than `amplitudes` (missing phases are 0); extra phases are ignored.
    /// Trailing zero amplitudes are dropped (they add exactly nothing, and cost time).
    pub fn new(fundamental_hz: f64, mean: f64, amplitudes: &[f64], phases: &[f64]) -> Self {
        let kept = amplitudes
            .iter()
            .rposition(|a| *a != 0.0)
            .map_or(0, |i| i + 1);
        let amplitudes = &amplitudes[..kept];
        let phase = |m: usize| phases.get(m).copied().unwrap_or(0.0);
        FourierSeries {
            fundamental_hz,
            mean,
            cos_coefficients: amplitudes
                .iter()
                .enumerate()
                .map(|(m, a)| a * phase(m).cos())
                .collect(),
            sin_coefficients: amplitudes
                .iter()
                .enumerate()
                .map(|(m, a)| a * phase(m).sin())
                .collect(),
        }
    }

    /// A constant.
    pub fn constant(value: f64) -> Self {
        FourierSeries::new(0.0, value, &[], &[])
    }

    /// `a_m cos φ_m` and `a_m sin φ_m` for m = 1..=M.
    pub(crate) fn coefficients(&self) -> (&[f64], &[f64]) {
        (&self.cos_coefficients, &self.sin_coefficients)
    }

    /// Number of harmonics M.
    pub fn orders(&self) -> usize {
        self.cos_coefficients.len()
    }

    /// Amplitude `a_m` and phase `φ_m` (rad, in (−π, π]) of order `m` (1-based), or `None`.
    pub fn harmonic(&self, m: usize) -> Option<(f64, f64)> {
        let (c, s) = (
            *self.cos_coefficients.get(m.checked_sub(1)?)?,
            self.sin_coefficients[m - 1],
        );
        Some((c.hypot(s), s.atan2(c)))
    }

    /// Highest frequency present, Hz (0 for a constant).
    pub fn max_frequency(&self) -> f64 {
        self.fundamental_hz.abs() * self.orders() as f64
    }

    /// Sum of the absolute amplitudes of the harmonics: `max |f − mean|` is at most this.
    pub fn ripple_bound(&self) -> f64 {
        (1..=self.orders())
            .filter_map(|m| self.harmonic(m))
            .map(|(a, _)| a.abs())
            .sum()
    }

    /// Value at time `t` (s).
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        if self.orders() == 0 {
            return self.mean;
        }
        let (s1, c1) = (std::f64::consts::TAU * self.fundamental_hz * t).sin_cos();
        self.value_at_angle(c1, s1)
    }

    /// Value and time derivative at time `t` (s).
    #[inline]
    pub fn value_and_rate(&self, t: f64) -> (f64, f64) {
        if self.orders() == 0 {
            return (self.mean, 0.0);
        }
        let (s1, c1) = (std::f64::consts::TAU * self.fundamental_hz * t).sin_cos();
        self.value_and_rate_at_angle(c1, s1)
    }

    /// Value when the fundamental angle `θ = 2π f0 t` has cosine `c1` and sine `s1`.
    #[inline]
    pub fn value_at_angle(&self, c1: f64, s1: f64) -> f64 {
        let (mut cm, mut sm) = (c1, s1);
        let mut sum = self.mean;
        for (a, b) in self.cos_coefficients.iter().zip(&self.sin_coefficients) {
            // a_m cos(mθ + φ) = (a_m cos φ) cos mθ − (a_m sin φ) sin mθ
            sum += a * cm - b * sm;
            (cm, sm) = (cm * c1 - sm * s1, sm * c1 + cm * s1);
        }
        sum
    }

    /// Adds to `out[p]` the values at many instants whose fundamental angles have cosines `c[p]`
    /// and sines `s[p]`: [`FourierSeries::value_at_angle`] with the instants innermost, so they
    /// vectorise (in blocks of 32 instants), summed in the same order (mean first, then the
    /// orders), so that adding to −0.0 gives `value_at_angle` to the bit.
    pub fn add_values_on(&self, c: &[f64], s: &[f64], out: &mut [f64]) {
        const BLOCK: usize = 32;
        for ((c, s), out) in c
            .chunks(BLOCK)
            .zip(s.chunks(BLOCK))
            .zip(out.chunks_mut(BLOCK))
        {
            let n = c.len();
            for o in out.iter_mut() {
                *o += self.mean;
            }
            let (mut zc, mut zs) = ([0.0; BLOCK], [0.0; BLOCK]);
            zc[..n].copy_from_slice(c);
            zs[..n].copy_from_slice(s);
            for (a, b) in self.cos_coefficients.iter().zip(&self.sin_coefficients) {
                for p in 0..n {
                    out[p] += a * zc[p] - b * zs[p];
                    (zc[p], zs[p]) = (zc[p] * c[p] - zs[p] * s[p], zs[p] * c[p] + zc[p] * s[p]);
                }
            }
        }
    }

    /// Value and time derivative when the fundamental angle has cosine `c1` and sine `s1`.
    #[inline]
    pub fn value_and_rate_at_angle(&self, c1: f64, s1: f64) -> (f64, f64) {
        let omega = std::f64::consts::TAU * self.fundamental_hz;
        let (mut cm, mut sm) = (c1, s1);
        let mut sum = self.mean;
        let mut rate = 0.0;
        let mut m = 1.0;
        for (a, b) in self.cos_coefficients.iter().zip(&self.sin_coefficients) {
            sum += a * cm - b * sm;
            // d/dt: −m ω [(a cos φ) sin mθ + (a sin φ) cos mθ]
            rate -= m * (a * sm + b * cm);
            (cm, sm) = (cm * c1 - sm * s1, sm * c1 + cm * s1);
            m += 1.0;
        }
        (sum, rate * omega)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn direct(series_mean: f64, amps: &[f64], phases: &[f64], f0: f64, t: f64) -> (f64, f64) {
        let w = std::f64::consts::TAU * f0;
        let mut v = series_mean;
        let mut d = 0.0;
        for (m, (a, p)) in amps.iter().zip(phases).enumerate() {
            let k = (m + 1) as f64;
            v += a * (k * w * t + p).cos();
            d -= a * k * w * (k * w * t + p).sin();
        }
        (v, d)
    }

    proptest! {
        #[test]
        fn recurrence_matches_direct_cosines(
            amps in proptest::collection::vec(-1.0f64..1.0, 0..12),
            phases in proptest::collection::vec(-3.2f64..3.2, 12),
            f0 in 0.1f64..100.0,
            t in 0.0f64..30.0,
            mean in -1.0f64..1.0,
        ) {
            let s = FourierSeries::new(f0, mean, &amps, &phases);
            let (v, d) = s.value_and_rate(t);
            let (v0, d0) = direct(mean, &amps, &phases[..amps.len()], f0, t);
            // Both evaluate the same trig polynomial; the recurrence and the large-argument cos
            // differ by a few ulps of the angle (|θ| up to 2e4 rad).
            prop_assert!((v - v0).abs() < 1e-9, "value {v} vs {v0}");
            let wmax = std::f64::consts::TAU * f0 * 12.0;
            prop_assert!((d - d0).abs() < 1e-9 * wmax, "rate {d} vs {d0}");
            prop_assert_eq!(v, s.value(t));
            // Many instants at once (more than one block of 32) equal one at a time.
            let times: Vec<f64> = (0..70).map(|i| t + 1e-3 * i as f64).collect();
            let (sin, cos): (Vec<f64>, Vec<f64>) = times.iter().map(|&x| (std::f64::consts::TAU * f0 * x).sin_cos()).unzip();
            let mut out = vec![-0.0; 70];
            s.add_values_on(&cos, &sin, &mut out);
            for (k, &x) in times.iter().enumerate() {
                prop_assert_eq!(out[k], s.value(x));
            }
        }
    }

    #[test]
    fn derivative_matches_central_difference() {
        let s = FourierSeries::new(3.0, 0.2, &[1.0, 0.5, 0.25], &[0.1, -0.7, 2.0]);
        let h = 1e-6;
        for i in 0..50 {
            let t = i as f64 * 0.0137;
            let fd = (s.value(t + h) - s.value(t - h)) / (2.0 * h);
            assert_relative_eq!(
                s.value_and_rate(t).1,
                fd,
                epsilon = 1e-6,
                max_relative = 1e-7
            );
        }
    }

    #[test]
    fn harmonic_recovers_amplitude_and_phase() {
        let s = FourierSeries::new(1.0, 0.0, &[2.0, 3.0], &[0.5, -1.0]);
        let (a, p) = s.harmonic(2).unwrap();
        assert_relative_eq!(a, 3.0, max_relative = 1e-15);
        assert_relative_eq!(p, -1.0, max_relative = 1e-15);
        assert!(s.harmonic(0).is_none() && s.harmonic(3).is_none());
        assert_relative_eq!(s.ripple_bound(), 5.0);
    }

    #[test]
    fn mean_over_a_period_is_the_mean() {
        let s = FourierSeries::new(2.0, 0.75, &[1.0, 0.5, 0.25, 0.125], &[0.3, 0.2, 0.1, 0.0]);
        let n = 64;
        let avg: f64 = (0..n)
            .map(|i| s.value(i as f64 / (2.0 * n as f64)))
            .sum::<f64>()
            / n as f64;
        assert_relative_eq!(avg, 0.75, epsilon = 1e-14);
    }
}
