//! `magswim stability`: blpc per cycle after an initial tilt about x, y and z, a map per axis and
//! a verdict with a stability margin.
use super::{DesignArgs, count, design_label, finish, number, stage};
use crate::error::InputError;
use crate::numerics::parallel::all_threads;
use crate::sim::Simulator;
use crate::study::stability::{stability, write_files};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct StabilityArgs {
    #[command(flatten)]
    pub common: DesignArgs,
    /// Tilt angles [deg]: FROM:TO:STEP or a comma list.
    #[arg(long, default_value = "0:90:15")]
    pub angles: String,
    /// Axes to tilt about (any of x, y, z).
    #[arg(long, default_value = "xyz")]
    pub axes: String,
    /// Cycles per run.
    #[arg(long, default_value_t = 5, allow_negative_numbers = true, value_parser = count(1, 1000))]
    pub cycles: usize,
    /// Relative deviation of the last cycle from the untilted blpc that still counts as settled.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true, value_parser = number(0.0, 10.0, false))]
    pub tolerance: f64,
    /// Write stability.csv, summary.json and a map per axis (stability_<axis>.png/.svg) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Parses "0:90:15" or "0,30,60" (angles in degrees); `field` names the option in the error.
pub(super) fn parse_angles(text: &str, field: &str) -> Result<Vec<f64>, InputError> {
    let bad = || {
        InputError::invalid(
            field,
            format!(
                "{text:?}: expected FROM:TO:STEP (STEP > 0) or a comma list, in [-180, 180] deg"
            ),
        )
    };
    let nums = |sep: char| -> Result<Vec<f64>, InputError> {
        text.split(sep)
            .map(|v| v.trim().parse::<f64>().map_err(|_| bad()))
            .collect()
    };
    let angles = if text.contains(':') {
        let v = nums(':')?;
        let [a, b, step] = v[..] else {
            return Err(bad());
        };
        if !(step > 0.0) || b < a {
            return Err(bad());
        }
        let n = ((b - a) / step + 1e-9).floor() as usize;
        (0..=n).map(|k| a + step * k as f64).collect()
    } else {
        nums(',')?
    };
    if angles.is_empty()
        || angles.len() > 1000
        || angles.iter().any(|a| !(a.is_finite() && a.abs() <= 180.0))
    {
        return Err(bad());
    }
    Ok(angles)
}

/// Parses tilt axes such as "xyz" or "yz"; `field` names the option in the error.
pub(super) fn parse_axes(text: &str, field: &str) -> Result<Vec<char>, InputError> {
    let axes: Vec<char> = text.chars().collect();
    if axes.is_empty() || axes.iter().any(|c| !"xyz".contains(*c)) {
        return Err(InputError::invalid(
            field,
            format!("{text:?}: use letters from x, y, z"),
        ));
    }
    Ok(axes)
}

pub fn run(args: &StabilityArgs) -> Result<()> {
    let angles = parse_angles(&args.angles, "--angles")?;
    let axes = parse_axes(&args.axes, "--axes")?;
    let (design, model) = args.common.load()?;
    let start = std::time::Instant::now();
    let st = stability(
        &model,
        &design,
        &axes,
        &angles,
        args.cycles,
        args.tolerance,
        all_threads(),
    )?;
    let wall = start.elapsed().as_secs_f64();
    let mut summary = serde_json::to_value(&st)?;
    summary["design"] = design_label(&args.common.design).into();
    summary["model"] = model.name().into();
    summary["wall_s"] = wall.into();
    let od = stage(args.out.as_deref(), |od| write_files(&st, &axes, od))?;
    finish(od, &summary, args.common.json, || {
        let mut text = format!(
            "{} on the {}: untilted blpc {:.4} ({}); {} runs in {:.2} s",
            design.name,
            model.name(),
            st.reference_blpc,
            st.reference_status,
            st.runs.len(),
            wall
        );
        for v in &st.verdicts {
            text += &format!(
                "\n  {}: {} (margin {:.2}, worst at {}°)",
                v.axis,
                if v.stable { "stable" } else { "not stable" },
                v.margin,
                v.worst_angle_deg
            );
        }
        text
    })
}
