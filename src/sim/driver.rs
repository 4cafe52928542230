//! # The drivers shared by both models: the swimming loop and the quasi-static load ramp
//!
//! A model supplies a [`Swimmer`] (its time stepper and what can be read off its state); the
//! driver steps it through the field protocol cycle by cycle, retries a failed or too fast
//! step as 2^m substeps (m = 1 … `max_step_halvings`), records the trajectory and body
//! frames, checks for self-contact, tallies the field alignment of the last cycle and classifies the run
//! ([`crate::sim::metrics`]). What only one model offers (the flow it resolves) hooks in through
//! a [`SwimObserver`]. Phase order of one step: step (with retries), sample, frame, contact
//! check, observer, alignment.
use crate::design::Design;
use crate::sim::metrics::Thresholds;
use crate::sim::{Drive, RunOptions, Sample, SimError, SimOutcome, Surface, Tally};
use nalgebra::{UnitQuaternion, Vector3};

/// Solver work of a run so far.
#[derive(Debug, Clone, Copy, Default)]
pub struct Work {
    pub newton_iterations: usize,
    pub krylov_iterations: usize,
    /// Dense factorizations of the step Jacobian.
    pub factorizations: usize,
}

/// A model's time stepper, as the swim driver sees it.
pub trait Swimmer {
    /// Why a step failed (reported with the diverged status).
    type Failure: std::fmt::Debug;
    /// The state a failed step is rolled back to.
    type Snapshot;
    /// Advances by `dt` [s] to the field `b` [T] at the new time; `retry` marks the substeps of
    /// a step being retried.
    fn step(&mut self, dt: f64, b: &Vector3<f64>, retry: bool) -> Result<(), Self::Failure>;
    fn snapshot(&self) -> Self::Snapshot;
    fn restore(&mut self, snapshot: &Self::Snapshot);
    /// Largest rotation of a material line since `before` [rad].
    fn turn_since(&self, before: &Self::Snapshot) -> f64;
    /// Forgets the step history, so that the next step is one-step (backward Euler).
    fn reset_history(&mut self);
    /// A step, retries included, has been taken.
    fn accepted(&mut self) {}
    /// Material centroid [m].
    fn centroid(&self) -> Vector3<f64>;
    /// Orientation of the body.
    fn orientation(&self) -> UnitQuaternion<f64>;
    /// Smallest distance between non-adjacent parts [m].
    fn min_distance(&self) -> f64;
    /// Net magnetic moment [A m²].
    fn net_moment(&self) -> Vector3<f64>;
    /// The body surface, for output.
    fn surface(&self) -> Surface;
    /// Solver work so far.
    fn work(&self) -> Work;
}

/// What a model adds to a run (the driver calls it; `()` adds nothing).
pub trait SwimObserver<S: ?Sized> {
    /// After step `step` (1-based) of the last cycle, at time `t`, unless the run stopped there.
    fn last_cycle_step(&mut self, _swimmer: &mut S, _step: usize, _t: f64, _drive: &Drive) {}
}

impl<S: ?Sized> SwimObserver<S> for () {}

/// The driver's controls, from the model's settings.
#[derive(Debug, Clone, Copy)]
pub struct Controls {
    pub steps_per_cycle: usize,
    pub max_step_halvings: usize,
    /// Largest rotation of a material line in one (sub)step [rad].
    pub max_turn_per_step: f64,
    pub contact_check_every: usize,
    pub frames_per_cycle: usize,
    pub regimes: Thresholds,
}

/// One step of `dt` from `t0`, retried as 2^m substeps (m = 1 … `max_step_halvings`) from the
/// same state, without history, after a failure or when a (sub)step turned a material line by
/// more than `max_turn_per_step` (a fast transient, such as a reversed field flipping the
/// film, is resolved in time instead of jumped across). The last level accepts any turn; the
/// state is restored if every level fails.
pub fn robust_step<S: Swimmer>(
    s: &mut S,
    drive: &Drive,
    t0: f64,
    dt: f64,
    ctl: &Controls,
) -> Result<(), S::Failure> {
    let start = s.snapshot();
    let last = ctl.max_step_halvings;
    let mut first_err = None;
    for m in 0..last {
        match level(s, &start, drive, t0, dt, m, ctl.max_turn_per_step) {
            Ok(true) => return Ok(()),
            Ok(false) => {}
            Err(e) => {
                first_err.get_or_insert(e);
            }
        }
    }
    match level(s, &start, drive, t0, dt, last, f64::INFINITY) {
        Ok(_) => Ok(()),
        Err(e) => {
            s.restore(&start);
            Err(first_err.unwrap_or(e))
        }
    }
}

