//! [`Mode`]: the damped modes of a [`LinearModel`], from the eigenvalues of its state matrix and
//! eigenvectors by inverse iteration.
//!
//! The free vibration `q = φ e^{λt}` of `q̈ + C̄ q̇ + Ā q = 0` needs `(λ² I + λ C̄ + Ā) φ = 0`: the
//! eigenproblem of the state matrix `S = [[0, I], [−Ā, −C̄]]` with eigenvectors `[φ, λφ]`. The
//! solution here:
//!
//! 1. The DoFs are split into the connected blocks of the coupling graph of `Ā` and `C̄`
//!    (translation and torsion for the drive), each solved alone. Couplings below
//!    [`COUPLING_ROUNDOFF`] of the diagonal scale are taken as the round-off of the average that
//!    they are; they stay in the matrices used for the residuals and the FRFs.
//! 2. Per block, the state matrix, scaled to `[[0, ω0 I], [−Ā/ω0, −C̄]]` (state `[φ, λφ/ω0]`,
//!    `ω0² = max |Āij|`) so that its entries are of one size, gives its eigenvalues by the
//!    Francis QR iteration ([`crate::eigenvalues`]; no eigenvectors).
//! 3. The eigenvalues with `Im λ ≥ 0` (one per complex-conjugate pair, and the real ones) are
//!    grouped into clusters closer than [`DEGENERATE`] (relative). Each cluster's invariant
//!    subspace comes from inverse (subspace) iteration with a complex LU of `S − σI`, the shift
//!    `σ` the cluster's mean moved by [`SHIFT`] of its size, until the residual
//!    `‖S X − X (Xᴴ S X)‖` is below 1e-13 ‖S‖. A single eigenvalue's eigenvector is the converged
//!    vector, and `λ` its Rayleigh quotient. A degenerate cluster (e.g. x and y of a body whose
//!    splitting is below round-off) has no unique eigenvectors: of its eigenspace the basis most
//!    concentrated on single DoFs is reported (each vector 1 at one pivot DoF and 0 at the others,
//!    pivots chosen by complete pivoting on the mass-weighted displacements). A defective cluster
//!    (a Jordan block, e.g. the double zero of a free undamped body) reports its eigenvectors only.
//! 4. Real eigenvalues (overdamped motion) whose displacement shapes are parallel (to 1e-8) are
//!    paired into one overdamped mode (`λ1 λ2 = ωn²`, `λ1 + λ2 = −2ζωn`, so `ζ > 1`); a real
//!    eigenvalue left unpaired is a pure relaxation reported with `ζ = 1` (`−λ/|λ|`), a zero one
//!    (a free body) with `ζ = 0`.

use std::f64::consts::TAU;

use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::{Axis, LinearModel};

type C64 = Complex<f64>;

/// Off-diagonal terms of `Ā` below this fraction of `sqrt(|Āii Ājj|)` (and of `C̄` below this
/// fraction of `(|Āii Ājj|)^{1/4}`, the size at which `λ C̄ij` matters) do not join two DoFs into
/// one block: they are the round-off of the trapezoidal average (about 1e-20 for the drive, whose
/// smallest real coupling, the circulatory `ωn cfc`, is 3e-8).
pub const COUPLING_ROUNDOFF: f64 = 1e-13;

/// Eigenvalues closer than this fraction of their size form one degenerate cluster. The drive's
/// closest distinct pairs are the whirl splittings of the x-y pairs by the circulatory `ωn cfc`:
/// 5e-8 apart for the flexspline and circular spline modes, 8e-10 for the cam modes (which see
/// the mesh only through the flexspline); the round-off of the average splits exactly equal x and
/// y stiffnesses by about 1e-15.
pub const DEGENERATE: f64 = 1e-11;

/// Distance of the inverse iteration's shift from the cluster's eigenvalue, relative to it.
pub const SHIFT: f64 = 1e-13;

const MAX_ITERATIONS: usize = 100;
const CONVERGED: f64 = 1e-13;
const PARALLEL: f64 = 1e-8;

/// Whether a mode moves translation, torsion or (only for a general [`LinearModel`]) both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeKind {
    /// All its energy is in x and y DoFs.
    Translational,
    /// All its energy is in torsional DoFs.
    Torsional,
    /// Both (impossible for the drive, whose translation and torsion decouple).
    Mixed,
}

