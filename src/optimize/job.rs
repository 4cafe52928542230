//! The main job: search (or resume), verify the best candidates, export the winner, and write
//! the summary and the report; the multi-fidelity search's own steps are in [`super::confirm`].
use super::baseline::baseline;
use super::checkpoint::FileCheckpoint;
use super::halton::halton;
use super::pareto::write as write_pareto;
use super::problem::Evaluator;
use super::problem::SwimmerProblem;
use super::report::{goal_name, margins, report};
use super::request::{Fidelity, Request, Space};
use super::search;
use super::solver::{Objective, OptState, Settings, TrustRegion};
use crate::design::Design;
use crate::error::InputError;
use crate::export::write_spec;
use crate::io::atomic::write_atomic;
use crate::io::lock::DirLock;
use crate::model::ModelKind;
use crate::numerics::parallel::all_threads;
use crate::plot::write_parity;
use crate::setup::Setup;
use crate::study::verify::{VerifyRow, agreement, predict, verify};
use anyhow::{Context, Result, bail};
use argmin::core::checkpointing::Checkpoint;
use argmin::core::observers::Observe;
use argmin::core::{Error, KV};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{Value, json};
use std::path::PathBuf;
use std::time::Instant;

/// What a finished search wrote.
#[derive(Debug, Clone)]
pub struct Job {
    /// The output directory.
    pub out: PathBuf,
    /// summary.json.
    pub summary: Value,
    /// report.md.
    pub report: String,
}

/// Updates the progress bar's message each iteration.
struct Progress(ProgressBar);

impl Observe<OptState> for Progress {
    fn observe_iter(&mut self, state: &OptState, kv: &KV) -> Result<(), Error> {
        let get = |k: &str| kv.get(k).and_then(|v| v.get_float()).unwrap_or(f64::NAN);
        let best = get("best_feasible");
        self.0.set_message(format!(
            "iter {} · search {} · radius {:.3} · best feasible blpc {}",
            argmin::core::State::get_iter(state) + 1,
            kv.get("search").and_then(|v| v.get_uint()).unwrap_or(0),
            get("radius"),
            if best.is_finite() {
                format!("{best:.4}")
            } else {
                "none yet".into()
            }
        ));
        Ok(())
    }
}

/// A search's problem and its output directory, locked, with problem.json written.
pub struct Opened {
    pub problem: SwimmerProblem,
    pub coil: f64,
    pub design: Design,
    pub out: PathBuf,
    pub label: String,
    pub names: Vec<String>,
    pub constraints: Vec<String>,
    _lock: DirLock,
}

impl Opened {
    /// The design's own value of each variable (the middle of its bounds if it has none).
    pub fn start(&self) -> Vec<f64> {
        let p = &self.problem;
        p.variables
            .iter()
            .zip(&p.parameters)
            .map(|(v, q)| q.value(&self.design).unwrap_or(0.5 * (v.lower + v.upper)))
            .collect()
    }
}

