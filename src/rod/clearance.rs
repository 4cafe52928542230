//! Distances between the rod's pieces, for its self-contact check: centreline segments and the
//! segments' mid-surfaces (parallelograms).
use nalgebra::Vector3;

/// Closest distance between segments [p0, p1] and [q0, q1] (Ericson 2005, §5.1.9).
pub fn segment_distance(
    p0: &Vector3<f64>,
    p1: &Vector3<f64>,
    q0: &Vector3<f64>,
    q1: &Vector3<f64>,
) -> f64 {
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
    ((p0 + d1 * s) - (q0 + d2 * t)).norm()
}

/// Closest distance between two parallelograms in space, each given by its corners in order
/// (p[0], p[1], p[2] = p[1] + p[3] − p[0], p[3]). For convex flat pieces the closest points lie
/// on two edges or at a corner over the other's face, unless an edge crosses the other's face
/// (distance 0).
pub fn parallelogram_distance(p: &[Vector3<f64>; 4], q: &[Vector3<f64>; 4]) -> f64 {
    let mut best = f64::INFINITY;
    for k in 0..4 {
        for m in 0..4 {
            best = best.min(segment_distance(
                &p[k],
                &p[(k + 1) % 4],
                &q[m],
                &q[(m + 1) % 4],
            ));
        }
    }
    for (a, b) in [(p, q), (q, p)] {
        for k in 0..4 {
            best = best.min(over_face(&a[k], b));
            if crosses_face(&a[k], &a[(k + 1) % 4], b) {
                return 0.0;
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

/// Distance from `p` to face `f` if its foot lies inside the face (∞ otherwise).
fn over_face(p: &Vector3<f64>, f: &[Vector3<f64>; 4]) -> f64 {
    match face_coordinates(p, f) {
        Some((s, t, n)) if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) => {
            (p - f[0]).dot(&n).abs()
        }
        _ => f64::INFINITY,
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
    /// face), and one tilted with a corner over the face.
    #[test]
    fn parallelogram_distance_cases() {
        let v = |x: f64, y: f64, z: f64| Vector3::new(x, y, z);
        let square =
            |o: Vector3<f64>, e1: Vector3<f64>, e2: Vector3<f64>| [o, o + e1, o + e1 + e2, o + e2];
        let base = square(v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.));
        let above = square(v(0., 0., 0.3), v(1., 0., 0.), v(0., 1., 0.));
        assert!((parallelogram_distance(&base, &above) - 0.3).abs() < 1e-15);
        let beside = square(v(1.2, 0., 0.), v(1., 0., 0.), v(0., 1., 0.));
        assert!((parallelogram_distance(&base, &beside) - 0.2).abs() < 1e-15);
        let through = square(v(0.5, 0.25, -0.5), v(0., 0.5, 0.), v(0., 0., 1.));
        assert_eq!(parallelogram_distance(&base, &through), 0.0);
        let edge_on = square(v(0.5, 0.2, 0.4), v(0., 0.6, 0.), v(0., 0., 1.));
        assert!((parallelogram_distance(&base, &edge_on) - 0.4).abs() < 1e-15);
        // A corner over the face, not above any edge: a tilted square whose lowest corner sits
        // 0.25 above the base's centre.
        let tilted = square(v(0.5, 0.5, 0.25), v(0.3, 0.0, 0.5), v(0.0, 0.3, 0.5));
        assert!((parallelogram_distance(&base, &tilted) - 0.25).abs() < 1e-15);
        // The separating-axis gap: exact for the coplanar pair along x, 0 where the extents
        // overlap, and never above the distance.
        assert!((axis_gap(&base, &beside, &v(2., 0., 0.)) - 0.2).abs() < 1e-15);
        assert_eq!(axis_gap(&base, &above, &v(1., 0., 0.)), 0.0);
        for q in [&above, &beside, &through, &edge_on, &tilted] {
            for axis in [v(1., 0., 0.), v(0., 1., 0.), v(0., 0., 1.), v(1., 2., -0.5)] {
                assert!(axis_gap(&base, q, &axis) <= parallelogram_distance(&base, q) + 1e-15);
            }
        }
    }
}
