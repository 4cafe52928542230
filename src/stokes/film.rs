//! # Stokes flow of a thin film: edge-enriched collocation of the single layer
//!
//! The film is its triangulated mid-surface, of zero thickness. The force density it exerts on
//! the fluid is
//!
//! ```text
//! f(y) = s(y) Σ_k c_k φ_k(y),    s(y) = (ℓ / d(y))^{1/2},
//! ```
//!
//! with φ_k the hat function of node k, d(y) the distance from y to the film's edge in the
//! reference configuration and ℓ the mean edge length. The exact density on a flat plate is
//! singular as d^{−1/2} at a sharp edge (every rigid motion of a flat disk has it: Kim & Karrila
//! 1991 §3.3), which a piecewise-linear density cannot represent; carried by s, the coefficients
//! c_k stay smooth. The velocity is collocated at the nodes,
//!
//! ```text
//! u(x_i) = Σ_k M_ik c_k,    M_ik = ∫ S(x_i, y) s(y) φ_k(y) dA(y),
//! ```
//!
//! S the Stokeslet of [`Stokeslets::block`] (a blob of a millionth of the mesh size only removes
//! the 0/0 at a quadrature point on the target; the error is not tied to the mesh). A node
//! exerts the force F_j = ∫ φ_j f dA = Σ_k G_jk c_k (G the s-weighted mass matrix, sparse), so
//! the nodal mobility is M G⁻¹.
//!
//! Quadrature, in the reference configuration's barycentric coordinates (so it follows every
//! affine deformation of a triangle):
//! - a triangle whose vertex is the target uses a Duffy rule at that vertex,
//!   u = (1 − cos πξ)/2 and v = (1 − cos πη)/2 on an n × n Gauss grid: it integrates the 1/r of
//!   the target and the d^{−1/2} of s on every edge and vertex of the triangle to high order; a
//!   triangle with a vertex on the edge uses the mean of the three (so the rule, like the mesh,
//!   is symmetric); n = 10 on edge triangles, 5 where what is left after the Duffy map is
//!   smooth (the target at the vertex of an interior triangle, or near an edge triangle but not
//!   on it: every disk resistance moves by less than 1e-4 against n = 10), while the moments and
//!   the mass matrix always use n = 10;
//! - other triangles a 6-point rule of degree 4 (Dunavant 1985);
//! - a triangle further than `near` mean edge lengths from the target contributes through one
//!   point per vertex: its s-weighted hat moment at the moment's centroid, which is exact to
//!   O((h/r)²) of that contribution.
use super::Stokeslets;
use super::stokeslet::{Coefficients, Points};
use crate::numerics::parallel::{self, Par};
use crate::numerics::quadrature::gauss_legendre;
use crate::numerics::sparse::{SolveError, SparseFactor, SparseLu};
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::reborrow::ReborrowMut;
use faer::{Accum, Mat, MatMut};
use nalgebra::{Matrix3, Matrix6, Vector3};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// Gauss points of the Duffy rules on triangles touching the edge or the target.
const GRADED: usize = 10;
/// Gauss points of the Duffy rules where the integrand is smooth after the map: at the vertex of
/// an interior triangle, and on an edge triangle near a target that is not its vertex.
const GRADED_NEAR: usize = 5;
/// Triangles nearer to a target than this many mean edge lengths, or than [`NEAR_SIZE`] of the
/// film's size √A, contribute through their own moments rather than their nodes'.
const NEAR: f64 = 4.0;
/// The reach as a fraction of the film's size: fixed as the mesh is refined, so that the far
/// field's O((h/r)²) error falls as h².
const NEAR_SIZE: f64 = 0.4;

/// Triangles nearer to a target than this many mean edge lengths are integrated in full.
const CLOSE: f64 = 2.0;

/// The kernel's blob over the mean edge length: it only removes the 0/0 at a quadrature point
/// on the target (the module docs), so the error is not tied to it.
const BLOB_OVER_EDGE: f64 = 1e-6;

