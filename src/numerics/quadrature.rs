//! Quadrature rules computed, not tabulated.
use std::f64::consts::PI;

/// P_n(x) and P_{n−1}(x) by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
        p0 = p1;
        p1 = p2;
    }
    (p1, p0)
}

/// Gauss–Legendre nodes and weights on [−1, 1] (n ≥ 2; Newton on the Legendre recurrence).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let derivative = |x: f64| {
                let (p, q) = legendre(n, x);
                (p, n as f64 * (x * p - q) / (x * x - 1.0))
            };
            for _ in 0..100 {
                let (p, dp) = derivative(x);
                let dx = p / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let (_, dp) = derivative(x);
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An n-point rule integrates polynomials of degree 2n − 1 exactly.
    #[test]
    fn exact_for_degree_2n_minus_1() {
        for n in [2, 4, 7, 12] {
            let gl = gauss_legendre(n);
            let d = 2 * n - 2;
            let int: f64 = gl.iter().map(|(x, w)| w * x.powi(d as i32)).sum();
            assert!((int - 2.0 / (d + 1) as f64).abs() < 1e-14, "{n}: {int}");
        }
    }
}