/// The sense in which the dominant body's centre whirls in a circular x-y mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Whirl {
    /// Counter-clockwise, the sense of the input rotation (docs/model.md §0).
    Forward,
    /// Clockwise, against the input rotation.
    Backward,
}

impl Whirl {
    /// `forward` or `backward`.
    pub fn name(self) -> &'static str {
        match self {
            Whirl::Forward => "forward",
            Whirl::Backward => "backward",
        }
    }
}

/// One mode of a [`LinearModel`] (docs/model.md §5, averaged): free vibration `q(t) = Re(φ e^{λt})`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    /// Natural frequency `|λ| / 2π`, Hz (for an overdamped pair `sqrt(λ1 λ2) / 2π`).
    pub natural_hz: f64,
    /// Damped frequency `Im λ / 2π`, Hz (0 for a non-oscillating mode).
    pub damped_hz: f64,
    /// Damping ratio `−Re λ / |λ|` (for an overdamped pair `−(λ1 + λ2) / (2 sqrt(λ1 λ2)) > 1`; 1
    /// for an unpaired real eigenvalue; 0 for `λ = 0`; negative for an unstable mode).
    pub damping_ratio: f64,
    /// True for a complex-conjugate pair (an oscillation), false for real eigenvalues.
    pub oscillatory: bool,
    /// The eigenvalues `λ` (1/s) of the state matrix this mode stands for: the one with
    /// `Im λ > 0` of a conjugate pair, both of an overdamped pair, or one real one. Serialised as
    /// `[re, im]` pairs.
    #[serde(with = "complex_list")]
    pub eigenvalues: Vec<Complex<f64>>,
    /// Complex displacement amplitudes `φ` per DoF (m, or rad for torsion, relative), normalised
    /// so that the DoF with the largest energy share has `1 + 0j`. Serialised as `[re, im]`
    /// pairs.
    #[serde(with = "complex_list")]
    pub shape: Vec<Complex<f64>>,
    /// Share of DoF `i` in the mode's kinetic energy, `m_i |φ_i|² / Σ m_j |φ_j|²`; sums to 1.
    pub energy_share: Vec<f64>,
    /// Index of the DoF with the largest energy share (of a whirl's x and y with shares equal
    /// to 1e-6, the y one: the accelerometer's direction).
    pub dominant_index: usize,
    /// Name of that DoF, e.g. `yc`.
    pub dominant: String,
    /// Human description, e.g. `circular spline, y`, `cam, torsion`, or for a circular x-y mode
    /// `flexspline, x-y whirl (forward)`.
    pub description: String,
    /// Translational or torsional.
    pub kind: ModeKind,
    /// For a mode in which the dominant body moves in x and y alike (the smaller share at least
    /// half the larger) on an ellipse, not a line: the sense of its whirl.
    pub whirl: Option<Whirl>,
    /// Backward error of the eigenpair on the full model,
    /// `‖(λ²I + λC̄ + Ā)φ‖ / ((|λ|² + |λ| ‖C̄‖ + ‖Ā‖) ‖φ‖)` (Frobenius norms; the larger of the
    /// two for an overdamped pair). About 1e-16 for a converged eigenvector.
    pub residual: f64,
}

/// Serde for a list of complex numbers as `[re, im]` pairs.
mod complex_list {
    use super::C64;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[C64], s: S) -> Result<S::Ok, S::Error> {
        let pairs: Vec<[f64; 2]> = v.iter().map(|c| [c.re, c.im]).collect();
        pairs.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<C64>, D::Error> {
        let pairs = Vec::<[f64; 2]>::deserialize(d)?;
        Ok(pairs.into_iter().map(|[re, im]| C64::new(re, im)).collect())
    }
}

