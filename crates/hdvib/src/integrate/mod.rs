//! Time integration of first-order systems `ẏ = f(t, y)` sampled on a uniform grid.
//!
//! - [`rk4`]: classical fixed-step Runge-Kutta 4, an integer number of substeps per output sample
//!   (the paper's method, Sec. 5.2).
//! - [`dopri5`]: adaptive Dormand-Prince 5(4) with error control and 4th-order dense output at the
//!   sample instants (Hairer, Nørsett & Wanner, *Solving ODEs I*, II.5).
//! - [`abm6`]: Adams–Bashforth–Moulton 6 in PECE mode, fixed steps (two evaluations per step,
//!   the excitations at the steps' instants only).
//! - [`eabm6`]: exponential Adams–Bashforth–Moulton 6 (PECE), fixed steps: a constant linear
//!   part integrated exactly through matrix exponentials, the rest by ABM6's polynomials, so a
//!   stiff mode sets no step (one evaluation of the excitations per step).
//!
//! A system separates its time-dependent inputs ([`OdeSystem::forcing`]) from the state map
//! ([`OdeSystem::derivative`]) so an integrator evaluates the excitations once per distinct time
//! (RK4's two middle stages share one). Every method is an [`Integrator`]: it checks its own
//! settings and its stability for the system's fastest mode ([`Integrator::check`]), integrates
//! over a [`SampleGrid`] calling an [`Observer`] at each sample, and reports failures in its own
//! terms ([`IntegrationError`]); [`Solver`] is the choice between them. Both stop with
//! [`IntegrationError::NonFinite`] when the state stops being finite.

pub mod abm6;
pub mod dopri5;
pub mod eabm6;
pub mod rk4;
pub mod test_problems;

pub use abm6::{Abm6, ABM6_STABILITY_LIMIT, ABM6_TRANSIENT_LIMIT};
pub use dopri5::Dopri5;
pub use eabm6::{Eabm6, EABM6_GROWTH_LIMIT, EABM6_MAX_AUTO_STEPS, EABM6_TRANSIENT_LIMIT};
pub use rk4::{Rk4, RK4_STABILITY_LIMIT};

use std::ops::ControlFlow;

use crate::error::IntegrationError;

/// A time integration method for first-order systems sampled on a uniform grid.
pub trait Integrator {
    /// Short name, e.g. `rk4`.
    fn name(&self) -> &'static str;

    /// Checks the method's settings, and that it is stable when sampling at `sample_rate` (Hz)
    /// a system whose fastest mode has angular frequency `omega_max` (rad/s).
    fn check(&self, omega_max: f64, sample_rate: f64) -> Result<(), IntegrationError>;

    /// Integrates `system` from `y0` at `t = 0`, calling `observer` at every instant of `grid`
    /// with the state and its derivative.
    fn integrate<S: OdeSystem<N>, const N: usize>(
        &self,
        system: &S,
        y0: [f64; N],
        grid: SampleGrid,
        observer: &mut impl Observer<N>,
    ) -> Result<IntegrationStats, IntegrationError>;
}

/// The integration method and its settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solver {
    /// Classical fixed-step Runge-Kutta 4 (the paper's method).
    Rk4(Rk4),
    /// Adaptive Dormand-Prince 5(4) with dense output.
    Dopri5(Dopri5),
    /// Adams–Bashforth–Moulton 6 (PECE), fixed steps.
    Abm6(Abm6),
    /// Exponential Adams–Bashforth–Moulton 6 (PECE), fixed steps.
    Eabm6(Eabm6),
}

impl Solver {
    /// This solver with what it leaves to the system chosen for a system whose fastest mode has
    /// angular frequency `omega_max` (rad/s), sampled at `sample_rate` (Hz): the steps of
    /// [`Abm6`] when not given ([`Abm6::for_mode`]); the other methods as they are.
    pub fn for_mode(self, omega_max: f64, sample_rate: f64) -> Solver {
        match self {
            Solver::Abm6(m) => Solver::Abm6(m.for_mode(omega_max, sample_rate)),
            other => other,
        }
    }

    /// Fixed steps per output sample (`None` for the adaptive method, or steps not yet chosen).
    pub fn steps_per_sample(&self) -> Option<u32> {
        match self {
            Solver::Rk4(m) => Some(m.substeps),
            Solver::Abm6(m) => m.substeps,
            Solver::Eabm6(m) => m.substeps,
            Solver::Dopri5(_) => None,
        }
    }
}

