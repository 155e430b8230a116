//! Light sources. There is no fall-off with distance (scene format).

use crate::math::{DVec3, Rgb};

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

/// What a point on a surface sees of a light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit vector from the point to the light.
    pub to_light: DVec3,
    /// The shadow ray's target: the light's position, or `None` at infinity.
    pub position: Option<DVec3>,
}

impl Light {
    /// The direction to the light from `point`, or `None` if the point is at the light.
    #[must_use]
    pub fn sample(&self, point: DVec3) -> Option<LightSample> {
        match self.kind {
            LightKind::Point { position } => Some(LightSample {
                to_light: (position - point).try_normalize()?,
                position: Some(position),
            }),
            LightKind::Directional { direction } => Some(LightSample {
                to_light: -direction,
                position: None,
            }),
        }
    }
}
