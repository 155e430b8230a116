//! glTF 2.0 (`.gltf` with its buffers, or `.glb`), read by the gltf crate.
//!
//! The file's default scene (or its first) becomes a group: every glTF node a
//! scene-graph node with its transform (matrix or translation, rotation and
//! scale), every mesh primitive a triangle mesh, shared by all the nodes that
//! use it. Materials map to Phong by this rule (textures are not used):
//!
//! - `color` = base colour factor; `diffuse` = 0.9 × (1 − metallic);
//! - `specular` = a mix of 0.5 grey and the base colour by metallic, times
//!   (1 − roughness); `shininess` = 2 / roughness⁴ − 2 (the Phong exponent whose
//!   highlight matches a microfacet lobe of that roughness), from 2 to 2000;
//! - `reflective` = metallic × (1 − roughness);
//! - `transparency` = the transmission factor (KHR_materials_transmission), or
//!   1 − alpha for blended materials; `ior` from KHR_materials_ior (1.5 if the
//!   material is transmissive and gives none);
//! - emission is not used.
//!
//! Cameras and KHR_lights_punctual lights are read with their world placement.
//! A scene uses them through `camera: { file: ... }` and `lights: [ { import:
//! { file: ... } } ]`. Lights have no fall-off in strahl, so a light's colour
//! is its glTF colour times its intensity, at most 1; spot lights shine in all
//! directions.
//!
//! Values are checked as the scene format checks them, within glTF's own
//! ranges (factors and light colours from 0 to 1, intensities from 0, an
//! index of refraction of at least 1; 0, which KHR_materials_ior allows for
//! a surface that only reflects, is noted and not used); an error names the
//! element, as `materials[2].pbrMetallicRoughness.baseColorFactor`. Buffers
//! are the binary chunk, `data:` URIs or files in the model's folder tree
//! (percent-decoded first), each file read once. Each accessor is decoded
//! once and primitives of the same accessors share one mesh.

use super::gltf_checks::{self, Buffer, Use};
use super::{MeshPart, ModelError, ModelOptions, Smoothing, build_mesh, report_note, values};
use crate::camera::Projection;
use crate::geometry::{Mesh, Primitive};
use crate::input::FileId;
use crate::light::{Light, LightKind};
use crate::material::{Material, MaterialId};
use crate::math::{DMat4, DVec3, Rgb, Transform};
use crate::scene::{Node, SceneGraph};
use crate::text::{NAME_CHARS, for_terminal};
use base64::Engine as _;
use gltf::accessor::{DataType, Iter};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A camera found in a glTF file, placed in the file's world space.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfCamera {
    /// Its name, or `camera N`.
    pub name: String,
    /// The eye.
    pub position: DVec3,
    /// The unit view direction.
    pub forward: DVec3,
    /// The unit upward direction.
    pub up: DVec3,
    /// Perspective (vertical field of view) or orthographic (visible height).
    pub projection: Projection,
}

/// What a glTF file holds, ready for a scene.
#[derive(Clone, Debug)]
pub struct GltfScene {
    /// The file's scene as one group. Its nodes' material ids index
    /// `materials` until [`GltfScene::place_in`] puts them in a scene's table.
    pub root: Node,
    /// The file's materials, mapped to Phong.
    pub materials: Vec<Material>,
    /// The cameras, in the file's order.
    pub cameras: Vec<GltfCamera>,
    /// The punctual lights.
    pub lights: Vec<Light>,
    /// What was skipped or changed.
    pub notes: Vec<String>,
    /// The buffer files beside it that were read (once per buffer), which a
    /// checkpoint's fingerprint covers too.
    pub also_read: Vec<PathBuf>,
}

impl GltfScene {
    /// Adds the file's materials to `graph` and returns the scene's root with
    /// its material ids pointing into the graph's table.
    #[must_use]
    pub fn place_in(&self, graph: &mut SceneGraph) -> Node {
        let ids: Vec<MaterialId> = self
            .materials
            .iter()
            .map(|m| graph.add_material(m.clone()))
            .collect();
        self.root
            .map_materials(&|m| m.and_then(|m| ids.get(m.0 as usize).copied()))
    }
}

