//! The noise pattern: gradient noise read as a value in [0, 1].

use glam::DVec3;

use super::field::{Field, footprint_width, unit};
use super::noise::noise;

/// Gradient noise as a value: `0.5 + 0.5 · noise(p)`, clamped to [0, 1]
/// (grey 0.5 at every lattice point, features about a unit across).
///
/// Filtered: the swing about 0.5 is scaled by `1 / (1 + D²)`, D the footprint's
/// diameter `2 · max(w)`; that matches how much a box of diameter D keeps of the
/// noise's spread (measured: 0.95 at D = 0.25, 0.82 at 0.5, 0.50 at 1, 0.17 at 2),
/// so a footprint wider than about half a unit fades toward 0.5.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Noise;

impl Noise {
    /// The noise pattern.
    #[must_use]
    pub fn new() -> Self {
        Self
    }
}

impl Field for Noise {
    fn value(&self, p: DVec3, w: DVec3) -> f64 {
        let d = footprint_width(w);
        let keep = 1.0 / (1.0 + d * d);
        unit(0.5 + 0.5 * keep * noise(p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::field::brute_box_mean;

    fn sample(i: usize) -> DVec3 {
        // A low-discrepancy walk through space, enough to spread the samples.
        let t = i as f64;
        DVec3::new(t * 0.754_877_666, t * 0.569_840_291, t * 0.362_785_4) % 37.0
    }

    #[test]
    fn definition_at_points() {
        let n = Noise::new();
        assert_eq!(n.value(DVec3::new(3.0, -2.0, 7.0), DVec3::ZERO), 0.5);
        for i in 0..500 {
            let p = sample(i);
            assert_eq!(n.value(p, DVec3::ZERO), 0.5 + 0.5 * noise(p));
        }
    }

    #[test]
    fn in_unit_range_and_deterministic() {
        let n = Noise::new();
        let mut low: f64 = 1.0;
        let mut high: f64 = 0.0;
        for i in 0..20_000 {
            let p = sample(i);
            let v = n.value(p, DVec3::ZERO);
            assert!((0.0..=1.0).contains(&v));
            assert_eq!(v, n.value(p, DVec3::ZERO));
            low = low.min(v);
            high = high.max(v);
        }
        assert!(low < 0.25 && high > 0.75, "{low} {high}");
    }

    #[test]
    fn wide_footprints_fade_to_grey() {
        let n = Noise::new();
        let contrast = |w: f64| {
            (0..2000)
                .map(|i| (n.value(sample(i), DVec3::splat(w)) - 0.5).abs())
                .sum::<f64>()
        };
        let (c0, c1, c2) = (contrast(0.0), contrast(0.25), contrast(2.0));
        assert!(c1 < c0 && c2 < 0.1 * c0, "{c0} {c1} {c2}");
        assert!((0.95..1.0).contains(&(contrast(0.02) / c0)));
    }

    #[test]
    fn filtered_contrast_tracks_the_box_mean() {
        // The fade is meant to follow the spread a real box average keeps.
        let n = Noise::new();
        for w in [0.25, 0.5] {
            let (mut faded, mut boxed) = (0.0, 0.0);
            for i in 0..300 {
                let p = sample(i);
                faded += (n.value(p, DVec3::splat(w)) - 0.5).powi(2);
                boxed += (brute_box_mean(&n, p, DVec3::splat(w), 8) - 0.5).powi(2);
            }
            let ratio = (faded / boxed).sqrt();
            assert!((0.8..1.25).contains(&ratio), "w {w}: {ratio}");
        }
    }
}
