//! The thin-wall bearing roller model between the equivalent cam (EC) and the equivalent
//! flexspline (EFS): paper Sec. 3.2, Eq. 9-16, docs/model.md §3.
//!
//! Rollers sit at fixed absolute angles `θi = θ0 + 2π (i − 1)/Nr`; the deformed EFS is the ellipse
//! `ρ(θ') = a b / sqrt(a² cos²θ' + b² sin²θ')` of the rotating frame OX'Y' (major axis `a` along
//! Y', Eq. 10, 12). Roller `i` is compressed by `Δρi = ρ(θi − ωn t) − R` (Eq. 10) and pushes with
//! `Fri = kf max(Δρi, 0)` along the ellipse's outward normal, plus a friction force `μ Fri`
//! (Eq. 9, 13). Two compositions into the equivalent stiffnesses `kwfx, kwfy, kwfτ` are offered
//! ([`RollerForm`]): the paper's literal one (Eq. 11, 14, 15), which degenerates for evenly spaced
//! rollers, and the stiffness form (the default; docs/model.md §3), a sum of the loaded rollers' normal
//! springs. [`RollerSet::fit`] fits either to the Eq. 16 series by an exact DFT over one period.
//!
//! Everything is a function of the wave angle `s = ωn t`, rad; the stiffness has period `π` of
//! wave angle (`1/(2 fn)` in time), so order `2k` of `fn` is `cos(2k s + ψ)`.

use std::f64::consts::PI;

use realfft::num_complex::Complex64;
use realfft::RealFftPlanner;
use thiserror::Error;

use crate::series::StiffnessSeries;

/// An invalid roller model input (docs/model.md §3); each names the field and its valid range.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RollerError {
    /// The semi-axes must satisfy `a > b > 0` (major axis `a` along Y', Eq. 10).
    #[error("rollers.semi_axes: need semi_major > semi_minor > 0 (got a = {a}, b = {b})")]
    SemiAxes {
        /// Semi-major axis `a`, m.
        a: f64,
        /// Semi-minor axis `b`, m.
        b: f64,
    },
    /// No rollers.
    #[error("rollers.count: need at least 1 roller (got 0)")]
    NoRollers,
    /// The first roller angle must be finite.
    #[error("rollers.first_angle: must be finite (got {0})")]
    FirstAngle(f64),
    /// Contact stiffness `kf` must be positive (Eq. 9).
    #[error("rollers.contact_stiffness: need kf > 0 N/m (got {0})")]
    ContactStiffness(f64),
    /// Friction coefficient `μ` must be non-negative (Eq. 9).
    #[error("rollers.friction: need mu >= 0 (got {0})")]
    Friction(f64),
    /// Undeformed radius `R` must lie in `[b, a]` (otherwise no roller is loaded, or all are).
    #[error("rollers.undeformed_radius: need R in [b, a] = [{b}, {a}] m (got {r})")]
    UndeformedRadius {
        /// Given `R`, m.
        r: f64,
        /// Lower bound `b`, m.
        b: f64,
        /// Upper bound `a`, m.
        a: f64,
    },
    /// Effective radius `rwf` must be positive (Eq. 15).
    #[error("rollers.effective_radius: need rwf > 0 m (got {0})")]
    EffectiveRadius(f64),
    /// The fit needs at least `2 orders + 2` samples.
    #[error("rollers.samples: need samples >= 2 * orders + 2 = {min} (got {got})")]
    Samples {
        /// Given sample count.
        got: usize,
        /// Minimum sample count.
        min: usize,
    },
}

/// Perimeter of the ellipse with semi-axes `a`, `b` (any order, both > 0), m, by the
/// arithmetic-geometric mean (Gauss; quadratically convergent, to rounding):
/// `P = 2π (a² − Σ_{n≥0} 2^{n−1} c_n²) / AGM(a, b)`, `c_0² = a² − b²`, `c_{n+1} = (a_n − b_n)/2`.
pub fn ellipse_perimeter(a: f64, b: f64) -> f64 {
    let (mut an, mut bn) = (a.max(b), a.min(b));
    let mut sum = 0.5 * (an * an - bn * bn);
    let mut pow = 0.5;
    for _ in 0..64 {
        let cn = 0.5 * (an - bn);
        pow *= 2.0;
        let term = pow * cn * cn;
        sum += term;
        let (a1, b1) = (0.5 * (an + bn), (an * bn).sqrt());
        an = a1;
        bn = b1;
        if term <= 1e-18 * sum.abs().max(f64::MIN_POSITIVE) && (an - bn).abs() <= 1e-16 * an {
            break;
        }
    }
    let a0 = a.max(b);
    2.0 * PI * (a0 * a0 - sum) / (0.5 * (an + bn))
}

/// The perimeter-preserving radius `P/(2π)` of the ellipse (docs/model.md §3: the assumed undeformed
/// EFS radius `R`; 0.029763 m for a = 0.031, b = 0.0285 m), m.
pub fn perimeter_preserving_radius(a: f64, b: f64) -> f64 {
    ellipse_perimeter(a, b) / (2.0 * PI)
}

/// How the roller forces are composed into equivalent stiffnesses (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RollerForm {
    /// Each loaded roller is a spring `kf` along its normal (the default):
    /// `kwfx = kf Σ cos²φi`, `kwfy = kf Σ sin²φi`, `kwfτ = (kf/rwf²) Σ (xi sin φi − yi cos φi)²`.
    #[default]
    Stiffness,
    /// The paper's Eq. 11, 14, 15 as printed: resultant loads divided by the mean deflection `Δρ̄`.
    Literal,
}

