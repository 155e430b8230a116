use super::SurfaceCoords;
use super::coords::longitude;
use super::{Crossing, Shape, ShapeHit, Solidity, SurfacePoint};
use crate::math::{Aabb, DVec2, DVec3, Ray};

/// A torus around the y axis: the points at distance `minor_radius` from the
/// circle of radius `major_radius` in the xz plane, centred at the origin (as
/// POV-Ray's `torus`). The tube must stay clear of the axis (`minor_radius <
/// major_radius`), so the surface is smooth everywhere.
///
/// Scene syntax: `torus: { major_radius: 1, minor_radius: 0.25 }` (those are
/// the defaults); a transform moves it.
///
/// A ray meets a torus where a quartic in `t` vanishes. Closed formulas for
/// its roots (Ferrari's) lose most of their digits for rays that graze the
/// tube or start far away, which shows as speckles and holes. Here the ray is
/// first cut to the torus's box and its origin moved there (so a far camera
/// costs no digits), lengths are measured in major radii, and the quartic's
/// roots are found one by one on the stretches where it rises or falls
/// (between the roots of its derivative, found the same way from the roots of
/// the second derivative): each holds at most one root, which Newton's method
/// with a bisection fallback finds on the torus's exact signed distance. A
/// root is kept only where that distance changes sign, so a tangent touch is
/// no crossing and every crossing is known to enter or leave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Torus {
    /// The radius of the tube's centre circle, positive.
    pub major_radius: f64,
    /// The radius of the tube, positive and below `major_radius`.
    pub minor_radius: f64,
}

/// How far the cut box stands off the torus, in major radii: far more than
/// the error of the signed distance (about 1e-15), so that the box's entry
/// point is known to lie outside.
const BOX_MARGIN: f64 = 1e-10;

/// The most steps of one root search. Bisection alone halves a bracket of a
/// few major radii to the last bit in about 60.
const MAX_STEPS: usize = 100;

/// The part of a ray's line that passes through the torus's box, in the
/// torus's units (its major radius is 1): the point `origin + u direction`
/// is at the ray's `t = t_start + u * t_per_unit`, for `u` in `[0, length]`.
struct Span {
    origin: DVec3,
    /// Of unit length.
    direction: DVec3,
    length: f64,
    t_start: f64,
    t_per_unit: f64,
    /// Whether the ray starts inside the box, so that `origin` is its own.
    from_origin: bool,
}

impl Torus {
    /// A torus; the radii must be positive and `minor_radius < major_radius`
    /// (the scene loader checks).
    #[must_use]
    pub fn new(major_radius: f64, minor_radius: f64) -> Self {
        Self {
            major_radius,
            minor_radius,
        }
    }

    /// The tube's radius in major radii.
    #[inline]
    fn ratio(&self) -> f64 {
        self.minor_radius / self.major_radius
    }

    /// Whether the point `p` (in the torus's units) lies inside the tube:
    /// `(sqrt(x² + z²) - 1)² + y² < ratio²`, as a signed distance.
    #[inline]
    fn inside(&self, p: DVec3) -> bool {
        tube_distance(p, DVec3::ZERO, self.ratio()).0 < 0.0
    }

    /// The part of `ray` within `(0, t_max)` that crosses the torus's box
    /// (slightly enlarged), if any.
    #[inline]
    fn span(&self, ray: &Ray, t_max: f64) -> Option<Span> {
        let scale = 1.0 / self.major_radius;
        let o = ray.origin * scale;
        let d = ray.direction * scale;
        let ratio = self.ratio();
        let half = DVec3::new(1.0 + ratio, ratio, 1.0 + ratio) + DVec3::splat(BOX_MARGIN);
        let (mut near, mut far) = (f64::NEG_INFINITY, f64::INFINITY);
        for axis in 0..3 {
            let (o, d, h) = (o[axis], d[axis], half[axis]);
            if d == 0.0 {
                if o.abs() > h {
                    return None;
                }
                continue;
            }
            let (a, b) = ((-h - o) / d, (h - o) / d);
            let (a, b) = if a <= b { (a, b) } else { (b, a) };
            near = near.max(a);
            far = far.min(b);
        }
        let from_origin = near <= 0.0;
        let t_start = near.max(0.0);
        let t_end = far.min(t_max);
        let per_t = d.length();
        // Compared so that a NaN (from a broken ray) makes no span.
        let usable = t_start < t_end && per_t > 0.0 && per_t.is_finite();
        if !usable {
            return None;
        }
        Some(Span {
            origin: if from_origin { o } else { o + t_start * d },
            direction: d / per_t,
            length: (t_end - t_start) * per_t,
            t_start,
            t_per_unit: 1.0 / per_t,
            from_origin,
        })
    }