/// Reads the glTF file at `path` with the default [`ModelOptions`].
pub fn load_gltf(path: &Path) -> Result<GltfScene, ModelError> {
    load_gltf_with(path, &ModelOptions::default())
}

/// Reads the glTF file at `path` as `options` say: its buffer files only
/// from its own folder tree (or the folders `options` allow), each file at
/// most `options.max_file_bytes`.
pub fn load_gltf_with(path: &Path, options: &ModelOptions) -> Result<GltfScene, ModelError> {
    let bytes = super::read_model(path, options)?;
    let mut gltf = gltf_checks::open(path, &bytes)?;
    let file_bytes = bytes.len();
    drop(bytes);
    let quantized = gltf_checks::quantized(&gltf);
    let buffers = load_buffers(path, &mut gltf, options)?;
    let shown = path.display().to_string();
    let mut notes = Vec::new();
    // What a still ray-traced picture cannot show: said once, by name.
    let unused: Vec<String> = [
        ("animations", gltf.animations().len()),
        ("skins", gltf.skins().len()),
        (
            "morph targets",
            gltf.meshes()
                .flat_map(|m| m.primitives())
                .map(|p| p.morph_targets().len())
                .sum(),
        ),
    ]
    .into_iter()
    .filter(|&(_, n)| n > 0)
    .map(|(what, n)| format!("{what} ({n})"))
    .collect();
    if !unused.is_empty() {
        notes.push(format!(
            "{shown}: {} are not used; the meshes are drawn at rest",
            unused.join(", ")
        ));
    }
    let materials: Vec<Material> = gltf
        .materials()
        .map(|m| {
            phong(&m, &shown, &mut notes)
                .map_err(|(place, m)| ModelError::new(path, Some(place), m))
        })
        .collect::<Result<_, _>>()?;

    // Every mesh once; nodes that use it share its primitives, and
    // primitives made of the same accessors share one mesh.
    let held = file_bytes.saturating_add(buffers.files_bytes);
    let allowed = DECODED_PER_BYTE
        .saturating_mul(held)
        .max(MIN_DECODED_BUDGET);
    let mut decoded = Decoded {
        buffers: &buffers.data,
        quantized,
        checked: HashSet::new(),
        vec3: HashMap::new(),
        indices: HashMap::new(),
        meshes: HashMap::new(),
        budget: allowed,
        allowed,
        held,
    };
    let mut meshes: HashMap<usize, Vec<MeshPart>> = HashMap::new();
    for mesh in gltf.meshes() {
        let mut parts = Vec::new();
        for (p, primitive) in mesh.primitives().enumerate() {
            let place = format!("mesh {} primitive {p}", mesh.index());
            let malformed = |m: String| ModelError::new(path, Some(place.clone()), m);
            let name = mesh.name().map_or_else(
                || place.clone(),
                // Made safe where it is printed (`report_note`).
                |n| format!("{n} (primitive {p})"),
            );
            let built = decoded
                .primitive(&primitive, &place, name, &shown, &mut notes)
                .map_err(malformed)?;
            let Some(shared) = built else {
                continue;
            };
            let material = primitive.material().index().map(|i| MaterialId(i as u32));
            parts.push((shared, material));
        }
        meshes.insert(mesh.index(), parts);
    }
    drop(decoded);

    let scene = gltf
        .default_scene()
        .or_else(|| gltf.scenes().next())
        .ok_or_else(|| ModelError::new(path, None, "the file has no scene"))?;
    let mut import = Import {
        path,
        meshes: &meshes,
        cameras: Vec::new(),
        lights: Vec::new(),
        notes,
        visited: vec![false; gltf.nodes().len()],
    };
    let mut children = Vec::new();
    for node in scene.nodes() {
        children.push(import.node(&node, &DMat4::IDENTITY, 0)?);
    }
    Ok(GltfScene {
        root: Node::group(children),
        materials,
        cameras: import.cameras,
        lights: import.lights,
        notes: import.notes,
        also_read: buffers.files,
    })
}

