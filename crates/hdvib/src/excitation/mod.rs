//! The model's excitations as functions of time (docs/model.md §2-§5), one component per source.
//!
//! An [`Excitation`] is the phase of the drive (the angles of fn and fc, docs/model.md §1), the
//! direction ψ = 2π fn t − αfc of the mesh force, and a list of [`Source`]s, each in a file of
//! its own:
//!
//! - [`MeshStiffness`] (`mesh_stiffness.rs`): kfc(t) (paper Eq. 8 with Sec. 5.1's printed series);
//! - [`Eccentricity`] (`eccentricity.rs`): the installation errors of one part, the flexspline's
//!   (fundamental fn) or the circular spline's (fn − fc), in both meshing zones (Eq. 17-26);
//! - [`RollerStiffness`] (`roller_stiffness.rs`): kwfx, kwfy, kwfτ (Eq. 16);
//! - [`OutputLoad`] and [`InputTorque`] (`load.rs`): Tout(t) and Tin.
//!
//! A source adds its values into the [`Slot`]s it feeds (kfc, the zone difference and sum of the
//! errors, the three roller stiffnesses, the two torques) at one instant ([`Source::add_at`]) or
//! at a block of instants on a uniform grid ([`Source::add_on`], the integrators' fast path), and
//! gives its lines in each slot for the theory of the spectrum ([`Source::lines`]). Sources of
//! the same slot add up in the order they are registered. A new source (a speed profile's load,
//! a tooth defect, a bearing fault) is one new file implementing [`Source`] plus its
//! registration where the model is built ([`crate::Model::new`]).
//!
//! The accumulators start at −0.0, the exact additive identity of IEEE arithmetic
//! (`−0.0 + x == x` for every x, including +0.0), so a slot fed by one source holds that source's
//! value to the bit.

mod eccentricity;
mod load;
mod mesh_stiffness;
mod roller_stiffness;
pub mod speed;
#[cfg(test)]
mod tests;

pub use eccentricity::{Eccentricity, MeshErrors};
pub use load::{InputTorque, LoadKind, OutputLoad};
pub use mesh_stiffness::MeshStiffness;
pub use roller_stiffness::RollerStiffness;
pub use speed::{Move, MoveShape, SpeedProfile, TimeTable};

use std::f64::consts::TAU;
use std::fmt;
use std::sync::Arc;

use crate::lines::LineSpectrum;

/// Which parts of the model an evaluation of the excitations serves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Parts {
    /// Translation: needs ψ, kfc, efc1 − efc2 and its rate, kwfx, kwfy.
    pub translation: bool,
    /// Torsion: needs kfc, efc1 + efc2 and its rate, kwfτ, the loads.
    pub torsion: bool,
}

impl Parts {
    /// Both parts.
    pub const ALL: Parts = Parts {
        translation: true,
        torsion: true,
    };
    /// Translation only.
    pub const TRANSLATION: Parts = Parts {
        translation: true,
        torsion: false,
    };
    /// Torsion only.
    pub const TORSION: Parts = Parts {
        translation: false,
        torsion: true,
    };
}

/// A time-dependent input of the equations of motion that sources feed (a field of
/// [`ExcitationState`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Slot {
    /// kfc(t), N/m.
    MeshStiffness,
    /// `efc1 − efc2` and its rate, m and m/s: drives translation (needed by [`Parts::translation`]).
    ErrorDifference,
    /// `efc1 + efc2` and its rate, m and m/s: drives torsion (needed by [`Parts::torsion`]).
    ErrorSum,
    /// kwfx(t), N/m.
    RollerX,
    /// kwfy(t), N/m.
    RollerY,
    /// kwfτ(t), N/m (acting at rwf).
    RollerTau,
    /// Tout(t), N·m.
    OutputTorque,
    /// Tin(t), N·m.
    InputTorque,
    /// Half the difference of the two meshing zones' stiffnesses `(k1 − k2)/2`, N/m: 0 for a
    /// centrosymmetric drive; a local tooth or flexspline defect makes it vary, which couples
    /// translation and torsion (docs/model.md §13.2).
    MeshStiffnessDifference,
    /// A force `[Fx, Fy]` between the cam and the flexspline, N, acting `+F` on the flexspline
    /// and `−F` on the cam: the unbalanced preload of rollers over a bearing defect or a crack
    /// (docs/model.md §13.4).
    RollerForce,
}

