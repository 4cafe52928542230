//! Parts of the outline cast of another elastomer ([[material.parts]]): the finger's central
//! flap of pure Ecoflex.
mod common;
use magswim::design::{Design, Part, PartMaterial};
use magswim::fsi::FullModel;
use magswim::sim::{RunOptions, Simulator};

fn every_part(d: &Design, kpa: f64) -> Design {
    let mut d = d.clone();
    d.material.parts = [Part::Base, Part::OuterFlaps, Part::CentralFlap]
        .map(|part| PartMaterial {
            part,
            youngs_modulus_kpa: kpa,
            source: String::new(),
        })
        .to_vec();
    d
}

/// Every part of the finger film given twice the composite's modulus is the film of a composite
/// twice as stiff: the same swimming on both models, every cycle (within 1e-12 blpc; the part
/// moduli must reach every elastic term, stretch, shear, bending and twist of the rod,
/// membrane and bending of the shell).
#[test]
fn every_part_stiffer_is_a_stiffer_film() {
    let d = common::design("designs/finger-shaped.toml", &["material.parts=[]"]);
    let parts = every_part(&d, 2.0 * d.material.youngs_modulus_kpa);
    let mut stiff = d.clone();
    stiff.material.youngs_modulus_kpa *= 2.0;
    parts.validate().unwrap();
    let run = |m: &dyn Simulator, d: &Design, cycles| {
        m.simulate(
            d,
            &RunOptions {
                cycles,
                ..Default::default()
            },
        )
        .unwrap()
        .metrics
        .per_cycle_blpc
    };
    let rod = common::surrogate(&[]);
    let full = FullModel::load(
        Some(&common::repo("designs/x.toml")),
        &[
            "steps_per_cycle=20".into(),
            "element_size_over_l=0.1".into(),
        ],
    )
    .unwrap();
    for (m, cycles) in [(&rod as &dyn Simulator, 3), (&full, 1)] {
        let (a, b) = (run(m, &parts, cycles), run(m, &stiff, cycles));
        let soft = run(m, &d, cycles);
        assert!(
            (a[cycles - 1] - soft[cycles - 1]).abs() > 1e-4,
            "{a:?} {soft:?}"
        );
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-12, "{} {a:?} {b:?}", m.name());
        }
    }
}

/// A part other than the base on a single-part outline, or a part listed twice, is refused,
/// naming the field.
#[test]
fn bad_part_materials_are_refused() {
    let d = common::design("designs/carangiform.toml", &[]);
    let mut bad = every_part(&d, 55.0);
    bad.material.parts.truncate(2);
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("material.parts[1].part"), "{e}");
    let f = common::design("designs/finger-shaped.toml", &[]);
    let mut twice = every_part(&f, 55.0);
    twice.material.parts[1].part = Part::Base;
    let e = twice.validate().unwrap_err().to_string();
    assert!(
        e.contains("material.parts[1].part") && e.contains("twice"),
        "{e}"
    );
}
