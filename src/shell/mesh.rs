//! Triangulation of the design outlines in their flat reference configuration.
//!
//! The film lies in z = 0 with x along the body from its rear end (x = 0) to its front (x = L)
//! and y across the width, centred on y = 0 (the layout of `rod::body`). Every outline is meshed
//! at a target element size `h_e` ([`DEFAULT_ELEMENT_SIZE_OVER_L`] · L is the paper's
//! ds = 0.23 mm for L = 5 mm):
//!
//! - **Rectangle**: an offset-row lattice of ny = max(⌈W/h_e⌉, 4) bands across (rounded up to
//!   even) and nx = ⌈L/h_x⌉ columns, h_x = min(h_e, 1.2 W/ny) (near-equilateral triangles where
//!   the width sets the size). Even rows carry nodes on the columns, odd rows halfway between
//!   them and at both ends; each band is the zigzag of triangles between its two rows (see
//!   [`Flat::lattice`]). Every interior triangle's neighbours are translates of one another, so
//!   a per-triangle curvature of any uniform bend or twist is exact and in balance, and the mesh
//!   is mirror-symmetric about x = L/2 and y = 0. (A grid of cells cut along one diagonal has
//!   this only where the diagonals all run one way; a checkerboard "union jack" keeps the
//!   symmetries but folds only the diagonals under a twist, 3.9× too stiff; diagonals mirrored
//!   per quadrant leave the fitted element out of balance along the flip lines.)
//! - **Ellipse** (axes L along x and W along y, centred at (L/2, 0)): a constrained Delaunay
//!   refinement (the `spade` crate, after Ruppert and Chew) of a polygon inscribed in the
//!   ellipse. The polygon's nodes are at most the target size apart, graded towards the narrow
//!   ends of a slender ellipse (spacing twice the local half-width there); its edges are kept
//!   as constraints that the refinement never splits, so every boundary node lies on the
//!   ellipse. Triangles with a smallest angle under 28° or an area over 0.6 times the target
//!   size squared get their circumcentre inserted. The target size is min(h_e, W/4).
//! - **Finger**: one lattice over the whole outline: bands across each flap span x ∈ [0, L],
//!   bands across a gap only the base, x ∈ [(1 − base_length) L, L]. The flaps' y-grids
//!   (max(⌈w/h_e⌉, 4) bands, even, w the flap width) and the gaps' (⌈gap W/h_e⌉) make the rows;
//!   the joint x = (1 − base_length) L is a seam, a node on every row, so no triangle straddles
//!   it and the flaps' triangles meet the base's along it. With gap = 0 the cuts have zero
//!   width: neighbouring flaps have separate (coincident) nodes along the cut and meet only in
//!   the base node at its rear edge. Element sizes above the flap width are refined across
//!   the flaps.
//!
//! Column counts use a ceiling tolerant to round-off, so h_e = L/n gives exactly n columns.
//! Triangles are counter-clockwise seen from +z and tagged with their [`Part`]. Their reference
//! magnetization is the mean of the design's profile over the triangle: the profile depends on
//! x only (for a given part), so the mean is the average along x weighted by the triangle's chord
//! length, sampled at 32 midpoints; segment boundaries inside a triangle are averaged, and a
//! boundary on a column is exact (it cuts each triangle through a vertex and the midpoint of the
//! opposite side, into halves the samples weigh evenly).
//!
//! Rejected (as [`MeshError`], never a panic): element sizes that are not finite and positive or
//! exceed the length L (a size above a part's width is refined across the part, at least
//! [`Grading::min_across`] elements), meshes of more than 200 000 triangles, and
//! geometry with zero area (non-positive dimensions, flaps of zero length or width).
use crate::design::{Design, FingerSpec, Magnetization, Outline, Part};
use nalgebra::{Vector2, Vector3};
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation as Cdt, Point2, RefinementParameters,
    Triangulation,
};
use std::collections::{HashMap, HashSet};

/// Element size over body length giving the paper's ds = 0.23 mm for L = 5 mm.
pub const DEFAULT_ELEMENT_SIZE_OVER_L: f64 = 0.046;

/// Largest mesh [`mesh_design`] builds.
const MAX_TRIANGLES: usize = 200_000;
/// Sample points along x per triangle for the mean magnetization.
const MAGNETIZATION_SAMPLES: usize = 32;
/// Smallest angle the ellipse refinement aims at [deg] (spade's angle limit).
const MIN_ANGLE_DEG: f64 = 28.0;
/// Largest triangle area the ellipse refinement accepts, over the target element size squared.
const MAX_AREA_OVER_SIZE_SQUARED: f64 = 0.6;
/// Triangles per (area / size²) of a refined ellipse (2.4 to 2.9 measured), for the a-priori
/// size check; the refinement itself stops soon after [`MAX_TRIANGLES`].
const ELLIPSE_DENSITY: f64 = 2.8;
/// Boundary node spacing at the narrow ends of an ellipse, over the local half-width.
const TIP_GRADING: f64 = 2.0;

/// A triangulated film in its flat reference configuration (z = 0).
#[derive(Debug, Clone)]
pub struct ShellMesh {
    /// Reference node positions [m].
    pub nodes: Vec<Vector3<f64>>,
    /// Triangles as node indices, counter-clockwise seen from +z.
    pub triangles: Vec<[usize; 3]>,
    /// Part of each triangle.
    pub parts: Vec<Part>,
    /// Reference remanent magnetization of each triangle [A/m], in the body frame (= lab frame
    /// at rest).
    pub magnetization: Vec<Vector3<f64>>,
    /// Interior edges as hinges [a, b, c, d]: edge (a, b) shared by triangles (a, b, c) and
    /// (b, a, d) (c and d the opposite vertices; orientation consistent so that the triangle
    /// containing c lists a before b counter-clockwise).
    pub hinges: Vec<[usize; 4]>,
    /// Young's modulus of each triangle over the composite's ([`Design::stiffness_of`]).
    pub stiffness: Vec<f64>,
    /// The same for each hinge: the mean of its two triangles'.
    pub hinge_stiffness: Vec<f64>,
    /// Film thickness h [m].
    pub thickness: f64,
}

/// A design or element size that cannot be meshed; each variant names the field and the
/// allowed range.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The element size is not finite and positive, or too large for the outline.
    #[error("element_size = {value} m is out of range: allowed (0, {max}] m ({reason})")]
    ElementSize {
        value: f64,
        max: f64,
        reason: &'static str,
    },
    /// The element size is so small that the mesh would be too large.
    #[error(
        "element_size = {value} m gives about {triangles} triangles, more than the limit of \
         {limit}: allowed element_size >= {min:.3e} m (about)"
    )]
    TooManyTriangles {
        value: f64,
        triangles: usize,
        limit: usize,
        min: f64,
    },
    /// The geometry has no area to mesh (or lacks a required part).
    #[error("{field} {message}")]
    Geometry {
        field: &'static str,
        message: String,
    },
}

