//! Golden images: the example scenes rendered small and compared with the
//! pictures in tests/golden/ within a tolerance. On a mismatch the rendered
//! picture and an amplified difference are written to target/golden-diff/.
//! Regenerate on purpose with `STRAHL_BLESS=1 cargo test --release --test suite golden::`.

use std::path::{Path, PathBuf};
use strahl::Scene;
use strahl::image::Frame;
use strahl::render::{RenderOptions, render};

/// Channel differences up to this many 8-bit steps are noise (libm differences
/// between platforms).
const CHANNEL_TOLERANCE: u8 = 3;
/// At most this share of pixels may differ by more than the tolerance.
const PIXEL_SHARE: f64 = 0.005;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn render_small(scene_file: &str, width: u32, height: u32) -> Frame {
    let mut graph =
        strahl::format::load(&root().join(scene_file)).unwrap_or_else(|e| panic!("{e}"));
    graph.settings.width = width;
    graph.settings.height = height;
    let scene = Scene::new(graph).unwrap();
    let options = RenderOptions {
        threads: Some(2),
        ..RenderOptions::default()
    };
    render(&scene, &options).unwrap().0
}

fn to_image(frame: &Frame) -> image::RgbImage {
    image::RgbImage::from_raw(frame.width, frame.height, frame.to_srgb8()).unwrap()
}

fn compare(name: &str, scene_file: &str, width: u32, height: u32) {
    let frame = render_small(scene_file, width, height);
    let actual = to_image(&frame);
    let golden_path = root().join("tests/golden").join(format!("{name}.png"));
    if std::env::var_os("STRAHL_BLESS").is_some() {
        actual.save(&golden_path).unwrap();
        return;
    }
    let golden = image::open(&golden_path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with STRAHL_BLESS=1)", golden_path.display()))
        .to_rgb8();
    assert_eq!(golden.dimensions(), actual.dimensions(), "{name}: size");
    let mut diff = image::RgbImage::new(width, height);
    let mut bad = 0usize;
    for (x, y, g) in golden.enumerate_pixels() {
        let a = actual.get_pixel(x, y);
        let d: Vec<u8> = (0..3).map(|i| g[i].abs_diff(a[i])).collect();
        if d.iter().any(|v| *v > CHANNEL_TOLERANCE) {
            bad += 1;
        }
        diff.put_pixel(x, y, image::Rgb([0, 1, 2].map(|i| d[i].saturating_mul(8))));
    }
    let share = bad as f64 / f64::from(width * height);
    if share > PIXEL_SHARE {
        let out = root().join("target/golden-diff");
        std::fs::create_dir_all(&out).unwrap();
        actual.save(out.join(format!("{name}-actual.png"))).unwrap();
        diff.save(out.join(format!("{name}-diff.png"))).unwrap();
        panic!(
            "{name}: {bad} pixels ({:.2}%) differ by more than {CHANNEL_TOLERANCE}; see {}",
            100.0 * share,
            Path::new("target/golden-diff").display()
        );
    }
}

#[test]
fn light_and_lens() {
    // Area and spot lights, absorbing glass, fog, a lens, adaptive samples.
    compare("lights", "scenes/lights.yaml", 64, 40);
}

#[test]
fn seed_scene() {
    compare("seed", "scenes/seed.yaml", 64, 48);
}

#[test]
fn nested_groups() {
    compare("nested", "scenes/nested.yaml", 64, 48);
}

#[test]
fn instancing() {
    compare("instancing", "scenes/instancing.yaml", 64, 48);
}

#[test]
fn platonic_solids_orthographic() {
    compare("platonic", "scenes/platonic.yaml", 64, 32);
}

#[test]
fn sphereflake() {
    compare("sphereflake", "scenes/sphereflake.yaml", 64, 48);
}

#[test]
fn obj_meshes() {
    compare("obj", "tests/data/obj.yaml", 64, 48);
}

#[test]
fn ply_meshes() {
    compare("ply", "tests/data/ply.yaml", 64, 48);
}

#[test]
fn stl_meshes() {
    compare("stl", "tests/data/stl.yaml", 64, 48);
}

#[test]
fn gltf_import() {
    compare("gltf", "tests/data/gltf.yaml", 64, 48);
}

#[test]
fn nff_scene() {
    compare("nff", "tests/data/sample.nff", 48, 48);
}

#[test]
fn csg_showcase() {
    compare("csg", "scenes/csg.yaml", 128, 64);
}

#[test]
fn swiss_cheese() {
    compare("cheese", "tests/data/cheese.yaml", 80, 60);
}

#[test]
fn heightfield_terrain() {
    compare("heightfield", "tests/data/heightfield.yaml", 80, 50);
}

#[test]
fn patterns_and_textures() {
    compare("textures", "scenes/textures.yaml", 128, 72);
}

#[test]
fn textured_models() {
    compare("textured", "tests/data/textured.yaml", 128, 64);
}

#[test]
fn the_comparison_catches_a_changed_picture() {
    // The golden test must be able to fail: a picture with one material changed
    // differs from the seed golden by far more than the tolerance.
    let text = std::fs::read_to_string(root().join("scenes/seed.yaml")).unwrap();
    let changed = text.replace(
        "red:    { color: [0.8, 0.15, 0.1]",
        "red:    { color: [0.1, 0.15, 0.8]",
    );
    assert_ne!(text, changed);
    let mut graph = strahl::format::load_str(&changed, "changed.yaml").unwrap();
    graph.settings.width = 64;
    graph.settings.height = 48;
    let frame = render(&Scene::new(graph).unwrap(), &RenderOptions::default())
        .unwrap()
        .0;
    let golden = image::open(root().join("tests/golden/seed.png"))
        .unwrap()
        .to_rgb8();
    let actual = to_image(&frame);
    let bad = golden
        .pixels()
        .zip(actual.pixels())
        .filter(|(g, a)| (0..3).any(|i| g[i].abs_diff(a[i]) > CHANNEL_TOLERANCE))
        .count();
    assert!(bad as f64 / (64.0 * 48.0) > PIXEL_SHARE);
}
