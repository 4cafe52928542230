//! The simulator interface shared by the surrogate and the full model, and what a run reports.
//!
//! Every command (simulate, deform, resistance, and later sweep, stability, optimize, verify)
//! talks to a [`Simulator`], so it can run on either model and compare them.
pub mod bdf2;
pub mod contact;
pub mod driver;
pub mod imperfection;
pub mod metrics;
pub mod report;
pub mod surface;

use crate::design::Design;
use crate::design::FieldSpec;
use crate::design::Part;
use crate::error::InputError;
use crate::numerics::parallel::{Par, all_threads};
use nalgebra::{Matrix6, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

pub use imperfection::Imperfection;
pub use metrics::{SwimMetrics, Tally, classify};
pub use report::run_summary;
pub use surface::Surface;

/// What the caller wants from a swimming run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Field periods to simulate.
    pub cycles: usize,
    /// Keep body snapshots (for VTK output).
    pub record_frames: bool,
    /// Rigid rotation applied to the undeformed body at t = 0 (initial tilt).
    pub initial_rotation: Rotation3<f64>,
    /// Keep the flow at the end of the run (models that resolve the flow).
    pub flow_at_end: bool,
    /// Keep the node positions and the forces on the fluid at this many evenly spaced instants
    /// of the last cycle (models that resolve the flow), for flow fields and flow rates.
    pub flow_frames: Option<usize>,
    /// Reverse the swimming direction from the start of this cycle on (0-based: 2 reverses
    /// after two cycles), by `reversal`.
    pub reverse_at_cycle: Option<usize>,
    /// How the field reverses the swimmer.
    pub reversal: ReversalProtocol,
    /// Periods the field takes to turn over ([`ReversalProtocol::TurnOver`]; at least 1).
    pub turn_over_cycles: usize,
    /// Parallelism of the run's kernels: all threads for a single run, [`Par::Seq`] for a run
    /// inside a parallel loop ([`crate::numerics::parallel`]).
    pub par: Par,
}

/// How a run reverses the swimming direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ReversalProtocol {
    /// The field protocol is reversed on the fly ([`FieldSpec::reversed`]).
    #[default]
    OnTheFly,
    /// The paper's protocol for its anguilliform swimmer: the field is held along the film's net
    /// remanent moment for one period, turned over by 180° about y (about z if the moment lies
    /// along y) at a steady rate over the next [`RunOptions::turn_over_cycles`] periods, and
    /// the design's protocol then resumes, that many periods and one late. The film follows the
    /// field round and faces the other way; under a field without a preferred direction (an
    /// oscillation) it then swims back.
    TurnOver,
}

/// Direction of a design's net remanent moment in the body frame: the mean magnetization
/// along the film's base (midpoint rule, 400 points); `None` if it vanishes (below 1e-6 of the
/// remanent magnetization).
pub fn net_moment_direction(design: &Design) -> Option<Vector3<f64>> {
    let m0 = design.remanent_magnetization();
    let n = 400;
    let mean: Vector3<f64> = (0..n)
        .map(|k| {
            let s = (k as f64 + 0.5) / n as f64;
            design.magnetization.at(s, Part::Base, m0)
        })
        .sum::<Vector3<f64>>()
        / n as f64;
    (mean.norm() > 1e-6 * m0).then(|| mean.normalize())
}

/// The turn-over of [`ReversalProtocol::TurnOver`]: the moment's direction, the axis it is
/// turned about, the field [T] and the period [s].
#[derive(Debug, Clone, Copy)]
struct TurnOver {
    moment: Vector3<f64>,
    axis: nalgebra::Unit<Vector3<f64>>,
    field: f64,
    period: f64,
    /// Periods the turn takes.
    cycles: f64,
}

/// The field a run applies: the design's protocol, reversed from
/// [`RunOptions::reverse_at_cycle`] on by [`RunOptions::reversal`].
#[derive(Debug, Clone)]
pub struct Drive {
    forward: FieldSpec,
    reversed: FieldSpec,
    switch_at: f64,
    turn_over: Option<TurnOver>,
}

