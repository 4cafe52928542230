//! Multi-fidelity search by trust-region model management (Alexandrov, Dennis, Lewis & Torczon
//! 1998): each round the surrogate, corrected to agree with the full model to first order at the
//! incumbent, is searched inside a trust region by the argmin solver of [`super::solver`]; its
//! best point runs on the full model, and the ratio of actual to predicted improvement moves the
//! incumbent and sizes the region. A gradient run better than the incumbent on the full model
//! becomes the incumbent at once (the next round starts there), if the margins only the
//! surrogate has in the rounds (stability, reversal) hold there on the corrected surrogate or,
//! run once for it, on the full model's final check; those margins are corrected to zeroth order
//! where the final check ran.
//!
//! The correction is additive, for the objective and each margin the two models share: its value
//! at the incumbent is the full-minus-surrogate discrepancy there, its gradient that of forward
//! differences of the discrepancy over one full-model run per variable. The search ends
//! *confirmed* at a full-model-feasible incumbent when the round's proposal ran within the
//! tolerance of what the corrected surrogate predicted before the run (so the model is right
//! about the region) and either was accepted inside the region or was no better than the
//! incumbent; or when the corrected surrogate, exact to first order, sees no better point; and
//! in both cases the final check (stability, reversal: the expensive margins) passes on the full
//! model.
//! A failed final check does not end a search with budget left: the failed margins are corrected
//! there and the rounds go on. Anything else (full-model budget spent, region collapsed) ends
//! *unconfirmed*.
//!
//! Everything lives in [`MultiFidelity`], saved atomically after every batch of full-model runs,
//! so an interrupted search resumes without repeating a finished run.
use super::halton::halton;
use super::problem::{Evaluator, Outcome};
use super::search;
use super::solver::{
    Objective, Settings as InnerSettings, TrustRegion, distance, from_unit, merit, to_unit,
};
use crate::design::Bound;
use crate::io::atomic::write_atomic;
use crate::numerics::parallel::{Par, all_threads};
use anyhow::{Context, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Tuning of the multi-fidelity search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// Most full-model evaluations, the start and the final check included.
    pub full_budget: usize,
    /// Surrogate evaluations of each round's search.
    pub cheap_budget: usize,
    /// Halton points of each round's search inside the region, besides the incumbent.
    pub cheap_starts: usize,
    /// Trust radii in the unit box of the bounds.
    pub initial_radius: f64,
    pub min_radius: f64,
    pub max_radius: f64,
    /// Confirmation: |full − predicted| ≤ tolerance × |predicted|.
    pub tolerance: f64,
    /// ρ of the ℓ1 merit −objective/scale + ρ Σ max(0, −margin).
    pub penalty: f64,
}

impl Settings {
    /// Defaults over the box `lower`..`upper`.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>, full_budget: usize) -> Self {
        Settings {
            lower,
            upper,
            full_budget,
            cheap_budget: 60,
            cheap_starts: 8,
            initial_radius: 0.25,
            min_radius: 0.02,
            max_radius: 0.5,
            tolerance: 0.1,
            penalty: 10.0,
        }
    }
}

/// Why a point ran on the full model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The design the search starts from.
    Start,
    /// A forward difference of the correction's gradient.
    Gradient,
    /// The corrected surrogate's proposal.
    Proposal,
}

/// One full-model evaluation, beside the surrogate's at the same point.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FullRecord {
    /// Point in physical units.
    pub x: Vec<f64>,
    /// Point in the unit box.
    pub u: Vec<f64>,
    pub role: Role,
    pub round: usize,
    pub full: Outcome,
    pub cheap: Outcome,
    /// Objective the corrected surrogate predicted before the run (the surrogate's own at the
    /// start); none for gradient points.
    pub predicted: Option<f64>,
    /// The final check's outcome (stability, reversal on the full model), if it ran here.
    pub final_check: Option<Outcome>,
}

impl FullRecord {
    /// Full-model objective within `tolerance` of the prediction made before the run.
    pub fn as_predicted(&self, tolerance: f64) -> bool {
        self.predicted.is_some_and(|p| {
            (self.full.objective - p).abs() <= tolerance * p.abs().max(f64::MIN_POSITIVE)
        })
    }

    /// As predicted, and feasible on the full model.
    pub fn confirmed(&self, tolerance: f64) -> bool {
        self.outcome().feasible && self.as_predicted(tolerance)
    }

