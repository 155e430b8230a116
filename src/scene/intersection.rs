//! A ray's hit, complete, and how it is carried out of a transformed space.

use crate::geometry::{SurfaceCoords, SurfacePoint};
use crate::material::MaterialId;
use crate::math::{DVec3, Ray, Transform, hit_error};
use std::num::NonZeroU32;

/// What a hit carries of the surface's texture coordinates: nothing (`()`,
/// for scenes whose materials read none, so that their hits stay small
/// enough to move without a call to `memcpy`) or [`SurfaceCoords`].
pub trait HitCoords: Copy + Default + PartialEq + std::fmt::Debug {
    /// Whether hits work their coordinates out (they cost trigonometry on
    /// curved shapes).
    const WANTED: bool;
    /// The coordinates a shape gave.
    fn from_coords(coords: SurfaceCoords) -> Self;
    /// The coordinates seen from a space whose `from_here` maps this one's
    /// points there.
    fn moved(self, from_here: &Transform) -> Self;
    /// The coordinates (zero for none).
    fn coords(&self) -> SurfaceCoords;
}

impl HitCoords for () {
    const WANTED: bool = false;
    #[inline]
    fn from_coords(_: SurfaceCoords) {}
    #[inline]
    fn moved(self, _: &Transform) {}
    #[inline]
    fn coords(&self) -> SurfaceCoords {
        SurfaceCoords::default()
    }
}

impl HitCoords for SurfaceCoords {
    const WANTED: bool = true;
    #[inline]
    fn from_coords(coords: SurfaceCoords) -> Self {
        coords
    }
    #[inline]
    fn moved(self, from_here: &Transform) -> Self {
        SurfaceCoords::moved(self, from_here)
    }
    #[inline]
    fn coords(&self) -> SurfaceCoords {
        *self
    }
}

/// A hit, complete: where, which way the surface faces, and what it is made
/// of; with the surface's texture coordinates where `C` carries them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intersection<C: HitCoords = ()> {
    /// The ray parameter.
    pub t: f64,
    /// The hit point.
    pub point: DVec3,
    /// The unit outward geometric normal.
    pub normal: DVec3,
    /// The unit normal for shading: the interpolated one of a smooth mesh (on
    /// the side of `normal`), else `normal` itself.
    pub shading_normal: DVec3,
    /// Where shadow rays start: `point`, or for a smooth mesh the point lifted
    /// towards the smooth surface.
    pub shadow_origin: DVec3,
    /// A bound on the error of `point` in each coordinate.
    pub error: f64,
    /// The material bound nearest to the shape, if any.
    pub material: Option<MaterialId>,
    /// The part of the shape hit (a mesh's triangle, a box's side): shadow
    /// rays leaving it may search the shape from there
    /// ([`Primitive::occludes_from`]; a mesh climbs its BVH from the
    /// triangle's leaf, [`Bvh::any_from`]). `None` for hits made by hand and
    /// on CSG objects (whose shadow rays start from the root).
    ///
    /// [`Primitive::occludes_from`]: crate::geometry::Primitive::occludes_from
    /// [`Bvh::any_from`]: crate::bvh::Bvh::any_from
    pub face: Option<HitFace>,
    /// The surface's texture coordinates at the hit, if `C` carries them.
    pub coords: C,
}

/// The part of a placed shape a hit is on: the instance that places it,
/// named by a tag of its address (compared, never followed), and the face
/// index the shape gave ([`ShapeHit::face`](crate::geometry::ShapeHit::face)).
///
/// A tag that matches the wrong instance (two instances whose addresses lie
/// a multiple of 32 GiB apart, or the copies of a shared `define`, which
/// are one instance placed several times) costs time, not correctness:
/// [`Primitive::occludes_from`](crate::geometry::Primitive::occludes_from) gives the same answer from any face.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HitFace {
    instance: NonZeroU32,
    face: u32,
}

impl HitFace {
    pub(super) fn new<T>(instance: &T, face: u32) -> Self {
        // The low bits of an address are alignment, always zero; the `| 1`
        // keeps the tag non-zero, so that `Option<HitFace>` fits in eight
        // bytes and a `Candidate` in 128 (see the size check there).
        let tag = (std::ptr::from_ref(instance).addr() >> 3) as u32;
        HitFace {
            instance: NonZeroU32::MIN | tag,
            face,
        }
    }

    /// The face, if `instance` is the one this hit was on.
    pub(super) fn on<T>(self, instance: &T) -> Option<u32> {
        (HitFace::new(instance, self.face) == self).then_some(self.face)
    }
}

impl<C: HitCoords> Intersection<C> {
    /// The hit at `surface`, found at `t` along a ray from `origin`, all in
    /// the shape's space, with no material or face yet.
    #[must_use]
    #[inline]
    pub fn on_surface(t: f64, surface: &SurfacePoint, origin: DVec3) -> Intersection<C> {
        let normal = surface.normal.normalize();
        let (shading_normal, shadow_origin) = match surface.smooth {
            Some(s) => (s.normal, s.shadow_origin),
            None => (normal, surface.point),
        };
        Intersection {
            t,
            point: surface.point,
            normal,
            shading_normal,
            shadow_origin,
            error: hit_error(origin, surface.point),
            material: None,
            face: None,
            coords: C::from_coords(surface.coords),
        }
    }

    /// The hit moved out of a space by `t` (parent from object), for the
    /// parent's `ray`; `local_error` bounds the error of the point before.
    #[must_use]
    pub fn moved(mut self, t: &Transform, ray: &Ray, local_error: f64) -> Intersection<C> {
        self.point = t.apply_point(self.point);
        self.normal = t.apply_normal(self.normal).normalize();
        self.shading_normal = t.apply_normal(self.shading_normal).normalize();
        self.shadow_origin = t.apply_point(self.shadow_origin);
        // An error in object space grows by at most the transform's stretch.
        let stretch = max_row_sum(t);
        self.error = (local_error * stretch).max(hit_error(ray.origin, self.point));
        if C::WANTED {
            self.coords = self.coords.moved(t);
        }
        self
    }
}

/// The largest absolute row sum of the linear part: how much the map can
/// enlarge an error box.
fn max_row_sum(t: &Transform) -> f64 {
    let m = t.matrix();
    (0..3)
        .map(|r| m.row(r).truncate().abs().element_sum())
        .fold(0.0, f64::max)
}
