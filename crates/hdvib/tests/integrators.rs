//! The integrators against the closed-form damped, harmonically forced oscillator, their
//! observed orders of convergence, ABM6's stability bound, and the exponential ABM6 on a stiff
//! oscillator with a varying stiffness.

use std::ops::ControlFlow;

use hdvib::integrate::test_problems::{DampedOscillator, ParametricOscillator};
use hdvib::integrate::{
    Abm6, Dopri5, Eabm6, Integrator, Rk4, SampleGrid, Solver, ABM6_STABILITY_LIMIT,
};

const OSC: DampedOscillator = DampedOscillator {
    mass: 1.0,
    damping: 2.0 * 0.05 * 62.83185307179586, // ζ = 0.05 at 10 Hz
    stiffness: 62.83185307179586 * 62.83185307179586,
    force: 1.0,
    force_hz: 3.0,
};
const X0: f64 = 1e-3;
const V0: f64 = -0.02;

/// Largest |x − exact| over the samples, and the largest |x| for scale.
fn max_error(
    run: impl FnOnce(&mut dyn FnMut(usize, f64, &[f64; 2], &[f64; 2]) -> ControlFlow<()>),
) -> (f64, f64, usize) {
    let mut err: f64 = 0.0;
    let mut peak: f64 = 0.0;
    let mut count = 0;
    run(&mut |_, t, y, dydt| {
        let exact = OSC.exact(t, X0, V0);
        err = err.max((y[0] - exact[0]).abs());
        peak = peak.max(exact[0].abs());
        // The derivative passed to the observer is the state's true derivative.
        let a = (OSC.force * (std::f64::consts::TAU * OSC.force_hz * t).cos()
            - OSC.damping * y[1]
            - OSC.stiffness * y[0])
            / OSC.mass;
        assert!((dydt[1] - a).abs() <= 1e-12 * a.abs().max(1.0));
        count += 1;
        ControlFlow::Continue(())
    });
    (err, peak, count)
}

fn grid(sample_rate: f64, samples: usize) -> SampleGrid {
    SampleGrid {
        sample_rate,
        first: 0,
        samples,
    }
}

fn rk4_error(substeps: u32) -> f64 {
    let (e, peak, n) = max_error(|obs| {
        let mut obs = |k: usize, t: f64, y: &[f64; 2], d: &[f64; 2]| obs(k, t, y, d);
        Rk4 { substeps }
            .integrate(&OSC, [X0, V0], grid(200.0, 401), &mut obs)
            .unwrap();
    });
    assert_eq!(n, 401);
    e / peak
}

#[test]
fn rk4_matches_closed_form() {
    // RK4's leading error on an oscillator is the phase error ω t (ω h)⁵ / (120 h) per unit time:
    // over t = 2 s at ω = 2π·10 rad/s and h = 1/1600 s it is 2.5e-6 of the amplitude at most.
    let omega = (OSC.stiffness / OSC.mass).sqrt();
    let h = 1.0 / 1600.0;
    let bound = omega * 2.0 * (omega * h).powi(4) / 120.0;
    let e = rk4_error(8);
    assert!(
        e < bound,
        "relative error {e:e} above the RK4 error bound {bound:e}"
    );
    assert!(
        e > bound * 1e-3,
        "error {e:e} implausibly small against {bound:e}: is the oracle used?"
    );
}

#[test]
fn rk4_converges_with_order_four() {
    let errors: Vec<f64> = [2, 4, 8, 16].map(rk4_error).to_vec();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (order - 4.0).abs() <= 0.2,
            "observed order {order:.3} from errors {errors:?}"
        );
    }
}

fn abm6_error(substeps: u32) -> f64 {
    let (e, peak, n) = max_error(|obs| {
        let mut obs = |k: usize, t: f64, y: &[f64; 2], d: &[f64; 2]| obs(k, t, y, d);
        Abm6 {
            substeps: Some(substeps),
        }
        .integrate(&OSC, [X0, V0], grid(200.0, 401), &mut obs)
        .unwrap();
    });
    assert_eq!(n, 401);
    e / peak
}