impl Integrator for Solver {
    fn name(&self) -> &'static str {
        match self {
            Solver::Rk4(m) => m.name(),
            Solver::Dopri5(m) => m.name(),
            Solver::Abm6(m) => m.name(),
            Solver::Eabm6(m) => m.name(),
        }
    }

    fn check(&self, omega_max: f64, sample_rate: f64) -> Result<(), IntegrationError> {
        match self {
            Solver::Rk4(m) => m.check(omega_max, sample_rate),
            Solver::Dopri5(m) => m.check(omega_max, sample_rate),
            Solver::Abm6(m) => m.check(omega_max, sample_rate),
            Solver::Eabm6(m) => m.check(omega_max, sample_rate),
        }
    }

    fn integrate<S: OdeSystem<N>, const N: usize>(
        &self,
        system: &S,
        y0: [f64; N],
        grid: SampleGrid,
        observer: &mut impl Observer<N>,
    ) -> Result<IntegrationStats, IntegrationError> {
        match self {
            Solver::Rk4(m) => m.integrate(system, y0, grid, observer),
            Solver::Dopri5(m) => m.integrate(system, y0, grid, observer),
            Solver::Abm6(m) => m.integrate(system, y0, grid, observer),
            Solver::Eabm6(m) => m.integrate(system, y0, grid, observer),
        }
    }
}

/// A system of `N` first-order ODEs `ẏ = f(t, y)`.
pub trait OdeSystem<const N: usize> {
    /// Everything the derivative needs that depends on time only.
    type Forcing: Copy + Default;
    /// The time-dependent inputs at time `t` (s).
    fn forcing(&self, t: f64) -> Self::Forcing;
    /// The inputs at the uniform times `t0 + j·dt`, `j = 0..out.len()`. The default calls
    /// [`OdeSystem::forcing`] at each; a system may do it faster (e.g. by rotating phasors), equal
    /// to rounding. The RK4 driver calls it once per output sample.
    fn forcing_on_grid(&self, t0: f64, dt: f64, out: &mut [Self::Forcing]) {
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.forcing(t0 + j as f64 * dt);
        }
    }
    /// `ẏ` for state `y` under `forcing`.
    fn derivative(&self, forcing: &Self::Forcing, y: &[f64; N]) -> [f64; N];
    /// Name of state component `i`, for error messages.
    fn state_name(&self, i: usize) -> String {
        format!("y[{i}]")
    }
    /// `K` when the first `K` equations are `ẏᵣ = yᵣ₊ₖ` exactly (a second-order system whose
    /// state is `[q, q̇]`, with `K = N/2`), else 0 (the default). An exponential integrator about
    /// a linear part with those rows ([`Eabm6`]) then knows that they leave nothing to the rest
    /// and skips them; the numbers are the same.
    fn kinematic_rows(&self) -> usize {
        0
    }
    /// The first time after `t` (s) at which the inputs' time derivatives jump (the joins of a
    /// speed profile's pieces, say), or `f64::INFINITY` (the default: smooth). A multistep
    /// method restarts its history there ([`Abm6`]).
    fn next_kink(&self, _t: f64) -> f64 {
        f64::INFINITY
    }
}

/// The Jacobian `∂f/∂y` of `system` at time `t` (row-major), by differences of unit steps from
/// `y = 0`: exact to rounding for a system affine in the state, such as the drive's subsystems.
pub fn jacobian_at<S: OdeSystem<N>, const N: usize>(system: &S, t: f64) -> [[f64; N]; N] {
    affine_at(system, t).1
}

/// `(f(t, 0), ∂f/∂y)` of `system` at time `t`: the constant term and the Jacobian (row-major,
/// as [`jacobian_at`]) of `f(t, y) = f(t, 0) + J y` for a system affine in the state.
pub fn affine_at<S: OdeSystem<N>, const N: usize>(system: &S, t: f64) -> ([f64; N], [[f64; N]; N]) {
    let forcing = system.forcing(t);
    let base = system.derivative(&forcing, &[0.0; N]);
    let mut jacobian = [[0.0; N]; N];
    for k in 0..N {
        let mut y = [0.0; N];
        y[k] = 1.0;
        let d = system.derivative(&forcing, &y);
        for r in 0..N {
            jacobian[r][k] = d[r] - base[r];
        }
    }
    (base, jacobian)
}

/// The output instants: `t_k = (first + k) / sample_rate` for `k = 0..samples`; integration
/// starts at `t = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleGrid {
    /// Samples per second, Hz.
    pub sample_rate: f64,
    /// Index on the grid of the first output sample (the settle time is `first / sample_rate`).
    pub first: u64,
    /// Number of output samples.
    pub samples: usize,
}

