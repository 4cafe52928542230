//! The model factory: which model answers ([`ModelKind`]) and a loaded model of either kind
//! ([`Model`]), whose settings are read once (from models/surrogate.toml or models/full.toml,
//! and the shared models/regimes.toml and models/imperfection.toml) and changed in memory. The
//! physics modules only define their settings; every file of models/ is read here.
use crate::design::Design;
use crate::error::InputError;
use crate::fsi::FullModel;
use crate::io::design_file::{load_settings, with_number};
use crate::params::MODEL_PREFIXES;
use crate::rod::RodModel;
use crate::settings::Validate;
use crate::sim::Imperfection;
use crate::sim::metrics::Thresholds;
use crate::sim::{DeformOutcome, DeformRequest, RunOptions, SimError, SimOutcome, Simulator};
use nalgebra::Matrix6;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Which model answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// Kirchhoff rod + resistive-force theory (fast).
    Surrogate,
    /// Shell of constant-strain triangles in Stokes flow (regularized Stokeslets).
    Full,
}

impl ModelKind {
    /// The name the model reports ([`Simulator::name`]) and its settings prefix.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Surrogate => "surrogate",
            ModelKind::Full => "full",
        }
    }
}

/// A loaded model of either kind.
#[derive(Debug, Clone)]
pub enum Model {
    Surrogate(RodModel),
    Full(FullModel),
}

/// Reads models/`file` (searched near `near`) with `sets` (prefix stripped) and checks it;
/// errors name `prefix.key`.
fn read<T: serde::de::DeserializeOwned + Validate>(
    file: &str,
    prefix: &str,
    near: Option<&Path>,
    sets: &[String],
    sources: &mut Vec<PathBuf>,
) -> Result<T, InputError> {
    let (t, path): (T, PathBuf) = load_settings(file, prefix, near, sets)?;
    t.validate(prefix)?;
    sources.push(path);
    Ok(t)
}

/// models/`name`.toml with `sets` (prefix stripped), and models/regimes.toml and
/// models/imperfection.toml as they are.
fn read_with_shared<T: serde::de::DeserializeOwned + Validate>(
    name: &str,
    near: Option<&Path>,
    sets: &[String],
    sources: &mut Vec<PathBuf>,
) -> Result<(T, Thresholds, Imperfection), InputError> {
    Ok((
        read(&format!("{name}.toml"), name, near, sets, sources)?,
        read("regimes.toml", "regimes", near, &[], sources)?,
        read("imperfection.toml", "imperfection", near, &[], sources)?,
    ))
}

impl RodModel {
    /// Settings from models/surrogate.toml (searched near `near`) with `surrogate.*` overrides
    /// (prefix stripped), the regime thresholds of models/regimes.toml and the imperfection of
    /// models/imperfection.toml.
    pub fn load(near: Option<&Path>, sets: &[String]) -> Result<Self, InputError> {
        Self::load_sources(near, sets, &mut Vec::new())
    }

    fn load_sources(
        near: Option<&Path>,
        sets: &[String],
        sources: &mut Vec<PathBuf>,
    ) -> Result<Self, InputError> {
        let (settings, regimes, imperfection) = read_with_shared("surrogate", near, sets, sources)?;
        Ok(RodModel {
            settings,
            regimes,
            imperfection,
        })
    }
}

impl FullModel {
    /// Settings from models/full.toml (searched near `near`) with `full.*` overrides (prefix
    /// stripped), the regime thresholds of models/regimes.toml and the imperfection of
    /// models/imperfection.toml.
    pub fn load(near: Option<&Path>, sets: &[String]) -> Result<Self, InputError> {
        Self::load_sources(near, sets, &mut Vec::new())
    }

    fn load_sources(
        near: Option<&Path>,
        sets: &[String],
        sources: &mut Vec<PathBuf>,
    ) -> Result<Self, InputError> {
        let (settings, regimes, imperfection) = read_with_shared("full", near, sets, sources)?;
        Ok(FullModel {
            settings,
            regimes,
            imperfection,
        })
    }
}

/// The `prefix.`-overrides among `sets`, with the prefix stripped.
fn prefixed(sets: &[String], prefix: &str) -> Vec<String> {
    sets.iter()
        .filter_map(|s| s.trim_start().strip_prefix(prefix).map(str::to_string))
        .collect()
}

/// Whether `set` (`path=value`) overrides a model setting rather than the design.
pub fn is_model_set(set: &str) -> bool {
    MODEL_PREFIXES
        .iter()
        .any(|p| set.trim_start().starts_with(p))
}

