//! The model as one object: [`Model::new`] validates a config's physical sections, resolves its
//! contact models once (the derived mesh values, the roller fit), builds the excitation and the
//! equations of motion once, and keeps the resolved parameters.
//!
//! A `Model` is a valid model: every analysis takes one, with its own options as a separate
//! value. [`Model::simulate`] and [`Model::plan`] ([`crate::simulate`], with
//! [`crate::simulate::SimOptions`]), [`Model::linear_model`] and [`Model::modes`]
//! ([`crate::modal`]), [`Model::theory`], [`Model::steady_state`] and
//! [`Model::first_order_lines`] ([`crate::theory`]).
//!
//! The config's `[simulation]` section is not part of the model: it holds the record and solver
//! settings a user writes in the same file, which `SimOptions::from(&config.simulation)`
//! turns into options.

mod resolve;
mod stiffness;

pub use resolve::{fit_rollers, resolve, Resolution, ResolvedMesh, ResolvedRollers};
pub use stiffness::{stiffness_report, StiffnessError, StiffnessReport};

use std::sync::Arc;

use crate::dof::Part;
use crate::dynamics::{Couplings, DriveModel};
use crate::error::ConfigError;
use crate::excitation::{
    Eccentricity, Excitation, InputTorque, MeshStiffness, OutputLoad, RollerStiffness, Slot, Source,
};
use crate::faults;
use crate::kinematics::Kinematics;
use crate::parameters::{Config, FixedPart, MeshDampingModel};

/// A validated, resolved and built model of a harmonic drive (see the module docs).
///
/// ```
/// use hdvib::{Model, Preset};
/// let mut config = Preset::Exp1.config();
/// config.mesh.stiffness = 2.5e5;
/// let model = Model::new(&config).unwrap();
/// // The roller series fitted to the roller model (rollers.source = "model"), once.
/// let kwfy = &model.resolved().rollers.y;
/// assert!((kwfy.mean - 5.0043e7).abs() < 1e3);
/// assert_eq!(model.kinematics().input_hz, 50.0);
/// ```
#[derive(Debug, Clone)]
pub struct Model {
    config: Config,
    resolved: Config,
    kinematics: Kinematics,
    drive: DriveModel,
    measurement: crate::sensor::MeasurementChain,
}

impl Model {
    /// The model of `config`: checks its physical sections (every section but `[simulation]`,
    /// see [`Config::validate_model`]), resolves the contact models ([`resolve`]) and builds the
    /// excitation (for either fixed part, docs/model.md §5.9, and a varying speed, §1.1) and the
    /// equations of motion.
    ///
    /// Errors name the key, the value and what would be valid.
    pub fn new(config: &Config) -> Result<Model, ConfigError> {
        config.validate_model()?;
        Model::unvalidated(config)
    }

    /// As [`Model::new`] without the value checks, so that limits the checks refuse (a zero
    /// mesh or roller stiffness, uncoupled bodies) can still be studied, e.g. with
    /// [`Model::linear_model`]. The contact models are still resolved (and can fail); a
    /// simulation of such a model may blow up.
    pub fn unvalidated(config: &Config) -> Result<Model, ConfigError> {
        // A varying speed: the model is stated at its largest |rpm| (the nominal speed) and
        // follows the profile's angle (docs/model.md §1.1); one speed throughout is constant.
        let profile = config.operation.speed.profile()?;
        let mut nominal = config.clone();
        if let Some(rpm) = config.operation.speed.constant_rpm() {
            nominal.operation.input_speed_rpm = rpm;
        }
        if let Some(p) = &profile {
            let rpm = p.max_abs_speed() * 60.0 / std::f64::consts::TAU;
            if rpm.is_nan() || rpm <= 0.0 {
                return Err(ConfigError::invalid(
                    "operation.speed",
                    "a profile at rest",
                    "the wave generator must turn at some time",
                ));
            }
            nominal.operation.input_speed_rpm = rpm;
        }
        let resolved = resolve(&nominal)?;
        let kinematics = resolved.kinematics();
        let mut drive = drive_model(&resolved, &kinematics)?;
        if !config.operation.load_table.is_empty() {
            let points: Vec<(f64, f64)> = config
                .operation
                .load_table
                .iter()
                .map(|p| (p[0], p[1]))
                .collect();
            let table = crate::excitation::TimeTable::new(&points)
                .map_err(|e| ConfigError::invalid("operation.load_table", "[[t, N·m], ...]", e))?;
            drive.excitation = drive.excitation.with_load_table(table);
        }
        if let Some(p) = profile {
            drive.excitation = drive
                .excitation
                .with_speed_profile(p)
                .with_output_inertia(config.operation.output_inertia);
        }
        Ok(Model {
            config: config.clone(),
            measurement: crate::sensor::MeasurementChain::new(&resolved),
            resolved,
            kinematics,
            drive,
        })
    }

