//! The linear operators of one Newton step: the step Jacobian J = αI + M H, applied matrix-free
//! (one dense mobility product and one sparse Hessian product), and its preconditioner, a dense
//! LU of J from an earlier configuration carried along by the body's rigid rotation since then.
use crate::numerics::dense::{DenseLu, SingularPivot};
use crate::numerics::so3::best_fit_rotation;
use crate::shell::assembly::{Columns, ShellAssembly};
use crate::stokes::film::FilmQuadrature;
use faer::dyn_stack::{MemStack, StackReq};
use faer::linalg::matmul::matmul;
use faer::linalg::temp_mat_scratch;
use faer::mat::AsMatMut;
use faer::matrix_free::{LinOp, Precond};
use faer::reborrow::ReborrowMut;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

/// J = α I + M G⁻¹ H with M the dense mobility (for the film hydrodynamics the collocation
/// matrix, G its weighted mass matrix; G = I for nodal Stokeslets) and H the assembled Hessian.
/// Products with J use M in single precision (`single`): they only steer Newton's update, whose
/// residual is formed with M in double precision, so the converged step is the same while a
/// product reads half the bytes.
pub struct Jacobian<'a> {
    pub alpha: f64,
    pub mobility: MatRef<'a, f64>,
    /// M rounded to single precision.
    pub single: MatRef<'a, f32>,
    pub asm: &'a ShellAssembly,
    pub film: Option<&'a FilmQuadrature>,
}

impl std::fmt::Debug for Jacobian<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Jacobian(α = {}, n = {})",
            self.alpha,
            self.mobility.nrows()
        )
    }
}

impl LinOp<f64> for Jacobian<'_> {
    fn apply_scratch(&self, rhs_ncols: usize, _par: Par) -> StackReq {
        let n = self.nrows();
        temp_mat_scratch::<f64>(n, rhs_ncols).and(StackReq::all_of(&[
            temp_mat_scratch::<f32>(n, rhs_ncols),
            temp_mat_scratch::<f32>(n, rhs_ncols),
        ]))
    }
    fn nrows(&self) -> usize {
        self.mobility.nrows()
    }
    fn ncols(&self) -> usize {
        self.mobility.nrows()
    }
    fn apply(
        &self,
        mut out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        let (n, k) = (rhs.nrows(), rhs.ncols());
        let (mut hv, stack) = faer::linalg::temp_mat_zeroed::<f64, _, _>(n, k, stack);
        let mut hv = hv.as_mat_mut();
        for c in 0..rhs.ncols() {
            let v = rhs.col(c).try_as_col_major().expect("contiguous column");
            let dst = hv
                .rb_mut()
                .col_mut(c)
                .try_as_col_major_mut()
                .expect("contiguous column");
            let dst = dst.as_slice_mut();
            self.asm.hess_apply(v.as_slice(), dst);
            if let Some(film) = self.film {
                film.solve_mass(dst)
                    .expect("the weighted mass matrix is factored and positive definite");
            }
        }
        let (mut hv_single, stack) = faer::linalg::temp_mat_zeroed::<f32, _, _>(n, k, stack);
        let (mut product, _) = faer::linalg::temp_mat_zeroed::<f32, _, _>(n, k, stack);
        let (mut hv_single, mut product) = (hv_single.as_mat_mut(), product.as_mat_mut());
        to_single(hv.as_ref(), hv_single.rb_mut(), Par::Seq);
        matmul(
            product.rb_mut(),
            Accum::Replace,
            self.single,
            hv_single.as_ref(),
            1.0,
            par,
        );
        for c in 0..k {
            for i in 0..n {
                out[(i, c)] = product[(i, c)] as f64 + self.alpha * rhs[(i, c)];
            }
        }
    }
    fn conj_apply(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        self.apply(out, rhs, par, stack)
    }
}

