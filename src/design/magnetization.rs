//! Remanent magnetization profiles along the body, in the body (material) frame.
use super::{Outline, direction, unit_vector};
use crate::error::{InputError, check_range};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// How the remanent magnetization M̃ varies along the body.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "profile", rename_all = "snake_case", deny_unknown_fields)]
pub enum Magnetization {
    /// Piecewise-uniform segments, listed from the rear (x = 0) to the front (x = L).
    Segments { segments: Vec<Segment> },
    /// Direction rotating along the magnetized part of the body.
    Harmonic(Harmonic),
}

/// One piece of a piecewise-uniform profile.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// Length as a fraction of L in [0, 1]; the lengths add up to 1. A zero-length passive
    /// segment marks where `--l0-over-l` grows the passive part.
    pub length: f64,
    /// Direction in the body frame (normalised on use); absent for a passive segment.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
    /// Magnitude [kA/m]; default the material's remanent magnetization. 0 = passive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub magnitude_ka_per_m: Option<f64>,
    /// Parts of a finger-shaped film that carry it (default: all).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parts: Option<Vec<Part>>,
}

/// Parts of a finger-shaped film (the only outline with more than one part).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    /// The whole film of a single-part outline, or the uncut base of a finger film.
    Base,
    OuterFlaps,
    CentralFlap,
}

/// M̃(s) = M (cos(2π k ŝ + φ) a + sin(2π k ŝ + φ) b) on the magnetized part, ŝ its local
/// coordinate in [0, 1].
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    /// Direction at ŝ = 0 with φ = 0 (body frame).
    pub from: [f64; 3],
    /// Direction a quarter turn later (body frame, orthogonalised against `from`).
    pub to: [f64; 3],
    /// Number of turns k over the magnetized part.
    pub turns: f64,
    /// Phase φ [deg].
    #[serde(default)]
    pub phase_deg: f64,
    /// Start of the magnetized part as a fraction of L (default 0).
    #[serde(default)]
    pub start: f64,
    /// Length of the magnetized part as a fraction of L (default 1).
    #[serde(default = "one")]
    pub length: f64,
    /// Magnitude [kA/m]; default the material's remanent magnetization.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub magnitude_ka_per_m: Option<f64>,
}

fn one() -> f64 {
    1.0
}

impl Segment {
    fn is_magnetized(&self) -> bool {
        self.direction.is_some() && self.magnitude_ka_per_m != Some(0.0)
    }
}

impl Magnetization {
    /// Checks lengths, directions and magnitudes.
    pub fn validate(&self, outline: Outline) -> Result<(), InputError> {
        match self {
            Magnetization::Segments { segments } => {
                if segments.is_empty() {
                    return Err(InputError::Missing {
                        field: "magnetization.segments".into(),
                        context: " (at least one segment)".into(),
                    });
                }
                let mut total = 0.0;
                for (i, s) in segments.iter().enumerate() {
                    let f = |name: &str| format!("magnetization.segments[{i}].{name}");
                    check_range(&f("length"), s.length, 0.0, 1.0, true)?;
                    total += s.length;
                    if let Some(d) = s.direction {
                        direction(d, &f("direction"))?;
                    }
                    if let Some(m) = s.magnitude_ka_per_m {
                        check_range(&f("magnitude_ka_per_m"), m, 0.0, 1e4, true)?;
                    }
                    if let Some(parts) = &s.parts
                        && outline != Outline::Finger
                        && parts.iter().any(|p| *p != Part::Base)
                    {
                        return Err(InputError::invalid(
                            f("parts"),
                            "flaps exist only for outline = \"finger\"; allowed [\"base\"]",
                        ));
                    }
                }
                if (total - 1.0).abs() > 1e-9 {
                    return Err(InputError::range(
                        "magnetization.segments[*].length (sum)",
                        total,
                        "must add up to 1 (fractions of L)",
                    ));
                }
            }
            Magnetization::Harmonic(h) => {
                let a = direction(h.from, "magnetization.from")?;
                let b = direction(h.to, "magnetization.to")?;
                if (b - a * a.dot(&b)).norm() < 1e-6 {
                    return Err(InputError::invalid(
                        "magnetization.to",
                        "must not be parallel to magnetization.from",
                    ));
                }
                check_range("magnetization.turns", h.turns, -100.0, 100.0, true)?;
                check_range("magnetization.phase_deg", h.phase_deg, -360.0, 360.0, true)?;
                check_range("magnetization.start", h.start, 0.0, 1.0, true)?;
                check_range("magnetization.length", h.length, 0.0, 1.0 - h.start, false)?;
                if let Some(m) = h.magnitude_ka_per_m {
                    check_range("magnetization.magnitude_ka_per_m", m, 0.0, 1e4, true)?;
                }
            }
        }
        Ok(())
    }

