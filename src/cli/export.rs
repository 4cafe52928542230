//! `magswim export`: a design as a lab specification (design file, outline SVG/DXF in mm, sheet
//! in JSON and Markdown with the predictions of one or both models).
use super::{DesignArgs, Model};
use crate::export::{magnetization_plan, outline_dxf, outline_loops, outline_svg};
use crate::io::atomic::OutputDir;
use crate::shell::mesh::mesh_design;
use crate::study::verify::predict;
use anyhow::Result;
use clap::{Args, ValueEnum};
use serde_json::{Value, json};
use std::fmt::Write as _;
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
    let mut models = vec![Model::Surrogate];
    if args.verify.is_some() {
        models.push(Model::Full);
    }
    let predictions = predict(&args.common, &models, args.cycles)?;
    let (dir, blpc) = write_spec(
        &args.common,
        predictions,
        args.cycles,
        serde_json::Map::new(),
        &args.out,
    )?;
    let (design, _) = args.common.load()?;
    println!(
        "{}: {} (surrogate blpc {blpc:.4})",
        dir.display(),
        design.name
    );
    Ok(())
}

/// Writes the specification of the design of `common` into `out` (design.toml, outline.svg,
/// outline.dxf, spec.json, spec.md), with `predictions` (run summaries of `cycles` cycles by
/// model name, from [`predict`]); `extra` entries are added to spec.json (and listed in
/// spec.md). Returns the directory and the surrogate blpc.
pub fn write_spec(
    common: &DesignArgs,
    predictions: serde_json::Map<String, Value>,
    cycles: usize,
    extra: serde_json::Map<String, Value>,
    out: &std::path::Path,
) -> Result<(PathBuf, f64)> {
    let (design, _) = common.load()?;
    let mesh = mesh_design(&design, 0.02 * design.length())
        .or_else(|_| mesh_design(&design, 0.046 * design.length()))
        .map_err(|e| crate::error::InputError::invalid("geometry", e.to_string()))?;
    let loops = outline_loops(&mesh);
    let nd = design.nondim();
    let command: Vec<String> = std::env::args().collect();
    let spec = json!({
        "name": design.name,
        "design_file": "design.toml",
        "outline": {"svg": "outline.svg", "dxf": "outline.dxf", "units": "mm", "loops": loops.len()},
        "geometry_mm": {"outline": design.geometry.outline, "length": design.geometry.length_mm, "width": design.geometry.width_mm, "thickness": design.geometry.thickness_mm},
        "magnetization_plan": magnetization_plan(&design),
        "magnetization_frame": "body frame = magnetizing fixture frame: x along the film from the rear (x = 0) to the front, y across the width, z normal to the film",
        "field": design.field,
        "material": design.material,
        "fluid": design.fluid,
        "nondimensional": {"mn": nd.mn, "fn": nd.fn_, "l0_over_l": nd.l0_over_l, "aspect_ratio": nd.aspect_ratio},
        "predictions": Value::Object(predictions.clone()),
        "extra": Value::Object(extra.clone()),
        "magswim_version": env!("CARGO_PKG_VERSION"),
        "command": command.join(" "),
    });
    let mut md = String::new();
    writeln!(md, "# {}: fabrication and drive sheet\n", design.name)?;
    writeln!(
        md,
        "Produced by magswim {} with `{}`.\n",
        env!("CARGO_PKG_VERSION"),
        command.join(" ")
    )?;
    writeln!(md, "## Film\n")?;
    writeln!(
        md,
        "- Outline {:?}, L = {} mm, W = {} mm, h = {} mm: cut outline.dxf / outline.svg (mm).",
        design.geometry.outline,
        design.geometry.length_mm,
        design.geometry.width_mm,
        design.geometry.thickness_mm
    )?;
    writeln!(
        md,
        "- Material: {} (E = {} kPa, ν = {}, M = {} kA/m; {}).",
        design.material.preset.as_deref().unwrap_or("custom"),
        design.material.youngs_modulus_kpa,
        design.material.poisson_ratio,
        design.material.remanent_magnetization_ka_per_m,
        design.material.source
    )?;
    writeln!(
        md,
        "\n## Magnetization (body frame = fixture frame: x rear → front, y across, z normal)\n"
    )?;
    for line in magnetization_plan(&design) {
        writeln!(md, "- {line}")?;
    }
    writeln!(md, "\n## Field and fluid\n")?;
    writeln!(md, "- Field: {}", serde_json::to_string(&design.field)?)?;
    writeln!(
        md,
        "- Fluid: {} Pa·s ({})",
        design.fluid.viscosity_pa_s,
        design.fluid.preset.as_deref().unwrap_or("custom")
    )?;
    writeln!(
        md,
        "- Mn = {:.1}, Fn = {:.2}, L0/L = {:.2}, L/W = {:.2}",
        nd.mn, nd.fn_, nd.l0_over_l, nd.aspect_ratio
    )?;
    writeln!(md, "\n## Predictions ({cycles} cycles)\n")?;
    writeln!(
        md,
        "| model | blpc | speed [mm/s] | status | min clearance [h] | phase lag [deg] |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|")?;
    for (name, p) in &predictions {
        writeln!(
            md,
            "| {name} | {:.4} | {:.3} | {} | {:.2} | {:.1} |",
            p["blpc"].as_f64().unwrap_or(f64::NAN),
            p["speed_mm_per_s"].as_f64().unwrap_or(f64::NAN),
            p["status"].as_str().unwrap_or(""),
            p["min_clearance_over_h"].as_f64().unwrap_or(f64::NAN),
            p["phase_lag_deg"].as_f64().unwrap_or(f64::NAN)
        )?;
    }
    for (key, value) in &extra {
        writeln!(
            md,
            "\n## {key}\n\n```json\n{}\n```",
            serde_json::to_string_pretty(value)?
        )?;
    }
    let od = OutputDir::create(out)?;
    od.write("design.toml", toml::to_string(&design)?.as_bytes())?;
    od.write("outline.svg", outline_svg(&loops).as_bytes())?;
    od.write("outline.dxf", outline_dxf(&loops).as_bytes())?;
    od.write("spec.json", serde_json::to_string_pretty(&spec)?.as_bytes())?;
    od.write("spec.md", md.as_bytes())?;
    let dir = od.commit()?;
    let blpc = predictions["surrogate"]["blpc"]
        .as_f64()
        .unwrap_or(f64::NAN);
    Ok((dir, blpc))
}
