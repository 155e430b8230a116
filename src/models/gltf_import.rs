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

use super::gltf_checks::{self, Use};
use super::{MeshPart, ModelError, Smoothing, build_mesh, report_note};
use crate::camera::Projection;
use crate::geometry::Primitive;
use crate::light::{Light, LightKind};
use crate::material::{Material, MaterialId};
use crate::math::{DMat4, DVec3, Rgb, Transform};
use crate::scene::{Node, SceneGraph};
use base64::Engine as _;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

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

/// Reads the glTF file at `path`.
pub fn load_gltf(path: &Path) -> Result<GltfScene, ModelError> {
    super::require_file(path)?;
    let gltf = gltf_checks::open(path)?;
    let quantized = gltf_checks::quantized(&gltf);
    let (buffers, also_read) = load_buffers(path, &gltf)?;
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
        .map(|m| phong(&m, &shown, &mut notes))
        .collect();

    // Every mesh once; nodes that use it share its primitives.
    let mut meshes: HashMap<usize, Vec<MeshPart>> = HashMap::new();
    for mesh in gltf.meshes() {
        let mut parts = Vec::new();
        for (p, primitive) in mesh.primitives().enumerate() {
            let place = format!("mesh {} primitive {p}", mesh.index());
            let Some(position_accessor) = primitive.get(&gltf::Semantic::Positions) else {
                notes.push(format!("{shown}: {place}: has no positions, skipped"));
                continue;
            };
            // What the reader below would trust, checked first.
            let malformed = |m: String| ModelError::new(path, Some(place.clone()), m);
            let normal_accessor = primitive.get(&gltf::Semantic::Normals);
            let accessors = [
                Some((position_accessor.clone(), Use::Positions)),
                normal_accessor.clone().map(|a| (a, Use::Normals)),
                primitive.indices().map(|a| (a, Use::Indices)),
            ];
            for (accessor, what) in accessors.into_iter().flatten() {
                gltf_checks::check_accessor(&accessor, what, &buffers, quantized)
                    .map_err(malformed)?;
            }
            let reader = primitive.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
            let Some(vertices) = read_vec3(&position_accessor, &buffers) else {
                return Err(malformed("its positions cannot be read".into()));
            };
            let normals = normal_accessor.and_then(|a| read_vec3(&a, &buffers));
            let indices: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
                None => (0..vertices.len() as u32).collect(),
            };
            let triangles = match primitive.mode() {
                gltf::mesh::Mode::Triangles => indices
                    .chunks_exact(3)
                    .map(|t| [t[0], t[1], t[2]])
                    .collect(),
                gltf::mesh::Mode::TriangleStrip => (2..indices.len())
                    .map(|i| {
                        if i % 2 == 0 {
                            [indices[i - 2], indices[i - 1], indices[i]]
                        } else {
                            [indices[i - 1], indices[i - 2], indices[i]]
                        }
                    })
                    .collect(),
                gltf::mesh::Mode::TriangleFan => (2..indices.len())
                    .map(|i| [indices[0], indices[i - 1], indices[i]])
                    .collect(),
                other => {
                    notes.push(format!(
                        "{shown}: {place}: {other:?} primitives are not drawn"
                    ));
                    continue;
                }
            };
            let name = mesh
                .name()
                .map_or_else(|| place.clone(), |n| format!("{n} (primitive {p})"));
            let loaded = build_mesh(
                name,
                vertices,
                normals,
                triangles,
                Smoothing::AsInFile,
                None,
            );
            notes.extend(report_note(&shown, &loaded));
            let material = primitive.material().index().map(|i| MaterialId(i as u32));
            parts.push((loaded.mesh, material));
        }
        meshes.insert(mesh.index(), parts);
    }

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
        also_read,
    })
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
        if depth > crate::scene::Scene::MAX_NESTING {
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
                let name = node.name().unwrap_or("unnamed");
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
            self.light(&light, &world);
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

    fn light(&mut self, light: &gltf::khr_lights_punctual::Light, world: &DMat4) {
        use gltf::khr_lights_punctual::Kind;
        let color = Rgb::from_array(light.color().map(f64::from))
            * f64::from(light.intensity()).clamp(0.0, 1.0);
        let kind = match light.kind() {
            Kind::Directional => match world.transform_vector3(-DVec3::Z).try_normalize() {
                Some(direction) => LightKind::Directional { direction },
                None => return,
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
        self.lights.push(Light {
            kind,
            diffuse: color,
            specular: color,
        });
    }
}

/// The file's buffers (the binary chunk of a `.glb`, embedded `data:` URIs, or
/// files beside the `.gltf`), and the files beside `path` read for them.
fn load_buffers(
    path: &Path,
    gltf: &gltf::Gltf,
) -> Result<(Vec<Vec<u8>>, Vec<PathBuf>), ModelError> {
    let mut out = Vec::new();
    let mut files = Vec::new();
    for buffer in gltf.buffers() {
        let place = Some(format!("buffer {}", buffer.index()));
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                ModelError::new(
                    path,
                    place.clone(),
                    "refers to a binary chunk the file does not have",
                )
            })?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let encoded = uri.split_once(";base64,").map(|(_, d)| d).ok_or_else(|| {
                    ModelError::new(path, place.clone(), "a data URI must be base64")
                })?;
                base64::engine::general_purpose::STANDARD
                    .decode(encoded)
                    .map_err(|e| {
                        ModelError::new(path, place.clone(), format!("bad base64 data: {e}"))
                    })?
            }
            gltf::buffer::Source::Uri(uri) => {
                // A URI, so `%20` stands for a space and so on.
                let decoded = percent_encoding::percent_decode_str(uri).decode_utf8_lossy();
                let file = path.parent().unwrap_or(Path::new(".")).join(&*decoded);
                let data = std::fs::read(&file).map_err(|e| {
                    ModelError::new(
                        path,
                        place.clone(),
                        format!("cannot read {} (tried {}): {e}", uri, file.display()),
                    )
                })?;
                files.push(file);
                data
            }
        };
        if data.len() < buffer.length() {
            return Err(ModelError::new(
                path,
                place,
                format!(
                    "holds {} bytes, the file says {}",
                    data.len(),
                    buffer.length()
                ),
            ));
        }
        out.push(data);
    }
    Ok((out, files))
}

