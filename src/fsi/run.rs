//! A swimming run of the full model: the stepper driven through the field protocol, with the
//! metrics, regimes, frames and flow planes every model reports (see [`crate::sim`]).
use crate::design::Design;
use crate::fsi::settings::{FullSettings, Hydrodynamics};
use crate::fsi::stepper::FsiState;
use crate::fsi::{FsiOptions, FsiStepper, StepFailure};
use crate::numerics::parallel::{Par, kernel};
use crate::numerics::so3::best_fit_rotation;
use crate::shell::assembly::ShellAssembly;
use crate::shell::element::{ShellMaterial, magnetic_moment};
use crate::shell::mesh::ShellMesh;
use crate::sim::Surface;
use crate::sim::contact::{EXCLUSION_OVER_H, SelfContact};
use crate::sim::driver::{self, Controls, SwimObserver, Swimmer, Work};
use crate::sim::{Drive, FlowSample, RunOptions, SimError, SimOutcome, SimStatus};
use crate::stokes::film::FilmQuadrature;
use crate::stokes::{PointForces, Stokeslets};
use nalgebra::{UnitQuaternion, Vector3};
use rayon::prelude::*;
use std::sync::Arc;

/// The nodal fluid of a run, its kernels run with `par`: blob ε = `blob_over_spacing`·h on the
/// mesh spacing h, and the optional wall `wall_gap_over_l`·L below the film's lowest point.
pub fn fluid_for(
    mesh: &ShellMesh,
    x: &[Vector3<f64>],
    design: &Design,
    s: &FullSettings,
    par: Par,
) -> Stokeslets {
    let lowest = x.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    Stokeslets {
        eps: s.blob_over_spacing * mesh.mean_spacing(),
        mu: design.viscosity(),
        wall_z: s.wall_gap_over_l.map(|g| lowest - g * design.length()),
        par,
    }
}

/// The hydrodynamics of a run: the fluid whose kernel the mobility uses (for the `film`
/// hydrodynamics a blob of a millionth of the mesh size, which only removes the 0/0 of a
/// coincident point), the film quadrature if any, and the nodal fluid of the flow fields.
pub fn hydrodynamics_for(
    mesh: &ShellMesh,
    x: &[Vector3<f64>],
    design: &Design,
    s: &FullSettings,
    par: Par,
) -> Result<(Stokeslets, Option<FilmQuadrature>, Stokeslets), SimError> {
    let nodal = fluid_for(mesh, x, design, s, par);
    nodal.check().map_err(|e| SimError::Setup(e.to_string()))?;
    Ok(match s.hydrodynamics {
        Hydrodynamics::Nodal => (nodal, None, nodal),
        Hydrodynamics::Film => {
            let film = FilmQuadrature::new(&mesh.nodes, &mesh.triangles)
                .map_err(|e| SimError::Setup(format!("film quadrature: {e}")))?;
            let fluid = Stokeslets {
                eps: film.blob(),
                ..nodal
            };
            (fluid, Some(film), nodal)
        }
    })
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
fn min_node_distance(reference: &[Vector3<f64>], x: &[Vector3<f64>], h: f64, par: Par) -> f64 {
    let exclusion2 = (EXCLUSION_OVER_H * h).powi(2);
    let nearest = |i: usize| {
        (i + 1..x.len())
            .filter(|&j| (reference[i] - reference[j]).norm_squared() > exclusion2)
            .map(|j| (x[i] - x[j]).norm_squared())
            .fold(f64::INFINITY, f64::min)
    };
    match kernel(par) {
        Par::Seq => (0..x.len()).map(nearest).fold(f64::INFINITY, f64::min),
        _ => (0..x.len())
            .into_par_iter()
            .map(nearest)
            .reduce(|| f64::INFINITY, f64::min),
    }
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
fn film(mesh: &ShellMesh, x: &[Vector3<f64>]) -> Surface {
    let mut pd = Surface {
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

/// The shell in Stokes flow as the swim driver sees it.
struct FullSwimmer<'a> {
    mesh: &'a ShellMesh,
    stepper: FsiStepper<'a>,
    /// The nodal fluid the flow fields are drawn with.
    flow_fluid: Stokeslets,
    /// Node weights of the material centroid.
    weights: Vec<f64>,
    thickness: f64,
    par: Par,
}

impl FullSwimmer<'_> {
    fn centroid_of(&self, x: &[Vector3<f64>]) -> Vector3<f64> {
        x.iter().zip(&self.weights).map(|(p, w)| p * *w).sum()
    }

    /// The flow at time `t`: the nodes, and the forces they exert on the fluid.
    fn flow_sample(&mut self, drive: &Drive, t: f64) -> FlowSample {
        let x = self.stepper.x.clone();
        FlowSample {
            t,
            centroid: self.centroid_of(&x),
            field: Arc::new(PointForces {
                forces: self.stepper.fluid_forces(&x, &drive.value(t)),
                points: x,
                fluid: self.flow_fluid,
            }),
        }
    }
}

impl Swimmer for FullSwimmer<'_> {
    type Failure = StepFailure;
    type Snapshot = FsiState;

    fn step(&mut self, dt: f64, b: &Vector3<f64>) -> Result<(), StepFailure> {
        self.stepper.step(dt, b)
    }
    fn snapshot(&self) -> FsiState {
        self.stepper.save()
    }
    fn restore(&mut self, s: &FsiState) {
        self.stepper.load(s);
    }
    fn error_estimate(&self) -> Option<f64> {
        self.stepper.error_estimate
    }
    /// The largest rotation of a triangle's edge or normal.
    fn turn_since(&self, before: &FsiState) -> f64 {
        let (before, x) = (before.positions(), &self.stepper.x);
        let frame = |p: &[Vector3<f64>], t: &[usize; 3]| {
            let e = p[t[1]] - p[t[0]];
            (e, e.cross(&(p[t[2]] - p[t[0]])))
        };
        self.mesh
            .triangles
            .iter()
            .map(|t| {
                let ((e0, n0), (e1, n1)) = (frame(before, t), frame(x, t));
                e0.angle(&e1).max(n0.angle(&n1))
            })
            .fold(0.0, f64::max)
    }
    fn centroid(&self) -> Vector3<f64> {
        self.centroid_of(&self.stepper.x)
    }
    fn orientation(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_rotation_matrix(&best_fit_rotation(&self.mesh.nodes, &self.stepper.x))
    }
    fn min_distance(&self) -> f64 {
        min_node_distance(&self.mesh.nodes, &self.stepper.x, self.thickness, self.par)
    }
    fn net_moment(&self) -> Vector3<f64> {
        net_moment(self.mesh, &self.stepper.x)
    }
    fn surface(&self) -> Surface {
        film(self.mesh, &self.stepper.x)
    }
    fn work(&self) -> Work {
        let s = self.stepper.stats;
        Work {
            newton_iterations: s.newton_iterations,
            krylov_iterations: s.krylov_iterations,
            factorizations: s.factorizations,
            line_search_backtracks: s.line_search_backtracks,
        }
    }
}

/// Keeps the flow's sources at `count` evenly spaced instants of the last cycle.
struct FlowFrames {
    every: usize,
    count: usize,
    samples: Vec<FlowSample>,
}

impl SwimObserver<FullSwimmer<'_>> for FlowFrames {
    fn last_cycle_step(&mut self, s: &mut FullSwimmer<'_>, step: usize, t: f64, drive: &Drive) {
        if step.is_multiple_of(self.every) && self.samples.len() < self.count {
            self.samples.push(s.flow_sample(drive, t));
        }
    }
}