    /// Walks the span from its start, calling `visit(u, into)` at each point
    /// where the ray passes into (`into`) or out of the tube, in order, until
    /// `visit` returns `true`. Returns whether the span starts inside.
    fn walk(&self, span: &Span, mut visit: impl FnMut(f64, bool) -> bool) -> bool {
        let ratio = self.ratio();
        let (o, e) = (span.origin, span.direction);
        let distance = |u: f64| tube_distance(o + u * e, e, ratio);
        let start_inside = span.from_origin && distance(0.0).0 < 0.0;

        // The quartic along the span (e of unit length):
        // f(u) = (u² + 2bu + k)² - 4((ex² + ez²)u² + 2(ox ex + oz ez)u + ox² + oz²),
        // f'(u) = 4u³ + 12b u² + 2 a2 u + a1, f''(u) = 12u² + 24b u + 2 a2.
        let b = o.dot(e);
        let k = o.length_squared() + 1.0 - ratio * ratio;
        let a2 = 4.0 * b * b + 2.0 * k - 4.0 * (e.x * e.x + e.z * e.z);
        let a1 = 4.0 * b * k - 8.0 * (o.x * e.x + o.z * e.z);
        let slope = |u: f64| {
            (
                ((4.0 * u + 12.0 * b) * u + 2.0 * a2) * u + a1,
                (12.0 * u + 24.0 * b) * u + 2.0 * a2,
            )
        };

        // The stretches between the roots of f'' hold at most one root of f'
        // each; those roots split the span where f rises or falls.
        let mut bends = [f64::INFINITY; 2];
        let disc = b * b - a2 / 6.0;
        if disc > 0.0 {
            let q = -(b + disc.sqrt().copysign(b));
            bends = [q, if q != 0.0 { (a2 / 6.0) / q } else { q }];
            if bends[0] > bends[1] {
                bends.swap(0, 1);
            }
        }
        let mut inside = start_inside;
        let mut from = 0.0;
        // Checks the monotonic stretch from `from` to `to`: a change of side
        // there is one crossing.
        let mut stretch = |from: f64, to: f64, inside: &mut bool| -> bool {
            let now_inside = distance(to).0 < 0.0;
            if now_inside == *inside {
                return false;
            }
            let u = solve(from, to, *inside, &distance);
            *inside = now_inside;
            visit(u, now_inside)
        };
        let mut piece_start = 0.0;
        for piece_end in bends
            .into_iter()
            .filter(|&u| u > 0.0 && u < span.length)
            .chain(std::iter::once(span.length))
        {
            let (s0, s1) = (slope(piece_start).0, slope(piece_end).0);
            if (s0 < 0.0) != (s1 < 0.0) {
                let turn = solve(piece_start, piece_end, s0 < 0.0, &slope);
                if stretch(from, turn, &mut inside) {
                    return start_inside;
                }
                from = turn;
            }
            piece_start = piece_end;
        }
        stretch(from, span.length, &mut inside);
        start_inside
    }
}

/// The signed distance from `p` to the surface of the tube of radius `ratio`
/// around the unit circle in the xz plane (negative inside), and its rate of
/// change along `e`. It is exact (a point's distance to the circle less the
/// tube's radius), which makes it the best function to find roots on: its
/// error is a few units in the last place of the coordinates, and its slope
/// is the cosine between `e` and the normal.
#[inline]
fn tube_distance(p: DVec3, e: DVec3, ratio: f64) -> (f64, f64) {
    let rho = (p.x * p.x + p.z * p.z).sqrt();
    let radial = rho - 1.0;
    let to_circle = (radial * radial + p.y * p.y).sqrt();
    // NaN on the axis or on the circle itself, where the slope has no value
    // and the search bisects instead.
    let along_rho = (p.x * e.x + p.z * e.z) / rho;
    (
        to_circle - ratio,
        (radial * along_rho + p.y * e.y) / to_circle,
    )
}

