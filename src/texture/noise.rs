//! Gradient noise and its sums over octaves: the machinery behind the noise,
//! marble, wood and granite patterns and the `turbulence` modifier.
//!
//! The noise is Perlin's "improved noise" in outline: each lattice point gets one
//! of the twelve cube-edge directions as its gradient, chosen by an integer hash of
//! its coordinates, and the eight corners' ramps are blended with the quintic fade
//! 6t⁵ − 15t⁴ + 10t³. The hash is a 64-bit integer mixer, not a permutation table,
//! so the noise does not repeat. Everything is a pure function of its inputs.

use crate::math::floor;
use crate::sampling::mix;
use glam::DVec3;

/// The octaves the patterns sum by default.
pub const OCTAVES: u32 = 6;

/// Beyond this magnitude the lattice cell no longer fits the hash's integers
/// exactly (and the fraction has no digits left), so the noise is 0 there.
const LIMIT: f64 = 1e15;

/// The worst case of the raw sum over every choice of edge gradients is 1.03635
/// (at about (0.5, 0.355, 0.481) in a cell); dividing by a little more keeps the
/// noise inside [-1, 1].
const SCALE: f64 = 1.0 / 1.0364;

/// The cube-edge gradients of improved noise: no axis is favoured and each dot
/// product is two additions.
const GRADIENTS: [DVec3; 12] = [
    DVec3::new(1.0, 1.0, 0.0),
    DVec3::new(-1.0, 1.0, 0.0),
    DVec3::new(1.0, -1.0, 0.0),
    DVec3::new(-1.0, -1.0, 0.0),
    DVec3::new(1.0, 0.0, 1.0),
    DVec3::new(-1.0, 0.0, 1.0),
    DVec3::new(1.0, 0.0, -1.0),
    DVec3::new(-1.0, 0.0, -1.0),
    DVec3::new(0.0, 1.0, 1.0),
    DVec3::new(0.0, -1.0, 1.0),
    DVec3::new(0.0, 1.0, -1.0),
    DVec3::new(0.0, -1.0, -1.0),
];

/// How far octave i's input is shifted (i times this): octaves of period 2^-i
/// would otherwise all vanish together at the integer lattice points.
const OCTAVE_SHIFT: DVec3 = DVec3::new(0.3719, 0.6173, 0.1289);

/// The most octaves ever summed: the 2^-32 of a later one is below anything a
/// colour shows, and the cap bounds the work for absurd requests.
const MAX_OCTAVES: u32 = 32;

/// The mean of |noise| over space (measured over a million points), which a
/// band-limited octave fades to: the mean of a fine octave over a wide footprint.
pub(crate) const ABS_MEAN: f64 = 0.2125;

/// The standard deviation of |noise| over space (measured with [`ABS_MEAN`]): how
/// far a faded octave strays from the mean it is replaced by.
const ABS_STD: f64 = 0.151;

/// The root-mean-square of one partial derivative of [`noise`] over space
/// (measured over 400 000 points), for estimating how much a noise-driven term
/// changes across a footprint.
const NOISE_SLOPE: f64 = 0.68;

/// The quintic fade 6t⁵ − 15t⁴ + 10t³: 0 and 1 at the ends with zero first and
/// second derivatives there, so the noise is smooth across cell faces.
fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// The odd multipliers that spread each coordinate over all 64 bits.
const SPREAD: [u64; 3] = [
    0x9E37_79B9_7F4A_7C15,
    0xC2B2_AE3D_27D4_EB4F,
    0x1656_67B1_9E37_79F9,
];

/// A well-mixed 64-bit hash of a lattice point (wrapping arithmetic, so every
/// cell, negative or huge, has one).
#[cfg(test)]
fn hash(x: i64, y: i64, z: i64) -> u64 {
    mix((x as u64).wrapping_mul(SPREAD[0])
        ^ (y as u64).wrapping_mul(SPREAD[1])
        ^ (z as u64).wrapping_mul(SPREAD[2]))
}

/// One of the twelve gradients, picked by 32 bits of a hash (multiply-shift
/// maps them onto 0..12 without a division).
#[inline]
fn gradient(bits: u64) -> DVec3 {
    GRADIENTS[(((bits & 0xFFFF_FFFF) * 12) >> 32) as usize]
}

/// The noise's lattice at a point: the corner hashes of its cell, the point
/// within the cell and the fades; `None` beyond the noise's range.
struct Cell {
    hashes: [u64; 8],
    f: DVec3,
    u: DVec3,
}