/// Builds the problem of `args`, locks its output directory and writes problem.json; a
/// directory holding a search (`state`) is refused unless resumed with the same inputs and
/// settings.
fn open(args: &Request, state: &str) -> Result<Opened> {
    let (problem, coil, design) = args.problem()?;
    let label = problem.base.label();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("optimize-{label}")));
    let names: Vec<String> = problem.variables.iter().map(|v| v.name.clone()).collect();
    let constraints = problem.constraint_names();
    let described = json!({
        "design": problem.base.path,
        "model": args.model.name(),
        "fidelity": format!("{:?}", args.fidelity).to_lowercase(),
        "objective": args.goal,
        "space": format!("{:?}", args.space).to_lowercase(),
        "confirm_tolerance": (args.fidelity == Fidelity::Multi).then_some(args.confirm_tolerance),
        "check_cycles": (args.fidelity == Fidelity::Multi).then_some(args.check_cycles),
        "variables": problem.variables,
        "constraints": constraints,
        "coil_max_mt": (args.space == Space::Lab).then_some(coil),
        "stability": problem.stability,
        "bidirectional_min_completeness": problem.bidirectional,
        "cycles": args.cycles,
        "fn": args.fn_,
        "set": args.set,
        "starts": args.starts,
        "searches": args.searches,
        "inputs": problem.base.inputs(),
    });
    let lock = DirLock::acquire(&out, "--out")?;
    let problem_file = out.join("problem.json");
    if out.join(state).exists() {
        if !args.resume {
            bail!(InputError::invalid(
                "--out",
                format!(
                    "{} holds a search: pass --resume to continue it, or choose another --out",
                    out.display()
                )
            ));
        }
        let before: Value = serde_json::from_slice(&std::fs::read(&problem_file)?)
            .with_context(|| format!("reading {}", problem_file.display()))?;
        if before["inputs"] != described["inputs"] {
            let changed: Vec<&str> = described["inputs"]
                .as_object()
                .into_iter()
                .flatten()
                .filter(|(p, h)| before["inputs"].get(p.as_str()) != Some(h))
                .map(|(p, _)| p.as_str())
                .collect();
            bail!(InputError::invalid(
                "--resume",
                format!(
                    "{}: inputs changed since the search started: {}; search into a new directory",
                    out.display(),
                    if changed.is_empty() {
                        "the set of input files".to_string()
                    } else {
                        changed.join(", ")
                    }
                )
            ));
        }
        if before != described {
            bail!(InputError::invalid(
                "--resume",
                format!(
                    "{} was searched with other settings: {before}",
                    out.display()
                )
            ));
        }
    }
    write_atomic(
        &problem_file,
        serde_json::to_string_pretty(&described)?.as_bytes(),
    )?;
    Ok(Opened {
        problem,
        coil,
        design,
        out,
        label,
        names,
        constraints,
        _lock: lock,
    })
}

/// Runs the search of `args` (or resumes it), exports the winner, and writes the summary and
/// report into the output directory: multi-fidelity ([`super::confirm`]) or on one model.
pub fn run(args: &Request) -> Result<Job> {
    match args.fidelity {
        Fidelity::Multi => super::confirm::run(args, open(args, super::confirm::STATE)?),
        Fidelity::Single => single(args, open(args, "checkpoint.bin")?),
    }
}

/// The trust-region search of `args` over the problem's box, from `start` and a Halton spread,
/// checkpointed in `dir` (variable and margin names), with a progress bar of `template`
/// positioned at the checkpoint's evaluations.
pub(super) fn prepare_search(
    args: &Request,
    problem: &SwimmerProblem,
    (names, constraints): (&[String], &[String]),
    start: Vec<f64>,
    dir: PathBuf,
    template: &str,
) -> Result<(TrustRegion, FileCheckpoint, ProgressBar)> {
    let mut starts = vec![start];
    starts.extend(halton(&problem.variables, args.starts));
    let (lower, upper) = problem.bounds();
    let settings = Settings {
        lower,
        upper,
        budget: args.budget,
        searches: args.searches,
        ..Default::default()
    };
    let solver = TrustRegion::new(settings, &starts)?;
    std::fs::create_dir_all(&dir)?;
    let checkpoint = FileCheckpoint {
        dir,
        variables: names.to_vec(),
        constraints: constraints.to_vec(),
        budget: args.budget,
    };
    let bar = ProgressBar::new(args.budget as u64)
        .with_style(ProgressStyle::with_template(template).expect("valid template"));
    if let Some((s, _)) = checkpoint.load()? {
        bar.set_position(s.records.len() as u64);
    }
    Ok((solver, checkpoint, bar))
}

