//! The report's comparisons against the paper: every number its text or tables print that an
//! hdvib result can be set beside, each with a stated tolerance, and what the paper shows only
//! as figures (not compared).

use super::summary::*;
use crate::paper::{
    EXPERIMENTS, MESH_HZ_EXP1, PEAK_TOLERANCE_HZ, RIG_RESONANCE_HZ, ROLLER_BAND_HZ,
    ROLLER_ORDERS_BELOW_BAND,
};

/// How every value of [`PaperComparison`] is read.
const PRINTED: &str = "printed as a number";

/// The relative tolerance on the rig's 1008 Hz resonance: the model is not tuned to the rig, so
/// a mode within 1 % of it would count as the same mode.
const RESONANCE_TOLERANCE: f64 = 0.01;

#[allow(clippy::too_many_arguments)]
fn row(
    quantity: String,
    experiment: &str,
    source: &str,
    paper: f64,
    hdvib: f64,
    unit: &str,
    tolerance: f64,
    tolerance_reason: &str,
) -> PaperComparison {
    PaperComparison {
        quantity,
        experiment: experiment.to_string(),
        source: source.to_string(),
        read: PRINTED.to_string(),
        paper,
        hdvib,
        unit: unit.to_string(),
        tolerance,
        tolerance_reason: tolerance_reason.to_string(),
        agrees: (hdvib - paper).abs() <= tolerance,
    }
}

/// The comparisons of `s` (its experiments, modes and roller orders) with the paper's numbers.
pub(super) fn paper_comparisons(s: &Summary) -> Vec<PaperComparison> {
    let mut out = Vec::new();
    for e in &s.experiments {
        let paper = EXPERIMENTS.iter().find(|p| p.preset.name() == e.preset);
        let p = &e.preset;
        out.push(row(
            "input frequency fn".into(),
            p,
            "Table 5",
            e.paper_input_hz,
            e.input_hz,
            "Hz",
            0.005,
            "half the printed precision (0.01 Hz)",
        ));
        out.push(row(
            "output frequency fc".into(),
            p,
            "Table 5",
            e.paper_output_hz,
            e.output_hz,
            "Hz",
            5e-5,
            "half the printed precision (0.0001 Hz)",
        ));
        if let Some(paper) = paper {
            out.push(row(
                "modulation frequency (fc read off the spectrum)".into(),
                p,
                "text, Sec. 6.1",
                paper.modulation_hz,
                e.output_hz,
                "Hz",
                0.005,
                "half the coarsest printed precision (0.01 Hz)",
            ));
        }
        if e.preset == "exp1" {
            out.push(row(
                "meshing frequency".into(),
                p,
                "text, Sec. 6.1",
                MESH_HZ_EXP1,
                e.mesh_hz,
                "Hz",
                0.5,
                "half the printed precision (1 Hz)",
            ));
        }
        for c in &e.carriers {
            if let (Some(paper_hz), Some(sim)) = (c.paper_hz, c.simulated_hz) {
                out.push(row(
                    format!("carrier {}({}), simulated peak", c.family, c.n),
                    p,
                    "text, Sec. 6.1 (peaks of Fig. 17-18)",
                    paper_hz,
                    sim,
                    "Hz",
                    PEAK_TOLERANCE_HZ,
                    "the printed peaks' largest offset from the nominal formulas (0.055 Hz), rounded up",
                ));
            }
        }
    }
    out.push(row(
        "the model's natural frequency nearest the rig's measured resonance".into(),
        "exp1 (model)",
        "text, Sec. 6.2 (Fig. 22a)",
        RIG_RESONANCE_HZ,
        s.modes.nearest_mode_hz,
        "Hz",
        RESONANCE_TOLERANCE * RIG_RESONANCE_HZ,
        "1 %: the same mode (the model is not tuned to the rig)",
    ));
    if let Some(e) = s.experiments.iter().find(|e| e.preset == "exp1") {
        let below = s
            .roller_orders
            .nonzero_y
            .iter()
            .filter(|&&n| f64::from(n) * e.input_hz <= ROLLER_BAND_HZ)
            .count();
        out.push(row(
            format!("even orders of fn in kwfy below {ROLLER_BAND_HZ:.0} Hz (Fig. 12b)"),
            "exp1",
            "text, Sec. 5.1",
            f64::from(ROLLER_ORDERS_BELOW_BAND),
            below as f64,
            "-",
            0.0,
            "a count",
        ));
    }
    out
}

/// What the report does not compare with the paper, and why.
pub(super) fn not_compared() -> Vec<String> {
    [
        "Amplitudes of any line, simulated (Fig. 13-14) or measured (Fig. 16-21): the paper gives \
         them only as plots, and the report reads no value off a figure. The dB levels in this \
         report are hdvib's alone.",
        "The shapes of the spectra and of the sideband clusters (Fig. 10-11, 13-14, 17-20): \
         figures only; the report shows hdvib's beside the figure numbers, without a measure of \
         likeness.",
        "The rig's sidebands swelling near 1000 Hz (Fig. 21): stated in words with no level; the \
         housing section shows what the model's housing sensor gives.",
        "The rig's transfer function (Fig. 22a) beyond its resonance at 1008 Hz: figure only.",
        "The carriers of Exp. 3 and 4: the paper prints none (it says they are those of Exp. 1).",
        "The small line at the meshing frequency and the odd orders of fn (Sec. 6.1): stated in \
         words with no level; set beside the model's in words (The meshing frequency and the \
         odd orders).",
        "The paper's inputs used as given (Tables 1-4, the load of Sec. 5.1, the sampling rate \
         51,200 Hz, the housing mode at 1008 Hz of the sensor channel): a run that uses them \
         cannot test them.",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}
