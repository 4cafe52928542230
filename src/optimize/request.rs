//! What a user asks `magswim optimize` for, checked and turned into the swimmer problem.
use super::problem::{Goal, StabilitySpec, SwimmerProblem};
use crate::design::{Bound, Design};
use crate::error::{InputError, check_count};
use crate::io::csv::{column, read_rows};
use crate::model::ModelKind;
use crate::params::Parameter;
use crate::setup::Setup;
use std::path::PathBuf;

/// The design optimized when none is given: the carangiform-like film, the paper's only swimmer
/// that is stable against tilt on every axis, bi-directional and free of self-contact over its
/// whole map (SPEC, Table 1), so its optimum is a usable swimmer rather than a regime edge.
pub const DEFAULT_DESIGN: &str = "designs/carangiform.toml";

/// Largest field when neither the request nor the design file says: 20 mT, the field of the
/// paper's L0/L study (SPEC: maps over L0/L × Fn at a field of 20 mT).
pub const DEFAULT_COIL_MAX_MT: f64 = 20.0;

/// Allowed ranges of the integer options (inclusive).
pub const BUDGET: (usize, usize) = (1, 100_000);
pub const TOP: (usize, usize) = (1, 100);
pub const CYCLES: (usize, usize) = (2, 1000);
pub const STARTS: (usize, usize) = (0, 10_000);
pub const SEARCHES: (usize, usize) = (1, 100);
pub const FULL_BUDGET: (usize, usize) = (6, 10_000);

/// The paper's ranges of the magnetic and fluid numbers (SPEC: the maps span Mn up to 500 and
/// Fn from 5 to 30); Mn starts at 1, as Mn = 0 is no field at all.
pub const PAPER_MN: (f64, f64) = (1.0, 500.0);
pub const PAPER_FN: (f64, f64) = (5.0, 30.0);

/// The search space's preset.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Space {
    /// What a lab varies: the design file's `[optimize]` bounds, else L0/L, L/W and the field
    /// up to the coil's limit, in the design's own material and fluid.
    Lab,
    /// The paper's non-dimensional space: L0/L, L/W, Mn and Fn free in the paper's ranges (no
    /// coil limit; the field and the viscosity follow from Mn and Fn).
    Paper,
}

/// How the search uses the two models.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fidelity {
    /// The surrogate proposes, the full model confirms (src/optimize/multifidelity.rs); only a
    /// confirmed design is exported.
    Multi,
    /// One model (`Request::model`) evaluates every point.
    Single,
}

/// The options of one search (the flags of `magswim optimize`).
#[derive(Debug, Clone)]
pub struct Request {
    /// Design to start from.
    pub design: PathBuf,
    /// Model that evaluates the candidates (the surrogate of a multi-fidelity search).
    pub model: ModelKind,
    /// One model, or the surrogate screening and the full model confirming.
    pub fidelity: Fidelity,
    /// What is maximized: blpc or the speed in mm/s.
    pub goal: Goal,
    /// The preset of the search space.
    pub space: Space,
    /// Most full-model runs of a multi-fidelity search.
    pub full_budget: usize,
    /// Confirmation of a multi-fidelity search: full-model blpc within this fraction of the
    /// corrected surrogate's prediction.
    pub confirm_tolerance: f64,
    /// Cycles of the final check's runs on the full model (stability, reversal): a tilted film
    /// recovers more slowly there than on the surrogate.
    pub check_cycles: usize,
    /// Rerun the best feasible candidates on the full model.
    pub verify: bool,
    /// Candidates to verify.
    pub top: usize,
    /// Most evaluations, the global start included.
    pub budget: usize,
    /// Output directory (default optimize-<design>).
    pub out: Option<PathBuf>,
    /// Continue the checkpointed search in `out`.
    pub resume: bool,
    /// Bounds replacing the design file's of the same name.
    pub vary: Vec<Bound>,
    /// Largest field the coils give [mT] (default: the design file's, else 20).
    pub coil_max_mt: Option<f64>,
    /// Axes and angles [deg] of the stability constraint, if any.
    pub stability: Option<(Vec<char>, Vec<f64>)>,
    /// Relative tolerance of the stability constraint.
    pub stability_tolerance: f64,
    /// Smallest reversal completeness, if reversal is required.
    pub bidirectional: Option<f64>,
    /// Write the speed–versatility trade-off over the search's evaluations ([`super::pareto`]).
    pub pareto: bool,
    /// Points of the global start besides the design.
    pub starts: usize,
    /// Most local searches.
    pub searches: usize,
    /// Cycles per evaluation.
    pub cycles: usize,
    /// Fluid number held during the search.
    pub fn_: Option<f64>,
    /// Overrides: path=value, surrogate.key=value, full.key=value.
    pub set: Vec<String>,
    /// A sweep directory to compare with.
    pub baseline: Option<PathBuf>,
    /// Where a multi-fidelity search's full-model runs go.
    pub cluster: Cluster,
    /// Run one Slurm array task of this batch directory instead of the search.
    pub evaluate_batch: Option<PathBuf>,
}

