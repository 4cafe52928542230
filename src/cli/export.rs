//! `magswim export`: a design as a lab specification (design file, outline SVG/DXF in mm, sheet
//! in JSON and Markdown with the predictions of one or both models).
use super::{DesignArgs, count};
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
    #[arg(long, default_value_t = 5, allow_negative_numbers = true, value_parser = count(1, 1000))]
    pub cycles: usize,
    /// Output directory: design.toml, outline.svg, outline.dxf, spec.json, spec.md.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(args: &ExportArgs) -> Result<()> {
    let mut models = vec![ModelKind::Surrogate];
    if args.verify.is_some() {
        models.push(ModelKind::Full);
    }
    // Both models' settings, so that the export carries every override.
    let setup = args
        .common
        .setup_for(&[ModelKind::Surrogate, ModelKind::Full])?;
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
