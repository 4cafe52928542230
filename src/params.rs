//! The parameter vocabulary: what a flag, a sweep axis, an optimizer variable or a verify target
//! sets by name, applied to a loaded design (or model) in memory and read back.
//!
//! Names: `mn`, `fn`, `l0_over_l`, `aspect_ratio`, `field_mt`, `frequency_hz`,
//! `direction_deg.K.PLANE` (segment K's magnetization at an angle in the plane xz, yz or xy, from
//! its first axis towards its second), a dotted design path (`geometry.thickness_mm`) or a dotted
//! model path (`surrogate.steps_per_cycle`, `full.element_size_over_l`, `regimes.floppy_blpc`).
//!
//! Order: the parameters that set one value of the design file (field_mt, frequency_hz,
//! directions, design paths) apply first, in the order given; then L/W, L0/L, Mn and Fn, each
//! once with its last value, in that order, so that each holds what the earlier ones set (L/W
//! keeps L̄, Mn is reached at the final L0, Fn at the final thickness and frequency).
use crate::design::{Design, Magnetization};
use crate::error::InputError;
use crate::io::design_file::with_number;
use std::fmt;

/// One settable parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Parameter {
    /// Magnetic number Mn (sets the field amplitude).
    Mn,
    /// Fluid number Fn (sets the viscosity).
    Fn,
    /// Magnetized fraction L0/L, keeping the profile's layout.
    L0OverL,
    /// Aspect ratio L/W at fixed film area.
    AspectRatio,
    /// Field amplitude [mT].
    FieldMt,
    /// Field frequency [Hz].
    FrequencyHz,
    /// Segment `segment`'s magnetization at an angle [deg] from body axis `from` towards `to`.
    Direction {
        segment: usize,
        from: usize,
        to: usize,
    },
    /// A dotted path of the design file.
    DesignPath(String),
    /// A dotted path of a model's settings, with its prefix (surrogate., full., regimes.,
    /// imperfection.).
    ModelPath(String),
}

/// The prefixes of model paths: each model's settings and the shared regime and imperfection
/// tables.
pub const MODEL_PREFIXES: [&str; 4] = ["surrogate.", "full.", "regimes.", "imperfection."];

/// Parameters known by name, besides `direction_deg.K.PLANE` and dotted paths.
pub const NAMED: [(&str, Parameter); 6] = [
    ("mn", Parameter::Mn),
    ("fn", Parameter::Fn),
    ("l0_over_l", Parameter::L0OverL),
    ("aspect_ratio", Parameter::AspectRatio),
    ("field_mt", Parameter::FieldMt),
    ("frequency_hz", Parameter::FrequencyHz),
];

const AXES: [char; 3] = ['x', 'y', 'z'];

impl Parameter {
    /// Parses a parameter name; `field` names where it was given in the error.
    pub fn parse(name: &str, field: &str) -> Result<Parameter, InputError> {
        if let Some((_, p)) = NAMED.iter().find(|(n, _)| *n == name) {
            return Ok(p.clone());
        }
        if name.starts_with("direction_deg.") {
            return parse_direction(name, field);
        }
        if name.contains('.') {
            return Ok(if MODEL_PREFIXES.iter().any(|p| name.starts_with(p)) {
                Parameter::ModelPath(name.to_string())
            } else {
                Parameter::DesignPath(name.to_string())
            });
        }
        Err(InputError::invalid(
            field,
            format!(
                "unknown parameter {name:?}: use one of {}, direction_deg.K.PLANE (segment K's \
                 direction at an angle in the plane xz, yz or xy, from its first axis) or a dotted \
                 design/model path",
                NAMED.map(|(n, _)| n).join(", ")
            ),
        ))
    }

    /// Whether it sets model settings rather than the design.
    pub fn is_model(&self) -> bool {
        matches!(self, Parameter::ModelPath(_))
    }

    /// The value of this parameter in `design`, where it has one.
    pub fn value(&self, design: &Design) -> Option<f64> {
        let nd = design.nondim();
        match self {
            Parameter::Mn => Some(nd.mn),
            Parameter::Fn => Some(nd.fn_),
            Parameter::L0OverL => Some(nd.l0_over_l),
            Parameter::AspectRatio => Some(nd.aspect_ratio),
            Parameter::FieldMt => Some(design.field.amplitude_mt),
            Parameter::FrequencyHz => Some(design.field.frequency_hz),
            Parameter::Direction { segment, from, to } => {
                let Magnetization::Segments { segments } = &design.magnetization else {
                    return None;
                };
                let d = segments.get(*segment)?.direction?;
                Some(d[*to].atan2(d[*from]).to_degrees())
            }
            Parameter::DesignPath(_) | Parameter::ModelPath(_) => None,
        }
    }

