//! The swimmer design: geometry, material, fluid, magnetization profile and field protocol.
//!
//! A [`Design`] holds physics only, in the units of the design file (mm, kPa, kA/m, mT, Pa·s, Hz);
//! accessors return SI. Numerical settings belong to the models, not here. Body frame: x along the
//! body (from its rear end x = 0 to its front x = L), y across the width, z normal to the film.
mod field_spec;
mod magnetization;
mod nondim;

pub use field_spec::{FieldKind, FieldSpec};
pub use magnetization::{Harmonic, Magnetization, Part, Segment};
pub use nondim::NonDim;

use crate::error::{InputError, check_range};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// `v` over its length, the length computed without overflow or underflow (for components
/// whose squares would overflow or underflow, scaled by the largest first); `None` for a zero or
/// non-finite vector.
pub fn unit_vector(v: [f64; 3]) -> Option<Vector3<f64>> {
    let v = Vector3::from(v);
    let largest = v.amax();
    if !(largest.is_finite() && largest > 0.0) {
        return None;
    }
    let n = v.norm();
    Some(if n.is_finite() && n > 1e-150 {
        v / n
    } else {
        (v / largest).normalize()
    })
}

/// [`unit_vector`] of a vector read from field `field`, or an error naming it.
pub fn direction(v: [f64; 3], field: &str) -> Result<Vector3<f64>, InputError> {
    unit_vector(v).ok_or_else(|| InputError::invalid(field, "must be a finite, non-zero 3-vector"))
}

/// A complete swimmer description, as read from a design file.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Design {
    /// Short name, e.g. "carangiform-like".
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Swimming mode as the paper names it (informational).
    #[serde(default)]
    pub mode: String,
    pub geometry: Geometry,
    pub material: Material,
    pub fluid: Fluid,
    pub magnetization: Magnetization,
    pub field: FieldSpec,
    /// Search space of `magswim optimize` (optional; flags override it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimize: Option<SearchSpace>,
}

/// What `magswim optimize` may vary, within which bounds, and the strongest field the coils
/// give.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SearchSpace {
    #[serde(default)]
    pub vary: Vec<Bound>,
    /// Largest field amplitude the coils give [mT].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coil_max_mt: Option<f64>,
}

impl SearchSpace {
    /// Checks the coil limit and every bound: a known parameter, finite, lower < upper.
    pub fn validate(&self) -> Result<(), InputError> {
        if let Some(c) = self.coil_max_mt {
            check_range("optimize.coil_max_mt", c, 0.0, 1e4, false)?;
        }
        for (k, b) in self.vary.iter().enumerate() {
            b.check(&format!("optimize.vary[{k}]"))?;
        }
        Ok(())
    }
}

impl Bound {
    /// Its parameter, once the name is known and the bounds finite with lower < upper; errors
    /// name `field`.
    pub fn check(&self, field: &str) -> Result<crate::params::Parameter, InputError> {
        let parameter = crate::params::Parameter::parse(&self.name, field)?;
        if !(self.lower.is_finite() && self.upper.is_finite() && self.lower < self.upper) {
            return Err(InputError::invalid(
                field,
                format!(
                    "bounds {}:{} must be finite with lower < upper",
                    self.lower, self.upper
                ),
            ));
        }
        Ok(parameter)
    }
}

/// One decision variable: a parameter name (as for `--vary` and sweep axes) and its bounds.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Bound {
    pub name: String,
    pub lower: f64,
    pub upper: f64,
}

/// Film outline and dimensions.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    pub outline: Outline,
    /// Length L along the body [mm].
    pub length_mm: f64,
    /// Width W [mm].
    pub width_mm: f64,
    /// Film thickness h [mm].
    pub thickness_mm: f64,
    /// Flap layout, required for `outline = "finger"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finger: Option<FingerSpec>,
}

/// Shapes a film can be cut in.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Outline {
    Rectangle,
    /// Ellipse with axes L and W (width varies along the body).
    Ellipse,
    /// A rectangle whose rear part is cut into three parallel flaps.
    Finger,
}

/// Finger-shaped outline: an uncut base at the front and three flaps behind it.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FingerSpec {
    /// Length of the uncut base as a fraction of L, in (0, 1).
    pub base_length: f64,
    /// Width of each of the two cuts between flaps as a fraction of W, in [0, 0.3).
    pub gap: f64,
}

impl FingerSpec {
    /// Width of one flap as a fraction of W.
    pub fn flap_width(&self) -> f64 {
        (1.0 - 2.0 * self.gap) / 3.0
    }
    /// Lateral (y) offsets of the three flap centrelines as fractions of W.
    pub fn flap_offsets(&self) -> [f64; 3] {
        let pitch = self.flap_width() + self.gap;
        [-pitch, 0.0, pitch]
    }
}

/// Elastomer composite, usually merged from a preset in models/materials.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name of the preset this was merged from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Young's modulus E [kPa].
    pub youngs_modulus_kpa: f64,
    /// Poisson's ratio ν (nearly incompressible: ≈ 0.5).
    pub poisson_ratio: f64,
    /// Remanent magnetization of fully magnetized composite [kA/m].
    pub remanent_magnetization_ka_per_m: f64,
    /// Where the numbers come from.
    #[serde(default)]
    pub source: String,
    /// Parts of the outline cast of another elastomer (the finger's central flap of pure
    /// Ecoflex), each with its own Young's modulus; the rest is the composite above.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub parts: Vec<PartMaterial>,
}