/// How fine a mesh must be across each part, whatever the requested element size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grading {
    /// Elements across every part, at the least.
    pub min_across: f64,
    /// Largest length of an element along x over its width across.
    pub max_aspect: f64,
    /// Element width across over the requested element size (before `min_across`).
    pub across_over_along: f64,
}

impl Grading {
    /// The shell's: at least four elements across every part (three are needed to resolve a
    /// part's bending and the flow across it), elements at most 1.2 times as long as they are
    /// wide (near-equilateral: on 2:1 triangles the magnetic cantilever's error at the default
    /// size is 2.9 %, on these 0.7 %).
    pub const SHELL: Grading = Grading {
        min_across: 4.0,
        max_aspect: 1.2,
        across_over_along: 1.0,
    };
}

/// Meshes a validated design with target element size `h_e` [m] and the shell's grading.
///
/// Errors if `element_size` is not finite and positive or exceeds the length L (a size above a
/// part's width is refined across it: [`Grading`]), if the mesh would have more than 200 000
/// triangles, or if the geometry has no area.
pub fn mesh_design(design: &Design, element_size: f64) -> Result<ShellMesh, MeshError> {
    mesh_graded(design, element_size, Grading::SHELL)
}

/// [`mesh_design`] with grading `g` across the parts.
pub fn mesh_graded(design: &Design, element_size: f64, g: Grading) -> Result<ShellMesh, MeshError> {
    let (l, w) = (design.length(), design.width());
    for (field, value) in [
        ("geometry.length_mm", l),
        ("geometry.width_mm", w),
        ("geometry.thickness_mm", design.thickness()),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(MeshError::Geometry {
                field,
                message: format!("= {} mm is out of range: allowed (0, inf)", value * 1e3),
            });
        }
    }
    let h = element_size;
    let flat = match (design.geometry.outline, &design.geometry.finger) {
        (Outline::Rectangle, _) => {
            check_size(h, l, "at most the length L")?;
            let mut flat = Flat::default();
            let (hx, hy) = across(h, w, g);
            let (nx, ny) = (cells(l, hx), even(cells(w, hy).max(g.min_across)));
            check_budget(2.0 * nx * ny, h)?;
            let band = Band {
                x0: 0.0,
                x1: l,
                joint: 0.0,
                rear: Part::Base,
                front: Part::Base,
                owner: 0,
            };
            flat.lattice(
                &linspace(0.0, l, nx),
                &linspace(-0.5 * w, 0.5 * w, ny),
                &vec![Some(band); ny as usize],
                &[],
                0.0,
            );
            flat
        }
        (Outline::Ellipse, _) => {
            check_size(h, l, "at most the length L")?;
            ellipse(l, w, h, g)?
        }
        (Outline::Finger, Some(spec)) => finger(l, w, spec, h, g)?,
        (Outline::Finger, None) => {
            return Err(MeshError::Geometry {
                field: "geometry.finger",
                message: "is required for outline = \"finger\" (base_length in (0, 1), gap in \
                          [0, 0.5))"
                    .into(),
            });
        }
    };
    Ok(flat.finish(design))
}

impl ShellMesh {
    /// The mesh of a cantilever clamped at x = `x_clamp` (0 or L), and the nodes the clamp
    /// holds: every node of every triangle that touches the end, so each of those triangles is
    /// held whole (a rotation-free shell's slope lives in a triangle, not at a node). These reach
    /// a distance h from the end (one column of the lattice). The mesh is stretched along x so
    /// that the held elements straddle the clamp, from h/2 beyond it to h/2 inside: a
    /// rotation-free shell's slope is fixed over the held elements, so its discrete root is
    /// their middle, here the clamp itself, and the free length is L (not L − h/2, an error of
    /// first order in h). The part beyond the clamp carries the magnetization at the clamp (it
    /// is held, so it does no work).
    pub fn clamped(&self, design: &Design, x_clamp: f64) -> (ShellMesh, Vec<bool>) {
        let l = design.length();
        let mut d: Vec<f64> = self.nodes.iter().map(|p| (p.x - x_clamp).abs()).collect();
        let end = d.iter().copied().fold(f64::INFINITY, f64::min) + 1e-9 * l;
        let h = self
            .triangles
            .iter()
            .filter(|t| t.iter().any(|&i| d[i] <= end))
            .flat_map(|t| t.map(|i| d[i]))
            .fold(0.0, f64::max);
        let held: Vec<bool> = d.iter().map(|&d| d <= h + 1e-9 * l).collect();
        let sign = if x_clamp < 0.5 * l { 1.0 } else { -1.0 };
        let stretch = (l + 0.5 * h) / l;
        d.iter_mut().for_each(|d| *d = *d * stretch - 0.5 * h);
        let mut mesh = self.clone();
        for (p, d) in mesh.nodes.iter_mut().zip(&d) {
            p.x = x_clamp + sign * d;
        }
        mesh.magnetization = triangle_magnetizations(design, &mesh.triangles, &mesh.parts, |i| {
            let p = mesh.nodes[i];
            Vector2::new(p.x.clamp(0.0, l), p.y)
        });
        (mesh, held)
    }

    /// Total reference area [m²].
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| self.triangle_area(t))
            .sum()
    }

    /// Reference area of triangle `t` [m²]. Panics if `t` is out of range.
    pub fn triangle_area(&self, t: usize) -> f64 {
        let [a, b, c] = self.triangles[t].map(|i| self.nodes[i]);
        0.5 * (b - a).cross(&(c - a)).norm()
    }

    /// Nodes with reference x within `tol` of `x` (for clamping an end).
    pub fn nodes_at_x(&self, x: f64, tol: f64) -> Vec<usize> {
        (0..self.nodes.len())
            .filter(|&i| (self.nodes[i].x - x).abs() <= tol)
            .collect()
    }

    /// Mean distance from each node to its nearest neighbour along the mesh's edges [m].
    pub fn mean_spacing(&self) -> f64 {
        let mut nearest = vec![f64::INFINITY; self.nodes.len()];
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let d = (self.nodes[a] - self.nodes[b]).norm();
                nearest[a] = nearest[a].min(d);
                nearest[b] = nearest[b].min(d);
            }
        }
        nearest.iter().sum::<f64>() / nearest.len() as f64
    }

    /// Net reference magnetic moment Σ V_t M̃_t [A·m²].
    pub fn total_moment(&self) -> Vector3<f64> {
        self.magnetization
            .iter()
            .enumerate()
            .map(|(t, m)| m * (self.triangle_area(t) * self.thickness))
            .sum()
    }
}

