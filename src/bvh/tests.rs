//! The hierarchy checked against brute force: nearest and any hits, overlap
//! queries, and the rounding of the `f32` box test.

use super::*;
use crate::math::{DVec3, Ray};

/// The oracle's box test, in `f64` and independent of the hierarchy's: the
/// nearest crossing of the closed box's surface in `(0, t_max)`.
fn box_hit(b: &Aabb, ray: &Ray, t_max: f64) -> Option<f64> {
    let (mut near, mut far) = (f64::NEG_INFINITY, f64::INFINITY);
    for axis in 0..3 {
        let (o, d) = (ray.origin[axis], ray.direction[axis]);
        if d == 0.0 {
            // Parallel to the slab: inside it everywhere or nowhere.
            if o < b.min[axis] || o > b.max[axis] {
                return None;
            }
            continue;
        }
        let (t0, t1) = ((b.min[axis] - o) / d, (b.max[axis] - o) / d);
        near = near.max(t0.min(t1));
        far = far.min(t0.max(t1));
    }
    if near > far {
        return None;
    }
    [near, far].into_iter().find(|t| *t > 0.0 && *t < t_max)
}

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
    let mut best: Option<(f64, usize)> = None;
    bvh.closest(&RayBoxTest::new(ray), f64::INFINITY, |range, t_max| {
        let mut t_max = t_max;
        for i in range {
            if let Some(t) = box_hit(&stored[i], ray, t_max) {
                t_max = t;
                best = Some((t, order[i] as usize));
            }
        }
        t_max
    });
    let brute = boxes
        .iter()
        .enumerate()
        .filter_map(|(i, b)| box_hit(b, ray, f64::INFINITY).map(|t| (t, i)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    (best.map(|b| b.0), brute.map(|b| b.0))
}

#[test]
fn finds_the_same_nearest_box_as_brute_force() {
    let mut centres = Vec::new();
    for x in 0..12 {
        for y in 0..7 {
            for z in 0..9 {
                let jitter =
                    crate::sampling::mix((x * 100 + y * 10 + z) as u64) as f64 / u64::MAX as f64;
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
    let hits = |b: &Aabb| box_hit(b, ray, t_max).is_some();
    let leaf = |range: Range<usize>| range.into_iter().any(|i| hits(&boxes[order[i] as usize]));
    let prepared = RayBoxTest::new(ray);
    let through_bvh = match start {
        Some(item) => bvh.any_from(&prepared, t_max, item, leaf),
        None => bvh.any(&prepared, t_max, leaf),
    };
    (through_bvh, boxes.iter().any(hits))
}

/// The distance to the nearest box, through a built BVH and by brute force.
fn nearest_in(bvh: &Bvh, boxes: &[Aabb], order: &[u32], ray: &Ray) -> (Option<f64>, Option<f64>) {
    let hit = |b: &Aabb| box_hit(b, ray, f64::INFINITY);
    let mut best = None;
    bvh.closest(&RayBoxTest::new(ray), f64::INFINITY, |range, mut t_max| {
        for i in range {
            if let Some(t) = hit(&boxes[order[i] as usize]).filter(|t| *t < t_max) {
                t_max = t;
                best = Some(t);
            }
        }
        t_max
    });
    let brute = boxes.iter().filter_map(hit).min_by(f64::total_cmp);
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
    for (centres, needs_full_stack) in [(even(60), false), (even(60_000), false), (crowding, true)]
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
                    let (bvh_says, brute) = any_both_ways(&bvh, &boxes, &order, &ray, t_max, start);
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

/// A ray lying in a face of a box at coordinate 0, with a zero of either
/// sign in its direction, enters the box (the outward step of the origin
/// there is the smallest number, so a huge finite reciprocal took it out).
#[test]
fn rays_in_a_face_at_zero_enter_the_box() {
    let boxes = [
        Aabb::new(DVec3::ZERO, DVec3::ONE),
        Aabb::new(-DVec3::ONE, DVec3::ZERO),
    ];
    let (bvh, order) = Bvh::build(boxes.iter().copied());
    for x in [0.0, -0.0] {
        for (origin, direction) in [
            (DVec3::new(x, 5.0, 0.5), -DVec3::Y),
            (DVec3::new(x, 5.0, -0.5), DVec3::new(-0.0, -1.0, 0.0)),
            (DVec3::new(0.5, x, -5.0), DVec3::Z),
            (DVec3::new(0.5, x, 5.0), -DVec3::Z),
            (DVec3::new(-0.5, x, 5.0), -DVec3::Z),
        ] {
            let ray = Ray::new(origin, direction);
            let (nearest, brute) = nearest_in(&bvh, &boxes, &order, &ray);
            assert!(brute.is_some(), "{origin} along {direction}");
            assert_eq!(nearest, brute, "{origin} along {direction}");
            let (through, brute) = any_both_ways(&bvh, &boxes, &order, &ray, f64::INFINITY, None);
            assert_eq!((through, brute), (true, true), "{origin} along {direction}");
        }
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
