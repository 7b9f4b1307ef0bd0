//! Adams–Bashforth–Moulton of order 6 in PECE mode, with fixed steps (Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, 2nd ed., III.1; the coefficients of Tables 1.1 and 1.2).
//!
//! With `fn = f(tn, yn)` and step `h`, one step is
//!
//! ```text
//! P:  y*    = yn + h/1440 (4277 fn − 7923 fn−1 + 9982 fn−2 − 7298 fn−3 + 2877 fn−4 − 475 fn−5)
//! E:  f*    = f(tn+1, y*)
//! C:  yn+1  = yn + h/1440 (475 f* + 1427 fn − 798 fn−1 + 482 fn−2 − 173 fn−3 + 27 fn−4)
//! E:  fn+1  = f(tn+1, yn+1)
//! ```
//!
//! Two evaluations of the derivative per step, both at the step's end, so the excitations are
//! needed at the steps' instants only: one per step. The first five steps, which the method
//! needs as history, are taken by RK4 with eight substeps each (its error there, `(ωh/8)⁵/120`,
//! is below the method's own).
//!
//! The PECE pair is stable for an oscillatory mode while `|ω h|` stays below 0.527 on the
//! imaginary axis (0.48 at a damping ratio of 0.4; the real-axis limit is 0.70).
//! [`Abm6::check`] keeps `ω_max h ≤` [`ABM6_STABILITY_LIMIT`] = 0.40, where the simulator's
//! `ω_max` is the highest natural frequency of the system frozen at instants over a period,
//! not of its average, so that the stiffnesses' variation is inside the margin.

use super::{
    axpy, check_fixed_step, IntegrationStats, Integrator, Observer, OdeSystem, SampleGrid,
    SampleStepper,
};
use crate::error::IntegrationError;

/// Largest `ω_max h` [`Abm6::check`] accepts (76 % of the PECE pair's imaginary-axis bound).
pub const ABM6_STABILITY_LIMIT: f64 = 0.40;

/// `ω_max h` for which the simulator chooses ABM6's steps when the record holds free
/// vibration (a varying speed or load, or a settling too short for the free response to decay):
/// a lightly damped mode then keeps its phase to about 1e-6 over 1e4 steps, where at the
/// stability limit it drifts by 4e-3 of the peak (docs/model.md §9.12).
pub const ABM6_TRANSIENT_LIMIT: f64 = 0.10;

/// Adams–Bashforth–Moulton 6 (PECE) with `substeps` fixed steps per output sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Abm6 {
    /// Steps per output sample, at least 1; `None`: the fewest that keep the system's fastest
    /// mode stable ([`Abm6::steps_for`]), which the simulator chooses per subsystem.
    pub substeps: Option<u32>,
}

const AB: [f64; 6] = [
    4277.0 / 1440.0,
    -7923.0 / 1440.0,
    9982.0 / 1440.0,
    -7298.0 / 1440.0,
    2877.0 / 1440.0,
    -475.0 / 1440.0,
];
const AM: [f64; 6] = [
    475.0 / 1440.0,
    1427.0 / 1440.0,
    -798.0 / 1440.0,
    482.0 / 1440.0,
    -173.0 / 1440.0,
    27.0 / 1440.0,
];
/// Samples whose step instants the excitations are asked for at once.
const FORCING_BLOCK: u64 = 64;
/// RK4 substeps per step of the start.
const START_SUBSTEPS: usize = 8;

impl Abm6 {
    /// The fewest steps per sample at `sample_rate` that keep `omega_max h ≤ ABM6_STABILITY_LIMIT`
    /// (at least 1).
    pub fn steps_for(omega_max: f64, sample_rate: f64) -> u32 {
        Abm6::steps_within(omega_max, sample_rate, ABM6_STABILITY_LIMIT)
    }

    /// The fewest steps per sample at `sample_rate` that keep `omega_max h ≤ limit` (at least 1).
    pub fn steps_within(omega_max: f64, sample_rate: f64, limit: f64) -> u32 {
        let steps = (omega_max / (limit * sample_rate)).ceil();
        if steps.is_finite() && steps >= 1.0 {
            steps.min(u32::MAX as f64) as u32
        } else {
            1
        }
    }

