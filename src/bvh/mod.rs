//! A bounding volume hierarchy over anything with a box: built as a binary
//! tree with the binned surface-area heuristic (`build.rs`), collapsed into
//! 4-wide nodes in depth-first order (`wide.rs`), traversed nearest child first.
//!
//! The BVH knows items only by index and bounds. Its users keep their items in
//! the order [`Bvh::build`] returns, so a leaf is a contiguous range of items.
//!
//! Node boxes are stored in `f32`, rounded outward, and the slab test runs in
//! `f32` with every rounding turned towards entering: the ray's origin is
//! rounded one way for the near planes and the other for the far ones, and
//! the entry distance is shrunk by more than the arithmetic can err. A ray can
//! never miss a box that contains its hit; at worst it enters one it only
//! grazes. (In `f64` the test took twice the vector instructions and a node
//! three and a half cache lines instead of two.)

mod build;
mod frontier;
mod ray_box;
mod wide;

use crate::math::Aabb;
use build::{BuildItem, MAX_DEPTH, build_node};
pub use frontier::Frontier;
pub use ray_box::RayBoxTest;
use std::ops::Range;
use wide::{MAX, MIN, WIDTH, WideNode};

/// Traversal keeps pending children on a fixed stack. Each interior node on
/// the path to the current one may have left three of its four lanes there,
/// and a root-to-leaf path meets at most [`MAX_DEPTH`] interior wide nodes
/// (each stands for at least one binary level, and binary interior nodes lie
/// above depth `MAX_DEPTH`).
const STACK_SIZE: usize = (WIDTH - 1) * MAX_DEPTH;

/// Shorter stacks for the trees whose pending children fit in them: scenes of
/// a few objects, and all but the deepest trees. The stack is zeroed for
/// every ray, so a small tree should not pay for a deep stack.
const TINY_STACK_SIZE: usize = 16;
const SHORT_STACK_SIZE: usize = 40;

/// A reference to a child: an interior node's index, or with this bit set a
/// leaf lane, as `node << 2 | lane` (so at most 2^29 nodes, which takes more
/// than 2^29 items; `--max-shapes` allows 10^8 by default).
const LEAF_BIT: u32 = 1 << 31;

/// A bounding volume hierarchy.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    nodes: Vec<WideNode>,
    bounds: Aabb,
    /// The stack slots traversal may write: three per interior node on the
    /// longest path (the root and the wide levels below it).
    stack_need: usize,
    /// For each node, the reference of the lane that points to it
    /// (`parent << 2 | lane`), [`NO_PARENT`] for the root: the way up for
    /// [`Bvh::any_from`] (4 bytes a node).
    parents: Vec<u32>,
    /// For each item (in the stored order), the leaf reference holding it:
    /// where [`Bvh::any_from`] starts (4 bytes an item).
    item_leaves: Vec<u32>,
}

/// The parent of the root.
const NO_PARENT: u32 = u32::MAX;

/// A pending child and its entry distance in one word: the distance's `f32`
/// bits above, the reference below. Entry distances are never negative, and
/// for those the bit patterns order like the values, so the words order like
/// the distances.
#[inline(always)]
fn pack_pending(child: u32, t_enter: f32) -> u64 {
    (u64::from(t_enter.to_bits()) << 32) | u64::from(child)
}

#[inline(always)]
fn unpack_pending(word: u64) -> (u32, f32) {
    (word as u32, f32::from_bits((word >> 32) as u32))
}

impl Bvh {
    /// Builds a hierarchy over items with the given bounds (none gives an
    /// empty hierarchy that every ray misses). Returns it with the order in
    /// which the caller must store the items: position `i` holds original
    /// item `order[i]`. The result depends only on the input, never on thread
    /// timing.
    #[must_use]
    pub fn build(bounds: impl IntoIterator<Item = Aabb>) -> (Bvh, Vec<u32>) {
        let mut items: Vec<BuildItem> = bounds
            .into_iter()
            .enumerate()
            .map(|(i, b)| BuildItem {
                bounds: b,
                index: i as u32,
            })
            .collect();
        if items.is_empty() {
            return (Bvh::default(), Vec::new());
        }
        let root = build_node(&mut items, 0, 0);
        let bounds = *root.bounds();
        let nodes = wide::collapse(&root);
        debug_assert!(
            nodes.len() < 1 << 29,
            "leaf references need the node index in 29 bits"
        );
        // Freeing the build tree node by node takes a while for big trees,
        // and nothing waits for it: another thread does it.
        rayon::spawn(move || drop(root));
        let order: Vec<u32> = items.iter().map(|i| i.index).collect();
        let stack_need = (WIDTH - 1) * (wide::depth(&nodes) + 1);
        debug_assert!(stack_need <= STACK_SIZE);
        let (parents, item_leaves) = links(&nodes, order.len());
        let bvh = Bvh {
            nodes,
            bounds,
            stack_need,
            parents,
            item_leaves,
        };
        (bvh, order)
    }