/// How many vertices and triangle corners a file's meshes may decode to for
/// each byte the file and its buffers hold. A file whose primitives share
/// nothing comes to at most one (an index takes a byte or more, a vertex
/// three); primitives that combine shared accessors differently decode them
/// again, and past this many times a small file would take gigabytes.
const DECODED_PER_BYTE: usize = 4;

/// What any file may decode to, however small.
const MIN_DECODED_BUDGET: usize = 1 << 20;

/// A primitive's accessors and mode: primitives alike share a mesh.
type PrimitiveKey = (usize, Option<usize>, Option<usize>, u32);

/// The accessors decoded so far, each once, and the meshes built of them.
struct Decoded<'a> {
    buffers: &'a [Buffer],
    quantized: bool,
    /// The accessors checked, with what they were checked for.
    checked: HashSet<(usize, u8)>,
    vec3: HashMap<usize, Option<Arc<Vec<DVec3>>>>,
    indices: HashMap<usize, Arc<Vec<u32>>>,
    meshes: HashMap<PrimitiveKey, Arc<Mesh>>,
    /// How many more vertices and corners the meshes may take.
    budget: usize,
    /// The budget at the start, and the bytes it was made from.
    allowed: usize,
    held: usize,
}

impl Decoded<'_> {
    /// The mesh of a primitive (shared with the primitives of the same
    /// accessors), or `None` with a note if it has nothing to draw.
    fn primitive(
        &mut self,
        primitive: &gltf::Primitive,
        place: &str,
        name: String,
        shown: &str,
        notes: &mut Vec<String>,
    ) -> Result<Option<Arc<Mesh>>, String> {
        let Some(position_accessor) = primitive.get(&gltf::Semantic::Positions) else {
            notes.push(format!("{shown}: {place}: has no positions, skipped"));
            return Ok(None);
        };
        let normal_accessor = primitive.get(&gltf::Semantic::Normals);
        let index_accessor = primitive.indices();
        let mode = primitive.mode();
        let key = (
            position_accessor.index(),
            normal_accessor.as_ref().map(gltf::Accessor::index),
            index_accessor.as_ref().map(gltf::Accessor::index),
            mode.as_gl_enum(),
        );
        if let Some(mesh) = self.meshes.get(&key) {
            return Ok(Some(mesh.clone()));
        }
        // What the readers below would trust, checked first.
        let accessors = [
            Some((&position_accessor, Use::Positions)),
            normal_accessor.as_ref().map(|a| (a, Use::Normals)),
            index_accessor.as_ref().map(|a| (a, Use::Indices)),
        ];
        for (accessor, what) in accessors.into_iter().flatten() {
            if self.checked.insert((accessor.index(), what as u8)) {
                gltf_checks::check_accessor(accessor, what, self.buffers, self.quantized)?;
            }
        }
        if !matches!(
            mode,
            gltf::mesh::Mode::Triangles
                | gltf::mesh::Mode::TriangleStrip
                | gltf::mesh::Mode::TriangleFan
        ) {
            notes.push(format!(
                "{shown}: {place}: {mode:?} primitives are not drawn"
            ));
            return Ok(None);
        }
        let Some(positions) = self.vec3(&position_accessor)? else {
            return Err("its positions cannot be read".into());
        };
        let normals = match &normal_accessor {
            Some(a) => self.vec3(a)?,
            None => None,
        };
        let indices = match &index_accessor {
            Some(a) => Some(self.indices(a)?),
            None => None,
        };
        let corner = |i: usize| -> u32 {
            match &indices {
                Some(indices) => indices[i],
                // Checked below to fit.
                None => i as u32,
            }
        };
        let corners = indices.as_ref().map_or(positions.len(), |i| i.len());
        if u32::try_from(corners).is_err() {
            return Err(format!(
                "it has {corners} vertices, more than a mesh can number"
            ));
        }
        let count = match mode {
            gltf::mesh::Mode::Triangles => corners / 3,
            _ => corners.saturating_sub(2),
        };
        self.spend(3 * count)?;
        let mut triangles = Vec::new();
        triangles
            .try_reserve_exact(count)
            .map_err(|_| "not enough memory for its triangles".to_owned())?;
        match mode {
            gltf::mesh::Mode::Triangles => {
                triangles.extend(
                    (0..count).map(|t| [corner(3 * t), corner(3 * t + 1), corner(3 * t + 2)]),
                );
            }
            gltf::mesh::Mode::TriangleStrip => {
                triangles.extend((2..corners).map(|i| {
                    if i % 2 == 0 {
                        [corner(i - 2), corner(i - 1), corner(i)]
                    } else {
                        [corner(i - 1), corner(i - 2), corner(i)]
                    }
                }));
            }
            _ => triangles.extend((2..corners).map(|i| [corner(0), corner(i - 1), corner(i)])),
        }
        let (vertices, normals, triangles) = gather(
            &positions,
            normals.as_ref().map(|n| n.as_slice()),
            triangles,
        )?;
        self.spend(vertices.len())?;
        let loaded = build_mesh(
            name,
            vertices,
            normals,
            triangles,
            Smoothing::AsInFile,
            None,
        );
        notes.extend(report_note(shown, &loaded));
        self.meshes.insert(key, loaded.mesh.clone());
        Ok(Some(loaded.mesh))
    }

    /// Takes `n` from the budget of decoded vertices and corners.
    fn spend(&mut self, n: usize) -> Result<(), String> {
        match self.budget.checked_sub(n) {
            Some(left) => {
                self.budget = left;
                Ok(())
            }
            None => Err(format!(
                "the file's primitives come to more than {} vertices and triangle corners, \
                 {DECODED_PER_BYTE} for each of the {} bytes the file and its buffers hold: \
                 its accessors are combined by too many primitives",
                self.allowed, self.held
            )),
        }
    }

    /// The values of a checked position or normal accessor, decoded once.
    fn vec3(&mut self, accessor: &gltf::Accessor) -> Result<Option<Arc<Vec<DVec3>>>, String> {
        if let Some(values) = self.vec3.get(&accessor.index()) {
            return Ok(values.clone());
        }
        // Charged before decoding: the cache keeps what it decodes.
        self.spend(accessor.count())?;
        let values = read_vec3(accessor, self.buffers)?.map(Arc::new);
        self.vec3.insert(accessor.index(), values.clone());
        Ok(values)
    }

    /// The values of a checked index accessor, decoded once.
    fn indices(&mut self, accessor: &gltf::Accessor) -> Result<Arc<Vec<u32>>, String> {
        if let Some(values) = self.indices.get(&accessor.index()) {
            return Ok(values.clone());
        }
        self.spend(accessor.count())?;
        let get = |b: gltf::Buffer| self.buffers.get(b.index()).map(|d| d.as_slice());
        let mut values = Vec::new();
        values
            .try_reserve_exact(accessor.count())
            .map_err(|_| "not enough memory for its indices".to_owned())?;
        match accessor.data_type() {
            DataType::U8 => values.extend(
                Iter::<u8>::new(accessor.clone(), get)
                    .into_iter()
                    .flatten()
                    .map(u32::from),
            ),
            DataType::U16 => values.extend(
                Iter::<u16>::new(accessor.clone(), get)
                    .into_iter()
                    .flatten()
                    .map(u32::from),
            ),
            _ => values.extend(
                Iter::<u32>::new(accessor.clone(), get)
                    .into_iter()
                    .flatten(),
            ),
        }
        let values = Arc::new(values);
        self.indices.insert(accessor.index(), values.clone());
        Ok(values)
    }
}

