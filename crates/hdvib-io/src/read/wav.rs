//! WAV files: 8/16/24/32-bit integer PCM and 32-bit float through `hound`, 64-bit float (which
//! `hound` does not read) by a RIFF walk of its own.

use std::fs::File;
use std::io::{self, BufReader, Read, Seek, SeekFrom};
use std::path::Path;

use super::scale::Coding;
use super::{finish, open_nonempty, pick_index, Signal};
use crate::Result;

const WAV_SUPPORTED: &str = "supported: 8/16/24/32-bit integer PCM, 32- and 64-bit float";

/// A WAV file's channel `channel` as a signal at the file's rate, as
/// [`read_signal`](super::read_signal) reads it, and how its samples were coded.
pub(super) fn read_wav(
    path: &Path,
    channel: Option<&str>,
    sample_rate: Option<f64>,
) -> Result<(Signal, Coding)> {
    let shown = path.display();
    let (file, file_len) = open_nonempty(path)?;
    // hound reads everything but 64-bit float; that case is parsed here.
    let mut padded = None;
    if let Ok(layout) = riff_layout(BufReader::new(&file), file_len) {
        if layout.format == WAVE_FORMAT_IEEE_FLOAT && layout.bits == 64 {
            return Ok((
                read_wav_f64(path, &file, &layout, channel, sample_rate)?,
                Coding::FloatWav,
            ));
        }
        check_wav_data_len(path, &layout)?;
        if layout.padded {
            padded = Some(layout);
        }
    }
    let mut file = file;
    let start = padded.as_ref().map_or(0, |l| l.data_offset);
    file.seek(SeekFrom::Start(start))
        .map_err(|e| read_error!("{shown}: cannot read: {e}"))?;
    let input: Box<dyn Read> = match &padded {
        // hound skips a chunk by its size without the pad byte of an odd one: it is given the
        // fmt chunk and the data chunk alone, as a file without other chunks would hold them.
        Some(l) => Box::new(io::Cursor::new(l.plain_header()).chain(BufReader::new(file))),
        None => Box::new(BufReader::new(file)),
    };
    let reader = hound::WavReader::new(input).map_err(|e| match e {
        // hound reports a short read as an `Other` I/O error.
        hound::Error::IoError(io) => {
            read_error!("{shown}: truncated or unreadable WAV header: {io}")
        }
        hound::Error::FormatError(m) => read_error!("{shown}: not a valid WAV file: {m}"),
        hound::Error::Unsupported => {
            read_error!("{shown}: unsupported WAV encoding; {WAV_SUPPORTED}")
        }
        other => read_error!("{shown}: cannot read the WAV file: {other}"),
    })?;
    let spec = reader.spec();
    let nch = usize::from(spec.channels);
    let ch = pick_index(path, channel, nch, "channel")?;
    check_wav_rate(path, spec.sample_rate, sample_rate)?;
    let frames = reader.duration() as usize;
    let capacity = frames.min(file_len as usize);
    let coding = match spec.sample_format {
        hound::SampleFormat::Float => Coding::FloatWav,
        hound::SampleFormat::Int => Coding::Pcm {
            bits: u32::from(spec.bits_per_sample),
        },
    };
    let samples = match spec.sample_format {
        hound::SampleFormat::Float => wav_channel(
            path,
            reader.into_samples::<f32>(),
            nch,
            ch,
            frames,
            capacity,
            f64::from,
        )?,
        hound::SampleFormat::Int => {
            if !matches!(spec.bits_per_sample, 8 | 16 | 24 | 32) {
                fail!(
                    "{shown}: unsupported WAV encoding: {}-bit integer PCM; {WAV_SUPPORTED}",
                    spec.bits_per_sample
                );
            }
            let scale = 1.0 / f64::from(1u32 << (spec.bits_per_sample - 1));
            let mut out = wav_channel(
                path,
                reader.into_samples::<i32>(),
                nch,
                ch,
                frames,
                capacity,
                f64::from,
            )?;
            out.iter_mut().for_each(|v| *v *= scale);
            out
        }
    };
    let signal = finish(
        path,
        samples,
        f64::from(spec.sample_rate),
        format!("channel {ch}"),
        None,
    )?;
    Ok((signal, coding))
}

