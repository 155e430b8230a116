//! The model files a scene reads (meshes, glTF scenes, heightfield
//! pictures), each read once however it is spelled, and placed in the graph
//! with its materials once.

use super::ast;
use super::checks::{BuildError, Result, fail};
use super::path::Path;
use crate::geometry::{Heightfield, Primitive};
use crate::input::FileId;
use crate::material::MaterialId;
use crate::models::{
    CreaseAngle, GltfScene, ModelError, ModelOptions, Smoothing, load_gltf_with, load_heights_with,
    load_meshes_with, load_texture, report_note,
};
use crate::scene::{Node, SceneGraph};
use crate::texture::{Encoding, Texture};
use std::collections::{HashMap, HashSet};
use std::sync::Arc;

/// A mesh with the material it is drawn in (an id in the graph's table), if any.
type MeshPart = (
    Arc<crate::geometry::Mesh>,
    Option<crate::material::MaterialId>,
);

/// The model files and pictures a scene reads, kept from one build to the
/// next: the frames of a sequence read and decode each file once, and share
/// its meshes (with their BVHs) and textures.
pub struct FileCache {
    models: ModelFiles,
    pictures: PictureFiles,
}

/// A model file whose meshes a scene draws, as the scene names it, and
/// the triangles its meshes hold (each mesh counted once, however often
/// it is drawn).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshFile {
    /// The file, as the scene writes it.
    pub file: String,
    /// The triangles of its meshes.
    pub triangles: u64,
}

/// The model files read so far, by identity.
pub(super) struct ModelFiles {
    base: std::path::PathBuf,
    /// How files are read: the size bound, the folders allowed.
    options: ModelOptions,
    gltf: HashMap<FileId, Cached<GltfScene>>,
    meshes: HashMap<(FileId, Smoothing), Cached<MeshesRead>>,
    /// The warnings said so far: each is said once, however often its file
    /// is used (by instances, by frames, with two smoothings).
    said: HashSet<String>,
    /// The files whose meshes were placed in a scene, each once, in the
    /// order first placed (for `strahl check`).
    placed: Vec<(Option<FileId>, MeshFile)>,
}

/// A mesh file's meshes and what the user hears about them.
struct MeshesRead {
    meshes: Vec<crate::models::LoadedMesh>,
    /// Warnings about the file and its meshes' geometry.
    notes: Vec<String>,
    /// Warnings about its materials, moot where the scene sets the material.
    material_notes: Vec<String>,
}

impl ModelFiles {
    /// Records that the meshes of `file` (identity `id`) were placed.
    fn record(&mut self, id: Option<FileId>, file: &str, triangles: u64) {
        let known = self.placed.iter().any(|(i, f)| match (&id, i) {
            (Some(id), Some(i)) => id == i,
            _ => f.file == file,
        });
        if !known {
            let file = shown(file);
            self.placed.push((id, MeshFile { file, triangles }));
        }
    }

    /// Adds to `out` those of `notes` not said before.
    fn say<'n>(&mut self, out: &mut Vec<String>, notes: impl IntoIterator<Item = &'n String>) {
        for note in notes {
            if self.said.insert(note.clone()) {
                out.push(note.clone());
            }
        }
    }
}

/// The pictures read so far, by identity.
pub(super) struct PictureFiles {
    base: std::path::PathBuf,
    options: ModelOptions,
    fields: HashMap<FileId, Cached<Heightfield>>,
    /// Textures by file and by how their values are read.
    textures: HashMap<(FileId, bool), Cached<Texture>>,
}

/// A file's contents, and every file they were read from.
struct Cached<T> {
    value: Arc<T>,
    files: Vec<std::path::PathBuf>,
}

impl<T> Clone for Cached<T> {
    fn clone(&self) -> Self {
        Cached {
            value: self.value.clone(),
            files: self.files.clone(),
        }
    }
}

impl FileCache {
    /// An empty cache for a scene in the folder `base`, its files read as
    /// `options` say.
    #[must_use]
    pub fn new(base: &std::path::Path, options: ModelOptions) -> Self {
        FileCache {
            models: ModelFiles {
                base: base.to_path_buf(),
                options: options.clone(),
                gltf: HashMap::new(),
                meshes: HashMap::new(),
                said: HashSet::new(),
                placed: Vec::new(),
            },
            pictures: PictureFiles {
                base: base.to_path_buf(),
                options,
                fields: HashMap::new(),
                textures: HashMap::new(),
            },
        }
    }

