//! How models look by default: meshes without normals smoothed by a crease
//! angle, glTF's rough metals lit, a material on an instance replacing its
//! define's file materials, and model warnings said once.

use crate::common::strahl_in as strahl;
use std::collections::HashMap;
use std::path::Path;
use strahl::geometry::{Mesh, crease_normals};
use strahl::math::DVec3;
use strahl::models::{Smoothing, load_gltf, load_meshes};

/// An OBJ of the given vertices and triangles (counted from 0), no normals.
fn obj(vertices: &[DVec3], triangles: &[[u32; 3]]) -> String {
    let mut text = String::new();
    for v in vertices {
        text += &format!("v {} {} {}\n", v.x, v.y, v.z);
    }
    for t in triangles {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    text
}

/// A UV sphere of radius 1: `segments` around, `rings` from pole to pole.
fn uv_sphere(segments: u32, rings: u32) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut v = vec![DVec3::Y, -DVec3::Y];
    for r in 1..rings {
        let theta = std::f64::consts::PI * f64::from(r) / f64::from(rings);
        for s in 0..segments {
            let phi = std::f64::consts::TAU * f64::from(s) / f64::from(segments);
            v.push(DVec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ));
        }
    }
    let at = |r: u32, s: u32| 2 + (r - 1) * segments + s % segments;
    let mut t = Vec::new();
    for s in 0..segments {
        t.push([0, at(1, s + 1), at(1, s)]);
        t.push([1, at(rings - 1, s), at(rings - 1, s + 1)]);
        for r in 1..rings - 1 {
            let (a, b, c, d) = (at(r, s), at(r, s + 1), at(r + 1, s), at(r + 1, s + 1));
            t.push([a, b, d]);
            t.push([a, d, c]);
        }
    }
    (v, t)
}

/// A unit cube of 8 shared vertices and 12 triangles.
fn cube() -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let v = (0..8)
        .map(|i| {
            DVec3::new(
                f64::from(i & 1),
                f64::from((i >> 1) & 1),
                f64::from((i >> 2) & 1),
            )
        })
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let t = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    (v, t)
}

fn only_mesh(path: &Path, smoothing: Smoothing) -> std::sync::Arc<Mesh> {
    let file = load_meshes(path, smoothing).expect("the file loads");
    assert_eq!(file.meshes.len(), 1);
    file.meshes[0].mesh.clone()
}

fn face_normal(mesh: &Mesh, tri: [u32; 3]) -> DVec3 {
    let p = tri.map(|i| mesh.vertices()[i as usize]);
    (p[1] - p[0]).cross(p[2] - p[0]).normalize()
}

#[test]
fn a_sphere_without_normals_is_smoothed_and_a_cube_stays_sharp() {
    let dir = tempfile::tempdir().unwrap();
    let (v, t) = uv_sphere(16, 8);
    let sphere_file = dir.path().join("sphere.obj");
    std::fs::write(&sphere_file, obj(&v, &t)).unwrap();
    let sphere = only_mesh(&sphere_file, Smoothing::AUTO);
    let normals = sphere.normals().expect("auto smooth gives normals");
    // One normal per position: the faces meeting at a vertex share it, and
    // it points out from the centre, as a sphere's does.
    let mut at: HashMap<[u64; 3], DVec3> = HashMap::new();
    for (p, n) in sphere.vertices().iter().zip(normals) {
        let seen = *at.entry(p.to_array().map(f64::to_bits)).or_insert(*n);
        assert!(
            (seen - *n).length() < 1e-12,
            "two normals at {p}: {seen} and {n}"
        );
        assert!(n.dot(p.normalize()) > 0.99, "{n} at {p}");
    }
    assert_eq!(at.len(), v.len(), "no vertex split");
    // Flat and smooth still override.
    assert!(!only_mesh(&sphere_file, Smoothing::Flat).is_smooth());
    assert!(only_mesh(&sphere_file, Smoothing::Smooth).is_smooth());

    let (v, t) = cube();
    let cube_file = dir.path().join("cube.obj");
    std::fs::write(&cube_file, obj(&v, &t)).unwrap();
    let cube = only_mesh(&cube_file, Smoothing::AUTO);
    let normals = cube.normals().expect("normals");
    for &tri in cube.triangles() {
        let n = face_normal(&cube, tri);
        for i in tri {
            let shading = normals[i as usize];
            assert!((shading - n).length() < 1e-12, "{shading} on a face of {n}");
        }
    }
    assert_eq!(cube.vertices().len(), 24, "each corner split in three");
    // Smoothing everything rounds the cube's corners.
    let round = only_mesh(&cube_file, Smoothing::Smooth);
    assert_eq!(round.vertices().len(), 8);
}