/// The state of one roller at one wave angle (Eq. 9, 10, 12, 13).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollerState {
    /// Absolute roller angle `θi` from OX, rad.
    pub angle: f64,
    /// Ellipse radius `ρi = ρ(θi − ωn t)` under the roller (Eq. 10, 12), m.
    pub radius: f64,
    /// Deflection `Δρi = ρi − R` (Eq. 10), m; the roller is loaded when it is positive.
    pub deflection: f64,
    /// Radial force `Fri = kf max(Δρi, 0)` (Eq. 9), N.
    pub radial_force: f64,
    /// Friction force `Fμi = μ Fri` (Eq. 9), N.
    pub friction_force: f64,
    /// Absolute normal angle `φi = φi1 + ωn t` (Eq. 13, quadrant kept), rad.
    pub normal_angle: f64,
    /// Contact point `xi = ρi cos θi` in OXY (Eq. 11), m.
    pub x: f64,
    /// Contact point `yi = ρi sin θi` in OXY (Eq. 11), m.
    pub y: f64,
}

/// Resultant roller loads on the EFS at one wave angle, paper Eq. 11.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollerLoads {
    /// `Fx = Σ (Fri cos φi + Fμi sin φi)`, N.
    pub fx: f64,
    /// `Fy = Σ (Fri sin φi − Fμi cos φi)`, N.
    pub fy: f64,
    /// `M = Σ [xi (Fri sin φi − Fμi cos φi) − yi (Fri cos φi + Fμi sin φi)]`, N·m.
    pub m: f64,
}

/// The three equivalent roller stiffnesses at one wave angle (Eq. 14, 15 or the stiffness form).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollerStiffness {
    /// `kwfx`, N/m.
    pub x: f64,
    /// `kwfy`, N/m.
    pub y: f64,
    /// `kwfτ`, N/m, acting at `rwf` (torsional stiffness `rwf² kwfτ`).
    pub tau: f64,
}

/// One stiffness fitted to the Eq. 16 series,
/// `k(t) = mean + Σ_j even_orders[j] cos(2π·2(j+1)·fn t + phases[j])`
/// (the convention of [`StiffnessSeries`]), i.e. `cos(2(j+1) s + phases[j])` in wave angle `s`.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedSeries {
    /// Mean `kl0`, N/m.
    pub mean: f64,
    /// Amplitudes `kln` (≥ 0) of orders 2, 4, 6, ... of fn, N/m.
    pub even_orders: Vec<f64>,
    /// Phases `ψln` of those orders, rad, in (−π, π].
    pub phases: Vec<f64>,
    /// Truncation error: max |model − re-synthesised series| over the fit's samples, N/m.
    pub truncation_error: f64,
}

impl FittedSeries {
    /// Evaluate the series at wave angle `s = ωn t` (Eq. 16), N/m.
    pub fn eval(&self, wave_angle: f64) -> f64 {
        self.mean
            + self
                .even_orders
                .iter()
                .zip(&self.phases)
                .enumerate()
                .map(|(j, (&k, &p))| k * (2.0 * (j as f64 + 1.0) * wave_angle + p).cos())
                .sum::<f64>()
    }

    /// The series in the config's form.
    pub fn to_series(&self) -> StiffnessSeries {
        StiffnessSeries {
            mean: self.mean,
            even_orders: self.even_orders.clone(),
            phases: self.phases.clone(),
        }
    }
}

/// The three fitted Eq. 16 series of one roller set and form.
#[derive(Debug, Clone, PartialEq)]
pub struct RollerFit {
    /// Form that was fitted.
    pub form: RollerForm,
    /// Samples per period (π of wave angle) of the DFT.
    pub samples: usize,
    /// `kwfx(t)`.
    pub x: FittedSeries,
    /// `kwfy(t)`.
    pub y: FittedSeries,
    /// `kwfτ(t)`.
    pub tau: FittedSeries,
}

/// Default number of even orders kept in a fit (docs/model.md §3; Fig. 12 shows seven).
pub const DEFAULT_ORDERS: usize = 7;
/// Default DFT samples per period: large against `Nr` so that the loaded/unloaded switching does
/// not alias into the kept orders (docs/model.md §3).
pub const DEFAULT_SAMPLES: usize = 1 << 16;

/// The thin-wall bearing roller set and the deformed EFS (paper Sec. 3.2, docs/model.md §3).
#[derive(Debug, Clone, PartialEq)]
pub struct RollerSet {
    /// Semi-major axis `a` of the deformed EFS, along Y', m (0.031).
    pub semi_major: f64,
    /// Semi-minor axis `b`, along X', m (0.0285).
    pub semi_minor: f64,
    /// Number of rollers `Nr` (21, assumed).
    pub count: usize,
    /// Absolute angle `θ0` of the first roller from OX, rad (0, assumed).
    pub first_angle: f64,
    /// Contact stiffness `kf` of one roller (Eq. 9), N/m (1e7, assumed).
    pub contact_stiffness: f64,
    /// Friction coefficient `μ` (Eq. 9), dimensionless (0.001, assumed).
    pub friction: f64,
    /// Undeformed EFS radius `R` (Eq. 10), m (assumed: the perimeter-preserving `P/2π`, 0.029763).
    pub undeformed_radius: f64,
    /// Effective radius `rwf` of the roller forces (Eq. 15), m (0.048).
    pub effective_radius: f64,
}

