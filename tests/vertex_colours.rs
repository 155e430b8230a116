//! Vertex colours of OBJ, PLY and glTF meshes: they tint the material's base
//! colour, interpolated across each triangle; files decode them by their
//! format's convention; meshes without them are drawn as ever; broken ones
//! are refused with the place.

use crate::common::strahl_in as strahl;
use base64::Engine as _;
use std::path::{Path, PathBuf};
use strahl::Scene;
use strahl::format;
use strahl::math::{DVec3, srgb_to_linear};
use strahl::models::{Smoothing, load_meshes};
use strahl::render::{RenderOptions, render};

/// The triangle every file holds, counter-clockwise seen from +z.
const CORNERS: [[f64; 3]; 3] = [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]];
/// Its corners' colours.
const RGB: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A scene that shows `model` (a file beside it) under ambient light only,
/// its material `material`'s colour seen as it is: no lights, `ambient: 1`.
fn scene_text(model: &str, color: [f64; 3]) -> String {
    format!(
        "image: {{ width: 24, height: 24 }}\n\
         camera: {{ position: [0, 0, 5], look_at: [0, 0, 0], projection: orthographic, \
         view_height: 2.4 }}\n\
         ambient: [1, 1, 1]\n\
         objects:\n  - mesh: {{ file: {model} }}\n    material: {{ color: {color:?}, ambient: 1, \
         diffuse: 0, specular: 0 }}\n"
    )
}

fn write_in(dir: &Path, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn compile(path: &Path) -> Scene {
    let graph = format::load(path).unwrap_or_else(|e| panic!("{e}"));
    Scene::new(graph).unwrap_or_else(|e| panic!("{e}"))
}

fn obj(colors: Option<[[f64; 3]; 3]>) -> String {
    let mut text = String::new();
    for (k, p) in CORNERS.iter().enumerate() {
        text += &format!("v {} {} {}", p[0], p[1], p[2]);
        if let Some(c) = colors {
            text += &format!(" {} {} {}", c[k][0], c[k][1], c[k][2]);
        }
        text += "\n";
    }
    text + "f 1 2 3\n"
}

/// An ASCII PLY whose colour channels are of type `kind` with the values
/// `colors`, as written.
fn ply(kind: &str, channels: &[&str], colors: &[[String; 3]; 3]) -> String {
    let mut text = "ply\nformat ascii 1.0\nelement vertex 3\n\
                    property float x\nproperty float y\nproperty float z\n"
        .to_owned();
    for c in channels {
        text += &format!("property {kind} {c}\n");
    }
    text += "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    for (k, p) in CORNERS.iter().enumerate() {
        text += &format!("{} {} {}", p[0], p[1], p[2]);
        for value in colors[k].iter().take(channels.len()) {
            text += &format!(" {value}");
        }
        text += "\n";
    }
    text + "3 0 1 2\n"
}

fn ply_bytes(colors: [[f64; 3]; 3]) -> [[String; 3]; 3] {
    colors.map(|c| c.map(|x| format!("{}", (x * 255.0).round() as u8)))
}

fn ply_floats(colors: [[f64; 3]; 3]) -> [[String; 3]; 3] {
    colors.map(|c| c.map(|x| format!("{x}")))
}

/// The colour accessor of a glTF file: its `type`, `componentType`,
/// whether normalized, and its bytes.
struct GltfColors {
    kind: &'static str,
    component: u32,
    normalized: bool,
    bytes: Vec<u8>,
}

fn float_colors(colors: [[f64; 3]; 3]) -> GltfColors {
    GltfColors {
        kind: "VEC3",
        component: 5126,
        normalized: false,
        bytes: colors
            .iter()
            .flatten()
            .flat_map(|&x| (x as f32).to_le_bytes())
            .collect(),
    }
}

/// RGBA in normalized unsigned bytes, the alpha 0 (which is not used).
fn byte_colors(colors: [[f64; 3]; 3]) -> GltfColors {
    GltfColors {
        kind: "VEC4",
        component: 5121,
        normalized: true,
        bytes: colors
            .iter()
            .flat_map(|c| [c[0], c[1], c[2], 0.0].map(|x| (x * 255.0).round() as u8))
            .collect(),
    }
}

