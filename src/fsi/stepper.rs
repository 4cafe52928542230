//! Implicit time stepping of the shell in Stokes flow (mobility form).
//!
//! No inertia: every node pushes on the fluid with the elastic + magnetic force on it,
//! f = −∇U(x, B(t)), and moves with the fluid (no slip on the mid-surface): ẋ = M(x) f, M the
//! regularized-Stokeslet mobility. A uniform field exerts no net force and internal forces sum
//! to zero, so Σ f = 0: the body is force-free and swims freely; the field's couple is the only
//! net load.
//!
//! Variable-step BDF2 ([`crate::sim::bdf2`]; backward Euler on the first step), with M frozen
//! at the extrapolated predictor x̃ = xₙ + ω (xₙ − xₙ₋₁) (second-order consistent), and the
//! stiff elasticity fully implicit: r(x) = c₁ (x − x̂) + M ∇U(x) = 0 with x̂ = xₙ + (c₀/c₁)(xₙ −
//! xₙ₋₁), solved by Newton. Every step with two steps of history carries Milne's estimate of its
//! local error. Each Newton system (αI + M H) δ = −r is solved by BiCGSTAB (faer) with the
//! [`Preconditioner`]: a dense LU of the Jacobian reused across steps and Newton iterations, and
//! refreshed only when BiCGSTAB needs more than `krylov_max_iter` iterations.
//!
//! Newton is globalized by a non-monotone backtracking line search on ‖r‖ (Grippo, Lampariello
//! & Lucidi 1986, SIAM J. Numer. Anal. 23:707; Armijo c = 10⁻⁴): a coarse step through a stiff
//! transient (a strong field switched on) overshoots, and is pulled back instead of wandering
//! until the iteration cap fails the step. The trial y + λδ is accepted if ‖r(y + λδ)‖ ≤
//! (1 − cλ) · max ‖r‖ over the last [`MEMORY`] accepted iterates of this solve, else the
//! iterate is moved back to y + (λ/2) δ and r formed again, at most [`MAX_HALVINGS`] times
//! (then the shortest trial is kept and Newton carries on). It costs nothing when the full step
//! is good: the residual at the new iterate is the one the next iteration forms anyway. A
//! shortened step never declares convergence, and the contraction estimate uses its actual
//! size. The test is skipped on an update whose BiCGSTAB solve had to refactor the
//! preconditioner. That guard is empirical: on the field-induced ribbon (Mn 100, Fn 5) at 5
//! fixed steps a cycle the first full update doubles ‖r‖ yet Newton converges from it (22.8
//! iterations a step); without the guard the search backtracks about 5 times an iteration and
//! fails the step at windows 1, 3 and 5 alike (at any window the first update has only ‖r(y₀)‖
//! to compare with). With the guard, window 3 was never worse than plain Newton on the
//! ribbon's cases measured (window 1 once was, window 5 failed one); tests/line_search.rs.
use crate::fsi::operator::{Jacobian, Preconditioner, to_column, to_single};
use crate::numerics::parallel::kernel;
use crate::shell::assembly::ShellAssembly;
use crate::shell::element::ShellMaterial;
use crate::shell::mesh::ShellMesh;
use crate::sim::bdf2::{self, StepHistory};
use crate::sim::contact::SelfContact;
use crate::stokes::Stokeslets;
use crate::stokes::film::FilmQuadrature;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::matrix_free::bicgstab::{BicgParams, bicgstab, bicgstab_scratch};
use faer::matrix_free::{IdentityPrecond, InitialGuessStatus, LinOp};
use faer::{Accum, Mat, MatRef, Par};
use nalgebra::Vector3;

/// Armijo's sufficient-decrease constant of the line search on ‖r‖.
const ARMIJO: f64 = 1e-4;
/// Accepted Newton iterates whose largest ‖r‖ a trial must fall below (non-monotone window,
/// Grippo, Lampariello & Lucidi 1986; 1 is the monotone test).
const MEMORY: usize = 3;
/// Halvings of a Newton step before the line search gives up (smallest fraction 1/64).
const MAX_HALVINGS: u32 = 6;

