//! `hdvib reproduce`: the paper's simulations and experiments (Sec. 4.3-6, Table 5) next to
//! hdvib's, in one self-contained report.
//!
//! Runs Exp. 1-4 (simulation, spectrum, feature matching, the periodic solution and the
//! first-order theory, the housing sensor's carrier groups against the body's: Fig. 21-22), the
//! theory line spectra (Fig. 10-11), the contact stiffnesses (Fig. 12), the modal analysis
//! (Fig. 22a), and writes `index.html` (figures as SVG files beside it; it
//! opens from disk with no network) and `summary.json` (every number of the report).

mod housing;
mod html;
mod origins;
mod summary;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{anyhow, Context, Result};
use clap::Args;
use hdvib::analysis::{analyze_spectrum, spectrum_of, Analysis};
use hdvib::config::KEY_DOCS;
use hdvib::features::{Family, FeatureOptions};
use hdvib::modal::ModeKind;
use hdvib::paper::{self, EXPERIMENTS, REPORTED_PEAKS};
use hdvib::signal::{find_peaks, PeakOptions, Window};
use hdvib::simulate::SimOptions;
use hdvib::theory::predict::{compare_lines, period_lines, SteadyStateOptions};
use hdvib::theory::spectra::TheoryOptions;
use hdvib::{Channel, Config, Dof, Model, Preset, Quantity};
use hdvib_io::manifest::Provenance;
use hdvib_io::staging::Staging;
use hdvib_io::write::write_json;

use crate::analyze_cmd::{write_outputs, OutputChoice};
use crate::args::{OutArgs, QuietArgs};
use crate::modes_cmd::FrfChoice;
use crate::simulate_cmd::explained;
use crate::spectrum_cmd::{plot_both_scales, Decorations};
use crate::theory_cmd::PlotRange;
use summary::*;

/// Arguments of `hdvib reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// The report's directory.
    #[command(flatten)]
    pub out: OutArgs,
    /// Shorter records (4 response periods instead of 10) and log-scale figures only.
    #[arg(long)]
    pub quick: bool,
    #[command(flatten)]
    pub quiet: QuietArgs,
}

/// Response periods of each experiment's record: full and quick.
const PERIODS_FULL: u32 = 10;
const PERIODS_QUICK: u32 = 4;
/// Feature lines searched: carriers up to this order, with this many fc sidebands (the
/// simulated spectra hold visible lines up to here; docs/model.md §6).
const ORDERS: u32 = 14;
const SIDEBANDS: u32 = 6;
/// Lines within this range of the largest are compared with the theory, dB.
const COMPARE_RANGE_DB: f64 = 60.0;

/// Runs `hdvib reproduce`.
pub fn run(args: &ReproduceArgs) -> Result<()> {
    let start = Instant::now();
    let staging = args.out.staging(&[])?;
    let steps = EXPERIMENTS.len() as u64 + 5;
    let bar = crate::progress::steps(steps, args.quiet.quiet);
    let periods = if args.quick {
        PERIODS_QUICK
    } else {
        PERIODS_FULL
    };

    // Each experiment's model, built once; exp1's serves the theory, stiffness and modes too.
    // Its sensor has no ADC (`sensor.adc_bits = 0`, which changes no other channel): the
    // housing section measures groups that lie under a 24-bit ADC's floor, and marks them.
    let models = EXPERIMENTS
        .iter()
        .map(|e| {
            let mut config = e.preset.config();
            config.sensor.adc_bits = 0;
            Model::new(&config)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let exp1 = EXPERIMENTS
        .iter()
        .position(|e| e.preset == Preset::Exp1)
        .map(|i| &models[i])
        .ok_or_else(|| anyhow!("the paper's experiments hold no exp1"))?;

    // The experiments, two at a time (each simulation and balance is single-threaded).
    bar.set_message("experiments");
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<ExperimentResult>>>> =
        Mutex::new((0..EXPERIMENTS.len()).map(|_| None).collect());
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, 2);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= EXPERIMENTS.len() {
                    break;
                }
                let r = experiment(&staging, &EXPERIMENTS[i], &models[i], periods, !args.quick);
                bar.inc(1);
                if let Ok(mut slots) = results.lock() {
                    slots[i] = Some(r);
                }
            });
        }
    });
    crate::interrupt::check()?;
    let mut experiments = Vec::new();
    for (e, r) in EXPERIMENTS.iter().zip(
        results
            .into_inner()
            .map_err(|_| anyhow!("an experiment thread failed"))?,
    ) {
        let r = r.ok_or_else(|| anyhow!("{} was not run", e.preset.name()))?;
        experiments.push(r.with_context(|| format!("reproducing {}", e.preset.name()))?);
    }

    let provenance = Provenance::preset(Preset::Exp1.name());
    crate::interrupt::check()?;
    bar.set_message("decoupling");
    let decoupling = decoupling_check(exp1)?;
    bar.inc(1);
    crate::interrupt::check()?;
    bar.set_message("theory");
    let theory_files = crate::theory_cmd::write_dir(
        &staging.subdir("theory")?,
        exp1,
        &provenance,
        &exp1.theory(&TheoryOptions::default())?,
        PlotRange {
            max_hz: 1100.0,
            zoom_order: 4,
        },
    )?;
    bar.inc(1);
    crate::interrupt::check()?;
    bar.set_message("stiffness");
    crate::stiffness_cmd::write_dir(
        &staging.subdir("stiffness")?,
        exp1.config(),
        &provenance,
        &hdvib::model::stiffness_report(exp1.config())?,
    )?;
    bar.inc(1);
    crate::interrupt::check()?;
    bar.set_message("modes");
    let modes = modal_summary(&staging, exp1, &provenance)?;
    bar.inc(1);
    crate::interrupt::check()?;
    bar.set_message("carrier origins");
    let carrier_origins = origins::carrier_origins(exp1)?;
    bar.inc(1);

    let mut summary = Summary {
        hdvib_version: hdvib::VERSION.to_string(),
        mode: if args.quick { "quick" } else { "full" }.to_string(),
        wall_time_s: 0.0,
        parameters: parameter_rows(exp1.resolved())?,
        disagreements: Vec::new(),
        experiments,
        decoupling,
        modes,
        roller_orders: roller_orders(exp1),
        carrier_origins,
        files: Vec::new(),
    };
    summary.disagreements = disagreements(&summary, exp1);
    summary.files = report_files(&summary, &theory_files, !args.quick);
    summary.wall_time_s = start.elapsed().as_secs_f64();
    write_json(
        &staging.path("summary.json"),
        &serde_json::to_value(&summary)?,
    )?;
    let page = html::render(&summary, &theory_files, !args.quick);
    std::fs::write(staging.path("index.html"), page)
        .with_context(|| format!("cannot write {}", staging.path("index.html").display()))?;
    write_json(
        &staging.path("run.json"),
        &hdvib_io::manifest::Manifest::new("reproduce")
            .set("mode", &summary.mode)
            .set("files", &summary.files)
            .set("wall_time_s", summary.wall_time_s)
            .into_value(),
    )?;
    bar.finish_and_clear();
    crate::interrupt::commit(staging)
}

