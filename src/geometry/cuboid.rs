use super::SurfaceCoords;
use super::solid::push_span;
use super::{Crossing, Shape, ShapeHit, Solidity, SurfacePoint};
use crate::math::{Aabb, DMat3, DVec2, DVec3, Ray, Transform};

/// A box, axis-aligned in its own space (seed §3.3.4), intersected by the slab test.
///
/// Scene syntax: `box: { min: [-1, -1, -1], max: [1, 1, 1] }` (the defaults).
/// Rotate or scale it with the node's `transform`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cuboid {
    /// The corner with the smallest coordinates.
    pub min: DVec3,
    /// The corner with the largest coordinates; above `min` on every axis.
    pub max: DVec3,
}

impl Cuboid {
    /// A box between two corners (`min < max` on every axis; the loader checks).
    #[must_use]
    pub fn new(min: DVec3, max: DVec3) -> Self {
        Self { min, max }
    }

    /// The entering and leaving parameters and the axis of each, if the ray's line
    /// meets the box. Faces are numbered `2 * axis + (0 for min, 1 for max)`.
    #[inline]
    fn slabs(&self, ray: &Ray) -> Option<(f64, u32, f64, u32)> {
        let inv = ray.direction.recip();
        let mut t_enter = f64::NEG_INFINITY;
        let mut t_exit = f64::INFINITY;
        let (mut enter_face, mut exit_face) = (0, 0);
        for axis in 0..3 {
            let (lo, hi, o, id) = (self.min[axis], self.max[axis], ray.origin[axis], inv[axis]);
            if id.is_infinite() {
                // Parallel to this slab: inside it or a miss. (Avoids 0 * inf = NaN.)
                if o < lo || o > hi {
                    return None;
                }
                continue;
            }
            let t_lo = (lo - o) * id;
            let t_hi = (hi - o) * id;
            let (near, near_face, far, far_face) = if t_lo <= t_hi {
                (t_lo, 2 * axis as u32, t_hi, 2 * axis as u32 + 1)
            } else {
                (t_hi, 2 * axis as u32 + 1, t_lo, 2 * axis as u32)
            };
            if near > t_enter {
                t_enter = near;
                enter_face = near_face;
            }
            if far < t_exit {
                t_exit = far;
                exit_face = far_face;
            }
        }
        (t_enter <= t_exit).then_some((t_enter, enter_face, t_exit, exit_face))
    }
}

impl Cuboid {
    /// Each face carries the whole texture, upright and read correctly from
    /// outside (u × v along the outward normal): the sides with v up the y
    /// axis, the top with v along -z and the bottom with v along +z, as a
    /// viewer on +z sees them when looking down or up.
    fn face_coords(&self, p: DVec3, axis: usize, on_max: bool) -> SurfaceCoords {
        // (axis of u, whether u runs down it, axis of v, whether v runs down it)
        let (ua, u_down, va, v_down) = match (axis, on_max) {
            (2, true) => (0, false, 1, false),
            (2, false) => (0, true, 1, false),
            (0, true) => (2, true, 1, false),
            (0, false) => (2, false, 1, false),
            (_, true) => (0, false, 2, true),
            (_, false) => (0, false, 2, false),
        };
        let size = self.max - self.min;
        let along = |a: usize, down: bool| {
            let f = (p[a] - self.min[a]) / size[a];
            if down { 1.0 - f } else { f }
        };
        let mut dpdu = DVec3::ZERO;
        dpdu[ua] = if u_down { -1.0 } else { 1.0 };
        let mut dpdv = DVec3::ZERO;
        dpdv[va] = if v_down { -1.0 } else { 1.0 };
        let mut normal = DVec3::ZERO;
        normal[axis] = if on_max { 1.0 } else { -1.0 };
        let sign = normal.cross(dpdu).dot(dpdv).signum();
        let density = 1.0 / (size[ua] * size[va]).sqrt();
        SurfaceCoords::new(
            DVec2::new(along(ua, u_down), along(va, v_down)),
            dpdu,
            sign,
            density,
        )
    }
}

