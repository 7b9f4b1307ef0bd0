//! A local tooth defect on the flexspline or the circular spline (docs/model.md §13.2): a root
//! crack that takes `stiffness_loss` of a meshing zone's mean stiffness while the tooth is at the
//! zone's centre, and a chipped tooth whose missing material is a profile error `−chip_depth`
//! there, both weighed by the zone window of the tooth's distance from the zone's centre.
//!
//! With `θ` the wave's angle relative to the defective part and `β` the tooth's angle from the
//! zone centre at `θ = 0`, zone 1 feels `g1(θ) = w(β − θ)` and zone 2, half a turn on,
//! `g2(θ) = g1(θ + π)`. The zones' stiffnesses become `k1,2 = kfc − L k̄ g1,2` (k̄ the mean of
//! kfc): their mean changes by `−L k̄ (g1 + g2)/2` (even orders of θ), and their half-difference
//! `(k1 − k2)/2 = −L k̄ (g1 − g2)/2` (odd orders) couples translation and torsion. The chip is an
//! error `−h g1,2` in the zones: an installation error of the part with the series of `g1`.

use std::f64::consts::FRAC_PI_2;

use super::window::Window;
use crate::dof::Part;
use crate::excitation::{
    Eccentricity, ExcitationState, Parts, PhaseBlock, Phases, Slot, Source, StateBlock,
};
use crate::lines::{LineSpectrum, Origin};
use crate::series::FourierSeries;

/// Where the defective part sits in the drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartMotion {
    /// The defective part.
    pub part: Part,
    /// Whether it turns (with the output): then the wave's angle relative to it is `θn − θout`,
    /// else `θn`.
    pub turns: bool,
    /// The wave's frequency relative to it, Hz: `fn − f` (f its signed speed, 0 if fixed).
    pub relative_hz: f64,
}

/// The zone pattern of a defect at angle `position` (rad, on its part, from OX at t = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct ZonePattern {
    /// Fourier cosine coefficients of the zone window `w` (see [`Window::coefficients`]).
    pub coefficients: Vec<f64>,
    /// `β`: the defect's angle from zone 1's centre when the relative wave angle is 0, rad.
    pub beta: f64,
}

impl ZonePattern {
    /// The pattern of a defect at `position` (rad) for zones centred `zone_centre` (rad) from
    /// OY' (docs/model.md §2) with window `window`; `None` if the window is too narrow.
    pub fn new(position: f64, zone_centre: f64, window: Window) -> Option<Self> {
        Some(ZonePattern {
            coefficients: window.coefficients()?,
            beta: position - FRAC_PI_2 + zone_centre,
        })
    }

    /// `scale · g1` as amplitudes `[c0, c1, …]·scale` and phases `[−β, −2β, …]` of orders of θ,
    /// keeping the orders `keep(n)` (n ≥ 1).
    fn series(&self, scale: f64, keep: impl Fn(usize) -> bool) -> (f64, Vec<f64>, Vec<f64>) {
        let amplitudes = self
            .coefficients
            .iter()
            .enumerate()
            .skip(1)
            .map(|(n, c)| if keep(n) { scale * c } else { 0.0 })
            .collect();
        let phases = (1..self.coefficients.len())
            .map(|n| -(n as f64) * self.beta)
            .collect();
        (scale * self.coefficients[0], amplitudes, phases)
    }
}

/// A tooth defect as a source of excitation (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ToothDefect {
    motion: PartMotion,
    /// `(k1 + k2)/2 − kfc`, N/m (None: no stiffness loss).
    mean_change: Option<FourierSeries>,
    /// `(k1 − k2)/2`, N/m.
    difference: Option<FourierSeries>,
    /// The chip's profile error in both zones, m (None: no chip).
    chip: Option<Eccentricity>,
    slots: &'static [Slot],
}

