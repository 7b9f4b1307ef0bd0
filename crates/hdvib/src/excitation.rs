//! The model's excitations as functions of time (MODEL.md §2-§5):
//! the mesh stiffness kfc(t) (Eq. 8), the installation errors efc1(t), efc2(t) (Eq. 17-26), the
//! roller stiffnesses kwfx, kwfy, kwfτ (Eq. 16), and the loads Tout(t), Tin.
//!
//! Each is a [`FourierSeries`]; [`Excitation::at`] evaluates all of them at one instant from three
//! `sin_cos` calls (angles of fn, fc and fn − fc) and returns an [`ExcitationState`].

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::parameters::{Config, LoadKind, StiffnessSeries};
use crate::series::FourierSeries;

/// kfc(t) = kfc · (s0 + Σm sm cos(2π m fc t + ψm)) (paper Eq. 8 with Sec. 5.1's printed series).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshStiffness {
    /// The series in N/m, fundamental fc.
    pub series: FourierSeries,
}

impl MeshStiffness {
    /// From the reference stiffness `kfc` (N/m), the relative `series` `[s0, s1, ...]` and the
    /// phases of orders 1.. (rad), at output frequency `output_hz`.
    pub fn new(stiffness: f64, series: &[f64], phases: &[f64], output_hz: f64) -> Self {
        let amplitudes: Vec<f64> = series.iter().skip(1).map(|s| s * stiffness).collect();
        let mean = series.first().copied().unwrap_or(1.0) * stiffness;
        MeshStiffness {
            series: FourierSeries::new(output_hz, mean, &amplitudes, phases),
        }
    }

    /// kfc(t), N/m.
    pub fn at(&self, t: f64) -> f64 {
        self.series.value(t)
    }

    /// Time average of kfc(t), N/m.
    pub fn mean(&self) -> f64 {
        self.series.mean
    }
}

/// The installation errors of both meshing zones (MODEL.md §4, paper Eq. 17-26).
///
/// Zone 1: `efc1 = ef1 + ec1`, `ef1 = Ef0 + Σ Efn cos(2π n fn t + ϕfn)`,
/// `ec1 = Ec0 + Σ Ecn cos(2π n (fn − fc) t + ϕcn)`. Zone 2 lags zone 1 by `π + δ` of the wave:
/// each order n gains the factor `(−1)ⁿ` and the phase `n δ` (δ = `asymmetry`, 0 by default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InstallationErrors {
    /// ef1(t), m, fundamental fn.
    pub flexspline_zone1: FourierSeries,
    /// ef2(t), m, fundamental fn.
    pub flexspline_zone2: FourierSeries,
    /// ec1(t), m, fundamental fn − fc.
    pub circular_spline_zone1: FourierSeries,
    /// ec2(t), m, fundamental fn − fc.
    pub circular_spline_zone2: FourierSeries,
    flexspline_sums: ZoneSums,
    circular_spline_sums: ZoneSums,
}

/// The difference and sum of the two zones' series of one part, fused so that one pass of the
/// harmonic recurrence gives both (zone 1 − zone 2 and zone 1 + zone 2, values and rates).
///
/// The coefficients are formed as `c1 ± c2`, so a centrosymmetric error with only odd (even)
/// orders gives an exactly zero sum (difference): the decoupling of MODEL.md §5 holds to the bit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct ZoneSums {
    omega: f64,
    sum_mean: f64,
    diff_mean: f64,
    /// Per order: [diff cos, diff sin, sum cos, sum sin].
    coefficients: Vec<[f64; 4]>,
}

impl ZoneSums {
    fn new(zone1: &FourierSeries, zone2: &FourierSeries) -> Self {
        let (c1, s1) = zone1.coefficients();
        let (c2, s2) = zone2.coefficients();
        ZoneSums {
            omega: TAU * zone1.fundamental_hz,
            sum_mean: zone1.mean + zone2.mean,
            diff_mean: zone1.mean - zone2.mean,
            coefficients: (0..c1.len())
                .map(|m| [c1[m] - c2[m], s1[m] - s2[m], c1[m] + c2[m], s1[m] + s2[m]])
                .collect(),
        }
    }

