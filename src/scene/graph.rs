//! The scene graph as the user describes it: nodes in their own coordinate
//! spaces, nested groups, named subtrees reused by instances (seed §2, §3.2).
//! The scene format builds one of these; programs can build one directly.

use crate::camera::Camera;
use crate::geometry::Primitive;
use crate::light::Light;
use crate::material::{Material, MaterialId};
use crate::math::{Rgb, Transform};
use crate::media::Fog;
use crate::sampling::Adaptive;

/// Image size, samples and the bounds on recursion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Samples per pixel; 1 means the ray through the pixel centre.
    pub samples: u32,
    /// How many secondary (reflection and refraction) bounces a path may take.
    pub max_depth: u32,
    /// A reflected or refracted ray whose share of the pixel's colour (the
    /// product of the weights along its path) falls below this is not traced,
    /// as POV-Ray's `adc_bailout`.
    pub adc_bailout: f64,
    /// The most reflected and refracted rays one camera sample may spawn; a
    /// sample that reaches it traces no more (`--max-rays-per-sample`).
    pub max_rays_per_sample: u32,
    /// Whether patterns and pictures are filtered by each ray's footprint
    /// (else they are read at the point, as POV-Ray reads them).
    pub filter_textures: bool,
    /// Adaptive sampling up to `samples` per pixel; `None` takes `samples`
    /// everywhere.
    pub adaptive: Option<Adaptive>,
}

impl RenderSettings {
    /// The default `adc_bailout`, POV-Ray's: one step of an 8-bit channel.
    pub const ADC_BAILOUT: f64 = 1.0 / 255.0;

    /// Caps the picture's size, samples and depth, for harnesses that render
    /// many scenes (the render fuzz target and its seeds' test).
    pub fn cap_work(&mut self, max_side: u32, max_samples: u32, max_depth: u32) {
        self.width = self.width.min(max_side);
        self.height = self.height.min(max_side);
        self.samples = self.samples.min(max_samples);
        self.max_depth = self.max_depth.min(max_depth);
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 640,
            height: 480,
            samples: 1,
            max_depth: 5,
            adc_bailout: Self::ADC_BAILOUT,
            max_rays_per_sample: crate::limits::Limits::default().max_rays_per_sample,
            filter_textures: true,
            adaptive: None,
        }
    }
}

/// The index of a reusable subtree (`define`) in [`SceneGraph::defines`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DefineId(pub u32);

/// What a node is.
#[derive(Clone, Debug, PartialEq)]
pub enum NodeContent {
    /// A shape in the node's space.
    Shape(Primitive),
    /// Child nodes, in the node's space.
    Group(Vec<Node>),
    /// A use of a defined subtree, in the node's space.
    Instance(DefineId),
    /// A set operation on solids (constructive solid geometry), in the node's
    /// space: the operands are nodes whose content is solid.
    Csg(CsgOp, Vec<Node>),
}

/// The set operations of constructive solid geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CsgOp {
    /// The points inside any operand (POV-Ray's `merge`: no surface inside
    /// another operand is drawn).
    Union,
    /// The points inside every operand.
    Intersection,
    /// The points inside the first operand and none of the others.
    Difference,
}

impl CsgOp {
    /// The operation's key in the scene format.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            CsgOp::Union => "union",
            CsgOp::Intersection => "intersection",
            CsgOp::Difference => "difference",
        }
    }
}

/// A node of the scene graph.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// The shape, group or instance.
    pub content: NodeContent,
    /// `parent_from_node`, kept only when it is not the identity (most nodes of
    /// a large scene have none, and a transform is 256 bytes).
    placement: Option<Box<Transform>>,
    /// The node's material; `None` inherits the parent's.
    pub material: Option<MaterialId>,
    /// An optional name, for messages.
    pub name: Option<String>,
    /// For a shape: its kind as the scene file names it, where that differs
    /// from its primitive's (a `cylinder` is a cone, an `ellipsoid` a
    /// placed sphere), so that a summary counts what the user wrote.
    pub kind: Option<&'static str>,
}

impl Node {
    fn new(content: NodeContent) -> Self {
        Self {
            content,
            placement: None,
            material: None,
            name: None,
            kind: None,
        }
    }

    /// A shape node.
    #[must_use]
    pub fn shape(shape: Primitive) -> Self {
        Self::new(NodeContent::Shape(shape))
    }

