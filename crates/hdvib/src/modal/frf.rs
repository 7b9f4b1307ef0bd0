//! Frequency response functions of a [`LinearModel`]: the receptance
//! `H(ω) = (Ā − ω²I + jωC̄)⁻¹ M⁻¹` and its velocity and acceleration forms (docs/model.md §5, averaged).
//!
//! A harmonic load `f e^{jωt}` (forces in N on x and y DoFs, torques in N·m on torsional ones)
//! gives the steady response `q = H(ω) f e^{jωt}` of `q̈ + C̄ q̇ + Ā q = M⁻¹ f`: `H[i, j]` is the
//! displacement (m or rad) of DoF `i` per unit load on DoF `j`, so m/N, rad/(N·m), m/(N·m) or
//! rad/N.

use std::f64::consts::TAU;

use nalgebra::{Complex, DMatrix, DVector};

use super::LinearModel;
use crate::dof::Quantity;

type C64 = Complex<f64>;

impl LinearModel {
    /// The mass-normalised dynamic stiffness `Ā − ω²I + jωC̄` at `hz` (ω = 2π·hz), 1/s²: the
    /// inverse of `H0(ω) = (Ā − ω²I + jωC̄)⁻¹`, the transfer from `M⁻¹ f` to `q`.
    pub fn dynamic_stiffness_over_mass(&self, hz: f64) -> DMatrix<C64> {
        let w = TAU * hz;
        let n = self.dof_count();
        DMatrix::from_fn(n, n, |i, j| {
            let diagonal = if i == j { w * w } else { 0.0 };
            C64::new(
                self.stiffness_over_mass[(i, j)] - diagonal,
                w * self.damping_over_mass[(i, j)],
            )
        })
    }

    /// The receptance `H(ω) = (Ā − ω²I + jωC̄)⁻¹ M⁻¹` at `hz` (ω = 2π·hz, any sign):
    /// `H[i, j]` is the complex displacement amplitude of DoF `i` (m, rad) per unit harmonic force
    /// (N) or torque (N·m) on DoF `j`. At 0 Hz it is the static compliance `(M Ā)⁻¹ = K⁻¹`.
    ///
    /// Where the dynamic stiffness is singular (an undamped mode exactly at `hz`, or a free body
    /// at 0 Hz) every entry is NaN.
    pub fn receptance(&self, hz: f64) -> DMatrix<C64> {
        let n = self.dof_count();
        match self.dynamic_stiffness_over_mass(hz).lu().try_inverse() {
            Some(mut h) => {
                for (j, m) in self.masses.iter().enumerate() {
                    h.column_mut(j).unscale_mut(*m);
                }
                h
            }
            None => DMatrix::from_element(n, n, C64::new(f64::NAN, f64::NAN)),
        }
    }

    /// The frequency response from a unit harmonic load (1 N, or 1 N·m on a torsional DoF) on
    /// `input_dof` to `quantity` of `output_dof`, at each frequency of `hz`: the receptance
    /// `H[output, input]` times 1 (displacement: m/N, rad/(N·m), ...), `jω` (velocity: m/(s·N),
    /// ...) or `−ω²` (acceleration: m/(s²·N), ...). NaN where the dynamic stiffness is singular.
    ///
    /// The DoF indices are in [`LinearModel::dofs`] order ([`crate::dof::Dof::ALL`] for the
    /// drive; see [`LinearModel::dof_index`]). Panics if one is `>= dof_count()`.
    pub fn frf(
        &self,
        input_dof: usize,
        output_dof: usize,
        quantity: Quantity,
        hz: &[f64],
    ) -> Vec<C64> {
        let n = self.dof_count();
        assert!(
            input_dof < n && output_dof < n,
            "DoF index out of range: input {input_dof}, output {output_dof}, {n} DoFs"
        );
        let mut load = DVector::<C64>::zeros(n);
        load[input_dof] = C64::new(1.0 / self.masses[input_dof], 0.0);
        hz.iter()
            .map(|&f| {
                let w = TAU * f;
                let displacement = match self.dynamic_stiffness_over_mass(f).lu().solve(&load) {
                    Some(q) => q[output_dof],
                    None => return C64::new(f64::NAN, f64::NAN),
                };
                displacement
                    * match quantity {
                        Quantity::Displacement => C64::new(1.0, 0.0),
                        Quantity::Velocity => C64::new(0.0, w),
                        Quantity::Acceleration => C64::new(-w * w, 0.0),
                        // Not a response of the vibration model.
                        Quantity::Angle | Quantity::Speed | Quantity::Tacho | Quantity::Sensor => {
                            C64::new(f64::NAN, f64::NAN)
                        }
                    }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Axis, DofInfo};
    use super::*;

    #[test]
    fn single_oscillator_receptance_is_one_over_k_minus_w2m_plus_jwc() {
        let (m, k, c) = (2.0, 5e4, 3.0);
        let model = LinearModel::new(
            vec![m],
            DMatrix::from_element(1, 1, k / m),
            DMatrix::from_element(1, 1, c / m),
            vec![DofInfo::new("x", "mass", Axis::X)],
        )
        .unwrap();
        for hz in [0.0, 10.0, 25.1, 100.0] {
            let w = TAU * hz;
            let expected = C64::new(1.0, 0.0) / C64::new(k - w * w * m, w * c);
            let h = model.receptance(hz)[(0, 0)];
            assert!((h - expected).norm() <= 1e-14 * expected.norm(), "{hz}");
            let acc = model.frf(0, 0, Quantity::Acceleration, &[hz])[0];
            assert!((acc - expected * (-w * w)).norm() <= 1e-14 * expected.norm() * w * w);
            let vel = model.frf(0, 0, Quantity::Velocity, &[hz])[0];
            assert!((vel - expected * C64::new(0.0, w)).norm() <= 1e-14 * expected.norm() * w);
        }
        // Undamped at resonance: singular, NaN.
        let undamped = LinearModel::new(
            vec![1.0],
            DMatrix::from_element(1, 1, TAU * TAU),
            DMatrix::zeros(1, 1),
            vec![DofInfo::new("x", "mass", Axis::X)],
        )
        .unwrap();
        assert!(undamped.receptance(1.0)[(0, 0)].re.is_nan());
        assert!(undamped.frf(0, 0, Quantity::Displacement, &[1.0])[0]
            .re
            .is_nan());
    }
}
