//! glTF 2.0 (`.gltf` with its buffers, or `.glb`), read by the gltf crate.
//!
//! The file's default scene (or its first) becomes a tree of [`GltfNode`]s:
//! every glTF node with its transform (matrix or translation, rotation and
//! scale), every mesh primitive a triangle mesh, shared by all the nodes that
//! use it (see `gltf_meshes`); the scene format places the tree in a scene.
//! Materials map to Phong by this rule:
//!
//! - `color` = base colour factor × the base colour texture;
//!   `diffuse` = 0.9 × (1 − metallic × (1 − roughness)) (a rough metal
//!   scatters broadly, like a diffuse surface of its colour);
//! - `specular` = a mix of 0.5 grey and the base colour by metallic, times
//!   (1 − roughness); `shininess` = 2 / roughness⁴ − 2 (the Phong exponent whose
//!   highlight matches a microfacet lobe of that roughness), from 2 to 2000,
//!   from the roughness factor alone (an exponent cannot vary per texel);
//! - `reflective` = metallic × (1 − roughness);
//! - metallic and roughness are the factors times the metallic-roughness
//!   texture's blue and green: with that texture, diffuse, specular and
//!   reflective follow the rule texel by texel (`texture::MetalRough`), and
//!   so does specular where a base colour texture tints a metallic surface;
//! - `emission` = emissive factor × the emissive texture;
//! - the normal texture tilts the shading normal (tangent space as glTF's,
//!   its `scale` on red and green);
//! - `transparency` = the transmission factor (KHR_materials_transmission), or
//!   1 − alpha for blended materials (the base colour texture's alpha is
//!   not used); `ior` from KHR_materials_ior (1.5 if the material is
//!   transmissive and gives none);
//! - occlusion and transmission textures, alpha masks and texture
//!   coordinate sets other than `TEXCOORD_0` get a note. Textures are read
//!   with their samplers and `KHR_texture_transform` (see `gltf_textures`).
//!
//! Where an input has a texture, the material's constant holds its mean.
//!
//! Cameras and KHR_lights_punctual lights are read with their world placement.
//! A scene uses them through `camera: { file: ... }` and `lights: [ { import:
//! { file: ... } } ]`. Lights have no fall-off in strahl, so a light's colour
//! is its glTF colour times its intensity, at most 1; spot lights shine in all
//! directions.
//!
//! Animations play, all of them at once from time 0, a later channel on the
//! same node and property overriding an earlier one (the rules, and the
//! checks on samplers, are in `gltf_animation`): a node that one moves keeps
//! its rest and its keys, and [`GltfNode::transform_at`] poses it at a time;
//! cameras and lights on moving nodes, or below them, are placed at a time by
//! [`GltfScene::cameras_at`] and [`GltfScene::lights_at`]. The fields hold the
//! poses at time 0, as the first frame of the program that made the file
//! shows them. Skins, morph targets and the channels of morph target weights
//! are not used (a note says how many there were): meshes are not deformed.
//!
//! Values are checked as the scene format checks them, within glTF's own
//! ranges (factors and light colours from 0 to 1, intensities from 0, an
//! index of refraction of at least 1; 0, which KHR_materials_ior allows for
//! a surface that only reflects, is noted and not used); an error names the
//! element, as `materials[2].pbrMetallicRoughness.baseColorFactor`, and a
//! texture index out of range (`materials[0].emissiveTexture.index`) or an
//! image that is missing or corrupt (`images[1]`, with the path tried) is
//! an error too. Buffers and images are the binary chunk, `data:` URIs or
//! files in the model's folder tree (percent-decoded first), each file read
//! once. Each accessor is decoded once and primitives of the same accessors
//! share one mesh.

