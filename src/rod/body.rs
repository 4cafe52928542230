//! The discretized rod network of a design: nodes, segments, bends, joints and their constants.
//!
//! Each rod is a chain of straight segments between nodes along the body x axis; a segment carries
//! an orthonormal frame R = [t d_y d_z] (columns: tangent, width direction, film normal). The
//! finger-shaped film is three flap rods joined rigidly (by stiff penalties) to the rear end of a
//! base rod, at their lateral offsets.
use crate::design::{Design, FingerSpec, Outline, Part};
use crate::rod::drag::{DragCoefficients, drag_length};
use crate::rod::plate::plate_factor;
use crate::rod::settings::RodSettings;
use nalgebra::Vector3;

/// One straight piece of rod between nodes `a` and `b`.
#[derive(Debug, Clone)]
pub struct SegmentData {
    pub a: usize,
    pub b: usize,
    /// Reference length [m].
    pub l0: f64,
    /// Width [m].
    pub width: f64,
    /// Magnetic moment V M̃ in the body frame [A·m²].
    pub moment: Vector3<f64>,
    /// Axial and shear stiffnesses (E A, k_s, k_s) [N].
    pub stretch: Vector3<f64>,
    /// Twist and bending stiffnesses (G J, E I_y, E I_z) [N·m²].
    pub bend: Vector3<f64>,
    /// Trapezoidal twist stiffness E h W⁵/360 [N·m⁴]: the torque E h W⁵ τ³/360 (0: none).
    pub trapezoidal: f64,
    pub drag: DragCoefficients,
    pub part: Part,
    /// Reference x/L of the segment's ends (for the magnetization layout and output).
    pub s_range: (f64, f64),
}

/// Bend–twist coupling between two segments sharing a node (or a joint).
#[derive(Debug, Clone)]
pub struct Bend {
    pub a: usize,
    pub b: usize,
    /// Voronoi length [m].
    pub l: f64,
    /// (G J, E I_y, E I_z) [N·m²].
    pub stiff: Vector3<f64>,
    /// Rest value of log(R_aᵀ R_b).
    pub psi0: Vector3<f64>,
    /// Trapezoidal twist stiffness [N·m⁴] (see [`SegmentData::trapezoidal`]).
    pub trapezoidal: f64,
}

/// Rigid connection of a child rod's end node to a point fixed in a parent segment's frame.
#[derive(Debug, Clone)]
pub struct Joint {
    pub parent_seg: usize,
    pub parent_node: usize,
    pub child_node: usize,
    /// Offset of the child node from the parent node in the parent segment's body frame [m].
    pub offset: Vector3<f64>,
    /// Penalty stiffness [N/m].
    pub k: f64,
}

/// A rod's end: (node, segment).
pub type RodEnd = (usize, usize);

/// A rod network ready to simulate.
#[derive(Debug, Clone)]
pub struct RodBody {
    /// Reference node positions [m].
    pub nodes: Vec<Vector3<f64>>,
    pub segs: Vec<SegmentData>,
    pub bends: Vec<Bend>,
    pub joints: Vec<Joint>,
    /// Segment pairs far enough apart along the body to count as non-adjacent for self-contact
    /// (the gap between their pieces of film is the clearance, [`crate::rod::RodState::min_clearance`]).
    pub contact_pairs: Vec<(usize, usize)>,
    /// Rod ends at x = 0 and at x = L, for clamping.
    pub ends: (Vec<RodEnd>, Vec<RodEnd>),
    /// Film thickness h [m].
    pub thickness: f64,
    /// Body length L [m].
    pub length: f64,
    /// The longest element the discretization may have [m]: the drag length over
    /// `segments_per_drag_length` (∞ without that rule); the carried mesh of the film
    /// hydrodynamics keeps its elements as short along the film.
    pub resolution: f64,
}

struct Builder<'a> {
    design: &'a Design,
    settings: &'a RodSettings,
    body: RodBody,
}

