//! glTF animations: tests/data/animated.gltf (written by
//! tests/data/make_animated.py, which lists its nodes and keys) posed at
//! chosen times against poses worked out by hand from its keys, its camera
//! and light carried along, and samplers that break the format's rules as
//! errors naming them.

use serde_json::{Value, json};
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, FRAC_PI_4};
use std::path::{Path, PathBuf};
use strahl::LightKind;
use strahl::math::{DMat4, DVec3};
use strahl::models::{GltfNode, GltfScene, load_gltf};

fn data(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(file)
}

fn animated() -> GltfScene {
    load_gltf(&data("animated.gltf")).unwrap_or_else(|e| panic!("{e}"))
}

/// The file's nodes by name, its tree flattened.
fn node<'a>(scene: &'a GltfScene, name: &str) -> &'a GltfNode {
    fn find<'a>(nodes: &'a [GltfNode], name: &str) -> Option<&'a GltfNode> {
        nodes.iter().find_map(|n| {
            if n.name.as_deref() == Some(name) {
                Some(n)
            } else {
                find(&n.children, name)
            }
        })
    }
    find(&scene.nodes, name).unwrap_or_else(|| panic!("no node {name}"))
}

/// Translation × rotation about +y by `angle` × scale.
fn trs(translation: DVec3, angle: f64, scale: DVec3) -> DMat4 {
    DMat4::from_translation(translation) * DMat4::from_rotation_y(angle) * DMat4::from_scale(scale)
}

fn moved(translation: DVec3) -> DMat4 {
    trs(translation, 0.0, DVec3::ONE)
}

/// Checks `node`'s transform at `time` against `expected` (to the
/// precision of the file's 32-bit keys).
fn assert_pose(node: &GltfNode, time: f64, expected: DMat4) {
    let got = node
        .transform_at(time)
        .unwrap_or_else(|| panic!("{:?} has no pose at {time} s", node.name));
    assert!(
        got.matrix().abs_diff_eq(expected, 1e-6),
        "{:?} at {time} s:\n{}\nexpected\n{expected}",
        node.name,
        got.matrix()
    );
}

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-6
}

#[test]
fn a_linear_translation_mixes_its_keys() {
    let scene = animated();
    let slider = node(&scene, "slider");
    assert!(slider.is_animated());
    // Keys (0, 0, 0) at 0 s, (2, 0, 0) at 1 s, (2, 4, 0) at 2 s.
    for (time, at) in [
        (-1.0, DVec3::ZERO),
        (0.0, DVec3::ZERO),
        (0.25, DVec3::new(0.5, 0.0, 0.0)),
        (0.5, DVec3::new(1.0, 0.0, 0.0)),
        (1.0, DVec3::new(2.0, 0.0, 0.0)),
        (1.5, DVec3::new(2.0, 2.0, 0.0)),
        (2.0, DVec3::new(2.0, 4.0, 0.0)),
        (7.0, DVec3::new(2.0, 4.0, 0.0)),
    ] {
        assert_pose(slider, time, moved(at));
    }
}

#[test]
fn a_step_scale_holds_each_key_and_a_scale_of_zero_hides_the_node() {
    let scene = animated();
    let stepper = node(&scene, "stepper");
    // At rest at (0, 0, -3), which no channel sets; scale 2 from 0.5 s (and
    // before: the first key holds), (1, 3, 1) from 1.5 s, 0 from 3 s.
    let rest = DVec3::new(0.0, 0.0, -3.0);
    for (time, scale) in [
        (0.0, DVec3::splat(2.0)),
        (0.25, DVec3::splat(2.0)),
        (0.5, DVec3::splat(2.0)),
        (1.0, DVec3::splat(2.0)),
        (1.4999, DVec3::splat(2.0)),
        (1.5, DVec3::new(1.0, 3.0, 1.0)),
        (2.0, DVec3::new(1.0, 3.0, 1.0)),
        (2.999, DVec3::new(1.0, 3.0, 1.0)),
    ] {
        assert_pose(stepper, time, trs(rest, 0.0, scale));
    }
    assert_eq!(stepper.transform_at(3.0), None);
    assert_eq!(stepper.transform_at(10.0), None);
}

