//! A record in its physical unit (`--scale`, `--full-scale`, `--sensitivity`, `--unit`; an
//! integer WAV that hdvib wrote, read by its run.json), the unit on the JSON, tables and plots,
//! and the analysis commands taking a run's drive from its run.json.

mod common;

use std::path::Path;

use common::{assert_one_line_error, hdvib, read_json, stderr};
use hdvib_io::read::read_signal;
use hdvib_io::write::write_npy;

/// Simulates 0.5 s of exp1's `sensor.acc` (and `yf.acc`) into `dir`, its WAV as integer PCM of
/// `bits` bits at the ADC full scale `full_scale` V.
fn sensor_run(dir: &Path, bits: u32, full_scale: f64) {
    let o = hdvib(&[
        "simulate",
        "--set",
        "simulation.duration=0.5",
        "--set",
        &format!("sensor.adc_bits={bits}"),
        "--set",
        &format!("sensor.adc_full_scale={full_scale}"),
        "--channels",
        "yf.acc,sensor.acc",
        "--wav",
        "sensor.acc",
        "-q",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The strongest peak of a `peaks.csv`: (frequency, amplitude).
fn strongest_peak(peaks: &Path) -> (f64, f64) {
    let text = std::fs::read_to_string(peaks).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], v[1])
        })
        .fold((0.0, 0.0), |best, p| if p.1 > best.1 { p } else { best })
}

/// An int24 and an int16 WAV of `sensor.acc` are read back in m/s² by their run.json: the same
/// samples as the run's data file (the ADC's codes times its step), the same line at the same
/// amplitude, the unit on the plots and in the JSON, and a note naming the scale's source.
/// Before, the WAV read as a fraction of full scale without a unit (0.196 times the m/s² of
/// int24 at ±0.2 V and 1.02 V/(m/s²)).
#[test]
fn int_wav_of_a_run_is_read_in_its_physical_unit() {
    for (bits, full_scale) in [(24, 0.2), (16, 1e-4)] {
        let tmp = tempfile::tempdir().unwrap();
        let run = tmp.path().join("run");
        sensor_run(&run, bits, full_scale);
        let wav = run.join("sensor.acc.wav");
        let from_wav = read_signal(&wav, None, None).unwrap();
        let from_npy = read_signal(&run, Some("sensor.acc"), None).unwrap();
        assert_eq!(from_wav.unit.as_deref(), Some("m/s^2"), "int{bits}");
        assert_eq!(from_wav.samples.len(), from_npy.samples.len());
        let peak = from_npy.samples.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // The ADC's steps: at least 50 counts at the peak, so the record is no zero.
        let manifest = read_json(&run.join("run.json"));
        let q = manifest["wav"]["acceleration_per_count"].as_f64().unwrap();
        assert!(peak > 50.0 * q, "int{bits}: peak {peak}, step {q}");
        for (a, b) in from_wav.samples.iter().zip(&from_npy.samples) {
            assert!((a - b).abs() <= 1e-12 * peak, "int{bits}: {a} vs {b}");
        }

        let spectrum = |input: &Path, out: &str, extra: &[&str]| {
            let dir = tmp.path().join(out);
            let mut args = vec!["spectrum", input.to_str().unwrap(), "--out"];
            args.push(dir.to_str().unwrap());
            args.extend(extra);
            let o = hdvib(&args);
            assert!(o.status.success(), "{}", stderr(&o));
            (dir, stderr(&o))
        };
        let (w, note) = spectrum(&wav, "w", &[]);
        let (n, _) = spectrum(&run, "n", &["--channel", "sensor.acc"]);
        assert!(note.contains("read in m/s^2"), "{note}");
        assert!(note.contains("wav.acceleration_per_count"), "{note}");
        assert!(note.contains(&format!("2^{} counts", bits - 1)), "{note}");
        let (fw, aw) = strongest_peak(&w.join("peaks.csv"));
        let (fn_, an) = strongest_peak(&n.join("peaks.csv"));
        assert!((fw - fn_).abs() < 1e-9 * fn_, "int{bits}: {fw} vs {fn_} Hz");
        assert!((aw - an).abs() < 1e-9 * an, "int{bits}: {aw} vs {an} m/s^2");
        assert_eq!(read_json(&w.join("run.json"))["unit"], "m/s^2");
        let svg = std::fs::read_to_string(w.join("spectrum_linear.svg")).unwrap();
        assert!(
            svg.contains("amplitude [m/s^2]"),
            "no unit on the plot's axis"
        );

        // A flag overrides run.json: --full-scale in volts, then the sensitivity, is the same
        // m/s^2; --scale 1 per count reads the codes themselves, with no unit.
        let (v, note) = spectrum(
            &wav,
            "v",
            &[
                "--full-scale",
                &full_scale.to_string(),
                "--sensitivity",
                "1.02V/(m/s^2)",
            ],
        );
        assert!(note.contains("--full-scale"), "{note}");
        let (_, av) = strongest_peak(&v.join("peaks.csv"));
        assert!((av - an).abs() < 1e-9 * an, "int{bits}: {av} vs {an}");
        let (c, note) = spectrum(&wav, "c", &["--scale", "1"]);
        assert!(note.contains("a unit not named"), "{note}");
        let (_, ac) = strongest_peak(&c.join("peaks.csv"));
        assert!((ac * q - an).abs() < 1e-9 * an, "int{bits}: {ac} counts");
        assert_eq!(
            read_json(&c.join("run.json"))["unit"],
            serde_json::Value::Null
        );
    }
}

