//! Defects of the wave generator's thin-wall ball bearing (docs/model.md §13.3): the rollers
//! orbit with the cage, and a defect of width `width` and depth `depth` on the outer race (turning
//! with the flexspline), the inner race (turning with the cam) or one ball reduces the contact
//! deflection of the roller over it by `depth · w`, `w` the window of its distance from the
//! defect. Through the roller model that removes part of the roller's push on the flexspline (a
//! force pair on cam and flexspline) and of its spring, as a Hertzian contact would
//! ([`DefectContact::Hertz`], the default) or as the linear law of Eq. 9 does
//! ([`DefectContact::Linear`]).

use std::f64::consts::FRAC_PI_2;

use serde::{Deserialize, Serialize};

use super::roller_contact::{rollers_near, ContactChange, Loss};
use super::window::Window;
use crate::contact::rollers::RollerSet;
use crate::excitation::{ExcitationState, Parts, PhaseBlock, Phases, Slot, Source, StateBlock};
use crate::lines::LineSpectrum;

/// The rollers' orbit with the cage (`rollers.orbit`): the bearing geometry that sets the cage
/// and defect frequencies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Orbit {
    /// Ball diameter d, m.
    pub ball_diameter: f64,
    /// Pitch diameter D (of the balls' centres), m.
    pub pitch_diameter: f64,
    /// Contact angle α, rad (0 for a radial bearing).
    pub contact_angle: f64,
}

/// The bearing's characteristic frequencies, Hz (docs/model.md §13.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BearingFrequencies {
    /// The cage's signed speed, Hz: `½ [fi (1 − γ) + fo (1 + γ)]`, `γ = (d/D) cos α`.
    pub cage_hz: f64,
    /// The cage relative to the inner race (the cam), Hz: `|fi − fcage|`.
    pub cage_relative_hz: f64,
    /// Ball pass frequency of the outer race, Hz: `Nr |fcage − fo|`.
    pub bpfo_hz: f64,
    /// Ball pass frequency of the inner race, Hz: `Nr |fi − fcage|`.
    pub bpfi_hz: f64,
    /// Ball spin frequency, Hz: `(D / 2d) (1 − γ²) |fi − fo|`; a ball defect strikes the races
    /// at `2 BSF`.
    pub bsf_hz: f64,
}

impl Orbit {
    /// `γ = (d/D) cos α`.
    fn gamma(&self) -> f64 {
        self.ball_diameter / self.pitch_diameter * self.contact_angle.cos()
    }

    /// The frequencies of `count` balls between an inner race turning at `inner_hz` and an outer
    /// race at `outer_hz` (signed, Hz).
    pub fn frequencies(&self, count: u32, inner_hz: f64, outer_hz: f64) -> BearingFrequencies {
        let g = self.gamma();
        let cage = 0.5 * (inner_hz * (1.0 - g) + outer_hz * (1.0 + g));
        let n = f64::from(count);
        BearingFrequencies {
            cage_hz: cage,
            cage_relative_hz: (inner_hz - cage).abs(),
            bpfo_hz: n * (cage - outer_hz).abs(),
            bpfi_hz: n * (inner_hz - cage).abs(),
            bsf_hz: self.pitch_diameter / (2.0 * self.ball_diameter)
                * (1.0 - g * g)
                * (inner_hz - outer_hz).abs(),
        }
    }
}

/// Where a bearing defect is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BearingLocation {
    /// On the outer race (with the flexspline); `position` from OX in the flexspline's frame.
    OuterRace,
    /// On the inner race (with the cam); `position` from OY' (the major axis, where the rollers
    /// are loaded) in the cam's frame.
    InnerRace,
    /// On the first ball; `position` is its spin angle at t = 0 (0: facing the outer race).
    Ball,
}

/// How a bearing defect's loss of deflection changes a roller's contact force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DefectContact {
    /// A Hertzian point contact (force ∝ deflection^1.5) whose tangent stiffness is the roller
    /// model's `kf` at the largest deflection of a roller, `a − R` ([`Loss::Hertz`]): the loss
    /// fades with the load towards the load zone's edge. The default.
    #[default]
    Hertz,
    /// The roller model's linear contact (Eq. 9) taken literally ([`Loss::Deflection`]): the
    /// loss is `kf min(h, Δρ⁺)`, the same `kf h` everywhere in the load zone, so it steps from 0
    /// to `kf h` where a roller enters it.
    Linear,
}

/// A bearing defect as a source of excitation (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct BearingDefect {
    rollers: RollerSet,
    location: BearingLocation,
    position: f64,
    depth: f64,
    contact: DefectContact,
    /// The Hertzian contact's reference deflection `a − R`, m (> 0).
    reference: f64,
    window: Window,
    /// Angles per radian of the wave's angle θn: of the cage, of the outer race, of a ball's spin.
    cage_ratio: f64,
    outer_ratio: f64,
    spin_ratio: f64,
    highest_hz: f64,
}