    /// How many (4-wide) nodes the hierarchy has.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The bounds of everything, or the empty box.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The references to the four lanes of node `index`.
    #[inline(always)]
    fn child_refs(&self, index: u32) -> [u32; WIDTH] {
        let node = &self.nodes[index as usize];
        std::array::from_fn(|lane| {
            // All ones for a leaf lane, zero for an interior one: a select
            // by bit masks, which the compiler keeps free of branches.
            let leaf = 0u32.wrapping_sub(u32::from(node.count[lane] > 0));
            let leaf_ref = LEAF_BIT | (index << 2) | lane as u32;
            (leaf & leaf_ref) | (!leaf & node.child[lane])
        })
    }

    /// The items of a leaf reference.
    #[inline(always)]
    fn leaf_items(&self, leaf: u32) -> Range<usize> {
        let node = &self.nodes[((leaf & !LEAF_BIT) >> 2) as usize];
        let lane = (leaf & 3) as usize;
        let first = node.child[lane] as usize;
        first..first + node.count[lane] as usize
    }

    /// Visits the leaves the ray may meet within `(0, t_max)`, nearest first as
    /// far as the boxes tell. `leaf` tests the items of a range and returns the
    /// new `t_max` (the nearest hit so far, which prunes the rest).
    #[inline]
    pub fn closest(
        &self,
        ray: &RayBoxTest,
        t_max: f64,
        leaf: impl FnMut(Range<usize>, f64) -> f64,
    ) -> f64 {
        if self.nodes.is_empty() {
            t_max
        } else {
            with_fitting_stack!(self, closest_with_stack, ray, t_max, leaf)
        }
    }

    #[inline(always)]
    fn closest_with_stack<const N: usize>(
        &self,
        ray: &RayBoxTest,
        mut t_max: f64,
        mut leaf: impl FnMut(Range<usize>, f64) -> f64,
    ) -> f64 {
        // Pending children with their entry distance, packed into one word
        // each (a plain array of integers is zeroed with a few vector stores).
        let mut stack = [0u64; N];
        let mut depth = 0usize;
        let mut current = 0u32;
        let mut limit = ray.limit(t_max);
        loop {
            if current & LEAF_BIT != 0 {
                let nearer = leaf(self.leaf_items(current), t_max);
                if nearer != t_max {
                    t_max = nearer;
                    limit = ray.limit(t_max);
                }
            } else {
                let (near, mask) = ray.enter(&self.nodes[current as usize], limit);
                if mask != 0 {
                    // One guessed jump on the mask (so the processor can
                    // fetch ahead), then the lanes hit are put in order
                    // without branches, nearest last.
                    let refs = self.child_refs(current);
                    current = for_each_mask!(
                        mask,
                        push_nearest_last,
                        &refs,
                        &near,
                        &mut stack,
                        &mut depth
                    );
                    continue;
                }
            }
            // Pop the next pending child that may still hold something nearer.
            loop {
                if depth == 0 {
                    return t_max;
                }
                depth -= 1;
                let (next, t_enter) = unpack_pending(stack[depth]);
                if t_enter < limit {
                    current = next;
                    break;
                }
            }
        }
    }

    /// Visits the items (by stored index) of the leaves whose boxes meet
    /// `query`, touching included, until `visit` returns `false`: the
    /// neighbours of a box, for a bound on how many boxes overlap.
    pub fn overlapping(&self, query: &Aabb, mut visit: impl FnMut(usize) -> bool) {
        let mut pending = Vec::new();
        if !self.nodes.is_empty() {
            pending.push(0u32);
        }
        while let Some(index) = pending.pop() {
            let node = &self.nodes[index as usize];
            for lane in 0..WIDTH {
                let meets = !node.is_empty(lane)
                    && (0..3).all(|axis| {
                        f64::from(node.planes[MIN][axis][lane]) <= query.max[axis]
                            && query.min[axis] <= f64::from(node.planes[MAX][axis][lane])
                    });
                if !meets {
                    continue;
                }
                if node.count[lane] == 0 {
                    pending.push(node.child[lane]);
                    continue;
                }
                let first = node.child[lane] as usize;
                for item in first..first + node.count[lane] as usize {
                    if !visit(item) {
                        return;
                    }
                }
            }
        }
    }

