//! Parts of a frame: windows rendered alone (`--crop`, `--tile`) hold the
//! pixels of a render of the whole, bit for bit; their `.exr` files keep the
//! whole picture as display window; merged they make the whole picture and
//! its files byte for byte; parts that do not fit together are refused with
//! the files named; checkpoints of a part resume into the same part; JSON
//! progress lines count the part's rows.

use crate::common;

use common::scene;
use std::path::{Path, PathBuf};
use strahl::Limits;
use strahl::Scene;
use strahl::checkpoint::{Checkpoint, RenderedRow};
use strahl::image::{self, AovSet, FINGERPRINT_ATTRIBUTE, Frame, MergeError, Window};
use strahl::render::{CheckpointOptions, Progress, RenderError, RenderOptions, render};

const PRINT: u64 = 0x0123_4567_89ab_cdef;

const ALL: AovSet = AovSet {
    normal: true,
    depth: true,
    albedo: true,
};

/// A small scene with what makes pixels differ: shadows from a point and an
/// area light, a checker, a uv-mapped picture, reflection and refraction,
/// and sky (no hit) around it. `image` is the scene's image line.
fn yaml(image: &str, camera: &str) -> String {
    format!(
        "image: {{ {image} }}
camera: {{ position: [0, 2, -6], look_at: [0, 0.6, 0], fov: 50{camera} }}
lights:
  - point: {{ position: [-3, 6, -4] }}
  - area: {{ position: [2, 5, -2], u: [1, 0, 0], v: [0, 0, 1], samples: [2, 2] }}
objects:
  - plane: {{ normal: [0, 1, 0], point: [0, 0, 0] }}
    material: {{ color: {{ checker: [1, 0.25] }} }}
  - sphere: {{ center: [0, 1, 0], radius: 1 }}
    material: {{ reflective: 0.3, transparency: 0.5, ior: 1.5 }}
  - sphere: {{ center: [1.7, 0.5, -0.5], radius: 0.5 }}
    material: {{ color: {{ image: {{ file: tests/data/texels.png, mapping: uv }} }} }}
"
    )
}

const SMALL: &str = "width: 37, height: 23";

fn render_window(scene: &Scene, window: Option<Window>, aovs: AovSet) -> Frame {
    let options = RenderOptions {
        threads: Some(2),
        aovs,
        window,
        ..RenderOptions::default()
    };
    let (mut frame, stats) = render(scene, &options).unwrap();
    assert!(!stats.interrupted);
    assert_eq!(stats.rows_done, frame.height);
    frame.fingerprint = Some(PRINT);
    frame
}

/// Every sample of every plane as bits, so that NaN and -0 compare exactly.
fn bits(frame: &Frame) -> Vec<u32> {
    fn triples(p: &Option<Vec<[f32; 3]>>) -> impl Iterator<Item = f32> + '_ {
        p.iter().flatten().flatten().copied()
    }
    frame
        .color
        .iter()
        .flatten()
        .copied()
        .chain(triples(&frame.normal))
        .chain(frame.depth.iter().flatten().copied())
        .chain(triples(&frame.albedo))
        .map(f32::to_bits)
        .collect()
}

fn assert_same(a: &Frame, b: &Frame, what: &str) {
    assert_eq!(
        (
            a.width,
            a.height,
            a.window,
            a.display,
            a.fingerprint,
            a.aovs()
        ),
        (
            b.width,
            b.height,
            b.window,
            b.display,
            b.fingerprint,
            b.aovs()
        ),
        "{what}: layout"
    );
    assert!(bits(a) == bits(b), "{what}: pixels differ");
}

