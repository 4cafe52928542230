//! Studies built on swimming runs, on either model: stability against tilt ([`stability`]),
//! on-the-fly reversal ([`reverse`]), the flow a swimmer makes ([`flow`]), and surrogate-versus-full
//! verification ([`verify`]).
pub mod flow;
pub mod reverse;
pub mod stability;
pub mod verify;