/// Simulates, analyses and predicts one experiment; writes its figures into `<preset>/`.
fn experiment(
    staging: &Staging,
    e: &paper::Experiment,
    model: &Model,
    periods: u32,
    both_scales: bool,
) -> Result<ExperimentResult> {
    let config = model.config();
    let k = *model.kinematics();
    let options = SimOptions::from(&config.simulation).with_periods(periods);
    let t = Instant::now();
    let (yf_acc, xf_acc) = (
        Channel::new(Dof::Yf, Quantity::Acceleration),
        Channel::new(Dof::Xf, Quantity::Acceleration),
    );
    // sensor.acc leaves the other channels as they are, to the bit (docs/model.md §14).
    let response = model
        .simulate(
            &options,
            &[yf_acc, xf_acc, Channel::SENSOR],
            &mut crate::interrupt::progress,
        )
        .map_err(explained)?;
    let simulate_s = t.elapsed().as_secs_f64();
    let plan = response.plan;
    let missing = |c: Channel| anyhow!("{c} missing");
    let xf = response.get(xf_acc).ok_or_else(|| missing(xf_acc))?;
    let yf = response.get(yf_acc).ok_or_else(|| missing(yf_acc))?;
    let sensor = response
        .get(Channel::SENSOR)
        .ok_or_else(|| missing(Channel::SENSOR))?;
    let unit = Some(yf_acc.unit());
    // A synchronous record has every line on a bin: the rectangular window reads them exactly.
    let window = if plan.synchronous {
        Window::Rectangular
    } else {
        Window::Hann
    };
    let s = spectrum_of(yf, plan.sample_rate, window, None)?;
    let peaks = find_peaks(&s, &PeakOptions::default());
    let analysis = analyze_spectrum(
        s,
        peaks,
        yf.len(),
        plan.sample_rate,
        window,
        &k,
        FeatureOptions {
            max_order: ORDERS,
            sidebands: SIDEBANDS,
            mesh_harmonics: 2,
        },
        &[],
        None,
    )?;

    // Figures: the spectrum with the carriers, zooms at n = 4, 8, 10, and up past the mesh.
    let name = e.preset.name();
    let sub = staging.subdir(name)?;
    let title = format!(
        "{name} simulated yf.acc: {} rpm, fn = {:.4} Hz, fc = {:.4} Hz",
        e.rpm, k.input_hz, k.output_hz
    );
    write_outputs(
        &sub,
        &title,
        unit,
        &analysis,
        OutputChoice {
            orders: ORDERS,
            both_scales,
            spectrum_csv: false,
        },
    )?;
    let mesh_marker = [crate::plot::Marker {
        hz: k.mesh_hz,
        label: "fm".to_string(),
        group: 5,
    }];
    plot_both_scales(
        &sub,
        "spectrum_wide",
        &title,
        unit,
        &analysis.spectrum,
        &Decorations {
            band: Some((0.0, 1.2 * k.mesh_hz)),
            markers: &mesh_marker,
            legend: &[(5, "meshing frequency nf fn")],
            log_only: true,
            x_label: None,
        },
    )?;

    // Theory weighted by the model.
    let t = Instant::now();
    let ss = model.steady_state(&SteadyStateOptions {
        sample_rate: plan.sample_rate,
        ..SteadyStateOptions::default()
    })?;
    let balance_s = t.elapsed().as_secs_f64();
    let dof = ss.dof(Dof::Yf).ok_or_else(|| anyhow!("yf missing"))?;
    let measured = period_lines(yf, plan.duration, 1e-9);
    let exact = period_lines(&ss.acceleration[dof], ss.period, 1e-12);
    let first = period_lines(&ss.first_order_acceleration[dof], ss.period, 1e-12);
    let tolerance = 1e-6 * k.input_hz;
    let mut first_order = compare_lines(&first, &measured, COMPARE_RANGE_DB, tolerance);
    let f1_lines = model.first_order_lines(Dof::Yf, Quantity::Acceleration)?;
    let mut f1_frf = compare_lines(&f1_lines, &measured, COMPARE_RANGE_DB, tolerance);
    f1_frf.pairs.truncate(30);
    let mut exact_agreement = compare_lines(&exact, &measured, COMPARE_RANGE_DB, tolerance);
    let diff = |series: &[f64]| {
        let peak = yf.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        yf.iter()
            .enumerate()
            .map(|(i, x)| {
                let t = plan.t0 + i as f64 / plan.sample_rate;
                (x - ss.at_grid_time(series, t)).abs()
            })
            .fold(0.0, f64::max)
            / peak
    };
    let time_domain_difference = diff(&ss.acceleration[dof]);
    let first_order_time_difference = diff(&ss.first_order_acceleration[dof]);
    // Fig. 17's band around n = 4: the simulated lines with both predictions over them.
    let n4: Vec<f64> = [Family::CarrierInput, Family::CarrierPlus]
        .iter()
        .filter_map(|f| analysis.features.find(*f, 4, 0).map(|l| l.hz))
        .collect();
    if let [c0, cplus] = n4[..] {
        let band = |lines: &[(f64, f64)]| -> Vec<(f64, f64)> {
            lines
                .iter()
                .copied()
                .filter(|l| l.0 >= cplus - 6.5 * k.output_hz && l.0 <= c0 + 6.5 * k.output_hz)
                .collect()
        };
        let sim_band = band(&measured);
        let (f1_band, exact_band) = (band(&f1_lines), band(&exact));
        crate::plot::write_stem_comparison(
            &format!("{name}: simulated yf.acc lines around n = 4, with the theory's predictions"),
            "frequency [Hz]",
            "amplitude [m/s^2]",
            &sim_band,
            &[
                ("F1 x FRF (first order)", &f1_band),
                ("exact periodic solution", &exact_band),
            ],
            true,
            &sub.join("theory_vs_simulation_n4.png"),
            &sub.join("theory_vs_simulation_n4.svg"),
        )?;
    }
    first_order.pairs.truncate(30);
    exact_agreement.pairs.truncate(30);

    let largest = measured
        .iter()
        .copied()
        .fold((0.0, 0.0), |m, l| if l.1 > m.1 { l } else { m });
    let rel_db = |a: f64| 20.0 * (a / largest.1).log10();
    let at = |hz: f64| -> f64 {
        analysis
            .spectrum
            .nearest_index(hz)
            .map_or(0.0, |i| analysis.spectrum.amplitude[i])
    };
    let odd = (1..=15)
        .step_by(2)
        .map(|n| at(n as f64 * k.input_hz))
        .fold(0.0, f64::max);
    let db_or_zero = |a: f64| (a > 0.0).then(|| rel_db(a));
    let nyquist = plan.sample_rate / 2.0;
    let below_nyquist = |hz: f64| (hz < nyquist).then(|| at(hz)).and_then(db_or_zero);
    let absent_lines = AbsentLines {
        mesh_db: below_nyquist(k.mesh_hz),
        mesh_above_nyquist: k.mesh_hz >= nyquist,
        mesh2_db: below_nyquist(2.0 * k.mesh_hz),
        mesh2_above_nyquist: 2.0 * k.mesh_hz >= nyquist,
        odd_order_db: db_or_zero(odd),
        largest: (largest.1, largest.0),
    };
    let resonant_band = resonant_band(model, &measured, largest.1)?;
    let housing = housing::housing_path(model, yf, sensor, plan.duration, plan.response_period);

    let xy_shared = shared_lines(&measured, xf, plan.duration, 40);
    let carriers = carrier_rows(e.preset, &analysis, largest.1);
    let speed_fit = speed_fit(&carriers, k.input_hz);
    Ok(ExperimentResult {
        preset: name.to_string(),
        rpm: e.rpm,
        teeth: (
            config.drive.flexspline_teeth,
            config.drive.circular_spline_teeth,
        ),
        ratio: e.ratio.to_string(),
        input_hz: k.input_hz,
        output_hz: k.output_hz,
        mesh_hz: k.mesh_hz,
        paper_input_hz: e.input_hz,
        paper_output_hz: e.output_hz,
        record: Record {
            periods,
            samples: plan.samples,
            duration_s: plan.duration,
            sample_rate: plan.sample_rate,
            settle_s: plan.t0,
            window: window.to_string(),
            synchronous: plan.synchronous,
        },
        simulate_s,
        balance_s,
        peaks: analysis.peaks.len(),
        matched: analysis.report.matched.len(),
        unmatched: analysis
            .report
            .unmatched
            .iter()
            .take(10)
            .map(|u| (u.hz, rel_db(u.amplitude)))
            .collect(),
        energy_share: analysis.report.energy_share,
        strongest: strongest_lines(&analysis, 12),
        carriers,
        speed_fit,
        absent_lines,
        resonant_band,
        housing,
        theory: TheoryAgreement {
            f1_frf,
            first_order,
            exact: exact_agreement,
            iterations: ss.iterations(),
            time_domain_difference,
            first_order_time_difference,
        },
        xy_shared,
    })
}

