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
mod wide;

use crate::math::{Aabb, Ray};
use build::{BuildItem, MAX_DEPTH, build_node};
use glam::Vec4;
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
/// every ray, which for small scenes costs as much as the traversal itself.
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

/// A ray prepared for box tests in `f32`.
///
/// Per axis it holds the reciprocal direction, the side of a box the ray
/// enters by (the max side when it travels towards negative coordinates), so
/// the near and far planes of every slab are picked by index, without
/// comparing, and the origin rounded for each: the near plane's distance may
/// come out smaller than the truth, never larger, and the far plane's larger,
/// never smaller.
///
/// A direction of unusual length (its largest component outside 10^-8 to
/// 10^8, as in an object scaled by 10^-9) is first divided by
/// a power of two, `scale`, that brings its largest component to between 1
/// and 2, so that the reciprocals and distances stay well inside the `f32`
/// range; a distance `t` along the [`Ray`] is then `t * scale` here.
#[derive(Clone, Copy, Debug)]
pub struct RayBoxTest {
    origin_for_near: [f32; 3],
    origin_for_far: [f32; 3],
    inv_dir: [f32; 3],
    near_side: [usize; 3],
    /// Turns a distance along the ray into this test's units (1 for most
    /// rays).
    scale: f64,
}

/// The largest reciprocal direction component. Components of 0, or below
/// 10^-30 in size (and so below 10^-22 of the largest), are taken to be
/// 10^-30 with their sign: along that axis the ray moves less than 10^-22 of
/// its distance, far less than the outward rounding of the boxes allows for.
const HUGE_INVERSE: f32 = 1.0e30;

/// Directions whose largest component is of this size are tested as they
/// are, others scaled first.
const ORDINARY_LENGTHS: std::ops::RangeInclusive<f32> = 1.0e-8..=1.0e8;

/// The largest origin coordinate the box test takes as it is. Beyond it the
/// origin is clamped (a scene that far out has lost its boxes to rounding
/// anyway), so that the distances to the empty lanes' planes, at the ends of
/// the `f32` range, stay finite and on the side that keeps them empty.
const MAX_COORDINATE: f32 = 1.0e38;

/// Shrinks a computed entry distance below the true one. The distance to a
/// plane passes through four roundings (the direction's to `f32`, its
/// reciprocal, the difference and the product; the origin's and the plane's
/// are directed), each by at most 2^-24 of the value. Taking away 16 such
/// units, after the product's own rounding, leaves it below the truth, and
/// below the computed exit of any box the exact ray enters (which the same
/// roundings can have lowered by at most 4 units).
const NEAR_SHRINK: f32 = 1.0 - 16.0 * f32::EPSILON * 0.5;

impl RayBoxTest {
    /// Prepares `ray`. A NaN in it becomes a number (the clamps below pass
    /// over it), so that even the traversal of a broken ray enters no empty
    /// lane and ends.
    #[must_use]
    #[inline]
    pub fn new(ray: &Ray) -> Self {
        let d = ray.direction;
        // glam's `Vec4` (one 128-bit register; the last lane unused), so that
        // each step is one vector instruction for all three axes.
        let d32 = d.as_vec3();
        let mut inv = Vec4::ONE / d32.extend(1.0);
        let mut scale = 1.0;
        // The test reads the direction, not the reciprocals, so that it need
        // not wait for the division (which made scenes of many small
        // hierarchies, whose rays are prepared often, 10% slower).
        if !ORDINARY_LENGTHS.contains(&d32.abs().max_element()) {
            // The power of two at or below the largest component (its
            // exponent bits alone); 1 for a direction of zeros or subnormals.
            let largest = d.abs().max_element();
            if largest.is_normal() {
                scale = f64::from_bits(largest.to_bits() & 0x7ff0_0000_0000_0000);
            }
            inv = Vec4::ONE / (d / scale).as_vec3().extend(1.0);
        }
        let inv = inv.clamp(Vec4::splat(-HUGE_INVERSE), Vec4::splat(HUGE_INVERSE));
        // Moving the origin forward (in the direction of travel) makes the
        // distance to any plane smaller, backward larger. The `f64` origin is
        // within half a unit in the last place of its rounding to `f32`; the
        // step is one to two units (and the smallest normal number near 0).
        let o = ray
            .origin
            .as_vec3()
            .extend(0.0)
            .clamp(Vec4::splat(-MAX_COORDINATE), Vec4::splat(MAX_COORDINATE));
        let step = o.abs() * f32::EPSILON + f32::MIN_POSITIVE;
        let (up, down) = (o + step, o - step);
        // Chosen by masks: a branch on the direction's sign would be guessed
        // wrong for half the rays.
        let backward = inv.cmplt(Vec4::ZERO);
        let origin_for_near = Vec4::select(backward, down, up).truncate().to_array();
        let origin_for_far = Vec4::select(backward, up, down).truncate().to_array();
        let inv_dir = inv.truncate().to_array();
        let sides = backward.bitmask() as usize;
        let near_side = [sides & 1, (sides >> 1) & 1, (sides >> 2) & 1];
        Self {
            origin_for_near,
            origin_for_far,
            inv_dir,
            near_side,
            scale,
        }
    }

