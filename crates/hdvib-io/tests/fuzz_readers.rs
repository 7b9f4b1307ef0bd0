//! Fuzzing the signal readers: arbitrary bytes and mutated valid files, as `.npy`, `.csv`,
//! `.wav` and hdvib runs (`run.json` beside its data file). Whatever the input, a reader returns
//! a signal or a one-line error that names the file; it never panics, aborts, hangs or allocates
//! what the file cannot hold (an abort would fail the test binary; a hang would never end it).
//!
//! Cases per property: `PROPTEST_CASES` (default below); `.ci/run` runs the default, which fits
//! its time in both profiles. The seed is proptest's fixed default for reproducibility of a
//! failure (failures persist in `proptest-regressions/`).

use std::path::{Path, PathBuf};

use hdvib_io::read::read_signal;
use proptest::prelude::*;

/// Cases per property unless `PROPTEST_CASES` says otherwise.
const CASES: u32 = 600;

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(CASES);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/readers")
}

/// The valid fixtures of one extension, as bytes.
fn seeds(ext: &str) -> Vec<Vec<u8>> {
    let mut names: Vec<PathBuf> = std::fs::read_dir(fixtures())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some(ext))
        .collect();
    names.sort();
    names.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

/// A byte-level edit of a file.
#[derive(Debug, Clone)]
enum Edit {
    /// Overwrite the byte at this fraction of the length.
    Set(f64, u8),
    /// Insert bytes there.
    Insert(f64, Vec<u8>),
    /// Remove up to this many bytes there.
    Remove(f64, usize),
    /// Cut the file there.
    Truncate(f64),
    /// Overwrite 8 bytes there with an extreme little-endian integer (a header's size field).
    Huge(f64, u64),
}

fn edit() -> impl Strategy<Value = Edit> {
    let at = 0.0..1.0f64;
    prop_oneof![
        (at.clone(), any::<u8>()).prop_map(|(a, b)| Edit::Set(a, b)),
        (at.clone(), prop::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(a, b)| Edit::Insert(a, b)),
        (at.clone(), 1usize..64).prop_map(|(a, n)| Edit::Remove(a, n)),
        at.clone().prop_map(Edit::Truncate),
        (
            at,
            prop_oneof![
                Just(u64::MAX),
                Just(u32::MAX as u64),
                Just(1u64 << 40),
                any::<u64>()
            ]
        )
            .prop_map(|(a, v)| Edit::Huge(a, v)),
    ]
}

fn apply(bytes: &mut Vec<u8>, edits: &[Edit]) {
    for e in edits {
        let pos = |f: f64, len: usize| ((f * len as f64) as usize).min(len);
        match e {
            Edit::Set(f, b) => {
                if !bytes.is_empty() {
                    let i = pos(*f, bytes.len() - 1);
                    bytes[i] = *b;
                }
            }
            Edit::Insert(f, b) => {
                let i = pos(*f, bytes.len());
                bytes.splice(i..i, b.iter().copied());
            }
            Edit::Remove(f, n) => {
                let i = pos(*f, bytes.len());
                let j = (i + n).min(bytes.len());
                bytes.drain(i..j);
            }
            Edit::Truncate(f) => {
                let i = pos(*f, bytes.len());
                bytes.truncate(i);
            }
            Edit::Huge(f, v) => {
                let i = pos(*f, bytes.len());
                let end = (i + 8).min(bytes.len());
                let v = v.to_le_bytes();
                bytes[i..end].copy_from_slice(&v[..end - i]);
            }
        }
    }
}

/// Reads `bytes` as a file named `name` and checks the outcome: a signal with finite samples
/// and a positive rate, or a one-line error naming the file.
fn check(name: &str, bytes: &[u8], channel: Option<&str>, fs: Option<f64>) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    check_path(&path, channel, fs, &[name]);
}

