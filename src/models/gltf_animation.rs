//! glTF animations: the keyframes of a file's samplers, read and checked,
//! and the poses of its nodes at a time.
//!
//! Every animation of the file plays at once, from time 0 in seconds (the
//! clock of the scene's `animation`); the glTF specification leaves it to the
//! application which animations play, and this is what lets one file whose
//! objects each have their own animation (as Blender exports its actions)
//! move as it does in the program that made it. Where two channels target
//! the same property of the same node, the later in the file wins (a later
//! animation over an earlier one, a later channel of one animation over an
//! earlier one, which the format forbids anyway).
//!
//! A channel sets its node's translation, rotation or scale; the node's
//! other properties keep their values at rest, and its local transform is
//! translation × rotation × scale. Between keys a sampler interpolates as
//! the specification's appendix C says:
//!
//! - `STEP` holds each key's value until the next key;
//! - `LINEAR` mixes linearly, rotations by spherical interpolation along the
//!   shorter arc (the keys' quaternions normalised first);
//! - `CUBICSPLINE` keys hold an in-tangent, a value and an out-tangent; a
//!   segment is the Hermite curve of its two values and the tangents beside
//!   them scaled by its length in seconds, and a rotation is normalised
//!   after.
//!
//! Before the first key a property holds the first key's value, after the
//! last the last's. A pose whose transform is singular (a scale keyed to 0)
//! has no transform at that time: the node and all below it are not drawn
//! then. Morph target weights are not played (the import notes them).
//!
//! A sampler's key times must be finite, not negative and rising; it must
//! have one value per key (three with `CUBICSPLINE`), finite, of the type the
//! format allows for its property (float VEC3 translations and scales,
//! float or normalized integer VEC4 rotations); a channel must target a node
//! of the scene read. Anything else is an error naming the sampler's
//! `input` or `output`, or the channel's `target`. Accessors are checked as
//! mesh accessors are, each decoded once, and all of them together within a
//! budget of values per byte of the file and its buffers.

use super::gltf_checks::{self, Buffer, Use};
use super::gltf_meshes::read_values;
use super::{ModelError, Place};
use crate::animation::{Span, hermite, span};
use crate::limits::{GLTF_DECODED_PER_BYTE, GLTF_MIN_DECODED};
use crate::math::{DMat4, DVec3, Transform};
use glam::{DQuat, DVec4};
use gltf::json::animation::{Interpolation as JsonInterpolation, Property};
use gltf::json::validation::Checked;
use std::collections::{HashMap, HashSet};
use std::ops::{Add, Mul};
use std::path::Path;
use std::sync::Arc;

/// How a sampler fills the time between its keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Interpolation {
    /// Each key's value until the next key.
    Step,
    /// A linear mix (spherical for rotations).
    Linear,
    /// A cubic Hermite spline through the values with the keys' tangents.
    CubicSpline,
}

/// The keyframes of one animated property: rising times and their values;
/// with [`Interpolation::CubicSpline`] three values a key (in-tangent,
/// value, out-tangent).
#[derive(Clone, Debug)]
pub(super) struct Track<T> {
    interpolation: Interpolation,
    times: Arc<[f64]>,
    values: Arc<[T]>,
}

impl<T> Track<T> {
    /// The time of the last key.
    fn end(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }
}

/// The value of the keys at `time`: `times` rising and not empty, `values`
/// one a key (three with `CubicSpline`: in-tangent, value, out-tangent),
/// `linear` the mix of two values by a fraction.
pub(super) fn sample<T>(
    interpolation: Interpolation,
    times: &[f64],
    values: &[T],
    time: f64,
    linear: impl Fn(T, T, f64) -> T,
) -> T
where
    T: Copy + Add<Output = T> + Mul<f64, Output = T>,
{
    let cubic = interpolation == Interpolation::CubicSpline;
    let value = |k: usize| if cubic { values[3 * k + 1] } else { values[k] };
    match span(times, time) {
        Span::At(k) => value(k),
        Span::Between(key, s) => match interpolation {
            Interpolation::Step => value(key),
            Interpolation::Linear => linear(value(key), value(key + 1), s),
            Interpolation::CubicSpline => {
                let length = times[key + 1] - times[key];
                hermite(
                    value(key),
                    values[3 * key + 2] * length,
                    value(key + 1),
                    values[3 * (key + 1)] * length,
                    s,
                )
            }
        },
    }
}

