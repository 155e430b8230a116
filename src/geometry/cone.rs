use super::SurfaceCoords;
use super::coords::planar;
use super::solid::push_span;
use super::{Crossing, Shape, ShapeHit, Solidity, SurfacePoint};
use crate::math::{Aabb, DVec2, DVec3, Ray};

/// A cone or cylinder in its canonical space: around the z axis from `z = 0`
/// (radius `base_radius`) to `z = 1` (radius `apex_radius`), optionally closed
/// by flat disks at both ends. A scene places it with a transform that takes
/// the z axis to the line from base to apex (see [`Cone::between`]).
///
/// Scene syntax: `cylinder: { base: [0, 0, 0], apex: [0, 1, 0], radius: 1 }` and
/// `cone: { base: [0, 0, 0], base_radius: 1, apex: [0, 1, 0], apex_radius: 0 }`,
/// each with `open: true` to leave the ends open (NFF's cones are open).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Radius at `z = 0`, not negative.
    pub base_radius: f64,
    /// Radius at `z = 1`, not negative (not both zero).
    pub apex_radius: f64,
    /// Whether the ends are closed by disks.
    pub capped: bool,
}

/// Faces of a cone hit.
const SIDE: u32 = 0;
const BASE_CAP: u32 = 1;
const APEX_CAP: u32 = 2;

impl Cone {
    /// The canonical cone.
    #[must_use]
    pub fn new(base_radius: f64, apex_radius: f64, capped: bool) -> Self {
        Self {
            base_radius,
            apex_radius,
            capped,
        }
    }

    /// The transform that carries the canonical axis (z from 0 to 1) to the
    /// segment from `base` to `apex`; `None` if they coincide.
    #[must_use]
    pub fn between(base: DVec3, apex: DVec3) -> Option<crate::math::Transform> {
        use crate::math::{DMat4, Transform};
        let axis = apex - base;
        let length = axis.length();
        let z = axis.try_normalize()?;
        // Any two unit vectors completing a right-handed frame with z.
        let helper = if z.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
        let x = helper.cross(z).normalize();
        let y = z.cross(x);
        let m = DMat4::from_cols(
            x.extend(0.0),
            y.extend(0.0),
            (z * length).extend(0.0),
            base.extend(1.0),
        );
        Transform::from_matrix(m).ok()
    }

    /// The radius at height `z`.
    #[inline]
    fn radius(&self, z: f64) -> f64 {
        self.base_radius + (self.apex_radius - self.base_radius) * z
    }
}

impl Cone {
    /// Calls `visit` with the parameter and face of every point where the
    /// ray's line meets the surface (in no particular order).
    #[inline]
    fn hits(&self, ray: &Ray, mut visit: impl FnMut(f64, u32)) {
        let (o, d) = (ray.origin, ray.direction);
        let k = self.apex_radius - self.base_radius;
        let r0 = self.base_radius;
        // x² + y² = (r0 + k z)² along the ray: a t² + 2 b t + c = 0.
        let ro = r0 + k * o.z;
        let a = d.x * d.x + d.y * d.y - k * k * d.z * d.z;
        let b = o.x * d.x + o.y * d.y - ro * k * d.z;
        let c = o.x * o.x + o.y * o.y - ro * ro;
        if a.abs() > f64::EPSILON * (d.length_squared()) {
            let disc = b * b - a * c;
            if disc >= 0.0 {
                let root = disc.sqrt();
                let q = -(b + root.copysign(b));
                for t in [q / a, if q != 0.0 { c / q } else { f64::NAN }] {
                    let z = o.z + t * d.z;
                    // Within the height, and on the real cone (not its mirror
                    // image through the tip).
                    if (0.0..=1.0).contains(&z) && self.radius(z) >= 0.0 && t.is_finite() {
                        visit(t, SIDE);
                    }
                }
            }
        } else if b != 0.0 {
            let t = -c / (2.0 * b);
            let z = o.z + t * d.z;
            if (0.0..=1.0).contains(&z) {
                visit(t, SIDE);
            }
        }
        if self.capped && d.z != 0.0 {
            for (z, r, face) in [
                (0.0, self.base_radius, BASE_CAP),
                (1.0, self.apex_radius, APEX_CAP),
            ] {
                let t = (z - o.z) / d.z;
                let (x, y) = (o.x + t * d.x, o.y + t * d.y);
                if x * x + y * y <= r * r {
                    visit(t, face);
                }
            }
        }
    }
}

impl Shape for Cone {
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<ShapeHit> {
        let mut best: Option<ShapeHit> = None;
        self.hits(ray, |t, face| {
            if t > 0.0 && t < best.map_or(t_max, |h| h.t) {
                best = Some(ShapeHit::at(t, face));
            }
        });
        best
    }

