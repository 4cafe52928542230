//! # Thin-shell element kernels: constant-strain triangles, discrete-shell hinges, hard magnetism
//!
//! Pure functions of the reference positions `x0` (a flat triangle, or a hinge of two) and the
//! current positions `x`, each returning energy [J], gradient [N] and exact Hessian [N/m] with
//! respect to the current positions ([`Local`]). Every term is invariant under rigid motions of `x`
//! (large rotations) and uses Green's strain (moderate strains).
//!
//! - [`membrane`]: St Venant–Kirchhoff constant-strain triangle in plane stress (Bonet & Wood,
//!   *Nonlinear Continuum Mechanics for Finite Element Analysis*),
//!   U = A₀h [(λ̂/2)(tr E)² + μ tr E²], E = ½(FᵀF − I);
//! - [`hinge_bending`]: discrete-shell hinge (Grinspun, Hirani, Desbrun & Schröder 2003,
//!   "Discrete shells"), U = k · 3|ē|²/(Ā₁+Ā₂) · (θ − θ̄)², k = D/6;
//! - [`magnetic`]: hard-magnetic energy −V (F M̃)·B of a Kirchhoff–Love triangle,
//!   F M̃ = F M̃_∥ + M̃_⊥ n.
//!
//! The in-plane deformation gradient is written in the reference plane embedded in 3-D,
//! F = Σᵢ xᵢ ⊗ ∇Nᵢ (∇Nᵢ the in-plane gradients of the linear shape functions): it equals the 3×2
//! gradient F₂ on an orthonormal basis T of the reference plane as F = F₂ Tᵀ, so no basis is chosen
//! and any flat reference triangle works.
use crate::design::Design;
use crate::numerics::local::Local;
use crate::numerics::so3::hat;
use nalgebra::{Matrix3, Vector3};
use std::array::from_fn;
use std::f64::consts::{PI, TAU};

/// Hessian blocks over `U` vector unknowns.
type Blocks<const U: usize> = [[Matrix3<f64>; U]; U];

/// Isotropic linear-elastic film.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShellMaterial {
    /// Young's modulus E [Pa].
    pub youngs_modulus: f64,
    /// Poisson's ratio ν.
    pub poisson_ratio: f64,
    /// Thickness h [m].
    pub thickness: f64,
}

impl ShellMaterial {
    /// The film of `design`: its Young's modulus, Poisson's ratio and thickness.
    pub fn of(design: &Design) -> Self {
        ShellMaterial {
            youngs_modulus: design.youngs_modulus(),
            poisson_ratio: design.material.poisson_ratio,
            thickness: design.thickness(),
        }
    }

    /// The same film with Young's modulus scaled by `factor` (a part of another elastomer).
    pub fn stiffer(&self, factor: f64) -> Self {
        ShellMaterial {
            youngs_modulus: self.youngs_modulus * factor,
            ..*self
        }
    }

    /// Plate bending stiffness D = E h³ / (12 (1 − ν²)) [N m].
    pub fn bending_stiffness(&self) -> f64 {
        self.youngs_modulus * self.thickness.powi(3) / (12.0 * (1.0 - self.poisson_ratio.powi(2)))
    }

    /// Plane-stress membrane stiffness E h / (1 − ν²) [N/m].
    pub fn membrane_stiffness(&self) -> f64 {
        self.youngs_modulus * self.thickness / (1.0 - self.poisson_ratio.powi(2))
    }

    /// Plane-stress Lamé constants (λ̂, μ) = (E ν / (1 − ν²), E / (2 (1 + ν))) [Pa].
    fn plane_stress_lame(&self) -> (f64, f64) {
        let (e, nu) = (self.youngs_modulus, self.poisson_ratio);
        (e * nu / (1.0 - nu * nu), e / (2.0 * (1.0 + nu)))
    }
}

/// Geometry of a flat reference triangle (non-degenerate).
struct Reference {
    area: f64,
    /// n₀ ∝ (X₁ − X₀) × (X₂ − X₀).
    normal: Vector3<f64>,
    /// ∇Nᵢ of the linear shape functions, in-plane [1/m].
    shape_grad: [Vector3<f64>; 3],
}

impl Reference {
    fn new(x0: &[Vector3<f64>; 3]) -> Self {
        let n = (x0[1] - x0[0]).cross(&(x0[2] - x0[0]));
        let twice_area = n.norm();
        let normal = n / twice_area;
        // ∇Nᵢ = n₀ × (edge opposite i, counter-clockwise) / 2A.
        let shape_grad =
            from_fn(|i| normal.cross(&(x0[(i + 2) % 3] - x0[(i + 1) % 3])) / twice_area);
        Reference {
            area: 0.5 * twice_area,
            normal,
            shape_grad,
        }
    }
}

/// Pulls the derivatives of a function of `U` difference vectors uₖ = Σᵢ c[k][i] xᵢ back to the
/// `N` nodes: ∇ᵢ = Σₖ c[k][i] ∇ₖ, Hᵢⱼ = Σₖₗ c[k][i] c[l][j] Hₖₗ.
fn pull_back<const U: usize, const N: usize>(
    c: &[[f64; N]; U],
    energy: f64,
    grad: &[Vector3<f64>; U],
    hess: &Blocks<U>,
) -> Local<N> {
    Local {
        energy,
        grad: from_fn(|i| c.iter().zip(grad).map(|(ck, gk)| gk * ck[i]).sum()),
        hess: from_fn(|i| {
            from_fn(|j| {
                c.iter()
                    .zip(hess)
                    .flat_map(|(ck, hk)| {
                        c.iter().zip(hk).map(move |(cl, hkl)| hkl * (ck[i] * cl[j]))
                    })
                    .sum()
            })
        }),
    }
}

/// q − ln(1 + q), without the cancellation of the two at small q.
fn x_minus_ln_1p(q: f64) -> f64 {
    if q.abs() < 1e-2 {
        // q²/2 − q³/3 + q⁴/4 − …, to below round-off at |q| < 1e-2.
        let term = |k: i32| (-1.0_f64).powi(k) / k as f64;
        (2..12).rev().fold(0.0, |acc, k| q * (acc + term(k))) * q
    } else {
        q - q.ln_1p()
    }
}