    /// The full model's outcome with the final check's margins after the run's, if it ran.
    pub fn outcome(&self) -> Outcome {
        let mut o = self.full.clone();
        if let Some(check) = &self.final_check {
            o.constraints.extend(&check.constraints);
            o.feasible &= passes(check);
        }
        o
    }
}

/// What one round did.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RoundRecord {
    pub round: usize,
    /// Record index of the incumbent after the round.
    pub incumbent: usize,
    /// Trust radius after the round.
    pub radius: f64,
    /// accepted, rejected, moved to a gradient run, stationary or the ending.
    pub step: String,
    /// Actual over predicted merit reduction (none without a proposal run).
    pub ratio: Option<f64>,
    /// Surrogate evaluations of the round's search.
    pub cheap_evaluations: usize,
}

/// Why a search ended unconfirmed when its full-model budget ran out (the start of the reason).
pub const BUDGET_SPENT: &str = "full-model budget spent";

/// A final check's verdict: feasible, and every margin ≥ 0.
fn passes(check: &Outcome) -> bool {
    check.feasible && check.constraints.iter().all(|&c| c >= 0.0)
}

/// A round's step when the incumbent failed its final check and the search goes on.
const CHECK_FAILED: &str = "final check failed: searching on";

/// How the search ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", content = "reason")]
pub enum Ending {
    /// The incumbent is confirmed on the full model.
    Confirmed(String),
    /// No confirmed design; why.
    Unconfirmed(String),
}

/// The additive correction of the surrogate at a centre: full − surrogate ≈ offset + gradient ·
/// (u − centre), for the objective (output 0) and each surrogate margin (output 1 + j) that the
/// full model also has.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Correction {
    pub center: Vec<f64>,
    pub offset: Vec<f64>,
    pub gradient: Vec<Vec<f64>>,
}

impl Correction {
    /// `cheap` corrected at unit-box point `u`.
    pub fn apply(&self, u: &[f64], cheap: &Outcome) -> Outcome {
        let delta = |k: usize| {
            self.offset[k]
                + self.gradient[k]
                    .iter()
                    .zip(u.iter().zip(&self.center))
                    .map(|(g, (a, b))| g * (a - b))
                    .sum::<f64>()
        };
        let constraints: Vec<f64> = cheap
            .constraints
            .iter()
            .enumerate()
            .map(|(j, c)| c + delta(1 + j))
            .collect();
        Outcome {
            objective: cheap.objective + delta(0),
            feasible: constraints.iter().all(|&c| c >= 0.0),
            constraints,
            status: cheap.status,
        }
    }
}

/// The surrogate seen through a correction, for the round's inner search.
struct Corrected {
    cheap: Arc<dyn Evaluator>,
    correction: Correction,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl Evaluator for Corrected {
    fn constraint_names(&self) -> Vec<String> {
        self.cheap.constraint_names()
    }
    fn evaluate(&self, x: &[f64]) -> Result<Outcome> {
        let u = to_unit(x, &self.lower, &self.upper);
        Ok(self.correction.apply(&u, &self.cheap.evaluate(x)?))
    }
}

/// Runs a batch of full-model points elsewhere (a Slurm job array, [`super::slurm`]). `batch`
/// names it: the index of its first record, the same when a search is resumed.
pub trait FullBatch: Send + Sync {
    fn run(&self, batch: usize, xs: &[Vec<f64>]) -> Result<Vec<Outcome>>;
}

/// The models of a multi-fidelity search.
pub struct Models {
    /// The surrogate: cheap, every margin.
    pub cheap: Arc<dyn Evaluator>,
    /// The full model without the expensive margins.
    pub full: Arc<dyn Evaluator>,
    /// The expensive margins on the full model (stability, reversal), run once on the design
    /// about to be confirmed; its margins must all be ≥ 0.
    pub final_check: Option<Arc<dyn Evaluator>>,
    /// Where the full model's batches run instead of on this machine's threads.
    pub batch: Option<Arc<dyn FullBatch>>,
}

/// How a call to [`MultiFidelity::run`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Run {
    Ended,
    Interrupted,
}