#[test]
fn a_cubic_spline_translation_follows_the_hermite_curve() {
    let scene = animated();
    let spline = node(&scene, "spline");
    // From p0 = (0, 0, 0) at 0 s, leaving with b0 = (0, 3, 0), to p1 =
    // (4, 0, 0) at 2 s, arriving with a1 = (0, −3, 0); the segment is 2 s
    // long, so the tangents count twice. At the fraction s:
    //   p = (2s³ − 3s² + 1) p0 + 2 (s³ − 2s² + s) b0 + (−2s³ + 3s²) p1
    //       + 2 (s³ − s²) a1
    //     = (4 (3s² − 2s³), 6 (s³ − 2s² + s) − 6 (s³ − s²), 0)
    //     = (12s² − 8s³, 6s − 6s², 0).
    for (time, at) in [
        (0.0, DVec3::ZERO),
        // s = 1/8: (12/64 − 8/512, 6/8 − 6/64) = (0.171875, 0.65625).
        (0.25, DVec3::new(0.171875, 0.65625, 0.0)),
        // s = 1/4: (12/16 − 8/64, 6/4 − 6/16) = (0.625, 1.125).
        (0.5, DVec3::new(0.625, 1.125, 0.0)),
        // s = 1/2: (3 − 1, 3 − 1.5) = (2, 1.5).
        (1.0, DVec3::new(2.0, 1.5, 0.0)),
        (2.0, DVec3::new(4.0, 0.0, 0.0)),
        // The unused tangents, (5, 5, 5), are never the value.
        (3.0, DVec3::new(4.0, 0.0, 0.0)),
    ] {
        assert_pose(spline, time, moved(at));
    }
}

#[test]
fn a_linear_rotation_turns_along_the_shorter_arc() {
    let scene = animated();
    let turner = node(&scene, "turner");
    // 90° about +y over 1 s; the second key is stored as −q, and the
    // longer arc would pass through 135° the other way at 0.5 s.
    for (time, angle) in [
        (0.0, 0.0),
        (0.25, FRAC_PI_2 / 4.0),
        (0.5, FRAC_PI_4),
        (1.0, FRAC_PI_2),
        (2.0, FRAC_PI_2),
    ] {
        assert_pose(turner, time, trs(DVec3::ZERO, angle, DVec3::ONE));
    }
}

#[test]
fn children_compose_with_their_animated_parents() {
    let scene = animated();
    let (turner, arm) = (node(&scene, "turner"), node(&scene, "arm"));
    assert!(!arm.is_animated());
    for (time, angle) in [(0.0, 0.0), (0.5, FRAC_PI_4), (1.0, FRAC_PI_2)] {
        let world = arm
            .transform_at(time)
            .unwrap()
            .then(&turner.transform_at(time).unwrap());
        // The arm's (2, 0, 0) turned about +y: (2 cos θ, 0, −2 sin θ).
        let expected = DVec3::new(2.0 * f64::cos(angle), 0.0, -2.0 * f64::sin(angle));
        let origin = world.apply_point(DVec3::ZERO);
        assert!(close(origin, expected), "at {time} s: {origin}");
        assert!(
            world
                .matrix()
                .abs_diff_eq(DMat4::from_rotation_y(angle) * moved(2.0 * DVec3::X), 1e-6)
        );
    }
}

