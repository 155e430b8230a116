//! An image texture placed on a surface by a mapping.

use super::{Filter, Probe, Texture, Wrap};
use crate::math::{DVec2, Rgb};
use std::f64::consts::{PI, TAU};
use std::sync::Arc;

/// How the points of a surface find their place in an image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mapping {
    /// The unit square x, y in [0, 1] of pattern space, the image's top at y = 1.
    Planar,
    /// Around the y axis by longitude and latitude:
    /// u = 0.5 + atan2(x, z) / 2π, v = 0.5 + asin(y / |p|) / π.
    Spherical,
    /// Around the y axis: that u, and v = y.
    Cylindrical,
    /// The surface's own texture coordinates.
    Uv,
}

impl Mapping {
    /// The names of the mappings in the scene format.
    pub const NAMES: &'static [&'static str] = &["planar", "spherical", "cylindrical", "uv"];

    /// Whether the mapping reads the surface's texture coordinates.
    #[must_use]
    pub fn reads_uv(self) -> bool {
        self == Mapping::Uv
    }
}

/// An image texture with its mapping, filter and wrapping, and a colour it
/// is multiplied by (a glTF material's factor; white by default).
#[derive(Clone, Debug)]
pub struct ImageMap {
    /// The decoded image, shared by every use of its file.
    pub texture: Arc<Texture>,
    /// How the surface finds its place in the image.
    pub mapping: Mapping,
    /// Bilinear (with mip-maps) or nearest.
    pub filter: Filter,
    /// Repeat, clamp or mirror, across (u) and up (v).
    pub wrap: [Wrap; 2],
    /// Multiplies the image's colour.
    pub factor: Rgb,
    /// An affine map `[a, b, c, d, e, f]` of the image's coordinates
    /// (s across, t down from the top, as glTF's): the texel read is at
    /// (a s + b t + c, d s + e t + f). `None` reads (s, t) itself.
    pub uv_transform: Option<[f64; 6]>,
}

impl ImageMap {
    /// An image mapped by `mapping`, bilinear, repeated, not tinted.
    #[must_use]
    pub fn new(texture: Arc<Texture>, mapping: Mapping) -> ImageMap {
        ImageMap {
            texture,
            mapping,
            filter: Filter::Bilinear,
            wrap: [Wrap::Repeat, Wrap::Repeat],
            factor: Rgb::ONE,
            uv_transform: None,
        }
    }

    /// The image's place of the probe (u across, v up) and the footprint's
    /// radius in those units.
    #[must_use]
    pub fn place(&self, probe: &Probe) -> (DVec2, f64) {
        let p = probe.point;
        match self.mapping {
            Mapping::Planar => (p.truncate(), probe.radius),
            Mapping::Spherical => {
                let length = p.length();
                let latitude = if length > 0.0 {
                    (p.y / length).clamp(-1.0, 1.0).asin()
                } else {
                    0.0
                };
                let uv = DVec2::new(0.5 + p.x.atan2(p.z) / TAU, 0.5 + latitude / PI);
                (uv, probe.radius / (PI * length.max(f64::MIN_POSITIVE)))
            }
            Mapping::Cylindrical => (DVec2::new(0.5 + p.x.atan2(p.z) / TAU, p.y), probe.radius),
            Mapping::Uv => (probe.uv, probe.uv_radius),
        }
    }

    /// The image's linear colour at the probe, times the factor.
    #[must_use]
    pub fn color(&self, probe: &Probe) -> Rgb {
        let (uv, radius) = self.place(probe);
        // Images are stored from their top row; v runs up.
        let (s, t, width) = self.image_coords(uv.x, 1.0 - uv.y, 2.0 * radius);
        let [r, g, b, _] = self.texture.lookup(s, t, width, self.filter, self.wrap);
        self.factor * Rgb::new(f64::from(r), f64::from(g), f64::from(b))
    }

    /// The image coordinates (s, t) and footprint width moved by
    /// `uv_transform`; the width scales as the map scales areas.
    #[inline]
    fn image_coords(&self, s: f64, t: f64, width: f64) -> (f64, f64, f64) {
        match &self.uv_transform {
            None => (s, t, width),
            Some([a, b, c, d, e, f]) => (
                a * s + b * t + c,
                d * s + e * t + f,
                width * (a * e - b * d).abs().sqrt(),
            ),
        }
    }

    /// The image's mean colour, times the factor.
    #[must_use]
    pub fn mean(&self) -> Rgb {
        let [r, g, b, _] = self.texture.lookup(
            0.5,
            0.5,
            f64::INFINITY,
            Filter::Bilinear,
            [Wrap::Repeat, Wrap::Repeat],
        );
        self.factor * Rgb::new(f64::from(r), f64::from(g), f64::from(b))
    }
}
