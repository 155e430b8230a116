//! Any bytes given as a model file (OBJ, PLY, STL, glTF or GLB) must load or
//! be refused with an error. The first byte picks the format; the rest is
//! the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use strahl::models::{Smoothing, load_gltf, load_meshes};

fuzz_target!(|data: &[u8]| {
    let Some((&kind, file)) = data.split_first() else {
        return;
    };
    let extension = ["obj", "ply", "stl", "gltf", "glb"][usize::from(kind % 5)];
    let Ok(dir) = tempfile::tempdir() else {
        return;
    };
    let path = dir.path().join(format!("fuzz.{extension}"));
    if std::fs::write(&path, file).is_err() {
        return;
    }
    if kind % 5 < 3 {
        let _ = load_meshes(&path, Smoothing::Smooth);
    } else {
        let _ = load_gltf(&path);
    }
});
