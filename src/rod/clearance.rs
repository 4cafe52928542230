//! Distances between the rod's pieces, for its self-contact check: centreline segments, and
//! the gap between the segments' pieces of film (mid-surface parallelograms of a thickness).
use nalgebra::Vector3;

/// Closest distance between segments [p0, p1] and [q0, q1] (Ericson 2005, §5.1.9).
pub fn segment_distance(
    p0: &Vector3<f64>,
    p1: &Vector3<f64>,
    q0: &Vector3<f64>,
    q1: &Vector3<f64>,
) -> f64 {
    segment_offset(p0, p1, q0, q1).norm()
}

/// The vector from the closest point of [q0, q1] to the closest point of [p0, p1].
fn segment_offset(
    p0: &Vector3<f64>,
    p1: &Vector3<f64>,
    q0: &Vector3<f64>,
    q1: &Vector3<f64>,
) -> Vector3<f64> {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let c = d1.dot(&r);
    let b = d1.dot(&d2);
    let denom = a * e - b * b;
    let mut s = if denom > 1e-30 {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (p0 + d1 * s) - (q0 + d2 * t)
}

/// Gap between two pieces of a film of thickness `h`, each a parallelogram mid-surface given by
/// its corners in order (p[0], p[1], p[2] = p[1] + p[3] − p[0], p[3]) and its unit normal. For
/// convex flat pieces the closest points lie on two edges or at a corner over the other's face,
/// unless an edge crosses the other's face. At every candidate pair of closest points (edge to
/// edge, corner over face) at distance d along the unit vector d̂ between them, it takes the
/// mid-surfaces' distance less the half-thickness each piece has along d̂,
/// d − (h/2)(|n_p·d̂| + |n_q·d̂|), and the least of these. Faces facing each other touch at
/// d = h, edges side by side in one plane only at d = 0 (a cut between two flaps is open until
/// its edges meet), an edge against a face at d = h/2. −h where the mid-surfaces meet or an
/// edge crosses the other's face. Exact for flat pieces whose closest points lie within the
/// faces or on edges at right angles to the offset; otherwise it lies between the thick
/// pieces' distance and that less h/2. With h = 0 it is the mid-surfaces' distance.
pub fn thick_gap(
    p: &[Vector3<f64>; 4],
    np: &Vector3<f64>,
    q: &[Vector3<f64>; 4],
    nq: &Vector3<f64>,
    h: f64,
) -> f64 {
    let gap = |v: Vector3<f64>| {
        let d = v.norm();
        if d == 0.0 {
            return -h;
        }
        d - 0.5 * h * (np.dot(&v).abs() + nq.dot(&v).abs()) / d
    };
    let mut best = f64::INFINITY;
    for k in 0..4 {
        for m in 0..4 {
            best = best.min(gap(segment_offset(
                &p[k],
                &p[(k + 1) % 4],
                &q[m],
                &q[(m + 1) % 4],
            )));
        }
    }
    for (a, b) in [(p, q), (q, p)] {
        for k in 0..4 {
            if let Some(v) = offset_over_face(&a[k], b) {
                best = best.min(gap(v));
            }
            if crosses_face(&a[k], &a[(k + 1) % 4], b) {
                return -h;
            }
        }
    }
    best
}

/// Gap between the extents of two pieces along `axis` (any nonzero direction; 0 if they
/// overlap): a lower bound on their distance.
pub fn axis_gap(p: &[Vector3<f64>; 4], q: &[Vector3<f64>; 4], axis: &Vector3<f64>) -> f64 {
    let u = axis.normalize();
    let extent = |c: &[Vector3<f64>; 4]| {
        c.iter()
            .map(|v| v.dot(&u))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            })
    };
    let ((p0, p1), (q0, q1)) = (extent(p), extent(q));
    (q0 - p1).max(p0 - q1).max(0.0)
}

/// (s, t) with p − f[0] = s (f[1] − f[0]) + t (f[3] − f[0]) + k n, and the unit normal n; `None`
/// for a degenerate face.
fn face_coordinates(p: &Vector3<f64>, f: &[Vector3<f64>; 4]) -> Option<(f64, f64, Vector3<f64>)> {
    let (e1, e2, d) = (f[1] - f[0], f[3] - f[0], p - f[0]);
    let n = e1.cross(&e2);
    let (g11, g12, g22) = (e1.norm_squared(), e1.dot(&e2), e2.norm_squared());
    let det = g11 * g22 - g12 * g12;
    if det <= 1e-24 * g11 * g22 {
        return None;
    }
    let (r1, r2) = (e1.dot(&d), e2.dot(&d));
    Some((
        (g22 * r1 - g12 * r2) / det,
        (g11 * r2 - g12 * r1) / det,
        n.normalize(),
    ))
}

