//! NFF, Eric Haines' Neutral File Format of the Standard Procedural Databases.
//!
//! The mapping to strahl's scene:
//! - `v`: the camera at `from` looking at `at` with `up`; `angle` is the field
//!   of view between the centres of the first and last rows, so the vertical
//!   field of view is `2 atan(tan(angle / 2) * yres / (yres - 1))`; `resolution`
//!   is the picture's size (`hither` is ignored: nothing lies that close).
//! - `b`: the background. `l`: point lights; without a colour each gets
//!   `sqrt(n) / (2 n)` for n lights, as the SPD's README suggests, and so does
//!   the ambient light.
//! - `f R G B Kd Ks Shine T ior`: colour RGB, diffuse Kd (and ambient Kd), specular
//!   and reflection Ks, shininess Shine, transparency T, index of refraction ior.
//! - `s`: spheres; `c`: open cones and cylinders; `p`: polygons, cut into
//!   triangles (concave ones too) and gathered into one flat mesh per material;
//!   `pp`: polygonal patches, the same with their vertex normals (smooth).
//!
//! NFF's coordinates are taken as right-handed, as NFF.TXT describes its
//! vertex order; triangles are double-sided in strahl anyway.
//!
//! The file is read into an [`NffScene`]; making a scene of it is the scene
//! format's job.

use super::{ModelError, Place, Smoothing, build_mesh, triangulate, values};
use crate::camera::{Camera, CameraError, Projection};
use crate::geometry::{Cone, Primitive, Sphere};
use crate::light::{Light, LightKind};
use crate::material::Material;
use crate::math::{DVec3, Rgb, Transform};
use crate::text::{NAME_CHARS, for_terminal};
use std::collections::BTreeMap;
use std::path::Path;

/// Words of the file with the line each is on; `#` starts a comment.
struct Tokens<'a> {
    words: Vec<(&'a str, usize)>,
    next: usize,
    path: &'a Path,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str, path: &'a Path) -> Self {
        let words = text
            .lines()
            .enumerate()
            .flat_map(|(i, line)| {
                let code = line.split('#').next().unwrap_or("");
                code.split_whitespace().map(move |w| (w, i + 1))
            })
            .collect();
        Tokens {
            words,
            next: 0,
            path,
        }
    }

    /// The line of the word read last: every error is about it (or, at the
    /// end of the file, about what should have followed it).
    fn line(&self) -> usize {
        self.next
            .checked_sub(1)
            .and_then(|last| self.words.get(last))
            .map_or(1, |w| w.1)
    }

    fn error(&self, message: impl Into<String>) -> ModelError {
        self.error_at(self.line(), message)
    }

    fn error_at(&self, line: usize, message: impl Into<String>) -> ModelError {
        ModelError::new(self.path, Some(Place::Line(line)), message)
    }

    /// How many words are left: what a count may be trusted to hold.
    fn remaining(&self) -> usize {
        self.words.len().saturating_sub(self.next)
    }

    fn word(&mut self) -> Option<&'a str> {
        let w = self.words.get(self.next)?.0;
        self.next += 1;
        Some(w)
    }

    fn number(&mut self, what: &str) -> Result<f64, ModelError> {
        let word = self
            .word()
            .ok_or_else(|| self.error(format!("the file ends where {what} should be")))?;
        match word.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.error(format!(
                "expected {what}, found `{}`",
                for_terminal(word, NAME_CHARS)
            ))),
        }
    }

    fn vector(&mut self, what: &str) -> Result<DVec3, ModelError> {
        Ok(DVec3::new(
            self.number(what)?,
            self.number(what)?,
            self.number(what)?,
        ))
    }

    fn keyword(&mut self, expected: &str) -> Result<(), ModelError> {
        match self.word() {
            Some(w) if w == expected => Ok(()),
            Some(w) => Err(self.error(format!(
                "expected `{expected}` in the view block, found `{}`",
                for_terminal(w, NAME_CHARS)
            ))),
            None => Err(self.error(format!("the file ends where `{expected}` should be"))),
        }
    }

    fn count(&mut self, what: &str) -> Result<usize, ModelError> {
        let n = self.number(what)?;
        if n.fract() != 0.0 || !(0.0..=1e7).contains(&n) {
            return Err(self.error(format!("expected {what}, found {n}")));
        }
        Ok(n as usize)
    }
}

