//! The gradient pattern: a ramp from 0 to 1 repeating along a direction.

use glam::DVec3;

use super::field::{Field, SawtoothWave, unit, wave_mean};

/// A sawtooth ramp along `direction`: `value = frac(p · direction)`, that is
/// `t - floor(t)` for `t = p · direction`, in [0, 1). The direction is not
/// normalised: its length is the number of ramps per unit.
///
/// Over a box the value is the exact box mean: `p · d` over the box is
/// `t + Σ |d_i| w_i U_i` with U_i uniform on [-1, 1], and the sawtooth's mean over
/// that sum has a closed form (differences of its periodic antiderivatives). Wide
/// footprints go to the mean 0.5.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gradient {
    /// The ramp's direction; its length is the frequency.
    pub direction: DVec3,
}

impl Gradient {
    /// A ramp along `direction` (length = ramps per unit).
    #[must_use]
    pub fn new(direction: DVec3) -> Self {
        Self { direction }
    }
}

impl Field for Gradient {
    fn value(&self, p: DVec3, w: DVec3) -> f64 {
        let d = self.direction;
        let widths = (d.abs() * w.abs()).to_array();
        unit(wave_mean::<SawtoothWave>(p.dot(d), &widths))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::field::brute_box_mean as brute;

    #[test]
    fn definition_at_points() {
        let g = Gradient::new(DVec3::X);
        let at = |g: &Gradient, x, y, z| g.value(DVec3::new(x, y, z), DVec3::ZERO);
        assert_eq!(at(&g, 0.25, 9.0, 9.0), 0.25);
        assert_eq!(at(&g, 1.75, 0.0, 0.0), 0.75);
        assert_eq!(at(&g, -0.25, 0.0, 0.0), 0.75);
        assert_eq!(at(&g, 3.0, 0.0, 0.0), 0.0);
        let g = Gradient::new(DVec3::new(0.0, 2.0, 0.0));
        assert_eq!(at(&g, 5.0, 0.125, 5.0), 0.25);
        let g = Gradient::new(DVec3::new(1.0, 1.0, 1.0));
        assert!((at(&g, 0.1, 0.2, 0.3) - 0.6).abs() < 1e-12);
        // Just below a whole number stays below 1.
        assert!(at(&Gradient::new(DVec3::X), -1e-17, 0.0, 0.0) < 1.0);
    }

    #[test]
    fn zero_width_is_the_point_value() {
        let g = Gradient::new(DVec3::new(0.7, -1.3, 0.2));
        for p in [DVec3::new(0.2, 0.7, -0.4), DVec3::new(-3.9, 2.2, 8.1)] {
            let t = p.dot(g.direction);
            assert_eq!(g.value(p, DVec3::ZERO), t - t.floor());
            assert_eq!(g.value(p, DVec3::splat(1e-12)), t - t.floor());
        }
    }

    #[test]
    fn filtered_matches_brute_force() {
        let boxes = [
            (DVec3::new(0.1, 0.2, 0.3), DVec3::new(0.3, 0.2, 0.4)),
            (DVec3::new(1.0, -0.9, -1.0), DVec3::new(0.5, 0.7, 0.5)),
            (DVec3::new(-2.3, 4.6, 0.9), DVec3::new(1.2, 0.1, 0.7)),
            (DVec3::new(5.05, 0.95, 3.5), DVec3::new(0.1, 0.0, 0.05)),
        ];
        for d in [
            DVec3::X,
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.7, -1.3, 2.1),
            DVec3::new(0.1, 3.0, 0.2),
        ] {
            let g = Gradient::new(d);
            for (p, w) in boxes {
                let got = g.value(p, w);
                let want = brute(&g, p, w, 40);
                assert!((got - want).abs() < 0.02, "{d} {p} {w}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn wide_footprints_go_to_the_mean() {
        let g = Gradient::new(DVec3::new(1.0, 2.0, 0.0));
        let v = g.value(DVec3::new(0.3, 0.1, 0.0), DVec3::new(30.0, 0.0, 0.0));
        assert!((v - 0.5).abs() < 0.01, "{v}");
        // Across the ramp only: nothing to average.
        let v = g.value(DVec3::new(0.3, 0.2, 0.0), DVec3::new(0.0, 0.0, 30.0));
        assert!((v - 0.7).abs() < 1e-12, "{v}");
    }
}