/// Cosines and sines `(cos, sin)` of the drive's phase angles at one instant (docs/model.md §1).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Phases {
    /// θn = 2π fn t: the wave generator (input) angle.
    pub input: (f64, f64),
    /// θn itself, rad (unwrapped): for the sources whose angles are not multiples of θn and θc
    /// (a bearing's cage).
    pub input_angle: f64,
    /// θc = 2π fc t: the output (circular spline) angle.
    pub output: (f64, f64),
    /// θn − θc: the wave relative to the circular spline (fundamental fn − fc).
    pub relative: (f64, f64),
    /// 2θn: the fundamental of the roller stiffness series.
    pub double_input: (f64, f64),
}

impl Phases {
    /// The phases whose input angle has `(cos, sin)` = `(cn, sn)` and output angle `(co, so)`:
    /// θn − θc by the subtraction formulas, 2θn by the double-angle ones (no further `sin_cos`).
    #[inline(always)]
    pub fn from_angles(input_angle: f64, (cn, sn): (f64, f64), (co, so): (f64, f64)) -> Self {
        Phases {
            input: (cn, sn),
            input_angle,
            output: (co, so),
            relative: (cn * co + sn * so, sn * co - cn * so),
            double_input: (cn * cn - sn * sn, 2.0 * sn * cn),
        }
    }
}

/// Instants evaluated together by [`Excitation::on_grid`].
pub const BLOCK: usize = 32;

/// The phases of a block of up to [`BLOCK`] instants, as arrays (structure of arrays, so that a
/// source's work vectorises across the instants). Entries `..len` are valid.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseBlock {
    /// Number of valid instants.
    pub len: usize,
    /// cos θn.
    pub input_cos: [f64; BLOCK],
    /// sin θn.
    pub input_sin: [f64; BLOCK],
    /// θn, rad.
    pub input_angle: [f64; BLOCK],
    /// cos θc.
    pub output_cos: [f64; BLOCK],
    /// sin θc.
    pub output_sin: [f64; BLOCK],
    /// cos (θn − θc).
    pub relative_cos: [f64; BLOCK],
    /// sin (θn − θc).
    pub relative_sin: [f64; BLOCK],
    /// cos 2θn.
    pub double_cos: [f64; BLOCK],
    /// sin 2θn.
    pub double_sin: [f64; BLOCK],
}

impl PhaseBlock {
    fn new(len: usize) -> Self {
        let z = [0.0; BLOCK];
        PhaseBlock {
            len,
            input_cos: z,
            input_sin: z,
            input_angle: z,
            output_cos: z,
            output_sin: z,
            relative_cos: z,
            relative_sin: z,
            double_cos: z,
            double_sin: z,
        }
    }

    /// Instant `p` has the phases of [`Phases::from_angles`].
    #[inline(always)]
    fn set(&mut self, p: usize, input_angle: f64, input: (f64, f64), output: (f64, f64)) {
        let ph = Phases::from_angles(input_angle, input, output);
        self.input_angle[p] = input_angle;
        (self.input_cos[p], self.input_sin[p]) = ph.input;
        (self.output_cos[p], self.output_sin[p]) = ph.output;
        (self.relative_cos[p], self.relative_sin[p]) = ph.relative;
        (self.double_cos[p], self.double_sin[p]) = ph.double_input;
    }
}

/// The values of every slot at a block of instants, filled by the sources (structure of arrays).
/// Entries `..len` are valid; every accumulator starts at −0.0.
#[derive(Debug, Clone, PartialEq)]
pub struct StateBlock {
    /// Number of valid instants.
    pub len: usize,
    /// kfc, N/m.
    pub mesh_stiffness: [f64; BLOCK],
    /// `efc1 − efc2`, m.
    pub error_difference: [f64; BLOCK],
    /// Its rate, m/s.
    pub error_difference_rate: [f64; BLOCK],
    /// `efc1 + efc2`, m.
    pub error_sum: [f64; BLOCK],
    /// Its rate, m/s.
    pub error_sum_rate: [f64; BLOCK],
    /// `[kwfx, kwfy, kwfτ]`, N/m.
    pub roller_stiffness: [[f64; BLOCK]; 3],
    /// Tout, N·m.
    pub output_torque: [f64; BLOCK],
    /// Tin, N·m.
    pub input_torque: [f64; BLOCK],
    /// `(k1 − k2)/2`, N/m.
    pub mesh_stiffness_difference: [f64; BLOCK],
    /// `[Fx, Fy]` on the flexspline (and opposite on the cam), N.
    pub roller_force: [[f64; BLOCK]; 2],
}

