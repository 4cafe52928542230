//! Property-based fuzzing of everything a user types (proptest, deterministic seed): mutated
//! design files, random overrides and flags, random plan files. Every input is either refused as
//! bad input (an `InputError`, exit code 2, nothing written) or accepted; an accepted one runs a
//! short surrogate run and meshes for the full model. The test fails on any panic, any
//! non-finite number in an accepted run's summary, any other exit code of the binary and any
//! file left behind by a refused command.
//!
//! Budget: `MAGSWIM_FUZZ_CASES` cases of each kind (default 300; in-process), and a tenth of
//! them also through the binary.
mod common;
use magswim::design::Design;
use magswim::error::InputError;
use magswim::fsi::FullModel;
use magswim::model::ModelKind;
use magswim::params::Parameter;
use magswim::setup::Setup;
use magswim::sim::{RunOptions, Simulator, run_summary};
use magswim::sweep::plan::Plan;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use toml::{Table, Value};

const DESIGNS: [&str; 5] = [
    "finger-shaped",
    "field-induced",
    "drag-induced",
    "carangiform",
    "anguilliform",
];

fn cases() -> u32 {
    std::env::var("MAGSWIM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300)
}

fn runner() -> TestRunner {
    let config = Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

/// Numbers users get wrong (signs, zeros, extremes, non-finite, huge integers), and ordinary
/// ones.
fn nasty_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => 0.2..3.0f64,
        1 => 3.0..500.0f64,
        1 => Just(0.0),
        1 => Just(-1.0),
        1 => Just(1e-308),
        1 => Just(5e-324),
        1 => Just(1e308),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e20),
        1 => Just(9.3e18),
        1 => -1e6..1e6f64,
        1 => -2.0..2.0f64,
    ]
}

/// A TOML value of the wrong or a nasty kind.
fn nasty_value() -> impl Strategy<Value = Value> {
    prop_oneof![
        4 => nasty_number().prop_map(Value::Float),
        1 => any::<i64>().prop_map(Value::Integer),
        1 => "[a-z_]{0,8}".prop_map(Value::String),
        1 => Just(Value::Boolean(true)),
        1 => prop::collection::vec(nasty_number().prop_map(Value::Float), 0..5).prop_map(Value::Array),
        1 => Just(Value::Table(Table::new())),
    ]
}

/// Dotted paths of every leaf of `t` (array elements by index).
fn leaves(prefix: &str, v: &Value, out: &mut Vec<String>) {
    match v {
        Value::Table(t) => {
            for (k, v) in t {
                leaves(&join(prefix, k), v, out);
            }
        }
        Value::Array(a) if a.iter().any(|x| x.is_table()) => {
            for (i, v) in a.iter().enumerate() {
                leaves(&join(prefix, &i.to_string()), v, out);
            }
        }
        _ => out.push(prefix.to_string()),
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// `t` with the leaf at `path` replaced (`Some`) or removed (`None`).
fn mutate(t: &mut Table, path: &str, value: Option<Value>) {
    let keys: Vec<&str> = path.split('.').collect();
    let mut node = t;
    for k in &keys[..keys.len() - 1] {
        let next = node.get_mut(*k).expect("path exists");
        node = match next {
            Value::Table(t) => t,
            Value::Array(a) => {
                // An array of tables: the next key is the index.
                let (i, rest) = keys.split_at(keys.iter().position(|x| x == k).unwrap() + 1);
                let _ = i;
                let idx: usize = rest[0].parse().unwrap();
                let Value::Table(t) = &mut a[idx] else { return };
                let sub = rest[1..].join(".");
                return mutate(t, &sub, value);
            }
            _ => return,
        };
    }
    let last = keys[keys.len() - 1];
    match value {
        Some(v) => {
            node.insert(last.to_string(), v);
        }
        None => {
            node.remove(last);
        }
    }
}

/// One edit of a design leaf: a plausible change (a number scaled by 0.3–3, which keeps most
/// designs valid), a nasty value, or removal.
#[derive(Debug, Clone)]
enum Edit {
    Scale(f64),
    Set(Value),
    Remove,
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        5 => (0.3..3.0f64).prop_map(Edit::Scale),
        4 => nasty_value().prop_map(Edit::Set),
        1 => Just(Edit::Remove),
    ]
}

/// `v` scaled by `f` (numbers, and the numbers inside arrays); other values unchanged.
fn scaled(v: &Value, f: f64) -> Value {
    match v {
        Value::Float(x) => Value::Float(x * f),
        Value::Integer(i) => Value::Float(*i as f64 * f),
        Value::Array(a) => Value::Array(a.iter().map(|x| scaled(x, f)).collect()),
        other => other.clone(),
    }
}

/// The leaf of `t` at dotted `path`.
fn leaf<'a>(t: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(t, |v, k| match v {
        Value::Table(t) => t.get(k),
        Value::Array(a) => k.parse::<usize>().ok().and_then(|i| a.get(i)),
        _ => None,
    })
}

