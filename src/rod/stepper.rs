//! # Overdamped implicit time stepping (BDF2, Newton)
//!
//! At every instant elastic + magnetic + viscous forces balance (no inertia):
//! ∂U/∂q(q_{n+1}, t_{n+1}) + D(q*) q̇_{n+1} = 0, with the variable-step second-order backward
//! difference q̇_{n+1} = c₁ (q_{n+1} − q_n) − c₀ (q_n − q_{n−1}) ([`crate::sim::bdf2`]; on
//! rotations, c₁ log(R_{n+1} R_nᵀ) − c₀ log(R_n R_{n−1}ᵀ)), and the drag operator D frozen at the
//! extrapolated state q* (keeps second order and a linear drag in each Newton iteration). The
//! first step uses backward Euler. Every step with two steps of history carries Milne's
//! estimate of its local error. BDF2 is A-stable, so stiff stretching and
//! bending modes impose no step limit; the swimmer is free (no constraint), so it is force-free
//! automatically: internal forces cancel and a uniform field exerts no net force.
//!
//! Phase order of one Newton iteration: conservative terms (energy.rs), then drag (this file),
//! then the linear solve (assembly.rs), then the update of positions and frames.
use crate::numerics::so3::inv_left_jacobian;
use crate::numerics::so3::{exp, log};
use crate::rod::assembly::Assembly;
use crate::rod::body::RodBody;
use crate::rod::drag::{SegmentDrag, segment_drag};
use crate::rod::film_drag::{FilmDrag, FilmWork};
use crate::rod::state::RodState;
use crate::sim::bdf2::{self, StepHistory};
use crate::sim::contact::SelfContact;
use faer::Mat;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Largest rotation of a segment frame in one Newton update [rad]; a longer update is
/// shortened (the rotations' linearization holds for small turns).
const MAX_TURN: f64 = 0.25;

/// Why a step failed.
#[derive(Debug, Clone, PartialEq)]
pub enum StepFailure {
    NoConvergence,
    LinearSolve(String),
    NonFinite,
}

/// What BDF2 and its error estimate need of the past: q_{n−1}, the node positions of q_{n−2},
/// the frame turns log(R_n R_{n−1}ᵀ) and log(R_{n−1} R_{n−2}ᵀ), and the step sizes.
#[derive(Debug, Clone)]
pub struct History {
    prev: Option<RodState>,
    prev2_x: Vec<Vector3<f64>>,
    rot_step: Vec<Vector3<f64>>,
    rot_step2: Vec<Vector3<f64>>,
    steps: StepHistory,
}

/// Implicit stepper holding the history it needs and its workspace.
pub struct Stepper<'a> {
    body: &'a RodBody,
    asm: Assembly,
    /// Current state q_n.
    pub state: RodState,
    /// The past behind `state`.
    pub history: History,
    /// Local error estimate of the last step (position relative to L, or frame turn [rad],
    /// whichever is larger), if it had two steps of history.
    pub error_estimate: Option<f64>,
    /// RFT's drag of each segment, frozen at the step's predictor (unused with `film`).
    drag: Vec<SegmentDrag>,
    /// The film hydrodynamics, if the drag is non-local.
    film: Option<Film<'a>>,
    delta: Vec<Vector3<f64>>,
    newton_tol: f64,
    max_iter: usize,
    /// Newton iterations of the last step.
    pub last_iterations: usize,
    /// Net force and torque (about the origin) that the fluid exerted in the last step [N, N·m].
    pub fluid_force: (Vector3<f64>, Vector3<f64>),
    /// Force and torque scales E I / L² and E I / L of the residual [N, N·m].
    ref_load: (f64, f64),
    /// Largest position and rotation components of the last Newton update.
    last_update: (f64, f64),
    /// Newton's contraction η = θ/(1 − θ) at the last iteration that measured one.
    eta: Option<f64>,
    /// The self-contact barrier between the centreline nodes.
    contact: Option<SelfContact>,
    /// Each frame's R_{n−2} in the chart R ↦ log(R R_nᵀ), log(exp(−dₙ₋₁) exp(−dₙ)), when the
    /// step's predictor is quadratic: its error estimate needs the same values.
    before: Vec<Vector3<f64>>,
}

