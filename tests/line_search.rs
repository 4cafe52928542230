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

/// Fixed steps (no halving, no error or turn control) at `max_iter` Newton iterations a step.
fn fixed(max_iter: usize) -> [String; 4] {
    [
        "max_step_halvings=0".into(),
        format!("swim_newton_max_iter={max_iter}"),
        "local_error_tol=1".into(),
        "max_turn_per_step=10".into(),
    ]
}

/// At fixed steps and 25 Newton iterations a step, plain Newton fails the first step (seen:
/// NoConvergence at t = T/5, update still 6 % of L); with the line search every step converges
/// (seen: 5 backtracks, 16.4 iterations a step; blpc 0.00927 as plain Newton's at a cap of 40).
#[test]
fn line_search_converges_where_plain_newton_fails() {
    let sets = fixed(25);
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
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

/// At a cap of 40 plain Newton converges through a first update that doubles ‖r‖ (seen: 22.8
/// iterations a step); the line search must not fail it (the case of the preconditioner guard,
/// without which every window 1, 3, 5 fails the step after ~200 backtracks) and saves Newton
/// work (seen: 16.4 iterations a step, 5 backtracks; the same blpc).
#[test]
fn line_search_keeps_plain_newtons_convergence() {
    let sets = fixed(40);
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let (plain, searched) = (run(false, &sets), run(true, &sets));
    assert_eq!(plain.status, SimStatus::Unsteady);
    assert_eq!((searched.status, searched.steps), (SimStatus::Unsteady, 5));
    assert!(
        searched.mean_newton_iterations < plain.mean_newton_iterations,
        "{} Newton iterations a step against {}",
        searched.mean_newton_iterations,
        plain.mean_newton_iterations
    );
    assert!(searched.line_search_backtracks < 20);
    let (a, b) = (searched.metrics.blpc, plain.metrics.blpc);
    assert!((a / b - 1.0).abs() < 1e-3, "blpc {a} against {b}");
}

/// With the step-halving ladder and only Newton failures rejecting a substep (no error or turn
/// control), the line search costs no rejection and no Newton work: seen 3 rejected substeps
/// and 92 Newton iterations (5 backtracks) against 3 and 93, the same blpc 0.02784.
#[test]
fn line_search_costs_no_rejected_substeps() {
    let sets = ["local_error_tol=1", "max_turn_per_step=10"];
    let (plain, searched) = (run(false, &sets), run(true, &sets));
    let work = |o: &SimOutcome| (o.rejected_steps, o.mean_newton_iterations * o.steps as f64);
    let (p, s) = (work(&plain), work(&searched));
    assert!(s.0 <= p.0, "rejected substeps {} against {}", s.0, p.0);
    assert!(s.1 <= p.1, "Newton iterations {} against {}", s.1, p.1);
    assert!(searched.line_search_backtracks > 0);
    assert_eq!(plain.status, searched.status);
    let (a, b) = (searched.metrics.blpc, plain.metrics.blpc);
    assert!((a / b - 1.0).abs() < 0.02, "blpc {a} against {b}");
}