    /// Whether a model file read so far moves over time.
    #[must_use]
    pub fn animated(&self) -> bool {
        self.models.gltf.values().any(|g| g.value.is_animated())
    }

    /// Whether a glTF file read so far has a camera (at time 0).
    pub(super) fn has_gltf_camera(&self) -> bool {
        self.models
            .gltf
            .values()
            .any(|g| !g.value.cameras_at(0.0).is_empty())
    }

    /// The model files whose meshes a scene built from this cache draws,
    /// in the order first placed.
    pub fn mesh_files(&self) -> impl Iterator<Item = &MeshFile> {
        self.models.placed.iter().map(|(_, f)| f)
    }

    /// The model files and the pictures, to be read through at once.
    pub(super) fn split(&mut self) -> (&mut ModelFiles, &mut PictureFiles) {
        (&mut self.models, &mut self.pictures)
    }
}

/// The model files of one build, each placed in its graph once.
pub(super) struct Models<'c> {
    files: &'c mut ModelFiles,
    /// The scene's time, at which animated glTF nodes are posed.
    pub(super) time: f64,
    /// What the files read in this build had to leave out, once per file,
    /// whatever the scene takes from them (objects, lights or a camera).
    pub(super) notes: Vec<String>,
    /// Every model file read, once, in order (see [`SceneGraph::sources`]).
    pub(super) sources: Vec<std::path::PathBuf>,
    /// The identities of the files in `sources`.
    source_ids: std::collections::HashSet<FileId>,
    /// Meshes of each file (and smoothing) with the ids of their materials in
    /// the graph's table, so a file used twice, however spelled, is stored
    /// once.
    placed_meshes: HashMap<(FileId, Smoothing), Vec<MeshPart>>,
    /// The root node of each imported glTF file, its materials in the table.
    placed_imports: HashMap<FileId, Node>,
    /// The materials the model files brought into the graph's table, which
    /// a material set on an instance replaces (see `overrides`).
    pub(super) file_materials: HashSet<MaterialId>,
}

impl<'c> Models<'c> {
    pub(super) fn new(files: &'c mut ModelFiles, time: f64) -> Self {
        Models {
            files,
            time,
            notes: Vec::new(),
            sources: Vec::new(),
            source_ids: std::collections::HashSet::new(),
            placed_meshes: HashMap::new(),
            placed_imports: HashMap::new(),
            file_materials: HashSet::new(),
        }
    }

    /// The path of a model file the scene names (any path: the scene's
    /// author chose it), and its identity if it exists.
    fn resolve(&self, file: &str) -> (std::path::PathBuf, Option<FileId>) {
        let resolved = self.files.base.join(file);
        let id = FileId::of(&resolved).ok();
        (resolved, id)
    }

