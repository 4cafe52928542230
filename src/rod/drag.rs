//! # Resistive-force theory for a flat ribbon
//!
//! Force per unit length on a segment moving with velocity v and spinning with ω about its
//! tangent t (width direction d_y, film normal d_z):
//!
//! f = −(ζ∥ t tᵀ + ζ_w d_y d_yᵀ + ζ_b d_z d_zᵀ) v,   τ = −ζ_r (ω·t) t.
//!
//! Coefficients (the rule in models/surrogate.toml, each with a calibration factor):
//! - slender-body theory of a body of length L and cross-section radius r (prolate-spheroid
//!   limits, Batchelor 1970 J. Fluid Mech. 44, 419; Lauga & Powers 2009 Rep. Prog. Phys. 72,
//!   096601): ζ∥ = 2πμ/(ln(L/r) − ½), ζ⊥ = 4πμ/(ln(L/r) + ½);
//! - a flat ribbon of width w behaves at leading order as a rod of equivalent radius r = w/4
//!   (Batchelor 1970, the equivalent radius (a + b)/2 of an elliptic section with b → 0; Koens &
//!   Lauga 2016 Phys. Fluids 28, 013101); broadside motion drags more than edgewise motion, which we
//!   carry in the O(1) constants c_b < c_w (defaults ½ ∓ ½, our reading of the elliptic-section
//!   correction (a − b)/(2(a + b)); compared with the full model by `magswim resistance --compare`);
//! - spin about the tangent: ζ_r = π μ (w² + h²)/2, the torque per length 2πμΩ(a² + b²) on an
//!   elliptic cylinder of semi-axes a = w/2, b = h/2 in 2-D Stokes flow (reduces to 4πμa²Ω for a
//!   circle; the flat-plate value is our reading, compared with the full model likewise);
//! - twisted ribbon: a centreline model does not see the chirality of a ribbon twisted at rate τ
//!   about its tangent. Resolving the width into parallel RFT filaments at offsets y (tangent
//!   t + yτ d_z, broadside velocity ωy d_z when spinning) gives, per unit length, the coupling
//!   f·t = χ ω and τ_t = χ (v·t) with χ = (ζ_b − ζ∥) τ w²/12 (our derivation; symmetric, as the
//!   reciprocal theorem requires). With it a field- or drag-twisted ribbon propels itself.
use crate::design::Design;
use crate::numerics::so3::inv_left_jacobian;
use crate::rod::body::RodBody;
use crate::rod::settings::DragSettings;
use crate::rod::state::RodState;
use nalgebra::{Matrix3, Matrix6, Vector3};
use std::f64::consts::PI;

/// Per-unit-length resistance coefficients of one segment [Pa·s] and ζ_r [Pa·s·m²].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragCoefficients {
    /// Tangential ζ∥.
    pub parallel: f64,
    /// In-plane normal (along the width) ζ_w.
    pub edgewise: f64,
    /// Out-of-plane normal (along the film normal) ζ_b.
    pub broadside: f64,
    /// Spin about the tangent ζ_r.
    pub twist: f64,
    /// Factor of the twisted-ribbon coupling: (ζ_b − ζ∥) × chiral_factor [Pa·s].
    pub chiral: f64,
}

impl DragCoefficients {
    /// The ribbon rule for a body of length `body_length`, local width `w`, thickness `h`,
    /// viscosity `mu`.
    pub fn ribbon(s: &DragSettings, body_length: f64, w: f64, h: f64, mu: f64) -> Self {
        let log = (body_length / (s.equivalent_radius * w))
            .ln()
            .max(s.min_log);
        let positive = |c: f64| (log + c).max(s.min_log);
        DragCoefficients {
            parallel: s.parallel_factor * 2.0 * PI * mu / positive(s.parallel_constant),
            edgewise: s.edgewise_factor * 4.0 * PI * mu / positive(s.edgewise_constant),
            broadside: s.broadside_factor * 4.0 * PI * mu / positive(s.broadside_constant),
            twist: s.twist_factor * PI * mu * (w * w + h * h) / 2.0,
            chiral: 0.0,
        }
        .with_chiral(s.chiral_factor)
    }

