//! The `strahl` program end to end: arguments, outputs, exit codes, errors.

use crate::common::strahl_at_root as strahl;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Asserts that the program's error output contains `needle`.
fn assert_says(result: &Output, needle: &str) {
    let stderr = text(&result.stderr);
    assert!(stderr.contains(needle), "expected {needle:?} in: {stderr}");
}

fn temp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

/// Writes `contents` to `name` in `dir` and returns the path.
fn write_file(dir: &tempfile::TempDir, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

const SEED: &str = "scenes/seed.yaml";
const SMALL: [&str; 4] = ["--width", "32", "--height", "24"];

fn render_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["render", SEED, "-o", out];
    args.extend(SMALL);
    args.extend(extra);
    args
}

#[test]
fn renders_a_png_and_reports_what_it_did() {
    let dir = temp();
    let out = dir.path().join("seed.png");
    let result = strahl(&render_args(path_str(&out), &["--samples", "2"]));
    assert!(result.status.success(), "{}", text(&result.stderr));
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (32, 24));
    let stderr = text(&result.stderr);
    assert!(stderr.contains("rendered 32x24 (2 spp)"), "{stderr}");
    assert!(stderr.contains("rays/s"), "{stderr}");
    // The rays by kind: the seed scene has a mirror and a glass sphere.
    assert!(
        stderr.contains("rays: 1536 camera (")
            && stderr.contains(" shadow (")
            && stderr.contains(" reflected (")
            && stderr.contains(" refracted ("),
        "{stderr}"
    );
    // Nothing else is left in the folder (the temporary file was renamed).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[cfg(unix)]
#[test]
fn pictures_get_ordinary_file_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let dir = temp();
    let out = dir.path().join("seed.png");
    assert!(
        strahl(&render_args(path_str(&out), &["-q"]))
            .status
            .success()
    );
    // The same mode as any file created here (the temporary file it was written
    // to is private, but the picture must not be).
    let ordinary = write_file(&dir, "ordinary", b"x");
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&out), mode(&ordinary));
}

#[test]
fn quiet_prints_nothing() {
    let dir = temp();
    let out = dir.path().join("seed.png");
    let result = strahl(&render_args(path_str(&out), &["--quiet"]));
    assert!(result.status.success());
    assert!(result.stderr.is_empty() && result.stdout.is_empty());
}

#[test]
fn the_command_line_replaces_an_image_over_the_limits() {
    // The file asks for more pixels and samples than the default limits
    // allow; the command line's own size and samples are what is rendered.
    let dir = temp();
    let scene = write_file(
        &dir,
        "big.yaml",
        "image: { width: 16384, height: 8192, samples: 5000 }\n\
         camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\n\
         objects: [ { sphere: {} } ]\n",
    );
    let out = dir.path().join("out.png");
    let (scene, out) = (path_str(&scene), path_str(&out));
    let small = ["--width", "8", "--height", "6", "--samples", "1", "-q"];
    let result = strahl(&[&["render", scene, "-o", out][..], &small].concat());
    assert!(result.status.success(), "{}", text(&result.stderr));
    // Replacing only the size leaves the file's samples over the limit.
    let result = strahl(&["render", scene, "-o", out, "--width", "8", "--height", "6"]);
    assert_eq!(result.status.code(), Some(1));
    assert_says(&result, "--max-samples");
    // An override over the limit is refused too.
    let result = strahl(
        &[
            &["render", scene, "-o", out, "--samples", "5000"][..],
            &small[..4],
        ]
        .concat(),
    );
    assert_eq!(result.status.code(), Some(1));
    assert_says(&result, "--max-samples");
}

