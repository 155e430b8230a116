//! Any command line must run or be refused with an error: never a panic, a
//! hang or a lost input. The input is the arguments after `strahl`, one per
//! line; they run in a folder holding a scene (`s.yaml`), a model it uses
//! (`m.obj`) and an older picture (`old.png`), and whatever the command does,
//! the scene and the model must be left as they were. Renders are capped to
//! a few pixels, samples and bounces so that each run is quick.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use std::sync::OnceLock;

const SCENE: &str = "camera: { position: [0, 1, -4], look_at: [0, 0, 0] }
lights: [{ point: { position: [2, 4, -3] } }]
objects:
  - sphere: { radius: 1, material: { reflective: 0.5, transparency: 0.5 } }
  - mesh: { file: m.obj }
";
const MODEL: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

/// The folder the command lines run in, made once.
fn folder() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().expect("a temporary folder");
        std::env::set_current_dir(dir.path()).expect("into the folder");
        dir
    })
    .path()
}

fn lay_out(dir: &Path) {
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let _ = std::fs::remove_file(entry.path());
    }
    std::fs::write(dir.join("s.yaml"), SCENE).expect("the scene");
    std::fs::write(dir.join("m.obj"), MODEL).expect("the model");
    std::fs::write(dir.join("old.png"), b"not a picture").expect("the old picture");
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let dir = folder();
    lay_out(dir);
    let args = std::iter::once("strahl").chain(text.lines());
    let Ok(mut cli) = strahl::cli::Cli::parse_from_args(args) else {
        return;
    };
    cli.cap_work(4, 2, 4);
    let _ = strahl::cli::run(&cli);
    // Inputs are never written, whatever the outputs were called.
    assert_eq!(std::fs::read_to_string(dir.join("s.yaml")).ok().as_deref(), Some(SCENE));
    assert_eq!(std::fs::read_to_string(dir.join("m.obj")).ok().as_deref(), Some(MODEL));
});
