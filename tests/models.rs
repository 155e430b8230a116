//! Model files: the mesh loaders, glTF import and NFF scenes against the small
//! files of tests/data/ (written by tests/data/make_models.py), with their
//! errors and the notes about what they skip.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use strahl::geometry::{Mesh, Primitive, Shape};
use strahl::math::{DVec3, Rgb};
use strahl::models::{GltfNode, Smoothing, load_gltf, load_meshes};
use strahl::scene::NodeContent;
use strahl::{LightKind, Projection, format};

fn data(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(file)
}

fn only_mesh(file: &str, smoothing: Smoothing) -> Arc<Mesh> {
    let loaded = load_meshes(&data(file), smoothing)
        .unwrap_or_else(|e| panic!("{e}"))
        .meshes;
    assert_eq!(loaded.len(), 1, "{file}");
    assert_eq!(loaded[0].report.skipped(), 0, "{file}");
    loaded[0].mesh.clone()
}

fn assert_unit_cube(mesh: &Mesh) {
    assert_eq!(mesh.triangle_count(), 12);
    let b = mesh.bounds().unwrap();
    assert!(
        (b.min - DVec3::ZERO).length() < 1e-6 && (b.max - DVec3::ONE).length() < 1e-6,
        "{b:?}"
    );
}

#[test]
fn every_mesh_format_reads_the_same_cube() {
    for file in [
        "cube.obj",
        "cube_ascii.ply",
        "cube_binary.ply",
        "cube_ascii.stl",
        "cube_binary.stl",
    ] {
        let mesh = only_mesh(file, Smoothing::AsInFile);
        assert_unit_cube(&mesh);
        assert!(!mesh.is_smooth(), "{file} has no vertex normals");
        // Closed and watertight: a ray from inside always meets it.
        for i in 0..100 {
            let h = strahl::sampling::mix(i);
            let dir = DVec3::new(
                (h & 0xff) as f64 - 127.5,
                ((h >> 8) & 0xff) as f64 - 127.5,
                ((h >> 16) & 0xff) as f64 - 127.5,
            );
            let ray = strahl::math::Ray::new(DVec3::splat(0.5), dir);
            assert!(
                mesh.intersect(&ray, f64::INFINITY).is_some(),
                "{file}: ray {i} escaped"
            );
        }
    }
    // Asked to, the cube is shaded smooth with computed normals.
    assert!(only_mesh("cube_binary.stl", Smoothing::Smooth).is_smooth());
}

#[test]
fn obj_materials_and_normals_come_from_the_files() {
    let loaded = load_meshes(&data("cube.obj"), Smoothing::AsInFile)
        .unwrap()
        .meshes;
    let m = loaded[0]
        .material
        .as_ref()
        .expect("cube.mtl gives a material");
    // Read in double precision, as written.
    assert_eq!(m.color, Rgb::new(0.8, 0.1, 0.1));
    assert_eq!((m.specular.x, m.shininess), (0.3, 50.0));
    let octahedron = only_mesh("octahedron.obj", Smoothing::AsInFile);
    assert!(octahedron.is_smooth());
    assert!(!only_mesh("octahedron.obj", Smoothing::Flat).is_smooth());
}

#[test]
fn gltf_nodes_materials_cameras_and_lights() {
    for file in ["cubes.gltf", "cubes.glb"] {
        let scene = load_gltf(&data(file)).unwrap_or_else(|e| panic!("{e}"));
        // The scene's three root nodes; the first holds the two cubes.
        assert_eq!(scene.nodes.len(), 3);
        let cubes = &scene.nodes[0].children;
        let (left, right) = (mesh_of(&cubes[0]), mesh_of(&cubes[1]));
        assert!(Arc::ptr_eq(&left, &right), "{file}: nodes share their mesh");
        assert_unit_cube(&left);
        assert!(
            (cubes[0].transform.apply_point(DVec3::ZERO) - DVec3::new(-1.5, 0.0, 0.0)).length()
                < 1e-6
        );
        // The gold material: metallic 0.5, roughness 0.4.
        let gold = &scene.materials[0];
        assert!((gold.color - Rgb::new(1.0, 0.75, 0.3)).length() < 1e-6);
        assert!((gold.diffuse.x - 0.63).abs() < 1e-6 && (gold.reflective - 0.3).abs() < 1e-6);
        assert!((gold.shininess - (2.0 / 0.4f64.powi(4) - 2.0)).abs() < 1e-3);
        let eye = &scene.cameras[0];
        assert_eq!(eye.name, "eye");
        assert!((eye.position - DVec3::new(0.0, 1.5, 6.0)).length() < 1e-6);
        assert!((eye.forward - -DVec3::Z).length() < 1e-6);
        assert!(
            matches!(eye.projection, Projection::Perspective { fov_y } if (fov_y - 0.7).abs() < 1e-6)
        );
        assert_eq!(scene.lights.len(), 1);
        assert!(
            matches!(scene.lights[0].kind, LightKind::Point { position } if (position - DVec3::new(2.0, 5.0, 4.0)).length() < 1e-6)
        );
    }
}

#[test]
fn a_scene_takes_its_camera_and_lights_from_gltf() {
    let graph = format::load(&data("gltf.yaml")).unwrap_or_else(|e| panic!("{e}"));
    assert!((graph.camera.position() - DVec3::new(0.0, 1.5, 6.0)).length() < 1e-6);
    assert_eq!(graph.lights.len(), 2);
    // A node's own material replaces the file's in everything it imports.
    fn materials(n: &strahl::Node, out: &mut Vec<Option<strahl::MaterialId>>) {
        out.push(n.material);
        if let NodeContent::Group(children) = &n.content {
            children.iter().for_each(|c| materials(c, out));
        }
    }
    let (mut own, mut file) = (Vec::new(), Vec::new());
    materials(&graph.objects[2], &mut own);
    materials(&graph.objects[1], &mut file);
    assert!(own[0].is_some() && own[1..].iter().all(Option::is_none));
    assert!(file.iter().any(Option::is_some));
}

#[test]
fn a_gltf_camera_keeps_its_settings_and_takes_a_lens() {
    let plain = format::load(&data("gltf.yaml")).unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(data("cubes.gltf"), dir.path().join("cubes.gltf")).unwrap();
    let scene = write_in(
        dir.path(),
        "lens.yaml",
        "camera: { file: cubes.gltf, aperture: 0.25, focal_distance: 4 }\nobjects: []\n",
    );
    let graph = format::load(&scene).unwrap_or_else(|e| panic!("{e}"));
    let (a, b) = (&plain.camera, &graph.camera);
    assert_eq!(
        (a.position(), a.forward(), a.projection()),
        (b.position(), b.forward(), b.projection())
    );
    assert_eq!(
        (a.aperture(), b.aperture(), b.focal_distance()),
        (0.0, 0.25, 4.0)
    );
}

#[test]
fn what_a_gltf_file_leaves_out_is_said_once_whatever_is_taken_from_it() {
    // A glTF file of a camera, a spot light and a skin (which the loader
    // notes it does not use), used only for its camera and lights, twice.
    let dir = tempfile::tempdir().unwrap();
    let gltf = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"camera": 0, "translation": [0, 0, 5]},
                  {"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [2, 5, 4]}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}],
        "skins": [{"joints": [1]}],
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "spot", "spot": {}}]}}}"#;
    write_in(dir.path(), "spot.gltf", gltf);
    let scene = write_in(
        dir.path(),
        "scene.yaml",
        "camera: { file: spot.gltf }\n\
         lights: [ { import: { file: spot.gltf } }, { import: { file: spot.gltf } } ]\n\
         objects: [ { sphere: {} } ]\n",
    );
    let graph = format::load(&scene).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(graph.lights.len(), 2);
    let noted: Vec<_> = graph.notes.iter().filter(|n| n.contains("skins")).collect();
    assert_eq!(noted.len(), 1, "{:?}", graph.notes);
}

