//! Helpers shared by the integration tests.
#![allow(dead_code)]

use strahl::image::{AovSet, Frame};
use strahl::math::Ray;
use strahl::render::{RenderOptions, render};
use strahl::scene::Intersection;
use strahl::{Scene, format};

/// Loads a scene from YAML text, failing the test with the loader's message.
pub fn scene(yaml: &str) -> Scene {
    let graph = format::load_str(yaml, "test.yaml").unwrap_or_else(|e| panic!("{e}"));
    Scene::new(graph).unwrap_or_else(|e| panic!("{e}"))
}

/// The camera rays through the centres of a `width` × `height` picture's
/// pixels, row by row, with their pixel, for those that hit something.
pub fn pixel_hits(scene: &Scene, width: u32, height: u32) -> Vec<((u32, u32), Ray, Intersection)> {
    (0..height)
        .flat_map(|y| (0..width).map(move |x| (x, y)))
        .filter_map(|(x, y)| {
            let ray = scene
                .camera
                .ray(f64::from(x) + 0.5, f64::from(y) + 0.5, width, height)?;
            let hit = scene.intersect(&ray, f64::INFINITY)?;
            Some(((x, y), ray, hit))
        })
        .collect()
}

/// Renders YAML text with the given thread count and AOVs.
pub fn render_with(yaml: &str, threads: usize, aovs: AovSet) -> Frame {
    let options = RenderOptions {
        threads: Some(threads),
        aovs,
        ..RenderOptions::default()
    };
    render(&scene(yaml), &options).unwrap().0
}

/// Renders YAML text on one thread.
pub fn render_yaml(yaml: &str) -> Frame {
    render_with(yaml, 1, AovSet::default())
}

/// Asserts two colours agree to `tol` in every channel.
pub fn assert_rgb(actual: [f32; 3], expected: [f64; 3], tol: f64) {
    for i in 0..3 {
        assert!(
            (f64::from(actual[i]) - expected[i]).abs() <= tol,
            "channel {i}: got {actual:?}, expected {expected:?}"
        );
    }
}

/// Runs the strahl binary with `args` in the folder `dir`, waiting for it.
pub fn strahl_in(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// Runs the strahl binary with `args` in the repository's root.
pub fn strahl_at_root(args: &[&str]) -> std::process::Output {
    strahl_in(std::path::Path::new(env!("CARGO_MANIFEST_DIR")), args)
}
