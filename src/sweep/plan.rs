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
    /// Most points the plan may have (default [`DEFAULT_MAX_POINTS`], at most
    /// [`LARGEST_MAX_POINTS`]).
    #[serde(default = "default_max_points")]
    pub max_points: usize,
}

fn default_cycles() -> usize {
    5
}

/// Most points of a plan unless it says otherwise: ten million (about a day of surrogate runs
/// on two cores).
pub const DEFAULT_MAX_POINTS: usize = 10_000_000;

/// The largest `max_points` a plan may set.
pub const LARGEST_MAX_POINTS: usize = 1_000_000_000;

fn default_max_points() -> usize {
    DEFAULT_MAX_POINTS
}

/// Plans up to this size have every point checked on load; larger ones have every value of
/// every axis (the others at their first value) and every corner of the grid checked, and a
/// point that still fails to load is reported as an `error` row.
const CHECK_EVERY_POINT: usize = 100_000;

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
        check_count("max_points", file.max_points, 1, LARGEST_MAX_POINTS)?;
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
                    check_count(&format!("{field}.range.steps"), r.steps, 1, file.max_points)?;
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
        let points = axes
            .iter()
            .try_fold(1usize, |n, (_, v)| n.checked_mul(v.len()))
            .filter(|&n| n <= file.max_points);
        if points.is_none() {
            let sizes: Vec<String> = axes.iter().map(|(_, v)| v.len().to_string()).collect();
            return Err(InputError::invalid(
                "axes",
                format!(
                    "{} points is more than max_points = {} (raise it in the plan, up to {LARGEST_MAX_POINTS})",
                    sizes.join(" × "),
                    file.max_points
                ),
            ));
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
        for id in plan.points_to_check() {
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

    /// The points checked on load: all of them for a plan of at most [`CHECK_EVERY_POINT`]
    /// points; else every value of every axis with the others at their first value, and every
    /// corner of the grid (up to 2^16 of them).
    fn points_to_check(&self) -> Vec<usize> {
        if self.len() <= CHECK_EVERY_POINT {
            return (0..self.len()).collect();
        }
        let sizes: Vec<usize> = self.axes.iter().map(|(_, v)| v.len()).collect();
        let id = |index: &[usize]| index.iter().zip(&sizes).fold(0, |acc, (i, n)| acc * n + i);
        let mut ids = Vec::new();
        for (k, &n) in sizes.iter().enumerate() {
            for i in 0..n {
                let mut index = vec![0; sizes.len()];
                index[k] = i;
                ids.push(id(&index));
            }
        }
        let corners = 1usize << sizes.len().min(16);
        for c in 0..corners {
            let index: Vec<usize> = sizes
                .iter()
                .enumerate()
                .map(|(k, &n)| if k < 16 && c >> k & 1 == 1 { n - 1 } else { 0 })
                .collect();
            ids.push(id(&index));
        }
        ids.sort_unstable();
        ids.dedup();
        ids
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