impl StateBlock {
    fn new(len: usize) -> Self {
        let z = [-0.0; BLOCK];
        StateBlock {
            len,
            mesh_stiffness: z,
            error_difference: z,
            error_difference_rate: z,
            error_sum: z,
            error_sum_rate: z,
            roller_stiffness: [z; 3],
            output_torque: z,
            input_torque: z,
            mesh_stiffness_difference: z,
            roller_force: [z; 2],
        }
    }
}

/// One source of excitation: it adds its values to the slots it feeds. See the module docs.
pub trait Source: fmt::Debug + Send + Sync {
    /// What it is, e.g. `mesh stiffness kfc(t)`.
    fn name(&self) -> &'static str;
    /// The slots it feeds.
    fn slots(&self) -> &'static [Slot];
    /// Adds its values at one instant with phases `phases` to `state`; the slots that `parts`
    /// does not need may be left alone.
    fn add_at(&self, phases: &Phases, parts: Parts, state: &mut ExcitationState);
    /// Adds its values at the instants of `phases` to `block` (equal to [`Source::add_at`] at
    /// each instant, to rounding).
    fn add_on(&self, phases: &PhaseBlock, parts: Parts, block: &mut StateBlock);
    /// Its two-sided lines in `slot` (`None` if it does not feed it), with origins in orders of
    /// fn and fc ([`crate::lines::Origin`]); lines closer than `tolerance_hz` are one.
    fn lines(&self, slot: Slot, tolerance_hz: f64) -> Option<LineSpectrum>;
    /// The mean over a response period of its value in `slot` (0 if it does not feed it).
    fn mean(&self, slot: Slot) -> f64;
    /// The highest frequency it holds in `slot`, Hz (0 for a constant, or a slot it does not
    /// feed): what it holds, not what its coefficients could hold (zero orders hold nothing).
    fn highest_hz(&self, slot: Slot) -> f64;
    /// Whether its values repeat with the drive's response period (every source built on the
    /// angles of fn and fc does; a bearing's cage turns at a frequency of its own).
    fn periodic(&self) -> bool {
        true
    }
}

/// All excitations at one instant: what the equations of motion read.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExcitationState {
    /// cos ψ, ψ = 2π fn t − αfc: direction of the mesh force (docs/model.md §5).
    pub cos_psi: f64,
    /// sin ψ.
    pub sin_psi: f64,
    /// kfc(t), N/m.
    pub mesh_stiffness: f64,
    /// The installation errors and their rates.
    pub errors: MeshErrors,
    /// `[kwfx, kwfy, kwfτ]`, N/m.
    pub roller_stiffness: [f64; 3],
    /// Tout(t), N·m.
    pub output_torque: f64,
    /// Tin, N·m.
    pub input_torque: f64,
    /// The wave generator's angular speed ωn(t), rad/s (2π fn at constant speed).
    pub input_angular_speed: f64,
    /// `(k1 − k2)/2`, N/m: the zones' stiffness asymmetry ([`Slot::MeshStiffnessDifference`]).
    pub mesh_stiffness_difference: f64,
    /// `[Fx, Fy]` between cam and flexspline, N ([`Slot::RollerForce`]).
    pub roller_force: [f64; 2],
}

impl ExcitationState {
    /// The state with the mesh direction of `phases` and every slot at −0.0 (the accumulators'
    /// start), at input speed `input_angular_speed` (rad/s).
    fn empty(cos_psi: f64, sin_psi: f64, input_angular_speed: f64) -> Self {
        ExcitationState {
            cos_psi,
            sin_psi,
            input_angular_speed,
            mesh_stiffness: -0.0,
            errors: MeshErrors {
                difference: -0.0,
                difference_rate: -0.0,
                sum: -0.0,
                sum_rate: -0.0,
            },
            roller_stiffness: [-0.0; 3],
            output_torque: -0.0,
            input_torque: -0.0,
            mesh_stiffness_difference: -0.0,
            roller_force: [-0.0; 2],
        }
    }

    /// At a speed `ratio` times the nominal one: the errors' rates (`d/dt = ωn(t) d/dφ`, and every
    /// angle here turns in proportion to the input) and the input speed.
    #[inline]
    fn at_speed_ratio(mut self, ratio: f64) -> Self {
        self.errors.difference_rate *= ratio;
        self.errors.sum_rate *= ratio;
        self.input_angular_speed *= ratio;
        self
    }
}

