//! Full-order solid: assembly of energy, forces and stiffness for the carangiform mesh at the
//! paper's resolution (and coarser/finer), and one static solve (magnetic cantilever).
//!
//! Run: `cargo bench --bench shell`.
use criterion::{Criterion, criterion_group, criterion_main};
use magswim::fsi::FullModel;
use magswim::io::design_file::load_design;
use magswim::shell::assembly::ShellAssembly;
use magswim::shell::element::ShellMaterial;
use magswim::shell::mesh::mesh_design;
use magswim::sim::{Clamp, DeformRequest, Simulator};
use nalgebra::Vector3;
use std::hint::black_box;
use std::path::PathBuf;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn assembly(c: &mut Criterion) {
    let d = load_design(&repo("designs/carangiform.toml"), &[]).unwrap();
    let mat = ShellMaterial {
        youngs_modulus: d.youngs_modulus(),
        poisson_ratio: d.material.poisson_ratio,
        thickness: d.thickness(),
    };
    let mut g = c.benchmark_group("shell_assembly_carangiform");
    for (label, ds) in [
        ("ds=0.46mm", 0.46e-3),
        ("ds=0.23mm", 0.23e-3),
        ("ds=0.115mm", 0.115e-3),
    ] {
        let mesh = mesh_design(&d, ds).unwrap();
        let mut asm = ShellAssembly::new(&mesh).unwrap();
        let x: Vec<Vector3<f64>> = mesh
            .nodes
            .iter()
            .map(|p| p + Vector3::new(0.0, 0.0, 0.05 * p.x * p.x / d.length()))
            .collect();
        let b = Vector3::new(0.0, 0.0, 0.01);
        g.bench_function(
            format!("{label} ({} triangles)", mesh.triangles.len()),
            |bch| {
                bch.iter(|| {
                    asm.assemble(&mesh, &mat, &x, &b);
                    black_box(asm.energy)
                })
            },
        );
    }
    g.finish();
}

fn static_solve(c: &mut Criterion) {
    let path = repo("designs/carangiform.toml");
    let d = load_design(&path, &[]).unwrap();
    let model = FullModel::load(Some(&path), &[]).unwrap();
    let mut g = c.benchmark_group("shell_static_solve");
    g.sample_size(10);
    let req = DeformRequest {
        field_mt: 1.0,
        angle_deg: 90.0,
        clamp: Clamp::S0,
    };
    g.bench_function("carangiform ds=0.23mm, 1 mT at 90 deg", |bch| {
        bch.iter(|| black_box(model.deform(&d, &req).unwrap().tip_z_over_l))
    });
    g.finish();
}

criterion_group!(benches, assembly, static_solve);
criterion_main!(benches);