/// As [`check`] for a file on disk; an error names one of `names` (the file, or the data file a
/// manifest points to) or the option at fault.
fn check_path(path: &Path, channel: Option<&str>, fs: Option<f64>, names: &[&str]) {
    match read_signal(path, channel, fs) {
        Ok(s) => {
            assert!(!s.samples.is_empty());
            assert!(s.samples.iter().all(|v| v.is_finite()));
            assert!(s.sample_rate.is_finite() && s.sample_rate > 0.0);
        }
        Err(e) => {
            let text = e.to_string();
            assert!(!text.trim().is_empty());
            assert!(!text.contains('\n'), "a multi-line error: {text:?}");
            assert!(
                names.iter().any(|n| text.contains(n)) || text.starts_with("--fs"),
                "the error names no file: {text}"
            );
        }
    }
}

fn channel() -> impl Strategy<Value = Option<String>> {
    prop_oneof![
        Just(None),
        Just(Some("0".to_string())),
        Just(Some("1".to_string())),
        Just(Some("18446744073709551616".to_string())),
        Just(Some("yf.acc".to_string())),
        "[a-z0-9. ]{0,8}".prop_map(Some),
    ]
}

fn rate() -> impl Strategy<Value = Option<f64>> {
    prop_oneof![
        Just(None),
        Just(Some(51_200.0)),
        Just(Some(1000.0)),
        Just(Some(1e-300)),
        Just(Some(1e300)),
        Just(Some(0.0)),
        Just(Some(f64::NAN)),
    ]
}

const EXTENSIONS: [&str; 4] = ["npy", "csv", "wav", "json"];

/// A Python value nested `depth` deep by the brackets `opens` (cycled: `(`, `[` or `{`, a dict
/// opened as `{'k': `) around `inner`, closed as written (`close` 0), not at all (1) or by the
/// wrong bracket (2).
fn nested(depth: usize, opens: &[u8], close: u8, inner: &str) -> String {
    let mut text = String::new();
    let mut closes = String::new();
    for i in 0..depth {
        let c = opens[i % opens.len()];
        text.push_str(match c {
            b'(' => "(",
            b'[' => "[",
            _ => "{'k': ",
        });
        closes.insert(
            0,
            match (c, close) {
                (b'(', 0) | (b'[', 2) => ')',
                (b'[', 0) | (b'{', 2) => ']',
                _ => '}',
            },
        );
    }
    text.push_str(inner);
    if close != 1 {
        text.push_str(&closes);
    }
    text
}

/// One value of a header: plain, or nested up to 40 deep (a backtracking parser took time
/// exponential in the depth: 24 never finished).
fn header_value(plain: &'static [&'static str]) -> impl Strategy<Value = String> {
    prop_oneof![
        4 => prop::sample::select(plain.to_vec()).prop_map(str::to_string),
        2 => (
            0usize..40,
            prop::collection::vec(prop::sample::select(b"([{".to_vec()), 1..4),
            0u8..3,
            prop::sample::select(plain.to_vec()),
        )
            .prop_map(|(d, opens, close, inner)| nested(d, &opens, close, inner)),
        1 => "[ -~]{0,24}",
    ]
}

prop_compose! {
    /// A `.npy` header's dict text: the three keys (or some of them, repeated, with an extra
    /// key) in any order, odd values and nesting, padded to a long header or not.
    fn npy_header()(
        descr in header_value(&["'<f8'", "'>i2'", "'|u1'", "'<f4'", "'<c16'", "'x'", "3", "None"]),
        fortran in header_value(&["False", "True", "0", "'False'"]),
        shape in header_value(&["(16,)", "(4, 2)", "()", "(-1,)", "(99999999999999999999,)",
                                "[16]", "(16L,)", "(2, 2, 2)", "(16 2)"]),
        extra in header_value(&["None", "'v'", "{}", "()"]),
        keep in prop_oneof![
            2 => Just(vec![0usize, 1, 2]),
            1 => prop::collection::vec(0usize..4, 1..6),
        ],
        pad in prop_oneof![0usize..80, 60_000usize..70_000],
        tail in prop_oneof![3 => Just(String::new()), 1 => "[ -~]{0,4}".boxed()],
    ) -> String {
        let entries = [
            format!("'descr': {descr}"),
            format!("'fortran_order': {fortran}"),
            format!("'shape': {shape}"),
            format!("{extra}: {extra}"),
        ];
        let body: Vec<&str> = keep.iter().map(|&i| entries[i].as_str()).collect();
        format!("{{{}, }}{}{tail}\n", body.join(", "), " ".repeat(pad))
    }
}

