//! The outer search as an argmin [`Solver`]: a global start over the bounds, then trust-region
//! iterations from the best distinct starts. Each iteration evaluates a finite-difference
//! stencil around the centre in parallel, builds a local model of objective and margins, takes
//! the constrained step of [`trust_step`], and accepts or rejects it on the ℓ1 merit
//! −objective/scale + ρ Σ max(0, −margin) (Conn, Gould & Toint 2000, ch. 6 and 15).
//!
//! Everything the search has learned (every evaluation, the queue of starts, the radius) lives in
//! the solver, so an argmin checkpoint of solver and state resumes it exactly.
use super::problem::{Evaluator, Outcome};
use super::qp::{LocalModel, trust_step};
use argmin::core::{
    Error, IterState, KV, Problem, Solver, State, TerminationReason, TerminationStatus,
};
use argmin::kv;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The argmin state: the parameter is the current centre in physical units, the cost its merit.
pub type OptState = IterState<Vec<f64>, (), (), (), (), f64>;

/// The argmin problem: an evaluator run on batches of points in parallel, with a hook called
/// after each evaluation (for progress bars).
pub struct Objective {
    pub evaluator: Box<dyn Evaluator>,
    pub on_evaluated: Option<Box<dyn Fn() + Send + Sync>>,
}

impl Objective {
    fn batch(&self, xs: &[Vec<f64>]) -> Result<Vec<Outcome>, Error> {
        xs.par_iter()
            .map(|x| {
                let o = self.evaluator.evaluate(x);
                if let Some(f) = &self.on_evaluated {
                    f();
                }
                o
            })
            .collect()
    }
}

/// Why a point was evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    Start,
    Stencil,
    Trial,
}

/// One evaluation.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Record {
    /// Point in physical units.
    pub x: Vec<f64>,
    /// Point scaled to the unit box of the bounds.
    pub u: Vec<f64>,
    pub phase: Phase,
    /// Iteration that asked for it (0 for the global start).
    pub iteration: u64,
    pub outcome: Outcome,
}

/// What one iteration did.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct IterationRecord {
    pub iteration: u64,
    /// Local search number (1 = from the best start).
    pub search: usize,
    /// Record index of the centre after the iteration.
    pub center: usize,
    /// Trust radius after the iteration, in the unit box.
    pub radius: f64,
    /// global start, accepted (model step), stencil (a stencil point was better), rejected, or
    /// converged (radius below the minimum: the local search ends).
    pub step: String,
    /// Actual over predicted merit reduction of the model step (NaN without a step).
    pub ratio: f64,
    pub best_feasible_objective: Option<f64>,
    pub evaluations: usize,
}

/// Tuning of the search.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Settings {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// Most evaluations, the global start included.
    pub budget: usize,
    /// Trust radii in the unit box of the bounds.
    pub initial_radius: f64,
    pub min_radius: f64,
    pub max_radius: f64,
    /// ρ of the merit, per unit margin violation, in units of the objective scale.
    pub penalty: f64,
    /// Local searches, from the best starts at least [`DISTINCT`] apart (∞-norm, unit box).
    pub searches: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            lower: vec![],
            upper: vec![],
            budget: 200,
            initial_radius: 0.2,
            min_radius: 0.02,
            max_radius: 0.5,
            penalty: 10.0,
            searches: 2,
        }
    }
}

/// The trust-region solver and everything it has evaluated.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrustRegion {
    pub settings: Settings,
    /// Starting points in the unit box.
    starts: Vec<Vec<f64>>,
    pub records: Vec<Record>,
    pub history: Vec<IterationRecord>,
    /// Record indices of the starts still to search from (next last).
    queue: Vec<usize>,
    center: Option<usize>,
    radius: f64,
    /// Objective scale of the merit: the largest |objective| of the global start.
    scale: f64,
    searches_begun: usize,
    /// Seconds spent in the global start and the iterations, summed over resumed runs.
    pub elapsed_s: f64,
}

/// How far inside its linearized constraints a step aims.
const INSIDE: f64 = 1e-7;

/// Smallest ∞-distance (unit box) between the starts of two local searches.
const DISTINCT: f64 = 0.25;

/// The ℓ1 merit of an outcome (lower is better): −objective/scale + penalty Σ max(0, −margin).
pub(crate) fn merit(o: &Outcome, scale: f64, penalty: f64) -> f64 {
    let violation: f64 = o.constraints.iter().map(|c| (-c).max(0.0)).sum();
    -o.objective / scale + penalty * violation
}

