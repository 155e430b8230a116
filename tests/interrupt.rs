//! Interrupted renders: Ctrl-C stops cleanly (with or without the partial
//! picture), checkpoints survive even `kill -9`, and a resumed render is
//! bit-identical to one that was never interrupted.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};
use strahl::checkpoint::Checkpoint;

fn strahl() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_strahl"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// A render slow enough (several seconds) to be interrupted on purpose.
fn slow_args(out: &Path) -> Vec<String> {
    slow_args_with(out, 128)
}

/// The slow render with `samples` per pixel: 2048 make each row take a tenth
/// of a second or more, so that a second signal finds rows in progress.
fn slow_args_with(out: &Path, samples: u32) -> Vec<String> {
    let samples = samples.to_string();
    [
        "render",
        "scenes/sphereflake.yaml",
        "--width",
        "160",
        "--height",
        "120",
        "--samples",
        samples.as_str(),
        "--threads",
        "2",
        "-o",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.display().to_string()])
    .collect()
}

/// Starts the slow render writing `out`, saving a checkpoint every 50 ms.
fn spawn_checkpointed(out: &Path, checkpoint: &Path, stderr: Stdio, partial: bool) -> Child {
    spawn_checkpointed_with(slow_args(out), checkpoint, stderr, partial)
}

/// `spawn_checkpointed` for the render of `args`.
fn spawn_checkpointed_with(
    args: Vec<String>,
    checkpoint: &Path,
    stderr: Stdio,
    partial: bool,
) -> Child {
    let mut command = strahl();
    command
        .args(args)
        .args([
            "--checkpoint",
            checkpoint.to_str().unwrap(),
            "--checkpoint-interval",
            "0.05",
        ])
        .stderr(stderr);
    if partial {
        command.arg("--partial");
    }
    command.spawn().unwrap()
}

