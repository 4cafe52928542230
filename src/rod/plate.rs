//! The bending stiffness of a film between a beam and a plate: anticlastic curvature.
//!
//! A narrow strip bent to curvature κ = 1/R along its length curls the other way across its
//! width (ν κ), and its stiffness is the beam's E I. A wide plate cannot: the anticlastic
//! deflection v(y) across the width would stretch its length-wise fibres (strain v/R), so it
//! bends cylindrically with E I/(1 − ν²). Between the two (Ashwell 1950, Searle's problem) the
//! energy per unit length of a strip of width b, thickness h and plate stiffness D,
//!
//! ```text
//! U = ∫ [ D/2 (κ² + 2ν κ v'' + v''²) + E h v² / (2 R²) ] dy,
//! ```
//!
//! is least for D v'''' + (E h/R²) v = 0 with free edges (v'' = −ν κ, v''' = 0), which gives
//!
//! ```text
//! E I_eff = E I (1 − ν² g(λ)) / (1 − ν²),   g(λ) = (2/λ) (cosh λ − cos λ) / (sinh λ + sin λ),
//! λ = b (3 (1 − ν²))^{1/4} / √(R h).
//! ```
//!
//! g → 1 as λ → 0 (the beam) and g ~ 2/λ as λ → ∞ (the plate). The film's curvature varies
//! along it and in time; the surrogate takes λ at one radius R (`plate_radius_over_l` × L).

/// g(λ) of the module docs, evaluated without overflow for large λ.
pub fn anticlastic_g(lambda: f64) -> f64 {
    if lambda < 1e-3 {
        // Series: g = 1 − λ⁴/180 + O(λ⁸).
        return 1.0 - lambda.powi(4) / 180.0;
    }
    // Divide numerator and denominator by cosh λ.
    let (t, c) = (lambda.tanh(), 1.0 / lambda.cosh());
    2.0 / lambda * (1.0 - lambda.cos() * c) / (t + lambda.sin() * c)
}

/// E I_eff / E I of a film of width `b`, thickness `h` and Poisson's ratio `nu`, bent to radius
/// `r` (all lengths in the same unit).
pub fn plate_factor(nu: f64, b: f64, h: f64, r: f64) -> f64 {
    let lambda = b * (3.0 * (1.0 - nu * nu)).powf(0.25) / (r * h).sqrt();
    (1.0 - nu * nu * anticlastic_g(lambda)) / (1.0 - nu * nu)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    /// E I_eff / E I from the boundary-value problem itself, solved independently of the closed
    /// form: v = C₁ cosh(ay) cos(ay) + C₂ sinh(ay) sin(ay), a⁴ = 3(1 − ν²)/(R h)², the free-edge
    /// conditions at y = b/2, and U = ½ D (κ² b + ν κ [v']), so E I_eff / (D b) = 1 + ν [v']/(κ b)
    /// with D b = E I/(1 − ν²).
    fn from_the_ode(nu: f64, b: f64, h: f64, r: f64) -> f64 {
        let a = (3.0 * (1.0 - nu * nu)).powf(0.25) / (r * h).sqrt();
        let kappa = 1.0 / r;
        let t = a * b / 2.0;
        let (ch, sh, c, s) = (t.cosh(), t.sinh(), t.cos(), t.sin());
        // Rows: v''(b/2) = −ν κ and v'''(b/2) = 0.
        let m = Matrix2::new(
            -2.0 * a * a * sh * s,
            2.0 * a * a * ch * c,
            -2.0 * a.powi(3) * (ch * s + sh * c),
            2.0 * a.powi(3) * (sh * c - ch * s),
        );
        let coef = m.lu().solve(&Vector2::new(-nu * kappa, 0.0)).unwrap();
        let slope = coef[0] * a * (sh * c - ch * s) + coef[1] * a * (ch * s + sh * c);
        (1.0 + nu * 2.0 * slope / (kappa * b)) / (1.0 - nu * nu)
    }

    /// The closed form equals the boundary-value problem's solution (to 1e-9) from strips to
    /// plates, is E I for a narrow strip and E I/(1 − ν²) for a wide plate (to 1 %), and grows
    /// with the width.
    #[test]
    fn anticlastic_stiffening_matches_its_boundary_value_problem() {
        let (nu, h, r) = (0.49, 0.1, 10.0);
        let mut last = 0.0;
        for b in [0.05, 0.3, 1.0, 2.0, 5.0, 10.0] {
            let (closed, ode) = (plate_factor(nu, b, h, r), from_the_ode(nu, b, h, r));
            assert!(
                (closed / ode - 1.0).abs() < 1e-9,
                "b {b}: {closed} vs {ode}"
            );
            assert!(closed > last, "b {b}");
            last = closed;
        }
        assert!((plate_factor(nu, 0.01, h, r) - 1.0).abs() < 0.01);
        let plate = 1.0 / (1.0 - nu * nu);
        assert!((plate_factor(nu, 1000.0, h, r) / plate - 1.0).abs() < 0.01);
        assert_eq!(plate_factor(0.0, 5.0, h, r), 1.0);
    }
}
