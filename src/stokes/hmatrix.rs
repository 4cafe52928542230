//! Hierarchical low-rank approximation (H-matrix) of the regularized-Stokeslet mobility matrix:
//! a prototype fast summation, measured against the dense product (benches/hmatrix.rs).
//!
//! A cluster tree splits the points' bounding box at the median of its longest side down to
//! leaves of at most [`LEAF_SIZE`] points. A pair of clusters (σ, τ) is admissible when
//! min(diam σ, diam τ) ≤ η dist(σ, τ) (bounding boxes; Hackbusch 1999, Computing 62, 89–108,
//! and Hackbusch 2015, *Hierarchical Matrices: Algorithms and Analysis*). An admissible block is stored as U Vᵀ from
//! adaptive cross approximation with partial pivoting (Bebendorf 2000, Numer. Math. 86,
//! 565–589) on its 3n×3m scalar entries, stopped once the last cross is below `tol` times the
//! running estimate of the approximation's Frobenius norm; an inadmissible pair of leaves is
//! stored dense. A block whose cross approximation would store more than its dense form is
//! stored dense too.
//!
//! The cross approximation pivots on whole points: each step takes the three scalar rows of
//! one row point in turn, and stops at the first point whose three residual rows all give crosses
//! below tolerance. Pivoting on single scalar rows can miss a whole component: on a flat film
//! (z = const) G_xz = G_yz = 0, so crosses started from an in-plane row never reach the
//! normal rows and the normal block would be dropped.
//!
//! M is symmetric but both (σ, τ) and (τ, σ) are stored: a prototype, simple before small.
//! Measured in an unbounded fluid only (tests/hmatrix.rs); with a wall the admissibility sees
//! the points, not their images.
use super::Stokeslets;
use crate::numerics::parallel::{self, Par};
use faer::linalg::matmul::matmul;
use faer::{Accum, ColMut, ColRef, Mat};
use nalgebra::Vector3;
use std::ops::Range;

/// Largest number of points in a leaf of the cluster tree.
pub const LEAF_SIZE: usize = 32;
/// Partial products of [`HMatrix::apply`], each over a fixed run of blocks, summed in order:
/// the result is the same bit for bit on any number of threads.
const APPLY_CHUNKS: usize = 16;

/// A cluster: points `range` of the permuted order, their bounding box, and its two halves.
struct Cluster {
    range: Range<usize>,
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    children: Vec<usize>,
}

impl Cluster {
    fn diameter(&self) -> f64 {
        (self.hi - self.lo).norm()
    }

    /// Distance between the bounding boxes.
    fn distance(&self, other: &Cluster) -> f64 {
        let gap = (other.lo - self.hi).sup(&(self.lo - other.hi));
        gap.sup(&Vector3::zeros()).norm()
    }
}

/// A block of the permuted matrix: scalar rows and columns, and its entries.
struct Block {
    rows: Range<usize>,
    cols: Range<usize>,
    data: Data,
}

enum Data {
    Dense(Mat<f64>),
    /// U Vᵀ, U: rows × k, V: cols × k.
    LowRank(Mat<f64>, Mat<f64>),
}

impl Block {
    /// y += B x on the block's slices.
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        let x = ColRef::from_slice(&x[self.cols.clone()]).as_mat();
        let y = ColMut::from_slice_mut(&mut y[self.rows.clone()]).as_mat_mut();
        match &self.data {
            Data::Dense(d) => matmul(y, Accum::Add, d, x, 1.0, Par::Seq),
            Data::LowRank(u, v) => {
                let t = v.transpose() * x;
                matmul(y, Accum::Add, u, &t, 1.0, Par::Seq)
            }
        }
    }

    fn stored(&self) -> usize {
        match &self.data {
            Data::Dense(d) => d.nrows() * d.ncols(),
            Data::LowRank(u, v) => u.ncols() * (u.nrows() + v.nrows()),
        }
    }
}

/// Counts and ranks of an [`HMatrix`]'s blocks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockStats {
    /// Blocks stored dense (inadmissible leaf pairs, and admissible blocks that did not
    /// compress).
    pub dense: usize,
    /// Blocks stored as U Vᵀ.
    pub low_rank: usize,
    /// Mean scalar rank of the low-rank blocks (0 if there are none).
    pub mean_rank: f64,
    /// Largest scalar rank of the low-rank blocks.
    pub max_rank: usize,
}

