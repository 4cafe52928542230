//! Reliability: the bad inputs and faults found by trying magswim as a new user would, each a
//! regression test. Bad input exits with code 2, names the field and its range and writes
//! nothing; a sweep never mixes or duplicates results.
mod common;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn magswim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_magswim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("magswim runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Exit code 2, every needle in stderr, no panic and nothing on stdout.
fn refused(args: &[&str], needles: &[&str]) -> String {
    let o = magswim(args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks {n:?}: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(o.stdout.is_empty(), "{args:?}");
    err
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The carangiform design with `edit` applied to its text, in `dir`.
fn edited(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(common::repo("designs/carangiform.toml")).unwrap();
    let path = dir.join("edited.toml");
    std::fs::write(&path, edit(text)).unwrap();
    path
}

/// A plan file in `dir` over the drag-induced design (short runs).
fn plan(dir: &Path, design: &Path, axes: &str) -> PathBuf {
    let path = dir.join("plan.toml");
    std::fs::write(
        &path,
        format!(
            "design = {:?}\ncycles = 2\nsets = [\"surrogate.steps_per_cycle=40\"]\n{axes}",
            s(design)
        ),
    )
    .unwrap();
    path
}

/// Plans of any size are checked at once, before anything is allocated or written: huge step
/// counts, a float step count, and a product of axes that overflows 64 bits.
#[test]
fn huge_plans_are_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let design = common::repo("designs/drag-induced.toml");
    let axis = |name: &str, steps: &str| {
        format!(
            "[[axes]]\nname = \"{name}\"\nrange = {{ from = 1.0, to = 2.0, steps = {steps} }}\n"
        )
    };
    let four: String = ["mn", "fn", "l0_over_l", "aspect_ratio"]
        .iter()
        .map(|n| axis(n, "65536"))
        .collect();
    for (axes, needle) in [
        (axis("mn", "4611686018427387904"), "range.steps"),
        (axis("mn", "100000000"), "range.steps"),
        (axis("mn", "1e12"), "steps"),
        (four, "max_points"),
    ] {
        let p = plan(dir.path(), &design, &axes);
        let out = dir.path().join("out");
        let t = std::time::Instant::now();
        refused(&["sweep", s(&p), "--out", s(&out)], &[needle]);
        assert!(t.elapsed().as_secs() < 20, "{axes}");
        assert!(!out.exists());
    }
    // max_points raises the cap, within its own range.
    let p = plan(
        dir.path(),
        &design,
        &format!("max_points = 0\n{}", axis("mn", "3")),
    );
    refused(
        &["sweep", s(&p), "--out", s(&dir.path().join("o"))],
        &["max_points"],
    );
}

/// Numbers outside their physical range are refused with the range named: a thickness of
/// 1e-308 mm (Mn and Fn would be infinite), a non-finite coil limit in the [optimize] table,
/// zero and non-finite directions.
#[test]
fn unphysical_numbers_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    type Edit = Box<dyn Fn(String) -> String>;
    let cases: Vec<(Edit, Vec<&str>)> = vec![
        (
            Box::new(|t| t.replace("thickness_mm = 0.185", "thickness_mm = 1e-308")),
            vec!["geometry.thickness_mm", "[0.0001, "],
        ),
        (
            Box::new(|t| t.replace("coil_max_mt = 20.0", "coil_max_mt = nan")),
            vec!["optimize.coil_max_mt", "(0, 10000]"],
        ),
        (
            Box::new(|t| t.replace("axis = [1.0, 0.0, 0.0]", "axis = [0.0, 0.0, 0.0]")),
            vec!["field.axis", "non-zero"],
        ),
        (
            Box::new(|t| t.replace("axis = [1.0, 0.0, 0.0]", "axis = [inf, 0.0, 0.0]")),
            vec!["field.axis", "finite"],
        ),
    ];
    let original = std::fs::read_to_string(common::repo("designs/carangiform.toml")).unwrap();
    for (edit, needles) in cases {
        assert_ne!(edit(original.clone()), original, "the edit applies");
        let path = edited(dir.path(), edit);
        let out = dir.path().join("out");
        refused(&["simulate", s(&path), "--out", s(&out)], &needles);
        refused(&["export", s(&path), "--out", s(&out)], &needles);
        assert!(!out.exists());
    }
    refused(
        &[
            "simulate",
            "designs/carangiform.toml",
            "--set",
            "fluid.viscosity_pa_s=1e-300",
        ],
        &["fluid.viscosity_pa_s", "[0.000001, 1000000]"],
    );
}

/// A direction of any finite, non-zero size is a direction: the carangiform's field axis scaled
/// by 1e200 and its head magnetization by 1e154 give exactly the blpc of the unit vectors.
#[test]
fn huge_direction_vectors_normalize_without_overflow() {
    let dir = tempfile::tempdir().unwrap();
    let blpc = |path: &Path| {
        json(&magswim(&["simulate", s(path), "--cycles", "2", "--json"]))["blpc"]
            .as_f64()
            .unwrap()
    };
    let plain = blpc(&common::repo("designs/carangiform.toml"));
    assert!(plain.abs() > 1e-3, "{plain}");
    let path = edited(dir.path(), |t| {
        t.replace("axis = [1.0, 0.0, 0.0]", "axis = [1e200, 0.0, 0.0]")
            .replace(
                "direction = [1.0, 0.0, 0.0]",
                "direction = [1e154, 0.0, 0.0]",
            )
    });
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("1e200") && text.contains("1e154"),
        "edits applied"
    );
    assert_eq!(blpc(&path), plain);
}