/// The linear mix of `a` and `b` at the fraction `s`.
pub(super) fn lerp(a: DVec3, b: DVec3, s: f64) -> DVec3 {
    a * (1.0 - s) + b * s
}

/// The spherical interpolation of quaternions `a` and `b` (x, y, z, w; any
/// non-zero length) at the fraction `s`, along the shorter arc: where
/// `a · b < 0`, `−b` (the same rotation) stands for `b`. A unit quaternion.
pub(super) fn slerp(a: DVec4, b: DVec4, s: f64) -> DVec4 {
    let (a, mut b) = (a.normalize_or_zero(), b.normalize_or_zero());
    if a.dot(b) < 0.0 {
        b = -b;
    }
    // The angle between them on the sphere, accurate at every size (acos of
    // the dot product loses half its digits near 0).
    let angle = 2.0 * (a - b).length().atan2((a + b).length());
    let sin = angle.sin();
    let mixed = if sin < 1e-9 {
        // So close that the chord is the arc to the last digit.
        a * (1.0 - s) + b * s
    } else {
        a * (((1.0 - s) * angle).sin() / sin) + b * ((s * angle).sin() / sin)
    };
    mixed.normalize_or_zero()
}

/// A node's properties at rest, where no channel sets them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Rest {
    pub translation: DVec3,
    /// x, y, z, w.
    pub rotation: DVec4,
    pub scale: DVec3,
}

/// The channels that set one node's properties.
#[derive(Clone, Debug, Default)]
pub(super) struct Tracks {
    translation: Option<Track<DVec3>>,
    rotation: Option<Track<DVec4>>,
    scale: Option<Track<DVec3>>,
}

/// How a node moves: its rest and the tracks that replace parts of it.
#[derive(Clone, Debug)]
pub(super) struct Motion {
    rest: Rest,
    tracks: Tracks,
}

impl Motion {
    pub(super) fn new(rest: Rest, tracks: Tracks) -> Self {
        Motion { rest, tracks }
    }

    /// The node's local matrix at `time` (translation × rotation × scale),
    /// or `None` if its rotation has no length then.
    pub(super) fn local_at(&self, time: f64) -> Option<DMat4> {
        let Tracks {
            translation,
            rotation,
            scale,
        } = &self.tracks;
        let vec3 = |track: &Option<Track<DVec3>>, rest| {
            track.as_ref().map_or(rest, |k| {
                sample(k.interpolation, &k.times, &k.values, time, lerp)
            })
        };
        let translation = vec3(translation, self.rest.translation);
        let scale = vec3(scale, self.rest.scale);
        let rotation = rotation.as_ref().map_or(self.rest.rotation, |k| {
            sample(k.interpolation, &k.times, &k.values, time, slerp)
        });
        let rotation = DQuat::from_vec4(rotation.try_normalize()?);
        Some(DMat4::from_scale_rotation_translation(
            scale,
            rotation,
            translation,
        ))
    }

    /// The node's transform at `time`, or `None` where it is singular.
    pub(super) fn transform_at(&self, time: f64) -> Option<Transform> {
        Transform::from_matrix(self.local_at(time)?).ok()
    }

    /// The time of its last key.
    pub(super) fn end(&self) -> f64 {
        let Tracks {
            translation,
            rotation,
            scale,
        } = &self.tracks;
        [
            translation.as_ref().map(Track::end),
            rotation.as_ref().map(Track::end),
            scale.as_ref().map(Track::end),
        ]
        .into_iter()
        .flatten()
        .fold(0.0, f64::max)
    }
}

/// A node's local transform: fixed, or moving.
#[derive(Clone, Debug)]
pub(super) enum Local {
    Fixed(DMat4),
    Moving(Arc<Motion>),
}

/// Where a node's space sits in the file's world: the chain of its
/// ancestors' local transforms and its own, shared with its ancestors' (so
/// a node costs one link), fixed stretches multiplied out.
#[derive(Clone, Debug, Default)]
pub(super) struct Placement(Option<Arc<Link>>);

#[derive(Debug)]
struct Link {
    above: Placement,
    local: Local,
}

