//! What the records determine (docs/model.md §16.5): the covariance of the scaled parameters
//! from the weighted Jacobian at the optimum and the residual variance, the correlation, the
//! singular value decomposition of the Jacobian, each parameter's direction cosine on the
//! well-determined subspace (Doherty & Hunt, J. Hydrol. 366, 2009) and a verdict with its
//! reason.

use nalgebra::DMatrix;

use super::problem::FitProblem;
use super::result::{ParamResult, Verdict};
use super::spec::Scale;

/// A direction of the scaled parameters is well determined when the records fix it to this
/// standard deviation or better (2 % of the bounds' scaled range).
pub const WELL_DETERMINED_SD: f64 = 0.02;
/// Below this direction cosine a parameter is not identifiable.
pub const NOT_IDENTIFIABLE_BELOW: f64 = 0.5;
/// Below this direction cosine, or with a correlation above [`STRONG_CORRELATION`], a parameter
/// is weakly identified.
pub const IDENTIFIED_FROM: f64 = 0.95;
/// A correlation this strong (in magnitude) makes a pair weakly identified.
pub const STRONG_CORRELATION: f64 = 0.95;
/// A parameter within this fraction of its scaled range of a bound sits on it.
pub const ON_BOUND: f64 = 1e-3;
/// A singular value below this fraction of the largest is numerically zero.
const NUMERICAL_ZERO: f64 = 1e-12;
/// A parameter whose Jacobian column is below this fraction of the largest column moves
/// nothing that is fitted.
const NO_EFFECT: f64 = 1e-9;

/// The statistics at the optimum.
#[derive(Debug, Clone, PartialEq)]
pub struct Statistics {
    /// Per parameter.
    pub params: Vec<ParamResult>,
    /// Correlation matrix.
    pub correlation: Vec<Vec<Option<f64>>>,
    /// Singular values, largest first.
    pub singular_values: Vec<f64>,
    /// Right singular vectors, one per singular value.
    pub singular_vectors: Vec<Vec<f64>>,
    /// Residual variance.
    pub residual_variance: f64,
    /// Degrees of freedom.
    pub degrees_of_freedom: i64,
}