impl Shape for Cuboid {
    /// A box stays a box under an axis-aligned scale and a translation.
    fn transformed(&self, t: &Transform) -> Option<Cuboid> {
        let linear = DMat3::from_mat4(*t.matrix());
        let diagonal = [linear.x_axis, linear.y_axis, linear.z_axis]
            .iter()
            .enumerate()
            .all(|(col, c)| (0..3).all(|row| row == col || c[row] == 0.0));
        diagonal.then(|| {
            let (p, q) = (t.apply_point(self.min), t.apply_point(self.max));
            Cuboid::new(p.min(q), p.max(q))
        })
    }

    #[inline]
    fn intersect(&self, ray: &Ray, t_max: f64) -> Option<ShapeHit> {
        let (t_enter, enter_face, t_exit, exit_face) = self.slabs(ray)?;
        let (t, face) = if t_enter > 0.0 {
            (t_enter, enter_face)
        } else {
            (t_exit, exit_face)
        };
        (t > 0.0 && t < t_max).then_some(ShapeHit::at(t, face))
    }

    #[inline]
    fn surface(&self, ray: &Ray, hit: &ShapeHit) -> SurfacePoint {
        let axis = (hit.face / 2) as usize;
        let on_max = hit.face % 2 == 1;
        let mut point = ray.at(hit.t);
        // Snap the coordinate across the face exactly onto it.
        point[axis] = if on_max {
            self.max[axis]
        } else {
            self.min[axis]
        };
        let mut normal = DVec3::ZERO;
        normal[axis] = if on_max { 1.0 } else { -1.0 };
        SurfacePoint::flat(point, normal)
    }

    fn coords(&self, _ray: &Ray, hit: &ShapeHit, at: &SurfacePoint) -> SurfaceCoords {
        self.face_coords(at.point, (hit.face / 2) as usize, hit.face % 2 == 1)
    }

    fn bounds(&self) -> Option<Aabb> {
        Some(Aabb::new(self.min, self.max))
    }

    fn solidity(&self) -> Solidity {
        Solidity::Solid
    }

    #[inline]
    fn crossings(&self, ray: &Ray, t_max: f64, out: &mut Vec<Crossing>) -> bool {
        match self.slabs(ray) {
            Some((t0, f0, t1, f1)) => {
                push_span(ShapeHit::at(t0, f0), ShapeHit::at(t1, f1), t_max, out)
            }
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Cuboid {
        Cuboid::new(-DVec3::ONE, DVec3::ONE)
    }

    #[test]
    fn hits_each_face_with_its_normal() {
        let b = unit();
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let mut origin = DVec3::splat(0.25);
                origin[axis] = 5.0 * sign;
                let mut dir = DVec3::ZERO;
                dir[axis] = -sign;
                let ray = Ray::new(origin, dir);
                let hit = b.intersect(&ray, f64::INFINITY).unwrap();
                assert!((hit.t - 4.0).abs() < 1e-12);
                let s = b.surface(&ray, &hit);
                let mut expected = DVec3::ZERO;
                expected[axis] = sign;
                assert_eq!(s.normal, expected);
                assert_eq!(s.point[axis], sign);
            }
        }
    }

    #[test]
    fn from_inside_hits_the_exit_face() {
        let b = unit();
        let ray = Ray::new(DVec3::ZERO, DVec3::new(0.0, 0.0, 0.5));
        let hit = b.intersect(&ray, f64::INFINITY).unwrap();
        assert!((hit.t - 2.0).abs() < 1e-12);
        assert_eq!(b.surface(&ray, &hit).normal, DVec3::Z);
    }

    #[test]
    fn parallel_rays_inside_and_outside_the_slab() {
        let b = unit();
        assert!(
            b.intersect(
                &Ray::new(DVec3::new(0.5, 0.5, -3.0), DVec3::Z),
                f64::INFINITY
            )
            .is_some()
        );
        assert!(
            b.intersect(
                &Ray::new(DVec3::new(1.5, 0.5, -3.0), DVec3::Z),
                f64::INFINITY
            )
            .is_none()
        );
    }

    #[test]
    fn rays_through_an_edge_do_not_leak() {
        // Aimed exactly at the edge x = 1, z = -1: it must hit, not pass between faces.
        let b = unit();
        let ray = Ray::new(DVec3::new(3.0, 0.0, -3.0), DVec3::new(-1.0, 0.0, 1.0));
        assert!(b.intersect(&ray, f64::INFINITY).is_some());
    }
}
