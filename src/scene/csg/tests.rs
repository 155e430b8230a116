//! CSG against a brute-force oracle: random trees of spheres and boxes,
//! some moved, rotated and stretched, and random rays, some from inside.
//! The oracle knows each leaf's surface distances along the ray from its
//! own formula and tests points between them with the tree's point-in-solid
//! formula, so it finds the first change of the result exactly.

use super::Csg;
use crate::camera::{Camera, Projection};
use crate::geometry::{Cuboid, Primitive, Sphere};
use crate::math::{DVec3, Ray, Transform};
use crate::sampling::mix;
use crate::scene::{CsgOp, Node, NodeContent, SceneGraph};

/// A deterministic stream of numbers in [0, 1).
struct Numbers(u64);

impl Numbers {
    fn next(&mut self) -> f64 {
        self.0 += 1;
        (mix(self.0) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn vector(&mut self, size: f64) -> DVec3 {
        DVec3::new(
            self.between(-size, size),
            self.between(-size, size),
            self.between(-size, size),
        )
    }
}

fn random_leaf(n: &mut Numbers) -> Node {
    let shape = if n.next() < 0.5 {
        Primitive::Sphere(Sphere::new(n.vector(0.5), n.between(0.3, 1.0)))
    } else {
        let c = n.vector(0.5);
        let half = DVec3::new(
            n.between(0.2, 0.9),
            n.between(0.2, 0.9),
            n.between(0.2, 0.9),
        );
        Primitive::Cuboid(Cuboid::new(c - half, c + half))
    };
    let node = Node::shape(shape);
    if n.next() < 0.4 {
        let t = Transform::scaling(DVec3::new(n.between(0.5, 1.5), n.between(0.5, 1.5), 1.0))
            .unwrap()
            .then(
                &Transform::rotation_axis(n.vector(1.0) + DVec3::X * 0.1, n.between(0.0, 3.0))
                    .unwrap(),
            )
            .then(&Transform::translation(n.vector(0.3)));
        node.with_transform(t)
    } else {
        node
    }
}

fn random_tree(n: &mut Numbers, depth: u32) -> Node {
    if depth == 0 || n.next() < 0.3 {
        return random_leaf(n);
    }
    let op = [CsgOp::Union, CsgOp::Intersection, CsgOp::Difference][(n.next() * 3.0) as usize];
    let count = 2 + (n.next() * 3.0) as usize;
    Node::csg(op, (0..count).map(|_| random_tree(n, depth - 1)).collect())
}

/// Whether `p` (in the node's parent space) is inside the node.
fn inside(node: &Node, p: DVec3) -> bool {
    let local = node.transform().inverse().apply_point(p);
    match &node.content {
        NodeContent::Shape(Primitive::Sphere(s)) => (local - s.center).length() < s.radius,
        NodeContent::Shape(Primitive::Cuboid(b)) => {
            local.cmpgt(b.min).all() && local.cmplt(b.max).all()
        }
        NodeContent::Csg(op, operands) => match op {
            CsgOp::Union => operands.iter().any(|o| inside(o, local)),
            CsgOp::Intersection => operands.iter().all(|o| inside(o, local)),
            CsgOp::Difference => {
                inside(&operands[0], local) && !operands[1..].iter().any(|o| inside(o, local))
            }
        },
        _ => unreachable!("the trees hold spheres and boxes"),
    }
}

/// Every distance at which the ray meets a leaf's surface, by each leaf's
/// own formula.
fn surface_distances(node: &Node, ray: &Ray, out: &mut Vec<f64>) {
    let local = node.transform().inverse().apply_ray(ray);
    match &node.content {
        NodeContent::Shape(Primitive::Sphere(s)) => {
            let f = local.origin - s.center;
            let (a, b, c) = (
                local.direction.length_squared(),
                f.dot(local.direction),
                f.length_squared() - s.radius * s.radius,
            );
            let disc = b * b - a * c;
            if disc > 0.0 {
                out.push((-b - disc.sqrt()) / a);
                out.push((-b + disc.sqrt()) / a);
            }
        }
        NodeContent::Shape(Primitive::Cuboid(b)) => {
            let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
            for axis in 0..3 {
                let t0 = (b.min[axis] - local.origin[axis]) / local.direction[axis];
                let t1 = (b.max[axis] - local.origin[axis]) / local.direction[axis];
                lo = lo.max(t0.min(t1));
                hi = hi.min(t0.max(t1));
            }
            if lo < hi {
                out.extend([lo, hi]);
            }
        }
        NodeContent::Csg(_, operands) => {
            for o in operands {
                surface_distances(o, &local, out);
            }
        }
        _ => unreachable!(),
    }
}

/// The oracle's first change of the result along the ray beyond `t = 0`,
/// with whether it enters; `None` if the distances lie too close together
/// to judge.
fn first_change(tree: &Node, ray: &Ray) -> Option<Option<(f64, bool)>> {
    let mut ts = Vec::new();
    surface_distances(tree, ray, &mut ts);
    ts.retain(|t| *t > 0.0);
    ts.sort_by(f64::total_cmp);
    if ts.first().is_some_and(|t| *t < 1e-6) || ts.windows(2).any(|w| w[1] - w[0] < 1e-6) {
        return None;
    }
    let is_in = |t: f64| inside(tree, ray.at(t));
    let mut state = is_in(ts.first().map_or(1.0, |t| t / 2.0));
    for (i, &t) in ts.iter().enumerate() {
        let beyond = ts.get(i + 1).map_or(t + 1.0, |next| (t + next) / 2.0);
        let now = is_in(beyond);
        if now != state {
            return Some(Some((t, now)));
        }
        state = now;
    }
    Some(None)
}

fn graph() -> SceneGraph {
    let camera = Camera::look_at(
        DVec3::new(0.0, 0.0, -5.0),
        DVec3::ZERO,
        DVec3::Y,
        Projection::Perspective { fov_y: 1.0 },
    )
    .unwrap();
    SceneGraph::new(camera)
}

/// Checks the trees and rays of one stream against the oracle; returns how
/// many rays it could judge and how many of them hit.
fn check_against_oracle(seed: u64, trees: usize) -> (usize, usize) {
    let g = graph();
    let mut n = Numbers(seed);
    let (mut checked, mut hits) = (0, 0);
    for _ in 0..trees {
        let tree = random_tree(&mut n, 3);
        let NodeContent::Csg(op, operands) = &tree.content else {
            continue;
        };
        let solid = Csg::new(*op, operands, &g).unwrap();
        for _ in 0..40 {
            // Half the rays start inside the trees' region.
            let origin = if n.next() < 0.5 {
                n.vector(4.0)
            } else {
                n.vector(0.8)
            };
            let ray = Ray::new(origin, n.vector(1.0));
            let Some(expected) = first_change(&tree, &ray) else {
                continue;
            };
            checked += 1;
            let actual = solid.intersect::<()>(&ray, f64::INFINITY);
            match (expected, actual) {
                (None, None) => {}
                (Some((t, entering)), Some(hit)) => {
                    hits += 1;
                    assert!(
                        (hit.t - t).abs() < 1e-9 * t.max(1.0),
                        "t {} vs oracle {t}",
                        hit.t
                    );
                    // The normal points out of the result.
                    assert_eq!(
                        hit.normal.dot(ray.direction) < 0.0,
                        entering,
                        "normal at {t}"
                    );
                    let step = 1e-6 * hit.normal;
                    assert!(inside(&tree, hit.point - step), "inside behind the normal");
                    assert!(!inside(&tree, hit.point + step), "outside in front of it");
                    // A shadow ray sees what a camera ray sees.
                    assert!(solid.occludes(&ray, f64::INFINITY));
                    assert!(!solid.occludes(&ray, t * (1.0 - 1e-6)));
                }
                (e, a) => panic!("seed {seed}: oracle {e:?}, csg {:?}", a.map(|h| h.t)),
            }
        }
    }
    (checked, hits)
}

#[test]
fn random_trees_hit_where_the_oracle_says() {
    let (checked, hits) = check_against_oracle(7, 300);
    assert!(
        checked > 3000 && hits > 1000,
        "{checked} rays checked, {hits} hits"
    );
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// Trees and rays of any stream agree with the oracle.
    #[test]
    fn any_tree_agrees_with_the_oracle(seed in proptest::prelude::any::<u64>()) {
        check_against_oracle(seed, 4);
    }
}

#[test]
fn touching_operands_leave_no_seam() {
    // A box minus a box of the same height: rays down the hole and along
    // the shared top face see no surface where the faces coincide.
    let g = graph();
    let outer = Node::shape(Primitive::Cuboid(Cuboid::new(-DVec3::ONE, DVec3::ONE)));
    let hole = Node::shape(Primitive::Cuboid(Cuboid::new(
        DVec3::new(-0.5, -1.0, -0.5),
        DVec3::new(0.5, 1.0, 0.5),
    )));
    let solid = Csg::new(CsgOp::Difference, &[outer.clone(), hole], &g).unwrap();
    for i in 0..100 {
        let x = -0.49 + 0.98 * f64::from(i) / 99.0;
        let down = Ray::new(DVec3::new(x, 3.0, 0.1), -DVec3::Y);
        assert!(
            solid.intersect::<()>(&down, f64::INFINITY).is_none(),
            "down the hole at {x}"
        );
    }
    // Two boxes side by side in a union are one box: the inner face is gone.
    let right = Node::shape(Primitive::Cuboid(Cuboid::new(
        DVec3::new(1.0, -1.0, -1.0),
        DVec3::new(3.0, 1.0, 1.0),
    )));
    let union = Csg::new(CsgOp::Union, &[outer, right], &g).unwrap();
    let inside_ray = Ray::new(DVec3::new(0.0, 0.2, 0.3), DVec3::X);
    let hit = union.intersect::<()>(&inside_ray, f64::INFINITY).unwrap();
    assert!(
        (hit.t - 3.0).abs() < 1e-12,
        "leaves at the far box's end, not at {}",
        hit.t
    );
    assert!(hit.normal.dot(DVec3::X) > 0.999);
}

#[test]
fn bounds_are_the_tightest_the_operation_allows() {
    let g = graph();
    let a = Node::shape(Primitive::Cuboid(Cuboid::new(
        DVec3::ZERO,
        DVec3::splat(2.0),
    )));
    let b = Node::shape(Primitive::Cuboid(Cuboid::new(
        DVec3::ONE,
        DVec3::splat(3.0),
    )));
    let c = Node::shape(Primitive::Cuboid(Cuboid::new(
        DVec3::splat(5.0),
        DVec3::splat(6.0),
    )));
    let bounds = |op, nodes: &[Node]| Csg::new(op, nodes, &g).unwrap().bounds().unwrap();
    let i = bounds(CsgOp::Intersection, &[a.clone(), b.clone()]);
    assert_eq!((i.min, i.max), (DVec3::ONE, DVec3::splat(2.0)));
    let d = bounds(CsgOp::Difference, &[a.clone(), b.clone()]);
    assert_eq!((d.min, d.max), (DVec3::ZERO, DVec3::splat(2.0)));
    let u = bounds(CsgOp::Union, &[a.clone(), b.clone()]);
    assert_eq!((u.min, u.max), (DVec3::ZERO, DVec3::splat(3.0)));
    assert!(bounds(CsgOp::Intersection, &[a, c]).is_empty());
}
