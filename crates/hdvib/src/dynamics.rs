//! The 9-DoF lumped-parameter model (docs/model.md §5, paper Eq. 27-30): equivalent cam (w), equivalent
//! flexspline (f) and circular spline (c), each with x, y and torsion.
//!
//! With `ψ = 2π fn t − αfc` and `u = (cos ψ, sin ψ)`, the projected mesh deflections are
//! (Eq. 29-30)
//!
//! - `D− = −2[(xf − xc) cos ψ + (yf − yc) sin ψ] + efc1 − efc2`,
//! - `D+ = 2 rfc (θf − θc) + efc1 + efc2`,
//!
//! with their exact time derivatives (`Ḋ−` includes `−2 ωn [−(xf − xc) sin ψ + (yf − yc) cos ψ]`).
//! The mesh force `Fm = kfc D− + cfc Ḋ−` acts `+Fm u` on EFS and `−Fm u` on CS; the mesh torque
//! `Tm = rfc (kfc D+ + cfc Ḋ+)` acts `−Tm` on EFS and `+Tm` on CS; the roller forces
//! `Fwl = kwfl (lw − lf) + cwfl (l̇w − l̇f)` and torque `Tw = rwf² [kwfτ (θw − θf) + cwfτ (θ̇w − θ̇f)]`
//! act negatively on EC and positively on EFS.
//!
//! Translation never sees θ and torsion never sees x, y (Eq. 30), so the 18-state system is two
//! independent ones: [`Translational`] (12 states) and [`Torsional`] (6 states). [`Coupled`] is the
//! full 18-state system (the two stacked); the simulator integrates it when channels of both
//! kinds are wanted (one excitation evaluation then serves both), else one subsystem alone.
//! RK4 acts componentwise, so both routes give the same numbers (a test checks it to the bit).

use std::f64::consts::TAU;

use crate::dof::Dof;
use crate::excitation::{Excitation, ExcitationState, Parts};
use crate::integrate::OdeSystem;
use crate::parameters::Body;

/// Inverse mass, support stiffness and support damping of one body in one direction.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Support {
    inv_mass: f64,
    stiffness: f64,
    damping: f64,
}

impl Support {
    fn of(body: &Body, direction: usize) -> Self {
        let inertia = if direction == 2 {
            body.inertia
        } else {
            body.mass
        };
        Support {
            inv_mass: 1.0 / inertia,
            stiffness: body.support_stiffness[direction],
            damping: body.support_damping[direction],
        }
    }

    /// Acceleration under external load `load` at displacement `q` and velocity `v`.
    #[inline(always)]
    fn accel(&self, load: f64, q: f64, v: f64) -> f64 {
        (load - self.damping * v - self.stiffness * q) * self.inv_mass
    }
}

/// The constants of the couplings between the bodies (docs/model.md §5), after the config's
/// choices are resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Couplings {
    /// Mesh damping coefficient cfc, N·s/m.
    pub mesh_damping: f64,
    /// Mesh spring moment arm rfc, m.
    pub mesh_radius: f64,
    /// Roller effective radius rwf, m.
    pub roller_radius: f64,
    /// Roller damping `[cwfx, cwfy, cwfτ]`, N·s/m (the torsional one acts at rwf).
    pub roller_damping: [f64; 3],
}

/// The harmonic drive model: the bodies on their supports, the couplings, and the
/// time-dependent [`Excitation`].
#[derive(Debug, Clone)]
pub struct DriveModel {
    /// All excitations.
    pub excitation: Excitation,
    /// Input angular speed ωn = 2π fn, rad/s.
    pub input_angular_speed: f64,
    /// Mesh damping coefficient cfc, N·s/m (after reading `mesh.damping` per its model).
    pub mesh_damping: f64,
    /// Mesh spring moment arm rfc, m.
    pub mesh_radius: f64,
    /// Roller effective radius rwf, m.
    pub roller_radius: f64,
    /// Roller damping `[cwfx, cwfy, cwfτ]`, N·s/m.
    pub roller_damping: [f64; 3],
    // [x, y, τ] of cam, flexspline, circular spline
    cam: [Support; 3],
    flexspline: [Support; 3],
    circular_spline: [Support; 3],
    /// The output body, which the load `Tout` acts on: the circular spline when the flexspline
    /// is fixed, the flexspline when the circular spline is.
    load_on_flexspline: bool,
    /// Whether the meshing zones differ (see [`DriveModel::coupled_accelerations`]).
    coupled: bool,
}