    /// Sets one value of the design file (the parameters of the first stage).
    fn set_file_value(&self, design: &mut Design, v: f64) -> Result<(), InputError> {
        match self {
            Parameter::FieldMt => design.field.amplitude_mt = v,
            Parameter::FrequencyHz => design.field.frequency_hz = v,
            Parameter::Direction { segment, from, to } => {
                let field = || format!("magnetization.segments.{segment}.direction");
                let Magnetization::Segments { segments } = &mut design.magnetization else {
                    return Err(InputError::invalid(
                        field(),
                        "a direction parameter needs a segmented magnetization profile",
                    ));
                };
                let n = segments.len();
                let seg = segments.get_mut(*segment).ok_or_else(|| {
                    InputError::range(field(), *segment as f64, format!("array index in [0, {n})"))
                })?;
                let mut d = [0.0; 3];
                d[*from] = v.to_radians().cos();
                d[*to] = v.to_radians().sin();
                seg.direction = Some(d);
            }
            Parameter::DesignPath(path) => *design = with_number(design, "", path, v)?,
            _ => unreachable!("not a parameter of the design file"),
        }
        Ok(())
    }
}

impl fmt::Display for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Parameter::Direction { segment, from, to } => {
                write!(f, "direction_deg.{segment}.{}{}", AXES[*from], AXES[*to])
            }
            Parameter::DesignPath(p) | Parameter::ModelPath(p) => f.write_str(p),
            named => {
                let (n, _) = NAMED
                    .iter()
                    .find(|(_, p)| p == named)
                    .expect("every other parameter is named");
                f.write_str(n)
            }
        }
    }
}

/// Segment K and the plane's axes of `direction_deg.K.PLANE`; `field` names it in the error.
fn parse_direction(name: &str, field: &str) -> Result<Parameter, InputError> {
    let bad = || {
        InputError::invalid(
            field,
            format!(
                "{name:?}: expected direction_deg.K.PLANE with K a segment index and PLANE one of xz, yz, xy"
            ),
        )
    };
    let mut parts = name.split('.').skip(1);
    let segment: usize = parts.next().and_then(|k| k.parse().ok()).ok_or_else(bad)?;
    let plane = parts.next().ok_or_else(bad)?;
    if parts.next().is_some() {
        return Err(bad());
    }
    let axis = |c: char| AXES.iter().position(|&a| a == c);
    let mut chars = plane.chars();
    let (Some(from), Some(to), None) = (
        chars.next().and_then(axis),
        chars.next().and_then(axis),
        chars.next(),
    ) else {
        return Err(bad());
    };
    if from == to {
        return Err(bad());
    }
    Ok(Parameter::Direction { segment, from, to })
}

/// Applies the design parameters of `point` to `design` in the order of the module doc, then
/// checks the design. Model parameters are skipped (see [`crate::model::Model::set`]).
pub fn apply(design: &mut Design, point: &[(Parameter, f64)]) -> Result<(), InputError> {
    let last = |p: Parameter| point.iter().rev().find(|(q, _)| *q == p).map(|&(_, v)| v);
    for (p, v) in point {
        if !matches!(
            p,
            Parameter::Mn | Parameter::Fn | Parameter::L0OverL | Parameter::AspectRatio
        ) && !p.is_model()
        {
            p.set_file_value(design, *v)?;
        }
    }
    if let Some(r) = last(Parameter::AspectRatio) {
        design.set_aspect_ratio(r)?;
    }
    if let Some(f) = last(Parameter::L0OverL) {
        design.set_l0_over_l(f)?;
    }
    if let Some(mn) = last(Parameter::Mn) {
        design.set_mn(mn)?;
    }
    if let Some(f) = last(Parameter::Fn) {
        design.set_fn(f)?;
    }
    design.validate()
}

