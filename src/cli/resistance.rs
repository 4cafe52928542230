//! `magswim resistance`: 6×6 resistance matrix of the rigid, undeformed body, on one model or
//! on both side by side (`--compare`).
use super::{DesignArgs, design_label};
use crate::model::ModelKind;
use crate::sim::Simulator;
use anyhow::Result;
use clap::Args;
use nalgebra::Matrix6;
use serde_json::json;

#[derive(Debug, Args)]
pub struct ResistanceArgs {
    #[command(flatten)]
    pub common: DesignArgs,
    /// Compute it on both models and report the surrogate/full ratio of each diagonal entry
    /// (how far RFT is from the Stokeslet hydrodynamics for this shape); ignores --model.
    #[arg(long)]
    pub compare: bool,
}

const MOTIONS: [&str; 6] = ["Ux", "Uy", "Uz", "Wx", "Wy", "Wz"];

fn rows(r: &Matrix6<f64>) -> Vec<Vec<f64>> {
    (0..6)
        .map(|i| (0..6).map(|j| r[(i, j)]).collect())
        .collect()
}

fn print_matrix(r: &Matrix6<f64>) {
    for row in rows(r) {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:>11.3e}")).collect();
        println!("  {}", cells.join(" "));
    }
}

pub fn run(args: &ResistanceArgs) -> Result<()> {
    let label = design_label(&args.common.design);
    let convention = "(F, T) = -R (U, Omega); rows/cols: Ux Uy Uz Wx Wy Wz; SI units";
    if args.compare {
        let setup = args
            .common
            .setup_for(&[ModelKind::Surrogate, ModelKind::Full])?;
        let (design, surrogate) = setup.resolve(ModelKind::Surrogate)?;
        let full = setup.model(ModelKind::Full)?;
        let (rs, rf) = (surrogate.resistance(&design)?, full.resistance(&design)?);
        let ratio: Vec<f64> = (0..6).map(|i| rs[(i, i)] / rf[(i, i)]).collect();
        if args.common.json {
            println!(
                "{}",
                json!({
                    "design": label,
                    "about": "material centroid",
                    "convention": convention,
                    "viscosity_pa_s": design.fluid.viscosity_pa_s,
                    "surrogate": rows(&rs),
                    "full": rows(&rf),
                    "diagonal_ratio_surrogate_over_full": ratio,
                })
            );
        } else {
            println!(
                "{} (about the centroid; (F, T) = -R (U, Ω), SI):",
                design.name
            );
            println!("  motion   surrogate        full   surrogate/full");
            for (i, m) in MOTIONS.iter().enumerate() {
                println!(
                    "  {m:<6} {:>11.3e} {:>11.3e}   {:>6.3}",
                    rs[(i, i)],
                    rf[(i, i)],
                    ratio[i]
                );
            }
        }
        return Ok(());
    }
    let (design, model) = args.common.load()?;
    let r = model.resistance(&design)?;
    if args.common.json {
        println!(
            "{}",
            json!({
                "design": label,
                "model": model.name(),
                "about": "material centroid",
                "convention": convention,
                "viscosity_pa_s": design.fluid.viscosity_pa_s,
                "resistance": rows(&r),
            })
        );
    } else {
        println!(
            "{} on the {} (about the centroid; (F, T) = -R (U, Ω), SI):",
            design.name,
            model.name()
        );
        print_matrix(&r);
    }
    Ok(())
}