/// The film hydrodynamics of a stepper: the carried mesh, its workspace, and its resistance over
/// the carrying blocks frozen at the step's predictor ([`FilmDrag::resistance`]).
struct Film<'a> {
    drag: &'a FilmDrag,
    work: FilmWork,
    resistance: Mat<f64>,
}

/// R_{n−2} of a frame in the chart R ↦ log(R R_nᵀ), from its last two turns dₙ = log(R_n R_{n−1}ᵀ)
/// (`d1`) and dₙ₋₁ (`d2`): log(exp(−dₙ₋₁) exp(−dₙ)).
fn turn_before(d1: &Vector3<f64>, d2: &Vector3<f64>) -> Vector3<f64> {
    log(&(exp(&-d2) * exp(&-d1)))
}

/// Coefficients of q̇ ≈ c1 (q − q_n) − c0 (q_n − q_{n−1}).
#[derive(Clone, Copy)]
struct Scheme {
    c1: f64,
    c0: f64,
}

impl<'a> Stepper<'a> {
    /// A stepper starting from `state`.
    pub fn new(
        body: &'a RodBody,
        state: RodState,
        newton_tol: f64,
        max_iter: usize,
    ) -> Result<Self, StepFailure> {
        let asm = Assembly::new(body);
        let nb = asm.n_blocks();
        Ok(Stepper {
            body,
            asm,
            history: History {
                prev: None,
                prev2_x: Vec::new(),
                rot_step: vec![Vector3::zeros(); body.segs.len()],
                rot_step2: vec![Vector3::zeros(); body.segs.len()],
                steps: StepHistory::default(),
            },
            error_estimate: None,
            state,
            drag: Vec::new(),
            film: None,
            delta: vec![Vector3::zeros(); nb],
            newton_tol,
            max_iter,
            last_iterations: 0,
            fluid_force: (Vector3::zeros(), Vector3::zeros()),
            last_update: (f64::INFINITY, f64::INFINITY),
            eta: None,
            contact: None,
            before: Vec::new(),
            ref_load: {
                let ei = body
                    .segs
                    .iter()
                    .map(|s| s.bend.y)
                    .fold(f64::INFINITY, f64::min);
                (ei / body.length.powi(2), ei / body.length)
            },
        })
    }

    /// Adds the self-contact barrier between the centreline nodes.
    pub fn with_contact(mut self, contact: SelfContact) -> Self {
        self.contact = Some(contact);
        self
    }

    /// Takes the drag from the film hydrodynamics `film` instead of RFT.
    pub fn with_film(mut self, film: &'a FilmDrag) -> Self {
        self.film = Some(Film {
            drag: film,
            work: film.work(),
            resistance: Mat::zeros(0, 0),
        });
        self
    }

    /// Marks node `k` as prescribed (moved by the caller, not by the solver).
    pub fn fix_node(&mut self, k: usize) {
        self.asm.fixed[k] = true;
    }

    /// Clamps a segment's frame (see [`crate::rod::model::clamp_anchor`]).
    pub fn anchor(&mut self, anchor: crate::rod::assembly::Anchor) {
        self.asm.anchors.push(anchor);
    }

    fn freeze_drag(&mut self, predictor: &RodState) -> Result<(), StepFailure> {
        match &mut self.film {
            None => self.drag = segment_drag(self.body, predictor),
            Some(f) => {
                f.resistance = f
                    .drag
                    .resistance(predictor, &mut f.work)
                    .map_err(StepFailure::LinearSolve)?
            }
        }
        Ok(())
    }

