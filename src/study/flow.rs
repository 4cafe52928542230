//! The flow a swimmer makes: velocity on the front (x–z), top (x–y) and side (y–z) planes, their
//! streamlines, and the volume flow rates through them over a cycle ([`flow_study`]).
use crate::design::Design;
use crate::io::atomic::OutputDir;
use crate::io::vtk::pvd_collection;
use crate::plot::{MapData, write_map};
use crate::sim::{FlowSample, RunOptions, SimStatus, Simulator, Surface};
use anyhow::{Result, bail};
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

/// What [`flow_study`] found: the run's blpc and status, and the flow rates of its last cycle.
#[derive(Debug, Clone, Serialize)]
pub struct FlowStudy {
    pub blpc: f64,
    pub status: SimStatus,
    pub rates: FlowRates,
}

/// Swims `design` for `cycles` cycles on `model` (one that resolves the flow) and writes the
/// flow of the last cycle at `frames` instants into `od`: flow_<plane>.pvd series of .vtp grids
/// (`resolution` points a side over 2L), flow_<plane>.png/.svg speed maps with streamlines at the
/// last instant, and flow_rates.csv (Q_x, Q_y, Q_z over L̄³/T).
pub fn flow_study(
    model: &dyn Simulator,
    design: &Design,
    cycles: usize,
    frames: usize,
    resolution: usize,
    od: &OutputDir,
) -> Result<FlowStudy> {
    let run = RunOptions {
        cycles,
        flow_frames: Some(frames),
        ..Default::default()
    };
    let out = model.simulate(design, &run)?;
    if out.flow_samples.is_empty() {
        bail!(
            "the run stopped before its last cycle (status {}): no flow to show",
            out.status
        );
    }
    let (l, l_bar, period) = (design.length(), design.l_bar(), design.period());
    let rates = flow_rates(&out.flow_samples, l_bar, period, l, 60);
    let mut series: Vec<(&str, Vec<(f64, String)>)> = Vec::new();
    for (k, s) in out.flow_samples.iter().enumerate() {
        for p in planes(s, l, resolution) {
            let name = format!("flow_{}_{k:03}.vtp", p.name);
            od.write(&name, p.surface().to_vtp()?.as_bytes())?;
            match series.iter_mut().find(|(n, _)| *n == p.name) {
                Some((_, v)) => v.push((s.t, name)),
                None => series.push((p.name, vec![(s.t, name)])),
            }
            if k + 1 == out.flow_samples.len() {
                write_map(&speed_map(&p, s, l), &od.path(&format!("flow_{}", p.name)))?;
            }
        }
    }
    for (plane, entries) in &series {
        od.write(
            &format!("flow_{plane}.pvd"),
            pvd_collection(entries)?.as_bytes(),
        )?;
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["t_over_T", "qx", "qy", "qz"])?;
    for (t, q) in rates.t_over_period.iter().zip(&rates.q) {
        w.write_record([
            t.to_string(),
            q[0].to_string(),
            q[1].to_string(),
            q[2].to_string(),
        ])?;
    }
    od.write("flow_rates.csv", &w.into_inner()?)?;
    Ok(FlowStudy {
        blpc: out.metrics.blpc,
        status: out.status,
        rates,
    })
}

/// The speed [mm/s] over plane `p` of sample `s`, in mm from the centroid, with streamlines.
fn speed_map(p: &PlaneField, s: &FlowSample, l: f64) -> MapData {
    let c = s.centroid;
    let coord = |q: &Vector3<f64>, axis: usize| (q[axis] - c[axis]) * 1e3;
    let points = p
        .points
        .iter()
        .zip(&p.u)
        .map(|(q, u)| (coord(q, p.a), coord(q, p.b), u.norm() * 1e3, String::new()))
        .collect();
    let ua: Vec<f64> = p.u.iter().map(|u| u[p.a]).collect();
    let ub: Vec<f64> = p.u.iter().map(|u| u[p.b]).collect();
    let h = 2.0 * l * 1e3 / (p.res - 1) as f64;
    let axis_name = |a: usize| ["x", "y", "z"][a];
    MapData {
        x: format!("{} [mm]", axis_name(p.a)),
        y: format!("{} [mm]", axis_name(p.b)),
        z: format!("speed [mm/s], {} plane", p.name),
        points,
        lines: streamlines(&ua, &ub, p.res, p.res, (-l * 1e3, -l * 1e3), h, 12),
    }
}