/// The mobility matrix of [`Stokeslets::fill_mobility`] as an H-matrix (see the module docs).
pub struct HMatrix {
    /// `perm[k]` is the point in place k of the cluster order.
    perm: Vec<usize>,
    blocks: Vec<Block>,
    par: Par,
}

impl HMatrix {
    /// Builds the H-matrix of `kernel` on `points` [m]: cross approximations to relative
    /// Frobenius tolerance `tol` on the blocks admissible for `eta` (1 is the usual choice).
    /// Blocks are built in parallel with [`Stokeslets::par`].
    pub fn new(kernel: &Stokeslets, points: &[Vector3<f64>], tol: f64, eta: f64) -> HMatrix {
        let mut perm: Vec<usize> = (0..points.len()).collect();
        let mut clusters = Vec::new();
        let mut pairs = Vec::new();
        if !points.is_empty() {
            split(&mut perm, points, 0, &mut clusters);
            partition(&clusters, 0, 0, eta, &mut pairs);
        }
        let x: Vec<Vector3<f64>> = perm.iter().map(|&i| points[i]).collect();
        let blocks = parallel::map(&pairs, kernel.par, |&(s, t, admissible), _| {
            let (rows, cols) = (&clusters[s].range, &clusters[t].range);
            let (xs, ys) = (&x[rows.clone()], &x[cols.clone()]);
            let low_rank = admissible
                .then(|| cross_approximation(kernel, xs, ys, tol))
                .flatten();
            Block {
                rows: 3 * rows.start..3 * rows.end,
                cols: 3 * cols.start..3 * cols.end,
                data: low_rank.unwrap_or_else(|| dense(kernel, xs, ys)),
            }
        });
        HMatrix {
            perm,
            blocks,
            par: kernel.par,
        }
    }

    /// y = M x for vectors of length 3N, point i owning entries 3i..3i+3 (the order of
    /// [`Stokeslets::fill_mobility`]). Parallel over blocks with [`Stokeslets::par`].
    ///
    /// # Panics
    /// If `x` or `y` is not of length 3N.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        let n = 3 * self.perm.len();
        assert!(x.len() == n && y.len() == n, "apply: vectors of length 3N");
        let mut xp = vec![0.0; n];
        for (k, &i) in self.perm.iter().enumerate() {
            xp[3 * k..3 * k + 3].copy_from_slice(&x[3 * i..3 * i + 3]);
        }
        let chunks: Vec<&[Block]> = self
            .blocks
            .chunks(self.blocks.len().div_ceil(APPLY_CHUNKS).max(1))
            .collect();
        let partial = parallel::map(&chunks, self.par, |chunk, _| {
            let mut yp = vec![0.0; n];
            for b in *chunk {
                b.apply(&xp, &mut yp);
            }
            yp
        });
        let mut total = vec![0.0; n];
        for yp in &partial {
            total.iter_mut().zip(yp).for_each(|(t, v)| *t += v);
        }
        for (k, &i) in self.perm.iter().enumerate() {
            y[3 * i..3 * i + 3].copy_from_slice(&total[3 * k..3 * k + 3]);
        }
    }

    /// Stored entries over the 9N² of the dense matrix.
    pub fn compression(&self) -> f64 {
        let n = self.perm.len() as f64;
        self.blocks.iter().map(Block::stored).sum::<usize>() as f64 / (9.0 * n * n)
    }

    /// Block counts and the ranks of the low-rank blocks.
    pub fn stats(&self) -> BlockStats {
        let ranks: Vec<usize> = self
            .blocks
            .iter()
            .filter_map(|b| match &b.data {
                Data::LowRank(u, _) => Some(u.ncols()),
                Data::Dense(_) => None,
            })
            .collect();
        BlockStats {
            dense: self.blocks.len() - ranks.len(),
            low_rank: ranks.len(),
            mean_rank: ranks.iter().sum::<usize>() as f64 / ranks.len().max(1) as f64,
            max_rank: ranks.iter().copied().max().unwrap_or(0),
        }
    }
}

