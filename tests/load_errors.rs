//! One test per kind of scene error: each checks the reported line, column,
//! scene path, message and, for misspellings, the suggested name.

use strahl::format::{self, LoadError};

const CAMERA: &str = "camera: { position: [0, 2, -8], look_at: [0, 1, 0] }\n";

fn error_of(yaml: &str) -> LoadError {
    match format::load_str(yaml, "scene.yaml") {
        Ok(_) => panic!("the scene loaded, but should fail:\n{yaml}"),
        Err(e) => *e,
    }
}

/// Checks an error's place (line, column), scene path (empty for errors of the
/// YAML syntax, which come before any path exists), a piece of its message and
/// its suggestion.
fn check(yaml: &str, line: u32, column: u32, path: &str, message: &str, suggestion: Option<&str>) {
    let e = error_of(yaml);
    let place = e.location.map(|l| (l.line, l.column));
    assert_eq!(place, Some((line, column)), "place of: {e}");
    assert_eq!(
        e.path.as_deref(),
        (!path.is_empty()).then_some(path),
        "path of: {e}"
    );
    assert!(
        e.message.contains(message),
        "message of: {e}\nexpected to contain: {message}"
    );
    assert_eq!(e.suggestion.as_deref(), suggestion, "suggestion of: {e}");
    assert_eq!(e.file, "scene.yaml");
    let shown = e.to_string();
    let prefix = match path {
        "" => format!("scene.yaml:{line}:{column}: "),
        _ => format!("scene.yaml:{line}:{column}: {path}: "),
    };
    assert!(shown.starts_with(&prefix), "{shown}");
}

macro_rules! error_kind {
    ($name:ident, $yaml:expr, $line:expr, $col:expr, $path:expr, $msg:expr, $sugg:expr) => {
        #[test]
        fn $name() {
            check(&$yaml, $line, $col, $path, $msg, $sugg);
        }
    };
}

