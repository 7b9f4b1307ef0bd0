//! Helpers shared by the integration tests.

use std::ops::ControlFlow;
use std::path::Path;

use hdvib::{Channel, Model, SimOptions};
use hdvib_io::manifest::Provenance;
use hdvib_io::run::{simulate_run, DataFormat, Dtype, RunFiles};

/// `simulate_run` of `model` (its config named as preset exp1) with `options` into `dir`:
/// `channels` as float64 npy, `wav` also as WAV, no progress shown.
pub fn run_npy(
    dir: &Path,
    model: &Model,
    options: &SimOptions,
    channels: &[Channel],
    wav: Option<Channel>,
) {
    let files = RunFiles {
        format: DataFormat::Npy,
        wav,
        dtype: Dtype::F64,
        adc: None,
    };
    simulate_run(
        dir,
        model,
        &Provenance::preset("exp1"),
        options,
        channels,
        &files,
        None,
        &mut |_| ControlFlow::Continue(()),
    )
    .unwrap();
}
