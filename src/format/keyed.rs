//! Keyed values: `{ keys: [[t, value], ...], interpolation: ... }` anywhere a
//! number, a list of numbers, a colour or an axis-angle rotation may stand,
//! replaced in the tree by their value at one time before the tree is
//! decoded. The rest of the loader then reads a still, so a frame is built
//! exactly as the same scene written out at that time would be.

use super::ast::parse_hex_color;
use super::error::NodeError;
use super::path::{Segment, format_segments};
use super::tree::{NodeRef, Tree, Value};
use crate::animation::{Interpolation, numbers_at, rotation_at};
use crate::math::DVec3;

/// The top-level keys whose values may not be keyed: the picture's size,
/// samples and the clock itself stay the same through a sequence.
const UNKEYED: [&str; 2] = ["image", "animation"];

impl KeyedParts {
    /// Whether something other than the view is keyed.
    pub fn geometry(&self) -> bool {
        self.shared || !self.objects.is_empty()
    }

    /// Whether anything is keyed.
    pub fn any(&self) -> bool {
        self.view || self.geometry()
    }
}

/// The top-level keys whose keyed values change only the view of the scene
/// (what lights it and sees it), not its shapes or materials.
const VIEW: [&str; 5] = ["camera", "lights", "fog", "background", "ambient"];

/// What the file keys: something of the view (camera, lights, fog,
/// background, ambient), and something else (shapes, transforms,
/// materials).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(super) struct KeyedParts {
    pub view: bool,
    /// Whether a material or a define is keyed (so that what uses it may
    /// change anywhere in the scene).
    pub shared: bool,
    /// The top-level objects with a keyed value inside, by index, rising.
    pub objects: Vec<usize>,
}

/// The keyed values of a file: where each is, and what they key.
#[derive(Clone, Debug, Default)]
pub(super) struct Keyed {
    /// Each keyed mapping's node (its index in the tree as read from the
    /// text, which copies of the tree keep) and its scene path.
    values: Vec<(u32, Vec<Segment>)>,
    /// What they key.
    pub parts: KeyedParts,
}

/// Finds the keyed values of a file once, refusing one under `image` or
/// `animation`; each frame then only evaluates them ([`resolve`]).
pub(super) fn find(root: NodeRef) -> Result<Keyed, NodeError> {
    let mut keyed = Keyed::default();
    let parts = &mut keyed.parts;
    let values = &mut keyed.values;
    walk(root, &mut Vec::new(), &mut Vec::new(), &mut |node, path| {
        match path {
            [Step::Key(top), ..] if VIEW.contains(top) => parts.view = true,
            [Step::Key("objects"), Step::Index(i), ..] => {
                if parts.objects.last() != Some(i) {
                    parts.objects.push(*i);
                }
            }
            _ => parts.shared = true,
        }
        values.push((node.id(), segments(path)));
        Ok(())
    })?;
    Ok(keyed)
}

/// Replaces the keyed values of `tree` (found by [`find`] in the same
/// file) by their values at `time` (seconds).
pub(super) fn resolve(tree: &mut Tree, keyed: &Keyed, time: f64) -> Result<(), NodeError> {
    let mut plan = Vec::with_capacity(keyed.values.len());
    for (id, path) in &keyed.values {
        plan.push((*id, evaluate(tree.node(*id), path, time)?));
    }
    for (index, value) in plan {
        match value {
            Resolved::Same(source) => tree.set_same_as(index, source),
            Resolved::Numbers(v) if v.len() == 1 => tree.set_number(index, v[0]),
            Resolved::Numbers(v) => tree.set_numbers(index, &v),
            Resolved::AxisAngle(axis, angle) => {
                tree.set_axis_angle(index, axis.to_array(), angle);
            }
        }
    }
    Ok(())
}