    /// Records files a picture is made from, each once however spelled (a
    /// mesh file can be read with two smoothings, two OBJs can share a
    /// material library).
    fn add_sources<'p>(&mut self, files: impl IntoIterator<Item = &'p std::path::PathBuf>) {
        for file in files {
            let new = match FileId::of(file) {
                Ok(id) => self.source_ids.insert(id),
                Err(_) => !self.sources.contains(file),
            };
            if new {
                self.sources.push(file.clone());
            }
        }
    }

    pub(super) fn gltf(&mut self, file: &str, path: &Path) -> Result<Arc<GltfScene>> {
        let (resolved, id) = self.resolve(file);
        if let Some(cached) = id.as_ref().and_then(|id| self.files.gltf.get(id)).cloned() {
            self.add_sources(&cached.files);
            return Ok(cached.value);
        }
        let ext = resolved
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        if !matches!(ext.as_deref(), Some("gltf" | "glb")) {
            return fail(
                path,
                format!("`{}` is not a glTF file (.gltf or .glb)", shown(file)),
            );
        }
        let scene = Arc::new(
            load_gltf_with(&resolved, &self.files.options)
                .map_err(|e| model_error(path, file, &e))?,
        );
        // Material notes wait for a use that takes the file's materials.
        let geometry = scene
            .notes
            .iter()
            .filter(|n| !scene.material_notes.contains(n));
        self.files.say(&mut self.notes, geometry);
        let files: Vec<_> = std::iter::once(resolved)
            .chain(scene.also_read.iter().cloned())
            .collect();
        self.add_sources(&files);
        if let Some(id) = id {
            let value = scene.clone();
            self.files.gltf.insert(id, Cached { value, files });
        }
        Ok(scene)
    }

    /// The nodes of a mesh file: one per mesh in it, with the file's materials
    /// unless the scene's node sets its own.
    pub(super) fn mesh_nodes(
        &mut self,
        graph: &mut SceneGraph,
        def: &ast::MeshDef,
        own_material: bool,
        mesh_path: &Path,
    ) -> Result<Vec<Node>> {
        let path = &mesh_path.key("file");
        let smoothing = match def.smooth {
            None => Smoothing::AUTO,
            Some(ast::SmoothDef::Switch(true)) => Smoothing::Smooth,
            Some(ast::SmoothDef::Switch(false)) => Smoothing::Flat,
            Some(ast::SmoothDef::Crease(degrees)) => match CreaseAngle::degrees(degrees) {
                Some(angle) => Smoothing::Crease(angle),
                None => {
                    return fail(
                        &mesh_path.key("smooth"),
                        format!("the crease angle must lie in [0, 180] degrees, found {degrees}"),
                    );
                }
            },
        };
        let (resolved, id) = self.resolve(&def.file);
        let key = id.map(|id| (id, smoothing));
        let read = match key.as_ref().and_then(|k| self.files.meshes.get(k)) {
            Some(cached) => cached.clone(),
            None => {
                let file = load_meshes_with(&resolved, smoothing, &self.files.options)
                    .map_err(|e| model_error(path, &def.file, &e))?;
                let shown = resolved.display().to_string();
                let material_notes = file.material_notes;
                let mut notes: Vec<String> = file
                    .notes
                    .into_iter()
                    .filter(|n| !material_notes.contains(n))
                    .collect();
                notes.extend(file.meshes.iter().filter_map(|m| report_note(&shown, m)));
                let files = std::iter::once(resolved).chain(file.also_read).collect();
                let read = MeshesRead {
                    meshes: file.meshes,
                    notes,
                    material_notes,
                };
                let cached = Cached {
                    value: Arc::new(read),
                    files,
                };
                if let Some(key) = &key {
                    self.files.meshes.insert(key.clone(), cached.clone());
                }
                cached
            }
        };
        self.files.say(&mut graph.notes, &read.value.notes);
        if !own_material {
            self.files.say(&mut graph.notes, &read.value.material_notes);
        }
        let placed = match key.as_ref().and_then(|k| self.placed_meshes.get(k)) {
            Some(placed) => placed.clone(),
            None => {
                self.add_sources(&read.files);
                let placed: Vec<MeshPart> = read
                    .value
                    .meshes
                    .iter()
                    .map(|mesh| {
                        let material = mesh.material.clone().map(|m| graph.add_material(m));
                        self.file_materials.extend(material);
                        (mesh.mesh.clone(), material)
                    })
                    .collect();
                let triangles = placed.iter().map(|(m, _)| m.triangle_count() as u64).sum();
                let id = key.as_ref().map(|k| k.0.clone());
                self.files.record(id, &def.file, triangles);
                if let Some(key) = key {
                    self.placed_meshes.insert(key, placed.clone());
                }
                placed
            }
        };
        Ok(placed
            .iter()
            .map(|(mesh, material)| {
                let mut node = Node::shape(Primitive::Mesh(mesh.clone()));
                node.material = if own_material { None } else { *material };
                node
            })
            .collect())
    }

    /// The root of an imported glTF scene, its materials added to the table
    /// once; the notes on them are said unless the node sets its own.
    pub(super) fn import_root(
        &mut self,
        graph: &mut SceneGraph,
        file: &str,
        own_material: bool,
        path: &Path,
    ) -> Result<Node> {
        let scene = self.gltf(file, path)?;
        if !own_material {
            self.files.say(&mut self.notes, &scene.material_notes);
        }
        let (_, id) = self.resolve(file);
        if let Some(root) = id.as_ref().and_then(|id| self.placed_imports.get(id)) {
            return Ok(root.clone());
        }
        let first = graph.materials.len();
        let root = super::place::gltf_root(&scene, graph, self.time);
        self.files
            .record(id.clone(), file, gltf_triangles(&scene.nodes));
        let added = (first..graph.materials.len()).map(|i| MaterialId(i as u32));
        self.file_materials.extend(added);
        if let Some(id) = id {
            self.placed_imports.insert(id, root.clone());
        }
        Ok(root)
    }
}

/// The pictures of one build: heightfields and textures, read through the
/// cache.
pub(super) struct Pictures<'c> {
    files: &'c mut PictureFiles,
    /// Every picture read, once, in order (for [`SceneGraph::sources`]).
    pub(super) sources: Vec<std::path::PathBuf>,
}

