//! The absorbing media a shadow ray passes, nested as the refracted rays'
//! are: each transparent solid that absorbs records where the ray goes in and
//! out of it, and the light is taken by the innermost medium the ray is in
//! along each stretch (glass in water takes the glass's absorption inside the
//! glass, the water's around it). Objects are met in any order, so the
//! crossings are gathered first and walked in order once the ray is done.

use crate::math::Rgb;
use crate::media::beer_lambert;
use std::cell::RefCell;

/// Where a shadow ray goes into or out of an absorbing solid.
#[derive(Clone, Copy, Debug)]
struct Crossing {
    /// Distance from the ray's origin, in world units.
    at: f64,
    entering: bool,
    /// What the solid's inside takes per unit of length.
    absorption: Rgb,
    /// Which solid: crossings of one solid share it.
    solid: usize,
}

thread_local! {
    /// The crossings of the shadow ray being traced on this thread.
    static CROSSINGS: RefCell<Vec<Crossing>> = const { RefCell::new(Vec::new()) };
}

/// Forgets the crossings of the last shadow ray.
pub(crate) fn start() {
    CROSSINGS.with(|c| c.borrow_mut().clear());
}

/// Records that the shadow ray crosses `solid`'s surface `at` world units
/// from its origin, going in (`entering`) or out.
pub(crate) fn record(solid: usize, at: f64, entering: bool, absorption: Rgb) {
    CROSSINGS.with(|c| {
        c.borrow_mut().push(Crossing {
            at,
            entering,
            absorption,
            solid,
        });
    });
}

/// The share of light left after the ray's `length` (world units, infinite
/// towards a directional light) through the media recorded since [`start`].
pub(crate) fn transmitted(length: f64) -> Rgb {
    CROSSINGS.with(|c| {
        let mut crossings = c.borrow_mut();
        if crossings.is_empty() {
            return Rgb::ONE;
        }
        crossings.sort_by(|a, b| a.at.total_cmp(&b.at));
        // A solid whose first crossing leaves it holds the ray's origin; of
        // several, the one left last is the outermost.
        let mut stack: Vec<(usize, Rgb)> = Vec::new();
        for (i, c) in crossings.iter().enumerate().rev() {
            let first = !crossings[..i].iter().any(|o| o.solid == c.solid);
            if first && !c.entering {
                stack.push((c.solid, c.absorption));
            }
        }
        let mut passed = Rgb::ONE;
        let mut from = 0.0;
        for c in crossings.iter() {
            if let Some((_, inner)) = stack.last() {
                passed *= beer_lambert(*inner, c.at - from);
            }
            from = c.at;
            if c.entering {
                stack.push((c.solid, c.absorption));
            } else if let Some(k) = stack.iter().rposition(|(s, _)| *s == c.solid) {
                stack.remove(k);
            }
        }
        if let Some((_, inner)) = stack.last() {
            passed *= beer_lambert(*inner, length - from);
        }
        passed
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_media_take_the_innermost_absorption() {
        let (water, glass) = (Rgb::new(0.1, 0.2, 0.3), Rgb::new(1.0, 0.5, 0.0));
        start();
        // Glass from 2 to 3 inside water from 1 to 5, recorded out of order.
        record(7, 3.0, false, glass);
        record(4, 1.0, true, water);
        record(7, 2.0, true, glass);
        record(4, 5.0, false, water);
        let passed = transmitted(10.0);
        let want = beer_lambert(water, 3.0) * beer_lambert(glass, 1.0);
        assert!((passed - want).length() < 1e-15, "{passed} {want}");
    }

    #[test]
    fn a_ray_from_inside_is_absorbed_from_its_origin() {
        let a = Rgb::splat(0.5);
        start();
        record(1, 2.0, false, a);
        assert!((transmitted(9.0) - beer_lambert(a, 2.0)).length() < 1e-15);
        // Towards a light inside the solid, to the light's distance.
        start();
        record(1, 2.0, true, a);
        assert!((transmitted(3.0) - beer_lambert(a, 1.0)).length() < 1e-15);
        assert_eq!(transmitted(f64::INFINITY), Rgb::ZERO);
        start();
        assert_eq!(transmitted(f64::INFINITY), Rgb::ONE);
    }
}
