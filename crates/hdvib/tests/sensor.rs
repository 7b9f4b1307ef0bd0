//! The measurement chain of `sensor.acc` (docs/model.md §14) against its oracles: the housing
//! mode against its analytic FRF and the exact ramp response, the anti-alias filter against
//! `scipy.signal.butter`/`sosfreqz`/`sosfilt` (fixture from
//! `tests/fixtures/make_antialias_fixture.py`), the noise's level and reproducibility, the ADC's
//! step and clipping, and the other channels unchanged to the bit by recording `sensor.acc`.

mod common;

use std::f64::consts::TAU;

use common::{fixture, floats};
use hdvib::integrate::{Dopri5, Rk4, Solver};
use hdvib::sensor::antialias::{butterworth_lowpass, response, SosFilter};
use hdvib::sensor::{Adc, HousingMode, MeasurementChain};
use hdvib::simulate::{no_progress, SimOptions};
use hdvib::{Channel, Config, Model, Preset};

fn housing() -> HousingMode {
    HousingMode {
        frequency: 1008.0,
        damping_ratio: 0.03,
        modal_mass: 5.0,
    }
}

/// The complex amplitude of `x` at `f` Hz over its whole length (a whole number of periods).
fn phasor(x: &[f64], f: f64, fs: f64, k0: usize) -> (f64, f64) {
    let n = x.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (j, v) in x.iter().enumerate() {
        let ph = TAU * f * (k0 + j) as f64 / fs;
        re += v * ph.cos();
        im -= v * ph.sin();
    }
    (2.0 * re / n, 2.0 * im / n)
}

#[test]
fn housing_steady_response_is_the_analytic_frf_below_at_and_above_resonance() {
    let h = housing();
    // Whole periods of every frequency on whole samples.
    let fs = 1_008_000.0;
    for ratio in [0.5, 1.0, 2.0] {
        let f = ratio * h.frequency;
        let mut filter = h.discretise(fs);
        // 40 time constants of the mode, then 20 whole periods.
        let settle = (40.0 / (h.damping_ratio * TAU * h.frequency) * fs) as usize;
        let period = fs / f;
        let record = (20.0 * period).round() as usize;
        let mut out = Vec::with_capacity(record);
        for k in 0..settle + record {
            let a = filter.push((TAU * f * k as f64 / fs).sin());
            if k >= settle {
                out.push(a);
            }
        }
        let (re, im) = phasor(&out, f, fs, settle);
        // The force sin(ωt) has the phasor −j: the response's is H · (−j).
        let expected = h.accelerance(f) * nalgebra::Complex::new(0.0, -1.0);
        let got = nalgebra::Complex::new(re, im);
        let rel = (got - expected).norm() / expected.norm();
        // The first-order hold's error to leading order (docs/model.md §14.2):
        // (ωh h)²/12 |1 + 2jζ ω/ωh| whatever f; the next order is (ωh h)⁴.
        let predicted = (TAU * h.frequency / fs).powi(2) / 12.0
            * nalgebra::Complex::new(1.0, 2.0 * h.damping_ratio * ratio).norm();
        let bound = predicted * (1.0 + 1e-3);
        println!(
            "f = {f} Hz: |H| = {:.6e} (m/s²)/N, arg {:.6} rad; got {:.6e}, {:.6}; rel error {rel:.4e} (hold, leading order {predicted:.4e})",
            expected.norm(),
            expected.arg(),
            got.norm(),
            got.arg()
        );
        assert!(rel < bound, "f = {f}: relative error {rel:e} > {bound:e}");
    }
}

