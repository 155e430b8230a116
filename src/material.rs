//! The Phong material of the scene format (seed §3.4), and its inputs
//! evaluated at a point of a surface.
//!
//! The renderer reads a material only through [`Material::at`], which turns
//! every input (a colour, a weight) into its value at the hit: a pattern or
//! texture can stand wherever a constant stands by changing how `at` finds
//! that input, with nothing that shades knowing.

use crate::math::{DVec3, Rgb};

/// How a surface reflects light. The defaults are those of the scene format.
///
/// ```
/// use strahl::Material;
/// let m = Material::default();
/// assert_eq!((m.ambient.x, m.diffuse.x, m.specular.x, m.shininess), (0.1, 0.9, 0.9, 200.0));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The base colour; it tints the ambient and diffuse terms.
    pub color: Rgb,
    /// `I_ambient`, per channel.
    pub ambient: Rgb,
    /// `I_diffuse`, per channel.
    pub diffuse: Rgb,
    /// `I_specular`, per channel (not tinted by `color`).
    pub specular: Rgb,
    /// `I_specular_power`: the larger, the smaller and sharper the highlight.
    pub shininess: f64,
    /// Weight of the mirror reflection, 0..1.
    pub reflective: f64,
    /// Weight of the refracted ray, 0..1; also the share of light a shadow ray passes.
    pub transparency: f64,
    /// Index of refraction of the material's inside.
    pub ior: f64,
    /// Whether the reflected and refracted terms are weighted by the Fresnel reflectance.
    pub fresnel: bool,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            color: Rgb::ONE,
            ambient: Rgb::splat(0.1),
            diffuse: Rgb::splat(0.9),
            specular: Rgb::splat(0.9),
            shininess: 200.0,
            reflective: 0.0,
            transparency: 0.0,
            ior: 1.0,
            fresnel: false,
        }
    }
}

impl Material {
    /// Whether shadow rays pass this material anywhere (filtered by
    /// `transparency * color`).
    #[must_use]
    #[inline]
    pub fn is_transparent(&self) -> bool {
        self.transparency > 0.0
    }

    /// The share of a light that passes through one object of this material,
    /// where a shadow ray knows no point of it.
    #[must_use]
    #[inline]
    pub fn shadow_filter(&self) -> Rgb {
        self.transparency * self.color
    }

    /// Every input of the material, evaluated at a point of a surface (its
    /// inputs are constants so far, the same at every point).
    #[must_use]
    #[inline]
    pub fn at(&self, _at: &ShadingPoint) -> Shading {
        Shading {
            color: self.color,
            ambient: self.ambient,
            diffuse: self.diffuse,
            specular: self.specular,
            shininess: self.shininess,
            reflective: self.reflective,
            transparency: self.transparency,
            ior: self.ior,
            fresnel: self.fresnel,
        }
    }
}

/// Where a material is evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadingPoint {
    /// The hit point, in world space.
    pub point: DVec3,
}

/// A material's inputs at one point of a surface: what shading reads. Each
/// field is the value there of the [`Material`] field of the same name; the
/// two types part when an input can be a pattern or texture instead of a
/// constant.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(missing_docs)] // The fields are `Material`'s, documented there.
pub struct Shading {
    pub color: Rgb,
    pub ambient: Rgb,
    pub diffuse: Rgb,
    pub specular: Rgb,
    pub shininess: f64,
    pub reflective: f64,
    pub transparency: f64,
    pub ior: f64,
    pub fresnel: bool,
}

impl Shading {
    /// `x^shininess` for the specular term: by repeated squaring when the
    /// exponent is a whole number (the usual case, and cheaper than the
    /// general power), by the general power otherwise.
    #[must_use]
    #[inline]
    pub fn specular_power(&self, x: f64) -> f64 {
        let n = self.shininess;
        if n.fract() == 0.0 && n <= f64::from(i32::MAX) {
            x.powi(n as i32)
        } else {
            x.powf(n)
        }
    }
}

/// The index of a material in the scene's material table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MaterialId(pub u32);

impl MaterialId {
    /// The default material, always first in the table.
    pub const DEFAULT: MaterialId = MaterialId(0);
}
