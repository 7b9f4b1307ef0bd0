//! The results of [`reproduce`](super::reproduce) as plain data: what `hdvib reproduce`'s
//! `summary.json` holds (less its file list) and its report renders. Nothing here computes,
//! draws or writes.

use serde::{Deserialize, Serialize};

use crate::analysis::EnergyShare;
use crate::theory::predict::Agreement;

/// Everything [`reproduce`](super::reproduce) found: the paper's experiments and analyses beside
/// hdvib's, every number of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// hdvib's version.
    pub hdvib_version: String,
    /// `"full"` or `"quick"` ([`ReproduceOptions::quick`](super::ReproduceOptions::quick)).
    pub mode: String,
    /// Wall time of the run, s: of [`reproduce`](super::reproduce) alone (`hdvib reproduce`
    /// replaces it by its own, which includes writing the report).
    pub wall_time_s: f64,
    /// The parameters of the paper's drive (exp1) with their sources.
    pub parameters: Vec<ParameterRow>,
    /// One entry per experiment of Table 5.
    pub experiments: Vec<ExperimentResult>,
    /// Translation and torsion decouple (docs/model.md §5, Eq. 30).
    pub decoupling: Decoupling,
    /// The time-averaged model's modes beside the rig's resonance.
    pub modes: ModalSummary,
    /// The orders of the roller stiffness series the model fits, against Fig. 12's seven.
    pub roller_orders: RollerOrders,
    /// What the carriers come from: exp1's exact periodic solution with sources removed.
    pub carrier_origins: Vec<CarrierOrigin>,
    /// Where hdvib and the paper disagree, in words.
    pub disagreements: Vec<String>,
    /// Every number of the paper's text or tables that hdvib's results are compared with: the
    /// comparisons against an independent reference (the rest of the report compares hdvib with
    /// itself or with the theory it implements).
    pub paper_comparisons: Vec<PaperComparison>,
    /// What the paper shows that the report does not compare, and why, in words.
    pub not_compared: Vec<String>,
}

/// One number of the paper against hdvib's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperComparison {
    /// What is compared, e.g. `"carrier C0(4)"` or `"input frequency fn"`.
    pub quantity: String,
    /// The experiment (`exp1` ...), or `"exp1 (model)"` for a property of exp1's model.
    pub experiment: String,
    /// Where the paper gives it: `"Table 5"`, `"text, Sec. 6.1"`, ...
    pub source: String,
    /// How the paper's value was read: printed as a number in the text or a table (the report
    /// reads no value off a figure).
    pub read: String,
    /// The paper's value, in `unit`.
    pub paper: f64,
    /// hdvib's value, in `unit`.
    pub hdvib: f64,
    /// Unit of both values (`"Hz"`, or `"-"` for a count).
    pub unit: String,
    /// The largest |hdvib − paper| that counts as agreement, in `unit`.
    pub tolerance: f64,
    /// Why that tolerance.
    pub tolerance_reason: String,
    /// |hdvib − paper| ≤ tolerance.
    pub agrees: bool,
}

/// One configuration key with its value and source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParameterRow {
    /// Dotted key, e.g. `mesh.stiffness`.
    pub key: String,
    /// Meaning.
    pub meaning: String,
    /// The value hdvib uses (TOML text).
    pub value: String,
    /// SI unit.
    pub unit: String,
    /// Where it comes from (a paper table, docs/model.md, or "assumed").
    pub source: String,
    /// True when the paper does not give it.
    pub assumed: bool,
}

/// One experiment re-run: hdvib's results for one experiment of Table 5.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperimentResult {
    /// Preset name, e.g. `exp1`.
    pub preset: String,
    /// Input speed, rpm.
    pub rpm: f64,
    /// Teeth of flexspline and circular spline.
    pub teeth: (u32, u32),
    /// Ratio as the paper prints it.
    pub ratio: String,
    /// True when the paper does not give the tooth counts (Exp. 3 and 4: Table 5 gives only the
    /// ratio).
    pub teeth_assumed: bool,
    /// Where the tooth counts come from.
    pub teeth_source: String,
    /// fn, Hz.
    pub input_hz: f64,
    /// fc, Hz.
    pub output_hz: f64,
    /// Meshing frequency, Hz.
    pub mesh_hz: f64,
    /// The paper's fn and fc (Table 5), Hz.
    pub paper_input_hz: f64,
    /// The paper's fc, Hz.
    pub paper_output_hz: f64,
    /// Record: response periods, samples, length (s), window.
    pub record: Record,
    /// Wall time of the simulation, s.
    pub simulate_s: f64,
    /// Wall time of the harmonic balance, s.
    pub balance_s: f64,
    /// Peaks found in the simulated yf.acc spectrum.
    pub peaks: usize,
    /// Of these, matched to a feature line.
    pub matched: usize,
    /// Of these, on a feature line's frequency but not claimed: carrier sidebands standing
    /// without a found neighbour or carrier (docs/model.md §9.16).
    #[serde(default)]
    pub rejected: usize,
    /// Unmatched peaks: (Hz, amplitude relative to the largest peak in dB), strongest first.
    pub unmatched: Vec<(f64, f64)>,
    /// Energy shares of the simulated spectrum.
    pub energy_share: EnergyShare,
    /// The strongest simulated lines with their families.
    pub strongest: Vec<StrongLine>,
    /// The paper's reported carriers (or, for Exp. 3 and 4, the nominal ones) beside hdvib's.
    pub carriers: Vec<CarrierRow>,
    /// The input speed that best explains the paper's reported peaks (Exp. 1 and 2 only).
    pub speed_fit: Option<SpeedFit>,
    /// Meshing frequency and odd orders.
    pub absent_lines: AbsentLines,
    /// The band of the model's translational modes (where Fig. 13b shows amplified sidebands).
    pub resonant_band: ResonantBand,
    /// The carrier groups of `sensor.acc` against `yf.acc` (Fig. 21-22, docs/model.md §14).
    pub housing: HousingPath,
    /// The first-order theory and the exact periodic solution against the simulation.
    pub theory: TheoryAgreement,
    /// Fraction of the 40 strongest yf lines that are also lines of xf (x and y share
    /// frequencies, docs/model.md §6).
    pub xy_shared: f64,
}

