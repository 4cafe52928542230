//! Exporting a design as a specification a lab can fabricate and drive: the self-contained
//! design file, the film outline for the laser cutter (SVG and DXF, in mm), and a sheet (JSON
//! and Markdown) with the magnetization plan, field protocol, material, fluid and predictions.
use crate::design::{Design, Magnetization};
use crate::error::InputError;
use crate::io::atomic::OutputDir;
use crate::model::Model;
use crate::setup::Setup;
use crate::shell::mesh::{ShellMesh, mesh_design};
use crate::sim::Simulator;
use anyhow::Result;
use serde_json::{Value, json};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Closed boundary loops of the film (reference plane, mm), from the mesh edges that belong to
/// a single triangle. The outer outline and any internal cut-outs each give one loop.
pub fn outline_loops(mesh: &ShellMesh) -> Vec<Vec<(f64, f64)>> {
    let mut count: HashMap<(usize, usize), usize> = HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    // Directed boundary edges (counter-clockwise triangles leave the outside on the right).
    let mut next: HashMap<usize, usize> = HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if count[&(a.min(b), a.max(b))] == 1 {
                next.insert(a, b);
            }
        }
    }
    let mut loops = Vec::new();
    let mut starts: Vec<usize> = next.keys().copied().collect();
    starts.sort_unstable();
    for s in starts {
        if !next.contains_key(&s) {
            continue;
        }
        let mut lp = Vec::new();
        let mut v = s;
        while let Some(w) = next.remove(&v) {
            lp.push((mesh.nodes[v].x * 1e3, mesh.nodes[v].y * 1e3));
            v = w;
        }
        if lp.len() >= 3 {
            loops.push(lp);
        }
    }
    loops
}

/// SVG of the loops in mm (viewBox in mm, 1 user unit = 1 mm), cut lines 0.01 mm wide.
pub fn outline_svg(loops: &[Vec<(f64, f64)>]) -> String {
    let pts = loops.iter().flatten();
    let (x0, x1) = pts
        .clone()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let (y0, y1) = pts.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p.1), b.max(p.1))
    });
    let m = 0.5;
    let (w, h) = (x1 - x0 + 2.0 * m, y1 - y0 + 2.0 * m);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.3}mm\" height=\"{h:.3}mm\" viewBox=\"{:.4} {:.4} {w:.4} {h:.4}\">\n",
        x0 - m,
        -(y1 + m)
    );
    for lp in loops {
        let d: Vec<String> = lp
            .iter()
            .map(|p| format!("{:.4},{:.4}", p.0, -p.1))
            .collect();
        let _ = writeln!(
            s,
            "  <polygon points=\"{}\" fill=\"none\" stroke=\"black\" stroke-width=\"0.01\"/>",
            d.join(" ")
        );
    }
    s.push_str("</svg>\n");
    s
}

/// ASCII DXF (R12, millimetres, LINE entities on layer CUT) of the loops.
pub fn outline_dxf(loops: &[Vec<(f64, f64)>]) -> String {
    let mut s = String::from(
        "0\nSECTION\n2\nHEADER\n9\n$INSUNITS\n70\n4\n0\nENDSEC\n0\nSECTION\n2\nENTITIES\n",
    );
    for lp in loops {
        for k in 0..lp.len() {
            let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
            let _ = write!(
                s,
                "0\nLINE\n8\nCUT\n10\n{:.4}\n20\n{:.4}\n30\n0.0\n11\n{:.4}\n21\n{:.4}\n31\n0.0\n",
                a.0, a.1, b.0, b.1
            );
        }
    }
    s.push_str("0\nENDSEC\n0\nEOF\n");
    s
}

