//! The torus, the disk and the heightfield from scene files: loaded, placed,
//! hit where their definitions say, rendered, and summarised by the program.

use crate::common;

use common::{pixel_hits, render_yaml, scene};
use std::path::{Path, PathBuf};
use std::process::Command;
use strahl::geometry::Primitive;
use strahl::math::{DVec3, Ray, Transform};
use strahl::render::{RenderOptions, render};
use strahl::scene::NodeContent;
use strahl::{Scene, format};

/// The 16-bit test picture, and the level of its sample `(i, j)` as its
/// generator (tests/data/make_heights.py) computes it.
const HEIGHTS16: &str = "tests/data/heights16.png";
const COLUMNS: u32 = 17;
const ROWS: u32 = 9;

fn level(i: u32, j: u32) -> u32 {
    if j == 0 {
        return i;
    }
    i * (COLUMNS - 1 - i) * j * (ROWS - 1 - j) * 65535 / 1024
}

fn data(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(file)
}

/// A folder holding the test picture and a scene beside it.
fn folder_with_scene(yaml: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(data(HEIGHTS16), dir.path().join("heights16.png")).unwrap();
    let scene = dir.path().join("scene.yaml");
    std::fs::write(&scene, yaml).unwrap();
    (dir, scene)
}

#[test]
fn a_placed_torus_is_hit_on_its_surface_and_seen_through() {
    let yaml = "camera: { position: [0, 6, -4], look_at: [0.2, 0, 0] }\n\
                image: { width: 40, height: 30 }\n\
                objects:\n  - torus: { major_radius: 1.5, minor_radius: 0.4 }\n    \
                transform: [{ rotate: [20, 0, 0] }, { translate: [0.2, 0, 0] }]\n";
    let s = scene(yaml);
    let place = Transform::rotation_x(20f64.to_radians())
        .then(&Transform::translation(DVec3::new(0.2, 0.0, 0.0)));
    let hits = pixel_hits(&s, 40, 30);
    assert!(hits.len() > 60, "{} hits", hits.len());
    for (pixel, _, hit) in &hits {
        let p = place.inverse().apply_point(hit.point);
        let rho = (p.x * p.x + p.z * p.z).sqrt();
        let tube = DVec3::new(p.x, 0.0, p.z) * (1.5 / rho);
        let from_tube = (p - tube).length();
        assert!((from_tube - 0.4).abs() < 1e-12, "{pixel:?}: {from_tube}");
        let normal = place.apply_normal((p - tube) / from_tube).normalize();
        assert!((hit.normal - normal).length() < 1e-9, "{pixel:?}");
    }
    // Through the middle of the ring there is nothing.
    let camera = DVec3::new(0.0, 6.0, -4.0);
    let through = Ray::new(camera, DVec3::new(0.2, 0.0, 0.0) - camera);
    assert!(s.intersect(&through, f64::INFINITY).is_none());
    // A torus is a solid: lit from outside, it renders.
    let frame = render_yaml(&format!(
        "{yaml}lights:\n  - point: {{ position: [2, 8, -4] }}\n"
    ));
    assert!(frame.color.iter().any(|c| c[0] > 0.1));
}