#[test]
fn housing_is_exact_for_a_force_linear_between_samples() {
    // A ramp from rest: x = xp + e^{−ζωt}(C1 cos ωd t + C2 sin ωd t), xp = F/k − c F1/k².
    let h = housing();
    let (k, c, m) = (h.stiffness(), h.damping(), h.modal_mass);
    let (w, z) = (TAU * h.frequency, h.damping_ratio);
    let wd = w * (1.0 - z * z).sqrt();
    let (f0, f1) = (3.0, 2.0e3);
    let c1 = -(f0 / k - c * f1 / (k * k));
    let c2 = (z * w * c1 - f1 / k) / wd;
    for fs in [51_200.0, 2_000.0] {
        // ω h = 0.12 (the series) and 3.2 (the closed forms).
        let mut filter = h.discretise(fs);
        let mut worst: f64 = 0.0;
        for j in 0..400 {
            let t = j as f64 / fs;
            let a = filter.push(f0 + f1 * t);
            let e = (-z * w * t).exp();
            let (cs, sn) = ((wd * t).cos(), (wd * t).sin());
            let x = (f0 + f1 * t) / k - c * f1 / (k * k) + e * (c1 * cs + c2 * sn);
            let v = f1 / k + e * ((-z * w * c1 + wd * c2) * cs + (-z * w * c2 - wd * c1) * sn);
            let exact = (f0 + f1 * t - c * v - k * x) / m;
            let [xs, vs] = filter.state();
            worst = worst
                .max((xs - x).abs() / (f0 / k))
                .max((vs - v).abs() / (f1 / k))
                .max((a - exact).abs() / (f0 / m));
        }
        println!("fs = {fs}: worst relative error {worst:.2e}");
        assert!(worst < 1e-11, "fs = {fs}: {worst:e}");
    }
}

#[test]
fn antialias_filter_matches_scipy_butter_sosfreqz_and_sosfilt() {
    let fx = fixture("antialias_scipy.json");
    for case in fx["cases"].as_array().unwrap() {
        let order = case["order"].as_u64().unwrap() as u32;
        let fs = case["sample_rate"].as_f64().unwrap();
        let fc = case["cutoff_ratio"].as_f64().unwrap() * fs;
        let sos = butterworth_lowpass(order, fc, fs);
        let (re, im) = (floats(&case["re"]), floats(&case["im"]));
        for (j, f) in floats(&case["freqs"]).into_iter().enumerate() {
            let h = response(&sos, f, fs);
            let err = (h - nalgebra::Complex::new(re[j], im[j])).norm();
            assert!(
                err < 1e-12,
                "order {order}, {f} Hz: {h} vs {} {}: {err:e}",
                re[j],
                im[j]
            );
        }
        // −3 dB at the cutoff.
        assert!((response(&sos, fc, fs).norm() - 0.5f64.sqrt()).abs() < 1e-12);
        let mut filter = SosFilter::new(sos);
        let expected = floats(&case["output"]);
        let peak = expected.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (j, x) in floats(&case["input"]).into_iter().enumerate() {
            let y = filter.push(x);
            assert!(
                (y - expected[j]).abs() < 1e-12 * peak,
                "order {order}, sample {j}"
            );
        }
    }
}

fn chain(edit: impl FnOnce(&mut Config)) -> MeasurementChain {
    let mut c = Preset::Exp1.config();
    edit(&mut c);
    c.validate_model().unwrap();
    MeasurementChain::new(&c)
}

#[test]
fn noise_is_seeded_and_its_psd_is_the_configured_density() {
    let (n, fs) = (2.0e-3, 51_200.0);
    let noisy = |seed| {
        let c = chain(|c| {
            c.sensor.noise_density = n;
            c.sensor.seed = seed;
            c.sensor.antialias_order = 0;
            // A range the noise (σ = 0.32 m/s²) does not clip, a step it does not feel.
            c.sensor.adc_full_scale = 100.0;
        });
        let mut s = c.stream(fs);
        (0..1 << 18).map(|_| s.push(0.0)).collect::<Vec<f64>>()
    };
    let x = noisy(7);
    assert_eq!(x, noisy(7), "the same seed gives the same samples");
    assert_ne!(x[..64], noisy(8)[..64], "another seed gives others");
    // One-sided periodogram: P_k = 2 |X_k|² / (fs N); its mean over M bins of white noise is n²
    // with relative standard error 1/√M.
    let len = x.len();
    let mut planner = realfft::RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(len);
    let mut input = x.clone();
    let mut spectrum = fft.make_output_vec();
    fft.process(&mut input, &mut spectrum).unwrap();
    let band = 1..len / 2;
    let m = band.len() as f64;
    let mean = spectrum[band]
        .iter()
        .map(|c| 2.0 * c.norm_sqr() / (fs * len as f64))
        .sum::<f64>()
        / m;
    let rel = mean / (n * n) - 1.0;
    let se = 1.0 / m.sqrt();
    println!(
        "PSD {mean:.4e} vs n² {:.4e}: {rel:+.2e} ({:.1} standard errors)",
        n * n,
        rel / se
    );
    assert!(
        rel.abs() < 4.0 * se,
        "{rel:e} beyond 4 standard errors {se:e}"
    );
}