#[test]
fn gltf_spot_lights_keep_their_cones() {
    // Inner and outer cone half-angles, the light at (2, 5, 4) turned to
    // shine along -y (the node's -z, turned by -90° about x).
    let dir = tempfile::tempdir().unwrap();
    let gltf = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [2, 5, 4],
                   "rotation": [-0.7071067811865476, 0, 0, 0.7071067811865476]}],
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "spot",
            "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}}]}}}"#;
    let file = write_in(dir.path(), "spot.gltf", gltf);
    let scene = load_gltf(&file).unwrap_or_else(|e| panic!("{e}"));
    let [light] = scene.lights.as_slice() else {
        panic!("{:?}", scene.lights)
    };
    let LightKind::Spot(spot) = light.kind else {
        panic!("{light:?}")
    };
    assert!((spot.position - DVec3::new(2.0, 5.0, 4.0)).length() < 1e-6);
    assert!((spot.axis - DVec3::NEG_Y).length() < 1e-6, "{spot:?}");
    assert!((spot.cos_radius - 0.2f64.cos()).abs() < 1e-6);
    assert!((spot.cos_falloff - 0.5f64.cos()).abs() < 1e-6);
    // A cone wider than a half-turn is refused, naming the light.
    let wide = gltf.replace("0.5}", "2.0}");
    let file = write_in(dir.path(), "wide.gltf", wide);
    let e = load_gltf(&file).unwrap_err().to_string();
    assert!(
        e.contains("lights[0].spot") && e.contains("outerConeAngle"),
        "{e}"
    );
}

#[test]
fn gltf_skins_and_morph_targets_are_noted_as_not_used() {
    let mut gltf: serde_json::Value =
        serde_json::from_slice(&std::fs::read(data("cubes.gltf")).unwrap()).unwrap();
    gltf["skins"] = serde_json::json!([{ "joints": [1] }]);
    // The positions again, as a morph target's offsets.
    gltf["meshes"][0]["primitives"][0]["targets"] = serde_json::json!([{ "POSITION": 0 }]);
    let dir = tempfile::tempdir().unwrap();
    let file = write_in(
        dir.path(),
        "skinned.gltf",
        serde_json::to_vec(&gltf).unwrap(),
    );
    let scene = load_gltf(&file).unwrap_or_else(|e| panic!("{e}"));
    let noted: Vec<_> = scene
        .notes
        .iter()
        .filter(|n| n.contains("not used; the meshes are drawn at rest"))
        .collect();
    assert_eq!(noted.len(), 1, "{:?}", scene.notes);
    assert!(
        noted[0].contains("skins (1), morph targets (1)"),
        "{}",
        noted[0]
    );
    // The unedited file has none of them and no such note.
    let plain = load_gltf(&data("cubes.gltf")).unwrap();
    assert!(!plain.notes.iter().any(|n| n.contains("drawn at rest")));
}

#[test]
fn malformed_gltf_files_are_errors_naming_the_element() {
    // Each case breaks tests/data/cubes.gltf in one place the `gltf` crate
    // itself would trust (several of them made it panic, and the last made
    // a 2^40-node scene from a 2 KB file).
    type Edit = fn(&mut serde_json::Value);
    let cases: [(Edit, &str); 9] = [
        (
            |g| g["accessors"][0]["count"] = 0.into(),
            "accessor 0 (POSITION) has no elements; the format asks for at least one",
        ),
        (
            |g| g["asset"]["version"] = "1.0".into(),
            "asset.version is \"1.0\"; strahl reads glTF 2.0",
        ),
        (
            |g| g["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 9.into(),
            "POSITION names accessor 9, but the file has 2",
        ),
        (
            |g| g["bufferViews"][0]["byteStride"] = 4.into(),
            "byteStride of 4, less than the 12 bytes",
        ),
        (
            |g| g["accessors"][1]["componentType"] = 5126.into(),
            "accessor 1 (indices) holds Scalar F32 values",
        ),
        (
            |g| g["accessors"][1]["count"] = 100.into(),
            "accessor 1 (indices) has 100 elements from byte 0, more than buffer view 1",
        ),
        (
            |g| g["bufferViews"][1]["byteOffset"] = 1000.into(),
            "buffer view 1 runs from byte 1000 for 72 bytes, past the end of buffer 0",
        ),
        (
            |g| g["accessors"][0]["type"] = "VEC2".into(),
            "accessor 0 (POSITION) holds Vec2 F32 values",
        ),
        (
            |g| {
                // Node 1 becomes the child of node 0 twice over.
                g["nodes"][0]["children"] = serde_json::json!([1, 1]);
            },
            "node 1: the node is reached twice",
        ),
    ];
    let original: serde_json::Value =
        serde_json::from_slice(&std::fs::read(data("cubes.gltf")).unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for (i, (edit, expected)) in cases.iter().enumerate() {
        let mut broken = original.clone();
        edit(&mut broken);
        let file = write_in(
            dir.path(),
            &format!("broken{i}.gltf"),
            serde_json::to_vec(&broken).unwrap(),
        );
        let message = match load_gltf(&file) {
            Ok(_) => panic!("case {i} loaded; expected: {expected}"),
            Err(e) => e.to_string(),
        };
        assert!(
            message.contains(expected) && message.contains(&format!("broken{i}.gltf")),
            "case {i}: {message}\nexpected to contain: {expected}"
        );
    }
    // The file unbroken still loads.
    let file = write_in(
        dir.path(),
        "fine.gltf",
        serde_json::to_vec(&original).unwrap(),
    );
    load_gltf(&file).unwrap_or_else(|e| panic!("{e}"));
}

/// The first cube's mesh of a glTF scene read from `gltf` (tests/data/cubes.gltf
/// edited), or the error.
fn first_cube(dir: &Path, name: &str, gltf: &serde_json::Value) -> Result<Arc<Mesh>, String> {
    let file = write_in(dir, name, serde_json::to_vec(gltf).unwrap());
    let scene = load_gltf(&file).map_err(|e| e.to_string())?;
    Ok(mesh_of(&scene.nodes[0].children[0]))
}

/// The mesh of a glTF node: its first primitive's.
fn mesh_of(node: &GltfNode) -> Arc<Mesh> {
    node.meshes[0].mesh.clone()
}

#[test]
fn sparse_gltf_accessors_are_read_and_checked() {
    use base64::Engine as _;
    let original: serde_json::Value =
        serde_json::from_slice(&std::fs::read(data("cubes.gltf")).unwrap()).unwrap();
    // A second buffer: the sparse indices (two u16, 6 and 7) and the values
    // that replace those positions, (2, 2, 2) and (1, 3, 1).
    let mut bytes = Vec::new();
    for index in [6u16, 7] {
        bytes.extend(index.to_le_bytes());
    }
    for value in [2.0f32, 2.0, 2.0, 1.0, 3.0, 1.0] {
        bytes.extend(value.to_le_bytes());
    }
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bytes)
    );
    let sparse = |g: &mut serde_json::Value| {
        g["buffers"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({ "byteLength": bytes.len(), "uri": uri }));
        let views = g["bufferViews"].as_array_mut().unwrap();
        views.push(serde_json::json!({ "buffer": 1, "byteOffset": 0, "byteLength": 4 }));
        views.push(serde_json::json!({ "buffer": 1, "byteOffset": 4, "byteLength": 24 }));
        g["accessors"][0]["max"] = serde_json::json!([2, 3, 2]);
        g["accessors"][0]["sparse"] = serde_json::json!({
            "count": 2,
            "indices": { "bufferView": 2, "componentType": 5123 },
            "values": { "bufferView": 3 }
        });
    };
    let dir = tempfile::tempdir().unwrap();
    let mut gltf = original.clone();
    sparse(&mut gltf);
    let mesh = first_cube(dir.path(), "sparse.gltf", &gltf).unwrap_or_else(|e| panic!("{e}"));
    let bounds = mesh.bounds().unwrap();
    assert_eq!(
        bounds.max,
        DVec3::new(2.0, 3.0, 2.0),
        "the replaced corners"
    );
    assert_eq!(bounds.min, DVec3::ZERO);
    // Without a buffer view the base is zeros: the two triangles that use
    // both replaced corners and the origin are all that have an area.
    let mut zeros = gltf.clone();
    zeros["accessors"][0]
        .as_object_mut()
        .unwrap()
        .remove("bufferView");
    let mesh = first_cube(dir.path(), "zeros.gltf", &zeros).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(mesh.triangle_count(), 2);

    // What the reader would pass over, or read beyond its data.
    type Edit = fn(&mut serde_json::Value);
    let cases: [(Edit, &str); 4] = [
        (
            |g| g["accessors"][0]["sparse"]["count"] = 9.into(),
            "accessor 0 (POSITION) replaces 9 of its 8 elements sparsely",
        ),
        (
            |g| g["accessors"][0]["sparse"]["values"]["byteOffset"] = 4.into(),
            "accessor 0 (POSITION): its sparse values has 2 elements from byte 4, more than \
             buffer view 3",
        ),
        (
            // The indices read as one u32: 7 << 16 | 6.
            |g| {
                g["accessors"][0]["sparse"]["count"] = 1.into();
                g["accessors"][0]["sparse"]["indices"]["componentType"] = 5125.into();
            },
            "accessor 0 (POSITION): sparse index 0 is 458758; the indices must rise",
        ),
        (
            |g| {
                g["bufferViews"][2]["byteLength"] = 2.into();
                g["accessors"][0]["sparse"]["count"] = 2.into();
            },
            "its sparse indices has 2 elements from byte 0, more than buffer view 2 (2 bytes)",
        ),
    ];
    for (i, (edit, expected)) in cases.iter().enumerate() {
        let mut broken = gltf.clone();
        edit(&mut broken);
        let message = match first_cube(dir.path(), &format!("sparse{i}.gltf"), &broken) {
            Ok(_) => panic!("case {i} loaded; expected: {expected}"),
            Err(e) => e,
        };
        assert!(
            message.contains(expected),
            "case {i}: {message}\nexpected to contain: {expected}"
        );
    }
    // Indices that do not rise (the second buffer's two indices swapped).
    let mut swapped = bytes.clone();
    swapped.swap(0, 2);
    let mut gltf = original.clone();
    sparse(&mut gltf);
    gltf["buffers"][1]["uri"] = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&swapped)
    )
    .into();
    let message = first_cube(dir.path(), "falling.gltf", &gltf).unwrap_err();
    assert!(
        message.contains("sparse index 1 is 6; the indices must rise"),
        "{message}"
    );
}

