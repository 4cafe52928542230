//! Table 1 by search: a swimmer's best steady speed |blpc| (either direction, as the paper
//! reports it) over the paper's Mn × Fn range, found by the
//! optimizer's trust-region search (src/optimize) over the two numbers instead of read off a
//! grid. Seeded with the best points of a map (the surrogate's for the full model) and a Halton
//! start; resumable through its checkpoint.
use crate::design::Bound;
use crate::model::ModelKind;
use crate::optimize::checkpoint::FileCheckpoint;
use crate::optimize::halton::halton;
use crate::optimize::problem::{Evaluator, Goal, SwimmerProblem};
use crate::optimize::search;
use crate::optimize::solver::{Objective, Settings, TrustRegion};
use crate::params::Parameter;
use crate::setup::Setup;
use crate::sim::SimStatus;
use anyhow::{Result, bail};
use std::path::Path;

/// The paper's range of the maps (SPEC): Mn ∈ [0, 500], Fn ∈ [5, 30].
pub const MN_RANGE: (f64, f64) = (0.0, 500.0);
pub const FN_RANGE: (f64, f64) = (5.0, 30.0);

/// Halton points of the global start besides the seeds: six spread the start over the whole
/// Mn × Fn box (about 0.4 of each range apart) and leave most of a small budget to the local
/// search from the best of them.
const STARTS: usize = 6;

/// What a search found: its best feasible point as (|blpc|, Mn, Fn), if any, and how many
/// points it evaluated and found steady.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found {
    pub best: Option<(f64, f64, f64)>,
    pub evaluations: usize,
    pub steady: usize,
}

/// Searches the design at `design` on `model` for its best steady |blpc| over Mn ∈ [`MN_RANGE`]
/// × Fn ∈ `fn_range` (the paper's [`FN_RANGE`], or it converted to other units), from the
/// (Mn, Fn) `seeds` and a Halton start, within `budget` evaluations of `cycles` cycles, with
/// its checkpoint in `dir` (an unfinished search continues). Feasible points are steady, clear
/// of self-contact, propelling and following the field (the optimizer's margins, without
/// stability or reversal).
pub fn best_by_search(
    model: ModelKind,
    design: &Path,
    fn_range: (f64, f64),
    seeds: &[(f64, f64)],
    budget: usize,
    cycles: usize,
    dir: &Path,
) -> Result<Found> {
    let bound = |name: &str, (lower, upper): (f64, f64)| Bound {
        name: name.into(),
        lower,
        upper,
    };
    let problem = SwimmerProblem {
        base: Setup::load(design, &[], &[model])?,
        variables: vec![bound("mn", MN_RANGE), bound("fn", fn_range)],
        parameters: vec![Parameter::Mn, Parameter::Fn],
        model,
        cycles,
        stability: None,
        bidirectional: None,
        goal: Goal::EitherWay,
        par: crate::numerics::parallel::Par::Seq,
        runs: None,
    };
    let inside = |v: f64, (lo, hi): (f64, f64)| v.clamp(lo, hi);
    let mut starts: Vec<Vec<f64>> = seeds
        .iter()
        .map(|&(mn, fn_)| vec![inside(mn, MN_RANGE), inside(fn_, fn_range)])
        .collect();
    starts.extend(halton(&problem.variables, STARTS));
    let settings = Settings {
        lower: vec![MN_RANGE.0, fn_range.0],
        upper: vec![MN_RANGE.1, fn_range.1],
        budget,
        ..Default::default()
    };
    let checkpoint = FileCheckpoint {
        dir: dir.to_path_buf(),
        variables: vec!["mn".into(), "fn".into()],
        constraints: problem.constraint_names(),
        budget,
    };
    std::fs::create_dir_all(dir)?;
    let objective = Objective {
        evaluator: Box::new(problem),
        on_evaluated: None,
    };
    let solver = TrustRegion::new(settings, &starts)?;
    let done = search(objective, solver, Some(checkpoint), None, false)?;
    if done.interrupted {
        bail!("the search in {} was interrupted", dir.display());
    }
    let s = &done.solver;
    Ok(Found {
        best: s
            .top_feasible(1, 0.0)
            .first()
            .map(|r| (r.outcome.objective, r.x[0], r.x[1])),
        evaluations: s.records.len(),
        steady: s
            .records
            .iter()
            .filter(|r| r.outcome.status == Some(SimStatus::Steady))
            .count(),
    })
}
