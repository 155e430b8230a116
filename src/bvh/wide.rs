//! The 4-wide node layout the traversal reads, and the collapse of the binary
//! build tree into it.
//!
//! A wide node holds the boxes of up to four children side by side, axis by
//! axis (`planes[side][axis][lane]`), so one ray is tested against all four
//! with the same few vector instructions. Compared with the binary tree this
//! halves the nodes a ray visits and their pointer chasing.
//!
//! The boxes are stored in `f32`, rounded outward from the geometry's `f64`:
//! four lanes fill one 128-bit register instead of two, and a node is two
//! cache lines instead of three and a half. The ray test (`RayBoxTest` in the
//! parent module) rounds the other way, so a box never comes out smaller than
//! the true one.

use super::build::BuildNode;
use crate::math::Aabb;

/// Children per node.
pub(super) const WIDTH: usize = 4;
/// The sides of a box, as indices into [`WideNode::planes`].
pub(super) const MIN: usize = 0;
pub(super) const MAX: usize = 1;

/// One node: up to four children. A lane is a leaf (`count > 0` items from
/// `child`), an interior child (`count == 0`, node index `child`), or empty
/// (an inverted box that no ray enters).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub(super) struct WideNode {
    /// `planes[MIN][axis][lane]` and `planes[MAX][axis][lane]`: indexed by
    /// side, so the traversal picks a ray's near and far side by index.
    pub(super) planes: [[[f32; WIDTH]; 3]; 2],
    pub(super) child: [u32; WIDTH],
    pub(super) count: [u32; WIDTH],
}

impl WideNode {
    /// A node with every lane empty: `min` above `max` on every axis, so the
    /// slab test's entry distance exceeds its exit for any ray. The planes are
    /// finite (not ±∞), so that no origin makes their distance `∞ − ∞`, NaN,
    /// which the slab test would pass over.
    const EMPTY: WideNode = WideNode {
        planes: [[[f32::MAX; WIDTH]; 3], [[-f32::MAX; WIDTH]; 3]],
        child: [0; WIDTH],
        count: [0; WIDTH],
    };

    fn set_box(&mut self, lane: usize, b: &Aabb) {
        for axis in 0..3 {
            self.planes[MIN][axis][lane] = round_down(b.min[axis]);
            self.planes[MAX][axis][lane] = round_up(b.max[axis]);
        }
    }

    pub(super) fn is_empty(&self, lane: usize) -> bool {
        self.planes[MIN][0][lane] > self.planes[MAX][0][lane]
    }
}

/// The largest `f32` not above `x` (−∞ below the `f32` range).
fn round_down(x: f64) -> f32 {
    let nearest = x as f32;
    if f64::from(nearest) > x {
        nearest.next_down()
    } else {
        nearest
    }
}

/// The smallest `f32` not below `x` (+∞ above the `f32` range).
fn round_up(x: f64) -> f32 {
    let nearest = x as f32;
    if f64::from(nearest) < x {
        nearest.next_up()
    } else {
        nearest
    }
}

/// How many levels of wide nodes lie below the root on the longest path.
pub(super) fn depth(nodes: &[WideNode]) -> usize {
    fn below(nodes: &[WideNode], index: usize) -> usize {
        let node = &nodes[index];
        (0..WIDTH)
            .filter(|&lane| node.count[lane] == 0 && !node.is_empty(lane))
            .map(|lane| 1 + below(nodes, node.child[lane] as usize))
            .max()
            .unwrap_or(0)
    }
    if nodes.is_empty() { 0 } else { below(nodes, 0) }
}

/// Collapses the binary tree under `root` into wide nodes, depth first (a
/// node's first interior child follows it in memory). The root becomes node 0.
pub(super) fn collapse(root: &BuildNode) -> Vec<WideNode> {
    // Room for as many wide nodes as there are binary interior nodes (an
    // upper bound, about three times too many): growing the vector instead
    // would copy it, holding the copy and the original at once. Pages never
    // written are never taken from the system.
    let mut nodes = Vec::with_capacity(interior_count(root).max(1));
    match root {
        // A lone leaf still needs a node to hang from.
        BuildNode::Leaf { .. } => {
            let mut node = WideNode::EMPTY;
            set_lane(&mut node, 0, root, &mut nodes);
            nodes.push(node);
        }
        BuildNode::Interior { .. } => {
            push_node(root, &mut nodes);
        }
    }
    nodes
}

fn interior_count(node: &BuildNode) -> usize {
    match node {
        BuildNode::Leaf { .. } => 0,
        BuildNode::Interior { children, .. } => {
            1 + interior_count(&children[0]) + interior_count(&children[1])
        }
    }
}

/// Adds the wide node standing for binary interior node `binary` (and, after
/// it, its subtrees) and returns its index.
fn push_node(binary: &BuildNode, nodes: &mut Vec<WideNode>) -> u32 {
    let BuildNode::Interior { children, .. } = binary else {
        unreachable!("only interior nodes become wide nodes");
    };
    // Start from the two children and keep opening the interior one with the
    // largest surface area (the one rays are likeliest to enter) until four
    // lanes are filled or only leaves are left.
    let mut lanes: Vec<&BuildNode> = vec![&children[0], &children[1]];
    while lanes.len() < WIDTH {
        let widest = lanes
            .iter()
            .enumerate()
            .filter(|(_, n)| matches!(n, BuildNode::Interior { .. }))
            .max_by(|(_, a), (_, b)| {
                a.bounds()
                    .surface_area()
                    .total_cmp(&b.bounds().surface_area())
            })
            .map(|(i, _)| i);
        let Some(i) = widest else { break };
        let BuildNode::Interior { children, .. } = lanes[i] else {
            unreachable!("filtered to interior nodes");
        };
        lanes[i] = &children[0];
        lanes.insert(i + 1, &children[1]);
    }
    let at = nodes.len();
    nodes.push(WideNode::EMPTY);
    for (lane, child) in lanes.into_iter().enumerate() {
        let mut node = nodes[at];
        set_lane(&mut node, lane, child, nodes);
        nodes[at] = node;
    }
    at as u32
}

fn set_lane(node: &mut WideNode, lane: usize, child: &BuildNode, nodes: &mut Vec<WideNode>) {
    node.set_box(lane, child.bounds());
    match child {
        BuildNode::Leaf { first, count, .. } => {
            node.child[lane] = *first as u32;
            node.count[lane] = *count as u32;
        }
        BuildNode::Interior { .. } => {
            node.child[lane] = push_node(child, nodes);
            node.count[lane] = 0;
        }
    }
}
