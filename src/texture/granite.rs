//! The granite pattern: fine, sharp-grained turbulence.

use glam::DVec3;

use super::field::{Field, footprint_width, unit};
use super::noise::{OCTAVES, fbm};

/// The gain on the turbulence: fbm's values lie mostly in [0.05, 0.45] (mean
/// 0.21, 99th percentile 0.44), and 2.25 spreads them over [0.1, 1].
const GAIN: f64 = 2.25;

/// Granite: `value = clamp(2.25 · fbm(4p, OCTAVES, 4D), 0, 1)`, D the footprint's
/// diameter `2 · max(w)`: the turbulence at four times the frequency, where its
/// creases between the octaves' lobes read as grains (mean about 0.48, about 1% of
/// points clip at 1).
///
/// Filtered: the turbulence is band-limited for the footprint (scaled with the
/// input), so a distant surface goes to an even grain of the same brightness.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Granite;

impl Granite {
    /// The granite pattern.
    #[must_use]
    pub fn new() -> Self {
        Self
    }
}

impl Field for Granite {
    fn value(&self, p: DVec3, w: DVec3) -> f64 {
        unit(GAIN * fbm(4.0 * p, OCTAVES, 4.0 * footprint_width(w)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(i: usize) -> DVec3 {
        let t = i as f64;
        DVec3::new(t * 0.754_877_666, t * 0.569_840_291, t * 0.362_785_4) % 13.0
    }

    #[test]
    fn definition_at_points() {
        let g = Granite::new();
        for i in 0..200 {
            let p = sample(i);
            assert_eq!(
                g.value(p, DVec3::ZERO),
                (2.25 * fbm(4.0 * p, 6, 0.0)).clamp(0.0, 1.0)
            );
        }
    }

    #[test]
    fn in_unit_range_spread_and_deterministic() {
        let g = Granite::new();
        let mut values: Vec<f64> = (0..20_000)
            .map(|i| g.value(sample(i), DVec3::ZERO))
            .collect();
        assert!(values.iter().all(|v| (0.0..=1.0).contains(v)));
        assert_eq!(
            g.value(sample(7), DVec3::ZERO),
            g.value(sample(7), DVec3::ZERO)
        );
        values.sort_by(f64::total_cmp);
        let (p5, p50, p95) = (values[1000], values[10_000], values[19_000]);
        assert!(
            p5 < 0.25 && (0.35..0.6).contains(&p50) && p95 > 0.75,
            "{p5} {p50} {p95}"
        );
    }

    #[test]
    fn fine_grained_and_isotropic() {
        let g = Granite::new();
        let change = |step: DVec3| {
            (0..4000)
                .map(|i| {
                    (g.value(sample(i) + step, DVec3::ZERO) - g.value(sample(i), DVec3::ZERO)).abs()
                })
                .sum::<f64>()
        };
        let (x, y, z) = (
            change(0.05 * DVec3::X),
            change(0.05 * DVec3::Y),
            change(0.05 * DVec3::Z),
        );
        // A twentieth of a unit already changes it a lot, and alike in every direction.
        assert!(x / 4000.0 > 0.05, "{x}");
        assert!(
            (x / y - 1.0).abs() < 0.15 && (x / z - 1.0).abs() < 0.15,
            "{x} {y} {z}"
        );
    }

    #[test]
    fn wide_footprints_go_even() {
        let g = Granite::new();
        let far: Vec<f64> = (0..100)
            .map(|i| g.value(sample(i), DVec3::splat(0.5)))
            .collect();
        assert!(
            far.iter().all(|v| (v - 2.25 * 0.2125).abs() < 1e-9),
            "{:?}",
            &far[..3]
        );
    }
}
