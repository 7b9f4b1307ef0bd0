//! The largest magnitudes a config accepts, by kind: far beyond any harmonic drive, and low
//! enough that the model's products stay finite (a mesh stiffness of 1e308 N/m would make the
//! averaged model infinite).
//!
//! The config checks (`parameters`), the feature-frequency and analysis checks use them.

/// Teeth on either part.
pub const TEETH: u32 = 10_000;
/// Input speed, rpm.
pub const SPEED_RPM: f64 = 1e6;
/// Slowest input speed, rpm: slower, the response period `p/fn` (101 turns of the wave for exp1)
/// is longer than any record could be, and sizes derived from it overflow.
pub const MIN_SPEED_RPM: f64 = 1e-3;
/// Torques, N·m.
pub const TORQUE: f64 = 1e7;
/// Masses, kg, and inertias, kg·m².
pub const MASS: f64 = 1e6;
/// Stiffnesses, N/m or N·m/rad.
pub const STIFFNESS: f64 = 1e14;
/// Damping coefficients, N·s/m or N·m·s/rad, and damping ratios.
pub const DAMPING: f64 = 1e10;
/// Lengths, m.
pub const LENGTH: f64 = 10.0;
/// Installation error amplitudes, m.
pub const ERROR: f64 = 0.1;
/// Orders of a series (installation errors, kfc(t), roller stiffness, the roller fit).
pub const ORDERS: usize = 1000;
/// Rollers of the bearing.
pub const ROLLERS: u32 = 1000;
/// Cases of a sweep.
pub const SWEEP_CASES: usize = 100_000;
/// Most faults in the `[[faults]]` list: each adds a source evaluated at every instant.
pub const FAULTS: usize = 64;
