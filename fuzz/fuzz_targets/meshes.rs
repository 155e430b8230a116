//! Any bytes given as an OBJ, PLY or STL file must load or be refused with an
//! error. The first byte picks the format; the rest is the file.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&kind, file)) = data.split_first() else {
        return;
    };
    let extension = ["obj", "ply", "stl"][usize::from(kind % 3)];
    let Ok(dir) = tempfile::tempdir() else {
        return;
    };
    let path = dir.path().join(format!("fuzz.{extension}"));
    if std::fs::write(&path, file).is_ok() {
        let _ = strahl::models::load_meshes(&path, strahl::models::Smoothing::Smooth);
    }
});
