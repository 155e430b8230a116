//! The hints added to errors whose cause is a common slip in YAML or a word
//! of another renderer: each checked with the error's exact text.

use strahl::format;

const CAMERA: &str = "camera: { position: [0, 2, -8], look_at: [0, 1, 0] }\n";

/// The error's text as the program shows it (`file:line:column: path: message`).
fn error_text(yaml: &str) -> String {
    match format::load_str(yaml, "scene.yaml") {
        Ok(_) => panic!("the scene loaded, but should fail:\n{yaml}"),
        Err(e) => e.to_string(),
    }
}

fn check(yaml: &str, expected: &str) {
    assert_eq!(error_text(yaml), expected, "for:\n{yaml}");
}

const OBJECT_KINDS: &str = "`sphere`, `plane`, `box`, `ellipsoid`, `polyhedron`, `cylinder`, \
    `cone`, `torus`, `disk`, `heightfield`, `mesh`, `import`, `group`, `instance`, `union`, \
    `intersection`, `difference`, `material`, `transform`";

#[test]
fn an_unquoted_hex_colour_is_a_comment() {
    check(
        &format!("{CAMERA}background: #ff0000\nobjects: []\n"),
        "scene.yaml:2:13: background: expected a colour, found nothing (null); a # starts a \
         comment in YAML: quote the colour, \"#ff0000\"",
    );
    check(
        &format!(
            "{CAMERA}objects:\n  - sphere: {{ radius: 1 }}\n    material:\n      color: #f00 # red\n"
        ),
        "scene.yaml:5:14: objects[0].material.color: expected a colour, found nothing (null); \
         a # starts a comment in YAML: quote the colour, \"#f00\"",
    );
    check(
        &format!(
            "{CAMERA}objects:\n  - sphere: {{ radius: 1 }}\n    material: {{ color: #ff0000 }}\n"
        ),
        "scene.yaml:5:1: while parsing a node, did not find expected node content (in the \
         mapping that starts at line 4, column 15); a # starts a comment in YAML: quote the \
         colour, \"#ff0000\"",
    );
    // An ordinary comment after an empty value is still no value.
    assert!(
        format::load_str(
            &format!("{CAMERA}objects:\n  - sphere: # all defaults\n"),
            "scene.yaml"
        )
        .is_ok()
    );
}

#[test]
fn a_missing_space_after_a_colon() {
    check(
        &format!("{CAMERA}objects:\n  - sphere:{{ radius: 1 }}\n"),
        &format!(
            "scene.yaml:3:5: objects[0]: unknown key `sphere:{{ radius`, expected {OBJECT_KINDS} \
             or `name`; a space is needed after `:` (write `sphere: {{ ... }}`)"
        ),
    );
    check(
        &format!("{CAMERA}objects:\n  - sphere:\n      radius:1\n"),
        "scene.yaml:4:7: objects[0].sphere: expected a mapping with the keys `center` or \
         `radius`, found the string \"radius:1\"; a space is needed after `:` (write `radius: ...`)",
    );
    check(
        &format!("{CAMERA}objects:\n  - sphere:\n      center: [0, 0, 0]\n      radius:1\n"),
        "scene.yaml:6:1: simple key expect ':' (in the mapping that starts at line 4, column 7); \
         a space is needed after `:` (write `radius: ...`)",
    );
}

#[test]
fn tabs_are_no_indentation() {
    check(
        &format!("{CAMERA}objects:\n  - sphere:\n\t  radius: 1\n"),
        "scene.yaml:4:4: tabs disallowed within this context (block indentation) (in the \
         mapping that starts at line 3, column 5); YAML indents with spaces, not tabs",
    );
}

#[test]
fn an_indentation_one_level_off() {
    check(
        &format!("{CAMERA}objects:\n  - sphere:\n      center: [0, 0, 0]\n     radius: 1\n"),
        "scene.yaml:5:6: while parsing a block mapping, did not find expected key (in the \
         mapping that starts at line 3, column 5); the indentation of this line may be off \
         (by 1 space)",
    );
    check(
        &format!("{CAMERA}objects:\n  - sphere:\n      center: [0, 0, 0]\n        radius: 1\n"),
        "scene.yaml:5:9: while parsing a block mapping, did not find expected key (in the \
         mapping that starts at line 4, column 7); the indentation of this line may be off \
         (by 2 spaces)",
    );
}