impl Model {
    /// Reads the settings of `kind` (models/surrogate.toml or models/full.toml, and the shared
    /// models/regimes.toml and models/imperfection.toml, searched near `near`) with the
    /// overrides among `sets` that start with its prefix, `regimes.` or `imperfection.`; the
    /// other model's overrides are ignored, so one command line can drive both.
    pub fn load(
        kind: ModelKind,
        near: Option<&Path>,
        sets: &[String],
    ) -> Result<Model, InputError> {
        Self::load_sources(kind, near, sets, &mut Vec::new())
    }

    /// [`Model::load`], adding the files it read to `sources`.
    pub fn load_sources(
        kind: ModelKind,
        near: Option<&Path>,
        sets: &[String],
        sources: &mut Vec<PathBuf>,
    ) -> Result<Model, InputError> {
        let own = prefixed(sets, &format!("{}.", kind.name()));
        let mut model = match kind {
            ModelKind::Surrogate => Model::Surrogate(RodModel::load_sources(near, &own, sources)?),
            ModelKind::Full => Model::Full(FullModel::load_sources(near, &own, sources)?),
        };
        let regime_sets = prefixed(sets, "regimes.");
        if !regime_sets.is_empty() {
            *model.regimes_mut() = read("regimes.toml", "regimes", near, &regime_sets, sources)?;
        }
        let imperfection_sets = prefixed(sets, "imperfection.");
        if !imperfection_sets.is_empty() {
            *model.imperfection_mut() = read(
                "imperfection.toml",
                "imperfection",
                near,
                &imperfection_sets,
                sources,
            )?;
        }
        Ok(model)
    }

    pub fn kind(&self) -> ModelKind {
        match self {
            Model::Surrogate(_) => ModelKind::Surrogate,
            Model::Full(_) => ModelKind::Full,
        }
    }

    /// Sets the model path `path` (with its prefix: `surrogate.`, `full.`, `regimes.` or
    /// `imperfection.`) to `v`; a path of the other model is ignored. The settings are checked
    /// again.
    pub fn set(&mut self, path: &str, v: f64) -> Result<(), InputError> {
        if let Some(rest) = path.strip_prefix("regimes.") {
            let th = self.regimes_mut();
            *th = with_number(th, "regimes", rest, v)?;
            return th.validate("regimes");
        }
        if let Some(rest) = path.strip_prefix("imperfection.") {
            let im = self.imperfection_mut();
            *im = with_number(im, "imperfection", rest, v)?;
            return im.validate("imperfection");
        }
        let Some(rest) = path.strip_prefix(&format!("{}.", self.kind().name())) else {
            return Ok(());
        };
        match self {
            Model::Surrogate(m) => {
                m.settings = with_number(&m.settings, "surrogate", rest, v)?;
                m.settings.validate("surrogate")
            }
            Model::Full(m) => {
                m.settings = with_number(&m.settings, "full", rest, v)?;
                m.settings.validate("full")
            }
        }
    }

    fn regimes_mut(&mut self) -> &mut Thresholds {
        match self {
            Model::Surrogate(m) => &mut m.regimes,
            Model::Full(m) => &mut m.regimes,
        }
    }

    /// The imperfection the model applies to swimming runs.
    pub fn imperfection(&self) -> Imperfection {
        match self {
            Model::Surrogate(m) => m.imperfection,
            Model::Full(m) => m.imperfection,
        }
    }

    fn imperfection_mut(&mut self) -> &mut Imperfection {
        match self {
            Model::Surrogate(m) => &mut m.imperfection,
            Model::Full(m) => &mut m.imperfection,
        }
    }

    /// The model as a simulator.
    pub fn simulator(&self) -> &dyn Simulator {
        match self {
            Model::Surrogate(m) => m,
            Model::Full(m) => m,
        }
    }
}

impl Simulator for Model {
    fn name(&self) -> &'static str {
        self.kind().name()
    }
    fn thresholds(&self) -> Thresholds {
        self.simulator().thresholds()
    }
    fn simulate(&self, design: &Design, run: &RunOptions) -> Result<SimOutcome, SimError> {
        self.simulator().simulate(design, run)
    }
    fn deform(&self, design: &Design, req: &DeformRequest) -> Result<DeformOutcome, SimError> {
        self.simulator().deform(design, req)
    }
    fn resistance(&self, design: &Design) -> Result<Matrix6<f64>, SimError> {
        self.simulator().resistance(design)
    }
}