/// Point `x` in the unit box of the bounds `lower`..`upper`.
pub(crate) fn to_unit(x: &[f64], lower: &[f64], upper: &[f64]) -> Vec<f64> {
    x.iter()
        .zip(lower.iter().zip(upper))
        .map(|(x, (l, h))| (x - l) / (h - l))
        .collect()
}

/// Unit-box point `u` in physical units of the bounds `lower`..`upper`.
pub(crate) fn from_unit(u: &[f64], lower: &[f64], upper: &[f64]) -> Vec<f64> {
    u.iter()
        .zip(lower.iter().zip(upper))
        .map(|(u, (l, h))| l + u * (h - l))
        .collect()
}

/// ∞-distance between points of the unit box.
pub(crate) fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

impl TrustRegion {
    /// A search over `settings`' bounds from the global start `starts` (physical units; they
    /// are clamped into the bounds).
    pub fn new(settings: Settings, starts: &[Vec<f64>]) -> Result<Self, Error> {
        let n = settings.lower.len();
        if n == 0 || settings.upper.len() != n {
            anyhow::bail!("the bounds need one lower and one upper value per variable");
        }
        if let Some(i) = (0..n).find(|&i| settings.lower[i] >= settings.upper[i]) {
            anyhow::bail!(
                "variable {i}: lower bound {} must be below the upper bound {}",
                settings.lower[i],
                settings.upper[i]
            );
        }
        if starts.is_empty() || starts.iter().any(|s| s.len() != n) {
            anyhow::bail!("the global start needs at least one point of {n} values");
        }
        let starts = starts
            .iter()
            .map(|x| {
                to_unit(x, &settings.lower, &settings.upper)
                    .into_iter()
                    .map(|u| u.clamp(0.0, 1.0))
                    .collect()
            })
            .collect();
        Ok(TrustRegion {
            radius: settings.initial_radius,
            settings,
            starts,
            records: vec![],
            history: vec![],
            queue: vec![],
            center: None,
            scale: 1.0,
            searches_begun: 0,
            elapsed_s: 0.0,
        })
    }

    fn to_x(&self, u: &[f64]) -> Vec<f64> {
        from_unit(u, &self.settings.lower, &self.settings.upper)
    }

    /// Merit of record `k` (lower is better).
    pub fn merit(&self, k: usize) -> f64 {
        merit(&self.records[k].outcome, self.scale, self.settings.penalty)
    }

    /// The feasible records by decreasing objective, keeping only points at least `spacing`
    /// apart in the unit box.
    pub fn top_feasible(&self, count: usize, spacing: f64) -> Vec<&Record> {
        self.top(count, spacing, |r| r.outcome.feasible)
    }

    /// The best `count` records that `keep` accepts, fastest first, at least `spacing` apart
    /// (∞-distance in the unit box).
    pub fn top(&self, count: usize, spacing: f64, keep: impl Fn(&Record) -> bool) -> Vec<&Record> {
        let mut kept: Vec<&Record> = self.records.iter().filter(|r| keep(r)).collect();
        kept.sort_by(|a, b| b.outcome.objective.total_cmp(&a.outcome.objective));
        let mut out: Vec<&Record> = vec![];
        for r in kept {
            if out.len() < count && out.iter().all(|o| distance(&o.u, &r.u) >= spacing) {
                out.push(r);
            }
        }
        out
    }

    /// Record indices of the points `us`, evaluating (in one parallel batch) those not seen yet.
    fn evaluate(
        &mut self,
        problem: &mut Problem<Objective>,
        us: &[Vec<f64>],
        phase: Phase,
        iteration: u64,
    ) -> Result<Vec<usize>, Error> {
        let mut fresh: Vec<Vec<f64>> = vec![];
        for u in us {
            if !self.records.iter().any(|r| r.u == *u) && !fresh.contains(u) {
                fresh.push(u.clone());
            }
        }
        let xs: Vec<Vec<f64>> = fresh.iter().map(|u| self.to_x(u)).collect();
        let outcomes = problem.problem("evaluations", |p| p.batch(&xs))?;
        for ((u, x), outcome) in fresh.into_iter().zip(xs).zip(outcomes) {
            self.records.push(Record {
                x,
                u,
                phase,
                iteration,
                outcome,
            });
        }
        Ok(us
            .iter()
            .map(|u| {
                self.records
                    .iter()
                    .position(|r| r.u == *u)
                    .expect("just evaluated")
            })
            .collect())
    }

