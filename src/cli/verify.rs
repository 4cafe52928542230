//! `magswim verify`: rerun designs, or the best points of a sweep, on both models and report
//! how far the surrogate can be trusted.
use crate::error::{InputError, check_count};
use crate::io::atomic::OutputDir;
use crate::model::ModelKind;
use crate::plot::write_parity;
use crate::setup::Setup;
use crate::study::verify::verify;
use crate::sweep::plan::Plan;
use crate::io::csv::{column, read_rows};
use crate::sweep::run::Manifest;
use anyhow::{Context, Result, bail};
use clap::Args;
use serde_json::json;
use std::path::{Path, PathBuf};

const BOTH: [ModelKind; 2] = [ModelKind::Surrogate, ModelKind::Full];

#[derive(Debug, Args)]
pub struct VerifyArgs {
    /// Design files, or sweep directories (their best points by surrogate blpc are verified).
    #[arg(required = true)]
    pub targets: Vec<PathBuf>,
    /// Points taken from each sweep directory: the K fastest that swam (steady or unsteady).
    #[arg(long, default_value_t = 5)]
    pub top: usize,
    /// Cycles per run (sweeps: the plan's cycles).
    #[arg(long, default_value_t = 3)]
    pub cycles: usize,
    /// Overrides for every design (path=value, surrogate.key=value, full.key=value).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Write verify.csv, summary.json and parity.png/.svg here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The K fastest points of the sweep in `dir` that swam (steady or unsteady), as (label,
/// setup).
fn sweep_cases(dir: &Path, top: usize, sets: &[String]) -> Result<(Vec<(String, Setup)>, usize)> {
    let manifest = Manifest::read(dir)?;
    let plan = Plan::load(Path::new(&manifest.plan_path), &BOTH, sets)
        .with_context(|| format!("reloading the sweep's plan {}", manifest.plan_path))?;
    let (header, rows) = read_rows(&dir.join("rows.csv"), false)?;
    let (ib, is) = (
        column(&header, "blpc", "targets")?,
        column(&header, "status", "targets")?,
    );
    let mut best: Vec<(usize, f64)> = rows
        .iter()
        .filter(|r| matches!(&r[is], "steady" | "unsteady"))
        .filter_map(|r| Some((r[0].parse().ok()?, r[ib].parse().ok()?)))
        .collect();
    best.sort_by(|a, b| b.1.total_cmp(&a.1));
    let cases = best
        .iter()
        .take(top)
        .map(|&(id, _)| {
            (
                format!("{} point {id} ({})", dir.display(), plan.describe(id)),
                plan.setup_at(id),
            )
        })
        .collect();
    Ok((cases, plan.cycles))
}

pub fn run(args: &VerifyArgs) -> Result<()> {
    check_count("--top", args.top, 1, 10_000)?;
    check_count("--cycles", args.cycles, 1, 1000)?;
    let mut cases = Vec::new();
    let mut cycles = args.cycles;
    for t in &args.targets {
        if t.is_dir() {
            let (c, plan_cycles) = sweep_cases(t, args.top, &args.set)?;
            cases.extend(c);
            cycles = plan_cycles;
        } else {
            let setup = Setup::load(t, &args.set, &BOTH)
                .with_context(|| format!("loading design {}", t.display()))?;
            setup.design()?;
            cases.push((t.display().to_string(), setup));
        }
    }
    if cases.is_empty() {
        bail!(InputError::invalid(
            "targets",
            "no swimming (steady or unsteady) point to verify in the given sweeps"
        ));
    }
    let (rows, agreement) = verify(&cases, cycles)?;
    let summary = json!({ "cycles": cycles, "rows": rows, "agreement": agreement });
    if let Some(dir) = &args.out {
        let od = OutputDir::create(dir)?;
        let mut w = csv::Writer::from_writer(Vec::new());
        for r in &rows {
            w.serialize(r)?;
        }
        od.write("verify.csv", &w.into_inner()?)?;
        od.write(
            "summary.json",
            serde_json::to_string_pretty(&summary)?.as_bytes(),
        )?;
        let pairs: Vec<(f64, f64)> = rows
            .iter()
            .map(|r| (r.surrogate_blpc, r.full_blpc))
            .collect();
        let title = format!(
            "{} designs: rank correlation {:.2}, mean |rel. error| {:.2}",
            agreement.designs, agreement.rank_correlation, agreement.mean_abs_relative_error
        );
        write_parity(&pairs, &title, &od.path("parity"))?;
        od.commit()?;
    }
    if args.json {
        println!("{summary}");
    } else {
        println!(
            "{:<50} {:>10} {:>12} {:>10} {:>12} {:>9}",
            "design", "surrogate", "status", "full", "status", "rel. err"
        );
        for r in &rows {
            println!(
                "{:<50} {:>10.4} {:>12} {:>10.4} {:>12} {:>9.2}",
                r.label,
                r.surrogate_blpc,
                r.surrogate_status,
                r.full_blpc,
                r.full_status,
                r.relative_error
            );
        }
        println!(
            "agreement: rank correlation {:.3}, mean |relative error| {:.3} (max {:.3}), same direction {:.0} %, same status {:.0} %",
            agreement.rank_correlation,
            agreement.mean_abs_relative_error,
            agreement.max_abs_relative_error,
            100.0 * agreement.same_direction,
            100.0 * agreement.same_status
        );
    }
    Ok(())
}
