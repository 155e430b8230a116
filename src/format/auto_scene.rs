//! The scene `strahl render MODEL` makes for a model file (OBJ, PLY, STL,
//! glTF): the model standing on a floor, lit by a key and a fill light, seen
//! by the automatic camera. It is made as YAML text and read by the loader
//! like any scene, so that what `--save-scene` writes is exactly what is
//! rendered, and errors point into it.

use super::{LoadError, LoadOptions, SceneSource, scene_bounds::scene_bounds};
use crate::framing::{self, Framing};
use crate::math::{Aabb, DVec3};
use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

/// The extensions read as model files, which get a scene made for them.
pub const MODEL_EXTENSIONS: [&str; 5] = ["obj", "ply", "stl", "gltf", "glb"];

/// Which axis of a model file points up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelUp {
    /// +y, as glTF and most OBJ and PLY files have it.
    Y,
    /// +z, as CAD programs and 3D printers (STL files) have it.
    Z,
}

impl ModelUp {
    /// The axis a file of this extension most likely has up: z for STL (3D
    /// printing's convention), y for the rest.
    #[must_use]
    pub fn guess(model: &Path) -> ModelUp {
        match extension(model).as_str() {
            "stl" => ModelUp::Z,
            _ => ModelUp::Y,
        }
    }
}

/// How the model is shown.
#[derive(Clone, Debug)]
pub struct ModelView {
    /// The model's up axis; `None` guesses it from the extension.
    pub up: Option<ModelUp>,
    /// Degrees the model is turned about the vertical axis, counter-clockwise
    /// seen from above.
    pub turn: f64,
    /// The picture's size, which the camera frames for.
    pub width: u32,
    /// The picture's height.
    pub height: u32,
    /// The folder the scene is to be saved in (`--save-scene`), from which
    /// the model's path is written; `None`: the model's own folder.
    pub scene_folder: Option<PathBuf>,
}

impl Default for ModelView {
    fn default() -> Self {
        let settings = crate::scene::RenderSettings::default();
        ModelView {
            up: None,
            turn: 0.0,
            width: settings.width,
            height: settings.height,
            scene_folder: None,
        }
    }
}

/// Whether `path` names a model file (by its extension).
#[must_use]
pub fn is_model_file(path: &Path) -> bool {
    MODEL_EXTENSIONS.contains(&extension(path).as_str())
}

fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default()
}

/// The scene made for the model file `model`, as text and read.
pub fn model_scene(
    model: &Path,
    view: &ModelView,
    options: &LoadOptions,
) -> Result<(String, SceneSource), Box<LoadError>> {
    let shown_model = model.display().to_string();
    let meta = std::fs::metadata(model)
        .map_err(|e| LoadError::file(&shown_model, crate::input::io_message(&e)))?;
    if meta.is_dir() {
        return Err(LoadError::file(
            &shown_model,
            "this is a directory, not a model file",
        ));
    }
    if !(view.turn.is_finite()) {
        return Err(LoadError::file(
            &shown_model,
            "the turn must be a number of degrees",
        ));
    }
    let (base, reference) = placement(model, view.scene_folder.as_deref())
        .map_err(|m| LoadError::file(&shown_model, m))?;
    let shown = format!("{shown_model} (the scene made for it)");
    let up = view.up.unwrap_or_else(|| ModelUp::guess(model));
    let gltf = matches!(extension(model).as_str(), "gltf" | "glb");
    let node = ModelNode {
        file: &reference,
        gltf,
        up,
    };

    // First the model alone, for its bounds (and whether it has a camera).
    let probe = format!(
        "camera: {{ position: [0, 0, 1], look_at: [0, 0, 0] }}\nambient: [1, 1, 1]\nobjects:\n{}",
        node.yaml(&[])
    );
    let mut first = SceneSource::new(probe, &shown, None, &base, options)?;
    let graph = first.at(0.0)?;
    let bounds = scene_bounds(&graph);
    if bounds.is_empty() {
        return Err(LoadError::file(
            &shown_model,
            "the model has nothing of finite size to show (no triangles)",
        ));
    }
    // The file's own camera sees the model as the file has it, so only
    // where it is neither turned nor stood up otherwise.
    let own_camera = gltf && up == ModelUp::Y && view.turn == 0.0 && first.files.has_gltf_camera();
    let text = scene_text(&node, &bounds, view, own_camera, &shown_model).ok_or_else(|| {
        LoadError::file(&shown_model, "the model's bounds are too large to frame")
    })?;
    let mut source = SceneSource::new(text.clone(), &shown, None, &base, options)?;
    // The model files are read once: the second scene takes the first's.
    source.files = first.files;
    Ok((text, source))
}

