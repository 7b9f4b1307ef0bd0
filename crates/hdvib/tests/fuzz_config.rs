//! Fuzzing the config loader: arbitrary TOML text, the complete commented config (`hdvib config
//! show`) with edited values, lines and bytes, random `--set` overrides, and faults of every kind
//! with edited widths, arcs and zones. Whatever the input,
//! loading gives a config or a one-line error naming its source; a config that loads builds a
//! model (or a one-line error), plans the default simulation (or refuses it on one line) and has
//! modes (or a one-line error): no panic, no hang, no unbounded allocation.
//!
//! Cases per property: `PROPTEST_CASES` (default below; the faults' property a quarter of it);
//! `.ci/run` runs the default in both profiles.

use hdvib::config::{self, keys_of, render_commented, to_table, ConfigText};
use hdvib::{Config, Model, Preset, SimOptions};
use proptest::prelude::*;

mod common;

/// Cases per property unless `PROPTEST_CASES` says otherwise.
const CASES: u32 = 400;

fn proptest_config() -> ProptestConfig {
    common::proptest_config(CASES)
}

/// Values that break naive code: extremes, wrong types, empty and nested arrays.
const NASTY: &[&str] = &[
    "-1",
    "0",
    "1",
    "2",
    "0.5",
    "-0.0",
    "1e-320",
    "1e9",
    "1e20",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "4294967296",
    "18446744073709551615",
    "1000000",
    "\"\"",
    "\"model\"",
    "\"series\"",
    "\"derived\"",
    "\"given\"",
    "\"cyclic\"",
    "\"none\"",
    "\"dopri5\"",
    "\"rk4\"",
    "\"circular_spline\"",
    "\"literal\"",
    "\"rest\"",
    "true",
    "[]",
    "[1e400]",
    "[0.0, 0.0, 0.0]",
    "[1e300, 1e300]",
    "[-1.0]",
    "{}",
    "[[1]]",
    "[1, \"a\"]",
    "\"1\"",
];

fn one_line(what: &str, text: &str) {
    assert!(!text.trim().is_empty(), "{what}: an empty error");
    assert!(!text.contains('\n'), "{what}: a multi-line error: {text:?}");
}

/// Loads and, if the config loads, builds, plans and analyses it; every error is one line.
fn exercise(file: Option<&str>, overrides: &[String]) {
    let loaded = config::load(
        Preset::Exp1,
        file.map(|text| ConfigText {
            name: "fuzz.toml",
            text,
        }),
        overrides,
    );
    let config: Config = match loaded {
        Ok(c) => c,
        Err(e) => {
            let text = e.to_string();
            one_line("load", &text);
            let named = text.contains("fuzz.toml") || text.contains("--set");
            assert!(named, "the error names no source: {text}");
            return;
        }
    };
    let model = match Model::new(&config) {
        Ok(m) => m,
        Err(e) => return one_line("model", &e.to_string()),
    };
    if let Err(e) = model.plan(&SimOptions::from(&config.simulation)) {
        one_line("plan", &config::explain(&e));
    }
    match model.modes() {
        Ok(modes) => assert!(modes.iter().all(|m| !m.natural_hz.is_nan())),
        Err(e) => one_line("modes", &e.to_string()),
    }
}

/// The complete commented config of exp1, as lines.
fn full_config_lines() -> Vec<String> {
    render_commented(&Preset::Exp1.config(), "fuzz")
        .lines()
        .map(String::from)
        .collect()
}

