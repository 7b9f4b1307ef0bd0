//! The installation (eccentricity) errors of one part, the flexspline or the circular spline,
//! along the meshing direction in both meshing zones (paper Eq. 17-26, docs/model.md §4).
//!
//! Zone 1: `ef1 = Ef0 + Σ Efn cos(2π n fn t + ϕfn)` for the flexspline (it is fixed and the wave
//! turns at fn relative to it), `ec1 = Ec0 + Σ Ecn cos(2π n (fn − fc) t + ϕcn)` for the circular
//! spline (the wave turns at fn − fc relative to it). Zone 2 lags zone 1 by `π + δ` of the wave:
//! each order n gains the factor `(−1)ⁿ` and the phase `n δ` (δ = `installation_error.asymmetry`,
//! 0 by default). The model needs the zone difference `e1 − e2` (translation) and sum `e1 + e2`
//! (torsion) with their rates: `efc1 ∓ efc2` is the sum over both parts' sources.

use std::f64::consts::TAU;

use nalgebra::Complex;

use super::{ExcitationState, Parts, PhaseBlock, Phases, Slot, Source, StateBlock, BLOCK};
use crate::dof::Part;
use crate::lines::{LineSpectrum, Origin};
use crate::series::FourierSeries;

/// The two projected errors and their rates at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeshErrors {
    /// `efc1 − efc2`, m: odd orders only for a centrosymmetric drive (drives translation).
    pub difference: f64,
    /// Its time derivative, m/s.
    pub difference_rate: f64,
    /// `efc1 + efc2`, m: mean and even orders only for a centrosymmetric drive (drives torsion).
    pub sum: f64,
    /// Its time derivative, m/s.
    pub sum_rate: f64,
}

/// The installation error of one part in both meshing zones, m (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Eccentricity {
    part: Part,
    /// Whether the part turns with the output, so that its errors are in the wave angle relative
    /// to it (`θn − θout`), or is the fixed one (`θn`).
    turns: bool,
    /// The error in zone 1, m: ef1(t) (fundamental fn) or ec1(t) (fundamental fn − fc).
    pub zone1: FourierSeries,
    /// The error in zone 2, m.
    pub zone2: FourierSeries,
    sums: ZoneSums,
}

impl Eccentricity {
    /// The flexspline's errors from its amplitudes `Ef0..EfN` (m), phases of orders 1..N (rad)
    /// and the zone asymmetry δ (rad), at input frequency `input_hz`.
    pub fn flexspline(amplitudes: &[f64], phases: &[f64], asymmetry: f64, input_hz: f64) -> Self {
        Eccentricity::fixed(Part::Flexspline, amplitudes, phases, asymmetry, input_hz)
    }

    /// The errors of `part` when it is the output, turning at the signed output frequency
    /// `output_hz` (Hz): in the wave angle relative to it, fundamental `fn − f`. The circular
    /// spline with the flexspline fixed ([`Eccentricity::circular_spline`]), or the flexspline
    /// with the circular spline fixed (`f = −fo`).
    pub fn turning(
        part: Part,
        amplitudes: &[f64],
        phases: &[f64],
        asymmetry: f64,
        input_hz: f64,
        output_hz: f64,
    ) -> Self {
        Eccentricity::new(
            part,
            true,
            input_hz - output_hz,
            amplitudes,
            phases,
            asymmetry,
        )
    }

    /// The errors of `part` when it is the fixed one: in the wave angle, fundamental `fn`.
    pub fn fixed(
        part: Part,
        amplitudes: &[f64],
        phases: &[f64],
        asymmetry: f64,
        input_hz: f64,
    ) -> Self {
        Eccentricity::new(part, false, input_hz, amplitudes, phases, asymmetry)
    }

    /// The circular spline's errors from `Ec0..EcN` (m), their phases (rad) and δ (rad), at input
    /// frequency `input_hz` and output frequency `output_hz` (fundamental `fn − fc`).
    pub fn circular_spline(
        amplitudes: &[f64],
        phases: &[f64],
        asymmetry: f64,
        input_hz: f64,
        output_hz: f64,
    ) -> Self {
        Eccentricity::turning(
            Part::CircularSpline,
            amplitudes,
            phases,
            asymmetry,
            input_hz,
            output_hz,
        )
    }

