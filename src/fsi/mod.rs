//! # Full-order fluid–structure interaction
//!
//! The Step 2 shell ([`crate::shell`]) in Stokes flow through regularized Stokeslets on its
//! mesh nodes ([`crate::stokes`]), stepped implicitly in time ([`stepper`]) with Newton–Krylov
//! solves preconditioned by a reused dense factorization ([`operator`]).
pub mod operator;
pub mod run;
pub mod stepper;

pub use stepper::{FsiOptions, FsiStats, FsiStepper, StepFailure};
