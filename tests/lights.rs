//! Light and lens as the scene format defines them, checked through rendered
//! pixels against the formulas and the geometry: the spot's profile, an area
//! light against its point lights and its penumbra against the shadow's
//! geometry, the thin lens's blur circle, the panoramas' directions, Beer–
//! Lambert absorption, fog and adaptive sampling.

use crate::common;

use common::{render_with, render_yaml, scene};
use strahl::image::{AovSet, Frame};
use strahl::math::{DVec3, Ray};
use strahl::render::{RenderOptions, RenderStats, render};

fn render_stats(yaml: &str, threads: usize) -> (Frame, RenderStats) {
    let options = RenderOptions {
        threads: Some(threads),
        ..RenderOptions::default()
    };
    render(&scene(yaml), &options).unwrap()
}

/// Where the ray meets the plane y = 0.
fn on_floor(ray: &Ray) -> DVec3 {
    ray.origin + (ray.origin.y / -ray.direction.y) * ray.direction
}

#[test]
fn a_spot_lights_the_floor_as_its_profile_says() {
    let (px, w) = (81u32, 8.0);
    let yaml = format!(
        "image: {{ width: {px}, height: {px} }}
camera: {{ position: [0, 10, 0], look_at: [0, 0, 0], up: [0, 0, 1], projection: orthographic, view_height: {w} }}
lights:
  - spot: {{ position: [0, 4, 0], look_at: [0, 0, 0], radius: 20, falloff: 35, tightness: 3 }}
objects:
  - plane: {{ normal: [0, 1, 0], point: [0, 0, 0] }}
    material: {{ ambient: 0, diffuse: 1, specular: 0 }}
"
    );
    let s = scene(&yaml);
    let frame = render_yaml(&yaml);
    let light = DVec3::new(0.0, 4.0, 0.0);
    let (cos_r, cos_f) = (20f64.to_radians().cos(), 35f64.to_radians().cos());
    let mut regions = [0; 3];
    let j = px / 2;
    for i in 0..px {
        let ray = s
            .camera
            .ray(f64::from(i) + 0.5, f64::from(j) + 0.5, px, px)
            .unwrap();
        let p = on_floor(&ray);
        // The angle from the axis (straight down), and the floor's n·l.
        let cos = (p - light).normalize().dot(DVec3::NEG_Y);
        let n_dot_l = (light - p).normalize().y;
        let edge = if cos >= cos_r {
            regions[0] += 1;
            1.0
        } else if cos <= cos_f {
            regions[2] += 1;
            0.0
        } else {
            regions[1] += 1;
            let t = (cos - cos_f) / (cos_r - cos_f);
            t * t * (3.0 - 2.0 * t)
        };
        let want = edge * cos.powi(3) * n_dot_l;
        let got = f64::from(frame.color[(j * px + i) as usize][0]);
        assert!((got - want).abs() < 1e-6, "pixel {i}: {got}, want {want}");
    }
    assert!(regions.iter().all(|n| *n >= 8), "{regions:?}");
}

#[test]
fn fade_divides_the_light_as_povray_does() {
    // A point light 2 above the floor, fading from distance 1 with power 2:
    // under it, 2 / (1 + 2²) of the unfaded light.
    let yaml = |fade: &str| {
        format!(
            "image: {{ width: 1, height: 1 }}
camera: {{ position: [0, 10, 0], look_at: [0, 0, 0], up: [0, 0, 1], projection: orthographic, view_height: 0.01 }}
lights: [ {{ point: {{ position: [0, 2, 0]{fade} }} }} ]
objects:
  - plane: {{ normal: [0, 1, 0], point: [0, 0, 0] }}
    material: {{ ambient: 0, diffuse: 1, specular: 0 }}
"
        )
    };
    let plain = render_yaml(&yaml("")).color[0][0];
    let faded = render_yaml(&yaml(", fade: { distance: 1, power: 2 }")).color[0][0];
    assert!((plain - 1.0).abs() < 1e-6);
    assert!((faded - 0.4).abs() < 1e-6, "{faded}");
}

