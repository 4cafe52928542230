//! Surrogate against full model on the same designs: blpc and status side by side, and how well
//! they agree (relative error, rank correlation, direction), so users learn where the surrogate
//! can be trusted.
use crate::error::InputError;
use crate::io::atomic::OutputDir;
use crate::io::csv::{column, point_of, read_rows};
use crate::model::ModelKind;
use crate::numerics::parallel::{self, Par, all_threads};
use crate::plot::write_parity;
use crate::setup::Setup;
use crate::sim::{RunOptions, SimStatus, Simulator, run_summary};
use crate::sweep::plan::Plan;
use crate::sweep::run::Manifest;
use anyhow::{Context, Result, bail};
use serde::Serialize;
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// One design on both models.
#[derive(Debug, Clone, Serialize)]
pub struct VerifyRow {
    pub label: String,
    pub surrogate_blpc: f64,
    pub surrogate_status: SimStatus,
    pub full_blpc: f64,
    pub full_status: SimStatus,
    /// (surrogate − full)/|full|.
    pub relative_error: f64,
    /// Contact margins (closest non-adjacent parts / h − 1) and phase lags behind the field.
    pub surrogate_clearance_over_h: f64,
    pub full_clearance_over_h: f64,
    pub surrogate_phase_lag_deg: f64,
    pub full_phase_lag_deg: f64,
    /// Both runs' summaries by model name (for exports; not a CSV column).
    #[serde(skip)]
    pub predictions: Map<String, Value>,
}

/// Agreement over all rows.
#[derive(Debug, Clone, Serialize)]
pub struct Agreement {
    pub designs: usize,
    pub mean_abs_relative_error: f64,
    pub max_abs_relative_error: f64,
    /// Median over designs of |ln(surrogate blpc / full blpc)| (infinite where they swim
    /// opposite ways).
    pub median_abs_log_ratio: f64,
    /// Fraction of designs whose two blpc are within a factor 1.5 of each other.
    pub within_factor_1_5: f64,
    /// The same within a factor 2.
    pub within_factor_2: f64,
    /// Spearman's rank correlation of the two blpc lists (ties share their mean rank).
    pub rank_correlation: f64,
    /// Fraction of designs swimming the same way in both models.
    pub same_direction: f64,
    /// The same among the designs that swim (steady or unsteady) on both.
    pub same_direction_where_both_swim: f64,
    /// Fraction with the same status.
    pub same_status: f64,
}

/// Ranks 1..n, ties averaged.
fn ranks(v: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
            j += 1;
        }
        for &k in &idx[i..=j] {
            r[k] = (i + j) as f64 / 2.0 + 1.0;
        }
        i = j + 1;
    }
    r
}

/// Spearman's rank correlation (NaN for fewer than two points or a constant list).
pub fn spearman(a: &[f64], b: &[f64]) -> f64 {
    let (ra, rb) = (ranks(a), ranks(b));
    let n = ra.len() as f64;
    let (ma, mb) = (ra.iter().sum::<f64>() / n, rb.iter().sum::<f64>() / n);
    let cov: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let (va, vb): (f64, f64) = (
        ra.iter().map(|x| (x - ma).powi(2)).sum(),
        rb.iter().map(|y| (y - mb).powi(2)).sum(),
    );
    cov / (va * vb).sqrt()
}

/// Runs the design of `setup` for `cycles` cycles on each of `models` (loaded in the setup),
/// with kernels run with `par`: the run summaries ([`run_summary`]) by model name.
pub fn predict(
    setup: &Setup,
    models: &[ModelKind],
    cycles: usize,
    par: Par,
) -> Result<Map<String, Value>> {
    let run = RunOptions {
        cycles,
        par,
        ..Default::default()
    };
    let mut out = Map::new();
    for &model in models {
        let (design, sim) = setup.resolve(model)?;
        let o = sim.simulate(&design, &run)?;
        out.insert(
            sim.name().into(),
            run_summary(&setup.label(), &design, sim.name(), &o, cycles),
        );
    }
    Ok(out)
}

/// Both models, as a verification loads them.
pub const BOTH_MODELS: [ModelKind; 2] = [ModelKind::Surrogate, ModelKind::Full];

