//! Errors in design files and requested overrides.
use thiserror::Error;

/// A design that cannot be built: every variant names the offending field.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DesignError {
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

impl DesignError {
    /// Out-of-range error for a numeric field.
    pub fn range(field: impl Into<String>, value: f64, allowed: impl Into<String>) -> Self {
        DesignError::OutOfRange {
            field: field.into(),
            value: format!("{value}"),
            allowed: allowed.into(),
        }
    }
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        DesignError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Checks `lo < value <= hi` style bounds with a message naming the field.
/// Checks that the count `value` of `field` lies in [lo, hi].
pub(crate) fn check_count(
    field: &str,
    value: usize,
    lo: usize,
    hi: usize,
) -> Result<(), DesignError> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(DesignError::range(
            field,
            value as f64,
            format!("integer in [{lo}, {hi}]"),
        ))
    }
}

pub(crate) fn check_range(
    field: &str,
    value: f64,
    lo: f64,
    hi: f64,
    lo_inclusive: bool,
) -> Result<(), DesignError> {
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
    Err(DesignError::range(
        field,
        value,
        format!("{open}{lo}, {hi_s}"),
    ))
}
