//! Rotation-group helpers: exponential and logarithm maps and the inverse right Jacobian.
//!
//! Rotations are perturbed on the left, R ← exp(δφ^) R, with δφ a spatial rotation vector.
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// Skew-symmetric matrix v^ with v^ w = v × w.
pub fn hat(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// exp(φ^) for a rotation vector φ.
pub fn exp(phi: &Vector3<f64>) -> Rotation3<f64> {
    Rotation3::from_scaled_axis(*phi)
}

/// Rotation vector of R (angle in [0, π]), robust near 0 and π and for slightly
/// non-orthogonal R (via Shepperd's quaternion extraction).
pub fn log(r: &Rotation3<f64>) -> Vector3<f64> {
    let q = UnitQuaternion::from_rotation_matrix(r);
    let (w, v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let s = v.norm();
    if s < 1e-8 {
        v * (2.0 / w)
    } else {
        v * (2.0 * s.atan2(w) / s)
    }
}

/// Inverse right Jacobian J_r⁻¹(ψ): log(exp(ψ) exp(ε)) ≈ ψ + J_r⁻¹(ψ) ε.
///
/// J_r⁻¹ = I + ½ ψ^ + (1/θ² − (1 + cos θ)/(2 θ sin θ)) ψ^², θ = |ψ| (Chirikjian 2011, vol. 2).
pub fn inv_right_jacobian(psi: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = psi.norm_squared();
    let w = hat(psi);
    let c = if theta2 < 1e-8 {
        1.0 / 12.0 + theta2 / 720.0
    } else {
        let theta = theta2.sqrt();
        1.0 / theta2 - (1.0 + theta.cos()) / (2.0 * theta * theta.sin())
    };
    Matrix3::identity() + w * 0.5 + w * w * c
}

/// Derivative of J_r⁻ᵀ(ψ) m with respect to ψ, for a fixed vector m.
///
/// J_r⁻ᵀ m = m − ½ ψ × m + c(θ) ψ × (ψ × m), c = 1/θ² − cot(θ/2)/(2θ), so the derivative is
/// ½ m^ + c ((ψ·m) I + ψ mᵀ − 2 m ψᵀ) + (c′(θ)/θ) (ψ × (ψ × m)) ψᵀ.
pub fn d_inv_right_jacobian_t(psi: &Vector3<f64>, m: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = psi.norm_squared();
    let (c, dc_over_theta) = if theta2 < 1e-6 {
        (1.0 / 12.0 + theta2 / 720.0, 1.0 / 360.0 + theta2 / 7560.0)
    } else {
        let theta = theta2.sqrt();
        let half = 0.5 * theta;
        let cot = half.cos() / half.sin();
        let c = 1.0 / theta2 - cot / (2.0 * theta);
        let dc = -2.0 / (theta2 * theta)
            + cot / (2.0 * theta2)
            + 1.0 / (4.0 * theta * half.sin().powi(2));
        (c, dc / theta)
    };
    let pm = psi.dot(m);
    let ppm = psi.cross(&psi.cross(m));
    hat(m) * 0.5
        + (Matrix3::identity() * pm + psi * m.transpose() - m * psi.transpose() * 2.0) * c
        + ppm * psi.transpose() * dc_over_theta
}

/// Inverse left Jacobian J_l⁻¹(ψ) = J_r⁻¹(−ψ): log(exp(ε) exp(ψ)) ≈ ψ + J_l⁻¹(ψ) ε.
pub fn inv_left_jacobian(psi: &Vector3<f64>) -> Matrix3<f64> {
    inv_right_jacobian(&(-psi))
}

/// Centroid of a point set.
pub fn centroid(x: &[Vector3<f64>]) -> Vector3<f64> {
    x.iter().sum::<Vector3<f64>>() / x.len() as f64
}

/// Best-fit rotation taking `from` onto `to` (Kabsch): with A = Σ (q − c)(p − c₀)ᵀ = U S Vᵀ,
/// R = U diag(1, 1, det UVᵀ) Vᵀ maximizes tr(Rᵀ A).
pub fn best_fit_rotation(from: &[Vector3<f64>], to: &[Vector3<f64>]) -> Rotation3<f64> {
    let (c0, c1) = (centroid(from), centroid(to));
    let a: Matrix3<f64> = from
        .iter()
        .zip(to)
        .map(|(p, q)| (q - c1) * (p - c0).transpose())
        .sum();
    let svd = a.svd(true, true);
    let (u, v_t) = (svd.u.expect("U"), svd.v_t.expect("Vᵀ"));
    let d = (u * v_t).determinant().signum();
    Rotation3::from_matrix_unchecked(u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * v_t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_jacobians_match_finite_differences() {
        let psi = Vector3::new(0.4, -0.7, 0.3);
        let jr = inv_right_jacobian(&psi);
        let jl = inv_left_jacobian(&psi);
        let h = 1e-6;
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = h;
            let right = (log(&(exp(&psi) * exp(&e))) - log(&(exp(&psi) * exp(&-e)))) / (2.0 * h);
            let left = (log(&(exp(&e) * exp(&psi))) - log(&(exp(&-e) * exp(&psi)))) / (2.0 * h);
            assert!((right - jr.column(k)).norm() < 1e-8);
            assert!((left - jl.column(k)).norm() < 1e-8);
        }
    }

    #[test]
    fn log_inverts_exp_near_zero_and_pi() {
        for phi in [
            Vector3::new(1e-12, 0.0, -2e-12),
            Vector3::new(0.3, -1.2, 0.4),
            Vector3::new(0.0, 0.0, std::f64::consts::PI - 1e-4),
        ] {
            assert!((log(&exp(&phi)) - phi).norm() < 1e-12 * (1.0 + phi.norm()));
        }
    }

    #[test]
    fn derivative_of_inverse_jacobian_transpose() {
        let m = Vector3::new(0.3, -1.1, 0.6);
        for psi in [
            Vector3::new(0.4, -0.7, 0.3),
            Vector3::new(1e-4, 2e-4, -1e-4),
        ] {
            let d = d_inv_right_jacobian_t(&psi, &m);
            let h = 1e-6;
            for k in 0..3 {
                let mut e = Vector3::zeros();
                e[k] = h;
                let f = |p: Vector3<f64>| inv_right_jacobian(&p).transpose() * m;
                let col = (f(psi + e) - f(psi - e)) / (2.0 * h);
                assert!(
                    (col - d.column(k)).norm() < 1e-8,
                    "{col} vs {}",
                    d.column(k)
                );
            }
        }
    }

    #[test]
    fn small_angle_series_is_continuous() {
        let a = inv_right_jacobian(&Vector3::new(1e-5, 0.0, 0.0));
        let b = inv_right_jacobian(&Vector3::new(1.0001e-4, 0.0, 0.0));
        assert!((a - b).norm() < 1e-4);
    }
}
