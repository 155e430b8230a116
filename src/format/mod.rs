//! The scene file format: the only place that knows the scene file's syntax
//! (model files are read by `models/`).
//!
//! Loading runs in three steps: YAML text to a tree of positioned nodes
//! (`tree`, from saphyr-parser's events), the tree to plain serde types that mirror the file
//! (`ast`, decoded by `de`), and those to a validated [`SceneGraph`] (`build`).
//! Every error carries the file, line, column and scene path. JSON files are
//! read by the same YAML reader (JSON is a subset of YAML 1.2), so they get the
//! same positions in errors.

mod ast;
mod auto_camera;
mod auto_scene;
mod build;
mod checks;
mod colour_names;
mod de;
mod error;
mod keyed;
mod lights;
mod lint;
mod model_files;
mod names;
mod overrides;
mod parts;
mod path;
mod patterns;
mod place;
mod placement_lint;
mod scene_bounds;
mod shapes;
mod tree;

pub use auto_scene::{MODEL_EXTENSIONS, ModelUp, ModelView, is_model_file, model_scene};
pub use error::LoadError;
pub use model_files::{FileCache, MeshFile};
pub use path::Location;
pub use place::nff_graph;
pub use scene_bounds::scene_bounds;
pub use shapes::NODE_KINDS;
pub use tree::TreeLimits;

use crate::animation::Clock;
use crate::input::AllowedPaths;
use crate::limits::Limits;
use crate::models::Place;
use crate::scene::SceneGraph;
use std::path::Path as FsPath;

/// The extensions read as scenes: strahl's format, and NFF.
pub const SCENE_EXTENSIONS: [&str; 4] = ["yaml", "yml", "json", "nff"];

/// Reads and validates the scene file at `path`, with the default [`Limits`].
pub fn load(path: &FsPath) -> Result<SceneGraph, Box<LoadError>> {
    load_with(path, &Limits::default())
}

/// Validates a scene given as text, with the default [`Limits`]; `file` names
/// it in errors.
pub fn load_str(text: &str, file: &str) -> Result<SceneGraph, Box<LoadError>> {
    load_str_with(text, file, &Limits::default())
}

/// How a scene is read: the limits in force, and the folders its model files
/// may read from beyond their own folder trees (`--allow-path`).
#[derive(Clone, Debug, Default)]
pub struct LoadOptions {
    /// The limits in force.
    pub limits: Limits,
    /// Folders opened to model files beyond their own.
    pub allowed: AllowedPaths,
}

/// Reads and validates the scene file at `path` within `limits`.
pub fn load_with(path: &FsPath, limits: &Limits) -> Result<SceneGraph, Box<LoadError>> {
    load_with_options(
        path,
        &LoadOptions {
            limits: *limits,
            allowed: AllowedPaths::default(),
        },
    )
}

/// Reads and validates the scene file at `path` as `options` say (at time
/// 0, for an animated scene).
pub fn load_with_options(
    path: &FsPath,
    options: &LoadOptions,
) -> Result<SceneGraph, Box<LoadError>> {
    SceneSource::open(path, options)?.at(0.0)
}

/// A scene file read once, from which the scene at any time is built: the
/// frames of an animation share the file's text and every model file and
/// picture it reads (decoded once, with their BVHs).
pub struct SceneSource {
    shown: String,
    text: String,
    nff: Option<std::path::PathBuf>,
    limits: Limits,
    files: FileCache,
    clock: Option<Clock>,
    keyed: keyed::Keyed,
    /// The file's tree as read when it was opened: each frame of an
    /// animated scene starts from a copy instead of from the text.
    tree: Option<tree::Tree<'static>>,
}

impl SceneSource {
    /// Reads the scene file at `path` and checks its keyed values and its
    /// clock; the rest is checked as each time is built.
    pub fn open(path: &FsPath, options: &LoadOptions) -> Result<SceneSource, Box<LoadError>> {
        let limits = &options.limits;
        let shown = path.display().to_string();
        let meta = std::fs::metadata(path)
            .map_err(|e| LoadError::file(&shown, crate::input::io_message(&e)))?;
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
        // A model file is shown in a scene made for it.
        if is_model_file(path) {
            return model_scene(path, &ModelView::default(), options).map(|(_, source)| source);
        }
        if !SCENE_EXTENSIONS.contains(&ext.as_str()) {
            return Err(LoadError::file(
                &shown,
                format!(
                    "unknown scene format {ext:?}: expected a scene (.yaml, .yml, .json or \
                     .nff) or a model file (.obj, .ply, .stl, .gltf or .glb)"
                ),
            ));
        }
        // Read through the opened handle, bounded: a FIFO, a device or a file
        // in /proc must neither hang the read nor slip past the size limit.
        let bytes = crate::input::read_bounded(path, limits.max_scene_bytes, "--max-scene-size")
            .map_err(|e| LoadError::file(&shown, e.0))?;
        let text = match String::from_utf8(bytes) {
            Ok(t) => t,
            Err(e) => return Err(not_utf8(&shown, e.as_bytes(), e.utf8_error())),
        };
        let nff = (ext == "nff").then(|| path.to_path_buf());
        let base = path.parent().unwrap_or(FsPath::new(""));
        SceneSource::new(text, &shown, nff, base, options)
    }

