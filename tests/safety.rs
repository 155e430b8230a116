//! The second hostile round, on the command line: option paths that would
//! destroy files, option values out of range, work that grows exponentially,
//! frames too large for memory, overflow through nesting, messages that are
//! unsafe to print, and outputs that must keep what they were.

use crate::common::strahl_in;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::mpsc;
use std::time::Duration;
#[cfg(unix)]
use {
    std::io::{BufRead, BufReader},
    std::process::Child,
    std::time::Instant,
};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_refused(o: &Output, needle: &str) {
    assert_refused_with(o, needle, 1);
}

/// Refused as a command line that cannot work (status 2): paths that name
/// one file twice.
fn assert_clash(o: &Output, needle: &str) {
    assert_refused_with(o, needle, 2);
}

fn assert_refused_with(o: &Output, needle: &str, status: i32) {
    let text = stderr(o);
    assert_eq!(o.status.code(), Some(status), "{text}");
    assert!(text.contains(needle), "expected {needle:?} in: {text}");
    assert!(!text.contains("panicked"), "{text}");
}

const SCENE: &str = "image: { width: 8, height: 6 }
camera: { position: [0, 1, -4], look_at: [0, 0, 0] }
lights: [{ point: { position: [2, 4, -3] } }]
objects:
  - sphere: { radius: 1 }
  - mesh: { file: m.obj }
";

/// A folder with a small scene that uses a model file.
fn folder() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.yaml"), SCENE).unwrap();
    std::fs::write(
        dir.path().join("m.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let path = dir.path().to_path_buf();
    (dir, path)
}

fn unchanged(dir: &Path) {
    assert_eq!(std::fs::read_to_string(dir.join("s.yaml")).unwrap(), SCENE);
    assert!(
        std::fs::read_to_string(dir.join("m.obj"))
            .unwrap()
            .starts_with("v 0 0 0")
    );
}

/// The names of the temporary files of writes in progress in `dir`.
fn temporary_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".partial"))
        .collect()
}

fn no_temporary_files(dir: &Path) {
    let left = temporary_files(dir);
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn outputs_that_are_inputs_or_each_other_are_refused_naming_both() {
    let (_keep, dir) = folder();
    let cases: &[(&[&str], &str)] = &[
        (
            &["-o", "x.png", "--checkpoint", "x.png"],
            "the output x.png and --checkpoint x.png",
        ),
        (
            &["-o", "x.png", "--checkpoint", "sub/../x.png"],
            "--checkpoint sub/../x.png",
        ),
        (
            &["-o", "x.png", "--checkpoint", "s.yaml"],
            "the scene s.yaml and --checkpoint s.yaml",
        ),
        (
            &["-o", "x.png", "--checkpoint", "./sub/../m.obj"],
            "the model file",
        ),
        (
            &["-o", "x.png", "--resume", "s.yaml"],
            "the scene s.yaml and --resume s.yaml",
        ),
        (
            &["-o", "x.png", "--resume", "x.png"],
            "the output x.png and --resume x.png",
        ),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["render", "s.yaml", "--quiet"];
        args.extend_from_slice(extra);
        let out = strahl_in(&dir, &args);
        assert_clash(&out, needle);
        assert!(stderr(&out).contains("name the same file"));
        unchanged(&dir);
        assert!(!dir.join("x.png").exists(), "{args:?} rendered");
    }
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("s.yaml", dir.join("link.ckpt")).unwrap();
        let out = strahl_in(
            &dir,
            &[
                "render",
                "s.yaml",
                "-o",
                "y.png",
                "--checkpoint",
                "link.ckpt",
            ],
        );
        assert_clash(&out, "the scene s.yaml and --checkpoint link.ckpt");
        unchanged(&dir);
        std::os::unix::fs::symlink("s.yaml", dir.join("link.png")).unwrap();
        let out = strahl_in(&dir, &["render", "s.yaml", "-o", "link.png"]);
        assert_clash(&out, "the output link.png and the scene s.yaml");
        unchanged(&dir);
    }
    // Going on saving to the checkpoint resumed from is the one pairing meant.
    let ok = strahl_in(
        &dir,
        &[
            "render",
            "s.yaml",
            "-o",
            "z.png",
            "--checkpoint",
            "c",
            "--resume",
            "./c",
        ],
    );
    assert!(!stderr(&ok).contains("same file"), "{}", stderr(&ok));
}

