//! Shapes, each in its own canonical object space. Geometry never sees world
//! space, materials or lights: the scene's instances carry the transforms.
//!
//! Every shape answers the same two-phase question. `intersect` finds the nearest
//! parameter `t` in `(0, t_max)` and remembers just enough (`ShapeHit::face`) for
//! `surface`, which computes the point and the outward normal for the winning hit
//! only. `occludes` answers whether anything lies in `(0, t_max)` (shadow rays)
//! and `bounds` gives an object-space box (`None` for the unbounded plane).
//! A solid also answers where along the ray's line it is inside
//! (`crossings`, see `solid.rs`), which CSG combines.

mod cone;
mod coords;
mod crease;
mod cuboid;
mod disk;
mod heightfield;
mod mesh;
mod plane;
mod polyhedron;
mod smooth;
mod solid;
mod sphere;
mod torus;
mod triangle;

pub use cone::Cone;
pub use coords::SurfaceCoords;
pub use crease::{Creased, crease_normals};
pub use cuboid::Cuboid;
pub use disk::Disk;
pub use heightfield::Heightfield;
pub use mesh::{Mesh, MeshReport};
pub use plane::Plane;
pub use polyhedron::{Polyhedron, PolyhedronError, RegularSolid};
pub use solid::{Crossing, Solidity};
pub use sphere::Sphere;
pub use torus::Torus;

use crate::math::{Aabb, DVec3, Ray, Transform};

/// The result of the cheap first phase of an intersection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeHit {
    /// The ray parameter of the hit.
    pub t: f64,
    /// Which face was hit (shape specific: a plane index, a box side).
    pub face: u32,
    /// The shape's own parameters of the hit, which only its
    /// [`Shape::surface`] reads: what the first phase found anyway and the
    /// second would otherwise find again (a mesh triangle's barycentric
    /// weights of its corners). Zero for shapes that need none.
    pub params: [f64; 3],
}

impl ShapeHit {
    /// A hit on `face` at `t`, with no weights.
    #[must_use]
    #[inline]
    pub fn at(t: f64, face: u32) -> Self {
        ShapeHit {
            t,
            face,
            params: [0.0; 3],
        }
    }
}

/// The surface at a hit, in the shape's object space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The point on the surface.
    pub point: DVec3,
    /// The outward geometric normal, not necessarily of unit length.
    pub normal: DVec3,
    /// For surfaces shaded with interpolated normals (smooth meshes).
    pub smooth: Option<SmoothShading>,
    /// The point's texture coordinates.
    pub coords: SurfaceCoords,
}

/// How a smooth surface is shaded at a point, beside its true geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothShading {
    /// The interpolated normal, on the same side as the geometric normal.
    pub normal: DVec3,
    /// Where shadow rays start: the hit point lifted off the flat facet towards
    /// the smooth surface the vertex normals describe, so that shadows do not
    /// show the facets ("shadow terminator", after Hanika 2021).
    pub shadow_origin: DVec3,
}

impl SurfacePoint {
    /// A point of a surface shaded with its true normal.
    #[must_use]
    #[inline]
    pub fn flat(point: DVec3, normal: DVec3) -> Self {
        SurfacePoint {
            point,
            normal,
            smooth: None,
            coords: SurfaceCoords::default(),
        }
    }

    /// The point with texture coordinates `coords`.
    #[must_use]
    #[inline]
    pub fn with_coords(mut self, coords: SurfaceCoords) -> Self {
        self.coords = coords;
        self
    }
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

    /// The texture coordinates of a hit whose surface is `at` (asked only
    /// where a material reads them: they cost trigonometry on curved
    /// shapes). Zero for shapes without any.
    fn coords(&self, _ray: &Ray, _hit: &ShapeHit, _at: &SurfacePoint) -> SurfaceCoords {
        SurfaceCoords::default()
    }

    /// An object-space box around the shape; `None` if it is unbounded.
    fn bounds(&self) -> Option<Aabb>;

    /// Whether the shape has an inside (and so can be a CSG operand).
    fn solidity(&self) -> Solidity {
        Solidity::Surface("it is a surface with no inside")
    }

