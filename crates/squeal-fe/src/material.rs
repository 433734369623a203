//! Isotropic linear elastic material.

use serde::{Deserialize, Serialize};

/// Isotropic linear elasticity: Young's modulus E \[Pa\], Poisson's ratio ν, density ρ [kg/m³].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub young: f64,
    pub poisson: f64,
    pub density: f64,
}

impl Material {
    /// The Lamé constants (λ, μ) = (Eν/((1+ν)(1−2ν)), E/(2(1+ν))).
    pub fn lame(&self) -> (f64, f64) {
        let (e, nu) = (self.young, self.poisson);
        (e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), e / (2.0 * (1.0 + nu)))
    }

    /// Why the material is not physical, if it is not.
    pub fn check(&self) -> Result<(), MaterialError> {
        if !(self.young.is_finite() && self.young > 0.0) {
            return Err(MaterialError::Young(self.young));
        }
        if !(self.poisson.is_finite() && self.poisson > -1.0 && self.poisson < 0.5) {
            return Err(MaterialError::Poisson(self.poisson));
        }
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(MaterialError::Density(self.density));
        }
        Ok(())
    }
}

/// A material constant out of its physical range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MaterialError {
    #[error("young = {0} must be a positive number (Pa)")]
    Young(f64),
    #[error("poisson = {0} must lie in (-1, 0.5)")]
    Poisson(f64),
    #[error("density = {0} must be a positive number (kg/m^3)")]
    Density(f64),
}
