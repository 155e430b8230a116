//! Constructive solid geometry: union, intersection and difference of
//! solids, answered exactly. Each operand says where along the ray it is
//! inside (`Shape::crossings`), and the node combines those intervals
//! (`walk.rs`); the surface seen is the operand surface where the result's
//! inside begins or ends, with its operand's material and its normal turned
//! out of the result.
//!
//! A CSG object lives in its own space, like a shared collection: its
//! operand tree is flattened when the scene is compiled (`build.rs`) into
//! leaves (shapes with their transform to this space) and nodes (an
//! operation over operands, searched through a BVH of their boxes).

mod build;
mod walk;

pub(super) use build::compile;
pub use build::operand_problem;

use super::intersection::{HitCoords, Intersection};
use crate::bvh::{Bvh, RayBoxTest};
use crate::geometry::{Primitive, Shape};
use crate::material::{Material, MaterialId};
use crate::math::{Aabb, Ray, Rgb, Transform};
use crate::scene::CsgOp;
use crate::scene::shadow_media;
use walk::{Boundary, Walk};

/// A CSG object: a tree of set operations over solid shapes.
#[derive(Clone, Debug)]
pub struct Csg {
    leaves: Vec<Leaf>,
    nodes: Vec<CsgNode>,
    root: u32,
    /// Whether every leaf that sets its own material sets an opaque one.
    opaque_own: bool,
    /// Whether some leaf takes the CSG node's material.
    any_inherits: bool,
}

/// A shape of the tree, placed in the object's space.
#[derive(Clone, Debug)]
struct Leaf {
    shape: Primitive,
    /// `csg_from_leaf`; `None` for the identity.
    transform: Option<Box<Transform>>,
    /// The material set nearest to the shape inside the CSG, if any (else
    /// the CSG node's own, which its instance carries).
    material: Option<MaterialId>,
}

/// One operation over its operands.
#[derive(Clone, Debug)]
struct CsgNode {
    op: CsgOp,
    /// The bounded operands in the BVH's order, then the unbounded ones.
    operands: Vec<Operand>,
    bounded: usize,
    bvh: Bvh,
    /// For a difference, the position in `operands` of the first operand,
    /// the one the others are taken from.
    minuend: usize,
    /// The box of the result in the object's space; `None` if unbounded.
    bounds: Option<Aabb>,
}

/// An operand: a leaf or a nested node, by index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Operand {
    Leaf(u32),
    Node(u32),
}

impl Leaf {
    fn local_ray(&self, ray: &Ray) -> Ray {
        match &self.transform {
            Some(t) => t.inverse().apply_ray(ray),
            None => *ray,
        }
    }
}

impl Csg {
    /// A box around the result, in the object's space; `None` if it is
    /// unbounded (a half-space in a union, say).
    #[must_use]
    pub fn bounds(&self) -> Option<Aabb> {
        self.nodes[self.root as usize].bounds
    }

    /// The CSG node `op` over `operands`, compiled into an object in the
    /// node's own space (the scene compiler does this for every CSG node).
    pub fn new(
        op: CsgOp,
        operands: &[crate::scene::Node],
        graph: &crate::scene::SceneGraph,
    ) -> Result<Csg, crate::scene::SceneError> {
        let reads_uv = graph
            .materials
            .iter()
            .any(crate::material::Material::reads_uv);
        compile(op, operands, graph, 0, &mut |m, _| m, reads_uv)
    }

    /// How many shapes the object holds.
    #[must_use]
    pub fn leaf_count(&self) -> usize {
        self.leaves.len()
    }

