//! The textures of a glTF file's materials, as patterns for [`Textures`].
//!
//! A texture is its image with its sampler (`magFilter` NEAREST reads the
//! nearest texel, anything else is bilinear with mip-maps; `wrapS` and
//! `wrapT` repeat, clamp or mirror) and the `KHR_texture_transform` of the
//! reference, looked up by the mesh's `TEXCOORD_0`. Images come from `data:`
//! URIs, buffer views (a `.glb`'s binary chunk) or files in the model's
//! folder tree (percent-decoded, read as buffers are); each is read once and
//! decoded once for each encoding it is used with (sRGB for colours, linear
//! for data), its size bounded by `--max-texture-pixels`. Its format is
//! told by its first bytes, else by its MIME type or file extension.

use super::gltf_checks::Buffer;
use super::{ModelOptions, decode_texture, read_reference, sniff_kind};
use crate::input::FileId;
use crate::material::{NormalMap, Textures};
use crate::math::Rgb;
use crate::text::{NAME_CHARS, for_terminal};
use crate::texture::{
    Encoding, Filter, ImageMap, Mapping, MetalRough, Paints, Pattern, PatternKind, PhongInput,
    Texture, Wrap,
};
use base64::Engine as _;
use gltf::json::validation::Checked;
use gltf::texture::{MagFilter, WrappingMode};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What is wrong, and where: the key of the value in the file (safe to
/// print once escaped) and the message.
pub(super) type Fault = (String, String);

/// An image's encoded bytes, the kind its MIME type or file name says, and
/// where they came from, for messages.
type Encoded = (Arc<Vec<u8>>, Option<String>, String);

/// The images of a file as its materials use them: read and decoded on
/// first use, kept for the next.
pub(super) struct Images<'a> {
    path: &'a Path,
    root: &'a gltf::json::Root,
    buffers: &'a [Buffer],
    options: &'a ModelOptions,
    /// The encoded bytes of each image read, by index.
    encoded: HashMap<usize, Encoded>,
    /// The files read, by identity: images naming one file share its bytes.
    by_id: HashMap<FileId, Arc<Vec<u8>>>,
    /// Each image decoded, by index and whether it was read as sRGB.
    decoded: HashMap<(usize, bool), Arc<Texture>>,
    /// The files read for images, each once.
    pub files: Vec<PathBuf>,
}

/// A reference to a texture: where the file makes it, the texture, the set
/// of texture coordinates it asks for and its `KHR_texture_transform`.
pub(super) struct TextureRef {
    key: String,
    texture: usize,
    tex_coord: u32,
    transform: Option<UvTransform>,
}

/// `KHR_texture_transform` as the file gives it.
struct UvTransform {
    offset: [f64; 2],
    rotation: f64,
    scale: [f64; 2],
    tex_coord: Option<u32>,
}

impl UvTransform {
    /// The affine map of image coordinates (s, t) that the extension
    /// defines: translation × rotation × scale, the rotation turning the
    /// coordinates counter-clockwise as seen with t down (the matrix
    /// implementations and the sample models agree on).
    fn matrix(&self) -> [f64; 6] {
        let (sin, cos) = self.rotation.sin_cos();
        let ([ox, oy], [sx, sy]) = (self.offset, self.scale);
        [cos * sx, sin * sy, ox, -sin * sx, cos * sy, oy]
    }
}

impl TextureRef {
    /// A texture reference (`textureInfo`) at `key`.
    pub(super) fn from_info(key: String, info: &gltf::texture::Info) -> Result<Self, Fault> {
        let transform = info.texture_transform().map(|t| UvTransform {
            offset: t.offset().map(f64::from),
            rotation: f64::from(t.rotation()),
            scale: t.scale().map(f64::from),
            tex_coord: t.tex_coord(),
        });
        TextureRef {
            key,
            texture: info.texture().index(),
            tex_coord: info.tex_coord(),
            transform,
        }
        .checked()
    }

    /// A normal texture's reference at `key` (the crate leaves its
    /// `KHR_texture_transform` as JSON).
    pub(super) fn from_normal(
        key: String,
        info: &gltf::material::NormalTexture,
    ) -> Result<Self, Fault> {
        let transform = match info.extension_value(TRANSFORM) {
            Some(value) => Some(
                transform_from_json(value)
                    .map_err(|m| (format!("{key}.extensions.{TRANSFORM}"), m))?,
            ),
            None => None,
        };
        TextureRef {
            key,
            texture: info.texture().index(),
            tex_coord: info.tex_coord(),
            transform,
        }
        .checked()
    }