/// The strongest matched peaks with their labels.
fn strongest_lines(a: &Analysis, count: usize) -> Vec<StrongLine> {
    let mut m: Vec<_> = a.report.matched.iter().collect();
    m.sort_by(|x, y| y.amplitude.total_cmp(&x.amplitude));
    m.into_iter()
        .take(count)
        .map(|m| StrongLine {
            hz: m.measured_hz,
            amplitude: m.amplitude,
            label: label(m.family, m.n, m.k),
        })
        .collect()
}

fn label(family: Family, n: u32, k: i32) -> String {
    if k == 0 {
        format!("{}({n})", family.name())
    } else {
        format!("{}({n}){k:+}", family.name())
    }
}

/// The carriers of n = 4, 8, 10: the paper's peaks where it reports them, the nominal formula,
/// and the simulated peak nearest it.
fn carrier_rows(preset: Preset, a: &Analysis, largest: f64) -> Vec<CarrierRow> {
    let mut rows = Vec::new();
    for n in [4u32, 8, 10] {
        for family in [
            Family::CarrierInput,
            Family::CarrierMinus,
            Family::CarrierPlus,
        ] {
            let Some(line) = a.features.find(family, n, 0) else {
                continue;
            };
            let paper_hz = REPORTED_PEAKS
                .iter()
                .find(|p| p.preset == preset && p.family == family && p.n == n)
                .map(|p| p.hz);
            let peak = a
                .peaks
                .iter()
                .filter(|p| (p.frequency - line.hz).abs() <= a.tolerance)
                .min_by(|x, y| {
                    (x.frequency - line.hz)
                        .abs()
                        .total_cmp(&(y.frequency - line.hz).abs())
                });
            rows.push(CarrierRow {
                family: family.name().to_string(),
                n,
                paper_hz,
                nominal_hz: line.hz,
                simulated_hz: peak.map(|p| p.frequency),
                simulated_amplitude: peak.map(|p| p.amplitude),
                simulated_relative_db: peak.map(|p| 20.0 * (p.amplitude / largest).log10()),
            });
        }
    }
    rows
}

