//! Regimes, on-the-fly reversal and stability against tilt (surrogate; the full model shares the
//! same code paths through the Simulator interface).
mod common;
use magswim::numerics::parallel::Par;
use magswim::sim::{RunOptions, SimStatus, Simulator};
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
/// same to 1e-4), the carangiform reverses within one cycle to the mirrored speed: completeness
/// 1 within 1e-3 (seen 0.99992; the rest is the roll excited by the 0.1° tilt). The
/// finger-shaped film under a reversed rotation keeps its direction (not bi-directional, as in
/// the paper's Table 1).
#[test]
fn reversal_of_the_field() {
    let model = common::surrogate(&["steps_per_cycle=400"]);
    let mut d = common::design("designs/carangiform.toml", &[]);
    d.set_mn(526.0).unwrap();
    d.set_fn(5.0).unwrap();
    let r = reverse(&model, &d, 4, 8, 0.005, Par::rayon(0)).unwrap();
    assert!(r.reverses, "{r:?}");
    assert!((r.completeness - 1.0).abs() < 1e-3, "{r:?}");
    assert!(r.cycles_to_reverse.unwrap() <= 1);
    let model = common::surrogate(&[]);
    let mut f = common::design("designs/finger-shaped.toml", &[]);
    f.set_mn(191.0).unwrap();
    f.set_fn(5.0).unwrap();
    let r = reverse(&model, &f, 3, 6, 0.005, Par::rayon(0)).unwrap();
    assert!(!r.reverses && r.after_blpc > 0.0, "{r:?}");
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
