//! Models made elsewhere: triangle meshes from OBJ (with its MTL), PLY and STL
//! files, whole glTF 2.0 scenes, heights from PNG and OpenEXR pictures, and
//! NFF, the scene format of Eric Haines' Standard Procedural Databases. The
//! only place that knows these formats; well-kept crates read them (tobj,
//! ply-rs, stl_io, gltf, image, exr) except NFF, whose grammar is a dozen
//! lines.

mod gltf_animation;
mod gltf_checks;
mod gltf_import;
mod gltf_meshes;
mod gltf_textures;
mod heights;
mod mtl;
mod nff;
mod obj;
mod ply;
mod ply_colours;
mod stl;
mod texture_file;
mod triangulate;
pub mod values;

pub use gltf_import::{GltfCamera, GltfMesh, GltfNode, GltfScene, load_gltf, load_gltf_with};
pub use heights::{Heights, load_heights, load_heights_with};
pub use nff::{NffObject, NffScene, load_nff};
pub use texture_file::{Decoded, decode_samples, decode_texture, sniff_kind};
pub use triangulate::triangulate;
pub use values::{ValueFault, check_light, check_material};

use crate::geometry::{Mesh, MeshReport, crease_normals};
use crate::input::{AllowedPaths, FileId};
use crate::material::Material;
use crate::math::{DVec2, DVec3};
use crate::text::{NAME_CHARS, escape, for_terminal};
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A model file that cannot be read, with the place in it where that applies.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelError {
    /// The file, as it was found (or the path that was tried).
    pub file: String,
    /// Where in the file, if the error has a place there.
    pub place: Option<Place>,
    /// What is wrong.
    pub message: String,
}

/// Where in a model file an error applies, as the formats' readers know it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Place {
    /// A line of a text file, counted from 1: `line 12`.
    Line(usize),
    /// One element of a kind, counted from 0: a PLY `vertex 3` or `face 12`,
    /// a glTF `node 4`.
    Element {
        /// What the element is.
        kind: &'static str,
        /// Its index among those of its kind.
        index: usize,
    },
    /// All the elements of one kind a PLY header declares, by their name
    /// (safe to print): `element vertex`.
    Elements(String),
    /// A primitive of a glTF mesh: `mesh 2 primitive 0`.
    Primitive {
        /// The mesh's index.
        mesh: usize,
        /// The primitive's index in the mesh.
        primitive: usize,
    },
    /// A value of a glTF file by its path in the JSON (safe to print):
    /// `materials[2].pbrMetallicRoughness.baseColorFactor`.
    Key(String),
}

impl Place {
    /// The same place with its text made safe to print and bounded.
    fn escaped(self) -> Self {
        match self {
            Place::Elements(name) => Place::Elements(escape(&name, MESSAGE_CHARS, false)),
            Place::Key(key) => Place::Key(escape(&key, MESSAGE_CHARS, false)),
            other => other,
        }
    }
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Line(line) => write!(f, "line {line}"),
            Place::Element { kind, index } => write!(f, "{kind} {index}"),
            Place::Elements(name) => write!(f, "element {name}"),
            Place::Primitive { mesh, primitive } => write!(f, "mesh {mesh} primitive {primitive}"),
            Place::Key(key) => f.write_str(key),
        }
    }
}

/// The most characters of a path or message in a model error: what a file
/// holds must not make a message run to megabytes or drive the terminal.
const PATH_CHARS: usize = 1024;
const MESSAGE_CHARS: usize = 4096;