/// Compressible neo-Hookean constant-strain membrane triangle (plane-stress Lamé constants).
///
/// U = A₀h [(μ/2)(I₁ − 2) − μ ln J + (λ̂/2)(ln J)²], with I₁ = tr FᵀF, J the area stretch,
/// λ̂ = Eν/(1−ν²) and μ = E/(2(1+ν)). For small strain it is the St Venant–Kirchhoff membrane
/// (λ̂/2)(tr E)² + μ tr E², E = ½(FᵀF − I); unlike it, it stiffens in compression and its
/// energy grows without bound as a triangle's area goes to zero, so an elastomer film under
/// strong compression buckles out of plane instead of crushing its elements (St Venant–Kirchhoff
/// softens beyond a stretch of 1/√3 and lets a triangle collapse). Exact gradient and Hessian:
/// with fᵢ = F∇Nᵢ, J = |a|/2A₀, a = (x₁ − x₀) × (x₂ − x₀), wᵢ = x_{i+1} − x_{i+2}:
/// ∇ᵢJ = (wᵢ × â)/2A₀, ∇ᵢU = V [μ fᵢ + ψ_J ∇ᵢJ],
/// ∂²U/∂xᵢ∂xⱼ = V [μ (∇Nᵢ·∇Nⱼ) I + ψ_JJ ∇ᵢJ ∇ⱼJᵀ + ψ_J ∂²J/∂xᵢ∂xⱼ], V = A₀h,
/// ψ_J = (λ̂ ln J − μ)/J, ψ_JJ = (μ + λ̂ − λ̂ ln J)/J².
pub fn membrane(x0: &[Vector3<f64>; 3], x: &[Vector3<f64>; 3], mat: &ShellMaterial) -> Local<3> {
    let r = Reference::new(x0);
    let (lambda, mu) = mat.plane_stress_lame();
    let vol = r.area * mat.thickness;
    let g = &r.shape_grad;
    let f: Matrix3<f64> = x.iter().zip(g).map(|(xi, gi)| xi * gi.transpose()).sum();
    let a = (x[1] - x[0]).cross(&(x[2] - x[0]));
    let norm_a = a.norm();
    let n = a / norm_a;
    let two_a0 = 2.0 * r.area;
    let j = norm_a / two_a0;
    // Small strains cancel between the terms; written through E = ½(FᵀF − I) they do not:
    // J² − 1 = 2 tr E + 4 det E = q, ln J = ½ ln(1 + q), ½(I₁ − 2) − ln J = ½(q − ln(1 + q)) − 2 det E.
    let plane = Matrix3::identity() - r.normal * r.normal.transpose();
    let strain = (f.transpose() * f - plane) * 0.5;
    let tr = strain.trace();
    let det = 0.5 * (tr * tr - (strain * strain).trace());
    let q = 2.0 * tr + 4.0 * det;
    let ln_j = 0.5 * q.ln_1p();
    let psi_j = (lambda * ln_j - mu) / j;
    let psi_jj = (mu + lambda - lambda * ln_j) / (j * j);
    let w: [Vector3<f64>; 3] = from_fn(|i| x[(i + 1) % 3] - x[(i + 2) % 3]);
    let w_cross: [Matrix3<f64>; 3] = from_fn(|i| w[i].cross_matrix());
    // Dᵢᵀâ = wᵢ × â = 2A₀ ∇ᵢJ.
    let grad_j: [Vector3<f64>; 3] = from_fn(|i| w[i].cross(&n) / two_a0);
    let skew_n = n.cross_matrix();
    // Second Piola–Kirchhoff stress S = 2μ E C⁻¹ + λ̂ ln J C⁻¹ (C⁻¹ on the reference plane).
    let c_inv = (f.transpose() * f + r.normal * r.normal.transpose())
        .try_inverse()
        .unwrap_or_else(Matrix3::zeros)
        - r.normal * r.normal.transpose();
    let stress = (strain * c_inv) * (2.0 * mu) + c_inv * (lambda * ln_j);
    let mut out = Local::zero();
    out.energy = vol * (mu * (0.5 * x_minus_ln_1p(q) - 2.0 * det) + 0.5 * lambda * ln_j * ln_j);
    out.grad = from_fn(|i| f * (stress * g[i]) * vol);
    out.hess = from_fn(|i| {
        from_fn(|k| {
            // ∂²|a|/∂xᵢ∂xₖ = (Dᵢᵀ Dₖ − (Dᵢᵀâ)(Dₖᵀâ)ᵀ)/|a| + â·∂²a, Dᵢ = −[wᵢ]×.
            let di_dk = -(w_cross[i] * w_cross[k]);
            let projection = grad_j[i] * grad_j[k].transpose() * (two_a0 * two_a0);
            let curvature = if k == (i + 1) % 3 {
                -skew_n
            } else if k == (i + 2) % 3 {
                skew_n
            } else {
                Matrix3::zeros()
            };
            let hess_j = ((di_dk - projection) / norm_a + curvature) / two_a0;
            (Matrix3::identity() * (mu * g[i].dot(&g[k]))
                + grad_j[i] * grad_j[k].transpose() * psi_jj
                + hess_j * psi_j)
                * vol
        })
    });
    out
}

/// Node coefficients of the hinge vectors (e, f, g) = (b − a, c − a, d − b).
const HINGE_VECTORS: [[f64; 4]; 3] = [
    [-1.0, 1.0, 0.0, 0.0],
    [-1.0, 0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0, 1.0],
];

fn hinge_vectors(p: &[Vector3<f64>; 4]) -> [Vector3<f64>; 3] {
    [p[1] - p[0], p[2] - p[0], p[3] - p[1]]
}

/// Dihedral angle θ ∈ (−π, π] of a hinge [a, b, c, d]; see [`hinge_bending`] for the sign.
pub fn dihedral_angle(p: &[Vector3<f64>; 4]) -> f64 {
    let [e, f, g] = hinge_vectors(p);
    let cos_like = e.dot(&f) * e.dot(&g) - e.norm_squared() * f.dot(&g);
    let sin_like = -e.norm() * e.dot(&f.cross(&g));
    sin_like.atan2(cos_like)
}

/// θ = atan2(y, x) and its exact gradient and Hessian with respect to the hinge vectors (e, f, g),
/// through the polynomial invariants x = N₁·N₂ = (e·f)(e·g) − |e|²(f·g) and y = −|e| [e, f, g]
/// (the Binet–Cauchy identity and N₁×N₂ = −[e, f, g] e for N₁ = e×f, N₂ = g×e), using
/// ∇θ = (x∇y − y∇x)/r², ∇²θ = (x∇²y − y∇²x − ∇θ wᵀ − w ∇θᵀ)/r², w = x∇x + y∇y, r² = x² + y².
fn dihedral_derivatives(u: &[Vector3<f64>; 3]) -> (f64, [Vector3<f64>; 3], Blocks<3>) {
    let [e, f, g] = *u;
    let (ef, eg, fg, ee) = (e.dot(&f), e.dot(&g), f.dot(&g), e.norm_squared());
    let len = ee.sqrt();
    let id = Matrix3::identity();
    let zero = Matrix3::zeros();

    let x = ef * eg - ee * fg;
    let dx = [
        f * eg + g * ef - e * (2.0 * fg),
        e * eg - g * ee,
        e * ef - f * ee,
    ];
    let hx_ef = id * eg + g * e.transpose() - e * g.transpose() * 2.0;
    let hx_eg = id * ef + f * e.transpose() - e * f.transpose() * 2.0;
    let hx_fg = e * e.transpose() - id * ee;
    let hx = [
        [
            f * g.transpose() + g * f.transpose() - id * (2.0 * fg),
            hx_ef,
            hx_eg,
        ],
        [hx_ef.transpose(), zero, hx_fg],
        [hx_eg.transpose(), hx_fg.transpose(), zero],
    ];

    // y = −|e| V with the triple product V = e·(f×g), trilinear.
    let triple = e.dot(&f.cross(&g));
    let dv = [f.cross(&g), g.cross(&e), e.cross(&f)];
    let hv = [
        [zero, -hat(&g), hat(&f)],
        [hat(&g), zero, -hat(&e)],
        [-hat(&f), hat(&e), zero],
    ];
    let dlen = [e / len, Vector3::zeros(), Vector3::zeros()];
    let y = -len * triple;
    let dy: [Vector3<f64>; 3] = from_fn(|k| -(dv[k] * len + dlen[k] * triple));
    let mut hy: Blocks<3> = from_fn(|k| {
        from_fn(|l| -(hv[k][l] * len + dlen[k] * dv[l].transpose() + dv[k] * dlen[l].transpose()))
    });
    hy[0][0] -= (id - e * e.transpose() / ee) * (triple / len);

    let r2 = x * x + y * y;
    let dth: [Vector3<f64>; 3] = from_fn(|k| (dy[k] * x - dx[k] * y) / r2);
    let w: [Vector3<f64>; 3] = from_fn(|k| dx[k] * x + dy[k] * y);
    let hth = from_fn(|k| {
        from_fn(|l| {
            (hy[k][l] * x - hx[k][l] * y - dth[k] * w[l].transpose() - w[k] * dth[l].transpose())
                / r2
        })
    });
    (y.atan2(x), dth, hth)
}

