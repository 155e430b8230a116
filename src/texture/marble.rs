//! The marble pattern: veins across x, bent by turbulence.

use glam::DVec3;

use super::field::{Field, TriangleWave, footprint_width, unit, wave_mean};
use super::noise::{OCTAVES, fbm, fbm_spread};

/// How far the turbulence moves the veins, in units of x.
const SWIRL: f64 = 3.0;

/// Marble: `value = tri(x + 3 · fbm(p, OCTAVES, D))`, with the triangle wave
/// `tri(v) = 1 - |(v mod 2) - 1|` (0 at even v, 1 at odd v, linear between) and D
/// the footprint's diameter `2 · max(w)`: bands across x, one light and one dark
/// every 2 units, bent into veins by turbulence.
///
/// Filtered: D band-limits the turbulence, and the triangle wave is box-filtered
/// in closed form over the spread its argument has across the footprint: `w.x`
/// from the x term, and from the turbulence 3 times its estimated spread (its RMS
/// slope times |w|, plus the spread of the octaves the band limit removed, so
/// that unresolvable veins blur to grey instead of straightening). The value
/// tends to the wave's mean 0.5 once the footprint spans a period.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Marble;

impl Marble {
    /// The marble pattern.
    #[must_use]
    pub fn new() -> Self {
        Self
    }
}

impl Field for Marble {
    fn value(&self, p: DVec3, w: DVec3) -> f64 {
        let d = footprint_width(w);
        let v = p.x + SWIRL * fbm(p, OCTAVES, d);
        let swirl_width = SWIRL * fbm_spread(OCTAVES, d, w.length());
        unit(wave_mean::<TriangleWave>(v, &[w.x.abs(), swirl_width]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::field::triangle;

    fn cross_section(i: usize) -> (f64, f64) {
        let t = i as f64;
        (
            (t * 0.754_877_666) % 29.0 - 14.5,
            (t * 0.569_840_291) % 31.0 - 15.5,
        )
    }

    #[test]
    fn definition_at_points() {
        let m = Marble::new();
        for i in 0..200 {
            let (y, z) = cross_section(i);
            let p = DVec3::new(y * 0.3, y, z);
            assert_eq!(
                m.value(p, DVec3::ZERO),
                triangle(p.x + 3.0 * fbm(p, OCTAVES, 0.0))
            );
        }
    }

    #[test]
    fn in_unit_range_and_deterministic() {
        let m = Marble::new();
        for i in 0..20_000 {
            let (y, z) = cross_section(i);
            let p = DVec3::new(z * 0.7, y, z);
            for w in [
                DVec3::ZERO,
                DVec3::splat(0.01),
                DVec3::new(0.3, 0.0, 0.1),
                DVec3::splat(5.0),
            ] {
                let v = m.value(p, w);
                assert!((0.0..=1.0).contains(&v), "{p} {w}: {v}");
                assert_eq!(v, m.value(p, w));
            }
        }
    }

    /// The mean over many (y, z) of the pattern at x = `x` (or with the roles of x
    /// and y swapped).
    fn mean_along(m: &Marble, at: f64, across_y: bool) -> f64 {
        let n = 4000;
        (0..n)
            .map(|i| {
                let (a, b) = cross_section(i);
                let p = if across_y {
                    DVec3::new(a, at, b)
                } else {
                    DVec3::new(at, a, b)
                };
                m.value(p, DVec3::ZERO)
            })
            .sum::<f64>()
            / n as f64
    }

    #[test]
    fn veins_run_across_x() {
        // On average the bands follow tri(x + 3·0.21): light near x = 0.36, dark near 1.36.
        let m = Marble::new();
        let light = mean_along(&m, 0.36, false);
        let dark = mean_along(&m, 1.36, false);
        assert!(light - dark > 0.3, "{light} {dark}");
        assert!((mean_along(&m, 2.36, false) - light).abs() < 0.05);
        // Along y nothing but turbulence changes.
        let (a, b) = (mean_along(&m, 0.36, true), mean_along(&m, 1.36, true));
        assert!((a - b).abs() < 0.05, "{a} {b}");
    }

    #[test]
    fn wide_footprints_go_to_the_mean() {
        let m = Marble::new();
        for i in 0..50 {
            let (y, z) = cross_section(i);
            let v = m.value(DVec3::new(z, y, z), DVec3::splat(4.0));
            assert!((v - 0.5).abs() < 0.02, "{v}");
        }
        // Filtering lowers the contrast.
        let spread = |w: f64| {
            (0..2000)
                .map(|i| {
                    let (y, z) = cross_section(i);
                    (m.value(DVec3::new(z, y, 0.5), DVec3::splat(w)) - 0.5).abs()
                })
                .sum::<f64>()
        };
        assert!(spread(0.2) < 0.8 * spread(0.0));
    }
}
