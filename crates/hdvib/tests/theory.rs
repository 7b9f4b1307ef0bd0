//! The line-spectrum theory (docs/model.md §6, paper Sec. 4.3) against independent oracles: products
//! in time at random instants, the simulator's own excitations (`Excitation::at`), the feature
//! families, and a small case written out by hand.

mod common;

use std::collections::BTreeSet;
use std::f64::consts::FRAC_PI_2;

use common::Lcg;
use hdvib::excitation::ExcitationState;
use hdvib::features::{feature_lines, Family, FeatureOptions};
use hdvib::lines::{label, Label, LineSpectrum, Origin};
use hdvib::parameters::{RollerSource, StiffnessSeries};
use hdvib::series::FourierSeries;
use hdvib::theory::spectra::{Direction, TheoryOptions, TheorySpectra};
use hdvib::{Config, Model, Preset};
use nalgebra::Complex;

/// A spectrum's name, the spectrum, and the time function it must equal.
type Check<'a> = (&'static str, &'a LineSpectrum, Box<dyn Fn(f64) -> f64 + 'a>);

fn spectra(config: &Config) -> TheorySpectra {
    theory(config, &TheoryOptions::default())
}

fn theory(config: &Config, options: &TheoryOptions) -> TheorySpectra {
    Model::new(config)
        .unwrap()
        .theory(options)
        .expect("theory spectra")
}

fn origins(s: &LineSpectrum) -> BTreeSet<Origin> {
    s.lines.iter().map(|l| l.origin).collect()
}

/// Origins of the positive-frequency half (and DC).
fn positive_origins(s: &LineSpectrum) -> BTreeSet<Origin> {
    s.lines
        .iter()
        .filter(|l| l.hz >= 0.0)
        .map(|l| l.origin)
        .collect()
}

/// Largest |spectrum(t) − f(t)| over `times`, relative to the largest |f(t)|.
fn relative_error(s: &LineSpectrum, f: impl Fn(f64) -> f64, times: &[f64]) -> f64 {
    let (mut err, mut peak) = (0.0f64, 0.0f64);
    for &t in times {
        let v = f(t);
        err = err.max((s.value(t) - v).abs());
        peak = peak.max(v.abs());
    }
    assert!(peak > 0.0, "the oracle is identically zero");
    err / peak
}

/// Random instants in one response period of exp1 (2.02 s).
fn instants(seed: u64, count: usize) -> Vec<f64> {
    let mut g = Lcg(seed);
    (0..count).map(|_| 1.0101 * (g.next() + 1.0)).collect()
}

fn random_series(g: &mut Lcg, fundamental_hz: f64, orders: usize) -> FourierSeries {
    let amps: Vec<f64> = (0..orders).map(|_| g.next()).collect();
    let phases: Vec<f64> = (0..orders).map(|_| 3.1 * g.next()).collect();
    FourierSeries::new(fundamental_hz, g.next(), &amps, &phases)
}

fn assert_conjugate_symmetric(s: &LineSpectrum, what: &str) {
    let scale = s.max_amplitude();
    for l in &s.lines {
        let c = s
            .find(l.origin.conjugate())
            .unwrap_or_else(|| panic!("{what}: {:?} has no conjugate", l.origin));
        assert!(
            (c.hz + l.hz).abs() <= 1e-9 * l.hz.abs().max(1.0),
            "{what}: {:?}",
            l.origin
        );
        assert!(
            (c.amplitude - l.amplitude.conj()).norm() <= 1e-15 * scale,
            "{what}: {:?}",
            l.origin
        );
    }
}