#[test]
fn ply_and_stl_without_normals_are_auto_smoothed_too() {
    let dir = tempfile::tempdir().unwrap();
    let (v, t) = uv_sphere(16, 8);
    let mut ply = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        v.len(),
        t.len()
    );
    let mut stl = String::from("solid s\n");
    for p in &v {
        ply += &format!("{} {} {}\n", p.x, p.y, p.z);
    }
    for tri in &t {
        ply += &format!("3 {} {} {}\n", tri[0], tri[1], tri[2]);
        stl += "facet normal 0 0 0\nouter loop\n";
        for &i in tri {
            let p = v[i as usize];
            stl += &format!("vertex {} {} {}\n", p.x, p.y, p.z);
        }
        stl += "endloop\nendfacet\n";
    }
    stl += "endsolid s\n";
    for (name, text) in [("s.ply", ply), ("s.stl", stl)] {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let mesh = only_mesh(&path, Smoothing::AUTO);
        let normals = mesh.normals().expect("smoothed");
        for (p, n) in mesh.vertices().iter().zip(normals) {
            assert!(n.dot(p.normalize()) > 0.98, "{name}: {n} at {p}");
        }
        assert!(!only_mesh(&path, Smoothing::AsInFile).is_smooth(), "{name}");
    }
}

/// The crease rule, written out the slow way: two corners at one position
/// share a normal if a chain of faces around that position joins them,
/// each step across an edge whose faces' normals are within the angle; the
/// normal is the angle-weighted mean of the faces of the chain.
fn brute_force(vertices: &[DVec3], triangles: &[[u32; 3]], crease: f64) -> Vec<[DVec3; 3]> {
    let normal = |t: [u32; 3]| {
        let p = t.map(|i| vertices[i as usize]);
        (p[1] - p[0]).cross(p[2] - p[0]).normalize()
    };
    let pos = |i: u32| vertices[i as usize];
    let has = |t: [u32; 3], p: DVec3| t.iter().any(|&i| pos(i) == p);
    let shared = |a: [u32; 3], b: [u32; 3]| a.iter().filter(|&&i| has(b, pos(i))).count();
    let mut out = Vec::new();
    for &tri in triangles {
        let mut corners = [DVec3::ZERO; 3];
        for k in 0..3 {
            let p = pos(tri[k]);
            let around: Vec<usize> = (0..triangles.len())
                .filter(|&f| has(triangles[f], p))
                .collect();
            let me = triangles.iter().position(|&t| t == tri).unwrap();
            let mut fan = vec![me];
            let mut grew = true;
            while grew {
                grew = false;
                for &f in &around {
                    if fan.contains(&f) {
                        continue;
                    }
                    let joined = fan.iter().any(|&g| {
                        shared(triangles[f], triangles[g]) >= 2
                            && normal(triangles[f]).dot(normal(triangles[g])) >= crease.cos()
                    });
                    if joined {
                        fan.push(f);
                        grew = true;
                    }
                }
            }
            let mut sum = DVec3::ZERO;
            for &f in &fan {
                let t = triangles[f];
                let j = (0..3).find(|&j| pos(t[j]) == p).unwrap();
                let (a, b) = (pos(t[(j + 1) % 3]) - p, pos(t[(j + 2) % 3]) - p);
                sum += a.angle_between(b) * normal(t);
            }
            corners[k] = sum.normalize();
        }
        out.push(corners);
    }
    out
}

