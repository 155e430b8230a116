//! Helpers shared by the integration tests.
#![allow(dead_code)]

use strahl::image::{AovSet, Frame};
use strahl::render::{RenderOptions, render};
use strahl::{Scene, format};

/// Loads a scene from YAML text, failing the test with the loader's message.
pub fn scene(yaml: &str) -> Scene {
    let graph = format::load_str(yaml, "test.yaml").unwrap_or_else(|e| panic!("{e}"));
    Scene::new(graph).unwrap_or_else(|e| panic!("{e}"))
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
