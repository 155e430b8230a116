//! What a solid adds to a surface: an inside. CSG asks a solid where along a
//! ray's line it is inside (its crossings), and combines its operands' answers.
//!
//! A solid answers with the state just after the ray's origin (inside or
//! not) and the crossings of its surface in `(0, t_max)`, nearest first,
//! entering and leaving in turn. Shapes whose inside is one interval of the
//! line (the convex ones) give it to [`push_span`]; others sort their hits
//! and give them to [`push_winding`], which keeps only the crossings where
//! the inside changes.

use super::ShapeHit;

/// Where a ray's line passes through a solid's surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// The hit, as [`super::Shape::surface`] takes it.
    pub hit: ShapeHit,
    /// Whether the ray goes into the solid here (else out of it).
    pub entering: bool,
}

/// Whether a shape bounds a volume, and so can be an operand of CSG.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solidity {
    /// It has an inside.
    Solid,
    /// It is a surface only; the text says why (for the error that names the
    /// operand).
    Surface(&'static str),
}

/// The crossings of a convex solid whose line inside is `[enter, exit]`
/// (either end may lie before the origin, or be infinite): pushes those in
/// `(0, t_max)` and returns whether the ray starts inside. A span of no
/// length (a tangent ray) is no inside at all.
#[inline]
pub(super) fn push_span(
    enter: ShapeHit,
    exit: ShapeHit,
    t_max: f64,
    out: &mut Vec<Crossing>,
) -> bool {
    // Written so that a NaN, which compares false, is no span either.
    let ahead = enter.t < exit.t && exit.t > 0.0;
    if !ahead {
        return false;
    }
    let inside = enter.t <= 0.0;
    if !inside && enter.t < t_max {
        out.push(Crossing {
            hit: enter,
            entering: true,
        });
    }
    if exit.t < t_max {
        out.push(Crossing {
            hit: exit,
            entering: false,
        });
    }
    inside
}

