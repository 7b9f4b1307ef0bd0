//! Loading a [`Config`] from TOML (a preset, a file laid over it, then `key=value` overrides),
//! and printing a complete, commented TOML of a configuration.
//!
//! Every key's meaning, unit and source lives in [`KEY_DOCS`]; the default printed beside it is
//! read from the `exp1` preset, so the docs cannot drift from the code. A test checks that every key
//! of the config has exactly one entry there.

use std::collections::BTreeSet;

use toml::{Table, Value};

use crate::error::{ConfigError, IntegrationError, OptionError, SimulateError};
use crate::parameters::{Config, Preset};
use crate::simulate::SimOptions;

/// Documentation of one config key.
#[derive(Debug, Clone, Copy)]
pub struct KeyDoc {
    /// Dotted path, e.g. `mesh.stiffness`; a section's own entry is its name, e.g. `mesh`.
    pub key: &'static str,
    /// What it means, and its allowed values where they are a choice.
    pub meaning: &'static str,
    /// SI unit, or `-` for numbers without one and choices.
    pub unit: &'static str,
    /// Where the default comes from: a paper table or equation, docs/model.md, or "assumed".
    pub source: &'static str,
    /// For an optional key absent from the defaults: an example value to print commented out.
    pub example: Option<&'static str>,
}

const fn doc(
    key: &'static str,
    meaning: &'static str,
    unit: &'static str,
    source: &'static str,
) -> KeyDoc {
    KeyDoc {
        key,
        meaning,
        unit,
        source,
        example: None,
    }
}