impl Placement {
    /// The placement of a child with transform `local` in this space.
    pub(super) fn then(&self, local: Local) -> Placement {
        if let (Some(link), Local::Fixed(child)) = (&self.0, &local)
            && let Local::Fixed(parent) = &link.local
        {
            return Placement(Some(Arc::new(Link {
                above: link.above.clone(),
                local: Local::Fixed(*parent * *child),
            })));
        }
        Placement(Some(Arc::new(Link {
            above: self.clone(),
            local,
        })))
    }

    /// `world_from_node` at `time`, or `None` where it or an ancestor is
    /// singular then (and not drawn).
    pub(super) fn world_at(&self, time: f64) -> Option<DMat4> {
        let mut world: Option<DMat4> = None;
        let mut at = &self.0;
        while let Some(link) = at {
            let local = match &link.local {
                Local::Fixed(m) => *m,
                Local::Moving(motion) => *motion.transform_at(time)?.matrix(),
            };
            world = Some(world.map_or(local, |below| local * below));
            at = &link.above.0;
        }
        Some(world.unwrap_or(DMat4::IDENTITY))
    }
}

/// What a channel sets, as its tracks are stored.
#[derive(Clone, Debug)]
enum Keys {
    Vec3(Track<DVec3>),
    Rotation(Track<DVec4>),
}

/// The tracks of the nodes a file's animations move, by node, each with
/// the key of the last channel targeting it (for messages).
pub(super) type Moving = HashMap<usize, (Tracks, String)>;

/// Reads the channels of every animation of `gltf` that set a node's
/// translation, rotation or scale (morph target weights are passed over):
/// their samplers' accessors checked and decoded from `buffers`, at most
/// [`GLTF_DECODED_PER_BYTE`] values for each of the `held` bytes of the file
/// and its buffers; `in_scene` says, by node, whether the scene read holds
/// it.
pub(super) fn read_animations(
    path: &Path,
    gltf: &gltf::Gltf,
    buffers: &[Buffer],
    held: usize,
    in_scene: &[bool],
) -> Result<Moving, ModelError> {
    let root = gltf.document.as_json();
    let accessors: Vec<gltf::Accessor> = gltf.accessors().collect();
    let allowed = GLTF_DECODED_PER_BYTE
        .saturating_mul(held)
        .max(GLTF_MIN_DECODED);
    let mut reader = Reader {
        accessors: &accessors,
        buffers,
        checked: HashSet::new(),
        times: HashMap::new(),
        vec3: HashMap::new(),
        vec4: HashMap::new(),
        tracks: HashMap::new(),
        budget: allowed,
        allowed,
        held,
    };
    let mut moving = Moving::new();
    for (a, animation) in root.animations.iter().enumerate() {
        for (c, channel) in animation.channels.iter().enumerate() {
            let at = format!("animations[{a}].channels[{c}]");
            let fail = |key: &str, message: String| {
                ModelError::new(path, Some(Place::Key(format!("{at}.{key}"))), message)
            };
            let node = channel.target.node.value();
            if node >= root.nodes.len() {
                return Err(fail(
                    "target.node",
                    format!(
                        "node {node} does not exist, the file has {}",
                        root.nodes.len()
                    ),
                ));
            }
            let property = match channel.target.path {
                Checked::Valid(Property::MorphTargetWeights) => continue,
                Checked::Valid(p) => p,
                Checked::Invalid => {
                    return Err(fail(
                        "target.path",
                        "expected translation, rotation, scale or weights".into(),
                    ));
                }
            };
            // A node of another scene is not drawn, so its channel moves
            // nothing (Blender writes files with several scenes).
            if !in_scene.get(node).copied().unwrap_or(false) {
                continue;
            }
            // Checked by the crate's validation (`Gltf` is validated).
            let s = channel.sampler.value();
            let Some(sampler) = animation.samplers.get(s) else {
                return Err(fail(
                    "sampler",
                    format!("sampler {s} does not exist in the animation"),
                ));
            };
            let keys = reader
                .track(a, s, sampler, property)
                .map_err(|(key, message)| {
                    ModelError::new(
                        path,
                        Some(Place::Key(format!("animations[{a}].samplers[{s}].{key}"))),
                        message,
                    )
                })?;
            let entry = moving.entry(node).or_default();
            entry.1.clone_from(&at);
            match (property, keys) {
                (Property::Translation, Keys::Vec3(k)) => entry.0.translation = Some(k),
                (Property::Scale, Keys::Vec3(k)) => entry.0.scale = Some(k),
                (_, Keys::Rotation(k)) => entry.0.rotation = Some(k),
                // `track` reads a rotation for rotations only.
                (_, Keys::Vec3(_)) => {}
            }
        }
    }
    Ok(moving)
}

