//! Why a value of the file cannot be used, and the checks every value passes
//! (those of `models::values`, which every format shares), placed at the key
//! the value was read from.

use super::ast::{ColorDef, Count, Number, Numbers};
use super::error::NodeError;
use super::path::{Path, Segment, format_segments};
use super::tree::NodeRef;
use crate::math::{DVec3, Rgb};
use crate::models::values;

/// Why a value cannot be used: invalid, with the path to it (the loader finds
/// its place in the tree), or already placed by the decoder.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum BuildError {
    Invalid {
        path: Vec<Segment>,
        message: String,
        suggestion: Option<String>,
    },
    Decode(NodeError),
}

impl BuildError {
    pub(super) fn invalid(path: &Path, message: impl Into<String>) -> Self {
        BuildError::Invalid {
            path: path.segments(),
            message: message.into(),
            suggestion: None,
        }
    }

    /// Places the error in the file by looking its path up in the tree.
    pub(super) fn located(self, root: NodeRef) -> NodeError {
        match self {
            BuildError::Decode(e) => e,
            BuildError::Invalid {
                path,
                message,
                suggestion,
            } => NodeError {
                message,
                suggestion,
                location: Some(root.find(&path).location()),
                path: Some(format_segments(&path)),
            },
        }
    }
}

pub(super) type Result<T> = std::result::Result<T, BuildError>;

pub(super) fn fail<T>(path: &Path, message: impl Into<String>) -> Result<T> {
    Err(BuildError::invalid(path, message))
}

pub(super) fn vec3(v: &Numbers<3>) -> DVec3 {
    DVec3::from_array(v.0)
}

pub(super) fn positive(n: Number, path: &Path, what: &str) -> Result<f64> {
    values::positive(n.0, what).or_else(|m| fail(path, m))
}

pub(super) fn unit_interval(n: Option<Number>, default: f64, path: &Path) -> Result<f64> {
    n.map_or(Ok(default), |Number(v)| {
        values::fraction(v).or_else(|m| fail(path, m))
    })
}

pub(super) fn color(c: &ColorDef, path: &Path) -> Result<Rgb> {
    values::colour(c.0).or_else(|m| fail(path, m))
}

pub(super) fn optional_color(c: &Option<ColorDef>, default: Rgb, path: &Path) -> Result<Rgb> {
    c.as_ref().map_or(Ok(default), |c| color(c, path))
}

pub(super) fn count(
    c: Option<Count>,
    default: u32,
    min: u32,
    max: u32,
    path: &Path,
) -> Result<u32> {
    let v = c.map_or(default, |c| c.0);
    if v < min || v > max {
        return fail(
            path,
            format!("expected a whole number from {min} to {max}, found {v}"),
        );
    }
    Ok(v)
}
