//! # Film hydrodynamics for the rod: the full model's single layer on a coarse mesh it carries
//!
//! Resistive-force theory ([`crate::rod::drag`]) sees neither the width of a film nor the
//! interaction between its parts. Here the outline is meshed coarsely (elements
//! `film_element_over_l` · L long and [`ACROSS_OVER_ALONG`] times that wide, but at least
//! [`MIN_ACROSS`] across every part and at most [`MAX_ASPECT`] times longer than wide) and every
//! mesh node p is carried rigidly by the rod
//! segment e whose reference span holds it, at fraction λ from its node a to its node b and
//! lateral offset y. A segment's frame is the cross-section's at its midpoint, so the node's
//! cross-section turns with the frames of the two segments whose midpoints bracket it, e and
//! f = e ∓ 1 (e alone at a free end), interpolated with weight μ of f:
//!
//! x_p = (1 − λ) x_a + λ x_b + d_p,   d_p = exp(μ log(R_f R_eᵀ)) R_e (0, y, 0),
//! u_p = (1 − λ) ẋ_a + λ ẋ_b + ((1 − μ) ω_e + μ ω_f) × d_p
//!
//! (the rate to first order in the frames' relative turn): u = K v, with v the rod's rates (ẋ
//! per node, ω per segment). Without the interpolation a ribbon twisted by τ carries its
//! cross-sections half a segment out of phase, and a rigid helicoid's coupling of rotation and
//! translation came out 10–15 % low. The film's
//! single layer ([`crate::stokes::film`]: edge-enriched collocation, the full model's default)
//! gives the nodal forces the film exerts on the fluid for nodal velocities u, F = G M⁻¹ u, and
//! by virtual work the rod feels the generalized drag −R v with R = Kᵀ G M⁻¹ K (symmetric and
//! positive up to quadrature error, by the reciprocal theorem). R is formed at the predictor of
//! each step, as the RFT operator is (reusing it over several steps, turned with the body, lags
//! the stroke: blpc of the carangiform fell 7 % when it was reused while the shape moved by less
//! than 0.005 L). Only the rod blocks that carry a mesh node feel the fluid.
use crate::design::{Design, Outline};
use crate::numerics::dense::DenseLu;
use crate::numerics::parallel::Par;
use crate::numerics::so3::{exp, hat, log};
use crate::rod::body::RodBody;
use crate::rod::state::RodState;
use crate::shell::mesh::{Grading, mesh_graded};
use crate::stokes::Stokeslets;
use crate::stokes::film::FilmQuadrature;
use faer::Mat;
use faer::dyn_stack::{MemBuffer, MemStack};
use nalgebra::{Matrix6, Vector3};

/// Elements across every part of the carried mesh, at the least: the edge weighting of the
/// single layer carries the density's edge singularity, so two elements resolve the flow
/// across a part (`magswim resistance --compare`, tests below).
pub const MIN_ACROSS: f64 = 2.0;
/// Largest length of an element of the carried mesh over its width: a slender ribbon needs
/// few elements along its length at the resolution of its width.
pub const MAX_ASPECT: f64 = 8.0;
/// Element width across the carried mesh over its length along: a stroke bends and twists the
/// film along its length, while across it the cross-section stays straight. Against a square
/// mesh of the same length it moves the carangiform's rigid resistances by under 1.5 % and its
/// blpc by 0.2 %, at half the nodes.
pub const ACROSS_OVER_ALONG: f64 = 2.0;

/// Gauss points per direction of the carried mesh's Duffy rules, where the integrand is singular
/// and where it is smooth (the full model's are 10 and 5): on meshes this coarse every rigid
/// resistance of the five outlines moves by less than 0.2 % and blpc by less than 0.1 %.
pub const ORDERS: (usize, usize) = (6, 4);

/// Where a mesh node sits on the rod.
#[derive(Debug, Clone, Copy)]
struct Attachment {
    a: usize,
    b: usize,
    lambda: f64,
    y: f64,
    /// The bracketing segments e, f and the weight μ of f.
    frames: (usize, usize, f64),
}

