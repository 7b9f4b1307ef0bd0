//! Local faults of the drive (docs/model.md §13), each a source of excitation in a file of its
//! own behind one config type, [`Fault`] (the `[[faults]]` list):
//!
//! - [`ToothDefect`] (`tooth.rs`): a root crack or chipped tooth on the flexspline or the
//!   circular spline: each meshing zone gets its own stiffness and error while the tooth is in it;
//! - [`FlexsplineCrack`] (`crack.rs`): a loss of the flexspline's radial stiffness over an arc,
//!   felt by the rollers and the meshing zones the wave sweeps over it;
//! - [`BearingDefect`] (`bearing.rs`): a defect on the wave generator bearing's outer race, inner
//!   race or a ball, felt by the rollers orbiting with the cage ([`Orbit`]).
//!
//! Every fault is off by default, and a fault of severity 0 (no stiffness loss, no chip, no
//! depth) registers no source, so that its run equals the healthy one to the bit. The zone window
//! and the roller contact they share are in `window.rs` and `roller_contact.rs`.
//! [`fault_frequencies`] gives each fault's characteristic frequencies for either fixed part;
//! the model registers the sources (`crate::model`).

mod bearing;
mod crack;
mod roller_contact;
mod tooth;
pub mod window;

pub use bearing::{BearingDefect, BearingFrequencies, BearingLocation, DefectContact, Orbit};
pub use crack::FlexsplineCrack;
pub use roller_contact::{ContactChange, Loss};
pub use tooth::{PartMotion, ToothDefect, ZonePattern};

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::dof::Part;
use crate::error::ConfigError;
pub use crate::features::FaultFrequency;
use crate::kinematics::Kinematics;
use window::Window;

/// The part that holds a tooth defect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ToothPart {
    /// A flexspline tooth.
    Flexspline,
    /// A circular spline tooth.
    CircularSpline,
}

impl ToothPart {
    /// The part.
    pub fn part(self) -> Part {
        match self {
            ToothPart::Flexspline => Part::Flexspline,
            ToothPart::CircularSpline => Part::CircularSpline,
        }
    }
}

/// A local tooth defect (`kind = "tooth"`): a root crack (`stiffness_loss`), a chipped tooth
/// (`chip_depth`), or both.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToothFault {
    /// The part whose tooth is defective.
    pub part: ToothPart,
    /// The tooth's angle on its part from OX at t = 0, rad (default 0).
    #[serde(default)]
    pub position: f64,
    /// Fraction of a meshing zone's mean stiffness that the zone loses while the tooth is at its
    /// centre, in [0, 1) (default 0).
    #[serde(default)]
    pub stiffness_loss: f64,
    /// Depth of a chip: material missing from the tooth's flank at the zone's centre, m (default 0).
    #[serde(default)]
    pub chip_depth: f64,
}

/// A fatigue crack of the flexspline (`kind = "crack"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrackFault {
    /// The crack's angle on the flexspline from OX at t = 0, rad (default 0).
    #[serde(default)]
    pub position: f64,
    /// Its arc: the width, at half loss, of the weakened flexspline, rad (default 0.1).
    #[serde(default = "default_arc")]
    pub arc: f64,
    /// Fraction of the flexspline's local radial stiffness lost at its centre, in [0, 1).
    pub stiffness_loss: f64,
}

fn default_arc() -> f64 {
    0.1
}

/// A defect of the wave generator bearing (`kind = "bearing"`); needs `rollers.orbit`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingFault {
    /// Where the defect is.
    pub location: BearingLocation,
    /// Its angle at t = 0, rad (default 0): see [`BearingLocation`].
    #[serde(default)]
    pub position: f64,
    /// Its width along the race (or on the ball), at half depth, m (default 1e-3).
    #[serde(default = "default_width")]
    pub width: f64,
    /// The reduction of a roller's contact deflection over its centre, m.
    pub depth: f64,
    /// The contact law of the lost deflection (default [`DefectContact::Hertz`]).
    #[serde(default)]
    pub contact: DefectContact,
}

fn default_width() -> f64 {
    1e-3
}

/// One fault of the `[[faults]]` list, tagged by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Fault {
    /// A tooth defect.
    Tooth(ToothFault),
    /// A flexspline crack.
    Crack(CrackFault),
    /// A bearing defect.
    Bearing(BearingFault),
}

/// The kinds, as the config spells them.
pub const KINDS: &str = "\"tooth\", \"crack\" or \"bearing\"";

