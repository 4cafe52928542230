//! Shared helpers of the integration tests.
#![allow(dead_code)]
use magswim::design::Design;
use magswim::io::design_file::load_design;
use magswim::rod::RodModel;
use std::path::{Path, PathBuf};

/// Path of a file in the repository.
pub fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// Loads a design of the repository with `--set` style overrides.
pub fn design(rel: &str, sets: &[&str]) -> Design {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    load_design(&repo(rel), &sets).expect("design loads")
}

/// A design of the repository at magnetic number `mn` and fluid number `fn_`.
pub fn design_at(rel: &str, mn: f64, fn_: f64) -> Design {
    let mut d = design(rel, &[]);
    d.set_mn(mn).expect("Mn in range");
    d.set_fn(fn_).expect("Fn in range");
    d
}

/// The surrogate with `surrogate.*` overrides (without the prefix).
pub fn surrogate(sets: &[&str]) -> RodModel {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    RodModel::load(Some(&repo("designs/x.toml")), &sets).expect("settings load")
}

/// The full model with `full.*` overrides (without the prefix).
pub fn full(sets: &[&str]) -> magswim::fsi::FullModel {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    magswim::fsi::FullModel::load(Some(&repo("designs/x.toml")), &sets).expect("settings load")
}

/// `design` on `model` with its field reversed on the fly at the start of cycle `at` of
/// `cycles` (floppy below 0.005 blpc, all threads).
pub fn reverse_on_the_fly(
    model: &dyn magswim::sim::Simulator,
    design: &Design,
    (at, cycles): (usize, usize),
) -> magswim::study::reverse::Reversal {
    magswim::study::reverse::reverse(
        model,
        design,
        (at, cycles),
        (magswim::sim::ReversalProtocol::OnTheFly, 1),
        0.005,
        magswim::numerics::parallel::Par::rayon(0),
    )
    .expect("the reversal runs")
}