fn check_size(h: f64, max: f64, reason: &'static str) -> Result<(), MeshError> {
    if h.is_finite() && h > 0.0 && h <= max {
        Ok(())
    } else {
        Err(MeshError::ElementSize {
            value: h,
            max,
            reason,
        })
    }
}

/// Rejects meshes of more than [`MAX_TRIANGLES`] triangles (`triangles` may be an estimate).
fn check_budget(triangles: f64, h: f64) -> Result<(), MeshError> {
    if triangles <= MAX_TRIANGLES as f64 {
        return Ok(());
    }
    Err(MeshError::TooManyTriangles {
        value: h,
        // Saturating conversion: the count only informs the message.
        triangles: triangles as usize,
        limit: MAX_TRIANGLES,
        min: h * (triangles / MAX_TRIANGLES as f64).sqrt(),
    })
}

/// Number of cells of size at most `h` across `length` (as f64, at least 1), tolerant to
/// round-off so that `h = length / n` gives n.
/// Element sizes along and across a part of width `width` for a requested size `h` and grading
/// `g`.
fn across(h: f64, width: f64, g: Grading) -> (f64, f64) {
    let hy = (h * g.across_over_along).min(width / g.min_across);
    (h.min(g.max_aspect * hy), hy)
}

fn cells(length: f64, h: f64) -> f64 {
    (length / h - 1e-9).ceil().max(1.0)
}

/// The even number at or above `n` (a whole number), so that rows mirror about the mid-line.
fn even(n: f64) -> f64 {
    2.0 * (0.5 * n).ceil()
}

