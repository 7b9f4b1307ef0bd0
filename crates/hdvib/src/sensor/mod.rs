//! The measurement chain of the channel `sensor.acc` (docs/model.md §14): the support forces of
//! the three bodies on the housing, projected on the sensor's axis, drive a housing mode
//! ([`housing`]); its acceleration, with the sensor's noise ([`noise`]), passes the anti-alias
//! filter ([`antialias`]) and the ADC ([`adc`]). One-way: nothing of it acts back on the 9-DoF
//! model, so recording `sensor.acc` leaves every other channel as it is, to the bit.

pub mod adc;
pub mod antialias;
pub mod housing;
pub mod noise;

use serde::{Deserialize, Serialize};

pub use adc::Adc;
pub use housing::{HousingFilter, HousingMode};

use crate::parameters::Config;

/// Time constants `1/(ζ ωh)` of the housing mode the chain runs before the first sample
/// (e^−30 ≈ 1e-13 of its start-up transient left), when the settling is that long.
pub const PREROLL_TIME_CONSTANTS: f64 = 30.0;

/// The measurement chain of a config: its `[housing]`, `[sensor]` and the bodies' supports.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasurementChain {
    /// `(k n, c n)` of each translational DoF in [`crate::dof::Dof::TRANSLATIONAL`] order: its support's
    /// stiffness and damping weighted by the sensor axis' component `n` along it.
    support: [[f64; 2]; 6],
    /// The housing mode.
    pub housing: HousingMode,
    /// The sensor's settings.
    pub sensor: crate::parameters::Sensor,
}

/// What the chain did over a record (in `run.json`'s `stats.sensor`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SensorStats {
    /// Samples run through the chain before the first recorded one (docs/model.md §14.6).
    pub preroll_samples: u64,
    /// Recorded samples the ADC clipped (at a code beyond its full scale, or NaN).
    pub clipped_samples: u64,
    /// The share of the recorded samples the ADC clipped, `clipped_samples / samples recorded`,
    /// 0 to 1 (0 for an empty record). Absent from a `run.json` older than it: read as 0.
    #[serde(default)]
    pub clipped_fraction: f64,
    /// The ADC step, m/s² per count.
    pub acceleration_per_count: f64,
    /// The ADC step, V per count.
    pub volts_per_count: f64,
}

impl MeasurementChain {
    /// The chain of `config` (its values unchecked: [`Config::validate_model`] checks them).
    pub fn new(config: &Config) -> Self {
        let angle = config.sensor.angle_deg.to_radians();
        let (ny, nx) = angle.sin_cos();
        let bodies = [&config.cam, &config.flexspline, &config.circular_spline];
        let support = std::array::from_fn(|j| {
            // Dof::TRANSLATIONAL is [xw, yw, xf, yf, xc, yc].
            let b = bodies[j / 2];
            let (axis, n) = if j % 2 == 0 { (0, nx) } else { (1, ny) };
            [b.support_stiffness[axis] * n, b.support_damping[axis] * n]
        });
        let h = &config.housing;
        MeasurementChain {
            support,
            housing: HousingMode {
                frequency: h.frequency,
                damping_ratio: h.damping_ratio,
                modal_mass: h.modal_mass,
            },
            sensor: config.sensor.clone(),
        }
    }

    /// The force of the supports on the housing along the sensor's axis, N, from the
    /// displacements `q` and velocities `v` of [`crate::dof::Dof::TRANSLATIONAL`]: `Σ (k q + c v) n`.
    pub fn support_force(&self, q: &[f64; 6], v: &[f64; 6]) -> f64 {
        (0..6)
            .map(|j| self.support[j][0] * q[j] + self.support[j][1] * v[j])
            .sum()
    }

    /// The ADC.
    pub fn adc(&self) -> Adc {
        Adc {
            bits: self.sensor.adc_bits,
            full_scale: self.sensor.adc_full_scale,
            sensitivity: self.sensor.sensitivity,
        }
    }

    /// Samples to run before the first recorded one: [`PREROLL_TIME_CONSTANTS`] of the housing
    /// mode at `sample_rate`, at most the `available` samples of the settling.
    pub fn preroll(&self, sample_rate: f64, available: u64) -> u64 {
        let tau =
            1.0 / (self.housing.damping_ratio * std::f64::consts::TAU * self.housing.frequency);
        ((PREROLL_TIME_CONSTANTS * tau * sample_rate).ceil() as u64).min(available)
    }

    /// The chain at `sample_rate`, at rest.
    pub fn stream(&self, sample_rate: f64) -> SensorStream {
        let s = &self.sensor;
        SensorStream {
            housing: self.housing.discretise(sample_rate),
            noise: (s.noise_density > 0.0).then(|| {
                (
                    noise::Gaussian::new(s.seed),
                    s.noise_density * (sample_rate / 2.0).sqrt(),
                )
            }),
            antialias: antialias::SosFilter::new(antialias::butterworth_lowpass(
                s.antialias_order,
                s.antialias_cutoff * sample_rate,
                sample_rate,
            )),
            adc: self.adc(),
            clipped: 0,
            digitised: 0,
        }
    }
}

/// The chain's state over a record: fed the support force sample by sample, it gives the
/// digitised acceleration.
#[derive(Debug, Clone)]
pub struct SensorStream {
    housing: HousingFilter,
    /// The generator and the standard deviation per sample, `n √(fs/2)`.
    noise: Option<(noise::Gaussian, f64)>,
    antialias: antialias::SosFilter,
    adc: Adc,
    clipped: u64,
    /// Samples digitised since the start or [`SensorStream::reset_clipped`].
    digitised: u64,
}

impl SensorStream {
    /// The acceleration the sensor reads at the sample whose support force is `force` (N),
    /// before the ADC: housing, noise, anti-alias filter.
    pub fn analog(&mut self, force: f64) -> f64 {
        let mut a = self.housing.push(force);
        if let Some((g, sigma)) = &mut self.noise {
            a += *sigma * g.sample();
        }
        self.antialias.push(a)
    }

    /// The digitised acceleration (m/s²) at the sample whose support force is `force` (N); the
    /// analog one without an ADC ([`Adc::is_ideal`]).
    pub fn push(&mut self, force: f64) -> f64 {
        let a = self.analog(force);
        self.digitised += 1;
        if self.adc.is_ideal() {
            return a;
        }
        let (code, clipped) = self.adc.code(a);
        self.clipped += u64::from(clipped);
        self.adc.acceleration(code)
    }

    /// Samples clipped so far.
    pub fn clipped(&self) -> u64 {
        self.clipped
    }

    /// Samples digitised so far ([`SensorStream::push`]ed, with or without an ADC).
    pub fn digitised(&self) -> u64 {
        self.digitised
    }

    /// The share of the samples digitised so far that were clipped, 0 to 1 (0 before any).
    pub fn clipped_fraction(&self) -> f64 {
        if self.digitised == 0 {
            0.0
        } else {
            self.clipped as f64 / self.digitised as f64
        }
    }

    /// Forgets the clipped and digitised counts (after the pre-roll).
    pub fn reset_clipped(&mut self) {
        self.clipped = 0;
        self.digitised = 0;
    }
}