/// The vector from its foot on face `f` to `p`, if the foot lies inside the face.
fn offset_over_face(p: &Vector3<f64>, f: &[Vector3<f64>; 4]) -> Option<Vector3<f64>> {
    match face_coordinates(p, f) {
        Some((s, t, n)) if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) => {
            Some(n * (p - f[0]).dot(&n))
        }
        _ => None,
    }
}

/// True if the segment [a, b] passes through face `f`.
fn crosses_face(a: &Vector3<f64>, b: &Vector3<f64>, f: &[Vector3<f64>; 4]) -> bool {
    let n = (f[1] - f[0]).cross(&(f[3] - f[0]));
    let (da, db) = ((a - f[0]).dot(&n), (b - f[0]).dot(&n));
    if da * db >= 0.0 {
        return false;
    }
    let c = a + (b - a) * (da / (da - db));
    matches!(face_coordinates(&c, f), Some((s, t, _)) if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_cases() {
        let v = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
        // Crossing skew lines 1 apart.
        assert!(
            (segment_distance(
                &v(-1., 0., 0.),
                &v(1., 0., 0.),
                &v(0., -1., 1.),
                &v(0., 1., 1.)
            ) - 1.0)
                .abs()
                < 1e-15
        );
        // Parallel, offset beyond the end: distance between end points.
        assert!(
            (segment_distance(
                &v(0., 0., 0.),
                &v(1., 0., 0.),
                &v(2., 1., 0.),
                &v(3., 1., 0.)
            ) - 2f64.sqrt())
            .abs()
                < 1e-15
        );
    }

    /// Unit squares: parallel and 0.3 apart, side by side in one plane with a gap of 0.2, one
    /// crossing the other (0), one turned edge-on above the other's middle (corners over the
    /// face), and one tilted with a corner over the face: their mid-surfaces' distances (h = 0),
    /// and the thick gaps at h = 0.1: less h facing, less nothing side by side, less h/2 edge
    /// against face.
    #[test]
    fn thick_gap_cases() {
        let v = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
        let square =
            |o: Vector3<f64>, e1: Vector3<f64>, e2: Vector3<f64>| [o, o + e1, o + e1 + e2, o + e2];
        let normal = |q: &[Vector3<f64>; 4]| (q[1] - q[0]).cross(&(q[3] - q[0])).normalize();
        let gap = |p: &[Vector3<f64>; 4], q: &[Vector3<f64>; 4], h: f64| {
            thick_gap(p, &normal(p), q, &normal(q), h)
        };
        let base = square(v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.));
        let above = square(v(0., 0., 0.3), v(1., 0., 0.), v(0., 1., 0.));
        let beside = square(v(1.2, 0., 0.), v(1., 0., 0.), v(0., 1., 0.));
        let through = square(v(0.5, 0.25, -0.5), v(0., 0.5, 0.), v(0., 0., 1.));
        let edge_on = square(v(0.5, 0.2, 0.4), v(0., 0.6, 0.), v(0., 0., 1.));
        // A corner over the face, not above any edge: a tilted square whose lowest corner sits
        // 0.25 above the base's centre.
        let tilted = square(v(0.5, 0.5, 0.25), v(0.3, 0.0, 0.5), v(0.0, 0.3, 0.5));
        for (q, d, thick) in [
            (&above, 0.3, 0.2),
            (&beside, 0.2, 0.2),
            (&through, 0.0, -0.1),
            (&edge_on, 0.4, 0.35),
        ] {
            assert!((gap(&base, q, 0.0) - d).abs() < 1e-15, "{q:?}");
            assert!((gap(&base, q, 0.1) - thick).abs() < 1e-15, "{q:?}");
            assert!((gap(q, &base, 0.1) - thick).abs() < 1e-15, "{q:?}");
        }
        assert!((gap(&base, &tilted, 0.0) - 0.25).abs() < 1e-15);
        // The separating-axis gap: exact for the coplanar pair along x, 0 where the extents
        // overlap, and never above the distance.
        assert!((axis_gap(&base, &beside, &v(2., 0., 0.)) - 0.2).abs() < 1e-15);
        assert_eq!(axis_gap(&base, &above, &v(1., 0., 0.)), 0.0);
        for q in [&above, &beside, &through, &edge_on, &tilted] {
            for axis in [v(1., 0., 0.), v(0., 1., 0.), v(0., 0., 1.), v(1., 2., -0.5)] {
                assert!(axis_gap(&base, q, &axis) <= gap(&base, q, 0.0) + 1e-15);
            }
        }
    }
}