/// The view block, with the lines of what the camera may refuse.
struct View {
    from: DVec3,
    at: DVec3,
    up: DVec3,
    angle: f64,
    resolution: (u32, u32),
    /// The lines of `v`, `at`, `up` and `angle`.
    lines: [usize; 4],
}

/// Triangles gathered per material and kind (flat or smooth).
#[derive(Default)]
struct MeshParts {
    vertices: Vec<DVec3>,
    normals: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
}

/// What an NFF file describes, in strahl's terms.
#[derive(Clone, Debug)]
pub struct NffScene {
    /// The view (`v`).
    pub camera: Camera,
    /// The picture's width and height in pixels (`resolution`).
    pub resolution: (u32, u32),
    /// The background colour (`b`), black if the file gives none.
    pub background: Rgb,
    /// The ambient light.
    pub ambient: Rgb,
    /// The point lights (`l`).
    pub lights: Vec<Light>,
    /// The fill materials (`f`), in the file's order.
    pub materials: Vec<Material>,
    /// The shapes: spheres and cones in the file's order, then the polygons'
    /// meshes.
    pub objects: Vec<NffObject>,
    /// What was skipped or changed.
    pub notes: Vec<String>,
}

/// A shape of an NFF file.
#[derive(Clone, Debug)]
pub struct NffObject {
    /// The shape in its own space.
    pub shape: Primitive,
    /// Where its space sits in the scene's.
    pub transform: Transform,
    /// The index of its material in [`NffScene::materials`], if it has one.
    pub material: Option<usize>,
}