fn wav_channel<S>(
    path: &Path,
    samples: impl Iterator<Item = hound::Result<S>>,
    nch: usize,
    ch: usize,
    frames: usize,
    capacity: usize,
    conv: fn(S) -> f64,
) -> Result<Vec<f64>> {
    let mut out = Vec::with_capacity(capacity);
    for (i, s) in samples.enumerate() {
        let s = s.map_err(|e| match e {
            hound::Error::IoError(io) => read_error!(
                "{}: truncated or unreadable WAV file: the data chunk declares {frames} frames, \
                 reading frame {} failed: {io}",
                path.display(),
                i / nch
            ),
            other => read_error!(
                "{}: cannot read WAV sample {} of channel {}: {other}",
                path.display(),
                i / nch,
                i % nch
            ),
        })?;
        if i % nch == ch {
            out.push(conv(s));
        }
    }
    Ok(out)
}

/// Refuses a data chunk that runs past the end of the file.
fn check_wav_data_len(path: &Path, l: &RiffLayout) -> Result<()> {
    let held = l.file_len.saturating_sub(l.data_offset);
    if held < l.data_len {
        let frames = match l.block_align {
            0 => String::new(),
            b => format!("{} frames, ", l.data_len / u64::from(b)),
        };
        fail!(
            "{}: truncated WAV file: the data chunk declares {frames}{} bytes, the file holds {held} bytes of it",
            path.display(),
            l.data_len
        );
    }
    Ok(())
}

fn check_wav_rate(path: &Path, rate: u32, given: Option<f64>) -> Result<()> {
    if rate == 0 {
        fail!(
            "{}: corrupt WAV header: a sample rate of 0 Hz",
            path.display()
        );
    }
    if let Some(fs) = given {
        if fs != f64::from(rate) {
            fail!(
                "{}: --fs {fs} disagrees with the file's sample rate of {rate} Hz; omit --fs",
                path.display()
            );
        }
    }
    Ok(())
}

const WAVE_FORMAT_IEEE_FLOAT: u16 = 3;
const WAVE_FORMAT_EXTENSIBLE: u16 = 0xFFFE;
/// The bytes of the KSDATAFORMAT_SUBTYPE GUIDs after their leading format code.
const KSDATAFORMAT_TAIL: [u8; 14] = [
    0x00, 0x00, 0x00, 0x00, 0x10, 0x00, 0x80, 0x00, 0x00, 0xAA, 0x00, 0x38, 0x9B, 0x71,
];

/// What the fmt and data chunks of a RIFF/WAVE file say.
#[derive(Debug)]
struct RiffLayout {
    /// The format code: the fmt tag, or for WAVE_FORMAT_EXTENSIBLE the sub-format's.
    format: u16,
    channels: u16,
    sample_rate: u32,
    block_align: u16,
    bits: u16,
    data_offset: u64,
    data_len: u64,
    file_len: u64,
    /// The fmt chunk's body (its first 40 bytes at most).
    fmt_body: Vec<u8>,
    /// True if a chunk of odd size, followed by its pad byte, comes before the data chunk.
    padded: bool,
}

impl RiffLayout {
    /// A RIFF header, the fmt chunk and the data chunk's header, as in a file without other
    /// chunks: what precedes the data in such a file.
    fn plain_header(&self) -> Vec<u8> {
        let fmt_len = self.fmt_body.len() as u32;
        let data_len = u32::try_from(self.data_len).unwrap_or(u32::MAX);
        let riff_len = (4 + 8 + fmt_len + 8).saturating_add(data_len);
        let mut h = Vec::with_capacity(28 + self.fmt_body.len());
        h.extend_from_slice(b"RIFF");
        h.extend_from_slice(&riff_len.to_le_bytes());
        h.extend_from_slice(b"WAVEfmt ");
        h.extend_from_slice(&fmt_len.to_le_bytes());
        h.extend_from_slice(&self.fmt_body);
        h.extend_from_slice(b"data");
        h.extend_from_slice(&data_len.to_le_bytes());
        h
    }
}