error_kind!(
    unknown_key_suggests_the_nearest,
    format!("{CAMERA}objects:\n  - sphere: {{ center: [0, 1, 0], radiu: 1 }}\n"),
    3,
    34,
    "objects[0].sphere",
    "unknown key `radiu`",
    Some("radius")
);
error_kind!(
    unknown_top_level_key,
    format!("{CAMERA}objects: []\nligths: []\n"),
    3,
    1,
    "(top level)",
    "unknown key `ligths`",
    Some("lights")
);
error_kind!(
    misspelt_shape_kind,
    format!("{CAMERA}objects:\n  - sphre: {{}}\n"),
    3,
    5,
    "objects[0]",
    "unknown key `sphre`",
    Some("sphere")
);
error_kind!(
    unknown_light_kind,
    format!("{CAMERA}objects: []\nlights:\n  - laser: {{ position: [0, 1, 0] }}\n"),
    4,
    5,
    "lights[0]",
    "unknown kind `laser`, expected `point`, `directional`, `spot`, `area` or `import`",
    None
);
error_kind!(
    area_light_without_area,
    format!(
        "{CAMERA}objects: []\nlights:\n  - area: {{ position: [0, 5, 0], u: [1, 0, 0], v: [2, 0, 0] }}\n"
    ),
    4,
    11,
    "lights[0].area",
    "the area light has no area (`u` and `v` are parallel)",
    None
);
error_kind!(
    area_light_with_too_many_cells,
    format!(
        "{CAMERA}objects: []\nlights:\n  - area: {{ position: [0, 5, 0], u: [1, 0, 0], v: [0, 0, 1], samples: [100, 100] }}\n"
    ),
    4,
    71,
    "lights[0].area.samples",
    "n·m at most 4096",
    None
);
error_kind!(
    spot_falloff_below_its_radius,
    format!(
        "{CAMERA}objects: []\nlights:\n  - spot: {{ position: [0, 5, 0], look_at: [0, 0, 0], radius: 30, falloff: 20 }}\n"
    ),
    4,
    75,
    "lights[0].spot.falloff",
    "`falloff` (20°) must not be below `radius` (30°)",
    None
);
error_kind!(
    spot_pointing_at_itself,
    format!(
        "{CAMERA}objects: []\nlights:\n  - spot: {{ position: [0, 5, 0], look_at: [0, 5, 0] }}\n"
    ),
    4,
    43,
    "lights[0].spot.look_at",
    "the spot has no direction to shine in",
    None
);
error_kind!(
    fade_distance_of_zero,
    format!(
        "{CAMERA}objects: []\nlights:\n  - point: {{ position: [0, 5, 0], fade: {{ distance: 0 }} }}\n"
    ),
    4,
    53,
    "lights[0].point.fade.distance",
    "the fade distance must be positive",
    None
);
error_kind!(
    negative_aperture,
    "camera: { position: [0, 2, -8], look_at: [0, 1, 0], aperture: -0.1 }\nobjects: []\n",
    1,
    63,
    "camera.aperture",
    "the aperture is the lens diameter: zero (a pinhole) or positive, found -0.1",
    None
);
error_kind!(
    aperture_that_is_no_number,
    "camera: { position: [0, 2, -8], look_at: [0, 1, 0], aperture: .nan }\nobjects: []\n",
    1,
    63,
    "camera.aperture",
    "numbers must be finite",
    None
);
error_kind!(
    focal_distance_of_zero,
    "camera: { position: [0, 2, -8], look_at: [0, 1, 0], aperture: 0.1, focal_distance: 0 }\nobjects: []\n",
    1,
    84,
    "camera.focal_distance",
    "the focal distance must be positive",
    None
);
error_kind!(
    fisheye_beyond_a_full_turn,
    "camera: { position: [0, 2, -8], look_at: [0, 1, 0], projection: fisheye, fov: 400 }\nobjects: []\n",
    1,
    79,
    "camera.fov",
    "at most 360 degrees, found 400",
    None
);
error_kind!(
    negative_absorption,
    format!(
        "{CAMERA}objects: []\nmaterials:\n  glass: {{ transparency: 1, absorption: [0.1, -1, 0] }}\n"
    ),
    4,
    41,
    "materials.glass.absorption",
    "it must not be negative",
    None
);
error_kind!(
    fog_distance_of_zero,
    format!("{CAMERA}objects: []\nfog: {{ color: 0.5, distance: 0 }}\n"),
    3,
    30,
    "fog.distance",
    "the fog distance must be positive",
    None
);
error_kind!(
    adaptive_minimum_above_the_samples,
    format!(
        "{CAMERA}objects: []\nimage: {{ samples: 8, adaptive: {{ threshold: 0.05, min: 16 }} }}\n"
    ),
    3,
    56,
    "image.adaptive.min",
    "from 1 to the image's `samples` (8), found 16",
    None
);
error_kind!(
    misspelt_light_kind,
    format!("{CAMERA}objects: []\nlights:\n  - pont: {{ position: [0, 1, 0] }}\n"),
    4,
    5,
    "lights[0]",
    "unknown kind `pont`",
    Some("point")
);
error_kind!(
    missing_required_key,
    "camera: { position: [0, 2, -8] }\nobjects: []\n",
    1,
    9,
    "camera",
    "missing key `look_at`",
    None
);
error_kind!(
    missing_objects,
    format!("{CAMERA}lights: []\n"),
    1,
    1,
    "(top level)",
    "missing key `objects`",
    None
);
error_kind!(
    wrong_type,
    format!("{CAMERA}objects:\n  - sphere: {{ radius: big }}\n"),
    3,
    23,
    "objects[0].sphere.radius",
    "expected a number, found",
    None
);
error_kind!(
    vector_of_wrong_length,
    format!("{CAMERA}objects:\n  - sphere: {{ center: [0, 1] }}\n"),
    3,
    23,
    "objects[0].sphere.center",
    "expected a vector of 3 numbers [x, y, z], found a list of 2",
    None
);
error_kind!(
    vector_too_long,
    format!("{CAMERA}objects:\n  - sphere: {{ center: [0, 1, 2, 3] }}\n"),
    3,
    23,
    "objects[0].sphere.center",
    "found a list of 4",
    None
);
error_kind!(
    not_a_number_is_refused,
    format!("{CAMERA}objects:\n  - sphere: {{ radius: .nan }}\n"),
    3,
    23,
    "objects[0].sphere.radius",
    "numbers must be finite",
    None
);
error_kind!(
    infinity_is_refused,
    format!("{CAMERA}objects:\n  - box: {{ max: [1, .inf, 1] }}\n"),
    3,
    21,
    "objects[0].box.max[1]",
    "numbers must be finite",
    None
);
error_kind!(
    duplicate_key,
    format!("{CAMERA}objects: []\nobjects: []\n"),
    3,
    1,
    "objects",
    "the key `objects` is given twice",
    None
);
error_kind!(
    duplicate_nested_key_names_its_path,
    format!(
        "{CAMERA}objects:\n  - sphere: {{ radius: 1 }}\n  - box: {{ min: [0, 0, 0], min: [1, 1, 1] }}\n"
    ),
    4,
    28,
    "objects[1].box.min",
    "the key `min` is given twice",
    None
);
error_kind!(
    yaml_syntax_error,
    format!("{CAMERA}objects: [\n"),
    3,
    1,
    "",
    "(in the list that starts at line 2, column 10)",
    None
);
error_kind!(
    negative_radius,
    format!("{CAMERA}objects:\n  - sphere: {{ radius: -1 }}\n"),
    3,
    23,
    "objects[0].sphere.radius",
    "the radius must be positive, found -1",
    None
);
error_kind!(
    zero_radii,
    format!("{CAMERA}objects:\n  - ellipsoid: {{ radii: [1, 0, 1] }}\n"),
    3,
    25,
    "objects[0].ellipsoid.radii",
    "the radii must be positive",
    None
);
error_kind!(
    empty_box,
    format!("{CAMERA}objects:\n  - box: {{ min: [0, 0, 0], max: [1, 0, 1] }}\n"),
    3,
    10,
    "objects[0].box",
    "the box is empty",
    None
);
error_kind!(
    zero_plane_normal,
    format!("{CAMERA}objects:\n  - plane: {{ normal: [0, 0, 0] }}\n"),
    3,
    22,
    "objects[0].plane.normal",
    "must not be zero",
    None
);
error_kind!(
    zero_plane_equation,
    format!("{CAMERA}objects:\n  - plane: {{ equation: [0, 0, 0, 1] }}\n"),
    3,
    24,
    "objects[0].plane.equation",
    "must not be zero",
    None
);
error_kind!(
    singular_scale,
    format!(
        "{CAMERA}objects:\n  - sphere: {{}}\n    transform:\n      - translate: [1, 0, 0]\n      - scale: [1, 0, 1]\n"
    ),
    6,
    9,
    "objects[0].transform[1]",
    "singular",
    None
);
error_kind!(
    singular_matrix,
    format!(
        "{CAMERA}objects:\n  - sphere: {{}}\n    transform: [{{ matrix: [1,0,0,0, 0,1,0,0, 1,1,0,0, 0,0,0,1] }}]\n"
    ),
    4,
    17,
    "objects[0].transform[0]",
    "singular",
    None
);
error_kind!(
    projective_matrix,
    format!(
        "{CAMERA}objects:\n  - sphere: {{}}\n    transform: [{{ matrix: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,1,1] }}]\n"
    ),
    4,
    17,
    "objects[0].transform[0]",
    "projective",
    None
);
error_kind!(
    zero_rotation_axis,
    format!(
        "{CAMERA}objects:\n  - sphere: {{}}\n    transform: [{{ rotate: {{ axis: [0, 0, 0], angle: 30 }} }}]\n"
    ),
    4,
    17,
    "objects[0].transform[0]",
    "singular",
    None
);
error_kind!(
    unknown_material_suggests_the_nearest,
    format!(
        "{CAMERA}materials: {{ red: {{ color: [1, 0, 0] }}, green: {{}} }}\nobjects:\n  - sphere: {{}}\n    material: rde\n"
    ),
    5,
    15,
    "objects[0].material",
    "unknown material `rde`",
    Some("red")
);
error_kind!(
    unknown_define,
    format!("{CAMERA}define: {{ tree: {{ sphere: {{}} }} }}\nobjects:\n  - instance: tre\n"),
    4,
    15,
    "objects[0].instance",
    "unknown define `tre`",
    Some("tree")
);
error_kind!(
    instance_cycle,
    format!(
        "{CAMERA}define:\n  a: {{ instance: b }}\n  b: {{ group: [ {{ instance: a }} ] }}\nobjects:\n  - instance: a\n"
    ),
    4,
    6,
    "define.b",
    "instance cycle: a -> b -> a",
    None
);
error_kind!(
    instance_of_itself,
    format!(
        "{CAMERA}define:\n  loop: {{ group: [ {{ sphere: {{}} }}, {{ instance: loop }} ] }}\nobjects: []\n"
    ),
    3,
    9,
    "define.loop",
    "instance cycle: loop -> loop",
    None
);
error_kind!(
    empty_polyhedron,
    format!(
        "{CAMERA}objects:\n  - polyhedron: {{ planes: [[1,0,0,1], [-1,0,0,1], [0,1,0,-1], [0,-1,0,-1], [0,0,1,-1], [0,0,-1,-1]] }}\n"
    ),
    3,
    27,
    "objects[0].polyhedron.planes",
    "empty",
    None
);
error_kind!(
    unbounded_polyhedron,
    format!("{CAMERA}objects:\n  - polyhedron: {{ planes: [[1,0,0,0], [0,1,0,0], [0,0,1,0]] }}\n"),
    3,
    27,
    "objects[0].polyhedron.planes",
    "bounded",
    None
);
error_kind!(
    unknown_regular_solid,
    format!("{CAMERA}objects:\n  - polyhedron: {{ regular: dodekahedron }}\n"),
    3,
    28,
    "objects[0].polyhedron.regular",
    "unknown kind `dodekahedron`",
    Some("dodecahedron")
);
error_kind!(
    node_with_two_kinds,
    format!("{CAMERA}objects:\n  - sphere: {{}}\n    box: {{}}\n"),
    3,
    5,
    "objects[0]",
    "has both `sphere` and `box`",
    None
);
error_kind!(
    node_without_a_kind,
    format!("{CAMERA}objects:\n  - material: {{}}\n"),
    3,
    5,
    "objects[0]",
    "a node needs one of",
    None
);
error_kind!(
    camera_looking_at_itself,
    "camera: { position: [1, 2, 3], look_at: [1, 2, 3] }\nobjects: []\n",
    1,
    41,
    "camera.look_at",
    "position equals look_at",
    None
);
error_kind!(
    camera_settings_do_not_go_with_a_gltf_camera,
    "camera: { file: eye.gltf, fov: 10 }\nobjects: []\n",
    1,
    32,
    "camera.fov",
    "`fov` does not go with `file`",
    None
);
error_kind!(
    camera_name_needs_a_gltf_file,
    "camera: { position: [0, 2, -8], look_at: [0, 1, 0], name: eye }\nobjects: []\n",
    1,
    59,
    "camera.name",
    "give the `file` too",
    None
);
error_kind!(
    camera_up_parallel_to_view,
    "camera: { position: [0, 0, 0], look_at: [0, 5, 0], up: [0, 2, 0] }\nobjects: []\n",
    1,
    56,
    "camera.up",
    "parallel",
    None
);
error_kind!(
    field_of_view_out_of_range,
    "camera: { position: [0, 0, 0], look_at: [0, 0, 1], fov: 180 }\nobjects: []\n",
    1,
    57,
    "camera.fov",
    "between 0 and 180",
    None
);
error_kind!(
    orthographic_without_height,
    "camera: { position: [0, 0, 0], look_at: [0, 0, 1], projection: orthographic }\nobjects: []\n",
    1,
    9,
    "camera",
    "needs `view_height`",
    None
);
error_kind!(
    unknown_projection,
    "camera: { position: [0, 0, 0], look_at: [0, 0, 1], projection: orthografic }\nobjects: []\n",
    1,
    64,
    "camera.projection",
    "unknown kind `orthografic`",
    Some("orthographic")
);
error_kind!(
    zero_image_width,
    format!("{CAMERA}image: {{ width: 0 }}\nobjects: []\n"),
    2,
    17,
    "image.width",
    "from 1 to",
    None
);
error_kind!(
    negative_sample_count,
    format!("{CAMERA}image: {{ samples: -4 }}\nobjects: []\n"),
    2,
    19,
    "image.samples",
    "a whole number",
    None
);
error_kind!(
    reflectivity_above_one,
    format!("{CAMERA}objects:\n  - sphere: {{}}\n    material: {{ reflective: 1.5 }}\n"),
    4,
    29,
    "objects[0].material.reflective",
    "from 0 to 1",
    None
);
error_kind!(
    negative_colour,
    format!("{CAMERA}background: [0, -1, 0]\nobjects: []\n"),
    2,
    13,
    "background",
    "must not be negative",
    None
);
error_kind!(
    bad_hex_colour,
    format!("{CAMERA}background: \"#12345\"\nobjects: []\n"),
    2,
    13,
    "background",
    "hex colour",
    None
);
error_kind!(
    zero_light_direction,
    format!("{CAMERA}objects: []\nlights:\n  - directional: {{ direction: [0, 0, 0] }}\n"),
    4,
    31,
    "lights[0].directional.direction",
    "must not be zero",
    None
);
error_kind!(
    integer_mapping_key,
    format!("{CAMERA}objects:\n  - sphere: {{ 0: 1 }}\n"),
    3,
    15,
    "objects[0].sphere",
    "keys must be names",
    None
);
error_kind!(
    torus_major_radius_not_positive,
    format!("{CAMERA}objects:\n  - torus: {{ major_radius: 0 }}\n"),
    3,
    28,
    "objects[0].torus.major_radius",
    "the major radius must be positive, found 0",
    None
);
error_kind!(
    torus_minor_radius_not_positive,
    format!("{CAMERA}objects:\n  - torus: {{ minor_radius: -1 }}\n"),
    3,
    28,
    "objects[0].torus.minor_radius",
    "the minor radius must be positive, found -1",
    None
);
error_kind!(
    spindle_torus,
    format!("{CAMERA}objects:\n  - torus: {{ major_radius: 1, minor_radius: 1 }}\n"),
    3,
    45,
    "objects[0].torus.minor_radius",
    "the minor radius (1) must be below the major radius (1): a tube that reaches the axis \
     (a spindle torus) is not supported",
    None
);
error_kind!(
    spindle_torus_by_the_default_minor_radius,
    format!("{CAMERA}objects:\n  - torus: {{ major_radius: 0.2 }}\n"),
    3,
    28,
    "objects[0].torus.major_radius",
    "the minor radius (0.25) must be below the major radius (0.2)",
    None
);
error_kind!(
    torus_too_large,
    format!("{CAMERA}objects:\n  - torus: {{ major_radius: 1.7e308, minor_radius: 1e308 }}\n"),
    3,
    28,
    "objects[0].torus.major_radius",
    "its outer radius overflows",
    None
);
error_kind!(
    disk_radius_not_positive,
    format!("{CAMERA}objects:\n  - disk: {{ radius: 0 }}\n"),
    3,
    21,
    "objects[0].disk.radius",
    "the radius must be positive, found 0",
    None
);
error_kind!(
    disk_inner_radius_negative,
    format!("{CAMERA}objects:\n  - disk: {{ inner_radius: -0.5 }}\n"),
    3,
    27,
    "objects[0].disk.inner_radius",
    "the inner radius must be at least 0 and below the radius (1), found -0.5",
    None
);
error_kind!(
    disk_inner_radius_not_below_the_radius,
    format!("{CAMERA}objects:\n  - disk: {{ radius: 2, inner_radius: 2 }}\n"),
    3,
    38,
    "objects[0].disk.inner_radius",
    "below the radius (2), found 2",
    None
);
error_kind!(
    disk_normal_zero,
    format!("{CAMERA}objects:\n  - disk: {{ normal: [0, 0, 0] }}\n"),
    3,
    21,
    "objects[0].disk.normal",
    "the disk's normal must not be zero",
    None
);
error_kind!(
    heightfield_without_a_file,
    format!("{CAMERA}objects:\n  - heightfield: {{}}\n"),
    3,
    18,
    "objects[0].heightfield",
    "missing key `file`",
    None
);

