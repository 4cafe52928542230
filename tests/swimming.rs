//! Swimming runs of the surrogate: symmetry, the scallop theorem and convergence.
mod common;
use magswim::design::Design;
use magswim::sim::{RunOptions, SimOutcome, SimStatus, Simulator};

fn swim(design: &Design, sets: &[&str], cycles: usize) -> SimOutcome {
    let model = common::surrogate(sets);
    model
        .simulate(
            design,
            &RunOptions {
                cycles,
                ..Default::default()
            },
        )
        .expect("run starts")
}

fn carangiform() -> Design {
    let mut d = common::design("designs/carangiform.toml", &[]);
    d.set_mn(526.0).unwrap();
    d.set_fn(5.0).unwrap();
    d
}

/// Mirroring the design about the x–z plane (y → −y: magnetization, field start direction and
/// rotation sense) mirrors the motion: same x progress, y negated, to solver tolerance (1e-9 of L̄).
/// The perfect design: the imperfection's tilts are not mirrored with it.
#[test]
fn mirrored_design_swims_the_mirrored_path() {
    let mut d = common::design(
        "designs/drag-induced.toml",
        &["field.start_direction=[0.0, 1.0, 0.0]"],
    );
    d.set_mn(200.0).unwrap();
    d.set_fn(15.0).unwrap();
    let mut m = common::design(
        "designs/drag-induced.toml",
        &[
            "magnetization.segments.1.direction=[0.0, -1.0, 0.0]",
            "field.start_direction=[0.0, -1.0, 0.0]",
            "field.sense=-1",
        ],
    );
    m.set_mn(200.0).unwrap();
    m.set_fn(15.0).unwrap();
    let mut model = common::surrogate(&[]);
    model.imperfection = magswim::sim::Imperfection::none();
    let options = RunOptions {
        cycles: 2,
        ..Default::default()
    };
    let (a, b) = (
        model.simulate(&d, &options).unwrap(),
        model.simulate(&m, &options).unwrap(),
    );
    let scale = d.l_bar();
    assert!(
        a.metrics.blpc.abs() > 0.01,
        "the test swimmer must swim: {}",
        a.metrics.blpc
    );
    for (p, q) in a.trajectory.iter().zip(&b.trajectory) {
        assert!((p.centroid[0] - q.centroid[0]).abs() < 1e-9 * scale);
        assert!((p.centroid[1] + q.centroid[1]).abs() < 1e-9 * scale);
        assert!((p.centroid[2] - q.centroid[2]).abs() < 1e-9 * scale);
    }
}

/// Scallop theorem: with elasticity dominating (Fn → 0) the shape follows the reciprocal field
/// instantly, the stroke is reciprocal and the net motion vanishes with Fn; at Fn = 5 the same
/// swimmer swims.
#[test]
fn reciprocal_stroke_gives_no_net_motion() {
    let mut d = carangiform();
    let swims = swim(&d, &[], 3).metrics.blpc;
    d.set_fn(1e-3).unwrap();
    let slow = swim(&d, &[], 3).metrics.blpc;
    d.set_fn(1e-2).unwrap();
    let faster = swim(&d, &[], 3).metrics.blpc;
    assert!(swims > 0.02, "Fn = 5: {swims}");
    assert!(slow.abs() < 1e-3 * swims, "Fn = 1e-3: {slow} vs {swims}");
    // Ten times less viscous, at least three times less net motion.
    assert!(
        slow.abs() * 3.0 < faster.abs(),
        "Fn 1e-2 → 1e-3: {faster} → {slow}"
    );
}

/// blpc converges at second order in the time step (BDF2) and in the segment length: successive
/// differences shrink by 4 ± 1.5 per halving (carangiform at Mn = 526, Fn = 5, 3 cycles).
#[test]
fn blpc_converges_at_second_order() {
    let d = carangiform();
    let run = |sets: &[&str]| {
        let out = swim(&d, sets, 3);
        assert_eq!(out.status, SimStatus::Steady);
        out.metrics.blpc
    };
    let dt: Vec<f64> = [100, 200, 400, 800]
        .iter()
        .map(|n| run(&[&format!("steps_per_cycle={n}")]))
        .collect();
    let ds: Vec<f64> = [20, 40, 80, 160]
        .iter()
        .map(|n| run(&[&format!("segments_per_length={n}"), "steps_per_cycle=200"]))
        .collect();
    for (name, v) in [("time step", &dt), ("segments", &ds)] {
        let (e1, e2) = ((v[1] - v[0]).abs(), (v[2] - v[1]).abs());
        let e3 = (v[3] - v[2]).abs();
        for ratio in [e1 / e2, e2 / e3] {
            assert!(
                (2.5..=6.0).contains(&ratio),
                "{name}: ratios of successive differences {} and {} ({v:?})",
                e1 / e2,
                e2 / e3
            );
        }
    }
}
