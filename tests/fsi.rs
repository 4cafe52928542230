//! Full-order swimming (shell + regularized Stokeslets) against the surrogate and against
//! itself under refinement. Coarse meshes keep these tests to seconds in release mode.
mod common;
use magswim::fsi::FullModel;
use magswim::sim::{RunOptions, SimStatus, Simulator};

fn full(sets: &[&str]) -> FullModel {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    FullModel::load(Some(&common::repo("designs/x.toml")), &sets).unwrap()
}

fn run(model: &dyn Simulator, design: &magswim::design::Design, cycles: usize) -> (f64, SimStatus) {
    let out = model
        .simulate(
            design,
            &RunOptions {
                cycles,
                ..Default::default()
            },
        )
        .unwrap();
    (out.metrics.blpc, out.status)
}

/// The slender drag-induced film (L/W = 5.8) at Fn = 0.5, Mn = 50, where it follows the field
/// (steady in both models): all three swim towards +x; the film surrogate is within 5 % of the
/// full model, RFT within a factor 2. Seen: full 0.0877 (3 cycles), film surrogate 0.0896
/// (+2.2 %; 0.1002 with the linear twist G J τ alone, +14 %), RFT 0.0539. (Before the shell's
/// twist fix the full model gave 0.0307.)
#[test]
fn slender_swimmer_agrees_in_direction_and_within_a_factor() {
    let d = common::design_at("designs/drag-induced.toml", 50.0, 0.5);
    let (rft, rft_status) = run(&common::surrogate(&[]), &d, 4);
    let (film, film_status) = run(&common::surrogate(&["hydrodynamics=\"film\""]), &d, 4);
    let (shell, shell_status) = run(&full(&["element_size_over_l=0.1"]), &d, 3);
    for status in [rft_status, film_status, shell_status] {
        assert_eq!(status, SimStatus::Steady);
    }
    assert!(
        rft > 0.0 && film > 0.0 && shell > 0.0,
        "{rft} {film} {shell}"
    );
    assert!(
        (film / shell - 1.0).abs() < 0.05 && (0.5..2.0).contains(&(rft / shell)),
        "full {shell}, film surrogate {film}, RFT {rft}"
    );
}

/// The field-induced ribbon at (Mn 100, Fn 5): its unmagnetized middle lags the ends, which the
/// field turns, until the twist's torque carries its drag (175° behind on the full model). With
/// the trapezoidal stiffening of the twist the film surrogate's middle settles too (181°) and it
/// swims steadily at 1.38× the full model (seen 0.0325 against 0.0235); with G J τ alone its
/// twist runs away, winding two helicoids of opposite hands, and it is floppy (seen 0.0002).
/// Stated: both steady, the ratio within [1, 1.6]; without the term floppy.
#[test]
fn field_induced_ribbon_twists_as_the_shell_does() {
    let d = common::design_at("designs/field-induced.toml", 100.0, 5.0);
    let film = |trapezoidal: bool| {
        run(
            &common::surrogate(&[
                "hydrodynamics=\"film\"",
                &format!("trapezoidal_twist={trapezoidal}"),
            ]),
            &d,
            3,
        )
    };
    let (with, with_status) = film(true);
    let (without, without_status) = film(false);
    let (shell, shell_status) = run(&full(&[]), &d, 3);
    assert_eq!(shell_status, SimStatus::Steady);
    assert_eq!(with_status, SimStatus::Steady);
    assert_eq!(without_status, SimStatus::Floppy, "{without}");
    assert!(
        (1.0..1.6).contains(&(with / shell)),
        "film surrogate {with}, full {shell}"
    );
}

/// blpc converges at second order in the time step (BDF2): successive differences at 25, 50,
/// 100 steps per cycle fall by at least 3× (4× for an exact second-order scheme). The turn and
/// error controls are lifted (at 25 steps per cycle the head turns 0.25 rad a step, and the
/// controls would refine those steps): this measures the scheme's own order.
#[test]
fn blpc_converges_in_the_time_step() {
    let d = common::design_at("designs/drag-induced.toml", 50.0, 0.5);
    let b: Vec<f64> = [25, 50, 100]
        .iter()
        .map(|n| {
            run(
                &full(&[
                    "element_size_over_l=0.12",
                    "max_turn_per_step=1",
                    "local_error_tol=1",
                    &format!("steps_per_cycle={n}"),
                ]),
                &d,
                2,
            )
            .0
        })
        .collect();
    let (d1, d2) = ((b[1] - b[0]).abs(), (b[2] - b[1]).abs());
    assert!(d2 * 3.0 < d1, "blpc {b:?}: differences {d1:.2e}, {d2:.2e}");
}