/// The error of a scene in `dir` whose only object is a heightfield of
/// `file`, checked to name the `file` key's value on line 3, column 26.
fn heightfield_error(dir: &std::path::Path, file: &str, limits: &strahl::Limits) -> String {
    let scene = dir.join("scene.yaml");
    std::fs::write(
        &scene,
        format!("{CAMERA}objects:\n  - heightfield: {{ file: {file} }}\n"),
    )
    .unwrap();
    let e = format::load_with(&scene, limits).unwrap_err();
    assert_eq!(
        e.path.as_deref(),
        Some("objects[0].heightfield.file"),
        "{e}"
    );
    assert_eq!(e.location.map(|l| (l.line, l.column)), Some((3, 26)), "{e}");
    e.message
}

#[test]
fn heightfield_pictures_that_cannot_be_used_say_why() {
    use image::ImageEncoder;
    let dir = tempfile::tempdir().unwrap();
    let png = |name: &str, width: u32, height: u32, colour, data: &[u8]| {
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(data, width, height, colour)
            .unwrap();
        std::fs::write(dir.path().join(name), out).unwrap();
    };
    png("line.png", 4, 1, image::ExtendedColorType::L8, &[0; 4]);
    png(
        "colour.png",
        2,
        2,
        image::ExtendedColorType::Rgb8,
        &[1, 1, 1, 2, 2, 2, 3, 3, 3, 9, 0, 0],
    );
    png(
        "huge.png",
        4096,
        1025,
        image::ExtendedColorType::L8,
        &vec![0; 4096 * 1025],
    );
    std::fs::write(dir.path().join("text.png"), "not a picture").unwrap();
    std::fs::write(dir.path().join("empty.png"), "").unwrap();
    std::fs::write(dir.path().join("terrain.jpg"), "jpeg").unwrap();
    std::fs::write(dir.path().join("text.exr"), "not a picture").unwrap();
    let limits = strahl::Limits::default();
    let cases = [
        ("missing.png", "no such file"),
        (
            "line.png",
            "at least 2 x 2 samples, and this picture has 4 x 1",
        ),
        ("colour.png", "colour picture (pixel 1, 1 is not grey)"),
        ("huge.png", "4096 x 1025 samples, more than the 4194304"),
        ("text.png", "not a PNG picture that can be read"),
        ("empty.png", "the file is empty"),
        (
            "terrain.jpg",
            "unknown height picture format \"jpg\": expected .png or .exr",
        ),
        ("text.exr", "not an OpenEXR picture that can be read"),
    ];
    for (file, says) in cases {
        let message = heightfield_error(dir.path(), file, &limits);
        assert!(
            message.starts_with(&format!("cannot use `{file}`: ")),
            "{message}"
        );
        assert!(message.contains(says), "{file}: {message}");
    }
    // A picture is bounded as any model file is (the scene is 103 bytes,
    // the picture 214).
    let small = strahl::Limits {
        max_scene_bytes: 150,
        ..limits
    };
    std::fs::copy(
        concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/heights16.png"),
        dir.path().join("heights16.png"),
    )
    .unwrap();
    let message = heightfield_error(dir.path(), "heights16.png", &small);
    assert!(message.contains("--max-scene-size"), "{message}");
}

