//! Exponential Adams–Bashforth–Moulton of order 6 in PECE mode, fixed steps (the exponential
//! Adams methods of Nørsett, 1969; Hochbruck & Ostermann, *Acta Numerica* 19, 2010, §2.5): the
//! system `ẏ = L y + N(t, y)` is split into a constant linear part `L`, integrated exactly, and
//! the rest `N = f − L y`, replaced over each step by the polynomial through its last six values.
//!
//! Over a step from `tₙ`, `y(tₙ + h) = e^{Lh} y(tₙ) + ∫₀ʰ e^{L(h−s)} N(tₙ + s) ds`. With `p` the
//! polynomial of degree 5 through `N` at the nodes `σⱼ h` (in units of the step from `tₙ`),
//! `p(s) = Σₖ cₖ (s/h)ᵏ` and `∫₀ʰ e^{L(h−s)} sᵏ ds = hᵏ⁺¹ k! φₖ₊₁(Lh)`, so
//!
//! ```text
//! yₙ₊₁ = e^{Lh} yₙ + Σⱼ Bⱼ Nⱼ,   Bⱼ = h Σₖ k! φₖ₊₁(Lh) Wₖⱼ,
//! ```
//!
//! `W` the inverse of the Vandermonde matrix `Vⱼₖ = σⱼᵏ`. The predictor takes the nodes
//! `σ = 0, −1, …, −5` (`Nₙ … Nₙ₋₅`), the corrector `σ = 1, 0, …, −4` (the predicted `N*ₙ₊₁`,
//! then `Nₙ … Nₙ₋₄`). At `L = 0`, `φₖ(0) = 1/k!` and the weights are those of [`super::Abm6`]
//! (a test checks it). The φ-functions come from the exponential of the block matrix with `Lh`
//! in its corner and identities on its block superdiagonal ([`phi_functions`]).
//!
//! What this buys: `L` takes the stiff modes exactly, so no mode sets the step; the polynomial
//! interpolates the excitations and the varying part of the stiffness, which vary on the
//! response's own time scale. One evaluation of the excitations per step (at its end), two of the
//! derivative. The start and every kink of the inputs are taken as [`super::Abm6`] takes them,
//! by RK4 steps, with 32 substeps each (`ω h ≤ 0.12` for the 30.8 kHz torsional mode at one step
//! per sample).
//!
//! Stability: the linear part is exact, the varying part `δA(t) = ∂f/∂y − L` is explicit. The
//! simulator's `L` is the averaged system's state matrix, so `δA` is the time variation of the
//! stiffnesses about their means (docs/model.md §9.15).

use nalgebra::{DMatrix, SMatrix};

use super::abm6::{rk4_start, StartSchedule};
use super::{
    jacobian_at, IntegrationStats, Integrator, Observer, OdeSystem, SampleGrid, SampleStepper,
};
use crate::error::IntegrationError;

/// Samples whose step instants the excitations are asked for at once.
const FORCING_BLOCK: u64 = 64;

/// RK4 substeps per step of the start: its error, `(ωh/32)⁵/120` for a mode the step takes
/// whole (`ωh = 3.8` for the drive's 30.8 kHz torsional mode at one step per sample: 1e-7), is
/// then below the method's own. ABM6 needs 8, at its eight times smaller steps.
const START_SUBSTEPS: usize = 32;

/// The order of the method: the number of nodes of each polynomial.
const ORDER: usize = 6;

/// Exponential ABM6 (PECE) with `substeps` fixed steps per output sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Eabm6 {
    /// Steps per output sample, at least 1; `None` (the default): the fewest that do not grow on
    /// the system frozen at given instants ([`Eabm6::stable_for`]), which the simulator
    /// chooses per subsystem; 1 where nothing says otherwise.
    pub substeps: Option<u32>,
}

/// The most steps per sample [`Eabm6::stable_for`] tries (64).
pub const EABM6_MAX_AUTO_STEPS: u32 = 64;

/// `ω_max h` for which the simulator chooses EABM6's steps when the record holds free vibration
/// (a varying speed or load, or a settling too short for the free response to decay): 0.25, 5
/// steps per sample for exp1's translation (its frozen 8153 Hz mode) and 16 for its torsion
/// (docs/model.md §9.15).
pub const EABM6_TRANSIENT_LIMIT: f64 = 0.25;

