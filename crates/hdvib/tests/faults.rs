//! The faults of docs/model.md §13 against independent formulas: each zone's stiffness and error
//! under a tooth defect, the force pair and lost springs of a bearing defect summed over every
//! roller, a textbook bearing's frequencies, and severity 0 equal to the healthy drive to the bit.

use std::f64::consts::{FRAC_PI_2, LN_2, PI, TAU};

use hdvib::faults::{BearingLocation, Fault, Orbit};
use hdvib::simulate::{no_progress, SimOptions};
use hdvib::{Channel, Config, Model, Preset};

fn faults(toml_text: &str) -> Vec<Fault> {
    #[derive(serde::Deserialize)]
    struct List {
        faults: Vec<Fault>,
    }
    toml::from_str::<List>(toml_text).unwrap().faults
}

fn with_faults(text: &str) -> Config {
    let mut c = Preset::Exp1.config();
    c.rollers.orbit = Some(ORBIT);
    c.faults = faults(text);
    c
}

const ORBIT: Orbit = Orbit {
    ball_diameter: 0.00476,
    pitch_diameter: 0.0548,
    contact_angle: 0.0,
};

/// The zone window of docs/model.md §13.1 for exp1's zones (half-width φ2 = 25°): a von Mises
/// window of half-width 2φ2/3 at half height.
fn zone_window(delta: f64, c: &Config) -> f64 {
    let kappa = LN_2 / (1.0 - (2.0 * c.mesh.zone_half_width / 3.0).cos());
    (kappa * (delta.cos() - 1.0)).exp()
}

#[test]
fn a_tooth_defect_gives_each_zone_its_own_stiffness_and_error() {
    let healthy = Model::new(&Preset::Exp1.config()).unwrap();
    for (part, position) in [("flexspline", 0.7), ("circular_spline", -2.1)] {
        let c = with_faults(&format!(
            "[[faults]]\nkind = \"tooth\"\npart = \"{part}\"\nposition = {position}\n\
             stiffness_loss = 0.4\nchip_depth = 2e-6\n"
        ));
        let model = Model::new(&c).unwrap();
        assert!(model.has_faults() && model.drive().is_coupled());
        let k = model.kinematics();
        let mean = c.mesh.stiffness * c.mesh.series[0];
        let beta = position - FRAC_PI_2 + c.mesh.zone_centre;
        for i in 0..200 {
            let t = 0.0137 * i as f64;
            let theta = if part == "flexspline" {
                TAU * k.input_hz * t
            } else {
                TAU * (k.input_hz - k.output_hz) * t
            };
            let (g1, g2) = (
                zone_window(beta - theta, &c),
                zone_window(beta - theta - PI, &c),
            );
            let (e, h) = (model.excitation().at(t), healthy.excitation().at(t));
            let (k1, k2) = (
                e.mesh_stiffness + e.mesh_stiffness_difference,
                e.mesh_stiffness - e.mesh_stiffness_difference,
            );
            let scale = mean * 1e-12;
            assert!(
                (k1 - (h.mesh_stiffness - 0.4 * mean * g1)).abs() < scale,
                "{part} t = {t}"
            );
            assert!(
                (k2 - (h.mesh_stiffness - 0.4 * mean * g2)).abs() < scale,
                "{part} t = {t}"
            );
            let (e1, e2) = (-2e-6 * g1, -2e-6 * g2);
            let diff = e.errors.difference - h.errors.difference;
            let sum = e.errors.sum - h.errors.sum;
            assert!(
                (diff - (e1 - e2)).abs() < 1e-18,
                "{part} t = {t}: {diff} vs {}",
                e1 - e2
            );
            assert!((sum - (e1 + e2)).abs() < 1e-18, "{part} t = {t}");
            // The rates are the derivatives of the errors (central differences, O(dt²)).
            let dt = 1e-7;
            let (a, b) = (model.excitation().at(t - dt), model.excitation().at(t + dt));
            let rate = (b.errors.difference - a.errors.difference) / (2.0 * dt);
            assert!(
                (rate - e.errors.difference_rate).abs()
                    < 1e-6 * (1e-3 + e.errors.difference_rate.abs()),
                "{part} t = {t}: {rate} vs {}",
                e.errors.difference_rate
            );
        }
    }
}

