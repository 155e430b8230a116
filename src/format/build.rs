//! From the file's plain types to a validated [`SceneGraph`]: names resolved,
//! every value checked, transforms composed. Errors name the scene path of the
//! value they reject; the loader turns the path into a line and column.
//!
//! This is the driver; the checks (`checks.rs`), the shapes (`shapes.rs`),
//! the other parts of the file (`parts.rs`), names (`names.rs`) and model
//! files (`model_files.rs`) each have a file of their own.

use super::ast;
use super::checks::{BuildError, Result, color, fail};
use super::de::decode;
use super::error::NodeError;
use super::lights::light;
use super::lint::Lint;
use super::model_files::{FileCache, Models, Pictures, up_transform};
use super::names::{check_instance_cycles, lookup};
use super::parts::{camera, fog, settings, transform};
use super::path::{Path, Segment};
use super::patterns::material;
use super::shapes::{NODE_KINDS, NodeDef, Placed, ShapeCache};
use super::tree::{NodeRef, Value};
use crate::limits::Limits;
use crate::material::MaterialId;
use crate::math::Transform;
use crate::scene::{Csg, CsgOp, DefineId, Node, NodeContent, SceneGraph, operand_problem};
use std::collections::BTreeMap;

/// Validates the file and composes its scene graph. `root` is the file's tree:
/// `define` and `objects` are decoded from it one entry at a time.
/// How much of the file a build reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Scope {
    /// All of it.
    Everything,
    /// The settings, camera, lights, fog, background and ambient only.
    View,
}

/// `files` holds the model files and pictures read by earlier builds of
/// the same scene (the frames before); `time` is the scene's time, at
/// which animated model files are posed.
pub(crate) fn build(
    file: &ast::SceneFile,
    root: NodeRef,
    limits: &Limits,
    files: &mut FileCache,
    time: f64,
    scope: Scope,
    lints: &mut Vec<Lint>,
) -> std::result::Result<SceneGraph, NodeError> {
    build_graph(file, root, limits, files, time, scope, lints).map_err(|e| e.located(root))
}