impl LinearModel {
    /// The modes, sorted by natural frequency (modes of equal frequency, to 1e-9, by damping
    /// ratio): one per complex-conjugate pair of eigenvalues of the state matrix
    /// `[[0, I], [−Ā, −C̄]]`, so `dof_count()` modes when all are underdamped (9 for the drive);
    /// see the module docs for real eigenvalues and degenerate ones.
    pub fn modes(&self) -> Vec<Mode> {
        let mut modes = Vec::new();
        for block in blocks(&self.stiffness_over_mass, &self.damping_over_mass) {
            let a = self
                .stiffness_over_mass
                .select_rows(&block)
                .select_columns(&block);
            let c = self
                .damping_over_mass
                .select_rows(&block)
                .select_columns(&block);
            let masses: Vec<f64> = block.iter().map(|&i| self.masses[i]).collect();
            let mut complex = Vec::new();
            let mut real = Vec::new();
            for (lambda, phi) in block_eigenpairs(&a, &c, &masses) {
                let mut full = vec![C64::new(0.0, 0.0); self.dof_count()];
                for (k, &i) in block.iter().enumerate() {
                    full[i] = phi[k];
                }
                let residual = self.residual(lambda, &full);
                if lambda.im > 0.0 {
                    complex.push((lambda, full, residual));
                } else {
                    real.push((lambda, full, residual));
                }
            }
            for (lambda, phi, residual) in complex {
                let n = lambda.norm();
                let zeta = if n > 0.0 { -lambda.re / n } else { 0.0 };
                modes.push(self.mode(vec![lambda], phi, n, zeta, true, residual));
            }
            for (lambdas, phi, residual) in pair_overdamped(real, &self.masses) {
                let (natural, zeta) = match lambdas[..] {
                    [l1, l2] => {
                        let w = (l1.re * l2.re).sqrt();
                        (w, -(l1.re + l2.re) / (2.0 * w))
                    }
                    _ => {
                        let l = lambdas[0].re;
                        (l.abs(), if l == 0.0 { 0.0 } else { -l / l.abs() })
                    }
                };
                modes.push(self.mode(lambdas, phi, natural, zeta, false, residual));
            }
        }
        modes.sort_by(|a, b| a.natural_hz.total_cmp(&b.natural_hz));
        // Within runs of equal frequency, by damping ratio.
        let mut start = 0;
        while start < modes.len() {
            let f = modes[start].natural_hz;
            let mut end = start + 1;
            while end < modes.len() && modes[end].natural_hz - f <= DEGENERATE * f {
                end += 1;
            }
            modes[start..end].sort_by(|a, b| a.damping_ratio.total_cmp(&b.damping_ratio));
            start = end;
        }
        modes
    }

    /// The backward error of `(λ, φ)`, see [`Mode::residual`].
    fn residual(&self, lambda: C64, phi: &[C64]) -> f64 {
        let phi = DVector::from_column_slice(phi);
        let a = self.stiffness_over_mass.map(|v| C64::new(v, 0.0));
        let c = self.damping_over_mass.map(|v| C64::new(v, 0.0));
        let r = &a * &phi + &c * &phi * lambda + &phi * (lambda * lambda);
        let scale = lambda.norm_sqr()
            + lambda.norm() * self.damping_over_mass.norm()
            + self.stiffness_over_mass.norm();
        let denominator = scale * phi.norm();
        if denominator > 0.0 {
            r.norm() / denominator
        } else {
            0.0
        }
    }

