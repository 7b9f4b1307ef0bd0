//! Every parameter of the model as typed, serde-able structs (docs/model.md §2-§5, §7), the built-in
//! presets of the paper's drive and experiments, and the validation of values.
//!
//! The documentation of each key as it appears in a TOML config (meaning, unit, default, source) is
//! kept in one table, [`crate::config::KEY_DOCS`], which `hdvib config show` prints as comments; the
//! field docs here give meaning and unit.

mod measurement;
mod preset;
mod speed;
mod validate;

pub use crate::excitation::{Move, MoveShape};
pub use crate::faults::{Fault, Orbit};
pub use measurement::{Housing, Sensor, MAX_ANTIALIAS_ORDER};
pub use preset::{Preset, TABLE2_INSTALLATION_ERROR};
pub use speed::{Speed, SPEED_FORMS};

use serde::{Deserialize, Serialize};

use crate::contact::mesh::MeshGeometry;
use crate::contact::rollers::{perimeter_preserving_radius, RollerForm, RollerSet};
use crate::error::ConfigError;
pub use crate::excitation::LoadKind;
pub use crate::kinematics::FixedPart;
use crate::kinematics::Kinematics;
pub use crate::series::StiffnessSeries;

/// A complete model and simulation configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Gear geometry and tooth counts.
    pub drive: Drive,
    /// Speed and loads.
    pub operation: Operation,
    /// Equivalent cam (EC: cam + bearing inner ring), index `w`.
    pub cam: Body,
    /// Equivalent flexspline (EFS: flexspline + bearing outer ring), index `f`.
    pub flexspline: Body,
    /// Circular spline (CS), index `c`.
    pub circular_spline: Body,
    /// Equivalent meshing spring between EFS and CS (docs/model.md §2).
    pub mesh: Mesh,
    /// Equivalent roller springs between EC and EFS (docs/model.md §3).
    pub rollers: Rollers,
    /// Installation (eccentricity) errors of EFS and CS (docs/model.md §4).
    pub installation_error: InstallationError,
    /// Time integration and sampling.
    pub simulation: Simulation,
    /// The housing transfer path of the channel `sensor.acc` (docs/model.md §14).
    #[serde(default)]
    pub housing: Housing,
    /// The sensor and its acquisition, of the channel `sensor.acc` (docs/model.md §14).
    #[serde(default)]
    pub sensor: Sensor,
    /// Local faults (docs/model.md §13), none by default: the `[[faults]]` list.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<Fault>,
}

/// Gear geometry (paper Sec. 5.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Teeth on the flexspline, `nf` (200).
    pub flexspline_teeth: u32,
    /// Teeth on the circular spline, `nc` (202).
    pub circular_spline_teeth: u32,
    /// Which part is held fixed ("flexspline").
    pub fixed: FixedPart,
    /// Pitch circle diameter of the circular spline `dg`, m (0.0647).
    pub pitch_diameter: f64,
    /// Semi-major axis `a` of the deformed flexspline, m (0.031).
    pub major_semi_axis: f64,
    /// Semi-minor axis `b` of the deformed flexspline, m (0.0285).
    pub minor_semi_axis: f64,
}

/// Operating point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Operation {
    /// Input (wave generator) speed, rpm (3000); with a varying `speed`, not used: the profile's
    /// largest |rpm| is the nominal speed then.
    pub input_speed_rpm: f64,
    /// How the speed varies over time ("constant": `input_speed_rpm` throughout).
    #[serde(default)]
    pub speed: Speed,
    /// Shape of the output torque ("cyclic").
    pub load: LoadKind,
    /// Amplitude `T` of the output torque, N·m (80).
    pub load_torque: f64,
    /// Constant input torque `Tin` on the cam, N·m (0; the paper gives none).
    pub input_torque: f64,
    /// Inertia of the load on the output, kg·m² (0): with a varying speed `Tout` gains the
    /// inertial torque `−J_out α_out` (docs/model.md §1.1).
    #[serde(default)]
    pub output_inertia: f64,
    /// A torque added to `Tout` over time, `[[t_s, N·m], ...]` from t = 0, linear between points
    /// and held after the last (empty: none).
    #[serde(default)]
    pub load_table: Vec<[f64; 2]>,
}

