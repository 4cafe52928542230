//! The optimizer on problems with known answers, its checkpoints, and `magswim optimize`.
mod common;
use magswim::optimize::checkpoint::FileCheckpoint;
use magswim::optimize::problem::{Evaluator, Outcome};
use magswim::optimize::search;
use magswim::optimize::solver::{Objective, Settings, TrustRegion};

/// Maximize −(x − 0.8)² − (y − 0.7)² subject to x + y ≤ 1 on [0, 1]²: the optimum is the
/// projection of (0.8, 0.7) onto the line, (0.55, 0.45), with objective −0.125.
struct Toy;

impl Evaluator for Toy {
    fn constraint_names(&self) -> Vec<String> {
        vec!["sum".into()]
    }
    fn evaluate(&self, x: &[f64]) -> anyhow::Result<Outcome> {
        let c = 1.0 - x[0] - x[1];
        Ok(Outcome {
            objective: -(x[0] - 0.8).powi(2) - (x[1] - 0.7).powi(2),
            constraints: vec![c],
            feasible: c >= 0.0,
            status: None,
        })
    }
}

fn settings(budget: usize) -> Settings {
    Settings {
        lower: vec![0.0, 0.0],
        upper: vec![1.0, 1.0],
        budget,
        ..Default::default()
    }
}

fn objective() -> Objective {
    Objective {
        evaluator: Box::new(Toy),
        on_evaluated: None,
    }
}

fn best(s: &TrustRegion) -> (Vec<f64>, f64) {
    let r = s.top_feasible(1, 0.0)[0];
    (r.x.clone(), r.outcome.objective)
}

/// The best records a predicate keeps (the multi-fidelity job's starts when no screened point is
/// feasible): with every record kept they come fastest first, at least as fast as the best
/// feasible one; with feasibility as the predicate the best is `top_feasible`'s; a predicate
/// that keeps nothing gives none.
#[test]
fn top_keeps_the_fastest_records_a_predicate_accepts() {
    let starts = vec![vec![0.1, 0.1], vec![0.5, 0.9], vec![0.9, 0.2]];
    let tr = TrustRegion::new(settings(60), &starts).unwrap();
    let done = search(objective(), tr, None, None, false).unwrap().solver;
    let any = done.top(3, 0.05, |_| true);
    assert_eq!(any.len(), 3);
    assert!(
        any.windows(2)
            .all(|w| w[0].outcome.objective >= w[1].outcome.objective)
    );
    let best_any = any[0].outcome.objective;
    let best_feasible = done.top_feasible(1, 0.0)[0].outcome.objective;
    assert!(best_any >= best_feasible);
    assert!(
        done.top(3, 0.0, |r| r.outcome.feasible)[0]
            .outcome
            .objective
            == best_feasible
    );
    assert!(done.top(5, 0.0, |_| false).is_empty());
}

/// From a spread of starts the optimizer finds the constrained optimum within 1e-3 in x and
/// 1e-4 in the objective.
#[test]
fn finds_the_known_constrained_optimum() {
    let starts = vec![vec![0.1, 0.1], vec![0.5, 0.9], vec![0.9, 0.2]];
    let tr = TrustRegion::new(settings(200), &starts).unwrap();
    let done = search(objective(), tr, None, None, false).unwrap();
    let (x, f) = best(&done.solver);
    assert!(
        (x[0] - 0.55).abs() < 1e-3 && (x[1] - 0.45).abs() < 1e-3,
        "{x:?}"
    );
    assert!((f + 0.125).abs() < 1e-4, "{f}");
    assert!(
        done.termination.contains("converged"),
        "{}",
        done.termination
    );
}