/// A unit cube whose positions are integers of `component` (a glTF
/// component type: 5121 u8, 5123 u16) scaled by `unit` (255 and
/// `normalized` make a unit cube too), with normalized i8 normals, and
/// `KHR_mesh_quantization` declared if `declared`.
fn quantized_cube(
    component: u32,
    unit: u16,
    normalized: bool,
    declared: bool,
) -> serde_json::Value {
    use base64::Engine as _;
    let corners: Vec<[u16; 3]> = (0..8u16)
        .map(|i| [i >> 2 & 1, i >> 1 & 1, i & 1].map(|c| c * unit))
        .collect();
    let mut bytes = Vec::new();
    // Each element padded to 4 bytes, as the format asks of vertex data.
    for corner in &corners {
        for c in corner {
            if component == 5121 {
                bytes.push(*c as u8);
            } else {
                bytes.extend(c.to_le_bytes());
            }
        }
        bytes.resize(bytes.len().next_multiple_of(4), 0);
    }
    let stride = bytes.len() / 8;
    let normals_at = bytes.len();
    // Normals pointing out of the cube's centre, roughly: 127 is 1.0.
    for corner in &corners {
        for c in corner {
            bytes.push(if *c == 0 { (-73i8) as u8 } else { 73 });
        }
        bytes.push(0);
    }
    let indices_at = bytes.len();
    let faces: [[u16; 3]; 12] = [
        [0, 1, 3],
        [0, 3, 2],
        [4, 6, 7],
        [4, 7, 5],
        [0, 4, 5],
        [0, 5, 1],
        [2, 3, 7],
        [2, 7, 6],
        [0, 2, 6],
        [0, 6, 4],
        [1, 5, 7],
        [1, 7, 3],
    ];
    for i in faces.iter().flatten() {
        bytes.extend(i.to_le_bytes());
    }
    let mut gltf = serde_json::json!({
        "asset": { "version": "2.0" },
        "buffers": [{
            "byteLength": bytes.len(),
            "uri": format!(
                "data:application/octet-stream;base64,{}",
                base64::engine::general_purpose::STANDARD.encode(&bytes)
            ),
        }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": normals_at, "byteStride": stride },
            { "buffer": 0, "byteOffset": normals_at, "byteLength": 32, "byteStride": 4 },
            { "buffer": 0, "byteOffset": indices_at, "byteLength": 72 },
        ],
        "accessors": [
            { "bufferView": 0, "componentType": component, "normalized": normalized,
              "count": 8, "type": "VEC3", "min": [0, 0, 0], "max": [unit, unit, unit] },
            { "bufferView": 1, "componentType": 5120, "normalized": true,
              "count": 8, "type": "VEC3" },
            { "bufferView": 2, "componentType": 5123, "count": 36, "type": "SCALAR" },
        ],
        "meshes": [{ "primitives": [{
            "attributes": { "POSITION": 0, "NORMAL": 1 }, "indices": 2
        }] }],
        "nodes": [{ "children": [1] }, { "mesh": 0 }],
        "scenes": [{ "nodes": [0] }],
        "scene": 0,
    });
    if declared {
        gltf["extensionsUsed"] = serde_json::json!(["KHR_mesh_quantization"]);
        gltf["extensionsRequired"] = serde_json::json!(["KHR_mesh_quantization"]);
    }
    gltf
}

#[test]
fn quantized_gltf_positions_and_normals_are_read() {
    let dir = tempfile::tempdir().unwrap();
    for (component, unit, normalized) in [(5123, 1, false), (5121, 255, true), (5123, 65535, true)]
    {
        let gltf = quantized_cube(component, unit, normalized, true);
        let mesh = first_cube(dir.path(), "quantized.gltf", &gltf)
            .unwrap_or_else(|e| panic!("{component} {normalized}: {e}"));
        assert_unit_cube(&mesh);
        // The normalized i8 normal of corner 7, (73, 73, 73), is 73/127 each.
        // (The mesh keeps its vertices in its own order: find the corner.)
        let corner = mesh
            .vertices()
            .iter()
            .position(|v| (*v - DVec3::ONE).length() < 1e-6)
            .expect("corner (1, 1, 1)");
        let normal = mesh.normals().expect("the file's normals")[corner];
        assert!(
            (normal - DVec3::splat(73.0 / 127.0)).length() < 1e-6,
            "{normal}"
        );
    }
    // Not declared, integer positions break the format.
    let message = first_cube(
        dir.path(),
        "undeclared.gltf",
        &quantized_cube(5123, 1, false, false),
    )
    .unwrap_err();
    assert!(
        message.contains("accessor 0 (POSITION) holds Vec3 U16 values"),
        "{message}"
    );
    // Integer normals must be normalized.
    let mut gltf = quantized_cube(5123, 1, false, true);
    gltf["accessors"][1]["normalized"] = false.into();
    let message = first_cube(dir.path(), "raw-normals.gltf", &gltf).unwrap_err();
    assert!(
        message.contains("accessor 1 (NORMAL) holds Vec3 I8 values"),
        "{message}"
    );
}

