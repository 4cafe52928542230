//! Command-line interface: argument parsing and dispatch. No physics here.
mod deform;
mod export;
mod flow;
mod optimize;
mod plot;
mod reproduce;
mod resistance;
mod reverse;
mod simulate;
mod stability;
mod sweep;
mod verify;

use crate::design::Design;
use crate::error::InputError;
use crate::io::atomic::OutputDir;
use crate::model::ModelKind;
use crate::params::Parameter;
use crate::setup::Setup;
use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

pub use crate::setup::label as design_label;

/// magswim: design tool for magnetic soft robotic swimmers.
#[derive(Debug, Parser)]
#[command(name = "magswim", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Swim a design under its field protocol and report its speed (blpc) and status.
    Simulate(Box<simulate::SimulateArgs>),
    /// Static shape of the design clamped at one end in a static field.
    Deform(Box<deform::DeformArgs>),
    /// 6x6 resistance matrix of the rigid, undeformed body under the model's drag.
    Resistance(Box<resistance::ResistanceArgs>),
    /// Run a parametric sweep (plan file) in parallel, whole or one shard, resumably.
    Sweep(Box<sweep::SweepArgs>),
    /// Join the output directories of a sweep's shards into one CSV.
    Merge(Box<sweep::MergeArgs>),
    /// Colour map (PNG and SVG) of a results column over two others, regimes marked.
    Plot(Box<plot::PlotArgs>),
    /// Run the paper's studies of the five swimmers: sweeps, maps, and a report against Table 1.
    Reproduce(Box<reproduce::ReproduceArgs>),
    /// blpc per cycle after an initial tilt about x, y, z: maps, verdicts, stability margin.
    Stability(Box<stability::StabilityArgs>),
    /// Reverse the field during a run and report how the swimming direction follows.
    Reverse(Box<reverse::ReverseArgs>),
    /// The flow over the last cycle (full model): planes, streamlines, flow rates.
    Flow(Box<flow::FlowArgs>),
    /// Rerun designs or a sweep's best points on both models: table, parity plot, agreement.
    Verify(Box<verify::VerifyArgs>),
    /// Export a design as a lab specification: design file, outline SVG/DXF, sheet.
    Export(Box<export::ExportArgs>),
    /// The main job: the fastest steady, stable, contact-free design on the surrogate, verified
    /// on the full model and exported (default design: designs/carangiform.toml).
    Optimize(Box<optimize::OptimizeArgs>),
}

/// Which model answers.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Model {
    /// Kirchhoff rod + resistive-force theory (fast).
    Surrogate,
    /// Shell of constant-strain triangles in Stokes flow (regularized Stokeslets).
    Full,
}

impl From<Model> for ModelKind {
    fn from(m: Model) -> ModelKind {
        match m {
            Model::Surrogate => ModelKind::Surrogate,
            Model::Full => ModelKind::Full,
        }
    }
}

/// Options shared by every command that runs a swimmer.
#[derive(Debug, Clone, Args)]
pub struct DesignArgs {
    /// Design file (TOML), e.g. designs/carangiform.toml.
    pub design: PathBuf,
    /// Model to run.
    #[arg(long, value_enum, default_value = "surrogate")]
    pub model: Model,
    /// Target magnetic number Mn (sets the field amplitude).
    #[arg(long, allow_negative_numbers = true)]
    pub mn: Option<f64>,
    /// Target fluid number Fn (sets the viscosity).
    #[arg(long = "fn", allow_negative_numbers = true)]
    pub fn_: Option<f64>,
    /// Magnetized fraction L0/L, keeping the profile's layout.
    #[arg(long, allow_negative_numbers = true)]
    pub l0_over_l: Option<f64>,
    /// Aspect ratio L/W at fixed film area.
    #[arg(long, allow_negative_numbers = true)]
    pub aspect_ratio: Option<f64>,
    /// Override any value: path.in.file=value (design), or surrogate.key=value / full.key=value
    /// (model settings) / regimes.key=value (regime thresholds) / imperfection.key=value (the
    /// film's imperfection).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Print one JSON object on stdout instead of a summary.
    #[arg(long)]
    pub json: bool,
}

impl DesignArgs {
    /// The flags --aspect-ratio, --l0-over-l, --mn and --fn as parameters.
    pub fn params(&self) -> Vec<(Parameter, f64)> {
        [
            (Parameter::AspectRatio, self.aspect_ratio),
            (Parameter::L0OverL, self.l0_over_l),
            (Parameter::Mn, self.mn),
            (Parameter::Fn, self.fn_),
        ]
        .into_iter()
        .filter_map(|(p, v)| v.map(|v| (p, v)))
        .collect()
    }