impl Cell {
    #[inline]
    fn of(p: DVec3) -> Option<Cell> {
        if !p.is_finite() || p.abs().max_element() > LIMIT {
            return None;
        }
        let cell = DVec3::new(floor(p.x), floor(p.y), floor(p.z));
        let f = p - cell;
        // Each coordinate's spread product once for both of its corners
        // (the hash of a corner is the mix of the three products'
        // exclusive or).
        let spread = |c: f64, axis: usize| {
            let c = c as i64;
            [c, c.wrapping_add(1)].map(|c| (c as u64).wrapping_mul(SPREAD[axis]))
        };
        let (hx, hy, hz) = (spread(cell.x, 0), spread(cell.y, 1), spread(cell.z, 2));
        let mut hashes = [0; 8];
        for (k, h) in hashes.iter_mut().enumerate() {
            *h = mix(hx[k & 1] ^ hy[(k >> 1) & 1] ^ hz[k >> 2]);
        }
        Some(Cell {
            hashes,
            f,
            u: DVec3::new(fade(f.x), fade(f.y), fade(f.z)),
        })
    }

    /// The noise with each corner's gradient picked by `pick` from its hash:
    /// the ramps g · (p - corner) blended trilinearly by the fade.
    #[inline]
    fn blend(&self, pick: impl Fn(u64) -> DVec3) -> f64 {
        let ramp = |k: usize| {
            let corner = DVec3::new((k & 1) as f64, ((k >> 1) & 1) as f64, (k >> 2) as f64);
            pick(self.hashes[k]).dot(self.f - corner)
        };
        let lerp = |t: f64, a: f64, b: f64| a + t * (b - a);
        let u = self.u;
        let x00 = lerp(u.x, ramp(0), ramp(1));
        let x10 = lerp(u.x, ramp(2), ramp(3));
        let x01 = lerp(u.x, ramp(4), ramp(5));
        let x11 = lerp(u.x, ramp(6), ramp(7));
        SCALE * lerp(u.z, lerp(u.y, x00, x10), lerp(u.y, x01, x11))
    }
}

/// Perlin-style gradient noise ("improved noise"): signed, within [-1, 1] (about
/// ±0.5 typically, mean 0), exactly 0 at every integer lattice point, with
/// continuous first and second derivatives; one feature per unit or so.
///
/// Coordinates beyond ±1e15 (and non-finite ones) give 0.
#[must_use]
pub fn noise(p: DVec3) -> f64 {
    Cell::of(p).map_or(0.0, |cell| cell.blend(|h| gradient(h >> 32)))
}

/// Three decorrelated noises over one lattice: each corner's hash picks three
/// gradients from different bits, so the three cost one cell's hashes. (They
/// vanish together at the lattice points; turbulence shifts its octaves, so
/// its sum does not.)
#[must_use]
pub fn noise_vector(p: DVec3) -> DVec3 {
    let Some(cell) = Cell::of(p) else {
        return DVec3::ZERO;
    };
    DVec3::new(
        cell.blend(|h| gradient(h >> 32)),
        cell.blend(gradient),
        // A second mix of the hash gives the third its own bits.
        cell.blend(|h| gradient(h.wrapping_mul(0xD6E8_FEB8_6659_FD93) >> 32)),
    )
}