#[test]
fn a_gltf_camera_is_checked_where_it_is_used() {
    // A file whose camera has no field of view: refused as the scene's
    // camera, while its objects import as ever.
    let mut gltf: serde_json::Value =
        serde_json::from_slice(&std::fs::read(data("cubes.gltf")).unwrap()).unwrap();
    gltf["cameras"][0]["perspective"]["yfov"] = 0.0.into();
    let dir = tempfile::tempdir().unwrap();
    write_in(dir.path(), "flat.gltf", serde_json::to_vec(&gltf).unwrap());
    let scene = |text: &str| {
        let path = write_in(dir.path(), "scene.yaml", text);
        format::load(&path)
    };
    let e = scene("camera: { file: flat.gltf }\nobjects: []\n").unwrap_err();
    assert!(
        e.to_string()
            .contains("field of view must lie strictly between 0 and 180 degrees"),
        "{e}"
    );
    scene(
        "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\n\
         objects: [ { import: { file: flat.gltf } } ]\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn gltf_buffer_uris_are_percent_decoded_and_count_as_sources() {
    // A buffer in `my buf.bin`, named `my%20buf.bin` as URIs must write it.
    let mut gltf: serde_json::Value =
        serde_json::from_slice(&std::fs::read(data("cubes.gltf")).unwrap()).unwrap();
    let uri = gltf["buffers"][0]["uri"].as_str().unwrap().to_owned();
    let base64 = uri.split_once(",").unwrap().1;
    use base64::Engine as _;
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(base64)
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    write_in(dir.path(), "my buf.bin", bytes);
    gltf["buffers"][0]["uri"] = "my%20buf.bin".into();
    let file = write_in(
        dir.path(),
        "spaced.gltf",
        serde_json::to_vec(&gltf).unwrap(),
    );
    let scene = load_gltf(&file).unwrap_or_else(|e| panic!("{e}"));
    assert!(!scene.cameras.is_empty());
    assert_eq!(scene.also_read, [dir.path().join("my buf.bin")]);
    // A scene using it and an OBJ with its material library counts all four
    // files among its sources, the files a checkpoint's fingerprint covers.
    for name in ["cube.obj", "cube.mtl"] {
        std::fs::copy(data(name), dir.path().join(name)).unwrap();
    }
    let scene_file = dir.path().join("scene.yaml");
    let graph = format::load_str(
        &format!(
            "{CAMERA}objects:\n  - mesh: {{ file: cube.obj }}\n  - import: {{ file: spaced.gltf }}\n"
        ),
        scene_file.to_str().unwrap(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<String> = graph
        .sources
        .iter()
        .map(|p| p.strip_prefix(dir.path()).unwrap().display().to_string())
        .collect();
    assert_eq!(names, ["cube.obj", "cube.mtl", "spaced.gltf", "my buf.bin"]);
}

#[test]
fn what_a_mesh_file_lacks_is_said() {
    // Good files say nothing; an OBJ whose material library is missing names
    // the path tried; a file of no triangles says so.
    for good in [
        "cube.obj",
        "octahedron.obj",
        "cube_binary.ply",
        "cube_ascii.stl",
    ] {
        let file = load_meshes(&data(good), Smoothing::AsInFile).unwrap();
        assert!(file.notes.is_empty(), "{good}: {:?}", file.notes);
    }
    let dir = tempfile::tempdir().unwrap();
    let obj = write_in(
        dir.path(),
        "lost.obj",
        "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    let file = load_meshes(&obj, Smoothing::AsInFile).unwrap();
    let tried = dir.path().join("gone.mtl").display().to_string();
    assert!(
        file.notes.len() == 1 && file.notes[0].contains(&tried),
        "{:?}",
        file.notes
    );
    assert_eq!(
        file.meshes[0].mesh.triangle_count(),
        1,
        "the mesh still loads"
    );
    // A PLY face of two vertices has no area: skipped and counted.
    let ply = write_in(
        dir.path(),
        "pair.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
         property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n\
         0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n2 0 1\n",
    );
    let file = load_meshes(&ply, Smoothing::AsInFile).unwrap();
    assert_eq!(file.meshes[0].mesh.triangle_count(), 1);
    assert_eq!(file.meshes[0].report.degenerate, 1);
    let empty = write_in(dir.path(), "points.obj", "v 0 0 0\nv 1 0 0\n");
    let file = load_meshes(&empty, Smoothing::AsInFile).unwrap();
    assert!(
        file.notes.iter().any(|n| n.contains("has no triangles")),
        "{:?}",
        file.notes
    );
}

#[test]
fn empty_truncated_and_misnamed_model_files_say_so() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, bytes: &[u8]| write_in(dir.path(), name, bytes);
    let mesh_error = |path: &Path| {
        load_meshes(path, Smoothing::AsInFile)
            .unwrap_err()
            .to_string()
    };
    let gltf_error = |path: &Path| match load_gltf(path) {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(e) => e.to_string(),
    };
    for name in ["empty.obj", "empty.ply", "empty.stl"] {
        assert!(mesh_error(&write(name, b"")).contains("the file is empty"));
    }
    for name in ["empty.gltf", "empty.glb"] {
        assert!(gltf_error(&write(name, b"")).contains("the file is empty"));
    }
    let json = std::fs::read(data("cubes.gltf")).unwrap();
    let misnamed = gltf_error(&write("json.glb", &json));
    assert!(
        misnamed.contains("starts with the bytes `glTF`"),
        "{misnamed}"
    );
    let cut = |file: &str| {
        let bytes = std::fs::read(data(file)).unwrap();
        write(&format!("cut-{file}"), &bytes[..bytes.len() - 20])
    };
    let glb = gltf_error(&cut("cubes.glb"));
    assert!(
        glb.contains("ends before its header and chunks say"),
        "{glb}"
    );
    let stl = mesh_error(&cut("cube_binary.stl"));
    assert!(
        stl.contains("ends before the triangles its header counts"),
        "{stl}"
    );
    let ply = mesh_error(&cut("cube_binary.ply"));
    assert!(
        ply.contains("element face: not a valid PLY file: it ends before the 6 `face` elements"),
        "{ply}"
    );
}

#[test]
fn an_unknown_obj_material_is_a_warning_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    write_in(dir.path(), "m.mtl", "newmtl red\nKd 1 0 0\n");
    let path = write_in(
        dir.path(),
        "m.obj",
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n\
         usemtl rde\nf 1 3 2\nusemtl blue\nf 2 1 3\n",
    );
    let file = load_meshes(&path, Smoothing::AsInFile).unwrap();
    assert_eq!(file.notes.len(), 1, "{:?}", file.notes);
    let note = &file.notes[0];
    assert!(
        note.contains("line 7: `usemtl rde` names no material (did you mean `red`?)")
            && note.contains("and 1 more"),
        "{note}"
    );
    // A file whose faces all have their materials says nothing.
    write_in(
        dir.path(),
        "m.obj",
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
    );
    assert!(
        load_meshes(&path, Smoothing::AsInFile)
            .unwrap()
            .notes
            .is_empty()
    );
}

#[test]
fn text_files_with_nan_vertices_draw_the_rest_and_say_what_was_skipped() {
    // Binary files carry NaN as bits; text files write `nan` or `inf`, which
    // ply-rs's grammar refuses. Both kinds keep the valid triangles.
    let dir = tempfile::tempdir().unwrap();
    let ply = write_in(
        dir.path(),
        "nan.ply",
        b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
         property float z\nelement face 2\nproperty list uchar int vertex_indices\n\
         end_header\n0 0 0\n1 0 0\n0 1 0\nnan 0 inf\n3 0 1 2\n3 0 1 3\n",
    );
    let file = load_meshes(&ply, Smoothing::AsInFile).unwrap();
    assert_eq!(file.meshes[0].mesh.triangle_count(), 1);
    assert_eq!(file.meshes[0].report.not_finite, 1);
    let facet = |v: &str| {
        format!(
            "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex {v}\nvertex 0 1 0\nendloop\nendfacet\n"
        )
    };
    let stl = write_in(
        dir.path(),
        "nan.stl",
        format!(
            "solid t\n{}{}endsolid t\n",
            facet("1 0 0"),
            facet("NaN 0 0")
        ),
    );
    let file = load_meshes(&stl, Smoothing::AsInFile).unwrap();
    assert_eq!(file.meshes[0].mesh.triangle_count(), 1);
    assert_eq!(file.meshes[0].report.not_finite, 1);
    // A text file that stops short says where.
    let text = std::fs::read_to_string(&ply).unwrap();
    let cut = write_in(
        dir.path(),
        "cut.ply",
        &text[..text.len() - "3 0 1 3\n".len()],
    );
    let e = load_meshes(&cut, Smoothing::AsInFile)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("it ends after 1 of them, before the 2 `face` elements"),
        "{e}"
    );
}

#[test]
fn ply_headers_that_would_stop_the_reader_are_errors() {
    // Found by fuzzing: ply-rs panicked on a count of 20 digits, and would
    // read 10^18 binary elements of no properties without end.
    let cases = [
        (
            "ply\nformat ascii 1.0\nelement vertex 77777777777777777777777\nproperty float x\nend_header\n",
            "line 3: the number 77777777777777777777",
        ),
        (
            "ply\nformat ascii 99999999999999999999.0\nend_header\n",
            "line 2: the number",
        ),
        (
            "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000000000\nend_header\n",
            "element vertex: has no properties",
        ),
        (
            "ply\nformat binary_little_endian 1.0\nelement vertex 1000000\nproperty float x\nend_header\n",
            "announces 1000000 elements, more than the file's",
        ),
    ];
    assert_mesh_errors(
        "ply",
        cases.map(|(text, expected)| (text.as_bytes().to_vec(), expected)),
    );
}

#[test]
fn obj_coordinates_keep_double_precision() {
    // In f32, 1000000.01 would be read as 1000000.0.
    let dir = tempfile::tempdir().unwrap();
    let path = write_in(
        dir.path(),
        "far.obj",
        b"v 1000000.01 0 0\nv 1000001 0 0\nv 1000000 1 0\nf 1 2 3\n",
    );
    let file = load_meshes(&path, Smoothing::AsInFile).unwrap();
    let vertices = file.meshes[0].mesh.vertices();
    assert!(vertices.iter().any(|v| v.x == 1000000.01), "{vertices:?}");
}

#[test]
fn obj_errors_that_tobj_gives_without_a_line_name_one() {
    // tobj says "scaling (w) by zero", "color parse error" or "read error"
    // and nothing more; the loader finds the line itself.
    let good = "v 0 0 0\nv 1 0 0 1\nv 0 1 0 0.5 0.5 0.5\n";
    let cases: [(&[u8], &str); 4] = [
        (
            b"v 0 0 0 0\n",
            "line 4: a vertex's weight (its fourth number) is 0",
        ),
        (b"v 0 0 0 1 2 3 4 5 6\n", "line 4: a vertex needs 3 numbers"),
        (b"v 0 0 0 1 2\n", "line 4: a vertex needs 3 numbers"),
        (b"# caf\xe9\n", "line 4: is not UTF-8 text"),
    ];
    // Each bad line goes fourth, between good vertices and a face.
    assert_mesh_errors(
        "obj",
        cases.map(|(bad, expected)| ([good.as_bytes(), bad, b"f 1 2 3\n"].concat(), expected)),
    );
}

/// Writes `contents` to `name` in `dir` and returns the path.
fn write_in(dir: &Path, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

/// Writes each case's bytes to a model file of `extension` and checks that
/// loading it fails with a message containing the expected text.
fn assert_mesh_errors<const N: usize>(extension: &str, cases: [(Vec<u8>, &str); N]) {
    let dir = tempfile::tempdir().unwrap();
    for (i, (bytes, expected)) in cases.iter().enumerate() {
        let path = write_in(dir.path(), &format!("case-{i}.{extension}"), bytes);
        let e = load_meshes(&path, Smoothing::AsInFile)
            .unwrap_err()
            .to_string();
        assert!(e.contains(expected), "case {i}: {e}");
    }
}

fn load_error(yaml: &str) -> String {
    let path = data("error-scene.yaml");
    format::load_str(yaml, path.to_str().unwrap())
        .map(|_| ())
        .unwrap_err()
        .to_string()
}

const CAMERA: &str = "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\n";

#[test]
fn model_errors_name_the_file_and_the_place() {
    let e = load_error(&format!(
        "{CAMERA}objects:\n  - mesh: {{ file: models/missing.obj }}\n"
    ));
    assert!(
        e.contains("objects[0].mesh.file: cannot use `models/missing.obj`"),
        "{e}"
    );
    assert!(
        e.contains(&format!(
            "{}: no such file",
            data("models/missing.obj").display()
        )),
        "the path tried: {e}"
    );
    // One object each: what it says, and what the error must contain.
    for (object, expected) in [
        ("mesh: { file: broken.obj }", "broken.obj: line 4: "),
        // `1 1 one`, the eighth vertex, on the file's line 18.
        ("mesh: { file: broken.ply }", "broken.ply: line 18: "),
        (
            "mesh: { file: broken.stl }",
            "broken.stl: line 5: expected `vertex`",
        ),
        (
            "import: { file: truncated.glb }",
            "truncated.glb: not a valid glTF file",
        ),
        (
            "mesh: { file: cubes.gltf }",
            "for .gltf and .glb use `import`",
        ),
    ] {
        let e = load_error(&format!("{CAMERA}objects:\n  - {object}\n"));
        assert!(e.contains(expected), "{object}: {e}");
    }
    let e = load_error("camera: { file: cubes.gltf, name: ey }\nobjects: []\n");
    assert!(
        e.contains("has no camera `ey`") && e.contains("did you mean `eye`"),
        "{e}"
    );
}

#[test]
fn degenerate_and_nan_triangles_are_skipped_and_reported() {
    let loaded = load_meshes(&data("degenerate.obj"), Smoothing::AsInFile)
        .unwrap()
        .meshes;
    assert_eq!(loaded[0].mesh.triangle_count(), 1);
    assert_eq!(
        (loaded[0].report.degenerate, loaded[0].report.not_finite),
        (1, 1)
    );
    let yaml = format!(
        "{CAMERA}lights: [{{ point: {{ position: [0, 5, 0] }} }}]\nobjects:\n  - mesh: {{ file: degenerate.obj }}\n"
    );
    let graph = format::load_str(&yaml, data("scene.yaml").to_str().unwrap()).unwrap();
    assert_eq!(graph.notes.len(), 1, "{:?}", graph.notes);
    assert!(
        graph.notes[0].contains(
            "skipped 2 of its triangles (1 without area, 1 with NaN or infinite coordinates)"
        ),
        "{}",
        graph.notes[0]
    );
}

#[test]
fn nff_scenes_load_with_their_view_and_entities() {
    let graph = format::load(&data("sample.nff")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((graph.settings.width, graph.settings.height), (48, 48));
    assert_eq!(graph.lights.len(), 2);
    assert_eq!(graph.background, Rgb::new(0.2, 0.3, 0.5));
    let kinds: Vec<&str> = graph
        .objects
        .iter()
        .map(|n| match &n.content {
            NodeContent::Shape(p) => Primitive::KIND_NAMES[p.kind_index()],
            _ => "other",
        })
        .collect();
    assert_eq!(kinds, ["sphere", "cone", "mesh", "mesh"]);
    let broken = std::fs::read_to_string(data("sample.nff"))
        .unwrap()
        .replace("s -1 0.6 0 0.6", "s -1 0.6 zero");
    let dir = tempfile::tempdir().unwrap();
    let path = write_in(dir.path(), "broken.nff", broken);
    let e = format::load(&path).unwrap_err();
    assert_eq!(e.location.map(|l| l.line), Some(19));
    assert!(e.message.contains("found `zero`"), "{e}");
}

#[test]
fn the_sample_nff_scene_renders() {
    let graph = format::load(Path::new(&data("sample.nff"))).unwrap();
    let scene = strahl::Scene::new(graph).unwrap();
    let (frame, _) =
        strahl::render::render(&scene, &strahl::render::RenderOptions::default()).unwrap();
    let lit = frame.color.iter().filter(|c| c[0] > 0.3).count();
    assert!(lit > 100);
}

// Texture coordinates and textures from model files (issue 16), against the
// files tests/data/make_textures.py writes.

/// A texel of tests/data/texels.png (column `i`, row `j` from the top) in
/// linear light.
fn texel(i: u32, j: u32) -> Rgb {
    let srgb = [40 + 60 * i, 40 + 60 * j, 200];
    Rgb::from_array(srgb.map(|c| strahl::math::srgb_to_linear(f64::from(c) / 255.0)))
}

/// The texture coordinates at the centre of texel (i, j) of an `n` × `n`
/// picture, v up.
fn texel_centre(i: u32, j: u32, n: u32) -> (f64, f64) {
    let n = f64::from(n);
    ((f64::from(i) + 0.5) / n, 1.0 - (f64::from(j) + 0.5) / n)
}

fn close(a: Rgb, b: Rgb, tolerance: f64) -> bool {
    (a - b).abs().max_element() <= tolerance
}

/// Where the ray from `origin` along `direction` meets `mesh`, as a
/// material sees it (a point, no footprint).
fn shading_point(mesh: &Mesh, origin: DVec3, direction: DVec3) -> strahl::material::ShadingPoint {
    let ray = strahl::math::Ray::new(origin, direction);
    let hit = mesh
        .intersect(&ray, f64::INFINITY)
        .unwrap_or_else(|| panic!("the ray from {origin} misses"));
    let surface = mesh.surface(&ray, &hit);
    let coords = mesh.coords(&ray, &hit, &surface);
    let view = -direction.normalize();
    let face = |n: DVec3| {
        let n = n.normalize();
        if n.dot(view) < 0.0 { -n } else { n }
    };
    strahl::material::ShadingPoint {
        point: surface.point,
        normal: face(surface.smooth.map_or(surface.normal, |s| s.normal)),
        geometric: face(surface.normal),
        from_inside: false,
        view,
        coords,
        radius: 0.0,
    }
}

/// The point of the unit quad in z = 0 at texture coordinates (u, v), seen
/// from +z (the quads of make_textures.py have u along x and v along y).
fn on_quad(mesh: &Mesh, (u, v): (f64, f64)) -> strahl::material::ShadingPoint {
    shading_point(mesh, DVec3::new(u, v, 1.0), -DVec3::Z)
}

/// The only mesh of a glTF file and its material.
fn gltf_quad(file: &str) -> (strahl::models::GltfScene, Arc<Mesh>, strahl::Material) {
    let scene = load_gltf(&data(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
    let part = &scene.nodes[0].meshes[0];
    let material = scene.materials[part.material.expect("a material")].clone();
    let mesh = part.mesh.clone();
    (scene, mesh, material)
}

/// The image of a material input's pattern.
fn image_of(pattern: Option<&strahl::texture::Pattern>) -> &strahl::texture::ImageMap {
    match pattern.map(|p| &p.kind) {
        Some(strahl::texture::PatternKind::Image(map)) => map,
        other => panic!("expected an image, found {other:?}"),
    }
}

#[test]
fn gltf_texture_coordinates_and_base_colour_texture() {
    use strahl::texture::{Filter, Mapping, Wrap};
    let (scene, mesh, material) = gltf_quad("textured_quad.gltf");
    assert!(mesh.has_uvs());
    // The quad's corner (0, 1, 0) has glTF's (0, 0), the picture's top
    // left: v up, it is (0, 1).
    let at = on_quad(&mesh, (0.01, 0.99));
    assert!(
        (at.coords.uv[0] - 0.01).abs() < 1e-6 && (at.coords.uv[1] - 0.99).abs() < 1e-6,
        "{:?}",
        at.coords.uv
    );
    let textures = material.textures.as_deref().expect("textures");
    let map = image_of(textures.color.as_ref());
    assert_eq!(map.mapping, Mapping::Uv);
    // The sampler: NEAREST and CLAMP_TO_EDGE.
    assert_eq!((map.filter, map.wrap), (Filter::Nearest, [Wrap::Clamp; 2]));
    assert_eq!(map.factor, Rgb::ONE);
    assert!(textures.specular.is_none() && textures.diffuse.is_none());
    // The top-left texel at that corner, the bottom-right at the other.
    assert!(close(material.at(&at).color, texel(0, 0), 1e-4));
    let far = material.at(&on_quad(&mesh, (0.99, 0.01))).color;
    assert!(close(far, texel(3, 3), 1e-4), "{far}");
    // Outside the quad's coordinates the edge texel stays (clamped).
    assert!(close(
        material.color,
        textures.color.as_ref().unwrap().mean(),
        1e-12
    ));
    // An embedded picture is no file read.
    assert!(scene.also_read.is_empty(), "{:?}", scene.also_read);
    assert!(
        scene.notes.iter().all(|n| !n.contains("not used")),
        "{:?}",
        scene.notes
    );
}

#[test]
fn a_glb_picture_in_a_buffer_view_is_tinted_by_its_factor_and_glows() {
    use strahl::texture::{Filter, Wrap};
    let (_, mesh, material) = gltf_quad("textured_quad.glb");
    let textures = material.textures.as_deref().expect("textures");
    let colour = image_of(textures.color.as_ref());
    // No sampler: bilinear and repeated, as glTF's default.
    assert_eq!(
        (colour.filter, colour.wrap),
        (Filter::Bilinear, [Wrap::Repeat; 2])
    );
    assert_eq!(colour.factor, Rgb::new(1.0, 0.5, 0.5));
    for (i, j) in [(0, 0), (3, 1), (2, 3)] {
        let shading = material.at(&on_quad(&mesh, texel_centre(i, j, 4)));
        let expected = texel(i, j) * Rgb::new(1.0, 0.5, 0.5);
        assert!(
            close(shading.color, expected, 1e-4),
            "{i} {j}: {}",
            shading.color
        );
        // The same picture glows by the emissive factor.
        assert!(close(shading.emission, 0.25 * texel(i, j), 1e-4), "{i} {j}");
    }
    // Both inputs share one decoded picture (both sRGB).
    let glow = image_of(textures.emission.as_ref());
    assert!(Arc::ptr_eq(&colour.texture, &glow.texture));
    assert!(close(
        material.emission,
        textures.emission.as_ref().unwrap().mean(),
        1e-12
    ));
}

#[test]
fn a_texture_transform_moves_the_lookup() {
    let (scene, mesh, material) = gltf_quad("transform_quad.gltf");
    let textures = material.textures.as_deref().expect("textures");
    assert!(image_of(textures.color.as_ref()).uv_transform.is_some());
    // offset 0.5 and scale 0.5 across: the left edge reads the picture's
    // middle, and the quad shows its right half.
    for (u, column) in [(0.05, 2), (0.45, 2), (0.55, 3), (0.95, 3)] {
        for (v, row) in [(0.9, 0), (0.1, 3)] {
            let color = material.at(&on_quad(&mesh, (u, v))).color;
            assert!(close(color, texel(column, row), 1e-4), "{u} {v}: {color}");
        }
    }
    // The picture is a file beside the model: read, and counted.
    assert_eq!(scene.also_read.len(), 1, "{:?}", scene.also_read);
    assert!(scene.also_read[0].ends_with("texels.png"));
}

/// The quad of tests/data/textured_quad.gltf as JSON, to edit.
fn quad_json() -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(data("textured_quad.gltf")).unwrap()).unwrap()
}

#[test]
fn a_gltf_emissive_factor_alone_is_the_emission() {
    let dir = tempfile::tempdir().unwrap();
    let mut gltf = quad_json();
    gltf["materials"][0]["pbrMetallicRoughness"]
        .as_object_mut()
        .unwrap()
        .remove("baseColorTexture");
    gltf["materials"][0]["emissiveFactor"] = serde_json::json!([0.5, 0.25, 0]);
    let file = write_in(dir.path(), "glow.gltf", serde_json::to_vec(&gltf).unwrap());
    let scene = load_gltf(&file).unwrap_or_else(|e| panic!("{e}"));
    let material = &scene.materials[0];
    assert_eq!(material.emission, Rgb::new(0.5, 0.25, 0.0));
    assert!(material.textures.is_none());
    gltf["materials"][0]["emissiveFactor"] = serde_json::json!([2, 0, 0]);
    let file = write_in(
        dir.path(),
        "bright.gltf",
        serde_json::to_vec(&gltf).unwrap(),
    );
    let e = load_gltf(&file).unwrap_err();
    assert_eq!(
        e.place,
        Some(strahl::models::Place::Key(
            "materials[0].emissiveFactor".into()
        ))
    );
    assert!(e.message.contains("from 0 to 1"), "{e}");
}

#[test]
fn normal_maps_tilt_alike_with_tangents_read_or_computed() {
    let (_, computed, material) = gltf_quad("normal_cube.gltf");
    let (_, read, material_read) = gltf_quad("normal_cube_tangents.gltf");
    let textures = material.textures.as_deref().expect("textures");
    let normal_map = textures.normal_map.as_ref().expect("a normal map");
    assert_eq!(normal_map.scale, 1.0);
    assert_eq!(
        normal_map.map.texture.encoding(),
        strahl::texture::Encoding::Linear
    );
    // On the +x face "right" in the picture is -z and "up" is +y; on the top
    // face right is +x and up is -z. The point is 0.2 right of and 0.1 above
    // the dome's centre, where the map leans the normal by 1.5 times that.
    let cases = [
        (
            DVec3::new(2.0, 0.1, -0.2),
            -DVec3::X,
            DVec3::new(1.0, 0.15, -0.3),
        ),
        (
            DVec3::new(0.2, 2.0, -0.1),
            -DVec3::Y,
            DVec3::new(0.3, 1.0, -0.15),
        ),
    ];
    for (origin, direction, expected) in cases {
        let at = [&computed, &read].map(|mesh| shading_point(mesh, origin, direction));
        let tangents = at.map(|a| a.coords.tangent);
        for k in 0..4 {
            assert!(
                (tangents[0][k] - tangents[1][k]).abs() < 1e-3,
                "{origin}: {tangents:?}"
            );
        }
        let computed_normal = material.at(&at[0]).normal;
        let read_normal = material_read.at(&at[1]).normal;
        assert!(
            (computed_normal - read_normal).length() < 1e-3,
            "{origin}: {computed_normal} against {read_normal}"
        );
        // The texels hold the tilt to 8 bits, at a texel's centre or not.
        let expected = expected.normalize();
        assert!(
            (read_normal - expected).length() < 0.05,
            "{origin}: {read_normal}, expected about {expected}"
        );
    }
}

#[test]
fn the_metallic_roughness_texture_maps_to_phong_per_texel() {
    let (_, mesh, material) = gltf_quad("metal_quad.gltf");
    let textures = material.textures.as_deref().expect("textures");
    assert!(textures.diffuse.is_some() && textures.specular.is_some());
    assert!(textures.reflective.is_some() && textures.color.is_none());
    let base = Rgb::new(0.9, 0.6, 0.2);
    // Texel (i, j) of metal_rough.png: metallic i (blue), roughness 1 - j
    // (green); the factors are 1.
    let cases = [
        ((0, 0), (Rgb::splat(0.9), Rgb::ZERO, 0.0)),
        // A rough metal scatters like a diffuse surface of its colour.
        ((1, 0), (Rgb::splat(0.9), Rgb::ZERO, 0.0)),
        ((0, 1), (Rgb::splat(0.9), Rgb::splat(0.5), 0.0)),
        ((1, 1), (Rgb::ZERO, base, 1.0)),
    ];
    for ((i, j), (diffuse, specular, reflective)) in cases {
        let shading = material.at(&on_quad(&mesh, texel_centre(i, j, 2)));
        assert!(
            close(shading.diffuse, diffuse, 1e-4),
            "{i} {j}: {}",
            shading.diffuse
        );
        assert!(
            close(shading.specular, specular, 1e-4),
            "{i} {j}: {}",
            shading.specular
        );
        assert!((shading.reflective - reflective).abs() < 1e-4, "{i} {j}");
        // The factor as the file's 32-bit float holds it.
        assert!(close(shading.color, base, 1e-7));
    }
    // The constants are the rule at the texture's means (metallic and
    // roughness 1/2, to the 8 bits of its coarsest level).
    assert!(
        close(material.diffuse, Rgb::splat(0.675), 5e-3),
        "{}",
        material.diffuse
    );
    assert!(
        (material.reflective - 0.25).abs() < 5e-3,
        "{}",
        material.reflective
    );
}

#[test]
fn gltf_texture_errors_name_the_element_and_the_path_tried() {
    use strahl::models::Place;
    let e = load_gltf(&data("bad_texture_index.gltf")).unwrap_err();
    assert_eq!(
        e.place,
        Some(Place::Key(
            "materials[0].pbrMetallicRoughness.baseColorTexture.index".into()
        ))
    );
    assert_eq!(e.message, "texture 7 does not exist, the file has 1");
    for (file, picture, why) in [
        ("missing_image.gltf", "no_such_picture.png", "cannot read"),
        ("corrupt_image.gltf", "corrupt.png", "corrupt.png"),
    ] {
        let e = load_gltf(&data(file)).unwrap_err();
        assert_eq!(e.place, Some(Place::Key("images[0]".into())), "{e}");
        let tried = data(picture).display().to_string();
        assert!(
            e.message.contains(&format!("(tried {tried})")) && e.message.contains(why),
            "{e}"
        );
        assert!(
            e.message
                .contains("the picture of materials[0].pbrMetallicRoughness.baseColorTexture"),
            "{e}"
        );
    }
    // Other references out of range name theirs.
    let dir = tempfile::tempdir().unwrap();
    let mut gltf = quad_json();
    gltf["textures"][0]["source"] = 3.into();
    let file = write_in(
        dir.path(),
        "source.gltf",
        serde_json::to_vec(&gltf).unwrap(),
    );
    let e = load_gltf(&file).unwrap_err();
    assert_eq!(e.place, Some(Place::Key("textures[0].source".into())));
    assert_eq!(e.message, "image 3 does not exist, the file has 1");
    let mut gltf = quad_json();
    gltf["materials"][0]["normalTexture"] = serde_json::json!({ "index": 2 });
    let file = write_in(
        dir.path(),
        "normal.gltf",
        serde_json::to_vec(&gltf).unwrap(),
    );
    let e = load_gltf(&file).unwrap_err();
    assert_eq!(
        e.place,
        Some(Place::Key("materials[0].normalTexture.index".into()))
    );
}

#[test]
fn unused_gltf_texture_features_get_notes() {
    let dir = tempfile::tempdir().unwrap();
    let mut gltf = quad_json();
    let material = &mut gltf["materials"][0];
    material["occlusionTexture"] = serde_json::json!({ "index": 0 });
    material["alphaMode"] = "MASK".into();
    material["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = 1.into();
    let file = write_in(
        dir.path(),
        "unused.gltf",
        serde_json::to_vec(&gltf).unwrap(),
    );
    let scene = load_gltf(&file).unwrap_or_else(|e| panic!("{e}"));
    let notes = scene.notes.join("\n");
    assert!(
        notes.contains("occlusion texture and its alpha mask"),
        "{notes}"
    );
    assert!(
        notes.contains("baseColorTexture: reads texture coordinates 1; only TEXCOORD_0"),
        "{notes}"
    );
    // A textured primitive without coordinates is said too.
    let mut gltf = quad_json();
    gltf["meshes"][0]["primitives"][0]["attributes"]
        .as_object_mut()
        .unwrap()
        .remove("TEXCOORD_0");
    let file = write_in(dir.path(), "bare.gltf", serde_json::to_vec(&gltf).unwrap());
    let scene = load_gltf(&file).unwrap_or_else(|e| panic!("{e}"));
    assert!(!scene.nodes[0].meshes[0].mesh.has_uvs());
    assert!(
        scene.notes.iter().any(|n| n.contains("which it lacks")),
        "{:?}",
        scene.notes
    );
}

#[test]
fn gltf_texture_coordinates_may_be_normalized_integers() {
    use base64::Engine as _;
    // TEXCOORD_0 as normalized unsigned shorts, appended to the buffer.
    let dir = tempfile::tempdir().unwrap();
    let mut gltf = quad_json();
    let uri = gltf["buffers"][0]["uri"].as_str().unwrap().to_owned();
    let (head, encoded) = uri.split_once(";base64,").unwrap();
    let mut bytes = base64::engine::general_purpose::STANDARD
        .decode(encoded)
        .unwrap();
    let offset = bytes.len();
    for (s, t) in [(0u16, 65535u16), (65535, 65535), (65535, 0), (0, 0)] {
        bytes.extend_from_slice(&s.to_le_bytes());
        bytes.extend_from_slice(&t.to_le_bytes());
    }
    let encoded = base64::engine::general_purpose::STANDARD.encode(&bytes);
    gltf["buffers"][0]["uri"] = format!("{head};base64,{encoded}").into();
    gltf["buffers"][0]["byteLength"] = bytes.len().into();
    let views = gltf["bufferViews"].as_array_mut().unwrap();
    views.push(serde_json::json!({ "buffer": 0, "byteOffset": offset, "byteLength": 16 }));
    let view = views.len() - 1;
    let accessors = gltf["accessors"].as_array_mut().unwrap();
    let mut accessor = serde_json::json!({
        "bufferView": view, "componentType": 5123, "count": 4, "type": "VEC2",
        "normalized": true
    });
    accessors.push(accessor.clone());
    let index = accessors.len() - 1;
    gltf["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = index.into();
    let file = write_in(
        dir.path(),
        "shorts.gltf",
        serde_json::to_vec(&gltf).unwrap(),
    );
    let scene = load_gltf(&file).unwrap_or_else(|e| panic!("{e}"));
    let mesh = &scene.nodes[0].meshes[0].mesh;
    let uv = on_quad(mesh, (0.25, 0.75)).coords.uv;
    assert!(
        (uv[0] - 0.25).abs() < 1e-4 && (uv[1] - 0.75).abs() < 1e-4,
        "{uv:?}"
    );
    // Not normalized, they are not allowed (without KHR_mesh_quantization).
    accessor["normalized"] = false.into();
    gltf["accessors"][index] = accessor;
    let file = write_in(dir.path(), "raw.gltf", serde_json::to_vec(&gltf).unwrap());
    let e = load_gltf(&file).unwrap_err().to_string();
    assert!(e.contains("(TEXCOORD_0) holds Vec2 U16 values"), "{e}");
}

/// The meshes of tests/data/textured.obj by their material's name in
/// textured.mtl: texels, bumpy, mapped_normal (in that order).
fn obj_quads(path: &Path) -> (strahl::models::MeshFile, Vec<Arc<Mesh>>) {
    let file = load_meshes(path, Smoothing::AsInFile).unwrap_or_else(|e| panic!("{e}"));
    let meshes = file.meshes.iter().map(|m| m.mesh.clone()).collect();
    (file, meshes)
}

#[test]
fn obj_pictures_give_colour_glow_bumps_and_normals() {
    let (file, meshes) = obj_quads(&data("textured.obj"));
    assert_eq!(meshes.len(), 3, "one mesh per material");
    assert!(meshes.iter().all(|m| m.has_uvs()));
    let material = |k: usize| file.meshes[k].material.clone().expect("a material");
    // The first quad's corner (0, 1): vt 0 1, v up as the mesh keeps it.
    let at = on_quad(&meshes[0], (0.01, 0.99));
    assert!((at.coords.uv[0] - 0.01).abs() < 1e-6 && (at.coords.uv[1] - 0.99).abs() < 1e-6);
    let texels = material(0);
    let textures = texels.textures.as_deref().expect("textures");
    assert!(textures.color.is_some() && textures.emission.is_some());
    for (i, j) in [(0, 0), (3, 1)] {
        let shading = texels.at(&on_quad(&meshes[0], texel_centre(i, j, 4)));
        assert!(close(shading.color, texel(i, j), 1e-4), "{i} {j}");
        // map_Ke times Ke 0.5.
        assert!(close(shading.emission, 0.5 * texel(i, j), 1e-4), "{i} {j}");
    }
    // map_Kd and map_Ke read one picture, decoded once.
    assert!(Arc::ptr_eq(
        &image_of(textures.color.as_ref()).texture,
        &image_of(textures.emission.as_ref()).texture
    ));
    let bumpy = material(1);
    let bump = bumpy
        .textures
        .as_deref()
        .and_then(|t| t.bump.as_ref())
        .expect("a bump map");
    assert_eq!(bump.amount, 0.5);
    let heights = image_of(Some(&bump.pattern));
    assert_eq!(
        heights.texture.encoding(),
        strahl::texture::Encoding::Linear
    );
    // The dome's slope right of its centre leans the normal to +x.
    let tilted = bumpy.at(&shading_point(
        &meshes[1],
        DVec3::new(2.7, 0.5, 1.0),
        -DVec3::Z,
    ));
    assert!(
        tilted.normal.x > 0.05 && tilted.normal.z > 0.5,
        "{}",
        tilted.normal
    );
    let mapped = material(2);
    let normal_map = mapped
        .textures
        .as_deref()
        .and_then(|t| t.normal_map.as_ref())
        .expect("a normal map");
    assert_eq!(
        normal_map.map.texture.encoding(),
        strahl::texture::Encoding::Linear
    );
    let tilted = mapped.at(&shading_point(
        &meshes[2],
        DVec3::new(4.7, 0.5, 1.0),
        -DVec3::Z,
    ));
    assert!(tilted.normal.x > 0.1, "{}", tilted.normal);
    // The library and the three pictures are sources, each once.
    let names: Vec<String> = file
        .also_read
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "textured.mtl",
            "texels.png",
            "heights.png",
            "bumps_normal.png"
        ],
        "{:?}",
        file.also_read
    );
    assert!(file.notes.is_empty(), "{:?}", file.notes);
}

#[test]
fn obj_emission_options_and_picture_failures() {
    let dir = tempfile::tempdir().unwrap();
    let obj = std::fs::read_to_string(data("textured.obj")).unwrap();
    write_in(dir.path(), "textured.obj", &obj);
    std::fs::copy(data("texels.png"), dir.path().join("texels.png")).unwrap();
    std::fs::copy(data("corrupt.png"), dir.path().join("corrupt.png")).unwrap();
    let path = dir.path().join("textured.obj");
    // Ke alone glows; -clamp on clamps; other options and maps are noted.
    write_in(
        dir.path(),
        "textured.mtl",
        "newmtl texels\nKe 0.5 0.25 0\nmap_Kd -clamp on -s 2 2 texels.png\nmap_Ks texels.png\n\
         newmtl bumpy\nbump missing.png\nnewmtl mapped_normal\n",
    );
    let file = load_meshes(&path, Smoothing::AsInFile).unwrap_or_else(|e| panic!("{e}"));
    let texels = file.meshes[0].material.clone().unwrap();
    assert_eq!(texels.emission, Rgb::new(0.5, 0.25, 0.0));
    let textures = texels.textures.as_deref().expect("textures");
    assert!(textures.emission.is_none());
    let colour = image_of(textures.color.as_ref());
    assert_eq!(colour.wrap, [strahl::texture::Wrap::Clamp; 2]);
    let notes = file.notes.join("\n");
    assert!(notes.contains("line 4: `map_Ks` is not used"), "{notes}");
    assert!(
        notes.contains("line 3: the texture option `-s` is not used"),
        "{notes}"
    );
    // A picture that cannot be read leaves the material without it.
    assert!(
        notes.contains("line 6: `bump missing.png`: cannot read `missing.png`"),
        "{notes}"
    );
    assert!(file.meshes[1].material.as_ref().unwrap().textures.is_none());
    // One that is read but cannot be decoded is an error at its line.
    write_in(
        dir.path(),
        "textured.mtl",
        "newmtl texels\n\nmap_Kd corrupt.png\n",
    );
    let e = load_meshes(&path, Smoothing::AsInFile).unwrap_err();
    assert_eq!(e.place, Some(strahl::models::Place::Line(3)), "{e}");
    assert!(e.file.ends_with("textured.mtl"), "{e}");
    assert!(e.message.starts_with("`map_Kd corrupt.png` (tried "), "{e}");
}

#[test]
fn ply_texture_coordinates_as_u_v_or_s_t() {
    for file in ["textured.ply", "textured_st.ply"] {
        let mesh = only_mesh(file, Smoothing::AsInFile);
        assert!(mesh.has_uvs(), "{file}");
        for (u, v) in [(0.25, 0.75), (0.9, 0.2)] {
            let uv = on_quad(&mesh, (u, v)).coords.uv;
            assert!(
                (f64::from(uv[0]) - u).abs() < 1e-6 && (f64::from(uv[1]) - v).abs() < 1e-6,
                "{file}: {uv:?} at {u} {v}"
            );
        }
    }
    // Without texture coordinates, none.
    assert!(!only_mesh("cube_ascii.ply", Smoothing::AsInFile).has_uvs());
}
