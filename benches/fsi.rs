//! Full-order swimming (shell + regularized Stokeslets): one field cycle of the carangiform and
//! drag-induced swimmers at the paper's resolution (ds = 0.046 L = 0.23 mm, 100 steps a cycle),
//! and the cost of a step against the number of mesh nodes.
//!
//! Run: `cargo bench --bench fsi` (about 5 minutes on 2 cores).
use criterion::{Criterion, criterion_group, criterion_main};
use magswim::fsi::FullModel;
use magswim::io::design_file::load_design;
use magswim::sim::{RunOptions, Simulator};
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
        g.bench_function(format!("{nodes} nodes"), |b| {
            b.iter(|| black_box(m.simulate(&d, &run).unwrap().steps))
        });
    }
    g.finish();
}

criterion_group!(benches, one_cycle, step_scaling);
criterion_main!(benches);
