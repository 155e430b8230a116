//! Likely mistakes said as warnings with their place, silenced by --quiet
//! and refused by --deny-warnings.

use crate::common::strahl_in as strahl;

const LIT: &str = "lights: [{ point: { position: [0, 5, -5] } }]\n";

/// `strahl check` of `yaml`: its status and what it said on stderr.
fn check(yaml: &str, extra: &[&str]) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.yaml"), yaml).unwrap();
    let mut args = vec!["check", "s.yaml"];
    args.extend_from_slice(extra);
    let out = strahl(dir.path(), &args);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn likely_mistakes_are_warned_with_their_place() {
    let cases = [
        (
            format!(
                "camera: {{ position: [0, 0, -5], look_at: [0, 0, 0], fov: 0.8 }}\n{LIT}objects: []\n"
            ),
            "warning: s.yaml:1:58: camera.fov: a field of view of 0.8°",
        ),
        (
            format!(
                "camera: {{ position: [0, 0, -5], look_at: [0, 0, 0] }}\n{LIT}objects:\n  - sphere: {{}}\n    transform: [{{ rotate: [0, 1.57, 0] }}]\n"
            ),
            "warning: s.yaml:5:27: objects[0].transform[0].rotate: every rotation angle in the file is under 2π",
        ),
        (
            format!(
                "camera: {{ position: [0, 0, -5], look_at: [0, 0, 0] }}\n{LIT}objects:\n  - sphere: {{}}\n    material: {{ color: [255, 128, 0] }}\n"
            ),
            "warning: s.yaml:5:24: objects[0].material.color: a colour component of 255",
        ),
        (
            "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\nobjects: []\n".to_owned(),
            "warning: s.yaml:1:1: (top level): the scene has no lights",
        ),
    ];
    for (yaml, says) in &cases {
        let (status, stderr) = check(yaml, &[]);
        assert_eq!(status, Some(0), "{stderr}");
        assert!(stderr.contains(says), "expected {says:?} in: {stderr}");
        let (status, stderr) = check(yaml, &["--deny-warnings"]);
        assert_eq!(status, Some(1), "{stderr}");
        assert!(stderr.contains("refused by --deny-warnings"), "{stderr}");
    }
    // Degrees, a wide view and colours from 0 to 1 say nothing.
    let fine = format!(
        "camera: {{ position: [0, 0, -5], look_at: [0, 0, 0], fov: 40 }}\n{LIT}objects:\n  - sphere: {{}}\n    transform: [{{ rotate: [0, 45, 0] }}, {{ rotate: [0, 1, 0] }}]\n    material: {{ color: [1, 0.5, 0] }}\n"
    );
    let (status, stderr) = check(&fine, &["--deny-warnings"]);
    assert_eq!((status, stderr.as_str()), (Some(0), ""));
}