#[test]
fn quiet_leaves_out_warnings_too() {
    // A mesh with degenerate triangles draws a warning, except with --quiet.
    let dir = temp();
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/degenerate.obj");
    let scene = write_file(
        &dir,
        "scene.yaml",
        format!(
            "camera: {{ position: [0, 0, -5], look_at: [0, 0, 0] }}\n\
             objects: [ {{ mesh: {{ file: {} }} }} ]\n",
            model.display()
        ),
    );
    let out = dir.path().join("out.png");
    let args = [
        "render",
        path_str(&scene),
        "-o",
        path_str(&out),
        "--width",
        "8",
        "--height",
        "8",
    ];
    let loud = strahl(&args);
    assert!(loud.status.success(), "{}", text(&loud.stderr));
    assert_says(&loud, "warning:");
    let quiet = strahl(&[&args[..], &["--quiet"]].concat());
    assert!(quiet.status.success());
    assert!(
        quiet.stderr.is_empty() && quiet.stdout.is_empty(),
        "{}",
        text(&quiet.stderr)
    );
}

#[test]
fn exr_carries_the_aovs_unclamped() {
    let dir = temp();
    let out = dir.path().join("seed.exr");
    let result = strahl(&render_args(
        path_str(&out),
        &["--aov", "normal,depth,albedo", "-q"],
    ));
    assert!(result.status.success(), "{}", text(&result.stderr));
    let image = exr::prelude::read_first_flat_layer_from_file(&out).unwrap();
    let names: Vec<String> = image
        .layer_data
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    for name in [
        "R", "G", "B", "N.X", "N.Y", "N.Z", "Z", "albedo.R", "albedo.G", "albedo.B",
    ] {
        assert!(
            names.iter().any(|n| n == name),
            "missing {name} in {names:?}"
        );
    }
    // The top row sees only the background: depth is infinite there.
    let z = image
        .layer_data
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == "Z")
        .unwrap();
    let first = z.sample_data.value_by_flat_index(0).to_f32();
    assert!(first.is_infinite(), "{first}");
}

#[test]
fn ppm_output_has_its_header() {
    let dir = temp();
    let out = dir.path().join("seed.ppm");
    assert!(
        strahl(&render_args(path_str(&out), &["-q"]))
            .status
            .success()
    );
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.starts_with(b"P6\n32 24\n255\n"));
    assert_eq!(bytes.len(), "P6\n32 24\n255\n".len() + 32 * 24 * 3);
}

#[test]
fn the_picture_is_the_same_for_one_and_two_threads() {
    let dir = temp();
    let a = dir.path().join("a.exr");
    let b = dir.path().join("b.exr");
    assert!(
        strahl(&render_args(path_str(&a), &["--threads", "1", "-q"]))
            .status
            .success()
    );
    assert!(
        strahl(&render_args(path_str(&b), &["--threads", "2", "-q"]))
            .status
            .success()
    );
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn a_failed_render_leaves_the_existing_picture_alone() {
    let dir = temp();
    let scene = write_file(
        &dir,
        "bad.yaml",
        "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\nobjects:\n  - sphere: { radius: 0 }\n",
    );
    let out = write_file(&dir, "keep.png", b"precious");
    let result = strahl(&["render", path_str(&scene), "-o", path_str(&out)]);
    assert_eq!(result.status.code(), Some(1));
    let stderr = text(&result.stderr);
    assert!(
        stderr.contains("bad.yaml:3:23: objects[0].sphere.radius: the radius must be positive"),
        "{stderr}"
    );
    assert!(stderr.contains("^"), "a caret under the column: {stderr}");
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}

#[test]
fn bad_outputs_are_refused_before_rendering() {
    let dir = temp();
    let out = dir.path().join("seed.jpg");
    // Options that cannot work are usage errors (2); an output that cannot
    // be written is its own failure (3), which a farm may retry.
    let result = strahl(&render_args(path_str(&out), &[]));
    assert_eq!(result.status.code(), Some(2));
    assert!(text(&result.stderr).contains("unknown image format"));
    let png = dir.path().join("seed.png");
    let result = strahl(&render_args(path_str(&png), &["--aov", "depth"]));
    assert_eq!(result.status.code(), Some(2));
    assert!(text(&result.stderr).contains("--aov needs an .exr output"));
    // Found before the render, not after it.
    let missing_dir = dir.path().join("no/such/dir/out.png");
    let result = strahl(&render_args(path_str(&missing_dir), &[]));
    assert_eq!(result.status.code(), Some(3));
    assert!(text(&result.stderr).contains("the output cannot be written there"));
    assert!(!text(&result.stderr).contains("rendered"));
    let result = strahl(&render_args(
        path_str(&dir.path().join("x.png")),
        &["--checkpoint", path_str(&missing_dir)],
    ));
    assert_eq!(result.status.code(), Some(3));
    assert!(text(&result.stderr).contains("the checkpoint cannot be written there"));
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing written"
    );
}