impl Attachment {
    /// d_p in state `q`.
    fn offset(&self, q: &RodState) -> Vector3<f64> {
        let (e, f, mu) = self.frames;
        let turn = exp(&(log(&(q.r[f] * q.r[e].transpose())) * mu));
        turn * q.r[e] * Vector3::new(0.0, self.y, 0.0)
    }
}

/// Workspace of [`FilmDrag::resistance`]: the collocation matrix, its LU, the kinematics K and
/// M⁻¹ K.
pub struct FilmWork {
    mt: Mat<f64>,
    lu: DenseLu,
    mem: MemBuffer,
    k: Mat<f64>,
    c: Mat<f64>,
}

/// The carried mesh and its single-layer quadrature.
#[derive(Debug)]
pub struct FilmDrag {
    quad: FilmQuadrature,
    attach: Vec<Attachment>,
    fluid: Stokeslets,
    n_nodes: usize,
    /// The rod's blocks (nodes, then n_nodes + segment) that carry a mesh node, ascending.
    blocks: Vec<usize>,
    /// Position of each rod block in `blocks` (None: it carries none).
    slot: Vec<Option<usize>>,
}

impl FilmDrag {
    /// The carried mesh of `design` on `body` at element size `element_size_over_l` · L.
    pub fn new(design: &Design, body: &RodBody, element_size_over_l: f64) -> Result<Self, String> {
        let l = design.length();
        let narrowest = match (&design.geometry.outline, &design.geometry.finger) {
            (Outline::Finger, Some(f)) => f.flap_width() * design.width(),
            _ => design.width(),
        };
        let grading = Grading {
            min_across: MIN_ACROSS,
            max_aspect: MAX_ASPECT,
            across_over_along: ACROSS_OVER_ALONG,
        };
        // Elements no longer than the narrowest part is wide (a slender film's mesh follows its
        // width along its length as well), nor than the rod's resolution (the drag length's
        // share, so that the carried mesh resolves the waves the rod does).
        let along = (element_size_over_l * l)
            .min(narrowest)
            .min(body.resolution);
        let mesh = mesh_graded(design, along, grading)
            .map_err(|e| format!("surrogate.film_element_over_l: {e}"))?;
        let (graded, smooth) = ORDERS;
        let quad = FilmQuadrature::with_orders(&mesh.nodes, &mesh.triangles, graded, smooth)
            .map_err(|e| format!("film quadrature of the carried mesh: {e}"))?;
        let attach: Vec<Attachment> = mesh.nodes.iter().map(|p| attachment(body, p)).collect();
        let n_nodes = body.nodes.len();
        let mut slot = vec![None; n_nodes + body.segs.len()];
        for at in &attach {
            let (e, f, mu) = at.frames;
            for (block, carries) in [
                (at.a, at.lambda < 1.0),
                (at.b, at.lambda > 0.0),
                (n_nodes + e, at.y != 0.0 && mu < 1.0),
                (n_nodes + f, at.y != 0.0 && mu > 0.0),
            ] {
                if carries {
                    slot[block] = Some(0);
                }
            }
        }
        let blocks: Vec<usize> = (0..slot.len()).filter(|&i| slot[i].is_some()).collect();
        for (k, &b) in blocks.iter().enumerate() {
            slot[b] = Some(k);
        }
        Ok(FilmDrag {
            fluid: Stokeslets {
                par: Par::Seq,
                ..Stokeslets::free(quad.blob(), design.viscosity())
            },
            quad,
            attach,
            n_nodes,
            blocks,
            slot,
        })
    }

    /// The rod's blocks that carry the mesh (nodes, then n_nodes + segment), ascending: the
    /// rows and columns of [`FilmDrag::resistance`].
    pub fn blocks(&self) -> &[usize] {
        &self.blocks
    }