/// Every time-dependent input of the dynamic model: the constant-speed phase of the drive, the
/// mesh direction, and the registered sources (see the module docs).
#[derive(Debug, Clone)]
pub struct Excitation {
    input_hz: f64,
    output_hz: f64,
    /// A varying speed of the wave generator (`None`: constant at `input_hz`).
    speed: Option<Arc<SpeedProfile>>,
    /// The load's inertia on the output, kg·m², felt with a varying speed.
    output_inertia: f64,
    /// A torque added to Tout over time (`operation.load_table`).
    load_table: Option<Arc<TimeTable>>,
    mesh_angle: f64,
    cos_alpha: f64,
    sin_alpha: f64,
    sources: Vec<Arc<dyn Source>>,
}

impl Excitation {
    /// The excitation of a drive turning at input frequency `input_hz` (Hz) with output
    /// frequency `output_hz` (Hz), mesh spring angle `mesh_angle` (αfc, rad), fed by `sources`
    /// (added up in this order).
    pub fn new(
        input_hz: f64,
        output_hz: f64,
        mesh_angle: f64,
        sources: Vec<Arc<dyn Source>>,
    ) -> Self {
        Excitation {
            input_hz,
            output_hz,
            speed: None,
            output_inertia: 0.0,
            load_table: None,
            mesh_angle,
            cos_alpha: mesh_angle.cos(),
            sin_alpha: mesh_angle.sin(),
            sources,
        }
    }

    /// This excitation with the wave generator following `profile` instead of turning at
    /// `input_hz`, which stays the nominal speed the sources' frequencies are stated at
    /// (docs/model.md §1.1): every angle is the profile's angle times its nominal ratio to fn.
    pub fn with_speed_profile(mut self, profile: SpeedProfile) -> Self {
        self.speed = Some(Arc::new(profile));
        self
    }

    /// This excitation with a load of inertia `inertia` (kg·m²) on the output: at a varying
    /// speed the load torque gains `−J_out α_out`, `α_out = ω̇n f/fn` (f the signed output
    /// frequency).
    pub fn with_output_inertia(mut self, inertia: f64) -> Self {
        self.output_inertia = inertia;
        self
    }

    /// This excitation with `table`'s torque (N·m, over time) added to the load `Tout`.
    pub fn with_load_table(mut self, table: TimeTable) -> Self {
        self.load_table = Some(Arc::new(table));
        self
    }

    /// The first time after `t` at which an input's derivatives jump: a join of the speed
    /// profile's pieces or a point of the load table (`f64::INFINITY` if none).
    pub fn next_kink(&self, t: f64) -> f64 {
        let speed = self
            .speed
            .as_ref()
            .map_or(f64::INFINITY, |p| p.next_join_after(t));
        let load = self
            .load_table
            .as_ref()
            .map_or(f64::INFINITY, |l| l.next_point_after(t));
        speed.min(load)
    }

    /// Whether every input repeats with the response period: a constant speed, no load table,
    /// and periodic sources.
    pub fn is_periodic(&self) -> bool {
        self.speed.is_none()
            && self.load_table.is_none()
            && self.sources.iter().all(|s| s.periodic())
    }

    /// Whether a source makes the two meshing zones unequal ([`Slot::MeshStiffnessDifference`]):
    /// then translation and torsion are coupled and integrated as one system.
    pub fn couples_translation_and_torsion(&self) -> bool {
        self.sources
            .iter()
            .any(|s| s.slots().contains(&Slot::MeshStiffnessDifference))
    }

    /// The state at time `t` of a varying speed `profile`: the rates scaled to the speed, and
    /// the output inertia's torque added.
    #[inline]
    fn at_varying_speed(
        &self,
        state: ExcitationState,
        profile: &SpeedProfile,
        t: f64,
    ) -> ExcitationState {
        let mut state = state.at_speed_ratio(profile.speed(t) / (TAU * self.input_hz));
        if self.output_inertia != 0.0 {
            state.output_torque -=
                self.output_inertia * profile.acceleration(t) * (self.output_hz / self.input_hz);
        }
        state
    }

    /// The speed profile, if the speed varies.
    pub fn speed_profile(&self) -> Option<&SpeedProfile> {
        self.speed.as_deref()
    }

    /// The wave generator's angle at `t`, rad: `2π fn t`, or the profile's.
    pub fn input_angle(&self, t: f64) -> f64 {
        match &self.speed {
            None => TAU * self.input_hz * t,
            Some(p) => p.angle(t),
        }
    }

    /// The wave generator's angular speed at `t`, rad/s.
    pub fn input_angular_speed(&self, t: f64) -> f64 {
        match &self.speed {
            None => TAU * self.input_hz,
            Some(p) => p.speed(t),
        }
    }