fn gltf(colors: Option<&GltfColors>) -> String {
    let mut buffer: Vec<u8> = CORNERS
        .iter()
        .flatten()
        .flat_map(|&x| (x as f32).to_le_bytes())
        .collect();
    let mut attributes = r#""POSITION": 0"#.to_owned();
    let mut views = r#"{"buffer": 0, "byteOffset": 0, "byteLength": 36}"#.to_owned();
    let mut accessors = r#"{"bufferView": 0, "componentType": 5126, "count": 3,
        "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]}"#
        .to_owned();
    if let Some(c) = colors {
        attributes += r#", "COLOR_0": 1"#;
        views += &format!(
            r#", {{"buffer": 0, "byteOffset": 36, "byteLength": {}}}"#,
            c.bytes.len()
        );
        accessors += &format!(
            r#", {{"bufferView": 1, "componentType": {}, "normalized": {}, "count": 3,
            "type": "{}"}}"#,
            c.component, c.normalized, c.kind
        );
        buffer.extend(&c.bytes);
    }
    let data = base64::engine::general_purpose::STANDARD.encode(&buffer);
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
        "nodes": [{{"mesh": 0}}],
        "meshes": [{{"primitives": [{{"attributes": {{{attributes}}}}}]}}],
        "buffers": [{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{data}"}}],
        "bufferViews": [{views}],
        "accessors": [{accessors}]}}"#,
        buffer.len()
    )
}

/// The scene file that shows `model`, as `mesh` or `import` by its kind.
fn scene_for(dir: &Path, model: &str, color: [f64; 3]) -> PathBuf {
    let mut text = scene_text(model, color);
    if model.ends_with(".gltf") {
        text = text.replace("mesh: {", "import: {");
    }
    write_in(dir, "scene.yaml", text)
}

/// The barycentric weights of a point of the plane z = 0 in the triangle.
fn weights(p: DVec3) -> [f64; 3] {
    let [a, b, c] = CORNERS.map(DVec3::from_array);
    let area = |p: DVec3, q: DVec3, r: DVec3| (q - p).cross(r - p).z;
    let whole = area(a, b, c);
    [
        area(p, b, c) / whole,
        area(a, p, c) / whole,
        area(a, b, p) / whole,
    ]
}

/// Renders `scene` and checks every pixel the triangle covers against its
/// corners' colours `linear` (already decoded) mixed by the pixel's
/// weights there, times `tint`; returns the pixels' weights and colours.
fn check_mix(scene: &Scene, linear: [[f64; 3]; 3], tint: [f64; 3]) -> Vec<([f64; 3], [f32; 3])> {
    assert!(scene.reads_uv(), "hits carry the colours");
    let (w, h) = (scene.settings.width, scene.settings.height);
    let options = RenderOptions {
        threads: Some(1),
        ..RenderOptions::default()
    };
    let frame = render(scene, &options).unwrap().0;
    let mut seen = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let Some(ray) = scene
                .camera
                .ray(f64::from(x) + 0.5, f64::from(y) + 0.5, w, h)
            else {
                continue;
            };
            let Some(hit) = scene.intersect(&ray, f64::INFINITY) else {
                assert_eq!(frame.pixel(x, y), [0.0; 3], "background at {x}, {y}");
                continue;
            };
            let k = weights(hit.point);
            let expected =
                [0, 1, 2].map(|c| tint[c] * (0..3).map(|v| k[v] * linear[v][c]).sum::<f64>());
            let got = frame.pixel(x, y);
            for c in 0..3 {
                assert!(
                    (f64::from(got[c]) - expected[c]).abs() < 1e-4,
                    "pixel {x}, {y} (weights {k:?}): got {got:?}, expected {expected:?}"
                );
            }
            seen.push((k, got));
        }
    }
    seen
}

/// Near each corner the pixel is mostly that corner's colour; near the
/// centre all three mix.
fn check_corners_and_centre(seen: &[([f64; 3], [f32; 3])]) {
    for corner in 0..3 {
        let (_, nearest) = seen
            .iter()
            .max_by(|a, b| a.0[corner].total_cmp(&b.0[corner]))
            .unwrap();
        let others = (0..3).filter(|&c| c != corner).map(|c| nearest[c]);
        assert!(
            others.clone().all(|o| nearest[corner] > 4.0 * o),
            "corner {corner}: {nearest:?}"
        );
    }
    let (_, centre) = seen
        .iter()
        .max_by(|a, b| {
            let least = |k: &[f64; 3]| k[0].min(k[1]).min(k[2]);
            least(&a.0).total_cmp(&least(&b.0))
        })
        .unwrap();
    assert!(centre.iter().all(|&c| c > 0.2), "centre: {centre:?}");
}

