//! Sparse assembly of the shell's energy, gradient and Hessian over node blocks of three
//! unknowns, and the linear solve with clamped nodes (faer sparse LU, pattern analysed once).
use crate::numerics::dense::Real;
use crate::numerics::local::Local;
use crate::numerics::parallel::{self, Par, all_threads, kernel};
use crate::numerics::sparse::{SolveError, SparseLu};
use crate::shell::element::{self, ShellMaterial};
use crate::shell::mesh::ShellMesh;
use crate::sim::contact::SelfContact;
use faer::reborrow::ReborrowMut;
use faer::traits::math_utils::from_f64;
use faer::{MatMut, MatRef};
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Bending formulations of the shell (see [`crate::shell::element`]).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Bending {
    /// Per-triangle discrete shape operator with the full plate energy.
    ShapeOperator,
    /// Discrete-shell hinges (mesh-dependent; kept for comparison).
    Hinge,
    /// Curvature fitted over each triangle and its three neighbours (Phaal & Calladine 1992):
    /// exact for every uniform curvature, twist included (default).
    Fitted,
}

/// A bending element over a triangle's 6-node patch: reference and current nodes, which edges
/// are interior, the material.
type PatchElement =
    fn(&[Vector3<f64>; 6], &[Vector3<f64>; 6], [bool; 3], &ShellMaterial) -> Local<6>;

/// The fold stiffness K (U = ½ δθᵀ K δθ) of a patch element from its reference nodes, which
/// edges are interior, and the material.
type PatchStiffness = fn(&[Vector3<f64>; 6], [bool; 3], &ShellMaterial) -> [[f64; 3]; 3];

impl Bending {
    /// The per-triangle patch element of this formulation (none for hinges).
    fn patch_element(self) -> Option<PatchElement> {
        match self {
            Bending::ShapeOperator => Some(element::shape_operator_bending),
            Bending::Fitted => Some(element::fitted_bending),
            Bending::Hinge => None,
        }
    }

    /// The fold stiffness of the patch element (none for hinges).
    fn patch_stiffness(self) -> Option<PatchStiffness> {
        match self {
            Bending::ShapeOperator => Some(element::shape_operator_stiffness),
            Bending::Fitted => Some(element::fitted_stiffness),
            Bending::Hinge => None,
        }
    }
}

/// The reference-only part of the patch elements, kept between assemblies: each patch's fold
/// stiffness for the formulation and material it was computed for.
struct FoldStiffness {
    key: (Bending, ShellMaterial),
    k: Vec<[[f64; 3]; 3]>,
}

/// Where a dense matrix with 3N columns keeps column 3i + p (component p of node i).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Columns {
    /// At 3i + p: x, y, z of each node together.
    Interleaved,
    /// At pN + i: all x columns, then all y, then all z.
    Grouped,
}

