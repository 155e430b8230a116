use super::SurfaceCoords;
use super::coords::planar;
use super::{Shape, ShapeHit, Solidity, SurfacePoint};
use crate::math::{Aabb, DMat3, DMat4, DVec3, Ray, Transform};

/// A flat disk, or an annulus, facing up: the points of the plane
/// `y = center.y` within `radius` of `center` and not within `inner_radius`
/// of it. Its normal is +y; it has no thickness and is seen from both sides.
/// A disk facing another way is this one under the rotation of
/// [`Disk::facing`].
///
/// Scene syntax: `disk: { center: [0, 0, 0], normal: [0, 1, 0], radius: 1,
/// inner_radius: 0 }` (those are the defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disk {
    /// The centre.
    pub center: DVec3,
    /// The outer radius, positive.
    pub radius: f64,
    /// The radius of the hole, at least 0 and below `radius`.
    pub inner_radius: f64,
}

impl Disk {
    /// A disk facing +y; the radii must satisfy `0 <= inner_radius < radius`
    /// (the scene loader checks).
    #[must_use]
    pub fn new(center: DVec3, radius: f64, inner_radius: f64) -> Self {
        Self {
            center,
            radius,
            inner_radius,
        }
    }

    /// The rotation that turns +y to `normal` (any non-zero length, even one
    /// whose length overflows), about the origin, with the other axes chosen
    /// to complete a right-handed frame; `None` for +y itself, which needs
    /// none, and for a zero or non-finite `normal`.
    #[must_use]
    pub fn facing(normal: DVec3) -> Option<Transform> {
        let scaled = normal / normal.abs().max_element();
        let y = scaled.try_normalize()?;
        if y == DVec3::Y {
            return None;
        }
        // Any unit vector off the normal's line, to build the frame from.
        let helper = if y.z.abs() < 0.9 { DVec3::Z } else { DVec3::X };
        let x = y.cross(helper).normalize();
        let z = x.cross(y);
        let m = DMat4::from_mat3(DMat3::from_cols(x, y, z));
        Transform::from_matrix(m).ok()
    }
}

impl Shape for Disk {
    /// A disk stays a disk facing +y under a similarity that keeps +y
    /// pointing up (turns about y, uniform scales, moves).
    fn transformed(&self, t: &Transform) -> Option<Disk> {
        let linear = DMat3::from_mat4(*t.matrix());
        let gram = linear.transpose() * linear;
        let scale2 = gram.x_axis.x;
        let similar = gram.abs_diff_eq(DMat3::from_diagonal(DVec3::splat(scale2)), 1e-12 * scale2);
        let up = linear.y_axis;
        let upright = up.x == 0.0 && up.z == 0.0 && up.y > 0.0;
        let scale = scale2.sqrt();
        (similar && upright).then(|| {
            Disk::new(
                t.apply_point(self.center),
                self.radius * scale,
                self.inner_radius * scale,
            )
        })
    }

    #[inline]
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<ShapeHit> {
        if ray.direction.y == 0.0 {
            return None; // edge-on: a disk has no thickness
        }
        let t = (self.center.y - ray.origin.y) / ray.direction.y;
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        let offset = ray.origin - self.center + t * ray.direction;
        let r2 = offset.x * offset.x + offset.z * offset.z;
        let inside = r2 <= self.radius * self.radius && r2 >= self.inner_radius * self.inner_radius;
        inside.then_some(ShapeHit::at(t, 0))
    }

    #[inline]
    fn surface(&self, ray: &Ray, hit: &ShapeHit) -> SurfacePoint {
        let p = ray.at(hit.t);
        // Exactly in the disk's plane.
        SurfacePoint::flat(DVec3::new(p.x, self.center.y, p.z), DVec3::Y)
    }

    fn coords(&self, _ray: &Ray, _hit: &ShapeHit, at: &SurfacePoint) -> SurfaceCoords {
        planar(at.point, DVec3::Y)
    }

    fn bounds(&self) -> Option<Aabb> {
        let r = DVec3::new(self.radius, 0.0, self.radius);
        Some(Aabb::new(self.center - r, self.center + r))
    }

