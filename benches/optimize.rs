//! The optimizer's costs: one clarabel trust-region step (3 variables, 6 margins), one swimmer
//! evaluation (carangiform, 5 cycles, plus the 4 tilted runs of the pitch/yaw stability
//! constraint), and a whole small search on 2 threads.
//!
//! Run: `cargo bench --bench optimize`.
use criterion::{Criterion, criterion_group, criterion_main};
use magswim::design::Bound;
use magswim::model::ModelKind;
use magswim::optimize::problem::{Evaluator, StabilitySpec, SwimmerProblem};
use magswim::optimize::qp::{LocalModel, trust_step};
use magswim::optimize::search;
use magswim::optimize::solver::{Objective, Settings, TrustRegion};
use magswim::params::Parameter;
use magswim::setup::Setup;
use std::path::PathBuf;

fn problem() -> SwimmerProblem {
    let bound = |name: &str, lower, upper| Bound {
        name: name.into(),
        lower,
        upper,
    };
    let variables = vec![
        bound("l0_over_l", 0.1, 1.0),
        bound("aspect_ratio", 1.0, 8.0),
        bound("field_mt", 2.0, 20.0),
    ];
    SwimmerProblem {
        base: Setup::load(
            &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("designs/carangiform.toml"),
            &[],
            &[ModelKind::Surrogate],
        )
        .unwrap(),
        parameters: variables
            .iter()
            .map(|v| Parameter::parse(&v.name, "bench").unwrap())
            .collect(),
        variables,
        model: ModelKind::Surrogate,
        cycles: 5,
        stability: Some(StabilitySpec {
            axes: vec!['y', 'z'],
            angles_deg: vec![45.0, 90.0],
            tolerance: 0.1,
        }),
        bidirectional: None,
        goal: magswim::optimize::problem::Goal::Blpc,
        par: magswim::numerics::parallel::Par::Seq,
        runs: None,
    }
}

fn optimize(c: &mut Criterion) {
    let model = LocalModel {
        gradient: vec![-1.0, 0.3, -0.5],
        curvature: vec![2.0, 0.0, 1.0],
        constraints: vec![0.5, -0.2, 1.0, 2.0, 0.1, 3.0],
        jacobian: (0..6).map(|j| vec![0.1 * j as f64, -0.2, 0.3]).collect(),
    };
    c.bench_function("trust_step_3_variables_6_margins", |b| {
        b.iter(|| trust_step(&model, &[-0.2; 3], &[0.2; 3], 10.0).unwrap())
    });
    let p = problem();
    // Everything an evaluation does besides stepping: the design and model of the point, from
    // the loaded setup in memory. Before the setup (a --set text round trip and four file reads
    // per point) this took 86.6 µs on the 2-core VM.
    c.bench_function("evaluation_overhead_design_and_model", |b| {
        b.iter(|| {
            p.setup_at(&[0.55, 1.0, 20.0])
                .resolve(ModelKind::Surrogate)
                .unwrap()
        })
    });
    let mut g = c.benchmark_group("optimize");
    g.sample_size(10);
    g.bench_function("evaluation_carangiform_with_stability", |b| {
        b.iter(|| p.evaluate(&[0.55, 1.0, 20.0]).unwrap())
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    g.bench_function("search_budget_50_two_threads", |b| {
        b.iter(|| {
            let settings = Settings {
                lower: vec![0.1, 1.0, 2.0],
                upper: vec![1.0, 8.0, 20.0],
                budget: 50,
                ..Default::default()
            };
            let tr =
                TrustRegion::new(settings, &[vec![0.55, 1.0, 20.0], vec![0.3, 4.0, 10.0]]).unwrap();
            let objective = Objective {
                evaluator: Box::new(problem()),
                on_evaluated: None,
            };
            pool.install(|| search(objective, tr, None, None, false).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, optimize);
criterion_main!(benches);
