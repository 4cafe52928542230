//! Regimes, on-the-fly reversal and stability against tilt (surrogate; the full model shares the
//! same code paths through the Simulator interface).
mod common;
use magswim::numerics::parallel::Par;
use magswim::sim::{ReversalProtocol, RunOptions, SimStatus, Simulator};
use magswim::study::reverse::reverse;
use magswim::study::stability::stability;

fn run(design: &magswim::design::Design, cycles: usize) -> magswim::sim::SimOutcome {
    common::surrogate(&[])
        .simulate(
            design,
            &RunOptions {
                cycles,
                ..Default::default()
            },
        )
        .unwrap()
}

/// The anguilliform film at Mn = 255, Fn = 5 curls into itself in its first cycle (negative
/// clearance, cycle and time reported); with no field it stays straight, clear of itself.
#[test]
fn self_contact_is_flagged_and_a_straight_film_is_not() {
    let mut d = common::design("designs/anguilliform.toml", &[]);
    d.set_mn(255.0).unwrap();
    d.set_fn(5.0).unwrap();
    let curled = run(&d, 2);
    assert_eq!(curled.status, SimStatus::SelfContact);
    let (cycle, t) = curled.status_at;
    assert_eq!(cycle, 1);
    assert!(t > 0.0 && t <= d.period());
    assert!(curled.metrics.min_clearance_over_h < 0.0);
    d.set_mn(0.0).unwrap();
    let straight = run(&d, 2);
    assert_ne!(straight.status, SimStatus::SelfContact);
    assert!(
        straight.metrics.min_clearance_over_h > 1.0,
        "{}",
        straight.metrics.min_clearance_over_h
    );
}

/// A film with no magnetization feels no field: it does not move, so it is floppy, on both
/// models.
#[test]
fn unmagnetized_film_is_floppy() {
    let d = common::design(
        "tests/data/strip.toml",
        &["material.remanent_magnetization_ka_per_m=0"],
    );
    let out = run(&d, 2);
    assert_eq!(out.status, SimStatus::Floppy);
    assert!(out.metrics.blpc.abs() < 1e-12);
    let full = magswim::fsi::FullModel::load(
        Some(&common::repo("designs/x.toml")),
        &[
            "element_size_over_l=0.1".into(),
            "steps_per_cycle=10".into(),
        ],
    )
    .unwrap();
    let out = full
        .simulate(
            &d,
            &RunOptions {
                cycles: 2,
                ..Default::default()
            },
        )
        .unwrap();
    assert_eq!(out.status, SimStatus::Floppy);
}

/// Reversing the directed field together with the body (turned by π about z) is a rotation of
/// the whole problem: the carangiform swims exactly the mirrored speeds, every cycle, with the
/// imperfection on (it turns with the body); within 1e-12, seen 3e-16.
#[test]
fn reversed_field_and_body_swim_mirrored() {
    let model = common::surrogate(&[]);
    let mut d = common::design("designs/carangiform.toml", &[]);
    d.set_mn(526.0).unwrap();
    d.set_fn(5.0).unwrap();
    let run = |d: &magswim::design::Design, turn: f64| {
        let options = RunOptions {
            cycles: 4,
            initial_rotation: nalgebra::Rotation3::from_axis_angle(
                &nalgebra::Vector3::z_axis(),
                turn,
            ),
            ..Default::default()
        };
        model.simulate(d, &options).unwrap().metrics.per_cycle_blpc
    };
    let forward = run(&d, 0.0);
    let mut r = d.clone();
    r.field = d.field.reversed();
    let mirrored = run(&r, std::f64::consts::PI);
    for (a, b) in forward.iter().zip(&mirrored) {
        assert!((a + b).abs() < 1e-12, "{forward:?} {mirrored:?}");
    }
}

