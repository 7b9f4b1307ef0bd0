//! Every parameter of the model as typed, serde-able structs (MODEL.md §2-§5, §7), the built-in
//! presets of the paper's drive and experiments, and the validation of values.
//!
//! The documentation of each key as it appears in a TOML config (meaning, unit, default, source) is
//! kept in one table, [`crate::config::KEY_DOCS`], which `hdvib config show` prints as comments; the
//! field docs here give meaning and unit.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
pub use crate::kinematics::FixedPart;
use crate::kinematics::Kinematics;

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
    /// Equivalent meshing spring between EFS and CS (MODEL.md §2).
    pub mesh: Mesh,
    /// Equivalent roller springs between EC and EFS (MODEL.md §3).
    pub rollers: Rollers,
    /// Installation (eccentricity) errors of EFS and CS (MODEL.md §4).
    pub installation_error: InstallationError,
    /// Time integration and sampling.
    pub simulation: Simulation,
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

/// What loads the output (MODEL.md §5).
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

/// Operating point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Operation {
    /// Input (wave generator) speed, rpm (3000).
    pub input_speed_rpm: f64,
    /// Shape of the output torque ("cyclic").
    pub load: LoadKind,
    /// Amplitude `T` of the output torque, N·m (80).
    pub load_torque: f64,
    /// Constant input torque `Tin` on the cam, N·m (0; the paper gives none).
    pub input_torque: f64,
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

/// How `mesh.damping` is read (MODEL.md §2: the paper's "0.1" is ambiguous).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshDampingModel {
    /// `mesh.damping` is the coefficient `cfc` in N·s/m.
    Coefficient,
    /// `mesh.damping` is a damping ratio ζ: `cfc = 2 ζ sqrt(k̄fc me)`, `k̄fc` the mean of kfc(t),
    /// `me = mf mc / (mf + mc)`.
    Ratio,
}

/// The equivalent meshing spring (MODEL.md §2, paper Eq. 6-8).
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

/// One equivalent roller stiffness as the series of paper Eq. 16:
/// `k(t) = mean + Σ_j even_orders[j] cos(2π·2(j+1)·fn t + phases[j])`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StiffnessSeries {
    /// Mean `kl0`, N/m.
    pub mean: f64,
    /// Amplitudes of orders 2, 4, 6, ... of fn, N/m.
    #[serde(default)]
    pub even_orders: Vec<f64>,
    /// Phases of those orders, rad.
    #[serde(default)]
    pub phases: Vec<f64>,
}

/// The roller springs between EC and EFS (MODEL.md §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rollers {
    /// Source of the stiffness series ("series").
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
    pub form: crate::contact::rollers::RollerForm,
    /// Model source: even orders of fn kept in the fitted series (7).
    pub orders: u32,
}

/// Installation errors along the meshing direction (MODEL.md §4, paper Table 2).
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
}

/// Time integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Classical fixed-step Runge-Kutta 4 with `substeps` steps per output sample.
    Rk4,
    /// Adaptive Dormand-Prince 5(4) with error control (`rtol`, `atol`) and dense output.
    Dopri5,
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
    /// Integration method ("rk4").
    pub method: Method,
    /// RK4 steps per output sample (12: the fewest that keep every translational channel of exp1
    /// within 1e-6 of its peak against a converged run; see the README).
    pub substeps: u32,
    /// Relative tolerance of the adaptive method (1e-9).
    pub rtol: f64,
    /// Absolute tolerance of the adaptive method, in state units (m, m/s, rad, rad/s) (1e-15).
    pub atol: f64,
    /// Initial state ("zero").
    pub initial: Initial,
    /// Threads for the two decoupled subsystems: 0 = two when channels of both are wanted and
    /// the machine has two cores, 1 = one thread (0). Results are identical either way.
    pub threads: u32,
}

/// The built-in presets: the paper's drive under the conditions of Table 5.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// Exp. 1: 3000 rpm, 200/202 teeth (101:1): the Sec. 5 simulation and the default.
    Exp1,
    /// Exp. 2: 4000 rpm, 200/202 teeth.
    Exp2,
    /// Exp. 3: 3000 rpm, 51:1 (100/102 teeth assumed).
    Exp3,
    /// Exp. 4: 3000 rpm, 121:1 (240/242 teeth assumed).
    Exp4,
}

/// A preset serialises as its name (`"exp1"`).
impl Serialize for Preset {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl Preset {
    /// All presets, in order.
    pub const ALL: [Preset; 4] = [Preset::Exp1, Preset::Exp2, Preset::Exp3, Preset::Exp4];

    /// The preset's name as used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Exp1 => "exp1",
            Preset::Exp2 => "exp2",
            Preset::Exp3 => "exp3",
            Preset::Exp4 => "exp4",
        }
    }

    /// One-line description.
    pub fn description(self) -> &'static str {
        match self {
            Preset::Exp1 => "paper Sec. 5 / Table 5 Exp. 1: 3000 rpm, nf = 200, nc = 202 (101:1)",
            Preset::Exp2 => "Table 5 Exp. 2: 4000 rpm, nf = 200, nc = 202 (101:1)",
            Preset::Exp3 => "Table 5 Exp. 3: 3000 rpm, 51:1 (nf = 100, nc = 102 assumed)",
            Preset::Exp4 => "Table 5 Exp. 4: 3000 rpm, 121:1 (nf = 240, nc = 242 assumed)",
        }
    }

    /// Looks a preset up by name.
    pub fn from_name(name: &str) -> Result<Preset, ConfigError> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| ConfigError::UnknownPreset {
                name: name.to_string(),
                valid: Preset::ALL.map(Preset::name).join(", "),
            })
    }

    /// The preset's configuration.
    pub fn config(self) -> Config {
        let mut c = Config::paper_drive();
        match self {
            Preset::Exp1 => {}
            Preset::Exp2 => c.operation.input_speed_rpm = 4000.0,
            Preset::Exp3 => {
                c.drive.flexspline_teeth = 100;
                c.drive.circular_spline_teeth = 102;
            }
            Preset::Exp4 => {
                c.drive.flexspline_teeth = 240;
                c.drive.circular_spline_teeth = 242;
            }
        }
        c
    }
}

