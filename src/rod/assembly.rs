//! Block-sparse assembly of the rod's residual and Jacobian, and the Newton linear solve.
//!
//! Unknowns come in blocks of three: node positions (blocks 0..n_nodes) then segment rotation
//! increments. The sparsity pattern is fixed by the body's topology; a reverse Cuthill–McKee
//! order of the blocks, computed once, makes the Jacobian banded for the LU solve. Non-local drag
//! adds a dense term over all blocks, and the solve is then a dense LU.
use crate::numerics::banded::{BandedError, BandedLu, reverse_cuthill_mckee};
use crate::numerics::dense::DenseLu;
use crate::numerics::local::Local;
use crate::numerics::parallel::Par;
use crate::rod::body::RodBody;
use crate::rod::energy;
use crate::rod::state::RodState;
use crate::sim::contact::SelfContact;
use faer::Mat;
use faer::dyn_stack::{MemBuffer, MemStack};
use nalgebra::{Matrix3, Vector3};

/// Residual, Jacobian and solver workspace for one body.
pub struct Assembly {
    n_nodes: usize,
    n_blocks: usize,
    slot: Vec<u32>,
    pairs: Vec<(usize, usize)>,
    /// Residual (gradient of the energy plus any added terms), one vector per block.
    pub grad: Vec<Vector3<f64>>,
    hess: Vec<Matrix3<f64>>,
    /// Total conservative energy of the last assembly [J].
    pub energy: f64,
    /// Blocks held fixed (clamped or prescribed): their update is zero.
    pub fixed: Vec<bool>,
    /// Clamps: segment `seg` bends against the fixed frame `frame` over the length `bend.l`
    /// (half a segment, so the clamp sits at the rod's end node, not one segment in).
    pub anchors: Vec<Anchor>,
    /// Position of each block in the banded order.
    position: Vec<usize>,
    /// Length unit of the banded solve [m]: node updates are solved for in units of a power of
    /// two near the mean segment length, and force residuals multiplied by it, so that the
    /// Jacobian's position and rotation blocks are of one size and partial pivoting picks
    /// pivots by the physics, not by the units (exact: a power of two).
    unit: f64,
    lu: BandedLu,
    rhs: Vec<f64>,
    /// A dense Jacobian term over all blocks (block order), set by non-local drag: the solve
    /// is then a dense LU of the whole Jacobian.
    pub dense: Option<Mat<f64>>,
    /// The dense solve's workspace: the LU, its right-hand side and scratch.
    dense_lu: Option<(DenseLu, Mat<f64>, MemBuffer)>,
}

const NONE: u32 = u32::MAX;

/// A clamp of a segment's frame to a fixed frame.
#[derive(Debug, Clone)]
pub struct Anchor {
    pub seg: usize,
    pub frame: nalgebra::Rotation3<f64>,
    pub bend: crate::rod::body::Bend,
}

impl Assembly {
    /// Builds the pattern of `body`.
    pub fn new(body: &RodBody) -> Self {
        let n_nodes = body.nodes.len();
        let n_blocks = n_nodes + body.segs.len();
        let mut slot = vec![NONE; n_blocks * n_blocks];
        let mut pairs = Vec::new();
        let mut couple = |blocks: &[usize]| {
            for &i in blocks {
                for &j in blocks {
                    if slot[i * n_blocks + j] == NONE {
                        slot[i * n_blocks + j] = pairs.len() as u32;
                        pairs.push((i, j));
                    }
                }
            }
        };
        for b in 0..n_blocks {
            couple(&[b]);
        }
        for (e, s) in body.segs.iter().enumerate() {
            couple(&[s.a, s.b, n_nodes + e]);
        }
        for b in &body.bends {
            couple(&[n_nodes + b.a, n_nodes + b.b]);
        }
        for j in &body.joints {
            couple(&[j.child_node, j.parent_node, n_nodes + j.parent_seg]);
        }
        let mut adjacency = vec![Vec::new(); n_blocks];
        for &(i, j) in &pairs {
            if i != j {
                adjacency[i].push(j);
            }
        }
        // Two candidate orders: blocks sorted along the body axis (interleaves parallel flaps), and
        // reverse Cuthill–McKee; keep the narrower band.
        let key = |b: usize| {
            let p = if b < n_nodes {
                body.nodes[b]
            } else {
                let s = &body.segs[b - n_nodes];
                (body.nodes[s.a] + body.nodes[s.b]) * 0.5
            };
            (p.x, p.y, b)
        };
        let mut along: Vec<usize> = (0..n_blocks).collect();
        along.sort_by(|&a, &b| {
            key(a)
                .partial_cmp(&key(b))
                .expect("finite reference positions")
        });
        let band_of = |order: &[usize]| {
            let mut position = vec![0; n_blocks];
            for (k, &b) in order.iter().enumerate() {
                position[b] = k;
            }
            let band = pairs
                .iter()
                .map(|&(i, j)| position[i].abs_diff(position[j]))
                .max()
                .unwrap_or(0);
            (band, position)
        };
        let (band, position) = [along, reverse_cuthill_mckee(&adjacency)]
            .iter()
            .map(|o| band_of(o))
            .min_by_key(|(band, _)| *band)
            .expect("two candidate orders");
        let k = 3 * band + 2;
        let lu = BandedLu::new(3 * n_blocks, k, k);
        let mean_l0 = body.segs.iter().map(|s| s.l0).sum::<f64>() / body.segs.len().max(1) as f64;
        let unit = if mean_l0 > 0.0 {
            mean_l0.log2().round().exp2()
        } else {
            1.0
        };
        Assembly {
            n_nodes,
            n_blocks,
            grad: vec![Vector3::zeros(); n_blocks],
            hess: vec![Matrix3::zeros(); pairs.len()],
            position,
            unit,
            rhs: vec![0.0; 3 * n_blocks],
            fixed: vec![false; n_blocks],
            anchors: Vec::new(),
            energy: 0.0,
            slot,
            pairs,
            lu,
            dense: None,
            dense_lu: None,
        }
    }