/// Largest growth per step [`Eabm6::stable_for`] accepts: `1 + 1e-9` (an undamped mode's exact
/// step has modulus 1 to rounding).
pub const EABM6_GROWTH_LIMIT: f64 = 1.0 + 1e-9;

/// The matrices of one step of `h` about the linear part `L`, each stored by columns
/// (`m[k][r]` is row `r` of column `k`).
#[derive(Debug, Clone, PartialEq)]
pub struct Eabm6Coefficients<const N: usize> {
    /// `L`, 1/s.
    pub linear: Columns<N>,
    /// `e^{Lh}`.
    pub exp: Columns<N>,
    /// The predictor's weights `B₀ … B₅` of `Nₙ … Nₙ₋₅`, s.
    pub predictor: [Columns<N>; ORDER],
    /// The corrector's weights of `N*ₙ₊₁, Nₙ … Nₙ₋₄`, s.
    pub corrector: [Columns<N>; ORDER],
}

/// An `N × N` matrix stored by columns: `m[k][r]` is the entry of row `r`, column `k`.
pub type Columns<const N: usize> = [[f64; N]; N];

fn columns<const N: usize>(m: &SMatrix<f64, N, N>) -> Columns<N> {
    std::array::from_fn(|k| std::array::from_fn(|r| m[(r, k)]))
}

/// `acc + m x`, accumulated column by column (which vectorises over the rows), over the columns
/// `from..N` (`x` is zero before them).
#[inline(always)]
fn mul_add<const N: usize>(
    mut acc: [f64; N],
    m: &Columns<N>,
    x: &[f64; N],
    from: usize,
) -> [f64; N] {
    for k in from..N {
        let (column, xk) = (&m[k], x[k]);
        for r in 0..N {
            acc[r] += column[r] * xk;
        }
    }
    acc
}

impl<const N: usize> Eabm6Coefficients<N> {
    /// The step's matrices for linear part `linear` (row-major, 1/s) and step `h` (s); `None`
    /// if an entry of `linear · h` is not finite.
    pub fn new(linear: &[[f64; N]; N], h: f64) -> Option<Self> {
        if !linear.iter().flatten().all(|v| (v * h).is_finite()) {
            return None;
        }
        let l = SMatrix::<f64, N, N>::from_fn(|r, k| linear[r][k]);
        let phi = phi_functions(&l, h, ORDER);
        let weights = |first_node: f64| -> [Columns<N>; ORDER] {
            let w = inverse_vandermonde(first_node);
            std::array::from_fn(|j| {
                let mut b = SMatrix::<f64, N, N>::zeros();
                let mut factorial = 1.0;
                for k in 0..ORDER {
                    if k > 0 {
                        factorial *= k as f64;
                    }
                    b += phi[k + 1] * (h * factorial * w[(k, j)]);
                }
                columns(&b)
            })
        };
        Some(Eabm6Coefficients {
            linear: columns(&l),
            exp: columns(&phi[0]),
            predictor: weights(0.0),
            corrector: weights(1.0),
        })
    }
}

/// The `setting` of [`IntegrationError::Setting`] for a linear part (the averaged system
/// matrix) that is not finite: no option of the method but the model's values
/// ([`crate::config::explain`] says so).
pub(crate) const LINEAR_PART: &str = "linear part";

fn not_finite() -> IntegrationError {
    IntegrationError::Setting {
        setting: LINEAR_PART,
        value: "not finite, or its eigenvalues do not converge".to_string(),
        expected: "finite entries".to_string(),
    }
}