/// The roller slots' change from a bearing defect summed over every roller, with the cage angle
/// `2π fcage t`, `fcage = fn (1 − γ)/2` (the flexspline fixed).
fn bearing_change_by_all_rollers(
    c: &Config,
    location: BearingLocation,
    position: f64,
    width: f64,
    depth: f64,
    hertz: bool,
    t: f64,
) -> ([f64; 2], [f64; 3]) {
    let rollers = c.roller_set();
    let fin = c.kinematics().input_hz;
    let (d, pitch) = (ORBIT.ball_diameter, ORBIT.pitch_diameter);
    let gamma = d / pitch;
    let cage = TAU * fin * (1.0 - gamma) / 2.0 * t;
    let wave = TAU * fin * t;
    let kappa = |half: f64| LN_2 / (1.0 - half.cos());
    let mut force = [0.0; 2];
    let mut stiffness = [0.0; 3];
    for i in 0..rollers.count {
        let angle = rollers.first_angle + cage + TAU * i as f64 / rollers.count as f64;
        let h = match location {
            BearingLocation::OuterRace => {
                depth * (kappa(width / (pitch + d)) * ((angle - position).cos() - 1.0)).exp()
            }
            BearingLocation::InnerRace => {
                depth
                    * (kappa(width / (pitch - d))
                        * ((angle - position - FRAC_PI_2 - wave).cos() - 1.0))
                        .exp()
            }
            BearingLocation::Ball if i == 0 => {
                let spin = position + TAU * (pitch / (2.0 * d)) * (1.0 - gamma * gamma) * fin * t;
                let k = kappa(width / d);
                depth * ((k * (spin.cos() - 1.0)).exp() + (k * (-spin.cos() - 1.0)).exp())
            }
            BearingLocation::Ball => 0.0,
        };
        let st = rollers.state_at(angle, wave);
        if st.deflection <= 0.0 || h == 0.0 {
            continue;
        }
        let kf = rollers.contact_stiffness;
        let dr = st.deflection;
        let (lost_force, lost_spring) = if hertz {
            // F_H(δ) = (2/3) kf δ^1.5 / √δref, δref = a − R: the force and tangent stiffness
            // lost between δ = Δρ and δ = (Δρ − h)⁺.
            let reference = rollers.semi_major - rollers.undeformed_radius;
            let f_h = |x: f64| 2.0 / 3.0 * kf * x.powf(1.5) / reference.sqrt();
            let k_h = |x: f64| kf * (x / reference).sqrt();
            let rest = (dr - h).max(0.0);
            (f_h(dr) - f_h(rest), k_h(dr) - k_h(rest))
        } else if h >= dr {
            (kf * dr, kf)
        } else {
            (kf * h, 0.0)
        };
        let (sp, cp) = st.normal_angle.sin_cos();
        force[0] -= lost_force * cp;
        force[1] -= lost_force * sp;
        let arm = st.x * sp - st.y * cp;
        stiffness[0] -= lost_spring * cp * cp;
        stiffness[1] -= lost_spring * sp * sp;
        stiffness[2] -= lost_spring * arm * arm / rollers.effective_radius.powi(2);
    }
    (force, stiffness)
}

#[test]
fn a_bearing_defect_is_the_sum_over_every_roller_of_its_lost_contact() {
    let healthy = Model::new(&Preset::Exp1.config()).unwrap();
    let cases = [
        (BearingLocation::OuterRace, "outer_race"),
        (BearingLocation::InnerRace, "inner_race"),
        (BearingLocation::Ball, "ball"),
    ];
    for ((location, name), contact) in cases
        .into_iter()
        .flat_map(|c| [(c, "hertz"), (c, "linear")])
    {
        // Deep enough (20 µm against deflections up to 1.2 mm... of which the loaded rollers
        // hold tens of µm) to unload some rollers: both branches of the contact law.
        let (position, width, depth) = (0.3, 1.5e-3, 20e-6);
        let c = with_faults(&format!(
            "[[faults]]\nkind = \"bearing\"\nlocation = \"{name}\"\nposition = {position}\n\
             width = {width}\ndepth = {depth}\ncontact = \"{contact}\"\n"
        ));
        let model = Model::new(&c).unwrap();
        assert!(!model.excitation().is_periodic() && !model.drive().is_coupled());
        let mut touched = 0;
        for i in 0..4000 {
            let t = 1.234e-4 * i as f64;
            let (e, h) = (model.excitation().at(t), healthy.excitation().at(t));
            let (force, stiffness) = bearing_change_by_all_rollers(
                &c,
                location,
                position,
                width,
                depth,
                contact == "hertz",
                t,
            );
            for j in 0..2 {
                assert!(
                    (e.roller_force[j] - force[j]).abs() < 1e-9,
                    "{name} ({contact}) t = {t}: {:?} vs {force:?}",
                    e.roller_force
                );
            }
            for ((got, healthy), want) in e
                .roller_stiffness
                .iter()
                .zip(h.roller_stiffness)
                .zip(stiffness)
            {
                assert!(
                    (got - healthy - want).abs() < 1e-6 * healthy.abs(),
                    "{name} ({contact}) t = {t}"
                );
            }
            if force[0].abs() + force[1].abs() > 1e-3 {
                touched += 1;
            }
        }
        assert!(
            touched > 20,
            "{name}: the defect met a loaded roller at only {touched} instants"
        );
    }
}