#[test]
fn numeric_options_out_of_range_are_usage_errors() {
    let (_keep, dir) = folder();
    for (flag, value) in [
        ("--checkpoint-interval", "1e20"),
        ("--checkpoint-interval", "-1"),
        ("--checkpoint-interval", "NaN"),
        ("--checkpoint-interval", "inf"),
        ("--max-rays-per-sample", "0"),
        ("--max-pixels", "-5"),
        ("--max-memory", "18446744073709551616"),
        ("--width", "0"),
        ("--threads", "100000"),
    ] {
        let option = format!("{flag}={value}");
        let out = strahl_in(&dir, &["render", "s.yaml", "-o", "x.png", &option]);
        let text = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{flag} {value}: {text}");
        assert!(text.contains(flag), "{flag} {value}: {text}");
        assert!(!text.contains("panicked"), "{text}");
    }
}

/// Runs `args` in `dir` and fails the test if it takes longer than `limit`.
fn within(dir: &Path, args: &[&str], limit: Duration) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(args)
        .current_dir(dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The child's stderr closes when it exits; read meanwhile, it never fills.
    let mut pipe = child.stderr.take().unwrap();
    let (sender, ended) = mpsc::channel();
    std::thread::spawn(move || {
        let mut stderr = Vec::new();
        let _ = pipe.read_to_end(&mut stderr);
        let _ = sender.send(stderr);
    });
    let Ok(stderr) = ended.recv_timeout(limit) else {
        child.kill().unwrap();
        panic!("{args:?} ran for more than {limit:?}");
    };
    Output {
        status: child.wait().unwrap(),
        stdout: Vec::new(),
        stderr,
    }
}

