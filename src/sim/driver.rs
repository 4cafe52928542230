//! # The drivers shared by both models: the swimming loop and the quasi-static load ramp
//!
//! A model supplies a [`Swimmer`] (its time stepper and what can be read off its state); the
//! driver steps it through the field protocol cycle by cycle in output steps of T/`steps_per_cycle`,
//! each taken in substeps chosen by the local error estimate ([`adaptive_step`]), records the
//! trajectory and body frames, checks for self-contact, tallies the field alignment of the last
//! cycle and classifies the run ([`crate::sim::metrics`]). What only one model offers (the flow
//! it resolves) hooks in through a [`SwimObserver`]. Phase order of one output step: substeps,
//! sample, frame, contact check, observer, alignment.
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
    /// Halvings of a Newton step by a line search.
    pub line_search_backtracks: usize,
}

/// A model's time stepper, as the swim driver sees it.
pub trait Swimmer {
    /// Why a step failed (reported with the diverged status).
    type Failure: std::fmt::Debug;
    /// The state a failed step is rolled back to.
    type Snapshot;
    /// Advances by `dt` [s] to the field `b` [T] at the new time (variable-step BDF2,
    /// [`crate::sim::bdf2`]).
    fn step(&mut self, dt: f64, b: &Vector3<f64>) -> Result<(), Self::Failure>;
    fn snapshot(&self) -> Self::Snapshot;
    fn restore(&mut self, snapshot: &Self::Snapshot);
    /// Largest rotation of a material line since `before` [rad].
    fn turn_since(&self, before: &Self::Snapshot) -> f64;
    /// Local error estimate of the last step relative to L (Milne's device,
    /// [`crate::sim::bdf2::milne`]), if it had the history for one.
    fn error_estimate(&self) -> Option<f64>;
    /// A substep has been accepted.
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
    /// Largest local error estimate of a (sub)step, relative to L.
    pub local_error_tol: f64,
    pub contact_check_every: usize,
    /// Keep swimming after the first self-contact (which the status keeps).
    pub continue_after_contact: bool,
    pub frames_per_cycle: usize,
    pub regimes: Thresholds,
}

/// Step-size control of a run: the substep carried from one output step to the next, and the
/// tallies a run reports.
#[derive(Debug, Clone, Copy)]
pub struct StepControl {
    /// Size of the next substep [s].
    pub h: f64,
    /// Accepted substeps.
    pub substeps: usize,
    /// Rejected substeps (failed, too fast or too coarse), each redone smaller.
    pub rejected: usize,
    /// Largest local error estimate of an accepted substep (relative), if any had one.
    pub max_error: Option<f64>,
}

impl StepControl {
    /// Starting with a substep of `h` [s].
    pub fn new(h: f64) -> Self {
        StepControl {
            h,
            substeps: 0,
            rejected: 0,
            max_error: None,
        }
    }
}

/// Advances from `t0` to `t0 + dt` (an output step) in substeps chosen by the local error.
///
/// A substep is rejected and redone smaller when it fails (Newton, a non-finite state), when it
/// turns a material line by more than `max_turn_per_step` (a fast transient, such as a reversed
/// field flipping the film, is resolved in time instead of jumped across), or when its error
/// estimate ([`Swimmer::error_estimate`]) exceeds `local_error_tol`. After an accepted
/// substep the next is h·min(2, max(0.2, 0.9 (tol/err)^⅓)) (BDF2's error is cubic in h; at most
/// doubling keeps variable-step BDF2 zero-stable), capped at `dt` and cut to land on `t0 + dt`.
/// The smallest substep, `dt`/2^`max_step_halvings`, accepts any turn and error (the last
/// resort); if it fails the state is restored and the first failure returned.
pub fn adaptive_step<S: Swimmer>(
    s: &mut S,
    drive: &Drive,
    t0: f64,
    dt: f64,
    ctl: &Controls,
    sc: &mut StepControl,
) -> Result<(), S::Failure> {
    let start = s.snapshot();
    let h_min = dt / (1u64 << ctl.max_step_halvings) as f64;
    let t_end = t0 + dt;
    let mut t = t0;
    let mut first_err = None;
    let mut h = sc.h.clamp(h_min, dt);
    while t_end - t > 1e-9 * dt {
        let left = t_end - t;
        if h > left * (1.0 - 1e-9) {
            h = left;
        } else if h > 0.5 * left {
            h = 0.5 * left;
        }
        let last_resort = h <= h_min * (1.0 + 1e-9);
        let before = s.snapshot();
        let shrink = match s.step(h, &drive.value(t + h)) {
            Err(e) if last_resort => {
                s.restore(&start);
                return Err(first_err.unwrap_or(e));
            }
            Err(e) => {
                first_err.get_or_insert(e);
                Some(0.5)
            }
            Ok(()) => {
                let turn = s.turn_since(&before);
                let err = s.error_estimate();
                let ratio = err.map(|e| e / ctl.local_error_tol);
                if last_resort || (turn <= ctl.max_turn_per_step && ratio.is_none_or(|r| r <= 1.0))
                {
                    t += h;
                    s.accepted();
                    sc.substeps += 1;
                    if let Some(e) = err {
                        sc.max_error = Some(sc.max_error.map_or(e, |m| m.max(e)));
                    }
                    let grow = ratio.map_or(2.0, |r| (0.9 * r.cbrt().recip()).clamp(0.2, 2.0));
                    sc.h = (h * grow).clamp(h_min, dt);
                    h = sc.h;
                    None
                } else {
                    let by_turn = (0.9 * ctl.max_turn_per_step / turn).min(0.5);
                    let by_err = ratio.map_or(1.0, |r| 0.9 * r.cbrt().recip());
                    Some(by_turn.min(by_err).clamp(0.2, 0.5))
                }
            }
        };
        if let Some(f) = shrink {
            s.restore(&before);
            sc.rejected += 1;
            h = (h * f).max(h_min);
        }
    }
    Ok(())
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
    let mut sc = StepControl::new(dt);
    'cycles: for cycle in 0..run.cycles {
        for i in 0..n {
            let t0 = (cycle * n + i) as f64 * dt;
            let t = t0 + dt;
            if let Err(e) = adaptive_step(swimmer, &drive, t0, dt, ctl, &mut sc) {
                tally.diverged((cycle + 1, t), format!("{e:?}"));
                break 'cycles;
            }
            steps += 1;
            trajectory.push(sample(t, swimmer));
            if run.record_frames && (i + 1) % frame_every == 0 {
                frames.push((t, swimmer.surface()));
            }
            if ((i + 1) % ctl.contact_check_every == 0 || i + 1 == n)
                && tally.contact(swimmer.min_distance(), h, (cycle + 1, t))
                && !ctl.continue_after_contact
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
        substeps: sc.substeps,
        rejected_steps: sc.rejected,
        line_search_backtracks: work.line_search_backtracks,
        max_error_estimate: sc.max_error,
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
