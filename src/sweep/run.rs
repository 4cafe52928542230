//! Running a plan (or one shard of it) into an output directory, resumably.
//!
//! The directory holds `manifest.json` (what is being swept: the plan's fingerprint, model, shard
//! and columns), `rows.csv` (one row a point, appended and flushed as each point finishes, in
//! completion order) and, once every point of the shard is done, `results.csv` (the same rows
//! sorted by point, written atomically). `--resume` re-reads rows.csv, drops a torn last line left
//! by a kill, and runs only the points it lacks.
use crate::error::InputError;
use crate::io::atomic::write_atomic;
use crate::io::csv::{cell, point_of, read_rows, write_sorted};
use crate::io::fingerprint;
use crate::io::lock::DirLock;
use crate::model::ModelKind;
use crate::numerics::parallel::Par;
use crate::sim::report::RESULT_FIELDS;
use crate::sim::{RunOptions, Simulator, run_summary};
use crate::sweep::plan::Plan;
use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::fs::OpenOptions;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What a sweep directory holds, so that resumes and merges can check they belong together.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    /// FNV-1a hash of the plan file's text.
    pub plan_fingerprint: String,
    pub model: String,
    pub shard: usize,
    pub shards: usize,
    pub total_points: usize,
    pub shard_points: usize,
    pub columns: Vec<String>,
    /// Absolute path of the plan file when the sweep started (for `magswim verify`; not part
    /// of the identity of the sweep).
    #[serde(default)]
    pub plan_path: String,
    /// Fingerprint of every file that determines a row (design, presets, model settings) by
    /// path, when the sweep started.
    #[serde(default)]
    pub inputs: BTreeMap<String, String>,
}

/// The inputs of `old` that `new` does not have with the same content, and those it adds.
fn changed_inputs(old: &BTreeMap<String, String>, new: &BTreeMap<String, String>) -> Vec<String> {
    let mut changed: Vec<String> = old
        .iter()
        .filter(|(p, h)| new.get(*p) != Some(h))
        .map(|(p, _)| p.clone())
        .collect();
    changed.extend(new.keys().filter(|p| !old.contains_key(*p)).cloned());
    changed
}

impl Manifest {
    /// The manifest of the sweep directory `dir`.
    pub fn read(dir: &Path) -> Result<Manifest> {
        let path = dir.join("manifest.json");
        let bytes = std::fs::read(&path).with_context(|| {
            format!(
                "{} is not a sweep directory (no manifest.json)",
                dir.display()
            )
        })?;
        serde_json::from_slice(&bytes).with_context(|| format!("reading {}", path.display()))
    }
}

/// Column names: the point number, the swept inputs (`set_<axis>`), then [`RESULT_FIELDS`].
pub fn columns(plan: &Plan) -> Vec<String> {
    let mut c = vec!["point".to_string()];
    c.extend(plan.axes.iter().map(|(p, _)| format!("set_{p}")));
    c.extend(RESULT_FIELDS.iter().map(|s| s.to_string()));
    c
}

/// How a sweep invocation ended.
#[derive(Debug, Clone, Serialize)]
pub struct SweepReport {
    pub out: PathBuf,
    pub shard_points: usize,
    pub already_done: usize,
    pub ran: usize,
    pub complete: bool,
    pub wall_s: f64,
}