#[test]
fn the_crease_rule_agrees_with_a_brute_force_reading_of_it() {
    // A bumpy grid: a ridge (sharp), a gentle slope (smooth), a spike.
    let size = 5;
    let height = |x: u32, y: u32| match (x, y) {
        (2, _) => 0.8,
        (4, 4) => 1.5,
        _ => 0.1 * f64::from(x * y % 3),
    };
    let vertices: Vec<DVec3> = (0..size * size)
        .map(|i| {
            DVec3::new(
                f64::from(i % size),
                f64::from(i / size),
                height(i % size, i / size),
            )
        })
        .collect();
    let mut triangles = Vec::new();
    for y in 0..size - 1 {
        for x in 0..size - 1 {
            let a = y * size + x;
            triangles.push([a, a + 1, a + size + 1]);
            triangles.push([a, a + size + 1, a + size]);
        }
    }
    for degrees in [0.0_f64, 10.0, 30.0, 45.0, 90.0, 180.0] {
        let crease = degrees.to_radians();
        let creased = crease_normals(&vertices, &triangles, crease);
        let expected = brute_force(&vertices, &triangles, crease);
        for (f, tri) in creased.triangles.iter().enumerate() {
            for k in 0..3 {
                let got = creased.normals[tri[k] as usize];
                assert_eq!(creased.source[tri[k] as usize], triangles[f][k]);
                assert!(
                    (got - expected[f][k]).length() < 1e-9,
                    "{degrees}°: face {f} corner {k}: {got} where {}",
                    expected[f][k]
                );
            }
        }
    }
}

const CAMERA: &str = "camera: { position: [0, 0, -4], look_at: [0, 0, 0], fov: 40 }\n";

/// Renders `yaml` in `dir` at 24×24 and returns the linear value of each pixel.
fn render(dir: &Path, yaml: &str) -> Vec<[f64; 3]> {
    std::fs::write(dir.join("s.yaml"), yaml).unwrap();
    let out = strahl(
        dir,
        &[
            "render",
            "s.yaml",
            "-o",
            "out.png",
            "--width",
            "24",
            "--height",
            "24",
            "--samples",
            "1",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(dir.join("out.png")).unwrap().to_rgb8();
    let linear = |c: u8| {
        let c = f64::from(c) / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    img.pixels().map(|p| p.0.map(linear)).collect()
}

/// A glTF file of one octahedron of radius 1 and the given material list
/// (JSON), its primitive using material 0.
fn octahedron_gltf(materials: &str) -> String {
    use base64::Engine;
    let points: [[f32; 3]; 6] = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let faces: [[u16; 3]; 8] = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    let mut bytes = Vec::new();
    for p in points.iter().flatten() {
        bytes.extend(p.to_le_bytes());
    }
    for i in faces.iter().flatten() {
        bytes.extend(i.to_le_bytes());
    }
    let data = base64::engine::general_purpose::STANDARD.encode(&bytes);
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1,"material":0}}]}}],
"materials":{materials},
"buffers":[{{"byteLength":{len},"uri":"data:application/octet-stream;base64,{data}"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":72}},{{"buffer":0,"byteOffset":72,"byteLength":48}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":6,"type":"VEC3","min":[-1,-1,-1],"max":[1,1,1]}},
{{"bufferView":1,"componentType":5123,"count":24,"type":"SCALAR"}}]}}"#,
        len = bytes.len()
    )
}

#[test]
fn the_default_gltf_material_is_lit_not_black() {
    let dir = tempfile::tempdir().unwrap();
    // `{}` is glTF's default: white, metallic 1, roughness 1.
    std::fs::write(dir.path().join("o.gltf"), octahedron_gltf("[{}]")).unwrap();
    let scene = load_gltf(&dir.path().join("o.gltf")).expect("loads");
    let m = &scene.materials[0];
    assert!(m.diffuse.x > 0.5, "diffuse {:?}", m.diffuse);
    let yaml = format!(
        "{CAMERA}ambient: 0\nlights: [{{ point: {{ position: [-3, 3, -4] }} }}]\nobjects:\n  - import: {{ file: o.gltf }}\n"
    );
    let pixels = render(dir.path(), &yaml);
    let brightest = pixels
        .iter()
        .map(|p| p[0].min(p[1]).min(p[2]))
        .fold(0.0, f64::max);
    assert!(brightest > 0.3, "the lit side reaches only {brightest}");
}