    /// Advances from t_n to `t_new` = t_n + `dt` in field `b` [T] at `t_new`. With `bdf2` false (or
    /// no history) it takes a backward-Euler step. Prescribed blocks must already hold their new
    /// values in `target` (pass `None` to keep the current values).
    pub fn step(
        &mut self,
        dt: f64,
        b: &Vector3<f64>,
        bdf2: bool,
        target: Option<&RodState>,
    ) -> Result<(), StepFailure> {
        let h1 = self.history.steps.last.filter(|_| bdf2);
        let (c1, c0) = bdf2::coefficients(dt, h1);
        let scheme = Scheme { c1, c0 };
        let qn = self.state.clone();
        self.before.clear();
        // Predictor: the quadratic through the last three states (frames in the chart
        // R ↦ log(R R_nᵀ), as in `milne`), the line through two after a start, or the current
        // state; shortened so that no contact pair jumps its gap. The drag is frozen there.
        let h = &self.history;
        let mut q = match (
            &h.prev,
            h1,
            h.steps.before.filter(|_| !h.prev2_x.is_empty()),
        ) {
            (Some(p), Some(h1), h2) => {
                let [l0, l1, l2] = bdf2::predictor(dt, Some(h1), h2);
                let quadratic = h2.is_some();
                let mut dx: Vec<_> = (0..qn.x.len())
                    .map(|i| {
                        let pp = if quadratic { h.prev2_x[i] } else { p.x[i] };
                        qn.x[i] * (l0 - 1.0) + p.x[i] * l1 + pp * l2
                    })
                    .collect();
                if quadratic {
                    let turns = h.rot_step.iter().zip(&h.rot_step2);
                    self.before
                        .extend(turns.map(|(d1, d2)| turn_before(d1, d2)));
                }
                let mut turn: Vec<_> = h
                    .rot_step
                    .iter()
                    .enumerate()
                    .map(|(e, d1)| match quadratic {
                        true => -d1 * l1 + self.before[e] * l2,
                        false => -d1 * l1,
                    })
                    .collect();
                if let Some(c) = &self.contact {
                    let f = c.admissible_fraction(&qn.x, &dx);
                    dx.iter_mut().chain(turn.iter_mut()).for_each(|d| *d *= f);
                }
                RodState {
                    x: qn.x.iter().zip(&dx).map(|(a, d)| a + d).collect(),
                    r: qn.r.iter().zip(&turn).map(|(r, t)| exp(t) * r).collect(),
                }
            }
            _ => qn.clone(),
        };
        self.freeze_drag(&q)?;
        if let Some(tg) = target {
            for (i, fixed) in self.asm.fixed.iter().enumerate() {
                if *fixed {
                    if i < q.x.len() {
                        q.x[i] = tg.x[i];
                    } else {
                        q.r[i - q.x.len()] = tg.r[i - q.x.len()];
                    }
                }
            }
        }
        let prev_x = self
            .history
            .prev
            .as_ref()
            .filter(|_| h1.is_some())
            .map(|p| p.x.clone());
        let nn = q.x.len();
        let tol_x = self.newton_tol * self.body.length;
        let mut prev_res = f64::INFINITY;
        let mut prev_update = f64::INFINITY;
        for it in 0..self.max_iter {
            self.asm.conservative(self.body, &q, b);
            if let Some(c) = &self.contact
                && !self.asm.add_contact(c, &q.x)
            {
                return Err(StepFailure::NonFinite);
            }
            self.add_drag(&q, &qn, prev_x.as_deref(), scheme, nn);
            let (rf, rt) = self.asm.residual_norms();
            let res = (rf / self.ref_load.0).max(rt / self.ref_load.1);
            // Converged: the residual is negligible, or at its round-off floor (it no longer
            // falls although the last update was tiny).
            if it > 0
                && (res < self.newton_tol || res > 0.25 * prev_res)
                && self.last_update < (1e3 * tol_x, 1e3 * self.newton_tol)
            {
                self.accept(q, qn, prev_x.as_deref(), scheme, dt, it);
                return Ok(());
            }
            prev_res = res;
            self.asm
                .solve(&mut self.delta)
                .map_err(|e| StepFailure::LinearSolve(e.to_string()))?;
            let turn = self.delta[nn..]
                .iter()
                .map(|d| d.norm())
                .fold(0.0, f64::max);
            let mut scale = if turn > MAX_TURN {
                MAX_TURN / turn
            } else {
                1.0
            };
            if let Some(c) = &self.contact {
                let dx: Vec<_> = self.delta[..nn].iter().map(|d| d * scale).collect();
                scale *= c.admissible_fraction(&q.x, &dx);
            }
            let shortened = scale < 1.0;
            if shortened {
                self.delta.iter_mut().for_each(|d| *d *= scale);
            }
            q.update(&self.delta);
            if !q.is_finite() {
                return Err(StepFailure::NonFinite);
            }
            let dx = self.delta[..nn]
                .iter()
                .map(|d| d.amax())
                .fold(0.0, f64::max);
            let dr = self.delta[nn..]
                .iter()
                .map(|d| d.amax())
                .fold(0.0, f64::max);
            self.last_update = (dx, dr);
            // The update relative to the tolerances, and the error it leaves behind.
            let update = (dx / tol_x).max(dr / self.newton_tol);
            let remaining = bdf2::newton_error(it == 0, update, prev_update, &mut self.eta);
            prev_update = update;
            if !shortened && remaining.min(update) < 1.0 {
                self.accept(q, qn, prev_x.as_deref(), scheme, dt, it + 1);
                return Ok(());
            }
        }
        Err(StepFailure::NoConvergence)
    }

