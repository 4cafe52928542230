//! # Full-order solid: thin shell of constant-strain triangles with hard-magnetic loading
//!
//! Membrane: St Venant–Kirchhoff constant-strain triangles in plane stress; bending: discrete
//! shells (hinge energy on interior edges); magnetic load −V (F M̃)·B per triangle (element.rs).
//! Meshing of the design outlines (mesh.rs), sparse assembly (assembly.rs) and damped-Newton
//! statics (statics.rs). A pure solid: the full model ([`crate::fsi`]) couples it to Stokes flow
//! and is the [`crate::sim::Simulator`]; this module imports neither the coupling nor the flow,
//! rod/ or optimize/.
pub mod assembly;
pub mod element;
pub mod mesh;
pub mod statics;