/// The documentation of every key of a config, in file order.
pub const KEY_DOCS: &[KeyDoc] = &[
    doc("drive", "Gear geometry and tooth counts", "", "paper Sec. 5.1"),
    doc("drive.flexspline_teeth", "teeth on the flexspline, nf", "-", "paper Sec. 5.1"),
    doc("drive.circular_spline_teeth", "teeth on the circular spline, nc (> nf)", "-", "paper Sec. 5.1"),
    doc("drive.fixed", "part held fixed: \"flexspline\" (the CS is the output, the paper's rig) or \"circular_spline\" (the FS is the output, turning against the input; docs/model.md §5.9: the FS errors turn with it, the CS errors stand, the load acts on the FS; the line-spectrum theory covers only the flexspline-fixed drive)", "-", "paper Sec. 2.1; docs/model.md §5.9"),
    doc("drive.pitch_diameter", "pitch circle diameter of the circular spline, dg", "m", "paper Sec. 5.1"),
    doc("drive.major_semi_axis", "semi-major axis a of the deformed flexspline (half the measured 0.062 m)", "m", "paper Sec. 5.1"),
    doc("drive.minor_semi_axis", "semi-minor axis b of the deformed flexspline (half the measured 0.057 m; < a)", "m", "paper Sec. 5.1"),
    doc("operation", "Operating point and loads", "", "paper Sec. 5.1, Table 5"),
    doc("operation.input_speed_rpm", "input (wave generator) speed; fn = rpm/60. With a varying operation.speed, not used: the profile's largest |rpm| is the nominal speed", "rpm", "paper Table 5"),
    doc("operation.speed", "how the speed varies: \"constant\" (input_speed_rpm), a run-up { ramp = [from_rpm, to_rpm], duration = s }, a table { table = [[t_s, rpm], ...] } from t = 0 (linear between points) or the same in a CSV file of time_s,rpm rows { table_file = \"path.csv\" } (relative to the current directory; an optional header line), or a point-to-point move repeated { move = { cruise_rpm, acceleration (rpm/s), cruise (s), dwell (s), deceleration (rpm/s, default acceleration), return_stroke (false), shape (\"trapezoid\" or \"s_curve\") } }; the model follows the wave's angle (docs/model.md §1.1); a varying speed needs simulation.duration, within the profile", "-", "docs/model.md §1.1"),
    doc("operation.load", "output torque Tout(t): \"cyclic\" = T cos(2 pi fc t), \"constant\" = T, \"none\" = 0 (kfc(t) is set by [mesh] series either way)", "-", "paper Eq. 7, Sec. 5.1"),
    doc("operation.load_torque", "output torque amplitude T", "N·m", "paper Sec. 5.1"),
    doc("operation.input_torque", "constant input torque Tin on the cam (only shifts tw statically)", "N·m", "assumed (docs/model.md §5)"),
    doc("operation.output_inertia", "inertia of the load on the output: with a varying operation.speed, Tout gains -J_out alpha_out (alpha_out = the output's angular acceleration); no effect at constant speed", "kg·m²", "chosen; docs/model.md §1.1"),
    doc("operation.load_table", "a torque added to Tout over time, [[t_s, N·m], ...] from t = 0, linear between points and held after the last; [] = none", "[s, N·m]", "chosen; docs/model.md §1.1"),
    doc("cam", "Equivalent cam EC (wave generator cam + bearing inner ring), index w", "", "paper Tables 1, 3, 4"),
    doc("cam.mass", "mass mw", "kg", "paper Table 1"),
    doc("cam.inertia", "polar moment of inertia Iw", "kg·m²", "paper Table 1"),
    doc("cam.support_stiffness", "support stiffness [kx, ky, ktau] to the housing", "N/m, N/m, N·m/rad", "paper Table 3 (ktau printed in N/m)"),
    doc("cam.support_damping", "support damping [cx, cy, ctau] to the housing", "N·s/m, N·s/m, N·m·s/rad", "paper Table 4"),
    doc("flexspline", "Equivalent flexspline EFS (flexspline + bearing outer ring), index f", "", "paper Tables 1, 3, 4"),
    doc("flexspline.mass", "mass mf", "kg", "paper Table 1"),
    doc("flexspline.inertia", "polar moment of inertia If", "kg·m²", "paper Table 1"),
    doc("flexspline.support_stiffness", "support stiffness [kx, ky, ktau] to the housing", "N/m, N/m, N·m/rad", "paper Table 3 (ktau printed in N/m)"),
    doc("flexspline.support_damping", "support damping [cx, cy, ctau] to the housing", "N·s/m, N·s/m, N·m·s/rad", "paper Table 4"),
    doc("circular_spline", "Circular spline CS, index c", "", "paper Tables 1, 3, 4"),
    doc("circular_spline.mass", "mass mc", "kg", "paper Table 1"),
    doc("circular_spline.inertia", "polar moment of inertia Ic", "kg·m²", "paper Table 1"),
    doc("circular_spline.support_stiffness", "support stiffness [kx, ky, ktau] to the housing", "N/m, N/m, N·m/rad", "paper Table 3 (ktau printed in N/m)"),
    doc("circular_spline.support_damping", "support damping [cx, cy, ctau] to the housing", "N·s/m, N·s/m, N·m·s/rad", "paper Table 4"),
    doc("mesh", "Equivalent meshing spring EFS-CS: kfc(t) = stiffness * (series[0] + sum_m series[m] cos(2 pi m fc t + series_phase[m-1]))", "", "paper Eq. 6-8, Sec. 5.1; docs/model.md §2"),
    doc("mesh.source", "where kfc, alpha_fc, r_fc come from: \"given\" (the paper's printed values below) or \"derived\" (the meshing force model, Eq. 1-6, of zone_centre .. reference_deflection, the drive geometry and operation.load_torque; the relative series stays)", "-", "docs/model.md §2"),
    doc("mesh.stiffness", "reference mesh stiffness kfc (the printed series has mean stiffness * series[0])", "N/m", "paper Sec. 5.1"),
    doc("mesh.angle", "angle alpha_fc of the equivalent spring in the rotating frame; psi = 2 pi fn t - alpha_fc", "rad", "paper Sec. 5.1"),
    doc("mesh.radius", "moment arm r_fc of the equivalent spring", "m", "paper Sec. 5.1"),
    doc("mesh.damping", "mesh damping: the coefficient cfc, or a ratio zeta (see damping_model)", "N·s/m or -", "paper Sec. 5.1 (\"0.1\")"),
    doc("mesh.damping_model", "how damping is read: \"coefficient\" (cfc in N·s/m) or \"ratio\" (cfc = 2 zeta sqrt(mean kfc * mf mc/(mf + mc)))", "-", "docs/model.md §2"),
    doc("mesh.series", "kfc(t) relative to stiffness: [mean factor, order 1 of fc, order 2, ...]", "-", "paper Sec. 5.1 as printed"),
    doc("mesh.series_phase", "phases psi_m of orders 1.. of series (one fewer than series)", "rad", "assumed 0"),
    doc("mesh.zone_centre", "derived source: centre phi1 of a meshing zone, lagging OY'", "rad", "assumed (docs/model.md §7: 10 deg)"),
    doc("mesh.zone_half_width", "derived source: half-width phi2 of a meshing zone (2 phi2 <= pi)", "rad", "assumed (docs/model.md §7: 25 deg)"),
    doc("mesh.tooth_width", "derived source: tooth width bR", "m", "assumed (docs/model.md §7)"),
    doc("mesh.pressure_angle", "derived source: pressure angle alpha", "rad", "assumed (docs/model.md §7: 20 deg)"),
    doc("mesh.reference_deflection", "derived source: deflection delta_fc of the equivalent spring (Eq. 6)", "m", "paper Sec. 5.1"),
    doc("rollers", "Equivalent roller springs EC-EFS: k(t) = mean + sum_j even_orders[j] cos(2 pi 2(j+1) fn t + phases[j])", "", "paper Eq. 14-16; docs/model.md §3"),
    doc("rollers.source", "where the stiffness series come from: \"model\" (fitted exactly to the roller contact model, Eq. 9-16, of count .. orders; the fitted coefficients are recorded in run.json) or \"series\" (x, y, tau typed in below)", "-", "docs/model.md §3"),
    doc("rollers.effective_radius", "effective radius r_wf of the roller forces", "m", "paper Sec. 5.1"),
    doc("rollers.damping", "roller damping [cwfx, cwfy, cwftau]; the torsional one acts at r_wf (torque damping r_wf² cwftau)", "N·s/m", "assumed (docs/model.md §7)"),
    doc("rollers.x", "kwfx(t): stiffness form of docs/model.md §3's assumed roller data (21 rollers, kf = 1e7 N/m)", "", "docs/model.md §3, assumed"),
    doc("rollers.x.mean", "mean kx0", "N/m", "docs/model.md §3, assumed"),
    doc("rollers.x.even_orders", "amplitudes of orders 2, 4, 6, ... of fn", "N/m", "docs/model.md §3, assumed"),
    doc("rollers.x.phases", "phases of those orders (pi: kwfx = mean - 2.903e7 cos(2 wn t))", "rad", "docs/model.md §3, assumed"),
    doc("rollers.y", "kwfy(t)", "", "docs/model.md §3, assumed"),
    doc("rollers.y.mean", "mean ky0", "N/m", "docs/model.md §3, assumed"),
    doc("rollers.y.even_orders", "amplitudes of orders 2, 4, 6, ... of fn", "N/m", "docs/model.md §3, assumed"),
    doc("rollers.y.phases", "phases of those orders", "rad", "docs/model.md §3, assumed"),
    doc("rollers.tau", "kwftau(t), acting at r_wf (torsional stiffness r_wf² kwftau)", "", "docs/model.md §3, assumed"),
    doc("rollers.tau.mean", "mean ktau0", "N/m", "docs/model.md §3, assumed"),
    doc("rollers.tau.even_orders", "amplitudes of orders 2, 4, 6, ... of fn", "N/m", "docs/model.md §3, assumed"),
    doc("rollers.tau.phases", "phases of those orders", "rad", "docs/model.md §3, assumed"),
    doc("rollers.count", "model source: number of rollers Nr at fixed, evenly spaced absolute angles", "-", "assumed (docs/model.md §3)"),
    doc("rollers.first_angle", "model source: absolute angle theta0 of the first roller from OX", "rad", "assumed (docs/model.md §3)"),
    doc("rollers.contact_stiffness", "model source: contact stiffness kf of one roller (Eq. 9)", "N/m", "assumed (docs/model.md §3)"),
    doc("rollers.friction", "model source: friction coefficient mu (Eq. 9)", "-", "assumed (docs/model.md §3)"),
    KeyDoc {
        key: "rollers.undeformed_radius",
        meaning: "model source: undeformed EFS radius R (Eq. 10), in [b, a]; absent: the perimeter-preserving P/(2 pi) (0.029763 m)",
        unit: "m",
        source: "assumed (docs/model.md §3)",
        example: Some("0.029763"),
    },
    doc("rollers.form", "model source: \"stiffness\" (each loaded roller a spring kf along its normal) or \"literal\" (Eq. 11-15 as printed; degenerate, docs/model.md §3)", "-", "docs/model.md §3"),
    doc("rollers.orders", "model source: even orders of fn kept in the fitted series", "-", "docs/model.md §3 (Fig. 12: seven)"),
    KeyDoc {
        key: "rollers.orbit",
        meaning: "the rollers' orbit with the cage, as a ball bearing's geometry: sets the cage, BPFO, BPFI and BSF frequencies and lets a bearing fault's rollers orbit; the healthy stiffness series stay as they are (their ripple of Nr-fold orders is beyond the fitted orders); absent: no orbit",
        unit: "",
        source: "docs/model.md §13.3 (example: an assumed 4.76 mm ball on the EFS bore)",
        example: Some("{ ball_diameter = 0.00476, pitch_diameter = 0.0548, contact_angle = 0.0 }"),
    },
    doc("rollers.orbit.ball_diameter", "ball diameter d", "m", "assumed"),
    doc("rollers.orbit.pitch_diameter", "pitch diameter D of the balls' centres (> d)", "m", "assumed"),
    doc("rollers.orbit.contact_angle", "contact angle alpha, in [0, pi/2)", "rad", "assumed"),
    doc("installation_error", "Eccentricity along the meshing direction: ef1 = Ef0 + sum_n Efn cos(2 pi n fn t + phase_n), ef2 = the same with (-1)^n and phase_n + n asymmetry; ec1, ec2 likewise at n (fn - fc)", "", "paper Eq. 17-26, Table 2; docs/model.md §4"),
    doc("installation_error.flexspline", "Ef0..EfN, orders 0..N of fn", "m", "paper Table 2 (orders 3 and 7 reconstructed)"),
    doc("installation_error.flexspline_phase", "phases of orders 1..N (one fewer than flexspline)", "rad", "assumed 0"),
    doc("installation_error.circular_spline", "Ec0..EcN, orders 0..N of fn - fc", "m", "paper Table 2, assumed equal to the flexspline's"),
    doc("installation_error.circular_spline_phase", "phases of orders 1..N (one fewer than circular_spline)", "rad", "assumed 0"),
    KeyDoc {
        key: "installation_error.flexspline_eccentricity",
        meaning: "the flexspline's error from its eccentricity [e, theta0] (paper Eq. 18 with f the identity: ef1 = e sin(2 pi fn t - theta0), ef2 = -ef1), in place of flexspline and flexspline_phase; absent: the typed coefficients",
        unit: "m, rad",
        source: "paper Eq. 18; docs/model.md §4.1",
        example: Some("[5e-6, 0.0]"),
    },
    KeyDoc {
        key: "installation_error.circular_spline_eccentricity",
        meaning: "the circular spline's error from its eccentricity [e, theta0] (ec1 = e sin(2 pi (fn - fc) t - theta0)), in place of circular_spline and circular_spline_phase; absent: the typed coefficients",
        unit: "m, rad",
        source: "paper Eq. 18, 23; docs/model.md §4.1",
        example: Some("[5e-6, 0.0]"),
    },
    doc("installation_error.asymmetry", "extra lag delta of meshing zone 2 beyond pi (0 = centrosymmetric; nonzero lets odd orders of fn through)", "rad", "extension, docs/model.md §4"),
    doc("simulation", "Time integration and sampling", "", "docs/model.md §5"),
    doc("simulation.sample_rate", "output sample rate", "Hz", "paper Sec. 6 (accelerometer)"),
    doc("simulation.periods", "record length in periods of the steady response p/fn (2.02 s for exp1); whole periods give a leakage-free spectrum", "-", "docs/model.md §1"),
    doc("simulation.settle", "time integrated and discarded before the first sample (rounded to the sample grid); the slowest mode decays as exp(-t/19.6 ms), and accelerations need 0.5 s: at docs/model.md §5's 0.2 s about 1e-4 of their peak is still start-up transient", "s", "chosen (docs/model.md §5 suggests 0.2)"),
    KeyDoc {
        key: "simulation.duration",
        meaning: "record length; overrides periods when given",
        unit: "s",
        source: "absent",
        example: Some("2.0"),
    },
    doc("simulation.method", "integrator: \"eabm6\" (exponential Adams-Bashforth-Moulton 6, PECE, about each subsystem's averaged linear part, which it takes exactly: fixed steps, eabm6_substeps, one per sample for a steady record), \"rk4\" (fixed step, substeps per sample; the paper's), \"abm6\" (Adams-Bashforth-Moulton 6, PECE, fixed steps: abm6_substeps) or \"dopri5\" (adaptive Dormand-Prince 5(4), dense output)", "-", "paper Sec. 5.2; docs/model.md §9.15"),
    doc("simulation.substeps", "RK4 steps per output sample; 12 keeps every translational channel of exp1 within 1e-6 of its peak against a converged run (accelerations need it: they are the small difference of large stiffness and mesh forces); at least 2 at 51.2 kHz, or RK4 is unstable for the 30.8 kHz torsional mode", "-", "chosen (docs/accuracy.md)"),
    doc("simulation.abm6_substeps", "abm6 steps per output sample; 0 = the fewest that keep each integrated subsystem's fastest mode (frozen over a period) at omega h <= 0.40, chosen per subsystem", "-", "chosen; docs/model.md §9.12"),
    doc("simulation.eabm6_substeps", "eabm6 steps per output sample; 0 = chosen per subsystem: the fewest (from 1 for a steady record, from omega h <= 0.25 of the fastest mode when the record holds free vibration) whose recurrence does not grow on the system frozen at 128 instants of a period; exp1: 1 and 1 (a move: 5 and 16); a given count is checked the same way", "-", "chosen; docs/model.md §9.15"),
    doc("simulation.rtol", "relative tolerance of dopri5", "-", "chosen"),
    doc("simulation.atol", "absolute tolerance of dopri5, in state units", "m, m/s, rad, rad/s", "chosen"),
    doc("simulation.initial", "initial state: \"zero\" or \"static\" (equilibrium of the time-averaged system)", "-", "docs/model.md §5"),
    doc("simulation.threads", "threads for the decoupled translational and torsional subsystems: 0 = two when channels of both are wanted and two cores exist, 1 = one thread integrating the coupled system; results are identical to the bit", "-", "chosen"),
    doc("simulation.repeat_period", "integrate the settling and one repeat unit of the steady response (the fewest whole response periods on whole samples), then repeat it over the record; exact for this constant-speed model once it has settled, refused when the response is not periodic to periodicity_tolerance after settle", "-", "chosen; docs/model.md §9"),
    doc("simulation.periodicity_tolerance", "largest periodicity defect repeat_period accepts: per displacement and velocity of the subsystems integrated, |x(t0 + unit) - x(t0)| / max|x| over the unit", "-", "chosen"),
    doc("simulation.tacho_ppr", "pulses per revolution of the wave generator in the tacho channel (1 over the first half of each pulse, 0 over the second)", "-", "chosen"),
    doc("housing", "Housing transfer path of the channel sensor.acc: a housing mode m x'' + c x' + k x = F(t) driven by the support forces k q + c q' of the three bodies projected on the sensor axis; one-way (the housing's motion does not act on the 9-DoF model); no other channel depends on it", "", "docs/model.md §14"),
    doc("housing.frequency", "natural frequency of the housing mode (in (0, 1e6))", "Hz", "paper Sec. 6, Fig. 22 (the rig's 1008 Hz)"),
    doc("housing.damping_ratio", "damping ratio of the housing mode (in (0, 1))", "-", "assumed"),
    doc("housing.modal_mass", "modal mass of the housing mode at the sensor (in (0, 1e6)); the sensor's level scales as its inverse", "kg", "assumed"),
    doc("sensor", "The accelerometer on the housing and its acquisition (channel sensor.acc): noise, Butterworth anti-alias low-pass, ADC", "", "docs/model.md §14"),
    doc("sensor.angle_deg", "angle of the sensor's axis from OX (90 = vertical, the y axis; in (-360, 360))", "degrees", "paper Sec. 6 (accelerometer on top of the housing)"),
    doc("sensor.sensitivity", "sensitivity (1.02 = 10 V/g, a seismic accelerometer for the model's small housing levels, docs/model.md §14.5; in (0, 1e3)): sets the ADC's step in m/s^2 and the WAV scale", "V/(m/s^2)", "assumed"),
    doc("sensor.noise_density", "white noise added to the housing acceleration before the anti-alias filter, one-sided density (0 = none; in [0, 1e6))", "(m/s^2)/sqrt(Hz)", "assumed (off)"),
    doc("sensor.seed", "seed of the noise generator (xoshiro256**, Box-Muller)", "-", "chosen"),
    doc("sensor.antialias_order", "order of the Butterworth anti-alias low-pass (bilinear, pre-warped; 0 = none; at most 16)", "-", "assumed"),
    doc("sensor.antialias_cutoff", "-3 dB cutoff of the anti-alias filter as a fraction of simulation.sample_rate (in (0, 0.5))", "-", "assumed (0.4 fs)"),
    doc("sensor.adc_bits", "ADC resolution, 16 or 24: step = adc_full_scale / 2^(bits-1), codes -2^(bits-1) ..= 2^(bits-1) - 1, clipped beyond; --wav sensor.acc writes the codes as int16/int24 PCM; 0: no ADC (sensor.acc is the analog signal, --wav writes it as float32)", "-", "assumed"),
    doc("sensor.adc_full_scale", "ADC input range +-adc_full_scale (in (0, 1e3)); in acceleration +-adc_full_scale / sensitivity", "V", "assumed"),
    KeyDoc {
        key: "faults",
        meaning: "local faults, a list of tables [[faults]] each with a kind: \"tooth\" (a flexspline or circular spline tooth: part, position, stiffness_loss, chip_depth), \"crack\" (a flexspline fatigue crack: position, arc, stiffness_loss) or \"bearing\" (a wave generator bearing defect, needs rollers.orbit: location, position, width, depth, contact); a fault of severity 0 changes nothing; absent: the healthy drive",
        unit: "",
        source: "docs/model.md §13",
        example: Some("[{ kind = \"tooth\", part = \"flexspline\", position = 0.0, stiffness_loss = 0.3, chip_depth = 0.0 }]"),
    },
    doc("faults.kind", "\"tooth\", \"crack\" or \"bearing\"", "-", "docs/model.md §13"),
    doc("faults.part", "tooth: the part with the defective tooth, \"flexspline\" or \"circular_spline\"", "-", "docs/model.md §13.2"),
    doc("faults.position", "angle of the defect at t = 0 (default 0): tooth and crack, on their part from OX; bearing outer race, on the flexspline from OX; inner race, on the cam from its major axis OY' (where the rollers are loaded); ball, its spin angle (0 facing the outer race)", "rad", "docs/model.md §13"),
    doc("faults.stiffness_loss", "tooth: fraction of a meshing zone's mean stiffness lost while the tooth is at the zone's centre (a root crack; default 0); crack: fraction of the flexspline's local radial stiffness lost at the crack's centre; in [0, 1)", "-", "docs/model.md §13.2, §13.4"),
    doc("faults.chip_depth", "tooth: material missing from a chipped tooth's flank, a profile error at the zone's centre (default 0); at most 1e-3", "m", "docs/model.md §13.2"),
    doc("faults.arc", "crack: width at half loss of the weakened arc of the flexspline (default 0.1), in (0, pi]", "rad", "docs/model.md §13.4"),
    doc("faults.location", "bearing: \"outer_race\", \"inner_race\" or \"ball\"", "-", "docs/model.md §13.3"),
    doc("faults.width", "bearing: width of the defect along its race (or on the ball) at half depth (default 1e-3)", "m", "docs/model.md §13.3"),
    doc("faults.depth", "bearing: reduction of a roller's contact deflection over the defect's centre; at most 1e-3", "m", "docs/model.md §13.3"),
    doc("faults.contact", "bearing: how the lost deflection changes the roller's force: \"hertz\" (default: a Hertzian point contact whose stiffness is kf at the largest roller deflection, so the loss fades with the load towards the load zone's edge) or \"linear\" (Eq. 9 taken literally: kf min(h, deflection), a step where a roller enters the load zone)", "-", "docs/model.md §13.3"),
];

