//! `magswim reproduce`: the paper's studies of the five swimmers, maps and a report.
use super::Model;
use crate::sweep::reproduce::reproduce;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Model to run the studies on (the full model uses a coarser grid).
    #[arg(long, value_enum, default_value = "surrogate")]
    pub model: Model,
    /// Output folder: one resumable sweep per swimmer and study, maps, report.md.
    #[arg(long, default_value = "reproduce")]
    pub out: PathBuf,
    /// Folder holding the five design files.
    #[arg(long, default_value = "designs")]
    pub designs: PathBuf,
}

pub fn run(args: &ReproduceArgs) -> Result<()> {
    let report = reproduce(args.model.into(), &args.designs, &args.out)?;
    println!("{}", report.display());
    Ok(())
}