/// The pixels of `window` cut out of a whole frame.
fn cut(full: &Frame, window: Window) -> Frame {
    let keep = |i: usize| {
        let (x, y) = (i as u32 % full.width, i as u32 / full.width);
        (window.x0..window.x1).contains(&x) && (window.y0..window.y1).contains(&y)
    };
    fn pick<T: Copy>(v: &[T], keep: &impl Fn(usize) -> bool) -> Vec<T> {
        v.iter()
            .enumerate()
            .filter(|(i, _)| keep(*i))
            .map(|(_, p)| *p)
            .collect()
    }
    Frame {
        width: window.width(),
        height: window.height(),
        window,
        color: pick(&full.color, &keep),
        normal: full.normal.as_deref().map(|v| pick(v, &keep)),
        depth: full.depth.as_deref().map(|v| pick(v, &keep)),
        albedo: full.albedo.as_deref().map(|v| pick(v, &keep)),
        ..full.clone()
    }
}

/// The frame without AOVs, which PNG can hold.
fn colour_only(frame: &Frame) -> Frame {
    Frame {
        normal: None,
        depth: None,
        albedo: None,
        ..frame.clone()
    }
}

fn saved(frame: &Frame, path: &Path) -> Vec<u8> {
    image::save(frame, path).unwrap();
    std::fs::read(path).unwrap()
}

/// Renders the windows of the scene, checks each against the whole
/// picture's pixels, saves them as `.exr` parts, merges them, and checks the
/// merged frame and its EXR and PNG files against the whole picture's.
fn check_parts(scene: &Scene, aovs: AovSet, windows: &[Window], what: &str) {
    let dir = tempfile::tempdir().unwrap();
    let full = render_window(scene, None, aovs);
    assert!(!full.is_part());
    let mut parts = Vec::new();
    for (i, window) in windows.iter().enumerate() {
        let part = render_window(scene, Some(*window), aovs);
        assert!(part.is_part() || windows.len() == 1);
        assert_same(&part, &cut(&full, *window), &format!("{what}: part {i}"));
        let path = dir.path().join(format!("part{i}.exr"));
        image::save(&part, &path).unwrap();
        parts.push(path);
    }
    let merged = image::merge(&parts, &Limits::default()).unwrap();
    assert_same(&merged, &full, &format!("{what}: merged"));
    assert_eq!(
        saved(&merged, &dir.path().join("merged.exr")),
        saved(&full, &dir.path().join("full.exr")),
        "{what}: EXR bytes"
    );
    assert_eq!(
        saved(&colour_only(&merged), &dir.path().join("merged.png")),
        saved(&colour_only(&full), &dir.path().join("full.png")),
        "{what}: PNG bytes"
    );
}

fn tiles(count: u32, width: u32, height: u32) -> Vec<Window> {
    (0..count)
        .map(|i| Window::tile(i, count, width, height).unwrap())
        .collect()
}

fn check_tiles(yaml: &str, aovs: AovSet, what: &str) {
    let scene = scene(yaml);
    for n in [1, 2, 3, 7] {
        check_parts(
            &scene,
            aovs,
            &tiles(n, 37, 23),
            &format!("{what}, {n} tiles"),
        );
    }
}

#[test]
fn tiles_with_aovs_merge_into_the_whole_picture() {
    check_tiles(&yaml(SMALL, ""), ALL, "aovs");
}

#[test]
fn tiles_of_several_samples_merge_into_the_whole_picture() {
    let depth = AovSet {
        depth: true,
        ..AovSet::default()
    };
    check_tiles(&yaml(&format!("{SMALL}, samples: 4"), ""), depth, "samples");
}

#[test]
fn tiles_of_adaptive_sampling_merge_into_the_whole_picture() {
    let image = format!("{SMALL}, samples: 16, adaptive: {{ threshold: 0.02, min: 4 }}");
    check_tiles(&yaml(&image, ""), AovSet::default(), "adaptive");
}

#[test]
fn tiles_through_a_thin_lens_merge_into_the_whole_picture() {
    let lens = ", aperture: 0.3, focal_distance: 6";
    check_tiles(&yaml(&format!("{SMALL}, samples: 4"), lens), ALL, "lens");
}

