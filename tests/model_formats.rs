//! Model-file forms that were once read wrongly or refused without a word
//! (issue 20): PLY triangle strips, glTF strip and fan primitives, and glTF
//! files that require extensions strahl does not read. The files are
//! written here, into temporary folders.

use base64::Engine as _;
use std::path::{Path, PathBuf};
use strahl::geometry::Mesh;
use strahl::math::DVec3;
use strahl::models::{Smoothing, load_gltf, load_meshes};

fn write_in(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let file = dir.join(name);
    std::fs::write(&file, bytes).unwrap();
    file
}

/// The geometric normal of each triangle of `mesh` (not normalised).
fn face_normals(mesh: &Mesh) -> Vec<DVec3> {
    let v = mesh.vertices();
    mesh.triangles()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| v[i as usize]);
            (b - a).cross(c - a)
        })
        .collect()
}

/// Each triangle of `mesh` as its corners' positions, rotated to start at
/// the least (so that the same triangle with the same winding compares
/// equal, whatever its first corner), sorted.
fn triangles_by_position(mesh: &Mesh) -> Vec<[[i64; 3]; 3]> {
    let v = mesh.vertices();
    let key = |p: DVec3| [p.x, p.y, p.z].map(|x| (x * 1e6).round() as i64);
    let mut all: Vec<_> = mesh
        .triangles()
        .iter()
        .map(|t| {
            let corners = t.map(|i| key(v[i as usize]));
            let first = (0..3).min_by_key(|&k| corners[k]).unwrap();
            [0, 1, 2].map(|k| corners[(first + k) % 3])
        })
        .collect();
    all.sort();
    all
}

// PLY triangle strips.

/// Two ribbons in the plane z = 0, of 6 vertices each: vertex 2k at
/// (x, k), vertex 2k + 1 at (x + 1, k), the second ribbon at x = 3.
fn ribbon_vertices() -> Vec<[f32; 3]> {
    let mut vertices = Vec::new();
    for x in [0.0, 3.0] {
        for k in 0..3 {
            vertices.push([x, k as f32, 0.0]);
            vertices.push([x + 1.0, k as f32, 0.0]);
        }
    }
    vertices
}

/// The strips: the first ribbon whole (4 triangles), -1, then the second
/// with the index 9 repeated twice, which makes three triangles without
/// area (dropped) and keeps the parity of those after them: (6 7 8),
/// (7 8 9) and (9 10 11) are left.
const STRIPS: [i32; 15] = [0, 1, 2, 3, 4, 5, -1, 6, 7, 8, 9, 9, 9, 10, 11];

fn ply_header(format: &str) -> String {
    format!(
        "ply\nformat {format} 1.0\ncomment strips\nelement vertex 12\n\
         property float x\nproperty float y\nproperty float z\n\
         element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
    )
}

fn ascii_strips() -> Vec<u8> {
    let mut text = ply_header("ascii");
    for [x, y, z] in ribbon_vertices() {
        text += &format!("{x} {y} {z}\n");
    }
    let indices: Vec<String> = STRIPS.iter().map(i32::to_string).collect();
    text += &format!("{} {}\n", STRIPS.len(), indices.join(" "));
    text.into_bytes()
}

fn binary_strips() -> Vec<u8> {
    let mut bytes = ply_header("binary_little_endian").into_bytes();
    for v in ribbon_vertices().iter().flatten() {
        bytes.extend(v.to_le_bytes());
    }
    bytes.extend((STRIPS.len() as i32).to_le_bytes());
    for i in STRIPS {
        bytes.extend(i.to_le_bytes());
    }
    bytes
}