#[test]
fn convolution_is_the_product_in_time() {
    let mut g = Lcg(7);
    let (mut worst, mut worst_assoc) = (0.0f64, 0.0f64);
    for case in 0..20 {
        let (fa, fb) = (1.0 + 40.0 * (g.next() + 1.0), 0.1 + 2.0 * (g.next() + 1.0));
        let a = random_series(&mut g, fa, 1 + case % 7);
        let b = random_series(&mut g, fb, 1 + (case * 3) % 5);
        let (la, lb) = (
            LineSpectrum::from_series(&a, Origin::new(1, 0)),
            LineSpectrum::from_series(&b, Origin::new(0, 1)),
        );
        let product = la.convolve(&lb, 1e-9);
        assert_conjugate_symmetric(&product, "a * b");
        // Instants in [0, 1) s: the argument 2π f t of a 600 Hz line is then rounded to about
        // 1e-13 rad on either side (series recurrence, or one sin_cos per line).
        let times: Vec<f64> = (0..50).map(|_| 0.5 * (g.next() + 1.0)).collect();
        let e = relative_error(&product, |t| a.value(t) * b.value(t), &times);
        worst = worst.max(e);
        // The sum is the sum in time.
        let sum = la.sum(&lb, 1e-9);
        let e = relative_error(&sum, |t| a.value(t) + b.value(t), &times);
        worst = worst.max(e);
        for &t in &times {
            assert!(product.complex_value(t).im.abs() <= 1e-12 * product.value(t).abs().max(1.0));
        }
        // Associativity: (a * b) * c = a * (b * c), line by line (by frequency: these origins
        // are labels only, the random fundamentals are not fn and fc).
        let c = LineSpectrum::from_series(&random_series(&mut g, 3.3, 2), Origin::new(2, 0));
        let left = product.convolve(&c, 1e-9);
        let right = la.convolve(&lb.convolve(&c, 1e-9), 1e-9);
        assert_eq!(left.len(), right.len());
        for (l, r) in left.lines.iter().zip(&right.lines) {
            assert!((l.hz - r.hz).abs() < 1e-9 && l.origin == r.origin);
            let d = (l.amplitude - r.amplitude).norm() / left.max_amplitude();
            worst_assoc = worst_assoc.max(d);
        }
    }
    eprintln!(
        "convolution and sum vs time-domain product: max relative error {worst:.2e}; \
         associativity {worst_assoc:.2e}"
    );
    assert!(worst < 1e-12, "{worst:e}");
    assert!(worst_assoc < 1e-14, "{worst_assoc:e}");
}

#[test]
fn the_merge_tolerance_decides_what_is_one_line() {
    // Two tones 1e-7 Hz apart: one line with a tolerance of 1e-6 Hz, two with 1e-8 Hz.
    let a = LineSpectrum::from_series(
        &FourierSeries::new(10.0, 0.0, &[1.0], &[0.0]),
        Origin::new(1, 0),
    );
    let b = LineSpectrum::from_series(
        &FourierSeries::new(10.0 + 1e-7, 0.0, &[0.5], &[0.0]),
        Origin::new(0, 1),
    );
    let wide = a.sum(&b, 1e-6);
    let narrow = a.sum(&b, 1e-8);
    assert_eq!((wide.len(), narrow.len()), (2, 4));
    // The merged line sums the coefficients and keeps the larger contributor's origin.
    let top = wide.lines.last().unwrap();
    assert_eq!(top.origin, Origin::new(1, 0));
    assert!((top.amplitude - Complex::new(0.75, 0.0)).norm() < 1e-15);
    // Products reaching one frequency by different paths (fn + (fn − fc) + fc vs 2 fn) merge:
    // every exp1 F1 line has a distinct origin and there is one line per origin.
    let t = spectra(&Preset::Exp1.config());
    assert_eq!(origins(&t.f1).len(), t.f1.len());
}