    /// `t_max` (a distance along the ray) in this test's units, rounded up.
    #[inline(always)]
    fn limit(&self, t_max: f64) -> f32 {
        // One to two units above, as the origin's step: the exact rounding
        // of the build (`wide::round_up`, with its branches) made the
        // sphereflake, which prepares a ray per instance level, 2 to 5%
        // slower here.
        let limit = (t_max * self.scale) as f32;
        limit + (limit * f32::EPSILON + f32::MIN_POSITIVE)
    }

    /// The entry distances into the four lanes' boxes (in this test's units,
    /// never above the true ones), and a bit mask of the lanes the ray may
    /// meet within `(0, limit)`. Written lane by lane over plain arrays,
    /// which the compiler turns into vector instructions.
    #[inline(always)]
    fn enter(&self, node: &WideNode, limit: f32) -> ([f32; WIDTH], u32) {
        // Starting the exit distance at the limit makes the slab test also
        // the test against it.
        let mut near = [0.0f32; WIDTH];
        let mut far = [limit; WIDTH];
        for axis in 0..3 {
            let near_side = self.near_side[axis];
            let near_planes = &node.planes[near_side][axis];
            let far_planes = &node.planes[near_side ^ 1][axis];
            let o_near = self.origin_for_near[axis];
            let o_far = self.origin_for_far[axis];
            let inv = self.inv_dir[axis];
            for lane in 0..WIDTH {
                let tn = (near_planes[lane] - o_near) * inv;
                let tf = (far_planes[lane] - o_far) * inv;
                // Plain comparisons compile to single min/max instructions;
                // a NaN (none arises from finite origins and reciprocals)
                // would leave the lane's distance as it was.
                near[lane] = if tn > near[lane] { tn } else { near[lane] };
                far[lane] = if tf < far[lane] { tf } else { far[lane] };
            }
        }
        let mut mask = 0;
        for lane in 0..WIDTH {
            near[lane] *= NEAR_SHRINK;
            let hit = near[lane] <= far[lane];
            mask |= u32::from(hit) << lane;
        }
        (near, mask)
    }
}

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
/// than a branch per lane (9% faster any-hit traversal on the 1M-triangle
/// terrain than four branches).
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
mod tests {
    #[test]
    fn overlapping_boxes_are_found_as_by_brute_force() {
        let boxes: Vec<Aabb> = (0..500)
            .map(|i| {
                let f = f64::from(i);
                let min = DVec3::new((f * 7.3) % 40.0, (f * 3.1) % 9.0, (f * 1.7) % 25.0);
                Aabb::new(min, min + DVec3::splat(0.5 + (f % 5.0)))
            })
            .collect();
        let (bvh, order) = Bvh::build(boxes.iter().copied());
        for query in boxes.iter().step_by(7) {
            let meets = |b: &Aabb| query.min.cmple(b.max).all() && b.min.cmple(query.max).all();
            let mut found: Vec<u32> = Vec::new();
            bvh.overlapping(query, |item| {
                found.push(order[item]);
                true
            });
            found.retain(|&i| meets(&boxes[i as usize]));
            found.sort_unstable();
            let expected: Vec<u32> = (0..boxes.len() as u32)
                .filter(|&i| meets(&boxes[i as usize]))
                .collect();
            assert_eq!(found, expected);
        }
    }