/// `indicators --json` of a 2 V sine (a 1 V RMS offset-free record in volts).
fn indicators(path: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "indicators",
        path.to_str().unwrap(),
        "--fs",
        "1000",
        "--json",
    ];
    args.extend(extra);
    let o = hdvib(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The arithmetic of the flags on a float record: x · scale / sensitivity, the unit from
/// --unit or the sensitivity's; and the unit on the table.
#[test]
fn scale_and_sensitivity_arithmetic() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("volts.npy");
    let x: Vec<f64> = (0..4000)
        .map(|k| 2.0 * (2.0 * std::f64::consts::PI * 50.0 * k as f64 / 1000.0).sin())
        .collect();
    write_npy(&path, &x, 1).unwrap();
    let plain = indicators(&path, &[]);
    let rms = plain["rms"].as_f64().unwrap();
    assert!((rms - 2.0 / 2f64.sqrt()).abs() < 1e-9, "{rms}");
    assert_eq!(plain["amplitude_unit"], serde_json::Value::Null);

    let g = indicators(&path, &["--sensitivity", "100mV/g"]);
    assert_eq!(g["amplitude_unit"], "g");
    assert!((g["rms"].as_f64().unwrap() - rms / 0.1).abs() < 1e-9 * rms / 0.1);
    let scaled = indicators(&path, &["--scale", "2.5", "--unit", "V"]);
    assert_eq!(scaled["amplitude_unit"], "V");
    assert!((scaled["rms"].as_f64().unwrap() - 2.5 * rms).abs() < 1e-9 * rms);
    let both = indicators(
        &path,
        &[
            "--scale",
            "1e-3",
            "--sensitivity",
            "0.0102",
            "--unit",
            "m/s^2",
        ],
    );
    let want = rms * 1e-3 / 0.0102;
    assert!((both["rms"].as_f64().unwrap() - want).abs() < 1e-9 * want);
    assert_eq!(
        both["peak"].as_f64().unwrap(),
        plain["peak"].as_f64().unwrap() * 1e-3 / 0.0102
    );

    // The unit in the table.
    let o = hdvib(&[
        "indicators",
        path.to_str().unwrap(),
        "--fs",
        "1000",
        "--sensitivity",
        "100mV/g",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains(" g, peak "), "{table}");
    assert!(
        stderr(&o).contains("÷ --sensitivity 0.1 V per g"),
        "{}",
        stderr(&o)
    );
}

/// A bad scale, full scale or sensitivity is a one-line error naming the flag and value.
#[test]
fn bad_scales_are_one_line_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("x.npy");
    write_npy(&path, &[1.0, -1.0, 0.5, 0.0], 1).unwrap();
    let p = path.to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["indicators", p, "--fs", "100"];
        args.extend(extra);
        hdvib(&args)
    };
    for (v, shown) in [("0", "0"), ("-1", "-1"), ("nan", "NaN"), ("inf", "inf")] {
        assert_one_line_error(
            &run(&["--scale", v]),
            &format!("--scale {shown}: must be a positive, finite number"),
        );
        assert_one_line_error(
            &run(&["--full-scale", v]),
            &format!("--full-scale {shown}: must be a positive, finite"),
        );
        assert_one_line_error(
            &run(&["--sensitivity", v]),
            &format!("--sensitivity \"{v}\": "),
        );
    }
    assert_one_line_error(&run(&["--full-scale", "10"]), "is not a WAV file");
    assert_one_line_error(
        &run(&["--sensitivity", "0.1V/g", "--unit", "m/s^2"]),
        "--unit m/s^2 disagrees with the unit of --sensitivity (g)",
    );
    assert_one_line_error(&run(&["--sensitivity", "1V/"]), "no unit after '/'");
}