impl Builder<'_> {
    /// Width of the film at x/L = s for a single-part outline.
    fn width_at(&self, s: f64) -> f64 {
        let w = self.design.width();
        match self.design.geometry.outline {
            Outline::Ellipse => {
                let u = 2.0 * s - 1.0;
                w * (1.0 - u * u).max(0.0).sqrt()
            }
            _ => w,
        }
    }

    /// Adds a straight chain of `n` segments from x/L = s0 to s1 at lateral offset y; returns
    /// (first node, first segment, last node, last segment).
    fn chain(
        &mut self,
        s0: f64,
        s1: f64,
        y: f64,
        n: usize,
        width: Option<f64>,
        part: Part,
    ) -> (usize, usize, usize, usize) {
        let d = self.design;
        let stiffness = d.stiffness_of(part);
        let (len, h, e, g) = (
            d.length(),
            d.thickness(),
            d.youngs_modulus() * stiffness,
            d.shear_modulus() * stiffness,
        );
        let mr = d.remanent_magnetization();
        let first_node = self.body.nodes.len();
        let first_seg = self.body.segs.len();
        for i in 0..=n {
            let s = s0 + (s1 - s0) * i as f64 / n as f64;
            self.body.nodes.push(Vector3::new(s * len, y, 0.0));
        }
        for i in 0..n {
            let (sa, sb) = (
                s0 + (s1 - s0) * i as f64 / n as f64,
                s0 + (s1 - s0) * (i + 1) as f64 / n as f64,
            );
            let w = width.unwrap_or_else(|| self.width_at(0.5 * (sa + sb)));
            let l0 = (sb - sa) * len;
            const SAMPLES: usize = 32;
            let mean_m = (0..SAMPLES)
                .map(|k| {
                    d.magnetization
                        .at(sa + (sb - sa) * (k as f64 + 0.5) / SAMPLES as f64, part, mr)
                })
                .sum::<Vector3<f64>>()
                / SAMPLES as f64;
            let area = w * h;
            let ea = e * area;
            let plate = self.settings.plate_radius_over_l.map_or(1.0, |r| {
                plate_factor(d.material.poisson_ratio, w, h, r * len)
            });
            self.body.segs.push(SegmentData {
                a: first_node + i,
                b: first_node + i + 1,
                l0,
                width: w,
                moment: mean_m * area * l0,
                stretch: Vector3::new(
                    ea,
                    self.settings.shear_penalty * ea,
                    self.settings.shear_penalty * ea,
                ),
                bend: Vector3::new(
                    g * w * h.powi(3) / 3.0,
                    plate * e * w * h.powi(3) / 12.0,
                    e * h * w.powi(3) / 12.0,
                ),
                trapezoidal: if self.settings.trapezoidal_twist {
                    e * h * w.powi(5) / 360.0
                } else {
                    0.0
                },
                drag: DragCoefficients::ribbon(&self.settings.drag, len, w, h, d.viscosity()),
                part,
                s_range: (sa, sb),
            });
        }
        for i in 1..n {
            self.bend(first_seg + i - 1, first_seg + i);
        }
        (first_node, first_seg, first_node + n, first_seg + n - 1)
    }

    fn bend(&mut self, a: usize, b: usize) {
        let (sa, sb) = (&self.body.segs[a], &self.body.segs[b]);
        // The softer of the two carries the joint or node (a flap in a base, a narrow end).
        let stiff = sa.bend.zip_map(&sb.bend, f64::min);
        self.body.bends.push(Bend {
            a,
            b,
            l: 0.5 * (sa.l0 + sb.l0),
            stiff,
            psi0: Vector3::zeros(),
            trapezoidal: sa.trapezoidal.min(sb.trapezoidal),
        });
    }

    fn finger(&mut self, f: &FingerSpec, n_total: usize) {
        let w = self.design.width();
        let sj = 1.0 - f.base_length;
        let n_base = ((n_total as f64 * f.base_length).round() as usize).max(2);
        let n_flap = ((n_total as f64 * sj).round() as usize).max(2);
        let (base0, base_seg0, base_end, base_seg_end) =
            self.chain(sj, 1.0, 0.0, n_base, Some(w), Part::Base);
        let mut starts = Vec::new();
        for (k, off) in f.flap_offsets().iter().enumerate() {
            let part = if k == 1 {
                Part::CentralFlap
            } else {
                Part::OuterFlaps
            };
            let (n0, s0, n1, s1) =
                self.chain(0.0, sj, off * w, n_flap, Some(f.flap_width() * w), part);
            let seg = &self.body.segs[s1];
            let k_pen = seg.stretch.x / seg.l0;
            self.body.joints.push(Joint {
                parent_seg: base_seg0,
                parent_node: base0,
                child_node: n1,
                offset: Vector3::new(0.0, off * w, 0.0),
                k: k_pen,
            });
            self.bend(s1, base_seg0);
            starts.push((n0, s0));
        }
        self.body.ends = (starts, vec![(base_end, base_seg_end)]);
    }

    /// Arc-length distances between segment midpoints along the network (Floyd–Warshall). A
    /// joint counts as the half-lengths of the two segments it connects: its offset lies within
    /// the parent's width, so a flap's root touches the base's mid-surface.
    fn contact_pairs(&mut self) {
        let segs = &self.body.segs;
        let n = segs.len();
        let mut d = vec![f64::INFINITY; n * n];
        for i in 0..n {
            d[i * n + i] = 0.0;
        }
        for bd in &self.body.bends {
            let len = 0.5 * (segs[bd.a].l0 + segs[bd.b].l0);
            for (a, b) in [(bd.a, bd.b), (bd.b, bd.a)] {
                d[a * n + b] = d[a * n + b].min(len);
            }
        }
        for k in 0..n {
            for i in 0..n {
                for j in 0..n {
                    let via = d[i * n + k] + d[k * n + j];
                    if via < d[i * n + j] {
                        d[i * n + j] = via;
                    }
                }
            }
        }
        let h = self.body.thickness;
        self.body.contact_pairs = (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .filter(|&(i, j)| d[i * n + j] > segs[i].l0 + segs[j].l0 + 2.0 * h)
            .collect();
    }
}

impl RodBody {
    /// Discretizes a validated design.
    pub fn new(design: &Design, settings: &RodSettings) -> Self {
        let mut b = Builder {
            design,
            settings,
            body: RodBody {
                nodes: Vec::new(),
                segs: Vec::new(),
                bends: Vec::new(),
                joints: Vec::new(),
                contact_pairs: Vec::new(),
                ends: (Vec::new(), Vec::new()),
                thickness: design.thickness(),
                length: design.length(),
                resolution: settings
                    .segments_per_drag_length
                    .map_or(f64::INFINITY, |k| drag_length(&settings.drag, design) / k),
            },
        };
        let n = settings
            .segments_per_length
            .max((design.length() / b.body.resolution).ceil() as usize);
        match (design.geometry.outline, design.geometry.finger) {
            (Outline::Finger, Some(f)) => b.finger(&f, n),
            _ => {
                let (n0, s0, n1, s1) = b.chain(0.0, 1.0, 0.0, n, None, Part::Base);
                b.body.ends = (vec![(n0, s0)], vec![(n1, s1)]);
            }
        }
        b.contact_pairs();
        b.body
    }
}
