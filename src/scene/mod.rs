//! Scenes: the graph a user describes ([`SceneGraph`]) and the compiled,
//! render-ready [`Scene`] made from it.
//!
//! Compiling flattens groups into their parent's collection, composing the
//! transforms down to each shape (`world_from_object = parent * own`), and turns
//! every `define` that is instanced into one shared collection: instances hold a
//! reference and a transform, never a copy of the geometry.

mod aggregate;
mod csg;
mod graph;
mod intersection;
mod overlap;
mod pictures;
mod shadow_media;
mod still;
mod vertex_colours;

pub use aggregate::{Aggregate, Instance, Object, Shadow};
pub use csg::{Csg, operand_problem};
pub use graph::{CsgOp, DefineId, Node, NodeContent, RenderSettings, SceneGraph};
pub use intersection::{HitCoords, HitFace, Intersection};
pub use pictures::PictureCounts;
pub use still::StillShapes;

use crate::camera::Camera;
use crate::geometry::Primitive;
use crate::light::Light;
use crate::material::{Material, MaterialId, PatternSpace};
use crate::math::{Aabb, Ray, Rgb, Transform};
use crate::media::Fog;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Why a scene graph cannot be compiled.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SceneError {
    /// A define instances itself, directly or through others.
    #[error("instance cycle: define {0} contains an instance of itself")]
    InstanceCycle(u32),
    /// An instance names a define that does not exist.
    #[error("instance of define {0}, which does not exist")]
    UnknownDefine(u32),
    /// A node uses a material that is not in the table.
    #[error("material {0} does not exist")]
    UnknownMaterial(u32),
    /// Groups and instances nest deeper than the renderer allows.
    #[error("the scene graph nests more than {max} levels deep", max = crate::limits::MAX_NESTING)]
    TooDeep,
    /// A CSG operand has no inside.
    #[error("an operand of constructive solid geometry is no solid: {0}")]
    NotSolid(String),
    /// A CSG node or a group among its operands has no operands.
    #[error("a {0} needs at least one operand")]
    EmptyCsg(&'static str),
    /// A CSG object holds too many shapes once flattened.
    #[error(
        "a CSG object holds more than {max} shapes once its groups and instances are flattened",
        max = crate::limits::MAX_CSG_LEAVES
    )]
    CsgTooLarge,
    /// Transforms composed down nested groups and instances, or the bounds
    /// they give, overflow the range of numbers.
    #[error(
        "objects[{0}]: the transforms composed down its nested groups and instances overflow \
         the range of numbers (scales or translations of about 1e308 in all); each node's own \
         transform is fine, their product is not"
    )]
    Overflow(usize),
}

/// Counts for a summary of what a scene holds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneSummary {
    /// Shapes by kind, as rendered (an instanced define counts once per instance).
    pub shapes: BTreeMap<&'static str, u64>,
    /// Shapes stored (each shape of a define counts once).
    pub stored_shapes: u64,
    /// Instances of defines.
    pub instances: u64,
    /// Lights.
    pub lights: usize,
    /// World-space bounds of the bounded shapes; `None` if there are none.
    pub bounds: Option<Aabb>,
    /// How many unbounded shapes (planes) there are.
    pub unbounded: u64,
    /// A bound on how many shapes overlap in one place, instanced copies
    /// counted (see `overlap.rs`); counted up to [`crate::limits::OVERLAP_COUNTED`],
    /// above which it is only known to be larger.
    pub overlap: u64,
    /// Triangles of the meshes drawn, instanced copies counted (saturating).
    pub triangles_drawn: u64,
    /// Triangles of the meshes stored, each mesh once however often drawn.
    pub triangles_stored: u64,
    /// The textures the materials read.
    pub pictures: PictureCounts,
    /// Distinct heightfields, and their samples in all.
    pub heightfields: (u64, u64),
}

impl SceneSummary {
    /// All shapes drawn, instanced copies counted (saturating).
    #[must_use]
    pub fn drawn(&self) -> u64 {
        self.shapes.values().fold(0u64, |a, n| a.saturating_add(*n))
    }
}