/// Two columns of different widths, each cut into two rows at different
/// heights, in no particular order.
fn odd_rectangles() -> Vec<Window> {
    let crop = |x0, y0, x1, y1| Window::crop(x0, y0, x1, y1, 37, 23).unwrap();
    vec![
        crop(13, 15, 37, 23),
        crop(0, 0, 13, 9),
        crop(13, 0, 37, 15),
        crop(0, 9, 13, 23),
    ]
}

#[test]
fn crops_in_odd_rectangles_merge_into_the_whole_picture() {
    let scene = scene(&yaml(&format!("{SMALL}, samples: 2"), ""));
    check_parts(&scene, ALL, &odd_rectangles(), "crops");
    // Columns alone, a pixel wide at the edge.
    let crop = |x0, x1| Window::crop(x0, 0, x1, 23, 37, 23).unwrap();
    check_parts(
        &scene,
        AovSet::default(),
        &[crop(0, 1), crop(1, 36), crop(36, 37)],
        "columns",
    );
}

#[test]
fn exr_parts_keep_the_whole_picture_as_display_window() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene(&yaml(SMALL, ""));
    let window = Window::crop(5, 7, 30, 19, 37, 23).unwrap();
    let part = render_window(&scene, Some(window), AovSet::default());
    assert_eq!((part.width, part.height, part.display), (25, 12, (37, 23)));
    let path = dir.path().join("part.exr");
    image::save(&part, &path).unwrap();
    let read = exr::prelude::read_first_flat_layer_from_file(&path).unwrap();
    let display = read.attributes.display_window;
    assert_eq!((display.position.0, display.position.1), (0, 0));
    assert_eq!((display.size.0, display.size.1), (37, 23));
    let layer = &read.layer_data;
    assert_eq!(
        (
            layer.attributes.layer_position.0,
            layer.attributes.layer_position.1
        ),
        (5, 7)
    );
    assert_eq!((layer.size.0, layer.size.1), (25, 12));
    let print = layer
        .attributes
        .other
        .get(&exr::prelude::Text::from(FINGERPRINT_ATTRIBUTE));
    assert!(
        matches!(print, Some(exr::meta::attribute::AttributeValue::Text(t)) if *t == *"0123456789abcdef"),
        "{print:?}"
    );
    // The red channel holds the part's pixels, row by row.
    let red = layer
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == "R")
        .unwrap();
    let values: Vec<f32> = red.sample_data.values_as_f32().collect();
    let expected: Vec<f32> = part.color.iter().map(|c| c[0]).collect();
    assert_eq!(values, expected);

    // A PNG of the part is its pixels alone.
    let png = dir.path().join("part.png");
    image::save(&part, &png).unwrap();
    let decoded = ::image::open(&png).unwrap().to_rgb8();
    assert_eq!(decoded.dimensions(), (25, 12));
    assert_eq!(decoded.into_raw(), part.to_srgb8());

    // A frame without a fingerprint writes no attribute.
    let mut plain = part.clone();
    plain.fingerprint = None;
    image::save(&plain, &path).unwrap();
    let read = exr::prelude::read_first_flat_layer_from_file(&path).unwrap();
    assert!(read.layer_data.attributes.other.is_empty());
}

/// A folder of parts: the scene's tiles saved as `.exr` files.
struct Parts {
    dir: tempfile::TempDir,
    scene: Scene,
}

impl Parts {
    fn new() -> Parts {
        Parts {
            dir: tempfile::tempdir().unwrap(),
            scene: scene(&yaml(SMALL, "")),
        }
    }

    /// Saves `window` of the scene, with `aovs`, as `name`.
    fn part(&self, name: &str, window: Window, aovs: AovSet) -> PathBuf {
        let frame = render_window(&self.scene, Some(window), aovs);
        self.save(name, &frame)
    }