    fn with_chiral(mut self, factor: f64) -> Self {
        self.chiral = factor * (self.broadside - self.parallel);
        self
    }
}

/// The drag length ℓ_ω = (E I/(ζ_b ω))^{1/4} of `design` [m]: the length over which a bending
/// wave driven at ω = 2π f decays along a film of bending stiffness E I = E W h³/12 in the
/// broadside drag ζ_b of the ribbon rule (Wiggins & Goldstein 1998, Phys. Rev. Lett. 80, 3879;
/// Lauga & Powers 2009, §4). L/ℓ_ω is the sperm number; at fixed area it grows as
/// (L/W)^{5/8}, so a slender film carries many decaying waves along its length.
pub fn drag_length(s: &DragSettings, design: &Design) -> f64 {
    let (l, w, h) = (design.length(), design.width(), design.thickness());
    let zeta = DragCoefficients::ribbon(s, l, w, h, design.viscosity()).broadside;
    let ei = design.youngs_modulus() * w * h.powi(3) / 12.0;
    (ei / (zeta * 2.0 * PI * design.frequency())).powf(0.25)
}

/// Drag of one segment in a given frame, for midpoint velocity v and angular velocity ω:
/// f = −(T v + κ (t·ω) t),  τ = −(ζ_r l0 (t·ω) + κ (t·v)) t.
pub struct SegmentDrag {
    /// l0 (ζ∥ t tᵀ + ζ_w d_y d_yᵀ + ζ_b d_z d_zᵀ) [N·s/m].
    pub tensor: Matrix3<f64>,
    /// Tangent t.
    pub t: Vector3<f64>,
    /// Spin resistance l0 ζ_r [N·m·s].
    pub spin: f64,
    /// Twisted-ribbon coupling κ = −l0 χ [N·s].
    pub chiral: f64,
}

impl SegmentDrag {
    /// Fluid force and spin torque on the segment for midpoint velocity `v` and rotation `w`.
    pub fn load(&self, v: &Vector3<f64>, w: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let (tv, tw) = (self.t.dot(v), self.t.dot(w));
        (
            -(self.tensor * v + self.t * (self.chiral * tw)),
            -(self.t * (self.spin * tw + self.chiral * tv)),
        )
    }
}

/// The drag of one segment linearised for a Newton step of an implicit scheme whose velocities
/// are v = c1 (x − xₙ) + … and spin rates ω = c1 θ + … (θ = log(R Rₙᵀ)): the load, and the
/// derivatives of minus the load (so that they add to the stiffness) with respect to each of the
/// two nodes' positions and to the segment's rotation increment.
#[derive(Debug, Clone, Copy)]
pub struct LinearizedDrag {
    /// Fluid force on the segment [N], half on each node.
    pub force: Vector3<f64>,
    /// Fluid torque on the segment [N·m].
    pub torque: Vector3<f64>,
    /// −∂(force on a node)/∂(position of a node) (either node, either node).
    pub node_node: Matrix3<f64>,
    /// −∂(force on a node)/∂(rotation increment).
    pub node_seg: Matrix3<f64>,
    /// −∂(torque)/∂(position of a node).
    pub seg_node: Matrix3<f64>,
    /// −∂(torque)/∂(rotation increment).
    pub seg_seg: Matrix3<f64>,
}

impl SegmentDrag {
    /// Linearises the drag at midpoint velocity `v`, spin rate `w` and rotation increment
    /// `theta`, with `c1` the scheme's weight of the current step (1/Δt or 3/(2Δt)).
    pub fn linearize(
        &self,
        v: &Vector3<f64>,
        w: &Vector3<f64>,
        theta: &Vector3<f64>,
        c1: f64,
    ) -> LinearizedDrag {
        let (force, torque) = self.load(v, w);
        let tt = self.t * self.t.transpose();
        let dw = inv_left_jacobian(theta) * c1; // ∂ω/∂δφ
        LinearizedDrag {
            force,
            torque,
            node_node: self.tensor * (0.25 * c1),
            node_seg: tt * dw * (0.5 * self.chiral),
            seg_node: tt * (0.5 * c1 * self.chiral),
            seg_seg: tt * dw * self.spin,
        }
    }
}