error_kind!(
    csg_operand_without_inside,
    format!(
        "{CAMERA}objects:\n  - difference:\n      - box: {{}}\n      - cylinder: {{ open: true }}\n"
    ),
    5,
    9,
    "objects[0].difference[1]",
    "this operand of the difference is no solid: it is open at its ends",
    None
);
error_kind!(
    csg_group_operand_holding_a_surface,
    format!(
        "{CAMERA}objects:\n  - union:\n      - group:\n          - sphere: {{}}\n          - cone: {{ open: true }}\n"
    ),
    4,
    9,
    "objects[0].union[0]",
    "this operand of the union is no solid: it holds a cone, and it is open",
    None
);
error_kind!(
    csg_instance_of_a_later_define_is_checked,
    format!(
        "{CAMERA}define:\n  first:\n    intersection: [ {{ sphere: {{}} }}, {{ instance: second }} ]\n  second:\n    cylinder: {{ open: true }}\nobjects: []\n"
    ),
    4,
    37,
    "define.first.intersection[1]",
    "this operand of the intersection is no solid",
    None
);
error_kind!(
    csg_without_operands,
    format!("{CAMERA}objects:\n  - union: []\n"),
    3,
    12,
    "objects[0].union",
    "a union needs at least one operand",
    None
);

#[test]
fn an_intersection_of_disjoint_boxes_is_noted() {
    let yaml = format!(
        "{CAMERA}objects:\n  - intersection:\n      - box: {{ min: [0, 0, 0], max: [1, 1, 1] }}\n      - box: {{ min: [2, 2, 2], max: [3, 3, 3] }}\n"
    );
    let graph = format::load_str(&yaml, "scene.yaml").unwrap();
    assert!(
        graph
            .notes
            .iter()
            .any(|n| n.contains("objects[0].intersection") && n.contains("empty")),
        "{:?}",
        graph.notes
    );
    let overlapping = yaml.replace("min: [2, 2, 2]", "min: [0.5, 0.5, 0.5]");
    assert!(
        format::load_str(&overlapping, "scene.yaml")
            .unwrap()
            .notes
            .iter()
            .all(|n| !n.contains("intersection"))
    );
}

