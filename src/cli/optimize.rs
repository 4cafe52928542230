//! `magswim optimize`: the fastest design that stays steady, stable and clear of itself, found
//! on the surrogate, optionally verified on the full model, and exported as a lab specification.
use super::export::VerifyModel;
use super::stability::{parse_angles, parse_axes};
use super::{Model, count};
use crate::design::Bound;
use crate::error::InputError;
use crate::optimize::confirm::evaluate_batch;
use crate::optimize::job::run as run_job;
use crate::optimize::problem::Goal;
use crate::optimize::request::{
    BUDGET, CYCLES, Cluster, DEFAULT_DESIGN, FULL_BUDGET, Fidelity, Request, SEARCHES, STARTS,
    Space, TOP,
};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct OptimizeArgs {
    /// Design to start from (default designs/carangiform.toml).
    pub design: Option<PathBuf>,
    /// Model that evaluates the candidates of a single-fidelity search (a multi-fidelity search
    /// screens on the surrogate and confirms on the full model).
    #[arg(long, value_enum, default_value = "surrogate")]
    pub model: Model,
    /// multi: the surrogate screens and proposes, the full model confirms, and only a confirmed
    /// design is exported; single: one model (--model) evaluates every point.
    #[arg(long, value_enum, default_value = "multi")]
    pub fidelity: FidelityArg,
    /// Most full-model runs of a multi-fidelity search (the final check's included): a round costs
    /// one run per variable and a proposal, so 30 holds the starts and five rounds of four variables.
    #[arg(long, default_value_t = 30, allow_negative_numbers = true, value_parser = count(FULL_BUDGET.0, FULL_BUDGET.1))]
    pub full_budget: usize,
    /// Search space: lab (the design file's [optimize] bounds, else L0/L, L/W and the field up
    /// to the coil limit, in the design's material and fluid) or paper (L0/L, L/W, Mn ∈ [1, 500]
    /// and Fn ∈ [5, 30], the paper's non-dimensional space; --vary still adds or replaces).
    #[arg(long, value_enum, default_value = "lab")]
    pub space: SpaceArg,
    /// What to maximize: blpc (body lengths per cycle) or speed (mm/s, blpc × L̄ × frequency:
    /// what a lab sees, so a faster or longer film can win at a lower blpc).
    #[arg(long, value_enum, default_value = "blpc")]
    pub objective: ObjectiveArg,
    /// Confirmation: the full model's blpc within this fraction of the corrected surrogate's
    /// prediction.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub confirm_tolerance: f64,
    /// Cycles of the final check on the full model (stability, reversal of the design about to
    /// be confirmed): the full model's carangiform recovers from a 90° pitch at about 0.63 of
    /// its deviation a cycle, within the 10 % tolerance after about ten cycles.
    #[arg(long, default_value_t = 10, allow_negative_numbers = true, value_parser = count(CYCLES.0, CYCLES.1))]
    pub check_cycles: usize,
    /// Rerun the best feasible candidates on the full model and compare.
    #[arg(long, value_enum)]
    pub verify: Option<VerifyModel>,
    /// Candidates to verify (single fidelity; default 3), or screened candidates that start on
    /// the full model beside the design (multi-fidelity; default 1): distinct feasible points,
    /// fastest first.
    #[arg(long, allow_negative_numbers = true, value_parser = count(TOP.0, TOP.1))]
    pub top: Option<usize>,
    /// Most evaluations, the global start included.
    #[arg(long, default_value_t = 150, allow_negative_numbers = true, value_parser = count(BUDGET.0, BUDGET.1))]
    pub budget: usize,
    /// Output directory (default optimize-<design>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the search checkpointed in --out (a larger --budget extends it).
    #[arg(long)]
    pub resume: bool,
    /// Decision variable NAME=LOWER:UPPER (repeatable): l0_over_l, aspect_ratio, field_mt,
    /// frequency_hz, direction_deg.K.PLANE or a dotted design path. Replaces the design file's
    /// [optimize] bound of that name; without either: l0_over_l=0.1:1, aspect_ratio=1:8,
    /// field_mt=2:COIL_MAX.
    #[arg(long, value_name = "NAME=LO:HI")]
    pub vary: Vec<String>,
    /// Largest field amplitude the coils give [mT] (default: the design's [optimize]
    /// coil_max_mt, else 20).
    #[arg(long, allow_negative_numbers = true)]
    pub coil_max_mt: Option<f64>,
    /// Axes of the stability constraint (x roll, y pitch, z yaw), or "none". Roll is left out
    /// by default: for a film magnetized along x under a field in the x–z plane, roll about x
    /// turns the stroke plane without any magnetic restoring torque (the field cannot twist a
    /// moment about its own axis), and the surrogate keeps a rolled carangiform rolled.
    #[arg(long, default_value = "yz")]
    pub stability_axes: String,
    /// Tilt angles of the stability constraint [deg]: a comma list or FROM:TO:STEP.
    #[arg(long, default_value = "45,90")]
    pub stability_angles: String,
    /// Relative tolerance of the stability constraint.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub stability_tolerance: f64,
    /// Require on-the-fly reversal with at least this completeness (−blpc after/before).
    #[arg(long, value_name = "MIN", allow_negative_numbers = true)]
    pub bidirectional: Option<f64>,
    /// Versatility as constraints: stable about all three axes and bi-directional on the fly
    /// with completeness ≥ 0.9 (a larger --bidirectional is kept); overrides --stability-axes.
    #[arg(long)]
    pub versatile: bool,
    /// Write the trade-off of speed against versatility over the evaluated designs
    /// (pareto.csv, pareto.md, pareto.png/svg; the screening's, in a multi-fidelity search).
    #[arg(long)]
    pub pareto: bool,
    /// Points of the global start (a Halton sequence over the bounds), besides the design.
    #[arg(long, default_value_t = 40, allow_negative_numbers = true, value_parser = count(STARTS.0, STARTS.1))]
    pub starts: usize,
    /// Most local searches, from the best distinct starts in turn, while the budget lasts.
    #[arg(long, default_value_t = 8, allow_negative_numbers = true, value_parser = count(SEARCHES.0, SEARCHES.1))]
    pub searches: usize,
    /// Cycles per evaluation (default 5 single-fidelity, 3 multi-fidelity: the full model's
    /// runs are what the main job's time goes to).
    #[arg(long, allow_negative_numbers = true, value_parser = count(CYCLES.0, CYCLES.1))]
    pub cycles: Option<usize>,
    /// Fluid number Fn held during the search (sets the viscosity; default: the design's).
    #[arg(long = "fn", allow_negative_numbers = true)]
    pub fn_: Option<f64>,
    /// Overrides: path.in.file=value, surrogate.key=value, full.key=value.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// A sweep directory over the same variables (columns set_<name>) to compare with: its
    /// fastest steady points are checked against the same constraints until one passes.
    #[arg(long, value_name = "SWEEP_DIR")]
    pub baseline: Option<PathBuf>,
    /// Where a multi-fidelity search's full-model runs go: this machine's threads (local), or
    /// one Slurm job array per batch of runs (slurm: the search waits for each array; sbatch
    /// takes partition, time limit and account from SBATCH_* variables).
    #[arg(long, value_enum, default_value = "local")]
    pub cluster: ClusterArg,
    /// CPUs of each Slurm task (--cluster slurm).
    #[arg(long, default_value_t = 2, allow_negative_numbers = true, value_parser = count(1, 1024))]
    pub slurm_cpus: usize,
    /// Run one Slurm array task of a --cluster slurm search's batch directory (set by the
    /// search itself).
    #[arg(long, hide = true, value_name = "DIR")]
    pub evaluate_batch: Option<PathBuf>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Where a multi-fidelity search's full-model runs go.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum ClusterArg {
    Local,
    Slurm,
}