#[test]
fn quiet_silences_warnings_and_deny_refuses_before_rendering() {
    let dir = tempfile::tempdir().unwrap();
    let yaml = "image: { width: 8, height: 6 }\ncamera: { position: [0, 0, -5], look_at: [0, 0, 0] }\nobjects: [{ sphere: {} }]\n";
    std::fs::write(dir.path().join("s.yaml"), yaml).unwrap();
    let out = strahl(dir.path(), &["render", "s.yaml", "-o", "a.png", "--quiet"]);
    assert!(out.status.success());
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = strahl(
        dir.path(),
        &["render", "s.yaml", "-o", "b.png", "--deny-warnings"],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(!dir.path().join("b.png").exists());
}

#[test]
fn objects_behind_the_camera_and_shut_in_lights_are_warned() {
    let camera = "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\n";
    let behind =
        format!("{camera}{LIT}objects:\n  - sphere: {{}}\n  - sphere: {{ center: [0, 0, -10] }}\n");
    let shut_in = format!(
        "{camera}lights: [{{ point: {{ position: [0, 5, -5] }} }}, {{ point: {{ position: [0, 0.2, 0] }} }}]\nobjects:\n  - box: {{ min: [-1, -1, -1], max: [1, 1, 1] }}\n"
    );
    for (yaml, says) in [
        (
            &behind,
            "warning: s.yaml:5:5: objects[1]: this object lies wholly behind the camera",
        ),
        (
            &shut_in,
            "warning: s.yaml:2:47: lights[1]: this light stands inside objects[0], an opaque solid",
        ),
    ] {
        let (status, stderr) = check(yaml, &[]);
        assert_eq!(status, Some(0), "{stderr}");
        assert!(stderr.contains(says), "expected {says:?} in: {stderr}");
        let (status, stderr) = check(yaml, &["--deny-warnings"]);
        assert_eq!(status, Some(1), "{stderr}");
        assert!(stderr.contains("refused by --deny-warnings"), "{stderr}");
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("s.yaml"), yaml).unwrap();
        let out = strahl(
            dir.path(),
            &[
                "render", "s.yaml", "-o", "a.png", "--width", "8", "--height", "6", "-q",
            ],
        );
        assert!(out.status.success());
        assert!(
            out.stderr.is_empty(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // In view, beside the light, in a glass lamp, in a room with the camera,
    // or behind the camera of a scene with a mirror: nothing is said.
    let fine = [
        format!("{camera}{LIT}objects:\n  - sphere: {{}}\n  - sphere: {{ center: [2, 0, 3] }}\n"),
        format!(
            "{camera}lights: [{{ point: {{ position: [1.5, 0, 0] }} }}]\nobjects:\n  - sphere: {{}}\n"
        ),
        format!(
            "{camera}lights: [{{ point: {{ position: [0, 0, 0] }} }}]\nobjects:\n  - sphere: {{}}\n    material: {{ transparency: 0.9, ior: 1.5 }}\n"
        ),
        format!(
            "{camera}{LIT}objects:\n  - sphere: {{}}\n    material: {{ reflective: 0.8 }}\n  - sphere: {{ center: [0, 0, -10] }}\n"
        ),
        // A room made of one box, with the camera and the light inside.
        format!(
            "{camera}lights: [{{ point: {{ position: [0, 2, 0] }} }}]\nobjects:\n  - box: {{ min: [-9, -9, -9], max: [9, 9, 9] }}\n  - sphere: {{}}\n"
        ),
        // A group that holds a plane reaches everywhere, though its sphere
        // is behind the camera.
        format!(
            "{camera}{LIT}objects:\n  - sphere: {{}}\n  - group:\n      - sphere: {{ center: [0, 0, -10] }}\n      - plane: {{ normal: [0, 0, 1], point: [0, 0, -10] }}\n"
        ),
        // A plane is unbounded, and never behind the camera as a whole.
        format!(
            "{camera}{LIT}objects:\n  - sphere: {{}}\n  - plane: {{ normal: [0, 0, 1], point: [0, 0, -10] }}\n"
        ),
    ];
    for yaml in &fine {
        let (status, stderr) = check(yaml, &["--deny-warnings"]);
        assert_eq!((status, stderr.as_str()), (Some(0), ""), "{yaml}");
    }
}

#[test]
fn objects_outside_the_view_are_warned_with_their_side() {
    // A 60° vertical view of a 4:3 image from 5 before the origin: at the
    // origin's depth it sees ±3.85 across and ±2.89 up; looking along +z,
    // +x is to its left.
    let camera = "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\n";
    let far_left =
        format!("{camera}{LIT}objects:\n  - sphere: {{}}\n  - sphere: {{ center: [20, 0, 0] }}\n");
    let (status, stderr) = check(&far_left, &[]);
    assert_eq!(status, Some(0), "{stderr}");
    let says = "warning: s.yaml:5:5: objects[1]: this object lies wholly outside the camera's \
                view (to the left), so the camera does not see it in the scene's 640x480 image";
    assert!(stderr.contains(says), "expected {says:?} in: {stderr}");
    let above = format!("{camera}{LIT}objects:\n  - box: {{ min: [-1, 4, -1], max: [1, 5, 1] }}\n");
    let (_, stderr) = check(&above, &[]);
    assert!(
        stderr.contains("objects[0]: this object lies wholly outside the camera's view (above)"),
        "{stderr}"
    );
    // An orthographic view 4 high (5.33 wide) sees no more across far away.
    let flat = format!(
        "camera: {{ position: [0, 0, -5], look_at: [0, 0, 0], projection: orthographic, view_height: 4 }}\n{LIT}objects:\n  - sphere: {{ center: [4, 0, 50] }}\n"
    );
    let (_, stderr) = check(&flat, &[]);
    assert!(
        stderr.contains("objects[0]: this object lies wholly outside the camera's view (to the"),
        "{stderr}"
    );
    // Just inside the edge (its near side at 3.7), in a wider image, or
    // outside in a scene with a mirror: nothing is said.
    let fine = [
        format!(
            "{camera}{LIT}objects:\n  - sphere: {{ center: [4.2, 0, 0], radius: 0.5 }}\n  - sphere: {{ center: [-4.2, 0, 0], radius: 0.5 }}\n"
        ),
        format!(
            "image: {{ width: 1000, height: 100 }}\n{camera}{LIT}objects:\n  - sphere: {{ center: [20, 0, 0] }}\n"
        ),
        format!(
            "{camera}{LIT}objects:\n  - sphere: {{}}\n    material: {{ reflective: 0.5 }}\n  - sphere: {{ center: [20, 0, 0] }}\n"
        ),
        format!("{camera}{LIT}objects:\n  - sphere: {{ center: [2.5, 0, 50] }}\n"),
    ];
    for yaml in &fine {
        let (status, stderr) = check(yaml, &["--deny-warnings"]);
        assert_eq!(status, Some(0), "{yaml}: {stderr}");
        assert!(stderr.is_empty(), "{yaml}: {stderr}");
    }
}
