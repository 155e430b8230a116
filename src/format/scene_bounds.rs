//! The world-space box around a scene graph's bounded shapes (planes left
//! out), which `camera: auto` frames: read from the graph, before the scene
//! is compiled.

use crate::geometry::Shape;
use crate::math::Aabb;
use crate::scene::{CsgOp, Node, NodeContent, SceneGraph};

/// The box around the bounded shapes of `graph`'s objects; empty if there
/// are none.
#[must_use]
pub fn scene_bounds(graph: &SceneGraph) -> Aabb {
    // Each define's box is found once, however often it is instanced.
    let mut defines = vec![None; graph.defines.len()];
    graph.objects.iter().fold(Aabb::EMPTY, |b, node| {
        b.union(&placed(node, graph, &mut defines))
    })
}

/// A node's box in its parent's space.
fn placed(node: &Node, graph: &SceneGraph, defines: &mut [Option<Aabb>]) -> Aabb {
    let own = content(&node.content, graph, defines);
    if own.is_empty() {
        return own;
    }
    node.transform().apply_aabb(&own)
}

/// A node's box in its own space.
fn content(content: &NodeContent, graph: &SceneGraph, defines: &mut [Option<Aabb>]) -> Aabb {
    let union = |nodes: &[Node], defines: &mut [Option<Aabb>]| {
        nodes
            .iter()
            .fold(Aabb::EMPTY, |b, n| b.union(&placed(n, graph, defines)))
    };
    match content {
        NodeContent::Shape(shape) => shape.bounds().unwrap_or(Aabb::EMPTY),
        NodeContent::Group(children) => union(children, defines),
        // A difference lies within its first operand; the others within
        // the union of theirs.
        NodeContent::Csg(CsgOp::Difference, operands) => {
            union(&operands[..1.min(operands.len())], defines)
        }
        NodeContent::Csg(_, operands) => union(operands, defines),
        NodeContent::Instance(id) => {
            let i = id.0 as usize;
            if let Some(Some(b)) = defines.get(i) {
                return *b;
            }
            let Some(define) = graph.defines.get(i) else {
                return Aabb::EMPTY;
            };
            let b = placed(define, graph, defines);
            defines[i] = Some(b);
            b
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Plane, Primitive, Sphere};
    use crate::math::{DVec3, Transform};

    #[test]
    fn planes_are_left_out_and_transforms_applied() {
        let camera = crate::camera::Camera::look_at(
            DVec3::new(0.0, 0.0, 5.0),
            DVec3::ZERO,
            DVec3::Y,
            crate::camera::Projection::Perspective { fov_y: 1.0 },
        )
        .unwrap();
        let mut graph = SceneGraph::new(camera);
        graph
            .objects
            .push(Node::shape(Primitive::Plane(Plane::through(
                DVec3::ZERO,
                DVec3::Y,
            ))));
        assert!(scene_bounds(&graph).is_empty());
        let sphere = Node::shape(Primitive::Sphere(Sphere::new(DVec3::ZERO, 1.0)));
        let id = graph.define(sphere);
        graph.objects.push(
            Node::instance(id).with_transform(Transform::translation(DVec3::new(3.0, 0.0, 0.0))),
        );
        let b = scene_bounds(&graph);
        assert_eq!(b.min, DVec3::new(2.0, -1.0, -1.0));
        assert_eq!(b.max, DVec3::new(4.0, 1.0, 1.0));
    }
}
