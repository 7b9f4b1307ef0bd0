//! The degrees of freedom of the 9-DoF model, the quantities measured on them, and the output
//! channels that name a quantity of a degree of freedom (docs/model.md §0).
//!
//! The generalized coordinates are the vibratory perturbations `q = [xw, yw, θw, xf, yf, θf, xc,
//! yc, θc]` of the equivalent cam (`w`), the equivalent flexspline (`f`) and the circular spline
//! (`c`), each in x, y and torsion: [`Dof::ALL`] in that order. Translation and torsion decouple
//! exactly (docs/model.md §5), so the simulator integrates the [`Dof::TRANSLATIONAL`] and
//! [`Dof::TORSIONAL`] subsystems on their own.
//!
//! ```
//! use hdvib::dof::{Channel, Dof, Quantity};
//! let c: Channel = "yf.acc".parse().unwrap();
//! assert_eq!(c, Channel::new(Dof::Yf, Quantity::Acceleration));
//! assert_eq!((c.unit(), c.dof.index()), ("m/s^2", 4));
//! ```

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// A body of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    /// The equivalent cam EC (wave generator cam and bearing inner ring), index `w`.
    Cam,
    /// The equivalent flexspline EFS (flexspline and bearing outer ring), index `f`.
    Flexspline,
    /// The circular spline CS, index `c`.
    CircularSpline,
}

impl Part {
    /// The three bodies in the order of [`Dof::ALL`].
    pub const ALL: [Part; 3] = [Part::Cam, Part::Flexspline, Part::CircularSpline];

    /// Human name: `cam`, `flexspline`, `circular spline`.
    pub fn name(self) -> &'static str {
        match self {
            Part::Cam => "cam",
            Part::Flexspline => "flexspline",
            Part::CircularSpline => "circular spline",
        }
    }
}

/// The direction a degree of freedom moves in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// Translation along the fixed X axis (m).
    X,
    /// Translation along the fixed Y axis (m).
    Y,
    /// Rotation about the drive axis (rad).
    Torsion,
}

impl Axis {
    /// `x`, `y` or `torsion`.
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Torsion => "torsion",
        }
    }
}

/// One of the nine degrees of freedom, in the order of docs/model.md §0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Dof {
    /// Cam, x (m).
    Xw,
    /// Cam, y (m).
    Yw,
    /// Cam, torsion (rad).
    Tw,
    /// Flexspline, x (m).
    Xf,
    /// Flexspline, y (m).
    Yf,
    /// Flexspline, torsion (rad).
    Tf,
    /// Circular spline, x (m).
    Xc,
    /// Circular spline, y (m).
    Yc,
    /// Circular spline, torsion (rad).
    Tc,
}

impl Dof {
    /// All nine, in the order of the model's coordinates `q`.
    pub const ALL: [Dof; 9] = [
        Dof::Xw,
        Dof::Yw,
        Dof::Tw,
        Dof::Xf,
        Dof::Yf,
        Dof::Tf,
        Dof::Xc,
        Dof::Yc,
        Dof::Tc,
    ];
    /// The translational subsystem `[xw, yw, xf, yf, xc, yc]`, in its state order.
    pub const TRANSLATIONAL: [Dof; 6] = [Dof::Xw, Dof::Yw, Dof::Xf, Dof::Yf, Dof::Xc, Dof::Yc];
    /// The torsional subsystem `[θw, θf, θc]`, in its state order.
    pub const TORSIONAL: [Dof; 3] = [Dof::Tw, Dof::Tf, Dof::Tc];
    /// The short names in [`Dof::ALL`] order (`t` for torsion).
    pub const NAMES: [&'static str; 9] = ["xw", "yw", "tw", "xf", "yf", "tf", "xc", "yc", "tc"];

    /// Position in [`Dof::ALL`] (0 for `xw` .. 8 for `tc`): the row of the DoF in the modal
    /// model's matrices.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The short name, e.g. `yf`.
    pub fn name(self) -> &'static str {
        Dof::NAMES[self.index()]
    }

    /// The body it belongs to.
    pub fn part(self) -> Part {
        Part::ALL[self.index() / 3]
    }

    /// Its direction.
    pub fn axis(self) -> Axis {
        [Axis::X, Axis::Y, Axis::Torsion][self.index() % 3]
    }

    /// True for x and y (a mass in kg), false for torsion (an inertia in kg·m²).
    pub fn is_translational(self) -> bool {
        self.axis() != Axis::Torsion
    }

    /// Position within its subsystem ([`Dof::TRANSLATIONAL`] or [`Dof::TORSIONAL`]).
    pub fn subsystem_position(self) -> usize {
        let i = self.index();
        if self.is_translational() {
            2 * (i / 3) + i % 3
        } else {
            i / 3
        }
    }