/// The search on one model: search (or resume), verify the best candidates if asked, export.
fn single(args: &Request, opened: Opened) -> Result<Job> {
    let start = opened.start();
    let Opened {
        problem,
        coil,
        out,
        label,
        names,
        constraints,
        ..
    } = opened;
    let (solver, checkpoint, bar) = prepare_search(
        args,
        &problem,
        (&names, &constraints),
        start,
        out.clone(),
        "{bar:30} {pos}/{len} evaluations · {elapsed} · {msg}",
    )?;
    let counter = bar.clone();
    let objective = Objective {
        evaluator: Box::new(problem.clone()),
        on_evaluated: Some(Box::new(move || counter.inc(1))),
    };
    let t0 = Instant::now();
    let done = search(
        objective,
        solver,
        Some(checkpoint),
        Some(Box::new(Progress(bar.clone()))),
        true,
    )?;
    bar.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();
    let s = &done.solver;
    if done.interrupted {
        bail!(
            "interrupted after {} evaluations; the search is checkpointed in {}: continue it with the same command and --resume",
            s.records.len(),
            out.display()
        );
    }
    let top = s.top_feasible(args.top, 0.05);
    let count = |p| s.records.iter().filter(|r| r.phase == p).count();
    let mut summary = json!({
        "design": label,
        "model": args.model.name(),
        "variables": problem.variables,
        "constraints": constraints,
        "evaluations": s.records.len(),
        "global_start_evaluations": count(crate::optimize::solver::Phase::Start),
        "iterations": done.iterations,
        "termination": done.termination,
        "search_s": s.elapsed_s,
        "wall_s_this_run": wall,
        "resumed": args.resume,
        "feasible_evaluations": s.records.iter().filter(|r| r.outcome.feasible).count(),
        "magswim_version": env!("CARGO_PKG_VERSION"),
        "command": std::env::args().collect::<Vec<_>>().join(" "),
    });
    if args.pareto {
        let source = format!("{} evaluations", args.model.name());
        summary["pareto"] = write_pareto(
            &out,
            &names,
            &constraints,
            &s.records,
            (goal_name(&problem), &source),
        )?;
    }
    let Some(best) = top.first() else {
        write_atomic(
            &out.join("summary.json"),
            serde_json::to_string_pretty(&summary)?.as_bytes(),
        )?;
        bail!(
            "no feasible design in {} evaluations (see {}/evaluations.csv for the margins); widen the bounds or relax the constraints",
            s.records.len(),
            out.display()
        );
    };
    summary["best"] = json!({
        "x": names.iter().cloned().zip(best.x.iter().map(|v| json!(v))).collect::<serde_json::Map<String, Value>>(),
        "blpc": best.outcome.objective,
        "status": best.outcome.status,
        "margins": margins(&constraints, best),
        "evaluation": s.records.iter().position(|r| std::ptr::eq(r, *best)),
    });
    let mut verification = None;
    if args.verify {
        let cases: Vec<(String, Setup)> = top
            .iter()
            .map(|r| (problem.describe(&r.x), problem.setup_at(&r.x)))
            .collect();
        let rows = verify(&cases, args.cycles)?;
        let agreement = agreement(&rows);
        let order = |key: fn(&VerifyRow) -> f64| {
            let mut i: Vec<usize> = (0..rows.len()).collect();
            i.sort_by(|&a, &b| key(&rows[b]).total_cmp(&key(&rows[a])));
            i
        };
        let held = order(|r| r.surrogate_blpc) == order(|r| r.full_blpc);
        let pairs: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (r.surrogate_blpc, r.full_blpc))
            .collect();
        write_parity(
            &pairs,
            &format!("{label}: optimizer's best candidates"),
            &out.join("parity"),
        )?;
        summary["verification"] =
            json!({"rows": rows, "agreement": agreement, "ranking_held": held});
        verification = Some((rows, held));
    }
    if let Some(dir) = &args.baseline {
        summary["baseline"] = baseline(&problem, dir)?;
    }
    let mut extra = serde_json::Map::new();
    extra.insert(
        "constraint_margins".into(),
        Value::Object(margins(&constraints, best)),
    );
    extra.insert(
        "optimization".into(),
        json!({"variables": summary["best"]["x"], "evaluations": s.records.len(), "budget": args.budget, "coil_max_mt": coil, "stability": problem.stability, "termination": done.termination}),
    );
    // The winner's runs: from the verification (it is its first case) or the surrogate alone.
    let winner = problem.setup_at(&best.x);
    let predictions = match &verification {
        Some((rows, _)) => rows[0].predictions.clone(),
        None => predict(&winner, &[ModelKind::Surrogate], args.cycles, all_threads())?,
    };
    let (best_dir, _) = write_spec(&winner, predictions, args.cycles, extra, &out.join("best"))?;
    summary["export"] = json!(best_dir);
    write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let md = report(
        &problem,
        &summary,
        &top,
        &constraints,
        verification.as_ref(),
    )?;
    write_atomic(&out.join("report.md"), md.as_bytes())?;
    Ok(Job {
        out,
        summary,
        report: md,
    })
}
