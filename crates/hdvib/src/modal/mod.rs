//! Modal analysis of the time-averaged model (docs/model.md §5): natural frequencies, damping ratios,
//! mode shapes and frequency response functions.
//!
//! The equations of motion of docs/model.md §5 have time-periodic coefficients (kfc(t), the rotating
//! mesh direction `u(ψ)`, the roller stiffness series). Averaged over the period of the steady
//! response (docs/model.md §1) they give the linear time-invariant system
//!
//! `q̈ + C̄ q̇ + Ā q = M⁻¹ f`,
//!
//! in the vibratory coordinates `q = [xw, yw, θw, xf, yf, θf, xc, yc, θc]` ([`Dof::ALL`] order),
//! with `Ā = ⟨M⁻¹K(t)⟩` (1/s²) and `C̄ = ⟨M⁻¹C(t)⟩` (1/s) taken from the simulator's own equations
//! ([`AveragedSystem`]): exactly the accelerations the simulator integrates, linearised by
//! construction, averaged. [`LinearModel`] holds them with the diagonal masses and inertias `M`;
//! [`LinearModel::modes`] solves its quadratic eigenproblem, and [`LinearModel::receptance`] and
//! [`LinearModel::frf`] give `H(ω) = (Ā − ω²I + jωC̄)⁻¹ M⁻¹`.
//!
//! Two properties of the averaged drive model matter for reading the results:
//!
//! - Translation and torsion decouple exactly (Eq. 30): every mode is translational or torsional.
//! - `Ā` is not symmetric: the mesh damping's rotation term `−2 ωn cfc [−(xf − xc) sin ψ + (yf −
//!   yc) cos ψ]` of `Ḋ−` averages to a skew-symmetric (circulatory) stiffness `±ωn cfc` between x
//!   and y. It splits the x-y pairs of equal frequency into forward and backward whirl modes
//!   (circular shapes with half the energy in x and half in y, see [`Whirl`]), and it breaks the
//!   reciprocity `H = Hᵀ` (which holds for `mesh.damping = 0`).
//!
//! [`LinearModel::dynamic_stiffness_over_mass`] is `H0(ω)⁻¹ = Ā − ω²I + jωC̄`, the operator a
//! harmonic-balance solver of the periodic model needs about the same mean.
//!
//! ```
//! use hdvib::{Dof, Model, Preset, Quantity};
//! let model = Model::new(&Preset::Exp1.config()).unwrap().linear_model().unwrap();
//! let modes = model.modes();
//! assert_eq!(modes.len(), 9);
//! assert_eq!(modes[0].dominant, "tw"); // the cam's torsion, 1527 Hz, ζ = 0.41
//! assert!((modes[0].natural_hz - 1527.0).abs() < 0.5);
//! // Acceleration of yf per newton at yf, at the flexspline's x-y modes: about 330 (m/s²)/N.
//! let yf = Dof::Yf.index();
//! let h = model.frf(yf, yf, Quantity::Acceleration, &[modes[5].damped_hz]);
//! assert!(h[0].norm() > 100.0);
//! ```

mod averaged;
mod frf;
mod modes;

pub use averaged::AveragedSystem;

pub use modes::{Mode, ModeKind, Whirl, COUPLING_ROUNDOFF, DEGENERATE, SHIFT};
/// The complex numbers of the FRFs and mode shapes (nalgebra's re-export of `num_complex`).
pub use nalgebra::Complex;

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::dof::{Axis, Dof};
use crate::dynamics::{Torsional, Translational};
use crate::model::Model;

/// One degree of freedom of a [`LinearModel`]: its name, the body it belongs to and its direction.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct DofInfo {
    /// Short name, e.g. `yc` (the drive's are [`Dof::NAMES`]).
    pub name: String,
    /// The body, e.g. `circular spline`.
    pub body: String,
    /// Its direction.
    pub direction: Axis,
}

impl DofInfo {
    /// A degree of freedom named `name` of `body` in `direction`.
    pub fn new(name: &str, body: &str, direction: Axis) -> Self {
        DofInfo {
            name: name.to_string(),
            body: body.to_string(),
            direction,
        }
    }

    /// The nine DoFs of the drive model in [`Dof::ALL`] order: cam (EC, `w`), flexspline (EFS,
    /// `f`) and circular spline (CS, `c`), each in x, y and torsion.
    pub fn drive() -> Vec<DofInfo> {
        Dof::ALL
            .iter()
            .map(|d| DofInfo::new(d.name(), d.part().name(), d.axis()))
            .collect()
    }

    /// True for x and y (a mass in kg), false for torsion (an inertia in kg·m²).
    pub fn is_translational(&self) -> bool {
        self.direction != Axis::Torsion
    }