fn build_graph(
    file: &ast::SceneFile,
    root: NodeRef,
    limits: &Limits,
    files: &mut FileCache,
    time: f64,
    scope: Scope,
    lints: &mut Vec<Lint>,
) -> Result<SceneGraph> {
    let top = Path::Root;
    // Two views of the cache: the model files, and the pictures shapes and
    // materials read; they share no entries.
    let (model_files, picture_files) = files.split();
    let mut models = Models::new(model_files, time);
    // An automatic camera is placed once the objects are known.
    let (camera, auto_camera) = match &file.camera {
        ast::CameraSpec::Given(def) => (camera(def, &top.key("camera"), &mut models)?, false),
        ast::CameraSpec::Auto => (super::auto_camera::placeholder(), true),
    };
    let mut graph = SceneGraph::new(camera);
    if let Some(image) = &file.image {
        let path = top.key("image");
        let s = settings(image, &path, limits.max_samples)?;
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
    if let Some(f) = &file.fog {
        graph.fog = Some(fog(f, &top.key("fog"))?);
    }
    let lights_path = top.key("lights");
    for (i, light_def) in file.lights.iter().enumerate() {
        let path = lights_path.index(i);
        match light_def {
            ast::LightDef::Import(f) => {
                let import_path = path.key("import");
                let file_path = import_path.key("file");
                let scene = models.gltf(&f.file, &file_path)?;
                let lights = scene.lights_at(models.time);
                if lights.is_empty() {
                    let segments = file_path.segments();
                    lints.push(Lint {
                        location: root.find(&segments).location(),
                        path: segments,
                        message: format!(
                            "`{}` brings no lights (it has no KHR_lights_punctual lights)",
                            crate::text::for_terminal(&f.file, 200)
                        ),
                    });
                }
                graph.lights.extend(lights);
            }
            other => graph.lights.push(light(other, &path)?),
        }
    }

    // The automatic camera needs the objects, so a view builds them too.
    if scope == Scope::View && !auto_camera {
        graph.notes.append(&mut models.notes);
        graph.sources = models.sources;
        return Ok(graph);
    }
    let mut builder = Builder {
        graph,
        material_names: BTreeMap::new(),
        define_names: BTreeMap::new(),
        models,
        shapes: ShapeCache::new(Pictures::new(picture_files)),
        unchecked: Vec::new(),
        object: None,
        animated_objects: Vec::new(),
        animated_in_define: false,
    };
    let materials_path = top.key("materials");
    for (name, def) in &file.materials {
        let m = material(def, &materials_path.key(name), &mut builder.shapes.pictures)?;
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
        let def: NodeDef = decode(*node, &path).map_err(BuildError::Decode)?;
        let built = builder.node(&def, &path, 1)?;
        builder.graph.define(built);
    }
    check_instance_cycles(&builder.graph, &defines, &define_path)?;
    for (node, path, key) in std::mem::take(&mut builder.unchecked) {
        if let Some(why) = operand_problem(&node, &builder.graph) {
            return Err(BuildError::Invalid {
                path,
                message: format!("this operand of the {key} is no solid: {why}"),
                suggestion: None,
            });
        }
    }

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
        let def: NodeDef = decode(item, &path).map_err(BuildError::Decode)?;
        builder.object = Some(i);
        let built = builder.node(&def, &path, 1)?;
        builder.graph.objects.push(built);
    }
    let mut graph = builder.graph;
    super::overrides::override_file_materials(&mut graph, &builder.models.file_materials);
    // Which objects an animated model file moves (the format adds those
    // with keyed values); unknown where a define holds such a file.
    graph.moving = (!builder.animated_in_define).then(|| {
        let mut moving = vec![false; graph.objects.len()];
        for i in builder.animated_objects {
            moving[i] = true;
        }
        moving
    });
    graph.notes.append(&mut builder.models.notes);
    graph.sources = builder.models.sources;
    graph.sources.append(&mut builder.shapes.pictures.sources);
    if auto_camera {
        graph.camera = super::auto_camera::framed(&graph, &top.key("camera"))?;
    }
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

struct Builder<'c> {
    graph: SceneGraph,
    material_names: BTreeMap<String, MaterialId>,
    define_names: BTreeMap<String, DefineId>,
    models: Models<'c>,
    shapes: ShapeCache<'c>,
    /// CSG operands that instance a define not built when they were read,
    /// with their paths and operation: checked to be solid once all are.
    unchecked: Vec<(Node, Vec<Segment>, &'static str)>,
    /// The top-level object being built (`None` while building defines).
    object: Option<usize>,
    /// The top-level objects that import an animated glTF file.
    animated_objects: Vec<usize>,
    /// Whether a define imports an animated glTF file.
    animated_in_define: bool,
}

/// Whether `node` instances a define at or past `built` (not built yet).
fn mentions_unbuilt(node: &Node, built: usize) -> bool {
    match &node.content {
        NodeContent::Instance(id) => id.0 as usize >= built,
        NodeContent::Group(children) | NodeContent::Csg(_, children) => {
            children.iter().any(|c| mentions_unbuilt(c, built))
        }
        NodeContent::Shape(_) => false,
    }
}

impl Builder<'_> {
    fn node(&mut self, def: &NodeDef, path: &Path, depth: usize) -> Result<Node> {
        if depth > crate::limits::MAX_NESTING {
            return fail(
                path,
                format!(
                    "groups and instances nest more than {} levels deep",
                    crate::limits::MAX_NESTING
                ),
            );
        }
        let given = def.kinds_given();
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
        let content = if let Some(placed) = def.shape(path, &mut self.shapes) {
            let Placed { shape, placement } = placed?;
            if let Some(placement) = placement {
                transform = placement.then(&transform);
            }
            NodeContent::Shape(shape)
        } else if let Some(m) = &def.mesh {
            transform = up_transform(m.up).then(&transform);
            NodeContent::Group(self.models.mesh_nodes(
                &mut self.graph,
                m,
                def.material.is_some(),
                &path.key("mesh"),
            )?)
        } else if let Some(f) = &def.import {
            transform = up_transform(f.up).then(&transform);
            let import_path = path.key("import");
            let file_path = import_path.key("file");
            if self.models.gltf(&f.file, &file_path)?.is_animated() {
                match self.object {
                    Some(i) => self.animated_objects.push(i),
                    None => self.animated_in_define = true,
                }
            }
            let root = self.models.import_root(
                &mut self.graph,
                &f.file,
                def.material.is_some(),
                &path.key("import").key("file"),
            )?;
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
        } else if let Some((op, operands)) = def.csg() {
            NodeContent::Csg(op, self.operands(op, operands, path, depth)?)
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
            NodeContent::Csg(op, operands) => Node::csg(op, operands),
        }
        .with_transform(transform);
        node.material = material;
        node.name = def.name.clone();
        if matches!(node.content, NodeContent::Shape(_)) {
            node.kind = given.first().copied();
        }
        Ok(node)
    }

    /// The operands of a set operation, each checked to be a solid; an
    /// intersection that is empty for all rays is noted.
    fn operands(
        &mut self,
        op: CsgOp,
        defs: &[NodeDef],
        path: &Path,
        depth: usize,
    ) -> Result<Vec<Node>> {
        let key = op.name();
        let list = path.key(key);
        if defs.is_empty() {
            return fail(&list, format!("a {key} needs at least one operand"));
        }
        let mut operands = Vec::with_capacity(defs.len());
        for (i, child) in defs.iter().enumerate() {
            let at = list.index(i);
            let node = self.node(child, &at, depth + 1)?;
            self.check_solid(&node, &at, key)?;
            operands.push(node);
        }
        if op == CsgOp::Intersection
            && let Ok(solid) = Csg::new(op, &operands, &self.graph)
            && solid.bounds().is_some_and(|b| b.is_empty())
        {
            self.graph.notes.push(format!(
                "{list}: the boxes of its operands do not overlap, so the intersection is empty \
                 and draws nothing"
            ));
        }
        Ok(operands)
    }

    /// Refuses an operand with no inside, naming it and why; an instance of
    /// a define not built yet is checked once all are.
    fn check_solid(&mut self, node: &Node, at: &Path, key: &'static str) -> Result<()> {
        if let Some(why) = operand_problem(node, &self.graph) {
            return fail(at, format!("this operand of the {key} is no solid: {why}"));
        }
        if mentions_unbuilt(node, self.graph.defines.len()) {
            self.unchecked.push((node.clone(), at.segments(), key));
        }
        Ok(())
    }

    fn material_ref(&mut self, m: &ast::MaterialRef, path: &Path) -> Result<MaterialId> {
        match m {
            ast::MaterialRef::Named(name) => lookup(&self.material_names, name, "material", path),
            ast::MaterialRef::Inline(def) => {
                let m = material(def, path, &mut self.shapes.pictures)?;
                Ok(self.graph.add_material(m))
            }
        }
    }

    fn define_id(&self, name: &str, path: &Path) -> Result<DefineId> {
        lookup(&self.define_names, name, "define", path)
    }
}
