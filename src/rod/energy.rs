//! # Conservative terms of the rod: elasticity, joints and hard-magnetic loading
//!
//! Each term returns its energy, its gradient blocks and (left-trivialized) Hessian blocks with
//! respect to node positions and segment rotations, rotations perturbed as R ← exp(δφ^) R.
//!
//! - stretch–shear (Cosserat strain γ = Rᵀ e / l0 − e_x, penalty shear for the Kirchhoff limit):
//!   U = ½ l0 Σ S_k γ_k²;
//! - bend–twist (discrete Darboux vector ψ = log(R_aᵀ R_b), Voronoi length l):
//!   U = ½ (ψ − ψ0)ᵀ diag(G J, E I_y, E I_z) (ψ − ψ0) / l, with the exact (left-trivialized)
//!   Hessian including the derivative of J_r⁻¹; plus the trapezoidal twist term l c τ⁴/4,
//!   τ = (ψ − ψ0)_x / l, whose torque c τ³ (c = E h W⁵/360) comes from the stretched edges of
//!   a twisted film (zero axial force: the centreline shortens by τ² W²/24);
//! - hard magnetic (−∫ (F M̃)·B dV with F M̃ = M̃_x x′ + M̃_y d_y + M̃_z d_z):
//!   U = −B·(R m_⊥ + m_x e / l0) for a segment moment m = V M̃ (a uniform field exerts no net force,
//!   only the couple m × B, which rotates with the material);
//! - joint: U = ½ k |x_c − x_p − R_p r|².
use crate::numerics::local::Local;
use crate::numerics::so3::{d_inv_right_jacobian_t, hat, inv_right_jacobian, log};
use crate::rod::body::{Bend, Joint, SegmentData};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Stretch–shear of segment `s`: blocks (x_a, x_b, φ).
pub fn stretch_shear(
    xa: &Vector3<f64>,
    xb: &Vector3<f64>,
    r: &Rotation3<f64>,
    s: &SegmentData,
) -> Local<3> {
    let e = xb - xa;
    let gamma = r.transpose() * e / s.l0 - Vector3::x();
    let sg = s.stretch.component_mul(&gamma);
    let f = r * sg; // spatial force R S γ
    let mut out = Local::zero();
    out.energy = 0.5 * s.l0 * gamma.dot(&sg);
    out.grad = [-f, f, f.cross(&e)];
    let k = r.matrix() * Matrix3::from_diagonal(&s.stretch) * r.matrix().transpose() / s.l0;
    let (eh, fh) = (hat(&e), hat(&f));
    // δf = K δe + (K e^ − f^) δφ;  δg_φ = (f^ − e^ K) δe + (e^ f^ − e^ K e^) δφ.
    let k_phi = k * eh - fh;
    let phi_e = fh - eh * k;
    let phi_phi = eh * fh - eh * k * eh;
    out.hess = [[k, -k, -k_phi], [-k, k, k_phi], [-phi_e, phi_e, phi_phi]];
    out
}

/// Bend–twist between segments a and b: blocks (φ_a, φ_b).
pub fn bend_twist(ra: &Rotation3<f64>, rb: &Rotation3<f64>, b: &Bend) -> Local<2> {
    let psi = log(&(ra.transpose() * rb));
    let dpsi = psi - b.psi0;
    let tau = dpsi.x / b.l;
    let mut m = b.stiff.component_mul(&dpsi) / b.l;
    let mut out = Local::zero();
    out.energy = 0.5 * dpsi.dot(&m) + 0.25 * b.trapezoidal * tau.powi(4) * b.l;
    m.x += b.trapezoidal * tau.powi(3);
    // dm/dψ, diagonal.
    let mut dm = b.stiff / b.l;
    dm.x += 3.0 * b.trapezoidal * tau * tau / b.l;
    let jinv = inv_right_jacobian(&psi);
    let map = rb.matrix() * jinv.transpose(); // δψ = J⁻¹ R_bᵀ (δb − δa)
    let gb = map * m;
    out.grad = [-gb, gb];
    // δ(J⁻ᵀ m) = J⁻ᵀ δm + ∂(J⁻ᵀ m)/∂ψ δψ, with δψ = J⁻¹ R_bᵀ (δb − δa).
    let kpsi = (map * Matrix3::from_diagonal(&dm) + rb.matrix() * d_inv_right_jacobian_t(&psi, &m))
        * jinv
        * rb.matrix().transpose();
    let gh = hat(&gb);
    out.hess = [[kpsi, -kpsi + gh], [-kpsi, kpsi - gh]];
    out
}