#[test]
fn cameras_and_lights_move_with_their_nodes() {
    let scene = animated();
    // The eye moves from (0, 1, 5) to (0, 1, 3) in the turner's space,
    // which turns by 90° about +y meanwhile: at 0.5 s, (0, 1, 4) turned by
    // 45°, at 1 s, (0, 1, 3) turned by 90°; it looks along its −z turned.
    let s = FRAC_1_SQRT_2;
    for (time, position, forward) in [
        (0.0, DVec3::new(0.0, 1.0, 5.0), DVec3::NEG_Z),
        (
            0.5,
            DVec3::new(4.0 * s, 1.0, 4.0 * s),
            DVec3::new(-s, 0.0, -s),
        ),
        (1.0, DVec3::new(3.0, 1.0, 0.0), DVec3::NEG_X),
        (5.0, DVec3::new(3.0, 1.0, 0.0), DVec3::NEG_X),
    ] {
        let cameras = scene.cameras_at(time);
        assert_eq!(cameras.len(), 1);
        let eye = &cameras[0];
        assert_eq!(eye.name, "eye");
        assert!(close(eye.position, position), "at {time} s: {eye:?}");
        assert!(close(eye.forward, forward), "at {time} s: {eye:?}");
        assert!(close(eye.up, DVec3::Y), "at {time} s: {eye:?}");
    }
    // The lamp is 3 above the slider, which is at (1, 0, 0) at 0.5 s.
    for (time, position) in [
        (0.0, DVec3::new(0.0, 3.0, 0.0)),
        (0.5, DVec3::new(1.0, 3.0, 0.0)),
        (1.5, DVec3::new(2.0, 5.0, 0.0)),
    ] {
        let lights = scene.lights_at(time);
        assert_eq!(lights.len(), 1);
        let LightKind::Point { position: at } = lights[0].kind else {
            panic!("{:?}", lights[0]);
        };
        assert!(close(at, position), "at {time} s: {at}");
    }
}

#[test]
fn the_fields_hold_the_pose_at_time_zero() {
    let scene = animated();
    assert!(scene.is_animated());
    // The stepper's last key, the latest of all.
    assert_eq!(scene.duration(), 3.0);
    for name in [
        "slider", "lamp", "stepper", "spline", "turner", "arm", "eye",
    ] {
        let n = node(&scene, name);
        assert_eq!(Some(n.transform), n.transform_at(0.0), "{name}");
        assert_eq!(n.is_animated(), !matches!(name, "lamp" | "arm"), "{name}");
    }
    assert_eq!(scene.cameras, scene.cameras_at(0.0));
    assert_eq!(
        format!("{:?}", scene.lights),
        format!("{:?}", scene.lights_at(0.0))
    );
    // Animations are no longer noted as unused.
    assert!(
        !scene.notes.iter().any(|n| n.contains("not used")),
        "{:?}",
        scene.notes
    );
    // A file without animations holds still.
    let still = load_gltf(&data("cubes.gltf")).unwrap();
    assert!(!still.is_animated());
    assert_eq!(still.duration(), 0.0);
    let right = node(&still, "right");
    assert!(!right.is_animated());
    assert_eq!(right.transform_at(12.0), Some(right.transform));
    assert_eq!(still.cameras_at(3.0), still.cameras);
}

/// The test file as JSON, to edit.
fn animated_json() -> Value {
    serde_json::from_slice(&std::fs::read(data("animated.gltf")).unwrap()).unwrap()
}

/// Writes `gltf` into `dir` and loads it.
fn load_edited(dir: &Path, gltf: &Value) -> Result<GltfScene, String> {
    let path = dir.join("edited.gltf");
    std::fs::write(&path, serde_json::to_vec(gltf).unwrap()).unwrap();
    load_gltf(&path).map_err(|e| e.to_string())
}

#[test]
fn a_later_animation_overrides_an_earlier_one_on_the_same_property() {
    let dir = tempfile::tempdir().unwrap();
    let mut gltf = animated_json();
    // A third animation sets the slider's translation by the eye's keys,
    // (0, 1, 5) to (0, 1, 3) over 1 s.
    gltf["animations"].as_array_mut().unwrap().push(json!({
        "samplers": [{"input": 7, "output": 9}],
        "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}],
    }));
    let scene = load_edited(dir.path(), &gltf).unwrap();
    assert_pose(
        node(&scene, "slider"),
        0.5,
        moved(DVec3::new(0.0, 1.0, 4.0)),
    );
    // The other channels of the first animation still play.
    assert_pose(
        node(&scene, "spline"),
        1.0,
        moved(DVec3::new(2.0, 1.5, 0.0)),
    );
    // The last key is still the stepper's.
    assert_eq!(scene.duration(), 3.0);
}