/// How a triangle is integrated for one target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Zone {
    /// In full.
    Close,
    /// Through its three moment points.
    Mid,
    /// Through each node's far point.
    Far,
}

/// The parts of the collocation matrix at one configuration that every row shares.
struct Configuration {
    areas: Vec<f64>,
    centroids: Vec<Vector3<f64>>,
    /// Per triangle t and vertex k (at 3t + k): the moment's point and weight ∫_t φ_k s dA.
    moment_points: Points,
    moment_weights: Vec<f64>,
    /// Per node: the point and weight of all its triangles' moments.
    far_points: Points,
    far_weights: Vec<f64>,
}

/// The work space of one row of the collocation matrix.
struct RowScratch {
    /// The row: one 3×3 block per node.
    row: Vec<Matrix3<f64>>,
    /// How each triangle is integrated for the row's target.
    zone: Vec<Zone>,
    /// The number of a node's triangles nearer than the far zone, and the weight its far point
    /// carries.
    near: Vec<u32>,
    weight: Vec<f64>,
    /// The quadrature points of one triangle, and the kernel at a run of points.
    points: Points,
    kernel: Coefficients,
}

impl RowScratch {
    fn new(nodes: usize, triangles: usize) -> Self {
        RowScratch {
            row: vec![Matrix3::zeros(); nodes],
            zone: vec![Zone::Far; triangles],
            near: vec![0; nodes],
            weight: vec![0.0; nodes],
            points: Points::default(),
            kernel: Coefficients::default(),
        }
    }
}

/// A quadrature point: barycentric coordinates and weight per unit reference area, s included.
#[derive(Debug, Clone, Copy)]
struct QPoint {
    bary: [f64; 3],
    w: f64,
}

/// The quadrature of a film's single layer, built once for its reference mesh.
#[derive(Debug)]
pub struct FilmQuadrature {
    triangles: Vec<[usize; 3]>,
    /// Rule of each triangle, for the moments, the mass matrix and the forces.
    rules: Vec<Vec<QPoint>>,
    /// Rule of each triangle for a nearby target that is not one of its vertices.
    near_rules: Vec<Vec<QPoint>>,
    /// Rule of each triangle graded at each of its vertices (a target there).
    apex: Vec<[Vec<QPoint>; 3]>,
    /// Per triangle and vertex k: ∫_t φ_k s dA / A_t and the barycentric centroid of φ_k s.
    moments: Vec<[(f64, [f64; 3]); 3]>,
    /// m_j = ∫ φ_j s dA over the reference film [m²].
    pub node_weight: Vec<f64>,
    /// The number of triangles of each node.
    node_triangles: Vec<u32>,
    /// The factored s-weighted mass matrix G (one component; the same for x, y, z).
    mass: SparseFactor,
    /// Per triangle, ∫_t φ_j φ_k s dA / A_t (j, k its vertices): the mass matrix at any
    /// configuration, triangle by triangle.
    local_mass: Vec<[[f64; 3]; 3]>,
    /// Mean edge length of the reference mesh [m].
    pub mean_edge: f64,
    /// Triangles whose centroid is within this distance of a target are integrated in full [m].
    pub reach: f64,
}

/// The 6-point degree-4 rule on a triangle (Dunavant 1985), barycentric, weights summing to 1.
fn dunavant4() -> Vec<QPoint> {
    let (a, wa) = (0.445_948_490_915_965, 0.223_381_589_678_011);
    let (b, wb) = (0.091_576_213_509_771, 0.109_951_743_655_322);
    let mut out = Vec::new();
    for (p, w) in [(a, wa), (b, wb)] {
        let q = 1.0 - 2.0 * p;
        for bary in [[q, p, p], [p, q, p], [p, p, q]] {
            out.push(QPoint { bary, w });
        }
    }
    out
}

