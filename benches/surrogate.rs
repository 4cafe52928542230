//! Surrogate speed: 5 cycles of each paper swimmer at the default resolution, at the paper's
//! best (Mn, Fn) point; the cost of one cycle versus segments per length; and one cycle of each
//! swimmer with the film hydrodynamics, and of the carangiform against the carried mesh's
//! element size.
//!
//! Run: `cargo bench --bench surrogate` (`-- film` for the film groups alone).
use criterion::{Criterion, criterion_group, criterion_main};
use magswim::io::design_file::load_design;
use magswim::rod::RodModel;
use magswim::sim::{RunOptions, Simulator};
use std::hint::black_box;
use std::path::PathBuf;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Benches `cycles` cycles of `d` on `model` as `name` in group `g`.
fn bench_run(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    model: &RodModel,
    d: &magswim::design::Design,
    cycles: usize,
) {
    let run = RunOptions {
        cycles,
        ..Default::default()
    };
    g.bench_function(name, |b| {
        b.iter(|| black_box(model.simulate(d, &run).unwrap().metrics.blpc))
    });
}

fn paper_swimmers(c: &mut Criterion) {
    let mut g = c.benchmark_group("surrogate_5_cycles");
    g.sample_size(10);
    // (design, Mn, Fn) of the paper's Table 1 maxima.
    for (name, mn, fn_) in [
        ("finger-shaped", 191.0, 5.0),
        ("field-induced", 398.0, 5.0),
        ("drag-induced", 53.0, 15.0),
        ("carangiform", 526.0, 5.0),
        ("anguilliform", 255.0, 5.0),
    ] {
        let path = repo(&format!("designs/{name}.toml"));
        let mut d = load_design(&path, &[]).unwrap();
        d.set_mn(mn).unwrap();
        d.set_fn(fn_).unwrap();
        let model = RodModel::load(Some(&path), &[]).unwrap();
        bench_run(&mut g, name, &model, &d, 5);
    }
    g.finish();
}

fn scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("carangiform_1_cycle_vs_segments");
    g.sample_size(10);
    let path = repo("designs/carangiform.toml");
    let mut d = load_design(&path, &[]).unwrap();
    d.set_mn(526.0).unwrap();
    d.set_fn(5.0).unwrap();
    for n in [12, 24, 48, 96] {
        let model = RodModel::load(Some(&path), &[format!("segments_per_length={n}")]).unwrap();
        bench_run(&mut g, &n.to_string(), &model, &d, 1);
    }
    g.finish();
}

/// The five designs at their own (Mn, Fn), one cycle, with the film hydrodynamics.
fn film_swimmers(c: &mut Criterion) {
    let mut g = c.benchmark_group("film_1_cycle");
    g.sample_size(10);
    for name in [
        "carangiform",
        "anguilliform",
        "drag-induced",
        "field-induced",
        "finger-shaped",
    ] {
        let path = repo(&format!("designs/{name}.toml"));
        let d = load_design(&path, &[]).unwrap();
        let model = RodModel::load(Some(&path), &["hydrodynamics=film".into()]).unwrap();
        bench_run(&mut g, name, &model, &d, 1);
    }
    g.finish();
}

/// The carangiform's cycle against the carried mesh's element length (1/L: elements along).
fn film_scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("film_carangiform_1_cycle_vs_elements_along");
    g.sample_size(10);
    let path = repo("designs/carangiform.toml");
    let d = load_design(&path, &[]).unwrap();
    for n in [6, 12, 24] {
        let sets = [
            "hydrodynamics=film".to_string(),
            format!("film_element_over_l={}", 1.0 / n as f64),
        ];
        let model = RodModel::load(Some(&path), &sets).unwrap();
        bench_run(&mut g, &n.to_string(), &model, &d, 1);
    }
    g.finish();
}

criterion_group!(
    benches,
    paper_swimmers,
    scaling,
    film_swimmers,
    film_scaling
);
criterion_main!(benches);