/// A rigid-ish symmetric strip spun in its own plane by a field rotating about its normal is
/// driven by a pure couple: it turns but does not translate (|Δcentroid| < 1e-9 L per cycle),
/// as the non-chiral resistance of src/stokes requires. The drift is bounded by the solver:
/// each step's inexact Newton leaves about krylov_tol × its last update, so the linear solves
/// are tightened to 1e-6 (the default 1e-3 leaves 6e-9 L over the 40 steps) and Newton to
/// 1e-11 L (at the default 1e-7 L a step may stop after one update: 2.8e-9 L).
#[test]
fn symmetric_strip_under_a_pure_couple_does_not_translate() {
    let d = common::design(
        "tests/data/strip.toml",
        &[
            "field.kind=\"rotating\"",
            "field.start_direction=[1.0, 0.0, 0.0]",
            "field.sense=1",
            "field.amplitude_mt=5.0",
            "field.frequency_hz=0.005",
        ],
    );
    let model = full(&[
        "element_size_over_l=0.05",
        "steps_per_cycle=40",
        "krylov_tol=1e-6",
        "swim_newton_tol=1e-11",
    ]);
    let out = model
        .simulate(
            &d,
            &RunOptions {
                cycles: 1,
                ..Default::default()
            },
        )
        .unwrap();
    let (a, b) = (
        out.trajectory[0].centroid,
        out.trajectory.last().unwrap().centroid,
    );
    let drift = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
    assert!(drift < 1e-9 * d.length(), "centroid drifted {drift} m");
    // Below step-out it follows the field: nearly a quarter turn after a quarter period (82° seen:
    // the lag of sin⁻¹(Ω/Ω_step-out) ≈ 7°; |q_w| = cos 45° for 90°).
    let q = out.trajectory[out.trajectory.len() / 4].orientation;
    assert!(q[0].abs() < 0.8, "strip did not follow the field: {q:?}");
}

/// Meshes resolve every part: each of the five swimmers at L/W = 1, 4 and 8 meshes with at least
/// four elements across its width (and each flap), and the L/W = 8 finger, whose flaps are
/// narrower than the default element, runs on the full model (20 steps) to a physical status.
#[test]
fn every_part_is_resolved_and_the_slender_finger_runs() {
    let model = full(&[]);
    for name in [
        "finger-shaped",
        "field-induced",
        "drag-induced",
        "carangiform",
        "anguilliform",
    ] {
        for ar in [1.0, 4.0, 8.0] {
            let mut d = common::design(&format!("designs/{name}.toml"), &[]);
            d.set_aspect_ratio(ar).unwrap();
            let mesh = model.mesh(&d).unwrap();
            // Nodes on the rear edge (x = 0): at least 5 across the width, or 5 per flap.
            let rear = mesh.nodes_at_x(0.0, 1e-12).len();
            let parts = if name == "finger-shaped" { 3 } else { 1 };
            assert!(rear >= 5 * parts, "{name} at L/W {ar}: {rear} rear nodes");
        }
    }
    let mut d = common::design("designs/finger-shaped.toml", &[]);
    d.set_aspect_ratio(8.0).unwrap();
    let fast = full(&["steps_per_cycle=20"]);
    let out = fast
        .simulate(
            &d,
            &RunOptions {
                cycles: 1,
                ..Default::default()
            },
        )
        .unwrap();
    assert_ne!(out.status, SimStatus::Diverged, "{:?}", out.status_detail);
}

/// A strongly driven drag-induced ribbon (Mn 300, Fn 15) twists until it coils into
/// self-contact, the paper's high-viscosity regime, within 3 cycles. With the St
/// Venant–Kirchhoff membrane its edge triangles were crushed under the twist and Newton failed
/// at every step size: the run ended `diverged` at t = 0.274 s.
#[test]
fn strongly_twisted_ribbon_coils_instead_of_diverging() {
    let d = common::design_at("designs/drag-induced.toml", 300.0, 15.0);
    let out = full(&[])
        .simulate(
            &d,
            &RunOptions {
                cycles: 3,
                ..Default::default()
            },
        )
        .unwrap();
    assert_eq!(
        out.status,
        SimStatus::SelfContact,
        "{:?}",
        out.status_detail
    );
    assert!(out.metrics.min_clearance_over_h < 0.0);
}
