//! `magswim verify`: rerun designs, or the best points of a sweep, on both models and report
//! how far the surrogate can be trusted.
use super::{count, finish, stage};
use crate::error::InputError;
use crate::setup::Setup;
use crate::study::verify::{
    Agreement, BOTH_MODELS, agreement, paired_rows, sweep_cases, verify, write_files,
};
use anyhow::{Context, Result, bail};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct VerifyArgs {
    /// Design files, or sweep directories (their best points by surrogate blpc are verified).
    #[arg(required_unless_present = "paired")]
    pub targets: Vec<PathBuf>,
    /// Two sweeps of the same plan, one run on the surrogate and one on the full model: every
    /// point of the pair compared, nothing rerun (repeatable).
    #[arg(long, num_args = 2, value_names = ["SURROGATE_SWEEP", "FULL_SWEEP"])]
    pub paired: Vec<PathBuf>,
    /// Points taken from each sweep directory: the K fastest that swam (steady or unsteady).
    #[arg(long, default_value_t = 5, allow_negative_numbers = true, value_parser = count(1, 10_000))]
    pub top: usize,
    /// Cycles per run (sweeps: the plan's cycles).
    #[arg(long, default_value_t = 3, allow_negative_numbers = true, value_parser = count(1, 1000))]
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

pub fn run(args: &VerifyArgs) -> Result<()> {
    let mut cases = Vec::new();
    let mut cycles = args.cycles;
    for t in &args.targets {
        if t.is_dir() {
            let (c, plan_cycles) = sweep_cases(t, args.top, &args.set)?;
            cases.extend(c);
            cycles = plan_cycles;
        } else {
            let setup = Setup::load(t, &args.set, &BOTH_MODELS)
                .with_context(|| format!("loading design {}", t.display()))?;
            setup.design()?;
            cases.push((t.display().to_string(), setup));
        }
    }
    if cases.is_empty() && args.paired.is_empty() {
        bail!(InputError::invalid(
            "targets",
            "no swimming (steady or unsteady) point to verify in the given sweeps"
        ));
    }
    let mut rows = verify(&cases, cycles)?;
    for pair in args.paired.chunks(2) {
        rows.extend(paired_rows(&pair[0], &pair[1])?);
    }
    let all = agreement(&rows);
    // The blpc of a run that stops early (self-contact) or does not swim is not a steady
    // speed: the agreement over the rows that swim to the end on both models, beside it.
    let swimming: Vec<_> = rows
        .iter()
        .filter(|r| r.surrogate_status.swims() && r.full_status.swims())
        .cloned()
        .collect();
    let swimming = agreement(&swimming);
    let summary = json!({
        "cycles": cycles,
        "rows": rows,
        "agreement": all,
        "agreement_where_both_swim": swimming,
    });
    let od = stage(args.out.as_deref(), |od| write_files(&rows, &all, od))?;
    finish(od, &summary, args.json, || {
        let mut text = format!(
            "{:<50} {:>10} {:>12} {:>10} {:>12} {:>9}",
            "design", "surrogate", "status", "full", "status", "rel. err"
        );
        for r in &rows {
            text += &format!(
                "\n{:<50} {:>10.4} {:>12} {:>10.4} {:>12} {:>9.2}",
                r.label,
                r.surrogate_blpc,
                r.surrogate_status,
                r.full_blpc,
                r.full_status,
                r.relative_error
            );
        }
        text + &format!(
            "\nagreement over {} designs: {}, same direction {:.0} % ({:.0} % where both swim), same status {:.0} %\nwhere both swim to the end (steady or unsteady), {} designs: {}",
            all.designs,
            ratios(&all),
            100.0 * all.same_direction,
            100.0 * all.same_direction_where_both_swim,
            100.0 * all.same_status,
            swimming.designs,
            ratios(&swimming),
        )
    })
}

/// The blpc ratio statistics of an agreement, for the summary lines.
fn ratios(a: &Agreement) -> String {
    format!(
        "median |ln(surrogate/full)| {:.3} (factor {:.2}), within 1.5x {:.0} %, within 2x {:.0} %, rank correlation {:.3}",
        a.median_abs_log_ratio,
        a.median_abs_log_ratio.exp(),
        100.0 * a.within_factor_1_5,
        100.0 * a.within_factor_2,
        a.rank_correlation
    )
}