    fn mode(
        &self,
        eigenvalues: Vec<C64>,
        mut shape: Vec<C64>,
        natural_angular: f64,
        damping_ratio: f64,
        oscillatory: bool,
        residual: f64,
    ) -> Mode {
        let energy: Vec<f64> = shape
            .iter()
            .zip(&self.masses)
            .map(|(p, m)| m * p.norm_sqr())
            .collect();
        let total: f64 = energy.iter().sum();
        let energy_share: Vec<f64> = energy.iter().map(|e| e / total).collect();
        let mut dominant_index =
            (0..energy.len()).fold(0, |best, i| if energy[i] > energy[best] { i } else { best });
        let dofs = &self.dofs;
        let translational: f64 = (0..energy.len())
            .filter(|&i| dofs[i].is_translational())
            .map(|i| energy_share[i])
            .sum();
        let kind = if translational >= 1.0 - 1e-12 {
            ModeKind::Translational
        } else if translational <= 1e-12 {
            ModeKind::Torsional
        } else {
            ModeKind::Mixed
        };
        // A whirl: the dominant body's x and y alike, on an ellipse (not a line).
        let mut whirl = None;
        let body = &dofs[dominant_index].body;
        let x = dofs
            .iter()
            .position(|d| &d.body == body && d.direction == Axis::X);
        let y = dofs
            .iter()
            .position(|d| &d.body == body && d.direction == Axis::Y);
        if let (Some(x), Some(y)) = (x, y) {
            let (larger, smaller) = (
                energy_share[x].max(energy_share[y]),
                energy_share[x].min(energy_share[y]),
            );
            // The mean of x ẏ − y ẋ over a cycle has the sign of Im(φx conj(φy)).
            let sense = (shape[x] * shape[y].conj()).im;
            if smaller >= 0.5 * larger && sense.abs() > 1e-6 * shape[x].norm() * shape[y].norm() {
                whirl = Some(if sense > 0.0 {
                    Whirl::Forward
                } else {
                    Whirl::Backward
                });
                // Of (nearly) equal shares, name y: the accelerometer's direction.
                if larger - smaller <= 1e-6 * larger {
                    dominant_index = y;
                }
            }
        }
        let pivot = shape[dominant_index];
        for p in shape.iter_mut() {
            *p /= pivot;
        }
        shape[dominant_index] = C64::new(1.0, 0.0);
        let dominant = &dofs[dominant_index];
        let description = match whirl {
            Some(w) => format!("{}, x-y whirl ({})", dominant.body, w.name()),
            None => dominant.description(),
        };
        Mode {
            natural_hz: natural_angular / TAU,
            damped_hz: if oscillatory {
                eigenvalues[0].im / TAU
            } else {
                0.0
            },
            damping_ratio,
            oscillatory,
            eigenvalues,
            shape,
            energy_share,
            dominant_index,
            dominant: dominant.name.clone(),
            description,
            kind,
            whirl,
            residual,
        }
    }
}

