//! Classical fixed-step Runge-Kutta 4 with `substeps` steps per output sample.

use super::{
    axpy, check_fixed_step, visit, IntegrationStats, Integrator, Observer, OdeSystem, SampleGrid,
};
use crate::error::IntegrationError;

/// RK4 is stable for an undamped mode while `ω h < 2√2 ≈ 2.83`; [`Rk4::check`] keeps a margin
/// for the time variation of the stiffnesses about their means.
pub const RK4_STABILITY_LIMIT: f64 = 2.6;

/// Classical Runge-Kutta 4 with `substeps` fixed steps per output sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rk4 {
    /// Steps per output sample, at least 1 (the simulator's default is 12, docs/model.md §9).
    pub substeps: u32,
}

impl Integrator for Rk4 {
    fn name(&self) -> &'static str {
        "rk4"
    }

    /// Refuses `substeps = 0`, and a step `h = 1/(sample_rate·substeps)` with
    /// `ω_max h > RK4_STABILITY_LIMIT` ([`IntegrationError::Unstable`], which says the substeps
    /// that would do).
    fn check(&self, omega_max: f64, sample_rate: f64) -> Result<(), IntegrationError> {
        check_fixed_step(
            "RK4",
            self.substeps,
            omega_max,
            sample_rate,
            RK4_STABILITY_LIMIT,
        )
    }

    /// Integrates with step `h = 1/(sample_rate·substeps)`, calling `observer` at every output
    /// sample with the state and its derivative (the derivative at a sample is the next step's
    /// first stage, so it costs nothing extra).
    ///
    /// The excitations are needed at the half-step instants only; they are asked for once per
    /// output sample, for the `2·substeps + 1` instants of the sample interval, with
    /// [`OdeSystem::forcing_on_grid`] (stages 2 and 3 share the midpoint, a step's end is the next
    /// step's start). Sample times are `k / sample_rate` from the integer index, so they do not
    /// drift.
    fn integrate<S: OdeSystem<N>, const N: usize>(
        &self,
        system: &S,
        y0: [f64; N],
        grid: SampleGrid,
        observer: &mut impl Observer<N>,
    ) -> Result<IntegrationStats, IntegrationError> {
        // The settings only: the stability for a mode is the caller's check (it knows the mode).
        self.check(0.0, grid.sample_rate)?;
        let s = self.substeps as usize;
        let h = 1.0 / (grid.sample_rate * s as f64);
        let mut stats = IntegrationStats::default();
        if grid.samples == 0 {
            return Ok(stats);
        }
        let last_sample = grid.first + grid.samples as u64 - 1;
        let mut forcing = vec![S::Forcing::default(); 2 * s + 1];

        let mut y = y0;
        let mut k1 = system.derivative(&system.forcing(0.0), &y);
        stats.derivative_evaluations += 1;
        let h6 = h / 6.0;
        for j in 0..=last_sample {
            let t = j as f64 / grid.sample_rate;
            visit(system, &grid, observer, j, (&y, &k1))?;
            if j == last_sample {
                break;
            }
            system.forcing_on_grid(t, 0.5 * h, &mut forcing);
            for i in 0..s {
                let (mid, end) = (&forcing[2 * i + 1], &forcing[2 * i + 2]);
                let k2 = system.derivative(mid, &axpy(&y, 0.5 * h, &k1));
                let k3 = system.derivative(mid, &axpy(&y, 0.5 * h, &k2));
                let k4 = system.derivative(end, &axpy(&y, h, &k3));
                for n in 0..N {
                    y[n] += h6 * (k1[n] + 2.0 * (k2[n] + k3[n]) + k4[n]);
                }
                k1 = system.derivative(end, &y);
            }
            stats.derivative_evaluations += 4 * s as u64;
            stats.steps += s as u64;
        }
        Ok(stats)
    }
}
