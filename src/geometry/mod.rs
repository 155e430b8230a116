//! Shapes, each in its own canonical object space. Geometry never sees world
//! space, materials or lights: the scene's instances carry the transforms.
//!
//! Every shape answers the same two-phase question. `intersect` finds the nearest
//! parameter `t` in `(0, t_max)` and remembers just enough (`ShapeHit::face`) for
//! `surface`, which computes the point and the outward normal for the winning hit
//! only. `occludes` answers whether anything lies in `(0, t_max)` (shadow rays)
//! and `bounds` gives an object-space box (`None` for the unbounded plane).

mod cuboid;
mod plane;
mod polyhedron;
mod sphere;

pub use cuboid::Cuboid;
pub use plane::Plane;
pub use polyhedron::{Polyhedron, PolyhedronError, RegularSolid};
pub use sphere::Sphere;

use crate::math::{Aabb, DVec3, Ray};

/// The result of the cheap first phase of an intersection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeHit {
    /// The ray parameter of the hit.
    pub t: f64,
    /// Which face was hit (shape specific: a plane index, a box side).
    pub face: u32,
}

/// The surface at a hit, in the shape's object space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The point on the surface.
    pub point: DVec3,
    /// The outward normal, not necessarily of unit length.
    pub normal: DVec3,
}

/// What every shape can do.
pub trait Shape {
    /// The nearest hit with `t` in `(0, t_max)`, if any.
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<ShapeHit>;

    /// The point and outward normal of a hit found by [`Shape::intersect`] on the same ray.
    fn surface(&self, ray: &Ray, hit: &ShapeHit) -> SurfacePoint;

    /// Whether the ray meets the shape anywhere in `(0, t_max)`.
    fn occludes(&self, ray: &Ray, t_max: f64) -> bool {
        self.intersect(ray, t_max).is_some()
    }

    /// An object-space box around the shape; `None` if it is unbounded.
    fn bounds(&self) -> Option<Aabb>;
}

/// Any of the shapes, dispatched by `match` (no virtual calls on the hot path).
#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// A sphere (also an ellipsoid, through a scaling transform).
    Sphere(Sphere),
    /// An infinite plane.
    Plane(Plane),
    /// An axis-aligned box.
    Cuboid(Cuboid),
    /// A convex polyhedron: an intersection of half-spaces.
    Polyhedron(Polyhedron),
}

impl Primitive {
    /// The names of the kinds, as the scene format spells them, in the order of
    /// [`Primitive::kind_index`].
    pub const KIND_NAMES: [&'static str; 4] = ["sphere", "plane", "box", "polyhedron"];

    /// The position of this shape's kind in [`Primitive::KIND_NAMES`].
    #[must_use]
    pub fn kind_index(&self) -> usize {
        match self {
            Primitive::Sphere(_) => 0,
            Primitive::Plane(_) => 1,
            Primitive::Cuboid(_) => 2,
            Primitive::Polyhedron(_) => 3,
        }
    }
}

macro_rules! dispatch {
    ($self:ident, $s:ident => $e:expr) => {
        match $self {
            Primitive::Sphere($s) => $e,
            Primitive::Plane($s) => $e,
            Primitive::Cuboid($s) => $e,
            Primitive::Polyhedron($s) => $e,
        }
    };
}

impl Shape for Primitive {
    #[inline]
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<ShapeHit> {
        dispatch!(self, s => s.intersect(ray, t_max))
    }

    #[inline]
    fn surface(&self, ray: &Ray, hit: &ShapeHit) -> SurfacePoint {
        dispatch!(self, s => s.surface(ray, hit))
    }

    #[inline]
    fn occludes(&self, ray: &Ray, t_max: f64) -> bool {
        dispatch!(self, s => s.occludes(ray, t_max))
    }

    fn bounds(&self) -> Option<Aabb> {
        dispatch!(self, s => s.bounds())
    }
}
