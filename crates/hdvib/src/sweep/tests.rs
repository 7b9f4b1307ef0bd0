use toml::Value;

use super::summary::{columns, Summarizer};
use super::*;
use crate::kinematics::{FixedPart, Kinematics};
use crate::signal::{amplitude_spectrum, Detrend, Window};
use crate::simulate::{RecordPlan, Sink};

fn sweep(text: &str) -> Result<Sweep, SweepError> {
    Sweep::new(SweepSpec::parse("spec.toml", text)?, None)
}

fn values(case: &Case) -> Vec<String> {
    case.values
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect()
}

#[test]
fn the_grid_is_a_cartesian_product_with_the_first_key_slowest() {
    let s = sweep(
        r#"
        preset = "exp1"
        [set]
        "simulation.periods" = 1
        [grid]
        "operation.input_speed_rpm" = [1000.0, 2000.0, 3000.0]
        "installation_error.asymmetry" = [0.0, 0.1]
        "#,
    )
    .unwrap();
    assert_eq!(s.cases.len(), 6);
    assert_eq!(s.cases[0].name, "0000");
    assert_eq!(s.cases[5].name, "0005");
    assert_eq!(
        values(&s.cases[1]),
        [
            "operation.input_speed_rpm=1000.0",
            "installation_error.asymmetry=0.1"
        ]
    );
    assert_eq!(
        values(&s.cases[4]),
        [
            "operation.input_speed_rpm=3000.0",
            "installation_error.asymmetry=0.0"
        ]
    );
    assert_eq!(
        s.overrides(&s.cases[4]),
        [
            "simulation.periods=1",
            "operation.input_speed_rpm=3000.0",
            "installation_error.asymmetry=0.0"
        ]
    );
    // Each case's config is the one --set would build.
    let c = s.case_config(&s.cases[4]).unwrap();
    assert_eq!(c.operation.input_speed_rpm, 3000.0);
    assert_eq!(
        s.varied_keys(),
        ["operation.input_speed_rpm", "installation_error.asymmetry"]
    );
}

#[test]
fn zip_and_random_are_one_axis_each_inside_the_grid() {
    let text = r#"
        [grid]
        "operation.input_speed_rpm" = [1000.0, 2000.0]
        [zip]
        "mesh.stiffness" = [2e5, 3e5, 4e5]
        "mesh.damping" = [1.0, 2.0, 3.0]
        [random]
        n = 2
        seed = 7
        "operation.load_torque" = {uniform = [1.0, 2.0]}
        "cam.mass" = {normal = [0.5, 0.01]}
        "#;
    let s = sweep(text).unwrap();
    assert_eq!(s.cases.len(), 2 * 3 * 2);
    // Index = ((grid * 3) + zip) * 2 + draw.
    let c = &s.cases[2 * 3 + 2 * 2 + 1];
    let v = values(c);
    assert_eq!(v[0], "operation.input_speed_rpm=2000.0");
    assert_eq!(v[1], "mesh.stiffness=400000.0");
    assert_eq!(v[2], "mesh.damping=3.0");
    // The draws are the same at every grid and zip point, and follow the generator: draw d takes
    // the keys in order, a normal takes two uniforms.
    let mut g = random::SplitMix64::new(7);
    let draws: Vec<(f64, f64)> = (0..2)
        .map(|_| (g.uniform(1.0, 2.0), g.normal(0.5, 0.01)))
        .collect();
    for case in &s.cases {
        let d = case.index % 2;
        assert_eq!(case.values[3].1, Value::Float(draws[d].0));
        assert_eq!(case.values[4].1, Value::Float(draws[d].1));
    }
    // The same spec gives the same cases.
    assert_eq!(sweep(text).unwrap().cases, s.cases);
}

#[test]
fn a_spec_without_variation_is_one_case() {
    let s = sweep("preset = \"exp2\"").unwrap();
    assert_eq!(s.cases.len(), 1);
    assert!(s.cases[0].values.is_empty());
    assert_eq!(s.base_config().unwrap().operation.input_speed_rpm, 4000.0);
}

