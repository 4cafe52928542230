//! The command line: JSON output, and bad input that fails clearly (exit code 2, the field and
//! its allowed range named, nothing written).
mod common;
use std::process::Command;

fn magswim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_magswim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("binary runs")
}

/// Writes the carangiform design with `edit` applied to its text into a temporary directory.
fn edited(edit: impl Fn(String) -> String) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(common::repo("designs/carangiform.toml")).unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, edit(text)).unwrap();
    (dir, path.display().to_string())
}

fn assert_bad(args: &[&str], out_dir: &std::path::Path, needles: &[&str]) {
    let out = magswim(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "exit code for {args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks {n:?}: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out_dir.exists(), "{} was written", out_dir.display());
    assert!(out.stdout.is_empty());
}

#[test]
fn bad_design_files_fail_with_the_field_named() {
    type Edit = Box<dyn Fn(String) -> String>;
    let cases: Vec<(Edit, Vec<&str>)> = vec![
        (
            Box::new(|t: String| t.replace("length_mm = 5.0\n", "")),
            vec!["geometry", "length_mm"],
        ),
        (
            Box::new(|t: String| t.replace("thickness_mm = 0.185", "thickness_mm = -0.1")),
            vec!["geometry.thickness_mm", "[0.0001, "],
        ),
        (
            Box::new(|t: String| t.replace("length = 0.55", "length = 0.75")),
            vec!["magnetization.segments", "add up to 1"],
        ),
        (
            Box::new(|t: String| t.replace("half_angle_deg = 45.0", "half_angle_deg = nan")),
            vec!["field.half_angle_deg", "(0, 180]"],
        ),
        (
            Box::new(|t: String| {
                t.replace("kind = \"directed_oscillation\"", "kind = \"spinning\"")
            }),
            vec!["field.kind", "rotating"],
        ),
    ];
    for (edit, needles) in cases {
        let (dir, path) = edited(edit);
        let out = dir.path().join("out");
        assert_bad(
            &["simulate", &path, "--out", out.to_str().unwrap()],
            &out,
            &needles,
        );
    }
}

#[test]
fn bad_overrides_fail_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let d = "designs/carangiform.toml";
    assert_bad(
        &["simulate", d, "--l0-over-l", "1.5", "--out", o],
        &out,
        &["--l0-over-l", "[0, 1]"],
    );
    assert_bad(
        &["simulate", d, "--mn=-3", "--out", o],
        &out,
        &["--mn", "[0, "],
    );
    assert_bad(
        &["simulate", d, "--set", "geometry.width_mm=0", "--out", o],
        &out,
        &["geometry.width_mm"],
    );
    assert_bad(
        &[
            "simulate",
            d,
            "--set",
            "surrogate.steps_per_cycle=2",
            "--out",
            o,
        ],
        &out,
        &["surrogate.steps_per_cycle", "[10, "],
    );
    assert_bad(
        &["simulate", "designs/missing.toml", "--out", o],
        &out,
        &["designs/missing.toml"],
    );
    assert_bad(
        &["reverse", d, "--turn-cycles", "3"],
        &out,
        &["--turn-cycles", "turn-over only"],
    );
    assert_bad(
        &[
            "reverse",
            d,
            "--protocol",
            "turn-over",
            "--turn-cycles",
            "0",
        ],
        &out,
        &["--turn-cycles"],
    );
    assert_bad(
        &[
            "optimize",
            d,
            "--fidelity",
            "single",
            "--cluster",
            "slurm",
            "--out",
            o,
        ],
        &out,
        &["--cluster", "--fidelity multi"],
    );
    assert_bad(
        &[
            "optimize",
            d,
            "--cluster",
            "slurm",
            "--slurm-cpus",
            "0",
            "--out",
            o,
        ],
        &out,
        &["--slurm-cpus"],
    );
}

