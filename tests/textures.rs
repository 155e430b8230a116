//! Patterns and textures as the scene format defines them, checked through
//! rendered pixels against their definitions at chosen points.

use crate::common;

use common::{render_with, render_yaml, scene};
use strahl::image::AovSet;
use strahl::math::srgb_to_linear;

/// A top-down orthographic view of the floor y = 0 over x, z in [-w/2, w/2]
/// (`width` pixels across), lit by ambient light alone, so that each pixel is
/// the material's colour at the point under its centre.
fn floor_seen_from_above(color: &str, pixels: u32, w: f64, filter: bool) -> String {
    format!(
        "image: {{ width: {pixels}, height: {pixels}, filter_textures: {filter} }}
camera: {{ position: [0, 10, 0], look_at: [0, 0, 0], up: [0, 0, 1], projection: orthographic, view_height: {w} }}
ambient: 1
objects:
  - plane: {{ normal: [0, 1, 0], point: [0, 0, 0] }}
    material: {{ color: {color}, ambient: 1, diffuse: 0, specular: 0 }}
"
    )
}

/// The world point (x, z) under pixel (i, j) of that view. Looking down with
/// up = +z, the image's right is -x.
fn under(i: u32, j: u32, pixels: u32, w: f64) -> (f64, f64) {
    let s = w / f64::from(pixels);
    let x = -(-w / 2.0 + (f64::from(i) + 0.5) * s);
    let z = w / 2.0 - (f64::from(j) + 0.5) * s;
    (x, z)
}

#[test]
fn a_checker_floor_follows_its_definition() {
    let (pixels, w) = (40, 7.3);
    let frame = render_yaml(&floor_seen_from_above(
        "{ checker: [1, 0.25] }",
        pixels,
        w,
        false,
    ));
    for j in 0..pixels {
        for i in 0..pixels {
            let (x, z) = under(i, j, pixels, w);
            // The floor lies at y = 0 exactly: the nudge keeps it in the cubes above.
            let even = (x.floor() + z.floor()) as i64 % 2 == 0;
            let expected = if even { 1.0 } else { 0.25 };
            let got = f64::from(frame.pixel(i, j)[0]);
            assert!(
                (got - expected).abs() < 1e-6,
                "pixel {i},{j} at ({x}, {z}): {got}"
            );
        }
    }
}

#[test]
fn stripes_and_rings_follow_their_definitions() {
    let (pixels, w) = (32, 9.1);
    let stripes = render_yaml(&floor_seen_from_above(
        "{ stripes: [1, 0], axis: z }",
        pixels,
        w,
        false,
    ));
    let rings = render_yaml(&floor_seen_from_above(
        "{ rings: [1, 0] }",
        pixels,
        w,
        false,
    ));
    for j in 0..pixels {
        for i in 0..pixels {
            let (x, z) = under(i, j, pixels, w);
            let stripe = if z.floor() as i64 % 2 == 0 { 1.0 } else { 0.0 };
            assert_eq!(
                f64::from(stripes.pixel(i, j)[0]),
                stripe,
                "stripes at {x}, {z}"
            );
            let r = x.hypot(z);
            // Points within a hair of a ring's edge may fall either way.
            if (r - r.round()).abs() > 1e-3 {
                let ring = if r.floor() as i64 % 2 == 0 { 1.0 } else { 0.0 };
                assert_eq!(f64::from(rings.pixel(i, j)[0]), ring, "rings at {x}, {z}");
            }
        }
    }
}

#[test]
fn a_gradient_reads_its_colour_map() {
    let (pixels, w) = (50, 5.0);
    let map = "{ gradient: [1, 0, 0.5], map: [[0.2, [0, 0, 0]], [0.6, [1, 0.5, 0.25]]] }";
    let frame = render_yaml(&floor_seen_from_above(map, pixels, w, false));
    for j in (0..pixels).step_by(3) {
        for i in (0..pixels).step_by(3) {
            let (x, z) = under(i, j, pixels, w);
            let v = x + 0.5 * z;
            let f = v - v.floor();
            let share = ((f - 0.2) / 0.4).clamp(0.0, 1.0);
            let got = frame.pixel(i, j);
            common::assert_rgb(got, [share, 0.5 * share, 0.25 * share], 1e-5);
        }
    }
}

