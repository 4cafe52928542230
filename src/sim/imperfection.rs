//! The imperfection of a fabricated film, applied by both models to every swimming run: each
//! magnetized segment's direction (and a harmonic profile's frame) is tilted by a small angle
//! about a seeded random axis normal to it (models/imperfection.toml). A design whose symmetric
//! state is an exact but unstable equilibrium (a straight twirling ribbon, a mirror-symmetric
//! wave) then leaves it as a real film does, instead of staying on it forever; once the tilt is
//! small, results do not depend on its size (tests/imperfection.rs).
use crate::design::{Design, Magnetization, unit_vector};
use crate::settings::validated_settings;
use nalgebra::{Rotation3, Unit, Vector3};
use serde::{Deserialize, Serialize};

validated_settings! {
    /// Size and seed of the imperfection (models/imperfection.toml, overridden with
    /// `--set imperfection.<key>=value`).
    #[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    pub struct Imperfection {
        /// Tilt of each magnetization direction [deg]; 0 = the perfect design.
        pub magnetization_tilt_deg: f64 => within(0.0, 5.0),
        /// Seed of the tilt axes.
        pub seed: usize => count(0, u32::MAX as usize),
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): the `k`-th number of the stream of `seed`, in [0, 1).
fn uniform(seed: u64, k: u64) -> f64 {
    let mut z = seed
        .wrapping_mul(0xD1B5_4A32_D192_ED03)
        .wrapping_add(k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

impl Imperfection {
    /// The perfect design (no tilt).
    pub fn none() -> Self {
        Imperfection {
            magnetization_tilt_deg: 0.0,
            seed: 0,
        }
    }

    /// The rotation of the `k`-th magnetized direction `m` (unit): by the tilt about an axis
    /// normal to `m` at a seeded random azimuth.
    fn tilt(&self, k: usize, m: &Vector3<f64>) -> Rotation3<f64> {
        let least = m.iamin();
        let e1 = m.cross(&Vector3::ith(least, 1.0)).normalize();
        let e2 = m.cross(&e1);
        let psi = std::f64::consts::TAU * uniform(self.seed as u64, k as u64);
        let axis = Unit::new_normalize(e1 * psi.cos() + e2 * psi.sin());
        Rotation3::from_axis_angle(&axis, self.magnetization_tilt_deg.to_radians())
    }

    /// `design` as fabricated: its magnetization directions tilted (a copy; the design itself
    /// is unchanged).
    pub fn apply(&self, design: &Design) -> Design {
        let mut d = design.clone();
        if self.magnetization_tilt_deg == 0.0 {
            return d;
        }
        let turn = |k: usize, v: [f64; 3]| unit_vector(v).map(|m| self.tilt(k, &m) * m);
        match &mut d.magnetization {
            Magnetization::Segments { segments } => {
                for (k, s) in segments.iter_mut().enumerate() {
                    if let Some(m) = s.direction.and_then(|v| turn(k, v)) {
                        s.direction = Some(m.into());
                    }
                }
            }
            Magnetization::Harmonic(h) => {
                if let Some(from) = unit_vector(h.from) {
                    let r = self.tilt(0, &from);
                    h.from = (r * from).into();
                    h.to = (r * Vector3::from(h.to)).into();
                }
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each direction turns by exactly the tilt, and the seed fixes the axes (same seed, same
    /// design; another seed, another azimuth).
    #[test]
    fn tilts_by_the_angle_about_seeded_axes() {
        let imp = Imperfection {
            magnetization_tilt_deg: 2.0,
            seed: 7,
        };
        for (k, m) in [[1.0, 0.0, 0.0], [0.0, 0.6, 0.8], [0.3, -0.4, 0.5]]
            .into_iter()
            .enumerate()
        {
            let m = Vector3::from(m).normalize();
            let t = imp.tilt(k, &m) * m;
            assert!((t.norm() - 1.0).abs() < 1e-14);
            assert!((m.angle(&t).to_degrees() - 2.0).abs() < 1e-9, "{k}");
            let again = imp.tilt(k, &m) * m;
            assert_eq!(t, again);
            let other = Imperfection { seed: 8, ..imp }.tilt(k, &m) * m;
            assert!((other - t).norm() > 1e-6);
        }
    }
}
