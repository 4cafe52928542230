//! `magswim reproduce`: the paper's parameter studies for the five swimmers, their maps, and a
//! report whose first table sets this model's best blpc beside the paper's Table 1.
//!
//! Studies (SPEC): Mn ∈ [0, 500] × Fn ∈ [5, 30]; L0/L × Fn at 20 mT; L/W × Mn at Fn = 10. The
//! surrogate runs them on the paper-like grid below; the full model, at tens of seconds a
//! cycle, on a coarse grid that the report names.
use crate::model::ModelKind;
use crate::numerics::parallel::all_threads;
use crate::params::Parameter;
use crate::plot::{read_map, short, write_map};
use crate::setup::Setup;
use crate::sim::{ReversalProtocol, Simulator};
use crate::study::reverse::reverse;
use crate::study::stability::stability;
use crate::sweep::plan::Plan;
use crate::sweep::run::run_sweep;
use crate::sweep::table1::{FN_RANGE, Found, MN_RANGE, best_by_search};
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The paper's Table 1 (models/reference/paper_table1.csv, embedded).
const PAPER_TABLE: &str = include_str!("../../models/reference/paper_table1.csv");

/// The five swimmers: design file stem and the paper's name.
pub const SWIMMERS: [(&str, &str); 5] = [
    ("finger-shaped", "finger-shaped"),
    ("field-induced", "field-induced"),
    ("drag-induced", "drag-induced"),
    ("carangiform", "carangiform-like"),
    ("anguilliform", "anguilliform-like"),
];

/// How the paper's fluid numbers are read. As ../shared/SPEC.md defines Fn, with the field's
/// frequency f (the tool's Fn); or formed with the angular frequency ω = 2πf, which the paper's
/// points fit better (README, "The fluid number's frequency: f or ω?"), so that every Fn of the
/// paper (the studies' axes, the search range, the paper's points) is divided by 2π before it
/// is run. The tool's own definition does not change.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FnUnits {
    Frequency,
    Angular,
}

impl FnUnits {
    /// The tool's Fn per unit of the paper's.
    pub fn scale(self) -> f64 {
        match self {
            FnUnits::Frequency => 1.0,
            FnUnits::Angular => 1.0 / std::f64::consts::TAU,
        }
    }

    /// The command-line flag that selects it.
    fn flag(self) -> &'static str {
        match self {
            FnUnits::Frequency => "",
            FnUnits::Angular => " --fn-units omega",
        }
    }

    /// How the report names the reading.
    fn describe(self) -> &'static str {
        match self {
            FnUnits::Frequency => {
                "Fn as the tool defines it (with the frequency f), the paper's numbers as printed"
            }
            FnUnits::Angular => {
                "the paper's Fn read as formed with ω = 2πf: every Fn of the paper (axes, search range, its points) divided by 2π; the Fn columns below are the tool's (f)"
            }
        }
    }
}

/// One study: a name, the (x, y) axes of its map, and the plan's axes block.
struct Study {
    name: &'static str,
    x: &'static str,
    y: &'static str,
    axes: String,
    sets: Vec<&'static str>,
}