impl BearingDefect {
    /// The defect at `location` and `position` (rad) of width `width` and depth `depth` (m) in
    /// the bearing `orbit` of `rollers`, under the contact law `contact`, with the inner race at
    /// `input_hz` and the outer race at `outer_hz` (Hz, signed). `None` if the depth is 0 (the
    /// healthy drive, exactly) or the window is too narrow for [`super::window::MAX_ORDERS`].
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        rollers: RollerSet,
        orbit: &Orbit,
        location: BearingLocation,
        position: f64,
        width: f64,
        depth: f64,
        contact: DefectContact,
        input_hz: f64,
        outer_hz: f64,
    ) -> Option<Self> {
        if depth == 0.0 {
            return None;
        }
        let (d, pitch) = (orbit.ball_diameter, orbit.pitch_diameter);
        let half_angle = match location {
            BearingLocation::OuterRace => width / (pitch + d),
            BearingLocation::InnerRace => width / (pitch - d),
            BearingLocation::Ball => width / d,
        };
        let window = Window::of_half_width(half_angle);
        let orders = window.orders();
        if orders > super::window::MAX_ORDERS {
            return None;
        }
        let f = orbit.frequencies(rollers.count as u32, input_hz, outer_hz);
        let pass_hz = match location {
            BearingLocation::OuterRace => (f.cage_hz - outer_hz).abs(),
            BearingLocation::InnerRace => f.cage_relative_hz,
            BearingLocation::Ball => f.bsf_hz,
        };
        // (a roller set whose ring is never pressed has no loaded roller, so any positive value
        // serves)
        let reference = (rollers.semi_major - rollers.undeformed_radius).max(f64::MIN_POSITIVE);
        Some(BearingDefect {
            rollers,
            location,
            position,
            depth,
            contact,
            reference,
            window,
            cage_ratio: f.cage_hz / input_hz,
            outer_ratio: outer_hz / input_hz,
            spin_ratio: f.bsf_hz / input_hz,
            highest_hz: orders as f64 * pass_hz + 2.0 * (input_hz - outer_hz).abs(),
        })
    }

    /// The loss of a roller whose deflection the defect reduces by `h` m.
    #[inline]
    fn loss(&self, h: f64) -> Loss {
        match self.contact {
            DefectContact::Hertz => Loss::Hertz {
                depth: h,
                reference: self.reference,
            },
            DefectContact::Linear => Loss::Deflection(h),
        }
    }

    /// The change of the roller slots when the wave is at angle `wave_angle` (rad).
    #[inline]
    fn change(&self, wave_angle: f64) -> ContactChange {
        let mut change = ContactChange::default();
        let r = &self.rollers;
        let cage = r.first_angle + self.cage_ratio * wave_angle;
        let race = match self.location {
            BearingLocation::Ball => {
                let spin_cos = (self.position + self.spin_ratio * wave_angle).cos();
                let h = self.depth * (self.window.at_cos(spin_cos) + self.window.at_cos(-spin_cos));
                change.add_roller(r, cage, wave_angle, self.loss(h));
                return change;
            }
            BearingLocation::OuterRace => self.position + self.outer_ratio * wave_angle,
            BearingLocation::InnerRace => self.position + FRAC_PI_2 + wave_angle,
        };
        for angle in rollers_near(cage, r.count, race, 1) {
            let h = self.depth * self.window.at_cos((angle - race).cos());
            if h > 0.0 {
                change.add_roller(r, angle, wave_angle, self.loss(h));
            }
        }
        change
    }
}

impl Source for BearingDefect {
    fn name(&self) -> &'static str {
        match self.location {
            BearingLocation::OuterRace => "bearing outer-race defect",
            BearingLocation::InnerRace => "bearing inner-race defect",
            BearingLocation::Ball => "bearing ball defect",
        }
    }

    fn slots(&self) -> &'static [Slot] {
        &[
            Slot::RollerX,
            Slot::RollerY,
            Slot::RollerTau,
            Slot::RollerForce,
        ]
    }

    #[inline]
    fn add_at(&self, phases: &Phases, _: Parts, state: &mut ExcitationState) {
        self.change(phases.input_angle).add_to(state);
    }

    fn add_on(&self, phases: &PhaseBlock, _: Parts, block: &mut StateBlock) {
        for p in 0..block.len {
            self.change(phases.input_angle[p]).add_to_block(block, p);
        }
    }

    /// None: the cage's frequency is not a multiple of the response period's, so the theory of
    /// the line spectrum does not hold.
    fn lines(&self, _: Slot, _: f64) -> Option<LineSpectrum> {
        None
    }

    /// 0: it does not repeat with the response period (and it is a small share of any slot).
    fn mean(&self, _: Slot) -> f64 {
        0.0
    }

    fn highest_hz(&self, slot: Slot) -> f64 {
        if self.slots().contains(&slot) {
            self.highest_hz
        } else {
            0.0
        }
    }

    fn periodic(&self) -> bool {
        false
    }
}