/// The multi-fidelity search and everything it has run on the full model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MultiFidelity {
    pub settings: Settings,
    /// The starts in physical units: the design, and the points a screening found.
    pub starts: Vec<Vec<f64>>,
    pub records: Vec<FullRecord>,
    pub rounds: Vec<RoundRecord>,
    pub incumbent: Option<usize>,
    pub radius: f64,
    /// Objective scale of the merit: the largest |objective| of the start on either model.
    pub scale: f64,
    /// Surrogate evaluations of all rounds' searches.
    pub cheap_evaluations: usize,
    pub end: Option<Ending>,
    /// The full-model run whose prediction validated the corrected surrogate about the
    /// incumbent (none when the corrected surrogate was stationary there).
    pub validated_by: Option<usize>,
}

impl MultiFidelity {
    /// A search over `settings`' box from the best of `starts` on the full model (physical
    /// units, clamped into the box).
    pub fn new(settings: Settings, starts: Vec<Vec<f64>>) -> Result<Self> {
        let n = settings.lower.len();
        anyhow::ensure!(
            n > 0
                && settings.upper.len() == n
                && !starts.is_empty()
                && starts.iter().all(|s| s.len() == n),
            "one lower bound, upper bound and start value per variable"
        );
        anyhow::ensure!(
            (0..n).all(|i| settings.lower[i] < settings.upper[i]),
            "every lower bound must be below its upper bound"
        );
        let starts = starts
            .iter()
            .map(|s| {
                (0..n)
                    .map(|i| s[i].clamp(settings.lower[i], settings.upper[i]))
                    .collect()
            })
            .collect();
        Ok(MultiFidelity {
            radius: settings.initial_radius,
            settings,
            starts,
            records: vec![],
            rounds: vec![],
            incumbent: None,
            scale: 1.0,
            cheap_evaluations: 0,
            end: None,
            validated_by: None,
        })
    }

    /// The saved search in `file`, if there is one.
    pub fn load(file: &Path) -> Result<Option<Self>> {
        if !file.exists() {
            return Ok(None);
        }
        let text = std::fs::read(file).with_context(|| format!("reading {}", file.display()))?;
        Ok(Some(serde_json::from_slice(&text).with_context(|| {
            format!("{} is not a multi-fidelity search", file.display())
        })?))
    }

    fn save(&self, file: Option<&Path>) -> Result<()> {
        match file {
            Some(f) => Ok(write_atomic(
                f,
                serde_json::to_string_pretty(self)?.as_bytes(),
            )?),
            None => Ok(()),
        }
    }

    fn to_x(&self, u: &[f64]) -> Vec<f64> {
        from_unit(u, &self.settings.lower, &self.settings.upper)
    }

    fn merit(&self, o: &Outcome) -> f64 {
        merit(o, self.scale, self.settings.penalty)
    }

    /// Full-model runs so far, the final checks included.
    pub fn full_evaluations(&self) -> usize {
        self.records.len()
            + self
                .records
                .iter()
                .filter(|r| r.final_check.is_some())
                .count()
    }

    /// The incumbent's record.
    pub fn best(&self) -> Option<&FullRecord> {
        self.incumbent.map(|k| &self.records[k])
    }

    /// Runs the points `us` (unit box) on both models and records them: the full model's as one
    /// batch of `models.batch` if there is one, else as many at a time as there are threads,
    /// one run per thread, and the remainder one after another on all threads (a lone proposal
    /// would otherwise leave every core but one idle).
    fn run_points(
        &mut self,
        models: &Models,
        us: Vec<(Vec<f64>, Role, Option<f64>)>,
        on_full: &(dyn Fn() + Sync),
    ) -> Result<Vec<usize>> {
        let round = self.rounds.len() + 1;
        let xs: Vec<Vec<f64>> = us.iter().map(|(u, _, _)| self.to_x(u)).collect();
        let both = |x: &Vec<f64>, par: Par| -> Result<(Outcome, Outcome)> {
            let full = models.full.evaluate_on(x, par)?;
            on_full();
            Ok((full, models.cheap.evaluate(x)?))
        };
        let outcomes: Vec<(Outcome, Outcome)> = match &models.batch {
            Some(batch) => {
                let full = batch.run(self.records.len(), &xs)?;
                full.iter().for_each(|_| on_full());
                let cheap = xs
                    .par_iter()
                    .map(|x| models.cheap.evaluate(x))
                    .collect::<Result<Vec<_>>>()?;
                full.into_iter().zip(cheap).collect()
            }
            None => {
                let threads = rayon::current_num_threads().max(1);
                let (together, alone) = xs.split_at(xs.len() - xs.len() % threads);
                let mut outcomes: Vec<(Outcome, Outcome)> = together
                    .par_iter()
                    .map(|x| both(x, Par::Seq))
                    .collect::<Result<_>>()?;
                for x in alone {
                    outcomes.push(both(x, all_threads())?);
                }
                outcomes
            }
        };
        let mut idx = vec![];
        for (((u, role, predicted), x), (full, cheap)) in us.into_iter().zip(xs).zip(outcomes) {
            idx.push(self.records.len());
            self.records.push(FullRecord {
                x,
                u,
                role,
                round,
                full,
                cheap,
                predicted,
                final_check: None,
            });
        }
        Ok(idx)
    }

