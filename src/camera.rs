//! The camera: primary rays through pixel positions (seed §2).

use crate::math::{DVec3, Ray};

/// How the camera projects the scene onto the image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Rays fan out from the eye; `fov_y` is the vertical field of view in radians.
    Perspective {
        /// Vertical field of view, radians, in (0, π).
        fov_y: f64,
    },
    /// Parallel rays; `view_height` is the visible height in world units.
    Orthographic {
        /// Visible height in world units.
        view_height: f64,
    },
}

/// Why a camera cannot be set up.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CameraError {
    /// The eye is at the point it looks at.
    #[error("the camera's position equals look_at: there is no view direction")]
    NoDirection,
    /// `look_at` and `position` are so far apart that their difference overflows.
    #[error(
        "the camera's position and look_at are too far apart: their difference overflows the range of numbers"
    )]
    TooFar,
    /// The up vector is zero or parallel to the view direction.
    #[error("the camera's up vector is zero or parallel to the view direction")]
    UpParallel,
    /// A perspective field of view outside (0°, 180°).
    #[error("the camera's field of view must lie strictly between 0 and 180 degrees")]
    FieldOfView,
    /// An orthographic view height that is not positive and finite.
    #[error("the camera's view height must be positive")]
    ViewHeight,
}

/// A camera looking from `position` towards a point, with an orthonormal basis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    position: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    projection: Projection,
    /// Half the screen's height at distance 1 (perspective) or at any
    /// distance (orthographic): computed once, not per ray.
    half_height: f64,
}

impl Camera {
    /// A camera at `position` looking at `look_at`, with `up` giving the image's
    /// upward direction (it need not be perpendicular to the view).
    pub fn look_at(
        position: DVec3,
        look_at: DVec3,
        up: DVec3,
        projection: Projection,
    ) -> Result<Self, CameraError> {
        let view = look_at - position;
        if !view.is_finite() {
            return Err(CameraError::TooFar);
        }
        let forward = view.try_normalize().ok_or(CameraError::NoDirection)?;
        let right = forward.cross(up);
        // Relative test: up may have any length.
        if right.length() <= 1e-9 * up.length() || up.length() == 0.0 {
            return Err(CameraError::UpParallel);
        }
        let right = right.normalize();
        // Checked here, where every camera passes (scene files, glTF, NFF).
        let half_height = match projection {
            Projection::Perspective { fov_y } if fov_y > 0.0 && fov_y < std::f64::consts::PI => {
                (0.5 * fov_y).tan()
            }
            Projection::Perspective { .. } => return Err(CameraError::FieldOfView),
            Projection::Orthographic { view_height }
                if view_height > 0.0 && view_height.is_finite() =>
            {
                0.5 * view_height
            }
            Projection::Orthographic { .. } => return Err(CameraError::ViewHeight),
        };
        Ok(Self {
            position,
            forward,
            right,
            up: right.cross(forward),
            projection,
            half_height,
        })
    }

    /// The eye position.
    #[must_use]
    pub fn position(&self) -> DVec3 {
        self.position
    }

    /// The unit view direction.
    #[must_use]
    pub fn forward(&self) -> DVec3 {
        self.forward
    }

    /// The unit upward direction of the image (perpendicular to the view).
    #[must_use]
    pub fn up(&self) -> DVec3 {
        self.up
    }

    /// Half the screen's height at distance 1 (perspective: the tangent of
    /// half the field of view) or at any distance (orthographic).
    #[must_use]
    pub fn half_height(&self) -> f64 {
        self.half_height
    }

    /// The projection.
    #[must_use]
    pub fn projection(&self) -> Projection {
        self.projection
    }