    /// [`ZoneSums::at_angle`] of two series at once, interleaved so that their recurrences run
    /// in parallel in the processor (the serial chain of complex products is the cost).
    #[inline(always)]
    fn at_angles(series: [&ZoneSums; 2], angles: [(f64, f64); 2]) -> [[f64; 4]; 2] {
        let [a, b] = series;
        let common = a.coefficients.len().min(b.coefficients.len());
        let ([ca, sa], [cb, sb]) = ([angles[0].0, angles[0].1], [angles[1].0, angles[1].1]);
        let (mut za, mut zb) = ((ca, sa), (cb, sb));
        let mut ra = [a.diff_mean, 0.0, a.sum_mean, 0.0];
        let mut rb = [b.diff_mean, 0.0, b.sum_mean, 0.0];
        let mut m = 1.0;
        for (ka, kb) in a.coefficients[..common]
            .iter()
            .zip(&b.coefficients[..common])
        {
            ra[0] += ka[0] * za.0 - ka[1] * za.1;
            ra[2] += ka[2] * za.0 - ka[3] * za.1;
            ra[1] -= m * (ka[0] * za.1 + ka[1] * za.0);
            ra[3] -= m * (ka[2] * za.1 + ka[3] * za.0);
            rb[0] += kb[0] * zb.0 - kb[1] * zb.1;
            rb[2] += kb[2] * zb.0 - kb[3] * zb.1;
            rb[1] -= m * (kb[0] * zb.1 + kb[1] * zb.0);
            rb[3] -= m * (kb[2] * zb.1 + kb[3] * zb.0);
            za = (za.0 * ca - za.1 * sa, za.1 * ca + za.0 * sa);
            zb = (zb.0 * cb - zb.1 * sb, zb.1 * cb + zb.0 * sb);
            m += 1.0;
        }
        // The longer series' remaining orders, from where the loop stopped.
        for (r, z, c1, s1, k) in [
            (&mut ra, za, ca, sa, &a.coefficients[common..]),
            (&mut rb, zb, cb, sb, &b.coefficients[common..]),
        ] {
            let (mut cm, mut sm) = z;
            let mut mm = m;
            for k in k {
                r[0] += k[0] * cm - k[1] * sm;
                r[2] += k[2] * cm - k[3] * sm;
                r[1] -= mm * (k[0] * sm + k[1] * cm);
                r[3] -= mm * (k[2] * sm + k[3] * cm);
                (cm, sm) = (cm * c1 - sm * s1, sm * c1 + cm * s1);
                mm += 1.0;
            }
        }
        ra[1] *= a.omega;
        ra[3] *= a.omega;
        rb[1] *= b.omega;
        rb[3] *= b.omega;
        [ra, rb]
    }

    /// `(diff, diff_rate, sum, sum_rate)` when the fundamental angle has cosine/sine `(c1, s1)`.
    #[cfg(test)]
    fn at_angle(&self, c1: f64, s1: f64) -> [f64; 4] {
        let (mut cm, mut sm) = (c1, s1);
        let (mut d, mut dr, mut s, mut sr) = (self.diff_mean, 0.0, self.sum_mean, 0.0);
        let mut m = 1.0;
        for k in &self.coefficients {
            d += k[0] * cm - k[1] * sm;
            s += k[2] * cm - k[3] * sm;
            dr -= m * (k[0] * sm + k[1] * cm);
            sr -= m * (k[2] * sm + k[3] * cm);
            (cm, sm) = (cm * c1 - sm * s1, sm * c1 + cm * s1);
            m += 1.0;
        }
        [d, dr * self.omega, s, sr * self.omega]
    }
}

/// The two projected errors and their rates at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeshErrors {
    /// `efc1 − efc2`, m: odd orders only (drives translation).
    pub difference: f64,
    /// Its time derivative, m/s.
    pub difference_rate: f64,
    /// `efc1 + efc2`, m: mean and even orders only (drives torsion).
    pub sum: f64,
    /// Its time derivative, m/s.
    pub sum_rate: f64,
}

