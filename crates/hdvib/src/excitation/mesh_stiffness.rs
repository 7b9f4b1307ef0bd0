//! The mesh stiffness kfc(t) = kfc · (s0 + Σm sm cos(2π m fc t + ψm)): paper Eq. 8 with Sec. 5.1's
//! printed series (docs/model.md §2). It turns with the output, so its fundamental is fc.

use super::{ExcitationState, Parts, PhaseBlock, Phases, Slot, Source, StateBlock};
use crate::lines::{LineSpectrum, Origin};
use crate::series::FourierSeries;

/// kfc(t), N/m, fundamental fc.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshStiffness {
    /// The series in N/m, fundamental fc.
    pub series: FourierSeries,
}

impl MeshStiffness {
    /// From the reference stiffness `kfc` (N/m), the relative `series` `[s0, s1, ...]` and the
    /// phases of orders 1.. (rad), at output frequency `output_hz` (Hz).
    pub fn new(stiffness: f64, series: &[f64], phases: &[f64], output_hz: f64) -> Self {
        let amplitudes: Vec<f64> = series.iter().skip(1).map(|s| s * stiffness).collect();
        let mean = series.first().copied().unwrap_or(1.0) * stiffness;
        MeshStiffness {
            series: FourierSeries::new(output_hz, mean, &amplitudes, phases),
        }
    }

    /// kfc(t), N/m.
    pub fn at(&self, t: f64) -> f64 {
        self.series.value(t)
    }
}

impl Source for MeshStiffness {
    fn name(&self) -> &'static str {
        "mesh stiffness kfc(t)"
    }

    fn slots(&self) -> &'static [Slot] {
        &[Slot::MeshStiffness]
    }

    #[inline]
    fn add_at(&self, phases: &Phases, _: Parts, state: &mut ExcitationState) {
        let (co, so) = phases.output;
        state.mesh_stiffness += self.series.value_at_angle(co, so);
    }

    fn add_on(&self, phases: &PhaseBlock, _: Parts, block: &mut StateBlock) {
        let n = block.len;
        self.series.add_values_on(
            &phases.output_cos[..n],
            &phases.output_sin[..n],
            &mut block.mesh_stiffness[..n],
        );
    }

    fn lines(&self, slot: Slot, _: f64) -> Option<LineSpectrum> {
        (slot == Slot::MeshStiffness)
            .then(|| LineSpectrum::from_series(&self.series, Origin::new(0, 1)))
    }

    fn mean(&self, slot: Slot) -> f64 {
        if slot == Slot::MeshStiffness {
            self.series.mean
        } else {
            0.0
        }
    }

    fn highest_hz(&self, slot: Slot) -> f64 {
        if slot == Slot::MeshStiffness {
            self.series.max_frequency()
        } else {
            0.0
        }
    }
}
