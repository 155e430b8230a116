//! Plain serde types that mirror the scene file one to one. Nothing here is
//! validated beyond its shape: names are unresolved and numbers unchecked until
//! `build` turns this into a scene graph.

use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use std::collections::BTreeMap;
use std::fmt;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Decoded, with the clock checked, when the file is opened (see
    /// `SceneSource`); the field makes the decoder accept the key.
    #[serde(default)]
    #[allow(dead_code)]
    pub animation: Deferred,
    pub image: Option<ImageDef>,
    pub background: Option<ColorDef>,
    pub ambient: Option<ColorDef>,
    pub fog: Option<FogDef>,
    pub camera: CameraSpec,
    #[serde(default)]
    pub lights: Vec<LightDef>,
    #[serde(default)]
    pub materials: BTreeMap<String, MaterialDef>,
    /// Decoded one entry at a time by `build`, so a large scene never holds
    /// all of its nodes twice; the field makes the decoder accept the key.
    #[serde(default)]
    #[allow(dead_code)]
    pub define: Deferred,
    /// Decoded one entry at a time by `build`; the field makes the key required.
    #[allow(dead_code)]
    pub objects: Deferred,
}

/// A value that is accepted here and decoded later, piece by piece, straight
/// from the tree.
#[derive(Debug, Default)]
pub struct Deferred;

impl<'de> Deserialize<'de> for Deferred {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_ignored_any(de::IgnoredAny).map(|_| Deferred)
    }
}

