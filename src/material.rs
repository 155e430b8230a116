//! The Phong material of the scene format (seed §3.4), and its inputs
//! evaluated at a point of a surface.
//!
//! The renderer reads a material only through [`Material::at`], which turns
//! every input (a colour, a weight, the shading normal) into its value at
//! the hit. A material whose inputs are constants answers with its fields;
//! one with [`Textures`] evaluates its patterns there, in the space of the
//! node that set the material ([`PatternSpace`]).

use crate::geometry::SurfaceCoords;
use crate::math::{DVec2, DVec3, Rgb, Transform};
use crate::texture::{Pattern, Probe};
use std::sync::Arc;

mod surface_detail;

pub use surface_detail::{Bump, NormalMap};

/// How a surface reflects light. The defaults are those of the scene format.
///
/// ```
/// use strahl::Material;
/// let m = Material::default();
/// assert_eq!((m.ambient.x, m.diffuse.x, m.specular.x, m.shininess), (0.1, 0.9, 0.9, 200.0));
/// ```
#[derive(Clone, Debug)]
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
    /// Light the surface gives off itself, lit by nothing (default black).
    pub emission: Rgb,
    /// How much of each channel the inside takes per unit of length
    /// (Beer–Lambert); zero for none.
    pub absorption: Rgb,
    /// The inputs that vary over the surface, if any; where one is set,
    /// the constant field of the same name holds its mean.
    pub textures: Option<Arc<Textures>>,
    /// Where the patterns are evaluated: the space of the node that set
    /// the material (the scene's compiler sets it; `None` is world space).
    pub space: Option<Arc<PatternSpace>>,
}

impl PartialEq for Material {
    // Patterns hold decoded pictures, which are not worth comparing texel
    // by texel: two materials are equal when their constants are and they
    // share (or both lack) their textures.
    fn eq(&self, other: &Self) -> bool {
        let same_textures = match (&self.textures, &other.textures) {
            (None, None) => true,
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            _ => false,
        };
        self.color == other.color
            && self.ambient == other.ambient
            && self.diffuse == other.diffuse
            && self.specular == other.specular
            && self.shininess == other.shininess
            && self.reflective == other.reflective
            && self.transparency == other.transparency
            && self.ior == other.ior
            && self.fresnel == other.fresnel
            && self.emission == other.emission
            && self.absorption == other.absorption
            && same_textures
            && self.space.as_deref().map(|s| s.pattern_from_world)
                == other.space.as_deref().map(|s| s.pattern_from_world)
    }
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
            emission: Rgb::ZERO,
            absorption: Rgb::ZERO,
            textures: None,
            space: None,
        }
    }
}

/// The inputs of a material that vary over the surface: a pattern for any
/// colour or weight, and what tilts the shading normal.
#[derive(Clone, Debug, Default)]
pub struct Textures {
    /// The base colour.
    pub color: Option<Pattern>,
    /// `I_ambient`.
    pub ambient: Option<Pattern>,
    /// `I_diffuse`.
    pub diffuse: Option<Pattern>,
    /// `I_specular`.
    pub specular: Option<Pattern>,
    /// The emitted colour.
    pub emission: Option<Pattern>,
    /// The mirror weight: the mean of the pattern's channels.
    pub reflective: Option<Pattern>,
    /// The refraction weight: the mean of the pattern's channels.
    pub transparency: Option<Pattern>,
    /// A bump pattern.
    pub bump: Option<Bump>,
    /// A tangent-space normal map.
    pub normal_map: Option<NormalMap>,
}

impl Textures {
    /// Whether an input other than the base colour varies.
    #[must_use]
    pub fn varies_besides_color(&self) -> bool {
        self.ambient.is_some()
            || self.diffuse.is_some()
            || self.specular.is_some()
            || self.emission.is_some()
            || self.reflective.is_some()
            || self.transparency.is_some()
            || self.bump.is_some()
            || self.normal_map.is_some()
    }

    /// Whether nothing varies (the material is its constants).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.color.is_none() && !self.varies_besides_color()
    }

    /// Whether any pattern reads the point in space (and so depends on the
    /// space of the node that sets the material).
    #[must_use]
    pub fn reads_space(&self) -> bool {
        self.patterns().any(Pattern::reads_space)
    }

    /// Whether any pattern reads the surface's texture coordinates.
    #[must_use]
    pub fn reads_uv(&self) -> bool {
        self.patterns().any(Pattern::reads_uv) || self.normal_map.is_some()
    }

    fn patterns(&self) -> impl Iterator<Item = &Pattern> {
        [
            &self.color,
            &self.ambient,
            &self.diffuse,
            &self.specular,
            &self.emission,
            &self.reflective,
            &self.transparency,
        ]
        .into_iter()
        .flatten()
        .chain(self.bump.as_ref().map(|b| &b.pattern))
    }
}

/// The space in which a material's patterns are evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatternSpace {
    /// Takes world points to pattern space.
    pub pattern_from_world: Transform,
    /// How much it enlarges lengths (for footprints).
    pub stretch: f64,
}

