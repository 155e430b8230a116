//! A glTF metallic-roughness material read per texel: one Phong input of it,
//! by the rule that maps a glTF material to Phong (`models/gltf_import.rs`),
//! from its metallic-roughness texture and its base colour.

use super::{ImageMap, Probe};
use crate::math::Rgb;

/// Which Phong input a [`MetalRough`] pattern gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhongInput {
    /// `diffuse` = 0.9 × (1 − metallic × (1 − roughness)), grey: a rough
    /// metal scatters broadly, like a diffuse surface of its colour.
    Diffuse,
    /// `specular` = 0.5 grey mixed towards the base colour by metallic,
    /// × (1 − roughness).
    Specular,
    /// `reflective` = metallic × (1 − roughness), as a grey.
    Reflective,
}

impl PhongInput {
    /// The input for a surface of this base colour, metallic and roughness
    /// (the rule itself: constants and texels go through it alike).
    #[must_use]
    #[inline]
    pub fn value(self, base: Rgb, metallic: f64, roughness: f64) -> Rgb {
        match self {
            PhongInput::Diffuse => Rgb::splat(0.9 * (1.0 - metallic * (1.0 - roughness))),
            PhongInput::Specular => Rgb::splat(0.5).lerp(base, metallic) * (1.0 - roughness),
            PhongInput::Reflective => Rgb::splat(metallic * (1.0 - roughness)),
        }
    }
}

/// One Phong input of a glTF metallic-roughness material whose metallic,
/// roughness or base colour varies over the surface.
#[derive(Clone, Debug)]
pub struct MetalRough {
    /// The input given.
    pub input: PhongInput,
    /// The metallic factor (times the texture's blue, if there is one).
    pub metallic: f64,
    /// The roughness factor (times the texture's green, if there is one).
    pub roughness: f64,
    /// glTF's metallic-roughness texture, read as linear values: roughness
    /// in green, metallic in blue.
    pub channels: Option<ImageMap>,
    /// The base colour texture (its factor the base colour factor), if any.
    pub base: Option<ImageMap>,
    /// The base colour where there is no base colour texture.
    pub base_color: Rgb,
}

impl MetalRough {
    /// The input at the probe.
    #[must_use]
    pub fn color(&self, probe: &Probe) -> Rgb {
        let (metallic, roughness) = match &self.channels {
            Some(map) => self.scaled(map.color(probe)),
            None => (self.metallic, self.roughness),
        };
        // Only the specular colour depends on the base colour.
        let base = match (&self.base, self.input) {
            (Some(map), PhongInput::Specular) => map.color(probe),
            _ => self.base_color,
        };
        self.input.value(base, metallic, roughness)
    }

    /// The rule applied to the textures' means (not the mean of the rule
    /// over the texels, which no constant needs exactly).
    #[must_use]
    pub fn mean(&self) -> Rgb {
        let (metallic, roughness) = match &self.channels {
            Some(map) => self.scaled(map.mean()),
            None => (self.metallic, self.roughness),
        };
        let base = self.base.as_ref().map_or(self.base_color, ImageMap::mean);
        self.input.value(base, metallic, roughness)
    }

    /// Whether a texture is looked up by the surface's coordinates.
    #[must_use]
    pub fn reads_uv(&self) -> bool {
        self.maps().any(|m| m.mapping.reads_uv())
    }

    /// Whether a texture is placed by the point in space.
    #[must_use]
    pub fn reads_space(&self) -> bool {
        self.maps().any(|m| !m.mapping.reads_uv())
    }

    /// Metallic and roughness from a texel of the channels' texture.
    #[inline]
    fn scaled(&self, texel: Rgb) -> (f64, f64) {
        (
            (texel.z * self.metallic).clamp(0.0, 1.0),
            (texel.y * self.roughness).clamp(0.0, 1.0),
        )
    }

    fn maps(&self) -> impl Iterator<Item = &ImageMap> {
        self.channels.iter().chain(&self.base)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::{Encoding, Mapping, Texture};
    use std::sync::Arc;

    fn probe(u: f64, v: f64) -> Probe {
        Probe {
            point: crate::math::DVec3::ZERO,
            normal: crate::math::DVec3::Z,
            radius: 0.0,
            uv: crate::math::DVec2::new(u, v),
            uv_radius: 0.0,
        }
    }

    #[test]
    fn each_texel_goes_through_the_rule() {
        // One texel: roughness 1/2 (green), metallic 1 (blue).
        let texture = Texture::from_u8(1, 1, 3, vec![0, 255, 255], Encoding::Linear);
        let texture = Arc::new(texture.unwrap_or_else(|e| panic!("{e}")));
        let pattern = |input| MetalRough {
            input,
            metallic: 1.0,
            roughness: 0.5,
            channels: Some(ImageMap::new(texture.clone(), Mapping::Uv)),
            base: None,
            base_color: Rgb::new(1.0, 0.5, 0.0),
        };
        let at = probe(0.5, 0.5);
        // 0.9 × (1 − metallic × (1 − roughness)): a half-rough metal keeps half.
        let diffuse = pattern(PhongInput::Diffuse).color(&at);
        assert!(
            (diffuse - Rgb::splat(0.45)).abs().max_element() < 1e-6,
            "{diffuse:?}"
        );
        let specular = pattern(PhongInput::Specular).color(&at);
        assert!((specular - Rgb::new(0.5, 0.25, 0.0)).abs().max_element() < 1e-6);
        let reflective = pattern(PhongInput::Reflective).color(&at);
        assert!((reflective - Rgb::splat(0.5)).abs().max_element() < 1e-6);
        assert_eq!(pattern(PhongInput::Reflective).mean(), reflective);
    }
}
