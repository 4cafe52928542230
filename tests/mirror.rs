//! The anguilliform reading's mirror symmetry. Its magnetization turns once along the body in
//! the x–z plane, m(s) = (cos 2πs/L, 0, sin 2πs/L), under B(t) = B0 sin ωt ẑ. Reflect the body
//! about its midplane x = L/2: the mirrored film carries −m (each arrow reflected and moved to
//! L − s), and (−m, B(t)) is the problem (m, −B(t)) = (m, B(t + T/2)). So the film driven by the
//! field delayed by half a period moves as the mirror image of the undelayed run, and the mean
//! speed of a periodic state, which a time shift cannot change, is zero: this reading cannot
//! swim on any correct model.
mod common;
use magswim::design::Design;
use magswim::fsi::FullModel;
use magswim::sim::{Imperfection, RunOptions, SimOutcome, SimStatus, Simulator};

fn anguilliform(mn: f64, phase_deg: f64) -> Design {
    let mut d = common::design(
        "designs/anguilliform.toml",
        &[
            "magnetization.from=[1.0, 0.0, 0.0]",
            "magnetization.to=[0.0, 0.0, 1.0]",
            "magnetization.turns=1.0",
            "magnetization.phase_deg=0.0",
            &format!("field.phase_deg={phase_deg}"),
        ],
    );
    d.set_mn(mn).unwrap();
    d.set_fn(5.0).unwrap();
    d
}

fn runs(cycles: usize) -> RunOptions {
    RunOptions {
        cycles,
        ..Default::default()
    }
}

/// The undelayed and the delayed run of `cycles` cycles on `model`; the first must move.
fn pair(model: &dyn Simulator, a: &Design, b: &Design, cycles: usize) -> (SimOutcome, SimOutcome) {
    let (p, q) = (
        model.simulate(a, &runs(cycles)).unwrap(),
        model.simulate(b, &runs(cycles)).unwrap(),
    );
    assert!(
        p.metrics.blpc.abs() > 1e-4,
        "the run must move on the {}: {:?}",
        model.name(),
        p.metrics
    );
    (p, q)
}

/// Delayed by half a period, the perfect symmetric reading moves as the mirror image of the
/// undelayed run on both models: along x equal and opposite, along z the same, at every step
/// (surrogate) and every cycle (full model), within 1e-9 L̄ (seen 1e-16 and 1e-13). The
/// symmetry is the equations', so each step is solved well below that: the surrogate's Newton
/// tolerance is 1e-9, the full model's is tightened to 1e-11 L (at its default 1e-7 L a step
/// may stop after one update, and the two runs then differ by 2e-8 L).
#[test]
fn half_period_delay_mirrors_the_motion_on_both_models() {
    let mut rod = common::surrogate(&[]);
    rod.imperfection = Imperfection::none();
    let (a, b) = (anguilliform(100.0, 0.0), anguilliform(100.0, 180.0));
    let l = a.l_bar();
    let (p, q) = pair(&rod, &a, &b, 4);
    let (p0, q0) = (p.trajectory[0].centroid, q.trajectory[0].centroid);
    for (s, t) in p.trajectory.iter().zip(&q.trajectory) {
        assert!(((s.centroid[0] - p0[0]) + (t.centroid[0] - q0[0])).abs() < 1e-9 * l);
        assert!(((s.centroid[2] - p0[2]) - (t.centroid[2] - q0[2])).abs() < 1e-9 * l);
    }
    let mut full = FullModel::load(
        Some(&common::repo("designs/x.toml")),
        &["steps_per_cycle=50".into(), "swim_newton_tol=1e-11".into()],
    )
    .unwrap();
    full.imperfection = Imperfection::none();
    let (p, q) = pair(&full, &a, &b, 2);
    for (u, v) in p
        .metrics
        .per_cycle_blpc
        .iter()
        .zip(&q.metrics.per_cycle_blpc)
    {
        assert!((u + v).abs() < 1e-9, "{u} {v}");
    }
}

/// Its blpc is a slow transient that decays towards zero, not swimming: on the surrogate at
/// Mn 50, Fn 5 (as fabricated, with the 0.1° tilt), 2.9e-4 after 3 cycles and 5e-5 after 30;
/// the 30th cycle is floppy and below a quarter of the 3rd.
#[test]
fn symmetric_reading_does_not_swim() {
    let out = common::surrogate(&[])
        .simulate(&anguilliform(50.0, 0.0), &runs(30))
        .unwrap();
    let c = &out.metrics.per_cycle_blpc;
    assert_eq!(out.status, SimStatus::Floppy);
    assert!(
        c[29].abs() < 0.25 * c[2].abs() && c[29].abs() < 1e-4,
        "{c:?}"
    );
}