/// Where a multi-fidelity search's full-model runs go: this machine's threads, or Slurm job
/// arrays of tasks with `cpus` CPUs each ([`super::slurm`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cluster {
    Local,
    Slurm { cpus: usize },
}

/// The default decision variables: L0/L ∈ [0.1, 1], L/W ∈ [1, 8], field ∈ [2 mT, coil max].
fn default_variables(space: Space, coil: f64) -> Vec<Bound> {
    let b = |name: &str, (lower, upper)| Bound {
        name: name.into(),
        lower,
        upper,
    };
    let shape = [b("l0_over_l", (0.1, 1.0)), b("aspect_ratio", (1.0, 8.0))];
    match space {
        Space::Lab => [shape.to_vec(), vec![b("field_mt", (2.0, coil))]].concat(),
        Space::Paper => [shape.to_vec(), vec![b("mn", PAPER_MN), b("fn", PAPER_FN)]].concat(),
    }
}

impl Request {
    /// Checks every option and builds the problem: the swimmer problem, the coil limit and the
    /// base design.
    pub fn problem(&self) -> anyhow::Result<(SwimmerProblem, f64, Design)> {
        for (field, v, (lo, hi)) in [
            ("--budget", self.budget, BUDGET),
            ("--top", self.top, TOP),
            ("--cycles", self.cycles, CYCLES),
            ("--starts", self.starts, STARTS),
            ("--searches", self.searches, SEARCHES),
            ("--full-budget", self.full_budget, FULL_BUDGET),
            ("--check-cycles", self.check_cycles, CYCLES),
        ] {
            check_count(field, v, lo, hi)?;
        }
        if !(self.stability_tolerance > 0.0 && self.stability_tolerance <= 10.0) {
            return Err(InputError::range(
                "--stability-tolerance",
                self.stability_tolerance,
                "(0, 10]",
            )
            .into());
        }
        if !(self.confirm_tolerance > 0.0 && self.confirm_tolerance <= 1.0) {
            return Err(
                InputError::range("--confirm-tolerance", self.confirm_tolerance, "(0, 1]").into(),
            );
        }
        if self.fidelity == Fidelity::Multi && self.model != ModelKind::Surrogate {
            return Err(InputError::invalid(
                "--model",
                "a multi-fidelity search screens on the surrogate and confirms on the full model; pass --fidelity single to search on the full model alone",
            )
            .into());
        }
        if let Some(b) = self.bidirectional
            && !(b > 0.0 && b <= 2.0)
        {
            return Err(InputError::range("--bidirectional", b, "(0, 2]").into());
        }
        // Both models: the winner's export carries both models' settings.
        let kinds = [ModelKind::Surrogate, ModelKind::Full];
        let fn_: Vec<(Parameter, f64)> = self.fn_.map(|f| (Parameter::Fn, f)).into_iter().collect();
        let base = Setup::load(&self.design, &self.set, &kinds)
            .map_err(|e| {
                anyhow::Error::from(e).context(format!("loading design {}", self.design.display()))
            })?
            .with(&fn_);
        let design = base.design()?;
        base.model(self.model)?;
        let space = design.optimize.clone().unwrap_or_default();
        let coil = self
            .coil_max_mt
            .or(space.coil_max_mt)
            .unwrap_or(DEFAULT_COIL_MAX_MT);
        if !(coil > 0.0 && coil <= 10_000.0) {
            return Err(InputError::range("--coil-max-mt", coil, "(0, 10000] mT").into());
        }
        let lab = self.space == Space::Lab;
        let mut vars = if lab {
            space.vary.clone()
        } else {
            default_variables(Space::Paper, coil)
        };
        for b in &self.vary {
            vars.retain(|o| o.name != b.name);
            vars.push(b.clone());
        }
        if vars.is_empty() {
            vars = default_variables(Space::Lab, coil);
        }
        if vars.len() > 12 {
            return Err(InputError::invalid("--vary", "at most 12 decision variables").into());
        }
        let mut parameters = Vec::new();
        for v in &vars {
            let field = format!("--vary {}", v.name);
            parameters.push(v.check(&field)?);
            if v.name == "mn" && lab {
                return Err(InputError::invalid(
                    field,
                    "vary field_mt instead: the coil limit is on the field (or search the paper's non-dimensional space, --space paper)",
                )
                .into());
            }
            if v.name == "field_mt" && lab && v.upper > coil {
                return Err(InputError::range(
                    format!("{field} upper bound"),
                    v.upper,
                    format!("at most the coil maximum {coil} mT (--coil-max-mt)"),
                )
                .into());
            }
        }
        if lab && !vars.iter().any(|v| v.name == "field_mt") && design.field.amplitude_mt > coil {
            return Err(InputError::range(
                "field.amplitude_mt",
                design.field.amplitude_mt,
                format!("at most the coil maximum {coil} mT (--coil-max-mt)"),
            )
            .into());
        }
        let stability = self.stability.clone().map(|(axes, angles)| StabilitySpec {
            axes,
            angles_deg: angles,
            tolerance: self.stability_tolerance,
        });
        if let Some(dir) = &self.baseline {
            check_baseline(dir, &vars)?;
        }
        if self.pareto && stability.is_none() && self.bidirectional.is_none() {
            return Err(InputError::invalid(
                "--pareto",
                "needs a versatility margin: a stability constraint (--stability-axes), --bidirectional or --versatile",
            )
            .into());
        }
        let least = self.starts + 1 + 2 * vars.len() + 1;
        if self.budget < least {
            return Err(InputError::range(
                "--budget",
                self.budget as f64,
                format!(
                    "at least {least}: the global start ({} points) and one iteration ({})",
                    self.starts + 1,
                    2 * vars.len() + 1
                ),
            )
            .into());
        }
        let p = SwimmerProblem {
            base,
            variables: vars,
            parameters,
            model: self.model,
            cycles: self.cycles,
            stability,
            bidirectional: self.bidirectional,
            goal: self.goal,
            par: crate::numerics::parallel::Par::Seq,
            runs: None,
        };
        // Every bound must give a design that loads: each variable at each bound, the others at
        // the middle of theirs.
        let mid: Vec<f64> = p
            .variables
            .iter()
            .map(|v| 0.5 * (v.lower + v.upper))
            .collect();
        for (i, v) in p.variables.iter().enumerate() {
            for bound in [v.lower, v.upper] {
                let mut x = mid.clone();
                x[i] = bound;
                p.setup_at(&x).resolve(self.model).map_err(|e| {
                    InputError::invalid(format!("--vary {}", v.name), format!("at {bound}: {e:#}"))
                })?;
            }
        }
        Ok((p, coil, design))
    }
}

/// A baseline must be a finished sweep over the same variables: results.csv with a column for
/// each variable (set_<name>), blpc and status.
fn check_baseline(dir: &std::path::Path, vars: &[Bound]) -> Result<(), InputError> {
    let results = dir.join("results.csv");
    let (header, _) = read_rows(&results, false).map_err(|e| {
        InputError::invalid(
            "--baseline",
            format!("{} is not a finished sweep directory: {e:#}", dir.display()),
        )
    })?;
    for name in vars
        .iter()
        .map(|v| format!("set_{}", v.name))
        .chain(["blpc".into(), "status".into()])
    {
        column(&header, &name, "--baseline")?;
    }
    Ok(())
}
