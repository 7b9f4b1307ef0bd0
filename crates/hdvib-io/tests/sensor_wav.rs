//! `--wav sensor.acc` as a DAQ writes it (docs/model.md §14.5): int16 or int24 PCM of the ADC's
//! codes, the scale in `run.json`; a round trip gives `sensor.acc` back exactly. Other channels'
//! WAVs stay 32-bit float.

use hdvib::{Channel, Model, Preset, SimOptions};
use hdvib_io::read::read_signal;

mod common;

fn run(bits: u32, wav: Channel, dir: &std::path::Path) -> serde_json::Value {
    let mut config = Preset::Exp1.config();
    config.sensor.adc_bits = bits;
    let model = Model::new(&config).unwrap();
    let options = SimOptions::from(&config.simulation)
        .with_duration(0.01)
        .with_settle(0.05);
    let channels = [Channel::SENSOR, Channel::parse("yf.acc").unwrap()];
    common::run_npy(dir, &model, &options, &channels, Some(wav));
    serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap()
}

#[test]
fn sensor_wav_is_integer_pcm_with_its_scale_in_run_json_and_round_trips() {
    for bits in [16u32, 24] {
        let dir = tempfile::tempdir().unwrap();
        let manifest = run(bits, Channel::SENSOR, dir.path());
        let wav = &manifest["wav"];
        assert_eq!(wav["sample_format"], format!("int{bits}"));
        let per_count = wav["acceleration_per_count"].as_f64().unwrap();
        let volts = wav["volts_per_count"].as_f64().unwrap();
        assert_eq!(volts, 0.2 / (1u64 << (bits - 1)) as f64);
        assert_eq!(per_count, volts / 1.02);
        assert_eq!(
            manifest["stats"]["sensor"]["acceleration_per_count"].as_f64(),
            Some(per_count)
        );
        let reader = hound::WavReader::open(dir.path().join("sensor.acc.wav")).unwrap();
        let spec = reader.spec();
        assert_eq!(spec.bits_per_sample as u32, bits);
        assert_eq!(spec.sample_format, hound::SampleFormat::Int);
        let codes: Vec<i32> = reader.into_samples::<i32>().map(Result::unwrap).collect();
        let recorded = read_signal(dir.path(), Some("sensor.acc"), None).unwrap();
        assert_eq!(codes.len(), recorded.samples.len());
        for (c, v) in codes.iter().zip(&recorded.samples) {
            assert_eq!(
                *c as f64 * per_count,
                *v,
                "the code times the scale is sensor.acc"
            );
        }
        let max = codes.iter().map(|c| c.abs()).max().unwrap();
        println!("int{bits}: largest |code| {max}, {per_count:e} m/s^2 per count");
        assert!(max > 0);
        // The reader brings the codes to m/s^2 by the run.json beside the WAV (exactly: the
        // full scale is a power of two), and a full scale of 1 given reads them as ±1 of it.
        let wav = dir.path().join("sensor.acc.wav");
        let physical = read_signal(&wav, None, None).unwrap();
        assert_eq!(physical.unit.as_deref(), Some("m/s^2"));
        assert_eq!(physical.samples, recorded.samples);
        let fraction = hdvib_io::read::Scaling {
            scale: Some(hdvib_io::read::Scale::FullScale(1.0)),
            ..Default::default()
        };
        let scaled = hdvib_io::read::read_signal_scaled(&wav, None, None, &fraction).unwrap();
        let full = (1u64 << (bits - 1)) as f64;
        for (s, v) in scaled.samples.iter().zip(&recorded.samples) {
            assert_eq!(s * full * per_count, *v);
        }
    }
}

#[test]
fn other_channels_wav_stays_float32() {
    let dir = tempfile::tempdir().unwrap();
    let manifest = run(24, Channel::parse("yf.acc").unwrap(), dir.path());
    assert_eq!(manifest["wav"]["sample_format"], "float32");
    assert!(manifest["wav"].get("acceleration_per_count").is_none());
    let reader = hound::WavReader::open(dir.path().join("yf.acc.wav")).unwrap();
    assert_eq!(reader.spec().sample_format, hound::SampleFormat::Float);
}