/// The vertices that `triangles` use and the triangles renumbered to them,
/// when they use few of an accessor's vertices (which may be shared by many
/// primitives: copying them all for each would multiply); else all of them.
/// The mesh renumbers its vertices by first use anyway, so it is the same
/// either way.
type Gathered = (Vec<DVec3>, Option<Vec<DVec3>>, Vec<[u32; 3]>);

fn gather(
    positions: &[DVec3],
    normals: Option<&[DVec3]>,
    mut triangles: Vec<[u32; 3]>,
) -> Result<Gathered, String> {
    let memory = |_| "not enough memory for its vertices".to_owned();
    let copy = |values: &[DVec3]| -> Result<Vec<DVec3>, String> {
        let mut out = Vec::new();
        out.try_reserve_exact(values.len()).map_err(memory)?;
        out.extend_from_slice(values);
        Ok(out)
    };
    if triangles.len().saturating_mul(3) >= positions.len() / 4 {
        let normals = match normals {
            Some(n) => Some(copy(n)?),
            None => None,
        };
        return Ok((copy(positions)?, normals, triangles));
    }
    // Normals that do not match the positions one for one are not used.
    let normals = normals.filter(|n| n.len() == positions.len());
    let mut renumbered: HashMap<u32, u32> = HashMap::new();
    let (mut vertices, mut kept) = (Vec::new(), Vec::new());
    for index in triangles.iter_mut().flatten() {
        let i = *index as usize;
        // An index out of range stays so: the mesh counts its triangle.
        if i >= positions.len() {
            *index = u32::MAX;
            continue;
        }
        *index = *renumbered.entry(*index).or_insert_with(|| {
            vertices.push(positions[i]);
            if let Some(n) = normals {
                kept.push(n[i]);
            }
            (vertices.len() - 1) as u32
        });
    }
    Ok((vertices, normals.map(|_| kept), triangles))
}