/// The connected blocks of the coupling graph of `a` and `c`, each in DoF order, ordered by their
/// first DoF.
fn blocks(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Vec<Vec<usize>> {
    let n = a.nrows();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..n {
        for j in 0..n {
            if i == j {
                continue;
            }
            let scale = (a[(i, i)].abs() * a[(j, j)].abs()).sqrt();
            let coupled = a[(i, j)].abs() > COUPLING_ROUNDOFF * scale
                || c[(i, j)].abs() > COUPLING_ROUNDOFF * scale.sqrt();
            if coupled {
                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                if ri != rj {
                    parent[ri.max(rj)] = ri.min(rj);
                }
            }
        }
    }
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut roots: Vec<usize> = Vec::new();
    for i in 0..n {
        let r = root(&mut parent, i);
        match roots.iter().position(|&x| x == r) {
            Some(k) => out[k].push(i),
            None => {
                roots.push(r);
                out.push(vec![i]);
            }
        }
    }
    out
}

/// A deterministic, structureless start vector entry.
fn start_entry(i: usize, k: usize) -> C64 {
    let u = ((i * 7 + k * 13 + 1) as f64 * 0.754_877_666_2).fract() - 0.5;
    let v = ((i * 11 + k * 5 + 3) as f64 * 0.569_840_291).fract() - 0.5;
    C64::new(u, v)
}

/// Orthonormalises the columns of `x` in place (modified Gram-Schmidt, twice); a column that
/// vanishes is replaced by a fresh start vector.
fn orthonormalise(x: &mut DMatrix<C64>) {
    let (rows, cols) = x.shape();
    for k in 0..cols {
        for attempt in 0..3 {
            for _ in 0..2 {
                for j in 0..k {
                    let proj = x.column(j).dotc(&x.column(k));
                    let qj = x.column(j).clone_owned();
                    let mut ck = x.column_mut(k);
                    ck -= qj * proj;
                }
            }
            let norm = x.column(k).norm();
            if norm > 1e-200 && norm.is_finite() {
                x.column_mut(k).unscale_mut(norm);
                break;
            }
            for i in 0..rows {
                x[(i, k)] = start_entry(i + 17 * (attempt + 1), k);
            }
        }
    }
}

/// The eigenpairs `(λ, φ)` of one block with `Im λ ≥ 0`, `φ` the displacement part (unnormalised).
fn block_eigenpairs(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    masses: &[f64],
) -> Vec<(C64, DVector<C64>)> {
    let b = a.nrows();
    let w0 = if a.amax() > 0.0 {
        a.amax().sqrt()
    } else if c.amax() > 0.0 {
        c.amax()
    } else {
        1.0
    };
    let s = DMatrix::from_fn(2 * b, 2 * b, |i, j| match (i < b, j < b) {
        (true, true) => 0.0,
        (true, false) => {
            if j - b == i {
                w0
            } else {
                0.0
            }
        }
        (false, true) => -a[(i - b, j)] / w0,
        (false, false) => -c[(i - b, j - b)],
    });
    let s_norm = s.norm();
    let Some(eigenvalues) = super::averaged::eigenvalues(&s) else {
        return Vec::new();
    };
    let mut clusters: Vec<Vec<C64>> = Vec::new();
    for &l in eigenvalues
        .iter()
        .filter(|l| l.im >= 0.0 && l.re.is_finite())
    {
        let close = |m: &C64| (l - m).norm() <= DEGENERATE * l.norm().max(m.norm()) + 1e-14 * w0;
        match clusters.iter_mut().find(|cl| cl.iter().any(close)) {
            Some(cl) => cl.push(l),
            None => clusters.push(vec![l]),
        }
    }
    let sc = s.map(|v| C64::new(v, 0.0));
    let mut out = Vec::new();
    for cluster in clusters {
        for (lambda, x) in cluster_eigenpairs(&sc, s_norm, w0, &cluster, b, masses) {
            // State `[φ, λφ/ω0]`: the displacement part is the first half.
            let phi = x.rows(0, b).clone_owned();
            // A zero or real eigenvalue's Rayleigh quotient carries round-off; a conjugate that
            // slipped in is turned back.
            let (lambda, phi) = if lambda.norm() <= 1e-14 * s_norm {
                (C64::new(0.0, 0.0), phi)
            } else if lambda.im.abs() <= 1e-12 * lambda.norm() {
                (C64::new(lambda.re, 0.0), phi)
            } else if lambda.im < 0.0 {
                (lambda.conj(), phi.map(|p| p.conj()))
            } else {
                (lambda, phi)
            };
            out.push((lambda, phi));
        }
    }
    out
}

/// Eigenpairs `(λ, x)` of the scaled state matrix `sc` for one cluster of eigenvalues.
fn cluster_eigenpairs(
    sc: &DMatrix<C64>,
    s_norm: f64,
    w0: f64,
    cluster: &[C64],
    b: usize,
    masses: &[f64],
) -> Vec<(C64, DVector<C64>)> {
    let n = sc.nrows();
    let m = cluster.len();
    let mean = cluster.iter().sum::<C64>() / m as f64;
    let direction = C64::from_polar(1.0, 0.2 * std::f64::consts::PI);
    let mut offset = SHIFT * mean.norm() + 1e-13 * w0;
    let identity = DMatrix::<C64>::identity(n, n);
    let lu = loop {
        let sigma = mean + direction * offset;
        let lu = (sc - &identity * sigma).lu();
        if lu.is_invertible() || offset > s_norm {
            break lu;
        }
        offset *= 10.0;
    };
    let mut x = DMatrix::from_fn(n, m, start_entry);
    orthonormalise(&mut x);
    for iteration in 0..MAX_ITERATIONS {
        if let Some(next) = lu.solve(&x) {
            if next.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
                x = next;
            }
        }
        orthonormalise(&mut x);
        let sx = sc * &x;
        let r = &sx - &x * (x.adjoint() * &sx);
        if iteration >= 2 && r.norm() <= CONVERGED * s_norm {
            break;
        }
    }
    let rayleigh = |v: &DVector<C64>| v.dotc(&(sc * v)) / v.norm_squared();
    if m == 1 {
        let v = x.column(0).clone_owned();
        return vec![(rayleigh(&v), v)];
    }
    // The eigenvectors within the invariant subspace: the null space of Xᴴ S X − mean·I (all of
    // it unless the cluster is defective).
    let projected = x.adjoint() * sc * &x - DMatrix::<C64>::identity(m, m) * mean;
    let mut y = match nalgebra::linalg::SVD::try_new(projected, false, true, 1e-15, 10_000) {
        Some(svd) => {
            let vt = svd.v_t.expect("computed");
            let null: Vec<usize> = (0..m)
                .filter(|&k| svd.singular_values[k] <= 1e-6 * s_norm)
                .collect();
            let null = if null.is_empty() { vec![m - 1] } else { null };
            let v = DMatrix::from_fn(m, null.len(), |i, k| vt[(null[k], i)].conj());
            &x * v
        }
        None => x,
    };
    align_to_dofs(&mut y, b, masses);
    y.column_iter()
        .map(|col| {
            let v = col.clone_owned();
            (rayleigh(&v), v)
        })
        .collect()
}

