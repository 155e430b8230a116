//! Checks on a glTF file that the `gltf` crate leaves to its caller. The
//! crate trusts a few things the format requires and panics where a
//! malformed file breaks them: an accessor index out of range inside its own
//! validation, a buffer view's stride shorter than the elements read through
//! it, index types the format does not allow. Each check here turns such a
//! file into an error that names the element, before the crate looks; the
//! references to textures, samplers and images are checked here too, so
//! that an index out of range is named by its key.

use super::{ModelError, Place};
use crate::text::{NAME_CHARS, for_terminal};
use gltf::accessor::{DataType, Dimensions};
use gltf::json::validation::Validate;
use std::path::Path;

/// Parses and validates the glTF (or GLB) file at `path`, whose bytes are
/// `bytes`.
pub(super) fn open(path: &Path, bytes: &[u8]) -> Result<gltf::Gltf, ModelError> {
    let invalid = |m: String| {
        ModelError::new(
            path,
            None,
            format!("not a valid glTF file: {}", for_terminal(&m, 1000)),
        )
    };
    // A .glb that is not binary glTF would otherwise be read as JSON, and
    // refused with a message about JSON syntax.
    let glb = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    if glb && !bytes.starts_with(b"glTF") {
        return Err(invalid(
            "a .glb file starts with the bytes `glTF`, and this one does not".into(),
        ));
    }
    if bytes.starts_with(b"glTF") {
        check_glb_length(bytes).map_err(invalid)?;
    }
    let gltf = gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| match &e {
        gltf::Error::Io(io) | gltf::Error::Binary(gltf::binary::Error::Io(io))
            if io.kind() == std::io::ErrorKind::UnexpectedEof =>
        {
            invalid(SHORT_GLB.into())
        }
        gltf::Error::Binary(
            gltf::binary::Error::Length { .. } | gltf::binary::Error::ChunkLength { .. },
        ) => invalid(SHORT_GLB.into()),
        _ => invalid(e.to_string()),
    })?;
    let root = gltf.document.as_json();
    if !root.asset.version.starts_with("2.") {
        return Err(invalid(format!(
            "asset.version is {:?}; strahl reads glTF 2.0",
            root.asset.version
        )));
    }
    check_required_extensions(path, root)?;
    check_attribute_accessors_exist(root).map_err(invalid)?;
    check_texture_references(root)
        .map_err(|(key, message)| ModelError::new(path, Some(Place::Key(key)), message))?;
    let mut errors = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |at, error| {
        let at = at().to_string();
        // The crate does not know this extension, but strahl reads it
        // (`quantized`).
        let read_here = root
            .extensions_required
            .iter()
            .enumerate()
            .any(|(k, name)| {
                // The crate's path names the entry and its value.
                name == QUANTIZATION && at.starts_with(&format!("extensionsRequired[{k}]"))
            });
        if !read_here {
            errors.push(format!("{at}: {error}"));
        }
    });
    if let Some(first) = errors.first() {
        let more = match errors.len() {
            1 => String::new(),
            n => format!(" (and {} more)", n - 1),
        };
        return Err(invalid(format!("{first}{more}")));
    }
    Ok(gltf)
}

const SHORT_GLB: &str = "the file ends before its header and chunks say it does";

/// Checks the length a GLB header states against the bytes there are, and
/// that it leaves room for a chunk (the `gltf` crate subtracts the header's
/// size from it without looking).
fn check_glb_length(bytes: &[u8]) -> Result<(), String> {
    let Some(stated) = bytes.get(8..12) else {
        return Err(SHORT_GLB.into());
    };
    let stated = u64::from(u32::from_le_bytes([
        stated[0], stated[1], stated[2], stated[3],
    ]));
    if stated > bytes.len() as u64 {
        return Err(format!(
            "its header says it has {stated} bytes, but it has {}; {SHORT_GLB}",
            bytes.len()
        ));
    }
    if stated < 20 {
        return Err(format!(
            "its header says it has {stated} bytes, too few for the header and a chunk"
        ));
    }
    Ok(())
}

