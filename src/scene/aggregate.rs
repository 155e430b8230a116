//! Collections of placed objects and the ray queries over them.

use super::csg::Csg;
use super::intersection::{HitCoords, HitFace, Intersection};
use super::shadow_media;
use crate::bvh::{Bvh, RayBoxTest};
use crate::geometry::{Crossing, Primitive, Shape, ShapeHit, SurfaceCoords};
use crate::material::{Material, MaterialId, ShadingPoint};
use crate::math::{Aabb, DVec3, Ray, Rgb, Transform};
use std::sync::Arc;

/// What an instance places: one shape, or a shared collection with its own space.
#[derive(Clone, Debug)]
pub enum Object {
    /// A single shape.
    Primitive(Primitive),
    /// A collection shared by every instance of a `define`.
    Aggregate(Arc<Aggregate>),
    /// A set operation on solids, in its own space.
    Csg(Arc<Csg>),
}

/// An object placed in its parent's space.
#[derive(Clone, Debug)]
pub struct Instance {
    /// What is placed.
    pub object: Object,
    /// `parent_from_object`; `None` for the identity (most shapes), which saves
    /// both the memory and the two matrix products per ray.
    pub transform: Option<Box<Transform>>,
    /// The material bound along the path to this object, if any; an instance
    /// of a shared collection passes its own down to the members without one.
    pub material: Option<MaterialId>,
}

/// What a shadow ray's filters read: the material table, and the ray in
/// world space (where a varying material is evaluated).
#[derive(Clone, Copy, Debug)]
pub struct Shadow<'a> {
    /// The scene's materials.
    pub materials: &'a [Material],
    /// The shadow ray, in world space.
    pub world: Ray,
    /// Whether to record the transparent solids the ray crosses, for the
    /// media it passes (the scene has some that absorb).
    pub media: bool,
}

/// The winner of the cheap first phase, finished into an [`Intersection`] only once.
enum Candidate<'a, C: HitCoords> {
    Shape {
        instance: &'a Instance,
        shape: &'a Primitive,
        local_ray: Ray,
        hit: ShapeHit,
    },
    /// A nested collection's hit, already taken out to this space (a
    /// collection seldom finds two, and without the instance beside it the
    /// candidate is no larger than the hit).
    Nested(Intersection<C>),
}

// Moving a candidate or a hit larger than this becomes a call to `memcpy`,
// and every camera and shadow ray moves some.
const _: () = assert!(std::mem::size_of::<Option<Candidate<()>>>() <= 128);

