//! Rigid resistance of the full model against the exact resistance of thin disks: the film
//! hydrodynamics (edge-enriched collocation, the default) on flat elliptic disks of three aspect
//! ratios in all six modes (src/reference/ellipsoid.rs), and the nodal regularized Stokeslets
//! (ε = h/2) on the circular disk (Oberbeck, Kim & Karrila 1991: broadside 16μaU, edgewise
//! 32μaU/3, rotation about a diameter 32μa³Ω/3).
mod common;
use magswim::reference::ellipsoid::ellipsoid_resistance;
use magswim::sim::Simulator;
use magswim::stokes::Stokeslets;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// The six resistances of flat elliptic disks (b/a = 1, 0.5, 0.25) on the film hydrodynamics,
/// relative to the exact ones: within 2 % at the default element size (measured: at most
/// 0.34 %) and within 1.5 % at twice it (measured: at most 1.15 %, the spin of the b/a = 0.25 disk
/// on 81 nodes); at half of it (b/a = 0.5) within 0.1 % (measured: at most 0.05 %).
#[test]
fn flat_ellipse_resistances_on_the_film_hydrodynamics() {
    for ratio in [1.0, 0.5, 0.25] {
        let d = common::design(
            "designs/carangiform.toml",
            &[
                "geometry.outline=\"ellipse\"",
                &format!("geometry.width_mm={}", 5.0 * ratio),
            ],
        );
        let exact = ellipsoid_resistance([0.5 * d.length(), 0.5 * d.width(), 0.0], d.viscosity());
        let errors = |size: f64| -> Vec<f64> {
            let full = magswim::fsi::FullModel::load(
                Some(&common::repo("designs/x.toml")),
                &[format!("element_size_over_l={size}")],
            )
            .unwrap();
            let r = full.resistance(&d).unwrap();
            (0..6).map(|k| r[(k, k)] / exact[(k, k)] - 1.0).collect()
        };
        let (coarse, default) = (errors(0.092), errors(0.046));
        for k in 0..6 {
            assert!(default[k].abs() < 0.02, "b/a {ratio} mode {k}: {default:?}");
            assert!(coarse[k].abs() < 0.015, "b/a {ratio} mode {k}: {coarse:?}");
        }
        if ratio == 0.5 {
            let fine = errors(0.023);
            assert!(fine.iter().all(|e| e.abs() < 1e-3), "{fine:?}");
        }
    }
}

#[test]
fn disk_resistance_converges_to_oberbeck() {
    let d = common::design(
        "designs/carangiform.toml",
        &["geometry.outline=\"ellipse\""],
    );
    let (mu, a) = (d.viscosity(), 0.5 * d.length());
    let errors = |size: f64| {
        let full = magswim::fsi::FullModel::load(
            Some(&common::repo("designs/x.toml")),
            &[
                format!("element_size_over_l={size}"),
                "hydrodynamics=\"nodal\"".into(),
            ],
        )
        .unwrap();
        let r = full.resistance(&d).unwrap();
        [
            r[(2, 2)] / (16.0 * mu * a) - 1.0,
            r[(0, 0)] / (32.0 * mu * a / 3.0) - 1.0,
            r[(3, 3)] / (32.0 * mu * a.powi(3) / 3.0) - 1.0,
        ]
    };
    let (coarse, fine) = (errors(0.046), errors(0.023));
    // Measured: broadside +0.1 % → −0.2 %, edgewise +4.9 % → +2.6 %, diameter +1.9 % → +0.3 %.
    for (k, tol) in [(0, 0.01), (1, 0.035), (2, 0.01)] {
        assert!(
            fine[k].abs() < tol,
            "component {k}: {:.4} at ds = 0.023 L",
            fine[k]
        );
    }
    assert!(
        fine[1].abs() < coarse[1].abs() && fine[2].abs() < coarse[2].abs(),
        "{coarse:?} → {fine:?}"
    );
}

/// Spiral (Fibonacci) points on a sphere of radius `a` centred at `c`.
fn sphere(n: usize, a: f64, c: Vector3<f64>) -> Vec<Vector3<f64>> {
    let golden = PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - (2 * k + 1) as f64 / n as f64;
            let rho = (1.0 - z * z).sqrt();
            let phi = golden * k as f64;
            c + a * Vector3::new(rho * phi.cos(), rho * phi.sin(), z)
        })
        .collect()
}

/// Brenner (1961) drag factor of a sphere moving towards a plane wall, centre at distance d:
/// λ = 4/3 sinh α Σ n(n+1)/((2n−1)(2n+3)) [(2 sinh(2n+1)α + (2n+1) sinh 2α) /
/// (4 sinh²(n+½)α − (2n+1)² sinh²α) − 1], cosh α = d/a.
fn brenner(d_over_a: f64) -> f64 {
    let al = d_over_a.acosh();
    let sum: f64 = (1..60)
        .map(|n| {
            let n = n as f64;
            let k = 2.0 * n + 1.0;
            n * (n + 1.0) / ((2.0 * n - 1.0) * (2.0 * n + 3.0))
                * ((2.0 * (k * al).sinh() + k * (2.0 * al).sinh())
                    / (4.0 * ((n + 0.5) * al).sinh().powi(2) - (k * al.sinh()).powi(2))
                    - 1.0)
        })
        .sum();
    4.0 / 3.0 * al.sinh() * sum
}

