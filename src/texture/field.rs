//! The scalar-field interface behind the procedural patterns, and the filtering
//! arithmetic the patterns share.
//!
//! A pattern is first a scalar field: a two-colour pattern gives the share of its
//! second colour, a continuous one a value in [0, 1] for a colour map. Filtering
//! asks for the field's mean over an axis-aligned box around the point (the
//! footprint of a pixel), and the periodic patterns answer in closed form: their
//! waves have periodic antiderivatives (built from Bernoulli polynomials), so the
//! mean over a box is a handful of evaluations instead of many samples.

use std::f64::consts::FRAC_1_SQRT_2;

use crate::math::floor;
use glam::DVec3;

/// A scalar field over pattern space: what a pattern is before its colours.
pub trait Field: Send + Sync + std::fmt::Debug {
    /// The field's value at `p`, averaged over an axis-aligned box of half-widths `w` (>= 0 per axis)
    /// centred on `p`; `w = 0` gives the value at the point itself, exactly the definition below.
    fn value(&self, p: DVec3, w: DVec3) -> f64;
}

/// How far the whole-number patterns (checker, stripes, rings) move each coordinate
/// up before flooring it, so that a face lying exactly on a whole coordinate (a floor
/// at y = 0 that numerically sits at ±1e-17) falls into one cell, not both.
pub const NUDGE: f64 = 1e-4;

/// Half-widths below this are treated as a point: the closed forms divide by the
/// width, and below this rounding would dominate.
const POINT_WIDTH: f64 = 1e-9;

/// The smallest product of full widths (2h) that a multi-width mean divides by;
/// a width that would take the product below it is folded into the largest one.
const MIN_WIDTH_PRODUCT: f64 = 2.0 * POINT_WIDTH;

/// Half-widths are clamped to this: beyond it every mean is its wave's mean, and
/// infinities would turn the differences into NaN.
const MAX_WIDTH: f64 = 1e15;

/// The largest f64 below 1, where a fractional part that rounded up to 1 belongs.
const ONE_BELOW: f64 = 1.0 - f64::EPSILON / 2.0;

/// `n!` for the antiderivative orders the means use.
const FACTORIAL: [f64; 6] = [1.0, 1.0, 2.0, 6.0, 24.0, 120.0];

/// The fractional part `x - floor(x)`, in [0, 1) also for negative `x`
/// (unlike `f64::fract`, which truncates toward zero).
pub(crate) fn fract(x: f64) -> f64 {
    // A tiny negative x gives 1 - tiny, which rounds to 1: keep it in [0, 1).
    (x - floor(x)).min(ONE_BELOW)
}

/// `x` reduced to [0, period), exactly (fmod is exact); the whole-number cell of
/// `x` is kept, so parities and wave values do not change.
pub(crate) fn wrap(x: f64, period: f64) -> f64 {
    // The periods are powers of two, so the quotient and the product are
    // exact and so is the difference (as `rem_euclid`'s, without its library
    // call); a tiny negative remainder can round up to the period itself.
    (x - period * floor(x / period)).min(period * ONE_BELOW)
}

/// A field value made safe to hand out: clamped to [0, 1] against rounding, and
/// NaN (from a NaN point) turned into the neutral 0.5 so it cannot poison a colour.
pub(crate) fn unit(v: f64) -> f64 {
    if v.is_nan() { 0.5 } else { v.clamp(0.0, 1.0) }
}

/// The footprint's diameter in pattern units, from its half-widths: what the
/// band-limited noise compares its octaves' periods with.
pub(crate) fn footprint_width(w: DVec3) -> f64 {
    2.0 * w.abs().max_element()
}

/// The distance `r = sqrt(x² + z²)` from the y axis, and the footprint's
/// half-widths projected on the direction away from it, `|x| w.x / r` and
/// `|z| w.z / r`: how far r ranges across the box where circles about the axis are
/// nearly straight. At r = 0, which has no direction, the diagonal's.
pub(crate) fn radial_widths(p: DVec3, w: DVec3) -> (f64, [f64; 2]) {
    let r = p.x.hypot(p.z);
    let (cx, cz) = if r > 0.0 {
        (p.x.abs() / r, p.z.abs() / r)
    } else {
        (FRAC_1_SQRT_2, FRAC_1_SQRT_2)
    };
    (r, [cx * w.x.abs(), cz * w.z.abs()])
}