thread_local! {
    /// The crossings of the last absorbing solid a shadow ray passed on this
    /// thread: kept, so that shadow rays allocate nothing once it has grown.
    static CROSSINGS: std::cell::RefCell<Vec<Crossing>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Records where the shadow ray (`ray` here, of `scale` world units per unit
/// of its parameter) goes into and out of `shape`, whose inside takes
/// `absorption`, within `(0, t_max)`; a surface has no inside and records
/// nothing.
#[cold]
fn record_media(
    shape: &Primitive,
    ray: &Ray,
    t_max: f64,
    scale: f64,
    absorption: Rgb,
    solid: usize,
) {
    CROSSINGS.with(|crossings| {
        let mut crossings = crossings.borrow_mut();
        crossings.clear();
        shape.crossings(ray, t_max, &mut crossings);
        for c in crossings.iter() {
            shadow_media::record(solid, c.hit.t * scale, c.entering, absorption);
        }
    });
}

impl Instance {
    /// Places `object` by `transform` (parent from object). A shape that can be
    /// moved exactly ([`Primitive::transformed`]) is stored moved, with no
    /// transform to apply per ray; the identity is not stored at all.
    #[must_use]
    pub fn placed(object: Object, transform: &Transform, material: Option<MaterialId>) -> Instance {
        Instance::placed_for(object, transform, material, false)
    }

    /// Places `object` as [`Instance::placed`] does; where `keep_frame`, a
    /// shape keeps its own space (a sphere's texture coordinates turn with
    /// it) rather than being stored moved.
    #[must_use]
    pub fn placed_for(
        object: Object,
        transform: &Transform,
        material: Option<MaterialId>,
        keep_frame: bool,
    ) -> Instance {
        let mut placed = Instance {
            object,
            transform: None,
            material,
        };
        if transform.is_identity() {
            return placed;
        }
        if let Object::Primitive(p) = &placed.object
            && !keep_frame
            && let Some(moved) = p.transformed(transform)
        {
            placed.object = Object::Primitive(moved);
            return placed;
        }
        placed.transform = Some(Box::new(*transform));
        placed
    }

    /// Whether the instance has finite bounds (it holds no plane).
    #[must_use]
    pub fn is_bounded(&self) -> bool {
        match &self.object {
            Object::Primitive(p) => p.bounds().is_some(),
            Object::Aggregate(a) => !a.has_unbounded(),
            Object::Csg(c) => c.bounds().is_some(),
        }
    }

    /// Tests the instance against the ray; if it is hit nearer than `t_max`,
    /// records the hit in `best` and returns its `t`, else returns `t_max`.
    #[inline]
    fn closer<'a, C: HitCoords>(
        &'a self,
        ray: &Ray,
        t_max: f64,
        best: &mut Option<Candidate<'a, C>>,
    ) -> f64 {
        let local_ray = self.local_ray(ray);
        match &self.object {
            Object::Primitive(shape) => match shape.intersect(&local_ray, t_max) {
                Some(hit) => {
                    *best = Some(Candidate::Shape {
                        instance: self,
                        shape,
                        local_ray,
                        hit,
                    });
                    hit.t
                }
                None => t_max,
            },
            Object::Aggregate(inner) => match inner.intersect(&local_ray, t_max) {
                Some(hit) => {
                    let t = hit.t;
                    *best = Some(Candidate::Nested(self.to_parent(ray, hit.error, hit)));
                    t
                }
                None => t_max,
            },
            Object::Csg(solid) => match solid.intersect(&local_ray, t_max) {
                Some(hit) => {
                    let t = hit.t;
                    *best = Some(Candidate::Nested(self.to_parent(ray, hit.error, hit)));
                    t
                }
                None => t_max,
            },
        }
    }

    /// Applies the instance's shadow filter if the ray passes it within
    /// `(0, t_max)`; returns `true` if it blocks the light completely.
    #[inline]
    fn filter(
        &self,
        ray: &Ray,
        t_max: f64,
        shadow: &Shadow,
        inherited: Option<MaterialId>,
        from: Option<HitFace>,
        passed: &mut Rgb,
    ) -> bool {
        let local_ray = self.local_ray(ray);
        let material = self.material.or(inherited);
        match &self.object {
            Object::Primitive(shape) => {
                let blocks = match from.and_then(|f| f.on(self)) {
                    Some(face) => shape.occludes_from(&local_ray, t_max, face),
                    None => shape.occludes(&local_ray, t_max),
                };
                if blocks {
                    let m = &shadow.materials[material.unwrap_or(MaterialId::DEFAULT).0 as usize];
                    if !m.is_transparent() {
                        return true;
                    }
                    *passed *= match m.shadow_varies() {
                        false => m.shadow_filter(),
                        true => self.filter_at_hit(shape, &local_ray, t_max, shadow, m),
                    };
                    if shadow.media {
                        let scale = shadow.world.direction.length();
                        let solid = std::ptr::from_ref(self) as usize;
                        record_media(shape, &local_ray, t_max, scale, m.absorption, solid);
                    }
                }
            }
            Object::Aggregate(inner) => {
                *passed *= inner.transmittance(&local_ray, t_max, shadow, material, from);
            }
            Object::Csg(solid) => {
                let media = shadow.media.then(|| shadow.world.direction.length());
                *passed *=
                    solid.transmittance(&local_ray, t_max, shadow.materials, material, media);
            }
        }
        *passed == Rgb::ZERO
    }

    /// The filter of material `m`, whose inputs vary, where the shadow ray
    /// (`local_ray` here) first meets the shape.
    #[cold]
    fn filter_at_hit(
        &self,
        shape: &Primitive,
        local_ray: &Ray,
        t_max: f64,
        shadow: &Shadow,
        m: &Material,
    ) -> Rgb {
        let Some(hit) = shape.intersect(local_ray, t_max) else {
            return m.shadow_filter();
        };
        let surface = shape.surface(local_ray, &hit);
        let coords = if m.reads_uv() {
            shape.coords(local_ray, &hit, &surface)
        } else {
            SurfaceCoords::default()
        };
        // Rays keep their parameter across spaces: `t` places the point in
        // the world. The footprint is left out (a point is looked up).
        let normal = match &self.transform {
            Some(t) => t.apply_normal(surface.normal),
            None => surface.normal,
        };
        let normal = normal.try_normalize().unwrap_or(DVec3::Y);
        let at = m.at(&ShadingPoint {
            point: shadow.world.at(hit.t),
            normal,
            geometric: normal,
            from_inside: false,
            view: -shadow.world.direction,
            coords,
            radius: 0.0,
        });
        at.transparency * at.color
    }

    #[inline]
    fn local_ray(&self, ray: &Ray) -> Ray {
        match &self.transform {
            Some(t) => t.inverse().apply_ray(ray),
            None => *ray,
        }
    }

    /// Takes a result in this instance's object space out to the parent's.
    fn to_parent<C: HitCoords>(
        &self,
        ray: &Ray,
        local_error: f64,
        hit: Intersection<C>,
    ) -> Intersection<C> {
        let mut hit = match &self.transform {
            Some(t) => hit.moved(t, ray, local_error),
            None => hit,
        };
        hit.material = hit.material.or(self.material);
        hit
    }

    /// Parent-space bounds of the bounded part (empty if there is none).
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        let local = match &self.object {
            Object::Primitive(p) => p.bounds().unwrap_or(Aabb::EMPTY),
            Object::Aggregate(a) => a.bounds(),
            Object::Csg(c) => c.bounds().unwrap_or(Aabb::EMPTY),
        };
        match &self.transform {
            Some(t) => t.apply_aabb(&local),
            None => local,
        }
    }
}

