//! Torsion of the full-order shell: a thin strip twisted about its axis.
//!
//! Kirchhoff plate theory: the twist w = τ x y stores D(1 − ν)τ² per unit area, and a strip of
//! width W and thickness h has the torsional stiffness G J = G W h³/3 (half of the torque from the
//! twisting moment D(1 − ν)τ, half from the Kelvin–Tait edge shear), G = E/(2(1 + ν)).
//!
//! Before `Bending::Fitted` (the default) and the offset-row lattice, the union-jack grid's
//! nodal interpolant of τxy folded only the diagonals, so each triangle's shape operator was
//! rank one and stored 2Dτ² instead of D(1 − ν)τ² (3.9× at ν = 0.49); both tests below failed
//! by that factor (tip twist 1.21°). The fitted element (Phaal & Calladine 1992) is exact for
//! every uniform curvature, and its free edges carry no normal moment, so a twist stays exact
//! up to the edge: measured energy ratio 1.000004 on all six meshes, tip twists 4.599° and
//! 4.731° against 4.677° and 4.795°.
mod common;
use magswim::design::Design;
use magswim::shell::assembly::ShellAssembly;
use magswim::shell::element::ShellMaterial;
use magswim::shell::mesh::{DEFAULT_ELEMENT_SIZE_OVER_L, mesh_design};
use magswim::sim::{Clamp, DeformRequest, Simulator};
use nalgebra::Vector3;

/// The strip of the torsion check: L = 5 mm, h = 0.185 mm, its last 20 % magnetized across the
/// width (along y), so that a field along z twists it about x.
fn twist_strip(width_mm: f64) -> Design {
    common::design(
        "tests/data/strip.toml",
        &[
            "geometry.length_mm=5.0",
            &format!("geometry.width_mm={width_mm}"),
            "geometry.thickness_mm=0.185",
            "magnetization.segments=[{length = 0.8}, {length = 0.2, direction = [0.0, 1.0, 0.0]}]",
        ],
    )
}

/// The load is right: on the flat strip a field B ẑ exerts the couple m × B about x, m = Σ V M̃ =
/// M (0.2 L W h) ŷ (within 1 %: the segment boundary at 0.8 L cuts through a column of triangles,
/// whose magnetization is averaged; seen +0.14 %).
#[test]
fn magnetic_couple_on_the_flat_strip_is_m_v_b() {
    let d = twist_strip(0.8666);
    let mesh = mesh_design(&d, 0.023 * d.length()).unwrap();
    let mut asm = ShellAssembly::new(&mesh).unwrap();
    let b = Vector3::new(0.0, 0.0, 1e-4);
    asm.assemble(&mesh, &ShellMaterial::of(&d), &mesh.nodes, &b);
    let couple: Vector3<f64> = mesh
        .nodes
        .iter()
        .zip(&asm.grad)
        .map(|(p, g)| p.cross(&-g))
        .sum();
    let m = mesh.total_moment();
    assert!((couple - m.cross(&b)).norm() < 1e-9 * m.norm() * b.norm());
    let nominal = d.remanent_magnetization() * 0.2 * d.length() * d.width() * d.thickness();
    assert!(
        (couple.x / (nominal * b.z) - 1.0).abs() < 0.01,
        "couple {couple:?} vs M V B {:e}",
        nominal * b.z
    );
}

/// Imposed uniform twist w = τ x y (x, y unchanged; tip section turned by 1e-4 rad): the shell's
/// energy (bending plus the negligible membrane part, 4e-6 of it) over D(1 − ν)τ² A, on the
/// strip, a strip half as wide, and a square plate, at the default and half the element size.
/// Within 1e-3 (the geometric nonlinearity is of order τ²L² = 1e-8). Seen 1.000004; the union jack
/// gave 3.93 (square cells) and 5.85 (the 2:1 cells of the narrow strip).
#[test]
fn uniform_twist_energy_matches_plate_theory() {
    for width_mm in [0.8666, 0.4333, 5.0] {
        for h_over_l in [
            DEFAULT_ELEMENT_SIZE_OVER_L,
            0.5 * DEFAULT_ELEMENT_SIZE_OVER_L,
        ] {
            let d = twist_strip(width_mm);
            let mesh = mesh_design(&d, h_over_l * d.length()).unwrap();
            let mat = ShellMaterial::of(&d);
            let tau = 1e-4 / d.length();
            let x: Vec<Vector3<f64>> = mesh
                .nodes
                .iter()
                .map(|p| p + Vector3::z() * (tau * p.x * p.y))
                .collect();
            let mut asm = ShellAssembly::new(&mesh).unwrap();
            asm.assemble(&mesh, &mat, &x, &Vector3::zeros());
            let plate =
                mat.bending_stiffness() * (1.0 - mat.poisson_ratio) * tau * tau * mesh.area();
            let ratio = asm.energy / plate;
            assert!(
                (ratio - 1.0).abs() < 1e-3,
                "W = {width_mm} mm, h_e = {h_over_l} L: energy / plate value = {ratio:.4}"
            );
        }
    }
}