/// Workspace for one mesh: gradient, Hessian blocks, and the factorization pattern.
pub struct ShellAssembly {
    /// Slot of each (row block, column block) pair of every triangle, row-major 3 × 3.
    tri_slots: Vec<[usize; 9]>,
    /// The same for every hinge, 4 × 4.
    hinge_slots: Vec<[usize; 16]>,
    /// Per triangle: its vertices, the vertices across its edges, which edges are interior.
    patches: Vec<([usize; 6], [bool; 3])>,
    /// The same slots for every triangle patch, 6 × 6.
    patch_slots: Vec<[usize; 36]>,
    /// Per patch edge: the mesh hinge it is, and whether the patch sees it as [b, a, d, c]
    /// (its own hinge [v_{i+1}, v_{i+2}, v_i, o_i]) rather than [a, b, c, d].
    patch_hinges: Vec<[Option<(usize, bool)>; 3]>,
    /// Reference dihedral angle of every hinge.
    hinge_angles: Vec<f64>,
    /// The dihedral angles of the last assembly, one per hinge (kept to reuse the allocation).
    dihedrals: Vec<Local<4>>,
    fold_stiffness: Option<FoldStiffness>,
    /// Bending formulation.
    pub bending: Bending,
    /// Parallelism of the bending terms and of [`ShellAssembly::dense_times_hess`] (default:
    /// all rayon threads).
    pub par: Par,
    /// The bending terms of the last assembly, one per patch (kept to reuse the allocation).
    bending_terms: Vec<Local<6>>,
    /// The membrane and magnetic terms of the last assembly, one per triangle (likewise).
    triangle_terms: Vec<Local<3>>,
    pairs: Vec<(usize, usize)>,
    /// For each block column j: the slots (i, j) in it, with their row block i.
    columns: Vec<Vec<(usize, usize)>>,
    /// Gradient of the energy per node [N].
    pub grad: Vec<Vector3<f64>>,
    /// Hessian blocks per slot [N/m].
    pub hess: Vec<Matrix3<f64>>,
    /// Energy of the last assembly [J].
    pub energy: f64,
    /// Clamped (or prescribed) nodes: they keep the positions they are given.
    pub fixed: Vec<bool>,
    /// Dead loads on the nodes [N] (energy −f·x), zero unless set.
    pub loads: Vec<Vector3<f64>>,
    /// Hessian blocks (row node, column node, block) outside the mesh's pattern: the contact
    /// pairs of [`ShellAssembly::add_contact`]. The products include them; the static solve
    /// ([`ShellAssembly::solve`]) does not.
    pub extra: Vec<(usize, usize, Matrix3<f64>)>,
    lu: SparseLu,
    values: Vec<f64>,
    rhs: Vec<f64>,
}

impl ShellAssembly {
    /// Analyses the pattern of `mesh`.
    pub fn new(mesh: &ShellMesh) -> Result<Self, SolveError> {
        let n = mesh.nodes.len();
        let mut index: HashMap<(usize, usize), usize> = HashMap::new();
        let mut pairs = Vec::new();
        let mut slot = |i: usize, j: usize| {
            *index.entry((i, j)).or_insert_with(|| {
                pairs.push((i, j));
                pairs.len() - 1
            })
        };
        for i in 0..n {
            slot(i, i);
        }
        let tri_slots: Vec<[usize; 9]> = mesh
            .triangles
            .iter()
            .map(|t| std::array::from_fn(|k| slot(t[k / 3], t[k % 3])))
            .collect();
        // Vertex across each edge of each triangle, from the hinges.
        let mut across: HashMap<(usize, usize), usize> = HashMap::new();
        for h in &mesh.hinges {
            across.insert((h[0], h[1]), h[3]); // triangle (a, b, c): across (a, b) lies d
            across.insert((h[1], h[0]), h[2]); // triangle (b, a, d): across (b, a) lies c
        }
        let patches: Vec<([usize; 6], [bool; 3])> = mesh
            .triangles
            .iter()
            .map(|t| {
                let o: [Option<usize>; 3] =
                    std::array::from_fn(|i| across.get(&(t[(i + 1) % 3], t[(i + 2) % 3])).copied());
                (
                    [
                        t[0],
                        t[1],
                        t[2],
                        o[0].unwrap_or(t[0]),
                        o[1].unwrap_or(t[1]),
                        o[2].unwrap_or(t[2]),
                    ],
                    o.map(|v| v.is_some()),
                )
            })
            .collect();
        let hinge_index: HashMap<(usize, usize), usize> = mesh
            .hinges
            .iter()
            .enumerate()
            .map(|(k, h)| ((h[0], h[1]), k))
            .collect();
        let patch_hinges = mesh
            .triangles
            .iter()
            .map(|t| {
                std::array::from_fn(|i| {
                    let (a, b) = (t[(i + 1) % 3], t[(i + 2) % 3]);
                    hinge_index
                        .get(&(a, b))
                        .map(|&k| (k, false))
                        .or_else(|| hinge_index.get(&(b, a)).map(|&k| (k, true)))
                })
            })
            .collect();
        let hinge_angles = mesh
            .hinges
            .iter()
            .map(|h| element::dihedral_angle(&h.map(|i| mesh.nodes[i])))
            .collect();
        let patch_slots: Vec<[usize; 36]> = patches
            .iter()
            .map(|(p, _)| std::array::from_fn(|k| slot(p[k / 6], p[k % 6])))
            .collect();
        let hinge_slots: Vec<[usize; 16]> = mesh
            .hinges
            .iter()
            .map(|h| std::array::from_fn(|k| slot(h[k / 4], h[k % 4])))
            .collect();
        let mut entries = Vec::with_capacity(9 * pairs.len());
        for &(i, j) in &pairs {
            for r in 0..3 {
                for c in 0..3 {
                    entries.push((3 * i + r, 3 * j + c));
                }
            }
        }
        let lu = SparseLu::new(3 * n, &entries)?;
        let mut columns = vec![Vec::new(); n];
        for (k, &(i, j)) in pairs.iter().enumerate() {
            columns[j].push((k, i));
        }
        Ok(ShellAssembly {
            columns,
            tri_slots,
            hinge_slots,
            patches,
            patch_slots,
            patch_hinges,
            hinge_angles,
            dihedrals: Vec::new(),
            fold_stiffness: None,
            bending: Bending::Fitted,
            par: all_threads(),
            bending_terms: Vec::new(),
            triangle_terms: Vec::new(),
            grad: vec![Vector3::zeros(); n],
            hess: vec![Matrix3::zeros(); pairs.len()],
            values: vec![0.0; entries.len()],
            rhs: vec![0.0; 3 * n],
            fixed: vec![false; n],
            loads: vec![Vector3::zeros(); n],
            extra: Vec::new(),
            energy: 0.0,
            pairs,
            lu,
        })
    }