/// A single infeasible start (x + y = 1.9) is driven to the feasible optimum.
#[test]
fn infeasible_start_becomes_feasible() {
    let tr = TrustRegion::new(settings(200), &[vec![0.95, 0.95]]).unwrap();
    let done = search(objective(), tr, None, None, false).unwrap();
    assert!(!done.solver.records[0].outcome.feasible);
    let (x, f) = best(&done.solver);
    assert!(x[0] + x[1] <= 1.0 && (f + 0.125).abs() < 1e-3, "{x:?} {f}");
}

/// A search stopped early (budget of 12) and resumed from its checkpoint with the full budget
/// ends with exactly the evaluations and answer of an uninterrupted search.
#[test]
fn resumed_search_reaches_the_same_answer() {
    let starts = vec![vec![0.2, 0.3], vec![0.9, 0.1]];
    let straight = search(
        objective(),
        TrustRegion::new(settings(200), &starts).unwrap(),
        None,
        None,
        false,
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let ck = |budget| FileCheckpoint {
        dir: dir.path().to_path_buf(),
        variables: vec!["x".into(), "y".into()],
        constraints: vec!["sum".into()],
        budget,
    };
    let first = search(
        objective(),
        TrustRegion::new(settings(12), &starts).unwrap(),
        Some(ck(12)),
        None,
        false,
    )
    .unwrap();
    assert!(
        first.termination.contains("budget"),
        "{}",
        first.termination
    );
    assert!(first.solver.records.len() < straight.solver.records.len());
    assert!(dir.path().join("evaluations.csv").exists());
    // The fresh solver given here is replaced by the checkpoint's.
    let resumed = search(
        objective(),
        TrustRegion::new(settings(200), &[vec![0.0, 0.0]]).unwrap(),
        Some(ck(200)),
        None,
        false,
    )
    .unwrap();
    assert_eq!(resumed.solver.records.len(), straight.solver.records.len());
    assert_eq!(best(&resumed.solver), best(&straight.solver));
    assert_eq!(resumed.iterations, straight.iterations);
}

fn magswim(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_magswim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("magswim runs")
}

/// The carangiform's design file without its `[optimize]` table (so that `--vary` gives the
/// whole search space), written into `dir`; its path.
fn carangiform_without_search_space(dir: &std::path::Path, extra: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(common::repo("designs/carangiform.toml")).unwrap();
    let path = dir.join("design.toml");
    std::fs::write(
        &path,
        text.split("\n[optimize]").next().unwrap().to_string() + extra,
    )
    .unwrap();
    path
}

fn summary(dir: &std::path::Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap()
}

/// Starts `magswim ARGS` and returns once `out`/iterations.csv holds `n` iterations (or after
/// a minute).
fn spawn_until_iterations(args: &[&str], out: &std::path::Path, n: usize) -> std::process::Child {
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_magswim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let rows = || {
        std::fs::read_to_string(out.join("iterations.csv"))
            .map_or(0, |t| t.lines().count().saturating_sub(1))
    };
    let start = std::time::Instant::now();
    while rows() < n && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    child
}

/// A small search on the carangiform on the surrogate alone (no stability constraint, to stay
/// quick).
const SMALL: [&str; 12] = [
    "optimize",
    "--fidelity",
    "single",
    "--budget",
    "70",
    "--starts",
    "4",
    "--searches",
    "1",
    "--stability-axes",
    "none",
    "--json",
];

/// `magswim optimize` improves on the design it starts from; its exported design reloads to
/// the same blpc; a run killed part-way (SIGKILL, or SIGTERM for a graceful stop) and resumed
/// ends with the same answer and evaluation count as one never interrupted.
#[test]
fn optimize_command_improves_exports_and_resumes_after_a_kill() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    let mut args = SMALL.to_vec();
    let w = whole.to_str().unwrap();
    args.extend(["--out", w]);
    let o = magswim(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&whole);
    let best = s["best"]["blpc"].as_f64().unwrap();
    // The carangiform as designed (L0/L 0.55, L/W 1, 20 mT) swims at 0.0139 blpc.
    assert!(best > 1.5 * 0.0139, "best {best}");
    assert!(s["evaluations"].as_u64().unwrap() <= 70);
    let export = whole.join("best/design.toml");
    let o = magswim(&["simulate", export.to_str().unwrap(), "--json"]);
    let again: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((again["blpc"].as_f64().unwrap() - best).abs() < 1e-9 * best.abs());

    let cut = dir.path().join("cut");
    let c = cut.to_str().unwrap();
    let mut args = SMALL.to_vec();
    args.extend(["--out", c]);
    let mut child = spawn_until_iterations(&args, &cut, 2);
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !cut.join("summary.json").exists(),
        "the kill landed after the search finished"
    );
    let refused = magswim(&args);
    assert_eq!(
        refused.status.code(),
        Some(2),
        "an existing search needs --resume"
    );
    args.push("--resume");
    let o = magswim(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = summary(&cut);
    assert_eq!(r["best"], s["best"]);
    assert_eq!(r["evaluations"], s["evaluations"]);

    // SIGTERM (as Slurm sends before a time limit) stops after the current iteration, says so,
    // exits non-zero, and leaves a checkpoint that resumes to the same answer.
    let term = dir.path().join("term");
    let t = term.to_str().unwrap();
    let mut args = SMALL.to_vec();
    args.extend(["--out", t]);
    let child = spawn_until_iterations(&args, &term, 2);
    std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("interrupted after"),
        "{err}"
    );
    assert!(!term.join("summary.json").exists());
    args.push("--resume");
    let o = magswim(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(summary(&term)["best"], s["best"]);
}

