//! The modal analysis of exp1 (Fig. 22a): the time-averaged model's modes beside the rig's
//! measured resonance.

use super::summary::{ModalSummary, ModeRow};
use super::{ModalFigures, ReproduceError};
use crate::dof::{Dof, Quantity};
use crate::modal::ModeKind;
use crate::model::Model;
use crate::paper;

/// The modal table of exp1's time-averaged model and its FRF against the rig's resonance; with
/// the model, its modes and the FRF curve for the figures.
pub(super) fn modal_summary(exp1: &Model) -> Result<(ModalSummary, ModalFigures), ReproduceError> {
    let model = exp1
        .linear_model()
        .map_err(|e| ReproduceError::step("modes", "exp1", &e))?;
    let model_modes = model.modes();
    let modes: Vec<ModeRow> = model_modes
        .iter()
        .map(|m| ModeRow {
            natural_hz: m.natural_hz,
            damping_ratio: m.damping_ratio,
            dominant: format!("{} ({})", m.dominant, m.description),
            share: m.energy_share[m.dominant_index],
        })
        .collect();
    let rig = paper::RIG_RESONANCE_HZ;
    let nearest = modes
        .iter()
        .map(|m| m.natural_hz)
        .min_by(|a, b| (a - rig).abs().total_cmp(&(b - rig).abs()))
        .unwrap_or(f64::NAN);
    let yf = Dof::Yf.index();
    let gain = model.receptance(rig)[(yf, yf)].norm() / model.receptance(0.0)[(yf, yf)].norm();
    let lowest_translational = model_modes
        .iter()
        .filter(|m| m.kind == ModeKind::Translational)
        .map(|m| m.natural_hz)
        .fold(f64::INFINITY, f64::min);
    // The FRF below 12 kHz, to draw with the rig's resonance marked.
    let grid: Vec<f64> = (0..=12_000).map(f64::from).collect();
    let frf: Vec<f64> = model
        .frf(yf, yf, Quantity::Acceleration, &grid)
        .iter()
        .map(|h| h.norm())
        .collect();
    let statement = format!(
        "No mode of the model lands near the rig's {rig:.0} Hz resonance (Fig. 22): the nearest is at \
         {nearest:.0} Hz, and the lowest translational mode (the accelerometer's) is at \
         {lowest_translational:.0} Hz. At {rig:.0} Hz the model's yf receptance is only {gain:.3} times \
         its static value, so the model cannot reproduce the swelling of the sidebands near 1000 Hz \
         that the paper measures (Fig. 21); that resonance belongs to the rig (housing, mounting), \
         which the 9-DoF model does not contain."
    );
    let summary = ModalSummary {
        modes,
        rig_resonance_hz: rig,
        nearest_mode_hz: nearest,
        receptance_gain_at_rig_resonance: gain,
        statement,
    };
    let figures = ModalFigures {
        linear: model,
        modes: model_modes,
        frf_hz: grid,
        frf,
    };
    Ok((summary, figures))
}
