//! The automatic camera: a three-quarter view, from the front-right and
//! somewhat above, at the distance where a box's bounding sphere fits the
//! picture with a small margin. Used by `camera: auto` and by the scenes
//! `strahl render MODEL` makes for a model file.

use crate::camera::{Camera, Projection};
use crate::math::{Aabb, DVec3};

/// How far round from the front (+z) towards the right (+x) the camera
/// stands, in degrees: enough to show two sides of a box.
pub const AZIMUTH_DEGREES: f64 = 35.0;
/// How far above the horizontal the camera looks down, in degrees: the top
/// shows without the view becoming a plan.
pub const ELEVATION_DEGREES: f64 = 25.0;
/// The bounding sphere's radius is this much larger in the frame, so the
/// object does not touch the edges.
pub const MARGIN: f64 = 1.1;
/// The vertical field of view of the automatic camera, in degrees (the
/// camera's default).
pub const FOV_DEGREES: f64 = 60.0;

/// Where the automatic camera stands and what it looks at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Framing {
    /// The eye.
    pub position: DVec3,
    /// The centre of the bounding sphere, at the picture's centre.
    pub look_at: DVec3,
    /// The vertical field of view, in degrees.
    pub fov_degrees: f64,
}

/// The unit vector from the framed object's centre towards the camera.
#[must_use]
pub fn view_direction() -> DVec3 {
    let (azimuth, elevation) = (AZIMUTH_DEGREES.to_radians(), ELEVATION_DEGREES.to_radians());
    DVec3::new(
        azimuth.sin() * elevation.cos(),
        elevation.sin(),
        azimuth.cos() * elevation.cos(),
    )
}

/// The framing of `bounds` in a picture `aspect` (width over height) wide
/// for its height; `None` if the box is empty or not finite.
#[must_use]
pub fn frame(bounds: &Aabb, aspect: f64) -> Option<Framing> {
    if bounds.is_empty() || !bounds.min.is_finite() || !bounds.max.is_finite() {
        return None;
    }
    let center = bounds.centroid();
    let radius = bounds.size().length() / 2.0;
    // A point still gets a view: a unit sphere around it.
    let radius = if radius > 0.0 { radius } else { 1.0 };
    let half_vertical = FOV_DEGREES.to_radians() / 2.0;
    let half_horizontal = (half_vertical.tan() * aspect).atan();
    // The sphere fits the narrower of the two fields of view.
    let half = half_vertical.min(half_horizontal);
    let distance = radius * MARGIN / half.sin();
    let position = center + view_direction() * distance;
    position.is_finite().then_some(Framing {
        position,
        look_at: center,
        fov_degrees: FOV_DEGREES,
    })
}

impl Framing {
    /// The camera of this framing, upright.
    #[must_use]
    pub fn camera(&self) -> Option<Camera> {
        let projection = Projection::Perspective {
            fov_y: self.fov_degrees.to_radians(),
        };
        Camera::look_at(self.position, self.look_at, DVec3::Y, projection).ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sphere_fits_the_narrower_field_of_view() {
        let unit = Aabb::new(DVec3::splat(-1.0), DVec3::splat(1.0));
        let radius = 3f64.sqrt();
        let wide = frame(&unit, 2.0).unwrap();
        let distance = (wide.position - wide.look_at).length();
        let seen = (radius * MARGIN / distance).asin().to_degrees();
        assert!(
            (seen - 30.0).abs() < 1e-9,
            "half the vertical fov, got {seen}"
        );
        let tall = frame(&unit, 0.5).unwrap();
        let tall_distance = (tall.position - tall.look_at).length();
        assert!(
            tall_distance > distance * 1.5,
            "a tall picture stands further back"
        );
    }

    #[test]
    fn the_view_is_from_the_front_right_and_above() {
        let d = view_direction();
        assert!(d.x > 0.0 && d.y > 0.0 && d.z > d.x);
        assert!((d.length() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn an_empty_box_has_no_framing() {
        assert!(frame(&Aabb::EMPTY, 1.0).is_none());
    }
}