impl DriveModel {
    /// The model of the bodies `[cam, flexspline, circular spline]` (masses, inertias,
    /// supports), coupled by `couplings` and driven by `excitation`.
    pub fn new(
        excitation: Excitation,
        bodies: [&Body; 3],
        fixed: crate::kinematics::FixedPart,
        couplings: Couplings,
    ) -> Self {
        let supports = |b: &Body| [Support::of(b, 0), Support::of(b, 1), Support::of(b, 2)];
        DriveModel {
            input_angular_speed: TAU * excitation.input_hz(),
            coupled: excitation.couples_translation_and_torsion(),
            excitation,
            mesh_damping: couplings.mesh_damping,
            mesh_radius: couplings.mesh_radius,
            roller_radius: couplings.roller_radius,
            roller_damping: couplings.roller_damping,
            cam: supports(bodies[0]),
            flexspline: supports(bodies[1]),
            circular_spline: supports(bodies[2]),
            load_on_flexspline: fixed == crate::kinematics::FixedPart::CircularSpline,
        }
    }

    /// Translational accelerations `[ẍw, ÿw, ẍf, ÿf, ẍc, ÿc]` from displacements
    /// `q = [xw, yw, xf, yf, xc, yc]` and velocities `v` (docs/model.md §5).
    #[inline(always)]
    pub fn translational_accelerations(
        &self,
        e: &ExcitationState,
        q: &[f64; 6],
        v: &[f64; 6],
    ) -> [f64; 6] {
        let (d_minus, d_minus_rate) = Self::d_minus(e, q, v);
        let mesh_force = e.mesh_stiffness * d_minus + self.mesh_damping * d_minus_rate;
        self.translational_with_mesh_force(e, q, v, mesh_force)
    }

    /// `D−` and `Ḋ−` (docs/model.md §5) at translational displacements `q` and velocities `v`.
    #[inline(always)]
    fn d_minus(e: &ExcitationState, q: &[f64; 6], v: &[f64; 6]) -> (f64, f64) {
        let (c, s) = (e.cos_psi, e.sin_psi);
        let (dx, dy) = (q[2] - q[4], q[3] - q[5]);
        let (dvx, dvy) = (v[2] - v[4], v[3] - v[5]);
        let d_minus = -2.0 * (dx * c + dy * s) + e.errors.difference;
        let d_minus_rate = -2.0 * (dvx * c + dvy * s + e.input_angular_speed * (-dx * s + dy * c))
            + e.errors.difference_rate;
        (d_minus, d_minus_rate)
    }

    /// `D+` and `Ḋ+` at torsional angles `q` and rates `v`.
    #[inline(always)]
    fn d_plus(&self, e: &ExcitationState, q: &[f64; 3], v: &[f64; 3]) -> (f64, f64) {
        let r = self.mesh_radius;
        (
            2.0 * r * (q[1] - q[2]) + e.errors.sum,
            2.0 * r * (v[1] - v[2]) + e.errors.sum_rate,
        )
    }

    /// Translational accelerations under the mesh force `mesh_force` (N, along `u`): the
    /// supports, the rollers, and the force between cam and flexspline ([`ExcitationState::roller_force`],
    /// which adds exactly nothing when no source feeds it: `x + (−0.0) = x`).
    #[inline(always)]
    fn translational_with_mesh_force(
        &self,
        e: &ExcitationState,
        q: &[f64; 6],
        v: &[f64; 6],
        mesh_force: f64,
    ) -> [f64; 6] {
        let (c, s) = (e.cos_psi, e.sin_psi);
        let (fmx, fmy) = (mesh_force * c, mesh_force * s);
        let [kx, ky, _] = e.roller_stiffness;
        let roller_x =
            kx * (q[0] - q[2]) + self.roller_damping[0] * (v[0] - v[2]) + e.roller_force[0];
        let roller_y =
            ky * (q[1] - q[3]) + self.roller_damping[1] * (v[1] - v[3]) + e.roller_force[1];
        [
            self.cam[0].accel(-roller_x, q[0], v[0]),
            self.cam[1].accel(-roller_y, q[1], v[1]),
            self.flexspline[0].accel(roller_x + fmx, q[2], v[2]),
            self.flexspline[1].accel(roller_y + fmy, q[3], v[3]),
            self.circular_spline[0].accel(-fmx, q[4], v[4]),
            self.circular_spline[1].accel(-fmy, q[5], v[5]),
        ]
    }

    /// Torsional accelerations `[θ̈w, θ̈f, θ̈c]` from angles `q = [θw, θf, θc]` and rates `v`.
    #[inline(always)]
    pub fn torsional_accelerations(
        &self,
        e: &ExcitationState,
        q: &[f64; 3],
        v: &[f64; 3],
    ) -> [f64; 3] {
        let (d_plus, d_plus_rate) = self.d_plus(e, q, v);
        let mesh_torque =
            self.mesh_radius * (e.mesh_stiffness * d_plus + self.mesh_damping * d_plus_rate);
        self.torsional_with_mesh_torque(e, q, v, mesh_torque)
    }

