//! The flow the film makes: the forces its nodes exert on the fluid, carried by the regularized
//! Stokeslets of the run, as the [`FlowField`] of the simulator interface.
use crate::sim::FlowField;
use crate::stokes::Stokeslets;
use nalgebra::Vector3;

/// Point forces on the fluid at the film's nodes, in the run's fluid.
#[derive(Debug, Clone)]
pub struct NodeForces {
    pub fluid: Stokeslets,
    /// Node positions [m].
    pub points: Vec<Vector3<f64>>,
    /// Force each node exerts on the fluid [N].
    pub forces: Vec<Vector3<f64>>,
}

impl FlowField for NodeForces {
    fn velocity(&self, at: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        self.fluid.velocity(at, &self.points, &self.forces)
    }

    fn flux_through_square(&self, center: &Vector3<f64>, axis: usize, half: f64, n: usize) -> f64 {
        self.fluid
            .flux_through_square(&self.points, &self.forces, center, axis, half, n)
    }
}
