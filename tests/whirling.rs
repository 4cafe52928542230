//! The whirling threshold of the drag-induced swimmer (designs/drag-induced.toml) against the
//! linear stability of its twirling tail (src/reference/whirling.rs), and its one-way swimming
//! when the field's rotation is reversed.
//!
//! The reference brackets the free swimmer's head between two limits: clamped (the head holds
//! the tail's tangent: Fn 2.760) and a pivot (the head, magnetized across the width, meets no
//! magnetic torque when it tilts about its magnetization, so the tail's tangent is free to tilt
//! towards the film normal, its soft direction: Fn 1.905). The surrogate's head is neither: it
//! follows the field about x and across the width, and only drag resists its tilt about the
//! magnetization. On the surrogate it settles at 0.9 and whirls at 1.2 times the pivot's
//! threshold; at 1.1 its deflection grows 6× and saturates (seen), so the onset is near 1.1.
//!
//! Both thresholds and the surrogate carry the trapezoidal stiffening of the twisted tail
//! (models/surrogate.toml): without it the tail twists by N/C alone, the thresholds are Fn 1.190
//! (pivot) and 1.507 (clamped), and the surrogate whirled between 1.20 and 1.28.
mod common;
use magswim::design::Design;
use magswim::reference::whirling::{DrivenEnd, TwirlingRod, whirling_fn};
use magswim::rod::RodBody;
use magswim::sim::{RunOptions, SimOutcome, SimStatus, Simulator};
use nalgebra::Vector3;

/// Centreline point at reference x/L = `s`: the mean of the surface points whose reference x
/// (in the first frame, the straight film at t = 0) lies within 1 % of L of the nearest one.
fn station(reference: &[[f64; 3]], points: &[[f64; 3]], s: f64, l: f64) -> Vector3<f64> {
    let off = |p: &[f64; 3]| (p[0] / l - s).abs();
    let nearest = reference.iter().map(off).fold(f64::INFINITY, f64::min);
    let picked: Vec<_> = (0..reference.len())
        .filter(|&i| off(&reference[i]) <= nearest + 0.01)
        .map(|i| Vector3::from(points[i]))
        .collect();
    picked.iter().sum::<Vector3<f64>>() / picked.len() as f64
}

/// Largest distance of the tail tip (x = 0) from the head's axis (the line through the front
/// end and the head–tail junction), over L, in each cycle.
fn tail_deflection(out: &SimOutcome, design: &Design, frames_per_cycle: usize) -> Vec<f64> {
    let (l, junction) = (design.length(), 1.0 - design.nondim().l0_over_l);
    let reference = &out.frames[0].1.points;
    let offsets: Vec<f64> = out.frames[1..]
        .iter()
        .map(|(_, f)| {
            let at = |s| station(reference, &f.points, s, l);
            let (front, joint, tip) = (at(1.0), at(junction), at(0.0));
            let axis = (front - joint).normalize();
            let r = tip - joint;
            (r - axis * r.dot(&axis)).norm() / l
        })
        .collect();
    offsets
        .chunks(frames_per_cycle)
        .map(|c| c.iter().copied().fold(0.0, f64::max))
        .collect()
}

/// The drag-induced swimmer at Mn 500 (the head follows the field: lag below 5°, seen 1.5–4°)
/// and Fn = `fn_`, for `cycles` cycles on `model`: per-cycle tail deflections (fewer if it
/// coils into self-contact, which stops the run).
fn run(model: &dyn Simulator, frames: usize, fn_: f64, cycles: usize) -> Vec<f64> {
    let d = common::design_at("designs/drag-induced.toml", 500.0, fn_);
    let out = model
        .simulate(
            &d,
            &RunOptions {
                cycles,
                record_frames: true,
                ..Default::default()
            },
        )
        .unwrap();
    // A run that coils into contact stops before its lag is measured.
    assert!(
        out.status == SimStatus::SelfContact || out.metrics.phase_lag_deg < 5.0,
        "{:?} {}",
        out.status,
        out.metrics.phase_lag_deg
    );
    tail_deflection(&out, &d, frames)
}