#[test]
fn json_scenes_get_positions_too() {
    let json = "{\n  \"camera\": {\"position\": [0, 2, -8], \"look_at\": [0, 1, 0]},\n  \"objects\": [{\"sphere\": {\"radius\": -2}}]\n}\n";
    let e = format::load_str(json, "scene.json").unwrap_err();
    assert_eq!(e.location.map(|l| l.line), Some(3));
    assert_eq!(e.path.as_deref(), Some("objects[0].sphere.radius"));
}

#[test]
fn file_level_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.yaml");
    let e = format::load(&missing).unwrap_err();
    assert!(e.to_string().ends_with("missing.yaml: no such file"), "{e}");

    let e = format::load(dir.path()).unwrap_err();
    assert!(e.message.contains("directory"), "{e}");

    let empty = dir.path().join("empty.yaml");
    std::fs::write(&empty, "  \n").unwrap();
    assert!(format::load(&empty).unwrap_err().message.contains("empty"));

    let binary = dir.path().join("binary.yaml");
    std::fs::write(&binary, b"camera:\n  position: [0, \xff\xfe]\n").unwrap();
    let e = format::load(&binary).unwrap_err();
    assert!(e.message.contains("UTF-8"), "{e}");
    assert_eq!(e.location.map(|l| (l.line, l.column)), Some((2, 17)));

    let wrong_kind = dir.path().join("scene.txt");
    std::fs::write(&wrong_kind, CAMERA).unwrap();
    assert!(
        format::load(&wrong_kind)
            .unwrap_err()
            .message
            .contains("unknown scene format")
    );
}

