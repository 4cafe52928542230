//! Analytic and semi-analytic reference solutions used to verify the models.
pub mod elastica;
pub mod ellipsoid;
pub mod oar;
/// Step-out bound of a swimmer spun by a field rotating about its axis (torque balance).
pub mod step_out;
/// Whirling threshold of a twirling ribbon spun at one end (linear stability).
pub mod whirling;