    /// Adds `m` to the Jacobian block (i, j).
    pub fn add_hess(&mut self, i: usize, j: usize, m: &Matrix3<f64>) {
        let s = self.slot[i * self.n_blocks + j];
        debug_assert!(s != NONE, "block ({i},{j}) outside the pattern");
        self.hess[s as usize] += m;
    }

    fn add<const N: usize>(&mut self, blocks: [usize; N], local: &Local<N>) {
        self.energy += local.energy;
        for (a, &i) in blocks.iter().enumerate() {
            self.grad[i] += local.grad[a];
            for (b, &j) in blocks.iter().enumerate() {
                self.add_hess(i, j, &local.hess[a][b]);
            }
        }
    }

    /// Resets and assembles the conservative terms (elastic, joints, magnetic in field `b` [T]).
    pub fn conservative(&mut self, body: &RodBody, q: &RodState, b: &Vector3<f64>) {
        self.energy = 0.0;
        self.grad.iter_mut().for_each(|g| *g = Vector3::zeros());
        self.hess.iter_mut().for_each(|h| *h = Matrix3::zeros());
        let nn = self.n_nodes;
        for (e, s) in body.segs.iter().enumerate() {
            let (xa, xb, r) = (&q.x[s.a], &q.x[s.b], &q.r[e]);
            let blocks = [s.a, s.b, nn + e];
            self.add(blocks, &energy::stretch_shear(xa, xb, r, s));
            if s.moment.norm_squared() > 0.0 {
                self.add(blocks, &energy::magnetic(xa, xb, r, s, b));
            }
        }
        for bd in &body.bends {
            self.add(
                [nn + bd.a, nn + bd.b],
                &energy::bend_twist(&q.r[bd.a], &q.r[bd.b], bd),
            );
        }
        for k in 0..self.anchors.len() {
            let an = &self.anchors[k];
            let local = energy::bend_twist(&an.frame, &q.r[an.seg], &an.bend);
            let i = nn + an.seg;
            self.energy += local.energy;
            self.grad[i] += local.grad[1];
            let h = local.hess[1][1];
            self.add_hess(i, i, &h);
        }
        for j in &body.joints {
            let local = energy::joint(
                &q.x[j.child_node],
                &q.x[j.parent_node],
                &q.r[j.parent_seg],
                j,
            );
            self.add([j.child_node, j.parent_node, nn + j.parent_seg], &local);
        }
    }

    /// Adds the self-contact barrier at node positions `x`; false if a pair is at or inside the
    /// barrier's offset. The pair's Hessian [H −H; −H H] couples nodes far
    /// apart in the banded order, so it enters as its block-diagonal majorant diag(2H, 2H)
    /// (their difference [H H; H H] is positive semi-definite): exact for the pair's relative
    /// motion, stiffer for its common motion, so the Newton step stays a descent step.
    pub fn add_contact(&mut self, contact: &SelfContact, x: &[Vector3<f64>]) -> bool {
        contact.for_each_term(x, |i, j, t| {
            self.energy += t.energy;
            self.grad[i] += t.grad;
            self.grad[j] -= t.grad;
            self.add_hess(i, i, &(t.hess * 2.0));
            self.add_hess(j, j, &(t.hess * 2.0));
        })
    }

    /// Largest residual component over free blocks, split into (forces, torques).
    pub fn residual_norms(&self) -> (f64, f64) {
        let mut out = (0.0f64, 0.0f64);
        for (i, g) in self.grad.iter().enumerate() {
            if self.fixed[i] {
                continue;
            }
            let v = g.amax();
            if i < self.n_nodes {
                out.0 = out.0.max(v);
            } else {
                out.1 = out.1.max(v);
            }
        }
        out
    }

