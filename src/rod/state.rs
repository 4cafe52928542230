//! Configuration of the rod network: node positions and segment frames.
use crate::numerics::so3::exp;
use crate::rod::body::RodBody;
use crate::rod::clearance;
use nalgebra::{Rotation3, Vector3};

/// Node positions [m] and segment frames R = [t d_y d_z] (body frame → lab).
#[derive(Debug, Clone, PartialEq)]
pub struct RodState {
    pub x: Vec<Vector3<f64>>,
    pub r: Vec<Rotation3<f64>>,
}

impl RodState {
    /// The undeformed body, rigidly rotated by `rot` about the material centroid.
    pub fn reference(body: &RodBody, rot: Rotation3<f64>) -> Self {
        let s0 = RodState {
            x: body.nodes.clone(),
            r: vec![Rotation3::identity(); body.segs.len()],
        };
        let c = s0.centroid(body);
        RodState {
            x: s0.x.iter().map(|x| c + rot * (x - c)).collect(),
            r: s0.r.iter().map(|r| rot * r).collect(),
        }
    }

    /// Applies a block update: x += δx, R ← exp(δφ^) R.
    pub fn update(&mut self, delta: &[Vector3<f64>]) {
        let nn = self.x.len();
        for (x, d) in self.x.iter_mut().zip(delta) {
            *x += d;
        }
        for (r, d) in self.r.iter_mut().zip(&delta[nn..]) {
            *r = exp(d) * *r;
        }
    }

    /// Re-orthonormalizes the frames (round-off drift of repeated updates).
    pub fn renormalize(&mut self) {
        self.r.iter_mut().for_each(|r| r.renormalize());
    }

    /// Volume-weighted centroid of the segment midpoints [m].
    pub fn centroid(&self, body: &RodBody) -> Vector3<f64> {
        let (mut sum, mut vol) = (Vector3::zeros(), 0.0);
        for s in &body.segs {
            let v = s.l0 * s.width;
            sum += (self.x[s.a] + self.x[s.b]) * (0.5 * v);
            vol += v;
        }
        sum / vol
    }

    /// Net magnetic moment in the lab frame [A·m²] (axial parts stretched with the segment).
    pub fn net_moment(&self, body: &RodBody) -> Vector3<f64> {
        body.segs
            .iter()
            .zip(&self.r)
            .map(|(s, r)| {
                r * Vector3::new(0.0, s.moment.y, s.moment.z)
                    + (self.x[s.b] - self.x[s.a]) * (s.moment.x / s.l0)
            })
            .sum()
    }

    /// True if every coordinate is finite.
    pub fn is_finite(&self) -> bool {
        self.x.iter().all(|x| x.iter().all(|c| c.is_finite()))
            && self
                .r
                .iter()
                .all(|r| r.matrix().iter().all(|c| c.is_finite()))
    }

    /// Mid-surface of segment `e`: its centreline swept by its width along its frame's d_y,
    /// corners (x_a − w/2 d_y, x_b − w/2 d_y, x_b + w/2 d_y, x_a + w/2 d_y).
    pub fn mid_surface(&self, body: &RodBody, e: usize) -> [Vector3<f64>; 4] {
        let s = &body.segs[e];
        let half = self.r[e] * Vector3::new(0.0, 0.5 * s.width, 0.0);
        let (a, b) = (self.x[s.a], self.x[s.b]);
        [a - half, b - half, b + half, a + half]
    }

    /// Smallest gap between the pieces of film of non-adjacent segments plus the thickness h,
    /// so that the pieces touch where it falls below h [m] (∞ if no pairs are listed). Each
    /// segment is a parallelogram, its centreline swept by its width along its frame's d_y
    /// ([`Self::mid_surface`]), of thickness h about it ([`clearance::thick_gap`]): faces
    /// facing each other touch at a mid-surface distance of h, edges side by side in one plane
    /// (the finger's flaps across a cut narrower than h) only when they meet. A film's edges
    /// touch before its centrelines come within a thickness: a flap rolling over its
    /// neighbour, or a wide film curling across its width.
    pub fn min_clearance(&self, body: &RodBody) -> f64 {
        let h = body.thickness;
        let quads: Vec<_> = (0..body.segs.len())
            .map(|e| self.mid_surface(body, e))
            .collect();
        // A pair's gap is at most its centreline distance (so the result at most that plus h).
        // From below, the gap plus h is at least the mid-surfaces' distance, which is at least
        // the centreline distance less both half-widths, and the gap between the two pieces'
        // extents along either centreline (a separating axis; on a wide film the one that
        // counts). The exact gap is needed only where the lower bound is under the best upper
        // bound.
        let bounds: Vec<(f64, f64)> = body
            .contact_pairs
            .iter()
            .map(|&(i, j)| {
                let (si, sj) = (&body.segs[i], &body.segs[j]);
                let d = clearance::segment_distance(
                    &self.x[si.a],
                    &self.x[si.b],
                    &self.x[sj.a],
                    &self.x[sj.b],
                );
                let lower = (d - 0.5 * (si.width + sj.width))
                    .max(clearance::axis_gap(
                        &quads[i],
                        &quads[j],
                        &(self.x[si.b] - self.x[si.a]),
                    ))
                    .max(clearance::axis_gap(
                        &quads[i],
                        &quads[j],
                        &(self.x[sj.b] - self.x[sj.a]),
                    ));
                (lower, d + h)
            })
            .collect();
        let normal = |e: usize| self.r[e] * Vector3::z();
        let mut best = bounds.iter().map(|b| b.1).fold(f64::INFINITY, f64::min);
        for (&(i, j), &(lower, _)) in body.contact_pairs.iter().zip(&bounds) {
            if lower < best {
                let gap = clearance::thick_gap(&quads[i], &normal(i), &quads[j], &normal(j), h);
                best = best.min(gap + h);
            }
        }
        best
    }
}