/// A floor, a sphere and a box under `light`, seen in perspective with some
/// specular, for comparing lights.
fn lit_scene(lights: &str) -> String {
    format!(
        "image: {{ width: 48, height: 36 }}
camera: {{ position: [0, 3, -6], look_at: [0, 0.5, 0], fov: 55 }}
lights:
{lights}
objects:
  - plane: {{ normal: [0, 1, 0], point: [0, 0, 0] }}
    material: {{ color: [0.8, 0.7, 0.6], ambient: 0.05, specular: 0.3, shininess: 20 }}
  - sphere: {{ center: [0, 1, 0], radius: 0.8 }}
    material: {{ color: [0.2, 0.4, 0.9], specular: 0.8, shininess: 60 }}
  - box: {{ min: [1.2, 0, -0.5], max: [2, 0.6, 0.3] }}
"
    )
}

#[test]
fn an_area_light_without_jitter_is_its_point_lights() {
    let (position, u, v) = (
        DVec3::new(0.3, 4.0, -0.2),
        DVec3::new(2.0, 0.0, 0.5),
        DVec3::new(0.0, 0.3, 1.5),
    );
    let (n, m) = (3u32, 2u32);
    let color = [0.9, 0.8, 0.7];
    let area = lit_scene(&format!(
        "  - area: {{ position: [{}, {}, {}], u: [{}, {}, {}], v: [{}, {}, {}], samples: [{n}, {m}], jitter: false, color: [{}, {}, {}] }}",
        position.x,
        position.y,
        position.z,
        u.x,
        u.y,
        u.z,
        v.x,
        v.y,
        v.z,
        color[0],
        color[1],
        color[2]
    ));
    // Each cell's light at the cell's centre, with the light's colour over
    // n·m, in the order the cells are summed (row by row along u).
    let share = 1.0 / f64::from(n * m);
    let mut points = String::new();
    for j in 0..m {
        for i in 0..n {
            let a = (f64::from(i) + 0.5) / f64::from(n) - 0.5;
            let b = (f64::from(j) + 0.5) / f64::from(m) - 0.5;
            let p = position + a * u + b * v;
            points.push_str(&format!(
                "  - point: {{ position: [{:?}, {:?}, {:?}], color: [{:?}, {:?}, {:?}] }}\n",
                p.x,
                p.y,
                p.z,
                color[0] * share,
                color[1] * share,
                color[2] * share
            ));
        }
    }
    let a = render_yaml(&area);
    let b = render_yaml(&lit_scene(&points));
    assert_eq!(a.color, b.color, "the area light differs from its cells");
    // Jittered, the light is still a mean of the same cells: close, not equal.
    let jittered = render_yaml(&area.replace("jitter: false", "jitter: true"));
    assert_ne!(jittered.color, a.color);
}

