//! The documentation of every config key ([`KEY_DOCS`]): meaning, unit and source, which
//! `hdvib config show` prints beside each value.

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
    doc("simulation.atol", "absolute tolerance of dopri5, in state units, in (0, 1e-12] (docs/model.md §9.4)", "m, m/s, rad, rad/s", "chosen"),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{keys_of, to_table};
    use crate::parameters::Preset;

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
}