    /// These settings with the steps chosen for a system whose fastest mode is `omega_max`
    /// (rad/s), when they are not given.
    pub fn for_mode(self, omega_max: f64, sample_rate: f64) -> Abm6 {
        self.within(omega_max, sample_rate, ABM6_STABILITY_LIMIT)
    }

    /// As [`Abm6::for_mode`] with `ω_max h ≤ limit` (e.g. [`ABM6_TRANSIENT_LIMIT`]).
    pub fn within(self, omega_max: f64, sample_rate: f64, limit: f64) -> Abm6 {
        Abm6 {
            substeps: Some(
                self.substeps
                    .unwrap_or_else(|| Abm6::steps_within(omega_max, sample_rate, limit)),
            ),
        }
    }
}

impl Integrator for Abm6 {
    fn name(&self) -> &'static str {
        "abm6"
    }

    /// Refuses `substeps = 0`, and a step with `ω_max h > ABM6_STABILITY_LIMIT`; steps not given
    /// are chosen as [`Abm6::for_mode`] does, which always passes.
    fn check(&self, omega_max: f64, sample_rate: f64) -> Result<(), IntegrationError> {
        let steps = self.for_mode(omega_max, sample_rate).substeps.unwrap_or(1);
        check_fixed_step("ABM6", steps, omega_max, sample_rate, ABM6_STABILITY_LIMIT)
    }

    /// Integrates with step `h = 1/(sample_rate·substeps)` (one step per sample when the steps
    /// are not given: the caller chooses them with [`Abm6::for_mode`]), calling `observer` at every
    /// output sample with the state and its derivative (the step's last evaluation). The
    /// excitations are asked for with [`OdeSystem::forcing_on_grid`] once per 64 samples, at the
    /// steps' instants.
    fn integrate<S: OdeSystem<N>, const N: usize>(
        &self,
        system: &S,
        y0: [f64; N],
        grid: SampleGrid,
        observer: &mut impl Observer<N>,
    ) -> Result<IntegrationStats, IntegrationError> {
        self.check(0.0, grid.sample_rate)?;
        let mut stepper = Stepper::new(*self, system, y0, grid.sample_rate);
        super::drive(&mut stepper, system, grid, observer)
    }
}

/// The ABM6 integration of one system, advanced one output sample at a time: what
/// [`Abm6::integrate`] runs, and what [`super::integrate_split`] runs two of in lock-step.
pub(crate) struct Stepper<'a, S: OdeSystem<N>, const N: usize> {
    system: &'a S,
    substeps: usize,
    h: f64,
    sample_rate: f64,
    /// The excitations at the step instants of the current block of samples.
    forcing: Vec<S::Forcing>,
    /// The state at the current sample.
    y: [f64; N],
    /// The derivatives of the last six steps, a ring: f(n − m) at `hist[(newest + m) % 6]`.
    hist: [[f64; N]; 6],
    newest: usize,
    /// Which steps are RK4 steps.
    start: StartSchedule,
    stats: IntegrationStats,
}

/// Which steps of a six-step Adams method are RK4 steps: the first five (the history the method
/// needs), and where the inputs' derivatives jump ([`OdeSystem::next_kink`]) the step that holds
/// the jump and the six after it (a whole new history: the old one does not extrapolate past it).
pub(super) struct StartSchedule {
    steps_taken: u64,
    /// Steps before this index are RK4 steps.
    start_until: u64,
    /// The next kink of the inputs.
    next_kink: f64,
}

impl StartSchedule {
    /// The schedule of an integration from `t = 0`.
    pub(super) fn new<S: OdeSystem<N>, const N: usize>(system: &S) -> Self {
        StartSchedule {
            steps_taken: 0,
            start_until: 5,
            next_kink: system.next_kink(0.0),
        }
    }

    /// Whether the next step, from `t_step` to `t_step + h` (s), is an RK4 step; counts it.
    pub(super) fn rk4_step<S: OdeSystem<N>, const N: usize>(
        &mut self,
        system: &S,
        t_step: f64,
        h: f64,
    ) -> bool {
        if t_step + h >= self.next_kink {
            self.start_until = self.steps_taken + 7;
            self.next_kink = system.next_kink(t_step + h);
        }
        let rk4 = self.steps_taken < self.start_until;
        self.steps_taken += 1;
        rk4
    }
}