    /// Human description, e.g. `circular spline, y` or `cam, torsion`.
    pub fn description(&self) -> String {
        format!("{}, {}", self.body, self.direction.name())
    }
}

/// A [`LinearModel`] that cannot be built from the given matrices.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LinearModelError {
    /// The masses, matrices and DoF list disagree in size.
    #[error("{what} has size {found}, but there are {dofs} degrees of freedom")]
    Dimensions {
        /// Which argument.
        what: &'static str,
        /// Its size, e.g. `9x9`.
        found: String,
        /// Number of DoFs (the length of the DoF list).
        dofs: usize,
    },
    /// A mass or inertia that is not a finite positive number.
    #[error("mass of DoF {dof} = {value}: must be a finite number > 0 (kg, or kg·m² for torsion)")]
    Mass {
        /// The DoF's name.
        dof: String,
        /// The value given.
        value: f64,
    },
    /// A matrix entry that is not finite.
    #[error("{what}[{row}, {column}] = {value}: must be a finite number")]
    NonFinite {
        /// Which matrix.
        what: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        column: usize,
        /// The value.
        value: f64,
    },
    /// Two DoFs with the same name.
    #[error("DoF name {0:?} is used twice")]
    DuplicateName(String),
    /// A model without degrees of freedom.
    #[error("a linear model needs at least one degree of freedom")]
    Empty,
}

/// The time-averaged linear model `q̈ + C̄ q̇ + Ā q = M⁻¹ f` (docs/model.md §5, averaged over the
/// response period): what [`LinearModel::modes`] and the frequency response functions analyse.
///
/// For the drive ([`Model::linear_model`]) the DoFs are the nine of [`Dof::ALL`] in that order,
/// `f` is the vector of external forces (N) and torques (N·m) on them, and the matrices are block
/// separate: translation `[xw, yw, xf, yf, xc, yc]` and torsion `[θw, θf, θc]` never couple.
///
/// Serialised (serde) as `{dofs, masses, stiffness_over_mass, damping_over_mass}`, the matrices as
/// lists of rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LinearModelData", into = "LinearModelData")]
pub struct LinearModel {
    dofs: Vec<DofInfo>,
    masses: Vec<f64>,
    stiffness_over_mass: DMatrix<f64>,
    damping_over_mass: DMatrix<f64>,
}

/// The serialised form of a [`LinearModel`].
#[derive(Debug, Clone, Serialize, Deserialize)]
struct LinearModelData {
    dofs: Vec<DofInfo>,
    masses: Vec<f64>,
    stiffness_over_mass: Vec<Vec<f64>>,
    damping_over_mass: Vec<Vec<f64>>,
}

