//! Sweep plans: a base design, fixed overrides and the axes to vary, read from TOML.
//!
//! ```toml
//! design = "../designs/carangiform.toml"   # relative to the plan file
//! cycles = 5
//! sets = ["surrogate.steps_per_cycle=100"] # optional, applied to every point
//! [[axes]]
//! name = "mn"                              # a parameter (crate::params)
//! range = { from = 0, to = 500, steps = 11 }
//! [[axes]]
//! name = "fn"
//! values = [5, 10, 20, 30]
//! ```
//! The points are the Cartesian product of the axes, numbered with the last axis fastest.
use crate::error::{InputError, check_count};
use crate::model::ModelKind;
use crate::params::{Parameter, describe};
use crate::setup::Setup;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Inclusive, evenly spaced values from `from` to `to`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    pub from: f64,
    pub to: f64,
    pub steps: usize,
}

/// One varied parameter: explicit `values` or a `range`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    pub name: String,
    #[serde(default)]
    pub values: Option<Vec<f64>>,
    #[serde(default)]
    pub range: Option<Range>,
}

/// A sweep plan as written in the file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanFile {
    pub design: PathBuf,
    #[serde(default = "default_cycles")]
    pub cycles: usize,
    #[serde(default)]
    pub sets: Vec<String>,
    pub axes: Vec<Axis>,
}

fn default_cycles() -> usize {
    5
}

/// A validated plan: the design and models loaded (with the plan's overrides), every axis
/// expanded to its values.
#[derive(Debug, Clone)]
pub struct Plan {
    pub design: PathBuf,
    pub cycles: usize,
    /// The design and models every point starts from.
    pub setup: Setup,
    /// (parameter, values) per axis.
    pub axes: Vec<(Parameter, Vec<f64>)>,
    /// The plan file's text, for the manifest's fingerprint.
    pub text: String,
    /// The plan file (absolute when it could be resolved).
    pub path: PathBuf,
}

impl Plan {
    /// Reads and checks a plan file: names, ranges, and that every point's design and model
    /// load on each of `kinds` (so that bad values fail before any point runs). `extra_sets`
    /// are applied to every point after the plan's own.
    pub fn load(
        path: &Path,
        kinds: &[ModelKind],
        extra_sets: &[String],
    ) -> Result<Plan, InputError> {
        let text = std::fs::read_to_string(path).map_err(|source| InputError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let file: PlanFile = toml::from_str(&text).map_err(|e| InputError::Parse {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        check_count("cycles", file.cycles, 1, 100_000)?;
        if file.axes.is_empty() {
            return Err(InputError::invalid(
                "axes",
                "needs at least one [[axes]] entry",
            ));
        }
        let mut axes = Vec::new();
        for (k, a) in file.axes.iter().enumerate() {
            let field = format!("axes[{k}] ({})", a.name);
            let parameter = Parameter::parse(&a.name, &format!("{field}.name"))?;
            if axes
                .iter()
                .any(|(p, _): &(Parameter, Vec<f64>)| *p == parameter)
            {
                return Err(InputError::invalid(
                    format!("{field}.name"),
                    "appears twice",
                ));
            }
            let values = match (&a.values, &a.range) {
                (Some(v), None) => v.clone(),
                (None, Some(r)) => {
                    if r.steps == 0 || !(r.from.is_finite() && r.to.is_finite()) {
                        return Err(InputError::invalid(
                            format!("{field}.range"),
                            "needs finite from, to and steps >= 1 (steps = 1 gives `from` only)",
                        ));
                    }
                    (0..r.steps)
                        .map(|i| {
                            if r.steps == 1 {
                                r.from
                            } else {
                                r.from + (r.to - r.from) * i as f64 / (r.steps - 1) as f64
                            }
                        })
                        .collect()
                }
                _ => {
                    return Err(InputError::invalid(
                        field,
                        "give exactly one of `values` or `range`",
                    ));
                }
            };
            if values.is_empty() {
                return Err(InputError::invalid(format!("{field}.values"), "is empty"));
            }
            if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                return Err(InputError::range(
                    format!("{field}.values"),
                    *v,
                    "finite numbers",
                ));
            }
            axes.push((parameter, values));
        }
        let has = |p: Parameter| axes.iter().any(|(q, _)| *q == p);
        if has(Parameter::Mn) && has(Parameter::FieldMt) {
            return Err(InputError::invalid(
                "axes",
                "mn and field_mt both set the field amplitude: vary one",
            ));
        }
        let design = path.parent().unwrap_or(Path::new(".")).join(&file.design);
        let sets: Vec<String> = file.sets.iter().chain(extra_sets).cloned().collect();
        let setup = Setup::load(&design, &sets, kinds).map_err(|e| {
            InputError::invalid(format!("design {}", design.display()), e.to_string())
        })?;
        let plan = Plan {
            design,
            cycles: file.cycles,
            setup,
            axes,
            text,
            path: std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()),
        };
        for id in 0..plan.len() {
            let at = plan.setup_at(id);
            for &k in kinds {
                at.resolve(k).map_err(|e| {
                    InputError::invalid(
                        format!("point {id} ({})", plan.describe(id)),
                        e.to_string(),
                    )
                })?;
            }
        }
        Ok(plan)
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|(_, v)| v.len()).product()
    }

    /// Whether the plan has no points (never, once loaded).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Axis values of point `id` (last axis fastest).
    pub fn values(&self, id: usize) -> Vec<f64> {
        let mut rest = id;
        let mut out = vec![0.0; self.axes.len()];
        for (k, (_, v)) in self.axes.iter().enumerate().rev() {
            out[k] = v[rest % v.len()];
            rest /= v.len();
        }
        out
    }

    /// The parameters and values of point `id`.
    pub fn point(&self, id: usize) -> Vec<(Parameter, f64)> {
        self.axes
            .iter()
            .map(|(p, _)| p.clone())
            .zip(self.values(id))
            .collect()
    }

    /// "mn=100, fn=5" for point `id`.
    pub fn describe(&self, id: usize) -> String {
        describe(&self.point(id), None)
    }

    /// The setup of point `id`.
    pub fn setup_at(&self, id: usize) -> Setup {
        self.setup.with(&self.point(id))
    }

    /// The points of shard `k` of `n`: ids ≡ k (mod n), so shards interleave and balance.
    pub fn shard(&self, k: usize, n: usize) -> Vec<usize> {
        (k..self.len()).step_by(n).collect()
    }
}