/// Every numeric flag reaches its range check, negative values included, and an --out that is a
/// file or cannot be made is bad input.
#[test]
fn flags_are_range_checked_and_out_must_be_writable() {
    let dir = tempfile::tempdir().unwrap();
    let d = "designs/carangiform.toml";
    refused(&["simulate", d, "--mn", "-1"], &["--mn", "[0, "]);
    refused(
        &["simulate", d, "--cycles", "-1"],
        &["--cycles", "[1, 100000]"],
    );
    refused(
        &["stability", d, "--tolerance", "-0.5"],
        &["--tolerance", "(0, 10]"],
    );
    refused(
        &["deform", d, "--field-mt", "-2", "--angle", "90"],
        &["--field-mt", "[0, 10000]"],
    );
    refused(
        &["optimize", "--budget", "-5"],
        &["--budget", "[1, 100000]"],
    );
    refused(&["optimize", "--coil-max-mt", "-1"], &["--coil-max-mt"]);
    let file = dir.path().join("a_file");
    std::fs::write(&file, b"x").unwrap();
    refused(
        &["simulate", d, "--cycles", "1", "--out", s(&file)],
        &["--out"],
    );
    refused(
        &["simulate", d, "--cycles", "1", "--out", "/proc/magswim/out"],
        &["--out"],
    );
    let p = plan(
        dir.path(),
        &common::repo("designs/drag-induced.toml"),
        "[[axes]]\nname = \"mn\"\nvalues = [30.0]\n",
    );
    refused(&["sweep", s(&p), "--out", s(&file)], &["--out"]);
}

/// --l0-over-l 0, inside its range, is accepted for every paper swimmer (the rescaled lengths
/// once summed to 1 + 2e-16 and a segment reached 1.0000000000000002).
#[test]
fn zero_magnetized_fraction_is_accepted() {
    for d in [
        "finger-shaped",
        "field-induced",
        "drag-induced",
        "carangiform",
        "anguilliform",
    ] {
        let o = magswim(&[
            "simulate",
            &format!("designs/{d}.toml"),
            "--l0-over-l",
            "0",
            "--cycles",
            "1",
            "--set",
            "surrogate.steps_per_cycle=20",
            "--json",
        ]);
        let v = json(&o);
        assert_eq!(v["l0_over_l"].as_f64(), Some(0.0), "{d}");
    }
}

/// An exported design reloads to its predictions under every kind of override: design paths,
/// the non-dimensional flags, surrogate, full-model and regime settings.
#[test]
fn exports_carry_every_override() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("spec");
    let o = magswim(&[
        "export",
        "designs/carangiform.toml",
        "--set",
        "geometry.thickness_mm=0.2",
        "--mn",
        "150",
        "--fn",
        "8",
        "--l0-over-l",
        "0.6",
        "--aspect-ratio",
        "1.5",
        "--set",
        "surrogate.drag.broadside_factor=1.5",
        "--set",
        "regimes.floppy_blpc=0.001",
        "--set",
        "full.element_size_over_l=0.2",
        "--set",
        "full.steps_per_cycle=12",
        "--verify",
        "full",
        "--cycles",
        "2",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let spec: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("spec.json")).unwrap()).unwrap();
    for model in ["surrogate", "full"] {
        let predicted = &spec["predictions"][model];
        let v = json(&magswim(&[
            "simulate",
            s(&out.join("design.toml")),
            "--model",
            model,
            "--cycles",
            "2",
            "--json",
        ]));
        for key in ["blpc", "mn", "fn", "l0_over_l", "aspect_ratio", "status"] {
            assert_eq!(v[key], predicted[key], "{model} {key}");
        }
    }
}

/// A baseline that is not a finished sweep over the same variables is refused before the
/// search starts: nothing is written.
#[test]
fn optimize_checks_the_baseline_first() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("opt");
    refused(
        &[
            "optimize",
            "--baseline",
            s(&dir.path().join("no-such-sweep")),
            "--out",
            s(&out),
        ],
        &["--baseline"],
    );
    assert!(!out.exists());
}

/// The rows of a sweep directory.
fn rows(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("results.csv"))
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

