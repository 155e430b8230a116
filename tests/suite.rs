//! The integration tests, one module per file of this folder, built as one
//! binary (`autotests = false` in Cargo.toml): one build and one link instead
//! of one per file. A new file needs its `mod` line here; the test at the end
//! fails when one is missing. Run one file's tests with
//! `cargo test --release --test suite cli::`.

mod common;

mod animation;
mod architecture;
mod check_summary;
mod cli;
mod csg;
mod fuzz_seeds;
mod gltf_animation;
mod golden;
mod hostile;
mod interrupt;
mod lights;
mod load_errors;
mod model_formats;
mod model_looks;
mod model_safety;
mod model_view;
mod models;
mod parts;
mod properties;
mod robustness;
mod safety;
mod shading;
mod shapes;
mod slow_paths;
mod textures;
mod vertex_colours;
mod warnings;
mod yaml_hints;

/// Every `.rs` file beside this one is a module of the suite, so none is
/// silently left out of the build.
#[test]
fn every_test_file_is_in_the_suite() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let suite = std::fs::read_to_string(dir.join("suite.rs")).expect("suite.rs is readable");
    let listed: Vec<&str> = suite
        .lines()
        .filter_map(|l| l.strip_prefix("mod ")?.strip_suffix(';'))
        .collect();
    for entry in std::fs::read_dir(&dir).expect("tests is readable") {
        let name = entry
            .expect("entry")
            .file_name()
            .to_string_lossy()
            .into_owned();
        if let Some(module) = name.strip_suffix(".rs")
            && module != "suite"
        {
            assert!(
                listed.contains(&module),
                "tests/{name} is not in tests/suite.rs: add `mod {module};`"
            );
        }
    }
}
