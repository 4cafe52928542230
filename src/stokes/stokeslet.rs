//! Regularized Stokeslets in an infinite fluid (Cortez, Fauci & Medovikov 2005, Phys. Fluids 17,
//! 031504): the velocity at x due to a point force f at y, r = x − y, smoothed by the blob
//! φ_ε(r) = 15ε⁴ / (8π (r² + ε²)^{7/2}):
//!
//! u(x) = [f (r² + 2ε²) + (f·r) r] / (8πμ (r² + ε²)^{3/2}).
//!
//! The blob width ε must follow the point spacing h (mean nearest-neighbour distance): ε = h/2.
//! At a fixed ratio ε/h the error falls roughly like h as the points are refined. With about
//! 2,000 points at ε = h/2 (see the tests): sphere drag +0.6 %, torque +2.1 %; flat disk
//! broadside drag +0.4 %, edgewise +3.0 %, torque about a diameter +1.6 %. Every resistance comes
//! out slightly high, the in-plane ones of a flat body the most.
use super::StokesError;
use crate::numerics::dense::DenseLu;
use crate::numerics::parallel::{self, Par, all_threads};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::{Mat, MatMut};
use nalgebra::{Matrix3, Matrix6, Vector3};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Coefficients (a, b) of the regularized Stokeslet `scale` · 8πμ S_ε(r) = a I + b r rᵀ, for
/// ε² = `eps2`.
#[inline]
fn kernel(r: &Vector3<f64>, eps2: f64, scale: f64) -> (f64, f64) {
    let r2 = r.norm_squared();
    let d2 = r2 + eps2;
    let b = scale / (d2 * d2.sqrt());
    ((r2 + 2.0 * eps2) * b, b)
}

/// Points as three coordinate arrays, so that a kernel over them vectorizes.
#[derive(Debug, Default, Clone)]
pub struct Points {
    xyz: [Vec<f64>; 3],
}

impl Points {
    /// Empties the list, keeping its capacity.
    pub fn clear(&mut self) {
        self.xyz.iter_mut().for_each(Vec::clear);
    }

    /// Appends `p` [m].
    pub fn push(&mut self, p: &Vector3<f64>) {
        for (v, c) in self.xyz.iter_mut().zip(p.iter()) {
            v.push(*c);
        }
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.xyz[0].len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Point `j`.
    pub fn at(&self, j: usize) -> Vector3<f64> {
        Vector3::new(self.xyz[0][j], self.xyz[1][j], self.xyz[2][j])
    }
}

/// The free-space kernel of one target at a run of source points ([`Stokeslets::coefficients`]):
/// r = x − p and (a, b) with G = a I + b r rᵀ, 1/(8πμ) included.
#[derive(Debug, Default)]
pub struct Coefficients {
    r: [Vec<f64>; 3],
    a: Vec<f64>,
    b: Vec<f64>,
}

/// The fluid: viscosity, blob width and an optional no-slip wall, and how its kernels run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stokeslets {
    /// Blob width ε [m]; must follow the point spacing (ε = h/2, see the module docs).
    pub eps: f64,
    /// Dynamic viscosity μ [Pa s].
    pub mu: f64,
    /// Height z [m] of a no-slip plane wall below every point, if any ([`super::wall`]).
    pub wall_z: Option<f64>,
    /// Parallelism of the mobility, velocity and resistance kernels (default: all rayon
    /// threads; [`Par::Seq`] inside an outer parallel loop).
    pub par: Par,
}

impl Stokeslets {
    /// Unbounded fluid.
    pub fn free(eps: f64, mu: f64) -> Self {
        Stokeslets {
            eps,
            mu,
            wall_z: None,
            par: all_threads(),
        }
    }

    /// Checks that ε and μ are positive and finite and the wall, if any, finite.
    pub fn check(&self) -> Result<(), StokesError> {
        check_positive("eps", self.eps)?;
        check_positive("mu", self.mu)?;
        match self.wall_z {
            Some(z) if !z.is_finite() => Err(StokesError::InvalidParameter {
                name: "wall_z",
                value: z,
            }),
            _ => Ok(()),
        }
    }