/// A part of the outline cast of another elastomer ([[material.parts]]).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PartMaterial {
    pub part: Part,
    /// Young's modulus E of that part [kPa] (same Poisson's ratio).
    pub youngs_modulus_kpa: f64,
    /// Where the number comes from.
    #[serde(default)]
    pub source: String,
}

/// Surrounding Newtonian fluid, usually merged from a preset in models/fluids.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Dynamic viscosity μ [Pa·s].
    pub viscosity_pa_s: f64,
    #[serde(default)]
    pub source: String,
}

impl Design {
    /// Length L [m].
    pub fn length(&self) -> f64 {
        self.geometry.length_mm * 1e-3
    }
    /// Width W [m].
    pub fn width(&self) -> f64 {
        self.geometry.width_mm * 1e-3
    }
    /// Thickness h [m].
    pub fn thickness(&self) -> f64 {
        self.geometry.thickness_mm * 1e-3
    }
    /// Young's modulus E [Pa].
    pub fn youngs_modulus(&self) -> f64 {
        self.material.youngs_modulus_kpa * 1e3
    }
    /// Shear modulus G = E / (2 (1 + ν)) [Pa].
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus() / (2.0 * (1.0 + self.material.poisson_ratio))
    }
    /// Young's modulus of `part` over that of the composite (1 unless [[material.parts]]
    /// lists it).
    pub fn stiffness_of(&self, part: Part) -> f64 {
        self.material
            .parts
            .iter()
            .find(|p| p.part == part)
            .map_or(1.0, |p| {
                p.youngs_modulus_kpa / self.material.youngs_modulus_kpa
            })
    }
    /// Viscosity μ [Pa·s].
    pub fn viscosity(&self) -> f64 {
        self.fluid.viscosity_pa_s
    }
    /// Field frequency f [Hz].
    pub fn frequency(&self) -> f64 {
        self.field.frequency_hz
    }
    /// Field period T [s].
    pub fn period(&self) -> f64 {
        1.0 / self.field.frequency_hz
    }
    /// Remanent magnetization of fully magnetized material [A/m].
    pub fn remanent_magnetization(&self) -> f64 {
        self.material.remanent_magnetization_ka_per_m * 1e3
    }

    /// Checks every field against its allowed range; the error names the field.
    pub fn validate(&self) -> Result<(), InputError> {
        let g = &self.geometry;
        check_range("geometry.length_mm", g.length_mm, 1e-3, 1e3, true)?;
        check_range("geometry.width_mm", g.width_mm, 1e-3, 1e3, true)?;
        check_range(
            "geometry.thickness_mm",
            g.thickness_mm,
            1e-4,
            g.width_mm.min(g.length_mm),
            true,
        )?;
        match (g.outline, &g.finger) {
            (Outline::Finger, None) => {
                return Err(InputError::Missing {
                    field: "geometry.finger".into(),
                    context: " for outline = \"finger\" (base_length in (0,1), gap in [0,0.3))"
                        .into(),
                });
            }
            (Outline::Finger, Some(f)) => {
                check_range(
                    "geometry.finger.base_length",
                    f.base_length,
                    0.0,
                    1.0,
                    false,
                )?;
                if f.base_length >= 1.0 {
                    return Err(InputError::range(
                        "geometry.finger.base_length",
                        f.base_length,
                        "(0, 1)",
                    ));
                }
                check_range("geometry.finger.gap", f.gap, 0.0, 0.3, true)?;
                if f.gap >= 0.3 {
                    return Err(InputError::range("geometry.finger.gap", f.gap, "[0, 0.3)"));
                }
            }
            (_, Some(_)) => {
                return Err(InputError::invalid(
                    "geometry.finger",
                    "only allowed with outline = \"finger\"",
                ));
            }
            _ => {}
        }
        let m = &self.material;
        check_range(
            "material.youngs_modulus_kpa",
            m.youngs_modulus_kpa,
            1e-3,
            1e9,
            true,
        )?;
        check_range("material.poisson_ratio", m.poisson_ratio, -1.0, 0.5, false)?;
        for (k, p) in m.parts.iter().enumerate() {
            let field = format!("material.parts[{k}]");
            check_range(
                &format!("{field}.youngs_modulus_kpa"),
                p.youngs_modulus_kpa,
                1e-3,
                1e9,
                true,
            )?;
            if p.part != Part::Base && self.geometry.outline != Outline::Finger {
                return Err(InputError::invalid(
                    &format!("{field}.part"),
                    "only the finger outline has parts other than base",
                ));
            }
            if m.parts[..k].iter().any(|q| q.part == p.part) {
                return Err(InputError::invalid(
                    &format!("{field}.part"),
                    "listed twice",
                ));
            }
        }
        check_range(
            "material.remanent_magnetization_ka_per_m",
            m.remanent_magnetization_ka_per_m,
            0.0,
            1e4,
            true,
        )?;
        check_range(
            "fluid.viscosity_pa_s",
            self.fluid.viscosity_pa_s,
            1e-6,
            1e6,
            true,
        )?;
        self.magnetization.validate(g.outline)?;
        self.field.validate()?;
        if let Some(space) = &self.optimize {
            space.validate()?;
        }
        let nd = self.nondim();
        for (name, v) in [("Mn", nd.mn), ("Fn", nd.fn_)] {
            if !v.is_finite() {
                return Err(InputError::invalid(
                    "design",
                    format!("{name} = {v} is not finite for these inputs"),
                ));
            }
        }
        Ok(())
    }
}