#[test]
fn adc_step_and_clipping() {
    for (bits, max) in [(16, 32_767), (24, 8_388_607)] {
        let adc = Adc {
            bits,
            full_scale: 5.0,
            sensitivity: 0.01,
        };
        let q = 5.0 / (1u64 << (bits - 1)) as f64;
        assert_eq!(adc.volts_per_count(), q);
        assert_eq!(adc.acceleration_per_count(), q / 0.01);
        assert_eq!(adc.max_code(), max);
        // Rounding to the step, half away from zero.
        assert_eq!(adc.code(2.4 * q / 0.01), (2, false));
        assert_eq!(adc.code(-2.6 * q / 0.01), (-3, false));
        // ±FS (500 m/s²) clips to the end codes.
        assert_eq!(adc.code(500.0), (max, true));
        assert_eq!(adc.code(-500.0 - q / 0.01), (-max - 1, true));
        assert_eq!(adc.code(-500.0), (-max - 1, false));
        assert_eq!(adc.acceleration(max), (max as f64) * q / 0.01);
    }
}

fn simulate(config: &Config, options: &SimOptions, names: &str) -> hdvib::Response {
    let model = Model::new(config).unwrap();
    let channels = Channel::parse_list(names).unwrap();
    model
        .simulate(options, &channels, &mut no_progress)
        .unwrap()
}

#[test]
fn recording_sensor_acc_leaves_every_other_channel_bit_identical() {
    let config = Preset::Exp1.config();
    let base = SimOptions::from(&config.simulation)
        .with_duration(0.01)
        .with_settle(0.1);
    let solvers = [
        ("abm6, two threads", base.solver, 2),
        ("abm6, one thread", base.solver, 1),
        ("rk4", Solver::Rk4(Rk4 { substeps: 12 }), 1),
        ("dopri5", Solver::Dopri5(Dopri5::default()), 1),
    ];
    for (name, solver, threads) in solvers {
        let options = SimOptions {
            solver,
            threads,
            ..base
        };
        // Translation only for the slow methods; both subsystems for abm6.
        let others = if threads == 2 || name == "abm6, one thread" {
            "yf.acc,xc.disp,tf.vel,w.speed"
        } else {
            "yf.acc,xc.disp,w.speed"
        };
        let without = simulate(&config, &options, others);
        let with = simulate(&config, &options, &format!("sensor.acc,{others}"));
        for (c, column) in without.columns() {
            let other = with.get(c).unwrap();
            assert!(
                column
                    .iter()
                    .zip(other)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{name}: {c} changed by recording sensor.acc"
            );
        }
        let s = with.stats.sensor.unwrap();
        assert_eq!(
            s.preroll_samples, 5120,
            "{name}: the whole settle (shorter than 30 τ)"
        );
        assert_eq!(s.clipped_samples, 0);
        assert_eq!(s.clipped_fraction, 0.0);
        let acc = with.channel("sensor.acc").unwrap();
        let rms = (acc.iter().map(|v| v * v).sum::<f64>() / acc.len() as f64).sqrt();
        println!("{name}: sensor.acc RMS {rms:.4e} m/s^2");
        assert!(rms > 0.0 && rms.is_finite());
        assert!(without.stats.sensor.is_none());
    }
}

