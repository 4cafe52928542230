//! Numerical settings of the full model, read from models/full.toml (`--set full.<key>=value`;
//! [`crate::model`] reads them).
//! Every field is required in the file except `wall_gap_over_l` and `line_search` (on when
//! absent, so older copies of the file still load); its allowed range is written beside it.
use crate::settings::validated_settings;
use crate::shell::assembly::Bending;
use crate::sim::contact::ContactSettings;
use serde::{Deserialize, Serialize};

validated_settings! {
    /// Numerical knobs of the full model: the shell, its Stokes flow and their time stepping.
    #[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    pub struct FullSettings {
        /// Target element size as a fraction of L.
        pub element_size_over_l: f64 => above(0.0, 1.0),
        /// Tolerance on the scaled residual and on the update relative to L.
        pub newton_tol: f64 => above(0.0, 1e-2),
        /// Damped-Newton iterations per load step.
        pub newton_max_iter: usize => count(1, 100_000),
        /// Largest increment of the load parameter q per quasi-static load step.
        pub max_load_step: f64 => above(0.0, 1e3),
        /// Bending element.
        pub bending: Bending => any(),
        /// How the fluid's mobility is discretized.
        pub hydrodynamics: Hydrodynamics => any(),
        /// Regularized-Stokeslet blob width over the mean nearest-neighbour node spacing: the
        /// blob of the `nodal` hydrodynamics, and of the flow fields drawn from the nodal forces.
        pub blob_over_spacing: f64 => above(0.0, 10.0),
        /// Distance of a no-slip wall below the film's lowest reference point, over L; none if
        /// absent.
        #[serde(default)]
        pub wall_gap_over_l: Option<f64> => optional_above(0.0, 1e3),
        /// Time steps per field period.
        pub steps_per_cycle: usize => count(4, 1_000_000),
        /// Swimming Newton tolerance on the update relative to L.
        pub swim_newton_tol: f64 => above(0.0, 1e-2),
        /// Swimming Newton iterations per step.
        pub swim_newton_max_iter: usize => count(1, 200),
        /// Backtracking line search on the swimming Newton residual ([`crate::fsi::stepper`]).
        #[serde(default = "line_search_on")]
        pub line_search: bool => any(),
        /// Relative residual at which the Krylov (BiCGSTAB) solve of a Newton step stops.
        pub krylov_tol: f64 => above(0.0, 0.1),
        /// BiCGSTAB iterations per Newton step before the preconditioner is refactored.
        pub krylov_max_iter: usize => count(1, 10_000),
        /// Halvings from the output step to the smallest substep (the last resort, which
        /// accepts any turn and error; a run diverges if it fails there).
        pub max_step_halvings: usize => count(0, 30),
        /// Largest local error estimate of a substep, relative to L; a larger one is redone
        /// smaller.
        pub local_error_tol: f64 => above(0.0, 1.0),
        /// Largest rotation of a material line in one step [rad]; a faster step is retried
        /// as substeps.
        pub max_turn_per_step: f64 => above(0.0, 10.0),
        /// Steps between self-contact checks.
        pub contact_check_every: usize => count(1, 1_000_000),
        /// Body frames per cycle written when output is requested.
        pub frames_per_cycle: usize => count(1, 10_000),
        /// The self-contact barrier between non-adjacent nodes.
        pub contact: ContactSettings => nested(),
    }
}

/// `line_search` when the file does not set it.
fn line_search_on() -> bool {
    true
}

/// Discretizations of the film's Stokes flow.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Hydrodynamics {
    /// Edge-enriched collocation of the single layer on the mesh ([`crate::stokes::film`]):
    /// the error does not depend on a blob (default).
    Film,
    /// Regularized Stokeslets on the nodes, blob `blob_over_spacing` × the node spacing (first
    /// order in the mesh size; kept for comparison).
    Nodal,
}
