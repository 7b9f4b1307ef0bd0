//! The report page: [`Summary`] and the report's files rendered as one HTML file that links the SVG figures beside it
//! (relative paths, no scripts, no network).

use std::fmt::Write;

use hdvib::reproduce::summary::*;
use hdvib::reproduce::{COMPARE_RANGE_DB, ORDERS, SIDEBANDS};

use super::FileEntry;

/// Escapes text for HTML.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".to_string(), |x| format!("{x:.digits$}"))
}

/// A level in dB, or "exactly 0" for a zero amplitude.
fn db(v: Option<f64>) -> String {
    v.map_or_else(|| "exactly 0".to_string(), |x| format!("{x:.0}"))
}

/// A line's level in dB, "above Nyquist" where the record cannot hold it.
fn db_below_nyquist(v: Option<f64>, above_nyquist: bool) -> String {
    if above_nyquist {
        "above Nyquist".to_string()
    } else {
        db(v)
    }
}

/// A level in dB, or "absent" below the rounding floor.
fn level(v: Option<f64>) -> String {
    v.map_or_else(|| "absent".to_string(), |x| format!("{x:.0}"))
}

fn figure(out: &mut String, src: &str, caption: &str) {
    let _ = writeln!(
        out,
        "<figure><a href=\"{0}\"><img src=\"{0}\" alt=\"{1}\" loading=\"lazy\"></a><figcaption>{1}</figcaption></figure>",
        esc(src),
        esc(caption)
    );
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0;font-size:0.9em}td,th{border:1px solid #ccc;padding:0.25em 0.6em;text-align:right}\
th{background:#f2f2f2}td.l,th.l{text-align:left}tr.assumed td{background:#fff6e0}\
figure{margin:1em 0}img{width:100%;border:1px solid #ddd}figcaption{font-size:0.9em;color:#555}\
.grid{display:grid;grid-template-columns:1fr 1fr;gap:1em}.note{background:#f6f8fa;padding:0.6em 1em;border-left:4px solid #888}";

/// The report page: the summary `s`, the report's `files`, the theory's figures `theory`.
pub fn render(s: &Summary, files: &[FileEntry], theory: &[String], both_scales: bool) -> String {
    let mut o = String::new();
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>hdvib reproduce: the paper's experiments re-run and compared</title><style>{STYLE}</style></head><body>\n"
    );
    let _ = writeln!(
        o,
        "<h1>He et al. (Machines 2025, 13, 1083) and hdvib {}: the paper's experiments re-run and compared</h1>",
        esc(&s.hdvib_version)
    );
    let _ = writeln!(
        o,
        "<p>Mode: <b>{}</b>; wall time {:.1} s. Every number below is in <a href=\"summary.json\">summary.json</a>. \
         The model is docs/model.md's reading of the paper; where the paper gives no value hdvib assumes one (marked in the parameter table). \
         Only the numbers the paper prints are compared with it (What is compared with the paper); the rest of the report checks hdvib against itself and its theory.</p>",
        esc(&s.mode),
        s.wall_time_s
    );

    contents(&mut o);
    compared_section(&mut o, s);
    checks(&mut o, s);
    parameters(&mut o, s);
    theory_section(&mut o, theory);
    stiffness_section(&mut o);
    simulation_section(&mut o, s, both_scales);
    agreement_section(&mut o, s);
    for e in &s.experiments {
        experiment_section(&mut o, e, both_scales);
    }
    peak_table(&mut o, s);
    absent_section(&mut o, s);
    decoupling_section(&mut o, s);
    modes_section(&mut o, s);
    housing_section(&mut o, s);
    origins_section(&mut o, s);
    disagreement_section(&mut o, s, files);
    let _ = writeln!(o, "</body></html>");
    o
}

fn contents(o: &mut String) {
    let _ = writeln!(
        o,
        "<nav><ol><li><a href=\"#compared\">What is compared with the paper</a></li><li><a href=\"#checks\">Internal consistency checks</a></li><li><a href=\"#parameters\">Parameters</a></li>\
         <li><a href=\"#theory\">Theory line spectra (Fig. 10-11)</a></li><li><a href=\"#stiffness\">Contact stiffness (Fig. 12)</a></li>\
         <li><a href=\"#simulation\">Simulated response (Fig. 13-14)</a></li><li><a href=\"#agreement\">Theory vs simulation</a></li>\
         <li><a href=\"#experiments\">Experiments 1-4 (Fig. 17-20)</a></li><li><a href=\"#peaks\">Reported peaks vs hdvib</a></li><li><a href=\"#housing\">Housing sensor (Fig. 21-22)</a></li>\
         <li><a href=\"#absent\">Meshing frequency and odd orders</a></li><li><a href=\"#decoupling\">Decoupling</a></li><li><a href=\"#origins\">Where the carriers come from</a></li>\
         <li><a href=\"#modes\">Modes and the 1008 Hz resonance</a></li><li><a href=\"#disagree\">What disagrees</a></li></ol></nav>"
    );
}

/// An experiment's name, with its tooth counts marked where they are assumed.
fn experiment_name(e: &ExperimentResult) -> String {
    if e.teeth_assumed {
        format!("{} ({}/{} teeth, assumed)", e.preset, e.teeth.0, e.teeth.1)
    } else {
        e.preset.clone()
    }
}

/// "What is compared with the paper": every printed number of the paper beside hdvib's, with
/// its tolerance and source, then what is not compared.
fn compared_section(o: &mut String, s: &Summary) {
    let agree = s.paper_comparisons.iter().filter(|c| c.agrees).count();
    let _ = writeln!(o, "<h2 id=\"compared\">What is compared with the paper</h2><h3>Against the paper</h3>\
        <p>The paper is the independent reference here: every number the paper's text or tables print that an hdvib result can be set beside. \
        Each paper value is read as printed in the text or a table; none is read off a figure. {agree} of {} agree within their tolerance.</p>\
        <table><tr><th class=\"l\">experiment</th><th class=\"l\">quantity</th><th>paper</th><th>hdvib</th><th>|hdvib − paper|</th><th>tolerance</th><th class=\"l\">unit</th><th class=\"l\">agrees</th><th class=\"l\">paper's source (how read)</th><th class=\"l\">why this tolerance</th></tr>",
        s.paper_comparisons.len());
    for c in &s.paper_comparisons {
        let _ = writeln!(
            o,
            "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{:.5}</td><td>{:.2e}</td><td>{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"l\">{} ({})</td><td class=\"l\">{}</td></tr>",
            esc(&c.experiment),
            esc(&c.quantity),
            c.paper,
            c.hdvib,
            (c.hdvib - c.paper).abs(),
            c.tolerance,
            esc(&c.unit),
            if c.agrees { "yes" } else { "<b>no</b>" },
            esc(&c.source),
            esc(&c.read),
            esc(&c.tolerance_reason)
        );
    }
    let _ = writeln!(o, "</table><p>Not compared with the paper:</p><ul>");
    for n in &s.not_compared {
        let _ = writeln!(o, "<li>{}</li>", esc(n));
    }
    let _ = writeln!(o, "</ul>");
}

fn checks(o: &mut String, s: &Summary) {
    let _ = writeln!(o, "<h2 id=\"checks\">Internal consistency checks (hdvib against hdvib)</h2>\
        <p>These compare hdvib with itself or with the theory it implements, not with the paper (for that, see What is compared with the paper above). \
        Each column names what it sets against what.</p>\
        <table><tr><th class=\"l\">experiment</th><th>simulated peaks matched to hdvib's feature lines</th><th>carrier families' share of the simulated energy</th>\
        <th>simulated line at fm (theory: none) [dB]</th><th>simulated odd orders (theory: none) [dB]</th><th>F1 × FRF (theory) vs simulation: median |error| [dB]</th>\
        <th>exact solution (harmonic balance) vs simulation</th><th>yf lines also in xf (theory: all)</th></tr>");
    for e in &s.experiments {
        let _ = writeln!(
            o,
            "<tr><td class=\"l\">{}</td><td>{} / {}</td><td>{:.7}</td><td>{}</td><td>{}</td><td>{:.2}</td><td>{:.1e}</td><td>{:.0} %</td></tr>",
            esc(&experiment_name(e)),
            e.matched,
            e.peaks,
            e.energy_share.carriers,
            db_below_nyquist(e.absent_lines.mesh_db, e.absent_lines.mesh_above_nyquist),
            db(e.absent_lines.odd_order_db),
            e.theory.f1_frf.median_abs_error_db,
            e.theory.time_domain_difference,
            100.0 * e.xy_shared
        );
    }
    let _ = writeln!(o, "</table><p>dB figures are relative to the largest line of the simulated yf acceleration. \"Exact solution vs simulation\" is the largest difference between the time integration and the periodic solution found by harmonic balance, relative to the record's peak. \
        The decoupling of translation and torsion (the 18-state against the 12-state integration) is a check of the same kind (Decoupling).</p>");
}

fn parameters(o: &mut String, s: &Summary) {
    let _ = writeln!(o, "<h2 id=\"parameters\">Parameters (paper Sec. 5.1, Tables 1-4; docs/model.md §7)</h2>\
        <p>The values the exp1 simulation uses (the roller series are those fitted to the roller contact model, as <code>rollers.source = \"model\"</code> makes them). Rows shaded are <b>assumed</b>: the paper does not give them.</p>\
        <table><tr><th class=\"l\">key</th><th class=\"l\">meaning</th><th class=\"l\">value</th><th class=\"l\">unit</th><th class=\"l\">source</th></tr>");
    for p in &s.parameters {
        let _ = writeln!(
            o,
            "<tr{}><td class=\"l\"><code>{}</code></td><td class=\"l\">{}</td><td class=\"l\"><code>{}</code></td><td class=\"l\">{}</td><td class=\"l\">{}</td></tr>",
            if p.assumed { " class=\"assumed\"" } else { "" },
            esc(&p.key),
            esc(&p.meaning),
            esc(&p.value),
            esc(&p.unit),
            esc(&p.source)
        );
    }
    for e in s.experiments.iter().filter(|e| e.teeth_assumed) {
        let _ = writeln!(
            o,
            "<tr class=\"assumed\"><td class=\"l\"><code>drive.flexspline_teeth</code>, <code>drive.circular_spline_teeth</code> ({0})</td>\
             <td class=\"l\">teeth of flexspline and circular spline of {0} ({1})</td><td class=\"l\"><code>{2}</code>, <code>{3}</code></td><td class=\"l\">-</td><td class=\"l\">{4}</td></tr>",
            esc(&e.preset),
            esc(&e.ratio),
            e.teeth.0,
            e.teeth.1,
            esc(&e.teeth_source)
        );
    }
    let _ = writeln!(o, "</table>");
}

fn theory_section(o: &mut String, theory: &[String]) {
    let _ = writeln!(o, "<h2 id=\"theory\">Theory line spectra (Sec. 4.3, Fig. 10-11)</h2>\
        <p>The spectra of docs/model.md §6 for exp1 as line sets: Kfc, E, Xe = E∗S, F1 = Kfc∗Xe (Fig. 10), Kwfy, F2, F3 (Fig. 11). Tables are in <code>theory/</code>.</p><div class=\"grid\">");
    for t in theory {
        figure(o, &format!("theory/{t}"), t);
    }
    let _ = writeln!(o, "</div>");
}

fn stiffness_section(o: &mut String) {
    let _ = writeln!(
        o,
        "<h2 id=\"stiffness\">Contact stiffness (Sec. 3, Fig. 12)</h2><div class=\"grid\">"
    );
    for (f, c) in [
        (
            "stiffness/kwfx_spectrum.svg",
            "kwfx by frequency (Fig. 12a)",
        ),
        (
            "stiffness/kwfy_spectrum.svg",
            "kwfy by frequency (Fig. 12b)",
        ),
        (
            "stiffness/kwftau_spectrum.svg",
            "kwfτ by frequency (Fig. 12c)",
        ),
        (
            "stiffness/tooth_forces.svg",
            "per-tooth mesh forces of the meshing-force model (Fig. 4b)",
        ),
    ] {
        figure(o, f, c);
    }
    let _ = writeln!(
        o,
        "</div><p>All files of <code>hdvib stiffness</code> are in <code>stiffness/</code>.</p>"
    );
}

fn simulation_section(o: &mut String, s: &Summary, both_scales: bool) {
    let Some(e) = s.experiments.first() else {
        return;
    };
    let _ = writeln!(o, "<h2 id=\"simulation\">Simulated response of the EFS (Sec. 5.2, Fig. 13-14)</h2>\
        <p>{}: {} response periods ({:.2} s) after {:.2} s of settling, at {:.0} Hz; {} window (the record holds whole periods, so every line lies on a bin).</p><div class=\"grid\">",
        e.preset, e.record.periods, e.record.duration_s, e.record.settle_s, e.record.sample_rate, esc(&e.record.window));
    if both_scales {
        figure(
            o,
            &format!("{}/spectrum_linear.svg", e.preset),
            "yf acceleration, linear scale, carriers marked (Fig. 13a)",
        );
    }
    figure(
        o,
        &format!("{}/spectrum_log.svg", e.preset),
        "yf acceleration, log scale (Fig. 14)",
    );
    figure(
        o,
        &format!("{}/spectrum_wide_log.svg", e.preset),
        "up to 1.2 × the meshing frequency (Fig. 13b)",
    );
    let _ = writeln!(
        o,
        "</div><table><tr><th>Hz</th><th>amplitude [m/s²]</th><th class=\"l\">line</th></tr>"
    );
    for l in &e.strongest {
        let _ = writeln!(
            o,
            "<tr><td>{:.4}</td><td>{:.4e}</td><td class=\"l\">{}</td></tr>",
            l.hz,
            l.amplitude,
            esc(&l.label)
        );
    }
    let _ = writeln!(o, "</table>");
}

fn agreement_row(o: &mut String, name: &str, a: &hdvib::theory::predict::Agreement) {
    let _ = writeln!(
        o,
        "<td class=\"l\">{name}</td><td>{}</td><td>{}</td><td>{:.2}</td><td>{:.2}</td><td>{:.0} %</td><td>{:.0} %</td><td>{:.7}</td></tr>",
        a.lines,
        a.missing,
        a.median_abs_error_db,
        a.max_abs_error_db,
        100.0 * a.within_1_db,
        100.0 * a.within_3_db,
        a.energy_predicted
    );
}

fn agreement_section(o: &mut String, s: &Summary) {
    let _ = writeln!(o, "<h2 id=\"agreement\">Theory weighted by the model, against the simulation</h2>\
        <p><b>F1 × FRF</b>: the paper's F1 lines (Eq. 34, in x and y, on the EFS and, opposite, on the CS) through the time-averaged model's frequency response. \
        <b>First order</b>: the same with the mesh damping's share of the excitation. Both leave out the feedback of the fluctuating stiffnesses (F2, F3, Eq. 41-42). \
        <b>Exact</b>: the periodic solution of the full time-periodic model by harmonic balance (the first-order response plus every round of feedback). \
        Compared: the simulated lines of yf.acc within {} dB of the largest; \"missing\" lines are those a prediction does not hold at all.</p>\
        <table><tr><th class=\"l\">experiment</th><th class=\"l\">prediction</th><th>lines</th><th>missing</th><th>median |error| [dB]</th><th>max |error| [dB]</th><th>within 1 dB</th><th>within 3 dB</th><th>energy predicted</th></tr>", COMPARE_RANGE_DB);
    for e in &s.experiments {
        let t = &e.theory;
        for (i, (name, a)) in [
            ("F1 × FRF", &t.f1_frf),
            ("first order", &t.first_order),
            ("exact", &t.exact),
        ]
        .into_iter()
        .enumerate()
        {
            if i == 0 {
                let _ = write!(o, "<tr><td class=\"l\" rowspan=\"3\">{}</td>", e.preset);
            } else {
                let _ = write!(o, "<tr>");
            }
            agreement_row(o, name, a);
        }
    }
    let _ = writeln!(o, "</table><table><tr><th class=\"l\">experiment</th><th>harmonic-balance iterations</th><th>time-domain difference to the simulation: exact</th><th>first order</th></tr>");
    for e in &s.experiments {
        let t = &e.theory;
        let _ = writeln!(
            o,
            "<tr><td class=\"l\">{}</td><td>{}</td><td>{:.1e}</td><td>{:.1e}</td></tr>",
            e.preset, t.iterations, t.time_domain_difference, t.first_order_time_difference
        );
    }
    let _ = writeln!(o, "</table><p>The time-domain differences are relative to the record's peak; the exact solution's is the time integration's own error (the configured integrator: EABM6 by default, docs/model.md §9.15).</p>");
    if let Some(e) = s.experiments.first() {
        figure(
            o,
            &format!("{}/theory_vs_simulation_n4.svg", e.preset),
            "the simulated lines around n = 4 (stems) with the F1 × FRF first order and the exact periodic solution (circles)",
        );
        let _ = writeln!(o, "<p>{}'s strongest lines:</p><table><tr><th>Hz</th><th>simulated [m/s²]</th><th>F1 × FRF [m/s²]</th><th>error [dB]</th></tr>", e.preset);
        for p in e.theory.f1_frf.pairs.iter().take(15) {
            let _ = writeln!(
                o,
                "<tr><td>{:.4}</td><td>{:.4e}</td><td>{:.4e}</td><td>{:+.2}</td></tr>",
                p.hz, p.measured, p.predicted, p.error_db
            );
        }
        let _ = writeln!(o, "</table>");
    }
}

fn experiment_section(o: &mut String, e: &ExperimentResult, both_scales: bool) {
    let _ = writeln!(
        o,
        "<h2 id=\"{0}\">{0}: {1} rpm, {2} ({3}/{4} teeth{5})</h2>",
        e.preset,
        e.rpm,
        esc(&e.ratio),
        e.teeth.0,
        e.teeth.1,
        if e.teeth_assumed { ", assumed" } else { "" }
    );
    if e.preset == "exp1" {
        let _ = writeln!(o, "<a id=\"experiments\"></a>");
    }
    let _ = writeln!(
        o,
        "<p>fn = {:.4} Hz (paper {:.2}), fc = {:.5} Hz (paper {:.4}), fm = {:.0} Hz. Record: {} periods, {:.2} s, {} samples; simulated in {:.2} s, periodic solution in {:.2} s. \
         {} of {} peaks matched to feature lines (orders ≤ {}, sidebands ±{}); energy share of the carrier families {:.7}.</p>",
        e.input_hz, e.paper_input_hz, e.output_hz, e.paper_output_hz, e.mesh_hz, e.record.periods, e.record.duration_s, e.record.samples,
        e.simulate_s, e.balance_s, e.matched, e.peaks, ORDERS, SIDEBANDS, e.energy_share.carriers
    );
    let _ = writeln!(o, "<div class=\"grid\">");
    let scale = if both_scales { "linear" } else { "log" };
    figure(
        o,
        &format!("{}/spectrum_{scale}.svg", e.preset),
        "spectrum with the carriers marked",
    );
    for n in [4, 8, 10] {
        figure(
            o,
            &format!("{}/zoom_n{n}_log.svg", e.preset),
            &format!("carriers of n = {n} with their fc sidebands"),
        );
    }
    let _ = writeln!(o, "</div>");
    if !e.unmatched.is_empty() {
        let list: Vec<String> = e
            .unmatched
            .iter()
            .map(|(hz, db)| format!("{hz:.3} Hz ({db:.0} dB)"))
            .collect();
        let _ = writeln!(o, "<p>Unmatched peaks: {}.</p>", list.join(", "));
    }
}

fn peak_table(o: &mut String, s: &Summary) {
    let fits: Vec<&SpeedFit> = s
        .experiments
        .iter()
        .filter_map(|e| e.speed_fit.as_ref())
        .collect();
    let largest = fits
        .iter()
        .map(|f| f.offsets_hz.0.abs().max(f.offsets_hz.1.abs()))
        .fold(0.0, f64::max);
    let offsets = if fits.is_empty() {
        "No reported peaks to compare".to_string()
    } else if fits.iter().all(|f| f.explains) {
        format!("The reported peaks sit up to {largest:.3} Hz from the nominal formulas, and a slightly different input speed explains them (What disagrees)")
    } else {
        format!("The reported peaks sit up to {largest:.3} Hz from the nominal formulas, and no single input speed explains them (What disagrees)")
    };
    let _ = writeln!(o, "<h2 id=\"peaks\">The paper's reported peaks (Sec. 6, docs/model.md §8) against hdvib</h2>\
        <p>The paper reports carriers for Exp. 1 and 2; for Exp. 3 and 4 it says only that they are those of Exp. 1 with other modulation frequencies, so those rows show hdvib's alone. \
        {}; the simulation runs at the nominal speed.</p>\
        <table><tr><th class=\"l\">experiment</th><th class=\"l\">family</th><th>n</th><th>paper [Hz]</th><th>nominal [Hz]</th><th>paper − nominal [Hz]</th><th>hdvib peak [Hz]</th><th>hdvib amplitude [m/s²]</th><th>relative [dB]</th></tr>", offsets);
    for e in &s.experiments {
        for c in &e.carriers {
            let _ = writeln!(
                o,
                "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{:.3}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                esc(&experiment_name(e)), esc(&c.family), c.n, opt(c.paper_hz, 2), c.nominal_hz,
                opt(c.paper_hz.map(|p| p - c.nominal_hz), 3), opt(c.simulated_hz, 3),
                c.simulated_amplitude.map_or("—".to_string(), |a| format!("{a:.3e}")), opt(c.simulated_relative_db, 1)
            );
        }
    }
    let _ = writeln!(o, "</table>");
}

fn absent_section(o: &mut String, s: &Summary) {
    let _ = writeln!(o, "<h2 id=\"absent\">The meshing frequency and the odd orders</h2>\
        <p>The paper measures almost nothing at the meshing frequency nf·fn (the mesh stiffness has no tooth-passing term) and some odd orders of fn (which it blames on imperfect centrosymmetry). \
        The model is centrosymmetric by default.</p><table><tr><th class=\"l\">experiment</th><th>fm [Hz]</th><th>at fm [dB]</th><th>at 2 fm [dB]</th><th>odd orders ≤ 15 fn [dB]</th><th>mesh band energy share</th><th>largest line [m/s²] at [Hz]</th></tr>");
    for e in &s.experiments {
        let a = &e.absent_lines;
        let _ = writeln!(
            o,
            "<tr><td class=\"l\">{}</td><td>{:.0}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.1e}</td><td>{:.3e} at {:.3}</td></tr>",
            e.preset,
            e.mesh_hz,
            db_below_nyquist(a.mesh_db, a.mesh_above_nyquist),
            db_below_nyquist(a.mesh2_db, a.mesh2_above_nyquist),
            db(a.odd_order_db),
            e.energy_share.mesh_band,
            a.largest.0,
            a.largest.1
        );
    }
    let _ = writeln!(o, "</table>");
}

fn decoupling_section(o: &mut String, s: &Summary) {
    let d = &s.decoupling;
    let verdict = if d.coupled_vs_translational == 0.0 {
        "identical to the bit".to_string()
    } else {
        format!(
            "different by {:.2e} m/s² (of a peak {:.2e})",
            d.coupled_vs_translational, d.peak
        )
    };
    let _ = writeln!(o, "<h2 id=\"decoupling\">Decoupling of translation and torsion (Eq. 30)</h2>\
        <p>One response period of exp1 integrated as the full 18-state system (with torsion) and as the 12-state translational system alone: yf.acc is {verdict}. \
        Torsion does not reach the accelerometer's channel, as docs/model.md §5 derives.</p>");
}

fn modes_section(o: &mut String, s: &Summary) {
    let m = &s.modes;
    let _ = writeln!(o, "<h2 id=\"modes\">Modes of the time-averaged model, and the rig's 1008 Hz resonance (Fig. 22)</h2>\
        <table><tr><th>mode</th><th>natural frequency [Hz]</th><th>damping ratio</th><th class=\"l\">dominant DoF</th><th>its energy share</th></tr>");
    for (i, r) in m.modes.iter().enumerate() {
        let _ = writeln!(
            o,
            "<tr><td>{}</td><td>{:.1}</td><td>{:.2e}</td><td class=\"l\">{}</td><td>{:.3}</td></tr>",
            i + 1, r.natural_hz, r.damping_ratio, esc(&r.dominant), r.share
        );
    }
    let _ = writeln!(
        o,
        "</table><p class=\"note\">{}</p><div class=\"grid\">",
        esc(&m.statement)
    );
    figure(
        o,
        "frf_rig.svg",
        "the same below 12 kHz, with the rig's 1008 Hz resonance marked (cf. Fig. 22a)",
    );
    figure(o, "modes/frf.svg", "frequency response of the averaged model (force at yf to acceleration of yf) to 35 kHz, natural frequencies marked");
    let _ = writeln!(o, "</div>");
}

/// How far the lift departs from the housing's |H| in Exp. 1 and 2, in words, from
/// [`HousingPath::lift_error_low_db`] and [`HousingPath::lift_error_high_db`] (every group up to
/// 2 kHz, not only the table's rows).
pub(super) fn lift_statement(s: &Summary) -> String {
    let parts: Vec<String> = s
        .experiments
        .iter()
        .filter(|e| e.preset == "exp1" || e.preset == "exp2")
        .map(|e| {
            let h = &e.housing;
            let split = h.lift_split_order;
            format!(
                "in {}, it follows |H| to within {} dB for n > {split} and departs from it by up to {} dB for n ≤ {split}",
                e.preset,
                opt(h.lift_error_high_db, 2),
                opt(h.lift_error_low_db, 2)
            )
        })
        .collect();
    parts.join("; ")
}

/// Fig. 21-22: the carrier groups of `sensor.acc` against those of `yf.acc` near the housing
/// mode, for Exp. 1 and 2 (the paper's Fig. 21).
fn housing_section(o: &mut String, s: &Summary) {
    let Some(first) = s.experiments.first() else {
        return;
    };
    let h = &first.housing;
    let _ = writeln!(o, "<h2 id=\"housing\">The housing sensor: sidebands swelling near the rig's resonance (Fig. 21-22)</h2>\
        <p>The channel sensor.acc is what an accelerometer on the housing reads (docs/model.md §14): the bodies' support forces along the vertical, \
        which equal minus their inertial forces, drive a housing mode at {:.0} Hz (Fig. 22), damping ratio {} (assumed), and pass a Butterworth \
        anti-alias filter; here the sensor has no ADC (sensor.adc_bits = 0), so that every group can be measured. Per carrier group n fn \
        (its lines within ±fn/2), the level in sensor.acc over that in yf.acc, relative to the median group's (the lift), is set \
        against the housing's |H| (column lift − |H|): {}. The sensor sums the support forces of all bodies while the lift divides by \
        yf.acc alone, so the lift departs from |H| by as much as the support forces' ratio to yf.acc changes from group to group. \
        The groups near the resonance are lifted whatever the speed, the paper's explanation of Fig. 21. Within a group \
        the sideband-to-carrier ratio barely changes: the mode's half-power band ({:.0} Hz) is far wider than a group's sidebands (±6 fc). \
        But the model's own groups fall by about 30 dB per order of fn: near 1008 Hz they are 110-170 dB below the largest in yf.acc, and \
        the lift of at most 1/(2ζ) cannot raise them above a 24-bit ADC's quantisation floor ({:.0} dB re the largest sensor.acc group; \
        rows marked * lie under it, where the paper's DAQ would read that floor). The rig's visible swelling needs content near 1 kHz \
        that the 9-DoF model does not produce.</p>",
        h.housing_hz, h.damping_ratio, lift_statement(s), 2.0 * h.damping_ratio * h.housing_hz, h.adc_floor_db);
    for e in s
        .experiments
        .iter()
        .filter(|e| e.preset == "exp1" || e.preset == "exp2")
    {
        let h = &e.housing;
        let peak = match (h.peak_gain_hz, h.peak_gain_db) {
            (Some(hz), Some(db)) => format!("largest lift {db:.1} dB at {hz:.0} Hz"),
            _ => "no group".to_string(),
        };
        let _ = writeln!(o, "<h3>{} ({} rpm): {peak}</h3><table><tr><th>n</th><th>n fn [Hz]</th>\
            <th>yf.acc group [dB re largest]</th><th>sensor.acc group [dB re largest]</th><th>lift [dB re median]</th>\
            <th>housing |H| [dB re median]</th><th>lift − |H| [dB]</th><th>yf.acc sidebands/carrier [dB]</th><th>sensor.acc sidebands/carrier [dB]</th></tr>",
            esc(&e.preset), e.rpm);
        for g in h.groups.iter().filter(|g| g.hz >= 300.0 && g.hz <= 1700.0) {
            let measured = |v: f64| {
                if g.above_floor {
                    format!("{v:.1}")
                } else {
                    format!("{v:.1}*")
                }
            };
            let _ = writeln!(
                o,
                "<tr><td>{}</td><td>{:.1}</td><td>{:.1}</td><td>{:.1}</td><td>{}</td><td>{:.1}</td><td>{:+.2}</td><td>{:.1}</td><td>{}</td></tr>",
                g.order, g.hz, g.yf_db, g.sensor_db, measured(g.gain_db), g.frf_db, g.lift_minus_frf_db, g.yf_sideband_db, measured(g.sensor_sideband_db)
            );
        }
        let _ = writeln!(o, "</table>");
    }
}

fn origins_section(o: &mut String, s: &Summary) {
    let _ = writeln!(o, "<h2 id=\"origins\">Where the carriers come from</h2>\
        <p>exp1's exact periodic yf acceleration (harmonic balance) with sources of excitation removed: the strongest line of each family (n ≤ 14) relative to the full model's largest line, dB; \"absent\" is below −240 dB (rounding).</p>\
        <table><tr><th class=\"l\">case</th><th class=\"l\">what differs from exp1</th><th>C0 = n fn</th><th>C− = n fn − (n−1) fc</th><th>C+ = n fn − (n+1) fc</th><th>strongest other line</th></tr>");
    for c in &s.carrier_origins {
        let _ = writeln!(
            o,
            "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&c.case),
            esc(&c.changes),
            level(c.c0_db),
            level(c.c_minus_db),
            level(c.c_plus_db),
            level(c.other_db)
        );
    }
    let _ = writeln!(o, "</table>");
}

fn disagreement_section(o: &mut String, s: &Summary, files: &[FileEntry]) {
    let _ = writeln!(
        o,
        "<h2 id=\"disagree\">What disagrees with the paper</h2><ul>"
    );
    for d in &s.disagreements {
        let _ = writeln!(o, "<li>{}</li>", esc(d));
    }
    let _ = writeln!(o, "</ul><h2>Files</h2><ul>");
    for f in files {
        let _ = writeln!(
            o,
            "<li><a href=\"{0}\"><code>{0}</code></a>: {1}</li>",
            esc(&f.name),
            esc(&f.holds)
        );
    }
    let _ = writeln!(o, "</ul>");
}