    /// A closed cone is convex: its line inside runs from the first hit to
    /// the last.
    fn solidity(&self) -> Solidity {
        if self.capped {
            Solidity::Solid
        } else {
            Solidity::Surface("it is open at its ends (`open: true`), so it has no inside")
        }
    }

    fn crossings(&self, ray: &Ray, t_max: f64, out: &mut Vec<Crossing>) -> bool {
        if !self.capped {
            return false;
        }
        let mut first = ShapeHit::at(f64::INFINITY, 0);
        let mut last = ShapeHit::at(f64::NEG_INFINITY, 0);
        self.hits(ray, |t, face| {
            if t < first.t {
                first = ShapeHit::at(t, face);
            }
            if t > last.t {
                last = ShapeHit::at(t, face);
            }
        });
        push_span(first, last, t_max, out)
    }

    fn surface(&self, ray: &Ray, hit: &ShapeHit) -> SurfacePoint {
        let p = ray.at(hit.t);
        let normal = match hit.face {
            BASE_CAP => -DVec3::Z,
            APEX_CAP => DVec3::Z,
            _ => {
                let k = self.apex_radius - self.base_radius;
                DVec3::new(p.x, p.y, -k * self.radius(p.z))
            }
        };
        SurfacePoint::flat(p, normal)
    }

    fn coords(&self, _ray: &Ray, hit: &ShapeHit, at: &SurfacePoint) -> SurfaceCoords {
        let p = at.point;
        match hit.face {
            // The caps: planar over x and y.
            BASE_CAP | APEX_CAP => planar(p, at.normal.normalize()),
            _ => {
                // Around the axis from +x towards +y, and along it.
                let uv = DVec2::new(0.5 + p.y.atan2(p.x) / std::f64::consts::TAU, p.z);
                let r = self.radius(p.z).max(f64::MIN_POSITIVE);
                let density = 1.0 / (std::f64::consts::TAU * r).sqrt();
                SurfaceCoords::new(uv, DVec3::new(-p.y, p.x, 0.0), 1.0, density)
            }
        }
    }

    fn bounds(&self) -> Option<Aabb> {
        let r = self.base_radius.max(self.apex_radius);
        Some(Aabb::new(DVec3::new(-r, -r, 0.0), DVec3::new(r, r, 1.0)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cylinder_side_and_caps() {
        let cyl = Cone::new(1.0, 1.0, true);
        let side = Ray::new(DVec3::new(-5.0, 0.0, 0.5), DVec3::X);
        let hit = cyl.intersect(&side, f64::INFINITY).unwrap();
        assert!((hit.t - 4.0).abs() < 1e-12);
        assert!((cyl.surface(&side, &hit).normal.normalize() - -DVec3::X).length() < 1e-12);
        let down = Ray::new(DVec3::new(0.3, 0.2, 5.0), -DVec3::Z);
        let hit = cyl.intersect(&down, f64::INFINITY).unwrap();
        assert!((hit.t - 4.0).abs() < 1e-12);
        assert_eq!(cyl.surface(&down, &hit).normal, DVec3::Z);
        // Open, the same ray goes in at the top and meets nothing inside.
        assert!(
            Cone::new(1.0, 1.0, false)
                .intersect(&down, f64::INFINITY)
                .is_none()
        );
    }

    #[test]
    fn cone_side_normal_leans_towards_the_tip() {
        let cone = Cone::new(1.0, 0.0, false);
        let ray = Ray::new(DVec3::new(-5.0, 0.0, 0.5), DVec3::X);
        let hit = cone.intersect(&ray, f64::INFINITY).unwrap();
        assert!((hit.t - 4.5).abs() < 1e-12, "radius 0.5 at half height");
        let n = cone.surface(&ray, &hit).normal.normalize();
        let expected = DVec3::new(-1.0, 0.0, 1.0).normalize();
        assert!((n - expected).length() < 1e-12, "{n}");
        // Above the tip, the mirror cone is not part of the shape.
        assert!(
            cone.intersect(
                &Ray::new(DVec3::new(-5.0, 0.0, 1.5), DVec3::X),
                f64::INFINITY
            )
            .is_none()
        );
    }

    #[test]
    fn placed_between_two_points() {
        let t = Cone::between(DVec3::new(1.0, 2.0, 3.0), DVec3::new(1.0, 5.0, 3.0)).unwrap();
        assert!((t.apply_point(DVec3::ZERO) - DVec3::new(1.0, 2.0, 3.0)).length() < 1e-12);
        assert!((t.apply_point(DVec3::Z) - DVec3::new(1.0, 5.0, 3.0)).length() < 1e-12);
        assert!(Cone::between(DVec3::ONE, DVec3::ONE).is_none());
    }
}
