//! `magswim reproduce`: the paper's studies of the five swimmers, maps and a report.
use super::Model;
use crate::sweep::reproduce::{FnUnits, reproduce};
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
    /// How the paper's Fn is read: `f` as the tool defines it, or `omega`, formed with the
    /// angular frequency (every Fn of the paper divided by 2π before it is run).
    #[arg(long, value_enum, default_value = "f")]
    pub fn_units: Units,
    /// Folder holding the five design files.
    #[arg(long, default_value = "designs")]
    pub designs: PathBuf,
}

/// The paper's fluid-number units, as the flag names them.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Units {
    F,
    Omega,
}

impl From<Units> for FnUnits {
    fn from(u: Units) -> FnUnits {
        match u {
            Units::F => FnUnits::Frequency,
            Units::Omega => FnUnits::Angular,
        }
    }
}

pub fn run(args: &ReproduceArgs) -> Result<()> {
    let report = reproduce(
        args.model.into(),
        args.fn_units.into(),
        &args.designs,
        &args.out,
    )?;
    println!("{}", report.display());
    Ok(())
}