/// Runs every case (label, setup with both models loaded) for `cycles` cycles on both models,
/// in parallel: one row each ([`agreement`] sums them up).
pub fn verify(cases: &[(String, Setup)], cycles: usize) -> Result<Vec<VerifyRow>> {
    parallel::map(cases, all_threads(), |(label, setup), inner| {
        let predictions = predict(
            setup,
            &[ModelKind::Surrogate, ModelKind::Full],
            cycles,
            inner,
        )?;
        let num = |model: &str, key: &str| predictions[model][key].as_f64().unwrap_or(f64::NAN);
        let status = |model: &str| -> Result<SimStatus> {
            Ok(serde_json::from_value(
                predictions[model]["status"].clone(),
            )?)
        };
        let (s, f) = (num("surrogate", "blpc"), num("full", "blpc"));
        Ok(VerifyRow {
            label: label.clone(),
            surrogate_blpc: s,
            surrogate_status: status("surrogate")?,
            full_blpc: f,
            full_status: status("full")?,
            relative_error: (s - f) / f.abs(),
            surrogate_clearance_over_h: num("surrogate", "min_clearance_over_h"),
            full_clearance_over_h: num("full", "min_clearance_over_h"),
            surrogate_phase_lag_deg: num("surrogate", "phase_lag_deg"),
            full_phase_lag_deg: num("full", "phase_lag_deg"),
            predictions,
        })
    })
    .into_iter()
    .collect()
}

/// How well the two models agree over `rows`.
pub fn agreement(rows: &[VerifyRow]) -> Agreement {
    let n = rows.len().max(1) as f64;
    let errs: Vec<f64> = rows
        .iter()
        .map(|r| r.relative_error.abs())
        .filter(|e| e.is_finite())
        .collect();
    let a: Vec<f64> = rows.iter().map(|r| r.surrogate_blpc).collect();
    let b: Vec<f64> = rows.iter().map(|r| r.full_blpc).collect();
    // |ln(surrogate/full)|: infinite where the two swim opposite ways or one not at all.
    let mut log_ratios: Vec<f64> = rows
        .iter()
        .map(|r| {
            let q = r.surrogate_blpc / r.full_blpc;
            if q > 0.0 { q.ln().abs() } else { f64::INFINITY }
        })
        .collect();
    log_ratios.sort_by(f64::total_cmp);
    let both_swim: Vec<&VerifyRow> = rows
        .iter()
        .filter(|r| r.surrogate_status.swims() && r.full_status.swims())
        .collect();
    Agreement {
        designs: rows.len(),
        mean_abs_relative_error: errs.iter().sum::<f64>() / errs.len().max(1) as f64,
        max_abs_relative_error: errs.iter().copied().fold(0.0, f64::max),
        median_abs_log_ratio: median(&log_ratios),
        within_factor_1_5: log_ratios.iter().filter(|l| **l <= 1.5f64.ln()).count() as f64 / n,
        within_factor_2: log_ratios.iter().filter(|l| **l <= 2f64.ln()).count() as f64 / n,
        rank_correlation: spearman(&a, &b),
        same_direction: rows
            .iter()
            .filter(|r| r.surrogate_blpc.signum() == r.full_blpc.signum())
            .count() as f64
            / n,
        same_direction_where_both_swim: both_swim
            .iter()
            .filter(|r| r.surrogate_blpc.signum() == r.full_blpc.signum())
            .count() as f64
            / both_swim.len().max(1) as f64,
        same_status: rows
            .iter()
            .filter(|r| r.surrogate_status == r.full_status)
            .count() as f64
            / n,
    }
}

/// Median of sorted values (NaN if none).
fn median(sorted: &[f64]) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