/// `n + 1` equally spaced values from `a` to `b`.
fn linspace(a: f64, b: f64, n: f64) -> Vec<f64> {
    // n is a small whole number here (checked against the triangle budget).
    let n = n as usize;
    (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect()
}

/// The strip between two rows of a [`Flat::lattice`]: x from `x0` to `x1`, its triangles of
/// part `rear` before x = `joint` and `front` after it, its nodes before the lattice's
/// `shared_from` those of `owner`.
#[derive(Debug, Clone, Copy)]
struct Band {
    x0: f64,
    x1: f64,
    joint: f64,
    rear: Part,
    front: Part,
    owner: usize,
}

/// A flat triangulation under construction.
#[derive(Default)]
struct Flat {
    nodes: Vec<Vector2<f64>>,
    triangles: Vec<[usize; 3]>,
    parts: Vec<Part>,
}

impl Flat {
    /// Adds a structured film of offset rows: row r lies at y = `ys[r]`, and `bands[r]` (if
    /// any) covers the strip between rows r and r + 1. Even rows carry nodes on the columns
    /// `xs`, odd rows halfway between them, and every row also at the ends of its bands and on
    /// the `seams`. Each band is triangulated between seams by advancing along its two rows,
    /// always by the shorter new edge. Away from the seams and ends this is a three-directional
    /// lattice in which every triangle's neighbours are translates of one another, so the
    /// per-triangle curvatures of a uniform bend or twist are exact and in balance (a grid of
    /// cells cut along diagonals has this only where all diagonals run one way, and loses a
    /// mirror symmetry). Columns and rows symmetric about x = L/2 and y = 0, with an even
    /// number of bands, give a mesh with both mirror symmetries. Nodes at x below
    /// `shared_from` belong to their band's owner, so two flaps keep their own nodes along a
    /// zero-width cut.
    fn lattice(
        &mut self,
        xs: &[f64],
        ys: &[f64],
        bands: &[Option<Band>],
        seams: &[f64],
        shared_from: f64,
    ) {
        let tol = 1e-9 * (xs[xs.len() - 1] - xs[0]).abs().max(f64::MIN_POSITIVE);
        let inside = |x: f64, b: &Band| x >= b.x0 - tol && x <= b.x1 + tol;
        let rows: Vec<Vec<f64>> = (0..ys.len())
            .map(|r| {
                let mut row = Vec::new();
                for b in [r.checked_sub(1), Some(r)]
                    .into_iter()
                    .flatten()
                    .filter_map(|k| bands.get(k).copied().flatten())
                {
                    if r % 2 == 0 {
                        row.extend(xs.iter().copied().filter(|&x| inside(x, &b)));
                    } else {
                        row.extend(
                            xs.windows(2)
                                .filter(|c| inside(c[0], &b) && inside(c[1], &b))
                                .map(|c| 0.5 * (c[0] + c[1])),
                        );
                    }
                    row.extend([b.x0, b.x1]);
                    row.extend(seams.iter().copied().filter(|&x| inside(x, &b)));
                }
                row.sort_by(f64::total_cmp);
                row.dedup_by(|a, b| (*a - *b).abs() < tol);
                row
            })
            .collect();
        let mut ids: HashMap<(usize, usize, usize), usize> = HashMap::new();
        let mut node = |r: usize, k: usize, owner: usize, nodes: &mut Vec<Vector2<f64>>| {
            let x = rows[r][k];
            let owner = if x < shared_from - tol { owner } else { 0 };
            *ids.entry((r, k, owner)).or_insert_with(|| {
                nodes.push(Vector2::new(x, ys[r]));
                nodes.len() - 1
            })
        };
        for (r, band) in bands.iter().enumerate() {
            let Some(b) = band else { continue };
            let mut cuts: Vec<f64> = seams
                .iter()
                .copied()
                .filter(|&x| x > b.x0 + tol && x < b.x1 - tol)
                .collect();
            cuts.insert(0, b.x0);
            cuts.push(b.x1);
            for span in cuts.windows(2) {
                let within = |row: &Vec<f64>| -> Vec<usize> {
                    (0..row.len())
                        .filter(|&k| row[k] >= span[0] - tol && row[k] <= span[1] + tol)
                        .collect()
                };
                let (lo, hi) = (within(&rows[r]), within(&rows[r + 1]));
                let (xa, xb) = (&rows[r], &rows[r + 1]);
                let (mut i, mut k) = (0, 0);
                while i + 1 < lo.len() || k + 1 < hi.len() {
                    let advance_lower = k + 1 == hi.len()
                        || (i + 1 < lo.len()
                            && (xa[lo[i + 1]] - xb[hi[k]]).abs()
                                < (xb[hi[k + 1]] - xa[lo[i]]).abs() - tol);
                    let tri = if advance_lower {
                        i += 1;
                        [(r, lo[i - 1]), (r, lo[i]), (r + 1, hi[k])]
                    } else {
                        k += 1;
                        [(r, lo[i]), (r + 1, hi[k]), (r + 1, hi[k - 1])]
                    };
                    let centre = tri.iter().map(|&(q, j)| rows[q][j]).sum::<f64>() / 3.0;
                    self.triangles
                        .push(tri.map(|(q, j)| node(q, j, b.owner, &mut self.nodes)));
                    self.parts
                        .push(if centre < b.joint { b.rear } else { b.front });
                }
            }
        }
    }

    /// Adds the magnetization, the hinges and the third dimension.
    fn finish(self, design: &Design) -> ShellMesh {
        let magnetization =
            triangle_magnetizations(design, &self.triangles, &self.parts, |i| self.nodes[i]);
        let stiffness: Vec<f64> = self.parts.iter().map(|&p| design.stiffness_of(p)).collect();
        let (hinges, pairs) = hinges(&self.triangles);
        ShellMesh {
            hinge_stiffness: pairs
                .iter()
                .map(|&[s, t]| 0.5 * (stiffness[s] + stiffness[t]))
                .collect(),
            stiffness,
            hinges,
            nodes: self
                .nodes
                .iter()
                .map(|p| Vector3::new(p.x, p.y, 0.0))
                .collect(),
            triangles: self.triangles,
            parts: self.parts,
            magnetization,
            thickness: design.thickness(),
        }
    }
}

/// The finger outline: base block, then the three flap blocks sharing its rear column.
fn finger(l: f64, w: f64, spec: &FingerSpec, h: f64, g: Grading) -> Result<Flat, MeshError> {
    let (bl, gap) = (spec.base_length, spec.gap);
    if !(bl > 0.0 && bl < 1.0) {
        return Err(MeshError::Geometry {
            field: "geometry.finger.base_length",
            message: format!(
                "= {bl} leaves a base or flaps of zero area: allowed (0, 1) (fraction of L)"
            ),
        });
    }
    if !(0.0..0.5).contains(&gap) {
        return Err(MeshError::Geometry {
            field: "geometry.finger.gap",
            message: format!(
                "= {gap} leaves flaps of zero or negative width (1 - 2 gap)/3: allowed [0, 0.5) \
                 (fraction of W)"
            ),
        });
    }
    let flap_w = spec.flap_width() * w;
    check_size(h, l, "at most the length L")?;
    // The flaps set the grid: the base shares their y-lines.
    let (hx, hy) = across(h, flap_w, g);
    let x_joint = (1.0 - bl) * l;
    let (nx_flap, nx_base) = (cells(x_joint, hx), cells(l - x_joint, hx));
    let ny_flap = even(cells(flap_w, hy).max(g.min_across));
    let ny_gap = if gap > 0.0 { cells(gap * w, hy) } else { 0.0 };
    let ny_base = 3.0 * ny_flap + 2.0 * ny_gap;
    check_budget(2.0 * (nx_base * ny_base + 3.0 * nx_flap * ny_flap), h)?;

    // The base's y-grid: flap, gap, flap, gap, flap; `ranges` are the flaps' index ranges in it.
    let edges = spec
        .flap_offsets()
        .map(|c| ((c * w - 0.5 * flap_w), (c * w + 0.5 * flap_w)));
    let mut ys = vec![edges[0].0];
    let mut ranges = [(0, 0); 3];
    for (k, &(lo, hi)) in edges.iter().enumerate() {
        if k > 0 && ny_gap > 0.0 {
            ys.extend(&linspace(edges[k - 1].1, lo, ny_gap)[1..]);
        }
        let j0 = ys.len() - 1;
        ys.extend(&linspace(lo, hi, ny_flap)[1..]);
        ranges[k] = (j0, ys.len() - 1);
    }

    let mut flat = Flat::default();
    let mut xs = linspace(0.0, x_joint, nx_flap);
    xs.extend(&linspace(x_joint, l, nx_base)[1..]);
    let bands: Vec<Option<Band>> = (0..ys.len() - 1)
        .map(|r| {
            let flap = ranges.iter().position(|&(j0, j1)| (j0..j1).contains(&r));
            Some(Band {
                x0: if flap.is_some() { 0.0 } else { x_joint },
                x1: l,
                joint: x_joint,
                rear: match flap {
                    Some(1) => Part::CentralFlap,
                    _ => Part::OuterFlaps,
                },
                front: Part::Base,
                owner: flap.map_or(0, |k| k + 1),
            })
        })
        .collect();
    flat.lattice(&xs, &ys, &bands, &[x_joint], x_joint);
    Ok(flat)
}

/// The mean remanent magnetization of each triangle, its corners given by `corner`.
fn triangle_magnetizations(
    design: &Design,
    triangles: &[[usize; 3]],
    parts: &[Part],
    corner: impl Fn(usize) -> Vector2<f64>,
) -> Vec<Vector3<f64>> {
    let (l, mr) = (design.length(), design.remanent_magnetization());
    triangles
        .iter()
        .zip(parts)
        .map(|(t, &part)| mean_magnetization(&design.magnetization, t.map(&corner), part, l, mr))
        .collect()
}

/// Mean of the profile over a triangle: the profile depends on x only, so the mean is the
/// chord-length-weighted mean along x, sampled at midpoints.
fn mean_magnetization(
    profile: &Magnetization,
    corners: [Vector2<f64>; 3],
    part: Part,
    length: f64,
    remanent: f64,
) -> Vector3<f64> {
    let mut x = corners.map(|p| p.x);
    x.sort_by(f64::total_cmp);
    let [x0, x1, x2] = x;
    // Chord length across the triangle at abscissa s, up to a constant factor (a hat function
    // with its peak at the middle vertex); the samples lie strictly inside (x0, x2).
    let chord = |s: f64| {
        if s < x1 {
            (s - x0) / (x1 - x0)
        } else {
            (x2 - s) / (x2 - x1)
        }
    };
    let (sum, weight) = (0..MAGNETIZATION_SAMPLES)
        .map(|k| x0 + (x2 - x0) * (k as f64 + 0.5) / MAGNETIZATION_SAMPLES as f64)
        .fold((Vector3::zeros(), 0.0), |(sum, weight), s| {
            let c = chord(s);
            (sum + profile.at(s / length, part, remanent) * c, weight + c)
        });
    sum / weight
}

/// Interior edges as hinges, in the order their second triangle appears, with the two
/// triangles of each.
fn hinges(triangles: &[[usize; 3]]) -> (Vec<[usize; 4]>, Vec<[usize; 2]>) {
    // Directed edge (a, b) of a triangle seen once so far -> its opposite vertex and triangle.
    let mut open: HashMap<(usize, usize), (usize, usize)> =
        HashMap::with_capacity(2 * triangles.len());
    let mut hinges = Vec::with_capacity(3 * triangles.len() / 2);
    let mut pairs = Vec::with_capacity(3 * triangles.len() / 2);
    for (ti, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            match open.remove(&(b, a)) {
                // The earlier triangle (b, a, d) lists b before a.
                Some((d, earlier)) => {
                    hinges.push([b, a, d, c]);
                    pairs.push([earlier, ti]);
                }
                None => {
                    open.insert((a, b), (c, ti));
                }
            }
        }
    }
    (hinges, pairs)
}