/// Walks the RIFF chunks up to the data chunk.
fn riff_layout(mut r: impl Read + Seek, file_len: u64) -> Result<RiffLayout> {
    let mut head = [0u8; 12];
    r.read_exact(&mut head)
        .map_err(|_| read_error!("truncated RIFF header"))?;
    if &head[..4] != b"RIFF" || &head[8..] != b"WAVE" {
        fail!("not a RIFF/WAVE file");
    }
    let mut pos = 12u64;
    let mut fmt: Option<[u16; 4]> = None;
    let mut fmt_body = Vec::new();
    let mut padded = false;
    let mut rate = 0u32;
    loop {
        let mut chunk = [0u8; 8];
        r.read_exact(&mut chunk)
            .map_err(|_| read_error!("no data chunk"))?;
        let len = u64::from(u32::from_le_bytes([chunk[4], chunk[5], chunk[6], chunk[7]]));
        pos += 8;
        match &chunk[..4] {
            b"fmt " => {
                if len < 16 {
                    fail!("fmt chunk of {len} bytes is too short");
                }
                let mut b = vec![0u8; len.min(40) as usize];
                r.read_exact(&mut b)
                    .map_err(|_| read_error!("truncated fmt chunk"))?;
                let u16_at = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]);
                let mut format = u16_at(0);
                if format == WAVE_FORMAT_EXTENSIBLE {
                    if b.len() < 40 || b[26..40] != KSDATAFORMAT_TAIL {
                        fail!("unknown WAVE_FORMAT_EXTENSIBLE sub-format");
                    }
                    format = u16_at(24);
                }
                rate = u32::from_le_bytes([b[4], b[5], b[6], b[7]]);
                fmt = Some([format, u16_at(2), u16_at(12), u16_at(14)]);
                fmt_body = b;
            }
            b"data" => {
                let Some([format, channels, block_align, bits]) = fmt else {
                    fail!("data chunk before the fmt chunk");
                };
                return Ok(RiffLayout {
                    format,
                    channels,
                    sample_rate: rate,
                    block_align,
                    bits,
                    data_offset: pos,
                    data_len: len,
                    file_len,
                    fmt_body,
                    padded,
                });
            }
            _ => {}
        }
        // Chunks are padded to an even length; the pad byte is not counted in the size.
        padded |= len & 1 == 1;
        pos += len + (len & 1);
        r.seek(SeekFrom::Start(pos))
            .map_err(|e| read_error!("cannot read: {e}"))?;
    }
}

fn read_wav_f64(
    path: &Path,
    file: &File,
    l: &RiffLayout,
    channel: Option<&str>,
    sample_rate: Option<f64>,
) -> Result<Signal> {
    let shown = path.display();
    let nch = usize::from(l.channels);
    if nch == 0 {
        fail!("{shown}: corrupt WAV header: zero channels");
    }
    let block = 8 * nch;
    if usize::from(l.block_align) != block {
        fail!(
            "{shown}: corrupt WAV header: 64-bit float with {nch} channels needs a block align of {block}, the header says {}",
            l.block_align
        );
    }
    let ch = pick_index(path, channel, nch, "channel")?;
    check_wav_rate(path, l.sample_rate, sample_rate)?;
    if !l.data_len.is_multiple_of(block as u64) {
        fail!(
            "{shown}: corrupt WAV file: a data chunk of {} bytes is not a whole number of {block}-byte frames",
            l.data_len
        );
    }
    let frames = l.data_len / block as u64;
    check_wav_data_len(path, l)?;
    let mut r = BufReader::new(file);
    r.seek(SeekFrom::Start(l.data_offset))
        .map_err(|e| read_error!("{shown}: cannot read: {e}"))?;
    // `frames` fits in the file, so in usize.
    let mut out = Vec::with_capacity(frames as usize);
    let mut frame = vec![0u8; block];
    for k in 0..frames {
        r.read_exact(&mut frame)
            .map_err(|e| read_error!("{shown}: cannot read frame {k}: {e}"))?;
        let b = &frame[8 * ch..8 * ch + 8];
        out.push(f64::from_le_bytes([
            b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7],
        ]));
    }
    finish(
        path,
        out,
        f64::from(l.sample_rate),
        format!("channel {ch}"),
        None,
    )
}

