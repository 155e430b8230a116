//! # strahl
//!
//! A classic (Whitted) ray tracer after the school paper in which it began: a
//! scene graph of objects in their own coordinate spaces, 4×4 homogeneous
//! transforms with cheap inverses, exact intersections with planes, convex
//! polyhedra, spheres, ellipsoids, boxes, cylinders, cones, tori, disks,
//! heightfields and triangle meshes, constructive solid geometry over the
//! solids among them, Phong shading from every visible light, shadows,
//! reflection and refraction.
//!
//! Scenes come from YAML files ([`format::load`]) or are built in code:
//!
//! ```
//! use strahl::{Camera, Light, LightKind, Material, Node, Primitive, Projection, Scene, SceneGraph};
//! use strahl::geometry::Sphere;
//! use strahl::math::{DVec3, Rgb};
//! use strahl::render::{render, RenderOptions};
//!
//! let camera = Camera::look_at(DVec3::new(0.0, 0.0, -5.0), DVec3::ZERO, DVec3::Y,
//!     Projection::Perspective { fov_y: 40f64.to_radians() }).unwrap();
//! let mut graph = SceneGraph::new(camera);
//! graph.settings.width = 32;
//! graph.settings.height = 24;
//! graph.lights.push(Light::new(LightKind::Point { position: DVec3::new(-5.0, 5.0, -5.0) }, Rgb::ONE));
//! let red = graph.add_material(Material { color: Rgb::new(0.8, 0.1, 0.1), ..Material::default() });
//! graph.objects.push(Node::shape(Primitive::Sphere(Sphere::new(DVec3::ZERO, 1.0))).with_material(red));
//!
//! let scene = Scene::new(graph).unwrap();
//! let (frame, stats) = render(&scene, &RenderOptions::default()).unwrap();
//! assert_eq!(frame.color.len(), 32 * 24);
//! assert!(frame.pixel(16, 12)[0] > frame.pixel(16, 12)[2]); // red in the middle
//! assert!(stats.rays.primary == 32 * 24);
//! ```

#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod animation;
pub mod atomic;
pub mod bvh;
pub mod camera;
pub mod checkpoint;
pub mod cli;
pub mod exr_file;
pub mod format;
pub mod framing;
pub mod geometry;
pub mod image;
pub mod input;
pub mod integrator;
pub mod light;
pub mod limits;
pub mod material;
pub mod math;
pub mod media;
pub mod models;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod text;
pub mod texture;

pub use camera::{Camera, Projection};
pub use geometry::Primitive;
pub use light::{Light, LightKind};
pub use limits::Limits;
pub use material::{Material, MaterialId};
pub use scene::{Node, Scene, SceneGraph};