/// The statistics of `problem` at the scaled point `u` (values `values`), with the weighted
/// residuals `r` and their Jacobian `j` in `u` there; `labels` name the residuals' rows.
pub fn identify(
    problem: &FitProblem,
    u: &[f64],
    values: &[f64],
    r: &[f64],
    j: &DMatrix<f64>,
    labels: &[String],
) -> Statistics {
    let p = u.len();
    // Rows that count: a bound that is not exceeded, with a zero row, carries no information.
    let active = (0..r.len())
        .filter(|&i| r[i] != 0.0 || j.row(i).iter().any(|x| *x != 0.0))
        .count();
    let degrees_of_freedom = active as i64 - p as i64;
    let cost: f64 = r.iter().map(|x| x * x).sum();
    let residual_variance = if degrees_of_freedom > 0 {
        cost / degrees_of_freedom as f64
    } else {
        1.0
    };
    let s = residual_variance.sqrt();
    let svd = j.clone().svd(false, true);
    let vt = svd.v_t.clone().unwrap_or_else(|| DMatrix::identity(p, p));
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|a, b| svd.singular_values[*b].total_cmp(&svd.singular_values[*a]));
    let sv: Vec<f64> = order.iter().map(|&k| svd.singular_values[k]).collect();
    let vectors: Vec<Vec<f64>> = order
        .iter()
        .map(|&k| (0..p).map(|i| vt[(k, i)]).collect())
        .collect();
    let largest = sv.first().copied().unwrap_or(0.0);
    // Covariance in u over the numerically non-zero directions; a parameter with a share in a
    // zero direction has no finite standard error.
    let mut cov = DMatrix::<f64>::zeros(p, p);
    let mut unbounded = vec![false; p];
    for (k, v) in vectors.iter().enumerate() {
        if sv[k] > NUMERICAL_ZERO * largest && sv[k] > 0.0 {
            let w = residual_variance / (sv[k] * sv[k]);
            for a in 0..p {
                for b in 0..p {
                    cov[(a, b)] += w * v[a] * v[b];
                }
            }
        } else {
            for (a, flag) in unbounded.iter_mut().enumerate() {
                if v[a].abs() > 1e-6 {
                    *flag = true;
                }
            }
        }
    }
    let se_u: Vec<Option<f64>> = (0..p)
        .map(|a| (!unbounded[a]).then(|| cov[(a, a)].max(0.0).sqrt()))
        .collect();
    let correlation: Vec<Vec<Option<f64>>> = (0..p)
        .map(|a| {
            (0..p)
                .map(|b| match (se_u[a], se_u[b]) {
                    // A parameter's correlation with itself is 1 exactly, not its round-off.
                    (Some(x), Some(_)) if a == b && x > 0.0 => Some(1.0),
                    (Some(x), Some(y)) if x > 0.0 && y > 0.0 => {
                        Some((cov[(a, b)] / (x * y)).clamp(-1.0, 1.0))
                    }
                    _ => None,
                })
                .collect()
        })
        .collect();
    // The well-determined subspace: directions known to WELL_DETERMINED_SD or better.
    let well: Vec<usize> = (0..sv.len())
        .filter(|&k| sv[k] > 0.0 && s / sv[k] <= WELL_DETERMINED_SD)
        .collect();
    let column_norm: Vec<f64> = (0..p).map(|a| j.column(a).norm()).collect();
    let top_column = column_norm.iter().cloned().fold(0.0, f64::max);
    let keys: Vec<&str> = problem.params.iter().map(|q| q.spec.key.as_str()).collect();
    // The residual row that two parameters move most together.
    let shared_line = |a: usize, b: usize| -> String {
        (0..j.nrows())
            .max_by(|x, y| {
                (j[(*x, a)] * j[(*x, b)])
                    .abs()
                    .total_cmp(&(j[(*y, a)] * j[(*y, b)]).abs())
            })
            .and_then(|row| labels.get(row).cloned())
            .unwrap_or_default()
    };
    let params = (0..p)
        .map(|a| {
            let q = &problem.params[a];
            let value = values[a];
            let identifiability = well
                .iter()
                .map(|&k| vectors[k][a] * vectors[k][a])
                .sum::<f64>()
                .sqrt()
                .min(1.0);
            let (lo, hi) = (q.spec.min, q.spec.max);
            let (std_error, interval_95) = match se_u[a] {
                None => (None, None),
                Some(su) => match q.spec.scale {
                    Scale::Linear => {
                        let se = su * (hi - lo);
                        (Some(se), Some([value - 1.96 * se, value + 1.96 * se]))
                    }
                    Scale::Log => {
                        let sl = su * (hi / lo).ln();
                        (
                            Some(value * sl),
                            Some([value * (-1.96 * sl).exp(), value * (1.96 * sl).exp()]),
                        )
                    }
                },
            };
            let on_bound = u[a] <= ON_BOUND || u[a] >= 1.0 - ON_BOUND;
            // The partner most correlated with it.
            let partner = (0..p)
                .filter(|&b| b != a)
                .filter_map(|b| correlation[a][b].map(|c| (b, c)))
                .max_by(|x, y| x.1.abs().total_cmp(&y.1.abs()));
            // The parameters sharing its worst-determined direction.
            let weak_partners = |a: usize| -> Vec<usize> {
                let k = (0..sv.len())
                    .filter(|k| !well.contains(k))
                    .max_by(|x, y| vectors[*x][a].abs().total_cmp(&vectors[*y][a].abs()));
                match k {
                    Some(k) => (0..p)
                        .filter(|&b| b != a && vectors[k][b].abs() >= 0.3)
                        .collect(),
                    None => Vec::new(),
                }
            };
            let relative = std_error.map(|se| se / value.abs().max(f64::MIN_POSITIVE));
            let (verdict, reason) =
                if column_norm[a] <= NO_EFFECT * top_column || column_norm[a] == 0.0 {
                    (
                        Verdict::NotIdentifiable,
                        format!(
                            "{} changes no fitted line or band: fix it, or fit lines it moves \
                         (other channels, orders or records)",
                            keys[a]
                        ),
                    )
                } else if identifiability < NOT_IDENTIFIABLE_BELOW {
                    let partners = weak_partners(a);
                    if partners.is_empty() {
                        (
                            Verdict::NotIdentifiable,
                            format!(
                            "the records fix {} only to ±{:.0} % of its range ({}): add records \
                             or lines that it changes",
                            keys[a],
                            100.0 * se_u[a].unwrap_or(f64::INFINITY).min(9.99),
                            direction_note(identifiability)
                        ),
                        )
                    } else {
                        let names: Vec<&str> = partners.iter().map(|&b| keys[b]).collect();
                        let line = shared_line(a, partners[0]);
                        (
                            Verdict::NotIdentifiable,
                            format!(
                            "{} and {} move the fitted lines together (most of all {line}; {}): \
                             fix one, or add a record at another speed or load",
                            keys[a],
                            names.join(", "),
                            direction_note(identifiability)
                        ),
                        )
                    }
                } else if identifiability < IDENTIFIED_FROM
                    || partner.is_some_and(|(_, c)| c.abs() > STRONG_CORRELATION)
                {
                    let why = match partner {
                        Some((b, c)) if c.abs() > STRONG_CORRELATION => format!(
                            "correlated {c:+.3} with {} (most of all through {})",
                            keys[b],
                            shared_line(a, b)
                        ),
                        _ => direction_note(identifiability),
                    };
                    (
                        Verdict::WeaklyIdentified,
                        format!(
                            "{} is determined only in part: {why}; its interval is {}",
                            keys[a],
                            interval_note(relative)
                        ),
                    )
                } else if on_bound {
                    (
                        Verdict::WeaklyIdentified,
                        format!(
                            "{} sits on a bound: the optimum may lie beyond it; widen the bounds",
                            keys[a]
                        ),
                    )
                } else {
                    (
                        Verdict::Identified,
                        format!(
                            "{} is determined to {} ({})",
                            keys[a],
                            interval_note(relative),
                            direction_note(identifiability)
                        ),
                    )
                };
            ParamResult {
                key: q.spec.key.clone(),
                value,
                start: q.start,
                min: lo,
                max: hi,
                scale: q.spec.scale,
                std_error,
                relative_std_error: relative,
                interval_95,
                on_bound,
                identifiability,
                verdict,
                reason,
            }
        })
        .collect();
    Statistics {
        params,
        correlation,
        singular_values: sv,
        singular_vectors: vectors,
        residual_variance,
        degrees_of_freedom,
    }
}

fn direction_note(cosine: f64) -> String {
    format!("direction cosine {cosine:.2} on the well-determined subspace")
}

fn interval_note(relative: Option<f64>) -> String {
    match relative {
        Some(r) => format!("±{:.2} % (one standard error)", 100.0 * r),
        None => "unbounded".to_string(),
    }
}
