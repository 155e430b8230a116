//! `strahl render MODEL`: a model file shown in a scene made for it (a
//! floor, lights, the automatic camera), `--turn`, `--up`, `--save-scene`;
//! the `up` key of mesh and import nodes; and `camera: auto`.

use crate::common::strahl_at_root as strahl;
use std::path::{Path, PathBuf};
use std::process::Output;
use strahl::format::{LoadOptions, ModelUp, ModelView, load_str, model_scene, scene_bounds};
use strahl::math::DVec3;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn ok(result: &Output) {
    assert!(
        result.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&result.stderr)
    );
}

/// Renders `model` at 64 × 48 into `out`, with `extra` options.
fn render(model: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "render",
        model.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "64",
        "--height",
        "48",
        "-q",
    ];
    args.extend_from_slice(extra);
    strahl(&args)
}

fn pixel(path: &Path, x: u32, y: u32) -> [u8; 3] {
    let img = image::open(path).unwrap().to_rgb8();
    img.get_pixel(x, y).0
}

#[test]
fn a_model_file_is_framed_above_its_floor() {
    let dir = tempfile::tempdir().unwrap();
    for model in ["cube.obj", "cube_binary.stl", "cube_ascii.ply", "cubes.glb"] {
        let out = dir.path().join(format!("{model}.png"));
        ok(&render(&data(model), &out, &[]));
        // The top-left corner sees the sky above the floor's horizon.
        let background = pixel(&out, 0, 0);
        assert_ne!(
            pixel(&out, 32, 24),
            background,
            "{model}: the centre shows it"
        );
        assert_ne!(
            pixel(&out, 32, 47),
            background,
            "{model}: the floor is below"
        );
    }
}

#[test]
fn the_models_bounds_project_inside_the_picture() {
    for (model, width, height) in [("cube.obj", 64, 48), ("cube_binary.stl", 30, 90)] {
        let view = ModelView {
            width,
            height,
            ..ModelView::default()
        };
        let (_, mut source) = model_scene(&data(model), &view, &LoadOptions::default()).unwrap();
        let graph = source.at(0.0).unwrap();
        let bounds = scene_bounds(&graph);
        assert!((bounds.min.y).abs() < 1e-9, "{model} stands on y = 0");
        let camera = graph.camera;
        let tan_half = camera.half_height();
        let aspect = f64::from(width) / f64::from(height);
        for corner in bounds.corners() {
            let v = corner - camera.position();
            let depth = v.dot(camera.forward());
            assert!(depth > 0.0);
            let (x, y) = (v.dot(camera.right()) / depth, v.dot(camera.up()) / depth);
            assert!(
                y.abs() < tan_half,
                "{model}: {corner} is in the frame vertically"
            );
            assert!(
                x.abs() < tan_half * aspect,
                "{model}: {corner} is in the frame across"
            );
        }
    }
}

#[test]
fn turning_the_model_changes_the_picture() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
    ok(&render(&data("cube.obj"), &a, &[]));
    ok(&render(&data("cube.obj"), &b, &["--turn", "-30"]));
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn the_saved_scene_renders_the_same_picture() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("scenes");
    std::fs::create_dir(&sub).unwrap();
    let saved = sub.join("cubes.yaml");
    let (direct, again) = (dir.path().join("direct.png"), dir.path().join("again.png"));
    let result = render(
        &data("cubes.glb"),
        &direct,
        &["--turn", "30", "--save-scene", saved.to_str().unwrap()],
    );
    ok(&result);
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(
        text.contains("import:") && text.contains("rotate: [0, 30, 0]"),
        "{text}"
    );
    assert!(
        text.lines().any(|l| l.trim_start().starts_with('#')),
        "commented"
    );
    // The saved scene keeps the picture's size; no option is needed.
    let result = strahl(&[
        "render",
        saved.to_str().unwrap(),
        "-o",
        again.to_str().unwrap(),
        "-q",
    ]);
    ok(&result);
    assert_eq!(
        std::fs::read(&direct).unwrap(),
        std::fs::read(&again).unwrap()
    );
}

#[test]
fn stl_files_are_taken_as_z_up_unless_told() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let saved = |extra: &[&str], name: &str| {
        let path = dir.path().join(name);
        let mut args = vec!["--save-scene", path.to_str().unwrap()];
        args.extend_from_slice(extra);
        ok(&render(&data("cube_binary.stl"), &out, &args));
        std::fs::read_to_string(path).unwrap()
    };
    assert!(saved(&[], "guess.yaml").contains("up: z"));
    assert!(!saved(&["--up", "y"], "y.yaml").contains("up: z"));
    assert!(saved(&["--up", "z"], "z.yaml").contains("up: z"));
    assert_eq!(ModelUp::guess(Path::new("part.stl")), ModelUp::Z);
    assert_eq!(ModelUp::guess(Path::new("duck.obj")), ModelUp::Y);
}

