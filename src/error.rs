//! Bad input: design files, model settings, plans, flags and requests that cannot be used.
//!
//! Every variant names the offending field; the command line exits with code 2 on any of them.
use thiserror::Error;

/// Input that cannot be used: every variant names the offending field (and, for numbers, the
/// allowed range).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum InputError {
    #[error("{field} = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        field: String,
        value: String,
        allowed: String,
    },
    #[error("{field} is required{context}")]
    Missing { field: String, context: String },
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

impl InputError {
    /// Out-of-range error for a numeric field.
    pub fn range(field: impl Into<String>, value: f64, allowed: impl Into<String>) -> Self {
        InputError::OutOfRange {
            field: field.into(),
            value: format!("{value}"),
            allowed: allowed.into(),
        }
    }
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        InputError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Checks that the count `value` of `field` lies in [lo, hi].
pub fn check_count(field: &str, value: usize, lo: usize, hi: usize) -> Result<(), InputError> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(InputError::range(
            field,
            value as f64,
            format!("integer in [{lo}, {hi}]"),
        ))
    }
}

/// Checks that `value` is finite and lies in (lo, hi] (or [lo, hi] when `lo_inclusive`), with a
/// message naming the field and the range.
pub fn check_range(
    field: &str,
    value: f64,
    lo: f64,
    hi: f64,
    lo_inclusive: bool,
) -> Result<(), InputError> {
    let above = if lo_inclusive {
        value >= lo
    } else {
        value > lo
    };
    if value.is_finite() && above && value <= hi {
        return Ok(());
    }
    let open = if lo_inclusive { "[" } else { "(" };
    let hi_s = if hi.is_infinite() {
        "inf)".to_string()
    } else {
        format!("{hi}]")
    };
    Err(InputError::range(
        field,
        value,
        format!("{open}{lo}, {hi_s}"),
    ))
}
