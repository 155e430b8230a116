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

    fn at(t: f64) -> ShapeHit {
        ShapeHit::at(t, 0)
    }

    #[test]
    fn a_span_gives_what_lies_ahead() {
        let mut out = Vec::new();
        assert!(!push_span(at(1.0), at(2.0), 10.0, &mut out));
        assert_eq!(
            out.iter()
                .map(|c| (c.hit.t, c.entering))
                .collect::<Vec<_>>(),
            [(1.0, true), (2.0, false)]
        );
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
        assert_eq!(
            out.iter()
                .map(|c| (c.hit.t, c.entering))
                .collect::<Vec<_>>(),
            [(1.0, true), (2.0, false)]
        );
        // The same solid with its triangles turned inside out.
        out.clear();
        let mut hits = vec![(at(1.0), false), (at(2.0), true)];
        assert!(!push_winding(&mut hits, 10.0, &mut out));
        assert_eq!(
            out.iter()
                .map(|c| (c.hit.t, c.entering))
                .collect::<Vec<_>>(),
            [(1.0, true), (2.0, false)]
        );
        // Starting inside two overlapping parts: out only when both are left.
        out.clear();
        let mut hits = vec![(at(1.0), false), (at(3.0), false)];
        assert!(push_winding(&mut hits, 10.0, &mut out));
        assert_eq!(
            out.iter()
                .map(|c| (c.hit.t, c.entering))
                .collect::<Vec<_>>(),
            [(3.0, false)]
        );
    }
}
