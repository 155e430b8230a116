//! The world-space box around a scene graph's bounded shapes (planes left
//! out), which `camera: auto` frames, and each object's, which the placement
//! warnings judge: read from the graph, before the scene is compiled.

use crate::geometry::Shape;
use crate::math::Aabb;
use crate::scene::{CsgOp, Node, NodeContent, SceneGraph};

/// The box around the bounded shapes of `graph`'s objects; empty if there
/// are none.
#[must_use]
pub fn scene_bounds(graph: &SceneGraph) -> Aabb {
    object_bounds(graph)
        .iter()
        .fold(Aabb::EMPTY, |b, o| b.union(&o.finite))
}

/// What a node reaches: the box of its bounded shapes, and whether some
/// shape in it has no bounds (a plane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Reach {
    /// The box around the bounded shapes; empty if there are none.
    pub finite: Aabb,
    /// Whether a shape without bounds lies in it.
    pub unbounded: bool,
}

impl Reach {
    const NOTHING: Reach = Reach {
        finite: Aabb::EMPTY,
        unbounded: false,
    };

    fn union(self, other: Reach) -> Reach {
        Reach {
            finite: self.finite.union(&other.finite),
            unbounded: self.unbounded || other.unbounded,
        }
    }
}

/// The reach of each of `graph`'s objects, in world space, in their order.
#[must_use]
pub(crate) fn object_bounds(graph: &SceneGraph) -> Vec<Reach> {
    // Each define's reach is found once, however often it is instanced, so
    // instances of instances cost no more than their defines.
    let mut defines = vec![None; graph.defines.len()];
    graph
        .objects
        .iter()
        .map(|node| placed(node, graph, &mut defines))
        .collect()
}

/// A node's reach in its parent's space.
fn placed(node: &Node, graph: &SceneGraph, defines: &mut [Option<Reach>]) -> Reach {
    let own = content(&node.content, graph, defines);
    if own.finite.is_empty() {
        return own;
    }
    Reach {
        finite: node.transform().apply_aabb(&own.finite),
        ..own
    }
}

/// A node's reach in its own space.
fn content(content: &NodeContent, graph: &SceneGraph, defines: &mut [Option<Reach>]) -> Reach {
    let union = |nodes: &[Node], defines: &mut [Option<Reach>]| {
        nodes
            .iter()
            .fold(Reach::NOTHING, |b, n| b.union(placed(n, graph, defines)))
    };
    match content {
        NodeContent::Shape(shape) => shape.bounds().map_or(
            Reach {
                finite: Aabb::EMPTY,
                unbounded: true,
            },
            |finite| Reach {
                finite,
                unbounded: false,
            },
        ),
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
                return Reach::NOTHING;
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
        assert!(object_bounds(&graph)[0].unbounded);
        let sphere = Node::shape(Primitive::Sphere(Sphere::new(DVec3::ZERO, 1.0)));
        let id = graph.define(sphere);
        graph.objects.push(
            Node::instance(id).with_transform(Transform::translation(DVec3::new(3.0, 0.0, 0.0))),
        );
        let b = scene_bounds(&graph);
        assert_eq!(b.min, DVec3::new(2.0, -1.0, -1.0));
        assert_eq!(b.max, DVec3::new(4.0, 1.0, 1.0));
        assert!(!object_bounds(&graph)[1].unbounded);
    }
}
