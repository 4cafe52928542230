//! Self-contact as physics on the full model (src/sim/contact.rs): a film driven to close on
//! itself stops at about one thickness instead of passing through.
mod common;
use magswim::fsi::{FsiOptions, FsiStepper};
use magswim::shell::assembly::ShellAssembly;
use magswim::shell::element::ShellMaterial;
use magswim::shell::mesh::mesh_design;
use magswim::sim::contact::{ContactSettings, SelfContact, close_pairs};
use magswim::stokes::Stokeslets;
use nalgebra::Vector3;

/// The anguilliform film's magnetization turns once along its length, so in a constant field
/// along x it curls into a ring of its own length whose two ends meet (every element's
/// magnetization then points along the field). 150 mT in the design's corn syrup, 300 steps
/// of 2 ms from the flat film, nodal Stokeslets, default mesh. Returns the smallest
/// distance between nodes more than 3 h apart on the film over the run, the total energy after
/// each step, and the barrier's energy at the end (infinite if a pair ends inside its offset).
fn curl(contact: bool) -> (f64, Vec<f64>, f64) {
    let d = common::design("designs/anguilliform.toml", &[]);
    let h = d.thickness();
    let mesh = mesh_design(&d, 0.046 * d.length()).unwrap();
    let mat = ShellMaterial::of(&d);
    let settings = ContactSettings {
        barrier: true,
        offset_over_h: 0.75,
        reach_over_h: 0.25,
        stiffness_over_d: 1.0,
        continue_after_contact: true,
    };
    let self_contact = SelfContact::of(&settings, &d, mesh.nodes.clone()).unwrap();
    let barrier = self_contact.barrier;
    let opts = FsiOptions {
        newton_tol: 1e-9,
        newton_max_iter: 30,
        line_search: true,
        krylov_tol: 1e-8,
        krylov_max_iter: 30,
        length: d.length(),
        par: magswim::numerics::parallel::all_threads(),
    };
    let fluid = Stokeslets::free(0.5 * mesh.mean_spacing(), d.viscosity());
    let asm = ShellAssembly::new(&mesh).unwrap();
    let st = FsiStepper::new(&mesh, mat, asm, fluid, None, opts, mesh.nodes.clone());
    let mut st = if contact {
        st.with_contact(self_contact)
    } else {
        st
    };
    let b = Vector3::new(0.15, 0.0, 0.0);
    let mut closest = f64::INFINITY;
    let mut energies = Vec::new();
    for _ in 0..300 {
        st.step(2e-3, &b).expect("step converges");
        let x = st.x.clone();
        for (i, j) in close_pairs(&mesh.nodes, &x, 3.0 * h, f64::INFINITY) {
            closest = closest.min((x[i] - x[j]).norm());
        }
        energies.push(st.energy(&x, &b));
    }
    let x = st.x.clone();
    let barrier_energy = close_pairs(&mesh.nodes, &x, 3.0 * h, barrier.range())
        .iter()
        .map(|&(i, j)| {
            barrier
                .pair(&x[i], &x[j])
                .map_or(f64::INFINITY, |t| t.energy)
        })
        .sum();
    (closest / h, energies, barrier_energy)
}

/// With the barrier the ring's ends stop between the offset (0.75 h) and one thickness, the
/// barrier holds positive energy at the end, and the total energy (elastic + magnetic +
/// barrier) falls at every step, as it must in an overdamped gradient flow (to 1e-9 of its
/// range). Without it the ends pass into each other (closest approach below 0.5 h). Seen: 0.968 h
/// with the barrier, 0.002 h without.
#[test]
fn curling_film_stops_at_one_thickness() {
    let (with, energies, barrier_energy) = curl(true);
    assert!((0.75..1.0).contains(&with), "closest approach {with} h");
    assert!(barrier_energy > 0.0, "barrier energy {barrier_energy}");
    let range = energies[0] - energies[energies.len() - 1];
    assert!(range > 0.0, "energy {energies:?}");
    for (k, w) in energies.windows(2).enumerate() {
        assert!(
            w[1] <= w[0] + 1e-9 * range,
            "step {}: energy rises {} → {}",
            k + 1,
            w[0],
            w[1]
        );
    }
    let (without, _, _) = curl(false);
    assert!(
        without < 0.5,
        "without the barrier: closest approach {without} h"
    );
}

/// With `continue_after_contact` the run goes on after the first contact, whose instant the
/// status keeps; without it the run stops there. The curling film of the test above through
/// `simulate` (150 mT along x as a bias, 3 cycles of the design's 5 Hz).
#[test]
fn a_run_can_continue_after_contact() {
    use magswim::fsi::FullModel;
    use magswim::sim::{RunOptions, SimStatus, Simulator};
    let d = common::design(
        "designs/anguilliform.toml",
        &[
            "field.amplitude_mt=0.001",
            "field.bias_mt=[150.0, 0.0, 0.0]",
        ],
    );
    let run = |go_on: &str| {
        let sets = vec![format!("contact.continue_after_contact={go_on}")];
        let model = FullModel::load(Some(&common::repo("designs/x.toml")), &sets).unwrap();
        let opts = RunOptions {
            cycles: 3,
            ..Default::default()
        };
        model.simulate(&d, &opts).unwrap()
    };
    let (stop, go) = (run("false"), run("true"));
    assert_eq!(stop.status, SimStatus::SelfContact);
    assert_eq!(go.status, SimStatus::SelfContact);
    assert_eq!(go.status_at, stop.status_at, "the first contact");
    assert!(
        stop.steps < 300 && go.steps == 300,
        "{} {}",
        stop.steps,
        go.steps
    );
    assert!(
        go.metrics.min_clearance_over_h > -0.25,
        "{}",
        go.metrics.min_clearance_over_h
    );
}