#[test]
fn a_small_full_scale_clips_and_counts() {
    let mut config = Preset::Exp1.config();
    config.sensor.adc_bits = 16;
    config.sensor.adc_full_scale = 1e-5;
    let options = SimOptions::from(&config.simulation)
        .with_duration(0.005)
        .with_settle(0.05);
    let run = simulate(&config, &options, "sensor.acc");
    let s = run.stats.sensor.unwrap();
    let adc = Model::new(&config).unwrap().measurement().adc();
    let top = adc.acceleration(adc.max_code());
    let bottom = adc.acceleration(-adc.max_code() - 1);
    let acc = run.channel("sensor.acc").unwrap();
    let counted = acc.iter().filter(|&&v| v == top || v == bottom).count() as u64;
    println!("clipped {} of {}", s.clipped_samples, acc.len());
    assert!(s.clipped_samples > 0);
    assert_eq!(
        s.clipped_fraction,
        s.clipped_samples as f64 / acc.len() as f64
    );
    // Every clipped sample sits on an end code (a sample may land there unclipped too).
    assert!(counted >= s.clipped_samples);
    for v in acc {
        // code · step in floating point: the division back is whole to rounding.
        let code = v / adc.acceleration_per_count();
        assert!(
            (code - code.round()).abs() < 1e-9,
            "sensor.acc is a whole number of steps"
        );
    }
}

#[test]
fn the_clipped_fraction_is_the_count_over_the_recorded_samples() {
    // The analog signal the ADC is fed (adc_bits = 0 records it) sets a full scale at half its
    // peak voltage, so that part of the record clips; the count is then that of the samples
    // whose code S a / q rounds beyond the end codes, and the fraction that count over the
    // recorded samples (the pre-roll's not among them).
    let mut config = Preset::Exp1.config();
    config.sensor.adc_bits = 0;
    let options = SimOptions::from(&config.simulation)
        .with_duration(0.01)
        .with_settle(0.05);
    let analog = simulate(&config, &options, "sensor.acc");
    let s = analog.stats.sensor.unwrap();
    assert_eq!((s.clipped_samples, s.clipped_fraction), (0, 0.0));
    let a = analog.channel("sensor.acc").unwrap();
    let peak = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    config.sensor.adc_bits = 16;
    config.sensor.adc_full_scale = 0.5 * config.sensor.sensitivity * peak;
    let adc = Model::new(&config).unwrap().measurement().adc();
    let max = adc.max_code() as f64;
    let beyond = a
        .iter()
        .filter(|&&v| {
            let c = (adc.sensitivity * v / adc.volts_per_count()).round();
            !(-max - 1.0..=max).contains(&c)
        })
        .count() as u64;
    let digital = simulate(&config, &options, "sensor.acc");
    let s = digital.stats.sensor.unwrap();
    let n = digital.channel("sensor.acc").unwrap().len();
    println!("clipped {} of {n}", s.clipped_samples);
    assert!(s.clipped_samples > 0 && s.clipped_samples < n as u64);
    assert_eq!(s.clipped_samples, beyond);
    assert_eq!(s.clipped_fraction, s.clipped_samples as f64 / n as f64);
}

#[test]
fn without_an_adc_sensor_acc_is_the_analog_signal_the_adc_rounds() {
    // adc_bits = 0: nothing quantised or clipped, even at a full scale that clips at 24 bits;
    // the 24-bit record is this one rounded to its step, within half a step.
    let mut config = Preset::Exp1.config();
    let options = SimOptions::from(&config.simulation)
        .with_duration(0.01)
        .with_settle(0.05);
    let digital = simulate(&config, &options, "sensor.acc");
    let q = Model::new(&config)
        .unwrap()
        .measurement()
        .adc()
        .acceleration_per_count();
    config.sensor.adc_bits = 0;
    config.sensor.adc_full_scale = 1e-9;
    assert!(Model::new(&config).unwrap().measurement().adc().is_ideal());
    let analog = simulate(&config, &options, "sensor.acc");
    assert_eq!(analog.stats.sensor.unwrap().clipped_samples, 0);
    let (a, d) = (
        analog.channel("sensor.acc").unwrap(),
        digital.channel("sensor.acc").unwrap(),
    );
    assert_eq!(digital.stats.sensor.unwrap().clipped_samples, 0);
    for (x, y) in a.iter().zip(d) {
        assert!((x - y).abs() <= 0.5 * q * (1.0 + 1e-9), "{x} vs {y}");
    }
    // (and it is not on the grid of steps)
    assert!(a.iter().any(|x| ((x / q) - (x / q).round()).abs() > 0.1));
    // At that full scale a 24-bit ADC clips.
    config.sensor.adc_bits = 24;
    let clipped = simulate(&config, &options, "sensor.acc");
    assert!(clipped.stats.sensor.unwrap().clipped_samples > 0);
}

