//! Error-controlled time stepping (src/sim/driver.rs, src/sim/bdf2.rs): Milne's estimate
//! measures BDF2's local error, and the control keeps every substep within its tolerance and
//! so brings blpc closer to the converged value.
mod common;
use magswim::design::Design;
use magswim::fsi::FullModel;
use magswim::rod::body::RodBody;
use magswim::rod::state::RodState;
use magswim::rod::stepper::Stepper;
use magswim::sim::{RunOptions, SimOutcome, SimStatus, Simulator};
use nalgebra::Rotation3;

/// BDF2's local error is cubic in the step, and so is its estimate on a real swimmer: on the
/// finger-shaped film at its paper point (Mn 191, Fn 5, the surrogate), the median estimate of
/// the third cycle falls by 8 (within [6, 10]) each time the step halves (seen 8.1, 8.0).
#[test]
fn error_estimate_is_third_order_in_the_step() {
    let model = common::surrogate(&[]);
    let mut d = common::design("designs/finger-shaped.toml", &[]);
    d.set_mn(191.0).unwrap();
    d.set_fn(5.0).unwrap();
    let body = RodBody::new(&d, &model.settings);
    let median = |n: usize| {
        let q0 = RodState::reference(&body, Rotation3::identity());
        let mut st = Stepper::new(&body, q0, 1e-11, 30).unwrap();
        let dt = d.period() / n as f64;
        let mut last_cycle = Vec::new();
        for k in 1..=3 * n {
            st.step(dt, &d.field.value(k as f64 * dt), true, None)
                .expect("step converges");
            if k > 2 * n {
                last_cycle.push(st.error_estimate.expect("two steps of history"));
            }
        }
        last_cycle.sort_by(f64::total_cmp);
        last_cycle[n / 2]
    };
    let e: Vec<f64> = [100, 200, 400].into_iter().map(median).collect();
    for w in e.windows(2) {
        let ratio = w[0] / w[1];
        assert!((6.0..10.0).contains(&ratio), "medians {e:?}: ratio {ratio}");
    }
}

/// With a tolerance below what the output step achieves, the control refines: every accepted
/// substep's estimate is within the tolerance, and blpc moves towards the converged value. The
/// carangiform at its paper point (Mn 526, Fn 5; surrogate, 5 cycles, no imperfection) at 100
/// output steps a cycle: uncontrolled 0.05140, at tolerance 1e-5 0.05128, converged (400 steps,
/// tolerance 1e-7) 0.05123. Asserted: the error at 1e-5 is below half the uncontrolled one.
#[test]
fn control_keeps_substeps_within_tolerance_and_converges() {
    let mut d = common::design("designs/carangiform.toml", &[]);
    d.set_mn(526.0).unwrap();
    d.set_fn(5.0).unwrap();
    let run = |sets: &[&str]| {
        let mut model = common::surrogate(sets);
        model.imperfection.magnetization_tilt_deg = 0.0;
        let opts = RunOptions {
            cycles: 5,
            ..Default::default()
        };
        model.simulate(&d, &opts).unwrap()
    };
    let free = run(&["local_error_tol=1", "max_turn_per_step=10"]);
    let tight = run(&["local_error_tol=1e-5"]);
    let exact = run(&["local_error_tol=1e-7", "steps_per_cycle=400"]);
    assert_eq!(free.substeps, free.steps);
    assert!(
        tight.substeps > tight.steps,
        "no refinement: {}",
        tight.substeps
    );
    let worst = tight.max_error_estimate.expect("estimates");
    assert!(worst <= 1e-5, "an accepted substep has error {worst:.2e}");
    let (e_free, e_tight) = (
        (free.metrics.blpc - exact.metrics.blpc).abs(),
        (tight.metrics.blpc - exact.metrics.blpc).abs(),
    );
    assert!(
        e_tight < 0.5 * e_free,
        "blpc {} / {} / {}",
        free.metrics.blpc,
        tight.metrics.blpc,
        exact.metrics.blpc
    );
}

/// `cycles` cycles of design `d` on the surrogate or the full model with overrides of that
/// model's settings.
fn run_on(full: bool, d: &Design, cycles: usize, sets: &[&str]) -> SimOutcome {
    let opts = RunOptions {
        cycles,
        ..Default::default()
    };
    if full {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let model = FullModel::load(Some(&common::repo("designs/x.toml")), &sets).unwrap();
        model.simulate(d, &opts).unwrap()
    } else {
        common::surrogate(sets).simulate(d, &opts).unwrap()
    }
}

/// Three cycles of `design` at (Mn, Fn) ([`run_on`]).
fn swim(full: bool, design: &str, mn: f64, fn_: f64, sets: &[&str]) -> SimOutcome {
    let mut d = common::design(design, &[]);
    d.set_mn(mn).unwrap();
    d.set_fn(fn_).unwrap();
    run_on(full, &d, 3, sets)
}

