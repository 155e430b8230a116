//! Floating-point care (seed §3.1): secondary rays never find the surface they
//! leave, at any scale of scene, and pictures do not depend on thread count.

use crate::common;
use common::{render_with, render_yaml};
use strahl::image::AovSet;

/// The ways the same ball is written: as a sphere, and as CSG whose visible
/// surface is the sphere's (cut by a box around it; with a small ball taken
/// from its middle).
#[derive(Clone, Copy, Debug)]
enum Solid {
    Sphere,
    Intersection,
    Difference,
}

const SOLIDS: [Solid; 3] = [Solid::Sphere, Solid::Intersection, Solid::Difference];

/// A ball of radius `r` at `offset`, written as `solid`, seen from `4 r`
/// away with a light at the eye: every visible point faces the light, so any
/// pixel of the ball at the ambient level alone is a self-shadowing artefact
/// ("acne").
fn lit_solid(r: f64, offset: [f64; 3], material: &str, background: f64, solid: Solid) -> String {
    let [x, y, z] = offset;
    let sphere = format!("sphere: {{ center: [{x}, {y}, {z}], radius: {r} }}");
    let node = match solid {
        Solid::Sphere => sphere,
        Solid::Intersection => format!(
            "intersection: [ {{ {sphere} }}, {{ box: {{ min: [{}, {}, {}], max: [{}, {}, {}] }} }} ]",
            x - 2.0 * r,
            y - 2.0 * r,
            z - 2.0 * r,
            x + 2.0 * r,
            y + 2.0 * r,
            z + 2.0 * r
        ),
        Solid::Difference => format!(
            "difference: [ {{ {sphere} }}, {{ sphere: {{ center: [{x}, {y}, {z}], radius: {} }} }} ]",
            r / 8.0
        ),
    };
    format!(
        r#"
image: {{ width: 48, height: 48, max_depth: 4 }}
background: {background}
camera: {{ position: [{x}, {y}, {cz}], look_at: [{x}, {y}, {z}], fov: 40 }}
lights: [ {{ point: {{ position: [{x}, {y}, {cz}] }} }} ]
objects:
  - {node}
    material: {material}
"#,
        cz = z - 4.0 * r
    )
}

/// Pixels covered by the sphere: inside the projected disc, shrunk a little.
fn sphere_pixels() -> impl Iterator<Item = (u32, u32)> {
    // The sphere subtends asin(1/4) = 14.48° of the 20° half field of view.
    let radius_px = 24.0 * (0.25f64.asin().tan() / 20f64.to_radians().tan()) * 0.97;
    (0..48u32).flat_map(move |y| {
        (0..48u32).filter_map(move |x| {
            let (dx, dy) = (f64::from(x) + 0.5 - 24.0, f64::from(y) + 0.5 - 24.0);
            (dx.hypot(dy) < radius_px).then_some((x, y))
        })
    })
}

const SCALES: [(f64, [f64; 3]); 7] = [
    (1e-4, [0.0, 0.0, 0.0]),
    (1e-3, [0.0, 0.0, 0.0]),
    (1.0, [0.0, 0.0, 0.0]),
    (1e4, [0.0, 0.0, 0.0]),
    (1e6, [0.0, 0.0, 0.0]),
    (1e-3, [5.0, -3.0, 2.0]),
    (1.0, [1e4, 2e4, -3e4]),
];

#[test]
fn no_shadow_acne_at_any_scale() {
    for solid in SOLIDS {
        for (r, offset) in SCALES {
            let frame = render_yaml(&lit_solid(r, offset, "{ shininess: 20 }", 0.0, solid));
            for (x, y) in sphere_pixels() {
                let c = frame.pixel(x, y)[0];
                assert!(
                    c > 0.1 + 1e-4,
                    "{solid:?} of radius {r} at {offset:?}: pixel ({x}, {y}) is in shadow ({c})"
                );
            }
        }
    }
}

