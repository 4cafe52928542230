//! The full-order solid: invariance, linear plate bending, large deflection and the
//! hard-magnetic cantilever.
mod common;
use magswim::design::Design;
use magswim::reference::elastica::magnetic_elastica;
use magswim::shell::assembly::ShellAssembly;
use magswim::shell::element::ShellMaterial;
use magswim::shell::mesh::{ShellMesh, mesh_design};
use magswim::shell::statics::solve_static;
use magswim::sim::{Clamp, DeformRequest, Simulator};
use nalgebra::{Rotation3, Vector3};

fn material(d: &Design) -> ShellMaterial {
    ShellMaterial {
        youngs_modulus: d.youngs_modulus(),
        poisson_ratio: d.material.poisson_ratio,
        thickness: d.thickness(),
    }
}

/// Distinct reference x of the mesh nodes, ascending.
fn columns(mesh: &ShellMesh) -> Vec<f64> {
    let mut c: Vec<f64> = mesh.nodes.iter().map(|p| p.x).collect();
    c.sort_by(f64::total_cmp);
    c.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    c
}

#[test]
fn rigid_motions_give_zero_force_and_unchanged_energy() {
    let rot = Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(Vector3::new(1.0, -2.0, 0.5)),
        1.0,
    );
    for (file, sets) in [
        ("designs/carangiform.toml", vec![]),
        ("designs/finger-shaped.toml", vec![]),
        ("designs/anguilliform.toml", vec![]),
        (
            "designs/carangiform.toml",
            vec!["geometry.outline=\"ellipse\""],
        ),
    ] {
        let d = common::design(file, &sets);
        let mesh = mesh_design(&d, 0.046 * d.length()).unwrap();
        let mat = material(&d);
        let mut asm = ShellAssembly::new(&mesh).unwrap();
        let moved: Vec<Vector3<f64>> = mesh
            .nodes
            .iter()
            .map(|p| rot * p + Vector3::new(1e-3, -2e-3, 3e-3))
            .collect();
        asm.assemble(&mesh, &mat, &moved, &Vector3::zeros());
        let scale = mat.bending_stiffness() * mesh.area() / d.length().powi(3);
        assert!(
            asm.energy.abs() < 1e-12 * scale * d.length(),
            "{file}: energy {}",
            asm.energy
        );
        assert!(
            asm.residual() < 1e-9 * scale,
            "{file}: force {} vs scale {scale}",
            asm.residual()
        );
    }
}

/// A uniformly magnetized free body: no net force in any field, no torque in an aligned field,
/// and the torque m × B with m = Σ V M̃ in a perpendicular one (1e-12 relative).
#[test]
fn uniform_magnetization_torque() {
    let d = common::design("tests/data/strip.toml", &[]);
    let mesh = mesh_design(&d, 0.25e-3).unwrap();
    let mat = material(&d);
    let mut asm = ShellAssembly::new(&mesh).unwrap();
    let m = mesh.total_moment();
    for b in [Vector3::new(0.02, 0.0, 0.0), Vector3::new(0.0, 0.0, 0.02)] {
        asm.assemble(&mesh, &mat, &mesh.nodes, &b);
        let force: Vector3<f64> = asm.grad.iter().map(|g| -g).sum();
        let torque: Vector3<f64> = mesh
            .nodes
            .iter()
            .zip(&asm.grad)
            .map(|(x, g)| x.cross(&-g))
            .sum();
        let expect = m.cross(&b);
        let scale = m.norm() * b.norm();
        assert!(
            force.norm() < 1e-12 * scale / d.length(),
            "net force {force}"
        );
        assert!(
            (torque - expect).norm() < 1e-12 * scale,
            "torque {torque} vs {expect}"
        );
    }
}