// ---------------------------------------------------------------------------------------------
// Ellipse: constrained Delaunay refinement (spade) of an inscribed polygon.
// ---------------------------------------------------------------------------------------------

/// The ellipse outline meshed by constrained Delaunay refinement at target size
/// min(h, W/min_across).
fn ellipse(l: f64, w: f64, h: f64, g: Grading) -> Result<Flat, MeshError> {
    let shape = Ellipse {
        centre: Vector2::new(0.5 * l, 0.0),
        a: 0.5 * l,
        b: 0.5 * w,
    };
    let size = (h * g.across_over_along).min(w / g.min_across);
    let area = std::f64::consts::PI * shape.a * shape.b;
    check_budget(ELLIPSE_DENSITY * area / (size * size), h)?;
    let boundary: Vec<_> = shape
        .boundary(size, h)?
        .iter()
        .map(|p| Point2::new(p.x, p.y))
        .collect();
    let n = boundary.len();
    let edges = (0..n).map(|i| [i, (i + 1) % n]).collect();
    let mut cdt =
        Cdt::<Point2<f64>>::bulk_load_cdt(boundary, edges).map_err(|e| MeshError::Geometry {
            field: "geometry",
            message: format!("cannot be triangulated as an ellipse: {e}"),
        })?;
    let refinement = cdt.refine(
        RefinementParameters::new()
            .with_angle_limit(AngleLimit::from_deg(MIN_ANGLE_DEG))
            .with_max_allowed_area(MAX_AREA_OVER_SIZE_SQUARED * size * size)
            .keep_constraint_edges()
            .exclude_outer_faces(true)
            // Stops soon after the triangle limit (triangles ≈ 2 × vertices).
            .with_max_additional_vertices(MAX_TRIANGLES / 2),
    );
    let outer: HashSet<_> = refinement.excluded_faces.into_iter().collect();
    let mut flat = Flat::default();
    let mut ids = vec![None; cdt.num_vertices()];
    for face in cdt.inner_faces().filter(|f| !outer.contains(&f.fix())) {
        // Spade lists a face's vertices counter-clockwise.
        let tri = face.vertices().map(|v| {
            *ids[v.fix().index()].get_or_insert_with(|| {
                let p = v.position();
                flat.nodes.push(Vector2::new(p.x, p.y));
                flat.nodes.len() - 1
            })
        });
        flat.triangles.push(tri);
    }
    let triangles = flat.triangles.len();
    if !refinement.refinement_complete || triangles > MAX_TRIANGLES {
        return Err(MeshError::TooManyTriangles {
            value: h,
            triangles,
            limit: MAX_TRIANGLES,
            min: h * (triangles as f64 / MAX_TRIANGLES as f64).sqrt(),
        });
    }
    flat.parts = vec![Part::Base; triangles];
    Ok(flat)
}

#[derive(Clone, Copy)]
struct Ellipse {
    centre: Vector2<f64>,
    /// Semi-axis along x.
    a: f64,
    /// Semi-axis along y.
    b: f64,
}

impl Ellipse {
    fn point(&self, theta: f64) -> Vector2<f64> {
        self.centre + Vector2::new(self.a * theta.cos(), self.b * theta.sin())
    }