/// Reversed on the fly, the head flips within a few hundredths of a period: a transient the
/// default 100 steps per cycle do not resolve (the outcome changes with the step; the roll it
/// excites then grows, tests/imperfection.rs). Resolved (400 steps per cycle; 1600 give the
/// same to 1e-4), the carangiform reverses to the mirrored speed: completeness 1 within 1e-3
/// (seen 0.99973; the rest is the roll excited by the 0.1° tilt), within two cycles (the first
/// reversed cycle overshoots to 1.13× the mirrored speed; with the beam's E I instead of the
/// plate's stiffening it was within one). The
/// finger-shaped film under a reversed rotation keeps its direction (not bi-directional, as in
/// the paper's Table 1).
#[test]
fn reversal_of_the_field() {
    let model = common::surrogate(&["steps_per_cycle=400"]);
    let d = common::design_at("designs/carangiform.toml", 526.0, 5.0);
    let r = common::reverse_on_the_fly(&model, &d, (4, 8));
    assert!(r.reverses, "{r:?}");
    assert!(
        r.completeness.is_some_and(|c| (c - 1.0).abs() < 1e-3),
        "{r:?}"
    );
    assert!(r.cycles_to_reverse.unwrap() <= 2, "{r:?}");
    let model = common::surrogate(&[]);
    let f = common::design_at("designs/finger-shaped.toml", 191.0, 5.0);
    let r = common::reverse_on_the_fly(&model, &f, (3, 6));
    assert!(
        !r.reverses && r.after_blpc.is_some_and(|a| a > 0.0),
        "{r:?}"
    );
}

/// A run that ends before a cycle after the switch measures no reversal: no blpc after it and no
/// completeness (reported as not measured, never as NaN), and it does not count as reversing.
/// Here the switch is at the end of the run (cycle 3 of 3; the finger-shaped film, surrogate).
#[test]
fn a_reversal_the_run_does_not_reach_is_not_measured() {
    let model = common::surrogate(&[]);
    let f = common::design_at("designs/finger-shaped.toml", 191.0, 5.0);
    let r = common::reverse_on_the_fly(&model, &f, (3, 3));
    assert!(r.before_blpc.is_some_and(f64::is_finite), "{r:?}");
    assert_eq!((r.after_blpc, r.completeness), (None, None), "{r:?}");
    assert!(!r.reverses && r.cycles_to_reverse.is_none(), "{r:?}");
}

/// With no tilt, the stability study reproduces the plain run's blpc exactly; the carangiform
/// recovers from a yaw of up to 90° (stable about z, margin > 0).
#[test]
fn zero_tilt_reproduces_the_steady_run() {
    let model = common::surrogate(&[]);
    let mut d = common::design("designs/carangiform.toml", &[]);
    d.set_mn(526.0).unwrap();
    d.set_fn(5.0).unwrap();
    let plain = run(&d, 5);
    let st = stability(
        &model,
        &d,
        &['z'],
        &[0.0, 30.0, 60.0, 90.0],
        5,
        0.1,
        Par::rayon(0),
    )
    .unwrap();
    assert_eq!(st.reference_blpc, plain.metrics.blpc);
    assert_eq!(st.reference_status, "steady");
    assert_eq!(st.runs.len(), 4);
    assert!(
        st.verdicts[0].stable && st.verdicts[0].margin > 0.0,
        "{:?}",
        st.verdicts
    );
}