/// The folder the model's path is written from, and the path.
fn placement(model: &Path, scene_folder: Option<&Path>) -> Result<(PathBuf, String), String> {
    let utf8 = |p: &Path| {
        p.to_str().map(str::to_owned).ok_or_else(|| {
            "the model's path is not UTF-8 text, which a scene cannot name".to_owned()
        })
    };
    match scene_folder {
        None => {
            let base = model.parent().unwrap_or(Path::new("")).to_path_buf();
            let name = model
                .file_name()
                .map_or_else(|| model.to_path_buf(), PathBuf::from);
            Ok((base, utf8(&name)?))
        }
        Some(folder) => {
            let model_abs =
                std::fs::canonicalize(model).map_err(|e| crate::input::io_message(&e))?;
            let folder_abs = std::fs::canonicalize(folder)
                .or_else(|_| std::path::absolute(folder))
                .map_err(|e| crate::input::io_message(&e))?;
            let written = relative(&folder_abs, &model_abs);
            Ok((folder.to_path_buf(), utf8(&written)?))
        }
    }
}

/// `to` as seen from the folder `from` (both absolute): `../models/a.obj`;
/// `to` itself where they share no root.
fn relative(from: &Path, to: &Path) -> PathBuf {
    let a: Vec<Component> = from.components().collect();
    let b: Vec<Component> = to.components().collect();
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return to.to_path_buf();
    }
    let mut out = PathBuf::new();
    for _ in common..a.len() {
        out.push("..");
    }
    for c in &b[common..] {
        out.push(c.as_os_str());
    }
    out
}

/// The model's node in the scene.
struct ModelNode<'a> {
    file: &'a str,
    gltf: bool,
    up: ModelUp,
}

impl ModelNode<'_> {
    /// The node as an entry of `objects`, with `transform` lines (already
    /// written, each with its comment) if any.
    fn yaml(&self, transform: &[String]) -> String {
        let key = if self.gltf { "import" } else { "mesh" };
        let mut out = format!("  - {key}:\n      file: {}\n", quoted(self.file));
        if self.up == ModelUp::Z {
            out.push_str("      up: z   # the file has +z up: stood up, its +z made +y\n");
        }
        if !transform.is_empty() {
            out.push_str("    transform:\n");
            for line in transform {
                let _ = writeln!(out, "      - {line}");
            }
        }
        out
    }
}

