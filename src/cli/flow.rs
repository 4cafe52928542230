//! `magswim flow`: the flow a swimmer makes over its last cycle, on the full model: velocity on
//! the front (x–z), top (x–y) and side (y–z) planes (VTK series, PNG/SVG maps with streamlines)
//! and the volume flow rates through them, normalised by L̄³/T, beside blpc.
use super::{DesignArgs, count, design_label, finish, out_dir};
use crate::error::InputError;
use crate::sim::Simulator;
use crate::study::flow::flow_study;
use anyhow::{Result, bail};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct FlowArgs {
    #[command(flatten)]
    pub common: DesignArgs,
    /// Cycles to swim; the flow is sampled in the last one.
    #[arg(long, default_value_t = 3, allow_negative_numbers = true, value_parser = count(1, 1000))]
    pub cycles: usize,
    /// Instants of the last cycle at which the flow is evaluated.
    #[arg(long, default_value_t = 8, allow_negative_numbers = true, value_parser = count(1, 1000))]
    pub frames: usize,
    /// Grid points a side of each plane (over 2L).
    #[arg(long, default_value_t = 41, allow_negative_numbers = true, value_parser = count(3, 400))]
    pub resolution: usize,
    /// Output directory (flow_<plane>.pvd with .vtp frames, maps, flow_rates.csv, summary.json).
    #[arg(long, default_value = "flow")]
    pub out: PathBuf,
}

pub fn run(args: &FlowArgs) -> Result<()> {
    let (design, model) = args.common.load()?;
    if model.name() != "full" {
        bail!(InputError::invalid(
            "--model",
            "the flow needs --model full (the surrogate does not resolve it)"
        ));
    }
    let od = out_dir(&args.out)?;
    let f = flow_study(
        &model,
        &design,
        args.cycles,
        args.frames,
        args.resolution,
        &od,
    )?;
    let summary = json!({
        "design": design_label(&args.common.design),
        "model": model.name(),
        "blpc": f.blpc,
        "status": f.status,
        "flow_rates_over_lbar3_per_t": f.rates,
    });
    let dir = args.out.display().to_string();
    finish(Some(od), &summary, args.common.json, || {
        format!(
            "{} on the full model: blpc {:.4} ({}); cycle-mean flow rates / (L̄³/T): Qx {:.4}, Qy {:.4}, Qz {:.4}, total {:.4}; written to {dir}",
            design.name,
            f.blpc,
            f.status,
            f.rates.mean[0],
            f.rates.mean[1],
            f.rates.mean[2],
            f.rates.total,
        )
    })
}