    /// A scene given as text; `file` names it in errors, and its model files
    /// are found beside it.
    pub fn from_text(
        text: String,
        file: &str,
        options: &LoadOptions,
    ) -> Result<SceneSource, Box<LoadError>> {
        let base = FsPath::new(file).parent().unwrap_or(FsPath::new(""));
        SceneSource::new(text, file, None, base, options)
    }

    fn new(
        text: String,
        shown: &str,
        nff: Option<std::path::PathBuf>,
        base: &FsPath,
        options: &LoadOptions,
    ) -> Result<SceneSource, Box<LoadError>> {
        let limits = options.limits;
        let model_options = crate::models::ModelOptions {
            max_file_bytes: limits.max_scene_bytes,
            max_texture_pixels: limits.max_texture_pixels,
            allowed: options.allowed.clone(),
        };
        let (clock, keyed, tree) = match nff {
            Some(_) => (None, keyed::Keyed::default(), None),
            None => {
                let tree = parse(&text, shown, &limits)?;
                let (clock, keyed) =
                    read_clock(&tree).map_err(|e| e.into_load_error(shown, &text))?;
                (clock, keyed, Some(tree.into_owned()))
            }
        };
        Ok(SceneSource {
            shown: shown.to_owned(),
            text,
            nff,
            limits,
            files: FileCache::new(base, model_options),
            clock,
            keyed,
            tree,
        })
    }

    /// The model files whose meshes the scene draws (as built so far), each
    /// with the triangles it holds.
    pub fn mesh_files(&self) -> impl Iterator<Item = &MeshFile> {
        self.files.mesh_files()
    }

    /// The scene's `animation`, if it has one.
    #[must_use]
    pub fn clock(&self) -> Option<Clock> {
        self.clock
    }

    /// Whether the scene may differ from one time to another: it keys a
    /// value, or a model file it has read so far is animated.
    #[must_use]
    pub fn changes_over_time(&self) -> bool {
        self.keyed.parts.view || self.shapes_change_over_time()
    }

    /// Whether the scene's shapes or materials may differ from one time to
    /// another: it keys a value outside the camera, lights, fog, background
    /// and ambient, or a model file it has read so far is animated. Where
    /// not, [`SceneSource::view_at`] gives all that changes.
    #[must_use]
    pub fn shapes_change_over_time(&self) -> bool {
        self.keyed.parts.geometry() || self.files.animated()
    }

    /// The view of the scene at `time` seconds: a graph with its settings,
    /// camera, lights, fog, background and ambient, and no materials or
    /// objects (which are not read). A scene whose shapes do not change takes
    /// these into its compiled form for each frame.
    pub fn view_at(&mut self, time: f64) -> Result<SceneGraph, Box<LoadError>> {
        self.build_at(time, build::Scope::View)
    }

    /// The scene at `time` seconds, validated.
    pub fn at(&mut self, time: f64) -> Result<SceneGraph, Box<LoadError>> {
        self.build_at(time, build::Scope::Everything)
    }

    fn build_at(&mut self, time: f64, scope: build::Scope) -> Result<SceneGraph, Box<LoadError>> {
        if let Some(path) = &self.nff {
            return load_nff(path, &self.text, &self.shown, &self.limits);
        }
        let text = self.text.as_str();
        let file = self.shown.as_str();
        let located = |e: error::NodeError| e.into_load_error(file, text);
        // A scene that may be built at several times keeps its tree for the
        // next; a still hands it over to its one build.
        let animated = self.clock.is_some() || self.keyed.parts.any();
        let kept = if animated {
            self.tree.clone()
        } else {
            self.tree.take()
        };
        let mut tree = match kept {
            Some(tree) => tree,
            None => parse(text, file, &self.limits)?,
        };
        keyed::resolve(&mut tree, &self.keyed, time).map_err(located)?;
        let root = tree.root();
        let ast: ast::SceneFile = de::decode(root, &path::Path::Root).map_err(located)?;
        let mut lints = Vec::new();
        let mut graph = build::build(
            &ast,
            root,
            &self.limits,
            &mut self.files,
            time,
            scope,
            &mut lints,
        )
        .map_err(located)?;
        if scope == build::Scope::Everything {
            lints.extend(lint::lint(root));
            lints.extend(placement_lint::placement_lints(&graph, root));
            // A scene that sets its ambient light without lights means it.
            let sets_ambient =
                matches!(root.value(), tree::Value::Map(e) if e.find("ambient").is_some());
            if graph.lights.is_empty() && !sets_ambient {
                let (location, path) = match root.value() {
                    tree::Value::Map(entries) => entries.find("lights").map_or_else(
                        || (root.location(), Vec::new()),
                        |n| (n.location(), vec![path::Segment::Key("lights".into())]),
                    ),
                    _ => (root.location(), Vec::new()),
                };
                lints.push(lint::Lint {
                    location,
                    path,
                    message: "the scene has no lights: only ambient light and emission show \
                              (set `ambient` if that is meant)"
                        .into(),
                });
            }
        }
        // Said before the notes of the model files, in the file's order.
        let mut notes: Vec<String> = lints.into_iter().map(|l| l.describe(file, text)).collect();
        notes.append(&mut graph.notes);
        graph.notes = notes;
        // The objects that may move between frames: those with a keyed value
        // inside, and those an animated model file moves; not known where a
        // material or a define is keyed, nor asked for a still.
        graph.moving = match graph.moving.take() {
            Some(mut moving) if self.clock.is_some() && !self.keyed.parts.shared => {
                for &i in &self.keyed.parts.objects {
                    if let Some(m) = moving.get_mut(i) {
                        *m = true;
                    }
                }
                Some(moving)
            }
            _ => None,
        };
        Ok(graph)
    }
}