#[test]
fn up_z_stands_a_mesh_up() {
    let scene = |up: &str| {
        format!(
            "camera: {{ position: [0, 0, 9], look_at: [0, 0, 0] }}\nobjects:\n  - mesh: {{ file: {:?}{up} }}\n",
            data("cube_binary.stl").to_str().unwrap()
        )
    };
    let plain = load_str(&scene(""), "scene.yaml").unwrap();
    let b = scene_bounds(&plain);
    assert_eq!((b.min, b.max), (DVec3::ZERO, DVec3::ONE));
    let same = load_str(&scene(", up: y"), "scene.yaml").unwrap();
    assert_eq!(scene_bounds(&same), b);
    let stood = load_str(&scene(", up: z"), "scene.yaml").unwrap();
    let b = scene_bounds(&stood);
    assert_eq!(b.min, DVec3::new(0.0, 0.0, -1.0));
    assert_eq!(b.max, DVec3::new(1.0, 1.0, 0.0));
    let e = load_str(&scene(", up: x"), "scene.yaml").unwrap_err();
    let message = e.to_string();
    assert!(message.contains("objects[0].mesh.up"), "{message}");
    assert!(message.contains("`y` or `z`"), "{message}");
}

#[test]
fn up_z_stands_an_import_up() {
    let scene = |up: &str| {
        format!(
            "camera: {{ position: [0, 0, 9], look_at: [0, 0, 0] }}\nobjects:\n  - import: {{ file: {:?}{up} }}\n",
            data("cubes.gltf").to_str().unwrap()
        )
    };
    let a = scene_bounds(&load_str(&scene(""), "scene.yaml").unwrap());
    let b = scene_bounds(&load_str(&scene(", up: z"), "scene.yaml").unwrap());
    // A quarter turn about x: y becomes -z, z becomes y.
    assert!((b.min.y - a.min.z).abs() < 1e-9 && (b.max.y - a.max.z).abs() < 1e-9);
    assert!((b.min.z + a.max.y).abs() < 1e-9 && (b.max.z + a.min.y).abs() < 1e-9);
}

#[test]
fn camera_auto_frames_the_scene() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("auto.yaml");
    std::fs::write(
        &scene,
        "camera: auto\nimage: { width: 64, height: 48 }\nlights:\n  - point: { position: [0, 9, 9] }\n\
         objects:\n  - sphere: { center: [5, 1, -3] }\n  - plane: { point: [0, -1, 0] }\n",
    )
    .unwrap();
    let out = dir.path().join("auto.png");
    ok(&strahl(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ]));
    assert_ne!(
        pixel(&out, 32, 24),
        [0, 0, 0],
        "the sphere is in the middle"
    );
    let graph = strahl::format::load(&scene).unwrap();
    let toward = (DVec3::new(5.0, 1.0, -3.0) - graph.camera.position()).normalize();
    assert!((graph.camera.forward() - toward).length() < 1e-9);
    // A scene of planes has nothing to frame.
    std::fs::write(&scene, "camera: auto\nobjects:\n  - plane: {}\n").unwrap();
    let result = strahl(&["check", scene.to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(
        stderr.contains("1:9: camera:") && stderr.contains("planes are left out"),
        "{stderr}"
    );
}

#[test]
fn check_takes_a_model_file() {
    let result = strahl(&["check", data("cube.obj").to_str().unwrap()]);
    ok(&result);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        stdout.contains(": ok") && stdout.contains("1 mesh, 1 plane"),
        "{stdout}"
    );
}

#[test]
fn model_options_are_refused_for_scenes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let saved = dir.path().join("s.yaml");
    let scene = data("obj.yaml");
    for extra in [
        vec!["--save-scene", saved.to_str().unwrap()],
        vec!["--turn", "10"],
    ] {
        let result = render(&scene, &out, &extra);
        assert_eq!(result.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&result.stderr).contains("is for model files"));
    }
    // The saved scene is YAML, and never the model itself.
    let result = render(&data("cube.obj"), &out, &["--save-scene", "x.png"]);
    assert_eq!(result.status.code(), Some(2));
    let model = data("cube.obj");
    let result = strahl(&["render", "x.obj", "--save-scene", model.to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(2));
    assert!(!saved.exists() && !out.exists());
}

#[test]
fn the_help_names_the_model_formats() {
    for command in ["render", "check"] {
        let result = strahl(&[command, "--help"]);
        ok(&result);
        let help = String::from_utf8_lossy(&result.stdout);
        let help = help.split_whitespace().collect::<Vec<_>>().join(" ");
        for format in [".yaml", ".nff", ".obj", ".ply", ".stl", ".gltf", ".glb"] {
            assert!(
                help.contains(format),
                "{command} --help names {format}: {help}"
            );
        }
        assert!(help.contains("framed automatically"), "{help}");
    }
}

#[test]
fn a_model_without_triangles_or_broken_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.obj");
    std::fs::write(&empty, "v 0 0 0\nv 1 0 0\n").unwrap();
    let out = dir.path().join("out.png");
    let result = render(&empty, &out, &[]);
    assert_eq!(result.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("nothing of finite size"), "{stderr}");
    // A broken model's error points at the node that names it.
    let result = render(&data("broken.obj"), &out, &[]);
    assert_eq!(result.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("(the scene made for it)"), "{stderr}");
    assert!(
        stderr.contains("objects[0].mesh.file: cannot use `broken.obj`"),
        "{stderr}"
    );
    assert!(!out.exists());
}
