//! Wavefront OBJ with its MTL materials, read by tobj in double precision
//! (in `f32`, coordinates near a million would move by up to 0.03).
//!
//! Materials map to Phong as follows: `Kd` is the colour (diffuse weight 1),
//! `Ks` the specular colour, `Ns` the shininess, `d` (dissolve) gives
//! transparency `1 - d` and `Ni` the index of refraction; illumination models 3
//! and above (ray-traced reflection) make the surface reflect by the mean of
//! `Ks`. `Ka` and textures are not used.

use super::{MeshFile, ModelError, Smoothing, build_mesh};
use crate::material::Material;
use crate::math::{DVec3, Rgb};
use std::path::Path;

pub(super) fn load(path: &Path, smoothing: Smoothing) -> Result<MeshFile, ModelError> {
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ..tobj::LoadOptions::default()
    };
    let file = std::fs::File::open(path).map_err(|e| ModelError::new(path, None, e.to_string()))?;
    // Material libraries are found beside the file, as tobj's own loader
    // does; the ones tried are noted for messages and the fingerprint.
    let dir = path.parent().unwrap_or(Path::new("."));
    let libraries = std::cell::RefCell::new(Vec::new());
    let (models, materials) =
        tobj::load_obj_buf(&mut std::io::BufReader::new(file), &options, |name| {
            let library = dir.join(name);
            let read = tobj::load_mtl(&library);
            libraries.borrow_mut().push((library, read.is_ok()));
            read
        })
        .map_err(|e| locate(path, e))?;
    let libraries = libraries.into_inner();
    // A missing or broken .mtl leaves the meshes without materials (they
    // take the scene's), which the user hears about.
    let mut notes = Vec::new();
    let materials: Vec<tobj::Material> = materials.unwrap_or_else(|e| {
        notes.push(material_library_note(path, &e, &libraries));
        Vec::new()
    });
    // Faces without a material from a library that was read: their
    // `usemtl` names one it lacks (the note above covers unread ones).
    if notes.is_empty() && models.iter().any(|m| m.mesh.material_id.is_none()) {
        notes.extend(unknown_material_note(path, &materials));
    }
    let mut out = Vec::with_capacity(models.len());
    for model in models {
        let m = model.mesh;
        let vertices: Vec<DVec3> = m
            .positions
            .chunks_exact(3)
            .map(|p| DVec3::new(p[0], p[1], p[2]))
            .collect();
        let normals = (m.normals.len() == m.positions.len() && !m.normals.is_empty()).then(|| {
            m.normals
                .chunks_exact(3)
                .map(|n| DVec3::new(n[0], n[1], n[2]))
                .collect()
        });
        let triangles = m
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        let material = m.material_id.and_then(|i| materials.get(i)).map(phong);
        out.push(build_mesh(
            model.name, vertices, normals, triangles, smoothing, material,
        ));
    }
    let also_read = libraries
        .into_iter()
        .filter_map(|(library, read)| read.then_some(library))
        .collect();
    Ok(MeshFile {
        meshes: out,
        notes,
        also_read,
    })
}

/// Says which `usemtl` lines name a material the libraries do not have
/// (tobj leaves their faces without one, so they take the scene's).
fn unknown_material_note(path: &Path, materials: &[tobj::Material]) -> Option<String> {
    let text = std::fs::read(path).ok()?;
    let text = String::from_utf8_lossy(&text);
    if !text.contains("usemtl") {
        return None;
    }
    // tobj takes the name as the rest of the line after the first space.
    let unknown: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| l.split_whitespace().next() == Some("usemtl"))
        .filter_map(|(i, l)| Some((i, l.split_once(' ')?.1.trim())))
        .filter(|(_, name)| !materials.iter().any(|m| m.name == *name))
        .collect();
    let (line, name) = unknown.first()?;
    let others = match unknown.len() - 1 {
        0 => String::new(),
        1 => " (and 1 more `usemtl` line)".to_owned(),
        n => format!(" (and {n} more `usemtl` lines)"),
    };
    let names = materials.iter().map(|m| m.name.as_str());
    let known = if materials.is_empty() {
        "the file has no materials".to_owned()
    } else if let Some(near) = crate::format::closest(name, names.clone()) {
        format!("did you mean `{near}`?")
    } else {
        let list: Vec<String> = names.take(5).map(|n| format!("`{n}`")).collect();
        let more = if materials.len() > 5 { ", ..." } else { "" };
        format!("the file has {}{more}", list.join(", "))
    };
    Some(format!(
        "{}: line {}: `usemtl {name}` names no material ({known}){others}; \
         those faces take the scene's material",
        path.display(),
        line + 1
    ))
}

