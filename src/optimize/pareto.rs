//! The trade-off between speed and versatility over a search's evaluations (the paper's: the
//! finger-shaped film is the fastest, the carangiform the most versatile).
//!
//! A point's versatility is its smallest versatility margin: the stability margin (1 − worst
//! deviation / tolerance over the tilted starts) and the reversal margin (completeness − the
//! least accepted), whichever the problem measures; ≥ 0 when the point is versatile as asked.
//! Only points that swim (every other margin ≥ 0 and a steady run) take part. A point is on the
//! front when no other point is at least as fast and at least as versatile, and better in one.
use super::problem::Outcome;
use super::solver::Record;
use crate::io::atomic::write_atomic;
use crate::plot::write_pareto;
use crate::sim::SimStatus;
use anyhow::{Result, bail};
use serde::Serialize;
use serde_json::{Value, json};
use std::path::Path;

/// The margins that measure versatility.
const VERSATILITY: [&str; 2] = ["stability", "bidirectional"];

/// One swimming point of the trade-off.
#[derive(Debug, Clone, Serialize)]
pub struct Point {
    /// The evaluation's number in the search.
    pub evaluation: usize,
    pub x: Vec<f64>,
    pub objective: f64,
    pub versatility: f64,
    pub on_front: bool,
}

/// The versatility of `outcome` (margins named `constraints`), if it swims; None if it does not.
fn versatility(constraints: &[String], outcome: &Outcome) -> Option<f64> {
    let steady = outcome.status.is_none_or(|s| s == SimStatus::Steady);
    let (mut v, mut swims) = (f64::INFINITY, steady);
    for (name, m) in constraints.iter().zip(&outcome.constraints) {
        if VERSATILITY.contains(&name.as_str()) {
            v = v.min(*m);
        } else {
            swims &= *m >= 0.0;
        }
    }
    (swims && v.is_finite()).then_some(v)
}

/// The swimming points of `records` with the front marked, fastest first.
pub fn points(constraints: &[String], records: &[Record]) -> Vec<Point> {
    let mut out: Vec<Point> = records
        .iter()
        .enumerate()
        .filter_map(|(k, r)| {
            versatility(constraints, &r.outcome).map(|v| Point {
                evaluation: k,
                x: r.x.clone(),
                objective: r.outcome.objective,
                versatility: v,
                on_front: false,
            })
        })
        .collect();
    let dominated = |p: &Point| {
        out.iter().any(|q| {
            q.objective >= p.objective
                && q.versatility >= p.versatility
                && (q.objective > p.objective || q.versatility > p.versatility)
        })
    };
    let front: Vec<bool> = out.iter().map(|p| !dominated(p)).collect();
    for (p, f) in out.iter_mut().zip(front) {
        p.on_front = f;
    }
    out.sort_by(|a, b| b.objective.total_cmp(&a.objective));
    out
}

/// Writes pareto.csv (every swimming point), pareto.md (the front) and the plot pareto.png/.svg
/// into `out`, for a search over `names` measuring `goal`; the summary entry.
pub fn write(
    out: &Path,
    names: &[String],
    constraints: &[String],
    records: &[Record],
    (goal, source): (&str, &str),
) -> Result<Value> {
    if !constraints
        .iter()
        .any(|c| VERSATILITY.contains(&c.as_str()))
    {
        bail!("no versatility margin among {constraints:?}");
    }
    let pts = points(constraints, records);
    let mut w = csv::Writer::from_writer(vec![]);
    let mut header = vec!["evaluation".to_string()];
    header.extend(names.iter().cloned());
    header.extend([goal.to_string(), "versatility".into(), "on_front".into()]);
    w.write_record(&header)?;
    for p in &pts {
        let mut row = vec![p.evaluation.to_string()];
        row.extend(p.x.iter().map(|v| format!("{v:.6}")));
        row.extend([
            format!("{:.6}", p.objective),
            format!("{:.4}", p.versatility),
            p.on_front.to_string(),
        ]);
        w.write_record(&row)?;
    }
    write_atomic(&out.join("pareto.csv"), &w.into_inner()?)?;
    let front: Vec<&Point> = pts.iter().filter(|p| p.on_front).collect();
    let mut md = format!(
        "# Speed against versatility\n\n{} of {} evaluations swim ({source}); {} are on the front. \
         Versatility is the smallest of the margins {}: ≥ 0 is versatile as asked.\n\n| {} | {goal} | versatility |\n|{}---|---|\n",
        pts.len(),
        records.len(),
        front.len(),
        constraints
            .iter()
            .filter(|c| VERSATILITY.contains(&c.as_str()))
            .cloned()
            .collect::<Vec<_>>()
            .join(", "),
        names.join(" | "),
        "---|".repeat(names.len()),
    );
    for p in &front {
        let x: Vec<String> = p.x.iter().map(|v| format!("{v:.4}")).collect();
        md += &format!(
            "| {} | {:.4} | {:.3} |\n",
            x.join(" | "),
            p.objective,
            p.versatility
        );
    }
    write_atomic(&out.join("pareto.md"), md.as_bytes())?;
    let pairs: Vec<(f64, f64, bool)> = pts
        .iter()
        .map(|p| (p.versatility, p.objective, p.on_front))
        .collect();
    write_pareto(
        &pairs,
        goal,
        &format!("speed against versatility ({source})"),
        &out.join("pareto"),
    )?;
    Ok(json!({
        "source": source,
        "swimming_points": pts.len(),
        "front": front,
        "files": ["pareto.csv", "pareto.md", "pareto.png", "pareto.svg"],
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimize::solver::Phase;

    fn record(objective: f64, margins: &[f64]) -> Record {
        Record {
            x: vec![objective],
            u: vec![objective],
            phase: Phase::Start,
            iteration: 0,
            outcome: Outcome {
                objective,
                constraints: margins.to_vec(),
                feasible: margins.iter().all(|m| *m >= 0.0),
                status: Some(SimStatus::Steady),
            },
        }
    }

    /// The front holds exactly the non-dominated swimming points; a point that does not swim
    /// (a negative clearance) takes no part, however fast.
    #[test]
    fn front_is_the_non_dominated_swimmers() {
        let names: Vec<String> = ["clearance", "stability", "bidirectional"]
            .map(String::from)
            .to_vec();
        let recs = [
            record(0.30, &[1.0, -0.5, 0.2]), // fastest, not versatile: front
            record(0.20, &[1.0, 0.4, 0.1]),  // front
            record(0.15, &[1.0, 0.05, 0.9]), // dominated by the 0.20 point (0.05 < 0.1)
            record(0.10, &[1.0, 0.8, 0.6]),  // most versatile: front
            record(0.50, &[-1.0, 1.0, 1.0]), // does not swim
        ];
        let pts = points(&names, &recs);
        let front: Vec<f64> = pts
            .iter()
            .filter(|p| p.on_front)
            .map(|p| p.objective)
            .collect();
        assert_eq!(front, vec![0.30, 0.20, 0.10]);
        assert_eq!(pts.len(), 4);
        assert_eq!(pts[2].versatility, 0.05);
    }
}