/// The periodic Bernoulli function `P_n(x) = B_n(frac x)`, n in 1..=5: zero mean,
/// period 1, and `P_{n+1}' = (n + 1) P_n`, so it is its own antiderivative family.
fn bernoulli(n: usize, x: f64) -> f64 {
    let t = fract(x);
    let s = t * (t - 1.0);
    match n {
        1 => t - 0.5,
        2 => s + 1.0 / 6.0,
        3 => s * (t - 0.5),
        4 => s * s - 1.0 / 30.0,
        _ => s * (t - 0.5) * (s - 1.0 / 3.0),
    }
}

/// A periodic wave whose means over sums of uniform offsets have a closed form.
pub(crate) trait Wave {
    /// The wave's period.
    const PERIOD: f64;
    /// The wave's mean over one period.
    const MEAN: f64;
    /// The wave's value at `x`: the pattern's definition.
    fn at(x: f64) -> f64;
    /// The `k`-th antiderivative (k in 1..=3) of `wave - MEAN`, the one that is
    /// itself periodic with zero mean, so that it stays bounded.
    fn antiderivative(k: usize, x: f64) -> f64;
}

/// The square wave: +1 where floor(x) is even, -1 where it is odd.
#[derive(Debug)]
pub(crate) struct SquareWave;

impl Wave for SquareWave {
    const PERIOD: f64 = 2.0;
    const MEAN: f64 = 0.0;
    fn at(x: f64) -> f64 {
        square(x)
    }
    fn antiderivative(k: usize, x: f64) -> f64 {
        // s(x) = 2 P1(x) - 4 P1(x/2); each integration of P_n(x/2) brings a factor 2.
        let m = k + 1;
        2.0 / FACTORIAL[m] * (bernoulli(m, x) - f64::from(1u32 << m) * bernoulli(m, x / 2.0))
    }
}

/// The sawtooth `frac(x)`, rising from 0 to 1 over each unit.
#[derive(Debug)]
pub(crate) struct SawtoothWave;

impl Wave for SawtoothWave {
    const PERIOD: f64 = 1.0;
    const MEAN: f64 = 0.5;
    fn at(x: f64) -> f64 {
        fract(x)
    }
    fn antiderivative(k: usize, x: f64) -> f64 {
        // frac(x) - 1/2 is P1, whose k-th antiderivative is P_{k+1} / (k+1)!.
        bernoulli(k + 1, x) / FACTORIAL[k + 1]
    }
}

/// The triangle wave [`triangle`]: 0 at even integers, 1 at odd ones, period 2.
#[derive(Debug)]
pub(crate) struct TriangleWave;

impl Wave for TriangleWave {
    const PERIOD: f64 = 2.0;
    const MEAN: f64 = 0.5;
    fn at(x: f64) -> f64 {
        triangle(x)
    }
    fn antiderivative(k: usize, x: f64) -> f64 {
        // The triangle wave less its mean is the square wave's first antiderivative.
        SquareWave::antiderivative(k + 1, x)
    }
}

/// The square wave: +1 where floor(x) is even, -1 where odd.
/// The box mean of the square wave over [x - h, x + h], in closed form:
/// the difference of its antiderivative, the triangle wave T of period 2
/// (T(f) = f on [0, 1], 2 - f on [1, 2]), over the width. The same value as
/// `wave_mean::<SquareWave>(x, &[h])`, without its general machinery, for
/// the patterns every floor uses.
#[inline]
pub(crate) fn square_mean(x: f64, h: f64) -> f64 {
    // Below this the box lies within one cell but where it meets an edge.
    if h <= 1e-9 * (1.0 + x.abs()) {
        return square(x);
    }
    if h >= 1e6 {
        return 0.0;
    }
    // Reduced first, so that x ± h keeps its digits far from the origin.
    let c = wrap(x, 2.0);
    let t = |v: f64| {
        let f = v - 2.0 * floor(0.5 * v);
        if f <= 1.0 { f } else { 2.0 - f }
    };
    ((t(c + h) - t(c - h)) / (2.0 * h)).clamp(-1.0, 1.0)
}

