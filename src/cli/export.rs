//! `magswim export`: a design as a lab specification (design file, outline SVG/DXF in mm, sheet
//! in JSON and Markdown with the predictions of one or both models).
use super::DesignArgs;
use crate::export::write_spec;
use crate::model::ModelKind;
use crate::numerics::parallel::all_threads;
use crate::study::verify::predict;
use anyhow::Result;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// A second model to predict with.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum VerifyModel {
    Full,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    #[command(flatten)]
    pub common: DesignArgs,
    /// Also predict with the full model.
    #[arg(long, value_enum)]
    pub verify: Option<VerifyModel>,
    /// Cycles of the predictions.
    #[arg(long, default_value_t = 5)]
    pub cycles: usize,
    /// Output directory: design.toml, outline.svg, outline.dxf, spec.json, spec.md.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: &ExportArgs) -> Result<()> {
    crate::error::check_count("--cycles", args.cycles, 1, 1000)?;
    let mut models = vec![ModelKind::Surrogate];
    if args.verify.is_some() {
        models.push(ModelKind::Full);
    }
    let setup = args.common.setup_for(&models)?;
    let predictions = predict(&setup, &models, args.cycles, all_threads())?;
    let (dir, blpc) = write_spec(
        &setup,
        predictions,
        args.cycles,
        serde_json::Map::new(),
        &args.out,
    )?;
    let design = setup.design()?;
    println!(
        "{}: {} (surrogate blpc {blpc:.4})",
        dir.display(),
        design.name
    );
    Ok(())
}