proptest! {
    #![proptest_config(config())]

    /// Arbitrary bytes under each extension.
    #[test]
    fn arbitrary_bytes(
        ext in prop::sample::select(EXTENSIONS.to_vec()),
        bytes in prop::collection::vec(any::<u8>(), 0..512),
        ch in channel(),
        fs in rate(),
    ) {
        check(&format!("x.{ext}"), &bytes, ch.as_deref(), fs);
    }

    /// Valid fixtures of each format with byte edits (headers and data alike).
    #[test]
    fn mutated_fixtures(
        ext in prop::sample::select(vec!["npy", "csv", "wav"]),
        seed in any::<prop::sample::Index>(),
        edits in prop::collection::vec(edit(), 1..5),
        ch in channel(),
        fs in rate(),
    ) {
        let seeds = seeds(ext);
        let mut bytes = seed.get(&seeds).clone();
        apply(&mut bytes, &edits);
        check(&format!("x.{ext}"), &bytes, ch.as_deref(), fs);
    }

    /// `.npy` files of generated headers (nested 0 to 40 deep, long, odd dicts) and some data:
    /// each read ends, in a signal or a one-line error (a header parser exponential in the
    /// nesting would never end on the deep ones: the suite would hang).
    #[test]
    fn npy_headers(
        header in npy_header(),
        data in prop_oneof![
            prop::collection::vec(any::<u8>(), 0..64),
            Just((0..16).flat_map(|i| f64::from(i).to_le_bytes()).collect::<Vec<u8>>()),
        ],
        ch in channel(),
    ) {
        let text = header.into_bytes();
        let mut bytes = b"\x93NUMPY".to_vec();
        if let Ok(len) = u16::try_from(text.len()) {
            bytes.extend_from_slice(&[1, 0]);
            bytes.extend_from_slice(&len.to_le_bytes());
        } else {
            bytes.extend_from_slice(&[2, 0]);
            bytes.extend_from_slice(&(text.len() as u32).to_le_bytes());
        }
        bytes.extend_from_slice(&text);
        bytes.extend_from_slice(&data);
        check("h.npy", &bytes, ch.as_deref(), Some(1000.0));
    }

    /// An hdvib run: a manifest with edited text beside a valid or edited data file.
    #[test]
    fn mutated_runs(
        edits in prop::collection::vec(edit(), 0..4),
        data_edits in prop::collection::vec(edit(), 0..3),
        csv in any::<bool>(),
        ch in channel(),
        fs in rate(),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let (data, format) = if csv { ("response.csv", "csv") } else { ("response.npy", "npy") };
        let mut data_bytes = if csv {
            let mut t = String::from("time,yf.acc,xf.acc\n");
            for i in 0..64 {
                t.push_str(&format!("{},{},{}\n", i as f64 / 1000.0, (i as f64).sin(), i));
            }
            t.into_bytes()
        } else {
            let p = dir.path().join("seed.npy");
            let samples: Vec<f64> = (0..128).map(|i| (i as f64 * 0.1).sin()).collect();
            hdvib_io::write::write_npy(&p, &samples, 2).unwrap();
            std::fs::read(&p).unwrap()
        };
        apply(&mut data_bytes, &data_edits);
        std::fs::write(dir.path().join(data), &data_bytes).unwrap();
        let manifest = serde_json::json!({
            "hdvib_version": "0.1.0",
            "sample_rate": 1000.0,
            "samples": 64,
            "channels": [
                {"name": "yf.acc", "quantity": "acceleration", "unit": "m/s^2"},
                {"name": "xf.acc", "quantity": "acceleration", "unit": "m/s^2"}
            ],
            "data": data,
            "format": format,
        });
        let mut text = serde_json::to_vec_pretty(&manifest).unwrap();
        apply(&mut text, &edits);
        let path = dir.path().join("run.json");
        std::fs::write(&path, &text).unwrap();
        check_path(&path, ch.as_deref(), fs, &["run.json", data]);
        check_path(dir.path(), ch.as_deref(), fs, &["run.json", data]);
    }
}
