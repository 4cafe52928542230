//! Studies built on swimming runs, on either model: stability against tilt ([`stability`]) and
//! on-the-fly reversal ([`reverse`]).
pub mod reverse;
pub mod stability;