/// Cluster tree of the points `perm` (reordered in place), which sit at `start` in the
/// cluster order; pushes the clusters depth first and returns the root's index.
fn split(
    perm: &mut [usize],
    points: &[Vector3<f64>],
    start: usize,
    out: &mut Vec<Cluster>,
) -> usize {
    let first = points[perm[0]];
    let (lo, hi) = perm.iter().fold((first, first), |(lo, hi), &i| {
        (lo.inf(&points[i]), hi.sup(&points[i]))
    });
    let id = out.len();
    out.push(Cluster {
        range: start..start + perm.len(),
        lo,
        hi,
        children: Vec::new(),
    });
    if perm.len() > LEAF_SIZE {
        let axis = (hi - lo).imax();
        let mid = perm.len() / 2;
        perm.select_nth_unstable_by(mid, |&a, &b| points[a][axis].total_cmp(&points[b][axis]));
        let (left, right) = perm.split_at_mut(mid);
        let l = split(left, points, start, out);
        let r = split(right, points, start + mid, out);
        out[id].children = vec![l, r];
    }
    id
}

/// The blocks of the pair (s, t) of clusters: (s, t, admissible) for each.
fn partition(c: &[Cluster], s: usize, t: usize, eta: f64, out: &mut Vec<(usize, usize, bool)>) {
    if c[s].diameter().min(c[t].diameter()) <= eta * c[s].distance(&c[t]) {
        out.push((s, t, true));
        return;
    }
    if c[s].children.is_empty() && c[t].children.is_empty() {
        out.push((s, t, false));
        return;
    }
    let halves = |k: usize| match c[k].children.as_slice() {
        [] => vec![k],
        ch => ch.to_vec(),
    };
    for a in halves(s) {
        for b in halves(t) {
            partition(c, a, b, eta, out);
        }
    }
}

/// The dense block of the targets `xs` and sources `ys`.
fn dense(kernel: &Stokeslets, xs: &[Vector3<f64>], ys: &[Vector3<f64>]) -> Data {
    let mut d = Mat::zeros(3 * xs.len(), 3 * ys.len());
    for (j, y) in ys.iter().enumerate() {
        for (i, x) in xs.iter().enumerate() {
            let g = kernel.block(x, y);
            for q in 0..3 {
                for p in 0..3 {
                    d[(3 * i + p, 3 * j + q)] = g[(p, q)];
                }
            }
        }
    }
    Data::Dense(d)
}