/// Twist rate τ of each segment [1/m]: the mean of its bends' twist ψ_x / l.
fn twist_rates(body: &RodBody, state: &RodState) -> Vec<f64> {
    let mut sum = vec![0.0; body.segs.len()];
    let mut count = vec![0usize; body.segs.len()];
    for b in &body.bends {
        let psi = crate::numerics::so3::log(&(state.r[b.a].transpose() * state.r[b.b]));
        for e in [b.a, b.b] {
            sum[e] += psi.x / b.l;
            count[e] += 1;
        }
    }
    sum.iter()
        .zip(&count)
        .map(|(s, &c)| if c > 0 { s / c as f64 } else { 0.0 })
        .collect()
}

/// The drag operator of every segment of `body` in the frames of `state`.
pub fn segment_drag(body: &RodBody, state: &RodState) -> Vec<SegmentDrag> {
    let tau = twist_rates(body, state);
    body.segs
        .iter()
        .zip(&state.r)
        .zip(&tau)
        .map(|((s, r), tau)| {
            let m = r.matrix();
            let (t, dy, dz) = (
                m.column(0).into_owned(),
                m.column(1).into_owned(),
                m.column(2).into_owned(),
            );
            let c = &s.drag;
            SegmentDrag {
                tensor: (t * t.transpose() * c.parallel
                    + dy * dy.transpose() * c.edgewise
                    + dz * dz.transpose() * c.broadside)
                    * s.l0,
                t,
                spin: c.twist * s.l0,
                chiral: -c.chiral * tau * s.width * s.width / 12.0 * s.l0,
            }
        })
        .collect()
}

/// 6×6 resistance R of the body moving rigidly in `state`: (F, T about `center`) = −R (U, Ω),
/// with midpoint quadrature on each segment [SI].
pub fn rigid_resistance(body: &RodBody, state: &RodState, center: &Vector3<f64>) -> Matrix6<f64> {
    let drag = segment_drag(body, state);
    let mut r = Matrix6::zeros();
    for col in 0..6 {
        let mut u = Vector3::zeros();
        let mut w = Vector3::zeros();
        if col < 3 {
            u[col] = 1.0
        } else {
            w[col - 3] = 1.0
        }
        let (mut f, mut t) = (Vector3::zeros(), Vector3::zeros());
        for (s, d) in body.segs.iter().zip(&drag) {
            let mid = (state.x[s.a] + state.x[s.b]) * 0.5 - center;
            let (fe, te) = d.load(&(u + w.cross(&mid)), &w);
            f += fe;
            t += mid.cross(&fe) + te;
        }
        for k in 0..3 {
            r[(k, col)] = -f[k];
            r[(k + 3, col)] = -t[k];
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rule() -> DragSettings {
        DragSettings {
            equivalent_radius: 0.25,
            parallel_constant: -0.5,
            edgewise_constant: 1.0,
            broadside_constant: 0.0,
            parallel_factor: 1.0,
            edgewise_factor: 1.0,
            broadside_factor: 1.0,
            twist_factor: 1.0,
            chiral_factor: 1.0,
            min_log: 0.5,
        }
    }

    #[test]
    fn slender_ribbon_ordering_and_limits() {
        let c = DragCoefficients::ribbon(&rule(), 5e-3, 0.625e-3, 0.185e-3, 1.0);
        // ln(L/r) = ln(32): broadside > edgewise > parallel, and ζ⊥/ζ∥ tends to 2 as L/w grows.
        assert!(c.broadside > c.edgewise && c.edgewise > c.parallel);
        let log = 32f64.ln();
        assert!((c.parallel - 2.0 * PI / (log - 0.5)).abs() < 1e-12);
        let slender = DragCoefficients::ribbon(&rule(), 1.0, 1e-9, 0.0, 1.0);
        assert!((slender.broadside / slender.parallel - 2.0).abs() < 0.1);
    }
}
