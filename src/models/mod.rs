//! Models made elsewhere: triangle meshes from OBJ (with its MTL), PLY and STL
//! files, whole glTF 2.0 scenes, and NFF, the scene format of Eric Haines'
//! Standard Procedural Databases. The only place that knows these formats;
//! well-kept crates read them (tobj, ply-rs, stl_io, gltf) except NFF, whose
//! grammar is a dozen lines.

mod gltf_checks;
mod gltf_import;
mod nff;
mod obj;
mod ply;
mod stl;
mod triangulate;

pub use gltf_import::{GltfCamera, GltfScene, load_gltf};
pub use nff::load_nff;
pub use triangulate::triangulate;

use crate::geometry::{Mesh, MeshReport};
use crate::material::Material;
use crate::math::DVec3;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A model file that cannot be read, with the place in it where that applies.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelError {
    /// The file, as it was found (or the path that was tried).
    pub file: String,
    /// Where in the file: a line, or an element such as "face 12".
    pub place: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl ModelError {
    pub(crate) fn new(file: &Path, place: Option<String>, message: impl Into<String>) -> Self {
        ModelError {
            file: file.display().to_string(),
            place,
            message: message.into(),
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
    /// Use the file's normals, or compute them where it has none.
    Smooth,
    /// Shade with the facets' own normals.
    Flat,
}

/// A mesh with the material it is drawn in (an id in a scene's table), if any.
pub type MeshPart = (Arc<Mesh>, Option<crate::material::MaterialId>);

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
    /// The other files its meshes were read from (an OBJ's material
    /// libraries), which a checkpoint's fingerprint covers too.
    pub also_read: Vec<PathBuf>,
}

/// Reads the meshes of an `.obj`, `.ply` or `.stl` file.
pub fn load_meshes(path: &Path, smoothing: Smoothing) -> Result<MeshFile, ModelError> {
    let mut file = read_meshes(path, smoothing)?;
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

fn read_meshes(path: &Path, smoothing: Smoothing) -> Result<MeshFile, ModelError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    require_file(path)?;
    let only_meshes = |meshes| MeshFile {
        meshes,
        notes: Vec::new(),
        also_read: Vec::new(),
    };
    match ext.as_str() {
        "obj" => obj::load(path, smoothing),
        "ply" => ply::load(path, smoothing).map(only_meshes),
        "stl" => stl::load(path, smoothing).map(only_meshes),
        _ => Err(ModelError::new(
            path,
            None,
            format!(
                "unknown mesh format {ext:?}: expected .obj, .ply or .stl (for .gltf and .glb use `import`)"
            ),
        )),
    }
}

/// Refuses a path that is not a readable file, saying which.
pub(crate) fn require_file(path: &Path) -> Result<(), ModelError> {
    if path.is_file() {
        // An empty model file is a mistake (a failed export, say), whatever
        // its format; the formats' readers would only say that they ran out.
        if path.metadata().is_ok_and(|m| m.len() == 0) {
            return Err(ModelError::new(path, None, "the file is empty"));
        }
        return Ok(());
    }
    let why = if path.exists() {
        "not a file"
    } else {
        "no such file"
    };
    Err(ModelError::new(path, None, why))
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
    let normals = match smoothing {
        Smoothing::Flat => None,
        Smoothing::AsInFile => normals,
        Smoothing::Smooth => normals.or_else(|| Some(Mesh::vertex_normals(&vertices, &triangles))),
    };
    let (mesh, report) = Mesh::new(vertices, normals, triangles);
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
            loaded.name,
            r.skipped(),
            parts.join(", ")
        )
    })
}