    /// Solves J δ = −r with fixed blocks held at δ = 0; returns δ per block.
    pub fn solve(&mut self, delta: &mut [Vector3<f64>]) -> Result<(), BandedError> {
        if self.dense.is_some() {
            return self.solve_dense(delta);
        }
        self.factor()?;
        for (i, g) in self.grad.iter().enumerate() {
            let g = if self.fixed[i] {
                Vector3::zeros()
            } else {
                -g * self.scale(i)
            };
            let p = 3 * self.position[i];
            self.rhs[p..p + 3].copy_from_slice(g.as_slice());
        }
        self.lu.solve(&mut self.rhs)?;
        for (i, d) in delta.iter_mut().enumerate() {
            let p = 3 * self.position[i];
            *d = Vector3::new(self.rhs[p], self.rhs[p + 1], self.rhs[p + 2]) * self.scale(i);
        }
        Ok(())
    }

    /// [`Assembly::solve`] with the dense term: the whole Jacobian in block order, LU.
    fn solve_dense(&mut self, delta: &mut [Vector3<f64>]) -> Result<(), BandedError> {
        let n = 3 * self.n_blocks;
        let dense = self.dense.as_ref().expect("dense term");
        let (lu, rhs, mem) = self.dense_lu.get_or_insert_with(|| {
            let lu = DenseLu::new(n, Par::Seq);
            let mem = MemBuffer::new(lu.solve_scratch(1));
            (lu, Mat::zeros(n, 1), mem)
        });
        lu.lu.copy_from(dense);
        for (k, &(i, j)) in self.pairs.iter().enumerate() {
            for r in 0..3 {
                for c in 0..3 {
                    lu.lu[(3 * i + r, 3 * j + c)] += self.hess[k][(r, c)];
                }
            }
        }
        for (i, g) in self.grad.iter().enumerate() {
            if self.fixed[i] {
                for r in 0..3 {
                    rhs[(3 * i + r, 0)] = 0.0;
                    for c in 0..n {
                        lu.lu[(3 * i + r, c)] = 0.0;
                        lu.lu[(c, 3 * i + r)] = 0.0;
                    }
                    lu.lu[(3 * i + r, 3 * i + r)] = 1.0;
                }
            } else {
                for r in 0..3 {
                    rhs[(3 * i + r, 0)] = -g[r];
                }
            }
        }
        lu.factor()
            .map_err(|p| BandedError::Singular { column: p.index })?;
        lu.solve_in_place(rhs.as_mut(), MemStack::new(mem));
        for (i, d) in delta.iter_mut().enumerate() {
            *d = Vector3::new(rhs[(3 * i, 0)], rhs[(3 * i + 1, 0)], rhs[(3 * i + 2, 0)]);
        }
        Ok(())
    }

    /// The banded solve's scale of block `i`: the length unit for a node, 1 for a frame.
    fn scale(&self, i: usize) -> f64 {
        if i < self.n_nodes { self.unit } else { 1.0 }
    }

    fn factor(&mut self) -> Result<(), BandedError> {
        self.lu.clear();
        for (k, &(i, j)) in self.pairs.iter().enumerate() {
            let m = if self.fixed[i] || self.fixed[j] {
                if i == j {
                    Matrix3::identity()
                } else {
                    continue;
                }
            } else {
                self.hess[k] * (self.scale(i) * self.scale(j))
            };
            let (pi, pj) = (3 * self.position[i], 3 * self.position[j]);
            for r in 0..3 {
                for c in 0..3 {
                    self.lu.add(pi + r, pj + c, m[(r, c)]);
                }
            }
        }
        self.lu.factor()
    }

    /// Smallest eigenvalue of the symmetrized Jacobian restricted to the free blocks, with its
    /// eigenvector per block (zero on fixed blocks). Positions are scaled by `length` so that
    /// all unknowns are of order one.
    pub fn lowest_mode(&self, length: f64) -> (f64, Vec<Vector3<f64>>) {
        let free: Vec<usize> = (0..self.n_blocks).filter(|&i| !self.fixed[i]).collect();
        let mut pos = vec![usize::MAX; self.n_blocks];
        for (k, &i) in free.iter().enumerate() {
            pos[i] = k;
        }
        let n = 3 * free.len();
        let scale = |i: usize| if i < self.n_nodes { length } else { 1.0 };
        let mut m = nalgebra::DMatrix::<f64>::zeros(n, n);
        for (k, &(i, j)) in self.pairs.iter().enumerate() {
            if pos[i] == usize::MAX || pos[j] == usize::MAX {
                continue;
            }
            let block = self.hess[k] * (scale(i) * scale(j));
            for r in 0..3 {
                for c in 0..3 {
                    m[(3 * pos[i] + r, 3 * pos[j] + c)] += 0.5 * block[(r, c)];
                    m[(3 * pos[j] + c, 3 * pos[i] + r)] += 0.5 * block[(r, c)];
                }
            }
        }
        let eig = m.symmetric_eigen();
        let k = eig.eigenvalues.imin();
        let v = eig.eigenvectors.column(k);
        let mut mode = vec![Vector3::zeros(); self.n_blocks];
        for (p, &i) in free.iter().enumerate() {
            mode[i] = Vector3::new(v[3 * p], v[3 * p + 1], v[3 * p + 2]) * scale(i);
        }
        (eig.eigenvalues[k], mode)
    }

    /// Number of blocks (nodes + segments).
    pub fn n_blocks(&self) -> usize {
        self.n_blocks
    }
}