#[test]
fn spectra_equal_the_simulators_excitations_in_time() {
    let mut phased = Preset::Exp1.config();
    phased.mesh.angle = 0.11;
    phased.mesh.series_phase = vec![0.3, -1.1, 2.0, 0.7];
    phased.installation_error.flexspline_phase = (0..10).map(|i| 0.1 + 0.23 * i as f64).collect();
    phased.installation_error.circular_spline_phase = (0..10).map(|i| -0.4 * i as f64).collect();
    phased.installation_error.asymmetry = 0.37;
    phased.rollers.source = RollerSource::Series;
    phased.rollers.y = StiffnessSeries {
        mean: 5e7,
        even_orders: vec![2.9e7, 1e6, 3e5],
        phases: vec![0.2, 0.5, -1.0],
    };
    phased.rollers.x = StiffnessSeries {
        mean: 5e7,
        even_orders: vec![2.9e7, 2e6],
        phases: vec![3.0, -0.5],
    };
    let times = instants(11, 300);
    for (name, config) in [("exp1", Preset::Exp1.config()), ("phased", phased)] {
        let model = Model::new(&config).unwrap();
        let ex = model.excitation();
        let at: Vec<(f64, ExcitationState)> = times.iter().map(|&t| (t, ex.at(t))).collect();
        let x = |t: f64| at.iter().find(|p| p.0 == t).unwrap().1;
        for direction in [Direction::Y, Direction::X] {
            let o = TheoryOptions {
                direction,
                ..TheoryOptions::default()
            };
            let s = model.theory(&o).unwrap();
            let y = direction == Direction::Y;
            let proj = |e: ExcitationState| if y { e.sin_psi } else { e.cos_psi };
            let kwf = |e: ExcitationState| e.roller_stiffness[if y { 1 } else { 0 }];
            let cos2 = |e: ExcitationState| e.cos_psi * e.cos_psi - e.sin_psi * e.sin_psi;
            let c2 = |e: ExcitationState| if y { cos2(e) - 1.0 } else { -cos2(e) - 1.0 };
            let f1 = |e: ExcitationState| e.mesh_stiffness * e.errors.difference * proj(e);
            let checks: [Check; 9] = [
                ("kfc", &s.kfc, Box::new(|t| x(t).mesh_stiffness)),
                ("e", &s.e, Box::new(|t| x(t).errors.difference)),
                ("s", &s.s, Box::new(|t| proj(x(t)))),
                (
                    "xe",
                    &s.xe,
                    Box::new(|t| x(t).errors.difference * proj(x(t))),
                ),
                ("f1", &s.f1, Box::new(|t| f1(x(t)))),
                ("kwf", &s.kwf, Box::new(|t| kwf(x(t)))),
                ("c2", &s.c2, Box::new(|t| c2(x(t)))),
                (
                    "f2",
                    &s.f2,
                    Box::new(|t| x(t).mesh_stiffness * f1(x(t)) * c2(x(t))),
                ),
                ("f3", &s.f3, Box::new(|t| f1(x(t)) * kwf(x(t)))),
            ];
            for (what, spectrum, oracle) in checks {
                let err = relative_error(spectrum, oracle, &times);
                eprintln!(
                    "{name} {}: {what} vs Excitation::at, max error / peak = {err:.2e} ({} lines)",
                    direction.name(),
                    spectrum.len()
                );
                assert!(err < 1e-12, "{name} {what}: {err:e}");
                assert_conjugate_symmetric(spectrum, what);
            }
        }
    }
}

#[test]
fn e_holds_the_odd_orders_of_fn_and_of_fn_minus_fc() {
    let config = Preset::Exp1.config();
    let t = spectra(&config);
    let mut expected = BTreeSet::new();
    for m in (1..=9).step_by(2) {
        for o in [Origin::new(m, 0), Origin::new(m, -m)] {
            expected.insert(o);
            expected.insert(o.conjugate());
        }
    }
    assert_eq!(origins(&t.e), expected);
    // Each odd order m: 2 E_m cos(...) in time, so |c| = E_m.
    let table = &config.installation_error.flexspline;
    for m in (1..=9).step_by(2) {
        for o in [Origin::new(m, 0), Origin::new(m, -m)] {
            let c = t.e.find(o).unwrap().amplitude;
            assert!((c.norm() - table[m as usize]).abs() <= 1e-15 * table[m as usize]);
        }
    }
    // The carriers' frequencies: odd multiples of fn and of fn − fc.
    let one = t.e.one_sided();
    assert!(one.iter().any(|l| (l.hz - 150.0).abs() < 1e-12));
    assert!(one
        .iter()
        .any(|l| (l.hz - 3.0 * (50.0 - 100.0 / 202.0)).abs() < 1e-12));
    assert!(one.iter().all(|l| l.origin.input_order % 2 == 1));
}