/// Replaces the basis `y` (columns, state vectors whose first `b` rows are displacements) of a
/// degenerate eigenspace by the one most concentrated on single DoFs: Gauss-Jordan elimination
/// with complete pivoting on the mass-weighted displacements, so that column `k` is 1 at its
/// pivot DoF and 0 at the others'.
fn align_to_dofs(y: &mut DMatrix<C64>, b: usize, masses: &[f64]) {
    let m = y.ncols();
    let weights: Vec<f64> = masses.iter().map(|m| m.sqrt()).collect();
    let weighted = |y: &DMatrix<C64>, i: usize, j: usize| y[(i, j)] * weights[i];
    let mut pivots: Vec<usize> = Vec::new();
    for k in 0..m {
        let mut best = (0usize, k, -1.0f64);
        for i in (0..b).filter(|i| !pivots.contains(i)) {
            for j in k..m {
                let v = weighted(y, i, j).norm();
                if v > best.2 {
                    best = (i, j, v);
                }
            }
        }
        let (i, j, size) = best;
        if size <= 0.0 {
            return;
        }
        y.swap_columns(k, j);
        pivots.push(i);
        let p = y[(i, k)];
        for r in 0..y.nrows() {
            y[(r, k)] /= p;
        }
        for l in (0..m).filter(|&l| l != k) {
            let f = y[(i, l)];
            for r in 0..y.nrows() {
                let v = y[(r, k)] * f;
                y[(r, l)] -= v;
            }
        }
    }
}

