//! The model's excitations as functions of time (MODEL.md §2-§5):
//! the mesh stiffness kfc(t) (Eq. 8), the installation errors efc1(t), efc2(t) (Eq. 17-26), the
//! roller stiffnesses kwfx, kwfy, kwfτ (Eq. 16), and the loads Tout(t), Tin.
//!
//! Each is a [`FourierSeries`]; [`Excitation::at`] evaluates all of them at one instant from two
//! `sin_cos` calls (the angles of fn and fc; fn − fc follows by the subtraction formulas) and
//! returns an [`ExcitationState`]. [`Excitation::on_grid`] does the same for a uniform grid of
//! instants, faster (the integrators' path).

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

/// A cosine series (value and rate) split by the parity of its orders: the odd orders are
/// reached by stepping `z, z³, z⁵, …` and the even ones `z², z⁴, …`, both by `z²`, and a parity
/// whose coefficients are all zero is skipped.
///
/// The zone differences and sums of the installation errors are such series: for a
/// centrosymmetric error (δ = 0) `efc1 − efc2` holds odd orders only and `efc1 + efc2` even ones
/// (MODEL.md §4), so each costs half a full series, and the vanishing parity is exactly zero
/// (its coefficients `c1 ∓ c2` cancel to the bit), which keeps the decoupling of MODEL.md §5 exact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
        let (mut wc, mut ws) = ([0.0; GRID_BLOCK], [0.0; GRID_BLOCK]);
        let mut r = [0.0; GRID_BLOCK];
        for p in 0..n {
            (wc[p], ws[p]) = (c[p] * c[p] - s[p] * s[p], 2.0 * s[p] * c[p]);
            value[p] += self.mean;
        }
        for (terms, odd) in [(&self.odd, true), (&self.even, false)] {
            if terms.is_empty() {
                continue;
            }
            let (mut zc, mut zs) = ([0.0; GRID_BLOCK], [0.0; GRID_BLOCK]);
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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

/// Which parts of the model an evaluation of the excitations serves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Parts {
    /// Translation: needs ψ, kfc, efc1 − efc2 and its rate, kwfx, kwfy.
    pub translation: bool,
    /// Torsion: needs kfc, efc1 + efc2 and its rate, kwfτ, the loads.
    pub torsion: bool,
}

