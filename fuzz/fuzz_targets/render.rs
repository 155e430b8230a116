//! Whatever loads must also render: a tiny picture of every scene the loader
//! accepts, without a panic, a NaN-induced hang or a stack overflow.
#![no_main]

use libfuzzer_sys::fuzz_target;
use strahl::render::{RenderOptions, render};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Between keys, so that keyed values are interpolated, not just read.
    let options = strahl::format::LoadOptions::default();
    let Ok(mut graph) = strahl::format::SceneSource::from_text(text.to_owned(), "fuzz.yaml", &options)
        .and_then(|mut source| source.at(0.37))
    else {
        return;
    };
    // Keep every run short: a few pixels, few samples, shallow recursion.
    graph.settings.cap_work(6, 2, 4);
    // Few shapes too: copies that all overlap make every ray meet every one.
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
        let _ = render(&scene, &options);
    }
});
