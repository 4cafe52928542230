//! What the optimizer asks of a design point: an objective to maximize and constraint margins
//! that are ≥ 0 when satisfied, and the swimmer problem that answers with simulations.
use crate::design::{Bound, Design};
use crate::model::Model;
use crate::model::ModelKind;
use crate::numerics::parallel::Par;
use crate::params::{Parameter, describe};
use crate::setup::Setup;
use crate::sim::metrics::regime_margins;
use crate::sim::report::run_summary;
use crate::sim::{ReversalProtocol, RunOptions, SimStatus, Simulator};
use crate::study::reverse::reverse;
use crate::study::stability::stability;
use anyhow::Result;
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex};

/// One evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Value to maximize (blpc for a swimmer).
    pub objective: f64,
    /// Margins, one per [`Evaluator::constraint_names`]; ≥ 0 when satisfied.
    pub constraints: Vec<f64>,
    /// All margins ≥ 0 and, for a swimmer, a steady run.
    pub feasible: bool,
    /// Status of the run behind the numbers (none for problems that are not swimmers).
    pub status: Option<SimStatus>,
}

/// A problem the optimizer can evaluate at a point in physical units.
pub trait Evaluator: Send + Sync {
    /// Names of the constraint margins, in the order of [`Outcome::constraints`].
    fn constraint_names(&self) -> Vec<String>;
    /// Evaluates the point `x` (one value per variable, within the bounds).
    fn evaluate(&self, x: &[f64]) -> Result<Outcome>;
    /// Evaluates `x` with its runs' kernels on `par` (for a point evaluated alone, outside any
    /// parallel loop); by default as [`Evaluator::evaluate`].
    fn evaluate_on(&self, x: &[f64], par: Par) -> Result<Outcome> {
        let _ = par;
        self.evaluate(x)
    }
}

/// What a swimmer problem maximizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Goal {
    /// Body lengths per cycle along +x.
    Blpc,
    /// |blpc|, either direction (Table 1: the paper reports speeds).
    EitherWay,
    /// Speed along +x in mm/s (blpc × L̄ × frequency): what a lab sees, which rewards a larger
    /// frequency or a longer film where blpc does not.
    SpeedMmPerS,
}

/// Stability constraint: tilted starts about `axes` by `angles_deg` must settle within
/// `tolerance` of the untilted blpc (the margin of [`crate::study::stability`]).
#[derive(Debug, Clone, Serialize)]
pub struct StabilitySpec {
    pub axes: Vec<char>,
    pub angles_deg: Vec<f64>,
    pub tolerance: f64,
}

/// The swimmer design problem: maximize blpc of `base` with the variables set, subject to no
/// self-contact, a steady stroke that follows the field and propels, and optionally stability
/// against tilt and on-the-fly reversal.
#[derive(Debug, Clone)]
pub struct SwimmerProblem {
    /// The design and model every point starts from.
    pub base: Setup,
    /// The decision variables and their bounds.
    pub variables: Vec<Bound>,
    /// The parameter of each variable.
    pub parameters: Vec<Parameter>,
    pub model: ModelKind,
    pub cycles: usize,
    pub stability: Option<StabilitySpec>,
    /// Smallest accepted reversal completeness (−blpc after / blpc before), if asked for.
    pub bidirectional: Option<f64>,
    /// What is maximized.
    pub goal: Goal,
    /// Parallelism of each evaluation's runs: [`Par::Seq`] when the optimizer evaluates its
    /// points in parallel, parallel for a single check (its tilts and runs side by side).
    pub par: Par,
    /// If kept: the run summary ([`run_summary`]) of every evaluated point, so that an export
    /// does not run a point again.
    pub runs: Option<RunLog>,
}

/// Evaluated points and their run summaries.
pub type RunLog = Arc<Mutex<Vec<(Vec<f64>, serde_json::Value)>>>;

/// The studies of a swimmer problem alone (stability, reversal), as an evaluator: the expensive
/// margins, for a check of one design. Its objective is 0.
pub struct Studies(pub SwimmerProblem);

impl Evaluator for Studies {
    fn constraint_names(&self) -> Vec<String> {
        self.0.study_names()
    }
    fn evaluate(&self, x: &[f64]) -> Result<Outcome> {
        let (design, sim) = self.0.setup_at(x).resolve(self.0.model)?;
        let constraints = self.0.study_margins(&sim, &design, self.0.par)?;
        Ok(Outcome {
            objective: 0.0,
            feasible: constraints.iter().all(|&g| g >= 0.0),
            constraints,
            status: None,
        })
    }
}

