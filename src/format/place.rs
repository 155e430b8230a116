//! Model files' contents placed in a scene graph: their materials added to
//! its table, their shapes and nodes made scene-graph nodes. The readers in
//! `models` know the files and nothing of scenes; this is where the two meet.

use crate::geometry::Primitive;
use crate::material::{Material, MaterialId};
use crate::models::{GltfNode, GltfScene, NffScene};
use crate::scene::{Node, SceneGraph};

/// The scene an NFF file describes, as [`super::load`] makes it of a `.nff`
/// file (before checking it against the limits).
pub fn nff_graph(nff: NffScene) -> SceneGraph {
    let mut graph = SceneGraph::new(nff.camera);
    (graph.settings.width, graph.settings.height) = nff.resolution;
    graph.background = nff.background;
    graph.ambient = nff.ambient;
    graph.lights = nff.lights;
    let ids = add_materials(&mut graph, nff.materials);
    graph.objects = nff
        .objects
        .into_iter()
        .map(|object| {
            let mut node = Node::shape(object.shape).with_transform(object.transform);
            node.material = id(&ids, object.material);
            node
        })
        .collect();
    graph.notes = nff.notes;
    graph
}

/// Adds a glTF file's materials to `graph` and returns its scene as one
/// group, its nodes' materials pointing into the graph's table.
pub(super) fn gltf_root(scene: &GltfScene, graph: &mut SceneGraph, time: f64) -> Node {
    let ids = add_materials(graph, scene.materials.iter().cloned());
    Node::group(
        scene
            .nodes
            .iter()
            .map(|n| gltf_node(n, &ids, time))
            .collect(),
    )
}

/// A glTF node, posed at `time`, as a group of its meshes, then its
/// children; a node whose pose is singular then (scaled to nothing) is
/// drawn with nothing below it.
fn gltf_node(node: &GltfNode, ids: &[MaterialId], time: f64) -> Node {
    let Some(transform) = node.transform_at(time) else {
        return Node::group(Vec::new());
    };
    let meshes = node.meshes.iter().map(|part| {
        let mut shape = Node::shape(Primitive::Mesh(part.mesh.clone()));
        shape.material = id(ids, part.material);
        shape
    });
    let children = node
        .children
        .iter()
        .map(|child| gltf_node(child, ids, time));
    let mut group = Node::group(meshes.chain(children).collect()).with_transform(transform);
    group.name.clone_from(&node.name);
    group
}

/// Adds `materials` to the graph's table, returning their ids in order.
fn add_materials(
    graph: &mut SceneGraph,
    materials: impl IntoIterator<Item = Material>,
) -> Vec<MaterialId> {
    materials
        .into_iter()
        .map(|m| graph.add_material(m))
        .collect()
}

/// The graph's id for a file's material index (none for one past its table).
fn id(ids: &[MaterialId], material: Option<usize>) -> Option<MaterialId> {
    material.and_then(|m| ids.get(m).copied())
}