    /// The DoF named `name` (`xw` .. `tc`), if any.
    pub fn from_name(name: &str) -> Option<Dof> {
        Dof::NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| Dof::ALL[i])
    }
}

impl fmt::Display for Dof {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A DoF serialises as its name (`"yf"`).
impl Serialize for Dof {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Dof {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Dof, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

impl FromStr for Dof {
    type Err = String;
    /// Parses a name like `yf`; the error lists the valid names.
    fn from_str(s: &str) -> Result<Dof, String> {
        Dof::from_name(s.trim()).ok_or_else(|| {
            format!(
                "unknown DoF {s:?}; valid DoFs are {}",
                Dof::NAMES.join(", ")
            )
        })
    }
}

/// What a channel measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Displacement (m) or angle (rad).
    Displacement,
    /// Velocity (m/s) or angular rate (rad/s).
    Velocity,
    /// Acceleration (m/s²) or angular acceleration (rad/s²), from the equations of motion.
    Acceleration,
    /// The wave generator's angle φw, rad, unwrapped (channel `w.angle`): the drive's rigid
    /// rotation, not a vibration.
    Angle,
    /// The wave generator's speed, rpm (channel `w.speed`).
    Speed,
    /// A tacho pulse train on the wave generator (channel `tacho`): 1 over the first half of
    /// each of the `tacho_ppr` pulses per revolution, 0 over the second.
    Tacho,
    /// The housing sensor's digitised acceleration, m/s² (channel `sensor.acc`, docs/model.md
    /// §14): the support forces through the housing mode, the noise, the anti-alias filter and
    /// the ADC.
    Sensor,
}

impl Quantity {
    /// The three, in channel order.
    pub const ALL: [Quantity; 3] = [
        Quantity::Displacement,
        Quantity::Velocity,
        Quantity::Acceleration,
    ];

    /// Suffix in channel names: `disp`, `vel`, `acc`.
    pub fn suffix(self) -> &'static str {
        match self {
            Quantity::Displacement => "disp",
            Quantity::Velocity => "vel",
            Quantity::Acceleration => "acc",
            Quantity::Angle => "angle",
            Quantity::Speed => "speed",
            Quantity::Tacho => "tacho",
            Quantity::Sensor => "sensor",
        }
    }
}

/// One output channel: a quantity of one of the nine DoFs, named like `yf.acc`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Channel {
    /// The degree of freedom.
    pub dof: Dof,
    /// What is measured.
    pub quantity: Quantity,
}

/// A channel's description as written in a run manifest.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ChannelInfo {
    /// Name, e.g. `yf.acc`.
    pub name: String,
    /// `displacement`, `velocity` or `acceleration`.
    pub quantity: Quantity,
    /// SI unit, e.g. `m/s^2` or `rad`.
    pub unit: String,
}

impl Channel {
    /// The channel of `quantity` at `dof`.
    pub const fn new(dof: Dof, quantity: Quantity) -> Self {
        Channel { dof, quantity }
    }

    /// All 27 channels: for each DoF in order, displacement, velocity, acceleration.
    pub fn all() -> Vec<Channel> {
        Dof::ALL
            .into_iter()
            .flat_map(|dof| Quantity::ALL.map(|quantity| Channel { dof, quantity }))
            .collect()
    }

    /// The wave generator's kinematic channels: `w.angle`, `w.speed` and `tacho`, functions of
    /// time that need no integration.
    pub const KINEMATIC: [Channel; 3] = [
        Channel::new(Dof::Tw, Quantity::Angle),
        Channel::new(Dof::Tw, Quantity::Speed),
        Channel::new(Dof::Tw, Quantity::Tacho),
    ];

    /// The housing sensor's channel `sensor.acc` (docs/model.md §14). It is computed from the
    /// translational state (its DoF is nominal: `yc`, translational, so that translation is
    /// integrated for it).
    pub const SENSOR: Channel = Channel::new(Dof::Yc, Quantity::Sensor);

    /// True for `sensor.acc`.
    pub fn is_sensor(&self) -> bool {
        self.quantity == Quantity::Sensor
    }

    /// True for x and y DoFs.
    pub fn is_translational(&self) -> bool {
        self.dof.is_translational()
    }

    /// True for `w.angle`, `w.speed` and `tacho`.
    pub fn is_kinematic(&self) -> bool {
        matches!(
            self.quantity,
            Quantity::Angle | Quantity::Speed | Quantity::Tacho
        )
    }

