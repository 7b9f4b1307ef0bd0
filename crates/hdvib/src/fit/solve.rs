//! The search (docs/model.md §16.4): Levenberg-Marquardt (the `levenberg-marquardt` crate, a
//! port of MINPACK's `lmder` with its trust region and scaling) on the unconstrained variables
//! `v` of the bounded scaled parameters `u = (1 + sin v)/2`, the Jacobian by forward
//! differences in `u` evaluated in parallel over parameters and records, from the spec's start
//! and a seeded Latin hypercube of further starts.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rayon::prelude::*;

use super::identify::identify;
use super::params::{free_of, unit_derivative, unit_of};
use super::problem::{db, FitProblem};
use super::result::{BandResult, FitResult, HistoryPoint, LineResult, RecordResult, StartResult};
use super::FitError;
use crate::sweep::random::SplitMix64;

/// Options of [`FitProblem::fit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Forward-difference step in the scaled parameters during the search (default 1e-6).
    pub search_step: f64,
    /// Central-difference step in the scaled parameters for the statistics at the optimum
    /// (default 1e-4).
    pub statistics_step: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            search_step: 1e-6,
            statistics_step: 1e-4,
        }
    }
}

/// What a running fit reports to its observer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FitEvent {
    /// A start begins.
    Start {
        /// Its index.
        index: usize,
        /// Starts in all.
        of: usize,
    },
    /// The solver tried a point.
    Evaluation {
        /// The start.
        start: usize,
        /// Evaluations in this start so far.
        evaluation: usize,
        /// Cost there.
        cost: f64,
        /// The start's best cost so far.
        best_cost: f64,
    },
    /// The searches are done; the statistics at the optimum are being computed.
    Statistics,
}

/// The residuals and Jacobian of one start, as the solver sees them.
struct Search<'a> {
    problem: &'a FitProblem,
    v: DVector<f64>,
    step: f64,
    start: usize,
    stop: &'a (dyn Fn() -> bool + Sync),
    observe: &'a (dyn Fn(FitEvent) + Sync),
    /// (u, residuals) of the last evaluation, for the Jacobian at the same point.
    last: Mutex<Option<(Vec<f64>, Vec<f64>)>>,
    best: Mutex<(f64, Vec<f64>)>,
    evaluations: AtomicUsize,
    /// Forward solves (one record's steady state each), residuals and Jacobians.
    solves: AtomicUsize,
    history: Mutex<Vec<HistoryPoint>>,
    interrupted: Mutex<bool>,
}

impl Search<'_> {
    fn values(&self, u: &[f64]) -> Vec<f64> {
        self.problem
            .params
            .iter()
            .zip(u)
            .map(|(p, u)| p.from_unit(*u))
            .collect()
    }

    fn unit(&self) -> Vec<f64> {
        self.v.iter().map(|v| unit_of(*v)).collect()
    }

    /// Residuals at `u`, with a failed evaluation (a point the model refuses) read as a huge
    /// cost so that the solver steps back.
    fn residuals_at(&self, u: &[f64]) -> Option<Vec<f64>> {
        if (self.stop)() {
            *self.interrupted.lock().unwrap_or_else(|e| e.into_inner()) = true;
            return None;
        }
        let values = self.values(u);
        let n = self.problem.residual_count();
        let r = self
            .problem
            .residuals(&values)
            .unwrap_or_else(|_| vec![1e6; n]);
        let cost: f64 = r.iter().map(|x| x * x).sum();
        let evaluation = self.evaluations.fetch_add(1, Ordering::Relaxed) + 1;
        self.solves
            .fetch_add(self.problem.records.len(), Ordering::Relaxed);
        let best_cost = {
            let mut best = self.best.lock().unwrap_or_else(|e| e.into_inner());
            if cost < best.0 {
                *best = (cost, values);
            }
            best.0
        };
        self.history
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(HistoryPoint {
                start: self.start,
                evaluation,
                cost,
                best_cost,
            });
        (self.observe)(FitEvent::Evaluation {
            start: self.start,
            evaluation,
            cost,
            best_cost,
        });
        *self.last.lock().unwrap_or_else(|e| e.into_inner()) = Some((u.to_vec(), r.clone()));
        Some(r)
    }
}