#[test]
fn bad_arguments_are_usage_errors() {
    let result = strahl(&["render", SEED, "--width", "0"]);
    assert_eq!(result.status.code(), Some(2));
    let result = strahl(&["render", SEED, "--aov", "normals"]);
    assert_eq!(result.status.code(), Some(2));
    assert!(text(&result.stderr).contains("did you mean `normal`"));
    let result = strahl(&["rendr", SEED]);
    assert_eq!(result.status.code(), Some(2));
    // Other renderers' options name strahl's.
    let result = strahl(&["render", SEED, "--spp", "16"]);
    assert_eq!(result.status.code(), Some(2));
    assert!(
        text(&result.stderr).contains("hint: strahl's option for `--spp` is `--samples`"),
        "{}",
        text(&result.stderr)
    );
    // No samples names the range, limit included.
    let result = strahl(&["render", SEED, "--samples", "0"]);
    assert_eq!(result.status.code(), Some(2));
    assert!(
        text(&result.stderr).contains("samples per pixel from 1 to 4096 (--max-samples raises"),
        "{}",
        text(&result.stderr)
    );
}

#[test]
fn help_is_everywhere() {
    for args in [
        vec!["--help"],
        vec!["render", "--help"],
        vec!["check", "--help"],
    ] {
        let result = strahl(&args);
        assert!(result.status.success());
        assert!(text(&result.stdout).contains("Usage"), "{args:?}");
    }
}

#[test]
fn check_summarises_without_rendering() {
    let result = strahl(&["check", "scenes/sphereflake.yaml"]);
    assert!(result.status.success(), "{}", text(&result.stderr));
    let out = text(&result.stdout);
    assert!(
        out.contains("7382 shapes (1 plane, 7381 sphere), 6 stored, 7381 instances"),
        "{out}"
    );
    assert!(
        out.contains("lights:  2, 2 point (point, point); up to 2 shadow rays per shading point"),
        "{out}"
    );
    assert!(out.contains("camera:  perspective"), "{out}");
    assert!(out.contains("bounds:"), "{out}");
}

#[test]
fn check_and_render_name_what_lights_and_lenses_cost() {
    let result = strahl(&["check", "scenes/lights.yaml"]);
    assert!(result.status.success(), "{}", text(&result.stderr));
    let out = text(&result.stdout);
    assert!(
        out.contains("area 4x4 jittered (16 shadow rays per point), fading from 5, spot"),
        "{out}"
    );
    assert!(
        out.contains("up to 17 shadow rays per shading point"),
        "{out}"
    );
    assert!(out.contains("lens 0.18 wide, focused at 6.6"), "{out}");
    assert!(
        out.contains("8 to 32 camera rays per pixel (adaptive, threshold 0.02)"),
        "{out}"
    );
    assert!(
        out.contains("fog:     [0.55, 0.58, 0.65], 1/e at 70"),
        "{out}"
    );
    // An adaptive render reports the samples it took on average.
    let dir = temp();
    let picture = dir.path().join("lights.png");
    let result = strahl(&[
        "render",
        "scenes/lights.yaml",
        "-o",
        path_str(&picture),
        "--width",
        "32",
        "--height",
        "20",
        "--samples",
        "8",
        "--adaptive",
        "0.05",
        "--adaptive-min",
        "2",
    ]);
    let stderr = text(&result.stderr);
    assert!(result.status.success(), "{stderr}");
    assert!(stderr.contains("(adaptive: "), "{stderr}");
    assert!(
        stderr.contains(" of 8 spp on average, at least 2, threshold 0.05)"),
        "{stderr}"
    );
    // A threshold out of range is a usage error.
    let bad = strahl(&["render", "scenes/lights.yaml", "--adaptive", "2"]);
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad.stderr));
}