use super::gltf_animation::{self, Local, Motion, Moving, Placement, Rest};
use super::gltf_checks;
pub use super::gltf_meshes::GltfMesh;
use super::gltf_meshes::{load_buffers, read_meshes};
use super::gltf_textures::{Factors, Fault, Images, material_textures};
use super::{ModelError, ModelOptions, Place, values};
use crate::camera::Projection;
use crate::light::{Light, LightKind, SpotLight};
use crate::material::{Material, Textures, mean_channel};
use crate::math::{DMat4, DVec3, Rgb, Transform};
use crate::text::{NAME_CHARS, for_terminal};
use crate::texture::PhongInput;
use glam::DVec4;
use std::collections::HashMap;
use std::f64::consts::FRAC_PI_2;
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
    /// The root nodes of the file's scene, in its order.
    pub nodes: Vec<GltfNode>,
    /// The file's materials, mapped to Phong.
    pub materials: Vec<Material>,
    /// The cameras, in the file's order, placed as at time 0
    /// ([`GltfScene::cameras_at`]).
    pub cameras: Vec<GltfCamera>,
    /// The punctual lights, placed as at time 0 ([`GltfScene::lights_at`]).
    pub lights: Vec<Light>,
    /// What was skipped or changed.
    pub notes: Vec<String>,
    /// Those of `notes` about the file's materials: moot where the scene
    /// sets the import's material.
    pub material_notes: Vec<String>,
    /// The buffer and image files beside it that were read (each once),
    /// which a checkpoint's fingerprint covers too.
    pub also_read: Vec<PathBuf>,
    /// Every camera of the scene's nodes, to be placed at a time.
    camera_rigs: Vec<CameraRig>,
    /// Every light of the scene's nodes, to be placed at a time.
    light_rigs: Vec<LightRig>,
    /// The last key time of the channels that move its nodes.
    duration: f64,
    /// Whether some node of the scene moves.
    animated: bool,
}

impl GltfScene {
    /// The cameras at `time` seconds, in the file's order: those on moving
    /// nodes (or below them) where the animations have them then. A camera
    /// whose node, or a node above it, is singular at `time` (not drawn)
    /// is left out, as one whose view direction has no length.
    #[must_use]
    pub fn cameras_at(&self, time: f64) -> Vec<GltfCamera> {
        self.camera_rigs
            .iter()
            .filter_map(|rig| rig.at(time))
            .collect()
    }

    /// The punctual lights at `time` seconds, placed as the animations
    /// have them then; left out as [`GltfScene::cameras_at`] leaves out
    /// cameras.
    #[must_use]
    pub fn lights_at(&self, time: f64) -> Vec<Light> {
        self.light_rigs
            .iter()
            .filter_map(|rig| rig.at(time))
            .collect()
    }

    /// The time in seconds of the last key of the animation channels that
    /// move the scene's nodes (0 if none do); after it, everything holds
    /// still.
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Whether an animation moves some node of the scene.
    #[must_use]
    pub fn is_animated(&self) -> bool {
        self.animated
    }
}

/// A node of a glTF scene: its meshes and child nodes, in its own space.
#[derive(Clone, Debug, Default)]
pub struct GltfNode {
    /// Its name in the file, if it has one.
    pub name: Option<String>,
    /// Where its space sits in its parent's: at time 0 for a moving node
    /// (the identity if its pose is singular then, when
    /// [`GltfNode::transform_at`] says `None`).
    pub transform: Transform,
    /// The primitives of its mesh.
    pub meshes: Vec<GltfMesh>,
    /// Its children, in the file's order.
    pub children: Vec<GltfNode>,
    /// How it moves, if an animation moves it.
    motion: Option<Arc<Motion>>,
}

impl GltfNode {
    /// Where its space sits in its parent's at `time` seconds: its
    /// [`transform`](GltfNode::transform) if no animation moves it, else
    /// its pose then, or `None` where that pose is singular (a scale keyed
    /// to 0): the node and all below it are not drawn at that time.
    #[must_use]
    pub fn transform_at(&self, time: f64) -> Option<Transform> {
        match &self.motion {
            None => Some(self.transform),
            Some(motion) => motion.transform_at(time),
        }
    }

    /// Whether an animation moves this node (not counting its ancestors).
    #[must_use]
    pub fn is_animated(&self) -> bool {
        self.motion.is_some()
    }
}

/// A camera as a node holds it, placed at a time by the node's placement.
#[derive(Clone, Debug)]
struct CameraRig {
    name: String,
    projection: Projection,
    placement: Placement,
}

impl CameraRig {
    /// The camera at `time`, if its node is drawn then and its directions
    /// have lengths.
    fn at(&self, time: f64) -> Option<GltfCamera> {
        let world = self.placement.world_at(time)?;
        Some(GltfCamera {
            name: self.name.clone(),
            position: world.transform_point3(DVec3::ZERO),
            forward: world.transform_vector3(-DVec3::Z).try_normalize()?,
            up: world.transform_vector3(DVec3::Y).try_normalize()?,
            projection: self.projection,
        })
    }
}