    use super::*;
    use crate::math::DVec3;

    fn unit_boxes(centres: &[DVec3]) -> Vec<Aabb> {
        centres
            .iter()
            .map(|c| Aabb::new(*c - DVec3::splat(0.4), *c + DVec3::splat(0.4)))
            .collect()
    }

    /// The distance to the nearest box along the ray, found through the BVH and
    /// by brute force (distances, not boxes: overlapping boxes can tie).
    fn nearest_both_ways(boxes: &[Aabb], ray: &Ray) -> (Option<f64>, Option<f64>) {
        let (bvh, order) = Bvh::build(boxes.iter().copied());
        let stored: Vec<Aabb> = order.iter().map(|&i| boxes[i as usize]).collect();
        let hit = |b: &Aabb| crate::geometry::Cuboid::new(b.min, b.max);
        use crate::geometry::Shape;
        let mut best: Option<(f64, usize)> = None;
        bvh.closest(&RayBoxTest::new(ray), f64::INFINITY, |range, t_max| {
            let mut t_max = t_max;
            for i in range {
                if let Some(h) = hit(&stored[i]).intersect(ray, t_max) {
                    t_max = h.t;
                    best = Some((h.t, order[i] as usize));
                }
            }
            t_max
        });
        let brute = boxes
            .iter()
            .enumerate()
            .filter_map(|(i, b)| hit(b).intersect(ray, f64::INFINITY).map(|h| (h.t, i)))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        (best.map(|b| b.0), brute.map(|b| b.0))
    }

    #[test]
    fn finds_the_same_nearest_box_as_brute_force() {
        let mut centres = Vec::new();
        for x in 0..12 {
            for y in 0..7 {
                for z in 0..9 {
                    let jitter = crate::sampling::mix((x * 100 + y * 10 + z) as u64) as f64
                        / u64::MAX as f64;
                    centres.push(DVec3::new(
                        x as f64 * 1.3,
                        y as f64 * 1.1 + jitter,
                        z as f64 * 1.7,
                    ));
                }
            }
        }
        let boxes = unit_boxes(&centres);
        for i in 0..200 {
            let h = crate::sampling::mix(i);
            let dir = DVec3::new(
                (h & 0xff) as f64 / 255.0 + 0.1,
                ((h >> 8) & 0xff) as f64 / 255.0 - 0.5,
                ((h >> 16) & 0xff) as f64 / 255.0 + 0.05,
            );
            let ray = Ray::new(DVec3::new(-3.0, 3.0, -3.0), dir);
            let (bvh, brute) = nearest_both_ways(&boxes, &ray);
            assert_eq!(bvh, brute, "ray {i}");
        }
    }

