//! Classical fixed-step Runge-Kutta 4 with `substeps` steps per output sample.

use std::ops::ControlFlow;

use super::{axpy, check_finite, IntegrationStats, Observer, OdeSystem, SampleGrid};
use crate::error::IntegrationError;

/// Integrates `system` from `y0` at `t = 0` over `grid` with step `h = 1/(sample_rate·substeps)`,
/// calling `observer` at every output sample with the state and its derivative (the derivative at
/// a sample is the next step's first stage, so it costs nothing extra).
///
/// The excitations are needed at the half-step instants only; they are asked for once per output
/// sample, for the `2·substeps + 1` instants of the sample interval, with
/// [`OdeSystem::forcing_on_grid`] (stages 2 and 3 share the midpoint, a step's end is the next
/// step's start). Sample times are `k / sample_rate` from the integer index, so they do not drift.
pub fn integrate<S: OdeSystem<N>, const N: usize>(
    system: &S,
    y0: [f64; N],
    grid: SampleGrid,
    substeps: u32,
    observer: &mut impl Observer<N>,
) -> Result<IntegrationStats, IntegrationError> {
    assert!(substeps >= 1, "substeps must be >= 1");
    let s = substeps as usize;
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
        check_finite(system, t, &y)?;
        if j >= grid.first {
            let k = (j - grid.first) as usize;
            if let ControlFlow::Break(()) = observer.sample(k, t, &y, &k1) {
                return Err(IntegrationError::Stopped { time: t });
            }
        }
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