/// A scene ready to render.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Image settings.
    pub settings: RenderSettings,
    /// The camera.
    pub camera: Camera,
    /// The colour of rays that hit nothing.
    pub background: Rgb,
    /// `C_ambient`.
    pub ambient: Rgb,
    /// Constant fog along the rays outside solids.
    pub fog: Option<Fog>,
    /// The lights.
    pub lights: Vec<Light>,
    /// The material table.
    pub materials: Vec<Material>,
    root: Aggregate,
    summary: SceneSummary,
    reads_uv: bool,
    /// Whether some material absorbs: shadow rays then follow the media
    /// they pass (`shadow_media`).
    absorbs: bool,
}

impl Scene {
    /// Defines of at most this many shapes are copied into each instance
    /// instead of being shared (see [`Aggregate::small_shapes`]).
    pub const COPY_DEFINES_UP_TO: usize = 16;

    /// Compiles a scene graph.
    pub fn new(graph: SceneGraph) -> Result<Scene, SceneError> {
        Scene::new_sharing(graph, &mut StillShapes::default())
    }

    /// Compiles a frame of a sequence: where the graph says which objects
    /// move ([`SceneGraph::moving`]), the others are compiled into one
    /// collection, kept in `still` for the next frame, and placed beside the
    /// moving ones. The frames given one `still` must be of one scene, in
    /// which the objects marked still and the materials they use are the
    /// same in every frame (as the scene format marks them); a frame then
    /// compiles to the same scene whatever `still` held.
    pub fn new_sharing(graph: SceneGraph, still: &mut StillShapes) -> Result<Scene, SceneError> {
        let mut compiler = Compiler::new(&graph);
        let mut instances = Vec::new();
        let mask = graph
            .moving
            .as_ref()
            .filter(|m| m.len() == graph.objects.len() && m.contains(&false) && m.contains(&true));
        // The bounds of the still objects, which their collection (taken
        // as unbounded where it holds a plane) does not give its parent.
        let mut still_bounds = None;
        let mut still_shared = None;
        if let Some(mask) = mask {
            let shared = still.take_or_compile(&graph, mask, &mut compiler)?;
            still_bounds = Some(shared.bounds());
            still_shared = Some(shared.clone());
            instances.push(Instance::placed(
                Object::Aggregate(shared),
                &Transform::IDENTITY,
                None,
            ));
        }
        for (i, node) in graph.objects.iter().enumerate() {
            if mask.is_some_and(|m| !m[i]) {
                continue;
            }
            compiler.flatten_object(i, node, &mut instances)?;
        }
        let mut summary = summarise(&graph);
        let root = Aggregate::new(instances);
        let bounds = match still_bounds {
            Some(b) => root.bounds().union(&b),
            None => root.bounds(),
        };
        summary.bounds = (!bounds.is_empty()).then_some(bounds);
        // The still collection's own bound is measured by the first frame.
        let known = still_shared.as_deref().map(|a| (a, still.overlap()));
        let (overlap, still_overlap) =
            overlap::overlap_bound(&root, crate::limits::OVERLAP_COUNTED, known);
        summary.overlap = overlap;
        if still_shared.is_some() {
            still.set_overlap(still_overlap);
        }
        let bound = std::mem::take(&mut compiler.bound);
        // Bound copies read what their originals read; vertex colours ride
        // in the surface coordinates too.
        let reads_uv = compiler.reads_uv || vertex_colours::colours_vertices(&graph);
        drop(compiler);
        let SceneGraph {
            settings,
            camera,
            background,
            ambient,
            fog,
            lights,
            mut materials,
            ..
        } = graph;
        materials.extend(bound);
        let absorbs = materials.iter().any(|m| m.absorption != Rgb::ZERO);
        Ok(Scene {
            settings,
            camera,
            background,
            ambient,
            fog,
            lights,
            materials,
            root,
            summary,
            reads_uv,
            absorbs,
        })
    }