/// Fraction of the `count` strongest of the lines `a` (within 120 dB of their largest) that are
/// lines of the record `b` too (within 80 dB of b's largest).
fn shared_lines(a: &[(f64, f64)], b: &[f64], duration: f64, count: usize) -> f64 {
    let largest = a.iter().map(|l| l.1).fold(0.0, f64::max);
    let mut la: Vec<(f64, f64)> = a.iter().copied().filter(|l| l.1 > 1e-6 * largest).collect();
    la.sort_by(|x, y| y.1.total_cmp(&x.1));
    la.truncate(count);
    let lb = period_lines(b, duration, 1e-4);
    let shared = la
        .iter()
        .filter(|l| lb.iter().any(|m| (m.0 - l.0).abs() < 1e-9 * l.0.max(1.0)))
        .count();
    shared as f64 / la.len().max(1) as f64
}

/// One period of exp1 integrated as the coupled 18-state system and as the translational one.
fn decoupling_check(exp1: &Model) -> Result<Decoupling> {
    let mut options = SimOptions::from(&exp1.config().simulation).with_periods(1);
    options.threads = 1;
    let (yf, tf) = (
        Channel::new(Dof::Yf, Quantity::Acceleration),
        Channel::new(Dof::Tf, Quantity::Acceleration),
    );
    let both = exp1
        .simulate(&options, &[yf, tf], &mut crate::interrupt::progress)
        .map_err(explained)?;
    let alone = exp1
        .simulate(&options, &[yf], &mut crate::interrupt::progress)
        .map_err(explained)?;
    let (a, b) = (
        both.get(yf).unwrap_or_default(),
        alone.get(yf).unwrap_or_default(),
    );
    Ok(Decoupling {
        coupled_vs_translational: a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max),
        peak: b.iter().fold(0.0, |m, x| m.max(x.abs())),
    })
}

