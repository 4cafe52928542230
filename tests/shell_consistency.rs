//! Consistency of the bending elements on the offset-row lattice of a rectangle: a strip placed
//! exactly on a cylinder of curvature κ along x is in equilibrium away from its free ends, i.e.
//! carries no nodal force of order D κ, on the free edges included. Each triangle's neighbours
//! are translates of one another in the lattice, so the per-triangle curvature is in balance.
//! (On the grid of cells cut along diagonals mirrored per quadrant, the fitted element left
//! 1–2 D κ on the line x = L/2 where the diagonals flipped.)
//!
//! The cylinder has radius 20 L: the nodes on it make the flat triangles' edges chords, whose
//! membrane strain (of order (h/R)²) pulls the free edges by 5e-2 D κ at R = L and 2e-3 D κ at
//! R = 20 L; that is the membrane's, not the bending element's, and shrinks with h/R.
mod common;
use magswim::shell::assembly::{Bending, ShellAssembly};
use magswim::shell::element::ShellMaterial;
use magswim::shell::mesh::mesh_design;
use nalgebra::Vector3;

/// Largest nodal force over D κ at least 2.5 h from the ends, for the strip of width `w_mm` on
/// the cylinder of radius 20 L.
fn largest_residual(w_mm: f64, bending: Bending) -> f64 {
    let d = common::design(
        "tests/data/strip.toml",
        &[
            "material.poisson_ratio=0.0",
            &format!("geometry.width_mm={w_mm}"),
        ],
    );
    let (mat, l, h) = (ShellMaterial::of(&d), d.length(), 0.25e-3);
    let r = 20.0 * l;
    let mesh = mesh_design(&d, h).unwrap();
    let x: Vec<Vector3<f64>> = mesh
        .nodes
        .iter()
        .map(|p| Vector3::new(r * (p.x / r).sin(), p.y, r * (1.0 - (p.x / r).cos())))
        .collect();
    let mut asm = ShellAssembly::new(&mesh).unwrap();
    asm.bending = bending;
    asm.assemble(&mesh, &mat, &x, &Vector3::zeros());
    mesh.nodes
        .iter()
        .zip(&asm.grad)
        .filter(|(p, _)| p.x > 2.5 * h && p.x < l - 2.5 * h)
        .map(|(_, g)| g.norm() * r / mat.bending_stiffness())
        .fold(0.0, f64::max)
}

/// Both elements within 1e-2 D κ (seen 2.3e-3 and 4.8e-4 for W = 0.5 and 2 mm, both elements).
#[test]
fn strip_on_a_cylinder_is_in_equilibrium() {
    for bending in [Bending::Fitted, Bending::ShapeOperator] {
        for w_mm in [0.5, 2.0] {
            let r = largest_residual(w_mm, bending);
            assert!(
                r < 1e-2,
                "{bending:?}, W = {w_mm} mm: largest force {r:.3e} D κ"
            );
        }
    }
}
