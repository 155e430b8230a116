//! The Phong model, shadows, reflection and refraction against values derived
//! by hand from the formulas of the scene format (seed §3.4).

use crate::common;
use common::{assert_rgb, render_yaml};

/// A wall `z = 0` facing a camera at `z = -5`; the centre pixel of a 3×3 image
/// looks straight at the origin. `extra` adds lights, materials and objects.
fn wall_scene(material: &str, lights: &str, extra_objects: &str, max_depth: u32) -> String {
    format!(
        r#"
image: {{ width: 3, height: 3, max_depth: {max_depth} }}
background: [0.2, 0.3, 0.4]
camera: {{ position: [0, 0, -5], look_at: [0, 0, 0], fov: 10 }}
lights: {lights}
objects:
  - plane: {{ normal: [0, 0, -1], point: [0, 0, 0] }}
    material: {material}
{extra_objects}
"#
    )
}

const LIGHT_AT_EYE: &str = "[ { point: { position: [0, 0, -5] } } ]";
/// A directional light reaching the origin at 60° from the wall's normal, in the x-z plane.
const LIGHT_AT_60: &str = "[ { directional: { direction: [-0.8660254037844386, 0, 0.5] } } ]";

#[test]
fn default_material_facing_light_and_eye_is_1_9() {
    // ambient 0.1 + diffuse 0.9 * cos 0 + specular 0.9 * 1^200 = 1.9 (unclamped).
    let frame = render_yaml(&wall_scene("{}", LIGHT_AT_EYE, "", 5));
    assert_rgb(frame.pixel(1, 1), [1.9, 1.9, 1.9], 1e-6);
}

#[test]
fn light_at_sixty_degrees() {
    // n·l = cos 60° = 0.5; the viewer is on the normal so r = n and r·l = 0.5.
    // Red channel: 0.5 * 0.1 + 0.5 * 0.9 * 0.5 + 0.9 * 0.5^1 = 0.725;
    // green and blue: 0.1 + 0.45 + 0.45 = 1.0.
    let frame = render_yaml(&wall_scene(
        "{ color: [0.5, 1, 1], shininess: 1 }",
        LIGHT_AT_60,
        "",
        5,
    ));
    assert_rgb(frame.pixel(1, 1), [0.725, 1.0, 1.0], 1e-6);
}

#[test]
fn shininess_narrows_the_highlight() {
    // 0.9 * 0.5^10 = 0.000878906...
    let frame = render_yaml(&wall_scene("{ shininess: 10 }", LIGHT_AT_60, "", 5));
    assert_rgb(frame.pixel(1, 1), [0.55 + 0.9 * 0.5f64.powi(10); 3], 1e-6);
}

#[test]
fn light_behind_the_surface_contributes_nothing() {
    let frame = render_yaml(&wall_scene(
        "{}",
        "[ { point: { position: [0, 0, 5] } } ]",
        "",
        5,
    ));
    assert_rgb(frame.pixel(1, 1), [0.1, 0.1, 0.1], 1e-6);
}

#[test]
fn opaque_blocker_casts_a_shadow() {
    // A sphere on the way from the origin to the 60° light, out of the camera's view.
    let blocker = "  - sphere: { center: [2.598076211353316, 0, -1.5], radius: 0.5 }";
    let frame = render_yaml(&wall_scene("{ shininess: 1 }", LIGHT_AT_60, blocker, 5));
    assert_rgb(frame.pixel(1, 1), [0.1, 0.1, 0.1], 1e-6);
}

#[test]
fn transparent_blocker_filters_the_light_once() {
    // The filter is transparency * color = 0.5 * [1, 0.5, 0.25], applied once for
    // the object although the shadow ray crosses its surface twice:
    // 0.1 + (0.45 + 0.45) * filter.
    let blocker = "  - sphere: { center: [2.598076211353316, 0, -1.5], radius: 0.5 }\n    material: { color: [1, 0.5, 0.25], transparency: 0.5 }";
    let frame = render_yaml(&wall_scene("{ shininess: 1 }", LIGHT_AT_60, blocker, 5));
    assert_rgb(frame.pixel(1, 1), [0.55, 0.325, 0.2125], 1e-6);
}