impl RollerSet {
    /// docs/model.md §3's assumed defaults: a = 0.031, b = 0.0285 m, Nr = 21, θ0 = 0, kf = 1e7 N/m,
    /// μ = 0.001, R = P/(2π), rwf = 0.048 m.
    pub fn assumed() -> Self {
        let (a, b) = (0.031, 0.0285);
        RollerSet {
            semi_major: a,
            semi_minor: b,
            count: 21,
            first_angle: 0.0,
            contact_stiffness: 1e7,
            friction: 0.001,
            undeformed_radius: perimeter_preserving_radius(a, b),
            effective_radius: 0.048,
        }
    }

    /// Check the inputs (ranges of [`RollerError`]).
    pub fn validate(&self) -> Result<(), RollerError> {
        let (a, b) = (self.semi_major, self.semi_minor);
        if !(b > 0.0 && a > b && a.is_finite()) {
            return Err(RollerError::SemiAxes { a, b });
        }
        if self.count == 0 {
            return Err(RollerError::NoRollers);
        }
        if !self.first_angle.is_finite() {
            return Err(RollerError::FirstAngle(self.first_angle));
        }
        let kf = self.contact_stiffness;
        if !(kf > 0.0 && kf.is_finite()) {
            return Err(RollerError::ContactStiffness(kf));
        }
        let mu = self.friction;
        if !(mu >= 0.0 && mu.is_finite()) {
            return Err(RollerError::Friction(mu));
        }
        let r = self.undeformed_radius;
        if !(r >= b && r <= a) {
            return Err(RollerError::UndeformedRadius { r, b, a });
        }
        let rwf = self.effective_radius;
        if !(rwf > 0.0 && rwf.is_finite()) {
            return Err(RollerError::EffectiveRadius(rwf));
        }
        Ok(())
    }

    /// Ellipse radius `ρ(θ') = a b / sqrt(a² cos²θ' + b² sin²θ')` at angle `θ'` from OX' (Eq. 10,
    /// 12), m: `ρ(0) = b`, `ρ(π/2) = a`.
    pub fn radius(&self, theta_rot: f64) -> f64 {
        let (a, b) = (self.semi_major, self.semi_minor);
        let (s, c) = theta_rot.sin_cos();
        a * b / (a * a * c * c + b * b * s * s).sqrt()
    }

    /// Absolute angle `θi = θ0 + 2π i/Nr` of roller `i` (0-based), rad.
    pub fn roller_angle(&self, i: usize) -> f64 {
        self.first_angle + 2.0 * PI * i as f64 / self.count as f64
    }

    /// The state of roller `i` (0-based) at wave angle `s = ωn t` (Eq. 9, 10, 12, 13).
    pub fn state(&self, i: usize, wave_angle: f64) -> RollerState {
        self.state_at(self.roller_angle(i), wave_angle)
    }

    /// The state of a roller at absolute angle `angle` (rad, e.g. one orbiting with its cage) at
    /// wave angle `wave_angle` (Eq. 9, 10, 12, 13).
    pub fn state_at(&self, angle: f64, wave_angle: f64) -> RollerState {
        let (a, b) = (self.semi_major, self.semi_minor);
        let rot = angle - wave_angle;
        let radius = self.radius(rot);
        let deflection = radius - self.undeformed_radius;
        let radial_force = self.contact_stiffness * deflection.max(0.0);
        let (sr, cr) = rot.sin_cos();
        // Outward normal of x'²/b² + y'²/a² = 1 at (ρ cos θ', ρ sin θ') (Eq. 13, atan2).
        let normal_rot = (radius * sr / (a * a)).atan2(radius * cr / (b * b));
        let (sa, ca) = angle.sin_cos();
        RollerState {
            angle,
            radius,
            deflection,
            radial_force,
            friction_force: self.friction * radial_force,
            normal_angle: normal_rot + wave_angle,
            x: radius * ca,
            y: radius * sa,
        }
    }

    /// The state of every roller at wave angle `s = ωn t` (Eq. 9, 10, 12, 13).
    pub fn states(&self, wave_angle: f64) -> Vec<RollerState> {
        (0..self.count).map(|i| self.state(i, wave_angle)).collect()
    }

    /// The wave angles at which roller `i` is loaded, one interval per period π:
    /// `(start, length)` with `Δρi > 0` for `s ∈ (start, start + length)` mod π. From
    /// `ρ(θ') > R ⟺ cos²θ' < (a²b²/R² − b²)/(a² − b²)`.
    pub fn loaded_interval(&self, i: usize) -> (f64, f64) {
        let (a, b, r) = (self.semi_major, self.semi_minor, self.undeformed_radius);
        let c2 = ((a * a * b * b / (r * r) - b * b) / (a * a - b * b)).clamp(0.0, 1.0);
        let theta_c = c2.sqrt().acos();
        (self.roller_angle(i) - PI + theta_c, PI - 2.0 * theta_c)
    }