impl SampleGrid {
    /// Time of output sample `k`, s.
    #[inline]
    pub fn time(&self, k: usize) -> f64 {
        (self.first + k as u64) as f64 / self.sample_rate
    }
}

/// Counts of the work an integration did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct IntegrationStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive methods only).
    pub rejected: u64,
    /// Evaluations of the derivative.
    pub derivative_evaluations: u64,
    /// The fixed steps per sample, when the integrator chose them for the system (ABM6 with
    /// `substeps` not given); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps_per_sample: Option<u32>,
}

/// Receives each output sample: its index `k`, time `t`, state `y` and derivative `ẏ`. Returning
/// `ControlFlow::Break` stops the integration with [`IntegrationError::Stopped`].
pub trait Observer<const N: usize> {
    /// Called once per output sample, in order.
    fn sample(&mut self, k: usize, t: f64, y: &[f64; N], dydt: &[f64; N]) -> ControlFlow<()>;

    /// Called now and then while the integration settles before the first sample (at time `t`,
    /// s): every [`SETTLING_CALL`] sample intervals for RK4, every [`SETTLING_CALL`] steps for
    /// Dormand-Prince, so that a long settling can be stopped (`Break`). Continues by default.
    fn settling(&mut self, _t: f64) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// How often [`Observer::settling`] is called: every this many sample intervals or steps.
pub const SETTLING_CALL: u64 = 4096;

impl<const N: usize, F: FnMut(usize, f64, &[f64; N], &[f64; N]) -> ControlFlow<()>> Observer<N>
    for F
{
    fn sample(&mut self, k: usize, t: f64, y: &[f64; N], dydt: &[f64; N]) -> ControlFlow<()> {
        self(k, t, y, dydt)
    }
}

/// The error for the first non-finite component of `y`, if any.
pub(crate) fn check_finite<S: OdeSystem<N>, const N: usize>(
    system: &S,
    t: f64,
    y: &[f64; N],
) -> Result<(), IntegrationError> {
    // One pass over the state: a sum is non-finite iff some term is (or two infinities cancel,
    // which also produces NaN).
    if y.iter().sum::<f64>().is_finite() {
        return Ok(());
    }
    let i = y.iter().position(|v| !v.is_finite()).unwrap_or(0);
    Err(IntegrationError::NonFinite {
        time: t,
        state: system.state_name(i),
        value: y[i],
    })
}

#[inline]
pub(crate) fn axpy<const N: usize>(y: &[f64; N], h: f64, k: &[f64; N]) -> [f64; N] {
    let mut out = *y;
    for i in 0..N {
        out[i] += h * k[i];
    }
    out
}

/// The checks of a fixed-step method: `substeps >= 1`, and `ω_max h <= limit` for the step
/// `h = 1/(sample_rate·substeps)` ([`IntegrationError::Unstable`] says the substeps that would do).
pub(crate) fn check_fixed_step(
    method: &'static str,
    substeps: u32,
    omega_max: f64,
    sample_rate: f64,
    limit: f64,
) -> Result<(), IntegrationError> {
    if substeps == 0 {
        return Err(IntegrationError::Setting {
            setting: "substeps",
            value: "0".to_string(),
            expected: "must be >= 1".to_string(),
        });
    }
    let h = 1.0 / (sample_rate * substeps as f64);
    if omega_max * h > limit {
        return Err(IntegrationError::Unstable {
            method,
            step: h,
            mode_hz: omega_max / std::f64::consts::TAU,
            omega_h: omega_max * h,
            limit,
            steps: substeps,
            steps_needed: (omega_max / (limit * sample_rate)).ceil(),
        });
    }
    Ok(())
}

/// What a fixed-step integrator does at grid instant `j` (time `t`) with state `y` and
/// derivative `dydt`: checks the state is finite, hands a sample to `observer` (from
/// `grid.first` on) or calls its settling hook every [`SETTLING_CALL`] instants before;
/// an error when the state is not finite or the observer stops the run.
pub(crate) fn visit<S: OdeSystem<N>, const N: usize>(
    system: &S,
    grid: &SampleGrid,
    observer: &mut impl Observer<N>,
    j: u64,
    (y, dydt): (&[f64; N], &[f64; N]),
) -> Result<(), IntegrationError> {
    check_finite(system, j as f64 / grid.sample_rate, y)?;
    hand_over(grid, observer, j, (y, dydt))
}

/// [`visit`] without the check of the state.
pub(crate) fn hand_over<const N: usize>(
    grid: &SampleGrid,
    observer: &mut impl Observer<N>,
    j: u64,
    (y, dydt): (&[f64; N], &[f64; N]),
) -> Result<(), IntegrationError> {
    let t = j as f64 / grid.sample_rate;
    let stopped = if j >= grid.first {
        observer
            .sample((j - grid.first) as usize, t, y, dydt)
            .is_break()
    } else {
        j.is_multiple_of(SETTLING_CALL) && observer.settling(t).is_break()
    };
    if stopped {
        return Err(IntegrationError::Stopped { time: t });
    }
    Ok(())
}

/// A fixed-step integration of one system advanced one output sample at a time, which
/// [`drive`] runs alone and [`integrate_split`] runs two of in lock-step.
pub(crate) trait SampleStepper<const N: usize> {
    /// The state at the current sample.
    fn state(&self) -> &[f64; N];
    /// `ẏ` at the current sample.
    fn derivative(&self) -> &[f64; N];
    /// The work done so far.
    fn stats(&self) -> IntegrationStats;
    /// From sample `j` to sample `j + 1`.
    fn advance(&mut self, j: u64);
}

/// The stepper of a fixed-step multistep or exponential `solver` ([`Abm6`], its steps chosen;
/// [`Eabm6`] about the linear part `linear`) for `system` from `y0`, at `sample_rate` (Hz).
/// Refuses the other methods, which are not run in lock-step.
pub(crate) fn sample_stepper<'s, S: OdeSystem<N>, const N: usize>(
    solver: Solver,
    system: &'s S,
    linear: &[[f64; N]; N],
    y0: [f64; N],
    sample_rate: f64,
) -> Result<Box<dyn SampleStepper<N> + 's>, IntegrationError> {
    match solver {
        Solver::Abm6(m) => {
            m.check(0.0, sample_rate)?;
            Ok(Box::new(abm6::Stepper::new(m, system, y0, sample_rate)))
        }
        Solver::Eabm6(m) => Ok(Box::new(eabm6::Eabm6Stepper::new(
            m,
            system,
            linear,
            y0,
            sample_rate,
        )?)),
        other => Err(IntegrationError::Setting {
            setting: "method",
            value: other.name().to_string(),
            expected: "abm6 or eabm6 to integrate two systems in lock-step".to_string(),
        }),
    }
}