/// Bad requests exit with code 2 and name the offending flag, before anything runs.
#[test]
fn optimize_rejects_bad_requests() {
    for (args, field) in [
        (vec!["--vary", "thickness=1:2"], "--vary"),
        (vec!["--vary", "l0_over_l=0.5:0.2"], "--vary l0_over_l"),
        (vec!["--vary", "l0_over_l=0.1:1.5"], "--vary l0_over_l"),
        (
            vec!["--vary", "field_mt=2:40"],
            "--vary field_mt upper bound",
        ),
        (vec!["--budget", "0"], "--budget"),
        (vec!["--budget", "20"], "--budget"),
        (vec!["--stability-axes", "w"], "--stability-axes"),
        (vec!["--bidirectional=-1"], "--bidirectional"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let mut a = vec!["optimize", "--out", dir.path().to_str().unwrap()];
        a.extend(args.iter().copied());
        let o = magswim(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(field), "{args:?}: {err}");
        assert!(!dir.path().join("problem.json").exists());
    }
}

/// Bounds and the coil limit can come from the design file's [optimize] table; a magnetization
/// direction can be a decision variable; the bi-directional constraint is honoured. At Fn = 5
/// the carangiform reverses completely (completeness 1), so its optimum stays feasible with it
/// (in the design's own corn syrup, Fn = 35, the flip folds it into self-contact instead).
#[test]
fn design_file_search_space_direction_variable_and_bidirectional_constraint() {
    let dir = tempfile::tempdir().unwrap();
    let design = carangiform_without_search_space(
        dir.path(),
        "\n[optimize]\ncoil_max_mt = 25.0\n[[optimize.vary]]\nname = \"l0_over_l\"\nlower = 0.5\nupper = 0.7\n",
    );
    let out = dir.path().join("out");
    let o = magswim(&[
        "optimize",
        design.to_str().unwrap(),
        "--fidelity",
        "single",
        "--fn",
        "5",
        "--vary",
        "direction_deg.1.xz=-30:30",
        "--budget",
        "40",
        "--starts",
        "4",
        "--searches",
        "1",
        "--stability-axes",
        "none",
        "--bidirectional",
        "0.9",
        "--cycles",
        "4",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    let names: Vec<&str> = s["variables"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["l0_over_l", "direction_deg.1.xz"]);
    let x = &s["best"]["x"];
    let l0 = x["l0_over_l"].as_f64().unwrap();
    let angle = x["direction_deg.1.xz"].as_f64().unwrap();
    assert!(
        (0.5..=0.7).contains(&l0) && (-30.0..=30.0).contains(&angle),
        "{x}"
    );
    let m = s["best"]["margins"]["bidirectional"].as_f64().unwrap();
    assert!(m >= 0.0, "bidirectional margin {m}");
    // The exported head magnetization points at the optimal angle in the x–z plane.
    let exported = std::fs::read_to_string(out.join("best/design.toml")).unwrap();
    let d: toml::Table = exported.parse().unwrap();
    let dir1 = d["magnetization"]["segments"][1]["direction"]
        .as_array()
        .unwrap();
    let (dx, dz) = (dir1[0].as_float().unwrap(), dir1[2].as_float().unwrap());
    assert!((dz.atan2(dx).to_degrees() - angle).abs() < 1e-9);
}

/// The variables a lab has change the design as stated: the film's thickness h scales Mn by
/// h⁻² (magnetic torque ∝ h, bending stiffness ∝ h³) and Fn by h⁻³ (drag unchanged, stiffness
/// ∝ h³); the directed field's swing half-angle and the frequency are set as given, the latter
/// scaling Fn linearly (drag ∝ ω); a harmonic profile's turns and phase are set as given.
/// Exact to round-off.
#[test]
fn lab_variables_change_the_design_as_stated() {
    use magswim::model::ModelKind;
    use magswim::params::Parameter;
    use magswim::setup::Setup;
    let base = Setup::load(
        &common::repo("designs/carangiform.toml"),
        &[],
        &[ModelKind::Surrogate],
    )
    .unwrap();
    let at = |name: &str, v: f64| {
        base.with(&[(Parameter::parse(name, "test").unwrap(), v)])
            .design()
            .unwrap()
    };
    let d0 = base.design().unwrap();
    let (h0, n0) = (d0.geometry.thickness_mm, d0.nondim());
    let d = at("geometry.thickness_mm", 2.0 * h0);
    let n = d.nondim();
    assert!((n.mn / n0.mn - 0.25).abs() < 1e-12, "{} {}", n.mn, n0.mn);
    assert!(
        (n.fn_ / n0.fn_ - 0.125).abs() < 1e-12,
        "{} {}",
        n.fn_,
        n0.fn_
    );
    assert_eq!(n.l0_over_l, n0.l0_over_l);
    let d = at("field.half_angle_deg", 30.0);
    assert_eq!(d.field.half_angle_deg, Some(30.0));
    let d = at("frequency_hz", 2.0 * d0.field.frequency_hz);
    assert!((d.nondim().fn_ / n0.fn_ - 2.0).abs() < 1e-12);
    assert_eq!(d.nondim().mn, n0.mn);
    // A harmonic profile's turns and phase, on the anguilliform.
    let eel = Setup::load(
        &common::repo("designs/anguilliform.toml"),
        &[],
        &[ModelKind::Surrogate],
    )
    .unwrap();
    let d = eel
        .with(&[
            (
                Parameter::parse("magnetization.turns", "test").unwrap(),
                1.5,
            ),
            (
                Parameter::parse("magnetization.phase_deg", "test").unwrap(),
                30.0,
            ),
        ])
        .design()
        .unwrap();
    match &d.magnetization {
        magswim::design::Magnetization::Harmonic(h) => {
            assert_eq!((h.turns, h.phase_deg), (1.5, 30.0));
        }
        other => panic!("the anguilliform's profile is harmonic: {other:?}"),
    }
}

/// A multi-fidelity search small enough for a test: one variable (on a design file without
/// its own search space), the coarse full model of elements 0.12 L and 40 steps a cycle, 2
/// cycles, no tilt check (a few seconds a run). The design's path follows.
const MULTI: [&str; 19] = [
    "optimize",
    "--vary",
    "l0_over_l=0.4:0.8",
    "--stability-axes",
    "none",
    "--budget",
    "20",
    "--starts",
    "3",
    "--searches",
    "1",
    "--cycles",
    "2",
    "--set",
    "full.element_size_over_l=0.12",
    "--set",
    "full.steps_per_cycle=40",
    "--full-budget",
    "12",
];

/// The main job is multi-fidelity: it ends confirmed and exports a design whose spec gives both
/// models' predictions (the full model's equal to its run in the search), the confirmation and
/// the full-model runs spent. Asked to confirm within 0.1 % with a budget of six runs, it ends
/// unconfirmed, exits 1 and exports nothing; a larger budget with --resume keeps its runs and
/// continues.
#[test]
fn multi_fidelity_job_exports_only_a_confirmed_design() {
    let dir = tempfile::tempdir().unwrap();
    let design = carangiform_without_search_space(dir.path(), "");
    let design = design.to_str().unwrap();
    let out = dir.path().join("confirmed");
    let mut args = MULTI.to_vec();
    args.extend([design, "--out", out.to_str().unwrap()]);
    let o = magswim(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert_eq!(s["ending"]["kind"], "confirmed", "{s}");
    let spec: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("best/spec.json")).unwrap()).unwrap();
    let full = spec["predictions"]["full"]["blpc"].as_f64().unwrap();
    let searched = s["best"]["full_blpc"].as_f64().unwrap();
    assert!(
        (full - searched).abs() <= 1e-9 * searched.abs(),
        "{full} {searched}"
    );
    assert!(spec["predictions"]["surrogate"]["blpc"].is_f64());
    let c = &spec["extra"]["confirmation"];
    assert_eq!(c["full_model_runs"], s["full_model_runs"]);
    assert!(c["validation"].is_string(), "{c}");
    assert!(s["full_model_runs"].as_u64().unwrap() <= 12);

    let out = dir.path().join("unconfirmed");
    let mut args = MULTI.to_vec();
    args[18] = "6";
    args.extend([
        design,
        "--confirm-tolerance",
        "0.001",
        "--out",
        out.to_str().unwrap(),
    ]);
    let o = magswim(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("no design confirmed"), "{err}");
    assert!(!out.join("best").exists());
    assert!(
        std::fs::read_to_string(out.join("report.md"))
            .unwrap()
            .contains("Not confirmed")
    );
    let before: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("multifidelity.json")).unwrap()).unwrap();
    let ran = before["records"].as_array().unwrap().len();
    args[18] = "12";
    args.push("--resume");
    let o = magswim(&args);
    assert!(
        o.status.code().is_some(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let after: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("multifidelity.json")).unwrap()).unwrap();
    let records = after["records"].as_array().unwrap();
    assert!(
        records.len() > ran,
        "the larger budget continued the search"
    );
    assert_eq!(records[..ran], before["records"].as_array().unwrap()[..]);
}