/// Where a value in the merged table came from, for error messages.
struct Origins {
    /// Name of the file laid over the preset, if any.
    file: Option<String>,
    /// The preset's name.
    preset: &'static str,
    /// Keys set with `--set`.
    overrides: BTreeSet<String>,
    /// Keys set by the file.
    file_keys: BTreeSet<String>,
}

impl Origins {
    /// Where the user set `key` (or a key above or below it): `--set` or the file; `None` if
    /// the preset's value stands.
    fn user_source(&self, key: &str) -> Option<String> {
        // `a.b` covers `a.b.c` and `a.b[0]`, and is covered by `a`.
        let below = |inner: &str, outer: &str| {
            inner
                .strip_prefix(outer)
                .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
        };
        let covers = |set: &BTreeSet<String>| {
            set.iter()
                .any(|k| key == k || below(key, k) || below(k, key))
        };
        if covers(&self.overrides) {
            Some("--set".to_string())
        } else if let (Some(f), true) = (&self.file, covers(&self.file_keys)) {
            Some(f.clone())
        } else {
            None
        }
    }

    /// Where `key`'s value came from: the user's source, else the file (the config as a whole),
    /// else the preset.
    fn source_of(&self, key: &str) -> String {
        if let Some(s) = self.user_source(key) {
            s
        } else if let Some(f) = &self.file {
            f.clone()
        } else {
            format!("preset {}", self.preset)
        }
    }
}

