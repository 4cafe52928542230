//! `magswim sweep` and `magswim merge`: parametric sweeps, whole or sharded, and joining shards.
use super::{Model, count};
use crate::error::InputError;
use crate::sweep::merge::merge;
use crate::sweep::plan::Plan;
use crate::sweep::run::run_sweep;
use anyhow::{Result, bail};
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Plan file (TOML): base design, fixed overrides, axes (see src/sweep/plan.rs).
    pub plan: PathBuf,
    /// Model to run every point on.
    #[arg(long, value_enum, default_value = "surrogate")]
    pub model: Model,
    /// Output directory (default: the plan's name with .sweep, in the working directory).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only shard K of N (0 <= K < N): the points whose number is K modulo N.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Continue a sweep in --out: run only the points it has no row for.
    #[arg(long)]
    pub resume: bool,
    /// Worker threads (default: all cores).
    #[arg(long, allow_negative_numbers = true, value_parser = count(1, 1024))]
    pub threads: Option<usize>,
    /// Print one JSON object on stdout instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// Parses "K/N" with 0 <= K < N, or the `SLURM_ARRAY_TASK_ID`/`SLURM_ARRAY_TASK_COUNT` pair when
/// the value is "slurm".
fn parse_shard(text: &str) -> Result<(usize, usize), InputError> {
    let bad = || {
        InputError::invalid(
            "--shard",
            format!("{text:?}: expected K/N with 0 <= K < N, or \"slurm\""),
        )
    };
    let (k, n) = if text == "slurm" {
        let var = |name: &str| {
            std::env::var(name)
                .ok()
                .and_then(|v| v.parse::<usize>().ok())
        };
        (
            var("SLURM_ARRAY_TASK_ID").ok_or_else(bad)?,
            var("SLURM_ARRAY_TASK_COUNT").ok_or_else(bad)?,
        )
    } else {
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        )
    };
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

pub fn run(args: &SweepArgs) -> Result<()> {
    let shard = match &args.shard {
        Some(s) => parse_shard(s)?,
        None => (0, 1),
    };
    let plan = Plan::load(&args.plan, &[args.model.into()], &[])?;
    let out = args.out.clone().unwrap_or_else(|| {
        let stem = args
            .plan
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        PathBuf::from(format!("{stem}.sweep"))
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()?;
    let report = pool.install(|| run_sweep(&plan, args.model.into(), &out, shard, args.resume))?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!(
            "{}: shard {}/{} of {} points: {} already done, {} run in {:.1} s; {}",
            report.out.display(),
            shard.0,
            shard.1,
            plan.len(),
            report.already_done,
            report.ran,
            report.wall_s,
            if report.complete {
                "complete, results.csv written"
            } else {
                "incomplete"
            }
        );
    }
    Ok(())
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Sweep directories (the shards of one plan).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Merged CSV to write.
    #[arg(long, default_value = "merged.csv")]
    pub out: PathBuf,
    /// Print one JSON object on stdout instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// Merges; exits non-zero when points are missing or duplicated (the CSV is written anyway).
pub fn run_merge(args: &MergeArgs) -> Result<()> {
    let r = merge(&args.dirs, &args.out)?;
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!(
            "{}: {} of {} points; {} missing, {} duplicated",
            args.out.display(),
            r.rows,
            r.total_points,
            r.missing.len(),
            r.duplicates.len()
        );
    }
    if !r.missing.is_empty() || !r.duplicates.is_empty() {
        bail!(
            "merge incomplete: missing points {:?}, duplicated points {:?}",
            r.missing,
            r.duplicates
        );
    }
    Ok(())
}
