use super::SurfaceCoords;
use super::coords::planar;
use super::{Crossing, Shape, ShapeHit, Solidity, SurfacePoint};
use crate::math::{Aabb, DVec3, Ray, Transform};

/// The plane `n·p + d = 0` (seed §3.3.1; the seed's `Ax + By + Cz + D = 0`).
/// Its normal `n` points to the outside; the half-space `n·p + d <= 0` is inside.
///
/// Scene syntax: `plane: { normal: [0, 1, 0], point: [0, 0, 0] }` or
/// `plane: { equation: [A, B, C, D] }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// The unit normal.
    pub normal: DVec3,
    /// The offset `d`: minus the signed distance of the plane from the origin.
    pub offset: f64,
}

impl Plane {
    /// The plane through `point` with normal `normal` (any non-zero length).
    #[must_use]
    pub fn through(point: DVec3, normal: DVec3) -> Self {
        let n = within_range(normal).normalize();
        Self {
            normal: n,
            offset: -n.dot(point),
        }
    }

    /// The plane `A x + B y + C z + D = 0`; `(A, B, C)` must be non-zero.
    #[must_use]
    pub fn from_equation(a: f64, b: f64, c: f64, d: f64) -> Self {
        let raw = DVec3::new(a, b, c);
        // Scaling the equation keeps its plane and keeps the length finite.
        let (n, d) = if raw.length().is_finite() {
            (raw, d)
        } else {
            let scale = raw.abs().max_element();
            (raw / scale, d / scale)
        };
        let len = n.length();
        Self {
            normal: n / len,
            offset: d / len,
        }
    }
}

/// `v` itself, or where its length would overflow (components near 1e300),
/// `v` divided by its largest component: the same direction, a finite length.
fn within_range(v: DVec3) -> DVec3 {
    if v.length().is_finite() {
        v
    } else {
        v / v.abs().max_element()
    }
}

impl Shape for Plane {
    /// A plane stays a plane under any transform.
    fn transformed(&self, t: &Transform) -> Option<Plane> {
        let normal = t.apply_normal(self.normal);
        let point = t.apply_point(-self.offset * self.normal);
        Some(Plane::through(point, normal))
    }

    #[inline]
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<ShapeHit> {
        let denom = self.normal.dot(ray.direction);
        if denom == 0.0 {
            return None; // parallel: no contact
        }
        let t = -(self.normal.dot(ray.origin) + self.offset) / denom;
        (t > 0.0 && t < t_max).then_some(ShapeHit::at(t, 0))
    }

    #[inline]
    fn surface(&self, ray: &Ray, hit: &ShapeHit) -> SurfacePoint {
        let p = ray.at(hit.t);
        // Project back onto the plane to remove the error along the normal.
        let point = p - (self.normal.dot(p) + self.offset) * self.normal;
        SurfacePoint::flat(point, self.normal)
    }

    fn coords(&self, _ray: &Ray, _hit: &ShapeHit, at: &SurfacePoint) -> SurfaceCoords {
        planar(at.point, self.normal)
    }

    fn bounds(&self) -> Option<Aabb> {
        None
    }

    /// As a solid, the half-space below the plane (against its normal).
    fn solidity(&self) -> Solidity {
        Solidity::Solid
    }

    fn crossings(&self, ray: &Ray, t_max: f64, out: &mut Vec<Crossing>) -> bool {
        let height = self.normal.dot(ray.origin) + self.offset;
        let speed = self.normal.dot(ray.direction);
        if speed == 0.0 {
            return height <= 0.0;
        }
        let t = -height / speed;
        let entering = speed < 0.0;
        if t > 0.0 && t < t_max {
            out.push(Crossing {
                hit: ShapeHit::at(t, 0),
                entering,
            });
        }
        // Inside just after the origin: before an exit ahead, or past an
        // entry behind.
        if entering { t <= 0.0 } else { t > 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn analytic_hit() {
        let p = Plane::from_equation(0.0, 2.0, 0.0, -2.0); // y = 1
        let ray = Ray::new(DVec3::new(0.0, 5.0, 0.0), DVec3::new(1.0, -2.0, 0.0));
        let hit = p.intersect(&ray, f64::INFINITY).unwrap();
        assert!((hit.t - 2.0).abs() < 1e-12);
        let s = p.surface(&ray, &hit);
        assert!((s.point - DVec3::new(2.0, 1.0, 0.0)).length() < 1e-12);
        assert_eq!(s.normal, DVec3::Y);
    }

    #[test]
    fn parallel_and_behind_miss() {
        let p = Plane::through(DVec3::ZERO, DVec3::Y);
        assert!(
            p.intersect(&Ray::new(DVec3::Y, DVec3::X), f64::INFINITY)
                .is_none()
        );
        assert!(
            p.intersect(&Ray::new(DVec3::Y, DVec3::Y), f64::INFINITY)
                .is_none()
        );
    }
}
