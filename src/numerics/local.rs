//! Element-local energy, gradient and Hessian blocks, shared by the rod and shell kernels.
use nalgebra::{Matrix3, Vector3};

/// Energy, gradient and Hessian of one term over `N` blocks of three unknowns.
pub struct Local<const N: usize> {
    pub energy: f64,
    pub grad: [Vector3<f64>; N],
    pub hess: [[Matrix3<f64>; N]; N],
}

impl<const N: usize> Local<N> {
    /// All zeros.
    pub fn zero() -> Self {
        Local {
            energy: 0.0,
            grad: [Vector3::zeros(); N],
            hess: [[Matrix3::zeros(); N]; N],
        }
    }

    /// Adds another term over the same nodes.
    pub fn add(&mut self, other: &Local<N>) {
        self.energy += other.energy;
        for a in 0..N {
            self.grad[a] += other.grad[a];
            for b in 0..N {
                self.hess[a][b] += other.hess[a][b];
            }
        }
    }
}