/// The crossings of a solid from every hit of its surface along the ray
/// beyond the origin, `hits` sorted by `t`, each with the side it passes to
/// (`true`: against the outward normal, into the solid). The inside is
/// where the winding number is not zero, counted back from beyond the last
/// hit, where the ray is outside: so the answer does not depend on which
/// way the surface is oriented, and a surface that overlaps itself counts
/// as the union of its parts. Hits of the same side closer than a billionth
/// of their distance are one hit counted twice (a ray through an edge that
/// two triangles share). Pushes the crossings in `(0, t_max)` where the
/// inside changes and returns whether the ray starts inside.
pub(super) fn push_winding(
    hits: &mut Vec<(ShapeHit, bool)>,
    t_max: f64,
    out: &mut Vec<Crossing>,
) -> bool {
    hits.dedup_by(|later, earlier| {
        later.1 == earlier.1 && later.0.t - earlier.0.t <= 1e-9 * earlier.0.t.abs()
    });
    let step = |into: bool| if into { 1i64 } else { -1 };
    let mut winding: i64 = -hits.iter().map(|h| step(h.1)).sum::<i64>();
    let start_inside = winding != 0;
    for &(hit, into) in hits.iter() {
        if hit.t >= t_max {
            break;
        }
        let was_inside = winding != 0;
        winding += step(into);
        if (winding != 0) != was_inside {
            out.push(Crossing {
                hit,
                entering: !was_inside,
            });
        }
    }
    start_inside
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{
        Cone, Cuboid, Plane, Polyhedron, Primitive, RegularSolid, Shape, Sphere,
    };
    use crate::math::{DVec3, Ray};

    type Inside = Box<dyn Fn(DVec3) -> bool>;

    /// Each solid's crossings against its own point-in-solid formula at
    /// points along random rays (from outside, from inside, tangent).
    #[test]
    fn crossings_agree_with_point_in_solid() {
        let cube = std::sync::Arc::new(crate::geometry::mesh::tests::cube_between(
            -DVec3::ONE,
            DVec3::ONE,
        ));
        let octahedron = Polyhedron::regular(RegularSolid::Octahedron);
        let planes: Vec<(DVec3, f64)> = octahedron.planes().collect();
        let cases: Vec<(Primitive, Inside)> = vec![
            (
                Primitive::Sphere(Sphere::new(DVec3::new(0.1, 0.0, 0.2), 0.9)),
                Box::new(|p: DVec3| (p - DVec3::new(0.1, 0.0, 0.2)).length() < 0.9),
            ),
            (
                Primitive::Cuboid(Cuboid::new(-DVec3::ONE, DVec3::new(1.0, 0.5, 0.7))),
                Box::new(|p: DVec3| {
                    p.cmpgt(-DVec3::ONE).all() && p.cmplt(DVec3::new(1.0, 0.5, 0.7)).all()
                }),
            ),
            (
                Primitive::Polyhedron(octahedron.clone()),
                Box::new(move |p: DVec3| planes.iter().all(|(n, d)| n.dot(p) + d < 0.0)),
            ),
            (
                Primitive::Cone(Cone::new(1.0, 0.3, true)),
                Box::new(|p: DVec3| p.z > 0.0 && p.z < 1.0 && p.x.hypot(p.y) < 1.0 - 0.7 * p.z),
            ),
            (
                Primitive::Plane(Plane::from_equation(0.3, 1.0, -0.2, 0.1)),
                Box::new(|p: DVec3| 0.3 * p.x + p.y - 0.2 * p.z + 0.1 < 0.0),
            ),
            (
                Primitive::Mesh(cube),
                Box::new(|p: DVec3| p.abs().cmplt(DVec3::ONE).all()),
            ),
        ];
        let mut seed = 0u64;
        let mut unit = || {
            seed += 1;
            (crate::sampling::mix(seed) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for (shape, inside) in &cases {
            assert_eq!(shape.solidity(), Solidity::Solid);
            for i in 0..400 {
                let scale = if i % 2 == 0 { 3.0 } else { 0.5 };
                let origin = DVec3::new(unit(), unit(), unit()) * scale;
                let ray = Ray::new(origin, DVec3::new(unit(), unit(), unit()));
                let mut out = Vec::new();
                let start = shape.crossings(&ray, f64::INFINITY, &mut out);
                let mut state = start;
                let mut from = 0.0;
                for c in out.iter().map(Some).chain([None]) {
                    let to = c.map_or(from + 10.0, |c| c.hit.t);
                    assert!(to >= from, "{shape:?}: crossings in order");
                    if to - from > 1e-6 {
                        let mid = (from + to) / 2.0;
                        assert_eq!(inside(ray.at(mid)), state, "{shape:?} ray {i} at {mid}");
                    }
                    if let Some(c) = c {
                        assert_eq!(c.entering, !state, "{shape:?}: crossings alternate");
                        state = c.entering;
                        from = c.hit.t;
                    }
                }
                assert!(
                    !state || matches!(shape, Primitive::Plane(_)),
                    "{shape:?}: ends outside"
                );
                // What lies beyond t_max is left out, the start stays.
                let mut near = Vec::new();
                assert_eq!(shape.crossings(&ray, 0.5, &mut near), start);
                assert!(near.iter().all(|c| c.hit.t < 0.5));
            }
        }
        // A tangent ray has no inside.
        let sphere = Sphere::new(DVec3::ZERO, 1.0);
        let mut out = Vec::new();
        assert!(!sphere.crossings(
            &Ray::new(DVec3::new(-3.0, 1.0, 0.0), DVec3::X),
            f64::INFINITY,
            &mut out
        ));
        assert!(out.is_empty());
    }

    fn at(t: f64) -> ShapeHit {
        ShapeHit::at(t, 0)
    }

    /// The distances and directions of crossings.
    fn listed(out: &[Crossing]) -> Vec<(f64, bool)> {
        out.iter().map(|c| (c.hit.t, c.entering)).collect()
    }

    #[test]
    fn a_span_gives_what_lies_ahead() {
        let mut out = Vec::new();
        assert!(!push_span(at(1.0), at(2.0), 10.0, &mut out));
        assert_eq!(listed(&out), [(1.0, true), (2.0, false)]);
        out.clear();
        assert!(push_span(at(-1.0), at(2.0), 10.0, &mut out));
        assert_eq!(out.len(), 1);
        out.clear();
        assert!(!push_span(at(-3.0), at(-2.0), 10.0, &mut out));
        assert!(
            !push_span(at(1.0), at(1.0), 10.0, &mut out),
            "a tangent has no inside"
        );
        assert!(!push_span(at(1.0), at(2.0), 1.5, &mut out));
        assert_eq!(out.len(), 1, "only what lies before t_max");
    }

    #[test]
    fn winding_ignores_orientation_and_double_hits() {
        let mut out = Vec::new();
        // Outward-facing: in at 1, out at 2; an edge hit counted twice at 1.
        let mut hits = vec![(at(1.0), true), (at(1.0), true), (at(2.0), false)];
        assert!(!push_winding(&mut hits, 10.0, &mut out));
        assert_eq!(listed(&out), [(1.0, true), (2.0, false)]);
        // The same solid with its triangles turned inside out.
        out.clear();
        let mut hits = vec![(at(1.0), false), (at(2.0), true)];
        assert!(!push_winding(&mut hits, 10.0, &mut out));
        assert_eq!(listed(&out), [(1.0, true), (2.0, false)]);
        // Starting inside two overlapping parts: out only when both are left.
        out.clear();
        let mut hits = vec![(at(1.0), false), (at(3.0), false)];
        assert!(push_winding(&mut hits, 10.0, &mut out));
        assert_eq!(listed(&out), [(3.0, false)]);
    }
}