/// How much of an octave of period `period` a footprint of diameter `width`
/// keeps: 1 while the period is at least 4·width, 0 once it is 2·width or less,
/// a smoothstep in between (`width = 0` keeps everything).
pub(crate) fn band_weight(period: f64, width: f64) -> f64 {
    if width <= 0.0 || width.is_nan() {
        return 1.0;
    }
    let t = ((period - 2.0 * width) / (2.0 * width)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Turbulence: `fbm = Σ_i 2^-i (k_i |noise(2^i p + i·s)| + (1 - k_i) M) / Σ_i 2^-i`
/// over octaves i < `octaves`, so the result lies in [0, 1] (mean about 0.21).
/// Here s = (0.3719, 0.6173, 0.1289) shifts each octave so that they do not all
/// vanish together at the lattice points, and M = 0.2125 is the mean of |noise|.
///
/// Band-limited for a footprint of diameter `width` in pattern units: octave i is
/// kept with weight k_i = smoothstep of the period 2^-i, 1 while the period is at
/// least 4·width, 0 once it is 2·width or less; the rest of it is replaced by M,
/// which is what averaging a fine octave over a wide footprint gives, so distant
/// surfaces neither sparkle nor change brightness. `width = 0` keeps every octave
/// (k_i = 1, the plain sum); `octaves = 0` gives 0; at most 32 octaves are summed.
#[must_use]
pub fn fbm(p: DVec3, octaves: u32, width: f64) -> f64 {
    let octaves = octaves.min(MAX_OCTAVES);
    let mut sum = 0.0;
    let mut total = 0.0;
    // Powers of two: the product is what the division by the period was.
    let (mut period, mut frequency) = (1.0, 1.0);
    for i in 0..octaves {
        let keep = band_weight(period, width);
        let mut term = (1.0 - keep) * ABS_MEAN;
        // A faded octave costs nothing: its share is the constant mean.
        if keep > 0.0 {
            term += keep * noise(p * frequency + f64::from(i) * OCTAVE_SHIFT).abs();
        }
        sum += period * term;
        total += period;
        period *= 0.5;
        frequency *= 2.0;
    }
    if total > 0.0 {
        (sum / total).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// How far [`fbm`]`(p, octaves, width)` strays across a footprint of half-widths
/// of length `reach`, as the half-width of a uniform spread of the same variance.
///
/// Two parts, independent, so their variances add: the kept octaves change with
/// their slope (each as fast as the noise itself, 2^i the frequency at 2^-i the
/// amplitude, so the slopes add in quadrature) times the reach; and the octaves
/// band limiting replaced by their mean still stray from it by their spread,
/// which a pattern that uses fbm as a displacement must blur over instead.
pub(crate) fn fbm_spread(octaves: u32, width: f64, reach: f64) -> f64 {
    let octaves = octaves.min(MAX_OCTAVES);
    let (mut kept, mut faded, mut total) = (0.0, 0.0, 0.0);
    let mut period = 1.0;
    for _ in 0..octaves {
        let keep = band_weight(period, width);
        kept += keep * keep;
        faded += ((1.0 - keep) * period).powi(2);
        total += period;
        period *= 0.5;
    }
    if total <= 0.0 {
        return 0.0;
    }
    let slope = NOISE_SLOPE * kept.sqrt() / total;
    let faded_std = ABS_STD * faded.sqrt() / total;
    // A uniform on [-h, h] has variance h²/3.
    ((slope * reach).powi(2) + 3.0 * faded_std * faded_std).sqrt()
}

/// Vector turbulence, for warping a point (`p' = p + t * turbulence_vector(p, ..)`):
/// `Σ_i k_i noise_vector(2^i p + i·s) / 2^i` over octaves i < `octaves`, with the
/// shift s and the band weights k_i of [`fbm`]; signed and not normalised (each
/// component within ±2, typically within ±0.5).
///
/// A faded octave contributes its mean, 0, so a distant surface is warped only by
/// the octaves it can resolve.
#[must_use]
pub fn turbulence_vector(p: DVec3, octaves: u32, width: f64) -> DVec3 {
    let octaves = octaves.min(MAX_OCTAVES);
    let mut sum = DVec3::ZERO;
    let (mut period, mut frequency) = (1.0, 1.0);
    for i in 0..octaves {
        let keep = band_weight(period, width);
        // Weights only fall with the octave, so nothing after a faded one counts.
        if keep <= 0.0 {
            break;
        }
        sum += period * keep * noise_vector(p * frequency + f64::from(i) * OCTAVE_SHIFT);
        period *= 0.5;
        frequency *= 2.0;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic, well-spread sample points from the hash itself.
    fn points(n: usize, spread: f64) -> impl Iterator<Item = DVec3> {
        (0..n as i64).map(move |i| {
            let unit = |h: u64| (h >> 11) as f64 / (1u64 << 53) as f64;
            DVec3::new(
                unit(hash(i, 1, 7)),
                unit(hash(i, 2, 11)),
                unit(hash(i, 3, 13)),
            ) * 2.0
                * spread
                - DVec3::splat(spread)
        })
    }

    #[test]
    fn zero_at_lattice_points() {
        for x in -3..=3 {
            for y in -3..=3 {
                for z in -3..=3 {
                    let p = DVec3::new(x as f64, y as f64, z as f64);
                    assert_eq!(noise(p), 0.0, "{p}");
                }
            }
        }
        assert_eq!(noise(DVec3::new(1e9, -4e12, 17.0)), 0.0);
    }

    #[test]
    fn bounded_and_centred() {
        let mut sum = 0.0;
        let mut abs_sum = 0.0;
        let mut square_sum = 0.0;
        let mut max: f64 = 0.0;
        let n = 100_000;
        for p in points(n, 50.0) {
            let v = noise(p);
            assert!((-1.01..=1.01).contains(&v), "{p}: {v}");
            sum += v;
            abs_sum += v.abs();
            square_sum += v * v;
            max = max.max(v.abs());
        }
        let mean = sum / n as f64;
        assert!(mean.abs() < 0.05, "mean {mean}");
        // Not degenerate: it does swing.
        assert!(max > 0.6, "max {max}");
        // The constants the band limiting uses are the real mean and spread of |noise|.
        let abs_mean = abs_sum / n as f64;
        assert!((abs_mean - ABS_MEAN).abs() < 0.003, "{abs_mean}");
        let abs_std = (square_sum / n as f64 - abs_mean * abs_mean).sqrt();
        assert!((abs_std - ABS_STD).abs() < 0.003, "{abs_std}");
    }

    #[test]
    fn continuous() {
        for p in points(2000, 20.0) {
            for d in [DVec3::X, DVec3::Y, DVec3::Z, DVec3::ONE] {
                let a = noise(p);
                let b = noise(p + 1e-7 * d);
                assert!((a - b).abs() < 1e-5, "{p}");
            }
        }
        // Across a cell face, where the corners change.
        for x in [-2.0, 0.0, 3.0] {
            let p = DVec3::new(x, 0.37, 0.61);
            assert!((noise(p - 1e-9 * DVec3::X) - noise(p + 1e-9 * DVec3::X)).abs() < 1e-7);
        }
    }

    #[test]
    fn smooth_gradient() {
        // The first derivative is continuous across faces too.
        let e = 1e-5;
        for x in [-1.0, 0.0, 4.0] {
            let p = DVec3::new(x, 0.43, 0.29);
            let left = (noise(p) - noise(p - e * DVec3::X)) / e;
            let right = (noise(p + e * DVec3::X) - noise(p)) / e;
            assert!((left - right).abs() < 1e-3, "{left} {right}");
        }
    }

    #[test]
    fn deterministic_and_fine_with_negatives() {
        let p = DVec3::new(-12.3, -0.7, -1e6 + 0.25);
        assert_eq!(noise(p), noise(p));
        assert_eq!(noise_vector(p), noise_vector(p));
        assert_eq!(fbm(p, OCTAVES, 0.0), fbm(p, OCTAVES, 0.0));
        assert!(noise(p).is_finite());
        let negatives = points(1000, 30.0)
            .map(|p| -p.abs())
            .filter(|p| noise(*p) != 0.0)
            .count();
        assert!(negatives > 990);
    }

    #[test]
    fn huge_and_bad_inputs_are_zero() {
        assert_eq!(noise(DVec3::splat(2e15)), 0.0);
        assert_eq!(noise(DVec3::new(f64::NAN, 0.3, 0.3)), 0.0);
        assert_eq!(noise(DVec3::new(f64::INFINITY, 0.3, 0.3)), 0.0);
        assert!(noise(DVec3::new(9e14 + 0.5, 0.3, 0.7)).is_finite());
    }

    #[test]
    fn not_periodic() {
        let differ = points(1000, 10.0)
            .filter(|&p| (noise(p) - noise(p + DVec3::X)).abs() > 1e-6)
            .count();
        assert!(differ > 950, "{differ}");
        let differ = points(1000, 10.0)
            .filter(|&p| (noise(p) - noise(p + DVec3::splat(256.0))).abs() > 1e-6)
            .count();
        assert!(differ > 950, "{differ}");
    }

    #[test]
    fn vector_components_are_decorrelated() {
        let (mut xy, mut xz, mut xx) = (0.0, 0.0, 0.0);
        for p in points(20_000, 40.0) {
            let v = noise_vector(p);
            xy += v.x * v.y;
            xz += v.x * v.z;
            xx += v.x * v.x;
        }
        assert!(
            (xy / xx).abs() < 0.05 && (xz / xx).abs() < 0.05,
            "{} {}",
            xy / xx,
            xz / xx
        );
    }

    #[test]
    fn fbm_in_unit_range() {
        for p in points(20_000, 30.0) {
            for width in [0.0, 0.01, 0.3, 5.0] {
                let v = fbm(p, OCTAVES, width);
                assert!((0.0..=1.0).contains(&v), "{p} {width}: {v}");
            }
        }
        assert_eq!(fbm(DVec3::ONE * 0.3, 0, 0.0), 0.0);
        assert!(fbm(DVec3::ONE * 0.3, 1000, 0.0).is_finite());
    }

    #[test]
    fn fbm_not_zero_on_the_lattice() {
        // The octave shifts keep the finer octaves alive where the first vanishes.
        let p = DVec3::new(3.0, -2.0, 5.0);
        assert!(fbm(p, OCTAVES, 0.0) > 0.01);
    }

    fn variance_and_mean(width: f64) -> (f64, f64) {
        let values: Vec<f64> = points(20_000, 30.0)
            .map(|p| fbm(p, OCTAVES, width))
            .collect();
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len() as f64;
        (var, mean)
    }

    #[test]
    fn band_limiting_removes_variance_not_brightness() {
        let (v0, m0) = variance_and_mean(0.0);
        let (v1, m1) = variance_and_mean(0.1);
        let (v2, m2) = variance_and_mean(1.0);
        assert!(v1 < v0 && v2 < 0.5 * v1, "{v0} {v1} {v2}");
        // Wider than every octave: a constant.
        assert!(v2 < 1e-12, "{v2}");
        assert!(
            (m0 - m2).abs() < 0.01 && (m0 - m1).abs() < 0.01,
            "{m0} {m1} {m2}"
        );
    }

    #[test]
    fn band_weight_ramps() {
        assert_eq!(band_weight(1.0, 0.0), 1.0);
        assert_eq!(band_weight(1.0, 0.25), 1.0);
        assert_eq!(band_weight(1.0, 0.5), 0.0);
        let mid = band_weight(1.0, 1.0 / 3.0);
        assert!(mid > 0.0 && mid < 1.0);
        assert!(band_weight(1.0, 0.3) > band_weight(1.0, 0.4));
    }

    #[test]
    fn spread_matches_measurements() {
        let n = 20_000;
        // The slope part: an unfiltered fbm's RMS partial derivative.
        for width in [0.0, 0.1, 0.3] {
            let e = 1e-6;
            let squares: f64 = points(n, 40.0)
                .map(|p| {
                    ((fbm(p + e * DVec3::Y, OCTAVES, width)
                        - fbm(p - e * DVec3::Y, OCTAVES, width))
                        / (2.0 * e))
                        .powi(2)
                })
                .sum();
            let measured = (squares / n as f64).sqrt();
            // With a tiny reach the faded part is negligible only when nothing faded.
            let predicted = (fbm_spread(OCTAVES, width, 1.0).powi(2)
                - fbm_spread(OCTAVES, width, 0.0).powi(2))
            .sqrt();
            assert!(
                (measured / predicted - 1.0).abs() < 0.05,
                "{width}: {measured} vs {predicted}"
            );
        }
        // The faded part: how far the band-limited fbm is from the full one.
        for width in [0.1, 0.3, 2.0] {
            let squares: f64 = points(n, 40.0)
                .map(|p| (fbm(p, OCTAVES, 0.0) - fbm(p, OCTAVES, width)).powi(2))
                .sum();
            let measured = (3.0 * squares / n as f64).sqrt();
            let predicted = fbm_spread(OCTAVES, width, 0.0);
            assert!(
                (measured / predicted - 1.0).abs() < 0.1,
                "{width}: {measured} vs {predicted}"
            );
        }
        assert_eq!(fbm_spread(OCTAVES, 0.0, 0.0), 0.0);
        assert_eq!(fbm_spread(0, 0.0, 1.0), 0.0);
    }

    #[test]
    fn turbulence_vector_band_limits() {
        let p = DVec3::new(0.3, 1.7, -2.2);
        assert_eq!(turbulence_vector(p, OCTAVES, 10.0), DVec3::ZERO);
        assert_eq!(turbulence_vector(p, 0, 0.0), DVec3::ZERO);
        let full = turbulence_vector(p, OCTAVES, 0.0);
        assert!(full.abs().max_element() < 2.0 && full != DVec3::ZERO);
        // The first octave alone, unshifted, is noise_vector itself.
        assert_eq!(turbulence_vector(p, 1, 0.0), noise_vector(p));
    }
}