    fn add<const N: usize>(&mut self, nodes: [usize; N], slots: &[usize], local: &Local<N>) {
        self.energy += local.energy;
        for a in 0..N {
            self.grad[nodes[a]] += local.grad[a];
            for b in 0..N {
                self.hess[slots[a * N + b]] += local.hess[a][b];
            }
        }
    }

    /// Assembles membrane, bending and magnetic terms at positions `x` in field `b` [T].
    pub fn assemble(
        &mut self,
        mesh: &ShellMesh,
        mat: &ShellMaterial,
        x: &[Vector3<f64>],
        b: &Vector3<f64>,
    ) {
        self.energy = 0.0;
        self.grad.iter_mut().for_each(|g| *g = Vector3::zeros());
        self.hess.iter_mut().for_each(|h| *h = Matrix3::zeros());
        self.extra.clear();
        // Membrane and magnetic terms of each triangle (in parallel), then added in order.
        let triangle = |t: usize| {
            let tri = &mesh.triangles[t];
            let x0 = tri.map(|i| mesh.nodes[i]);
            let xt = tri.map(|i| x[i]);
            let mut local = element::membrane(&x0, &xt, &mat.stiffer(mesh.stiffness[t]));
            let m = mesh.magnetization[t];
            if m.norm_squared() > 0.0 {
                local.add(&element::magnetic(&x0, &xt, &m, mesh.thickness, b));
            }
            local
        };
        let mut terms = std::mem::take(&mut self.triangle_terms);
        parallel::map_into(mesh.triangles.len(), self.par, triangle, &mut terms);
        for (t, term) in terms.iter().enumerate() {
            let slots = self.tri_slots[t];
            self.add(mesh.triangles[t], &slots, term);
        }
        self.triangle_terms = terms;
        match self.bending.patch_stiffness() {
            Some(stiffness) => {
                // Each hinge's dihedral angle once (both its triangles use it), then each
                // patch's fold energy over its reference-only stiffness.
                let key = (self.bending, *mat);
                if self.fold_stiffness.as_ref().is_none_or(|f| f.key != key) {
                    let k = self
                        .patches
                        .iter()
                        .zip(&mesh.stiffness)
                        .map(|((p, interior), &factor)| {
                            stiffness(&p.map(|i| mesh.nodes[i]), *interior, &mat.stiffer(factor))
                        })
                        .collect();
                    self.fold_stiffness = Some(FoldStiffness { key, k });
                }
                let hinge = |k: usize| element::dihedral(&mesh.hinges[k].map(|i| x[i]));
                let mut dihedrals = std::mem::take(&mut self.dihedrals);
                let mut terms = std::mem::take(&mut self.bending_terms);
                parallel::map_into(mesh.hinges.len(), self.par, hinge, &mut dihedrals);
                let fold_k = &self.fold_stiffness.as_ref().expect("computed above").k;
                let patch = |t: usize| {
                    let folds = std::array::from_fn(|i| {
                        self.patch_hinges[t][i].map(|(h, flipped)| {
                            let theta = &dihedrals[h];
                            let own = element::fold_hinge(i);
                            // The patch's hinge [b, a, d, c] is the mesh's [a, b, c, d] relabelled.
                            let nodes = if flipped {
                                [own[1], own[0], own[3], own[2]]
                            } else {
                                own
                            };
                            element::Fold {
                                theta,
                                nodes,
                                delta: element::fold_angle(theta.energy, self.hinge_angles[h]),
                            }
                        })
                    });
                    element::fold_energy(&fold_k[t], &folds)
                };
                parallel::map_into(self.patches.len(), self.par, patch, &mut terms);
                for (k, term) in terms.iter().enumerate() {
                    let (p, slots) = (self.patches[k].0, self.patch_slots[k]);
                    self.add(p, &slots, term);
                }
                self.bending_terms = terms;
                self.dihedrals = dihedrals;
            }
            None => {
                for (k, h) in mesh.hinges.iter().enumerate() {
                    let x0 = h.map(|i| mesh.nodes[i]);
                    let xh = h.map(|i| x[i]);
                    let slots = self.hinge_slots[k];
                    let mh = mat.stiffer(mesh.hinge_stiffness[k]);
                    self.add(*h, &slots, &element::hinge_bending(&x0, &xh, &mh));
                }
            }
        }
        for ((g, f), p) in self.grad.iter_mut().zip(&self.loads).zip(x) {
            *g -= f;
            self.energy -= f.dot(p);
        }
    }

