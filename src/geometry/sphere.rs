use super::SurfaceCoords;
use super::coords::longitude;
use super::solid::push_span;
use super::{Crossing, Shape, ShapeHit, Solidity, SurfacePoint};
use crate::math::{Aabb, DMat3, DVec2, DVec3, Ray, Transform};

/// A sphere `|p - center| = radius` (seed §3.3.3).
///
/// Scene syntax: `sphere: { center: [0, 1, 0], radius: 1 }` (defaults: the origin
/// and 1). An `ellipsoid: { center, radii }` is the unit sphere under a scaling
/// transform (seed §3.3.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// The centre.
    pub center: DVec3,
    /// The radius, positive.
    pub radius: f64,
}

impl Sphere {
    /// A sphere; the radius must be positive (the scene loader checks).
    #[must_use]
    pub fn new(center: DVec3, radius: f64) -> Self {
        Self { center, radius }
    }

    /// Both roots of the ray's quadratic, smaller first, if the ray meets the sphere.
    ///
    /// Solves `a t² + 2 b t + c = 0` with `a = d·d`, `b = d·f`, `c = f·f - r²`,
    /// `f = o - center`. The discriminant is formed as `a (r² - |f - (b/a) d|²)`,
    /// which does not cancel catastrophically when the ray starts far away, and the
    /// roots as `q / a` and `c / q` with `q = -(b + sign(b) sqrt(disc))`, which does
    /// not cancel when one root is tiny.
    #[inline]
    fn roots(&self, ray: &Ray) -> Option<(f64, f64)> {
        let d = ray.direction;
        let f = ray.origin - self.center;
        let a = d.length_squared();
        let b = d.dot(f);
        let c = f.length_squared() - self.radius * self.radius;
        let closest = f - (b / a) * d;
        let disc = a * (self.radius * self.radius - closest.length_squared());
        if disc < 0.0 {
            return None;
        }
        let q = -(b + disc.sqrt().copysign(b));
        if q == 0.0 {
            // b == 0 and disc == 0: the ray from the centre-plane grazes tangentially.
            return Some((0.0, 0.0));
        }
        let (t0, t1) = (q / a, c / q);
        Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
    }
}

impl Shape for Sphere {
    /// A sphere stays a sphere under a similarity (rotation, uniform scale,
    /// translation).
    fn transformed(&self, t: &Transform) -> Option<Sphere> {
        let linear = DMat3::from_mat4(*t.matrix());
        let gram = linear.transpose() * linear;
        let scale2 = gram.x_axis.x;
        let similar = gram.abs_diff_eq(DMat3::from_diagonal(DVec3::splat(scale2)), 1e-12 * scale2);
        similar.then(|| Sphere::new(t.apply_point(self.center), self.radius * scale2.sqrt()))
    }

    #[inline]
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<ShapeHit> {
        let (t0, t1) = self.roots(ray)?;
        let t = if t0 > 0.0 { t0 } else { t1 };
        (t > 0.0 && t < t_max).then_some(ShapeHit::at(t, 0))
    }

    #[inline]
    fn surface(&self, ray: &Ray, hit: &ShapeHit) -> SurfacePoint {
        let offset = ray.at(hit.t) - self.center;
        // Reproject onto the sphere: the point is then as exact as its coordinates.
        let normal = offset / offset.length();
        SurfacePoint::flat(self.center + self.radius * normal, normal)
    }

    fn coords(&self, _ray: &Ray, _hit: &ShapeHit, at: &SurfacePoint) -> SurfaceCoords {
        // Longitude and latitude (the contract's spherical mapping), the
        // tangent along the parallel, v measured along the meridian.
        let n = at.normal;
        let uv = DVec2::new(
            longitude(n.x, n.z),
            0.5 + n.y.clamp(-1.0, 1.0).asin() / std::f64::consts::PI,
        );
        let density = 1.0 / (std::f64::consts::PI * self.radius);
        SurfaceCoords::new(uv, DVec3::new(n.z, 0.0, -n.x), 1.0, density)
    }

    fn bounds(&self) -> Option<Aabb> {
        let r = DVec3::splat(self.radius);
        Some(Aabb::new(self.center - r, self.center + r))
    }

    fn solidity(&self) -> Solidity {
        Solidity::Solid
    }

    #[inline]
    fn crossings(&self, ray: &Ray, t_max: f64, out: &mut Vec<Crossing>) -> bool {
        match self.roots(ray) {
            Some((t0, t1)) => push_span(ShapeHit::at(t0, 0), ShapeHit::at(t1, 0), t_max, out),
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hit_from_outside_and_inside() {
        let s = Sphere::new(DVec3::new(0.0, 0.0, 5.0), 1.0);
        let ray = Ray::new(DVec3::ZERO, DVec3::Z);
        let hit = s.intersect(&ray, f64::INFINITY).unwrap();
        assert!((hit.t - 4.0).abs() < 1e-12);
        let surf = s.surface(&ray, &hit);
        assert!((surf.point - DVec3::new(0.0, 0.0, 4.0)).length() < 1e-12);
        assert!((surf.normal - -DVec3::Z).length() < 1e-12);

        let inside = Ray::new(DVec3::new(0.0, 0.0, 5.0), DVec3::new(0.0, 2.0, 0.0));
        let hit = s.intersect(&inside, f64::INFINITY).unwrap();
        assert!(
            (hit.t - 0.5).abs() < 1e-12,
            "unnormalised direction keeps t"
        );
        assert!((s.surface(&inside, &hit).normal - DVec3::Y).length() < 1e-12);
    }

    #[test]
    fn misses_behind_beyond_and_beside() {
        let s = Sphere::new(DVec3::new(0.0, 0.0, 5.0), 1.0);
        assert!(
            s.intersect(&Ray::new(DVec3::ZERO, -DVec3::Z), f64::INFINITY)
                .is_none()
        );
        assert!(s.intersect(&Ray::new(DVec3::ZERO, DVec3::Z), 3.9).is_none());
        assert!(
            s.intersect(
                &Ray::new(DVec3::new(1.01, 0.0, 0.0), DVec3::Z),
                f64::INFINITY
            )
            .is_none()
        );
    }

    #[test]
    fn far_away_ray_is_still_accurate() {
        // A naive discriminant loses all digits here.
        let s = Sphere::new(DVec3::ZERO, 1e-3);
        let ray = Ray::new(DVec3::new(0.0, 0.0, -1e7), DVec3::Z);
        let hit = s.intersect(&ray, f64::INFINITY).unwrap();
        assert!((hit.t - (1e7 - 1e-3)).abs() < 1e-8);
    }
}
