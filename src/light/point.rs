//! A point light: one sample, towards its position.

use super::{Light, LightSample};
use crate::math::DVec3;

/// The sample of a point light at `position` for the shading point `point`,
/// or `None` if the point is at the light.
#[inline]
pub(super) fn sample(light: &Light, position: DVec3, point: DVec3) -> Option<LightSample> {
    Some(LightSample {
        to_light: (position - point).try_normalize()?,
        position: Some(position),
        diffuse: light.diffuse,
        specular: light.specular,
    })
}
