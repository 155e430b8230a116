//! A material set on an instance replaces the materials its define's model
//! files bring (an OBJ's `.mtl`, a glTF file's), as it does on the mesh or
//! import node itself; materials the scene sets inside the define stay.

use crate::material::MaterialId;
use crate::scene::{DefineId, Node, NodeContent, SceneGraph};
use std::collections::HashSet;

/// Points every instance that sets a material, and whose define holds a
/// model file's materials, at a copy of the define without them. The copies
/// are made once per define, and only for defines that need them.
pub(super) fn override_file_materials(graph: &mut SceneGraph, file: &HashSet<MaterialId>) {
    if file.is_empty() {
        return;
    }
    let count = graph.defines.len();
    let mut holds = vec![None; count];
    for d in 0..count {
        holds_file_materials(&graph.defines, d, file, &mut holds);
    }
    let holds: Vec<bool> = holds.into_iter().map(|h| h == Some(true)).collect();
    if !holds.iter().any(|&h| h) {
        return;
    }
    // The copies, appended after the defines; their instances point at
    // copies too, so a nested define loses its file's materials as well.
    let mut copy_of = vec![None; count];
    for d in (0..count).filter(|&d| holds[d]) {
        copy_of[d] = Some(DefineId((count + copy_of.iter().flatten().count()) as u32));
    }
    for d in (0..count).filter(|&d| holds[d]) {
        let mut copy = graph.defines[d].map_materials(&|m| m.filter(|m| !file.contains(m)));
        each_node(&mut copy, &mut |node| {
            if let NodeContent::Instance(id) = &mut node.content
                && let Some(c) = copy_of[id.0 as usize]
            {
                *id = c;
            }
        });
        graph.defines.push(copy);
    }
    // Instances with a material of their own, in the scene's objects and
    // in the original defines.
    let mut redirect = |node: &mut Node| {
        if node.material.is_some()
            && let NodeContent::Instance(id) = &mut node.content
            && let Some(c) = copy_of.get(id.0 as usize).copied().flatten()
        {
            *id = c;
        }
    };
    for node in graph.objects.iter_mut().chain(&mut graph.defines[..count]) {
        each_node(node, &mut redirect);
    }
}

/// Whether define `d` (or one it instances) holds one of `file`'s materials;
/// memoised in `holds` (defines form no cycles: the builder checked).
fn holds_file_materials(
    defines: &[Node],
    d: usize,
    file: &HashSet<MaterialId>,
    holds: &mut [Option<bool>],
) -> bool {
    if let Some(h) = holds[d] {
        return h;
    }
    fn walk(
        node: &Node,
        defines: &[Node],
        file: &HashSet<MaterialId>,
        holds: &mut [Option<bool>],
    ) -> bool {
        if node.material.is_some_and(|m| file.contains(&m)) {
            return true;
        }
        match &node.content {
            NodeContent::Group(children) | NodeContent::Csg(_, children) => {
                children.iter().any(|c| walk(c, defines, file, holds))
            }
            NodeContent::Instance(id) => holds_file_materials(defines, id.0 as usize, file, holds),
            NodeContent::Shape(_) => false,
        }
    }
    let h = walk(&defines[d], defines, file, holds);
    holds[d] = Some(h);
    h
}

/// Calls `f` on `node` and every node below it (not through instances).
fn each_node(node: &mut Node, f: &mut impl FnMut(&mut Node)) {
    f(node);
    if let NodeContent::Group(children) | NodeContent::Csg(_, children) = &mut node.content {
        for child in children {
            each_node(child, f);
        }
    }
}