#[test]
fn abm6_converges_with_order_six() {
    let errors: Vec<f64> = [4, 8, 16].map(abm6_error).to_vec();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (order - 6.0).abs() <= 0.3,
            "observed order {order:.3} from errors {errors:?}"
        );
    }
    // At RK4's steps, a quarter of its evaluations buy 100 times the accuracy here.
    let (abm6, rk4) = (abm6_error(8), rk4_error(8));
    assert!(abm6 < 1e-2 * rk4, "abm6 {abm6:e}, rk4 {rk4:e}");
}

/// EABM6's largest error of `x` (of its peak) on [`OSC`] forced at `force_hz` instead.
fn eabm6_error(substeps: u32, force_hz: f64) -> f64 {
    let system = DampedOscillator { force_hz, ..OSC };
    let mut err: f64 = 0.0;
    let mut peak: f64 = 0.0;
    Eabm6 {
        substeps: Some(substeps),
    }
    .integrate(
        &system,
        [X0, V0],
        grid(200.0, 401),
        &mut |_, t, y: &[f64; 2], _: &[f64; 2]| {
            let exact = system.exact(t, X0, V0);
            err = err.max((y[0] - exact[0]).abs());
            peak = peak.max(exact[0].abs());
            ControlFlow::Continue(())
        },
    )
    .unwrap();
    err / peak
}

#[test]
fn eabm6_converges_with_order_six() {
    // About the oscillator's own linear part the rest is the force alone: the polynomials
    // interpolate it with order 6.
    // Forced at 40 Hz against 200 Hz samples (at 3 Hz the errors are at rounding already).
    let errors: Vec<f64> = [2, 4, 8].map(|s| eabm6_error(s, 40.0)).to_vec();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        // Measured 6.0 and 6.5.
        assert!(
            (5.7..=6.8).contains(&order),
            "observed order {order:.3} from errors {errors:?}"
        );
    }
    // The free response is exact, so only the forced one errs: ahead of ABM6 at equal steps.
    let (eabm6, abm6) = (eabm6_error(8, OSC.force_hz), abm6_error(8));
    assert!(eabm6 < abm6, "eabm6 {eabm6:e}, abm6 {abm6:e}");
}

#[test]
fn eabm6_carries_the_free_response_exactly_at_any_step() {
    // ωh = 3: ABM6 (bound 0.527) and RK4 (2.83) would blow up; after the five RK4 start steps
    // the exponential method propagates the free response as the closed form does.
    let free = DampedOscillator { force: 0.0, ..OSC };
    let omega = (free.stiffness / free.mass).sqrt();
    let sample_rate = omega / 3.0;
    let mut start = None;
    let mut worst: f64 = 0.0;
    Eabm6 { substeps: Some(1) }
        .integrate(
            &free,
            [X0, V0],
            grid(sample_rate, 2001),
            &mut |k: usize, t: f64, y: &[f64; 2], _: &[f64; 2]| {
                match start {
                    None if k == 5 => start = Some((t, *y)),
                    Some((t5, y5)) => {
                        let exact = free.exact(t - t5, y5[0], y5[1]);
                        worst = worst.max((y[0] - exact[0]).abs() / y5[0].hypot(y5[1] / omega));
                    }
                    None => {}
                }
                ControlFlow::Continue(())
            },
        )
        .unwrap();
    assert!(worst <= 1e-12, "{worst:e}");
}

/// The parametric oscillator of the drive's torsion in miniature: a 3 kHz mode (`ωh = 3.8` at
/// 5 kHz), lightly damped (ζ = 0.02), forced at 150 Hz, whose stiffness varies by
/// `±stiffness_variation` at 40 Hz.
fn parametric(stiffness_variation: f64) -> ParametricOscillator {
    ParametricOscillator {
        mean: DampedOscillator {
            mass: 1.0,
            damping: 2.0 * 0.02 * 18_849.6,
            stiffness: 18_849.6 * 18_849.6,
            force: 1.0,
            force_hz: 150.0,
        },
        stiffness_variation,
        variation_hz: 40.0,
    }
}

const PARAMETRIC_RATE: f64 = 5_000.0;

/// The mean linear part of [`parametric`].
fn mean_linear(system: &ParametricOscillator) -> [[f64; 2]; 2] {
    let m = &system.mean;
    [[0.0, 1.0], [-m.stiffness / m.mass, -m.damping / m.mass]]
}