#[test]
fn morph_target_weight_channels_are_noted_and_not_played() {
    let dir = tempfile::tempdir().unwrap();
    let mut gltf = animated_json();
    let channels = gltf["animations"][0]["channels"].as_array_mut().unwrap();
    for node in [0, 2] {
        channels.push(json!({"sampler": 1, "target": {"node": node, "path": "weights"}}));
    }
    let scene = load_edited(dir.path(), &gltf).unwrap();
    let noted: Vec<_> = scene
        .notes
        .iter()
        .filter(|n| n.contains("not used"))
        .collect();
    assert_eq!(noted.len(), 1, "{:?}", scene.notes);
    assert!(
        noted[0].contains("animation channels of morph target weights (2)"),
        "{}",
        noted[0]
    );
    assert_pose(
        node(&scene, "slider"),
        0.5,
        moved(DVec3::new(1.0, 0.0, 0.0)),
    );
}

#[test]
fn an_animated_node_may_have_a_matrix_of_translation_rotation_and_scale() {
    let dir = tempfile::tempdir().unwrap();
    let mut gltf = animated_json();
    // The stepper's rest as a matrix: its translation (0, 0, -3) stays.
    gltf["nodes"][2]
        .as_object_mut()
        .unwrap()
        .remove("translation");
    gltf["nodes"][2]["matrix"] = json!([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -3, 1]);
    let scene = load_edited(dir.path(), &gltf).unwrap();
    assert_pose(
        node(&scene, "stepper"),
        2.0,
        trs(DVec3::new(0.0, 0.0, -3.0), 0.0, DVec3::new(1.0, 3.0, 1.0)),
    );
    // A shear is none of them.
    gltf["nodes"][2]["matrix"] = json!([1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, -3, 1]);
    let e = load_edited(dir.path(), &gltf).unwrap_err();
    assert!(
        e.contains("nodes[2].matrix")
            && e.contains("animations[0].channels[1]")
            && e.contains("translation, rotation and scale"),
        "{e}"
    );
}

/// Adds to `gltf` an accessor of `kind` holding `values` (32-bit floats,
/// in a buffer file of its own in `dir`) and returns its index.
fn add_accessor(gltf: &mut Value, dir: &Path, kind: &str, values: &[f32]) -> usize {
    let buffer = gltf["buffers"].as_array().unwrap().len();
    let file = format!("extra{buffer}.bin");
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(dir.join(&file), &bytes).unwrap();
    let components = match kind {
        "SCALAR" => 1,
        "VEC3" => 3,
        _ => 4,
    };
    gltf["buffers"]
        .as_array_mut()
        .unwrap()
        .push(json!({"uri": file, "byteLength": bytes.len()}));
    let views = gltf["bufferViews"].as_array_mut().unwrap();
    views.push(json!({"buffer": buffer, "byteLength": bytes.len()}));
    let view = views.len() - 1;
    let accessors = gltf["accessors"].as_array_mut().unwrap();
    accessors.push(json!({
        "bufferView": view,
        "componentType": 5126,
        "count": values.len() / components,
        "type": kind,
    }));
    accessors.len() - 1
}