#[test]
fn alias_bombs_are_refused_quickly() {
    let mut yaml = String::from("a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n");
    for (i, name) in ["b", "c", "d", "e", "f", "g", "h"].iter().enumerate() {
        let prev = ["a", "b", "c", "d", "e", "f", "g"][i];
        let refs = vec![format!("*{prev}"); 10].join(", ");
        yaml.push_str(&format!("{name}: &{name} [{refs}]\n"));
    }
    let start = std::time::Instant::now();
    let e = error_of(&yaml);
    assert!(e.message.contains("alias"), "{e}");
    assert!(start.elapsed().as_secs() < 5);
}

#[test]
fn deep_nesting_is_refused_without_overflowing_the_stack() {
    let yaml = format!(
        "{CAMERA}objects: {}{}\n",
        "[".repeat(100_000),
        "]".repeat(100_000)
    );
    let e = error_of(&yaml);
    assert!(e.message.contains("deep"), "{e}");
}

#[test]
fn snippet_points_at_the_column() {
    let e = error_of(&format!("{CAMERA}objects:\n  - sphere: {{ radius: -1 }}\n"));
    let snippet = e.snippet().unwrap();
    let lines: Vec<&str> = snippet.lines().collect();
    assert_eq!(lines[1], "3 |   - sphere: { radius: -1 }");
    assert_eq!(lines[2].find('^'), Some("3 | ".len() + 22));
}