/// Linear plate bending (ν = 0, so D W = E I): a cantilever strip under a small end load P has
/// tip deflection P L³ / (3 E I). The clamp holds every triangle that touches the end
/// ([`ShellMesh::clamped`]), and the mesh is stretched so that the held column straddles the
/// clamp. On the offset-row lattice the held region's far side zigzags (one column on even
/// rows, half a column on odd rows), so its discrete root is not exactly the column's middle:
/// the error is first order with a small constant (measured −0.72 %, −0.38 %, −0.19 %, about
/// 0.05 h_x of root; asserted within 3 % at the finest and order ≥ 0.8).
#[test]
fn cantilever_plate_strip_converges_to_beam_theory() {
    let d = common::design("tests/data/strip.toml", &["material.poisson_ratio=0.0"]);
    let mat = material(&d);
    let (l, w) = (d.length(), d.width());
    let ei = d.youngs_modulus() * w * d.thickness().powi(3) / 12.0;
    let p = 1e-4 * 3.0 * ei / (l * l); // tip deflection 1e-4 L
    let mut errors = Vec::new();
    for he in [0.5e-3, 0.25e-3, 0.125e-3] {
        let (mesh, held) = mesh_design(&d, he).unwrap().clamped(&d, 0.0);
        let mut asm = ShellAssembly::new(&mesh).unwrap();
        asm.fixed = held;
        let tip: Vec<usize> = (0..mesh.nodes.len())
            .filter(|&i| (mesh.nodes[i].x - l).abs() < 1e-12)
            .collect();
        // Consistent line load: trapezoid weights along the tip edge.
        let ys: Vec<f64> = tip.iter().map(|&i| mesh.nodes[i].y).collect();
        let (ymin, ymax) = (
            ys.iter().cloned().fold(f64::INFINITY, f64::min),
            ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        );
        let n_edges = (tip.len() - 1) as f64;
        for &i in &tip {
            let end =
                (mesh.nodes[i].y - ymin).abs() < 1e-12 || (mesh.nodes[i].y - ymax).abs() < 1e-12;
            asm.loads[i] = Vector3::z() * (p / n_edges * if end { 0.5 } else { 1.0 });
        }
        let eq = solve_static(
            &mesh,
            &mat,
            &mut asm,
            mesh.nodes.clone(),
            &Vector3::zeros(),
            l,
            1e-10,
            200,
        )
        .unwrap();
        assert!(eq.converged);
        let delta = tip.iter().map(|&i| eq.x[i].z).sum::<f64>() / tip.len() as f64;
        let beam = p * l.powi(3) / (3.0 * ei);
        errors.push(delta / beam - 1.0);
    }
    let orders: Vec<f64> = errors
        .windows(2)
        .map(|e| (e[0] / e[1]).abs().log2())
        .collect();
    assert!(
        errors[2].abs() < 0.03,
        "errors {errors:?}, orders {orders:?}"
    );
    assert!(
        orders.iter().all(|&o| o >= 0.8),
        "errors {errors:?}, orders {orders:?}"
    );
}

