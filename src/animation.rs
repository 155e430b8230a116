//! The animation clock and keyed values: what a value keyed in the scene
//! file is at a time, by linear, step or smooth (Catmull–Rom) interpolation,
//! and rotations keyed by axis and angle, by spherical interpolation.
//!
//! Every function here is pure: a value at a time depends on the keys and
//! the time alone, so a frame rendered alone equals the same frame rendered
//! in a sequence.

use crate::math::DVec3;
use glam::DQuat;

/// The scene's clock: how many frames it has and how many play a second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// Frames 0 to `frames - 1`.
    pub frames: u32,
    /// Frames per second: frame `f` shows the time `f / fps` seconds.
    pub fps: f64,
}

impl Clock {
    /// The frames per second when the file names none (film's).
    pub const DEFAULT_FPS: f64 = 24.0;

    /// The time frame `frame` shows, in seconds.
    #[must_use]
    pub fn time(&self, frame: u32) -> f64 {
        f64::from(frame) / self.fps
    }
}

/// How a keyed value moves between its keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Straight from each key to the next.
    #[default]
    Linear,
    /// Held at each key until the next.
    Step,
    /// A Catmull–Rom spline through the keys (tangents from the
    /// neighbouring keys, one-sided at the ends).
    Smooth,
}

impl Interpolation {
    /// The names the scene file uses, in the order errors list them.
    pub const NAMES: [&'static str; 3] = ["linear", "step", "smooth"];

    /// The interpolation a name in the file stands for.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Interpolation> {
        match name {
            "linear" => Some(Interpolation::Linear),
            "step" => Some(Interpolation::Step),
            "smooth" => Some(Interpolation::Smooth),
            _ => None,
        }
    }
}

/// Where a time falls among rising key times.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Span {
    /// At key `i` (exactly, or held before the first or after the last).
    At(usize),
    /// Between key `i` and key `i + 1`, the fraction `s` of the way (0 < s < 1).
    Between(usize, f64),
}

/// Where `time` falls among `times`, which rise strictly and are not empty.
#[must_use]
pub fn span(times: &[f64], time: f64) -> Span {
    let last = times.len() - 1;
    // A time that is not a number holds the first key.
    if time.is_nan() || time <= times[0] {
        return Span::At(0);
    }
    if time >= times[last] {
        return Span::At(last);
    }
    // The first key after `time`; there is one, and one at or before it.
    let next = times.partition_point(|t| *t <= time);
    let i = next - 1;
    if times[i] == time {
        return Span::At(i);
    }
    Span::Between(i, (time - times[i]) / (times[next] - times[i]))
}

/// A keyed list of numbers (a number is a list of one) at `time`: `values[k]`
/// is the value of key `k` at `times[k]`; every value has the same length.
#[must_use]
pub fn numbers_at(
    times: &[f64],
    values: &[Vec<f64>],
    interpolation: Interpolation,
    time: f64,
) -> Vec<f64> {
    match span(times, time) {
        Span::At(k) => values[k].clone(),
        Span::Between(k, s) => match interpolation {
            Interpolation::Step => values[k].clone(),
            Interpolation::Linear => values[k]
                .iter()
                .zip(&values[k + 1])
                .map(|(a, b)| a * (1.0 - s) + b * s)
                .collect(),
            Interpolation::Smooth => {
                let (m0, m1) = (tangent(times, values, k), tangent(times, values, k + 1));
                let h = times[k + 1] - times[k];
                (0..values[k].len())
                    .map(|j| hermite(values[k][j], h * m0[j], values[k + 1][j], h * m1[j], s))
                    .collect()
            }
        },
    }
}

/// The cubic Hermite curve from `p0` (leaving with tangent `m0`, per unit
/// of `s`) to `p1` (arriving with tangent `m1`) at the fraction `s`.
pub fn hermite<T>(p0: T, m0: T, p1: T, m1: T, s: f64) -> T
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
{
    let (s2, s3) = (s * s, s * s * s);
    p0 * (2.0 * s3 - 3.0 * s2 + 1.0)
        + m0 * (s3 - 2.0 * s2 + s)
        + p1 * (-2.0 * s3 + 3.0 * s2)
        + m1 * (s3 - s2)
}

