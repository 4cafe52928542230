//! The report of a swimming run as one JSON object: what `simulate --json` prints and what a
//! sweep writes per point (every field of it but the wall time).
use crate::design::Design;
use crate::sim::SimOutcome;
use serde_json::{Value, json};

/// The keys of [`run_summary`], in the column order of sweep results.
pub const RESULT_FIELDS: [&str; 31] = [
    "design",
    "name",
    "model",
    "mn",
    "fn",
    "l0_over_l",
    "aspect_ratio",
    "l_bar_mm",
    "field_mt",
    "viscosity_pa_s",
    "frequency_hz",
    "blpc",
    "speed_mm_per_s",
    "per_cycle_blpc",
    "status",
    "status_cycle",
    "status_time_s",
    "status_detail",
    "min_clearance_over_h",
    "field_alignment",
    "phase_lag_deg",
    "last_cycle_change",
    "cycles",
    "steps",
    "mean_newton_iterations",
    "mean_krylov_iterations",
    "factorizations",
    "substeps",
    "rejected_steps",
    "max_error_estimate",
    "magswim_version",
];

/// Inputs (nondimensional numbers and the physical values behind them), outcome and solver work
/// of one run of `cycles` cycles of `design` (file label `label`) on `model`.
pub fn run_summary(
    label: &str,
    design: &Design,
    model: &str,
    out: &SimOutcome,
    cycles: usize,
) -> Value {
    let nd = design.nondim();
    let m = &out.metrics;
    json!({
        "design": label,
        "name": design.name,
        "model": model,
        "mn": nd.mn,
        "fn": nd.fn_,
        "l0_over_l": nd.l0_over_l,
        "aspect_ratio": nd.aspect_ratio,
        "l_bar_mm": nd.l_bar * 1e3,
        "field_mt": design.field.amplitude_mt,
        "viscosity_pa_s": design.fluid.viscosity_pa_s,
        "frequency_hz": design.field.frequency_hz,
        "blpc": m.blpc,
        "speed_mm_per_s": m.speed_mm_per_s,
        "per_cycle_blpc": m.per_cycle_blpc,
        "status": out.status.as_str(),
        "status_cycle": out.status_at.0,
        "status_time_s": out.status_at.1,
        "status_detail": out.status_detail,
        "min_clearance_over_h": m.min_clearance_over_h,
        "field_alignment": m.field_alignment,
        "phase_lag_deg": m.phase_lag_deg,
        "last_cycle_change": m.last_cycle_change,
        "cycles": cycles,
        "steps": out.steps,
        "mean_newton_iterations": out.mean_newton_iterations,
        "mean_krylov_iterations": out.mean_krylov_iterations,
        "factorizations": out.factorizations,
        "substeps": out.substeps,
        "rejected_steps": out.rejected_steps,
        "max_error_estimate": out.max_error_estimate,
        "magswim_version": env!("CARGO_PKG_VERSION"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{SimStatus, SwimMetrics};

    /// The sweep columns are exactly the summary's keys.
    #[test]
    fn result_fields_are_the_summary_keys() {
        let path =
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("designs/drag-induced.toml");
        let design = crate::io::design_file::load_design(&path, &[]).unwrap();
        let out = SimOutcome {
            status: SimStatus::Steady,
            status_at: (1, 0.2),
            status_detail: None,
            metrics: SwimMetrics::from_cycles(&[0.0, 1e-3], 1e-3, 5.0, 1.0, 1.0),
            steps: 1,
            mean_newton_iterations: 1.0,
            trajectory: Vec::new(),
            frames: Vec::new(),
            final_flow: None,
            flow_samples: Vec::new(),
            mean_krylov_iterations: 0.0,
            factorizations: 0,
            substeps: 1,
            rejected_steps: 0,
            line_search_backtracks: 0,
            max_error_estimate: None,
        };
        let v = run_summary("x", &design, "surrogate", &out, 1);
        let mut keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
        let mut fields = RESULT_FIELDS.to_vec();
        keys.sort_unstable();
        fields.sort_unstable();
        assert_eq!(keys, fields);
    }
}
