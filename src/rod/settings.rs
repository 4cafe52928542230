//! Numerical and drag settings of the surrogate, read from models/surrogate.toml.
//!
//! `--set surrogate.<key>=value` overrides any of them (e.g. `surrogate.drag.broadside_factor=1.2`).
use crate::error::{InputError, check_count, check_range};
use crate::io::design_file::load_settings;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Numerical knobs of the rod model. Every field is required in models/surrogate.toml.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RodSettings {
    /// Segments per body length L (the finger film splits them between base and flaps).
    pub segments_per_length: usize,
    /// Time steps per field period.
    pub steps_per_cycle: usize,
    /// Shear stiffness of the Kirchhoff penalty as a multiple of the axial stiffness E A.
    pub shear_penalty: f64,
    /// Newton tolerance on the update, relative to L (positions) and 1 rad (rotations).
    pub newton_tol: f64,
    /// Newton iterations before a step is retried with substeps.
    pub newton_max_iter: usize,
    /// Maximum halvings of a failed step before the run is declared diverged.
    pub max_step_halvings: usize,
    /// Relative change of blpc between the last two cycles below which a run is steady.
    pub steady_rel_tol: f64,
    /// Absolute change of blpc between the last two cycles below which a run is steady.
    pub steady_abs_tol: f64,
    /// |blpc| below which the swimmer is floppy (no net propulsion).
    pub floppy_blpc: f64,
    /// Mean lag of the net moment behind the field [deg] above which the swimmer is floppy
    /// (it no longer follows the field).
    pub floppy_max_lag_deg: f64,
    /// Steps between self-contact checks.
    pub contact_check_every: usize,
    /// Body snapshots per cycle written with --out.
    pub frames_per_cycle: usize,
    /// Resistive-force coefficients.
    pub drag: DragSettings,
}

/// Resistive-force theory coefficients for a flat ribbon (see [`crate::rod::drag`]).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DragSettings {
    /// Equivalent radius of the ribbon cross-section as a fraction of the local width.
    pub equivalent_radius: f64,
    /// O(1) constant in ζ∥ = 2πμ / (ln(L/r) + c∥).
    pub parallel_constant: f64,
    /// O(1) constant in ζ_w = 4πμ / (ln(L/r) + c_w) for in-plane (edgewise) normal motion.
    pub edgewise_constant: f64,
    /// O(1) constant in ζ_b = 4πμ / (ln(L/r) + c_b) for broadside (out-of-plane) motion.
    pub broadside_constant: f64,
    /// Calibration multipliers of the four coefficients (1 = the rule as stated).
    pub parallel_factor: f64,
    pub edgewise_factor: f64,
    pub broadside_factor: f64,
    pub twist_factor: f64,
    /// Multiplier of the twisted-ribbon coupling between spin and axial force.
    pub chiral_factor: f64,
    /// Smallest ln(L/r) used, so that short wide bodies keep positive coefficients.
    pub min_log: f64,
}

impl RodSettings {
    /// Loads models/surrogate.toml (searched as for other models) and applies `surrogate.*`
    /// overrides.
    pub fn load(near: Option<&Path>, sets: &[String]) -> Result<Self, InputError> {
        let settings: RodSettings = load_settings("surrogate.toml", "surrogate", near, sets)?;
        settings.validate()?;
        Ok(settings)
    }

    /// Checks every knob against its allowed range.
    pub fn validate(&self) -> Result<(), InputError> {
        check_count(
            "surrogate.segments_per_length",
            self.segments_per_length,
            4,
            2000,
        )?;
        check_count(
            "surrogate.steps_per_cycle",
            self.steps_per_cycle,
            10,
            1_000_000,
        )?;
        check_count("surrogate.newton_max_iter", self.newton_max_iter, 1, 200)?;
        check_count("surrogate.max_step_halvings", self.max_step_halvings, 0, 30)?;
        check_count(
            "surrogate.contact_check_every",
            self.contact_check_every,
            1,
            1_000_000,
        )?;
        check_count(
            "surrogate.frames_per_cycle",
            self.frames_per_cycle,
            1,
            10_000,
        )?;
        check_range(
            "surrogate.shear_penalty",
            self.shear_penalty,
            0.0,
            1e6,
            false,
        )?;
        check_range("surrogate.newton_tol", self.newton_tol, 0.0, 1e-2, false)?;
        check_range(
            "surrogate.steady_rel_tol",
            self.steady_rel_tol,
            0.0,
            1.0,
            true,
        )?;
        check_range(
            "surrogate.steady_abs_tol",
            self.steady_abs_tol,
            0.0,
            1.0,
            true,
        )?;
        check_range("surrogate.floppy_blpc", self.floppy_blpc, 0.0, 1.0, true)?;
        check_range(
            "surrogate.floppy_max_lag_deg",
            self.floppy_max_lag_deg,
            0.0,
            180.0,
            false,
        )?;
        let d = &self.drag;
        check_range(
            "surrogate.drag.equivalent_radius",
            d.equivalent_radius,
            0.0,
            1.0,
            false,
        )?;
        for (f, v) in [
            ("surrogate.drag.parallel_constant", d.parallel_constant),
            ("surrogate.drag.edgewise_constant", d.edgewise_constant),
            ("surrogate.drag.broadside_constant", d.broadside_constant),
        ] {
            check_range(f, v, -10.0, 10.0, true)?;
        }
        for (f, v) in [
            ("surrogate.drag.parallel_factor", d.parallel_factor),
            ("surrogate.drag.edgewise_factor", d.edgewise_factor),
            ("surrogate.drag.broadside_factor", d.broadside_factor),
            ("surrogate.drag.twist_factor", d.twist_factor),
            ("surrogate.drag.chiral_factor", d.chiral_factor),
        ] {
            check_range(f, v, 0.0, 1e3, true)?;
        }
        check_range("surrogate.drag.min_log", d.min_log, 0.0, 100.0, false)?;
        Ok(())
    }
}