impl<C: HitCoords> Candidate<'_, C> {
    fn finish(self, ray: &Ray) -> Intersection<C> {
        match self {
            Candidate::Shape {
                instance,
                shape,
                local_ray,
                hit,
            } => {
                let mut surface = shape.surface(&local_ray, &hit);
                if C::WANTED {
                    surface.coords = shape.coords(&local_ray, &hit, &surface);
                }
                let mut local = Intersection::on_surface(hit.t, &surface, local_ray.origin);
                local.face = Some(HitFace::new(instance, hit.face));
                let error = local.error;
                instance.to_parent(ray, error, local)
            }
            Candidate::Nested(hit) => hit,
        }
    }
}

/// A collection of instances in one space, queried by rays through a BVH; the
/// unbounded members (planes) are kept aside and tested one by one.
#[derive(Clone, Debug, Default)]
pub struct Aggregate {
    /// The bounded members, in BVH order.
    bounded: Vec<Instance>,
    bvh: Bvh,
    unbounded: Vec<Instance>,
}

impl Aggregate {
    /// A collection of the given instances (its BVH is built here). The
    /// instances are reordered in place, without a second copy: large scenes
    /// are mostly instances.
    #[must_use]
    pub fn new(mut instances: Vec<Instance>) -> Self {
        let mut bounded_len = 0;
        for i in 0..instances.len() {
            if instances[i].is_bounded() {
                instances.swap(i, bounded_len);
                bounded_len += 1;
            }
        }
        let unbounded = instances.split_off(bounded_len);
        let mut bounded = instances;
        bounded.shrink_to_fit();
        let (bvh, order) = Bvh::build(bounded.iter().map(Instance::bounds));
        // Position `new` must hold instance `order[new]`: follow the cycles of
        // the permutation, swapping each instance straight into its place.
        let mut destination = vec![0u32; order.len()];
        for (new, &old) in order.iter().enumerate() {
            destination[old as usize] = new as u32;
        }
        for i in 0..bounded.len() {
            while destination[i] as usize != i {
                let j = destination[i] as usize;
                bounded.swap(i, j);
                destination.swap(i, j);
            }
        }
        Self {
            bounded,
            bvh,
            unbounded,
        }
    }