    fn best_feasible_objective(&self) -> Option<f64> {
        self.top_feasible(1, 0.0)
            .first()
            .map(|r| r.outcome.objective)
    }

    /// Local model at record `c` from the stencil records `plus[i]`, `minus[i]` (either may be
    /// `c` itself at a bound), of the merit's smooth part −objective/scale and of the margins.
    fn local_model(&self, c: usize, plus: &[usize], minus: &[usize]) -> LocalModel {
        let n = plus.len();
        let m = self.records[c].outcome.constraints.len();
        let uc = &self.records[c].u;
        let f = |k: usize| -self.records[k].outcome.objective / self.scale;
        let g = |k: usize, j: usize| self.records[k].outcome.constraints[j];
        let mut gradient = vec![0.0; n];
        let mut curvature = vec![0.0; n];
        let mut jacobian = vec![vec![0.0; n]; m];
        for i in 0..n {
            let (p, q) = (plus[i], minus[i]);
            let (hp, hm) = (self.records[p].u[i] - uc[i], uc[i] - self.records[q].u[i]);
            let span = hp + hm;
            gradient[i] = (f(p) - f(q)) / span;
            if hp > 0.0 && hm > 0.0 {
                curvature[i] = (2.0 * ((f(p) - f(c)) / hp - (f(c) - f(q)) / hm) / span).max(0.0);
            }
            for (j, row) in jacobian.iter_mut().enumerate() {
                row[i] = (g(p, j) - g(q, j)) / span;
            }
        }
        LocalModel {
            gradient,
            curvature,
            // Aim a little inside each linearized constraint, so that a step to an active
            // constraint lands on its feasible side despite the QP's round-off.
            constraints: self.records[c]
                .outcome
                .constraints
                .iter()
                .map(|g| g - INSIDE)
                .collect(),
            jacobian,
        }
    }

    /// The global start, the first iteration (so that it is checkpointed like the others):
    /// evaluates every start, then queues the best distinct ones.
    fn global_start(
        &mut self,
        problem: &mut Problem<Objective>,
        state: OptState,
    ) -> Result<(OptState, Option<KV>), Error> {
        let t0 = std::time::Instant::now();
        let starts = self.starts.clone();
        let idx = self.evaluate(problem, &starts, Phase::Start, 0)?;
        self.scale = idx
            .iter()
            .map(|&k| self.records[k].outcome.objective.abs())
            .fold(0.0, f64::max);
        if self.scale <= 0.0 {
            self.scale = 1.0;
        }
        let mut order = idx;
        order.sort_by(|&a, &b| self.merit(a).total_cmp(&self.merit(b)));
        let mut picked: Vec<usize> = vec![];
        for k in order {
            if picked.len() < self.settings.searches
                && picked
                    .iter()
                    .all(|&p| distance(&self.records[p].u, &self.records[k].u) >= DISTINCT)
            {
                picked.push(k);
            }
        }
        let best = picked[0];
        picked.reverse();
        self.queue = picked;
        let iteration = state.get_iter() + 1;
        Ok(self.finish_iteration(state, iteration, 0, best, "global start", f64::NAN, t0))
    }

    /// Logs iteration `iteration` of local search `search` (its centre now record `center`,
    /// its step and ratio), adds its time since `t0`, and moves the argmin state to the centre.
    #[allow(clippy::too_many_arguments)]
    fn finish_iteration(
        &mut self,
        state: OptState,
        iteration: u64,
        search: usize,
        center: usize,
        step: &str,
        ratio: f64,
        t0: std::time::Instant,
    ) -> (OptState, Option<KV>) {
        let best_feasible = self.best_feasible_objective();
        self.history.push(IterationRecord {
            iteration,
            search,
            center,
            radius: self.radius,
            step: step.into(),
            ratio,
            best_feasible_objective: best_feasible,
            evaluations: self.records.len(),
        });
        let state = state
            .param(self.records[center].x.clone())
            .cost(self.merit(center));
        self.elapsed_s += t0.elapsed().as_secs_f64();
        let kv = kv!(
            "radius" => self.radius;
            "step" => step;
            "evaluations" => self.records.len() as u64;
            "best_feasible" => best_feasible.unwrap_or(f64::NAN);
            "search" => search as u64;
        );
        (state, Some(kv))
    }
}

