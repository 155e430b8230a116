//! From the operand nodes of a CSG node to the flattened tree: leaves with
//! their transforms composed down to the object's space, groups and
//! instances of solids taken as unions, a BVH over each node's operands.

use super::{Csg, CsgNode, Leaf, Operand};
use crate::bvh::Bvh;
use crate::geometry::{Shape, Solidity};
use crate::material::MaterialId;
use crate::math::{Aabb, Transform};
use crate::scene::{CsgOp, Node, NodeContent, SceneError, SceneGraph};
use std::collections::{HashMap, HashSet};

/// Why `node` cannot be an operand of CSG, if it cannot: it or a member of
/// it is no solid (a disk, an open cylinder, a mesh with a border). For
/// the loader's error, which names the operand. Instances are followed
/// into the graph's defines, each define once; one that does not exist yet
/// is passed over (the compiler checks again).
#[must_use]
pub fn operand_problem(node: &Node, graph: &SceneGraph) -> Option<String> {
    fn check(
        node: &Node,
        graph: &SceneGraph,
        depth: usize,
        seen: &mut HashSet<u32>,
    ) -> Option<String> {
        if depth > crate::limits::MAX_NESTING {
            return None;
        }
        match &node.content {
            NodeContent::Shape(p) => match p.solidity() {
                Solidity::Solid => None,
                Solidity::Surface(why) if depth == 0 => Some(why.to_owned()),
                Solidity::Surface(why) => Some(format!("it holds a {}, and {why}", kind_name(p))),
            },
            NodeContent::Group(children) | NodeContent::Csg(_, children) => {
                if children.is_empty() {
                    return Some("it is empty, and an empty operand has no inside".to_owned());
                }
                children
                    .iter()
                    .find_map(|c| check(c, graph, depth + 1, seen))
            }
            NodeContent::Instance(id) => {
                if !seen.insert(id.0) {
                    return None;
                }
                graph
                    .defines
                    .get(id.0 as usize)
                    .and_then(|d| check(d, graph, depth, seen))
            }
        }
    }
    check(node, graph, 0, &mut HashSet::new())
}

fn kind_name(p: &crate::geometry::Primitive) -> &'static str {
    crate::geometry::Primitive::KIND_NAMES[p.kind_index()]
}

/// Compiles the CSG node `op` over `operands` into an object in the node's
/// own space.
pub(in crate::scene) fn compile(
    op: CsgOp,
    operands: &[Node],
    graph: &SceneGraph,
    depth: usize,
    bind: &mut dyn FnMut(MaterialId, &Transform) -> MaterialId,
    reads_uv: bool,
) -> Result<Csg, SceneError> {
    // Counted first: instances of instances can stand for more shapes than
    // memory holds, and flattening copies every one.
    let mut counted = HashMap::new();
    let mut total = 0u64;
    for operand in operands {
        total = total.saturating_add(leaves(operand, graph, depth, &mut counted)?);
    }
    if total > crate::limits::MAX_CSG_LEAVES as u64 {
        return Err(SceneError::CsgTooLarge);
    }
    let mut builder = Builder {
        graph,
        bind,
        reads_uv,
        leaves: Vec::new(),
        nodes: Vec::new(),
        open_defines: Vec::new(),
    };
    let root = builder.node(op, operands, &Transform::IDENTITY, None, depth)?;
    let Operand::Node(root) = root else {
        unreachable!("a node is built as a node")
    };
    let own = builder.leaves.iter().filter_map(|l| l.material);
    let opaque_own = own.into_iter().all(|m| {
        graph
            .materials
            .get(m.0 as usize)
            .is_some_and(|m| !m.is_transparent())
    });
    let any_inherits = builder.leaves.iter().any(|l| l.material.is_none());
    Ok(Csg {
        leaves: builder.leaves,
        nodes: builder.nodes,
        root,
        opaque_own,
        any_inherits,
    })
}

/// How many shapes `node` holds once flattened (saturating), each define
/// counted once (`counted`: `None` while it is being counted, for cycles).
fn leaves(
    node: &Node,
    graph: &SceneGraph,
    depth: usize,
    counted: &mut HashMap<u32, Option<u64>>,
) -> Result<u64, SceneError> {
    if depth > crate::limits::MAX_NESTING {
        return Err(SceneError::TooDeep);
    }
    match &node.content {
        NodeContent::Shape(_) => Ok(1),
        NodeContent::Group(children) | NodeContent::Csg(_, children) => {
            children.iter().try_fold(0u64, |sum, c| {
                Ok(sum.saturating_add(leaves(c, graph, depth + 1, counted)?))
            })
        }
        NodeContent::Instance(id) => match counted.get(&id.0) {
            Some(Some(n)) => Ok(*n),
            Some(None) => Err(SceneError::InstanceCycle(id.0)),
            None => {
                let define = graph
                    .defines
                    .get(id.0 as usize)
                    .ok_or(SceneError::UnknownDefine(id.0))?;
                counted.insert(id.0, None);
                let n = leaves(define, graph, depth + 1, counted)?;
                counted.insert(id.0, Some(n));
                Ok(n)
            }
        },
    }
}

struct Builder<'g, 'b> {
    graph: &'g SceneGraph,
    /// The material to use for one set on a node placed by the transform
    /// (`csg_from_node`): itself, or a copy bound to the node's space.
    bind: &'b mut dyn FnMut(MaterialId, &Transform) -> MaterialId,
    /// Whether some material reads texture coordinates (then shapes keep
    /// their own frames rather than being baked).
    reads_uv: bool,
    leaves: Vec<Leaf>,
    nodes: Vec<CsgNode>,
    /// The defines being flattened, to refuse a cycle.
    open_defines: Vec<u32>,
}