impl ToothDefect {
    /// The defect with zone pattern `pattern` on the part moving as `motion`, losing
    /// `stiffness_loss` (fraction) of the mean zone stiffness `mean_stiffness` (N/m) and with a
    /// chip of depth `chip_depth` (m). `None` if both are 0 (the healthy drive, exactly).
    pub fn new(
        motion: PartMotion,
        pattern: &ZonePattern,
        mean_stiffness: f64,
        stiffness_loss: f64,
        chip_depth: f64,
        input_hz: f64,
    ) -> Option<Self> {
        let f = motion.relative_hz;
        let stiffness = (stiffness_loss != 0.0).then(|| {
            let scale = -stiffness_loss * mean_stiffness;
            let (mean, even, phases) = pattern.series(scale, |n| n % 2 == 0);
            let (_, odd, _) = pattern.series(scale, |n| n % 2 == 1);
            (
                FourierSeries::new(f, mean, &even, &phases),
                FourierSeries::new(f, 0.0, &odd, &phases),
            )
        });
        let chip = (chip_depth != 0.0).then(|| {
            let (mean, orders, phases) = pattern.series(-chip_depth, |_| true);
            let mut amplitudes = vec![mean];
            amplitudes.extend(orders);
            if motion.turns {
                Eccentricity::turning(
                    motion.part,
                    &amplitudes,
                    &phases,
                    0.0,
                    input_hz,
                    input_hz - f,
                )
            } else {
                Eccentricity::fixed(motion.part, &amplitudes, &phases, 0.0, input_hz)
            }
        });
        let slots: &'static [Slot] = match (stiffness.is_some(), chip.is_some()) {
            (true, true) => &[
                Slot::MeshStiffness,
                Slot::MeshStiffnessDifference,
                Slot::ErrorDifference,
                Slot::ErrorSum,
            ],
            (true, false) => &[Slot::MeshStiffness, Slot::MeshStiffnessDifference],
            (false, true) => &[Slot::ErrorDifference, Slot::ErrorSum],
            (false, false) => return None,
        };
        let (mean_change, difference) = stiffness.unzip();
        Some(ToothDefect {
            motion,
            mean_change,
            difference,
            chip,
            slots,
        })
    }

    #[inline(always)]
    fn angle(&self, phases: &Phases) -> (f64, f64) {
        if self.motion.turns {
            phases.relative
        } else {
            phases.input
        }
    }

    fn angle_block<'a>(&self, phases: &'a PhaseBlock) -> (&'a [f64], &'a [f64]) {
        let n = phases.len;
        if self.motion.turns {
            (&phases.relative_cos[..n], &phases.relative_sin[..n])
        } else {
            (&phases.input_cos[..n], &phases.input_sin[..n])
        }
    }

    fn origin(&self) -> Origin {
        if self.motion.turns {
            Origin::new(1, -1)
        } else {
            Origin::new(1, 0)
        }
    }

    fn stiffness_series(&self, slot: Slot) -> Option<&FourierSeries> {
        match slot {
            Slot::MeshStiffness => self.mean_change.as_ref(),
            Slot::MeshStiffnessDifference => self.difference.as_ref(),
            _ => None,
        }
    }
}

impl Source for ToothDefect {
    fn name(&self) -> &'static str {
        match self.motion.part {
            Part::CircularSpline => "circular spline tooth defect",
            _ => "flexspline tooth defect",
        }
    }

    fn slots(&self) -> &'static [Slot] {
        self.slots
    }

    #[inline]
    fn add_at(&self, phases: &Phases, parts: Parts, state: &mut ExcitationState) {
        let (c, s) = self.angle(phases);
        if let (Some(m), Some(d)) = (&self.mean_change, &self.difference) {
            state.mesh_stiffness += m.value_at_angle(c, s);
            state.mesh_stiffness_difference += d.value_at_angle(c, s);
        }
        if let Some(chip) = &self.chip {
            chip.add_at(phases, parts, state);
        }
    }

    fn add_on(&self, phases: &PhaseBlock, parts: Parts, block: &mut StateBlock) {
        let n = block.len;
        let (c, s) = self.angle_block(phases);
        if let (Some(m), Some(d)) = (&self.mean_change, &self.difference) {
            m.add_values_on(c, s, &mut block.mesh_stiffness[..n]);
            d.add_values_on(c, s, &mut block.mesh_stiffness_difference[..n]);
        }
        if let Some(chip) = &self.chip {
            chip.add_on(phases, parts, block);
        }
    }

    fn lines(&self, slot: Slot, tolerance_hz: f64) -> Option<LineSpectrum> {
        if let Some(series) = self.stiffness_series(slot) {
            return Some(LineSpectrum::from_series(series, self.origin()));
        }
        self.chip.as_ref()?.lines(slot, tolerance_hz)
    }

    fn mean(&self, slot: Slot) -> f64 {
        if let Some(series) = self.stiffness_series(slot) {
            return series.mean;
        }
        self.chip.as_ref().map_or(0.0, |c| c.mean(slot))
    }

    fn highest_hz(&self, slot: Slot) -> f64 {
        if let Some(series) = self.stiffness_series(slot) {
            return series.max_frequency();
        }
        self.chip.as_ref().map_or(0.0, |c| c.highest_hz(slot))
    }
}