    /// The reference, if its transform's numbers are finite.
    fn checked(self) -> Result<Self, Fault> {
        if let Some(t) = &self.transform {
            let numbers = [t.offset[0], t.offset[1], t.rotation, t.scale[0], t.scale[1]];
            if !numbers.iter().all(|v| v.is_finite()) {
                return Err((
                    format!("{}.extensions.{TRANSFORM}", self.key),
                    "offset, rotation and scale must be finite numbers".into(),
                ));
            }
        }
        Ok(self)
    }

    /// The set of texture coordinates asked for (the transform's overrides
    /// the reference's).
    fn set(&self) -> u32 {
        self.transform
            .as_ref()
            .and_then(|t| t.tex_coord)
            .unwrap_or(self.tex_coord)
    }
}

const TRANSFORM: &str = "KHR_texture_transform";

/// `KHR_texture_transform` from its JSON object, defaults filled in.
fn transform_from_json(value: &gltf::json::Value) -> Result<UvTransform, String> {
    let bad = || {
        "expected an object of `offset` and `scale` (2 numbers each), `rotation` (a number) \
         and `texCoord` (a whole number)"
            .to_owned()
    };
    let object = value.as_object().ok_or_else(bad)?;
    let pair = |name: &str, default: [f64; 2]| -> Result<[f64; 2], String> {
        match object.get(name) {
            None => Ok(default),
            Some(v) => match v
                .as_array()
                .map(|a| a.iter().map(|x| x.as_f64()).collect::<Option<Vec<f64>>>())
            {
                Some(Some(numbers)) => <[f64; 2]>::try_from(numbers).map_err(|_| bad()),
                _ => Err(bad()),
            },
        }
    };
    let rotation = match object.get("rotation") {
        None => 0.0,
        Some(v) => v.as_f64().ok_or_else(bad)?,
    };
    let tex_coord = match object.get("texCoord") {
        None => None,
        Some(v) => Some(
            v.as_u64()
                .and_then(|n| u32::try_from(n).ok())
                .ok_or_else(bad)?,
        ),
    };
    Ok(UvTransform {
        offset: pair("offset", [0.0, 0.0])?,
        rotation,
        scale: pair("scale", [1.0, 1.0])?,
        tex_coord,
    })
}

impl<'a> Images<'a> {
    /// The images of `gltf`, read from `buffers` or beside the file at
    /// `path` as `options` allow.
    pub(super) fn new(
        path: &'a Path,
        gltf: &'a gltf::Gltf,
        buffers: &'a [Buffer],
        options: &'a ModelOptions,
    ) -> Self {
        Images {
            path,
            root: gltf.document.as_json(),
            buffers,
            options,
            encoded: HashMap::new(),
            by_id: HashMap::new(),
            decoded: HashMap::new(),
            files: Vec::new(),
        }
    }

    /// The texture `at` names, placed by the surface's texture coordinates,
    /// its image decoded as `encoding` says; a set of texture coordinates
    /// other than 0 gets a note (and set 0 is read).
    pub(super) fn map(
        &mut self,
        at: &TextureRef,
        encoding: Encoding,
        file: &str,
        notes: &mut Vec<String>,
    ) -> Result<ImageMap, Fault> {
        if at.set() != 0 {
            notes.push(format!(
                "{file}: {}: reads texture coordinates {}; only TEXCOORD_0 is read, and used \
                 instead",
                at.key,
                at.set()
            ));
        }
        // Checked when the file was opened: the texture, its sampler and its
        // image exist.
        let texture = self.root.textures.get(at.texture).ok_or_else(|| {
            (
                format!("{}.index", at.key),
                format!("texture {} does not exist", at.texture),
            )
        })?;
        let image = texture.source.value();
        let picture = self.texture(image, encoding, &at.key)?;
        let mut map = ImageMap::new(picture, Mapping::Uv);
        if let Some(sampler) = texture
            .sampler
            .and_then(|s| self.root.samplers.get(s.value()))
        {
            if let Some(Checked::Valid(MagFilter::Nearest)) = sampler.mag_filter {
                map.filter = Filter::Nearest;
            }
            map.wrap = [wrap(&sampler.wrap_s), wrap(&sampler.wrap_t)];
        }
        map.uv_transform = at.transform.as_ref().map(UvTransform::matrix);
        Ok(map)
    }