struct Import<'a> {
    path: &'a Path,
    meshes: &'a HashMap<usize, Vec<MeshPart>>,
    cameras: Vec<GltfCamera>,
    lights: Vec<Light>,
    notes: Vec<String>,
    /// The nodes placed so far, by index: glTF nodes form trees, so a node
    /// reached twice (two parents, or listed twice) is an error. Without the
    /// check, a chain of nodes each naming the next twice doubles the scene
    /// at every level.
    visited: Vec<bool>,
}

impl Import<'_> {
    /// The scene-graph node for a glTF node and its descendants; `parent` is the
    /// world matrix above it (for cameras and lights).
    fn node(
        &mut self,
        node: &gltf::Node,
        parent: &DMat4,
        depth: usize,
    ) -> Result<Node, ModelError> {
        let place = || Some(format!("node {}", node.index()));
        if std::mem::replace(&mut self.visited[node.index()], true) {
            return Err(ModelError::new(
                self.path,
                place(),
                "the node is reached twice (glTF nodes form trees: one parent at most, \
                 and no cycles)",
            ));
        }
        if depth > crate::limits::MAX_NESTING {
            return Err(ModelError::new(
                self.path,
                place(),
                "the node hierarchy is too deep (or has a cycle)",
            ));
        }
        let local = DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
        let world = *parent * local;
        let transform = match Transform::from_matrix(local) {
            Ok(t) => t,
            Err(e) => {
                let name = for_terminal(node.name().unwrap_or("unnamed"), NAME_CHARS);
                self.notes.push(format!(
                    "{}: node {} ({name}): {e}; it is not drawn",
                    self.path.display(),
                    node.index()
                ));
                return Ok(Node::group(Vec::new()));
            }
        };
        if let Some(camera) = node.camera() {
            self.camera(&camera, &world);
        }
        if let Some(light) = node.light() {
            self.light(&light, &world)?;
        }
        let mut children = Vec::new();
        if let Some(mesh) = node.mesh() {
            for (shared, material) in self.meshes.get(&mesh.index()).into_iter().flatten() {
                let mut part = Node::shape(Primitive::Mesh(shared.clone()));
                part.material = *material;
                children.push(part);
            }
        }
        for child in node.children() {
            children.push(self.node(&child, &world, depth + 1)?);
        }
        let mut out = Node::group(children).with_transform(transform);
        out.name = node.name().map(str::to_owned);
        Ok(out)
    }

    /// Collects a camera as the file has it; it is checked (by
    /// [`crate::camera::Camera::look_at`]) only if the scene uses it.
    fn camera(&mut self, camera: &gltf::Camera, world: &DMat4) {
        let name = camera
            .name()
            .map_or_else(|| format!("camera {}", camera.index()), str::to_owned);
        let projection = match camera.projection() {
            gltf::camera::Projection::Perspective(p) => Projection::Perspective {
                fov_y: f64::from(p.yfov()),
            },
            gltf::camera::Projection::Orthographic(o) => Projection::Orthographic {
                view_height: 2.0 * f64::from(o.ymag()),
            },
        };
        let (Some(forward), Some(up)) = (
            world.transform_vector3(-DVec3::Z).try_normalize(),
            world.transform_vector3(DVec3::Y).try_normalize(),
        ) else {
            return;
        };
        self.cameras.push(GltfCamera {
            name,
            position: world.transform_point3(DVec3::ZERO),
            forward,
            up,
            projection,
        });
    }

    fn light(
        &mut self,
        light: &gltf::khr_lights_punctual::Light,
        world: &DMat4,
    ) -> Result<(), ModelError> {
        use gltf::khr_lights_punctual::Kind;
        let at = format!("extensions.KHR_lights_punctual.lights[{}]", light.index());
        let path = self.path;
        let fault = |key: &str| {
            let place = Some(format!("{at}.{key}"));
            move |m: String| ModelError::new(path, place, m)
        };
        let given = light.color().map(f64::from);
        if !given.iter().all(|c| (0.0..=1.0).contains(c)) {
            return Err(fault("color")(format!(
                "expected 3 numbers from 0 to 1, found {given:?}"
            )));
        }
        let intensity = values::non_negative(f64::from(light.intensity()), "the intensity")
            .map_err(fault("intensity"))?;
        let color = Rgb::from_array(given) * intensity.min(1.0);
        let kind = match light.kind() {
            Kind::Directional => match world.transform_vector3(-DVec3::Z).try_normalize() {
                Some(direction) => LightKind::Directional { direction },
                None => return Ok(()),
            },
            Kind::Point => LightKind::Point {
                position: world.transform_point3(DVec3::ZERO),
            },
            Kind::Spot { .. } => {
                self.notes.push(format!(
                    "{}: spot light {} shines in all directions in strahl",
                    self.path.display(),
                    light.index()
                ));
                LightKind::Point {
                    position: world.transform_point3(DVec3::ZERO),
                }
            }
        };
        let light = Light {
            kind,
            diffuse: color,
            specular: color,
        };
        values::check_light(&light).map_err(|f| {
            ModelError::new(
                self.path,
                Some(at.clone()),
                format!("{}: {}", f.field, f.message),
            )
        })?;
        self.lights.push(light);
        Ok(())
    }
}