/// The points of two sweeps of the same plan, one run on the surrogate and one on the full
/// model, as verification rows, nothing rerun: rows are matched by point number, and the two
/// sweeps must hold the same points with the same `set_*` values.
pub fn paired_rows(surrogate: &Path, full: &Path) -> Result<Vec<VerifyRow>> {
    let read = |dir: &Path, model: &str| -> Result<BTreeMap<usize, BTreeMap<String, String>>> {
        let manifest = Manifest::read(dir)?;
        if manifest.model != model {
            bail!(InputError::invalid(
                "paired",
                format!(
                    "{} was run on the {}, not the {model}",
                    dir.display(),
                    manifest.model
                )
            ));
        }
        let (header, rows) = read_rows(&dir.join("rows.csv"), false)?;
        rows.iter()
            .map(|r| {
                let cells = header.iter().cloned().zip(r.iter().map(str::to_string));
                Ok((point_of(r)?, cells.collect()))
            })
            .collect()
    };
    let (s_rows, f_rows) = (read(surrogate, "surrogate")?, read(full, "full")?);
    let mismatch = |what: String| {
        InputError::invalid(
            "paired",
            format!("{} and {}: {what}", surrogate.display(), full.display()),
        )
    };
    if s_rows.len() != f_rows.len() {
        bail!(mismatch(format!(
            "{} points against {}",
            s_rows.len(),
            f_rows.len()
        )));
    }
    s_rows
        .iter()
        .map(|(point, s)| {
            let f = f_rows
                .get(point)
                .ok_or_else(|| mismatch(format!("point {point} only in the first")))?;
            let sets: Vec<String> = s
                .iter()
                .filter(|(k, _)| k.starts_with("set_"))
                .map(|(k, v)| format!("{}={v}", &k[4..]))
                .collect();
            for (k, v) in s.iter().filter(|(k, _)| k.starts_with("set_")) {
                if f.get(k) != Some(v) {
                    bail!(mismatch(format!("point {point} differs in {k}")));
                }
            }
            let num = |row: &BTreeMap<String, String>, key: &str| {
                row.get(key)
                    .and_then(|v| v.parse::<f64>().ok())
                    .unwrap_or(f64::NAN)
            };
            let status = |row: &BTreeMap<String, String>| -> Result<SimStatus> {
                let name = row.get("status").map_or("", String::as_str);
                serde_json::from_value(Value::String(name.into()))
                    .map_err(|_| mismatch(format!("point {point}: status {name:?}")).into())
            };
            let (sb, fb) = (num(s, "blpc"), num(f, "blpc"));
            Ok(VerifyRow {
                label: format!(
                    "{} point {point} ({})",
                    s.get("design").map_or("", String::as_str),
                    sets.join(", ")
                ),
                surrogate_blpc: sb,
                surrogate_status: status(s)?,
                full_blpc: fb,
                full_status: status(f)?,
                relative_error: (sb - fb) / fb.abs(),
                surrogate_clearance_over_h: num(s, "min_clearance_over_h"),
                full_clearance_over_h: num(f, "min_clearance_over_h"),
                surrogate_phase_lag_deg: num(s, "phase_lag_deg"),
                full_phase_lag_deg: num(f, "phase_lag_deg"),
                predictions: Map::new(),
            })
        })
        .collect()
}

/// The `top` fastest points of the sweep in `dir` that swam (steady or unsteady), as (label,
/// setup with both models loaded and `sets` applied after the plan's), and the plan's cycles.
pub fn sweep_cases(
    dir: &Path,
    top: usize,
    sets: &[String],
) -> Result<(Vec<(String, Setup)>, usize)> {
    let manifest = Manifest::read(dir)?;
    let plan = Plan::load(Path::new(&manifest.plan_path), &BOTH_MODELS, sets)
        .with_context(|| format!("reloading the sweep's plan {}", manifest.plan_path))?;
    let (header, rows) = read_rows(&dir.join("rows.csv"), false)?;
    let (ib, is) = (
        column(&header, "blpc", "targets")?,
        column(&header, "status", "targets")?,
    );
    let mut best: Vec<(usize, f64)> = rows
        .iter()
        .filter(|r| matches!(&r[is], "steady" | "unsteady"))
        .filter_map(|r| Some((r[0].parse().ok()?, r[ib].parse().ok()?)))
        .collect();
    best.sort_by(|a, b| b.1.total_cmp(&a.1));
    let cases = best
        .iter()
        .take(top)
        .map(|&(id, _)| {
            (
                format!("{} point {id} ({})", dir.display(), plan.describe(id)),
                plan.setup_at(id),
            )
        })
        .collect();
    Ok((cases, plan.cycles))
}

/// Stages verify.csv (one row a design) and the parity plot (parity.png/.svg) into `od`.
pub fn write_files(rows: &[VerifyRow], agreement: &Agreement, od: &OutputDir) -> Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    od.write("verify.csv", &w.into_inner()?)?;
    let pairs: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.surrogate_blpc, r.full_blpc))
        .collect();
    let title = format!(
        "{} designs: rank correlation {:.2}, mean |rel. error| {:.2}",
        agreement.designs, agreement.rank_correlation, agreement.mean_abs_relative_error
    );
    write_parity(&pairs, &title, &od.path("parity"))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Spearman's ρ: 1 for any increasing relation, −1 for a decreasing one, ties averaged
    /// (the textbook value for x = 1..5, y = 1, 2, 2, 4, 5 is 0.9747).
    #[test]
    fn rank_correlation() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert!((spearman(&x, &x.map(|v: f64| v.powi(3))) - 1.0).abs() < 1e-12);
        assert!((spearman(&x, &x.map(|v| -v)) + 1.0).abs() < 1e-12);
        assert!((spearman(&x, &[1.0, 2.0, 2.0, 4.0, 5.0]) - 0.974_679).abs() < 1e-6);
    }
}