#[test]
fn config_errors_name_the_key_and_the_valid_range() {
    let load = |set: &str| {
        hdvib::config::load(Preset::Exp1, None, &[set.to_string()])
            .unwrap_err()
            .to_string()
    };
    for (set, key, range) in [
        ("sensor.adc_bits=12", "sensor.adc_bits", "must be 16 or 24"),
        (
            "sensor.antialias_cutoff=0.6",
            "sensor.antialias_cutoff",
            "(0, 0.5)",
        ),
        (
            "sensor.antialias_order=40",
            "sensor.antialias_order",
            "0..=16",
        ),
        (
            "sensor.noise_density=-1.0",
            "sensor.noise_density",
            "[0, 1e6)",
        ),
        (
            "housing.damping_ratio=1.5",
            "housing.damping_ratio",
            "(0, 1)",
        ),
        ("housing.frequency=0.0", "housing.frequency", "(0, 1e6) Hz"),
        (
            "sensor.sensitivity=0.0",
            "sensor.sensitivity",
            "(0, 1000) V per m/s²",
        ),
        (
            "sensor.adc_full_scale=-5.0",
            "sensor.adc_full_scale",
            "(0, 1000) V",
        ),
    ] {
        let e = load(set);
        println!("{e}");
        assert!(!e.contains('\n'), "{e}");
        assert!(e.contains(key) && e.contains(range), "{set}: {e}");
    }
}

#[test]
fn repeat_period_refuses_sensor_acc() {
    let config = Preset::Exp1.config();
    let mut options = SimOptions::from(&config.simulation).with_periods(3);
    options.repeat_period = Some(Default::default());
    let model = Model::new(&config).unwrap();
    let e = model
        .simulate(&options, &[Channel::SENSOR], &mut no_progress)
        .unwrap_err()
        .to_string();
    assert!(e.contains("sensor.acc"), "{e}");
}

#[test]
fn the_support_forces_sum_to_minus_the_bodies_inertial_forces() {
    // Mesh and roller forces are internal: Σ (k q + c v) = −Σ m a along any axis (§14.1).
    let mut config = Preset::Exp1.config();
    config.sensor.angle_deg = 30.0;
    let options = SimOptions::from(&config.simulation)
        .with_duration(0.002)
        .with_settle(0.05);
    let names = "xw.disp,yw.disp,xf.disp,yf.disp,xc.disp,yc.disp,xw.vel,yw.vel,xf.vel,yf.vel,xc.vel,yc.vel,xw.acc,yw.acc,xf.acc,yf.acc,xc.acc,yc.acc";
    let r = simulate(&config, &options, names);
    let chain = Model::new(&config).unwrap().measurement().clone();
    let masses = [
        config.cam.mass,
        config.flexspline.mass,
        config.circular_spline.mass,
    ];
    let (ny, nx) = 30f64.to_radians().sin_cos();
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for k in 0..r.samples() {
        let row: Vec<f64> = r.row(k).collect();
        let q: [f64; 6] = std::array::from_fn(|j| row[j]);
        let v: [f64; 6] = std::array::from_fn(|j| row[6 + j]);
        let inertial: f64 = (0..6)
            .map(|j| -masses[j / 2] * row[12 + j] * if j % 2 == 0 { nx } else { ny })
            .sum();
        let f = chain.support_force(&q, &v);
        worst = worst.max((f - inertial).abs());
        // The size of the terms that cancel: one support's force.
        scale = scale.max((config.flexspline.support_stiffness[1] * q[3]).abs());
    }
    println!("support force vs -sum m a: worst {worst:.3e} N against terms of {scale:.3e} N");
    assert!(worst < 1e-9 * scale, "{worst:e} vs {scale:e}");
}
