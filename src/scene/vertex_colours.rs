//! Whether a scene's meshes colour their vertices: then every hit carries
//! its surface coordinates, in which the colour travels to the material.

use super::graph::{Node, NodeContent, SceneGraph};
use crate::geometry::Primitive;

/// Whether some mesh of `graph` (placed or only defined) has vertex colours.
pub(super) fn colours_vertices(graph: &SceneGraph) -> bool {
    // A stack, not recursion: a graph is walked here before its depth is
    // known to be within bounds (defines nobody uses are not compiled).
    let mut stack: Vec<&Node> = graph.objects.iter().chain(&graph.defines).collect();
    while let Some(node) = stack.pop() {
        match &node.content {
            NodeContent::Shape(Primitive::Mesh(mesh)) if mesh.has_colors() => return true,
            NodeContent::Shape(_) | NodeContent::Instance(_) => {}
            NodeContent::Group(children) | NodeContent::Csg(_, children) => {
                stack.extend(children);
            }
        }
    }
    false
}