    #[test]
    fn coincident_items_still_build_a_shallow_tree() {
        let boxes = vec![Aabb::new(DVec3::ZERO, DVec3::ONE); 1000];
        let (bvh, order) = Bvh::build(boxes.iter().copied());
        assert_eq!(order.len(), 1000);
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..1000).collect::<Vec<u32>>());
        assert!(bvh.node_count() < 1000);
    }

    #[test]
    fn build_is_deterministic() {
        let centres: Vec<DVec3> = (0..20_000)
            .map(|i| {
                let h = crate::sampling::mix(i);
                DVec3::new(
                    (h & 0xffff) as f64,
                    ((h >> 16) & 0xffff) as f64,
                    ((h >> 32) & 0xffff) as f64,
                )
            })
            .collect();
        let boxes = unit_boxes(&centres);
        assert_eq!(Bvh::build(boxes.clone()), Bvh::build(boxes));
    }

    #[test]
    fn pending_words_keep_their_distance_and_order_like_it() {
        let distances = [0.0, 1e-30, 0.1, 123.456, 3.0e7 + 0.3, f32::INFINITY];
        for x in distances {
            assert_eq!(unpack_pending(pack_pending(7, x)), (7, x));
        }
        // Words order like their distances (the reference breaks ties).
        for pair in distances.windows(2) {
            assert!(pack_pending(u32::MAX, pair[0]) < pack_pending(0, pair[1]));
        }
    }

    /// Whether any box lies across the ray within `(0, t_max)`, through the
    /// BVH (from the leaf of stored item `start`, if given) and by brute
    /// force.
    fn any_both_ways(
        bvh: &Bvh,
        boxes: &[Aabb],
        order: &[u32],
        ray: &Ray,
        t_max: f64,
        start: Option<usize>,
    ) -> (bool, bool) {
        use crate::geometry::Shape;
        let hits = |b: &Aabb| {
            crate::geometry::Cuboid::new(b.min, b.max)
                .intersect(ray, t_max)
                .is_some()
        };
        let leaf = |range: Range<usize>| range.into_iter().any(|i| hits(&boxes[order[i] as usize]));
        let prepared = RayBoxTest::new(ray);
        let through_bvh = match start {
            Some(item) => bvh.any_from(&prepared, t_max, item, leaf),
            None => bvh.any(&prepared, t_max, leaf),
        };
        (through_bvh, boxes.iter().any(hits))
    }

    /// The distance to the nearest box, through a built BVH and by brute force.
    fn nearest_in(
        bvh: &Bvh,
        boxes: &[Aabb],
        order: &[u32],
        ray: &Ray,
    ) -> (Option<f64>, Option<f64>) {
        use crate::geometry::Shape;
        let hit =
            |b: &Aabb| crate::geometry::Cuboid::new(b.min, b.max).intersect(ray, f64::INFINITY);
        let mut best = None;
        bvh.closest(&RayBoxTest::new(ray), f64::INFINITY, |range, mut t_max| {
            for i in range {
                if let Some(h) = hit(&boxes[order[i] as usize]).filter(|h| h.t < t_max) {
                    t_max = h.t;
                    best = Some(h.t);
                }
            }
            t_max
        });
        let brute = boxes
            .iter()
            .filter_map(|b| hit(b).map(|h| h.t))
            .min_by(f64::total_cmp);
        (best, brute)
    }

    #[test]
    fn traversal_agrees_with_brute_force_on_shallow_and_deep_trees() {
        // Boxes spread evenly (60 make a tree of two wide levels, 60 000 a
        // typical deep one) and boxes crowding towards a point at ever
        // smaller distances, which make a lopsided tree that needs the
        // longest traversal stack.
        let even = |count: u64| -> Vec<DVec3> {
            (0..count)
                .map(|i| {
                    let h = crate::sampling::mix(i);
                    let unit = |shift: u32| ((h >> shift) & 0xffff) as f64 / 65535.0;
                    DVec3::new(unit(0), unit(16), unit(32)) * 40.0
                })
                .collect()
        };
        let crowding: Vec<DVec3> = (0..300)
            .map(|k| DVec3::new(40.0 * 0.9f64.powi(k), 20.0, 20.0))
            .collect();
        for (centres, needs_full_stack) in
            [(even(60), false), (even(60_000), false), (crowding, true)]
        {
            let count = centres.len() as u64;
            let boxes: Vec<Aabb> = centres
                .iter()
                .enumerate()
                .map(|(k, c)| {
                    let half = if needs_full_stack {
                        0.4 * 0.9f64.powi(k as i32)
                    } else {
                        0.05
                    };
                    Aabb::new(*c - DVec3::splat(half), *c + DVec3::splat(half))
                })
                .collect();
            let (bvh, order) = Bvh::build(boxes.iter().copied());
            let mut stored_at = vec![0; order.len()];
            for (stored, &original) in order.iter().enumerate() {
                stored_at[original as usize] = stored;
            }
            assert_eq!(
                bvh.stack_need > SHORT_STACK_SIZE,
                needs_full_stack,
                "{count} boxes: {}",
                bvh.stack_need
            );
            let mut agreed_hits = 0;
            for i in 0..300u64 {
                // Aimed at a box's centre: the box is entered before t = 1.
                let target_index = (crate::sampling::mix(1000 + i) % count) as usize;
                let target = centres[target_index];
                // From the point the boxes crowd towards, so that small coordinates
                // stay exact.
                let origin = DVec3::new(0.0, 20.0, -1.0);
                let ray = Ray::new(origin, target - origin);
                // Shadow rays start from the item they leave, but any start
                // (another item, or none there is) must give the same answer.
                let starts = [
                    None,
                    Some(stored_at[target_index]),
                    Some((crate::sampling::mix(2000 + i) % count) as usize),
                    Some(usize::MAX),
                ];
                for t_max in [0.5, 1.0, f64::INFINITY] {
                    for start in starts {
                        let (bvh_says, brute) =
                            any_both_ways(&bvh, &boxes, &order, &ray, t_max, start);
                        assert_eq!(
                            bvh_says, brute,
                            "{count} boxes, ray {i}, t_max {t_max}, from {start:?}"
                        );
                        agreed_hits += usize::from(brute);
                    }
                }
                let (through_bvh, brute) = nearest_in(&bvh, &boxes, &order, &ray);
                assert_eq!(through_bvh, brute, "{count} boxes, ray {i}: nearest");
            }
            assert!(agreed_hits > 0, "the rays must meet some boxes");
        }
    }

    /// A ray along a row of boxes meets all of them, so a traversal told to
    /// go on visits every leaf and fills its stack as far as the tree allows.
    #[test]
    fn visits_every_leaf_of_rows_of_every_size() {
        let mut needs = Vec::new();
        for count in [
            1usize, 2, 3, 4, 5, 8, 16, 17, 63, 64, 65, 255, 256, 257, 1000, 1023, 1024, 1025, 4096,
            4097, 20_000,
        ] {
            let centres: Vec<DVec3> = (0..count).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
            // Boxes that touch, and a crowding row whose tree is lopsided.
            for boxes in [
                unit_boxes(&centres),
                (0..count.min(300))
                    .map(|k| {
                        let x = 0.9f64.powi(k as i32);
                        Aabb::new(DVec3::new(x * 0.95, -1.0, -1.0), DVec3::new(x, 1.0, 1.0))
                    })
                    .collect(),
            ] {
                let (bvh, _) = Bvh::build(boxes.iter().copied());
                needs.push(bvh.stack_need);
                let ray = RayBoxTest::new(&Ray::new(DVec3::new(-2.0, 0.0, 0.0), DVec3::X));
                let mut seen = vec![false; boxes.len()];
                assert!(!bvh.any(&ray, f64::INFINITY, |range| {
                    range.for_each(|i| seen[i] = true);
                    false
                }));
                assert!(seen.iter().all(|&s| s), "any-hit, {} boxes", boxes.len());
                // From any item's leaf, the climb still visits every leaf,
                // and each once (the lane it climbs from is not entered again).
                for start in [0, boxes.len() / 2, boxes.len() - 1] {
                    let mut visits = vec![0; boxes.len()];
                    assert!(!bvh.any_from(&ray, f64::INFINITY, start, |range| {
                        range.for_each(|i| visits[i] += 1);
                        false
                    }));
                    assert!(
                        visits.iter().all(|&v| v == 1),
                        "any-hit from item {start}, {} boxes: {visits:?}",
                        boxes.len()
                    );
                }
                let mut seen = vec![false; boxes.len()];
                bvh.closest(&ray, f64::INFINITY, |range, t_max| {
                    range.for_each(|i| seen[i] = true);
                    t_max
                });
                assert!(
                    seen.iter().all(|&s| s),
                    "closest hit, {} boxes",
                    boxes.len()
                );
            }
        }
        // Every stack size was used.
        assert!(needs.iter().any(|&n| n <= TINY_STACK_SIZE));
        assert!(
            needs
                .iter()
                .any(|&n| n > TINY_STACK_SIZE && n <= SHORT_STACK_SIZE)
        );
        assert!(needs.iter().any(|&n| n > SHORT_STACK_SIZE), "{needs:?}");
    }

    #[test]
    fn any_hit_stops_when_told() {
        let boxes = unit_boxes(&[
            DVec3::ZERO,
            DVec3::new(0.0, 0.0, 2.0),
            DVec3::new(0.0, 0.0, 4.0),
        ]);
        let (bvh, _) = Bvh::build(boxes.iter().copied());
        let ray = RayBoxTest::new(&Ray::new(DVec3::new(0.0, 0.0, -5.0), DVec3::Z));
        let mut visited = 0;
        assert!(bvh.any(&ray, f64::INFINITY, |r| {
            visited += r.len();
            true
        }));
        assert!(visited >= 1);
        assert!(!bvh.any(&ray, 1.0, |_| true), "nothing within t < 1");
    }

    /// Boxes far from the origin of coordinates, where `f32` has few digits
    /// left, and rays aimed at their corners and along their faces: the
    /// `f32` test must enter every box the exact ray meets.
    #[test]
    fn f32_boxes_are_never_missed_far_from_the_origin() {
        for offset in [0.0, 1.0e3, 1.0e5, 3.3e6, 1.0e8] {
            let base = DVec3::new(offset, -offset * 0.5, offset * 0.25);
            let centres: Vec<DVec3> = (0..64)
                .map(|i| base + DVec3::new((i % 4) as f64, ((i / 4) % 4) as f64, (i / 16) as f64))
                .collect();
            // Small boxes, and boxes a fraction of an `f32` step across.
            for half in [0.3, 1.0e-9] {
                let boxes: Vec<Aabb> = centres
                    .iter()
                    .map(|c| Aabb::new(*c - DVec3::splat(half), *c + DVec3::splat(half)))
                    .collect();
                let (bvh, order) = Bvh::build(boxes.iter().copied());
                let mut hits = 0;
                for (i, target) in centres.iter().enumerate() {
                    let h = crate::sampling::mix(i as u64);
                    // A corner of the box, and a point on its face.
                    let corner = *target + DVec3::splat(half);
                    let face = *target + DVec3::new(half, 0.0, 0.0);
                    let from = base
                        + DVec3::new(
                            -3.0 - (h & 0xff) as f64 / 64.0,
                            ((h >> 8) & 0xff) as f64 / 64.0,
                            -5.0,
                        );
                    for aim in [corner, face, *target] {
                        let ray = Ray::new(from, aim - from);
                        // Also climbing from another box's leaf, whose
                        // ancestors' boxes the ray must be tested against.
                        for (t_max, start) in [
                            (f64::INFINITY, None),
                            (1.0, None),
                            (1.0, Some(i * 7 % centres.len())),
                        ] {
                            let (through, brute) =
                                any_both_ways(&bvh, &boxes, &order, &ray, t_max, start);
                            assert_eq!(
                                through, brute,
                                "offset {offset}, half {half}, box {i}, from {start:?}"
                            );
                            hits += usize::from(brute);
                        }
                        let (nearest, brute) = nearest_in(&bvh, &boxes, &order, &ray);
                        assert_eq!(nearest, brute, "offset {offset}, half {half}, box {i}");
                    }
                }
                assert!(hits > 0);
            }
        }
    }

    /// Directions scaled far beyond ordinary lengths (objects scaled by
    /// 10^-30, say) find the same boxes at the same parameters, and rays
    /// lying in a box's face plane, with zero direction components, still
    /// enter it.
    #[test]
    fn f32_test_keeps_extreme_directions_and_axis_rays() {
        let boxes = unit_boxes(&[
            DVec3::ZERO,
            DVec3::new(3.0, 0.0, 0.0),
            DVec3::new(0.0, 3.0, 0.0),
            DVec3::new(6.0, 6.0, 6.0),
            DVec3::new(-4.0, 2.0, 1.0),
        ]);
        let (bvh, order) = Bvh::build(boxes.iter().copied());
        let from = DVec3::new(-5.0, -4.0, -3.0);
        for target in [DVec3::ZERO, DVec3::new(3.0, 0.2, 0.1), DVec3::splat(6.0)] {
            for length in [1.0, 1.0e-9, 1.0e9, 1.0e-30, 1.0e30, 1.0e-300, 1.0e300] {
                let ray = Ray::new(from, (target - from) * length);
                let (nearest, brute) = nearest_in(&bvh, &boxes, &order, &ray);
                assert!(brute.is_some());
                assert_eq!(nearest, brute, "target {target}, length {length}");
                // The target's centre lies at `t = 1 / length`.
                let t_max = 1.0 / length;
                let (through, brute) = any_both_ways(&bvh, &boxes, &order, &ray, t_max, None);
                assert_eq!((through, brute), (true, true), "length {length}");
            }
        }
        // Along the plane y = 0.4 (the first box's top face) and through
        // its corner line, with zeros in the direction.
        for (origin, direction) in [
            (DVec3::new(-5.0, 0.4, 0.0), DVec3::X),
            (DVec3::new(-5.0, 0.4, 0.4), DVec3::X),
            (DVec3::new(0.4, 0.4, -5.0), DVec3::Z),
            (DVec3::new(0.4, 0.4, 9.0), -DVec3::Z),
        ] {
            let ray = Ray::new(origin, direction);
            let (through, brute) = any_both_ways(&bvh, &boxes, &order, &ray, f64::INFINITY, None);
            assert_eq!((through, brute), (true, true), "{origin} along {direction}");
            let (nearest, brute) = nearest_in(&bvh, &boxes, &order, &ray);
            assert_eq!(nearest, brute, "{origin} along {direction}");
        }
    }

    /// Origins beyond the `f32` range (or NaN, from a broken ray) never
    /// make the traversal enter an empty lane (whose child reference would
    /// lead back to the root).
    #[test]
    fn origins_beyond_f32_end_the_traversal() {
        let centres: Vec<DVec3> = (0..40).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
        let (bvh, _) = Bvh::build(unit_boxes(&centres));
        for x in [1.0e38, 3.0e38, 1.0e39, 1.0e300, -1.0e300, f64::NAN] {
            for direction in [
                DVec3::X,
                -DVec3::ONE,
                DVec3::new(-1.0, 1e-40, 0.0),
                DVec3::splat(f64::NAN),
            ] {
                let ray = RayBoxTest::new(&Ray::new(DVec3::splat(x), direction));
                let mut leaves = 0;
                bvh.any(&ray, f64::INFINITY, |_| {
                    leaves += 1;
                    false
                });
                bvh.closest(&ray, f64::INFINITY, |_, t| {
                    leaves += 1;
                    t
                });
                assert!(leaves <= 2 * centres.len(), "{x} along {direction}");
            }
        }
    }

    /// Rays from exact points through the exact corners of boxes, where the
    /// entry and exit distances are equal and only the shrinking of the
    /// entry distance keeps rounding from parting them.
    #[test]
    fn rays_through_box_corners_enter_the_box() {
        let mut missed = Vec::new();
        for i in 0..4000u64 {
            let h = crate::sampling::mix(i);
            let unit = |shift: u32| ((h >> shift) & 0x3ff) as f64;
            // Coordinates in steps of 1/8, exact in `f32`.
            let min = DVec3::new(unit(0), unit(10), unit(20)) / 8.0 + DVec3::splat(1.0);
            let max = min + DVec3::new(unit(30), unit(40), unit(50)) / 64.0 + DVec3::splat(0.125);
            let boxes = [Aabb::new(min, max)];
            let (bvh, order) = Bvh::build(boxes);
            let origin = if h >> 63 == 0 { DVec3::ZERO } else { max * 2.0 };
            for corner in [
                min,
                max,
                DVec3::new(min.x, max.y, min.z),
                DVec3::new(max.x, min.y, max.z),
            ] {
                let ray = Ray::new(origin, corner - origin);
                let (through, brute) = any_both_ways(&bvh, &boxes, &order, &ray, 2.0, None);
                if through != brute {
                    missed.push((i, corner));
                }
            }
        }
        assert!(
            missed.is_empty(),
            "{} missed, as {:?}",
            missed.len(),
            missed.first()
        );
    }
}
