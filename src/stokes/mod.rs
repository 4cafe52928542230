//! Stokes flow in an unbounded fluid by the method of regularized Stokeslets.
//!
//! Source: R. Cortez, L. Fauci and A. Medovikov, "The method of regularized Stokeslets in three
//! dimensions: analysis, validation, and application to helical swimming", Phys. Fluids 17,
//! 031504 (2005), with the blob φ_ε(r) = 15ε⁴ / (8π (r² + ε²)^{7/2}).
//!
//! Forces are point forces on the body's surface (or mid-surface) points; the blob width ε is a
//! numerical parameter that must follow the point spacing h, ε = c·h with c fixed, so that the
//! error falls as the mesh is refined. ε = h/2, with h the mean nearest-neighbour distance, is
//! the recommended rule (see [`stokeslet`] for the accuracy it gives).
pub mod film;
pub mod flow;
pub mod hmatrix;
pub mod stokeslet;
pub mod wall;

pub use flow::PointForces;
pub use stokeslet::Stokeslets;

/// Why a regularized-Stokeslet solve could not give an answer.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StokesError {
    /// A physical or numerical parameter is not positive and finite.
    #[error("{name} must be positive and finite, got {value}")]
    InvalidParameter { name: &'static str, value: f64 },
    /// A point has a non-finite coordinate.
    #[error("point {index} is not finite")]
    NonFinitePoint { index: usize },
    /// The reference centre has a non-finite coordinate.
    #[error("reference centre is not finite")]
    NonFiniteCenter,
    /// There are no points to carry forces.
    #[error("no force points given")]
    NoPoints,
    /// The mobility matrix is numerically singular (e.g. coincident points).
    #[error("singular mobility matrix: pivot {index} is {pivot:e} (largest {largest:e})")]
    Singular {
        index: usize,
        pivot: f64,
        largest: f64,
    },
    /// The solve produced non-finite forces.
    #[error("non-finite forces from the mobility solve")]
    NonFiniteSolution,
}
