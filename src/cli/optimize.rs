//! `magswim optimize`: the fastest design that stays steady, stable and clear of itself, found
//! on the surrogate, optionally verified on the full model, and exported as a lab specification.
use super::export::{VerifyModel, write_spec};
use super::stability::{parse_angles, parse_axes};
use super::{DesignArgs, Model, design_label, parameter_value};
use crate::design::{Bound, Design};
use crate::error::{InputError, check_count};
use crate::io::atomic::write_atomic;
use crate::optimize::checkpoint::FileCheckpoint;
use crate::optimize::problem::{Evaluator, StabilitySpec, SwimmerProblem};
use crate::optimize::search;
use crate::optimize::solver::{Objective, OptState, Record, Settings, TrustRegion};
use crate::plot::write_parity;
use crate::study::verify::{VerifyRow, predict, verify};
use crate::sweep::run::{column, read_rows};
use anyhow::{Context, Result, bail};
use argmin::core::checkpointing::Checkpoint;
use argmin::core::observers::Observe;
use argmin::core::{Error, KV};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// The design optimized when none is given: the carangiform-like film, the paper's only swimmer
/// that is stable against tilt on every axis, bi-directional and free of self-contact over its
/// whole map (SPEC, Table 1), so its optimum is a usable swimmer rather than a regime edge.
pub const DEFAULT_DESIGN: &str = "designs/carangiform.toml";

/// Largest field when neither the flag nor the design file says: 20 mT, the field of the
/// paper's L0/L study (SPEC: maps over L0/L × Fn at a field of 20 mT).
const DEFAULT_COIL_MAX_MT: f64 = 20.0;

#[derive(Debug, Args)]
pub struct OptimizeArgs {
    /// Design to start from (default designs/carangiform.toml).
    pub design: Option<PathBuf>,
    /// Model that evaluates the candidates.
    #[arg(long, value_enum, default_value = "surrogate")]
    pub model: Model,
    /// Rerun the best feasible candidates on the full model and compare.
    #[arg(long, value_enum)]
    pub verify: Option<VerifyModel>,
    /// Candidates to verify (distinct feasible points, fastest first).
    #[arg(long, default_value_t = 3)]
    pub top: usize,
    /// Most evaluations, the global start included.
    #[arg(long, default_value_t = 150)]
    pub budget: usize,
    /// Output directory (default optimize-<design>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the search checkpointed in --out (a larger --budget extends it).
    #[arg(long)]
    pub resume: bool,
    /// Decision variable NAME=LOWER:UPPER (repeatable): l0_over_l, aspect_ratio, field_mt,
    /// frequency_hz, direction_deg.K.PLANE or a dotted design path. Replaces the design file's
    /// [optimize] bound of that name; without either: l0_over_l=0.1:1, aspect_ratio=1:8,
    /// field_mt=2:COIL_MAX.
    #[arg(long, value_name = "NAME=LO:HI")]
    pub vary: Vec<String>,
    /// Largest field amplitude the coils give [mT] (default: the design's [optimize]
    /// coil_max_mt, else 20).
    #[arg(long)]
    pub coil_max_mt: Option<f64>,
    /// Axes of the stability constraint (x roll, y pitch, z yaw), or "none". Roll is left out
    /// by default: for a film magnetized along x under a field in the x–z plane, roll about x
    /// turns the stroke plane without any magnetic restoring torque (the field cannot twist a
    /// moment about its own axis), and the surrogate keeps a rolled carangiform rolled.
    #[arg(long, default_value = "yz")]
    pub stability_axes: String,
    /// Tilt angles of the stability constraint [deg]: a comma list or FROM:TO:STEP.
    #[arg(long, default_value = "45,90")]
    pub stability_angles: String,
    /// Relative tolerance of the stability constraint.
    #[arg(long, default_value_t = 0.1)]
    pub stability_tolerance: f64,
    /// Require on-the-fly reversal with at least this completeness (−blpc after/before).
    #[arg(long, value_name = "MIN")]
    pub bidirectional: Option<f64>,
    /// Points of the global start (a Halton sequence over the bounds), besides the design.
    #[arg(long, default_value_t = 40)]
    pub starts: usize,
    /// Most local searches, from the best distinct starts in turn, while the budget lasts.
    #[arg(long, default_value_t = 8)]
    pub searches: usize,
    /// Cycles per evaluation.
    #[arg(long, default_value_t = 5)]
    pub cycles: usize,
    /// Fluid number Fn held during the search (sets the viscosity; default: the design's).
    #[arg(long = "fn")]
    pub fn_: Option<f64>,
    /// Overrides: path.in.file=value, surrogate.key=value, full.key=value.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// A sweep directory over the same variables (columns set_<name>) to compare with: its
    /// fastest steady points are checked against the same constraints until one passes.
    #[arg(long, value_name = "SWEEP_DIR")]
    pub baseline: Option<PathBuf>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `NAME=LO:HI`.
fn parse_vary(text: &str) -> Result<Bound, InputError> {
    let bad = || InputError::invalid("--vary", format!("{text:?}: expected NAME=LOWER:UPPER"));
    let (name, range) = text.split_once('=').ok_or_else(bad)?;
    let (lo, hi) = range.split_once(':').ok_or_else(bad)?;
    Ok(Bound {
        name: name.trim().to_string(),
        lower: lo.trim().parse().map_err(|_| bad())?,
        upper: hi.trim().parse().map_err(|_| bad())?,
    })
}

/// Radical inverse of `i` in base `b` (the Halton sequence's coordinate).
fn radical_inverse(mut i: usize, b: usize) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= b as f64;
        r += f * (i % b) as f64;
        i /= b;
    }
    r
}