/// The x at which the line from the light point (a, h) tangent to the
/// right of the circle of radius `r` about (0, c) meets the floor y = 0.
fn shadow_edge(a: f64, h: f64, c: f64, r: f64) -> f64 {
    let d = DVec3::new(-a, c - h, 0.0);
    let turn = (r / d.length()).asin();
    // Of the two tangents, the one whose floor point lies further right.
    [turn, -turn]
        .iter()
        .map(|t| {
            let (s, k) = t.sin_cos();
            let dir = DVec3::new(d.x * k - d.y * s, d.x * s + d.y * k, 0.0);
            a + dir.x * (h / -dir.y)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn an_area_lights_penumbra_has_the_width_the_geometry_gives() {
    // A light 0.4 wide (along x, thin along z) at height 6 over a sphere of
    // radius 0.5 at height 1.5: along the floor's x axis the shadow is full
    // up to the edge cast from the light's right end, partial between, and
    // gone beyond the edge cast from its left end.
    let (w, h, c, r) = (0.4, 6.0, 1.5, 0.5);
    let pixels = 400u32;
    let view = |sphere: &str| {
        format!(
            "image: {{ width: {pixels}, height: 1 }}
camera: {{ position: [0.5, 10, 0], look_at: [0.5, 0, 0], up: [0, 0, 1], projection: orthographic, view_height: 0.0025 }}
lights:
  - area: {{ position: [0, {h}, 0], u: [{w}, 0, 0], v: [0, 0, 0.0001], samples: [16, 1] }}
objects:
  - plane: {{ normal: [0, 1, 0], point: [0, 0, 0] }}
    material: {{ ambient: 0, diffuse: 1, specular: 0 }}
{sphere}"
        )
    };
    let shadowed = view(&format!(
        "  - sphere: {{ center: [0, {c}, 0], radius: {r} }}\n"
    ));
    let s = scene(&shadowed);
    let with = render_yaml(&shadowed);
    let without = render_yaml(&view(""));
    let (inner, outer) = (
        shadow_edge(w / 2.0, h, c, r),
        shadow_edge(-w / 2.0, h, c, r),
    );
    assert!(inner > r && outer - inner > 0.1, "{inner} {outer}");
    let pixel = 1.0 / f64::from(pixels);
    // Each cell's light lies somewhere in its cell: the edges of what the
    // drawn points cast lie within a cell's shadow of the light's own.
    let margin = 1.5 * pixel + w / 16.0 * c / (h - c);
    let mut seen = [0; 3];
    for i in 0..pixels {
        let ray = s.camera.ray(f64::from(i) + 0.5, 0.5, pixels, 1).unwrap();
        let x = on_floor(&ray).x;
        if x <= r + pixel {
            continue; // under the sphere, seen from above
        }
        let (got, lit) = (with.color[i as usize][0], without.color[i as usize][0]);
        if x < inner - 1.5 * pixel {
            assert_eq!(got, 0.0, "x {x}: in the umbra");
            seen[0] += 1;
        } else if x > outer + 1.5 * pixel {
            // The same jittered cells as without the sphere, all seen.
            assert_eq!(got, lit, "x {x}: beyond the penumbra");
            seen[2] += 1;
        } else if x > inner + margin && x < outer - margin {
            assert!(
                got > 0.0 && got < lit,
                "x {x}: {got} of {lit} in the penumbra"
            );
            seen[1] += 1;
        }
    }
    assert!(seen.iter().all(|n| *n > 20), "{seen:?}");
}

/// How many pixels of the middle row of `frame` are lit at all.
fn lit_width(frame: &Frame) -> usize {
    let y = frame.height as usize / 2;
    let row = &frame.color[y * frame.width as usize..][..frame.width as usize];
    row.iter().filter(|c| c[0] > 0.0).count()
}

#[test]
fn the_lens_blurs_what_is_off_focus_by_the_thin_lens_circle() {
    // A glowing ball of radius 0.1 on the axis at distance z, through a lens
    // of aperture 0.5 focused at 10: off focus, its image widens by the blur
    // circle A |z - f| / z (on the plane of focus); at the focus, not at all.
    let (aperture, focus, fov) = (0.5, 10.0, 30.0f64);
    let pixels = 101u32;
    let frame = |z: f64, lens: bool| {
        let lens = if lens {
            format!(", aperture: {aperture}, focal_distance: {focus}")
        } else {
            String::new()
        };
        render_yaml(&format!(
            "image: {{ width: {pixels}, height: {pixels}, samples: 256 }}
camera: {{ position: [0, 0, 0], look_at: [0, 0, 1], fov: {fov}{lens} }}
objects:
  - sphere: {{ center: [0, 0, {z}], radius: 0.1 }}
    material: {{ ambient: 0, diffuse: 0, specular: 0, emission: 1 }}
"
        ))
    };
    // Pixels per world unit on the plane of focus.
    let scale = f64::from(pixels) / (2.0 * focus * (fov.to_radians() / 2.0).tan());
    let z = 5.0;
    let blur = aperture * (z - focus).abs() / z * scale;
    let (sharp, blurred) = (lit_width(&frame(z, false)), lit_width(&frame(z, true)));
    let widened = blurred as f64 - sharp as f64;
    assert!(
        (widened - blur).abs() <= 2.0,
        "widened by {widened} px, the thin lens gives {blur:.2}"
    );
    let (sharp, focused) = (
        lit_width(&frame(focus, false)),
        lit_width(&frame(focus, true)),
    );
    assert!(sharp.abs_diff(focused) <= 1, "{sharp} {focused}");
}

#[test]
fn panoramas_see_every_direction_and_their_outputs_follow() {
    // From the centre of a ball of radius 5 every direction meets it at 5.
    let inside = |camera: &str, w: u32, h: u32| {
        render_with(
            &format!(
                "image: {{ width: {w}, height: {h} }}
camera: {{ position: [0, 0, 0], look_at: [0, 0, 1], {camera} }}
ambient: 1
objects:
  - sphere: {{ center: [0, 0, 0], radius: 5 }}
    material: {{ ambient: 1, diffuse: 0, specular: 0 }}
"
            ),
            1,
            AovSet::parse("depth,normal").unwrap(),
        )
    };
    let equirect = inside("projection: equirectangular", 32, 16);
    let depth = equirect.depth.as_ref().unwrap();
    assert!(depth.iter().all(|d| (d - 5.0).abs() < 1e-5), "{depth:?}");
    assert!(equirect.color.iter().all(|c| (c[0] - 1.0).abs() < 1e-6));
    // Normals face the camera: at the centre pixel, towards -z.
    let n = equirect.normal.as_ref().unwrap()[8 * 32 + 16];
    assert!((n[2] + 1.0).abs() < 0.05, "{n:?}");
    // A full-turn fisheye on a square picture: its corners lie beyond the
    // sphere of directions and see nothing, with no depth.
    let fisheye = inside("projection: fisheye, fov: 360", 16, 16);
    let depth = fisheye.depth.as_ref().unwrap();
    assert!(depth[0].is_infinite() && fisheye.color[0] == [0.0; 3]);
    assert!((depth[8 * 16 + 8] - 5.0).abs() < 1e-5);
    let seen = depth.iter().filter(|d| d.is_finite()).count();
    // The circle inscribed in the square: π/4 of its pixels.
    assert!(
        (seen as f64 / 256.0 - std::f64::consts::FRAC_PI_4).abs() < 0.05,
        "{seen}"
    );
}

/// An orthographic view along +z of a white background through `objects`.
fn through(objects: &str, extra: &str) -> Frame {
    render_yaml(&format!(
        "image: {{ width: 3, height: 3 }}
camera: {{ position: [0, 0, -10], look_at: [0, 0, 0], projection: orthographic, view_height: 1 }}
background: [1, 1, 1]
{extra}
materials:
  clear: {{ ambient: 0, diffuse: 0, specular: 0, transparency: 1, ior: 1 }}
objects:
{objects}"
    ))
}

fn assert_close(got: [f32; 3], want: [f64; 3], what: &str) {
    for k in 0..3 {
        assert!(
            (f64::from(got[k]) - want[k]).abs() < 1e-6,
            "{what}: channel {k}: {got:?}, want {want:?}"
        );
    }
}

#[test]
fn a_slab_absorbs_as_beer_and_lambert_say() {
    let a: [f64; 3] = [0.1, 0.5, 2.0];
    let d = 1.5;
    let frame = through(
        &format!(
            "  - box: {{ min: [-2, -2, 0], max: [2, 2, {d}] }}
    material: {{ ambient: 0, diffuse: 0, specular: 0, transparency: 1, ior: 1, absorption: [{}, {}, {}] }}
",
            a[0], a[1], a[2]
        ),
        "",
    );
    assert_close(frame.color[4], a.map(|a| (-a * d).exp()), "camera ray");
    // Glass in water: each takes its own along its own stretch.
    let (water, glass): ([f64; 3], [f64; 3]) = ([0.2, 0.1, 0.05], [0.5, 1.0, 1.5]);
    let nested = through(
        &format!(
            "  - box: {{ min: [-2, -2, 0], max: [2, 2, 4] }}
    material: {{ ambient: 0, diffuse: 0, specular: 0, transparency: 1, ior: 1, absorption: {water:?} }}
  - box: {{ min: [-1, -1, 1], max: [1, 1, 2] }}
    material: {{ ambient: 0, diffuse: 0, specular: 0, transparency: 1, ior: 1, absorption: {glass:?} }}
"
        ),
        "",
    );
    let want = [0, 1, 2].map(|k| (-water[k] * 3.0 - glass[k] * 1.0).exp());
    assert_close(nested.color[4], want, "glass in water");
}

#[test]
fn shadow_rays_are_absorbed_by_what_they_cross() {
    // A floor seen from above, lit by a light travelling along (1, -1, 0);
    // the shadow rays cross a slab x in [-3 - d, -3] over d √2, the camera
    // rays miss it.
    let d = 0.8;
    let a: [f64; 3] = [0.3, 0.6, 1.2];
    let view = |slab: &str| {
        format!(
            "image: {{ width: 5, height: 5 }}
camera: {{ position: [0, 10, 0], look_at: [0, 0, 0], up: [0, 0, 1], projection: orthographic, view_height: 2 }}
lights: [ {{ directional: {{ direction: [1, -1, 0] }} }} ]
objects:
  - plane: {{ normal: [0, 1, 0], point: [0, 0, 0] }}
    material: {{ ambient: 0, diffuse: 1, specular: 0 }}
{slab}"
        )
    };
    let slab = format!(
        "  - box: {{ min: [{}, 0.5, -20], max: [-3, 20, 20] }}
    material: {{ ambient: 0, diffuse: 0, specular: 0, transparency: 1, ior: 1.3, absorption: {a:?} }}
",
        -3.0 - d
    );
    let lit = render_yaml(&view(""));
    let shadowed = render_yaml(&view(&slab));
    let n_dot_l = std::f64::consts::FRAC_1_SQRT_2;
    assert_close(lit.color[12], [n_dot_l; 3], "unshadowed");
    let want = a.map(|a| n_dot_l * (-a * d * std::f64::consts::SQRT_2).exp());
    assert_close(shadowed.color[12], want, "through the slab");
}

#[test]
fn fog_fades_to_its_colour_with_distance() {
    // A wall at distance 6 (ambient colour 0.8) and sky beside it.
    let frame = render_yaml(
        "image: { width: 4, height: 1 }
camera: { position: [0, 0, -6], look_at: [0, 0, 0], projection: orthographic, view_height: 1 }
fog: { color: [0.5, 0.6, 0.7], distance: 4 }
background: [0, 0, 1]
ambient: 1
objects:
  - box: { min: [-2, -1, 0], max: [0, 1, 1] }
    material: { color: 0.8, ambient: 1, diffuse: 0, specular: 0 }
",
    );
    let kept = (-6.0f64 / 4.0).exp();
    let fog = [0.5, 0.6, 0.7];
    // The image's left is +x: the wall covers the right half.
    assert_close(
        frame.color[3],
        fog.map(|f| 0.8 * kept + f * (1.0 - kept)),
        "wall",
    );
    assert_close(frame.color[0], fog, "sky");
}

#[test]
fn adaptive_sampling_spends_samples_where_they_disagree() {
    let yaml = |adaptive: &str| {
        format!(
            "image: {{ width: 40, height: 30, samples: 16{adaptive} }}
camera: {{ position: [0, 3, -6], look_at: [0, 0.5, 0], fov: 55 }}
lights: [ {{ point: {{ position: [-3, 6, -4] }} }} ]
objects:
  - sphere: {{ center: [0, 1, 0], radius: 1 }}
"
        )
    };
    let fixed = render_stats(&yaml(""), 1);
    let (frame, stats) = render_stats(&yaml(", adaptive: { threshold: 0.02, min: 4 }"), 1);
    let pixels = 40 * 30;
    assert_eq!(fixed.1.rays.samples, 16 * pixels);
    // The black sky takes 4, the sphere's edge 16: somewhere between.
    let mean = stats.rays.samples as f64 / pixels as f64;
    assert!(mean > 4.0 && mean < 10.0, "{mean}");
    // Flat sky: exactly the fixed picture's (black); the whole picture close.
    assert_eq!(frame.color[0], [0.0; 3]);
    let worst = frame
        .color
        .iter()
        .zip(&fixed.0.color)
        .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
        .fold(0.0, f32::max);
    assert!(worst < 0.1, "{worst}");
    // A pixel's samples depend on its own: the same for any thread count.
    let (two, _) = render_stats(&yaml(", adaptive: { threshold: 0.02, min: 4 }"), 2);
    assert_eq!(frame.color, two.color);
    // A threshold of 0 takes every sample.
    let (_, all) = render_stats(&yaml(", adaptive: { threshold: 0, min: 4 }"), 1);
    assert_eq!(all.rays.samples, 16 * pixels);
}

#[test]
fn soft_shadows_and_lenses_are_the_same_for_any_thread_count() {
    let yaml =
        lit_scene("  - area: { position: [0, 4, 0], u: [2, 0, 0], v: [0, 0, 2], samples: [3, 3] }")
            .replace("fov: 55", "fov: 55, aperture: 0.3")
            .replace("height: 36", "height: 36, samples: 4");
    let one = render_with(&yaml, 1, AovSet::default());
    let two = render_with(&yaml, 2, AovSet::default());
    assert_eq!(one.color, two.color);
}