#[test]
fn samplers_and_channels_that_break_the_rules_are_errors_naming_them() {
    type Edit = fn(&mut Value, &Path);
    let cases: [(Edit, &str, &str); 16] = [
        (
            |g, d| {
                g["animations"][0]["samplers"][0]["input"] =
                    add_accessor(g, d, "SCALAR", &[0.0, 1.0, 0.5]).into()
            },
            "animations[0].samplers[0].input",
            "key 2 is at 0.5 s, not after key 1 at 1 s; key times must rise",
        ),
        (
            |g, d| {
                g["animations"][0]["samplers"][0]["input"] =
                    add_accessor(g, d, "SCALAR", &[0.0, 1.0, 1.0]).into()
            },
            "animations[0].samplers[0].input",
            "key times must rise",
        ),
        (
            |g, d| {
                g["animations"][0]["samplers"][0]["input"] =
                    add_accessor(g, d, "SCALAR", &[-1.0, 0.0, 1.0]).into()
            },
            "animations[0].samplers[0].input",
            "key 0 is at -1 s; key times must not be negative",
        ),
        (
            |g, d| {
                g["animations"][0]["samplers"][0]["input"] =
                    add_accessor(g, d, "SCALAR", &[0.0, f32::NAN, 1.0]).into()
            },
            "animations[0].samplers[0].input",
            "key 1 is at NaN s; key times must be finite",
        ),
        (
            |g, d| {
                g["animations"][0]["samplers"][0]["input"] =
                    add_accessor(g, d, "SCALAR", &[0.0, f32::INFINITY, 1.0]).into()
            },
            "animations[0].samplers[0].input",
            "key times must be finite",
        ),
        (
            |g, _| g["animations"][0]["samplers"][1]["interpolation"] = "CUBICSPLINE".into(),
            "animations[0].samplers[1].output",
            "accessor 4 has 3 values for the 3 keys of the input; CUBICSPLINE asks for 3 values a key",
        ),
        (
            |g, _| g["animations"][0]["samplers"][2]["interpolation"] = "LINEAR".into(),
            "animations[0].samplers[2].output",
            "accessor 6 has 6 values for the 2 keys of the input; LINEAR asks for 1 value a key",
        ),
        (
            |g, _| g["animations"][0]["samplers"][0]["input"] = 2.into(),
            "animations[0].samplers[0].input",
            "accessor 2 (key times) holds Vec3 F32 values, which the format does not allow there",
        ),
        (
            |g, _| g["animations"][1]["samplers"][0]["output"] = 9.into(),
            "animations[1].samplers[0].output",
            "accessor 9 (rotations) holds Vec3 F32 values",
        ),
        (
            |g, d| {
                g["animations"][0]["samplers"][0]["output"] = add_accessor(
                    g,
                    d,
                    "VEC3",
                    &[0.0, 0.0, 0.0, 1.0, f32::NAN, 0.0, 2.0, 0.0, 0.0],
                )
                .into();
            },
            "animations[0].samplers[0].output",
            "value 1 of accessor 10 is [1.0, NaN, 0.0], not finite",
        ),
        (
            |g, d| {
                g["animations"][1]["samplers"][0]["output"] =
                    add_accessor(g, d, "VEC4", &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]).into();
            },
            "animations[1].samplers[0].output",
            "value 1 of accessor 10 is [0.0, 0.0, 0.0, 0.0], which has no length and is no rotation",
        ),
        (
            |g, _| g["accessors"][1]["count"] = 100.into(),
            "animations[0].samplers[0].input",
            "more than buffer view 1",
        ),
        (
            |g, _| g["animations"][0]["channels"][0]["target"]["node"] = 99.into(),
            "animations[0].channels[0].target.node",
            "node 99 does not exist, the file has 7",
        ),
        (
            |g, _| g["animations"][0]["channels"][2]["target"]["path"] = "pointer".into(),
            "animations[0].channels[2].target.path",
            "expected translation, rotation, scale or weights",
        ),
        // What the crate's own validation catches, as it says it.
        (
            |g, _| g["animations"][0]["channels"][0]["sampler"] = 7.into(),
            "not a valid glTF file: animations[0].channels[0].sampler",
            "",
        ),
        (
            |g, _| g["animations"][0]["samplers"][0]["interpolation"] = "BOUNCE".into(),
            "not a valid glTF file: animations[0].samplers[0].interpolation",
            "",
        ),
    ];
    for (k, (edit, place, message)) in cases.into_iter().enumerate() {
        let dir = tempfile::tempdir().unwrap();
        let mut gltf = animated_json();
        edit(&mut gltf, dir.path());
        let e = load_edited(dir.path(), &gltf).expect_err(&format!("case {k}"));
        assert!(
            e.contains(&format!("edited.gltf: {place}")) && e.contains(message),
            "case {k}: {e}"
        );
    }
}

#[test]
fn channels_of_nodes_outside_the_scene_move_nothing() {
    // Blender writes files with several scenes; a node that is not drawn
    // may still be animated.
    let dir = tempfile::tempdir().unwrap();
    let mut gltf = animated_json();
    gltf["nodes"]
        .as_array_mut()
        .unwrap()
        .push(json!({"name": "offstage"}));
    gltf["animations"][1]["channels"][1]["target"]["node"] = 7.into();
    assert!(load_edited(dir.path(), &gltf).is_ok());
}
