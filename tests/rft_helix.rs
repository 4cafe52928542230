//! A rigid helix turning about its axis reproduces the RFT propulsion matrix
//! A11 = (ζ∥cos²θ + ζ⊥sin²θ) L/cosθ, A12 = (ζ⊥ − ζ∥) R L sinθ, A22 = (ζ∥sin²θ + ζ⊥cos²θ) R² L/cosθ
//! (Lauga & Powers 2009, eq. 14 ff.), here for the discrete helix: chords of pitch angle θ_c whose
//! midpoints lie on radius R_c, exact to round-off because the midpoint rule is exact for
//! equally spaced chords over whole turns.
use magswim::design::Part;
use magswim::rod::RodState;
use magswim::rod::body::{RodBody, SegmentData};
use magswim::rod::drag::{DragCoefficients, rigid_resistance};
use nalgebra::{Rotation3, Vector3};

const ZPAR: f64 = 1.3;
const ZPERP: f64 = 2.1;

/// A helix about x of radius `r`, continuum pitch angle `theta`, `turns` turns, `n` chords a turn.
fn helix(r: f64, theta: f64, turns: usize, n: usize, handed: f64) -> (RodBody, RodState) {
    let c = r / theta.tan();
    let dphi = 2.0 * std::f64::consts::PI / n as f64;
    let p = |k: usize| {
        let phi = k as f64 * dphi;
        Vector3::new(c * phi, r * phi.cos(), handed * r * phi.sin())
    };
    let nodes: Vec<Vector3<f64>> = (0..=turns * n).map(p).collect();
    let drag = DragCoefficients {
        parallel: ZPAR,
        edgewise: ZPERP,
        broadside: ZPERP,
        twist: 0.0,
        chiral: 0.0,
    };
    let mut segs = Vec::new();
    let mut frames = Vec::new();
    for k in 0..turns * n {
        let e = nodes[k + 1] - nodes[k];
        let t = e.normalize();
        let y = t.cross(&Vector3::x()).normalize();
        let z = t.cross(&y);
        frames.push(Rotation3::from_basis_unchecked(&[t, y, z]));
        segs.push(SegmentData {
            a: k,
            b: k + 1,
            l0: e.norm(),
            width: 1e-3,
            moment: Vector3::zeros(),
            stretch: Vector3::new(1.0, 1.0, 1.0),
            bend: Vector3::new(1.0, 1.0, 1.0),
            trapezoidal: 0.0,
            drag,
            part: Part::Base,
            s_range: (0.0, 1.0),
        });
    }
    let body = RodBody {
        nodes: nodes.clone(),
        segs,
        bends: Vec::new(),
        joints: Vec::new(),
        contact_pairs: Vec::new(),
        ends: (Vec::new(), Vec::new()),
        thickness: 1e-4,
        length: nodes.last().unwrap().x,
        resolution: f64::INFINITY,
    };
    (
        body,
        RodState {
            x: nodes,
            r: frames,
        },
    )
}

#[test]
fn rigid_helix_reproduces_rft_propulsion_matrix() {
    let (r, theta, turns, n) = (0.4, 0.6, 3, 17);
    for handed in [1.0, -1.0] {
        let (body, q) = helix(r, theta, turns, n, handed);
        let res = rigid_resistance(&body, &q, &Vector3::zeros());
        // Chord geometry of the discrete helix.
        let dphi = 2.0 * std::f64::consts::PI / n as f64;
        let c = r / theta.tan();
        let chord_t = 2.0 * r * (0.5 * dphi).sin();
        let chord_a = c * dphi;
        let th = chord_t.atan2(chord_a);
        let rc = r * (0.5 * dphi).cos();
        let lambda = (turns * n) as f64 * chord_t.hypot(chord_a);
        let l_axial = lambda * th.cos();
        let a11 = (ZPAR * th.cos().powi(2) + ZPERP * th.sin().powi(2)) * l_axial / th.cos();
        let a12 = (ZPERP - ZPAR) * rc * l_axial * th.sin();
        let a22 =
            (ZPAR * th.sin().powi(2) + ZPERP * th.cos().powi(2)) * rc * rc * l_axial / th.cos();
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(
            rel(res[(0, 0)], a11) < 1e-12,
            "A11 {} vs {a11}",
            res[(0, 0)]
        );
        assert!(
            rel(res[(3, 3)], a22) < 1e-12,
            "A22 {} vs {a22}",
            res[(3, 3)]
        );
        // (F, T) = −R (U, Ω): a right-handed helix turned right-handedly is pushed towards −x.
        assert!(
            rel(res[(0, 3)], -handed * a12) < 1e-12,
            "A12 {} vs {}",
            res[(0, 3)],
            -handed * a12
        );
        assert!(rel(res[(3, 0)], res[(0, 3)]) < 1e-12, "reciprocal symmetry");
        // Force-free swimming speed along the axis at a given rotation rate (axial problem):
        // U = −A12 Ω / A11.
        let omega = 2.0 * std::f64::consts::PI * 5.0;
        let u = -res[(0, 3)] * omega / res[(0, 0)];
        assert!(rel(u, handed * a12 * omega / a11) < 1e-12);
    }
}

