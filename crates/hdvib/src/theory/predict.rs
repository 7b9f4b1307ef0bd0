//! Theory weighted by the model: the response lines that the excitations produce through the
//! model's dynamics, to first order and exactly.
//!
//! The translational model (docs/model.md §5) is linear with periodic coefficients:
//! `q̈ = b(t) − A(t) q − C(t) q̇`, all of period T (the response period, docs/model.md §1). Split each
//! coefficient into its mean and its fluctuation, `A = Ā + ΔA(t)`, `C = C̄ + ΔC(t)`
//! ([`AveragedSystem`]); the time-averaged system has the receptance
//! `H0(ω) = (Ā − ω² I + jω C̄)⁻¹` (per unit mass-normalised load).
//!
//! - **First order** (the paper's argument, Sec. 4.3, weighted by the model): the response to
//!   the excitation lines alone, `Q¹(ω) = H0(ω) B(ω)`. `b(t)` is the load at rest: the mesh
//!   force of the installation errors `kfc(t) e(t) u + cfc ė(t) u` (F1 and its damping part,
//!   Eq. 34) on EFS and CS. The fluctuating stiffnesses' feedback (F2, F3, Eq. 41-42) is left
//!   out.
//! - **Periodic steady state** (exact, by harmonic balance): the fixed point of
//!   `Q = H0 · FFT[b − ΔA q − ΔC q̇]`, iterated from the first-order response on N points per
//!   period. Each step adds one more round of the feedback, so the iterates are the first-order
//!   response, then F2 and F3 acting on it, then their feedback, and so on; the limit is the
//!   response the time integration settles to, free of any start-up transient and of the
//!   integrator's error. With N points per period the products in time are exact for every
//!   line below N/(2T) that the products can alias onto; the default N is the sample rate times
//!   T, the simulator's own grid.
//!
//! [`compare_lines`] then sets predicted lines beside measured ones (e.g. the simulated
//! record's) and summarises the agreement in dB.

use std::f64::consts::TAU;

use nalgebra::{Complex, Matrix6, Vector6};
use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};

use crate::dof::{Dof, Quantity};
use crate::dynamics::Translational;
use crate::integrate::OdeSystem;
use crate::lines::Origin;
use crate::modal::{AveragedSystem, LinearModelError};
use crate::model::Model;
use crate::theory::spectra::{Direction, TheoryError, TheoryOptions};

type C64 = Complex<f64>;

/// Options of [`Model::steady_state`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyStateOptions {
    /// Points per response period; `None` (the default) is `sample_rate` times the period,
    /// rounded: the grid of a simulation at that sample rate, so the two can be compared sample
    /// by sample.
    pub points_per_period: Option<usize>,
    /// The sample rate whose grid the points follow when `points_per_period` is `None`, Hz
    /// (default 51 200: the default simulation's).
    pub sample_rate: f64,
    /// Stop when the largest change of any DoF's displacement over an iteration is below this
    /// fraction of that DoF's peak displacement (default 1e-13).
    pub tolerance: f64,
    /// Give up after this many iterations (default 200).
    pub max_iterations: usize,
}

impl Default for SteadyStateOptions {
    fn default() -> Self {
        SteadyStateOptions {
            points_per_period: None,
            sample_rate: 51_200.0,
            tolerance: 1e-13,
            max_iterations: 200,
        }
    }
}

