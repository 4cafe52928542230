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
use crate::io::design_file::load_design;
use crate::rod::RodModel;
use crate::shell::ShellModel;
use crate::sim::Simulator;
use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};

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

impl Model {
    /// The name the model reports ([`crate::sim::Simulator::name`]) and its settings prefix.
    pub fn name(self) -> &'static str {
        match self {
            Model::Surrogate => "surrogate",
            Model::Full => "full",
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
    #[arg(long)]
    pub mn: Option<f64>,
    /// Target fluid number Fn (sets the viscosity).
    #[arg(long = "fn")]
    pub fn_: Option<f64>,
    /// Magnetized fraction L0/L, keeping the profile's layout.
    #[arg(long)]
    pub l0_over_l: Option<f64>,
    /// Aspect ratio L/W at fixed film area.
    #[arg(long)]
    pub aspect_ratio: Option<f64>,
    /// Override any value: path.in.file=value (design), or surrogate.key=value / full.key=value
    /// (model settings).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Print one JSON object on stdout instead of a summary.
    #[arg(long)]
    pub json: bool,
}

impl DesignArgs {
    /// `design` as it is on `model`: no overrides, summary output.
    pub fn new(design: PathBuf, model: Model) -> Self {
        DesignArgs {
            design,
            model,
            mn: None,
            fn_: None,
            l0_over_l: None,
            aspect_ratio: None,
            set: Vec::new(),
            json: false,
        }
    }

    /// Loads the design with all overrides applied, and the model to run it on.
    pub fn load(&self) -> Result<(Design, Box<dyn Simulator>)> {
        self.load_as(self.model)
    }

    /// [`DesignArgs::load`] with `model` in place of `--model`.
    pub fn load_as(&self, model: Model) -> Result<(Design, Box<dyn Simulator>)> {
        // `surrogate.*` and `full.*` go to the models' settings (those of the other model are
        // ignored, so one command line can drive both); the rest to the design.
        let prefix = format!("{}.", model.name());
        let is_model = |s: &&String| {
            ["surrogate.", "full."]
                .iter()
                .any(|p| s.trim_start().starts_with(p))
        };
        let model_sets: Vec<String> = self
            .set
            .iter()
            .filter_map(|s| {
                s.trim_start()
                    .strip_prefix(prefix.as_str())
                    .map(str::to_string)
            })
            .collect();
        let design_sets: Vec<String> = self.set.iter().filter(|s| !is_model(s)).cloned().collect();
        let mut design = load_design(&self.design, &design_sets)
            .with_context(|| format!("loading design {}", self.design.display()))?;
        if let Some(r) = self.aspect_ratio {
            design.set_aspect_ratio(r)?;
        }
        if let Some(f) = self.l0_over_l {
            design.set_l0_over_l(f)?;
        }
        if let Some(mn) = self.mn {
            design.set_mn(mn)?;
        }
        if let Some(f) = self.fn_ {
            design.set_fn(f)?;
        }
        design.validate()?;
        let model: Box<dyn Simulator> = match model {
            Model::Surrogate => Box::new(RodModel::load(Some(&self.design), &model_sets)?),
            Model::Full => Box::new(ShellModel::load(Some(&self.design), &model_sets)?),
        };
        Ok((design, model))
    }
}

/// Parameters [`DesignArgs::assign`] knows by name, besides `direction_deg.K.PLANE` and dotted
/// design/model paths.
pub const PARAMETERS: [&str; 6] = [
    "mn",
    "fn",
    "l0_over_l",
    "aspect_ratio",
    "field_mt",
    "frequency_hz",
];

impl DesignArgs {
    /// Checks that `name` is a parameter [`DesignArgs::assign`] can set; `field` names it in
    /// the error.
    pub fn check_parameter(name: &str, field: &str) -> Result<(), InputError> {
        if PARAMETERS.contains(&name) || name.contains('.') {
            if name.starts_with("direction_deg.") {
                parse_direction(name, field)?;
            }
            return Ok(());
        }
        Err(InputError::invalid(
            field,
            format!(
                "unknown parameter {name:?}: use one of {}, direction_deg.K.PLANE (segment K's \
                 direction at an angle in the plane xz, yz or xy, from its first axis) or a dotted \
                 design/model path",
                PARAMETERS.join(", ")
            ),
        ))
    }