/// The modal table of exp1, its FRF figure into `modes/` as `hdvib modes` writes it, and the
/// FRF against the rig's resonance.
fn modal_summary(staging: &Staging, exp1: &Model, provenance: &Provenance) -> Result<ModalSummary> {
    let model = exp1.linear_model()?;
    let model_modes = model.modes();
    crate::modes_cmd::write_dir(
        &staging.subdir("modes")?,
        exp1,
        provenance,
        &model,
        &model_modes,
        &FrfChoice {
            input: Dof::Yf,
            output: Channel::new(Dof::Yf, Quantity::Acceleration),
            max_hz: 35_000.0,
            points: 35_001,
        },
    )?;
    let modes: Vec<ModeRow> = model_modes
        .iter()
        .map(|m| ModeRow {
            natural_hz: m.natural_hz,
            damping_ratio: m.damping_ratio,
            dominant: format!("{} ({})", m.dominant, m.description),
            share: m.energy_share[m.dominant_index],
        })
        .collect();
    let rig = paper::RIG_RESONANCE_HZ;
    let nearest = modes
        .iter()
        .map(|m| m.natural_hz)
        .min_by(|a, b| (a - rig).abs().total_cmp(&(b - rig).abs()))
        .unwrap_or(f64::NAN);
    let yf = Dof::Yf.index();
    let gain = model.receptance(rig)[(yf, yf)].norm() / model.receptance(0.0)[(yf, yf)].norm();
    let lowest_translational = model_modes
        .iter()
        .filter(|m| m.kind == ModeKind::Translational)
        .map(|m| m.natural_hz)
        .fold(f64::INFINITY, f64::min);
    // The FRF below 12 kHz with the rig's resonance marked.
    let grid: Vec<f64> = (0..=12_000).map(f64::from).collect();
    let frf: Vec<f64> = model
        .frf(yf, yf, Quantity::Acceleration, &grid)
        .iter()
        .map(|h| h.norm())
        .collect();
    let mut markers: Vec<crate::plot::Marker> = modes
        .iter()
        .filter(|m| m.natural_hz < 12_000.0)
        .map(|m| crate::plot::Marker {
            hz: m.natural_hz,
            label: format!("{:.0} Hz", m.natural_hz),
            group: 0,
        })
        .collect();
    markers.push(crate::plot::Marker {
        hz: rig,
        label: format!("rig {rig:.0} Hz"),
        group: 2,
    });
    crate::plot::write_spectrum_plot(
        &crate::plot::SpectrumPlot {
            title: "exp1 averaged model: yf acceleration per unit force at yf",
            x_label: "frequency [Hz]",
            y_label: "|H| [(m/s^2)/N]",
            frequencies: &grid,
            amplitudes: &frf,
            log_y: true,
            band: None,
            markers: &markers,
            legend: &[
                (0, "modes of the model"),
                (2, "the rig's measured resonance (Fig. 22)"),
            ],
        },
        &staging.path("frf_rig.png"),
        &staging.path("frf_rig.svg"),
    )?;
    let statement = format!(
        "No mode of the model lands near the rig's {rig:.0} Hz resonance (Fig. 22): the nearest is at \
         {nearest:.0} Hz, and the lowest translational mode (the accelerometer's) is at \
         {lowest_translational:.0} Hz. At {rig:.0} Hz the model's yf receptance is only {gain:.3} times \
         its static value, so the model cannot reproduce the swelling of the sidebands near 1000 Hz \
         that the paper measures (Fig. 21); that resonance belongs to the rig (housing, mounting), \
         which the 9-DoF model does not contain."
    );
    Ok(ModalSummary {
        modes,
        rig_resonance_hz: rig,
        nearest_mode_hz: nearest,
        receptance_gain_at_rig_resonance: gain,
        statement,
    })
}

/// Every leaf key of the (resolved) config with its value and source.
fn parameter_rows(config: &Config) -> Result<Vec<ParameterRow>> {
    let value = toml::Value::try_from(config)?;
    let mut rows = Vec::new();
    for d in KEY_DOCS {
        let mut v = &value;
        let mut found = true;
        for part in d.key.split('.') {
            match v.get(part) {
                Some(x) => v = x,
                None => {
                    found = false;
                    break;
                }
            }
        }
        if !found || v.is_table() {
            continue;
        }
        rows.push(ParameterRow {
            key: d.key.to_string(),
            meaning: d.meaning.to_string(),
            value: v.to_string(),
            unit: d.unit.to_string(),
            source: d.source.to_string(),
            assumed: d.source.to_lowercase().contains("assumed"),
        });
    }
    Ok(rows)
}