/// Runs the points of shard `k` of `n` of `plan` on `model` into `out`.
pub fn run_sweep(
    plan: &Plan,
    model: ModelKind,
    out: &Path,
    (k, n): (usize, usize),
    resume: bool,
) -> Result<SweepReport> {
    let start = std::time::Instant::now();
    let _lock = DirLock::acquire(out, "--out")?;
    let manifest = Manifest {
        plan_fingerprint: fingerprint(plan.text.as_bytes()),
        model: model.name().into(),
        shard: k,
        shards: n,
        total_points: plan.len(),
        shard_points: plan.shard(k, n).len(),
        columns: columns(plan),
        plan_path: plan.path.display().to_string(),
        inputs: plan.setup.inputs(),
    };
    let rows_path = out.join("rows.csv");
    let mut done = BTreeSet::new();
    if out.join("manifest.json").is_file() {
        if !resume {
            bail!(InputError::invalid(
                "--out",
                format!(
                    "{} already holds a sweep: pass --resume to continue it, or choose another directory",
                    out.display()
                )
            ));
        }
        let old = Manifest::read(out)?;
        if old.plan_fingerprint != manifest.plan_fingerprint {
            bail!(InputError::invalid(
                "--resume",
                format!(
                    "{}: the plan file changed since the sweep started",
                    out.display()
                )
            ));
        }
        let changed = changed_inputs(&old.inputs, &manifest.inputs);
        if !changed.is_empty() {
            bail!(InputError::invalid(
                "--resume",
                format!(
                    "{}: inputs changed since the sweep started: {}; rerun into a new directory",
                    out.display(),
                    changed.join(", ")
                )
            ));
        }
        if (Manifest {
            plan_path: manifest.plan_path.clone(),
            inputs: manifest.inputs.clone(),
            ..old
        }) != manifest
        {
            bail!(InputError::invalid(
                "--resume",
                format!(
                    "{} holds a different sweep (plan, model, shard or columns differ)",
                    out.display()
                )
            ));
        }
        let (header, rows) = read_rows(&rows_path, true)?;
        if header != manifest.columns {
            bail!(
                "{}: header differs from the manifest's columns",
                rows_path.display()
            );
        }
        for r in &rows {
            done.insert(point_of(r)?);
        }
    } else {
        std::fs::create_dir_all(out).map_err(|e| {
            InputError::invalid("--out", format!("cannot create {}: {e}", out.display()))
        })?;
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&manifest.columns)?;
        write_atomic(&rows_path, &w.into_inner()?)?;
        write_atomic(
            &out.join("manifest.json"),
            serde_json::to_string_pretty(&manifest)?.as_bytes(),
        )?;
    }
    let todo: Vec<usize> = plan
        .shard(k, n)
        .into_iter()
        .filter(|p| !done.contains(p))
        .collect();
    let bar = ProgressBar::new(todo.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} points · {per_sec} · {elapsed} elapsed · {eta} left",
        )
        .expect("valid template"),
    );
    let file = OpenOptions::new().append(true).open(&rows_path)?;
    let writer = Mutex::new(csv::Writer::from_writer(file));
    todo.par_iter().try_for_each(|&id| -> Result<()> {
        let row = run_point(plan, id, model)?;
        let mut w = writer.lock().expect("writer lock");
        w.write_record(&row)?;
        w.flush()?;
        drop(w);
        bar.inc(1);
        Ok(())
    })?;
    bar.finish_and_clear();
    drop(writer);
    let (header, rows) = read_rows(&rows_path, false)?;
    // One row a point (the first), whatever an earlier fault appended twice.
    let mut seen = BTreeSet::new();
    let mut rows: Vec<csv::StringRecord> = rows
        .into_iter()
        .filter(|r| point_of(r).is_ok_and(|p| seen.insert(p)))
        .collect();
    let complete = rows.len() == manifest.shard_points;
    if complete {
        write_sorted(&out.join("results.csv"), &header, &mut rows)?;
    }
    Ok(SweepReport {
        out: out.to_path_buf(),
        shard_points: manifest.shard_points,
        already_done: done.len(),
        ran: todo.len(),
        complete,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Runs one point and formats its row. A point whose design or model does not load (only
/// possible in plans too large to check every point) or whose model fails to set up gives a row
/// with status "error" and the reason, so the sweep goes on.
fn run_point(plan: &Plan, id: usize, model: ModelKind) -> Result<Vec<String>> {
    let error = |name: &str, e: &dyn std::fmt::Display| {
        serde_json::json!({
            "design": plan.setup.label(),
            "name": name,
            "model": model.name(),
            "status": "error",
            "status_detail": e.to_string(),
            "cycles": plan.cycles,
        })
    };
    // Points run in parallel, each one sequentially.
    let run = RunOptions {
        cycles: plan.cycles,
        par: Par::Seq,
        ..Default::default()
    };
    let summary = match plan.setup_at(id).resolve(model) {
        Err(e) => error("", &e),
        Ok((design, sim)) => match sim.simulate(&design, &run) {
            Ok(out) => run_summary(&plan.setup.label(), &design, sim.name(), &out, plan.cycles),
            Err(e) => error(&design.name, &e),
        },
    };
    let mut row = vec![id.to_string()];
    row.extend(plan.values(id).iter().map(|v| v.to_string()));
    row.extend(
        RESULT_FIELDS
            .iter()
            .map(|f| cell(summary.get(*f).unwrap_or(&Value::Null))),
    );
    Ok(row)
}
