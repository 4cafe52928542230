//! # Self-contact as a force: a log barrier between non-adjacent parts of the film
//!
//! The incremental-potential-contact barrier (Li et al. 2020, "Incremental Potential Contact",
//! ACM Trans. Graph. 39(4) 49), offset by the film's thickness as for codimensional shells (Li,
//! Kaufman & Jiang 2021, "Codimensional Incremental Potential Contact"): for two mid-surface
//! points at distance d with gap g = d − ξ,
//!
//!   b(d) = −κ (s − 1)² ln s,  s = g/d̂ < 1;  b = 0 for g ≥ d̂,
//!
//! C² at g = d̂, positive and convex in d below it, and infinite at g = 0, so the two points
//! never come closer than the offset ξ. The points are the mesh nodes (full model) or the rod's
//! centreline nodes (surrogate) more than `exclusion` apart on the reference film; ξ and d̂
//! scale with the thickness h, κ with the bending stiffness D = E h³/(12 (1 − ν²)) (the
//! energy of bending a patch of film by a radian, so that the barrier's push is of the size of
//! the film's own loads). The barrier enters the implicit steps' energy with its gradient and
//! its (positive semi-definite, projected) Hessian, and every Newton update and predictor is
//! shortened so that no pair closes more than 80 % of its gap (a conservative continuous
//! collision check): no pair can jump across the barrier between iterates.
use crate::design::Design;
use crate::settings::validated_settings;
use crate::shell::element::ShellMaterial;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

validated_settings! {
    /// The contact barrier of a model ([contact] of models/surrogate.toml and models/full.toml).
    #[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    pub struct ContactSettings {
        /// Whether the barrier acts (without it contact is only detected).
        pub barrier: bool => any(),
        /// Offset ξ over h: the distance at which the barrier's energy diverges.
        pub offset_over_h: f64 => within(0.0, 10.0),
        /// Reach d̂ over h: the barrier acts where the distance is below (ξ + d̂).
        pub reach_over_h: f64 => above(0.0, 10.0),
        /// κ over the bending stiffness D = E h³/(12 (1 − ν²)).
        pub stiffness_over_d: f64 => above(0.0, 1e9),
        /// Keep swimming after the first contact (the status stays self_contact, at the first
        /// contact); otherwise the run stops there.
        pub continue_after_contact: bool => any(),
    }
}

/// Points closer than this many thicknesses on the reference film are neighbours, not contacts.
pub const EXCLUSION_OVER_H: f64 = 3.0;

/// The barrier of one film: offset ξ [m], reach d̂ [m], stiffness κ [J].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Barrier {
    pub offset: f64,
    pub reach: f64,
    pub stiffness: f64,
}

/// The barrier's terms for one pair (i, j): energy [J], gradient with respect to xᵢ [N] (that
/// with respect to xⱼ is its negative) and the projected Hessian block H [N/m] (the pair's
/// 6 × 6 Hessian is [H −H; −H H]).
#[derive(Debug, Clone, Copy)]
pub struct PairTerm {
    pub energy: f64,
    pub grad: Vector3<f64>,
    pub hess: Matrix3<f64>,
}

impl Barrier {
    /// The barrier of a film of thickness `h` [m] and bending stiffness `d` [J], if it acts.
    pub fn new(s: &ContactSettings, h: f64, d: f64) -> Option<Self> {
        s.barrier.then_some(Barrier {
            offset: s.offset_over_h * h,
            reach: s.reach_over_h * h,
            stiffness: s.stiffness_over_d * d,
        })
    }

    /// The barrier of `design`'s film, if it acts.
    pub fn of(s: &ContactSettings, design: &Design) -> Option<Self> {
        let d = ShellMaterial::of(design).bending_stiffness();
        Self::new(s, design.thickness(), d)
    }

    /// Distance below which the barrier acts [m].
    pub fn range(&self) -> f64 {
        self.offset + self.reach
    }

