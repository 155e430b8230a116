//! Animation as the scene format defines it: keyed values at chosen times
//! for each interpolation, a moving sphere's depth against its keys, frames
//! on the command line (alone equal to in a sequence, skipped when they
//! exist), and the errors of bad keys and frames.

use std::path::Path;
use std::process::{Command, Output};
use strahl::format::{LoadOptions, SceneSource};
use strahl::image::AovSet;
use strahl::render::{RenderOptions, render};
use strahl::{Scene, SceneGraph};

fn source(yaml: &str) -> SceneSource {
    SceneSource::from_text(yaml.to_owned(), "test.yaml", &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn at(yaml: &str, time: f64) -> SceneGraph {
    source(yaml).at(time).unwrap_or_else(|e| panic!("{e}"))
}

fn error(yaml: &str, time: f64) -> String {
    match SceneSource::from_text(yaml.to_owned(), "test.yaml", &LoadOptions::default())
        .and_then(|mut s| s.at(time))
    {
        Ok(_) => panic!("expected an error"),
        Err(e) => format!("{e}"),
    }
}

/// A scene whose camera position is keyed as `keys` with `interpolation`.
fn keyed_camera(keys: &str, interpolation: &str) -> String {
    format!(
        "animation: {{ frames: 10, fps: 2 }}
camera: {{ position: {{ keys: {keys}, interpolation: {interpolation} }}, look_at: [0, 0, 10] }}
objects: []
"
    )
}

fn camera_x(graph: &SceneGraph) -> f64 {
    graph.camera.position().x
}

const KEYS: &str = "[[0, [0, 0, 0]], [1, [2, 0, 0]], [3, [0, 0, 0]]]";

#[test]
fn linear_keys_go_straight_and_hold_outside() {
    let yaml = keyed_camera(KEYS, "linear");
    for (t, x) in [
        (-1.0, 0.0),
        (0.0, 0.0),
        (0.25, 0.5),
        (1.0, 2.0),
        (2.5, 0.5),
        (7.0, 0.0),
    ] {
        assert_eq!(camera_x(&at(&yaml, t)), x, "at {t}");
    }
}

#[test]
fn step_keys_hold_until_the_next() {
    let yaml = keyed_camera(KEYS, "step");
    for (t, x) in [(0.5, 0.0), (0.999, 0.0), (1.0, 2.0), (2.9, 2.0), (3.0, 0.0)] {
        assert_eq!(camera_x(&at(&yaml, t)), x, "at {t}");
    }
}

#[test]
fn smooth_keys_follow_catmull_rom() {
    let yaml = keyed_camera(KEYS, "smooth");
    // Hermite on 0..1 with tangents 2 (one-sided) and 0 (centred):
    // 0.125 * 2 + 0.5 * 2 = 1.25 halfway; on 1..3 with tangents 0 and -1,
    // h = 2: 0.5 * 2 + 0.125 * 2 = 1.25 halfway.
    for (t, x) in [(0.5, 1.25), (2.0, 1.25), (1.0, 2.0)] {
        assert!((camera_x(&at(&yaml, t)) - x).abs() < 1e-12, "at {t}");
    }
}

#[test]
fn numbers_colours_and_rotations_can_be_keyed() {
    let yaml = "animation: { frames: 3 }
camera: { position: [0, 0, -5], look_at: [0, 0, 0], fov: { keys: [[0, 30], [2, 50]] } }
lights:
  - point: { position: [0, 5, 0], color: { keys: [[0, [0, 0, 0]], [1, \"#ffffff\"]] } }
  - point: { position: [0, 5, 0], color: { keys: [[0, black], [1, White]] } }
objects:
  - sphere: {}
    transform: [{ rotate: { keys: [[0, { axis: [0, 0, 1], angle: 0 }], [1, { axis: [0, 0, 1], angle: 90 }]] } }]
";
    let g = at(yaml, 1.0);
    let fov = g.camera.projection();
    assert!(
        matches!(fov, strahl::camera::Projection::Perspective { fov_y } if (fov_y.to_degrees() - 40.0).abs() < 1e-9),
        "{fov:?}"
    );
    let half = at(yaml, 0.5);
    assert!((half.lights[0].diffuse.x - 0.5).abs() < 1e-12);
    assert_eq!(
        half.lights[1].diffuse, half.lights[0].diffuse,
        "named colours key too"
    );
    // Halfway the sphere has turned 45° about z: x goes to (cos 45°, sin 45°).
    let t = half.objects[0].transform();
    let p = t.apply_point(strahl::math::DVec3::X);
    let c = std::f64::consts::FRAC_1_SQRT_2;
    assert!((p.x - c).abs() < 1e-12 && (p.y - c).abs() < 1e-12, "{p}");
}

/// A sphere moving away from an orthographic camera along z, keyed.
const MOVING: &str = "animation: { frames: 5, fps: 4 }
image: { width: 9, height: 9 }
camera: { position: [0, 0, -10], look_at: [0, 0, 0], projection: orthographic, view_height: 4 }
objects:
  - sphere: { radius: 1 }
    transform: [{ translate: { keys: [[0, [0, 0, 0]], [1, [0, 0, 4]]] } }]
";

#[test]
fn a_moving_sphere_is_where_its_keys_say() {
    let mut s = source(MOVING);
    let clock = s.clock().unwrap();
    for frame in 0..clock.frames {
        let time = clock.time(frame);
        let scene = Scene::new(s.at(time).unwrap()).unwrap();
        let options = RenderOptions {
            aovs: AovSet {
                depth: true,
                ..AovSet::default()
            },
            ..RenderOptions::default()
        };
        let (image, _) = render(&scene, &options).unwrap();
        let depth = image.depth.unwrap()[4 * 9 + 4];
        // The centre ray meets the sphere's near side at z = 4t - 1.
        let expected = (4.0 * time - 1.0) + 10.0;
        assert!(
            (f64::from(depth) - expected).abs() < 1e-4,
            "frame {frame}: depth {depth}, expected {expected}"
        );
    }
}

#[test]
fn bad_keys_are_errors_with_their_place() {
    let cases = [
        (
            "[[0, 1], [0, 2]]",
            "keys must rise: key 1 at 0 s does not come after key 0 at 0 s",
        ),
        (
            "[[0, [1, 2, 3]], [1, [1, 2]]]",
            "key 0 holds a list of 3, this one a list of 2",
        ),
        (
            "[[0, 1], [1, { axis: [0, 1, 0], angle: 3 }]]",
            "every key holds the same kind",
        ),
        ("[[0, \"rouge\"]]", "a keyed value is a number"),
        ("[]", "at least one key"),
        ("[[0]]", "expected a key `[time, value]`"),
    ];
    for (keys, says) in cases {
        let yaml = format!(
            "camera: {{ position: [0, 0, -5], look_at: [0, 0, 0], fov: {{ keys: {keys} }} }}\nobjects: []\n"
        );
        let e = error(&yaml, 0.0);
        assert!(e.contains(says), "{keys}: {e}");
        assert!(e.contains("test.yaml:1:"), "{keys}: {e}");
    }
    // A value of the wrong type for its key, once resolved.
    let e = error(
        "camera: { position: [0, 0, -5], look_at: [0, 0, 0], fov: { keys: [[0, [1, 2, 3]], [1, [1, 2, 3]]] } }\nobjects: []\n",
        0.5,
    );
    assert!(e.contains("expected a number"), "{e}");
    let e = error(
        "camera: { position: [0, 0, -5], look_at: [0, 0, 0], fov: { keys: [[0, 30]], interpolation: smoth } }\nobjects: []\n",
        0.0,
    );
    assert!(
        e.contains("unknown interpolation `smoth`") && e.contains("smooth"),
        "{e}"
    );
    let e = error(
        "image: { width: { keys: [[0, 10]] } }\ncamera: { position: [0, 0, -5], look_at: [0, 0, 0] }\nobjects: []\n",
        0.0,
    );
    assert!(e.contains("`image` settings cannot be keyed"), "{e}");
    let e = error(
        "animation: { frames: 0 }\ncamera: { position: [0, 0, -5], look_at: [0, 0, 0] }\nobjects: []\n",
        0.0,
    );
    assert!(e.contains("animation.frames"), "{e}");
}

#[test]
fn a_material_named_keys_is_a_material() {
    let g = at(
        "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }
materials: { keys: { color: [1, 0, 0] } }
objects: [{ sphere: {}, material: keys }]
",
        0.0,
    );
    assert_eq!(g.materials.len(), 2);
}

fn strahl(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// Runs `strahl render SCENE EXTRA...` in `dir`, which must succeed.
fn render_ok(dir: &Path, scene: &str, extra: &[&str]) -> Output {
    let mut args = vec!["render", scene];
    args.extend_from_slice(extra);
    let out = strahl(&args, dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn bounce() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes/bounce.yaml")
        .to_str()
        .unwrap()
        .to_owned()
}

#[test]
fn a_frame_alone_equals_the_same_frame_in_a_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let scene = bounce();
    let small = ["--width", "48", "--height", "27", "--samples", "2"];
    let run = |extra: &[&str]| render_ok(dir.path(), &scene, &[&small, extra].concat());
    run(&["--frames", "9..12", "-o", "seq.##.png", "--quiet"]);
    run(&["--frame", "11", "-o", "alone.png", "--quiet"]);
    let read = |name: &str| std::fs::read(dir.path().join(name)).unwrap();
    assert_eq!(read("seq.11.png"), read("alone.png"));
    assert_ne!(read("seq.09.png"), read("seq.10.png"), "the ball moves");
    // --time at a frame's time is that frame (frame 11 at 24 fps).
    run(&[
        "--time",
        &format!("{}", 11.0 / 24.0),
        "-o",
        "timed.png",
        "--quiet",
    ]);
    assert_eq!(read("timed.png"), read("alone.png"));
    // Existing frames are left alone.
    std::fs::write(dir.path().join("seq.10.png"), b"kept").unwrap();
    let out = run(&["--frames", "9..12", "-o", "seq.##.png", "--skip-existing"]);
    assert_eq!(read("seq.10.png"), b"kept");
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(
        said.contains("frame 10: seq.10.png exists, skipped"),
        "{said}"
    );
}

#[test]
fn frame_options_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let scene = bounce();
    let cases: [(&[&str], &str); 6] = [
        (
            &["--frame", "48"],
            "frame 48 is outside the animation: its frames are 0 to 47",
        ),
        (
            &["--frames", "0..3", "-o", "x.png"],
            "4 frames need an output name with `#`",
        ),
        (
            &["--frames", "..3", "-o", "x.#.png"],
            "a frame number is missing",
        ),
        (
            &["--frames", "0..2", "-o", "x.#.png", "--checkpoint", "c.ck"],
            "keep one frame",
        ),
        (&["--frame", "1", "--time", "2"], "cannot be used with"),
        (
            &["--frames", "0..2", "-o", "x.#.png", "--partial"],
            "--partial goes with one frame",
        ),
    ];
    for (extra, says) in cases {
        let mut args = vec!["render", scene.as_str()];
        args.extend_from_slice(extra);
        let out = strahl(&args, dir.path());
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        let said = String::from_utf8_lossy(&out.stderr);
        assert!(said.contains(says), "{extra:?}: {said}");
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn a_gltf_file_moves_with_the_scene_clock() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let gltf = strahl::models::load_gltf(&data.join("animated.gltf")).unwrap();
    let yaml = "animation: { frames: 25, fps: 12 }
camera: { file: animated.gltf }
lights: [{ import: { file: animated.gltf } }]
objects: [{ import: { file: animated.gltf } }]
";
    let file = data.join("scene.yaml");
    let mut s = SceneSource::from_text(
        yaml.to_owned(),
        file.to_str().unwrap(),
        &LoadOptions::default(),
    )
    .unwrap();
    let mut bounds = Vec::new();
    for t in [0.0, 0.5, 1.0] {
        let graph = s.at(t).unwrap();
        let camera = &gltf.cameras_at(t)[0];
        assert!(
            (graph.camera.position() - camera.position).length() < 1e-9,
            "camera at {t}"
        );
        assert_eq!(graph.lights, gltf.lights_at(t), "lights at {t}");
        bounds.push(Scene::new(graph).unwrap().summary().bounds.unwrap());
    }
    assert!(s.changes_over_time());
    assert_ne!(bounds[0], bounds[1], "the meshes move");
}

#[test]
fn a_moving_camera_over_still_shapes_renders_each_frame_as_alone() {
    // Only the view is keyed: the shapes are compiled once for the sequence.
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("flyby.yaml");
    std::fs::write(
        &scene,
        "animation: { frames: 4, fps: 2 }
image: { width: 24, height: 16 }
camera: { position: { keys: [[0, [0, 1, -5]], [1.5, [3, 2, -4]]], interpolation: smooth }, look_at: [0, 0, 0] }
lights: [{ point: { position: [0, 5, -5], color: { keys: [[0, 1], [1.5, [1, 0.5, 0]]] } } }]
fog: { color: 0.5, distance: { keys: [[0, 50], [1.5, 5]] } }
objects: [{ sphere: {} }, { plane: { normal: [0, 1, 0], point: [0, -1, 0] } }]
",
    )
    .unwrap();
    let scene = scene.to_str().unwrap();
    let run = |extra: &[&str]| render_ok(dir.path(), scene, &[&["--quiet"], extra].concat());
    run(&["-o", "f.#.png"]);
    for f in 0..4 {
        let alone = format!("alone{f}.png");
        run(&["--frame", &f.to_string(), "-o", &alone]);
        let read = |name: &str| std::fs::read(dir.path().join(name)).unwrap();
        assert_eq!(read(&format!("f.{f}.png")), read(&alone), "frame {f}");
    }
}

#[test]
fn still_objects_compiled_once_give_the_frames_rendered_alone() {
    // Keys only inside objects: the other objects are compiled by the first
    // frame and shared by the rest. Among them a plane, a define, a CSG
    // object and a pattern bound to a moved node's space; an animated glTF
    // import moves with its file.
    let dir = tempfile::tempdir().unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    std::fs::copy(data.join("animated.gltf"), dir.path().join("animated.gltf")).unwrap();
    let scene = dir.path().join("mixed.yaml");
    std::fs::write(
        &scene,
        "animation: { frames: 4, fps: 4 }
image: { width: 32, height: 24, samples: 2 }
camera: { position: [0, 3, -9], look_at: [0, 0.5, 0] }
lights: [{ point: { position: [-4, 6, -5] } }]
materials:
  tiles: { color: { checker: [[1, 1, 1], [0.2, 0.3, 0.4]] } }
define:
  post: { group: [{ cylinder: { base: [0, 0, 0], apex: [0, 2, 0], radius: 0.2 } }, { sphere: { center: [0, 2, 0], radius: 0.3 } }] }
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: tiles
  - instance: post
    transform: [{ translate: [-2, 0, 1] }]
  - difference: [{ box: { min: [-0.5, 0, -0.5], max: [0.5, 1, 0.5] } }, { sphere: { center: [0, 1, 0], radius: 0.6 } }]
    transform: [{ rotate: [0, 30, 0] }, { translate: [2, 0, 1] }]
  - sphere: { radius: 0.5 }
    material: tiles
    transform: [{ scale: 0.5 }, { translate: [0, 1.5, 2] }]
  - sphere: { radius: 0.5 }
    material: { color: { keys: [[0, [1, 0, 0]], [1, [0, 0, 1]]] } }
    transform: [{ translate: { keys: [[0, [-1, 0.5, -1]], [1, [1, 0.5, -1]]], interpolation: smooth } }]
  - import: { file: animated.gltf }
    transform: [{ scale: 0.5 }, { translate: [0, 0.1, -2] }]
",
    )
    .unwrap();
    let scene = scene.to_str().unwrap();
    let run = |extra: &[&str]| render_ok(dir.path(), scene, &[&["--quiet"], extra].concat());
    run(&["-o", "f.#.exr", "--aov", "depth"]);
    let read = |name: &str| std::fs::read(dir.path().join(name)).unwrap();
    for f in 0..4 {
        let alone = format!("alone{f}.exr");
        run(&["--frame", &f.to_string(), "-o", &alone, "--aov", "depth"]);
        assert_eq!(read(&format!("f.{f}.exr")), read(&alone), "frame {f}");
    }
    assert_ne!(read("f.0.exr"), read("f.3.exr"), "the sphere moves");
    let mut s = SceneSource::open(Path::new(scene), &LoadOptions::default()).unwrap();
    let graph = s.at(0.5).unwrap();
    assert_eq!(
        graph.moving,
        Some(vec![false, false, false, false, true, true])
    );
    // Frame 0 draws what the same scene written as a still at time 0 draws
    // (compiled without the split).
    let text = std::fs::read_to_string(scene).unwrap();
    let still = text
        .replace("animation: { frames: 4, fps: 4 }\n", "")
        .replace("{ keys: [[0, [1, 0, 0]], [1, [0, 0, 1]]] }", "[1, 0, 0]")
        .replace(
            "{ keys: [[0, [-1, 0.5, -1]], [1, [1, 0.5, -1]]], interpolation: smooth }",
            "[-1, 0.5, -1]",
        );
    assert!(!still.contains("keys"));
    std::fs::write(dir.path().join("still.yaml"), still).unwrap();
    let out = strahl(
        &[
            "render",
            "still.yaml",
            "-q",
            "-o",
            "still.exr",
            "--aov",
            "depth",
        ],
        dir.path(),
    );
    assert!(out.status.success());
    let pixels = |name: &str| {
        let scene = Scene::new(strahl::format::load(&dir.path().join(name)).unwrap()).unwrap();
        scene.summary().bounds
    };
    assert_eq!(pixels("still.yaml"), pixels("mixed.yaml"));
    let frame = |name: &str| exr_values(&dir.path().join(name));
    let (a, b) = (frame("f.0.exr"), frame("still.exr"));
    assert_eq!(a.len(), b.len());
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-5, "frame 0 differs from the still by {worst}");
}

/// Every sample of every channel of an EXR file strahl wrote.
fn exr_values(path: &Path) -> Vec<f32> {
    use exr::prelude::*;
    let image = read_all_flat_layers_from_file(path).unwrap();
    let mut values = Vec::new();
    for layer in &image.layer_data {
        for channel in &layer.channel_data.list {
            if let FlatSamples::F32(v) = &channel.sample_data {
                values.extend(v.iter().map(|x| if x.is_finite() { *x } else { 1e30 }));
            }
        }
    }
    values
}