#[test]
fn ply_triangle_strips_are_read_as_triangles_facing_one_way() {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in [
        ("strips_ascii.ply", ascii_strips()),
        ("strips_binary.ply", binary_strips()),
    ] {
        let file = write_in(dir.path(), name, &bytes);
        let loaded = load_meshes(&file, Smoothing::AsInFile).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(loaded.meshes.len(), 1, "{name}");
        // The joining triangles are part of the strips, not flaws.
        assert_eq!(loaded.meshes[0].report.skipped(), 0, "{name}");
        assert!(loaded.notes.is_empty(), "{name}: {:?}", loaded.notes);
        let mesh = &loaded.meshes[0].mesh;
        assert_eq!(mesh.triangle_count(), 4 + 3, "{name}");
        for (k, n) in face_normals(mesh).into_iter().enumerate() {
            assert!(
                (n.normalize() - DVec3::Z).length() < 1e-9,
                "{name}: triangle {k} faces {n}"
            );
        }
    }
}

#[test]
fn ply_faces_and_strips_are_read_together() {
    // A file with a `face` element and a `tristrips` one has both's
    // triangles; strips of two elements do not run into each other.
    let mut text = String::from(
        "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n\
         property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
         element tristrips 2\nproperty list int int vertex_indices\nend_header\n",
    );
    text += "0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 1 0\n";
    text += "3 1 3 2\n3 0 1 2\n3 2 1 3\n";
    let dir = tempfile::tempdir().unwrap();
    let file = write_in(dir.path(), "both.ply", text.as_bytes());
    let loaded = load_meshes(&file, Smoothing::AsInFile).unwrap_or_else(|e| panic!("{e}"));
    let mesh = &loaded.meshes[0].mesh;
    assert_eq!(loaded.meshes[0].report.skipped(), 0);
    assert_eq!(mesh.triangle_count(), 3);
    for n in face_normals(mesh) {
        assert!((n.normalize() - DVec3::Z).length() < 1e-9, "{n}");
    }
}

// glTF strips and fans.

/// A primitive to write: positions, indices (or none) and its mode.
struct Primitive {
    positions: Vec<[f32; 3]>,
    indices: Option<Vec<u16>>,
    mode: u32,
}

/// A glTF file (JSON, its one buffer embedded) with a mesh and a root node
/// for each primitive.
fn gltf_of(primitives: &[Primitive]) -> serde_json::Value {
    let mut bytes: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    for (m, p) in primitives.iter().enumerate() {
        let start = bytes.len();
        for v in p.positions.iter().flatten() {
            bytes.extend(v.to_le_bytes());
        }
        let (min, max) = (0..3)
            .map(|k| {
                let values = p.positions.iter().map(|v| v[k]);
                (
                    values.clone().fold(f32::INFINITY, f32::min),
                    values.fold(f32::NEG_INFINITY, f32::max),
                )
            })
            .unzip::<_, _, Vec<f32>, Vec<f32>>();
        views.push(serde_json::json!({
            "buffer": 0, "byteOffset": start, "byteLength": bytes.len() - start
        }));
        accessors.push(serde_json::json!({
            "bufferView": views.len() - 1, "componentType": 5126,
            "count": p.positions.len(), "type": "VEC3", "min": min, "max": max
        }));
        let mut primitive = serde_json::json!({
            "attributes": { "POSITION": accessors.len() - 1 }, "mode": p.mode
        });
        if let Some(indices) = &p.indices {
            let start = bytes.len();
            for i in indices {
                bytes.extend(i.to_le_bytes());
            }
            views.push(serde_json::json!({
                "buffer": 0, "byteOffset": start, "byteLength": bytes.len() - start
            }));
            accessors.push(serde_json::json!({
                "bufferView": views.len() - 1, "componentType": 5123,
                "count": indices.len(), "type": "SCALAR"
            }));
            primitive["indices"] = (accessors.len() - 1).into();
        }
        while !bytes.len().is_multiple_of(4) {
            bytes.push(0);
        }
        meshes.push(serde_json::json!({ "primitives": [primitive] }));
        nodes.push(serde_json::json!({ "mesh": m }));
    }
    serde_json::json!({
        "asset": { "version": "2.0" },
        "buffers": [{
            "byteLength": bytes.len(),
            "uri": format!(
                "data:application/octet-stream;base64,{}",
                base64::engine::general_purpose::STANDARD.encode(&bytes)
            ),
        }],
        "bufferViews": views,
        "accessors": accessors,
        "meshes": meshes,
        "nodes": nodes,
        "scenes": [{ "nodes": (0..primitives.len()).collect::<Vec<_>>() }],
        "scene": 0,
    })
}