    fn new(
        part: Part,
        turns: bool,
        fundamental: f64,
        amplitudes: &[f64],
        phases: &[f64],
        asymmetry: f64,
    ) -> Self {
        let mean = amplitudes.first().copied().unwrap_or(0.0);
        let orders = amplitudes.get(1..).unwrap_or(&[]);
        let zone1 = FourierSeries::new(fundamental, mean, orders, phases);
        let signed: Vec<f64> = orders
            .iter()
            .enumerate()
            .map(|(i, a)| if i % 2 == 0 { -a } else { *a })
            .collect();
        let shifted: Vec<f64> = (0..orders.len())
            .map(|i| phases.get(i).copied().unwrap_or(0.0) + (i + 1) as f64 * asymmetry)
            .collect();
        let zone2 = FourierSeries::new(fundamental, mean, &signed, &shifted);
        Eccentricity {
            part,
            turns,
            sums: ZoneSums::new(&zone1, &zone2),
            zone1,
            zone2,
        }
    }

    /// The part whose errors these are.
    pub fn part(&self) -> Part {
        self.part
    }

    /// The fundamental angle's `(cos, sin)` among the phases: θn for the flexspline, θn − θc
    /// for the circular spline.
    #[inline(always)]
    fn angle(&self, phases: &Phases) -> (f64, f64) {
        if self.turns {
            phases.relative
        } else {
            phases.input
        }
    }

    fn angle_block<'a>(&self, phases: &'a PhaseBlock) -> (&'a [f64], &'a [f64]) {
        let n = phases.len;
        if self.turns {
            (&phases.relative_cos[..n], &phases.relative_sin[..n])
        } else {
            (&phases.input_cos[..n], &phases.input_sin[..n])
        }
    }

    /// Zone difference and sum with their rates at time `t` (s), from the fundamental angle
    /// evaluated directly.
    pub fn at(&self, t: f64) -> MeshErrors {
        let (s, c) = (TAU * self.zone1.fundamental_hz * t).sin_cos();
        let (difference, difference_rate) = self.sums.difference.value_and_rate(c, s);
        let (sum, sum_rate) = self.sums.sum.value_and_rate(c, s);
        MeshErrors {
            difference,
            difference_rate,
            sum,
            sum_rate,
        }
    }

    /// The origin of the fundamental: `(1, 0)` (fn) or `(1, −1)` (fn − fc).
    fn origin(&self) -> Origin {
        match self.turns {
            true => Origin::new(1, -1),
            _ => Origin::new(1, 0),
        }
    }
}

impl Source for Eccentricity {
    fn name(&self) -> &'static str {
        match self.part {
            Part::CircularSpline => "circular spline installation error",
            _ => "flexspline installation error",
        }
    }

    fn slots(&self) -> &'static [Slot] {
        &[Slot::ErrorDifference, Slot::ErrorSum]
    }

    #[inline]
    fn add_at(&self, phases: &Phases, parts: Parts, state: &mut ExcitationState) {
        let (c, s) = self.angle(phases);
        let e = &mut state.errors;
        if parts.translation {
            let (v, r) = self.sums.difference.value_and_rate(c, s);
            e.difference += v;
            e.difference_rate += r;
        }
        if parts.torsion {
            let (v, r) = self.sums.sum.value_and_rate(c, s);
            e.sum += v;
            e.sum_rate += r;
        }
    }

    fn add_on(&self, phases: &PhaseBlock, parts: Parts, block: &mut StateBlock) {
        let n = block.len;
        let (c, s) = self.angle_block(phases);
        if parts.translation {
            self.sums.difference.add_on(
                c,
                s,
                &mut block.error_difference[..n],
                &mut block.error_difference_rate[..n],
            );
        }
        if parts.torsion {
            self.sums.sum.add_on(
                c,
                s,
                &mut block.error_sum[..n],
                &mut block.error_sum_rate[..n],
            );
        }
    }

    fn lines(&self, slot: Slot, tolerance_hz: f64) -> Option<LineSpectrum> {
        let sign = match slot {
            Slot::ErrorDifference => -1.0,
            Slot::ErrorSum => 1.0,
            _ => return None,
        };
        let origin = self.origin();
        Some(LineSpectrum::from_series(&self.zone1, origin).sum(
            &LineSpectrum::from_series(&self.zone2, origin).scaled(Complex::new(sign, 0.0)),
            tolerance_hz,
        ))
    }

    fn mean(&self, slot: Slot) -> f64 {
        match slot {
            Slot::ErrorDifference => self.sums.difference.mean,
            Slot::ErrorSum => self.sums.sum.mean,
            _ => 0.0,
        }
    }

    fn highest_hz(&self, slot: Slot) -> f64 {
        match slot {
            Slot::ErrorDifference | Slot::ErrorSum => self.zone1.max_frequency(),
            _ => 0.0,
        }
    }
}

