//! `magswim flow`: the flow a swimmer makes over its last cycle, on the full model: velocity on
//! the front (x–z), top (x–y) and side (y–z) planes (VTK series, PNG/SVG maps with streamlines)
//! and the volume flow rates through them, normalised by L̄³/T, beside blpc.
use super::{DesignArgs, design_label};
use crate::error::{InputError, check_count};
use crate::io::atomic::OutputDir;
use crate::io::vtk::pvd_collection;
use crate::plot::{MapData, write_map};
use crate::sim::RunOptions;
use crate::sim::Simulator;
use crate::study::flow::{flow_rates, planes, streamlines};
use anyhow::{Result, bail};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct FlowArgs {
    #[command(flatten)]
    pub common: DesignArgs,
    /// Cycles to swim; the flow is sampled in the last one.
    #[arg(long, default_value_t = 3)]
    pub cycles: usize,
    /// Instants of the last cycle at which the flow is evaluated.
    #[arg(long, default_value_t = 8)]
    pub frames: usize,
    /// Grid points a side of each plane (over 2L).
    #[arg(long, default_value_t = 41)]
    pub resolution: usize,
    /// Output directory (flow_<plane>.pvd with .vtp frames, maps, flow_rates.csv, summary.json).
    #[arg(long, default_value = "flow")]
    pub out: PathBuf,
}

pub fn run(args: &FlowArgs) -> Result<()> {
    check_count("--cycles", args.cycles, 1, 1000)?;
    check_count("--frames", args.frames, 1, 1000)?;
    check_count("--resolution", args.resolution, 3, 400)?;
    let (design, model) = args.common.load()?;
    if model.name() != "full" {
        bail!(InputError::invalid(
            "--model",
            "the flow needs --model full (the surrogate does not resolve it)"
        ));
    }
    let run = RunOptions {
        cycles: args.cycles,
        flow_frames: Some(args.frames),
        ..Default::default()
    };
    let out = model.simulate(&design, &run)?;
    if out.flow_samples.is_empty() {
        bail!(
            "the run stopped before its last cycle (status {}): no flow to show",
            out.status.as_str()
        );
    }
    let (l, l_bar, period) = (design.length(), design.l_bar(), design.period());
    let rates = flow_rates(&out.flow_samples, l_bar, period, l, 60);
    let od = OutputDir::create(&args.out)?;
    let mut series: Vec<(&str, Vec<(f64, String)>)> = Vec::new();
    for (k, s) in out.flow_samples.iter().enumerate() {
        for p in planes(s, l, args.resolution) {
            let name = format!("flow_{}_{k:03}.vtp", p.name);
            od.write(&name, p.surface().to_vtp()?.as_bytes())?;
            match series.iter_mut().find(|(n, _)| *n == p.name) {
                Some((_, v)) => v.push((s.t, name)),
                None => series.push((p.name, vec![(s.t, name)])),
            }
            if k + 1 == out.flow_samples.len() {
                // Map of the speed [mm/s] over the plane, in mm from the centroid, streamlines over it.
                let c = s.centroid;
                let coord = |q: &nalgebra::Vector3<f64>, axis: usize| (q[axis] - c[axis]) * 1e3;
                let points = p
                    .points
                    .iter()
                    .zip(&p.u)
                    .map(|(q, u)| (coord(q, p.a), coord(q, p.b), u.norm() * 1e3, String::new()))
                    .collect();
                let ua: Vec<f64> = p.u.iter().map(|u| u[p.a]).collect();
                let ub: Vec<f64> = p.u.iter().map(|u| u[p.b]).collect();
                let h = 2.0 * l * 1e3 / (p.res - 1) as f64;
                let axis_name = |a: usize| ["x", "y", "z"][a];
                let map = MapData {
                    x: format!("{} [mm]", axis_name(p.a)),
                    y: format!("{} [mm]", axis_name(p.b)),
                    z: format!("speed [mm/s], {} plane", p.name),
                    points,
                    lines: streamlines(&ua, &ub, p.res, p.res, (-l * 1e3, -l * 1e3), h, 12),
                };
                write_map(&map, &od.path(&format!("flow_{}", p.name)))?;
            }
        }
    }
    for (plane, entries) in &series {
        od.write(
            &format!("flow_{plane}.pvd"),
            pvd_collection(entries)?.as_bytes(),
        )?;
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["t_over_T", "qx", "qy", "qz"])?;
    for (t, q) in rates.t_over_period.iter().zip(&rates.q) {
        w.write_record([
            t.to_string(),
            q[0].to_string(),
            q[1].to_string(),
            q[2].to_string(),
        ])?;
    }
    od.write("flow_rates.csv", &w.into_inner()?)?;
    let summary = json!({
        "design": design_label(&args.common.design),
        "model": model.name(),
        "blpc": out.metrics.blpc,
        "status": out.status.as_str(),
        "flow_rates_over_lbar3_per_t": rates,
    });
    od.write(
        "summary.json",
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let dir = od.commit()?;
    if args.common.json {
        println!("{summary}");
    } else {
        println!(
            "{} on the full model: blpc {:.4} ({}); cycle-mean flow rates / (L̄³/T): Qx {:.4}, Qy {:.4}, Qz {:.4}, total {:.4}; written to {}",
            design.name,
            out.metrics.blpc,
            out.status.as_str(),
            rates.mean[0],
            rates.mean[1],
            rates.mean[2],
            rates.total,
            dir.display()
        );
    }
    Ok(())
}