    /// Torsional accelerations under the mesh torque `mesh_torque` (N·m): the supports, the
    /// rollers and the loads.
    #[inline(always)]
    fn torsional_with_mesh_torque(
        &self,
        e: &ExcitationState,
        q: &[f64; 3],
        v: &[f64; 3],
        mesh_torque: f64,
    ) -> [f64; 3] {
        let rw2 = self.roller_radius * self.roller_radius;
        let roller_torque =
            rw2 * (e.roller_stiffness[2] * (q[0] - q[1]) + self.roller_damping[2] * (v[0] - v[1]));
        if self.load_on_flexspline {
            return [
                self.cam[2].accel(e.input_torque - roller_torque, q[0], v[0]),
                self.flexspline[2].accel(e.output_torque + roller_torque - mesh_torque, q[1], v[1]),
                self.circular_spline[2].accel(mesh_torque, q[2], v[2]),
            ];
        }
        [
            self.cam[2].accel(e.input_torque - roller_torque, q[0], v[0]),
            self.flexspline[2].accel(roller_torque - mesh_torque, q[1], v[1]),
            self.circular_spline[2].accel(e.output_torque + mesh_torque, q[2], v[2]),
        ]
    }
}

impl DriveModel {
    /// Accelerations of all nine DoFs when the two meshing zones differ (docs/model.md §13.2):
    /// with `k̄ = kfc` and `kd = (k1 − k2)/2` ([`ExcitationState::mesh_stiffness_difference`]),
    /// the mesh force is `k̄ D− + kd D+ + cfc Ḋ−` and the mesh torque
    /// `rfc (k̄ D+ + kd D− + cfc Ḋ+)`, so translation and torsion are coupled.
    /// Returns `([ẍw, ÿw, ẍf, ÿf, ẍc, ÿc], [θ̈w, θ̈f, θ̈c])`.
    #[inline(always)]
    pub fn coupled_accelerations(
        &self,
        e: &ExcitationState,
        (q, v): (&[f64; 6], &[f64; 6]),
        (qt, vt): (&[f64; 3], &[f64; 3]),
    ) -> ([f64; 6], [f64; 3]) {
        let (d_minus, d_minus_rate) = Self::d_minus(e, q, v);
        let (d_plus, d_plus_rate) = self.d_plus(e, qt, vt);
        let r = self.mesh_radius;
        let (k, kd) = (e.mesh_stiffness, e.mesh_stiffness_difference);
        let mesh_force = k * d_minus + kd * d_plus + self.mesh_damping * d_minus_rate;
        let mesh_torque = r * (k * d_plus + kd * d_minus + self.mesh_damping * d_plus_rate);
        (
            self.translational_with_mesh_force(e, q, v, mesh_force),
            self.torsional_with_mesh_torque(e, qt, vt, mesh_torque),
        )
    }

    /// Whether translation and torsion are coupled ([`Excitation::couples_translation_and_torsion`]):
    /// then only the [`Coupled`] system is exact.
    pub fn is_coupled(&self) -> bool {
        self.coupled
    }
}

/// The translational subsystem: state `[xw, yw, xf, yf, xc, yc, ẋw, ẏw, ẋf, ẏf, ẋc, ẏc]`.
#[derive(Debug, Clone, Copy)]
pub struct Translational<'a>(pub &'a DriveModel);

/// The torsional subsystem: state `[θw, θf, θc, θ̇w, θ̇f, θ̇c]`.
#[derive(Debug, Clone, Copy)]
pub struct Torsional<'a>(pub &'a DriveModel);

/// The full 18-state system: the [`Translational`] state followed by the [`Torsional`] one,
/// `[xw, yw, xf, yf, xc, yc, ẋw, …, ẏc, θw, θf, θc, θ̇w, θ̇f, θ̇c]`, with one evaluation of the
/// excitations serving both ([`Coupled::state_index`] maps the DoFs).
#[derive(Debug, Clone, Copy)]
pub struct Coupled<'a>(pub &'a DriveModel);

impl Coupled<'_> {
    /// Indices in the coupled state of the displacement and the velocity of `dof`.
    pub fn state_index(dof: Dof) -> (usize, usize) {
        let j = dof.subsystem_position();
        if dof.is_translational() {
            (j, 6 + j)
        } else {
            (12 + j, 15 + j)
        }
    }
}