#[test]
fn mirror_adds_what_it_reflects() {
    // The reflected ray goes back past the camera into the background.
    let frame = render_yaml(&wall_scene("{ reflective: 1 }", LIGHT_AT_EYE, "", 5));
    assert_rgb(frame.pixel(1, 1), [2.1, 2.2, 2.3], 1e-6);
    // With no bounces allowed the mirror shows only its local colour.
    let frame = render_yaml(&wall_scene("{ reflective: 1 }", LIGHT_AT_EYE, "", 0));
    assert_rgb(frame.pixel(1, 1), [1.9, 1.9, 1.9], 1e-6);
}

/// A slab of glass between the camera and the background, seen straight on.
fn glass_slab(fresnel: bool, max_depth: u32) -> String {
    format!(
        r#"
image: {{ width: 3, height: 3, max_depth: {max_depth} }}
background: [0.2, 0.3, 0.4]
camera: {{ position: [0, 0, -5], look_at: [0, 0, 0], fov: 10 }}
objects:
  - box: {{ min: [-2, -2, -0.5], max: [2, 2, 0.5] }}
    material: {{ ambient: 0, diffuse: 0, specular: 0, transparency: 1, reflective: 1, ior: 1.5, fresnel: {fresnel} }}
"#
    )
}

#[test]
fn glass_passes_the_background_straight_through() {
    // Without Fresnel both terms have full weight: the reflections of each face
    // go back out to the background (bg) and so does the transmitted ray.
    // Front face: bg (reflected) + back face; back face seen from inside: its
    // reflection hits the front face from inside at the depth limit (0) and its
    // transmission reaches bg. So 2 * bg at max_depth 2.
    let frame = render_yaml(&glass_slab(false, 2));
    assert_rgb(frame.pixel(1, 1), [0.4, 0.6, 0.8], 1e-6);
}

#[test]
fn fresnel_weights_reflection_and_refraction() {
    // At normal incidence R = ((1.5 - 1) / (1.5 + 1))^2 = 0.04 at both faces.
    // Front: 0.04 * bg + 0.96 * back; back: 0.04 * 0 (depth limit) + 0.96 * bg.
    let frame = render_yaml(&glass_slab(true, 2));
    let k = 0.04 + 0.96 * 0.96;
    assert_rgb(frame.pixel(1, 1), [0.2 * k, 0.3 * k, 0.4 * k], 1e-6);
}

#[test]
fn total_internal_reflection_drops_the_refracted_term() {
    // The camera sits inside a slab of glass and looks up at its top face. At 60°
    // from the face's normal (beyond the critical angle asin(1/1.5) = 41.8°) the
    // ray cannot leave, and with no reflective term nothing comes back.
    let scene = r#"
image: { width: 1, height: 1, max_depth: 1 }
background: 1
camera: { position: [0, 0, 0], look_at: [0, 1, 1.7320508075688772], fov: 1 }
objects:
  - box: { min: [-10, -10, -1], max: [10, 1, 10] }
    material: { ambient: 0, diffuse: 0, specular: 0, transparency: 1, ior: 1.5 }
"#;
    let frame = render_yaml(scene);
    assert_rgb(frame.pixel(0, 0), [0.0, 0.0, 0.0], 1e-6);
    // The same view at 30° from the face's normal does get out.
    let scene = scene.replace("[0, 1, 1.7320508075688772]", "[0, 1.7320508075688772, 1]");
    let frame = render_yaml(&scene);
    assert!(frame.pixel(0, 0)[0] > 0.9);
}