/// A cosine series (value and rate) split by the parity of its orders: the odd orders are
/// reached by stepping `z, z³, z⁵, …` and the even ones `z², z⁴, …`, both by `z²`, and a parity
/// whose coefficients are all zero is skipped.
///
/// The zone differences and sums of the installation errors are such series: for a
/// centrosymmetric error (δ = 0) `efc1 − efc2` holds odd orders only and `efc1 + efc2` even ones
/// (docs/model.md §4), so each costs half a full series, and the vanishing parity is exactly zero
/// (its coefficients `c1 ∓ c2` cancel to the bit), which keeps the decoupling of docs/model.md §5 exact.
#[derive(Debug, Clone, PartialEq)]
struct ParitySeries {
    omega: f64,
    mean: f64,
    /// Orders 1, 3, 5, …: `[a cos φ, a sin φ, m a cos φ, m a sin φ]`, trailing zeros dropped.
    odd: Vec<[f64; 4]>,
    /// Orders 2, 4, 6, …, likewise.
    even: Vec<[f64; 4]>,
}

impl ParitySeries {
    /// From the cosine and sine coefficients `a_m cos φ_m`, `a_m sin φ_m` of orders 1..=M.
    fn new(fundamental_hz: f64, mean: f64, cos: &[f64], sin: &[f64]) -> Self {
        let parity = |first: usize| {
            let mut v: Vec<[f64; 4]> = (first..cos.len())
                .step_by(2)
                .map(|i| {
                    let m = (i + 1) as f64;
                    [cos[i], sin[i], m * cos[i], m * sin[i]]
                })
                .collect();
            while v.last().is_some_and(|k| k[0] == 0.0 && k[1] == 0.0) {
                v.pop();
            }
            v
        };
        ParitySeries {
            omega: TAU * fundamental_hz,
            mean,
            odd: parity(0),
            even: parity(1),
        }
    }

    /// Value and rate when the fundamental angle has cosine/sine `(c1, s1)`.
    #[inline(always)]
    fn value_and_rate(&self, c1: f64, s1: f64) -> (f64, f64) {
        let w = (c1 * c1 - s1 * s1, 2.0 * s1 * c1);
        let (mut value, mut rate) = (self.mean, 0.0);
        for (terms, start) in [(&self.odd, (c1, s1)), (&self.even, w)] {
            let (mut c, mut s) = start;
            for k in terms {
                value += k[0] * c - k[1] * s;
                rate -= k[2] * s + k[3] * c;
                (c, s) = (c * w.0 - s * w.1, s * w.0 + c * w.1);
            }
        }
        (value, rate * self.omega)
    }

    /// Adds value and rate at the instants with fundamental angles `(c[p], s[p])` to
    /// `value[p]`, `rate[p]` (the mean included): [`ParitySeries::value_and_rate`] for many
    /// instants, terms outside, instants inside, so the instants vectorise.
    fn add_on(&self, c: &[f64], s: &[f64], value: &mut [f64], rate: &mut [f64]) {
        let n = c.len();
        let (mut wc, mut ws) = ([0.0; BLOCK], [0.0; BLOCK]);
        let mut r = [0.0; BLOCK];
        for p in 0..n {
            (wc[p], ws[p]) = (c[p] * c[p] - s[p] * s[p], 2.0 * s[p] * c[p]);
            value[p] += self.mean;
        }
        for (terms, odd) in [(&self.odd, true), (&self.even, false)] {
            if terms.is_empty() {
                continue;
            }
            let (mut zc, mut zs) = ([0.0; BLOCK], [0.0; BLOCK]);
            if odd {
                zc[..n].copy_from_slice(c);
                zs[..n].copy_from_slice(s);
            } else {
                zc[..n].copy_from_slice(&wc[..n]);
                zs[..n].copy_from_slice(&ws[..n]);
            }
            for k in terms {
                for p in 0..n {
                    value[p] += k[0] * zc[p] - k[1] * zs[p];
                    r[p] -= k[2] * zs[p] + k[3] * zc[p];
                    (zc[p], zs[p]) = (zc[p] * wc[p] - zs[p] * ws[p], zs[p] * wc[p] + zc[p] * ws[p]);
                }
            }
        }
        for p in 0..n {
            rate[p] += r[p] * self.omega;
        }
    }
}

/// The difference and sum of one part's two zone series.
#[derive(Debug, Clone, PartialEq)]
struct ZoneSums {
    difference: ParitySeries,
    sum: ParitySeries,
}

