//! The contact models of a config on their own (docs/model.md §2-§3): the meshing force model's
//! equivalent spring and per-tooth forces, and the roller model's Eq. 16 series in both forms.

use crate::contact::mesh::{mesh_model, MeshError, MeshGeometry, MeshModel};
use crate::contact::rollers::{RollerFit, RollerForm, RollerSet, DEFAULT_SAMPLES};
use crate::error::ConfigError;
use crate::parameters::Config;

use super::fit_rollers;

/// What `hdvib stiffness` reports: both contact models of a config, whatever sources it uses.
#[derive(Debug, Clone, PartialEq)]
pub struct StiffnessReport {
    /// The meshing geometry of the config.
    pub mesh_geometry: MeshGeometry,
    /// The meshing force model of that geometry (Eq. 1-6).
    pub mesh: MeshModel,
    /// The roller set of the config.
    pub rollers: RollerSet,
    /// Its mean deflection `Δρ̄` (Eq. 14), m.
    pub mean_deflection: f64,
    /// The exact fit of the stiffness form, truncation error over
    /// [`crate::contact::rollers::DEFAULT_SAMPLES`] points.
    pub stiffness_form: RollerFit,
    /// The exact fit of the literal form (Eq. 11-15), likewise.
    pub literal_form: RollerFit,
}

impl StiffnessReport {
    /// The fit of `form`.
    pub fn fit(&self, form: RollerForm) -> &RollerFit {
        match form {
            RollerForm::Stiffness => &self.stiffness_form,
            RollerForm::Literal => &self.literal_form,
        }
    }
}

/// Why [`stiffness_report`] failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StiffnessError {
    /// The meshing force model is undefined for the config's geometry.
    #[error("the meshing force model of the config's geometry: {0}")]
    Mesh(#[from] MeshError),
    /// The roller model cannot be fitted.
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// Both contact models of `config` (which should be valid; see [`crate::config::validate`]).
pub fn stiffness_report(config: &Config) -> Result<StiffnessReport, StiffnessError> {
    let mesh_geometry = config.mesh_geometry();
    let mesh = mesh_model(&mesh_geometry)?;
    let rollers = config.roller_set();
    Ok(StiffnessReport {
        mesh_geometry,
        mesh,
        mean_deflection: rollers.mean_deflection(),
        rollers,
        stiffness_form: fit_rollers(config, RollerForm::Stiffness, DEFAULT_SAMPLES)?,
        literal_form: fit_rollers(config, RollerForm::Literal, DEFAULT_SAMPLES)?,
    })
}
