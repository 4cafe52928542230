//! The surrogate as a [`Simulator`]: swimming runs, static deformation, rigid resistance.
use crate::design::Design;
use crate::numerics::so3::exp;
use crate::rod::assembly::Anchor;
use crate::rod::body::{Bend, RodBody};
use crate::rod::drag::rigid_resistance;
use crate::rod::film_drag::FilmDrag;
use crate::rod::settings::{RodHydrodynamics, RodSettings};
use crate::rod::state::RodState;
use crate::rod::statics::solve_static;
use crate::rod::stepper::{History, StepFailure, Stepper};
use crate::sim::Imperfection;
use crate::sim::Surface;
use crate::sim::contact::SelfContact;
use crate::sim::driver::{Controls, Swimmer, Work, load_ramp, swim};
use crate::sim::metrics::Thresholds;
use crate::sim::{
    Clamp, DeformOutcome, DeformRequest, DeformStatus, RunOptions, SimError, SimOutcome, Simulator,
};
use nalgebra::{Matrix6, UnitQuaternion, Vector3};

/// Kirchhoff rod + RFT + hard-magnetic torques.
#[derive(Debug, Clone)]
pub struct RodModel {
    pub settings: RodSettings,
    /// Regime thresholds (models/regimes.toml).
    pub regimes: Thresholds,
    /// The fabricated film's imperfection, applied to every swimming run
    /// (models/imperfection.toml).
    pub imperfection: Imperfection,
}