/// Faxén's drag factor for motion parallel to the wall, x = a/d (Happel & Brenner 1965, 7-4.28).
fn faxen(x: f64) -> f64 {
    1.0 / (1.0 - 9.0 / 16.0 * x + x.powi(3) / 8.0 - 45.0 / 256.0 * x.powi(4) - x.powi(5) / 16.0)
}

/// A sphere near a no-slip wall (regularized Blake images): drag over the free-space drag of the
/// same discrete sphere against Brenner (towards the wall) and Faxén (along it), at d = 2a and
/// 3a, within 1.5 %. Seen at N = 1000: see the assertion messages.
#[test]
fn sphere_near_a_wall_matches_brenner_and_faxen() {
    let (a, mu) = (1.0e-3, 2.0);
    let x = sphere(1000, a, Vector3::zeros());
    let h = mean_spacing(&x);
    let free = Stokeslets::free(0.5 * h, mu)
        .rigid_resistance(&x, &Vector3::zeros())
        .unwrap();
    assert!(
        (brenner(1.5430806348152437) - 3.0361).abs() < 1e-3,
        "Brenner series at α = 1"
    );
    for d in [2.0, 3.0] {
        let fluid = Stokeslets {
            wall_z: Some(-d * a),
            ..Stokeslets::free(0.5 * h, mu)
        };
        let r = fluid.rigid_resistance(&x, &Vector3::zeros()).unwrap();
        let normal = r[(2, 2)] / free[(2, 2)];
        let parallel = r[(0, 0)] / free[(0, 0)];
        let (bn, fx) = (brenner(d), faxen(1.0 / d));
        eprintln!(
            "d = {d}a: normal {normal:.4} (Brenner {bn:.4}), parallel {parallel:.4} (Faxén {fx:.4})"
        );
        assert!(
            (normal / bn - 1.0).abs() < 0.015,
            "d = {d}a: normal {normal:.4} vs Brenner {bn:.4}"
        );
        assert!(
            (parallel / fx - 1.0).abs() < 0.015,
            "d = {d}a: parallel {parallel:.4} vs Faxén {fx:.4}"
        );
    }
}

fn mean_spacing(x: &[Vector3<f64>]) -> f64 {
    x.iter()
        .enumerate()
        .map(|(i, p)| {
            x.iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, q)| (p - q).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .sum::<f64>()
        / x.len() as f64
}

/// The flow-rate integral of `magswim flow` (Stokeslets::flux_through_square) on the flow of a
/// rigid square plate translating broadside: far away the plate is a Stokeslet of its drag F,
/// whose flux through a square of half-side R in the plane through it is F R ln(1 + √2)/(πμ).
/// Between R = 4L and 8L the computed flux grows by that law within 1 % (the next multipole is
/// O((L/R)²) smaller).
#[test]
fn flux_of_a_translating_plate_matches_its_far_field() {
    use faer::linalg::solvers::Solve;
    let d = common::design("designs/carangiform.toml", &[]);
    let mesh = magswim::shell::mesh::mesh_design(&d, 0.1 * d.length()).unwrap();
    let (mu, l) = (d.viscosity(), d.length());
    let fluid = Stokeslets::free(0.5 * mesh.mean_spacing(), mu);
    let x = &mesh.nodes;
    let u = 1e-3;
    let rhs = faer::Mat::from_fn(3 * x.len(), 1, |i, _| if i % 3 == 2 { u } else { 0.0 });
    let sol = fluid.mobility_matrix(x).partial_piv_lu().solve(rhs);
    let f: Vec<Vector3<f64>> = (0..x.len())
        .map(|k| Vector3::new(sol[(3 * k, 0)], sol[(3 * k + 1, 0)], sol[(3 * k + 2, 0)]))
        .collect();
    let drag: f64 = f.iter().map(|v| v.z).sum();
    let c = x.iter().sum::<Vector3<f64>>() / x.len() as f64;
    let q = |r: f64| fluid.flux_through_square(x, &f, &c, 2, r, 160);
    let (r1, r2) = (4.0 * l, 8.0 * l);
    let computed = q(r2) - q(r1);
    let far = drag * (r2 - r1) * (1.0 + 2f64.sqrt()).ln() / (PI * mu);
    eprintln!("flux growth {computed:.6e} against the far field {far:.6e}");
    assert!((computed / far - 1.0).abs() < 0.01, "{computed} vs {far}");
}
