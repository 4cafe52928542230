//! Parallelism at one level: studies and sweeps run their independent runs in parallel and each
//! run sequentially, so no parallel kernel starts inside a rayon worker; and how a run is
//! parallelised does not change its answer. Its own test binary, so the process-wide counter of
//! nested kernels sees only these tests.
mod common;
use magswim::fsi::FullModel;
use magswim::numerics::parallel::{Par, all_threads, nested_kernel_runs};
use magswim::sim::{RunOptions, Simulator};
use magswim::study::stability::stability;
use rayon::prelude::*;

fn coarse_full() -> FullModel {
    FullModel::load(
        Some(&common::repo("designs/x.toml")),
        &[
            "element_size_over_l=0.15".into(),
            "steps_per_cycle=20".into(),
        ],
    )
    .unwrap()
}

/// A full-model stability study (five tilted runs in parallel) and a sequential run inside a
/// parallel loop start no nested parallel kernel; a run with all threads inside a parallel loop
/// does (the counter works). The carangiform's blpc is the same whether its kernels run on all
/// threads or sequentially: to the last bit on this coarse mesh; faer's parallel and sequential
/// dense kernels may round differently on others (seen: 2e-14 relative at the default mesh).
#[test]
fn one_level_of_parallelism_and_the_same_answer() {
    let model = coarse_full();
    let d = common::design("designs/carangiform.toml", &[]);
    let before = nested_kernel_runs();
    let st = stability(
        &model,
        &d,
        &['y', 'z'],
        &[0.0, 30.0, 60.0],
        1,
        0.1,
        all_threads(),
    )
    .unwrap();
    assert_eq!(st.runs.len(), 5);
    let run = |par: Par| RunOptions {
        cycles: 1,
        par,
        ..Default::default()
    };
    let seq: Vec<f64> = [0, 1]
        .par_iter()
        .map(|_| model.simulate(&d, &run(Par::Seq)).unwrap().metrics.blpc)
        .collect();
    assert_eq!(
        nested_kernel_runs(),
        before,
        "a kernel ran parallel inside a parallel loop"
    );
    let all = model
        .simulate(&d, &run(all_threads()))
        .unwrap()
        .metrics
        .blpc;
    assert_eq!(
        nested_kernel_runs(),
        before,
        "a top-level run is not nested"
    );
    assert!(
        (all - seq[0]).abs() <= 1e-12 * all.abs(),
        "all threads {all}, sequential {}",
        seq[0]
    );
    assert_eq!(seq[0].to_bits(), seq[1].to_bits());
    let _: Vec<f64> = [0, 1]
        .par_iter()
        .map(|_| {
            model
                .simulate(&d, &run(all_threads()))
                .unwrap()
                .metrics
                .blpc
        })
        .collect();
    assert!(nested_kernel_runs() > before, "nested kernels are counted");
}