    /// Image `image` decoded as `encoding` says, once; `used_by` is the key
    /// of the reference, for messages.
    fn texture(
        &mut self,
        image: usize,
        encoding: Encoding,
        used_by: &str,
    ) -> Result<Arc<Texture>, Fault> {
        let key = (image, encoding == Encoding::Srgb);
        if let Some(texture) = self.decoded.get(&key) {
            return Ok(texture.clone());
        }
        let fault = |m: String| {
            (
                format!("images[{image}]"),
                format!("the picture of {used_by}: {m}"),
            )
        };
        let (bytes, declared, source) = self.encoded(image).map_err(fault)?;
        let kind = sniff_kind(&bytes)
            .map(str::to_owned)
            .or(declared)
            .ok_or_else(|| fault(format!("{source} is not a PNG, JPEG or OpenEXR picture")))?;
        let texture = decode_texture(&bytes, &kind, encoding, self.options.max_texture_pixels)
            .map_err(|m| fault(format!("{source}: {m}")))?;
        let texture = Arc::new(texture);
        self.decoded.insert(key, texture.clone());
        Ok(texture)
    }

    /// The encoded bytes of image `image` (read once), the kind its MIME
    /// type or file extension says, and where they came from (for
    /// messages).
    fn encoded(&mut self, image: usize) -> Result<Encoded, String> {
        if let Some(known) = self.encoded.get(&image) {
            return Ok(known.clone());
        }
        let read = self.read_encoded(image)?;
        self.encoded.insert(image, read.clone());
        Ok(read)
    }

    /// What [`Images::encoded`] returns, read.
    fn read_encoded(&mut self, image: usize) -> Result<Encoded, String> {
        let json = self
            .root
            .images
            .get(image)
            .ok_or_else(|| format!("image {image} does not exist"))?;
        let mime = json.mime_type.as_ref().map(|m| m.0.clone());
        if let Some(view) = json.buffer_view {
            let bytes = self.in_view(view.value())?;
            return Ok((
                Arc::new(bytes),
                mime,
                format!("buffer view {}", view.value()),
            ));
        }
        let Some(uri) = &json.uri else {
            return Err("the image has neither a `uri` nor a `bufferView`".into());
        };
        if let Some(data) = uri.strip_prefix("data:") {
            let (media, encoded) = data
                .split_once(";base64,")
                .ok_or_else(|| "a data URI must be base64".to_owned())?;
            let bytes = base64::engine::general_purpose::STANDARD
                .decode(encoded)
                .map_err(|e| format!("its data URI holds bad base64 data: {e}"))?;
            let kind = mime.or_else(|| (!media.is_empty()).then(|| media.to_owned()));
            return Ok((Arc::new(bytes), kind, "its data URI".into()));
        }
        // A URI, so `%20` stands for a space and so on: decoded first.
        let decoded = percent_encoding::percent_decode_str(uri)
            .decode_utf8_lossy()
            .into_owned();
        let extension = Path::new(&decoded)
            .extension()
            .map(|e| e.to_string_lossy().into_owned());
        let (bytes, shown) = self.file(&decoded)?;
        Ok((bytes, mime.or(extension), shown))
    }

    /// The bytes of buffer view `view`.
    fn in_view(&self, view: usize) -> Result<Vec<u8>, String> {
        let json = self
            .root
            .buffer_views
            .get(view)
            .ok_or_else(|| format!("buffer view {view} does not exist"))?;
        let buffer = self
            .buffers
            .get(json.buffer.value())
            .ok_or_else(|| format!("buffer view {view} names a buffer the file lacks"))?;
        let start = json.byte_offset.map_or(0, |o| o.0);
        let end = start.checked_add(json.byte_length.0);
        let range = end
            .and_then(|end| Some(usize::try_from(start).ok()?..usize::try_from(end).ok()?))
            .and_then(|r| buffer.get(r))
            .ok_or_else(|| {
                format!(
                    "buffer view {view} runs from byte {start} for {} bytes, past the end of \
                     buffer {} ({} bytes)",
                    json.byte_length.0,
                    json.buffer.value(),
                    buffer.len()
                )
            })?;
        Ok(range.to_vec())
    }