    /// Input frequency fn, Hz.
    pub fn input_hz(&self) -> f64 {
        self.input_hz
    }

    /// Output frequency fc, Hz.
    pub fn output_hz(&self) -> f64 {
        self.output_hz
    }

    /// Mesh spring angle αfc, rad.
    pub fn mesh_angle(&self) -> f64 {
        self.mesh_angle
    }

    /// The sources, in the order they add up.
    pub fn sources(&self) -> &[Arc<dyn Source>] {
        &self.sources
    }

    /// The phases at time `t` (s): one `sin_cos` each of θn and θc.
    #[inline]
    pub fn phases_at(&self, t: f64) -> Phases {
        if let Some(p) = &self.speed {
            return self.phases_of_angle(p.angle(t));
        }
        let input_angle = TAU * self.input_hz * t;
        let (sn, cn) = input_angle.sin_cos();
        let (so, co) = (TAU * self.output_hz * t).sin_cos();
        Phases::from_angles(input_angle, (cn, sn), (co, so))
    }

    /// The phases when the wave generator is at angle `phi` (rad), the output at
    /// `phi · fc/fn`.
    fn phases_of_angle(&self, phi: f64) -> Phases {
        let (sn, cn) = phi.sin_cos();
        let (so, co) = (phi * (self.output_hz / self.input_hz)).sin_cos();
        Phases::from_angles(phi, (cn, sn), (co, so))
    }

    /// All excitations at time `t` (s).
    #[inline]
    pub fn at(&self, t: f64) -> ExcitationState {
        self.parts_at(t, Parts::ALL)
    }

    /// As [`Excitation::at`], computing only the errors that `parts` needs (the others are
    /// ±0).
    #[inline]
    pub fn parts_at(&self, t: f64, parts: Parts) -> ExcitationState {
        let state = self.at_phases(&self.phases_at(t), parts);
        let mut state = match &self.speed {
            None => state,
            Some(p) => self.at_varying_speed(state, p, t),
        };
        if let Some(table) = &self.load_table {
            state.output_torque += table.at(t);
        }
        state
    }

    /// All excitations at an instant with phases `phases`, for the model `parts`.
    #[inline]
    pub fn at_phases(&self, phases: &Phases, parts: Parts) -> ExcitationState {
        let (cn, sn) = phases.input;
        // ψ = θn − αfc
        let mut state = ExcitationState::empty(
            cn * self.cos_alpha + sn * self.sin_alpha,
            sn * self.cos_alpha - cn * self.sin_alpha,
            TAU * self.input_hz,
        );
        for s in &self.sources {
            s.add_at(phases, parts, &mut state);
        }
        state
    }

    /// Writes into `out[j]` the excitations at `t0 + j·dt` for the model `parts` (the errors the
    /// others need are left ±0), equal to [`Excitation::parts_at`] to rounding.
    ///
    /// The fast path of the RK4 driver, which asks once per output sample for the 25 half-step
    /// instants of 12 substeps: the angles of fn and fc are evaluated exactly at the start of each
    /// block of 32 instants and advanced by rotation (one complex product instead of a `sin_cos`;
    /// the error grows like `j·ε`), and each source adds its values for all instants of a block
    /// at once, so the work vectorises across time.
    pub fn on_grid(&self, t0: f64, dt: f64, parts: Parts, out: &mut [ExcitationState]) {
        self.on_grid_without_table(t0, dt, parts, out);
        if let Some(table) = &self.load_table {
            for (j, state) in out.iter_mut().enumerate() {
                state.output_torque += table.at(t0 + j as f64 * dt);
            }
        }
    }