    /// The mesh nodes' positions in rod state `q`, and their offsets d_p from the centreline.
    fn points(&self, q: &RodState) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
        let d: Vec<Vector3<f64>> = self.attach.iter().map(|at| at.offset(q)).collect();
        let x = self
            .attach
            .iter()
            .zip(&d)
            .map(|(at, d)| q.x[at.a] * (1.0 - at.lambda) + q.x[at.b] * at.lambda + d)
            .collect();
        (x, d)
    }

    /// The generalized resistance R in state `q`, over the rod's blocks that carry the mesh
    /// ([`FilmDrag::blocks`], 3 rows and columns each): their drag is −R v for their rates v
    /// [SI]; the other blocks feel none.
    pub fn resistance(&self, q: &RodState, w: &mut FilmWork) -> Result<Mat<f64>, String> {
        let (x, d) = self.points(q);
        self.quad
            .fill_collocation_transposed(&self.fluid, &x, &mut w.mt, None);
        w.lu.lu.copy_from(w.mt.transpose());
        w.lu.factor()
            .map_err(|p| format!("carried mesh: singular collocation ({p:?})"))?;
        self.kinematics(&d, &mut w.k);
        // C = M⁻¹ K, then the nodal forces G C, then R = Kᵀ G C.
        w.c.copy_from(&w.k);
        w.lu.solve_in_place(w.c.as_mut(), MemStack::new(&mut w.mem));
        Ok(w.k.transpose() * self.quad.mass_product(&x, w.c.as_ref()))
    }

    /// A workspace for [`FilmDrag::resistance`].
    pub fn work(&self) -> FilmWork {
        let (n, m) = (3 * self.attach.len(), 3 * self.blocks.len());
        let lu = DenseLu::new(n, Par::Seq);
        FilmWork {
            mem: MemBuffer::new(lu.solve_scratch(m)),
            mt: Mat::zeros(n, n),
            lu,
            k: Mat::zeros(n, m),
            c: Mat::zeros(n, m),
        }
    }

    /// K: the mesh nodes' velocities per rate of a carrying block (3P × 3 blocks), for the
    /// nodes' offsets `d` from the centreline.
    fn kinematics(&self, d: &[Vector3<f64>], k: &mut Mat<f64>) {
        k.fill(0.0);
        for (i, (at, d)) in self.attach.iter().zip(d).enumerate() {
            // ω × d = −d^ ω.
            let skew = -hat(d);
            for (block, weight) in [(at.a, 1.0 - at.lambda), (at.b, at.lambda)] {
                if let Some(col) = self.slot[block].filter(|_| weight != 0.0) {
                    for c in 0..3 {
                        k[(3 * i + c, 3 * col + c)] += weight;
                    }
                }
            }
            let (e, f, mu) = at.frames;
            for (seg, weight) in [(e, 1.0 - mu), (f, mu)] {
                if let Some(col) = self.slot[self.n_nodes + seg].filter(|_| weight != 0.0) {
                    for c in 0..3 {
                        for j in 0..3 {
                            k[(3 * i + c, 3 * col + j)] += weight * skew[(c, j)];
                        }
                    }
                }
            }
        }
    }

    /// Net force and torque about `center` on the rod for the generalized load `load` (3
    /// values per carrying block) in state `q`.
    pub fn net_load(
        &self,
        q: &RodState,
        load: &[f64],
        center: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (mut f, mut t) = (Vector3::zeros(), Vector3::zeros());
        for (k, &b) in self.blocks.iter().enumerate() {
            let l = Vector3::new(load[3 * k], load[3 * k + 1], load[3 * k + 2]);
            if b < self.n_nodes {
                f += l;
                t += (q.x[b] - center).cross(&l);
            } else {
                t += l;
            }
        }
        (f, t)
    }

    /// 6×6 rigid resistance of the rod in state `q` about `center`: (F, T) = −R (U, Ω) [SI].
    pub fn rigid_resistance(
        &self,
        q: &RodState,
        center: &Vector3<f64>,
    ) -> Result<Matrix6<f64>, String> {
        let r = self.resistance(q, &mut self.work())?;
        let nb = self.blocks.len();
        let mut out = Matrix6::zeros();
        for col in 0..6 {
            let (mut u, mut w) = (Vector3::zeros(), Vector3::zeros());
            if col < 3 {
                u[col] = 1.0
            } else {
                w[col - 3] = 1.0
            }
            let mut v = Mat::<f64>::zeros(3 * nb, 1);
            for (k, &b) in self.blocks.iter().enumerate() {
                let vb = if b < self.n_nodes {
                    u + w.cross(&(q.x[b] - center))
                } else {
                    w
                };
                for c in 0..3 {
                    v[(3 * k + c, 0)] = vb[c];
                }
            }
            let load: Vec<f64> = (&r * &v).col(0).iter().map(|x| -x).collect();
            let (f, t) = self.net_load(q, &load, center);
            for c in 0..3 {
                out[(c, col)] = -f[c];
                out[(c + 3, col)] = -t[c];
            }
        }
        Ok(out)
    }
}