impl<const N: usize> Eabm6Coefficients<N> {
    /// The growth of one step on the unforced system `ẏ = J y` frozen at an instant
    /// (`jacobian = J`, row-major): the spectral radius of the step's recurrence. With
    /// `δ = J − L` the varying part and `Nⱼ = δ yⱼ`,
    ///
    /// ```text
    /// y* = E yₙ + Σₘ Bₘ Nₙ₋ₘ,   yₙ₊₁ = E yₙ + C₀ δ y* + Σₘ₌₁⁵ Cₘ Nₙ₊₁₋ₘ.
    /// ```
    ///
    /// Only the rows `R` where `δ` is not zero carry history, so the recurrence acts on
    /// `[yₙ, nₙ₋₁, …, nₙ₋₅]` with `nⱼ = δ_R yⱼ` (`N + 5|R|` numbers; for the drive's `[q, q̇]`
    /// subsystems `|R| = N/2`):
    ///
    /// ```text
    /// yₙ₊₁ = (E + C₀ δ (E + B₀ δ) + C₁ δ) yₙ + Σᵢ₌₁⁵ (C₀ δ Bᵢ + Cᵢ₊₁) nₙ₋ᵢ   (C₆ = 0),
    /// nₙ   = δ_R yₙ,
    /// ```
    ///
    /// `Bᵢ`, `Cᵢ` restricted to the columns `R`. `None` if an entry of the recurrence is not
    /// finite or its eigenvalues do not converge.
    pub fn growth(&self, jacobian: &[[f64; N]; N]) -> Option<f64> {
        let m = self.recurrence(jacobian)?;
        let steps = crate::eigenvalues::STEPS_PER_EIGENVALUE * m.nrows();
        crate::eigenvalues::spectral_radius(&m, steps)
    }

    /// The matrix of the step recurrence whose spectral radius is [`Self::growth`], balanced (a
    /// diagonal similarity, which keeps its eigenvalues); `None` if an entry is not finite.
    pub fn recurrence(&self, jacobian: &[[f64; N]; N]) -> Option<DMatrix<f64>> {
        let from_columns = |m: &Columns<N>| DMatrix::<f64>::from_fn(N, N, |r, k| m[k][r]);
        let l = from_columns(&self.linear);
        let delta = DMatrix::<f64>::from_fn(N, N, |r, k| jacobian[r][k]) - &l;
        let rows: Vec<usize> = (0..N)
            .filter(|&r| delta.row(r).iter().any(|v| *v != 0.0))
            .collect();
        let r = rows.len();
        let e = from_columns(&self.exp);
        // The columns `R` of a weight, and the rows `R` of δ.
        let on_rows = |m: &Columns<N>| DMatrix::<f64>::from_fn(N, r, |i, j| m[rows[j]][i]);
        let b: Vec<DMatrix<f64>> = self.predictor.iter().map(on_rows).collect();
        let c: Vec<DMatrix<f64>> = self.corrector.iter().map(on_rows).collect();
        let delta_r = DMatrix::<f64>::from_fn(r, N, |i, k| delta[(rows[i], k)]);
        let c0_delta = &c[0] * &delta_r;
        let size = N + (ORDER - 1) * r;
        let mut m = DMatrix::<f64>::zeros(size, size);
        let first = &e + &c0_delta * (&e + &b[0] * &delta_r) + &c[1] * &delta_r;
        m.view_mut((0, 0), (N, N)).copy_from(&first);
        for i in 1..ORDER {
            let mut block = &c0_delta * &b[i];
            if i + 1 < ORDER {
                block += &c[i + 1];
            }
            m.view_mut((0, N + (i - 1) * r), (N, r)).copy_from(&block);
        }
        if r > 0 {
            m.view_mut((N, 0), (r, N)).copy_from(&delta_r);
            for i in 0..(ORDER - 2) * r {
                m[(N + r + i, N + i)] = 1.0;
            }
        }
        if !m.iter().all(|v| v.is_finite()) {
            return None;
        }
        // The state and the history's accelerations differ in scale by about ω² (1e9 for the
        // drive): balanced first (a diagonal similarity), the eigenvalues come out accurate
        // (unbalanced, the drive's 0.999 came out as 1.35).
        nalgebra::linalg::balancing::balance_parlett_reinsch(&mut m);
        Some(m)
    }
}

/// `W = V⁻¹` for the nodes `σⱼ = first_node − j`, `j = 0..6`, `Vⱼₖ = σⱼᵏ`: the polynomial
/// through values `vⱼ` at the nodes is `Σₖ (W v)ₖ σᵏ`.
fn inverse_vandermonde(first_node: f64) -> SMatrix<f64, ORDER, ORDER> {
    let v = SMatrix::<f64, ORDER, ORDER>::from_fn(|j, k| (first_node - j as f64).powi(k as i32));
    v.try_inverse()
        .expect("a Vandermonde matrix of distinct nodes is invertible")
}