/// Large deflection: with both ends held on a circular arc of curvature κ = θ/L (a pure end
/// moment, in displacement control), the strip stays on the arc and stores the bending energy
/// ½ D W κ² (L − h_e): the element has no fold across a boundary edge, so the end columns of
/// triangles miss the fold across the ends, half a column's curvature at each end; within 0.5 %
/// (energy) and 2 % of h_e (shape), for θ up to a full circle.
#[test]
fn pure_moment_rolls_a_circular_arc() {
    let d = common::design("tests/data/strip.toml", &["material.poisson_ratio=0.0"]);
    let mat = material(&d);
    let (l, w) = (d.length(), d.width());
    let he = 0.25e-3;
    let mesh = mesh_design(&d, he).unwrap();
    let cols = columns(&mesh);
    let n = cols.len();
    for theta in [
        0.5 * std::f64::consts::PI,
        std::f64::consts::PI,
        2.0 * std::f64::consts::PI,
    ] {
        let r = l / theta;
        let arc =
            |p: &Vector3<f64>| Vector3::new(r * (p.x / r).sin(), p.y, r * (1.0 - (p.x / r).cos()));
        let mut asm = ShellAssembly::new(&mesh).unwrap();
        let mut x = mesh.nodes.clone();
        for (i, p) in mesh.nodes.iter().enumerate() {
            if p.x <= cols[1] + 1e-12 || p.x >= cols[n - 2] - 1e-12 {
                asm.fixed[i] = true;
                x[i] = arc(p);
            } else {
                // Start off the arc (a bump of 0.2 h_e along the normal), so the solver has to
                // find it.
                let bump = 0.2 * he * (std::f64::consts::PI * p.x / l).sin();
                let a = arc(p);
                let normal = Vector3::new(-(p.x / r).sin(), 0.0, (p.x / r).cos());
                x[i] = a + normal * bump;
            }
        }
        let eq = solve_static(&mesh, &mat, &mut asm, x, &Vector3::zeros(), l, 1e-10, 400).unwrap();
        assert!(eq.converged, "θ = {theta}");
        let off = mesh
            .nodes
            .iter()
            .zip(&eq.x)
            .map(|(p, q)| (q - arc(p)).norm())
            .fold(0.0, f64::max);
        assert!(off < 0.02 * he, "θ = {theta}: off the arc by {off:.3e} m");
        asm.assemble(&mesh, &mat, &eq.x, &Vector3::zeros());
        let expect =
            0.5 * mat.bending_stiffness() * w * (theta / l).powi(2) * (l - (cols[1] - cols[0]));
        assert!(
            (asm.energy / expect - 1.0).abs() < 0.005,
            "θ = {theta}: energy {} vs {expect}",
            asm.energy
        );
    }
}

/// The hard-magnetic cantilever on the shell against the elastica and the rod (ν = 0, so the
/// plate's D W equals the rod's E I; with ν ≠ 0 a strip in cylindrical bending is stiffer by
/// 1/(1 − ν²)), at φ = 45°, 90°, 135° and q = 0.5 to 10. At the default element size the tip
/// is within 1 % of the elastica (seen 0.25–0.78 % low). Between 0.023 L and 0.0115 L the
/// error falls at least 2.8× (seen 3.1–3.3×: order 1.6–1.7, the second-order element error and
/// the clamp's small first-order root error of tests/shell.rs's plate strip). The default mesh
/// (4 rows across) happens to be closer than 0.023 L (6 rows). The rod (48 segments) agrees
/// within 2e-2 L.
#[test]
fn magnetic_cantilever_matches_elastica_and_rod() {
    let d = common::design("tests/data/strip.toml", &["material.poisson_ratio=0.0"]);
    let full = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        magswim::fsi::FullModel::load(Some(&common::repo("designs/x.toml")), &sets).unwrap()
    };
    let (default, fine, finer) = (
        full(&[]),
        full(&["element_size_over_l=0.023"]),
        full(&["element_size_over_l=0.0115"]),
    );
    let rod = common::surrogate(&["segments_per_length=48"]);
    let (e, h, l, m) = (
        d.youngs_modulus(),
        d.thickness(),
        d.length(),
        d.magnetization_magnitude(),
    );
    for phi in [45.0_f64, 90.0, 135.0] {
        for q in [0.5, 1.0, 2.0, 5.0, 10.0] {
            let field_mt = q * e * h * h / (12.0 * m * l * l) * 1e3;
            let req = DeformRequest {
                field_mt,
                angle_deg: phi,
                clamp: Clamp::S0,
            };
            let shell = default.deform(&d, &req).unwrap();
            let exact = magnetic_elastica(q, phi.to_radians()).unwrap().y_over_l;
            assert_eq!(shell.status, "converged");
            let error = shell.tip_z_over_l / exact - 1.0;
            assert!(
                error.abs() < 1e-2,
                "φ = {phi}, q = {q}: shell {} vs elastica {exact}",
                shell.tip_z_over_l
            );
            if phi == 90.0 {
                let [e1, e2] =
                    [&fine, &finer].map(|m| m.deform(&d, &req).unwrap().tip_z_over_l / exact - 1.0);
                assert!(
                    e2.abs() * 2.8 < e1.abs(),
                    "q = {q}: errors {e1:.2e} (0.023 L), {e2:.2e} (0.0115 L)"
                );
                let rod = rod.deform(&d, &req).unwrap();
                assert!(
                    (shell.tip_z_over_l - rod.tip_z_over_l).abs() < 0.02,
                    "q = {q}: shell {} vs rod {}",
                    shell.tip_z_over_l,
                    rod.tip_z_over_l
                );
            }
        }
    }
}

