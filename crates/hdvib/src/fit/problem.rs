//! A fit problem: the spec's parameters and records checked against the model, each record's
//! lines read, and the weighted residuals of a parameter point (docs/model.md §16.2–16.3).

use rayon::prelude::*;
use toml::{Table, Value};

use super::forward::{period_lines, Observed, PeriodLines};
use super::measure::RecordSpectrum;
use super::params::{KeyPath, Param};
use super::spec::{Base, FitSpec, RpmSpec};
use super::FitError;
use crate::config::{self, ConfigText};
use crate::dof::Channel;
use crate::features::{feature_lines, FeatureOptions};
use crate::kinematics::Kinematics;
use crate::parameters::{Config, Preset, Speed};
use crate::signal::Window;
use crate::sweep::override_string;

/// Fewest samples a record may have.
pub const MIN_SAMPLES: usize = 256;
/// A line is read only if its neighbours' leakage through the Hann window, at the start
/// point's amplitudes, is at most this fraction of its own amplitude (0.3 dB).
pub const LEAKAGE_LIMIT: f64 = 0.035;
/// Neighbours farther than this many bins leak less than −100 dB through Hann: left out of the
/// leakage sum.
pub const LEAKAGE_REACH_BINS: f64 = 48.0;
/// The dB of an amplitude ratio: `20 / ln 10` dB per neper.
pub const DB_PER_NEPER: f64 = 20.0 / std::f64::consts::LN_10;
/// The smallest amplitude a dB is taken of (an exact zero of the model reads as −6000 dB).
const TINY: f64 = 1e-300;

/// A record as read by the caller: the samples in the channel's unit and the sample rate.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordData {
    /// Samples, in the channel's SI unit (m/s² for an acceleration).
    pub samples: Vec<f64>,
    /// Sample rate, Hz.
    pub sample_rate: f64,
}

/// How a line enters the objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LineKind {
    /// Measured above the noise: its level is matched.
    Value,
    /// Below `min_snr` noise standard deviations: the model may not exceed the bound.
    UpperBound,
}

/// A line of one record that the fit matches.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetLine {
    /// Harmonic `j` of the response frequency `1/T`.
    pub harmonic: usize,
    /// Its frequency `j/T`, Hz.
    pub hz: f64,
    /// The families that name it, e.g. `C0 n=2 k=0`.
    pub label: String,
    /// Measured amplitude, the channel's unit.
    pub measured: f64,
    /// The noise's standard deviation at the line, the channel's unit.
    pub noise: f64,
    /// Value or bound.
    pub kind: LineKind,
    /// The level matched, dB re 1 unit: the measured one, or the bound.
    pub target_db: f64,
    /// The standard deviation of the level, dB.
    pub sigma_db: f64,
}

/// A line left out because the record cannot read it apart from its neighbours.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UnresolvedLine {
    /// Frequency, Hz.
    pub hz: f64,
    /// The families that name it.
    pub label: String,
    /// Its neighbours' leakage over its own amplitude at the start point.
    pub leakage: f64,
}

/// A band whose level is matched.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetBand {
    /// Edges, Hz.
    pub low_hz: f64,
    /// Upper edge, Hz.
    pub high_hz: f64,
    /// Measured RMS, the channel's unit.
    pub measured_rms: f64,
    /// Standard deviation of the level, dB.
    pub sigma_db: f64,
}

/// A record ready to fit.
#[derive(Debug, Clone)]
pub struct FitRecord {
    /// Position in the spec.
    pub index: usize,
    /// The path as written.
    pub path: String,
    /// The channel's name.
    pub channel: String,
    /// What the model computes for it.
    pub observed: Observed,
    /// The record's config table (base, spec `set`, record `set`, its speed and sample rate),
    /// into which the parameters are set.
    pub table: Table,
    /// The input speed used, rpm.
    pub rpm: f64,
    /// Whether the speed was estimated from the record.
    pub rpm_estimated: bool,
    /// Sample rate, Hz.
    pub sample_rate: f64,
    /// Samples.
    pub samples: usize,
    /// Response period T, s.
    pub period: f64,
    /// Points per period of the forward model.
    pub points: usize,
    /// The lines matched.
    pub lines: Vec<TargetLine>,
    /// The lines left out, unresolved.
    pub unresolved: Vec<UnresolvedLine>,
    /// The bands matched.
    pub bands: Vec<TargetBand>,
    /// Highest line frequency considered, Hz.
    pub max_hz: f64,
    /// The sensor's noise density added to a band's model level (0 for a model channel),
    /// unit/√Hz.
    pub noise_density: f64,
}

