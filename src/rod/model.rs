//! The surrogate as a [`Simulator`]: swimming runs, static deformation, rigid resistance.
use crate::design::Design;
use crate::io::vtk::PolyData;
use crate::numerics::so3::exp;
use crate::rod::assembly::Anchor;
use crate::rod::body::{Bend, RodBody};
use crate::rod::drag::rigid_resistance;
use crate::rod::settings::RodSettings;
use crate::rod::state::RodState;
use crate::rod::statics::solve_static;
use crate::rod::stepper::{StepFailure, Stepper};
use crate::sim::metrics::Thresholds;
use crate::sim::{
    Clamp, DeformOutcome, DeformRequest, Drive, RunOptions, Sample, SimError, SimOutcome,
    Simulator, Tally,
};
use nalgebra::{Matrix6, UnitQuaternion, Vector3};

/// Kirchhoff rod + RFT + hard-magnetic torques.
#[derive(Debug, Clone)]
pub struct RodModel {
    pub settings: RodSettings,
}

/// Ribbon surface of the rod for VTK: one quad per segment, with magnetization and part as cell
/// data.
pub fn surface(body: &RodBody, q: &RodState) -> PolyData {
    let mut pd = PolyData::default();
    let mut mag = Vec::new();
    let mut part = Vec::new();
    for (e, s) in body.segs.iter().enumerate() {
        let half = q.r[e] * Vector3::new(0.0, 0.5 * s.width, 0.0);
        let k = pd.points.len();
        for p in [
            q.x[s.a] - half,
            q.x[s.b] - half,
            q.x[s.b] + half,
            q.x[s.a] + half,
        ] {
            pd.points.push([p.x, p.y, p.z]);
        }
        pd.polygons.push(vec![k, k + 1, k + 2, k + 3]);
        mag.push(s.moment.norm() / (s.l0 * s.width * body.thickness) * 1e-3);
        part.push(s.part as u8 as f64);
    }
    pd.cell_scalars.push(("magnetization_ka_per_m".into(), mag));
    pd.cell_scalars.push(("part".into(), part));
    pd
}

impl RodModel {
    /// Settings from models/surrogate.toml (searched near `near`) with `surrogate.*` overrides.
    pub fn load(near: Option<&std::path::Path>, sets: &[String]) -> Result<Self, SimError> {
        Ok(RodModel {
            settings: RodSettings::load(near, sets)?,
        })
    }

    /// One step of `dt`, retried as 2^m backward-Euler substeps after a failure.
    fn robust_step(
        &self,
        st: &mut Stepper,
        drive: &Drive,
        t0: f64,
        dt: f64,
    ) -> Result<(), StepFailure> {
        let b = drive.value(t0 + dt);
        let err = match st.step(dt, &b, true, None) {
            Ok(()) => return Ok(()),
            Err(e) => e,
        };
        let backup = st.state.clone();
        for m in 1..=self.settings.max_step_halvings {
            st.state = backup.clone();
            st.reset_history();
            let n = 1usize << m;
            let h = dt / n as f64;
            if (1..=n).all(|k| {
                st.step(h, &drive.value(t0 + h * k as f64), false, None)
                    .is_ok()
            }) {
                st.reset_history();
                return Ok(());
            }
        }
        st.state = backup;
        Err(err)
    }
}

/// Clamp of segment `seg` to `frame` at its end node: a bend over half the segment length.
pub fn clamp_anchor(body: &RodBody, seg: usize, frame: nalgebra::Rotation3<f64>) -> Anchor {
    let s = &body.segs[seg];
    Anchor {
        seg,
        frame,
        bend: Bend {
            a: seg,
            b: seg,
            l: 0.5 * s.l0,
            stiff: s.bend,
            psi0: Vector3::zeros(),
        },
    }
}

fn reference_segment(body: &RodBody) -> usize {
    let q = RodState::reference(body, nalgebra::Rotation3::identity());
    let c = q.centroid(body);
    (0..body.segs.len())
        .min_by(|&i, &j| {
            let d = |e: usize| ((q.x[body.segs[e].a] + q.x[body.segs[e].b]) * 0.5 - c).norm();
            d(i).total_cmp(&d(j))
        })
        .unwrap_or(0)
}