    fn walk(&self, ray: &Ray, t_max: f64) -> Walk<'_> {
        Walk::new(self, &self.nodes[self.root as usize], ray, t_max)
    }

    /// The root node, if it is a union that the ray starts outside of:
    /// then the result's first crossing is the nearest surface of any
    /// operand, found as a group finds its nearest hit, and whether there
    /// is one as a group answers a shadow ray. Only the operands whose
    /// boxes hold the origin are asked whether they hold it.
    fn union_from_outside(&self, ray: &Ray) -> Option<&CsgNode> {
        let root = &self.nodes[self.root as usize];
        if root.op != CsgOp::Union {
            return None;
        }
        // (With `t_max` 0 nothing is pushed: the lists stay unallocated.)
        let holds_origin = |index: usize| match root.operands[index] {
            Operand::Leaf(l) => {
                let leaf = &self.leaves[l as usize];
                leaf.shape
                    .crossings(&leaf.local_ray(ray), 0.0, &mut Vec::new())
            }
            Operand::Node(n) => {
                Walk::new(self, &self.nodes[n as usize], ray, 0.0).all(&mut Vec::new())
            }
        };
        let mut inside = false;
        let o = ray.origin;
        root.bvh.overlapping(&Aabb::new(o, o), |index| {
            inside = holds_origin(index);
            !inside
        });
        let inside = inside || (root.bounded..root.operands.len()).any(holds_origin);
        (!inside).then_some(root)
    }

    /// The nearest surface of an operand of `node` in `(0, t_max)`, for a
    /// ray that starts outside all of them: where it enters the result.
    fn nearest_operand(&self, node: &CsgNode, ray: &Ray, t_max: f64) -> Option<Boundary> {
        let mut best: Option<Boundary> = None;
        let mut closer = |index: usize, t_best: f64| -> f64 {
            let found = match node.operands[index] {
                Operand::Leaf(l) => {
                    let leaf = &self.leaves[l as usize];
                    leaf.shape
                        .intersect(&leaf.local_ray(ray), t_best)
                        .map(|hit| Boundary {
                            hit,
                            entering: true,
                            leaf: l,
                        })
                }
                Operand::Node(n) => Walk::new(self, &self.nodes[n as usize], ray, t_best).next(),
            };
            match found {
                Some(b) if b.hit.t < t_best => {
                    best = Some(b);
                    b.hit.t
                }
                _ => t_best,
            }
        };
        let mut t_best = t_max;
        for index in node.bounded..node.operands.len() {
            t_best = closer(index, t_best);
        }
        node.bvh
            .closest(&RayBoxTest::new(ray), t_best, |range, mut t| {
                for index in range {
                    t = closer(index, t);
                }
                t
            });
        best
    }

    /// Whether an operand of `node` has a surface in `(0, t_max)`.
    fn any_operand(&self, node: &CsgNode, ray: &Ray, t_max: f64) -> bool {
        let meets = |index: usize| match node.operands[index] {
            Operand::Leaf(l) => {
                let leaf = &self.leaves[l as usize];
                leaf.shape.occludes(&leaf.local_ray(ray), t_max)
            }
            Operand::Node(n) => Walk::new(self, &self.nodes[n as usize], ray, t_max)
                .next()
                .is_some(),
        };
        (node.bounded..node.operands.len()).any(meets)
            || node.bvh.any(&RayBoxTest::new(ray), t_max, |range| {
                range.into_iter().any(meets)
            })
    }

    /// The nearest point in `(0, t_max)` where the ray enters or leaves the
    /// result, in the object's space.
    #[must_use]
    pub fn intersect<C: HitCoords>(&self, ray: &Ray, t_max: f64) -> Option<Intersection<C>> {
        let boundary = match self.union_from_outside(ray) {
            Some(root) => self.nearest_operand(root, ray, t_max),
            None => self.walk(ray, t_max).next(),
        }?;
        Some(self.finish(ray, &boundary))
    }

    /// Whether the ray enters or leaves the result anywhere in `(0, t_max)`.
    #[must_use]
    pub fn occludes(&self, ray: &Ray, t_max: f64) -> bool {
        match self.union_from_outside(ray) {
            Some(root) => self.any_operand(root, ray, t_max),
            None => self.walk(ray, t_max).next().is_some(),
        }
    }

    /// The share of light passing along the ray over `(0, t_max)`: zero if
    /// it crosses an opaque part of the result's surface, else the product
    /// of the filters of the materials of the surfaces it crosses, each
    /// material once (a glass lens made of two spheres filters as one piece
    /// of glass). Where the ray enters and leaves the result is recorded for
    /// the shadow's media where `media` is given (`shadow_media`): it is how
    /// long one unit of the ray's parameter is in the world. `inherited` is
    /// the material of the CSG node.
    #[must_use]
    pub fn transmittance(
        &self,
        ray: &Ray,
        t_max: f64,
        materials: &[Material],
        inherited: Option<MaterialId>,
        media: Option<f64>,
    ) -> Rgb {
        let opaque = self.opaque_own
            && (!self.any_inherits
                || !materials[inherited.unwrap_or(MaterialId::DEFAULT).0 as usize]
                    .is_transparent());
        if opaque {
            return if self.occludes(ray, t_max) {
                Rgb::ZERO
            } else {
                Rgb::ONE
            };
        }
        let mut walk = self.walk(ray, t_max);
        let mut passed = Rgb::ONE;
        let mut seen: Vec<MaterialId> = Vec::new();
        let solid = std::ptr::from_ref(self) as usize;
        while let Some(b) = walk.next() {
            let id = self.leaves[b.leaf as usize]
                .material
                .or(inherited)
                .unwrap_or(MaterialId::DEFAULT);
            let m = &materials[id.0 as usize];
            // The result's inside takes what the surface the ray enters by
            // holds (a leaving crossing's own is not read).
            if let Some(scale) = media {
                shadow_media::record(solid, b.hit.t * scale, b.entering, m.absorption);
            }
            if seen.contains(&id) {
                continue;
            }
            seen.push(id);
            if !m.is_transparent() {
                return Rgb::ZERO;
            }
            passed *= m.shadow_filter();
        }
        passed
    }

    /// The hit at a boundary of the result: the leaf's surface there, taken
    /// to the object's space, its normals turned out of the result.
    fn finish<C: HitCoords>(&self, ray: &Ray, b: &Boundary) -> Intersection<C> {
        let leaf = &self.leaves[b.leaf as usize];
        let local = leaf.local_ray(ray);
        let mut surface = leaf.shape.surface(&local, &b.hit);
        if C::WANTED {
            surface.coords = leaf.shape.coords(&local, &b.hit, &surface);
        }
        let mut hit = Intersection::on_surface(b.hit.t, &surface, local.origin);
        hit.material = leaf.material;
        let error = hit.error;
        if let Some(t) = &leaf.transform {
            hit = hit.moved(t, ray, error);
        }
        // Out of the result: against the ray where it enters, along it where
        // it leaves (a subtracted operand's surface is seen from inside).
        if (hit.normal.dot(ray.direction) < 0.0) != b.entering {
            hit.normal = -hit.normal;
            hit.shading_normal = -hit.shading_normal;
        }
        hit
    }
}

#[cfg(test)]
mod tests;