impl FitRecord {
    /// Residuals this record contributes.
    pub fn residual_count(&self) -> usize {
        self.lines.len() + self.bands.len()
    }

    /// The level (dB) of each line and band that the record would read of the model's
    /// `lines`: a line with the record's noise added in power, a band with the sensor's.
    pub fn levels(&self, lines: &PeriodLines) -> (Vec<f64>, Vec<f64>) {
        // What the record would read of the model's line: E|S + N|² = A² + 2σ² for a line
        // of amplitude A in noise of σ per component (docs/model.md §16.2).
        let line_db = self
            .lines
            .iter()
            .map(|l| {
                let a = lines.amplitude.get(l.harmonic).copied().unwrap_or(0.0);
                db((a * a + 2.0 * l.noise * l.noise).sqrt())
            })
            .collect();
        let band_db = self
            .bands
            .iter()
            .map(|b| db(band_rms(lines, b.low_hz, b.high_hz, self.noise_density)))
            .collect();
        (line_db, band_db)
    }

    /// The weighted residuals of the model's `lines`: per line `(L_model − L_target)/σ` in dB
    /// (for a bound only its excess), then per band.
    pub fn residuals(&self, lines: &PeriodLines) -> Vec<f64> {
        let (line_db, band_db) = self.levels(lines);
        let mut out = Vec::with_capacity(self.residual_count());
        for (l, m) in self.lines.iter().zip(&line_db) {
            let r = (m - l.target_db) / l.sigma_db;
            out.push(match l.kind {
                LineKind::Value => r,
                LineKind::UpperBound => r.max(0.0),
            });
        }
        for (b, m) in self.bands.iter().zip(&band_db) {
            out.push((m - db(b.measured_rms)) / b.sigma_db);
        }
        out
    }
}

/// The level, dB re 1 unit, of an amplitude.
pub fn db(amplitude: f64) -> f64 {
    20.0 * amplitude.max(TINY).log10()
}

/// The RMS of the model's lines between the edges, with a white noise of `density` unit/√Hz.
fn band_rms(lines: &PeriodLines, low_hz: f64, high_hz: f64, density: f64) -> f64 {
    let power: f64 = lines
        .amplitude
        .iter()
        .enumerate()
        .filter(|(j, _)| {
            let f = *j as f64 / lines.period;
            f >= low_hz && f <= high_hz && *j > 0
        })
        .map(|(_, a)| a * a / 2.0)
        .sum();
    (power + density * density * (high_hz - low_hz)).sqrt()
}

/// A fit ready to run: the parameters, the records with their targets, the base config.
#[derive(Debug, Clone)]
pub struct FitProblem {
    /// The spec.
    pub spec: FitSpec,
    /// The base model's table (preset, config file, spec `set`).
    pub base_table: Table,
    /// The parameters, in the spec's order.
    pub params: Vec<Param>,
    /// The records.
    pub records: Vec<FitRecord>,
    /// The base config file's text, if any.
    pub config_text: Option<(String, String)>,
}

fn base_preset(spec: &FitSpec) -> Preset {
    match spec.base {
        Base::Preset(p) => p,
        Base::File(_) => Preset::Exp1,
    }
}

