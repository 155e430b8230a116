//! A spot light: a point light that shines within a cone, full inside
//! `radius`, none beyond `falloff`, smooth between (POV-Ray's `spotlight`).

use super::{Light, LightSample, point};
use crate::math::DVec3;

/// Where a spot light is and how its cone is shaped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpotLight {
    /// The light's position in world space.
    pub position: DVec3,
    /// The unit direction of the cone's axis, away from the light.
    pub axis: DVec3,
    /// The cosine of the half-angle within which the light is full.
    pub cos_radius: f64,
    /// The cosine of the half-angle beyond which there is no light.
    pub cos_falloff: f64,
    /// The exponent of the cosine that narrows the light towards its axis.
    pub tightness: f64,
}

impl SpotLight {
    /// A spot at `position` shining along `axis` (any length but zero), with
    /// half-angles `radius` and `falloff` in radians.
    #[must_use]
    pub fn new(
        position: DVec3,
        axis: DVec3,
        radius: f64,
        falloff: f64,
        tightness: f64,
    ) -> Option<SpotLight> {
        Some(SpotLight {
            position,
            axis: axis.try_normalize()?,
            cos_radius: radius.cos(),
            cos_falloff: falloff.cos(),
            tightness,
        })
    }

    /// The share of the light that leaves along the unit direction whose
    /// cosine with the axis is `cos`: 1 within the radius, 0 beyond the
    /// falloff, t²(3 − 2t) between with t = (cos − cos falloff) / (cos radius
    /// − cos falloff), times cos^tightness.
    #[must_use]
    #[inline]
    pub fn profile(&self, cos: f64) -> f64 {
        if cos <= self.cos_falloff || cos <= 0.0 {
            return 0.0;
        }
        let edge = if cos >= self.cos_radius {
            1.0
        } else {
            let t = (cos - self.cos_falloff) / (self.cos_radius - self.cos_falloff);
            t * t * (3.0 - 2.0 * t)
        };
        if self.tightness == 0.0 {
            edge
        } else {
            edge * cos.powf(self.tightness)
        }
    }

    /// The sample for the shading point `point`, or `None` where it gets no
    /// light (outside the cone, or at the light).
    #[inline]
    pub(super) fn sample(&self, light: &Light, point: DVec3) -> Option<LightSample> {
        let to_point = (point - self.position).try_normalize()?;
        let share = self.profile(to_point.dot(self.axis));
        if share <= 0.0 {
            return None;
        }
        point::sample(light, self.position, point, share)
    }
}