pub(crate) fn square(x: f64) -> f64 {
    // fmod is exact, so the parity is right for every representable x.
    if wrap(floor(x), 2.0) < 1.0 { 1.0 } else { -1.0 }
}

/// The triangle wave of period 2: `tri(v) = 1 - |u - 1|` with `u = v mod 2`, so
/// tri(0) = 0, tri(1) = 1, tri(2) = 0, linear in between; it is also the
/// antiderivative of [`square`] that is 0 at 0.
pub(crate) fn triangle(v: f64) -> f64 {
    1.0 - (wrap(v, 2.0) - 1.0).abs()
}

/// The half-widths that a mean over `x + U_1 + ... + U_k` (U_i uniform on
/// [-h_i, h_i]) can divide by without rounding taking over, largest first.
///
/// Widths too small to matter are folded into the largest one by adding
/// variances, which keeps the spread of the sum; none left means a point.
pub(crate) fn fold_widths(widths: &[f64]) -> ([f64; 3], usize) {
    debug_assert!(widths.len() <= 3, "at most three widths");
    let mut sorted = [0.0; 3];
    let n = widths.len().min(3);
    for (slot, &h) in sorted.iter_mut().zip(widths) {
        // NaN widths say nothing about the footprint: treat them as none.
        *slot = if h.is_nan() {
            0.0
        } else {
            h.abs().min(MAX_WIDTH)
        };
    }
    sorted[..n].sort_by(|a, b| b.total_cmp(a));
    let mut kept = [0.0; 3];
    let mut count = 0;
    let mut product = 1.0;
    let mut folded = 0.0;
    for &h in &sorted[..n] {
        if h >= POINT_WIDTH && product * 2.0 * h >= MIN_WIDTH_PRODUCT {
            kept[count] = h;
            count += 1;
            product *= 2.0 * h;
        } else {
            folded += h * h;
        }
    }
    if count > 0 && folded > 0.0 {
        kept[0] = (kept[0] * kept[0] + folded).sqrt();
    }
    (kept, count)
}

/// The mean of a function over `x + U_1 + ... + U_k` (U_i uniform on [-h_i, h_i],
/// independent; `widths` non-empty, as [`fold_widths`] leaves them), given
/// `anti(k, y)`, the function's `k`-th antiderivative: the k-th central
/// difference of it divided by the product of the full widths.
pub(crate) fn mean_from_antiderivative(
    anti: impl Fn(usize, f64) -> f64,
    x: f64,
    widths: &[f64],
) -> f64 {
    let k = widths.len();
    let mut sum = 0.0;
    for corner in 0..(1usize << k) {
        let mut arg = x;
        let mut sign = 1.0;
        for (i, &h) in widths.iter().enumerate() {
            if corner & (1 << i) != 0 {
                arg += h;
            } else {
                arg -= h;
                sign = -sign;
            }
        }
        sum += sign * anti(k, arg);
    }
    sum / widths.iter().map(|h| 2.0 * h).product::<f64>()
}

/// The mean of wave `W` over `x + U_1 + ... + U_k` (k <= 3, U_i uniform on
/// [-widths_i, widths_i]); widths all below ~1e-9 give `W::at(x)` exactly.
///
/// With one width this is the box mean over [x - h, x + h]; with several it is the
/// box mean of `W(c + d·p)` over a box in p, where `widths_i = |d_i| w_i`.
pub(crate) fn wave_mean<W: Wave>(x: f64, widths: &[f64]) -> f64 {
    let (kept, count) = fold_widths(widths);
    if count == 0 {
        return W::at(x);
    }
    // Reducing first keeps x ± h small, so the differences do not lose digits.
    let reduced = wrap(x, W::PERIOD);
    W::MEAN + mean_from_antiderivative(W::antiderivative, reduced, &kept[..count])
}