#[test]
fn a_ray_tree_that_doubles_per_bounce_is_cut() {
    let dir = tempfile::tempdir().unwrap();
    // A glass sphere that reflects and transmits everything, in a box of
    // mirrors: without a bound the tree would hold 2^40 rays per pixel.
    let scene = "image: { width: 1, height: 1, max_depth: 40 }
camera: { position: [0, 0, -0.5], look_at: [0, 0, 0] }
lights: [{ point: { position: [0.5, 0.5, -0.5] } }]
materials:
  mirror: { reflective: 1 }
  glass: { reflective: 1, transparency: 1, ior: 1.5 }
objects:
  - box: { min: [-1, -1, -1], max: [1, 1, 1] }
    material: mirror
  - sphere: { radius: 0.3 }
    material: glass
";
    std::fs::write(dir.path().join("bomb.yaml"), scene).unwrap();
    let out = within(
        dir.path(),
        &["render", "bomb.yaml", "-o", "b.png"],
        Duration::from_secs(60),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("reached the limit of 65536 reflected and refracted rays"));
    // With weights that fade, the bailout alone keeps the tree small.
    let fading = scene.replace(
        "reflective: 1, transparency: 1",
        "reflective: 0.5, transparency: 0.5",
    );
    std::fs::write(dir.path().join("fading.yaml"), fading).unwrap();
    let out = within(
        dir.path(),
        &["render", "fading.yaml", "-o", "f.png"],
        Duration::from_secs(60),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
}

#[test]
fn copies_piled_in_one_place_are_refused_and_the_limit_can_be_raised() {
    let dir = tempfile::tempdir().unwrap();
    let mut scene = String::from(
        "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\ndefine:\n  d0: { sphere: { radius: 1 } }\n",
    );
    for level in 1..=26 {
        let below = level - 1;
        scene.push_str(&format!(
            "  d{level}: {{ group: [{{ instance: d{below} }}, {{ instance: d{below}, transform: [{{ translate: [0, 0.001, 0] }}] }}] }}\n"
        ));
    }
    scene.push_str("objects:\n  - instance: d26\n");
    std::fs::write(dir.path().join("pile.yaml"), &scene).unwrap();
    let out = within(dir.path(), &["check", "pile.yaml"], Duration::from_secs(30));
    assert_refused(&out, "more than 16777216 shapes overlap in one place");
    assert!(stderr(&out).contains("--max-overlap"));
    // Raised (the scene is legal, only slow), it loads.
    let out = within(
        dir.path(),
        &["check", "pile.yaml", "--max-overlap", "100000000"],
        Duration::from_secs(30),
    );
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn a_frame_that_will_not_fit_is_refused_before_rendering() {
    let (_keep, dir) = folder();
    let out = strahl_in(
        &dir,
        &[
            "render",
            "s.yaml",
            "-o",
            "x.exr",
            "--width",
            "8192",
            "--height",
            "8192",
            "--aov",
            "normal,depth,albedo",
        ],
    );
    assert_refused(&out, "needs about 7680 MiB of memory");
    assert!(stderr(&out).contains("--max-memory"));
    assert!(!dir.join("x.exr").exists());
}

#[test]
fn overflow_through_nesting_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let mut nested = String::from("{ sphere: { radius: 1 } }");
    for _ in 0..40 {
        nested = format!("{{ group: [{nested}], transform: [{{ scale: 1e10 }}] }}");
    }
    let scene =
        format!("camera: {{ position: [0, 0, -5], look_at: [0, 0, 0] }}\nobjects:\n  - {nested}\n");
    std::fs::write(dir.path().join("scale.yaml"), scene).unwrap();
    let out = strahl_in(dir.path(), &["check", "scale.yaml"]);
    assert_refused(
        &out,
        "objects[0]: the transforms composed down its nested groups",
    );
    assert!(!String::from_utf8_lossy(&out.stdout).contains("NaN"));

    let mut chained = String::from("{ sphere: { radius: 1 } }");
    for _ in 0..9 {
        chained = format!("{{ group: [{chained}], transform: [{{ translate: [1e308, 0, 0] }}] }}");
    }
    let scene = format!(
        "camera: {{ position: [0, 0, -5], look_at: [0, 0, 0] }}\nobjects:\n  - {chained}\n"
    );
    std::fs::write(dir.path().join("move.yaml"), scene).unwrap();
    assert_refused(&strahl_in(dir.path(), &["check", "move.yaml"]), "overflow");

    for (object, needle) in [
        (
            "camera: { position: [0, 0, -1e308], look_at: [0, 0, 1e308] }\nobjects: []",
            "too far apart",
        ),
        (
            "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\nobjects:\n  - cylinder: { base: [0, -1e308, 0], apex: [0, 1e308, 0] }",
            "the base and the apex are too far apart",
        ),
        (
            "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\nobjects:\n  - box: { min: [0, 0, 0], max: [1, 1, 1] }\n    transform: [{ matrix: [1e300, 0, 0, 0, 0, 1e300, 0, 0, 0, 0, 1e300, 0, 0, 0, 0, 1] }]",
            "overflow",
        ),
    ] {
        std::fs::write(dir.path().join("far.yaml"), object).unwrap();
        assert_refused(&strahl_in(dir.path(), &["check", "far.yaml"]), needle);
    }
    // A plane of huge coefficients is a plane all the same.
    let plane = "camera: { position: [0, 1, -5], look_at: [0, 0, 0] }\nobjects:\n  - plane: { normal: [0, 1e300, 0] }\n  - plane: { equation: [0, 1e300, 1e300, 0] }";
    std::fs::write(dir.path().join("plane.yaml"), plane).unwrap();
    let out = strahl_in(dir.path(), &["check", "plane.yaml"]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn messages_are_cut_and_escaped() {
    let dir = tempfile::tempdir().unwrap();
    let key = "k".repeat(10_000_000);
    let scene = format!(
        "camera: {{ position: [0, 0, -5], look_at: [0, 0, 0] }}\nobjects:\n  - sphere: {{ {key}: 1 }}\n"
    );
    std::fs::write(dir.path().join("long.yaml"), scene).unwrap();
    let out = strahl_in(dir.path(), &["check", "long.yaml"]);
    assert_refused(&out, "unknown key `kkkk");
    assert!(
        stderr(&out).len() < 4000,
        "{} bytes of error",
        stderr(&out).len()
    );

    let hostile = "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\nobjects:\n  - sphere: { \u{1b}[31m\u{202e}ab\u{0}: 1 }\n";
    std::fs::write(dir.path().join("esc.yaml"), hostile).unwrap();
    let out = strahl_in(dir.path(), &["check", "esc.yaml"]);
    let text = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{text}");
    for raw in ['\u{1b}', '\u{202e}', '\u{0}'] {
        assert!(!text.contains(raw), "{raw:?} printed raw: {text:?}");
    }
    assert!(text.contains("\\e[31m\\u{202e}ab"), "{text}");
}

#[cfg(unix)]
#[test]
fn outputs_are_written_through_links_and_keep_their_mode() {
    use std::os::unix::fs::PermissionsExt;
    let (_keep, dir) = folder();
    std::fs::create_dir(dir.join("pictures")).unwrap();
    let real = dir.join("pictures/real.png");
    std::fs::write(&real, b"old").unwrap();
    std::fs::set_permissions(&real, std::fs::Permissions::from_mode(0o600)).unwrap();
    std::os::unix::fs::symlink("pictures/real.png", dir.join("latest.png")).unwrap();
    let out = strahl_in(&dir, &["render", "s.yaml", "-o", "latest.png", "--quiet"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        std::fs::symlink_metadata(dir.join("latest.png"))
            .unwrap()
            .is_symlink()
    );
    assert!(std::fs::read(&real).unwrap().starts_with(b"\x89PNG"));
    let mode = std::fs::metadata(&real).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o600);
    no_temporary_files(&dir);
    no_temporary_files(&dir.join("pictures"));
}

/// A running `strahl` whose stderr lines arrive as it prints them.
#[cfg(unix)]
struct Watched {
    child: Child,
    lines: mpsc::Receiver<String>,
    said: Vec<String>,
    start: Instant,
}

#[cfg(unix)]
impl Watched {
    /// The longest any wait on the child may take before the test fails.
    const PATIENCE: Duration = Duration::from_secs(60);

    fn spawn(dir: &Path, args: &[&str]) -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_strahl"))
            .args(args)
            .current_dir(dir)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let pipe = BufReader::new(child.stderr.take().unwrap());
        let (sender, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in pipe.lines().map_while(Result::ok) {
                if sender.send(line).is_err() {
                    break;
                }
            }
        });
        Watched {
            child,
            lines,
            said: Vec::new(),
            start: Instant::now(),
        }
    }

    fn time_left(&self) -> Duration {
        let left = Self::PATIENCE.saturating_sub(self.start.elapsed());
        assert!(
            !left.is_zero(),
            "still waiting after {:?}: {:?}",
            Self::PATIENCE,
            self.said
        );
        left
    }

    /// Polls until `found` holds, and says whether it did with the child still running.
    fn wait_until(&mut self, found: impl Fn() -> bool) -> bool {
        loop {
            if found() {
                return true;
            }
            // Ended (and reaped: its id may be reused): not to be signalled.
            if self.child.try_wait().unwrap().is_some() {
                return false;
            }
            self.time_left();
            // Often enough to see a temporary file that lives a few milliseconds.
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    /// Waits for a line of stderr containing `needle`; false if the child
    /// closed stderr (ended) without printing one.
    fn wait_for_line(&mut self, needle: &str) -> bool {
        loop {
            match self.lines.recv_timeout(self.time_left()) {
                Ok(line) => {
                    let found = line.contains(needle);
                    self.said.push(line);
                    if found {
                        return true;
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => return false,
                Err(mpsc::RecvTimeoutError::Timeout) => {}
            }
        }
    }

    fn signal(&self, signal: &str) {
        let sent = Command::new("kill")
            .args([signal, &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success(), "kill {signal} failed");
    }

    /// Waits for the child to end, and returns its exit status code and
    /// everything it printed on stderr.
    fn finish(mut self) -> (Option<i32>, String) {
        let status = self.child.wait().unwrap();
        let rest: Vec<String> = self.lines.iter().collect();
        self.said.extend(rest);
        (status.code(), self.said.join("\n"))
    }
}

#[cfg(unix)]
impl Drop for Watched {
    fn drop(&mut self) {
        // A test that fails midway leaves no render running (a no-op once reaped).
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// When in a render the first signal of a test below is sent.
#[cfg(unix)]
#[derive(Clone, Copy, Debug)]
enum Moment {
    /// Once the first checkpoint is saved: the rows are being rendered.
    Rendering,
    /// While a checkpoint is being written.
    SavingCheckpoint,
    /// While the picture is being written, the render done.
    WritingPicture,
}

#[cfg(unix)]
#[test]
fn signals_at_any_moment_leave_no_temporary_file() {
    let (_keep, dir) = folder();
    let (checkpoint, picture) = (dir.join("sub/big.ckpt"), dir.join("big.exr"));
    // The checkpoint is kept in sub/: a temporary file in the folder itself
    // is then the picture's, one in sub/ the checkpoint's.
    let render = [
        "render",
        "s.yaml",
        "-o",
        "big.exr",
        "--width",
        "1500",
        "--height",
        "1500",
        "--quiet",
        "--checkpoint",
        "sub/big.ckpt",
        "--checkpoint-interval",
        "0",
    ];
    // SIGTERM asks the render to stop; SIGINT, once the program has said it
    // is stopping, ends it at once, either during its last checkpoint
    // (`true`) or as soon as it can be sent (`false`).
    let cases = [
        (Moment::Rendering, false),
        (Moment::Rendering, true),
        (Moment::SavingCheckpoint, false),
        (Moment::WritingPicture, false),
    ];
    for (moment, during_last_checkpoint) in cases {
        // A moment only reached by polling may pass unseen; tried again then.
        let mut landed = false;
        for _ in 0..5 {
            let _ = std::fs::remove_file(&checkpoint);
            let _ = std::fs::remove_file(&picture);
            let mut child = Watched::spawn(&dir, &render);
            let reached = match moment {
                Moment::Rendering => child.wait_until(|| checkpoint.exists()),
                Moment::SavingCheckpoint => {
                    child.wait_until(|| !temporary_files(&dir.join("sub")).is_empty())
                }
                Moment::WritingPicture => child.wait_until(|| !temporary_files(&dir).is_empty()),
            };
            if reached {
                child.signal("-TERM");
            }
            // The program says so once its handler has the first signal.
            let stopping = reached && child.wait_for_line("stopping after the rows in progress");
            if stopping
                && (!during_last_checkpoint
                    || child.wait_until(|| !temporary_files(&dir.join("sub")).is_empty()))
            {
                child.signal("-INT");
                landed = true;
            }
            let picture_done = matches!(moment, Moment::WritingPicture);
            let (code, stderr) = child.finish();
            // Mid-render, the first signal is always in time to be handled.
            assert!(
                stopping || !reached || picture_done,
                "{moment:?}: signalled, never said it was stopping: {stderr}"
            );
            // Stopped, or finished: unsignalled, or signalled as the picture was done.
            let expected: &[i32] = match (reached, picture_done) {
                (false, _) => &[0],
                (true, false) => &[130],
                (true, true) => &[0, 130],
            };
            assert!(
                code.is_some_and(|c| expected.contains(&c)),
                "{moment:?}: status {code:?} (ended by a signal if None): {stderr}"
            );
            no_temporary_files(&dir);
            no_temporary_files(&dir.join("sub"));
            unchanged(&dir);
            if landed {
                break;
            }
        }
        assert!(
            landed,
            "{moment:?} (second signal in the last checkpoint: {during_last_checkpoint}): \
             not signalled at that moment in five renders"
        );
    }
}