/// Below the threshold the tail's deflection (the response to the seeded imperfection, 0.1°
/// of magnetization tilt) settles: the last cycle's is within 2 % of the one before and within
/// twice the first cycle's. Above it the deflection grows from the seed by a factor over 10
/// within 12 cycles, by more than 20 % a cycle in between (seen 1.6 a cycle before it
/// saturates).
fn assert_onset(below: &[f64], above: &[f64]) {
    let n = below.len();
    assert!(below[n - 1] < 1.02 * below[n - 2], "below: {below:?}");
    assert!(below[n - 1] < 2.0 * below[0], "below: {below:?}");
    let grown = above.iter().position(|&a| a > 10.0 * above[0]);
    assert!(grown.is_some(), "above: {above:?}");
    let k = grown.unwrap();
    assert!(k >= 2, "above: {above:?}");
    assert!(above[k - 1] > 1.2 * above[k - 2], "above: {above:?}");
}

/// The surrogate settles at 0.9 and whirls at 1.2 times the threshold of the tail on a pivot,
/// which is below 0.9 times the clamped tail's: the clamp is too stiff a model of the free head
/// (see the module doc). The thresholds are the trapezoidal ones, and the linear twist's
/// without the term.
#[test]
fn surrogate_whirls_between_the_pivot_and_the_clamp() {
    let model = common::surrogate(&[]);
    let d = common::design("designs/drag-induced.toml", &[]);
    let threshold = |settings, end| whirling_fn(&d, settings, end, 48).unwrap();
    let (pivot, clamped) = (
        threshold(&model.settings, DrivenEnd::Pivot),
        threshold(&model.settings, DrivenEnd::Clamped),
    );
    assert!((pivot - 1.905).abs() < 1e-3 && (clamped - 2.760).abs() < 1e-3);
    let linear = common::surrogate(&["trapezoidal_twist=false"]);
    assert!((threshold(&linear.settings, DrivenEnd::Pivot) - 1.190).abs() < 1e-3);
    assert!((threshold(&linear.settings, DrivenEnd::Clamped) - 1.507).abs() < 1e-3);
    let frames = model.settings.frames_per_cycle;
    let below = run(&model, frames, 0.9 * pivot, 12);
    let above = run(&model, frames, 1.2 * pivot, 12);
    assert_onset(&below, &above);
    assert!(1.2 * pivot < 0.9 * clamped);
}

/// The whirling onset is set by the drag on the tail, so it follows the hydrodynamics, not the
/// solid. The full model (coarse mesh, 0.07 L, 50 steps a cycle; the default mesh gives the same
/// deflections to 2 digits at Fn 3.0 and 3.4, seen) and the film surrogate (the same single
/// layer on the rod) both settle at Fn 3.0, 1.09 times the clamped threshold, and both whirl at
/// 3.4 (1.23 times): the deflection grows from the seed by over 3× (seen 4.6× on the film
/// surrogate, which saturates in an unsteady whirl that swims, and 17× on the full model, which
/// coils into self-contact in cycle 5). Seen between: at 3.2 both fluctuate below 1.7× the first
/// cycle's deflection, and at 2.3 both settle. The RFT surrogate has whirled into a steady helix
/// by 2.3 and coiled into contact at 3.0. So the onsets of the two models with the full model's
/// hydrodynamics agree within ±6 % (3.0–3.4), and lie above the bracket of the reference, whose
/// drag is RFT's. RFT underestimates the drag of a finite ribbon's ends: the surrogate's rigid
/// resistance of this film is 0.88–0.89 of the full model's in translation but 0.49–0.53 in
/// rotation about y and z (`magswim resistance designs/drag-induced.toml --compare`), which
/// weights the ends; the whirl moves the tail's free end most. With RFT's perpendicular drag
/// raised by the translation ratio (1.12) the reference's bracket is 2.21–2.81, with the
/// rotation ratio (2), 3.65–4.05: the full model's onset lies between. A reference with the
/// film's drag distribution along the tail is not built.
#[test]
fn full_model_whirls_where_the_film_surrogate_does() {
    let full = common::full(&[
        "element_size_over_l=0.07",
        "steps_per_cycle=50",
        "frames_per_cycle=10",
    ]);
    let film = common::surrogate(&["hydrodynamics=film"]);
    let rft = common::surrogate(&[]);
    let frames = film.settings.frames_per_cycle;
    let settles = |d: &[f64]| {
        let n = d.len();
        n == 12 && d[n - 1] < 1.02 * d[n - 2] && d[n - 1] < 2.0 * d[0]
    };
    let grows = |d: &[f64], by: f64| d.iter().any(|&x| x > by * d[0]);
    for (name, below, above) in [
        ("full", run(&full, 10, 3.0, 12), run(&full, 10, 3.4, 12)),
        (
            "film",
            run(&film, frames, 3.0, 12),
            run(&film, frames, 3.4, 12),
        ),
    ] {
        assert!(settles(&below), "{name} at 3.0: {below:?}");
        assert!(grows(&above, 3.0), "{name} at 3.4: {above:?}");
    }
    let rft_below = run(&rft, frames, 3.0, 12);
    assert!(grows(&rft_below, 10.0), "RFT at 3.0: {rft_below:?}");
}

