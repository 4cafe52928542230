//! A swimming run of the full model: the stepper driven through the field protocol, with the
//! metrics, regimes, frames and flow planes every model reports (see [`crate::sim`]).
use crate::design::Design;
use crate::fsi::operator::best_fit_rotation;
use crate::fsi::{FsiOptions, FsiStepper, StepFailure};
use crate::io::vtk::PolyData;
use crate::shell::assembly::ShellAssembly;
use crate::shell::element::{ShellMaterial, magnetic_moment};
use crate::shell::mesh::ShellMesh;
use crate::shell::settings::ShellSettings;
use crate::sim::{Drive, FlowSample, RunOptions, Sample, SimError, SimOutcome, SimStatus, Tally};
use crate::stokes::Stokeslets;
use crate::study::flow::planes;
use nalgebra::{UnitQuaternion, Vector3};
use rayon::prelude::*;

/// The fluid of a run: blob ε = `blob_over_spacing`·h on the mesh spacing h, and the optional
/// wall `wall_gap_over_l`·L below the film's lowest point.
pub fn fluid_for(
    mesh: &ShellMesh,
    x: &[Vector3<f64>],
    design: &Design,
    s: &ShellSettings,
) -> Stokeslets {
    let lowest = x.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    Stokeslets {
        eps: s.blob_over_spacing * mesh.mean_spacing(),
        mu: design.viscosity(),
        wall_z: s.wall_gap_over_l.map(|g| lowest - g * design.length()),
    }
}

/// Node weights (a third of each adjacent triangle's area, normalised): the material centroid
/// of the film is Σ wᵢ xᵢ.
fn node_weights(mesh: &ShellMesh) -> Vec<f64> {
    let mut w = vec![0.0; mesh.nodes.len()];
    let total = mesh.area();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let a = mesh.triangle_area(t) / (3.0 * total);
        for &i in tri {
            w[i] += a;
        }
    }
    w
}

/// Smallest distance between mid-surface nodes more than three thicknesses apart in the reference
/// film (nodes closer than that are neighbours on the film, not contacts) [m].
fn min_node_distance(reference: &[Vector3<f64>], x: &[Vector3<f64>], h: f64) -> f64 {
    let exclusion2 = (3.0 * h).powi(2);
    (0..x.len())
        .into_par_iter()
        .map(|i| {
            (i + 1..x.len())
                .filter(|&j| (reference[i] - reference[j]).norm_squared() > exclusion2)
                .map(|j| (x[i] - x[j]).norm_squared())
                .fold(f64::INFINITY, f64::min)
        })
        .reduce(|| f64::INFINITY, f64::min)
        .sqrt()
}

/// Net magnetic moment of the film at `x` [A m²].
fn net_moment(mesh: &ShellMesh, x: &[Vector3<f64>]) -> Vector3<f64> {
    mesh.triangles
        .iter()
        .zip(&mesh.magnetization)
        .filter(|(_, m)| m.norm_squared() > 0.0)
        .map(|(t, m)| {
            magnetic_moment(
                &t.map(|i| mesh.nodes[i]),
                &t.map(|i| x[i]),
                m,
                mesh.thickness,
            )
        })
        .sum()
}

/// The deformed film for VTK, with the magnetization of each triangle.
fn film(mesh: &ShellMesh, x: &[Vector3<f64>]) -> PolyData {
    let mut pd = PolyData {
        points: x.iter().map(|p| [p.x, p.y, p.z]).collect(),
        polygons: mesh.triangles.iter().map(|t| t.to_vec()).collect(),
        ..Default::default()
    };
    pd.cell_scalars.push((
        "magnetization_ka_per_m".into(),
        mesh.magnetization.iter().map(|m| m.norm() * 1e-3).collect(),
    ));
    pd
}

