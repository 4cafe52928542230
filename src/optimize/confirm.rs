//! The multi-fidelity main job (`magswim optimize`): the surrogate screens the whole space with
//! the trust-region search, the design and the screen's best distinct candidates run on the full
//! model, and trust-region model management ([`super::multifidelity`]) refines until the full
//! model confirms a design. Only a confirmed design is exported; an unconfirmed search writes its
//! report, exports nothing and fails, its runs kept for `--resume`.
use super::job::{Job, Opened, prepare_search};
use super::multifidelity::{
    BUDGET_SPENT, Ending, FullBatch, FullRecord, Models, MultiFidelity, Run, Settings,
};
use super::pareto::write as write_pareto;
use super::problem::{Evaluator, Outcome, RunLog, Studies, SwimmerProblem};
use super::report::{goal_name, objective_label, search_space};
use super::request::{Cluster, Request};
use super::search;
use super::slurm::{SlurmBatch, run_task};
use super::solver::Objective;
use crate::export::write_spec;
use crate::io::atomic::write_atomic;
use crate::model::ModelKind;
use crate::numerics::parallel::all_threads;
use crate::sim::SimStatus;
use crate::study::verify::{BOTH_MODELS, predict};
use anyhow::{Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// The search's state file in the output directory.
pub const STATE: &str = "multifidelity.json";

/// Set by Ctrl-C or SIGTERM: the search stops after the current batch of runs.
static INTERRUPT: AtomicBool = AtomicBool::new(false);

/// Installs the interrupt handler once (a second install is refused by the crate: harmless).
fn catch_interrupts() {
    let _ = ctrlc::set_handler(|| INTERRUPT.store(true, Ordering::SeqCst));
}

/// The screening's problem: the surrogate, failing once an interrupt is asked for, so that the
/// argmin search stops at its last checkpoint.
struct Interruptible(Arc<dyn Evaluator>);

impl Evaluator for Interruptible {
    fn constraint_names(&self) -> Vec<String> {
        self.0.constraint_names()
    }
    fn evaluate(&self, x: &[f64]) -> Result<Outcome> {
        if INTERRUPT.load(Ordering::SeqCst) {
            bail!("interrupted");
        }
        self.0.evaluate(x)
    }
}

/// The full-model problem of `surrogate`: without its expensive margins, or with them over
/// `check_cycles`, their runs side by side (the final check).
fn on_full_model(surrogate: &SwimmerProblem, check_cycles: Option<usize>) -> SwimmerProblem {
    let mut p = surrogate.clone();
    p.model = ModelKind::Full;
    if let Some(cycles) = check_cycles {
        p.par = all_threads();
        p.cycles = cycles;
    } else {
        p.stability = None;
        p.bidirectional = None;
    }
    p
}

/// One Slurm array task of a `--cluster slurm` search: the point of batch directory `dir` that
/// the task's index names, on the search's full-model problem ([`super::slurm`]).
pub fn evaluate_batch(args: &Request, dir: &std::path::Path) -> Result<()> {
    let (problem, _, _) = args.problem()?;
    run_task(&on_full_model(&problem, None), dir)
}

fn interrupted(out: &std::path::Path, full_runs: usize) -> anyhow::Error {
    anyhow::anyhow!(
        "interrupted after {full_runs} full-model runs; the search is saved in {}: continue it with the same command and --resume",
        out.display()
    )
}

/// Runs (or resumes) the multi-fidelity search of `args` in the opened directory.
pub fn run(args: &Request, opened: Opened) -> Result<Job> {
    catch_interrupts();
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
    let t0 = Instant::now();
    let surrogate: Arc<dyn Evaluator> = Arc::new(problem.clone());

    // Screening: the surrogate over the whole box.
    let (lower, upper) = problem.bounds();
    let (screen, checkpoint, bar) = prepare_search(
        args,
        &problem,
        (&names, &constraints),
        start.clone(),
        out.join("screen"),
        "screening on the surrogate {bar:30} {pos}/{len} evaluations · {elapsed}",
    )?;
    let counter = bar.clone();
    let objective = Objective {
        evaluator: Box::new(Interruptible(surrogate.clone())),
        on_evaluated: Some(Box::new(move || counter.inc(1))),
    };
    let screened = search(objective, screen, Some(checkpoint), None, false);
    bar.finish_and_clear();
    if INTERRUPT.load(Ordering::SeqCst) {
        return Err(interrupted(&out, 0));
    }
    let screened = screened?.solver;
    // The trade-off over the screening, written before the full model's turn.
    let pareto = args
        .pareto
        .then(|| {
            write_pareto(
                &out,
                &names,
                &constraints,
                &screened.records,
                (goal_name(&problem), "the surrogate's screening"),
            )
        })
        .transpose()?;
    let mut starts = vec![start];
    let mut picked = screened.top_feasible(args.top, 0.05);
    if picked.is_empty() {
        // No screened point meets the surrogate's expensive margins (stability, reversal),
        // which the full model checks itself before confirming: start from the fastest steady
        // points that meet the others, so the full model judges them rather than the surrogate.
        let plain = on_full_model(&problem, None).constraint_names().len();
        picked = screened.top(args.top, 0.05, |r| {
            r.outcome.status == Some(SimStatus::Steady)
                && r.outcome.constraints[..plain].iter().all(|&g| g >= 0.0)
        });
    }
    starts.extend(picked.iter().map(|r| r.x.clone()));

    // Confirmation: the full model decides.
    let file = out.join(STATE);
    let mut mf = match MultiFidelity::load(&file)? {
        Some(mut saved) => {
            // A larger budget continues a search that ended for want of one.
            if matches!(&saved.end, Some(Ending::Unconfirmed(why)) if why.starts_with(BUDGET_SPENT))
                && args.full_budget > saved.settings.full_budget
            {
                saved.end = None;
            }
            saved.settings.full_budget = args.full_budget;
            saved
        }
        None => {
            let mut s = Settings::new(lower, upper, args.full_budget);
            s.tolerance = args.confirm_tolerance;
            MultiFidelity::new(s, starts)?
        }
    };
    // The full model's runs are kept, so that the export reuses the confirmed design's run.
    let full_runs = RunLog::default();
    let models = Models {
        cheap: surrogate,
        full: Arc::new(SwimmerProblem {
            runs: Some(full_runs.clone()),
            ..on_full_model(&problem, None)
        }),
        final_check: (problem.stability.is_some() || problem.bidirectional.is_some()).then(|| {
            Arc::new(Studies(on_full_model(&problem, Some(args.check_cycles))))
                as Arc<dyn Evaluator>
        }),
        batch: match args.cluster {
            Cluster::Local => None,
            Cluster::Slurm { cpus } => Some(Arc::new(SlurmBatch {
                dir: out.join("slurm"),
                args: std::env::args().skip(1).collect(),
                cpus,
                runs: full_runs.clone(),
            }) as Arc<dyn FullBatch>),
        },
    };
    let bar = ProgressBar::new(args.full_budget as u64).with_style(
        ProgressStyle::with_template(
            "confirming on the full model {bar:30} {pos}/{len} runs · {elapsed} · {msg}",
        )
        .expect("valid template"),
    );
    bar.set_position(mf.full_evaluations() as u64);
    let objective = objective_label(&problem);
    bar.set_message(state_message(&mf, screened.records.len(), objective));
    let counter = bar.clone();
    let screen_evaluations = screened.records.len();
    let ran = mf.run(
        &models,
        Some(&file),
        &INTERRUPT,
        &move || counter.inc(1),
        &|s| bar.set_message(state_message(s, screen_evaluations, objective)),
    )?;
    bar.finish_and_clear();
    if ran == Run::Interrupted {
        return Err(interrupted(&out, mf.full_evaluations()));
    }
    let wall = t0.elapsed().as_secs_f64();
    let best = mf.best().expect("an ended search has an incumbent").clone();
    let mut summary = json!({
        "design": label,
        "fidelity": "multi",
        "variables": problem.variables,
        "constraints": constraints,
        "screen_evaluations": screen_evaluations,
        "round_evaluations": mf.cheap_evaluations,
        "full_model_runs": mf.full_evaluations(),
        "full_budget": args.full_budget,
        "rounds": mf.rounds.len(),
        "ending": mf.end,
        "confirm_tolerance": args.confirm_tolerance,
        "best": record_json(&names, &constraints, &best),
        "wall_s_this_run": wall,
        "resumed": args.resume,
        "magswim_version": env!("CARGO_PKG_VERSION"),
        "command": std::env::args().collect::<Vec<_>>().join(" "),
    });
    if let Some(p) = pareto {
        summary["pareto"] = p;
    }
    let confirmed = matches!(mf.end, Some(Ending::Confirmed(_)));
    if confirmed {
        let winner = problem.setup_at(&best.x);
        let kept = full_runs
            .lock()
            .expect("no evaluation panics holding the log")
            .iter()
            .find(|(x, _)| *x == best.x)
            .map(|(_, summary)| summary.clone());
        // Resumed in a new process, the confirmed run is not kept: run it again.
        let rerun: &[ModelKind] = match kept {
            Some(_) => &[ModelKind::Surrogate],
            None => &BOTH_MODELS,
        };
        let mut predictions = predict(&winner, rerun, args.cycles, all_threads())?;
        if let Some(summary) = kept {
            predictions.insert(ModelKind::Full.name().into(), summary);
        }
        let mut extra = serde_json::Map::new();
        extra.insert(
            "confirmation".into(),
            json!({
                "ending": mf.end,
                "full_model_runs": mf.full_evaluations(),
                "surrogate_evaluations": screen_evaluations + mf.cheap_evaluations,
                "full_blpc": best.full.objective,
                "validated_by": mf.validated_by.map(|k| json!({"run": k, "x": mf.records[k].x, "predicted_blpc": mf.records[k].predicted, "full_blpc": mf.records[k].full.objective})),
                "validation": validation(&mf),
                "tolerance": args.confirm_tolerance,
                "full_model_margins": margins_json(&constraints, &best.full),
                "final_check": best.final_check.as_ref().map(|o| margins_json(&models.final_check.as_ref().map(|c| c.constraint_names()).unwrap_or_default(), o)),
            }),
        );
        extra.insert(
            "optimization".into(),
            json!({"variables": summary["best"]["x"], "coil_max_mt": coil, "stability": problem.stability}),
        );
        let (dir, _) = write_spec(&winner, predictions, args.cycles, extra, &out.join("best"))?;
        summary["export"] = json!(dir);
    }
    write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let md = report(&problem, &names, &constraints, &mf, &summary)?;
    write_atomic(&out.join("report.md"), md.as_bytes())?;
    if !confirmed {
        bail!(
            "no design confirmed on the full model ({}); nothing exported. The runs are kept in {}: a larger --full-budget and --resume continue the search",
            match &mf.end {
                Some(Ending::Unconfirmed(why)) => why.as_str(),
                _ => "",
            },
            out.display()
        );
    }
    Ok(Job {
        out,
        summary,
        report: md,
    })
}

/// The progress bar's message: round, incumbent on both models, confirmation state.
fn state_message(s: &MultiFidelity, screen: usize, label: &str) -> String {
    let Some(b) = s.best() else {
        return format!("{screen} surrogate evaluations · running the starts");
    };
    format!(
        "round {} · {} surrogate evaluations · incumbent full {label} {:.4} ({:?}), predicted {} · {}",
        s.rounds.len() + 1,
        screen + s.cheap_evaluations,
        b.full.objective,
        b.full.status,
        b.predicted
            .map(|p| format!("{p:.4}"))
            .unwrap_or_else(|| "–".into()),
        match &s.end {
            Some(Ending::Confirmed(_)) => "confirmed",
            Some(Ending::Unconfirmed(_)) => "unconfirmed",
            None if b.confirmed(s.settings.tolerance) => "confirmable",
            None => "not yet confirmed",
        }
    )
}

/// A run's status as the result files write it.
fn status_text(o: &Outcome) -> String {
    o.status.map(|s| s.to_string()).unwrap_or_default()
}

/// How the corrected surrogate was validated about the incumbent.
fn validation(mf: &MultiFidelity) -> String {
    match mf.validated_by {
        Some(k) => {
            let r = &mf.records[k];
            format!(
                "the corrected surrogate predicted run {k} at {:.4} and the full model gave {:.4} (tolerance {:.0} %)",
                r.predicted.unwrap_or(f64::NAN),
                r.full.objective,
                100.0 * mf.settings.tolerance
            )
        }
        None => {
            "the corrected surrogate, exact to first order at the incumbent, sees no better point"
                .into()
        }
    }
}

fn margins_json(names: &[String], o: &Outcome) -> Value {
    Value::Object(
        names
            .iter()
            .zip(&o.constraints)
            .map(|(n, m)| (n.clone(), json!(m)))
            .collect(),
    )
}

fn record_json(names: &[String], constraints: &[String], r: &FullRecord) -> Value {
    json!({
        "x": names.iter().cloned().zip(r.x.iter().map(|v| json!(v))).collect::<serde_json::Map<String, Value>>(),
        "full_blpc": r.full.objective,
        "full_status": r.full.status,
        "surrogate_blpc": r.cheap.objective,
        "surrogate_status": r.cheap.status,
        "predicted_blpc": r.predicted,
        "full_margins": margins_json(&constraints[..r.full.constraints.len().min(constraints.len())], &r.full),
        "role": r.role,
        "round": r.round,
    })
}

/// The Markdown report: the ending, every full-model run beside the surrogate, the rounds.
fn report(
    problem: &SwimmerProblem,
    names: &[String],
    constraints: &[String],
    mf: &MultiFidelity,
    summary: &Value,
) -> Result<String> {
    let mut md = String::new();
    writeln!(
        md,
        "# magswim optimize: {} (multi-fidelity)\n",
        summary["design"].as_str().unwrap_or("")
    )?;
    writeln!(
        md,
        "Maximize {} over {}; constraints: {} (each margin ≥ 0) and a steady run. The surrogate screens ({} evaluations), the full model decides ({} runs of at most {}, {} rounds; {} surrogate evaluations in the rounds).\n",
        goal_name(problem),
        search_space(problem),
        constraints.join(", "),
        summary["screen_evaluations"],
        mf.full_evaluations(),
        mf.settings.full_budget,
        mf.rounds.len(),
        mf.cheap_evaluations,
    )?;
    let b = mf.best().expect("an ended search has an incumbent");
    let label = objective_label(problem);
    match &mf.end {
        Some(Ending::Confirmed(why)) => writeln!(
            md,
            "**Confirmed** ({why}): full-model {label} {:.4}, {}, every margin ≥ 0 on the full model; {}. Exported to {}.\n",
            b.full.objective,
            status_text(&b.full),
            validation(mf),
            summary["export"].as_str().unwrap_or("best/")
        )?,
        Some(Ending::Unconfirmed(why)) => writeln!(
            md,
            "**Not confirmed** ({why}); nothing exported. Best full-model run: {label} {:.4}, {}.\n",
            b.full.objective,
            status_text(&b.full)
        )?,
        None => {}
    }
    let check_text = |check: &Outcome| {
        check
            .constraints
            .iter()
            .zip(constraints.iter().skip(b.full.constraints.len()))
            .map(|(m, n)| format!("{n} margin {m:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some(check) = &b.final_check {
        writeln!(
            md,
            "Final check on the full model: {}.\n",
            check_text(check)
        )?;
    }
    writeln!(md, "## Full-model runs\n")?;
    let mut head = vec!["run".to_string(), "round".into(), "role".into()];
    head.extend(names.iter().cloned());
    head.extend([
        format!("surrogate {label}"),
        "predicted".into(),
        format!("full {label}"),
        "full status".into(),
        "feasible".into(),
        "final check".into(),
    ]);
    writeln!(md, "| {} |", head.join(" | "))?;
    writeln!(md, "|{}", "---|".repeat(head.len()))?;
    for (k, r) in mf.records.iter().enumerate() {
        let mut row = vec![
            k.to_string(),
            r.round.to_string(),
            format!("{:?}", r.role).to_lowercase(),
        ];
        row.extend(r.x.iter().map(|v| format!("{v:.4}")));
        row.push(format!("{:.4}", r.cheap.objective));
        row.push(
            r.predicted
                .map(|p| format!("{p:.4}"))
                .unwrap_or_else(|| "–".into()),
        );
        row.push(format!("{:.4}", r.full.objective));
        row.push(r.full.status.map(|s| format!("{s:?}")).unwrap_or_default());
        row.push(if r.full.feasible { "yes" } else { "no" }.into());
        row.push(
            r.final_check
                .as_ref()
                .map(check_text)
                .unwrap_or_else(|| "–".into()),
        );
        writeln!(md, "| {} |", row.join(" | "))?;
    }
    writeln!(
        md,
        "\n## Rounds\n\n| round | incumbent run | radius | step | ratio | surrogate evaluations |\n|---|---|---|---|---|---|"
    )?;
    for r in &mf.rounds {
        writeln!(
            md,
            "| {} | {} | {:.3} | {} | {} | {} |",
            r.round,
            r.incumbent,
            r.radius,
            r.step,
            r.ratio
                .map(|q| format!("{q:.2}"))
                .unwrap_or_else(|| "–".into()),
            r.cheap_evaluations
        )?;
    }
    Ok(md)
}