    /// The nearest hit along the ray in `(0, t_max)`.
    #[must_use]
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f64) -> Option<Intersection> {
        self.root.intersect(ray, t_max)
    }

    /// The nearest hit along the ray in `(0, t_max)`, with the surface's
    /// texture coordinates where `C` carries them.
    #[must_use]
    #[inline]
    pub fn intersect_with<C: HitCoords>(&self, ray: &Ray, t_max: f64) -> Option<Intersection<C>> {
        self.root.intersect(ray, t_max)
    }

    /// Whether hits need their surface coordinates: some material reads
    /// texture coordinates, or some mesh has vertex colours (which the
    /// coordinates carry).
    #[must_use]
    pub fn reads_uv(&self) -> bool {
        self.reads_uv
    }

    /// The share of light passing along the ray over `(0, t_max)` (see
    /// [`Aggregate::transmittance`]); `from` is the part of a shape the ray
    /// leaves ([`Intersection::face`]), if any, which only makes it faster.
    #[must_use]
    #[inline]
    pub fn transmittance(&self, ray: &Ray, t_max: f64, from: Option<HitFace>) -> Rgb {
        if self.absorbs {
            return self.transmittance_through_media(ray, t_max, from);
        }
        let shadow = Shadow {
            materials: &self.materials,
            world: *ray,
            media: false,
        };
        self.root.transmittance(ray, t_max, &shadow, None, from)
    }

    /// [`Scene::transmittance`] in a scene where some material absorbs: the
    /// solids the ray crosses are gathered, and their media walked in order.
    #[cold]
    fn transmittance_through_media(&self, ray: &Ray, t_max: f64, from: Option<HitFace>) -> Rgb {
        shadow_media::start();
        let shadow = Shadow {
            materials: &self.materials,
            world: *ray,
            media: true,
        };
        let passed = self.root.transmittance(ray, t_max, &shadow, None, from);
        if passed == Rgb::ZERO {
            return passed;
        }
        passed * shadow_media::transmitted(t_max * ray.direction.length())
    }

    /// The material of a hit.
    #[must_use]
    #[inline]
    pub fn material(&self, id: Option<MaterialId>) -> &Material {
        &self.materials[id.unwrap_or(MaterialId::DEFAULT).0 as usize]
    }

    /// What the scene holds.
    #[must_use]
    pub fn summary(&self) -> &SceneSummary {
        &self.summary
    }
}

/// Counts the shapes and instances of a graph as the user wrote it (each use of
/// a define counted with everything in it), visiting every define once. Counts
/// saturate: instance trees can grow exponentially.
/// The kinds a scene file writes that are built as a primitive of another
/// kind, counted by the name written ([`Node::kind`]).
const WRITTEN_KINDS: [&str; 2] = ["cylinder", "ellipsoid"];