/// Swims `design` on `mesh` with the full model.
pub fn swim(
    mesh: &ShellMesh,
    design: &Design,
    s: &ShellSettings,
    run: &RunOptions,
) -> Result<SimOutcome, SimError> {
    let mat = ShellMaterial {
        youngs_modulus: design.youngs_modulus(),
        poisson_ratio: design.material.poisson_ratio,
        thickness: design.thickness(),
    };
    let mut asm = ShellAssembly::new(mesh).map_err(|e| SimError::Setup(e.to_string()))?;
    asm.bending = s.bending;
    let weights = node_weights(mesh);
    let centroid =
        |x: &[Vector3<f64>]| -> Vector3<f64> { x.iter().zip(&weights).map(|(p, w)| p * *w).sum() };
    let c0 = centroid(&mesh.nodes);
    let x0: Vec<Vector3<f64>> = mesh
        .nodes
        .iter()
        .map(|p| c0 + run.initial_rotation * (p - c0))
        .collect();
    let fluid = fluid_for(mesh, &x0, design, s);
    fluid.check().map_err(|e| SimError::Setup(e.to_string()))?;
    let l = design.length();
    let opts = FsiOptions {
        newton_tol: s.swim_newton_tol,
        newton_max_iter: s.swim_newton_max_iter,
        krylov_tol: s.krylov_tol,
        krylov_max_iter: s.krylov_max_iter,
        length: l,
    };
    let mut st = FsiStepper::new(mesh, mat, asm, fluid, opts, x0);
    let drive = Drive::new(design, run);
    let n = s.steps_per_cycle;
    let period = design.period();
    let dt = period / n as f64;
    let h = design.thickness();
    let frame_every = (n / s.frames_per_cycle).max(1);
    let sample = |t: f64, x: &[Vector3<f64>]| {
        let c = centroid(x);
        let o = UnitQuaternion::from_rotation_matrix(&best_fit_rotation(&mesh.nodes, x));
        Sample {
            t,
            centroid: [c.x, c.y, c.z],
            orientation: [o.w, o.i, o.j, o.k],
        }
    };
    let mut trajectory = vec![sample(0.0, &st.x)];
    let mut frames = Vec::new();
    if run.record_frames {
        frames.push((0.0, film(mesh, &st.x)));
    }
    let mut tally = Tally::new(
        trajectory[0].centroid[0],
        min_node_distance(&mesh.nodes, &st.x, h),
    );
    let mut steps = 0usize;
    let mut samples = Vec::new();
    'cycles: for cycle in 0..run.cycles {
        for i in 0..n {
            let t0 = (cycle * n + i) as f64 * dt;
            let t = t0 + dt;
            if let Err(e) = robust_step(&mut st, &drive, t0, dt, s.max_step_halvings) {
                tally.diverged((cycle + 1, t), format!("{e:?}"));
                break 'cycles;
            }
            steps += 1;
            trajectory.push(sample(t, &st.x));
            if run.record_frames && (i + 1) % frame_every == 0 {
                frames.push((t, film(mesh, &st.x)));
            }
            if ((i + 1) % s.contact_check_every == 0 || i + 1 == n)
                && tally.contact(min_node_distance(&mesh.nodes, &st.x, h), h, (cycle + 1, t))
            {
                break 'cycles;
            }
            if cycle + 1 == run.cycles {
                if let Some(k) = run.flow_frames {
                    let every = (n / k.clamp(1, n)).max(1);
                    if (i + 1) % every == 0 && samples.len() < k {
                        samples.push(flow_sample(&mut st, &drive, t, centroid));
                    }
                }
                tally.alignment(&net_moment(mesh, &st.x), &drive.value(t));
            }
        }
        tally.cycle_end(centroid(&st.x).x);
    }
    let (metrics, status, at, detail) = tally.finish(
        h,
        design.l_bar(),
        design.frequency(),
        run.cycles,
        s.thresholds(),
    );
    let flow = match run.flow_resolution {
        Some(res) if status != SimStatus::Diverged => {
            let t_end = trajectory.last().map_or(0.0, |p| p.t);
            planes(&flow_sample(&mut st, &drive, t_end, centroid), l, res)
                .iter()
                .map(|p| (p.name.to_string(), p.polydata()))
                .collect()
        }
        _ => Vec::new(),
    };
    Ok(SimOutcome {
        status,
        status_at: at,
        status_detail: detail,
        metrics,
        steps,
        mean_newton_iterations: st.stats.newton_iterations as f64 / steps.max(1) as f64,
        trajectory,
        frames,
        flow,
        flow_samples: samples,
        mean_krylov_iterations: st.stats.krylov_iterations as f64 / steps.max(1) as f64,
        factorizations: st.stats.factorizations,
    })
}

/// The flow's sources at time `t`: the nodes, and the forces they exert on the fluid.
/// `centroid` is the material centroid of a configuration.
fn flow_sample(
    st: &mut FsiStepper<'_>,
    drive: &Drive,
    t: f64,
    centroid: impl Fn(&[Vector3<f64>]) -> Vector3<f64>,
) -> FlowSample {
    let x = st.x.clone();
    FlowSample {
        t,
        forces: st.fluid_forces(&x, &drive.value(t)),
        centroid: centroid(&x),
        points: x,
        fluid: *st.fluid(),
    }
}

/// One step of `dt`, retried as 2^m backward-Euler substeps after a failure.
fn robust_step(
    st: &mut FsiStepper<'_>,
    drive: &Drive,
    t0: f64,
    dt: f64,
    halvings: usize,
) -> Result<(), StepFailure> {
    let err = match st.step(dt, &drive.value(t0 + dt)) {
        Ok(()) => return Ok(()),
        Err(e) => e,
    };
    let (x, prev) = (st.x.clone(), st.history().map(<[_]>::to_vec));
    for m in 1..=halvings {
        st.restore(&x, None);
        let n = 1usize << m;
        let h = dt / n as f64;
        if (1..=n).all(|k| st.step(h, &drive.value(t0 + h * k as f64)).is_ok()) {
            st.reset_history();
            return Ok(());
        }
    }
    st.restore(&x, prev.as_deref());
    Err(err)
}