/// The surrogate's barrier: the same ring through `simulate`, running on after contact. With
/// the barrier the centrelines stay within a quarter thickness of touching (seen 0.90 h; the
/// barrier acts between centreline nodes); without it they pass into each other (seen 0.015 h).
/// The centrelines are read off the frames (each segment's quad spans its centreline ± half its
/// width; segments four or more apart, as the contact pairs). The clearance the run reports is that of the mid-surfaces, and it is 0 here: the
/// ends roll 18° against each other, so their edges cross while the centrelines are held apart
/// (a barrier between centrelines cannot stop that; the status says self-contact).
#[test]
fn surrogate_ring_stops_at_one_thickness() {
    use magswim::rod::clearance::segment_distance;
    use magswim::sim::{RunOptions, Simulator};
    use nalgebra::Vector3;
    let d = common::design(
        "designs/anguilliform.toml",
        &[
            "field.amplitude_mt=0.001",
            "field.bias_mt=[150.0, 0.0, 0.0]",
        ],
    );
    let closest = |barrier: bool| {
        let model = common::surrogate(&[
            "contact.continue_after_contact=true",
            &format!("contact.barrier={barrier}"),
        ]);
        let opts = RunOptions {
            cycles: 3,
            record_frames: true,
            ..Default::default()
        };
        let out = model.simulate(&d, &opts).unwrap();
        assert_eq!(out.metrics.min_clearance_over_h, -1.0);
        let nearest = |points: &[[f64; 3]]| {
            let corner = |k: usize| Vector3::from(points[k]);
            let centreline: Vec<_> = (0..points.len() / 4)
                .map(|e| {
                    let k = 4 * e;
                    (
                        (corner(k) + corner(k + 3)) / 2.0,
                        (corner(k + 1) + corner(k + 2)) / 2.0,
                    )
                })
                .collect();
            let n = centreline.len();
            (0..n)
                .flat_map(|i| (i + 4..n).map(move |j| (i, j)))
                .map(|(i, j)| {
                    let ((a, b), (p, q)) = (centreline[i], centreline[j]);
                    segment_distance(&a, &b, &p, &q)
                })
                .fold(f64::INFINITY, f64::min)
        };
        let nearest = out
            .frames
            .iter()
            .map(|(_, f)| nearest(&f.points))
            .fold(f64::INFINITY, f64::min);
        nearest / d.thickness()
    };
    let (with, without) = (closest(true), closest(false));
    assert!((0.75..1.0).contains(&with), "with the barrier: {with} h");
    assert!(without < 0.5, "without: {without} h");
}

/// The surrogate's clearance is the gap between the film's pieces of thickness h, not the
/// distance of its centrelines: on the flat finger-shaped film (flaps 0.06 W apart, W = 5 mm,
/// h = 0.185 mm) it is the cuts' width, 0.3 mm = 1.62 h (to 1e-12; `min_clearance` is the gap
/// plus h), where the flaps' centrelines are 1.77 mm apart: edges side by side in one plane
/// touch only when they meet. An outer flap turned on edge (90° about its axis) and moved
/// sideways until its mid-surface stands half a cut from the central flap's edge: its face is
/// half a thickness nearer, so the gap is half the cut less h/2, 0.31 h.
#[test]
fn surrogate_clearance_is_the_gap_between_film_pieces() {
    use magswim::rod::{RodBody, RodState};
    let d = common::design("designs/finger-shaped.toml", &[]);
    let rod = common::surrogate(&[]);
    let body = RodBody::new(&d, &rod.settings);
    let mut q = RodState::reference(&body, nalgebra::Rotation3::identity());
    let gap = 0.06 * d.width();
    let h = d.thickness();
    let clearance = q.min_clearance(&body) - h;
    assert!(
        (clearance / gap - 1.0).abs() < 1e-12,
        "{clearance} vs the cut {gap}"
    );
    // The flap on the +y side on edge, its centreline moved by half its width and half the cut
    // towards the centre.
    let w_flap = body
        .segs
        .iter()
        .map(|s| s.width)
        .fold(f64::INFINITY, f64::min);
    let turn =
        nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    let shift = Vector3::new(0.0, -0.5 * (w_flap + gap), 0.0);
    let outer: Vec<usize> = (0..body.segs.len())
        .filter(|&e| {
            let s = &body.segs[e];
            s.width < d.width() && q.x[s.a].y > 0.5 * d.width() - w_flap
        })
        .collect();
    assert!(!outer.is_empty());
    for &e in &outer {
        q.r[e] = turn * q.r[e];
    }
    let moved: std::collections::BTreeSet<usize> = outer
        .iter()
        .flat_map(|&e| [body.segs[e].a, body.segs[e].b])
        .collect();
    for &n in &moved {
        q.x[n] += shift;
    }
    let clearance = q.min_clearance(&body) - h;
    let expected = 0.5 * (gap - h);
    assert!(
        (clearance / expected - 1.0).abs() < 1e-12 && clearance > 0.0,
        "{clearance} vs half the cut less h/2, {expected}"
    );
}
