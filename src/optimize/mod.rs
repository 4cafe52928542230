//! Constrained design optimization: maximize a swimmer's blpc over its design and drive
//! parameters under contact, steadiness, stability and reversal constraints. argmin drives the
//! outer search ([`solver::TrustRegion`]); clarabel solves each constrained step ([`qp`]).
pub mod baseline;
pub mod checkpoint;
pub mod confirm;
pub mod halton;
pub mod job;
pub mod multifidelity;
pub mod pareto;
pub mod problem;
pub mod qp;
pub mod report;
pub mod request;
pub mod slurm;
pub mod solver;

use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{Error, Executor, KV, State};
use checkpoint::FileCheckpoint;
use solver::{Objective, OptState, TrustRegion};

/// How a search ended.
#[derive(Debug, Clone)]
pub struct Finished {
    pub solver: TrustRegion,
    /// argmin's termination reason, as text.
    pub termination: String,
    pub iterations: u64,
    /// Stopped by an interrupt (Ctrl-C, SIGTERM): resumable from the checkpoint.
    pub interrupted: bool,
}

/// Runs the search: from `solver`'s global start, or from `checkpoint` if it holds one.
/// `observer` sees every iteration; `ctrlc` makes Ctrl-C and SIGTERM stop after the current
/// iteration instead of killing the process.
pub fn search(
    objective: Objective,
    solver: TrustRegion,
    checkpoint: Option<FileCheckpoint>,
    observer: Option<Box<dyn Observe<OptState>>>,
    ctrlc: bool,
) -> Result<Finished, Error> {
    let mut exec = Executor::new(objective, solver).ctrlc(ctrlc);
    if let Some(c) = &checkpoint {
        exec = exec.checkpointing(c.clone());
    }
    if let Some(o) = observer {
        exec = exec.add_observer(Boxed(o), ObserverMode::Always);
    }
    let result = exec.run()?;
    let state = result.state();
    let reason = state
        .get_termination_reason()
        .map(|r| r.text().to_string())
        .unwrap_or_default();
    let interrupted = matches!(
        state.get_termination_reason(),
        Some(argmin::core::TerminationReason::Interrupt)
    );
    let iterations = state.get_iter();
    if let Some(c) = &checkpoint {
        c.write_logs(&result.solver)?;
    }
    Ok(Finished {
        solver: result.solver,
        termination: reason,
        iterations,
        interrupted,
    })
}

/// A boxed observer as an argmin observer.
struct Boxed(Box<dyn Observe<OptState>>);

impl Observe<OptState> for Boxed {
    fn observe_init(&mut self, name: &str, state: &OptState, kv: &KV) -> Result<(), Error> {
        self.0.observe_init(name, state, kv)
    }
    fn observe_iter(&mut self, state: &OptState, kv: &KV) -> Result<(), Error> {
        self.0.observe_iter(state, kv)
    }
    fn observe_final(&mut self, state: &OptState) -> Result<(), Error> {
        self.0.observe_final(state)
    }
}
