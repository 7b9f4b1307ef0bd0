//! Adaptive Dormand-Prince 5(4) with error control and dense output (Hairer, Nørsett & Wanner,
//! *Solving Ordinary Differential Equations I*, 2nd ed., Sec. II.5 and II.6; code DOPRI5).

use std::ops::ControlFlow;

use super::{
    axpy, check_finite, IntegrationStats, Integrator, Observer, OdeSystem, SampleGrid,
    SETTLING_CALL,
};
use crate::checks;
use crate::error::IntegrationError;

/// Adaptive Dormand-Prince 5(4) with error control per component and Shampine's 4th-order dense
/// output at the sample instants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5 {
    /// Relative tolerance per component, in `[1e-14, 1)` (default 1e-9).
    pub rtol: f64,
    /// Absolute tolerance per component, in state units, in `(0, MAX_ATOL]` (default 1e-15).
    pub atol: f64,
    /// Largest step, s, > 0 (default: unbounded, `f64::INFINITY`).
    pub max_step: f64,
}

/// Largest absolute tolerance, in state units (m, m/s, rad, rad/s): 1e-4 of the smallest
/// displacements of a drive's vibration (about 1e-8 m; exp1's yf vibrates by 1e-9 m rms).
/// Beyond, the error control lets each step's error grow to a fraction of the vibration itself,
/// and the accelerations, its second derivative, amplify it by ω²: on exp1, yf.acc's rms error
/// against the default is 0.18 % at 1e-12, 3 % at 1e-11, 130 % at 1e-10 and 15× at 1e-9
/// (docs/model.md §9.4).
pub const MAX_ATOL: f64 = 1e-12;

impl Default for Dopri5 {
    fn default() -> Self {
        Dopri5 {
            rtol: 1e-9,
            atol: 1e-15,
            max_step: f64::INFINITY,
        }
    }
}

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimate: 5th-order minus embedded 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Shampine's 4th-order continuous extension, as in DOPRI5's CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

fn lin<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut out = *y;
    for i in 0..N {
        let mut s = 0.0;
        for (a, k) in terms {
            s += a * k[i];
        }
        out[i] += h * s;
    }
    out
}

fn error_norm<const N: usize>(err: &[f64; N], y0: &[f64; N], y1: &[f64; N], o: &Dopri5) -> f64 {
    let mut s = 0.0;
    for i in 0..N {
        let sc = o.atol + o.rtol * y0[i].abs().max(y1[i].abs());
        s += (err[i] / sc).powi(2);
    }
    (s / N as f64).sqrt()
}

