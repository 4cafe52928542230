//! Validated settings: every field of a settings struct carries its allowed range, written once
//! beside the field and checked in one place (in the manner of Clarabel's validated builders).
//!
//! ```ignore
//! validated_settings! {
//!     /// Numerical knobs.
//!     #[derive(Debug, Clone, Serialize, Deserialize)]
//!     pub struct Knobs {
//!         /// Steps per field period.
//!         pub steps: usize => count(4, 1000),
//!         /// Tolerance, in (0, 0.01].
//!         pub tol: f64 => above(0.0, 1e-2),
//!     }
//! }
//! knobs.validate("prefix")?; // errors name "prefix.steps", "prefix.tol"
//! ```
use crate::error::{InputError, check_count, check_range};

/// Settings that check their own fields; `prefix` is the name of the table they were read as
/// (e.g. "surrogate"), so errors name "prefix.field".
pub trait Validate {
    fn validate(&self, prefix: &str) -> Result<(), InputError>;
}

/// Declares a settings struct whose every field is followed by `=> check(args)`, one of the
/// checks of this module, and implements [`Validate`] for it.
macro_rules! validated_settings {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $(
                $(#[$fmeta:meta])*
                pub $field:ident : $ty:ty => $check:ident ( $($arg:expr),* $(,)? )
            ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        pub struct $name {
            $( $(#[$fmeta])* pub $field: $ty, )*
        }

        impl $crate::settings::Validate for $name {
            fn validate(&self, prefix: &str) -> Result<(), $crate::error::InputError> {
                $(
                    $crate::settings::$check(
                        &format!("{prefix}.{}", stringify!($field)),
                        &self.$field
                        $(, $arg)*
                    )?;
                )*
                Ok(())
            }
        }
    };
}
pub(crate) use validated_settings;

/// An integer in [lo, hi].
pub fn count(field: &str, value: &usize, lo: usize, hi: usize) -> Result<(), InputError> {
    check_count(field, *value, lo, hi)
}

/// A finite number in (lo, hi].
pub fn above(field: &str, value: &f64, lo: f64, hi: f64) -> Result<(), InputError> {
    check_range(field, *value, lo, hi, false)
}

/// A finite number in [lo, hi].
pub fn within(field: &str, value: &f64, lo: f64, hi: f64) -> Result<(), InputError> {
    check_range(field, *value, lo, hi, true)
}

/// Absent, or a finite number in (lo, hi].
pub fn optional_above(
    field: &str,
    value: &Option<f64>,
    lo: f64,
    hi: f64,
) -> Result<(), InputError> {
    value.map_or(Ok(()), |v| above(field, &v, lo, hi))
}

/// A table of its own, checked with its own ranges under `field`.
pub fn nested<T: Validate>(field: &str, value: &T) -> Result<(), InputError> {
    value.validate(field)
}

/// Any value of the type (an enum whose every variant is allowed).
pub fn any<T>(_field: &str, _value: &T) -> Result<(), InputError> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    validated_settings! {
        /// Two knobs and a nested table.
        #[derive(Debug, Clone)]
        pub struct Outer {
            pub steps: usize => count(4, 10),
            pub tol: f64 => above(0.0, 1.0),
            pub gap: Option<f64> => optional_above(0.0, 2.0),
            pub inner: Inner => nested(),
        }
    }

    validated_settings! {
        #[derive(Debug, Clone)]
        pub struct Inner {
            pub share: f64 => within(0.0, 1.0),
        }
    }

    /// Each field is checked with its own range, and the error names prefix.field (nested
    /// tables prefix.table.field) with the allowed range.
    #[test]
    fn every_field_is_checked_and_named() {
        let ok = Outer {
            steps: 4,
            tol: 1.0,
            gap: None,
            inner: Inner { share: 0.0 },
        };
        ok.validate("m").unwrap();
        let cases: [(Outer, &str); 5] = [
            (
                Outer {
                    steps: 11,
                    ..ok.clone()
                },
                "m.steps = 11 is out of range: allowed integer in [4, 10]",
            ),
            (
                Outer {
                    tol: 0.0,
                    ..ok.clone()
                },
                "m.tol = 0 is out of range: allowed (0, 1]",
            ),
            (
                Outer {
                    tol: f64::NAN,
                    ..ok.clone()
                },
                "m.tol = NaN",
            ),
            (
                Outer {
                    gap: Some(3.0),
                    ..ok.clone()
                },
                "m.gap = 3 is out of range: allowed (0, 2]",
            ),
            (
                Outer {
                    inner: Inner { share: -0.5 },
                    ..ok.clone()
                },
                "m.inner.share = -0.5 is out of range: allowed [0, 1]",
            ),
        ];
        for (bad, message) in cases {
            let e = bad.validate("m").unwrap_err().to_string();
            assert!(e.starts_with(message), "{e}");
        }
    }
}
