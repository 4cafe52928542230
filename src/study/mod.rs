//! Studies built on swimming runs, on either model: stability against tilt ([`stability`]),
//! on-the-fly reversal ([`reverse`]), and the flow a swimmer makes ([`flow`]).
pub mod flow;
pub mod reverse;
pub mod stability;