    /// Resultant roller loads at wave angle `s` (Eq. 11 as printed).
    pub fn loads(&self, wave_angle: f64) -> RollerLoads {
        let mut out = RollerLoads {
            fx: 0.0,
            fy: 0.0,
            m: 0.0,
        };
        for st in self.states(wave_angle) {
            let (sp, cp) = st.normal_angle.sin_cos();
            let fx = st.radial_force * cp + st.friction_force * sp;
            let fy = st.radial_force * sp - st.friction_force * cp;
            out.fx += fx;
            out.fy += fy;
            out.m += st.x * fy - st.y * fx;
        }
        out
    }

    /// Mean deflection `Δρ̄ = (1/2π) ∫₀^{2π} (ρ(θ) − R) dθ` (Eq. 14), m, by the trapezoidal rule
    /// (spectrally accurate for the smooth periodic `ρ`; 4096 nodes).
    pub fn mean_deflection(&self) -> f64 {
        let n = 4096;
        let sum: f64 = (0..n)
            .map(|k| self.radius(2.0 * PI * k as f64 / n as f64))
            .sum();
        sum / n as f64 - self.undeformed_radius
    }

    /// The literal stiffnesses at wave angle `s` (Eq. 14, 15):
    /// `kwfx = Fx/Δρ̄`, `kwfy = Fy/Δρ̄`, `kwfτ = M/(rwf Δρ̄)`.
    pub fn literal_stiffness(&self, wave_angle: f64) -> RollerStiffness {
        self.literal_with(wave_angle, self.mean_deflection())
    }

    fn literal_with(&self, wave_angle: f64, mean_deflection: f64) -> RollerStiffness {
        let l = self.loads(wave_angle);
        RollerStiffness {
            x: l.fx / mean_deflection,
            y: l.fy / mean_deflection,
            tau: l.m / (self.effective_radius * mean_deflection),
        }
    }

    /// One roller's share `[x, y, τ]` of the stiffness of `form` (zero when unloaded).
    fn contribution(&self, form: RollerForm, st: &RollerState, mean_deflection: f64) -> [f64; 3] {
        let (sp, cp) = st.normal_angle.sin_cos();
        let rwf = self.effective_radius;
        match form {
            RollerForm::Stiffness => {
                if st.deflection > 0.0 {
                    let kf = self.contact_stiffness;
                    let arm = st.x * sp - st.y * cp;
                    [kf * cp * cp, kf * sp * sp, kf * arm * arm / (rwf * rwf)]
                } else {
                    [0.0; 3]
                }
            }
            RollerForm::Literal => {
                let fx = st.radial_force * cp + st.friction_force * sp;
                let fy = st.radial_force * sp - st.friction_force * cp;
                let m = st.x * fy - st.y * fx;
                [
                    fx / mean_deflection,
                    fy / mean_deflection,
                    m / (rwf * mean_deflection),
                ]
            }
        }
    }

    /// The stiffness form at wave angle `s` (docs/model.md §3, the default): over the loaded rollers
    /// (`Δρi > 0`), `kwfx = kf Σ cos²φi`, `kwfy = kf Σ sin²φi`,
    /// `kwfτ = (kf/rwf²) Σ (xi sin φi − yi cos φi)²`.
    pub fn spring_stiffness(&self, wave_angle: f64) -> RollerStiffness {
        let mut out = RollerStiffness {
            x: 0.0,
            y: 0.0,
            tau: 0.0,
        };
        for st in self.states(wave_angle) {
            if st.deflection > 0.0 {
                let (sp, cp) = st.normal_angle.sin_cos();
                out.x += cp * cp;
                out.y += sp * sp;
                let arm = st.x * sp - st.y * cp;
                out.tau += arm * arm;
            }
        }
        let kf = self.contact_stiffness;
        let rwf = self.effective_radius;
        out.x *= kf;
        out.y *= kf;
        out.tau *= kf / (rwf * rwf);
        out
    }

    /// The stiffnesses of `form` at wave angle `s = ωn t`.
    pub fn stiffness(&self, form: RollerForm, wave_angle: f64) -> RollerStiffness {
        match form {
            RollerForm::Stiffness => self.spring_stiffness(wave_angle),
            RollerForm::Literal => self.literal_stiffness(wave_angle),
        }
    }

    /// Sample `form` at `samples` wave angles `s_m = span m / samples`, m = 0..samples.
    pub fn sample(&self, form: RollerForm, span: f64, samples: usize) -> Vec<RollerStiffness> {
        let dr = self.mean_deflection();
        (0..samples)
            .map(|m| {
                let s = span * m as f64 / samples as f64;
                match form {
                    RollerForm::Stiffness => self.spring_stiffness(s),
                    RollerForm::Literal => self.literal_with(s, dr),
                }
            })
            .collect()
    }

    /// The inputs of a fit: a valid set, and enough samples for `orders` orders.
    fn check_fit(&self, orders: usize, samples: usize) -> Result<(), RollerError> {
        self.validate()?;
        let min = 2 * orders + 2;
        if samples < min {
            return Err(RollerError::Samples { got: samples, min });
        }
        Ok(())
    }