impl Drive {
    /// The drive of `run`; a turn-over of a design without a net moment aligns with x.
    pub fn new(design: &Design, run: &RunOptions) -> Self {
        let turn_over = (run.reversal == ReversalProtocol::TurnOver).then(|| {
            let moment = net_moment_direction(design).unwrap_or_else(Vector3::x);
            let axis = if moment.y.abs() > 0.9 {
                Vector3::z_axis()
            } else {
                Vector3::y_axis()
            };
            TurnOver {
                moment,
                axis,
                field: design.field.amplitude_mt * 1e-3,
                period: design.period(),
                cycles: run.turn_over_cycles.max(1) as f64,
            }
        });
        Drive {
            forward: design.field.clone(),
            reversed: design.field.reversed(),
            switch_at: run
                .reverse_at_cycle
                .map_or(f64::INFINITY, |k| k as f64 * design.period()),
            turn_over,
        }
    }

    /// B(t) [T]; a step ending exactly at the switch still sees the forward protocol.
    pub fn value(&self, t: f64) -> Vector3<f64> {
        if t <= self.switch_at * (1.0 + 1e-12) {
            return self.forward.value(t);
        }
        let Some(turn) = &self.turn_over else {
            return self.reversed.value(t);
        };
        let tau = (t - self.switch_at) / turn.period;
        if tau <= 1.0 {
            turn.moment * turn.field
        } else if tau <= 1.0 + turn.cycles {
            let angle = std::f64::consts::PI * (tau - 1.0) / turn.cycles;
            Rotation3::from_axis_angle(&turn.axis, angle) * turn.moment * turn.field
        } else {
            self.forward.value(t - (1.0 + turn.cycles) * turn.period)
        }
    }
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            cycles: 5,
            record_frames: false,
            initial_rotation: Rotation3::identity(),
            flow_at_end: false,
            reverse_at_cycle: None,
            reversal: ReversalProtocol::OnTheFly,
            turn_over_cycles: 1,
            flow_frames: None,
            par: all_threads(),
        }
    }
}

/// Outcome of a run: numerical trouble and physical regimes are statuses, not errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SimStatus {
    /// Periodic: the last two cycles agree within tolerance.
    Steady,
    /// Not periodic yet within the cycle budget.
    Unsteady,
    /// Non-adjacent parts came closer than the film thickness (run stopped there).
    SelfContact,
    /// No net propulsion: the body does not follow the field.
    Floppy,
    /// The time stepper failed even with reduced steps, or produced a non-finite state.
    Diverged,
}

impl SimStatus {
    /// Lower-case name used in JSON and CSV.
    pub fn as_str(&self) -> &'static str {
        match self {
            SimStatus::Steady => "steady",
            SimStatus::Unsteady => "unsteady",
            SimStatus::SelfContact => "self_contact",
            SimStatus::Floppy => "floppy",
            SimStatus::Diverged => "diverged",
        }
    }

    /// The film swims: steady or unsteady.
    pub fn swims(self) -> bool {
        matches!(self, SimStatus::Steady | SimStatus::Unsteady)
    }

    /// The run stopped before its last cycle (self-contact or divergence).
    pub fn stopped_early(self) -> bool {
        matches!(self, SimStatus::SelfContact | SimStatus::Diverged)
    }
}

impl std::fmt::Display for SimStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

impl PartialEq<&str> for SimStatus {
    fn eq(&self, name: &&str) -> bool {
        self.as_str() == *name
    }
}

/// Whether a static solve reached equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DeformStatus {
    Converged,
    NotConverged,
}

impl DeformStatus {
    pub fn from_converged(converged: bool) -> Self {
        if converged {
            DeformStatus::Converged
        } else {
            DeformStatus::NotConverged
        }
    }
}

impl DeformStatus {
    /// Lower-case name used in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            DeformStatus::Converged => "converged",
            DeformStatus::NotConverged => "not_converged",
        }
    }
}

impl std::fmt::Display for DeformStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

impl PartialEq<&str> for DeformStatus {
    fn eq(&self, name: &&str) -> bool {
        self.as_str() == *name
    }
}

/// One recorded instant of a swimming run.
#[derive(Debug, Clone, Serialize)]
pub struct Sample {
    /// Time [s].
    pub t: f64,
    /// Material centroid [m].
    pub centroid: [f64; 3],
    /// Orientation of the body's reference segment as a unit quaternion (w, x, y, z).
    pub orientation: [f64; 4],
}

