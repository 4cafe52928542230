//! The step-out bound of a swimmer turned by a field rotating about its long axis x.
//!
//! Rotating synchronously with the field at ω = 2πf, lagging it by δ, the body carries the
//! magnetic couple |m⊥| B sin δ (m⊥ its net moment across the axis), which the viscous couple of
//! its spin about x balances: R_xx ω for the rigid body, R_xx its rotational resistance. So
//! sin δ = f / f* with f* = |m⊥| B / (2π R_xx), and no synchronous rotation exists above f*: the
//! swimmer steps out of the field. In the paper's numbers (Mn ∝ B M L0, Fn ∝ μ f) the bound is
//! a ratio,
//!
//! ```text
//! Mn / Fn ≥ (Mn / Fn)* = 2π R_xx / (μ W² L) · M L0 W h / |m⊥|,
//! ```
//!
//! so for a film magnetized across its whole width over L0 it is 2π R_xx / (μ W² L), which
//! depends on the outline alone, not on the magnetization. A body that deforms spins with a
//! smaller resistance than its straight shape's (its tail twists behind the head), so it can
//! follow a little beyond the rigid bound, not far.
use crate::design::Design;
use crate::rod::body::RodBody;
use crate::rod::settings::RodSettings;
use std::f64::consts::PI;

/// The net magnetic moment across the x axis, |m⊥| = |(m_y, m_z)| [A·m²], of the design's
/// magnetization (summed over the rod network's segments).
pub fn transverse_moment(design: &Design, settings: &RodSettings) -> f64 {
    let m: nalgebra::Vector3<f64> = RodBody::new(design, settings)
        .segs
        .iter()
        .map(|s| s.moment)
        .sum();
    m.y.hypot(m.z)
}

/// The step-out frequency f* = |m⊥| B / (2π R_xx) [Hz] of the design at its field, for the
/// rotational resistance `r_xx` [N·m·s] about x at its viscosity.
pub fn step_out_frequency(design: &Design, settings: &RodSettings, r_xx: f64) -> f64 {
    transverse_moment(design, settings) * design.field.amplitude_mt * 1e-3 / (2.0 * PI * r_xx)
}

/// The ratio (Mn/Fn)* below which the design cannot rotate with the field (at its outline and
/// magnetization layout; `r_xx` at the design's viscosity).
pub fn step_out_ratio(design: &Design, settings: &RodSettings, r_xx: f64) -> f64 {
    let nd = design.nondim();
    nd.mn / nd.fn_ * design.frequency() / step_out_frequency(design, settings, r_xx)
}