    /// The setup of these arguments with the models `kinds` loaded, checked.
    pub fn setup_for(&self, kinds: &[ModelKind]) -> Result<Setup> {
        let setup = Setup::load(&self.design, &self.set, kinds)
            .with_context(|| format!("loading design {}", self.design.display()))?
            .with(&self.params());
        setup.design()?;
        Ok(setup)
    }

    /// The design with all overrides applied, and the model of --model.
    pub fn load(&self) -> Result<(Design, crate::model::Model)> {
        let kind = self.model.into();
        Ok(self.setup_for(&[kind])?.resolve(kind)?)
    }
}

/// clap parser of an integer flag in [lo, hi]: a negative or out-of-range value is refused with
/// the range named (exit code 2). Use with `allow_negative_numbers`, so that "-1" is a value.
fn count(lo: usize, hi: usize) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync {
    move |text| match text.trim().parse::<i128>() {
        Ok(v) if (lo as i128..=hi as i128).contains(&v) => Ok(v as usize),
        _ => Err(format!(
            "{text} is out of range: allowed integer in [{lo}, {hi}]"
        )),
    }
}

/// clap parser of a number flag in (lo, hi] (or [lo, hi] with `closed`): non-finite and
/// out-of-range values are refused with the range named (exit code 2).
fn number(
    lo: f64,
    hi: f64,
    closed: bool,
) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync {
    move |text| {
        let v: f64 = text
            .trim()
            .parse()
            .map_err(|_| format!("{text:?} is not a number"))?;
        crate::error::check_range("value", v, lo, hi, closed)
            .map(|()| v)
            .map_err(|e| e.to_string().replacen("value = ", "", 1))
    }
}

/// The output directory `out` (if any) with the files of `files` staged in it, to be committed
/// by [`finish`].
fn stage(
    out: Option<&std::path::Path>,
    files: impl FnOnce(&OutputDir) -> Result<()>,
) -> Result<Option<OutputDir>> {
    let Some(dir) = out else {
        return Ok(None);
    };
    let od = out_dir(dir)?;
    files(&od)?;
    Ok(Some(od))
}

/// The staged output directory `dir`; one that cannot be made (a file, an unwritable place) is
/// bad input naming --out.
fn out_dir(dir: &std::path::Path) -> Result<OutputDir, InputError> {
    OutputDir::create(dir)
        .map_err(|e| InputError::invalid("--out", format!("cannot write {}: {e}", dir.display())))
}

/// The ending every command shares: `summary` written as summary.json into `out` (beside what
/// the command staged there) and the directory committed, then the summary printed as one JSON
/// object (`json`) or as `text`.
fn finish(
    out: Option<OutputDir>,
    summary: &serde_json::Value,
    json: bool,
    text: impl FnOnce() -> String,
) -> Result<()> {
    if let Some(od) = out {
        od.write(
            "summary.json",
            serde_json::to_string_pretty(summary)?.as_bytes(),
        )?;
        od.commit()?;
    }
    if json {
        println!("{summary}");
    } else {
        println!("{}", text());
    }
    Ok(())
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate(a) => simulate::run(&a),
        Command::Deform(a) => deform::run(&a),
        Command::Resistance(a) => resistance::run(&a),
        Command::Sweep(a) => sweep::run(&a),
        Command::Merge(a) => sweep::run_merge(&a),
        Command::Plot(a) => plot::run(&a),
        Command::Reproduce(a) => reproduce::run(&a),
        Command::Stability(a) => stability::run(&a),
        Command::Reverse(a) => reverse::run(&a),
        Command::Flow(a) => flow::run(&a),
        Command::Verify(a) => verify::run(&a),
        Command::Export(a) => export::run(&a),
        Command::Optimize(a) => optimize::run(&a),
    }
}

/// Exit code for an error: 2 for bad input (design, settings, arguments, a command the model does
/// not offer yet), 1 otherwise.
pub fn exit_code(err: &anyhow::Error) -> i32 {
    let bad_input = err.chain().any(|e| {
        e.downcast_ref::<InputError>().is_some()
            || matches!(
                e.downcast_ref::<crate::sim::SimError>(),
                Some(crate::sim::SimError::Input(_) | crate::sim::SimError::Unsupported(_))
            )
    });
    if bad_input { 2 } else { 1 }
}
