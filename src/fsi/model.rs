//! The full-order model as a [`Simulator`]: the shell's statics (deform), its rigid resistance
//! and free swimming in Stokes flow ([`crate::fsi`]).
use crate::design::Design;
use crate::fsi::run::hydrodynamics_for;
use crate::fsi::settings::FullSettings;
use crate::numerics::parallel::all_threads;
use crate::shell::assembly::ShellAssembly;
use crate::shell::element::ShellMaterial;
use crate::shell::mesh::{ShellMesh, mesh_design};
use crate::shell::statics::solve_static;
use crate::sim::Imperfection;
use crate::sim::Surface;
use crate::sim::driver::load_ramp;
use crate::sim::metrics::Thresholds;
use crate::sim::{
    Clamp, DeformOutcome, DeformRequest, DeformStatus, RunOptions, SimError, SimOutcome, Simulator,
};
use nalgebra::{Matrix6, Vector3};

/// Thin shell of constant-strain triangles with discrete-shell bending and hard-magnetic loads.
#[derive(Debug, Clone)]
pub struct FullModel {
    pub settings: FullSettings,
    /// Regime thresholds (models/regimes.toml).
    pub regimes: Thresholds,
    /// The fabricated film's imperfection, applied to every swimming run
    /// (models/imperfection.toml).
    pub imperfection: Imperfection,
}

impl FullModel {
    /// The mesh of `design` at the configured element size.
    pub fn mesh(&self, design: &Design) -> Result<ShellMesh, SimError> {
        mesh_design(design, self.settings.element_size_over_l * design.length()).map_err(|e| {
            SimError::Input(crate::error::InputError::invalid(
                "full.element_size_over_l",
                e.to_string(),
            ))
        })
    }
}

/// The deformed mesh for VTK: displacement, strain-energy density [J/m³] and magnetization.
fn surface(mesh: &ShellMesh, energies: &[f64], x: &[Vector3<f64>]) -> Surface {
    let disp = x
        .iter()
        .zip(&mesh.nodes)
        .map(|(a, b)| {
            let d = a - b;
            [d.x, d.y, d.z]
        })
        .collect();
    let mut pd = Surface {
        points: x.iter().map(|p| [p.x, p.y, p.z]).collect(),
        polygons: mesh.triangles.iter().map(|t| t.to_vec()).collect(),
        ..Default::default()
    };
    pd.point_vectors.push(("displacement".into(), disp));
    let energy_density = energies
        .iter()
        .enumerate()
        .map(|(t, e)| e / (mesh.triangle_area(t) * mesh.thickness))
        .collect();
    pd.cell_scalars
        .push(("strain_energy_density".into(), energy_density));
    pd.cell_scalars.push((
        "magnetization_ka_per_m".into(),
        mesh.magnetization.iter().map(|m| m.norm() * 1e-3).collect(),
    ));
    pd
}

impl Simulator for FullModel {
    fn name(&self) -> &'static str {
        "full"
    }

    fn thresholds(&self) -> Thresholds {
        self.regimes
    }

    /// Free swimming in Stokes flow (src/fsi) of the design as fabricated.
    fn simulate(&self, design: &Design, run: &RunOptions) -> Result<SimOutcome, SimError> {
        let design = &self.imperfection.apply(design);
        crate::fsi::run::swim(
            &self.mesh(design)?,
            design,
            &self.settings,
            self.regimes,
            run,
        )
    }

    /// Rigid resistance of the undeformed film with the hydrodynamics and wall of the swimming
    /// runs (src/stokes), about the centroid of its nodes.
    fn resistance(&self, design: &Design) -> Result<Matrix6<f64>, SimError> {
        let mesh = self.mesh(design)?;
        let center = mesh.nodes.iter().sum::<Vector3<f64>>() / mesh.nodes.len() as f64;
        let (fluid, film, _) =
            hydrodynamics_for(&mesh, &mesh.nodes, design, &self.settings, all_threads())?;
        match film {
            Some(film) => Ok(film.rigid_resistance(&fluid, &mesh.nodes, &center)),
            None => fluid
                .rigid_resistance(&mesh.nodes, &center)
                .map_err(|e| SimError::Setup(e.to_string())),
        }
    }

    fn deform(&self, design: &Design, req: &DeformRequest) -> Result<DeformOutcome, SimError> {
        let mat = ShellMaterial::of(design);
        let l = design.length();
        let (x_clamp, x_tip, sign) = match req.clamp {
            Clamp::S0 => (0.0, l, 1.0),
            Clamp::S1 => (l, 0.0, -1.0),
        };
        let (mesh, held) = self.mesh(design)?.clamped(design, x_clamp);
        let mut asm = ShellAssembly::new(&mesh).map_err(|e| SimError::Setup(e.to_string()))?;
        asm.bending = self.settings.bending;
        asm.fixed = held;
        let u = Vector3::x() * sign;
        let phi = req.angle_deg.to_radians();
        let b = (u * phi.cos() + Vector3::z() * phi.sin()) * (req.field_mt * 1e-3);
        // A 1e-6 rad tilt of the free part about the clamp lets an unstable straight state go.
        let mut x: Vec<Vector3<f64>> = mesh
            .nodes
            .iter()
            .zip(&asm.fixed)
            .map(|(p, &f)| {
                if f {
                    *p
                } else {
                    p + Vector3::z() * (1e-6 * (p.x - x_clamp).abs())
                }
            })
            .collect();
        let (converged, iterations) = load_ramp(
            design.load_parameter(req.field_mt),
            self.settings.max_load_step,
            |fraction| {
                let eq = solve_static(
                    &mesh,
                    &mat,
                    &mut asm,
                    std::mem::take(&mut x),
                    &(b * fraction),
                    l,
                    self.settings.newton_tol,
                    self.settings.newton_max_iter,
                )
                .map_err(SimError::Setup)?;
                x = eq.x;
                Ok((eq.converged, eq.iterations))
            },
        )?;
        // Tip: mean of the end row; tangent from the row one element before it.
        let row = |x_ref: f64, tol: f64| -> Vector3<f64> {
            let sel: Vec<usize> = (0..mesh.nodes.len())
                .filter(|&i| (mesh.nodes[i].x - x_ref).abs() <= tol)
                .collect();
            sel.iter().map(|&i| x[i]).sum::<Vector3<f64>>() / sel.len().max(1) as f64
        };
        // The held nodes stay put, so the clamp is where the reference put it.
        let clamp_point = Vector3::x() * x_clamp;
        let tip = row(x_tip, 1e-9 * l);
        let before_tip = mesh
            .nodes
            .iter()
            .map(|p| p.x)
            .filter(|x| (x - x_tip).abs() > 1e-9 * l)
            .min_by(|a, b| (a - x_tip).abs().total_cmp(&(b - x_tip).abs()))
            .unwrap_or(x_clamp);
        let before = row(before_tip, 1e-9 * l);
        let d = (tip - clamp_point) / l;
        let t = tip - before;
        Ok(DeformOutcome {
            tip_x_over_l: d.dot(&u),
            tip_y_over_l: d.y,
            tip_z_over_l: d.z,
            tip_angle_deg: t.z.atan2(t.dot(&u)).to_degrees(),
            status: DeformStatus::from_converged(converged),
            iterations,
            surface: surface(&mesh, &asm.triangle_energies(&mesh, &mat, &x), &x),
        })
    }
}
