//! Any bytes given as an NFF file must load or be refused with an error.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(nff) = strahl::models::load_nff(std::path::Path::new("fuzz.nff"), text) {
        let _ = strahl::Scene::new(strahl::format::nff_graph(nff));
    }
});