    /// Boundary nodes counter-clockwise from θ = 0, at most `size` apart and graded towards the
    /// ends of the major axis of a narrow ellipse: the spacing is min(size, 2 max(w, ρ)), w the
    /// local half-width and ρ = b²/a (a ≥ b the semi-axes) the radius of curvature at the ends,
    /// so that the narrow ends get well-shaped triangles though the boundary edges are never
    /// split (no grading unless 2ρ < size). The number of nodes is a multiple of 4, so that the
    /// ends of both axes are nodes, and at least 12. Errors (for element size `h`) if the nodes
    /// alone would exceed the triangle limit.
    fn boundary(&self, size: f64, h: f64) -> Result<Vec<Vector2<f64>>, MeshError> {
        let (minor, major) = (self.a.min(self.b), self.a.max(self.b));
        let rho = minor * minor / major;
        let density = |t: f64| {
            let (sin, cos) = t.sin_cos();
            let across = if self.a >= self.b { sin } else { cos };
            let spacing = size.min(TIP_GRADING * (minor * across.abs()).max(rho));
            (self.a * sin).hypot(self.b * cos) / spacing
        };
        // Cumulative node count at θ_k = k τ/m, by the midpoint rule.
        let cumulative = |m: usize| {
            let dt = std::f64::consts::TAU / m as f64;
            let mut sums = Vec::with_capacity(m + 1);
            sums.push(0.0);
            for k in 0..m {
                let last = sums[k];
                sums.push(last + density((k as f64 + 0.5) * dt) * dt);
            }
            sums
        };
        let estimate = cumulative(1024)[1024];
        // A polygon of n nodes has at least n - 2 triangles.
        check_budget(estimate, h)?;
        // Both counts are small whole numbers here (checked against the triangle budget).
        let nodes = |total: f64| 4 * ((total / 4.0).ceil() as usize).max(3);
        let m = 64 * nodes(estimate);
        let (count, dt) = (cumulative(m), std::f64::consts::TAU / m as f64);
        let n = nodes(count[m]);
        let mut k = 0;
        Ok((0..n)
            .map(|i| {
                let target = count[m] * i as f64 / n as f64;
                while k + 1 < m && count[k + 1] <= target {
                    k += 1;
                }
                let frac = (target - count[k]) / (count[k + 1] - count[k]);
                self.point((k as f64 + frac) * dt)
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::design_file::load_design;
    use std::collections::HashSet;
    use std::path::PathBuf;

    fn design(name: &str) -> Design {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("designs")
            .join(format!("{name}.toml"));
        load_design(&path, &[]).expect("design file loads")
    }

    fn default_mesh(d: &Design) -> ShellMesh {
        mesh_design(d, DEFAULT_ELEMENT_SIZE_OVER_L * d.length()).expect("meshes")
    }

    fn ellipse_design(length_mm: f64, width_mm: f64) -> Design {
        let mut d = design("carangiform");
        d.geometry.outline = Outline::Ellipse;
        d.geometry.length_mm = length_mm;
        d.geometry.width_mm = width_mm;
        d
    }

    const NAMES: [&str; 5] = [
        "anguilliform",
        "carangiform",
        "drag-induced",
        "field-induced",
        "finger-shaped",
    ];

    fn signed_area(m: &ShellMesh, t: usize) -> f64 {
        let [a, b, c] = m.triangles[t].map(|i| m.nodes[i]);
        0.5 * (b - a).cross(&(c - a)).z
    }

    fn min_angle_deg(m: &ShellMesh) -> f64 {
        m.triangles
            .iter()
            .flat_map(|t| {
                (0..3).map(move |k| {
                    let [o, p, q] = [t[k], t[(k + 1) % 3], t[(k + 2) % 3]].map(|i| m.nodes[i]);
                    (p - o).angle(&(q - o)).to_degrees()
                })
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Undirected edge -> number of triangles using it.
    fn edge_counts(m: &ShellMesh) -> HashMap<(usize, usize), usize> {
        let mut counts = HashMap::new();
        for t in &m.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *counts.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        counts
    }

    /// Directed boundary edges (a, b) with the film on their left.
    fn boundary_edges(m: &ShellMesh) -> Vec<(usize, usize)> {
        let counts = edge_counts(m);
        m.triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .filter(|&(a, b)| counts[&(a.min(b), a.max(b))] == 1)
            .collect()
    }

    fn boundary_loops(m: &ShellMesh) -> usize {
        let edges = boundary_edges(m);
        let next: HashMap<usize, usize> = edges.iter().copied().collect();
        assert_eq!(
            next.len(),
            edges.len(),
            "a boundary node starts two boundary edges"
        );
        let mut seen = HashSet::new();
        let mut loops = 0;
        for &(start, _) in &edges {
            if seen.contains(&start) {
                continue;
            }
            loops += 1;
            let mut v = start;
            while seen.insert(v) {
                v = next[&v];
            }
            assert_eq!(v, start, "boundary edges do not close into loops");
        }
        loops
    }

    /// Orientation, hinges and topology of a disk-like mesh.
    fn check_topology(m: &ShellMesh) {
        assert_eq!(m.parts.len(), m.triangles.len());
        assert_eq!(m.magnetization.len(), m.triangles.len());
        for t in 0..m.triangles.len() {
            assert!(
                signed_area(m, t) > 0.0,
                "triangle {t} is not counter-clockwise"
            );
            assert!(m.nodes[m.triangles[t][0]].z == 0.0);
        }
        let counts = edge_counts(m);
        assert!(counts.values().all(|&c| c <= 2), "non-manifold edge");
        let interior: HashSet<_> = counts
            .iter()
            .filter(|&(_, &c)| c == 2)
            .map(|(&e, _)| e)
            .collect();
        let mut hinged = HashSet::new();
        let tris: HashSet<[usize; 3]> = m
            .triangles
            .iter()
            .flat_map(|&[a, b, c]| [[a, b, c], [b, c, a], [c, a, b]])
            .collect();
        for &[a, b, c, d] in &m.hinges {
            assert!(hinged.insert((a.min(b), a.max(b))), "edge in two hinges");
            assert!(
                tris.contains(&[a, b, c]),
                "hinge triangle (a, b, c) missing"
            );
            assert!(
                tris.contains(&[b, a, d]),
                "hinge triangle (b, a, d) missing"
            );
        }
        assert_eq!(
            hinged, interior,
            "hinges are not exactly the interior edges"
        );
        let used: HashSet<usize> = m.triangles.iter().flatten().copied().collect();
        assert_eq!(used.len(), m.nodes.len(), "unused nodes");
        let euler = m.nodes.len() as i64 - counts.len() as i64 + m.triangles.len() as i64;
        assert_eq!(euler, 1, "V - E + F of a disk");
        assert_eq!(boundary_loops(m), 1);
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Σ V M̃ of a segments profile on a full-width rectangle.
    fn analytic_moment(d: &Design) -> Vector3<f64> {
        let Magnetization::Segments { segments } = &d.magnetization else {
            panic!("segments profile expected");
        };
        let volume = d.length() * d.width() * d.thickness();
        segments
            .iter()
            .filter_map(|s| {
                let dir = Vector3::from(s.direction?).normalize();
                let m = s
                    .magnitude_ka_per_m
                    .map_or(d.remanent_magnetization(), |v| v * 1e3);
                Some(dir * (m * s.length * volume))
            })
            .sum()
    }

    #[test]
    fn every_design_meshes_with_a_consistent_topology() {
        for name in NAMES {
            let m = default_mesh(&design(name));
            check_topology(&m);
        }
        for (l, w) in [(5.0, 5.0), (5.0, 0.625), (3.0, 1.0)] {
            check_topology(&default_mesh(&ellipse_design(l, w)));
        }
    }

    #[test]
    fn rectangle_area_lattice_and_mirrors() {
        for name in ["carangiform", "anguilliform", "drag-induced"] {
            let d = design(name);
            let m = default_mesh(&d);
            assert!(rel(m.area(), d.length() * d.width()) < 1e-12, "{name}");
        }
        let d = design("anguilliform");
        let h = DEFAULT_ELEMENT_SIZE_OVER_L * d.length();
        let m = mesh_design(&d, h).unwrap();
        // Four across 0.625 mm (0.156 mm), so columns 1.2 times that apart: ⌈5/0.1875⌉ = 27.
        let (nx, ny) = (27, 4);
        // Even rows on the nx + 1 columns, odd rows between them and at both ends.
        assert_eq!(m.nodes.len(), 3 * (nx + 1) + 2 * (nx + 2));
        assert_eq!(m.triangles.len(), ny * (2 * nx + 1));
        assert_eq!(m.nodes_at_x(0.0, 1e-12).len(), ny + 1);
        assert_eq!(m.nodes_at_x(d.length(), 1e-12).len(), ny + 1);
        // A size above W/4 still gives four across.
        let m = mesh_design(&d, 0.9 * d.width()).unwrap();
        assert_eq!(m.nodes_at_x(0.0, 1e-12).len(), 5);
        // h = L/n gives exactly n columns where the width does not limit it.
        let d = design("carangiform");
        let m = mesh_design(&d, d.length() / 20.0).unwrap();
        assert_eq!(m.triangles.len(), 20 * 41);
        // Both mirror symmetries, about x = L/2 and y = 0, triangle by triangle.
        for name in ["carangiform", "anguilliform", "drag-induced"] {
            let d = design(name);
            let m = default_mesh(&d);
            let key = |p: Vector3<f64>| ((p.x * 1e9).round() as i64, (p.y * 1e9).round() as i64);
            let set = |f: &dyn Fn(Vector3<f64>) -> Vector3<f64>| -> HashSet<[(i64, i64); 3]> {
                m.triangles
                    .iter()
                    .map(|t| {
                        let mut k = t.map(|i| key(f(m.nodes[i])));
                        k.sort();
                        k
                    })
                    .collect()
            };
            let l = d.length();
            let same = set(&|p| p);
            assert!(
                set(&|p| Vector3::new(l - p.x, p.y, 0.0)) == same,
                "{name}: x mirror"
            );
            assert!(
                set(&|p| Vector3::new(p.x, -p.y, 0.0)) == same,
                "{name}: y mirror"
            );
        }
    }

    #[test]
    fn ellipse_area_converges_and_boundary_lies_on_the_ellipse() {
        let d = ellipse_design(5.0, 5.0);
        let (l, w) = (d.length(), d.width());
        let exact = std::f64::consts::PI * l * w / 4.0;
        let mut h = DEFAULT_ELEMENT_SIZE_OVER_L * l;
        let mut last_err = f64::INFINITY;
        for level in 0..3 {
            let m = mesh_design(&d, h).unwrap();
            let err = rel(m.area(), exact);
            assert!(m.area() < exact, "an inscribed polygon has less area");
            if level == 0 {
                assert!(err < 0.01, "area error {err} at default size");
            } else {
                assert!(err < 0.5 * last_err, "area error {err} after {last_err}");
            }
            last_err = err;
            h *= 0.5;
        }
        for (lm, wm) in [(5.0, 5.0), (5.0, 0.625)] {
            let d = ellipse_design(lm, wm);
            let m = default_mesh(&d);
            let (a, b) = (0.5 * d.length(), 0.5 * d.width());
            let counts = edge_counts(&m);
            for (&(p, q), &c) in &counts {
                if c == 1 {
                    for v in [p, q] {
                        let n = m.nodes[v];
                        let r = ((n.x - a) / a).powi(2) + (n.y / b).powi(2);
                        assert!((r - 1.0).abs() < 1e-12, "boundary node {v} off the ellipse");
                    }
                }
            }
            assert_eq!(m.nodes_at_x(0.0, 1e-12).len(), 1, "rear tip is a node");
            assert_eq!(
                m.nodes_at_x(d.length(), 1e-12).len(),
                1,
                "front tip is a node"
            );
        }
    }

    #[test]
    fn ellipse_quality_and_size() {
        for (l, w) in [
            (5.0, 5.0),
            (5.0, 2.5),
            (5.0, 0.8666),
            (5.0, 0.625),
            (1.0, 5.0),
        ] {
            let d = ellipse_design(l, w);
            for factor in [1.0, 0.5] {
                let h = factor * DEFAULT_ELEMENT_SIZE_OVER_L * d.length().max(d.width());
                let h = h.min(d.width());
                let m = mesh_design(&d, h).unwrap();
                let angle = min_angle_deg(&m);
                assert!(
                    angle > 20.0,
                    "min angle {angle}° for {l} x {w} mm at h = {h}"
                );
                let counts = edge_counts(&m);
                let mean = counts
                    .keys()
                    .map(|&(a, b)| (m.nodes[a] - m.nodes[b]).norm())
                    .sum::<f64>()
                    / counts.len() as f64;
                let target = h.min(0.5 * d.width());
                assert!(
                    (0.6..1.3).contains(&(mean / target)),
                    "mean edge {mean} for target {target} ({l} x {w} mm)"
                );
                let min_area = (0..m.triangles.len())
                    .map(|t| m.triangle_area(t))
                    .fold(f64::INFINITY, f64::min);
                assert!(min_area > 1e-3 * target * target);
            }
        }
    }

    #[test]
    fn finger_area_parts_and_connection() {
        let d = design("finger-shaped");
        let (l, w) = (d.length(), d.width());
        let spec = d.geometry.finger.unwrap();
        let x_joint = (1.0 - spec.base_length) * l;
        let m = default_mesh(&d);
        let expected = l * w - 2.0 * spec.gap * w * x_joint;
        assert!(rel(m.area(), expected) < 1e-12);
        check_topology(&m);

        // Gaps are empty; parts sit where they belong.
        let pitch = (spec.flap_width() + spec.gap) * w;
        let half_flap = 0.5 * spec.flap_width() * w;
        for (t, tri) in m.triangles.iter().enumerate() {
            let c = tri.iter().map(|&i| m.nodes[i]).sum::<Vector3<f64>>() / 3.0;
            let flap = [-pitch, 0.0, pitch]
                .iter()
                .position(|&o| (c.y - o).abs() < half_flap);
            match m.parts[t] {
                Part::Base => assert!(c.x > x_joint),
                Part::OuterFlaps => assert!(c.x < x_joint && matches!(flap, Some(0 | 2))),
                Part::CentralFlap => assert!(c.x < x_joint && flap == Some(1)),
            }
            assert!(c.x > x_joint || flap.is_some(), "triangle {t} in a gap");
        }
        // Flaps meet the base only along its rear edge, and never each other.
        for &[a, b, c, dd] in &m.hinges {
            let find = |x: [usize; 3]| {
                m.triangles
                    .iter()
                    .position(|t| (0..3).any(|k| [t[k], t[(k + 1) % 3], t[(k + 2) % 3]] == x))
                    .unwrap()
            };
            let (p1, p2) = (m.parts[find([a, b, c])], m.parts[find([b, a, dd])]);
            if p1 != p2 {
                assert!(
                    p1 == Part::Base || p2 == Part::Base,
                    "two flaps share an edge"
                );
                for v in [a, b] {
                    assert!((m.nodes[v].x - x_joint).abs() < 1e-12);
                }
            }
        }
        // Flap nodes on the rear edge of the base are base nodes (no duplicates there).
        let joint = m.nodes_at_x(x_joint, 1e-12);
        let positions: HashSet<(u64, u64)> = joint
            .iter()
            .map(|&i| (m.nodes[i].x.to_bits(), m.nodes[i].y.to_bits()))
            .collect();
        assert_eq!(
            positions.len(),
            joint.len(),
            "duplicate nodes on the joint line"
        );
        // The rear end: three flaps, each at least two elements across.
        let rear = m.nodes_at_x(0.0, 1e-12);
        assert!(rear.len() >= 9 && rear.len().is_multiple_of(3));

        // Zero-width cuts: flaps separate along the cuts, joined at the base's rear edge.
        let mut d0 = d.clone();
        d0.geometry.finger = Some(FingerSpec { gap: 0.0, ..spec });
        let m0 = default_mesh(&d0);
        assert!(rel(m0.area(), l * w) < 1e-12);
        check_topology(&m0);
    }

    #[test]
    fn magnetization_moment_matches_the_profile() {
        // Segment boundaries on columns (0.45 L, and 0.67 L): exact.
        for (name, n) in [("carangiform", 20.0), ("drag-induced", 100.0)] {
            let d = design(name);
            let m = mesh_design(&d, d.length() / n).unwrap();
            let exact = analytic_moment(&d);
            let err = (m.total_moment() - exact).norm() / exact.norm();
            assert!(err < 1e-9, "{name}: relative moment error {err}");
        }
        // Default size: boundaries inside triangles are averaged.
        for name in ["carangiform", "drag-induced", "field-induced"] {
            let d = design(name);
            let m = default_mesh(&d);
            let exact = analytic_moment(&d);
            let err = (m.total_moment() - exact).norm() / exact.norm();
            assert!(err < 0.01, "{name}: relative moment error {err}");
        }
        // Finger: base and outer flaps magnetized along y, central flap passive.
        let d = design("finger-shaped");
        let m = default_mesh(&d);
        let spec = d.geometry.finger.unwrap();
        let (l, w) = (d.length(), d.width());
        let magnetized =
            spec.base_length * l * w + 2.0 * spec.flap_width() * w * (1.0 - spec.base_length) * l;
        let exact = Vector3::y() * (d.remanent_magnetization() * magnetized * d.thickness());
        assert!((m.total_moment() - exact).norm() / exact.norm() < 1e-9);
        for (t, part) in m.parts.iter().enumerate() {
            assert_eq!(m.magnetization[t].norm() == 0.0, *part == Part::CentralFlap);
        }
        // Harmonic, one full turn: the moment vanishes.
        let d = design("anguilliform");
        let m = default_mesh(&d);
        let scale = d.remanent_magnetization() * d.length() * d.width() * d.thickness();
        assert!(m.total_moment().norm() < 1e-3 * scale);
    }

    #[test]
    fn bad_element_sizes_and_geometry_are_errors() {
        let d = design("carangiform");
        for h in [f64::NAN, f64::INFINITY, 0.0, -1e-4, 1.01 * d.length()] {
            let e = mesh_design(&d, h).unwrap_err();
            assert!(matches!(e, MeshError::ElementSize { max, .. } if max == d.length()));
            assert!(e.to_string().starts_with("element_size"), "{e}");
        }
        let e = mesh_design(&d, 1e-6).unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::TooManyTriangles {
                    limit: MAX_TRIANGLES,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("element_size"), "{e}");
        let e = mesh_design(&ellipse_design(5.0, 5.0), 1e-6).unwrap_err();
        assert!(matches!(e, MeshError::TooManyTriangles { .. }), "{e}");
        // An element wider than the film is refined across it: on the rectangle four cells
        // across (five rows of nodes), at most twice as long as wide; on the ellipse every edge
        // within 1.5 × W/4, the target size (its refinement bounds the area and angles, not the
        // edges).
        let r = design("drag-induced");
        let m = mesh_design(&r, 1.5 * r.width()).unwrap();
        let mut rows: Vec<f64> = m.nodes.iter().map(|p| p.y).collect();
        rows.sort_by(f64::total_cmp);
        rows.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        assert_eq!(rows.len(), 5);
        let e = ellipse_design(5.0, 1.0);
        let m = mesh_design(&e, 1.1e-3).unwrap();
        let longest = m
            .triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .map(|(a, b)| (m.nodes[a] - m.nodes[b]).norm())
            .fold(0.0, f64::max);
        eprintln!(
            "ellipse longest edge over W/4: {}",
            longest / (0.25 * e.width())
        );
        assert!(longest <= 1.5 * 0.25 * e.width(), "{longest}");

        let f = design("finger-shaped");
        let spec = f.geometry.finger.unwrap();
        let flap_w = spec.flap_width() * f.width();
        // An element wider than a flap is refined across the flaps: four elements across each.
        for h in [flap_w, 1.01 * flap_w, 3.0 * flap_w] {
            let m = mesh_design(&f, h).unwrap();
            let tip = m.nodes_at_x(0.0, 1e-12);
            assert_eq!(tip.len(), 3 * 5, "h = {h}: three flaps of four elements");
        }
        let e = mesh_design(&f, 1e-6).unwrap_err();
        assert!(matches!(e, MeshError::TooManyTriangles { .. }), "{e}");

        let h = DEFAULT_ELEMENT_SIZE_OVER_L * f.length();
        for (base_length, gap, field) in [
            (1.0, 0.06, "geometry.finger.base_length"),
            (0.0, 0.06, "geometry.finger.base_length"),
            (0.4, 0.5, "geometry.finger.gap"),
            (0.4, -0.1, "geometry.finger.gap"),
        ] {
            let mut bad = f.clone();
            bad.geometry.finger = Some(FingerSpec { base_length, gap });
            let e = mesh_design(&bad, h).unwrap_err();
            assert!(
                matches!(e, MeshError::Geometry { field: f, .. } if f == field),
                "{e}"
            );
        }
        let mut bad = f.clone();
        bad.geometry.finger = None;
        assert!(matches!(
            mesh_design(&bad, h),
            Err(MeshError::Geometry {
                field: "geometry.finger",
                ..
            })
        ));
        let mut bad = d.clone();
        bad.geometry.width_mm = 0.0;
        assert!(matches!(
            mesh_design(&bad, h),
            Err(MeshError::Geometry {
                field: "geometry.width_mm",
                ..
            })
        ));
    }

    #[test]
    fn statistics_of_the_paper_designs() {
        for name in NAMES {
            let d = design(name);
            let m = default_mesh(&d);
            let angle = min_angle_deg(&m);
            println!(
                "{name}: {} nodes, {} triangles, {} hinges, min angle {angle:.1}°",
                m.nodes.len(),
                m.triangles.len(),
                m.hinges.len()
            );
            assert!(angle > 20.0);
        }
        for (l, w) in [(5.0, 5.0), (5.0, 0.625)] {
            let m = default_mesh(&ellipse_design(l, w));
            println!(
                "ellipse {l} x {w} mm: {} nodes, {} triangles, min angle {:.1}°",
                m.nodes.len(),
                m.triangles.len(),
                min_angle_deg(&m)
            );
        }
    }
}
