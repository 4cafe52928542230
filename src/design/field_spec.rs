//! The driving field protocol: a uniform, time-varying field B(t).
use super::{direction, unit_vector};
use crate::error::{InputError, check_range};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Kinds of drive.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FieldKind {
    /// B = B0 (cos ωt u + σ sin ωt v), rotating about `axis` with sense σ.
    Rotating,
    /// B = B0 (cos(α sin ωt) a + sin(α sin ωt) p): swinging about `axis` towards `swing_direction`
    /// with half-angle α.
    DirectedOscillation,
    /// B = B0 sin(ωt) a: oscillating along `axis`.
    Oscillating,
}

/// Field protocol as written in a design file ([field] table).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FieldSpec {
    pub kind: FieldKind,
    /// Amplitude B0 [mT].
    pub amplitude_mt: f64,
    /// Frequency f [Hz].
    pub frequency_hz: f64,
    /// Rotation axis (rotating), mean direction (directed_oscillation) or direction (oscillating).
    pub axis: [f64; 3],
    /// Rotating: +1 right-handed about `axis`, -1 left-handed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sense: Option<i32>,
    /// Rotating: direction of B at t = 0 (default: a fixed perpendicular to the axis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_direction: Option<[f64; 3]>,
    /// Directed oscillation: the direction the field swings towards.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub swing_direction: Option<[f64; 3]>,
    /// Directed oscillation: half-angle α of the swing [deg], in (0, 180].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_angle_deg: Option<f64>,
    /// Constant bias field added to the drive [mT].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias_mt: Option<[f64; 3]>,
    /// Phase of the drive [deg] in [−360, 360]: B(t) is the protocol's value at ωt + phase
    /// (180 delays an oscillation by half a period; the symmetry tests use it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase_deg: Option<f64>,
}

/// A unit vector perpendicular to `a` (the component of `hint` or of the least aligned basis
/// vector orthogonal to `a`).
fn perpendicular(a: &Vector3<f64>, hint: Option<Vector3<f64>>) -> Vector3<f64> {
    let pick = hint.and_then(|h| unit_vector(h.into())).unwrap_or_else(|| {
        let mut e = Vector3::zeros();
        e[a.iamin()] = 1.0;
        e
    });
    (pick - a * a.dot(&pick)).normalize()
}

impl FieldSpec {
    /// Checks the fields that the kind needs and their ranges.
    pub fn validate(&self) -> Result<(), InputError> {
        check_range("field.amplitude_mt", self.amplitude_mt, 0.0, 1e4, true)?;
        check_range("field.frequency_hz", self.frequency_hz, 1e-6, 1e6, true)?;
        let a = direction(self.axis, "field.axis")?;
        if let Some(p) = self.phase_deg {
            check_range("field.phase_deg", p, -360.0, 360.0, true)?;
        }
        if let Some(b) = self.bias_mt {
            for (k, c) in b.iter().enumerate() {
                check_range(&format!("field.bias_mt[{k}]"), *c, -1e4, 1e4, true)?;
            }
        }
        match self.kind {
            FieldKind::Rotating => {
                match self.sense {
                    Some(1) | Some(-1) => {}
                    Some(s) => return Err(InputError::range("field.sense", s as f64, "+1 or -1")),
                    None => {
                        return Err(InputError::Missing {
                            field: "field.sense".into(),
                            context: " for kind = \"rotating\" (+1 or -1)".into(),
                        });
                    }
                }
                if let Some(s) = self.start_direction {
                    let s = direction(s, "field.start_direction")?;
                    if (s - a * a.dot(&s)).norm() < 1e-6 {
                        return Err(InputError::invalid(
                            "field.start_direction",
                            "must not be parallel to field.axis",
                        ));
                    }
                }
            }
            FieldKind::DirectedOscillation => {
                let p = self.swing_direction.ok_or_else(|| InputError::Missing {
                    field: "field.swing_direction".into(),
                    context: " for kind = \"directed_oscillation\"".into(),
                })?;
                let p = direction(p, "field.swing_direction")?;
                if (p - a * a.dot(&p)).norm() < 1e-6 {
                    return Err(InputError::invalid(
                        "field.swing_direction",
                        "must not be parallel to field.axis",
                    ));
                }
                let h = self.half_angle_deg.ok_or_else(|| InputError::Missing {
                    field: "field.half_angle_deg".into(),
                    context: " for kind = \"directed_oscillation\" (0, 180]".into(),
                })?;
                check_range("field.half_angle_deg", h, 0.0, 180.0, false)?;
            }
            FieldKind::Oscillating => {}
        }
        Ok(())
    }

