//! `magswim simulate`: swim a design and report blpc, speed and status.
use super::{DesignArgs, count, design_label, finish, stage};
use crate::io::run_files::write_run;
use crate::sim::Simulator;
use crate::sim::{RunOptions, run_summary};
use crate::study::flow::planes;
use anyhow::{Result, bail};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub common: DesignArgs,
    /// Field periods to simulate.
    #[arg(long, default_value_t = 5, allow_negative_numbers = true, value_parser = count(1, 100_000))]
    pub cycles: usize,
    /// Write trajectory.csv, summary.json and a ParaView series of the body (body.pvd) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// With --out and the full model: fluid velocity at the end of the run on the front (x–z),
    /// top (x–y) and side (y–z) planes through the centroid, N×N points over 2L × 2L
    /// (flow_front.vtp, flow_top.vtp, flow_side.vtp).
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = count(2, 1000))]
    pub flow: Option<usize>,
}

pub fn run(args: &SimulateArgs) -> Result<()> {
    if args.flow.is_some() && args.out.is_none() {
        bail!(crate::error::InputError::invalid(
            "--flow",
            "needs --out DIR to write the planes to"
        ));
    }
    let (design, model) = args.common.load()?;
    if args.flow.is_some() && model.name() != "full" {
        bail!(crate::error::InputError::invalid(
            "--flow",
            "needs --model full (the surrogate does not resolve the flow)"
        ));
    }
    let run = RunOptions {
        cycles: args.cycles,
        record_frames: args.out.is_some(),
        flow_at_end: args.flow.is_some(),
        ..Default::default()
    };
    let start = std::time::Instant::now();
    let out = model.simulate(&design, &run)?;
    let wall = start.elapsed().as_secs_f64();
    let mut summary = run_summary(
        &design_label(&args.common.design),
        &design,
        model.name(),
        &out,
        args.cycles,
    );
    summary["wall_s"] = json!(wall);
    let od = stage(args.out.as_deref(), |od| {
        write_run(od, &out)?;
        if let (Some(sample), Some(res)) = (&out.final_flow, args.flow) {
            for p in planes(sample, design.length(), res) {
                od.write(
                    &format!("flow_{}.vtp", p.name),
                    p.surface().to_vtp()?.as_bytes(),
                )?;
            }
        }
        Ok(())
    })?;
    finish(od, &summary, args.common.json, || {
        let (nd, m) = (design.nondim(), &out.metrics);
        let cycles: Vec<String> = m.per_cycle_blpc.iter().map(|b| format!("{b:.4}")).collect();
        format!(
            "{} ({}) on the {}: Mn = {:.1}, Fn = {:.2}, L0/L = {:.2}, L/W = {:.2}\n  blpc = {:.4} ({:.3} mm/s), status {}, {} cycles in {:.3} s\n  per cycle: [{}]",
            design.name,
            design_label(&args.common.design),
            model.name(),
            nd.mn,
            nd.fn_,
            nd.l0_over_l,
            nd.aspect_ratio,
            m.blpc,
            m.speed_mm_per_s,
            out.status,
            args.cycles,
            wall,
            cycles.join(", ")
        )
    })
}