/// How many channels of `gltf` set morph target weights (which are not
/// played).
pub(super) fn weight_channels(gltf: &gltf::Gltf) -> usize {
    gltf.document
        .as_json()
        .animations
        .iter()
        .flat_map(|a| &a.channels)
        .filter(|c| matches!(c.target.path, Checked::Valid(Property::MorphTargetWeights)))
        .count()
}

/// Which nodes the tree of `scene` holds, by index, of `count` nodes.
pub(super) fn scene_members(scene: &gltf::Scene, count: usize) -> Vec<bool> {
    let mut member = vec![false; count];
    let mut stack: Vec<gltf::Node> = scene.nodes().collect();
    while let Some(node) = stack.pop() {
        // Visited once: a node reached twice is refused later, by the import.
        if let Some(seen) = member.get_mut(node.index())
            && !std::mem::replace(seen, true)
        {
            stack.extend(node.children());
        }
    }
    member
}

/// A sampler's fault: the key below the sampler (`input` or `output`) and
/// what is wrong.
type Fault = (&'static str, String);

/// The accessors and samplers read so far, each once.
struct Reader<'a> {
    accessors: &'a [gltf::Accessor<'a>],
    buffers: &'a [Buffer],
    checked: HashSet<(usize, u8)>,
    /// Key times, checked.
    times: HashMap<usize, Arc<[f64]>>,
    vec3: HashMap<usize, Arc<[DVec3]>>,
    vec4: HashMap<usize, Arc<[DVec4]>>,
    /// Samplers by animation, sampler and whether read as a rotation.
    tracks: HashMap<(usize, usize, bool), Keys>,
    /// How many more values may be decoded.
    budget: usize,
    allowed: usize,
    held: usize,
}

impl<'a> Reader<'a> {
    /// The keys of sampler `s` of animation `a`, read for `property`.
    fn track(
        &mut self,
        a: usize,
        s: usize,
        sampler: &gltf::json::animation::Sampler,
        property: Property,
    ) -> Result<Keys, Fault> {
        let rotation = property == Property::Rotation;
        if let Some(keys) = self.tracks.get(&(a, s, rotation)) {
            return Ok(keys.clone());
        }
        let interpolation = match sampler.interpolation {
            Checked::Valid(JsonInterpolation::Step) => Interpolation::Step,
            Checked::Valid(JsonInterpolation::CubicSpline) => Interpolation::CubicSpline,
            // Validated by the crate; LINEAR is the default.
            _ => Interpolation::Linear,
        };
        let what = match property {
            Property::Translation => Use::Translations,
            Property::Rotation => Use::Rotations,
            _ => Use::Scales,
        };
        let input = self.accessor(sampler.input.value(), Use::KeyTimes, "input")?;
        let output = self.accessor(sampler.output.value(), what, "output")?;
        let per_key = if interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        if input.count().checked_mul(per_key) != Some(output.count()) {
            let rule = match interpolation {
                Interpolation::CubicSpline => {
                    "CUBICSPLINE asks for 3 values a key (in-tangent, value, out-tangent)"
                }
                Interpolation::Linear => "LINEAR asks for 1 value a key",
                Interpolation::Step => "STEP asks for 1 value a key",
            };
            return Err((
                "output",
                format!(
                    "accessor {} has {} values for the {} keys of the input; {rule}",
                    output.index(),
                    output.count(),
                    input.count()
                ),
            ));
        }
        let times = self.times(input)?;
        // What `sample` indexes by, whatever the decoder gave.
        let matches = |values: usize| !times.is_empty() && values == per_key * times.len();
        let unread = || ("output", "its values cannot be read".to_owned());
        let keys = if rotation {
            let values = self.vec4(output)?;
            if !matches(values.len()) {
                return Err(unread());
            }
            if interpolation != Interpolation::CubicSpline
                && let Some(k) = values.iter().position(|q| q.try_normalize().is_none())
            {
                return Err((
                    "output",
                    format!(
                        "value {k} of accessor {} is {:?}, which has no length and is no \
                         rotation",
                        output.index(),
                        values[k].to_array()
                    ),
                ));
            }
            Keys::Rotation(Track {
                interpolation,
                times,
                values,
            })
        } else {
            let values = self.vec3(output)?;
            if !matches(values.len()) {
                return Err(unread());
            }
            Keys::Vec3(Track {
                interpolation,
                times,
                values,
            })
        };
        self.tracks.insert((a, s, rotation), keys.clone());
        Ok(keys)
    }

