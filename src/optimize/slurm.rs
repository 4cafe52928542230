//! A multi-fidelity search's full-model runs as Slurm job arrays (`optimize --cluster slurm`).
//!
//! Each batch of full-model runs (a round's gradient runs, its proposal, the starts) goes out as
//! one job array: the search writes the batch's points to `OUT/slurm/batch-K/points.json` (K the
//! index of the batch's first record, so a resumed search finds the same directory), submits
//! `sbatch --wait --array=...` with this binary and the search's own arguments plus
//! `--evaluate-batch DIR`, and reads each task's `outcome-I.json`. A task writes its outcome
//! atomically and skips a point whose outcome exists, so a requeued task, or the search resumed
//! after its own job was requeued, loses no finished run. sbatch takes its other options from
//! its environment (`SBATCH_PARTITION`, `SBATCH_TIMELIMIT`, `SBATCH_ACCOUNT`, ...).
use super::multifidelity::FullBatch;
use super::problem::{Evaluator, Outcome, RunLog, SwimmerProblem};
use crate::io::atomic::write_atomic;
use crate::numerics::parallel::{Par, all_threads};
use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// What a task writes for its point: the outcome, and the run's summary (for the export).
#[derive(Debug, Serialize, Deserialize)]
struct TaskOutcome {
    x: Vec<f64>,
    outcome: Outcome,
    summary: Option<Value>,
}

/// Full-model batches as Slurm job arrays.
pub struct SlurmBatch {
    /// `OUT/slurm`.
    pub dir: PathBuf,
    /// The search's own arguments (without the program), passed on to every task.
    pub args: Vec<String>,
    /// CPUs of each task (sbatch --cpus-per-task; the task's threads).
    pub cpus: usize,
    /// The full model's run log, to which every task's summary is added.
    pub runs: RunLog,
}

/// `text` quoted for a POSIX shell.
fn quoted(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

fn outcome_file(dir: &Path, i: usize) -> PathBuf {
    dir.join(format!("outcome-{i}.json"))
}

/// Task `i`'s outcome in `dir`, if it is there, readable and of the point `x` (a search resumed
/// with other settings may put other points in the same batch).
fn read_outcome(dir: &Path, i: usize, x: &[f64]) -> Option<TaskOutcome> {
    std::fs::read(outcome_file(dir, i))
        .ok()
        .and_then(|t| serde_json::from_slice::<TaskOutcome>(&t).ok())
        .filter(|t| t.x == x)
}

impl FullBatch for SlurmBatch {
    fn run(&self, batch: usize, xs: &[Vec<f64>]) -> Result<Vec<Outcome>> {
        let dir = self.dir.join(format!("batch-{batch}"));
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        write_atomic(&dir.join("points.json"), &serde_json::to_vec(xs)?)?;
        let mut done: Vec<Option<TaskOutcome>> = (0..xs.len())
            .map(|i| read_outcome(&dir, i, &xs[i]))
            .collect();
        let pending: Vec<usize> = (0..xs.len()).filter(|&i| done[i].is_none()).collect();
        for &i in &pending {
            let _ = std::fs::remove_file(outcome_file(&dir, i));
        }
        if !pending.is_empty() {
            let exe = std::env::current_exe().context("locating the magswim binary")?;
            let command: Vec<String> = [exe.to_string_lossy().into_owned()]
                .into_iter()
                .chain(self.args.iter().cloned())
                .chain([
                    "--evaluate-batch".into(),
                    dir.to_string_lossy().into_owned(),
                ])
                .map(|a| quoted(&a))
                .collect();
            let run = Command::new("sbatch")
                .arg("--wait")
                .arg("--parsable")
                .arg(format!(
                    "--array={}",
                    pending
                        .iter()
                        .map(|i| i.to_string())
                        .collect::<Vec<_>>()
                        .join(",")
                ))
                .arg(format!("--cpus-per-task={}", self.cpus))
                .arg(format!("--job-name=magswim-batch-{batch}"))
                .arg(format!("--output={}/task-%a.out", dir.display()))
                .arg(format!(
                    "--wrap=RAYON_NUM_THREADS=${{SLURM_CPUS_PER_TASK:-1}} exec {}",
                    command.join(" ")
                ))
                .output()
                .context("running sbatch (is Slurm installed and on PATH?)")?;
            if !run.status.success() {
                bail!(
                    "the Slurm job array of batch {batch} (job {}) failed ({}): {}; each task's output is in {}/task-*.out, and --resume reruns only the points without an outcome",
                    String::from_utf8_lossy(&run.stdout).trim(),
                    run.status,
                    String::from_utf8_lossy(&run.stderr).trim(),
                    dir.display()
                );
            }
        }
        for &i in &pending {
            done[i] = read_outcome(&dir, i, &xs[i]);
        }
        done.into_iter()
            .enumerate()
            .map(|(i, task)| {
                let task = task.with_context(|| {
                    format!(
                        "task {i} of batch {batch} left no outcome of its point ({}); see {}/task-{i}.out",
                        outcome_file(&dir, i).display(),
                        dir.display()
                    )
                })?;
                if let Some(summary) = task.summary {
                    self.runs
                        .lock()
                        .expect("no evaluation panics holding the log")
                        .push((task.x, summary));
                }
                Ok(task.outcome)
            })
            .collect()
    }
}

/// One array task: the point of `dir`'s points.json that SLURM_ARRAY_TASK_ID names, run on
/// `full` (on one thread when the task has one CPU, as a local run beside others), its outcome
/// written atomically; nothing to do when it exists.
pub fn run_task(full: &SwimmerProblem, dir: &Path) -> Result<()> {
    let id = std::env::var("SLURM_ARRAY_TASK_ID")
        .context("--evaluate-batch runs inside a Slurm array task (SLURM_ARRAY_TASK_ID unset)")?;
    let i: usize = id
        .parse()
        .with_context(|| format!("SLURM_ARRAY_TASK_ID = {id:?} is not a task index"))?;
    let file = outcome_file(dir, i);
    if file.exists() {
        return Ok(());
    }
    let points = dir.join("points.json");
    let xs: Vec<Vec<f64>> = serde_json::from_slice(
        &std::fs::read(&points).with_context(|| format!("reading {}", points.display()))?,
    )
    .with_context(|| format!("reading {}", points.display()))?;
    let x = xs
        .get(i)
        .with_context(|| format!("task {i}: {} holds {} points", points.display(), xs.len()))?;
    let runs = RunLog::default();
    let problem = SwimmerProblem {
        runs: Some(runs.clone()),
        ..full.clone()
    };
    let par = if rayon::current_num_threads() > 1 {
        all_threads()
    } else {
        Par::Seq
    };
    let outcome = problem.evaluate_on(x, par)?;
    let summary = runs
        .lock()
        .expect("no evaluation panics holding the log")
        .pop()
        .map(|(_, s)| s);
    let task = TaskOutcome {
        x: x.clone(),
        outcome,
        summary,
    };
    write_atomic(&file, &serde_json::to_vec_pretty(&task)?)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::quoted;

    /// Every argument, quotes and spaces included, reaches the task's command unchanged.
    #[test]
    fn quoted_arguments_survive_the_shell() {
        for arg in [
            "plain",
            "with space",
            "it's",
            "$HOME",
            "a\"b",
            "--set=x.y=1",
        ] {
            let out = std::process::Command::new("sh")
                .arg("-c")
                .arg(format!("printf %s {}", quoted(arg)))
                .output()
                .unwrap();
            assert_eq!(String::from_utf8(out.stdout).unwrap(), arg);
        }
    }
}
