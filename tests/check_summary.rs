//! What `strahl check` and the closing line of `strahl render` say: kinds by
//! the names the file gives them, lights by kind, load time and memory.

use crate::common::strahl_in as strahl;

const SCENE: &str = "image: { width: 16, height: 12 }\n\
camera: { position: [0, 0, -8], look_at: [0, 0, 0] }\n\
lights:\n  - point: { position: [0, 5, -5] }\n  - directional: { direction: [0, -1, 0] }\n  - spot: { position: [0, 4, -4], look_at: [0, 0, 0] }\n\
objects:\n  - cylinder: { base: [-2, 0, 0], apex: [-2, 1, 0], radius: 0.5 }\n  - cone: { base: [2, 0, 0], apex: [2, 1, 0], base_radius: 0.5 }\n  - ellipsoid: { radii: [1, 2, 0.5] }\n  - sphere: { center: [0, -2, 0], radius: 0.5 }\n";

/// Writes `scene` as `name` in `dir`, runs `strahl check` on it, and gives
/// what it printed, once it has succeeded.
fn checked(dir: &std::path::Path, name: &str, scene: &str) -> String {
    std::fs::write(dir.join(name), scene).unwrap();
    let out = strahl(dir, &["check", name]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn check_names_kinds_as_written_and_lights_by_kind() {
    let dir = tempfile::tempdir().unwrap();
    let stdout = checked(dir.path(), "s.yaml", SCENE);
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

/// A square of two triangles, and one triangle.
const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";
const ONE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

#[test]
fn check_gives_each_mesh_file_its_triangles_and_counts_instances_in_the_total() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("square.obj"), SQUARE).unwrap();
    std::fs::create_dir(dir.path().join("parts")).unwrap();
    std::fs::write(dir.path().join("parts/one.obj"), ONE).unwrap();
    let scene = "camera: { position: [0, 0, -8], look_at: [0, 0, 0] }\n\
        lights: [{ point: { position: [0, 5, -5] } }]\n\
        define:\n  tri: { mesh: { file: parts/one.obj } }\n\
        objects:\n  - mesh: { file: square.obj }\n  - instance: tri\n  - instance: tri\n    transform: [{ translate: [2, 0, 0] }]\n  - instance: tri\n    transform: [{ translate: [-2, 0, 0] }]\n";
    let stdout = checked(dir.path(), "s.yaml", scene);
    // 2 + 3 × 1 drawn; 2 + 1 stored. Files in the order built (defines
    // first).
    assert!(
        stdout.contains(
            "  meshes:  parts/one.obj 1 triangle, square.obj 2 triangles; \
             5 triangles drawn, 3 stored\n"
        ),
        "{stdout}"
    );
    // Without instancing the two agree and are said once.
    let once = scene.split("  - instance: tri\n").next().unwrap();
    let once = once.replace("define:\n  tri: { mesh: { file: parts/one.obj } }\n", "");
    let stdout = checked(dir.path(), "once.yaml", &once);
    assert!(
        stdout.contains("  meshes:  square.obj 2 triangles; 2 triangles in all\n"),
        "{stdout}"
    );
}

#[test]
fn check_gives_the_textures_pixels_and_memory() {
    use image::ImageEncoder;
    let dir = tempfile::tempdir().unwrap();
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&[128; 24], 4, 2, image::ExtendedColorType::Rgb8)
        .unwrap();
    std::fs::write(dir.path().join("wood.png"), png).unwrap();
    let scene = "camera: { position: [0, 0, -8], look_at: [0, 0, 0] }\n\
        lights: [{ point: { position: [0, 5, -5] } }]\n\
        objects:\n  - sphere: {}\n    material: { color: { image: { file: wood.png, mapping: spherical } } }\n  - box: {}\n    material: { diffuse: { image: { file: wood.png, mapping: planar } } }\n";
    let stdout = checked(dir.path(), "s.yaml", scene);
    // One picture, used twice, decoded once: its texels (24 bytes, and 9
    // in its two smaller mip levels) and what holds them.
    let line = stdout
        .lines()
        .find(|l| l.starts_with("  images:  "))
        .unwrap_or_else(|| panic!("no images line in {stdout}"));
    let bytes: u64 = line
        .split_once(" MB (")
        .and_then(|(_, rest)| rest.split_once(" bytes)"))
        .and_then(|(n, _)| n.parse().ok())
        .unwrap_or_else(|| panic!("no bytes in {line}"));
    assert!(
        line.starts_with("  images:  1 texture, 8 pixels, 0.00 MB ("),
        "{line}"
    );
    assert!((33..33 + 4096).contains(&bytes), "{line}");
    let scene =
        strahl::Scene::new(strahl::format::load(&dir.path().join("s.yaml")).unwrap()).unwrap();
    assert_eq!(scene.summary().pictures.bytes, bytes, "{line}");
    assert_eq!(scene.summary().pictures.textures, 1);
}