/// How the search uses the two models.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum FidelityArg {
    Multi,
    Single,
}

/// The search space's preset.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum SpaceArg {
    Lab,
    Paper,
}

/// What the search maximizes.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum ObjectiveArg {
    Blpc,
    Speed,
}

/// The axes a versatile swimmer is stable about: roll, pitch and yaw.
const VERSATILE_AXES: [char; 3] = ['x', 'y', 'z'];
/// The least reversal completeness of a versatile swimmer (Step 12: bi-directional on the fly,
/// completeness ≥ 0.9).
const VERSATILE_COMPLETENESS: f64 = 0.9;

/// `NAME=LO:HI`.
fn parse_vary(text: &str) -> Result<Bound, InputError> {
    let bad = || InputError::invalid("--vary", format!("{text:?}: expected NAME=LOWER:UPPER"));
    let (name, range) = text.split_once('=').ok_or_else(bad)?;
    let (lo, hi) = range.split_once(':').ok_or_else(bad)?;
    Ok(Bound {
        name: name.trim().to_string(),
        lower: lo.trim().parse().map_err(|_| bad())?,
        upper: hi.trim().parse().map_err(|_| bad())?,
    })
}

impl OptimizeArgs {
    /// The library request of these flags.
    fn request(&self) -> Result<Request, InputError> {
        let stability = if self.versatile {
            Some((
                VERSATILE_AXES.to_vec(),
                parse_angles(&self.stability_angles, "--stability-angles")?,
            ))
        } else if self.stability_axes == "none" {
            None
        } else {
            Some((
                parse_axes(&self.stability_axes, "--stability-axes")?,
                parse_angles(&self.stability_angles, "--stability-angles")?,
            ))
        };
        let multi = matches!(self.fidelity, FidelityArg::Multi);
        if matches!(self.cluster, ClusterArg::Slurm) && !multi {
            return Err(InputError::invalid(
                "--cluster",
                "slurm sends a multi-fidelity search's full-model runs to Slurm: allowed with \
                 --fidelity multi (a single-model search runs here; sweeps have \
                 scripts/slurm/sweep.sbatch)",
            ));
        }
        Ok(Request {
            fidelity: if multi {
                Fidelity::Multi
            } else {
                Fidelity::Single
            },
            goal: match self.objective {
                ObjectiveArg::Blpc => Goal::Blpc,
                ObjectiveArg::Speed => Goal::SpeedMmPerS,
            },
            space: match self.space {
                SpaceArg::Lab => Space::Lab,
                SpaceArg::Paper => Space::Paper,
            },
            full_budget: self.full_budget,
            confirm_tolerance: self.confirm_tolerance,
            check_cycles: self.check_cycles,
            design: self
                .design
                .clone()
                .unwrap_or_else(|| PathBuf::from(DEFAULT_DESIGN)),
            model: self.model.into(),
            verify: self.verify.is_some(),
            top: self.top.unwrap_or(if multi { 1 } else { 3 }),
            budget: self.budget,
            out: self.out.clone(),
            resume: self.resume,
            vary: self
                .vary
                .iter()
                .map(|v| parse_vary(v))
                .collect::<Result<_, _>>()?,
            coil_max_mt: self.coil_max_mt,
            stability,
            stability_tolerance: self.stability_tolerance,
            bidirectional: if self.versatile {
                Some(
                    self.bidirectional
                        .map_or(VERSATILE_COMPLETENESS, |b| b.max(VERSATILE_COMPLETENESS)),
                )
            } else {
                self.bidirectional
            },
            pareto: self.pareto,
            starts: self.starts,
            searches: self.searches,
            cycles: self.cycles.unwrap_or(if multi { 3 } else { 5 }),
            fn_: self.fn_,
            set: self.set.clone(),
            baseline: self.baseline.clone(),
            cluster: match self.cluster {
                ClusterArg::Local => Cluster::Local,
                ClusterArg::Slurm => Cluster::Slurm {
                    cpus: self.slurm_cpus,
                },
            },
            evaluate_batch: self.evaluate_batch.clone(),
        })
    }
}

pub fn run(args: &OptimizeArgs) -> Result<()> {
    let request = args.request()?;
    if let Some(dir) = &request.evaluate_batch {
        return evaluate_batch(&request, dir);
    }
    let job = run_job(&request)?;
    if args.json {
        println!("{}", serde_json::to_string(&job.summary)?);
    } else {
        print!("{}", job.report);
        let files = match args.fidelity {
            FidelityArg::Multi => "report.md, summary.json, multifidelity.json, screen/, best/",
            FidelityArg::Single => {
                "report.md, summary.json, evaluations.csv, iterations.csv, best/"
            }
        };
        println!("\nwrote {}/{{{files}}}", job.out.display());
    }
    Ok(())
}