#[test]
fn disks_and_annuli_are_hit_in_their_plane_from_both_sides() {
    let yaml = "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\n\
                objects:\n  \
                - disk: { center: [0, 0, 1], normal: [0, 0, -1], radius: 1, inner_radius: 0.5 }\n  \
                - disk: { center: [3, 0, 0], normal: [1, 1, 0], radius: 0.5 }\n  \
                - disk:\n    transform: [{ scale: 0.5 }, { translate: [0, -3, 0] }]\n";
    let s = scene(yaml);
    let camera = DVec3::new(0.0, 0.0, -5.0);
    let towards = |p: DVec3| Ray::new(camera, p - camera);
    // The ring, at radius 0.75 in the plane z = 1.
    let hit = s
        .intersect(&towards(DVec3::new(0.75, 0.0, 1.0)), f64::INFINITY)
        .unwrap();
    assert!((hit.point - DVec3::new(0.75, 0.0, 1.0)).length() < 1e-12);
    assert!(
        (hit.normal - -DVec3::Z).length() < 1e-12,
        "the normal as given"
    );
    // Its hole, its rim and beyond it.
    assert!(
        s.intersect(&towards(DVec3::new(0.0, 0.0, 1.0)), f64::INFINITY)
            .is_none()
    );
    assert!(
        s.intersect(&towards(DVec3::new(0.3, 0.3, 1.0)), f64::INFINITY)
            .is_none()
    );
    assert!(
        s.intersect(&towards(DVec3::new(0.0, 0.999, 1.0)), f64::INFINITY)
            .is_some()
    );
    assert!(
        s.intersect(&towards(DVec3::new(0.0, 1.01, 1.0)), f64::INFINITY)
            .is_none()
    );
    // From behind, the same disk.
    let back = Ray::new(DVec3::new(0.75, 0.0, 4.0), -DVec3::Z);
    let hit = s.intersect(&back, f64::INFINITY).unwrap();
    assert!((hit.t - 3.0).abs() < 1e-12);
    // The tilted one, at its centre and along its plane.
    let hit = s
        .intersect(&towards(DVec3::new(3.0, 0.0, 0.0)), f64::INFINITY)
        .unwrap();
    assert!((hit.point - DVec3::new(3.0, 0.0, 0.0)).length() < 1e-12);
    let n = DVec3::new(1.0, 1.0, 0.0).normalize();
    assert!((hit.normal - n).length() < 1e-12);
    let edge_on = Ray::new(DVec3::new(2.0, 1.0, 0.0), DVec3::new(1.0, -1.0, 0.0));
    assert!(s.intersect(&edge_on, f64::INFINITY).is_none());
    // The default disk, halved and moved down, seen from above.
    let down = Ray::new(DVec3::new(0.4, 0.0, 0.0), DVec3::new(0.0, -1.0, 0.0));
    let hit = s.intersect(&down, f64::INFINITY).unwrap();
    assert!((hit.point - DVec3::new(0.4, -3.0, 0.0)).length() < 1e-12);
    let beyond = Ray::new(DVec3::new(0.6, 0.0, 0.0), DVec3::new(0.0, -1.0, 0.0));
    assert!(s.intersect(&beyond, f64::INFINITY).is_none());
    // Every pixel's hit lies on one of the disks' planes.
    for (pixel, _, hit) in pixel_hits(&s, 32, 24) {
        let p = hit.point;
        let on = (p.z - 1.0).abs() < 1e-12
            || ((p - DVec3::new(3.0, 0.0, 0.0)).dot(n)).abs() < 1e-12
            || (p.y + 3.0).abs() < 1e-12;
        assert!(on, "{pixel:?}: {p}");
    }
}

