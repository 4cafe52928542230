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

/// At fixed steps (no halving, no error or turn control) Newton is on its own through the
/// switch-on. These runs sit at the edge of its reach, where a round-off change of the mobility
/// moves the step that fails: with the fill's summation order changed (same matrix to 1e-16),
/// plain Newton went from converging at a cap of 40 iterations a step to failing the fifth step,
/// and the line search from converging at a cap of 25 to failing the fifth. So what is asserted
/// is the ordering: at caps of 25 and 40 the line search gets at least as far as plain Newton,
/// and further at one (seen: 4 steps against 0 at 25; all 5 against 4 at 40, blpc 0.00927),
/// and where both finish they agree.
#[test]
fn line_search_gets_further_than_plain_newton() {
    let mut further = false;
    for cap in [25, 40] {
        let sets = fixed(cap);
        let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
        let (plain, searched) = (run(false, &sets), run(true, &sets));
        assert_eq!(plain.line_search_backtracks, 0);
        assert!(
            searched.steps >= plain.steps,
            "cap {cap}: {} steps with the line search against {}",
            searched.steps,
            plain.steps
        );
        further |= searched.steps > plain.steps;
        if searched.status == SimStatus::Unsteady && plain.status == SimStatus::Unsteady {
            let (a, b) = (searched.metrics.blpc, plain.metrics.blpc);
            assert!(
                (a / b - 1.0).abs() < 1e-3,
                "cap {cap}: blpc {a} against {b}"
            );
        }
    }
    assert!(further, "the line search got no further at either cap");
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
