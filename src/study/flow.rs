//! The flow a swimmer makes: velocity on the front (x–z), top (x–y) and side (y–z) planes, their
//! streamlines, and the volume flow rates through them over a cycle.
use crate::sim::FlowSample;
use crate::sim::Surface;
use nalgebra::Vector3;
use serde::Serialize;

/// Fluid velocity on one plane: a `res` × `res` grid over 2L × 2L through the centroid, spanned
/// by coordinate axes `a` (fastest) and `b`.
#[derive(Debug, Clone)]
pub struct PlaneField {
    pub name: &'static str,
    pub a: usize,
    pub b: usize,
    pub res: usize,
    pub points: Vec<Vector3<f64>>,
    /// Velocity [m/s] at each point.
    pub u: Vec<Vector3<f64>>,
}

/// The front (x–z), top (x–y) and side (y–z) planes of `s`, `res` points a side over 2L.
pub fn planes(s: &FlowSample, length: f64, res: usize) -> Vec<PlaneField> {
    [("front", 0, 2), ("top", 0, 1), ("side", 1, 2)]
        .iter()
        .map(|&(name, a, b)| {
            let points: Vec<Vector3<f64>> = (0..res * res)
                .map(|k| {
                    let mut p = s.centroid;
                    p[a] += length * (2.0 * (k % res) as f64 / (res - 1) as f64 - 1.0);
                    p[b] += length * (2.0 * (k / res) as f64 / (res - 1) as f64 - 1.0);
                    p
                })
                .collect();
            let u = s.field.velocity(&points);
            PlaneField {
                name,
                a,
                b,
                res,
                points,
                u,
            }
        })
        .collect()
}

impl PlaneField {
    /// The plane as quads with point data `velocity` and `speed` [m/s].
    pub fn surface(&self) -> Surface {
        let res = self.res;
        let mut pd = Surface {
            points: self.points.iter().map(|p| [p.x, p.y, p.z]).collect(),
            polygons: (0..(res - 1) * (res - 1))
                .map(|k| {
                    let q = (k / (res - 1)) * res + k % (res - 1);
                    vec![q, q + 1, q + res + 1, q + res]
                })
                .collect(),
            ..Default::default()
        };
        pd.point_scalars
            .push(("speed".into(), self.u.iter().map(|v| v.norm()).collect()));
        pd.point_vectors.push((
            "velocity".into(),
            self.u.iter().map(|v| [v.x, v.y, v.z]).collect(),
        ));
        pd
    }
}

/// Flow rates through the three planes through the centroid, each a square of half-side L:
/// Q_x through the side plane (y–z), Q_y through the front plane (x–z), Q_z through the top
/// (x–y), normalised by L̄³/T.
#[derive(Debug, Clone, Serialize)]
pub struct FlowRates {
    /// Instants as fractions of the period.
    pub t_over_period: Vec<f64>,
    /// (Q_x, Q_y, Q_z) at each instant.
    pub q: Vec<[f64; 3]>,
    /// Cycle averages.
    pub mean: [f64; 3],
    /// |mean|.
    pub total: f64,
}

/// Flow rates of `samples` (one cycle), planes of half-side `half` [m] on `n` × `n` cells.
pub fn flow_rates(
    samples: &[FlowSample],
    l_bar: f64,
    period: f64,
    half: f64,
    n: usize,
) -> FlowRates {
    let scale = period / l_bar.powi(3);
    let q: Vec<[f64; 3]> = samples
        .iter()
        .map(|s| {
            std::array::from_fn(|axis| {
                s.field.flux_through_square(&s.centroid, axis, half, n) * scale
            })
        })
        .collect();
    let mean: [f64; 3] =
        std::array::from_fn(|k| q.iter().map(|v| v[k]).sum::<f64>() / q.len().max(1) as f64);
    FlowRates {
        t_over_period: samples.iter().map(|s| (s.t / period).fract()).collect(),
        total: Vector3::from(mean).norm(),
        q,
        mean,
    }
}

/// Streamlines of the in-plane velocity on a regular grid: `u`, `v` the components at grid
/// point (i, j) = index j·nx + i of a grid with origin `o` and spacing `h`. Traced both ways from
/// a `seeds` × `seeds` lattice along the normalised direction (RK2, bilinear interpolation),
/// each at most 4 grid lengths, stopping at the border or where the speed falls below 1e-3 of
/// its largest value.
pub fn streamlines(
    u: &[f64],
    v: &[f64],
    nx: usize,
    ny: usize,
    o: (f64, f64),
    h: f64,
    seeds: usize,
) -> Vec<Vec<(f64, f64)>> {
    let vmax = u
        .iter()
        .zip(v)
        .map(|(a, b)| a.hypot(*b))
        .fold(0.0, f64::max);
    let sample = |x: f64, y: f64| -> Option<(f64, f64)> {
        let (fx, fy) = ((x - o.0) / h, (y - o.1) / h);
        if !(fx >= 0.0 && fy >= 0.0 && fx <= (nx - 1) as f64 && fy <= (ny - 1) as f64) {
            return None;
        }
        let (i, j) = ((fx as usize).min(nx - 2), (fy as usize).min(ny - 2));
        let (a, b) = (fx - i as f64, fy - j as f64);
        let at = |f: &[f64]| {
            let k = j * nx + i;
            f[k] * (1.0 - a) * (1.0 - b)
                + f[k + 1] * a * (1.0 - b)
                + f[k + nx] * (1.0 - a) * b
                + f[k + nx + 1] * a * b
        };
        let (p, q) = (at(u), at(v));
        let s = p.hypot(q);
        (s > 1e-3 * vmax).then(|| (p / s, q / s))
    };
    let step = 0.5 * h;
    let steps = (8.0 * (nx.max(ny) as f64) / seeds as f64) as usize;
    let mut lines = Vec::new();
    for sj in 0..seeds {
        for si in 0..seeds {
            let start = (
                o.0 + h * (nx - 1) as f64 * (si as f64 + 0.5) / seeds as f64,
                o.1 + h * (ny - 1) as f64 * (sj as f64 + 0.5) / seeds as f64,
            );
            let mut line = Vec::new();
            for dir in [-1.0, 1.0] {
                let mut p = start;
                let mut half = vec![p];
                for _ in 0..steps {
                    let Some(d1) = sample(p.0, p.1) else { break };
                    let mid = (p.0 + 0.5 * dir * step * d1.0, p.1 + 0.5 * dir * step * d1.1);
                    let Some(d2) = sample(mid.0, mid.1) else {
                        break;
                    };
                    p = (p.0 + dir * step * d2.0, p.1 + dir * step * d2.1);
                    half.push(p);
                }
                if dir < 0.0 {
                    half.reverse();
                    line = half;
                } else {
                    line.extend(half.into_iter().skip(1));
                }
            }
            if line.len() > 2 {
                lines.push(line);
            }
        }
    }
    lines
}
