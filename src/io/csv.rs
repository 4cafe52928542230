//! CSV tables: reading the complete rows of a file being appended to, columns by name, rows
//! sorted by their point number, and JSON values as cells.
use crate::error::InputError;
use crate::io::atomic::write_atomic;
use anyhow::{Context, Result};
use serde_json::Value;
use std::fs::OpenOptions;
use std::path::Path;

/// Index of column `name` in `header`, or of `set_<name>` (a swept input); `field` names the
/// option in the error.
pub fn column(header: &[String], name: &str, field: &str) -> Result<usize, InputError> {
    header
        .iter()
        .position(|h| h == name)
        .or_else(|| header.iter().position(|h| *h == format!("set_{name}")))
        .ok_or_else(|| {
            InputError::invalid(
                field,
                format!(
                    "no column {name:?} in the CSV; allowed: {}",
                    header.join(", ")
                ),
            )
        })
}

/// A JSON value as a CSV cell: null empty, strings bare, arrays joined by `;`.
pub fn cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        Value::Array(a) => a.iter().map(cell).collect::<Vec<_>>().join(";"),
        other => other.to_string(),
    }
}

/// Reads the complete rows of a rows.csv; `truncate` cuts a torn last line off the file.
pub fn read_rows(path: &Path, truncate: bool) -> Result<(Vec<String>, Vec<csv::StringRecord>)> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if truncate && complete < bytes.len() {
        let f = OpenOptions::new().write(true).open(path)?;
        f.set_len(complete as u64)?;
    }
    let mut r = csv::Reader::from_reader(&bytes[..complete]);
    let header = r.headers()?.iter().map(str::to_string).collect();
    let rows = r.records().collect::<Result<Vec<_>, _>>()?;
    Ok((header, rows))
}

/// Point number of a row.
pub fn point_of(row: &csv::StringRecord) -> Result<usize> {
    row.get(0)
        .and_then(|s| s.parse().ok())
        .with_context(|| format!("row without a point number: {row:?}"))
}

/// Writes `rows` sorted by point as a CSV with `header`, atomically.
pub fn write_sorted(path: &Path, header: &[String], rows: &mut [csv::StringRecord]) -> Result<()> {
    rows.sort_by_key(|r| point_of(r).unwrap_or(usize::MAX));
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header)?;
    for r in rows.iter() {
        w.write_record(r)?;
    }
    write_atomic(path, &w.into_inner()?)?;
    Ok(())
}
