//! The roller stiffnesses kwfx, kwfy, kwfτ between the equivalent cam and the equivalent
//! flexspline (paper Eq. 16, docs/model.md §3): the series of the even orders of fn, so their
//! fundamental is 2 fn, typed into the config or fitted to the roller contact model.

use super::{ExcitationState, Parts, PhaseBlock, Phases, Slot, Source, StateBlock};
use crate::lines::{LineSpectrum, Origin};
use crate::series::{FourierSeries, StiffnessSeries};

/// kwfx(t), kwfy(t), kwfτ(t), N/m, fundamental 2 fn.
#[derive(Debug, Clone, PartialEq)]
pub struct RollerStiffness {
    /// kwfx(t), N/m.
    pub x: FourierSeries,
    /// kwfy(t), N/m.
    pub y: FourierSeries,
    /// kwfτ(t), N/m (acts at rwf: torsional stiffness rwf² kwfτ).
    pub tau: FourierSeries,
}

impl RollerStiffness {
    /// From the Eq. 16 series of the three stiffnesses at input frequency `input_hz` (Hz).
    pub fn new(
        x: &StiffnessSeries,
        y: &StiffnessSeries,
        tau: &StiffnessSeries,
        input_hz: f64,
    ) -> Self {
        let series = |s: &StiffnessSeries| {
            FourierSeries::new(2.0 * input_hz, s.mean, &s.even_orders, &s.phases)
        };
        RollerStiffness {
            x: series(x),
            y: series(y),
            tau: series(tau),
        }
    }

    /// `[kwfx, kwfy, kwfτ]` at time `t` (s), N/m.
    pub fn at(&self, t: f64) -> [f64; 3] {
        let (s, c) = (std::f64::consts::TAU * self.x.fundamental_hz * t).sin_cos();
        [
            self.x.value_at_angle(c, s),
            self.y.value_at_angle(c, s),
            self.tau.value_at_angle(c, s),
        ]
    }

    /// The series of `slot`, if it is one of the three.
    fn series(&self, slot: Slot) -> Option<&FourierSeries> {
        match slot {
            Slot::RollerX => Some(&self.x),
            Slot::RollerY => Some(&self.y),
            Slot::RollerTau => Some(&self.tau),
            _ => None,
        }
    }
}

impl Source for RollerStiffness {
    fn name(&self) -> &'static str {
        "roller stiffness kwf(t)"
    }

    fn slots(&self) -> &'static [Slot] {
        &[Slot::RollerX, Slot::RollerY, Slot::RollerTau]
    }

    #[inline]
    fn add_at(&self, phases: &Phases, _: Parts, state: &mut ExcitationState) {
        let (c2, s2) = phases.double_input;
        let k = &mut state.roller_stiffness;
        k[0] += self.x.value_at_angle(c2, s2);
        k[1] += self.y.value_at_angle(c2, s2);
        k[2] += self.tau.value_at_angle(c2, s2);
    }

    fn add_on(&self, phases: &PhaseBlock, _: Parts, block: &mut StateBlock) {
        let n = block.len;
        for (series, values) in [&self.x, &self.y, &self.tau]
            .into_iter()
            .zip(&mut block.roller_stiffness)
        {
            series.add_values_on(
                &phases.double_cos[..n],
                &phases.double_sin[..n],
                &mut values[..n],
            );
        }
    }

    fn lines(&self, slot: Slot, _: f64) -> Option<LineSpectrum> {
        self.series(slot)
            .map(|s| LineSpectrum::from_series(s, Origin::new(2, 0)))
    }

    fn mean(&self, slot: Slot) -> f64 {
        self.series(slot).map_or(0.0, |s| s.mean)
    }

    fn highest_hz(&self, slot: Slot) -> f64 {
        self.series(slot).map_or(0.0, FourierSeries::max_frequency)
    }
}
