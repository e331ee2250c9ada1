//! Surface materials of the classic lighting model.

use glam::Vec3;

/// The coefficients of the classic lighting equation.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// The name the scene file gives it.
    pub name: String,
    /// ka: reflectance of the ambient light La.
    pub ambient: Vec3,
    /// kd: diffuse reflectance.
    pub diffuse: Vec3,
    /// ks: specular reflectance.
    pub specular: Vec3,
    /// p: the specular exponent (glossiness).
    pub shininess: f32,
}

impl Default for Material {
    /// A warm clay with a soft highlight.
    fn default() -> Self {
        Material {
            name: "default".into(),
            ambient: Vec3::new(0.8, 0.55, 0.4),
            diffuse: Vec3::new(0.8, 0.55, 0.4),
            specular: Vec3::splat(0.35),
            shininess: 48.0,
        }
    }
}

impl Material {
    /// The reason this material cannot be rendered, if any.
    pub fn check(&self) -> Result<(), String> {
        let colours = [self.ambient, self.diffuse, self.specular];
        if colours
            .iter()
            .any(|c| !c.is_finite() || c.min_element() < 0.0)
        {
            return Err(format!(
                "material `{}`: colours must be finite and not negative",
                self.name
            ));
        }
        if !(self.shininess.is_finite() && self.shininess >= 0.0) {
            return Err(format!(
                "material `{}`: shininess must be a finite number >= 0, not {}",
                self.name, self.shininess
            ));
        }
        Ok(())
    }
}