fn zone_pair(
    fundamental: f64,
    amplitudes: &[f64],
    phases: &[f64],
    asymmetry: f64,
) -> (FourierSeries, FourierSeries) {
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
    (zone1, zone2)
}

impl InstallationErrors {
    /// From the config's amplitudes (orders 0..N), phases (orders 1..N) and asymmetry δ, at input
    /// frequency `input_hz` and output frequency `output_hz`.
    pub fn new(
        config: &crate::parameters::InstallationError,
        input_hz: f64,
        output_hz: f64,
    ) -> Self {
        let (f1, f2) = zone_pair(
            input_hz,
            &config.flexspline,
            &config.flexspline_phase,
            config.asymmetry,
        );
        let (c1, c2) = zone_pair(
            input_hz - output_hz,
            &config.circular_spline,
            &config.circular_spline_phase,
            config.asymmetry,
        );
        InstallationErrors {
            flexspline_sums: ZoneSums::new(&f1, &f2),
            circular_spline_sums: ZoneSums::new(&c1, &c2),
            flexspline_zone1: f1,
            flexspline_zone2: f2,
            circular_spline_zone1: c1,
            circular_spline_zone2: c2,
        }
    }

    /// The errors when the angle `2π fn t` has cosine/sine `(cn, sn)` and `2π (fn − fc) t` has
    /// `(cd, sd)`.
    #[inline]
    pub fn at_angles(&self, (cn, sn): (f64, f64), (cd, sd): (f64, f64)) -> MeshErrors {
        // efc1 ∓ efc2 = (ef1 ∓ ef2) + (ec1 ∓ ec2)
        let [f, c] = ZoneSums::at_angles(
            [&self.flexspline_sums, &self.circular_spline_sums],
            [(cn, sn), (cd, sd)],
        );
        MeshErrors {
            difference: f[0] + c[0],
            difference_rate: f[1] + c[1],
            sum: f[2] + c[2],
            sum_rate: f[3] + c[3],
        }
    }

    /// The errors at time `t` (s).
    pub fn at(&self, t: f64) -> MeshErrors {
        let n = (TAU * self.flexspline_zone1.fundamental_hz * t).sin_cos();
        let d = (TAU * self.circular_spline_zone1.fundamental_hz * t).sin_cos();
        self.at_angles((n.1, n.0), (d.1, d.0))
    }
}

/// The roller stiffnesses kwfx, kwfy, kwfτ (paper Eq. 16), each with fundamental 2 fn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RollerStiffness {
    /// kwfx(t), N/m.
    pub x: FourierSeries,
    /// kwfy(t), N/m.
    pub y: FourierSeries,
    /// kwfτ(t), N/m (acts at rwf).
    pub tau: FourierSeries,
}

impl RollerStiffness {
    /// From the config's series at input frequency `input_hz`.
    pub fn new(
        x: &StiffnessSeries,
        y: &StiffnessSeries,
        tau: &StiffnessSeries,
        input_hz: f64,
    ) -> Self {
        let series = |s: &StiffnessSeries| {
            FourierSeries::new(2.0 * input_hz, s.mean, &s.even_orders, &s.phases)
        };
        RollerStiffness {
            x: series(x),
            y: series(y),
            tau: series(tau),
        }
    }

    /// `[kwfx, kwfy, kwfτ]` when `2π·2fn·t` has cosine/sine `(c2, s2)`.
    #[inline]
    pub fn at_angle(&self, c2: f64, s2: f64) -> [f64; 3] {
        [
            self.x.value_at_angle(c2, s2),
            self.y.value_at_angle(c2, s2),
            self.tau.value_at_angle(c2, s2),
        ]
    }

    /// `[kwfx, kwfy, kwfτ]` at time `t`, N/m.
    pub fn at(&self, t: f64) -> [f64; 3] {
        let (s, c) = (TAU * self.x.fundamental_hz * t).sin_cos();
        self.at_angle(c, s)
    }
}

/// The output torque Tout(t) (MODEL.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OutputLoad {
    /// Shape of the load.
    pub kind: LoadKind,
    /// Amplitude T, N·m.
    pub torque: f64,
}

