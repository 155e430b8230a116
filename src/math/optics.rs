//! Reflection, refraction and the Fresnel reflectance of a dielectric boundary.

use glam::DVec3;

/// Mirrors the incoming direction `d` about the unit normal `n`:
/// `d - 2 (d·n) n`. Works for either side of the surface.
///
/// (The seed's `r(n, v) = 2 (n·v) n - v` reflects a vector pointing *away* from the
/// surface; `reflect(-v, n) == r(n, v)`.)
#[must_use]
#[inline]
pub fn reflect(d: DVec3, n: DVec3) -> DVec3 {
    d - 2.0 * d.dot(n) * n
}

/// Bends the unit direction `d` through a surface with unit normal `n` facing
/// against `d` (`d·n <= 0`), where `eta` is the ratio of the refractive index on
/// the incoming side to the one on the outgoing side (Snell's law).
///
/// Returns `None` under total internal reflection.
///
/// ```
/// use strahl::math::{refract, DVec3};
/// let n = DVec3::Y;
/// // Straight on, the direction is unchanged.
/// assert_eq!(refract(-DVec3::Y, n, 1.0 / 1.5), Some(-DVec3::Y));
/// // Grazing from glass into air is totally reflected.
/// let grazing = DVec3::new(0.9, -(1.0f64 - 0.81).sqrt(), 0.0);
/// assert_eq!(refract(grazing, n, 1.5), None);
/// ```
#[must_use]
pub fn refract(d: DVec3, n: DVec3, eta: f64) -> Option<DVec3> {
    let cos_i = -d.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t > 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(eta * d + (eta * cos_i - cos_t) * n)
}

/// The unpolarised Fresnel reflectance of a dielectric boundary, for light
/// arriving at cosine `cos_i` (to the normal, in 0..1) from a medium of index
/// `eta_i` into one of index `eta_t`. Total internal reflection gives 1.
///
/// ```
/// use strahl::math::fresnel_dielectric;
/// // Glass seen straight on reflects ((1.5 - 1) / (1.5 + 1))^2 = 4%.
/// assert!((fresnel_dielectric(1.0, 1.0, 1.5) - 0.04).abs() < 1e-12);
/// ```
#[must_use]
pub fn fresnel_dielectric(cos_i: f64, eta_i: f64, eta_t: f64) -> f64 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin_t = eta_i / eta_t * (1.0 - cos_i * cos_i).max(0.0).sqrt();
    if sin_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
    let r_parallel = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
    let r_perpendicular = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
    0.5 * (r_parallel * r_parallel + r_perpendicular * r_perpendicular)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflect_matches_seed_formula() {
        let n = DVec3::new(0.0, 1.0, 0.0);
        let v = DVec3::new(1.0, 1.0, 0.0).normalize();
        let seed = 2.0 * n.dot(v) * n - v;
        assert!((reflect(-v, n) - seed).length() < 1e-15);
    }

    #[test]
    fn refraction_obeys_snell() {
        let n = DVec3::Y;
        let d = DVec3::new(0.5, -(0.75f64).sqrt(), 0.0); // 30 degrees from the normal
        let t = refract(d, n, 1.0 / 1.5).unwrap();
        assert!((t.length() - 1.0).abs() < 1e-12);
        let sin_i = d.x;
        let sin_t = t.x;
        assert!((sin_i - 1.5 * sin_t).abs() < 1e-12);
        assert!(t.y < 0.0);
    }

    #[test]
    fn fresnel_is_symmetric_at_normal_incidence_and_total_beyond_critical_angle() {
        let a = fresnel_dielectric(1.0, 1.0, 1.5);
        let b = fresnel_dielectric(1.0, 1.5, 1.0);
        assert!((a - b).abs() < 1e-15);
        // The critical angle of glass is asin(1/1.5) = 41.8 degrees.
        let cos_50 = 50f64.to_radians().cos();
        assert_eq!(fresnel_dielectric(cos_50, 1.5, 1.0), 1.0);
        // Grazing incidence reflects everything.
        assert!(fresnel_dielectric(0.0, 1.0, 1.5) > 0.999);
    }
}