impl ModelError {
    pub(crate) fn new(file: &Path, place: Option<Place>, message: impl Into<String>) -> Self {
        ModelError {
            file: escape(&file.display().to_string(), PATH_CHARS, false),
            place: place.map(Place::escaped),
            message: escape(&message.into(), MESSAGE_CHARS, false),
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.place {
            Some(place) => write!(f, "{}: {place}: {}", self.file, self.message),
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

impl std::error::Error for ModelError {}

/// How to shade a mesh whose file may or may not have vertex normals.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Smoothing {
    /// Use the file's normals if it has them, else shade flat.
    #[default]
    AsInFile,
    /// Use the file's normals if it has them, else smooth across edges no
    /// sharper than the angle and keep sharper ones sharp ("auto smooth",
    /// see [`crate::geometry::crease_normals`]).
    Crease(CreaseAngle),
    /// Use the file's normals, or compute them where it has none.
    Smooth,
    /// Shade with the facets' own normals.
    Flat,
}

impl Smoothing {
    /// What a mesh node gets when it leaves `smooth` out: auto smooth at 30°.
    pub const AUTO: Smoothing = Smoothing::Crease(CreaseAngle::DEFAULT);
}

/// A crease angle in degrees, in [0, 180]: edges whose faces' normals differ
/// by more stay sharp.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CreaseAngle(f64);

impl CreaseAngle {
    /// Blender's default for auto smooth.
    pub const DEFAULT: CreaseAngle = CreaseAngle(30.0);

    /// The angle of `degrees`, if it is a number in [0, 180].
    #[must_use]
    pub fn degrees(degrees: f64) -> Option<CreaseAngle> {
        // + 0.0 so that -0 and 0 are one key of the file cache.
        (0.0..=180.0)
            .contains(&degrees)
            .then_some(CreaseAngle(degrees + 0.0))
    }

    /// The angle in radians.
    #[must_use]
    pub fn radians(self) -> f64 {
        self.0.to_radians()
    }
}

impl Eq for CreaseAngle {}

impl std::hash::Hash for CreaseAngle {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.0.to_bits().hash(state);
    }
}

/// One mesh read from a file, with the material the file gives it, if any.
#[derive(Clone, Debug)]
pub struct LoadedMesh {
    /// The mesh's name in the file (or the file's name).
    pub name: String,
    /// The mesh.
    pub mesh: Arc<Mesh>,
    /// The file's material for it, mapped to Phong (see the formats' modules).
    pub material: Option<Material>,
    /// What was left out.
    pub report: MeshReport,
}

/// The meshes of a model file, and what the user should hear about the file
/// beyond each mesh's own report (a material library that could not be read,
/// say).
#[derive(Debug)]
pub struct MeshFile {
    /// The meshes, in the file's order.
    pub meshes: Vec<LoadedMesh>,
    /// Warnings about the file as a whole, each naming it.
    pub notes: Vec<String>,
    /// Those of `notes` about the file's materials (a material library
    /// that could not be read, a `usemtl` it lacks): moot where the scene
    /// sets the mesh's material.
    pub material_notes: Vec<String>,
    /// The other files its meshes were read from (an OBJ's material
    /// libraries), which a checkpoint's fingerprint covers too.
    pub also_read: Vec<PathBuf>,
}

/// The flag that raises the bound on the size of every file read.
pub const SIZE_FLAG: &str = "--max-scene-size";

/// How model files are read: the most bytes each file may have (the model
/// file and every file it names), and the folders beyond the model's own
/// folder tree that it may name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelOptions {
    /// The largest model file, material library or buffer read, in bytes
    /// (the scene file's bound, `--max-scene-size`).
    pub max_file_bytes: u64,
    /// The most pixels a texture may have (`--max-texture-pixels`).
    pub max_texture_pixels: u64,
    /// Folders opened to model files beyond their own (`--allow-path`).
    pub allowed: AllowedPaths,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            max_file_bytes: crate::limits::Limits::default().max_scene_bytes,
            max_texture_pixels: crate::limits::Limits::default().max_texture_pixels,
            allowed: AllowedPaths::default(),
        }
    }
}

/// Reads the meshes of an `.obj`, `.ply` or `.stl` file with the default
/// [`ModelOptions`].
pub fn load_meshes(path: &Path, smoothing: Smoothing) -> Result<MeshFile, ModelError> {
    load_meshes_with(path, smoothing, &ModelOptions::default())
}

/// Reads the meshes of an `.obj`, `.ply` or `.stl` file as `options` say.
pub fn load_meshes_with(
    path: &Path,
    smoothing: Smoothing,
    options: &ModelOptions,
) -> Result<MeshFile, ModelError> {
    let mut file = read_meshes(path, smoothing, options)?;
    let triangles: usize = file
        .meshes
        .iter()
        .map(|m| m.mesh.triangle_count() + m.report.skipped())
        .sum();
    if triangles == 0 {
        file.notes.push(format!(
            "{}: has no triangles; nothing of it is drawn",
            path.display()
        ));
    }
    Ok(file)
}