/// An edit of the config text.
#[derive(Debug, Clone)]
enum Edit {
    /// Replace the value of the key line at this fraction of the lines.
    Value(f64, &'static str),
    /// Delete that line.
    Delete(f64),
    /// Duplicate it.
    Duplicate(f64),
    /// Cut the text at this fraction of its bytes.
    Truncate(f64),
    /// Insert these characters at that fraction of the text.
    Insert(f64, String),
}

fn edit() -> impl Strategy<Value = Edit> {
    let at = 0.0..1.0f64;
    prop_oneof![
        4 => (at.clone(), prop::sample::select(NASTY)).prop_map(|(a, v)| Edit::Value(a, v)),
        1 => at.clone().prop_map(Edit::Delete),
        1 => at.clone().prop_map(Edit::Duplicate),
        1 => at.clone().prop_map(Edit::Truncate),
        1 => (at, "[\\[\\]=\"#.,a-z0-9 \\n{}]{1,6}").prop_map(|(a, s)| Edit::Insert(a, s)),
    ]
}

fn apply(lines: &[String], edits: &[Edit]) -> String {
    let mut lines = lines.to_vec();
    let key_lines = |lines: &[String]| -> Vec<usize> {
        (0..lines.len())
            .filter(|&i| !lines[i].starts_with('#') && lines[i].contains(" = "))
            .collect()
    };
    let mut text_edits = Vec::new();
    for e in edits {
        let pick = |f: f64, n: usize| ((f * n as f64) as usize).min(n.saturating_sub(1));
        match e {
            Edit::Value(f, v) => {
                let keys = key_lines(&lines);
                if !keys.is_empty() {
                    let i = keys[pick(*f, keys.len())];
                    let key = lines[i].split(" = ").next().unwrap_or("").to_string();
                    lines[i] = format!("{key} = {v}");
                }
            }
            Edit::Delete(f) if !lines.is_empty() => {
                let i = pick(*f, lines.len());
                lines.remove(i);
            }
            Edit::Duplicate(f) if !lines.is_empty() => {
                let i = pick(*f, lines.len());
                let line = lines[i].clone();
                lines.insert(i, line);
            }
            other => text_edits.push(other.clone()),
        }
    }
    let mut text = lines.join("\n");
    for e in text_edits {
        let at = |f: f64, text: &str| {
            let mut i = ((f * text.len() as f64) as usize).min(text.len());
            while !text.is_char_boundary(i) {
                i -= 1;
            }
            i
        };
        match e {
            Edit::Truncate(f) => {
                let i = at(f, &text);
                text.truncate(i);
            }
            Edit::Insert(f, s) => {
                let i = at(f, &text);
                text.insert_str(i, &s);
            }
            _ => {}
        }
    }
    text
}

fn override_() -> impl Strategy<Value = String> {
    let keys = keys_of(&to_table(&Preset::Exp1.config()));
    let key = prop_oneof![
        8 => prop::sample::select(keys),
        1 => "[a-z_.]{0,12}",
        1 => Just("rollers.x.mean".to_string()),
    ];
    let value = prop_oneof![
        4 => prop::sample::select(NASTY).prop_map(String::from),
        1 => any::<f64>().prop_map(|v| format!("{v:e}")),
        1 => "[a-z0-9.\\[\\]\", -]{0,10}",
    ];
    prop_oneof![
        10 => (key, value).prop_map(|(k, v)| format!("{k}={v}")),
        1 => "[a-z=.0-9]{0,12}",
    ]
}

/// A value for a fault's or the zones' key: a nasty one, or one log-uniform from 1e-300 to 10
/// (the narrow defects and zones of docs/model.md §13.1).
fn fault_value() -> impl Strategy<Value = String> {
    prop_oneof![
        1 => prop::sample::select(NASTY).prop_map(String::from),
        3 => (-300.0f64..1.0).prop_map(|e| format!("{:e}", 10f64.powf(e))),
        2 => (-4.0f64..0.5).prop_map(|e| format!("{:e}", 10f64.powf(e))),
    ]
}

/// A config with one fault of each kind, and the values of `[key, value]` edits.
fn faults_text(edits: &[(usize, String)]) -> String {
    let mut keys: Vec<(&str, String)> = [
        ("mesh.zone_half_width", "0.4363"),
        ("tooth.stiffness_loss", "0.3"),
        ("tooth.chip_depth", "1e-6"),
        ("crack.arc", "0.1"),
        ("crack.stiffness_loss", "0.3"),
        ("bearing.width", "1e-3"),
        ("bearing.depth", "1e-6"),
        ("orbit.ball_diameter", "0.00476"),
        ("orbit.pitch_diameter", "0.0548"),
    ]
    .iter()
    .map(|(k, v)| (*k, v.to_string()))
    .collect();
    for (i, v) in edits {
        let n = keys.len();
        keys[i % n].1 = v.clone();
    }
    let v = |k: &str| keys.iter().find(|(key, _)| *key == k).unwrap().1.clone();
    format!(
        "[mesh]\nzone_half_width = {}\n[rollers.orbit]\nball_diameter = {}\npitch_diameter = {}\n\
         contact_angle = 0.0\n[[faults]]\nkind = \"tooth\"\npart = \"flexspline\"\n\
         stiffness_loss = {}\nchip_depth = {}\n[[faults]]\nkind = \"crack\"\narc = {}\n\
         stiffness_loss = {}\n[[faults]]\nkind = \"bearing\"\nlocation = \"outer_race\"\n\
         width = {}\ndepth = {}\n",
        v("mesh.zone_half_width"),
        v("orbit.ball_diameter"),
        v("orbit.pitch_diameter"),
        v("tooth.stiffness_loss"),
        v("tooth.chip_depth"),
        v("crack.arc"),
        v("crack.stiffness_loss"),
        v("bearing.width"),
        v("bearing.depth"),
    )
}

proptest! {
    // (a quarter of the cases: each builds up to three fault sources and their modes)
    #![proptest_config(ProptestConfig { cases: proptest_config().cases.div_ceil(4), ..proptest_config() })]

    /// Faults of every kind with edited widths, arcs, depths, losses, orbit and zone: a model,
    /// or a one-line error (a zone or defect too narrow for its window once panicked, or passed
    /// as the healthy drive).
    #[test]
    fn faults_with_edited_values(edits in prop::collection::vec((0usize..9, fault_value()), 1..4)) {
        exercise(Some(&faults_text(&edits)), &[]);
    }
}

proptest! {
    #![proptest_config(proptest_config())]

    /// Arbitrary text as a config file.
    #[test]
    fn arbitrary_text(text in "\\PC{0,200}") {
        exercise(Some(&text), &[]);
    }

    /// Arbitrary TOML-ish text: sections, keys and values of the config's alphabet.
    #[test]
    fn arbitrary_toml(text in "(\\[[a-z_.]{1,12}\\]\n|[a-z_]{1,16} = [-0-9.e\"a-z\\[\\], ]{0,12}\n){0,12}") {
        exercise(Some(&text), &[]);
    }

    /// The complete config with edited values, lines and bytes.
    #[test]
    fn mutated_full_config(edits in prop::collection::vec(edit(), 1..4)) {
        let text = apply(&full_config_lines(), &edits);
        exercise(Some(&text), &[]);
    }

    /// `--set` overrides of random keys with random values.
    #[test]
    fn random_overrides(sets in prop::collection::vec(override_(), 1..4)) {
        exercise(None, &sets);
    }
}

/// Values a user may type that TOML spells differently or not at all, and values too long to
/// echo: each error they give must stay short.
fn odd_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(".5".to_string()),
        Just("-.25".to_string()),
        Just("5.".to_string()),
        Just("1e400".to_string()),
        Just("-1e400".to_string()),
        Just("1e300".to_string()),
        Just("1e-300".to_string()),
        (100usize..5000).prop_map(|n| "a".repeat(n)),
        (100usize..5000).prop_map(|n| format!("\"{}\"", "x ".repeat(n))),
        (100usize..2000).prop_map(|n| format!("[{}]", vec!["1e300"; n].join(", "))),
        any::<f64>().prop_map(|v| format!("{v:e}")),
    ]
}

