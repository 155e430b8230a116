//! The corpus of malformed and hostile scenes in tests/hostile/: each must be
//! refused by the program with exactly the error listed in tests/hostile/EXPECTED
//! (file, line, column and message), a status of 1, quickly, and without a panic.
//! Also the files that are not scenes at all: a directory, an unreadable file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/hostile")
}

fn check(path: &Path, current_dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_strahl"))
        .arg("check")
        .arg(path)
        .current_dir(current_dir)
        .output()
        .expect("the binary runs")
}

#[test]
fn every_hostile_scene_gets_its_error() {
    let expected = std::fs::read_to_string(dir().join("EXPECTED")).unwrap();
    let mut checked = 0;
    let mut failures = Vec::new();
    for line in expected
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let mut fields = line.splitn(3, '\t');
        let (file, place, message) = (
            fields.next().unwrap(),
            fields.next().unwrap(),
            fields.next().unwrap(),
        );
        let start = Instant::now();
        let result = check(Path::new(file), &dir());
        let took = start.elapsed();
        let stderr = String::from_utf8_lossy(&result.stderr);
        let first = stderr.lines().next().unwrap_or("");
        let want = match place {
            "-" => format!("error: {file}: {message}"),
            _ => format!("error: {file}:{place}: {message}"),
        };
        if result.status.code() != Some(1)
            || first != want
            || stderr.contains("panicked")
            || took > Duration::from_secs(10)
        {
            failures.push(format!(
                "{file}: status {:?}, {took:?}\n  got:  {first}\n  want: {want}",
                result.status.code()
            ));
        }
        checked += 1;
    }
    assert!(checked >= 60, "only {checked} hostile scenes");
    // Every file in the folder is listed, so none is left untested.
    let on_disk = std::fs::read_dir(dir())
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "yaml")
        })
        .count();
    assert_eq!(
        on_disk, checked,
        "tests/hostile/EXPECTED does not list every scene"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_directory_is_not_a_scene() {
    let folder = tempfile::tempdir().unwrap();
    let scenes = folder.path().join("scenes.yaml");
    std::fs::create_dir(&scenes).unwrap();
    let result = check(&scenes, folder.path());
    assert_eq!(result.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&result.stderr).contains("this is a directory, not a scene file")
    );
}

#[cfg(unix)]
#[test]
fn an_unreadable_file_is_reported() {
    use std::os::unix::fs::PermissionsExt;
    let folder = tempfile::tempdir().unwrap();
    let locked = folder.path().join("locked.yaml");
    std::fs::write(
        &locked,
        "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\nobjects: []\n",
    )
    .unwrap();
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o000)).unwrap();
    // An administrator reads any file; the test then has nothing to check.
    if std::fs::read(&locked).is_err() {
        let result = check(&locked, folder.path());
        assert_eq!(result.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&result.stderr).contains("permission denied"));
    }
    // A file whose reading fails whoever reads it (Linux: /proc/self/mem at 0).
    if Path::new("/proc/self/mem").exists() {
        let link = folder.path().join("memory.yaml");
        std::os::unix::fs::symlink("/proc/self/mem", &link).unwrap();
        let result = check(&link, folder.path());
        assert_eq!(result.status.code(), Some(1));
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(stderr.contains("memory.yaml: "), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn limits_can_be_raised_by_their_flags() {
    // Refused by default, accepted when the user raises the limit.
    let result = Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args(["check", "limit-samples.yaml", "--max-samples", "2000000"])
        .current_dir(dir())
        .output()
        .unwrap();
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let result = Command::new(env!("CARGO_BIN_EXE_strahl"))
        .args([
            "check",
            "bomb-aliases.yaml",
            "--max-alias-expansion",
            "10000000",
        ])
        .current_dir(dir())
        .output()
        .unwrap();
    // Aliases share what they name, so the bomb's 10^8 values cost no memory;
    // with the limit raised it is refused for what it is: not a scene.
    assert_eq!(result.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("unknown key `a`"), "{stderr}");
}