impl ZoneSums {
    fn new(zone1: &FourierSeries, zone2: &FourierSeries) -> Self {
        let (c1, s1) = zone1.coefficients();
        let (c2, s2) = zone2.coefficients();
        let combine = |a: &[f64], b: &[f64], sign: f64| -> Vec<f64> {
            a.iter().zip(b).map(|(x, y)| x + sign * y).collect()
        };
        let f = zone1.fundamental_hz;
        ZoneSums {
            difference: ParitySeries::new(
                f,
                zone1.mean - zone2.mean,
                &combine(c1, c2, -1.0),
                &combine(s1, s2, -1.0),
            ),
            sum: ParitySeries::new(
                f,
                zone1.mean + zone2.mean,
                &combine(c1, c2, 1.0),
                &combine(s1, s2, 1.0),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::Preset;
    use approx::assert_relative_eq;

    #[test]
    fn error_difference_has_odd_orders_and_sum_even_orders() {
        // Project efc1 − efc2 and efc1 + efc2 on each harmonic of fn over one period (the flexspline's).
        let c = Preset::Exp1.config();
        let ie = &c.installation_error;
        let e = Eccentricity::flexspline(&ie.flexspline, &ie.flexspline_phase, ie.asymmetry, 50.0);
        let n = 512;
        for order in 0..=12usize {
            let (mut dc, mut ds, mut sc, mut ss) = (0.0, 0.0, 0.0, 0.0);
            for i in 0..n {
                let t = i as f64 / (n as f64 * 50.0);
                let th = TAU * order as f64 * i as f64 / n as f64;
                let m = e.at(t);
                dc += m.difference * th.cos();
                ds += m.difference * th.sin();
                sc += m.sum * th.cos();
                ss += m.sum * th.sin();
            }
            let (d, s) = (dc.hypot(ds) / n as f64, sc.hypot(ss) / n as f64);
            let expected = c
                .installation_error
                .flexspline
                .get(order)
                .copied()
                .unwrap_or(0.0);
            let expected = if order == 0 { 2.0 * expected } else { expected };
            if order % 2 == 1 {
                assert_relative_eq!(d, expected, max_relative = 1e-9);
                // Rounding floor of a 512-point projection of a 2e-4 m signal: ~1e-20 m.
                assert!(s < 1e-18, "sum at odd order {order}: {s}");
            } else {
                assert!(d < 1e-18, "difference at even order {order}: {d}");
                assert_relative_eq!(s, expected, max_relative = 1e-9, epsilon = 1e-20);
            }
        }
    }

    #[test]
    fn parity_split_sums_match_the_zone_series() {
        // Difference and sum of the zones by the parity-split recurrence, against the zones' own
        // FourierSeries; with δ ≠ 0 both parities are present, with δ = 0 one is dropped.
        for delta in [0.4, 0.0] {
            let mut c = Preset::Exp1.config();
            c.installation_error.flexspline_phase = (0..10).map(|i| 0.3 * i as f64).collect();
            c.installation_error.asymmetry = delta;
            let ie = &c.installation_error;
            let e = Eccentricity::flexspline(&ie.flexspline, &ie.flexspline_phase, delta, 50.0);
            let (d, s) = (&e.sums.difference, &e.sums.sum);
            if delta == 0.0 {
                assert!(
                    d.even.is_empty() && s.odd.is_empty(),
                    "a vanishing parity is skipped"
                );
                assert_eq!((d.odd.len(), s.even.len()), (5, 5));
            }
            for i in 0..40 {
                let t = 0.00731 * i as f64;
                let (z1, r1) = e.zone1.value_and_rate(t);
                let (z2, r2) = e.zone2.value_and_rate(t);
                let (sn, cn) = (TAU * 50.0 * t).sin_cos();
                let (dv, dr) = d.value_and_rate(cn, sn);
                let (sv, sr) = s.value_and_rate(cn, sn);
                assert!(
                    (dv - (z1 - z2)).abs() < 1e-18 && (sv - (z1 + z2)).abs() < 1e-18,
                    "t = {t}"
                );
                assert!(
                    (dr - (r1 - r2)).abs() < 1e-14 && (sr - (r1 + r2)).abs() < 1e-14,
                    "t = {t}"
                );
            }
        }
    }

    #[test]
    fn zone_two_is_zone_one_delayed_by_pi_plus_delta() {
        let mut c = Preset::Exp1.config();
        c.installation_error.asymmetry = 0.3;
        c.installation_error.flexspline_phase = (0..10).map(|i| 0.1 * i as f64).collect();
        let ie = &c.installation_error;
        let f = Eccentricity::flexspline(&ie.flexspline, &ie.flexspline_phase, 0.3, 50.0);
        let cs = Eccentricity::circular_spline(
            &ie.circular_spline,
            &ie.circular_spline_phase,
            0.3,
            50.0,
            0.495,
        );
        for i in 0..20 {
            let t = 0.0123 * i as f64;
            let lag_f = (std::f64::consts::PI + 0.3) / (TAU * 50.0);
            let lag_c = (std::f64::consts::PI + 0.3) / (TAU * (50.0 - 0.495));
            assert_relative_eq!(f.zone2.value(t), f.zone1.value(t + lag_f), epsilon = 1e-18);
            assert_relative_eq!(
                cs.zone2.value(t),
                cs.zone1.value(t + lag_c),
                epsilon = 1e-18
            );
        }
    }
}