/// The file's clock (checked) and its keyed values.
fn read_clock(tree: &tree::Tree) -> Result<(Option<Clock>, keyed::Keyed), error::NodeError> {
    let root = tree.root();
    let keyed = keyed::find(root)?;
    let tree::Value::Map(entries) = root.value() else {
        // The build says what a scene file must hold.
        return Ok((None, keyed));
    };
    let Some(node) = entries.find("animation") else {
        return Ok((None, keyed));
    };
    let top = path::Path::Root;
    let at = top.key("animation");
    let def: ast::AnimationDef = de::decode(node, &at)?;
    parts::clock(&def, &at)
        .map(|c| (Some(c), keyed))
        .map_err(|e| e.located(root))
}

/// The file's text as a tree of positioned nodes.
fn parse<'t>(
    text: &'t str,
    shown: &str,
    limits: &Limits,
) -> Result<tree::Tree<'t>, Box<LoadError>> {
    if text.trim().is_empty() {
        return Err(LoadError::file(
            shown,
            "the file is empty: a scene needs at least `camera` and `objects`",
        ));
    }
    let tree_limits = tree::TreeLimits {
        alias_expansion: limits.max_alias_expansion,
        ..tree::TreeLimits::default()
    };
    tree::Tree::parse(text, tree_limits).map_err(|e| e.into_load_error(shown, text))
}

/// The error for a file that is not UTF-8, at the first bad byte.
fn not_utf8(shown: &str, bytes: &[u8], e: std::str::Utf8Error) -> Box<LoadError> {
    let valid = &bytes[..e.valid_up_to()];
    let line = valid.iter().filter(|b| **b == b'\n').count() + 1;
    let line_start = valid.iter().rposition(|b| *b == b'\n').map_or(0, |p| p + 1);
    let column = String::from_utf8_lossy(&valid[line_start..])
        .chars()
        .count()
        + 1;
    let mut err = LoadError::file(shown, "the file is not valid UTF-8 text");
    err.location = Some(Location {
        line: line as u32,
        column: column as u32,
    });
    err
}

/// An NFF scene (see [`crate::models::load_nff`] for how it maps to strahl's).
fn load_nff(
    path: &FsPath,
    text: &str,
    shown: &str,
    limits: &Limits,
) -> Result<SceneGraph, Box<LoadError>> {
    let nff = crate::models::load_nff(path, text).map_err(|e| {
        let mut err = LoadError::file(shown, e.message);
        // A line too large for a location is still said, as the place.
        let line = match &e.place {
            Some(Place::Line(line)) => u32::try_from(*line).ok(),
            _ => None,
        };
        if let Some(line) = line {
            err.location = Some(Location { line, column: 1 });
            err.source_line = text
                .lines()
                .nth(line as usize - 1)
                .map(|l| l.trim_end().to_owned());
        } else if let Some(place) = e.place {
            err.path = Some(place.to_string());
        }
        err
    })?;
    let graph = place::nff_graph(nff);
    limits
        .check_image(
            graph.settings.width,
            graph.settings.height,
            graph.settings.samples,
        )
        .map_err(|m| LoadError::file(shown, m))?;
    Ok(graph)
}

/// Validates a scene given as text within `limits`; `file` names it in errors.
pub fn load_str_with(
    text: &str,
    file: &str,
    limits: &Limits,
) -> Result<SceneGraph, Box<LoadError>> {
    let options = LoadOptions {
        limits: *limits,
        allowed: AllowedPaths::default(),
    };
    SceneSource::from_text(text.to_owned(), file, &options)?.at(0.0)
}