    /// Magnetized length L0 as a fraction of L (segments counted along x whatever their parts).
    pub fn magnetized_fraction(&self) -> f64 {
        match self {
            Magnetization::Segments { segments } => segments
                .iter()
                .filter(|s| s.is_magnetized())
                .map(|s| s.length)
                .sum(),
            Magnetization::Harmonic(h) => {
                if h.magnitude_ka_per_m == Some(0.0) {
                    0.0
                } else {
                    h.length
                }
            }
        }
    }

    /// Length-weighted mean magnitude over the magnetized part [A/m] (the M of Mn).
    pub fn mean_magnitude(&self, remanent: f64) -> f64 {
        let mag = |m: Option<f64>| m.map(|v| v * 1e3).unwrap_or(remanent);
        match self {
            Magnetization::Segments { segments } => {
                let (sum, len) = segments
                    .iter()
                    .filter(|s| s.is_magnetized())
                    .fold((0.0, 0.0), |(a, l), s| {
                        (a + mag(s.magnitude_ka_per_m) * s.length, l + s.length)
                    });
                if len > 0.0 { sum / len } else { 0.0 }
            }
            Magnetization::Harmonic(h) => mag(h.magnitude_ka_per_m),
        }
    }

    /// Rescales the magnetized part to `fraction` of L keeping the layout: magnetized segments
    /// grow by one common factor and passive ones shrink by another, in place and in order.
    pub fn set_magnetized_fraction(&mut self, fraction: f64) -> Result<(), InputError> {
        check_range("--l0-over-l", fraction, 0.0, 1.0, true)?;
        let current = self.magnetized_fraction();
        match self {
            Magnetization::Segments { segments } => {
                // Scale each group (magnetized, passive) to its new total; a group of zero
                // length shares its new total equally.
                for (magnetized, target, now) in [
                    (true, fraction, current),
                    (false, 1.0 - fraction, 1.0 - current),
                ] {
                    let count = segments
                        .iter()
                        .filter(|s| s.is_magnetized() == magnetized)
                        .count();
                    if count == 0 {
                        if target > 0.0 {
                            let what = if magnetized { "magnetized" } else { "passive" };
                            return Err(InputError::invalid(
                                "--l0-over-l",
                                format!(
                                    "the profile has no {what} segment to grow; add one (it may have length 0)"
                                ),
                            ));
                        }
                        continue;
                    }
                    for s in segments
                        .iter_mut()
                        .filter(|s| s.is_magnetized() == magnetized)
                    {
                        // Rounding of the rescaling may overshoot [0, 1] by an ulp.
                        s.length = if now > 0.0 {
                            s.length * target / now
                        } else {
                            target / count as f64
                        }
                        .clamp(0.0, 1.0);
                    }
                }
            }
            Magnetization::Harmonic(h) => {
                if fraction <= 0.0 {
                    h.magnitude_ka_per_m = Some(0.0);
                } else {
                    h.length = fraction;
                    h.start = h.start.min(1.0 - fraction);
                }
            }
        }
        Ok(())
    }

    /// Magnetization vector [A/m] in the body frame at x/L = `s` on `part`.
    pub fn at(&self, s: f64, part: Part, remanent: f64) -> Vector3<f64> {
        let mag = |m: Option<f64>| m.map(|v| v * 1e3).unwrap_or(remanent);
        match self {
            Magnetization::Segments { segments } => {
                let mut start = 0.0;
                for (i, seg) in segments.iter().enumerate() {
                    let end = start + seg.length;
                    if s < end || i + 1 == segments.len() {
                        let carried = seg.parts.as_ref().is_none_or(|p| p.contains(&part));
                        return match seg.direction {
                            Some(d) if carried => {
                                unit_vector(d).unwrap_or_default() * mag(seg.magnitude_ka_per_m)
                            }
                            _ => Vector3::zeros(),
                        };
                    }
                    start = end;
                }
                Vector3::zeros()
            }
            Magnetization::Harmonic(h) => {
                if s < h.start || s > h.start + h.length {
                    return Vector3::zeros();
                }
                let a = unit_vector(h.from).unwrap_or_default();
                let b = unit_vector(h.to).unwrap_or_default();
                let b = (b - a * a.dot(&b)).normalize();
                let local = (s - h.start) / h.length;
                let angle = 2.0 * std::f64::consts::PI * h.turns * local + h.phase_deg.to_radians();
                (a * angle.cos() + b * angle.sin()) * mag(h.magnitude_ka_per_m)
            }
        }
    }
}