/// Renders the sphere in `material` in a white world at every scale, and
/// asserts that every pixel of it shows exactly the white background.
fn assert_sphere_shows_background(material: &str, solids: &[Solid]) {
    for &solid in solids {
        for (r, offset) in SCALES {
            let frame = render_yaml(&lit_solid(r, offset, material, 1.0, solid));
            for (x, y) in sphere_pixels() {
                let c = frame.pixel(x, y);
                assert!(
                    c.iter().all(|v| (v - 1.0).abs() < 1e-6),
                    "{material}, {solid:?} of radius {r} at {offset:?}: ({x}, {y}) = {c:?}"
                );
            }
        }
    }
}

#[test]
fn mirrors_do_not_reflect_themselves_at_any_scale() {
    // A black mirror sphere: a convex mirror cannot see itself.
    assert_sphere_shows_background(
        "{ color: 0, ambient: 0, diffuse: 0, specular: 0, reflective: 1 }",
        &SOLIDS,
    );
}

#[test]
fn glass_does_not_trap_its_own_rays_at_any_scale() {
    // A clear glass sphere: rays enter and leave it at the same angle (no total
    // internal reflection in a sphere), so all of it shows the background.
    // (Not the difference: its hollow shows through the glass.)
    assert_sphere_shows_background(
        "{ ambient: 0, diffuse: 0, specular: 0, transparency: 1, ior: 1.5 }",
        &[Solid::Sphere, Solid::Intersection],
    );
}

#[test]
fn scaled_scenes_render_the_same_picture() {
    let seed =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/seed.yaml")).unwrap();
    let small = |yaml: &str| {
        let yaml = yaml
            .replace("width: 640", "width: 48")
            .replace("height: 480", "height: 36");
        render_yaml(&yaml)
    };
    let reference = small(&seed);
    for scale in [1e-4, 1e3, 1e6] {
        // Scale the whole world: everything inside a group scaled about the
        // origin, and the camera and lights moved with it.
        let scaled = scale_seed(&seed, scale);
        let frame = small(&scaled);
        let differing = reference
            .color
            .iter()
            .zip(&frame.color)
            .filter(|(a, b)| (0..3).any(|i| (a[i] - b[i]).abs() > 1e-3))
            .count();
        assert!(differing <= 2, "scale {scale}: {differing} pixels differ");
    }
}

