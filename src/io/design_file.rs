//! Reading design files: presets from models/, `--set` overrides, and validation.
//!
//! Order of precedence: model preset < design file < `--set path=value`. Nothing is written.
use crate::design::Design;
use crate::error::InputError;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// Directories searched for a models/ file: next to the design (`models`, then `../models`),
/// the working directory's `models`, and `$MAGSWIM_MODELS`. An exported design finds the
/// settings exported beside it first.
pub fn model_dirs(near: Option<&Path>) -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    if let Some(dir) = near.and_then(Path::parent) {
        dirs.push(dir.join("models"));
        dirs.push(dir.join("../models"));
    }
    dirs.push(PathBuf::from("models"));
    if let Ok(env) = std::env::var("MAGSWIM_MODELS") {
        dirs.push(PathBuf::from(env));
    }
    dirs.push(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models"));
    dirs
}

/// Reads `models/<rel>` from the first directory of [`model_dirs`] that has it.
pub fn read_model(rel: &str, near: Option<&Path>) -> Result<(PathBuf, Table), InputError> {
    for dir in model_dirs(near) {
        let path = dir.join(rel);
        if path.is_file() {
            let table = read_table(&path)?;
            return Ok((path, table));
        }
    }
    Err(InputError::invalid(
        format!("models/{rel}"),
        "not found next to the design, in ./models or in $MAGSWIM_MODELS",
    ))
}