    fn solidity(&self) -> Solidity {
        Solidity::Surface("a disk is flat, so it has no inside")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hit_point(d: &Disk, ray: &Ray) -> Option<DVec3> {
        d.intersect(ray, f64::INFINITY)
            .map(|h| d.surface(ray, &h).point)
    }

    #[test]
    fn analytic_hits_from_both_sides() {
        let d = Disk::new(DVec3::new(1.0, 2.0, 3.0), 2.0, 0.0);
        let down = Ray::new(DVec3::new(1.5, 7.0, 2.0), DVec3::new(0.0, -2.0, 0.0));
        let hit = d.intersect(&down, f64::INFINITY).unwrap();
        assert!((hit.t - 2.5).abs() < 1e-15);
        let s = d.surface(&down, &hit);
        assert_eq!(s.point, DVec3::new(1.5, 2.0, 2.0));
        assert_eq!(s.normal, DVec3::Y);
        // From below, slanted: the same plane, the same normal.
        let up = Ray::new(DVec3::new(0.0, 0.0, 3.0), DVec3::new(1.0, 1.0, 0.0));
        assert_eq!(hit_point(&d, &up), Some(DVec3::new(2.0, 2.0, 3.0)));
        // Behind the origin, or beyond t_max.
        assert!(d.intersect(&down, 2.5).is_none());
        let away = Ray::new(DVec3::new(1.0, 7.0, 3.0), DVec3::Y);
        assert!(d.intersect(&away, f64::INFINITY).is_none());
    }

    #[test]
    fn the_rim_and_the_hole() {
        let d = Disk::new(DVec3::ZERO, 1.0, 0.5);
        let at = |x: f64| hit_point(&d, &Ray::new(DVec3::new(x, 1.0, 0.0), -DVec3::Y));
        assert!(at(1.0).is_some(), "the rim belongs to the disk");
        assert!(at(1.0 + 1e-12).is_none());
        assert!(at(0.75).is_some());
        assert!(at(0.5).is_some(), "so does the hole's edge");
        assert!(at(0.5 - 1e-12).is_none());
        assert!(at(0.0).is_none(), "an annulus has a hole");
        assert!(
            Disk::new(DVec3::ZERO, 1.0, 0.0)
                .intersect(&Ray::new(DVec3::Y, -DVec3::Y), f64::INFINITY)
                .is_some()
        );
    }

    #[test]
    fn parallel_rays_pass() {
        let d = Disk::new(DVec3::ZERO, 1.0, 0.0);
        // In the plane itself, and beside it.
        for y in [0.0, 1e-9, -3.0] {
            let ray = Ray::new(DVec3::new(-5.0, y, 0.0), DVec3::X);
            assert!(d.intersect(&ray, f64::INFINITY).is_none());
        }
        assert_eq!(
            d.solidity(),
            Solidity::Surface("a disk is flat, so it has no inside")
        );
    }

    #[test]
    fn facing_turns_up_to_the_normal() {
        assert!(Disk::facing(DVec3::new(0.0, 3.0, 0.0)).is_none());
        assert!(Disk::facing(DVec3::ZERO).is_none());
        for n in [
            DVec3::new(0.0, -1.0, 0.0),
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(0.0, 0.0, 1e300),
            DVec3::new(-1.0, 0.0, 0.0),
        ] {
            let t = Disk::facing(n).unwrap();
            assert!(t.is_rigid());
            let up = t.apply_vector(DVec3::Y);
            let unit = (n / n.abs().max_element()).normalize();
            assert!((up - unit).length() < 1e-15, "{n}: {up}");
            assert!(t.matrix().determinant() > 0.0, "a rotation, not a mirror");
        }
    }

    #[test]
    fn baked_where_it_stays_upright() {
        let d = Disk::new(DVec3::new(1.0, 0.0, 0.0), 1.0, 0.25);
        let moved = Transform::scaling(DVec3::splat(2.0))
            .unwrap()
            .then(&Transform::rotation_y(0.4))
            .then(&Transform::translation(DVec3::new(0.0, 3.0, 0.0)));
        let baked = d.transformed(&moved).expect("upright");
        assert_eq!(baked.radius, 2.0);
        assert_eq!(baked.inner_radius, 0.5);
        assert!((baked.center - moved.apply_point(d.center)).length() < 1e-15);
        assert!(d.transformed(&Transform::rotation_x(0.1)).is_none());
        assert!(
            d.transformed(&Transform::rotation_x(std::f64::consts::PI))
                .is_none()
        );
        assert!(
            d.transformed(&Transform::scaling(DVec3::new(1.0, 2.0, 1.0)).unwrap())
                .is_none()
        );
    }
}