/// Discrete-shell hinge bending of nodes [a, b, c, d]: hinge edge (a, b) shared by the
/// consistently oriented triangles (a, b, c) and (b, a, d) (Grinspun et al. 2003).
///
/// U = k · 3|ē|²/(Ā₁+Ā₂) · (θ − θ̄)², k = D/6, with the edge length |ē|, triangle areas Ā₁, Ā₂ and
/// dihedral angle θ̄ of `x0`, and θ − θ̄ wrapped to [−π, π).
///
/// Sign: θ is the angle from n₁ ∝ (b−a)×(c−a) to n₂ ∝ (a−b)×(d−b) about b − a, positive when the
/// wings fold away from the normals (convex on the normal side, as on a closed surface with
/// outward normals). It is evaluated as atan2 of two polynomials (see `dihedral_derivatives`),
/// robust at every angle; relabelling the hinge as [b, a, d, c] leaves it unchanged.
///
/// Calibration of k: on a sheet bent onto a cylinder of curvature κ whose axis runs along a family
/// of edges with one edge of it in every triangle, every face contains the axis, so only those edges
/// fold, each by exactly θ = κ(h₁+h₂)/2 (h the heights over the edge), and their diamonds
/// A₁+A₂ = |e|(h₁+h₂)/2 tile the sheet: Σ 3k|e|²θ²/(A₁+A₂) = 3kκ² A ≡ (D/2)κ² A, so k = D/6.
/// For other axis directions the limit depends on the mesh: on a right-triangle grid with cells
/// split along (1, 1) it is (1 − sin 2ψ + sin² 2ψ)(D/2)κ² A for an axis at angle ψ to the grid,
/// from 3/4 (ψ = 15°, 75°) through 1 (0°, 45°, 90°) to 3 (135°); equilateral meshes are isotropic.
///
/// Hessian: exact, by the chain rule through the atan2 of the polynomial invariants (derived here
/// rather than transcribed from Tamstorf & Grinspun 2013, "Discrete bending forces and their
/// Jacobians"), checked against finite differences.
pub fn hinge_bending(
    x0: &[Vector3<f64>; 4],
    x: &[Vector3<f64>; 4],
    mat: &ShellMaterial,
) -> Local<4> {
    let [e0, f0, g0] = hinge_vectors(x0);
    let area_sum = 0.5 * (e0.cross(&f0).norm() + g0.cross(&e0).norm());
    let k = mat.bending_stiffness() / 6.0;
    let weight = k * 3.0 * e0.norm_squared() / area_sum;
    let (theta, dth, hth) = dihedral_derivatives(&hinge_vectors(x));
    let delta = (theta - dihedral_angle(x0) + PI).rem_euclid(TAU) - PI;
    let grad = dth.map(|d| d * (2.0 * weight * delta));
    let hess = from_fn(|i| {
        from_fn(|j| (dth[i] * dth[j].transpose() + hth[i][j] * delta) * (2.0 * weight))
    });
    pull_back(&HINGE_VECTORS, weight * delta * delta, &grad, &hess)
}

/// Dihedral angle θ of a hinge [a, b, c, d] (sign as in [`hinge_bending`]) with its exact
/// gradient and Hessian with respect to the four nodes (returned as the `energy`, `grad` and
/// `hess` of a [`Local`]).
pub fn dihedral(x: &[Vector3<f64>; 4]) -> Local<4> {
    let (theta, dth, hth) = dihedral_derivatives(&hinge_vectors(x));
    pull_back(&HINGE_VECTORS, theta, &dth, &hth)
}

/// Bending of one triangle through its discrete shape operator (Grinspun, Gingold, Reisman &
/// Zorin 2006, "Computing discrete shape operators on general meshes", the edge-based form):
/// S = Σᵢ (θᵢ − θ̄ᵢ) lᵢ/(2A) tᵢ tᵢᵀ over the triangle's interior edges i (tᵢ the in-plane unit
/// normal of edge i, lᵢ its length, A the triangle's area, all in the reference), with the plate
/// energy U = A (D/2) [(1 − ν) tr S² + ν (tr S)²] (Kirchhoff plate, both curvatures and the
/// Poisson coupling). Unlike a sum of hinge energies, S is a tensor: on a grid it is exact for
/// cylinders along the grid lines and carries no mesh-orientation bias in the energy's form.
///
/// Nodes: [v₀, v₁, v₂, o₀, o₁, o₂], the triangle counter-clockwise and oᵢ the vertex across edge
/// i = (v_{i+1}, v_{i+2}) in the neighbouring triangle; `interior[i]` false for a boundary edge
/// (its oᵢ is then ignored and the edge adds no curvature). Hessian exact.
pub fn shape_operator_bending(
    x0: &[Vector3<f64>; 6],
    x: &[Vector3<f64>; 6],
    interior: [bool; 3],
    mat: &ShellMaterial,
) -> Local<6> {
    fold_quadratic(
        x0,
        x,
        interior,
        &shape_operator_stiffness(x0, interior, mat),
    )
}

/// K of [`shape_operator_bending`]'s U = ½ δθᵀ K δθ: it depends on the reference only.
pub fn shape_operator_stiffness(
    x0: &[Vector3<f64>; 6],
    interior: [bool; 3],
    mat: &ShellMaterial,
) -> [[f64; 3]; 3] {
    let area = 0.5 * (x0[1] - x0[0]).cross(&(x0[2] - x0[0])).norm();
    let normal = (x0[1] - x0[0]).cross(&(x0[2] - x0[0])) / (2.0 * area);
    let mut t = [Vector3::zeros(); 3];
    let mut c = [0.0; 3];
    for i in 0..3 {
        let e = x0[(i + 2) % 3] - x0[(i + 1) % 3];
        t[i] = e.cross(&normal).normalize();
        c[i] = if interior[i] {
            e.norm() / (2.0 * area)
        } else {
            0.0
        };
    }
    // U = ½ δθᵀ K δθ with K_ij = A D c_i c_j [(1 − ν)(t_i·t_j)² + ν].
    let (d, nu) = (mat.bending_stiffness(), mat.poisson_ratio);
    from_fn(|i| from_fn(|j| area * d * c[i] * c[j] * ((1.0 - nu) * t[i].dot(&t[j]).powi(2) + nu)))
}

/// The patch nodes of the hinge of edge i, in the order of [`dihedral`]: [v_{i+1}, v_{i+2}, v_i, o_i].
pub const fn fold_hinge(i: usize) -> [usize; 4] {
    [(i + 1) % 3, (i + 2) % 3, i, 3 + i]
}

/// δθ = θ − θ̄ wrapped to [−π, π).
pub fn fold_angle(theta: f64, theta0: f64) -> f64 {
    (theta - theta0 + PI).rem_euclid(TAU) - PI
}

/// U = ½ δθᵀ K δθ over the fold angles δθᵢ = θᵢ − θ̄ᵢ of the interior edges of a 6-node patch
/// (layout of [`shape_operator_bending`]), with its exact gradient and Hessian.
fn fold_quadratic(
    x0: &[Vector3<f64>; 6],
    x: &[Vector3<f64>; 6],
    interior: [bool; 3],
    k: &[[f64; 3]; 3],
) -> Local<6> {
    let hinge = |p: &[Vector3<f64>; 6], i: usize| fold_hinge(i).map(|n| p[n]);
    let locals: [Option<Local<4>>; 3] = from_fn(|i| interior[i].then(|| dihedral(&hinge(x, i))));
    let folds: [Option<Fold<'_>>; 3] = from_fn(|i| {
        locals[i].as_ref().map(|l| Fold {
            theta: l,
            nodes: fold_hinge(i),
            delta: fold_angle(l.energy, dihedral_angle(&hinge(x0, i))),
        })
    });
    fold_energy(k, &folds)
}