/// Largest chip depth or bearing defect depth accepted, m: far beyond any defect, and it keeps
/// a mistyped unit (mm for m) from passing.
pub const MAX_DEPTH: f64 = 1e-3;

impl Fault {
    /// Its kind as the config spells it.
    pub fn kind(&self) -> &'static str {
        match self {
            Fault::Tooth(_) => "tooth",
            Fault::Crack(_) => "crack",
            Fault::Bearing(_) => "bearing",
        }
    }

    /// Its severity, the label of a dataset: the stiffness loss (tooth, crack; a chip alone:
    /// its depth in m) or the depth (bearing, m).
    pub fn severity(&self) -> f64 {
        match self {
            Fault::Tooth(t) if t.stiffness_loss == 0.0 => t.chip_depth,
            Fault::Tooth(t) => t.stiffness_loss,
            Fault::Crack(c) => c.stiffness_loss,
            Fault::Bearing(b) => b.depth,
        }
    }

    /// Its label in a dataset: `tooth:flexspline`, `tooth:circular_spline`, `crack`,
    /// `bearing:outer_race`, `bearing:inner_race`, `bearing:ball`.
    pub fn label(&self) -> String {
        match self {
            Fault::Tooth(t) => format!(
                "tooth:{}",
                match t.part {
                    ToothPart::Flexspline => "flexspline",
                    ToothPart::CircularSpline => "circular_spline",
                }
            ),
            Fault::Crack(_) => "crack".to_string(),
            Fault::Bearing(b) => format!(
                "bearing:{}",
                match b.location {
                    BearingLocation::OuterRace => "outer_race",
                    BearingLocation::InnerRace => "inner_race",
                    BearingLocation::Ball => "ball",
                }
            ),
        }
    }

    /// Whether it is of severity 0: then it changes nothing.
    pub fn is_null(&self) -> bool {
        match self {
            Fault::Tooth(t) => t.stiffness_loss == 0.0 && t.chip_depth == 0.0,
            Fault::Crack(c) => c.stiffness_loss == 0.0,
            Fault::Bearing(b) => b.depth == 0.0,
        }
    }

    /// Checks its values (entry `index` of the list, with the rollers' `orbit` if any); errors
    /// name `faults[index].key`, the value and the valid range.
    pub fn validate(&self, index: usize, orbit: Option<&Orbit>) -> Result<(), ConfigError> {
        let key = |k: &str| format!("faults[{index}].{k}");
        let finite = |k: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(ConfigError::invalid(&key(k), v, "a finite angle in rad"))
            }
        };
        let fraction = |k: &str, v: f64| {
            if (0.0..1.0).contains(&v) {
                Ok(())
            } else {
                Err(ConfigError::invalid(&key(k), v, "a fraction in [0, 1)"))
            }
        };
        let depth = |k: &str, v: f64| {
            if (0.0..=MAX_DEPTH).contains(&v) {
                Ok(())
            } else {
                Err(ConfigError::invalid(
                    &key(k),
                    v,
                    format!("a depth in [0, {MAX_DEPTH}] m"),
                ))
            }
        };
        // The narrowest window the model represents (docs/model.md §13.1); `scale` converts a
        // window half-width (rad) into the key's value (the arc: 2, a width: twice the circle).
        let narrow = |k: &str, v: f64, scale: f64, largest: &str, unit: &str| {
            if Window::of_half_width(v / scale).orders() > window::MAX_ORDERS {
                let least = round_up(Window::narrowest_half_width() * scale);
                Err(ConfigError::invalid(
                    &key(k),
                    v,
                    format!(
                        "must be in [{}, {} {unit}: a narrower defect's window would need more than {} Fourier orders",
                        crate::error::number(least),
                        largest,
                        window::MAX_ORDERS
                    ),
                ))
            } else {
                Ok(())
            }
        };
        match self {
            Fault::Tooth(t) => {
                finite("position", t.position)?;
                fraction("stiffness_loss", t.stiffness_loss)?;
                depth("chip_depth", t.chip_depth)?;
            }
            Fault::Crack(c) => {
                finite("position", c.position)?;
                fraction("stiffness_loss", c.stiffness_loss)?;
                if !(c.arc > 0.0 && c.arc <= PI) {
                    return Err(ConfigError::invalid(
                        &key("arc"),
                        c.arc,
                        "an arc in (0, pi] rad",
                    ));
                }
                narrow("arc", c.arc, 2.0, "pi]", "rad")?;
            }
            Fault::Bearing(b) => {
                finite("position", b.position)?;
                depth("depth", b.depth)?;
                let Some(orbit) = orbit else {
                    return Err(ConfigError::invalid(
                        &key("kind"),
                        "bearing",
                        "a bearing defect needs the rollers' orbit: set rollers.orbit = { ball_diameter, pitch_diameter, contact_angle }",
                    ));
                };
                let (d, pitch) = (orbit.ball_diameter, orbit.pitch_diameter);
                let circle = match b.location {
                    BearingLocation::OuterRace => (pitch + d) / 2.0,
                    BearingLocation::InnerRace => (pitch - d) / 2.0,
                    BearingLocation::Ball => d / 2.0,
                };
                if !(b.width > 0.0 && b.width < PI * circle) {
                    return Err(ConfigError::invalid(
                        &key("width"),
                        b.width,
                        format!(
                            "a width in (0, {:.4e}) m (half the circumference of its circle)",
                            PI * circle
                        ),
                    ));
                }
                let half_circumference = format!("{:.4e})", PI * circle);
                narrow("width", b.width, 2.0 * circle, &half_circumference, "m")?;
            }
        }
        Ok(())
    }
}