/// `animation: { frames, fps }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnimationDef {
    pub frames: Count,
    pub fps: Option<Number>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageDef {
    pub width: Option<Count>,
    pub height: Option<Count>,
    pub samples: Option<Count>,
    pub max_depth: Option<Count>,
    pub adc_bailout: Option<Number>,
    pub filter_textures: Option<bool>,
    pub adaptive: Option<AdaptiveDef>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveDef {
    pub threshold: Number,
    pub min: Option<Count>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FogDef {
    pub color: Option<ColorDef>,
    pub distance: Number,
}

/// `camera: auto` (framed on the objects' bounds) or a camera as given.
#[derive(Debug)]
pub enum CameraSpec {
    Auto,
    Given(Box<CameraDef>),
}

impl<'de> Deserialize<'de> for CameraSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = CameraSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(CAMERA_EXPECTED)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<CameraSpec, E> {
                if v == "auto" {
                    Ok(CameraSpec::Auto)
                } else {
                    Err(E::unknown_variant(v, &["auto"]))
                }
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<CameraSpec, A::Error> {
                CameraDef::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(|c| CameraSpec::Given(Box::new(c)))
            }
            // `camera:` with nothing after it: a camera of no keys, whose
            // missing `position` the build names.
            fn visit_unit<E: de::Error>(self) -> Result<CameraSpec, E> {
                Ok(CameraSpec::Given(Box::default()))
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<CameraSpec, A::Error> {
                let mut n = 0;
                while seq.next_element::<de::IgnoredAny>()?.is_some() {
                    n += 1;
                }
                Err(de::Error::custom(format!(
                    "expected {CAMERA_EXPECTED}, found a list of {n}"
                )))
            }
        }
        d.deserialize_any(V)
    }
}

/// What a `camera` may be, for errors.
const CAMERA_EXPECTED: &str = "`auto` or a mapping with the keys `position`, `look_at`, `file`, \
     `name`, `up`, `fov`, `projection`, `view_height`, `aperture` or `focal_distance`";

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDef {
    /// Required unless the camera comes from a glTF `file`.
    pub position: Option<Numbers<3>>,
    pub look_at: Option<Numbers<3>>,
    /// A glTF file whose camera to use, and optionally the camera's name.
    pub file: Option<String>,
    pub name: Option<String>,
    pub up: Option<Numbers<3>>,
    pub fov: Option<Number>,
    pub projection: Option<ProjectionDef>,
    pub view_height: Option<Number>,
    pub aperture: Option<Number>,
    pub focal_distance: Option<Number>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProjectionDef {
    Perspective,
    Orthographic,
    Fisheye,
    Equirectangular,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LightDef {
    Point(PointLightDef),
    Directional(DirectionalLightDef),
    Spot(SpotLightDef),
    Area(AreaLightDef),
    /// The punctual lights of a glTF file.
    Import(FileDef),
}

/// A file to read, relative to the scene file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileDef {
    pub file: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointLightDef {
    pub position: Numbers<3>,
    pub color: Option<ColorDef>,
    pub diffuse: Option<ColorDef>,
    pub specular: Option<ColorDef>,
    pub fade: Option<FadeDef>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpotLightDef {
    pub position: Numbers<3>,
    pub look_at: Numbers<3>,
    pub radius: Option<Number>,
    pub falloff: Option<Number>,
    pub tightness: Option<Number>,
    pub color: Option<ColorDef>,
    pub diffuse: Option<ColorDef>,
    pub specular: Option<ColorDef>,
    pub fade: Option<FadeDef>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AreaLightDef {
    pub position: Numbers<3>,
    pub u: Numbers<3>,
    pub v: Numbers<3>,
    pub samples: Option<[Count; 2]>,
    pub jitter: Option<bool>,
    pub color: Option<ColorDef>,
    pub diffuse: Option<ColorDef>,
    pub specular: Option<ColorDef>,
    pub fade: Option<FadeDef>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FadeDef {
    pub distance: Number,
    pub power: Option<Number>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DirectionalLightDef {
    pub direction: Numbers<3>,
    pub color: Option<ColorDef>,
    pub diffuse: Option<ColorDef>,
    pub specular: Option<ColorDef>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDef {
    pub color: Option<PaintDef>,
    pub ambient: Option<PaintDef>,
    pub diffuse: Option<PaintDef>,
    pub specular: Option<PaintDef>,
    pub emission: Option<PaintDef>,
    pub shininess: Option<Number>,
    pub reflective: Option<WeightDef>,
    pub transparency: Option<WeightDef>,
    pub ior: Option<Number>,
    pub fresnel: Option<bool>,
    pub absorption: Option<ColorDef>,
    pub bump: Option<BumpDef>,
    pub normal_map: Option<NormalMapDef>,
}

/// A colour input: a colour, or a pattern (a mapping).
#[derive(Debug)]
pub enum PaintDef {
    Color(ColorDef),
    Pattern(Box<PatternDef>),
}

/// A weight input: a number, or a pattern (a mapping).
#[derive(Debug)]
pub enum WeightDef {
    Number(f64),
    Pattern(Box<PatternDef>),
}

impl<'de> Deserialize<'de> for PaintDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = PaintDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a colour ([r, g, b], a grey level, \"#rrggbb\" or a name) or a pattern \
                     (`{ checker: [A, B] }`, ...)",
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<PaintDef, E> {
                Ok(PaintDef::Color(ColorDef([v; 3])))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<PaintDef, E> {
                Ok(PaintDef::Color(ColorDef([v as f64; 3])))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<PaintDef, E> {
                Ok(PaintDef::Color(ColorDef([v as f64; 3])))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<PaintDef, E> {
                ColorDef::deserialize(de::value::StrDeserializer::<E>::new(v)).map(PaintDef::Color)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<PaintDef, A::Error> {
                ColorDef::deserialize(de::value::SeqAccessDeserializer::new(seq))
                    .map(PaintDef::Color)
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<PaintDef, A::Error> {
                PatternDef::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(|p| PaintDef::Pattern(Box::new(p)))
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de> Deserialize<'de> for WeightDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = WeightDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or a pattern (`{ checker: [A, B] }`, ...)")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<WeightDef, E> {
                Ok(WeightDef::Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<WeightDef, E> {
                Ok(WeightDef::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<WeightDef, E> {
                Ok(WeightDef::Number(v as f64))
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<WeightDef, A::Error> {
                PatternDef::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(|p| WeightDef::Pattern(Box::new(p)))
            }
        }
        d.deserialize_any(V)
    }
}

/// A pattern: one kind key, and what modifies it.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatternDef {
    pub checker: Option<Vec<PaintDef>>,
    pub stripes: Option<Vec<PaintDef>>,
    pub rings: Option<Vec<PaintDef>>,
    pub gradient: Option<Numbers<3>>,
    #[serde(default, deserialize_with = "present")]
    pub noise: Option<NoiseDef>,
    #[serde(default, deserialize_with = "present")]
    pub marble: Option<NoiseDef>,
    #[serde(default, deserialize_with = "present")]
    pub wood: Option<NoiseDef>,
    #[serde(default, deserialize_with = "present")]
    pub granite: Option<NoiseDef>,
    pub image: Option<ImageTextureDef>,
    pub axis: Option<AxisDef>,
    pub map: Option<Vec<MapEntryDef>>,
    pub transform: Option<Vec<TransformDef>>,
    pub turbulence: Option<Number>,
}

/// The keys that say a pattern's kind, in the order errors list them.
pub const PATTERN_KINDS: &[&str] = &[
    "checker", "stripes", "rings", "gradient", "noise", "marble", "wood", "granite", "image",
];

/// A noise-based pattern's own keys.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseDef {
    pub map: Option<Vec<MapEntryDef>>,
}

/// A colour map's entry: `[value, paint]`.
#[derive(Debug, Deserialize)]
pub struct MapEntryDef(pub Number, pub PaintDef);

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AxisDef {
    X,
    Y,
    Z,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageTextureDef {
    pub file: String,
    pub mapping: Option<MappingDef>,
    pub filter: Option<FilterDef>,
    pub wrap: Option<WrapDef>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MappingDef {
    Planar,
    Spherical,
    Cylindrical,
    Uv,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FilterDef {
    Bilinear,
    Nearest,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WrapDef {
    Repeat,
    Clamp,
    Mirror,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BumpDef {
    pub amount: Option<Number>,
    pub pattern: PaintDef,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalMapDef {
    pub file: String,
    pub scale: Option<Number>,
    pub filter: Option<FilterDef>,
    pub wrap: Option<WrapDef>,
}

/// A node's `material`: a name from `materials`, or a material written inline.
#[derive(Debug)]
pub enum MaterialRef {
    Named(String),
    Inline(Box<MaterialDef>),
}

impl<'de> Deserialize<'de> for MaterialRef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = MaterialRef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a material name or an inline material `{ color: ..., ... }`")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<MaterialRef, E> {
                Ok(MaterialRef::Named(v.to_owned()))
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<MaterialRef, A::Error> {
                MaterialDef::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(|m| MaterialRef::Inline(Box::new(m)))
            }
        }
        d.deserialize_any(V)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshDef {
    pub file: String,
    pub smooth: Option<SmoothDef>,
    pub up: Option<UpAxis>,
}

/// An `import` node: a glTF file, and which of its axes is up.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImportDef {
    pub file: String,
    pub up: Option<UpAxis>,
}

/// Which axis of a model file points up: `y` as strahl's scenes and glTF
/// have it, or `z` as CAD programs and 3D printers do.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UpAxis {
    #[default]
    Y,
    Z,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TransformDef {
    Translate(Numbers<3>),
    Scale(ScaleDef),
    Rotate(RotateDef),
    Matrix(Numbers<16>),
}

/// `scale: 2` or `scale: [1, 2, 1]`.
#[derive(Debug)]
pub enum ScaleDef {
    Uniform(f64),
    PerAxis(Numbers<3>),
}

impl<'de> Deserialize<'de> for ScaleDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ScaleDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or a vector [x, y, z]")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ScaleDef, E> {
                Ok(ScaleDef::Uniform(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ScaleDef, E> {
                Ok(ScaleDef::Uniform(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ScaleDef, E> {
                Ok(ScaleDef::Uniform(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<ScaleDef, A::Error> {
                NumbersVisitor::<3>.visit_seq(seq).map(ScaleDef::PerAxis)
            }
        }
        d.deserialize_any(V)
    }
}

/// `rotate: [x, y, z]` (degrees about x, then y, then z) or
/// `rotate: { axis: [...], angle: degrees }`.
#[derive(Debug)]
pub enum RotateDef {
    Euler(Numbers<3>),
    AxisAngle(AxisAngleDef),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisAngleDef {
    pub axis: Numbers<3>,
    pub angle: Number,
}

impl<'de> Deserialize<'de> for RotateDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RotateDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("angles [x, y, z] in degrees or `{ axis: [x, y, z], angle: degrees }`")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<RotateDef, A::Error> {
                NumbersVisitor::<3>.visit_seq(seq).map(RotateDef::Euler)
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<RotateDef, A::Error> {
                AxisAngleDef::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(RotateDef::AxisAngle)
            }
        }
        d.deserialize_any(V)
    }
}

/// A colour: `[r, g, b]`, a grey level, an sRGB hex string `"#rrggbb"` or a
/// CSS colour name such as `steelblue` (both converted to linear here, since
/// that is the file's notation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColorDef(pub [f64; 3]);

impl<'de> Deserialize<'de> for ColorDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ColorDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "a colour: [r, g, b], a grey level such as 0.5, \"#rrggbb\" or a colour \
                     name such as `steelblue`",
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ColorDef, E> {
                Ok(ColorDef([v; 3]))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ColorDef, E> {
                Ok(ColorDef([v as f64; 3]))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ColorDef, E> {
                Ok(ColorDef([v as f64; 3]))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<ColorDef, E> {
                if !v.starts_with('#')
                    && let Some(srgb) = super::colour_names::srgb(v)
                {
                    return Ok(ColorDef(
                        srgb.map(|c| crate::math::srgb_to_linear(f64::from(c) / 255.0)),
                    ));
                }
                if !v.starts_with('#') {
                    return Err(E::unknown_variant(v, super::colour_names::NAMES));
                }
                parse_hex_color(v).map(ColorDef).ok_or_else(|| {
                    E::custom(format!(
                        "expected a hex colour \"#rrggbb\" (or \"#rgb\"), found {v:?}"
                    ))
                })
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<ColorDef, A::Error> {
                // Counted here rather than by `NumbersVisitor`, so that a list of
                // the wrong length is told what a colour is, not what a vector is.
                let mut rgb = [0.0; 3];
                let mut len = 0;
                while let Some(Number(c)) = seq.next_element::<Number>()? {
                    if let Some(slot) = rgb.get_mut(len) {
                        *slot = c;
                    }
                    len += 1;
                }
                if len != 3 {
                    return Err(de::Error::custom(format!(
                        "a colour is 3 numbers [r, g, b], found a list of {len}"
                    )));
                }
                Ok(ColorDef(rgb))
            }
        }
        d.deserialize_any(V)
    }
}

/// A key that is there, whatever its value: an empty value is read as the
/// type's empty mapping (all defaults) rather than as no key at all.
pub(super) fn present<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    d: D,
) -> Result<Option<T>, D::Error> {
    T::deserialize(d).map(Some)
}

/// `#rrggbb` or `#rgb`, sRGB-encoded, to linear RGB.
pub(super) fn parse_hex_color(s: &str) -> Option<[f64; 3]> {
    let hex = s.strip_prefix('#')?;
    if !hex.chars().all(|c| c.is_ascii_hexdigit()) {
        return None;
    }
    let digits: Vec<u8> = match hex.len() {
        6 => (0..3)
            .map(|i| u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).ok())
            .collect::<Option<_>>()?,
        3 => hex
            .chars()
            .map(|c| c.to_digit(16).map(|d| (d * 17) as u8))
            .collect::<Option<_>>()?,
        _ => return None,
    };
    Some([0, 1, 2].map(|i| crate::math::srgb_to_linear(f64::from(digits[i]) / 255.0)))
}

/// Exactly `N` numbers in a list, such as a vector `[x, y, z]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Numbers<const N: usize>(pub [f64; N]);

impl<'de, const N: usize> Deserialize<'de> for Numbers<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_tuple(N, NumbersVisitor::<N>)
    }
}

struct NumbersVisitor<const N: usize>;

impl<const N: usize> NumbersVisitor<N> {
    fn describe() -> &'static str {
        match N {
            3 => "a vector of 3 numbers [x, y, z]",
            4 => "a plane equation of 4 numbers [A, B, C, D]",
            16 => "a 4x4 matrix of 16 numbers, row by row",
            _ => "a list of numbers",
        }
    }
}

impl<'de, const N: usize> Visitor<'de> for NumbersVisitor<N> {
    type Value = Numbers<N>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(Self::describe())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Numbers<N>, A::Error> {
        let mut out = [0.0; N];
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = seq.next_element::<Number>()?.map(|n| n.0).ok_or_else(|| {
                de::Error::custom(format!(
                    "expected {}, found a list of {i}",
                    Self::describe()
                ))
            })?;
        }
        if let Some(extra) = seq.size_hint().filter(|n| *n > 0) {
            return Err(de::Error::custom(format!(
                "expected {}, found a list of {}",
                Self::describe(),
                N + extra
            )));
        }
        Ok(Numbers(out))
    }
}

/// A number (integers are accepted where a real is expected).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Number(pub f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Number;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Number, E> {
                Ok(Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

/// A whole number that is not negative.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Count(pub u32);

impl<'de> Deserialize<'de> for Count {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Count;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "a whole number from 0 to {}", u32::MAX)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Count, E> {
                u32::try_from(v)
                    .map(Count)
                    .map_err(|_| E::invalid_value(de::Unexpected::Signed(v), &self))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Count, E> {
                u32::try_from(v)
                    .map(Count)
                    .map_err(|_| E::invalid_value(de::Unexpected::Unsigned(v), &self))
            }
        }
        d.deserialize_any(V)
    }
}

/// A mesh's `smooth`: `true`, `false`, or a crease angle in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SmoothDef {
    Switch(bool),
    Crease(f64),
}

impl<'de> Deserialize<'de> for SmoothDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = SmoothDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("true, false or a crease angle in degrees")
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<SmoothDef, E> {
                Ok(SmoothDef::Switch(v))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<SmoothDef, E> {
                Ok(SmoothDef::Crease(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<SmoothDef, E> {
                Ok(SmoothDef::Crease(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<SmoothDef, E> {
                Ok(SmoothDef::Crease(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}
