//! # magswim
//!
//! Design tool for magnetic soft robotic swimmers: films of magnetized elastomer driven through a
//! viscous fluid by a uniform, time-varying field. Two models answer the same questions for the
//! same [`design::Design`]: the fast surrogate ([`rod`]: Kirchhoff rod, resistive-force drag,
//! hard-magnetic body torques) and the full-order model ([`shell`] in Stokes flow through
//! regularized Stokeslets, [`stokes`], coupled in [`fsi`]), both behind [`sim::Simulator`] and
//! built by the factory in [`model`]. A [`setup::Setup`] loads a design and its models once and
//! evaluates points of the parameter vocabulary ([`params`]) in memory, for sweeps ([`sweep`]),
//! studies ([`study`]) and the optimizer ([`optimize`]), which searches designs on either model
//! under contact, steadiness and stability constraints. [`cli`] is a thin layer over the library:
//! no other module imports it.
pub mod cli;
pub mod design;
pub mod error;
pub mod export;
pub mod fsi;
pub mod io;
pub mod model;
pub mod numerics;
pub mod optimize;
pub mod params;
pub mod plot;
pub mod reference;
pub mod rod;
pub mod settings;
pub mod setup;
pub mod shell;
pub mod sim;
pub mod stokes;
pub mod study;
pub mod sweep;