/// Checks the meshing zones that the tooth and crack faults of `faults` weigh a tooth by
/// (docs/model.md §13.2): with such a fault, `mesh.zone_half_width` φ2 must be in (0, π/2] and
/// its window (half-width `2φ2/3`) representable (at most [`window::MAX_ORDERS`] orders, so φ2
/// at least about 3.3 mrad), and `mesh.zone_centre` finite. Without one, the zones are not used
/// by any fault and nothing is checked.
pub fn validate_zones(
    faults: &[Fault],
    zone_half_width: f64,
    zone_centre: f64,
) -> Result<(), ConfigError> {
    let Some(index) = faults
        .iter()
        .position(|f| matches!(f, Fault::Tooth(_) | Fault::Crack(_)))
    else {
        return Ok(());
    };
    let fault = format!("faults[{index}]");
    let phi2 = zone_half_width;
    let representable = phi2 > 0.0
        && phi2 <= PI / 2.0
        && Window::of_half_width(2.0 * phi2 / 3.0).orders() <= window::MAX_ORDERS;
    if !representable {
        let least = round_up(1.5 * Window::narrowest_half_width());
        return Err(ConfigError::invalid(
            "mesh.zone_half_width",
            phi2,
            format!(
                "must be in [{}, pi/2] rad with a tooth or crack fault ({fault}): a narrower zone's window (half-width 2 phi2/3) would need more than {} Fourier orders",
                crate::error::number(least),
                window::MAX_ORDERS
            ),
        )
        .involving(&[&format!("{fault}.kind")]));
    }
    if !zone_centre.is_finite() {
        return Err(ConfigError::invalid(
            "mesh.zone_centre",
            zone_centre,
            format!("a finite angle in rad (a tooth or crack fault, {fault}, uses it)"),
        ));
    }
    Ok(())
}

/// `x > 0` rounded up to three significant digits, as a bound a message prints: the printed
/// value is itself inside the bound.
fn round_up(x: f64) -> f64 {
    let exponent = x.log10().floor() as i32 - 2;
    let digits = (x / 10f64.powi(exponent)).ceil() as u64;
    // (through the decimal text, so that the bound prints as its three digits)
    [digits, digits + 1]
        .iter()
        .filter_map(|d| format!("{d}e{exponent}").parse::<f64>().ok())
        .find(|&up| up >= x)
        .unwrap_or(x)
}

/// The label of a drive with `faults` in a dataset, and its severity: `healthy` and 0 if none
/// is above severity 0, else the faults' labels joined by `+` ([`Fault::label`]) and the largest
/// severity ([`Fault::severity`]).
pub fn label(faults: &[Fault]) -> (String, f64) {
    let active: Vec<&Fault> = faults.iter().filter(|f| !f.is_null()).collect();
    if active.is_empty() {
        return ("healthy".to_string(), 0.0);
    }
    let names: Vec<String> = active.iter().map(|f| f.label()).collect();
    let severity = active.iter().map(|f| f.severity()).fold(0.0, f64::max);
    (names.join("+"), severity)
}

