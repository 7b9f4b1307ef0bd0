//! Contact mechanics (paper Sec. 3, docs/model.md §2-§3): the tooth meshing force model and the
//! thin-wall bearing roller model, from which the model's equivalent stiffnesses come.
//!
//! Both are pure functions of their geometry: [`mesh::mesh_model`] gives kfc, αfc, rfc of a
//! [`mesh::MeshGeometry`], and [`rollers::RollerSet::fit_piecewise`] the Eq. 16 series of kwfx,
//! kwfy, kwfτ (exactly, piecewise between the rollers' switching angles). [`crate::Model::new`]
//! resolves a config's `mesh.source = "derived"` and `rollers.source = "model"` through them.

pub mod mesh;
pub mod rollers;

use crate::series::StiffnessSeries;

/// Relative size below which a fitted amplitude is the round-off of an exact zero: the exact
/// (piecewise) fit of evenly spaced rollers leaves orders that the model does not hold at about
/// 1e-16 of the mean (docs/model.md §3: ripple only at orders k with Nr dividing k ± 2).
pub const ROUNDOFF: f64 = 1e-12;

/// `series` with amplitudes below [`ROUNDOFF`] of its mean set to exactly 0 (and their phases),
/// so the simulator skips them.
pub fn without_roundoff(mut series: StiffnessSeries) -> StiffnessSeries {
    let floor = ROUNDOFF * series.mean.abs();
    for (a, p) in series.even_orders.iter_mut().zip(series.phases.iter_mut()) {
        if a.abs() < floor {
            (*a, *p) = (0.0, 0.0);
        }
    }
    series
}