/// Solver controls of the swimming stepper.
#[derive(Debug, Clone, Copy)]
pub struct FsiOptions {
    /// Newton tolerance on the update, relative to `length`.
    pub newton_tol: f64,
    pub newton_max_iter: usize,
    /// Backtrack a Newton step whose residual did not fall enough (non-monotone; see the module).
    pub line_search: bool,
    /// BiCGSTAB relative residual.
    pub krylov_tol: f64,
    /// BiCGSTAB iterations before the preconditioner is refactored.
    pub krylov_max_iter: usize,
    /// Body length L [m], the scale of `newton_tol`.
    pub length: f64,
    /// Parallelism of the dense kernels (the fluid's own is [`Stokeslets::par`]).
    pub par: Par,
}

/// Why a step failed.
#[derive(Debug, Clone, PartialEq)]
pub enum StepFailure {
    /// Newton did not converge within its iteration cap.
    NoConvergence { residual_step: f64 },
    /// A non-finite position, force or residual appeared.
    NonFinite,
    /// The Jacobian could not be factored, or BiCGSTAB failed with a fresh factor.
    LinearSolve(String),
}

/// A saved state of the stepper: positions and the BDF2 history behind them.
#[derive(Debug, Clone)]
pub struct FsiState {
    x: Vec<Vector3<f64>>,
    prev: Vec<Vector3<f64>>,
    prev2: Vec<Vector3<f64>>,
    steps: StepHistory,
}

impl FsiState {
    /// Node positions [m].
    pub fn positions(&self) -> &[Vector3<f64>] {
        &self.x
    }
}

/// Work counters since construction.
#[derive(Debug, Clone, Copy, Default)]
pub struct FsiStats {
    pub newton_iterations: usize,
    pub krylov_iterations: usize,
    pub factorizations: usize,
    /// Halvings of a Newton step by the line search.
    pub line_search_backtracks: usize,
}

/// The swimming shell: mesh, material, fluid, state and every buffer of the hot loop.
pub struct FsiStepper<'a> {
    mesh: &'a ShellMesh,
    mat: ShellMaterial,
    asm: ShellAssembly,
    fluid: Stokeslets,
    /// The film quadrature of the `film` hydrodynamics; nodal Stokeslets without it.
    film: Option<FilmQuadrature>,
    opts: FsiOptions,
    /// Current node positions [m].
    pub x: Vec<Vector3<f64>>,
    /// Positions of the previous two steps (valid as far as `steps` reaches).
    prev: Vec<Vector3<f64>>,
    prev2: Vec<Vector3<f64>>,
    steps: StepHistory,
    /// Local error estimate of the last step relative to L, if it had two steps of history.
    pub error_estimate: Option<f64>,
    /// Newton's contraction η = θ/(1 − θ) at the last iteration that measured one.
    eta: Option<f64>,
    /// The dense mobility M (nodal Stokeslets) or the transpose of the film's collocation
    /// matrix ([`FsiStepper::mobility`] reads either as M).
    mobility: Mat<f64>,
    /// `mobility` in single precision, for the Jacobian's products.
    single: Mat<f32>,
    pre: Preconditioner,
    y: Vec<Vector3<f64>>,
    xhat: Vec<Vector3<f64>>,
    col: Mat<f64>,
    rhs: Mat<f64>,
    delta: Mat<f64>,
    /// The last Newton update, kept for the line search to shorten.
    update: Mat<f64>,
    /// A move of every node, for the contact barrier's admissible fraction.
    moves: Vec<Vector3<f64>>,
    /// Whether the preconditioner was refactored for the current Newton system.
    fresh: bool,
    mem: Option<MemBuffer>,
    /// The self-contact barrier between the mesh's nodes.
    contact: Option<SelfContact>,
    pub stats: FsiStats,
}

impl<'a> FsiStepper<'a> {
    /// Stepper starting at positions `x0` [m].
    pub fn new(
        mesh: &'a ShellMesh,
        mat: ShellMaterial,
        asm: ShellAssembly,
        fluid: Stokeslets,
        film: Option<FilmQuadrature>,
        opts: FsiOptions,
        x0: Vec<Vector3<f64>>,
    ) -> Self {
        let n = x0.len();
        FsiStepper {
            mesh,
            mat,
            asm,
            fluid,
            film,
            opts,
            prev: x0.clone(),
            prev2: x0.clone(),
            steps: StepHistory::default(),
            error_estimate: None,
            eta: None,
            mobility: Mat::zeros(3 * n, 3 * n),
            single: Mat::zeros(3 * n, 3 * n),
            pre: Preconditioner::new(n, opts.par),
            y: x0.clone(),
            xhat: x0.clone(),
            x: x0,
            col: Mat::zeros(3 * n, 1),
            rhs: Mat::zeros(3 * n, 1),
            delta: Mat::zeros(3 * n, 1),
            update: Mat::zeros(3 * n, 1),
            moves: vec![Vector3::zeros(); n],
            fresh: false,
            mem: None,
            contact: None,
            stats: FsiStats::default(),
        }
    }