impl Builder<'_, '_> {
    /// The operand for `node`, placed by `parent` (object from the node's
    /// parent), with `inherited` the material set nearest above it inside
    /// the CSG.
    fn operand(
        &mut self,
        node: &Node,
        parent: &Transform,
        inherited: Option<MaterialId>,
        depth: usize,
    ) -> Result<Operand, SceneError> {
        if depth > crate::limits::MAX_NESTING {
            return Err(SceneError::TooDeep);
        }
        let here = node.transform().then(parent);
        // A material whose patterns read space is bound to this node's.
        let material = node.material.map(|m| (self.bind)(m, &here)).or(inherited);
        match &node.content {
            NodeContent::Shape(shape) => {
                if let Solidity::Surface(why) = shape.solidity() {
                    return Err(SceneError::NotSolid(format!(
                        "a {}: {why}",
                        kind_name(shape)
                    )));
                }
                if self.leaves.len() >= crate::limits::MAX_CSG_LEAVES {
                    return Err(SceneError::CsgTooLarge);
                }
                let (shape, transform) = if here.is_identity() {
                    (shape.clone(), None)
                } else if let Some(moved) = shape.transformed(&here).filter(|_| !self.reads_uv) {
                    (moved, None)
                } else {
                    (shape.clone(), Some(Box::new(here)))
                };
                self.leaves.push(Leaf {
                    shape,
                    transform,
                    material,
                });
                Ok(Operand::Leaf(self.leaves.len() as u32 - 1))
            }
            NodeContent::Group(children) if children.len() == 1 => {
                self.operand(&children[0], &here, material, depth + 1)
            }
            NodeContent::Group(children) => {
                self.node(CsgOp::Union, children, &here, material, depth + 1)
            }
            NodeContent::Csg(op, children) => self.node(*op, children, &here, material, depth + 1),
            NodeContent::Instance(id) => {
                let Some(define) = self.graph.defines.get(id.0 as usize) else {
                    return Err(SceneError::UnknownDefine(id.0));
                };
                if self.open_defines.contains(&id.0) {
                    return Err(SceneError::InstanceCycle(id.0));
                }
                self.open_defines.push(id.0);
                let operand = self.operand(define, &here, material, depth + 1);
                self.open_defines.pop();
                operand
            }
        }
    }

    /// A node of `op` over `children`, each placed by `here`.
    fn node(
        &mut self,
        op: CsgOp,
        children: &[Node],
        here: &Transform,
        material: Option<MaterialId>,
        depth: usize,
    ) -> Result<Operand, SceneError> {
        if children.is_empty() {
            return Err(SceneError::EmptyCsg(op.name()));
        }
        let mut operands = Vec::with_capacity(children.len());
        for child in children {
            operands.push(self.operand(child, here, material, depth)?);
        }
        let boxes: Vec<Option<Aabb>> = operands.iter().map(|o| self.bounds_of(*o)).collect();
        let bounds = match op {
            CsgOp::Union => boxes
                .iter()
                .try_fold(Aabb::EMPTY, |acc, b| b.map(|b| acc.union(&b))),
            CsgOp::Intersection => boxes.iter().flatten().fold(None, |acc: Option<Aabb>, b| {
                Some(acc.map_or(*b, |a| overlap(&a, b)))
            }),
            CsgOp::Difference => boxes[0],
        };
        // Bounded operands first, in the BVH's order; the first operand's
        // new position remembered.
        let bounded: Vec<(usize, Aabb)> = boxes
            .iter()
            .enumerate()
            .filter_map(|(i, b)| b.map(|b| (i, b)))
            .collect();
        let (bvh, order) = Bvh::build(bounded.iter().map(|(_, b)| *b));
        let in_order: Vec<usize> = order.iter().map(|&k| bounded[k as usize].0).collect();
        let unbounded = (0..operands.len()).filter(|&i| boxes[i].is_none());
        let positions: Vec<usize> = in_order.iter().copied().chain(unbounded).collect();
        let minuend = positions.iter().position(|&i| i == 0).unwrap_or(0);
        self.nodes.push(CsgNode {
            op,
            operands: positions.iter().map(|&i| operands[i]).collect(),
            bounded: in_order.len(),
            bvh,
            minuend,
            bounds,
        });
        Ok(Operand::Node(self.nodes.len() as u32 - 1))
    }

    /// An operand's box in the object's space; `None` if it is unbounded.
    fn bounds_of(&self, operand: Operand) -> Option<Aabb> {
        match operand {
            Operand::Leaf(i) => {
                let leaf = &self.leaves[i as usize];
                let local = leaf.shape.bounds()?;
                Some(match &leaf.transform {
                    Some(t) => t.apply_aabb(&local),
                    None => local,
                })
            }
            Operand::Node(i) => self.nodes[i as usize].bounds,
        }
    }
}

/// The common part of two boxes (empty if they do not meet).
fn overlap(a: &Aabb, b: &Aabb) -> Aabb {
    let min = a.min.max(b.min);
    let max = a.max.min(b.max);
    if min.cmple(max).all() {
        Aabb::new(min, max)
    } else {
        Aabb::EMPTY
    }
}