#[test]
fn each_format_tints_a_triangle_by_its_corners_colours() {
    let dir = tempfile::tempdir().unwrap();
    let files = [
        ("tri.obj", obj(Some(RGB))),
        (
            "bytes.ply",
            ply("uchar", &["red", "green", "blue"], &ply_bytes(RGB)),
        ),
        (
            "floats.ply",
            ply("float", &["red", "green", "blue"], &ply_floats(RGB)),
        ),
        ("floats.gltf", gltf(Some(&float_colors(RGB)))),
        ("bytes.gltf", gltf(Some(&byte_colors(RGB)))),
    ];
    for (name, text) in files {
        write_in(dir.path(), name, text);
        let scene = compile(&scene_for(dir.path(), name, [1.0; 3]));
        // Pure primaries decode to themselves in every encoding.
        let seen = check_mix(&scene, RGB, [1.0; 3]);
        assert!(seen.len() > 100, "{name}: {} pixels", seen.len());
        check_corners_and_centre(&seen);
    }
}

#[test]
fn vertex_colours_multiply_the_materials_colour() {
    let dir = tempfile::tempdir().unwrap();
    write_in(dir.path(), "tri.obj", obj(Some(RGB)));
    let tint = [0.5, 0.25, 1.0];
    let scene = compile(&scene_for(dir.path(), "tri.obj", tint));
    check_mix(&scene, RGB, tint);
}

#[test]
fn each_format_decodes_its_colours_by_its_convention() {
    // A mid grey at every corner: sRGB-encoded in OBJ and PLY (as exporters
    // write the colours seen on screen), linear in glTF (its specification).
    let grey = [[0.5; 3]; 3];
    let srgb_byte = srgb_to_linear(128.0 / 255.0);
    let cases = [
        ("grey.obj", obj(Some(grey)), srgb_to_linear(0.5)),
        (
            "grey.ply",
            ply("float", &["red", "green", "blue"], &ply_floats(grey)),
            srgb_to_linear(0.5),
        ),
        (
            "bytes.ply",
            ply("uchar", &["red", "green", "blue"], &ply_bytes(grey)),
            srgb_byte,
        ),
        (
            "shorts.ply",
            ply(
                "ushort",
                &["red", "green", "blue"],
                &grey.map(|c| c.map(|_| "32768".to_owned())),
            ),
            srgb_to_linear(32768.0 / 65535.0),
        ),
        ("grey.gltf", gltf(Some(&float_colors(grey))), 0.5),
        ("bytes.gltf", gltf(Some(&byte_colors(grey))), 128.0 / 255.0),
        // Out of range: held at 1.
        ("bright.gltf", gltf(Some(&float_colors([[2.0; 3]; 3]))), 1.0),
        ("bright.obj", obj(Some([[2.0; 3]; 3])), 1.0),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (name, text, linear) in cases {
        write_in(dir.path(), name, text);
        let scene = compile(&scene_for(dir.path(), name, [1.0; 3]));
        let seen = check_mix(&scene, [[linear; 3]; 3], [1.0; 3]);
        assert!(!seen.is_empty(), "{name}");
    }
}

#[test]
fn a_mesh_without_colours_is_drawn_in_its_materials_colour_at_no_cost() {
    let dir = tempfile::tempdir().unwrap();
    let files = [
        ("plain.obj", obj(None)),
        ("plain.ply", ply("uchar", &[], &ply_bytes(RGB))),
        ("plain.gltf", gltf(None)),
    ];
    let color = [0.2, 0.4, 0.6];
    for (name, text) in files {
        write_in(dir.path(), name, text);
        let scene = compile(&scene_for(dir.path(), name, color));
        // No colours: hits carry no coordinates, as before.
        assert!(!scene.reads_uv(), "{name}");
        let frame = render(&scene, &RenderOptions::default()).unwrap().0;
        let centre = frame.pixel(12, 14);
        for c in 0..3 {
            assert_eq!(f64::from(centre[c]), f64::from(color[c] as f32), "{name}");
        }
        let mesh = &load_meshes(&dir.path().join(name), Smoothing::AUTO);
        if let Ok(file) = mesh {
            assert!(file.meshes.iter().all(|m| !m.mesh.has_colors()), "{name}");
        }
    }
}

#[test]
fn auto_smooth_copies_colours_to_the_vertices_it_splits() {
    // A cube of coloured corners: auto smooth splits each corner into one
    // vertex per face, each keeping its corner's colour.
    let mut text = String::new();
    for i in 0..8 {
        let p = [i & 1, (i >> 1) & 1, (i >> 2) & 1].map(f64::from);
        text += &format!("v {} {} {} {} {} {}\n", p[0], p[1], p[2], p[0], p[1], p[2]);
    }
    for q in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        text += &format!("f {} {} {} {}\n", q[0], q[1], q[2], q[3]);
    }
    let dir = tempfile::tempdir().unwrap();
    let path = write_in(dir.path(), "cube.obj", text);
    let file = load_meshes(&path, Smoothing::AUTO).unwrap();
    let mesh = &file.meshes[0].mesh;
    let colors = mesh.colors().expect("the colours survive auto smooth");
    assert!(mesh.vertices().len() > 8, "corners split");
    assert_eq!(colors.len(), mesh.vertices().len());
    for (p, c) in mesh.vertices().iter().zip(colors) {
        // Each corner's colour is its position (0 and 1 decode to themselves).
        assert_eq!(c.map(f64::from), p.to_array(), "at {p}");
    }
}