    /// The correction at record `c` from the forward-difference records `steps[i]`.
    fn correction(&self, models: &Models, c: usize, steps: &[usize]) -> Correction {
        let full_names = models.full.constraint_names();
        let map: Vec<Option<usize>> = models
            .cheap
            .constraint_names()
            .iter()
            .map(|n| full_names.iter().position(|f| f == n))
            .collect();
        let delta = |k: usize| -> Vec<f64> {
            let r = &self.records[k];
            std::iter::once(r.full.objective - r.cheap.objective)
                .chain(map.iter().enumerate().map(|(j, m)| match m {
                    Some(f) => r.full.constraints[*f] - r.cheap.constraints[j],
                    None => 0.0,
                }))
                .collect()
        };
        let mut offset = delta(c);
        let center = self.records[c].u.clone();
        let mut gradient = vec![vec![0.0; center.len()]; offset.len()];
        for (i, &s) in steps.iter().enumerate() {
            let h = self.records[s].u[i] - center[i];
            for (g, (d, o)) in gradient.iter_mut().zip(delta(s).iter().zip(&offset)) {
                g[i] = (d - o) / h;
            }
        }
        // The margins only the final check evaluates on the full model (stability, reversal)
        // are corrected to zeroth order, by their discrepancy at the checked run nearest the
        // centre.
        let nearest = self
            .records
            .iter()
            .filter(|r| r.final_check.is_some())
            .min_by(|a, b| distance(&a.u, &center).total_cmp(&distance(&b.u, &center)));
        if let (Some(check), Some(r)) = (&models.final_check, nearest) {
            let names = check.constraint_names();
            let (cheap, done) = (&r.cheap, r.final_check.as_ref().expect("checked"));
            for (j, name) in models.cheap.constraint_names().iter().enumerate() {
                if let Some(f) = names.iter().position(|n| n == name)
                    && map[j].is_none()
                {
                    offset[1 + j] = done.constraints[f] - cheap.constraints[j];
                }
            }
        }
        Correction {
            center,
            offset,
            gradient,
        }
    }

    /// Runs the final check on record `k` (once: a stored check is reused); true when all its
    /// margins are ≥ 0.
    fn final_check(&mut self, models: &Models, k: usize) -> Result<bool> {
        let Some(check) = &models.final_check else {
            return Ok(true);
        };
        if self.records[k].final_check.is_none() {
            self.records[k].final_check = Some(check.evaluate(&self.records[k].x)?);
        }
        Ok(passes(
            self.records[k].final_check.as_ref().expect("just run"),
        ))
    }

    /// What failed in record `k`'s final check, if it ran and failed.
    fn check_failure(&self, models: &Models, k: usize) -> Option<String> {
        let check = self.records[k]
            .final_check
            .as_ref()
            .filter(|c| !passes(c))?;
        let names = models
            .final_check
            .as_ref()
            .map(|c| c.constraint_names())
            .unwrap_or_default();
        let failed: Vec<String> = names
            .iter()
            .zip(&check.constraints)
            .filter(|(_, m)| **m < 0.0)
            .map(|(n, m)| format!("{n} margin {m:.2}"))
            .collect();
        Some(format!(
            "the final check failed on the full model at run {k}: {}",
            failed.join(", ")
        ))
    }

    /// `reason` for ending unconfirmed at record `k`, with what failed in its final check.
    fn unconfirmed(&self, models: &Models, k: usize, reason: &str) -> Ending {
        Ending::Unconfirmed(match self.check_failure(models, k) {
            Some(f) => format!("{reason} ({f})"),
            None => reason.into(),
        })
    }

