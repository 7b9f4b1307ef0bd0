//! Classical fixed-step Runge-Kutta 4 with `substeps` steps per output sample.

use std::ops::ControlFlow;

use super::{axpy, check_finite, IntegrationStats, Observer, OdeSystem, SampleGrid};
use crate::error::IntegrationError;

/// Integrates `system` from `y0` at `t = 0` over `grid` with step `h = 1/(sample_rate·substeps)`,
/// calling `observer` at every output sample with the state and its derivative (the derivative at
/// a sample is the next step's first stage, so it costs nothing extra).
///
/// The excitations are evaluated twice per step (at `t + h/2`, shared by stages 2 and 3, and at
/// `t + h`); times are computed as `i·h` from the step index, so they do not drift.
pub fn integrate<S: OdeSystem<N>, const N: usize>(
    system: &S,
    y0: [f64; N],
    grid: SampleGrid,
    substeps: u32,
    observer: &mut impl Observer<N>,
) -> Result<IntegrationStats, IntegrationError> {
    assert!(substeps >= 1, "substeps must be >= 1");
    let substeps = u64::from(substeps);
    let h = 1.0 / (grid.sample_rate * substeps as f64);
    let mut stats = IntegrationStats::default();
    if grid.samples == 0 {
        return Ok(stats);
    }
    let last_sample = grid.first + grid.samples as u64 - 1;
    let total_steps = last_sample * substeps;

    let mut y = y0;
    let mut k1 = system.derivative(&system.forcing(0.0), &y);
    stats.derivative_evaluations += 1;
    let mut step: u64 = 0;
    loop {
        if step % substeps == 0 {
            let j = step / substeps;
            let t = j as f64 / grid.sample_rate;
            check_finite(system, t, &y)?;
            if j >= grid.first {
                let k = (j - grid.first) as usize;
                if let ControlFlow::Break(()) = observer.sample(k, t, &y, &k1) {
                    return Err(IntegrationError::Stopped { time: t });
                }
            }
        }
        if step == total_steps {
            break;
        }
        let t = step as f64 * h;
        let t_end = (step + 1) as f64 * h;
        let mid = system.forcing(t + 0.5 * h);
        let end = system.forcing(t_end);
        let k2 = system.derivative(&mid, &axpy(&y, 0.5 * h, &k1));
        let k3 = system.derivative(&mid, &axpy(&y, 0.5 * h, &k2));
        let k4 = system.derivative(&end, &axpy(&y, h, &k3));
        let h6 = h / 6.0;
        for i in 0..N {
            y[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        k1 = system.derivative(&end, &y);
        stats.derivative_evaluations += 4;
        stats.steps += 1;
        step += 1;
    }
    Ok(stats)
}