impl OutputLoad {
    /// Tout when the angle `2π fc t` has cosine `cos_output`.
    #[inline]
    pub fn at_angle(&self, cos_output: f64) -> f64 {
        match self.kind {
            LoadKind::Cyclic => self.torque * cos_output,
            LoadKind::Constant => self.torque,
            LoadKind::None => 0.0,
        }
    }
}

/// All excitations evaluated at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExcitationState {
    /// cos ψ, ψ = 2π fn t − αfc: direction of the mesh force (MODEL.md §5).
    pub cos_psi: f64,
    /// sin ψ.
    pub sin_psi: f64,
    /// kfc(t), N/m.
    pub mesh_stiffness: f64,
    /// The installation errors and their rates.
    pub errors: MeshErrors,
    /// `[kwfx, kwfy, kwfτ]`, N/m.
    pub roller_stiffness: [f64; 3],
    /// Tout(t), N·m.
    pub output_torque: f64,
    /// Tin, N·m.
    pub input_torque: f64,
}

/// Every time-dependent input of the dynamic model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Excitation {
    /// Input frequency fn, Hz.
    pub input_hz: f64,
    /// Output frequency fc, Hz.
    pub output_hz: f64,
    /// Mesh spring angle αfc, rad.
    pub mesh_angle: f64,
    /// kfc(t).
    pub mesh_stiffness: MeshStiffness,
    /// efc1(t), efc2(t).
    pub errors: InstallationErrors,
    /// kwfx, kwfy, kwfτ.
    pub rollers: RollerStiffness,
    /// Tout(t).
    pub load: OutputLoad,
    /// Tin, N·m.
    pub input_torque: f64,
    cos_alpha: f64,
    sin_alpha: f64,
}

impl Excitation {
    /// The excitations of a config (assumed valid).
    pub fn from_config(config: &Config) -> Self {
        let k = config.kinematics();
        let (fin, fout) = (k.input_hz, k.output_hz);
        let m = &config.mesh;
        let r = &config.rollers;
        Excitation {
            input_hz: fin,
            output_hz: fout,
            mesh_angle: m.angle,
            mesh_stiffness: MeshStiffness::new(m.stiffness, &m.series, &m.series_phase, fout),
            errors: InstallationErrors::new(&config.installation_error, fin, fout),
            rollers: RollerStiffness::new(&r.x, &r.y, &r.tau, fin),
            load: OutputLoad {
                kind: config.operation.load,
                torque: config.operation.load_torque,
            },
            input_torque: config.operation.input_torque,
            cos_alpha: m.angle.cos(),
            sin_alpha: m.angle.sin(),
        }
    }

