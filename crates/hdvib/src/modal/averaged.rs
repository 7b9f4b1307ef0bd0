//! [`AveragedSystem`]: the time-averaged linear system of a second-order model (docs/model.md §5):
//! mean stiffness, damping and load, its static equilibrium and its natural frequencies.
//!
//! For a system with state `[q, q̇]` whose accelerations are linear in `q` at `q̇ = 0`,
//! `q̈(t) = b(t) − A(t) q` with `A = M⁻¹K(t)`, `b = M⁻¹F(t)`. Averaging over a period of the
//! excitations (the response period, docs/model.md §1) by the trapezoidal rule, which is exact for the
//! trigonometric polynomials here when the points outnumber twice the highest order, gives `Ā` and
//! `b̄` (and `C̄ = ⟨M⁻¹ C(t)⟩` from the velocities): the mean stiffnesses and dampings, the mesh
//! projection averaged over a revolution, and the mean loads.

use nalgebra::{Complex, DMatrix, DVector};

use crate::integrate::{affine_at, OdeSystem};

/// The averaged system `q̈ = b̄ − Ā q` of `H = N/2` degrees of freedom.
#[derive(Debug, Clone, PartialEq)]
pub struct AveragedSystem {
    /// `Ā = ⟨M⁻¹ K(t)⟩`, 1/s².
    pub stiffness_over_mass: DMatrix<f64>,
    /// `C̄ = ⟨M⁻¹ C(t)⟩`, 1/s: the mean damping, including the mesh damping's projection
    /// averaged over a revolution.
    pub damping_over_mass: DMatrix<f64>,
    /// `b̄ = ⟨M⁻¹ F(t)⟩`, in acceleration units.
    pub load_over_mass: DVector<f64>,
}

impl AveragedSystem {
    /// Averages `system` (state `[q, q̇]`, `N = 2H`) over `[0, period)` with `points` samples.
    pub fn of<S: OdeSystem<N>, const N: usize>(system: &S, period: f64, points: usize) -> Self {
        let layout: Vec<(usize, usize)> = (0..N / 2).map(|j| (j, N / 2 + j)).collect();
        Self::of_layout(system, period, points, &layout)
    }

    /// As [`AveragedSystem::of`] for any state layout: `layout[r]` gives the state indices of the
    /// displacement and velocity of degree of freedom `r`.
    pub fn of_layout<S: OdeSystem<N>, const N: usize>(
        system: &S,
        period: f64,
        points: usize,
        layout: &[(usize, usize)],
    ) -> Self {
        let points = points.max(1);
        let (a, c, b) = Self::sums(
            system,
            (0..points).map(|i| period * i as f64 / points as f64),
            layout,
        );
        let w = 1.0 / points as f64;
        AveragedSystem {
            stiffness_over_mass: a * w,
            damping_over_mass: c * w,
            load_over_mass: b * w,
        }
    }

    /// The largest undamped natural angular frequency, rad/s, of the system frozen at each of
    /// `instants` (s): its stiffness `M⁻¹K(t)` at that instant, as if constant. `None` if one is
    /// not finite or does not converge. Bounds the fastest mode of a system whose stiffness
    /// varies, which the average can understate (docs/model.md §9.12).
    pub fn frozen_max_angular_frequency<S: OdeSystem<N>, const N: usize>(
        system: &S,
        instants: impl IntoIterator<Item = f64>,
        layout: &[(usize, usize)],
    ) -> Option<f64> {
        let mut most: f64 = 0.0;
        for t in instants {
            let (a, c, b) = Self::sums(system, std::iter::once(t), layout);
            let frozen = AveragedSystem {
                stiffness_over_mass: a,
                damping_over_mass: c,
                load_over_mass: b,
            };
            most = most.max(
                frozen
                    .natural_angular_frequencies()?
                    .last()
                    .copied()
                    .unwrap_or(0.0),
            );
        }
        Some(most)
    }