    /// True when the budget still holds `extra` runs, a round (n gradient runs and a proposal)
    /// and a final check.
    fn holds_round(&self, extra: usize) -> bool {
        self.full_evaluations() + extra + self.settings.lower.len() + 2 <= self.settings.full_budget
    }

    /// Ends the search at the incumbent, confirmed (`why`), if the final check passes. If it
    /// fails, the search goes on while the budget holds a round and another check (the failed
    /// margins now corrected at the incumbent, so the corrected surrogate trades objective for
    /// them): none; otherwise it ends unconfirmed. `by` is the run whose prediction validated
    /// the corrected surrogate (none when it is stationary at the incumbent).
    fn finish(&mut self, models: &Models, why: &str, by: Option<usize>) -> Result<Option<Ending>> {
        let k = self.incumbent.expect("a round has an incumbent");
        if self.final_check(models, k)? {
            self.validated_by = by;
            return Ok(Some(Ending::Confirmed(why.into())));
        }
        if self.holds_round(0) {
            return Ok(None);
        }
        let failure = self.check_failure(models, k).unwrap_or_default();
        Ok(Some(Ending::Unconfirmed(
            if why.starts_with(BUDGET_SPENT) {
                format!("{why}, but {failure}")
            } else {
                format!("{BUDGET_SPENT} for another round: {why}, but {failure}")
            },
        )))
    }

    /// Runs (or resumes) the search until it ends or `interrupt` is set, saving to `file` after
    /// every batch of full-model runs; `on_full` is called after each full-model run and
    /// `on_round` after each round.
    pub fn run(
        &mut self,
        models: &Models,
        file: Option<&Path>,
        interrupt: &AtomicBool,
        on_full: &(dyn Fn() + Sync),
        on_round: &dyn Fn(&MultiFidelity),
    ) -> Result<Run> {
        while self.end.is_none() {
            if interrupt.load(Ordering::SeqCst) {
                return Ok(Run::Interrupted);
            }
            match self.incumbent {
                None => self.begin(models, on_full)?,
                Some(c) => {
                    if self.round(models, c, file, interrupt, on_full)? == Run::Interrupted {
                        return Ok(Run::Interrupted);
                    }
                }
            }
            self.save(file)?;
            on_round(self);
        }
        Ok(Run::Ended)
    }

    /// Runs the starts on both models (the surrogate's own objective is each one's
    /// prediction) and takes the best on the full model as the incumbent.
    fn begin(&mut self, models: &Models, on_full: &(dyn Fn() + Sync)) -> Result<()> {
        let (lower, upper) = (&self.settings.lower, &self.settings.upper);
        let mut us: Vec<Vec<f64>> = vec![];
        for s in &self.starts {
            let u = to_unit(s, lower, upper);
            if !us.contains(&u) {
                us.push(u);
            }
        }
        let points = us.into_iter().map(|u| (u, Role::Start, None)).collect();
        let idx = self.run_points(models, points, on_full)?;
        for &k in &idx {
            let r = &mut self.records[k];
            r.predicted = Some(r.cheap.objective);
        }
        self.scale = idx
            .iter()
            .map(|&k| {
                let r = &self.records[k];
                r.full.objective.abs().max(r.cheap.objective.abs())
            })
            .fold(0.0, f64::max);
        if !(self.scale > 0.0) {
            self.scale = 1.0;
        }
        let merit = |k: usize| self.merit(&self.records[k].full);
        self.incumbent = idx
            .iter()
            .copied()
            .min_by(|&a, &b| merit(a).total_cmp(&merit(b)));
        Ok(())
    }

