//! A bounding volume hierarchy over anything with a box: built with the binned
//! surface-area heuristic, flattened into 56-byte nodes in depth-first order,
//! traversed nearest child first.
//!
//! The BVH knows items only by index and bounds. Its users keep their items in
//! the order [`Bvh::build`] returns, so a leaf is a contiguous range of items.
//!
//! Node boxes are stored in `f64`, like the geometry: boxes rounded outward to
//! `f32` halved the nodes' memory but made traversal 6 to 10% slower (the
//! conversions cost more than the cache lines saved). The slab test enlarges
//! the far distance by a few units of rounding, so a ray can never miss a box
//! that contains its hit.

use crate::math::{Aabb, DVec3, Ray};
use std::ops::Range;

/// Items per leaf at most (unless they cannot be separated).
const MAX_LEAF: usize = 4;
/// SAH bins per axis.
const BINS: usize = 16;
/// Cost of visiting an interior node relative to testing one item.
const TRAVERSAL_COST: f64 = 1.0;
/// Subtrees above this many items are built on two threads.
const PARALLEL_THRESHOLD: usize = 4096;
/// Traversal keeps pending nodes on a fixed stack; the build keeps the depth
/// below it. (Small on purpose: the stack is zeroed for every ray.)
const STACK_SIZE: usize = 48;

/// A flattened node: a leaf holds `count > 0` items from `offset`; an interior
/// node (`count == 0`) has its first child right after it and its second at `offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
struct BvhNode {
    min: [f64; 3],
    offset: u32,
    max: [f64; 3],
    count: u32,
}

/// A bounding volume hierarchy.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    nodes: Vec<BvhNode>,
}

/// A ray prepared for box tests: the reciprocal direction and, per axis,
/// whether the ray travels towards negative coordinates (so the near and far
/// planes of every slab are known without comparing).
#[derive(Clone, Copy, Debug)]
pub struct RayBoxTest {
    origin: DVec3,
    inv_dir: DVec3,
    negative: [bool; 3],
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
            negative: [inv_dir.x < 0.0, inv_dir.y < 0.0, inv_dir.z < 0.0],
        }
    }

    /// The entry distance into the node's box if the ray meets it within `(0, t_max)`.
    #[inline]
    fn enter(&self, node: &BvhNode, t_max: f64) -> Option<f64> {
        let slab = |axis: usize| {
            let (near, far) = if self.negative[axis] {
                (node.max[axis], node.min[axis])
            } else {
                (node.min[axis], node.max[axis])
            };
            let o = self.origin[axis];
            let inv = self.inv_dir[axis];
            ((near - o) * inv, (far - o) * inv)
        };
        let (nx, fx) = slab(0);
        let (ny, fy) = slab(1);
        let (nz, fz) = slab(2);
        // Plain comparisons (no NaN can arise above) compile to single min/max
        // instructions.
        let max = |a: f64, b: f64| if a > b { a } else { b };
        let min = |a: f64, b: f64| if a < b { a } else { b };
        let near = max(max(nx, ny), max(nz, 0.0));
        let far = min(min(fx, fy), fz) * FAR_WIDENING;
        (near <= far && near < t_max).then_some(near)
    }
}

/// A pending node and its entry distance in one word: the index above, the
/// distance rounded down to `f32` below (rounding down can only visit a node
/// that could have been skipped, never skip one that must be visited).
#[inline]
fn pack_pending(index: usize, t_enter: f64) -> u64 {
    ((index as u64) << 32) | u64::from(round_down(t_enter).to_bits())
}

#[inline]
fn unpack_pending(word: u64) -> (usize, f64) {
    (
        (word >> 32) as usize,
        f64::from(f32::from_bits(word as u32)),
    )
}

/// Enlarges the far slab distance by a few units of rounding (pbrt's 1 + 2γ₃).
const FAR_WIDENING: f64 = 1.0 + 2.0 * 3.0 * f64::EPSILON * 0.5 / (1.0 - 3.0 * f64::EPSILON * 0.5);

/// Rounds a distance to `f32` towards negative infinity.
fn round_down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x { f.next_down() } else { f }
}