#[test]
fn the_binary_renders_vertex_colours() {
    let dir = tempfile::tempdir().unwrap();
    write_in(
        dir.path(),
        "tri.ply",
        ply("uchar", &["red", "green", "blue"], &ply_bytes(RGB)),
    );
    scene_for(dir.path(), "tri.ply", [1.0; 3]);
    let out = strahl(dir.path(), &["render", "scene.yaml", "-o", "out.png"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let picture = image::open(dir.path().join("out.png")).unwrap().to_rgb8();
    // The corners (the camera looks down -z, x to the right, y up) and the
    // centre of the triangle.
    let at = |x: f64, y: f64| {
        let (px, py) = ((x + 1.2) / 2.4 * 24.0, (1.2 - y) / 2.4 * 24.0);
        picture.get_pixel(px as u32, py as u32).0
    };
    let [r, g, b] = [at(-0.85, -0.9), at(0.85, -0.9), at(0.0, 0.8)];
    assert!(r[0] > 200 && r[1] < 100 && r[2] < 100, "red corner {r:?}");
    assert!(g[1] > 200 && g[0] < 100 && g[2] < 100, "green corner {g:?}");
    assert!(b[2] > 200 && b[0] < 100 && b[1] < 100, "blue corner {b:?}");
    let centre = at(0.0, -1.0 / 3.0);
    assert!(
        centre.iter().all(|&c| c > 100 && c < 220),
        "centre {centre:?}"
    );
}

/// The error of rendering a scene of `model` (written as `text`), from the
/// binary; it must fail.
fn refused(name: &str, text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    write_in(dir.path(), name, text);
    scene_for(dir.path(), name, [1.0; 3]);
    let out = strahl(dir.path(), &["check", "scene.yaml"]);
    assert!(!out.status.success(), "{name} was accepted");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn broken_colours_are_refused_with_their_place() {
    let e = refused("rg.ply", &ply("uchar", &["red", "green"], &ply_bytes(RGB)));
    assert!(
        e.contains(
            "rg.ply: element vertex: has vertex colour property `red`, `green` but no `blue`"
        ),
        "{e}"
    );
    let e = refused(
        "ints.ply",
        &ply("int", &["red", "green", "blue"], &ply_bytes(RGB)),
    );
    assert!(
        e.contains("gives vertex colour property `red` the type int"),
        "{e}"
    );
    let scalar = GltfColors {
        kind: "SCALAR",
        component: 5126,
        normalized: false,
        bytes: vec![0; 12],
    };
    let e = refused("scalar.gltf", &gltf(Some(&scalar)));
    assert!(
        e.contains("mesh 0 primitive 0: accessor 1 (COLOR_0) holds Scalar F32 values"),
        "{e}"
    );
    let raw_bytes = GltfColors {
        normalized: false,
        ..byte_colors(RGB)
    };
    let e = refused("raw.gltf", &gltf(Some(&raw_bytes)));
    assert!(e.contains("(COLOR_0) holds Vec4 U8 values"), "{e}");
    let mixed = obj(Some(RGB)).replacen(" 1 0 0\n", "\n", 1);
    let e = refused("mixed.obj", &mixed);
    assert!(
        e.contains(
            "mixed.obj: line 2: this vertex has a colour but the first (line 1) has no colour"
        ),
        "{e}"
    );
    // Only the first coloured: tobj's own failure is explained the same way.
    let first_only = obj(Some(RGB))
        .replacen(" 0 1 0\n", "\n", 1)
        .replacen(" 0 0 1\n", "\n", 1);
    let e = refused("first.obj", &first_only);
    assert!(
        e.contains(
            "first.obj: line 2: this vertex has no colour but the first (line 1) has a colour"
        ),
        "{e}"
    );
    let e = refused(
        "word.obj",
        &obj(Some(RGB)).replacen(" 0 1 0\n", " 0 one 0\n", 1),
    );
    assert!(
        e.contains("word.obj: line 2: a vertex colour needs three finite numbers"),
        "{e}"
    );
}
