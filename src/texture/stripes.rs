//! The stripes pattern: unit slabs of two colours across one axis.

use glam::DVec3;

use super::field::{Field, NUDGE, square_mean, unit};

/// Unit slabs across one axis: A where `floor(c + NUDGE)` is even, B where odd,
/// with c the coordinate along `axis` (0 = x, 1 = y, 2 = z).
///
/// The value is B's share: 0 or 1 at a point, and over a box the exact box mean
/// `(1 - S) / 2`, S the closed-form mean of the square wave (+1 even, -1 odd)
/// over [c - w_axis, c + w_axis].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stripes {
    /// The axis the stripes go across: 0 = x, 1 = y, 2 = z (a larger value, only
    /// possible by building the struct directly, reads z).
    pub axis: usize,
}

impl Stripes {
    /// Stripes across `axis` (0 = x, 1 = y, 2 = z).
    ///
    /// # Panics
    /// If `axis` is greater than 2.
    #[must_use]
    pub fn new(axis: usize) -> Self {
        assert!(axis < 3, "stripes axis must be 0, 1 or 2, not {axis}");
        Self { axis }
    }
}

impl Field for Stripes {
    fn value(&self, p: DVec3, w: DVec3) -> f64 {
        // Never index out of bounds while rendering.
        let axis = self.axis.min(2);
        let s = square_mean(p[axis] + NUDGE, w[axis]);
        unit(0.5 * (1.0 - s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::field::brute_box_mean as brute;

    #[test]
    fn definition_at_points() {
        let x = Stripes::new(0);
        let y = Stripes::new(1);
        let z = Stripes::new(2);
        let p = DVec3::new(0.5, 1.5, -0.5);
        assert_eq!(x.value(p, DVec3::ZERO), 0.0);
        assert_eq!(y.value(p, DVec3::ZERO), 1.0);
        assert_eq!(z.value(p, DVec3::ZERO), 1.0);
        assert_eq!(x.value(DVec3::new(-1.5, 9.0, 9.0), DVec3::ZERO), 0.0);
        assert_eq!(x.value(DVec3::new(2.99, 0.0, 0.0), DVec3::ZERO), 0.0);
        assert_eq!(x.value(DVec3::new(3.01, 0.0, 0.0), DVec3::ZERO), 1.0);
        // Only the chosen axis matters.
        assert_eq!(y.value(DVec3::new(7.3, 0.2, -4.4), DVec3::ZERO), 0.0);
    }

    #[test]
    fn a_face_on_a_whole_coordinate_does_not_flicker() {
        let s = Stripes::new(1);
        for y in [-1e-12, -1e-17, 0.0, 1e-17, 1e-12] {
            assert_eq!(s.value(DVec3::new(0.3, y, 0.3), DVec3::ZERO), 0.0, "{y}");
            assert_eq!(
                s.value(DVec3::new(0.3, 1.0 + y, 0.3), DVec3::ZERO),
                1.0,
                "{y}"
            );
        }
    }

    #[test]
    fn zero_width_is_the_point_value() {
        let s = Stripes::new(2);
        for p in [DVec3::new(0.2, 0.7, -0.4), DVec3::new(-3.9, 2.2, 8.1)] {
            assert_eq!(
                s.value(p, DVec3::new(3.0, 3.0, 0.0)),
                s.value(p, DVec3::ZERO)
            );
        }
    }

    #[test]
    fn filtered_matches_brute_force() {
        let boxes = [
            (DVec3::new(0.1, 0.2, 0.3), DVec3::new(0.3, 0.2, 0.4)),
            (DVec3::new(1.0, -0.9, -1.0), DVec3::new(0.5, 0.7, 0.5)),
            (DVec3::new(-2.3, 4.6, 0.9), DVec3::new(1.2, 0.1, 0.7)),
            (DVec3::new(5.05, 0.95, 3.5), DVec3::new(0.1, 0.15, 2.5)),
        ];
        for axis in 0..3 {
            let s = Stripes::new(axis);
            for (p, w) in boxes {
                let got = s.value(p, w);
                let want = brute(&s, p, w, 30);
                assert!(
                    (got - want).abs() < 0.02,
                    "axis {axis} {p} {w}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn wide_footprints_turn_grey() {
        let s = Stripes::new(0);
        let v = s.value(DVec3::new(0.3, 0.0, 0.0), DVec3::new(40.0, 0.0, 0.0));
        assert!((v - 0.5).abs() < 0.01, "{v}");
        // Wide only across the other axes changes nothing.
        let v = s.value(DVec3::new(0.3, 0.0, 0.0), DVec3::new(0.0, 40.0, 40.0));
        assert_eq!(v, 0.0);
    }

    #[test]
    #[should_panic(expected = "axis")]
    fn rejects_a_fourth_axis() {
        let _ = Stripes::new(3);
    }
}
