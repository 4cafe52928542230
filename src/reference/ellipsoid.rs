//! Stokes resistance of a rigid ellipsoid, flat elliptic disks included.
//!
//! For semi-axes a₁, a₂, a₃ along the body axes e₁, e₂, e₃ (Oberbeck 1876 for translation,
//! Jeffery 1922 for rotation; in the notation of Kim & Karrila, *Microhydrodynamics*, 1991, §3.3)
//!
//! ```text
//! Δ(λ) = √((a₁² + λ)(a₂² + λ)(a₃² + λ)),
//! χ = ∫₀^∞ dλ / Δ,    αᵢ = ∫₀^∞ dλ / ((aᵢ² + λ) Δ),
//! translation along eᵢ:  F = −16πμ / (χ + aᵢ² αᵢ) · U,
//! rotation about e₁:     T = −16πμ (a₂² + a₃²) / (3 (a₂² α₂ + a₃² α₃)) · Ω   (and cyclically).
//! ```
//!
//! The resistance is diagonal in the body axes (the ellipsoid's centre is its centre of
//! reaction). A flat disk is the limit a₃ → 0, where a₃² α₃ → 0 while every other integral stays
//! finite: broadside 16πμ/χ, edgewise 16πμ/(χ + aᵢ² αᵢ), about the normal
//! 16πμ (a₁² + a₂²)/(3 (a₁² α₁ + a₂² α₂)) and about an in-plane axis 16πμ/(3 α_j) (j the other
//! in-plane axis). For a circular disk of radius a these are 16μa, 32μa/3, 32μa³/3 and 32μa³/3.
//!
//! The integrals are evaluated numerically (λ = s², then s = m tan θ with m the largest
//! semi-axis, composite Gauss–Legendre on θ ∈ [0, π/2]), to about 1e-13 relative.
use crate::numerics::quadrature::gauss_legendre;
use nalgebra::{Matrix6, Vector3};
use std::f64::consts::PI;

/// ∫₀^∞ dλ / ((a_k² + λ) Δ(λ)) for `k` = Some(axis), or ∫₀^∞ dλ / Δ(λ) for `k` = None; with
/// λ = s² the integrand becomes 2 s / ((a_k² + s²) Δ), finite at s = 0 even for a₃ = 0.
fn integral(a: &[f64; 3], k: Option<usize>) -> f64 {
    let m = a.iter().copied().fold(0.0, f64::max);
    let f = |s: f64| {
        let s2 = s * s;
        // 2 s / √((a₁²+s²)(a₂²+s²)(a₃²+s²)), with the factor s/√(a₃²+s²) kept finite at s = 0.
        let mut g = 2.0;
        for (i, ai) in a.iter().enumerate() {
            let d = (ai * ai + s2).sqrt();
            if i == 2 {
                g *= if d > 0.0 { s / d } else { 1.0 };
            } else {
                g /= d;
            }
        }
        match k {
            Some(k) => g / (a[k] * a[k] + s2),
            None => g,
        }
    };
    let panels = 400;
    let h = 0.5 * PI / panels as f64;
    let gl = gauss_legendre(8);
    let mut sum = 0.0;
    for p in 0..panels {
        let mid = (p as f64 + 0.5) * h;
        for &(x, w) in &gl {
            let theta = mid + 0.5 * h * x;
            let (sin, cos) = theta.sin_cos();
            if cos <= 0.0 {
                continue;
            }
            let s = m * sin / cos;
            sum += w * 0.5 * h * f(s) * m / (cos * cos);
        }
    }
    sum
}

/// The 6×6 resistance of the ellipsoid with semi-axes `a` [m] (along x, y, z, with a[2] ≥ 0;
/// a[2] = 0 is a flat elliptic disk in the x–y plane) in a fluid of viscosity `mu` [Pa·s], about
/// its centre: (F, T) = −R (U, Ω), diagonal [SI].
pub fn ellipsoid_resistance(a: [f64; 3], mu: f64) -> Matrix6<f64> {
    let chi = integral(&a, None);
    let alpha: Vector3<f64> = Vector3::from_fn(|k, _| {
        if a[k] > 0.0 {
            integral(&a, Some(k))
        } else {
            f64::INFINITY
        }
    });
    // a_k² α_k, which tends to 0 as a_k → 0.
    let a2alpha = |k: usize| {
        if a[k] > 0.0 {
            a[k] * a[k] * alpha[k]
        } else {
            0.0
        }
    };
    let mut r = Matrix6::zeros();
    for k in 0..3 {
        r[(k, k)] = 16.0 * PI * mu / (chi + a2alpha(k));
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        r[(3 + k, 3 + k)] =
            16.0 * PI * mu * (a[i] * a[i] + a[j] * a[j]) / (3.0 * (a2alpha(i) + a2alpha(j)));
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs()
    }

    /// A sphere: Stokes' 6πμa and the rotlet 8πμa³.
    #[test]
    fn sphere_limits() {
        let (a, mu) = (0.7, 1.3);
        let r = ellipsoid_resistance([a; 3], mu);
        for k in 0..3 {
            assert!(close(r[(k, k)], 6.0 * PI * mu * a, 1e-12), "{}", r[(k, k)]);
            assert!(close(r[(3 + k, 3 + k)], 8.0 * PI * mu * a.powi(3), 1e-12));
        }
    }

    /// A circular disk: 16μa broadside, 32μa/3 edgewise, 32μa³/3 about the normal and about a
    /// diameter (Oberbeck; Kim & Karrila Table 3.4).
    #[test]
    fn circular_disk_limits() {
        let (a, mu) = (2.0, 0.5);
        let r = ellipsoid_resistance([a, a, 0.0], mu);
        let expected = [
            32.0 * mu * a / 3.0,
            32.0 * mu * a / 3.0,
            16.0 * mu * a,
            32.0 * mu * a.powi(3) / 3.0,
            32.0 * mu * a.powi(3) / 3.0,
            32.0 * mu * a.powi(3) / 3.0,
        ];
        for (k, e) in expected.iter().enumerate() {
            assert!(close(r[(k, k)], *e, 1e-12), "{k}: {} vs {e}", r[(k, k)]);
        }
    }

    /// A thin ellipsoid tends to the flat disk, and a long prolate spheroid's axial drag to the
    /// slender-body value 4πμa / (ln(2a/b) − 1/2) at leading order.
    #[test]
    fn flat_and_slender_limits() {
        let flat = ellipsoid_resistance([1.0, 0.5, 0.0], 1.0);
        let thin = ellipsoid_resistance([1.0, 0.5, 1e-6], 1.0);
        for k in 0..6 {
            assert!(close(thin[(k, k)], flat[(k, k)], 1e-5), "{k}");
        }
        let (a, b) = (1.0, 1e-3);
        let axial = ellipsoid_resistance([a, b, b], 1.0)[(0, 0)];
        let sbt = 4.0 * PI * a / ((2.0 * a / b).ln() - 0.5);
        assert!(close(axial, sbt, 0.02), "{axial} vs {sbt}");
    }
}