impl Solver<Objective, OptState> for TrustRegion {
    fn name(&self) -> &str {
        "magswim trust-region SQP"
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<Objective>,
        state: OptState,
    ) -> Result<(OptState, Option<KV>), Error> {
        if self.records.is_empty() {
            return self.global_start(problem, state);
        }
        let t0 = std::time::Instant::now();
        let iteration = state.get_iter() + 1;
        let c = match self.center {
            Some(c) => c,
            None => {
                self.searches_begun += 1;
                self.radius = self.settings.initial_radius;
                let c = self
                    .queue
                    .pop()
                    .expect("terminate() stops on an empty queue");
                self.center = Some(c);
                c
            }
        };
        let uc = self.records[c].u.clone();
        let n = uc.len();
        let h = (0.5 * self.radius).max(1e-3);
        let mut stencil = vec![];
        for i in 0..n {
            for sign in [1.0, -1.0] {
                let mut u = uc.clone();
                u[i] = (uc[i] + sign * h).clamp(0.0, 1.0);
                stencil.push(u);
            }
        }
        let idx = self.evaluate(problem, &stencil, Phase::Stencil, iteration)?;
        let plus: Vec<usize> = (0..n).map(|i| idx[2 * i]).collect();
        let minus: Vec<usize> = (0..n).map(|i| idx[2 * i + 1]).collect();
        let model = self.local_model(c, &plus, &minus);
        let r = self.radius;
        let lower: Vec<f64> = uc.iter().map(|u| (-r).max(-u)).collect();
        let upper: Vec<f64> = uc.iter().map(|u| r.min(1.0 - u)).collect();
        let rho = self.settings.penalty;
        let d = trust_step(&model, &lower, &upper, rho)?;
        let predicted = model.merit(&vec![0.0; n], rho) - model.merit(&d, rho);
        let step_norm = d.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        let mut candidates = idx.clone();
        let mut ratio = f64::NAN;
        let mut trial = None;
        if step_norm > 1e-9 && predicted > 1e-12 {
            let u: Vec<f64> = uc
                .iter()
                .zip(&d)
                .map(|(u, d)| (u + d).clamp(0.0, 1.0))
                .collect();
            let t = self.evaluate(problem, &[u], Phase::Trial, iteration)?[0];
            ratio = (self.merit(c) - self.merit(t)) / predicted;
            candidates.push(t);
            trial = Some(t);
        }
        let best = candidates
            .iter()
            .copied()
            .min_by(|&a, &b| self.merit(a).total_cmp(&self.merit(b)))
            .expect("the stencil is never empty");
        let step = if ratio >= 0.1 {
            let t = trial.expect("a ratio needs a trial");
            self.center = Some(t);
            if ratio >= 0.75 && step_norm >= 0.99 * r {
                self.radius = (2.0 * r).min(self.settings.max_radius);
            } else if ratio < 0.25 {
                self.radius = 0.5 * r;
            }
            "accepted"
        } else if self.merit(best) < self.merit(c) {
            self.center = Some(best);
            if Some(best) == trial {
                self.radius = 0.5 * r;
            }
            "stencil"
        } else {
            self.radius = 0.5 * r;
            "rejected"
        };
        let now = self.center.expect("set above");
        let step = if self.radius < self.settings.min_radius {
            self.center = None;
            "converged"
        } else {
            step
        };
        let search = self.searches_begun;
        Ok(self.finish_iteration(state, iteration, search, now, step, ratio, t0))
    }

    /// Stops when the next iteration could overrun the budget, or when every queued local
    /// search has converged (the global start always runs).
    fn terminate(&mut self, _state: &OptState) -> TerminationStatus {
        let n = self.settings.lower.len();
        if self.records.len() + 2 * n + 1 > self.settings.budget {
            return TerminationStatus::Terminated(TerminationReason::SolverExit(
                "evaluation budget spent".into(),
            ));
        }
        if !self.records.is_empty() && self.center.is_none() && self.queue.is_empty() {
            return TerminationStatus::Terminated(TerminationReason::SolverConverged);
        }
        TerminationStatus::NotTerminated
    }
}