/// LU of J at a reference configuration x_ref. For the body rotated rigidly by R since then,
/// J = Q J_ref Qᵀ with Q = diag(R, …, R) (M and the elastic H rotate with the body), so
/// Q J_ref⁻¹ Qᵀ stays a good approximate inverse through large rotations; deformation and the
/// magnetic Hessian are what make it drift.
pub struct Preconditioner {
    /// J formed in single precision, then its LU: a preconditioner needs no more, and a solve
    /// then reads half the bytes (the forming, the factoring and the solves are bound by
    /// memory traffic).
    lu: DenseLu<f32>,
    /// For a film: G⁻¹ (formed at the first factorization), the nodal mobility M G⁻¹ (columns
    /// grouped by component) and the scratch of its product.
    film: Option<FilmWork>,
    /// α the factor was built with.
    pub alpha: f64,
    /// Configuration of the factor.
    x_ref: Vec<Vector3<f64>>,
    /// Best-fit rotation from x_ref to the current configuration.
    rotation: Matrix3<f64>,
    /// Whether a factor exists.
    pub ready: bool,
    /// How the factor is formed.
    par: Par,
}

/// What a film's factorization keeps between refactorizations.
struct FilmWork {
    inverse: Mat<f32>,
    nodal: Mat<f32>,
    gather: Mat<f32>,
}

impl std::fmt::Debug for Preconditioner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Preconditioner(α = {}, ready = {})",
            self.alpha, self.ready
        )
    }
}

impl Preconditioner {
    /// Workspace for N nodes, factored and applied with `par`; no factor yet.
    pub fn new(nodes: usize, par: Par) -> Self {
        Preconditioner {
            lu: DenseLu::new(3 * nodes, par),
            film: None,
            alpha: 0.0,
            x_ref: vec![Vector3::zeros(); nodes],
            rotation: Matrix3::identity(),
            ready: false,
            par,
        }
    }

    /// Factors J = αI + M H at configuration `x`, formed from the single-precision M.
    pub fn refactor(
        &mut self,
        jac: &Jacobian<'_>,
        x: &[Vector3<f64>],
    ) -> Result<(), SingularPivot> {
        self.ready = false;
        let singular = SingularPivot {
            index: 0,
            pivot: f64::NAN,
            largest: f64::NAN,
        };
        match jac.film {
            Some(film) => {
                if self.film.is_none() {
                    let (rows, n) = (jac.single.nrows(), x.len());
                    self.film = Some(FilmWork {
                        inverse: film.mass_inverse().map_err(|_| singular)?,
                        nodal: Mat::zeros(rows, rows),
                        gather: Mat::zeros(n, rows),
                    });
                }
                let work = self.film.as_mut().expect("film work just formed");
                film.nodal_mobility(
                    jac.single,
                    work.inverse.as_ref(),
                    &mut work.gather,
                    work.nodal.as_mut(),
                    self.par,
                );
                jac.asm.dense_times_hess(
                    work.nodal.as_ref(),
                    Columns::Grouped,
                    self.lu.lu.as_mut(),
                );
            }
            None => jac
                .asm
                .dense_times_hess(jac.single, Columns::Interleaved, self.lu.lu.as_mut()),
        }
        for i in 0..self.lu.lu.nrows() {
            self.lu.lu[(i, i)] += jac.alpha as f32;
        }
        self.lu.factor()?;
        self.alpha = jac.alpha;
        self.x_ref.copy_from_slice(x);
        self.rotation = Matrix3::identity();
        self.ready = true;
        Ok(())
    }

    /// Follows the body to configuration `x`.
    pub fn track(&mut self, x: &[Vector3<f64>]) {
        self.rotation = *best_fit_rotation(&self.x_ref, x).matrix();
    }

    fn rotate(&self, mut v: MatMut<'_, f64>, transpose: bool) {
        let r = if transpose {
            self.rotation.transpose()
        } else {
            self.rotation
        };
        for c in 0..v.ncols() {
            for k in 0..v.nrows() / 3 {
                let w = r * Vector3::new(v[(3 * k, c)], v[(3 * k + 1, c)], v[(3 * k + 2, c)]);
                for p in 0..3 {
                    v[(3 * k + p, c)] = w[p];
                }
            }
        }
    }
}

