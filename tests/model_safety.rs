//! Hostile model files (issue 21, parts 4, 5, 6, 7 and 10): small files that
//! state sizes they do not hold, references outside the model's folder,
//! special files in place of regular ones, one file under many spellings,
//! and values the scene format refuses. Each is made here, in a temporary
//! folder, and must be refused (or loaded) quickly, with a message that says
//! where and why and tells nothing of files outside the model's folder.

use base64::Engine as _;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};
use strahl::format::{self, LoadOptions};
use strahl::geometry::{Mesh, Primitive};
use strahl::input::AllowedPaths;
use strahl::models::{GltfNode, ModelOptions, Smoothing, load_gltf, load_gltf_with, load_meshes};
use strahl::scene::NodeContent;

fn write(dir: &Path, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
    let path = dir.join(name);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&path, contents).unwrap();
    path
}

fn data_uri(bytes: &[u8]) -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

/// One triangle's corners as glTF floats.
fn triangle_bytes() -> Vec<u8> {
    [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect()
}

/// A glTF file of one mesh of `primitives`, in one node of one scene, over
/// the `accessors`, buffer `views` and `buffers` given.
fn one_mesh(
    buffers: serde_json::Value,
    views: serde_json::Value,
    accessors: serde_json::Value,
    primitives: serde_json::Value,
) -> serde_json::Value {
    json!({
        "asset": { "version": "2.0" },
        "buffers": buffers,
        "bufferViews": views,
        "accessors": accessors,
        "meshes": [{ "primitives": primitives }],
        "nodes": [{ "mesh": 0 }],
        "scenes": [{ "nodes": [0] }],
        "scene": 0
    })
}

/// A glTF file of one triangle whose buffer is `uri`.
fn triangle_gltf(uri: &str) -> serde_json::Value {
    one_mesh(
        json!([{ "byteLength": 36, "uri": uri }]),
        json!([{ "buffer": 0, "byteOffset": 0, "byteLength": 36 }]),
        json!([{ "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0] }]),
        json!([{ "attributes": { "POSITION": 0 } }]),
    )
}

fn gltf_error(path: &Path) -> String {
    match load_gltf(path) {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(e) => e.to_string(),
    }
}

fn mesh_error(path: &Path) -> String {
    load_meshes(path, Smoothing::AsInFile)
        .map(|_| ())
        .unwrap_err()
        .to_string()
}

/// Runs `f` on a thread and fails the test if it takes longer than `limit`
/// (a read of a FIFO would wait for ever; one of /dev/zero would not end).
fn within<T: Send + 'static>(limit: Duration, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(limit)
        .unwrap_or_else(|_| panic!("did not finish within {limit:?}"))
}

/// Every mesh under `node`, in order.
fn meshes(node: &strahl::Node, out: &mut Vec<Arc<Mesh>>) {
    match &node.content {
        NodeContent::Shape(Primitive::Mesh(m)) => out.push(m.clone()),
        NodeContent::Group(children) => children.iter().for_each(|c| meshes(c, out)),
        _ => {}
    }
}

/// Every mesh of the glTF nodes `nodes` and their descendants, in order.
fn gltf_meshes(nodes: &[GltfNode], out: &mut Vec<Arc<Mesh>>) {
    for node in nodes {
        out.extend(node.meshes.iter().map(|part| part.mesh.clone()));
        gltf_meshes(&node.children, out);
    }
}

const CAMERA: &str = "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\n";

// --- Part 4: sizes a file states are checked against what it holds ---

/// A glTF whose one primitive's positions are a sparse accessor of `count`
/// elements without a buffer view: zeros but for the first, whose index and
/// value the first buffer holds.
fn sparse_positions(buffers: serde_json::Value, count: u64) -> serde_json::Value {
    one_mesh(
        buffers,
        json!([{ "buffer": 0, "byteOffset": 0, "byteLength": 4 },
               { "buffer": 0, "byteOffset": 4, "byteLength": 12 }]),
        json!([{ "componentType": 5126, "count": count, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 1],
                 "sparse": { "count": 1,
                             "indices": { "bufferView": 0, "componentType": 5125 },
                             "values": { "bufferView": 1 } } }]),
        json!([{ "attributes": { "POSITION": 0 } }]),
    )
}

#[test]
fn a_sparse_accessor_without_data_cannot_stand_for_gigabytes() {
    // 300 million positions, all zeros but one: 7 GB from a 700-byte file.
    let mut bytes = 0u32.to_le_bytes().to_vec();
    bytes.extend(triangle_bytes()[..12].iter());
    let buffers = json!([{ "byteLength": 16, "uri": data_uri(&bytes) }]);
    let gltf = sparse_positions(buffers, 300_000_000);
    let dir = tempfile::tempdir().unwrap();
    let text = serde_json::to_vec(&gltf).unwrap();
    assert!(text.len() < 1000, "{} bytes", text.len());
    let path = write(dir.path(), "sparse.gltf", text);
    let start = Instant::now();
    let e = gltf_error(&path);
    assert!(
        e.contains("accessor 0 (POSITION) has 300000000 elements of 12 bytes and no buffer view")
            && e.contains("more than the file's buffers hold (16 bytes)"),
        "{e}"
    );
    assert!(start.elapsed() < Duration::from_secs(5));
}

#[test]
fn buffers_that_share_their_bytes_count_once_for_a_sparse_accessor() {
    // 5000 buffers naming one 16-byte file are 16 bytes, not 80 000.
    let mut bytes = 0u32.to_le_bytes().to_vec();
    bytes.extend(triangle_bytes()[..12].iter());
    let buffers: Vec<_> = (0..5000)
        .map(|_| json!({ "byteLength": 16, "uri": "same.bin" }))
        .collect();
    let gltf = sparse_positions(json!(buffers), 5000);
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "same.bin", &bytes);
    let path = write(
        dir.path(),
        "shared.gltf",
        serde_json::to_vec(&gltf).unwrap(),
    );
    let e = gltf_error(&path);
    assert!(
        e.contains("more than the file's buffers hold (16 bytes)"),
        "{e}"
    );
}

#[test]
fn a_glb_header_cannot_claim_more_bytes_than_the_file_has() {
    let dir = tempfile::tempdir().unwrap();
    let mut header = b"glTF".to_vec();
    header.extend(2u32.to_le_bytes());
    header.extend(0xffff_fff0u32.to_le_bytes());
    let path = write(dir.path(), "huge.glb", &header);
    let e = gltf_error(&path);
    assert!(
        e.contains("its header says it has 4294967280 bytes, but it has 12")
            && e.contains("ends before its header and chunks say"),
        "{e}"
    );
    // A length too short for the header itself (the crate would subtract
    // the header's size from it).
    let mut short = b"glTF".to_vec();
    short.extend(2u32.to_le_bytes());
    short.extend(8u32.to_le_bytes());
    short.extend([0u8; 8]);
    let e = gltf_error(&write(dir.path(), "short.glb", &short));
    assert!(e.contains("too few for the header and a chunk"), "{e}");
}

/// A binary PLY of one triangle with an element strahl does not use between
/// its vertices and its face: `junk` is that element's header lines and
/// `junk_data` its bytes.
fn ply_with(junk: &str, junk_data: &[u8]) -> Vec<u8> {
    let mut bytes = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
         property float y\nproperty float z\n{junk}element face 1\n\
         property list uchar int vertex_indices\nend_header\n"
    )
    .into_bytes();
    bytes.extend(triangle_bytes());
    bytes.extend(junk_data);
    bytes.push(3);
    for i in 0..3i32 {
        bytes.extend(i.to_le_bytes());
    }
    bytes
}