fn wait_for(path: &Path, child: &mut Child) {
    let start = Instant::now();
    while !path.exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the render ended before its first checkpoint"
        );
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no checkpoint appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// How many rows the checkpoint at `path` holds.
fn rows_in(path: &Path) -> usize {
    Checkpoint::load(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .rows
        .len()
}

/// Waits until a later save has replaced the checkpoint at `path` (which
/// exists), and returns how many rows that save holds.
fn wait_for_a_later_save(path: &Path, child: &mut Child) -> usize {
    let first = rows_in(path);
    let start = Instant::now();
    loop {
        // Each save follows a finished row, so a later one holds more rows.
        let now = rows_in(path);
        if now > first {
            return now;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the render ended before its second checkpoint"
        );
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no second checkpoint appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn finish(child: Child) -> Output {
    child.wait_with_output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

struct Paths {
    _dir: tempfile::TempDir,
    full: PathBuf,
    resumed: PathBuf,
    checkpoint: PathBuf,
}

fn paths() -> Paths {
    let dir = tempfile::tempdir().unwrap();
    Paths {
        full: dir.path().join("full.ppm"),
        resumed: dir.path().join("resumed.ppm"),
        checkpoint: dir.path().join("render.ckpt"),
        _dir: dir,
    }
}

fn render_uninterrupted(out: &Path) {
    let result = strahl().args(slow_args(out)).arg("-q").output().unwrap();
    assert!(result.status.success(), "{}", text(&result.stderr));
}

/// Resumes the slow render from `p.checkpoint` and checks that it finishes
/// bit-identical to `p.full`; returns how many rows it resumed.
fn resume(p: &Paths) -> usize {
    let result = strahl()
        .args(slow_args(&p.resumed))
        .args(["--resume", p.checkpoint.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = text(&result.stderr);
    assert!(result.status.success(), "{stderr}");
    // The closing line ends "..., N rows resumed -> OUT".
    let resumed = stderr
        .split_once(" rows resumed")
        .and_then(|(before, _)| before.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no count of rows resumed in: {stderr}"));
    assert_eq!(
        std::fs::read(&p.full).unwrap(),
        std::fs::read(&p.resumed).unwrap(),
        "not bit-identical"
    );
    assert!(
        !p.checkpoint.exists(),
        "a finished render removes its checkpoint"
    );
    resumed
}

#[test]
fn ctrl_c_stops_cleanly_and_the_render_resumes_exactly() {
    let p = paths();
    render_uninterrupted(&p.full);
    let mut child = spawn_checkpointed(&p.resumed, &p.checkpoint, Stdio::piped(), false);
    wait_for(&p.checkpoint, &mut child);
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success()
    );
    let result = finish(child);
    assert_eq!(result.status.code(), Some(130), "{}", text(&result.stderr));
    let stderr = text(&result.stderr);
    // The checkpoint saved on stopping holds every row the message counts.
    let saved = rows_in(&p.checkpoint);
    assert!(
        stderr.contains(&format!("interrupted after {saved} of 120 rows")),
        "{saved} rows saved: {stderr}"
    );
    assert!(stderr.contains("nothing written"), "{stderr}");
    assert!(!p.resumed.exists(), "no picture without --partial");
    assert_eq!(resume(&p), saved);
}

#[test]
fn kill_9_loses_at_most_the_rows_since_the_last_checkpoint() {
    let p = paths();
    render_uninterrupted(&p.full);
    let mut child = spawn_checkpointed(&p.resumed, &p.checkpoint, Stdio::null(), false);
    wait_for(&p.checkpoint, &mut child);
    // Killed once a save has replaced another: the render is well under way.
    let saved = wait_for_a_later_save(&p.checkpoint, &mut child);
    child.kill().unwrap(); // SIGKILL: no chance to clean up
    child.wait().unwrap();
    let kept = rows_in(&p.checkpoint);
    assert!(kept >= saved, "{kept} rows kept of the {saved} saved");
    assert_eq!(resume(&p), kept);
}

#[test]
fn partial_writes_what_was_rendered() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("partial.ppm");
    let checkpoint = dir.path().join("marker.ckpt");
    let mut child = spawn_checkpointed(&out, &checkpoint, Stdio::piped(), true);
    wait_for(&checkpoint, &mut child);
    assert!(
        Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    let result = finish(child);
    assert_eq!(result.status.code(), Some(130));
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.starts_with(b"P6\n160 120\n255\n"));
    // Some rows are rendered, the last ones are still black, and those
    // rendered are one piece from the top but for the two in progress (the
    // scene's background is not black, so a rendered row is not).
    let pixels = &bytes[b"P6\n160 120\n255\n".len()..];
    assert!(pixels.iter().any(|b| *b != 0));
    assert!(pixels[pixels.len() - 160 * 3..].iter().all(|b| *b == 0));
    let rendered: Vec<bool> = pixels
        .chunks(160 * 3)
        .map(|row| row.iter().any(|b| *b != 0))
        .collect();
    let last = rendered.iter().rposition(|r| *r).unwrap();
    let holes = rendered[..last].iter().filter(|r| !**r).count();
    assert!(
        holes <= 2,
        "{holes} rows missing above row {last}: {rendered:?}"
    );
}

#[test]
fn a_second_ctrl_c_still_writes_the_partial_picture() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("partial.ppm");
    let checkpoint = dir.path().join("marker.ckpt");
    let args = slow_args_with(&out, 2048);
    let mut child = spawn_checkpointed_with(args, &checkpoint, Stdio::piped(), true);
    wait_for(&checkpoint, &mut child);
    let pid = child.id().to_string();
    // Apart enough that the system does not merge them into one.
    for _ in 0..2 {
        assert!(
            Command::new("kill")
                .args(["-INT", &pid])
                .status()
                .unwrap()
                .success()
        );
        std::thread::sleep(Duration::from_millis(30));
    }
    let result = finish(child);
    let stderr = text(&result.stderr);
    assert_eq!(result.status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains("writing the rows finished so far"),
        "{stderr}"
    );
    assert!(
        stderr.contains("the rows rendered so far are in"),
        "{stderr}"
    );
    // A whole picture: its header and every pixel, the rendered rows one
    // piece from the top, less the two dropped half-way.
    let bytes = std::fs::read(&out).unwrap();
    let head = b"P6\n160 120\n255\n";
    assert!(bytes.starts_with(head));
    assert_eq!(bytes.len(), head.len() + 160 * 120 * 3);
    let rendered: Vec<bool> = bytes[head.len()..]
        .chunks(160 * 3)
        .map(|row| row.iter().any(|b| *b != 0))
        .collect();
    assert!(!rendered[119]);
    if let Some(last) = rendered.iter().rposition(|r| *r) {
        let holes = rendered[..last].iter().filter(|r| !**r).count();
        assert!(holes <= 2, "{holes} rows missing above row {last}");
    }
    // The checkpoint it saved holds the rows the picture shows.
    let saved = rows_in(&checkpoint);
    assert_eq!(saved, rendered.iter().filter(|r| **r).count());
    // No temporary file is left.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

/// Resuming the slow render into `p.resumed` from `p.checkpoint`, with
/// `extra` arguments, fails with status 1 and an error containing `expected`.
fn assert_resume_refused(p: &Paths, extra: &[&str], expected: &str) {
    let result = strahl()
        .args(slow_args(&p.resumed))
        .args(extra)
        .args(["--resume", p.checkpoint.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(result.status.code(), Some(1));
    let stderr = text(&result.stderr);
    assert!(stderr.contains(expected), "{stderr}");
}

#[test]
fn a_checkpoint_of_another_render_is_refused() {
    let p = paths();
    let mut child = spawn_checkpointed(&p.full, &p.checkpoint, Stdio::null(), false);
    wait_for(&p.checkpoint, &mut child);
    child.kill().unwrap();
    child.wait().unwrap();
    // Same scene, other settings: refused, and the checkpoint is kept.
    // The setting that differs is named, with both values.
    assert_resume_refused(
        &p,
        &["--max-depth", "1"],
        "different settings (--max-depth: the checkpoint was made with 3, this run asks for 1)",
    );
    assert_resume_refused(
        &p,
        &["--adaptive", "0.1"],
        "--adaptive: the checkpoint was made with none, this run asks for 0.1 (at least 4 samples)",
    );
    assert!(p.checkpoint.exists());
    // A damaged checkpoint is refused too.
    std::fs::write(&p.checkpoint, b"STRAHLCK garbage").unwrap();
    assert_resume_refused(&p, &[], "damaged");
    assert!(!p.resumed.exists());
}

#[test]
fn a_checkpoint_is_refused_once_a_model_file_it_used_has_changed() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("octahedron.obj");
    let original =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/octahedron.obj"))
            .unwrap();
    std::fs::write(&model, &original).unwrap();
    let scene = dir.path().join("scene.yaml");
    std::fs::write(
        &scene,
        "camera: { position: [0, 1, -4], look_at: [0, 0, 0] }\n\
         lights: [ { point: { position: [-3, 5, -4] } } ]\n\
         objects: [ { mesh: { file: octahedron.obj } } ]\n",
    )
    .unwrap();
    let (out, checkpoint) = (dir.path().join("out.ppm"), dir.path().join("render.ckpt"));
    let args = |extra: &[&str]| -> Vec<String> {
        [
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--width",
            "160",
            "--height",
            "120",
            "--samples",
            "2048",
            "--threads",
            "2",
        ]
        .iter()
        .chain(extra)
        .map(|s| s.to_string())
        .collect()
    };
    let ck = checkpoint.to_str().unwrap();
    let mut child = strahl()
        .args(args(&["--checkpoint", ck, "--checkpoint-interval", "0.05"]))
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for(&checkpoint, &mut child);
    child.kill().unwrap();
    child.wait().unwrap();
    // The same picture's model, one comment longer: its bytes changed.
    std::fs::write(&model, [&original[..], b"# edited\n"].concat()).unwrap();
    let refused = strahl().args(args(&["--resume", ck])).output().unwrap();
    assert_eq!(refused.status.code(), Some(1), "{}", text(&refused.stderr));
    assert!(
        text(&refused.stderr).contains("different scene: the scene file or a file it reads"),
        "{}",
        text(&refused.stderr)
    );
    // Put back, the model matches the checkpoint again.
    std::fs::write(&model, &original).unwrap();
    let resumed = strahl().args(args(&["--resume", ck])).output().unwrap();
    assert!(resumed.status.success(), "{}", text(&resumed.stderr));
    assert!(text(&resumed.stderr).contains("rows resumed"));
}

#[test]
fn ctrl_c_in_a_sequence_keeps_the_finished_frames() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("f.##.png");
    let args = [
        "render",
        "scenes/bounce.yaml",
        "--width",
        "160",
        "--height",
        "90",
        "--samples",
        "64",
        "--frames",
        "0..5",
        "--threads",
        "2",
        "--progress",
        "json",
        "-o",
        out.to_str().unwrap(),
    ];
    let mut child = strahl().args(args).stderr(Stdio::piped()).spawn().unwrap();
    // Stop it once frame 1 is written (frame 2 has begun).
    let second = dir.path().join("f.01.png");
    let start = Instant::now();
    while !second.exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sequence ended early"
        );
        assert!(start.elapsed() < Duration::from_secs(120), "no frame 1");
        std::thread::sleep(Duration::from_millis(10));
    }
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success()
    );
    let result = finish(child);
    let stderr = text(&result.stderr);
    assert_eq!(result.status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains("--skip-existing renders the rest"),
        "{stderr}"
    );
    let written: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(
        written
            .iter()
            .all(|n| n.starts_with("f.") && n.ends_with(".png")),
        "{written:?}"
    );
    assert!(written.len() >= 2 && written.len() < 6, "{written:?}");
    // Every frame written is whole, and the rest follow with --skip-existing.
    let whole = std::fs::read(&second).unwrap();
    let rerun = strahl().args(args).arg("--skip-existing").output().unwrap();
    assert!(rerun.status.success(), "{}", text(&rerun.stderr));
    assert_eq!(std::fs::read(&second).unwrap(), whole);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 6);
}
