//! The one place for floating-point care at surfaces (seed §3.1).
//!
//! A computed hit point is only accurate to a few units in the last place of the
//! numbers it was made from. A secondary ray that starts exactly at that point can
//! find the surface it is leaving again at a tiny `t` ("acne"). Instead of a fixed
//! epsilon, which fails for very small or very large scenes, every hit carries an
//! error bound proportional to the magnitude of the coordinates involved, and new
//! rays start that far off the surface, on the side they travel to.

use super::{Ray, max_abs};
use glam::DVec3;

/// Bound on the relative error of a computed hit point, as a multiple of the
/// magnitude of the coordinates that produced it. `f64` has a relative precision
/// of 1.1e-16; the intersection routines, the transforms between object and world
/// space and the reprojections lose a few hundred units at most, so this leaves a
/// safety margin of about 100 over the worst case while staying far below any
/// feature size a scene can express at the same scale.
pub const RELATIVE_HIT_ERROR: f64 = 1e-11;

/// The absolute error bound of a hit point `p` found along a ray from `origin`.
#[must_use]
#[inline]
pub fn hit_error(origin: DVec3, p: DVec3) -> f64 {
    RELATIVE_HIT_ERROR * (max_abs(origin) + max_abs(p)) + f64::MIN_POSITIVE
}

/// A point just off the surface at `p` (unit normal `n`, error bound `error`), on
/// the side that `direction` points to, so a ray from it along `direction` cannot
/// meet the surface it starts on.
#[must_use]
#[inline]
pub fn spawn_origin(p: DVec3, n: DVec3, error: f64, direction: DVec3) -> DVec3 {
    // Moving 2 * error along the unit normal leaves the error box around p in
    // every case (the box's half-diagonal is sqrt(3) * error).
    let offset = 2.0 * error * n;
    if n.dot(direction) >= 0.0 {
        p + offset
    } else {
        p - offset
    }
}

/// A secondary ray from the surface at `p` along `direction`.
#[must_use]
#[inline]
pub fn spawn_ray(p: DVec3, n: DVec3, error: f64, direction: DVec3) -> Ray {
    Ray::new(spawn_origin(p, n, error, direction), direction)
}

/// A ray from the surface at `p` towards `target`, scaled so that the target lies
/// at `t = 1`: a shadow ray tests `t` in (0, 1).
#[must_use]
#[inline]
pub fn spawn_ray_to(p: DVec3, n: DVec3, error: f64, target: DVec3) -> Ray {
    let origin = spawn_origin(p, n, error, target - p);
    Ray::new(origin, target - origin)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spawned_origin_is_on_the_side_of_travel() {
        let p = DVec3::new(1e4, 0.0, 0.0);
        let n = DVec3::X;
        let e = hit_error(DVec3::ZERO, p);
        assert!(spawn_origin(p, n, e, DVec3::new(1.0, 1.0, 0.0)).x > p.x);
        assert!(spawn_origin(p, n, e, DVec3::new(-1.0, 1.0, 0.0)).x < p.x);
    }

    #[test]
    fn error_bound_scales_with_the_scene() {
        let small = hit_error(DVec3::splat(1e-3), DVec3::splat(1e-3));
        let large = hit_error(DVec3::splat(1e4), DVec3::splat(1e4));
        assert!((large / small - 1e7).abs() < 1.0);
    }
}