    /// Accessor `index`, checked for `what` (it exists by the crate's
    /// validation).
    fn accessor(
        &mut self,
        index: usize,
        what: Use,
        key: &'static str,
    ) -> Result<&'a gltf::Accessor<'a>, Fault> {
        let accessors = self.accessors;
        let Some(accessor) = accessors.get(index) else {
            return Err((
                key,
                format!(
                    "accessor {index} does not exist, the file has {}",
                    accessors.len()
                ),
            ));
        };
        if self.checked.insert((index, what as u8)) {
            gltf_checks::check_accessor(accessor, what, self.buffers, false)
                .map_err(|m| (key, m))?;
        }
        Ok(accessor)
    }

    /// Takes `n` values from the budget.
    fn spend(&mut self, n: usize, key: &'static str) -> Result<(), Fault> {
        match self.budget.checked_sub(n) {
            Some(left) => {
                self.budget = left;
                Ok(())
            }
            None => Err((
                key,
                format!(
                    "the file's animations come to more than {} key values, \
                     {GLTF_DECODED_PER_BYTE} for each of the {} bytes the file and its \
                     buffers hold",
                    self.allowed, self.held
                ),
            )),
        }
    }

    /// The key times of a checked input accessor, decoded once and checked
    /// (finite, not negative, rising).
    fn times(&mut self, accessor: &gltf::Accessor) -> Result<Arc<[f64]>, Fault> {
        if let Some(times) = self.times.get(&accessor.index()) {
            return Ok(times.clone());
        }
        self.spend(accessor.count(), "input")?;
        let buffers = self.buffers;
        let items = gltf::accessor::Iter::<f32>::new(accessor.clone(), |b| {
            buffers.get(b.index()).map(|d| d.as_slice())
        })
        .ok_or(("input", "its values cannot be read".to_owned()))?;
        let mut times = Vec::new();
        times
            .try_reserve_exact(accessor.count())
            .map_err(|_| ("input", "not enough memory for its key times".to_owned()))?;
        times.extend(items.map(f64::from));
        check_times(&times)
            .map_err(|m| ("input", format!("accessor {}: {m}", accessor.index())))?;
        let times: Arc<[f64]> = times.into();
        self.times.insert(accessor.index(), times.clone());
        Ok(times)
    }

    /// The values of a checked VEC3 output accessor, decoded once.
    fn vec3(&mut self, accessor: &gltf::Accessor) -> Result<Arc<[DVec3]>, Fault> {
        if let Some(values) = self.vec3.get(&accessor.index()) {
            return Ok(values.clone());
        }
        let values: Arc<[DVec3]> = self
            .decode::<3>(accessor)?
            .into_iter()
            .map(DVec3::from_array)
            .collect();
        self.vec3.insert(accessor.index(), values.clone());
        Ok(values)
    }

    /// The values of a checked VEC4 output accessor, decoded once.
    fn vec4(&mut self, accessor: &gltf::Accessor) -> Result<Arc<[DVec4]>, Fault> {
        if let Some(values) = self.vec4.get(&accessor.index()) {
            return Ok(values.clone());
        }
        let values: Arc<[DVec4]> = self
            .decode::<4>(accessor)?
            .into_iter()
            .map(DVec4::from_array)
            .collect();
        self.vec4.insert(accessor.index(), values.clone());
        Ok(values)
    }

