//! `operation.speed`: how the wave generator's speed varies (docs/model.md §1.1).

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::ConfigError;
use crate::excitation::{Move, SpeedProfile};

/// The wave generator's speed over time.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Speed {
    /// `operation.input_speed_rpm` throughout (`speed = "constant"`, the default).
    #[default]
    Constant,
    /// A linear ramp: `speed = { ramp = [from_rpm, to_rpm], duration = s }`.
    Ramp {
        /// Speeds at the start and the end, rpm.
        rpm: [f64; 2],
        /// Its length, s.
        duration: f64,
    },
    /// Linear between points: `speed = { table = [[t_s, rpm], ...] }`, from time 0.
    Table(Vec<[f64; 2]>),
    /// A point-to-point move, repeated: `speed = { move = { cruise_rpm = ..., ... } }`.
    Move(Move),
    /// A table in a CSV file of `time_s,rpm` rows: `speed = { table_file = "path.csv" }`. The
    /// library does no I/O: `hdvib_io::read::resolve_speed_file` (which `hdvib` and the Python
    /// package call) reads it into a [`Speed::Table`] before the model is built.
    TableFile(String),
}

/// What `operation.speed` accepts, for its errors.
pub const SPEED_FORMS: &str = "\"constant\", { ramp = [from_rpm, to_rpm], duration = s }, \
    { table = [[t_s, rpm], ...] }, { table_file = \"path.csv\" } or { move = { cruise_rpm, \
    acceleration, cruise, dwell, deceleration?, return_stroke?, shape? } }";

impl Speed {
    /// The profile, or `None` for a constant speed (a table or ramp at one speed included: it
    /// is `Constant` at that speed, see [`Speed::constant_rpm`]).
    pub fn profile(&self) -> Result<Option<SpeedProfile>, ConfigError> {
        let p = match self {
            Speed::Constant => return Ok(None),
            Speed::Ramp { rpm, duration } => SpeedProfile::ramp(rpm[0], rpm[1], *duration)?,
            Speed::Table(points) => {
                let points: Vec<(f64, f64)> = points.iter().map(|p| (p[0], p[1])).collect();
                SpeedProfile::table(&points)?
            }
            Speed::Move(m) => SpeedProfile::point_to_point(m)?,
            Speed::TableFile(path) => {
                return Err(ConfigError::invalid(
                    "operation.speed",
                    format!("{{ table_file = {path:?} }}"),
                    "the file has not been read: hdvib reads it before building the model \
                     (hdvib_io::read::resolve_speed_file); in the library give { table = ... }",
                ))
            }
        };
        Ok((!p.is_constant()).then_some(p))
    }

    /// The one speed of a ramp or table that never changes, rpm.
    pub fn constant_rpm(&self) -> Option<f64> {
        match self {
            Speed::Ramp { rpm, .. } if rpm[0] == rpm[1] => Some(rpm[0]),
            Speed::Table(points) if points.iter().all(|p| p[1] == points[0][1]) => {
                points.first().map(|p| p[1])
            }
            _ => None,
        }
    }
}

#[derive(Serialize)]
#[serde(untagged)]
enum Out<'a> {
    Name(&'static str),
    Ramp {
        ramp: [f64; 2],
        duration: f64,
    },
    Table {
        table: &'a [[f64; 2]],
    },
    Move {
        #[serde(rename = "move")]
        m: &'a Move,
    },
    File {
        table_file: &'a str,
    },
}

impl Serialize for Speed {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Speed::Constant => Out::Name("constant"),
            Speed::Ramp { rpm, duration } => Out::Ramp {
                ramp: *rpm,
                duration: *duration,
            },
            Speed::Table(t) => Out::Table { table: t },
            Speed::Move(m) => Out::Move { m },
            Speed::TableFile(path) => Out::File { table_file: path },
        }
        .serialize(s)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RampIn {
    ramp: [f64; 2],
    duration: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TableIn {
    table: Vec<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileIn {
    table_file: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MoveIn {
    #[serde(rename = "move")]
    m: Move,
}

impl<'de> Deserialize<'de> for Speed {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = toml::Value::deserialize(d)?;
        let wrong = || D::Error::custom(format!("expected {SPEED_FORMS}"));
        match &v {
            toml::Value::String(s) if s == "constant" => Ok(Speed::Constant),
            toml::Value::Table(t) if t.contains_key("ramp") => v
                .try_into::<RampIn>()
                .map(|r| Speed::Ramp {
                    rpm: r.ramp,
                    duration: r.duration,
                })
                .map_err(|e| D::Error::custom(format!("a ramp: {}", e.message()))),
            toml::Value::Table(t) if t.contains_key("table") => v
                .try_into::<TableIn>()
                .map(|t| Speed::Table(t.table))
                .map_err(|e| D::Error::custom(format!("a table: {}", e.message()))),
            toml::Value::Table(t) if t.contains_key("table_file") => v
                .try_into::<FileIn>()
                .map(|f| Speed::TableFile(f.table_file))
                .map_err(|e| D::Error::custom(format!("a table file: {}", e.message()))),
            toml::Value::Table(t) if t.contains_key("move") => v
                .try_into::<MoveIn>()
                .map(|m| Speed::Move(m.m))
                .map_err(|e| D::Error::custom(format!("a move: {}", e.message()))),
            _ => Err(wrong()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Speed, String> {
        #[derive(Deserialize)]
        struct W {
            speed: Speed,
        }
        toml::from_str::<W>(&format!("speed = {text}"))
            .map(|w| w.speed)
            .map_err(|e| e.message().to_string())
    }

    #[test]
    fn the_contract_forms_read_and_print_back() {
        let ramp = parse("{ ramp = [600.0, 3000.0], duration = 10.0 }").unwrap();
        assert_eq!(
            ramp,
            Speed::Ramp {
                rpm: [600.0, 3000.0],
                duration: 10.0
            }
        );
        for s in [
            Speed::Constant,
            ramp,
            Speed::Table(vec![[0.0, 0.0], [1.0, 1500.0], [3.0, -1500.0]]),
            parse("{ move = { cruise_rpm = 3000.0, acceleration = 3e4, cruise = 0.5, dwell = 0.2, return_stroke = true, shape = \"s_curve\" } }").unwrap(),
        ] {
            let text = toml::to_string(&toml::toml! { x = 1 }).unwrap();
            assert!(!text.is_empty());
            let v = toml::Value::try_from(&s).unwrap();
            let back: Speed = v.try_into().unwrap();
            assert_eq!(back, s);
        }
        assert_eq!(
            Speed::Table(vec![[0.0, 3000.0], [20.0, 3000.0]]).constant_rpm(),
            Some(3000.0)
        );
    }

    #[test]
    fn wrong_forms_say_what_is_valid() {
        assert!(parse("\"fast\"")
            .unwrap_err()
            .contains("expected \"constant\", { ramp"));
        let e = parse("{ ramp = [600.0, 3000.0] }").unwrap_err();
        assert!(e.contains("a ramp: missing field `duration`"), "{e}");
        let e = parse("{ move = { cruise_rpm = 3000.0 } }").unwrap_err();
        assert!(e.contains("a move: missing field `acceleration`"), "{e}");
        let e = parse("{ table = [[0.0, 1.0]], extra = 1 }").unwrap_err();
        assert!(e.contains("unknown field `extra`"), "{e}");
    }
}
