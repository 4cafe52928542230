//! Numerical and drag settings of the surrogate, read from models/surrogate.toml
//! ([`crate::model`] reads them).
//!
//! `--set surrogate.<key>=value` overrides any of them (e.g. `surrogate.drag.broadside_factor=1.2`).
//! Every field is required in the file; its allowed range is written beside it.
use crate::settings::validated_settings;
use crate::sim::contact::ContactSettings;
use serde::{Deserialize, Serialize};

validated_settings! {
    /// Numerical knobs of the rod model.
    #[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    pub struct RodSettings {
        /// Segments per body length L (the finger film splits them between base and flaps).
        pub segments_per_length: usize => count(4, 2000),
        /// Segments per drag length ℓ_ω = (E I/(ζ_b ω))^{1/4}, at the least
        /// ([`crate::rod::drag::drag_length`]): a long film driven hard bends in waves that
        /// decay over ℓ_ω, which `segments_per_length` alone does not resolve; absent: no rule.
        #[serde(default)]
        pub segments_per_drag_length: Option<f64> => optional_above(0.0, 1e3),
        /// Time steps per field period.
        pub steps_per_cycle: usize => count(10, 1_000_000),
        /// Shear stiffness of the Kirchhoff penalty as a multiple of the axial stiffness E A.
        pub shear_penalty: f64 => above(0.0, 1e6),
        /// Newton tolerance on the update, relative to L (positions) and 1 rad (rotations).
        pub newton_tol: f64 => above(0.0, 1e-2),
        /// Newton iterations before a step is retried with substeps.
        pub newton_max_iter: usize => count(1, 200),
        /// Halvings from the output step to the smallest substep (the last resort, which
        /// accepts any turn and error; a run diverges if it fails there).
        pub max_step_halvings: usize => count(0, 30),
        /// Largest local error estimate of a substep, relative to L; a larger one is redone
        /// smaller.
        pub local_error_tol: f64 => above(0.0, 1.0),
        /// Largest rotation of a material line in one step [rad]; a faster step is retried
        /// as substeps.
        pub max_turn_per_step: f64 => above(0.0, 10.0),
        /// Largest increment of the load parameter q per quasi-static load step of `deform`.
        pub max_load_step: f64 => above(0.0, 1e3),
        /// Steps between self-contact checks.
        pub contact_check_every: usize => count(1, 1_000_000),
        /// Body snapshots per cycle written with --out.
        pub frames_per_cycle: usize => count(1, 10_000),
        /// Radius of curvature, over L, at which a wide film's anticlastic stiffening is taken
        /// ([`crate::rod::plate`]: E I for a strip, up to E I/(1 − ν²) for a plate); absent:
        /// the beam's E I.
        #[serde(default)]
        pub plate_radius_over_l: Option<f64> => optional_above(0.0, 1e3),
        /// The trapezoidal (Wagner) stiffening of a twisted film: its edges, helices about the
        /// centreline, stretch, adding E h W⁵ τ³/360 to the torque G J τ ([`crate::rod::energy`]).
        pub trapezoidal_twist: bool => any(),
        /// How the fluid acts on the rod.
        pub hydrodynamics: RodHydrodynamics => any(),
        /// Element size of the mesh the `film` hydrodynamics carry, over L.
        pub film_element_over_l: f64 => above(0.0, 1.0),
        /// Resistive-force coefficients (the `rft` hydrodynamics).
        pub drag: DragSettings => nested(),
        /// The self-contact barrier between non-adjacent centreline nodes.
        pub contact: ContactSettings => nested(),
    }
}

validated_settings! {
    /// Resistive-force theory coefficients for a flat ribbon (see [`crate::rod::drag`]).
    #[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    pub struct DragSettings {
        /// Equivalent radius of the ribbon cross-section as a fraction of the local width.
        pub equivalent_radius: f64 => above(0.0, 1.0),
        /// O(1) constant in ζ∥ = 2πμ / (ln(L/r) + c∥).
        pub parallel_constant: f64 => within(-10.0, 10.0),
        /// O(1) constant in ζ_w = 4πμ / (ln(L/r) + c_w) for in-plane (edgewise) normal motion.
        pub edgewise_constant: f64 => within(-10.0, 10.0),
        /// O(1) constant in ζ_b = 4πμ / (ln(L/r) + c_b) for broadside (out-of-plane) motion.
        pub broadside_constant: f64 => within(-10.0, 10.0),
        /// Calibration multiplier of ζ∥ (1 = the rule as stated).
        pub parallel_factor: f64 => within(0.0, 1e3),
        /// Calibration multiplier of ζ_w.
        pub edgewise_factor: f64 => within(0.0, 1e3),
        /// Calibration multiplier of ζ_b.
        pub broadside_factor: f64 => within(0.0, 1e3),
        /// Calibration multiplier of the spin resistance.
        pub twist_factor: f64 => within(0.0, 1e3),
        /// Multiplier of the twisted-ribbon coupling between spin and axial force.
        pub chiral_factor: f64 => within(0.0, 1e3),
        /// Smallest ln(L/r) used, so that short wide bodies keep positive coefficients.
        pub min_log: f64 => above(0.0, 100.0),
    }
}

/// The surrogate's hydrodynamics.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RodHydrodynamics {
    /// Local resistive-force theory of a ribbon ([`crate::rod::drag`]).
    Rft,
    /// The full model's single layer on a coarse mesh carried by the rod
    /// ([`crate::rod::film_drag`]): the film's width and the interaction of its parts.
    Film,
}
