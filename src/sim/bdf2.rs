//! # Variable-step BDF2, its local error estimate and Newton's stop (both models' steppers)
//!
//! With the step h = tₙ₊₁ − tₙ and the two before it, h₁ = tₙ − tₙ₋₁ and h₂ = tₙ₋₁ − tₙ₋₂, the
//! derivative of the quadratic through (tₙ₊₁, tₙ, tₙ₋₁) at tₙ₊₁ is
//! ẏₙ₊₁ ≈ c₁ (yₙ₊₁ − yₙ) − c₀ (yₙ − yₙ₋₁), with ω = h/h₁, c₁ = (1 + 2ω)/((1 + ω) h) and
//! c₀ = ω²/((1 + ω) h) (constant steps: 3/(2h) and 1/(2h)); zero-stable for ω < 1 + √2
//! (Hairer, Nørsett & Wanner 1993, §III.5), so a step may at most double.
//!
//! Milne's device (Hairer & Wanner 1996, §IV.7): the quadratic through (tₙ, tₙ₋₁, tₙ₋₂)
//! extrapolated to tₙ₊₁ is a predictor P with error y − P ≈ y‴ h (h + h₁)(h + h₁ + h₂)/6, and
//! the corrector's local error is y − yₙ₊₁ ≈ −y‴ h² (h + h₁)²/(6 (2h + h₁)) (expanding the
//! interpolation error). Their difference gives the corrector's error from the two solutions:
//! |y − yₙ₊₁| ≈ ρ/(1 + ρ) |yₙ₊₁ − P|, ρ = h (h + h₁)/((2h + h₁)(h + h₁ + h₂)) (2/11 at constant
//! steps).

/// The sizes of the last two accepted steps [s]; `None` where the history does not reach.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepHistory {
    pub last: Option<f64>,
    pub before: Option<f64>,
}

impl StepHistory {
    /// After an accepted step of size `h`.
    pub fn push(&mut self, h: f64) {
        self.before = self.last;
        self.last = Some(h);
    }
}

/// (c₁, c₀) of the backward difference for a step `h` after a step `h1` (backward Euler,
/// (1/h, 0), without one).
pub fn coefficients(h: f64, h1: Option<f64>) -> (f64, f64) {
    match h1 {
        Some(h1) => {
            let w = h / h1;
            ((1.0 + 2.0 * w) / ((1.0 + w) * h), w * w / ((1.0 + w) * h))
        }
        None => (1.0 / h, 0.0),
    }
}

/// Milne's estimate for a step `h` after `h1` and `h2`: the weights (l₀, l₁, l₂) of the
/// quadratic predictor P = l₀ yₙ + l₁ yₙ₋₁ + l₂ yₙ₋₂, and the factor ρ/(1 + ρ) that turns
/// |yₙ₊₁ − P| into the local error.
pub fn milne(h: f64, h1: f64, h2: f64) -> ([f64; 3], f64) {
    let l0 = (h + h1) * (h + h1 + h2) / (h1 * (h1 + h2));
    let l1 = -h * (h + h1 + h2) / (h1 * h2);
    let l2 = h * (h + h1) / ((h1 + h2) * h2);
    let rho = h * (h + h1) / ((2.0 * h + h1) * (h + h1 + h2));
    ([l0, l1, l2], rho / (1.0 + rho))
}

/// Weights (l₀, l₁, l₂) of the predictor l₀ yₙ + l₁ yₙ₋₁ + l₂ yₙ₋₂ a step `h` starts from:
/// Milne's quadratic ([`milne`]) after steps `h1` and `h2`, the line through yₙ₋₁ and yₙ after
/// `h1` alone, and yₙ without history.
pub fn predictor(h: f64, h1: Option<f64>, h2: Option<f64>) -> [f64; 3] {
    match (h1, h2) {
        (Some(h1), Some(h2)) => milne(h, h1, h2).0,
        (Some(h1), None) => [1.0 + h / h1, -h / h1, 0.0],
        (None, _) => [1.0, 0.0, 0.0],
    }
}

