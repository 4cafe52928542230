//! # Surrogate: Kirchhoff rod + film hydrodynamics or resistive-force theory + hard-magnetic torques
//!
//! A discrete Cosserat rod (nodes and segment frames) with shear and stretch held near zero by
//! stiff penalties, i.e. a near-inextensible Kirchhoff rod with two bending stiffnesses
//! E W h³/12 (out of plane) and E h W³/12 (in plane) and torsion G W h³/3. Drag is local (RFT for a
//! flat ribbon, drag.rs) or the full model's single layer on a coarse mesh the rod carries
//! (film_drag.rs); the magnetic load is −∫ (F M̃)·B dV (energy.rs). Motion is overdamped and
//! free (stepper.rs); statics use pseudo-transient continuation (statics.rs).
pub mod assembly;
pub mod body;
pub mod clearance;
pub mod drag;
pub mod energy;
pub mod film_drag;
pub mod model;
pub mod plate;
pub mod settings;
pub mod state;
pub mod statics;
pub mod stepper;

pub use body::RodBody;
pub use model::RodModel;
pub use settings::{DragSettings, RodHydrodynamics, RodSettings};
pub use state::RodState;