#[test]
fn a_ply_element_of_millions_of_tiny_records_is_passed_over() {
    // 20 million one-byte records: read as ply-rs's maps of names, they
    // took gigabytes.
    let dir = tempfile::tempdir().unwrap();
    let bytes = ply_with(
        "element junk 20000000\nproperty uchar j\n",
        &vec![7u8; 20_000_000],
    );
    let path = write(dir.path(), "junk.ply", bytes);
    let start = Instant::now();
    let file = load_meshes(&path, Smoothing::AsInFile).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(file.meshes[0].mesh.triangle_count(), 1);
    // Records with lists have no fixed size: read (in batches) and dropped.
    let bytes = ply_with(
        "element junk 2000000\nproperty list uchar uchar j\n",
        &vec![0u8; 2_000_000],
    );
    let path = write(dir.path(), "lists.ply", bytes);
    let file = load_meshes(&path, Smoothing::AsInFile).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(file.meshes[0].mesh.triangle_count(), 1);
    assert!(start.elapsed() < Duration::from_secs(30));
}

#[test]
fn ply_counts_are_checked_against_the_bytes_each_record_needs() {
    // 1000 records of four bytes each cannot fit in the 100 bytes there are,
    // though 1000 one-byte records might.
    let dir = tempfile::tempdir().unwrap();
    let bytes = ply_with("element junk 1000\nproperty int j\n", &[0u8; 100]);
    let e = mesh_error(&write(dir.path(), "short.ply", bytes));
    assert!(
        e.contains("element junk: announces 1000 elements, more than the file's")
            && e.contains("at least 4 bytes each"),
        "{e}"
    );
}