    /// The bytes of the file `reference` names beside the model (a file
    /// read before under another name is not read again), and its name in
    /// messages: `reference` (tried path).
    fn file(&mut self, reference: &str) -> Result<(Arc<Vec<u8>>, String), String> {
        let file = read_reference(self.path, reference, self.options, |id| {
            self.by_id.contains_key(id)
        })?;
        let shown = format!(
            "`{}` (tried {})",
            for_terminal(reference, NAME_CHARS),
            for_terminal(&file.shown.display().to_string(), 1024)
        );
        if let Some(known) = file.id.as_ref().and_then(|id| self.by_id.get(id)) {
            return Ok((known.clone(), shown));
        }
        let bytes = Arc::new(file.bytes);
        if let Some(id) = file.id {
            self.by_id.insert(id, bytes.clone());
        }
        self.files.push(file.shown);
        Ok((bytes, shown))
    }
}

/// A sampler's wrapping mode on one axis.
fn wrap(mode: &Checked<WrappingMode>) -> Wrap {
    match mode {
        Checked::Valid(WrappingMode::ClampToEdge) => Wrap::Clamp,
        Checked::Valid(WrappingMode::MirroredRepeat) => Wrap::Mirror,
        _ => Wrap::Repeat,
    }
}

/// The constant values of a glTF material that its textures multiply.
pub(super) struct Factors {
    /// The base colour factor's red, green and blue.
    pub base: Rgb,
    /// The metallic factor.
    pub metallic: f64,
    /// The roughness factor.
    pub roughness: f64,
    /// The emissive factor.
    pub emission: Rgb,
}

/// The textures of material `m` (whose key is `at`) as patterns, or `None`
/// if it has none that strahl uses; what it does not use gets a note.
pub(super) fn material_textures(
    m: &gltf::Material,
    at: &str,
    factors: &Factors,
    images: &mut Images,
    file: &str,
    notes: &mut Vec<String>,
) -> Result<Option<Textures>, Fault> {
    let key = |k: &str| format!("{at}.{k}");
    let pbr = m.pbr_metallic_roughness();
    let mut map = |info: Option<gltf::texture::Info>, k: &str, encoding| {
        info.map(|info| {
            let at = TextureRef::from_info(key(k), &info)?;
            images.map(&at, encoding, file, notes)
        })
        .transpose()
    };
    let base = map(
        pbr.base_color_texture(),
        "pbrMetallicRoughness.baseColorTexture",
        Encoding::Srgb,
    )?
    .map(|image| ImageMap {
        factor: factors.base,
        ..image
    });
    let channels = map(
        pbr.metallic_roughness_texture(),
        "pbrMetallicRoughness.metallicRoughnessTexture",
        Encoding::Linear,
    )?;
    let emission =
        map(m.emissive_texture(), "emissiveTexture", Encoding::Srgb)?.map(|image| ImageMap {
            factor: factors.emission,
            ..image
        });
    let normal_map = match m.normal_texture() {
        Some(info) => Some(normal_map(
            &info,
            &key("normalTexture"),
            images,
            file,
            notes,
        )?),
        None => None,
    };
    note_unused(m, base.is_some(), file, notes);
    let mut textures = Textures {
        color: base.clone().map(image_pattern),
        emission: emission.map(image_pattern),
        normal_map,
        ..Textures::default()
    };
    // The metallic-roughness rule per texel: the specular colour follows a
    // base colour texture wherever the surface is metallic at all.
    if channels.is_some() || base.is_some() && factors.metallic > 0.0 {
        let rule = |input| {
            Pattern::new(
                PatternKind::MetalRough(MetalRough {
                    input,
                    metallic: factors.metallic,
                    roughness: factors.roughness,
                    channels: channels.clone(),
                    base: base.clone(),
                    base_color: factors.base,
                }),
                Paints::Own,
            )
        };
        textures.specular = Some(rule(PhongInput::Specular));
        if channels.is_some() {
            textures.diffuse = Some(rule(PhongInput::Diffuse));
            textures.reflective = Some(rule(PhongInput::Reflective));
        }
    }
    Ok((!textures.is_empty()).then_some(textures))
}