#[cfg(test)]
mod tests {
    use std::fs;

    use crate::read::tests::{
        assert_has, close, err, fixture, fixture_err, read, sine, temp_file, truncated,
    };

    #[test]
    fn wav_pcm8_unsigned_is_scaled() {
        let s = read("pcm8.wav", None, None).unwrap();
        assert_eq!(s.sample_rate, 8000.0);
        assert_eq!(s.channel, "channel 0");
        assert_eq!(s.samples.len(), 256);
        for (k, v) in s.samples.iter().enumerate() {
            assert_eq!(*v, (k as f64 - 128.0) / 128.0);
        }
    }

    #[test]
    fn wav_pcm16_and_pcm24_are_scaled() {
        let s = read("pcm16.wav", None, Some(16000.0)).unwrap();
        assert_eq!(s.sample_rate, 16000.0);
        assert_eq!(s.samples.len(), 512);
        assert_eq!(s.samples[0], -1.0);
        for (k, v) in s.samples.iter().enumerate() {
            assert_eq!(*v, (-32768.0 + 128.0 * k as f64) / 32768.0);
        }
        let s = read("pcm24.wav", None, None).unwrap();
        assert_eq!(s.sample_rate, 48000.0);
        assert_eq!(s.samples.len(), 512);
        assert_eq!(s.samples[0], -1.0);
        for (k, v) in s.samples.iter().enumerate() {
            assert_eq!(*v, (-8388608.0 + 32768.0 * k as f64) / 8388608.0);
        }
    }

    #[test]
    fn wav_stereo_channels() {
        let l = read("stereo16.wav", None, None).unwrap();
        let r = read("stereo16.wav", Some("1"), None).unwrap();
        assert_eq!(r.channel, "channel 1");
        assert_eq!(l.sample_rate, 22050.0);
        assert_eq!(l.samples.len(), 300);
        assert_eq!(r.samples.len(), 300);
        for k in 0..300 {
            assert_eq!(l.samples[k], 10.0 * k as f64 / 32768.0);
            assert_eq!(r.samples[k], (-10.0 * k as f64 - 1.0) / 32768.0);
        }
        let e = fixture_err("stereo16.wav", Some("2"), None);
        assert_has(&e, &["stereo16.wav", "no channel '2'", "0, 1"]);
    }

    #[test]
    fn wav_float32_is_unscaled() {
        let s = read("float32.wav", None, None).unwrap();
        assert_eq!(s.sample_rate, 1000.0);
        assert_eq!(s.samples.len(), 500);
        for (k, v) in s.samples.iter().enumerate() {
            assert_eq!(*v, f64::from(sine(k, 1000.0, 50.0, 0.5) as f32));
        }
    }

    #[test]
    fn wav_float64_plain_and_extensible() {
        let s = read("float64.wav", None, Some(1000.0)).unwrap();
        assert_eq!(s.sample_rate, 1000.0);
        assert_eq!(s.samples.len(), 300);
        for (k, v) in s.samples.iter().enumerate() {
            let want = sine(k, 1000.0, 50.0, 0.5) + 0.001 * k as f64;
            assert!(close(*v, want, 1e-12), "sample {k}: {v} vs {want}");
        }
        let l = read("float64_ext.wav", None, None).unwrap();
        let r = read("float64_ext.wav", Some("1"), None).unwrap();
        assert_eq!(l.sample_rate, 2000.0);
        assert_eq!(l.samples.len(), 100);
        for k in 0..100 {
            assert_eq!(l.samples[k], k as f64 / 8.0);
            assert_eq!(r.samples[k], -(k as f64));
        }
        let e = fixture_err("float64_ext.wav", Some("2"), None);
        assert_has(&e, &["no channel '2'", "0, 1"]);
    }

    #[test]
    fn wav_rate_disagreeing_with_fs_is_an_error() {
        for name in ["pcm16.wav", "float64.wav"] {
            let e = fixture_err(name, None, Some(8000.0));
            assert_has(&e, &[name, "--fs 8000 disagrees", "omit --fs"]);
        }
    }