    /// For a solid: whether the ray is inside just after its origin, and the
    /// crossings of the surface in `(0, t_max)`, nearest first, entering and
    /// leaving in turn, pushed to `out` (see `solid.rs`). A surface has no
    /// inside, and no crossings.
    fn crossings(&self, _ray: &Ray, _t_max: f64, _out: &mut Vec<Crossing>) -> bool {
        false
    }

    /// The same shape moved by `t`, if a shape of this kind can express it
    /// exactly (a sphere under a similarity, say); `None` leaves the move to
    /// the instance's transform.
    fn transformed(&self, _t: &Transform) -> Option<Self>
    where
        Self: Sized,
    {
        None
    }
}

/// The shape kinds, one line each: the variant, the type that implements
/// [`Shape`] and the kind's name as the scene format and `strahl check` spell
/// it. Everything that lists or dispatches over kinds comes from this table.
macro_rules! shape_kinds {
    ($($(#[$doc:meta])* $variant:ident($shape:ty) = $name:literal,)+) => {
        /// Any of the shapes, dispatched by `match` (no virtual calls on the hot path).
        #[derive(Clone, Debug, PartialEq)]
        pub enum Primitive {
            $($(#[$doc])* $variant($shape),)+
        }

        impl Primitive {
            /// The names of the kinds, as the scene format spells them, in the
            /// order of [`Primitive::kind_index`].
            pub const KIND_NAMES: [&'static str; [$($name),+].len()] = [$($name),+];

            /// The position of this shape's kind in [`Primitive::KIND_NAMES`].
            #[must_use]
            pub fn kind_index(&self) -> usize {
                let mut index = 0;
                $(
                    if let Primitive::$variant(_) = self {
                        return index;
                    }
                    index += 1;
                )+
                unreachable!("every kind is listed, {index} of them")
            }

            /// The same shape moved by `t`, if it can be written exactly as a
            /// shape of the same kind in the parent space
            /// ([`Shape::transformed`]). The scene compiler uses this to spare
            /// such shapes the two matrix products per ray of a transformed
            /// instance.
            #[must_use]
            pub fn transformed(&self, t: &Transform) -> Option<Primitive> {
                match self {
                    $(Primitive::$variant(s) => s.transformed(t).map(|moved| Primitive::$variant(moved.into())),)+
                }
            }
        }

        macro_rules! dispatch {
            ($self_:ident, $s:ident => $e:expr) => {
                match $self_ {
                    $(Primitive::$variant($s) => $e,)+
                }
            };
        }
    };
}

shape_kinds! {
    /// A sphere (also an ellipsoid, through a scaling transform).
    Sphere(Sphere) = "sphere",
    /// An infinite plane.
    Plane(Plane) = "plane",
    /// An axis-aligned box.
    Cuboid(Cuboid) = "box",
    /// A convex polyhedron: an intersection of half-spaces.
    Polyhedron(Polyhedron) = "polyhedron",
    /// A triangle mesh, shared by every copy.
    Mesh(std::sync::Arc<Mesh>) = "mesh",
    /// A cone or cylinder.
    Cone(Cone) = "cone",
    /// A torus around the y axis.
    Torus(Torus) = "torus",
    /// A flat disk or annulus.
    Disk(Disk) = "disk",
    /// Heights over the unit square from a picture, shared by every copy.
    Heightfield(std::sync::Arc<Heightfield>) = "heightfield",
}

impl Primitive {
    /// [`Shape::occludes`] for a ray that leaves the shape's part `face` (as
    /// [`ShapeHit::face`] names it): the same answer, which a mesh (or a
    /// heightfield) finds faster by climbing its hierarchy from that
    /// triangle. Any `face` gives the right answer.
    #[inline(always)]
    #[must_use]
    pub fn occludes_from(&self, ray: &Ray, t_max: f64, face: u32) -> bool {
        match self {
            Primitive::Mesh(mesh) => mesh.occludes_from(ray, t_max, face),
            Primitive::Heightfield(field) => field.occludes_from(ray, t_max, face),
            other => other.occludes(ray, t_max),
        }
    }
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

    // Always, so that `occludes_from` dispatches once, as the shapes' own.
    #[inline(always)]
    fn occludes(&self, ray: &Ray, t_max: f64) -> bool {
        dispatch!(self, s => s.occludes(ray, t_max))
    }

    fn coords(&self, ray: &Ray, hit: &ShapeHit, at: &SurfacePoint) -> SurfaceCoords {
        dispatch!(self, s => s.coords(ray, hit, at))
    }

    fn bounds(&self) -> Option<Aabb> {
        dispatch!(self, s => s.bounds())
    }

    fn solidity(&self) -> Solidity {
        dispatch!(self, s => s.solidity())
    }

    #[inline]
    fn crossings(&self, ray: &Ray, t_max: f64, out: &mut Vec<Crossing>) -> bool {
        dispatch!(self, s => s.crossings(ray, t_max, out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hit(p: &Primitive, ray: &Ray) -> Option<(f64, DVec3)> {
        p.intersect(ray, f64::INFINITY)
            .map(|h| (h.t, p.surface(ray, &h).normal.normalize()))
    }

    #[test]
    fn baked_shapes_hit_where_transformed_ones_do() {
        let similarity = Transform::scaling(DVec3::splat(2.5))
            .unwrap()
            .then(&Transform::rotation_axis(DVec3::new(1.0, 2.0, 3.0), 0.7).unwrap())
            .then(&Transform::translation(DVec3::new(3.0, -1.0, 2.0)));
        let stretch = Transform::scaling(DVec3::new(2.0, -0.5, 3.0))
            .unwrap()
            .then(&Transform::translation(DVec3::new(1.0, 1.0, 1.0)));
        let cases = [
            (
                Primitive::Sphere(Sphere::new(DVec3::new(0.5, 0.0, 0.0), 1.0)),
                similarity,
            ),
            (
                Primitive::Cuboid(Cuboid::new(-DVec3::ONE, DVec3::new(1.0, 2.0, 3.0))),
                stretch,
            ),
            (
                Primitive::Plane(Plane::from_equation(1.0, 2.0, -1.0, 0.5)),
                similarity,
            ),
            (
                Primitive::Plane(Plane::from_equation(0.0, 1.0, 0.0, -1.0)),
                stretch,
            ),
            (
                Primitive::Disk(Disk::new(DVec3::new(0.5, 1.0, -2.0), 40.0, 10.0)),
                Transform::scaling(DVec3::splat(1.5))
                    .unwrap()
                    .then(&Transform::rotation_y(0.7))
                    .then(&Transform::translation(DVec3::new(3.0, -1.0, 2.0))),
            ),
        ];
        for (shape, t) in cases {
            let baked = shape.transformed(&t).expect("expressible");
            for i in 0..50 {
                let h = crate::sampling::mix(i);
                let dir = DVec3::new(
                    (h & 0xff) as f64 - 127.5,
                    ((h >> 8) & 0xff) as f64 - 127.5,
                    60.0,
                );
                let ray = Ray::new(DVec3::new(0.0, 0.0, -20.0), dir);
                let local = t.inverse().apply_ray(&ray);
                let expected =
                    hit(&shape, &local).map(|(t_hit, n)| (t_hit, t.apply_normal(n).normalize()));
                let actual = hit(&baked, &ray);
                match (expected, actual) {
                    (None, None) => {}
                    (Some((te, ne)), Some((ta, na))) => {
                        assert!(
                            (te - ta).abs() < 1e-9 * te.abs().max(1.0),
                            "{shape:?}: t {te} vs {ta}"
                        );
                        assert!((ne - na).length() < 1e-9, "{shape:?}: normal {ne} vs {na}");
                    }
                    other => panic!("{shape:?} ray {i}: {other:?}"),
                }
            }
        }
        // What cannot be expressed is left to a transformed instance.
        let squash = Transform::scaling(DVec3::new(1.0, 2.0, 1.0)).unwrap();
        assert!(
            Primitive::Sphere(Sphere::new(DVec3::ZERO, 1.0))
                .transformed(&squash)
                .is_none()
        );
        let turn = Transform::rotation_y(0.3);
        assert!(
            Primitive::Cuboid(Cuboid::new(-DVec3::ONE, DVec3::ONE))
                .transformed(&turn)
                .is_none()
        );
    }
}
