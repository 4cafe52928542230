//! Exporting a design as a specification a lab can fabricate and drive: the self-contained
//! design file, the film outline for the laser cutter (SVG and DXF, in mm), and a sheet (JSON
//! and Markdown) with the magnetization plan, field protocol, material, fluid and predictions.
use crate::design::{Design, Magnetization};
use crate::shell::mesh::ShellMesh;
use std::collections::HashMap;
use std::fmt::Write as _;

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
                            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                            let parts = seg
                                .parts
                                .as_ref()
                                .map_or(String::new(), |p| format!(", parts {p:?}"));
                            format!(
                                "x = {a:.3}–{b:.3} mm: along ({:.3}, {:.3}, {:.3}), {} kA/m{parts}",
                                d[0] / n,
                                d[1] / n,
                                d[2] / n,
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