/// Index of the largest value (the first of equals).
fn argmax(values: impl Iterator<Item = f64>) -> usize {
    let mut best = (0, f64::NEG_INFINITY);
    for (k, v) in values.enumerate() {
        if v > best.1 {
            best = (k, v);
        }
    }
    best.0
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// a −= s b.
fn sub_scaled(a: &mut [f64], s: f64, b: &[f64]) {
    for (x, y) in a.iter_mut().zip(b) {
        *x -= s * y;
    }
}

/// Partial-pivot cross approximation U Vᵀ of the block of targets `xs` and sources `ys`,
/// pivoting on whole row points (module docs); `None` when it would store more than the block.
fn cross_approximation(
    kernel: &Stokeslets,
    xs: &[Vector3<f64>],
    ys: &[Vector3<f64>],
    tol: f64,
) -> Option<Data> {
    let (nr, nc) = (3 * xs.len(), 3 * ys.len());
    let (mut us, mut vs): (Vec<Vec<f64>>, Vec<Vec<f64>>) = (Vec::new(), Vec::new());
    let mut norm2 = 0.0;
    let mut used = vec![false; xs.len()];
    let mut a = 0;
    loop {
        used[a] = true;
        let blocks: Vec<_> = ys.iter().map(|y| kernel.block(&xs[a], y)).collect();
        let first_new = us.len();
        for p in 0..3 {
            let i = 3 * a + p;
            let mut row: Vec<f64> = (0..nc).map(|j| blocks[j / 3][(p, j % 3)]).collect();
            for (u, v) in us.iter().zip(&vs) {
                sub_scaled(&mut row, u[i], v);
            }
            let j = argmax(row.iter().map(|r| r.abs()));
            if row[j] == 0.0 {
                continue;
            }
            let (b, q) = (j / 3, j % 3);
            let mut col = vec![0.0; nr];
            for (c, x) in xs.iter().enumerate() {
                let g = kernel.block(x, &ys[b]);
                for p in 0..3 {
                    col[3 * c + p] = g[(p, q)];
                }
            }
            for (u, v) in us.iter().zip(&vs) {
                sub_scaled(&mut col, v[j], u);
            }
            let pivot = row[j];
            row.iter_mut().for_each(|r| *r /= pivot);
            let (nu2, nv2) = (dot(&col, &col), dot(&row, &row));
            if nu2 * nv2 <= tol * tol * norm2 {
                continue;
            }
            norm2 += nu2 * nv2
                + 2.0
                    * us.iter()
                        .zip(&vs)
                        .map(|(u, v)| dot(&col, u) * dot(&row, v))
                        .sum::<f64>();
            us.push(col);
            vs.push(row);
            if us.len() * (nr + nc) >= nr * nc {
                return None;
            }
        }
        if us.len() == first_new {
            break;
        }
        if used.iter().all(|&u| u) {
            break;
        }
        // Next row point: the unused one the new columns weigh most.
        a = argmax((0..xs.len()).map(|c| {
            match used[c] {
                true => -1.0,
                false => us[first_new..]
                    .iter()
                    .map(|u| u[3 * c..3 * c + 3].iter().map(|e| e * e).sum::<f64>())
                    .sum(),
            }
        }));
    }
    let k = us.len();
    Some(Data::LowRank(
        Mat::from_fn(nr, k, |i, l| us[l][i]),
        Mat::from_fn(nc, k, |j, l| vs[l][j]),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic points in the unit cube (a 3D set: no component decouples).
    fn cube_points(n: usize, seed: u64) -> Vec<Vector3<f64>> {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| Vector3::new(next(), next(), next()))
            .collect()
    }

    /// The blocks tile the matrix: every entry is covered exactly once (points in a 8 × 1 × 1
    /// box, so that both kinds of block occur).
    #[test]
    fn blocks_cover_the_matrix_once() {
        let x: Vec<_> = cube_points(1000, 1)
            .iter()
            .map(|p| Vector3::new(8.0 * p.x, p.y, p.z))
            .collect();
        let h = HMatrix::new(&Stokeslets::free(0.01, 1.0), &x, 1e-6, 1.0);
        let n = 3 * x.len();
        let mut covered = vec![0u8; n * n];
        for b in &h.blocks {
            for i in b.rows.clone() {
                for j in b.cols.clone() {
                    covered[i * n + j] += 1;
                }
            }
        }
        assert!(covered.iter().all(|&c| c == 1));
        let stats = h.stats();
        assert!(stats.low_rank > 0 && stats.dense > 0, "{stats:?}");
        let mut sorted = h.perm.clone();
        sorted.sort_unstable();
        assert!(sorted.iter().enumerate().all(|(k, &i)| k == i));
    }

    /// Two well-separated clouds (distance 3, diameters √3): the cross approximation of their
    /// block is within 10 tol of it in the Frobenius norm.
    #[test]
    fn cross_approximation_meets_its_tolerance() {
        let xs = cube_points(60, 2);
        let ys: Vec<_> = cube_points(50, 3)
            .iter()
            .map(|p| p + Vector3::new(4.0, 0.0, 0.0))
            .collect();
        let kernel = Stokeslets::free(0.01, 1.0);
        let Data::Dense(exact) = dense(&kernel, &xs, &ys) else {
            unreachable!()
        };
        for tol in [1e-3, 1e-6] {
            let Some(Data::LowRank(u, v)) = cross_approximation(&kernel, &xs, &ys, tol) else {
                panic!("tol {tol}: no low-rank form")
            };
            let error = (&u * v.transpose() - &exact).norm_l2() / exact.norm_l2();
            assert!(
                error < 10.0 * tol,
                "tol {tol}: error {error:e}, rank {}",
                u.ncols()
            );
        }
    }
}
