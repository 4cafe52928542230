//! Numerical settings of the full model, read from models/full.toml (`--set full.<key>=value`).
use crate::error::{InputError, check_count, check_range};
use crate::io::design_file::load_settings;
use crate::sim::metrics::Thresholds;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Numerical knobs of the shell model. Every field is required in models/full.toml except
/// `wall_gap_over_l`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ShellSettings {
    /// Target element size as a fraction of L.
    pub element_size_over_l: f64,
    /// Tolerance on the scaled residual and on the update relative to L.
    pub newton_tol: f64,
    /// Damped-Newton iterations per load step.
    pub newton_max_iter: usize,
    /// Largest increment of the load parameter q per quasi-static load step.
    pub max_load_step: f64,
    /// Bending element.
    pub bending: Bending,
    /// Regularized-Stokeslet blob width over the mean nearest-neighbour node spacing.
    pub blob_over_spacing: f64,
    /// Distance of a no-slip wall below the film's lowest reference point, over L; none if absent.
    #[serde(default)]
    pub wall_gap_over_l: Option<f64>,
    /// Time steps per field period.
    pub steps_per_cycle: usize,
    /// Swimming Newton tolerance on the update relative to L.
    pub swim_newton_tol: f64,
    /// Swimming Newton iterations per step.
    pub swim_newton_max_iter: usize,
    /// Relative residual at which the Krylov (BiCGSTAB) solve of a Newton step stops.
    pub krylov_tol: f64,
    /// BiCGSTAB iterations per Newton step before the preconditioner is refactored.
    pub krylov_max_iter: usize,
    /// Maximum halvings of a failed step before the run is declared diverged.
    pub max_step_halvings: usize,
    /// Steps between self-contact checks.
    pub contact_check_every: usize,
    /// Body frames per cycle written when output is requested.
    pub frames_per_cycle: usize,
    /// Relative change of blpc between the last two cycles below which a run is steady.
    pub steady_rel_tol: f64,
    /// Absolute change of blpc between the last two cycles below which a run is steady.
    pub steady_abs_tol: f64,
    /// |blpc| below which the swimmer is floppy (no net propulsion).
    pub floppy_blpc: f64,
    /// Mean lag of the net moment behind the field [deg] above which the swimmer is floppy
    /// (it no longer follows the field).
    pub floppy_max_lag_deg: f64,
}

/// Bending formulations of the shell (see [`crate::shell::element`]).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Bending {
    /// Per-triangle discrete shape operator with the full plate energy (default).
    ShapeOperator,
    /// Discrete-shell hinges (mesh-dependent; kept for comparison).
    Hinge,
}

impl ShellSettings {
    /// Loads models/full.toml (searched as for other models) with `full.*` overrides.
    pub fn load(near: Option<&Path>, sets: &[String]) -> Result<Self, InputError> {
        let s: ShellSettings = load_settings("full.toml", "full", near, sets)?;
        check_range(
            "full.element_size_over_l",
            s.element_size_over_l,
            0.0,
            1.0,
            false,
        )?;
        check_range("full.newton_tol", s.newton_tol, 0.0, 1e-2, false)?;
        check_range("full.max_load_step", s.max_load_step, 0.0, 1e3, false)?;
        check_count("full.newton_max_iter", s.newton_max_iter, 1, 100_000)?;
        check_range(
            "full.blob_over_spacing",
            s.blob_over_spacing,
            0.0,
            10.0,
            false,
        )?;
        if let Some(gap) = s.wall_gap_over_l {
            check_range("full.wall_gap_over_l", gap, 0.0, 1e3, false)?;
        }
        check_count("full.steps_per_cycle", s.steps_per_cycle, 4, 1_000_000)?;
        check_range("full.swim_newton_tol", s.swim_newton_tol, 0.0, 1e-2, false)?;
        check_count("full.swim_newton_max_iter", s.swim_newton_max_iter, 1, 200)?;
        check_range("full.krylov_tol", s.krylov_tol, 0.0, 0.1, false)?;
        check_count("full.krylov_max_iter", s.krylov_max_iter, 1, 10_000)?;
        check_count("full.max_step_halvings", s.max_step_halvings, 0, 30)?;
        check_count(
            "full.contact_check_every",
            s.contact_check_every,
            1,
            1_000_000,
        )?;
        check_count("full.frames_per_cycle", s.frames_per_cycle, 1, 10_000)?;
        check_range("full.steady_rel_tol", s.steady_rel_tol, 0.0, 1.0, true)?;
        check_range("full.steady_abs_tol", s.steady_abs_tol, 0.0, 1.0, true)?;
        check_range("full.floppy_blpc", s.floppy_blpc, 0.0, 1.0, true)?;
        check_range(
            "full.floppy_max_lag_deg",
            s.floppy_max_lag_deg,
            0.0,
            180.0,
            false,
        )?;
        Ok(s)
    }

    /// Regime thresholds of a swimming run.
    pub fn thresholds(&self) -> Thresholds {
        Thresholds {
            steady_rel: self.steady_rel_tol,
            steady_abs: self.steady_abs_tol,
            floppy_blpc: self.floppy_blpc,
            floppy_max_lag_deg: self.floppy_max_lag_deg,
        }
    }
}
