//! The seed's mathematics as types: rays, transforms with cached inverses, bounding
//! boxes, optics, and the one place where floating-point offset rules live.
//!
//! Conventions: right-handed coordinates with y up, column vectors (`p' = M p`),
//! angles in radians inside the library (the scene format speaks degrees), all in
//! `f64` as in the seed paper (§3.1).

mod aabb;
mod color;
mod offset;
mod optics;
mod ray;
mod transform;

pub use aabb::Aabb;
pub use color::{linear_to_srgb, srgb_to_linear};
pub use glam::{DMat3, DMat4, DVec2, DVec3};
pub use offset::{RELATIVE_HIT_ERROR, hit_error, spawn_origin, spawn_ray, spawn_ray_to};
pub use optics::{fresnel_dielectric, reflect, refract};
pub use ray::Ray;
pub use transform::{Transform, TransformError, stretch_of};

/// A linear RGB colour. Components are usually in 0..1 but may be larger (lights,
/// HDR output); arithmetic is component-wise.
pub type Rgb = DVec3;

/// `x.floor()`, without the library call that `floor` is on targets without
/// SSE4.1: patterns and texture lookups make several per point.
#[must_use]
#[inline]
pub fn floor(x: f64) -> f64 {
    // From 2^52 on every f64 is an integer already (and NaN stays NaN).
    if x.abs() < 4_503_599_627_370_496.0 {
        let truncated = x as i64 as f64;
        if truncated > x {
            truncated - 1.0
        } else {
            truncated
        }
    } else {
        x
    }
}

/// The largest absolute component of `v`: a cheap measure of a point's magnitude
/// that bounds the rounding error of arithmetic on it.
#[must_use]
#[inline]
pub fn max_abs(v: DVec3) -> f64 {
    v.abs().max_element()
}