/// A mutated design file: one of the five, with 1–3 leaves edited, sometimes an unknown key
/// added.
fn design_text() -> impl Strategy<Value = String> {
    let edits = prop::collection::vec((any::<prop::sample::Index>(), edit()), 1..4);
    (
        prop::sample::select(DESIGNS.to_vec()),
        edits,
        prop::bool::weighted(0.1),
    )
        .prop_map(|(d, edits, extra)| {
            let text = std::fs::read_to_string(common::repo(&format!("designs/{d}.toml"))).unwrap();
            let mut t: Table = text.parse().unwrap();
            let mut paths = Vec::new();
            leaves("", &Value::Table(t.clone()), &mut paths);
            for (i, e) in edits {
                let path = i.get(&paths).clone();
                let value = match e {
                    Edit::Scale(f) => leaf(&Value::Table(t.clone()), &path).map(|v| scaled(v, f)),
                    Edit::Set(v) => Some(v),
                    Edit::Remove => None,
                };
                mutate(&mut t, &path, value);
            }
            if extra {
                t.insert("unknown_key".into(), Value::Integer(1));
            }
            toml::to_string(&t).unwrap_or(text)
        })
}

/// A parameter name: the vocabulary, paths of designs and models, and junk.
fn parameter_name() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "mn",
        "fn",
        "l0_over_l",
        "aspect_ratio",
        "field_mt",
        "frequency_hz",
        "direction_deg.1.xz",
        "direction_deg.0.zy",
        "direction_deg.9.xy",
        "geometry.thickness_mm",
        "geometry.length_mm",
        "material.youngs_modulus_kpa",
        "fluid.viscosity_pa_s",
        "field.half_angle_deg",
        "field.axis",
        "magnetization.segments.0.length",
        "surrogate.steps_per_cycle",
        "surrogate.drag.broadside_factor",
        "surrogate.segments_per_length",
        "regimes.floppy_blpc",
        "full.element_size_over_l",
        "geometry.colour",
        "thickness",
        "",
    ])
    .prop_map(str::to_string)
}

/// Fails on a non-finite number in an accepted run's summary (a null in its JSON where a number
/// belongs).
fn check_summary(v: &serde_json::Value, what: &str) -> Result<(), TestCaseError> {
    let cycles = v["per_cycle_blpc"].as_array().map_or(0, Vec::len);
    for (key, x) in v.as_object().unwrap() {
        let may_be_null = key == "status_detail" || (key == "last_cycle_change" && cycles < 2);
        let bad = match x {
            serde_json::Value::Null => !may_be_null,
            serde_json::Value::Array(a) => a.iter().any(|e| e.is_null()),
            _ => false,
        };
        prop_assert!(!bad, "{what}: {key} is not finite in {v}");
    }
    Ok(())
}

/// An accepted design: a 2-cycle surrogate run with finite numbers, and a coarse full-model
/// mesh (or a clear refusal of it).
fn exercise(design: &Design, setup: &Setup, what: &str) -> Result<(), TestCaseError> {
    let surrogate = setup
        .model(ModelKind::Surrogate)
        .map_err(|e| TestCaseError::fail(format!("{what}: {e}")))?;
    let run = RunOptions {
        cycles: 2,
        ..Default::default()
    };
    if let Ok(out) = surrogate.simulate(design, &run) {
        check_summary(&run_summary("fuzz", design, "surrogate", &out, 2), what)?;
    }
    let full = FullModel::load(
        Some(&common::repo("designs/x.toml")),
        &["element_size_over_l=0.25".into()],
    )
    .unwrap();
    let _ = full.mesh(design);
    Ok(())
}