#[test]
fn xe_holds_only_the_three_carrier_families() {
    let t = spectra(&Preset::Exp1.config());
    let mut expected = BTreeSet::new();
    // n even: C0 from m = n ± 1 (EFS), C− from m = n − 1, C+ from m = n + 1 (CS), m odd ≤ 9.
    for n in (0..=10i32).step_by(2) {
        if n >= 2 || n == 0 {
            expected.insert(Origin::new(n, 0));
        }
        if n >= 2 {
            expected.insert(Origin::new(n, -(n - 1)));
        }
        // (n = 0: the C+ line at −fc, whose positive-frequency member is (0, 1).)
        if n == 0 {
            expected.insert(Origin::new(0, 1));
        } else if n < 9 {
            expected.insert(Origin::new(n, -(n + 1)));
        }
    }
    assert_eq!(positive_origins(&t.xe), expected);
    assert_eq!(expected.len(), 16);
    for l in t.xe.one_sided() {
        let lab = l.label;
        match lab.family {
            Family::CarrierInput | Family::CarrierMinus | Family::CarrierPlus => {
                assert_eq!(lab.k, 0, "{l:?}");
                assert_eq!(lab.n % 2, 0);
            }
            // n = 0: DC and fc (docs/model.md §6: the CS term at fn − fc shifted by fn).
            Family::OutputHarmonic => assert!(lab.n <= 1, "{l:?}"),
            _ => panic!("Xe line outside the carrier families: {l:?}"),
        }
    }
}

/// F1's origins are Xe's shifted by every sideband |k| ≤ K, and nothing else.
fn check_f1_sidebands(config: &Config, sidebands: i32) -> TheorySpectra {
    let t = spectra(config);
    let mut expected = BTreeSet::new();
    for o in origins(&t.xe) {
        for k in -sidebands..=sidebands {
            expected.insert(o + Origin::new(0, k));
        }
    }
    assert_eq!(origins(&t.f1), expected, "K = {sidebands}");
    for l in t.f1.one_sided() {
        let lab = l.label;
        match lab.family {
            Family::CarrierInput | Family::CarrierMinus | Family::CarrierPlus => {
                assert!(lab.k.abs() <= sidebands, "{l:?}");
                assert_eq!(lab.n % 2, 0);
            }
            Family::OutputHarmonic => assert!(lab.n as i32 <= sidebands + 1, "{l:?}"),
            _ => panic!("F1 line outside the carrier families: {l:?}"),
        }
    }
    // Against the feature list: every listed carrier line that the table's orders (≤ 10, so
    // C+ of n = 10 only through the sidebands of C−) can reach is in F1, and F1 has no other
    // line above 1 Hz.
    let kin = config.kinematics();
    let features = feature_lines(
        &kin,
        FeatureOptions {
            max_order: 10,
            sidebands: sidebands as u32,
            mesh_harmonics: 0,
        },
    );
    let f1_hz: Vec<f64> = t.f1.one_sided().iter().map(|l| l.hz).collect();
    let near = |hz: f64| f1_hz.iter().any(|f| (f - hz).abs() < 1e-9);
    for fl in features.lines.iter().filter(|l| {
        matches!(
            l.family,
            Family::CarrierInput | Family::CarrierMinus | Family::CarrierPlus
        )
    }) {
        // C+ of n = 10 (b = −11 + k) through C− of n = 10 (b = −9 ± K): k ≥ 2 − K.
        let reachable = !(fl.family == Family::CarrierPlus && fl.n == 10 && fl.k < 2 - sidebands);
        assert_eq!(near(fl.hz), reachable, "{fl:?}");
    }
    t
}