fn phong(m: &gltf::Material, file: &str, notes: &mut Vec<String>) -> Material {
    let pbr = m.pbr_metallic_roughness();
    let [r, g, b, alpha] = pbr.base_color_factor().map(f64::from);
    let base = Rgb::new(r, g, b);
    let metallic = f64::from(pbr.metallic_factor()).clamp(0.0, 1.0);
    let roughness = f64::from(pbr.roughness_factor()).clamp(0.0, 1.0);
    if pbr.base_color_texture().is_some() {
        notes.push(format!(
            "{file}: material {}: textures are not used, only the base colour factor",
            m.name().unwrap_or("unnamed")
        ));
    }
    let transmission = m
        .transmission()
        .map_or(0.0, |t| f64::from(t.transmission_factor()));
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
    Material {
        color: base,
        ambient: Rgb::splat(0.1),
        diffuse: Rgb::splat(0.9 * (1.0 - metallic)),
        specular,
        shininess,
        reflective: metallic * (1.0 - roughness),
        transparency: transparency.clamp(0.0, 1.0),
        ior: m
            .ior()
            .map_or(if transparency > 0.0 { 1.5 } else { 1.0 }, f64::from),
        fresnel: false,
    }
}

/// The three-component values of a checked position or normal accessor, as
/// `f64`: floats as they are, integers (`KHR_mesh_quantization`) as they are
/// or, for a normalized accessor, mapped to 0..1 (unsigned) or -1..1 (signed)
/// as the glTF specification says.
fn read_vec3(accessor: &gltf::Accessor, buffers: &[Vec<u8>]) -> Option<Vec<DVec3>> {
    use gltf::accessor::{DataType, Item, Iter};
    fn read<T: Item + Copy>(
        accessor: &gltf::Accessor,
        buffers: &[Vec<u8>],
        value: impl Fn(T) -> f64,
    ) -> Option<Vec<DVec3>> {
        let items = Iter::<[T; 3]>::new(accessor.clone(), |b| {
            buffers.get(b.index()).map(Vec::as_slice)
        })?;
        Some(items.map(|v| DVec3::from_array(v.map(&value))).collect())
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
        DataType::U32 => None,
    }
}
