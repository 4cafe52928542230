//! The Markdown report of a search: the search, the best candidates with their margins, the
//! verification on the full model.
use super::problem::{Goal, SwimmerProblem};
use super::solver::Record;
use crate::study::verify::VerifyRow;
use anyhow::Result;
use serde_json::{Value, json};
use std::fmt::Write as _;

/// Margins of a record by name.
pub fn margins(names: &[String], r: &Record) -> serde_json::Map<String, Value> {
    names
        .iter()
        .zip(&r.outcome.constraints)
        .map(|(n, m)| (n.clone(), json!(m)))
        .collect()
}

/// What the problem maximizes, in words.
pub fn goal_name(problem: &SwimmerProblem) -> &'static str {
    match problem.goal {
        Goal::SpeedMmPerS => "the speed in mm/s",
        _ => objective_label(problem),
    }
}

/// The objective's column label: "blpc", "|blpc|" or "speed [mm/s]".
pub fn objective_label(problem: &SwimmerProblem) -> &'static str {
    match problem.goal {
        Goal::Blpc => "blpc",
        Goal::EitherWay => "|blpc|",
        Goal::SpeedMmPerS => "speed [mm/s]",
    }
}

/// "l0_over_l ∈ [0.1, 1], ..." of the problem's variables.
pub fn search_space(problem: &SwimmerProblem) -> String {
    problem
        .variables
        .iter()
        .map(|v| format!("{} ∈ [{}, {}]", v.name, v.lower, v.upper))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The Markdown report: the search, the best candidates with margins, the verification.
pub fn report(
    problem: &SwimmerProblem,
    summary: &Value,
    top: &[&Record],
    constraints: &[String],
    verification: Option<&(Vec<VerifyRow>, bool)>,
) -> Result<String> {
    let mut md = String::new();
    writeln!(
        md,
        "# magswim optimize: {} on the {}\n",
        summary["design"].as_str().unwrap_or(""),
        summary["model"].as_str().unwrap_or("")
    )?;
    writeln!(
        md,
        "Maximize {} over {}; constraints: {} (each margin ≥ 0) and a steady run.\n",
        goal_name(problem),
        search_space(problem),
        constraints.join(", ")
    )?;
    writeln!(
        md,
        "{} evaluations ({} in the global start), {} iterations, {:.0} s of search{}; {}.\n",
        summary["evaluations"],
        summary["global_start_evaluations"],
        summary["iterations"],
        summary["search_s"].as_f64().unwrap_or(f64::NAN),
        if summary["resumed"].as_bool() == Some(true) {
            " over resumed runs"
        } else {
            ""
        },
        summary["termination"].as_str().unwrap_or("")
    )?;
    let b = &summary["baseline"];
    if !b.is_null() {
        writeln!(
            md,
            "Baseline sweep {}: {} points; its fastest feasible point (after {} constraint checks of its fastest steady points) has blpc {} at {}, against {:.4} here in {} evaluations.\n",
            b["sweep"].as_str().unwrap_or(""),
            b["points"],
            b["constraint_checks"],
            b["best_feasible_blpc"]
                .as_f64()
                .map(|v| format!("{v:.4}"))
                .unwrap_or("– (none)".into()),
            b["x"].as_str().unwrap_or("–"),
            summary["best"]["blpc"].as_f64().unwrap_or(f64::NAN),
            summary["evaluations"],
        )?;
    }
    writeln!(md, "## Best feasible candidates\n")?;
    let mut head = vec!["rank".to_string()];
    head.extend(problem.variables.iter().map(|v| v.name.clone()));
    head.push("blpc".into());
    head.extend(constraints.iter().map(|c| format!("{c} margin")));
    writeln!(md, "| {} |", head.join(" | "))?;
    writeln!(md, "|{}", "---|".repeat(head.len()))?;
    for (k, r) in top.iter().enumerate() {
        let mut row = vec![(k + 1).to_string()];
        row.extend(r.x.iter().map(|v| format!("{v:.4}")));
        row.push(format!("{:.4}", r.outcome.objective));
        row.extend(r.outcome.constraints.iter().map(|m| format!("{m:.2}")));
        writeln!(md, "| {} |", row.join(" | "))?;
    }
    if let Some((rows, held)) = verification {
        writeln!(md, "\n## Verification on the full model\n")?;
        writeln!(
            md,
            "| candidate | surrogate blpc | full blpc | rel. error | surrogate status | full status | clearance s/f [h] | phase lag s/f [deg] |"
        )?;
        writeln!(md, "|---|---|---|---|---|---|---|---|")?;
        for r in rows {
            writeln!(
                md,
                "| {} | {:.4} | {:.4} | {:+.0} % | {} | {} | {:.2} / {:.2} | {:.0} / {:.0} |",
                r.label,
                r.surrogate_blpc,
                r.full_blpc,
                100.0 * r.relative_error,
                r.surrogate_status,
                r.full_status,
                r.surrogate_clearance_over_h,
                r.full_clearance_over_h,
                r.surrogate_phase_lag_deg,
                r.full_phase_lag_deg
            )?;
        }
        writeln!(
            md,
            "\nRanking {} on the full model.",
            if *held { "held" } else { "did not hold" }
        )?;
    }
    writeln!(
        md,
        "\nThe best design is exported in {} (design.toml, outline.svg/.dxf in mm, spec.json, spec.md).{}",
        summary["export"].as_str().unwrap_or("best/"),
        if verification.is_some() {
            " The parity plot of the verification is parity.png/.svg."
        } else {
            ""
        }
    )?;
    Ok(md)
}
