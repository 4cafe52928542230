//! Stability against an initial tilt: the swimmer starts rotated about x (roll), y (pitch) or z
//! (yaw) by each angle, under the unchanged field, and its blpc is recorded cycle by cycle. An
//! axis is stable when every tilted start settles back to the untilted steady speed.
use crate::design::Design;
use crate::io::atomic::OutputDir;
use crate::numerics::parallel::{self, Par};
use crate::plot::{MapData, write_map};
use crate::sim::{RunOptions, SimError, SimStatus, Simulator};
use nalgebra::{Rotation3, Vector3};
use serde::Serialize;

/// One tilted run.
#[derive(Debug, Clone, Serialize)]
pub struct TiltRun {
    pub axis: char,
    pub angle_deg: f64,
    /// blpc of each cycle (NaN after a run stopped early).
    pub per_cycle_blpc: Vec<f64>,
    pub status: SimStatus,
}

/// Verdict on one axis.
#[derive(Debug, Clone, Serialize)]
pub struct AxisVerdict {
    pub axis: char,
    pub stable: bool,
    /// 1 − (largest relative deviation of the last cycle from the untilted blpc) / tolerance:
    /// ≥ 0 when every angle settles within the tolerance; a run that stops early counts as −1.
    pub margin: f64,
    /// The angle with the largest deviation.
    pub worst_angle_deg: f64,
}

/// The whole study.
#[derive(Debug, Clone, Serialize)]
pub struct Stability {
    /// Last-cycle blpc of the untilted start, and its status (verdicts mean little unless it
    /// is steady).
    pub reference_blpc: f64,
    pub reference_status: SimStatus,
    pub tolerance: f64,
    pub runs: Vec<TiltRun>,
    pub verdicts: Vec<AxisVerdict>,
    /// Smallest margin over the axes.
    pub margin: f64,
}

/// Unit vector of a body axis name.
fn axis_vector(a: char) -> Vector3<f64> {
    match a {
        'x' => Vector3::x(),
        'y' => Vector3::y(),
        _ => Vector3::z(),
    }
}

/// Runs `cycles` cycles from each tilt of `angles_deg` about each of `axes` (in parallel when
/// `par` is) and judges each axis against the untilted run with relative tolerance
/// `tolerance`.
pub fn stability(
    model: &dyn Simulator,
    design: &Design,
    axes: &[char],
    angles_deg: &[f64],
    cycles: usize,
    tolerance: f64,
    par: Par,
) -> Result<Stability, SimError> {
    let mut cases: Vec<(char, f64)> = vec![('x', 0.0)];
    for &a in axes {
        cases.extend(angles_deg.iter().filter(|&&d| d != 0.0).map(|&d| (a, d)));
    }
    let results: Vec<Result<TiltRun, SimError>> =
        parallel::map(&cases, par, |&(axis, angle), inner| {
            let run = RunOptions {
                cycles,
                initial_rotation: Rotation3::from_axis_angle(
                    &nalgebra::Unit::new_normalize(axis_vector(axis)),
                    angle.to_radians(),
                ),
                par: inner,
                ..Default::default()
            };
            let out = model.simulate(design, &run)?;
            let mut per_cycle = out.metrics.per_cycle_blpc.clone();
            per_cycle.resize(cycles, f64::NAN);
            Ok(TiltRun {
                axis,
                angle_deg: angle,
                per_cycle_blpc: per_cycle,
                status: out.status,
            })
        });
    let runs: Vec<TiltRun> = results.into_iter().collect::<Result<_, _>>()?;
    let reference = runs[0].per_cycle_blpc.last().copied().unwrap_or(f64::NAN);
    let scale = reference.abs().max(1e-12);
    let stopped = |r: &TiltRun| r.status.stopped_early();
    let mut verdicts = Vec::new();
    for &a in axes {
        let mut worst = (0.0, 0.0);
        for r in runs.iter().filter(|r| r.angle_deg == 0.0 || r.axis == a) {
            let last = r.per_cycle_blpc.last().copied().unwrap_or(f64::NAN);
            let dev = if stopped(r) || !last.is_finite() {
                2.0 * tolerance
            } else {
                (last - reference).abs() / scale
            };
            if dev > worst.0 {
                worst = (dev, r.angle_deg);
            }
        }
        let margin = 1.0 - worst.0 / tolerance;
        verdicts.push(AxisVerdict {
            axis: a,
            stable: margin >= 0.0,
            margin,
            worst_angle_deg: worst.1,
        });
    }
    let margin = verdicts
        .iter()
        .map(|v| v.margin)
        .fold(f64::INFINITY, f64::min);
    Ok(Stability {
        reference_blpc: reference,
        reference_status: runs[0].status,
        tolerance,
        runs,
        verdicts,
        margin,
    })
}

/// Stages stability.csv (blpc per axis, angle and cycle, with the run's status) and a map per
/// axis of `axes` (stability_<axis>.png/.svg: angle × cycle) into `od`.
pub fn write_files(st: &Stability, axes: &[char], od: &OutputDir) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["axis", "angle_deg", "cycle", "blpc", "status"])?;
    for r in &st.runs {
        for (c, b) in r.per_cycle_blpc.iter().enumerate() {
            w.write_record([
                r.axis.to_string(),
                r.angle_deg.to_string(),
                (c + 1).to_string(),
                b.to_string(),
                r.status.to_string(),
            ])?;
        }
    }
    od.write("stability.csv", &w.into_inner()?)?;
    for &a in axes {
        let points = st
            .runs
            .iter()
            .filter(|r| r.angle_deg == 0.0 || r.axis == a)
            .flat_map(|r| {
                r.per_cycle_blpc
                    .iter()
                    .enumerate()
                    .map(move |(c, b)| ((c + 1) as f64, r.angle_deg, *b, r.status.to_string()))
            })
            .collect();
        let map = MapData {
            x: "cycle".into(),
            y: format!("tilt about {a} [deg]"),
            z: "blpc".into(),
            points,
            lines: Vec::new(),
        };
        write_map(&map, &od.path(&format!("stability_{a}")))?;
    }
    Ok(())
}