#[test]
fn a_textbook_bearing_has_its_textbook_frequencies() {
    // SKF 6205: 9 balls, d = 7.94 mm, D = 39.04 mm, α = 0; per shaft Hz with the outer race
    // still: FTF 0.3983, BPFO 3.585, BPFI 5.415, BSF 2.357 (the tabulated values).
    let orbit = Orbit {
        ball_diameter: 7.94e-3,
        pitch_diameter: 39.04e-3,
        contact_angle: 0.0,
    };
    let f = orbit.frequencies(9, 1.0, 0.0);
    assert!((f.cage_hz - 0.3983).abs() < 1e-4, "{f:?}");
    assert!((f.bpfo_hz - 3.585).abs() < 1e-3, "{f:?}");
    assert!((f.bpfi_hz - 5.415).abs() < 1e-3, "{f:?}");
    assert!((f.bsf_hz - 2.357).abs() < 1e-3, "{f:?}");
    // BPFO + BPFI = Nr |fi − fo| whichever race turns.
    let g = orbit.frequencies(9, 1.0, -0.37);
    assert!((g.bpfo_hz + g.bpfi_hz - 9.0 * 1.37).abs() < 1e-12);
}

fn run(c: &Config, channels: &[&str]) -> Vec<Vec<f64>> {
    run_with(c, channels, hdvib::parameters::Method::Abm6)
}

fn run_with(c: &Config, channels: &[&str], method: hdvib::parameters::Method) -> Vec<Vec<f64>> {
    let mut c = c.clone();
    c.simulation.method = method;
    c.simulation.duration = Some(0.04);
    c.simulation.settle = 0.01;
    let model = Model::new(&c).unwrap();
    let channels: Vec<Channel> = channels
        .iter()
        .map(|n| Channel::parse(n).unwrap())
        .collect();
    let r = model
        .simulate(
            &SimOptions::from(&c.simulation),
            &channels,
            &mut no_progress,
        )
        .unwrap();
    channels
        .iter()
        .map(|ch| r.channel(&ch.to_string()).unwrap().to_vec())
        .collect()
}

#[test]
fn severity_zero_is_the_healthy_drive_to_the_bit_and_small_severities_are_close() {
    let channels = ["yf.acc", "xc.disp", "tc.acc", "tw.vel"];
    let healthy = run(&Preset::Exp1.config(), &channels);
    let cases = [
        (
            "kind = \"tooth\"\npart = \"flexspline\"\nstiffness_loss = {s}\nchip_depth = {d}",
            1e-6,
        ),
        (
            "kind = \"tooth\"\npart = \"circular_spline\"\nstiffness_loss = {s}",
            1e-6,
        ),
        ("kind = \"crack\"\nstiffness_loss = {s}", 1e-6),
        (
            "kind = \"bearing\"\nlocation = \"outer_race\"\ndepth = {d}",
            1e-6,
        ),
        ("kind = \"bearing\"\nlocation = \"ball\"\ndepth = {d}", 1e-6),
    ];
    for (template, small) in cases {
        let text = |s: f64, d: f64| {
            format!(
                "[[faults]]\n{}\n",
                template
                    .replace("{s}", &s.to_string())
                    .replace("{d}", &d.to_string())
            )
        };
        let zero = run(&with_faults(&text(0.0, 0.0)), &channels);
        assert_eq!(
            zero, healthy,
            "{template}: severity 0 is not the healthy run"
        );
        // RK4 gives the coupled and the split systems the same numbers to the bit, so the
        // difference is the fault's alone.
        let rk4 = hdvib::parameters::Method::Rk4;
        let healthy_rk4 = run_with(&Preset::Exp1.config(), &channels, rk4);
        let near = run_with(&with_faults(&text(small, small * 1e-6)), &channels, rk4);
        let twice = run_with(
            &with_faults(&text(2.0 * small, 2e-6 * small)),
            &channels,
            rk4,
        );
        assert_ne!(
            near, healthy_rk4,
            "{template}: a small severity changed nothing"
        );
        // Near 0 the change is linear in the severity: twice the severity, twice the change.
        for (((a, b), h), name) in near.iter().zip(&twice).zip(&healthy_rk4).zip(channels) {
            let change =
                |x: &Vec<f64>| -> Vec<f64> { x.iter().zip(h).map(|(x, y)| x - y).collect() };
            let (da, db) = (change(a), change(b));
            let size = da.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let worst = da
                .iter()
                .zip(&db)
                .fold(0.0f64, |m, (x, y)| m.max((2.0 * x - y).abs()));
            // (A linear-contact bearing defect that unloads no roller leaves torsion alone: size
            // 0. A Hertzian one changes kwfτ by about 1e-16 of itself at these depths, below its
            // ulp, so that both severities round to the same stiffness: the rounding, 1e-9 of
            // the channel's peak, is allowed for.)
            let peak = h.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(
                worst <= 1e-3 * 2.0 * size + 1e-9 * peak,
                "{template}, {name}: {worst} of {size} (peak {peak})"
            );
        }
    }
}
