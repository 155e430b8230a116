//! Front-to-back traversal that can pause: the leaves a ray enters, handed
//! out in order of entry distance up to a bound, each once. A later call
//! with a farther bound goes on where the last one stopped, so a walk along
//! the ray (CSG's) visits every node at most once however often it asks.

use super::{Bvh, LEAF_BIT, RayBoxTest, WIDTH, pack_pending, unpack_pending};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::ops::Range;

/// The nodes and leaves a ray has reached but not yet entered, nearest
/// first.
#[derive(Debug, Default)]
pub struct Frontier {
    pending: BinaryHeap<Reverse<u64>>,
}

impl Frontier {
    /// Starts (again) at the root of `bvh`, keeping the storage.
    pub fn restart(&mut self, bvh: &Bvh) {
        self.pending.clear();
        if !bvh.nodes.is_empty() {
            self.pending.push(Reverse(pack_pending(0, 0.0)));
        }
    }

    /// Hands `leaf` the items of every leaf not handed out yet whose box the
    /// ray may enter before `t_max`, nearest entry first; `leaf` returns the
    /// bound for the rest (`t_max` or nearer), as in [`Bvh::closest`].
    pub fn advance(
        &mut self,
        bvh: &Bvh,
        ray: &RayBoxTest,
        mut t_max: f64,
        mut leaf: impl FnMut(Range<usize>, f64) -> f64,
    ) {
        let mut limit = ray.limit(t_max);
        let beyond = ray.limit(f64::INFINITY);
        while let Some(&Reverse(word)) = self.pending.peek() {
            let (reference, t_enter) = unpack_pending(word);
            if t_enter >= limit {
                return;
            }
            self.pending.pop();
            if reference & LEAF_BIT != 0 {
                let nearer = leaf(bvh.leaf_items(reference), t_max);
                if nearer != t_max {
                    t_max = nearer;
                    limit = ray.limit(t_max);
                }
                continue;
            }
            let (near, mask) = ray.enter(&bvh.nodes[reference as usize], beyond);
            let refs = bvh.child_refs(reference);
            for lane in 0..WIDTH {
                if mask >> lane & 1 != 0 {
                    self.pending
                        .push(Reverse(pack_pending(refs[lane], near[lane])));
                }
            }
        }
    }
}