/// A node of the build tree, before flattening.
enum BuildNode {
    Leaf {
        bounds: Aabb,
        first: usize,
        count: usize,
    },
    Interior {
        bounds: Aabb,
        children: Box<[BuildNode; 2]>,
    },
}

impl BuildNode {
    fn size(&self) -> usize {
        match self {
            BuildNode::Leaf { .. } => 1,
            BuildNode::Interior { children, .. } => 1 + children[0].size() + children[1].size(),
        }
    }
}

/// What the build needs of an item.
#[derive(Clone, Copy)]
struct BuildItem {
    bounds: Aabb,
    index: u32,
}

impl BuildItem {
    #[inline]
    fn centroid(&self) -> DVec3 {
        self.bounds.centroid()
    }
}

impl Bvh {
    /// Builds a hierarchy over items with the given bounds (which must not be
    /// empty). Returns it with the order in which the caller must store the
    /// items: position `i` holds original item `order[i]`. The result depends only
    /// on the input, never on thread timing.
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
        let mut nodes = Vec::with_capacity(root.size());
        flatten(&root, &mut nodes);
        let order = items.iter().map(|i| i.index).collect();
        (Bvh { nodes }, order)
    }

    /// How many nodes the hierarchy has.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The bounds of everything, or the empty box.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::EMPTY, |n| {
            Aabb::new(DVec3::from_array(n.min), DVec3::from_array(n.max))
        })
    }

    /// Visits the leaves the ray may meet within `(0, t_max)`, nearest first as
    /// far as the boxes tell. `leaf` tests the items of a range and returns the
    /// new `t_max` (the nearest hit so far, which prunes the rest).
    #[inline]
    pub fn closest(
        &self,
        ray: &RayBoxTest,
        mut t_max: f64,
        mut leaf: impl FnMut(Range<usize>, f64) -> f64,
    ) -> f64 {
        let Some(root) = self.nodes.first() else {
            return t_max;
        };
        if ray.enter(root, t_max).is_none() {
            return t_max;
        }
        // Pending nodes with their entry distance, packed into one word each
        // (a plain array of integers is zeroed with a few vector stores).
        let mut stack = [0u64; STACK_SIZE];
        let mut depth = 0usize;
        let mut index = 0usize;
        loop {
            let node = &self.nodes[index];
            if node.count > 0 {
                let first = node.offset as usize;
                t_max = leaf(first..first + node.count as usize, t_max);
            } else {
                let (a, b) = (index + 1, node.offset as usize);
                let ta = ray.enter(&self.nodes[a], t_max);
                let tb = ray.enter(&self.nodes[b], t_max);
                match (ta, tb) {
                    (Some(ta), Some(tb)) => {
                        let (near, far, t_far) = if ta <= tb { (a, b, tb) } else { (b, a, ta) };
                        stack[depth] = pack_pending(far, t_far);
                        depth += 1;
                        index = near;
                        continue;
                    }
                    (Some(_), None) => {
                        index = a;
                        continue;
                    }
                    (None, Some(_)) => {
                        index = b;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next pending node that may still hold something nearer.
            loop {
                if depth == 0 {
                    return t_max;
                }
                depth -= 1;
                let (next, t_enter) = unpack_pending(stack[depth]);
                if t_enter < t_max {
                    index = next;
                    break;
                }
            }
        }
    }

    /// Visits every leaf the ray may meet within `(0, t_max)` until `leaf`
    /// returns `true` (stop): the any-hit traversal of shadow rays.
    #[inline]
    pub fn any(
        &self,
        ray: &RayBoxTest,
        t_max: f64,
        mut leaf: impl FnMut(Range<usize>) -> bool,
    ) -> bool {
        let Some(root) = self.nodes.first() else {
            return false;
        };
        if ray.enter(root, t_max).is_none() {
            return false;
        }
        let mut stack = [0u32; STACK_SIZE];
        let mut depth = 0usize;
        let mut index = 0usize;
        loop {
            let node = &self.nodes[index];
            if node.count > 0 {
                let first = node.offset as usize;
                if leaf(first..first + node.count as usize) {
                    return true;
                }
            } else {
                let (a, b) = (index + 1, node.offset as usize);
                let hit_a = ray.enter(&self.nodes[a], t_max).is_some();
                let hit_b = ray.enter(&self.nodes[b], t_max).is_some();
                if hit_a && hit_b {
                    stack[depth] = b as u32;
                    depth += 1;
                    index = a;
                    continue;
                } else if hit_a {
                    index = a;
                    continue;
                } else if hit_b {
                    index = b;
                    continue;
                }
            }
            if depth == 0 {
                return false;
            }
            depth -= 1;
            index = stack[depth] as usize;
        }
    }
}

fn bounds_of(items: &[BuildItem]) -> (Aabb, Aabb) {
    items.iter().fold((Aabb::EMPTY, Aabb::EMPTY), |(b, c), i| {
        (b.union(&i.bounds), c.including(i.centroid()))
    })
}

/// Builds the subtree over `items`, which start at `first` in the final order.
fn build_node(items: &mut [BuildItem], first: usize, depth: usize) -> BuildNode {
    let (bounds, centroids) = bounds_of(items);
    let n = items.len();
    let leaf = || BuildNode::Leaf {
        bounds,
        first,
        count: n,
    };
    if n == 1 {
        return leaf();
    }
    // Past this depth the traversal stack could overflow: stop splitting.
    if depth >= STACK_SIZE - 2 {
        return leaf();
    }
    let split = match best_split(items, &bounds, &centroids) {
        // Split where the SAH says it pays, or where it must (too many for a leaf).
        Some((axis, bin, cost)) if cost < n as f64 || n > MAX_LEAF => {
            partition_by_bin(items, axis, bin, &centroids)
        }
        None if n > MAX_LEAF => 0,
        _ => return leaf(),
    };
    // Coincident centroids, or a lopsided tree growing deep, are split in half
    // by count along the widest axis, which always terminates quickly.
    let split = if split == 0 || split == n || depth >= STACK_SIZE / 2 {
        let axis = largest_axis(&centroids);
        items.sort_by(|a, b| {
            a.centroid()[axis]
                .total_cmp(&b.centroid()[axis])
                .then(a.index.cmp(&b.index))
        });
        n / 2
    } else {
        split
    };
    let (left, right) = items.split_at_mut(split);
    let (l, r) = if n > PARALLEL_THRESHOLD {
        rayon::join(
            || build_node(left, first, depth + 1),
            || build_node(right, first + split, depth + 1),
        )
    } else {
        (
            build_node(left, first, depth + 1),
            build_node(right, first + split, depth + 1),
        )
    };
    BuildNode::Interior {
        bounds,
        children: Box::new([l, r]),
    }
}

fn largest_axis(b: &Aabb) -> usize {
    let s = b.size();
    if s.x >= s.y && s.x >= s.z {
        0
    } else if s.y >= s.z {
        1
    } else {
        2
    }
}

fn bin_of(c: f64, lo: f64, scale: f64) -> usize {
    (((c - lo) * scale) as usize).min(BINS - 1)
}

/// The bins of all three axes: each bin's box and item count.
#[derive(Clone, Copy)]
struct Bins {
    bounds: [[Aabb; BINS]; 3],
    counts: [[usize; BINS]; 3],
}

impl Bins {
    const EMPTY: Bins = Bins {
        bounds: [[Aabb::EMPTY; BINS]; 3],
        counts: [[0; BINS]; 3],
    };

    fn add(&mut self, item: &BuildItem, lo: DVec3, scale: DVec3, extent: DVec3) {
        for axis in 0..3 {
            if extent[axis] > 0.0 {
                let b = bin_of(item.centroid()[axis], lo[axis], scale[axis]);
                self.bounds[axis][b] = self.bounds[axis][b].union(&item.bounds);
                self.counts[axis][b] += 1;
            }
        }
    }

    fn merge(mut self, other: &Bins) -> Bins {
        for axis in 0..3 {
            for b in 0..BINS {
                self.bounds[axis][b] = self.bounds[axis][b].union(&other.bounds[axis][b]);
                self.counts[axis][b] += other.counts[axis][b];
            }
        }
        self
    }
}

/// Items binned per parallel task when a node is large.
const BINNING_CHUNK: usize = 16 * 1024;

/// The axis and bin boundary with the lowest SAH cost (in units of one item
/// test), over all three axes; `None` if the centroids coincide.
fn best_split(items: &[BuildItem], bounds: &Aabb, centroids: &Aabb) -> Option<(usize, usize, f64)> {
    let parent_area = bounds.surface_area().max(f64::MIN_POSITIVE);
    let (lo, extent) = (centroids.min, centroids.size());
    let scale = DVec3::splat(BINS as f64) / extent;
    // One pass fills the bins of all three axes; large nodes bin on all cores
    // (the merge is exact and in a fixed order, so the result is deterministic).
    let fill = |chunk: &[BuildItem]| {
        let mut bins = Bins::EMPTY;
        for item in chunk {
            bins.add(item, lo, scale, extent);
        }
        bins
    };
    let bins = if items.len() > 2 * BINNING_CHUNK {
        use rayon::prelude::*;
        let parts: Vec<Bins> = items.par_chunks(BINNING_CHUNK).map(fill).collect();
        parts.iter().fold(Bins::EMPTY, |acc, b| acc.merge(b))
    } else {
        fill(items)
    };
    let mut best: Option<(usize, usize, f64)> = None;
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let (boxes, counts) = (&bins.bounds[axis], &bins.counts[axis]);
        // Sweep from the right for the right-hand costs, then from the left.
        let mut right_area = [0.0; BINS];
        let mut right_count = [0usize; BINS];
        let (mut acc, mut count) = (Aabb::EMPTY, 0);
        for b in (1..BINS).rev() {
            acc = acc.union(&boxes[b]);
            count += counts[b];
            right_area[b] = acc.surface_area();
            right_count[b] = count;
        }
        let (mut acc, mut count) = (Aabb::EMPTY, 0);
        for b in 0..BINS - 1 {
            acc = acc.union(&boxes[b]);
            count += counts[b];
            if count == 0 || right_count[b + 1] == 0 {
                continue;
            }
            let cost = TRAVERSAL_COST
                + (acc.surface_area() * count as f64
                    + right_area[b + 1] * right_count[b + 1] as f64)
                    / parent_area;
            if best.is_none_or(|(_, _, c)| cost < c) {
                best = Some((axis, b + 1, cost));
            }
        }
    }
    best
}

/// Moves the items whose centroid falls below bin boundary `bin` on `axis` to
/// the front and returns how many there are: in place, with two cursors
/// closing in, so the result depends only on the input order.
fn partition_by_bin(items: &mut [BuildItem], axis: usize, bin: usize, centroids: &Aabb) -> usize {
    let (lo, scale) = (centroids.min[axis], BINS as f64 / centroids.size()[axis]);
    let goes_left = |i: &BuildItem| bin_of(i.centroid()[axis], lo, scale) < bin;
    let (mut front, mut back) = (0, items.len());
    while front < back {
        if goes_left(&items[front]) {
            front += 1;
        } else {
            back -= 1;
            items.swap(front, back);
        }
    }
    front
}

fn flatten(node: &BuildNode, out: &mut Vec<BvhNode>) {
    let to_node = |b: &Aabb, offset: u32, count: u32| BvhNode {
        min: b.min.to_array(),
        offset,
        max: b.max.to_array(),
        count,
    };
    match node {
        BuildNode::Leaf {
            bounds,
            first,
            count,
        } => out.push(to_node(bounds, *first as u32, *count as u32)),
        BuildNode::Interior { bounds, children } => {
            let at = out.len();
            out.push(to_node(bounds, 0, 0));
            flatten(&children[0], out);
            out[at].offset = out.len() as u32;
            flatten(&children[1], out);
        }
    }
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
        for x in [0.1, 1e-30, 3.0e7 + 0.3, 123.456] {
            assert!(f64::from(round_down(x)) <= x);
            assert_eq!(unpack_pending(pack_pending(7, x)).0, 7);
            assert!(unpack_pending(pack_pending(7, x)).1 <= x);
        }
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