impl Parts {
    /// Both parts.
    pub const ALL: Parts = Parts {
        translation: true,
        torsion: true,
    };
    /// Translation only.
    pub const TRANSLATION: Parts = Parts {
        translation: true,
        torsion: false,
    };
    /// Torsion only.
    pub const TORSION: Parts = Parts {
        translation: false,
        torsion: true,
    };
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
        self.parts_at_angles((cn, sn), (cd, sd), Parts::ALL)
    }

    /// As [`InstallationErrors::at_angles`], computing only what `parts` needs (the rest is 0).
    #[inline(always)]
    pub fn parts_at_angles(
        &self,
        (cn, sn): (f64, f64),
        (cd, sd): (f64, f64),
        parts: Parts,
    ) -> MeshErrors {
        let mut e = MeshErrors::default();
        let (f, c) = (&self.flexspline_sums, &self.circular_spline_sums);
        if parts.translation {
            let (fv, fr) = f.difference.value_and_rate(cn, sn);
            let (cv, cr) = c.difference.value_and_rate(cd, sd);
            (e.difference, e.difference_rate) = (fv + cv, fr + cr);
        }
        if parts.torsion {
            let (fv, fr) = f.sum.value_and_rate(cn, sn);
            let (cv, cr) = c.sum.value_and_rate(cd, sd);
            (e.sum, e.sum_rate) = (fv + cv, fr + cr);
        }
        e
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

/// Instants evaluated together by [`Excitation::on_grid`].
const GRID_BLOCK: usize = 32;

/// Cosines and sines of the angles of fn, fc, fn − fc and 2fn at a block of instants.
struct Angles {
    cn: [f64; GRID_BLOCK],
    sn: [f64; GRID_BLOCK],
    co: [f64; GRID_BLOCK],
    so: [f64; GRID_BLOCK],
    cd: [f64; GRID_BLOCK],
    sd: [f64; GRID_BLOCK],
    c2: [f64; GRID_BLOCK],
    s2: [f64; GRID_BLOCK],
}

impl Default for Angles {
    fn default() -> Self {
        let z = [0.0; GRID_BLOCK];
        Angles {
            cn: z,
            sn: z,
            co: z,
            so: z,
            cd: z,
            sd: z,
            c2: z,
            s2: z,
        }
    }
}

impl Angles {
    /// Instant `p` has angle `(cn, sn)` of fn and `(co, so)` of fc; the others follow
    /// (θn − θc by the subtraction formulas, 2θn by the double-angle ones).
    #[inline(always)]
    fn set(&mut self, p: usize, (cn, sn): (f64, f64), (co, so): (f64, f64)) {
        (self.cn[p], self.sn[p], self.co[p], self.so[p]) = (cn, sn, co, so);
        (self.cd[p], self.sd[p]) = (cn * co + sn * so, sn * co - cn * so);
        (self.c2[p], self.s2[p]) = (cn * cn - sn * sn, 2.0 * sn * cn);
    }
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
        self.parts_at(t, Parts::ALL)
    }

    /// As [`Excitation::at`], computing only the errors that `parts` needs (the others are 0).
    #[inline]
    pub fn parts_at(&self, t: f64, parts: Parts) -> ExcitationState {
        let (sn, cn) = (TAU * self.input_hz * t).sin_cos();
        let (so, co) = (TAU * self.output_hz * t).sin_cos();
        self.at_angles((cn, sn), (co, so), parts)
    }

    /// Writes into `out[j]` the excitations at `t0 + j·dt` for the model `parts` (the errors the
    /// others need are left 0), equal to [`Excitation::parts_at`] to rounding.
    ///
    /// The fast path of the RK4 driver, which asks once per output sample for the 25 half-step
    /// instants of 12 substeps: the angles of fn and fc are evaluated exactly at the start of each
    /// block of 32 instants and advanced by rotation (one complex product instead of a `sin_cos`;
    /// the error grows like `j·ε`), and each series is evaluated for all instants of a block at
    /// once, so the work vectorises across time.
    pub fn on_grid(&self, t0: f64, dt: f64, parts: Parts, out: &mut [ExcitationState]) {
        let unit = |f: f64, t: f64| {
            let (s, c) = (TAU * f * t).sin_cos();
            (c, s)
        };
        let rotate = |(c, s): (f64, f64), (rc, rs): (f64, f64)| (c * rc - s * rs, s * rc + c * rs);
        let (rn, ro) = (unit(self.input_hz, dt), unit(self.output_hz, dt));
        for (b, block) in out.chunks_mut(GRID_BLOCK).enumerate() {
            // The angles of the block's instants, rotated from an exact anchor.
            let tb = t0 + (b * GRID_BLOCK) as f64 * dt;
            let (mut n, mut o) = (unit(self.input_hz, tb), unit(self.output_hz, tb));
            let mut angles = Angles::default();
            for p in 0..block.len() {
                angles.set(p, n, o);
                n = rotate(n, rn);
                o = rotate(o, ro);
            }
            self.fill_block(&angles, parts, block);
        }
    }

    /// The excitations at the instants of `angles` (one per element of `out`), each series
    /// evaluated for all instants at once so the work vectorises across time.
    fn fill_block(&self, a: &Angles, parts: Parts, out: &mut [ExcitationState]) {
        let len = out.len();
        let mut kfc = [0.0; GRID_BLOCK];
        let mut rollers = [[0.0; GRID_BLOCK]; 3];
        self.mesh_stiffness
            .series
            .values_on(&a.co[..len], &a.so[..len], &mut kfc[..len]);
        for (series, values) in [&self.rollers.x, &self.rollers.y, &self.rollers.tau]
            .into_iter()
            .zip(&mut rollers)
        {
            series.values_on(&a.c2[..len], &a.s2[..len], &mut values[..len]);
        }
        let mut errors = [[0.0; GRID_BLOCK]; 4];
        let (f, c) = (
            &self.errors.flexspline_sums,
            &self.errors.circular_spline_sums,
        );
        let mut add = |series: &ParitySeries, (cs, ss): (&[f64], &[f64]), value: usize| {
            let [v, r] = &mut errors[value..value + 2] else {
                unreachable!()
            };
            series.add_on(&cs[..len], &ss[..len], &mut v[..len], &mut r[..len]);
        };
        if parts.translation {
            add(&f.difference, (&a.cn, &a.sn), 0);
            add(&c.difference, (&a.cd, &a.sd), 0);
        }
        if parts.torsion {
            add(&f.sum, (&a.cn, &a.sn), 2);
            add(&c.sum, (&a.cd, &a.sd), 2);
        }
        for (p, state) in out.iter_mut().enumerate() {
            *state = ExcitationState {
                cos_psi: a.cn[p] * self.cos_alpha + a.sn[p] * self.sin_alpha,
                sin_psi: a.sn[p] * self.cos_alpha - a.cn[p] * self.sin_alpha,
                mesh_stiffness: kfc[p],
                errors: MeshErrors {
                    difference: errors[0][p],
                    difference_rate: errors[1][p],
                    sum: errors[2][p],
                    sum_rate: errors[3][p],
                },
                roller_stiffness: [rollers[0][p], rollers[1][p], rollers[2][p]],
                output_torque: self.load.at_angle(a.co[p]),
                input_torque: self.input_torque,
            };
        }
    }

    /// All excitations when `2π fn t` has cosine/sine `(cn, sn)` and `2π fc t` has `(co, so)`.
    #[inline(always)]
    fn at_angles(
        &self,
        (cn, sn): (f64, f64),
        (co, so): (f64, f64),
        parts: Parts,
    ) -> ExcitationState {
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
            errors: self.errors.parts_at_angles((cn, sn), (cd, sd), parts),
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
    fn parity_split_sums_match_the_zone_series() {
        // Difference and sum of the zones by the parity-split recurrence, against the zones' own
        // FourierSeries; with δ ≠ 0 both parities are present, with δ = 0 one is dropped.
        for delta in [0.4, 0.0] {
            let mut c = Preset::Exp1.config();
            c.installation_error.flexspline_phase = (0..10).map(|i| 0.3 * i as f64).collect();
            c.installation_error.asymmetry = delta;
            let e = InstallationErrors::new(&c.installation_error, 50.0, 0.495);
            let (d, s) = (&e.flexspline_sums.difference, &e.flexspline_sums.sum);
            if delta == 0.0 {
                assert!(
                    d.even.is_empty() && s.odd.is_empty(),
                    "a vanishing parity is skipped"
                );
                assert_eq!((d.odd.len(), s.even.len()), (5, 5));
            }
            for i in 0..40 {
                let t = 0.00731 * i as f64;
                let (z1, r1) = e.flexspline_zone1.value_and_rate(t);
                let (z2, r2) = e.flexspline_zone2.value_and_rate(t);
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
    fn parts_compute_only_what_they_serve() {
        let e = Excitation::from_config(&Preset::Exp1.config());
        let (all, tr, to) = (
            e.at(0.37),
            e.parts_at(0.37, Parts::TRANSLATION),
            e.parts_at(0.37, Parts::TORSION),
        );
        assert_eq!(
            (tr.errors.difference, tr.errors.difference_rate),
            (all.errors.difference, all.errors.difference_rate)
        );
        assert_eq!(
            (to.errors.sum, to.errors.sum_rate),
            (all.errors.sum, all.errors.sum_rate)
        );
        assert_eq!((tr.errors.sum, to.errors.difference), (0.0, 0.0));
        assert!(all.errors.difference != 0.0 && all.errors.sum != 0.0);
    }

    #[test]
    fn grid_evaluation_by_rotation_matches_direct_evaluation() {
        let mut c = Preset::Exp2.config();
        c.installation_error.asymmetry = 0.2;
        c.mesh.series_phase = vec![0.1, 0.2, 0.3, 0.4];
        let e = Excitation::from_config(&c);
        let (t0, dt) = (7.123, 1.0 / (2.0 * 51200.0 * 12.0));
        let mut out = vec![ExcitationState::default(); 25];
        e.on_grid(t0, dt, Parts::ALL, &mut out);
        // The direct evaluation rounds its angle 2π f t (≈ 3000 rad here) to about 4 ε θ; order m
        // of a series carries m times that. The rotated values must agree within it.
        let angle_error = 4.0 * f64::EPSILON * TAU * e.input_hz * (t0 + 1.0);
        let close =
            |a: f64, b: f64, scale: f64, order: f64| (a - b).abs() <= angle_error * order * scale;
        for (j, g) in out.iter().enumerate() {
            let x = e.at(t0 + j as f64 * dt);
            assert!(
                close(g.cos_psi, x.cos_psi, 1.0, 1.0) && close(g.sin_psi, x.sin_psi, 1.0, 1.0),
                "psi at {j}"
            );
            assert!(
                close(g.mesh_stiffness, x.mesh_stiffness, 241_890.0, 4.0),
                "kfc at {j}"
            );
            assert!(
                close(g.errors.difference, x.errors.difference, 1e-4, 10.0),
                "e- at {j}"
            );
            assert!(close(g.errors.sum, x.errors.sum, 1e-4, 10.0), "e+ at {j}");
            assert!(
                close(
                    g.errors.difference_rate,
                    x.errors.difference_rate,
                    0.3,
                    10.0
                ),
                "rate at {j}"
            );
            assert!(
                close(g.errors.sum_rate, x.errors.sum_rate, 0.3, 10.0),
                "rate at {j}"
            );
            assert!(
                close(g.roller_stiffness[1], x.roller_stiffness[1], 1e8, 2.0),
                "kwfy at {j}"
            );
            assert!(
                close(g.output_torque, x.output_torque, 80.0, 1.0),
                "Tout at {j}"
            );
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
