//! Full-order swimming (shell + regularized Stokeslets): one field cycle of the carangiform and
//! drag-induced swimmers at the paper's resolution (ds = 0.046 L = 0.23 mm, 100 steps a cycle),
//! the cost of a step against the number of mesh nodes, and the two dense kernels of every step
//! and refactorization on the carangiform's mesh: the film's collocation fill and its nodal
//! mobility M G⁻¹.
//!
//! Run: `cargo bench --bench fsi` (about 6 minutes on 2 cores).
use criterion::{Criterion, criterion_group, criterion_main};
use magswim::fsi::FullModel;
use magswim::io::design_file::load_design;
use magswim::sim::{RunOptions, Simulator};
use magswim::stokes::Stokeslets;
use magswim::stokes::film::FilmQuadrature;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn model(sets: &[String]) -> FullModel {
    FullModel::load(Some(&repo("designs/x.toml")), sets).unwrap()
}

fn one_cycle(c: &mut Criterion) {
    let mut g = c.benchmark_group("fsi_one_cycle");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    for name in ["drag-induced", "carangiform"] {
        let d = load_design(&repo(&format!("designs/{name}.toml")), &[]).unwrap();
        let m = model(&[]);
        let nodes = m.mesh(&d).unwrap().nodes.len();
        let run = RunOptions {
            cycles: 1,
            ..Default::default()
        };
        g.bench_function(format!("{name} ({nodes} nodes)"), |b| {
            b.iter(|| black_box(m.simulate(&d, &run).unwrap().metrics.blpc))
        });
    }
    g.finish();
}

/// One cycle of ten steps (Δt = T/10) of the drag-induced swimmer on meshes from 0.1 L to
/// 0.023 L: the cost of a step against the number of nodes N.
fn step_scaling(c: &mut Criterion) {
    let d = load_design(&repo("designs/drag-induced.toml"), &[]).unwrap();
    let mut g = c.benchmark_group("fsi_10_steps_drag_induced");
    g.sample_size(10);
    let run = RunOptions {
        cycles: 1,
        ..Default::default()
    };
    for size in [0.1, 0.069, 0.046, 0.033, 0.023] {
        let m = model(&[
            format!("element_size_over_l={size}"),
            "steps_per_cycle=10".into(),
        ]);
        let nodes = m.mesh(&d).unwrap().nodes.len();
        g.bench_function(format!("ds {size} L ({nodes} nodes)"), |b| {
            b.iter(|| black_box(m.simulate(&d, &run).unwrap().steps))
        });
    }
    g.finish();
}

/// The collocation matrix of the carangiform's film at its reference shape, and the nodal
/// mobility M G⁻¹ formed from it in single precision (what each refactorization multiplies).
fn film_kernels(c: &mut Criterion) {
    let d = load_design(&repo("designs/carangiform.toml"), &[]).unwrap();
    let mesh = model(&[]).mesh(&d).unwrap();
    let film = FilmQuadrature::new(&mesh.nodes, &mesh.triangles).unwrap();
    let fluid = Stokeslets::free(film.blob(), d.viscosity());
    let n = 3 * mesh.nodes.len();
    let mut g = c.benchmark_group(format!("film_{}_nodes", mesh.nodes.len()));
    g.sample_size(20);
    let mut mt = faer::Mat::zeros(n, n);
    g.bench_function("collocation fill", |b| {
        b.iter(|| film.fill_collocation_transposed(&fluid, &mesh.nodes, &mut mt, None))
    });
    let single = mt.as_ref().map(|v| *v as f32);
    let inverse = film.mass_inverse().unwrap();
    let mut gather = faer::Mat::zeros(mesh.nodes.len(), n);
    let mut nodal = faer::Mat::zeros(n, n);
    g.bench_function("nodal mobility (f32)", |b| {
        b.iter(|| {
            film.nodal_mobility(
                single.transpose(),
                inverse.as_ref(),
                &mut gather,
                nodal.as_mut(),
                fluid.par,
            )
        })
    });
    g.finish();
}

criterion_group!(benches, one_cycle, step_scaling, film_kernels);
criterion_main!(benches);