/// A buffer with one triangle's corners (36 bytes) followed by `indices`
/// as u16.
fn triangle_and_indices(indices: &[u16]) -> Vec<u8> {
    let mut bytes = triangle_bytes();
    for i in indices {
        bytes.extend(i.to_le_bytes());
    }
    bytes.resize(bytes.len().next_multiple_of(4), 0);
    bytes
}

#[test]
fn a_large_accessor_shared_by_primitives_of_their_own_indices_is_decoded_once() {
    // 100 000 vertices (1.2 MB) under 2000 primitives, each with an index
    // accessor of its own: decoded for each, the vertices would be 200
    // million, far over what the file pays for; decoded once, they load.
    let vertices = 100_000u32;
    let mut bin: Vec<u8> = (0..vertices)
        .flat_map(|i| [i as f32, (i % 7 * (i % 7) % 7) as f32, 0.0])
        .flat_map(f32::to_le_bytes)
        .collect();
    let positions_len = bin.len();
    bin.extend([0u16, 1, 2].iter().flat_map(|i| i.to_le_bytes()));
    bin.resize(bin.len().next_multiple_of(4), 0);
    let mut accessors = vec![
        json!({ "bufferView": 0, "componentType": 5126, "count": vertices,
        "type": "VEC3", "min": [0, 0, 0], "max": [f64::from(vertices - 1), 6, 0] }),
    ];
    accessors.extend(
        (0..2000).map(
            |_| json!({ "bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR" }),
        ),
    );
    let primitives: Vec<_> = (1..=2000)
        .map(|i| json!({ "attributes": { "POSITION": 0 }, "indices": i }))
        .collect();
    let gltf = one_mesh(
        json!([{ "byteLength": bin.len(), "uri": "shared.bin" }]),
        json!([{ "buffer": 0, "byteOffset": 0, "byteLength": positions_len },
               { "buffer": 0, "byteOffset": positions_len, "byteLength": 6 }]),
        json!(accessors),
        json!(primitives),
    );
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "shared.bin", bin);
    let path = write(dir.path(), "large.gltf", serde_json::to_vec(&gltf).unwrap());
    let scene = load_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut found = Vec::new();
    gltf_meshes(&scene.nodes, &mut found);
    assert_eq!(found.len(), 2000);
    assert!(found.iter().all(|m| m.triangle_count() == 1));
}

#[test]
fn one_accessor_used_by_thousands_of_primitives_makes_one_mesh() {
    let bytes = triangle_and_indices(&[0, 1, 2]);
    let primitives: Vec<_> = (0..5000)
        .map(|_| json!({ "attributes": { "POSITION": 0 }, "indices": 1 }))
        .collect();
    let gltf = one_mesh(
        json!([{ "byteLength": bytes.len(), "uri": data_uri(&bytes) }]),
        json!([{ "buffer": 0, "byteOffset": 0, "byteLength": 36 },
               { "buffer": 0, "byteOffset": 36, "byteLength": 6 }]),
        json!([
            { "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
              "min": [0, 0, 0], "max": [1, 1, 0] },
            { "bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR" }]),
        json!(primitives),
    );
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        "shared.gltf",
        serde_json::to_vec(&gltf).unwrap(),
    );
    let scene = load_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut found = Vec::new();
    gltf_meshes(&scene.nodes, &mut found);
    assert_eq!(found.len(), 5000);
    assert!(found.iter().all(|m| Arc::ptr_eq(m, &found[0])));
}

