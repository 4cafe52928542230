//! A no-slip plane wall z = z_w below the fluid: Blake's image system (J. R. Blake, "A note on
//! the image system for a stokeslet in a no-slip boundary", Proc. Camb. Phil. Soc. 70, 303,
//! 1971), regularized.
//!
//! For a force f at y, height h = y_z − z_w above the wall, image point y* = y − 2h e_z and
//! R = x − y*, Blake's velocity is 8πμ u = [S(r) − S(R) + 2h D ∂_R(h R/R³ − e_z/R − R R_z/R³)] f
//! with S the Stokeslet and D = diag(1, 1, −1) acting on the force. We regularize it by the same
//! rule as the direct Stokeslet: S(R) becomes the Cortez blob Stokeslet and every 1/Rⁿ in the
//! doublet terms becomes 1/(R² + ε²)^{n/2}. On the wall r and R have equal length, so the
//! velocity vanishes there exactly for every ε, and ε → 0 recovers Blake. (Ainley et al., J.
//! Comput. Phys. 227, 4600, 2008, regularize the image terms with their own blobs; both agree
//! to O(ε²/h²) away from the wall.)
use nalgebra::{Matrix3, Vector3};

/// The image part of 8πμ G(x, y) for a wall at z = `wall_z`, blob width ε² = `eps2`: what the
/// wall adds to the free-space regularized Stokeslet block.
pub fn image_block(x: &Vector3<f64>, y: &Vector3<f64>, wall_z: f64, eps2: f64) -> Matrix3<f64> {
    let h = y.z - wall_z;
    let image = Vector3::new(y.x, y.y, wall_z - h);
    let r = x - image;
    let d2 = r.norm_squared() + eps2;

    let d = d2.sqrt();
    let (i3, i5) = (1.0 / (d2 * d), 1.0 / (d2 * d2 * d));
    let rz = r.z;
    let mut g = Matrix3::zeros();
    for j in 0..3 {
        for k in 0..3 {
            let djk = if j == k { 1.0 } else { 0.0 };
            let (dj3, dk3) = (
                if j == 2 { 1.0 } else { 0.0 },
                if k == 2 { 1.0 } else { 0.0 },
            );
            // Image Stokeslet, with the blob as in the direct term.
            let stokeslet = djk * (r.norm_squared() + 2.0 * eps2) * i3 + r[j] * r[k] * i3;
            // ∂_k of h R_j/R³ − δ_j3/R − R_j R_z/R³.
            let doublet = h * (djk * i3 - 3.0 * r[j] * r[k] * i5) + dj3 * r[k] * i3
                - (djk * rz + r[j] * dk3) * i3
                + 3.0 * r[j] * rz * r[k] * i5;
            let sign = if k == 2 { -1.0 } else { 1.0 };
            g[(j, k)] = -stokeslet + 2.0 * h * sign * doublet;
        }
    }
    g
}

#[cfg(test)]
mod tests {
    use crate::stokes::Stokeslets;
    use nalgebra::{Matrix3, Vector3};

    fn walled(eps: f64) -> Stokeslets {
        Stokeslets {
            wall_z: Some(-0.4),
            ..Stokeslets::free(eps, 1.3)
        }
    }

    fn sources() -> [Vector3<f64>; 3] {
        [
            Vector3::new(0.1, 0.2, 0.3),
            Vector3::new(-0.5, 0.1, -0.35),
            Vector3::new(0.7, -0.9, 1.5),
        ]
    }

    /// No slip on the wall, for every blob width and force direction, to round-off.
    #[test]
    fn velocity_vanishes_on_the_wall() {
        for eps in [0.0f64, 0.02, 0.2] {
            for y in sources() {
                let free =
                    Stokeslets::free(eps.max(1e-300), 1.3).block(&Vector3::new(0.3, 0.0, -0.4), &y);
                for x in [Vector3::new(0.3, 0.0, -0.4), Vector3::new(-2.0, 1.5, -0.4)] {
                    let g = walled(eps).block(&x, &y);
                    assert!(g.amax() < 1e-12 * free.amax(), "eps {eps}, y {y}: {g}");
                }
            }
        }
    }

    /// Reciprocity: G(x, y) = G(y, x)ᵀ, so the mobility matrix with a wall stays symmetric.
    #[test]
    fn image_system_is_reciprocal() {
        let [x, y, z] = sources();
        for eps in [0.0, 0.05] {
            let s = walled(eps);
            for (a, b) in [(x, y), (x, z), (y, z)] {
                let d: Matrix3<f64> = s.block(&a, &b) - s.block(&b, &a).transpose();
                assert!(d.amax() < 1e-12 * s.block(&a, &b).amax(), "eps {eps}: {d}");
            }
        }
    }

    /// Far above the wall the image's effect decays like the distance.
    #[test]
    fn wall_fades_far_away() {
        let (x, y) = (Vector3::new(0.3, 0.1, 0.2), Vector3::new(0.0, 0.0, 0.0));
        let free = Stokeslets::free(0.01, 1.0).block(&x, &y);
        for (depth, tol) in [(1e2, 2e-2), (1e4, 2e-4)] {
            let s = Stokeslets {
                wall_z: Some(-depth),
                ..Stokeslets::free(0.01, 1.0)
            };
            let rel = (s.block(&x, &y) - free).amax() / free.amax();
            assert!(rel < tol, "wall at {depth}: {rel}");
        }
    }
}