/// The least-squares input frequency of the paper's reported peaks (each carrier is a fixed
/// multiple of fn, fc = fn / ratio), and how far the peaks sit from it; `None` where the paper
/// reports no peaks.
fn speed_fit(carriers: &[CarrierRow], input_hz: f64) -> Option<SpeedFit> {
    let reported: Vec<(f64, f64)> = carriers
        .iter()
        .filter_map(|c| {
            c.paper_hz
                .map(|p| (c.nominal_hz / input_hz, p - c.nominal_hz))
        })
        .collect();
    if reported.is_empty() {
        return None;
    }
    let lo = reported.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
    let hi = reported
        .iter()
        .map(|r| r.1)
        .fold(f64::NEG_INFINITY, f64::max);
    // paper = multiple · fitted, in the least-squares sense.
    let paper = |(m, offset): (f64, f64)| m * input_hz + offset;
    let fitted = reported.iter().map(|&r| r.0 * paper(r)).sum::<f64>()
        / reported.iter().map(|r| r.0 * r.0).sum::<f64>();
    let residual = reported
        .iter()
        .map(|&r| (paper(r) - r.0 * fitted).abs())
        .fold(0.0, f64::max);
    Some(SpeedFit {
        offsets_hz: (lo, hi),
        fitted_input_hz: fitted,
        change_percent: 100.0 * (fitted / input_hz - 1.0),
        residual_hz: residual,
        explains: residual <= 0.01,
    })
}

/// The strongest of the simulated `lines` (Hz, amplitude) between 0.9 times the lowest and 1.1
/// times the highest translational mode of `model`, relative to `largest` (dB).
fn resonant_band(model: &Model, lines: &[(f64, f64)], largest: f64) -> Result<ResonantBand> {
    let modes = model.modes()?;
    let translational = modes
        .iter()
        .filter(|m| m.kind == ModeKind::Translational)
        .map(|m| m.natural_hz);
    let lo = translational.clone().fold(f64::INFINITY, f64::min);
    let hi = translational.fold(0.0, f64::max);
    let band_hz = (0.9 * lo, 1.1 * hi);
    let strongest = lines
        .iter()
        .filter(|l| l.0 >= band_hz.0 && l.0 <= band_hz.1 && l.1 > 0.0)
        .max_by(|a, b| a.1.total_cmp(&b.1));
    Ok(ResonantBand {
        band_hz,
        strongest_hz: strongest.map(|l| l.0),
        strongest_db: strongest.map(|l| 20.0 * (l.1 / largest).log10()),
    })
}

/// The nonzero even orders of the resolved roller series of `exp1`.
fn roller_orders(exp1: &Model) -> RollerOrders {
    let rollers = exp1.resolution().rollers;
    let nonzero = |s: &hdvib::series::StiffnessSeries| -> Vec<u32> {
        (1u32..)
            .zip(&s.even_orders)
            .filter(|(_, a)| **a != 0.0)
            .map(|(i, _)| 2 * i)
            .collect()
    };
    RollerOrders {
        fitted: exp1.config().rollers.orders,
        nonzero_x: nonzero(&rollers.x),
        nonzero_y: nonzero(&rollers.y),
        nonzero_tau: nonzero(&rollers.tau),
    }
}

/// Orders as "2 fn, 4 fn", or "none".
fn orders_text(orders: &[u32]) -> String {
    if orders.is_empty() {
        "no even order".to_string()
    } else {
        let list: Vec<String> = orders.iter().map(|n| format!("{n} fn")).collect();
        list.join(", ")
    }
}

/// Fig. 12's seven even orders against the fitted roller series.
fn roller_statement(r: &RollerOrders, rollers: u32, input_hz: f64) -> String {
    format!(
        "Fig. 12 shows the roller stiffness kwfy with a mean and seven even orders of fn below \
         700 Hz (Sec. 5.1). hdvib fits the roller model with {} even orders (rollers.orders, up to \
         {:.0} Hz at this speed) and finds kwfx with {}, kwfy with {} and kwfτ with {} besides the \
         mean; the other fitted orders are exactly zero for the assumed roller set ({} evenly \
         spaced rollers, docs/model.md §3 and §11 a.7). The paper does not give its roller data, so \
         the model's feedback through the rollers (F3) holds fewer lines than the paper's.",
        r.fitted,
        2.0 * f64::from(r.fitted) * input_hz,
        orders_text(&r.nonzero_x),
        orders_text(&r.nonzero_y),
        orders_text(&r.nonzero_tau),
        rollers,
    )
}

