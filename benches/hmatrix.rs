//! The H-matrix of the regularized-Stokeslet mobility (src/stokes/hmatrix.rs, tol 1e-6, η = 1)
//! against the dense matrix, on the carangiform's square film refined from about 500 to 8,000
//! nodes: the dense fill (`fill_mobility`) and product (faer) against the H-matrix build and
//! product. The dense ones stop at about 4,000 nodes (9N² doubles are 1.1 GB there, 4.6 GB at
//! 8,000).
//!
//! Run: `cargo bench --bench hmatrix`.
use criterion::{Criterion, criterion_group, criterion_main};
use faer::linalg::matmul::matmul;
use faer::{Accum, ColMut, ColRef, Mat};
use magswim::io::design_file::load_design;
use magswim::shell::mesh::mesh_design;
use magswim::stokes::Stokeslets;
use magswim::stokes::hmatrix::HMatrix;
use std::hint::black_box;
use std::path::PathBuf;

const TOL: f64 = 1e-6;
const ETA: f64 = 1.0;
/// Largest node count with dense kernels.
const DENSE_MAX_NODES: usize = 4500;

fn hmatrix_vs_dense(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("designs/carangiform.toml");
    let d = load_design(&path, &[]).unwrap();
    for size_over_l in [0.046, 0.033, 0.023, 0.0165, 0.0114] {
        let mesh = mesh_design(&d, size_over_l * d.length()).unwrap();
        let fluid = Stokeslets::free(0.5 * mesh.mean_spacing(), d.viscosity());
        let (x, n) = (&mesh.nodes, 3 * mesh.nodes.len());
        let f: Vec<f64> = (0..n).map(|i| ((i % 7) as f64 - 3.0) * 1e-6).collect();
        let mut u = vec![0.0; n];
        let mut g = c.benchmark_group(format!("hmatrix_{}_nodes", x.len()));
        g.sample_size(10);
        if x.len() <= DENSE_MAX_NODES {
            let mut m = Mat::zeros(n, n);
            g.bench_function("dense fill", |b| b.iter(|| fluid.fill_mobility(x, &mut m)));
            g.bench_function("dense product", |b| {
                b.iter(|| {
                    let dst = ColMut::from_slice_mut(&mut u).as_mat_mut();
                    let rhs = ColRef::from_slice(&f).as_mat();
                    matmul(dst, Accum::Replace, &m, rhs, 1.0, fluid.par);
                    black_box(u[0])
                })
            });
        }
        g.bench_function("H build", |b| {
            b.iter(|| black_box(HMatrix::new(&fluid, x, TOL, ETA).compression()))
        });
        let h = HMatrix::new(&fluid, x, TOL, ETA);
        g.bench_function("H product", |b| {
            b.iter(|| {
                h.apply(&f, &mut u);
                black_box(u[0])
            })
        });
        g.finish();
    }
}

criterion_group!(benches, hmatrix_vs_dense);
criterion_main!(benches);
