//! What a command runs on: a design file read once (presets and `--set` overrides applied), the
//! settings of the models it needs, and parameters applied in memory on top of them.
//!
//! A sweep point, a stability tilt, a verify target and an optimizer stencil point are all
//! [`Setup::with`] of one loaded setup: no file is read and no number turned into text again.
use crate::design::Design;
use crate::error::InputError;
use crate::io::design_file::load_design_sources;
use crate::io::fingerprint;
use crate::model::{Model, ModelKind, is_model_set};
use crate::params::{Parameter, apply};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A loaded design, its models, and the parameters to apply.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The design file.
    pub path: PathBuf,
    /// The design as the file and its `--set` overrides give it.
    base: Design,
    /// Parameters on top of `base`, in the order given (see [`crate::params`] for the order
    /// they apply in).
    params: Vec<(Parameter, f64)>,
    /// The models loaded, with their overrides.
    models: Vec<Model>,
    /// Every file read: the design, its presets, the model settings.
    sources: Vec<PathBuf>,
}

impl Setup {
    /// Reads the design at `path` with the design overrides among `sets` (`path=value`), and the
    /// settings of each model of `kinds` with theirs (`surrogate.*`, `full.*`, `regimes.*`).
    pub fn load(path: &Path, sets: &[String], kinds: &[ModelKind]) -> Result<Setup, InputError> {
        let design_sets: Vec<String> = sets.iter().filter(|s| !is_model_set(s)).cloned().collect();
        let (base, mut sources) = load_design_sources(path, &design_sets)?;
        let models = kinds
            .iter()
            .map(|&k| Model::load_sources(k, Some(path), sets, &mut sources))
            .collect::<Result<_, _>>()?;
        sources.sort();
        sources.dedup();
        Ok(Setup {
            path: path.to_path_buf(),
            base,
            params: Vec::new(),
            models,
            sources,
        })
    }

    /// This setup with `point` applied after its own parameters.
    pub fn with(&self, point: &[(Parameter, f64)]) -> Setup {
        let mut s = self.clone();
        s.params.extend_from_slice(point);
        s
    }

    /// Every input file (design, presets, model settings) and the fingerprint of its content
    /// now: what a resumed run must find unchanged.
    pub fn inputs(&self) -> BTreeMap<String, String> {
        self.sources
            .iter()
            .map(|p| {
                let bytes = std::fs::read(p).unwrap_or_default();
                (p.display().to_string(), fingerprint(&bytes))
            })
            .collect()
    }

    /// The parameters applied on top of the design file.
    pub fn params(&self) -> &[(Parameter, f64)] {
        &self.params
    }

    /// The design file's stem, which labels reports.
    pub fn label(&self) -> String {
        label(&self.path)
    }

    /// The design with every parameter applied, checked.
    pub fn design(&self) -> Result<Design, InputError> {
        let mut d = self.base.clone();
        apply(&mut d, &self.params)?;
        Ok(d)
    }

    /// The model of `kind` with the model parameters applied.
    pub fn model(&self, kind: ModelKind) -> Result<Model, InputError> {
        let mut m = self
            .models
            .iter()
            .find(|m| m.kind() == kind)
            .cloned()
            .ok_or_else(|| {
                InputError::invalid(
                    "--model",
                    format!("the {} model was not loaded", kind.name()),
                )
            })?;
        for (p, v) in &self.params {
            if let Parameter::ModelPath(path) = p {
                m.set(path, *v)?;
            }
        }
        Ok(m)
    }

    /// Every loaded model with the model parameters applied.
    pub fn models(&self) -> Result<Vec<Model>, InputError> {
        self.models.iter().map(|m| self.model(m.kind())).collect()
    }

    /// The design and the model of `kind`.
    pub fn resolve(&self, kind: ModelKind) -> Result<(Design, Model), InputError> {
        Ok((self.design()?, self.model(kind)?))
    }
}

/// Design name for reports: the file stem.
pub fn label(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}