/// `x` of the parametric oscillator for 2000 samples: by EABM6 about its mean stiffness with
/// `eabm6` steps per sample, or by RK4 with `rk4_substeps`.
fn parametric_run(
    system: &ParametricOscillator,
    eabm6: Option<u32>,
    rk4_substeps: u32,
) -> Vec<f64> {
    let mut x = Vec::new();
    let mut record = |_: usize, _: f64, y: &[f64; 2], _: &[f64; 2]| {
        x.push(y[0]);
        ControlFlow::Continue(())
    };
    let grid = grid(PARAMETRIC_RATE, 2000);
    match eabm6 {
        Some(substeps) => Eabm6 {
            substeps: Some(substeps),
        }
        .integrate_about(system, &mean_linear(system), [0.0, 0.0], grid, &mut record)
        .unwrap(),
        None => Rk4 {
            substeps: rk4_substeps,
        }
        .integrate(system, [0.0, 0.0], grid, &mut record)
        .unwrap(),
    };
    x
}

/// The steps [`Eabm6::stable_for`] chooses for [`parametric`] frozen at 64 instants of its
/// variation's period, or its refusal of `given` steps.
fn parametric_steps(
    system: &ParametricOscillator,
    given: Option<u32>,
) -> Result<u32, hdvib::IntegrationError> {
    let frozen: Vec<(f64, [[f64; 2]; 2])> = (0..64)
        .map(|i| {
            let t = i as f64 / 64.0 / system.variation_hz;
            (t, hdvib::integrate::jacobian_at(system, t))
        })
        .collect();
    Eabm6 { substeps: given }
        .stable_for(&mean_linear(system), &frozen, PARAMETRIC_RATE)
        .map(|m| m.substeps.unwrap())
}

#[test]
fn eabm6_takes_a_stiff_oscillator_with_a_varying_stiffness_at_the_steps_it_chooses() {
    for variation in [0.02, 0.1] {
        let system = parametric(variation);
        let reference = parametric_run(&system, None, 256);
        let peak = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // The steady response: after 1000 samples (77 time constants of the mode's decay).
        let error = |x: &[f64]| {
            x[1000..]
                .iter()
                .zip(&reference[1000..])
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                / peak
        };
        let steps = parametric_steps(&system, None).unwrap();
        let (at_steps, at_twice) = (
            error(&parametric_run(&system, Some(steps), 0)),
            error(&parametric_run(&system, Some(2 * steps), 0)),
        );
        // The reference is converged: RK4 at half its substeps is within 1.3e-11.
        assert!(error(&parametric_run(&system, None, 128)) < 1e-10);
        if variation == 0.02 {
            // Measured: one step, 5.7e-7; two, 6.5e-9.
            assert_eq!(steps, 1);
            assert!(at_steps < 1e-6, "{at_steps:e}");
        } else {
            // ±10 % at ωh = 3.8 grows at one step (by 1.095 per step), so two are chosen
            // (8.3e-9, and 1.3e-10 at four); one step given is refused, naming two.
            assert_eq!(steps, 2);
            assert!(at_steps < 1e-7, "{at_steps:e}");
            match parametric_steps(&system, Some(1)) {
                Err(hdvib::IntegrationError::Grows {
                    growth,
                    steps_needed: Some(2),
                    ..
                }) => assert!(growth > 1.05, "{growth}"),
                other => panic!("{other:?}"),
            }
            // The frozen test is conservative: the varying system at one step does not blow up,
            // but it is 1.5e-5 off, 1800 times the two steps' error.
            let one = error(&parametric_run(&system, Some(1), 0));
            assert!(one > 100.0 * at_steps, "{one:e}");
        }
        assert!(at_twice < at_steps / 32.0, "{at_twice:e} vs {at_steps:e}");
    }
}

/// The amplitude of an undamped, unforced oscillator after `steps` ABM6 steps of `omega_h`.
fn abm6_amplitude_after(omega_h: f64, steps: usize) -> f64 {
    let free = DampedOscillator {
        mass: 1.0,
        damping: 0.0,
        stiffness: 1.0,
        force: 0.0,
        force_hz: 1.0,
    };
    let mut amplitude: f64 = 0.0;
    Abm6 { substeps: Some(1) }
        .integrate(
            &free,
            [1.0, 0.0],
            grid(1.0 / omega_h, steps),
            &mut |k: usize, _, y: &[f64; 2], _: &[f64; 2]| {
                if k + 200 >= steps {
                    amplitude = amplitude.max(y[0].hypot(y[1]));
                }
                ControlFlow::Continue(())
            },
        )
        .unwrap();
    amplitude
}

