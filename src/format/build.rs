//! From the file's plain types to a validated [`SceneGraph`]: names resolved,
//! every value checked, transforms composed. Errors name the scene path of the
//! value they reject; the loader turns the path into a line and column.

use super::ast::{self, ColorDef, Count, Number, Numbers};
use super::de::decode;
use super::error::NodeError;
use super::path::{Path, Segment, format_segments};
use super::tree::{NodeRef, Value};
use crate::camera::{Camera, Projection};
use crate::geometry::{Cone, Cuboid, Plane, Polyhedron, Primitive, RegularSolid, Sphere};
use crate::input::{AllowedPaths, FileId};
use crate::light::{Light, LightKind};
use crate::limits::{Limits, MAX_DEPTH, MAX_IMAGE_SIDE};
use crate::material::{Material, MaterialId};
use crate::math::{DMat4, DVec3, Rgb, Transform};
use crate::models::{
    GltfScene, MeshPart, ModelError, ModelOptions, Smoothing, load_gltf_with, load_meshes_with,
    report_note, values,
};
use crate::scene::{DefineId, Node, NodeContent, RenderSettings, SceneGraph};
use crate::text::closest;
use std::collections::BTreeMap;
use std::collections::HashMap;
use std::sync::Arc;

/// Why a value cannot be used: invalid, with the path to it (the loader finds
/// its place in the tree), or already placed by the decoder.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum BuildError {
    Invalid {
        path: Vec<Segment>,
        message: String,
        suggestion: Option<String>,
    },
    Decode(NodeError),
}

impl BuildError {
    fn invalid(path: &Path, message: impl Into<String>) -> Self {
        BuildError::Invalid {
            path: path.segments(),
            message: message.into(),
            suggestion: None,
        }
    }

    /// Places the error in the file by looking its path up in the tree.
    fn located(self, root: NodeRef) -> NodeError {
        match self {
            BuildError::Decode(e) => e,
            BuildError::Invalid {
                path,
                message,
                suggestion,
            } => NodeError {
                message,
                suggestion,
                location: Some(root.find(&path).location()),
                path: Some(format_segments(&path)),
            },
        }
    }
}

type Result<T> = std::result::Result<T, BuildError>;

fn fail<T>(path: &Path, message: impl Into<String>) -> Result<T> {
    Err(BuildError::invalid(path, message))
}

/// The keys of a node that say what it is.
const NODE_KINDS: [&str; 11] = [
    "sphere",
    "plane",
    "box",
    "ellipsoid",
    "polyhedron",
    "cylinder",
    "cone",
    "mesh",
    "import",
    "group",
    "instance",
];

/// Validates the file and composes its scene graph. `root` is the file's tree:
/// `define` and `objects` are decoded from it one entry at a time.
pub(crate) fn build(
    file: &ast::SceneFile,
    root: NodeRef,
    limits: &Limits,
    allowed: &AllowedPaths,
    base: &std::path::Path,
) -> std::result::Result<SceneGraph, NodeError> {
    build_graph(file, root, limits, allowed, base).map_err(|e| e.located(root))
}