    /// The same protocol reversed: the opposite rotation sense for a rotating field; the
    /// opposite mean direction for a directed oscillation (the swimmer must turn round and swim
    /// the other way); the opposite axis for an oscillation (a half-period shift, which a
    /// swimmer under a purely oscillating field cannot tell from the original).
    pub fn reversed(&self) -> FieldSpec {
        let mut r = self.clone();
        match self.kind {
            FieldKind::Rotating => r.sense = self.sense.map(|s| -s),
            FieldKind::DirectedOscillation => {
                r.axis = [-self.axis[0], -self.axis[1], -self.axis[2]]
            }
            FieldKind::Oscillating => r.axis = [-self.axis[0], -self.axis[1], -self.axis[2]],
        }
        r
    }

    /// B(t) [T]. Call [`FieldSpec::validate`] first.
    pub fn value(&self, t: f64) -> Vector3<f64> {
        let b0 = self.amplitude_mt * 1e-3;
        let wt = 2.0 * std::f64::consts::PI * self.frequency_hz * t
            + self.phase_deg.unwrap_or(0.0).to_radians();
        let a = unit_vector(self.axis).unwrap_or_default();
        let drive = match self.kind {
            FieldKind::Rotating => {
                let u = perpendicular(&a, self.start_direction.map(Vector3::from));
                let v = a.cross(&u);
                let sense = self.sense.unwrap_or(1) as f64;
                (u * wt.cos() + v * (sense * wt.sin())) * b0
            }
            FieldKind::DirectedOscillation => {
                let p = perpendicular(&a, self.swing_direction.map(Vector3::from));
                let angle = self.half_angle_deg.unwrap_or(0.0).to_radians() * wt.sin();
                (a * angle.cos() + p * angle.sin()) * b0
            }
            FieldKind::Oscillating => a * (b0 * wt.sin()),
        };
        drive + Vector3::from(self.bias_mt.unwrap_or([0.0; 3])) * 1e-3
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rotating(sense: i32) -> FieldSpec {
        FieldSpec {
            kind: FieldKind::Rotating,
            amplitude_mt: 10.0,
            frequency_hz: 5.0,
            axis: [1.0, 0.0, 0.0],
            sense: Some(sense),
            start_direction: None,
            swing_direction: None,
            half_angle_deg: None,
            bias_mt: None,
            phase_deg: None,
        }
    }

    #[test]
    fn rotating_field_turns_right_handed_about_x() {
        let f = rotating(1);
        let b0 = f.value(0.0);
        let b1 = f.value(0.05); // a quarter period
        assert!((b0 - Vector3::new(0.0, 0.01, 0.0)).norm() < 1e-15);
        assert!((b1 - Vector3::new(0.0, 0.0, 0.01)).norm() < 1e-15);
        assert!(b0.cross(&b1).x > 0.0);
        let r = f.reversed();
        assert!(r.value(0.05).z < 0.0);
    }

    /// A phase of 180° is the protocol half a period later, for every kind.
    #[test]
    fn half_turn_phase_is_a_half_period_delay() {
        for kind in [
            FieldKind::Rotating,
            FieldKind::DirectedOscillation,
            FieldKind::Oscillating,
        ] {
            let f = FieldSpec {
                kind,
                swing_direction: Some([0.0, 0.0, 1.0]),
                half_angle_deg: Some(45.0),
                ..rotating(1)
            };
            let delayed = FieldSpec {
                phase_deg: Some(180.0),
                ..f.clone()
            };
            for t in [0.0, 0.013, 0.07] {
                assert!((delayed.value(t) - f.value(t + 0.1)).norm() < 1e-15);
            }
        }
    }

    #[test]
    fn directed_oscillation_swings_through_half_angle() {
        let f = FieldSpec {
            kind: FieldKind::DirectedOscillation,
            swing_direction: Some([0.0, 0.0, 1.0]),
            half_angle_deg: Some(60.0),
            sense: None,
            ..rotating(1)
        };
        let b = f.value(0.05);
        assert!((b.z.atan2(b.x).to_degrees() - 60.0).abs() < 1e-12);
        assert!((b.norm() - 0.01).abs() < 1e-15);
        // Reversed, it swings about −x.
        let r = f.reversed().value(0.05);
        assert!((r.z.atan2(-r.x).to_degrees() - 60.0).abs() < 1e-12, "{r}");
    }

    #[test]
    fn missing_kind_specific_field_is_named() {
        let f = FieldSpec {
            kind: FieldKind::DirectedOscillation,
            ..rotating(1)
        };
        let e = f.validate().unwrap_err().to_string();
        assert!(e.contains("field.swing_direction"), "{e}");
    }
}