/// Ribbon surface of the rod for VTK: one quad per segment, with magnetization and part as cell
/// data.
pub fn surface(body: &RodBody, q: &RodState) -> Surface {
    let mut pd = Surface::default();
    let mut mag = Vec::new();
    let mut part = Vec::new();
    for (e, s) in body.segs.iter().enumerate() {
        let k = pd.points.len();
        for p in q.mid_surface(body, e) {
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
            trapezoidal: s.trapezoidal,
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

/// The rod's stepper as the swim driver sees it.
struct RodSwimmer<'a> {
    body: &'a RodBody,
    stepper: Stepper<'a>,
    /// The segment whose frame is the body's orientation (the one nearest the centroid).
    ref_seg: usize,
    /// Newton iterations of the accepted steps (the last substep of a retried one).
    newton_iterations: usize,
}

impl Swimmer for RodSwimmer<'_> {
    type Failure = StepFailure;
    type Snapshot = (RodState, History);

    fn step(&mut self, dt: f64, b: &Vector3<f64>) -> Result<(), StepFailure> {
        self.stepper.step(dt, b, true, None)
    }
    fn snapshot(&self) -> Self::Snapshot {
        (self.stepper.state.clone(), self.stepper.history.clone())
    }
    fn restore(&mut self, (state, history): &Self::Snapshot) {
        self.stepper.state = state.clone();
        self.stepper.history = history.clone();
    }
    /// The largest rotation of a segment frame.
    fn turn_since(&self, (before, _): &Self::Snapshot) -> f64 {
        before
            .r
            .iter()
            .zip(&self.stepper.state.r)
            .map(|(a, b)| (a.transpose() * b).angle())
            .fold(0.0, f64::max)
    }
    fn error_estimate(&self) -> Option<f64> {
        self.stepper.error_estimate
    }
    fn accepted(&mut self) {
        self.newton_iterations += self.stepper.last_iterations;
    }
    fn centroid(&self) -> Vector3<f64> {
        self.stepper.state.centroid(self.body)
    }
    fn orientation(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_rotation_matrix(&self.stepper.state.r[self.ref_seg])
    }
    fn min_distance(&self) -> f64 {
        self.stepper.state.min_clearance(self.body)
    }
    fn net_moment(&self) -> Vector3<f64> {
        self.stepper.state.net_moment(self.body)
    }
    fn surface(&self) -> Surface {
        surface(self.body, &self.stepper.state)
    }
    fn work(&self) -> Work {
        Work {
            newton_iterations: self.newton_iterations,
            ..Work::default()
        }
    }
}

impl RodModel {
    /// The film hydrodynamics of `design` on `body`, if the settings ask for them.
    fn film(&self, design: &Design, body: &RodBody) -> Result<Option<FilmDrag>, SimError> {
        match self.settings.hydrodynamics {
            RodHydrodynamics::Rft => Ok(None),
            RodHydrodynamics::Film => {
                FilmDrag::new(design, body, self.settings.film_element_over_l)
                    .map(Some)
                    .map_err(|e| {
                        SimError::Input(crate::error::InputError::invalid(
                            "surrogate.film_element_over_l",
                            e,
                        ))
                    })
            }
        }
    }
}

impl Simulator for RodModel {
    fn name(&self) -> &'static str {
        "surrogate"
    }

    fn thresholds(&self) -> Thresholds {
        self.regimes
    }

    fn simulate(&self, design: &Design, run: &RunOptions) -> Result<SimOutcome, SimError> {
        let design = &self.imperfection.apply(design);
        let body = RodBody::new(design, &self.settings);
        let s = &self.settings;
        let mut stepper = Stepper::new(
            &body,
            RodState::reference(&body, run.initial_rotation),
            s.newton_tol,
            s.newton_max_iter,
        )
        .map_err(|e| SimError::Setup(format!("{e:?}")))?;
        let film = self.film(design, &body)?;
        if let Some(film) = &film {
            stepper = stepper.with_film(film);
        }
        let reference = RodState::reference(&body, nalgebra::Rotation3::identity()).x;
        if let Some(contact) = SelfContact::of(&s.contact, design, reference) {
            stepper = stepper.with_contact(contact);
        }
        let mut swimmer = RodSwimmer {
            ref_seg: reference_segment(&body),
            body: &body,
            stepper,
            newton_iterations: 0,
        };
        let controls = Controls {
            steps_per_cycle: s.steps_per_cycle,
            max_step_halvings: s.max_step_halvings,
            max_turn_per_step: s.max_turn_per_step,
            local_error_tol: s.local_error_tol,
            contact_check_every: s.contact_check_every,
            continue_after_contact: s.contact.continue_after_contact,
            frames_per_cycle: s.frames_per_cycle,
            regimes: self.regimes,
        };
        Ok(swim(&mut swimmer, design, run, &controls, &mut ()))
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
        let (converged, iterations) = load_ramp(
            design.load_parameter(req.field_mt),
            self.settings.max_load_step,
            |fraction| {
                let step = solve_static(
                    &body,
                    q.clone(),
                    &fixed,
                    anchors.clone(),
                    &(b * fraction),
                    self.settings.newton_tol,
                    2000,
                )
                .map_err(SimError::Setup)?;
                q = step.state;
                Ok((step.converged, step.iterations))
            },
        )?;
        let d = (q.x[tip_node] - q.x[clamp_node]) / body.length;
        let t = q.r[tip_seg] * Vector3::x() * sign;
        Ok(DeformOutcome {
            tip_x_over_l: d.dot(&u),
            tip_y_over_l: d.y,
            tip_z_over_l: d.z,
            tip_angle_deg: t.z.atan2(t.dot(&u)).to_degrees(),
            status: DeformStatus::from_converged(converged),
            iterations,
            surface: surface(&body, &q),
        })
    }

    fn resistance(&self, design: &Design) -> Result<Matrix6<f64>, SimError> {
        let body = RodBody::new(design, &self.settings);
        let q = RodState::reference(&body, nalgebra::Rotation3::identity());
        let center = q.centroid(&body);
        match self.film(design, &body)? {
            Some(film) => film.rigid_resistance(&q, &center).map_err(SimError::Setup),
            None => Ok(rigid_resistance(&body, &q, &center)),
        }
    }
}