/// `[e^{A}, φ₁(A), …, φ_p(A)]` for `A = linear · h`: the first block row of the exponential of
/// the `(p + 1)N`-square matrix with `A` in its corner and identities on its block
/// superdiagonal (Al-Mohy & Higham, *SIAM J. Sci. Comput.* 33, 2011, Thm 2.1), by nalgebra's
/// scaling-and-squaring Padé exponential.
pub fn phi_functions<const N: usize>(
    linear: &SMatrix<f64, N, N>,
    h: f64,
    p: usize,
) -> Vec<SMatrix<f64, N, N>> {
    let size = (p + 1) * N;
    let mut m = DMatrix::<f64>::zeros(size, size);
    for r in 0..N {
        for k in 0..N {
            m[(r, k)] = linear[(r, k)] * h;
        }
    }
    for b in 0..p {
        for i in 0..N {
            m[(b * N + i, (b + 1) * N + i)] = 1.0;
        }
    }
    let e = m.exp();
    (0..=p)
        .map(|b| SMatrix::<f64, N, N>::from_fn(|r, k| e[(r, b * N + k)]))
        .collect()
}

/// The system's [`OdeSystem::kinematic_rows`] `K` if `linear`'s first `K` rows are the unit
/// vectors `e_{r+K}` that its rows of `f` are (so `N` is zero there), else 0.
fn kinematic_rows<S: OdeSystem<N>, const N: usize>(system: &S, linear: &[[f64; N]; N]) -> usize {
    let k = system.kinematic_rows();
    let unit =
        (0..k.min(N)).all(|r| (0..N).all(|c| linear[r][c] == if c == r + k { 1.0 } else { 0.0 }));
    if k <= N / 2 && unit {
        k
    } else {
        0
    }
}

impl Eabm6 {
    /// The steps per sample: as given, else 1.
    pub fn steps(&self) -> u32 {
        self.substeps.unwrap_or(1)
    }

    /// The fewest steps per sample at `sample_rate` (Hz) that keep `omega_max h ≤`
    /// [`EABM6_TRANSIENT_LIMIT`] for the fastest mode `omega_max` (rad/s): what a record holding
    /// free vibration needs, since the varying stiffness times that mode's free vibration is
    /// part of what the polynomials interpolate (docs/model.md §9.15).
    pub fn steps_for_transients(omega_max: f64, sample_rate: f64) -> u32 {
        super::Abm6::steps_within(omega_max, sample_rate, EABM6_TRANSIENT_LIMIT)
    }

    /// These settings, with the steps chosen when not given: the fewest (up to
    /// [`EABM6_MAX_AUTO_STEPS`]) for which one step about `linear` grows by at most
    /// [`EABM6_GROWTH_LIMIT`] on each of the `frozen` systems (`(t, ∂f/∂y at t)`, row-major) at
    /// `sample_rate` (Hz) ([`Eabm6Coefficients::growth`]). Steps that are given are checked the
    /// same way. [`IntegrationError::Grows`] names the instant and the steps that would do.
    pub fn stable_for<const N: usize>(
        self,
        linear: &[[f64; N]; N],
        frozen: &[(f64, [[f64; N]; N])],
        sample_rate: f64,
    ) -> Result<Eabm6, IntegrationError> {
        self.stable_from(1, linear, frozen, sample_rate)
    }