    /// Adds the self-contact barrier at positions `x`; false if a pair is at or inside the
    /// barrier's offset (the state is not admissible).
    pub fn add_contact(&mut self, contact: &SelfContact, x: &[Vector3<f64>]) -> bool {
        contact.for_each_term(x, |i, j, t| {
            self.energy += t.energy;
            self.grad[i] += t.grad;
            self.grad[j] -= t.grad;
            // The first n slots are the diagonal blocks, in node order.
            self.hess[i] += t.hess;
            self.hess[j] += t.hess;
            self.extra.push((i, j, -t.hess));
            self.extra.push((j, i, -t.hess));
        })
    }

    /// Elastic strain energy of each triangle (membrane, plus bending for the per-triangle
    /// elements) [J].
    pub fn triangle_energies(
        &self,
        mesh: &ShellMesh,
        mat: &ShellMaterial,
        x: &[Vector3<f64>],
    ) -> Vec<f64> {
        mesh.triangles
            .iter()
            .zip(&self.patches)
            .zip(&mesh.stiffness)
            .map(|((tri, (p, interior)), &stiffness)| {
                let mat = &mat.stiffer(stiffness);
                let membrane =
                    element::membrane(&tri.map(|i| mesh.nodes[i]), &tri.map(|i| x[i]), mat).energy;
                let bending = match self.bending.patch_element() {
                    Some(element_fn) => {
                        element_fn(&p.map(|i| mesh.nodes[i]), &p.map(|i| x[i]), *interior, mat)
                            .energy
                    }
                    None => 0.0,
                };
                membrane + bending
            })
            .collect()
    }