/// `--objective speed` maximizes the speed in mm/s: the best objective is the exported design's
/// predicted speed_mm_per_s, not its blpc.
#[test]
fn speed_objective_is_millimetres_per_second() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("speed");
    let mut args = SMALL.to_vec();
    args[4] = "12";
    args[6] = "2";
    args.extend(["--objective", "speed", "--out", out.to_str().unwrap()]);
    let o = magswim(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let best = summary(&out)["best"]["blpc"].as_f64().unwrap();
    let spec: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("best/spec.json")).unwrap()).unwrap();
    let p = &spec["predictions"]["surrogate"];
    let speed = p["speed_mm_per_s"].as_f64().unwrap();
    assert!((best - speed).abs() <= 1e-9 * speed.abs(), "{best} {speed}");
    assert!((best - p["blpc"].as_f64().unwrap()).abs() > 1e-3);
}

/// `--versatile` asks for stability about all three axes and reversal with completeness ≥ 0.9;
/// `--pareto` writes every swimming evaluation with its versatility (the smallest of those two
/// margins), and the points it marks as the front are exactly the non-dominated ones. Without a
/// versatility margin `--pareto` is refused before any run.
#[test]
fn versatile_constraints_and_the_pareto_front() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let o = out.to_str().unwrap();
    let small = [
        "optimize",
        "--fidelity",
        "single",
        "--budget",
        "20",
        "--starts",
        "6",
        "--cycles",
        "2",
    ];
    let mut args = small.to_vec();
    args.extend([
        "--versatile",
        "--bidirectional",
        "0.5",
        "--pareto",
        "--out",
        o,
    ]);
    magswim(&args);
    let problem: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("problem.json")).unwrap()).unwrap();
    assert_eq!(
        problem["stability"]["axes"],
        serde_json::json!(["x", "y", "z"])
    );
    assert_eq!(problem["bidirectional_min_completeness"], 0.9);
    let (header, rows) = magswim::io::csv::read_rows(&out.join("pareto.csv"), false).unwrap();
    assert!(header.ends_with(&["blpc".into(), "versatility".into(), "on_front".into()]));
    let n = header.len();
    let pts: Vec<(f64, f64, bool)> = rows
        .iter()
        .map(|r| {
            (
                r[n - 3].parse().unwrap(),
                r[n - 2].parse().unwrap(),
                &r[n - 1] == "true",
            )
        })
        .collect();
    assert!(pts.len() >= 5, "{} swimming points", pts.len());
    for p in &pts {
        let dominated = pts
            .iter()
            .any(|q| q.0 >= p.0 && q.1 >= p.1 && (q.0 > p.0 || q.1 > p.1));
        assert_eq!(p.2, !dominated, "{p:?}");
    }
    assert!(out.join("pareto.png").exists() && out.join("pareto.md").exists());

    let mut args = small.to_vec();
    args.extend(["--stability-axes", "none", "--pareto", "--out", o]);
    let bad = magswim(&args);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--pareto"));
}