/// Checks `rollers.orbit`, if given.
pub fn validate_orbit(orbit: &Orbit) -> Result<(), ConfigError> {
    let (d, pitch, a) = (
        orbit.ball_diameter,
        orbit.pitch_diameter,
        orbit.contact_angle,
    );
    if !(d > 0.0 && d.is_finite()) {
        return Err(ConfigError::invalid(
            "rollers.orbit.ball_diameter",
            d,
            "a diameter > 0 m",
        ));
    }
    if !(pitch > d && pitch.is_finite()) {
        return Err(ConfigError::invalid(
            "rollers.orbit.pitch_diameter",
            pitch,
            format!("a pitch diameter > the ball diameter {d} m"),
        ));
    }
    if !(0.0..PI / 2.0).contains(&a) {
        return Err(ConfigError::invalid(
            "rollers.orbit.contact_angle",
            a,
            "an angle in [0, pi/2) rad",
        ));
    }
    Ok(())
}

/// The signed speeds (Hz) of the flexspline and the circular spline of the drive of `k`.
pub fn part_speeds(k: &Kinematics) -> (f64, f64) {
    let f = k.signed_output_hz();
    if k.output_same_direction {
        (0.0, f)
    } else {
        (f, 0.0)
    }
}

/// How the wave moves relative to `part` of the drive of `k`.
pub fn motion(part: Part, k: &Kinematics) -> PartMotion {
    let (flexspline, circular) = part_speeds(k);
    let speed = if part == Part::Flexspline {
        flexspline
    } else {
        circular
    };
    PartMotion {
        part,
        turns: speed != 0.0,
        relative_hz: k.input_hz - speed,
    }
}

/// The characteristic frequencies of `faults` (severity 0 included: a dataset's healthy case
/// lists what it would show) on the drive of `k`, with the rollers' `orbit` (if any) and their
/// count `rollers` (docs/model.md §13.5).
pub fn fault_frequencies(
    faults: &[Fault],
    orbit: Option<&Orbit>,
    rollers: u32,
    k: &Kinematics,
) -> Vec<FaultFrequency> {
    let mut out = Vec::new();
    let (flexspline_hz, _) = part_speeds(k);
    for (i, fault) in faults.iter().enumerate() {
        let mut push = |name: &str, hz: f64| {
            out.push(FaultFrequency {
                fault: i,
                kind: fault.kind().to_string(),
                name: name.to_string(),
                hz,
            })
        };
        match fault {
            Fault::Tooth(t) => {
                let m = motion(t.part.part(), k);
                push("tooth_pass", 2.0 * m.relative_hz.abs());
                push("rotation", (k.input_hz - m.relative_hz).abs());
            }
            Fault::Crack(_) => {
                let m = motion(Part::Flexspline, k);
                push("crack_pass", 2.0 * m.relative_hz.abs());
                push("rotation", (k.input_hz - m.relative_hz).abs());
            }
            Fault::Bearing(b) => {
                let Some(orbit) = orbit else { continue };
                let f = orbit.frequencies(rollers, k.input_hz, flexspline_hz);
                match b.location {
                    BearingLocation::OuterRace => {
                        push("bpfo", f.bpfo_hz);
                        push("load_zone", 2.0 * (k.input_hz - flexspline_hz).abs());
                        push("rotation", flexspline_hz.abs());
                    }
                    BearingLocation::InnerRace => {
                        push("bpfi", f.bpfi_hz);
                        push("rotation", k.input_hz.abs());
                    }
                    BearingLocation::Ball => {
                        push("bsf", f.bsf_hz);
                        push("cage", f.cage_relative_hz);
                        push("load_zone", 2.0 * f.cage_relative_hz);
                        push("rotation", f.cage_hz.abs());
                    }
                }
            }
        }
    }
    out
}

/// The fault families of `faults` (with the rollers' `orbit` and `rollers` count) that an
/// analysis of a drive with `teeth` and `fixed` lists, with `harmonics` and `sidebands`: every
/// fault frequency is proportional to fn, so they are stated at fn = 1 Hz
/// ([`crate::analysis::FaultFamilies`]).
pub fn families(
    faults: &[Fault],
    orbit: Option<&Orbit>,
    rollers: u32,
    (teeth, fixed): ((u32, u32), crate::kinematics::FixedPart),
    harmonics: u32,
    sidebands: u32,
) -> crate::analysis::FaultFamilies {
    let unit = Kinematics::new(teeth.0, teeth.1, fixed, 1.0);
    crate::analysis::FaultFamilies {
        per_input_hz: fault_frequencies(faults, orbit, rollers, &unit),
        harmonics,
        sidebands,
        channel: None,
    }
}