impl FitProblem {
    /// Checks `spec` against the model and reads each record's targets. `config_text` is the
    /// base config file's name and text when `base` is a path; `records` are the records'
    /// data in the spec's order. Nothing is fitted yet, but the model is evaluated once at the
    /// start point per record (to find the lines a record resolves).
    pub fn new(
        spec: FitSpec,
        config_text: Option<(String, String)>,
        records: Vec<RecordData>,
    ) -> Result<FitProblem, FitError> {
        let source = spec.source_name.clone();
        let spec_err = |key: &str, message: String| FitError::Spec {
            source_name: source.clone(),
            key: key.to_string(),
            message,
        };
        if records.len() != spec.records.len() {
            return Err(spec_err(
                "records",
                format!(
                    "{} records given for {} [[records]] entries",
                    records.len(),
                    spec.records.len()
                ),
            ));
        }
        let preset = base_preset(&spec);
        let file = config_text
            .as_ref()
            .map(|(name, text)| ConfigText { name, text });
        let base_overrides: Vec<String> = spec
            .set
            .iter()
            .map(|(k, v)| override_string(k, v))
            .collect();
        let base = config::load(preset, file, &base_overrides).map_err(|e| {
            spec_err(
                if spec.set.is_empty() { "base" } else { "set" },
                e.to_string(),
            )
        })?;
        let base_table = config::to_table(&base);

        let mut params = Vec::with_capacity(spec.params.len());
        for p in &spec.params {
            let key = format!("params.\"{}\"", p.key);
            let path = KeyPath::parse(&p.key).ok_or_else(|| {
                spec_err(
                    &key,
                    "is not a config key like mesh.stiffness or installation_error.flexspline[0]"
                        .to_string(),
                )
            })?;
            let value = path
                .get(&base_table)
                .map_err(|m| spec_err(&key, format!("{} {m}", p.key)))?;
            let start = p.start.unwrap_or(value);
            if !(p.min..=p.max).contains(&start) {
                return Err(spec_err(
                    &format!("{key}.min"),
                    format!(
                        "the bounds [{}, {}] exclude the start value {start} (the base model's); \
                         widen them or give start",
                        p.min, p.max
                    ),
                ));
            }
            // The key must take a number in the model (a value the config refuses at the
            // start is the user's to fix).
            let mut t = base_table.clone();
            path.set(&mut t, start)
                .map_err(|m| spec_err(&key, format!("{} {m}", p.key)))?;
            config_of(&t).map_err(|m| spec_err(&key, m))?;
            params.push(Param {
                spec: p.clone(),
                path,
                start,
            });
        }
        if spec
            .params
            .iter()
            .enumerate()
            .any(|(i, p)| spec.params[..i].iter().any(|q| q.key == p.key))
        {
            return Err(spec_err("params", "a key is listed twice".to_string()));
        }

        let mut problem = FitProblem {
            base_table,
            params,
            records: Vec::new(),
            config_text,
            spec,
        };
        let start = problem.start_values();
        let mut fitted = Vec::with_capacity(records.len());
        for (i, data) in records.into_iter().enumerate() {
            fitted.push(problem.prepare_record(i, data, &start)?);
        }
        problem.records = fitted;
        Ok(problem)
    }

