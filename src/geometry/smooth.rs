//! Smooth shading of a flat triangle: the normal interpolated from its
//! vertices, and the shadow origin lifted from the facet towards the smooth
//! surface those normals describe, so that shadows do not show the facets
//! ("shadow terminator", after Hanika 2021).

use super::{SmoothShading, SurfacePoint};
use crate::math::DVec3;

/// A point on a triangle with vertex normals.
pub(super) struct SmoothTriangle {
    /// The three corners.
    pub corners: [DVec3; 3],
    /// The normal at each corner.
    pub vertex_normals: [DVec3; 3],
    /// The point's barycentric weights of the corners.
    pub weights: [f64; 3],
    /// The point on the flat facet.
    pub point: DVec3,
    /// The facet's geometric normal, not necessarily of unit length.
    pub geometric: DVec3,
}

/// The surface at the point, seen by a ray travelling along `direction`: flat
/// where the interpolated normal vanishes.
#[inline]
pub(super) fn smooth_surface(t: SmoothTriangle, direction: DVec3) -> SurfacePoint {
    let SmoothTriangle {
        corners,
        vertex_normals,
        weights,
        point,
        geometric,
    } = t;
    let interpolated = weights[0] * vertex_normals[0]
        + weights[1] * vertex_normals[1]
        + weights[2] * vertex_normals[2];
    let Some(shading) = interpolated.try_normalize() else {
        return SurfacePoint::flat(point, geometric);
    };
    // The vertex normals decide which side is out when the winding
    // disagrees with them (common in exported models).
    let mut geometric = geometric;
    if shading.dot(geometric) < 0.0 {
        geometric = -geometric;
    }
    // Lift the point to the smooth surface: where it lies below a vertex's
    // tangent plane, move it up along that vertex's normal (weighted).
    // Normals are turned to the side the ray comes from.
    let side = if geometric.dot(direction) > 0.0 {
        -1.0
    } else {
        1.0
    };
    let mut lift = DVec3::ZERO;
    for k in 0..3 {
        let n = side * vertex_normals[k];
        let below = (point - corners[k]).dot(n).min(0.0);
        lift -= weights[k] * below * n;
    }
    SurfacePoint {
        point,
        normal: geometric,
        smooth: Some(SmoothShading {
            normal: shading,
            shadow_origin: point + lift,
        }),
        coords: super::SurfaceCoords::default(),
    }
}
