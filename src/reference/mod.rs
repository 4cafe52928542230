//! Analytic and semi-analytic reference solutions used to verify the models.
pub mod elastica;
pub mod ellipsoid;
pub mod oar;