fn read_meshes(
    path: &Path,
    smoothing: Smoothing,
    options: &ModelOptions,
) -> Result<MeshFile, ModelError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let only_meshes = |meshes| MeshFile {
        meshes,
        notes: Vec::new(),
        material_notes: Vec::new(),
        also_read: Vec::new(),
    };
    match ext.as_str() {
        "obj" => obj::load(path, &read_model(path, options)?, smoothing, options),
        "ply" => ply::load(path, &read_model(path, options)?, smoothing).map(only_meshes),
        "stl" => stl::load(path, &read_model(path, options)?, smoothing).map(only_meshes),
        _ => Err(ModelError::new(
            path,
            None,
            format!(
                "unknown mesh format {ext:?}: expected .obj, .ply or .stl (for .gltf and .glb use `import`)"
            ),
        )),
    }
}

/// The bytes of the model file at `path`: a regular file (judged by the
/// opened handle, so a FIFO or a device cannot stand in for one) of at most
/// `options.max_file_bytes`, and not empty.
/// Reads a texture picture (`.png`, `.jpg`/`.jpeg` or `.exr`) as `options`
/// say, its samples read as `encoding` says (OpenEXR's are linear always).
pub fn load_texture(
    path: &Path,
    encoding: crate::texture::Encoding,
    options: &ModelOptions,
) -> Result<crate::texture::Texture, ModelError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if !matches!(ext.as_str(), "png" | "jpg" | "jpeg" | "exr") {
        return Err(ModelError::new(
            path,
            None,
            format!("unknown picture format {ext:?}: expected .png, .jpg, .jpeg or .exr"),
        ));
    }
    let bytes = read_model(path, options)?;
    let fail = |message| ModelError::new(path, None, message);
    let decoded =
        decode_samples(&bytes, &ext, encoding, options.max_texture_pixels).map_err(fail)?;
    // The file's bytes are let go before the mip-maps take their room.
    drop(bytes);
    decoded.into_texture().map_err(fail)
}

pub(crate) fn read_model(path: &Path, options: &ModelOptions) -> Result<Vec<u8>, ModelError> {
    let bytes = crate::input::read_bounded(path, options.max_file_bytes, SIZE_FLAG)
        .map_err(|e| ModelError::new(path, None, e.0))?;
    // An empty model file is a mistake (a failed export, say), whatever its
    // format; the formats' readers would only say that they ran out.
    if bytes.is_empty() {
        return Err(ModelError::new(path, None, "the file is empty"));
    }
    Ok(bytes)
}

/// A file that a model file names, read.
pub(crate) struct Reference {
    /// The path as the model names it, beside the model (for messages and
    /// [`MeshFile::also_read`]).
    pub shown: PathBuf,
    /// Its identity, so that a file named twice is read once.
    pub id: Option<FileId>,
    /// Its bytes.
    pub bytes: Vec<u8>,
}

/// Reads `reference`, a file named inside the model file at `model`: only
/// inside the model's folder tree or a folder `options` allows, a regular
/// file of at most `options.max_file_bytes`; one whose identity `known`
/// already holds is not read (its bytes are empty). The message of a refusal names
/// the reference and says nothing of the file it would be.
pub(crate) fn read_reference(
    model: &Path,
    reference: &str,
    options: &ModelOptions,
    known: impl Fn(&FileId) -> bool,
) -> Result<Reference, String> {
    let target = options.allowed.resolve(model, reference).map_err(|e| e.0)?;
    let shown = model.parent().unwrap_or(Path::new("")).join(reference);
    // A file already read under another spelling is not read again.
    let id = FileId::of(&target).ok();
    if id.as_ref().is_some_and(&known) {
        return Ok(Reference {
            shown,
            id,
            bytes: Vec::new(),
        });
    }
    let bytes =
        crate::input::read_bounded(&target, options.max_file_bytes, SIZE_FLAG).map_err(|e| {
            format!(
                "cannot read `{}` (tried {}): {}",
                for_terminal(reference, NAME_CHARS),
                escape(&shown.display().to_string(), PATH_CHARS, false),
                e.0
            )
        })?;
    Ok(Reference { shown, id, bytes })
}

