//! Likely mistakes: values that are valid but probably not what the author
//! meant (angles in radians, a field of view of a few degrees, colours on a
//! 0–255 scale), said as warnings with their place, as errors are.

use super::error::NodeError;
use super::path::{Location, Segment, format_segments};
use super::tree::{NodeRef, Value};
use std::f64::consts::TAU;

/// Keys whose value is a colour from 0 to 1 (lights may be brighter, but
/// seldom ten times).
const COLOUR_KEYS: [&str; 4] = ["color", "background", "ambient", "emission"];

/// A warning found in the tree: where, and what.
pub(super) struct Lint {
    pub location: Location,
    pub path: Vec<Segment>,
    pub message: String,
}

impl Lint {
    /// As the loader says errors: `file:line:column: path: message`.
    pub(super) fn describe(self, file: &str, text: &str) -> String {
        let path = self.path;
        let e = NodeError::new(self.message)
            .at(self.location, || format_segments(&path))
            .into_load_error(file, text);
        e.to_string()
    }
}

/// The likely mistakes of a resolved tree.
pub(super) fn lint(root: NodeRef) -> Vec<Lint> {
    let mut found = Vec::new();
    let mut rotations = Rotations::default();
    walk(root, &mut Vec::new(), &mut found, &mut rotations, 0);
    if let Some((location, path)) = rotations.first
        && rotations.any_nonzero
        && rotations.all_small
    {
        found.push(Lint {
            location,
            path,
            message: format!(
                "every rotation angle in the file is under 2π ({TAU:.4}) in size: angles are in \
                 degrees (were these radians? 90° is a quarter turn)"
            ),
        });
    }
    found
}

/// What the rotations of the file are like.
#[derive(Default)]
struct Rotations {
    first: Option<(Location, Vec<Segment>)>,
    any_nonzero: bool,
    all_small: bool,
}

impl Rotations {
    fn add(&mut self, node: NodeRef, path: &[Segment], angles: &[f64]) {
        if self.first.is_none() {
            self.first = Some((node.location(), path.to_vec()));
            self.all_small = true;
        }
        for a in angles.iter().filter(|a| **a != 0.0) {
            self.any_nonzero = true;
            self.all_small &= a.abs() < TAU;
        }
    }
}

fn numbers(node: NodeRef) -> Option<Vec<f64>> {
    match node.value() {
        Value::Seq(items) => (0..items.len())
            .map(|i| items.get(i).and_then(|n| n.number()))
            .collect(),
        _ => node.number().map(|n| vec![n]),
    }
}

fn walk(
    node: NodeRef,
    path: &mut Vec<Segment>,
    found: &mut Vec<Lint>,
    rotations: &mut Rotations,
    depth: usize,
) {
    // The tree's own nesting bound keeps this shallow; aliases may share
    // nodes, which are then looked at again (cheap: no values are built).
    if depth > crate::limits::MAX_YAML_NESTING {
        return;
    }
    match node.value() {
        Value::Map(entries) => {
            for i in 0..entries.len() {
                let (key, value) = entries.get(i).expect("index in range");
                let Value::Str(name) = key.value() else {
                    continue;
                };
                path.push(Segment::Key(name.to_owned()));
                check(name, value, path, found, rotations);
                walk(value, path, found, rotations, depth + 1);
                path.pop();
            }
        }
        Value::Seq(items) => {
            for i in 0..items.len() {
                path.push(Segment::Index(i));
                let item = items.get(i).expect("index in range");
                walk(item, path, found, rotations, depth + 1);
                path.pop();
            }
        }
        _ => {}
    }
}

/// The checks on the value of key `name`.
fn check(
    name: &str,
    value: NodeRef,
    path: &[Segment],
    found: &mut Vec<Lint>,
    rotations: &mut Rotations,
) {
    let mut say = |message: String| {
        found.push(Lint {
            location: value.location(),
            path: path.to_vec(),
            message,
        });
    };
    match name {
        "fov" if path.len() == 2 && path[0] == Segment::Key("camera".into()) => {
            if let Some(fov) = value.number()
                && fov > 0.0
                && fov < 5.0
            {
                say(format!(
                    "a field of view of {fov}°: `fov` is in degrees, so this sees very little \
                     (radians? {fov} radians are {:.1}°)",
                    fov.to_degrees()
                ));
            }
        }
        "rotate" => match value.value() {
            Value::Seq(_) => {
                if let Some(angles) = numbers(value) {
                    rotations.add(value, path, &angles);
                }
            }
            Value::Map(entries) => {
                if let Some(angle) = entries.find("angle").and_then(|n| n.number()) {
                    rotations.add(value, path, &[angle]);
                }
            }
            _ => {}
        },
        _ if COLOUR_KEYS.contains(&name) => {
            if let Some(v) = numbers(value)
                && v.len() <= 3
                && let Some(top) = v.iter().copied().reduce(f64::max)
                && top > 10.0
            {
                say(format!(
                    "a colour component of {top}: colours go from 0 to 1 (on a 0–255 scale? \
                     divide by 255, or write \"#rrggbb\")"
                ));
            }
        }
        _ => {}
    }
}