/// Why [`Model::steady_state`] or [`Model::first_order_lines`] failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SteadyStateError {
    /// The drive's inputs do not repeat (a varying speed, a load table): it has no periodic
    /// steady state.
    #[error(
        "the harmonic balance needs a periodic drive: a constant speed and no load table \
         (operation.speed, operation.load_table); simulate instead (hdvib simulate)"
    )]
    NotPeriodic,
    /// The drive has faults (`[[faults]]`), which the harmonic balance of the healthy drive's
    /// translation does not model.
    #[error(
        "the harmonic balance is stated for the healthy drive; with [[faults]] simulate instead \
         (hdvib simulate) and analyse the record"
    )]
    Faults,
    /// The averaged model could not be formed (a non-finite average).
    #[error(transparent)]
    Linear(#[from] LinearModelError),
    /// The iteration did not reach the tolerance.
    #[error(
        "the harmonic balance did not converge in {iterations} iterations (last relative change \
         {change:.3e}, contraction {contraction:.3}): the fluctuating stiffnesses feed back more \
         than the averaged model damps; integrate in time instead (hdvib simulate)"
    )]
    NotConverged {
        /// Iterations done.
        iterations: usize,
        /// Relative change of the last iteration.
        change: f64,
        /// Ratio of the last two changes (≥ 1: diverging).
        contraction: f64,
    },
    /// The theory's line spectra could not be formed.
    #[error(transparent)]
    Theory(#[from] TheoryError),
    /// Fewer points per period than the excitations need.
    #[error(
        "{points} points per period cannot hold the excitations (highest line {highest_hz:.1} Hz \
         needs more than {needed}); give more points"
    )]
    TooFewPoints {
        /// Points asked for.
        points: usize,
        /// Highest excitation line, Hz.
        highest_hz: f64,
        /// Points needed.
        needed: usize,
    },
}

/// The periodic response of the translational DoFs over one response period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SteadyState {
    /// Response period T, s.
    pub period: f64,
    /// Points N per period; point i is at `t = i T / N` (t = 0 is the model's time origin).
    pub points: usize,
    /// The DoFs, in the order of the series: `xw yw xf yf xc yc` (serialised by name).
    pub dofs: Vec<Dof>,
    /// Displacement `[dof][i]`, m, of the periodic steady state.
    pub displacement: Vec<Vec<f64>>,
    /// Velocity `[dof][i]`, m/s.
    pub velocity: Vec<Vec<f64>>,
    /// Acceleration `[dof][i]`, m/s².
    pub acceleration: Vec<Vec<f64>>,
    /// Acceleration `[dof][i]`, m/s², of the first-order response (the averaged system driven by
    /// the excitation lines alone).
    pub first_order_acceleration: Vec<Vec<f64>>,
    /// Displacement `[dof][i]`, m, of the first-order response.
    pub first_order_displacement: Vec<Vec<f64>>,
    /// Relative change of each iteration (the first is the first-order response's own size, 1).
    pub history: Vec<f64>,
    /// Largest residual of the equations of motion at the result, relative to the largest
    /// acceleration term: `max |q̈ − f(t, q, q̇)| / max |f|` over DoFs and points.
    pub residual: f64,
}

impl SteadyState {
    /// Iterations taken to converge.
    pub fn iterations(&self) -> usize {
        self.history.len()
    }

    /// Index of `dof` in the series (`None` for a torsional DoF).
    pub fn dof(&self, dof: Dof) -> Option<usize> {
        self.dofs.iter().position(|d| *d == dof)
    }

    /// The value at time `t` (s) of series `values` (one period), by sample index
    /// `round(t N / T) mod N`: exact when `t` lies on the grid.
    pub fn at_grid_time(&self, values: &[f64], t: f64) -> f64 {
        let n = self.points as i64;
        let i = ((t * n as f64 / self.period).round() as i64).rem_euclid(n) as usize;
        values[i]
    }
}

/// The lines of one period of a periodic record: `(hz, amplitude)` for each harmonic of `1/T`
/// with amplitude above `floor` times the largest, where a sinusoid `A cos(2π f t + φ)` reads A
/// (the mean reads itself).
pub fn period_lines(values: &[f64], period: f64, floor: f64) -> Vec<(f64, f64)> {
    let n = values.len();
    if n == 0 {
        return Vec::new();
    }
    let mut planner = RealFftPlanner::<f64>::new();
    let plan = planner.plan_fft_forward(n);
    let mut input = values.to_vec();
    let mut output = plan.make_output_vec();
    if plan.process(&mut input, &mut output).is_err() {
        return Vec::new();
    }
    let amplitude = |k: usize, z: C64| {
        let scale = if k == 0 || 2 * k == n { 1.0 } else { 2.0 };
        scale * z.norm() / n as f64
    };
    let lines: Vec<(f64, f64)> = output
        .iter()
        .enumerate()
        .map(|(k, z)| (k as f64 / period, amplitude(k, *z)))
        .collect();
    let largest = lines.iter().map(|l| l.1).fold(0.0, f64::max);
    lines
        .into_iter()
        .filter(|l| l.1 > floor * largest && l.1 > 0.0)
        .collect()
}