/// Bound on |margin|: far from its boundary a margin carries no information, and capping it
/// keeps the local models of nearby points comparable.
const MARGIN_CAP: f64 = 10.0;

fn capped(m: f64) -> f64 {
    if m.is_nan() {
        -1.0
    } else {
        m.clamp(-MARGIN_CAP, MARGIN_CAP)
    }
}

impl SwimmerProblem {
    /// The parameters and values of point `x`.
    pub fn point(&self, x: &[f64]) -> Vec<(Parameter, f64)> {
        self.parameters
            .iter()
            .cloned()
            .zip(x.iter().copied())
            .collect()
    }

    /// Lower and upper bounds of the variables.
    pub fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.variables.iter().map(|v| (v.lower, v.upper)).unzip()
    }

    /// The setup of point `x`.
    pub fn setup_at(&self, x: &[f64]) -> Setup {
        self.base.with(&self.point(x))
    }

    /// Names of the margins of the studies beyond the run: stability, bidirectional (if asked).
    fn study_names(&self) -> Vec<String> {
        let mut n = vec![];
        if self.stability.is_some() {
            n.push("stability".into());
        }
        if self.bidirectional.is_some() {
            n.push("bidirectional".into());
        }
        n
    }

    /// The studies' margins of `design` on `sim`, run on `par`: stability against tilt and
    /// reversal.
    fn study_margins(&self, sim: &Model, design: &Design, par: Par) -> Result<Vec<f64>> {
        let mut margins = vec![];
        if let Some(s) = &self.stability {
            let st = stability(
                sim,
                design,
                &s.axes,
                &s.angles_deg,
                self.cycles,
                s.tolerance,
                par,
            )?;
            margins.push(capped(st.margin));
        }
        if let Some(min) = self.bidirectional {
            let at = self.cycles.max(2);
            let r = reverse(
                sim,
                design,
                (at, 2 * at),
                (ReversalProtocol::OnTheFly, 1),
                sim.thresholds().floppy_blpc,
                par,
            )?;
            // Not measured (the run ended before the switch) counts as violated, as NaN does.
            margins.push(capped(r.completeness.map_or(f64::NAN, |c| c - min)));
        }
        Ok(margins)
    }

    /// "l0_over_l=0.5500, aspect_ratio=1.0000" for point `x`.
    pub fn describe(&self, x: &[f64]) -> String {
        describe(&self.point(x), Some(4))
    }
}

impl Evaluator for SwimmerProblem {
    fn constraint_names(&self) -> Vec<String> {
        let mut n: Vec<String> = ["clearance", "steady", "follows_field", "propels"]
            .map(String::from)
            .to_vec();
        n.extend(self.study_names());
        n
    }

    /// Margins: clearance = min distance of non-adjacent parts / h − 1; steady, follows_field
    /// and propels from [`regime_margins`]; stability and bidirectional as in their studies.
    /// The runs use [`SwimmerProblem::par`].
    fn evaluate(&self, x: &[f64]) -> Result<Outcome> {
        self.evaluate_on(x, self.par)
    }

    fn evaluate_on(&self, x: &[f64], par: Par) -> Result<Outcome> {
        let setup = self.setup_at(x);
        let (design, sim) = setup.resolve(self.model)?;
        let th = sim.thresholds();
        let run = RunOptions {
            cycles: self.cycles,
            par,
            ..Default::default()
        };
        let out = sim.simulate(&design, &run)?;
        if let Some(log) = &self.runs {
            let summary = run_summary(&setup.label(), &design, sim.name(), &out, self.cycles);
            log.lock()
                .expect("no evaluation panics holding the log")
                .push((x.to_vec(), summary));
        }
        let m = &out.metrics;
        let r = regime_margins(m, th);
        let mut constraints = vec![
            capped(m.min_clearance_over_h),
            capped(r.steady),
            capped(r.follows_field),
            capped(r.propels),
        ];
        constraints.extend(self.study_margins(&sim, &design, par)?);
        let stopped = matches!(out.status, SimStatus::Diverged);
        let objective = if m.blpc.is_finite() && !stopped {
            match self.goal {
                Goal::Blpc => m.blpc,
                Goal::EitherWay => m.blpc.abs(),
                Goal::SpeedMmPerS => m.speed_mm_per_s,
            }
        } else {
            0.0
        };
        Ok(Outcome {
            objective,
            feasible: out.status == SimStatus::Steady && constraints.iter().all(|&g| g >= 0.0),
            constraints,
            status: Some(out.status),
        })
    }
}