    #[test]
    fn wav_corrupt_files() {
        // PCM data cut short (hound's path).
        let (_d, p) = truncated("pcm16.wav", 44 + 100);
        assert_has(
            &err(&p, None, None),
            &[
                "pcm16.wav",
                "truncated WAV file",
                "512 frames",
                "1024 bytes",
            ],
        );
        // Float64 data cut short (the own parser).
        let (_d, p) = truncated("float64.wav", 1000);
        assert_has(
            &err(&p, None, None),
            &["float64.wav", "truncated WAV file", "300 frames"],
        );
        // Header cut short.
        let (_d, p) = truncated("pcm16.wav", 20);
        assert_has(
            &err(&p, None, None),
            &["pcm16.wav", "truncated or unreadable WAV header"],
        );
        // Not RIFF.
        let (_d, p) = temp_file("junk.wav", b"this is not a wav file at all, not even close");
        assert_has(&err(&p, None, None), &["junk.wav", "not a valid WAV file"]);
        // An unsupported encoding: A-law (format tag 6).
        let mut bytes = fs::read(fixture("pcm8.wav")).unwrap();
        bytes[20] = 6;
        let (_d, p) = temp_file("alaw.wav", &bytes);
        assert_has(
            &err(&p, None, None),
            &["alaw.wav", "unsupported WAV encoding"],
        );
        // Zero frames.
        let mut bytes = fs::read(fixture("pcm16.wav")).unwrap();
        bytes.truncate(44);
        bytes[40..44].copy_from_slice(&0u32.to_le_bytes());
        let (_d, p) = temp_file("silent.wav", &bytes);
        assert_has(&err(&p, None, None), &["silent.wav", "no samples"]);
    }

    /// A chunk of odd size before the data, followed by its RIFF pad byte (not counted in the
    /// size; Python's `wave` reads such a file), is skipped with its pad: the samples are those
    /// of the file without it. Through hound (PCM 8/16/24, float32) and the own parser (float64).
    #[test]
    fn wav_odd_chunk_with_its_pad_byte_is_read() {
        for name in [
            "pcm8.wav",
            "pcm16.wav",
            "pcm24.wav",
            "stereo16.wav",
            "float32.wav",
            "float64.wav",
        ] {
            let plain = fs::read(fixture(name)).unwrap();
            // After the RIFF header and the fmt chunk (its size at bytes 16..20).
            let fmt_len = u32::from_le_bytes([plain[16], plain[17], plain[18], plain[19]]);
            let at = 12 + 8 + fmt_len as usize;
            for odd in [1usize, 5, 33] {
                let mut bytes = plain.clone();
                let mut chunk = b"LIST".to_vec();
                chunk.extend_from_slice(&(odd as u32).to_le_bytes());
                chunk.extend(std::iter::repeat_n(b'x', odd));
                chunk.push(0); // the pad byte
                bytes.splice(at..at, chunk.iter().copied());
                let riff = u32::from_le_bytes([bytes[4], bytes[5], bytes[6], bytes[7]]);
                let riff = riff + chunk.len() as u32;
                bytes[4..8].copy_from_slice(&riff.to_le_bytes());
                let (_d, p) = temp_file(name, &bytes);
                for ch in [None, Some("1")] {
                    let Ok(want) = read(name, ch, None) else {
                        continue; // a mono file's channel 1
                    };
                    let got = crate::read::read_signal(&p, ch, None);
                    let got = got.unwrap_or_else(|e| panic!("{name}, {odd} bytes: {e}"));
                    assert_eq!(got, want, "{name}, a chunk of {odd} bytes, channel {ch:?}");
                }
            }
        }
    }

    #[test]
    fn wav_nan_names_the_sample() {
        let mut bytes = fs::read(fixture("float32.wav")).unwrap();
        let at = bytes.len() - 4 * (500 - 42);
        bytes[at..at + 4].copy_from_slice(&f32::INFINITY.to_le_bytes());
        let (_d, p) = temp_file("inf.wav", &bytes);
        assert_has(
            &err(&p, None, None),
            &["inf.wav", "sample 42", "inf", "finite"],
        );
    }
}