impl<'a, S: OdeSystem<N>, const N: usize> Stepper<'a, S, N> {
    pub(crate) fn new(method: Abm6, system: &'a S, y0: [f64; N], sample_rate: f64) -> Self {
        let substeps = method.substeps.unwrap_or(1).max(1) as usize;
        let mut hist = [[0.0; N]; 6];
        hist[0] = system.derivative(&system.forcing(0.0), &y0);
        Stepper {
            system,
            substeps,
            h: 1.0 / (sample_rate * substeps as f64),
            sample_rate,
            forcing: vec![S::Forcing::default(); FORCING_BLOCK as usize * substeps + 1],
            y: y0,
            hist,
            newest: 0,
            start: StartSchedule::new(system),
            stats: IntegrationStats {
                derivative_evaluations: 1,
                ..IntegrationStats::default()
            },
        }
    }
}

impl<S: OdeSystem<N>, const N: usize> SampleStepper<N> for Stepper<'_, S, N> {
    fn state(&self) -> &[f64; N] {
        &self.y
    }

    fn derivative(&self) -> &[f64; N] {
        &self.hist[self.newest]
    }

    fn stats(&self) -> IntegrationStats {
        self.stats
    }

    fn advance(&mut self, j: u64) {
        let (system, s, h) = (self.system, self.substeps, self.h);
        let t = j as f64 / self.sample_rate;
        let in_block = (j % FORCING_BLOCK) as usize;
        if in_block == 0 {
            system.forcing_on_grid(t, h, &mut self.forcing);
        }
        let y = &mut self.y;
        for i in 0..s {
            let end = &self.forcing[in_block * s + i + 1];
            let t_step = t + i as f64 * h;
            if self.start.rk4_step(system, t_step, h) {
                *y = rk4_start(
                    system,
                    *y,
                    self.hist[self.newest],
                    t_step,
                    h,
                    end,
                    START_SUBSTEPS,
                );
                self.stats.derivative_evaluations += 4 * START_SUBSTEPS as u64 - 1;
            } else {
                let hist = &self.hist;
                let f: [&[f64; N]; 6] = std::array::from_fn(|m| &hist[(self.newest + m) % 6]);
                let mut predicted = *y;
                for n in 0..N {
                    predicted[n] += h
                        * (AB[0] * f[0][n]
                            + AB[1] * f[1][n]
                            + AB[2] * f[2][n]
                            + AB[3] * f[3][n]
                            + AB[4] * f[4][n]
                            + AB[5] * f[5][n]);
                }
                let fp = system.derivative(end, &predicted);
                for n in 0..N {
                    y[n] += h
                        * (AM[0] * fp[n]
                            + AM[1] * f[0][n]
                            + AM[2] * f[1][n]
                            + AM[3] * f[2][n]
                            + AM[4] * f[3][n]
                            + AM[5] * f[4][n]);
                }
                self.stats.derivative_evaluations += 1;
            }
            self.newest = (self.newest + 5) % 6;
            self.hist[self.newest] = system.derivative(end, y);
            self.stats.derivative_evaluations += 1;
        }
        self.stats.steps += s as u64;
    }
}

/// One step of `h` from `(t, y)` with derivative `f0` by RK4 with `substeps` substeps
/// ([`START_SUBSTEPS`] for ABM6), the excitations at the inner instants evaluated directly
/// (`end` at `t + h`).
pub(super) fn rk4_start<S: OdeSystem<N>, const N: usize>(
    system: &S,
    mut y: [f64; N],
    f0: [f64; N],
    t: f64,
    h: f64,
    end: &S::Forcing,
    substeps: usize,
) -> [f64; N] {
    let dt = h / substeps as f64;
    let mut k1 = f0;
    for i in 0..substeps {
        let t0 = t + i as f64 * dt;
        let mid = system.forcing(t0 + 0.5 * dt);
        let last = i + 1 == substeps;
        let stop = if last { *end } else { system.forcing(t0 + dt) };
        let k2 = system.derivative(&mid, &axpy(&y, 0.5 * dt, &k1));
        let k3 = system.derivative(&mid, &axpy(&y, 0.5 * dt, &k2));
        let k4 = system.derivative(&stop, &axpy(&y, dt, &k3));
        for n in 0..N {
            y[n] += dt / 6.0 * (k1[n] + 2.0 * (k2[n] + k3[n]) + k4[n]);
        }
        if !last {
            k1 = system.derivative(&stop, &y);
        }
    }
    y
}