#[test]
fn smooth_meshes_are_lit_across_the_shadow_terminator() {
    // A smooth octahedron (vertex normals pointing out from its centre) lit
    // from a direction that the facets seen near the vertex (1, 0, 0) face
    // away from while their interpolated normals face it. A shadow ray from
    // the flat facet runs into the solid; from the point lifted to the
    // smooth surface it gets out, so those points are lit as their normals
    // say (ambient 0.1 + diffuse 0.9 n·l with the default material).
    let yaml = r#"
image: { width: 64, height: 64 }
camera: { position: [0, 0, -5], look_at: [0, 0, 0], fov: 30 }
lights: [ { directional: { direction: [-1, 1.2, -0.3] } } ]
objects:
  - mesh: { file: tests/data/octahedron.obj }
    material: { specular: 0 }
"#;
    let scene = common::scene(yaml);
    let frame = render_yaml(yaml);
    let to_light = strahl::math::DVec3::new(1.0, -1.2, 0.3).normalize();
    let (mut terminator, mut lit) = (0, 0);
    for ((x, y), _, hit) in common::pixel_hits(&scene, 64, 64) {
        let shading = hit.shading_normal.dot(to_light);
        if hit.normal.dot(to_light) >= 0.0 || shading < 0.3 {
            continue;
        }
        terminator += 1;
        let expected = 0.1 + 0.9 * shading;
        let got = f64::from(frame.pixel(x, y)[0]);
        lit += usize::from((got - expected).abs() < 1e-4);
    }
    assert!(
        terminator >= 20,
        "{terminator} pixels across the terminator"
    );
    assert!(
        lit * 10 >= terminator * 9,
        "{lit} of {terminator} terminator pixels lit"
    );
}

#[test]
fn shadow_rays_leaving_a_mesh_see_what_a_plain_search_sees() {
    // A bumpy terrain that shadows itself under a low light, drawn twice
    // (two instances of one mesh). Shadow rays leaving a triangle search its
    // mesh from beside that triangle; from the triangle, from another
    // pixel's triangle or with none, the light seen must be the same.
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("terrain.obj");
    let n = 40;
    let mut text = String::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, z) = (f64::from(i) / 4.0 - 5.0, f64::from(j) / 4.0 - 5.0);
            let y = 0.8 * (1.3 * x).sin() * (1.1 * z).cos();
            text += &format!("v {x} {y} {z}\n");
        }
    }
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i + 1;
            let (b, c) = (a + 1, a + n + 1);
            text += &format!("f {a} {c} {b}\nf {b} {c} {}\n", c + 1);
        }
    }
    std::fs::write(&obj, text).unwrap();
    let yaml = format!(
        r#"
image: {{ width: 48, height: 32 }}
camera: {{ position: [0, 7, -12], look_at: [0, 0, 0], fov: 60 }}
lights:
  - point: {{ position: [-20, 3, 2] }}
  - point: {{ position: [3, 12, -4] }}
objects:
  - mesh: {{ file: "{0}" }}
  - mesh: {{ file: "{0}" }}
    transform: [ {{ translate: [4, 0.5, 9] }} ]
"#,
        obj.display()
    );
    let scene = common::scene(&yaml);
    let lights = [
        strahl::math::DVec3::new(-20.0, 3.0, 2.0),
        strahl::math::DVec3::new(3.0, 12.0, -4.0),
    ];
    let (mut blocked, mut lit) = (0, 0);
    let mut previous = None;
    for ((x, y), ray, hit) in common::pixel_hits(&scene, 48, 32) {
        assert!(hit.face.is_some(), "a hit names its part");
        let up = if hit.normal.dot(ray.direction) < 0.0 {
            hit.normal
        } else {
            -hit.normal
        };
        let origin = hit.point + up * 1e-6;
        for light in lights {
            let shadow = strahl::math::Ray::new(origin, light - origin);
            let plain = scene.transmittance(&shadow, 1.0, None);
            for from in [hit.face, previous] {
                assert_eq!(
                    scene.transmittance(&shadow, 1.0, from),
                    plain,
                    "pixel ({x}, {y}), light {light}"
                );
            }
            if plain == strahl::math::Rgb::ZERO {
                blocked += 1;
            } else {
                lit += 1;
            }
        }
        previous = hit.face;
    }
    assert!(blocked > 50 && lit > 50, "{blocked} blocked, {lit} lit");
}