/// What a file gives each vertex of a mesh beside its position; a list of
/// another length than the positions' is not used.
#[derive(Clone, Debug, Default)]
pub(crate) struct VertexAttributes {
    /// Normals, for smooth shading.
    pub normals: Option<Vec<DVec3>>,
    /// Texture coordinates, v up (OBJ's convention: the picture's bottom row
    /// at v = 0).
    pub uvs: Option<Vec<DVec2>>,
    /// Tangents with the handedness of their frame, as glTF's; computed
    /// from the coordinates where the file has none.
    pub tangents: Option<Vec<[f64; 4]>>,
    /// Vertex colours, linear RGB (decoded from the file's encoding), which
    /// tint the material's base colour.
    pub colors: Option<Vec<[f32; 3]>>,
}

/// Builds a mesh from flat arrays, choosing its normals by `smoothing`.
pub(crate) fn build_mesh(
    name: String,
    vertices: Vec<DVec3>,
    normals: Option<Vec<DVec3>>,
    triangles: Vec<[u32; 3]>,
    smoothing: Smoothing,
    material: Option<Material>,
) -> LoadedMesh {
    let attributes = VertexAttributes {
        normals,
        ..VertexAttributes::default()
    };
    build_textured_mesh(name, vertices, attributes, triangles, smoothing, material)
}

/// Builds a mesh with texture coordinates (and tangents) from flat arrays,
/// choosing its normals by `smoothing`.
pub(crate) fn build_textured_mesh(
    name: String,
    vertices: Vec<DVec3>,
    attributes: VertexAttributes,
    triangles: Vec<[u32; 3]>,
    smoothing: Smoothing,
    material: Option<Material>,
) -> LoadedMesh {
    let VertexAttributes {
        normals,
        uvs,
        tangents,
        colors,
    } = attributes;
    let (vertices, normals, uvs, tangents, colors, triangles) = match smoothing {
        Smoothing::Flat => (vertices, None, uvs, tangents, colors, triangles),
        Smoothing::AsInFile => (vertices, normals, uvs, tangents, colors, triangles),
        Smoothing::Smooth => {
            let normals = normals.or_else(|| Some(Mesh::vertex_normals(&vertices, &triangles)));
            (vertices, normals, uvs, tangents, colors, triangles)
        }
        Smoothing::Crease(_) if normals.is_some() => {
            (vertices, normals, uvs, tangents, colors, triangles)
        }
        Smoothing::Crease(angle) => {
            // Sharp edges split their vertices: every attribute is copied
            // to the new vertices.
            let creased = crease_normals(&vertices, &triangles, angle.radians());
            let copy = |values: &[DVec3]| -> Vec<DVec3> {
                creased.source.iter().map(|&i| values[i as usize]).collect()
            };
            let vertices_out = copy(&vertices);
            let uvs = uvs
                .filter(|u| u.len() == vertices.len())
                .map(|u| creased.source.iter().map(|&i| u[i as usize]).collect());
            let tangents = tangents
                .filter(|t| t.len() == vertices.len())
                .map(|t| creased.source.iter().map(|&i| t[i as usize]).collect());
            let colors = colors
                .filter(|c| c.len() == vertices.len())
                .map(|c| creased.source.iter().map(|&i| c[i as usize]).collect());
            (
                vertices_out,
                Some(creased.normals),
                uvs,
                tangents,
                colors,
                creased.triangles,
            )
        }
    };
    let (mesh, report) = Mesh::coloured(vertices, normals, uvs, tangents, colors, triangles);
    LoadedMesh {
        name,
        mesh: Arc::new(mesh),
        material,
        report,
    }
}

/// A note for the user about what a mesh lost, if anything.
#[must_use]
pub fn report_note(file: &str, loaded: &LoadedMesh) -> Option<String> {
    let r = loaded.report;
    (r.skipped() > 0).then(|| {
        let mut parts = Vec::new();
        if r.degenerate > 0 {
            parts.push(format!("{} without area", r.degenerate));
        }
        if r.not_finite > 0 {
            parts.push(format!("{} with NaN or infinite coordinates", r.not_finite));
        }
        if r.bad_indices > 0 {
            parts.push(format!(
                "{} with vertex indices out of range",
                r.bad_indices
            ));
        }
        format!(
            "{file}: mesh `{}`: skipped {} of its triangles ({})",
            for_terminal(&loaded.name, NAME_CHARS),
            r.skipped(),
            parts.join(", ")
        )
    })
}