impl PatternSpace {
    /// The space `pattern_from_world` maps world points to.
    #[must_use]
    pub fn new(pattern_from_world: Transform) -> PatternSpace {
        PatternSpace {
            stretch: pattern_from_world.stretch(),
            pattern_from_world,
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

    /// Whether the share of light a shadow ray passes varies over the
    /// surface (its transparency or colour is a pattern).
    #[must_use]
    #[inline]
    pub fn shadow_varies(&self) -> bool {
        self.textures
            .as_deref()
            .is_some_and(|t| t.transparency.is_some() || t.color.is_some())
    }

    /// Whether the material reads texture coordinates.
    #[must_use]
    pub fn reads_uv(&self) -> bool {
        self.textures.as_deref().is_some_and(Textures::reads_uv)
    }

    /// Whether the material's patterns depend on the space it is set in.
    #[must_use]
    pub fn reads_space(&self) -> bool {
        self.textures.as_deref().is_some_and(Textures::reads_space)
    }

    /// Every input of the material, evaluated at a point of a surface.
    #[must_use]
    #[inline]
    pub fn at(&self, at: &ShadingPoint) -> Shading {
        let mut shading = Shading {
            color: self.color,
            ambient: self.ambient,
            diffuse: self.diffuse,
            specular: self.specular,
            shininess: self.shininess,
            reflective: self.reflective,
            transparency: self.transparency,
            ior: self.ior,
            fresnel: self.fresnel,
            emission: self.emission,
            normal: at.normal,
        };
        if let Some(textures) = &self.textures {
            self.vary(textures, at, &mut shading);
        }
        // The surface's own colour (a mesh's vertex colours) tints the base
        // colour, as glTF's COLOR_0 does. Hits that carry no coordinates
        // give white, a constant: the product by one is folded away.
        let [r, g, b] = at.coords.color.map(f64::from);
        shading.color *= Rgb::new(r, g, b);
        shading
    }

    /// Overwrites the inputs that vary with their values at the point.
    #[inline(never)]
    fn vary(&self, textures: &Textures, at: &ShadingPoint, shading: &mut Shading) {
        let probe = self.probe(at.point, at);
        let color = |p: &Option<Pattern>, into: &mut Rgb| {
            if let Some(p) = p {
                *into = p.color(&probe);
            }
        };
        color(&textures.color, &mut shading.color);
        color(&textures.ambient, &mut shading.ambient);
        color(&textures.diffuse, &mut shading.diffuse);
        color(&textures.specular, &mut shading.specular);
        color(&textures.emission, &mut shading.emission);
        let weight = |p: &Option<Pattern>, into: &mut f64| {
            if let Some(p) = p {
                *into = mean_channel(p.color(&probe)).clamp(0.0, 1.0);
            }
        };
        weight(&textures.reflective, &mut shading.reflective);
        weight(&textures.transparency, &mut shading.transparency);
        let mut normal = at.normal;
        if let Some(map) = &textures.normal_map {
            normal = map.tilt(normal, at, &probe);
        }
        if let Some(bump) = &textures.bump {
            normal = bump.tilt(normal, at, &probe, |p| self.probe(p, at));
        }
        if normal != at.normal {
            // Facing the viewer at least as the surface's own normal does,
            // up to a grazing angle.
            let least = GRAZING.min(at.normal.dot(at.view).max(0.0));
            shading.normal = face_viewer(normal, at.view, least);
        }
    }

    /// The probe for the world point `point` of the surface at `at`.
    fn probe(&self, point: DVec3, at: &ShadingPoint) -> Probe {
        // The footprint is the ray cone's cut with the surface: the cone's
        // radius stretched by the slant (its ellipse's long axis).
        let slant = at.view.dot(at.geometric).abs().max(1e-3);
        let radius = at.radius / slant;
        let coords = &at.coords;
        let uv = DVec2::new(f64::from(coords.uv[0]), f64::from(coords.uv[1]));
        let uv_radius = radius * f64::from(coords.density);
        match self.space.as_deref() {
            None => Probe {
                point,
                normal: at.geometric,
                radius,
                uv,
                uv_radius,
            },
            Some(space) => Probe {
                point: space.pattern_from_world.apply_point(point),
                normal: space
                    .pattern_from_world
                    .apply_normal(at.geometric)
                    .try_normalize()
                    .unwrap_or(at.geometric),
                radius: radius * space.stretch,
                uv,
                uv_radius,
            },
        }
    }
}

/// The mean of a colour's channels: how a pattern gives a weight.
#[must_use]
#[inline]
pub fn mean_channel(c: Rgb) -> f64 {
    (c.x + c.y + c.z) / 3.0
}

/// The cosine at which a tilted shading normal is taken to face the viewer
/// edge-on (see [`face_viewer`]).
pub const GRAZING: f64 = 0.01;

/// A tilted shading normal `n` that faces the viewer (along the unit
/// `view`) less than `least` is bent towards it until it faces it so, so
/// that bumps seen edge-on stay lit rather than going black; one facing it
/// more is kept.
#[must_use]
#[inline]
pub fn face_viewer(n: DVec3, view: DVec3, least: f64) -> DVec3 {
    let facing = n.dot(view);
    if facing >= least {
        return n;
    }
    // Pushed along the view until its cosine is `least` (before the length
    // is made one again, which only raises it).
    (n + (least - facing) * view)
        .try_normalize()
        .unwrap_or(view)
}

/// Where a material is evaluated: a point of a surface as a camera,
/// reflected or refracted ray met it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadingPoint {
    /// The hit point, in world space.
    pub point: DVec3,
    /// The unit shading normal, turned to face the viewer.
    pub normal: DVec3,
    /// The unit geometric normal, turned to face the viewer.
    pub geometric: DVec3,
    /// Whether the surface is seen from its inside (the normals were turned).
    pub from_inside: bool,
    /// The unit direction to the viewer (the ray's origin).
    pub view: DVec3,
    /// The surface's texture coordinates there.
    pub coords: SurfaceCoords,
    /// The radius of the ray's footprint across the ray at the point, in
    /// world units (0: a point).
    pub radius: f64,
}

/// A material's inputs at one point of a surface: what shading reads. Each
/// field but `normal` is the value there of the [`Material`] field of the
/// same name.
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
    pub emission: Rgb,
    /// The unit shading normal, facing the viewer: the surface's, tilted by
    /// a bump or normal map.
    pub normal: DVec3,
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