/// A file's buffers and where they came from.
struct Buffers {
    /// The bytes of each buffer, by index.
    data: Vec<Buffer>,
    /// The files beside the model read for them, each once.
    files: Vec<PathBuf>,
    /// The bytes of those files together.
    files_bytes: usize,
}

/// The file's buffers: the binary chunk of a `.glb`, embedded `data:` URIs,
/// or files in the model's folder tree (each read once, however many
/// buffers name it).
fn load_buffers(
    path: &Path,
    gltf: &mut gltf::Gltf,
    options: &ModelOptions,
) -> Result<Buffers, ModelError> {
    let blob = gltf.blob.take().map(Arc::new);
    let mut out = Buffers {
        data: Vec::new(),
        files: Vec::new(),
        files_bytes: 0,
    };
    // Buffers that name a file already read share its bytes.
    let mut by_uri: HashMap<String, Buffer> = HashMap::new();
    let mut by_id: HashMap<FileId, Buffer> = HashMap::new();
    for buffer in gltf.buffers() {
        let place = Some(format!("buffers[{}]", buffer.index()));
        let fail = |m: String| ModelError::new(path, place.clone(), m);
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob
                .clone()
                .ok_or_else(|| fail("refers to a binary chunk the file does not have".into()))?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let encoded = uri
                    .split_once(";base64,")
                    .map(|(_, d)| d)
                    .ok_or_else(|| fail("a data URI must be base64".into()))?;
                let data = base64::engine::general_purpose::STANDARD
                    .decode(encoded)
                    .map_err(|e| fail(format!("bad base64 data: {e}")))?;
                Arc::new(data)
            }
            gltf::buffer::Source::Uri(uri) => {
                // A URI, so `%20` stands for a space, `%2F` for a slash and
                // so on: decoded before it is looked for.
                let decoded = percent_encoding::percent_decode_str(uri)
                    .decode_utf8_lossy()
                    .into_owned();
                if let Some(data) = by_uri.get(&decoded) {
                    data.clone()
                } else {
                    let file =
                        super::read_reference(path, &decoded, options, |id| by_id.contains_key(id))
                            .map_err(fail)?;
                    let known = file.id.as_ref().and_then(|id| by_id.get(id)).cloned();
                    let data = match known {
                        Some(data) => data,
                        None => {
                            out.files_bytes = out.files_bytes.saturating_add(file.bytes.len());
                            out.files.push(file.shown);
                            let data = Arc::new(file.bytes);
                            if let Some(id) = file.id {
                                by_id.insert(id, data.clone());
                            }
                            data
                        }
                    };
                    by_uri.insert(decoded, data.clone());
                    data
                }
            }
        };
        if data.len() < buffer.length() {
            return Err(fail(format!(
                "holds {} bytes, the file says {}",
                data.len(),
                buffer.length()
            )));
        }
        out.data.push(data);
    }
    Ok(out)
}