/// Table 2 of the paper (orders 0..10, m); orders 3 and 7 lost in extraction are the halving
/// pattern's 1.250e-6 and 7.813e-8 (MODEL.md §4).
pub const TABLE2_INSTALLATION_ERROR: [f64; 11] = [
    1.000e-4, 5.000e-6, 2.500e-6, 1.250e-6, 6.250e-7, 3.125e-7, 1.563e-7, 7.813e-8, 3.910e-8,
    1.950e-8, 9.800e-9,
];

impl Default for Config {
    fn default() -> Self {
        Config::paper_drive()
    }
}

impl Config {
    /// The paper's drive (Sec. 5.1, Tables 1-4; MODEL.md §7) at Exp. 1 conditions.
    pub fn paper_drive() -> Self {
        let body = |mass, inertia, k: [f64; 3], c: [f64; 3]| Body {
            mass,
            inertia,
            support_stiffness: k,
            support_damping: c,
        };
        Config {
            drive: Drive {
                flexspline_teeth: 200,
                circular_spline_teeth: 202,
                fixed: FixedPart::Flexspline,
                pitch_diameter: 0.0647,
                major_semi_axis: 0.031,
                minor_semi_axis: 0.0285,
            },
            operation: Operation {
                input_speed_rpm: 3000.0,
                load: LoadKind::Cyclic,
                load_torque: 80.0,
                input_torque: 0.0,
            },
            cam: body(
                0.601,
                6.695e-4,
                [9.971e8, 9.971e8, 6.130e4],
                [101.0, 101.0, 5.233],
            ),
            flexspline: body(
                0.416,
                9.189e-4,
                [1.000e9, 1.000e9, 1.700e7],
                [90.0, 90.0, 8.0],
            ),
            circular_spline: body(
                0.735,
                4.000e-3,
                [1.084e9, 1.084e9, 1.500e8],
                [75.0, 75.0, 0.9],
            ),
            mesh: Mesh {
                source: MeshSource::Given,
                stiffness: 241_890.0,
                angle: 0.025,
                radius: 0.0603,
                damping: 0.1,
                damping_model: MeshDampingModel::Coefficient,
                series: vec![0.5, 0.25, 0.125, 0.0625, 0.03125],
                series_phase: vec![0.0; 4],
                zone_centre: 10f64.to_radians(),
                zone_half_width: 25f64.to_radians(),
                tooth_width: 0.008,
                pressure_angle: 20f64.to_radians(),
                reference_deflection: 0.001,
            },
            rollers: Rollers {
                source: RollerSource::Model,
                effective_radius: 0.048,
                damping: [50.0, 50.0, 0.5],
                x: StiffnessSeries {
                    mean: 5.004e7,
                    even_orders: vec![2.903e7],
                    phases: vec![std::f64::consts::PI],
                },
                y: StiffnessSeries {
                    mean: 5.004e7,
                    even_orders: vec![2.903e7],
                    phases: vec![0.0],
                },
                tau: StiffnessSeries {
                    mean: 1.438e5,
                    even_orders: vec![],
                    phases: vec![],
                },
                count: 21,
                first_angle: 0.0,
                contact_stiffness: 1e7,
                friction: 0.001,
                undeformed_radius: None,
                form: crate::contact::rollers::RollerForm::Stiffness,
                orders: 7,
            },
            installation_error: InstallationError {
                flexspline: TABLE2_INSTALLATION_ERROR.to_vec(),
                flexspline_phase: vec![0.0; 10],
                circular_spline: TABLE2_INSTALLATION_ERROR.to_vec(),
                circular_spline_phase: vec![0.0; 10],
                asymmetry: 0.0,
            },
            simulation: Simulation {
                sample_rate: 51_200.0,
                periods: 10,
                settle: 0.5,
                duration: None,
                method: Method::Rk4,
                substeps: 12,
                rtol: 1e-9,
                atol: 1e-15,
                initial: Initial::Zero,
                threads: 0,
            },
        }
    }

    /// The drive's kinematics at the configured speed.
    pub fn kinematics(&self) -> Kinematics {
        Kinematics::new(
            self.drive.flexspline_teeth,
            self.drive.circular_spline_teeth,
            self.drive.fixed,
            Kinematics::rpm_to_hz(self.operation.input_speed_rpm),
        )
    }

    /// Length of the output record, s: `duration` if given, else `periods` response periods.
    pub fn record_duration(&self) -> f64 {
        self.simulation
            .duration
            .unwrap_or_else(|| self.simulation.periods as f64 * self.kinematics().response_period)
    }

    /// Checks every value for physical possibility and consistency; the first problem found is
    /// returned as a [`ConfigError::Invalid`] naming the key, the value and what is valid.
    pub fn validate(&self) -> Result<(), ConfigError> {
        crate::validate::validate(self)
    }
}