    /// (b, db/dd, d²b/dd²) at distance `d` [m]: zero at and beyond the range, `None` at or
    /// inside the offset.
    pub fn eval(&self, d: f64) -> Option<(f64, f64, f64)> {
        let g = d - self.offset;
        if g <= 0.0 {
            return None;
        }
        if g >= self.reach {
            return Some((0.0, 0.0, 0.0));
        }
        let s = g / self.reach;
        let (ln, t) = (s.ln(), s - 1.0);
        let k = self.stiffness;
        Some((
            -k * t * t * ln,
            -k * (2.0 * t * ln + t * t / s) / self.reach,
            -k * (2.0 * ln + 4.0 * t / s - t * t / (s * s)) / (self.reach * self.reach),
        ))
    }

    /// The terms of the pair at positions `xi`, `xj`; `None` at or inside the offset, zero
    /// terms beyond the range. The Hessian keeps b″ n nᵀ and drops the tangential part b′/d
    /// (I − n nᵀ), which is negative (b′ < 0): the projection onto positive semi-definite
    /// matrices of the IPC paper.
    pub fn pair(&self, xi: &Vector3<f64>, xj: &Vector3<f64>) -> Option<PairTerm> {
        let r = xi - xj;
        let d = r.norm();
        let (energy, db, d2b) = self.eval(d)?;
        let n = if d > 0.0 { r / d } else { Vector3::zeros() };
        Some(PairTerm {
            energy,
            grad: n * db,
            hess: n * n.transpose() * d2b,
        })
    }

    /// The largest fraction (≤ 1) of the update `dx` of positions `x` after which every pair
    /// of `pairs` has closed at most 80 % of its gap: a pair at distance d whose relative
    /// update is Δ keeps d − ξ ≥ 0.2 (d − ξ) for fractions up to 0.8 (d − ξ)/|Δ|.
    pub fn step_fraction(
        &self,
        x: &[Vector3<f64>],
        dx: &[Vector3<f64>],
        pairs: &[(usize, usize)],
    ) -> f64 {
        pairs
            .iter()
            .map(|&(i, j)| {
                let rel = (dx[i] - dx[j]).norm();
                let gap = (x[i] - x[j]).norm() - self.offset;
                if rel > 0.8 * gap {
                    (0.8 * gap / rel).max(0.0)
                } else {
                    1.0
                }
            })
            .fold(1.0, f64::min)
    }
}

/// The barrier acting between the points of one film (mesh or centreline nodes) that are
/// more than `exclusion` [m] apart on its reference `reference`.
#[derive(Debug, Clone)]
pub struct SelfContact {
    pub barrier: Barrier,
    pub reference: Vec<Vector3<f64>>,
    pub exclusion: f64,
}

impl SelfContact {
    /// The barrier of `design` (if it acts) between the points `reference` of its film, with
    /// the exclusion of [`EXCLUSION_OVER_H`].
    pub fn of(s: &ContactSettings, design: &Design, reference: Vec<Vector3<f64>>) -> Option<Self> {
        Barrier::of(s, design).map(|barrier| SelfContact {
            barrier,
            reference,
            exclusion: EXCLUSION_OVER_H * design.thickness(),
        })
    }

    /// Calls `add(i, j, terms)` for every pair within the barrier's range at positions `x`
    /// whose terms are not zero; false (and stops) if a pair is at or inside the offset.
    pub fn for_each_term(
        &self,
        x: &[Vector3<f64>],
        mut add: impl FnMut(usize, usize, &PairTerm),
    ) -> bool {
        for (i, j) in close_pairs(&self.reference, x, self.exclusion, self.barrier.range()) {
            let Some(t) = self.barrier.pair(&x[i], &x[j]) else {
                return false;
            };
            if t.energy != 0.0 || t.grad != Vector3::zeros() {
                add(i, j, &t);
            }
        }
        true
    }