/// What a keyed value is at a time.
enum Resolved {
    /// Exactly the value of one key (as written: an integer stays one).
    Same(u32),
    /// Numbers between keys (one for a keyed number).
    Numbers(Vec<f64>),
    /// A rotation between keys.
    AxisAngle(DVec3, f64),
}

/// A step of the path to a node, borrowed from the tree: the walk visits
/// every node, and owned segments are made only for what it finds.
#[derive(Clone, Copy)]
enum Step<'t> {
    Key(&'t str),
    Index(usize),
}

fn segments(path: &[Step]) -> Vec<Segment> {
    path.iter()
        .map(|s| match *s {
            Step::Key(k) => Segment::Key(k.to_owned()),
            Step::Index(i) => Segment::Index(i),
        })
        .collect()
}

/// Calls `found` on every keyed mapping below `node`, once each however
/// many aliases share it; a keyed value under `image` or `animation` is an
/// error.
fn walk<'t>(
    node: NodeRef<'t>,
    path: &mut Vec<Step<'t>>,
    seen: &mut Vec<bool>,
    found: &mut impl FnMut(NodeRef<'t>, &[Step<'t>]) -> Result<(), NodeError>,
) -> Result<(), NodeError> {
    let id = node.id() as usize;
    if seen.len() <= id {
        seen.resize(id + 1, false);
    }
    if std::mem::replace(&mut seen[id], true) {
        return Ok(());
    }
    match node.value() {
        Value::Map(entries) => {
            if is_keyed(node) {
                if let Some(Step::Key(top)) = path.first()
                    && UNKEYED.contains(top)
                {
                    return Err(NodeError::new(format!(
                        "`{top}` settings cannot be keyed: the picture's size, samples and the \
                         clock stay the same through a sequence"
                    ))
                    .at(node.location(), || format_segments(&segments(path))));
                }
                return found(node, path);
            }
            for i in 0..entries.len() {
                let (key, value) = entries.get(i).expect("index in range");
                let name = match key.value() {
                    Value::Str(s) => s,
                    _ => "?",
                };
                path.push(Step::Key(name));
                walk(value, path, seen, found)?;
                path.pop();
            }
        }
        Value::Seq(items) => {
            for i in 0..items.len() {
                path.push(Step::Index(i));
                walk(items.get(i).expect("index in range"), path, seen, found)?;
                path.pop();
            }
        }
        _ => {}
    }
    Ok(())
}

/// A mapping is a keyed value when it has `keys` holding a list; its other
/// keys are then checked by `evaluate`. (A material or define named `keys`
/// holds a mapping, so it is not taken for one.)
fn is_keyed(node: NodeRef) -> bool {
    let Value::Map(entries) = node.value() else {
        return false;
    };
    entries
        .find("keys")
        .is_some_and(|k| matches!(k.value(), Value::Seq(_)))
}

fn error(node: NodeRef, path: &[Segment], extra: &[Segment], message: String) -> NodeError {
    NodeError::new(message).at(node.location(), || {
        let mut full = path.to_vec();
        full.extend_from_slice(extra);
        format_segments(&full)
    })
}

