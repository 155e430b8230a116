//! The scene file format: the only place that knows file syntax.
//!
//! Loading runs in three steps: YAML text to a tree of positioned nodes
//! (`tree`, by serde-saphyr), the tree to plain serde types that mirror the file
//! (`ast`, decoded by `de`), and those to a validated [`SceneGraph`] (`build`).
//! Every error carries the file, line, column and scene path. JSON files are
//! read by the same YAML reader (JSON is a subset of YAML 1.2), so they get the
//! same positions in errors.

mod ast;
mod build;
mod de;
mod error;
mod path;
mod tree;

pub use build::{MAX_IMAGE_SIDE, MAX_SAMPLES};
pub use error::LoadError;
pub use path::closest;
pub use tree::Location;

use crate::scene::SceneGraph;
use std::path::Path as FsPath;

/// The extensions read as scenes.
pub const SCENE_EXTENSIONS: [&str; 3] = ["yaml", "yml", "json"];

/// The most nested YAML levels accepted (each group level takes two).
pub const MAX_YAML_DEPTH: usize = 600;

/// Reads and validates the scene file at `path`.
pub fn load(path: &FsPath) -> Result<SceneGraph, Box<LoadError>> {
    let shown = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| LoadError::file(&shown, io_message(&e)))?;
    if meta.is_dir() {
        return Err(LoadError::file(
            &shown,
            "this is a directory, not a scene file",
        ));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if !SCENE_EXTENSIONS.contains(&ext.as_str()) {
        return Err(LoadError::file(
            &shown,
            format!("unknown scene format {ext:?}: expected a .yaml, .yml or .json file"),
        ));
    }
    let bytes = std::fs::read(path).map_err(|e| LoadError::file(&shown, io_message(&e)))?;
    let text = match std::str::from_utf8(&bytes) {
        Ok(t) => t,
        Err(e) => {
            let valid = &bytes[..e.valid_up_to()];
            let line = valid.iter().filter(|b| **b == b'\n').count() + 1;
            let line_start = valid.iter().rposition(|b| *b == b'\n').map_or(0, |p| p + 1);
            let column = String::from_utf8_lossy(&valid[line_start..])
                .chars()
                .count()
                + 1;
            let mut err = LoadError::file(&shown, "the file is not valid UTF-8 text");
            err.location = Some(Location {
                line: line as u32,
                column: column as u32,
            });
            return Err(err);
        }
    };
    load_str(text, &shown)
}

fn io_message(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied: the file cannot be read".into(),
        _ => format!("cannot read the file: {e}"),
    }
}

/// Validates a scene given as text; `file` names it in errors.
pub fn load_str(text: &str, file: &str) -> Result<SceneGraph, Box<LoadError>> {
    if text.trim().is_empty() {
        return Err(LoadError::file(
            file,
            "the file is empty: a scene needs at least `camera` and `objects`",
        ));
    }
    let root = parse_tree(text, file)?;
    let ast: ast::SceneFile = de::decode(&root).map_err(|e| e.into_load_error(file, text))?;
    build::build(&ast).map_err(|e| {
        let node = root.find(&e.path);
        error::NodeError {
            message: e.message,
            suggestion: e.suggestion,
            location: Some(node.location),
            path: Some(path::format_segments(&e.path)),
        }
        .into_load_error(file, text)
    })
}

fn parse_tree(text: &str, file: &str) -> Result<tree::Node, Box<LoadError>> {
    let mut budget = serde_saphyr::budget::Budget::default();
    budget.max_depth = MAX_YAML_DEPTH;
    // Generous for real scenes (a node takes a few bytes at least), tight for
    // alias bombs, whose expansion is out of all proportion to their text.
    budget.max_nodes = text.len().saturating_mul(2).max(10_000);
    budget.max_events = text.len().saturating_mul(4).max(10_000);
    let options = serde_saphyr::options! {
        budget: Some(budget),
        non_finite_float_policy: serde_saphyr::NonFiniteFloatPolicy::PassThrough,
        with_snippet: false,
    };
    serde_saphyr::from_str_with_options::<tree::Node>(text, options).map_err(|e| {
        let location = e.location().map(Location::from).filter(|l| l.line > 0);
        error::NodeError {
            message: yaml_message(&e),
            suggestion: None,
            location,
            path: None,
        }
        .into_load_error(file, text)
    })
}

/// A user-facing message for an error of the YAML reader.
fn yaml_message(e: &serde_saphyr::Error) -> String {
    use serde_saphyr::budget::BudgetBreach;
    // Look through the wrappers that only add context.
    let mut e = e;
    while let serde_saphyr::Error::AliasError { error, .. }
    | serde_saphyr::Error::WithSnippet { error, .. } = e
    {
        e = error;
    }
    match e {
        serde_saphyr::Error::DuplicateMappingKey { key: Some(key), .. } => {
            format!("the key `{key}` is given twice in this mapping")
        }
        serde_saphyr::Error::DuplicateMappingKey { key: None, .. } => {
            "a key is given twice in this mapping".into()
        }
        serde_saphyr::Error::Budget { breach, .. } => match breach {
            BudgetBreach::Depth { .. } => {
                format!("the file nests more than {MAX_YAML_DEPTH} levels deep")
            }
            BudgetBreach::Aliases { .. } | BudgetBreach::Anchors { .. } => {
                "the file uses too many YAML anchors or aliases".into()
            }
            BudgetBreach::Nodes { .. } | BudgetBreach::Events { .. } => {
                "the file expands to far more values than its size explains \
                 (YAML aliases that multiply, an \"alias bomb\"?)"
                    .into()
            }
            other => format!("the file exceeds a limit of the YAML reader: {other:?}"),
        },
        other => {
            // The reader appends "at line L, column C", which the location already says.
            let text = other.to_string();
            let first = text.lines().next().unwrap_or(&text).trim();
            let first = first.rfind(" at line ").map_or(first, |cut| &first[..cut]);
            if first.contains("recursion limit") {
                format!("{first}: the file nests too deeply")
            } else {
                first.to_owned()
            }
        }
    }
}