    /// The fraction of the update `dx` from `x` that no pair can jump across
    /// ([`Barrier::step_fraction`] over the pairs the update could bring within the offset).
    pub fn admissible_fraction(&self, x: &[Vector3<f64>], dx: &[Vector3<f64>]) -> f64 {
        let far = dx.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let within = self.barrier.offset + 2.5 * far;
        let pairs = close_pairs(&self.reference, x, self.exclusion, within);
        self.barrier.step_fraction(x, dx, &pairs)
    }
}

/// The pairs of points of `x` that lie more than `exclusion` apart on the reference film `x0`
/// and closer than `within` now [m], for i < j.
pub fn close_pairs(
    x0: &[Vector3<f64>],
    x: &[Vector3<f64>],
    exclusion: f64,
    within: f64,
) -> Vec<(usize, usize)> {
    let (ex2, w2) = (exclusion * exclusion, within * within);
    (0..x.len())
        .flat_map(|i| {
            (i + 1..x.len())
                .filter(move |&j| {
                    (x[i] - x[j]).norm_squared() < w2 && (x0[i] - x0[j]).norm_squared() > ex2
                })
                .map(move |j| (i, j))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn barrier() -> Barrier {
        Barrier {
            offset: 0.5,
            reach: 0.5,
            stiffness: 2.0,
        }
    }

    /// The derivatives are those of the energy (central differences, 1e-6 relative), the
    /// barrier is positive, convex and C² at the range (b, b′, b″ → 0), and it diverges at the
    /// offset.
    #[test]
    fn barrier_is_smooth_positive_convex_and_diverges_at_the_offset() {
        let b = barrier();
        for d in [0.51, 0.6, 0.75, 0.9, 0.99] {
            let (e, db, d2b) = b.eval(d).unwrap();
            let step = 1e-6;
            let (ep, dbp, _) = b.eval(d + step).unwrap();
            let (em, dbm, _) = b.eval(d - step).unwrap();
            assert!(((ep - em) / (2.0 * step) - db).abs() < 1e-6 * db.abs().max(1e-3));
            assert!(((dbp - dbm) / (2.0 * step) - d2b).abs() < 1e-6 * d2b.abs().max(1e-3));
            assert!(e > 0.0 && db < 0.0 && d2b > 0.0, "{d}: {e} {db} {d2b}");
        }
        let (e, db, d2b) = b.eval(1.0 - 1e-6).unwrap();
        assert!(e < 1e-11 && db.abs() < 1e-5 && d2b.abs() < 1e-4);
        assert_eq!(b.eval(1.2), Some((0.0, 0.0, 0.0)));
        assert_eq!(b.eval(0.5), None);
        assert!(b.eval(0.5 + 1e-12).unwrap().0 > 40.0);
    }

    /// The pair's gradient is the energy's (finite differences in xᵢ), and the step fraction
    /// leaves every pair a fifth of its gap.
    #[test]
    fn pair_gradient_and_step_fraction() {
        let b = barrier();
        let (xi, xj) = (Vector3::new(0.3, 0.4, 0.2), Vector3::new(0.0, 0.0, 0.0));
        let t = b.pair(&xi, &xj).unwrap();
        for k in 0..3 {
            let mut p = xi;
            p[k] += 1e-7;
            let mut m = xi;
            m[k] -= 1e-7;
            let fd = (b.pair(&p, &xj).unwrap().energy - b.pair(&m, &xj).unwrap().energy) / 2e-7;
            assert!((fd - t.grad[k]).abs() < 1e-6 * t.grad.norm());
        }
        let x = vec![xi, xj];
        let dx = vec![-xi, Vector3::zeros()];
        let f = b.step_fraction(&x, &dx, &[(0, 1)]);
        let d = (xi * (1.0 - f)).norm();
        assert!(
            (d - 0.5 - 0.2 * (xi.norm() - 0.5)).abs() < 1e-12,
            "{f}: {d}"
        );
    }
}
