//! Checkpoints of the search: solver and argmin state in bincode (binary, so every float, NaN and
//! infinity included, comes back bit for bit), with the evaluation and iteration logs as CSV
//! beside them, each file written atomically after every iteration.
use super::solver::{OptState, TrustRegion};
use crate::io::atomic::write_atomic;
use argmin::core::Error;
use argmin::core::checkpointing::{Checkpoint, CheckpointingFrequency};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Saves to DIR/checkpoint.bin, DIR/evaluations.csv and DIR/iterations.csv.
#[derive(Debug, Clone)]
pub struct FileCheckpoint {
    pub dir: PathBuf,
    pub variables: Vec<String>,
    pub constraints: Vec<String>,
    /// Budget of the resumed run: replaces the checkpoint's, so a run can be continued with
    /// a larger one.
    pub budget: usize,
}

/// What a checkpoint holds; written from references (no copy of the records per save).
#[derive(Serialize)]
struct SavedRef<'a> {
    solver: &'a TrustRegion,
    state: &'a OptState,
}

/// [`SavedRef`] read back (bincode writes both the same way).
#[derive(Deserialize)]
struct Saved {
    solver: TrustRegion,
    state: OptState,
}

impl FileCheckpoint {
    fn path(&self) -> PathBuf {
        self.dir.join("checkpoint.bin")
    }

    /// Writes the evaluation and iteration logs of `solver`.
    pub fn write_logs(&self, solver: &TrustRegion) -> Result<(), Error> {
        let mut w = csv::Writer::from_writer(vec![]);
        let mut header: Vec<String> = ["evaluation", "phase", "iteration"]
            .map(String::from)
            .to_vec();
        header.extend(self.variables.iter().cloned());
        header.extend(["objective", "feasible", "status"].map(String::from));
        header.extend(self.constraints.iter().map(|c| format!("margin_{c}")));
        w.write_record(&header)?;
        for (k, r) in solver.records.iter().enumerate() {
            let mut row = vec![
                k.to_string(),
                serde_json::to_value(r.phase)?
                    .as_str()
                    .unwrap_or_default()
                    .to_string(),
                r.iteration.to_string(),
            ];
            row.extend(r.x.iter().map(|v| v.to_string()));
            row.push(r.outcome.objective.to_string());
            row.push(r.outcome.feasible.to_string());
            row.push(r.outcome.status.map_or(String::new(), |s| s.to_string()));
            row.extend(r.outcome.constraints.iter().map(|v| v.to_string()));
            w.write_record(&row)?;
        }
        write_atomic(&self.dir.join("evaluations.csv"), &w.into_inner()?)?;
        let mut w = csv::Writer::from_writer(vec![]);
        let mut header: Vec<String> = ["iteration", "search", "step", "ratio", "radius"]
            .map(String::from)
            .to_vec();
        header.extend(self.variables.iter().map(|v| format!("center_{v}")));
        header.extend(
            ["center_objective", "best_feasible_objective", "evaluations"].map(String::from),
        );
        w.write_record(&header)?;
        for h in &solver.history {
            let mut row = vec![
                h.iteration.to_string(),
                h.search.to_string(),
                h.step.clone(),
                h.ratio.to_string(),
                h.radius.to_string(),
            ];
            let c = &solver.records[h.center];
            row.extend(c.x.iter().map(|v| v.to_string()));
            row.push(c.outcome.objective.to_string());
            row.push(
                h.best_feasible_objective
                    .map(|v| v.to_string())
                    .unwrap_or_default(),
            );
            row.push(h.evaluations.to_string());
            w.write_record(&row)?;
        }
        write_atomic(&self.dir.join("iterations.csv"), &w.into_inner()?)?;
        Ok(())
    }
}

impl Checkpoint<TrustRegion, OptState> for FileCheckpoint {
    fn save(&self, solver: &TrustRegion, state: &OptState) -> Result<(), Error> {
        self.write_logs(solver)?;
        write_atomic(
            &self.path(),
            &bincode::serialize(&SavedRef { solver, state })?,
        )?;
        Ok(())
    }

    fn load(&self) -> Result<Option<(TrustRegion, OptState)>, Error> {
        let path = self.path();
        if !path.exists() {
            return Ok(None);
        }
        let saved: Saved = bincode::deserialize(&std::fs::read(&path)?)
            .map_err(|e| anyhow::anyhow!("{}: not a magswim checkpoint: {e}", path.display()))?;
        let mut solver = saved.solver;
        solver.settings.budget = self.budget;
        Ok(Some((solver, saved.state)))
    }

    fn frequency(&self) -> CheckpointingFrequency {
        CheckpointingFrequency::Always
    }
}