/// "l0_over_l=0.55, aspect_ratio=1" for `point`, each value with `digits` decimals (all of
/// them with `None`).
pub fn describe(point: &[(Parameter, f64)], digits: Option<usize>) -> String {
    point
        .iter()
        .map(|(p, v)| match digits {
            Some(d) => format!("{p}={v:.d$}"),
            None => format!("{p}={v}"),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn carangiform() -> Design {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/carangiform.toml");
        crate::io::design_file::load_design(&path, &[]).unwrap()
    }

    /// Names parse to parameters and print back unchanged; malformed names are refused with the
    /// field named.
    #[test]
    fn names_round_trip() {
        for name in [
            "mn",
            "fn",
            "l0_over_l",
            "aspect_ratio",
            "field_mt",
            "frequency_hz",
            "direction_deg.1.zy",
            "geometry.thickness_mm",
            "surrogate.steps_per_cycle",
            "regimes.floppy_blpc",
        ] {
            assert_eq!(Parameter::parse(name, "f").unwrap().to_string(), name);
        }
        assert!(Parameter::parse("surrogate.x", "f").unwrap().is_model());
        assert!(!Parameter::parse("geometry.x", "f").unwrap().is_model());
        for bad in [
            "direction_deg.x.xz",
            "direction_deg.1.xx",
            "direction_deg.1.xq",
            "direction_deg.1",
            "thickness",
        ] {
            let e = Parameter::parse(bad, "--vary").unwrap_err().to_string();
            assert!(e.starts_with("--vary"), "{bad}: {e}");
        }
    }

    /// A direction parameter sets the unit vector at the angle from the plane's first axis towards
    /// its second and reads it back.
    #[test]
    fn direction_sets_and_reads_back() {
        let mut d = carangiform();
        let p = Parameter::parse("direction_deg.1.zy", "f").unwrap();
        apply(&mut d, &[(p.clone(), 90.0)]).unwrap();
        let Magnetization::Segments { segments } = &d.magnetization else {
            panic!("segments")
        };
        let v = segments[1].direction.unwrap();
        assert!(
            v[0] == 0.0 && (v[1] - 1.0).abs() < 1e-15 && v[2].abs() < 1e-15,
            "{v:?}"
        );
        assert!((p.value(&d).unwrap() - 90.0).abs() < 1e-12);
        let out_of_range = Parameter::parse("direction_deg.7.xz", "f").unwrap();
        assert!(apply(&mut d, &[(out_of_range, 0.0)]).is_err());
    }

    /// A design's own values read back: the carangiform's L0/L, field and head direction (along
    /// x: 0° in the xz plane, 90° measured from z in the zx plane); paths have no value.
    #[test]
    fn design_values() {
        let d = carangiform();
        let v = |n: &str| Parameter::parse(n, "f").unwrap().value(&d);
        assert!((v("l0_over_l").unwrap() - 0.55).abs() < 1e-12);
        assert_eq!(v("field_mt"), Some(20.0));
        assert!(v("direction_deg.1.xz").unwrap().abs() < 1e-12);
        assert!((v("direction_deg.1.zx").unwrap() - 90.0).abs() < 1e-12);
        assert_eq!(v("direction_deg.0.xz"), None);
        assert_eq!(v("geometry.thickness_mm"), None);
    }

    /// Applied in memory, a point gives exactly the design that the same values as `--set`
    /// overrides of the file give, whatever the order they are listed in: Mn is reached after
    /// the thickness and L0/L are set, Fn after the frequency.
    #[test]
    fn in_memory_equals_file_overrides() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/carangiform.toml");
        let by_file = {
            let mut d = crate::io::design_file::load_design(
                &path,
                &[
                    "geometry.thickness_mm=0.21".into(),
                    "field.frequency_hz=7.5".into(),
                    "magnetization.segments.1.direction=[0.5, 0, 0.8660254037844386]".into(),
                ],
            )
            .unwrap();
            d.set_aspect_ratio(2.0).unwrap();
            d.set_l0_over_l(0.4).unwrap();
            d.set_mn(150.0).unwrap();
            d.set_fn(12.0).unwrap();
            d
        };
        let p = |n: &str| Parameter::parse(n, "f").unwrap();
        let mut d = carangiform();
        apply(
            &mut d,
            &[
                (p("fn"), 12.0),
                (p("mn"), 150.0),
                (p("geometry.thickness_mm"), 0.21),
                (p("l0_over_l"), 0.4),
                (p("aspect_ratio"), 2.0),
                (p("frequency_hz"), 7.5),
                (p("direction_deg.1.xz"), 60.0),
            ],
        )
        .unwrap();
        let Magnetization::Segments { segments } = &d.magnetization else {
            panic!("segments")
        };
        let dir = segments[1].direction.unwrap();
        assert!((dir[0] - 0.5).abs() < 1e-15 && (dir[2] - 0.8660254037844386).abs() < 1e-15);
        if let Magnetization::Segments { segments } = &mut d.magnetization {
            segments[1].direction = Some([0.5, 0.0, 0.8660254037844386]);
        }
        assert_eq!(d, by_file);
    }
}