fn rows_of(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn matrix_of(
    what: &'static str,
    rows: &[Vec<f64>],
    n: usize,
) -> Result<DMatrix<f64>, LinearModelError> {
    let columns = rows.first().map_or(0, Vec::len);
    if rows.len() != n || rows.iter().any(|r| r.len() != columns) {
        return Err(LinearModelError::Dimensions {
            what,
            found: format!("{}x{}", rows.len(), columns),
            dofs: n,
        });
    }
    Ok(DMatrix::from_fn(rows.len(), columns, |i, j| rows[i][j]))
}

impl From<LinearModel> for LinearModelData {
    fn from(m: LinearModel) -> Self {
        LinearModelData {
            stiffness_over_mass: rows_of(&m.stiffness_over_mass),
            damping_over_mass: rows_of(&m.damping_over_mass),
            dofs: m.dofs,
            masses: m.masses,
        }
    }
}

impl TryFrom<LinearModelData> for LinearModel {
    type Error = LinearModelError;
    fn try_from(d: LinearModelData) -> Result<Self, Self::Error> {
        let n = d.dofs.len();
        let a = matrix_of("stiffness_over_mass", &d.stiffness_over_mass, n)?;
        let c = matrix_of("damping_over_mass", &d.damping_over_mass, n)?;
        LinearModel::new(d.masses, a, c, d.dofs)
    }
}

impl LinearModel {
    /// A model from its matrices: `masses` (kg for x and y, kg·m² for torsion; the diagonal of
    /// `M`), the mass-normalised stiffness `Ā = M⁻¹K` (1/s²) and damping `C̄ = M⁻¹C` (1/s), one row
    /// and column per entry of `dofs`. Neither matrix need be symmetric.
    ///
    /// Fails if the sizes disagree, a mass is not finite and positive, a matrix entry is not
    /// finite, two DoFs share a name, or there is no DoF.
    pub fn new(
        masses: Vec<f64>,
        stiffness_over_mass: DMatrix<f64>,
        damping_over_mass: DMatrix<f64>,
        dofs: Vec<DofInfo>,
    ) -> Result<LinearModel, LinearModelError> {
        let n = dofs.len();
        if n == 0 {
            return Err(LinearModelError::Empty);
        }
        if masses.len() != n {
            return Err(LinearModelError::Dimensions {
                what: "masses",
                found: masses.len().to_string(),
                dofs: n,
            });
        }
        for (what, m) in [
            ("stiffness_over_mass", &stiffness_over_mass),
            ("damping_over_mass", &damping_over_mass),
        ] {
            if m.shape() != (n, n) {
                return Err(LinearModelError::Dimensions {
                    what,
                    found: format!("{}x{}", m.nrows(), m.ncols()),
                    dofs: n,
                });
            }
            for i in 0..n {
                for j in 0..n {
                    if !m[(i, j)].is_finite() {
                        return Err(LinearModelError::NonFinite {
                            what,
                            row: i,
                            column: j,
                            value: m[(i, j)],
                        });
                    }
                }
            }
        }
        for (d, &m) in dofs.iter().zip(&masses) {
            if !(m.is_finite() && m > 0.0) {
                return Err(LinearModelError::Mass {
                    dof: d.name.clone(),
                    value: m,
                });
            }
        }
        for (i, d) in dofs.iter().enumerate() {
            if dofs[..i].iter().any(|e| e.name == d.name) {
                return Err(LinearModelError::DuplicateName(d.name.clone()));
            }
        }
        Ok(LinearModel {
            dofs,
            masses,
            stiffness_over_mass,
            damping_over_mass,
        })
    }

    /// The degrees of freedom, in matrix order.
    pub fn dofs(&self) -> &[DofInfo] {
        &self.dofs
    }

    /// Number of degrees of freedom (9 for the drive).
    pub fn dof_count(&self) -> usize {
        self.dofs.len()
    }

    /// Index of the DoF named `name` (e.g. `yf`), if there is one.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dofs.iter().position(|d| d.name == name)
    }

    /// The diagonal of the mass matrix `M`: kg for x and y, kg·m² for torsion.
    pub fn masses(&self) -> &[f64] {
        &self.masses
    }

    /// The mass matrix `M` (diagonal): kg, kg·m².
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&self.masses))
    }

    /// The mass-normalised stiffness `Ā = ⟨M⁻¹K(t)⟩`, 1/s²: row `i` holds the acceleration of DoF
    /// `i` per unit displacement of each DoF, negated. Not symmetric in general (see the module
    /// docs).
    pub fn stiffness_over_mass(&self) -> &DMatrix<f64> {
        &self.stiffness_over_mass
    }

    /// The mass-normalised damping `C̄ = ⟨M⁻¹C(t)⟩`, 1/s (the acceleration per unit velocity,
    /// negated).
    pub fn damping_over_mass(&self) -> &DMatrix<f64> {
        &self.damping_over_mass
    }

    /// The stiffness `K = M Ā`: N/m, N/rad, N·m/m, N·m/rad by row and column kind.
    pub fn stiffness(&self) -> DMatrix<f64> {
        self.mass_matrix() * &self.stiffness_over_mass
    }

    /// The damping `C = M C̄`: N·s/m, N·m·s/rad, ...
    pub fn damping(&self) -> DMatrix<f64> {
        self.mass_matrix() * &self.damping_over_mass
    }

    /// Undamped natural frequencies `sqrt(|eig Ā|) / 2π`, Hz, ascending: what the simulator
    /// reports ([`AveragedSystem::natural_angular_frequencies`]), one per DoF (empty if the
    /// eigenvalues do not converge).
    pub fn undamped_natural_frequencies_hz(&self) -> Vec<f64> {
        let mut w: Vec<f64> = averaged::eigenvalues(&self.stiffness_over_mass)
            .map(|e| {
                e.iter()
                    .map(|l| l.norm().sqrt() / std::f64::consts::TAU)
                    .collect()
            })
            .unwrap_or_default();
        w.sort_by(f64::total_cmp);
        w
    }

    /// The natural frequencies `|λ| / 2π` of the damped modes ([`LinearModel::modes`]), Hz,
    /// ascending.
    pub fn natural_frequencies_hz(&self) -> Vec<f64> {
        self.modes().iter().map(|m| m.natural_hz).collect()
    }
}