/// The segment of `body` whose reference span holds the reference point `p` (the nearest one if
/// none does), with the point's fraction along it and lateral offset.
fn attachment(body: &RodBody, p: &Vector3<f64>) -> Attachment {
    let distance = |e: usize| {
        let s = &body.segs[e];
        let (xa, xb) = (body.nodes[s.a], body.nodes[s.b]);
        let along = (p.x - xa.x.min(xb.x)).min(0.0).abs() + (p.x - xa.x.max(xb.x)).max(0.0);
        let across = ((p.y - xa.y).abs() - 0.5 * s.width).max(0.0);
        (along.hypot(across), (p.y - xa.y).abs())
    };
    let seg = (0..body.segs.len())
        .min_by(|&i, &j| {
            let (di, dj) = (distance(i), distance(j));
            di.0.total_cmp(&dj.0).then(di.1.total_cmp(&dj.1))
        })
        .expect("a rod has segments");
    let s = &body.segs[seg];
    let (xa, xb) = (body.nodes[s.a], body.nodes[s.b]);
    let lambda = ((p.x - xa.x) / (xb.x - xa.x)).clamp(0.0, 1.0);
    // The neighbour across the nearer end, if the chain goes on there.
    let neighbour = if lambda < 0.5 {
        body.segs.iter().position(|t| t.b == s.a)
    } else {
        body.segs.iter().position(|t| t.a == s.b)
    };
    Attachment {
        a: s.a,
        b: s.b,
        lambda,
        y: p.y - xa.y,
        frames: match neighbour {
            Some(f) => (seg, f, (lambda - 0.5).abs()),
            None => (seg, seg, 0.0),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::design_file::load_design;

    /// K maps the rod's rates to the carried nodes' velocities: K δ matches the nodes' motion
    /// under a small update δ (nodes moved, frames turned), to first order.
    #[test]
    fn kinematics_match_the_motion_of_the_carried_nodes() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let d = load_design(&root.join("designs/field-induced.toml"), &[]).expect("design");
        let settings = crate::rod::RodModel::load(Some(&root.join("designs/x.toml")), &[])
            .expect("settings")
            .settings;
        let body = RodBody::new(&d, &settings);
        let film = FilmDrag::new(&d, &body, 0.125).expect("film");
        let mut q = RodState::reference(&body, nalgebra::Rotation3::identity());
        let nb = body.nodes.len() + body.segs.len();
        // A twisted, bent state.
        for (e, r) in q.r.iter_mut().enumerate() {
            *r = exp(&Vector3::new(
                0.05 * e as f64,
                0.02 * e as f64,
                -0.01 * e as f64,
            ));
        }
        let delta: Vec<Vector3<f64>> = (0..nb)
            .map(|i| Vector3::new((i as f64).sin(), (2.0 * i as f64).cos(), 0.3) * 1e-7)
            .collect();
        let mut k = Mat::zeros(3 * film.attach.len(), 3 * film.blocks.len());
        let (x0, d0) = film.points(&q);
        film.kinematics(&d0, &mut k);
        let mut v = Mat::<f64>::zeros(3 * film.blocks.len(), 1);
        for (j, &b) in film.blocks.iter().enumerate() {
            for c in 0..3 {
                v[(3 * j + c, 0)] = delta[b][c];
            }
        }
        let predicted = &k * &v;
        // Only the carrying blocks move the mesh.
        let mut moved = delta.clone();
        for (i, m) in moved.iter_mut().enumerate() {
            if film.slot[i].is_none() {
                *m = Vector3::zeros();
            }
        }
        q.update(&moved);
        let (x1, _) = film.points(&q);
        let scale = 1e-7;
        for (i, (a, b)) in x0.iter().zip(&x1).enumerate() {
            for c in 0..3 {
                let err = (b[c] - a[c]) - predicted[(3 * i + c, 0)];
                assert!(err.abs() < 1e-3 * scale, "node {i} component {c}: {err:e}");
            }
        }
    }
}