/// An image as a pattern of its own colours.
fn image_pattern(image: ImageMap) -> Pattern {
    Pattern::new(PatternKind::Image(image), Paints::Own)
}

/// A material's normal texture (read as linear values) with its scale.
fn normal_map(
    info: &gltf::material::NormalTexture,
    key: &str,
    images: &mut Images,
    file: &str,
    notes: &mut Vec<String>,
) -> Result<NormalMap, Fault> {
    let scale = f64::from(info.scale());
    if !scale.is_finite() {
        return Err((
            format!("{key}.scale"),
            format!("expected a finite number, found {scale}"),
        ));
    }
    let at = TextureRef::from_normal(key.to_owned(), info)?;
    let map = images.map(&at, Encoding::Linear, file, notes)?;
    Ok(NormalMap { map, scale })
}

/// Notes for what a material's textures ask that strahl does not do.
fn note_unused(m: &gltf::Material, has_base: bool, file: &str, notes: &mut Vec<String>) {
    let name = for_terminal(m.name().unwrap_or("unnamed"), NAME_CHARS);
    let mut unused = Vec::new();
    if m.occlusion_texture().is_some() {
        unused.push("its occlusion texture");
    }
    if m.transmission()
        .is_some_and(|t| t.transmission_texture().is_some())
    {
        unused.push("its transmission texture");
    }
    match m.alpha_mode() {
        gltf::material::AlphaMode::Mask => unused.push("its alpha mask (it is drawn opaque)"),
        gltf::material::AlphaMode::Blend if has_base => {
            unused.push("the base colour texture's alpha (the factor's alpha is)");
        }
        _ => {}
    }
    if !unused.is_empty() {
        notes.push(format!(
            "{file}: material {name}: {} not used",
            join_and(&unused)
        ));
    }
}

/// `a`, `a and b`, `a, b and c`.
fn join_and(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => (*one).to_owned(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_texture_transform_matches_the_extension_examples() {
        let apply =
            |m: [f64; 6], s: f64, t: f64| (m[0] * s + m[1] * t + m[2], m[3] * s + m[4] * t + m[5]);
        // The extension's first example: the lower left quadrant, turned a
        // quarter clockwise.
        let quarter = UvTransform {
            offset: [0.0, 1.0],
            rotation: std::f64::consts::FRAC_PI_2,
            scale: [0.5, 0.5],
            tex_coord: None,
        };
        let m = quarter.matrix();
        for ((s, t), (expect_s, expect_t)) in [
            ((0.0, 0.0), (0.0, 1.0)),
            ((1.0, 0.0), (0.0, 0.5)),
            ((0.0, 1.0), (0.5, 1.0)),
            ((1.0, 1.0), (0.5, 0.5)),
        ] {
            let (a, b) = apply(m, s, t);
            assert!(
                (a - expect_s).abs() < 1e-12 && (b - expect_t).abs() < 1e-12,
                "{s} {t}"
            );
        }
        // The second: t turned upside down.
        let flip = UvTransform {
            offset: [0.0, 1.0],
            rotation: 0.0,
            scale: [1.0, -1.0],
            tex_coord: None,
        };
        assert_eq!(apply(flip.matrix(), 0.25, 0.25), (0.25, 0.75));
    }

    #[test]
    fn a_transform_in_json_takes_defaults_and_refuses_other_shapes() {
        let value: gltf::json::Value =
            gltf::json::deserialize::from_str(r#"{"scale": [2, 3], "texCoord": 1}"#)
                .unwrap_or_else(|e| panic!("{e}"));
        let t = transform_from_json(&value).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (t.offset, t.rotation, t.scale, t.tex_coord),
            ([0.0; 2], 0.0, [2.0, 3.0], Some(1))
        );
        for bad in [
            r#"[1]"#,
            r#"{"offset": [1]}"#,
            r#"{"rotation": "x"}"#,
            r#"{"texCoord": -1}"#,
        ] {
            let value: gltf::json::Value =
                gltf::json::deserialize::from_str(bad).unwrap_or_else(|e| panic!("{e}"));
            assert!(transform_from_json(&value).is_err(), "{bad}");
        }
    }

    #[test]
    fn lists_read_as_prose() {
        assert_eq!(join_and(&["a"]), "a");
        assert_eq!(join_and(&["a", "b", "c"]), "a, b and c");
    }
}
