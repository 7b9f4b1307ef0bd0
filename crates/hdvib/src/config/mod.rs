//! Loading a [`Config`] from TOML (a preset, a file laid over it, then `key=value` overrides),
//! and printing a complete, commented TOML of a configuration.
//!
//! Every key's meaning, unit and source lives in [`KEY_DOCS`]; the default printed beside it is
//! read from the `exp1` preset, so the docs cannot drift from the code. A test checks that every key
//! of the config has exactly one entry there.
//!
//! Each part has a file of its own: `load.rs` builds a config (the file laid over the preset,
//! the check of keys the choices leave unused), `overrides.rs` parses the `--set key=value`
//! overrides, `validate.rs` checks the values and words simulation errors in the config's keys,
//! `docs.rs` holds [`KEY_DOCS`] and `show.rs` prints the commented TOML of `hdvib config show`.
//! The table helpers they share are here.

mod docs;
mod load;
mod overrides;
mod show;
mod validate;

pub use docs::{KeyDoc, KEY_DOCS};
pub use load::{load, load_unvalidated, ConfigText};
pub use show::{render_commented, show_header};
pub use validate::{explain, validate};

use toml::{Table, Value};

use crate::parameters::Config;

/// The config as a TOML table (every key present but the absent optional ones).
pub fn to_table(config: &Config) -> Table {
    match Value::try_from(config) {
        Ok(Value::Table(t)) => t,
        // A Config is a struct of numbers, strings, arrays and structs: always a table.
        other => unreachable!("config serialized to {other:?}"),
    }
}

fn lookup<'a>(table: &'a Table, path: &str) -> Option<&'a Value> {
    let mut parts = path.split('.');
    let mut v = table.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// The dotted path of `key` in the section at `prefix` (`""` for the top level).
fn dotted(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// Every dotted key of a table (sections included), depth first.
pub fn keys_of(table: &Table) -> Vec<String> {
    fn walk(t: &Table, prefix: &str, out: &mut Vec<String>) {
        for (k, v) in t {
            let path = dotted(prefix, k);
            out.push(path.clone());
            match v {
                Value::Table(sub) => walk(sub, &path, out),
                // A list of tables ([[faults]]): its entries' keys, once each.
                Value::Array(items) => {
                    for item in items {
                        if let Value::Table(sub) = item {
                            let mut keys = Vec::new();
                            walk(sub, &path, &mut keys);
                            for k in keys {
                                if !out.contains(&k) {
                                    out.push(k);
                                }
                            }
                        }
                    }
                }
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    walk(table, "", &mut out);
    out
}
