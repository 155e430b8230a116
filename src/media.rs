//! What light loses on its way through space: Beer–Lambert absorption inside
//! transparent solids and the scene's constant fog (scene format, "Media").

use crate::math::Rgb;

/// The share of light left after `length` through a medium that takes
/// `absorption` per unit of length: exp(−absorption · length), per channel.
/// An infinite length leaves nothing of an absorbing channel.
#[must_use]
#[inline]
pub fn beer_lambert(absorption: Rgb, length: f64) -> Rgb {
    let f = |a: f64| if a == 0.0 { 1.0 } else { (-a * length).exp() };
    Rgb::new(f(absorption.x), f(absorption.y), f(absorption.z))
}

/// Constant fog, as POV-Ray's: along a ray segment of length d the colour
/// seen fades towards the fog's, by e^(−d / distance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fog {
    /// The colour far away.
    pub color: Rgb,
    /// The distance at which 1/e of the colour seen is left; positive.
    pub distance: f64,
}

impl Fog {
    /// The colour seen through `length` of fog (infinite for a ray that
    /// hits nothing) of a surface whose colour is `seen`.
    #[must_use]
    #[inline]
    pub fn apply(&self, seen: Rgb, length: f64) -> Rgb {
        let kept = (-length / self.distance).exp();
        if kept == 0.0 {
            return self.color;
        }
        seen * kept + self.color * (1.0 - kept)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absorption_follows_the_exponential() {
        let left = beer_lambert(Rgb::new(0.0, 0.5, 2.0), 1.5);
        assert_eq!(left.x, 1.0);
        assert!((left.y - (-0.75f64).exp()).abs() < 1e-15);
        assert!((left.z - (-3.0f64).exp()).abs() < 1e-15);
        assert_eq!(beer_lambert(Rgb::splat(0.1), f64::INFINITY), Rgb::ZERO);
        assert_eq!(beer_lambert(Rgb::ZERO, f64::INFINITY), Rgb::ONE);
    }

    #[test]
    fn fog_blends_towards_its_colour() {
        let fog = Fog {
            color: Rgb::new(0.5, 0.6, 0.7),
            distance: 10.0,
        };
        assert_eq!(fog.apply(Rgb::ONE, f64::INFINITY), fog.color);
        let seen = fog.apply(Rgb::ZERO, 10.0);
        let e = (-1.0f64).exp();
        assert!((seen - fog.color * (1.0 - e)).length() < 1e-15);
        assert_eq!(fog.apply(Rgb::ONE, 0.0), Rgb::ONE);
    }
}
