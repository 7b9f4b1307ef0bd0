//! The comparison with the paper in words: the disagreements of the report, each from its
//! numbers, and the roller orders they cite.

use super::summary::*;
use crate::contact::mesh::mesh_model;
use crate::model::Model;
use crate::series::StiffnessSeries;

/// The nonzero even orders of the resolved roller series of `exp1`.
pub(super) fn roller_orders(exp1: &Model) -> RollerOrders {
    let rollers = exp1.resolution().rollers;
    let nonzero = |s: &StiffnessSeries| -> Vec<u32> {
        (1u32..)
            .zip(&s.even_orders)
            .filter(|(_, a)| **a != 0.0)
            .map(|(i, _)| 2 * i)
            .collect()
    };
    RollerOrders {
        fitted: exp1.config().rollers.orders,
        nonzero_x: nonzero(&rollers.x),
        nonzero_y: nonzero(&rollers.y),
        nonzero_tau: nonzero(&rollers.tau),
    }
}

/// Orders as "2 fn, 4 fn", or "none".
fn orders_text(orders: &[u32]) -> String {
    if orders.is_empty() {
        "no even order".to_string()
    } else {
        let list: Vec<String> = orders.iter().map(|n| format!("{n} fn")).collect();
        list.join(", ")
    }
}

/// Fig. 12's seven even orders against the fitted roller series.
fn roller_statement(r: &RollerOrders, rollers: u32, input_hz: f64) -> String {
    format!(
        "Fig. 12 shows the roller stiffness kwfy with a mean and seven even orders of fn below \
         700 Hz (Sec. 5.1). hdvib fits the roller model with {} even orders (rollers.orders, up to \
         {:.0} Hz at this speed) and finds kwfx with {}, kwfy with {} and kwfτ with {} besides the \
         mean; the other fitted orders are exactly zero for the assumed roller set ({} evenly \
         spaced rollers, docs/model.md §3 and §11 a.7). The paper does not give its roller data, so \
         the model's feedback through the rollers (F3) holds fewer lines than the paper's.",
        r.fitted,
        2.0 * f64::from(r.fitted) * input_hz,
        orders_text(&r.nonzero_x),
        orders_text(&r.nonzero_y),
        orders_text(&r.nonzero_tau),
        rollers,
    )
}

/// Fig. 13b's amplified high-frequency sidebands against the lines of the model near its
/// translational modes.
fn resonant_band_statement(e: &ExperimentResult, modes: &ModalSummary) -> String {
    let b = &e.resonant_band;
    let strongest = match (b.strongest_hz, b.strongest_db) {
        (Some(hz), Some(db)) => {
            format!("its strongest line is at {db:.0} dB relative to the largest, at {hz:.0} Hz")
        }
        _ => "it holds no line at all".to_string(),
    };
    let damping = modes
        .modes
        .iter()
        .filter(|m| m.natural_hz >= b.band_hz.0 && m.natural_hz <= b.band_hz.1)
        .map(|m| m.damping_ratio)
        .fold(f64::INFINITY, f64::min);
    // A line 100 dB below the largest is invisible on any plot of the paper's.
    let visible = b.strongest_db.is_some_and(|db| db > -100.0);
    let verdict = if visible {
        format!("a band of lines like the paper's: {strongest}")
    } else {
        format!(
            "no such band: around its translational modes {strongest}. The resonances lift the \
             lines there, but the lines the feedback carries that high are too weak for the lift \
             to show; the paper's band needs lines or modes the model does not have"
        )
    };
    format!(
        "The paper's Fig. 13b shows the simulated sidebands \"amplified immediately because of the \
         resonant peaks in the frequency response function\" in a high-frequency band (Sec. 5.2). \
         Between 0.9 times the lowest and 1.1 times the highest translational mode of the model \
         ({:.0}-{:.0} Hz, damping ratios from {damping:.1e}) hdvib's {} spectrum has {verdict}.",
        b.band_hz.0, b.band_hz.1, e.preset
    )
}