    /// The 3×3 block G with u(x) = G f for a point force f at y [m s⁻¹ N⁻¹].
    #[inline]
    pub fn block(&self, x: &Vector3<f64>, y: &Vector3<f64>) -> Matrix3<f64> {
        let eps2 = self.eps * self.eps;
        let r = x - y;
        let (a, b) = kernel(&r, eps2, 1.0);
        let mut g = Matrix3::from_diagonal_element(a) + (r * r.transpose()) * b;
        if let Some(z) = self.wall_z {
            g += super::wall::image_block(x, y, z, eps2);
        }
        g * (1.0 / (8.0 * PI * self.mu))
    }

    /// The kernel of target `x` at the points `range` of `p`, into `out` (point `range.start`
    /// first): one pass over plain arrays, which the compiler vectorizes.
    pub fn coefficients(
        &self,
        x: &Vector3<f64>,
        p: &Points,
        range: std::ops::Range<usize>,
        out: &mut Coefficients,
    ) {
        let n = range.len();
        let eps2 = self.eps * self.eps;
        let scale = 1.0 / (8.0 * PI * self.mu);
        for v in out.r.iter_mut().chain([&mut out.a, &mut out.b]) {
            v.resize(n, 0.0);
        }
        let [px, py, pz] = &p.xyz;
        let (px, py, pz) = (&px[range.clone()], &py[range.clone()], &pz[range]);
        let [rx, ry, rz] = &mut out.r;
        let (rx, ry, rz) = (&mut rx[..n], &mut ry[..n], &mut rz[..n]);
        let (a, b) = (&mut out.a[..n], &mut out.b[..n]);
        for j in 0..n {
            let r = Vector3::new(x.x - px[j], x.y - py[j], x.z - pz[j]);
            (rx[j], ry[j], rz[j]) = (r.x, r.y, r.z);
            (a[j], b[j]) = kernel(&r, eps2, scale);
        }
    }

    /// acc += w G(x, p) for the point `j` of the last [`Stokeslets::coefficients`] (at `p`, which
    /// only the wall's image needs).
    #[inline]
    pub fn add_point(
        &self,
        acc: &mut Matrix3<f64>,
        (x, p): (&Vector3<f64>, impl FnOnce() -> Vector3<f64>),
        c: &Coefficients,
        j: usize,
        w: f64,
    ) {
        let (a, b) = (c.a[j] * w, c.b[j] * w);
        let (rx, ry, rz) = (c.r[0][j], c.r[1][j], c.r[2][j]);
        let (bx, by, bz) = (b * rx, b * ry, b * rz);
        let (xy, xz, yz) = (bx * ry, bx * rz, by * rz);
        acc.m11 += a + bx * rx;
        acc.m22 += a + by * ry;
        acc.m33 += a + bz * rz;
        acc.m12 += xy;
        acc.m21 += xy;
        acc.m13 += xz;
        acc.m31 += xz;
        acc.m23 += yz;
        acc.m32 += yz;
        if let Some(z) = self.wall_z {
            let image = super::wall::image_block(x, &p(), z, self.eps * self.eps);
            *acc += image * (w / (8.0 * PI * self.mu));
        }
    }

    /// Dense mobility matrix M (3N×3N, in m s⁻¹ N⁻¹) with u_i = Σ_j M_ij f_j for the N points
    /// `x` [m], written into `m` (resized if needed; no allocation when it already fits). Point i
    /// owns rows and columns 3i..3i+3 (x, y, z). M is symmetric, and positive definite for
    /// distinct points. Built one block column per task, in parallel with [`Stokeslets::par`].
    ///
    /// ε and μ must be positive and finite ([`Stokeslets::check`]): ε = 0 makes the diagonal
    /// NaN.
    pub fn fill_mobility(&self, x: &[Vector3<f64>], m: &mut Mat<f64>) {
        let n = 3 * x.len();
        if m.nrows() != n || m.ncols() != n {
            *m = Mat::zeros(n, n);
        }
        let fill = |(mut block_col, xj): (MatMut<'_, f64>, &Vector3<f64>)| {
            for (i, xi) in x.iter().enumerate() {
                let g = self.block(xi, xj);
                for q in 0..3 {
                    for p in 0..3 {
                        block_col[(3 * i + p, q)] = g[(p, q)];
                    }
                }
            }
        };
        match parallel::kernel(self.par) {
            Par::Seq => {
                for (j, xj) in x.iter().enumerate() {
                    fill((m.as_mut().subcols_mut(3 * j, 3), xj));
                }
            }
            _ => m.par_col_chunks_mut(3).zip(x.par_iter()).for_each(fill),
        }
    }