#[test]
fn accessors_combined_differently_by_many_primitives_are_bounded() {
    // 30000 indices (60 KB) shared by 2000 primitives, each with its own
    // accessor (over the same three corners): 20 million triangles.
    let indices: Vec<u16> = (0..30_000).map(|i| (i % 3) as u16).collect();
    let bytes = triangle_and_indices(&indices);
    let mut accessors: Vec<_> = (0..2000)
        .map(|_| {
            json!({ "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                    "min": [0, 0, 0], "max": [1, 1, 0] })
        })
        .collect();
    accessors.push(
        json!({ "bufferView": 1, "componentType": 5123, "count": 30_000,
                           "type": "SCALAR" }),
    );
    let primitives: Vec<_> = (0..2000)
        .map(|i| json!({ "attributes": { "POSITION": i }, "indices": 2000 }))
        .collect();
    let gltf = one_mesh(
        json!([{ "byteLength": bytes.len(), "uri": data_uri(&bytes) }]),
        json!([{ "buffer": 0, "byteOffset": 0, "byteLength": 36 },
               { "buffer": 0, "byteOffset": 36, "byteLength": 60_000 }]),
        json!(accessors),
        json!(primitives),
    );
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        "combined.gltf",
        serde_json::to_vec(&gltf).unwrap(),
    );
    let start = Instant::now();
    let e = gltf_error(&path);
    assert!(
        e.contains("its accessors are combined by too many primitives"),
        "{e}"
    );
    assert!(start.elapsed() < Duration::from_secs(10));
}

#[test]
fn a_model_file_is_bounded_by_the_scene_size_limit() {
    let dir = tempfile::tempdir().unwrap();
    let comment = format!("# {}\n", "x".repeat(200));
    let path = write(
        dir.path(),
        "t.obj",
        format!("{comment}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
    );
    let options = ModelOptions {
        max_file_bytes: 10,
        ..ModelOptions::default()
    };
    let e = strahl::models::load_meshes_with(&path, Smoothing::AsInFile, &options)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("more than the limit of 10 (raise it with --max-scene-size)"),
        "{e}"
    );
    // The scene's limit applies to the models it names.
    let scene = write(
        dir.path(),
        "scene.yaml",
        format!("{CAMERA}objects: [ {{ mesh: {{ file: t.obj }} }} ]\n"),
    );
    let limits = strahl::Limits {
        max_scene_bytes: 150,
        ..strahl::Limits::default()
    };
    let e = format::load_with(&scene, &limits).unwrap_err().to_string();
    assert!(
        e.contains("cannot use `t.obj`") && e.contains("limit of 150"),
        "{e}"
    );
}

// --- Part 5: a model reads only inside its own folder tree ---

#[test]
fn gltf_buffers_outside_the_models_folder_are_refused_without_a_word_about_them() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "secret.bin", vec![1u8; 4096]);
    let models = dir.path().join("a/b/models");
    let mut messages = Vec::new();
    for (i, uri) in [
        "../../../secret.bin",
        "../../../missing.bin",
        "../../../../../../../../etc/passwd",
        "/etc/passwd",
        "%2Fetc%2Fpasswd",
        "..%2F..%2F..%2Fsecret.bin",
        "/proc/self/environ",
    ]
    .iter()
    .enumerate()
    {
        let path = write(
            &models,
            &format!("m{i}.gltf"),
            serde_json::to_vec(&triangle_gltf(uri)).unwrap(),
        );
        let e = gltf_error(&path);
        assert!(
            e.contains("buffers[0]: `") && e.contains("` is outside the model's folder"),
            "{uri}: {e}"
        );
        for telling in ["bytes", "no such file", "permission"] {
            assert!(!e.contains(telling), "{uri}: {e}");
        }
        messages.push(e.replace(&format!("m{i}.gltf"), "m.gltf"));
    }
    // Whether a file outside exists is not told: the two say the same but
    // for the name.
    assert_eq!(messages[0].replace("secret", "missing"), messages[1]);
    // Data URIs and files beside the model are read as ever.
    let path = write(
        &models,
        "inline.gltf",
        serde_json::to_vec(&triangle_gltf(&data_uri(&triangle_bytes()))).unwrap(),
    );
    load_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    write(&models, "sub/tri.bin", triangle_bytes());
    let path = write(
        &models,
        "beside.gltf",
        serde_json::to_vec(&triangle_gltf("sub/../sub/tri.bin")).unwrap(),
    );
    let scene = load_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.also_read.len(), 1);
}