/// The keyed value `node` at `time`.
fn evaluate(node: NodeRef, path: &[Segment], time: f64) -> Result<Resolved, NodeError> {
    let Value::Map(entries) = node.value() else {
        unreachable!("only keyed mappings are evaluated")
    };
    let mut interpolation = Interpolation::default();
    for i in 0..entries.len() {
        let (key, value) = entries.get(i).expect("index in range");
        match key.value() {
            Value::Str("keys") => {}
            Value::Str("interpolation") => {
                let Value::Str(name) = value.value() else {
                    return Err(error(
                        value,
                        path,
                        &[Segment::Key("interpolation".into())],
                        format!(
                            "expected one of linear, step, smooth, found {}",
                            value.describe()
                        ),
                    ));
                };
                interpolation = Interpolation::from_name(name).ok_or_else(|| {
                    error(
                        value,
                        path,
                        &[Segment::Key("interpolation".into())],
                        format!(
                            "unknown interpolation `{}`: expected one of linear, step, smooth",
                            crate::text::for_terminal(name, 40)
                        ),
                    )
                    .with_suggestion(crate::text::closest(name, Interpolation::NAMES))
                })?;
            }
            _ => {
                let shown = match key.value() {
                    Value::Str(s) => crate::text::for_terminal(s, 40),
                    _ => key.describe(),
                };
                return Err(error(
                    key,
                    path,
                    &[],
                    format!(
                        "unknown key `{shown}` in a keyed value: expected `keys` and optionally \
                         `interpolation`"
                    ),
                )
                .with_suggestion(crate::text::closest(&shown, ["keys", "interpolation"])));
            }
        }
    }
    let keys_node = entries.find("keys").expect("checked by is_keyed");
    let keys = read_keys(keys_node, path)?;
    let times: Vec<f64> = keys.iter().map(|k| k.time).collect();
    let span = crate::animation::span(&times, time);
    let exact = match span {
        crate::animation::Span::At(k) => Some(k),
        crate::animation::Span::Between(k, _) if interpolation == Interpolation::Step => Some(k),
        crate::animation::Span::Between(..) => None,
    };
    if let Some(k) = exact {
        return Ok(Resolved::Same(keys[k].node.id()));
    }
    match &keys[0].value {
        KeyValue::Numbers(_) => {
            let values: Vec<Vec<f64>> = keys
                .iter()
                .map(|k| match &k.value {
                    KeyValue::Numbers(v) => v.clone(),
                    KeyValue::Rotation(..) => unreachable!("checked to be of one kind"),
                })
                .collect();
            Ok(Resolved::Numbers(numbers_at(
                &times,
                &values,
                interpolation,
                time,
            )))
        }
        KeyValue::Rotation(..) => {
            let rotations: Vec<(DVec3, f64)> = keys
                .iter()
                .map(|k| match k.value {
                    KeyValue::Rotation(axis, angle) => (axis, angle),
                    KeyValue::Numbers(_) => unreachable!("checked to be of one kind"),
                })
                .collect();
            let (axis, angle) = rotation_at(&times, &rotations, interpolation, time);
            Ok(Resolved::AxisAngle(axis, angle))
        }
    }
}

/// One key: its time, its value as written, and that value read.
struct Key<'t> {
    time: f64,
    node: NodeRef<'t>,
    value: KeyValue,
}

/// A key's value: numbers (a colour written in hex decoded to linear), or a
/// rotation about an axis by degrees.
enum KeyValue {
    Numbers(Vec<f64>),
    Rotation(DVec3, f64),
}

const VALUE_KINDS: &str = "a number, a list of numbers, a colour (\"#rrggbb\" or a name) or \
                           `{ axis: [x, y, z], angle: degrees }`";