    fn accept(
        &mut self,
        mut q: RodState,
        qn: RodState,
        prev_x: Option<&[Vector3<f64>]>,
        scheme: Scheme,
        dt: f64,
        iterations: usize,
    ) {
        self.last_iterations = iterations;
        self.fluid_force = self.fluid_load(&q, &qn, prev_x, scheme);
        q.renormalize();
        let turn: Vec<_> =
            q.r.iter()
                .zip(&qn.r)
                .map(|(r, rn)| log(&(r * rn.transpose())))
                .collect();
        if prev_x.is_none() {
            self.history.steps = StepHistory::default();
        }
        self.error_estimate = self.milne(&q, &qn, &turn, dt);
        let h = &mut self.history;
        h.rot_step2 = std::mem::replace(&mut h.rot_step, turn);
        h.prev2_x = h.prev.take().map(|p| p.x).unwrap_or_default();
        h.prev = Some(qn);
        h.steps.push(dt);
        self.state = q;
    }

    /// Milne's local error estimate ([`bdf2::milne`]) of the step `dt` from `qn` to `q`, whose
    /// frames turned by `turn`: the largest distance of a node from the quadratic predictor
    /// relative to L, or of a frame from it [rad] (in the chart R ↦ log(R R_nᵀ), where R_{n−1}
    /// sits at −dₙ and R_{n−2} at log(exp(−dₙ₋₁) exp(−dₙ))).
    fn milne(&self, q: &RodState, qn: &RodState, turn: &[Vector3<f64>], dt: f64) -> Option<f64> {
        let h = &self.history;
        let (h1, h2) = (h.steps.last?, h.steps.before?);
        let prev = h.prev.as_ref()?;
        let ([l0, l1, l2], f) = bdf2::milne(dt, h1, h2);
        let far_x =
            q.x.iter()
                .zip(qn.x.iter().zip(prev.x.iter().zip(&h.prev2_x)))
                .map(|(y, (x, (p, pp)))| (y - (x * l0 + p * l1 + pp * l2)).norm())
                .fold(0.0, f64::max);
        let far_r = turn
            .iter()
            .zip(h.rot_step.iter().zip(&h.rot_step2))
            .enumerate()
            .map(|(e, (t, (d1, d2)))| {
                let before = self
                    .before
                    .get(e)
                    .map_or_else(|| turn_before(d1, d2), |b| *b);
                (t - (-d1 * l1 + before * l2)).norm()
            })
            .fold(0.0, f64::max);
        Some(f * (far_x / self.body.length).max(far_r))
    }

    fn velocity(
        x: &Vector3<f64>,
        xn: &Vector3<f64>,
        xp: Option<&Vector3<f64>>,
        s: Scheme,
    ) -> Vector3<f64> {
        let hist = xp.map_or(Vector3::zeros(), |p| xn - p);
        (x - xn) * s.c1 - hist * s.c0
    }

    fn spin_rate(
        &self,
        r: &Rotation3<f64>,
        rn: &Rotation3<f64>,
        e: usize,
        s: Scheme,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let theta = log(&(r * rn.transpose()));
        (theta * s.c1 - self.history.rot_step[e] * s.c0, theta)
    }