#[test]
fn a_pattern_moves_with_the_node_that_sets_it() {
    // The material is set on a group moved by 0.5 along x: the checker's
    // cubes move with it, for the plane below that inherits it.
    let (pixels, w) = (24, 6.0);
    let yaml = format!(
        "image: {{ width: {pixels}, height: {pixels}, filter_textures: false }}
camera: {{ position: [0, 10, 0], look_at: [0, 0, 0], up: [0, 0, 1], projection: orthographic, view_height: {w} }}
ambient: 1
objects:
  - group:
      - plane: {{ normal: [0, 1, 0], point: [0, 0, 0] }}
    transform: [{{ translate: [0.5, 0, 0] }}]
    material: {{ color: {{ checker: [1, 0] }}, ambient: 1, diffuse: 0, specular: 0 }}
"
    );
    let frame = render_yaml(&yaml);
    for j in 0..pixels {
        for i in 0..pixels {
            let (x, z) = under(i, j, pixels, w);
            let even = ((x - 0.5).floor() + z.floor()) as i64 % 2 == 0;
            assert_eq!(
                f64::from(frame.pixel(i, j)[0]),
                if even { 1.0 } else { 0.0 }
            );
        }
    }
}

#[test]
fn each_copy_of_a_define_carries_its_own_pattern() {
    // Two copies of a defined sphere whose own node sets a marble: seen
    // from above, the copies look alike (the pattern follows each), where
    // one marble over the world would differ between them.
    let yaml = "image: { width: 64, height: 32 }
camera: { position: [0, 10, 0], look_at: [0, 0, 0], up: [0, 0, 1], projection: orthographic, view_height: 4 }
ambient: 1
define:
  ball:
    sphere: { center: [0, 0, 0], radius: 0.9 }
    material: { color: { marble: {} , turbulence: 0.5 }, ambient: 1, diffuse: 0, specular: 0 }
objects:
  - instance: ball
    transform: [{ translate: [-2, 0, 0] }]
  - instance: ball
    transform: [{ translate: [2, 0, 0] }]
";
    let frame = render_yaml(yaml);
    let mut varied = false;
    for j in 0..32 {
        for i in 0..32 {
            let (a, b) = (frame.pixel(i, j), frame.pixel(i + 32, j));
            assert_eq!(a, b, "pixel {i},{j}");
            varied |= a != frame.pixel(16, 16);
        }
    }
    assert!(varied, "the marble shows");
}

/// The linear value of an 8-bit sRGB level.
fn level(v: u32) -> f64 {
    srgb_to_linear(f64::from(v) / 255.0)
}

/// texels.png: the texel in column i, row j (from the top) is
/// (40 + 60 i, 40 + 60 j, 200) in sRGB.
fn texel(i: u32, j: u32) -> [f64; 3] {
    [level(40 + 60 * i), level(40 + 60 * j), level(200)]
}

#[test]
fn a_planar_picture_reads_correctly_from_the_front() {
    // Seen from +z looking towards -z, the unit square carries the picture
    // upright: x to the right, its top row at y = 1.
    let pixels = 16;
    let yaml = format!(
        "image: {{ width: {pixels}, height: {pixels} }}
camera: {{ position: [0.5, 0.5, 5], look_at: [0.5, 0.5, 0], projection: orthographic, view_height: 1 }}
ambient: 1
objects:
  - plane: {{ normal: [0, 0, 1], point: [0, 0, 0] }}
    material: {{ color: {{ image: {{ file: tests/data/texels.png, filter: nearest }} }}, ambient: 1, diffuse: 0, specular: 0 }}
"
    );
    let frame = render_yaml(&yaml);
    for j in 0..pixels {
        for i in 0..pixels {
            common::assert_rgb(frame.pixel(i, j), texel(i / 4, j / 4), 1e-5);
        }
    }
}

#[test]
fn a_sphere_carries_the_picture_by_longitude_and_latitude() {
    // uv mapping on a sphere turned by θ about y: the point the camera on +z
    // sees has u = 0.5 - θ / 360°; at the height y = 0.3 its v is
    // 0.5 + asin(0.3) / π ≈ 0.597, in the texel row 1 from the top.
    let yaml = |turn: f64| {
        format!(
            "image: {{ width: 9, height: 9 }}
camera: {{ position: [0, 0.3, 5], look_at: [0, 0.3, 0], projection: orthographic, view_height: 0.01 }}
ambient: 1
objects:
  - sphere: {{ center: [0, 0, 0], radius: 1 }}
    transform: [{{ rotate: [0, {turn}, 0] }}]
    material: {{ color: {{ image: {{ file: tests/data/texels.png, mapping: uv, filter: nearest }} }}, ambient: 1, diffuse: 0, specular: 0 }}
"
        )
    };
    for (turn, column) in [(-110.0, 3), (-20.0, 2), (50.0, 1), (120.0, 0)] {
        let frame = render_yaml(&yaml(turn));
        common::assert_rgb(frame.pixel(4, 4), texel(column, 1), 1e-5);
    }
}