fn axis(name: &str, values: &[f64]) -> String {
    let v: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
    format!("[[axes]]\nname = \"{name}\"\nvalues = [{}]\n", v.join(", "))
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

/// Evaluations of the Table 1 search on `model` (each of the studies' cycles): set by cost, not
/// accuracy. On the surrogate 40 take seconds a swimmer; on the full model 24 took 110–150 s
/// for the slender films and about 30 min per 15 for the square ones on one thread (README,
/// "Table 1 by search on the full model"). Start, seeds and stencils use about half of them.
fn search_budget(model: ModelKind) -> usize {
    match model {
        ModelKind::Surrogate => 40,
        ModelKind::Full => 24,
    }
}

/// The studies and cycles per point on `model`: the paper's ranges, sampled finely on the
/// surrogate and coarsely on the full model, with every Fn times `scale` ([`FnUnits::scale`]).
fn studies(model: ModelKind, scale: f64) -> (Vec<Study>, usize, &'static str) {
    let (mn, fn_, l0, ar, cycles, grid) = match model {
        ModelKind::Surrogate => (
            linspace(0.0, 500.0, 11),
            linspace(5.0, 30.0, 6),
            linspace(0.1, 1.0, 10),
            vec![1.0, 2.0, 3.0, 4.0, 5.77, 8.0],
            5,
            "Mn 0–500 in steps of 50, Fn 5–30 in steps of 5, L0/L 0.1–1 in steps of 0.1, L/W 1, 2, 3, 4, 5.77, 8; 5 cycles a point",
        ),
        ModelKind::Full => (
            vec![100.0, 300.0, 500.0],
            vec![5.0, 15.0, 30.0],
            vec![0.25, 0.5, 1.0],
            vec![1.0, 4.0, 8.0],
            3,
            "coarse grid for the full model: Mn 100, 300, 500; Fn 5, 15, 30; L0/L 0.25, 0.5, 1; L/W 1, 4, 8; 3 cycles a point",
        ),
    };
    let fn_: Vec<f64> = fn_.iter().map(|f| f * scale).collect();
    let studies = vec![
        Study {
            name: "mn_fn",
            x: "mn",
            y: "fn",
            axes: axis("mn", &mn) + &axis("fn", &fn_),
            sets: vec![],
        },
        Study {
            name: "l0_fn",
            x: "l0_over_l",
            y: "fn",
            axes: axis("l0_over_l", &l0) + &axis("fn", &fn_),
            sets: vec!["field.amplitude_mt=20.0"],
        },
        Study {
            name: "ar_mn",
            x: "aspect_ratio",
            y: "mn",
            axes: axis("aspect_ratio", &ar) + &axis("mn", &mn) + &axis("fn", &[10.0 * scale]),
            sets: vec![],
        },
    ];
    (studies, cycles, grid)
}

/// Best point of a study.
type Best = Option<(f64, f64, f64)>;

/// Fastest steady and unsteady points of a results CSV (largest |blpc|, either direction) as
/// (blpc, mn, fn), and the count of rows per status.
fn summarize(path: &Path) -> Result<(Best, Best, BTreeMap<String, usize>)> {
    let mut r = csv::Reader::from_path(path)?;
    let h = r.headers()?.clone();
    let col = |n: &str| {
        h.iter()
            .position(|c| c == n)
            .with_context(|| format!("no column {n}"))
    };
    let (ib, im, ifn, is) = (col("blpc")?, col("mn")?, col("fn")?, col("status")?);
    let (mut steady, mut unsteady): (Best, Best) = (None, None);
    let mut counts = BTreeMap::new();
    for row in r.records() {
        let row = row?;
        let status = row.get(is).unwrap_or("");
        *counts.entry(status.to_string()).or_insert(0) += 1;
        let num = |i: usize| {
            row.get(i)
                .and_then(|v| v.parse::<f64>().ok())
                .unwrap_or(f64::NAN)
        };
        let b = num(ib);
        let slot = match status {
            "steady" => &mut steady,
            "unsteady" => &mut unsteady,
            _ => continue,
        };
        if b.is_finite() && slot.is_none_or(|x| b.abs() > x.0.abs()) {
            *slot = Some((b, num(im), num(ifn)));
        }
    }
    Ok((steady, unsteady, counts))
}

fn describe(best: Best) -> String {
    best.map_or("—".into(), |b| {
        format!("{} at Mn {}, Fn {}", short(b.0), short(b.1), short(b.2))
    })
}

/// One row of the paper's Table 1.
#[derive(Debug, Clone, PartialEq)]
struct PaperRow {
    blpc: f64,
    mn: f64,
    fn_: f64,
    bidirectional: String,
    stability: String,
}

/// Paper rows by swimmer name.
fn paper() -> BTreeMap<String, PaperRow> {
    let mut r = csv::Reader::from_reader(PAPER_TABLE.as_bytes());
    let mut out = BTreeMap::new();
    for row in r.records().flatten() {
        let f = |i: usize| {
            row.get(i)
                .and_then(|v| v.parse::<f64>().ok())
                .unwrap_or(f64::NAN)
        };
        let text = |i: usize| row.get(i).unwrap_or("").to_string();
        out.insert(
            text(0),
            PaperRow {
                blpc: f(4),
                mn: f(5),
                fn_: f(6),
                bidirectional: text(7),
                stability: text(8),
            },
        );
    }
    out
}

/// Stability and reversal of one swimmer at (Mn, Fn), as a report row.
fn behaviour_row(
    model: ModelKind,
    design_path: &Path,
    name: &str,
    p: &PaperRow,
    (mn, fn_): (f64, f64),
) -> Result<String> {
    let (design, sim) = Setup::load(design_path, &[], &[model])?
        .with(&[(Parameter::Mn, mn), (Parameter::Fn, fn_)])
        .resolve(model)?;
    let (angles, cycles): (Vec<f64>, usize) = match model {
        ModelKind::Surrogate => ((0..=6).map(|k| 15.0 * k as f64).collect(), 5),
        ModelKind::Full => (vec![0.0, 45.0, 90.0], 3),
    };
    let st = stability(
        &sim,
        &design,
        &['x', 'y', 'z'],
        &angles,
        cycles,
        0.1,
        all_threads(),
    )?;
    let rv = reverse(
        &sim,
        &design,
        (4, 8),
        (ReversalProtocol::OnTheFly, 1),
        sim.thresholds().floppy_blpc,
        all_threads(),
    )?;
    let axes: Vec<String> = st
        .verdicts
        .iter()
        .map(|v| {
            format!(
                "{} {} ({})",
                v.axis,
                if v.stable { "yes" } else { "no" },
                short(v.margin)
            )
        })
        .collect();
    let stable = st.verdicts.iter().filter(|v| v.stable).count();
    let overall = match stable {
        3 => "fully",
        0 => "no",
        _ => "partially",
    };
    // A reversal run that stopped early (diverged or in contact) has no blpc after the switch.
    let reverses = match rv.completeness {
        Some(c) => format!(
            "{} (completeness {})",
            if rv.reverses { "yes" } else { "no" },
            short(c)
        ),
        None => format!("not measured: the run ended {}", rv.status.as_str()),
    };
    Ok(format!(
        "| {name} | ({}, {}) | {} | {reverses} | {} | {overall}: {} | {} |",
        short(mn),
        short(fn_),
        p.bidirectional,
        p.stability,
        axes.join(", "),
        st.reference_status
    ))
}

/// Writes the plan of study `st` (named `name`) of swimmer `stem` on `model` into `out/plans`
/// and runs its resumable sweep into `out/stem/name`; returns its results CSV.
fn run_study(
    model: ModelKind,
    designs: &Path,
    stem: &str,
    (name, st): (&str, &Study),
    cycles: usize,
    out: &Path,
) -> Result<PathBuf> {
    let plan_path = out.join("plans").join(format!("{stem}-{name}.toml"));
    let sets: Vec<String> = st.sets.iter().map(|s| format!("{s:?}")).collect();
    let text = format!(
        "# magswim reproduce: {name} study of the {stem} swimmer on the {}.\ndesign = {:?}\ncycles = {cycles}\nsets = [{}]\n{}",
        model.name(),
        designs.join(format!("{stem}.toml")).display().to_string(),
        sets.join(", "),
        st.axes
    );
    crate::io::atomic::write_atomic(&plan_path, text.as_bytes())?;
    let plan = Plan::load(&plan_path, &[model], &[])?;
    let dir = out.join(stem).join(name);
    eprintln!("{stem} {name}: {} points", plan.len());
    run_sweep(&plan, model, &dir, (0, 1), true)?;
    Ok(dir.join("results.csv"))
}

/// The Table 1 search of swimmer `stem` on `model` into `out/stem/table1`, seeded with the best
/// steady and unsteady points of this model's grid, the paper's point and, on the full model,
/// the best steady point of the surrogate's Mn × Fn map (run into `out/stem/mn_fn_surrogate`).
fn search_table1(
    (model, units): (ModelKind, FnUnits),
    designs: &Path,
    stem: &str,
    (grid, paper_point): ([Best; 2], Option<(f64, f64)>),
    cycles: usize,
    out: &Path,
) -> Result<Found> {
    let design = designs.join(format!("{stem}.toml"));
    let mut seeds: Vec<(f64, f64)> = grid.iter().flatten().map(|b| (b.1, b.2)).collect();
    seeds.extend(paper_point);
    if model == ModelKind::Full {
        let (surrogate_studies, surrogate_cycles, _) = studies(ModelKind::Surrogate, units.scale());
        let st = &surrogate_studies[0];
        let results = run_study(
            ModelKind::Surrogate,
            designs,
            stem,
            ("mn_fn_surrogate", st),
            surrogate_cycles,
            out,
        )?;
        let (best, _, _) = summarize(&results)?;
        seeds.extend(best.map(|b| (b.1, b.2)));
    }
    eprintln!("{stem}: Table 1 search from {} seeds", seeds.len());
    best_by_search(
        model,
        &design,
        fn_range(units),
        &seeds,
        search_budget(model),
        cycles,
        &out.join(stem).join("table1"),
    )
}

/// The paper's Fn range in the tool's units under `units`.
fn fn_range(units: FnUnits) -> (f64, f64) {
    (FN_RANGE.0 * units.scale(), FN_RANGE.1 * units.scale())
}

/// Runs every study of every swimmer on `model` into `out` (resumable: finished points are kept)
/// with the paper's Fn read in `units`, and writes `out/report.md`. `designs` is the folder of
/// the five design files.
pub fn reproduce(model: ModelKind, units: FnUnits, designs: &Path, out: &Path) -> Result<PathBuf> {
    let s = units.scale();
    let (studies, cycles, grid) = studies(model, s);
    let model_name = model.name();
    std::fs::create_dir_all(out.join("plans"))?;
    let designs = std::fs::canonicalize(designs)
        .with_context(|| format!("designs folder {}", designs.display()))?;
    let paper = paper();
    let mut table = Vec::new();
    let mut details = String::new();
    for (stem, paper_name) in SWIMMERS {
        for st in &studies {
            let results = run_study(model, &designs, stem, (st.name, st), cycles, out)?;
            let dir = out.join(stem).join(st.name);
            let map = read_map(&results, st.x, st.y, "blpc")?;
            write_map(&map, &dir.join(format!("blpc_{}_{}", st.x, st.y)))?;
            let (steady, unsteady, counts) = summarize(&results)?;
            let counts: Vec<String> = counts.iter().map(|(s, n)| format!("{s} {n}")).collect();
            writeln!(
                details,
                "| {stem} | {} | {} | {} | {} | [png]({stem}/{}/blpc_{}_{}.png) |",
                st.name,
                describe(steady),
                describe(unsteady),
                counts.join(", "),
                st.name,
                st.x,
                st.y
            )?;
            if st.name == "mn_fn" {
                let paper_point = paper.get(paper_name).map(|p| (p.mn, p.fn_ * s));
                let grid = ([steady, unsteady], paper_point);
                let found = search_table1((model, units), &designs, stem, grid, cycles, out)?;
                table.push((paper_name, found, steady, unsteady));
            }
        }
    }
    let mut md = String::new();
    writeln!(
        md,
        "# magswim reproduce: the paper's studies on the {model_name}\n"
    )?;
    writeln!(
        md,
        "Written by magswim {} (`magswim reproduce --model {model_name}{}`). Grid: {grid}. The best \
         point is over steady runs (periodic within the steady tolerance); the best unsteady run \
         is shown beside it, since its blpc is that of a cycle still changing. Fluid number: {}.\n",
        env!("CARGO_PKG_VERSION"),
        units.flag(),
        units.describe()
    )?;
    writeln!(
        md,
        "## Table 1: the best steady blpc over Mn × Fn, by search\n"
    )?;
    writeln!(
        md,
        "The trust-region search of `optimize` over Mn ∈ [{}, {}] × Fn ∈ [{}, {}] ({} evaluations of \
         {cycles} cycles), from the best points of the surrogate's Mn × Fn map, of this model's \
         grid and the paper's point, and a Halton start; a point counts when its run is steady, \
         clear of self-contact, propelling and following the field. The grid's best points are \
         beside it.\n",
        short(MN_RANGE.0),
        short(MN_RANGE.1),
        short(fn_range(units).0),
        short(fn_range(units).1),
        search_budget(model)
    )?;
    writeln!(
        md,
        "| swimmer | paper blpc | paper (Mn, Fn) | {model_name} blpc (steady, search) | at (Mn, Fn) | ratio to the paper | evaluations (steady) | grid best steady | grid best unsteady |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|---|")?;
    let mut best_points = BTreeMap::new();
    for (name, found, steady, unsteady) in &table {
        let (pb, pm, pf) = paper
            .get(*name)
            .map_or((f64::NAN, f64::NAN, f64::NAN), |p| {
                (p.blpc, p.mn, p.fn_ * s)
            });
        let (b, at, ratio) = match found.best {
            Some(b) => {
                best_points.insert(name.to_string(), (b.1, b.2));
                (
                    short(b.0),
                    format!("({}, {})", short(b.1), short(b.2)),
                    format!("{:.2}", b.0 / pb),
                )
            }
            None => ("—".into(), "—".into(), "—".into()),
        };
        writeln!(
            md,
            "| {name} | {pb} | ({pm}, {}) | {b} | {at} | {ratio} | {} ({}) | {} | {} |",
            short(pf),
            found.evaluations,
            found.steady,
            describe(*steady),
            describe(*unsteady)
        )?;
    }
    writeln!(
        md,
        "\n## Bi-directionality and stability at the best (Mn, Fn) found (the paper's where none was)\n"
    )?;
    writeln!(
        md,
        "Reversal: the field is reversed at the start of cycle 4 of 8 (rotation sense, or the mean \
         direction of a directed field); completeness is −blpc after / blpc before. Stability: \
         initial tilt about x, y, z at {}; an axis is stable when the last cycle of every tilted \
         start is within 10 % of the untilted blpc (margin ≥ 0).\n",
        match model {
            ModelKind::Surrogate => "0–90° in steps of 15°, 5 cycles",
            ModelKind::Full => "0, 45°, 90°, 3 cycles",
        }
    )?;
    writeln!(
        md,
        "| swimmer | at (Mn, Fn) | paper bi-directional | {model_name} reverses | paper stability | {model_name} stability (axis, margin) | untilted status |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|")?;
    for (stem, name) in SWIMMERS {
        if let Some(p) = paper.get(name) {
            let at = best_points.get(name).copied().unwrap_or((p.mn, p.fn_ * s));
            let path = designs.join(format!("{stem}.toml"));
            writeln!(md, "{}", behaviour_row(model, &path, name, p, at)?)?;
        }
    }
    writeln!(md, "\n## Every study\n")?;
    writeln!(
        md,
        "| swimmer | study | best steady blpc | best unsteady blpc | statuses | map |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|")?;
    md.push_str(&details);
    let report = out.join("report.md");
    crate::io::atomic::write_atomic(&report, md.as_bytes())?;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The embedded Table 1 has the five swimmers with the paper's numbers (SPEC).
    #[test]
    fn paper_table_is_embedded() {
        let p = paper();
        assert_eq!(p.len(), 5);
        let f = &p["finger-shaped"];
        assert_eq!(
            (f.blpc, f.mn, f.fn_, f.bidirectional.as_str()),
            (0.31, 191.0, 5.0, "no")
        );
        let c = &p["carangiform-like"];
        assert_eq!(
            (c.blpc, c.mn, c.fn_, c.stability.as_str()),
            (0.12, 526.0, 5.0, "fully")
        );
        for (_, name) in SWIMMERS {
            assert!(p.contains_key(name), "{name}");
        }
    }

    /// Read with ω, the paper's Fn 15 (the drag-induced point) is the tool's 2.387 and its range
    /// [5, 30] is [0.796, 4.775] (README's tables), and every Fn the studies run is the paper's
    /// over 2π: the axes, the L/W study's Fn 10 and the search range; Mn and L0/L are unchanged.
    #[test]
    fn omega_units_divide_every_paper_fn_by_two_pi() {
        let s = FnUnits::Angular.scale();
        assert!((15.0 * s - 2.387).abs() < 5e-4);
        let (f, o) = (
            studies(ModelKind::Full, 1.0).0,
            studies(ModelKind::Full, s).0,
        );
        for (a, b) in f.iter().zip(&o) {
            assert_eq!(a.sets, b.sets);
            assert_ne!(a.axes, b.axes);
        }
        assert!(o[0].axes.contains(&format!("{:?}", 30.0 * s)));
        assert!(o[2].axes.contains(&format!("{:?}", 10.0 * s)));
        assert!(
            o[2].axes.contains("[1.0, 4.0, 8.0]") && o[0].axes.contains("[100.0, 300.0, 500.0]")
        );
        let (lo, hi) = fn_range(FnUnits::Angular);
        assert!(
            (lo - 0.796).abs() < 5e-4 && (hi - 4.775).abs() < 5e-4,
            "{lo} {hi}"
        );
        assert_eq!(fn_range(FnUnits::Frequency), (5.0, 30.0));
    }
}