/// A config file's text and the name to report in errors (usually its path).
#[derive(Debug, Clone, Copy)]
pub struct ConfigText<'a> {
    /// Name used in error messages.
    pub name: &'a str,
    /// TOML text.
    pub text: &'a str,
}

fn parse_table(name: &str, text: &str) -> Result<Table, ConfigError> {
    text.parse::<Table>().map_err(|e| {
        let (line, column) = e
            .span()
            .map(|s| line_column(text, s.start))
            .unwrap_or((1, 1));
        ConfigError::Syntax {
            source_name: name.to_string(),
            line,
            column,
            message: e.message().trim().lines().collect::<Vec<_>>().join("; "),
        }
    })
}

fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

fn merge(base: &mut Table, over: Table, prefix: &str, keys: &mut BTreeSet<String>) {
    for (k, v) in over {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match (base.get_mut(&k), v) {
            (Some(Value::Table(b)), Value::Table(o)) => merge(b, o, &path, keys),
            (_, v) => {
                keys.insert(path);
                base.insert(k, v);
            }
        }
    }
}

/// Parses a `--set` value: TOML syntax if it parses (numbers, arrays, quoted strings, booleans),
/// else the bare text as a string (so `operation.load=cyclic` works without quotes).
fn parse_override_value(text: &str) -> Value {
    format!("v = {text}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(text.trim().to_string()))
}

fn apply_override(table: &mut Table, argument: &str) -> Result<String, ConfigError> {
    let bad = |message: String| ConfigError::Override {
        argument: argument.to_string(),
        message,
    };
    let (key, value) = argument
        .split_once('=')
        .ok_or_else(|| bad("expected key=value, e.g. mesh.stiffness=3e5".to_string()))?;
    let key = key.trim();
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(bad(format!(
            "{key:?} is not a dotted key like simulation.periods"
        )));
    }
    let mut node = table;
    for (i, part) in parts[..parts.len() - 1].iter().enumerate() {
        let entry = node
            .entry(part.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        node = match entry {
            Value::Table(t) => t,
            _ => {
                return Err(bad(format!(
                    "{} is a value, not a section",
                    parts[..=i].join(".")
                )))
            }
        };
    }
    node.insert(
        parts[parts.len() - 1].to_string(),
        parse_override_value(value),
    );
    Ok(key.to_string())
}

/// Builds a config: the `preset`, with `file` laid over it (any subset of keys), then each
/// `key=value` of `overrides`, then checks the result ([`validate`]) and that no key the user set
/// is one the config's choices leave unused (a typed roller series with `rollers.source =
/// "model"`, say).
///
/// Errors name the file (or `--set`), the key and what is valid: unknown keys, wrong types,
/// syntax errors, impossible values and ignored keys.
pub fn load(
    preset: Preset,
    file: Option<ConfigText<'_>>,
    overrides: &[String],
) -> Result<Config, ConfigError> {
    let (config, table, origins) = merged(preset, file, overrides)?;
    // An ignored key first: a value the user set for nothing explains more than its check.
    check_unused(&config, &table, &to_table(&preset.config()), &origins)?;
    validate(&config)
        .map_err(|e| e.from_source(|key| origins.user_source(key), |key| origins.source_of(key)))?;
    Ok(config)
}

/// Checks every value of `config`: the physical model's sections ([`Config::validate_model`])
/// and the `[simulation]` section's own settings ([`SimOptions::validate`], named by their keys).
///
/// What depends on the model as well (a sample rate that cannot resolve its highest excitation
/// line, a record of fewer than two samples, an unstable RK4 step) is checked when a simulation
/// is planned ([`crate::Model::plan`]); [`explain`] names their keys.
pub fn validate(config: &Config) -> Result<(), ConfigError> {
    config.validate_model()?;
    SimOptions::from(&config.simulation)
        .validate()
        .map_err(option_error)
}

/// An option error as the error of its `[simulation]` key.
fn option_error(e: OptionError) -> ConfigError {
    ConfigError::Invalid {
        key: format!("simulation.{}", e.option),
        value: e.value,
        expected: e.expected,
        source_name: None,
        related: Vec::new(),
    }
}

/// A simulation error in the terms of the config that set it up: the `[simulation]` key of an
/// option at fault, and what to change for a failed integration (one line).
pub fn explain(error: &SimulateError) -> String {
    match error {
        SimulateError::Option(e) => option_error(e.clone()).to_string(),
        SimulateError::Model { .. } | SimulateError::Limit(_) | SimulateError::Sink(_) => {
            error.to_string()
        }
        SimulateError::NotPeriodic { .. } => error
            .to_string()
            .replace("raise settle", "raise simulation.settle")
            .replace("(repeat_period", "(simulation.repeat_period")
            .replace(
                "the periodicity_tolerance",
                "simulation.periodicity_tolerance",
            ),
        SimulateError::Integration { subsystem, error } => match error {
            IntegrationError::Unstable {
                method,
                step,
                mode_hz,
                omega_h,
                limit,
                steps,
                steps_needed,
            } => {
                let (key, short) = if *method == "ABM6" {
                    ("simulation.abm6_substeps", "abm6_substeps")
                } else {
                    ("simulation.substeps", "substeps")
                };
                ConfigError::invalid(
                key,
                *steps,
                format!(
                    "{method} with step {step:.3e} s is unstable for the {} mode at {mode_hz:.0} Hz \
                     (omega h = {omega_h:.2} > {limit}); use {short} >= {steps_needed}",
                    if *subsystem == "coupled" {
                        "highest"
                    } else {
                        subsystem
                    }
                ),
            )
            .to_string()
            }
            IntegrationError::Grows {
                step,
                time,
                growth,
                steps,
                steps_needed,
                ..
            } => ConfigError::invalid(
                "simulation.eabm6_substeps",
                *steps,
                format!(
                    "EABM6 with step {step:.3e} s grows by a factor {growth:.9} per step on the \
                     {subsystem} system frozen at t = {time:.4e} s (its stiffness there is too \
                     far from the mean); {}",
                    match steps_needed {
                        Some(n) => format!("use eabm6_substeps >= {n}, or 0 to choose"),
                        None => "use method = \"abm6\" or \"rk4\"".to_string(),
                    }
                ),
            )
            .to_string(),
            IntegrationError::NonFinite { time, state, value } => format!(
                "integration blew up at t = {time:.6e} s: state `{state}` = {value} (reduce the \
                 step: raise simulation.substeps, or use method = \"dopri5\")"
            ),
            IntegrationError::StepUnderflow { time, step } => format!(
                "adaptive step size underflow at t = {time:.6e} s (h = {step:.3e} s): the problem \
                 is too stiff for simulation.rtol/atol; loosen them or use method = \"rk4\""
            ),
            IntegrationError::Setting {
                setting,
                value,
                expected,
            } => option_error(OptionError {
                option: setting,
                value: value.clone(),
                expected: expected.clone(),
            })
            .to_string(),
            IntegrationError::Stopped { .. } => error.to_string(),
        },
    }
}

/// As [`load`], without the value checks of [`validate`] and the check of unused keys.
pub fn load_unvalidated(
    preset: Preset,
    file: Option<ConfigText<'_>>,
    overrides: &[String],
) -> Result<Config, ConfigError> {
    Ok(merged(preset, file, overrides)?.0)
}

/// The preset with the file and the overrides laid over it: the config, its table, and where
/// each set key came from.
fn merged(
    preset: Preset,
    file: Option<ConfigText<'_>>,
    overrides: &[String],
) -> Result<(Config, Table, Origins), ConfigError> {
    let mut table = to_table(&preset.config());
    let mut origins = Origins {
        file: file.map(|f| f.name.to_string()),
        preset: preset.name(),
        overrides: BTreeSet::new(),
        file_keys: BTreeSet::new(),
    };
    if let Some(f) = file {
        let over = parse_table(f.name, f.text)?;
        merge(&mut table, over, "", &mut origins.file_keys);
    }
    for o in overrides {
        let key = apply_override(&mut table, o)?;
        origins.overrides.insert(key);
    }
    let config = serde_path_to_error::deserialize::<_, Config>(Value::Table(table.clone()))
        .map_err(|e| {
            let key = e.path().to_string();
            ConfigError::Key {
                source_name: origins.source_of(&key),
                key,
                // The first line: later ones repeat the path ("in `drive`").
                message: e
                    .into_inner()
                    .to_string()
                    .lines()
                    .next()
                    .unwrap_or_default()
                    .to_string(),
            }
        })?;
    Ok((config, table, origins))
}

/// The keys (dotted prefixes) that the choices of `c` leave unused, each with the choice and
/// what to do instead.
fn unused_keys(c: &Config) -> Vec<(&'static str, &'static str)> {
    use crate::parameters::{MeshSource, Method, RollerSource};
    let mut out = Vec::new();
    let mut add = |keys: &[&'static str], why: &'static str| {
        out.extend(keys.iter().map(|k| (*k, why)));
    };
    // The faults use the roller data and the zone geometry whatever the sources.
    let faults = !c.faults.is_empty();
    let e = &c.installation_error;
    if e.flexspline_eccentricity.is_some() {
        add(
            &[
                "installation_error.flexspline",
                "installation_error.flexspline_phase",
            ],
            "installation_error.flexspline_eccentricity gives the flexspline's error from its \
             eccentricity (paper Eq. 18); remove it to use typed coefficients",
        );
    }
    if e.circular_spline_eccentricity.is_some() {
        add(
            &[
                "installation_error.circular_spline",
                "installation_error.circular_spline_phase",
            ],
            "installation_error.circular_spline_eccentricity gives the circular spline's error \
             from its eccentricity (paper Eq. 18); remove it to use typed coefficients",
        );
    }
    match c.rollers.source {
        RollerSource::Series if faults => {}
        RollerSource::Model => add(
            &["rollers.x", "rollers.y", "rollers.tau"],
            "rollers.source = \"model\" fits the series to the roller model; set \
             rollers.source = \"series\" to use typed series",
        ),
        RollerSource::Series => add(
            &[
                "rollers.count",
                "rollers.first_angle",
                "rollers.contact_stiffness",
                "rollers.friction",
                "rollers.undeformed_radius",
                "rollers.form",
                "rollers.orders",
            ],
            "rollers.source = \"series\" uses the typed series; set rollers.source = \
             \"model\" to fit them to the roller model",
        ),
    }
    match c.mesh.source {
        MeshSource::Given if faults => add(
            &[
                "mesh.tooth_width",
                "mesh.pressure_angle",
                "mesh.reference_deflection",
            ],
            "mesh.source = \"given\" uses the printed kfc, alpha_fc, r_fc (the faults use only \
             the zones' centre and half-width); set mesh.source = \"derived\" to derive them from \
             the zone geometry",
        ),
        MeshSource::Given => add(
            &[
                "mesh.zone_centre",
                "mesh.zone_half_width",
                "mesh.tooth_width",
                "mesh.pressure_angle",
                "mesh.reference_deflection",
            ],
            "mesh.source = \"given\" uses the printed kfc, alpha_fc, r_fc; set mesh.source = \
             \"derived\" to derive them from the zone geometry",
        ),
        MeshSource::Derived => add(
            &["mesh.stiffness", "mesh.angle", "mesh.radius"],
            "mesh.source = \"derived\" replaces them by the meshing force model's; set \
             mesh.source = \"given\" to use them",
        ),
    }
    match c.simulation.method {
        Method::Rk4 => add(
            &[
                "simulation.rtol",
                "simulation.atol",
                "simulation.abm6_substeps",
                "simulation.eabm6_substeps",
            ],
            "simulation.method = \"rk4\" has fixed steps, set by substeps; set method = \
             \"dopri5\" to use tolerances, \"abm6\" or \"eabm6\" to use their substeps",
        ),
        Method::Abm6 => add(
            &[
                "simulation.rtol",
                "simulation.atol",
                "simulation.substeps",
                "simulation.eabm6_substeps",
            ],
            "simulation.method = \"abm6\" has fixed steps, set by abm6_substeps; set method = \
             \"dopri5\" to use tolerances, \"rk4\" or \"eabm6\" to use their substeps",
        ),
        Method::Eabm6 => add(
            &[
                "simulation.rtol",
                "simulation.atol",
                "simulation.substeps",
                "simulation.abm6_substeps",
            ],
            "simulation.method = \"eabm6\" has fixed steps, set by eabm6_substeps; set method = \
             \"dopri5\" to use tolerances, \"rk4\" or \"abm6\" to use their substeps",
        ),
        Method::Dopri5 => add(
            &[
                "simulation.substeps",
                "simulation.abm6_substeps",
                "simulation.eabm6_substeps",
            ],
            "simulation.method = \"dopri5\" chooses its steps; set method = \"rk4\", \
             \"abm6\" or \"eabm6\" to use fixed steps",
        ),
    }
    if c.simulation.duration.is_some() {
        add(
            &["simulation.periods"],
            "simulation.duration sets the record length; remove it to use periods",
        );
    }
    out
}

/// Refuses a key the user set (in the file or with `--set`) to a value other than the preset's
/// when the config's choices leave it unused: a silent no-op would mislead.
fn check_unused(
    config: &Config,
    table: &Table,
    preset: &Table,
    origins: &Origins,
) -> Result<(), ConfigError> {
    let unused = unused_keys(config);
    for key in origins.file_keys.iter().chain(&origins.overrides) {
        let Some((_, why)) = unused
            .iter()
            .find(|(k, _)| key == k || key.starts_with(&format!("{k}.")))
        else {
            continue;
        };
        if lookup(table, key) != lookup(preset, key) {
            return Err(ConfigError::Key {
                source_name: origins.source_of(key),
                key: key.clone(),
                message: format!("is ignored: {why}"),
            });
        }
    }
    Ok(())
}

/// The config as a TOML table (every key present but the absent optional ones).
pub fn to_table(config: &Config) -> Table {
    match Value::try_from(config) {
        Ok(Value::Table(t)) => t,
        // A Config is a struct of numbers, strings, arrays and structs: always a table.
        other => unreachable!("config serialized to {other:?}"),
    }
}

/// Formats a TOML value: floats in the shortest form that reads back exactly, with an exponent
/// when very large or small (5.004e7, 1e-15), so printed configs stay readable and lossless.
fn format_value(v: &Value) -> String {
    match v {
        Value::Float(x) => format_float(*x),
        Value::Array(items) => {
            let parts: Vec<String> = items.iter().map(format_value).collect();
            format!("[{}]", parts.join(", "))
        }
        other => other.to_string(),
    }
}

fn format_float(x: f64) -> String {
    if x == 0.0 {
        return "0.0".to_string();
    }
    let a = x.abs();
    let s = if (1e-3..1e6).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    };
    if s.contains(['.', 'e', 'i', 'n']) {
        s
    } else {
        format!("{s}.0")
    }
}

fn key_doc(key: &str) -> Option<&'static KeyDoc> {
    KEY_DOCS.iter().find(|d| d.key == key)
}