#[test]
fn each_face_of_a_box_carries_the_whole_picture_upright() {
    // uv mapping on a box: seen from outside, the front face (+z, seen from
    // +z) shows the picture as the planar mapping would, x to the right
    // and its top row at the top; every other face, seen from outside,
    // shows it the same way (the side facing +x with its u along -z).
    let pixels = 16;
    let yaml = |eye: &str, up: &str, shape: &str| {
        format!(
            "image: {{ width: {pixels}, height: {pixels} }}
camera: {{ position: {eye}, look_at: [0.5, 0.5, 0.5], up: {up}, projection: orthographic, view_height: 1 }}
ambient: 1
objects:
  - {shape}
    material: {{ color: {{ image: {{ file: tests/data/texels.png, mapping: uv, filter: nearest }} }}, ambient: 1, diffuse: 0, specular: 0 }}
"
        )
    };
    let cube = "box: { min: [0, 0, 0], max: [1, 1, 1] }";
    // The top and the bottom as a viewer on +z sees them looking down and
    // up; a floor and a wall at the unit square the same way.
    for (eye, up, shape) in [
        ("[0.5, 0.5, 5]", "[0, 1, 0]", cube),
        ("[5, 0.5, 0.5]", "[0, 1, 0]", cube),
        ("[-5, 0.5, 0.5]", "[0, 1, 0]", cube),
        ("[0.5, 0.5, -5]", "[0, 1, 0]", cube),
        ("[0.5, 5, 0.5]", "[0, 0, -1]", cube),
        ("[0.5, -5, 0.5]", "[0, 0, 1]", cube),
        (
            "[0.5, 5, 0.5]",
            "[0, 0, -1]",
            "plane: { normal: [0, 1, 0], point: [0, 0, 1] }",
        ),
        (
            "[0.5, 0.5, 5]",
            "[0, 1, 0]",
            "plane: { normal: [0, 0, 1], point: [0, 0, 0] }",
        ),
    ] {
        let frame = render_yaml(&yaml(eye, up, shape));
        for j in 0..pixels {
            for i in 0..pixels {
                common::assert_rgb(frame.pixel(i, j), texel(i / 4, j / 4), 1e-5);
            }
        }
    }
}

#[test]
fn a_picture_is_decoded_once_for_every_use() {
    let s = scene(
        "camera: { position: [0, 0, 5], look_at: [0, 0, 0] }
materials:
  a: { color: { image: { file: tests/data/texels.png } } }
  b: { color: { image: { file: tests/data/../data/texels.png } }, diffuse: 0.5 }
objects:
  - sphere: { center: [0, 0, 0], radius: 1 }
    material: a
  - sphere: { center: [3, 0, 0], radius: 1 }
    material: b
",
    );
    let image = |m: &strahl::Material| match &m.textures.as_ref().unwrap().color {
        Some(strahl::texture::Pattern {
            kind: strahl::texture::PatternKind::Image(map),
            ..
        }) => map.texture.clone(),
        _ => panic!("an image"),
    };
    let textured: Vec<_> = s
        .materials
        .iter()
        .filter(|m| m.textures.is_some())
        .collect();
    assert_eq!(textured.len(), 2);
    assert!(std::sync::Arc::ptr_eq(
        &image(textured[0]),
        &image(textured[1])
    ));
}

#[test]
fn emission_is_lit_by_nothing() {
    let yaml = "image: { width: 4, height: 4 }
camera: { position: [0, 0, 5], look_at: [0, 0, 0], fov: 10 }
ambient: 0
objects:
  - sphere: { center: [0, 0, 0], radius: 2 }
    material: { color: 1, emission: [0.5, 0.25, 0], specular: 0 }
";
    common::assert_rgb(render_yaml(yaml).pixel(2, 2), [0.5, 0.25, 0.0], 1e-6);
}

#[test]
fn a_checkered_transparency_casts_a_checkered_shadow() {
    // A thin pane above the floor, clear and opaque by turns: the floor
    // below it is lit where the pane is clear.
    let yaml = "image: { width: 32, height: 32, filter_textures: false }
camera: { position: [0, 10, 0], look_at: [0, 0, 0], up: [0, 0, 1], projection: orthographic, view_height: 3.9 }
ambient: 0
lights:
  - directional: { direction: [0, -1, 0], color: 1 }
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: { color: 1, ambient: 0, diffuse: 1, specular: 0 }
  - disk: { center: [0, 5, 0], radius: 100 }
    material: { color: 1, transparency: { checker: [1, 0] }, ambient: 0, diffuse: 0, specular: 0 }
";
    let frame = render_yaml(yaml);
    let (pixels, w) = (32, 3.9);
    for j in 0..pixels {
        for i in 0..pixels {
            let (x, z) = under(i, j, pixels, w);
            // Seen through the pane (weighted by its transparency too): lit
            // where its cube above is clear (checker value 1, even).
            let clear = ((x.floor() + 5.0 + z.floor()) as i64).rem_euclid(2) == 0;
            let got = f64::from(frame.pixel(i, j)[0]);
            assert_eq!(got > 0.5, clear, "pixel {i},{j} at ({x}, {z}): {got}");
        }
    }
}

