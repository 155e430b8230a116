//! The rings pattern: unit-thick tubes of two colours around the y axis.

use glam::DVec3;

use super::field::{
    Field, NUDGE, SquareWave, Wave, fold_widths, mean_from_antiderivative, radial_widths, square,
    unit, wave_mean,
};

/// Concentric unit-thick tubes around the y axis: with `r = sqrt(x² + z²)`, A where
/// `floor(r + NUDGE)` is even, B where odd.
///
/// The value is B's share: 0 or 1 at a point. Over a box the filter works along r:
/// where the rings are nearly straight across the box, r over the box is
/// `r + a U1 + b U2` with U uniform on [-1, 1], `a = |x| w.x / r`, `b = |z| w.z / r`
/// (the footprint projected on the radial direction; at r = 0, where that has no
/// direction, the diagonal's `a = w.x/√2, b = w.z/√2`), and the mean of the square
/// wave over that sum has a closed form. Where the interval reaches past the axis
/// the wave is reflected there (r is a distance), so the centre is filtered too,
/// though the straight-ring model is only approximate that close.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Rings;

impl Rings {
    /// The rings pattern.
    #[must_use]
    pub fn new() -> Self {
        Self
    }
}

/// The `k`-th antiderivative (k <= 2) of `s(|t| + NUDGE)`, the square wave read at
/// the distance |t|: even in t, so its first antiderivative is odd, its second even.
fn reflected(k: usize, t: f64) -> f64 {
    let a = t.abs();
    match k {
        0 => square(a + NUDGE),
        1 => {
            t.signum()
                * (SquareWave::antiderivative(1, a + NUDGE) - SquareWave::antiderivative(1, NUDGE))
        }
        _ => {
            SquareWave::antiderivative(2, a + NUDGE)
                - SquareWave::antiderivative(2, NUDGE)
                - a * SquareWave::antiderivative(1, NUDGE)
        }
    }
}

impl Field for Rings {
    fn value(&self, p: DVec3, w: DVec3) -> f64 {
        let (r, radial) = radial_widths(p, w);
        let (kept, count) = fold_widths(&radial);
        let widths = &kept[..count];
        let reach: f64 = widths.iter().sum();
        let s = if count == 0 {
            square(r + NUDGE)
        } else if reach <= r {
            // Clear of the axis: the plain periodic wave, with its precise reduction.
            wave_mean::<SquareWave>(r + NUDGE, widths)
        } else {
            mean_from_antiderivative(reflected, r, widths)
        };
        unit(0.5 * (1.0 - s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::field::brute_box_mean as brute;

    fn at(x: f64, y: f64, z: f64) -> f64 {
        Rings::new().value(DVec3::new(x, y, z), DVec3::ZERO)
    }

    #[test]
    fn definition_at_points() {
        assert_eq!(at(0.0, 0.0, 0.0), 0.0);
        assert_eq!(at(0.5, 3.0, 0.0), 0.0);
        assert_eq!(at(1.5, 0.0, 0.0), 1.0);
        assert_eq!(at(0.0, -7.0, -1.5), 1.0);
        // r = sqrt(1.2² + 1.6²) = 2: just inside ring 1, just outside it.
        assert_eq!(at(1.19, 0.0, 1.59), 1.0);
        assert_eq!(at(1.21, 0.0, 1.61), 0.0);
        assert_eq!(at(-3.0, 0.0, 4.1), 1.0);
        assert_eq!(at(1e5 + 0.5, 0.0, 0.0), 0.0);
    }

    #[test]
    fn zero_width_is_the_point_value() {
        let rings = Rings::new();
        for p in [
            DVec3::new(0.2, 0.7, -0.4),
            DVec3::new(-3.9, 2.2, 8.1),
            DVec3::ZERO,
        ] {
            let point = rings.value(p, DVec3::ZERO);
            assert_eq!(rings.value(p, DVec3::new(0.0, 5.0, 0.0)), point);
            assert_eq!(rings.value(p, DVec3::splat(1e-11)), point);
        }
    }

    #[test]
    fn filtered_matches_brute_force_away_from_the_axis() {
        let rings = Rings::new();
        let boxes = [
            (DVec3::new(8.3, 0.0, 0.0), DVec3::new(0.3, 0.2, 0.0)),
            (DVec3::new(6.1, 1.0, 6.2), DVec3::new(0.3, 0.5, 0.3)),
            (DVec3::new(-4.0, 0.0, 9.7), DVec3::new(0.25, 0.0, 0.4)),
            (DVec3::new(12.0, -3.0, -5.0), DVec3::new(0.4, 0.1, 0.15)),
            (DVec3::new(3.0, 0.0, -14.5), DVec3::new(0.05, 0.0, 0.3)),
            (DVec3::new(-9.9, 0.0, -2.2), DVec3::new(1.5, 0.0, 1.5)),
        ];
        for (p, w) in boxes {
            let got = rings.value(p, w);
            let want = brute(&rings, p, w, 60);
            assert!((got - want).abs() < 0.02, "{p} {w}: {got} vs {want}");
        }
    }

    #[test]
    fn filtered_near_the_axis_is_sane() {
        let rings = Rings::new();
        for (p, w) in [
            (DVec3::ZERO, DVec3::splat(0.3)),
            (DVec3::new(0.1, 0.0, 0.05), DVec3::new(0.4, 0.0, 0.4)),
            (DVec3::new(0.5, 0.0, 0.5), DVec3::new(0.9, 0.0, 0.6)),
        ] {
            let got = rings.value(p, w);
            let want = brute(&rings, p, w, 60);
            assert!((0.0..=1.0).contains(&got));
            assert!((got - want).abs() < 0.15, "{p} {w}: {got} vs {want}");
        }
        // A small footprint on the axis sees only ring 0.
        assert!(rings.value(DVec3::ZERO, DVec3::splat(0.2)) < 1e-9);
    }

    #[test]
    fn continuous_where_the_reflection_starts() {
        // Crossing r = reach switches formulas; the value must not jump.
        let rings = Rings::new();
        let w = DVec3::new(0.6, 0.0, 0.0);
        let below = rings.value(DVec3::new(0.6 - 1e-9, 0.0, 0.0), w);
        let above = rings.value(DVec3::new(0.6 + 1e-9, 0.0, 0.0), w);
        assert!((below - above).abs() < 1e-6, "{below} {above}");
    }

    #[test]
    fn wide_footprints_turn_grey() {
        let rings = Rings::new();
        for p in [
            DVec3::new(30.0, 0.0, 3.0),
            DVec3::ZERO,
            DVec3::new(2.0, 0.0, -7.0),
        ] {
            let v = rings.value(p, DVec3::new(200.0, 0.0, 200.0));
            assert!((v - 0.5).abs() < 0.02, "{p}: {v}");
        }
    }
}
