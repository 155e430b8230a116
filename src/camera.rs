//! The camera: primary rays through pixel positions (seed §2).
//!
//! Four projections: perspective (a pinhole with a vertical field of view),
//! orthographic (parallel rays), fisheye (equidistant: the angle from the view
//! axis grows linearly with the distance from the image centre, up to 360°
//! across the image's shorter side) and equirectangular (the whole sphere of
//! directions, longitude across, latitude down).
//!
//! An optional thin lens (an `aperture`, the lens diameter, and a
//! `focal_distance`) gives depth of field: every ray through a pixel passes
//! through that pixel's point at the focal distance, so points there stay sharp.
//! With an aperture of zero the camera is a pinhole.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};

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
    /// An equidistant fisheye: the angle from the view axis grows linearly with
    /// the distance from the image centre; `fov` is the angle across the
    /// image's shorter side in radians.
    Fisheye {
        /// Field of view across the image's shorter side, radians, in (0, 2π].
        fov: f64,
    },
    /// The whole sphere of directions: longitude across the image (straight
    /// ahead in the middle, positive to the right), latitude down (up at the top).
    Equirectangular,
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
    /// A fisheye field of view outside (0°, 360°].
    #[error("the fisheye camera's field of view must lie above 0 and at most 360 degrees")]
    FisheyeFieldOfView,
    /// A lens diameter that is negative or not finite.
    #[error("the camera's aperture (the lens diameter) must be zero or positive")]
    Aperture,
    /// A focal distance that is not positive and finite.
    #[error("the camera's focal distance must be positive")]
    FocalDistance,
}

/// A camera looking from `position` towards a point, with an orthonormal basis
/// and a thin lens (a pinhole while the aperture is zero).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    position: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    projection: Projection,
    /// Half the screen's height at distance 1 (perspective) or at any
    /// distance (orthographic): computed once, not per ray. 1 for the
    /// fisheye and equirectangular projections, which do not use it.
    half_height: f64,
    /// The lens diameter; 0 for a pinhole.
    aperture: f64,
    /// Distance from the eye to the plane (perspective, orthographic) or sphere
    /// (fisheye, equirectangular) of sharp focus.
    focal_distance: f64,
}

