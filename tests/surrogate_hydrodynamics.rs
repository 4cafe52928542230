//! The surrogate's film hydrodynamics (src/rod/film_drag.rs) against the full model's single
//! layer on its own, finer mesh: rigid resistances of the five paper outlines and of a rigid
//! helicoid (a uniformly twisted ribbon), whose rotation–translation coupling is what propels a
//! twisted ribbon.
mod common;
use common::{design, repo, surrogate};
use magswim::fsi::FullModel;
use magswim::numerics::so3::exp;
use magswim::rod::RodState;
use magswim::rod::body::RodBody;
use magswim::rod::film_drag::FilmDrag;
use magswim::shell::mesh::mesh_design;
use magswim::sim::Simulator;
use magswim::stokes::Stokeslets;
use magswim::stokes::film::FilmQuadrature;
use nalgebra::{Matrix6, Vector3};

const DESIGNS: [&str; 5] = [
    "designs/carangiform.toml",
    "designs/anguilliform.toml",
    "designs/drag-induced.toml",
    "designs/field-induced.toml",
    "designs/finger-shaped.toml",
];

/// Every diagonal entry of the six-mode rigid resistance (translation along and rotation about
/// x, y, z, about the centroid) of the surrogate's carried mesh within 10 % of the full model's
/// at both models' default settings (seen: 0.4–5.3 %, every one high, the largest for rotation
/// of the slender films about their normal; RFT is 3–80 % off, `magswim resistance --compare`).
#[test]
fn rigid_resistance_of_the_five_outlines() {
    let rod = surrogate(&["hydrodynamics=film"]);
    let full = FullModel::load(Some(&repo("designs/x.toml")), &[]).expect("full settings");
    for path in DESIGNS {
        let d = design(path, &[]);
        let (s, f) = (
            rod.resistance(&d).expect("surrogate"),
            full.resistance(&d).expect("full"),
        );
        for k in 0..6 {
            let ratio = s[(k, k)] / f[(k, k)];
            assert!(
                (ratio - 1.0).abs() < 0.10,
                "{path} mode {k}: surrogate/full = {ratio:.4}"
            );
        }
    }
}