    /// As [`Eabm6::stable_for`], the steps chosen (when not given) from `fewest` on: for a
    /// record that holds free vibration, [`Eabm6::steps_for_transients`].
    pub fn stable_from<const N: usize>(
        self,
        fewest: u32,
        linear: &[[f64; N]; N],
        frozen: &[(f64, [[f64; N]; N])],
        sample_rate: f64,
    ) -> Result<Eabm6, IntegrationError> {
        let fewest = fewest.clamp(1, EABM6_MAX_AUTO_STEPS);
        self.check(0.0, sample_rate)?;
        // The worst instant for `steps` per sample: (growth, time).
        let worst = |steps: u32| -> Result<(f64, f64), IntegrationError> {
            let h = 1.0 / (sample_rate * f64::from(steps));
            let c = Eabm6Coefficients::new(linear, h).ok_or_else(not_finite)?;
            let mut worst = (0.0, 0.0);
            for (t, jacobian) in frozen {
                let g = c.growth(jacobian).ok_or_else(not_finite)?;
                if g > worst.0 {
                    worst = (g, *t);
                }
            }
            Ok(worst)
        };
        let grows =
            |steps: u32, (growth, time): (f64, f64), steps_needed| IntegrationError::Grows {
                method: "EABM6",
                step: 1.0 / (sample_rate * f64::from(steps)),
                time,
                growth,
                steps,
                steps_needed,
            };
        // The fewest steps from `from` on (up to the most tried) that do not grow.
        let first_stable = |from: u32| -> Result<Option<u32>, IntegrationError> {
            for steps in from..=EABM6_MAX_AUTO_STEPS {
                if worst(steps)?.0 <= EABM6_GROWTH_LIMIT {
                    return Ok(Some(steps));
                }
            }
            Ok(None)
        };
        if let Some(steps) = self.substeps {
            let w = worst(steps)?;
            if w.0 <= EABM6_GROWTH_LIMIT {
                return Ok(self);
            }
            let needed = first_stable(steps + 1).ok().flatten();
            return Err(grows(steps, w, needed));
        }
        match first_stable(fewest)? {
            Some(steps) => Ok(Eabm6 {
                substeps: Some(steps),
            }),
            None => Err(grows(
                EABM6_MAX_AUTO_STEPS,
                worst(EABM6_MAX_AUTO_STEPS)?,
                None,
            )),
        }
    }

    /// Integrates `system` about the linear part `linear` (row-major, 1/s): as
    /// [`Integrator::integrate`], with `L = linear`.
    pub fn integrate_about<S: OdeSystem<N>, const N: usize>(
        &self,
        system: &S,
        linear: &[[f64; N]; N],
        y0: [f64; N],
        grid: SampleGrid,
        observer: &mut impl Observer<N>,
    ) -> Result<IntegrationStats, IntegrationError> {
        let mut stepper = Eabm6Stepper::new(*self, system, linear, y0, grid.sample_rate)?;
        super::drive(&mut stepper, system, grid, observer)
    }
}

impl Integrator for Eabm6 {
    fn name(&self) -> &'static str {
        "eabm6"
    }

    /// Refuses `substeps = 0`. The linear part has no stability limit, so `omega_max` is not
    /// checked.
    fn check(&self, _omega_max: f64, sample_rate: f64) -> Result<(), IntegrationError> {
        super::check_fixed_step("EABM6", self.steps(), 0.0, sample_rate, 1.0)
    }

    /// Integrates with step `h = 1/(sample_rate·substeps)` (one step per sample when the steps
    /// are not given) about the system's Jacobian at `t = 0` ([`jacobian_at`]), calling
    /// `observer` at every output sample with the state and its derivative (the step's last
    /// evaluation).
    fn integrate<S: OdeSystem<N>, const N: usize>(
        &self,
        system: &S,
        y0: [f64; N],
        grid: SampleGrid,
        observer: &mut impl Observer<N>,
    ) -> Result<IntegrationStats, IntegrationError> {
        self.integrate_about(system, &jacobian_at(system, 0.0), y0, grid, observer)
    }
}

/// The exponential ABM6 integration of one system, advanced one output sample at a time.
pub(crate) struct Eabm6Stepper<'a, S: OdeSystem<N>, const N: usize> {
    system: &'a S,
    c: Eabm6Coefficients<N>,
    /// The leading rows of `N` that are zero ([`kinematic_rows`]).
    kinematic: usize,
    substeps: usize,
    h: f64,
    sample_rate: f64,
    /// The excitations at the step instants of the current block of samples.
    forcing: Vec<S::Forcing>,
    y: [f64; N],
    /// `f(t, y)` at the current sample.
    f: [f64; N],
    /// `N = f − L y` of the last six steps, a ring: `N(n − m)` at `hist[(newest + m) % 6]`.
    hist: [[f64; N]; ORDER],
    newest: usize,
    /// Which steps are RK4 steps (as ABM6's).
    start: StartSchedule,
    stats: IntegrationStats,
}