/// Fig. 13b's amplified high-frequency sidebands against the lines of the model near its
/// translational modes.
fn resonant_band_statement(e: &ExperimentResult, modes: &ModalSummary) -> String {
    let b = &e.resonant_band;
    let strongest = match (b.strongest_hz, b.strongest_db) {
        (Some(hz), Some(db)) => {
            format!("its strongest line is at {db:.0} dB relative to the largest, at {hz:.0} Hz")
        }
        _ => "it holds no line at all".to_string(),
    };
    let damping = modes
        .modes
        .iter()
        .filter(|m| m.natural_hz >= b.band_hz.0 && m.natural_hz <= b.band_hz.1)
        .map(|m| m.damping_ratio)
        .fold(f64::INFINITY, f64::min);
    // A line 100 dB below the largest is invisible on any plot of the paper's.
    let visible = b.strongest_db.is_some_and(|db| db > -100.0);
    let verdict = if visible {
        format!("a band of lines like the paper's: {strongest}")
    } else {
        format!(
            "no such band: around its translational modes {strongest}. The resonances lift the \
             lines there, but the lines the feedback carries that high are too weak for the lift \
             to show; the paper's band needs lines or modes the model does not have"
        )
    };
    format!(
        "The paper's Fig. 13b shows the simulated sidebands \"amplified immediately because of the \
         resonant peaks in the frequency response function\" in a high-frequency band (Sec. 5.2). \
         Between 0.9 times the lowest and 1.1 times the highest translational mode of the model \
         ({:.0}-{:.0} Hz, damping ratios from {damping:.1e}) hdvib's {} spectrum has {verdict}.",
        b.band_hz.0, b.band_hz.1, e.preset
    )
}

/// The carriers' origin cases against the paper's Conclusion (2).
fn origin_statement(cases: &[CarrierOrigin]) -> Option<String> {
    let level = |v: Option<f64>| {
        v.map_or("absent (below −240 dB)".to_string(), |db| {
            format!("{db:.0} dB")
        })
    };
    let pair = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (None, None) => "both absent (below −240 dB)".to_string(),
        _ => format!("{} and {}", level(a), level(b)),
    };
    let case = |name: &str| cases.iter().find(|c| c.case == name);
    let (all, constant, no_cs, no_fs) = (
        case("exp1")?,
        case("constant kfc")?,
        case("constant kfc, no CS eccentricity")?,
        case("constant kfc, no FS eccentricity")?,
    );
    let absent = |v: Option<f64>| v.is_none_or(|db| db < -200.0);
    let measured = format!(
        "What the carriers come from, by the model (exp1's exact periodic yf acceleration with \
         sources removed, strongest line per family relative to the full model's largest, table \
         above): with kfc constant they stand at {}, {} and {} (C0, C−, C+); with the circular \
         spline's eccentricity zeroed as well, C0 is {} and C− and C+ are {}; with the \
         flexspline's zeroed instead, C0 is {} and C− and C+ are {}. The strongest line off \
         the carriers is {} with kfc constant and {} with the cyclic kfc(t).",
        level(constant.c0_db),
        level(constant.c_minus_db),
        level(constant.c_plus_db),
        level(no_cs.c0_db),
        pair(no_cs.c_minus_db, no_cs.c_plus_db),
        level(no_fs.c0_db),
        pair(no_fs.c_minus_db, no_fs.c_plus_db),
        level(constant.other_db),
        level(all.other_db),
    );
    let separated = !absent(constant.c0_db)
        && !absent(constant.c_minus_db)
        && !absent(constant.c_plus_db)
        && absent(no_cs.c_minus_db)
        && absent(no_cs.c_plus_db)
        && !absent(no_cs.c0_db)
        && absent(no_fs.c0_db);
    let modulates = all.other_db.unwrap_or(f64::NEG_INFINITY)
        > constant.other_db.unwrap_or(f64::NEG_INFINITY) + 6.0;
    let reading = if separated && modulates {
        "So the carriers come from the eccentricities turning with the mesh direction, C0 from \
         the flexspline's and C∓ from the circular spline's, and need no time-varying load; the \
         cyclic load, through kfc(t), adds the ±k fc sidebands. The paper's Conclusion (2) ties \
         both to the load: \"under time-varying load, the vibration response contains the carrier \
         frequency located at nfn, nfn − (n − 1)fc, and nfn − (n + 1)fc, as well as the modulation \
         frequency of multiple output frequencies\"; in the model the load explains the \
         modulation, not the carriers."
    } else {
        "These cases do not separate the carriers' sources as docs/model.md §6.2 derives (C0 from \
         the flexspline's eccentricity, C∓ from the circular spline's, the sidebands from the \
         cyclic kfc(t)); set them beside the paper's Conclusion (2), which ties carriers and \
         modulation to the time-varying load."
    };
    Some(format!("{measured} {reading}"))
}

