//! The fuzz seeds kept in `fuzz/seeds/` (inputs that found bugs, and a few
//! that reach what the others do not) through the checks their fuzz targets
//! make, so that `cargo test` keeps them fixed without a fuzzer.

use std::path::{Path, PathBuf};
use strahl::checkpoint::Checkpoint;
use strahl::models::{Smoothing, load_gltf, load_meshes};
use strahl::render::{RenderOptions, render};

fn seeds(target: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/seeds")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no seeds in {}", dir.display());
    files
}

#[test]
fn render_seeds_load_and_render() {
    // The render target's corpus starts from its seeds and the example
    // scenes (fuzz/make-corpus.sh); the scenes make sure something renders.
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut inputs = seeds("render");
    inputs.extend(
        std::fs::read_dir(&scenes)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "yaml")),
    );
    let mut rendered = 0;
    for seed in inputs {
        let text = std::fs::read_to_string(&seed).unwrap();
        let Ok(mut graph) = strahl::format::load_str(&text, "seed.yaml") else {
            continue;
        };
        // As the render fuzz target does.
        graph.settings.cap_work(6, 2, 4);
        let limits = strahl::Limits {
            max_shapes: 10_000,
            ..strahl::Limits::default()
        };
        if let Ok(scene) = strahl::Scene::new(graph)
            && limits
                .check_scene(scene.summary().drawn(), scene.summary().overlap)
                .is_ok()
        {
            let options = RenderOptions {
                threads: Some(1),
                ..RenderOptions::default()
            };
            render(&scene, &options).unwrap();
            rendered += 1;
        }
    }
    assert!(rendered >= 3, "only {rendered} inputs rendered");
}

#[test]
fn the_scene_dictionary_knows_every_node_kind() {
    let dict = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/scene.dict");
    let dict = std::fs::read_to_string(dict).unwrap();
    for kind in strahl::format::NODE_KINDS {
        assert!(
            dict.lines().any(|l| l.trim() == format!("\"{kind}\"")),
            "fuzz/scene.dict lacks the node kind `{kind}`"
        );
    }
}

#[test]
fn mesh_seeds_load_or_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    for seed in seeds("meshes") {
        let bytes = std::fs::read(&seed).unwrap();
        let Some((&kind, file)) = bytes.split_first() else {
            continue;
        };
        let extension = ["obj", "ply", "stl", "gltf", "glb"][usize::from(kind % 5)];
        let path = dir.path().join(format!("seed.{extension}"));
        std::fs::write(&path, file).unwrap();
        if kind % 5 < 3 {
            let _ = load_meshes(&path, Smoothing::Smooth);
        } else {
            let _ = load_gltf(&path);
        }
    }
}

#[test]
fn checkpoint_seeds_load_and_save_back_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let save = |loaded: &Checkpoint, name: &str| {
        let path = dir.path().join(name);
        Checkpoint::save(
            &path,
            loaded.fingerprint,
            (loaded.width, loaded.height),
            loaded.window,
            loaded.aovs,
            loaded.rows.iter().map(|(y, r)| (*y, r)),
        )
        .unwrap();
        path
    };
    for seed in seeds("checkpoint") {
        // The seeds are of an older version: saved, they are of this one,
        // and that saves back byte for byte.
        let loaded = Checkpoint::load(&seed).unwrap_or_else(|e| panic!("{e}"));
        let first = save(&loaded, "first.ckpt");
        let again = Checkpoint::load(&first).unwrap_or_else(|e| panic!("{e}"));
        let second = save(&again, "second.ckpt");
        assert_eq!(
            std::fs::read(&first).unwrap(),
            std::fs::read(&second).unwrap()
        );
        assert_eq!(
            (
                loaded.fingerprint,
                loaded.width,
                loaded.height,
                loaded.rows.len()
            ),
            (
                again.fingerprint,
                again.width,
                again.height,
                again.rows.len()
            )
        );
    }
}

#[test]
fn command_line_seeds_never_touch_their_inputs() {
    let scene = "image: { width: 4, height: 4 }
camera: { position: [0, 1, -4], look_at: [0, 0, 0] }
lights: [{ point: { position: [2, 4, -3] } }]
objects:
  - sphere: { radius: 1, material: { reflective: 0.5, transparency: 0.5 } }
  - mesh: { file: m.obj }
";
    let model = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    for seed in seeds("cli") {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("s.yaml"), scene).unwrap();
        std::fs::write(dir.path().join("m.obj"), model).unwrap();
        let text = std::fs::read_to_string(&seed).unwrap();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_strahl"))
            .args(text.lines())
            .args(["--quiet"].iter().filter(|_| text.starts_with("render")))
            .current_dir(dir.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{}: {stderr}", seed.display());
        assert!(out.status.code().is_some());
        assert_eq!(
            std::fs::read_to_string(dir.path().join("s.yaml")).unwrap(),
            scene
        );
        assert_eq!(
            std::fs::read_to_string(dir.path().join("m.obj")).unwrap(),
            model
        );
    }
}