const TRIANGLES: u32 = 4;
const TRIANGLE_STRIP: u32 = 5;
const TRIANGLE_FAN: u32 = 6;

/// Loads `gltf` and returns the mesh of each root node, with the notes.
fn meshes_of(gltf: &serde_json::Value) -> (Vec<std::sync::Arc<Mesh>>, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let file = write_in(dir.path(), "m.gltf", &serde_json::to_vec(gltf).unwrap());
    let scene = load_gltf(&file).unwrap_or_else(|e| panic!("{e}"));
    let meshes = scene
        .nodes
        .iter()
        .map(|n| n.meshes[0].mesh.clone())
        .collect();
    (meshes, scene.notes)
}

/// Every triangle of `mesh` faces +z.
fn assert_faces_up(mesh: &Mesh, what: &str) {
    for (k, n) in face_normals(mesh).into_iter().enumerate() {
        assert!(
            (n.normalize() - DVec3::Z).length() < 1e-6,
            "{what}: triangle {k} faces {n}"
        );
    }
}

#[test]
fn gltf_strips_are_the_triangles_they_stand_for() {
    // The first ribbon of the PLY test: as a list, then as strips.
    let ribbon: Vec<[f32; 3]> = ribbon_vertices()[..6].to_vec();
    let list = [0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5];
    let primitives = [
        Primitive {
            positions: ribbon.clone(),
            indices: Some(list.to_vec()),
            mode: TRIANGLES,
        },
        Primitive {
            positions: ribbon.clone(),
            indices: Some(vec![0, 1, 2, 3, 4, 5]),
            mode: TRIANGLE_STRIP,
        },
        Primitive {
            positions: ribbon.clone(),
            indices: None,
            mode: TRIANGLE_STRIP,
        },
        // Joined by repeated indices at the end: the joining triangles are
        // dropped without a word.
        Primitive {
            positions: ribbon.clone(),
            indices: Some(vec![0, 1, 2, 3, 4, 5, 5, 5]),
            mode: TRIANGLE_STRIP,
        },
    ];
    let (meshes, notes) = meshes_of(&gltf_of(&primitives));
    assert!(notes.is_empty(), "{notes:?}");
    let expected = triangles_by_position(&meshes[0]);
    assert_eq!(expected.len(), 4);
    assert_faces_up(&meshes[0], "the list");
    for (k, mesh) in meshes.iter().enumerate().skip(1) {
        assert_eq!(triangles_by_position(mesh), expected, "strip {k}");
        assert_faces_up(mesh, &format!("strip {k}"));
    }
}

#[test]
fn gltf_fans_are_the_triangles_they_stand_for() {
    // A hexagon around the origin, counter-clockwise seen from +z: the
    // centre, then the rim, its first point again at the end.
    let rim: Vec<[f32; 3]> = (0..6)
        .map(|k| {
            let a = k as f32 * std::f32::consts::FRAC_PI_3;
            [a.cos(), a.sin(), 0.0]
        })
        .collect();
    let mut fan = vec![[0.0, 0.0, 0.0]];
    fan.extend(&rim);
    fan.push(rim[0]);
    let mut positions = vec![[0.0, 0.0, 0.0]];
    positions.extend(&rim);
    let list: Vec<u16> = (0..6).flat_map(|k| [0, k + 1, (k + 1) % 6 + 1]).collect();
    let primitives = [
        Primitive {
            positions: positions.clone(),
            indices: Some(list),
            mode: TRIANGLES,
        },
        Primitive {
            positions: positions.clone(),
            indices: Some(vec![0, 1, 2, 3, 4, 5, 6, 1]),
            mode: TRIANGLE_FAN,
        },
        Primitive {
            positions: fan,
            indices: None,
            mode: TRIANGLE_FAN,
        },
    ];
    let (meshes, notes) = meshes_of(&gltf_of(&primitives));
    assert!(notes.is_empty(), "{notes:?}");
    let expected = triangles_by_position(&meshes[0]);
    assert_eq!(expected.len(), 6);
    assert_faces_up(&meshes[0], "the list");
    for (k, mesh) in meshes.iter().enumerate().skip(1) {
        assert_eq!(triangles_by_position(mesh), expected, "fan {k}");
        assert_faces_up(mesh, &format!("fan {k}"));
    }
}