    /// All excitations at time `t` (s).
    #[inline]
    pub fn at(&self, t: f64) -> ExcitationState {
        let (sn, cn) = (TAU * self.input_hz * t).sin_cos();
        let (so, co) = (TAU * self.output_hz * t).sin_cos();
        // θn − θc by the subtraction formulas (saves a third sin_cos).
        let (cd, sd) = (cn * co + sn * so, sn * co - cn * so);
        // ψ = θn − αfc
        let cos_psi = cn * self.cos_alpha + sn * self.sin_alpha;
        let sin_psi = sn * self.cos_alpha - cn * self.sin_alpha;
        // 2θn for the roller series (fundamental 2fn)
        let (c2, s2) = (cn * cn - sn * sn, 2.0 * sn * cn);
        ExcitationState {
            cos_psi,
            sin_psi,
            mesh_stiffness: self.mesh_stiffness.series.value_at_angle(co, so),
            errors: self.errors.at_angles((cn, sn), (cd, sd)),
            roller_stiffness: self.rollers.at_angle(c2, s2),
            output_torque: self.load.at_angle(co),
            input_torque: self.input_torque,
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
        // Project efc1 − efc2 and efc1 + efc2 on each harmonic of fn over one period (CS errors off).
        let mut c = Preset::Exp1.config();
        c.installation_error.circular_spline = vec![0.0; 11];
        let e = Excitation::from_config(&c);
        let n = 512;
        for order in 0..=12usize {
            let (mut dc, mut ds, mut sc, mut ss) = (0.0, 0.0, 0.0, 0.0);
            for i in 0..n {
                let t = i as f64 / (n as f64 * e.input_hz);
                let th = TAU * order as f64 * i as f64 / n as f64;
                let m = e.errors.at(t);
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
    fn interleaved_evaluation_equals_one_at_a_time() {
        let mut c = Preset::Exp1.config();
        c.installation_error.circular_spline.truncate(4);
        c.installation_error.circular_spline_phase.truncate(3);
        c.installation_error.flexspline_phase = (0..10).map(|i| 0.3 * i as f64).collect();
        let e = InstallationErrors::new(&c.installation_error, 50.0, 0.495);
        for (a, b) in [(0.3f64, 1.1f64), (2.0, -0.4)] {
            let angles = [(a.cos(), a.sin()), (b.cos(), b.sin())];
            let pair = [&e.flexspline_sums, &e.circular_spline_sums];
            let [f, g] = ZoneSums::at_angles(pair, angles);
            assert_eq!(f, e.flexspline_sums.at_angle(angles[0].0, angles[0].1));
            assert_eq!(g, e.circular_spline_sums.at_angle(angles[1].0, angles[1].1));
            let [g2, f2] = ZoneSums::at_angles([pair[1], pair[0]], [angles[1], angles[0]]);
            assert_eq!((f, g), (f2, g2));
        }
    }

    #[test]
    fn zone_two_is_zone_one_delayed_by_pi_plus_delta() {
        let mut c = Preset::Exp1.config();
        c.installation_error.asymmetry = 0.3;
        c.installation_error.flexspline_phase = (0..10).map(|i| 0.1 * i as f64).collect();
        let e = InstallationErrors::new(&c.installation_error, 50.0, 0.495);
        for i in 0..20 {
            let t = 0.0123 * i as f64;
            let lag_f = (std::f64::consts::PI + 0.3) / (TAU * 50.0);
            let lag_c = (std::f64::consts::PI + 0.3) / (TAU * (50.0 - 0.495));
            assert_relative_eq!(
                e.flexspline_zone2.value(t),
                e.flexspline_zone1.value(t + lag_f),
                epsilon = 1e-18
            );
            assert_relative_eq!(
                e.circular_spline_zone2.value(t),
                e.circular_spline_zone1.value(t + lag_c),
                epsilon = 1e-18
            );
        }
    }

    #[test]
    fn mesh_stiffness_is_the_printed_series() {
        let c = Preset::Exp1.config();
        let e = Excitation::from_config(&c);
        let fc = e.output_hz;
        for i in 0..30 {
            let t = 0.037 * i as f64;
            let w = TAU * fc * t;
            let k = 241_890.0;
            let printed = k / 2.0
                + k / 4.0 * w.cos()
                + k / 8.0 * (2.0 * w).cos()
                + k / 16.0 * (3.0 * w).cos()
                + k / 32.0 * (4.0 * w).cos();
            assert_relative_eq!(e.mesh_stiffness.at(t), printed, max_relative = 1e-12);
            assert_relative_eq!(e.at(t).mesh_stiffness, printed, max_relative = 1e-12);
            assert_relative_eq!(e.at(t).output_torque, 80.0 * w.cos(), epsilon = 1e-10);
        }
    }

    #[test]
    fn roller_series_default_matches_model_md() {
        let e = Excitation::from_config(&Preset::Exp1.config());
        for i in 0..30 {
            let t = 0.0011 * i as f64;
            let w2 = 2.0 * TAU * 50.0 * t;
            let [kx, ky, kt] = e.at(t).roller_stiffness;
            assert_relative_eq!(kx, 5.004e7 - 2.903e7 * w2.cos(), max_relative = 1e-12);
            assert_relative_eq!(ky, 5.004e7 + 2.903e7 * w2.cos(), max_relative = 1e-12);
            assert_relative_eq!(kt, 1.438e5);
            let (cp, sp) = (e.at(t).cos_psi, e.at(t).sin_psi);
            let psi = TAU * 50.0 * t - 0.025;
            assert_relative_eq!(cp, psi.cos(), epsilon = 1e-13);
            assert_relative_eq!(sp, psi.sin(), epsilon = 1e-13);
        }
    }
}