    fn save(&self, name: &str, frame: &Frame) -> PathBuf {
        let path = self.dir.path().join(name);
        image::save(frame, &path).unwrap();
        path
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
}

fn merge_error(parts: &[PathBuf]) -> String {
    let e = image::merge(parts, &Limits::default()).unwrap_err();
    e.to_string()
}

fn shown(path: &Path) -> String {
    path.display().to_string()
}

fn assert_names(message: &str, paths: &[&Path], words: &str) {
    for path in paths {
        assert!(message.contains(&shown(path)), "{message}: no {path:?}");
    }
    assert!(message.contains(words), "{message}: no {words:?}");
}

#[test]
fn overlapping_parts_are_refused_with_where() {
    let p = Parts::new();
    let crop = |x0, y0, x1, y1| Window::crop(x0, y0, x1, y1, 37, 23).unwrap();
    let a = p.part("a.exr", crop(0, 0, 37, 12), AovSet::default());
    let b = p.part("b.exr", crop(0, 10, 37, 23), AovSet::default());
    let e = merge_error(&[a.clone(), b.clone()]);
    assert_names(&e, &[&a, &b], "overlap in columns 0..37, rows 10..12");
    // One file named twice.
    let e = merge_error(&[a.clone(), b, a.clone()]);
    assert_names(&e, &[&a], "named twice");
}

#[test]
fn gaps_are_refused_with_a_missing_rectangle() {
    let p = Parts::new();
    let t = tiles(4, 37, 23);
    let a = p.part("a.exr", t[0], AovSet::default());
    let c = p.part("c.exr", t[2], AovSet::default());
    let d = p.part("d.exr", t[3], AovSet::default());
    let e = merge_error(&[a.clone(), c, d.clone()]);
    let missing = t[1];
    assert!(
        e.contains(&format!("{} are in no part", missing.describe())),
        "{e}"
    );
    assert!(e.contains(&format!("--crop {missing}")), "{e}");
    // Two holes: one is described, the rest counted.
    let e = merge_error(&[a, d]);
    assert!(
        e.contains("columns 0..37, rows 5..17 are in no part"),
        "{e}"
    );
    // A missing corner of odd rectangles.
    let rects = odd_rectangles();
    let some: Vec<PathBuf> = rects[1..]
        .iter()
        .enumerate()
        .map(|(i, w)| p.part(&format!("r{i}.exr"), *w, AovSet::default()))
        .collect();
    let e = merge_error(&some);
    assert!(
        e.contains("columns 13..37, rows 15..23 are in no part"),
        "{e}"
    );
}

#[test]
fn parts_of_other_pictures_are_refused() {
    let p = Parts::new();
    let t = tiles(2, 37, 23);
    let a = p.part("a.exr", t[0], AovSet::default());

    // Another fingerprint: another scene or other settings.
    let mut other = render_window(&p.scene, Some(t[1]), AovSet::default());
    other.fingerprint = Some(PRINT ^ 1);
    let b = p.save("b.exr", &other);
    let e = merge_error(&[a.clone(), b.clone()]);
    assert_names(
        &e,
        &[&b, &a],
        "was rendered from a different scene or settings than",
    );
    assert!(e.starts_with(&shown(&b)), "{e}");

    // Another picture size.
    let taller = scene(&yaml("width: 37, height: 24", ""));
    let window = Window::tile(1, 2, 37, 24).unwrap();
    let frame = render_window(&taller, Some(window), AovSet::default());
    let b = p.save("taller.exr", &frame);
    let e = merge_error(&[a.clone(), b.clone()]);
    assert_names(&e, &[&a, &b], "is part of a 37x24 picture");
    assert!(e.contains("of a 37x23 one"), "{e}");

    // Other channels.
    let depth = AovSet {
        depth: true,
        ..AovSet::default()
    };
    let b = p.part("depth.exr", t[1], depth);
    let e = merge_error(&[a.clone(), b.clone()]);
    assert_names(&e, &[&a, &b], "has the channels B, G, R, Z");

    // No fingerprint: not known to be a part of anything.
    let mut plain = render_window(&p.scene, Some(t[1]), AovSet::default());
    plain.fingerprint = None;
    let b = p.save("plain.exr", &plain);
    let e = merge_error(&[a, b.clone()]);
    assert_names(&e, &[&b], FINGERPRINT_ATTRIBUTE);
}

#[test]
fn files_that_are_no_parts_are_refused() {
    let p = Parts::new();
    let t = tiles(2, 37, 23);
    let a = p.part("a.exr", t[0], AovSet::default());

    // A PNG part.
    let png = p.part("b.png", t[1], AovSet::default());
    let e = merge_error(&[a.clone(), png.clone()]);
    assert_names(&e, &[&png], "is not an OpenEXR file");

    // An EXR part cut short.
    let b = p.part("b.exr", t[1], AovSet::default());
    let bytes = std::fs::read(&b).unwrap();
    for keep in [bytes.len() - 1, bytes.len() / 2, 100, 3] {
        std::fs::write(&b, &bytes[..keep]).unwrap();
        let e = merge_error(&[a.clone(), b.clone()]);
        assert!(e.starts_with(&shown(&b)), "{keep} bytes kept: {e}");
    }

    // Missing files, folders and nothing at all.
    let missing = p.path("missing.exr");
    let e = merge_error(&[a.clone(), missing.clone()]);
    assert_names(&e, &[&missing], "no such file");
    let e = merge_error(&[a.clone(), p.dir.path().to_path_buf()]);
    assert!(e.contains("not a regular file"), "{e}");
    assert!(matches!(
        image::merge(&[], &Limits::default()),
        Err(MergeError::NoParts)
    ));

    // Parts larger than the memory allowed.
    let tight = Limits {
        max_frame_bytes: 64,
        ..Limits::default()
    };
    let e = image::merge(std::slice::from_ref(&a), &tight)
        .unwrap_err()
        .to_string();
    assert_names(&e, &[&a], "--max-memory");
    let whole = p.part(
        "whole.exr",
        Window::full(37, 23).unwrap(),
        AovSet::default(),
    );
    let few = Limits {
        max_pixels: 100,
        ..Limits::default()
    };
    let e = image::merge(&[whole], &few).unwrap_err().to_string();
    assert!(e.contains("--max-pixels"), "{e}");
}

#[test]
fn names_in_messages_are_escaped() {
    let p = Parts::new();
    let t = tiles(2, 37, 23);
    let a = p.part("a\x1b[31m.png", t[0], AovSet::default());
    let e = merge_error(&[a]);
    assert!(!e.contains('\x1b'), "{e}");
    assert!(e.contains("a\\e[31m.png is not an OpenEXR file"), "{e}");
}

#[test]
fn windows_outside_the_picture_are_refused() {
    let scene = scene(&yaml(SMALL, ""));
    for window in [
        Window {
            x0: 0,
            y0: 0,
            x1: 38,
            y1: 5,
        },
        Window {
            x0: 3,
            y0: 3,
            x1: 3,
            y1: 5,
        },
    ] {
        let options = RenderOptions {
            window: Some(window),
            ..RenderOptions::default()
        };
        let e = render(&scene, &options).unwrap_err();
        assert!(matches!(e, RenderError::Window(_)), "{e}");
    }
}

/// The rows of a part, as a checkpoint holds them.
fn rows_of(frame: &Frame) -> Vec<(u32, RenderedRow)> {
    let w = frame.width as usize;
    let row = |v: &Option<Vec<[f32; 3]>>, y: usize| {
        v.as_ref()
            .map(|v| v[y * w..(y + 1) * w].to_vec())
            .unwrap_or_default()
    };
    (0..frame.height as usize)
        .map(|y| {
            (
                frame.window.y0 + y as u32,
                RenderedRow {
                    color: frame.color[y * w..(y + 1) * w].to_vec(),
                    normal: row(&frame.normal, y),
                    depth: frame
                        .depth
                        .as_ref()
                        .map(|d| d[y * w..(y + 1) * w].to_vec())
                        .unwrap_or_default(),
                    albedo: row(&frame.albedo, y),
                },
            )
        })
        .collect()
}

#[test]
fn a_resumed_part_equals_one_never_interrupted() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("part.ckpt");
    let scene = scene(&yaml(&format!("{SMALL}, samples: 2"), ""));
    let window = Window::crop(4, 6, 31, 20, 37, 23).unwrap();
    let whole = render_window(&scene, Some(window), ALL);
    // Every other row was finished before the interruption.
    let done: Vec<(u32, RenderedRow)> = rows_of(&whole).into_iter().step_by(2).collect();
    Checkpoint::save(
        &path,
        7,
        (37, 23),
        window,
        ALL,
        done.iter().map(|(y, r)| (*y, r)),
    )
    .unwrap();
    let options = |window| RenderOptions {
        threads: Some(2),
        aovs: ALL,
        window: Some(window),
        checkpoint: Some(CheckpointOptions {
            path: path.clone(),
            interval: std::time::Duration::from_secs(3600),
            fingerprint: 7,
            settings: Vec::new(),
        }),
        resume: Some(Checkpoint::load(&path).unwrap()),
        ..RenderOptions::default()
    };
    let (mut resumed, stats) = render(&scene, &options(window)).unwrap();
    resumed.fingerprint = Some(PRINT);
    assert_eq!((stats.rows_resumed, stats.rows_done), (7, 14));
    assert_same(&resumed, &whole, "resumed");