#[test]
fn malformed_specs_name_the_file_the_key_and_what_is_valid() {
    let cases = [
        ("presets = \"exp1\"", "spec.toml: presets: unknown key; a spec has preset, config"),
        ("preset = \"exp9\"", "spec.toml: preset: unknown preset \"exp9\""),
        ("[grid]\n\"mesh.stiffness\" = []", "spec.toml: grid.\"mesh.stiffness\": must be a non-empty list"),
        ("[grid]\n\"mesh.stiffness\" = 3e5", "must be a non-empty list"),
        ("grid = 3", "spec.toml: grid: must be a table"),
        ("[zip]\na = [1, 2]\nb = [1]", "spec.toml: zip.\"b\": has 1 values but zip.\"a\" has 2"),
        ("[random]\nseed = 1\n\"mesh.stiffness\" = {uniform = [1, 2]}", "random.n: missing"),
        ("[random]\nn = 0\n\"mesh.stiffness\" = {uniform = [1, 2]}", "random.n: must be >= 1"),
        ("[random]\nn = 2\n\"mesh.stiffness\" = {uniform = [2, 1]}", "needs low < high"),
        ("[random]\nn = 2\n\"mesh.stiffness\" = {normal = [2, -1]}", "needs sigma >= 0"),
        ("[random]\nn = 2\n\"mesh.stiffness\" = {beta = [2, 1]}", "must be {uniform = [low, high]}"),
        ("[random]\nn = 2", "random: draws no key"),
        ("[random]\nn = 1000001\nk = {uniform = [1, 2]}", "random.n: must be an integer from 0 to 100000"),
        ("[set]\n\"mesh.stiffness\" = 1.0\n[grid]\n\"mesh.stiffness\" = [1.0]", "grid.\"mesh.stiffness\": is also in [set]"),
        ("[grid]\na = [1]\n[zip]\na = [2]", "zip.\"a\": is also in [grid]"),
        ("format = \"wav\"", "spec.toml: format: must be \"npy\" or \"csv\""),
        ("dtype = \"f16\"", "spec.toml: dtype: must be \"f64\" or \"f32\""),
        ("channels = [\"yf.jerk\"]", "spec.toml: channels: "),
        ("[grid]\na = [1\n", "spec.toml: TOML syntax error at line"),
        // Checked against the config: unknown keys and wrong types fail the sweep.
        ("[grid]\n\"mesh.stifness\" = [1.0]", "spec.toml: grid.\"mesh.stifness\": "),
        ("[random]\nn = 1\n\"simulation.periods\" = {uniform = [1, 2]}", "spec.toml: random.\"simulation.periods\": "),
        ("[set]\n\"mesh.stiffness\" = -1.0", "spec.toml: the base configuration (preset, config, [set]): "),
        ("[grid]\na = [1, 2]\nb = [1, 2]\nc = [1, 2]\nd = [1, 2]\ne = [1, 2]\nf = [1, 2]\ng = [1, 2]\nh = [1, 2]\ni = [1, 2]\nj = [1, 2]\nk = [1, 2]\nl = [1, 2]\nm = [1, 2]\nn = [1, 2]\no = [1, 2]\np = [1, 2]\nq = [1, 2]", "more than 100000 cases"),
    ];
    for (text, expected) in cases {
        let e = sweep(text).unwrap_err().to_string();
        assert!(e.contains(expected), "{text:?}: {e}");
        assert!(!e.contains('\n'), "{e}");
    }
    // A value of the right type that is invalid fails its case only.
    let s = sweep("[grid]\n\"mesh.stiffness\" = [3e5, -1.0]").unwrap();
    assert!(s.case_config(&s.cases[0]).is_ok());
    let e = s.case_config(&s.cases[1]).unwrap_err().to_string();
    assert!(e.contains("mesh.stiffness = -1"), "{e}");
}

fn naive_amplitude(x: &[f64], w: &[f64], cycles_per_sample: f64) -> f64 {
    let (mut re, mut im) = (0.0, 0.0);
    for (k, (x, w)) in x.iter().zip(w).enumerate() {
        let phase = 2.0 * std::f64::consts::PI * cycles_per_sample * k as f64;
        re += w * x * phase.cos();
        im -= w * x * phase.sin();
    }
    2.0 * (re * re + im * im).sqrt() / w.iter().sum::<f64>()
}