#[test]
fn a_colour_is_three_numbers() {
    check(
        &format!("{CAMERA}background: [1, 0, 0, 1]\nobjects: []\n"),
        "scene.yaml:2:13: background: a colour is 3 numbers [r, g, b], found a list of 4",
    );
    check(
        &format!("{CAMERA}objects:\n  - sphere: {{}}\n    material: {{ color: [1, 0] }}\n"),
        "scene.yaml:4:24: objects[0].material.color: a colour is 3 numbers [r, g, b], found a \
         list of 2",
    );
    check(
        &format!("{CAMERA}ambient: [1, 0, 0, 1, 1]\nobjects: []\n"),
        "scene.yaml:2:10: ambient: a colour is 3 numbers [r, g, b], found a list of 5",
    );
    // Grey levels and hex colours are as they were.
    for colour in ["0.5", "\"#ff0000\"", "[0.1, 0.2, 0.3]"] {
        let yaml = format!("{CAMERA}background: {colour}\nobjects: []\n");
        assert!(format::load_str(&yaml, "scene.yaml").is_ok(), "{colour}");
    }
}

#[test]
fn named_colours_are_colours() {
    for name in ["steelblue", "SteelBlue", "rebeccapurple", "grey", "gray"] {
        let yaml = format!(
            "{CAMERA}background: {name}\nobjects:\n  - sphere: {{}}\n    material: {{ color: {name} }}\n"
        );
        assert!(format::load_str(&yaml, "scene.yaml").is_ok(), "{name}");
    }
    check(
        &format!("{CAMERA}background: steelbleu\nobjects: []\n"),
        "scene.yaml:2:13: background: expected a colour: [r, g, b], a grey level such as 0.5, \
         \"#rrggbb\" or a colour name such as `steelblue`, found \"steelbleu\" (did you mean \
         `steelblue`?)",
    );
    check(
        &format!("{CAMERA}objects:\n  - sphere: {{}}\n    material: {{ color: Tomatoe }}\n"),
        "scene.yaml:4:24: objects[0].material.color: expected a colour: [r, g, b], a grey level \
         such as 0.5, \"#rrggbb\" or a colour name such as `steelblue`, found \"Tomatoe\" (did \
         you mean `tomato`?)",
    );
}

#[test]
fn other_renderers_words_suggest_strahls() {
    let material =
        |key: &str| format!("{CAMERA}objects:\n  - sphere: {{}}\n    material: {{ {key}: 0.5 }}\n");
    for (theirs, ours) in [
        ("reflect", "reflective"),
        ("reflection", "reflective"),
        ("colour", "color"),
        ("transmit", "transparency"),
        ("transparent", "transparency"),
        ("refraction", "ior"),
        ("ior_value", "ior"),
        ("phong", "specular"),
        ("spec", "specular"),
        ("roughness", "shininess"),
    ] {
        let e = format::load_str(&material(theirs), "scene.yaml").unwrap_err();
        assert_eq!(e.suggestion.as_deref(), Some(ours), "{theirs}: {e}");
        assert!(
            e.message.starts_with(&format!("unknown key `{theirs}`")),
            "{e}"
        );
    }
    for (theirs, ours) in [
        ("pos", "position"),
        ("location", "position"),
        ("intensity", "color"),
    ] {
        let yaml = format!("{CAMERA}lights:\n  - point: {{ {theirs}: [0, 5, 0] }}\nobjects: []\n");
        let e = format::load_str(&yaml, "scene.yaml").unwrap_err();
        assert_eq!(e.suggestion.as_deref(), Some(ours), "{theirs}: {e}");
    }
    check(
        "camera: { location: [0, 2, -8], look_at: [0, 1, 0] }\nobjects: []\n",
        "scene.yaml:1:11: camera: unknown key `location`, expected `position`, `look_at`, \
         `file`, `name`, `up`, `fov`, `projection`, `view_height`, `aperture` or \
         `focal_distance` (did you mean `position`?)",
    );
}

#[test]
fn counts_name_their_range() {
    check(
        &format!("{CAMERA}image: {{ samples: 0 }}\nobjects: []\n"),
        "scene.yaml:2:19: image.samples: expected a whole number of samples per pixel from 1 to 4096 (--max-samples raises the limit), found 0",
    );
    check(
        &format!("{CAMERA}image: {{ width: 0 }}\nobjects: []\n"),
        "scene.yaml:2:17: image.width: expected a whole number from 1 to 65536, found 0",
    );
}
