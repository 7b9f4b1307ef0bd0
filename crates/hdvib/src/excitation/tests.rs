//! The excitation against its sources and itself: the grid fast path against the direct
//! evaluation, the parts, and the printed series of the paper.

use std::f64::consts::TAU;

use approx::assert_relative_eq;

use super::*;
use crate::lines::LineSpectrum;
use crate::parameters::{Config, Preset, RollerSource};
use crate::Model;

/// The excitation of a config's model.
fn excitation_of(c: &Config) -> Excitation {
    Model::new(c).unwrap().excitation().clone()
}

#[test]
fn parts_compute_only_what_they_serve() {
    let e = excitation_of(&Preset::Exp1.config());
    let (all, tr, to) = (
        e.at(0.37),
        e.parts_at(0.37, Parts::TRANSLATION),
        e.parts_at(0.37, Parts::TORSION),
    );
    assert_eq!(
        (tr.errors.difference, tr.errors.difference_rate),
        (all.errors.difference, all.errors.difference_rate)
    );
    assert_eq!(
        (to.errors.sum, to.errors.sum_rate),
        (all.errors.sum, all.errors.sum_rate)
    );
    assert_eq!((tr.errors.sum, to.errors.difference), (0.0, 0.0));
    assert!(all.errors.difference != 0.0 && all.errors.sum != 0.0);
}

#[test]
fn grid_evaluation_by_rotation_matches_direct_evaluation() {
    let mut c = Preset::Exp2.config();
    c.installation_error.asymmetry = 0.2;
    c.mesh.series_phase = vec![0.1, 0.2, 0.3, 0.4];
    let e = excitation_of(&c);
    let (t0, dt) = (7.123, 1.0 / (2.0 * 51200.0 * 12.0));
    let mut out = vec![ExcitationState::default(); 25];
    e.on_grid(t0, dt, Parts::ALL, &mut out);
    // The direct evaluation rounds its angle 2π f t (≈ 3000 rad here) to about 4 ε θ; order m
    // of a series carries m times that. The rotated values must agree within it.
    let angle_error = 4.0 * f64::EPSILON * TAU * e.input_hz() * (t0 + 1.0);
    let close =
        |a: f64, b: f64, scale: f64, order: f64| (a - b).abs() <= angle_error * order * scale;
    for (j, g) in out.iter().enumerate() {
        let x = e.at(t0 + j as f64 * dt);
        assert!(
            close(g.cos_psi, x.cos_psi, 1.0, 1.0) && close(g.sin_psi, x.sin_psi, 1.0, 1.0),
            "psi at {j}"
        );
        assert!(
            close(g.mesh_stiffness, x.mesh_stiffness, 241_890.0, 4.0),
            "kfc at {j}"
        );
        assert!(
            close(g.errors.difference, x.errors.difference, 1e-4, 10.0),
            "e- at {j}"
        );
        assert!(close(g.errors.sum, x.errors.sum, 1e-4, 10.0), "e+ at {j}");
        assert!(
            close(
                g.errors.difference_rate,
                x.errors.difference_rate,
                0.3,
                10.0
            ),
            "rate at {j}"
        );
        assert!(
            close(g.errors.sum_rate, x.errors.sum_rate, 0.3, 10.0),
            "rate at {j}"
        );
        assert!(
            close(g.roller_stiffness[1], x.roller_stiffness[1], 1e8, 2.0),
            "kwfy at {j}"
        );
        assert!(
            close(g.output_torque, x.output_torque, 80.0, 1.0),
            "Tout at {j}"
        );
    }
}

#[test]
fn mesh_stiffness_is_the_printed_series() {
    let c = Preset::Exp1.config();
    let e = excitation_of(&c);
    let m = &c.mesh;
    let kfc = MeshStiffness::new(m.stiffness, &m.series, &m.series_phase, e.output_hz());
    let fc = e.output_hz();
    for i in 0..30 {
        let t = 0.037 * i as f64;
        let w = TAU * fc * t;
        let k = 241_890.0;
        let printed = k / 2.0
            + k / 4.0 * w.cos()
            + k / 8.0 * (2.0 * w).cos()
            + k / 16.0 * (3.0 * w).cos()
            + k / 32.0 * (4.0 * w).cos();
        assert_relative_eq!(kfc.at(t), printed, max_relative = 1e-12);
        assert_relative_eq!(e.at(t).mesh_stiffness, printed, max_relative = 1e-12);
        assert_relative_eq!(e.at(t).output_torque, 80.0 * w.cos(), epsilon = 1e-10);
    }
}

