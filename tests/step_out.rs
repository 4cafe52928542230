//! The step-out bound of a swimmer spun by a field rotating about its axis
//! (src/reference/step_out.rs), on the drag-induced ribbon (designs/drag-induced.toml): the
//! magnetic couple |m⊥| B sin δ carries the viscous couple R_xx ω, so a rigid body lags the field
//! by δ = asin(f/f*) and cannot follow above f* = |m⊥| B / (2π R_xx).
mod common;
use magswim::design::Design;
use magswim::reference::step_out::{step_out_frequency, step_out_ratio, transverse_moment};
use magswim::sim::{RunOptions, Simulator};
use std::f64::consts::PI;

/// The full model at its defaults.
fn full() -> magswim::fsi::FullModel {
    magswim::fsi::FullModel::load(Some(&common::repo("designs/x.toml")), &[]).unwrap()
}

/// R_xx of the straight design on `model` [N·m·s].
fn spin_resistance(model: &dyn Simulator, d: &Design) -> f64 {
    model.resistance(d).unwrap()[(3, 3)]
}

/// The mean phase lag of the moment behind the field over 3 cycles [°].
fn lag(model: &dyn Simulator, d: &Design) -> f64 {
    let run = RunOptions {
        cycles: 3,
        ..Default::default()
    };
    model.simulate(d, &run).unwrap().metrics.phase_lag_deg
}

/// The head is magnetized across its whole width, so |m⊥| = M L0 W h (the rod's moment sum is
/// within 0.2 % of it, seen 0.17 % low: the segment that straddles the head's end averages 32
/// samples of the profile) and the bound is the outline's alone, 2π R_xx/(μ W² L) (to 1e-12).
/// On the full model it is Mn/Fn = 10.6 (seen 10.66): the paper's best point of this swimmer,
/// (53, 15), is at a third of it, where no synchronous rotation exists (both models: lag 86°,
/// README).
#[test]
fn bound_of_the_drag_induced_outline() {
    let rod = common::surrogate(&[]);
    let d = common::design("designs/drag-induced.toml", &[]);
    let (l, w, h) = (d.length(), d.width(), d.thickness());
    let l0 = d.nondim().l0_over_l * l;
    let m = d.remanent_magnetization() * l0 * w * h;
    let mt = transverse_moment(&d, &rod.settings);
    assert!((mt / m - 1.0).abs() < 2e-3, "{mt} against {m}");
    let r_xx = spin_resistance(&full(), &d);
    let ratio = step_out_ratio(&d, &rod.settings, r_xx);
    let closed = 2.0 * PI * r_xx / (d.viscosity() * w * w * l) * m / mt;
    assert!(
        (ratio / closed - 1.0).abs() < 1e-12,
        "{ratio} against {closed}"
    );
    assert!((ratio - 10.64).abs() < 0.1, "{ratio}");
    assert!(53.0 / 15.0 < 0.34 * ratio);
}

/// A stiff ribbon (E × 10⁴, so it spins rigidly) at f = 0.5 f* and 0.8 f* lags the field by
/// asin(f/f*) = 30° and 53.13°, within 0.1°, on each model with its own resistance (seen 30.000° and 53.130°
/// on the surrogate, 29.990° and 53.112° on the full model; the mean over 3 cycles, the start
/// included), and at 1.25 f* it tumbles (mean lag beyond 80°, seen 105° and 98°).
#[test]
fn a_stiff_ribbon_lags_by_the_torque_balance() {
    let rod = common::surrogate(&[]);
    let stiff = common::design(
        "designs/drag-induced.toml",
        &["material.youngs_modulus_kpa=850000"],
    );
    let models: [(&str, Box<dyn Simulator>); 2] = [
        ("surrogate", Box::new(common::surrogate(&[]))),
        ("full", Box::new(full())),
    ];
    for (name, model) in &models {
        let f_star = step_out_frequency(
            &stiff,
            &rod.settings,
            spin_resistance(model.as_ref(), &stiff),
        );
        for ratio in [0.5, 0.8, 1.25] {
            let mut d = stiff.clone();
            d.field.frequency_hz = ratio * f_star;
            let seen = lag(model.as_ref(), &d);
            if ratio < 1.0 {
                let expected = ratio.asin().to_degrees();
                assert!(
                    (seen - expected).abs() < 0.1,
                    "{name} at {ratio} f*: {seen}° against {expected}°"
                );
            } else {
                assert!(seen > 80.0, "{name} at {ratio} f*: {seen}°");
            }
        }
    }
}

/// The design's soft ribbon at Mn 53 twists behind its head and spins with less resistance than
/// its straight shape: at 0.7 of the bound's Fn it lags less than the rigid asin(0.7) = 44.4°
/// (seen 37.5° full, 32.9° surrogate), and at twice the bound both models have stepped out
/// (lag beyond 80°; seen 91.5° and 86.5° at Fn 10).
#[test]
fn the_soft_ribbon_steps_out_near_the_bound() {
    let rod = common::surrogate(&[]);
    let d = common::design("designs/drag-induced.toml", &[]);
    let ratio = step_out_ratio(&d, &rod.settings, spin_resistance(&full(), &d));
    let fn_star = 53.0 / ratio;
    let models: [(&str, Box<dyn Simulator>); 2] = [
        ("surrogate", Box::new(common::surrogate(&[]))),
        ("full", Box::new(full())),
    ];
    for (name, model) in &models {
        let follows = lag(
            model.as_ref(),
            &common::design_at("designs/drag-induced.toml", 53.0, 0.7 * fn_star),
        );
        assert!(follows < 0.7f64.asin().to_degrees(), "{name}: {follows}°");
        assert!(follows > 20.0, "{name}: {follows}°");
        let out = lag(
            model.as_ref(),
            &common::design_at("designs/drag-induced.toml", 53.0, 2.0 * fn_star),
        );
        assert!(out > 80.0, "{name}: {out}°");
    }
}