/// Points 1..=count of the Halton sequence in the box of `vars`.
fn halton(vars: &[Bound], count: usize) -> Vec<Vec<f64>> {
    const PRIMES: [usize; 12] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37];
    (1..=count)
        .map(|i| {
            vars.iter()
                .enumerate()
                .map(|(k, v)| v.lower + radical_inverse(i, PRIMES[k]) * (v.upper - v.lower))
                .collect()
        })
        .collect()
}

/// Base arguments, variables and coil limit, all checked, and the base design.
fn problem(args: &OptimizeArgs) -> Result<(SwimmerProblem, f64, Design)> {
    check_count("--budget", args.budget, 1, 100_000)?;
    check_count("--top", args.top, 1, 100)?;
    check_count("--cycles", args.cycles, 2, 1000)?;
    check_count("--starts", args.starts, 0, 10_000)?;
    check_count("--searches", args.searches, 1, 100)?;
    if !(args.stability_tolerance > 0.0 && args.stability_tolerance <= 10.0) {
        bail!(InputError::range(
            "--stability-tolerance",
            args.stability_tolerance,
            "(0, 10]"
        ));
    }
    if let Some(b) = args.bidirectional {
        if !(b > 0.0 && b <= 2.0) {
            bail!(InputError::range("--bidirectional", b, "(0, 2]"));
        }
    }
    let base = DesignArgs {
        fn_: args.fn_,
        set: args.set.clone(),
        ..DesignArgs::new(
            args.design
                .clone()
                .unwrap_or_else(|| PathBuf::from(DEFAULT_DESIGN)),
            args.model,
        )
    };
    let (design, _) = base.load()?;
    let space = design.optimize.clone().unwrap_or_default();
    let coil = args
        .coil_max_mt
        .or(space.coil_max_mt)
        .unwrap_or(DEFAULT_COIL_MAX_MT);
    if !(coil > 0.0 && coil <= 10_000.0) {
        bail!(InputError::range("--coil-max-mt", coil, "(0, 10000] mT"));
    }
    let mut vars = space.vary.clone();
    for v in &args.vary {
        let b = parse_vary(v)?;
        vars.retain(|o| o.name != b.name);
        vars.push(b);
    }
    if vars.is_empty() {
        vars = vec![
            Bound {
                name: "l0_over_l".into(),
                lower: 0.1,
                upper: 1.0,
            },
            Bound {
                name: "aspect_ratio".into(),
                lower: 1.0,
                upper: 8.0,
            },
            Bound {
                name: "field_mt".into(),
                lower: 2.0,
                upper: coil,
            },
        ];
    }
    if vars.len() > 12 {
        bail!(InputError::invalid(
            "--vary",
            "at most 12 decision variables"
        ));
    }
    for v in &vars {
        let field = format!("--vary {}", v.name);
        DesignArgs::check_parameter(&v.name, &field)?;
        if !(v.lower.is_finite() && v.upper.is_finite() && v.lower < v.upper) {
            bail!(InputError::invalid(
                field,
                format!(
                    "bounds {}:{} must be finite with lower < upper",
                    v.lower, v.upper
                )
            ));
        }
        if v.name == "mn" {
            bail!(InputError::invalid(
                field,
                "vary field_mt instead: the coil limit is on the field"
            ));
        }
        if v.name == "field_mt" && v.upper > coil {
            bail!(InputError::range(
                format!("{field} upper bound"),
                v.upper,
                format!("at most the coil maximum {coil} mT (--coil-max-mt)")
            ));
        }
    }
    if !vars.iter().any(|v| v.name == "field_mt") && design.field.amplitude_mt > coil {
        bail!(InputError::range(
            "field.amplitude_mt",
            design.field.amplitude_mt,
            format!("at most the coil maximum {coil} mT (--coil-max-mt)")
        ));
    }
    let stability = if args.stability_axes == "none" {
        None
    } else {
        let axes = parse_axes(&args.stability_axes, "--stability-axes")?;
        let angles = parse_angles(&args.stability_angles, "--stability-angles")?;
        Some(StabilitySpec {
            axes,
            angles_deg: angles,
            tolerance: args.stability_tolerance,
        })
    };
    let least = args.starts + 1 + 2 * vars.len() + 1;
    if args.budget < least {
        bail!(InputError::range(
            "--budget",
            args.budget as f64,
            format!(
                "at least {least}: the global start ({} points) and one iteration ({})",
                args.starts + 1,
                2 * vars.len() + 1
            )
        ));
    }
    let p = SwimmerProblem {
        base,
        variables: vars,
        model: args.model,
        cycles: args.cycles,
        stability,
        bidirectional: args.bidirectional,
    };
    // Every bound must give a design that loads: each variable at each bound, the others at
    // the middle of theirs.
    let mid: Vec<f64> = p
        .variables
        .iter()
        .map(|v| 0.5 * (v.lower + v.upper))
        .collect();
    for (i, v) in p.variables.iter().enumerate() {
        for bound in [v.lower, v.upper] {
            let mut x = mid.clone();
            x[i] = bound;
            p.args_at(&x).load().map_err(|e| {
                InputError::invalid(format!("--vary {}", v.name), format!("at {bound}: {e:#}"))
            })?;
        }
    }
    Ok((p, coil, design))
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

/// The sweep in `dir`: its point count, and its fastest steady point that satisfies every
/// constraint of `problem` (checked in order of blpc), with the number of checks it took.
fn baseline(problem: &SwimmerProblem, dir: &std::path::Path) -> Result<Value> {
    let (header, rows) = read_rows(&dir.join("results.csv"), false)
        .with_context(|| format!("{} is not a finished sweep directory", dir.display()))?;
    let col = |n: &str| column(&header, n, "--baseline");
    let vars: Vec<usize> = problem
        .variables
        .iter()
        .map(|v| col(&format!("set_{}", v.name)))
        .collect::<Result<_, _>>()?;
    let (ib, is) = (col("blpc")?, col("status")?);
    let mut steady: Vec<(f64, Vec<f64>)> = rows
        .iter()
        .filter(|r| &r[is] == "steady")
        .filter_map(|r| {
            let x: Option<Vec<f64>> = vars.iter().map(|&i| r[i].parse().ok()).collect();
            Some((r[ib].parse().ok()?, x?))
        })
        .collect();
    steady.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (checks, (blpc, x)) in steady.iter().enumerate() {
        let o = problem.evaluate(x)?;
        if o.feasible {
            return Ok(json!({
                "sweep": dir, "points": rows.len(), "steady_points": steady.len(),
                "best_feasible_blpc": o.objective, "sweep_blpc": blpc,
                "x": problem.describe(x), "constraint_checks": checks + 1,
            }));
        }
    }
    Ok(
        json!({"sweep": dir, "points": rows.len(), "steady_points": steady.len(), "best_feasible_blpc": null}),
    )
}

/// Margins of a record by name.
fn margins(names: &[String], r: &Record) -> serde_json::Map<String, Value> {
    names
        .iter()
        .zip(&r.outcome.constraints)
        .map(|(n, m)| (n.clone(), json!(m)))
        .collect()
}

pub fn run(args: &OptimizeArgs) -> Result<()> {
    let (problem, coil, design) = problem(args)?;
    let label = design_label(&problem.base.design);
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("optimize-{label}")));
    let names: Vec<String> = problem.variables.iter().map(|v| v.name.clone()).collect();
    let constraints = problem.constraint_names();
    let described = json!({
        "design": problem.base.design,
        "model": args.model.name(),
        "variables": problem.variables,
        "constraints": constraints,
        "coil_max_mt": coil,
        "stability": problem.stability,
        "bidirectional_min_completeness": problem.bidirectional,
        "cycles": args.cycles,
        "fn": args.fn_,
        "set": args.set,
        "starts": args.starts,
        "searches": args.searches,
    });
    let problem_file = out.join("problem.json");
    if out.join("checkpoint.bin").exists() {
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
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    write_atomic(
        &problem_file,
        serde_json::to_string_pretty(&described)?.as_bytes(),
    )?;

    let mut starts = vec![
        problem
            .variables
            .iter()
            .map(|v| parameter_value(&design, &v.name).unwrap_or(0.5 * (v.lower + v.upper)))
            .collect::<Vec<f64>>(),
    ];
    starts.extend(halton(&problem.variables, args.starts));
    let settings = Settings {
        lower: problem.variables.iter().map(|v| v.lower).collect(),
        upper: problem.variables.iter().map(|v| v.upper).collect(),
        budget: args.budget,
        searches: args.searches,
        ..Default::default()
    };
    let solver = TrustRegion::new(settings, &starts)?;
    let checkpoint = FileCheckpoint {
        dir: out.clone(),
        variables: names.clone(),
        constraints: constraints.clone(),
        budget: args.budget,
    };
    let bar = ProgressBar::new(args.budget as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} evaluations · {elapsed} · {msg}")
            .expect("valid template"),
    );
    if let Some((s, _)) = checkpoint.load()? {
        bar.set_position(s.records.len() as u64);
    }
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
    if args.verify.is_some() {
        let cases: Vec<(String, DesignArgs)> = top
            .iter()
            .map(|r| (problem.describe(&r.x), problem.args_at(&r.x)))
            .collect();
        let (rows, agreement) = verify(&cases, args.cycles)?;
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
    let winner = problem.args_at(&best.x);
    let predictions = match &verification {
        Some((rows, _)) => rows[0].predictions.clone(),
        None => predict(&winner, &[Model::Surrogate], args.cycles)?,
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
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        print!("{md}");
        println!(
            "\nwrote {}/{{report.md, summary.json, evaluations.csv, iterations.csv, best/}}",
            out.display()
        );
    }
    Ok(())
}