/// The keys of a keyed value, checked: `[t, value]` pairs, times finite and
/// rising, values all of one kind and size.
fn read_keys<'t>(node: NodeRef<'t>, path: &[Segment]) -> Result<Vec<Key<'t>>, NodeError> {
    let Value::Seq(items) = node.value() else {
        unreachable!("checked by is_keyed")
    };
    let at = |i: usize, more: Option<usize>| {
        let mut p = vec![Segment::Key("keys".into()), Segment::Index(i)];
        p.extend(more.map(Segment::Index));
        p
    };
    if items.len() == 0 {
        return Err(error(
            node,
            path,
            &[Segment::Key("keys".into())],
            "a keyed value needs at least one key `[time, value]`".into(),
        ));
    }
    let mut keys: Vec<Key<'t>> = Vec::with_capacity(items.len());
    let mut widest = 1;
    for i in 0..items.len() {
        let item = items.get(i).expect("index in range");
        let pair = match item.value() {
            Value::Seq(pair) if pair.len() == 2 => pair,
            _ => {
                return Err(error(
                    item,
                    path,
                    &at(i, None),
                    format!("expected a key `[time, value]`, found {}", item.describe()),
                ));
            }
        };
        let (t_node, v_node) = (pair.get(0).expect("2"), pair.get(1).expect("2"));
        let time = t_node.number().ok_or_else(|| {
            error(
                t_node,
                path,
                &at(i, Some(0)),
                format!(
                    "a key's time is a number of seconds, found {}",
                    t_node.describe()
                ),
            )
        })?;
        if let Some(prev) = keys.last()
            && time <= prev.time
        {
            return Err(error(
                t_node,
                path,
                &at(i, Some(0)),
                format!(
                    "keys must rise: key {i} at {time} s does not come after key {} at {} s",
                    i - 1,
                    prev.time
                ),
            ));
        }
        let value = key_value(v_node).ok_or_else(|| {
            error(
                v_node,
                path,
                &at(i, Some(1)),
                format!(
                    "a keyed value is {VALUE_KINDS}, found {}",
                    v_node.describe()
                ),
            )
        })?;
        if let Some(first) = keys.first() {
            // A single number stands for as many as the others hold (a grey
            // level beside colours, a uniform scale beside vectors).
            let same = match (&first.value, &value) {
                (KeyValue::Numbers(a), KeyValue::Numbers(b)) => {
                    a.len() == b.len() || a.len() == 1 || b.len() == 1
                }
                (KeyValue::Rotation(..), KeyValue::Rotation(..)) => true,
                _ => false,
            };
            if !same {
                return Err(error(
                    v_node,
                    path,
                    &at(i, Some(1)),
                    format!(
                        "every key holds the same kind of value: key 0 holds {}, this one {}",
                        first.node.describe(),
                        v_node.describe()
                    ),
                ));
            }
        }
        if let KeyValue::Numbers(v) = &value {
            if widest > 1 && v.len() > 1 && v.len() != widest {
                return Err(error(
                    v_node,
                    path,
                    &at(i, Some(1)),
                    format!(
                        "every key holds the same kind of value: earlier keys hold {widest} \
                         numbers, this one {}",
                        v.len()
                    ),
                ));
            }
            widest = widest.max(v.len());
        }
        keys.push(Key {
            time,
            node: v_node,
            value,
        });
    }
    for key in &mut keys {
        if let KeyValue::Numbers(v) = &mut key.value
            && v.len() == 1
        {
            *v = vec![v[0]; widest];
        }
    }
    Ok(keys)
}

/// A key's value read, or `None` for one that cannot be interpolated.
fn key_value(node: NodeRef) -> Option<KeyValue> {
    match node.value() {
        Value::Int(_) | Value::Float(_) => node.number().map(|n| KeyValue::Numbers(vec![n])),
        Value::Str(s) => parse_hex_color(s)
            .or_else(|| {
                super::colour_names::srgb(s)
                    .map(|c| c.map(|v| crate::math::srgb_to_linear(f64::from(v) / 255.0)))
            })
            .map(|c| KeyValue::Numbers(c.to_vec())),
        Value::Seq(items) => (0..items.len())
            .map(|i| items.get(i).expect("index in range").number())
            .collect::<Option<Vec<f64>>>()
            .filter(|v| !v.is_empty())
            .map(KeyValue::Numbers),
        Value::Map(entries) => {
            if entries.len() != 2 {
                return None;
            }
            let axis = entries.find("axis")?;
            let angle = entries.find("angle")?.number()?;
            let Value::Seq(a) = axis.value() else {
                return None;
            };
            if a.len() != 3 {
                return None;
            }
            let v: Vec<f64> = (0..3)
                .map(|i| a.get(i).expect("3").number())
                .collect::<Option<_>>()?;
            let axis = DVec3::new(v[0], v[1], v[2]);
            (axis.length() > 0.0 && axis.is_finite()).then_some(KeyValue::Rotation(axis, angle))
        }
        _ => None,
    }
}
