//! `simulate_run` with `repeat_period`: the writer keeps the unit's encoded rows and writes each
//! repeat from them (`Sink::keep_unit`); the files hold what the in-memory record holds.

use hdvib::simulate::{no_progress, Periodicity};
use hdvib::{Channel, Model, Preset, SimOptions};
use hdvib_io::read::read_signal;

mod common;

#[test]
fn a_repeated_run_on_disk_is_the_repeated_record_to_the_bit() {
    let config = Preset::Exp1.config();
    let model = Model::new(&config).unwrap();
    let options = SimOptions {
        repeat_period: Some(Periodicity::default()),
        ..SimOptions::from(&config.simulation).with_periods(2)
    };
    // Both subsystems, and a WAV.
    let channels = Channel::parse_list("yf.acc,tc.vel,xw.disp").unwrap();
    let record = model
        .simulate(&options, &channels, &mut no_progress)
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    common::run_npy(dir.path(), &model, &options, &channels, Some(channels[0]));
    let unit = record.stats.repeated.as_ref().unwrap().unit_samples;
    for name in channels.iter().map(Channel::name) {
        let on_disk = read_signal(dir.path(), Some(&name), None).unwrap().samples;
        let in_memory = record.channel(&name).unwrap();
        assert_eq!(on_disk.len(), 2 * unit);
        assert!(
            on_disk
                .iter()
                .zip(in_memory)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{name}"
        );
    }
    let wav = hound::WavReader::open(dir.path().join("yf.acc.wav")).unwrap();
    let samples: Vec<f32> = wav.into_samples::<f32>().map(Result::unwrap).collect();
    let yf = record.channel("yf.acc").unwrap();
    assert!(samples.iter().zip(yf).all(|(a, b)| *a == *b as f32));
    assert_eq!(samples.len(), yf.len());
}