fn build_graph(
    file: &ast::SceneFile,
    root: NodeRef,
    limits: &Limits,
    allowed: &AllowedPaths,
    base: &std::path::Path,
) -> Result<SceneGraph> {
    let top = Path::Root;
    let mut models = Models::new(
        base,
        ModelOptions {
            max_file_bytes: limits.max_scene_bytes,
            allowed: allowed.clone(),
        },
    );
    let camera = camera(&file.camera, &top.key("camera"), &mut models)?;
    let mut graph = SceneGraph::new(camera);
    if let Some(image) = &file.image {
        let path = top.key("image");
        let s = settings(image, &path)?;
        limits
            .check_pixels(s.width, s.height)
            .map_err(|m| BuildError::invalid(&path, m))?;
        limits
            .check_samples(s.samples)
            .map_err(|m| BuildError::invalid(&path.key("samples"), m))?;
        graph.settings = s;
    }
    if let Some(c) = &file.background {
        graph.background = color(c, &top.key("background"))?;
    }
    if let Some(c) = &file.ambient {
        graph.ambient = color(c, &top.key("ambient"))?;
    }
    let lights_path = top.key("lights");
    for (i, light_def) in file.lights.iter().enumerate() {
        let path = lights_path.index(i);
        match light_def {
            ast::LightDef::Import(f) => {
                let scene = models.gltf(&f.file, &path.key("import").key("file"))?;
                graph.lights.extend(scene.lights.iter().copied());
            }
            other => graph.lights.push(light(other, &path)?),
        }
    }

    let mut builder = Builder {
        graph,
        material_names: BTreeMap::new(),
        define_names: BTreeMap::new(),
        models,
        placed_meshes: HashMap::new(),
        placed_imports: HashMap::new(),
    };
    let materials_path = top.key("materials");
    for (name, def) in &file.materials {
        let m = material(def, &materials_path.key(name))?;
        let id = builder.graph.add_material(m);
        builder.material_names.insert(name.clone(), id);
    }

    // Names first, so that defines can instance each other in any order.
    let define_path = top.key("define");
    let defines = match top_level(root, "define") {
        None => Vec::new(),
        Some(node) => named_entries(node, &define_path)?,
    };
    for (i, (name, _)) in defines.iter().enumerate() {
        builder
            .define_names
            .insert((*name).to_owned(), DefineId(i as u32));
    }
    for (name, node) in &defines {
        let path = define_path.key(name);
        let def: ast::NodeDef = decode(*node, &path).map_err(BuildError::Decode)?;
        let built = builder.node(&def, &path, 1)?;
        builder.graph.define(built);
    }
    check_instance_cycles(&builder.graph, &defines, &define_path)?;

    let objects_path = top.key("objects");
    let objects =
        top_level(root, "objects").expect("the decoder checked that `objects` is present");
    let Value::Seq(items) = objects.value() else {
        return fail(
            &objects_path,
            format!("expected a list of nodes, found {}", objects.describe()),
        );
    };
    builder.graph.objects.reserve(items.len());
    for i in 0..items.len() {
        let path = objects_path.index(i);
        let item = items.get(i).expect("index in range");
        let def: ast::NodeDef = decode(item, &path).map_err(BuildError::Decode)?;
        let built = builder.node(&def, &path, 1)?;
        builder.graph.objects.push(built);
    }
    let mut graph = builder.graph;
    graph.notes.append(&mut builder.models.notes);
    graph.sources = builder.models.sources;
    Ok(graph)
}

/// The value of a top-level key.
fn top_level<'t>(root: NodeRef<'t>, key: &str) -> Option<NodeRef<'t>> {
    match root.value() {
        Value::Map(entries) => entries.find(key),
        _ => None,
    }
}

/// The entries of a mapping from names to values, in file order.
fn named_entries<'t>(node: NodeRef<'t>, path: &Path) -> Result<Vec<(&'t str, NodeRef<'t>)>> {
    let Value::Map(entries) = node.value() else {
        return fail(
            path,
            format!(
                "expected a mapping from names to nodes, found {}",
                node.describe()
            ),
        );
    };
    (0..entries.len())
        .map(|i| {
            let (key, value) = entries.get(i).expect("index in range");
            match key.value() {
                Value::Str(name) => Ok((name, value)),
                _ => Err(BuildError::Decode(
                    NodeError::new(format!("names must be text, found {}", key.describe()))
                        .at(key.location(), || path.to_string()),
                )),
            }
        })
        .collect()
}

struct Builder {
    graph: SceneGraph,
    material_names: BTreeMap<String, MaterialId>,
    define_names: BTreeMap<String, DefineId>,
    models: Models,
    /// Meshes of each file (and smoothing) with the ids of their materials in
    /// the graph's table, so a file used twice, however spelled, is read and
    /// stored once.
    placed_meshes: HashMap<(FileId, Smoothing), Vec<MeshPart>>,
    /// The root node of each imported glTF file, its materials in the table.
    placed_imports: HashMap<FileId, Node>,
}

/// Model files read while building, each once, relative to the scene's folder.
struct Models {
    base: std::path::PathBuf,
    /// How model files are read: the size bound, the folders allowed.
    options: ModelOptions,
    gltf: HashMap<FileId, Arc<GltfScene>>,
    /// What the glTF files read so far had to leave out, once per file,
    /// whatever the scene takes from them (objects, lights or a camera).
    notes: Vec<String>,
    /// Every model file read, once, in order (see [`SceneGraph::sources`]).
    sources: Vec<std::path::PathBuf>,
    /// The identities of the files in `sources`.
    source_ids: std::collections::HashSet<FileId>,
}

impl Models {
    fn new(base: &std::path::Path, options: ModelOptions) -> Self {
        Models {
            base: base.to_path_buf(),
            options,
            gltf: HashMap::new(),
            notes: Vec::new(),
            sources: Vec::new(),
            source_ids: std::collections::HashSet::new(),
        }
    }

