//! What a roller that loses part of its contact takes from the roller model (docs/model.md
//! §13.3-§13.4): its share of the preload force and of the stiffness form's springs.

use crate::contact::rollers::RollerSet;
use crate::excitation::{ExcitationState, StateBlock};

/// The absolute angles (rad) of the rollers `reach` places either side of the one nearest the
/// angle `target` (rad), for `count` rollers evenly spaced from `first` (rad; with a cage, its
/// angle added).
pub fn rollers_near(
    first: f64,
    count: usize,
    target: f64,
    reach: i32,
) -> impl Iterator<Item = f64> {
    let spacing = std::f64::consts::TAU / count as f64;
    let nearest = ((target - first) / spacing).round();
    (-reach..=reach).map(move |k| first + (nearest + f64::from(k)) * spacing)
}

/// The change at one instant of the roller slots: the force on the flexspline (N, opposite on
/// the cam) and `[kwfx, kwfy, kwfτ]` (N/m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactChange {
    /// `[Fx, Fy]`, N.
    pub force: [f64; 2],
    /// `[Δkwfx, Δkwfy, Δkwfτ]`, N/m.
    pub stiffness: [f64; 3],
}

/// How a roller's contact is weakened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Loss {
    /// Its deflection is reduced by `h` m (a defect it rolls over): it pushes `kf min(h, Δρ⁺)`
    /// less, and its spring is lost when `h ≥ Δρ` (linear contact, Eq. 9).
    Deflection(f64),
    /// Its contact stiffness is reduced by the fraction `s` (a softer flexspline under it, in
    /// series): it pushes `s kf Δρ⁺` less and its spring loses `s`.
    Stiffness(f64),
}

impl ContactChange {
    /// Adds the change of the roller at absolute angle `angle` (rad) at wave angle `wave_angle`
    /// (rad) under `loss`.
    #[inline]
    pub fn add_roller(&mut self, rollers: &RollerSet, angle: f64, wave_angle: f64, loss: Loss) {
        let st = rollers.state_at(angle, wave_angle);
        if st.deflection <= 0.0 {
            return;
        }
        let kf = rollers.contact_stiffness;
        let (force, spring) = match loss {
            Loss::Deflection(h) if h >= st.deflection => (kf * st.deflection, 1.0),
            Loss::Deflection(h) => (kf * h, 0.0),
            Loss::Stiffness(s) => (s * kf * st.deflection, s),
        };
        let (sp, cp) = st.normal_angle.sin_cos();
        self.force[0] -= force * cp;
        self.force[1] -= force * sp;
        if spring != 0.0 {
            let arm = st.x * sp - st.y * cp;
            let rwf = rollers.effective_radius;
            let k = spring * kf;
            self.stiffness[0] -= k * cp * cp;
            self.stiffness[1] -= k * sp * sp;
            self.stiffness[2] -= k * arm * arm / (rwf * rwf);
        }
    }

    /// Adds this change to `state`.
    #[inline]
    pub fn add_to(&self, state: &mut ExcitationState) {
        state.roller_force[0] += self.force[0];
        state.roller_force[1] += self.force[1];
        for (k, d) in state.roller_stiffness.iter_mut().zip(self.stiffness) {
            *k += d;
        }
    }

    /// Adds this change to instant `p` of `block`.
    #[inline]
    pub fn add_to_block(&self, block: &mut StateBlock, p: usize) {
        block.roller_force[0][p] += self.force[0];
        block.roller_force[1][p] += self.force[1];
        for (k, d) in block.roller_stiffness.iter_mut().zip(self.stiffness) {
            k[p] += d;
        }
    }
}