    /// The measurement chain of the channel `sensor.acc` (`[housing]`, `[sensor]` and the
    /// bodies' supports; docs/model.md §14).
    pub fn measurement(&self) -> &crate::sensor::MeasurementChain {
        &self.measurement
    }

    /// The config as given.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The config as the model uses it: the derived mesh values and the fitted roller series in
    /// place of what their sources replace ([`resolve`]).
    pub fn resolved(&self) -> &Config {
        &self.resolved
    }

    /// What the contact models resolved to, as a run manifest records it.
    pub fn resolution(&self) -> Resolution {
        let (c, r) = (&self.config, &self.resolved);
        Resolution {
            mesh: ResolvedMesh {
                source: c.mesh.source,
                stiffness: r.mesh.stiffness,
                angle: r.mesh.angle,
                radius: r.mesh.radius,
            },
            rollers: ResolvedRollers {
                source: c.rollers.source,
                x: r.rollers.x.clone(),
                y: r.rollers.y.clone(),
                tau: r.rollers.tau.clone(),
            },
        }
    }

    /// Whether the drive has a fault of severity above 0 (`[[faults]]`, docs/model.md §13).
    pub fn has_faults(&self) -> bool {
        self.resolved.faults.iter().any(|f| !f.is_null())
    }

    /// The characteristic frequencies of its faults (docs/model.md §13.5).
    pub fn fault_frequencies(&self) -> Vec<crate::faults::FaultFrequency> {
        let r = &self.resolved.rollers;
        crate::faults::fault_frequencies(
            &self.resolved.faults,
            r.orbit.as_ref(),
            r.count,
            &self.kinematics,
        )
    }

    /// The drive's kinematics: fn, fc, the meshing frequency, the response period.
    pub fn kinematics(&self) -> &Kinematics {
        &self.kinematics
    }

    /// The excitations.
    pub fn excitation(&self) -> &Excitation {
        &self.drive.excitation
    }

    /// The equations of motion.
    pub fn drive(&self) -> &DriveModel {
        &self.drive
    }

    /// The diagonal of the mass matrix in [`crate::dof::Dof::ALL`] order: kg for x and y,
    /// kg·m² for torsion.
    pub fn masses(&self) -> [f64; 9] {
        let c = &self.resolved;
        let bodies = [&c.cam, &c.flexspline, &c.circular_spline];
        std::array::from_fn(|i| {
            let b = bodies[i / 3];
            if i % 3 == 2 {
                b.inertia
            } else {
                b.mass
            }
        })
    }

    /// Points for averaging the model over a response period: enough for the trapezoidal rule to
    /// integrate its highest product of excitation orders exactly (the configured orders, zero
    /// ones included, plus the mesh projection's 2 fn and fc). The simulator, the modal model and
    /// the harmonic balance all use it, so their averaged matrices are the same to the bit.
    pub(crate) fn averaging_points(&self) -> usize {
        let k = &self.kinematics;
        let f_high = configured_highest_hz(&self.resolved) + 2.0 * k.input_hz + k.output_hz;
        ((4.0 * f_high * k.response_period).ceil() as usize).saturating_add(64)
    }
}