#[test]
fn bumps_tilt_the_shading_normal_but_never_away_from_the_viewer() {
    let yaml = |amount: f64| {
        format!(
            "image: {{ width: 48, height: 32 }}
camera: {{ position: [0, 1, -4], look_at: [0, 0, 2], fov: 60 }}
lights:
  - point: {{ position: [2, 5, -3], color: 1 }}
objects:
  - plane: {{ normal: [0, 1, 0], point: [0, 0, 0] }}
    material: {{ color: 0.7, bump: {{ amount: {amount}, pattern: {{ noise: {{}}, transform: [{{ scale: 0.5 }}] }} }} }}
"
        )
    };
    let aovs = AovSet {
        normal: true,
        ..AovSet::default()
    };
    let flat = render_with(&yaml(0.0), 1, aovs);
    let bumped = render_with(&yaml(2.0), 1, aovs);
    let (flat_n, bumped_n) = (flat.normal.unwrap(), bumped.normal.unwrap());
    let s = scene(&yaml(2.0));
    let mut tilted = 0;
    for (k, (f, b)) in flat_n.iter().zip(&bumped_n).enumerate() {
        if *f == [0.0; 3] {
            continue; // the sky
        }
        assert_eq!(*f, [0.0, 1.0, 0.0]);
        tilted += usize::from((b[1] - 1.0).abs() > 1e-3);
        // Towards the camera: the view direction from the point.
        let (i, j) = ((k % 48) as u32, (k / 48) as u32);
        let ray = s
            .camera
            .ray(f64::from(i) + 0.5, f64::from(j) + 0.5, 48, 32)
            .unwrap();
        let n = strahl::math::DVec3::new(f64::from(b[0]), f64::from(b[1]), f64::from(b[2]));
        assert!(n.dot(-ray.direction) > 0.0, "pixel {i},{j} faces away: {n}");
    }
    assert!(tilted > 48 * 10, "the bumps tilt most normals: {tilted}");
}

#[test]
fn filtering_keeps_a_distant_checker_from_aliasing() {
    // A checkered floor to the horizon at one sample per pixel: filtered,
    // it is much closer to a finely supersampled reference than point
    // sampling is (which breaks into moiré).
    let yaml = |samples: u32, filter: bool| {
        format!(
            "image: {{ width: 80, height: 40, samples: {samples}, filter_textures: {filter} }}
camera: {{ position: [0, 1, 0], look_at: [0, 0.8, 10], fov: 40 }}
ambient: 1
objects:
  - plane: {{ normal: [0, 1, 0], point: [0, 0, 0] }}
    material: {{ color: {{ checker: [1, 0], transform: [{{ scale: 0.25 }}] }}, ambient: 1, diffuse: 0, specular: 0 }}
"
        )
    };
    let reference = render_yaml(&yaml(256, false));
    let error = |frame: &strahl::image::Frame| {
        frame
            .color
            .iter()
            .zip(&reference.color)
            .map(|(a, b)| f64::from((a[0] - b[0]).abs()))
            .sum::<f64>()
            / frame.color.len() as f64
    };
    let point = error(&render_yaml(&yaml(1, false)));
    let filtered = error(&render_yaml(&yaml(1, true)));
    assert!(
        filtered < 0.5 * point,
        "filtered error {filtered} against point sampling's {point}"
    );
}

#[test]
fn textured_pictures_are_the_same_on_any_number_of_threads() {
    let yaml = "image: { width: 40, height: 30, samples: 3 }
camera: { position: [0, 1, -4], look_at: [0, 0.5, 0] }
lights:
  - point: { position: [2, 5, -3], color: 1 }
objects:
  - plane: { normal: [0, 1, 0], point: [0, 0, 0] }
    material: { color: { checker: [1, { wood: {} }] } }
  - sphere: { center: [0, 0.7, 0], radius: 0.7 }
    material: { color: { image: { file: tests/data/texels.png, mapping: uv } }, bump: { amount: 0.3, pattern: { noise: {} } } }
";
    let one = render_with(yaml, 1, AovSet::default());
    let two = render_with(yaml, 2, AovSet::default());
    assert_eq!(one, two);
}
