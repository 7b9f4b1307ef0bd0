//! The external torques (docs/model.md §5): the output torque Tout(t) on the circular spline,
//! the swing arm's cyclic inertial load of the paper (Eq. 7) or a constant, and the constant
//! input torque Tin on the cam.

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use super::{ExcitationState, Parts, PhaseBlock, Phases, Slot, Source, StateBlock};
use crate::lines::{Line, LineSpectrum, Origin};

/// What loads the output (docs/model.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadKind {
    /// `Tout(t) = T cos(2π fc t)`: the swing arm's cyclic inertial load (paper Eq. 7).
    Cyclic,
    /// `Tout(t) = T`.
    Constant,
    /// `Tout(t) = 0`.
    None,
}

/// The output torque Tout(t), N·m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputLoad {
    /// Shape of the load.
    pub kind: LoadKind,
    /// Amplitude T, N·m.
    pub torque: f64,
    /// Output frequency fc, Hz.
    pub output_hz: f64,
}

impl OutputLoad {
    /// Tout when the angle `2π fc t` has cosine `cos_output`, N·m.
    #[inline(always)]
    pub fn at_angle(&self, cos_output: f64) -> f64 {
        match self.kind {
            LoadKind::Cyclic => self.torque * cos_output,
            LoadKind::Constant => self.torque,
            LoadKind::None => 0.0,
        }
    }
}

impl Source for OutputLoad {
    fn name(&self) -> &'static str {
        "output torque Tout(t)"
    }

    fn slots(&self) -> &'static [Slot] {
        &[Slot::OutputTorque]
    }

    #[inline]
    fn add_at(&self, phases: &Phases, _: Parts, state: &mut ExcitationState) {
        state.output_torque += self.at_angle(phases.output.0);
    }

    fn add_on(&self, phases: &PhaseBlock, _: Parts, block: &mut StateBlock) {
        let n = block.len;
        for (out, &c) in block.output_torque[..n]
            .iter_mut()
            .zip(&phases.output_cos[..n])
        {
            *out += self.at_angle(c);
        }
    }

    fn lines(&self, slot: Slot, _: f64) -> Option<LineSpectrum> {
        if slot != Slot::OutputTorque {
            return None;
        }
        Some(match self.kind {
            LoadKind::Cyclic if self.torque != 0.0 => {
                let c = Complex::new(0.5 * self.torque, 0.0);
                LineSpectrum::new(vec![
                    Line {
                        hz: self.output_hz,
                        amplitude: c,
                        origin: Origin::new(0, 1),
                    },
                    Line {
                        hz: -self.output_hz,
                        amplitude: c,
                        origin: Origin::new(0, -1),
                    },
                ])
            }
            LoadKind::Constant => LineSpectrum::constant(self.torque),
            _ => LineSpectrum::default(),
        })
    }

    fn mean(&self, slot: Slot) -> f64 {
        match (slot, self.kind) {
            (Slot::OutputTorque, LoadKind::Constant) => self.torque,
            _ => 0.0,
        }
    }

    fn highest_hz(&self, slot: Slot) -> f64 {
        match (slot, self.kind) {
            (Slot::OutputTorque, LoadKind::Cyclic) if self.torque != 0.0 => self.output_hz,
            _ => 0.0,
        }
    }
}

/// The constant input torque Tin on the cam, N·m (docs/model.md §5: the paper gives none; it only
/// shifts θw statically).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputTorque {
    /// Tin, N·m.
    pub torque: f64,
}

impl Source for InputTorque {
    fn name(&self) -> &'static str {
        "input torque Tin"
    }

    fn slots(&self) -> &'static [Slot] {
        &[Slot::InputTorque]
    }

    #[inline]
    fn add_at(&self, _: &Phases, _: Parts, state: &mut ExcitationState) {
        state.input_torque += self.torque;
    }

    fn add_on(&self, _: &PhaseBlock, _: Parts, block: &mut StateBlock) {
        let n = block.len;
        for out in &mut block.input_torque[..n] {
            *out += self.torque;
        }
    }

    fn lines(&self, slot: Slot, _: f64) -> Option<LineSpectrum> {
        (slot == Slot::InputTorque).then(|| LineSpectrum::constant(self.torque))
    }

    fn mean(&self, slot: Slot) -> f64 {
        if slot == Slot::InputTorque {
            self.torque
        } else {
            0.0
        }
    }

    fn highest_hz(&self, _: Slot) -> f64 {
        0.0
    }
}
