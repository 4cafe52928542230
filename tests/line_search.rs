//! The line search of the full model's Newton iteration (src/fsi/stepper.rs) at the switch-on of
//! a strong rotating field on the field-induced ribbon (Mn 100, Fn 5; coarse mesh, 0.1 L; one
//! cycle at 5 output steps): the first step asks the ribbon to turn in T/5 what it turns in a
//! few hundredths of a period, and Newton's full updates overshoot (‖r‖ doubles on the first).
mod common;
use magswim::fsi::FullModel;
use magswim::sim::{RunOptions, SimOutcome, SimStatus, Simulator};

/// One cycle with the line search on or off and `sets` overrides of the full model.
fn run(line_search: bool, sets: &[&str]) -> SimOutcome {
    let d = common::design_at("designs/field-induced.toml", 100.0, 5.0);
    let mut sets: Vec<String> = ["element_size_over_l=0.1", "steps_per_cycle=5"]
        .iter()
        .chain(sets)
        .map(|s| s.to_string())
        .collect();
    sets.push(format!("line_search={line_search}"));
    let model = FullModel::load(Some(&common::repo("designs/x.toml")), &sets).unwrap();
    let opts = RunOptions {
        cycles: 1,
        ..Default::default()
    };
    model.simulate(&d, &opts).unwrap()
}

/// At fixed steps (no halving) and 25 Newton iterations a step, plain Newton fails the first
/// step (seen: NoConvergence at t = T/5, update still 6 % of L); with the line search every
/// step converges (seen: 10 backtracks, 14.4 iterations a step; plain Newton needs 22.8 at a
/// cap of 40, the same blpc 0.00927).
#[test]
fn line_search_converges_where_plain_newton_fails() {
    let sets = [
        "max_step_halvings=0",
        "swim_newton_max_iter=25",
        "local_error_tol=1",
        "max_turn_per_step=10",
    ];
    let plain = run(false, &sets);
    assert_eq!(plain.status, SimStatus::Diverged);
    assert_eq!(plain.steps, 0, "plain Newton passed the switch-on");
    assert_eq!(plain.line_search_backtracks, 0);
    let searched = run(true, &sets);
    assert_eq!(searched.status, SimStatus::Unsteady);
    assert_eq!(searched.steps, 5);
    assert!(searched.line_search_backtracks > 0);
    assert!(
        searched.mean_newton_iterations < 20.0,
        "{} Newton iterations a step",
        searched.mean_newton_iterations
    );
}

/// With the step-halving ladder and only Newton failures rejecting a substep (no error or turn
/// control), the line search saves a rejection and its Newton work: seen 2 rejected substeps
/// and 81 Newton iterations (14 backtracks) against 3 and 93; blpc 0.02775 against 0.02784.
#[test]
fn line_search_saves_rejected_substeps() {
    let sets = ["local_error_tol=1", "max_turn_per_step=10"];
    let (plain, searched) = (run(false, &sets), run(true, &sets));
    let work = |o: &SimOutcome| (o.rejected_steps, o.mean_newton_iterations * o.steps as f64);
    let (p, s) = (work(&plain), work(&searched));
    assert!(s.0 < p.0, "rejected substeps {} against {}", s.0, p.0);
    assert!(s.1 < p.1, "Newton iterations {} against {}", s.1, p.1);
    assert!(searched.line_search_backtracks > 0);
    assert_eq!(plain.status, searched.status);
    let (a, b) = (searched.metrics.blpc, plain.metrics.blpc);
    assert!((a / b - 1.0).abs() < 0.02, "blpc {a} against {b}");
}