#[test]
fn a_shape_key_with_nothing_after_it_is_the_default_shape() {
    // `sphere:` stands for `sphere: {}`, and likewise for the other shapes
    // whose keys all have defaults.
    let camera = "camera: { position: [0, 0, -5], look_at: [0, 0, 0] }\n";
    let bare = format::load_str(
        &format!("{camera}objects:\n  - sphere:\n  - box:\n  - cylinder:\n"),
        "bare.yaml",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let braces = format::load_str(
        &format!("{camera}objects:\n  - sphere: {{}}\n  - box: {{}}\n  - cylinder: {{}}\n"),
        "bare.yaml",
    )
    .unwrap();
    assert_eq!(format!("{bare:?}"), format!("{braces:?}"));
    // A shape that needs a key still says which.
    let e = format::load_str(&format!("{camera}objects:\n  - mesh:\n"), "mesh.yaml").unwrap_err();
    assert!(e.to_string().contains("file"), "{e}");
}

/// A material's line in a scene of one material `m`: line 4, from column 5.
fn with_material(line: &str) -> String {
    format!("{CAMERA}materials:\n  m:\n    {line}\nobjects: []\n")
}

error_kind!(
    a_pattern_needs_a_kind,
    with_material("color: { transform: [{ scale: 2 }] }"),
    4,
    12,
    "materials.m.color",
    "a pattern needs one of `checker`, `stripes`, `rings`, `gradient`, `noise`, `marble`, `wood`, `granite` or `image`",
    None
);
error_kind!(
    a_pattern_is_one_kind,
    with_material("color: { checker: [1, 0], stripes: [1, 0] }"),
    4,
    12,
    "materials.m.color",
    "has both `checker` and `stripes`",
    None
);
error_kind!(
    a_checker_takes_two_paints,
    with_material("color: { checker: [1] }"),
    4,
    23,
    "materials.m.color.checker",
    "expected two paints [A, B], found 1",
    None
);
error_kind!(
    a_colour_map_must_rise,
    with_material("color: { gradient: [0, 1, 0], map: [[0.5, 1], [0.2, 0]] }"),
    4,
    51,
    "materials.m.color.map[1]",
    "a colour map's values must rise, and 0.2 comes after 0.5",
    None
);
error_kind!(
    a_misspelt_pattern_suggests_the_nearest,
    with_material("color: { chekcer: [1, 0] }"),
    4,
    14,
    "materials.m.color",
    "unknown key `chekcer`",
    Some("checker")
);
error_kind!(
    a_missing_picture_names_the_path_tried,
    with_material("color: { image: { file: tests/data/no_such.png } }"),
    4,
    29,
    "materials.m.color.image.file",
    "cannot use `tests/data/no_such.png`: tests/data/no_such.png: no such file",
    None
);
error_kind!(
    a_truncated_picture_is_an_error,
    with_material("color: { image: { file: tests/data/corrupt.png } }"),
    4,
    29,
    "materials.m.color.image.file",
    "not a PNG picture that can be read",
    None
);
error_kind!(
    a_bump_needs_a_pattern,
    with_material("bump: { pattern: 0.5 }"),
    4,
    22,
    "materials.m.bump.pattern",
    "a bump needs a pattern",
    None
);
error_kind!(
    an_axis_is_for_stripes,
    with_material("color: { checker: [1, 0], axis: y }"),
    4,
    37,
    "materials.m.color.axis",
    "`axis` is for `stripes`, not for `checker`",
    None
);
error_kind!(
    a_gradient_needs_a_direction,
    with_material("color: { gradient: [0, 0, 0] }"),
    4,
    24,
    "materials.m.color.gradient",
    "the gradient's direction must not be zero",
    None
);
error_kind!(
    a_colour_map_is_given_once,
    with_material("color: { marble: { map: [[0, 1]] }, map: [[0, 1]] }"),
    4,
    46,
    "materials.m.color.map",
    "this `marble` has a `map` twice",
    None
);
error_kind!(
    a_misspelt_mapping_suggests_the_nearest,
    with_material("color: { image: { file: tests/data/texels.png, mapping: spherica } }"),
    4,
    61,
    "materials.m.color.image.mapping",
    "unknown kind `spherica`",
    Some("spherical")
);
error_kind!(
    turbulence_is_not_negative,
    with_material("color: { noise: {}, turbulence: -1 }"),
    4,
    37,
    "materials.m.color.turbulence",
    "turbulence must not be negative",
    None
);

#[test]
fn a_picture_larger_than_the_limit_is_refused_before_it_is_decoded() {
    let limits = strahl::Limits {
        max_texture_pixels: 15,
        ..strahl::Limits::default()
    };
    let yaml = with_material("color: { image: { file: tests/data/texels.png } }");
    let e = format::load_str_with(&yaml, "scene.yaml", &limits)
        .map(|_| ())
        .unwrap_err();
    assert!(
        e.message
            .contains("the picture has 4 x 4 pixels, more than the 15 a texture may have (--max-texture-pixels)"),
        "{e}"
    );
}