/// Hard-magnetic energy of segment `s` in field `b_field` [T]: blocks (x_a, x_b, φ).
pub fn magnetic(
    xa: &Vector3<f64>,
    xb: &Vector3<f64>,
    r: &Rotation3<f64>,
    s: &SegmentData,
    b_field: &Vector3<f64>,
) -> Local<3> {
    let m_perp = r * Vector3::new(0.0, s.moment.y, s.moment.z);
    let axial = s.moment.x / s.l0;
    let e = xb - xa;
    let mut out = Local::zero();
    out.energy = -b_field.dot(&(m_perp + e * axial));
    let gx = b_field * axial;
    out.grad = [gx, -gx, b_field.cross(&m_perp)];
    out.hess[2][2] = -hat(b_field) * hat(&m_perp);
    out
}

/// Rigid joint: blocks (x_child, x_parent, φ_parent).
pub fn joint(xc: &Vector3<f64>, xp: &Vector3<f64>, rp: &Rotation3<f64>, j: &Joint) -> Local<3> {
    let a = rp * j.offset;
    let d = xc - xp - a;
    let mut out = Local::zero();
    out.energy = 0.5 * j.k * d.norm_squared();
    out.grad = [d * j.k, -d * j.k, d.cross(&a) * j.k];
    let i = Matrix3::identity() * j.k;
    let ah = hat(&a) * j.k;
    // δd = δx_c − δx_p + a^ δφ;  δg_φ = −k a^ δd − k d^ a^ δφ.
    let dd_phi = hat(&a);
    out.hess = [
        [i, -i, i * dd_phi],
        [-i, i, -i * dd_phi],
        [-ah, ah, -ah * dd_phi - hat(&d) * hat(&a) * j.k],
    ];
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::Part;
    use crate::numerics::so3::exp;
    use crate::rod::drag::DragCoefficients;

    fn seg() -> SegmentData {
        SegmentData {
            a: 0,
            b: 1,
            l0: 0.3,
            width: 0.1,
            moment: Vector3::new(0.7, -0.4, 1.1),
            stretch: Vector3::new(3.0, 5.0, 7.0),
            bend: Vector3::new(0.2, 0.3, 0.5),
            trapezoidal: 0.0,
            drag: DragCoefficients {
                parallel: 1.0,
                edgewise: 1.0,
                broadside: 1.0,
                twist: 1.0,
                chiral: 0.0,
            },
            part: Part::Base,
            s_range: (0.0, 1.0),
        }
    }

    /// Checks gradient against energy and Hessian against gradient by central differences, with
    /// blocks `kinds[i]` = true for rotation blocks.
    fn check<const N: usize>(
        eval: impl Fn(&[Vector3<f64>; N]) -> Local<N>,
        kinds: [bool; N],
        tol_h: f64,
    ) {
        let base = [Vector3::zeros(); N];
        let l0 = eval(&base);
        let h = 1e-6;
        for i in 0..N {
            for k in 0..3 {
                let mut p = base;
                let mut m = base;
                p[i][k] += h;
                m[i][k] -= h;
                let (lp, lm) = (eval(&p), eval(&m));
                let de = (lp.energy - lm.energy) / (2.0 * h);
                assert!(
                    (de - l0.grad[i][k]).abs() < 1e-6 * (1.0 + de.abs()),
                    "grad block {i} comp {k}: {de} vs {}",
                    l0.grad[i][k]
                );
                for j in 0..N {
                    let col = (lp.grad[j] - lm.grad[j]) / (2.0 * h);
                    let an = l0.hess[j][i].column(k);
                    assert!(
                        (col - an).norm() < tol_h * (1.0 + col.norm()),
                        "hess ({j},{i}) col {k}: {col} vs {an} (rot {})",
                        kinds[i]
                    );
                }
            }
        }
    }

    #[test]
    fn stretch_shear_derivatives() {
        let xa = Vector3::new(0.1, 0.2, -0.1);
        let xb = Vector3::new(0.45, 0.1, 0.05);
        let r = exp(&Vector3::new(0.3, -0.2, 0.5));
        let s = seg();
        check(
            |d: &[Vector3<f64>; 3]| {
                stretch_shear(&(xa + d[0]), &(xb + d[1]), &(exp(&d[2]) * r), &s)
            },
            [false, false, true],
            1e-5,
        );
    }

    #[test]
    fn magnetic_derivatives_and_no_work_in_rigid_rotation_about_b() {
        let xa = Vector3::new(0.1, 0.2, -0.1);
        let xb = Vector3::new(0.45, 0.1, 0.05);
        let r = exp(&Vector3::new(0.3, -0.2, 0.5));
        let b = Vector3::new(0.01, -0.02, 0.03);
        let s = seg();
        check(
            |d: &[Vector3<f64>; 3]| magnetic(&(xa + d[0]), &(xb + d[1]), &(exp(&d[2]) * r), &s, &b),
            [false, false, true],
            1e-5,
        );
        // Rotating the whole segment about B leaves the magnetic energy unchanged.
        let q = exp(&(b.normalize() * 0.8));
        let u0 = magnetic(&xa, &xb, &r, &s, &b).energy;
        let u1 = magnetic(&(q * xa), &(q * xb), &(q * r), &s, &b).energy;
        assert!((u0 - u1).abs() < 1e-14);
    }

    #[test]
    fn bend_twist_derivatives() {
        let ra = exp(&Vector3::new(0.3, -0.2, 0.5));
        let rb = exp(&Vector3::new(0.52, -0.09, 0.72));
        let b = Bend {
            a: 0,
            b: 1,
            l: 0.2,
            stiff: Vector3::new(0.2, 0.3, 0.5),
            psi0: Vector3::new(0.01, 0.0, -0.02),
            trapezoidal: 0.7,
        };
        check(
            |d: &[Vector3<f64>; 2]| bend_twist(&(exp(&d[0]) * ra), &(exp(&d[1]) * rb), &b),
            [true, true],
            5e-3,
        );
    }

    /// A uniform twist τ about the common axis carries the moment G J τ + c τ³ (Saint-Venant
    /// plus the trapezoidal term) and stores l (G J τ²/2 + c τ⁴/4), to roundoff.
    #[test]
    fn uniform_twist_carries_the_trapezoidal_moment() {
        let b = Bend {
            a: 0,
            b: 1,
            l: 0.2,
            stiff: Vector3::new(0.2, 0.3, 0.5),
            psi0: Vector3::zeros(),
            trapezoidal: 0.7,
        };
        for tau in [0.1, 1.0, 4.0] {
            let rb = exp(&Vector3::new(tau * b.l, 0.0, 0.0));
            let out = bend_twist(&Rotation3::identity(), &rb, &b);
            let moment = 0.2 * tau + 0.7 * tau.powi(3);
            assert!((out.grad[1] - Vector3::x() * moment).norm() < 1e-12 * moment);
            let energy = b.l * (0.1 * tau * tau + 0.175 * tau.powi(4));
            assert!((out.energy / energy - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn joint_derivatives() {
        let j = Joint {
            parent_seg: 0,
            parent_node: 0,
            child_node: 1,
            offset: Vector3::new(0.0, 0.3, 0.1),
            k: 4.0,
        };
        let xc = Vector3::new(0.1, 0.35, 0.0);
        let xp = Vector3::new(0.0, 0.02, -0.05);
        let rp = exp(&Vector3::new(0.1, 0.4, -0.3));
        check(
            |d: &[Vector3<f64>; 3]| joint(&(xc + d[0]), &(xp + d[1]), &(exp(&d[2]) * rp), &j),
            [false, false, true],
            1e-5,
        );
    }
}
