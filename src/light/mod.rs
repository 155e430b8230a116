//! Light sources. A light hands out samples: for a shading point, one or more
//! (direction, distance, colour) samples, each of which the integrator tests
//! with a shadow ray and shades with. A point, spot or directional light gives
//! one; an area light one per cell of its surface, drawing its positions from
//! the camera sample's [`Dimension::LightU`](crate::sampling::Dimension::LightU) and
//! [`Dimension::LightV`](crate::sampling::Dimension::LightV)
//! (stratified over the pixel's samples). Point, spot and area lights may
//! fade with distance ([`Fade`]); without it there is no fall-off (scene
//! format version 1).
//!
//! A new kind is a file here and one variant of [`LightKind`] with its arms
//! in [`Light::sample_count`] and [`Light::sample`]; the integrator does not
//! change.

mod area;
mod directional;
mod point;
mod spot;

pub use area::AreaLight;

pub use spot::SpotLight;

use crate::math::{DVec3, Rgb};
use crate::sampling::{PixelSample, mix};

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
    /// A point light that shines within a cone.
    Spot(SpotLight),
    /// A parallelogram cut into cells, each a point light: soft shadows.
    Area(AreaLight),
}

/// A light's fall-off with distance, POV-Ray's `fade_distance` and
/// `fade_power`: the light is multiplied by 2 / (1 + (d / distance)^power).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fade {
    /// The distance at which the light has its own colour; positive.
    pub distance: f64,
    /// How fast it falls off beyond; 2 is the physical inverse square.
    pub power: f64,
}

impl Fade {
    /// The factor at distance `d`.
    #[must_use]
    #[inline]
    pub fn at(&self, d: f64) -> f64 {
        2.0 / (1.0 + (d / self.distance).powf(self.power))
    }
}

/// A light with its diffuse and specular colours (`C_diffuse(L)`, `C_specular(L)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Position or direction, and shape.
    pub kind: LightKind,
    /// The colour that feeds the diffuse term.
    pub diffuse: Rgb,
    /// The colour that feeds the specular term.
    pub specular: Rgb,
    /// The fall-off with distance; `None` for none.
    pub fade: Option<Fade>,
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
    /// A light of `kind` and one colour for both terms, without fade.
    #[must_use]
    pub fn new(kind: LightKind, color: Rgb) -> Light {
        Light {
            kind,
            diffuse: color,
            specular: color,
            fade: None,
        }
    }

    /// How many samples the light hands out per shading point: one, or an
    /// area light's cells ([`Light::sample`] numbers them from 0).
    #[must_use]
    #[inline]
    pub fn sample_count(&self) -> u32 {
        match &self.kind {
            LightKind::Area(area) => area.cell_count(),
            _ => 1,
        }
    }

    /// Sample `index` (below [`Light::sample_count`]) of this light for the
    /// shading point `point` of camera sample `pixel`; `None` where it cannot
    /// light the point (the point lies at a point light's position, or
    /// outside a spot's cone). `stream` tells the shading points of one
    /// camera sample (and the lights) apart, so that each draws its own
    /// positions on an area light.
    ///
    /// Indexed rather than handed to a callback, so that the integrator's
    /// loop over samples is one piece of code, inlined, for every kind.
    #[inline(always)]
    pub fn sample(
        &self,
        index: u32,
        point: DVec3,
        pixel: &PixelSample,
        stream: u64,
    ) -> Option<LightSample> {
        match &self.kind {
            LightKind::Point { position } => point::sample(self, *position, point, 1.0),
            LightKind::Directional { direction } => Some(directional::sample(self, *direction)),
            LightKind::Spot(spot) => spot.sample(self, point),
            LightKind::Area(area) => area.sample(self, index, point, pixel, mix(stream)),
        }
    }
}