/// Simulates 2.6 s of exp3 (100/102 teeth, 51:1) at 2400 rpm with `yf.acc` also as a WAV.
fn exp3_run(dir: &Path) {
    let o = hdvib(&[
        "simulate",
        "--preset",
        "exp3",
        "--set",
        "simulation.duration=2.6",
        "--set",
        "operation.input_speed_rpm=2400",
        "--channels",
        "yf.acc",
        "--wav",
        "yf.acc",
        "-q",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// `analyze`, `envelope`, `indicators` and `orders` of an hdvib run (its directory, or its WAV
/// beside its run.json) take teeth, fixed part and speed from the run.json: the same output as
/// with the flags, one note line saying what was taken, and a flag overriding it. Before,
/// `analyze` required --teeth and a speed, and the others matched the default drive or nothing.
#[test]
fn analysis_commands_take_the_drive_from_run_json() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("exp3");
    exp3_run(&run);
    let wav = run.join("yf.acc.wav");
    let flags = [
        "--teeth",
        "100,102",
        "--fixed",
        "flexspline",
        "--rpm",
        "2400",
    ];
    let json = |args: &[&str]| {
        let o = hdvib(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        (String::from_utf8(o.stdout.clone()).unwrap(), stderr(&o))
    };
    for input in [&run, &wav] {
        let i = input.to_str().unwrap();
        for command in [
            vec!["analyze", i, "--json"],
            vec!["envelope", i, "--band", "1000:5000", "--json"],
            vec!["indicators", i, "--json"],
        ] {
            let (taken, note) = json(&command);
            let mut given = command.clone();
            given.extend(flags);
            let (with_flags, quiet) = json(&given);
            assert_eq!(taken, with_flags, "{command:?}");
            let notes: Vec<&str> = note
                .lines()
                .filter(|l| l.starts_with("note: from "))
                .collect();
            assert_eq!(notes.len(), 1, "{command:?}: {note}");
            assert!(
                notes[0].contains("--teeth 100,102, --fixed flexspline, --rpm 2400"),
                "{note}"
            );
            assert!(!quiet.contains("note: from"), "{quiet}");
        }
        let v: serde_json::Value =
            serde_json::from_str(&json(&["analyze", i, "--json"]).0).unwrap();
        assert!(
            (v["fn"].as_f64().unwrap() - 40.0).abs() < 1e-12,
            "{}",
            v["fn"]
        );
        assert!((v["fc"].as_f64().unwrap() - 40.0 * 2.0 / 102.0).abs() < 1e-12);
        assert!(!v["matched"].as_array().unwrap().is_empty());
        // A flag overrides the run's value.
        let (other, note) = json(&["analyze", i, "--json", "--rpm", "2500"]);
        let o: serde_json::Value = serde_json::from_str(&other).unwrap();
        assert!((o["fn"].as_f64().unwrap() - 2500.0 / 60.0).abs() < 1e-12);
        assert!(
            note.contains("--teeth 100,102") && !note.contains("--rpm 2400"),
            "{note}"
        );
        let (other, _) = json(&["analyze", i, "--json", "--teeth", "50,52"]);
        let o: serde_json::Value = serde_json::from_str(&other).unwrap();
        assert!((o["fc"].as_f64().unwrap() - 40.0 * 2.0 / 52.0).abs() < 1e-12);
    }
    // orders: the run's constant speed (it records no w.angle), its teeth.
    let r = run.to_str().unwrap();
    let (taken, note) = json(&["orders", r, "--json"]);
    let (with_flags, _) = json(&["orders", r, "--json", "--teeth", "100,102", "--rpm", "2400"]);
    assert_eq!(taken, with_flags);
    assert!(
        note.contains("--teeth 100,102, --fixed flexspline, --rpm 2400"),
        "{note}"
    );
    let v: serde_json::Value = serde_json::from_str(&taken).unwrap();
    assert!(
        (v["ratio"].as_f64().unwrap() - 51.0).abs() < 1e-12,
        "{}",
        v["ratio"]
    );

    // A failure is its one line, without the note of what was taken.
    assert_one_line_error(
        &hdvib(&["analyze", r, "--rpm", "nan"]),
        "--rpm NaN: must be",
    );

    // A run too short to resolve its drive's sidebands: indicators analyse it at the resolution
    // it has (the carriers merged with their sidebands get no ratio) and say what it cannot
    // resolve, with the drive from run.json as with the flags.
    let short = tmp.path().join("short");
    let o = hdvib(&[
        "simulate",
        "--set",
        "simulation.duration=0.2",
        "--channels",
        "yf.acc",
        "-q",
        "--out",
        short.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = short.to_str().unwrap();
    let (plain, note) = json(&["indicators", s, "--json"]);
    let v: serde_json::Value = serde_json::from_str(&plain).unwrap();
    assert!(
        v["sideband_ratios"].as_array().unwrap().is_empty(),
        "{plain}"
    );
    assert!(
        v["unresolved"].as_str().unwrap().contains("4.04 s"),
        "{plain}"
    );
    assert_eq!(note.lines().count(), 2, "{note}");
    assert!(
        note.contains("--teeth 200,202, --fixed flexspline, --rpm 3000 (flags override)")
            && note.contains("cannot resolve the sidebands"),
        "{note}"
    );
    let (flagged, _) = json(&[
        "indicators",
        s,
        "--json",
        "--teeth",
        "200,202",
        "--rpm",
        "3000",
    ]);
    assert_eq!(flagged, plain);

    // A file that is no run: the flags are needed, and the error says why.
    let npy = tmp.path().join("x.npy");
    write_npy(&npy, &vec![0.0; 4096], 1).unwrap();
    let n = npy.to_str().unwrap();
    assert_one_line_error(
        &hdvib(&["analyze", n, "--fs", "1000"]),
        "--teeth NF,NC is needed: ",
    );
    assert_one_line_error(
        &hdvib(&["analyze", n, "--fs", "1000", "--teeth", "200,202"]),
        "the input speed is needed: give --rpm R or --estimate-speed",
    );
    assert_one_line_error(
        &hdvib(&["indicators", n, "--fs", "1000", "--teeth", "200,202"]),
        "--teeth needs --rpm R",
    );
}
