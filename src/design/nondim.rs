//! The paper's non-dimensional numbers and the overrides that target them.
//!
//! L̄ = √(L W);  Mn = 12 B M L̄ L0 / (E h²);  Fn = 12 μ L̄³ f / (E h³);  blpc = c / (L̄ f).
use super::Design;
use crate::error::{InputError, check_range};

/// Non-dimensional numbers of a design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonDim {
    /// Characteristic length L̄ = √(L W) [m].
    pub l_bar: f64,
    /// Magnetic number Mn.
    pub mn: f64,
    /// Fluid number Fn.
    pub fn_: f64,
    /// Magnetized fraction L0/L.
    pub l0_over_l: f64,
    /// Aspect ratio L/W.
    pub aspect_ratio: f64,
}

impl Design {
    /// Characteristic length L̄ = √(L W) [m].
    pub fn l_bar(&self) -> f64 {
        (self.length() * self.width()).sqrt()
    }

    /// Magnetized length L0 [m].
    pub fn magnetized_length(&self) -> f64 {
        self.magnetization.magnetized_fraction() * self.length()
    }

    /// Magnetization magnitude M used in Mn [A/m].
    pub fn magnetization_magnitude(&self) -> f64 {
        self.magnetization
            .mean_magnitude(self.remanent_magnetization())
    }

    /// Mn, Fn, L0/L, L/W and L̄.
    pub fn nondim(&self) -> NonDim {
        let (e, h, lb) = (self.youngs_modulus(), self.thickness(), self.l_bar());
        let b = self.field.amplitude_mt * 1e-3;
        NonDim {
            l_bar: lb,
            mn: 12.0 * b * self.magnetization_magnitude() * lb * self.magnetized_length()
                / (e * h * h),
            fn_: 12.0 * self.viscosity() * lb.powi(3) * self.frequency() / (e * h.powi(3)),
            l0_over_l: self.magnetization.magnetized_fraction(),
            aspect_ratio: self.length() / self.width(),
        }
    }

    /// Load parameter of the magnetic cantilever, q = M A B L²/(E I) = 12 M B L²/(E h²), for a
    /// field of `field_mt` [mT] (M the magnetization magnitude of Mn).
    pub fn load_parameter(&self, field_mt: f64) -> f64 {
        let (e, h, l) = (self.youngs_modulus(), self.thickness(), self.length());
        12.0 * self.magnetization_magnitude() * field_mt * 1e-3 * l * l / (e * h * h)
    }

    /// Sets the field amplitude so that Mn = `mn`, all else fixed.
    pub fn set_mn(&mut self, mn: f64) -> Result<(), InputError> {
        check_range("--mn", mn, 0.0, 1e6, true)?;
        let per_tesla = {
            let (e, h) = (self.youngs_modulus(), self.thickness());
            12.0 * self.magnetization_magnitude() * self.l_bar() * self.magnetized_length()
                / (e * h * h)
        };
        if per_tesla <= 0.0 {
            if mn == 0.0 {
                self.field.amplitude_mt = 0.0;
                return Ok(());
            }
            return Err(InputError::invalid(
                "--mn",
                "the design has no magnetized material (L0 = 0 or M = 0), so Mn is 0 at any field",
            ));
        }
        self.field.amplitude_mt = mn / per_tesla * 1e3;
        Ok(())
    }

    /// Sets the viscosity so that Fn = `fn_`, all else fixed.
    pub fn set_fn(&mut self, fn_: f64) -> Result<(), InputError> {
        check_range("--fn", fn_, 0.0, 1e9, false)?;
        let (e, h) = (self.youngs_modulus(), self.thickness());
        self.fluid.viscosity_pa_s =
            fn_ * e * h.powi(3) / (12.0 * self.l_bar().powi(3) * self.frequency());
        Ok(())
    }

    /// Sets L/W at fixed film area L·W (so L̄ is unchanged), as the paper varies it.
    pub fn set_aspect_ratio(&mut self, ratio: f64) -> Result<(), InputError> {
        check_range("--aspect-ratio", ratio, 0.0, 1e3, false)?;
        let area = self.geometry.length_mm * self.geometry.width_mm;
        self.geometry.length_mm = (area * ratio).sqrt();
        self.geometry.width_mm = (area / ratio).sqrt();
        Ok(())
    }

    /// Sets the magnetized fraction L0/L keeping the profile's layout.
    pub fn set_l0_over_l(&mut self, fraction: f64) -> Result<(), InputError> {
        self.magnetization.set_magnetized_fraction(fraction)
    }
}
