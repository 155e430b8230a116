//! Light sources. A light hands out samples: for a shading point, one or more
//! (direction, distance, colour) samples, each of which the integrator tests
//! with a shadow ray and shades with. A point or directional light gives one;
//! a light with an extent may give one per cell of its surface, drawing its
//! positions from the camera sample's
//! [`Dimension::LightU`](crate::sampling::Dimension::LightU) and
//! [`Dimension::LightV`](crate::sampling::Dimension::LightV). There is no fall-off
//! with distance (scene format).
//!
//! A new kind is a file here and one variant of [`LightKind`] with its arm in
//! [`Light::for_each_sample`]; the integrator does not change.

mod directional;
mod point;

use crate::math::{DVec3, Rgb};
use crate::sampling::PixelSample;

/// Where a light is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// A point light at a position.
    Point {
        /// The light's position in world space.
        position: DVec3,
    },
    /// A light infinitely far away.
    Directional {
        /// The unit direction the light travels along.
        direction: DVec3,
    },
}

/// A light with its diffuse and specular colours (`C_diffuse(L)`, `C_specular(L)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Position or direction.
    pub kind: LightKind,
    /// The colour that feeds the diffuse term.
    pub diffuse: Rgb,
    /// The colour that feeds the specular term.
    pub specular: Rgb,
}

/// What a point on a surface receives from one sample of a light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit vector from the point to the light.
    pub to_light: DVec3,
    /// The shadow ray's target: the sample's position, or `None` at infinity
    /// (its distance, as a point).
    pub position: Option<DVec3>,
    /// The colour this sample adds to the diffuse term, unshadowed.
    pub diffuse: Rgb,
    /// The colour this sample adds to the specular term, unshadowed.
    pub specular: Rgb,
}

impl Light {
    /// Calls `each` with every sample this light hands out for the shading
    /// point `point` of camera sample `pixel`; none where the point cannot be
    /// lit (it lies at a point light's position).
    #[inline]
    pub fn for_each_sample(
        &self,
        point: DVec3,
        _pixel: &PixelSample,
        mut each: impl FnMut(&LightSample),
    ) {
        let sample = match self.kind {
            LightKind::Point { position } => point::sample(self, position, point),
            LightKind::Directional { direction } => Some(directional::sample(self, direction)),
        };
        if let Some(sample) = sample {
            each(&sample);
        }
    }
}