/// The Jacobian of the residuals in the scaled parameters `u` at `u0` (residuals `r0` there):
/// forward differences of `step` (backward at the upper bound), or central ones with
/// `central`, each parameter and record in parallel. `None` if an evaluation fails.
pub(super) fn jacobian_in_unit(
    problem: &FitProblem,
    u0: &[f64],
    r0: &[f64],
    step: f64,
    central: bool,
) -> Option<DMatrix<f64>> {
    let p = u0.len();
    let offsets: Vec<usize> = problem
        .records
        .iter()
        .scan(0, |acc, r| {
            let o = *acc;
            *acc += r.residual_count();
            Some(o)
        })
        .collect();
    let values_at = |u: &[f64]| -> Vec<f64> {
        problem
            .params
            .iter()
            .zip(u)
            .map(|(q, u)| q.from_unit(*u))
            .collect()
    };
    let tasks: Vec<(usize, usize)> = (0..p)
        .flat_map(|i| (0..problem.records.len()).map(move |r| (i, r)))
        .collect();
    let columns: Vec<Option<(usize, usize, Vec<f64>)>> = tasks
        .par_iter()
        .map(|&(i, r)| {
            let mut up = u0.to_vec();
            let mut down = u0.to_vec();
            let (hi, lo) = if central {
                let hi = (u0[i] + step).min(1.0);
                let lo = (u0[i] - step).max(0.0);
                (hi, lo)
            } else if u0[i] + step <= 1.0 {
                (u0[i] + step, u0[i])
            } else {
                (u0[i], u0[i] - step)
            };
            up[i] = hi;
            down[i] = lo;
            let own = || r0[offsets[r]..offsets[r] + problem.records[r].residual_count()].to_vec();
            let at = |u: &[f64]| problem.record_residuals(r, &values_at(u)).ok();
            let (r_hi, r_lo, hi, lo) = match (at(&up), central || lo != u0[i]) {
                (Some(a), true) => match at(&down) {
                    Some(b) => (a, b, hi, lo),
                    None => (a, own(), hi, u0[i]),
                },
                (Some(a), false) => (a, own(), hi, lo),
                // A step the model refuses: the other side instead.
                (None, _) => {
                    let mut other = u0.to_vec();
                    other[i] = (u0[i] - step).max(0.0);
                    (own(), at(&other)?, u0[i], other[i])
                }
            };
            if hi == lo {
                return None;
            }
            let d: Vec<f64> = r_hi
                .iter()
                .zip(&r_lo)
                .map(|(a, b)| (a - b) / (hi - lo))
                .collect();
            Some((i, r, d))
        })
        .collect();
    let m = r0.len();
    let mut j = DMatrix::zeros(m, p);
    for c in columns {
        let (i, r, d) = c?;
        for (k, x) in d.into_iter().enumerate() {
            j[(offsets[r] + k, i)] = x;
        }
    }
    Some(j)
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Search<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.v.copy_from(x);
    }

    fn params(&self) -> DVector<f64> {
        self.v.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let u = self.unit();
        self.residuals_at(&u).map(DVector::from_vec)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let u = self.unit();
        let cached = self
            .last
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
            .filter(|(at, _)| *at == u)
            .map(|(_, r)| r);
        let r0 = match cached {
            Some(r) => r,
            None => self.residuals_at(&u)?,
        };
        if (self.stop)() {
            return None;
        }
        let problem = self.problem;
        let mut j = jacobian_in_unit(problem, &u, &r0, self.step, false)?;
        self.solves
            .fetch_add(u.len() * problem.records.len(), Ordering::Relaxed);
        // Chain rule to the solver's variables: ∂r/∂v = ∂r/∂u · du/dv.
        for (i, v) in self.v.iter().enumerate() {
            let d = unit_derivative(*v);
            j.column_mut(i).scale_mut(d);
        }
        Some(j)
    }
}

/// The Latin hypercube of `count` points in `[0, 1]^dims`: each axis cut into `count` strata,
/// one point in each, the strata's order shuffled per axis (Fisher-Yates) by `rng`.
pub fn latin_hypercube(count: usize, dims: usize, rng: &mut SplitMix64) -> Vec<Vec<f64>> {
    let mut axes = Vec::with_capacity(dims);
    for _ in 0..dims {
        let mut strata: Vec<usize> = (0..count).collect();
        for i in (1..count).rev() {
            let j = (rng.next_u64() % (i as u64 + 1)) as usize;
            strata.swap(i, j);
        }
        let axis: Vec<f64> = strata
            .into_iter()
            .map(|s| (s as f64 + rng.next_f64()) / count as f64)
            .collect();
        axes.push(axis);
    }
    (0..count)
        .map(|i| axes.iter().map(|axis| axis[i]).collect())
        .collect()
}