    /// The values of a checked output accessor, each finite.
    fn decode<const N: usize>(&mut self, accessor: &gltf::Accessor) -> Result<Vec<[f64; N]>, Fault>
    where
        [f32; N]: gltf::accessor::Item,
        [i8; N]: gltf::accessor::Item,
        [u8; N]: gltf::accessor::Item,
        [i16; N]: gltf::accessor::Item,
        [u16; N]: gltf::accessor::Item,
    {
        self.spend(accessor.count(), "output")?;
        let values = read_values::<N>(accessor, self.buffers)
            .map_err(|m| ("output", m))?
            .ok_or(("output", "its values cannot be read".to_owned()))?;
        if let Some(k) = values.iter().position(|v| !v.iter().all(|x| x.is_finite())) {
            return Err((
                "output",
                format!(
                    "value {k} of accessor {} is {:?}, not finite",
                    accessor.index(),
                    values[k]
                ),
            ));
        }
        Ok(values)
    }
}

/// Checks that key times are finite, not negative and rising.
fn check_times(times: &[f64]) -> Result<(), String> {
    for (k, &t) in times.iter().enumerate() {
        if !t.is_finite() {
            return Err(format!("key {k} is at {t} s; key times must be finite"));
        }
        if t < 0.0 {
            return Err(format!(
                "key {k} is at {t} s; key times must not be negative"
            ));
        }
        if k > 0 && t <= times[k - 1] {
            return Err(format!(
                "key {k} is at {t} s, not after key {} at {} s; key times must rise",
                k - 1,
                times[k - 1]
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, FRAC_PI_8};

    const TIMES: [f64; 3] = [1.0, 2.0, 4.0];

    fn vec3(interpolation: Interpolation, values: &[DVec3], time: f64) -> DVec3 {
        sample(interpolation, &TIMES, values, time, lerp)
    }

    fn close(a: DVec4, b: DVec4) -> bool {
        (a - b).abs().max_element() < 1e-12
    }

    /// The quaternion (x, y, z, w) of a turn by `angle` about unit `axis`.
    fn turn(axis: DVec3, angle: f64) -> DVec4 {
        (axis * (angle / 2.0).sin()).extend((angle / 2.0).cos())
    }

    #[test]
    fn linear_keys_mix_at_the_fraction_of_their_segment() {
        let values = [
            DVec3::ZERO,
            DVec3::new(2.0, 0.0, -4.0),
            DVec3::new(2.0, 6.0, 0.0),
        ];
        let at = |t| vec3(Interpolation::Linear, &values, t);
        assert_eq!(at(0.0), values[0]);
        assert_eq!(at(1.5), DVec3::new(1.0, 0.0, -2.0));
        assert_eq!(at(1.25), DVec3::new(0.5, 0.0, -1.0));
        assert_eq!(at(2.0), values[1]);
        // A quarter of the way along the segment of 2 s from 2 to 4.
        assert_eq!(at(2.5), DVec3::new(2.0, 1.5, -3.0));
        assert_eq!(at(4.0), values[2]);
        assert_eq!(at(10.0), values[2]);
    }

    #[test]
    fn step_keys_hold_until_the_next_key() {
        let values = [DVec3::X, DVec3::Y, DVec3::Z];
        let at = |t| vec3(Interpolation::Step, &values, t);
        assert_eq!(at(0.5), DVec3::X);
        assert_eq!(at(1.0), DVec3::X);
        assert_eq!(at(1.999), DVec3::X);
        assert_eq!(at(2.0), DVec3::Y);
        assert_eq!(at(3.9), DVec3::Y);
        assert_eq!(at(4.0), DVec3::Z);
        assert_eq!(at(5.0), DVec3::Z);
    }

    #[test]
    fn cubic_spline_keys_follow_the_hermite_curve_with_scaled_tangents() {
        // Keys at 1, 2 and 4 s: (in-tangent, value, out-tangent) each.
        let (v0, v1, v2) = (
            DVec3::ZERO,
            DVec3::new(4.0, 0.0, 0.0),
            DVec3::new(4.0, 2.0, 0.0),
        );
        let (b0, a1, b1, a2) = (
            DVec3::new(0.0, 3.0, 0.0),
            DVec3::new(0.0, -3.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 8.0),
        );
        let values = [
            DVec3::splat(99.0),
            v0,
            b0,
            a1,
            v1,
            b1,
            a2,
            v2,
            DVec3::splat(-99.0),
        ];
        let at = |t| vec3(Interpolation::CubicSpline, &values, t);
        // At and outside the keys, the values (never the tangents).
        assert_eq!(at(0.0), v0);
        assert_eq!(at(1.0), v0);
        assert_eq!(at(2.0), v1);
        assert_eq!(at(4.0), v2);
        assert_eq!(at(9.0), v2);
        // At 1.25 s: s = 1/4 of a 1 s segment; the Hermite weights are
        // h00 = 2s³ − 3s² + 1 = 27/32, h10 = s³ − 2s² + s = 9/64,
        // h01 = −2s³ + 3s² = 5/32, h11 = s³ − s² = −3/64.
        let expected =
            v0 * (27.0 / 32.0) + b0 * (9.0 / 64.0) + v1 * (5.0 / 32.0) + a1 * (-3.0 / 64.0);
        assert!((at(1.25) - expected).length() < 1e-12);
        assert!((at(1.25) - DVec3::new(0.625, 0.5625, 0.0)).length() < 1e-12);
        // At 3 s: s = 1/2 of a 2 s segment, tangents times 2: h00 = h01 =
        // 1/2, h10 = 1/8, h11 = −1/8.
        let expected = v1 * 0.5 + b1 * (2.0 / 8.0) + v2 * 0.5 + a2 * (-2.0 / 8.0);
        assert!((at(3.0) - expected).length() < 1e-12);
        assert!((at(3.0) - DVec3::new(4.25, 1.0, -2.0)).length() < 1e-12);
    }

    #[test]
    fn slerp_halfway_is_the_half_angle_rotation() {
        let (a, b) = (turn(DVec3::Y, 0.0), turn(DVec3::Y, FRAC_PI_2));
        assert!(close(slerp(a, b, 0.5), turn(DVec3::Y, FRAC_PI_4)));
        assert!(close(
            slerp(a, b, 0.5),
            DVec4::new(0.0, FRAC_PI_8.sin(), 0.0, FRAC_PI_8.cos())
        ));
        assert!(close(slerp(a, b, 0.25), turn(DVec3::Y, FRAC_PI_8)));
        assert!(close(slerp(a, b, 0.0), a));
        assert!(close(slerp(a, b, 1.0), b));
        // Keys of other lengths are normalised first.
        assert!(close(
            slerp(a * 3.0, b * 0.5, 0.5),
            turn(DVec3::Y, FRAC_PI_4)
        ));
        // About a tilted axis, from a turn that is not the identity.
        let axis = DVec3::new(1.0, 2.0, -2.0) / 3.0;
        let (c, d) = (turn(axis, 0.3), turn(axis, 1.9));
        assert!(close(slerp(c, d, 0.5), turn(axis, 1.1)));
        // Equal keys, and keys a hair apart.
        assert!(close(slerp(c, c, 0.7), c));
        let e = turn(axis, 0.3 + 1e-12);
        assert!(close(slerp(c, e, 0.5), turn(axis, 0.3 + 5e-13)));
    }

    #[test]
    fn slerp_takes_the_shorter_arc() {
        // 0° and 270° about z: the quaternions' dot product is negative
        // (cos 135°), and the shorter way is back through −45°.
        let (a, b) = (turn(DVec3::Z, 0.0), turn(DVec3::Z, 3.0 * FRAC_PI_2));
        assert!(a.dot(b) < 0.0);
        let mid = slerp(a, b, 0.5);
        let expected = turn(DVec3::Z, -FRAC_PI_4);
        assert!(close(mid, expected), "{mid} {expected}");
        // A key and its negation are the same rotation: no turn between.
        let c = turn(DVec3::X, 1.0);
        assert!(close(slerp(c, -c, 0.5), c));
    }

    #[test]
    fn rotations_by_each_interpolation_are_unit_quaternions() {
        let times = [0.0, 1.0];
        let (a, b) = (turn(DVec3::Y, 0.0), turn(DVec3::Y, FRAC_PI_2));
        let linear = sample(Interpolation::Linear, &times, &[a, b], 0.5, slerp);
        assert!(close(linear, turn(DVec3::Y, FRAC_PI_4)));
        let step = sample(Interpolation::Step, &times, &[a, b], 0.99, slerp);
        assert_eq!(step, a);
        // A spline with zero tangents between the two: the components mix
        // by the Hermite weights, 1/2 each at s = 1/2, and the result is
        // normalised by the motion (a · 0.5 + b · 0.5 is the half turn's
        // direction, of length cos 22.5°).
        let spline = [DVec4::ZERO, a, DVec4::ZERO, DVec4::ZERO, b, DVec4::ZERO];
        let mixed = sample(Interpolation::CubicSpline, &times, &spline, 0.5, slerp);
        assert!(close(mixed, (a + b) * 0.5));
        assert!(close(mixed.normalize(), turn(DVec3::Y, FRAC_PI_4)));
    }

    fn track<T>(interpolation: Interpolation, times: &[f64], values: Vec<T>) -> Track<T> {
        Track {
            interpolation,
            times: times.into(),
            values: values.into(),
        }
    }

    #[test]
    fn a_motion_replaces_the_rest_where_it_has_tracks() {
        let rest = Rest {
            translation: DVec3::new(0.0, 0.0, -3.0),
            rotation: turn(DVec3::X, FRAC_PI_2),
            scale: DVec3::ONE,
        };
        let scale = track(
            Interpolation::Step,
            &[0.5, 1.5, 3.0],
            vec![DVec3::splat(2.0), DVec3::new(1.0, 3.0, 1.0), DVec3::ZERO],
        );
        let motion = Motion::new(
            rest,
            Tracks {
                scale: Some(scale),
                ..Tracks::default()
            },
        );
        let expected = |s: DVec3| {
            DMat4::from_translation(rest.translation)
                * DMat4::from_rotation_x(FRAC_PI_2)
                * DMat4::from_scale(s)
        };
        let local = motion.local_at(1.0).unwrap();
        assert!(
            local.abs_diff_eq(expected(DVec3::splat(2.0)), 1e-12),
            "{local}"
        );
        let local = motion.local_at(2.0).unwrap();
        assert!(local.abs_diff_eq(expected(DVec3::new(1.0, 3.0, 1.0)), 1e-12));
        // Scaled to nothing: a matrix, but no transform.
        assert!(motion.local_at(3.0).is_some());
        assert_eq!(motion.transform_at(3.0), None);
        assert!(motion.transform_at(2.9).is_some());
        assert_eq!(motion.end(), 3.0);
    }

    #[test]
    fn placements_compose_fixed_and_moving_links() {
        let moving = Motion::new(
            Rest {
                translation: DVec3::ZERO,
                rotation: DVec4::W,
                scale: DVec3::ONE,
            },
            Tracks {
                translation: Some(track(
                    Interpolation::Linear,
                    &[0.0, 1.0],
                    vec![DVec3::ZERO, DVec3::new(0.0, 2.0, 0.0)],
                )),
                ..Tracks::default()
            },
        );
        let placement = Placement::default()
            .then(Local::Fixed(DMat4::from_translation(DVec3::X)))
            .then(Local::Fixed(DMat4::from_scale(DVec3::splat(2.0))))
            .then(Local::Moving(Arc::new(moving)))
            .then(Local::Fixed(DMat4::from_translation(DVec3::Z)));
        // The two fixed links above the moving one are one.
        let above = &placement.0.as_ref().unwrap().above;
        let moving_link = above.0.as_ref().unwrap();
        assert!(moving_link.above.0.as_ref().unwrap().above.0.is_none());
        let world = placement.world_at(0.5).unwrap();
        // x + 2 · ((0, 1, 0) + z) from the origin.
        let origin = world.transform_point3(DVec3::ZERO);
        assert!(
            (origin - DVec3::new(1.0, 2.0, 2.0)).length() < 1e-12,
            "{origin}"
        );
        assert_eq!(Placement::default().world_at(3.0), Some(DMat4::IDENTITY));
    }

    #[test]
    fn key_times_must_be_finite_not_negative_and_rising() {
        assert_eq!(check_times(&[0.0, 0.5, 2.0]), Ok(()));
        assert!(
            check_times(&[0.0, 1.0, 0.5])
                .unwrap_err()
                .contains("not after key 1")
        );
        assert!(
            check_times(&[0.0, 1.0, 1.0])
                .unwrap_err()
                .contains("must rise")
        );
        assert!(check_times(&[-1.0, 0.0]).unwrap_err().contains("negative"));
        assert!(
            check_times(&[0.0, f64::NAN])
                .unwrap_err()
                .contains("finite")
        );
    }
}