    /// Adds the self-contact barrier between the mesh's nodes (its reference the mesh's).
    pub fn with_contact(mut self, contact: SelfContact) -> Self {
        self.contact = Some(contact);
        self
    }

    /// Assembles into `asm` the energy, gradient and Hessian at `x` in field `b`, the contact
    /// barrier included; false if a contact pair is at or inside the barrier's offset.
    fn assemble(
        asm: &mut ShellAssembly,
        (mesh, mat): (&ShellMesh, &ShellMaterial),
        contact: Option<&SelfContact>,
        x: &[Vector3<f64>],
        b: &Vector3<f64>,
    ) -> bool {
        asm.assemble(mesh, mat, x, b);
        contact.is_none_or(|c| asm.add_contact(c, x))
    }

    /// Total energy at `x` in field `b` [J]: elastic, magnetic and contact.
    pub fn energy(&mut self, x: &[Vector3<f64>], b: &Vector3<f64>) -> f64 {
        let solid = (self.mesh, &self.mat);
        if Self::assemble(&mut self.asm, solid, self.contact.as_ref(), x, b) {
            self.asm.energy
        } else {
            f64::INFINITY
        }
    }

    /// The state and the history the next step continues from.
    pub fn save(&self) -> FsiState {
        FsiState {
            x: self.x.clone(),
            prev: self.prev.clone(),
            prev2: self.prev2.clone(),
            steps: self.steps,
        }
    }

    /// Returns to a saved state (after a rejected step).
    pub fn load(&mut self, s: &FsiState) {
        self.x.copy_from_slice(&s.x);
        self.prev.copy_from_slice(&s.prev);
        self.prev2.copy_from_slice(&s.prev2);
        self.steps = s.steps;
    }

    /// Force each node exerts on the fluid at positions `x` in field `b` [N]: −∇U.
    pub fn fluid_forces(&mut self, x: &[Vector3<f64>], b: &Vector3<f64>) -> Vec<Vector3<f64>> {
        let solid = (self.mesh, &self.mat);
        Self::assemble(&mut self.asm, solid, self.contact.as_ref(), x, b);
        self.asm.grad.iter().map(|g| -g).collect()
    }

