//! The checker pattern: unit cubes of two colours.

use glam::DVec3;

use super::field::{Field, NUDGE, square_mean, unit};

/// Unit cubes alternating between colours A and B: B where
/// `floor(x + NUDGE) + floor(y + NUDGE) + floor(z + NUDGE)` is odd, A where even.
///
/// The value is B's share: 0 or 1 at a point. Over a box it is the exact box mean:
/// with the square wave s (+1 on even cells, -1 on odd) the parity is the product
/// s(x) s(y) s(z), which separates by axis, so B's share is `(1 - Sx Sy Sz) / 2`
/// where each S is the closed-form mean of s over that axis's interval (a
/// triangle-wave difference over the width). A footprint wide along two axes
/// goes to 0.5, grey, as it should.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Checker;

impl Checker {
    /// The checker pattern.
    #[must_use]
    pub fn new() -> Self {
        Self
    }
}

impl Field for Checker {
    fn value(&self, p: DVec3, w: DVec3) -> f64 {
        let q = p + DVec3::splat(NUDGE);
        // At a point each mean is s itself, ±1, so the share is exactly 0 or 1.
        let s = square_mean;
        let product = s(q.x, w.x) * s(q.y, w.y) * s(q.z, w.z);
        unit(0.5 * (1.0 - product))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::field::brute_box_mean as brute;

    #[test]
    fn definition_at_points() {
        let c = Checker::new();
        let at = |x, y, z| c.value(DVec3::new(x, y, z), DVec3::ZERO);
        assert_eq!(at(0.5, 0.5, 0.5), 0.0);
        assert_eq!(at(1.5, 0.5, 0.5), 1.0);
        assert_eq!(at(-0.5, 0.5, 0.5), 1.0);
        assert_eq!(at(-0.5, -0.5, 0.5), 0.0);
        assert_eq!(at(-0.5, -0.5, -0.5), 1.0);
        assert_eq!(at(2.5, 3.5, -7.5), 1.0);
        assert_eq!(at(2.5, 3.5, -6.5), 0.0);
        assert_eq!(at(1e6 + 0.5, 0.5, 0.5), 0.0);
    }

    #[test]
    fn a_floor_on_a_whole_coordinate_does_not_flicker() {
        let c = Checker::new();
        for x in [0.3, 1.3, -0.7, 5.2] {
            let on = c.value(DVec3::new(x, 0.0, 0.4), DVec3::ZERO);
            for y in [-1e-12, -1e-17, 1e-17, 1e-12] {
                assert_eq!(
                    c.value(DVec3::new(x, y, 0.4), DVec3::ZERO),
                    on,
                    "x {x} y {y}"
                );
            }
        }
        // The nudge moves the edge to just below the whole coordinate.
        assert_eq!(c.value(DVec3::new(0.5, -2e-4, 0.5), DVec3::ZERO), 1.0);
    }

    #[test]
    fn zero_width_is_the_point_value() {
        let c = Checker::new();
        for p in [DVec3::new(0.2, 0.7, -0.4), DVec3::new(-3.9, 2.2, 8.1)] {
            let point = c.value(p, DVec3::ZERO);
            assert_eq!(c.value(p, DVec3::new(0.0, 1e-12, 0.0)), point);
            assert_eq!(c.value(p, DVec3::splat(1e-10)), point);
        }
    }

    #[test]
    fn filtered_matches_brute_force() {
        let c = Checker::new();
        let boxes = [
            (DVec3::new(0.1, 0.2, 0.3), DVec3::new(0.3, 0.2, 0.4)),
            (DVec3::new(1.0, 0.0, -1.0), DVec3::new(0.5, 0.5, 0.5)),
            (DVec3::new(-2.3, 4.6, 0.9), DVec3::new(1.2, 0.1, 0.7)),
            (DVec3::new(0.7, 0.0, 0.2), DVec3::new(0.8, 0.0, 0.3)),
            (DVec3::new(5.05, -0.95, 3.5), DVec3::new(0.1, 0.15, 2.5)),
            (DVec3::new(-0.4, 0.3, 0.95), DVec3::new(0.05, 0.6, 0.08)),
        ];
        for (p, w) in boxes {
            let got = c.value(p, w);
            let want = brute(&c, p, w, 40);
            assert!((got - want).abs() < 0.02, "{p} {w}: {got} vs {want}");
        }
    }

    #[test]
    fn a_distant_floor_turns_grey() {
        let c = Checker::new();
        for x in [0.3, 17.8, -4.1] {
            let v = c.value(DVec3::new(x, 0.0, 2.2), DVec3::new(50.0, 0.0, 80.0));
            assert!((v - 0.5).abs() < 0.01, "{v}");
            let v = c.value(
                DVec3::new(x, 0.0, 2.2),
                DVec3::new(1e300, 0.0, f64::INFINITY),
            );
            assert!((v - 0.5).abs() < 1e-9, "{v}");
        }
    }

    #[test]
    fn partial_coverage_along_one_axis() {
        // Centred on an edge in x: half A, half B.
        let c = Checker::new();
        let v = c.value(
            DVec3::new(1.0 - NUDGE, 0.5, 0.5),
            DVec3::new(0.25, 0.0, 0.0),
        );
        assert!((v - 0.5).abs() < 1e-9, "{v}");
        let v = c.value(DVec3::new(0.5, 0.5, 0.5), DVec3::new(0.25, 0.0, 0.0));
        assert!(v.abs() < 1e-9, "{v}");
    }
}
