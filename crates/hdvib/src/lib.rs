//! # hdvib: vibration of harmonic drives
//!
//! The dynamic model of He et al., "Unraveling the Vibration Mechanism in Robotic Harmonic Drive"
//! (Machines 2025, 13, 1083), as specified in the project's `MODEL.md`: a 9-DoF lumped-parameter
//! model of the equivalent cam, flexspline and circular spline, excited by a cyclic inertial load
//! through the mesh stiffness and by installation errors, integrated in time and sampled like the
//! paper's accelerometer.
//!
//! - [`parameters`]: every parameter as typed structs, the presets (paper Sec. 5, Table 5);
//! - [`config`]: TOML loading with overrides, and the commented config printout;
//! - [`kinematics`]: input, output and meshing frequencies, the response period;
//! - [`series`], [`excitation`]: kfc(t), efc1/2(t), kwf(t), Tout(t);
//! - [`dynamics`]: the equations of motion (MODEL.md §5);
//! - [`integrate`]: RK4 and Dormand-Prince 5(4) with dense output;
//! - [`modal`]: the time-averaged system (static state, natural frequencies);
//! - [`paper`]: what the paper reports (Table 5, the measured peaks, the rig resonance);
//! - [`simulate`]: the record plan, channels and the sampled response;
//! - [`theory`]: the paper's line-spectrum theory (Sec. 4.3) and its prediction of the response.
//!
//! SI units throughout.
//!
//! ```
//! use hdvib::parameters::Preset;
//! use hdvib::simulate::{simulate, Channel};
//! let mut config = Preset::Exp1.config();
//! config.simulation.duration = Some(0.01);
//! config.simulation.settle = 0.0;
//! let channels = Channel::parse_list("yf.acc").unwrap();
//! let response = simulate(&config, &channels, &mut |_| std::ops::ControlFlow::Continue(())).unwrap();
//! assert_eq!(response.samples(), 512);
//! ```

pub mod analysis;
pub mod config;
pub mod contact;
pub mod dynamics;
pub mod error;
pub mod excitation;
pub mod features;
pub mod integrate;
pub mod kinematics;
pub mod modal;
pub mod paper;
pub mod parameters;
pub mod series;
pub mod signal;
pub mod simulate;
pub mod theory;
mod validate;

pub use error::{ConfigError, IntegrationError, SimulateError};
pub use validate::highest_excitation_hz;

/// The library's version (the crate version).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