/// Reads an NFF file.
pub fn load_nff(path: &Path, text: &str) -> Result<NffScene, ModelError> {
    let mut t = Tokens::new(text, path);
    let mut view: Option<View> = None;
    let mut background = Rgb::ZERO;
    let mut lights: Vec<(DVec3, Option<Rgb>)> = Vec::new();
    let mut materials: Vec<Material> = Vec::new();
    let mut objects: Vec<NffObject> = Vec::new();
    let mut meshes: BTreeMap<(usize, bool), MeshParts> = BTreeMap::new();
    // Entities that cannot be drawn, by kind, for the user to hear of.
    let mut skipped: BTreeMap<&str, usize> = BTreeMap::new();
    // The first line of a material with an index of refraction of 0.
    let mut zero_ior: Option<usize> = None;
    let current = |materials: &Vec<Material>| materials.len().checked_sub(1);

    while let Some(word) = t.word() {
        match word {
            "v" => {
                let v_line = t.line();
                t.keyword("from")?;
                let from = t.vector("a number of `from`")?;
                t.keyword("at")?;
                let at_line = t.line();
                let at = t.vector("a number of `at`")?;
                t.keyword("up")?;
                let up_line = t.line();
                let up = t.vector("a number of `up`")?;
                t.keyword("angle")?;
                let angle_line = t.line();
                let angle = t.number("the angle in degrees")?;
                t.keyword("hither")?;
                let _hither = t.number("the hither distance")?;
                t.keyword("resolution")?;
                let (w, h) = (
                    t.count("the width in pixels")?,
                    t.count("the height in pixels")?,
                );
                if w == 0 || h == 0 || w > 65_536 || h > 65_536 {
                    return Err(t.error(format!("a resolution of {w}x{h} is out of range")));
                }
                view = Some(View {
                    from,
                    at,
                    up,
                    angle,
                    resolution: (w as u32, h as u32),
                    lines: [v_line, at_line, up_line, angle_line],
                });
            }
            "b" => {
                let c = t.vector("a background colour component")?;
                background = values::colour(c.to_array())
                    .map_err(|m| t.error(format!("the background: {m}")))?;
            }
            "l" => {
                let position = t.vector("a light coordinate")?;
                // The colour is optional: three more numbers on the same line.
                let line = t.words[t.next - 1].1;
                let color = if t.words.get(t.next).is_some_and(|w| w.1 == line) {
                    let c = t.vector("a light colour component")?;
                    Some(
                        values::colour(c.to_array())
                            .map_err(|m| t.error(format!("the light's colour: {m}")))?,
                    )
                } else {
                    None
                };
                lights.push((position, color));
            }
            "f" => {
                let color = t.vector("a colour component")?;
                let kd = t.number("Kd")?;
                let ks = t.number("Ks")?;
                let shine = t.number("Shine")?;
                let transmittance = t.number("T")?;
                let ior = t.number("the index of refraction")?;
                // Checked as the scene format checks the values they become.
                let check = |what: &str, checked: Result<f64, String>| {
                    checked.map_err(|m| t.error(format!("`f`: {what}: {m}")))
                };
                let color = values::colour(color.to_array())
                    .map_err(|m| t.error(format!("`f`: the colour: {m}")))?;
                let kd = check("Kd", values::non_negative(kd, "Kd"))?;
                let ks = check("Ks (the share reflected)", values::fraction(ks))?;
                let shine = check("Shine", values::non_negative(shine, "Shine"))?;
                let transmittance = check("T", values::fraction(transmittance))?;
                // Files of the SPD's era write 0 for "no refraction".
                let ior = if ior == 0.0 {
                    zero_ior.get_or_insert(t.line());
                    1.0
                } else {
                    check("ior", values::positive(ior, "the index of refraction"))?
                };
                let material = Material {
                    color,
                    ambient: Rgb::splat(kd),
                    diffuse: Rgb::splat(kd),
                    specular: Rgb::splat(ks),
                    shininess: shine,
                    reflective: ks,
                    transparency: transmittance,
                    ior,
                    fresnel: false,
                    ..Material::default()
                };
                values::check_material(&material).map_err(|f| {
                    t.error(format!("`f`: as a material, {}: {}", f.field, f.message))
                })?;
                materials.push(material);
            }
            "s" => {
                let center = t.vector("a sphere coordinate")?;
                let radius = t.number("the sphere's radius")?;
                if radius < 0.0 {
                    return Err(t.error(format!(
                        "the sphere's radius must not be negative, found {radius}"
                    )));
                }
                if radius > 0.0 {
                    objects.push(NffObject {
                        shape: Primitive::Sphere(Sphere::new(center, radius)),
                        transform: Transform::IDENTITY,
                        material: current(&materials),
                    });
                } else {
                    *skipped.entry("spheres of radius 0").or_default() += 1;
                }
            }
            "c" => {
                let base = t.vector("a cone coordinate")?;
                let base_radius = t.number("the base radius")?.abs();
                let apex = t.vector("a cone coordinate")?;
                let apex_radius = t.number("the apex radius")?.abs();
                if let Some(placement) = Cone::between(base, apex)
                    && (base_radius > 0.0 || apex_radius > 0.0)
                {
                    objects.push(NffObject {
                        shape: Primitive::Cone(Cone::new(base_radius, apex_radius, false)),
                        transform: placement,
                        material: current(&materials),
                    });
                } else {
                    *skipped
                        .entry("cones of radius 0 or with both ends at one point")
                        .or_default() += 1;
                }
            }
            "p" | "pp" => {
                let smooth = word == "pp";
                let n = t.count("the number of vertices")?;
                // No more room than the words left can fill (3 per corner, 6
                // with its normal): a count alone is no reason to allocate.
                let room = n.min(t.remaining() / if smooth { 6 } else { 3 });
                let mut corners = Vec::with_capacity(room);
                let mut normals = Vec::with_capacity(if smooth { room } else { 0 });
                for _ in 0..n {
                    corners.push(t.vector("a vertex coordinate")?);
                    if smooth {
                        normals.push(t.vector("a normal component")?);
                    }
                }
                let parts = meshes
                    .entry((current(&materials).map_or(usize::MAX, |m| m), smooth))
                    .or_default();
                let first = parts.vertices.len() as u32;
                if corners.len() < 3 {
                    *skipped
                        .entry("polygons of fewer than three vertices")
                        .or_default() += 1;
                }
                for tri in triangulate(&corners) {
                    parts.triangles.push(tri.map(|k| first + k));
                }
                parts.vertices.extend(corners);
                parts.normals.extend(normals);
            }
            other => {
                return Err(t.error(format!(
                    "unknown entity `{}`: expected v, b, l, f, s, c, p or pp",
                    for_terminal(other, NAME_CHARS)
                )));
            }
        }
    }

    let Some(view) = view else {
        return Err(ModelError::new(
            path,
            None,
            "the file has no view block (`v`)",
        ));
    };
    let (w, h) = view.resolution;
    let rows = f64::from(h.max(2));
    let fov = 2.0 * ((0.5 * view.angle.to_radians()).tan() * rows / (rows - 1.0)).atan();
    let camera = Camera::look_at(
        view.from,
        view.at,
        view.up,
        Projection::Perspective { fov_y: fov },
    )
    .map_err(|e| {
        let [v, at, up, angle] = view.lines;
        // Otherwise the view as a whole (`from` and `at` too far apart, say).
        let line = match e {
            CameraError::NoDirection => at,
            CameraError::UpParallel => up,
            CameraError::FieldOfView => angle,
            _ => v,
        };
        t.error_at(line, format!("the view: {e}"))
    })?;
    let n = lights.len().max(1) as f64;
    let intensity = n.sqrt() / (2.0 * n);
    let lights = lights
        .into_iter()
        .map(|(position, color)| {
            let c = color.unwrap_or(Rgb::splat(intensity));
            Light::new(LightKind::Point { position }, c)
        })
        .collect();
    let mut notes: Vec<String> = skipped
        .into_iter()
        .map(|(what, n)| format!("{}: {what} skipped: {n}", path.display()))
        .collect();
    if let Some(line) = zero_ior {
        notes.push(format!(
            "{}: line {line}: an index of refraction of 0 is read as 1 (no refraction)",
            path.display()
        ));
    }
    for ((material, smooth), parts) in meshes {
        let normals = smooth.then_some(parts.normals);
        let smoothing = if smooth {
            Smoothing::AsInFile
        } else {
            Smoothing::Flat
        };
        let name = format!(
            "{} polygons of material {material}",
            if smooth { "smooth" } else { "flat" }
        );
        let loaded = build_mesh(
            name,
            parts.vertices,
            normals,
            parts.triangles,
            smoothing,
            None,
        );
        if let Some(note) = super::report_note(&path.display().to_string(), &loaded) {
            notes.push(note);
        }
        objects.push(NffObject {
            shape: Primitive::Mesh(loaded.mesh),
            transform: Transform::IDENTITY,
            // Polygons before any `f` were gathered under `usize::MAX`.
            material: (material < materials.len()).then_some(material),
        });
    }
    Ok(NffScene {
        camera,
        resolution: (w, h),
        background,
        ambient: Rgb::splat(intensity),
        lights,
        materials,
        objects,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = "b 0.1 0.2 0.3\nv\nfrom 0 0 -5\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nresolution 32 24\n\
        l 1 2 3\nl 4 5 6 0.5 0.5 0.5\nf 1 0 0 0.7 0.3 10 0 1\ns 0 0 0 1\nc 0 0 0 1 0 1 0 0.5\n\
        p 4\n-1 -1 0\n1 -1 0\n1 1 0\n-1 1 0\n# a comment\npp 3\n0 0 1 0 0 1\n1 0 1 0 0 1\n0 1 1 0 0 1\n";

    #[test]
    fn reads_every_entity() {
        let g = load_nff(Path::new("sample.nff"), SAMPLE).unwrap();
        assert!(g.notes.is_empty());
        assert_eq!(g.resolution, (32, 24));
        assert_eq!(g.background, Rgb::new(0.1, 0.2, 0.3));
        assert_eq!(g.lights.len(), 2);
        let default = 2f64.sqrt() / 4.0;
        assert_eq!(g.lights[0].diffuse, Rgb::splat(default));
        assert_eq!(g.lights[1].diffuse, Rgb::splat(0.5));
        assert_eq!(g.objects.len(), 4, "sphere, cone, a flat and a smooth mesh");
        let m = &g.materials[0];
        assert_eq!(
            (
                m.color,
                m.diffuse.x,
                m.specular.x,
                m.shininess,
                m.reflective
            ),
            (Rgb::X, 0.7, 0.3, 10.0, 0.3)
        );
        assert!(g.objects.iter().all(|o| o.material == Some(0)));
    }

    #[test]
    fn errors_name_the_line() {
        let broken = SAMPLE.replace("s 0 0 0 1", "s 0 0 zero 1");
        let e = load_nff(Path::new("x.nff"), &broken).unwrap_err();
        assert_eq!(e.place, Some(Place::Line(12)));
        assert!(e.message.contains("found `zero`"), "{e}");
        // What cannot be drawn is said, not an error.
        let empty = SAMPLE.replace("s 0 0 0 1", "s 0 0 0 0\np 2\n0 0 0\n1 1 1");
        let read = load_nff(Path::new("x.nff"), &empty).unwrap();
        assert_eq!(
            read.notes,
            [
                "x.nff: polygons of fewer than three vertices skipped: 1",
                "x.nff: spheres of radius 0 skipped: 1"
            ]
        );
        // Counts that are not counts: the line of the count, not the next.
        for (from, to, line) in [
            ("p 4\n", "p 4.5\n", 14),
            ("resolution 32 24", "resolution 0 24", 8),
        ] {
            let e = load_nff(Path::new("x.nff"), &SAMPLE.replace(from, to)).unwrap_err();
            assert_eq!(e.place, Some(Place::Line(line)), "{to}: {e}");
        }
        let unknown = SAMPLE.replace("s 0 0 0 1", "t 0 0 0 1");
        assert!(
            load_nff(Path::new("x.nff"), &unknown)
                .unwrap_err()
                .message
                .contains("unknown entity `t`")
        );
        let cut = &SAMPLE[..SAMPLE.len() - 10];
        assert!(
            load_nff(Path::new("x.nff"), cut)
                .unwrap_err()
                .message
                .contains("the file ends")
        );
        assert!(
            load_nff(Path::new("x.nff"), "s 0 0 0 1\n")
                .unwrap_err()
                .message
                .contains("no view block")
        );
    }

    #[test]
    fn a_vertex_count_the_text_cannot_hold_is_refused_where_it_ends() {
        // Ten million corners claimed in a few bytes: room is reserved only
        // for what the words left can fill, so this fails fast and small.
        for entity in ["p", "pp"] {
            let text = format!(
                "{}{entity} 10000000\n0 0 0\n",
                &SAMPLE[..SAMPLE.find("l 1").unwrap()]
            );
            let e = load_nff(Path::new("x.nff"), &text).unwrap_err();
            assert_eq!(e.place, Some(Place::Line(10)), "{e}");
            let missing = if entity == "p" {
                "a vertex coordinate"
            } else {
                "a normal component"
            };
            assert_eq!(
                e.message,
                format!("the file ends where {missing} should be")
            );
        }
    }
}