    /// The start values of the parameters.
    pub fn start_values(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.start).collect()
    }

    /// Residuals in all, over the records.
    pub fn residual_count(&self) -> usize {
        self.records.iter().map(FitRecord::residual_count).sum()
    }

    fn prepare_record(
        &self,
        index: usize,
        data: RecordData,
        start: &[f64],
    ) -> Result<FitRecord, FitError> {
        let spec = &self.spec;
        let rs = &spec.records[index];
        let source = spec.source_name.clone();
        let rec_err = |message: String| FitError::Record {
            source_name: source.clone(),
            index,
            path: rs.path.clone(),
            message,
        };
        let key_err = |key: &str, message: String| FitError::Spec {
            source_name: source.clone(),
            key: format!("records[{index}].{key}"),
            message,
        };
        let channel = Channel::parse(&rs.channel).map_err(|e| key_err("channel", e))?;
        let observed = Observed::of(&channel).map_err(|e| key_err("channel", e))?;
        let fs = data.sample_rate;
        if !(fs.is_finite() && fs > 0.0) {
            return Err(rec_err(format!(
                "sample rate {fs} Hz: must be a positive number"
            )));
        }
        if data.samples.is_empty() {
            return Err(rec_err("the record is empty".to_string()));
        }
        if let Some(i) = data.samples.iter().position(|x| !x.is_finite()) {
            return Err(rec_err(format!(
                "sample {i} is {}: a record must be finite",
                data.samples[i]
            )));
        }
        if data.samples.len() < MIN_SAMPLES {
            return Err(rec_err(format!(
                "{} samples; a fit needs at least {MIN_SAMPLES}",
                data.samples.len()
            )));
        }
        let spectrum =
            RecordSpectrum::new(&data.samples, fs).map_err(|e| rec_err(e.to_string()))?;

        // The record's operating point: the base, the record's set, its sample rate.
        let mut overrides: Vec<String> = spec
            .set
            .iter()
            .chain(&rs.set)
            .map(|(k, v)| override_string(k, v))
            .collect();
        overrides.push(override_string("simulation.sample_rate", &Value::Float(fs)));
        let load = |overrides: &[String]| {
            let file = self
                .config_text
                .as_ref()
                .map(|(name, text)| ConfigText { name, text });
            config::load(base_preset(spec), file, overrides)
        };
        let provisional = load(&overrides).map_err(|e| key_err("set", e.to_string()))?;
        if provisional.operation.speed != Speed::Constant {
            return Err(key_err(
                "set",
                "a fit needs a constant speed (operation.speed = \"constant\"): the forward \
                 model is the steady state"
                    .to_string(),
            ));
        }
        if !provisional.faults.is_empty() {
            return Err(key_err(
                "set",
                "a fit is of the healthy drive: remove [[faults]] from its base".to_string(),
            ));
        }
        let teeth = (
            provisional.drive.flexspline_teeth,
            provisional.drive.circular_spline_teeth,
        );
        let fixed = provisional.drive.fixed;
        let o = &spec.objective;
        let (rpm, rpm_estimated) = match rs.rpm {
            RpmSpec::Given(r) => (r, false),
            RpmSpec::Estimate => {
                let k = Kinematics::new(teeth.0, teeth.1, fixed, 1.0);
                let f = spectrum
                    .estimate_input_hz(&k, None, o.max_order.min(20))
                    .ok_or_else(|| {
                        rec_err(
                            "no carrier found between 60 and 12000 rpm to estimate the speed \
                             from; give rpm"
                                .to_string(),
                        )
                    })?;
                (f * 60.0, true)
            }
        };
        overrides.push(override_string(
            "operation.input_speed_rpm",
            &Value::Float(rpm),
        ));
        let config = load(&overrides).map_err(|e| key_err("rpm", e.to_string()))?;
        let table = config::to_table(&config);
        let k = Kinematics::new(teeth.0, teeth.1, fixed, Kinematics::rpm_to_hz(rpm));
        let period = k.response_period;
        let nyquist = fs / 2.0;
        let default_max = match observed {
            Observed::Sensor => 0.8 * config.sensor.antialias_cutoff * fs,
            Observed::Translation(..) => 0.8 * nyquist,
        };
        let max_hz = o.max_hz.unwrap_or(default_max);
        if max_hz >= nyquist {
            return Err(key_err(
                "fs",
                format!(
                    "objective.max_hz = {max_hz} Hz is at or above the record's Nyquist \
                     frequency {nyquist} Hz: lower max_hz or record faster"
                ),
            ));
        }
        for (b, band) in o.bands.iter().enumerate() {
            if band.high_hz >= nyquist {
                return Err(FitError::Spec {
                    source_name: source.clone(),
                    key: format!("objective.bands[{b}].high_hz"),
                    message: format!(
                        "{} Hz is at or above records[{index}]'s Nyquist frequency {nyquist} Hz",
                        band.high_hz
                    ),
                });
            }
        }
        let features = feature_lines(
            &k,
            FeatureOptions {
                max_order: o.max_order,
                sidebands: o.sidebands,
                mesh_harmonics: o.mesh_harmonics,
            },
        );
        let mut harmonics: Vec<(usize, String)> = Vec::new();
        if o.lines {
            for l in features.lines.iter().filter(|l| l.hz <= max_hz) {
                let j = (l.hz * period).round() as usize;
                if j == 0 {
                    continue;
                }
                let label = format!("{} n={} k={}", l.family.name(), l.n, l.k);
                match harmonics.iter_mut().find(|(h, _)| *h == j) {
                    Some((_, names)) => {
                        names.push_str(" / ");
                        names.push_str(&label);
                    }
                    None => harmonics.push((j, label)),
                }
            }
            harmonics.sort_by_key(|(j, _)| *j);
            if harmonics.is_empty() {
                return Err(key_err(
                    "rpm",
                    format!(
                        "at {rpm} rpm no carrier line lies below {max_hz:.1} Hz \
                         (objective.max_hz): the record is too slow to fit lines"
                    ),
                ));
            }
        }

        // The model at the start point, to find the lines the record resolves.
        let highest = harmonics.last().map_or(0, |h| h.0) as f64 / period;
        let band_top = o.bands.iter().map(|b| b.high_hz).fold(0.0, f64::max);
        let min_points = (2.5 * highest.max(band_top) * period).ceil() as usize;
        let mut start_table = table.clone();
        for (p, x) in self.params.iter().zip(start) {
            p.path
                .set(&mut start_table, *x)
                .map_err(|m| key_err("set", m))?;
        }
        let model_err = |message: String| FitError::Model {
            source_name: source.clone(),
            index,
            message,
        };
        let start_config = config_of(&start_table).map_err(model_err)?;
        let at_start = period_lines(&start_config, observed, min_points, fs).map_err(model_err)?;
        let n = data.samples.len();
        let bins_per_harmonic = n as f64 / (fs * period);
        let reach = (LEAKAGE_REACH_BINS / bins_per_harmonic).ceil() as usize;
        let mut lines = Vec::new();
        let mut unresolved = Vec::new();
        for (j, label) in harmonics {
            let hz = j as f64 / period;
            let own = at_start.amplitude.get(j).copied().unwrap_or(0.0);
            let lo = j.saturating_sub(reach).max(1);
            let hi = (j + reach).min(at_start.amplitude.len() - 1);
            let leak: f64 = (lo..=hi)
                .filter(|&i| i != j)
                .map(|i| {
                    let offset = (i as f64 - j as f64) * bins_per_harmonic;
                    at_start.amplitude[i] * Window::Hann.relative_response(n, offset)
                })
                .sum();
            let measured = spectrum.amplitude_at(hz);
            let noise = spectrum.noise_sigma_at(hz);
            if leak > LEAKAGE_LIMIT * own {
                unresolved.push(UnresolvedLine {
                    hz,
                    label,
                    leakage: if own > 0.0 { leak / own } else { f64::INFINITY },
                });
                continue;
            }
            let model_var = (o.model_sigma_db * o.model_sigma_db).max(0.0);
            let (kind, target, sigma_noise_db) = if measured >= o.min_snr * noise && measured > 0.0
            {
                (LineKind::Value, measured, DB_PER_NEPER * noise / measured)
            } else {
                (
                    LineKind::UpperBound,
                    o.min_snr * noise,
                    DB_PER_NEPER / o.min_snr,
                )
            };
            // A floor of 1e-6 dB: a record without noise still gives finite weights.
            let sigma_db = (sigma_noise_db * sigma_noise_db + model_var)
                .sqrt()
                .max(1e-6);
            if kind == LineKind::UpperBound && target <= 0.0 {
                continue;
            }
            lines.push(TargetLine {
                harmonic: j,
                hz,
                label,
                measured,
                noise,
                kind,
                target_db: db(target),
                sigma_db,
            });
        }
        let bands = o
            .bands
            .iter()
            .map(|b| TargetBand {
                low_hz: b.low_hz,
                high_hz: b.high_hz,
                measured_rms: spectrum.band_rms(b.low_hz, b.high_hz),
                sigma_db: b.sigma_db,
            })
            .collect();
        if lines.iter().all(|l| l.kind == LineKind::UpperBound) && o.bands.is_empty() {
            return Err(rec_err(format!(
                "no fitted line stands above the noise ({} lines below {max_hz:.1} Hz, {} \
                 unresolved): a longer record, a lower noise or more orders \
                 (objective.max_order)",
                lines.len(),
                unresolved.len()
            )));
        }
        let noise_density = match observed {
            Observed::Sensor => config.sensor.noise_density,
            Observed::Translation(..) => 0.0,
        };
        Ok(FitRecord {
            index,
            path: rs.path.clone(),
            channel: rs.channel.clone(),
            observed,
            table,
            rpm,
            rpm_estimated,
            sample_rate: fs,
            samples: n,
            period,
            points: at_start.points,
            lines,
            unresolved,
            bands,
            max_hz,
            noise_density,
        })
    }

    /// The config of `table` with the parameters at `values`.
    fn with_values(&self, table: &Table, values: &[f64]) -> Result<Config, String> {
        let mut t = table.clone();
        for (p, x) in self.params.iter().zip(values) {
            p.path.set(&mut t, *x)?;
        }
        config_of(&t)
    }

    /// The config of record `r` with the parameters at `values`.
    pub fn record_config(&self, r: usize, values: &[f64]) -> Result<Config, String> {
        self.with_values(&self.records[r].table, values)
    }

    /// The base config with the parameters at `values` (what `fitted.toml` holds).
    pub fn fitted_config(&self, values: &[f64]) -> Result<Config, String> {
        self.with_values(&self.base_table, values)
    }

    /// The model's lines of record `r` at `values`.
    pub fn record_lines(&self, r: usize, values: &[f64]) -> Result<PeriodLines, String> {
        let rec = &self.records[r];
        let config = self.record_config(r, values)?;
        period_lines(&config, rec.observed, rec.points, rec.sample_rate)
    }

    /// The weighted residuals of record `r` at `values`.
    pub fn record_residuals(&self, r: usize, values: &[f64]) -> Result<Vec<f64>, String> {
        Ok(self.records[r].residuals(&self.record_lines(r, values)?))
    }

    /// All weighted residuals at `values`, records in order (evaluated in parallel).
    pub fn residuals(&self, values: &[f64]) -> Result<Vec<f64>, String> {
        let parts: Vec<Result<Vec<f64>, String>> = (0..self.records.len())
            .into_par_iter()
            .map(|r| self.record_residuals(r, values))
            .collect();
        let mut out = Vec::with_capacity(self.residual_count());
        for p in parts {
            out.extend(p?);
        }
        Ok(out)
    }
}

/// A config from its table, validated as a loaded one is.
fn config_of(table: &Table) -> Result<Config, String> {
    let config: Config = Value::Table(table.clone())
        .try_into()
        .map_err(|e: toml::de::Error| e.message().to_string())?;
    config::validate(&config).map_err(|e| e.to_string())?;
    Ok(config)
}