/// Parses a TOML file into a table.
pub fn read_table(path: &Path) -> Result<Table, InputError> {
    let text = std::fs::read_to_string(path).map_err(|source| InputError::Io {
        path: path.display().to_string(),
        source,
    })?;
    text.parse::<Table>().map_err(|e| InputError::Parse {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Replaces a `preset = "name"` table by models/<dir>/<name>.toml merged under its own keys.
/// Returns the preset file read, if any.
fn resolve_preset(
    table: &mut Table,
    key: &str,
    dir: &str,
    near: &Path,
) -> Result<Option<PathBuf>, InputError> {
    let Some(Value::Table(own)) = table.get(key) else {
        return Ok(None);
    };
    let Some(name) = own.get("preset") else {
        return Ok(None);
    };
    let name = name.as_str().ok_or_else(|| {
        InputError::invalid(
            format!("{key}.preset"),
            "must be a string naming a file in models/",
        )
    })?;
    let (path, mut merged) = read_model(&format!("{dir}/{name}.toml"), Some(near))?;
    for (k, v) in own.clone() {
        merged.insert(k, v);
    }
    merged.remove("name");
    table.insert(key.to_string(), Value::Table(merged));
    Ok(Some(path))
}

/// Parses the right-hand side of `--set`: a TOML value, or else a bare string.
fn parse_value(text: &str) -> Value {
    format!("v = {text}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(text.to_string()))
}

/// Applies `path.in.file=value` to a TOML table; numeric path parts index arrays.
pub fn apply_set(table: &mut Table, assignment: &str) -> Result<(), InputError> {
    let (path, value) = assignment.split_once('=').ok_or_else(|| {
        InputError::invalid(
            "--set",
            format!("expected path.in.file=value, got {assignment:?}"),
        )
    })?;
    set_value(table, path.trim(), parse_value(value.trim()))
}

/// A number as the TOML value `--set path=number` would give: an integer when it is one.
pub fn number_value(v: f64) -> Value {
    if v.fract() == 0.0 && v.abs() < 9e15 {
        Value::Integer(v as i64)
    } else {
        Value::Float(v)
    }
}

/// Sets the dotted `path` of a TOML table to `value`; numeric path parts index arrays.
pub fn set_value(table: &mut Table, path: &str, value: Value) -> Result<(), InputError> {
    let keys: Vec<&str> = path.split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(InputError::invalid(
            "--set",
            format!("empty key in {path:?}"),
        ));
    }
    let (last, parents) = keys.split_last().expect("split of a non-empty path");
    let mut node = table;
    for key in parents {
        let child = node
            .entry(key.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        node = match child {
            Value::Table(t) => t,
            Value::Array(a) => return set_in_array(a, &keys, path, value),
            _ => {
                return Err(InputError::invalid(path, format!("{key:?} is not a table")));
            }
        };
    }
    node.insert(last.to_string(), value);
    Ok(())
}

/// Continues [`set_value`] inside an array: `segments.1.length=0.4`.
fn set_in_array(
    array: &mut [Value],
    keys: &[&str],
    path: &str,
    value: Value,
) -> Result<(), InputError> {
    let at = keys
        .iter()
        .position(|k| k.parse::<usize>().is_ok())
        .ok_or_else(|| InputError::invalid(path, "an array needs a numeric index"))?;
    let idx: usize = keys[at].parse().expect("checked above");
    let len = array.len();
    let slot = array
        .get_mut(idx)
        .ok_or_else(|| InputError::range(path, idx as f64, format!("array index in [0, {len})")))?;
    let rest = &keys[at + 1..];
    match (slot, rest.is_empty()) {
        (slot, true) => *slot = value,
        (Value::Table(t), false) => set_value(t, &rest.join("."), value)?,
        _ => {
            return Err(InputError::invalid(
                path,
                "indexes into a non-table element",
            ));
        }
    }
    Ok(())
}

/// `value` (settings or a design) with its dotted `path` set to the number `v`, rebuilt
/// through its serde form; errors name `prefix.path`.
pub fn with_number<T: serde::Serialize + serde::de::DeserializeOwned>(
    value: &T,
    prefix: &str,
    path: &str,
    v: f64,
) -> Result<T, InputError> {
    let field = if prefix.is_empty() {
        path.to_string()
    } else {
        format!("{prefix}.{path}")
    };
    let Ok(Value::Table(mut table)) = Value::try_from(value) else {
        return Err(InputError::invalid(field, "cannot be set by path"));
    };
    set_value(&mut table, path, number_value(v))?;
    serde_path_to_error::deserialize(Value::Table(table)).map_err(|e| InputError::Parse {
        path: format!("{field}: {}", e.path()),
        message: e.into_inner().to_string(),
    })
}

/// Loads model settings from models/`file` with `key=value` overrides (already stripped of the
/// model prefix), and the path it read; errors name `prefix.key`.
pub fn load_settings<T: serde::de::DeserializeOwned>(
    file: &str,
    prefix: &str,
    near: Option<&Path>,
    sets: &[String],
) -> Result<(T, PathBuf), InputError> {
    let (path, mut table) = read_model(file, near)?;
    table.remove("source");
    for s in sets {
        apply_set(&mut table, s)?;
    }
    let t =
        serde_path_to_error::deserialize(Value::Table(table)).map_err(|e| InputError::Parse {
            path: format!("{}: {prefix}.{}", path.display(), e.path()),
            message: e.into_inner().to_string(),
        })?;
    Ok((t, path))
}

/// Loads a design: presets, then `--set` overrides, then deserialization and validation.
pub fn load_design(path: &Path, sets: &[String]) -> Result<Design, InputError> {
    load_design_sources(path, sets).map(|(d, _)| d)
}

/// [`load_design`], and the files it read (the design and its presets).
pub fn load_design_sources(
    path: &Path,
    sets: &[String],
) -> Result<(Design, Vec<PathBuf>), InputError> {
    let mut table = read_table(path)?;
    let mut sources = vec![path.to_path_buf()];
    sources.extend(resolve_preset(&mut table, "material", "materials", path)?);
    sources.extend(resolve_preset(&mut table, "fluid", "fluids", path)?);
    for s in sets {
        apply_set(&mut table, s)?;
    }
    Ok((
        design_from_table(table, &path.display().to_string())?,
        sources,
    ))
}

/// Deserializes and validates a design table; errors name the field path.
pub fn design_from_table(table: Table, origin: &str) -> Result<Design, InputError> {
    let design: Design = serde_path_to_error::deserialize(Value::Table(table)).map_err(|e| {
        let at = e.path().to_string();
        InputError::Parse {
            path: if at == "." {
                origin.to_string()
            } else {
                format!("{origin}: {at}")
            },
            message: e.into_inner().to_string(),
        }
    })?;
    design.validate()?;
    Ok(design)
}
