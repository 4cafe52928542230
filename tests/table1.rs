//! Table 1 by search (src/sweep/table1.rs): the best steady point over Mn × Fn that the
//! trust-region search reports is a steady run at that point, at least as fast as its seed.
mod common;
use magswim::model::ModelKind;
use magswim::params::Parameter;
use magswim::setup::Setup;
use magswim::sim::{RunOptions, SimStatus, Simulator};
use magswim::sweep::table1::{FN_RANGE, MN_RANGE, best_by_search};

/// The carangiform on the surrogate, seeded at the paper's point (Mn 526 → the range's 500,
/// Fn 5), 12 evaluations of 3 cycles: the best point lies in the range, rerunning it gives the
/// same steady blpc (to 1e-12: the runs are deterministic), and no slower than the seed.
#[test]
fn search_reports_a_steady_point_no_slower_than_its_seed() {
    let dir = tempfile::tempdir().unwrap();
    let design = common::repo("designs/carangiform.toml");
    let found = best_by_search(
        ModelKind::Surrogate,
        &design,
        FN_RANGE,
        &[(526.0, 5.0)],
        12,
        3,
        dir.path(),
    )
    .unwrap();
    let (blpc, mn, fn_) = found.best.expect("a steady point");
    assert!(found.evaluations <= 12 && found.steady >= 1, "{found:?}");
    assert!((MN_RANGE.0..=MN_RANGE.1).contains(&mn) && (FN_RANGE.0..=FN_RANGE.1).contains(&fn_));
    let rerun = |mn: f64, fn_: f64| {
        let (d, sim) = Setup::load(&design, &[], &[ModelKind::Surrogate])
            .unwrap()
            .with(&[(Parameter::Mn, mn), (Parameter::Fn, fn_)])
            .resolve(ModelKind::Surrogate)
            .unwrap();
        let opts = RunOptions {
            cycles: 3,
            ..Default::default()
        };
        sim.simulate(&d, &opts).unwrap()
    };
    let again = rerun(mn, fn_);
    assert_eq!(again.status, SimStatus::Steady);
    assert!(
        (again.metrics.blpc - blpc).abs() < 1e-12,
        "{} vs {blpc}",
        again.metrics.blpc
    );
    let seed = rerun(500.0, 5.0);
    assert!(
        blpc >= seed.metrics.blpc,
        "{blpc} below the seed's {}",
        seed.metrics.blpc
    );
}