    /// [`Stokeslets::fill_mobility`] into a new matrix.
    pub fn mobility_matrix(&self, x: &[Vector3<f64>]) -> Mat<f64> {
        let mut m = Mat::zeros(0, 0);
        self.fill_mobility(x, &mut m);
        m
    }

    /// Velocity [m/s] at each of the `targets` [m] due to point forces `f` [N] at `sources`
    /// [m], for flow fields. Parallel over targets ([`Stokeslets::par`]). With ε = 0 (struct built by hand) it is the
    /// singular Stokeslet, valid for targets away from every source.
    ///
    /// # Panics
    /// If `sources` and `f` differ in length.
    pub fn velocity(
        &self,
        targets: &[Vector3<f64>],
        sources: &[Vector3<f64>],
        f: &[Vector3<f64>],
    ) -> Vec<Vector3<f64>> {
        assert_eq!(
            sources.len(),
            f.len(),
            "velocity: one force per source point"
        );
        let at = |x: &Vector3<f64>| {
            sources
                .iter()
                .zip(f)
                .fold(Vector3::zeros(), |u, (y, fk)| u + self.block(x, y) * fk)
        };
        match parallel::kernel(self.par) {
            Par::Seq => targets.iter().map(at).collect(),
            _ => targets.par_iter().map(at).collect(),
        }
    }

    /// Volume flow rate [m³/s] through the square of half-side `half` centred at `center`,
    /// normal to coordinate axis `axis` (0, 1, 2), due to point forces `f` at `sources`:
    /// ∫ u·e_axis dA by the midpoint rule on `n` × `n` cells.
    pub fn flux_through_square(
        &self,
        sources: &[Vector3<f64>],
        f: &[Vector3<f64>],
        center: &Vector3<f64>,
        axis: usize,
        half: f64,
        n: usize,
    ) -> f64 {
        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
        let h = 2.0 * half / n as f64;
        let points: Vec<Vector3<f64>> = (0..n * n)
            .map(|k| {
                let mut p = *center;
                p[a] += -half + h * ((k % n) as f64 + 0.5);
                p[b] += -half + h * ((k / n) as f64 + 0.5);
                p
            })
            .collect();
        self.velocity(&points, sources, f)
            .iter()
            .map(|u| u[axis])
            .sum::<f64>()
            * h
            * h
    }

    /// 6×6 resistance matrix (SI: N s/m, N s, N m s) of a rigid body carried by the force points
    /// `x` [m] (surface or mid-surface points; point forces, so no quadrature weights) about
    /// `center` [m].
    ///
    /// For each of the six unit rigid motions (U = e_x, e_y, e_z, then Ω = e_x, e_y, e_z) it
    /// solves M f = U + Ω × (x − center) with one LU factorization of M (faer, partial
    /// pivoting), and sums the forces and their torques about `center`. Returns R with
    /// (F, T) = −R (U, Ω), F and T being the force and torque the fluid exerts on the body; R is
    /// symmetric positive semi-definite (definite unless the points are collinear).
    pub fn rigid_resistance(
        &self,
        x: &[Vector3<f64>],
        center: &Vector3<f64>,
    ) -> Result<Matrix6<f64>, StokesError> {
        self.check()?;
        if x.is_empty() {
            return Err(StokesError::NoPoints);
        }
        if let Some(index) = x.iter().position(|p| !all_finite(p)) {
            return Err(StokesError::NonFinitePoint { index });
        }
        if !all_finite(center) {
            return Err(StokesError::NonFiniteCenter);
        }
        let arms: Vec<Vector3<f64>> = x.iter().map(|p| p - center).collect();
        let mut lu = DenseLu::new(3 * x.len(), self.par);
        self.fill_mobility(x, &mut lu.lu);
        lu.factor().map_err(|p| StokesError::Singular {
            index: p.index,
            pivot: p.pivot,
            largest: p.largest,
        })?;
        let mut f = rigid_velocities(&arms);
        let mut mem = MemBuffer::new(lu.solve_scratch(6));
        lu.solve_in_place(f.as_mut(), MemStack::new(&mut mem));

        let mut r = Matrix6::zeros();
        for j in 0..6 {
            let col = f.col(j);
            let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
            for (k, arm) in arms.iter().enumerate() {
                let fk = Vector3::new(col[3 * k], col[3 * k + 1], col[3 * k + 2]);
                force += fk;
                torque += arm.cross(&fk);
            }
            // f is the force on the fluid; the fluid pushes back with −f, so R = +Σ.
            r.fixed_view_mut::<3, 1>(0, j).copy_from(&force);
            r.fixed_view_mut::<3, 1>(3, j).copy_from(&torque);
        }
        if r.iter().all(|v| v.is_finite()) {
            Ok(r)
        } else {
            Err(StokesError::NonFiniteSolution)
        }
    }
}