/// The highest first-order excitation line that the configured orders could hold, Hz (zero
/// orders included): the installation errors projected on the mesh direction (± fn) and
/// modulated by kfc(t), or the roller orders. [`Excitation::highest_line_hz`] is what the model
/// does hold.
fn configured_highest_hz(c: &Config) -> f64 {
    let k = c.kinematics();
    let (f_in, f_out) = (k.input_hz, k.output_hz);
    let orders = |v: &Vec<f64>| v.len().saturating_sub(1) as f64;
    let e = &c.installation_error;
    let eccentric = (orders(&e.flexspline) * f_in).max(orders(&e.circular_spline) * (f_in - f_out));
    let mesh_mod = (c.mesh.series.len().saturating_sub(1)) as f64 * f_out;
    let roller = [&c.rollers.x, &c.rollers.y, &c.rollers.tau]
        .iter()
        .map(|s| 2.0 * s.even_orders.len() as f64 * f_in)
        .fold(0.0, f64::max);
    (eccentric + f_in + mesh_mod).max(roller)
}

/// The sources of excitation of a resolved config, in the order they add up: the one place a
/// new source is registered.
fn sources(c: &Config, k: &Kinematics) -> Result<Vec<Arc<dyn Source>>, ConfigError> {
    // The output's signed frequency: +fc (flexspline fixed) or −fo (circular spline fixed,
    // docs/model.md §5.9).
    let (fin, fout) = (k.input_hz, k.signed_output_hz());
    let flexspline_fixed = c.drive.fixed == FixedPart::Flexspline;
    let (m, r, e, o) = (&c.mesh, &c.rollers, &c.installation_error, &c.operation);
    let healthy: Vec<Arc<dyn Source>> = vec![
        Arc::new(MeshStiffness::new(
            m.stiffness,
            &m.series,
            &m.series_phase,
            fout,
        )),
        Arc::new(if flexspline_fixed {
            Eccentricity::flexspline(&e.flexspline, &e.flexspline_phase, e.asymmetry, fin)
        } else {
            Eccentricity::turning(
                Part::Flexspline,
                &e.flexspline,
                &e.flexspline_phase,
                e.asymmetry,
                fin,
                fout,
            )
        }),
        Arc::new(if flexspline_fixed {
            Eccentricity::circular_spline(
                &e.circular_spline,
                &e.circular_spline_phase,
                e.asymmetry,
                fin,
                fout,
            )
        } else {
            Eccentricity::fixed(
                Part::CircularSpline,
                &e.circular_spline,
                &e.circular_spline_phase,
                e.asymmetry,
                fin,
            )
        }),
        Arc::new(RollerStiffness::new(&r.x, &r.y, &r.tau, fin)),
        Arc::new(OutputLoad {
            kind: o.load,
            torque: o.load_torque,
            output_hz: fout,
        }),
        Arc::new(InputTorque {
            torque: o.input_torque,
        }),
    ];
    Ok(healthy.into_iter().chain(fault_sources(c, k)?).collect())
}

/// The zone pattern of a defect at `position` (rad on its part): the zones of `c` weigh it by
/// their load distribution (Eq. 1, a cosine over the zone of half-width φ2) as a von Mises window
/// of the same width at half height, `2φ2/3`. A zone too narrow for its window's orders is an
/// error ([`faults::validate_zones`] refuses it first; [`Model::unvalidated`] meets it here).
fn zone_pattern(c: &Config, position: f64) -> Result<faults::ZonePattern, ConfigError> {
    let window = faults::window::Window::of_half_width(2.0 * c.mesh.zone_half_width / 3.0);
    faults::ZonePattern::new(position, c.mesh.zone_centre, window).ok_or_else(|| {
        ConfigError::invalid(
            "mesh.zone_half_width",
            c.mesh.zone_half_width,
            format!(
                "a zone whose window (half-width 2 phi2/3) needs at most {} Fourier orders",
                faults::window::MAX_ORDERS
            ),
        )
    })
}

/// The mean of kfc(t), N/m: what a zone's stiffness loss is a fraction of.
fn mean_mesh_stiffness(c: &Config) -> f64 {
    c.mesh.stiffness * c.mesh.series.first().copied().unwrap_or(1.0)
}