    /// The path of a model file the scene names (any path: the scene's
    /// author chose it), and its identity if it exists.
    fn resolve(&self, file: &str) -> (std::path::PathBuf, Option<FileId>) {
        let resolved = self.base.join(file);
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

    fn gltf(&mut self, file: &str, path: &Path) -> Result<Arc<GltfScene>> {
        let (resolved, id) = self.resolve(file);
        if let Some(scene) = id.as_ref().and_then(|id| self.gltf.get(id)) {
            return Ok(scene.clone());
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
            load_gltf_with(&resolved, &self.options).map_err(|e| model_error(path, file, &e))?,
        );
        self.notes.extend(scene.notes.iter().cloned());
        self.add_sources(std::iter::once(&resolved).chain(&scene.also_read));
        if let Some(id) = id {
            self.gltf.insert(id, scene.clone());
        }
        Ok(scene)
    }
}

/// A file name from the scene, safe to print.
fn shown(file: &str) -> String {
    crate::text::for_terminal(file, 1024)
}

/// A model file's error, placed at the scene's key that names the file.
fn model_error(path: &Path, file: &str, e: &ModelError) -> BuildError {
    BuildError::invalid(path, format!("cannot use `{}`: {e}", shown(file)))
}

impl Builder {
    fn node(&mut self, def: &ast::NodeDef, path: &Path, depth: usize) -> Result<Node> {
        if depth > crate::limits::MAX_NESTING {
            return fail(
                path,
                format!(
                    "groups and instances nest more than {} levels deep",
                    crate::limits::MAX_NESTING
                ),
            );
        }
        let given: Vec<&str> = [
            def.sphere.is_some(),
            def.plane.is_some(),
            def.cuboid.is_some(),
            def.ellipsoid.is_some(),
            def.polyhedron.is_some(),
            def.cylinder.is_some(),
            def.cone.is_some(),
            def.mesh.is_some(),
            def.import.is_some(),
            def.group.is_some(),
            def.instance.is_some(),
        ]
        .iter()
        .zip(NODE_KINDS)
        .filter_map(|(present, name)| present.then_some(name))
        .collect();
        match given.as_slice() {
            [] => {
                return fail(
                    path,
                    format!("a node needs one of {}", super::error::one_of(&NODE_KINDS)),
                );
            }
            [_] => {}
            [first, second, ..] => {
                return fail(
                    path,
                    format!("a node is one thing, but this one has both `{first}` and `{second}`"),
                );
            }
        }

        let mut transform = match &def.transform {
            Some(ops) => transform(ops, &path.key("transform"))?,
            None => Transform::IDENTITY,
        };
        let content = if let Some(s) = &def.sphere {
            NodeContent::Shape(Primitive::Sphere(sphere(s, &path.key("sphere"))?))
        } else if let Some(p) = &def.plane {
            NodeContent::Shape(Primitive::Plane(plane(p, &path.key("plane"))?))
        } else if let Some(b) = &def.cuboid {
            NodeContent::Shape(Primitive::Cuboid(cuboid(b, &path.key("box"))?))
        } else if let Some(e) = &def.ellipsoid {
            // The unit sphere, stretched and moved (seed §3.4.4).
            let placement = ellipsoid(e, &path.key("ellipsoid"))?;
            transform = placement.then(&transform);
            NodeContent::Shape(Primitive::Sphere(Sphere::new(DVec3::ZERO, 1.0)))
        } else if let Some(p) = &def.polyhedron {
            NodeContent::Shape(Primitive::Polyhedron(polyhedron(
                p,
                &path.key("polyhedron"),
            )?))
        } else if let Some(c) = &def.cylinder {
            let (cone, placement) = cylinder(c, &path.key("cylinder"))?;
            transform = placement.then(&transform);
            NodeContent::Shape(Primitive::Cone(cone))
        } else if let Some(c) = &def.cone {
            let (cone, placement) = cone(c, &path.key("cone"))?;
            transform = placement.then(&transform);
            NodeContent::Shape(Primitive::Cone(cone))
        } else if let Some(m) = &def.mesh {
            NodeContent::Group(self.mesh_nodes(
                m,
                def.material.is_some(),
                &path.key("mesh").key("file"),
            )?)
        } else if let Some(f) = &def.import {
            let root = self.import_root(&f.file, &path.key("import").key("file"))?;
            // A node's own material replaces the file's in all it imports.
            let root = if def.material.is_some() {
                root.map_materials(&|_| None)
            } else {
                root
            };
            NodeContent::Group(vec![root])
        } else if let Some(children) = &def.group {
            let group_path = path.key("group");
            let mut nodes = Vec::with_capacity(children.len());
            for (i, child) in children.iter().enumerate() {
                nodes.push(self.node(child, &group_path.index(i), depth + 1)?);
            }
            NodeContent::Group(nodes)
        } else if let Some(name) = &def.instance {
            NodeContent::Instance(self.define_id(name, &path.key("instance"))?)
        } else {
            unreachable!("one node kind was checked to be present")
        };
        let material = match &def.material {
            None => None,
            Some(m) => Some(self.material_ref(m, &path.key("material"))?),
        };
        let mut node = match content {
            NodeContent::Shape(shape) => Node::shape(shape),
            NodeContent::Group(children) => Node::group(children),
            NodeContent::Instance(id) => Node::instance(id),
        }
        .with_transform(transform);
        node.material = material;
        node.name = def.name.clone();
        Ok(node)
    }