    /// The channel's name, e.g. `yf.acc`.
    pub fn name(&self) -> String {
        match self.quantity {
            Quantity::Angle => "w.angle".to_string(),
            Quantity::Speed => "w.speed".to_string(),
            Quantity::Tacho => "tacho".to_string(),
            Quantity::Sensor => "sensor.acc".to_string(),
            q => format!("{}.{}", self.dof.name(), q.suffix()),
        }
    }

    /// The channel's SI unit.
    pub fn unit(&self) -> &'static str {
        match (self.is_translational(), self.quantity) {
            (_, Quantity::Angle) => "rad",
            (_, Quantity::Speed) => "rpm",
            (_, Quantity::Tacho) => "1",
            (_, Quantity::Sensor) => "m/s^2",
            (true, Quantity::Displacement) => "m",
            (true, Quantity::Velocity) => "m/s",
            (true, Quantity::Acceleration) => "m/s^2",
            (false, Quantity::Displacement) => "rad",
            (false, Quantity::Velocity) => "rad/s",
            (false, Quantity::Acceleration) => "rad/s^2",
        }
    }

    /// The manifest description.
    pub fn info(&self) -> ChannelInfo {
        ChannelInfo {
            name: self.name(),
            quantity: self.quantity,
            unit: self.unit().to_string(),
        }
    }

    /// Parses a name like `yf.acc`; the error says what names are valid.
    pub fn parse(name: &str) -> Result<Channel, String> {
        let valid = || {
            format!(
                "valid channels are DOF.QUANTITY with DOF one of {} and QUANTITY one of disp, vel, acc (e.g. yf.acc), and w.angle, w.speed, tacho, sensor.acc",
                Dof::NAMES.join(", ")
            )
        };
        if let Some(c) = Channel::KINEMATIC
            .into_iter()
            .chain([Channel::SENSOR])
            .find(|c| c.name() == name.trim())
        {
            return Ok(c);
        }
        let (dof, q) = name
            .trim()
            .split_once('.')
            .ok_or_else(|| format!("unknown channel {name:?}: {}", valid()))?;
        let dof = Dof::from_name(dof);
        let quantity = Quantity::ALL.into_iter().find(|x| x.suffix() == q);
        match (dof, quantity) {
            (Some(dof), Some(quantity)) => Ok(Channel { dof, quantity }),
            _ => Err(format!("unknown channel {name:?}: {}", valid())),
        }
    }

    /// Parses a comma-separated list of names; duplicates are an error.
    pub fn parse_list(list: &str) -> Result<Vec<Channel>, String> {
        let mut out: Vec<Channel> = Vec::new();
        for name in list.split(',').filter(|s| !s.trim().is_empty()) {
            let c = Channel::parse(name)?;
            if out.contains(&c) {
                return Err(format!("channel {:?} is listed twice", c.name()));
            }
            out.push(c);
        }
        if out.is_empty() {
            return Err("no channel given: list names like yf.acc,xf.disp".to_string());
        }
        Ok(out)
    }
}

impl fmt::Display for Channel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl FromStr for Channel {
    type Err = String;
    fn from_str(s: &str) -> Result<Channel, String> {
        Channel::parse(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_names_and_subsystems() {
        for (i, d) in Dof::ALL.iter().enumerate() {
            assert_eq!(d.index(), i);
            assert_eq!(Dof::from_name(d.name()), Some(*d));
            assert_eq!(d.name().parse::<Dof>(), Ok(*d));
        }
        for (j, d) in Dof::TRANSLATIONAL.iter().enumerate() {
            assert!(d.is_translational());
            assert_eq!(d.subsystem_position(), j);
        }
        for (j, d) in Dof::TORSIONAL.iter().enumerate() {
            assert_eq!(d.axis(), Axis::Torsion);
            assert_eq!(d.subsystem_position(), j);
        }
        assert_eq!(Dof::Yc.part(), Part::CircularSpline);
        assert_eq!(
            "zz".parse::<Dof>().unwrap_err(),
            "unknown DoF \"zz\"; valid DoFs are xw, yw, tw, xf, yf, tf, xc, yc, tc"
        );
    }

    #[test]
    fn channels_parse_and_print() {
        let all = Channel::all();
        assert_eq!(all.len(), 27);
        assert_eq!(all[14].name(), "yf.acc");
        for c in &all {
            assert_eq!(c.to_string().parse::<Channel>(), Ok(*c));
        }
        assert!(Channel::parse("yf.jerk")
            .unwrap_err()
            .starts_with("unknown channel \"yf.jerk\": valid channels are DOF.QUANTITY"));
        assert!(Channel::parse_list("yf.acc,yf.acc")
            .unwrap_err()
            .contains("listed twice"));
        assert_eq!(Channel::new(Dof::Tc, Quantity::Velocity).unit(), "rad/s");
    }
}