fn summarise(graph: &SceneGraph) -> SceneSummary {
    #[derive(Clone, Copy, Default)]
    struct Counts {
        shapes: [u64; Primitive::KIND_NAMES.len() + WRITTEN_KINDS.len()],
        instances: u64,
        unbounded: u64,
        triangles: u64,
    }
    impl Counts {
        fn add(&mut self, other: &Counts) {
            for (a, b) in self.shapes.iter_mut().zip(other.shapes) {
                *a = a.saturating_add(b);
            }
            self.instances = self.instances.saturating_add(other.instances);
            self.unbounded = self.unbounded.saturating_add(other.unbounded);
            self.triangles = self.triangles.saturating_add(other.triangles);
        }
    }
    /// What is stored once however often it is drawn: shapes, meshes'
    /// triangles (by mesh), heightfields (by field).
    #[derive(Default)]
    struct Stored {
        shapes: u64,
        meshes: std::collections::HashSet<*const crate::geometry::Mesh>,
        triangles: u64,
        fields: std::collections::HashSet<*const crate::geometry::Heightfield>,
        samples: u64,
    }
    fn count(
        node: &Node,
        graph: &SceneGraph,
        memo: &mut Vec<Option<Counts>>,
        stored: &mut Stored,
    ) -> Counts {
        let mut c = Counts::default();
        match &node.content {
            NodeContent::Shape(p) => {
                stored.shapes += 1;
                match p {
                    Primitive::Mesh(mesh) => {
                        let n = mesh.triangle_count() as u64;
                        c.triangles = n;
                        if stored.meshes.insert(Arc::as_ptr(mesh)) {
                            stored.triangles = stored.triangles.saturating_add(n);
                        }
                    }
                    Primitive::Heightfield(field) if stored.fields.insert(Arc::as_ptr(field)) => {
                        let (columns, rows) = field.size();
                        let samples = u64::from(columns) * u64::from(rows);
                        stored.samples = stored.samples.saturating_add(samples);
                    }
                    _ => {}
                }
                let written = node
                    .kind
                    .and_then(|k| WRITTEN_KINDS.iter().position(|w| *w == k));
                let index = written.map_or(p.kind_index(), |i| Primitive::KIND_NAMES.len() + i);
                c.shapes[index] = 1;
                if crate::geometry::Shape::bounds(p).is_none() {
                    c.unbounded = 1;
                }
            }
            NodeContent::Group(children) | NodeContent::Csg(_, children) => {
                for child in children {
                    c.add(&count(child, graph, memo, stored));
                }
            }
            NodeContent::Instance(id) => {
                let i = id.0 as usize;
                let inner = match memo[i] {
                    Some(inner) => inner,
                    None => {
                        let inner = count(&graph.defines[i], graph, memo, stored);
                        memo[i] = Some(inner);
                        inner
                    }
                };
                c.add(&inner);
                c.instances = c.instances.saturating_add(1);
            }
        }
        c
    }
    let mut memo = vec![None; graph.defines.len()];
    let mut stored = Stored::default();
    let mut total = Counts::default();
    for node in &graph.objects {
        total.add(&count(node, graph, &mut memo, &mut stored));
    }
    SceneSummary {
        shapes: Primitive::KIND_NAMES
            .iter()
            .chain(&WRITTEN_KINDS)
            .zip(total.shapes)
            .filter(|(_, n)| *n > 0)
            .map(|(name, n)| (*name, n))
            .collect(),
        stored_shapes: stored.shapes,
        instances: total.instances,
        lights: graph.lights.len(),
        bounds: None,
        unbounded: total.unbounded,
        overlap: 0,
        triangles_drawn: total.triangles,
        triangles_stored: stored.triangles,
        pictures: pictures::count(&graph.materials),
        heightfields: (stored.fields.len() as u64, stored.samples),
    }
}

#[derive(Clone)]
enum DefineState {
    Unvisited,
    InProgress,
    Done(Arc<Aggregate>),
}

struct Compiler<'g> {
    graph: &'g SceneGraph,
    defines: Vec<DefineState>,
    /// Set when a composed transform or a nested collection's bounds overflow.
    overflowed: bool,
    /// Materials added to the graph's table: copies bound to the space of
    /// the node that set them (see [`Compiler::bind`]).
    bound: Vec<Material>,
    /// Whether some material reads texture coordinates.
    reads_uv: bool,
    /// Per define, whether a node inside it sets a material whose patterns
    /// read space (such a define is copied into each place it is used).
    binds_space: Vec<Option<bool>>,
    /// The defines being copied into place, to refuse a cycle.
    expanding: Vec<u32>,
}

/// Whether an instance's bounds are finite numbers (unbounded ones pass:
/// their infinity is meant).
fn finite_bounds(instance: &Instance) -> bool {
    !instance.is_bounded() || {
        let b = instance.bounds();
        b.is_empty() || (b.min.is_finite() && b.max.is_finite())
    }
}