    /// Advances by `dt` [s] to the field `b` [T] at the new time.
    pub fn step(&mut self, dt: f64, b: &Vector3<f64>) -> Result<(), StepFailure> {
        let (alpha, c0) = bdf2::coefficients(dt, self.steps.last);
        // Predictor: the quadratic through the last three states (the line through two after
        // a start), shortened so that no contact pair jumps its gap. Newton starts from it and
        // the mobility is evaluated there.
        let [l0, l1, l2] = bdf2::predictor(dt, self.steps.last, self.steps.before);
        for (k, ((y, xh), (x, q))) in self
            .y
            .iter_mut()
            .zip(&mut self.xhat)
            .zip(self.x.iter().zip(&self.prev))
            .enumerate()
        {
            *y = x * l0 + q * l1 + self.prev2[k] * l2;
            *xh = x + (c0 / alpha) * (x - q);
        }
        if let Some(c) = self.contact.as_ref().filter(|_| self.steps.last.is_some()) {
            for (d, (y, x)) in self.moves.iter_mut().zip(self.y.iter().zip(&self.x)) {
                *d = y - x;
            }
            let f = c.admissible_fraction(&self.x, &self.moves);
            if f < 1.0 {
                for ((y, x), d) in self.y.iter_mut().zip(&self.x).zip(&self.moves) {
                    *y = x + d * f;
                }
            }
        }
        match &self.film {
            Some(film) => film.fill_collocation_transposed(
                &self.fluid,
                &self.y,
                &mut self.mobility,
                Some(&mut self.single),
            ),
            None => {
                self.fluid.fill_mobility(&self.y, &mut self.mobility);
                to_single(self.mobility.as_ref(), self.single.as_mut(), self.opts.par);
            }
        }
        let tol = self.opts.newton_tol * self.opts.length;
        let mut last = f64::INFINITY;
        // The line search's memory: the factor the last update's solve started from, ‖r‖ at
        // the last accepted iterates (newest first), and the contraction state before the update.
        let mut from: Option<usize> = None;
        let mut recent = [0.0f64; MEMORY];
        let (mut eta_before, mut last_before) = (self.eta, last);
        for it in 0..self.opts.newton_max_iter {
            let mut merit = self.residual_norm(alpha, b);
            if from.is_some_and(|f| self.opts.line_search && f == self.stats.factorizations) {
                let m0 = recent[..it.min(MEMORY)].iter().copied().fold(0.0, f64::max);
                let mut lambda = 1.0;
                let min_fraction = 0.5f64.powi(MAX_HALVINGS as i32);
                while lambda > min_fraction
                    && !merit
                        .as_ref()
                        .is_ok_and(|&m| m <= (1.0 - ARMIJO * lambda) * m0)
                {
                    // Back from y_old + λ δ to y_old + (λ/2) δ.
                    let back = 0.5 * lambda;
                    for (k, y) in self.y.iter_mut().enumerate() {
                        for d in 0..3 {
                            y[d] -= back * self.update[(3 * k + d, 0)];
                        }
                    }
                    lambda *= 0.5;
                    self.stats.line_search_backtracks += 1;
                    merit = self.residual_norm(alpha, b);
                }
                if lambda < 1.0 {
                    // The update actually taken, for the contraction estimate (its convergence
                    // test, on the full step, had failed; a shortened step never passes one).
                    self.eta = eta_before;
                    bdf2::newton_error(it == 1, lambda * last, last_before, &mut self.eta);
                    last *= lambda;
                }
            }
            recent.copy_within(0..MEMORY - 1, 1);
            recent[0] = merit?;
            let factor = self.precondition(alpha)?;
            self.solve_newton(alpha)?;
            let mut shortened = false;
            if let Some(c) = &self.contact {
                for (k, d) in self.moves.iter_mut().enumerate() {
                    *d = Vector3::from_fn(|p, _| self.delta[(3 * k + p, 0)]);
                }
                let f = c.admissible_fraction(&self.y, &self.moves);
                if f < 1.0 {
                    for v in 0..self.delta.nrows() {
                        self.delta[(v, 0)] *= f;
                    }
                    shortened = true;
                }
            }
            let mut step = 0.0f64;
            for (k, y) in self.y.iter_mut().enumerate() {
                for d in 0..3 {
                    let dv = self.delta[(3 * k + d, 0)];
                    y[d] += dv;
                    step = step.max(dv.abs());
                }
            }
            if self.opts.line_search {
                self.update.copy_from(&self.delta);
            }
            self.stats.newton_iterations += 1;
            if !step.is_finite() {
                return Err(StepFailure::NonFinite);
            }
            // Converged when the step, or the error it leaves behind, is below tol.
            (eta_before, last_before) = (self.eta, last);
            let remaining = bdf2::newton_error(it == 0, step, last, &mut self.eta);
            last = step;
            if !shortened && remaining.min(step) < tol {
                self.error_estimate = self.milne(dt);
                // Rotate the buffers: prev → prev2, x → prev, y → x (no allocation).
                std::mem::swap(&mut self.prev2, &mut self.prev);
                std::mem::swap(&mut self.prev, &mut self.x);
                std::mem::swap(&mut self.x, &mut self.y);
                self.steps.push(dt);
                return Ok(());
            }
            from = Some(factor);
        }
        Err(StepFailure::NoConvergence {
            residual_step: last / self.opts.length,
        })
    }

    /// ‖r(y)‖ at the iterate `y`, with −r(y) formed into `rhs` ([`Self::residual`]): the work
    /// of plain Newton's iteration, so an accepted iterate costs nothing more.
    fn residual_norm(&mut self, alpha: f64, b: &Vector3<f64>) -> Result<f64, StepFailure> {
        self.residual(alpha, b)?;
        Ok(self.rhs.norm_l2())
    }