#[test]
fn simulate_json_reports_the_documented_fields() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = magswim(&[
        "simulate",
        "designs/field-induced.toml",
        "--mn",
        "398",
        "--fn",
        "5",
        "--cycles",
        "2",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "design",
        "model",
        "mn",
        "fn",
        "l0_over_l",
        "aspect_ratio",
        "l_bar_mm",
        "blpc",
        "speed_mm_per_s",
        "per_cycle_blpc",
        "status",
        "wall_s",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!((v["mn"].as_f64().unwrap() - 398.0).abs() < 1e-9);
    assert_eq!(v["per_cycle_blpc"].as_array().unwrap().len(), 2);
    for f in [
        "trajectory.csv",
        "summary.json",
        "body.pvd",
        "body_00000.vtp",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn full_model_bad_mesh_request_and_unsupported_commands() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = out.to_str().unwrap();
    let d = "designs/anguilliform.toml";
    // A mesh too fine to build (an element larger than the width is refined across it).
    assert_bad(
        &[
            "deform",
            d,
            "--model",
            "full",
            "--field-mt",
            "5",
            "--angle",
            "90",
            "--set",
            "full.element_size_over_l=1e-4",
            "--out",
            o,
        ],
        &out,
        &["element_size", "allowed"],
    );
    // Flow planes need the full model and an output directory.
    assert_bad(
        &["simulate", d, "--flow", "11", "--out", o],
        &out,
        &["--flow", "--model full"],
    );
    assert_bad(
        &["simulate", d, "--model", "full", "--flow", "11"],
        &out,
        &["--flow", "--out"],
    );
}

/// The full model reports the same JSON fields as the surrogate, writes the same files plus the
/// flow planes, and a run whose steps cannot converge is a `diverged` status with finite numbers.
#[test]
fn full_model_simulate_matches_the_surrogate_report() {
    let dir = tempfile::tempdir().unwrap();
    let run = |model: &str, extra: &[&str]| -> serde_json::Value {
        let mut args = vec![
            "simulate",
            "designs/drag-induced.toml",
            "--model",
            model,
            "--cycles",
            "1",
            "--json",
            "--set",
            "full.element_size_over_l=0.12",
            "--set",
            "full.steps_per_cycle=20",
        ];
        args.extend_from_slice(extra);
        let o = magswim(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let out = dir.path().join("full");
    let full = run("full", &["--out", out.to_str().unwrap(), "--flow", "9"]);
    let surrogate = run("surrogate", &[]);
    let keys = |v: &serde_json::Value| {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(keys(&full), keys(&surrogate));
    assert_eq!(full["model"], "full");
    for f in [
        "trajectory.csv",
        "summary.json",
        "body.pvd",
        "flow_front.vtp",
        "flow_top.vtp",
        "flow_side.vtp",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // One Newton iteration at an unreachable tolerance and no step halving: diverged.
    let bad = run(
        "full",
        &[
            "--set",
            "full.swim_newton_max_iter=1",
            "--set",
            "full.swim_newton_tol=1e-12",
            "--set",
            "full.max_step_halvings=0",
        ],
    );
    assert_eq!(bad["status"], "diverged", "{bad}");
    assert!(
        bad["status_detail"]
            .as_str()
            .unwrap()
            .contains("NoConvergence")
    );
    assert!(bad["blpc"].as_f64().unwrap().is_finite());
}

#[test]
fn full_model_deform_writes_the_mesh_with_its_fields() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("shape");
    let o = magswim(&[
        "deform",
        "designs/drag-induced.toml",
        "--model",
        "full",
        "--field-mt",
        "2",
        "--angle",
        "90",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["model"], "full");
    assert_eq!(v["status"], "converged");
    let vtk = std::fs::read_to_string(out.join("deformed.vtk")).unwrap();
    for field in [
        "displacement",
        "strain_energy_density",
        "magnetization_ka_per_m",
        "POLYGONS",
    ] {
        assert!(vtk.contains(field), "deformed.vtk lacks {field}");
    }
}

/// `resistance --compare` puts both models side by side; for the square film the RFT broadside
/// drag is within a few percent of the Stokeslets' (0.97 measured), its spin drag far below
/// (0.17).
#[test]
fn resistance_compare_reports_both_models() {
    let o = magswim(&[
        "resistance",
        "designs/carangiform.toml",
        "--compare",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ratio: Vec<f64> = v["diagonal_ratio_surrogate_over_full"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(ratio.len(), 6);
    assert!((0.9..1.05).contains(&ratio[2]), "broadside {ratio:?}");
    assert!(ratio[5] < 0.3, "spin about the normal {ratio:?}");
    assert_eq!(v["full"].as_array().unwrap().len(), 6);
}

/// `flow` writes the plane series, maps and flow rates for the full model, and refuses the
/// surrogate (exit code 2).
#[test]
fn flow_writes_planes_maps_and_rates() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("flow");
    let o = magswim(&[
        "flow",
        "designs/drag-induced.toml",
        "--model",
        "full",
        "--cycles",
        "1",
        "--frames",
        "2",
        "--resolution",
        "9",
        "--set",
        "full.element_size_over_l=0.12",
        "--set",
        "full.steps_per_cycle=20",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rates = &v["flow_rates_over_lbar3_per_t"];
    assert_eq!(rates["q"].as_array().unwrap().len(), 2);
    assert!(rates["total"].as_f64().unwrap().is_finite());
    for f in [
        "flow_front.pvd",
        "flow_top_001.vtp",
        "flow_side.png",
        "flow_front.svg",
        "flow_rates.csv",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let o2 = dir.path().join("flow2");
    assert_bad(
        &[
            "flow",
            "designs/drag-induced.toml",
            "--out",
            o2.to_str().unwrap(),
        ],
        &o2,
        &["--model", "full"],
    );
}

/// A reversal whose run ends before a cycle on each side is complete (here the quarter-turn
/// anguilliform coils into contact while it is turned over) says so, with the status, and
/// prints no NaN.
#[test]
fn reverse_that_ends_early_says_why_without_nan() {
    let out = magswim(&[
        "reverse",
        "designs/anguilliform.toml",
        "--mn",
        "150",
        "--fn",
        "5",
        "--protocol",
        "turn-over",
        "--at-cycle",
        "3",
        "--cycles",
        "8",
        "--set",
        "magnetization.turns=0.25",
        "--set",
        "magnetization.phase_deg=0",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("ended in self_contact"), "{text}");
    assert!(!text.contains("NaN"), "{text}");
}