impl Compiler<'_> {
    /// Flattens top-level object `i` into `out`, refusing one whose
    /// placement overflows.
    fn flatten_object(
        &mut self,
        i: usize,
        node: &Node,
        out: &mut Vec<Instance>,
    ) -> Result<(), SceneError> {
        let first = out.len();
        let identity = Transform::IDENTITY;
        self.flatten(node, &identity, &identity, None, 0, out)?;
        if self.overflowed || out[first..].iter().any(|m| !finite_bounds(m)) {
            return Err(SceneError::Overflow(i));
        }
        Ok(())
    }

    fn new(graph: &SceneGraph) -> Compiler<'_> {
        Compiler {
            graph,
            defines: vec![DefineState::Unvisited; graph.defines.len()],
            overflowed: false,
            bound: Vec::new(),
            reads_uv: graph.materials.iter().any(Material::reads_uv),
            binds_space: vec![None; graph.defines.len()],
            expanding: Vec::new(),
        }
    }

    fn material(&self, id: MaterialId) -> &Material {
        let i = id.0 as usize;
        let table = &self.graph.materials;
        table.get(i).unwrap_or_else(|| &self.bound[i - table.len()])
    }

    /// The material to use where `id` is set on a node placed in the world
    /// by `world_from_node`: itself, unless its patterns read space; then a
    /// copy that evaluates them in the node's space.
    fn bind(&mut self, id: MaterialId, world_from_node: &Transform) -> MaterialId {
        let material = self.material(id);
        if world_from_node.is_identity() || !material.reads_space() {
            return id;
        }
        let mut copy = material.clone();
        copy.space = Some(Arc::new(PatternSpace::new(world_from_node.inverse())));
        self.bound.push(copy);
        MaterialId((self.graph.materials.len() + self.bound.len() - 1) as u32)
    }

    /// Whether hits on an instance with `material` need texture coordinates
    /// (one without may inherit any material from where it is used).
    fn reads_uv(&self, material: Option<MaterialId>) -> bool {
        self.reads_uv && material.is_none_or(|m| self.material(m).reads_uv())
    }

    /// Whether some node of define `id` (or of what it uses) sets a material
    /// whose patterns read space.
    fn define_binds_space(&mut self, id: DefineId) -> bool {
        let i = id.0 as usize;
        if let Some(Some(known)) = self.binds_space.get(i) {
            return *known;
        }
        // Taken as false while it is being answered: a cycle is refused
        // elsewhere, and must not recurse here.
        if let Some(slot) = self.binds_space.get_mut(i) {
            *slot = Some(false);
        }
        let Some(node) = self.graph.defines.get(i) else {
            return false;
        };
        let answer = self.node_binds_space(node);
        self.binds_space[i] = Some(answer);
        answer
    }

    fn node_binds_space(&mut self, node: &Node) -> bool {
        if node.material.is_some_and(|m| {
            (m.0 as usize) < self.graph.materials.len() && self.material(m).reads_space()
        }) {
            return true;
        }
        match &node.content {
            NodeContent::Shape(_) => false,
            NodeContent::Group(children) | NodeContent::Csg(_, children) => {
                children.iter().any(|c| self.node_binds_space(c))
            }
            NodeContent::Instance(id) => self.define_binds_space(*id),
        }
    }

    /// Appends the instances of `node` (and, for a group, its descendants) to `out`,
    /// with `parent` the transform from the node's parent to the collection's space,
    /// `world` the one from the collection's space to the world's (the identity
    /// inside a shared define, which binds no material to space), and
    /// `inherited` the material of the nearest ancestor that set one.
    fn flatten(
        &mut self,
        node: &Node,
        parent: &Transform,
        world: &Transform,
        inherited: Option<MaterialId>,
        depth: usize,
        out: &mut Vec<Instance>,
    ) -> Result<(), SceneError> {
        if depth > crate::limits::MAX_NESTING {
            return Err(SceneError::TooDeep);
        }
        let here = node.transform().then(parent);
        if !here.is_finite() {
            self.overflowed = true;
        }
        if let Some(m) = node.material
            && m.0 as usize >= self.graph.materials.len()
        {
            return Err(SceneError::UnknownMaterial(m.0));
        }
        let world_here = here.then(world);
        let material = match node.material {
            Some(m) => Some(self.bind(m, &world_here)),
            None => inherited,
        };
        let reads_uv = self.reads_uv(material);
        match &node.content {
            NodeContent::Shape(shape) => {
                out.push(Instance::placed_for(
                    Object::Primitive(shape.clone()),
                    &here,
                    material,
                    reads_uv,
                ));
            }
            // A moved group of several members gets its own collection in its
            // own space: one transform for all of them, and a tighter BVH than
            // their moved boxes would give. Other groups dissolve into ours.
            NodeContent::Group(children) if !here.is_identity() && children.len() > 1 => {
                let mut members = Vec::with_capacity(children.len());
                for child in children {
                    let identity = Transform::IDENTITY;
                    self.flatten(child, &identity, &world_here, None, depth + 1, &mut members)?;
                }
                self.overflowed |= !members.iter().all(finite_bounds);
                let group = Object::Aggregate(Arc::new(Aggregate::new(members)));
                out.push(Instance::placed_for(group, &here, material, reads_uv));
            }
            NodeContent::Group(children) => {
                for child in children {
                    self.flatten(child, &here, world, material, depth + 1, out)?;
                }
            }
            NodeContent::Csg(op, operands) => {
                let (graph, keep_frames) = (self.graph, self.reads_uv);
                let mut bind =
                    |m, csg_from_node: &Transform| self.bind(m, &csg_from_node.then(&world_here));
                let solid = csg::compile(*op, operands, graph, depth + 1, &mut bind, keep_frames)?;
                out.push(Instance::placed_for(
                    Object::Csg(Arc::new(solid)),
                    &here,
                    material,
                    reads_uv,
                ));
            }
            NodeContent::Instance(id) if self.define_binds_space(*id) => {
                // Its patterns follow each copy's own space: placed as a group.
                if self.expanding.contains(&id.0) {
                    return Err(SceneError::InstanceCycle(id.0));
                }
                let Some(define) = self.graph.defines.get(id.0 as usize) else {
                    return Err(SceneError::UnknownDefine(id.0));
                };
                self.expanding.push(id.0);
                let placed = self.flatten(define, &here, world, material, depth + 1, out);
                self.expanding.pop();
                placed?;
            }
            NodeContent::Instance(id) => {
                let shared = self.define(*id, depth + 1)?;
                // A define of a few shapes is copied into place: a nested
                // collection costs a ray transform and a traversal to enter,
                // and its instance record is as large as a few shapes anyway.
                if let Some(members) = shared.small_shapes(Scene::COPY_DEFINES_UP_TO) {
                    for member in members {
                        let inner = member
                            .transform
                            .as_deref()
                            .copied()
                            .unwrap_or(Transform::IDENTITY);
                        let object = member.object.clone();
                        self.overflowed |= !inner.then(&here).is_finite();
                        let material = member.material.or(material);
                        out.push(Instance::placed_for(
                            object,
                            &inner.then(&here),
                            material,
                            self.reads_uv(material),
                        ));
                    }
                } else {
                    let object = Object::Aggregate(shared);
                    out.push(Instance::placed_for(object, &here, material, reads_uv));
                }
            }
        }
        Ok(())
    }

    /// The shared collection of a define, compiled on first use.
    fn define(&mut self, id: DefineId, depth: usize) -> Result<Arc<Aggregate>, SceneError> {
        let index = id.0 as usize;
        match self.defines.get(index) {
            None => Err(SceneError::UnknownDefine(id.0)),
            Some(DefineState::InProgress) => Err(SceneError::InstanceCycle(id.0)),
            Some(DefineState::Done(a)) => Ok(a.clone()),
            Some(DefineState::Unvisited) => {
                self.defines[index] = DefineState::InProgress;
                let mut instances = Vec::new();
                let node = &self.graph.defines[index];
                let identity = Transform::IDENTITY;
                self.flatten(node, &identity, &identity, None, depth, &mut instances)?;
                self.overflowed |= !instances.iter().all(finite_bounds);
                let shared = Arc::new(Aggregate::new(instances));
                self.defines[index] = DefineState::Done(shared.clone());
                Ok(shared)
            }
        }
    }
}