/// `--space paper` searches the paper's non-dimensional space: L0/L, L/W, Mn ∈ [1, 500] and
/// Fn ∈ [5, 30] with no coil limit, and the exported design has the Mn and Fn the search
/// found; in the lab space Mn is not a variable (the coil limit is on the field).
#[test]
fn paper_space_varies_mn_and_fn() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p");
    let args = [
        "optimize",
        "--space",
        "paper",
        "--fidelity",
        "single",
        "--budget",
        "14",
        "--starts",
        "4",
        "--cycles",
        "2",
        "--stability-axes",
        "none",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = magswim(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let problem: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("problem.json")).unwrap()).unwrap();
    let vars: Vec<(String, f64, f64)> = problem["variables"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| {
            (
                v["name"].as_str().unwrap().to_string(),
                v["lower"].as_f64().unwrap(),
                v["upper"].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        vars,
        [
            ("l0_over_l", 0.1, 1.0),
            ("aspect_ratio", 1.0, 8.0),
            ("mn", 1.0, 500.0),
            ("fn", 5.0, 30.0)
        ]
        .map(|(n, l, u)| (n.to_string(), l, u))
        .to_vec()
    );
    assert!(problem["coil_max_mt"].is_null());
    let best = &summary(&out)["best"]["x"];
    let spec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("best/spec.json")).unwrap())
            .unwrap();
    for (key, name) in [("mn", "mn"), ("fn", "fn")] {
        let found = best[key].as_f64().unwrap();
        let exported = spec["nondimensional"][name].as_f64().unwrap();
        assert!(
            (exported / found - 1.0).abs() < 1e-9,
            "{key}: {exported} vs {found}"
        );
    }
    let lab = magswim(&[
        "optimize",
        "--fidelity",
        "single",
        "--vary",
        "mn=10:100",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!lab.status.success());
    assert!(String::from_utf8_lossy(&lab.stderr).contains("--space paper"));
}
