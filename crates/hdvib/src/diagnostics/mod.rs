//! The gear-diagnostics toolbox (docs/model.md §17): one file per method.
//!
//! - [`tsa`]: time-synchronous averaging of a shaft and its derived signals (regular, residual,
//!   difference);
//! - [`gear_metrics`]: the gear condition indicators of the TSA (FM0, FM4, M6A, M8A, NA4, NB4,
//!   energy ratio, sideband level factor and index);
//! - [`speed_track`]: the instantaneous speed of a record without a tachometer, from an
//!   order's ridge in the spectrogram refined by its phase;
//! - [`vold_kalman`]: the second-generation Vold-Kalman order-tracking filter, several orders
//!   at once with a banded solver; [`order_maps`]: the rpm-order and rpm-frequency maps.

pub mod gear_metrics;
pub mod order_maps;
pub mod speed_track;
pub mod tsa;
pub mod vold_kalman;
