//! A sweep over the same variables as a baseline: its fastest steady points checked against the
//! optimizer's constraints until one passes.
use super::problem::{Evaluator, SwimmerProblem};
use crate::io::csv::{column, read_rows};
use anyhow::{Context, Result};
use serde_json::{Value, json};

/// The sweep in `dir`: its point count, and its fastest steady point that satisfies every
/// constraint of `problem` (checked in order of blpc), with the number of checks it took.
pub fn baseline(problem: &SwimmerProblem, dir: &std::path::Path) -> Result<Value> {
    let (header, rows) = read_rows(&dir.join("results.csv"), false)
        .with_context(|| format!("{} is not a finished sweep directory", dir.display()))?;
    let col = |n: &str| column(&header, n, "--baseline");
    let vars: Vec<usize> = problem
        .variables
        .iter()
        .map(|v| col(&format!("set_{}", v.name)))
        .collect::<Result<_, _>>()?;
    let (ib, is) = (col("blpc")?, col("status")?);
    let mut steady: Vec<(f64, Vec<f64>)> = rows
        .iter()
        .filter(|r| &r[is] == "steady")
        .filter_map(|r| {
            let x: Option<Vec<f64>> = vars.iter().map(|&i| r[i].parse().ok()).collect();
            Some((r[ib].parse().ok()?, x?))
        })
        .collect();
    steady.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (checks, (blpc, x)) in steady.iter().enumerate() {
        let o = problem.evaluate(x)?;
        if o.feasible {
            return Ok(json!({
                "sweep": dir, "points": rows.len(), "steady_points": steady.len(),
                "best_feasible_blpc": o.objective, "sweep_blpc": blpc,
                "x": problem.describe(x), "constraint_checks": checks + 1,
            }));
        }
    }
    Ok(
        json!({"sweep": dir, "points": rows.len(), "steady_points": steady.len(), "best_feasible_blpc": null}),
    )
}
