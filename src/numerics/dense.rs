//! Dense LU (faer, partial pivoting) factored in place and kept for repeated solves, with its
//! workspace allocated once; in double precision, or in single precision where the factor only
//! preconditions (half the memory traffic of a solve, twice the SIMD width of the factoring).
use crate::numerics::parallel::kernel;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::traits::RealField;
use faer::{Conj, Mat, MatMut, Par};

/// The real types a [`DenseLu`] is kept in.
pub trait Real: RealField + Copy + Into<f64> {
    /// The unit round-off.
    const EPSILON: f64;
}

impl Real for f64 {
    const EPSILON: f64 = f64::EPSILON;
}

impl Real for f32 {
    const EPSILON: f64 = f32::EPSILON as f64;
}

/// A pivot that makes the factor unusable: non-finite, or at round-off level of the largest.
#[derive(Debug, Clone, Copy)]
pub struct SingularPivot {
    pub index: usize,
    pub pivot: f64,
    pub largest: f64,
}

/// An n×n matrix, filled by the caller through [`DenseLu::lu`], then factored in place.
pub struct DenseLu<T: Real = f64> {
    /// The matrix before [`DenseLu::factor`], its LU factors after.
    pub lu: Mat<T>,
    fwd: Vec<usize>,
    bwd: Vec<usize>,
    mem: MemBuffer,
    /// How the factorization and the solves run.
    par: Par,
}

impl<T: Real> DenseLu<T> {
    /// Zero n×n matrix and the factorization workspace, factored and solved with `par`.
    pub fn new(n: usize, par: Par) -> Self {
        DenseLu {
            lu: Mat::zeros(n, n),
            fwd: vec![0; n],
            bwd: vec![0; n],
            mem: MemBuffer::new(factor::lu_in_place_scratch::<usize, T>(
                n,
                n,
                par,
                Default::default(),
            )),
            par,
        }
    }

    /// Factors [`DenseLu::lu`] in place (on all rayon threads about 1.6× faster than sequential
    /// on two idle cores at n = 6000), then rejects unusable pivots.
    pub fn factor(&mut self) -> Result<(), SingularPivot> {
        factor::lu_in_place(
            self.lu.as_mut(),
            &mut self.fwd,
            &mut self.bwd,
            kernel(self.par),
            MemStack::new(&mut self.mem),
            Default::default(),
        );
        let n = self.lu.nrows();
        let pivot = |k: usize| -> f64 { self.lu[(k, k)].into() };
        let largest = (0..n).map(|k| pivot(k).abs()).fold(0.0, f64::max);
        let floor = n as f64 * T::EPSILON * largest;
        match (0..n).find(|&k| !pivot(k).is_finite() || pivot(k).abs() <= floor) {
            Some(index) => Err(SingularPivot {
                index,
                pivot: pivot(index),
                largest,
            }),
            None => Ok(()),
        }
    }

    /// Workspace of [`DenseLu::solve_in_place`] for `k` right-hand sides.
    pub fn solve_scratch(&self, k: usize) -> StackReq {
        solve::solve_in_place_scratch::<usize, T>(self.lu.nrows(), k, self.par)
    }

    /// Solves with the factors of the last [`DenseLu::factor`], overwriting `rhs`.
    pub fn solve_in_place(&self, rhs: MatMut<'_, T>, stack: &mut MemStack) {
        let perm = PermRef::new_checked(&self.fwd, &self.bwd, self.fwd.len());
        let lu = self.lu.as_ref();
        solve::solve_in_place_with_conj(lu, lu, perm, Conj::No, rhs, kernel(self.par), stack);
    }
}