    /// One round from the incumbent `c`: gradient runs, the corrected surrogate's proposal, its
    /// full-model run, the step's verdict and, when it ends the search, the ending.
    fn round(
        &mut self,
        models: &Models,
        c: usize,
        file: Option<&Path>,
        interrupt: &AtomicBool,
        on_full: &(dyn Fn() + Sync),
    ) -> Result<Run> {
        let n = self.settings.lower.len();
        let tol = self.settings.tolerance;
        if !self.holds_round(0) {
            let end = if self.records[c].confirmed(tol) {
                self.finish(
                    models,
                    "full-model budget spent at a confirmed incumbent",
                    Some(c),
                )?
            } else {
                Some(self.unconfirmed(models, c, BUDGET_SPENT))
            };
            self.log_round_as(c, "", end, None, 0);
            return Ok(Run::Ended);
        }
        let uc = self.records[c].u.clone();
        let h = (0.5 * self.radius).min(0.1);
        let wanted: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let mut u = uc.clone();
                u[i] = if uc[i] + h <= 1.0 {
                    uc[i] + h
                } else {
                    uc[i] - h
                };
                u
            })
            .collect();
        let fresh: Vec<(Vec<f64>, Role, Option<f64>)> = wanted
            .iter()
            .filter(|u| !self.records.iter().any(|r| r.u == **u))
            .map(|u| (u.clone(), Role::Gradient, None))
            .collect();
        self.run_points(models, fresh, on_full)?;
        self.save(file)?;
        if interrupt.load(Ordering::SeqCst) {
            return Ok(Run::Interrupted);
        }
        let steps: Vec<usize> = wanted
            .iter()
            .map(|u| self.records.iter().position(|r| r.u == *u).expect("run"))
            .collect();
        let correction = self.correction(models, c, &steps);
        // A gradient run better on the full model than the incumbent is an accepted step (any
        // evaluated point of lower merit may become the incumbent), and the next round starts
        // there at the same radius, if the budget still holds that round. The margins only the
        // surrogate has in the rounds (stability, reversal) must hold at it on the corrected
        // surrogate, or else on the full model: the final check decides them for the best such
        // run, once, if the budget also holds the check.
        let at_c = self.merit(&self.records[c].outcome());
        // (run, its merit, whether the corrected surrogate clears its own margins there), best
        // first.
        let mut better: Vec<(usize, f64, bool)> = steps
            .iter()
            .filter_map(|&k| {
                let r = &self.records[k];
                let o = r.outcome();
                let m = self.merit(&o);
                (o.feasible && m < at_c).then(|| (k, m, correction.apply(&r.u, &r.cheap).feasible))
            })
            .collect();
        better.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut adopt = None;
        if let Some(&(k, _, cleared)) = better.first()
            && self.holds_round(0)
        {
            if cleared {
                adopt = Some((k, "moved to a gradient run"));
            } else if models.final_check.is_some() && self.holds_round(1) {
                let passed = self.final_check(models, k)?;
                self.save(file)?;
                if passed {
                    adopt = Some((k, "moved to a gradient run the full model checked"));
                }
            }
            if adopt.is_none() {
                adopt = better
                    .iter()
                    .find(|b| b.2)
                    .map(|b| (b.0, "moved to a gradient run"));
            }
        }
        if let Some((k, step)) = adopt {
            self.incumbent = Some(k);
            self.log_round_as(k, step, None, None, 0);
            return Ok(Run::Ended);
        }
        let (proposal, predicted, cheap_evaluations) =
            self.propose(models, &uc, correction.clone())?;
        let at_center = correction.apply(&uc, &self.records[c].cheap);
        let reduction = self.merit(&at_center) - self.merit(&predicted);
        let step = distance(&proposal, &uc);
        if step < 1e-6 || reduction <= 1e-9 {
            // The corrected surrogate, exact to first order here, sees no better point.
            let (end, label) = if self.records[c].outcome().feasible {
                let end =
                    self.finish(models, "the corrected surrogate sees no better point", None)?;
                (end, CHECK_FAILED)
            } else {
                self.radius *= 0.5;
                let end = (self.radius < self.settings.min_radius)
                    .then(|| self.unconfirmed(models, c, "no feasible point on the full model"));
                (end, "stationary")
            };
            self.log_round_as(c, label, end, None, cheap_evaluations);
            return Ok(Run::Ended);
        }
        let t = match self.records.iter().position(|r| r.u == proposal) {
            Some(t) => t,
            None => {
                let point = (proposal, Role::Proposal, Some(predicted.objective));
                let t = self.run_points(models, vec![point], on_full)?[0];
                self.save(file)?;
                t
            }
        };
        let ratio = (self.merit(&self.records[c].outcome())
            - self.merit(&self.records[t].outcome()))
            / reduction;
        let r = self.radius;
        let accepted = ratio > 0.0;
        if accepted {
            self.incumbent = Some(t);
            if ratio >= 0.75 && step >= 0.99 * r {
                self.radius = (2.0 * r).min(self.settings.max_radius);
            } else if ratio < 0.25 {
                self.radius = 0.5 * r;
            }
        } else {
            self.radius = 0.5 * r;
        }
        let incumbent = self.incumbent.expect("set");
        // The proposal ran as predicted: the corrected surrogate is right about this region.
        // Accepted inside the region, nothing better is predicted; rejected, what it predicted
        // beyond the incumbent is below its validated accuracy.
        let mut label = if accepted { "accepted" } else { "rejected" };
        let collapsed = "trust region collapsed: the corrected surrogate kept mispredicting";
        let end = if self.records[t].as_predicted(tol)
            && self.records[incumbent].outcome().feasible
            && (!accepted || step < 0.99 * r)
        {
            let end = self.finish(
                models,
                if accepted {
                    "the proposal inside the trust region ran as predicted"
                } else {
                    "the proposal ran as predicted and no better than the incumbent"
                },
                Some(t),
            )?;
            if end.is_none() {
                label = CHECK_FAILED;
            }
            end
        } else if self.radius < self.settings.min_radius {
            Some(if self.records[incumbent].confirmed(tol) {
                self.finish(
                    models,
                    "trust region collapsed at a confirmed incumbent",
                    Some(incumbent),
                )?
                .unwrap_or_else(|| Ending::Unconfirmed(collapsed.into()))
            } else {
                self.unconfirmed(models, incumbent, collapsed)
            })
        } else {
            None
        };
        self.log_round_as(incumbent, label, end, Some(ratio), cheap_evaluations);
        Ok(Run::Ended)
    }

    /// Logs a round labelled `step` (the ending's kind when it ends the search).
    fn log_round_as(
        &mut self,
        incumbent: usize,
        step: &str,
        end: Option<Ending>,
        ratio: Option<f64>,
        cheap_evaluations: usize,
    ) {
        let step = match &end {
            Some(Ending::Confirmed(_)) => "confirmed",
            Some(Ending::Unconfirmed(_)) => "unconfirmed",
            None => step,
        };
        self.cheap_evaluations += cheap_evaluations;
        self.rounds.push(RoundRecord {
            round: self.rounds.len() + 1,
            incumbent,
            radius: self.radius,
            step: step.into(),
            ratio,
            cheap_evaluations,
        });
        self.end = end;
    }

    /// The round's proposal: the best point of the corrected surrogate inside the trust region
    /// about `uc` (feasible if any is), by the argmin trust-region search; its corrected
    /// outcome (the prediction), and the search's evaluations.
    fn propose(
        &self,
        models: &Models,
        uc: &[f64],
        correction: Correction,
    ) -> Result<(Vec<f64>, Outcome, usize)> {
        let s = &self.settings;
        let r = self.radius;
        let lo: Vec<f64> = uc.iter().map(|u| (u - r).max(0.0)).collect();
        let hi: Vec<f64> = uc.iter().map(|u| (u + r).min(1.0)).collect();
        let (lower, upper) = (self.to_x(&lo), self.to_x(&hi));
        let region: Vec<Bound> = lower
            .iter()
            .zip(&upper)
            .map(|(&lower, &upper)| Bound {
                name: String::new(),
                lower,
                upper,
            })
            .collect();
        let mut starts = vec![self.to_x(uc)];
        starts.extend(halton(&region, s.cheap_starts));
        let inner = TrustRegion::new(
            InnerSettings {
                lower,
                upper,
                budget: s.cheap_budget,
                penalty: s.penalty,
                ..Default::default()
            },
            &starts,
        )?;
        let objective = Objective {
            evaluator: Box::new(Corrected {
                cheap: models.cheap.clone(),
                correction,
                lower: s.lower.clone(),
                upper: s.upper.clone(),
            }),
            on_evaluated: None,
        };
        let done = search(objective, inner, None, None, false)?;
        let found = &done.solver;
        let best = match found.top_feasible(1, 0.0).first() {
            Some(b) => *b,
            None => {
                let k = (0..found.records.len())
                    .min_by(|&a, &b| found.merit(a).total_cmp(&found.merit(b)))
                    .expect("the search evaluated its start");
                &found.records[k]
            }
        };
        Ok((
            to_unit(&best.x, &s.lower, &s.upper),
            best.outcome.clone(),
            found.records.len(),
        ))
    }
}