    /// Visits every leaf the ray may meet within `(0, t_max)` until `leaf`
    /// returns `true` (stop): the any-hit traversal of shadow rays, which
    /// takes the children in any order.
    #[inline]
    pub fn any(
        &self,
        ray: &RayBoxTest,
        t_max: f64,
        leaf: impl FnMut(Range<usize>) -> bool,
    ) -> bool {
        if self.nodes.is_empty() {
            false
        } else {
            with_fitting_stack!(self, any_with_stack, ray, t_max, leaf)
        }
    }

    #[inline(always)]
    fn any_with_stack<const N: usize>(
        &self,
        ray: &RayBoxTest,
        t_max: f64,
        mut leaf: impl FnMut(Range<usize>) -> bool,
    ) -> bool {
        let mut stack = [0u32; N];
        self.any_below(ray, ray.limit(t_max), 0, &mut stack, 0, &mut leaf)
    }

    /// Like [`Bvh::any`], for a ray that leaves the surface of item `start`
    /// (a shadow ray): the search begins at the leaf holding it and climbs
    /// towards the root, at each node entering the lanes it did not come
    /// from. The start leaf and the other lanes of its ancestors make up the
    /// whole tree, so the answer is the same for any `start` (one out of
    /// range searches from the root). A ray leaving a surface enters about
    /// as many boxes either way, nearly all of them on the path between its
    /// leaf and the root; but going down, each step is a guess among the
    /// lanes, which the processor often gets wrong, while going up the next
    /// node is known before the test ends, and the guess that the test found
    /// nothing new is mostly right.
    #[inline]
    pub fn any_from(
        &self,
        ray: &RayBoxTest,
        t_max: f64,
        start: usize,
        mut leaf: impl FnMut(Range<usize>) -> bool,
    ) -> bool {
        let Some(&start_leaf) = self.item_leaves.get(start) else {
            return self.any(ray, t_max, leaf);
        };
        if leaf(self.leaf_items(start_leaf)) {
            return true;
        }
        with_fitting_stack!(self, any_up_with_stack, ray, t_max, start_leaf, &mut leaf)
    }

    #[inline(always)]
    fn any_up_with_stack<const N: usize>(
        &self,
        ray: &RayBoxTest,
        t_max: f64,
        start_leaf: u32,
        leaf: &mut impl FnMut(Range<usize>) -> bool,
    ) -> bool {
        let mut stack = [0u32; N];
        let limit = ray.limit(t_max);
        // The lane the climb came up by, as `node << 2 | lane`.
        let mut from = start_leaf & !LEAF_BIT;
        loop {
            let node = from >> 2;
            let (_, mask) = ray.enter(&self.nodes[node as usize], limit);
            let mask = mask & !(1 << (from & 3));
            if mask != 0 {
                let refs = self.child_refs(node);
                let mut depth = 0;
                let first = for_each_mask!(mask, push_lanes, &refs, &mut stack, &mut depth);
                if self.any_below(ray, limit, first, &mut stack, depth, leaf) {
                    return true;
                }
            }
            from = self.parents[node as usize];
            if from == NO_PARENT {
                return false;
            }
        }
    }

    /// The any-hit traversal from `current`, with `depth` pending children
    /// on `stack`, until they are all done.
    #[inline(always)]
    fn any_below<const N: usize>(
        &self,
        ray: &RayBoxTest,
        limit: f32,
        mut current: u32,
        stack: &mut [u32; N],
        mut depth: usize,
        leaf: &mut impl FnMut(Range<usize>) -> bool,
    ) -> bool {
        loop {
            if current & LEAF_BIT != 0 {
                if leaf(self.leaf_items(current)) {
                    return true;
                }
            } else {
                let (_, mask) = ray.enter(&self.nodes[current as usize], limit);
                if mask != 0 {
                    let refs = self.child_refs(current);
                    // Push every lane hit and pop the last. Branches, not
                    // arithmetic on the mask: the processor guesses them and
                    // fetches the next node before this one's test is done.
                    current = for_each_mask!(mask, push_lanes, &refs, stack, &mut depth);
                    continue;
                }
            }
            if depth == 0 {
                return false;
            }
            depth -= 1;
            current = stack[depth];
        }
    }
}

