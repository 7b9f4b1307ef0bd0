//! The fitted parameters: a config key (with an element index for a list) read and set in a
//! config's TOML table, and its scaling to the unit interval the search works in.

use toml::{Table, Value};

use super::spec::{ParamSpec, Scale};

/// Where a parameter lives in a config table: the dotted path and, for a list, the element.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyPath {
    /// The dotted key, e.g. `installation_error.flexspline`.
    pub parts: Vec<String>,
    /// The element of a list, e.g. `Some(0)` for `installation_error.flexspline[0]`.
    pub index: Option<usize>,
}

impl KeyPath {
    /// Parses `a.b.c` or `a.b.c[i]`; `None` if it is neither.
    pub fn parse(key: &str) -> Option<KeyPath> {
        let (dotted, index) = match key.strip_suffix(']') {
            Some(rest) => {
                let (d, i) = rest.split_once('[')?;
                (d, Some(i.trim().parse::<usize>().ok()?))
            }
            None => (key, None),
        };
        let parts: Vec<String> = dotted.split('.').map(|p| p.trim().to_string()).collect();
        if parts.iter().any(|p| p.is_empty() || p.contains(['[', ']'])) {
            return None;
        }
        Some(KeyPath { parts, index })
    }

    fn slot<'a>(&self, table: &'a mut Table) -> Result<&'a mut Value, String> {
        let (last, sections) = self.parts.split_last().ok_or("an empty key")?;
        let mut node = table;
        for (i, part) in sections.iter().enumerate() {
            node = match node.get_mut(part) {
                Some(Value::Table(t)) => t,
                Some(_) => {
                    return Err(format!(
                        "{} is a value, not a section",
                        self.parts[..=i].join(".")
                    ))
                }
                None => return Err("is not a key of the config".to_string()),
            };
        }
        let value = node
            .get_mut(last)
            .ok_or_else(|| "is not a key of the config".to_string())?;
        match (self.index, value) {
            (None, Value::Array(_)) => {
                Err("is a list: fit one element, e.g. installation_error.flexspline[0]".to_string())
            }
            (None, v) => Ok(v),
            (Some(i), Value::Array(items)) => {
                let n = items.len();
                items
                    .get_mut(i)
                    .ok_or_else(|| format!("has {n} elements; index {i} is beyond them"))
            }
            (Some(_), _) => Err("is not a list; drop the [index]".to_string()),
        }
    }

    /// The number at this key of `table`; an error says why there is none (not a key, not a
    /// number, an integer, a list).
    pub fn get(&self, table: &Table) -> Result<f64, String> {
        let mut copy = table.clone();
        match self.slot(&mut copy)? {
            Value::Float(x) => Ok(*x),
            Value::Integer(_) => Err(
                "is a whole number (a count): it cannot be fitted continuously; set it in the \
                 base or per record instead"
                    .to_string(),
            ),
            other => Err(format!(
                "is not numeric (a {}): only numbers can be fitted",
                other.type_str()
            )),
        }
    }

    /// Sets the number at this key of `table`.
    pub fn set(&self, table: &mut Table, x: f64) -> Result<(), String> {
        *self.slot(table)? = Value::Float(x);
        Ok(())
    }
}

/// A parameter ready to search: its spec, path and start.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// As written in the spec.
    pub spec: ParamSpec,
    /// Where it lives in the config.
    pub path: KeyPath,
    /// Its start value (the spec's, or the base model's).
    pub start: f64,
}

impl Param {
    /// The scaled value `u` in `[0, 1]` of `x`.
    pub fn to_unit(&self, x: f64) -> f64 {
        let (lo, hi) = (self.spec.min, self.spec.max);
        match self.spec.scale {
            Scale::Linear => (x - lo) / (hi - lo),
            Scale::Log => (x / lo).ln() / (hi / lo).ln(),
        }
    }

    /// The value of the scaled `u` (clamped to `[0, 1]`).
    pub fn from_unit(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let (lo, hi) = (self.spec.min, self.spec.max);
        let x = match self.spec.scale {
            Scale::Linear => lo + u * (hi - lo),
            Scale::Log => lo * (hi / lo).powf(u),
        };
        x.clamp(lo, hi)
    }

    /// `dx/du` at `u`: the value's change per unit of the scaled parameter.
    pub fn derivative(&self, u: f64) -> f64 {
        let (lo, hi) = (self.spec.min, self.spec.max);
        match self.spec.scale {
            Scale::Linear => hi - lo,
            Scale::Log => self.from_unit(u) * (hi / lo).ln(),
        }
    }
}

/// The unconstrained variable `v` of the least-squares search and the bounded `u = (1 + sin v)/2`
/// in `[0, 1]` it maps to (the bounds by a smooth change of variable, as MINUIT does).
pub fn unit_of(v: f64) -> f64 {
    0.5 * (1.0 + v.sin())
}

/// The `v` of a scaled `u` in `[0, 1]`: `asin(2u − 1)`.
pub fn free_of(u: f64) -> f64 {
    (2.0 * u.clamp(0.0, 1.0) - 1.0).asin()
}

/// `du/dv` at `v`.
pub fn unit_derivative(v: f64) -> f64 {
    0.5 * v.cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        "[mesh]\nstiffness = 2.0e5\nseries = [0.5, 0.25]\n[rollers]\ncount = 21\nsource = \"model\"\n"
            .parse()
            .unwrap()
    }

    #[test]
    fn keys_are_read_and_set_by_path_and_element() {
        let mut t = table();
        let k = KeyPath::parse("mesh.series[1]").unwrap();
        assert_eq!(k.get(&t), Ok(0.25));
        k.set(&mut t, 0.3).unwrap();
        assert_eq!(k.get(&t), Ok(0.3));
        assert_eq!(KeyPath::parse("mesh.stiffness").unwrap().get(&t), Ok(2.0e5));
        for (key, why) in [
            ("mesh.series", "is a list"),
            ("mesh.series[5]", "index 5 is beyond"),
            ("mesh.nope", "not a key"),
            ("rollers.count", "whole number"),
            ("rollers.source", "not numeric"),
            ("mesh.stiffness[0]", "not a list"),
        ] {
            let e = KeyPath::parse(key).unwrap().get(&t).unwrap_err();
            assert!(e.contains(why), "{key}: {e}");
        }
        assert!(KeyPath::parse("mesh..x").is_none());
        assert!(KeyPath::parse("mesh.series[a]").is_none());
    }

    #[test]
    fn scales_round_trip_and_the_change_of_variable_stays_in_bounds() {
        let p = |scale| Param {
            spec: ParamSpec {
                key: "k".into(),
                min: 1e5,
                max: 1e7,
                scale,
                start: None,
            },
            path: KeyPath::parse("k").unwrap(),
            start: 1e6,
        };
        for scale in [Scale::Linear, Scale::Log] {
            let p = p(scale);
            for x in [1e5, 3e5, 1e6, 1e7] {
                assert!((p.from_unit(p.to_unit(x)) / x - 1.0).abs() < 1e-12);
            }
            // dx/du against a central difference.
            let u = 0.4;
            let fd = (p.from_unit(u + 1e-6) - p.from_unit(u - 1e-6)) / 2e-6;
            assert!((p.derivative(u) / fd - 1.0).abs() < 1e-6);
        }
        assert!((p(Scale::Log).to_unit(1e6) - 0.5).abs() < 1e-12);
        for v in [-10.0, -1.0, 0.0, 0.7, 3.0, 100.0] {
            let u = unit_of(v);
            assert!((0.0..=1.0).contains(&u));
            assert!((unit_of(free_of(u)) - u).abs() < 1e-12);
        }
    }
}