/// The simulated record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Whole response periods.
    pub periods: u32,
    /// Samples.
    pub samples: usize,
    /// Length, s.
    pub duration_s: f64,
    /// Sample rate, Hz.
    pub sample_rate: f64,
    /// Settling time discarded before it, s.
    pub settle_s: f64,
    /// Window of the spectrum (rectangular for a synchronous record: lines exactly on bins).
    pub window: String,
    /// Whether the record holds whole periods on whole samples.
    pub synchronous: bool,
}

/// A strong line of the simulated spectrum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StrongLine {
    /// Frequency, Hz.
    pub hz: f64,
    /// Amplitude, m/s².
    pub amplitude: f64,
    /// Its feature label, e.g. `C-(4)` or `C0(2)+1`, or empty.
    pub label: String,
}

/// A carrier: the paper's reported peak, the nominal formula and hdvib's simulated peak.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CarrierRow {
    /// `C0`, `C-` or `C+`.
    pub family: String,
    /// Order n.
    pub n: u32,
    /// The paper's reported frequency, Hz (Exp. 1 and 2 only).
    pub paper_hz: Option<f64>,
    /// The nominal formula's frequency, Hz.
    pub nominal_hz: f64,
    /// The simulated spectrum's peak nearest the nominal frequency (within the tolerance), Hz.
    pub simulated_hz: Option<f64>,
    /// Its amplitude, m/s².
    pub simulated_amplitude: Option<f64>,
    /// Its amplitude relative to the largest line, dB.
    pub simulated_relative_db: Option<f64>,
}

/// Lines the theory says are absent, as found in the simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AbsentLines {
    /// Amplitude at the meshing frequency relative to the largest line, dB (`None`: exactly 0,
    /// or above the Nyquist frequency).
    pub mesh_db: Option<f64>,
    /// The meshing frequency lies at or above the Nyquist frequency: the record cannot hold it.
    pub mesh_above_nyquist: bool,
    /// The same at twice the meshing frequency, dB.
    pub mesh2_db: Option<f64>,
    /// Twice the meshing frequency lies at or above the Nyquist frequency.
    pub mesh2_above_nyquist: bool,
    /// Largest amplitude at an odd multiple of fn (n ≤ 15) relative to the largest line, dB.
    pub odd_order_db: Option<f64>,
    /// The largest line, m/s², and its frequency, Hz.
    pub largest: (f64, f64),
}

/// The input speed that best explains the offsets of the paper's reported peaks from the
/// nominal formulas (each carrier is a fixed multiple of fn).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedFit {
    /// Smallest and largest offset paper − nominal, Hz.
    pub offsets_hz: (f64, f64),
    /// The least-squares input frequency, Hz.
    pub fitted_input_hz: f64,
    /// Its change from the nominal fn, %.
    pub change_percent: f64,
    /// The largest |paper − fitted| left, Hz.
    pub residual_hz: f64,
    /// Whether the fit explains the peaks to their printed precision (0.01 Hz).
    pub explains: bool,
}

/// The strongest simulated line in the band of the model's translational modes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResonantBand {
    /// The band, Hz: 0.9 times the lowest to 1.1 times the highest translational mode.
    pub band_hz: (f64, f64),
    /// The strongest line in it, Hz (`None`: none).
    pub strongest_hz: Option<f64>,
    /// Its amplitude relative to the largest line, dB.
    pub strongest_db: Option<f64>,
}