#[test]
fn allow_path_opens_another_folder_to_models() {
    let dir = tempfile::tempdir().unwrap();
    let shared = dir.path().join("shared");
    write(&shared, "tri.bin", triangle_bytes());
    let gltf = write(
        &dir.path().join("models"),
        "m.gltf",
        serde_json::to_vec(&triangle_gltf("../shared/tri.bin")).unwrap(),
    );
    assert!(gltf_error(&gltf).contains("outside the model's folder"));
    let options = ModelOptions {
        allowed: AllowedPaths::new(std::slice::from_ref(&shared)).unwrap(),
        ..ModelOptions::default()
    };
    load_gltf_with(&gltf, &options).unwrap_or_else(|e| panic!("{e}"));
    // Through the scene loader, as `--allow-path` fills it.
    let scene = write(
        dir.path(),
        "scene.yaml",
        format!("{CAMERA}objects: [ {{ import: {{ file: models/m.gltf }} }} ]\n"),
    );
    let e = format::load(&scene).unwrap_err().to_string();
    assert!(
        e.contains("`../shared/tri.bin` is outside the model's folder")
            && e.contains("--allow-path"),
        "{e}"
    );
    let options = LoadOptions {
        allowed: AllowedPaths::new(&[shared]).unwrap(),
        ..LoadOptions::default()
    };
    format::load_with_options(&scene, &options).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn obj_material_libraries_outside_the_models_folder_are_not_read() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "secret.mtl", "newmtl red\nKd 1 0 0\n");
    let models = dir.path().join("models");
    for library in ["../secret.mtl", "/etc/shadow", "/proc/self/environ"] {
        let obj = write(
            &models,
            "m.obj",
            format!("mtllib {library}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n"),
        );
        let file = load_meshes(&obj, Smoothing::AsInFile).unwrap_or_else(|e| panic!("{e}"));
        assert!(file.meshes[0].material.is_none(), "{library}");
        assert!(file.also_read.is_empty(), "{library}");
        let note = file.notes.join("\n");
        assert!(
            note.contains(&format!("`{library}` is outside the model's folder")),
            "{note}"
        );
        assert!(
            !note.contains("permission") && !note.contains("no such"),
            "{note}"
        );
    }
}

#[test]
fn the_scene_itself_may_name_models_anywhere() {
    let dir = tempfile::tempdir().unwrap();
    write(
        &dir.path().join("models"),
        "t.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    let scene = write(
        &dir.path().join("scenes"),
        "scene.yaml",
        format!("{CAMERA}objects: [ {{ mesh: {{ file: ../models/t.obj }} }} ]\n"),
    );
    format::load(&scene).unwrap_or_else(|e| panic!("{e}"));
}

// --- Part 6: inputs are regular files, read with a bound ---

#[cfg(unix)]
fn fifo(path: &Path) {
    let status = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .unwrap();
    assert!(status.success());
}

#[cfg(unix)]
#[test]
fn fifos_are_refused_without_waiting() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().to_path_buf();
    fifo(&root.join("lib.mtl"));
    fifo(&root.join("buf.bin"));
    fifo(&root.join("fifo.obj"));
    fifo(&root.join("fifo.yaml"));
    let obj = write(
        &root,
        "m.obj",
        "mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    let gltf = write(
        &root,
        "m.gltf",
        serde_json::to_vec(&triangle_gltf("buf.bin")).unwrap(),
    );
    let limit = Duration::from_secs(20);
    let file = within(limit, move || load_meshes(&obj, Smoothing::AsInFile)).unwrap();
    assert!(
        file.notes
            .join("\n")
            .contains("not a regular file (a FIFO)"),
        "{:?}",
        file.notes
    );
    let e = within(limit, move || gltf_error(&gltf));
    assert!(e.contains("buffers[0]") && e.contains("a FIFO"), "{e}");
    let model = root.join("fifo.obj");
    let e = within(limit, move || mesh_error(&model));
    assert!(e.contains("not a regular file (a FIFO)"), "{e}");
    let scene = root.join("fifo.yaml");
    let e = within(limit, move || format::load(&scene).unwrap_err().to_string());
    assert!(e.contains("not a regular file (a FIFO)"), "{e}");
}

#[cfg(target_os = "linux")]
#[test]
fn devices_are_refused_rather_than_read_without_end() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().to_path_buf();
    let limit = Duration::from_secs(20);
    // A device as the scene: refused by its handle, not read past the limit.
    let scene = root.join("zero.yaml");
    std::os::unix::fs::symlink("/dev/zero", &scene).unwrap();
    let e = within(limit, move || format::load(&scene).unwrap_err().to_string());
    assert!(e.contains("not a regular file (a device)"), "{e}");
    // As a material library or buffer: outside the model's folder, and a
    // device where its folder is allowed.
    let obj = write(
        &root,
        "m.obj",
        "mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    let gltf = write(
        &root,
        "m.gltf",
        serde_json::to_vec(&triangle_gltf("/dev/zero")).unwrap(),
    );
    let dev = ModelOptions {
        allowed: AllowedPaths::new(&[PathBuf::from("/dev")]).unwrap(),
        ..ModelOptions::default()
    };
    let (o, g) = (obj.clone(), gltf.clone());
    let (notes, e) = within(limit, move || {
        let notes = load_meshes(&o, Smoothing::AsInFile).unwrap().notes;
        (notes, gltf_error(&g))
    });
    assert!(
        notes.join("\n").contains("outside the model's folder"),
        "{notes:?}"
    );
    assert!(e.contains("outside the model's folder"), "{e}");
    let (notes, e) = within(limit, move || {
        let notes = strahl::models::load_meshes_with(&obj, Smoothing::AsInFile, &dev)
            .unwrap()
            .notes;
        let e = load_gltf_with(&gltf, &dev)
            .map(|_| ())
            .unwrap_err()
            .to_string();
        (notes, e)
    });
    assert!(notes.join("\n").contains("a device"), "{notes:?}");
    assert!(e.contains("a device"), "{e}");
}