#[test]
fn gltf_points_and_lines_are_still_not_drawn() {
    let ribbon: Vec<[f32; 3]> = ribbon_vertices()[..6].to_vec();
    let primitives = [
        Primitive {
            positions: ribbon.clone(),
            indices: None,
            mode: TRIANGLES,
        },
        Primitive {
            positions: ribbon,
            indices: None,
            mode: 1,
        },
    ];
    let dir = tempfile::tempdir().unwrap();
    let gltf = serde_json::to_vec(&gltf_of(&primitives)).unwrap();
    let file = write_in(dir.path(), "lines.gltf", &gltf);
    let scene = load_gltf(&file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.nodes[0].meshes.len(), 1);
    assert!(scene.nodes[1].meshes.is_empty());
    assert!(
        scene
            .notes
            .iter()
            .any(|n| n.contains("Lines primitives are not drawn")),
        "{:?}",
        scene.notes
    );
}

// Required extensions.

fn requiring(extensions: &[&str]) -> Vec<u8> {
    let primitives = [Primitive {
        positions: ribbon_vertices()[..3].to_vec(),
        indices: None,
        mode: TRIANGLES,
    }];
    let mut gltf = gltf_of(&primitives);
    gltf["extensionsUsed"] = serde_json::json!(extensions);
    gltf["extensionsRequired"] = serde_json::json!(extensions);
    serde_json::to_vec(&gltf).unwrap()
}

#[test]
fn a_gltf_file_requiring_an_extension_strahl_does_not_read_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let file = write_in(
        dir.path(),
        "draco.gltf",
        &requiring(&["KHR_draco_mesh_compression"]),
    );
    let message = load_gltf(&file).unwrap_err().to_string();
    assert!(
        message.contains(
            "extensionsRequired[0]: the file requires the extension \
             `KHR_draco_mesh_compression`, which strahl does not read (its meshes are \
             compressed); export without Draco compression"
        ),
        "{message}"
    );
    assert!(!message.contains("not a valid glTF file"), "{message}");
    // Several: each named; one strahl reads among them is not.
    let file = write_in(
        dir.path(),
        "several.gltf",
        &requiring(&[
            "KHR_texture_transform",
            "EXT_meshopt_compression",
            "EXT_made_up",
        ]),
    );
    let message = load_gltf(&file).unwrap_err().to_string();
    for part in [
        "extensionsRequired[1]: the file requires 2 extensions that strahl does not read",
        "`EXT_meshopt_compression` (its buffers are compressed; export without meshopt \
         compression)",
        "`EXT_made_up` (export without it, or with it optional (in `extensionsUsed` only))",
    ] {
        assert!(message.contains(part), "{message}");
    }
    assert!(!message.contains("KHR_texture_transform"), "{message}");
}

#[test]
fn a_gltf_file_requiring_extensions_strahl_reads_loads() {
    let dir = tempfile::tempdir().unwrap();
    for extension in [
        "KHR_mesh_quantization",
        "KHR_lights_punctual",
        "KHR_materials_ior",
        "KHR_materials_transmission",
        "KHR_texture_transform",
    ] {
        let file = write_in(dir.path(), "reads.gltf", &requiring(&[extension]));
        let scene = load_gltf(&file).unwrap_or_else(|e| panic!("{extension}: {e}"));
        assert_eq!(scene.nodes[0].meshes[0].mesh.triangle_count(), 1);
    }
}