/// The Duffy rule at local vertex `apex` with cosine grading in both directions: points y =
/// v_a + u ((1 − v)(v_b − v_a) + v (v_c − v_a)), weights per unit area (summing to 1).
fn graded_duffy(apex: usize, n: usize) -> Vec<QPoint> {
    let gl = gauss_legendre(n);
    let mapped: Vec<(f64, f64)> = gl
        .iter()
        .map(|&(x, w)| {
            let t = 0.5 * (x + 1.0);
            ((1.0 - (PI * t).cos()) / 2.0, 0.25 * PI * (PI * t).sin() * w)
        })
        .collect();
    let (b, c) = ((apex + 1) % 3, (apex + 2) % 3);
    let mut out = Vec::with_capacity(n * n);
    for &(u, wu) in &mapped {
        for &(v, wv) in &mapped {
            let mut bary = [0.0; 3];
            bary[apex] = 1.0 - u;
            bary[b] = u * (1.0 - v);
            bary[c] = u * v;
            // dA = 2 A u du dv.
            out.push(QPoint {
                bary,
                w: 2.0 * u * wu * wv,
            });
        }
    }
    out
}

/// Distance from `p` to the segment a–b.
fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

fn point(x: &[Vector3<f64>], t: &[usize; 3], bary: &[f64; 3]) -> Vector3<f64> {
    x[t[0]] * bary[0] + x[t[1]] * bary[1] + x[t[2]] * bary[2]
}

fn area(x: &[Vector3<f64>], t: &[usize; 3]) -> f64 {
    0.5 * (x[t[1]] - x[t[0]]).cross(&(x[t[2]] - x[t[0]])).norm()
}

impl FilmQuadrature {
    /// The quadrature of the film with reference nodes `reference` [m] and `triangles`.
    pub fn new(reference: &[Vector3<f64>], triangles: &[[usize; 3]]) -> Result<Self, SolveError> {
        Self::with_orders(reference, triangles, GRADED, GRADED_NEAR)
    }

