//! A directional light: one sample, from infinitely far away.

use super::{Light, LightSample};
use crate::math::DVec3;

/// The sample of a light travelling along the unit `direction`, the same for
/// every shading point.
#[inline]
pub(super) fn sample(light: &Light, direction: DVec3) -> LightSample {
    LightSample {
        to_light: -direction,
        position: None,
        diffuse: light.diffuse,
        specular: light.specular,
    }
}