/// The carrier groups of the housing sensor `sensor.acc` against the body channel `yf.acc`: where
/// the housing mode (Fig. 22's 1008 Hz) lifts them (Fig. 21).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HousingPath {
    /// The housing mode's frequency, Hz (`housing.frequency`).
    pub housing_hz: f64,
    /// Its damping ratio (`housing.damping_ratio`).
    pub damping_ratio: f64,
    /// The groups n fn (up to 2 kHz) that both channels hold.
    pub groups: Vec<HousingGroup>,
    /// The 24-bit ADC's quantisation floor of a group, dB re the largest group of `sensor.acc`.
    pub adc_floor_db: f64,
    /// The group that `sensor.acc` (the analog signal, no ADC) lifts most over `yf.acc`, Hz.
    pub peak_gain_hz: Option<f64>,
    /// That lift, dB over the median group's.
    pub peak_gain_db: Option<f64>,
    /// The groups split here for [`HousingPath::lift_error_low_db`]: orders n ≤ this (the
    /// groups the excitation reaches directly, some 35 dB above the rest in `yf.acc`) and
    /// n > this.
    pub lift_split_order: u32,
    /// Largest |lift − housing |H|| ([`HousingGroup::lift_minus_frf_db`]) of the groups with
    /// n ≤ [`HousingPath::lift_split_order`], dB (`None`: no such group).
    pub lift_error_low_db: Option<f64>,
    /// The same of the groups with n > [`HousingPath::lift_split_order`], dB.
    pub lift_error_high_db: Option<f64>,
}

/// One carrier group: the lines within ±fn/2 of `n fn`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HousingGroup {
    /// The order n.
    pub order: u32,
    /// n fn, Hz.
    pub hz: f64,
    /// The group's level (root sum square of its lines) in `yf.acc`, dB re its largest group.
    pub yf_db: f64,
    /// The same in `sensor.acc`.
    pub sensor_db: f64,
    /// The level in `sensor.acc` over that in `yf.acc`, dB re the median group's.
    pub gain_db: f64,
    /// The housing mode's |H| at n fn, dB re its median over the groups.
    pub frf_db: f64,
    /// How far the lift departs from the housing's |H|: `gain_db − frf_db`, dB.
    pub lift_minus_frf_db: f64,
    /// The sidebands (every line but the strongest) against the strongest, `yf.acc`, dB.
    pub yf_sideband_db: f64,
    /// The same in `sensor.acc`.
    pub sensor_sideband_db: f64,
    /// The group stands 10 dB above a 24-bit ADC's floor (else the paper's DAQ would read that
    /// floor there; `sensor.acc` here has no ADC).
    pub above_floor: bool,
}

/// The even orders of fn the fitted roller stiffnesses hold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RollerOrders {
    /// Even orders fitted (`rollers.orders`; Fig. 12 shows seven).
    pub fitted: u32,
    /// The orders n of fn with a nonzero term in kwfx.
    pub nonzero_x: Vec<u32>,
    /// The same for kwfy.
    pub nonzero_y: Vec<u32>,
    /// The same for kwfτ.
    pub nonzero_tau: Vec<u32>,
}

/// One case of the carriers' origin: exp1's exact periodic yf acceleration with some sources
/// removed, its strongest line per family (n ≤ 14) relative to the full model's largest line, dB
/// (`None`: no line above −240 dB).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CarrierOrigin {
    /// Short name.
    pub case: String,
    /// What differs from exp1.
    pub changes: String,
    /// Strongest C0 = n fn.
    pub c0_db: Option<f64>,
    /// Strongest C− = n fn − (n − 1) fc.
    pub c_minus_db: Option<f64>,
    /// Strongest C+ = n fn − (n + 1) fc.
    pub c_plus_db: Option<f64>,
    /// Strongest other line (the ±k fc sidebands and the rest).
    pub other_db: Option<f64>,
}

/// Theory weighted by the model, against the simulated lines of yf.acc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TheoryAgreement {
    /// The paper's F1 lines (x and y) times the averaged model's FRF.
    pub f1_frf: Agreement,
    /// The first-order response (the load at rest, F1 and its mesh-damping part, through the
    /// averaged model's FRF).
    pub first_order: Agreement,
    /// The exact periodic solution (harmonic balance).
    pub exact: Agreement,
    /// Harmonic-balance iterations.
    pub iterations: usize,
    /// Largest difference between the simulated record and the periodic solution, relative to
    /// the record's peak, for yf.acc.
    pub time_domain_difference: f64,
    /// The same for the first-order response.
    pub first_order_time_difference: f64,
}

/// The decoupling check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Decoupling {
    /// Largest |difference| of yf.acc between the 18-state coupled integration and the 12-state
    /// translational one (m/s²); 0 means identical to the bit.
    pub coupled_vs_translational: f64,
    /// Largest |yf.acc| of the same record, m/s².
    pub peak: f64,
}

/// The modal table and its comparison with the rig.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModalSummary {
    /// The modes.
    pub modes: Vec<ModeRow>,
    /// The rig's measured resonance (Fig. 22), Hz.
    pub rig_resonance_hz: f64,
    /// The model's mode nearest to it, Hz.
    pub nearest_mode_hz: f64,
    /// |H(yf, yf)| at the rig's resonance over its static value: how much the model amplifies
    /// lines there.
    pub receptance_gain_at_rig_resonance: f64,
    /// In words.
    pub statement: String,
}

/// One mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeRow {
    /// Natural frequency, Hz.
    pub natural_hz: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
    /// The DoF with the largest share of the mode's kinetic energy, and that share.
    pub dominant: String,
    /// Its share.
    pub share: f64,
}
