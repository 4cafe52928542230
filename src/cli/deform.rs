//! `magswim deform`: static shape of the clamped design in a static field.
use super::{DesignArgs, design_label, finish, number, stage};
use crate::sim::Simulator;
use crate::sim::{Clamp, DeformRequest};
use anyhow::Result;
use clap::{Args, ValueEnum};
use serde_json::json;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ClampArg {
    /// Clamp the end at x = 0.
    S0,
    /// Clamp the end at x = L.
    S1,
}

#[derive(Debug, Args)]
pub struct DeformArgs {
    #[command(flatten)]
    pub common: DesignArgs,
    /// Static field magnitude [mT].
    #[arg(long, allow_negative_numbers = true, value_parser = number(0.0, 1e4, true))]
    pub field_mt: f64,
    /// Field angle to the body axis (clamp to tip), towards the film normal [deg].
    #[arg(long, allow_negative_numbers = true, value_parser = number(-360.0, 360.0, true))]
    pub angle: f64,
    /// Which end is clamped.
    #[arg(long, value_enum, default_value = "s0")]
    pub clamp: ClampArg,
    /// Write the deformed body (deformed.vtk) and summary.json here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: &DeformArgs) -> Result<()> {
    let (design, model) = args.common.load()?;
    let clamp = match args.clamp {
        ClampArg::S0 => Clamp::S0,
        ClampArg::S1 => Clamp::S1,
    };
    let start = std::time::Instant::now();
    let out = model.deform(
        &design,
        &DeformRequest {
            field_mt: args.field_mt,
            angle_deg: args.angle,
            clamp,
        },
    )?;
    let wall = start.elapsed().as_secs_f64();
    let q = design.load_parameter(args.field_mt);
    let summary = json!({
        "design": design_label(&args.common.design),
        "model": model.name(),
        "field_mt": args.field_mt,
        "angle_deg": args.angle,
        "clamp": format!("{:?}", args.clamp).to_lowercase(),
        "q": q,
        "tip_x_over_l": out.tip_x_over_l,
        "tip_y_over_l": out.tip_y_over_l,
        "tip_z_over_l": out.tip_z_over_l,
        "tip_angle_deg": out.tip_angle_deg,
        "status": out.status,
        "iterations": out.iterations,
        "wall_s": wall,
    });
    let od = stage(args.out.as_deref(), |od| {
        od.write(
            "deformed.vtk",
            out.surface.to_legacy_vtk(&design.name)?.as_bytes(),
        )?;
        Ok(())
    })?;
    finish(od, &summary, args.common.json, || {
        format!(
            "{} clamped at {:?}, {} mT at {}° (q = {:.3}): tip (x, y, z)/L = ({:.5}, {:.5}, {:.5}), tip angle {:.2}°, {}",
            design.name,
            args.clamp,
            args.field_mt,
            args.angle,
            q,
            out.tip_x_over_l,
            out.tip_y_over_l,
            out.tip_z_over_l,
            out.tip_angle_deg,
            out.status
        )
    })
}
