//! A fatigue crack of the flexspline (docs/model.md §13.4): over an arc of width `arc` (at half
//! loss) at `position` on the flexspline, its radial stiffness loses the fraction
//! `stiffness_loss · w` (w the window of the distance from the crack's centre). The rollers over
//! the arc press on a softer flexspline (their contact in series with it: they lose that fraction
//! of their spring and their push), and the meshing zone over the crack loses
//! `stiffness_loss · min(1, arc / 2φ2)` of its stiffness at its centre, as a tooth defect does.

use super::roller_contact::{rollers_near, ContactChange, Loss};
use super::tooth::ToothDefect;
use super::window::Window;
use crate::contact::rollers::RollerSet;
use crate::excitation::{ExcitationState, Parts, PhaseBlock, Phases, Slot, Source, StateBlock};
use crate::lines::LineSpectrum;

/// A flexspline crack as a source of excitation (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct FlexsplineCrack {
    /// What the meshing zones see.
    mesh: ToothDefect,
    rollers: RollerSet,
    position: f64,
    loss: f64,
    window: Window,
    /// Rollers either side of the nearest one that the window reaches.
    reach: i32,
    /// Angles per radian of θn: of the cage (0: rollers at fixed angles) and of the flexspline.
    cage_ratio: f64,
    flexspline_ratio: f64,
    periodic: bool,
    roller_highest_hz: f64,
}

impl FlexsplineCrack {
    /// The crack at `position` (rad on the flexspline) of half-width `half_arc` (rad), losing
    /// `loss` of the flexspline's local stiffness, seen by the meshing zones as `mesh` and by
    /// `rollers`, whose cage turns at `cage_hz` (None: the rollers stand at fixed angles); the
    /// flexspline turns at `flexspline_hz` (signed, Hz) and the wave at `input_hz`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        mesh: ToothDefect,
        rollers: RollerSet,
        position: f64,
        half_arc: f64,
        loss: f64,
        cage_hz: Option<f64>,
        flexspline_hz: f64,
        input_hz: f64,
    ) -> Self {
        let window = Window::of_half_width(half_arc);
        let spacing = std::f64::consts::TAU / rollers.count as f64;
        // exp(κ(cos Δ − 1)) < 1e-17 beyond Δ = acos(1 − 39/κ).
        let reach_angle = (1.0 - 39.0 / window.kappa).max(-1.0).acos();
        let reach = (reach_angle / spacing).ceil() as i32 + 1;
        let relative = (input_hz - cage_hz.unwrap_or(0.0)).abs();
        let count = rollers.count as i32;
        FlexsplineCrack {
            mesh,
            rollers,
            position,
            loss,
            window,
            reach: reach.min(count),
            cage_ratio: cage_hz.map_or(0.0, |f| f / input_hz),
            flexspline_ratio: flexspline_hz / input_hz,
            periodic: cage_hz.is_none(),
            roller_highest_hz: window.orders() as f64
                * (cage_hz.unwrap_or(0.0) - flexspline_hz).abs()
                + 2.0 * relative.max((input_hz - flexspline_hz).abs()),
        }
    }

    #[inline]
    fn change(&self, wave_angle: f64) -> ContactChange {
        let mut change = ContactChange::default();
        let r = &self.rollers;
        let cage = r.first_angle + self.cage_ratio * wave_angle;
        let crack = self.position + self.flexspline_ratio * wave_angle;
        for angle in rollers_near(cage, r.count, crack, self.reach) {
            let s = self.loss * self.window.at_cos((angle - crack).cos());
            if s > 0.0 {
                change.add_roller(r, angle, wave_angle, Loss::Stiffness(s));
            }
        }
        change
    }
}

impl Source for FlexsplineCrack {
    fn name(&self) -> &'static str {
        "flexspline crack"
    }

    fn slots(&self) -> &'static [Slot] {
        &[
            Slot::MeshStiffness,
            Slot::MeshStiffnessDifference,
            Slot::RollerX,
            Slot::RollerY,
            Slot::RollerTau,
            Slot::RollerForce,
        ]
    }

    #[inline]
    fn add_at(&self, phases: &Phases, parts: Parts, state: &mut ExcitationState) {
        self.mesh.add_at(phases, parts, state);
        self.change(phases.input_angle).add_to(state);
    }

    fn add_on(&self, phases: &PhaseBlock, parts: Parts, block: &mut StateBlock) {
        self.mesh.add_on(phases, parts, block);
        for p in 0..block.len {
            self.change(phases.input_angle[p]).add_to_block(block, p);
        }
    }

    /// The meshing zones' lines; None for the roller slots (the line-spectrum theory does not
    /// cover faults).
    fn lines(&self, slot: Slot, tolerance_hz: f64) -> Option<LineSpectrum> {
        self.mesh.lines(slot, tolerance_hz)
    }

    fn mean(&self, slot: Slot) -> f64 {
        self.mesh.mean(slot)
    }

    fn highest_hz(&self, slot: Slot) -> f64 {
        match slot {
            Slot::MeshStiffness | Slot::MeshStiffnessDifference => self.mesh.highest_hz(slot),
            Slot::RollerX | Slot::RollerY | Slot::RollerTau | Slot::RollerForce => {
                self.roller_highest_hz
            }
            _ => 0.0,
        }
    }

    fn periodic(&self) -> bool {
        self.periodic
    }
}