#[test]
fn f1_holds_the_carriers_with_their_sidebands() {
    let t = check_f1_sidebands(&Preset::Exp1.config(), 4);
    // Hand count of the positive half (DC included): n = 0: b = 0..5 (6 lines); n = 2: b = −7..4
    // (12); n = 4: −9..4 (14); n = 6: −11..4 (16); n = 8: −13..4 (18); n = 10: −13..4 (18).
    assert_eq!(positive_origins(&t.f1).len(), 84);
    assert_eq!(t.f1.len(), 2 * 84 - 1);
    let mut three = Preset::Exp1.config();
    three.mesh.series = vec![0.5, 0.25, 0.125, 0.0625];
    three.mesh.series_phase = vec![0.4, 0.0, -0.9];
    check_f1_sidebands(&three, 3);
    // The exp1 carriers of n = 4 sit at 200, 198.515, 197.525 Hz.
    for (origin, hz) in [
        (Origin::new(4, 0), 200.0),
        (Origin::new(4, -3), 200.0 - 300.0 / 202.0),
        (Origin::new(4, -5), 200.0 - 500.0 / 202.0),
    ] {
        assert!((t.f1.find(origin).unwrap().hz - hz).abs() < 1e-12);
    }
}

#[test]
fn f2_and_f3_reach_further_within_the_same_families() {
    let t = spectra(&Preset::Exp1.config());
    let max_k = |s: &LineSpectrum| {
        s.one_sided()
            .iter()
            .map(|l| l.label.k.abs())
            .max()
            .unwrap_or(0)
    };
    let max_n = |s: &LineSpectrum| {
        s.lines
            .iter()
            .map(|l| l.origin.input_order.abs())
            .max()
            .unwrap_or(0)
    };
    eprintln!(
        "exp1 lines (two-sided / one-sided): kfc {}/{} e {}/{} xe {}/{} f1 {}/{} kwfy {}/{} f2 {}/{} f3 {}/{}",
        t.kfc.len(), t.kfc.one_sided().len(), t.e.len(), t.e.one_sided().len(),
        t.xe.len(), t.xe.one_sided().len(), t.f1.len(), t.f1.one_sided().len(),
        t.kwf.len(), t.kwf.one_sided().len(), t.f2.len(), t.f2.one_sided().len(),
        t.f3.len(), t.f3.one_sided().len()
    );
    assert_eq!((max_k(&t.f1), max_n(&t.f1)), (4, 10));
    // F2: Kfc twice and C2 (n ± 2); F3: Kwfy's 2 fn (n ± 2). Shifted down by 2 fn, the carriers
    // of n + 2 land on those of n: C0 on C0, C− on C+, and C+ of n + 2 on C+ of n − 2 fc. So F2
    // reaches k = −2 − 8 = −10 (two rounds of Kfc's 4 sidebands) and F3 k = −2 − 4 = −6.
    assert_eq!((max_k(&t.f2), max_n(&t.f2)), (10, 12));
    assert_eq!((max_k(&t.f3), max_n(&t.f3)), (6, 12));
    assert_eq!(
        label(Origin::new(6, -7) + Origin::new(-2, 0)),
        Label {
            family: Family::CarrierPlus,
            n: 4,
            k: -2
        }
    );
    for (name, s) in [("f2", &t.f2), ("f3", &t.f3)] {
        assert!(s.len() > t.f1.len(), "{name}");
        // C2 and Kwfy have a DC term: every F1 line is still there.
        assert!(origins(s).is_superset(&origins(&t.f1)), "{name}");
        for l in s.one_sided() {
            assert_eq!(l.origin.input_order % 2, 0, "{name}: {l:?}");
            assert!(
                matches!(
                    l.label.family,
                    Family::CarrierInput
                        | Family::CarrierMinus
                        | Family::CarrierPlus
                        | Family::OutputHarmonic
                ),
                "{name}: {l:?}"
            );
        }
    }
}