    // A checkpoint of one part does not resume another.
    let other = Window::crop(4, 6, 31, 21, 37, 23).unwrap();
    let e = render(&scene, &options(other)).unwrap_err().to_string();
    assert!(
        e.contains("--crop 4,6,31,20") && e.contains("--crop 4,6,31,21"),
        "{e}"
    );
    let e = render(
        &scene,
        &RenderOptions {
            window: None,
            ..options(window)
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("this render is of the whole picture"), "{e}");

    // A part stopped before it began saves its window, and no rows.
    let cancel = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let (_, stats) = render(
        &scene,
        &RenderOptions {
            cancel: Some(cancel),
            resume: None,
            ..options(window)
        },
    )
    .unwrap();
    assert!(stats.interrupted);
    let saved = Checkpoint::load(&path).unwrap();
    assert_eq!(
        (saved.width, saved.height, saved.window, saved.rows.len()),
        (37, 23, window, 0)
    );
}

/// Where the JSON progress test's child renders.
const JSON_CHILD: &str = "STRAHL_PARTS_JSON_CHILD";

#[test]
fn json_progress_counts_the_rows_of_the_part() {
    if std::env::var_os(JSON_CHILD).is_some() {
        // The child: render a tile with JSON progress on stderr.
        let scene = scene(&yaml("width: 37, height: 200", ""));
        let options = RenderOptions {
            threads: Some(2),
            progress: Progress::Json { frame: 42 },
            window: Some(Window::tile(1, 3, 37, 200).unwrap()),
            ..RenderOptions::default()
        };
        render(&scene, &options).unwrap();
        return;
    }
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "parts::json_progress_counts_the_rows_of_the_part",
            "--nocapture",
        ])
        .env(JSON_CHILD, "1")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let stderr = String::from_utf8(out.stderr).unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    // The child ran this one test: a renamed test would run none and pass.
    assert!(stdout.contains("1 passed"), "{stdout}");
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("{\"frame\""))
        .collect();
    assert!(lines.len() >= 2, "{stderr}");
    let mut last = 0;
    for line in &lines {
        let value: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(value["frame"], 42, "{line}");
        // Tile 1 of 3 of 200 rows: rows 66..133.
        assert_eq!(value["total"], 67, "{line}");
        let done = value["done"].as_u64().unwrap();
        assert!(done >= last && done <= 67, "{stderr}");
        last = done;
    }
    assert_eq!(lines[0], "{\"frame\":42,\"done\":0,\"total\":67}");
    assert_eq!(
        *lines.last().unwrap(),
        "{\"frame\":42,\"done\":67,\"total\":67}"
    );
}