/// At 10 output steps a cycle, one step each, Newton fails (in cycle 3 and 2: the film turns
/// faster than such a step can follow); with the error control the same output steps are taken
/// in substeps, every one within the tolerance, and the run finds what it finds at 100 output
/// steps: the same status in the same cycle and blpc within 3 %. Seen: the finger-shaped film on
/// the surrogate (Mn 100, Fn 5) unsteady at blpc 0.1743 against 0.1746; the drag-induced film
/// on the full model (Mn 100, Fn 15) self_contact in cycle 2 at 0.0355 against 0.0358.
#[test]
fn error_control_rescues_a_run_that_diverges_at_fixed_steps() {
    for (full, design, mn, fn_) in [
        (false, "designs/finger-shaped.toml", 100.0, 5.0),
        (true, "designs/drag-induced.toml", 100.0, 15.0),
    ] {
        let fixed = swim(
            full,
            design,
            mn,
            fn_,
            &[
                "steps_per_cycle=10",
                "max_step_halvings=0",
                "local_error_tol=1",
                "max_turn_per_step=10",
            ],
        );
        assert_eq!(fixed.status, SimStatus::Diverged, "{design}: fixed steps");
        let coarse = swim(
            full,
            design,
            mn,
            fn_,
            &["steps_per_cycle=10", "max_step_halvings=10"],
        );
        let fine = swim(full, design, mn, fn_, &[]);
        let worst = coarse.max_error_estimate.unwrap();
        assert!(worst <= 1e-4, "{design}: {worst:.2e}");
        assert_eq!(
            (coarse.status, coarse.status_at.0),
            (fine.status, fine.status_at.0)
        );
        let (a, b) = (coarse.metrics.blpc, fine.metrics.blpc);
        assert!((a / b - 1.0).abs() < 0.03, "{design}: blpc {a} against {b}");
    }
}

/// Newton stops on the contraction it measured (Hairer & Wanner's η, from the last step on a
/// step's first update), which costs no accuracy: at the default tolerances blpc equals the one
/// solved to round-off within 1e-5 relative, at about one Newton iteration a step where the tight
/// solve needs two or three. Seen: the carangiform on the surrogate (10 cycles) 0.0136432296
/// against 0.0136432372 at 1.02 iterations a step (3.02 tight); the drag-induced film on the
/// full model (2 cycles) 0.03065133 against 0.03065141 at 1.37 (2.73 tight).
#[test]
fn newton_stopped_on_its_contraction_matches_the_tight_solve() {
    let check = |full: bool, design: &str, tight: &str, cycles: usize| {
        let d = common::design(design, &[]);
        let (default, exact) = (
            run_on(full, &d, cycles, &[]),
            run_on(full, &d, cycles, &[tight]),
        );
        let (a, b) = (default.metrics.blpc, exact.metrics.blpc);
        assert!((a / b - 1.0).abs() < 1e-5, "{design}: blpc {a} against {b}");
        let (n, m) = (default.mean_newton_iterations, exact.mean_newton_iterations);
        assert!(
            n < 0.6 * m,
            "{design}: {n} Newton iterations a step against {m}"
        );
    };
    check(false, "designs/carangiform.toml", "newton_tol=1e-12", 10);
    check(
        true,
        "designs/drag-induced.toml",
        "swim_newton_tol=1e-11",
        2,
    );
}

/// The predictor is the quadratic through the last three states, so the drag (surrogate) or
/// mobility (full model) frozen there is off by O(h³) instead of O(h²): on the carangiform
/// (surrogate, 40 cycles) blpc at the default 100 steps a cycle is within 0.15 % of its
/// converged value (1,600 steps). Seen: 0.013643 against 0.013632, 0.086 % (0.35 % with the
/// linear predictor).
#[test]
fn blpc_at_the_default_step_is_within_0_15_percent_of_converged() {
    let d = common::design("designs/carangiform.toml", &[]);
    let run = |sets: &[&str]| run_on(false, &d, 40, sets).metrics.blpc;
    let (default, fine) = (run(&[]), run(&["steps_per_cycle=1600"]));
    assert!(
        (default / fine - 1.0).abs() < 1.5e-3,
        "blpc {default} against {fine}"
    );
}

/// The last-resort substep is small enough that the wide drag-induced film (L/W 1, Mn 500,
/// Fn 10, the paper's L/W study; full model, 1 cycle) keeps every accepted substep within the
/// tolerance at the default settings. With the floor at T/1,600 (4 halvings) it accepted an
/// estimate of 9.4e-4 there; at the default T/25,600 the worst is 7.9e-5.
#[test]
fn default_substep_floor_keeps_a_wide_film_within_tolerance() {
    let mut d = common::design("designs/drag-induced.toml", &[]);
    d.set_aspect_ratio(1.0).unwrap();
    d.set_mn(500.0).unwrap();
    d.set_fn(10.0).unwrap();
    let floor_at = |sets: &[&str]| run_on(true, &d, 1, sets).max_error_estimate.unwrap();
    let (coarse, default) = (floor_at(&["max_step_halvings=4"]), floor_at(&[]));
    assert!(
        coarse > 1e-4,
        "the case no longer reaches the floor: {coarse:.2e}"
    );
    assert!(
        default <= 1e-4,
        "an accepted substep has error {default:.2e}"
    );
}