impl<'c> Pictures<'c> {
    pub(super) fn new(files: &'c mut PictureFiles) -> Self {
        Pictures {
            files,
            sources: Vec::new(),
        }
    }

    fn add_source(&mut self, file: &std::path::Path) {
        if !self.sources.iter().any(|s| s == file) {
            self.sources.push(file.to_path_buf());
        }
    }

    /// The heightfield of the picture `file`, named by the scene at `path`.
    pub(super) fn heightfield(&mut self, file: &str, path: &Path) -> Result<Arc<Heightfield>> {
        let resolved = self.files.base.join(file);
        let id = FileId::of(&resolved).ok();
        if let Some(cached) = id
            .as_ref()
            .and_then(|id| self.files.fields.get(id))
            .cloned()
        {
            self.add_source(&cached.files[0]);
            return Ok(cached.value);
        }
        let heights = load_heights_with(&resolved, &self.files.options)
            .map_err(|e| model_error(path, file, &e))?;
        let field = Heightfield::new(heights.columns, heights.rows, &heights.heights)
            .map(Arc::new)
            .ok_or_else(|| {
                // The reader checks what the grid needs; this is a second guard.
                BuildError::invalid(
                    path,
                    format!("cannot use `{}`: its samples make no grid", shown(file)),
                )
            })?;
        self.add_source(&resolved);
        if let Some(id) = id {
            let cached = Cached {
                value: field.clone(),
                files: vec![resolved],
            };
            self.files.fields.insert(id, cached);
        }
        Ok(field)
    }

    /// The texture of the picture `file` (PNG, JPEG or OpenEXR), named by
    /// the scene at `path`, decoded once however often it is used.
    pub(super) fn texture(
        &mut self,
        file: &str,
        encoding: Encoding,
        path: &Path,
    ) -> Result<Arc<Texture>> {
        let resolved = self.files.base.join(file);
        let id = FileId::of(&resolved).ok();
        let srgb = matches!(encoding, Encoding::Srgb);
        let key = id.map(|id| (id, srgb));
        if let Some(cached) = key
            .as_ref()
            .and_then(|k| self.files.textures.get(k))
            .cloned()
        {
            self.add_source(&cached.files[0]);
            return Ok(cached.value);
        }
        let texture = load_texture(&resolved, encoding, &self.files.options)
            .map(Arc::new)
            .map_err(|e| model_error(path, file, &e))?;
        self.add_source(&resolved);
        if let Some(key) = key {
            let cached = Cached {
                value: texture.clone(),
                files: vec![resolved],
            };
            self.files.textures.insert(key, cached);
        }
        Ok(texture)
    }
}

/// The turn that stands a model upright before its node's own transform:
/// none for `up: y`; for `up: z` a quarter turn about x (-90°), taking the
/// file's +z to +y and its +y to -z, exactly.
pub(super) fn up_transform(up: Option<ast::UpAxis>) -> crate::math::Transform {
    use crate::math::{DMat4, Transform};
    use glam::DVec4;
    match up.unwrap_or_default() {
        ast::UpAxis::Y => Transform::IDENTITY,
        ast::UpAxis::Z => {
            let m = DMat4::from_cols(
                DVec4::X,
                DVec4::new(0.0, 0.0, -1.0, 0.0),
                DVec4::new(0.0, 1.0, 0.0, 0.0),
                DVec4::W,
            );
            Transform::from_matrix(m)
                .unwrap_or_else(|_| Transform::rotation_x(-std::f64::consts::FRAC_PI_2))
        }
    }
}

/// The triangles of the meshes below `nodes`, each mesh counted once.
fn gltf_triangles(nodes: &[crate::models::GltfNode]) -> u64 {
    fn walk(
        nodes: &[crate::models::GltfNode],
        seen: &mut HashSet<*const crate::geometry::Mesh>,
        triangles: &mut u64,
    ) {
        for node in nodes {
            for m in &node.meshes {
                if seen.insert(Arc::as_ptr(&m.mesh)) {
                    *triangles += m.mesh.triangle_count() as u64;
                }
            }
            walk(&node.children, seen, triangles);
        }
    }
    let mut triangles = 0;
    walk(nodes, &mut HashSet::new(), &mut triangles);
    triangles
}

/// A file name from the scene, safe to print.
fn shown(file: &str) -> String {
    crate::text::for_terminal(file, 1024)
}

/// A model file's error, placed at the scene's key that names the file.
fn model_error(path: &Path, file: &str, e: &ModelError) -> BuildError {
    BuildError::invalid(path, format!("cannot use `{}`: {e}", shown(file)))
}