impl Integrator for Dopri5 {
    fn name(&self) -> &'static str {
        "dopri5"
    }

    /// Refuses tolerances out of range; the error control keeps any mode stable.
    fn check(&self, _omega_max: f64, _sample_rate: f64) -> Result<(), IntegrationError> {
        let setting = |name| {
            move |e: checks::Invalid| IntegrationError::Setting {
                setting: name,
                value: e.value,
                expected: e.expected,
            }
        };
        checks::positive(self.rtol, "relative tolerance").map_err(setting("rtol"))?;
        if self.rtol >= 1.0 || self.rtol < 1e-14 {
            return Err(setting("rtol")(checks::Invalid::new(
                self.rtol,
                "must lie in [1e-14, 1)",
            )));
        }
        checks::positive(self.atol, "state units").map_err(setting("atol"))?;
        if self.atol > MAX_ATOL {
            return Err(setting("atol")(checks::Invalid::new(
                self.atol,
                "must lie in (0, 1e-12] (state units m, m/s, rad, rad/s: 1e-4 of the drive's smallest displacements, about 1e-8 m; looser, the error control cannot hold the accelerations)",
            )));
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return Err(setting("max_step")(checks::Invalid::new(
                self.max_step,
                "must be > 0 (s)",
            )));
        }
        Ok(())
    }

    /// Integrates from `t = 0`, calling `observer` at every instant of `grid` with the
    /// dense-output state and its derivative.
    fn integrate<S: OdeSystem<N>, const N: usize>(
        &self,
        system: &S,
        y0: [f64; N],
        grid: SampleGrid,
        observer: &mut impl Observer<N>,
    ) -> Result<IntegrationStats, IntegrationError> {
        let options = *self;
        let mut stats = IntegrationStats::default();
        if grid.samples == 0 {
            return Ok(stats);
        }
        let t_end = grid.time(grid.samples - 1);
        let f = |t: f64, y: &[f64; N]| system.derivative(&system.forcing(t), y);

        let mut t = 0.0;
        let mut y = y0;
        let mut k1 = f(t, &y);
        stats.derivative_evaluations += 1;
        let mut h = initial_step(&f, &y, &k1, &options, t_end.max(1e-300), &mut stats);
        let mut next_sample = 0usize;
        let mut facold: f64 = 1e-4; // PI step control memory (Hairer's DOPRI5).

        // Samples at t = 0 exactly.
        while next_sample < grid.samples && grid.time(next_sample) <= t {
            emit(system, observer, next_sample, t, &y, &k1)?;
            next_sample += 1;
        }

        while next_sample < grid.samples {
            check_finite(system, t, &y)?;
            h = h.min(options.max_step).min(t_end - t);
            if h <= 1e-14 * t.abs().max(1e-300) || h.is_nan() {
                return Err(IntegrationError::StepUnderflow { time: t, step: h });
            }
            let k2 = f(t + C2 * h, &axpy(&y, h * A21, &k1));
            let k3 = f(t + C3 * h, &lin(&y, h, &[(A31, &k1), (A32, &k2)]));
            let k4 = f(
                t + C4 * h,
                &lin(&y, h, &[(A41, &k1), (A42, &k2), (A43, &k3)]),
            );
            let k5 = f(
                t + C5 * h,
                &lin(&y, h, &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)]),
            );
            let k6 = f(
                t + h,
                &lin(
                    &y,
                    h,
                    &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
                ),
            );
            let y1 = lin(
                &y,
                h,
                &[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
            );
            let k7 = f(t + h, &y1);
            stats.derivative_evaluations += 6;
            let mut err = [0.0; N];
            for i in 0..N {
                err[i] = h
                    * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            }
            let e = error_norm(&err, &y, &y1, &options);
            if !e.is_finite() {
                // A blown-up stage: report it where it happened.
                check_finite(system, t + h, &y1)?;
                return Err(IntegrationError::NonFinite {
                    time: t + h,
                    state: system.state_name(0),
                    value: e,
                });
            }
            // PI controller (beta = 0.04, safety 0.9, factor in [0.2, 10]).
            let fac11 = e.powf(0.2 - 0.04 * 0.75);
            let fac = (fac11 / facold.powf(0.04) / 0.9).clamp(0.1, 5.0);
            let h_new = h / fac;
            if e <= 1.0 {
                facold = e.max(1e-4);
                stats.steps += 1;
                if next_sample == 0
                    && stats.steps.is_multiple_of(SETTLING_CALL)
                    && observer.settling(t).is_break()
                {
                    return Err(IntegrationError::Stopped { time: t });
                }
                let t1 = t + h;
                // Dense output coefficients on [t, t1].
                let mut r2 = [0.0; N];
                let mut r3 = [0.0; N];
                let mut r4 = [0.0; N];
                let mut r5 = [0.0; N];
                for i in 0..N {
                    let ydiff = y1[i] - y[i];
                    let bspl = h * k1[i] - ydiff;
                    r2[i] = ydiff;
                    r3[i] = bspl;
                    r4[i] = ydiff - h * k7[i] - bspl;
                    r5[i] = h
                        * (D1 * k1[i]
                            + D3 * k3[i]
                            + D4 * k4[i]
                            + D5 * k5[i]
                            + D6 * k6[i]
                            + D7 * k7[i]);
                }
                while next_sample < grid.samples && grid.time(next_sample) <= t1 {
                    let ts = grid.time(next_sample);
                    let theta = (ts - t) / h;
                    let theta1 = 1.0 - theta;
                    let mut ys = [0.0; N];
                    for i in 0..N {
                        ys[i] = y[i]
                            + theta * (r2[i] + theta1 * (r3[i] + theta * (r4[i] + theta1 * r5[i])));
                    }
                    let dys = f(ts, &ys);
                    stats.derivative_evaluations += 1;
                    emit(system, observer, next_sample, ts, &ys, &dys)?;
                    next_sample += 1;
                }
                t = t1;
                y = y1;
                k1 = k7;
                h = h_new;
            } else {
                stats.rejected += 1;
                h /= (fac11 / 0.9).min(5.0);
            }
        }
        Ok(stats)
    }
}

fn emit<S: OdeSystem<N>, const N: usize>(
    system: &S,
    observer: &mut impl Observer<N>,
    k: usize,
    t: f64,
    y: &[f64; N],
    dydt: &[f64; N],
) -> Result<(), IntegrationError> {
    check_finite(system, t, y)?;
    match observer.sample(k, t, y, dydt) {
        ControlFlow::Continue(()) => Ok(()),
        ControlFlow::Break(()) => Err(IntegrationError::Stopped { time: t }),
    }
}

/// Hairer's starting step heuristic (HINIT): a step of order `(0.01/max(|f|, |f'|))^(1/5)`.
fn initial_step<const N: usize>(
    f: &impl Fn(f64, &[f64; N]) -> [f64; N],
    y0: &[f64; N],
    f0: &[f64; N],
    o: &Dopri5,
    span: f64,
    stats: &mut IntegrationStats,
) -> f64 {
    let scale = |i: usize| o.atol + o.rtol * y0[i].abs();
    let norm = |v: &[f64; N]| {
        (v.iter()
            .enumerate()
            .map(|(i, x)| (x / scale(i)).powi(2))
            .sum::<f64>()
            / N as f64)
            .sqrt()
    };
    let (d0, d1) = (norm(y0), norm(f0));
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let h0 = h0.min(span).min(o.max_step);
    let y1 = axpy(y0, h0, f0);
    let f1 = f(h0, &y1);
    stats.derivative_evaluations += 1;
    let mut diff = [0.0; N];
    for i in 0..N {
        diff[i] = f1[i] - f0[i];
    }
    let d2 = norm(&diff) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    (100.0 * h0).min(h1).min(span).min(o.max_step)
}