    /// [`Excitation::on_grid`] before the load table.
    fn on_grid_without_table(&self, t0: f64, dt: f64, parts: Parts, out: &mut [ExcitationState]) {
        if let Some(profile) = &self.speed {
            // A varying speed: each instant's angles from the profile (one `sin_cos` each).
            for (b, block) in out.chunks_mut(BLOCK).enumerate() {
                let mut phases = PhaseBlock::new(block.len());
                for p in 0..block.len() {
                    let t = t0 + (b * BLOCK + p) as f64 * dt;
                    let ph = self.phases_of_angle(profile.angle(t));
                    phases.set(p, ph.input_angle, ph.input, ph.output);
                }
                self.fill_block(&phases, parts, block);
                for (p, state) in block.iter_mut().enumerate() {
                    let t = t0 + (b * BLOCK + p) as f64 * dt;
                    *state = self.at_varying_speed(*state, profile, t);
                }
            }
            return;
        }
        let unit = |f: f64, t: f64| {
            let (s, c) = (TAU * f * t).sin_cos();
            (c, s)
        };
        let rotate = |(c, s): (f64, f64), (rc, rs): (f64, f64)| (c * rc - s * rs, s * rc + c * rs);
        let (rn, ro) = (unit(self.input_hz, dt), unit(self.output_hz, dt));
        for (b, block) in out.chunks_mut(BLOCK).enumerate() {
            // The angles of the block's instants, rotated from an exact anchor.
            let tb = t0 + (b * BLOCK) as f64 * dt;
            let (mut n, mut o) = (unit(self.input_hz, tb), unit(self.output_hz, tb));
            let mut phases = PhaseBlock::new(block.len());
            for p in 0..block.len() {
                let t = tb + p as f64 * dt;
                phases.set(p, TAU * self.input_hz * t, n, o);
                n = rotate(n, rn);
                o = rotate(o, ro);
            }
            self.fill_block(&phases, parts, block);
        }
    }

    /// The excitations at the instants of `phases` (one per element of `out`).
    fn fill_block(&self, a: &PhaseBlock, parts: Parts, out: &mut [ExcitationState]) {
        let mut values = StateBlock::new(out.len());
        for s in &self.sources {
            s.add_on(a, parts, &mut values);
        }
        for (p, state) in out.iter_mut().enumerate() {
            let (cn, sn) = (a.input_cos[p], a.input_sin[p]);
            *state = ExcitationState {
                cos_psi: cn * self.cos_alpha + sn * self.sin_alpha,
                sin_psi: sn * self.cos_alpha - cn * self.sin_alpha,
                mesh_stiffness: values.mesh_stiffness[p],
                errors: MeshErrors {
                    difference: values.error_difference[p],
                    difference_rate: values.error_difference_rate[p],
                    sum: values.error_sum[p],
                    sum_rate: values.error_sum_rate[p],
                },
                roller_stiffness: [
                    values.roller_stiffness[0][p],
                    values.roller_stiffness[1][p],
                    values.roller_stiffness[2][p],
                ],
                output_torque: values.output_torque[p],
                input_torque: values.input_torque[p],
                input_angular_speed: TAU * self.input_hz,
                mesh_stiffness_difference: values.mesh_stiffness_difference[p],
                roller_force: [values.roller_force[0][p], values.roller_force[1][p]],
            };
        }
    }

    /// The lines of `slot`: the sum of the lines of every source that feeds it, in registration
    /// order (empty if none does); lines closer than `tolerance_hz` are one.
    pub fn lines(&self, slot: Slot, tolerance_hz: f64) -> LineSpectrum {
        self.sources
            .iter()
            .filter_map(|s| s.lines(slot, tolerance_hz))
            .reduce(|a, b| a.sum(&b, tolerance_hz))
            .unwrap_or_default()
    }

    /// The mean of `slot` over a response period: the sum of its sources' means.
    pub fn mean(&self, slot: Slot) -> f64 {
        self.sources
            .iter()
            .filter(|s| s.slots().contains(&slot))
            .map(|s| s.mean(slot))
            .fold(-0.0, |a, b| a + b)
    }

    /// The highest frequency in `slot`, Hz: the largest of its sources'.
    pub fn highest_hz(&self, slot: Slot) -> f64 {
        self.sources
            .iter()
            .map(|s| s.highest_hz(slot))
            .fold(0.0, f64::max)
    }

    /// The highest line of the excitations' first order, Hz: an installation error line
    /// projected on the rotating mesh direction (± fn) and modulated by kfc(t) or the zones'
    /// asymmetry, a roller stiffness line, or a line of a force between cam and flexspline. A
    /// sampled response must resolve it.
    pub fn highest_line_hz(&self) -> f64 {
        let errors = self
            .highest_hz(Slot::ErrorDifference)
            .max(self.highest_hz(Slot::ErrorSum));
        let rollers = [Slot::RollerX, Slot::RollerY, Slot::RollerTau]
            .iter()
            .map(|&s| self.highest_hz(s))
            .fold(0.0, f64::max);
        let mesh = self
            .highest_hz(Slot::MeshStiffness)
            .max(self.highest_hz(Slot::MeshStiffnessDifference));
        (errors + self.input_hz + mesh)
            .max(rollers)
            .max(self.highest_hz(Slot::RollerForce))
    }
}
