//! Running a plan (or one shard of it) into an output directory, resumably.
//!
//! The directory holds `manifest.json` (what is being swept: the plan's fingerprint, model, shard
//! and columns), `rows.csv` (one row a point, appended and flushed as each point finishes, in
//! completion order) and, once every point of the shard is done, `results.csv` (the same rows
//! sorted by point, written atomically). `--resume` re-reads rows.csv, drops a torn last line left
//! by a kill, and runs only the points it lacks.
use crate::io::atomic::write_atomic;
use crate::io::csv::{cell, point_of, read_rows, write_sorted};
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
use std::collections::BTreeSet;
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

/// 64-bit FNV-1a of `text`, as hex (stable across Rust versions, unlike `DefaultHasher`).
pub fn fingerprint(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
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
    let manifest = Manifest {
        plan_fingerprint: fingerprint(&plan.text),
        model: model.name().into(),
        shard: k,
        shards: n,
        total_points: plan.len(),
        shard_points: plan.shard(k, n).len(),
        columns: columns(plan),
        plan_path: plan.path.display().to_string(),
    };
    let rows_path = out.join("rows.csv");
    let mut done = BTreeSet::new();
    if out.join("manifest.json").is_file() {
        if !resume {
            bail!(crate::error::InputError::invalid(
                "--out",
                format!(
                    "{} already holds a sweep: pass --resume to continue it, or choose another directory",
                    out.display()
                )
            ));
        }
        let old = Manifest::read(out)?;
        if (Manifest {
            plan_path: manifest.plan_path.clone(),
            ..old
        }) != manifest
        {
            bail!(crate::error::InputError::invalid(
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
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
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
    let (header, mut rows) = read_rows(&rows_path, false)?;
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

/// Runs one point and formats its row. A model that fails to set up gives a row with status
/// "error" and the reason, so the sweep goes on.
fn run_point(plan: &Plan, id: usize, model: ModelKind) -> Result<Vec<String>> {
    let (design, sim) = plan.setup_at(id).resolve(model)?;
    // Points run in parallel, each one sequentially.
    let run = RunOptions {
        cycles: plan.cycles,
        par: Par::Seq,
        ..Default::default()
    };
    let summary = match sim.simulate(&design, &run) {
        Ok(out) => run_summary(&plan.setup.label(), &design, sim.name(), &out, plan.cycles),
        Err(e) => serde_json::json!({
            "design": plan.setup.label(),
            "name": design.name,
            "model": sim.name(),
            "status": "error",
            "status_detail": e.to_string(),
            "cycles": plan.cycles,
        }),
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