/// Says that the file's material libraries (`mtllib`) could not be read,
/// and where they were looked for.
fn material_library_note(
    path: &Path,
    e: &tobj::LoadError,
    libraries: &[(std::path::PathBuf, bool)],
) -> String {
    let tried: Vec<String> = libraries
        .iter()
        .map(|(library, _)| library.display().to_string())
        .collect();
    format!(
        "{}: its materials could not be read ({e}; tried {}); its meshes get the \
         scene's material",
        path.display(),
        if tried.is_empty() {
            "no mtllib line".to_owned()
        } else {
            tried.join(", ")
        }
    )
}

fn rgb(c: [f64; 3]) -> Rgb {
    Rgb::new(c[0], c[1], c[2])
}

fn phong(m: &tobj::Material) -> Material {
    let d = Material::default();
    let specular = m.specular.map_or(d.specular, rgb);
    let reflects = m.illumination_model.is_some_and(|i| i >= 3);
    Material {
        color: m.diffuse.map_or(d.color, rgb),
        diffuse: Rgb::ONE,
        specular,
        shininess: m.shininess.map_or(d.shininess, |s| s.max(0.0)),
        reflective: if reflects {
            (specular.element_sum() / 3.0).clamp(0.0, 1.0)
        } else {
            0.0
        },
        transparency: m.dissolve.map_or(0.0, |a| (1.0 - a).clamp(0.0, 1.0)),
        ior: m
            .optical_density
            .map_or(d.ior, |n| if n > 0.0 { n } else { d.ior }),
        ..d
    }
}

/// tobj reports what went wrong but not where: find the first line of the
/// kind the error is about that does not parse, so the message can name it.
fn locate(path: &Path, e: tobj::LoadError) -> ModelError {
    let bytes = std::fs::read(path).unwrap_or_default();
    if matches!(e, tobj::LoadError::ReadError) {
        // tobj reads line by line into strings, so a line that is not UTF-8
        // ends the read with no more said.
        if let Some(line) = bytes
            .split(|&b| b == b'\n')
            .position(|l| std::str::from_utf8(l).is_err())
        {
            return ModelError::new(
                path,
                Some(format!("line {}", line + 1)),
                "is not UTF-8 text".to_owned(),
            );
        }
    }
    let prefix = match e {
        tobj::LoadError::PositionParseError
        | tobj::LoadError::ScalingByZeroError
        | tobj::LoadError::ColorParseError => Some("v"),
        tobj::LoadError::NormalParseError => Some("vn"),
        tobj::LoadError::TexcoordParseError => Some("vt"),
        tobj::LoadError::FaceParseError
        | tobj::LoadError::InvalidPolygon
        | tobj::LoadError::FaceVertexOutOfBounds
        | tobj::LoadError::FaceNormalOutOfBounds
        | tobj::LoadError::FaceTexCoordOutOfBounds => Some("f"),
        _ => None,
    };
    let text = String::from_utf8_lossy(&bytes);
    let counts = counts(&text);
    let line = prefix.and_then(|p| {
        text.lines().position(|l| {
            let mut words = l.split_whitespace();
            words.next() == Some(p) && !line_is_valid(p, words.collect(), &counts)
        })
    });
    let message = match e {
        tobj::LoadError::ScalingByZeroError => {
            "a vertex's weight (its fourth number) is 0".to_owned()
        }
        tobj::LoadError::ColorParseError => {
            "a vertex needs 3 numbers, 4 (with a weight) or 6 (with a colour)".to_owned()
        }
        e => e.to_string(),
    };
    ModelError::new(path, line.map(|l| format!("line {}", l + 1)), message)
}

/// How many positions, texture coordinates and normals the file defines.
fn counts(text: &str) -> [usize; 3] {
    let mut c = [0; 3];
    for l in text.lines() {
        match l.split_whitespace().next() {
            Some("v") => c[0] += 1,
            Some("vt") => c[1] += 1,
            Some("vn") => c[2] += 1,
            _ => {}
        }
    }
    c
}

fn line_is_valid(kind: &str, words: Vec<&str>, counts: &[usize; 3]) -> bool {
    let numbers = |min: usize, max: usize| {
        (min..=max).contains(&words.len()) && words.iter().all(|w| w.parse::<f64>().is_ok())
    };
    match kind {
        // x y z, x y z w (w not 0: tobj divides by it), or x y z r g b.
        "v" => match words.len() {
            3 | 6 => words[..3].iter().all(|w| w.parse::<f64>().is_ok()),
            4 => numbers(4, 4) && words[3].parse::<f64>().is_ok_and(|w| w != 0.0),
            _ => false,
        },
        "vt" => numbers(1, 3),
        "vn" => numbers(3, 3),
        "f" => {
            words.len() >= 3
                && words.iter().all(|w| {
                    w.split('/').enumerate().all(|(k, part)| {
                        part.is_empty() && k > 0
                            || part.parse::<i64>().is_ok_and(|i| {
                                let n = counts[[0, 1, 2][k.min(2)]] as i64;
                                i != 0 && i.abs() <= n
                            })
                    })
                })
        }
        _ => true,
    }
}
