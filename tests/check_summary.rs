//! What `strahl check` and the closing line of `strahl render` say: kinds by
//! the names the file gives them, lights by kind, load time and memory.

use std::process::{Command, Output};

fn strahl(dir: &std::path::Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

const SCENE: &str = "image: { width: 16, height: 12 }\n\
camera: { position: [0, 0, -8], look_at: [0, 0, 0] }\n\
lights:\n  - point: { position: [0, 5, -5] }\n  - directional: { direction: [0, -1, 0] }\n  - spot: { position: [0, 4, -4], look_at: [0, 0, 0] }\n\
objects:\n  - cylinder: { base: [-2, 0, 0], apex: [-2, 1, 0], radius: 0.5 }\n  - cone: { base: [2, 0, 0], apex: [2, 1, 0], base_radius: 0.5 }\n  - ellipsoid: { radii: [1, 2, 0.5] }\n  - sphere: { center: [0, -2, 0], radius: 0.5 }\n";

#[test]
fn check_names_kinds_as_written_and_lights_by_kind() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.yaml"), SCENE).unwrap();
    let out = strahl(dir.path(), &["check", "s.yaml"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("4 shapes (1 cone, 1 cylinder, 1 ellipsoid, 1 sphere)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("lights:  3, 1 point, 1 directional, 1 spot (point, directional, spot)"),
        "{stdout}"
    );
}

#[test]
fn the_closing_line_gives_load_time_and_peak_memory() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.yaml"), SCENE).unwrap();
    let out = strahl(dir.path(), &["render", "s.yaml", "-o", "s.png"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let loaded = stderr
        .split_once("(loaded in ")
        .and_then(|(_, rest)| rest.split_once(" s"))
        .and_then(|(n, _)| n.parse::<f64>().ok());
    assert!(loaded.is_some_and(|s| s >= 0.0), "{stderr}");
    if cfg!(target_os = "linux") {
        let mb = stderr
            .split_once("peak memory ")
            .and_then(|(_, rest)| rest.split_once(" MB"))
            .and_then(|(n, _)| n.parse::<f64>().ok());
        assert!(mb.is_some_and(|m| m > 0.0), "{stderr}");
    }
}
