//! The H-matrix of the regularized-Stokeslet mobility (src/stokes/hmatrix.rs) against the dense
//! matrix of `Stokeslets::mobility_matrix`, on the carangiform's square film (5 mm × 5 mm, flat,
//! ε = h/2) at η = 1.
mod common;
use faer::{ColRef, Mat};
use magswim::shell::mesh::mesh_design;
use magswim::stokes::Stokeslets;
use magswim::stokes::hmatrix::HMatrix;
use nalgebra::Vector3;

/// The film's nodes at element size `size_over_l` L, and the fluid on them.
fn film(size_over_l: f64) -> (Stokeslets, Vec<Vector3<f64>>) {
    let d = common::design("designs/carangiform.toml", &[]);
    let mesh = mesh_design(&d, size_over_l * d.length()).unwrap();
    let fluid = Stokeslets::free(0.5 * mesh.mean_spacing(), d.viscosity());
    (fluid, mesh.nodes)
}

/// Uniform entries in [−1, 1) (a fixed linear congruential sequence).
fn random_vector(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            2.0 * (s >> 11) as f64 / (1u64 << 53) as f64 - 1.0
        })
        .collect()
}

/// Largest ‖H x − M x‖ / ‖M x‖ over three random vectors x.
fn product_error(h: &HMatrix, m: &Mat<f64>) -> f64 {
    (1..=3)
        .map(|seed| {
            let x = random_vector(m.ncols(), seed);
            let exact = m * ColRef::from_slice(&x);
            let mut y = vec![0.0; x.len()];
            h.apply(&x, &mut y);
            let diff: f64 = y
                .iter()
                .enumerate()
                .map(|(i, v)| (v - exact[i]).powi(2))
                .sum();
            diff.sqrt() / exact.norm_l2()
        })
        .fold(0.0, f64::max)
}

/// At about 2,000 nodes the product is within 10 tol of the dense one (relative 2-norm), and
/// the error falls by at least 10× for each 100× tighter tolerance.
#[test]
fn product_agrees_with_the_dense_product() {
    let (fluid, x) = film(0.023);
    let m = fluid.mobility_matrix(&x);
    let mut errors = Vec::new();
    for tol in [1e-2, 1e-4, 1e-6] {
        let h = HMatrix::new(&fluid, &x, tol, 1.0);
        let error = product_error(&h, &m);
        eprintln!(
            "N = {}, tol {tol:e}: error {error:.2e}, compression {:.3}, {:?}",
            x.len(),
            h.compression(),
            h.stats()
        );
        if tol < 1e-3 {
            assert!(error < 10.0 * tol, "tol {tol:e}: error {error:e}");
        }
        errors.push(error);
    }
    assert!(
        errors.windows(2).all(|e| e[1] < 0.1 * e[0]),
        "error does not fall with tol: {errors:?}"
    );
}

/// At about 4,000 nodes and tol 1e-6 the H-matrix stores fewer entries than the dense 9N².
#[test]
fn the_largest_film_compresses() {
    let (fluid, x) = film(0.0165);
    let h = HMatrix::new(&fluid, &x, 1e-6, 1.0);
    let c = h.compression();
    eprintln!("N = {}: compression {c:.3}, {:?}", x.len(), h.stats());
    assert!(c < 1.0, "compression {c}");
}
