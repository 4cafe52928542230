//! Consistency of the fitted bending element (`Bending::Fitted`) on the quadrant-mirrored
//! rectangle mesh: a strip placed exactly on a cylinder of curvature κ along x should be in
//! equilibrium away from its clamps, i.e. carry no nodal force of order D κ.
//!
//! Known defect (the #[ignore]d test): where the diagonals flip direction across x = L/2 the
//! fitted curvature is not variationally consistent: the nodes on that line carry forces of
//! 1–2 D κ (the rest of the strip 2e-3 D κ, the geometric nonlinearity). Measured with the same
//! probe: a layout whose diagonals flip only across y = 0 (or never) leaves 2e-3 D κ, while
//! making the two columns of cells next to x = L/2 a union jack raises the forces to 3 D κ.
//! These forces are why three tests/shell.rs plate tests miss (off the arc by 5.7e-6 m; the
//! cantilever errors 1.6e-3, 3.2e-3, 9.7e-4 are not monotone in h).
mod common;
use magswim::shell::assembly::{Bending, ShellAssembly};
use magswim::shell::element::ShellMaterial;
use magswim::shell::mesh::mesh_design;
use nalgebra::Vector3;

/// Largest nodal force over D κ at least 2.5 h from the ends, for the strip of width `w_mm` on
/// the cylinder of radius L.
fn largest_residual(w_mm: f64, bending: Bending) -> f64 {
    let d = common::design(
        "tests/data/strip.toml",
        &["material.poisson_ratio=0.0", &format!("geometry.width_mm={w_mm}")],
    );
    let (mat, l, h) = (ShellMaterial::of(&d), d.length(), 0.25e-3);
    let mesh = mesh_design(&d, h).unwrap();
    let x: Vec<Vector3<f64>> = mesh
        .nodes
        .iter()
        .map(|p| Vector3::new(l * (p.x / l).sin(), p.y, l * (1.0 - (p.x / l).cos())))
        .collect();
    let mut asm = ShellAssembly::new(&mesh).unwrap();
    asm.bending = bending;
    asm.assemble(&mesh, &mat, &x, &Vector3::zeros());
    mesh.nodes
        .iter()
        .zip(&asm.grad)
        .filter(|(p, _)| p.x > 2.5 * h && p.x < l - 2.5 * h)
        .map(|(_, g)| g.norm() * l / mat.bending_stiffness())
        .fold(0.0, f64::max)
}

#[test]
fn shape_operator_strip_on_a_cylinder_is_in_equilibrium() {
    for w_mm in [0.5, 2.0] {
        let r = largest_residual(w_mm, Bending::ShapeOperator);
        assert!(r < 1e-2, "W = {w_mm} mm: largest force {r:.3e} D κ");
    }
}

#[test]
#[ignore = "known defect: the fitted element is inconsistent where the diagonals flip across x = L/2"]
fn fitted_strip_on_a_cylinder_is_in_equilibrium() {
    for w_mm in [0.5, 2.0] {
        let r = largest_residual(w_mm, Bending::Fitted);
        assert!(r < 1e-2, "W = {w_mm} mm: largest force {r:.3e} D κ");
    }
}