// --- Part 7: one file under many spellings is read once ---

#[test]
fn a_mesh_file_under_several_spellings_is_read_and_stored_once() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "m.obj",
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
    );
    write(
        dir.path(),
        "n.obj",
        "mtllib ./m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
    );
    write(dir.path(), "m.mtl", "newmtl red\nKd 1 0 0\n");
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let scene = write(
        dir.path(),
        "scene.yaml",
        format!(
            "{CAMERA}objects:\n  - mesh: {{ file: m.obj }}\n  - mesh: {{ file: sub/../m.obj }}\n\
             \x20 - mesh: {{ file: ./m.obj }}\n  - mesh: {{ file: n.obj }}\n"
        ),
    );
    let graph = format::load(&scene).unwrap_or_else(|e| panic!("{e}"));
    let mut found = Vec::new();
    for object in &graph.objects {
        meshes(object, &mut found);
    }
    assert_eq!(found.len(), 4);
    assert!(Arc::ptr_eq(&found[0], &found[1]) && Arc::ptr_eq(&found[0], &found[2]));
    let names: Vec<String> = graph
        .sources
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["m.obj", "m.mtl", "n.obj"]);
    // The default material, and the library's red once for each file.
    assert_eq!(graph.materials.len(), 3);
}

#[test]
fn a_gltf_file_under_several_spellings_is_imported_once() {
    let dir = tempfile::tempdir().unwrap();
    let mut gltf = triangle_gltf(&data_uri(&triangle_bytes()));
    gltf["materials"] = json!([{ "pbrMetallicRoughness": { "baseColorFactor": [1, 0, 0, 1] } }]);
    gltf["meshes"][0]["primitives"][0]["material"] = 0.into();
    write(dir.path(), "m.gltf", serde_json::to_vec(&gltf).unwrap());
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let scene = write(
        dir.path(),
        "scene.yaml",
        format!(
            "{CAMERA}objects:\n  - import: {{ file: m.gltf }}\n  - import: {{ file: sub/../m.gltf }}\n"
        ),
    );
    let graph = format::load(&scene).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(graph.materials.len(), 2, "the default and the file's one");
    assert_eq!(graph.sources.len(), 1);
}

// --- Part 10: every format's values pass the scene format's checks ---

#[test]
fn mtl_values_the_scene_format_refuses_are_errors_at_their_line() {
    let dir = tempfile::tempdir().unwrap();
    for (statement, expected) in [
        (
            "Kd -1 0 0",
            "line 3: `Kd`: colour components must not be negative",
        ),
        ("d 7", "line 3: `d`: expected a number from 0 to 1, found 7"),
        (
            "Ni -3",
            "line 3: `Ni`: the index of refraction must be positive, found -3",
        ),
        (
            "Ns -1",
            "line 3: `Ns`: shininess must not be negative, found -1",
        ),
        ("Ks 0 nan 0", "line 3: `Ks`: numbers must be finite"),
    ] {
        write(
            dir.path(),
            "m.mtl",
            format!("# bad\nnewmtl red\n{statement}\n"),
        );
        let obj = write(
            dir.path(),
            "m.obj",
            "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
        );
        let e = mesh_error(&obj);
        assert!(
            e.contains(&format!("m.mtl: {expected}")),
            "{statement}: {e}"
        );
    }
}