/// The turn-over protocol's field (src/sim/mod.rs, `Drive`): the design's field up to the
/// switch; then one period along the film's net moment at the drive's amplitude, one period
/// turning it by 180° about y at constant magnitude, and then the design's protocol two periods
/// late (to 1e-15 T); with `turn_over_cycles` = 3 the turn takes three periods at a steady rate
/// and the protocol resumes four periods late.
#[test]
fn turn_over_field_aligns_turns_and_resumes() {
    use magswim::sim::{Drive, net_moment_direction};
    let d = common::design(
        "designs/anguilliform.toml",
        &["magnetization.turns=0.75", "magnetization.phase_deg=90"],
    );
    let run = RunOptions {
        reverse_at_cycle: Some(2),
        reversal: ReversalProtocol::TurnOver,
        ..Default::default()
    };
    let drive = Drive::new(&d, &run);
    let (t_rev, period) = (2.0 * d.period(), d.period());
    let b0 = d.field.amplitude_mt * 1e-3;
    let m = net_moment_direction(&d).expect("a net moment");
    let close = |a: nalgebra::Vector3<f64>, b: nalgebra::Vector3<f64>| (a - b).norm() < 1e-15;
    assert!(close(drive.value(0.7 * t_rev), d.field.value(0.7 * t_rev)));
    assert!(close(drive.value(t_rev + 0.5 * period), m * b0));
    for f in [0.1, 0.5, 0.9] {
        let b = drive.value(t_rev + (1.0 + f) * period);
        assert!((b.norm() - b0).abs() < 1e-15 && b.y.abs() < 1e-15, "{b}");
    }
    assert!(close(drive.value(t_rev + 2.0 * period), -m * b0));
    let t = t_rev + 3.3 * period;
    assert!(close(drive.value(t), d.field.value(t - 2.0 * period)));
    // Turned over in three periods: a quarter of the way round (45°) after 0.75 of one, half
    // way after 1.5, 180° less 0.6° 0.01 of a period before the end, and the protocol resumes
    // four periods late.
    let slow = Drive::new(
        &d,
        &RunOptions {
            turn_over_cycles: 3,
            ..run
        },
    );
    let axis = nalgebra::Vector3::y_axis();
    let turned = |angle: f64| nalgebra::Rotation3::from_axis_angle(&axis, angle) * m * b0;
    assert!(close(slow.value(t_rev + 0.5 * period), m * b0));
    assert!(close(
        slow.value(t_rev + 1.75 * period),
        turned(std::f64::consts::FRAC_PI_4)
    ));
    assert!(close(
        slow.value(t_rev + 2.5 * period),
        turned(std::f64::consts::FRAC_PI_2)
    ));
    assert!(close(
        slow.value(t_rev + 3.99 * period),
        turned(std::f64::consts::PI * (1.0 - 0.01 / 3.0))
    ));
    let t = t_rev + 5.3 * period;
    assert!(close(slow.value(t), d.field.value(t - 4.0 * period)));
    // The one-turn reading has no net moment: nothing to align, and the study says so.
    let one_turn = common::design("designs/anguilliform.toml", &[]);
    assert!(net_moment_direction(&one_turn).is_none());
    let model = common::surrogate(&[]);
    let err = reverse(
        &model,
        &one_turn,
        (2, 6),
        (ReversalProtocol::TurnOver, 1),
        0.005,
        Par::rayon(0),
    );
    assert!(err.is_err());
}

/// The paper's anguilliform reverses only by being turned over, never on the fly. Read with a
/// net moment (0.75 of a turn from 90°; the open reading of README) at Mn 60, Fn 5 on the
/// surrogate, swimming steadily at 0.014: reversing the oscillating field on the fly is a
/// half-period delay, and it keeps its direction (completeness −0.89); turned over, it swims
/// back (completeness 0.81 at the last of 16 cycles, seen −0.021 to −0.026 in the cycles just
/// after the turn, then slowing: the turned state is not yet steady in this reading).
#[test]
fn anguilliform_reverses_by_turning_over_not_on_the_fly() {
    let model = common::surrogate(&[]);
    let mut d = common::design(
        "designs/anguilliform.toml",
        &["magnetization.turns=0.75", "magnetization.phase_deg=90"],
    );
    d.set_mn(60.0).unwrap();
    d.set_fn(5.0).unwrap();
    let run = |p| reverse(&model, &d, (6, 16), (p, 1), 0.005, Par::rayon(0)).unwrap();
    let (fly, turn) = (
        run(ReversalProtocol::OnTheFly),
        run(ReversalProtocol::TurnOver),
    );
    assert!(
        !fly.reverses && fly.completeness.is_some_and(|c| c < 0.0),
        "{fly:?}"
    );
    assert!(
        turn.reverses && turn.completeness.is_some_and(|c| c > 0.5),
        "{turn:?}"
    );
    assert!(turn.per_cycle_blpc[9] < -0.01, "{:?}", turn.per_cycle_blpc);
}