/// Where a material's value is, for messages.
type Fault = (String, String);

fn phong(m: &gltf::Material, file: &str, notes: &mut Vec<String>) -> Result<Material, Fault> {
    let at = m.index().map_or_else(
        || "the default material".to_owned(),
        |i| format!("materials[{i}]"),
    );
    let fault = |key: &str| {
        let place = format!("{at}.{key}");
        move |message: String| (place, message)
    };
    let pbr = m.pbr_metallic_roughness();
    let factor = pbr.base_color_factor().map(f64::from);
    if !factor.iter().all(|c| (0.0..=1.0).contains(c)) {
        return Err(fault("pbrMetallicRoughness.baseColorFactor")(format!(
            "expected 4 numbers from 0 to 1, found {factor:?}"
        )));
    }
    let [r, g, b, alpha] = factor;
    let base = Rgb::new(r, g, b);
    let metallic = values::fraction(f64::from(pbr.metallic_factor()))
        .map_err(fault("pbrMetallicRoughness.metallicFactor"))?;
    let roughness = values::fraction(f64::from(pbr.roughness_factor()))
        .map_err(fault("pbrMetallicRoughness.roughnessFactor"))?;
    let name = || for_terminal(m.name().unwrap_or("unnamed"), NAME_CHARS);
    if pbr.base_color_texture().is_some() {
        notes.push(format!(
            "{file}: material {}: textures are not used, only the base colour factor",
            name()
        ));
    }
    let transmission = match m.transmission() {
        Some(t) => values::fraction(f64::from(t.transmission_factor())).map_err(fault(
            "extensions.KHR_materials_transmission.transmissionFactor",
        ))?,
        None => 0.0,
    };
    let blended = matches!(m.alpha_mode(), gltf::material::AlphaMode::Blend);
    let transparency = if transmission > 0.0 {
        transmission
    } else if blended {
        1.0 - alpha
    } else {
        0.0
    };
    let specular = Rgb::splat(0.5).lerp(base, metallic) * (1.0 - roughness);
    let shininess = (2.0 / roughness.max(1e-3).powi(4) - 2.0).clamp(2.0, 2000.0);
    let default_ior = if transparency > 0.0 { 1.5 } else { 1.0 };
    let ior = match m.ior().map(f64::from) {
        None => default_ior,
        // KHR_materials_ior allows 0 for a surface that reflects all light,
        // which Phong cannot show.
        Some(0.0) => {
            notes.push(format!(
                "{file}: material {}: an index of refraction of 0 is not used; it refracts \
                 with {default_ior}",
                name()
            ));
            default_ior
        }
        Some(n) if n >= 1.0 => values::positive(n, "the index of refraction")
            .map_err(fault("extensions.KHR_materials_ior.ior"))?,
        Some(n) => {
            return Err(fault("extensions.KHR_materials_ior.ior")(format!(
                "the index of refraction must be at least 1 (or 0), found {n}"
            )));
        }
    };
    let material = Material {
        color: base,
        ambient: Rgb::splat(0.1),
        diffuse: Rgb::splat(0.9 * (1.0 - metallic)),
        specular,
        shininess,
        reflective: metallic * (1.0 - roughness),
        transparency,
        ior,
        fresnel: false,
    };
    values::check_material(&material).map_err(|f| {
        (
            at.clone(),
            format!("as a Phong material, {}: {}", f.field, f.message),
        )
    })?;
    Ok(material)
}