impl LinOp<f64> for Preconditioner {
    fn apply_scratch(&self, rhs_ncols: usize, _par: Par) -> StackReq {
        self.lu
            .solve_scratch(rhs_ncols)
            .and(temp_mat_scratch::<f32>(self.nrows(), rhs_ncols))
    }
    fn nrows(&self) -> usize {
        self.lu.lu.nrows()
    }
    fn ncols(&self) -> usize {
        self.lu.lu.nrows()
    }
    fn apply(
        &self,
        mut out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        _par: Par,
        stack: &mut MemStack,
    ) {
        out.copy_from(rhs);
        self.rotate(out.rb_mut(), true);
        let (mut single, stack) =
            faer::linalg::temp_mat_zeroed::<f32, _, _>(rhs.nrows(), rhs.ncols(), stack);
        let mut single = single.as_mat_mut();
        to_single(out.as_ref(), single.rb_mut(), Par::Seq);
        self.lu.solve_in_place(single.rb_mut(), stack);
        for c in 0..out.ncols() {
            for (o, v) in out
                .rb_mut()
                .col_mut(c)
                .iter_mut()
                .zip(single.as_ref().col(c).iter())
            {
                *o = *v as f64;
            }
        }
        self.rotate(out, false);
    }
    fn conj_apply(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        self.apply(out, rhs, par, stack)
    }
}

impl Precond<f64> for Preconditioner {}

/// `dst` = `src` rounded to single precision, columns in parallel with `par`.
pub fn to_single(src: MatRef<'_, f64>, dst: MatMut<'_, f32>, par: Par) {
    let copy = |(s, mut d): (MatRef<'_, f64>, MatMut<'_, f32>)| {
        for c in 0..s.ncols() {
            for (di, si) in d.rb_mut().col_mut(c).iter_mut().zip(s.col(c).iter()) {
                *di = *si as f32;
            }
        }
    };
    match crate::numerics::parallel::kernel(par) {
        Par::Seq => copy((src, dst)),
        _ => {
            let chunk = src.ncols().div_ceil(rayon::current_num_threads().max(1));
            src.par_col_chunks(chunk.max(1))
                .zip(dst.par_col_chunks_mut(chunk.max(1)))
                .for_each(copy);
        }
    }
}