    /// [`FilmQuadrature::new`] with `graded` × `graded` Gauss points in the Duffy rules where
    /// the integrand is singular after the map (edge triangles) and `smooth` × `smooth` where it
    /// is smooth.
    pub fn with_orders(
        reference: &[Vector3<f64>],
        triangles: &[[usize; 3]],
        graded: usize,
        smooth: usize,
    ) -> Result<Self, SolveError> {
        // Boundary edges: those of a single triangle.
        let mut count: BTreeMap<(usize, usize), usize> = BTreeMap::new();
        for t in triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        let boundary: Vec<(usize, usize)> = count
            .iter()
            .filter(|(_, c)| **c == 1)
            .map(|(e, _)| *e)
            .collect();
        let on_edge: Vec<bool> = {
            let mut v = vec![false; reference.len()];
            for &(a, b) in &boundary {
                v[a] = true;
                v[b] = true;
            }
            v
        };
        let mean_edge = {
            let edges: Vec<f64> = count
                .keys()
                .map(|&(a, b)| (reference[a] - reference[b]).norm())
                .collect();
            edges.iter().sum::<f64>() / edges.len().max(1) as f64
        };
        let edge_distance = |y: &Vector3<f64>, (a, b): (usize, usize)| {
            segment_distance(y, &reference[a], &reference[b])
        };
        // The boundary edges that can be nearest to a point of triangle t: those within
        // d(c) + 2R of its centroid c (R its circumradius about c), since |d(y) − d(c)| ≤ R
        // there; the minimum over them is the minimum over every edge.
        let nearest_edges = |t: &[usize; 3]| -> Vec<(usize, usize)> {
            let c = (reference[t[0]] + reference[t[1]] + reference[t[2]]) / 3.0;
            let r = t
                .iter()
                .map(|&v| (reference[v] - c).norm())
                .fold(0.0, f64::max);
            let to_c: Vec<f64> = boundary.iter().map(|&e| edge_distance(&c, e)).collect();
            let reach = to_c.iter().fold(f64::INFINITY, |m, &d| m.min(d)) + 2.0 * r;
            boundary
                .iter()
                .zip(&to_c)
                .filter(|(_, d)| **d <= reach)
                .map(|(e, _)| *e)
                .collect()
        };
        // A rule on triangle t weighted by s, the edges `near` its only candidates.
        let weigh = |t: &[usize; 3], near: &[(usize, usize)], rule: Vec<QPoint>| -> Vec<QPoint> {
            rule.into_iter()
                .map(|q| {
                    let y = point(reference, t, &q.bary);
                    let d = near
                        .iter()
                        .map(|&e| edge_distance(&y, e))
                        .fold(f64::INFINITY, f64::min);
                    QPoint {
                        bary: q.bary,
                        w: q.w * (mean_edge / d.max(1e-300)).sqrt(),
                    }
                })
                .collect()
        };
        let mut rules = Vec::with_capacity(triangles.len());
        let mut near_rules = Vec::with_capacity(triangles.len());
        let mut apex = Vec::with_capacity(triangles.len());
        for t in triangles {
            // On the edge: the three Duffy rules graded at each vertex, a third of the weight
            // each, so that the rule does not depend on the order of the vertices and a
            // symmetric mesh gives a symmetric operator.
            let on_edge_triangle = t.iter().any(|&v| on_edge[v]);
            let rule = |n: usize| -> Vec<QPoint> {
                if on_edge_triangle {
                    (0..3)
                        .flat_map(|k| graded_duffy(k, n))
                        .map(|q| QPoint {
                            bary: q.bary,
                            w: q.w / 3.0,
                        })
                        .collect()
                } else {
                    dunavant4()
                }
            };
            let near = nearest_edges(t);
            rules.push(weigh(t, &near, rule(graded)));
            near_rules.push(weigh(t, &near, rule(smooth)));
            // At its own vertex the Duffy map cancels the target's 1/r; what is left is smooth
            // unless s is singular on the triangle (an edge triangle).
            let n = if on_edge_triangle { graded } else { smooth };
            apex.push([0, 1, 2].map(|k| weigh(t, &near, graded_duffy(k, n))));
        }
        let ref_area: Vec<f64> = triangles.iter().map(|t| area(reference, t)).collect();
        let moments: Vec<[(f64, [f64; 3]); 3]> = rules
            .iter()
            .map(|rule| {
                [0, 1, 2].map(|k| {
                    let m: f64 = rule.iter().map(|q| q.w * q.bary[k]).sum();
                    let mut c = [0.0; 3];
                    for q in rule {
                        for (ci, bi) in c.iter_mut().zip(q.bary) {
                            *ci += q.w * q.bary[k] * bi / m;
                        }
                    }
                    (m, c)
                })
            })
            .collect();
        let local_mass: Vec<[[f64; 3]; 3]> = rules
            .iter()
            .map(|rule| {
                [0, 1, 2].map(|j| {
                    [0, 1, 2].map(|k| rule.iter().map(|q| q.w * q.bary[j] * q.bary[k]).sum())
                })
            })
            .collect();
        let n = reference.len();
        let mut node_weight = vec![0.0; n];
        let mut entries = Vec::new();
        let mut values = Vec::new();
        for (((t, m), local), a) in triangles
            .iter()
            .zip(&moments)
            .zip(&local_mass)
            .zip(&ref_area)
        {
            for j in 0..3 {
                node_weight[t[j]] += a * m[j].0;
                for k in 0..3 {
                    entries.push((t[j], t[k]));
                    values.push(a * local[j][k]);
                }
            }
        }
        let mass = SparseLu::new(n, &entries)?.factor(&values)?;
        let mut node_triangles = vec![0; n];
        for &v in triangles.iter().flatten() {
            node_triangles[v] += 1;
        }
        let film_area: f64 = ref_area.iter().sum();
        Ok(FilmQuadrature {
            reach: (NEAR * mean_edge).max(NEAR_SIZE * film_area.sqrt()),
            triangles: triangles.to_vec(),
            rules,
            near_rules,
            apex,
            moments,
            node_weight,
            node_triangles,
            mass,
            local_mass,
            mean_edge,
        })
    }