/// The mean of `field`'s point values on an n×n×n grid of cell midpoints of the
/// box: the reference the closed-form filters are tested against.
#[cfg(test)]
pub(crate) fn brute_box_mean(field: &dyn Field, p: DVec3, w: DVec3, n: usize) -> f64 {
    let offset = |i: usize, h: f64| h * (2.0 * (i as f64 + 0.5) / n as f64 - 1.0);
    let mut sum = 0.0;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let q = p + DVec3::new(offset(i, w.x), offset(j, w.y), offset(k, w.z));
                sum += field.value(q, DVec3::ZERO);
            }
        }
    }
    sum / (n * n * n) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mean of `f` over `x + U_1 + ... + U_k` on a fine grid of midpoints.
    fn brute(f: impl Fn(f64) -> f64, x: f64, widths: &[f64], n: usize) -> f64 {
        let mut sum = 0.0;
        let mut count = 0.0;
        let offsets = |h: f64| (0..n).map(move |i| h * (2.0 * (i as f64 + 0.5) / n as f64 - 1.0));
        match widths {
            [a] => {
                for u in offsets(*a) {
                    sum += f(x + u);
                    count += 1.0;
                }
            }
            [a, b] => {
                for u in offsets(*a) {
                    for v in offsets(*b) {
                        sum += f(x + u + v);
                        count += 1.0;
                    }
                }
            }
            [a, b, c] => {
                for u in offsets(*a) {
                    for v in offsets(*b) {
                        for t in offsets(*c) {
                            sum += f(x + u + v + t);
                            count += 1.0;
                        }
                    }
                }
            }
            _ => unreachable!(),
        }
        sum / count
    }

    #[test]
    fn bernoulli_derivatives_chain() {
        // P_{n+1}' = (n+1) P_n, checked by central differences.
        for n in 1..5 {
            for &x in &[0.13, 0.37, 0.71, 0.93, 1.42, -0.66] {
                let e = 1e-6;
                let d = (bernoulli(n + 1, x + e) - bernoulli(n + 1, x - e)) / (2.0 * e);
                assert!(
                    (d - (n + 1) as f64 * bernoulli(n, x)).abs() < 1e-6,
                    "n {n} x {x}"
                );
            }
        }
    }

    #[test]
    fn bernoulli_has_zero_mean() {
        for n in 1..=5 {
            let m: f64 = (0..10_000)
                .map(|i| bernoulli(n, (i as f64 + 0.5) / 10_000.0))
                .sum::<f64>()
                / 10_000.0;
            assert!(m.abs() < 1e-7, "n {n}: {m}");
        }
    }

    #[test]
    fn square_and_triangle_at_points() {
        assert_eq!(square(0.5), 1.0);
        assert_eq!(square(1.5), -1.0);
        assert_eq!(square(-0.5), -1.0);
        assert_eq!(square(-1.5), 1.0);
        assert_eq!(square(1e17 + 2.0), 1.0);
        assert_eq!(triangle(0.0), 0.0);
        assert_eq!(triangle(1.0), 1.0);
        assert_eq!(triangle(2.0), 0.0);
        assert_eq!(triangle(0.25), 0.25);
        assert_eq!(triangle(1.75), 0.25);
        assert_eq!(triangle(-0.25), 0.25);
    }

    #[test]
    fn wrap_and_fract_stay_in_range() {
        assert!(fract(-1e-17) < 1.0);
        assert!(wrap(-1e-17, 2.0) < 2.0);
        // The cell must survive the reduction: -1e-17 lies in [-1, 0), odd.
        assert_eq!(square(wrap(-1e-17, 2.0)), square(-1e-17));
        assert_eq!(wrap(5.25, 2.0), 1.25);
        assert_eq!(fract(-0.25), 0.75);
    }

    #[test]
    fn antiderivatives_differentiate_back() {
        for &x in &[0.1, 0.6, 1.3, 1.9, 2.7, -0.4] {
            let e = 1e-6;
            for k in 1..=3 {
                let d = (SquareWave::antiderivative(k, x + e)
                    - SquareWave::antiderivative(k, x - e))
                    / (2.0 * e);
                let lower = if k == 1 {
                    square(x)
                } else {
                    SquareWave::antiderivative(k - 1, x)
                };
                assert!((d - lower).abs() < 1e-6, "square k {k} x {x}");
                let d = (SawtoothWave::antiderivative(k, x + e)
                    - SawtoothWave::antiderivative(k, x - e))
                    / (2.0 * e);
                let lower = if k == 1 {
                    fract(x) - 0.5
                } else {
                    SawtoothWave::antiderivative(k - 1, x)
                };
                assert!((d - lower).abs() < 1e-6, "saw k {k} x {x}");
                let d = (TriangleWave::antiderivative(k, x + e)
                    - TriangleWave::antiderivative(k, x - e))
                    / (2.0 * e);
                let lower = if k == 1 {
                    triangle(x) - 0.5
                } else {
                    TriangleWave::antiderivative(k - 1, x)
                };
                assert!((d - lower).abs() < 1e-6, "tri k {k} x {x}");
            }
        }
    }

    #[test]
    fn wave_means_match_brute_force() {
        let cases: [(f64, &[f64]); 8] = [
            (0.3, &[0.2]),
            (1.7, &[0.45]),
            (-3.2, &[1.3]),
            (12.9, &[0.4, 0.25]),
            (0.05, &[0.7, 0.1]),
            (5.5, &[0.3, 0.2, 0.15]),
            (-0.8, &[1.1, 0.6, 0.05]),
            (1e6 + 0.3, &[0.01]),
        ];
        for (x, widths) in cases {
            let n = [0, 4000, 400, 60][widths.len()];
            let tol = 2e-3;
            let got = wave_mean::<SquareWave>(x, widths);
            let want = brute(square, x, widths, n);
            assert!(
                (got - want).abs() < tol,
                "square x {x} {widths:?}: {got} vs {want}"
            );
            let got = wave_mean::<SawtoothWave>(x, widths);
            let want = brute(fract, x, widths, n);
            assert!(
                (got - want).abs() < tol,
                "saw x {x} {widths:?}: {got} vs {want}"
            );
            let got = wave_mean::<TriangleWave>(x, widths);
            let want = brute(triangle, x, widths, n);
            assert!(
                (got - want).abs() < tol,
                "tri x {x} {widths:?}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn the_square_mean_shortcut_is_the_general_mean() {
        for &x in &[0.3, 1.7, -3.2, 12.9, 1e6 + 0.3, -0.999_999] {
            for &h in &[0.0, 1e-12, 0.01, 0.2, 0.45, 1.3, 7.9, 1e7] {
                let general = wave_mean::<SquareWave>(x, &[h]);
                let short = square_mean(x, h);
                assert!(
                    (general - short).abs() < 1e-9,
                    "x {x} h {h}: {short} vs {general}"
                );
            }
        }
    }

    #[test]
    fn wave_mean_of_point_is_the_definition() {
        for &x in &[0.3, -2.7, 1e9 + 0.5, 1e-300] {
            assert_eq!(wave_mean::<SquareWave>(x, &[0.0]), square(x));
            assert_eq!(wave_mean::<SawtoothWave>(x, &[0.0, 1e-12]), fract(x));
            assert_eq!(wave_mean::<TriangleWave>(x, &[0.0, 0.0, 0.0]), triangle(x));
        }
    }

    #[test]
    fn tiny_widths_near_edges_stay_accurate() {
        // Just past an edge at 1, half the box on each side for h = 2e-9 centred on 1.
        let got = wave_mean::<SquareWave>(1.0, &[2e-9]);
        assert!(got.abs() < 1e-3, "{got}");
        // Far from the origin the reduction keeps the digits.
        let got = wave_mean::<SquareWave>(1e8 + 1.0, &[1e-6]);
        assert!(got.abs() < 1e-3, "{got}");
        // One tiny width beside a normal one folds away and changes nothing visible.
        let a = wave_mean::<SawtoothWave>(0.3, &[0.2, 1e-12]);
        let b = wave_mean::<SawtoothWave>(0.3, &[0.2]);
        assert!((a - b).abs() < 1e-9);
    }

    #[test]
    fn huge_widths_go_to_the_mean() {
        for &h in &[1e6, 1e20, f64::INFINITY] {
            assert!(wave_mean::<SquareWave>(0.3, &[h]).abs() < 1e-5, "{h}");
            assert!(
                (wave_mean::<SawtoothWave>(0.3, &[h, 0.5]) - 0.5).abs() < 1e-5,
                "{h}"
            );
            assert!(
                (wave_mean::<TriangleWave>(0.3, &[h]) - 0.5).abs() < 1e-5,
                "{h}"
            );
        }
        assert!(wave_mean::<SquareWave>(0.3, &[f64::NAN]).is_finite());
    }

    #[test]
    fn fold_keeps_large_and_folds_tiny() {
        let (k, n) = fold_widths(&[1e-12, 0.5, 0.0]);
        assert_eq!(n, 1);
        assert!((k[0] - 0.5).abs() < 1e-12);
        let (_, n) = fold_widths(&[1e-10, 0.0]);
        assert_eq!(n, 0);
        let (k, n) = fold_widths(&[0.1, 0.3, 0.2]);
        assert_eq!((n, k), (3, [0.3, 0.2, 0.1]));
    }

    #[test]
    fn every_pattern_survives_bad_input() {
        use crate::texture::{
            checker, gradient, granite, marble, noise_pattern, rings, stripes, wood,
        };
        let patterns: [&dyn Field; 8] = [
            &checker::Checker::new(),
            &stripes::Stripes::new(1),
            &rings::Rings::new(),
            &gradient::Gradient::new(DVec3::new(0.3, 1.0, -2.0)),
            &noise_pattern::Noise::new(),
            &marble::Marble::new(),
            &wood::Wood::new(),
            &granite::Granite::new(),
        ];
        let nan = f64::NAN;
        let inf = f64::INFINITY;
        let points = [
            DVec3::new(nan, 0.5, 0.5),
            DVec3::splat(inf),
            DVec3::splat(-1e300),
            DVec3::ZERO,
            DVec3::splat(3e15),
        ];
        let widths = [
            DVec3::ZERO,
            DVec3::splat(nan),
            DVec3::splat(inf),
            DVec3::new(1e-300, 0.0, 1e300),
            DVec3::splat(-0.1),
        ];
        for f in patterns {
            for p in points {
                for w in widths {
                    let v = f.value(p, w);
                    assert!((0.0..=1.0).contains(&v), "{f:?} {p} {w}: {v}");
                }
            }
        }
    }

    #[test]
    fn unit_clamps_and_neutralises() {
        assert_eq!(unit(1.0 + 1e-15), 1.0);
        assert_eq!(unit(-1e-15), 0.0);
        assert_eq!(unit(f64::NAN), 0.5);
        assert_eq!(unit(0.25), 0.25);
    }

    #[test]
    fn radial_widths_project_the_footprint() {
        let (r, [a, b]) = radial_widths(DVec3::new(3.0, 9.0, -4.0), DVec3::new(0.5, 7.0, 1.0));
        assert_eq!(r, 5.0);
        assert!((a - 0.3).abs() < 1e-15 && (b - 0.8).abs() < 1e-15);
        let (r, [a, b]) = radial_widths(DVec3::ZERO, DVec3::new(1.0, 0.0, 2.0));
        assert_eq!(r, 0.0);
        assert!((a - FRAC_1_SQRT_2).abs() < 1e-15 && (b - 2.0 * FRAC_1_SQRT_2).abs() < 1e-15);
    }

    #[test]
    fn footprint_width_is_the_diameter() {
        assert_eq!(footprint_width(DVec3::new(0.1, 0.3, 0.2)), 0.6);
        assert_eq!(footprint_width(DVec3::ZERO), 0.0);
    }
}
