//! The forward model of a fit: the line amplitudes of one channel in the periodic steady state
//! at constant speed (docs/model.md §16.1), by the harmonic balance of [`Model::steady_state`]
//! on a grid just fine enough for the fitted lines, and for `sensor.acc` the measurement
//! chain's exact sampled response line by line.

use nalgebra::Complex;
use realfft::RealFftPlanner;

use crate::dof::{Channel, Dof, Quantity};
use crate::model::Model;
use crate::parameters::Config;
use crate::sensor::{antialias, MeasurementChain};
use crate::theory::predict::{SteadyStateError, SteadyStateOptions};

/// What a fit can compare: a translational DoF's displacement, velocity or acceleration, or the
/// housing sensor `sensor.acc`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Observed {
    /// A translational DoF (its position in [`Dof::TRANSLATIONAL`]) and the quantity.
    Translation(usize, Quantity),
    /// `sensor.acc` without its noise and ADC.
    Sensor,
}

impl Observed {
    /// The observable of `channel`, or why it cannot be fitted.
    pub fn of(channel: &Channel) -> Result<Observed, String> {
        if channel.is_sensor() {
            return Ok(Observed::Sensor);
        }
        let position = Dof::TRANSLATIONAL.iter().position(|d| *d == channel.dof);
        match (position, channel.quantity) {
            (
                Some(i),
                q @ (Quantity::Displacement | Quantity::Velocity | Quantity::Acceleration),
            ) => Ok(Observed::Translation(i, q)),
            _ => Err(format!(
                "{} cannot be fitted: the steady state is the translational model's; use \
                 sensor.acc or a translational .disp/.vel/.acc channel (e.g. yf.acc)",
                channel.name()
            )),
        }
    }
}

/// One period of the steady response, as lines.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodLines {
    /// Response period T, s.
    pub period: f64,
    /// Amplitude of harmonic `j` of `1/T` (a sinusoid `A cos` reads A), in the channel's unit,
    /// for `j = 0..=N/2`.
    pub amplitude: Vec<f64>,
    /// Points per period used.
    pub points: usize,
}

/// The smallest `2^a 3^b 5^c` at least `n`: a length the FFT handles fast.
pub fn fast_length(n: usize) -> usize {
    let mut m = n.max(2);
    loop {
        let mut r = m;
        for p in [2, 3, 5] {
            while r.is_multiple_of(p) {
                r /= p;
            }
        }
        if r == 1 {
            return m;
        }
        m += 1;
    }
}

/// The lines of `observed` in the steady state of `config` at its constant speed, on at least
/// `min_points` points per period (raised to what the excitations need). `sample_rate` is the
/// record's: the sensor chain's filters are those of a record at that rate.
pub fn period_lines(
    config: &Config,
    observed: Observed,
    min_points: usize,
    sample_rate: f64,
) -> Result<PeriodLines, String> {
    let model = Model::new(config).map_err(|e| e.to_string())?;
    let mut points = fast_length(min_points);
    let state = loop {
        let options = SteadyStateOptions {
            points_per_period: Some(points),
            sample_rate,
            ..SteadyStateOptions::default()
        };
        match model.steady_state(&options) {
            Ok(s) => break s,
            Err(SteadyStateError::TooFewPoints { needed, .. }) if needed > points => {
                points = fast_length(needed);
            }
            Err(e) => return Err(e.to_string()),
        }
    };
    let n = state.points;
    let series: Vec<f64> = match observed {
        Observed::Translation(i, q) => match q {
            Quantity::Displacement => state.displacement[i].clone(),
            Quantity::Velocity => state.velocity[i].clone(),
            _ => state.acceleration[i].clone(),
        },
        Observed::Sensor => {
            let chain = MeasurementChain::new(config);
            (0..n)
                .map(|k| {
                    let q = std::array::from_fn(|d| state.displacement[d][k]);
                    let v = std::array::from_fn(|d| state.velocity[d][k]);
                    chain.support_force(&q, &v)
                })
                .collect()
        }
    };
    let mut planner = RealFftPlanner::<f64>::new();
    let plan = planner.plan_fft_forward(n);
    let mut input = series;
    let mut output = plan.make_output_vec();
    plan.process(&mut input, &mut output)
        .map_err(|e| format!("FFT of the steady state: {e}"))?;
    let period = state.period;
    let gain: Box<dyn Fn(f64) -> f64> = match observed {
        Observed::Translation(..) => Box::new(|_| 1.0),
        Observed::Sensor => {
            let chain = MeasurementChain::new(config);
            let housing = chain.housing.discretise(sample_rate);
            let s = &config.sensor;
            let sections = antialias::butterworth_lowpass(
                s.antialias_order,
                s.antialias_cutoff * sample_rate,
                sample_rate,
            );
            Box::new(move |f: f64| {
                let h: Complex<f64> = housing.response(f, sample_rate);
                h.norm() * antialias::response(&sections, f, sample_rate).norm()
            })
        }
    };
    let amplitude = output
        .iter()
        .enumerate()
        .map(|(j, z)| {
            let scale = if j == 0 || 2 * j == n { 1.0 } else { 2.0 };
            scale * z.norm() / n as f64 * gain(j as f64 / period)
        })
        .collect();
    Ok(PeriodLines {
        period,
        amplitude,
        points: n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_lengths_have_only_small_factors() {
        assert_eq!(fast_length(1), 2);
        assert_eq!(fast_length(7), 8);
        assert_eq!(fast_length(8193), 8640);
        assert_eq!(fast_length(1000), 1000);
    }
}