    /// The blob ε of the Stokeslets this quadrature integrates [m].
    pub fn blob(&self) -> f64 {
        BLOB_OVER_EDGE * self.mean_edge
    }

    /// What every row of the collocation matrix at configuration `x` shares: triangle areas
    /// and centroids, each triangle's moment points, each node's far point and weight.
    fn configuration(&self, x: &[Vector3<f64>]) -> Configuration {
        let n = x.len();
        let areas: Vec<f64> = self.triangles.iter().map(|t| area(x, t)).collect();
        let centroids = self
            .triangles
            .iter()
            .map(|t| (x[t[0]] + x[t[1]] + x[t[2]]) / 3.0)
            .collect();
        let mut moment_points = Points::default();
        let mut moment_weights = Vec::with_capacity(3 * self.triangles.len());
        let (mut sum, mut far_weights) = (vec![Vector3::zeros(); n], vec![0.0; n]);
        for ((t, tri), a) in self.triangles.iter().enumerate().zip(&areas) {
            for (k, &v) in tri.iter().enumerate() {
                let (m, c) = self.moments[t][k];
                let (y, w) = (point(x, tri, &c), m * a);
                moment_points.push(&y);
                moment_weights.push(w);
                sum[v] += y * w;
                far_weights[v] += w;
            }
        }
        let mut far_points = Points::default();
        for (s, w) in sum.iter().zip(&far_weights) {
            far_points.push(&if *w > 0.0 { s / *w } else { *s });
        }
        Configuration {
            areas,
            centroids,
            moment_points,
            moment_weights,
            far_points,
            far_weights,
        }
    }

    /// The row block of target node `i` of the collocation matrix at configuration `x` (with
    /// its shared parts `c`): for each node k, the 3×3 block of M_ik, into `s.row`. Triangles
    /// within [`CLOSE`] mean edge lengths are integrated in full, those within the reach
    /// through their three moment points, the rest through each node's far point.
    fn collocation_row(
        &self,
        kernel: &Stokeslets,
        x: &[Vector3<f64>],
        c: &Configuration,
        i: usize,
        s: &mut RowScratch,
    ) {
        let RowScratch {
            row,
            zone,
            near,
            weight,
            points,
            kernel: coef,
        } = s;
        let xi = x[i];
        let (close2, reach2) = ((CLOSE * self.mean_edge).powi(2), self.reach * self.reach);
        // Nodes with a far triangle contribute through their far point, which carries the
        // weight of their far triangles only: that of all, less that of the nearer ones.
        near.fill(0);
        weight.copy_from_slice(&c.far_weights);
        for (t, (z, centroid)) in zone.iter_mut().zip(&c.centroids).enumerate() {
            let d2 = (centroid - xi).norm_squared();
            *z = if d2 <= close2 {
                Zone::Close
            } else if d2 <= reach2 {
                Zone::Mid
            } else {
                Zone::Far
            };
            if *z != Zone::Far {
                for (k, &v) in self.triangles[t].iter().enumerate() {
                    near[v] += 1;
                    weight[v] -= c.moment_weights[3 * t + k];
                }
            }
        }
        // The kernel at every far point at once (a plain loop vectorizes; most nodes have one).
        kernel.coefficients(&xi, &c.far_points, 0..row.len(), coef);
        for (k, r) in row.iter_mut().enumerate() {
            *r = Matrix3::zeros();
            if near[k] < self.node_triangles[k] {
                kernel.add_point(r, (&xi, || c.far_points.at(k)), coef, k, weight[k]);
            }
        }
        // Moment points of the mid zone, by runs of consecutive mid triangles.
        let mut t = 0;
        while t < zone.len() {
            if zone[t] != Zone::Mid {
                t += 1;
                continue;
            }
            let start = t;
            while t < zone.len() && zone[t] == Zone::Mid {
                t += 1;
            }
            kernel.coefficients(&xi, &c.moment_points, 3 * start..3 * t, coef);
            for (u, tri) in self.triangles[start..t].iter().enumerate() {
                for (k, &v) in tri.iter().enumerate() {
                    let j = 3 * (start + u) + k;
                    let at = || c.moment_points.at(j);
                    kernel.add_point(
                        &mut row[v],
                        (&xi, at),
                        coef,
                        j - 3 * start,
                        c.moment_weights[j],
                    );
                }
            }
        }
        for (t, tri) in self.triangles.iter().enumerate() {
            if zone[t] != Zone::Close {
                continue;
            }
            let rule = match tri.iter().position(|&v| v == i) {
                Some(k) => &self.apex[t][k],
                None => &self.near_rules[t],
            };
            points.clear();
            for q in rule {
                points.push(&point(x, tri, &q.bary));
            }
            kernel.coefficients(&xi, points, 0..rule.len(), coef);
            for (j, q) in rule.iter().enumerate() {
                let w = q.w * c.areas[t];
                for (&v, b) in tri.iter().zip(q.bary) {
                    kernel.add_point(&mut row[v], (&xi, || points.at(j)), coef, j, b * w);
                }
            }
        }
    }