    /// The ray through the image position `(x, y)`, measured in pixels from the
    /// top-left corner of an image `width` × `height` pixels: the centre of pixel
    /// `(i, j)` is `(i + 0.5, j + 0.5)`. Directions are of unit length.
    #[must_use]
    #[inline]
    pub fn ray(&self, x: f64, y: f64, width: u32, height: u32) -> Ray {
        let (w, h) = (f64::from(width), f64::from(height));
        // Screen coordinates: -1..1 vertically, scaled by the aspect ratio horizontally.
        let sx = (2.0 * x / w - 1.0) * (w / h);
        let sy = 1.0 - 2.0 * y / h;
        let half = self.half_height;
        match self.projection {
            Projection::Perspective { .. } => {
                let dir = self.forward + (sx * half) * self.right + (sy * half) * self.up;
                Ray::new(self.position, dir.normalize())
            }
            Projection::Orthographic { .. } => {
                let origin = self.position + (sx * half) * self.right + (sy * half) * self.up;
                Ray::new(origin, self.forward)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projections_outside_their_range_are_refused() {
        let at = |projection| Camera::look_at(DVec3::ZERO, DVec3::Z, DVec3::Y, projection);
        let pi = std::f64::consts::PI;
        for fov_y in [0.0, -0.1, pi, 7.0, f64::NAN] {
            assert_eq!(
                at(Projection::Perspective { fov_y }),
                Err(CameraError::FieldOfView),
                "{fov_y}"
            );
        }
        for view_height in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            assert_eq!(
                at(Projection::Orthographic { view_height }),
                Err(CameraError::ViewHeight),
                "{view_height}"
            );
        }
        assert!(at(Projection::Perspective { fov_y: 1.0 }).is_ok());
        assert!(at(Projection::Orthographic { view_height: 2.0 }).is_ok());
    }

    #[test]
    fn centre_pixel_looks_at_the_target() {
        let cam = Camera::look_at(
            DVec3::new(0.0, 2.0, -8.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::Y,
            Projection::Perspective { fov_y: 1.0 },
        )
        .unwrap();
        let ray = cam.ray(50.0, 25.0, 100, 50);
        let expected = (DVec3::new(0.0, 1.0, 0.0) - DVec3::new(0.0, 2.0, -8.0)).normalize();
        assert!((ray.direction - expected).length() < 1e-12);
    }

    #[test]
    fn top_left_is_up_and_left() {
        // Looking down -z with y up, right is +x (right-handed).
        let cam = Camera::look_at(
            DVec3::ZERO,
            -DVec3::Z,
            DVec3::Y,
            Projection::Perspective {
                fov_y: 90f64.to_radians(),
            },
        )
        .unwrap();
        let ray = cam.ray(0.0, 0.0, 2, 2);
        assert!(ray.direction.x < 0.0 && ray.direction.y > 0.0);
        // With a 90° vertical fov the top edge is at 45°.
        assert!((ray.direction.y / -ray.direction.z - 1.0).abs() < 1e-12);
    }

    #[test]
    fn orthographic_rays_are_parallel() {
        let cam = Camera::look_at(
            DVec3::new(0.0, 0.0, 5.0),
            DVec3::ZERO,
            DVec3::Y,
            Projection::Orthographic { view_height: 4.0 },
        )
        .unwrap();
        let a = cam.ray(0.0, 0.0, 10, 10);
        let b = cam.ray(10.0, 10.0, 10, 10);
        assert_eq!(a.direction, b.direction);
        assert!((a.origin - DVec3::new(-2.0, 2.0, 5.0)).length() < 1e-12);
        assert!((b.origin - DVec3::new(2.0, -2.0, 5.0)).length() < 1e-12);
    }

    #[test]
    fn degenerate_views_are_refused() {
        let p = Projection::Perspective { fov_y: 1.0 };
        assert_eq!(
            Camera::look_at(DVec3::ONE, DVec3::ONE, DVec3::Y, p),
            Err(CameraError::NoDirection)
        );
        assert_eq!(
            Camera::look_at(DVec3::ZERO, DVec3::Y, DVec3::Y, p),
            Err(CameraError::UpParallel)
        );
    }
}