/// What disagrees with the paper, from the numbers.
fn disagreements(s: &Summary, exp1: &Model) -> Vec<String> {
    let mut out = Vec::new();
    for e in &s.experiments {
        let Some(fit) = &e.speed_fit else { continue };
        let off_simulated = e
            .carriers
            .iter()
            .filter_map(|c| c.simulated_hz.map(|h| (h - c.nominal_hz).abs()))
            .fold(0.0, f64::max);
        let verdict = if fit.explains {
            format!(
                "An input speed of fn = {:.4} Hz ({:+.3} %) explains them to {:.3} Hz: the rig ran \
                 slightly off its nominal speed.",
                fit.fitted_input_hz, fit.change_percent, fit.residual_hz
            )
        } else {
            format!(
                "No single input speed explains the offsets: the best fit, fn = {:.4} Hz \
                 ({:+.3} %), still leaves a peak {:.3} Hz off, more than the printed precision \
                 (0.01 Hz); they look like reading or resolution errors of the measured spectrum, \
                 not a feature of the model.",
                fit.fitted_input_hz, fit.change_percent, fit.residual_hz
            )
        };
        out.push(format!(
            "{}: the paper's carrier peaks lie {:+.3} to {:+.3} Hz from the nominal formulas, \
             hdvib's simulated peaks on them (within {off_simulated:.1e} Hz). {verdict}",
            e.preset, fit.offsets_hz.0, fit.offsets_hz.1
        ));
    }
    let odd = s
        .experiments
        .iter()
        .filter_map(|e| e.absent_lines.odd_order_db)
        .fold(f64::NEG_INFINITY, f64::max);
    out.push(format!(
        "The paper measures lines at odd orders of fn (Sec. 6.1) and blames imperfect \
         centrosymmetry; the model is centrosymmetric by default (installation_error.asymmetry = 0) \
         and its odd orders are at most {odd:.0} dB relative to the largest line, i.e. numerically \
         absent. A nonzero asymmetry puts them back (theory: E gains even orders)."
    ));
    out.push(
        "The paper reports almost nothing at the meshing frequency; the model has exactly no \
         tooth-passing term in kfc(t), so its mesh line is at the rounding floor (table above). \
         Both say the same; the model cannot say how small the measured line is."
            .to_string(),
    );
    if !s.modes.statement.is_empty() {
        out.push(s.modes.statement.clone());
    }
    out.push(roller_statement(
        &s.roller_orders,
        exp1.config().rollers.count,
        exp1.kinematics().input_hz,
    ));
    if let Some(e) = s.experiments.first() {
        out.push(resonant_band_statement(e, &s.modes));
    }
    if let Some(text) = origin_statement(&s.carrier_origins) {
        out.push(text);
    }
    let config = exp1.config();
    if let Ok(m) = hdvib::contact::mesh::mesh_model(&config.mesh_geometry()) {
        out.push(format!(
            "The paper's mesh stiffness kfc = {:.0} N/m, αfc = {:.3} rad and rfc = {:.4} m are used as \
             given (mesh.source = \"given\"). hdvib's meshing-force model (Eq. 1-6) with the assumed \
             pressure angle, zone angles and tooth width gives kfc = {:.3e} N/m, αfc = {:.3} rad, \
             rfc = {:.4} m (mesh.source = \"derived\"): the paper's numbers cannot be recovered from \
             the geometry it prints.",
            config.mesh.stiffness, config.mesh.angle, config.mesh.radius, m.stiffness, m.angle, m.radius
        ));
    }
    out.push(
        "The paper gives its measured amplitudes only as figures; this report compares frequencies \
         and the structure of the spectrum, not measured amplitudes."
            .to_string(),
    );
    out
}

/// The files of the report.
fn report_files(s: &Summary, theory: &[String], both_scales: bool) -> Vec<FileEntry> {
    let f = |name: String, holds: &str| FileEntry {
        name,
        holds: holds.to_string(),
    };
    let mut files = vec![
        f(
            "index.html".into(),
            "the report (open in a browser; no network needed)",
        ),
        f("summary.json".into(), "every number of the report"),
        f("run.json".into(), "this run's manifest"),
        f(
            "frf_rig.png".into(),
            "the model's yf receptance against the rig's measured resonance (Fig. 22)",
        ),
        f("frf_rig.svg".into(), "the same as SVG"),
    ];
    for t in theory {
        files.push(f(
            format!("theory/{t}"),
            "a theory line spectrum (Fig. 10-11)",
        ));
    }
    files.push(f(
        "stiffness/".into(),
        "the contact stiffnesses (Fig. 12), as `hdvib stiffness` writes them",
    ));
    files.push(f(
        "modes/".into(),
        "the modal table and FRF (Fig. 22a), as `hdvib modes` writes them",
    ));
    for e in &s.experiments {
        files.push(f(
            format!("{}/", e.preset),
            if both_scales {
                "the simulated spectrum of yf.acc (spectrum.npy), its peaks (peaks.csv), plots in linear and log scale with zooms at n = 4, 8, 10, the theory against the simulation around n = 4 (PNG and SVG)"
            } else {
                "the simulated spectrum of yf.acc (spectrum.npy), its peaks (peaks.csv), log-scale plots with zooms at n = 4, 8, 10, the theory against the simulation around n = 4 (PNG and SVG)"
            },
        ));
    }
    files
}