impl Simulator for RodModel {
    fn name(&self) -> &'static str {
        "surrogate"
    }

    fn thresholds(&self) -> Thresholds {
        Thresholds {
            steady_rel: self.settings.steady_rel_tol,
            steady_abs: self.settings.steady_abs_tol,
            floppy_blpc: self.settings.floppy_blpc,
            floppy_max_lag_deg: self.settings.floppy_max_lag_deg,
        }
    }

    fn simulate(&self, design: &Design, run: &RunOptions) -> Result<SimOutcome, SimError> {
        let body = RodBody::new(design, &self.settings);
        let s = &self.settings;
        let drive = Drive::new(design, run);
        let mut st = Stepper::new(
            &body,
            RodState::reference(&body, run.initial_rotation),
            s.newton_tol,
            s.newton_max_iter,
        )
        .map_err(|e| SimError::Setup(format!("{e:?}")))?;
        let n = s.steps_per_cycle;
        let dt = design.period() / n as f64;
        let h = body.thickness;
        let ref_seg = reference_segment(&body);
        let frame_every = (n / s.frames_per_cycle).max(1);
        let sample = |t: f64, q: &RodState| {
            let c = q.centroid(&body);
            let o = UnitQuaternion::from_rotation_matrix(&q.r[ref_seg]);
            Sample {
                t,
                centroid: [c.x, c.y, c.z],
                orientation: [o.w, o.i, o.j, o.k],
            }
        };
        let mut trajectory = vec![sample(0.0, &st.state)];
        let mut frames = Vec::new();
        if run.record_frames {
            frames.push((0.0, surface(&body, &st.state)));
        }
        let mut tally = Tally::new(trajectory[0].centroid[0], st.state.min_clearance(&body));
        let mut iterations = 0usize;
        let mut steps = 0usize;
        'cycles: for cycle in 0..run.cycles {
            for i in 0..n {
                let t0 = (cycle * n + i) as f64 * dt;
                let t = t0 + dt;
                if let Err(e) = self.robust_step(&mut st, &drive, t0, dt) {
                    tally.diverged((cycle + 1, t), format!("{e:?}"));
                    break 'cycles;
                }
                steps += 1;
                iterations += st.last_iterations;
                trajectory.push(sample(t, &st.state));
                if run.record_frames && (i + 1) % frame_every == 0 {
                    frames.push((t, surface(&body, &st.state)));
                }
                if ((i + 1) % s.contact_check_every == 0 || i + 1 == n)
                    && tally.contact(st.state.min_clearance(&body), h, (cycle + 1, t))
                {
                    break 'cycles;
                }
                if cycle + 1 == run.cycles {
                    tally.alignment(&st.state.net_moment(&body), &drive.value(t));
                }
            }
            tally.cycle_end(st.state.centroid(&body).x);
        }
        let (metrics, status, at, detail) = tally.finish(
            h,
            design.l_bar(),
            design.frequency(),
            run.cycles,
            self.thresholds(),
        );
        Ok(SimOutcome {
            status,
            status_at: at,
            status_detail: detail,
            metrics,
            steps,
            mean_newton_iterations: iterations as f64 / steps.max(1) as f64,
            trajectory,
            frames,
            flow: Vec::new(),
            flow_samples: Vec::new(),
            mean_krylov_iterations: 0.0,
            factorizations: 0,
        })
    }

    fn deform(&self, design: &Design, req: &DeformRequest) -> Result<DeformOutcome, SimError> {
        let body = RodBody::new(design, &self.settings);
        let (clamped, tips, sign) = match req.clamp {
            Clamp::S0 => (&body.ends.0, &body.ends.1, 1.0),
            Clamp::S1 => (&body.ends.1, &body.ends.0, -1.0),
        };
        let (clamp_node, _) = clamped[0];
        let (tip_node, tip_seg) = tips[tips.len() / 2];
        let u = Vector3::x() * sign;
        let phi = req.angle_deg.to_radians();
        let b = (u * phi.cos() + Vector3::z() * phi.sin()) * (req.field_mt * 1e-3);
        // Start from the straight strip tilted by 1e-6 rad about the clamp, so that an unstable
        // straight equilibrium (antiparallel field beyond buckling) is left.
        let q0 = RodState::reference(&body, nalgebra::Rotation3::identity());
        let tilt = exp(&(Vector3::y() * (-1e-6 * sign)));
        let origin = q0.x[clamp_node];
        let mut q = RodState {
            x: q0.x.iter().map(|x| origin + tilt * (x - origin)).collect(),
            r: q0.r.iter().map(|r| tilt * r).collect(),
        };
        let mut fixed = Vec::new();
        let mut anchors = Vec::new();
        for &(node, seg) in clamped {
            q.x[node] = q0.x[node];
            fixed.push(node);
            anchors.push(clamp_anchor(&body, seg, q0.r[seg]));
        }
        // Quasi-static loading: ramp the field in steps of the load parameter of at most 0.5, so
        // that the solution follows the branch connected to the straight strip (and snaps where
        // that branch ends), as a slowly increased field would.
        let q_load = design.load_parameter(req.field_mt);
        let ramps = ((q_load / 0.5).ceil() as usize).clamp(1, 400);
        let mut iterations = 0;
        let mut eq = None;
        for k in 1..=ramps {
            let bk = b * (k as f64 / ramps as f64);
            let step = solve_static(
                &body,
                q.clone(),
                &fixed,
                anchors.clone(),
                &bk,
                self.settings.newton_tol,
                2000,
            )
            .map_err(SimError::Setup)?;
            iterations += step.iterations;
            q = step.state.clone();
            let done = !step.converged || k == ramps;
            eq = Some(step);
            if done {
                break;
            }
        }
        let mut eq = eq.expect("at least one load step");
        eq.iterations = iterations;
        let d = (eq.state.x[tip_node] - eq.state.x[clamp_node]) / body.length;
        let t = eq.state.r[tip_seg] * Vector3::x() * sign;
        Ok(DeformOutcome {
            tip_x_over_l: d.dot(&u),
            tip_y_over_l: d.y,
            tip_z_over_l: d.z,
            tip_angle_deg: t.z.atan2(t.dot(&u)).to_degrees(),
            status: if eq.converged {
                "converged"
            } else {
                "not_converged"
            },
            iterations: eq.iterations,
            surface: surface(&body, &eq.state),
        })
    }

    fn resistance(&self, design: &Design) -> Result<Matrix6<f64>, SimError> {
        let body = RodBody::new(design, &self.settings);
        let q = RodState::reference(&body, nalgebra::Rotation3::identity());
        Ok(rigid_resistance(&body, &q, &q.centroid(&body)))
    }
}