/// The sources of the faults of a resolved, validated config, in list order; faults of
/// severity 0 register none. A fault that an unvalidated config cannot build (a window too
/// narrow, a bearing fault without an orbit) is an error naming its key.
fn fault_sources(c: &Config, k: &Kinematics) -> Result<Vec<Arc<dyn Source>>, ConfigError> {
    let mut out: Vec<Arc<dyn Source>> = Vec::new();
    let fin = k.input_hz;
    let (flexspline_hz, _) = faults::part_speeds(k);
    for (index, fault) in c.faults.iter().enumerate().filter(|(_, f)| !f.is_null()) {
        let key = |k: &str| format!("faults[{index}].{k}");
        match fault {
            faults::Fault::Tooth(t) => {
                let pattern = zone_pattern(c, t.position)?;
                if let Some(d) = faults::ToothDefect::new(
                    faults::motion(t.part.part(), k),
                    &pattern,
                    mean_mesh_stiffness(c),
                    t.stiffness_loss,
                    t.chip_depth,
                    fin,
                ) {
                    out.push(Arc::new(d));
                }
            }
            faults::Fault::Crack(cr) => {
                let pattern = zone_pattern(c, cr.position)?;
                let share = (cr.arc / (2.0 * c.mesh.zone_half_width)).min(1.0);
                let mesh = faults::ToothDefect::new(
                    faults::motion(Part::Flexspline, k),
                    &pattern,
                    mean_mesh_stiffness(c),
                    cr.stiffness_loss * share,
                    0.0,
                    fin,
                )
                .ok_or_else(|| {
                    ConfigError::invalid(
                        &key("arc"),
                        cr.arc,
                        "an arc whose share of the zone is above 0 (see Fault::validate)",
                    )
                })?;
                let roller_window = faults::window::Window::of_half_width(cr.arc / 2.0);
                if roller_window.orders() > faults::window::MAX_ORDERS {
                    return Err(ConfigError::invalid(
                        &key("arc"),
                        cr.arc,
                        "a wider arc (see Fault::validate)",
                    ));
                }
                let cage = c
                    .rollers
                    .orbit
                    .map(|o| o.frequencies(c.rollers.count, fin, flexspline_hz).cage_hz);
                out.push(Arc::new(faults::FlexsplineCrack::new(
                    mesh,
                    c.roller_set(),
                    cr.position,
                    cr.arc / 2.0,
                    cr.stiffness_loss,
                    cage,
                    flexspline_hz,
                    fin,
                )));
            }
            faults::Fault::Bearing(b) => {
                let orbit = c.rollers.orbit.ok_or_else(|| {
                    ConfigError::invalid(
                        &key("kind"),
                        "bearing",
                        "a bearing defect needs the rollers' orbit (rollers.orbit)",
                    )
                })?;
                // (of depth above 0, it is None only for a window too narrow)
                let defect = faults::BearingDefect::new(
                    c.roller_set(),
                    &orbit,
                    b.location,
                    b.position,
                    b.width,
                    b.depth,
                    b.contact,
                    fin,
                    flexspline_hz,
                )
                .ok_or_else(|| {
                    ConfigError::invalid(
                        &key("width"),
                        b.width,
                        "a wider defect (see Fault::validate)",
                    )
                })?;
                out.push(Arc::new(defect));
            }
        }
    }
    Ok(out)
}

/// The equations of motion of a resolved config.
fn drive_model(c: &Config, k: &Kinematics) -> Result<DriveModel, ConfigError> {
    let excitation = Excitation::new(
        k.input_hz,
        k.signed_output_hz(),
        c.mesh.angle,
        sources(c, k)?,
    );
    let m = &c.mesh;
    let mesh_damping = match m.damping_model {
        MeshDampingModel::Coefficient => m.damping,
        MeshDampingModel::Ratio => {
            let (mf, mc) = (c.flexspline.mass, c.circular_spline.mass);
            let reduced = mf * mc / (mf + mc);
            2.0 * m.damping * (excitation.mean(Slot::MeshStiffness) * reduced).sqrt()
        }
    };
    Ok(DriveModel::new(
        excitation,
        [&c.cam, &c.flexspline, &c.circular_spline],
        c.drive.fixed,
        Couplings {
            mesh_damping,
            mesh_radius: m.radius,
            roller_radius: c.rollers.effective_radius,
            roller_damping: c.rollers.damping,
        },
    ))
}