/// The whole scene's text; `None` if the bounds cannot be framed.
fn scene_text(
    node: &ModelNode,
    bounds: &Aabb,
    view: &ModelView,
    own_camera: bool,
    shown_model: &str,
) -> Option<String> {
    let aspect = f64::from(view.width) / f64::from(view.height.max(1));
    let size = bounds.size();
    let center = bounds.centroid();
    // The model is stood on the origin (its box centred over it, its lowest
    // point at y = 0) and turned there, unless its own camera looks at it
    // where the file put it.
    let (placed, floor, transform) = if own_camera {
        (*bounds, bounds.min.y, Vec::new())
    } else {
        let offset = DVec3::new(-center.x, -bounds.min.y, -center.z);
        let placed = Aabb::new(bounds.min + offset, bounds.max + offset);
        let mut transform = vec![format!(
            "translate: {}   # its box's centre over the origin, its lowest point at y = 0",
            vector(offset)
        )];
        if view.turn != 0.0 {
            transform.push(format!(
                "rotate: [0, {}, 0]   # --turn: counter-clockwise seen from above",
                number(view.turn)
            ));
        }
        (placed, 0.0, transform)
    };
    let framing: Framing = framing::frame(&placed, aspect)?;
    let radius = placed.size().length() / 2.0;
    let radius = if radius > 0.0 { radius } else { 1.0 };
    let look = placed.centroid();
    let light = |azimuth: f64, elevation: f64| {
        let (a, e) = (azimuth.to_radians(), elevation.to_radians());
        look + DVec3::new(a.sin() * e.cos(), e.sin(), a.cos() * e.cos()) * (6.0 * radius)
    };

    let mut out = String::new();
    let _ = writeln!(
        out,
        "# The scene strahl made to show the model `{}`; render it with\n\
         # `strahl render` and edit it as you like (docs/scene-format.md).\n\
         # The model's box: {} to {} ({} by {} by {}).",
        shown_model.replace('\n', " "),
        vector(bounds.min),
        vector(bounds.max),
        number(size.x),
        number(size.y),
        number(size.z)
    );
    let _ = writeln!(
        out,
        "image: {{ width: {}, height: {} }}\nbackground: [0.25, 0.27, 0.3]\n\
         # Light from everywhere, so the sides the lights miss are not black.\n\
         ambient: [1, 1, 1]",
        view.width, view.height
    );
    if own_camera {
        let _ = writeln!(
            out,
            "# The model file's own camera.\ncamera:\n  file: {}",
            quoted(node.file)
        );
    } else {
        let _ = writeln!(
            out,
            "# A three-quarter view from the front-right ({}° round from +z, {}° above),\n\
             # far enough back for the model's bounding sphere (radius {}) to fit.\n\
             camera:\n  position: {}\n  look_at: {}\n  fov: {}",
            framing::AZIMUTH_DEGREES,
            framing::ELEVATION_DEGREES,
            number(radius),
            vector(framing.position),
            vector(framing.look_at),
            number(framing.fov_degrees)
        );
    }
    let _ = writeln!(
        out,
        "lights:\n  # The key light: high, from the front-left.\n  - point: {{ position: {}, color: 0.8 }}\n  \
         # The fill light: dimmer and lower, from the right.\n  - point: {{ position: {}, diffuse: 0.3, specular: 0 }}",
        vector(light(-40.0, 55.0)),
        vector(light(80.0, 15.0))
    );
    out.push_str("objects:\n");
    out.push_str(&node.yaml(&transform));
    let _ = writeln!(
        out,
        "  # The floor: a light grey plane the model stands on.\n  - plane: {{ point: [0, {}, 0] }}\n    \
         material: {{ color: [0.8, 0.8, 0.8], specular: 0 }}",
        number(floor)
    );
    Some(out)
}

/// A number as the scene writes it: seven significant digits, no `-0`.
fn number(x: f64) -> String {
    let rounded: f64 = format!("{x:.6e}").parse().unwrap_or(x);
    if rounded == 0.0 {
        "0".to_owned()
    } else {
        format!("{rounded}")
    }
}

fn vector(v: DVec3) -> String {
    format!("[{}, {}, {}]", number(v.x), number(v.y), number(v.z))
}

/// A YAML double-quoted string.
fn quoted(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04x}", u32::from(c));
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_are_written_from_the_scene_folder() {
        let r = relative(Path::new("/a/b/out"), Path::new("/a/b/models/duck.glb"));
        assert_eq!(r, PathBuf::from("../models/duck.glb"));
        let same = relative(Path::new("/a"), Path::new("/a/duck.glb"));
        assert_eq!(same, PathBuf::from("duck.glb"));
    }

    #[test]
    fn numbers_are_short_and_quotes_escaped() {
        assert_eq!(number(0.1 + 0.2), "0.3");
        assert_eq!(number(-0.0), "0");
        assert_eq!(number(1234.56789), "1234.568");
        assert_eq!(quoted("a \"b\"\\c"), "\"a \\\"b\\\"\\\\c\"");
    }

    #[test]
    fn stl_files_are_guessed_z_up() {
        assert_eq!(ModelUp::guess(Path::new("part.STL")), ModelUp::Z);
        assert_eq!(ModelUp::guess(Path::new("duck.glb")), ModelUp::Y);
    }
}