    /// out = H v for the assembled Hessian H (every node free); `v` and `out` hold 3N values.
    pub fn hess_apply(&self, v: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        let extra = self.extra.iter().map(|(i, j, h)| (h, (*i, *j)));
        for (h, (i, j)) in self
            .hess
            .iter()
            .zip(self.pairs.iter().copied())
            .chain(extra)
        {
            let y = h * Vector3::new(v[3 * j], v[3 * j + 1], v[3 * j + 2]);
            for p in 0..3 {
                out[3 * i + p] += y[p];
            }
        }
    }

    /// out = A H for a dense 3N-column matrix A (column-major; column 3i + p of A, the
    /// component p of node i, stored where `layout` puts it), one block column per task
    /// ([`ShellAssembly::par`]); in the precision of A.
    pub fn dense_times_hess<T: Real>(&self, a: MatRef<'_, T>, layout: Columns, out: MatMut<'_, T>) {
        let n = self.columns.len();
        let src = |i: usize, p: usize| {
            let c = match layout {
                Columns::Interleaved => 3 * i + p,
                Columns::Grouped => p * n + i,
            };
            a.col(c).try_as_col_major().expect("column").as_slice()
        };
        let fill = |(mut block, column): (MatMut<'_, T>, &Vec<(usize, usize)>)| {
            block.fill(from_f64::<T>(0.0));
            for &(slot, i) in column {
                let h = &self.hess[slot];
                for q in 0..3 {
                    let dst = block
                        .rb_mut()
                        .col_mut(q)
                        .try_as_col_major_mut()
                        .expect("column");
                    let dst = dst.as_slice_mut();
                    for p in 0..3 {
                        if h[(p, q)] != 0.0 {
                            let c = from_f64::<T>(h[(p, q)]);
                            for (d, s) in dst.iter_mut().zip(src(i, p)) {
                                *d += c * *s;
                            }
                        }
                    }
                }
            }
        };
        let mut out = out;
        match kernel(self.par) {
            Par::Seq => {
                for (j, column) in self.columns.iter().enumerate() {
                    fill((out.rb_mut().subcols_mut(3 * j, 3), column));
                }
            }
            _ => out
                .rb_mut()
                .par_col_chunks_mut(3)
                .zip(self.columns.par_iter())
                .for_each(fill),
        }
        for &(i, j, ref h) in &self.extra {
            for q in 0..3 {
                for p in 0..3 {
                    let c = from_f64::<T>(h[(p, q)]);
                    for (r, s) in src(i, p).iter().enumerate() {
                        out[(r, 3 * j + q)] += c * *s;
                    }
                }
            }
        }
    }

    /// Largest gradient component over free nodes [N].
    pub fn residual(&self) -> f64 {
        self.grad
            .iter()
            .zip(&self.fixed)
            .filter(|(_, f)| !**f)
            .map(|(g, _)| g.amax())
            .fold(0.0, f64::max)
    }

    /// Solves (H + shift·D) δ = −g, D the diagonal of H (Levenberg–Marquardt scaling), with
    /// clamped nodes held at δ = 0.
    pub fn solve(&mut self, shift: f64, delta: &mut [Vector3<f64>]) -> Result<(), SolveError> {
        for (k, &(i, j)) in self.pairs.iter().enumerate() {
            let m = if self.fixed[i] || self.fixed[j] {
                if i == j {
                    Matrix3::identity()
                } else {
                    Matrix3::zeros()
                }
            } else if i == j {
                let mut m = self.hess[k];
                for d in 0..3 {
                    m[(d, d)] += shift * m[(d, d)].abs();
                }
                m
            } else {
                self.hess[k]
            };
            self.values[9 * k..9 * k + 9].copy_from_slice(m.transpose().as_slice());
        }
        for (i, g) in self.grad.iter().enumerate() {
            let g = if self.fixed[i] { Vector3::zeros() } else { -g };
            self.rhs[3 * i..3 * i + 3].copy_from_slice(g.as_slice());
        }
        self.lu.solve(&self.values, &mut self.rhs)?;
        for (i, d) in delta.iter_mut().enumerate() {
            *d = Vector3::new(self.rhs[3 * i], self.rhs[3 * i + 1], self.rhs[3 * i + 2]);
        }
        Ok(())
    }
}
