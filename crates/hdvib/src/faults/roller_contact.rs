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
    /// Its deflection is reduced by `depth` m under a Hertzian point contact,
    /// `F_H(δ) = (2/3) kf √(δ / δref) δ`, whose tangent stiffness `kf √(δ / δref)` is the linear
    /// law's `kf` at the reference deflection `reference` m (the largest a roller reaches): it
    /// pushes `F_H(Δρ) − F_H((Δρ − h)⁺)` less, about `kf h √(Δρ / δref)` where `Δρ ≫ h`, and
    /// its spring loses the fraction `(√Δρ − √(Δρ − h)⁺) / √δref` (docs/model.md §13.3).
    Hertz {
        /// The reduction of the deflection `h`, m.
        depth: f64,
        /// The deflection `δref` at which the Hertzian stiffness is `kf`, m (> 0).
        reference: f64,
    },
}

impl Loss {
    /// The force a roller of deflection `deflection` (m, > 0) and contact stiffness `kf` (N/m)
    /// no longer pushes, N, and the fraction of its spring `kf` it loses.
    #[inline]
    pub fn of(self, kf: f64, deflection: f64) -> (f64, f64) {
        match self {
            Loss::Deflection(h) if h >= deflection => (kf * deflection, 1.0),
            Loss::Deflection(h) => (kf * h, 0.0),
            Loss::Stiffness(s) => (s * kf * deflection, s),
            Loss::Hertz { depth, reference } => {
                let rest = (deflection - depth).max(0.0);
                let (root, rest_root) = (deflection.sqrt(), rest.sqrt());
                let unit = 1.0 / reference.sqrt();
                (
                    2.0 / 3.0 * kf * unit * (deflection * root - rest * rest_root),
                    unit * (root - rest_root),
                )
            }
        }
    }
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
        let (force, spring) = loss.of(kf, st.deflection);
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

#[cfg(test)]
mod tests {
    use super::Loss;

    const KF: f64 = 1e7;
    const REFERENCE: f64 = 1.237e-3;

    fn hertz(h: f64) -> Loss {
        Loss::Hertz {
            depth: h,
            reference: REFERENCE,
        }
    }

    #[test]
    fn the_hertzian_loss_is_the_linear_one_at_the_reference_deflection() {
        // At δref the Hertzian tangent stiffness is kf: F_H(δref) − F_H(δref − h) = kf h to
        // first order in h / δref (the next term is kf h² / (4 δref)).
        for h in [1e-9, 1e-7, 1e-5] {
            let (force, spring) = hertz(h).of(KF, REFERENCE);
            let expected = KF * h * (1.0 - h / (4.0 * REFERENCE));
            assert!(
                (force - expected).abs() < 1e-3 * KF * h * h / REFERENCE + 1e-9 * KF * h,
                "{h}: {force} vs {expected}"
            );
            // Its lost spring is d(ΔF)/dδ / kf = (√δ − √(δ − h)) / √δref = 1 − √(1 − h/δref),
            // about h / (2 δref).
            let exact = 1.0 - (1.0 - h / REFERENCE).sqrt();
            assert!(
                (spring - exact).abs() < 1e-9 * exact,
                "{h}: {spring} vs {exact}"
            );
            let first_order = h / (2.0 * REFERENCE);
            assert!(
                (spring - first_order).abs() < first_order * h / REFERENCE,
                "{h}"
            );
        }
        // The linear law removes kf h wherever Δρ > h.
        assert_eq!(Loss::Deflection(1e-7).of(KF, 1e-6), (KF * 1e-7, 0.0));
    }

    #[test]
    fn the_hertzian_loss_fades_smoothly_towards_the_load_zone_s_edge() {
        let h = 1e-7;
        // Where Δρ ≫ h it is kf h √(Δρ / δref): a quarter of the load, half the loss.
        let (quarter, _) = hertz(h).of(KF, REFERENCE / 4.0);
        assert!((quarter / (KF * h) - 0.5).abs() < 1e-3, "{quarter}");
        // Where Δρ ≤ h the roller is unloaded: it loses all of F_H(Δρ), and the whole of its
        // tangent stiffness kf √(Δρ / δref).
        let d = 0.5 * h;
        let (force, spring) = hertz(h).of(KF, d);
        assert!((force - 2.0 / 3.0 * KF * (d / REFERENCE).sqrt() * d).abs() < 1e-12 * force);
        assert!((spring - (d / REFERENCE).sqrt()).abs() < 1e-12);
        // It starts from 0 as Δρ^1.5 (no step where a roller enters the load zone, unlike the
        // linear law's kf min(h, Δρ), which reaches kf h within Δρ = h), and is continuous at
        // Δρ = h.
        let f = |d: f64| hertz(h).of(KF, d).0;
        assert!((f(1e-12) / f(4e-12) - 0.125).abs() < 1e-9);
        let (below, above) = (f(h * (1.0 - 1e-9)), f(h * (1.0 + 1e-9)));
        assert!((below - above).abs() < 1e-6 * below);
        // Monotone in the deflection.
        let mut last = 0.0;
        for i in 1..=1000 {
            let v = f(REFERENCE * i as f64 / 1000.0);
            assert!(v > last);
            last = v;
        }
    }
}