/// Level `m` of [`robust_step`]: 2^m substeps from `start` (without history for m > 0); false
/// as soon as one turns a material line by more than `max_turn`.
fn level<S: Swimmer>(
    s: &mut S,
    start: &S::Snapshot,
    drive: &Drive,
    t0: f64,
    dt: f64,
    m: usize,
    max_turn: f64,
) -> Result<bool, S::Failure> {
    if m > 0 {
        s.restore(start);
        s.reset_history();
    }
    let n = 1usize << m;
    let h = dt / n as f64;
    let mut before = None;
    for k in 1..=n {
        s.step(h, &drive.value(t0 + h * k as f64), m > 0)?;
        if max_turn.is_finite() {
            if s.turn_since(before.as_ref().unwrap_or(start)) > max_turn {
                return Ok(false);
            }
            if k < n {
                before = Some(s.snapshot());
            }
        }
    }
    if m > 0 {
        s.reset_history();
    }
    Ok(true)
}

/// Swims `design` with `swimmer` under its field protocol for `run.cycles` cycles.
pub fn swim<S: Swimmer>(
    swimmer: &mut S,
    design: &Design,
    run: &RunOptions,
    ctl: &Controls,
    observer: &mut dyn SwimObserver<S>,
) -> SimOutcome {
    let drive = Drive::new(design, run);
    let n = ctl.steps_per_cycle;
    let dt = design.period() / n as f64;
    let h = design.thickness();
    let frame_every = (n / ctl.frames_per_cycle).max(1);
    let sample = |t: f64, s: &S| {
        let (c, o) = (s.centroid(), s.orientation());
        Sample {
            t,
            centroid: [c.x, c.y, c.z],
            orientation: [o.w, o.i, o.j, o.k],
        }
    };
    let mut trajectory = vec![sample(0.0, swimmer)];
    let mut frames = Vec::new();
    if run.record_frames {
        frames.push((0.0, swimmer.surface()));
    }
    let mut tally = Tally::new(trajectory[0].centroid[0], swimmer.min_distance());
    let mut steps = 0usize;
    'cycles: for cycle in 0..run.cycles {
        for i in 0..n {
            let t0 = (cycle * n + i) as f64 * dt;
            let t = t0 + dt;
            if let Err(e) = robust_step(swimmer, &drive, t0, dt, ctl) {
                tally.diverged((cycle + 1, t), format!("{e:?}"));
                break 'cycles;
            }
            swimmer.accepted();
            steps += 1;
            trajectory.push(sample(t, swimmer));
            if run.record_frames && (i + 1) % frame_every == 0 {
                frames.push((t, swimmer.surface()));
            }
            if ((i + 1) % ctl.contact_check_every == 0 || i + 1 == n)
                && tally.contact(swimmer.min_distance(), h, (cycle + 1, t))
            {
                break 'cycles;
            }
            if cycle + 1 == run.cycles {
                observer.last_cycle_step(swimmer, i + 1, t, &drive);
                tally.alignment(&swimmer.net_moment(), &drive.value(t));
            }
        }
        tally.cycle_end(swimmer.centroid().x);
    }
    let (metrics, status, at, detail) = tally.finish(
        h,
        design.l_bar(),
        design.frequency(),
        run.cycles,
        ctl.regimes,
    );
    let work = swimmer.work();
    let per_step = |k: usize| k as f64 / steps.max(1) as f64;
    SimOutcome {
        status,
        status_at: at,
        status_detail: detail,
        metrics,
        steps,
        mean_newton_iterations: per_step(work.newton_iterations),
        trajectory,
        frames,
        final_flow: None,
        flow_samples: Vec::new(),
        mean_krylov_iterations: per_step(work.krylov_iterations),
        factorizations: work.factorizations,
    }
}

/// Quasi-static loading in steps of the load parameter of at most `max_step` (at least 1 and
/// at most 400 of them), so that the solution follows the branch connected to the unloaded
/// state (and snaps where that branch ends), as a slowly increased field would. `solve` takes
/// the load fraction k/steps, solves from the last equilibrium and returns whether it
/// converged and its iterations; the ramp stops at the first failure. Returns (converged,
/// iterations).
pub fn load_ramp(
    q_load: f64,
    max_step: f64,
    mut solve: impl FnMut(f64) -> Result<(bool, usize), SimError>,
) -> Result<(bool, usize), SimError> {
    let ramps = ((q_load / max_step).ceil() as usize).clamp(1, 400);
    let mut iterations = 0;
    for k in 1..=ramps {
        let (converged, its) = solve(k as f64 / ramps as f64)?;
        iterations += its;
        if !converged {
            return Ok((false, iterations));
        }
    }
    Ok((true, iterations))
}
