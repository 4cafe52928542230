//! `magswim simulate`: swim a design and report blpc, speed and status.
use super::{DesignArgs, design_label};
use crate::io::atomic::OutputDir;
use crate::io::vtk::pvd_collection;
use crate::sim::Simulator;
use crate::sim::{RunOptions, SimOutcome, run_summary};
use crate::study::flow::planes;
use anyhow::{Context, Result, bail};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub common: DesignArgs,
    /// Field periods to simulate.
    #[arg(long, default_value_t = 5)]
    pub cycles: usize,
    /// Write trajectory.csv, summary.json and a ParaView series of the body (body.pvd) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// With --out and the full model: fluid velocity at the end of the run on the front (x–z),
    /// top (x–y) and side (y–z) planes through the centroid, N×N points over 2L × 2L
    /// (flow_front.vtp, flow_top.vtp, flow_side.vtp).
    #[arg(long, value_name = "N")]
    pub flow: Option<usize>,
}

/// CSV of the trajectory: time [s], centroid [mm], orientation quaternion.
fn trajectory_csv(out: &SimOutcome) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["t_s", "x_mm", "y_mm", "z_mm", "qw", "qx", "qy", "qz"])?;
    for s in &out.trajectory {
        let c = s.centroid.map(|v| v * 1e3);
        let o = s.orientation;
        w.serialize((s.t, c[0], c[1], c[2], o[0], o[1], o[2], o[3]))?;
    }
    Ok(w.into_inner()?)
}

pub fn run(args: &SimulateArgs) -> Result<()> {
    if args.cycles == 0 || args.cycles > 100_000 {
        bail!(crate::error::InputError::range(
            "--cycles",
            args.cycles as f64,
            "integer in [1, 100000]"
        ));
    }
    if let Some(n) = args.flow {
        if !(2..=1000).contains(&n) {
            bail!(crate::error::InputError::range(
                "--flow",
                n as f64,
                "integer in [2, 1000]"
            ));
        }
        if args.out.is_none() {
            bail!(crate::error::InputError::invalid(
                "--flow",
                "needs --out DIR to write the planes to"
            ));
        }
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
    if let Some(dir) = &args.out {
        let od = OutputDir::create(dir).with_context(|| format!("creating {}", dir.display()))?;
        od.write("trajectory.csv", &trajectory_csv(&out)?)?;
        let mut entries = Vec::new();
        for (k, (t, pd)) in out.frames.iter().enumerate() {
            let name = format!("body_{k:05}.vtp");
            od.write(&name, pd.to_vtp()?.as_bytes())?;
            entries.push((*t, name));
        }
        od.write("body.pvd", pvd_collection(&entries)?.as_bytes())?;
        if let (Some(sample), Some(res)) = (&out.final_flow, args.flow) {
            for p in planes(sample, design.length(), res) {
                od.write(
                    &format!("flow_{}.vtp", p.name),
                    p.surface().to_vtp()?.as_bytes(),
                )?;
            }
        }
        od.write(
            "summary.json",
            serde_json::to_string_pretty(&summary)?.as_bytes(),
        )?;
        od.commit()?;
    }
    if args.common.json {
        println!("{summary}");
    } else {
        let (nd, m) = (design.nondim(), &out.metrics);
        println!(
            "{} ({}) on the {}: Mn = {:.1}, Fn = {:.2}, L0/L = {:.2}, L/W = {:.2}",
            design.name,
            design_label(&args.common.design),
            model.name(),
            nd.mn,
            nd.fn_,
            nd.l0_over_l,
            nd.aspect_ratio
        );
        println!(
            "  blpc = {:.4} ({:.3} mm/s), status {}, {} cycles in {:.3} s",
            m.blpc,
            m.speed_mm_per_s,
            out.status.as_str(),
            args.cycles,
            wall
        );
        let cycles: Vec<String> = m.per_cycle_blpc.iter().map(|b| format!("{b:.4}")).collect();
        println!("  per cycle: [{}]", cycles.join(", "));
    }
    Ok(())
}
