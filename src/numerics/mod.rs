//! Thin numerical helpers: rotations, banded, dense and sparse solves, quadrature rules,
//! parallelism. No physics.
pub mod banded;
pub mod dense;
pub mod local;
pub mod parallel;
pub mod quadrature;
pub mod so3;
pub mod sparse;