    /// The transpose Mᵀ of the collocation matrix at configuration `x` (3N × 3N: velocities at
    /// the nodes per density coefficient), into `mt`, and rounded to single precision into
    /// `single` if given (in the same pass, while each column is in cache): row block i of M
    /// (target node i) is column block i of `mt`, written contiguously; columns in parallel
    /// with `fluid.par`. The nodal mobility is M G⁻¹ ([`FilmQuadrature::solve_mass`]).
    pub fn fill_collocation_transposed(
        &self,
        fluid: &Stokeslets,
        x: &[Vector3<f64>],
        mt: &mut Mat<f64>,
        mut single: Option<&mut Mat<f32>>,
    ) {
        let n = x.len();
        if mt.nrows() != 3 * n || mt.ncols() != 3 * n {
            *mt = Mat::zeros(3 * n, 3 * n);
        }
        if let Some(m) = single
            .as_deref_mut()
            .filter(|m| m.nrows() != 3 * n || m.ncols() != 3 * n)
        {
            *m = Mat::zeros(3 * n, 3 * n);
        }
        let c = self.configuration(x);
        let scratch = || RowScratch::new(n, self.triangles.len());
        let fill = |s: &mut RowScratch,
                    i: usize,
                    mut cols: MatMut<'_, f64>,
                    mut low: Option<MatMut<'_, f32>>| {
            self.collocation_row(fluid, x, &c, i, s);
            for p in 0..3 {
                let col = cols
                    .rb_mut()
                    .col_mut(p)
                    .try_as_col_major_mut()
                    .expect("contiguous column")
                    .as_slice_mut();
                for (dst, b) in col.chunks_exact_mut(3).zip(&s.row) {
                    dst.copy_from_slice(&[b[(p, 0)], b[(p, 1)], b[(p, 2)]]);
                }
                if let Some(low) = low.as_mut() {
                    for (d, v) in low.rb_mut().col_mut(p).iter_mut().zip(col.iter()) {
                        *d = *v as f32;
                    }
                }
            }
        };
        match (parallel::kernel(fluid.par), single) {
            (Par::Seq, mut single) => {
                let mut s = scratch();
                for i in 0..n {
                    let low = single
                        .as_deref_mut()
                        .map(|m| m.as_mut().subcols_mut(3 * i, 3));
                    fill(&mut s, i, mt.as_mut().subcols_mut(3 * i, 3), low);
                }
            }
            (_, Some(low)) => mt
                .par_col_chunks_mut(3)
                .zip(low.par_col_chunks_mut(3))
                .enumerate()
                .for_each_init(scratch, |s, (i, (cols, l))| fill(s, i, cols, Some(l))),
            (_, None) => mt
                .par_col_chunks_mut(3)
                .enumerate()
                .for_each_init(scratch, |s, (i, cols)| fill(s, i, cols, None)),
        }
    }

    /// G⁻¹, the inverse of the weighted mass matrix (one component, N × N), dense in single
    /// precision: what [`FilmQuadrature::nodal_mobility`] multiplies by.
    pub fn mass_inverse(&self) -> Result<Mat<f32>, SolveError> {
        let n = self.node_weight.len();
        let mut id = vec![0.0; n * n];
        for j in 0..n {
            id[j * n + j] = 1.0;
        }
        self.mass.solve(&mut id, n)?;
        Ok(Mat::from_fn(n, n, |i, j| id[j * n + i] as f32))
    }

    /// The nodal mobility M G⁻¹ in single precision, from M (`m`, 3N × 3N, x y z per node)
    /// stored transposed (as [`FilmQuadrature::fill_collocation_transposed`] writes it), and G⁻¹
    /// (`inverse`, [`FilmQuadrature::mass_inverse`]), with its columns grouped by
    /// component: column qN + j of `out` is column 3j + q of M G⁻¹. `gather` (N × 3N) is
    /// scratch. Three products with G⁻¹ ⊗ I, each an N × N by N × 3N product run with `par`.
    pub fn nodal_mobility(
        &self,
        m: faer::MatRef<'_, f32>,
        inverse: faer::MatRef<'_, f32>,
        gather: &mut Mat<f32>,
        mut out: MatMut<'_, f32>,
        par: Par,
    ) {
        let n = inverse.nrows();
        // (M G⁻¹)[r, 3j + q] = Σₖ M[r, 3k + q] G⁻¹[k, j], and G⁻¹ is symmetric: the component-q
        // block is Tᵀ G⁻¹ with T[k, r] = M[r, 3k + q].
        for q in 0..3 {
            for r in 0..m.nrows() {
                let row = m
                    .row(r)
                    .transpose()
                    .try_as_col_major()
                    .expect("M stored transposed");
                let dst = gather.col_mut(r).try_as_col_major_mut().expect("column");
                for (d, v) in dst
                    .as_slice_mut()
                    .iter_mut()
                    .zip(row.as_slice().iter().skip(q).step_by(3))
                {
                    *d = *v;
                }
            }
            matmul(
                out.rb_mut().subcols_mut(q * n, n),
                Accum::Replace,
                gather.transpose(),
                inverse,
                1.0,
                parallel::kernel(par),
            );
        }
    }

    /// The nodal forces F = G(x) C of the density coefficients in each column of `c` (3N rows,
    /// x y z per node) on the film at configuration `x`, with each triangle's area there (as
    /// the collocation and [`FilmQuadrature::rigid_resistance`] take it).
    pub fn mass_product(&self, x: &[Vector3<f64>], c: faer::MatRef<'_, f64>) -> Mat<f64> {
        let weights: Vec<f64> = self.triangles.iter().map(|tri| area(x, tri)).collect();
        let mut out = Mat::zeros(c.nrows(), c.ncols());
        for col in 0..c.ncols() {
            let src = c.col(col);
            let dst = out
                .col_mut(col)
                .try_as_col_major_mut()
                .expect("contiguous column")
                .as_slice_mut();
            for ((tri, m), a) in self.triangles.iter().zip(&self.local_mass).zip(&weights) {
                for (j, row) in tri.iter().zip(m) {
                    for (k, v) in tri.iter().zip(row) {
                        let w = a * v;
                        for d in 0..3 {
                            dst[3 * j + d] += w * src[3 * k + d];
                        }
                    }
                }
            }
        }
        out
    }

    /// Replaces the nodal forces `v` (3N values, x y z per node) by the density coefficients
    /// G⁻¹ v.
    pub fn solve_mass(&self, v: &mut [f64]) -> Result<(), SolveError> {
        let n = v.len() / 3;
        let mut rhs: Vec<f64> = (0..3)
            .flat_map(|a| (0..n).map(move |j| (a, j)))
            .map(|(a, j)| v[3 * j + a])
            .collect();
        self.mass.solve(&mut rhs, 3)?;
        for a in 0..3 {
            for j in 0..n {
                v[3 * j + a] = rhs[a * n + j];
            }
        }
        Ok(())
    }

    /// The 6×6 resistance of the rigid film at configuration `x` about `center` [SI]:
    /// (F, T) = −R (U, Ω).
    pub fn rigid_resistance(
        &self,
        fluid: &Stokeslets,
        x: &[Vector3<f64>],
        center: &Vector3<f64>,
    ) -> Matrix6<f64> {
        let n = x.len();
        let c = self.configuration(x);
        let mut colloc = Mat::<f64>::zeros(3 * n, 3 * n);
        let mut s = RowScratch::new(n, self.triangles.len());
        for i in 0..n {
            self.collocation_row(fluid, x, &c, i, &mut s);
            for (k, b) in s.row.iter().enumerate() {
                for p in 0..3 {
                    for q in 0..3 {
                        colloc[(3 * i + p, 3 * k + q)] = b[(p, q)];
                    }
                }
            }
        }
        let rhs = Mat::from_fn(3 * n, 6, |r, c| {
            let (node, a) = (r / 3, r % 3);
            if c < 3 {
                if a == c { 1.0 } else { 0.0 }
            } else {
                let mut w = Vector3::zeros();
                w[c - 3] = 1.0;
                w.cross(&(x[node] - center))[a]
            }
        });
        let c = colloc.partial_piv_lu().solve(&rhs);
        let mut r = Matrix6::zeros();
        for col in 0..6 {
            let coef =
                |j: usize| Vector3::new(c[(3 * j, col)], c[(3 * j + 1, col)], c[(3 * j + 2, col)]);
            let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
            for (t, tri) in self.triangles.iter().enumerate() {
                let scale = area(x, tri);
                for q in &self.rules[t] {
                    let f = (coef(tri[0]) * q.bary[0]
                        + coef(tri[1]) * q.bary[1]
                        + coef(tri[2]) * q.bary[2])
                        * (q.w * scale);
                    force += f;
                    torque += (point(x, tri, &q.bary) - center).cross(&f);
                }
            }
            r.fixed_view_mut::<3, 1>(0, col).copy_from(&force);
            r.fixed_view_mut::<3, 1>(3, col).copy_from(&torque);
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The degree-4 triangle rule integrates 1, x and x² exactly and the cosine-graded Duffy rules (not
    /// polynomial-exact: spectrally convergent) to 1e-6 at n = 10, 1e-9 at n = 20.
    #[test]
    fn rules_integrate_polynomials() {
        for (rule, tol) in [
            (dunavant4(), 1e-12),
            (graded_duffy(0, GRADED), 1e-6),
            (graded_duffy(2, GRADED), 1e-6),
            (graded_duffy(1, 20), 1e-9),
        ] {
            let sum =
                |f: &dyn Fn([f64; 3]) -> f64| rule.iter().map(|q| q.w * f(q.bary)).sum::<f64>();
            for (value, exact) in [
                (sum(&|_| 1.0), 1.0),
                (sum(&|b| b[1]), 1.0 / 3.0),
                (sum(&|b| b[1] * b[1]), 1.0 / 6.0),
                (sum(&|b| b[1] * b[2]), 1.0 / 12.0),
            ] {
                assert!((value - exact).abs() < tol, "{value} vs {exact}");
            }
        }
    }
}