#[test]
fn abm6_is_stable_on_the_imaginary_axis_up_to_0_527() {
    // The PECE pair's bound (docs/model.md §9.12): bounded at ωh = 0.52, growing at 0.535.
    assert!(abm6_amplitude_after(0.40, 20_000) < 1.0 + 1e-6);
    assert!(abm6_amplitude_after(0.52, 20_000) < 1.01);
    assert!(abm6_amplitude_after(0.535, 20_000) > 10.0);
    const { assert!(ABM6_STABILITY_LIMIT < 0.8 * 0.527) };
    // The check refuses a step beyond the limit, naming the steps that would do; chosen steps
    // always pass.
    let omega = 0.5 * 51_200.0;
    let e = Abm6 { substeps: Some(1) }
        .check(omega, 51_200.0)
        .unwrap_err();
    assert!(e.to_string().starts_with("ABM6 with step"), "{e}");
    assert!(
        e.to_string().contains("use 2 or more steps per sample"),
        "{e}"
    );
    assert_eq!(Abm6::steps_for(omega, 51_200.0), 2);
    assert!(Abm6 { substeps: None }.check(1e7, 51_200.0).is_ok());
    assert_eq!(
        Abm6 { substeps: None }.for_mode(1e7, 51_200.0).substeps,
        Some(489)
    );
}

#[test]
fn dopri5_matches_closed_form_with_dense_output() {
    for (rtol, bound) in [(1e-6, 1e-5), (1e-10, 1e-8)] {
        let options = Dopri5 {
            rtol,
            atol: 1e-14,
            ..Default::default()
        };
        let mut stats = None;
        let (e, peak, n) = max_error(|obs| {
            let mut obs = |k: usize, t: f64, y: &[f64; 2], d: &[f64; 2]| obs(k, t, y, d);
            stats = Some(
                options
                    .integrate(&OSC, [X0, V0], grid(200.0, 401), &mut obs)
                    .unwrap(),
            );
        });
        assert_eq!(n, 401);
        assert!(
            e / peak < bound,
            "rtol {rtol:e}: relative error {:e}",
            e / peak
        );
        // Tighter tolerance must cost more steps: the error control is doing something.
        assert!(stats.unwrap().steps > 10);
    }
    let steps = |rtol: f64| {
        let options = Dopri5 {
            rtol,
            atol: 1e-14,
            ..Default::default()
        };
        options
            .integrate(
                &OSC,
                [X0, V0],
                grid(200.0, 401),
                &mut |_, _, _: &[f64; 2], _: &[f64; 2]| ControlFlow::Continue(()),
            )
            .unwrap()
            .steps
    };
    assert!(steps(1e-10) > 3 * steps(1e-6));
}

#[test]
fn a_blown_up_state_is_an_error_naming_time_and_state() {
    // RK4 far beyond its stability limit (ω h = 63 > 2.83) blows up; the error names the state.
    let stiff = DampedOscillator {
        stiffness: 1e12,
        damping: 0.0,
        ..OSC
    };
    let err = Rk4 { substeps: 1 }
        .integrate(
            &stiff,
            [X0, V0],
            grid(100.0, 100_000),
            &mut |_, _, _: &[f64; 2], _: &[f64; 2]| ControlFlow::Continue(()),
        )
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("integration blew up at t = "), "{err}");
    assert!(
        err.contains("state `x`") || err.contains("state `v`"),
        "{err}"
    );
}