/// The point in `[lo, hi]` where `f` changes sign, given that `f(lo) < 0` is
/// `lo_negative` and `f(hi) < 0` is not, `f` returning its value and slope:
/// Newton's method, with a bisection wherever a step would leave the bracket
/// or the bracket does not halve in two steps.
#[inline]
fn solve(mut lo: f64, mut hi: f64, lo_negative: bool, f: &impl Fn(f64) -> (f64, f64)) -> f64 {
    let mut x = 0.5 * (lo + hi);
    let mut widths = [hi - lo; 2];
    for _ in 0..MAX_STEPS {
        let (value, slope) = f(x);
        if value == 0.0 {
            return x;
        }
        if (value < 0.0) == lo_negative {
            lo = x;
        } else {
            hi = x;
        }
        let width = hi - lo;
        let tolerance = 2.0 * f64::EPSILON * (x.abs() + 1.0);
        if width <= tolerance {
            return x;
        }
        let newton = x - value / slope;
        if newton > lo && newton < hi && width <= 0.5 * widths[0] {
            if (newton - x).abs() <= tolerance {
                return newton;
            }
            x = newton;
        } else {
            x = lo + 0.5 * width;
        }
        widths = [widths[1], width];
    }
    x
}

impl Shape for Torus {
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<ShapeHit> {
        let span = self.span(ray, t_max)?;
        let mut found = None;
        self.walk(&span, |u, _| {
            let t = span.t_start + u * span.t_per_unit;
            if t > 0.0 && t < t_max {
                found = Some(ShapeHit::at(t, 0));
                return true;
            }
            false
        });
        found
    }

    fn surface(&self, ray: &Ray, hit: &ShapeHit) -> SurfacePoint {
        let p = ray.at(hit.t);
        // Back onto the surface: the nearest point of the tube's centre
        // circle, and from it the tube's radius along the normal.
        let rho = (p.x * p.x + p.z * p.z).sqrt();
        if rho == 0.0 {
            return SurfacePoint::flat(p, DVec3::Y);
        }
        let centre = DVec3::new(p.x, 0.0, p.z) * (self.major_radius / rho);
        let out = p - centre;
        let length = out.length();
        if length == 0.0 {
            return SurfacePoint::flat(p, DVec3::Y);
        }
        let normal = out / length;
        SurfacePoint::flat(centre + self.minor_radius * normal, normal)
    }

    fn coords(&self, _ray: &Ray, _hit: &ShapeHit, at: &SurfacePoint) -> SurfaceCoords {
        // Around the y axis, and around the tube from its outer equator.
        let (p, n) = (at.point, at.normal);
        let outward = DVec3::new(p.x, 0.0, p.z).normalize_or_zero().dot(n);
        let uv = DVec2::new(
            longitude(p.x, p.z),
            0.5 + n.y.atan2(outward) / std::f64::consts::TAU,
        );
        let density =
            1.0 / (std::f64::consts::TAU * (self.major_radius * self.minor_radius).sqrt());
        SurfaceCoords::new(uv, DVec3::new(p.z, 0.0, -p.x), 1.0, density)
    }

    fn bounds(&self) -> Option<Aabb> {
        let (big, small) = (self.major_radius, self.minor_radius);
        let half = DVec3::new(big + small, small, big + small);
        Some(Aabb::new(-half, half))
    }

    fn solidity(&self) -> Solidity {
        Solidity::Solid
    }

