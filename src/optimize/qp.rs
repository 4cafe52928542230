//! The constrained step of one trust-region iteration: a small convex quadratic program over
//! the step, solved by clarabel, with elastic slacks so that it is feasible even where the
//! linearized constraints are not (an ℓ1-penalty SQP step, Fletcher 1985).
use anyhow::{Result, bail};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};

/// Local model at the centre of the trust region, of a quantity to *minimize*.
#[derive(Debug, Clone)]
pub struct LocalModel {
    /// Gradient of the quantity.
    pub gradient: Vec<f64>,
    /// Diagonal curvature, made non-negative (convex) by the caller.
    pub curvature: Vec<f64>,
    /// Constraint margins at the centre (≥ 0 satisfied).
    pub constraints: Vec<f64>,
    /// Gradient of each margin.
    pub jacobian: Vec<Vec<f64>>,
}

impl LocalModel {
    /// Model of the ℓ1 merit, quantity + ρ Σ max(0, −margin), at step `d` (linearized margins).
    pub fn merit(&self, d: &[f64], penalty: f64) -> f64 {
        let dot = |a: &[f64]| a.iter().zip(d).map(|(a, d)| a * d).sum::<f64>();
        let quad: f64 = self
            .curvature
            .iter()
            .zip(d)
            .map(|(b, d)| 0.5 * b * d * d)
            .sum();
        let violation: f64 = self
            .constraints
            .iter()
            .zip(&self.jacobian)
            .map(|(c, a)| (-(c + dot(a))).max(0.0))
            .sum();
        dot(&self.gradient) + quad + penalty * violation
    }
}

/// Minimizes the model merit over `lower ≤ d ≤ upper` (the trust region intersected with the
/// bounds): min g·d + ½ Σ bᵢ dᵢ² + ρ Σ sⱼ subject to cⱼ + aⱼ·d + sⱼ ≥ 0, s ≥ 0.
pub fn trust_step(
    model: &LocalModel,
    lower: &[f64],
    upper: &[f64],
    penalty: f64,
) -> Result<Vec<f64>> {
    let n = model.gradient.len();
    let m = model.constraints.len();
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::new();
    let mut push = |row: usize, col: usize, v: f64| {
        rows.push(row);
        cols.push(col);
        vals.push(v);
    };
    // −aⱼ·d − sⱼ ≤ cⱼ
    for (j, (c, a)) in model.constraints.iter().zip(&model.jacobian).enumerate() {
        for (i, &ai) in a.iter().enumerate() {
            if ai != 0.0 {
                push(j, i, -ai);
            }
        }
        push(j, n + j, -1.0);
        b.push(*c);
    }
    // −sⱼ ≤ 0
    for j in 0..m {
        push(m + j, n + j, -1.0);
        b.push(0.0);
    }
    // dᵢ ≤ upperᵢ and −dᵢ ≤ −lowerᵢ
    for i in 0..n {
        push(2 * m + 2 * i, i, 1.0);
        b.push(upper[i]);
        push(2 * m + 2 * i + 1, i, -1.0);
        b.push(-lower[i]);
    }
    let a = CscMatrix::new_from_triplets(2 * m + 2 * n, n + m, rows, cols, vals);
    let diag: Vec<usize> = (0..n).collect();
    let p = CscMatrix::new_from_triplets(n + m, n + m, diag.clone(), diag, model.curvature.clone());
    let mut q = model.gradient.clone();
    q.extend(std::iter::repeat_n(penalty, m));
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .map_err(|e| anyhow::anyhow!("clarabel settings: {e:?}"))?;
    let cones = [NonnegativeConeT(2 * m + 2 * n)];
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
        .map_err(|e| anyhow::anyhow!("clarabel setup: {e}"))?;
    solver.solve();
    // The step only proposes: the trust region's ratio test accepts it or shrinks the region.
    // So an iterate that stalled short of the tolerances (InsufficientProgress, an iteration
    // or time limit) still serves, if it is finite; the elastic slacks make the problem
    // feasible, so an infeasibility certificate or a non-finite iterate is a real failure.
    let status = solver.solution.status;
    let usable = matches!(
        status,
        SolverStatus::Solved
            | SolverStatus::AlmostSolved
            | SolverStatus::InsufficientProgress
            | SolverStatus::MaxIterations
            | SolverStatus::MaxTime
    ) && solver.solution.x.iter().all(|v| v.is_finite());
    if !usable {
        bail!("trust-region subproblem not solved: clarabel status {status:?}");
    }
    Ok(solver.solution.x[..n]
        .iter()
        .zip(lower.iter().zip(upper))
        .map(|(d, (lo, hi))| d.clamp(*lo, *hi))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// min (d₁ − 1)² + (d₂ − 1)² over d₁ + d₂ ≤ 1, |d| ≤ 2: the projection (0.5, 0.5).
    /// Written as g = (−2, −2), b = (2, 2), margin 1 − d₁ − d₂.
    #[test]
    fn projects_onto_a_linear_constraint() {
        let model = LocalModel {
            gradient: vec![-2.0, -2.0],
            curvature: vec![2.0, 2.0],
            constraints: vec![1.0],
            jacobian: vec![vec![-1.0, -1.0]],
        };
        let d = trust_step(&model, &[-2.0; 2], &[2.0; 2], 100.0).unwrap();
        assert!(
            (d[0] - 0.5).abs() < 1e-7 && (d[1] - 0.5).abs() < 1e-7,
            "{d:?}"
        );
    }

    /// An asymmetric box (a centre near its bounds) is honoured bound by bound: the gradient
    /// pushes every component up, and each stops at its own upper bound.
    #[test]
    fn asymmetric_box() {
        let model = LocalModel {
            gradient: vec![-1.0, -2.0, -3.0],
            curvature: vec![0.0; 3],
            constraints: vec![],
            jacobian: vec![],
        };
        let (lower, upper) = ([-0.3, -0.2, -0.1], [0.05, 0.2, 0.01]);
        let d = trust_step(&model, &lower, &upper, 10.0).unwrap();
        for i in 0..3 {
            assert!((d[i] - upper[i]).abs() < 1e-7, "{d:?}");
        }
    }

    /// A linear model with a box: the step goes to the corner the gradient points to; an
    /// unreachable constraint (margin −5, at most +1 inside the box) is violated as little as
    /// possible instead of making the subproblem infeasible.
    #[test]
    fn linear_model_and_elastic_constraint() {
        let model = LocalModel {
            gradient: vec![1.0, -1.0],
            curvature: vec![0.0, 0.0],
            constraints: vec![-5.0],
            jacobian: vec![vec![0.0, 1.0]],
        };
        let d = trust_step(&model, &[-1.0; 2], &[1.0; 2], 10.0).unwrap();
        assert!(
            (d[0] + 1.0).abs() < 1e-7 && (d[1] - 1.0).abs() < 1e-7,
            "{d:?}"
        );
        assert!((model.merit(&d, 10.0) - (-2.0 + 40.0)).abs() < 1e-6);
    }
}