fn termination_name(t: &TerminationReason, interrupted: bool) -> String {
    if interrupted {
        return "interrupted".to_string();
    }
    match t {
        TerminationReason::Converged { ftol, xtol } => match (ftol, xtol) {
            (true, true) => "converged (cost and step)".into(),
            (true, false) => "converged (cost)".into(),
            _ => "converged (step)".into(),
        },
        TerminationReason::Orthogonal => "converged (gradient)".into(),
        TerminationReason::ResidualsZero => "residuals zero".into(),
        TerminationReason::LostPatience => "most evaluations reached (max_evaluations)".into(),
        other => format!("{other:?}"),
    }
}

impl FitProblem {
    /// The start points of the search, in the keys' units: the spec's start, then
    /// `starts − 1` points of a Latin hypercube of the scaled bounds seeded by `seed`.
    pub fn start_points(&self) -> Vec<Vec<f64>> {
        let mut out = vec![self.start_values()];
        let n = self.spec.starts.saturating_sub(1);
        if n > 0 {
            let mut rng = SplitMix64::new(self.spec.seed);
            for u in latin_hypercube(n, self.params.len(), &mut rng) {
                out.push(
                    self.params
                        .iter()
                        .zip(&u)
                        .map(|(p, u)| p.from_unit(*u))
                        .collect(),
                );
            }
        }
        out
    }

