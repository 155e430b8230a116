//! The wood pattern: growth rings around the y axis, grained along it.

use glam::DVec3;

use super::field::{Field, TriangleWave, footprint_width, radial_widths, unit, wave_mean};
use super::noise::{OCTAVES, fbm, fbm_spread};

/// The stretch of the turbulence's input: half the frequency across the trunk,
/// a tenth along it, so the rings wobble gently and the grain runs along y.
const GRAIN: DVec3 = DVec3::new(0.5, 0.1, 0.5);

/// Wood: `value = tri(r + fbm((x/2, y/10, z/2), OCTAVES, D))` with
/// `r = sqrt(x² + z²)`, the triangle wave `tri(v) = 1 - |(v mod 2) - 1|` (0 at
/// even v, 1 at odd v) and D the footprint's diameter in the stretched space,
/// `2 · max(w.x/2, w.y/10, w.z/2)`: rings around the y axis, one light and one
/// dark every 2 units of radius, wavy across the trunk and nearly straight along it.
///
/// Filtered: D band-limits the turbulence, and the triangle wave is box-filtered
/// in closed form over the spread of its argument across the footprint: the
/// footprint projected on the radial direction (`|x| w.x / r`, `|z| w.z / r`; the
/// diagonal at r = 0) and the turbulence's estimated spread (its RMS slope times
/// the stretched footprint's length, plus the spread of the octaves the band
/// limit removed). Wide footprints tend to the wave's mean 0.5.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Wood;

impl Wood {
    /// The wood pattern.
    #[must_use]
    pub fn new() -> Self {
        Self
    }
}

impl Field for Wood {
    fn value(&self, p: DVec3, w: DVec3) -> f64 {
        let (r, [a, b]) = radial_widths(p, w);
        let wq = w.abs() * GRAIN;
        let d = footprint_width(wq);
        let v = r + fbm(p * GRAIN, OCTAVES, d);
        // tri is even about 0, so an interval reaching past the axis needs no reflection.
        let widths = [a, b, fbm_spread(OCTAVES, d, wq.length())];
        unit(wave_mean::<TriangleWave>(v, &widths))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::field::triangle;

    fn sample(i: usize) -> DVec3 {
        let t = i as f64;
        DVec3::new(t * 0.754_877_666, t * 0.569_840_291, t * 0.362_785_4) % 23.0
            - DVec3::splat(11.5)
    }

    #[test]
    fn definition_at_points() {
        let wood = Wood::new();
        for i in 0..200 {
            let p = sample(i);
            let q = DVec3::new(p.x / 2.0, p.y / 10.0, p.z / 2.0);
            let want = triangle((p.x * p.x + p.z * p.z).sqrt() + fbm(q, OCTAVES, 0.0));
            assert!((wood.value(p, DVec3::ZERO) - want).abs() < 1e-12);
        }
    }

    #[test]
    fn in_unit_range_and_deterministic() {
        let wood = Wood::new();
        for i in 0..20_000 {
            let p = sample(i);
            for w in [
                DVec3::ZERO,
                DVec3::splat(0.01),
                DVec3::new(0.3, 0.0, 0.1),
                DVec3::splat(5.0),
            ] {
                let v = wood.value(p, w);
                assert!((0.0..=1.0).contains(&v), "{p} {w}: {v}");
                assert_eq!(v, wood.value(p, w));
            }
        }
        let v = wood.value(DVec3::ZERO, DVec3::splat(0.1));
        assert!((0.0..=1.0).contains(&v));
    }

    #[test]
    fn rings_around_y_grain_along_y() {
        let wood = Wood::new();
        let n = 4000;
        let change = |step: DVec3| {
            (0..n)
                .map(|i| {
                    (wood.value(sample(i) + step, DVec3::ZERO) - wood.value(sample(i), DVec3::ZERO))
                        .abs()
                })
                .sum::<f64>()
                / n as f64
        };
        let along = change(0.25 * DVec3::Y);
        let across = change(0.25 * DVec3::X);
        assert!(along < 0.25 * across, "{along} {across}");
        // Turning about the y axis keeps the ring; moving out by 1 crosses half of one.
        let turned = (0..n)
            .map(|i| {
                let p = sample(i);
                let q = DVec3::new(-p.z, p.y, p.x);
                (wood.value(p, DVec3::ZERO) - wood.value(q, DVec3::ZERO)).abs()
            })
            .sum::<f64>()
            / n as f64;
        let outward = (0..n)
            .map(|i| {
                let p = sample(i);
                let q = p + DVec3::new(p.x, 0.0, p.z).normalize_or_zero();
                (wood.value(p, DVec3::ZERO) - wood.value(q, DVec3::ZERO)).abs()
            })
            .sum::<f64>()
            / n as f64;
        assert!(turned < 0.5 * outward, "{turned} {outward}");
    }

    #[test]
    fn wide_footprints_go_to_the_mean() {
        let wood = Wood::new();
        for i in 0..50 {
            let v = wood.value(sample(i), DVec3::splat(4.0));
            assert!((v - 0.5).abs() < 0.02, "{v}");
        }
    }
}
