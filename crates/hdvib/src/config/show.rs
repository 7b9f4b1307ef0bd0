//! `hdvib config show`: a complete, commented TOML of a config, every key with its meaning,
//! unit, default and source from [`KEY_DOCS`].

use toml::{Table, Value};

use super::docs::{KeyDoc, KEY_DOCS};
use super::{dotted, lookup, to_table};
use crate::parameters::{Config, Preset};

/// Formats a TOML value: floats in the shortest form that reads back exactly, with an exponent
/// when very large or small (5.004e7, 1e-15), so printed configs stay readable and lossless.
fn format_value(v: &Value) -> String {
    match v {
        Value::Float(x) => format_float(*x),
        Value::Array(items) => {
            let parts: Vec<String> = items.iter().map(format_value).collect();
            format!("[{}]", parts.join(", "))
        }
        other => other.to_string(),
    }
}

fn format_float(x: f64) -> String {
    if x == 0.0 {
        return "0.0".to_string();
    }
    let a = x.abs();
    let s = if (1e-3..1e6).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    };
    if s.contains(['.', 'e', 'i', 'n']) {
        s
    } else {
        format!("{s}.0")
    }
}

fn key_doc(key: &str) -> Option<&'static KeyDoc> {
    KEY_DOCS.iter().find(|d| d.key == key)
}

fn comment_lines(out: &mut String, text: &str) {
    let mut line = String::from("#");
    for word in text.split_whitespace() {
        if line.len() + word.len() + 1 > 99 && line.len() > 1 {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
}

/// The header of `hdvib config show`: the version, the preset, the config file laid over it
/// (`config_file`, as named) and each `--set` override, then how to read the keys. Pass it to
/// [`render_commented`].
pub fn show_header(preset: Preset, config_file: Option<&str>, overrides: &[String]) -> String {
    let mut header = format!(
        "hdvib {} configuration, from preset {} ({})",
        env!("CARGO_PKG_VERSION"),
        preset.name(),
        preset.description()
    );
    if let Some(path) = config_file {
        header.push_str(&format!("\nwith {path} laid over it"));
    }
    for o in overrides {
        header.push_str(&format!("\nwith --set {o}"));
    }
    header.push_str(
        "\n\nEvery key is optional in a file passed with --config: a missing key keeps the preset's value.\
         \nUnits are SI. 'Default' is the exp1 value.",
    );
    header
}

/// A complete, commented TOML of `config`: every key with its meaning, unit, the default (the
/// `exp1` value) and source. Loading the text back gives `config` exactly.
pub fn render_commented(config: &Config, header: &str) -> String {
    let defaults = to_table(&Preset::Exp1.config());
    let mut out = String::new();
    for line in header.lines() {
        out.push_str(&format!("# {line}\n").replace("# \n", "#\n"));
    }
    let table = to_table(config);
    render_table(&mut out, &table, &defaults, "");
    // An absent list of tables goes last, commented, as the tables it would be.
    if !table.contains_key("faults") {
        if let Some(d) = key_doc("faults") {
            out.push('\n');
            comment_lines(&mut out, &describe(d, None));
            out.push_str(
                "# [[faults]]\n# kind = \"tooth\"\n# part = \"flexspline\"\n# position = 0.0\n\
                 # stiffness_loss = 0.3\n# chip_depth = 0.0\n",
            );
        }
    }
    out
}

fn render_table(out: &mut String, table: &Table, defaults: &Table, prefix: &str) {
    // Plain keys first (TOML needs them before any sub-table), then documented absent keys.
    for (k, v) in table.iter().filter(|(_, v)| !v.is_table()) {
        let path = dotted(prefix, k);
        let default = lookup(defaults, &path).map(format_value);
        if let Some(d) = key_doc(&path) {
            comment_lines(out, &describe(d, default.as_deref()));
        }
        out.push_str(&format!("{k} = {}\n", format_value(v)));
    }
    for d in KEY_DOCS.iter().filter(|d| d.example.is_some()) {
        if let Some(name) = d.key.strip_prefix(&format!("{prefix}.")) {
            if !name.contains('.') && !table.contains_key(name) {
                comment_lines(out, &describe(d, None));
                out.push_str(&format!("# {name} = {}\n", d.example.unwrap_or_default()));
            }
        }
    }
    for (k, v) in table.iter() {
        if let Value::Table(sub) = v {
            let path = dotted(prefix, k);
            out.push('\n');
            if let Some(d) = key_doc(&path) {
                comment_lines(out, &format!("{}. Source: {}.", d.meaning, d.source));
            }
            out.push_str(&format!("[{path}]\n"));
            render_table(out, sub, defaults, &path);
        }
    }
}

fn describe(d: &KeyDoc, default: Option<&str>) -> String {
    let unit = if d.unit.is_empty() || d.unit == "-" {
        String::new()
    } else {
        format!(" [{}]", d.unit)
    };
    let default = default.map_or_else(
        || " Default: absent.".to_string(),
        |v| format!(" Default: {v}."),
    );
    format!("{}{unit}.{default} Source: {}.", d.meaning, d.source)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{load, ConfigText};

    #[test]
    fn show_then_load_is_lossless_for_every_preset() {
        for p in Preset::ALL {
            let text = render_commented(&p.config(), "test");
            let back = load(
                Preset::Exp1,
                Some(ConfigText {
                    name: "shown.toml",
                    text: &text,
                }),
                &[],
            )
            .unwrap();
            assert_eq!(back, p.config(), "{}", p.name());
        }
        let mut c = Preset::Exp1.config();
        c.simulation.duration = Some(0.123456789012345);
        c.mesh.angle = -1.0e-7 / 3.0;
        let text = render_commented(&c, "");
        assert_eq!(
            load(
                Preset::Exp4,
                Some(ConfigText {
                    name: "x",
                    text: &text
                }),
                &[]
            )
            .unwrap(),
            c
        );
    }

    #[test]
    fn rendered_text_shows_units_defaults_and_sources() {
        // Comments wrap at 100 columns: test the unwrapped text.
        let text = render_commented(&Preset::Exp2.config(), "hdvib exp2").replace("\n# ", " ");
        assert!(text.contains("reference mesh stiffness kfc"));
        assert!(
            text.contains("[N/m]. Default: 241890.0. Source: paper Sec. 5.1."),
            "{text}"
        );
        assert!(text.contains("input_speed_rpm = 4000.0"));
        assert!(text.contains("Default: 3000.0."));
        assert!(text.contains(" duration = 2.0"));
        assert!(text.contains("\n[rollers.x]"));
        assert!(text.contains("atol = 1e-15"));
        assert!(text.contains("mean = 5.004e7"));
    }

    #[test]
    fn float_format_reads_back_exactly() {
        for x in [
            1e-15,
            5.004e7,
            0.1,
            std::f64::consts::PI,
            241890.0,
            1.0 / 3.0,
            -2.5e-9,
            1e6,
            999999.5,
        ] {
            let s = format_float(x);
            let back: f64 = format!("v = {s}").parse::<Table>().unwrap()["v"]
                .as_float()
                .unwrap();
            assert_eq!(back, x, "{s}");
        }
    }
}
