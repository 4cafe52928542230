//! `magswim sweep` and `magswim merge`: resuming after a kill, shards, bad plans.
mod common;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn magswim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_magswim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("magswim runs")
}

fn ok(args: &[&str]) -> Output {
    let o = magswim(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A plan in `dir` on the drag-induced design with the given axes block.
fn plan(dir: &Path, cycles: usize, axes: &str) -> PathBuf {
    let path = dir.join("plan.toml");
    let design = common::repo("designs/drag-induced.toml");
    std::fs::write(
        &path,
        format!(
            "design = {:?}\ncycles = {cycles}\nsets = [\"surrogate.steps_per_cycle=60\"]\n{axes}",
            s(&design)
        ),
    )
    .unwrap();
    path
}

const AXES: &str = "[[axes]]\nname = \"mn\"\nvalues = [20.0, 40.0, 60.0, 80.0]\n\
                    [[axes]]\nname = \"fn\"\nrange = { from = 1.0, to = 4.0, steps = 4 }\n";

/// A sweep killed part-way and resumed writes the same results.csv as one never interrupted, and
/// the resumed run recomputes none of the rows already written.
#[test]
fn killed_sweep_resumes_to_the_same_csv() {
    let dir = tempfile::tempdir().unwrap();
    let p = plan(dir.path(), 4, AXES);
    let whole = dir.path().join("whole");
    ok(&["sweep", s(&p), "--out", s(&whole), "--threads", "2"]);
    let expected = std::fs::read(whole.join("results.csv")).unwrap();
    assert_eq!(String::from_utf8_lossy(&expected).lines().count(), 17);

    let cut = dir.path().join("cut");
    let mut child = Command::new(env!("CARGO_BIN_EXE_magswim"))
        .args(["sweep", s(&p), "--out", s(&cut), "--threads", "1"])
        .spawn()
        .unwrap();
    let rows = cut.join("rows.csv");
    let written =
        || std::fs::read_to_string(&rows).map_or(0, |t| t.lines().count().saturating_sub(1));
    let start = std::time::Instant::now();
    while written() < 3 && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = written();
    assert!(
        (3..16).contains(&before),
        "kill landed after {before} of 16 rows"
    );
    assert!(
        !cut.join("results.csv").exists(),
        "results.csv must wait for every point"
    );
    // Without --resume the directory is refused; with it, only the missing points run.
    let refused = magswim(&["sweep", s(&p), "--out", s(&cut)]);
    assert_eq!(refused.status.code(), Some(2));
    let o = ok(&["sweep", s(&p), "--out", s(&cut), "--resume", "--json"]);
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["already_done"].as_u64().unwrap() as usize, before);
    assert_eq!(report["ran"].as_u64().unwrap() as usize, 16 - before);
    assert_eq!(std::fs::read(cut.join("results.csv")).unwrap(), expected);
}

/// Shards K/3 partition the plan: merged, they give the unsharded CSV; a missing or repeated
/// shard is reported and fails the merge.
#[test]
fn shards_partition_the_plan_and_merge_back() {
    let dir = tempfile::tempdir().unwrap();
    let p = plan(dir.path(), 2, AXES);
    let whole = dir.path().join("whole");
    ok(&["sweep", s(&p), "--out", s(&whole)]);
    let shards: Vec<PathBuf> = (0..3)
        .map(|k| dir.path().join(format!("shard-{k}")))
        .collect();
    for (k, d) in shards.iter().enumerate() {
        let o = ok(&[
            "sweep",
            s(&p),
            "--out",
            s(d),
            "--shard",
            &format!("{k}/3"),
            "--json",
        ]);
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(r["shard_points"], [6, 5, 5][k]);
    }
    let merged = dir.path().join("merged.csv");
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(|d| s(d)));
    args.extend(["--out", s(&merged), "--json"]);
    let o = ok(&args);
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["rows"], 16);
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(whole.join("results.csv")).unwrap()
    );

    let partial = magswim(&[
        "merge",
        s(&shards[0]),
        s(&shards[1]),
        "--out",
        s(&merged),
        "--json",
    ]);
    assert!(!partial.status.success());
    let r: serde_json::Value = serde_json::from_slice(&partial.stdout).unwrap();
    assert_eq!(r["missing"], serde_json::json!([2, 5, 8, 11, 14]));
    let twice = magswim(&[
        "merge",
        s(&shards[0]),
        s(&shards[0]),
        s(&shards[1]),
        s(&shards[2]),
        "--out",
        s(&merged),
        "--json",
    ]);
    assert!(!twice.status.success());
    let r: serde_json::Value = serde_json::from_slice(&twice.stdout).unwrap();
    assert_eq!(r["duplicates"], serde_json::json!([0, 3, 6, 9, 12, 15]));
}