    /// Fit `form` to the Eq. 16 series over one period (π of wave angle, `1/(2 fn)` in time):
    /// `samples` equally spaced samples, an exact DFT (bin `k` is order `2k` of fn), keeping the
    /// mean and `orders` even orders; the truncation error is the max deviation of the
    /// re-synthesised series from the samples. Use [`DEFAULT_ORDERS`], [`DEFAULT_SAMPLES`] unless
    /// there is reason not to: `samples` should be a large multiple of `Nr`.
    pub fn fit(
        &self,
        form: RollerForm,
        orders: usize,
        samples: usize,
    ) -> Result<RollerFit, RollerError> {
        self.check_fit(orders, samples)?;
        let vals = self.sample(form, PI, samples);
        let one = |pick: fn(&RollerStiffness) -> f64| {
            let data: Vec<f64> = vals.iter().map(pick).collect();
            fit_series(&data, orders)
        };
        Ok(RollerFit {
            form,
            samples,
            x: one(|k| k.x),
            y: one(|k| k.y),
            tau: one(|k| k.tau),
        })
    }

    /// As [`RollerSet::fit`], but the mean and the orders are integrated exactly, piecewise between
    /// the switching instants (docs/model.md §3): `C_k = (1/π) ∫₀^π k(s) e^{−2iks} ds`, summed over the
    /// rollers, each over its loaded interval ([`RollerSet::loaded_interval`]) with 64-point
    /// Gauss-Legendre (the integrand is smooth there). `samples` only sets the samples over which
    /// the truncation error is measured. Agrees with the DFT fit to `O(kf Nr / samples)`.
    pub fn fit_piecewise(
        &self,
        form: RollerForm,
        orders: usize,
        samples: usize,
    ) -> Result<RollerFit, RollerError> {
        self.check_fit(orders, samples)?;
        let dr = self.mean_deflection();
        let (nodes, weights) = gauss_legendre(64);
        let mut coef = vec![[Complex64::new(0.0, 0.0); 3]; orders + 1];
        for i in 0..self.count {
            let (start, len) = self.loaded_interval(i);
            for (&xn, &wn) in nodes.iter().zip(&weights) {
                let s = start + 0.5 * len * (xn + 1.0);
                let w = 0.5 * len * wn / PI;
                let c = self.contribution(form, &self.state(i, s), dr);
                for (k, ck) in coef.iter_mut().enumerate() {
                    let e = Complex64::from_polar(w, -2.0 * k as f64 * s);
                    for l in 0..3 {
                        ck[l] += e * c[l];
                    }
                }
            }
        }
        let vals = self.sample(form, PI, samples);
        let one = |l: usize| {
            let data: Vec<f64> = vals.iter().map(|k| [k.x, k.y, k.tau][l]).collect();
            let c: Vec<Complex64> = coef.iter().map(|ck| ck[l]).collect();
            series_from_coefficients(&c, &data)
        };
        Ok(RollerFit {
            form,
            samples,
            x: one(0),
            y: one(1),
            tau: one(2),
        })
    }

    /// [`RollerSet::fit`] of the stiffness form with the default orders and samples.
    pub fn fit_default(&self) -> Result<RollerFit, RollerError> {
        self.fit(RollerForm::Stiffness, DEFAULT_ORDERS, DEFAULT_SAMPLES)
    }
}

/// Exact DFT `X_k = Σ x_m e^{−2πi km/M}` of real samples, bins `0..=M/2`.
fn dft(data: &[f64]) -> Vec<Complex64> {
    let plan = RealFftPlanner::<f64>::new().plan_fft_forward(data.len());
    let mut input = data.to_vec();
    let mut output = plan.make_output_vec();
    plan.process(&mut input, &mut output)
        .expect("buffer lengths come from the plan");
    output
}

/// Fit samples over one period to `mean + Σ_{k=1..orders} A_k cos(2π k m/M + ψ_k)`
/// (`A_k = 2|X_k|/M`, `ψ_k = arg X_k`), with the max re-synthesis error.
fn fit_series(data: &[f64], orders: usize) -> FittedSeries {
    let n = data.len() as f64;
    let spec = dft(data);
    let c: Vec<Complex64> = spec.iter().take(orders + 1).map(|x| x / n).collect();
    series_from_coefficients(&c, data)
}

/// The series `mean = C_0`, `A_k = 2|C_k|`, `ψ_k = arg C_k` from complex Fourier coefficients
/// `C_k = (1/π) ∫ k(s) e^{−2iks} ds`, with its max deviation from `data` (samples over one period).
fn series_from_coefficients(c: &[Complex64], data: &[f64]) -> FittedSeries {
    let n = data.len();
    let mut fitted = FittedSeries {
        mean: c[0].re,
        even_orders: c.iter().skip(1).map(|x| 2.0 * x.norm()).collect(),
        phases: c.iter().skip(1).map(|x| x.arg()).collect(),
        truncation_error: 0.0,
    };
    fitted.truncation_error = data
        .iter()
        .enumerate()
        .map(|(m, &v)| (v - fitted.eval(PI * m as f64 / n as f64)).abs())
        .fold(0.0, f64::max);
    fitted
}

