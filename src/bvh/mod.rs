//! A bounding volume hierarchy over anything with a box: built as a binary
//! tree with the binned surface-area heuristic (`build.rs`), collapsed into
//! 4-wide nodes in depth-first order (`wide.rs`), traversed nearest child first.
//!
//! The BVH knows items only by index and bounds. Its users keep their items in
//! the order [`Bvh::build`] returns, so a leaf is a contiguous range of items.
//!
//! Node boxes are stored in `f64`, like the geometry: boxes rounded outward to
//! `f32` made the binary tree's traversal 6 to 10% slower (the conversions
//! cost more than the cache lines saved). The slab test enlarges the far
//! distance by a few units of rounding, so a ray can never miss a box that
//! contains its hit.

mod build;
mod wide;

use crate::math::{Aabb, DVec3, Ray};
use build::{BuildItem, MAX_DEPTH, build_node};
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
}

/// A ray prepared for box tests: the reciprocal direction and, per axis, the
/// side of a box the ray enters by (the max side when it travels towards
/// negative coordinates), so the near and far planes of every slab are picked
/// by index, without comparing.
#[derive(Clone, Copy, Debug)]
pub struct RayBoxTest {
    origin: DVec3,
    inv_dir: DVec3,
    near_side: [usize; 3],
}

/// Stands in for 1/0: large enough that any real distance times it is beyond
/// every scene, finite so that 0 × it is 0 (a ray lying in a slab's plane stays
/// inside that slab) instead of NaN.
const HUGE_INVERSE: f64 = 1e300;

impl RayBoxTest {
    /// Prepares `ray`.
    #[must_use]
    #[inline]
    pub fn new(ray: &Ray) -> Self {
        let inv = |d: f64| {
            if d == 0.0 {
                HUGE_INVERSE.copysign(d)
            } else {
                1.0 / d
            }
        };
        let d = ray.direction;
        let inv_dir = DVec3::new(inv(d.x), inv(d.y), inv(d.z));
        Self {
            origin: ray.origin,
            inv_dir,
            near_side: [inv_dir.x, inv_dir.y, inv_dir.z].map(|i| if i < 0.0 { MAX } else { MIN }),
        }
    }

    /// The entry distances into the four lanes' boxes, and a bit mask of the
    /// lanes the ray may meet within `(0, t_max)` (the test is widened by a
    /// few units of rounding, never narrowed). Written lane by lane over
    /// plain arrays, which the compiler turns into vector instructions.
    #[inline(always)]
    fn enter(&self, node: &WideNode, t_max: f64) -> ([f64; WIDTH], u32) {
        // Starting the exit distance at `t_max` makes the slab test also the
        // test against the limit, and widens that too: a box whose entry
        // distance rounds to just above `t_max` is visited, where a separate
        // `near < t_max` could drop a hit just inside the limit.
        let mut near = [0.0f64; WIDTH];
        let mut far = [t_max; WIDTH];
        for axis in 0..3 {
            let near_side = self.near_side[axis];
            let near_planes = &node.planes[near_side][axis];
            let far_planes = &node.planes[near_side ^ 1][axis];
            let o = self.origin[axis];
            let inv = self.inv_dir[axis];
            for lane in 0..WIDTH {
                let tn = (near_planes[lane] - o) * inv;
                let tf = (far_planes[lane] - o) * inv;
                // Plain comparisons (no NaN can arise above) compile to
                // single min/max instructions.
                near[lane] = if tn > near[lane] { tn } else { near[lane] };
                far[lane] = if tf < far[lane] { tf } else { far[lane] };
            }
        }
        let mut mask = 0;
        for lane in 0..WIDTH {
            let hit = near[lane] <= far[lane] * FAR_WIDENING;
            mask |= u32::from(hit) << lane;
        }
        (near, mask)
    }
}

/// A pending child and its entry distance in one word: the upper half of the
/// distance's `f64` bits above, the reference below. Entry distances are never
/// negative, and for those the bit patterns order like the values, so the
/// words order like the distances, and dropping the lower half of the bits
/// rounds towards zero: a pending child can only look nearer than it is
/// (visited when it could have been skipped), never farther.
#[inline(always)]
fn pack_pending(child: u32, t_enter: f64) -> u64 {
    (t_enter.to_bits() & !u64::from(u32::MAX)) | u64::from(child)
}