    fn add_drag(
        &mut self,
        q: &RodState,
        qn: &RodState,
        prev_x: Option<&[Vector3<f64>]>,
        s: Scheme,
        nn: usize,
    ) {
        if let Some(film) = &self.film {
            let (r, blocks) = (&film.resistance, film.drag.blocks());
            let (v, theta) = self.rates(q, qn, prev_x, s, blocks);
            let rv = r * &v;
            let nb = self.asm.n_blocks();
            // ∂(rate of block b)/∂(its unknown): c1 for a node, c1 J_l⁻¹(θ) for a frame.
            let dv: Vec<Matrix3<f64>> = blocks
                .iter()
                .map(|&b| match b.checked_sub(nn) {
                    None => Matrix3::identity() * s.c1,
                    Some(e) => inv_left_jacobian(&theta[e]) * s.c1,
                })
                .collect();
            let dense = self
                .asm
                .dense
                .get_or_insert_with(|| Mat::zeros(3 * nb, 3 * nb));
            for (i, &bi) in blocks.iter().enumerate() {
                self.asm.grad[bi] +=
                    Vector3::new(rv[(3 * i, 0)], rv[(3 * i + 1, 0)], rv[(3 * i + 2, 0)]);
                for (j, (&bj, d)) in blocks.iter().zip(&dv).enumerate() {
                    let rij = Matrix3::from_fn(|a, b| r[(3 * i + a, 3 * j + b)]) * d;
                    for a in 0..3 {
                        for b in 0..3 {
                            dense[(3 * bi + a, 3 * bj + b)] = rij[(a, b)];
                        }
                    }
                }
            }
            return;
        }
        for (e, seg) in self.body.segs.iter().enumerate() {
            let (a, b) = (seg.a, seg.b);
            let va = Self::velocity(&q.x[a], &qn.x[a], prev_x.map(|p| &p[a]), s);
            let vb = Self::velocity(&q.x[b], &qn.x[b], prev_x.map(|p| &p[b]), s);
            let (omega, theta) = self.spin_rate(&q.r[e], &qn.r[e], e, s);
            let lin = self.drag[e].linearize(&((va + vb) * 0.5), &omega, &theta, s.c1);
            self.asm.grad[a] -= lin.force * 0.5;
            self.asm.grad[b] -= lin.force * 0.5;
            self.asm.grad[nn + e] -= lin.torque;
            for (i, j) in [(a, a), (a, b), (b, a), (b, b)] {
                self.asm.add_hess(i, j, &lin.node_node);
            }
            for i in [a, b] {
                self.asm.add_hess(i, nn + e, &lin.node_seg);
                self.asm.add_hess(nn + e, i, &lin.seg_node);
            }
            self.asm.add_hess(nn + e, nn + e, &lin.seg_seg);
        }
    }

    /// The rates of `blocks` (node velocities, segment spin rates) as one column, and every
    /// segment's rotation increment θ = log(R Rₙᵀ).
    fn rates(
        &self,
        q: &RodState,
        qn: &RodState,
        prev_x: Option<&[Vector3<f64>]>,
        s: Scheme,
        blocks: &[usize],
    ) -> (Mat<f64>, Vec<Vector3<f64>>) {
        let nn = q.x.len();
        let spins: Vec<_> = (0..q.r.len())
            .map(|e| self.spin_rate(&q.r[e], &qn.r[e], e, s))
            .collect();
        let mut v = Mat::zeros(3 * blocks.len(), 1);
        for (k, &b) in blocks.iter().enumerate() {
            let vb = match b.checked_sub(nn) {
                None => Self::velocity(&q.x[b], &qn.x[b], prev_x.map(|p| &p[b]), s),
                Some(e) => spins[e].0,
            };
            for c in 0..3 {
                v[(3 * k + c, 0)] = vb[c];
            }
        }
        (v, spins.into_iter().map(|(_, theta)| theta).collect())
    }

    fn fluid_load(
        &self,
        q: &RodState,
        qn: &RodState,
        prev_x: Option<&[Vector3<f64>]>,
        s: Scheme,
    ) -> (Vector3<f64>, Vector3<f64>) {
        if let Some(film) = &self.film {
            let (v, _) = self.rates(q, qn, prev_x, s, film.drag.blocks());
            let load: Vec<f64> = (&film.resistance * &v).col(0).iter().map(|x| -x).collect();
            return film.drag.net_load(q, &load, &Vector3::zeros());
        }
        let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
        for (e, seg) in self.body.segs.iter().enumerate() {
            let va = Self::velocity(&q.x[seg.a], &qn.x[seg.a], prev_x.map(|p| &p[seg.a]), s);
            let vb = Self::velocity(&q.x[seg.b], &qn.x[seg.b], prev_x.map(|p| &p[seg.b]), s);
            let (omega, _) = self.spin_rate(&q.r[e], &qn.r[e], e, s);
            let (f, tq) = self.drag[e].load(&((va + vb) * 0.5), &omega);
            let mid = (q.x[seg.a] + q.x[seg.b]) * 0.5;
            force += f;
            torque += mid.cross(&f) + tq;
        }
        (force, torque)
    }
}