/// What kind of light a node holds, in the node's space.
#[derive(Clone, Copy, Debug)]
enum LocalLight {
    Directional,
    Point,
    /// The half-angles of its cone, checked.
    Spot {
        inner: f64,
        outer: f64,
    },
}

/// A light as a node holds it, placed at a time by the node's placement.
#[derive(Clone, Debug)]
struct LightRig {
    kind: LocalLight,
    color: Rgb,
    placement: Placement,
}

impl LightRig {
    /// The light at `time`, if its node is drawn then and its direction has
    /// a length.
    fn at(&self, time: f64) -> Option<Light> {
        let world = self.placement.world_at(time)?;
        let kind = match self.kind {
            LocalLight::Directional => LightKind::Directional {
                direction: world.transform_vector3(-DVec3::Z).try_normalize()?,
            },
            LocalLight::Point => LightKind::Point {
                position: world.transform_point3(DVec3::ZERO),
            },
            LocalLight::Spot { inner, outer } => {
                let position = world.transform_point3(DVec3::ZERO);
                let axis = world.transform_vector3(-DVec3::Z);
                LightKind::Spot(SpotLight::new(position, axis, inner, outer, 0.0)?)
            }
        };
        Some(Light::new(kind, self.color))
    }
}

/// Reads the glTF file at `path` with the default [`ModelOptions`].
pub fn load_gltf(path: &Path) -> Result<GltfScene, ModelError> {
    load_gltf_with(path, &ModelOptions::default())
}