/// `magswim deform --model full --field-mt 0.1 --angle 90` of the strip clamped at x = 0: the tip
/// twist (the angle atan2(Δz, Δy) of the chord between the tip's extreme-y nodes) against thin-
/// strip theory. The couple per length t = M W h B acts on the last 0.2 L, so the Saint-Venant
/// tip twist is φ = 0.18 t L²/(G J). The clamp also holds the section's warping (w = τ x y has
/// ∂w/∂x = τ y ≠ 0 at x = 0), which a plate resists over a length a = W √(E/(48 G)) (Vlasov's
/// warping constant of a thin rectangle, W³h³/144): φ ≈ (0.18 L² − 0.2 L a) t/(G J), 4.8 % and
/// 2.4 % below Saint-Venant for W = 0.8666 and 0.4333 mm (the rod surrogate, without warping,
/// gives 4.90°, the Saint-Venant value). Within 4 %: the discrete clamp (two rows of nodes) starts
/// the twist half an element inside, 0.56 h_e/L = 2.6 % at the default element size (a correct
/// element measured 1.7 % and 1.3 % low). The union jack gave 1.21° and 0.80°.
#[test]
fn clamped_strip_tip_twist_matches_thin_strip_theory() {
    let full = magswim::fsi::FullModel::load(Some(&common::repo("designs/x.toml")), &[]).unwrap();
    let field_mt = 0.1;
    for width_mm in [0.8666, 0.4333] {
        let d = twist_strip(width_mm);
        let out = full
            .deform(
                &d,
                &DeformRequest {
                    field_mt,
                    angle_deg: 90.0,
                    clamp: Clamp::S0,
                },
            )
            .unwrap();
        assert_eq!(out.status, "converged");
        // Tip nodes by their reference x (deformed position minus displacement).
        let s = &out.surface;
        let (_, disp) = s
            .point_vectors
            .iter()
            .find(|(name, _)| name == "displacement")
            .unwrap();
        let x_ref: Vec<f64> = s
            .points
            .iter()
            .zip(disp)
            .map(|(p, u)| p[0] - u[0])
            .collect();
        let x_tip = x_ref.iter().cloned().fold(f64::MIN, f64::max);
        let tip: Vec<&[f64; 3]> = s
            .points
            .iter()
            .zip(&x_ref)
            .filter(|(_, x)| (*x - x_tip).abs() < 1e-9 * d.length())
            .map(|(p, _)| p)
            .collect();
        assert!(tip.len() >= 5, "{} tip nodes", tip.len());
        let lo = tip.iter().min_by(|p, q| p[1].total_cmp(&q[1])).unwrap();
        let hi = tip.iter().max_by(|p, q| p[1].total_cmp(&q[1])).unwrap();
        let twist = (hi[2] - lo[2]).atan2(hi[1] - lo[1]);

        let (e, nu, l, w, h) = (
            d.youngs_modulus(),
            d.material.poisson_ratio,
            d.length(),
            d.width(),
            d.thickness(),
        );
        let g = e / (2.0 * (1.0 + nu));
        let gj = g * w * h.powi(3) / 3.0;
        let t = d.remanent_magnetization() * w * h * field_mt * 1e-3;
        let a = w * (e / (48.0 * g)).sqrt();
        let theory = (0.18 * l * l - 0.2 * l * a) * t / gj;
        assert!(
            (twist / theory - 1.0).abs() < 0.04,
            "W = {width_mm} mm: tip twist {:.3}° vs {:.3}° (Saint-Venant {:.3}°)",
            twist.to_degrees(),
            theory.to_degrees(),
            (0.18 * l * l * t / gj).to_degrees()
        );
    }
}

/// Twist of the tip section: among the surface points within 2 % of L of the furthest one
/// along x, the angle atan2(Δz, Δy) of the pair furthest apart in the y–z plane.
fn tip_twist(points: &[[f64; 3]], l: f64) -> f64 {
    let x_tip = points.iter().map(|p| p[0]).fold(f64::MIN, f64::max);
    let tip: Vec<&[f64; 3]> = points.iter().filter(|p| p[0] > x_tip - 0.02 * l).collect();
    let spread = |a: &[f64; 3], b: &[f64; 3]| (a[1] - b[1]).hypot(a[2] - b[2]);
    let (mut lo, mut hi) = (tip[0], tip[0]);
    for a in &tip {
        for b in &tip {
            if spread(a, b) > spread(lo, hi) {
                (lo, hi) = if a[1] < b[1] { (a, b) } else { (b, a) };
            }
        }
    }
    (hi[2] - lo[2]).atan2(hi[1] - lo[1])
}

/// The trapezoidal stiffening of a wide twisted strip (W = 2.5 mm = L/2, clamped, its tip
/// magnetized across the width, the field along the normal): its edges, helices about the axis,
/// stretch, which the shell's membrane sees and the surrogate's rod carries as the torque
/// E h W⁵ τ³/360 (models/surrogate.toml). At 2 and 5 mT the surrogate's tip twist is within 4 %
/// of the full model's (seen 43.08° against 42.06°, 58.89° against 59.46°); with the linear
/// twist G J τ alone it is more than 25 % above (56.68°, 74.64°). At 1 mT (29.1° on the shell)
/// the clamp's restraint of warping (10–15 % at W = L/2, see the test above) is the larger
/// effect, and neither surrogate models it.
#[test]
fn wide_strip_stiffens_in_twist_as_the_shell_does() {
    let full = magswim::fsi::FullModel::load(Some(&common::repo("designs/x.toml")), &[]).unwrap();
    let rod = common::surrogate(&[]);
    let linear = common::surrogate(&["trapezoidal_twist=false"]);
    let d = twist_strip(2.5);
    for field_mt in [2.0, 5.0] {
        let req = DeformRequest {
            field_mt,
            angle_deg: 90.0,
            clamp: Clamp::S0,
        };
        let twist = |model: &dyn Simulator| {
            let out = model.deform(&d, &req).unwrap();
            assert_eq!(out.status, "converged");
            tip_twist(&out.surface.points, d.length()).to_degrees()
        };
        let (shell, trapezoidal, plain) = (twist(&full), twist(&rod), twist(&linear));
        assert!(
            (trapezoidal / shell - 1.0).abs() < 0.04 && plain / shell > 1.25,
            "{field_mt} mT: shell {shell:.2}°, surrogate {trapezoidal:.2}°, linear twist {plain:.2}°"
        );
    }
}