    /// Forms the Newton right-hand side −r(y) = −α (y − x̂) − M G⁻¹ ∇U(y) at the iterate `y`
    /// into `rhs`, assembling `asm` there for the Jacobian.
    fn residual(&mut self, alpha: f64, b: &Vector3<f64>) -> Result<(), StepFailure> {
        let solid = (self.mesh, &self.mat);
        if !Self::assemble(&mut self.asm, solid, self.contact.as_ref(), &self.y, b) {
            return Err(StepFailure::NonFinite);
        }
        to_column(&self.asm.grad, &mut self.col);
        if let Some(film) = &self.film {
            let col = self
                .col
                .as_mut()
                .col_mut(0)
                .try_as_col_major_mut()
                .expect("contiguous column");
            film.solve_mass(col.as_slice_mut())
                .map_err(|e| StepFailure::LinearSolve(e.to_string()))?;
        }
        matmul(
            self.rhs.as_mut(),
            Accum::Replace,
            as_mobility(&self.mobility, self.film.is_some()),
            self.col.as_ref(),
            -1.0,
            kernel(self.opts.par),
        );
        for (k, (y, xh)) in self.y.iter().zip(&self.xhat).enumerate() {
            for d in 0..3 {
                self.rhs[(3 * k + d, 0)] -= alpha * (y[d] - xh[d]);
            }
        }
        if !(0..self.rhs.nrows()).all(|i| self.rhs[(i, 0)].is_finite()) {
            return Err(StepFailure::NonFinite);
        }
        Ok(())
    }

    /// Milne's local error estimate of the solution `y` of a step `h`, relative to L: the
    /// largest nodal distance from the quadratic predictor, weighted ([`bdf2::milne`]).
    fn milne(&self, h: f64) -> Option<f64> {
        let (h1, h2) = (self.steps.last?, self.steps.before?);
        let ([l0, l1, l2], f) = bdf2::milne(h, h1, h2);
        let far = self
            .y
            .iter()
            .zip(self.x.iter().zip(self.prev.iter().zip(&self.prev2)))
            .map(|(y, (x, (p, q)))| (y - (l0 * x + l1 * p + l2 * q)).norm())
            .fold(0.0, f64::max);
        Some(f * far / self.opts.length)
    }

    /// Starts the solve of (αI + M H) δ = rhs: refactors the preconditioner P if it has gone
    /// stale, and puts δ₀ = P⁻¹ rhs into `delta` (BiCGSTAB's initial guess). Returns the count
    /// of the factor ([`FsiStats::factorizations`]).
    fn precondition(&mut self, alpha: f64) -> Result<usize, StepFailure> {
        let stale = !self.pre.ready || (self.pre.alpha / alpha - 1.0).abs() > 0.25;
        self.fresh = stale;
        if stale {
            self.refactor(alpha)?;
        }
        self.initial_guess(alpha);
        Ok(self.stats.factorizations)
    }

    /// δ₀ = P⁻¹ rhs into `delta`, P rotated to the iterate.
    fn initial_guess(&mut self, alpha: f64) {
        self.pre.track(&self.y);
        let dense = (&self.mobility, &self.single);
        let jac = jacobian(alpha, dense, &self.asm, self.film.as_ref());
        let ident = IdentityPrecond {
            dim: jac.mobility.nrows(),
        };
        let mem = self.mem.get_or_insert_with(|| {
            MemBuffer::new(bicgstab_scratch(
                ident,
                &self.pre,
                &jac,
                1,
                kernel(self.opts.par),
            ))
        });
        self.pre.apply(
            self.delta.as_mut(),
            self.rhs.as_ref(),
            kernel(self.opts.par),
            MemStack::new(mem),
        );
    }

    /// Solves (αI + M H) δ = rhs into `delta` by BiCGSTAB from the guess [`Self::precondition`]
    /// left there, refactoring the preconditioner if it has gone stale.
    fn solve_newton(&mut self, alpha: f64) -> Result<(), StepFailure> {
        let mut fresh = self.fresh;
        loop {
            let dense = (&self.mobility, &self.single);
            let jac = jacobian(alpha, dense, &self.asm, self.film.as_ref());
            let ident = IdentityPrecond {
                dim: jac.mobility.nrows(),
            };
            let mem = self.mem.as_mut().expect("scratch formed with the guess");
            let mut params = BicgParams::default();
            params.initial_guess = InitialGuessStatus::MaybeNonZero;
            params.rel_tolerance = self.opts.krylov_tol;
            params.max_iters = self.opts.krylov_max_iter;
            let result = bicgstab(
                self.delta.as_mut(),
                ident,
                &self.pre,
                &jac,
                self.rhs.as_ref(),
                params,
                |_| {},
                kernel(self.opts.par),
                MemStack::new(mem),
            );
            match result {
                Ok(info) => {
                    self.stats.krylov_iterations += info.iter_count;
                    return Ok(());
                }
                Err(e) if fresh => {
                    return Err(StepFailure::LinearSolve(format!(
                        "BiCGSTAB with a fresh factor: {e:?}"
                    )));
                }
                Err(_) => {
                    self.stats.krylov_iterations += self.opts.krylov_max_iter;
                    self.refactor(alpha)?;
                    fresh = true;
                    self.initial_guess(alpha);
                }
            }
        }
    }