/// A stiff helix carrying a transverse moment, driven by a strong field rotating about its axis,
/// turns with the field and swims at the speed that follows from its 6×6 resistance matrix:
/// Ω_x = 2πf (synchronous), F = 0, and no lateral torque (m and B both turn in the y–z plane, so
/// m × B is axial), solved for (U, Ω_y, Ω_z) and averaged over the turning orientation; within
/// 1 %. (The axial formula −A12 Ω/A11 alone, which ignores the wobble Ω_y, Ω_z that a finite helix
/// needs to stay torque-free, is 3 % off here.)
#[test]
fn magnetically_turned_rigid_helix_swims_at_the_force_free_speed_and_reverses_exactly() {
    use magswim::design::{FieldKind, FieldSpec};
    use magswim::rod::body::Bend;
    use magswim::rod::stepper::Stepper;
    let (r, theta, turns, n) = (0.4e-3, 0.6, 3, 17);
    let (mut body, q) = helix(r, theta, turns, n, 1.0);
    // Stiff, nearly inextensible, stress-free in the helical shape; a lab-frame moment along y.
    for (e, s) in body.segs.iter_mut().enumerate() {
        s.stretch = Vector3::new(1e3, 1e3, 1e3);
        s.bend = Vector3::new(1e-3, 1e-3, 1e-3);
        s.drag.twist = 1e-3 * ZPERP * 1e-6;
        s.moment = q.r[e].transpose() * Vector3::y() * 1e-6;
    }
    for e in 1..body.segs.len() {
        let psi0 = magswim::numerics::so3::log(&(q.r[e - 1].transpose() * q.r[e]));
        body.bends.push(Bend {
            a: e - 1,
            b: e,
            l: body.segs[e].l0,
            stiff: Vector3::new(1e-3, 1e-3, 1e-3),
            psi0,
            trapezoidal: 0.0,
        });
    }
    let field = FieldSpec {
        kind: FieldKind::Rotating,
        amplitude_mt: 100.0,
        frequency_hz: 1.0,
        axis: [1.0, 0.0, 0.0],
        sense: Some(1),
        start_direction: None,
        swing_direction: None,
        half_angle_deg: None,
        bias_mt: None,
        phase_deg: None,
    };
    let omega = 2.0 * std::f64::consts::PI;
    let orientations = 36;
    let predicted = (0..orientations)
        .map(|k| {
            let rot = Rotation3::from_axis_angle(
                &Vector3::x_axis(),
                2.0 * std::f64::consts::PI * k as f64 / orientations as f64,
            );
            let qk = RodState {
                x: q.x.iter().map(|x| rot * x).collect(),
                r: q.r.iter().map(|r| rot * r).collect(),
            };
            let res = rigid_resistance(&body, &qk, &qk.centroid(&body));
            // Unknowns (U_x, U_y, U_z, Ω_y, Ω_z); equations F = 0, T_y = T_z = 0.
            let free = [0, 1, 2, 4, 5];
            let a = nalgebra::Matrix5::from_fn(|i, j| res[(free[i], free[j])]);
            let rhs = nalgebra::Vector5::from_fn(|i, _| -res[(free[i], 3)] * omega);
            a.lu().solve(&rhs).expect("invertible drag")[0]
        })
        .sum::<f64>()
        / orientations as f64;
    // Speed over the third period (1 s) under `f`.
    let swim = |f: &FieldSpec| {
        let mut st = Stepper::new(&body, q.clone(), 1e-10, 30).unwrap();
        let steps = 200;
        let dt = 1.0 / steps as f64;
        let mut x_start = 0.0;
        for k in 1..=3 * steps {
            let t = k as f64 * dt;
            st.step(dt, &f.value(t), true, None)
                .expect("step converges");
            if k == 2 * steps {
                x_start = st.state.centroid(&body).x;
            }
        }
        st.state.centroid(&body).x - x_start
    };
    let u = swim(&field);
    assert!(
        (u / predicted - 1.0).abs() < 0.01,
        "swims at {u:.4e} m/s, force-free speed {predicted:.4e}"
    );
    // The reversed rotation sense is the time-reversed drive (B(−t), up to a half-period shift),
    // so the synchronously turning rigid helix swims back at exactly the same speed.
    let back = swim(&field.reversed());
    assert!(
        (back / u + 1.0).abs() < 1e-3,
        "reversed: {back:.6e} against {u:.6e}"
    );
}