/// A second sweep into a directory in use is refused (exit 2, the holder named), and so is a
/// --resume beside the running sweep; the first sweep finishes with each point once.
#[test]
fn concurrent_writers_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let slow = dir.path().join("slow.toml");
    std::fs::write(
        &slow,
        format!(
            "design = {:?}\ncycles = 4\nsets = [\"surrogate.steps_per_cycle=400\"]\n\
             [[axes]]\nname = \"mn\"\nvalues = [20.0, 30.0, 40.0, 50.0, 60.0]\n\
             [[axes]]\nname = \"fn\"\nvalues = [1.0, 2.0, 3.0, 4.0]\n",
            s(&common::repo("designs/drag-induced.toml"))
        ),
    )
    .unwrap();
    let out = dir.path().join("busy");
    let mut first = Command::new(env!("CARGO_BIN_EXE_magswim"))
        .args(["sweep", s(&slow), "--out", s(&out), "--threads", "1"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t = std::time::Instant::now();
    while !out.join("manifest.json").exists() {
        assert!(t.elapsed().as_secs() < 30, "the first sweep did not start");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    refused(
        &["sweep", s(&slow), "--out", s(&out)],
        &["--out", "in use", "pid"],
    );
    refused(
        &["sweep", s(&slow), "--out", s(&out), "--resume"],
        &["--out", "in use"],
    );
    assert!(first.wait().unwrap().success());
    let r = rows(&out);
    assert_eq!(r.len(), 21, "header and 20 points");
    let mut points: Vec<&str> = r[1..]
        .iter()
        .map(|l| l.split(',').next().unwrap())
        .collect();
    points.dedup();
    assert_eq!(points.len(), 20);
}

/// A --resume after the design, one of its presets or a model settings file changed is refused
/// and names the file; with the inputs as they were it completes.
#[test]
fn resume_with_changed_inputs_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    // A private copy of the design and of models/, which the design finds next to it.
    let models = dir.path().join("models");
    for sub in ["", "materials", "fluids"] {
        std::fs::create_dir_all(models.join(sub)).unwrap();
        for e in std::fs::read_dir(common::repo("models").join(sub)).unwrap() {
            let e = e.unwrap();
            if e.path().is_file() {
                std::fs::copy(e.path(), models.join(sub).join(e.file_name())).unwrap();
            }
        }
    }
    let design = dir.path().join("drag-induced.toml");
    std::fs::copy(common::repo("designs/drag-induced.toml"), &design).unwrap();
    let p = plan(
        dir.path(),
        &design,
        "[[axes]]\nname = \"mn\"\nvalues = [30.0, 60.0]\n",
    );
    let out = dir.path().join("out");
    let o = magswim(&["sweep", s(&p), "--out", s(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = magswim(&["sweep", s(&p), "--out", s(&out), "--resume"]);
    assert!(o.status.success(), "unchanged inputs resume");
    let material = std::fs::read_dir(models.join("materials"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    for changed in [design.clone(), models.join("surrogate.toml"), material] {
        let before = std::fs::read(&changed).unwrap();
        let mut after = before.clone();
        after.extend_from_slice(b"\n# edited\n");
        std::fs::write(&changed, &after).unwrap();
        let name = changed.file_name().unwrap().to_str().unwrap();
        refused(
            &["sweep", s(&p), "--out", s(&out), "--resume"],
            &["--resume", "inputs changed", name],
        );
        std::fs::write(&changed, &before).unwrap();
    }
}

/// A sweep directory whose rows.csv holds a point twice (an earlier fault) still completes on
/// --resume, with each point once in results.csv.
#[test]
fn duplicated_rows_are_repaired() {
    let dir = tempfile::tempdir().unwrap();
    let p = plan(
        dir.path(),
        &common::repo("designs/drag-induced.toml"),
        "[[axes]]\nname = \"mn\"\nvalues = [30.0, 45.0, 60.0]\n",
    );
    let out = dir.path().join("out");
    assert!(
        magswim(&["sweep", s(&p), "--out", s(&out)])
            .status
            .success()
    );
    let expected = rows(&out);
    let text = std::fs::read_to_string(out.join("rows.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // Keep the header, point rows 1 and 2 twice, and drop the third: resume reruns it.
    let row = |k: &str| *lines.iter().find(|l| l.starts_with(k)).unwrap();
    let damaged = [lines[0], row("1,"), row("2,"), row("1,"), row("2,")].join("\n") + "\n";
    std::fs::write(out.join("rows.csv"), damaged).unwrap();
    std::fs::remove_file(out.join("results.csv")).unwrap();
    assert!(
        magswim(&["sweep", s(&p), "--out", s(&out), "--resume"])
            .status
            .success()
    );
    assert_eq!(rows(&out), expected);
}

/// A staging directory left by a killed run (nobody holds its lock) is removed by the next run
/// into the same place; the run's own output is complete.
#[test]
fn stale_staging_is_removed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let stale = dir.path().join(".run.staging.999999.0");
    std::fs::create_dir(&stale).unwrap();
    std::fs::write(stale.join("trajectory.csv"), b"half").unwrap();
    let o = magswim(&[
        "simulate",
        "designs/carangiform.toml",
        "--cycles",
        "1",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, ["run"]);
    assert!(out.join("summary.json").is_file());
}