#[test]
fn a_material_on_an_instance_replaces_its_defines_file_materials() {
    let dir = tempfile::tempdir().unwrap();
    let red = r#"[{"pbrMetallicRoughness":{"baseColorFactor":[1,0,0,1],"metallicFactor":0}}]"#;
    std::fs::write(dir.path().join("o.gltf"), octahedron_gltf(red)).unwrap();
    let lit = "ambient: 0.3\nlights: [{ point: { position: [-3, 3, -4] } }]\n";
    let centre = |yaml: &str| render(dir.path(), yaml)[12 * 24 + 12];
    let base =
        format!("{CAMERA}{lit}define:\n  thing: {{ import: {{ file: o.gltf }} }}\nobjects:\n");
    let plain = centre(&format!("{base}  - instance: thing\n"));
    assert!(
        plain[0] > 0.1 && plain[1] < 0.02,
        "the file's red: {plain:?}"
    );
    let green = centre(&format!(
        "{base}  - instance: thing\n    material: {{ color: [0, 1, 0] }}\n"
    ));
    assert!(
        green[1] > 0.1 && green[0] < 0.02,
        "the instance's green: {green:?}"
    );
    // Through a define that instances the define, too.
    let nested = centre(&format!(
        "{CAMERA}{lit}define:\n  thing: {{ import: {{ file: o.gltf }} }}\n  outer: {{ group: [{{ instance: thing }}] }}\nobjects:\n  - instance: outer\n    material: {{ color: [0, 1, 0] }}\n"
    ));
    assert!(nested[1] > 0.1 && nested[0] < 0.02, "{nested:?}");
}

#[test]
fn a_models_warning_is_said_once_and_not_where_the_node_sets_the_material() {
    let dir = tempfile::tempdir().unwrap();
    let (v, t) = cube();
    std::fs::write(
        dir.path().join("c.obj"),
        format!("mtllib gone.mtl\n{}", obj(&v, &t)),
    )
    .unwrap();
    let lit = "lights: [{ point: { position: [-3, 3, -4] } }]\n";
    let check = |objects: &str| {
        let yaml = format!("{CAMERA}{lit}{objects}");
        std::fs::write(dir.path().join("s.yaml"), yaml).unwrap();
        let out = strahl(dir.path(), &["check", "s.yaml"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        stderr.lines().filter(|l| l.contains("gone.mtl")).count()
    };
    let twice = "define:\n  c: { mesh: { file: c.obj } }\nobjects:\n  - instance: c\n  - instance: c\n    transform: [{ translate: [2, 0, 0] }]\n  - mesh: { file: c.obj, smooth: true }\n";
    assert_eq!(check(twice), 1, "said once for the file");
    let own = "objects:\n  - mesh: { file: c.obj }\n    material: { color: 0.5 }\n  - mesh: { file: c.obj, smooth: false }\n    material: { color: 0.5 }\n";
    assert_eq!(check(own), 0, "moot where the node sets the material");
}

#[test]
fn smooth_takes_a_crease_angle_in_degrees() {
    let dir = tempfile::tempdir().unwrap();
    let (v, t) = cube();
    std::fs::write(dir.path().join("c.obj"), obj(&v, &t)).unwrap();
    let lit = "lights: [{ point: { position: [-3, 3, -4] } }]\n";
    for (smooth, ok) in [
        ("45", true),
        ("0", true),
        ("180", true),
        ("181", false),
        ("-1", false),
    ] {
        let yaml =
            format!("{CAMERA}{lit}objects:\n  - mesh: {{ file: c.obj, smooth: {smooth} }}\n");
        std::fs::write(dir.path().join("s.yaml"), yaml).unwrap();
        let out = strahl(dir.path(), &["check", "s.yaml"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.success(), ok, "smooth: {smooth}: {stderr}");
        if !ok {
            assert!(
                stderr.contains("objects[0].mesh.smooth") && stderr.contains("[0, 180]"),
                "{stderr}"
            );
        }
    }
}