/// The Markdown report: the search, the best candidates with margins, the verification.
fn report(
    problem: &SwimmerProblem,
    summary: &Value,
    top: &[&Record],
    constraints: &[String],
    verification: Option<&(Vec<VerifyRow>, bool)>,
) -> Result<String> {
    let mut md = String::new();
    writeln!(
        md,
        "# magswim optimize: {} on the {}\n",
        summary["design"].as_str().unwrap_or(""),
        summary["model"].as_str().unwrap_or("")
    )?;
    writeln!(
        md,
        "Maximize blpc over {}; constraints: {} (each margin ≥ 0) and a steady run.\n",
        problem
            .variables
            .iter()
            .map(|v| format!("{} ∈ [{}, {}]", v.name, v.lower, v.upper))
            .collect::<Vec<_>>()
            .join(", "),
        constraints.join(", ")
    )?;
    writeln!(
        md,
        "{} evaluations ({} in the global start), {} iterations, {:.0} s of search{}; {}.\n",
        summary["evaluations"],
        summary["global_start_evaluations"],
        summary["iterations"],
        summary["search_s"].as_f64().unwrap_or(f64::NAN),
        if summary["resumed"].as_bool() == Some(true) {
            " over resumed runs"
        } else {
            ""
        },
        summary["termination"].as_str().unwrap_or("")
    )?;
    let b = &summary["baseline"];
    if !b.is_null() {
        writeln!(
            md,
            "Baseline sweep {}: {} points; its fastest feasible point (after {} constraint checks of its fastest steady points) has blpc {} at {}, against {:.4} here in {} evaluations.\n",
            b["sweep"].as_str().unwrap_or(""),
            b["points"],
            b["constraint_checks"],
            b["best_feasible_blpc"]
                .as_f64()
                .map(|v| format!("{v:.4}"))
                .unwrap_or("– (none)".into()),
            b["x"].as_str().unwrap_or("–"),
            summary["best"]["blpc"].as_f64().unwrap_or(f64::NAN),
            summary["evaluations"],
        )?;
    }
    writeln!(md, "## Best feasible candidates\n")?;
    let mut head = vec!["rank".to_string()];
    head.extend(problem.variables.iter().map(|v| v.name.clone()));
    head.push("blpc".into());
    head.extend(constraints.iter().map(|c| format!("{c} margin")));
    writeln!(md, "| {} |", head.join(" | "))?;
    writeln!(md, "|{}", "---|".repeat(head.len()))?;
    for (k, r) in top.iter().enumerate() {
        let mut row = vec![(k + 1).to_string()];
        row.extend(r.x.iter().map(|v| format!("{v:.4}")));
        row.push(format!("{:.4}", r.outcome.objective));
        row.extend(r.outcome.constraints.iter().map(|m| format!("{m:.2}")));
        writeln!(md, "| {} |", row.join(" | "))?;
    }
    if let Some((rows, held)) = verification {
        writeln!(md, "\n## Verification on the full model\n")?;
        writeln!(
            md,
            "| candidate | surrogate blpc | full blpc | rel. error | surrogate status | full status | clearance s/f [h] | phase lag s/f [deg] |"
        )?;
        writeln!(md, "|---|---|---|---|---|---|---|---|")?;
        for r in rows {
            writeln!(
                md,
                "| {} | {:.4} | {:.4} | {:+.0} % | {} | {} | {:.2} / {:.2} | {:.0} / {:.0} |",
                r.label,
                r.surrogate_blpc,
                r.full_blpc,
                100.0 * r.relative_error,
                r.surrogate_status,
                r.full_status,
                r.surrogate_clearance_over_h,
                r.full_clearance_over_h,
                r.surrogate_phase_lag_deg,
                r.full_phase_lag_deg
            )?;
        }
        writeln!(
            md,
            "\nRanking {} on the full model.",
            if *held { "held" } else { "did not hold" }
        )?;
    }
    writeln!(
        md,
        "\nThe best design is exported in {} (design.toml, outline.svg/.dxf in mm, spec.json, spec.md).{}",
        summary["export"].as_str().unwrap_or("best/"),
        if verification.is_some() {
            " The parity plot of the verification is parity.png/.svg."
        } else {
            ""
        }
    )?;
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A design's own values start the search: the carangiform's L0/L, field and head direction
    /// (along x: 0° in the xz plane, 90° measured from z in the zx plane).
    #[test]
    fn design_values() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/carangiform.toml");
        let d = crate::io::design_file::load_design(&path, &[]).unwrap();
        assert!((parameter_value(&d, "l0_over_l").unwrap() - 0.55).abs() < 1e-12);
        assert_eq!(parameter_value(&d, "field_mt"), Some(20.0));
        assert!(parameter_value(&d, "direction_deg.1.xz").unwrap().abs() < 1e-12);
        assert!((parameter_value(&d, "direction_deg.1.zx").unwrap() - 90.0).abs() < 1e-12);
        assert_eq!(parameter_value(&d, "direction_deg.0.xz"), None);
        assert_eq!(parameter_value(&d, "geometry.thickness_mm"), None);
    }

    /// The Halton points in base 2 and 3 are the textbook ones and stay inside the box.
    #[test]
    fn halton_points() {
        let b = |lo, hi| Bound {
            name: String::new(),
            lower: lo,
            upper: hi,
        };
        let p = halton(&[b(0.0, 1.0), b(10.0, 20.0)], 3);
        let expected = [[0.5, 1.0 / 3.0], [0.25, 2.0 / 3.0], [0.75, 1.0 / 9.0]];
        for (p, e) in p.iter().zip(expected) {
            assert!((p[0] - e[0]).abs() < 1e-15 && (p[1] - 10.0 - 10.0 * e[1]).abs() < 1e-12);
        }
    }
}
