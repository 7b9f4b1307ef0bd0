//! The measurement chain's sections `[housing]` and `[sensor]` (docs/model.md §14): the housing
//! transfer path from the support forces to the sensor, and the sensor with its noise,
//! anti-alias filter and ADC. They shape only the channel `sensor.acc`; every other channel is
//! the same whatever they hold.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

/// The housing mode driven by the support forces (docs/model.md §14.2): one-way, the housing's
/// motion does not act back on the bodies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Housing {
    /// Natural frequency of the housing mode, Hz (1008: the rig's, paper Fig. 22).
    pub frequency: f64,
    /// Damping ratio ζ of the housing mode, in (0, 1) (0.03, assumed).
    pub damping_ratio: f64,
    /// Modal mass of the housing mode at the sensor, kg (5, assumed).
    pub modal_mass: f64,
}

impl Default for Housing {
    fn default() -> Self {
        Housing {
            // The rig's resonance, paper Fig. 22 (`crate::paper::RIG_RESONANCE_HZ`).
            frequency: 1008.0,
            damping_ratio: 0.03,
            modal_mass: 5.0,
        }
    }
}

/// The accelerometer on the housing and its acquisition (docs/model.md §14.3-§14.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensor {
    /// Angle of the sensor's axis from OX, degrees (90: vertical, the y axis; paper Sec. 6).
    pub angle_deg: f64,
    /// Sensitivity, V per m/s² (1.02 = 10 V/g, a seismic accelerometer, assumed).
    pub sensitivity: f64,
    /// White noise added to the housing's acceleration, one-sided density in (m/s²)/√Hz
    /// (0: none).
    pub noise_density: f64,
    /// Seed of the noise generator (1).
    pub seed: u64,
    /// Order of the Butterworth anti-alias low-pass, 0 = none (6, assumed).
    pub antialias_order: u32,
    /// Cutoff (−3 dB) of the anti-alias filter as a fraction of the sample rate, in (0, 0.5)
    /// (0.4: 20.48 kHz at 51.2 kHz, assumed).
    pub antialias_cutoff: f64,
    /// ADC resolution, bits: 16 or 24 (24); 0 for no ADC (an ideal sensor: `sensor.acc` is the
    /// analog signal, neither quantised nor clipped).
    pub adc_bits: u32,
    /// ADC full scale: the input range is ±`adc_full_scale` volts (0.2, assumed).
    pub adc_full_scale: f64,
}

impl Default for Sensor {
    fn default() -> Self {
        Sensor {
            angle_deg: 90.0,
            sensitivity: 1.02,
            noise_density: 0.0,
            seed: 1,
            antialias_order: 6,
            antialias_cutoff: 0.4,
            adc_bits: 24,
            adc_full_scale: 0.2,
        }
    }
}

/// Most Butterworth order `sensor.antialias_order` accepts.
pub const MAX_ANTIALIAS_ORDER: u32 = 16;

fn in_open_range(key: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), ConfigError> {
    if v > lo && v < hi {
        return Ok(());
    }
    Err(ConfigError::invalid(
        key,
        v,
        format!(
            "must be in ({}, {}){unit}",
            crate::error::number(lo),
            crate::error::number(hi)
        ),
    ))
}

/// The checks of `[housing]` and `[sensor]`: one-line errors naming the key and the valid range.
pub(crate) fn validate(h: &Housing, s: &Sensor) -> Result<(), ConfigError> {
    in_open_range("housing.frequency", h.frequency, 0.0, 1e6, " Hz")?;
    in_open_range("housing.damping_ratio", h.damping_ratio, 0.0, 1.0, "")?;
    in_open_range("housing.modal_mass", h.modal_mass, 0.0, 1e6, " kg")?;
    in_open_range("sensor.angle_deg", s.angle_deg, -360.0, 360.0, " degrees")?;
    in_open_range("sensor.sensitivity", s.sensitivity, 0.0, 1e3, " V per m/s²")?;
    if !(s.noise_density >= 0.0 && s.noise_density < 1e6) {
        return Err(ConfigError::invalid(
            "sensor.noise_density",
            s.noise_density,
            "must be in [0, 1e6) (m/s²)/√Hz (0: no noise)",
        ));
    }
    if s.antialias_order > MAX_ANTIALIAS_ORDER {
        return Err(ConfigError::invalid(
            "sensor.antialias_order",
            s.antialias_order,
            format!("must be in 0..={MAX_ANTIALIAS_ORDER} (0: no anti-alias filter)"),
        ));
    }
    in_open_range(
        "sensor.antialias_cutoff",
        s.antialias_cutoff,
        0.0,
        0.5,
        " of the sample rate (below Nyquist)",
    )?;
    if ![0, 16, 24].contains(&s.adc_bits) {
        return Err(ConfigError::invalid(
            "sensor.adc_bits",
            s.adc_bits,
            "must be 16 or 24 (or 0 for no ADC)",
        ));
    }
    in_open_range("sensor.adc_full_scale", s.adc_full_scale, 0.0, 1e3, " V")
}