/// Reads the glTF file at `path` as `options` say: its buffer and image
/// files only from its own folder tree (or the folders `options` allow),
/// each file at most `options.max_file_bytes`, each image at most
/// `options.max_texture_pixels`.
pub fn load_gltf_with(path: &Path, options: &ModelOptions) -> Result<GltfScene, ModelError> {
    let bytes = super::read_model(path, options)?;
    let mut gltf = gltf_checks::open(path, &bytes)?;
    let file_bytes = bytes.len();
    drop(bytes);
    let buffers = load_buffers(path, &mut gltf, options)?;
    let shown = path.display().to_string();
    let mut notes = Vec::new();
    // What strahl does not show: said once, by name.
    let unused: Vec<String> = [
        ("skins", gltf.skins().len()),
        (
            "morph targets",
            gltf.meshes()
                .flat_map(|m| m.primitives())
                .map(|p| p.morph_targets().len())
                .sum(),
        ),
        (
            "animation channels of morph target weights",
            gltf_animation::weight_channels(&gltf),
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
    let mut images = Images::new(path, &gltf, &buffers.data, options);
    let mut material_notes = Vec::new();
    let materials: Vec<Material> = gltf
        .materials()
        .map(|m| {
            phong(&m, &shown, &mut material_notes, &mut images)
                .map_err(|(place, m)| ModelError::new(path, Some(Place::Key(place)), m))
        })
        .collect::<Result<_, _>>()?;
    notes.extend(material_notes.iter().cloned());
    let mut also_read = buffers.files.clone();
    also_read.append(&mut images.files);
    drop(images);
    let reads_uv: Vec<bool> = materials.iter().map(Material::reads_uv).collect();

    let meshes = read_meshes(path, &gltf, &buffers, file_bytes, &reads_uv, &mut notes)?;

    let scene = gltf
        .default_scene()
        .or_else(|| gltf.scenes().next())
        .ok_or_else(|| ModelError::new(path, None, "the file has no scene"))?;
    let moving = if gltf.animations().len() > 0 {
        let in_scene = gltf_animation::scene_members(&scene, gltf.nodes().len());
        let held = file_bytes.saturating_add(buffers.files_bytes);
        gltf_animation::read_animations(path, &gltf, &buffers.data, held, &in_scene)?
    } else {
        Moving::new()
    };
    let mut import = Import {
        path,
        meshes: &meshes,
        moving,
        cameras: Vec::new(),
        lights: Vec::new(),
        notes,
        visited: vec![false; gltf.nodes().len()],
        duration: 0.0,
        animated: false,
    };
    let nodes = scene
        .nodes()
        .map(|node| import.node(&node, &Placement::default(), 0))
        .collect::<Result<_, _>>()?;
    Ok(GltfScene {
        nodes,
        materials,
        cameras: import.cameras.iter().filter_map(|c| c.at(0.0)).collect(),
        lights: import.lights.iter().filter_map(|l| l.at(0.0)).collect(),
        notes: import.notes,
        material_notes,
        also_read,
        camera_rigs: import.cameras,
        light_rigs: import.lights,
        duration: import.duration,
        animated: import.animated,
    })
}

struct Import<'a> {
    path: &'a Path,
    meshes: &'a HashMap<usize, Vec<GltfMesh>>,
    /// The tracks of the nodes that animations move, taken as they are
    /// placed.
    moving: Moving,
    cameras: Vec<CameraRig>,
    lights: Vec<LightRig>,
    notes: Vec<String>,
    /// The last key time of the motions placed, and whether there is one.
    duration: f64,
    animated: bool,
    /// The nodes placed so far, by index: glTF nodes form trees, so a node
    /// reached twice (two parents, or listed twice) is an error. Without the
    /// check, a chain of nodes each naming the next twice doubles the scene
    /// at every level.
    visited: Vec<bool>,
}

impl Import<'_> {
    /// A glTF node and its descendants; `parent` is the placement of the
    /// space above it (for cameras and lights).
    fn node(
        &mut self,
        node: &gltf::Node,
        parent: &Placement,
        depth: usize,
    ) -> Result<GltfNode, ModelError> {
        let place = || {
            Some(Place::Element {
                kind: "node",
                index: node.index(),
            })
        };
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
        let (transform, local, motion) = match self.moving.remove(&node.index()) {
            Some((tracks, channel)) => {
                let rest = rest_pose(node).ok_or_else(|| {
                    ModelError::new(
                        self.path,
                        Some(Place::Key(format!("nodes[{}].matrix", node.index()))),
                        format!(
                            "the node is animated ({channel}), and its matrix is not a \
                             translation, rotation and scale, which is all the format \
                             allows an animated node"
                        ),
                    )
                })?;
                let motion = Arc::new(Motion::new(rest, tracks));
                self.duration = self.duration.max(motion.end());
                self.animated = true;
                // A pose singular at time 0 is not drawn then (`transform_at`).
                let transform = motion.transform_at(0.0).unwrap_or_default();
                (transform, Local::Moving(motion.clone()), Some(motion))
            }
            None => {
                let local =
                    DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
                match Transform::from_matrix(local) {
                    Ok(t) => (t, Local::Fixed(local), None),
                    Err(e) => {
                        let name = for_terminal(node.name().unwrap_or("unnamed"), NAME_CHARS);
                        self.notes.push(format!(
                            "{}: node {} ({name}): {e}; it is not drawn",
                            self.path.display(),
                            node.index()
                        ));
                        // An empty node, as a node without content would be.
                        return Ok(GltfNode::default());
                    }
                }
            }
        };
        let placement = parent.then(local);
        if let Some(camera) = node.camera() {
            self.camera(&camera, &placement);
        }
        if let Some(light) = node.light() {
            self.light(&light, &placement)?;
        }
        let meshes = node
            .mesh()
            .and_then(|mesh| self.meshes.get(&mesh.index()))
            .cloned()
            .unwrap_or_default();
        let children = node
            .children()
            .map(|child| self.node(&child, &placement, depth + 1))
            .collect::<Result<_, _>>()?;
        Ok(GltfNode {
            name: node.name().map(str::to_owned),
            transform,
            meshes,
            children,
            motion,
        })
    }

    /// Collects a camera as the file has it, on a node placed by
    /// `placement`; it is checked (by [`crate::camera::Camera::look_at`])
    /// only if the scene uses it.
    fn camera(&mut self, camera: &gltf::Camera, placement: &Placement) {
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
        self.cameras.push(CameraRig {
            name,
            projection,
            placement: placement.clone(),
        });
    }

    /// Collects and checks a light, on a node placed by `placement`.
    fn light(
        &mut self,
        light: &gltf::khr_lights_punctual::Light,
        placement: &Placement,
    ) -> Result<(), ModelError> {
        use gltf::khr_lights_punctual::Kind;
        let at = format!("extensions.KHR_lights_punctual.lights[{}]", light.index());
        let path = self.path;
        let fault = |key: &str| {
            let place = Some(Place::Key(format!("{at}.{key}")));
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
            Kind::Directional => LocalLight::Directional,
            Kind::Point => LocalLight::Point,
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                // Half-angles from the axis, as a spot's `radius` and
                // `falloff`; the glTF defaults are 0 and π/4.
                let (inner, outer) = (f64::from(inner_cone_angle), f64::from(outer_cone_angle));
                if !(0.0..=FRAC_PI_2).contains(&outer) || !(0.0..=outer).contains(&inner) {
                    return Err(fault("spot")(format!(
                        "expected 0 <= innerConeAngle <= outerConeAngle <= π/2, found {inner} and {outer}"
                    )));
                }
                LocalLight::Spot { inner, outer }
            }
        };
        // Its colours, which are all `check_light` reads, are the same
        // wherever it stands.
        let stand_in = Light::new(
            LightKind::Point {
                position: DVec3::ZERO,
            },
            color,
        );
        values::check_light(&stand_in).map_err(|f| {
            ModelError::new(
                self.path,
                Some(Place::Key(at.clone())),
                format!("{}: {}", f.field, f.message),
            )
        })?;
        self.lights.push(LightRig {
            kind,
            color,
            placement: placement.clone(),
        });
        Ok(())
    }
}

