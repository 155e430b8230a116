//! Any bytes given as a scene file must load or be refused with an error:
//! never a panic, a hang or unbounded memory.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(graph) = strahl::format::load_str(text, "fuzz.yaml") {
        let _ = strahl::Scene::new(graph);
    }
});