/// The slender limit of the hydrodynamics: the carangiform's outline stretched at fixed area to
/// L/W = 10, 20 and 40. Every diagonal resistance of the surrogate's carried mesh is within 2 %
/// of the full model's (seen: at most 0.3 % at L/W 10, 1.1 % at 20 and 40, with the carried
/// mesh no longer along than half a drag length, models/surrogate.toml; before that rule
/// 4.6 % at L/W 10 and 1.5 % at 40): the two discretizations of the same Stokes problem agree
/// on a ribbon (RFT at L/W 40: 0.65 and 0.70 of the full model for rotation about y and z,
/// `magswim resistance designs/carangiform.toml --aspect-ratio 40 --compare`).
#[test]
fn rigid_resistance_meets_in_the_slender_limit() {
    let rod = surrogate(&["hydrodynamics=film"]);
    let full = FullModel::load(Some(&repo("designs/x.toml")), &[]).expect("full settings");
    let worst: Vec<f64> = [10.0, 20.0, 40.0]
        .iter()
        .map(|&ar| {
            let mut d = design("designs/carangiform.toml", &[]);
            d.set_aspect_ratio(ar).unwrap();
            let (s, f) = (
                rod.resistance(&d).expect("surrogate"),
                full.resistance(&d).expect("full"),
            );
            (0..6)
                .map(|k| (s[(k, k)] / f[(k, k)] - 1.0).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    assert!(
        worst.iter().all(|w| *w < 0.02),
        "largest deviations {worst:?}"
    );
}

/// The rigid resistance of a ribbon twisted uniformly by `turns` turns about x (a helicoid),
/// on the surrogate's carried mesh and on the full model's mesh carrying the same twist.
fn helicoid(path: &str, turns: f64) -> (Matrix6<f64>, Matrix6<f64>) {
    let rod = surrogate(&["hydrodynamics=film"]);
    let d = design(path, &[]);
    let l = d.length();
    let tau = turns * 2.0 * std::f64::consts::PI / l;
    let twist = |x: f64| exp(&(Vector3::x() * (tau * x)));
    let body = RodBody::new(&d, &rod.settings);
    let mut q = RodState::reference(&body, nalgebra::Rotation3::identity());
    for (e, s) in body.segs.iter().enumerate() {
        let mid = 0.5 * (body.nodes[s.a].x + body.nodes[s.b].x);
        q.r[e] = twist(mid);
    }
    let center = Vector3::new(0.5 * l, 0.0, 0.0);
    let film = FilmDrag::new(&d, &body, rod.settings.film_element_over_l).expect("carried mesh");
    let surrogate = film.rigid_resistance(&q, &center).expect("surrogate");
    let full = FullModel::load(Some(&repo("designs/x.toml")), &[]).expect("full settings");
    let mesh = mesh_design(&d, full.settings.element_size_over_l * l).expect("mesh");
    let quad = FilmQuadrature::new(&mesh.nodes, &mesh.triangles).expect("quadrature");
    let x: Vec<Vector3<f64>> = mesh
        .nodes
        .iter()
        .map(|p| twist(p.x) * Vector3::new(0.0, p.y, p.z) + Vector3::x() * p.x)
        .collect();
    let fluid = Stokeslets::free(quad.blob(), d.viscosity());
    (surrogate, quad.rigid_resistance(&fluid, &x, &center))
}

/// A twisted ribbon turned about its axis pushes along it: the coupling R_{x,Ωx} of a rigid
/// helicoid (the drag-induced ribbon, a quarter, half and whole turn over its length) on the
/// carried mesh within 15 % of the full model's, with the same sign (seen 0.95–0.97; RFT's is
/// 0.46–0.59 of it); and the axial drag and spin resistance within 10 % (seen under 1 %).
#[test]
fn rigid_helicoid_couples_rotation_and_translation() {
    for turns in [0.25, 0.5, 1.0] {
        let (s, f) = helicoid("designs/drag-induced.toml", turns);
        let coupling = s[(0, 3)] / f[(0, 3)];
        assert!(
            (coupling - 1.0).abs() < 0.15,
            "{turns} turns: coupling surrogate/full = {coupling:.4} ({:.3e} vs {:.3e})",
            s[(0, 3)],
            f[(0, 3)]
        );
        for k in [0, 3] {
            let ratio = s[(k, k)] / f[(k, k)];
            assert!(
                (ratio - 1.0).abs() < 0.10,
                "{turns} turns, mode {k}: {ratio:.4}"
            );
        }
    }
}

/// Swimming, where the film bends: the carangiform of designs/ (corn syrup, Mn 70, Fn 34.8, the
/// main job's start) swims at the same blpc on the film surrogate and on the full model within
/// 15 % over 3 cycles (seen: 0.0080 against 0.0084, −5 %; RFT gives 0.0136, +62 %), both steady.
#[test]
fn film_surrogate_swims_the_carangiform_at_the_full_models_speed() {
    use magswim::sim::{RunOptions, SimStatus};
    let d = design("designs/carangiform.toml", &[]);
    let run = RunOptions {
        cycles: 3,
        ..Default::default()
    };
    let rod = surrogate(&["hydrodynamics=film"]);
    let full = FullModel::load(Some(&repo("designs/x.toml")), &[]).expect("full settings");
    let (s, f) = (
        rod.simulate(&d, &run).expect("surrogate"),
        full.simulate(&d, &run).expect("full"),
    );
    let ratio = s.metrics.blpc / f.metrics.blpc;
    assert!(
        (ratio - 1.0).abs() < 0.15,
        "film {} against full {}",
        s.metrics.blpc,
        f.metrics.blpc
    );
    assert_eq!(s.status, SimStatus::Steady);
    assert_eq!(f.status, SimStatus::Steady);
}

/// The slender limit swimming (issue 16, item 4): the carangiform's outline stretched at fixed
/// area to L/W 40, Mn 100, Fn 5, 3 cycles (floppy on both models, the head's stroke decaying
/// over about 30 drag lengths). The film surrogate is within 10 % of the full model (seen
/// 0.00136 against 0.00150: 0.91; 0.94 and 0.93 at L/W 10 and 20, `magswim simulate
/// designs/carangiform.toml --aspect-ratio AR --mn 100 --fn 5 --cycles 3`). That needs the
/// drag-length rule of models/surrogate.toml: at 24 segments a length it was 0.77. RFT is
/// 3.5× fast there: its drag, not its rod, is what is wrong at any L/W.
#[test]
fn film_surrogate_swims_a_slender_ribbon_at_the_full_models_speed() {
    let mut d = design("designs/carangiform.toml", &[]);
    d.set_aspect_ratio(40.0).unwrap();
    d.set_mn(100.0).unwrap();
    d.set_fn(5.0).unwrap();
    let opts = magswim::sim::RunOptions {
        cycles: 3,
        ..Default::default()
    };
    let blpc = |m: &dyn Simulator| m.simulate(&d, &opts).unwrap().metrics.blpc;
    let full = blpc(&FullModel::load(Some(&repo("designs/x.toml")), &[]).unwrap());
    let film = blpc(&surrogate(&["hydrodynamics=film"]));
    let rft = blpc(&surrogate(&[]));
    assert!((film / full - 1.0).abs() < 0.10, "film {film} full {full}");
    assert!(rft / full > 2.0, "RFT {rft} full {full}");
}
