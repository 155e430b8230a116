//! A point light: one sample, towards its position.

use super::{Light, LightSample};
use crate::math::DVec3;

/// The sample of a point light at `position` for the shading point `point`,
/// its colours times `share` (and its fade), or `None` if the point is at
/// the light.
#[inline]
pub(super) fn sample(
    light: &Light,
    position: DVec3,
    point: DVec3,
    share: f64,
) -> Option<LightSample> {
    let offset = position - point;
    let to_light = offset.try_normalize()?;
    let share = match &light.fade {
        Some(fade) => share * fade.at(offset.length()),
        None => share,
    };
    // A share of exactly 1 leaves the colours as given, bit for bit.
    let (diffuse, specular) = if share == 1.0 {
        (light.diffuse, light.specular)
    } else {
        (light.diffuse * share, light.specular * share)
    };
    Some(LightSample {
        to_light,
        position: Some(position),
        diffuse,
        specular,
    })
}
