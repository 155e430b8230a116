//! A bound on how many shapes can overlap in one place once instances are
//! expanded: the work no BVH can cull, since a ray through that place must
//! test every one of them. A tree of defines that doubles at every level
//! draws few shapes per level but piles up 2^n copies in one spot.
//!
//! For a collection, the bound is the largest, over its members, of the
//! member's own bound plus the bounds of the members whose boxes meet its box
//! (every unbounded member counts everywhere). It overestimates (boxes that
//! meet pairwise need not share a point) and is exact for copies stacked on
//! each other. A member's neighbours are found through the collection's own
//! BVH, and each shared collection is visited once.

use super::aggregate::{Aggregate, Instance, Object};
use crate::limits::OVERLAP_VISITS;
use std::collections::HashMap;

/// The bound for `root`, or a value above `cap` as soon as one is known.
/// `known` is the bound (for the same `cap`) of a collection inside it that
/// an earlier call measured, which is then not measured again; the bound
/// of that collection is returned beside the root's.
pub(crate) fn overlap_bound(
    root: &Aggregate,
    cap: u64,
    known: Option<(&Aggregate, Option<u64>)>,
) -> (u64, Option<u64>) {
    let mut memo = HashMap::new();
    let key = |a: &Aggregate| std::ptr::from_ref(a).addr();
    if let Some((inner, Some(b))) = known {
        memo.insert(key(inner), b);
    }
    let root_bound = bound(root, cap, &mut memo);
    let inner = known.and_then(|(inner, _)| memo.get(&key(inner)).copied());
    (root_bound, inner)
}

fn member_bound(instance: &Instance, cap: u64, memo: &mut HashMap<usize, u64>) -> u64 {
    match &instance.object {
        Object::Primitive(_) => 1,
        Object::Aggregate(a) => bound(a, cap, memo),
        // A ray through a CSG object may meet every shape in it.
        Object::Csg(c) => c.leaf_count() as u64,
    }
}

fn bound(aggregate: &Aggregate, cap: u64, memo: &mut HashMap<usize, u64>) -> u64 {
    let key = std::ptr::from_ref(aggregate).addr();
    if let Some(&known) = memo.get(&key) {
        return known;
    }
    let (bounded, bvh, unbounded) = aggregate.parts();
    let mut everywhere = 0u64;
    for member in unbounded {
        everywhere = everywhere.saturating_add(member_bound(member, cap, memo));
    }
    let mut own = Vec::with_capacity(bounded.len());
    for member in bounded {
        let b = member_bound(member, cap, memo);
        if b > cap {
            memo.insert(key, b);
            return b;
        }
        own.push(b);
    }
    let boxes: Vec<_> = bounded.iter().map(Instance::bounds).collect();
    let mut densest = 0u64;
    let mut visits = 0u64;
    'members: for (i, query) in boxes.iter().enumerate() {
        let mut sum = everywhere.saturating_add(own[i]);
        bvh.overlapping(query, |j| {
            visits += 1;
            let b = &boxes[j];
            if j != i && query.min.cmple(b.max).all() && b.min.cmple(query.max).all() {
                sum = sum.saturating_add(own[j]);
            }
            sum <= cap && visits <= OVERLAP_VISITS
        });
        densest = densest.max(sum);
        if sum > cap || visits > OVERLAP_VISITS {
            break 'members;
        }
    }
    let result = densest.max(everywhere);
    memo.insert(key, result);
    result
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
        assert_eq!(overlap_bound(&row, u64::MAX, None).0, 1);
        let touching = Aggregate::new((0..100).map(|i| sphere_at(f64::from(i) * 1.5)).collect());
        assert_eq!(overlap_bound(&touching, u64::MAX, None).0, 3);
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
        assert_eq!(overlap_bound(&level, u64::MAX, None).0, 1 << 20);
        assert!(overlap_bound(&level, 1000, None).0 > 1000);
        // A collection measured before is not measured again: its known
        // bound stands for it, and is handed back.
        let top = Aggregate::new(vec![Instance::placed(
            Object::Aggregate(level.clone()),
            &Transform::IDENTITY,
            None,
        )]);
        assert_eq!(
            overlap_bound(&top, u64::MAX, Some((&level, None))),
            (1 << 20, Some(1 << 20))
        );
        assert_eq!(
            overlap_bound(&top, u64::MAX, Some((&level, Some(7)))),
            (7, Some(7))
        );
    }
}