    /// The nodes of a mesh file: one per mesh in it, with the file's materials
    /// unless the scene's node sets its own.
    fn mesh_nodes(
        &mut self,
        def: &ast::MeshDef,
        own_material: bool,
        path: &Path,
    ) -> Result<Vec<Node>> {
        let smoothing = match def.smooth {
            None => Smoothing::AsInFile,
            Some(true) => Smoothing::Smooth,
            Some(false) => Smoothing::Flat,
        };
        let (resolved, id) = self.models.resolve(&def.file);
        let key = id.map(|id| (id, smoothing));
        let placed = match key.as_ref().and_then(|k| self.placed_meshes.get(k)) {
            Some(placed) => placed.clone(),
            None => {
                let file = load_meshes_with(&resolved, smoothing, &self.models.options)
                    .map_err(|e| model_error(path, &def.file, &e))?;
                self.graph.notes.extend(file.notes);
                self.models
                    .add_sources(std::iter::once(&resolved).chain(&file.also_read));
                let shown = resolved.display().to_string();
                let mut placed = Vec::with_capacity(file.meshes.len());
                for mesh in file.meshes {
                    self.graph.notes.extend(report_note(&shown, &mesh));
                    let material = mesh.material.map(|m| self.graph.add_material(m));
                    placed.push((mesh.mesh, material));
                }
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

    /// The root of an imported glTF scene, its materials added to the table once.
    fn import_root(&mut self, file: &str, path: &Path) -> Result<Node> {
        let (_, id) = self.models.resolve(file);
        if let Some(root) = id.as_ref().and_then(|id| self.placed_imports.get(id)) {
            return Ok(root.clone());
        }
        let scene = self.models.gltf(file, path)?;
        let root = super::place::gltf_root(&scene, &mut self.graph);
        if let Some(id) = id {
            self.placed_imports.insert(id, root.clone());
        }
        Ok(root)
    }

    fn material_ref(&mut self, m: &ast::MaterialRef, path: &Path) -> Result<MaterialId> {
        match m {
            ast::MaterialRef::Named(name) => lookup(&self.material_names, name, "material", path),
            ast::MaterialRef::Inline(def) => Ok(self.graph.add_material(material(def, path)?)),
        }
    }

    fn define_id(&self, name: &str, path: &Path) -> Result<DefineId> {
        lookup(&self.define_names, name, "define", path)
    }
}

/// Finds a name, suggesting the closest one when it is missing.
fn lookup<T: Copy>(names: &BTreeMap<String, T>, name: &str, what: &str, path: &Path) -> Result<T> {
    if let Some(id) = names.get(name) {
        return Ok(*id);
    }
    let known = if names.is_empty() {
        format!("there are no {what}s")
    } else {
        // A long table is named in part: the message stays a line.
        const SHOWN: usize = 12;
        let list: Vec<String> = names
            .keys()
            .take(SHOWN)
            .map(|n| crate::text::for_terminal(n, crate::text::NAME_CHARS))
            .collect();
        let list: Vec<&str> = list.iter().map(String::as_str).collect();
        let more = names.len().saturating_sub(SHOWN);
        if more > 0 {
            format!("known: {} and {more} more", list.join(", "))
        } else {
            format!("known: {}", super::error::one_of(&list))
        }
    };
    Err(BuildError::Invalid {
        path: path.segments(),
        message: format!(
            "unknown {what} `{}` ({known})",
            crate::text::for_terminal(name, crate::text::NAME_CHARS)
        ),
        suggestion: closest(name, names.keys().map(String::as_str)).map(str::to_owned),
    })
}

/// Refuses a define that instances itself, directly or through other defines,
/// naming the chain.
fn check_instance_cycles(
    graph: &SceneGraph,
    defines: &[(&str, NodeRef)],
    define_path: &Path,
) -> Result<()> {
    fn instances(node: &Node, out: &mut Vec<usize>) {
        match &node.content {
            NodeContent::Instance(id) => out.push(id.0 as usize),
            NodeContent::Group(children) => children.iter().for_each(|c| instances(c, out)),
            NodeContent::Shape(_) => {}
        }
    }
    let uses: Vec<Vec<usize>> = graph
        .defines
        .iter()
        .map(|def| {
            let mut used = Vec::new();
            instances(def, &mut used);
            used
        })
        .collect();
    let name = |i: usize| defines[i].0;
    // Iterative depth-first search: 0 = unvisited, 1 = on the stack, 2 = done.
    let mut state = vec![0u8; uses.len()];
    for start in 0..uses.len() {
        if state[start] != 0 {
            continue;
        }
        let mut stack: Vec<(usize, usize)> = vec![(start, 0)];
        state[start] = 1;
        while let Some(top) = stack.last_mut() {
            let node = top.0;
            let Some(&target) = uses[node].get(top.1) else {
                state[node] = 2;
                stack.pop();
                continue;
            };
            top.1 += 1;
            match state[target] {
                0 => {
                    state[target] = 1;
                    stack.push((target, 0));
                }
                1 => {
                    let from = stack.iter().position(|(n, _)| *n == target).unwrap_or(0);
                    let mut chain: Vec<&str> =
                        stack[from..].iter().map(|(n, _)| name(*n)).collect();
                    chain.push(name(target));
                    return fail(
                        &define_path.key(name(node)),
                        format!("instance cycle: {}", chain.join(" -> ")),
                    );
                }
                _ => {}
            }
        }
    }
    Ok(())
}

fn vec3(v: &Numbers<3>) -> DVec3 {
    DVec3::from_array(v.0)
}

// The value checks are the ones every format's values pass
// (`models::values`), placed at the key they were read from.

fn positive(n: Number, path: &Path, what: &str) -> Result<f64> {
    values::positive(n.0, what).or_else(|m| fail(path, m))
}

fn unit_interval(n: Option<Number>, default: f64, path: &Path) -> Result<f64> {
    n.map_or(Ok(default), |Number(v)| {
        values::fraction(v).or_else(|m| fail(path, m))
    })
}

fn color(c: &ColorDef, path: &Path) -> Result<Rgb> {
    values::colour(c.0).or_else(|m| fail(path, m))
}

fn optional_color(c: &Option<ColorDef>, default: Rgb, path: &Path) -> Result<Rgb> {
    c.as_ref().map_or(Ok(default), |c| color(c, path))
}

fn count(c: Option<Count>, default: u32, min: u32, max: u32, path: &Path) -> Result<u32> {
    let v = c.map_or(default, |c| c.0);
    if v < min || v > max {
        return fail(
            path,
            format!("expected a whole number from {min} to {max}, found {v}"),
        );
    }
    Ok(v)
}

fn settings(image: &ast::ImageDef, path: &Path) -> Result<RenderSettings> {
    let d = RenderSettings::default();
    Ok(RenderSettings {
        width: count(image.width, d.width, 1, MAX_IMAGE_SIDE, &path.key("width"))?,
        height: count(
            image.height,
            d.height,
            1,
            MAX_IMAGE_SIDE,
            &path.key("height"),
        )?,
        samples: count(image.samples, d.samples, 1, u32::MAX, &path.key("samples"))?,
        max_depth: count(
            image.max_depth,
            d.max_depth,
            0,
            MAX_DEPTH,
            &path.key("max_depth"),
        )?,
        adc_bailout: unit_interval(image.adc_bailout, d.adc_bailout, &path.key("adc_bailout"))?,
        max_rays_per_sample: d.max_rays_per_sample,
    })
}

fn camera(def: &ast::CameraDef, path: &Path, models: &mut Models) -> Result<Camera> {
    if def.file.is_none() && def.name.is_some() {
        return fail(
            &path.key("name"),
            "`name` picks one of the cameras of a glTF `file`; give the `file` too",
        );
    }
    if let Some(file) = &def.file {
        if def.position.is_some() || def.look_at.is_some() {
            return fail(
                path,
                "give the camera either `file` or `position` and `look_at`, not both",
            );
        }
        // The file's camera comes whole: its own settings would be ignored.
        let own = [
            ("up", def.up.is_some()),
            ("fov", def.fov.is_some()),
            ("projection", def.projection.is_some()),
            ("view_height", def.view_height.is_some()),
        ];
        if let Some((key, _)) = own.iter().find(|(_, given)| *given) {
            return fail(
                &path.key(key),
                format!(
                    "`{key}` does not go with `file`: the camera is taken from the \
                     glTF file as it is (its projection and field of view included)"
                ),
            );
        }
        let scene = models.gltf(file, &path.key("file"))?;
        let chosen = match &def.name {
            Some(name) => scene
                .cameras
                .iter()
                .find(|c| &c.name == name)
                .ok_or_else(|| {
                    let names: Vec<&str> = scene.cameras.iter().map(|c| c.name.as_str()).collect();
                    BuildError::Invalid {
                        path: path.key("name").segments(),
                        message: format!(
                            "`{file}` has no camera `{name}` (it has {})",
                            super::error::one_of(&names)
                        ),
                        suggestion: closest(name, names.iter().copied()).map(str::to_owned),
                    }
                })?,
            None => scene.cameras.first().ok_or_else(|| {
                BuildError::invalid(&path.key("file"), format!("`{file}` has no camera"))
            })?,
        };
        return Camera::look_at(
            chosen.position,
            chosen.position + chosen.forward,
            chosen.up,
            chosen.projection,
        )
        .map_err(|e| BuildError::invalid(&path.key("file"), e.to_string()));
    }
    let (Some(position), Some(look_at)) = (&def.position, &def.look_at) else {
        let missing = if def.position.is_none() {
            "position"
        } else {
            "look_at"
        };
        return fail(
            path,
            format!("missing key `{missing}` (or a glTF `file` to take the camera from)"),
        );
    };
    let projection = match def.projection.unwrap_or(ast::ProjectionDef::Perspective) {
        ast::ProjectionDef::Perspective => {
            let fov = def.fov.map_or(60.0, |n| n.0);
            if !(fov > 0.0 && fov < 180.0) {
                return fail(
                    &path.key("fov"),
                    format!("the field of view must be between 0 and 180 degrees, found {fov}"),
                );
            }
            Projection::Perspective {
                fov_y: fov.to_radians(),
            }
        }
        ast::ProjectionDef::Orthographic => {
            let Some(h) = def.view_height else {
                return fail(
                    path,
                    "an orthographic camera needs `view_height`, the visible height in world units",
                );
            };
            Projection::Orthographic {
                view_height: positive(h, &path.key("view_height"), "view_height")?,
            }
        }
    };
    let up = def.up.as_ref().map_or(DVec3::Y, vec3);
    Camera::look_at(vec3(position), vec3(look_at), up, projection).map_err(|e| {
        let at = match e {
            crate::camera::CameraError::NoDirection | crate::camera::CameraError::TooFar => {
                path.key("look_at")
            }
            crate::camera::CameraError::UpParallel if def.up.is_some() => path.key("up"),
            crate::camera::CameraError::UpParallel => path.key("look_at"),
            // Caught above with the value in the file's units; this is the
            // camera's own check, for what rounding may still let through.
            crate::camera::CameraError::FieldOfView => path.key("fov"),
            crate::camera::CameraError::ViewHeight => path.key("view_height"),
        };
        BuildError::invalid(&at, e.to_string())
    })
}

fn light(def: &ast::LightDef, path: &Path) -> Result<Light> {
    let (kind, colors, path) = match def {
        ast::LightDef::Point(p) => (
            LightKind::Point {
                position: vec3(&p.position),
            },
            (&p.color, &p.diffuse, &p.specular),
            path.key("point"),
        ),
        ast::LightDef::Import(_) => unreachable!("imported lights are read by the caller"),
        ast::LightDef::Directional(d) => {
            let Some(direction) = vec3(&d.direction).try_normalize() else {
                return fail(
                    &path.key("directional").key("direction"),
                    "the direction must not be zero",
                );
            };
            (
                LightKind::Directional { direction },
                (&d.color, &d.diffuse, &d.specular),
                path.key("directional"),
            )
        }
    };
    let (c, diffuse, specular) = colors;
    let base = optional_color(c, Rgb::ONE, &path.key("color"))?;
    Ok(Light {
        kind,
        diffuse: optional_color(diffuse, base, &path.key("diffuse"))?,
        specular: optional_color(specular, base, &path.key("specular"))?,
    })
}

fn material(def: &ast::MaterialDef, path: &Path) -> Result<Material> {
    let d = Material::default();
    let shininess = match def.shininess {
        None => d.shininess,
        Some(Number(s)) => {
            values::non_negative(s, "shininess").or_else(|m| fail(&path.key("shininess"), m))?
        }
    };
    let ior = match def.ior {
        None => d.ior,
        Some(n) => positive(n, &path.key("ior"), "the index of refraction")?,
    };
    Ok(Material {
        color: optional_color(&def.color, d.color, &path.key("color"))?,
        ambient: optional_color(&def.ambient, d.ambient, &path.key("ambient"))?,
        diffuse: optional_color(&def.diffuse, d.diffuse, &path.key("diffuse"))?,
        specular: optional_color(&def.specular, d.specular, &path.key("specular"))?,
        shininess,
        reflective: unit_interval(def.reflective, d.reflective, &path.key("reflective"))?,
        transparency: unit_interval(def.transparency, d.transparency, &path.key("transparency"))?,
        ior,
        fresnel: def.fresnel.unwrap_or(d.fresnel),
    })
}

fn transform(ops: &[ast::TransformDef], path: &Path) -> Result<Transform> {
    let mut t = Transform::IDENTITY;
    for (i, op) in ops.iter().enumerate() {
        let op_path = path.index(i);
        let step = match op {
            ast::TransformDef::Translate(v) => Ok(Transform::translation(vec3(v))),
            ast::TransformDef::Scale(ast::ScaleDef::Uniform(s)) => {
                Transform::scaling(DVec3::splat(*s))
            }
            ast::TransformDef::Scale(ast::ScaleDef::PerAxis(v)) => Transform::scaling(vec3(v)),
            ast::TransformDef::Rotate(ast::RotateDef::Euler(v)) => {
                let [x, y, z] = v.0.map(f64::to_radians);
                Ok(Transform::rotation_x(x)
                    .then(&Transform::rotation_y(y))
                    .then(&Transform::rotation_z(z)))
            }
            ast::TransformDef::Rotate(ast::RotateDef::AxisAngle(aa)) => {
                Transform::rotation_axis(vec3(&aa.axis), aa.angle.0.to_radians())
            }
            ast::TransformDef::Matrix(m) => {
                Transform::from_matrix(DMat4::from_cols_array(&m.0).transpose())
            }
        };
        let step = step.map_err(|e| BuildError::invalid(&op_path, e.to_string()))?;
        t = t.then(&step);
        if !t.matrix().is_finite() || !t.inverse_matrix().is_finite() {
            return fail(&op_path, "the transform overflows the range of numbers");
        }
    }
    Ok(t)
}

fn sphere(def: &ast::SphereDef, path: &Path) -> Result<Sphere> {
    let center = def.center.as_ref().map_or(DVec3::ZERO, vec3);
    let radius = match def.radius {
        None => 1.0,
        Some(r) => positive(r, &path.key("radius"), "the radius")?,
    };
    Ok(Sphere::new(center, radius))
}

fn ellipsoid(def: &ast::EllipsoidDef, path: &Path) -> Result<Transform> {
    let center = def.center.as_ref().map_or(DVec3::ZERO, vec3);
    let radii = def.radii.as_ref().map_or(DVec3::ONE, vec3);
    if radii.min_element() <= 0.0 {
        return fail(
            &path.key("radii"),
            format!("the radii must be positive, found {:?}", radii.to_array()),
        );
    }
    let scale = Transform::scaling(radii)
        .map_err(|e| BuildError::invalid(&path.key("radii"), e.to_string()))?;
    Ok(scale.then(&Transform::translation(center)))
}

fn cuboid(def: &ast::BoxDef, path: &Path) -> Result<Cuboid> {
    let min = def.min.as_ref().map_or(-DVec3::ONE, vec3);
    let max = def.max.as_ref().map_or(DVec3::ONE, vec3);
    if !min.cmplt(max).all() {
        return fail(
            path,
            format!(
                "the box is empty: min {:?} must be below max {:?} on every axis",
                min.to_array(),
                max.to_array()
            ),
        );
    }
    Ok(Cuboid::new(min, max))
}

fn plane(def: &ast::PlaneDef, path: &Path) -> Result<Plane> {
    match (&def.equation, &def.normal, &def.point) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => fail(
            path,
            "give the plane either `equation` or `normal` and `point`, not both",
        ),
        (Some(e), None, None) => {
            let [a, b, c, d] = e.0;
            if a == 0.0 && b == 0.0 && c == 0.0 {
                return fail(
                    &path.key("equation"),
                    "the plane's normal (A, B, C) must not be zero",
                );
            }
            Ok(Plane::from_equation(a, b, c, d))
        }
        (None, normal, point) => {
            let n = normal.as_ref().map_or(DVec3::Y, vec3);
            if n == DVec3::ZERO {
                return fail(&path.key("normal"), "the plane's normal must not be zero");
            }
            Ok(Plane::through(point.as_ref().map_or(DVec3::ZERO, vec3), n))
        }
    }
}

/// A cylinder: the canonical cone with equal radii and its placement.
fn cylinder(def: &ast::CylinderDef, path: &Path) -> Result<(Cone, Transform)> {
    let radius = match def.radius {
        None => 1.0,
        Some(r) => positive(r, &path.key("radius"), "the radius")?,
    };
    let placement = axis(def.base.as_ref(), def.apex.as_ref(), path)?;
    Ok((
        Cone::new(radius, radius, !def.open.unwrap_or(false)),
        placement,
    ))
}

/// A cone (or a cut cone): radii at base and apex, at least one positive.
fn cone(def: &ast::ConeDef, path: &Path) -> Result<(Cone, Transform)> {
    let radius = |r: Option<Number>, default: f64, key: &str| -> Result<f64> {
        let v = r.map_or(default, |n| n.0);
        if v < 0.0 {
            return fail(
                &path.key(key),
                format!("a radius must not be negative, found {v}"),
            );
        }
        Ok(v)
    };
    let (r0, r1) = (
        radius(def.base_radius, 1.0, "base_radius")?,
        radius(def.apex_radius, 0.0, "apex_radius")?,
    );
    if r0 == 0.0 && r1 == 0.0 {
        return fail(
            path,
            "a cone needs a radius above 0 at its base or its apex",
        );
    }
    let placement = axis(def.base.as_ref(), def.apex.as_ref(), path)?;
    Ok((Cone::new(r0, r1, !def.open.unwrap_or(false)), placement))
}

/// The placement of a cone's axis from `base` (default the origin) to `apex`
/// (default one unit up).
fn axis(base: Option<&Numbers<3>>, apex: Option<&Numbers<3>>, path: &Path) -> Result<Transform> {
    let base = base.map_or(DVec3::ZERO, vec3);
    let apex = apex.map_or(DVec3::Y, vec3);
    if !(apex - base).is_finite() {
        return fail(
            &path.key("apex"),
            "the base and the apex are too far apart: their distance overflows the range of numbers",
        );
    }
    Cone::between(base, apex)
        .ok_or_else(|| BuildError::invalid(&path.key("apex"), "the apex must differ from the base"))
}

fn polyhedron(def: &ast::PolyhedronDef, path: &Path) -> Result<Polyhedron> {
    match (&def.planes, def.regular) {
        (Some(_), Some(_)) => fail(
            path,
            "give the polyhedron either `planes` or `regular`, not both",
        ),
        (None, None) => fail(path, "a polyhedron needs `planes` or `regular`"),
        (None, Some(r)) => Ok(Polyhedron::regular(match r {
            ast::RegularDef::Tetrahedron => RegularSolid::Tetrahedron,
            ast::RegularDef::Cube => RegularSolid::Cube,
            ast::RegularDef::Octahedron => RegularSolid::Octahedron,
            ast::RegularDef::Dodecahedron => RegularSolid::Dodecahedron,
            ast::RegularDef::Icosahedron => RegularSolid::Icosahedron,
        })),
        (Some(planes), None) => {
            let raw: Vec<[f64; 4]> = planes.iter().map(|p| p.0).collect();
            Polyhedron::from_planes(&raw).map_err(|e| {
                let planes = path.key("planes");
                match e {
                    crate::geometry::PolyhedronError::ZeroNormal(i) => {
                        BuildError::invalid(&planes.index(i), e.to_string())
                    }
                    _ => BuildError::invalid(&planes, e.to_string()),
                }
            })
        }
    }
}