/// Runs `stepper` (of `system`, at its initial state) over `grid`, handing each sample to
/// `observer`.
pub(crate) fn drive<S: OdeSystem<N>, const N: usize>(
    stepper: &mut impl SampleStepper<N>,
    system: &S,
    grid: SampleGrid,
    observer: &mut impl Observer<N>,
) -> Result<IntegrationStats, IntegrationError> {
    if grid.samples == 0 {
        return Ok(IntegrationStats::default());
    }
    let last_sample = grid.first + grid.samples as u64 - 1;
    for j in 0..=last_sample {
        visit(
            system,
            &grid,
            observer,
            j,
            (stepper.state(), stepper.derivative()),
        )?;
        if j == last_sample {
            break;
        }
        stepper.advance(j);
    }
    Ok(stepper.stats())
}

/// Integrates two independent systems `a` (state of `NA`) and `b` (of `NB`) in lock-step on this
/// thread, each by its own stepper (`first`, `second`, which start from the initial states),
/// calling `observer` at every
/// output sample with their states and derivatives side by side (`a`'s first; `NA + NB = N`).
/// Each system's numbers are those of integrating it alone, to the bit. Returns the work of
/// each.
pub(crate) fn integrate_split<A, B, const NA: usize, const NB: usize, const N: usize>(
    (first, a): (&mut dyn SampleStepper<NA>, &A),
    (second, b): (&mut dyn SampleStepper<NB>, &B),
    grid: SampleGrid,
    observer: &mut impl Observer<N>,
) -> Result<(IntegrationStats, IntegrationStats), IntegrationError>
where
    A: OdeSystem<NA>,
    B: OdeSystem<NB>,
{
    assert_eq!(NA + NB, N, "the observer's state holds both systems'");
    if grid.samples == 0 {
        return Ok(Default::default());
    }
    let last_sample = grid.first + grid.samples as u64 - 1;
    let (mut y, mut f) = ([0.0; N], [0.0; N]);
    for j in 0..=last_sample {
        let t = j as f64 / grid.sample_rate;
        check_finite(a, t, first.state())?;
        check_finite(b, t, second.state())?;
        y[..NA].copy_from_slice(first.state());
        y[NA..].copy_from_slice(second.state());
        f[..NA].copy_from_slice(first.derivative());
        f[NA..].copy_from_slice(second.derivative());
        hand_over(&grid, observer, j, (&y, &f))?;
        if j == last_sample {
            break;
        }
        first.advance(j);
        second.advance(j);
    }
    Ok((first.stats(), second.stats()))
}