/// The links a climb follows: each node's parent lane reference (the root's
/// is [`NO_PARENT`]) and each item's leaf reference, for `items` items.
fn links(nodes: &[WideNode], items: usize) -> (Vec<u32>, Vec<u32>) {
    let mut parents = vec![NO_PARENT; nodes.len()];
    let mut item_leaves = vec![0u32; items];
    for (index, node) in nodes.iter().enumerate() {
        for lane in 0..WIDTH {
            let reference = (index as u32) << 2 | lane as u32;
            if node.count[lane] > 0 {
                let first = node.child[lane] as usize;
                for item in &mut item_leaves[first..first + node.count[lane] as usize] {
                    *item = LEAF_BIT | reference;
                }
            } else if !node.is_empty(lane) {
                parents[node.child[lane] as usize] = reference;
            }
        }
    }
    (parents, item_leaves)
}

/// Calls `$bvh.$traverse::<N>(args)` with the shortest stack size `N` that
/// holds the tree's pending children (see [`SHORT_STACK_SIZE`]).
macro_rules! with_fitting_stack {
    ($bvh:expr, $traverse:ident, $($arg:expr),*) => {
        if $bvh.stack_need <= TINY_STACK_SIZE {
            $bvh.$traverse::<TINY_STACK_SIZE>($($arg),*)
        } else if $bvh.stack_need <= SHORT_STACK_SIZE {
            $bvh.$traverse::<SHORT_STACK_SIZE>($($arg),*)
        } else {
            $bvh.$traverse::<STACK_SIZE>($($arg),*)
        }
    };
}
use with_fitting_stack;

/// Calls `$visit::<MASK, N>(args)` for the (non-zero) lane mask `$mask`:
/// one jump on the mask per node, and code for its lanes compiled for that
/// mask alone, with no further branches on which lanes were hit. The
/// processor predicts the jump and can fetch the next node before the
/// current node's test is done, which a next-node index computed from the
/// mask would prevent; and one guess per node costs fewer mispredictions
/// than a branch per lane.
macro_rules! for_each_mask {
    ($mask:expr, $visit:ident, $($arg:expr),*) => {
        match $mask {
            1 => $visit::<1, N>($($arg),*),
            2 => $visit::<2, N>($($arg),*),
            3 => $visit::<3, N>($($arg),*),
            4 => $visit::<4, N>($($arg),*),
            5 => $visit::<5, N>($($arg),*),
            6 => $visit::<6, N>($($arg),*),
            7 => $visit::<7, N>($($arg),*),
            8 => $visit::<8, N>($($arg),*),
            9 => $visit::<9, N>($($arg),*),
            10 => $visit::<10, N>($($arg),*),
            11 => $visit::<11, N>($($arg),*),
            12 => $visit::<12, N>($($arg),*),
            13 => $visit::<13, N>($($arg),*),
            14 => $visit::<14, N>($($arg),*),
            _ => $visit::<15, N>($($arg),*),
        }
    };
}
use for_each_mask;

/// Pushes the lanes of `MASK` but the first and returns that one (any-hit
/// traversal takes children in any order).
#[inline(always)]
fn push_lanes<const MASK: u32, const N: usize>(
    refs: &[u32; WIDTH],
    stack: &mut [u32; N],
    depth: &mut usize,
) -> u32 {
    let first = MASK.trailing_zeros() as usize;
    for (lane, &child) in refs.iter().enumerate().skip(first + 1) {
        if MASK & (1 << lane) != 0 {
            stack[*depth] = child;
            *depth += 1;
        }
    }
    refs[first]
}

/// Sorts the lanes of `MASK` by entry distance, pushes all but the nearest
/// (farthest first, so the nearer pop first) and returns the nearest.
#[inline(always)]
fn push_nearest_last<const MASK: u32, const N: usize>(
    refs: &[u32; WIDTH],
    near: &[f32; WIDTH],
    stack: &mut [u64; N],
    depth: &mut usize,
) -> u32 {
    // The hit lanes in lane order, then sorted farthest first by a sorting
    // network for their count (known at compile time): min and max, no
    // branches on which child is nearer.
    let mut hits = [0u64; WIDTH];
    let mut n = 0;
    for lane in 0..WIDTH {
        if MASK & (1 << lane) != 0 {
            hits[n] = pack_pending(refs[lane], near[lane]);
            n += 1;
        }
    }
    let mut order = |i: usize, j: usize| {
        let (a, b) = (hits[i], hits[j]);
        hits[i] = a.max(b);
        hits[j] = a.min(b);
    };
    match n {
        2 => order(0, 1),
        3 => {
            order(0, 1);
            order(1, 2);
            order(0, 1);
        }
        4 => {
            order(0, 1);
            order(2, 3);
            order(0, 2);
            order(1, 3);
            order(1, 2);
        }
        _ => {}
    }
    for &word in &hits[..n - 1] {
        stack[*depth] = word;
        *depth += 1;
    }
    hits[n - 1] as u32
}

#[cfg(test)]
mod tests;