/// The carriers' origin cases against the paper's Conclusion (2).
fn origin_statement(cases: &[CarrierOrigin]) -> Option<String> {
    let level = |v: Option<f64>| {
        v.map_or("absent (below −240 dB)".to_string(), |db| {
            format!("{db:.0} dB")
        })
    };
    let pair = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (None, None) => "both absent (below −240 dB)".to_string(),
        _ => format!("{} and {}", level(a), level(b)),
    };
    let case = |name: &str| cases.iter().find(|c| c.case == name);
    let (all, constant, no_cs, no_fs) = (
        case("exp1")?,
        case("constant kfc")?,
        case("constant kfc, no CS eccentricity")?,
        case("constant kfc, no FS eccentricity")?,
    );
    let absent = |v: Option<f64>| v.is_none_or(|db| db < -200.0);
    let measured = format!(
        "What the carriers come from, by the model (exp1's exact periodic yf acceleration with \
         sources removed, strongest line per family relative to the full model's largest, table \
         above): with kfc constant they stand at {}, {} and {} (C0, C−, C+); with the circular \
         spline's eccentricity zeroed as well, C0 is {} and C− and C+ are {}; with the \
         flexspline's zeroed instead, C0 is {} and C− and C+ are {}. The strongest line off \
         the carriers is {} with kfc constant and {} with the cyclic kfc(t).",
        level(constant.c0_db),
        level(constant.c_minus_db),
        level(constant.c_plus_db),
        level(no_cs.c0_db),
        pair(no_cs.c_minus_db, no_cs.c_plus_db),
        level(no_fs.c0_db),
        pair(no_fs.c_minus_db, no_fs.c_plus_db),
        level(constant.other_db),
        level(all.other_db),
    );
    let separated = !absent(constant.c0_db)
        && !absent(constant.c_minus_db)
        && !absent(constant.c_plus_db)
        && absent(no_cs.c_minus_db)
        && absent(no_cs.c_plus_db)
        && !absent(no_cs.c0_db)
        && absent(no_fs.c0_db);
    let modulates = all.other_db.unwrap_or(f64::NEG_INFINITY)
        > constant.other_db.unwrap_or(f64::NEG_INFINITY) + 6.0;
    let reading = if separated && modulates {
        "So the carriers come from the eccentricities turning with the mesh direction, C0 from \
         the flexspline's and C∓ from the circular spline's, and need no time-varying load; the \
         cyclic load, through kfc(t), adds the ±k fc sidebands. The paper's Conclusion (2) ties \
         both to the load: \"under time-varying load, the vibration response contains the carrier \
         frequency located at nfn, nfn − (n − 1)fc, and nfn − (n + 1)fc, as well as the modulation \
         frequency of multiple output frequencies\"; in the model the load explains the \
         modulation, not the carriers."
    } else {
        "These cases do not separate the carriers' sources as docs/model.md §6.2 derives (C0 from \
         the flexspline's eccentricity, C∓ from the circular spline's, the sidebands from the \
         cyclic kfc(t)); set them beside the paper's Conclusion (2), which ties carriers and \
         modulation to the time-varying load."
    };
    Some(format!("{measured} {reading}"))
}

/// What disagrees with the paper, from the numbers.
pub(super) fn disagreements(s: &Summary, exp1: &Model) -> Vec<String> {
    let mut out = Vec::new();
    for e in &s.experiments {
        let Some(fit) = &e.speed_fit else { continue };
        let off_simulated = e
            .carriers
            .iter()
            .filter_map(|c| c.simulated_hz.map(|h| (h - c.nominal_hz).abs()))
            .fold(0.0, f64::max);
        let verdict = if fit.explains {
            format!(
                "An input speed of fn = {:.4} Hz ({:+.3} %) explains them to {:.3} Hz: the rig ran \
                 slightly off its nominal speed.",
                fit.fitted_input_hz, fit.change_percent, fit.residual_hz
            )
        } else {
            format!(
                "No single input speed explains the offsets: the best fit, fn = {:.4} Hz \
                 ({:+.3} %), still leaves a peak {:.3} Hz off, more than the printed precision \
                 (0.01 Hz); they look like reading or resolution errors of the measured spectrum, \
                 not a feature of the model.",
                fit.fitted_input_hz, fit.change_percent, fit.residual_hz
            )
        };
        out.push(format!(
            "{}: the paper's carrier peaks lie {:+.3} to {:+.3} Hz from the nominal formulas, \
             hdvib's simulated peaks on them (within {off_simulated:.1e} Hz). {verdict}",
            e.preset, fit.offsets_hz.0, fit.offsets_hz.1
        ));
    }
    let odd = s
        .experiments
        .iter()
        .filter_map(|e| e.absent_lines.odd_order_db)
        .fold(f64::NEG_INFINITY, f64::max);
    out.push(format!(
        "The paper measures lines at odd orders of fn (Sec. 6.1) and blames imperfect \
         centrosymmetry; the model is centrosymmetric by default (installation_error.asymmetry = 0) \
         and its odd orders are at most {odd:.0} dB relative to the largest line, i.e. numerically \
         absent. A nonzero asymmetry puts them back (theory: E gains even orders)."
    ));
    out.push(
        "The paper reports almost nothing at the meshing frequency; the model has exactly no \
         tooth-passing term in kfc(t), so its mesh line is at the rounding floor (table above). \
         Both say the same; the model cannot say how small the measured line is."
            .to_string(),
    );
    if !s.modes.statement.is_empty() {
        out.push(s.modes.statement.clone());
    }
    out.push(roller_statement(
        &s.roller_orders,
        exp1.config().rollers.count,
        exp1.kinematics().input_hz,
    ));
    if let Some(e) = s.experiments.first() {
        out.push(resonant_band_statement(e, &s.modes));
    }
    if let Some(text) = origin_statement(&s.carrier_origins) {
        out.push(text);
    }
    let config = exp1.config();
    if let Ok(m) = mesh_model(&config.mesh_geometry()) {
        out.push(format!(
            "The paper's mesh stiffness kfc = {:.0} N/m, αfc = {:.3} rad and rfc = {:.4} m are used as \
             given (mesh.source = \"given\"). hdvib's meshing-force model (Eq. 1-6) with the assumed \
             pressure angle, zone angles and tooth width gives kfc = {:.3e} N/m, αfc = {:.3} rad, \
             rfc = {:.4} m (mesh.source = \"derived\"): the paper's numbers cannot be recovered from \
             the geometry it prints.",
            config.mesh.stiffness, config.mesh.angle, config.mesh.radius, m.stiffness, m.angle, m.radius
        ));
    }
    out.push(
        "The paper gives its measured amplitudes only as figures; this report compares frequencies \
         and the structure of the spectrum, not measured amplitudes."
            .to_string(),
    );
    out
}