/// One EFS order, kfc with one harmonic, α = 0, kwfy with one order: every line by hand.
#[test]
fn a_small_case_line_by_line() {
    let mut c = Preset::Exp1.config();
    let (e0, e1) = (1e-4, 5e-6);
    c.installation_error.flexspline = vec![e0, e1];
    c.installation_error.flexspline_phase = vec![0.0];
    c.installation_error.circular_spline = vec![0.0];
    c.installation_error.circular_spline_phase = vec![];
    c.mesh.series = vec![0.5, 0.25];
    c.mesh.series_phase = vec![0.0];
    c.mesh.angle = 0.0;
    c.rollers.source = RollerSource::Series;
    let (ky0, ky2) = (5e7, 2e7);
    c.rollers.y = StiffnessSeries {
        mean: ky0,
        even_orders: vec![ky2],
        phases: vec![0.0],
    };
    let t = spectra(&c);
    let (k0, k1) = (0.5 * 241_890.0, 0.25 * 241_890.0);
    let down = -FRAC_PI_2;
    // e = 2 e1 cos θ; xe = e1 sin 2θ; f1 = (k0 + k1 cos φ) e1 sin 2θ; kwfy = ky0 + ky2 cos 2θ;
    // f3 = e1 (k0 + k1 cos φ)(ky0 sin 2θ + ½ ky2 sin 4θ);
    // f2 = e1 kfc² (½ sin 4θ − sin 2θ), kfc² = k0² + k1²/2 + 2 k0 k1 cos φ + ½ k1² cos 2φ
    // (θ = 2π fn t, φ = 2π fc t). One-sided (n, b, amplitude, phase):
    type Expected = Vec<(i32, i32, f64, f64)>;
    let sidebands = |n: i32, centre: f64, first: f64, phase: f64| -> Expected {
        vec![
            (n, -1, first, phase),
            (n, 0, centre, phase),
            (n, 1, first, phase),
        ]
    };
    let cases: [(&str, &LineSpectrum, Expected); 6] = [
        ("e", &t.e, vec![(1, 0, 2.0 * e1, 0.0)]),
        ("xe", &t.xe, vec![(2, 0, e1, down)]),
        ("f1", &t.f1, sidebands(2, k0 * e1, 0.5 * k1 * e1, down)),
        ("kwfy", &t.kwf, vec![(0, 0, ky0, 0.0), (2, 0, ky2, 0.0)]),
        ("f3", &t.f3, {
            let mut v = sidebands(2, e1 * k0 * ky0, 0.5 * e1 * k1 * ky0, down);
            v.extend(sidebands(
                4,
                0.5 * e1 * k0 * ky2,
                0.25 * e1 * k1 * ky2,
                down,
            ));
            v
        }),
        ("f2", &t.f2, {
            let sq = k0 * k0 + 0.5 * k1 * k1;
            let mut v = vec![
                (2, -2, e1 * k1 * k1 / 4.0, FRAC_PI_2),
                (2, -1, e1 * k0 * k1, FRAC_PI_2),
                (2, 0, e1 * sq, FRAC_PI_2),
                (2, 1, e1 * k0 * k1, FRAC_PI_2),
                (2, 2, e1 * k1 * k1 / 4.0, FRAC_PI_2),
            ];
            v.extend([
                (4, -2, e1 * k1 * k1 / 8.0, down),
                (4, -1, 0.5 * e1 * k0 * k1, down),
                (4, 0, 0.5 * e1 * sq, down),
                (4, 1, 0.5 * e1 * k0 * k1, down),
                (4, 2, e1 * k1 * k1 / 8.0, down),
            ]);
            v
        }),
    ];
    let (fin, fout) = (t.input_hz, t.output_hz);
    for (name, spectrum, expected) in cases {
        let one = spectrum.one_sided();
        assert_eq!(one.len(), expected.len(), "{name}: {one:?}");
        for (line, (n, b, amplitude, phase)) in one.iter().zip(&expected) {
            assert_eq!(line.origin, Origin::new(*n, *b), "{name}");
            assert_eq!(line.hz, Origin::new(*n, *b).hz(fin, fout), "{name}");
            assert!(
                (line.amplitude - amplitude).abs() <= 1e-14 * amplitude,
                "{name} {n},{b}: {} vs {amplitude}",
                line.amplitude
            );
            assert!((line.phase_rad - phase).abs() <= 1e-14, "{name} {n},{b}");
        }
    }
    // S and C2 with α = 0: sin θ, and cos 2θ − 1.
    let s = t.s.one_sided();
    assert_eq!(s.len(), 1);
    assert_eq!(
        (s[0].origin, s[0].amplitude, s[0].phase_rad),
        (Origin::new(1, 0), 1.0, down)
    );
    let c2 = t.c2.one_sided();
    assert_eq!(c2.len(), 2);
    assert_eq!(
        (c2[0].amplitude, c2[0].phase_rad),
        (1.0, std::f64::consts::PI)
    );
    assert_eq!(
        (c2[1].origin, c2[1].amplitude, c2[1].phase_rad),
        (Origin::new(2, 0), 1.0, 0.0)
    );
}