fn split<const N: usize, const H: usize>(y: &[f64; N]) -> ([f64; H], [f64; H]) {
    let mut q = [0.0; H];
    let mut v = [0.0; H];
    q.copy_from_slice(&y[..H]);
    v.copy_from_slice(&y[H..]);
    (q, v)
}

fn join<const N: usize, const H: usize>(v: &[f64; H], a: &[f64; H]) -> [f64; N] {
    let mut out = [0.0; N];
    out[..H].copy_from_slice(v);
    out[H..].copy_from_slice(a);
    out
}

impl OdeSystem<12> for Translational<'_> {
    type Forcing = ExcitationState;
    fn next_kink(&self, t: f64) -> f64 {
        self.0.excitation.next_kink(t)
    }
    #[inline]
    fn forcing(&self, t: f64) -> ExcitationState {
        self.0.excitation.parts_at(t, Parts::TRANSLATION)
    }
    fn kinematic_rows(&self) -> usize {
        6
    }
    fn forcing_on_grid(&self, t0: f64, dt: f64, out: &mut [ExcitationState]) {
        self.0.excitation.on_grid(t0, dt, Parts::TRANSLATION, out)
    }
    #[inline]
    fn derivative(&self, e: &ExcitationState, y: &[f64; 12]) -> [f64; 12] {
        let (q, v) = split::<12, 6>(y);
        join(&v, &self.0.translational_accelerations(e, &q, &v))
    }
    fn state_name(&self, i: usize) -> String {
        let dof = Dof::TRANSLATIONAL[i % 6];
        format!("{dof}.{}", if i < 6 { "disp" } else { "vel" })
    }
}

impl OdeSystem<6> for Torsional<'_> {
    type Forcing = ExcitationState;
    fn next_kink(&self, t: f64) -> f64 {
        self.0.excitation.next_kink(t)
    }
    #[inline]
    fn forcing(&self, t: f64) -> ExcitationState {
        self.0.excitation.parts_at(t, Parts::TORSION)
    }
    fn kinematic_rows(&self) -> usize {
        3
    }
    fn forcing_on_grid(&self, t0: f64, dt: f64, out: &mut [ExcitationState]) {
        self.0.excitation.on_grid(t0, dt, Parts::TORSION, out)
    }
    #[inline]
    fn derivative(&self, e: &ExcitationState, y: &[f64; 6]) -> [f64; 6] {
        let (q, v) = split::<6, 3>(y);
        join(&v, &self.0.torsional_accelerations(e, &q, &v))
    }
    fn state_name(&self, i: usize) -> String {
        let dof = Dof::TORSIONAL[i % 3];
        format!("{dof}.{}", if i < 3 { "disp" } else { "vel" })
    }
}

impl OdeSystem<18> for Coupled<'_> {
    type Forcing = ExcitationState;
    fn next_kink(&self, t: f64) -> f64 {
        self.0.excitation.next_kink(t)
    }
    #[inline]
    fn forcing(&self, t: f64) -> ExcitationState {
        self.0.excitation.parts_at(t, Parts::ALL)
    }
    fn forcing_on_grid(&self, t0: f64, dt: f64, out: &mut [ExcitationState]) {
        self.0.excitation.on_grid(t0, dt, Parts::ALL, out)
    }
    #[inline]
    fn derivative(&self, e: &ExcitationState, y: &[f64; 18]) -> [f64; 18] {
        if self.0.coupled {
            let (q, v) = split::<12, 6>(&std::array::from_fn(|i| y[i]));
            let (qt, vt) = split::<6, 3>(&std::array::from_fn(|i| y[12 + i]));
            let (a, at) = self.0.coupled_accelerations(e, (&q, &v), (&qt, &vt));
            let mut out = [0.0; 18];
            out[..6].copy_from_slice(&v);
            out[6..12].copy_from_slice(&a);
            out[12..15].copy_from_slice(&vt);
            out[15..].copy_from_slice(&at);
            return out;
        }
        let (t, r) = y.split_at(12);
        let mut yt = [0.0; 12];
        let mut yr = [0.0; 6];
        yt.copy_from_slice(t);
        yr.copy_from_slice(r);
        let dt = Translational(self.0).derivative(e, &yt);
        let dr = Torsional(self.0).derivative(e, &yr);
        let mut out = [0.0; 18];
        out[..12].copy_from_slice(&dt);
        out[12..].copy_from_slice(&dr);
        out
    }
    fn state_name(&self, i: usize) -> String {
        if i < 12 {
            Translational(self.0).state_name(i)
        } else {
            Torsional(self.0).state_name(i - 12)
        }
    }
}