#[test]
fn the_summary_is_the_rms_and_the_dft_at_each_carrier() {
    let channels = Channel::parse_list("yf.disp,xf.acc,yf.acc").unwrap();
    let k = Kinematics::new(200, 202, FixedPart::Flexspline, 101.0);
    let fs = 2048.0;
    for synchronous in [true, false] {
        // One second: 2048 samples. fn = 101 Hz, fc = 1 Hz: every carrier is on a bin. Hann
        // resolves fc only from 2 s (4096 samples).
        let n = if synchronous { 2048 } else { 4200 };
        let plan = RecordPlan {
            sample_rate: fs,
            first_sample: 0,
            samples: n,
            t0: 0.0,
            duration: n as f64 / fs,
            response_period: 1.0,
            synchronous,
        };
        let c0 = 2.0 * k.input_hz;
        let cminus = 4.0 * k.input_hz - 3.0 * k.output_hz;
        let signal: Vec<Vec<f64>> = (0..3)
            .map(|j| {
                (0..n)
                    .map(|i| {
                        let t = i as f64 / fs;
                        let tau = 2.0 * std::f64::consts::PI;
                        j as f64
                            + 0.3 * (tau * c0 * t + 0.4).sin()
                            + 0.05 * (tau * cminus * t).cos()
                            + 0.01 * (tau * 333.0 * t).sin()
                    })
                    .collect()
            })
            .collect();
        let mut s = Summarizer::new(&channels, &plan, &k);
        for start in (0..n).step_by(700) {
            let end = (start + 700).min(n);
            let part: Vec<&[f64]> = signal.iter().map(|c| &c[start..end]).collect();
            s.write(start, &part).unwrap();
        }
        let v = s.values();
        let names = columns(&channels);
        assert_eq!(names.len(), v.len());
        assert_eq!(names[..3], ["xf.acc.rms", "yf.acc.rms", "yf.acc.C0_n2"]);
        assert_eq!(names[7], "yf.acc.C+_n4");
        for (j, col) in [(0, 1), (1, 2)] {
            let rms = (signal[col].iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
            assert!((v[j] - rms).abs() < 1e-12 * rms, "{} {rms}", v[j]);
        }
        let window = if synchronous {
            Window::Rectangular
        } else {
            Window::Hann
        };
        let w = window.coefficients(n);
        let lines = crate::features::feature_lines(
            &k,
            crate::features::FeatureOptions {
                max_order: 4,
                sidebands: 0,
                mesh_harmonics: 0,
            },
        );
        for (i, (family, order)) in super::summary::CARRIERS.iter().enumerate() {
            let hz = lines.find(*family, *order, 0).unwrap().hz;
            let oracle = naive_amplitude(&signal[2], &w, hz / fs);
            assert!(
                (v[2 + i] - oracle).abs() < 1e-12,
                "{family:?} {order}: {} {oracle}",
                v[2 + i]
            );
        }
        if synchronous {
            // On a synchronous record, the amplitude spectrum's bin, and the sinusoids' amplitudes.
            let spectrum =
                amplitude_spectrum(&signal[2], fs, Window::Rectangular, Detrend::None).unwrap();
            let bin = spectrum.nearest_index(c0).unwrap();
            assert!((v[2] - spectrum.amplitude[bin]).abs() < 1e-12);
            assert!((v[2] - 0.3).abs() < 1e-12, "{}", v[2]);
            assert!((v[2 + 4] - 0.05).abs() < 1e-12, "{}", v[6]);
        } else {
            // Hann: within its scalloping loss of the true amplitude (< 1.5 dB), here on a line
            // that falls 0 or 1/2 bin off the grid.
            assert!((v[2] / 0.3 - 1.0).abs() < 0.16, "{}", v[2]);
        }
    }
    // Above Nyquist: NaN.
    let plan = RecordPlan {
        sample_rate: 150.0,
        first_sample: 0,
        samples: 10,
        t0: 0.0,
        duration: 10.0 / 150.0,
        response_period: 1.0,
        synchronous: false,
    };
    let mut s = Summarizer::new(&channels, &plan, &k);
    let ones = vec![1.0; 10];
    s.write(0, &[&ones, &ones, &ones]).unwrap();
    let v = s.values();
    assert!(v[2].is_nan() && v[7].is_nan());
    // Too short to resolve fc = 1 Hz with Hann (2 s): NaN, and the length that would.
    let plan = RecordPlan {
        sample_rate: fs,
        first_sample: 0,
        samples: 2048,
        t0: 0.0,
        duration: 1.0,
        response_period: 1.0,
        synchronous: false,
    };
    let mut s = Summarizer::new(&channels, &plan, &k);
    let tone: Vec<f64> = (0..2048)
        .map(|i| (std::f64::consts::TAU * 202.0 * i as f64 / fs).sin())
        .collect();
    s.write(0, &[&tone, &tone, &tone]).unwrap();
    let v = s.values();
    assert!(v[2..8].iter().all(|a| a.is_nan()), "{v:?}");
    assert_eq!(v[8], 2.0);
    assert_eq!(columns(&channels)[8], "yf.acc.carriers_need_s");
    assert_eq!(
        columns(&Channel::parse_list("xf.disp").unwrap()),
        Vec::<String>::new()
    );
}