    /// Fits: every start not already `completed` in `previous` (a resumed fit; an
    /// interrupted start resumes from its best point) is searched, then the statistics are
    /// computed at the best end. `stop` is polled before every evaluation: when it returns
    /// true the search ends and the best point so far is reported (`interrupted`).
    pub fn fit(
        &self,
        options: &FitOptions,
        previous: &[StartResult],
        observe: &(dyn Fn(FitEvent) + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<FitResult, FitError> {
        let points = self.start_points();
        let mut starts: Vec<StartResult> = Vec::with_capacity(points.len());
        let mut history = Vec::new();
        let mut evaluations = 0;
        let mut solves = 0;
        let mut interrupted = false;
        let p = self.params.len();
        let patience = self.spec.max_evaluations.div_ceil(p + 1).max(1);
        for (index, start) in points.into_iter().enumerate() {
            let before = previous
                .iter()
                .find(|s| s.index == index && s.start == start);
            if let Some(done) = before.filter(|s| s.completed) {
                starts.push(done.clone());
                continue;
            }
            if interrupted {
                starts.push(StartResult {
                    index,
                    end: start.clone(),
                    start,
                    cost: f64::INFINITY,
                    evaluations: 0,
                    termination: "not started (interrupted)".into(),
                    completed: false,
                });
                continue;
            }
            observe(FitEvent::Start {
                index,
                of: self.spec.starts,
            });
            let from = before.map_or(start.clone(), |s| s.end.clone());
            let v0 = DVector::from_iterator(
                p,
                self.params
                    .iter()
                    .zip(&from)
                    .map(|(q, x)| free_of(q.to_unit(*x))),
            );
            let search = Search {
                problem: self,
                v: v0,
                step: options.search_step,
                start: index,
                stop,
                observe,
                last: Mutex::new(None),
                best: Mutex::new((f64::INFINITY, from.clone())),
                evaluations: AtomicUsize::new(0),
                solves: AtomicUsize::new(0),
                history: Mutex::new(Vec::new()),
                interrupted: Mutex::new(false),
            };
            let (search, report) = LevenbergMarquardt::new()
                .with_patience(patience)
                .minimize(search);
            let was_interrupted = *search.interrupted.lock().unwrap_or_else(|e| e.into_inner());
            let (cost, end) = search
                .best
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .clone();
            let n = search.evaluations.load(Ordering::Relaxed);
            evaluations += n;
            solves += search.solves.load(Ordering::Relaxed);
            history.extend(search.history.into_inner().unwrap_or_default());
            let prior = before.map_or(0, |s| s.evaluations);
            starts.push(StartResult {
                index,
                start,
                end,
                cost,
                evaluations: n + prior,
                termination: termination_name(&report.termination, was_interrupted),
                completed: !was_interrupted,
            });
            interrupted |= was_interrupted;
        }
        let best = starts
            .iter()
            .filter(|s| s.cost.is_finite())
            .min_by(|a, b| a.cost.total_cmp(&b.cost))
            .cloned()
            .ok_or_else(|| FitError::Model {
                source_name: self.spec.source_name.clone(),
                index: 0,
                message: "no start reached a point the model could evaluate".into(),
            })?;
        observe(FitEvent::Statistics);
        let u: Vec<f64> = self
            .params
            .iter()
            .zip(&best.end)
            .map(|(q, x)| q.to_unit(*x))
            .collect();
        let model_err = |index: usize, message: String| FitError::Model {
            source_name: self.spec.source_name.clone(),
            index,
            message,
        };
        let r0 = self.residuals(&best.end).map_err(|m| model_err(0, m))?;
        let jacobian = jacobian_in_unit(self, &u, &r0, options.statistics_step, true)
            .ok_or_else(|| model_err(0, "the model failed beside the optimum".into()))?;
        let start0 = self.start_values();
        let mut forward_s = 0.0;
        let mut records = Vec::with_capacity(self.records.len());
        let mut labels = Vec::new();
        for (r, rec) in self.records.iter().enumerate() {
            let fitted = self
                .record_lines(r, &best.end)
                .map_err(|m| model_err(r, m))?;
            // One forward evaluation, timed alone.
            let t = Instant::now();
            let at_start = self.record_lines(r, &start0).map_err(|m| model_err(r, m))?;
            forward_s += t.elapsed().as_secs_f64();
            let (f_lines, f_bands) = rec.levels(&fitted);
            let (s_lines, s_bands) = rec.levels(&at_start);
            let res = rec.residuals(&fitted);
            let lines: Vec<LineResult> = rec
                .lines
                .iter()
                .enumerate()
                .map(|(i, l)| LineResult {
                    hz: l.hz,
                    label: l.label.clone(),
                    kind: l.kind,
                    measured_db: db(l.measured),
                    noise_db: db(l.noise),
                    target_db: l.target_db,
                    sigma_db: l.sigma_db,
                    start_db: s_lines[i],
                    fitted_db: f_lines[i],
                    residual: res[i],
                })
                .collect();
            let bands = rec
                .bands
                .iter()
                .enumerate()
                .map(|(i, b)| BandResult {
                    low_hz: b.low_hz,
                    high_hz: b.high_hz,
                    measured_db: db(b.measured_rms),
                    start_db: s_bands[i],
                    fitted_db: f_bands[i],
                    sigma_db: b.sigma_db,
                    residual: res[rec.lines.len() + i],
                })
                .collect::<Vec<_>>();
            for l in &rec.lines {
                labels.push(format!("{:.3} Hz ({}) of records[{r}]", l.hz, l.label));
            }
            for b in &rec.bands {
                labels.push(format!(
                    "the band {}-{} Hz of records[{r}]",
                    b.low_hz, b.high_hz
                ));
            }
            records.push(RecordResult {
                index: rec.index,
                path: rec.path.clone(),
                channel: rec.channel.clone(),
                rpm: rec.rpm,
                rpm_estimated: rec.rpm_estimated,
                sample_rate: rec.sample_rate,
                samples: rec.samples,
                period_s: rec.period,
                points_per_period: rec.points,
                max_hz: rec.max_hz,
                lines,
                unresolved: rec.unresolved.clone(),
                bands,
            });
        }
        let statistics = identify(self, &u, &best.end, &r0, &jacobian, &labels);
        Ok(FitResult {
            params: statistics.params,
            correlation: statistics.correlation,
            singular_values: statistics.singular_values,
            singular_vectors: statistics.singular_vectors,
            cost: r0.iter().map(|x| x * x).sum(),
            residual_variance: statistics.residual_variance,
            degrees_of_freedom: statistics.degrees_of_freedom,
            residuals: r0.len(),
            records,
            best_start: best.index,
            starts,
            history,
            evaluations,
            // The statistics: residuals at the optimum, a central Jacobian, the fitted and start
            // lines of each record.
            forward_evaluations: solves + self.records.len() * (3 + 2 * p),
            forward_evaluation_s: forward_s / self.records.len().max(1) as f64,
            interrupted,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_latin_hypercube_has_one_point_per_stratum_on_every_axis() {
        let mut rng = SplitMix64::new(3);
        let pts = latin_hypercube(7, 3, &mut rng);
        for d in 0..3 {
            let mut strata: Vec<usize> = pts.iter().map(|p| (p[d] * 7.0) as usize).collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..7).collect::<Vec<_>>());
        }
    }
}