/// The reference with two corrections towards the full model's drag, neither of which lifts it
/// to the onset the full model and the film surrogate share (settled at Fn 3.0, whirling at
/// 3.4; above). The drag's rise towards the tail's free end, in the local slender-body form
/// (`SlenderEnds`), lowers both thresholds (seen 1.52 on the pivot and 1.97 clamped, against
/// 1.905 and 2.760): the tip drags more but is driven as hard. The twisted-ribbon thrust
/// stabilizes (without it 1.54 and 1.97), and doubled, as the full model's coupling is (RFT's
/// helicoid coupling is 41–54 % low, tests/surrogate_hydrodynamics.rs), it gives 2.32 and 2.67,
/// still below 3.0. Spin drag, which sets the round rod's threshold, is RFT's within 3 %
/// (`magswim resistance designs/drag-induced.toml --compare`, Wx). What keeps the full model
/// twirling longer is not in this local, clamped-or-pivoted model of the tail.
#[test]
fn neither_tip_drag_nor_the_full_thrust_reaches_the_full_models_onset() {
    let model = common::surrogate(&[]);
    let d = common::design("designs/drag-induced.toml", &[]);
    let body = RodBody::new(&d, &model.settings);
    let tail = TwirlingRod::passive_part(&body).unwrap();
    let fn_at = |rod: TwirlingRod, end| rod.critical_fn(&d, end, 48).unwrap();
    let thrust = |k: f64| TwirlingRod {
        thrust: k * tail.thrust,
        ..tail
    };
    let tip = tail.with_slender_ends(&body, &model.settings.drag);
    for end in [DrivenEnd::Pivot, DrivenEnd::Clamped] {
        let rft = fn_at(tail, end);
        assert!(fn_at(tip, end) < 0.9 * rft, "{end:?}: tip drag");
        assert!(fn_at(thrust(0.0), end) < 0.9 * rft, "{end:?}: no thrust");
        assert!(fn_at(thrust(2.0), end) < 3.0, "{end:?}: doubled thrust");
    }
}

/// The paper's drag-induced swimmer is not bi-directional: its helix is set by the film, not by
/// the field's sense. Reversing the rotation at the start of cycle 4 of 8 (Mn 500, Fn 2.5,
/// where it swims steadily as a twisted ribbon below the whirling onset) leaves it swimming the
/// same way at nearly the same speed on all three models: completeness (−blpc after over blpc
/// before) below −0.9 (seen −0.98 on both surrogates, −0.99 on the full model at the coarse
/// mesh of the test above).
#[test]
fn drag_induced_keeps_its_direction_when_the_rotation_reverses() {
    let full = common::full(&["element_size_over_l=0.07", "steps_per_cycle=50"]);
    let film = common::surrogate(&["hydrodynamics=film"]);
    let rft = common::surrogate(&[]);
    let d = common::design_at("designs/drag-induced.toml", 500.0, 2.5);
    let models: [(&str, &dyn Simulator); 3] = [("rft", &rft), ("film", &film), ("full", &full)];
    for (name, model) in models {
        let r = common::reverse_on_the_fly(model, &d, (4, 8));
        assert!(r.before_blpc.is_some_and(|b| b > 0.05), "{name}: {r:?}");
        assert!(
            !r.reverses && r.completeness.is_some_and(|c| c < -0.9),
            "{name}: {r:?}"
        );
    }
}