/// A rigid body on its spring-damper support to the housing (paper Tables 1, 3, 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Mass, kg.
    pub mass: f64,
    /// Polar moment of inertia, kg·m².
    pub inertia: f64,
    /// Support stiffness `[kx, ky, kτ]`: N/m, N/m, N·m/rad.
    pub support_stiffness: [f64; 3],
    /// Support damping `[cx, cy, cτ]`: N·s/m, N·s/m, N·m·s/rad.
    pub support_damping: [f64; 3],
}

/// Where the mesh parameters come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshSource {
    /// The paper's printed kfc, αfc, rfc (Sec. 5.1).
    Given,
    /// kfc, αfc, rfc from the meshing force model (Eq. 1-6) of the geometry below and the load.
    Derived,
}

/// How `mesh.damping` is read (docs/model.md §2: the paper's "0.1" is ambiguous).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshDampingModel {
    /// `mesh.damping` is the coefficient `cfc` in N·s/m.
    Coefficient,
    /// `mesh.damping` is a damping ratio ζ: `cfc = 2 ζ sqrt(k̄fc me)`, `k̄fc` the mean of kfc(t),
    /// `me = mf mc / (mf + mc)`.
    Ratio,
}

/// The equivalent meshing spring (docs/model.md §2, paper Eq. 6-8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mesh {
    /// Source of kfc, αfc, rfc ("given").
    pub source: MeshSource,
    /// Reference mesh stiffness `kfc`, N/m (241 890).
    pub stiffness: f64,
    /// Angle `αfc` of the equivalent spring in the rotating frame, rad (0.025).
    pub angle: f64,
    /// Moment arm `rfc` of the equivalent spring, m (0.0603).
    pub radius: f64,
    /// Mesh damping, N·s/m or a ratio, see `damping_model` (0.1).
    pub damping: f64,
    /// How `damping` is read ("coefficient").
    pub damping_model: MeshDampingModel,
    /// kfc(t) relative to `stiffness`: `[mean, order 1 of fc, order 2, ...]`
    /// (`[0.5, 0.25, 0.125, 0.0625, 0.03125]`, paper Sec. 5.1 as printed).
    pub series: Vec<f64>,
    /// Phases ψm of orders 1.. of `series`, rad (zeros).
    pub series_phase: Vec<f64>,
    /// Derived source: centre φ1 of a meshing zone, lagging OY', rad (10°, assumed).
    pub zone_centre: f64,
    /// Derived source: half-width φ2 of a meshing zone, rad (25°, assumed).
    pub zone_half_width: f64,
    /// Derived source: tooth width bR, m (0.008, assumed).
    pub tooth_width: f64,
    /// Derived source: pressure angle α, rad (20°, assumed).
    pub pressure_angle: f64,
    /// Derived source: reference deflection δfc of the equivalent spring (Eq. 6), m (0.001).
    pub reference_deflection: f64,
}

/// Where the roller stiffness series come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RollerSource {
    /// The Eq. 16 series typed into the config (`x`, `y`, `tau`).
    Series,
    /// The series fitted to the roller contact model (Eq. 9-16) of the roller data below.
    Model,
}

/// The roller springs between EC and EFS (docs/model.md §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rollers {
    /// Source of the stiffness series ("model": fitted to the roller model; or "series").
    pub source: RollerSource,
    /// Effective radius `rwf` of the roller forces, m (0.048).
    pub effective_radius: f64,
    /// Roller damping `[cwfx, cwfy, cwfτ]`, N·s/m; the torsional one acts at `rwf`
    /// (torque damping `rwf² cwfτ`) ([50, 50, 0.5], assumed).
    pub damping: [f64; 3],
    /// kwfx(t), N/m.
    pub x: StiffnessSeries,
    /// kwfy(t), N/m.
    pub y: StiffnessSeries,
    /// kwfτ(t), N/m (acts at `rwf`: torsional stiffness `rwf² kwfτ`).
    pub tau: StiffnessSeries,
    /// Model source: number of rollers Nr (21, assumed).
    pub count: u32,
    /// Model source: absolute angle θ0 of the first roller, rad (0, assumed).
    pub first_angle: f64,
    /// Model source: contact stiffness kf of one roller, N/m (1e7, assumed).
    pub contact_stiffness: f64,
    /// Model source: friction coefficient μ (0.001, assumed).
    pub friction: f64,
    /// Model source: undeformed EFS radius R, m (absent: the perimeter-preserving radius).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub undeformed_radius: Option<f64>,
    /// Model source: composition of the roller forces ("stiffness"; or "literal", Eq. 11-15).
    pub form: RollerForm,
    /// Model source: even orders of fn kept in the fitted series (7).
    pub orders: u32,
    /// The rollers' orbit with the cage (bearing geometry): absent by default; a bearing fault
    /// needs it (docs/model.md §13.3). It sets the cage and defect frequencies; the healthy
    /// stiffness series stay as they are.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orbit: Option<Orbit>,
}