impl Model {
    /// The periodic steady state of the translational model by harmonic balance (see the module
    /// docs), with its first-order part.
    pub fn steady_state(
        &self,
        options: &SteadyStateOptions,
    ) -> Result<SteadyState, SteadyStateError> {
        if !self.excitation().is_periodic() {
            return Err(SteadyStateError::NotPeriodic);
        }
        if self.has_faults() {
            return Err(SteadyStateError::Faults);
        }
        let model = self.drive();
        let system = Translational(model);
        let period = self.kinematics().response_period;
        let highest = self.excitation().highest_line_hz();
        // The coefficients reach 2 fn beyond the excitation lines (the mesh projection).
        let needed =
            (2.0 * (highest + 2.0 * model.excitation.input_hz()) * period).ceil() as usize + 2;
        let points = options
            .points_per_period
            .unwrap_or_else(|| (options.sample_rate * period).round() as usize);
        if points < needed {
            return Err(SteadyStateError::TooFewPoints {
                points,
                highest_hz: highest,
                needed,
            });
        }
        let averaged = AveragedSystem::of(&system, period, self.averaging_points());
        let a_bar = Matrix6::from_fn(|r, c| averaged.stiffness_over_mass[(r, c)]);
        let c_bar = Matrix6::from_fn(|r, c| averaged.damping_over_mass[(r, c)]);

        let forcing: Vec<_> = (0..points)
            .map(|i| system.forcing(period * i as f64 / points as f64))
            .collect();
        let mut solver = Balance::new(points, period, &a_bar, &c_bar);

        // First order: the averaged system under the load at rest.
        let zero = vec![[0.0; 6]; points];
        let load = residual_load(&system, &forcing, &zero, &zero, &a_bar, &c_bar);
        let mut response = solver.respond(&load);
        let (mut q, mut v) = (
            solver.time(&response, Derivative::None),
            solver.time(&response, Derivative::First),
        );
        let first_order_displacement = columns(&q);
        let first_order_acceleration = columns(&solver.time(&response, Derivative::Second));
        let peak: Vec<f64> = (0..6)
            .map(|d| q.iter().map(|x| x[d].abs()).fold(0.0, f64::max))
            .collect();
        let mut history = vec![1.0];
        loop {
            let load = residual_load(&system, &forcing, &q, &v, &a_bar, &c_bar);
            response = solver.respond(&load);
            let q2 = solver.time(&response, Derivative::None);
            let change = (0..6)
                .filter(|&d| peak[d] > 0.0)
                .map(|d| {
                    q.iter()
                        .zip(&q2)
                        .map(|(x, y)| (x[d] - y[d]).abs())
                        .fold(0.0, f64::max)
                        / peak[d]
                })
                .fold(0.0, f64::max);
            (q, v) = (q2, solver.time(&response, Derivative::First));
            let previous = *history.last().unwrap_or(&1.0);
            history.push(change);
            if !change.is_finite() || history.len() > options.max_iterations {
                return Err(SteadyStateError::NotConverged {
                    iterations: history.len(),
                    change,
                    contraction: change / previous,
                });
            }
            if change <= options.tolerance {
                break;
            }
        }
        let acc = solver.time(&response, Derivative::Second);
        // Residual of the equations of motion at the result.
        let mut worst = 0.0f64;
        let mut scale = 0.0f64;
        for i in 0..points {
            let mut y = [0.0; 12];
            y[..6].copy_from_slice(&q[i]);
            y[6..].copy_from_slice(&v[i]);
            let d = system.derivative(&forcing[i], &y);
            for j in 0..6 {
                worst = worst.max((acc[i][j] - d[6 + j]).abs());
                scale = scale.max(d[6 + j].abs());
            }
        }
        Ok(SteadyState {
            period,
            points,
            dofs: Dof::TRANSLATIONAL.to_vec(),
            displacement: columns(&q),
            velocity: columns(&v),
            acceleration: columns(&acc),
            first_order_acceleration,
            first_order_displacement,
            history,
            residual: if scale > 0.0 { worst / scale } else { 0.0 },
        })
    }
}

