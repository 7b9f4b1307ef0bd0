//! The narrowest defects and zones the fault model represents (docs/model.md §13.1): a zone, an
//! arc or a width too narrow for its window's Fourier orders is a one-line error naming its key
//! and the valid range (never a panic, never the healthy drive in disguise), and one just wide
//! enough builds a finite model whose fault is there.
//!
//! Cases of the property: `PROPTEST_CASES` (default below).

use hdvib::excitation::ExcitationState;
use hdvib::faults::window::Window;
use hdvib::faults::{Fault, Orbit};
use hdvib::{Config, Model, Preset};
use proptest::prelude::*;

mod common;

/// Cases of the property unless `PROPTEST_CASES` says otherwise.
const CASES: u32 = 48;

const ORBIT: Orbit = Orbit {
    ball_diameter: 0.00476,
    pitch_diameter: 0.0548,
    contact_angle: 0.0,
};

fn with_fault(zone_half_width: f64, fault: &str) -> Config {
    #[derive(serde::Deserialize)]
    struct List {
        faults: Vec<Fault>,
    }
    let mut c = Preset::Exp1.config();
    c.rollers.orbit = Some(ORBIT);
    c.mesh.zone_half_width = zone_half_width;
    c.faults = toml::from_str::<List>(&format!("[[faults]]\n{fault}"))
        .unwrap()
        .faults;
    c
}

const TOOTH: &str = "kind = \"tooth\"\npart = \"flexspline\"\nstiffness_loss = 0.3\n";
const CRACK: &str = "kind = \"crack\"\narc = 0.1\nstiffness_loss = 0.3\n";

#[test]
fn a_zone_too_narrow_for_its_window_is_refused_naming_the_key_and_range() {
    for fault in [TOOTH, CRACK] {
        for phi2 in [
            0.0, -0.1, 1e-300, 1e-9, 1e-7, 1e-5, 1e-3, 0.003, 0.00333, 2.0,
        ] {
            let c = with_fault(phi2, fault);
            let e = Model::new(&c).unwrap_err().to_string();
            assert!(
                e.starts_with("mesh.zone_half_width = ")
                    && e.contains("must be in [0.00334, pi/2] rad with a tooth or crack fault")
                    && !e.contains('\n'),
                "{phi2}: {e}"
            );
            // Unchecked, the model still refuses what it cannot build, and does not panic.
            if phi2 > 0.0 && phi2 < 1.0 {
                let e = Model::unvalidated(&c).unwrap_err().to_string();
                assert!(e.starts_with("mesh.zone_half_width"), "{phi2}: {e}");
            }
        }
        // The printed bound is accepted, and builds.
        let model = Model::new(&with_fault(0.00334, fault)).unwrap();
        assert!(model.has_faults());
    }
    // Without a tooth or crack fault the zones are not used, and not checked.
    let mut c = Preset::Exp1.config();
    c.mesh.zone_half_width = 0.003;
    Model::new(&c).unwrap();
}

#[test]
fn the_ranges_printed_for_arc_and_width_are_the_ones_accepted() {
    let e = Model::new(&with_fault(
        0.4,
        "kind = \"crack\"\narc = 1e-300\nstiffness_loss = 0.3\n",
    ))
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("faults[0].arc = 1e-300: must be in ["), "{e}");
    let least: f64 = e["faults[0].arc = 1e-300: must be in [".len()..]
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (least - 2.0 * Window::narrowest_half_width()).abs() < 1e-5,
        "{least}"
    );
    let fault = format!("kind = \"crack\"\narc = {least}\nstiffness_loss = 0.3\n");
    Model::new(&with_fault(0.4, &fault)).unwrap();

    let bearing = |w: f64| {
        format!("kind = \"bearing\"\nlocation = \"outer_race\"\nwidth = {w:e}\ndepth = 1e-6\n")
    };
    let e = Model::new(&with_fault(0.4, &bearing(1e-12)))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("faults[0].width = 1e-12: must be in ["),
        "{e}"
    );
    let least: f64 = e["faults[0].width = 1e-12: must be in [".len()..]
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    Model::new(&with_fault(0.4, &bearing(least))).unwrap();
}

/// The excitation of `model` at `n` instants over `seconds`.
fn excitation(model: &Model, seconds: f64, n: usize) -> Vec<ExcitationState> {
    (0..n)
        .map(|i| model.excitation().at(seconds * i as f64 / n as f64))
        .collect()
}

/// Whether `states` are finite and differ from the healthy drive's somewhere.
fn present_and_finite(states: &[ExcitationState], healthy: &[ExcitationState]) -> bool {
    let finite = states.iter().all(|s| {
        s.mesh_stiffness.is_finite()
            && s.mesh_stiffness_difference.is_finite()
            && s.roller_stiffness.iter().all(|k| k.is_finite())
            && s.roller_force.iter().all(|f| f.is_finite())
    });
    assert!(finite, "a fault made the excitation non-finite");
    states.iter().zip(healthy).any(|(s, h)| s != h)
}

fn proptest_config() -> ProptestConfig {
    common::proptest_config(CASES)
}

proptest! {
    #![proptest_config(proptest_config())]

    /// Crack arcs and outer-race widths from 1e-300 up to their valid ranges (log-uniform, half
    /// the cases within four decades of the top, around the narrowest accepted): a one-line
    /// error naming the key, or a finite model whose fault is in its excitation.
    #[test]
    fn a_narrow_defect_is_refused_or_present(
        exponent in prop_oneof![-300.0f64..0.0, -4.0f64..0.0],
        bearing in any::<bool>(),
    ) {
        let (key, fault) = if bearing {
            // outer race: widths up to π (pitch + d)/2 ≈ 0.09 m
            let w = 0.09 * 10f64.powf(exponent);
            ("faults[0].width", format!("kind = \"bearing\"\nlocation = \"outer_race\"\nwidth = {w:e}\ndepth = 1e-6\n"))
        } else {
            let arc = std::f64::consts::PI * 10f64.powf(exponent);
            ("faults[0].arc", format!("kind = \"crack\"\narc = {arc:e}\nstiffness_loss = 0.3\n"))
        };
        let c = with_fault(25f64.to_radians(), &fault);
        match Model::new(&c) {
            Err(e) => {
                let e = e.to_string();
                prop_assert!(e.starts_with(key) && e.contains("must be in [") && !e.contains('\n'), "{}", e);
            }
            Ok(model) => {
                let mut healthy = c.clone();
                healthy.faults.clear();
                let healthy = Model::new(&healthy).unwrap();
                prop_assert_eq!(model.excitation().sources().len(), healthy.excitation().sources().len() + 1);
                // Over one turn of the cage relative to the outer race every roller passes an
                // outer-race defect; a crack's zones feel it at every instant.
                let k = model.kinematics();
                let cage = ORBIT.frequencies(c.rollers.count, k.input_hz, 0.0).cage_hz;
                let (seconds, n) = if bearing { (1.0 / cage, 20_000) } else { (1.0 / k.input_hz, 50) };
                prop_assert!(
                    present_and_finite(&excitation(&model, seconds, n), &excitation(&healthy, seconds, n)),
                    "the fault is not in the excitation"
                );
            }
        }
    }
}