    /// The members, if there are at most `max` and all are shapes: a define
    /// this small is cheaper copied into each instance than entered as a
    /// nested collection.
    #[must_use]
    pub fn small_shapes(&self, max: usize) -> Option<&[Instance]> {
        let small = self.unbounded.is_empty()
            && self.bounded.len() <= max
            && self
                .bounded
                .iter()
                .all(|i| matches!(i.object, Object::Primitive(_)));
        small.then_some(self.bounded.as_slice())
    }

    /// The bounded members in the BVH's stored order, the BVH over them, and
    /// the unbounded ones.
    pub(crate) fn parts(&self) -> (&[Instance], &Bvh, &[Instance]) {
        (&self.bounded, &self.bvh, &self.unbounded)
    }

    /// The members, bounded ones first.
    pub fn instances(&self) -> impl Iterator<Item = &Instance> {
        self.bounded.iter().chain(&self.unbounded)
    }

    /// A box around the bounded members (unbounded ones such as planes are left out).
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    /// Whether something in the collection, or in one nested in it, is unbounded.
    #[must_use]
    pub fn has_unbounded(&self) -> bool {
        !self.unbounded.is_empty()
    }

    /// The nearest hit with `t` in `(0, t_max)`.
    #[must_use]
    pub fn intersect<C: HitCoords>(&self, ray: &Ray, t_max: f64) -> Option<Intersection<C>> {
        let mut best: Option<Candidate<C>> = None;
        let mut t_best = t_max;
        for instance in &self.unbounded {
            t_best = instance.closer(ray, t_best, &mut best);
        }
        let bounded = &self.bounded;
        if let [only] = bounded.as_slice() {
            // One object (a scene of one mesh, say): a hierarchy over it
            // would only add a box test (and the ray's setup for it) to the
            // object's own test, which a mesh or nested collection starts
            // with its own hierarchy's root anyway.
            only.closer(ray, t_best, &mut best);
        } else {
            self.bvh
                .closest(&RayBoxTest::new(ray), t_best, |range, mut t| {
                    for instance in &bounded[range] {
                        t = instance.closer(ray, t, &mut best);
                    }
                    t
                });
        }
        best.map(|c| c.finish(ray))
    }

    /// The share of light that passes along the ray over `(0, t_max)`: zero if an
    /// opaque object blocks it, otherwise the product of the filters
    /// (`transparency * color`) of the transparent objects it passes, each counted
    /// once however often the ray crosses its surface. Stops at the first opaque
    /// blocker. `from` is the part of a shape the ray leaves, if any.
    #[must_use]
    pub fn transmittance(
        &self,
        ray: &Ray,
        t_max: f64,
        shadow: &Shadow,
        inherited: Option<MaterialId>,
        from: Option<HitFace>,
    ) -> Rgb {
        let mut passed = Rgb::ONE;
        let mut blocked = self
            .unbounded
            .iter()
            .any(|i| i.filter(ray, t_max, shadow, inherited, from, &mut passed));
        if !blocked {
            let bounded = &self.bounded;
            blocked = if let [only] = bounded.as_slice() {
                only.filter(ray, t_max, shadow, inherited, from, &mut passed)
            } else {
                self.bvh.any(&RayBoxTest::new(ray), t_max, |range| {
                    bounded[range]
                        .iter()
                        .any(|i| i.filter(ray, t_max, shadow, inherited, from, &mut passed))
                })
            };
        }
        if blocked { Rgb::ZERO } else { passed }
    }
}