/// A free-free film (no clamp): the one-turn harmonic profile in a field along z carries no net
/// moment, so the film bends into equilibrium without turning; the solver copes with the six
/// rigid modes (a singular Hessian) and ends with zero net force and couple (1e-6 of the bending
/// force scale).
#[test]
fn free_free_harmonic_film_bends_in_place() {
    let d = common::design("designs/anguilliform.toml", &[]);
    let mat = material(&d);
    let mesh = mesh_design(&d, 0.046 * d.length()).unwrap();
    let mut asm = ShellAssembly::new(&mesh).unwrap();
    let b = Vector3::new(0.0, 0.0, 0.01);
    let eq = solve_static(
        &mesh,
        &mat,
        &mut asm,
        mesh.nodes.clone(),
        &b,
        d.length(),
        1e-9,
        400,
    )
    .unwrap();
    assert!(eq.converged);
    asm.assemble(&mesh, &mat, &eq.x, &b);
    let force: Vector3<f64> = asm.grad.iter().sum();
    let couple: Vector3<f64> = eq.x.iter().zip(&asm.grad).map(|(x, g)| x.cross(g)).sum();
    let scale = mat.bending_stiffness() * mesh.area() / d.length().powi(3);
    assert!(force.norm() < 1e-6 * scale && couple.norm() < 1e-6 * scale * d.length());
    let bent = eq.x.iter().map(|p| p.z.abs()).fold(0.0, f64::max);
    assert!(
        bent > 0.01 * d.length(),
        "the field must bend the film: max |z| = {bent}"
    );
}

/// Poisson's ratio: the plate stiffness D = E h³/(12(1 − ν²)) makes a clamped strip stiffer than
/// the beam E I by at most 1/(1 − ν²) (cylindrical bending) and at least 1 (free anticlastic
/// bending). At ν = 0.49 the shell's tip deflection relative to ν = 0 must lie between those
/// limits (measured: 0.913, i.e. 1.095× stiffer), at q = 1, φ = 90°.
#[test]
fn poisson_ratio_stiffens_between_beam_and_plate_limits() {
    let full = magswim::fsi::FullModel::load(
        Some(&common::repo("designs/x.toml")),
        &["element_size_over_l=0.025".to_string()],
    )
    .unwrap();
    let tip = |nu: f64| {
        let d = common::design(
            "tests/data/strip.toml",
            &[&format!("material.poisson_ratio={nu}")],
        );
        let (e, h, l, m) = (
            d.youngs_modulus(),
            d.thickness(),
            d.length(),
            d.magnetization_magnitude(),
        );
        let field_mt = e * h * h / (12.0 * m * l * l) * 1e3; // q = 1 (with E, not D)
        full.deform(
            &d,
            &DeformRequest {
                field_mt,
                angle_deg: 90.0,
                clamp: Clamp::S0,
            },
        )
        .unwrap()
        .tip_z_over_l
    };
    let ratio = tip(0.49) / tip(0.0);
    let plate = 1.0 - 0.49f64.powi(2);
    assert!(
        ratio < 1.0 && ratio > plate,
        "deflection ratio {ratio}, limits ({plate}, 1)"
    );
}