fn check_positive(name: &'static str, value: f64) -> Result<(), StokesError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(StokesError::InvalidParameter { name, value })
    }
}

fn all_finite(p: &Vector3<f64>) -> bool {
    p.iter().all(|v| v.is_finite())
}

/// The six unit rigid-motion velocity fields at the points with lever `arms` (3N×6): columns
/// 0–2 translate along x, y, z; columns 3–5 rotate about x, y, z (u = e × arm).
fn rigid_velocities(arms: &[Vector3<f64>]) -> Mat<f64> {
    let mut u = Mat::zeros(3 * arms.len(), 6);
    for (k, arm) in arms.iter().enumerate() {
        for axis in 0..3 {
            u[(3 * k + axis, axis)] = 1.0;
            let spin = Vector3::ith(axis, 1.0).cross(arm);
            for p in 0..3 {
                u[(3 * k + p, 3 + axis)] = spin[p];
            }
        }
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use faer::linalg::solvers::Solve;

    /// Spiral (Fibonacci) points on a sphere of radius `a` about the origin.
    fn fibonacci_sphere(n: usize, a: f64) -> Vec<Vector3<f64>> {
        let golden = PI * (3.0 - 5f64.sqrt());
        (0..n)
            .map(|k| {
                let z = 1.0 - (2 * k + 1) as f64 / n as f64;
                let rho = (1.0 - z * z).sqrt();
                let phi = golden * k as f64;
                a * Vector3::new(rho * phi.cos(), rho * phi.sin(), z)
            })
            .collect()
    }

    /// Six-patch sphere: an equiangular n×n grid on each cube face, projected on the sphere of
    /// radius `a`. Invariant under inversion x → −x, so non-chiral as a point set.
    fn cube_sphere(n: usize, a: f64) -> Vec<Vector3<f64>> {
        let angle = |i: usize| ((i as f64 + 0.5) / (2 * n) as f64 - 0.25) * PI;
        let mut x = Vec::with_capacity(6 * n * n);
        for axis in 0..3 {
            for sign in [1.0, -1.0] {
                for i in 0..n {
                    for j in 0..n {
                        let mut p = Vector3::ith(axis, 1.0);
                        p[(axis + 1) % 3] = angle(i).tan();
                        p[(axis + 2) % 3] = angle(j).tan();
                        x.push(sign * a * p.normalize());
                    }
                }
            }
        }
        x
    }

    /// Flat disk of radius `a` in the x–y plane: the centre and rings at r = j·a/k, j = 1..=k
    /// (the last on the edge), ring j carrying 2·round(πj) equally spaced points, so that the
    /// spacing is a/k both ways and the set is invariant under inversion.
    fn polar_disk(k: usize, a: f64) -> Vec<Vector3<f64>> {
        let mut x = vec![Vector3::zeros()];
        for j in 1..=k {
            let r = a * j as f64 / k as f64;
            let m = 2 * (PI * j as f64).round() as usize;
            x.extend((0..m).map(|q| {
                let t = 2.0 * PI * q as f64 / m as f64;
                Vector3::new(r * t.cos(), r * t.sin(), 0.0)
            }));
        }
        x
    }

    /// Centred nx×ny lattice of spacing h in the x–y plane.
    fn rect_plate(nx: usize, ny: usize, h: f64) -> Vec<Vector3<f64>> {
        let (cx, cy) = ((nx - 1) as f64 / 2.0, (ny - 1) as f64 / 2.0);
        (0..nx)
            .flat_map(|i| {
                (0..ny).map(move |j| Vector3::new((i as f64 - cx) * h, (j as f64 - cy) * h, 0.0))
            })
            .collect()
    }

    /// Ribbon of length `l` along x and width `w`, twisted by half a turn: a chiral body.
    fn twisted_ribbon(nx: usize, ny: usize, l: f64, w: f64) -> Vec<Vector3<f64>> {
        (0..nx)
            .flat_map(|i| {
                let s = l * i as f64 / (nx - 1) as f64;
                let theta = PI * s / l;
                (0..ny).map(move |j| {
                    let v = w * (j as f64 / (ny - 1) as f64 - 0.5);
                    Vector3::new(s, v * theta.cos(), v * theta.sin())
                })
            })
            .collect()
    }

    /// Mean nearest-neighbour distance h of a point set.
    fn mean_spacing(x: &[Vector3<f64>]) -> f64 {
        let sum: f64 = x
            .par_iter()
            .enumerate()
            .map(|(i, xi)| {
                x.iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, xj)| (xi - xj).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .sum();
        sum / x.len() as f64
    }

    fn centroid(x: &[Vector3<f64>]) -> Vector3<f64> {
        x.iter().sum::<Vector3<f64>>() / x.len() as f64
    }

    /// Resistance at ε = h/2.
    fn resistance_half_spacing(x: &[Vector3<f64>], mu: f64) -> Matrix6<f64> {
        Stokeslets::free(0.5 * mean_spacing(x), mu)
            .rigid_resistance(x, &centroid(x))
            .expect("resistance")
    }

    /// Size of entry (i, j) relative to the diagonal: |A_ij| / sqrt(A_ii A_jj).
    fn off_diagonal(a: &Matrix6<f64>, i: usize, j: usize) -> f64 {
        a[(i, j)].abs() / (a[(i, i)] * a[(j, j)]).sqrt()
    }

    fn index_pairs(
        rows: std::ops::Range<usize>,
        cols: std::ops::Range<usize>,
    ) -> impl Iterator<Item = (usize, usize)> {
        rows.flat_map(move |i| cols.clone().map(move |j| (i, j)))
    }

    /// Largest |R_ij − R_ji| / sqrt(R_ii R_jj).
    fn asymmetry(r: &Matrix6<f64>) -> f64 {
        let skew = r - r.transpose();
        index_pairs(0..6, 0..6)
            .map(|(i, j)| skew[(i, j)].abs() / (r[(i, i)] * r[(j, j)]).sqrt())
            .fold(0.0, f64::max)
    }

    /// Largest translation–rotation coupling of the mobility R⁻¹, relative to its diagonal.
    fn mobility_coupling(r: &Matrix6<f64>) -> f64 {
        let m = r.try_inverse().expect("invertible resistance");
        index_pairs(0..3, 3..6)
            .map(|(i, j)| off_diagonal(&m, i, j))
            .fold(0.0, f64::max)
    }

    fn strictly_decreasing(errors: &[f64]) -> bool {
        errors.windows(2).all(|w| w[1].abs() < w[0].abs())
    }

    /// The kernel over coordinate arrays, weighted into blocks, is w times the block of
    /// [`Stokeslets::block`], in free space and above a wall, for any run of the points.
    #[test]
    fn coefficients_weigh_into_the_block() {
        let x = Vector3::new(0.3, -0.1, 0.2);
        let mut points = Points::default();
        for p in fibonacci_sphere(7, 0.5) {
            points.push(&(p + Vector3::new(0.0, 0.0, 0.6)));
        }
        for wall_z in [None, Some(-0.4)] {
            let fluid = Stokeslets {
                wall_z,
                ..Stokeslets::free(0.05, 1.3)
            };
            let mut c = Coefficients::default();
            fluid.coefficients(&x, &points, 2..6, &mut c);
            for j in 0..4 {
                let p = points.at(j + 2);
                let mut acc = Matrix3::identity();
                fluid.add_point(&mut acc, (&x, || p), &c, j, 0.7);
                let expected = Matrix3::identity() + fluid.block(&x, &p) * 0.7;
                assert_relative_eq!(acc, expected, max_relative = 1e-13);
            }
        }
    }

    #[test]
    fn kernel_at_the_source_and_far_away() {
        let (eps, mu) = (1e-3, 2.0);
        let f = Vector3::new(0.3, -1.2, 0.7);
        let y = Vector3::new(0.1, 0.2, -0.3);
        // At the force point the regularized flow is isotropic: u = f / (4πμε).
        let u0 = Stokeslets::free(eps, mu).velocity(&[y], &[y], &[f])[0];
        assert_relative_eq!(u0, f / (4.0 * PI * mu * eps), max_relative = 1e-14);
        // Far away (|r| = 1000 ε) it is the singular Stokeslet up to O(ε²/r²).
        let r = Vector3::new(0.6, -0.3, 0.7).normalize() * (1e3 * eps);
        let singular = (f + r * (f.dot(&r) / r.norm_squared())) / (8.0 * PI * mu * r.norm());
        let u = Stokeslets::free(eps, mu).velocity(&[y + r], &[y], &[f])[0];
        assert_relative_eq!(u, singular, max_relative = 1e-6);
        assert_relative_eq!(
            Stokeslets::free(0.0, mu).velocity(&[y + r], &[y], &[f])[0],
            singular,
            max_relative = 1e-14
        );
    }

    #[test]
    fn velocity_agrees_with_the_mobility_matrix() {
        let x = fibonacci_sphere(60, 0.7);
        let f: Vec<_> = (0..x.len())
            .map(|k| {
                let t = k as f64;
                Vector3::new(t.sin(), (1.3 * t).cos(), 0.2 * t - 3.0)
            })
            .collect();
        let (eps, mu) = (0.05, 1.5);
        let m = Stokeslets::free(eps, mu).mobility_matrix(&x);
        let mf = &m * Mat::from_fn(3 * x.len(), 1, |i, _| f[i / 3][i % 3]);
        let u = Stokeslets::free(eps, mu).velocity(&x, &x, &f);
        for (k, uk) in u.iter().enumerate() {
            let row = Vector3::new(mf[(3 * k, 0)], mf[(3 * k + 1, 0)], mf[(3 * k + 2, 0)]);
            assert_relative_eq!(*uk, row, max_relative = 1e-12);
        }
        for i in 0..m.nrows() {
            for j in 0..i {
                assert_eq!(m[(i, j)], m[(j, i)], "M not symmetric at ({i}, {j})");
            }
        }
    }

    /// Translating and rotating sphere, spiral points, ε = h/2. Errors seen (drag, torque):
    /// N = 1000: +0.83 %, +3.0 %; N = 2000: +0.58 %, +2.1 %; N = 4000: +0.42 %, +1.5 %.
    #[test]
    fn sphere_drag_and_torque_converge() {
        let (a, mu): (f64, f64) = (1.3e-3, 2.5);
        let mut drag = Vec::new();
        let mut torque = Vec::new();
        for n in [1000, 2000, 4000] {
            let r = resistance_half_spacing(&fibonacci_sphere(n, a), mu);
            assert!(asymmetry(&r) < 1e-8, "N = {n}: R not symmetric");
            drag.push(r[(0, 0)] / (6.0 * PI * mu * a) - 1.0);
            torque.push(r[(3, 3)] / (8.0 * PI * mu * a.powi(3)) - 1.0);
        }
        assert!(
            drag[1].abs() < 0.015 && drag[2].abs() < 0.015,
            "drag {drag:?}"
        );
        assert!(
            torque[1].abs() < 0.025 && torque[2].abs() < 0.02,
            "torque {torque:?}"
        );
        assert!(strictly_decreasing(&drag), "drag {drag:?}");
        assert!(strictly_decreasing(&torque), "torque {torque:?}");
    }

    /// The Stokes flow of a translating sphere, from the solved forces: no slip on the surface
    /// and the exact field u = U·[3a/4r (I + r̂r̂) + a³/4r³ (I − 3r̂r̂)] at r = 2a and 4a, within
    /// 1.5 % (1.1 % seen: the drag error at N = 1000 carries over).
    #[test]
    fn sphere_flow_field() {
        let (a, mu) = (1.0, 1.0);
        let x = fibonacci_sphere(1000, a);
        let eps = 0.5 * mean_spacing(&x);
        let u = Vector3::new(0.2, -0.5, 1.0);
        let rhs = Mat::from_fn(3 * x.len(), 1, |i, _| u[i % 3]);
        let fluid = Stokeslets::free(eps, mu);
        let sol = fluid.mobility_matrix(&x).partial_piv_lu().solve(rhs);
        let f: Vec<_> = (0..x.len())
            .map(|k| Vector3::new(sol[(3 * k, 0)], sol[(3 * k + 1, 0)], sol[(3 * k + 2, 0)]))
            .collect();
        for uk in fluid.velocity(&x, &x, &f) {
            assert_relative_eq!(uk, u, max_relative = 1e-9);
        }
        let dirs = [
            Vector3::x(),
            Vector3::new(1.0, 1.0, 1.0).normalize(),
            -Vector3::z(),
        ];
        for dist in [2.0 * a, 4.0 * a] {
            let targets: Vec<_> = dirs.iter().map(|d| dist * d).collect();
            for (d, ut) in dirs.iter().zip(fluid.velocity(&targets, &x, &f)) {
                let ud = u.dot(d) * d;
                let exact =
                    (u + ud) * (0.75 * a / dist) + (u - 3.0 * ud) * (0.25 * (a / dist).powi(3));
                assert!(
                    (ut - exact).norm() < 0.015 * exact.norm(),
                    "r = {dist}: {ut} vs {exact}"
                );
            }
        }
    }

    /// Flat disk (polar rings, edge ring on the rim), ε = h/2, against Oberbeck's resistances.
    /// Errors seen at N = 491, 1075, 2207: broadside +1.05, +0.60, +0.35 %; edgewise +6.0,
    /// +4.2, +3.0 %; about a diameter +4.3, +2.6, +1.6 %; about the axis +15, +10, +7.2 %.
    #[test]
    fn disk_resistance_converges_to_oberbeck() {
        let (a, mu): (f64, f64) = (2.0e-3, 1.2);
        let (force, moment) = (mu * a, mu * a.powi(3));
        let mut errors = [const { Vec::new() }; 4];
        for k in [12, 18, 26] {
            let r = resistance_half_spacing(&polar_disk(k, a), mu);
            let seen = [
                r[(2, 2)] / (16.0 * force),
                r[(0, 0)] / (32.0 / 3.0 * force),
                r[(3, 3)] / (32.0 / 3.0 * moment),
                r[(5, 5)] / (32.0 / 3.0 * moment),
            ];
            for (e, s) in errors.iter_mut().zip(seen) {
                e.push(s - 1.0);
            }
            // In-plane symmetry of the rings: both edgewise directions, both diameters alike.
            assert_relative_eq!(r[(1, 1)], r[(0, 0)], max_relative = 1e-3);
            assert_relative_eq!(r[(4, 4)], r[(3, 3)], max_relative = 1e-3);
        }
        let [broadside, edgewise, diameter, axis] = &errors;
        let last = |e: &Vec<f64>| e[e.len() - 1].abs();
        assert!(last(broadside) < 0.01, "broadside {broadside:?}");
        assert!(last(edgewise) < 0.035, "edgewise {edgewise:?}");
        assert!(last(diameter) < 0.02, "about a diameter {diameter:?}");
        assert!(last(axis) < 0.08, "about the axis {axis:?}");
        for e in &errors {
            assert!(strictly_decreasing(e), "not converging: {errors:?}");
        }
    }

    /// A plate with a centre of symmetry, spun about its normal through that centre. (About its
    /// centroid, a plate without one feels a force in general.)
    #[test]
    fn plate_spinning_about_its_normal_feels_no_force() {
        let x = rect_plate(41, 9, 2.5e-4);
        let r = resistance_half_spacing(&x, 1.0);
        for i in 0..3 {
            assert!(off_diagonal(&r, i, 5) < 1e-10, "F_{i} from Ω_z: {r}");
        }
    }

    /// Inversion-symmetric point sets, so that the discrete body is non-chiral too (spiral
    /// points are not: their coupling is 5e-4 at N = 1000).
    #[test]
    fn non_chiral_bodies_do_not_translate_under_torque() {
        let sphere = resistance_half_spacing(&cube_sphere(13, 1e-3), 1.0);
        let disk = resistance_half_spacing(&polar_disk(18, 1e-3), 1.0);
        assert!(mobility_coupling(&sphere) < 1e-8, "sphere: {sphere}");
        assert!(mobility_coupling(&disk) < 1e-8, "disk: {disk}");
    }

    /// A chiral body, about a point off its centroid: R couples translation and rotation
    /// strongly, yet stays symmetric and positive definite.
    #[test]
    fn chiral_body_is_reciprocal() {
        let x = twisted_ribbon(60, 8, 5e-3, 1e-3);
        let (eps, mu) = (0.5 * mean_spacing(&x), 3.0);
        let center = centroid(&x) + Vector3::new(1e-3, -2e-4, 3e-4);
        let fluid = Stokeslets::free(eps, mu);
        let r = fluid.rigid_resistance(&x, &center).expect("resistance");
        assert!(
            mobility_coupling(&r) > 1e-2,
            "coupling too weak for a real reciprocity test: {r}"
        );
        assert!(asymmetry(&r) < 1e-8, "R not symmetric: {r}");
        assert!(r.cholesky().is_some(), "R not positive definite: {r}");
        // Against the same resistance through faer's packaged LU: R = Kᵀ M⁻¹ K.
        let arms: Vec<_> = x.iter().map(|p| p - center).collect();
        let k = rigid_velocities(&arms);
        let m_inv_k = fluid.mobility_matrix(&x).partial_piv_lu().solve(&k);
        let reference = k.transpose() * m_inv_k;
        for (i, j) in index_pairs(0..6, 0..6) {
            let scale = (r[(i, i)] * r[(j, j)]).sqrt();
            assert!(
                (r[(i, j)] - reference[(i, j)]).abs() < 1e-10 * scale,
                "({i}, {j})"
            );
        }
    }

    #[test]
    fn unusable_input_is_an_error() {
        let x = fibonacci_sphere(20, 1.0);
        let o = Vector3::zeros();
        for (eps, mu, name) in [(0.0, 1.0, "eps"), (-0.1, 1.0, "eps"), (0.1, f64::NAN, "mu")] {
            assert!(matches!(
                Stokeslets::free(eps, mu).rigid_resistance(&x, &o),
                Err(StokesError::InvalidParameter { name: got, .. }) if got == name
            ));
        }
        assert!(matches!(
            Stokeslets::free(0.1, 1.0).rigid_resistance(&[], &o),
            Err(StokesError::NoPoints)
        ));
        let mut bad = x.clone();
        bad[7].y = f64::INFINITY;
        assert!(matches!(
            Stokeslets::free(0.1, 1.0).rigid_resistance(&bad, &o),
            Err(StokesError::NonFinitePoint { index: 7 })
        ));
        let far = Vector3::new(f64::NAN, 0.0, 0.0);
        assert!(matches!(
            Stokeslets::free(0.1, 1.0).rigid_resistance(&x, &far),
            Err(StokesError::NonFiniteCenter)
        ));
        let mut doubled = x.clone();
        doubled.push(x[3]);
        assert!(matches!(
            Stokeslets::free(0.1, 1.0).rigid_resistance(&doubled, &o),
            Err(StokesError::Singular { .. })
        ));
    }
}