#[test]
fn mtl_values_exporters_write_loosely_are_adjusted_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "m.mtl",
        "newmtl glass\nKd 0.5\nNi 0\nd 1.000001\nillum 2\n",
    );
    let obj = write(
        dir.path(),
        "m.obj",
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl glass\nf 1 2 3\n",
    );
    let file = load_meshes(&obj, Smoothing::AsInFile).unwrap_or_else(|e| panic!("{e}"));
    let m = file.meshes[0].material.as_ref().unwrap();
    // One number is a grey (tobj's own reader panicked on it).
    assert_eq!(m.color, strahl::math::Rgb::splat(0.5));
    assert_eq!((m.ior, m.transparency), (1.0, 0.0));
    let notes = file.notes.join("\n");
    assert!(
        notes.contains("m.mtl: line 3: `Ni 0` is read as 1"),
        "{notes}"
    );
    assert!(
        notes.contains("m.mtl: line 4: `d 1.000001` is read as 1"),
        "{notes}"
    );
}

#[test]
fn gltf_values_out_of_range_are_errors_naming_the_element() {
    type Edit = fn(&mut serde_json::Value);
    let cases: [(Edit, &str); 6] = [
        (
            |g| {
                g["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] =
                    json!([-0.5, 0, 0, 1])
            },
            "materials[0].pbrMetallicRoughness.baseColorFactor: expected 4 numbers from 0 to 1",
        ),
        (
            |g| {
                g["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = json!([1.5, 0, 0, 1])
            },
            "materials[0].pbrMetallicRoughness.baseColorFactor: expected 4 numbers from 0 to 1",
        ),
        (
            |g| g["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = json!(-1),
            "materials[0].pbrMetallicRoughness.metallicFactor: expected a number from 0 to 1",
        ),
        (
            |g| g["materials"][0]["extensions"] = json!({ "KHR_materials_ior": { "ior": 0.5 } }),
            "materials[0].extensions.KHR_materials_ior.ior: the index of refraction must be at \
             least 1",
        ),
        (
            |g| g["extensions"]["KHR_lights_punctual"]["lights"][0]["color"] = json!([-1, 1, 1]),
            "extensions.KHR_lights_punctual.lights[0].color: expected 3 numbers from 0 to 1",
        ),
        (
            |g| g["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = json!(-2),
            "extensions.KHR_lights_punctual.lights[0].intensity: the intensity must not be \
             negative",
        ),
    ];
    let mut base = triangle_gltf(&data_uri(&triangle_bytes()));
    base["materials"] = json!([{ "pbrMetallicRoughness": {} }]);
    base["extensionsUsed"] = json!(["KHR_lights_punctual", "KHR_materials_ior"]);
    base["extensions"] = json!({ "KHR_lights_punctual": { "lights": [{ "type": "point" }] } });
    base["nodes"] =
        json!([{ "mesh": 0 }, { "extensions": { "KHR_lights_punctual": { "light": 0 } } }]);
    base["scenes"] = json!([{ "nodes": [0, 1] }]);
    let dir = tempfile::tempdir().unwrap();
    let fine = write(dir.path(), "fine.gltf", serde_json::to_vec(&base).unwrap());
    assert_eq!(
        load_gltf(&fine)
            .unwrap_or_else(|e| panic!("{e}"))
            .lights
            .len(),
        1
    );
    for (i, (edit, expected)) in cases.iter().enumerate() {
        let mut gltf = base.clone();
        edit(&mut gltf);
        let path = write(
            dir.path(),
            &format!("case{i}.gltf"),
            serde_json::to_vec(&gltf).unwrap(),
        );
        let e = gltf_error(&path);
        assert!(e.contains(expected), "case {i}: {e}");
    }
    // An index of refraction of 0, which the extension allows, is noted.
    let mut gltf = base.clone();
    gltf["materials"][0]["extensions"] = json!({ "KHR_materials_ior": { "ior": 0 } });
    let path = write(dir.path(), "ior0.gltf", serde_json::to_vec(&gltf).unwrap());
    let scene = load_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.materials[0].ior, 1.0);
    assert!(
        scene
            .notes
            .iter()
            .any(|n| n.contains("index of refraction of 0"))
    );
}

fn nff_error(text: &str) -> strahl::format::LoadError {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "s.nff", text);
    *format::load(&path).unwrap_err()
}

const VIEW: &str = "v\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nresolution 8 8\n";

#[test]
fn nff_values_the_scene_format_refuses_are_errors_at_their_line() {
    for (line, expected) in [
        (
            "s 0 0 0 -1",
            "the sphere's radius must not be negative, found -1",
        ),
        (
            "f 1 0 0 0.5 0.5 3 2 1",
            "`f`: T: expected a number from 0 to 1, found 2",
        ),
        (
            "f 1 -1 0 0.5 0.5 3 0 1",
            "`f`: the colour: colour components must not be negative",
        ),
        (
            "f 1 0 0 0.5 1.5 3 0 1",
            "`f`: Ks (the share reflected): expected a number from 0 to 1",
        ),
        (
            "f 1 0 0 0.5 0.5 3 0 -1",
            "`f`: ior: the index of refraction must be positive",
        ),
        (
            "l 1 1 1 -1 0 0",
            "the light's colour: colour components must not be negative",
        ),
        (
            "b 0 -1 0",
            "the background: colour components must not be negative",
        ),
    ] {
        let e = nff_error(&format!("{VIEW}{line}\n"));
        assert_eq!(e.location.map(|l| l.line), Some(8), "{line}: {e}");
        assert!(e.message.contains(expected), "{line}: {e}");
    }
    // The view's errors name the line of what is wrong.
    let e = nff_error(&VIEW.replace("at 0 0 0", "at 0 0 -5"));
    assert_eq!(e.location.map(|l| l.line), Some(3), "{e}");
    assert!(
        e.message
            .contains("the view: the camera's position equals look_at"),
        "{e}"
    );
    let e = nff_error(&VIEW.replace("up 0 1 0", "up 0 0 1"));
    assert_eq!(e.location.map(|l| l.line), Some(4), "{e}");
    let e = nff_error(&VIEW.replace("angle 40", "angle 190"));
    assert_eq!(e.location.map(|l| l.line), Some(5), "{e}");
}

#[test]
fn obj_face_indices_out_of_any_range_are_errors_at_their_line() {
    let dir = tempfile::tempdir().unwrap();
    let good = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
    for (face, expected) in [
        (
            "f 1 2 -9223372036854775808",
            "`-9223372036854775808` names vertex -9223372036854775808",
        ),
        (
            "f 1 2 9223372036854775807",
            "`9223372036854775807` names vertex 9223372036854775807, but the file defines 3",
        ),
        ("f 1 2 99999999999999999999", "found `99999999999999999999`"),
        (
            "f 1/-9223372036854775807 2/1 3/1",
            "names texture coordinate -9223372036854775807",
        ),
        (
            "f 1//9223372036854775807 2//1 3//1",
            "names normal 9223372036854775807",
        ),
        ("f 1 2 0", "`0` has the index 0; OBJ counts from 1"),
        ("f 1 2 -4", "but the lines before it define 3"),
        ("f 1/1/1/1 2 3", "found `1/1/1/1`"),
        ("l 1 -9223372036854775808", "names vertex"),
    ] {
        let path = write(dir.path(), "f.obj", format!("{good}{face}\n"));
        let e = mesh_error(&path);
        assert!(
            e.contains("f.obj: line 6: ") && e.contains(expected),
            "{face}: {e}"
        );
    }
    // Relative indices count back from the lines before: fine here.
    let path = write(
        dir.path(),
        "ok.obj",
        format!("{good}f -3/-1/-1 -2/-1/-1 -1/-1/-1\n"),
    );
    load_meshes(&path, Smoothing::AsInFile).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn names_from_model_files_are_made_safe_to_print() {
    let dir = tempfile::tempdir().unwrap();
    let evil = "x\u{1b}[31m\u{202e}y";
    // An OBJ object with a triangle of no area (noted with its name) and a
    // `usemtl` naming no material.
    write(dir.path(), "m.mtl", format!("newmtl {evil}\nKd 1 0 0\n"));
    let obj = write(
        dir.path(),
        "m.obj",
        format!(
            "mtllib m.mtl\no {evil}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl {evil}z\nf 1 2 3\nf 1 1 1\n"
        ),
    );
    let scene = write(
        dir.path(),
        "scene.yaml",
        format!("{CAMERA}objects: [ {{ mesh: {{ file: m.obj }} }} ]\n"),
    );
    let graph = format::load(&scene).unwrap_or_else(|e| panic!("{e}"));
    let notes = graph.notes.join("\n");
    assert!(notes.contains("mesh `x\\e[31m\\u{202e}y`"), "{notes}");
    assert!(notes.contains("`usemtl x\\e[31m\\u{202e}yz`"), "{notes}");
    assert!(
        !notes
            .chars()
            .any(|c| strahl::text::is_unsafe(c) && c != '\n'),
        "{notes}"
    );
    // A glTF buffer URI with control characters, in an error.
    let gltf = write(
        dir.path(),
        "m.gltf",
        serde_json::to_vec(&triangle_gltf(&format!("/{evil}"))).unwrap(),
    );
    let e = gltf_error(&gltf);
    assert!(
        e.contains("\\e[31m") && !e.chars().any(strahl::text::is_unsafe),
        "{e}"
    );
    let _ = obj;
}