#[test]
fn roller_series_default_matches_model_md() {
    // The series typed into the preset (the model source would refit them).
    let mut c = Preset::Exp1.config();
    c.rollers.source = RollerSource::Series;
    let e = excitation_of(&c);
    for i in 0..30 {
        let t = 0.0011 * i as f64;
        let w2 = 2.0 * TAU * 50.0 * t;
        let [kx, ky, kt] = e.at(t).roller_stiffness;
        assert_relative_eq!(kx, 5.004e7 - 2.903e7 * w2.cos(), max_relative = 1e-12);
        assert_relative_eq!(ky, 5.004e7 + 2.903e7 * w2.cos(), max_relative = 1e-12);
        assert_relative_eq!(kt, 1.438e5);
        let (cp, sp) = (e.at(t).cos_psi, e.at(t).sin_psi);
        let psi = TAU * 50.0 * t - 0.025;
        assert_relative_eq!(cp, psi.cos(), epsilon = 1e-13);
        assert_relative_eq!(sp, psi.sin(), epsilon = 1e-13);
    }
}

/// A source a test adds: a constant extra mesh stiffness, N/m.
#[derive(Debug)]
struct StiffnessOffset(f64);

impl Source for StiffnessOffset {
    fn name(&self) -> &'static str {
        "test offset"
    }
    fn slots(&self) -> &'static [Slot] {
        &[Slot::MeshStiffness]
    }
    fn add_at(&self, _: &Phases, _: Parts, state: &mut ExcitationState) {
        state.mesh_stiffness += self.0;
    }
    fn add_on(&self, _: &PhaseBlock, _: Parts, block: &mut StateBlock) {
        let n = block.len;
        for k in &mut block.mesh_stiffness[..n] {
            *k += self.0;
        }
    }
    fn lines(&self, slot: Slot, _: f64) -> Option<LineSpectrum> {
        (slot == Slot::MeshStiffness).then(|| LineSpectrum::constant(self.0))
    }
    fn mean(&self, slot: Slot) -> f64 {
        if slot == Slot::MeshStiffness {
            self.0
        } else {
            0.0
        }
    }
    fn highest_hz(&self, _: Slot) -> f64 {
        0.0
    }
}

#[test]
fn a_registered_source_adds_to_its_slot_everywhere() {
    let base = excitation_of(&Preset::Exp1.config());
    let mut sources = base.sources().to_vec();
    sources.push(std::sync::Arc::new(StiffnessOffset(1000.0)));
    let more = Excitation::new(
        base.input_hz(),
        base.output_hz(),
        base.mesh_angle(),
        sources,
    );
    // In time, on the grid, in the mean and in the lines; nothing else moves.
    let (a, b) = (base.at(0.123), more.at(0.123));
    assert!((b.mesh_stiffness - a.mesh_stiffness - 1000.0).abs() < 1e-9);
    assert_eq!(a.errors, b.errors);
    assert_eq!(a.roller_stiffness, b.roller_stiffness);
    let mut grid = vec![ExcitationState::default(); 40];
    more.on_grid(0.123, 1e-5, Parts::ALL, &mut grid);
    assert!((grid[0].mesh_stiffness - b.mesh_stiffness).abs() < 1e-6);
    assert_eq!(
        more.mean(Slot::MeshStiffness),
        base.mean(Slot::MeshStiffness) + 1000.0
    );
    let dc = |e: &Excitation| {
        e.lines(Slot::MeshStiffness, 1e-9)
            .find(crate::lines::Origin::DC)
            .map(|l| l.amplitude.re)
            .unwrap()
    };
    assert!((dc(&more) - dc(&base) - 1000.0).abs() < 1e-9);
    assert_eq!(more.highest_line_hz(), base.highest_line_hz());
}