/// Installation errors along the meshing direction (docs/model.md §4, paper Table 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstallationError {
    /// `Ef0..EfN`: Fourier amplitudes of the EFS eccentricity, orders 0..N of fn, m.
    pub flexspline: Vec<f64>,
    /// Phases ϕf1..ϕfN of orders 1..N, rad.
    pub flexspline_phase: Vec<f64>,
    /// `Ec0..EcN`: amplitudes of the CS eccentricity, orders 0..N of (fn − fc), m.
    pub circular_spline: Vec<f64>,
    /// Phases ϕc1..ϕcN, rad.
    pub circular_spline_phase: Vec<f64>,
    /// Extra lag δ of meshing zone 2 behind zone 1 beyond π, rad (0: centrosymmetric).
    pub asymmetry: f64,
    /// The EFS error from its eccentricity `[e (m), θ0 (rad)]` (paper Eq. 18), in place of
    /// `flexspline` and `flexspline_phase`; absent by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flexspline_eccentricity: Option<[f64; 2]>,
    /// The CS error from its eccentricity `[e (m), θ0 (rad)]`, in place of `circular_spline`
    /// and `circular_spline_phase`; absent by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub circular_spline_eccentricity: Option<[f64; 2]>,
}

impl InstallationError {
    /// The Fourier amplitudes and phases of an eccentricity `[e, θ0]` (paper Eq. 18 with `f`
    /// the identity, docs/model.md §4.1): `e sin(φ − θ0) = e cos(φ − θ0 − π/2)`, so order 1 has
    /// amplitude `e` and phase `−θ0 − π/2`, and the mean is 0.
    pub fn from_eccentricity([e, theta0]: [f64; 2]) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0, e], vec![-theta0 - std::f64::consts::FRAC_PI_2])
    }
}

/// Time integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Classical fixed-step Runge-Kutta 4 with `substeps` steps per output sample.
    Rk4,
    /// Adaptive Dormand-Prince 5(4) with error control (`rtol`, `atol`) and dense output.
    Dopri5,
    /// Adams–Bashforth–Moulton 6 in PECE mode with `abm6_substeps` fixed steps per sample.
    Abm6,
    /// Exponential Adams–Bashforth–Moulton 6 (PECE) about each subsystem's averaged linear
    /// part, with `eabm6_substeps` fixed steps per sample.
    Eabm6,
}

/// Initial state of the integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Initial {
    /// All displacements and velocities zero.
    Zero,
    /// Static equilibrium of the time-averaged system, velocities zero.
    Static,
}