/// Everything a swimming run reports.
#[derive(Debug, Clone)]
pub struct SimOutcome {
    pub status: SimStatus,
    /// Where the status was found (cycle, time [s]): the instant of self-contact or divergence;
    /// the end of the run for the statuses judged from the whole run.
    pub status_at: (usize, f64),
    /// Why the run diverged, if it did.
    pub status_detail: Option<String>,
    pub metrics: SwimMetrics,
    /// Time steps taken.
    pub steps: usize,
    /// Mean Newton iterations per step.
    pub mean_newton_iterations: f64,
    /// Samples at every step.
    pub trajectory: Vec<Sample>,
    /// Body snapshots (time, surface) if requested.
    pub frames: Vec<(f64, Surface)>,
    /// The flow at the end of the run, if requested and resolved (and the run did not
    /// diverge).
    pub final_flow: Option<FlowSample>,
    /// The flow's sources at instants of the last cycle, if requested and resolved.
    pub flow_samples: Vec<FlowSample>,
    /// Mean Krylov iterations per step (0 for direct solves).
    pub mean_krylov_iterations: f64,
    /// Dense factorizations of the step Jacobian (0 when every solve is a fresh sparse one).
    pub factorizations: usize,
    /// Accepted substeps (equal to `steps` when no output step was refined).
    pub substeps: usize,
    /// Substeps rejected and redone smaller (failed, too fast or above the error tolerance).
    pub rejected_steps: usize,
    /// Halvings of a Newton step by the line search (full model; not in the summary's columns).
    pub line_search_backtracks: usize,
    /// Largest local error estimate of an accepted substep, relative to L.
    pub max_error_estimate: Option<f64>,
}

/// The fluid velocity a model resolved at one instant, as a field that can be evaluated anywhere.
pub trait FlowField: Send + Sync + std::fmt::Debug {
    /// Fluid velocity [m/s] at each of the points `at` [m].
    fn velocity(&self, at: &[Vector3<f64>]) -> Vec<Vector3<f64>>;
    /// Volume flow rate [m³/s] through the square of half-side `half` [m] centred at `center`,
    /// normal to coordinate axis `axis` (0, 1, 2), by the midpoint rule on `n` × `n` cells.
    fn flux_through_square(&self, center: &Vector3<f64>, axis: usize, half: f64, n: usize) -> f64;
}

/// The flow of a swimmer at one instant.
#[derive(Debug, Clone)]
pub struct FlowSample {
    /// Time [s].
    pub t: f64,
    /// Material centroid [m].
    pub centroid: Vector3<f64>,
    pub field: std::sync::Arc<dyn FlowField>,
}

/// Static shape of a clamped swimmer in a static field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Clamp {
    /// The end at x = 0.
    S0,
    /// The end at x = L.
    S1,
}

/// A static deformation request: field of `field_mt` at `angle_deg` to the body axis (measured
/// from the clamp towards the tip, in the plane of the axis and the film normal).
#[derive(Debug, Clone, Copy)]
pub struct DeformRequest {
    pub field_mt: f64,
    pub angle_deg: f64,
    pub clamp: Clamp,
}

/// Static shape: tip position relative to the clamp (axis u from clamp to tip, y, z) over L.
#[derive(Debug, Clone, Serialize)]
pub struct DeformOutcome {
    pub tip_x_over_l: f64,
    pub tip_y_over_l: f64,
    pub tip_z_over_l: f64,
    /// Angle of the tip tangent from the axis in the axis–normal plane [deg].
    pub tip_angle_deg: f64,
    pub status: DeformStatus,
    /// Solver iterations.
    pub iterations: usize,
    /// Body surface for VTK output.
    #[serde(skip)]
    pub surface: Surface,
}

/// Errors that stop a run before it starts (bad settings, unusable design).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error("model setup failed: {0}")]
    Setup(String),
    #[error("not available: {0}")]
    Unsupported(String),
}

/// One fidelity level of swimmer physics.
pub trait Simulator: Send + Sync {
    /// "surrogate" or "full".
    fn name(&self) -> &'static str;
    /// The regime thresholds of this model's settings.
    fn thresholds(&self) -> metrics::Thresholds;
    /// Swims the design under its field protocol.
    fn simulate(&self, design: &Design, run: &RunOptions) -> Result<SimOutcome, SimError>;
    /// Static shape of the clamped design in a static field.
    fn deform(&self, design: &Design, req: &DeformRequest) -> Result<DeformOutcome, SimError>;
    /// 6×6 resistance matrix of the rigid, undeformed body about its centroid [SI]:
    /// (F, T) = −R (U, Ω).
    fn resistance(&self, design: &Design) -> Result<Matrix6<f64>, SimError>;
}
