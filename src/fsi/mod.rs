//! # The full model: the shell in Stokes flow
//!
//! The solid ([`crate::shell`]) in Stokes flow through regularized Stokeslets on its mesh nodes
//! ([`crate::stokes`]), stepped implicitly in time ([`stepper`]) with Newton–Krylov solves
//! preconditioned by a reused dense factorization ([`operator`]); swimming runs through the
//! shared driver ([`run`]), with the flow the film makes, and the [`crate::sim::Simulator`]
//! face ([`model`]) with its settings ([`settings`]).
pub mod model;
pub mod operator;
pub mod run;
pub mod settings;
pub mod stepper;

pub use model::FullModel;
pub use settings::FullSettings;
pub use stepper::{FsiOptions, FsiStats, FsiStepper, StepFailure};