/// Swims `design` on `mesh` with the full model.
pub fn swim(
    mesh: &ShellMesh,
    design: &Design,
    s: &FullSettings,
    regimes: crate::sim::metrics::Thresholds,
    run: &RunOptions,
) -> Result<SimOutcome, SimError> {
    let mat = ShellMaterial::of(design);
    let mut asm = ShellAssembly::new(mesh).map_err(|e| SimError::Setup(e.to_string()))?;
    asm.bending = s.bending;
    asm.par = run.par;
    let weights = node_weights(mesh);
    let c0: Vector3<f64> = mesh.nodes.iter().zip(&weights).map(|(p, w)| p * *w).sum();
    let x0: Vec<Vector3<f64>> = mesh
        .nodes
        .iter()
        .map(|p| c0 + run.initial_rotation * (p - c0))
        .collect();
    let (fluid, film, flow_fluid) = hydrodynamics_for(mesh, &x0, design, s, run.par)?;
    let opts = FsiOptions {
        newton_tol: s.swim_newton_tol,
        newton_max_iter: s.swim_newton_max_iter,
        line_search: s.line_search,
        krylov_tol: s.krylov_tol,
        krylov_max_iter: s.krylov_max_iter,
        length: design.length(),
        par: run.par,
    };
    let mut swimmer = FullSwimmer {
        mesh,
        stepper: match SelfContact::of(&s.contact, design, mesh.nodes.clone()) {
            Some(contact) => {
                FsiStepper::new(mesh, mat, asm, fluid, film, opts, x0).with_contact(contact)
            }
            None => FsiStepper::new(mesh, mat, asm, fluid, film, opts, x0),
        },
        flow_fluid,
        weights,
        thickness: design.thickness(),
        par: run.par,
    };
    let controls = Controls {
        steps_per_cycle: s.steps_per_cycle,
        max_step_halvings: s.max_step_halvings,
        max_turn_per_step: s.max_turn_per_step,
        local_error_tol: s.local_error_tol,
        contact_check_every: s.contact_check_every,
        continue_after_contact: s.contact.continue_after_contact,
        frames_per_cycle: s.frames_per_cycle,
        regimes,
    };
    let n = s.steps_per_cycle;
    let mut flow_frames = FlowFrames {
        every: run.flow_frames.map_or(1, |k| (n / k.clamp(1, n)).max(1)),
        count: run.flow_frames.unwrap_or(0),
        samples: Vec::new(),
    };
    let mut out = driver::swim(&mut swimmer, design, run, &controls, &mut flow_frames);
    out.flow_samples = flow_frames.samples;
    if run.flow_at_end && out.status != SimStatus::Diverged {
        let t_end = out.trajectory.last().map_or(0.0, |p| p.t);
        out.final_flow = Some(swimmer.flow_sample(&Drive::new(design, run), t_end));
    }
    Ok(out)
}