/// The magnetization plan in words: which stretch of the film (mm from the rear, x = 0), which
/// direction in the body frame (x along the film to the front, y across, z normal), magnitude.
pub fn magnetization_plan(design: &Design) -> Vec<String> {
    let l = design.geometry.length_mm;
    match &design.magnetization {
        Magnetization::Segments { segments } => {
            let mut s0 = 0.0;
            segments
                .iter()
                .filter_map(|seg| {
                    let (a, b) = (s0 * l, (s0 + seg.length) * l);
                    s0 += seg.length;
                    if seg.length == 0.0 {
                        return None;
                    }
                    Some(match (seg.direction, seg.magnitude_ka_per_m) {
                        (None, _) | (_, Some(0.0)) => {
                            format!("x = {a:.3}–{b:.3} mm: not magnetized")
                        }
                        (Some(d), m) => {
                            let u = crate::design::unit_vector(d).unwrap_or_default();
                            let parts = seg
                                .parts
                                .as_ref()
                                .map_or(String::new(), |p| format!(", parts {p:?}"));
                            format!(
                                "x = {a:.3}–{b:.3} mm: along ({:.3}, {:.3}, {:.3}), {} kA/m{parts}",
                                u.x,
                                u.y,
                                u.z,
                                m.unwrap_or(design.material.remanent_magnetization_ka_per_m)
                            )
                        }
                    })
                })
                .collect()
        }
        Magnetization::Harmonic(h) => vec![format!(
            "x = {:.3}–{:.3} mm: direction turning from {:?} towards {:?}, {} turns, phase {}°, {} kA/m; rest not magnetized",
            h.start * l,
            (h.start + h.length) * l,
            h.from,
            h.to,
            h.turns,
            h.phase_deg,
            h.magnitude_ka_per_m
                .unwrap_or(design.material.remanent_magnetization_ka_per_m)
        )],
    }
}

/// Stages models/surrogate.toml, models/full.toml (for the models `setup` loaded),
/// models/regimes.toml and models/imperfection.toml with every setting as the setup has it,
/// overrides applied: the design beside them reads them first, so it reloads to the exported
/// predictions.
fn write_models(setup: &Setup, od: &OutputDir) -> Result<()> {
    let header = |what: &str| {
        format!(
            "# {what} with which magswim {} made the predictions of spec.json (read by ../design.toml).\n",
            env!("CARGO_PKG_VERSION")
        )
    };
    let mut shared = None;
    for m in setup.models()? {
        let (file, what, text) = match &m {
            Model::Surrogate(r) => (
                "surrogate.toml",
                "Surrogate settings",
                toml::to_string(&r.settings)?,
            ),
            Model::Full(f) => (
                "full.toml",
                "Full-model settings",
                toml::to_string(&f.settings)?,
            ),
        };
        od.write_in("models", file, (header(what) + &text).as_bytes())?;
        shared = Some((m.thresholds(), m.imperfection()));
    }
    if let Some((th, im)) = shared {
        let text = header("Regime thresholds") + &toml::to_string(&th)?;
        od.write_in("models", "regimes.toml", text.as_bytes())?;
        let text = header("Imperfection") + &toml::to_string(&im)?;
        od.write_in("models", "imperfection.toml", text.as_bytes())?;
    }
    Ok(())
}

/// Writes the specification of the design of `setup` into `out` (design.toml, outline.svg,
/// outline.dxf, spec.json, spec.md), with `predictions` (run summaries of `cycles` cycles by
/// model name, from [`crate::study::verify::predict`]); `extra` entries are added to spec.json
/// (and listed in spec.md). Returns the directory and the surrogate blpc.
pub fn write_spec(
    setup: &Setup,
    predictions: serde_json::Map<String, Value>,
    cycles: usize,
    extra: serde_json::Map<String, Value>,
    out: &std::path::Path,
) -> Result<(PathBuf, f64)> {
    let design = setup.design()?;
    let mesh = mesh_design(&design, 0.02 * design.length())
        .or_else(|_| mesh_design(&design, 0.046 * design.length()))
        .map_err(|e| InputError::invalid("geometry", e.to_string()))?;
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
    write_models(setup, &od)?;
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