/// Sampling and integration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// Output sample rate, Hz (51 200: the paper's accelerometer).
    pub sample_rate: f64,
    /// Record length in periods of the steady response (10).
    pub periods: u32,
    /// Time integrated and discarded before the first output sample, s (0.5; see `KEY_DOCS`).
    pub settle: f64,
    /// Record length, s; overrides `periods` when present (absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// Integration method ("eabm6"; "rk4" is the paper's).
    pub method: Method,
    /// RK4 steps per output sample (12: the fewest that keep every translational channel of exp1
    /// within 1e-6 of its peak against a converged run; see docs/accuracy.md).
    pub substeps: u32,
    /// ABM6 steps per output sample; 0 = the fewest that keep each subsystem's fastest mode
    /// stable (0).
    #[serde(default)]
    pub abm6_substeps: u32,
    /// Exponential ABM6 steps per output sample; 0 = the fewest that do not grow on each
    /// integrated subsystem frozen over a period (0).
    #[serde(default)]
    pub eabm6_substeps: u32,
    /// Relative tolerance of the adaptive method (1e-9).
    pub rtol: f64,
    /// Absolute tolerance of the adaptive method, in state units (m, m/s, rad, rad/s) (1e-15).
    pub atol: f64,
    /// Initial state ("zero").
    pub initial: Initial,
    /// Threads for the two decoupled subsystems: 0 = two when channels of both are wanted and
    /// the machine has two cores, 1 = one thread (0). Results are identical either way.
    pub threads: u32,
    /// Integrate the settling and one repeat unit of the steady response (the fewest whole
    /// response periods on whole samples), then repeat it over the record, instead of
    /// integrating the whole record (false). Refused when the response is not periodic to
    /// `periodicity_tolerance` after the settling (docs/model.md §9).
    #[serde(default)]
    pub repeat_period: bool,
    /// Largest periodicity defect `repeat_period` accepts: for every displacement and velocity
    /// of the subsystems integrated, |x(t0 + unit) − x(t0)| / max |x| over the unit (1e-9).
    #[serde(default = "default_periodicity_tolerance")]
    pub periodicity_tolerance: f64,
    /// Pulses per revolution of the wave generator of the `tacho` channel (1).
    #[serde(default = "one")]
    pub tacho_ppr: u32,
}

fn one() -> u32 {
    1
}

/// The default of [`Simulation::periodicity_tolerance`].
pub fn default_periodicity_tolerance() -> f64 {
    1e-9
}

impl Config {
    /// The drive's kinematics at the configured speed.
    pub fn kinematics(&self) -> Kinematics {
        Kinematics::new(
            self.drive.flexspline_teeth,
            self.drive.circular_spline_teeth,
            self.drive.fixed,
            Kinematics::rpm_to_hz(self.operation.input_speed_rpm),
        )
    }

    /// Checks every value of the physical model's sections (every section but `[simulation]`)
    /// for physical possibility and consistency; the first problem found is returned as a
    /// [`ConfigError::Invalid`] naming the key, the value and what is valid.
    ///
    /// [`crate::config::validate`] checks the `[simulation]` section too; what depends on the
    /// model as well (a sample rate that cannot resolve its highest excitation line, a record of
    /// fewer than two samples, an unstable RK4 step) is checked when a simulation is planned
    /// ([`crate::Model::plan`]).
    pub fn validate_model(&self) -> Result<(), ConfigError> {
        validate::model(self)?;
        measurement::validate(&self.housing, &self.sensor)
    }

    /// The meshing geometry of the `[mesh]` and `[drive]` sections and the load torque: the
    /// input of the meshing force model (docs/model.md §2), used by `mesh.source = "derived"`.
    pub fn mesh_geometry(&self) -> MeshGeometry {
        MeshGeometry {
            torque: self.operation.load_torque,
            zone_centre: self.mesh.zone_centre,
            zone_half_width: self.mesh.zone_half_width,
            tooth_width: self.mesh.tooth_width,
            pitch_diameter: self.drive.pitch_diameter,
            pressure_angle: self.mesh.pressure_angle,
            semi_major: self.drive.major_semi_axis,
            semi_minor: self.drive.minor_semi_axis,
            flexspline_teeth: self.drive.flexspline_teeth,
            reference_deflection: self.mesh.reference_deflection,
        }
    }

    /// The roller set of the `[rollers]` and `[drive]` sections: the input of the roller
    /// contact model (docs/model.md §3), used by `rollers.source = "model"`. An absent
    /// `rollers.undeformed_radius` is the perimeter-preserving radius of the ellipse.
    pub fn roller_set(&self) -> RollerSet {
        let (a, b) = (self.drive.major_semi_axis, self.drive.minor_semi_axis);
        RollerSet {
            semi_major: a,
            semi_minor: b,
            count: self.rollers.count as usize,
            first_angle: self.rollers.first_angle,
            contact_stiffness: self.rollers.contact_stiffness,
            friction: self.rollers.friction,
            undeformed_radius: self
                .rollers
                .undeformed_radius
                .unwrap_or_else(|| perimeter_preserving_radius(a, b)),
            effective_radius: self.rollers.effective_radius,
        }
    }
}