/// Nodes and weights of `n`-point Gauss-Legendre quadrature on [−1, 1] (Newton on `P_n`).
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        nodes[i] = x;
        weights[i] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    (nodes, weights)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Polygon of `n` vertices on the ellipse (parametric angle), Kahan-summed.
    fn polygon_perimeter(a: f64, b: f64, n: usize) -> f64 {
        let pt = |k: usize| {
            let t = 2.0 * PI * k as f64 / n as f64;
            (b * t.cos(), a * t.sin())
        };
        let (mut sum, mut comp) = (0.0f64, 0.0f64);
        let mut prev = pt(0);
        for k in 1..=n {
            let p = pt(k % n);
            let d = (p.0 - prev.0).hypot(p.1 - prev.1) - comp;
            let t = sum + d;
            comp = (t - sum) - d;
            sum = t;
            prev = p;
        }
        sum
    }

    #[test]
    fn perimeter_matches_polygon_and_model_md() {
        let (a, b) = (0.031, 0.0285);
        let poly = polygon_perimeter(a, b, 1_000_000);
        let agm = ellipse_perimeter(a, b);
        assert_relative_eq!(agm, poly, max_relative = 1e-9);
        // A more eccentric ellipse too, and the circle.
        assert_relative_eq!(
            ellipse_perimeter(1.0, 0.2),
            polygon_perimeter(1.0, 0.2, 1_000_000),
            max_relative = 1e-9
        );
        assert_relative_eq!(ellipse_perimeter(0.5, 0.5), PI, max_relative = 1e-15);
        let r = perimeter_preserving_radius(a, b);
        assert!((r - 0.029763).abs() < 0.5e-6, "R = {r}");
        assert_eq!(RollerSet::assumed().undeformed_radius, r);
        assert!(RollerSet::assumed().validate().is_ok());
    }

    #[test]
    fn radius_and_normals() {
        let set = RollerSet::assumed();
        assert_relative_eq!(set.radius(0.0), 0.0285, max_relative = 1e-15);
        assert_relative_eq!(set.radius(PI / 2.0), 0.031, max_relative = 1e-15);
        // Normal: perpendicular to the tangent of the ellipse, outward, quadrant kept.
        for &s in &[0.0, 0.3, 2.0] {
            for st in set.states(s) {
                let rot = st.angle - s;
                let h = 1e-6;
                let p = |t: f64| (set.radius(t) * t.cos(), set.radius(t) * t.sin());
                let (p1, p0) = (p(rot + h), p(rot - h));
                let tangent = (p1.0 - p0.0, p1.1 - p0.1);
                let n_rot = st.normal_angle - s;
                let (ns, nc) = n_rot.sin_cos();
                let tn = tangent.0.hypot(tangent.1);
                assert!((tangent.0 * nc + tangent.1 * ns).abs() / tn < 1e-8);
                assert!(nc * rot.cos() + ns * rot.sin() > 0.9);
            }
        }
    }

    #[test]
    fn literal_form_degenerates() {
        let mut set = RollerSet::assumed();
        let dr = set.mean_deflection();
        // docs/model.md: Δρ̄ = −5.25e-5 m.
        assert!(dr < 0.0);
        assert!((dr - (-5.25e-5)).abs() < 0.005e-5, "mean deflection {dr}");
        let fmax = set.contact_stiffness * (set.semi_major - set.undeformed_radius);
        // Even number of evenly spaced rollers: Fx = Fy = 0 at every wave angle.
        set.count = 20;
        for k in 0..97 {
            let l = set.loads(PI * k as f64 / 97.0);
            assert!(l.fx.abs() < 1e-12 * fmax, "{l:?}");
            assert!(l.fy.abs() < 1e-12 * fmax, "{l:?}");
        }
        // Odd: not zero, but zero mean over a period; the torque has a friction mean −μ Σ Fri ρi.
        set.count = 21;
        let n = 1 << 14;
        let (mut mx, mut my, mut mm, mut mf, mut peak) = (0.0, 0.0, 0.0, 0.0, 0.0f64);
        for k in 0..n {
            let s = PI * k as f64 / n as f64;
            let l = set.loads(s);
            mx += l.fx / n as f64;
            my += l.fy / n as f64;
            mm += l.m / n as f64;
            peak = peak.max(l.fx.abs()).max(l.fy.abs());
            let fr: f64 = set
                .states(s)
                .iter()
                .map(|st| st.friction_force * st.radius * (st.normal_angle - st.angle).cos())
                .sum();
            mf -= fr / n as f64;
        }
        assert!(peak > 1e-3 * fmax, "odd Nr should not cancel: {peak}");
        assert!(
            mx.abs() < 1e-9 * fmax && my.abs() < 1e-9 * fmax,
            "{mx} {my}"
        );
        // Exactly its friction part −μ Σ Fri ρi cos(φi − θi) (≈ −μ Σ Fri ρi: normals nearly radial).
        assert!(mm < 0.0);
        assert_relative_eq!(mm, mf, max_relative = 1e-9);
        let lit = set.literal_stiffness(0.0);
        let l = set.loads(0.0);
        assert_relative_eq!(lit.x, l.fx / dr, max_relative = 1e-12);
        assert_relative_eq!(
            lit.tau,
            l.m / (set.effective_radius * dr),
            max_relative = 1e-12
        );
        // Its fitted mean x, y stiffness vanishes; the torsional one is positive (M < 0, Δρ̄ < 0).
        let fit = set.fit(RollerForm::Literal, 7, 1 << 14).unwrap();
        let scale = fmax / dr.abs();
        assert!(fit.x.mean.abs() < 1e-9 * scale && fit.y.mean.abs() < 1e-9 * scale);
        assert!(fit.x.even_orders.iter().all(|&k| k < 1e-3 * scale));
        assert!(fit.tau.mean > 0.0);
        set.friction = 0.0;
        let fit0 = set.fit(RollerForm::Literal, 7, 1 << 14).unwrap();
        assert!(
            fit0.tau.mean.abs() < 1e-9 * fit.tau.mean,
            "{}",
            fit0.tau.mean
        );
    }

    #[test]
    fn stiffness_form_period_and_even_orders() {
        let set = RollerSet::assumed();
        for k in 0..50 {
            let s = 0.137 * k as f64;
            let (p, q) = (set.spring_stiffness(s), set.spring_stiffness(s + PI));
            assert_relative_eq!(p.x, q.x, max_relative = 1e-9);
            assert_relative_eq!(p.y, q.y, max_relative = 1e-9);
            assert_relative_eq!(p.tau, q.tau, max_relative = 1e-9);
        }
        // Over 2π of wave angle (1/fn), bin k is order k of fn: odd bins vanish.
        let n = 1 << 15;
        let vals = set.sample(RollerForm::Stiffness, 2.0 * PI, n);
        for pick in [
            |k: &RollerStiffness| k.x,
            |k: &RollerStiffness| k.y,
            |k: &RollerStiffness| k.tau,
        ] {
            let data: Vec<f64> = vals.iter().map(pick).collect();
            let spec = dft(&data);
            let mean = spec[0].re / n as f64;
            assert!(mean > 0.0);
            let odd = spec
                .iter()
                .skip(1)
                .step_by(2)
                .map(|x| 2.0 * x.norm() / n as f64)
                .fold(0.0, f64::max);
            assert!(odd < 1e-12 * mean, "odd order {odd} vs mean {mean}");
        }
    }

    #[test]
    fn loaded_interval_brackets_the_loaded_rollers() {
        let set = RollerSet::assumed();
        for i in [0, 5, 13] {
            let (start, len) = set.loaded_interval(i);
            assert!(len > 0.0 && len < PI);
            let eps = 1e-9;
            assert!(set.state(i, start + eps).deflection > 0.0);
            assert!(set.state(i, start + len - eps).deflection > 0.0);
            assert!(set.state(i, start + 0.5 * len).deflection > 0.0);
            assert!(set.state(i, start - eps).deflection < 0.0);
            assert!(set.state(i, start + len + eps).deflection < 0.0);
            assert!(set.state(i, start + len + 0.5 * (PI - len)).deflection < 0.0);
        }
    }

    #[test]
    fn stiffness_form_default_series() {
        let set = RollerSet::assumed();
        let dft_fit = set.fit_default().unwrap();
        let exact = set
            .fit_piecewise(RollerForm::Stiffness, DEFAULT_ORDERS, DEFAULT_SAMPLES)
            .unwrap();
        // The DFT fit converges to the piecewise-exact one (error O(kf Nr / samples)).
        for (d, e) in [
            (&dft_fit.x, &exact.x),
            (&dft_fit.y, &exact.y),
            (&dft_fit.tau, &exact.tau),
        ] {
            let tol = 1e-4 * e.mean;
            assert!((d.mean - e.mean).abs() < tol, "{} {}", d.mean, e.mean);
            for j in 0..DEFAULT_ORDERS {
                let dc = Complex64::from_polar(d.even_orders[j], d.phases[j]);
                let ec = Complex64::from_polar(e.even_orders[j], e.phases[j]);
                assert!((dc - ec).norm() < tol, "order {}: {dc} {ec}", 2 * (j + 1));
            }
        }
        // Half a unit of the 5th significant digit.
        let five =
            |v: f64, want: f64| (v - want).abs() <= 0.5e-4 * 10f64.powf(want.abs().log10().floor());
        for fit in [&dft_fit, &exact] {
            assert_eq!(fit.x.even_orders.len(), DEFAULT_ORDERS);
            assert!(fit.x.mean > 0.0 && fit.y.mean > 0.0 && fit.tau.mean > 0.0);
            // docs/model.md: kwfx ≈ 5.0043e7 − 2.9027e7 cos 2s, kwfy ≈ 5.0043e7 + 2.9027e7 cos 2s,
            // kwfτ ≈ 1.4381e5.
            assert!(five(fit.x.mean, 5.0043e7), "x mean {}", fit.x.mean);
            assert!(five(fit.y.mean, 5.0043e7), "y mean {}", fit.y.mean);
            let x2 = fit.x.even_orders[0] * fit.x.phases[0].cos();
            let y2 = fit.y.even_orders[0] * fit.y.phases[0].cos();
            assert!(five(x2, -2.9027e7), "x order 2 {x2}");
            assert!(five(y2, 2.9027e7), "y order 2 {y2}");
            assert!(five(fit.tau.mean, 1.4381e5), "tau mean {}", fit.tau.mean);
            let dphi = (fit.x.phases[0] - fit.y.phases[0]).rem_euclid(2.0 * PI);
            assert!((dphi - PI).abs() < 1e-6, "phase difference {dphi}");
        }
        // Exactly (piecewise): equal means and order-2 amplitudes, order-2 phases π apart
        // (the phases 0 and π: cosine terms for θ0 = 0).
        assert_relative_eq!(exact.x.mean, exact.y.mean, max_relative = 1e-12);
        assert_relative_eq!(
            exact.x.even_orders[0],
            exact.y.even_orders[0],
            max_relative = 1e-12
        );
        let dphi = (exact.x.phases[0] - exact.y.phases[0]).rem_euclid(2.0 * PI);
        assert!((dphi - PI).abs() < 1e-12, "phase difference {dphi}");
        assert!(exact.y.phases[0].abs() < 1e-12);
        // Config form.
        let s = exact.x.to_series();
        assert_eq!(s.mean, exact.x.mean);
        assert_eq!(s.even_orders, exact.x.even_orders);
        assert_eq!(s.phases, exact.x.phases);
    }

    #[test]
    fn fit_resynthesis_matches_reported_error() {
        let set = RollerSet::assumed();
        let samples = 1 << 14;
        for (form, piecewise) in [
            (RollerForm::Stiffness, false),
            (RollerForm::Literal, false),
            (RollerForm::Stiffness, true),
            (RollerForm::Literal, true),
        ] {
            let fit = if piecewise {
                set.fit_piecewise(form, 5, samples).unwrap()
            } else {
                set.fit(form, 5, samples).unwrap()
            };
            let vals = set.sample(form, PI, samples);
            for (ser, pick) in [
                (
                    &fit.x,
                    (|k: &RollerStiffness| k.x) as fn(&RollerStiffness) -> f64,
                ),
                (&fit.y, |k| k.y),
                (&fit.tau, |k| k.tau),
            ] {
                // Re-synthesise independently, by direct summation in time t with fn = 50 Hz.
                let f_n = 50.0;
                let mut max_err = 0.0f64;
                for (m, v) in vals.iter().enumerate() {
                    let t = (PI * m as f64 / samples as f64) / (2.0 * PI * f_n);
                    let mut k = ser.mean;
                    for j in 0..ser.even_orders.len() {
                        let w = 2.0 * PI * 2.0 * (j as f64 + 1.0) * f_n;
                        k += ser.even_orders[j] * (w * t + ser.phases[j]).cos();
                    }
                    max_err = max_err.max((pick(v) - k).abs());
                }
                let scale = ser.mean.abs() + ser.even_orders.iter().sum::<f64>();
                assert!(
                    (max_err - ser.truncation_error).abs() <= 1e-9 * scale,
                    "{form:?}: {max_err} vs {}",
                    ser.truncation_error
                );
                assert!(ser.truncation_error > 0.0);
            }
        }
        // A pure Eq. 16 series is recovered exactly, with zero truncation error.
        let n = 256;
        let data: Vec<f64> = (0..n)
            .map(|m| {
                let s = PI * m as f64 / n as f64;
                3.0 + 2.0 * (2.0 * s + 0.4).cos() - 0.5 * (6.0 * s - 1.0).cos()
            })
            .collect();
        let f = fit_series(&data, 4);
        assert_relative_eq!(f.mean, 3.0, max_relative = 1e-13);
        assert_relative_eq!(f.even_orders[0], 2.0, max_relative = 1e-13);
        assert_relative_eq!(f.phases[0], 0.4, max_relative = 1e-12);
        assert!(f.even_orders[1] < 1e-13);
        assert_relative_eq!(f.even_orders[2], 0.5, max_relative = 1e-13);
        assert_relative_eq!(f.phases[2], -1.0 + PI, max_relative = 1e-12);
        assert!(f.truncation_error < 1e-12);
    }

    #[test]
    fn bad_input_errors() {
        let ok = RollerSet::assumed();
        let check = |f: &dyn Fn(&mut RollerSet), want: fn(&RollerError) -> bool| {
            let mut s = ok.clone();
            f(&mut s);
            let e = s.validate().unwrap_err();
            assert!(want(&e), "{e:?}");
            assert!(!e.to_string().contains('\n'));
            assert!(s.fit_default().is_err());
        };
        check(&|s| s.undeformed_radius = 0.0284, |e| {
            matches!(e, RollerError::UndeformedRadius { .. })
        });
        check(&|s| s.undeformed_radius = 0.0311, |e| {
            matches!(e, RollerError::UndeformedRadius { .. })
        });
        check(&|s| s.undeformed_radius = f64::NAN, |e| {
            matches!(e, RollerError::UndeformedRadius { .. })
        });
        check(&|s| s.count = 0, |e| matches!(e, RollerError::NoRollers));
        check(&|s| s.friction = -0.1, |e| {
            matches!(e, RollerError::Friction(_))
        });
        check(&|s| s.contact_stiffness = 0.0, |e| {
            matches!(e, RollerError::ContactStiffness(_))
        });
        check(&|s| s.contact_stiffness = -1.0, |e| {
            matches!(e, RollerError::ContactStiffness(_))
        });
        check(&|s| s.semi_minor = 0.031, |e| {
            matches!(e, RollerError::SemiAxes { .. })
        });
        check(&|s| s.semi_minor = 0.04, |e| {
            matches!(e, RollerError::SemiAxes { .. })
        });
        check(&|s| s.effective_radius = 0.0, |e| {
            matches!(e, RollerError::EffectiveRadius(_))
        });
        check(&|s| s.first_angle = f64::INFINITY, |e| {
            matches!(e, RollerError::FirstAngle(_))
        });
        let e = ok.fit(RollerForm::Stiffness, 7, 15).unwrap_err();
        assert_eq!(e, RollerError::Samples { got: 15, min: 16 });
        assert!(e.to_string().contains("rollers.samples"));
        // Bounds are valid.
        let mut s = ok.clone();
        s.undeformed_radius = s.semi_minor;
        assert!(s.validate().is_ok());
        s.undeformed_radius = s.semi_major;
        assert!(s.validate().is_ok());
    }
}