/// Pairs the real eigenpairs with parallel displacement shapes (both negative) into overdamped
/// modes: `(eigenvalues, shape, residual)`, the slower eigenvalue's shape.
fn pair_overdamped(
    mut real: Vec<(C64, Vec<C64>, f64)>,
    masses: &[f64],
) -> Vec<(Vec<C64>, Vec<C64>, f64)> {
    real.sort_by(|a, b| a.0.norm().total_cmp(&b.0.norm()));
    let cosine = |p: &[C64], q: &[C64]| {
        let dot: C64 = p
            .iter()
            .zip(q)
            .zip(masses)
            .map(|((a, b), m)| a.conj() * b * *m)
            .sum();
        let np: f64 = p.iter().zip(masses).map(|(a, m)| m * a.norm_sqr()).sum();
        let nq: f64 = q.iter().zip(masses).map(|(a, m)| m * a.norm_sqr()).sum();
        dot.norm() / (np * nq).sqrt()
    };
    let mut used = vec![false; real.len()];
    let mut out = Vec::new();
    for i in 0..real.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let partner = (i + 1..real.len())
            .filter(|&j| !used[j] && real[i].0.re < 0.0 && real[j].0.re < 0.0)
            .map(|j| (j, cosine(&real[i].1, &real[j].1)))
            .filter(|&(_, c)| c >= 1.0 - PARALLEL)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        match partner {
            Some((j, _)) => {
                used[j] = true;
                out.push((
                    vec![real[i].0, real[j].0],
                    real[i].1.clone(),
                    real[i].2.max(real[j].2),
                ));
            }
            None => out.push((vec![real[i].0], real[i].1.clone(), real[i].2)),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::DofInfo;
    use super::*;

    fn dofs(n: usize) -> Vec<DofInfo> {
        (0..n)
            .map(|i| DofInfo::new(&format!("q{i}"), &format!("body {i}"), Axis::X))
            .collect()
    }

    #[test]
    fn blocks_follow_the_couplings() {
        let mut a = DMatrix::from_diagonal_element(4, 4, 100.0);
        a[(0, 2)] = 1.0;
        let mut c = DMatrix::zeros(4, 4);
        c[(3, 1)] = 0.5;
        assert_eq!(blocks(&a, &c), vec![vec![0, 2], vec![1, 3]]);
        // Round-off-sized couplings do not join.
        a[(0, 1)] = 1e-12;
        assert_eq!(blocks(&a, &c), vec![vec![0, 2], vec![1, 3]]);
        a[(0, 1)] = 1e-9;
        assert_eq!(blocks(&a, &c), vec![vec![0, 1, 2, 3]]);
    }

    #[test]
    fn a_ring_of_three_equal_masses_has_a_degenerate_pair_aligned_to_dofs() {
        // Three masses m on ground springs k0, joined in a ring by springs k: eigenvalues k0/m
        // (all in phase) and (k0 + 3k)/m twice; damping proportional to the stiffness.
        let (m, k0, k) = (2.0, 800.0, 300.0);
        let kmat = DMatrix::from_fn(3, 3, |i, j| if i == j { k0 + 2.0 * k } else { -k });
        let a = &kmat / m;
        let c = &a * 1e-4;
        let model = LinearModel::new(vec![m; 3], a, c, dofs(3)).unwrap();
        let modes = model.modes();
        assert_eq!(modes.len(), 3);
        let w = [(k0 / m).sqrt(), ((k0 + 3.0 * k) / m).sqrt()];
        assert!((modes[0].natural_hz * TAU / w[0] - 1.0).abs() < 1e-12);
        for mode in &modes[1..] {
            assert!((mode.natural_hz * TAU / w[1] - 1.0).abs() < 1e-12);
            assert!(mode.residual < 1e-14, "{}", mode.residual);
            // Aligned: one DoF is exactly 0 (the other pivot).
            assert!(
                mode.shape.iter().any(|p| p.norm() < 1e-12),
                "{:?}",
                mode.shape
            );
            let total: f64 = mode.energy_share.iter().sum();
            assert!((total - 1.0).abs() < 1e-14);
        }
        // Each aligned shape is zero at the other's pivot DoF, so the two are zero at different
        // DoFs; orthogonal to the in-phase mode, each is (1, −1) on its other two DoFs: half
        // the energy on each. (Which of the two is "dominant" is a tie, decided by round-off.)
        let zero_at = |mode: &Mode| mode.shape.iter().position(|p| p.norm() < 1e-12).unwrap();
        assert_ne!(zero_at(&modes[1]), zero_at(&modes[2]));
        for mode in &modes[1..] {
            let mut shares = mode.energy_share.clone();
            shares.sort_by(f64::total_cmp);
            assert!(
                shares[0] < 1e-24 && (shares[1] - 0.5).abs() < 1e-12,
                "{shares:?}"
            );
        }
        // In phase: equal shares.
        for s in &modes[0].energy_share {
            assert!((s - 1.0 / 3.0).abs() < 1e-12);
        }
    }

    #[test]
    fn overdamped_and_free_bodies() {
        // 1: overdamped (ζ = 2), 2: a free undamped body (double zero, defective), 3: free with
        // damping (λ = 0 and −c/m).
        let a = DMatrix::from_diagonal(&DVector::from_vec(vec![100.0, 0.0, 0.0]));
        let c = DMatrix::from_diagonal(&DVector::from_vec(vec![40.0, 0.0, 3.0]));
        let model = LinearModel::new(vec![1.0; 3], a, c, dofs(3)).unwrap();
        let modes = model.modes();
        let first = modes.iter().find(|m| m.dominant_index == 0).unwrap();
        assert!(!first.oscillatory);
        assert_eq!(first.eigenvalues.len(), 2);
        assert!((first.natural_hz * TAU - 10.0).abs() < 1e-12);
        assert!((first.damping_ratio - 2.0).abs() < 1e-12);
        let free: Vec<&Mode> = modes.iter().filter(|m| m.dominant_index == 1).collect();
        assert_eq!(free.len(), 1, "the Jordan block has one eigenvector");
        assert_eq!(free[0].natural_hz, 0.0);
        assert_eq!(free[0].damping_ratio, 0.0);
        let damped_free: Vec<&Mode> = modes.iter().filter(|m| m.dominant_index == 2).collect();
        assert_eq!(damped_free.len(), 2);
        assert!(damped_free
            .iter()
            .any(|m| (m.natural_hz * TAU - 3.0).abs() < 1e-12 && m.damping_ratio == 1.0));
        for m in &modes {
            assert!(m.residual < 1e-14, "{m:?}");
        }
    }
}