    /// A group of nodes.
    #[must_use]
    pub fn group(children: Vec<Node>) -> Self {
        Self::new(NodeContent::Group(children))
    }

    /// An instance of a defined subtree.
    #[must_use]
    pub fn instance(define: DefineId) -> Self {
        Self::new(NodeContent::Instance(define))
    }

    /// A set operation on solid operands.
    #[must_use]
    pub fn csg(op: CsgOp, operands: Vec<Node>) -> Self {
        Self::new(NodeContent::Csg(op, operands))
    }

    /// Sets the node's transform (`parent_from_node`).
    #[must_use]
    pub fn with_transform(mut self, transform: Transform) -> Self {
        self.placement = (!transform.is_identity()).then(|| Box::new(transform));
        self
    }

    /// A copy of this subtree with every node's material replaced by `f` of it
    /// (to move materials from one table to another, or to drop them).
    #[must_use]
    pub fn map_materials(&self, f: &impl Fn(Option<MaterialId>) -> Option<MaterialId>) -> Node {
        let content = match &self.content {
            NodeContent::Group(children) => {
                NodeContent::Group(children.iter().map(|c| c.map_materials(f)).collect())
            }
            NodeContent::Csg(op, operands) => {
                NodeContent::Csg(*op, operands.iter().map(|c| c.map_materials(f)).collect())
            }
            other => other.clone(),
        };
        Node {
            content,
            placement: self.placement.clone(),
            material: f(self.material),
            name: self.name.clone(),
            kind: self.kind,
        }
    }

    /// `parent_from_node`: where the node's space sits in its parent's.
    #[must_use]
    pub fn transform(&self) -> Transform {
        self.placement
            .as_deref()
            .copied()
            .unwrap_or(Transform::IDENTITY)
    }

    /// Sets the node's material.
    #[must_use]
    pub fn with_material(mut self, material: MaterialId) -> Self {
        self.material = Some(material);
        self
    }
}

/// Everything a scene is made of, before it is compiled for rendering.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneGraph {
    /// Image settings.
    pub settings: RenderSettings,
    /// The camera.
    pub camera: Camera,
    /// The colour of rays that hit nothing.
    pub background: Rgb,
    /// The scene's ambient light `C_ambient`.
    pub ambient: Rgb,
    /// Constant fog along the rays outside solids; `None` for clear air.
    pub fog: Option<Fog>,
    /// The lights.
    pub lights: Vec<Light>,
    /// The material table; [`MaterialId::DEFAULT`] (index 0) is the default material.
    pub materials: Vec<Material>,
    /// Reusable subtrees, indexed by [`DefineId`].
    pub defines: Vec<Node>,
    /// The root nodes.
    pub objects: Vec<Node>,
    /// What the loader skipped or changed that the user should hear about
    /// (triangles without area in a model file, say).
    pub notes: Vec<String>,
    /// The model files the scene names (meshes and glTF files, with the
    /// material libraries and buffers they name), each once, in the order
    /// first read: with the scene file, what its picture is
    /// made from (a checkpoint's fingerprint covers them).
    pub sources: Vec<std::path::PathBuf>,
    /// For an animated scene, which of `objects` may move from one frame to
    /// the next; the others are compiled once for a sequence (see
    /// [`crate::scene::StillShapes`]). `None` where that is not known (every
    /// object is compiled with every frame).
    pub moving: Option<Vec<bool>>,
}

impl SceneGraph {
    /// An empty scene seen by `camera`, with the format's defaults.
    #[must_use]
    pub fn new(camera: Camera) -> Self {
        Self {
            settings: RenderSettings::default(),
            camera,
            background: Rgb::ZERO,
            ambient: Rgb::ONE,
            fog: None,
            lights: Vec::new(),
            materials: vec![Material::default()],
            defines: Vec::new(),
            objects: Vec::new(),
            notes: Vec::new(),
            sources: Vec::new(),
            moving: None,
        }
    }

    /// Adds a material and returns its id.
    pub fn add_material(&mut self, material: Material) -> MaterialId {
        self.materials.push(material);
        MaterialId((self.materials.len() - 1) as u32)
    }

    /// Adds a reusable subtree and returns its id.
    pub fn define(&mut self, node: Node) -> DefineId {
        self.defines.push(node);
        DefineId((self.defines.len() - 1) as u32)
    }
}