#[inline(always)]
fn unpack_pending(word: u64) -> (u32, f64) {
    (word as u32, f64::from_bits(word & !u64::from(u32::MAX)))
}

/// Enlarges the far slab distance by a few units of rounding (pbrt's 1 + 2γ₃).
const FAR_WIDENING: f64 = 1.0 + 2.0 * 3.0 * f64::EPSILON * 0.5 / (1.0 - 3.0 * f64::EPSILON * 0.5);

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
        let nodes = wide::collapse(&root);
        debug_assert!(
            nodes.len() < 1 << 29,
            "leaf references need the node index in 29 bits"
        );
        // Freeing the build tree node by node takes a while for big trees,
        // and nothing waits for it: another thread does it.
        rayon::spawn(move || drop(root));
        let order = items.iter().map(|i| i.index).collect();
        let bounds = nodes[0].bounds();
        let stack_need = (WIDTH - 1) * (wide::depth(&nodes) + 1);
        debug_assert!(stack_need <= STACK_SIZE);
        let bvh = Bvh {
            nodes,
            bounds,
            stack_need,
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
        loop {
            if current & LEAF_BIT != 0 {
                t_max = leaf(self.leaf_items(current), t_max);
            } else {
                let (near, mask) = ray.enter(&self.nodes[current as usize], t_max);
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
                if t_enter < t_max {
                    current = next;
                    break;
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
        let mut depth = 0usize;
        let mut current = 0u32;
        loop {
            if current & LEAF_BIT != 0 {
                if leaf(self.leaf_items(current)) {
                    return true;
                }
            } else {
                let (_, mask) = ray.enter(&self.nodes[current as usize], t_max);
                if mask != 0 {
                    let refs = self.child_refs(current);
                    // Push every lane hit and pop the last. Branches, not
                    // arithmetic on the mask: the processor guesses them and
                    // fetches the next node before this one's test is done.
                    current = for_each_mask!(mask, push_lanes, &refs, &mut stack, &mut depth);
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
    near: &[f64; WIDTH],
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
    use super::*;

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
    fn pending_distances_round_down() {
        let distances = [0.0, 1e-30, 0.1, 123.456, 3.0e7 + 0.3, f64::INFINITY];
        for x in distances {
            assert_eq!(unpack_pending(pack_pending(7, x)).0, 7);
            assert!(unpack_pending(pack_pending(7, x)).1 <= x);
        }
        // Words order like their distances (the reference breaks ties).
        for pair in distances.windows(2) {
            assert!(pack_pending(u32::MAX, pair[0]) < pack_pending(0, pair[1]));
        }
    }

    /// Whether any box lies across the ray within `(0, t_max)`, through the
    /// BVH and by brute force.
    fn any_both_ways(
        bvh: &Bvh,
        boxes: &[Aabb],
        order: &[u32],
        ray: &Ray,
        t_max: f64,
    ) -> (bool, bool) {
        use crate::geometry::Shape;
        let hits = |b: &Aabb| {
            crate::geometry::Cuboid::new(b.min, b.max)
                .intersect(ray, t_max)
                .is_some()
        };
        let through_bvh = bvh.any(&RayBoxTest::new(ray), t_max, |range| {
            range.into_iter().any(|i| hits(&boxes[order[i] as usize]))
        });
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
            assert_eq!(
                bvh.stack_need > SHORT_STACK_SIZE,
                needs_full_stack,
                "{count} boxes: {}",
                bvh.stack_need
            );
            let mut agreed_hits = 0;
            for i in 0..300u64 {
                // Aimed at a box's centre: the box is entered before t = 1.
                let target = centres[(crate::sampling::mix(1000 + i) % count) as usize];
                // From the point the boxes crowd towards, so that small coordinates
                // stay exact.
                let origin = DVec3::new(0.0, 20.0, -1.0);
                let ray = Ray::new(origin, target - origin);
                for t_max in [0.5, 1.0, f64::INFINITY] {
                    let (bvh_says, brute) = any_both_ways(&bvh, &boxes, &order, &ray, t_max);
                    assert_eq!(bvh_says, brute, "{count} boxes, ray {i}, t_max {t_max}");
                    agreed_hits += usize::from(brute);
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
}