    /// The sums over `times` of `M⁻¹K(t)`, `M⁻¹C(t)` and `M⁻¹F(t)` in `layout`.
    fn sums<S: OdeSystem<N>, const N: usize>(
        system: &S,
        times: impl Iterator<Item = f64>,
        layout: &[(usize, usize)],
    ) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>) {
        let h = layout.len();
        let mut a = DMatrix::<f64>::zeros(h, h);
        let mut c = DMatrix::<f64>::zeros(h, h);
        let mut b = DVector::<f64>::zeros(h);
        for t in times {
            let (base, jacobian) = affine_at(system, t);
            for (r, &(_, vel)) in layout.iter().enumerate() {
                b[r] += base[vel];
            }
            for (j, &(disp, vel_j)) in layout.iter().enumerate() {
                for (r, &(_, vel)) in layout.iter().enumerate() {
                    a[(r, j)] -= jacobian[vel][disp];
                    c[(r, j)] -= jacobian[vel][vel_j];
                }
            }
        }
        (a, c, b)
    }

    /// The static equilibrium `q = Ā⁻¹ b̄`, or `None` if `Ā` is singular.
    pub fn static_displacement(&self) -> Option<DVector<f64>> {
        self.stiffness_over_mass
            .clone()
            .lu()
            .solve(&self.load_over_mass)
    }

    /// The slowest decay rate of the free response, `min |Re λ|` over the eigenvalues `λ` of the
    /// state matrix `[[0, I], [−Ā, −C̄]]`, 1/s; `None` if they cannot be computed.
    pub fn slowest_decay_rate(&self) -> Option<f64> {
        eigenvalues(&self.state_matrix())
            .map(|l| l.iter().map(|z| z.re.abs()).fold(f64::INFINITY, f64::min))
    }

    /// The state matrix `[[0, I], [−Ā, −C̄]]` of the averaged system for the state `[q, q̇]`
    /// (`2H × 2H`; 1/s and 1/s² in its blocks): `ẏ = A y + [0, b̄]`.
    pub fn state_matrix(&self) -> DMatrix<f64> {
        let h = self.stiffness_over_mass.nrows();
        let mut a = DMatrix::<f64>::zeros(2 * h, 2 * h);
        for i in 0..h {
            a[(i, h + i)] = 1.0;
            for j in 0..h {
                a[(h + i, j)] = -self.stiffness_over_mass[(i, j)];
                a[(h + i, h + j)] = -self.damping_over_mass[(i, j)];
            }
        }
        a
    }

    /// [`AveragedSystem::state_matrix`] in the state order of a system of `N` states whose
    /// degree of freedom `r` has its displacement and velocity at `layout[r]` (as given to
    /// [`AveragedSystem::of_layout`]); rows and columns of states outside the layout are zero.
    pub fn state_matrix_in<const N: usize>(&self, layout: &[(usize, usize)]) -> [[f64; N]; N] {
        let a = self.state_matrix();
        let h = layout.len();
        let index = |i: usize| if i < h { layout[i].0 } else { layout[i - h].1 };
        let mut out = [[0.0; N]; N];
        for i in 0..2 * h {
            for j in 0..2 * h {
                out[index(i)][index(j)] = a[(i, j)];
            }
        }
        out
    }

    /// Undamped natural angular frequencies `sqrt(|λ|)` of `Ā`, rad/s, ascending; `None` if `Ā`
    /// is not finite or its eigenvalues do not converge (`eigenvalues`, bounded).
    pub fn natural_angular_frequencies(&self) -> Option<Vec<f64>> {
        let mut w: Vec<f64> = eigenvalues(&self.stiffness_over_mass)?
            .iter()
            .map(|l| l.norm().sqrt())
            .collect();
        w.sort_by(f64::total_cmp);
        Some(w)
    }
}

/// The eigenvalues of `m` ([`crate::eigenvalues::eigenvalues`], bounded at
/// [`crate::eigenvalues::STEPS_PER_EIGENVALUE`] steps per row), or `None` if `m` has an entry
/// that is not finite or the iteration does not converge.
pub(crate) fn eigenvalues(m: &DMatrix<f64>) -> Option<DVector<Complex<f64>>> {
    let steps = crate::eigenvalues::STEPS_PER_EIGENVALUE * m.nrows();
    crate::eigenvalues::eigenvalues(m, steps).map(DVector::from_vec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::test_problems::DampedOscillator;
    use approx::assert_relative_eq;

    #[test]
    fn oscillator_averages_to_its_own_stiffness_and_zero_mean_force() {
        let o = DampedOscillator {
            mass: 2.0,
            damping: 0.3,
            stiffness: 800.0,
            force: 5.0,
            force_hz: 3.0,
        };
        let avg = AveragedSystem::of(&o, 1.0 / 3.0, 16);
        assert_relative_eq!(avg.stiffness_over_mass[(0, 0)], 400.0, max_relative = 1e-14);
        assert!(avg.load_over_mass[0].abs() < 1e-14);
        assert_relative_eq!(avg.damping_over_mass[(0, 0)], 0.15, max_relative = 1e-14);
        assert_relative_eq!(
            avg.natural_angular_frequencies().unwrap()[0],
            20.0,
            max_relative = 1e-14
        );
    }
}
