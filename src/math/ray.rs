use glam::DVec3;

/// A half-line `R(t) = origin + t * direction` for `t >= 0` (seed §3.3).
///
/// The direction is not required to be of unit length: rays taken into an
/// object's space by an affine transform keep their parameter `t`, so hits found
/// there compare directly with hits found in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: DVec3,
    /// The direction of travel; any non-zero length.
    pub direction: DVec3,
}

impl Ray {
    /// A ray from `origin` along `direction`.
    #[must_use]
    #[inline]
    pub fn new(origin: DVec3, direction: DVec3) -> Self {
        Self { origin, direction }
    }

    /// The point at parameter `t`.
    ///
    /// ```
    /// use strahl::math::{DVec3, Ray};
    /// let ray = Ray::new(DVec3::ZERO, DVec3::new(0.0, 0.0, 2.0));
    /// assert_eq!(ray.at(1.5), DVec3::new(0.0, 0.0, 3.0));
    /// ```
    #[must_use]
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + t * self.direction
    }
}