/// A column vector of 3N values from node vectors.
pub fn to_column(v: &[Vector3<f64>], out: &mut Mat<f64>) {
    for (k, p) in v.iter().enumerate() {
        for d in 0..3 {
            out[(3 * k + d, 0)] = p[d];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::design_file::load_design;
    use crate::shell::element::ShellMaterial;
    use crate::shell::mesh::mesh_design;
    use crate::stokes::Stokeslets;
    use faer::dyn_stack::MemBuffer;
    use nalgebra::Rotation3;

    /// A bent drag-induced film, coarse mesh, with its assembled Hessian and mobility.
    fn setup() -> (
        crate::shell::mesh::ShellMesh,
        Vec<Vector3<f64>>,
        ShellAssembly,
        Mat<f64>,
    ) {
        let path =
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("designs/drag-induced.toml");
        let d = load_design(&path, &[]).unwrap();
        let mesh = mesh_design(&d, 0.1 * d.length()).unwrap();
        let x: Vec<Vector3<f64>> = mesh
            .nodes
            .iter()
            .map(|p| p + Vector3::new(0.0, 0.0, 0.05 * (p.x / d.length() * 3.0).sin() * d.length()))
            .collect();
        let mut asm = ShellAssembly::new(&mesh).unwrap();
        let mat = ShellMaterial {
            youngs_modulus: d.youngs_modulus(),
            poisson_ratio: d.material.poisson_ratio,
            thickness: d.thickness(),
        };
        asm.assemble(&mesh, &mat, &x, &Vector3::new(0.0, 0.01, 0.01));
        let m = Stokeslets::free(0.5 * mesh.mean_spacing(), d.viscosity()).mobility_matrix(&x);
        (mesh, x, asm, m)
    }

    /// A fixed vector of n entries to apply the operators to.
    fn probe(n: usize) -> Mat<f64> {
        Mat::from_fn(n, 1, |i, _| ((i * 7919) % 13) as f64 - 6.0)
    }

    /// A preconditioner factored from `jac` at `x`, and scratch for both operators.
    fn factored(jac: &Jacobian<'_>, x: &[Vector3<f64>]) -> (Preconditioner, MemBuffer) {
        let mut pre = Preconditioner::new(x.len(), Par::Seq);
        let mem = MemBuffer::new(
            jac.apply_scratch(1, Par::Seq)
                .or(pre.apply_scratch(1, Par::Seq)),
        );
        pre.refactor(jac, x).unwrap();
        pre.track(x);
        (pre, mem)
    }

    /// `op` v.
    fn apply(op: &impl LinOp<f64>, v: &Mat<f64>, mem: &mut MemBuffer) -> Mat<f64> {
        let mut out = Mat::zeros(v.nrows(), 1);
        op.apply(out.as_mut(), v.as_ref(), Par::Seq, MemStack::new(mem));
        out
    }

    /// The matrix-free Jacobian equals αI + M H formed densely, and the fresh preconditioner
    /// inverts it; carried through a rigid rotation of the body it still does. Both are in
    /// single precision: the product within 1e-6 (seen 2.3e-7), the inverse within 1e-4 (seen
    /// 2.5e-5, single-precision round-off times the condition of J).
    #[test]
    fn jacobian_and_preconditioner_agree_with_the_dense_system() {
        let (_, x, asm, m) = setup();
        let n = m.nrows();
        let alpha = 37.0;
        let single = m.as_ref().map(|v| *v as f32);
        let jac = Jacobian {
            alpha,
            mobility: m.as_ref(),
            single: single.as_ref(),
            asm: &asm,
            film: None,
        };
        let mut dense = Mat::zeros(n, n);
        asm.dense_times_hess(m.as_ref(), Columns::Interleaved, dense.as_mut());
        for i in 0..n {
            dense[(i, i)] += alpha;
        }
        let v = probe(n);
        let (mut pre, mut mem) = factored(&jac, &x);
        let jv = apply(&jac, &v, &mut mem);
        let expected = &dense * &v;
        let e = (&jv - &expected).norm_l2() / expected.norm_l2();
        assert!(e < 1e-6, "J v off by {e:e}");

        let back = apply(&pre, &jv, &mut mem);
        let e = (&back - &v).norm_l2() / v.norm_l2();
        assert!(e < 1e-4, "P⁻¹ J v ≠ v: {e:e}");
        // Rotate the body: J' = Q J Qᵀ exactly for the mobility; P⁻¹ must follow.
        let r = Rotation3::from_scaled_axis(Vector3::new(0.3, -1.1, 0.7));
        let xr: Vec<_> = x.iter().map(|p| r * p).collect();
        pre.track(&xr);
        let q = |w: &Mat<f64>| {
            Mat::from_fn(n, 1, |i, _| {
                (r * Vector3::new(
                    w[(3 * (i / 3), 0)],
                    w[(3 * (i / 3) + 1, 0)],
                    w[(3 * (i / 3) + 2, 0)],
                ))[i % 3]
            })
        };
        let back = apply(&pre, &q(&jv), &mut mem);
        let e = (&back - &q(&v)).norm_l2() / v.norm_l2();
        assert!(e < 1e-4, "rotation not followed: {e:e}");
    }

    /// For a film the preconditioner's J = αI + M G⁻¹ H is formed from G⁻¹ dense and M in
    /// single precision; it still inverts the matrix-free Jacobian to single-precision
    /// round-off times the condition of J (within 1e-3, seen 7.7e-5; a lumped G⁻¹ is off by
    /// order one).
    #[test]
    fn film_preconditioner_inverts_the_film_jacobian() {
        let (mesh, x, asm, _) = setup();
        let film = FilmQuadrature::new(&mesh.nodes, &mesh.triangles).unwrap();
        let fluid = Stokeslets::free(film.blob(), 1.0);
        let n = 3 * x.len();
        let mut mt = Mat::zeros(n, n);
        film.fill_collocation_transposed(&fluid, &x, &mut mt, None);
        let single = mt.as_ref().map(|v| *v as f32);
        let jac = Jacobian {
            alpha: 37.0,
            mobility: mt.transpose(),
            single: single.transpose(),
            asm: &asm,
            film: Some(&film),
        };
        let v = probe(n);
        let (pre, mut mem) = factored(&jac, &x);
        let back = apply(&pre, &apply(&jac, &v, &mut mem), &mut mem);
        let e = (&back - &v).norm_l2() / v.norm_l2();
        assert!(e < 1e-3, "P⁻¹ J v ≠ v: {e:e}");
    }
}
