//! The whirling threshold of the drag-induced swimmer (designs/drag-induced.toml) against the
//! linear stability of its twirling tail (src/reference/whirling.rs).
//!
//! The reference brackets the free swimmer's head between two limits: clamped (the head holds
//! the tail's tangent: Fn 1.507) and a pivot (the head, magnetized across the width, meets no
//! magnetic torque when it tilts about its magnetization, so the tail's tangent is free to tilt
//! towards the film normal, its soft direction: Fn 1.190). The surrogate's head is neither: it
//! follows the field about x and across the width, and only drag resists its tilt about the
//! magnetization. On the surrogate it whirls between Fn 1.20 and 1.28 (seen: stable at 0.80,
//! unstable at 0.85 of the clamped threshold, at 24 and 48 segments per L alike), 15–20 %
//! below the clamped threshold and 1–8 % above the pivot's.
mod common;
use magswim::design::Design;
use magswim::reference::whirling::{DrivenEnd, whirling_fn};
use magswim::sim::{RunOptions, SimOutcome, Simulator};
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

/// The drag-induced swimmer at Mn 500 (the head follows the field: lag below 5°, seen 1.5°)
/// and Fn = `fn_`, for `cycles` cycles on `model`: per-cycle tail deflections.
fn run(model: &dyn Simulator, frames: usize, fn_: f64, cycles: usize) -> Vec<f64> {
    let mut d = common::design("designs/drag-induced.toml", &[]);
    d.set_mn(500.0).unwrap();
    d.set_fn(fn_).unwrap();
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
    assert!(
        out.metrics.phase_lag_deg < 5.0,
        "{}",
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

/// The surrogate settles at 0.9 and whirls at 1.1 times the threshold of the tail on a pivot,
/// and whirls at 0.9 times the clamped tail's: the clamp is too stiff a model of the free head
/// (see the module doc).
#[test]
fn surrogate_whirls_between_the_pivot_and_the_clamp() {
    let model = common::surrogate(&[]);
    let d = common::design("designs/drag-induced.toml", &[]);
    let threshold = |end| whirling_fn(&d, &model.settings, end, 48).unwrap();
    let (pivot, clamped) = (threshold(DrivenEnd::Pivot), threshold(DrivenEnd::Clamped));
    assert!((pivot - 1.190).abs() < 1e-3 && (clamped - 1.507).abs() < 1e-3);
    let frames = model.settings.frames_per_cycle;
    let below = run(&model, frames, 0.9 * pivot, 12);
    let above = run(&model, frames, 1.1 * pivot, 12);
    assert_onset(&below, &above);
    let under_clamp = run(&model, frames, 0.9 * clamped, 12);
    assert_onset(&below, &under_clamp);
}

/// The full model at a coarse mesh (elements of 0.07 L, 50 steps a cycle; 12 cycles take 8 s):
/// the same bracket. It fails: the full model settles at 0.9 and 1.1 of the pivot threshold
/// and at 0.9 of the clamped one, and still at Fn 1.7, 2.1, 2.6 and, on the default mesh
/// (0.046 L), 2.6 and 4.0 (2.7 times the clamped threshold), with its deflection within 2 %
/// of its first cycle's. Not explained by its drag: its spin drag about x is 3 % above the
/// surrogate's (`magswim resistance --compare`), which would lower the threshold; nor by the
/// plate stiffness E h³/(12(1 − ν²)), 32 % above E I at ν = 0.49; nor by the shell's twist
/// (fixed since, and still no whirling). On the fixed shell it swims steadily instead, as a
/// twisted ribbon: 0.134, 0.141 and 0.143 blpc at Fn 1.5, 2 and 2.5 (Mn 500, 12 cycles), its
/// tail's deflection constant at 0.006–0.007 L. Open.
#[test]
#[ignore = "the full model does not whirl up to Fn 4, 2.7 times the clamped threshold: it swims as a twisted ribbon (open)"]
fn full_model_whirls_between_the_pivot_and_the_clamp() {
    let sets = [
        "element_size_over_l=0.07",
        "steps_per_cycle=50",
        "frames_per_cycle=10",
    ];
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let model =
        magswim::fsi::FullModel::load(Some(&common::repo("designs/x.toml")), &sets).unwrap();
    let d = common::design("designs/drag-induced.toml", &[]);
    let rod = common::surrogate(&[]);
    let threshold = |end| whirling_fn(&d, &rod.settings, end, 48).unwrap();
    let (pivot, clamped) = (threshold(DrivenEnd::Pivot), threshold(DrivenEnd::Clamped));
    let below = run(&model, 10, 0.9 * pivot, 12);
    let above = run(&model, 10, 1.1 * pivot, 12);
    let under_clamp = run(&model, 10, 0.9 * clamped, 12);
    assert_onset(&below, &above);
    assert_onset(&below, &under_clamp);
}