    /// The inside changes wherever the signed distance changes sign, and
    /// the start is decided by the same distance at the origin, so entering
    /// and leaving alternate by construction.
    fn crossings(&self, ray: &Ray, t_max: f64, out: &mut Vec<Crossing>) -> bool {
        let Some(span) = self.span(ray, t_max) else {
            // Outside the box, or the whole box lies behind the origin (then
            // so does the torus), or beyond t_max: only the origin counts.
            return self.inside(ray.origin * (1.0 / self.major_radius));
        };
        let mut start_inside = None;
        let walked = self.walk(&span, |u, into| {
            let t = span.t_start + u * span.t_per_unit;
            if t <= 0.0 {
                // A crossing at the origin itself: the ray starts on its far side.
                start_inside = Some(into);
            } else if t < t_max {
                out.push(Crossing {
                    hit: ShapeHit::at(t, 0),
                    entering: into,
                });
            }
            false
        });
        start_inside.unwrap_or(walked)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::mix;

    /// A number in [0, 1) from a hash of `i` and `salt`.
    fn unit(i: u64, salt: u64) -> f64 {
        (mix(i.wrapping_mul(0x9e37_79b9).wrapping_add(salt)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A direction uniformly on the sphere.
    fn direction(i: u64, salt: u64) -> DVec3 {
        let z = 2.0 * unit(i, salt) - 1.0;
        let phi = std::f64::consts::TAU * unit(i, salt + 1);
        let s = (1.0 - z * z).sqrt();
        DVec3::new(s * phi.cos(), s * phi.sin(), z)
    }

    /// The point of the surface at angle `theta` around the y axis and `phi`
    /// around the tube, and the outward normal there.
    fn on_surface(t: &Torus, theta: f64, phi: f64) -> (DVec3, DVec3) {
        let n = DVec3::new(phi.cos() * theta.cos(), phi.sin(), phi.cos() * theta.sin());
        let centre = DVec3::new(theta.cos(), 0.0, theta.sin()) * t.major_radius;
        (centre + t.minor_radius * n, n)
    }

    /// The exact signed distance to the torus, in its own units.
    fn sdf(t: &Torus, p: DVec3) -> f64 {
        let rho = (p.x * p.x + p.z * p.z).sqrt();
        (rho - t.major_radius).hypot(p.y) - t.minor_radius
    }

    /// The oracle for the first crossing of a unit-direction ray: sphere
    /// tracing on the exact distance, which cannot step over the surface.
    /// `Err` where it crawls (along a grazing stretch) without deciding.
    fn traced(t: &Torus, origin: DVec3, w: DVec3, t_max: f64) -> Result<Option<f64>, ()> {
        let side = sdf(t, origin).signum();
        let mut s = 0.0;
        for _ in 0..200_000 {
            let d = side * sdf(t, origin + s * w);
            if d < 1e-12 * t.major_radius {
                return Ok(Some(s));
            }
            s += d;
            if s > t_max {
                return Ok(None);
            }
        }
        Err(())
    }

    fn tori() -> [Torus; 4] {
        [
            Torus::new(1.0, 0.25),
            Torus::new(3.7, 1.9),
            Torus::new(1.0, 1e-3),
            Torus::new(2e-4, 5e-5),
        ]
    }

    /// Rays from `distance` major radii aimed at points of the surface must
    /// hit there, with the surface's normal, wherever the point is visible.
    fn aimed_rays_hit_where_aimed(distance: f64, tolerance: f64) {
        for torus in tori() {
            let big = torus.major_radius;
            let mut checked = 0;
            for i in 0..600 {
                let theta = std::f64::consts::TAU * unit(i, 1);
                let phi = std::f64::consts::TAU * unit(i, 2);
                let (p, n) = on_surface(&torus, theta, phi);
                let mut w = direction(i, 3);
                if w.dot(n) > 0.0 {
                    w = -w;
                }
                let origin = p - distance * big * w;
                // Only where the point is the first thing the ray meets.
                let Ok(Some(s)) = traced(&torus, origin, w, 2.0 * distance * big) else {
                    continue;
                };
                if (origin + s * w - p).length() > 1e-6 * big || w.dot(n) > -0.05 {
                    continue;
                }
                let ray = Ray::new(origin, w * 0.5);
                let hit = torus
                    .intersect(&ray, f64::INFINITY)
                    .unwrap_or_else(|| panic!("{torus:?} ray {i} at {p} missed"));
                let surface = torus.surface(&ray, &hit);
                assert!(
                    (surface.point - p).length() <= tolerance * big,
                    "{torus:?} ray {i}: {} from {p}",
                    (surface.point - p).length()
                );
                assert!(
                    (ray.at(hit.t) - p).length() <= tolerance * big,
                    "{torus:?} ray {i}: t {}",
                    hit.t
                );
                // The normal turns by the point's error over the tube's radius.
                let turn = (surface.normal - n).length();
                assert!(
                    turn < 10.0 * tolerance * big / torus.minor_radius,
                    "{torus:?} ray {i}: normal off by {turn}"
                );
                checked += 1;
            }
            assert!(checked > 200, "{torus:?}: only {checked} visible points");
        }
    }

    #[test]
    fn rays_aimed_at_the_surface_hit_there() {
        aimed_rays_hit_where_aimed(3.0, 1e-12);
    }

    #[test]
    fn a_far_camera_hits_as_exactly() {
        // Ten thousand major radii away the ray's own rounding is about 1e-12
        // of the distance; the hit loses nothing more.
        aimed_rays_hit_where_aimed(1e4, 1e-9);
    }

    #[test]
    fn rays_from_inside_the_tube_find_the_wall() {
        for torus in tori() {
            let (big, small) = (torus.major_radius, torus.minor_radius);
            let mut checked = 0;
            for i in 0..500 {
                let theta = std::f64::consts::TAU * unit(i, 4);
                let phi = std::f64::consts::TAU * unit(i, 5);
                let depth = small * unit(i, 6).sqrt() * 0.999;
                let n = DVec3::new(phi.cos() * theta.cos(), phi.sin(), phi.cos() * theta.sin());
                let origin = DVec3::new(theta.cos(), 0.0, theta.sin()) * big + depth * n;
                let w = direction(i, 7);
                let ray = Ray::new(origin, w);
                let hit = torus.intersect(&ray, f64::INFINITY).expect("a way out");
                // The normal points out of the tube: along the ray, as it leaves.
                assert!(torus.surface(&ray, &hit).normal.dot(w) > 0.0);
                let mut out = Vec::new();
                assert!(torus.crossings(&ray, f64::INFINITY, &mut out));
                assert!(!out[0].entering && out[0].hit.t == hit.t);
                let Ok(Some(expected)) = traced(&torus, origin, w, 10.0 * big) else {
                    continue;
                };
                assert!(
                    (hit.t - expected).abs() < 1e-9 * big,
                    "{torus:?} ray {i}: {} vs {expected}",
                    hit.t
                );
                checked += 1;
            }
            assert!(checked > 400, "{torus:?}: {checked}");
        }
    }

    #[test]
    fn grazing_rays_neither_leak_nor_speckle() {
        // A line tangent to the surface at p, moved off it along the normal
        // by `offset`, passes the point p + offset n, whose signed distance
        // is `offset` exactly: inside or outside the tube by a hair. The
        // crossings must say which, and lie on the surface.
        for torus in tori() {
            let big = torus.major_radius;
            for i in 0..400 {
                let theta = std::f64::consts::TAU * unit(i, 8);
                let phi = std::f64::consts::TAU * unit(i, 9);
                let (p, n) = on_surface(&torus, theta, phi);
                // A direction in the tangent plane.
                let w = n.cross(direction(i, 10)).normalize();
                for offset in [-1e-7, -1e-9, 1e-9, 1e-7] {
                    let probe = p + offset * big * n;
                    let origin = probe - 2.0 * big * w;
                    let ray = Ray::new(origin, w);
                    let mut out = Vec::new();
                    let start = torus.crossings(&ray, f64::INFINITY, &mut out);
                    let passed = out.iter().filter(|c| c.hit.t < 2.0 * big).count();
                    let inside = start != (passed % 2 == 1);
                    assert_eq!(
                        inside,
                        offset < 0.0,
                        "{torus:?} ray {i} offset {offset}: {out:?}"
                    );
                    for c in &out {
                        let on = sdf(&torus, ray.at(c.hit.t));
                        assert!(on.abs() < 1e-12 * big, "{torus:?}: {on} off the surface");
                    }
                    let first = torus.intersect(&ray, f64::INFINITY).map(|h| h.t);
                    assert_eq!(first, out.first().map(|c| c.hit.t));
                }
            }
        }
    }

    #[test]
    fn crossings_agree_with_a_point_test_along_the_ray() {
        for torus in tori() {
            let big = torus.major_radius;
            for i in 0..300 {
                // Rays from around and inside the torus's box, through it.
                let origin = (DVec3::new(unit(i, 11), unit(i, 12), unit(i, 13)) * 2.0 - DVec3::ONE)
                    * DVec3::new(2.0, 0.5, 2.0)
                    * big;
                let target = (DVec3::new(unit(i, 14), unit(i, 15), unit(i, 16)) * 2.0 - DVec3::ONE)
                    * DVec3::new(1.0, torus.minor_radius / big, 1.0)
                    * big;
                let ray = Ray::new(origin, (target - origin) * 0.3);
                let t_max = if i % 3 == 0 { 2.0 } else { f64::INFINITY };
                let mut out = Vec::new();
                let start = torus.crossings(&ray, t_max, &mut out);
                let mut inside = start;
                for c in &out {
                    assert_ne!(c.entering, inside, "{torus:?} ray {i}: {out:?}");
                    assert!(c.hit.t > 0.0 && c.hit.t < t_max);
                    inside = c.entering;
                }
                assert!(out.windows(2).all(|w| w[0].hit.t < w[1].hit.t));
                // The first crossing is the nearest hit.
                assert_eq!(
                    torus.intersect(&ray, t_max).map(|h| h.t),
                    out.first().map(|c| c.hit.t)
                );
                let end = if t_max.is_finite() { t_max } else { 12.0 };
                for step in 0..4000 {
                    let t = end * (f64::from(step) + 0.5) / 4000.0;
                    if out.iter().any(|c| (c.hit.t - t).abs() < 1e-7) {
                        continue;
                    }
                    let passed = out.iter().filter(|c| c.hit.t < t).count();
                    let claimed = if passed % 2 == 0 { start } else { !start };
                    assert_eq!(
                        claimed,
                        sdf(&torus, ray.at(t)) < 0.0,
                        "{torus:?} ray {i} at t = {t}: {out:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn through_the_hole_and_along_the_axis() {
        let torus = Torus::new(1.0, 0.25);
        // Down the axis: nothing.
        let down = Ray::new(DVec3::new(0.0, 5.0, 0.0), -DVec3::Y);
        assert!(torus.intersect(&down, f64::INFINITY).is_none());
        // Along x through the middle: four walls, at 5 ∓ 1.25 and 5 ∓ 0.75.
        let across = Ray::new(DVec3::new(-5.0, 0.0, 0.0), DVec3::X);
        let mut out = Vec::new();
        assert!(!torus.crossings(&across, f64::INFINITY, &mut out));
        let ts: Vec<f64> = out.iter().map(|c| c.hit.t).collect();
        for (t, want) in ts.iter().zip([3.75, 4.25, 5.75, 6.25]) {
            assert!((t - want).abs() < 1e-14, "{ts:?}");
        }
        assert_eq!(
            out.iter().map(|c| c.entering).collect::<Vec<_>>(),
            [true, false, true, false]
        );
        let hit = torus.intersect(&across, f64::INFINITY).unwrap();
        assert_eq!(torus.surface(&across, &hit).normal, -DVec3::X);
        // Tangent to the top: a touch, not a crossing.
        let top = Ray::new(DVec3::new(-5.0, 0.25, 1.0), DVec3::X);
        let mut out = Vec::new();
        torus.crossings(&top, f64::INFINITY, &mut out);
        assert!(out.len() % 2 == 0);
        // Straight down onto the top circle, starting outside the box.
        let onto = Ray::new(DVec3::new(1.0, 3.0, 0.0), -DVec3::Y);
        let hit = torus.intersect(&onto, f64::INFINITY).unwrap();
        assert!((hit.t - 2.75).abs() < 1e-14, "{}", hit.t);
        // Beyond t_max, behind the origin: nothing.
        assert!(torus.intersect(&across, 3.7).is_none());
        let away = Ray::new(DVec3::new(-5.0, 0.0, 0.0), -DVec3::X);
        assert!(torus.intersect(&away, f64::INFINITY).is_none());
        assert!(!torus.crossings(&away, f64::INFINITY, &mut Vec::new()));
    }

    #[test]
    fn bounds_hug_the_torus() {
        let b = Torus::new(2.0, 0.5).bounds().unwrap();
        assert_eq!(b.min, DVec3::new(-2.5, -0.5, -2.5));
        assert_eq!(b.max, DVec3::new(2.5, 0.5, 2.5));
    }
}