/// `b(t) − ΔA(t) q − ΔC(t) q̇ = f(t, q, q̇) + Ā q + C̄ q̇` at every point: the model's own
/// acceleration plus the averaged system's restoring terms.
fn residual_load(
    system: &Translational<'_>,
    forcing: &[crate::excitation::ExcitationState],
    q: &[[f64; 6]],
    v: &[[f64; 6]],
    a_bar: &Matrix6<f64>,
    c_bar: &Matrix6<f64>,
) -> Vec<[f64; 6]> {
    forcing
        .iter()
        .zip(q.iter().zip(v))
        .map(|(e, (qi, vi))| {
            let mut y = [0.0; 12];
            y[..6].copy_from_slice(qi);
            y[6..].copy_from_slice(vi);
            let d = system.derivative(e, &y);
            let restoring =
                a_bar * Vector6::from_column_slice(qi) + c_bar * Vector6::from_column_slice(vi);
            let mut out = [0.0; 6];
            for j in 0..6 {
                out[j] = d[6 + j] + restoring[j];
            }
            out
        })
        .collect()
}

fn columns(rows: &[[f64; 6]]) -> Vec<Vec<f64>> {
    (0..6)
        .map(|d| rows.iter().map(|r| r[d]).collect())
        .collect()
}

/// The averaged system's response to a periodic load on N points: `Q(ω_k) = H0(ω_k) B(ω_k)`.
struct Balance {
    points: usize,
    forward: std::sync::Arc<dyn realfft::RealToComplex<f64>>,
    inverse: std::sync::Arc<dyn realfft::ComplexToReal<f64>>,
    /// `H0(ω_k)` for k = 0..=N/2.
    receptance: Vec<Matrix6<C64>>,
    /// `ω_k`, rad/s.
    omega: Vec<f64>,
}

impl Balance {
    fn new(points: usize, period: f64, a_bar: &Matrix6<f64>, c_bar: &Matrix6<f64>) -> Self {
        let mut planner = RealFftPlanner::<f64>::new();
        let forward = planner.plan_fft_forward(points);
        let inverse = planner.plan_fft_inverse(points);
        let bins = points / 2 + 1;
        let omega: Vec<f64> = (0..bins).map(|k| TAU * k as f64 / period).collect();
        let receptance = omega
            .iter()
            .map(|&w| {
                let z = Matrix6::from_fn(|r, c| {
                    let diagonal = if r == c { w * w } else { 0.0 };
                    C64::new(a_bar[(r, c)] - diagonal, w * c_bar[(r, c)])
                });
                z.try_inverse().unwrap_or_else(Matrix6::zeros)
            })
            .collect();
        Balance {
            points,
            forward,
            inverse,
            receptance,
            omega,
        }
    }

    /// The spectrum `Q(ω_k) = H0(ω_k) B(ω_k)`, k = 0..=N/2, of the response to `load`.
    fn respond(&mut self, load: &[[f64; 6]]) -> Vec<Vector6<C64>> {
        let bins = self.omega.len();
        let mut spectra = vec![Vector6::<C64>::zeros(); bins];
        let mut input = vec![0.0; self.points];
        let mut output = self.forward.make_output_vec();
        for d in 0..6 {
            for (x, l) in input.iter_mut().zip(load) {
                *x = l[d];
            }
            // Lengths come from the plan, so this cannot fail.
            let _ = self.forward.process(&mut input, &mut output);
            for (s, z) in spectra.iter_mut().zip(&output) {
                s[d] = *z;
            }
        }
        spectra
            .iter()
            .zip(&self.receptance)
            .map(|(b, h)| h * b)
            .collect()
    }