/// The seed scene with all positions multiplied by `k`: its objects wrapped in
/// a scaled group, its camera and point lights moved.
fn scale_seed(seed: &str, k: f64) -> String {
    let mut out = String::new();
    let mut in_objects = false;
    for line in seed.lines() {
        if line.starts_with("objects:") {
            out.push_str(&format!(
                "objects:\n  - transform: [{{ scale: {k} }}]\n    group:\n"
            ));
            in_objects = true;
            continue;
        }
        if in_objects {
            out.push_str("    ");
            out.push_str(line);
        } else if let Some((head, rest)) = line
            .split_once('[')
            .filter(|(h, _)| h.contains("position:") || h.contains("look_at:"))
        {
            let (nums, tail) = rest.split_once(']').unwrap();
            let scaled: Vec<String> = nums
                .split(',')
                .map(|n| format!("{}", n.trim().parse::<f64>().unwrap() * k))
                .collect();
            out.push_str(&format!("{head}[{}]{tail}", scaled.join(", ")));
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

#[test]
fn pictures_are_identical_for_any_thread_count() {
    let seed =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/seed.yaml")).unwrap();
    let yaml = seed
        .replace("width: 640", "width: 40")
        .replace("height: 480", "height: 30");
    let aovs = AovSet {
        normal: true,
        depth: true,
        albedo: true,
    };
    let one = render_with(&yaml, 1, aovs);
    for threads in [2, 3, 8] {
        assert_eq!(one, render_with(&yaml, threads, aovs), "{threads} threads");
    }
    assert_eq!(one, render_with(&yaml, 1, aovs), "a second run");
}

/// A black object in front of a white background, seen by an orthographic
/// camera on the -z axis whose middle column of pixels lies exactly on x = 0.
fn edge_on(shape: &str, rotate: &str) -> strahl::image::Frame {
    let yaml = format!(
        r#"
image: {{ width: 9, height: 9, max_depth: 0 }}
background: 1
camera: {{ projection: orthographic, view_height: 4, position: [0, 0, -10], look_at: [0, 0, 0] }}
objects:
  - {shape}
    transform: [{{ rotate: {rotate} }}]
    material: {{ color: 0, ambient: 0, diffuse: 0, specular: 0 }}
"#
    );
    render_yaml(&yaml)
}

#[test]
fn rays_at_edges_and_corners_do_not_leak() {
    // A cube turned 45° about y shows the camera a vertical edge at x = 0: the
    // rays of the middle column meet the box exactly on that edge.
    let frame = edge_on("box: {}", "[0, 45, 0]");
    for y in 2..7 {
        assert_eq!(frame.pixel(4, y), [0.0; 3], "box edge leaked at row {y}");
    }
    // Turned to show a corner (the cube's diagonal along z), the middle pixel's
    // ray meets exactly that corner.
    let frame = edge_on("box: {}", "[35.264389682754654, 45, 0]");
    assert_eq!(frame.pixel(4, 4), [0.0; 3], "box corner leaked");
    // An octahedron has a vertex at (0, 0, -1) facing the camera, and edges
    // along x = 0 above and below it.
    let frame = edge_on("polyhedron: { regular: octahedron }", "[0, 0, 0]");
    assert_eq!(frame.pixel(4, 4), [0.0; 3], "octahedron vertex leaked");
    let frame = edge_on("polyhedron: { regular: octahedron }", "[0, 45, 0]");
    for y in 3..6 {
        assert_eq!(
            frame.pixel(4, y),
            [0.0; 3],
            "octahedron edge leaked at row {y}"
        );
    }
    // The background is still seen beside the object: the test can fail.
    assert_eq!(frame.pixel(0, 4), [1.0; 3]);
}

#[test]
fn a_huge_but_legal_instanced_scene_renders() {
    // 2^20 spheres on a grid from 21 defines that each place the previous one
    // twice: memory stays small because instances share their geometry. (Jittered
    // samples, because pixel centres spaced a whole number of spheres apart would
    // all meet the spheres at the same, unlit, spot.)
    let mut yaml = String::from(
        "image: { width: 40, height: 40, samples: 4 }\n\
         camera: { position: [512, 800, 512], look_at: [512, 0, 512.001], up: [0, 0, 1], fov: 70 }\n\
         lights: [ { directional: { direction: [0.3, -1, 0.2] } } ]\n\
         define:\n  l0: { sphere: { radius: 0.4 } }\n",
    );
    for i in 1..=20 {
        let step = 1u32 << ((i - 1) / 2);
        let offset = if i % 2 == 1 {
            format!("[{step}, 0, 0]")
        } else {
            format!("[0, 0, {step}]")
        };
        yaml.push_str(&format!(
            "  l{i}: {{ group: [ {{ instance: l{p} }}, {{ instance: l{p}, transform: [{{ translate: {offset} }}] }} ] }}\n",
            p = i - 1
        ));
    }
    yaml.push_str("objects:\n  - instance: l20\n");
    let scene = common::scene(&yaml);
    assert_eq!(scene.summary().shapes.get("sphere"), Some(&(1 << 20)));
    let frame = render_yaml(&yaml);
    let lit = frame.color.iter().filter(|c| c[0] > 0.2).count();
    let brightest = frame.color.iter().map(|c| c[0]).fold(0.0f32, f32::max);
    assert!(
        lit > 100,
        "the grid of spheres is visible ({lit} lit pixels, brightest {brightest})"
    );
}
