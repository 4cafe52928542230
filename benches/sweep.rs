//! A surrogate sweep of 24 points (carangiform, Mn × Fn, 3 cycles at 100 steps) on 1 and 2
//! threads: points per second and the parallel efficiency.
//!
//! Run: `cargo bench --bench sweep`.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use magswim::model::ModelKind;
use magswim::sweep::plan::Plan;
use magswim::sweep::run::run_sweep;
use std::path::PathBuf;

fn sweep(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let design = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("designs/carangiform.toml");
    let plan_path = dir.path().join("plan.toml");
    std::fs::write(
        &plan_path,
        format!(
            "design = {:?}\ncycles = 3\n[[axes]]\nname = \"mn\"\nrange = {{ from = 50, to = 500, steps = 6 }}\n\
             [[axes]]\nname = \"fn\"\nvalues = [5, 10, 20, 30]\n",
            design.display().to_string()
        ),
    )
    .unwrap();
    let plan = Plan::load(&plan_path, &[ModelKind::Surrogate], &[]).unwrap();
    let mut g = c.benchmark_group("sweep_24_points_carangiform");
    g.sample_size(10)
        .throughput(Throughput::Elements(plan.len() as u64));
    let mut run = 0usize;
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(format!("{threads} threads"), |b| {
            b.iter(|| {
                run += 1;
                let out = dir.path().join(format!("run{run}"));
                pool.install(|| {
                    run_sweep(&plan, ModelKind::Surrogate, &out, (0, 1), false).unwrap()
                })
            })
        });
    }
    g.finish();
}

criterion_group!(benches, sweep);
criterion_main!(benches);