impl Model {
    /// The time-averaged linear model of this model: its [`Translational`] and [`Torsional`]
    /// systems averaged over the response period with [`AveragedSystem::of`] (the trapezoidal
    /// rule with the simulator's number of points, exact for these trigonometric polynomials),
    /// embedded in the nine DoFs of [`Dof::ALL`], with the model's masses and inertias.
    ///
    /// Fails where [`LinearModel::new`] refuses the averages (a non-finite entry, which a model
    /// from [`Model::unvalidated`] or an extreme parameter can give).
    pub fn linear_model(&self) -> Result<LinearModel, LinearModelError> {
        let period = self.kinematics().response_period;
        let points = self.averaging_points();
        let drive = self.drive();
        let translational = AveragedSystem::of(&Translational(drive), period, points);
        let torsional = AveragedSystem::of(&Torsional(drive), period, points);
        let mut a = DMatrix::zeros(9, 9);
        let mut c = DMatrix::zeros(9, 9);
        for (avg, dofs) in [
            (&translational, &Dof::TRANSLATIONAL[..]),
            (&torsional, &Dof::TORSIONAL[..]),
        ] {
            for (r, i) in dofs.iter().enumerate() {
                for (s, j) in dofs.iter().enumerate() {
                    a[(i.index(), j.index())] = avg.stiffness_over_mass[(r, s)];
                    c[(i.index(), j.index())] = avg.damping_over_mass[(r, s)];
                }
            }
        }
        LinearModel::new(self.masses().to_vec(), a, c, DofInfo::drive())
    }

    /// The modes of [`Model::linear_model`], by increasing natural frequency.
    pub fn modes(&self) -> Result<Vec<Mode>, LinearModelError> {
        Ok(self.linear_model()?.modes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parameters::Preset;

    #[test]
    fn the_drive_model_is_block_separate_with_the_configs_masses() {
        let m = Model::new(&Preset::Exp1.config())
            .unwrap()
            .linear_model()
            .unwrap();
        assert_eq!(m.dof_count(), 9);
        assert_eq!(m.masses()[7], 0.735);
        assert_eq!(m.masses()[2], 6.695e-4);
        for i in Dof::TRANSLATIONAL.map(Dof::index) {
            for j in Dof::TORSIONAL.map(Dof::index) {
                assert_eq!(m.stiffness_over_mass()[(i, j)], 0.0);
                assert_eq!(m.damping_over_mass()[(j, i)], 0.0);
            }
        }
        // The circulatory x-y term of the mesh damping: Ā[xf, yf] = ωn cfc / mf = −Ā[yf, xf]
        // (the revolution average of the rotation term of Ḋ−).
        let wn = std::f64::consts::TAU * 50.0;
        let expected = wn * 0.1 / 0.416;
        assert!(
            (m.stiffness_over_mass()[(3, 4)] - expected).abs() < 1e-9 * expected.abs(),
            "{} vs {expected}",
            m.stiffness_over_mass()[(3, 4)]
        );
        assert!((m.stiffness_over_mass()[(4, 3)] + expected).abs() < 1e-9 * expected.abs());
        assert_eq!(m.dof_index("yc"), Some(7));
        assert_eq!(m.dofs()[7].description(), "circular spline, y");
        assert_eq!(m.dofs()[2].description(), "cam, torsion");
    }

    #[test]
    fn serde_round_trip_and_bad_matrices() {
        let m = Model::new(&Preset::Exp1.config())
            .unwrap()
            .linear_model()
            .unwrap();
        let text = serde_json::to_string(&m).unwrap();
        let back: LinearModel = serde_json::from_str(&text).unwrap();
        assert_eq!(back.dofs(), m.dofs());
        assert_eq!(back.masses(), m.masses());
        // serde_json reads floats back to within an ulp or so.
        let close = |a: &DMatrix<f64>, b: &DMatrix<f64>| (a - b).amax() <= 1e-15 * b.amax();
        assert!(close(back.stiffness_over_mass(), m.stiffness_over_mass()));
        assert!(close(back.damping_over_mass(), m.damping_over_mass()));
        let e = LinearModel::new(
            vec![1.0, 0.0],
            DMatrix::zeros(2, 2),
            DMatrix::zeros(2, 2),
            vec![
                DofInfo::new("a", "A", Axis::X),
                DofInfo::new("b", "B", Axis::X),
            ],
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "mass of DoF b = 0: must be a finite number > 0 (kg, or kg·m² for torsion)"
        );
        let e = LinearModel::new(
            vec![1.0],
            DMatrix::zeros(2, 2),
            DMatrix::zeros(1, 1),
            vec![DofInfo::new("a", "A", Axis::X)],
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "stiffness_over_mass has size 2x2, but there are 1 degrees of freedom"
        );
        let e = LinearModel::new(
            vec![1.0],
            DMatrix::from_element(1, 1, f64::NAN),
            DMatrix::zeros(1, 1),
            vec![DofInfo::new("a", "A", Axis::X)],
        )
        .unwrap_err();
        assert!(e.to_string().starts_with("stiffness_over_mass[0, 0] = NaN"));
    }
}
