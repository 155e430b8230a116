//! Constructive solid geometry through the scene file: closed meshes as
//! operands, defines and instances, materials, the AOVs of the result, and
//! a glass lens refracting as one solid.

use crate::common;
use common::{render_with, render_yaml};
use strahl::image::{AovSet, Frame};
use strahl::render::{RenderOptions, render};

/// Renders a scene file written to a fresh folder beside a copy of the unit
/// cube OBJ (and its MTL) from tests/data.
fn render_beside_cube(yaml: &str, extra: &[(&str, &str)]) -> Result<Frame, String> {
    let dir = tempfile::tempdir().unwrap();
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    for name in ["cube.obj", "cube.mtl"] {
        std::fs::copy(data.join(name), dir.path().join(name)).unwrap();
    }
    for (name, text) in extra {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    let scene = dir.path().join("scene.yaml");
    std::fs::write(&scene, yaml).unwrap();
    let graph = strahl::format::load(&scene).map_err(|e| e.to_string())?;
    let scene = strahl::Scene::new(graph).map_err(|e| e.to_string())?;
    let options = RenderOptions {
        threads: Some(1),
        ..RenderOptions::default()
    };
    Ok(render(&scene, &options).unwrap().0)
}

const HEAD: &str = "image: { width: 48, height: 48 }
camera: { position: [2.5, 2.8, -2.2], look_at: [0.5, 0.5, 0.5], fov: 40 }
lights: [ { point: { position: [3, 6, -4] } } ]
";

/// The share of pixels whose colours differ by more than `tolerance`.
fn differing(a: &Frame, b: &Frame, tolerance: f32) -> f64 {
    let n = a
        .color
        .iter()
        .zip(&b.color)
        .filter(|(p, q)| (0..3).any(|i| (p[i] - q[i]).abs() > tolerance))
        .count();
    n as f64 / a.color.len() as f64
}

#[test]
fn a_closed_mesh_is_a_solid_operand() {
    let with = |operand: &str| {
        format!(
            "{HEAD}objects:\n  - difference:\n      - {operand}\n        material: {{ color: [0.8, 0.5, 0.2] }}\n      - sphere: {{ center: [1, 1, 0], radius: 0.6 }}\n"
        )
    };
    let mesh = render_beside_cube(&with("mesh: { file: cube.obj }"), &[]).unwrap();
    let boxed = render_beside_cube(&with("box: { min: [0, 0, 0], max: [1, 1, 1] }"), &[]).unwrap();
    let share = differing(&mesh, &boxed, 1e-3);
    assert!(share < 0.01, "{:.1}% of pixels differ", 100.0 * share);
    // The bite out of the corner is there: the picture is not the whole cube.
    let whole = render_beside_cube(
        &format!("{HEAD}objects:\n  - mesh: {{ file: cube.obj }}\n    material: {{ color: [0.8, 0.5, 0.2] }}\n"),
        &[],
    )
    .unwrap();
    assert!(differing(&mesh, &whole, 1e-3) > 0.02);
}

#[test]
fn a_mesh_with_a_border_is_refused() {
    // The cube without its top face.
    let open = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/cube.obj"))
        .unwrap()
        .replace("f 3 7 8 4\n", "");
    let yaml = format!(
        "{HEAD}objects:\n  - intersection:\n      - sphere: {{}}\n      - mesh: {{ file: open.obj }}\n"
    );
    let e = render_beside_cube(&yaml, &[("open.obj", &open)]).unwrap_err();
    assert!(e.contains("objects[0].intersection[1]"), "{e}");
    assert!(e.contains("triangles do not close"), "{e}");
}

#[test]
fn instances_of_a_defined_solid_draw_as_copies_do() {
    let die = "difference: [ { box: {} }, { sphere: { center: [0, 1, 0], radius: 0.5 } } ]";
    let inline = format!(
        "{HEAD}objects:\n  - {die}\n    transform: [{{ translate: [0, 0, 1] }}]\n  - {die}\n    transform: [{{ rotate: [0, 40, 0] }}, {{ translate: [2, 0, 2] }}]\n    material: {{ color: [0.2, 0.4, 0.9] }}\n"
    );
    let instanced = format!(
        "{HEAD}define:\n  die:\n    {die}\nobjects:\n  - instance: die\n    transform: [{{ translate: [0, 0, 1] }}]\n  - instance: die\n    transform: [{{ rotate: [0, 40, 0] }}, {{ translate: [2, 0, 2] }}]\n    material: {{ color: [0.2, 0.4, 0.9] }}\n"
    );
    let a = render_yaml(&inline);
    let b = render_yaml(&instanced);
    assert!(a.color.iter().any(|c| c[2] > c[0]), "the blue copy is seen");
    assert_eq!(a, b);
}

#[test]
fn the_aovs_see_the_result() {
    // Straight into a box with a spherical bite out of its front face: the
    // centre pixel sees the bite's floor, the subtracted sphere's surface
    // from inside, its normal turned to face the camera.
    let yaml = "image: { width: 3, height: 3 }
camera: { position: [0, 0, -5], look_at: [0, 0, 0], fov: 10 }
lights: [ { point: { position: [0, 0, -5] } } ]
objects:
  - difference:
      - box: {}
      - sphere: { center: [0, 0, -1], radius: 0.5 }
    material: { color: [0.1, 0.7, 0.3] }
";
    let aovs = AovSet {
        normal: true,
        depth: true,
        albedo: true,
    };
    let frame = render_with(yaml, 1, aovs);
    let centre = 4;
    let depth = frame.depth.as_ref().unwrap()[centre];
    assert!((f64::from(depth) - 4.5).abs() < 1e-5, "depth {depth}");
    let n = frame.normal.as_ref().unwrap()[centre];
    assert!(
        (n[2] + 1.0).abs() < 1e-5 && n[0].abs() < 1e-5,
        "normal {n:?}"
    );
    assert_eq!(frame.albedo.as_ref().unwrap()[centre], [0.1, 0.7, 0.3]);
}

#[test]
fn a_glass_lens_refracts_as_one_solid() {
    // The centre ray meets both faces of the lens head-on and passes
    // straight through to the blue box behind, with all its light (the
    // faces are the only surfaces it crosses: the spheres' other halves are
    // not drawn); off the axis the lens bends rays and magnifies the box.
    let lens = "  - intersection:
      - sphere: { center: [0, 0, -1.5], radius: 2 }
      - sphere: { center: [0, 0, 1.5], radius: 2 }
    material: { color: 1, ambient: 0, diffuse: 0, specular: 0, transparency: 1, ior: 1.5 }
";
    let scene = |with_lens: bool| {
        format!(
            "image: {{ width: 15, height: 15, max_depth: 6 }}
camera: {{ position: [0, 0, -6], look_at: [0, 0, 0], fov: 20 }}
ambient: 1
objects:
  - plane: {{ normal: [0, 0, -1], point: [0, 0, 4] }}
    material: {{ color: [1, 0.2, 0.2], ambient: 1, diffuse: 0, specular: 0 }}
  - box: {{ min: [-0.2, -0.2, 3.5], max: [0.2, 0.2, 3.9] }}
    material: {{ color: [0.1, 0.1, 1], ambient: 1, diffuse: 0, specular: 0 }}
{}",
            if with_lens { lens } else { "" }
        )
    };
    let through = render_yaml(&scene(true));
    let bare = render_yaml(&scene(false));
    // The centre sees the blue box behind the lens, unbent, with all light kept.
    let c = through.pixel(7, 7);
    assert!((c[2] - 1.0).abs() < 1e-4 && c[0] < 0.2, "centre {c:?}");
    // The lens magnifies the box: more pixels see blue through it.
    let blue = |f: &Frame| f.color.iter().filter(|c| c[2] > 0.5).count();
    assert!(
        blue(&through) > blue(&bare),
        "{} vs {}",
        blue(&through),
        blue(&bare)
    );
}