    /// Sets parameter `name` (see [`DesignArgs::check_parameter`]) to `value`.
    pub fn assign(&mut self, name: &str, value: f64) -> Result<(), InputError> {
        match name {
            "mn" => self.mn = Some(value),
            "fn" => self.fn_ = Some(value),
            "l0_over_l" => self.l0_over_l = Some(value),
            "aspect_ratio" => self.aspect_ratio = Some(value),
            "field_mt" => self.set.push(format!("field.amplitude_mt={value}")),
            "frequency_hz" => self.set.push(format!("field.frequency_hz={value}")),
            n if n.starts_with("direction_deg.") => {
                let set = segment_direction(n, value, n)?;
                self.set.push(set);
            }
            path => {
                Self::check_parameter(path, path)?;
                self.set.push(format!("{path}={value}"));
            }
        }
        Ok(())
    }
}

/// Segment K and the plane's axes (a, b) of `direction_deg.K.PLANE`; `field` names it in the
/// error.
fn parse_direction(name: &str, field: &str) -> Result<(usize, usize, usize), InputError> {
    let bad = || {
        InputError::invalid(
            field,
            format!(
                "{name:?}: expected direction_deg.K.PLANE with K a segment index and PLANE one of xz, yz, xy"
            ),
        )
    };
    let mut parts = name.split('.').skip(1);
    let k: usize = parts.next().and_then(|k| k.parse().ok()).ok_or_else(bad)?;
    let plane = parts.next().ok_or_else(bad)?;
    if parts.next().is_some() {
        return Err(bad());
    }
    let axis = |c: char| "xyz".find(c);
    let mut chars = plane.chars();
    let (Some(a), Some(b), None) = (
        chars.next().and_then(axis),
        chars.next().and_then(axis),
        chars.next(),
    ) else {
        return Err(bad());
    };
    if a == b {
        return Err(bad());
    }
    Ok((k, a, b))
}

/// `direction_deg.K.PLANE` at `deg` degrees as a `--set` of segment K's direction: the unit
/// vector at that angle from the plane's first axis towards its second.
fn segment_direction(name: &str, deg: f64, field: &str) -> Result<String, InputError> {
    let (k, a, b) = parse_direction(name, field)?;
    let mut d = [0.0; 3];
    d[a] = deg.to_radians().cos();
    d[b] = deg.to_radians().sin();
    Ok(format!(
        "magnetization.segments.{k}.direction=[{}, {}, {}]",
        d[0], d[1], d[2]
    ))
}

/// The value of parameter `name` (as for [`DesignArgs::assign`]) in `design`, where it has one.
pub fn parameter_value(design: &Design, name: &str) -> Option<f64> {
    let nd = design.nondim();
    match name {
        "mn" => Some(nd.mn),
        "fn" => Some(nd.fn_),
        "l0_over_l" => Some(nd.l0_over_l),
        "aspect_ratio" => Some(nd.aspect_ratio),
        "field_mt" => Some(design.field.amplitude_mt),
        "frequency_hz" => Some(design.field.frequency_hz),
        n if n.starts_with("direction_deg.") => {
            let (k, a, b) = parse_direction(n, n).ok()?;
            let crate::design::Magnetization::Segments { segments } = &design.magnetization else {
                return None;
            };
            let d = segments.get(k)?.direction?;
            Some(d[b].atan2(d[a]).to_degrees())
        }
        _ => None,
    }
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
                Some(crate::sim::SimError::Design(_) | crate::sim::SimError::Unsupported(_))
            )
    });
    if bad_input { 2 } else { 1 }
}

/// Design name for reports: the file stem.
pub fn design_label(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// direction_deg.K.PLANE gives the unit vector at the angle from the plane's first axis
    /// towards its second; malformed names are refused with the field named.
    #[test]
    fn segment_direction_parameter() {
        let set = segment_direction("direction_deg.1.zy", 90.0, "f").unwrap();
        assert!(
            set.starts_with("magnetization.segments.1.direction=["),
            "{set}"
        );
        let v: Vec<f64> = set
            .trim_end_matches(']')
            .split('[')
            .nth(1)
            .unwrap()
            .split(',')
            .map(|c| c.trim().parse().unwrap())
            .collect();
        assert!(
            v[0] == 0.0 && (v[1] - 1.0).abs() < 1e-15 && v[2].abs() < 1e-15,
            "{v:?}"
        );
        for bad in [
            "direction_deg.x.xz",
            "direction_deg.1.xx",
            "direction_deg.1.xq",
            "direction_deg.1",
        ] {
            let e = DesignArgs::check_parameter(bad, "--vary")
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("--vary"), "{bad}: {e}");
        }
        assert!(DesignArgs::check_parameter("thickness", "axes[0]").is_err());
        assert!(DesignArgs::check_parameter("geometry.thickness_mm", "axes[0]").is_ok());
    }
}