    /// The time series on the N points of `response` (displacement) or of its derivative
    /// (velocity `jω Q`, acceleration `−ω² Q`).
    fn time(&mut self, response: &[Vector6<C64>], derivative: Derivative) -> Vec<[f64; 6]> {
        let n = self.points;
        let bins = self.omega.len();
        let mut out = vec![[0.0; 6]; n];
        let mut half = self.inverse.make_input_vec();
        let mut time = self.inverse.make_output_vec();
        let nyquist = n.is_multiple_of(2).then_some(bins - 1);
        for d in 0..6 {
            for ((h, r), &w) in half.iter_mut().zip(response).zip(&self.omega) {
                let z = r[d] / n as f64;
                *h = match derivative {
                    Derivative::None => z,
                    Derivative::First => z * C64::new(0.0, w),
                    Derivative::Second => z * (-w * w),
                };
            }
            half[0].im = 0.0;
            if let Some(k) = nyquist {
                half[k].im = 0.0;
            }
            // Lengths come from the plan; the DC and Nyquist imaginary parts are zeroed.
            let _ = self.inverse.process(&mut half, &mut time);
            for (o, x) in out.iter_mut().zip(&time) {
                o[d] = *x;
            }
        }
        out
    }
}

/// Which time derivative [`Balance::time`] gives.
#[derive(Debug, Clone, Copy)]
enum Derivative {
    None,
    First,
    Second,
}

/// One predicted line set beside the measured one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinePair {
    /// Frequency, Hz.
    pub hz: f64,
    /// Predicted amplitude (signal unit).
    pub predicted: f64,
    /// Measured amplitude at the same frequency (signal unit).
    pub measured: f64,
    /// `20 log10(predicted / measured)`, dB.
    pub error_db: f64,
}

/// How well predicted lines match measured ones.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Agreement {
    /// Lines compared: the measured lines within `range_db` of the largest measured line.
    pub lines: usize,
    /// Of these, the lines the prediction does not hold at all (left out of the dB figures).
    pub missing: usize,
    /// Median of |error| over the lines predicted, dB.
    pub median_abs_error_db: f64,
    /// Largest |error|, dB.
    pub max_abs_error_db: f64,
    /// Fraction of the compared lines within 1 dB (a missing line counts as outside).
    pub within_1_db: f64,
    /// Fraction of the compared lines within 3 dB.
    pub within_3_db: f64,
    /// Fraction of the measured lines' energy (sum of squared amplitudes over the compared lines)
    /// at frequencies where the prediction has a line within `range_db + 20` dB of its largest.
    pub energy_predicted: f64,
    /// The compared lines, strongest measured first.
    pub pairs: Vec<LinePair>,
}

/// Compares `predicted` and `measured` lines `(hz, amplitude)` that lie on a common frequency
/// grid (frequencies equal within `tolerance_hz`): every measured line within `range_db` of the
/// largest measured line is paired with the predicted amplitude at its frequency (0 if none).
pub fn compare_lines(
    predicted: &[(f64, f64)],
    measured: &[(f64, f64)],
    range_db: f64,
    tolerance_hz: f64,
) -> Agreement {
    let largest = measured.iter().map(|l| l.1).fold(0.0, f64::max);
    let floor = largest * 10f64.powf(-range_db / 20.0);
    let largest_predicted = predicted.iter().map(|l| l.1).fold(0.0, f64::max);
    let predicted_floor = largest_predicted * 10f64.powf(-(range_db + 20.0) / 20.0);
    let mut sorted: Vec<(f64, f64)> = predicted.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let lookup = |hz: f64| -> f64 {
        let i = sorted.partition_point(|l| l.0 < hz - tolerance_hz);
        sorted[i..]
            .iter()
            .take_while(|l| l.0 <= hz + tolerance_hz)
            .map(|l| l.1)
            .fold(0.0, f64::max)
    };
    let mut pairs: Vec<LinePair> = measured
        .iter()
        .filter(|l| l.1 >= floor && l.1 > 0.0)
        .map(|&(hz, m)| {
            let p = lookup(hz);
            LinePair {
                hz,
                predicted: p,
                measured: m,
                error_db: if p > 0.0 {
                    20.0 * (p / m).log10()
                } else {
                    f64::NEG_INFINITY
                },
            }
        })
        .collect();
    pairs.sort_by(|a, b| b.measured.total_cmp(&a.measured));
    let mut errors: Vec<f64> = pairs
        .iter()
        .filter(|p| p.predicted > 0.0)
        .map(|p| p.error_db.abs())
        .collect();
    errors.sort_by(f64::total_cmp);
    let total = pairs.len();
    let count = errors.len();
    let fraction = |limit: f64| {
        if total == 0 {
            0.0
        } else {
            errors.iter().filter(|e| **e <= limit).count() as f64 / total as f64
        }
    };
    let energy: f64 = pairs.iter().map(|p| p.measured * p.measured).sum();
    let explained: f64 = pairs
        .iter()
        .filter(|p| p.predicted >= predicted_floor && p.predicted > 0.0)
        .map(|p| p.measured * p.measured)
        .sum();
    Agreement {
        lines: total,
        missing: total - count,
        median_abs_error_db: if count == 0 {
            0.0
        } else if count % 2 == 1 {
            errors[count / 2]
        } else {
            0.5 * (errors[count / 2 - 1] + errors[count / 2])
        },
        max_abs_error_db: errors.last().copied().unwrap_or(0.0),
        within_1_db: fraction(1.0),
        within_3_db: fraction(3.0),
        energy_predicted: if energy > 0.0 {
            explained / energy
        } else {
            0.0
        },
        pairs,
    }
}