impl<'a, S: OdeSystem<N>, const N: usize> Eabm6Stepper<'a, S, N> {
    pub(crate) fn new(
        method: Eabm6,
        system: &'a S,
        linear: &[[f64; N]; N],
        y0: [f64; N],
        sample_rate: f64,
    ) -> Result<Self, IntegrationError> {
        method.check(0.0, sample_rate)?;
        let substeps = method.steps() as usize;
        let h = 1.0 / (sample_rate * substeps as f64);
        let c = Eabm6Coefficients::new(linear, h).ok_or_else(not_finite)?;
        let f = system.derivative(&system.forcing(0.0), &y0);
        let mut hist = [[0.0; N]; ORDER];
        let kinematic = kinematic_rows(system, linear);
        hist[0] = rest(&c.linear, &f, &y0, kinematic);
        Ok(Eabm6Stepper {
            system,
            c,
            kinematic,
            substeps,
            h,
            sample_rate,
            forcing: vec![S::Forcing::default(); FORCING_BLOCK as usize * substeps + 1],
            y: y0,
            f,
            hist,
            newest: 0,
            start: StartSchedule::new(system),
            stats: IntegrationStats {
                derivative_evaluations: 1,
                ..IntegrationStats::default()
            },
        })
    }
}

/// `f − L y`, whose first `kinematic` rows are zero ([`OdeSystem::kinematic_rows`]: there
/// `fᵣ = yᵣ₊ₖ` and `L`'s row is the unit vector that picks it, so the difference is exactly 0).
#[inline(always)]
fn rest<const N: usize>(
    linear: &Columns<N>,
    f: &[f64; N],
    y: &[f64; N],
    kinematic: usize,
) -> [f64; N] {
    let mut out = [0.0; N];
    out[kinematic..].copy_from_slice(&f[kinematic..]);
    for k in 0..N {
        let (column, yk) = (&linear[k], y[k]);
        for r in kinematic..N {
            out[r] -= column[r] * yk;
        }
    }
    out
}

impl<S: OdeSystem<N>, const N: usize> Eabm6Stepper<'_, S, N> {
    /// One PECE step to the excitations `end` (at the step's end), the first `kinematic` rows of
    /// `N` being zero: predict, evaluate, correct, evaluate (into `y`, `f`). The history's sums
    /// of the predictor and of the corrector are accumulated in one pass over the history.
    #[inline(always)]
    fn exponential_step(&mut self, end: &S::Forcing, kinematic: usize) {
        let c = &self.c;
        let ey = mul_add([0.0; N], &c.exp, &self.y, 0);
        let (mut predicted, mut history) = (ey, [0.0; N]);
        for m in 0..ORDER {
            let n = &self.hist[(self.newest + m) % ORDER];
            let (b, corrector) = (&c.predictor[m], c.corrector.get(m + 1));
            for k in kinematic..N {
                let nk = n[k];
                for r in 0..N {
                    predicted[r] += b[k][r] * nk;
                }
                if let Some(cm) = corrector {
                    for r in 0..N {
                        history[r] += cm[k][r] * nk;
                    }
                }
            }
        }
        let fp = self.system.derivative(end, &predicted);
        let np = rest(&c.linear, &fp, &predicted, kinematic);
        let corrected: [f64; N] = std::array::from_fn(|r| ey[r] + history[r]);
        self.y = mul_add(corrected, &c.corrector[0], &np, kinematic);
        self.f = self.system.derivative(end, &self.y);
        self.stats.derivative_evaluations += 1;
    }
}

