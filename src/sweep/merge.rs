//! Joining the outputs of the shards of one sweep into a single CSV.
use crate::io::csv::{point_of, read_rows, write_sorted};
use crate::sweep::run::Manifest;
use anyhow::{Result, bail};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a merge found.
#[derive(Debug, Clone, Serialize)]
pub struct MergeReport {
    pub total_points: usize,
    pub rows: usize,
    /// Points of the plan that no directory holds.
    pub missing: Vec<usize>,
    /// Points held more than once (across or within directories).
    pub duplicates: Vec<usize>,
}

/// Merges the sweep directories `dirs` (same plan and model) into `out`, sorted by point. A
/// duplicated point keeps its first row.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<MergeReport> {
    let mut first: Option<Manifest> = None;
    let mut header = Vec::new();
    let mut by_point = BTreeMap::new();
    let mut duplicates = Vec::new();
    for dir in dirs {
        let m = Manifest::read(dir)?;
        // Shards may run on machines with other paths: their inputs must have the same contents.
        let contents = |m: &Manifest| {
            let mut v: Vec<String> = m.inputs.values().cloned().collect();
            v.sort();
            v
        };
        if let Some(f) = &first {
            if (
                f.plan_fingerprint.as_str(),
                f.model.as_str(),
                f.total_points,
                &f.columns,
                contents(f),
            ) != (
                m.plan_fingerprint.as_str(),
                m.model.as_str(),
                m.total_points,
                &m.columns,
                contents(&m),
            ) {
                bail!(
                    "{}: a different sweep from {} (plan, model, columns or inputs)",
                    dir.display(),
                    dirs[0].display()
                );
            }
        } else {
            first = Some(m.clone());
        }
        let (h, rows) = read_rows(&dir.join("rows.csv"), false)?;
        header = h;
        for r in rows {
            let p = point_of(&r)?;
            if by_point.contains_key(&p) {
                duplicates.push(p);
            } else {
                by_point.insert(p, r);
            }
        }
    }
    let total = first.map_or(0, |m| m.total_points);
    let missing = (0..total).filter(|p| !by_point.contains_key(p)).collect();
    let mut rows: Vec<_> = by_point.into_values().collect();
    write_sorted(out, &header, &mut rows)?;
    duplicates.sort_unstable();
    Ok(MergeReport {
        total_points: total,
        rows: rows.len(),
        missing,
        duplicates,
    })
}