/// The error a Newton update of size `update` leaves behind, η × update, with η = θ/(1 − θ)
/// the contraction θ = update / `last` (Hairer & Wanner 1996, §IV.8). `eta` carries η from
/// iteration to iteration and step to step: on a step's first update (`first`) the last η
/// measured is used, to the power 0.8 (their safeguard), and without one (or after a growing
/// update) the update itself.
pub fn newton_error(first: bool, update: f64, last: f64, eta: &mut Option<f64>) -> f64 {
    if first {
        return eta.map_or(update, |e| e.max(f64::EPSILON).powf(0.8) * update);
    }
    let theta = update / last;
    *eta = (theta < 1.0).then(|| theta / (1.0 - theta));
    eta.map_or(update, |e| e * update)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The formulas are exact where they must be: the backward difference differentiates
    /// quadratics exactly and the predictor reproduces them, at any step ratios; at constant
    /// steps they are the textbook 3/(2h), 1/(2h), (3, −3, 1) and 2/11.
    #[test]
    fn exact_on_quadratics_and_textbook_at_constant_steps() {
        let y = |t: f64| 0.3 - 1.7 * t + 2.9 * t * t;
        let dy = |t: f64| -1.7 + 5.8 * t;
        for (h, h1, h2) in [(0.1, 0.1, 0.1), (0.05, 0.1, 0.2), (0.2, 0.1, 0.07)] {
            let tn = 1.3;
            let (c1, c0) = coefficients(h, Some(h1));
            let d = c1 * (y(tn + h) - y(tn)) - c0 * (y(tn) - y(tn - h1));
            assert!((d - dy(tn + h)).abs() < 1e-11, "{h} {h1}: {d}");
            let ([l0, l1, l2], _) = milne(h, h1, h2);
            let p = l0 * y(tn) + l1 * y(tn - h1) + l2 * y(tn - h1 - h2);
            assert!((p - y(tn + h)).abs() < 1e-11, "{h} {h1} {h2}: {p}");
        }
        let (c1, c0) = coefficients(0.1, Some(0.1));
        assert!((c1 - 15.0).abs() < 1e-12 && (c0 - 5.0).abs() < 1e-12);
        let (l, f) = milne(0.1, 0.1, 0.1);
        assert!((l[0] - 3.0).abs() < 1e-12 && (l[1] + 3.0).abs() < 1e-12);
        assert!((l[2] - 1.0).abs() < 1e-12 && (f - 2.0 / 11.0).abs() < 1e-12);
    }

    /// Newton's error estimate: the update itself until a contraction is measured, η × update
    /// after (η = θ/(1 − θ)), η^0.8 × update on the next step's first update, and the update
    /// again once an update grows.
    #[test]
    fn newton_error_follows_the_measured_contraction() {
        let mut eta = None;
        assert_eq!(newton_error(true, 1e-3, f64::INFINITY, &mut eta), 1e-3);
        let e = newton_error(false, 1e-6, 1e-3, &mut eta);
        let eta_1 = 1e-3 / (1.0 - 1e-3);
        assert!((e / (eta_1 * 1e-6) - 1.0).abs() < 1e-12, "{e}");
        let first = newton_error(true, 1e-4, f64::INFINITY, &mut eta);
        assert!(
            (first / (eta_1.powf(0.8) * 1e-4) - 1.0).abs() < 1e-12,
            "{first}"
        );
        assert_eq!(newton_error(false, 2e-4, 1e-4, &mut eta), 2e-4);
        assert_eq!(eta, None);
    }

    /// On ẏ = λy, cubic in its error, the estimate matches the true local error of one
    /// variable step from exact history to within the next order (5 % at |hλ| ≤ 0.025).
    #[test]
    fn estimate_matches_the_true_local_error() {
        let lambda = -0.5;
        let y = |t: f64| (lambda * t).exp();
        for (h, h1, h2) in [(0.05, 0.05, 0.05), (0.025, 0.05, 0.05), (0.05, 0.025, 0.05)] {
            let tn = 0.4;
            let (c1, c0) = coefficients(h, Some(h1));
            // c₁ (y − yₙ) − c₀ (yₙ − yₙ₋₁) = λ y.
            let yc = (c1 * y(tn) + c0 * (y(tn) - y(tn - h1))) / (c1 - lambda);
            let ([l0, l1, l2], f) = milne(h, h1, h2);
            let p = l0 * y(tn) + l1 * y(tn - h1) + l2 * y(tn - h1 - h2);
            let estimate = f * (yc - p).abs();
            let truth = (y(tn + h) - yc).abs();
            assert!(
                (estimate / truth - 1.0).abs() < 0.05,
                "{h} {h1} {h2}: {estimate} vs {truth}"
            );
        }
    }
}