impl<S: OdeSystem<N>, const N: usize> SampleStepper<N> for Eabm6Stepper<'_, S, N> {
    fn state(&self) -> &[f64; N] {
        &self.y
    }

    fn derivative(&self) -> &[f64; N] {
        &self.f
    }

    fn stats(&self) -> IntegrationStats {
        self.stats
    }

    fn advance(&mut self, j: u64) {
        let (system, s, h) = (self.system, self.substeps, self.h);
        let t = j as f64 / self.sample_rate;
        let in_block = (j % FORCING_BLOCK) as usize;
        if in_block == 0 {
            system.forcing_on_grid(t, h, &mut self.forcing);
        }
        for i in 0..s {
            let end = self.forcing[in_block * s + i + 1];
            let end = &end;
            let t_step = t + i as f64 * h;
            if self.start.rk4_step(system, t_step, h) {
                self.y = rk4_start(system, self.y, self.f, t_step, h, end, START_SUBSTEPS);
                self.stats.derivative_evaluations += 4 * START_SUBSTEPS as u64 - 1;
                self.f = system.derivative(end, &self.y);
            } else if self.kinematic == N / 2 {
                // The drive's subsystems: the same operations with the bounds known at compile
                // time, so the loops unroll.
                self.exponential_step(end, N / 2);
            } else {
                self.exponential_step(end, self.kinematic);
            }
            self.newest = (self.newest + ORDER - 1) % ORDER;
            self.hist[self.newest] = rest(&self.c.linear, &self.f, &self.y, self.kinematic);
            self.stats.derivative_evaluations += 1;
        }
        self.stats.steps += s as u64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Adams–Bashforth 6 and Adams–Moulton 6 (abm6.rs's tables, Hairer, Nørsett & Wanner III.1).
    const AB: [f64; 6] = [4277.0, -7923.0, 9982.0, -7298.0, 2877.0, -475.0];
    const AM: [f64; 6] = [475.0, 1427.0, -798.0, 482.0, -173.0, 27.0];

    #[test]
    fn about_a_zero_linear_part_the_weights_are_abm6s() {
        let h = 1e-3;
        let c = Eabm6Coefficients::<1>::new(&[[0.0]], h).unwrap();
        assert_eq!(c.exp, [[1.0]]);
        for j in 0..ORDER {
            let (p, q) = (c.predictor[j][0][0], c.corrector[j][0][0]);
            assert!((p - h * AB[j] / 1440.0).abs() <= 1e-12 * h, "B{j} = {p}");
            assert!((q - h * AM[j] / 1440.0).abs() <= 1e-12 * h, "C{j} = {q}");
        }
    }

    #[test]
    fn about_a_scalar_decay_the_weights_integrate_the_polynomials_exactly() {
        // For ẏ = λ y + p(t) with p of degree ≤ 5, the step is exact: check the predictor on
        // p = s⁵ (s from tₙ) against ∫₀ʰ e^{λ(h−s)} s⁵ ds by a fine Simpson rule.
        let (lambda, h) = (-3.0e4, 2e-5);
        let c = Eabm6Coefficients::<1>::new(&[[lambda]], h).unwrap();
        let p = |s: f64| s.powi(5);
        let step: f64 = (0..ORDER)
            .map(|j| c.predictor[j][0][0] * p(-(j as f64) * h))
            .sum();
        let n = 20_000;
        let simpson: f64 = (0..=n)
            .map(|i| {
                let s = h * i as f64 / n as f64;
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * (lambda * (h - s)).exp() * p(s)
            })
            .sum::<f64>()
            * h
            / (3.0 * n as f64);
        assert!(
            (step - simpson).abs() <= 1e-9 * simpson.abs(),
            "{step:e} vs {simpson:e}"
        );
        assert!((c.exp[0][0] - (lambda * h).exp()).abs() <= 1e-15);
    }
}

#[cfg(test)]
mod growth_tests {
    use super::*;

    /// The growth by running the stepper's recurrence: the ratio of the state's norm over many
    /// steps of the frozen, unforced system, from the recurrence itself.
    fn growth_by_steps<const N: usize>(
        c: &Eabm6Coefficients<N>,
        jacobian: &[[f64; N]; N],
        steps: usize,
    ) -> f64 {
        let f = |y: &[f64; N]| -> [f64; N] {
            std::array::from_fn(|r| (0..N).map(|k| jacobian[r][k] * y[k]).sum())
        };
        let mut y = [0.0; N];
        y[0] = 1.0;
        y[N - 1] = 0.3;
        let mut hist = vec![rest(&c.linear, &f(&y), &y, 0); ORDER];
        let mut norms = Vec::new();
        for _ in 0..steps {
            let ey = mul_add([0.0; N], &c.exp, &y, 0);
            let mut p = ey;
            for (b, n) in c.predictor.iter().zip(&hist) {
                p = mul_add(p, b, n, 0);
            }
            let np = rest(&c.linear, &f(&p), &p, 0);
            let mut q = mul_add(ey, &c.corrector[0], &np, 0);
            for (b, n) in c.corrector[1..].iter().zip(&hist) {
                q = mul_add(q, b, n, 0);
            }
            y = q;
            hist.rotate_right(1);
            hist[0] = rest(&c.linear, &f(&y), &y, 0);
            norms.push(y.iter().map(|v| v * v).sum::<f64>().sqrt());
        }
        (norms[steps - 1] / norms[steps / 2 - 1]).powf(1.0 / (steps - steps / 2) as f64)
    }

    #[test]
    fn the_growth_is_that_of_the_stepper_s_recurrence() {
        // An oscillator about a mean stiffness 1, frozen at 1.6 (stable) and at 3 (growing at
        // this step).
        let linear = [[0.0, 1.0], [-1.0, -0.01]];
        let c = Eabm6Coefficients::new(&linear, 1.0).unwrap();
        for k in [1.6, 3.0] {
            let jacobian = [[0.0, 1.0], [-k, -0.01]];
            let g = c.growth(&jacobian).unwrap();
            let by_steps = growth_by_steps(&c, &jacobian, 400);
            assert!((g - by_steps).abs() < 5e-3, "k {k}: {g} vs {by_steps}");
        }
    }

    /// The growth from the recurrence on all six past states, `6N` numbers (block `i` of the
    /// first row `C₀δBᵢδ + Cᵢ₊₁δ`, plus `E + C₀δE` for `i = 0`), balanced as [`Eabm6Coefficients::growth`].
    fn growth_full<const N: usize>(c: &Eabm6Coefficients<N>, jacobian: &[[f64; N]; N]) -> f64 {
        let from_columns = |m: &Columns<N>| DMatrix::<f64>::from_fn(N, N, |r, k| m[k][r]);
        let l = from_columns(&c.linear);
        let delta = DMatrix::<f64>::from_fn(N, N, |r, k| jacobian[r][k]) - &l;
        let e = from_columns(&c.exp);
        let b: Vec<DMatrix<f64>> = c.predictor.iter().map(from_columns).collect();
        let cc: Vec<DMatrix<f64>> = c.corrector.iter().map(from_columns).collect();
        let c0_delta = &cc[0] * &delta;
        let size = ORDER * N;
        let mut m = DMatrix::<f64>::zeros(size, size);
        for i in 0..ORDER {
            let mut block = &c0_delta * &b[i] * &delta;
            if i == 0 {
                block += &e + &c0_delta * &e;
            }
            if i + 1 < ORDER {
                block += &cc[i + 1] * &delta;
            }
            m.view_mut((0, i * N), (N, N)).copy_from(&block);
            if i + 1 < ORDER {
                for r in 0..N {
                    m[((i + 1) * N + r, i * N + r)] = 1.0;
                }
            }
        }
        nalgebra::linalg::balancing::balance_parlett_reinsch(&mut m);
        let schur = nalgebra::Schur::try_new(m, f64::EPSILON, 100_000).unwrap();
        schur
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_reduced_recurrence_has_the_full_one_s_growth() {
        // Two coupled oscillators at the drive's scales (8 kHz, 1 % damping, 51.2 kHz steps),
        // stiffness ±40 % and a coupling off the mean: the history in accelerations is 1e9 times
        // the state.
        let w = std::f64::consts::TAU * 8000.0;
        let (k, c) = (w * w, 2.0 * 0.01 * w);
        let linear = [
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-k, 0.1 * k, -c, 0.0],
            [0.1 * k, -1.3 * k, 0.0, -c],
        ];
        let co = Eabm6Coefficients::new(&linear, 1.0 / 51_200.0).unwrap();
        for (a, b) in [(1.4, 0.6), (0.6, 1.4), (1.0, 1.0)] {
            let mut j = linear;
            j[2][0] = -a * k;
            j[3][1] = -1.3 * b * k;
            j[2][1] = 0.15 * k;
            let (reduced, full) = (co.growth(&j).unwrap(), growth_full(&co, &j));
            assert!((reduced - full).abs() < 1e-9, "{reduced} vs {full}");
            let by_steps = growth_by_steps(&co, &j, 1000);
            assert!((reduced - by_steps).abs() < 5e-3, "{reduced} vs {by_steps}");
        }
    }
}
