//! A bound on how many shapes can overlap in one place once instances are
//! expanded: the work no BVH can cull, since a ray through that place must
//! test every one of them. A tree of defines that doubles at every level
//! draws few shapes per level but piles up 2^n copies in one spot.
//!
//! For a collection, the bound is the largest, over its members, of the
//! member's own bound plus the bounds of the members whose boxes meet its box
//! (every unbounded member counts everywhere). It overestimates (boxes that
//! meet pairwise need not share a point) and is exact for copies stacked on
//! each other. Each shared collection is visited once.

use super::aggregate::{Aggregate, Instance, Object};
use crate::math::Aabb;
use std::collections::HashMap;

/// Boxes compared per collection at most; a collection of many members that
/// all meet would be refused long before, so this only bounds the time spent
/// on members spread along the sweep axis yet overlapping on it.
const MAX_COMPARISONS: u64 = 1 << 27;

/// The bound for `root`, or a value above `cap` as soon as one is known.
pub(crate) fn overlap_bound(root: &Aggregate, cap: u64) -> u64 {
    let mut memo = HashMap::new();
    bound(root, cap, &mut memo)
}

fn member_bound(instance: &Instance, cap: u64, memo: &mut HashMap<usize, u64>) -> u64 {
    match &instance.object {
        Object::Primitive(_) => 1,
        Object::Aggregate(a) => bound(a, cap, memo),
    }
}

fn bound(aggregate: &Aggregate, cap: u64, memo: &mut HashMap<usize, u64>) -> u64 {
    let key = std::ptr::from_ref(aggregate).addr();
    if let Some(&known) = memo.get(&key) {
        return known;
    }
    let mut everywhere = 0u64;
    let mut boxes: Vec<(Aabb, u64)> = Vec::new();
    for member in aggregate.instances() {
        let own = member_bound(member, cap, memo);
        if own > cap {
            memo.insert(key, own);
            return own;
        }
        if member.is_bounded() {
            boxes.push((member.bounds(), own));
        } else {
            everywhere = everywhere.saturating_add(own);
        }
    }
    let result = everywhere.saturating_add(densest(&mut boxes, cap));
    memo.insert(key, result);
    result
}

/// The largest own bound plus the bounds of the boxes meeting it, found by a
/// sweep along the axis over which the boxes' centres spread most.
fn densest(boxes: &mut [(Aabb, u64)], cap: u64) -> u64 {
    if boxes.is_empty() {
        return 0;
    }
    let centres = boxes.iter().fold(Aabb::EMPTY, |b, (x, _)| {
        b.union(&Aabb::new(x.centroid(), x.centroid()))
    });
    let spread = centres.max - centres.min;
    let axis = if spread.x >= spread.y && spread.x >= spread.z {
        0
    } else if spread.y >= spread.z {
        1
    } else {
        2
    };
    boxes.sort_by(|a, b| a.0.min[axis].total_cmp(&b.0.min[axis]));
    // Each box's own bound plus what meets it, gathered from both sides.
    let mut sums: Vec<u64> = boxes.iter().map(|(_, own)| *own).collect();
    let mut comparisons = 0u64;
    'sweep: for i in 0..boxes.len() {
        let (a, own_a) = boxes[i];
        for j in i + 1..boxes.len() {
            let (b, own_b) = boxes[j];
            if b.min[axis] > a.max[axis] {
                break;
            }
            comparisons += 1;
            if comparisons > MAX_COMPARISONS {
                break 'sweep;
            }
            if a.min.cmple(b.max).all() && b.min.cmple(a.max).all() {
                sums[i] = sums[i].saturating_add(own_b);
                sums[j] = sums[j].saturating_add(own_a);
                if sums[i] > cap || sums[j] > cap {
                    return sums[i].max(sums[j]);
                }
            }
        }
    }
    sums.into_iter().max().unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Primitive, Sphere};
    use crate::math::{DVec3, Transform};
    use std::sync::Arc;

    fn sphere_at(x: f64) -> Instance {
        let sphere = Primitive::Sphere(Sphere::new(DVec3::new(x, 0.0, 0.0), 1.0));
        Instance::placed(Object::Primitive(sphere), &Transform::IDENTITY, None)
    }

    #[test]
    fn spread_shapes_overlap_little_and_stacked_copies_add_up() {
        let row = Aggregate::new((0..100).map(|i| sphere_at(f64::from(i) * 3.0)).collect());
        assert_eq!(overlap_bound(&row, u64::MAX), 1);
        let touching = Aggregate::new((0..100).map(|i| sphere_at(f64::from(i) * 1.5)).collect());
        assert_eq!(overlap_bound(&touching, u64::MAX), 3);
        // Twenty levels of two copies of the level below, in one place.
        let mut level = Arc::new(Aggregate::new(vec![sphere_at(0.0), sphere_at(0.0)]));
        for _ in 1..20 {
            let copy = || {
                Instance::placed(
                    Object::Aggregate(level.clone()),
                    &Transform::translation(DVec3::new(0.0, 1e-3, 0.0)),
                    None,
                )
            };
            level = Arc::new(Aggregate::new(vec![copy(), copy()]));
        }
        assert_eq!(overlap_bound(&level, u64::MAX), 1 << 20);
        assert!(overlap_bound(&level, 1000) > 1000);
    }
}