/// The three-component values of a checked position or normal accessor, as
/// `f64`: floats as they are, integers (`KHR_mesh_quantization`) as they are
/// or, for a normalized accessor, mapped to 0..1 (unsigned) or -1..1 (signed)
/// as the glTF specification says.
fn read_vec3(accessor: &gltf::Accessor, buffers: &[Buffer]) -> Result<Option<Vec<DVec3>>, String> {
    use gltf::accessor::Item;
    fn read<T: Item + Copy>(
        accessor: &gltf::Accessor,
        buffers: &[Buffer],
        value: impl Fn(T) -> f64,
    ) -> Result<Option<Vec<DVec3>>, String> {
        let Some(items) = Iter::<[T; 3]>::new(accessor.clone(), |b| {
            buffers.get(b.index()).map(|d| d.as_slice())
        }) else {
            return Ok(None);
        };
        let mut out = Vec::new();
        out.try_reserve_exact(accessor.count())
            .map_err(|_| format!("not enough memory for accessor {}", accessor.index()))?;
        out.extend(items.map(|v| DVec3::from_array(v.map(&value))));
        Ok(Some(out))
    }
    let normalized = accessor.normalized();
    // The largest value of each integer type, by which a normalized one is
    // divided.
    let scaled = |x: f64, largest: f64| {
        if normalized {
            (x / largest).max(-1.0)
        } else {
            x
        }
    };
    match accessor.data_type() {
        DataType::F32 => read(accessor, buffers, |x: f32| f64::from(x)),
        DataType::I8 => read(accessor, buffers, |x: i8| scaled(f64::from(x), 127.0)),
        DataType::U8 => read(accessor, buffers, |x: u8| scaled(f64::from(x), 255.0)),
        DataType::I16 => read(accessor, buffers, |x: i16| scaled(f64::from(x), 32767.0)),
        DataType::U16 => read(accessor, buffers, |x: u16| scaled(f64::from(x), 65535.0)),
        // Not allowed for positions or normals (`Use::allows`).
        DataType::U32 => Ok(None),
    }
}
