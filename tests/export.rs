//! `magswim export`: the exported design reloads to the same blpc, and the cut outline has the
//! film's perimeter.
mod common;
use magswim::export::outline_loops;
use magswim::shell::mesh::mesh_design;
use std::process::Command;

fn perimeter(lp: &[(f64, f64)]) -> f64 {
    (0..lp.len())
        .map(|k| {
            let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
            (b.0 - a.0).hypot(b.1 - a.1)
        })
        .sum()
}

#[test]
fn exported_design_reloads_to_the_same_blpc() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("spec");
    let bin = env!("CARGO_BIN_EXE_magswim");
    let o = Command::new(bin)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "export",
            "designs/carangiform.toml",
            "--mn",
            "300",
            "--fn",
            "5",
            "--cycles",
            "3",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let spec: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("spec.json")).unwrap()).unwrap();
    let predicted = spec["predictions"]["surrogate"]["blpc"].as_f64().unwrap();
    let o = Command::new(bin)
        .args([
            "simulate",
            out.join("design.toml").to_str().unwrap(),
            "--cycles",
            "3",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["blpc"].as_f64().unwrap(), predicted);
    assert!((v["mn"].as_f64().unwrap() - 300.0).abs() < 1e-9);
    let dxf = std::fs::read_to_string(out.join("outline.dxf")).unwrap();
    assert!(dxf.contains("LINE") && dxf.trim_end().ends_with("EOF"));
    assert!(
        std::fs::read_to_string(out.join("outline.svg"))
            .unwrap()
            .contains("<polygon")
    );
    assert!(
        std::fs::read_to_string(out.join("spec.md"))
            .unwrap()
            .contains("Magnetization")
    );
}

/// The outline of a rectangle is one loop of perimeter 2(L + W) (to round-off); an ellipse's is
/// within 0.5 % of Ramanujan's perimeter π[3(a + b) − √((3a + b)(a + 3b))].
#[test]
fn outline_has_the_film_perimeter() {
    let d = common::design("designs/drag-induced.toml", &[]);
    let loops = outline_loops(&mesh_design(&d, 0.05 * d.length()).unwrap());
    assert_eq!(loops.len(), 1);
    let (l, w) = (d.geometry.length_mm, d.geometry.width_mm);
    assert!(
        (perimeter(&loops[0]) - 2.0 * (l + w)).abs() < 1e-9,
        "{}",
        perimeter(&loops[0])
    );
    let e = common::design(
        "designs/carangiform.toml",
        &["geometry.outline=\"ellipse\""],
    );
    let loops = outline_loops(&mesh_design(&e, 0.02 * e.length()).unwrap());
    assert_eq!(loops.len(), 1);
    let (a, b) = (0.5 * e.geometry.length_mm, 0.5 * e.geometry.width_mm);
    let ramanujan = std::f64::consts::PI * (3.0 * (a + b) - ((3.0 * a + b) * (a + 3.0 * b)).sqrt());
    assert!(
        (perimeter(&loops[0]) / ramanujan - 1.0).abs() < 5e-3,
        "{} vs {ramanujan}",
        perimeter(&loops[0])
    );
}