#[test]
fn the_observer_can_stop_an_integration() {
    let err = Rk4 { substeps: 2 }
        .integrate(
            &OSC,
            [X0, V0],
            grid(200.0, 100),
            &mut |k, _, _: &[f64; 2], _: &[f64; 2]| {
                if k == 10 {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
        )
        .unwrap_err();
    assert!(err.to_string().contains("stopped by the caller"));
}

#[test]
fn step_counts_are_pinned() {
    // Pinned like diffsol's: a change to the step controller or the stage count shows up here.
    let mut counts = Vec::new();
    for rtol in [1e-6, 1e-10] {
        let options = Dopri5 {
            rtol,
            atol: 1e-14,
            ..Default::default()
        };
        let s = options
            .integrate(
                &OSC,
                [X0, V0],
                grid(200.0, 401),
                &mut |_, _, _: &[f64; 2], _: &[f64; 2]| ControlFlow::Continue(()),
            )
            .unwrap();
        counts.push(format!(
            "dopri5 rtol {rtol:e}: {} steps, {} rejected, {} evaluations",
            s.steps, s.rejected, s.derivative_evaluations
        ));
    }
    let fixed: [(&str, Solver); 3] = [
        ("rk4 8 substeps", Solver::Rk4(Rk4 { substeps: 8 })),
        ("abm6 4 substeps", Solver::Abm6(Abm6 { substeps: Some(4) })),
        (
            "eabm6 4 substeps",
            Solver::Eabm6(Eabm6 { substeps: Some(4) }),
        ),
    ];
    for (name, solver) in fixed {
        let s = solver
            .integrate(
                &OSC,
                [X0, V0],
                grid(200.0, 401),
                &mut |_, _, _: &[f64; 2], _: &[f64; 2]| ControlFlow::Continue(()),
            )
            .unwrap();
        counts.push(format!(
            "{name}: {} steps, {} evaluations",
            s.steps, s.derivative_evaluations
        ));
    }
    insta::assert_snapshot!(counts.join("\n"));
}

/// An observer that stops the run at its `stop_at`-th settling call.
struct StopWhileSettling {
    settling_calls: u32,
    stop_at: u32,
    samples: usize,
    last_settling_time: f64,
}

impl hdvib::integrate::Observer<2> for StopWhileSettling {
    fn sample(&mut self, _: usize, _: f64, _: &[f64; 2], _: &[f64; 2]) -> ControlFlow<()> {
        self.samples += 1;
        ControlFlow::Continue(())
    }

    fn settling(&mut self, t: f64) -> ControlFlow<()> {
        self.settling_calls += 1;
        assert!(
            t >= self.last_settling_time,
            "settling calls go forward in time"
        );
        self.last_settling_time = t;
        if self.settling_calls >= self.stop_at {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

impl StopWhileSettling {
    fn at(stop_at: u32) -> Self {
        StopWhileSettling {
            settling_calls: 0,
            stop_at,
            samples: 0,
            last_settling_time: 0.0,
        }
    }
}

/// A long settling (100 s before the first sample) can be stopped: both integrators ask the
/// observer while settling, and stop where it says, before any sample.
#[test]
fn settling_can_be_stopped() {
    let grid = SampleGrid {
        sample_rate: 200.0,
        first: 20_000,
        samples: 10,
    };
    let mut rk4 = StopWhileSettling::at(3);
    let e = Rk4 { substeps: 4 }
        .integrate(&OSC, [X0, V0], grid, &mut rk4)
        .unwrap_err();
    // Calls at sample intervals 0, 4096 and 8192: stopped at 8192 / 200 s.
    assert_eq!(e, hdvib::IntegrationError::Stopped { time: 40.96 });
    assert_eq!((rk4.settling_calls, rk4.samples), (3, 0));

    let mut dp = StopWhileSettling::at(2);
    let e = Dopri5 {
        max_step: 1e-3,
        ..Dopri5::default()
    }
    .integrate(&OSC, [X0, V0], grid, &mut dp)
    .unwrap_err();
    let hdvib::IntegrationError::Stopped { time } = e else {
        panic!("{e:?}")
    };
    // Two calls, 4096 steps of at most 1 ms apart: stopped within the settling.
    assert!(time > 0.0 && time <= 2.0 * 4096.0 * 1e-3 + 1e-9 && time < grid.time(0));
    assert_eq!((dp.settling_calls, dp.samples), (2, 0));

    // An observer that never stops sees every sample after the settling, as before.
    let mut all = StopWhileSettling::at(u32::MAX);
    Rk4 { substeps: 4 }
        .integrate(&OSC, [X0, V0], grid, &mut all)
        .unwrap();
    assert_eq!((all.settling_calls, all.samples), (5, 10));
}