/// The glTF extension that lets positions and normals be stored as integers.
const QUANTIZATION: &str = "KHR_mesh_quantization";

/// Whether the file uses `KHR_mesh_quantization`, which allows positions and
/// normals of integer types.
pub(super) fn quantized(gltf: &gltf::Gltf) -> bool {
    gltf.extensions_used().any(|e| e == QUANTIZATION)
}

/// The extensions strahl reads, which a file may require: those the `gltf`
/// crate is built with (Cargo.toml's features) and [`QUANTIZATION`].
const READ_EXTENSIONS: [&str; 5] = [
    "KHR_lights_punctual",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_texture_transform",
    QUANTIZATION,
];

/// What a required extension strahl does not read does to the file, and
/// what to export instead, for the extensions exporters commonly require.
fn unread_extension(name: &str) -> Option<(&'static str, &'static str)> {
    Some(match name {
        "KHR_draco_mesh_compression" => (
            "its meshes are compressed",
            "export without Draco compression",
        ),
        "EXT_meshopt_compression" => (
            "its buffers are compressed",
            "export without meshopt compression",
        ),
        "KHR_texture_basisu" => (
            "its textures are KTX2 (Basis Universal) pictures",
            "export with PNG or JPEG textures",
        ),
        "EXT_texture_webp" | "EXT_texture_avif" | "MSFT_texture_dds" => (
            "its textures are pictures strahl does not decode",
            "export with PNG or JPEG textures",
        ),
        "KHR_materials_pbrSpecularGlossiness" => (
            "its materials are specular-glossiness ones",
            "export metallic-roughness materials",
        ),
        "EXT_mesh_gpu_instancing" => (
            "its meshes are placed by the extension",
            "export without GPU instancing",
        ),
        _ => return None,
    })
}

/// What to do about a required extension strahl knows nothing of.
const UNKNOWN_EXTENSION: &str = "export without it, or with it optional (in `extensionsUsed` only)";

/// Refuses a file that requires (`extensionsRequired`) an extension strahl
/// does not read, naming each such extension and what to export instead:
/// the crate's own refusal says only "Unsupported extension", and calls the
/// file invalid, which it is not.
fn check_required_extensions(path: &Path, root: &gltf::json::Root) -> Result<(), ModelError> {
    let unread: Vec<(usize, &String)> = root
        .extensions_required
        .iter()
        .enumerate()
        .filter(|(_, name)| !READ_EXTENSIONS.contains(&name.as_str()))
        .collect();
    let Some(&(first, _)) = unread.first() else {
        return Ok(());
    };
    let shown = |name: &str| format!("`{}`", for_terminal(name, NAME_CHARS));
    let message = match unread.as_slice() {
        [(_, name)] => {
            let why = match unread_extension(name) {
                Some((effect, fix)) => format!(" ({effect}); {fix}"),
                None => format!("; {UNKNOWN_EXTENSION}"),
            };
            format!(
                "the file requires the extension {}, which strahl does not read{why}",
                shown(name)
            )
        }
        _ => {
            let each: Vec<String> = unread
                .iter()
                .map(|(_, name)| {
                    let why = match unread_extension(name) {
                        Some((effect, fix)) => format!("{effect}; {fix}"),
                        None => UNKNOWN_EXTENSION.to_owned(),
                    };
                    format!("{} ({why})", shown(name))
                })
                .collect();
            format!(
                "the file requires {} extensions that strahl does not read: {}",
                unread.len(),
                each.join(", ")
            )
        }
    };
    Err(ModelError::new(
        path,
        Some(Place::Key(format!("extensionsRequired[{first}]"))),
        message,
    ))
}