/// The most characters of a config error (a long key list or "expected" text included).
const MAX_ERROR_CHARS: usize = 600;

proptest! {
    #![proptest_config(proptest_config())]

    /// Every load error of an override with an odd or huge value is one line of at most
    /// `MAX_ERROR_CHARS` characters, prints no float in full (no run of 25 digits) and names
    /// the key, which is one of KEY_DOCS (or of its sections: a faults entry).
    #[test]
    fn config_errors_are_short_and_name_their_key(
        key in prop::sample::select(keys_of(&to_table(&Preset::Exp1.config()))),
        value in odd_value(),
    ) {
        let argument = format!("{key}={value}");
        if let Err(e) = config::load(Preset::Exp1, None, std::slice::from_ref(&argument)) {
            let text = e.to_string();
            one_line("load", &text);
            prop_assert!(text.chars().count() <= MAX_ERROR_CHARS, "{} chars: {text}", text.len());
            let digits = text.chars().fold((0, 0), |(run, most), c| {
                let run = if c.is_ascii_digit() { run + 1 } else { 0 };
                (run, most.max(run))
            }).1;
            prop_assert!(digits < 25, "a float in full: {text}");
            let documented = hdvib::config::KEY_DOCS
                .iter()
                .any(|d| text.contains(d.key) && (d.key == key || key.starts_with(d.key) || d.key.starts_with(&key)));
            prop_assert!(documented || text.contains(&format!("`{key}`")), "names no documented key {key}: {text}");
        }
    }
}