fn comment_lines(out: &mut String, text: &str) {
    let mut line = String::from("#");
    for word in text.split_whitespace() {
        if line.len() + word.len() + 1 > 99 && line.len() > 1 {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
}

/// The header of `hdvib config show`: the version, the preset, the config file laid over it
/// (`config_file`, as named) and each `--set` override, then how to read the keys. Pass it to
/// [`render_commented`].
pub fn show_header(preset: Preset, config_file: Option<&str>, overrides: &[String]) -> String {
    let mut header = format!(
        "hdvib {} configuration, from preset {} ({})",
        env!("CARGO_PKG_VERSION"),
        preset.name(),
        preset.description()
    );
    if let Some(path) = config_file {
        header.push_str(&format!("\nwith {path} laid over it"));
    }
    for o in overrides {
        header.push_str(&format!("\nwith --set {o}"));
    }
    header.push_str(
        "\n\nEvery key is optional in a file passed with --config: a missing key keeps the preset's value.\
         \nUnits are SI. 'Default' is the exp1 value.",
    );
    header
}

/// A complete, commented TOML of `config`: every key with its meaning, unit, the default (the
/// `exp1` value) and source. Loading the text back gives `config` exactly.
pub fn render_commented(config: &Config, header: &str) -> String {
    let defaults = to_table(&Preset::Exp1.config());
    let mut out = String::new();
    for line in header.lines() {
        out.push_str(&format!("# {line}\n").replace("# \n", "#\n"));
    }
    let table = to_table(config);
    render_table(&mut out, &table, &defaults, "");
    // An absent list of tables goes last, commented, as the tables it would be.
    if !table.contains_key("faults") {
        if let Some(d) = key_doc("faults") {
            out.push('\n');
            comment_lines(&mut out, &describe(d, None));
            out.push_str(
                "# [[faults]]\n# kind = \"tooth\"\n# part = \"flexspline\"\n# position = 0.0\n\
                 # stiffness_loss = 0.3\n# chip_depth = 0.0\n",
            );
        }
    }
    out
}

fn render_table(out: &mut String, table: &Table, defaults: &Table, prefix: &str) {
    let path_of = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    // Plain keys first (TOML needs them before any sub-table), then documented absent keys.
    for (k, v) in table.iter().filter(|(_, v)| !v.is_table()) {
        let path = path_of(k);
        let default = lookup(defaults, &path).map(format_value);
        if let Some(d) = key_doc(&path) {
            comment_lines(out, &describe(d, default.as_deref()));
        }
        out.push_str(&format!("{k} = {}\n", format_value(v)));
    }
    for d in KEY_DOCS.iter().filter(|d| d.example.is_some()) {
        if let Some(name) = d.key.strip_prefix(&format!("{prefix}.")) {
            if !name.contains('.') && !table.contains_key(name) {
                comment_lines(out, &describe(d, None));
                out.push_str(&format!("# {name} = {}\n", d.example.unwrap_or_default()));
            }
        }
    }
    for (k, v) in table.iter() {
        if let Value::Table(sub) = v {
            let path = path_of(k);
            out.push('\n');
            if let Some(d) = key_doc(&path) {
                comment_lines(out, &format!("{}. Source: {}.", d.meaning, d.source));
            }
            out.push_str(&format!("[{path}]\n"));
            render_table(out, sub, defaults, &path);
        }
    }
}

fn describe(d: &KeyDoc, default: Option<&str>) -> String {
    let unit = if d.unit.is_empty() || d.unit == "-" {
        String::new()
    } else {
        format!(" [{}]", d.unit)
    };
    let default = default.map_or_else(
        || " Default: absent.".to_string(),
        |v| format!(" Default: {v}."),
    );
    format!("{}{unit}.{default} Source: {}.", d.meaning, d.source)
}

fn lookup<'a>(table: &'a Table, path: &str) -> Option<&'a Value> {
    let mut parts = path.split('.');
    let mut v = table.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// Every dotted key of a table (sections included), depth first.
pub fn keys_of(table: &Table) -> Vec<String> {
    fn walk(t: &Table, prefix: &str, out: &mut Vec<String>) {
        for (k, v) in t {
            let path = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            out.push(path.clone());
            match v {
                Value::Table(sub) => walk(sub, &path, out),
                // A list of tables ([[faults]]): its entries' keys, once each.
                Value::Array(items) => {
                    for item in items {
                        if let Value::Table(sub) = item {
                            let mut keys = Vec::new();
                            walk(sub, &path, &mut keys);
                            for k in keys {
                                if !out.contains(&k) {
                                    out.push(k);
                                }
                            }
                        }
                    }
                }
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    walk(table, "", &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::{LoadKind, Method};

    #[derive(serde::Deserialize)]
    struct FaultList {
        faults: Vec<crate::faults::Fault>,
    }

    #[test]
    fn every_key_is_documented_once_and_every_doc_is_a_key() {
        let mut config = Preset::Exp1.config();
        config.simulation.duration = Some(1.0);
        config.rollers.undeformed_radius = Some(0.0297);
        config.installation_error.flexspline_eccentricity = Some([5e-6, 0.0]);
        config.installation_error.circular_spline_eccentricity = Some([5e-6, 0.0]);
        config.rollers.orbit = Some(crate::faults::Orbit {
            ball_diameter: 0.00476,
            pitch_diameter: 0.0548,
            contact_angle: 0.0,
        });
        config.faults = toml::from_str::<FaultList>(
            r#"
            [[faults]]
            kind = "tooth"
            part = "flexspline"
            stiffness_loss = 0.3
            chip_depth = 1e-6
            [[faults]]
            kind = "crack"
            stiffness_loss = 0.3
            [[faults]]
            kind = "bearing"
            location = "ball"
            depth = 1e-6
            "#,
        )
        .unwrap()
        .faults;
        let keys = keys_of(&to_table(&config));
        for k in &keys {
            let n = KEY_DOCS.iter().filter(|d| d.key == k).count();
            assert_eq!(n, 1, "key {k} documented {n} times");
        }
        for d in KEY_DOCS {
            assert!(
                keys.iter().any(|k| k == d.key),
                "doc for unknown key {}",
                d.key
            );
        }
    }

    #[test]
    fn show_then_load_is_lossless_for_every_preset() {
        for p in Preset::ALL {
            let text = render_commented(&p.config(), "test");
            let back = load(
                Preset::Exp1,
                Some(ConfigText {
                    name: "shown.toml",
                    text: &text,
                }),
                &[],
            )
            .unwrap();
            assert_eq!(back, p.config(), "{}", p.name());
        }
        let mut c = Preset::Exp1.config();
        c.simulation.duration = Some(0.123456789012345);
        c.mesh.angle = -1.0e-7 / 3.0;
        let text = render_commented(&c, "");
        assert_eq!(
            load(
                Preset::Exp4,
                Some(ConfigText {
                    name: "x",
                    text: &text
                }),
                &[]
            )
            .unwrap(),
            c
        );
    }

    #[test]
    fn rendered_text_shows_units_defaults_and_sources() {
        // Comments wrap at 100 columns: test the unwrapped text.
        let text = render_commented(&Preset::Exp2.config(), "hdvib exp2").replace("\n# ", " ");
        assert!(text.contains("reference mesh stiffness kfc"));
        assert!(
            text.contains("[N/m]. Default: 241890.0. Source: paper Sec. 5.1."),
            "{text}"
        );
        assert!(text.contains("input_speed_rpm = 4000.0"));
        assert!(text.contains("Default: 3000.0."));
        assert!(text.contains(" duration = 2.0"));
        assert!(text.contains("\n[rollers.x]"));
        assert!(text.contains("atol = 1e-15"));
        assert!(text.contains("mean = 5.004e7"));
    }

    #[test]
    fn file_over_preset_then_overrides() {
        let file = "[operation]\ninput_speed_rpm = 4000\n[simulation]\nmethod = \"dopri5\"\n";
        let c = load(
            Preset::Exp3,
            Some(ConfigText {
                name: "my.toml",
                text: file,
            }),
            &[
                "operation.load=none".into(),
                "mesh.series=[1.0]".into(),
                "mesh.series_phase=[]".into(),
            ],
        )
        .unwrap();
        assert_eq!(c.drive.flexspline_teeth, 100);
        assert_eq!(c.operation.input_speed_rpm, 4000.0);
        assert_eq!(c.operation.load, LoadKind::None);
        assert_eq!(c.simulation.method, Method::Dopri5);
        assert_eq!(c.mesh.series, vec![1.0]);
    }

    fn load_err(file: Option<&str>, sets: &[&str]) -> String {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        load(
            Preset::Exp1,
            file.map(|text| ConfigText {
                name: "bad.toml",
                text,
            }),
            &sets,
        )
        .unwrap_err()
        .to_string()
    }

    #[test]
    fn errors_name_file_key_and_what_is_valid() {
        let e = load_err(Some("[mesh]\nstifness = 3e5\n"), &[]);
        assert!(
            e.starts_with(
                "bad.toml: key `mesh.stifness`: unknown field `stifness`, expected one of"
            ),
            "{e}"
        );
        let e = load_err(Some("[mesh]\nstiffness = \"big\"\n"), &[]);
        assert!(
            e.starts_with(
                "bad.toml: key `mesh.stiffness`: invalid type: string \"big\", expected f64"
            ),
            "{e}"
        );
        let e = load_err(Some("[simulation]\nperiods = 2.5\n"), &[]);
        assert!(
            e.contains(
                "key `simulation.periods`: invalid type: floating point `2.5`, expected u32"
            ),
            "{e}"
        );
        let e = load_err(Some("[mesh\nstiffness = 1"), &[]);
        assert!(
            e.starts_with("bad.toml: TOML syntax error at line 1, column"),
            "{e}"
        );
        assert!(!e.contains('\n'), "one line: {e}");
        let e = load_err(None, &["operation.load=sometimes"]);
        assert!(e.starts_with("--set: key `operation.load`: unknown variant `sometimes`, expected one of `cyclic`, `constant`, `none`"), "{e}");
        let e = load_err(None, &["cam.mass"]);
        assert!(
            e.starts_with("--set \"cam.mass\": expected key=value"),
            "{e}"
        );
        let e = load_err(None, &["cam.mass.x=1"]);
        assert!(e.contains("cam.mass is a value, not a section"), "{e}");
        let e = load_err(None, &["nonsense.key=1"]);
        assert!(
            e.starts_with("--set: key `nonsense`: unknown field `nonsense`"),
            "{e}"
        );
        // Value errors name where the value came from, and print numbers short.
        let e = load_err(None, &["cam.mass=-2"]);
        assert_eq!(e, "--set: cam.mass = -2: must be > 0 (kg)");
        let e = load_err(Some("[cam]\nmass = -1e300\n"), &[]);
        assert_eq!(e, "bad.toml: cam.mass = -1e300: must be > 0 (kg)");
        let e = load_err(None, &["cam.support_stiffness=[1, 2]"]);
        assert!(
            e.contains(
                "key `cam.support_stiffness`: invalid length 2, expected an array of length 3"
            ),
            "{e}"
        );
        // A check that compares two keys names the source of the one the user set (found by
        // the fuzz suite: a --set mean was reported as the preset's amplitudes).
        let e = load_err(None, &["rollers.source=series", "rollers.x.mean=1e-254"]);
        assert!(
            e.starts_with("--set: rollers.x.even_orders = [29030000.0]: amplitudes sum to 2.903e7")
                && e.ends_with("below the mean rollers.x.mean = 1e-254 N/m"),
            "{e}"
        );
        let e = load_err(None, &["drive.minor_semi_axis=0.04"]);
        assert!(
            e.starts_with(
                "--set: drive.major_semi_axis = 0.031: must exceed drive.minor_semi_axis = 0.04"
            ),
            "{e}"
        );
        let e = load_err(None, &["drive.flexspline_teeth=300"]);
        assert!(
            e.starts_with("--set: drive.circular_spline_teeth = 202"),
            "{e}"
        );
        // A value inside a list the user set is theirs too.
        let e = load_err(None, &["rollers.tau.phases=[[1]]"]);
        assert!(e.starts_with("--set: key `rollers.tau.phases[0]`"), "{e}");
    }

    #[test]
    fn keys_the_choices_leave_unused_are_refused_when_changed() {
        let e = load_err(None, &["rollers.x.mean=9e7"]);
        assert!(
            e.starts_with("--set: key `rollers.x.mean`: is ignored: rollers.source = \"model\""),
            "{e}"
        );
        let e = load_err(Some("[mesh]\nzone_centre = 0.3\n"), &[]);
        assert!(
            e.starts_with("bad.toml: key `mesh.zone_centre`: is ignored: mesh.source = \"given\""),
            "{e}"
        );
        let e = load_err(None, &["simulation.rtol=1e-6"]);
        assert!(
            e.contains("simulation.method = \"eabm6\" has fixed steps"),
            "{e}"
        );
        let e = load_err(None, &["simulation.duration=1.0", "simulation.periods=3"]);
        assert!(e.contains("key `simulation.periods`: is ignored"), "{e}");
        // Used once the choice is made, and silent when the value is the preset's.
        let ok = |sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            load(Preset::Exp1, None, &sets).unwrap()
        };
        let c = ok(&["rollers.source=series", "rollers.x.mean=9e7"]);
        assert_eq!(c.rollers.x.mean, 9e7);
        ok(&["rollers.x.mean=5.004e7", "simulation.rtol=1e-9"]);
        ok(&["mesh.source=derived", "mesh.zone_centre=0.2"]);
        ok(&["simulation.method=dopri5", "simulation.rtol=1e-6"]);
    }

    #[test]
    fn float_format_reads_back_exactly() {
        for x in [
            1e-15,
            5.004e7,
            0.1,
            std::f64::consts::PI,
            241890.0,
            1.0 / 3.0,
            -2.5e-9,
            1e6,
            999999.5,
        ] {
            let s = format_float(x);
            let back: f64 = format!("v = {s}").parse::<Table>().unwrap()["v"]
                .as_float()
                .unwrap();
            assert_eq!(back, x, "{s}");
        }
    }
}