#[test]
fn asymmetry_adds_even_error_orders_and_odd_lines() {
    let mut c = Preset::Exp1.config();
    let delta = 0.3;
    c.installation_error.asymmetry = delta;
    let t = spectra(&c);
    let table = &c.installation_error.flexspline;
    // ef1 − ef2 at order m: (a/2)(e^{jφ} − (−1)^m e^{j(φ + mδ)}): |c| = a|cos(mδ/2)| (m odd),
    // a|sin(mδ/2)| (m even); the same for the CS orders of fn − fc.
    for m in 1..=10i32 {
        let a = table[m as usize];
        let half = 0.5 * f64::from(m) * delta;
        let expected = if m % 2 == 1 {
            a * half.cos().abs()
        } else {
            a * half.sin().abs()
        };
        for o in [Origin::new(m, 0), Origin::new(m, -m)] {
            let got =
                t.e.find(o)
                    .unwrap_or_else(|| panic!("order {o:?}"))
                    .amplitude
                    .norm();
            assert!(
                (got - expected).abs() <= 1e-15 * a,
                "{o:?}: {got} vs {expected}"
            );
        }
    }
    // The mean still cancels.
    assert!(t.e.find(Origin::DC).is_none());
    let odd: Vec<_> =
        t.f1.one_sided()
            .into_iter()
            .filter(|l| l.label.family == Family::OddOrder)
            .collect();
    // Even error orders m = 2..10 shifted by ± fn: odd n = 1..11, at n fn (b = 0) and at
    // n fn − (n ∓ 1) fc with their sidebands.
    assert!(!odd.is_empty());
    for n in (1..=11).step_by(2) {
        assert!(odd.iter().any(|l| l.label.n == n), "odd order {n}");
    }
    assert!(odd.iter().any(|l| l.origin == Origin::new(3, 0)));
    assert!(odd.iter().any(|l| l.origin == Origin::new(3, -2)));
    // Without the asymmetry there is none.
    let sym = spectra(&Preset::Exp1.config());
    assert!(sym.f1.lines.iter().all(|l| l.origin.input_order % 2 == 0));
    // The odd lines are small beside the carriers: E's even orders are a sin(mδ/2), m ≥ 2.
    let largest_odd = odd.iter().map(|l| l.amplitude).fold(0.0, f64::max);
    let largest =
        t.f1.one_sided()
            .iter()
            .map(|l| l.amplitude)
            .fold(0.0, f64::max);
    assert!(largest_odd < largest);
}

#[test]
fn x_and_y_share_frequencies() {
    let c = Preset::Exp1.config();
    let y = spectra(&c);
    let x = theory(
        &c,
        &TheoryOptions {
            direction: Direction::X,
            ..TheoryOptions::default()
        },
    );
    assert_eq!(origins(&x.f1), origins(&y.f1));
    assert_eq!(origins(&x.xe), origins(&y.xe));
    // Amplitudes differ.
    let (ax, ay) = (
        x.f1.find(Origin::new(4, 0)).unwrap().amplitude,
        y.f1.find(Origin::new(4, 0)).unwrap().amplitude,
    );
    assert!((ax - ay).norm() > 1e-6 * ay.norm());
    // S in x is cos ψ: amplitude 1, phase −α at fn.
    let s = x.s.one_sided();
    assert!((s[0].phase_rad + c.mesh.angle).abs() < 1e-15);
}