/// The crate's validation looks up each primitive's POSITION accessor without
/// checking its index; so every attribute's index is checked first.
fn check_attribute_accessors_exist(root: &gltf::json::Root) -> Result<(), String> {
    let count = root.accessors.len();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &primitive.attributes {
                if index.value() >= count {
                    let name = match semantic {
                        gltf::json::validation::Checked::Valid(s) => s.to_string(),
                        gltf::json::validation::Checked::Invalid => "an attribute".into(),
                    };
                    return Err(format!(
                        "meshes[{m}].primitives[{p}].attributes: {name} names accessor {}, \
                         but the file has {count}",
                        index.value()
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Checks that every texture a material names exists, and every sampler
/// and image a texture names, and every buffer view an image is in; the
/// first that does not is returned as its key and what is wrong.
fn check_texture_references(root: &gltf::json::Root) -> Result<(), (String, String)> {
    let missing = |key: String, what: &str, index: usize, count: usize| {
        Err((
            key,
            format!("{what} {index} does not exist, the file has {count}"),
        ))
    };
    for (m, material) in root.materials.iter().enumerate() {
        for (key, index) in material_textures(material) {
            if index >= root.textures.len() {
                let key = format!("materials[{m}].{key}.index");
                return missing(key, "texture", index, root.textures.len());
            }
        }
    }
    for (t, texture) in root.textures.iter().enumerate() {
        if let Some(sampler) = texture.sampler.map(|s| s.value())
            && sampler >= root.samplers.len()
        {
            let key = format!("textures[{t}].sampler");
            return missing(key, "sampler", sampler, root.samplers.len());
        }
        let source = texture.source.value();
        // The crate stands for a missing `source` by the largest index.
        if source == u32::MAX as usize {
            return Err((
                format!("textures[{t}]"),
                "the texture names no image (`source`)".into(),
            ));
        }
        if source >= root.images.len() {
            let key = format!("textures[{t}].source");
            return missing(key, "image", source, root.images.len());
        }
    }
    for (i, image) in root.images.iter().enumerate() {
        if let Some(view) = image.buffer_view.map(|v| v.value())
            && view >= root.buffer_views.len()
        {
            let key = format!("images[{i}].bufferView");
            return missing(key, "buffer view", view, root.buffer_views.len());
        }
    }
    Ok(())
}

/// The textures a material names, each with its key below the material and
/// the texture's index.
pub(super) fn material_textures(material: &gltf::json::Material) -> Vec<(&'static str, usize)> {
    let pbr = &material.pbr_metallic_roughness;
    let transmission = material
        .extensions
        .as_ref()
        .and_then(|e| e.transmission.as_ref())
        .and_then(|t| t.transmission_texture.as_ref());
    [
        (
            "pbrMetallicRoughness.baseColorTexture",
            pbr.base_color_texture.as_ref().map(|i| i.index.value()),
        ),
        (
            "pbrMetallicRoughness.metallicRoughnessTexture",
            pbr.metallic_roughness_texture
                .as_ref()
                .map(|i| i.index.value()),
        ),
        (
            "normalTexture",
            material.normal_texture.as_ref().map(|i| i.index.value()),
        ),
        (
            "occlusionTexture",
            material.occlusion_texture.as_ref().map(|i| i.index.value()),
        ),
        (
            "emissiveTexture",
            material.emissive_texture.as_ref().map(|i| i.index.value()),
        ),
        (
            "extensions.KHR_materials_transmission.transmissionTexture",
            transmission.map(|i| i.index.value()),
        ),
    ]
    .into_iter()
    .filter_map(|(key, index)| Some((key, index?)))
    .collect()
}

/// The bytes of one of a file's buffers, shared: buffers may name the same
/// file or binary chunk.
pub(super) type Buffer = std::sync::Arc<Vec<u8>>;

/// What an accessor is read as (by a mesh primitive or an animation
/// sampler), and the types the format allows for it.
#[derive(Clone, Copy)]
pub(super) enum Use {
    Positions,
    Normals,
    Indices,
    TexCoords,
    Tangents,
    /// Vertex colours, `COLOR_0`.
    Colors,
    /// An animation sampler's key times.
    KeyTimes,
    /// An animation sampler's translations.
    Translations,
    /// An animation sampler's rotations.
    Rotations,
    /// An animation sampler's scales.
    Scales,
}

impl Use {
    fn name(self) -> &'static str {
        match self {
            Use::Positions => "POSITION",
            Use::Normals => "NORMAL",
            Use::Indices => "indices",
            Use::TexCoords => "TEXCOORD_0",
            Use::Tangents => "TANGENT",
            Use::Colors => "COLOR_0",
            Use::KeyTimes => "key times",
            Use::Translations => "translations",
            Use::Rotations => "rotations",
            Use::Scales => "scales",
        }
    }

    /// Whether the format allows `accessor` for this use (with
    /// `KHR_mesh_quantization` if `quantized`).
    fn allows(self, accessor: &gltf::Accessor, quantized: bool) -> bool {
        use DataType::{F32, I8, I16, U8, U16, U32};
        let (data, vec3) = (
            accessor.data_type(),
            accessor.dimensions() == Dimensions::Vec3,
        );
        match self {
            Use::Positions => {
                vec3 && (data == F32 || quantized && matches!(data, I8 | U8 | I16 | U16))
            }
            Use::Normals => {
                vec3 && (data == F32
                    || quantized && accessor.normalized() && matches!(data, I8 | I16))
            }
            Use::Indices => {
                accessor.dimensions() == Dimensions::Scalar && matches!(data, U8 | U16 | U32)
            }
            // Floats or normalized unsigned bytes and shorts; quantized,
            // also signed ones and integers as they are.
            Use::TexCoords => {
                accessor.dimensions() == Dimensions::Vec2
                    && (data == F32
                        || accessor.normalized() && matches!(data, U8 | U16)
                        || quantized && matches!(data, I8 | U8 | I16 | U16))
            }
            Use::Tangents => {
                accessor.dimensions() == Dimensions::Vec4
                    && (data == F32
                        || quantized && accessor.normalized() && matches!(data, I8 | I16))
            }
            // RGB or RGBA: floats, or normalized unsigned bytes and shorts.
            Use::Colors => {
                matches!(accessor.dimensions(), Dimensions::Vec3 | Dimensions::Vec4)
                    && (data == F32 || accessor.normalized() && matches!(data, U8 | U16))
            }
            Use::KeyTimes => accessor.dimensions() == Dimensions::Scalar && data == F32,
            Use::Translations | Use::Scales => vec3 && data == F32,
            // Floats, or normalized integers of 8 or 16 bits.
            Use::Rotations => {
                accessor.dimensions() == Dimensions::Vec4
                    && (data == F32 || accessor.normalized() && matches!(data, I8 | U8 | I16 | U16))
            }
        }
    }
}

/// Checks that `accessor`, read as `what`, has a type the format allows there
/// and lies within its buffer view, and the view within its buffer (of which
/// `buffers` holds the bytes, by index). A sparse accessor's indices and
/// values are checked the same way, and its indices as the format requires
/// (rising, each below the count), since the crate's reader would pass over
/// others without a word.
pub(super) fn check_accessor(
    accessor: &gltf::Accessor,
    what: Use,
    buffers: &[Buffer],
    quantized: bool,
) -> Result<(), String> {
    let (i, name) = (accessor.index(), what.name());
    if !what.allows(accessor, quantized) {
        return Err(format!(
            "accessor {i} ({name}) holds {:?} {:?} values, which the format does not allow there",
            accessor.dimensions(),
            accessor.data_type()
        ));
    }
    let element = accessor.size();
    let place = format!("accessor {i} ({name})");
    // The format asks for at least one; the crate's reader counts back from
    // the last element, which with none is an overflow.
    if accessor.count() == 0 {
        return Err(format!(
            "{place} has no elements; the format asks for at least one"
        ));
    }
    match accessor.view() {
        Some(view) => check_span(
            &place,
            accessor.count(),
            element,
            accessor.offset(),
            &view,
            buffers,
        )?,
        // Only a sparse accessor may leave its view out (its base is zeros).
        None if accessor.sparse().is_none() => {
            return Err(format!("{place} has no buffer view"));
        }
        // Its elements are zeros the file does not hold (but for the sparse
        // ones): no more of them than its buffers could hold, so that a
        // few bytes cannot stand for gigabytes.
        None => {
            // Buffers that share their bytes (the GLB chunk, one file named
            // twice) count once.
            let mut distinct: Vec<&Buffer> = buffers.iter().collect();
            distinct.sort_by_key(|b| std::sync::Arc::as_ptr(b).addr());
            distinct.dedup_by(|a, b| std::sync::Arc::ptr_eq(a, b));
            let held: usize = distinct.iter().map(|b| b.len()).sum();
            if accessor
                .count()
                .checked_mul(element)
                .is_none_or(|bytes| bytes > held)
            {
                return Err(format!(
                    "{place} has {} elements of {element} bytes and no buffer view (zeros but \
                     for its sparse ones), more than the file's buffers hold ({held} bytes)",
                    accessor.count()
                ));
            }
        }
    }
    let Some(sparse) = accessor.sparse() else {
        return Ok(());
    };
    let count = sparse.count();
    if count == 0 || count > accessor.count() {
        return Err(format!(
            "{place} replaces {count} of its {} elements sparsely; the format asks for 1 to {}",
            accessor.count(),
            accessor.count()
        ));
    }
    let (indices, values) = (sparse.indices(), sparse.values());
    let index_size = indices.index_type().size();
    let index_view = indices.view();
    check_span(
        &format!("{place}: its sparse indices"),
        count,
        index_size,
        indices.offset(),
        &index_view,
        buffers,
    )?;
    check_span(
        &format!("{place}: its sparse values"),
        count,
        element,
        values.offset(),
        &values.view(),
        buffers,
    )?;
    // In range by the checks just made.
    let bytes = &buffers[index_view.buffer().index()];
    let stride = index_view.stride().unwrap_or(index_size);
    let start = index_view.offset() + indices.offset();
    let mut previous = None;
    for k in 0..count {
        let at = start + k * stride;
        let mut word = [0u8; 4];
        word[..index_size].copy_from_slice(&bytes[at..at + index_size]);
        let index = u32::from_le_bytes(word) as usize;
        if index >= accessor.count() || previous.is_some_and(|p| index <= p) {
            return Err(format!(
                "{place}: sparse index {k} is {index}; the indices must rise, each below \
                 the accessor's {} elements",
                accessor.count()
            ));
        }
        previous = Some(index);
    }
    Ok(())
}

/// Checks that `count` elements of `element` bytes from byte `offset` of
/// `view` lie within it (spaced by its stride, which must hold an element),
/// and the view within its buffer.
fn check_span(
    place: &str,
    count: usize,
    element: usize,
    offset: usize,
    view: &gltf::buffer::View,
    buffers: &[Buffer],
) -> Result<(), String> {
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err(format!(
            "buffer view {} has a byteStride of {stride}, less than the {element} bytes of \
             an element of {place}",
            view.index()
        ));
    }
    let needed = match count {
        0 => Some(0),
        n => (n - 1)
            .checked_mul(stride)
            .and_then(|b| b.checked_add(element))
            .and_then(|b| b.checked_add(offset)),
    };
    if needed.is_none_or(|needed| needed > view.length()) {
        return Err(format!(
            "{place} has {count} elements from byte {offset}, more than buffer view {} \
             ({} bytes) holds",
            view.index(),
            view.length()
        ));
    }
    let buffer = view.buffer().index();
    let bytes = buffers.get(buffer).map_or(0, |b| b.len());
    if view
        .offset()
        .checked_add(view.length())
        .is_none_or(|end| end > bytes)
    {
        return Err(format!(
            "buffer view {} runs from byte {} for {} bytes, past the end of buffer {buffer} \
             ({bytes} bytes)",
            view.index(),
            view.offset(),
            view.length()
        ));
    }
    Ok(())
}