    fn refactor(&mut self, alpha: f64) -> Result<(), StepFailure> {
        let dense = (&self.mobility, &self.single);
        let jac = jacobian(alpha, dense, &self.asm, self.film.as_ref());
        self.pre
            .refactor(&jac, &self.y)
            .map_err(|p| StepFailure::LinearSolve(format!("singular step Jacobian: {p:?}")))?;
        self.stats.factorizations += 1;
        Ok(())
    }
}

/// The step Jacobian αI + M G⁻¹ H over the assembly `asm`, M read from `mobility` and its
/// single-precision copy.
fn jacobian<'s>(
    alpha: f64,
    (mobility, single): (&'s Mat<f64>, &'s Mat<f32>),
    asm: &'s ShellAssembly,
    film: Option<&'s FilmQuadrature>,
) -> Jacobian<'s> {
    Jacobian {
        alpha,
        mobility: as_mobility(mobility, film.is_some()),
        single: as_mobility(single, film.is_some()),
        asm,
        film,
    }
}

/// The mobility M from its storage: the film's collocation matrix is stored transposed.
fn as_mobility<T>(stored: &Mat<T>, transposed: bool) -> MatRef<'_, T> {
    if transposed {
        stored.transpose()
    } else {
        stored.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::design_file::load_design;
    use crate::shell::element::magnetic_moment;
    use crate::shell::mesh::mesh_design;

    /// Swimming is force-free: the forces on the fluid sum to zero, and their moment is the
    /// field's couple on the magnetized film, m × B, at every step (round-off tolerances).
    #[test]
    fn free_swimming_is_force_free_and_torqued_by_the_field() {
        let path =
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("designs/drag-induced.toml");
        let d = load_design(&path, &[]).unwrap();
        let mesh = mesh_design(&d, 0.1 * d.length()).unwrap();
        let mat = ShellMaterial {
            youngs_modulus: d.youngs_modulus(),
            poisson_ratio: d.material.poisson_ratio,
            thickness: d.thickness(),
        };
        let fluid = Stokeslets::free(0.5 * mesh.mean_spacing(), d.viscosity());
        let opts = FsiOptions {
            newton_tol: 1e-8,
            newton_max_iter: 20,
            line_search: true,
            krylov_tol: 1e-8,
            krylov_max_iter: 30,
            length: d.length(),
            par: crate::numerics::parallel::all_threads(),
        };
        let asm = ShellAssembly::new(&mesh).unwrap();
        let mut st = FsiStepper::new(&mesh, mat, asm, fluid, None, opts, mesh.nodes.clone());
        let dt = d.period() / 40.0;
        for k in 1..=8 {
            let b = d.field.value(k as f64 * dt);
            st.step(dt, &b).unwrap();
            let x = st.x.clone();
            let f = st.fluid_forces(&x, &b);
            let scale: f64 = f.iter().map(|v| v.norm()).sum();
            let net: Vector3<f64> = f.iter().sum();
            assert!(net.norm() < 1e-10 * scale, "step {k}: net force {net}");
            let torque: Vector3<f64> = x.iter().zip(&f).map(|(p, fi)| p.cross(fi)).sum();
            let m: Vector3<f64> = mesh
                .triangles
                .iter()
                .zip(&mesh.magnetization)
                .map(|(t, mt)| {
                    magnetic_moment(
                        &t.map(|i| mesh.nodes[i]),
                        &t.map(|i| x[i]),
                        mt,
                        mesh.thickness,
                    )
                })
                .sum();
            let couple = m.cross(&b);
            assert!(
                (torque - couple).norm() < 1e-8 * couple.norm(),
                "step {k}: {torque} vs {couple}"
            );
        }
        assert!(st.stats.factorizations >= 1 && st.stats.newton_iterations >= 8);
    }
}
