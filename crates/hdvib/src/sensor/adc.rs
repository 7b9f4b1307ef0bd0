//! The ADC (docs/model.md §14.5): the sensor's voltage `S a` rounded to the step
//! `q = FS / 2^(bits−1)` and clipped to the codes `−2^(bits−1) ..= 2^(bits−1) − 1`.

use serde::Serialize;

/// An ADC behind a sensor of some sensitivity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Adc {
    /// Resolution, bits (16 or 24; 0: no ADC, see [`Adc::is_ideal`]).
    pub bits: u32,
    /// Full scale: the input range is ±`full_scale` V.
    pub full_scale: f64,
    /// The sensor's sensitivity, V per m/s².
    pub sensitivity: f64,
}

impl Adc {
    /// Whether there is no ADC (`bits = 0`): the sensor's signal is recorded as it is.
    pub fn is_ideal(&self) -> bool {
        self.bits == 0
    }

    /// The step `q = FS / 2^(bits−1)`, V per count (0 without an ADC).
    pub fn volts_per_count(&self) -> f64 {
        if self.is_ideal() {
            return 0.0;
        }
        self.full_scale / (1u64 << (self.bits - 1)) as f64
    }

    /// The step in acceleration, `q / S`, m/s² per count.
    pub fn acceleration_per_count(&self) -> f64 {
        self.volts_per_count() / self.sensitivity
    }

    /// The largest code, `2^(bits−1) − 1` (the smallest is `−2^(bits−1)`; 0 without an ADC).
    pub fn max_code(&self) -> i32 {
        if self.is_ideal() {
            return 0;
        }
        ((1u64 << (self.bits - 1)) - 1) as i32
    }

    /// The code of acceleration `a` (m/s²), and whether it was clipped.
    pub fn code(&self, a: f64) -> (i32, bool) {
        let max = self.max_code() as f64;
        let c = (self.sensitivity * a / self.volts_per_count()).round();
        if c > max {
            (self.max_code(), true)
        } else if c < -max - 1.0 {
            (-self.max_code() - 1, true)
        } else if c.is_nan() {
            (0, true)
        } else {
            (c as i32, false)
        }
    }

    /// The acceleration of `code`, m/s².
    pub fn acceleration(&self, code: i32) -> f64 {
        code as f64 * self.acceleration_per_count()
    }
}
