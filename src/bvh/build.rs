//! The binary BVH build: the binned surface-area heuristic over item boxes,
//! splitting large nodes on several threads. The result is a tree of
//! [`BuildNode`]s that [`super::wide`] collapses into the 4-wide nodes the
//! traversal reads.

use crate::math::{Aabb, DVec3};

/// Items per leaf at most (unless they cannot be separated).
const MAX_LEAF: usize = 4;
/// SAH bins per axis.
const BINS: usize = 16;
/// Cost of visiting an interior node relative to testing one item.
const TRAVERSAL_COST: f64 = 1.0;
/// Subtrees above this many items are built on two threads.
const PARALLEL_THRESHOLD: usize = 4096;
/// The binary tree is kept this shallow, which bounds the traversal stack.
pub(super) const MAX_DEPTH: usize = 46;
/// Past this depth a node is split in half by count rather than by the SAH,
/// so a lopsided tree cannot reach [`MAX_DEPTH`] early.
const LOPSIDED_DEPTH: usize = 24;

/// A node of the binary build tree.
pub(super) enum BuildNode {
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
    pub(super) fn bounds(&self) -> &Aabb {
        match self {
            BuildNode::Leaf { bounds, .. } | BuildNode::Interior { bounds, .. } => bounds,
        }
    }
}

/// What the build needs of an item.
#[derive(Clone, Copy)]
pub(super) struct BuildItem {
    pub(super) bounds: Aabb,
    pub(super) index: u32,
}

impl BuildItem {
    #[inline]
    fn centroid(&self) -> DVec3 {
        self.bounds.centroid()
    }
}

fn bounds_of(items: &[BuildItem]) -> (Aabb, Aabb) {
    items.iter().fold((Aabb::EMPTY, Aabb::EMPTY), |(b, c), i| {
        (b.union(&i.bounds), c.including(i.centroid()))
    })
}

/// Builds the subtree over `items`, which start at `first` in the final order.
pub(super) fn build_node(items: &mut [BuildItem], first: usize, depth: usize) -> BuildNode {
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
    if depth >= MAX_DEPTH {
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
    let split = if split == 0 || split == n || depth >= LOPSIDED_DEPTH {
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
