//! Swimming metrics from a trajectory, defined once for both models.
//!
//! c is the net displacement per cycle of the material centroid along +x once the motion is
//! periodic, divided by the period; blpc = c / (L̄ f) is the displacement per cycle over L̄.
use crate::sim::SimStatus;
use serde::Serialize;

/// Speed figures of one run.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SwimMetrics {
    /// Body lengths per cycle in the last cycle.
    pub blpc: f64,
    /// Speed along +x in the last cycle [mm/s].
    pub speed_mm_per_s: f64,
    /// blpc of every completed cycle.
    pub per_cycle_blpc: Vec<f64>,
    /// Smallest clearance between non-adjacent parts over the run, in film thicknesses
    /// (distance/h − 1; negative means contact).
    pub min_clearance_over_h: f64,
    /// Cycle mean of cos(angle between net moment and field) in the last cycle (1: aligned).
    pub field_alignment: f64,
    /// The mean lag of the net moment behind the field, acos(field_alignment) [deg].
    pub phase_lag_deg: f64,
    /// |blpc of the last cycle − blpc of the one before| (0 for a periodic run; NaN with fewer
    /// than two cycles): the margin of the steady criterion.
    pub last_cycle_change: f64,
}

impl SwimMetrics {
    /// Metrics from the centroid x at the start of each cycle, `x_at_cycle[k]` at t = k T.
    pub fn from_cycles(
        x_at_cycle: &[f64],
        l_bar: f64,
        frequency: f64,
        min_clearance_over_h: f64,
        field_alignment: f64,
    ) -> Self {
        let per_cycle_blpc: Vec<f64> = x_at_cycle
            .windows(2)
            .map(|w| (w[1] - w[0]) / l_bar)
            .collect();
        let blpc = per_cycle_blpc.last().copied().unwrap_or(0.0);
        let n = per_cycle_blpc.len();
        let last_cycle_change = if n >= 2 {
            (per_cycle_blpc[n - 1] - per_cycle_blpc[n - 2]).abs()
        } else {
            f64::NAN
        };
        SwimMetrics {
            blpc,
            speed_mm_per_s: blpc * l_bar * frequency * 1e3,
            per_cycle_blpc,
            min_clearance_over_h,
            field_alignment,
            phase_lag_deg: field_alignment.clamp(-1.0, 1.0).acos().to_degrees(),
            last_cycle_change,
        }
    }
}

/// Thresholds of the regime classification.
#[derive(Debug, Clone, Copy)]
pub struct Thresholds {
    pub steady_rel: f64,
    pub steady_abs: f64,
    pub floppy_blpc: f64,
    pub floppy_max_lag_deg: f64,
}

/// Status of a run that completed its cycles without contact or divergence: floppy if it does
/// not propel or its moment lags the field by more than the threshold, steady if its last two
/// cycles agree, unsteady otherwise.
pub fn classify(m: &SwimMetrics, th: Thresholds) -> SimStatus {
    let c = &m.per_cycle_blpc;
    if m.blpc.abs() < th.floppy_blpc || m.phase_lag_deg > th.floppy_max_lag_deg {
        return SimStatus::Floppy;
    }
    match c.len() {
        0 | 1 => SimStatus::Unsteady,
        n => {
            let (a, b) = (c[n - 1], c[n - 2]);
            if (a - b).abs() <= th.steady_abs.max(th.steady_rel * a.abs()) {
                SimStatus::Steady
            } else {
                SimStatus::Unsteady
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TH: Thresholds = Thresholds {
        steady_rel: 0.02,
        steady_abs: 1e-4,
        floppy_blpc: 1e-3,
        floppy_max_lag_deg: 90.0,
    };

    #[test]
    fn per_cycle_displacements_and_classes() {
        let m = SwimMetrics::from_cycles(&[0.0, 0.2, 0.5, 0.8], 2.0, 5.0, 3.0, 0.9);
        assert_eq!(m.per_cycle_blpc, vec![0.1, 0.15, 0.15000000000000002]);
        assert!((m.speed_mm_per_s - 0.15 * 2.0 * 5.0 * 1e3).abs() < 1e-9);
        assert_eq!(classify(&m, TH), SimStatus::Steady);
        let m = SwimMetrics::from_cycles(&[0.0, 0.2, 0.5], 2.0, 5.0, 3.0, 0.9);
        assert_eq!(classify(&m, TH), SimStatus::Unsteady);
        let m = SwimMetrics::from_cycles(&[0.0, 1e-4, 2e-4], 2.0, 5.0, 3.0, 0.9);
        assert_eq!(classify(&m, TH), SimStatus::Floppy);
        // Propelling, but the moment lags the field by more than 90° on average: floppy.
        let m = SwimMetrics::from_cycles(&[0.0, 0.2, 0.5, 0.8], 2.0, 5.0, 3.0, -0.2);
        assert!((m.phase_lag_deg - 101.537).abs() < 1e-3);
        assert_eq!(classify(&m, TH), SimStatus::Floppy);
        assert!(m.last_cycle_change < 1e-12);
        let m = SwimMetrics::from_cycles(&[0.0, 0.2, 0.5], 2.0, 5.0, 3.0, 0.9);
        assert!((m.last_cycle_change - 0.05).abs() < 1e-12);
    }
}