impl Camera {
    /// A camera at `position` looking at `look_at`, with `up` giving the image's
    /// upward direction (it need not be perpendicular to the view). It is a
    /// pinhole focused at `look_at`; [`Camera::with_lens`] opens the lens.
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
            Projection::Fisheye { fov } if fov > 0.0 && fov <= TAU => 1.0,
            Projection::Fisheye { .. } => return Err(CameraError::FisheyeFieldOfView),
            Projection::Equirectangular => 1.0,
        };
        Ok(Self {
            position,
            forward,
            right,
            up: right.cross(forward),
            projection,
            half_height,
            aperture: 0.0,
            // Finite and positive: try_normalize above refused the rest.
            focal_distance: view.length(),
        })
    }

    /// This camera with a thin lens of diameter `aperture` (0: a pinhole),
    /// focused at `focal_distance`, or where it is now (the distance to
    /// `look_at` unless set before) when that is `None`.
    pub fn with_lens(
        self,
        aperture: f64,
        focal_distance: Option<f64>,
    ) -> Result<Self, CameraError> {
        if !aperture.is_finite() || aperture < 0.0 {
            return Err(CameraError::Aperture);
        }
        let focal_distance = focal_distance.unwrap_or(self.focal_distance);
        if !focal_distance.is_finite() || focal_distance <= 0.0 {
            return Err(CameraError::FocalDistance);
        }
        Ok(Self {
            aperture,
            focal_distance,
            ..self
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

    /// The unit rightward direction of the image (perpendicular to the view).
    #[must_use]
    pub fn right(&self) -> DVec3 {
        self.right
    }

    /// The unit upward direction of the image (perpendicular to the view).
    #[must_use]
    pub fn up(&self) -> DVec3 {
        self.up
    }

    /// Half the screen's height at distance 1 (perspective: the tangent of
    /// half the field of view) or at any distance (orthographic); 1 for the
    /// fisheye and equirectangular projections, which do not use it.
    #[must_use]
    pub fn half_height(&self) -> f64 {
        self.half_height
    }

    /// The projection.
    #[must_use]
    pub fn projection(&self) -> Projection {
        self.projection
    }

    /// The lens diameter in world units; 0 for a pinhole.
    #[must_use]
    pub fn aperture(&self) -> f64 {
        self.aperture
    }

    /// The distance of sharp focus: measured along the view axis (perspective,
    /// orthographic) or along each ray (fisheye, equirectangular).
    #[must_use]
    pub fn focal_distance(&self) -> f64 {
        self.focal_distance
    }

    /// The pinhole ray (the lens ignored) through the image position `(x, y)`,
    /// measured in pixels from the top-left corner of an image `width` × `height`
    /// pixels: the centre of pixel `(i, j)` is `(i + 0.5, j + 0.5)`. Directions
    /// are of unit length. `None` where a fisheye would look more than 180°
    /// away from the view axis (outside its circle of directions).
    #[must_use]
    #[inline]
    pub fn ray(&self, x: f64, y: f64, width: u32, height: u32) -> Option<Ray> {
        let (w, h) = (f64::from(width), f64::from(height));
        match self.projection {
            Projection::Perspective { .. } => {
                let (sx, sy) = self.screen(x, y, w, h);
                let dir = self.forward + sx * self.right + sy * self.up;
                Some(Ray::new(self.position, dir.normalize()))
            }
            Projection::Orthographic { .. } => {
                let (sx, sy) = self.screen(x, y, w, h);
                let origin = self.position + sx * self.right + sy * self.up;
                Some(Ray::new(origin, self.forward))
            }
            Projection::Fisheye { fov } => {
                let dx = x - 0.5 * w;
                let dy = 0.5 * h - y;
                let rho = dx.hypot(dy);
                let theta = rho / (0.5 * w.min(h)) * (0.5 * fov);
                if theta > PI {
                    return None;
                }
                // The centre has no direction to turn towards.
                if rho == 0.0 {
                    return Some(Ray::new(self.position, self.forward));
                }
                let (sin, cos) = theta.sin_cos();
                let across = (dx / rho) * self.right + (dy / rho) * self.up;
                let dir = cos * self.forward + sin * across;
                Some(Ray::new(self.position, dir.normalize()))
            }
            Projection::Equirectangular => {
                let (sin_lon, cos_lon) = ((x / w - 0.5) * TAU).sin_cos();
                let (sin_lat, cos_lat) = ((0.5 - y / h) * PI).sin_cos();
                let dir =
                    cos_lat * (sin_lon * self.right + cos_lon * self.forward) + sin_lat * self.up;
                Some(Ray::new(self.position, dir.normalize()))
            }
        }
    }

    /// The ray through the image position `(x, y)` (as in [`Camera::ray`]) and
    /// the lens point that `lens`, a sample in [0, 1)², picks: it passes through
    /// the pinhole ray's point at the focal distance. With an aperture of zero
    /// this is the pinhole ray.
    #[must_use]
    #[inline]
    pub fn lens_ray(
        &self,
        x: f64,
        y: f64,
        width: u32,
        height: u32,
        lens: (f64, f64),
    ) -> Option<Ray> {
        let pinhole = self.ray(x, y, width, height)?;
        if self.aperture == 0.0 {
            return Some(pinhole);
        }
        let (a, b) = concentric_disk(lens);
        let radius = 0.5 * self.aperture;
        let (focus, lens_point) = match self.projection {
            Projection::Perspective { .. } => {
                let d = pinhole.direction;
                // The plane of focus is perpendicular to the view axis.
                let focus = self.position + d * (self.focal_distance / d.dot(self.forward));
                let offset = radius * (a * self.right + b * self.up);
                (focus, self.position + offset)
            }
            Projection::Orthographic { .. } => {
                let focus = pinhole.origin + self.focal_distance * self.forward;
                let offset = radius * (a * self.right + b * self.up);
                (focus, pinhole.origin + offset)
            }
            Projection::Fisheye { .. } | Projection::Equirectangular => {
                let d = pinhole.direction;
                // The surface of focus is a sphere; the lens faces each ray.
                let focus = self.position + self.focal_distance * d;
                let across = d.cross(self.up);
                // Near the poles the cross product loses its direction.
                let e1 = if across.length() > 1e-9 {
                    across.normalize()
                } else {
                    self.right
                };
                let e2 = e1.cross(d);
                (focus, self.position + radius * (a * e1 + b * e2))
            }
        };
        Some(Ray::new(lens_point, (focus - lens_point).normalize()))
    }

    /// Screen coordinates scaled by `half_height`: -1..1 vertically, times the
    /// aspect ratio horizontally, at distance 1 (perspective) or anywhere
    /// (orthographic).
    #[inline]
    fn screen(&self, x: f64, y: f64, w: f64, h: f64) -> (f64, f64) {
        let sx = (2.0 * x / w - 1.0) * (w / h);
        let sy = 1.0 - 2.0 * y / h;
        let half = self.half_height;
        (sx * half, sy * half)
    }
}

/// The point of the unit disk that `(u, v)` in [0, 1)² maps to under Shirley
/// and Chiu's concentric mapping, which keeps strata compact and areas equal.
fn concentric_disk((u, v): (f64, f64)) -> (f64, f64) {
    let (sx, sy) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    if sx == 0.0 && sy == 0.0 {
        return (0.0, 0.0);
    }
    // Squares around the centre map to circles; the larger coordinate is the radius.
    let (r, angle) = if sx.abs() > sy.abs() {
        (sx, FRAC_PI_4 * (sy / sx))
    } else {
        (sy, FRAC_PI_2 - FRAC_PI_4 * (sx / sy))
    };
    let (sin, cos) = angle.sin_cos();
    (r * cos, r * sin)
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
        let ray = cam.ray(50.0, 25.0, 100, 50).unwrap();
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
        let ray = cam.ray(0.0, 0.0, 2, 2).unwrap();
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
        let a = cam.ray(0.0, 0.0, 10, 10).unwrap();
        let b = cam.ray(10.0, 10.0, 10, 10).unwrap();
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

    /// A camera at the origin looking down -z with y up, so right is +x.
    fn camera(projection: Projection) -> Camera {
        Camera::look_at(DVec3::ZERO, -DVec3::Z, DVec3::Y, projection).unwrap()
    }

    /// A camera off the axes, to keep every component of the basis in play.
    fn tilted(projection: Projection) -> Camera {
        Camera::look_at(
            DVec3::new(1.5, -0.5, 3.0),
            DVec3::new(-2.0, 1.0, -4.0),
            DVec3::new(0.2, 1.0, 0.1),
            projection,
        )
        .unwrap()
    }

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-12
    }

    const ALL: [Projection; 4] = [
        Projection::Perspective { fov_y: 0.9 },
        Projection::Orthographic { view_height: 3.0 },
        Projection::Fisheye { fov: 3.5 },
        Projection::Equirectangular,
    ];

    /// Pixel positions across an image 64 × 48, corners and centre included.
    const PIXELS: [(f64, f64); 6] = [
        (32.0, 24.0),
        (0.5, 0.5),
        (63.5, 47.5),
        (10.25, 40.75),
        (50.0, 3.0),
        (32.0, 0.0),
    ];

    /// Lens samples in [0, 1)², centre and edges included.
    const LENS: [(f64, f64); 6] = [
        (0.5, 0.5),
        (0.0, 0.0),
        (0.999, 0.25),
        (0.1, 0.9),
        (0.7, 0.3),
        (0.0, 0.999),
    ];

    #[test]
    fn fisheye_fields_of_view_outside_their_range_are_refused() {
        for fov in [0.0, -1.0, TAU + 1e-9, 7.0, f64::NAN, f64::INFINITY] {
            assert_eq!(
                Camera::look_at(DVec3::ZERO, DVec3::Z, DVec3::Y, Projection::Fisheye { fov }),
                Err(CameraError::FisheyeFieldOfView),
                "{fov}"
            );
        }
        for fov in [TAU, PI, 0.1] {
            let at = Camera::look_at(DVec3::ZERO, DVec3::Z, DVec3::Y, Projection::Fisheye { fov });
            assert!(at.is_ok(), "{fov}");
        }
        assert!(
            Camera::look_at(DVec3::ZERO, DVec3::Z, DVec3::Y, Projection::Equirectangular).is_ok()
        );
    }

    #[test]
    fn lenses_outside_their_range_are_refused() {
        let cam = camera(Projection::Perspective { fov_y: 1.0 });
        for aperture in [-1.0, -1e-300, f64::NAN, f64::INFINITY] {
            assert_eq!(
                cam.with_lens(aperture, None),
                Err(CameraError::Aperture),
                "{aperture}"
            );
        }
        for focal in [0.0, -0.0, -2.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(
                cam.with_lens(0.1, Some(focal)),
                Err(CameraError::FocalDistance),
                "{focal}"
            );
        }
        let lens = cam.with_lens(0.25, Some(7.0)).unwrap();
        assert_eq!((lens.aperture(), lens.focal_distance()), (0.25, 7.0));
        // A pinhole with the default focal distance: the distance to look_at.
        let far = Camera::look_at(
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(4.0, 6.0, 3.0),
            DVec3::Z,
            Projection::Equirectangular,
        )
        .unwrap();
        assert_eq!((far.aperture(), far.focal_distance()), (0.0, 5.0));
        assert_eq!(far.with_lens(0.5, None).unwrap().focal_distance(), 5.0);
    }

    #[test]
    fn fisheye_centre_looks_forward() {
        for (w, h) in [(64, 48), (65, 47), (10, 10)] {
            let cam = tilted(Projection::Fisheye { fov: 2.0 });
            let ray = cam
                .ray(f64::from(w) / 2.0, f64::from(h) / 2.0, w, h)
                .unwrap();
            assert_eq!(ray.direction, cam.forward());
            assert_eq!(ray.origin, cam.position());
        }
    }

    #[test]
    fn fisheye_180_reaches_sideways_at_the_edges() {
        let cam = camera(Projection::Fisheye { fov: PI });
        let ray = |x, y| cam.ray(x, y, 100, 100).unwrap().direction;
        assert!(close(ray(100.0, 50.0), cam.right()));
        assert!(close(ray(0.0, 50.0), -cam.right()));
        assert!(close(ray(50.0, 0.0), cam.up()));
        assert!(close(ray(50.0, 100.0), -cam.up()));
        // Half way to the edge, diagonally: 45° off the axis, angle linear in radius.
        let off = 25.0 / 2f64.sqrt();
        let d = ray(50.0 + off, 50.0 - off);
        assert!((d.dot(cam.forward()).acos() - FRAC_PI_4).abs() < 1e-12);
        assert!((d.dot(cam.right()) - d.dot(cam.up())).abs() < 1e-12);
        assert!(d.dot(cam.right()) > 0.0);
    }

    #[test]
    fn fisheye_360_looks_backwards_at_the_edges() {
        let cam = tilted(Projection::Fisheye { fov: TAU });
        for (x, y) in [(100.0, 50.0), (0.0, 50.0), (50.0, 0.0), (50.0, 100.0)] {
            let d = cam.ray(x, y, 100, 100).unwrap().direction;
            assert!(close(d, -cam.forward()), "{x} {y}: {d}");
        }
        for (x, y) in [(0.0, 0.0), (100.0, 100.0), (99.5, 0.5), (5.0, 95.0)] {
            assert_eq!(cam.ray(x, y, 100, 100), None, "{x} {y}");
            assert_eq!(cam.lens_ray(x, y, 100, 100, (0.5, 0.5)), None);
        }
        // On a wide image the fov spans the height; the width reaches further.
        let wide = camera(Projection::Fisheye { fov: PI });
        assert!(close(
            wide.ray(100.0, 0.0, 200, 100).unwrap().direction,
            wide.up()
        ));
        assert!(close(
            wide.ray(200.0, 50.0, 200, 100).unwrap().direction,
            -wide.forward()
        ));
    }

    #[test]
    fn equirectangular_covers_the_sphere() {
        let cam = tilted(Projection::Equirectangular);
        let (w, h) = (200, 100);
        let ray = |x, y| cam.ray(x, y, w, h).unwrap();
        assert_eq!(ray(100.0, 50.0).origin, cam.position());
        assert!(close(ray(100.0, 50.0).direction, cam.forward()));
        assert!(close(ray(50.0, 50.0).direction, -cam.right()));
        assert!(close(ray(150.0, 50.0).direction, cam.right()));
        assert!(close(ray(0.0, 50.0).direction, -cam.forward()));
        assert!(close(ray(200.0, 50.0).direction, -cam.forward()));
        for x in [0.0, 37.0, 100.0, 199.0] {
            assert!(close(ray(x, 0.0).direction, cam.up()), "{x}");
            assert!(close(ray(x, 100.0).direction, -cam.up()), "{x}");
        }
    }

    #[test]
    fn directions_are_of_unit_length() {
        for projection in ALL {
            let cam = tilted(projection).with_lens(0.3, Some(2.5)).unwrap();
            for (x, y) in PIXELS {
                let ray = cam.ray(x, y, 64, 48).unwrap();
                assert!(
                    (ray.direction.length() - 1.0).abs() < 1e-15,
                    "{projection:?}"
                );
                for lens in LENS {
                    let ray = cam.lens_ray(x, y, 64, 48, lens).unwrap();
                    assert!(
                        (ray.direction.length() - 1.0).abs() < 1e-15,
                        "{projection:?}"
                    );
                }
            }
        }
    }

    /// The ray as the camera computed it before the fisheye, the equirectangular
    /// projection and the lens came, written out step by step.
    fn old_ray(cam: &Camera, x: f64, y: f64, width: u32, height: u32) -> Ray {
        let (w, h) = (f64::from(width), f64::from(height));
        let sx = (2.0 * x / w - 1.0) * (w / h);
        let sy = 1.0 - 2.0 * y / h;
        let half = cam.half_height();
        match cam.projection() {
            Projection::Perspective { .. } => {
                let dir = cam.forward() + (sx * half) * cam.right() + (sy * half) * cam.up();
                Ray::new(cam.position(), dir.normalize())
            }
            Projection::Orthographic { .. } => {
                let origin = cam.position() + (sx * half) * cam.right() + (sy * half) * cam.up();
                Ray::new(origin, cam.forward())
            }
            _ => unreachable!(),
        }
    }

    #[test]
    fn perspective_and_orthographic_rays_are_unchanged_bit_for_bit() {
        for projection in [
            Projection::Perspective { fov_y: 0.9 },
            Projection::Perspective { fov_y: 3.0 },
            Projection::Orthographic { view_height: 3.0 },
            Projection::Orthographic { view_height: 1e-3 },
        ] {
            for cam in [camera(projection), tilted(projection)] {
                for (x, y) in PIXELS {
                    for (w, h) in [(64, 48), (1, 1), (1920, 1080)] {
                        let old = old_ray(&cam, x, y, w, h);
                        let new = cam.ray(x, y, w, h).unwrap();
                        assert_eq!(
                            new.origin.to_array().map(f64::to_bits),
                            old.origin.to_array().map(f64::to_bits)
                        );
                        assert_eq!(
                            new.direction.to_array().map(f64::to_bits),
                            old.direction.to_array().map(f64::to_bits)
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn a_pinhole_lens_ray_is_the_pinhole_ray_bit_for_bit() {
        for projection in ALL {
            let cam = tilted(projection).with_lens(0.0, Some(3.0)).unwrap();
            for (x, y) in PIXELS {
                let pinhole = cam.ray(x, y, 64, 48).unwrap();
                for lens in LENS {
                    let ray = cam.lens_ray(x, y, 64, 48, lens).unwrap();
                    assert_eq!(
                        ray.origin.to_array().map(f64::to_bits),
                        pinhole.origin.to_array().map(f64::to_bits)
                    );
                    assert_eq!(
                        ray.direction.to_array().map(f64::to_bits),
                        pinhole.direction.to_array().map(f64::to_bits)
                    );
                }
            }
        }
    }

    #[test]
    fn lens_rays_meet_at_the_focus() {
        for projection in ALL {
            for focal in [None, Some(0.5), Some(12.0)] {
                let cam = tilted(projection).with_lens(0.4, focal).unwrap();
                let f = cam.focal_distance();
                for (x, y) in PIXELS {
                    let pinhole = cam.ray(x, y, 64, 48).unwrap();
                    let d = pinhole.direction;
                    let (focus, axis) = match projection {
                        Projection::Perspective { .. } => (
                            pinhole.origin + d * (f / d.dot(cam.forward())),
                            cam.forward(),
                        ),
                        Projection::Orthographic { .. } => {
                            (pinhole.origin + f * cam.forward(), cam.forward())
                        }
                        _ => (pinhole.origin + f * d, d),
                    };
                    for lens in LENS {
                        let ray = cam.lens_ray(x, y, 64, 48, lens).unwrap();
                        let to_focus = focus - ray.origin;
                        let miss = to_focus - ray.direction * to_focus.dot(ray.direction);
                        assert!(miss.length() < 1e-9, "{projection:?} {x} {y} {lens:?}");
                        assert!(to_focus.dot(ray.direction) > 0.0);
                        // The origin lies on the lens: within its radius, across the axis.
                        let offset = ray.origin - pinhole.origin;
                        assert!(offset.length() <= 0.2 + 1e-12, "{projection:?}");
                        assert!(offset.dot(axis).abs() < 1e-12, "{projection:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_lens_centre_is_the_pinhole() {
        for projection in ALL {
            let cam = tilted(projection).with_lens(0.4, Some(3.0)).unwrap();
            for (x, y) in PIXELS {
                let pinhole = cam.ray(x, y, 64, 48).unwrap();
                let ray = cam.lens_ray(x, y, 64, 48, (0.5, 0.5)).unwrap();
                assert_eq!(ray.origin, pinhole.origin);
                assert!(close(ray.direction, pinhole.direction), "{projection:?}");
            }
        }
    }

    #[test]
    fn the_concentric_mapping_fills_the_unit_disk() {
        let eps = 1e-9;
        for (sample, expected) in [
            ((0.0, 0.5), (-1.0, 0.0)),
            ((1.0 - eps, 0.5), (1.0, 0.0)),
            ((0.5, 0.0), (0.0, -1.0)),
            ((0.5, 1.0 - eps), (0.0, 1.0)),
        ] {
            let (a, b) = concentric_disk(sample);
            assert!((a.hypot(b) - 1.0).abs() < 1e-8, "{sample:?}");
            assert!((a - expected.0).abs() < 1e-8 && (b - expected.1).abs() < 1e-8);
        }
        assert_eq!(concentric_disk((0.5, 0.5)), (0.0, 0.0));
        // A grid of samples stays inside the disk and reaches every quadrant.
        let mut quadrants = [0; 4];
        for i in 0..16 {
            for j in 0..16 {
                let (u, v) = ((f64::from(i) + 0.3) / 16.0, (f64::from(j) + 0.6) / 16.0);
                let (a, b) = concentric_disk((u, v));
                assert!(a.hypot(b) < 1.0, "{u} {v}");
                quadrants[usize::from(a >= 0.0) + 2 * usize::from(b >= 0.0)] += 1;
            }
        }
        assert!(quadrants.iter().all(|&n| n > 50), "{quadrants:?}");
    }

    #[test]
    fn the_lens_faces_the_ray_in_wide_projections() {
        // At the image centre the lens basis is the camera's right and up.
        for projection in [
            Projection::Fisheye { fov: 3.0 },
            Projection::Equirectangular,
        ] {
            let cam = tilted(projection).with_lens(0.4, Some(3.0)).unwrap();
            let ray = cam
                .lens_ray(32.0, 24.0, 64, 48, (0.999_999_999, 0.5))
                .unwrap();
            assert!((ray.origin - (cam.position() + 0.2 * cam.right())).length() < 1e-9);
            let ray = cam
                .lens_ray(32.0, 24.0, 64, 48, (0.5, 0.999_999_999))
                .unwrap();
            assert!((ray.origin - (cam.position() + 0.2 * cam.up())).length() < 1e-9);
        }
        // Straight up, where the cross product with up vanishes, the lens still
        // lies across the ray.
        let cam = camera(Projection::Equirectangular)
            .with_lens(0.4, Some(3.0))
            .unwrap();
        for lens in LENS {
            let pinhole = cam.ray(17.0, 0.0, 64, 32).unwrap();
            let ray = cam.lens_ray(17.0, 0.0, 64, 32, lens).unwrap();
            let offset = ray.origin - pinhole.origin;
            assert!(offset.dot(pinhole.direction).abs() < 1e-12);
            assert!(offset.length() <= 0.2 + 1e-12);
            assert!(ray.direction.is_finite());
        }
    }
}
