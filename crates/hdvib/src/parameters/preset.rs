//! The built-in presets: the paper's drive (Sec. 5.1, Tables 1-4; docs/model.md §7) under the
//! conditions of the experiments (Table 5; docs/model.md §8).

use serde::Serialize;

use super::*;
use crate::contact::rollers::RollerForm;
use crate::error::ConfigError;
use crate::series::StiffnessSeries;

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
/// pattern's 1.250e-6 and 7.813e-8 (docs/model.md §4).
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
    /// The paper's drive (Sec. 5.1, Tables 1-4; docs/model.md §7) at Exp. 1 conditions.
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
                speed: super::Speed::Constant,
                load: LoadKind::Cyclic,
                load_torque: 80.0,
                input_torque: 0.0,
                output_inertia: 0.0,
                load_table: Vec::new(),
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
                form: RollerForm::Stiffness,
                orders: 7,
                orbit: None,
            },
            installation_error: InstallationError {
                flexspline: TABLE2_INSTALLATION_ERROR.to_vec(),
                flexspline_phase: vec![0.0; 10],
                circular_spline: TABLE2_INSTALLATION_ERROR.to_vec(),
                circular_spline_phase: vec![0.0; 10],
                asymmetry: 0.0,
                flexspline_eccentricity: None,
                circular_spline_eccentricity: None,
            },
            simulation: Simulation {
                sample_rate: 51_200.0,
                periods: 10,
                settle: 0.5,
                duration: None,
                method: Method::Eabm6,
                substeps: 12,
                abm6_substeps: 0,
                eabm6_substeps: 0,
                rtol: 1e-9,
                atol: 1e-15,
                initial: Initial::Zero,
                threads: 0,
                repeat_period: false,
                periodicity_tolerance: super::default_periodicity_tolerance(),
                tacho_ppr: 1,
            },
            housing: Housing::default(),
            sensor: Sensor::default(),
            faults: Vec::new(),
        }
    }
}