/// The Catmull–Rom tangent at key `k` (per second): the slope between its
/// neighbours, or to its one neighbour at an end.
fn tangent(times: &[f64], values: &[Vec<f64>], k: usize) -> Vec<f64> {
    let (a, b) = (k.saturating_sub(1), (k + 1).min(times.len() - 1));
    let dt = times[b] - times[a];
    values[a]
        .iter()
        .zip(&values[b])
        .map(|(pa, pb)| (pb - pa) / dt)
        .collect()
}

/// A rotation keyed by axis and angle (degrees) at `time`: spherical
/// interpolation between neighbouring keys along the shorter arc (`linear`),
/// held (`step`), or a Catmull–Rom spline of the quaternions, normalised
/// (`smooth`). Returns the axis and angle; a rotation by nothing keeps the
/// axis of the key before it.
#[must_use]
pub fn rotation_at(
    times: &[f64],
    keys: &[(DVec3, f64)],
    interpolation: Interpolation,
    time: f64,
) -> (DVec3, f64) {
    let (k, s) = match span(times, time) {
        Span::At(k) => return keys[k],
        Span::Between(k, s) => (k, s),
    };
    if interpolation == Interpolation::Step {
        return keys[k];
    }
    // Each quaternion on the side of the one before it, so that splines and
    // slerps take the shorter way.
    let mut quats: Vec<DQuat> = Vec::with_capacity(keys.len());
    for (axis, angle) in keys {
        let q = DQuat::from_axis_angle(axis.normalize(), angle.to_radians());
        let q = match quats.last() {
            Some(prev) if prev.dot(q) < 0.0 => -q,
            _ => q,
        };
        quats.push(q);
    }
    let q = match interpolation {
        Interpolation::Smooth => {
            let values: Vec<Vec<f64>> = quats.iter().map(|q| q.to_array().to_vec()).collect();
            let v = numbers_at(times, &values, Interpolation::Smooth, time);
            DQuat::from_array([v[0], v[1], v[2], v[3]]).normalize()
        }
        _ => quats[k].slerp(quats[k + 1], s),
    };
    let (axis, angle) = q.to_axis_angle();
    if angle.abs() < 1e-12 || !axis.is_finite() {
        return (keys[k].0, 0.0);
    }
    (axis, angle.to_degrees())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TIMES: [f64; 3] = [0.0, 1.0, 3.0];

    fn keys() -> Vec<Vec<f64>> {
        vec![vec![0.0, 10.0], vec![2.0, 20.0], vec![0.0, 40.0]]
    }

    #[test]
    fn spans_hold_at_the_ends_and_find_the_segment() {
        assert_eq!(span(&TIMES, -1.0), Span::At(0));
        assert_eq!(span(&TIMES, 0.0), Span::At(0));
        assert_eq!(span(&TIMES, 1.0), Span::At(1));
        assert_eq!(span(&TIMES, 2.0), Span::Between(1, 0.5));
        assert_eq!(span(&TIMES, 9.0), Span::At(2));
        assert_eq!(span(&[5.0], 0.0), Span::At(0));
        assert_eq!(span(&[5.0], 7.0), Span::At(0));
        assert_eq!(span(&TIMES, f64::NAN), Span::At(0));
        assert_eq!(span(&TIMES, f64::INFINITY), Span::At(2));
    }

    #[test]
    fn linear_and_step_between_keys() {
        let v = keys();
        assert_eq!(
            numbers_at(&TIMES, &v, Interpolation::Linear, 0.25),
            [0.5, 12.5]
        );
        assert_eq!(
            numbers_at(&TIMES, &v, Interpolation::Linear, 2.5),
            [0.5, 35.0]
        );
        assert_eq!(
            numbers_at(&TIMES, &v, Interpolation::Step, 2.9),
            [2.0, 20.0]
        );
        // Keys are met exactly, whatever the interpolation.
        for i in Interpolation::NAMES.map(|n| Interpolation::from_name(n).unwrap()) {
            assert_eq!(numbers_at(&TIMES, &v, i, 1.0), [2.0, 20.0]);
            assert_eq!(numbers_at(&TIMES, &v, i, 3.0), [0.0, 40.0]);
            assert_eq!(numbers_at(&TIMES, &v, i, -5.0), [0.0, 10.0]);
        }
    }

    #[test]
    fn smooth_is_the_catmull_rom_hermite_spline() {
        let v = keys();
        // Segment 0..1: tangents (2 - 0)/1 = 2 at key 0 (one-sided) and
        // (0 - 0)/3 = 0 at key 1; h = 1, s = 0.5: h00 = h01 = 0.5,
        // h10 = 0.125, h11 = -0.125: 0.5*0 + 0.125*2 + 0.5*2 - 0.125*0 = 1.25.
        let mid = numbers_at(&TIMES, &v, Interpolation::Smooth, 0.5);
        assert!((mid[0] - 1.25).abs() < 1e-12, "{mid:?}");
        // Second channel: tangents 10 and (40 - 10)/3 = 10: a straight line.
        assert!((mid[1] - 15.0).abs() < 1e-12, "{mid:?}");
        // Segment 1..3 at s = 0.5 (t = 2): h = 2, m1 = 0, m2 = (0 - 2)/2 = -1:
        // 0.5*2 + 0.125*2*0 + 0.5*0 - 0.125*2*(-1) = 1.25.
        let late = numbers_at(&TIMES, &v, Interpolation::Smooth, 2.0);
        assert!((late[0] - 1.25).abs() < 1e-12, "{late:?}");
    }

    #[test]
    fn rotations_slerp_along_the_shorter_arc() {
        let y = DVec3::Y;
        let (axis, angle) = rotation_at(
            &[0.0, 1.0],
            &[(y, 0.0), (y, 90.0)],
            Interpolation::Linear,
            0.5,
        );
        assert!((angle - 45.0).abs() < 1e-9 && (axis - y).length() < 1e-12);
        // From 170° to -170° about y the short way passes 180°, not 0°.
        let (axis, angle) = rotation_at(
            &[0.0, 1.0],
            &[(y, 170.0), (y, -170.0)],
            Interpolation::Linear,
            0.5,
        );
        let q = DQuat::from_axis_angle(axis, angle.to_radians());
        let half_turn = DQuat::from_axis_angle(y, std::f64::consts::PI);
        assert!(q.dot(half_turn).abs() > 1.0 - 1e-12, "{axis} {angle}");
        // Between two axes: the rotation halfway takes x to the halfway
        // point of where the two keys take it.
        let keys = [(DVec3::Z, 90.0), (DVec3::Y, 90.0)];
        let (axis, angle) = rotation_at(&[0.0, 2.0], &keys, Interpolation::Linear, 1.0);
        let q = DQuat::from_axis_angle(axis, angle.to_radians());
        let a = DQuat::from_axis_angle(DVec3::Z, 90f64.to_radians());
        let b = DQuat::from_axis_angle(DVec3::Y, 90f64.to_radians());
        let expected = a.slerp(b, 0.5);
        assert!(q.dot(expected).abs() > 1.0 - 1e-12);
        assert_eq!(
            rotation_at(&[0.0, 2.0], &keys, Interpolation::Step, 1.5),
            keys[0]
        );
    }

    #[test]
    fn the_clock_counts_frames_in_seconds() {
        let c = Clock {
            frames: 48,
            fps: 24.0,
        };
        assert_eq!(c.time(0), 0.0);
        assert_eq!(c.time(12), 0.5);
    }
}