impl Model {
    /// The first-order lines of `output` built from the theory alone (docs/model.md §6): the
    /// paper's F1 in both directions (`F1y = Kfc ∗ E ∗ sin ψ` on yf and `−F1y` on yc, `F1x` with
    /// cos ψ on xf and `−F1x` on xc; Eq. 34, 38) times the time-averaged model's receptance
    /// ([`crate::modal::LinearModel::receptance`]). Returns `(hz, amplitude)` one-sided lines (a
    /// sinusoid of amplitude A reads A) of `quantity` at `output`, above 0 Hz (all zero for a
    /// torsional DoF: translation and torsion decouple).
    ///
    /// This is the paper's argument weighted by the model. It leaves out the mesh damping's
    /// share of the excitation (`cfc ė u`), which the first order of [`Model::steady_state`]
    /// keeps; with `mesh.damping = 0` the two are the same (a test checks it).
    pub fn first_order_lines(
        &self,
        output: Dof,
        quantity: Quantity,
    ) -> Result<Vec<(f64, f64)>, SteadyStateError> {
        let spectra = |direction| {
            self.theory(&TheoryOptions {
                direction,
                ..TheoryOptions::default()
            })
        };
        let (y, x) = (spectra(Direction::Y)?, spectra(Direction::X)?);
        let model = self.linear_model()?;
        let out = output.index();
        let (xf, yf, xc, yc) = (
            Dof::Xf.index(),
            Dof::Yf.index(),
            Dof::Xc.index(),
            Dof::Yc.index(),
        );
        let zero = C64::new(0.0, 0.0);
        // Every positive-frequency origin of either direction (they coincide; kept general).
        let mut origins: Vec<(Origin, f64)> =
            y.f1.lines
                .iter()
                .chain(&x.f1.lines)
                .filter(|l| l.hz > 0.0)
                .map(|l| (l.origin, l.hz))
                .collect();
        origins.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        origins.dedup_by(|a, b| a.0 == b.0);
        let mut lines = Vec::new();
        for (origin, hz) in origins {
            let fy = y.f1.find(origin).map_or(zero, |l| l.amplitude);
            let fx = x.f1.find(origin).map_or(zero, |l| l.amplitude);
            let h = model.receptance(hz);
            let response = (h[(out, yf)] - h[(out, yc)]) * fy + (h[(out, xf)] - h[(out, xc)]) * fx;
            let w = TAU * hz;
            let scale = match quantity {
                Quantity::Displacement => 1.0,
                Quantity::Velocity => w,
                Quantity::Acceleration => w * w,
                Quantity::Angle | Quantity::Speed | Quantity::Tacho | Quantity::Sensor => f64::NAN,
            };
            lines.push((hz, 2.0 * response.norm() * scale));
        }
        Ok(lines)
    }
}