#[test]
fn check_reports_errors_with_their_place() {
    let dir = temp();
    let scene = write_file(
        &dir,
        "typo.yaml",
        "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\nobject: []\n",
    );
    let result = strahl(&["check", path_str(&scene)]);
    assert_eq!(result.status.code(), Some(1));
    let stderr = text(&result.stderr);
    assert!(stderr.contains("typo.yaml:2:1"), "{stderr}");
    assert!(stderr.contains("did you mean `objects`?"), "{stderr}");
}

#[test]
fn default_output_is_named_after_the_scene() {
    let dir = temp();
    let scene: PathBuf = [env!("CARGO_MANIFEST_DIR"), SEED].iter().collect();
    let result = Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args([
            "render",
            path_str(&scene),
            "--width",
            "8",
            "--height",
            "6",
            "-q",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(result.status.success(), "{}", text(&result.stderr));
    assert!(dir.path().join("seed.png").exists());
}

#[test]
fn tiles_merge_into_the_one_go_picture() {
    let dir = temp();
    let p = |name: &str| path_str(&dir.path().join(name)).to_owned();
    let small = ["--width", "40", "--height", "30", "--samples", "2"];
    let render = |extra: &[&str]| {
        let mut args = vec!["render", "scenes/lights.yaml", "--quiet"];
        args.extend_from_slice(&small);
        args.extend_from_slice(extra);
        let out = strahl(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        out
    };
    render(&["-o", &p("full.exr"), "--aov", "depth"]);
    render(&["-o", &p("full.png")]);
    for i in 0..3 {
        let progress = render(&[
            "-o",
            &p(&format!("part{i}.exr")),
            "--aov",
            "depth",
            "--tile",
            &format!("{i}/3"),
            "--progress",
            "json",
        ]);
        let lines = text(&progress.stderr);
        let last = lines.lines().last().unwrap();
        assert_eq!(last, r#"{"frame":0,"done":10,"total":10}"#, "{lines}");
    }
    let parts = [p("part2.exr"), p("part0.exr"), p("part1.exr")];
    for out in ["merged.exr", "merged.png"] {
        let mut args = vec!["merge", "-q"];
        let target = p(out);
        args.push(&target);
        args.extend(parts.iter().map(String::as_str));
        let result = strahl(&args);
        assert!(result.status.success(), "{}", text(&result.stderr));
    }
    let read = |name: &str| std::fs::read(dir.path().join(name)).unwrap();
    assert_eq!(read("merged.exr"), read("full.exr"));
    assert_eq!(read("merged.png"), read("full.png"));

    // A gap, and parts of another render, are refused with status 1 and
    // nothing written.
    let gap = strahl(&["merge", &p("gap.png"), &parts[0], &parts[1]]);
    assert_eq!(gap.status.code(), Some(1));
    assert_says(&gap, "are in no part");
    render(&[
        "-o",
        &p("other.exr"),
        "--aov",
        "depth",
        "--tile",
        "1/3",
        "--max-depth",
        "1",
    ]);
    let mixed = strahl(&[
        "merge",
        &p("mixed.png"),
        &parts[0],
        &parts[1],
        &p("other.exr"),
    ]);
    assert_eq!(mixed.status.code(), Some(1));
    assert_says(&mixed, "other.exr");
    assert!(!dir.path().join("gap.png").exists() && !dir.path().join("mixed.png").exists());
    // A tile or crop that does not exist is a usage error.
    for bad in [["--tile", "3/3"], ["--crop", "0,0,41,5"]] {
        let mut args = vec!["render", "scenes/lights.yaml", "-o"];
        let out = p("bad.exr");
        args.push(&out);
        args.extend_from_slice(&small);
        args.extend_from_slice(&bad);
        let result = strahl(&args);
        assert_eq!(result.status.code(), Some(2), "{bad:?}");
    }
}