#[test]
fn a_heightfield_stands_at_its_pictures_levels_with_all_16_bits() {
    let yaml = "camera: { position: [0.5, 3, -2], look_at: [0.5, 0, 0.5] }\n\
                objects:\n  \
                - heightfield: { file: heights16.png }\n  \
                - heightfield: { file: ./heights16.png }\n    \
                transform: [{ scale: [2, 1000, 2] }, { translate: [5, 0, 0] }]\n";
    let (dir, path) = folder_with_scene(yaml);
    let graph = format::load(&path).unwrap_or_else(|e| panic!("{e}"));
    // Read once, however spelled, and counted once among the sources.
    assert_eq!(graph.sources.len(), 1, "{:?}", graph.sources);
    assert!(graph.sources[0].ends_with("heights16.png"));
    let fields: Vec<_> = graph
        .objects
        .iter()
        .map(|node| match &node.content {
            NodeContent::Shape(Primitive::Heightfield(f)) => f.clone(),
            other => panic!("{other:?}"),
        })
        .collect();
    assert!(std::sync::Arc::ptr_eq(&fields[0], &fields[1]));
    assert_eq!(fields[0].size(), (COLUMNS, ROWS));
    let s = Scene::new(graph).unwrap();
    // Straight down on every sample of both copies (zeros of positive sign:
    // see the heightfield's unit tests).
    let down = DVec3::new(0.0, -1.0, 0.0);
    for j in 0..ROWS {
        for i in 0..COLUMNS {
            let height = f64::from(level(i, j)) / 65535.0;
            let (x, z) = (f64::from(i) / 16.0, f64::from(j) / 8.0);
            let hit = s
                .intersect(&Ray::new(DVec3::new(x, 2.0, z), down), f64::INFINITY)
                .unwrap_or_else(|| panic!("({i}, {j}) missed"));
            assert!(
                (hit.point.y - height).abs() < 1e-12,
                "({i}, {j}): {}",
                hit.point.y
            );
            let far = Ray::new(DVec3::new(5.0 + 2.0 * x, 2000.0, 2.0 * z), down);
            let hit = s.intersect(&far, f64::INFINITY).unwrap();
            assert!((hit.point.y - 1000.0 * height).abs() < 1e-9, "({i}, {j})");
        }
    }
    // The top row climbs by single 16-bit steps, which survive: an 8-bit
    // reading would make it flat.
    let first = s
        .intersect(
            &Ray::new(DVec3::new(1.0 / 16.0, 2.0, 0.0), down),
            f64::INFINITY,
        )
        .unwrap();
    assert!((first.point.y - 1.0 / 65535.0).abs() < 1e-15);
    // Smooth shading: the peak's normal is straight up, its slopes lean out.
    let peak = s
        .intersect(&Ray::new(DVec3::new(0.5, 2.0, 0.5), down), f64::INFINITY)
        .unwrap();
    assert!((peak.shading_normal - DVec3::Y).length() < 1e-12);
    let slope = s
        .intersect(&Ray::new(DVec3::new(0.25, 2.0, 0.5), down), f64::INFINITY)
        .unwrap();
    assert!(slope.shading_normal.x < 0.0);
    let options = RenderOptions {
        threads: Some(1),
        ..RenderOptions::default()
    };
    let mut graph = format::load(&path).unwrap();
    graph.settings.width = 16;
    graph.settings.height = 12;
    render(&Scene::new(graph).unwrap(), &options).unwrap();
    drop(dir);
}

#[test]
fn the_program_checks_and_renders_the_new_shapes() {
    let yaml = "camera: { position: [0, 4, -6], look_at: [0, 0, 0] }\n\
                lights:\n  - point: { position: [3, 6, -4] }\n\
                objects:\n  \
                - torus:\n  \
                - disk: { center: [0, -0.5, 0], radius: 3, inner_radius: 2 }\n  \
                - heightfield: { file: heights16.png }\n    \
                transform: [{ translate: [-0.5, -0.5, -0.5] }]\n  \
                - heightfield: { file: heights16.png }\n    \
                transform: [{ translate: [2, 0, 2] }]\n";
    let (dir, scene) = folder_with_scene(yaml);
    let strahl = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_strahl"))
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap()
    };
    let scene = scene.to_str().unwrap();
    let result = strahl(&["check", scene]);
    let out = String::from_utf8_lossy(&result.stdout);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(
        out.contains("4 shapes (1 disk, 2 heightfield, 1 torus), 4 stored"),
        "{out}"
    );
    let result = strahl(&[
        "render", scene, "-o", "out.png", "--width", "24", "--height", "18", "-q",
    ]);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(dir.path().join("out.png").exists());
    // The picture is an input like any model file: never overwritten.
    let result = strahl(&["render", scene, "-o", "heights16.png", "-q"]);
    assert_eq!(
        result.status.code(),
        Some(2),
        "a command line that cannot work"
    );
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("name the same file"), "{stderr}");
    let picture = std::fs::read(dir.path().join("heights16.png")).unwrap();
    assert_eq!(picture, std::fs::read(data(HEIGHTS16)).unwrap());
}