/// Bad plans fail with exit code 2 and the field named, before any point runs (no output).
#[test]
fn bad_plans_fail_before_any_point_runs() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "[[axes]]\nname = \"mn\"\nrange = { from = 0.0, to = 100.0, steps = 0 }\n",
            "range",
        ),
        ("[[axes]]\nname = \"mn\"\nvalues = []\n", "empty"),
        (
            "[[axes]]\nname = \"stiffness\"\nvalues = [1.0]\n",
            "unknown parameter",
        ),
        ("[[axes]]\nname = \"mn\"\nvalues = [10.0, -5.0]\n", "--mn"),
        (
            "[[axes]]\nname = \"geometry.colour\"\nvalues = [1.0]\n",
            "colour",
        ),
        ("", "axes"),
    ];
    for (k, (axes, needle)) in cases.iter().enumerate() {
        let sub = dir.path().join(format!("case{k}"));
        std::fs::create_dir(&sub).unwrap();
        let p = plan(&sub, 1, axes);
        let out = sub.join("out");
        let o = magswim(&["sweep", s(&p), "--out", s(&out)]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "case {k}: {err}");
        assert!(err.contains(needle), "case {k}: {err}");
        assert!(!out.exists(), "case {k}: output written");
    }
    for bad in ["3/3", "1", "a/b", "0/0"] {
        let p = plan(dir.path(), 1, AXES);
        let o = magswim(&[
            "sweep",
            s(&p),
            "--shard",
            bad,
            "--out",
            s(&dir.path().join("x")),
        ]);
        assert_eq!(o.status.code(), Some(2), "--shard {bad}");
    }
}

/// `plot` writes a PNG and an SVG and reports the largest blpc among runs that completed; an
/// unknown column is bad input (exit code 2, the option and the allowed columns named).
#[test]
fn plot_writes_the_map_and_names_the_maximum() {
    let dir = tempfile::tempdir().unwrap();
    let p = plan(dir.path(), 2, AXES);
    let out = dir.path().join("run");
    ok(&["sweep", s(&p), "--out", s(&out)]);
    let results = out.join("results.csv");
    let prefix = dir.path().join("map");
    let o = ok(&[
        "plot",
        s(&results),
        "--x",
        "mn",
        "--y",
        "fn",
        "--out",
        s(&prefix),
    ]);
    let png = std::fs::read(dir.path().join("map.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(dir.path().join("map.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("blpc over mn"));
    // The reported maximum is the largest blpc of a completed run in the CSV.
    let mut r = csv::Reader::from_path(&results).unwrap();
    let h = r.headers().unwrap().clone();
    let (ib, is) = (
        h.iter().position(|c| c == "blpc").unwrap(),
        h.iter().position(|c| c == "status").unwrap(),
    );
    let best = r
        .records()
        .map(|x| x.unwrap())
        .filter(|x| !matches!(&x[is], "self_contact" | "diverged"))
        .map(|x| x[ib].parse::<f64>().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    let line = String::from_utf8_lossy(&o.stdout);
    assert!(
        line.contains(&format!("max blpc = {}", magswim::plot::short(best))),
        "{line} vs {best}"
    );
    let bad = magswim(&[
        "plot",
        s(&results),
        "--x",
        "stiffness",
        "--y",
        "fn",
        "--out",
        s(&prefix),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--x"));
}

/// `verify` reruns a sweep's fastest points and a design on both models: one row each, the
/// agreement figures, the parity plot.
#[test]
fn verify_compares_both_models_on_a_sweep_and_a_design() {
    let dir = tempfile::tempdir().unwrap();
    let design = common::repo("designs/carangiform.toml");
    let path = dir.path().join("plan.toml");
    std::fs::write(
        &path,
        format!(
            "design = {:?}\ncycles = 2\n[[axes]]\nname = \"mn\"\nvalues = [300.0, 500.0]\n",
            s(&design)
        ),
    )
    .unwrap();
    let sweep = dir.path().join("sweep");
    ok(&["sweep", s(&path), "--out", s(&sweep)]);
    let out = dir.path().join("verify");
    let o = ok(&[
        "verify",
        s(&sweep),
        "designs/drag-induced.toml",
        "--top",
        "2",
        "--set",
        "full.element_size_over_l=0.15",
        "--set",
        "full.steps_per_cycle=20",
        "--out",
        s(&out),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3, "{v}");
    assert!(
        rows[0]["label"].as_str().unwrap().contains("mn=500"),
        "fastest first: {v}"
    );
    let a = &v["agreement"];
    assert_eq!(a["designs"], 3);
    assert!(a["rank_correlation"].as_f64().unwrap().abs() <= 1.0);
    for f in ["verify.csv", "summary.json", "parity.png", "parity.svg"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
}