/// Runs `f`, turning a panic into a test failure that shows the input.
fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, TestCaseError> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        TestCaseError::fail(format!("panic on {what}: {msg}"))
    })
}

/// Short surrogate runs for every accepted design.
const FAST: &str = "surrogate.steps_per_cycle=10";

/// The binary on one input: exit code 0 or 2 (never a panic's 101), nothing written on 2.
fn through_binary(design: &Path, extra: &[String], out_root: &Path) -> Result<(), TestCaseError> {
    let out = out_root.join("out");
    let mut args: Vec<String> = vec![
        "simulate".into(),
        design.display().to_string(),
        "--cycles".into(),
        "2".into(),
        "--json".into(),
        "--set".into(),
        FAST.into(),
        "--out".into(),
        out.display().to_string(),
    ];
    args.extend(extra.iter().cloned());
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_magswim"))
        .args(&args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    let entries: Vec<_> = std::fs::read_dir(out_root)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    match o.status.code() {
        Some(0) => {
            let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
            check_summary(&v, &format!("{args:?}"))?;
            prop_assert!(out.join("summary.json").is_file());
            std::fs::remove_dir_all(&out).unwrap();
        }
        Some(2) => {
            prop_assert!(err.starts_with("error: "), "{args:?}: {err}");
            prop_assert!(entries.is_empty(), "{args:?} left {entries:?}: {err}");
        }
        other => prop_assert!(false, "{args:?}: exit {other:?}: {err}"),
    }
    Ok(())
}

/// Mutated design files: refused as bad input, or accepted and run.
#[test]
fn mutated_design_files() {
    let dir = tempfile::tempdir().unwrap();
    let (accepted, binary) = (Cell::new(0), Cell::new(0));
    let mut runner = runner();
    runner
        .run(&(design_text(), 0..10u32), |(text, k)| {
            let path = dir.path().join("design.toml");
            std::fs::write(&path, &text).unwrap();
            let loaded = no_panic(&text, || {
                Setup::load(&path, &[FAST.into()], &[ModelKind::Surrogate])
                    .and_then(|s| s.design().map(|d| (s, d)))
            })?;
            if let Ok((setup, design)) = loaded {
                accepted.set(accepted.get() + 1);
                no_panic(&text, || exercise(&design, &setup, &text))??;
            }
            if k == 0 {
                binary.set(binary.get() + 1);
                let root = dir.path().join("bin");
                std::fs::create_dir_all(&root).unwrap();
                through_binary(&path, &[], &root)?;
            }
            Ok(())
        })
        .unwrap();
    eprintln!(
        "{} mutated designs: {} accepted, {} through the binary",
        cases(),
        accepted.get(),
        binary.get()
    );
    assert!(
        accepted.get() > 0,
        "the mutations never leave a design valid"
    );
}

/// Random flags and overrides on the paper's designs: --mn, --fn, --l0-over-l, --aspect-ratio
/// and --set of design and model paths.
#[test]
fn random_flags_and_overrides() {
    let dir = tempfile::tempdir().unwrap();
    let (accepted, binary) = (Cell::new(0), Cell::new(0));
    let point = prop::collection::vec((parameter_name(), nasty_number()), 1..4);
    let mut runner = runner();
    runner
        .run(
            &(prop::sample::select(DESIGNS.to_vec()), point, 0..10u32),
            |(d, point, k)| {
                let path = common::repo(&format!("designs/{d}.toml"));
                let what = format!("{d} {point:?}");
                let parsed: Result<Vec<(Parameter, f64)>, InputError> = point
                    .iter()
                    .map(|(n, v)| Parameter::parse(n, "fuzz").map(|p| (p, *v)))
                    .collect();
                if let Ok(params) = parsed {
                    let loaded = no_panic(&what, || {
                        let s = Setup::load(&path, &[FAST.into()], &[ModelKind::Surrogate])
                            .unwrap()
                            .with(&params);
                        s.design()
                            .and_then(|d| s.model(ModelKind::Surrogate).map(|_| (s, d)))
                    })?;
                    if let Ok((setup, design)) = loaded {
                        accepted.set(accepted.get() + 1);
                        no_panic(&what, || exercise(&design, &setup, &what))??;
                    }
                }
                if k == 0 {
                    binary.set(binary.get() + 1);
                    let root = dir.path().join("bin");
                    std::fs::create_dir_all(&root).unwrap();
                    let mut extra = Vec::new();
                    for (n, v) in &point {
                        let flag = match n.as_str() {
                            "mn" => "--mn",
                            "fn" => "--fn",
                            "l0_over_l" => "--l0-over-l",
                            "aspect_ratio" => "--aspect-ratio",
                            _ => "--set",
                        };
                        extra.push(flag.to_string());
                        extra.push(if flag == "--set" {
                            format!("{n}={v}")
                        } else {
                            v.to_string()
                        });
                    }
                    through_binary(&path, &extra, &root)?;
                }
                Ok(())
            },
        )
        .unwrap();
    eprintln!(
        "{} random flag sets: {} accepted, {} through the binary",
        cases(),
        accepted.get(),
        binary.get()
    );
    assert!(accepted.get() > 0);
}

/// Random plan files: refused as bad input, or accepted with at most `max_points` points, every
/// checked point loading, and point 0 running.
#[test]
fn random_plans() {
    let dir = tempfile::tempdir().unwrap();
    let design = common::repo("designs/drag-induced.toml");
    // Mostly names and values that every parameter accepts (fractions in (0.1, 1)), so that
    // plans often load; the rest nasty.
    let name = prop_oneof![
        4 => prop::sample::select(vec![
            "mn",
            "fn",
            "field_mt",
            "frequency_hz",
            "aspect_ratio",
            "l0_over_l",
            "surrogate.drag.broadside_factor",
        ])
        .prop_map(str::to_string),
        1 => parameter_name(),
    ];
    let value = prop_oneof![3 => 0.1..1.0f64, 1 => nasty_number()];
    let axis = (
        name,
        prop_oneof![
            3 => prop::collection::vec(value.clone(), 0..4).prop_map(|v| {
                let v: Vec<String> = v.iter().map(|x| format!("{x:?}").replace("NaN", "nan")).collect();
                format!("values = [{}]", v.join(", "))
            }),
            1 => (value.clone(), value, prop_oneof![0..5u64, Just(u64::MAX), Just(1 << 40), Just(100_000_000)])
                .prop_map(|(a, b, n)| format!("range = {{ from = {a:?}, to = {b:?}, steps = {n} }}")
                    .replace("NaN", "nan")),
        ],
    );
    let plans = (
        prop::collection::vec(axis, 0..4),
        prop_oneof![Just(None), (0..30usize).prop_map(Some)],
        prop_oneof![
            Just(None),
            prop_oneof![Just(0usize), Just(1), Just(4), Just(2_000_000_000)].prop_map(Some)
        ],
    );
    let accepted = Cell::new(0);
    let mut runner = runner();
    runner
        .run(&plans, |(axes, cycles, max_points)| {
            let mut text = format!(
                "design = {:?}\nsets = [\"{FAST}\"]\n",
                design.display().to_string()
            );
            if let Some(c) = cycles {
                text += &format!("cycles = {c}\n");
            }
            if let Some(m) = max_points {
                text += &format!("max_points = {m}\n");
            }
            for (name, body) in &axes {
                text += &format!("[[axes]]\nname = {name:?}\n{body}\n");
            }
            let path = dir.path().join("plan.toml");
            std::fs::write(&path, &text).unwrap();
            let plan = no_panic(&text, || Plan::load(&path, &[ModelKind::Surrogate], &[]))?;
            if let Ok(plan) = plan {
                accepted.set(accepted.get() + 1);
                prop_assert!(plan.len() <= max_points.unwrap_or(10_000_000), "{text}");
                let (design, model) = plan.setup_at(0).resolve(ModelKind::Surrogate).unwrap();
                let run = RunOptions {
                    cycles: 1,
                    ..Default::default()
                };
                if let Ok(out) = no_panic(&text, || model.simulate(&design, &run))? {
                    check_summary(&run_summary("fuzz", &design, "surrogate", &out, 1), &text)?;
                }
            }
            Ok(())
        })
        .unwrap();
    eprintln!("{} random plans: {} accepted", cases(), accepted.get());
    assert!(accepted.get() > 0);
}
