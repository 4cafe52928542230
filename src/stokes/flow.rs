//! The flow of point forces in a regularized-Stokeslet fluid, as the [`FlowField`] a simulator
//! reports: what the full model's film makes at one instant, evaluable anywhere.
use crate::sim::FlowField;
use crate::stokes::Stokeslets;
use nalgebra::Vector3;

/// Point forces on the fluid at `points`, in `fluid`.
#[derive(Debug, Clone)]
pub struct PointForces {
    pub fluid: Stokeslets,
    /// Force points [m].
    pub points: Vec<Vector3<f64>>,
    /// Force each point exerts on the fluid [N].
    pub forces: Vec<Vector3<f64>>,
}

impl FlowField for PointForces {
    fn velocity(&self, at: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        self.fluid.velocity(at, &self.points, &self.forces)
    }

    fn flux_through_square(&self, center: &Vector3<f64>, axis: usize, half: f64, n: usize) -> f64 {
        self.fluid
            .flux_through_square(&self.points, &self.forces, center, axis, half, n)
    }
}