/// One interior edge of a patch for [`fold_energy`]: its dihedral angle θ with gradient and
/// Hessian over four hinge nodes (a [`dihedral`]), the patch nodes those are, and δθ.
pub struct Fold<'a> {
    pub theta: &'a Local<4>,
    pub nodes: [usize; 4],
    pub delta: f64,
}

/// U = ½ δθᵀ K δθ over a patch's folds (`None` for a boundary edge), with gradient and Hessian
/// over the patch's six nodes: ∇U = Σᵢ (K δθ)ᵢ ∇θᵢ, ∇²U = Σᵢ (K δθ)ᵢ ∇²θᵢ + Σᵢⱼ Kᵢⱼ ∇θᵢ ∇θⱼᵀ.
pub fn fold_energy(k: &[[f64; 3]; 3], folds: &[Option<Fold<'_>>; 3]) -> Local<6> {
    let dtheta: [f64; 3] = from_fn(|i| folds[i].as_ref().map_or(0.0, |f| f.delta));
    let kd: [f64; 3] = from_fn(|i| (0..3).map(|j| k[i][j] * dtheta[j]).sum());
    let mut out = Local::<6>::zero();
    out.energy = 0.5 * (0..3).map(|i| kd[i] * dtheta[i]).sum::<f64>();
    for (i, fi) in folds.iter().enumerate() {
        let Some(fi) = fi else { continue };
        let li = fi.theta;
        for (a, &na) in fi.nodes.iter().enumerate() {
            out.grad[na] += li.grad[a] * kd[i];
            for (b, &nb) in fi.nodes.iter().enumerate() {
                out.hess[na][nb] += li.hess[a][b] * kd[i];
            }
        }
        for (j, fj) in folds.iter().enumerate() {
            let Some(fj) = fj else { continue };
            let lj = fj.theta;
            for (a, &na) in fi.nodes.iter().enumerate() {
                for (b, &nb) in fj.nodes.iter().enumerate() {
                    out.hess[na][nb] += li.grad[a] * lj.grad[b].transpose() * k[i][j];
                }
            }
        }
    }
    out
}

/// Bending of one triangle through a curvature fitted over it and its three neighbours (Phaal
/// & Calladine 1992, "A simple class of finite elements for plate and shell problems", Int. J.
/// Numer. Meth. Eng. 35). The heights of the vertices oᵢ across the edges over the triangle's
/// plane, hᵢ = d̄ᵢ δθᵢ (d̄ᵢ the reference distance of oᵢ from edge i, δθᵢ = θᵢ − θ̄ᵢ its fold),
/// are fitted by the quadratic w = Σⱼ βⱼ λⱼ₊₁λⱼ₊₂ (λ the barycentric coordinates, so w vanishes
/// at the triangle's vertices), evaluated at oᵢ unfolded into the triangle's plane: h = M β. Its
/// curvature S = ∇²w is exact for every uniform curvature, twist included, and
/// U = A (D/2) [(1 − ν) tr S² + ν (tr S)²] = ½ βᵀ G β. A boundary edge has no vertex across it;
/// its row of M is replaced by the free-edge condition that no bending moment acts normal to
/// the edge, nᵀ [(1 − ν) S + ν tr S] n = 0, so the fit stays exact for every uniform curvature
/// a free edge carries (a bend along it, a twist): β = C⁻¹ (h_I, 0) over the interior edges I.
/// U is quadratic in δθ, so its Hessian is exact as in [`shape_operator_bending`]. Nodes and
/// `interior` as there.
pub fn fitted_bending(
    x0: &[Vector3<f64>; 6],
    x: &[Vector3<f64>; 6],
    interior: [bool; 3],
    mat: &ShellMaterial,
) -> Local<6> {
    fold_quadratic(x0, x, interior, &fitted_stiffness(x0, interior, mat))
}

/// K of [`fitted_bending`]'s U = ½ δθᵀ K δθ: it depends on the reference only.
pub fn fitted_stiffness(
    x0: &[Vector3<f64>; 6],
    interior: [bool; 3],
    mat: &ShellMaterial,
) -> [[f64; 3]; 3] {
    let r = Reference::new(&[x0[0], x0[1], x0[2]]);
    let g = &r.shape_grad;
    let (d, nu) = (mat.bending_stiffness(), mat.poisson_ratio);
    // Hessians Gⱼ = ∇λⱼ₊₁∇λⱼ₊₂ᵀ + ∇λⱼ₊₂∇λⱼ₊₁ᵀ of the basis, and G_jk = A D [(1 − ν) Gⱼ:Gₖ + ν tr Gⱼ tr Gₖ].
    let pair = |j: usize| (g[(j + 1) % 3], g[(j + 2) % 3]);
    let gram = nalgebra::Matrix3::from_fn(|j, k| {
        let ((a, b), (p, q)) = (pair(j), pair(k));
        let contraction = 2.0 * (a.dot(&p) * b.dot(&q) + a.dot(&q) * b.dot(&p));
        r.area * d * ((1.0 - nu) * contraction + nu * 4.0 * a.dot(&b) * p.dot(&q))
    });
    // Unfolded opposite vertices: distance d̄ᵢ from edge i, on its far side.
    let mut dist = [0.0; 3];
    let mut m = nalgebra::Matrix3::zeros();
    for i in 0..3 {
        let (a, b) = (x0[(i + 1) % 3], x0[(i + 2) % 3]);
        let e = (b - a).normalize();
        let rel = x0[3 + i] - a;
        let along = rel.dot(&e);
        dist[i] = (rel - e * along).norm();
        let out = e.cross(&r.normal); // outward for a counter-clockwise triangle
        let p = a + e * along + out * dist[i];
        let lam: [f64; 3] = from_fn(|k| {
            let base = if k == 0 { 1.0 } else { 0.0 };
            base + g[k].dot(&(p - x0[0]))
        });
        for j in 0..3 {
            m[(i, j)] = lam[(j + 1) % 3] * lam[(j + 2) % 3];
        }
    }
    // Boundary edges: no bending moment normal to the edge, in place of a height.
    let mut c = m;
    for i in (0..3).filter(|&i| !interior[i]) {
        let n = (x0[(i + 2) % 3] - x0[(i + 1) % 3])
            .cross(&r.normal)
            .normalize();
        for j in 0..3 {
            let (a, b) = pair(j);
            c[(i, j)] = 2.0 * ((1.0 - nu) * n.dot(&a) * n.dot(&b) + nu * a.dot(&b));
        }
    }
    let q = c
        .try_inverse()
        .map_or_else(nalgebra::Matrix3::zeros, |c_inv| {
            c_inv.transpose() * gram * c_inv
        });
    from_fn(|i| {
        from_fn(|j| {
            if interior[i] && interior[j] {
                q[(i, j)] * dist[i] * dist[j]
            } else {
                0.0
            }
        })
    })
}

/// Hard-magnetic energy U = −V (F M̃)·B [J] of one triangle of thickness `thickness` [m] in the
/// uniform field `b` [T], V = A₀h.
///
/// Kirchhoff–Love map of the reference magnetization `m_ref` [A/m] (a vector in the frame of
/// `x0`): F M̃ = Σᵢ xᵢ (∇Nᵢ·M̃) + (M̃·n₀) n, i.e. the in-plane part follows the in-plane
/// deformation gradient and the normal part the current unit normal n = N/|N|,
/// N = (x₁−x₀)×(x₂−x₀) (n₀ likewise from `x0`). A uniform field exerts no net force, only the couple
/// Σᵢ xᵢ × (−∇ᵢU) = V (F M̃) × B.
///
/// Hessian: exact. The in-plane part is linear in x. For the normal part, with β = n·B,
/// ∂(n·B)/∂N = (B − βn)/|N| and ∂²(n·B)/∂N² = (3β nnᵀ − β I − Bnᵀ − nBᵀ)/|N|², carried to the edges
/// e₁ = x₁−x₀, e₂ = x₂−x₀ with ∂N/∂e₁ = −[e₂]×, ∂N/∂e₂ = [e₁]× and the bilinear term of
/// N = e₁ × e₂.
pub fn magnetic(
    x0: &[Vector3<f64>; 3],
    x: &[Vector3<f64>; 3],
    m_ref: &Vector3<f64>,
    thickness: f64,
    b: &Vector3<f64>,
) -> Local<3> {
    let r = Reference::new(x0);
    let vol = r.area * thickness;
    let (e1, e2) = (x[1] - x[0], x[2] - x[0]);
    let big_n = e1.cross(&e2);
    let len = big_n.norm();
    let n = big_n / len;
    let beta = n.dot(b);
    let dn = (b - n * beta) / len;
    let hn = (n * n.transpose() * (3.0 * beta)
        - Matrix3::identity() * beta
        - b * n.transpose()
        - n * b.transpose())
        / (len * len);
    let (j1, j2) = (-hat(&e2), hat(&e1));
    let h12 = j1.transpose() * hn * j2 - hat(&dn);
    let scale = -vol * m_ref.dot(&r.normal);
    let grad = [j1.transpose() * dn * scale, j2.transpose() * dn * scale];
    let hess = [
        [j1.transpose() * hn * j1 * scale, h12 * scale],
        [h12.transpose() * scale, j2.transpose() * hn * j2 * scale],
    ];
    let mut out = pull_back(
        &[[-1.0, 1.0, 0.0], [-1.0, 0.0, 1.0]],
        scale * beta,
        &grad,
        &hess,
    );
    // In-plane part −V Σᵢ (∇Nᵢ·M̃)(xᵢ·B).
    for ((gi, xi), out_gi) in r.shape_grad.iter().zip(x).zip(&mut out.grad) {
        let wi = -vol * gi.dot(m_ref);
        out.energy += wi * xi.dot(b);
        *out_gi += b * wi;
    }
    out
}

/// Current magnetic moment V F M̃ [A m²] of one triangle (the couple on it is this × B), with the
/// same Kirchhoff–Love map of the reference magnetization as [`magnetic`].
pub fn magnetic_moment(
    x0: &[Vector3<f64>; 3],
    x: &[Vector3<f64>; 3],
    m_ref: &Vector3<f64>,
    thickness: f64,
) -> Vector3<f64> {
    let r = Reference::new(x0);
    let n = (x[1] - x[0]).cross(&(x[2] - x[0])).normalize();
    let in_plane: Vector3<f64> = r
        .shape_grad
        .iter()
        .zip(x)
        .map(|(g, xi)| xi * g.dot(m_ref))
        .sum();
    (in_plane + n * m_ref.dot(&r.normal)) * (r.area * thickness)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;
    use std::collections::BTreeMap;

    /// A millimetre-scale elastomer film.
    const MAT: ShellMaterial = ShellMaterial {
        youngs_modulus: 1.0e6,
        poisson_ratio: 0.35,
        thickness: 1.0e-4,
    };

    fn mm(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z) * 1.0e-3
    }

    fn rotation(axis: Vector3<f64>, angle: f64) -> Rotation3<f64> {
        Rotation3::from_scaled_axis(axis.normalize() * angle)
    }

    /// 1 rad about an oblique axis.
    fn oblique() -> Rotation3<f64> {
        rotation(Vector3::new(1.0, -2.0, 0.7), 1.0)
    }

    fn reference_triangle() -> [Vector3<f64>; 3] {
        [mm(0.1, -0.2, 0.0), mm(1.2, 0.1, 0.0), mm(0.4, 0.9, 0.0)]
    }

    /// Hinge [a, b, c, d] in the plane z = 0, c on the left of a → b, d on the right.
    fn reference_hinge() -> [Vector3<f64>; 4] {
        [
            mm(0.0, 0.0, 0.0),
            mm(1.0, 0.1, 0.0),
            mm(0.3, 0.8, 0.0),
            mm(0.7, -0.9, 0.0),
        ]
    }

    /// Moderate stretch and shear, a large rotation and a translation, node by node `jitter`.
    fn deform<const N: usize>(
        x0: &[Vector3<f64>; N],
        jitter: &[Vector3<f64>; N],
    ) -> [Vector3<f64>; N] {
        let a = Matrix3::new(1.2, 0.15, 0.05, -0.1, 0.9, 0.1, 0.05, 0.1, 1.1);
        let q = rotation(Vector3::new(0.3, 1.0, -0.4), 2.0);
        from_fn(|i| q * (a * x0[i] + jitter[i]) + mm(0.2, -0.1, 0.3))
    }

    /// Central differences of the energy against the gradient and of the gradient against the
    /// Hessian, errors relative to the largest gradient / Hessian entry.
    fn check<const N: usize>(
        eval: impl Fn(&[Vector3<f64>; N]) -> Local<N>,
        x: &[Vector3<f64>; N],
        tol: f64,
    ) {
        let step = 1.0e-6 * (x[1] - x[0]).norm();
        let l = eval(x);
        let g_scale = l.grad.iter().map(|g| g.amax()).fold(0.0, f64::max);
        let h_scale = l
            .hess
            .iter()
            .flatten()
            .map(|h| h.amax())
            .fold(0.0, f64::max);
        for i in 0..N {
            for k in 0..3 {
                let (mut p, mut m) = (*x, *x);
                p[i][k] += step;
                m[i][k] -= step;
                let (lp, lm) = (eval(&p), eval(&m));
                let de = (lp.energy - lm.energy) / (2.0 * step);
                assert!(
                    (de - l.grad[i][k]).abs() <= tol * g_scale,
                    "grad {i}.{k}: fd {de} vs {}",
                    l.grad[i][k]
                );
                for j in 0..N {
                    let col = (lp.grad[j] - lm.grad[j]) / (2.0 * step);
                    let an = l.hess[j][i].column(k);
                    assert!(
                        (col - an).amax() <= tol * h_scale,
                        "hess ({j},{i}) col {k}: fd {col} vs {an}"
                    );
                }
            }
        }
    }

    /// The series branch of q − ln(1 + q) meets the direct one at |q| = 1e-2 and keeps the
    /// leading q²/2 at small q.
    #[test]
    fn x_minus_ln_1p_is_accurate() {
        for q in [1e-2_f64, -1e-2] {
            let direct = q - q.ln_1p();
            assert!((x_minus_ln_1p(q * (1.0 - 1e-12)) / direct - 1.0).abs() < 1e-9);
        }
        let q = 1e-7;
        assert!((x_minus_ln_1p(q) / (q * q / 2.0 - q * q * q / 3.0) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn membrane_derivatives() {
        let x0 = reference_triangle();
        let x = deform(
            &x0,
            &[mm(0.0, 0.0, 0.0), mm(0.05, -0.1, 0.2), mm(-0.1, 0.05, -0.1)],
        );
        check(|x| membrane(&x0, x, &MAT), &x, 1e-6);
        // Strongly compressed and sheared, and with an oblique reference triangle.
        let x0 = reference_triangle().map(|p| oblique() * p);
        let x = [mm(0.0, 0.0, 0.0), mm(0.5, 0.4, -0.3), mm(0.6, -0.2, 0.5)];
        check(|x| membrane(&x0, x, &MAT), &x, 1e-6);
    }

    #[test]
    fn membrane_rigid_motion_is_free() {
        let x0 = reference_triangle();
        let x = x0.map(|p| oblique() * p + mm(3.0, -1.0, 2.0));
        let l = membrane(&x0, &x, &MAT);
        let r = Reference::new(&x0);
        let (u_scale, f_scale) = (
            r.area * MAT.membrane_stiffness(),
            r.area * MAT.membrane_stiffness() / 1e-3,
        );
        assert!(l.energy.abs() < 1e-12 * u_scale, "{}", l.energy);
        for g in &l.grad {
            assert!(g.norm() < 1e-12 * f_scale, "{g}");
        }
    }

    /// Stretches s along an in-plane direction and t across it: the energy is the closed form
    /// A₀h [(μ/2)(s² + t² − 2) − μ ln st + (λ̂/2)(ln st)²]; for a small stretch with t = 1 it is
    /// the linear ½ A₀ (Eh/(1−ν²)) ε² (within 1e-3, the next order); and the force needed to
    /// compress keeps growing down to 5 % of the length (St Venant–Kirchhoff's falls to zero).
    #[test]
    fn membrane_stretch_matches_closed_form_and_resists_collapse() {
        let x0 = reference_triangle();
        let r = Reference::new(&x0);
        let d = Vector3::new(0.4_f64.cos(), 0.4_f64.sin(), 0.0);
        let d_perp = r.normal.cross(&d);
        let energy = |s: f64, t: f64| {
            let x = x0.map(|p| {
                oblique()
                    * (p + d * ((s - 1.0) * p.dot(&d)) + d_perp * ((t - 1.0) * p.dot(&d_perp)))
            });
            membrane(&x0, &x, &MAT).energy
        };
        let (lambda, mu) = MAT.plane_stress_lame();
        let vol = r.area * MAT.thickness;
        for (s, t) in [(1.3_f64, 0.9_f64), (0.5, 1.0), (0.2, 1.1)] {
            let ln_j = (s * t).ln();
            let closed =
                vol * (0.5 * mu * (s * s + t * t - 2.0) - mu * ln_j + 0.5 * lambda * ln_j * ln_j);
            assert!((energy(s, t) - closed).abs() < 1e-12 * closed, "{s} {t}");
        }
        let s = 1.0 + 1e-4;
        let eps = 0.5 * (s * s - 1.0);
        let linear = 0.5 * r.area * MAT.membrane_stiffness() * eps * eps;
        assert!((energy(s, 1.0) / linear - 1.0).abs() < 1e-3);
        let force = |s: f64| -(energy(s + 1e-6, 1.0) - energy(s - 1e-6, 1.0)) / 2e-6;
        let forces: Vec<f64> = [0.9, 0.5, 0.2, 0.05].iter().map(|&s| force(s)).collect();
        assert!(
            forces.windows(2).all(|w| w[1] > w[0] && w[0] > 0.0),
            "{forces:?}"
        );
    }

    #[test]
    fn hinge_derivatives() {
        let x0 = reference_hinge();
        // Mild bend, large rotation.
        let x = deform(
            &x0,
            &[
                mm(0.0, 0.0, 0.0),
                mm(0.0, 0.0, 0.05),
                mm(0.0, 0.0, 0.3),
                mm(0.0, 0.1, -0.2),
            ],
        );
        check(|x| hinge_bending(&x0, x, &MAT), &x, 1e-6);
        // Folded past a right angle both ways, and about a curved reference.
        for z in [1.5, -2.0] {
            let x = deform(
                &x0,
                &[
                    mm(0.0, 0.0, 0.0),
                    mm(0.1, 0.0, 0.0),
                    mm(0.0, -0.4, z),
                    mm(0.2, 0.3, z),
                ],
            );
            check(|x| hinge_bending(&x0, x, &MAT), &x, 1e-6);
            let x0c = [
                x0[0],
                x0[1],
                x0[2] + mm(0.0, 0.0, 0.4),
                x0[3] + mm(0.0, 0.0, -0.1),
            ];
            check(|x| hinge_bending(&x0c, x, &MAT), &x, 1e-6);
        }
    }

    /// Hinge along x with wing c at +y and wing d folded by φ about the hinge.
    fn folded(phi: f64) -> [Vector3<f64>; 4] {
        [
            mm(0.0, 0.0, 0.0),
            mm(1.0, 0.0, 0.0),
            mm(0.3, 1.0, 0.0),
            mm(0.6, -phi.cos(), -phi.sin()),
        ]
    }

    #[test]
    fn dihedral_sign_convention_and_symmetries() {
        // d folded away from the normals (+z) by φ gives θ = +φ, towards them θ = −φ.
        for phi in [0.3, 1.5, 2.8, -0.7, -2.5] {
            let theta = dihedral_angle(&folded(phi));
            assert!((theta - phi).abs() < 1e-14, "{theta} vs {phi}");
        }
        let p = deform(&folded(0.9), &[Vector3::zeros(); 4]);
        let theta = dihedral_angle(&p);
        // Relabelling [b, a, d, c] is the same hinge.
        assert!((dihedral_angle(&[p[1], p[0], p[3], p[2]]) - theta).abs() < 1e-14);
        // A mirror image folds the other way.
        let mirrored = p.map(|v| Vector3::new(v.x, v.y, -v.z));
        assert!((dihedral_angle(&mirrored) + theta).abs() < 1e-14);

        // Energy: the calibrated weight, symmetric in the fold direction for a flat reference,
        // and measured from a folded reference.
        let x0 = folded(0.0);
        // k · 3|ē|²/(Ā₁+Ā₂) with |ē| = 1 mm, Ā₁ = Ā₂ = ½ mm².
        let weight = MAT.bending_stiffness() / 6.0 * 3.0;
        for phi in [0.4, -0.4] {
            let u = hinge_bending(&x0, &folded(phi), &MAT).energy;
            assert!((u - weight * 0.16).abs() < 1e-12 * u);
        }
        let (up, down) = (
            hinge_bending(&folded(0.4), &folded(-0.4), &MAT),
            hinge_bending(&folded(0.4), &folded(1.2), &MAT),
        );
        assert!((up.energy - down.energy).abs() < 1e-12 * up.energy);
        assert!((up.energy - weight * 0.64).abs() < 1e-12 * up.energy);
        // Wrapping: a reference fold of 3 and a current one of −3 differ by 2π − 6.
        let wrapped = hinge_bending(&folded(3.0), &folded(-3.0), &MAT).energy;
        let d = TAU - 6.0;
        assert!((wrapped - weight * d * d).abs() < 1e-9 * wrapped);
        // Relabelled hinge: same energy, permuted gradient.
        let q = [p[1], p[0], p[3], p[2]];
        let q0 = [x0[1], x0[0], x0[3], x0[2]];
        let (l, lq) = (hinge_bending(&x0, &p, &MAT), hinge_bending(&q0, &q, &MAT));
        assert!((l.energy - lq.energy).abs() < 1e-12 * l.energy);
        for (i, j) in [(0, 1), (1, 0), (2, 3), (3, 2)] {
            assert!((l.grad[i] - lq.grad[j]).norm() < 1e-10 * l.grad[i].norm());
        }
    }

    #[test]
    fn hinge_rigid_motion_is_free() {
        let flat = reference_hinge();
        let curved = [
            flat[0],
            flat[1],
            flat[2] + mm(0.0, 0.0, 0.5),
            flat[3] + mm(0.0, 0.0, 0.2),
        ];
        let f_scale = MAT.bending_stiffness() / 1e-3;
        for x0 in [flat, curved] {
            let x = x0.map(|p| oblique() * p + mm(3.0, -1.0, 2.0));
            let l = hinge_bending(&x0, &x, &MAT);
            assert!(
                l.energy.abs() < 1e-12 * MAT.bending_stiffness(),
                "{}",
                l.energy
            );
            for g in &l.grad {
                assert!(g.norm() < 1e-12 * f_scale, "{g}");
            }
        }
    }

    /// Interior hinges [a, b, c, d] of an n×n grid of right triangles, cells split along (1, 1),
    /// node (i, j) at index j(n+1) + i.
    fn grid_hinges(n: usize) -> Vec<[usize; 4]> {
        let id = |i: usize, j: usize| j * (n + 1) + i;
        let mut opposite = BTreeMap::new();
        for j in 0..n {
            for i in 0..n {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                for [p, q, r] in [[a, b, c], [a, c, d]] {
                    opposite.insert((p, q), r);
                    opposite.insert((q, r), p);
                    opposite.insert((r, p), q);
                }
            }
        }
        opposite
            .iter()
            .filter(|&(&(p, q), _)| p < q)
            .filter_map(|(&(p, q), &r)| opposite.get(&(q, p)).map(|&s| [p, q, r, s]))
            .collect()
    }

    /// Lattice of the grid in [`grid_hinges`]: node (i, j) at i (h, 0) + j `a2`, cell size h.
    #[derive(Clone, Copy)]
    enum Lattice {
        /// a₂ = (0, h): right triangles, hypotenuses along (1, 1).
        Right,
        /// a₂ = (−h/2, h√3/2): equilateral triangles.
        Equilateral,
    }

    /// An n×n-cell sheet of cell size 50 µm bent onto a cylinder of radius 1 mm whose axis makes
    /// angle `psi` with the first lattice vector: bending energy over the plate value (D/2)κ² A,
    /// for the hinges whose midpoints lie in the central quarter of the sheet (`interior`) or for
    /// all hinges.
    fn cylinder_ratio(lattice: Lattice, n: usize, psi: f64, interior: bool) -> f64 {
        let (h, radius) = (50e-6, 1e-3);
        let a1 = Vector3::new(h, 0.0, 0.0);
        let a2 = match lattice {
            Lattice::Right => Vector3::new(0.0, h, 0.0),
            Lattice::Equilateral => Vector3::new(-h / 2.0, h * 3f64.sqrt() / 2.0, 0.0),
        };
        let node = |k: usize| (k % (n + 1), k / (n + 1));
        let flat: Vec<Vector3<f64>> = (0..(n + 1) * (n + 1))
            .map(|k| {
                let (i, j) = node(k);
                let half = n as f64 / 2.0;
                a1 * (i as f64 - half) + a2 * (j as f64 - half)
            })
            .collect();
        let axis = Vector3::new(psi.cos(), psi.sin(), 0.0);
        let across = Vector3::z().cross(&axis);
        let bent: Vec<Vector3<f64>> = flat
            .iter()
            .map(|p| {
                let (u, v) = (p.dot(&axis), p.dot(&across) / radius);
                axis * u + across * (radius * v.sin()) + Vector3::z() * (radius * (1.0 - v.cos()))
            })
            .collect();
        // Twice the midpoint indices in [n/2, 3n/2): exactly n²/4 hinges of each edge family.
        let central = |s: usize| 2 * s >= n && 2 * s < 3 * n;
        let energy: f64 = grid_hinges(n)
            .iter()
            .filter(|hg| {
                let ((ia, ja), (ib, jb)) = (node(hg[0]), node(hg[1]));
                !interior || (central(ia + ib) && central(ja + jb))
            })
            .map(|hg| hinge_bending(&hg.map(|k| flat[k]), &hg.map(|k| bent[k]), &MAT).energy)
            .sum();
        let cells = if interior { n * n / 4 } else { n * n };
        let area = cells as f64 * a1.cross(&a2).norm();
        energy / (0.5 * MAT.bending_stiffness() / (radius * radius) * area)
    }

    /// k = D/6 reproduces the plate energy exactly for axes along an edge family; the
    /// right-triangle grid gives (1 − sin 2ψ + sin² 2ψ) times it in general, the equilateral mesh
    /// the plate value at every angle (to O((h/R)²)).
    #[test]
    fn cylinder_bending_calibration_and_mesh_orientation() {
        let n = 20;
        for psi in [0.0, PI / 4.0, PI / 2.0] {
            let ratio = cylinder_ratio(Lattice::Right, n, psi, true);
            assert!((ratio - 1.0).abs() < 1e-9, "axis {psi}: {ratio}");
        }
        // Whole sheet: boundary edges carry no hinge (one row of n per family along the axis).
        let whole = cylinder_ratio(Lattice::Right, n, 0.0, false);
        assert!((whole - 0.95).abs() < 1e-9, "{whole}");
        let whole = cylinder_ratio(Lattice::Right, n, PI / 4.0, false);
        assert!((whole - 1.0).abs() < 1e-9, "{whole}");
        for deg in [15.0_f64, 30.0, 60.0, 75.0, 105.0, 120.0, 135.0, 165.0] {
            let psi = deg.to_radians();
            let s = (2.0 * psi).sin();
            let expected = 1.0 - s + s * s;
            let ratio = cylinder_ratio(Lattice::Right, n, psi, true);
            assert!(
                (ratio / expected - 1.0).abs() < 1e-3,
                "axis {deg}°: {ratio} vs {expected}"
            );
            let ratio = cylinder_ratio(Lattice::Equilateral, n, psi, true);
            assert!(
                (ratio - 1.0).abs() < 1e-3,
                "equilateral, axis {deg}°: {ratio}"
            );
        }
    }

    #[test]
    fn magnetic_derivatives() {
        let x0 = reference_triangle();
        let m = Vector3::new(8.0e4, -3.0e4, 5.0e4);
        let b = Vector3::new(0.01, 0.02, -0.015);
        let x = deform(
            &x0,
            &[mm(0.0, 0.0, 0.0), mm(0.05, -0.1, 0.2), mm(-0.1, 0.05, -0.1)],
        );
        check(|x| magnetic(&x0, x, &m, MAT.thickness, &b), &x, 1e-6);
        let x = [mm(0.0, 0.0, 0.0), mm(0.5, 0.4, -0.3), mm(0.6, -0.2, 0.5)];
        check(|x| magnetic(&x0, x, &m, MAT.thickness, &b), &x, 1e-6);
    }

    #[test]
    fn magnetic_rigid_rotation_force_and_couple() {
        let x0 = reference_triangle();
        let vol = Reference::new(&x0).area * MAT.thickness;
        let m = Vector3::new(8.0e4, -3.0e4, 5.0e4);
        let b = Vector3::new(0.01, 0.02, -0.015);
        let scale = vol * m.norm() * b.norm();
        let couple = |x: &[Vector3<f64>; 3], l: &Local<3>| -> Vector3<f64> {
            x.iter().zip(&l.grad).map(|(xi, gi)| xi.cross(&-gi)).sum()
        };
        let net_force = |l: &Local<3>| -> Vector3<f64> { l.grad.iter().sum() };

        // The moment rotates with the material.
        let q = oblique();
        let x = x0.map(|p| q * p + mm(3.0, -1.0, 2.0));
        let l = magnetic(&x0, &x, &m, MAT.thickness, &b);
        assert!((l.energy + vol * (q * m).dot(&b)).abs() < 1e-12 * scale);
        assert!(net_force(&l).norm() < 1e-12 * scale / 1e-3);
        assert!((couple(&x, &l) - (q * m).cross(&b) * vol).norm() < 1e-9 * scale);

        // Rotation about B does no work.
        let about_b = rotation(b, 0.8);
        let u0 = magnetic(&x0, &x, &m, MAT.thickness, &b).energy;
        let u1 = magnetic(&x0, &x.map(|p| about_b * p), &m, MAT.thickness, &b).energy;
        assert!((u0 - u1).abs() < 1e-12 * scale);

        // Field along M̃: no couple, no force.
        let aligned = m * (0.02 / m.norm());
        let l = magnetic(&x0, &x0, &m, MAT.thickness, &aligned);
        assert!(couple(&x0, &l).norm() < 1e-9 * scale);
        assert!(net_force(&l).norm() < 1e-12 * scale / 1e-3);

        // Deformed: still no net force, and the couple is V (F M̃) × B.
        let x = deform(
            &x0,
            &[mm(0.0, 0.0, 0.0), mm(0.05, -0.1, 0.2), mm(-0.1, 0.05, -0.1)],
        );
        let l = magnetic(&x0, &x, &m, MAT.thickness, &b);
        let r = Reference::new(&x0);
        let n = (x[1] - x[0]).cross(&(x[2] - x[0])).normalize();
        let fm: Vector3<f64> = x
            .iter()
            .zip(&r.shape_grad)
            .map(|(xi, gi)| xi * gi.dot(&m))
            .sum::<Vector3<f64>>()
            + n * m.dot(&r.normal);
        assert!((l.energy + vol * fm.dot(&b)).abs() < 1e-12 * scale);
        assert!(net_force(&l).norm() < 1e-12 * scale / 1e-3);
        assert!((couple(&x, &l) - fm.cross(&b) * vol).norm() < 1e-9 * scale);
    }

    /// An in-plane dilation by s scales the in-plane moment by s and leaves the normal one; the
    /// reference frame is arbitrary.
    #[test]
    fn magnetic_in_plane_moment_follows_stretch() {
        let x0 = reference_triangle();
        let vol = Reference::new(&x0).area * MAT.thickness;
        let m = Vector3::new(8.0e4, -3.0e4, 5.0e4);
        let b = Vector3::new(0.01, 0.02, -0.015);
        let s = 1.4;
        let u = magnetic(&x0, &x0.map(|p| p * s), &m, MAT.thickness, &b).energy;
        let expected = -vol * (Vector3::new(m.x * s, m.y * s, m.z)).dot(&b);
        assert!((u - expected).abs() < 1e-12 * vol * m.norm() * b.norm());
        // M̃ lives in the frame of x0: turning both leaves the element unchanged.
        let x = [mm(0.0, 0.0, 0.0), mm(0.5, 0.4, -0.3), mm(0.6, -0.2, 0.5)];
        let q = oblique();
        let u0 = magnetic(&x0, &x, &m, MAT.thickness, &b).energy;
        let u1 = magnetic(&x0.map(|p| q * p), &x, &(q * m), MAT.thickness, &b).energy;
        assert!((u0 - u1).abs() < 1e-12 * vol * m.norm() * b.norm());
    }

    /// The material of the unit-size patch tests of the bending elements.
    const PLATE: ShellMaterial = ShellMaterial {
        youngs_modulus: 2.0,
        poisson_ratio: 0.3,
        thickness: 0.1,
    };

    /// Checks a 6-node patch element `f` at `x0` bent by a smooth field: its gradient and
    /// Hessian against central differences (1e-7 and 1e-6 relative), and zero energy and force
    /// under a rigid motion of the flat patch.
    fn check_patch_element(x0: &[Vector3<f64>; 6], f: impl Fn(&[Vector3<f64>; 6]) -> Local<6>) {
        let bent = x0.map(|p| {
            p + Vector3::new(
                0.1 * p.y,
                -0.05 * p.x,
                0.2 * p.x * p.x - 0.1 * p.y * p.y + 0.05 * p.x * p.y,
            )
        });
        let l0 = f(&bent);
        let h = 1e-6;
        for i in 0..6 {
            for k in 0..3 {
                let (mut p, mut m) = (bent, bent);
                p[i][k] += h;
                m[i][k] -= h;
                let (lp, lm) = (f(&p), f(&m));
                let de = (lp.energy - lm.energy) / (2.0 * h);
                assert!(
                    (de - l0.grad[i][k]).abs() < 1e-7 * (1.0 + de.abs()),
                    "grad {i},{k}: {de} vs {}",
                    l0.grad[i][k]
                );
                for j in 0..6 {
                    let col = (lp.grad[j] - lm.grad[j]) / (2.0 * h);
                    assert!(
                        (col - l0.hess[j][i].column(k)).norm() < 1e-6 * (1.0 + col.norm()),
                        "hess {j},{i} col {k}"
                    );
                }
            }
        }
        let rot = nalgebra::Rotation3::from_axis_angle(
            &nalgebra::Unit::new_normalize(Vector3::new(1.0, 2.0, -0.5)),
            1.0,
        );
        let moved = x0.map(|p| rot * p + Vector3::new(0.3, -0.2, 0.1));
        let r = f(&moved);
        assert!(r.energy.abs() < 1e-14 && r.grad.iter().all(|g| g.norm() < 1e-12));
    }

    /// The shape-operator element: exact derivatives, rigid invariance, and on a right-triangle
    /// patch wrapped exactly onto a cylinder along a grid line it stores (D/2) κ² A per triangle.
    #[test]
    fn shape_operator_bending_derivatives_and_cylinder() {
        let mat = PLATE;
        // Triangle (0,0),(1,0),(0,1) with its grid neighbours across each edge.
        let x0 = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(1.0, 1.0, 0.0),
            Vector3::new(-1.0, 1.0, 0.0),
            Vector3::new(1.0, -1.0, 0.0),
        ];
        let f = |x: &[Vector3<f64>; 6]| shape_operator_bending(&x0, x, [true, true, true], &mat);
        check_patch_element(&x0, f);
        // Cylinder of curvature κ about y, nodes on it: S = κ x̂x̂, U = A (D/2) κ².
        let kappa = 0.05;
        let cyl = x0.map(|p| {
            Vector3::new(
                (kappa * p.x).sin() / kappa,
                p.y,
                (1.0 - (kappa * p.x).cos()) / kappa,
            )
        });
        let u = f(&cyl).energy;
        let expect = 0.5 * 0.5 * mat.bending_stiffness() * kappa * kappa;
        assert!(
            (u / expect - 1.0).abs() < 1e-12,
            "cylinder energy {u} vs {expect}"
        );
    }

    /// The fitted element: exact derivatives (all edges interior, and one boundary edge), rigid
    /// invariance, and the plate energy of every uniform curvature w = ½ xᵀ S x (a bowl, a saddle
    /// and a pure twist) on an irregular patch, to O((κ h)²).
    #[test]
    fn fitted_bending_derivatives_and_uniform_curvatures() {
        let mat = PLATE;
        let x0 = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.1, 0.0),
            Vector3::new(0.2, 0.9, 0.0),
            Vector3::new(1.1, 1.0, 0.0),
            Vector3::new(-0.8, 0.6, 0.0),
            Vector3::new(0.6, -0.9, 0.0),
        ];
        for interior in [[true, true, true], [true, false, true]] {
            check_patch_element(&x0, |x| fitted_bending(&x0, x, interior, &mat));
        }
        let all = [true; 3];
        let area = Reference::new(&[x0[0], x0[1], x0[2]]).area;
        let (d, nu) = (mat.bending_stiffness(), mat.poisson_ratio);
        let eps = 1e-4;
        for (sxx, syy, sxy) in [(1.0, 0.5, 0.0), (1.0, -1.0, 0.3), (0.0, 0.0, 1.0)] {
            let w = |p: &Vector3<f64>| {
                eps * (0.5 * sxx * p.x * p.x + 0.5 * syy * p.y * p.y + sxy * p.x * p.y)
            };
            let x = x0.map(|p| p + Vector3::z() * w(&p));
            let (tr, tr2) = (sxx + syy, sxx * sxx + syy * syy + 2.0 * sxy * sxy);
            let plate = area * 0.5 * d * eps * eps * ((1.0 - nu) * tr2 + nu * tr * tr);
            let u = fitted_bending(&x0, &x, all, &mat).energy;
            assert!(
                (u / plate - 1.0).abs() < 1e-6,
                "S = ({sxx}, {syy}, {sxy}): {u} vs {plate}"
            );
        }
    }
}