/// The translation, rotation and scale of `node` at rest, from its matrix
/// if it has one (`None` if that matrix is not a translation × rotation ×
/// scale).
fn rest_pose(node: &gltf::Node) -> Option<Rest> {
    match node.transform() {
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => Some(Rest {
            translation: DVec3::from_array(translation.map(f64::from)),
            rotation: DVec4::from_array(rotation.map(f64::from)),
            scale: DVec3::from_array(scale.map(f64::from)),
        }),
        gltf::scene::Transform::Matrix { matrix } => {
            let m = DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)));
            let (scale, rotation, translation) = m.to_scale_rotation_translation();
            let again = DMat4::from_scale_rotation_translation(scale, rotation, translation);
            let size = m.to_cols_array().iter().fold(1.0f64, |a, x| a.max(x.abs()));
            let error = (again - m)
                .to_cols_array()
                .iter()
                .fold(0.0f64, |a, x| a.max(x.abs()));
            // Not a number (a singular matrix) fails too.
            (error <= 1e-6 * size).then_some(Rest {
                translation,
                rotation: DVec4::from(rotation),
                scale,
            })
        }
    }
}

/// The Phong material of glTF material `m` (by the rule in the module's
/// comment), its textures read through `images`.
fn phong(
    m: &gltf::Material,
    file: &str,
    notes: &mut Vec<String>,
    images: &mut Images,
) -> Result<Material, Fault> {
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
    let emission = m.emissive_factor().map(f64::from);
    if !emission.iter().all(|c| (0.0..=1.0).contains(c)) {
        return Err(fault("emissiveFactor")(format!(
            "expected 3 numbers from 0 to 1, found {emission:?}"
        )));
    }
    let factors = Factors {
        base,
        metallic,
        roughness,
        emission: Rgb::from_array(emission),
    };
    let textures = material_textures(m, &at, &factors, images, file, notes)?;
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
    let rule = |input: PhongInput| input.value(base, metallic, roughness);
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
    let mut material = Material {
        color: base,
        ambient: Rgb::splat(0.1),
        diffuse: rule(PhongInput::Diffuse),
        specular: rule(PhongInput::Specular),
        shininess,
        reflective: rule(PhongInput::Reflective).x,
        transparency,
        ior,
        fresnel: false,
        emission: factors.emission,
        ..Material::default()
    };
    if let Some(textures) = textures {
        set_means(&mut material, &textures);
        material.textures = Some(Arc::new(textures));
    }
    values::check_material(&material).map_err(|f| {
        (
            at.clone(),
            format!("as a Phong material, {}: {}", f.field, f.message),
        )
    })?;
    Ok(material)
}

/// The constants of `material` where `textures` has a pattern: the
/// pattern's mean, for what reads the material without a point.
fn set_means(material: &mut Material, textures: &Textures) {
    let colours = [
        (&textures.color, &mut material.color),
        (&textures.diffuse, &mut material.diffuse),
        (&textures.specular, &mut material.specular),
        (&textures.emission, &mut material.emission),
    ];
    for (pattern, constant) in colours {
        if let Some(p) = pattern {
            *constant = p.mean();
        }
    }
    if let Some(p) = &textures.reflective {
        material.reflective = mean_channel(p.mean()).clamp(0.0, 1.0);
    }
}
